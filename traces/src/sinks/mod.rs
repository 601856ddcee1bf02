//! Streaming sinks. Each writes through a `BufWriter` (64 KiB), keeps fixed-size state and
//! allocates nothing per event (the text sink's optional `Fn(word, pc) -> String`
//! disassembler excepted). I/O errors are kept and returned by `finish`.

pub mod jsonl;
pub mod perfetto;
pub mod text;
pub mod vcd;

pub use jsonl::JsonlSink;
pub use perfetto::PerfettoSink;
pub use text::{Disasm, TextSink};
pub use vcd::VcdSink;

use crate::tracer::Sink;
use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};

/// Trace file formats, chosen by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.txt`, `.trace`, `.log`
    Text,
    /// `.jsonl`, `.ndjson`
    Jsonl,
    /// `.vcd`
    Vcd,
    /// `.json`, `.perfetto` (Chrome trace-event JSON)
    Perfetto,
}

impl Format {
    pub fn from_path(p: &Path) -> Option<Format> {
        let ext = p.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "txt" | "trace" | "log" => Format::Text,
            "jsonl" | "ndjson" => Format::Jsonl,
            "vcd" => Format::Vcd,
            "json" | "perfetto" => Format::Perfetto,
            _ => return None,
        })
    }
}

/// Create the sink for `path` by its extension (see [`Format`]). `disasm` is used by the
/// text format only. `cycle_ns` sets the time scale of VCD and Perfetto output.
pub fn open(path: &Path, disasm: Option<Disasm>, cycle_ns: u64) -> io::Result<Box<dyn Sink>> {
    let fmt = Format::from_path(path).ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{}: unknown trace format (use .txt, .jsonl, .vcd or .json)",
                path.display()
            ),
        )
    })?;
    let tmp = crate::budget::temp_beside(path)?;
    let f = File::create(&tmp)?;
    let inner: Box<dyn Sink> = match fmt {
        Format::Text => {
            let mut s = TextSink::new(f);
            if let Some(d) = disasm {
                s = s.with_disasm(d);
            }
            Box::new(s)
        }
        Format::Jsonl => Box::new(JsonlSink::new(f)),
        Format::Vcd => Box::new(VcdSink::new(f).with_cycle_ns(cycle_ns)),
        Format::Perfetto => Box::new(PerfettoSink::new(f).with_cycle_ns(cycle_ns)),
    };
    Ok(Box::new(Atomic {
        inner,
        tmp,
        path: path.to_path_buf(),
        done: false,
    }))
}

/// Streams into a temporary file beside the target and renames it into place when
/// `finish` succeeds (a reader never sees a half-written trace; a failed or abandoned
/// run leaves no file under the target name).
struct Atomic {
    inner: Box<dyn Sink>,
    tmp: PathBuf,
    path: PathBuf,
    done: bool,
}

impl Sink for Atomic {
    #[inline]
    fn event(&mut self, e: &crate::event::Event) {
        self.inner.event(e)
    }
    fn finish(&mut self) -> io::Result<()> {
        if self.done {
            return Ok(());
        }
        self.done = true;
        let r = self
            .inner
            .finish()
            .and_then(|()| std::fs::rename(&self.tmp, &self.path));
        if r.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        r
    }
}

impl Drop for Atomic {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
