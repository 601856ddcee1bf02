//! The runtime libraries, built in memory from embedded sources: `rts40.lib` (C start-up
//! `c_int00`, the compiler's arithmetic helpers `DIV_F40`, `DIV_I40`, `DIV_U40` (also as
//! `DIV_U`, the name TI's v4.x compilers call), `MOD_I40`,
//! `MOD_U40`, and `sqrt`/`fabs` of `math.h`) and `prts40.lib` (the subset of TI's Parallel
//! Runtime Support Library the seed's kernels call: `set_ivtp`, `install_int_vector`,
//! `load_iif`, `set_iie`/`reset_iie`, the `.vector` table, `send_msg`, `chk_dma`,
//! `out_msg`), plus the headers `math.h`, `intpt40.h`, `compt40.h` and the seed's
//! `carrier.h`.
//!
//! The assembly sources live in `isr-kernel/runtime/{rts40,prts40}/*.asm` and the headers in
//! `isr-kernel/include/`; both are compiled into the binary with `include_str!`, so building
//! and running a kernel needs no file on disk. Each source file becomes one library member
//! (`boot.asm` → `boot.obj`), so the linker loads only the members a program needs. The
//! register contracts and the hardware bits each routine relies on are documented at the top
//! of each source file.
//!
//! - [`rts40`] / [`prts40`]: the assembled libraries (assembled once, then cached);
//! - [`libraries`]: both, with their file names;
//! - [`headers`]: `(file name, text)` of the headers, for the compiler's `#include` lookup;
//! - [`write_libraries`]: write `rts40.lib` and `prts40.lib` (and optionally the headers)
//!   to a directory (CLI `c40emu lib --out DIR`).

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::asm::{self, AsmOptions};
use crate::link::Archive;

/// `(file name, source)` of the rts40 members, in library order.
pub const RTS40_SOURCES: &[(&str, &str)] = &[
    ("boot.asm", include_str!("../runtime/rts40/boot.asm")),
    ("divf.asm", include_str!("../runtime/rts40/divf.asm")),
    ("divi.asm", include_str!("../runtime/rts40/divi.asm")),
    ("sqrt.asm", include_str!("../runtime/rts40/sqrt.asm")),
    ("fabs.asm", include_str!("../runtime/rts40/fabs.asm")),
];

/// `(file name, source)` of the prts40 members, in library order.
pub const PRTS40_SOURCES: &[(&str, &str)] = &[
    ("vectors.asm", include_str!("../runtime/prts40/vectors.asm")),
    ("setivtp.asm", include_str!("../runtime/prts40/setivtp.asm")),
    ("instvec.asm", include_str!("../runtime/prts40/instvec.asm")),
    ("loadiif.asm", include_str!("../runtime/prts40/loadiif.asm")),
    ("setiie.asm", include_str!("../runtime/prts40/setiie.asm")),
    ("sendmsg.asm", include_str!("../runtime/prts40/sendmsg.asm")),
    ("chkdma.asm", include_str!("../runtime/prts40/chkdma.asm")),
    ("outmsg.asm", include_str!("../runtime/prts40/outmsg.asm")),
];

const HEADERS: &[(&str, &str)] = &[
    ("math.h", include_str!("../include/math.h")),
    ("intpt40.h", include_str!("../include/intpt40.h")),
    ("compt40.h", include_str!("../include/compt40.h")),
    ("carrier.h", include_str!("../include/carrier.h")),
];

/// File name of the C runtime library.
pub const RTS40_NAME: &str = "rts40.lib";
/// File name of the PRSL subset.
pub const PRTS40_NAME: &str = "prts40.lib";

/// The headers the runtime provides, `(file name, text)`: `math.h`, `intpt40.h`,
/// `compt40.h`, and the seed's `carrier.h`. The compiler matches `#include` names by their
/// last path component (`"c:\dsptools\math.h"` → `math.h`).
pub fn headers() -> &'static [(&'static str, &'static str)] {
    HEADERS
}

/// The text of one header by file name (case-insensitive, DOS style), if the runtime has it.
pub fn header(name: &str) -> Option<&'static str> {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    HEADERS
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(base))
        .map(|(_, t)| *t)
}

/// Why a library could not be built (a bug in the embedded sources, never expected).
#[derive(Debug, Clone)]
pub struct BuildError {
    pub library: &'static str,
    pub messages: Vec<String>,
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "building {}: {}", self.library, self.messages.join("; "))
    }
}

impl std::error::Error for BuildError {}

/// Assemble `sources` into an archive named `library` (members `name.obj`).
pub fn build_library(library: &'static str, sources: &[(&str, &str)]) -> Result<Archive, BuildError> {
    let mut objects = Vec::new();
    let mut messages = Vec::new();
    let opts = AsmOptions::default();
    for (name, text) in sources {
        // The sources include nothing; a `.copy` would be an error.
        let mut no_files = |req: &str, _from: &str| -> Result<(String, String), String> {
            Err(format!("the embedded runtime sources cannot include `{req}`"))
        };
        match asm::assemble_with_loader(text, name, &opts, &mut no_files) {
            Ok(o) => {
                messages.extend(o.warnings.iter().map(|w| w.to_string()));
                let obj = match name.rsplit_once('.') {
                    Some((stem, _)) => format!("{stem}.obj"),
                    None => format!("{name}.obj"),
                };
                objects.push((obj, o.coff));
            }
            Err(diags) => {
                messages.extend(diags.iter().map(|d| d.to_string()));
                return Err(BuildError { library, messages });
            }
        }
    }
    if !messages.is_empty() {
        // Warnings in our own sources are treated as errors: the sources must be clean.
        return Err(BuildError { library, messages });
    }
    Archive::from_objects(&objects).map_err(|e| BuildError {
        library,
        messages: vec![e.to_string()],
    })
}

/// `rts40.lib`, assembled from the embedded sources on first use.
pub fn rts40() -> Result<&'static Archive, BuildError> {
    static LIB: OnceLock<Result<Archive, BuildError>> = OnceLock::new();
    LIB.get_or_init(|| build_library(RTS40_NAME, RTS40_SOURCES))
        .as_ref()
        .map_err(Clone::clone)
}

/// `prts40.lib`, assembled from the embedded sources on first use.
pub fn prts40() -> Result<&'static Archive, BuildError> {
    static LIB: OnceLock<Result<Archive, BuildError>> = OnceLock::new();
    LIB.get_or_init(|| build_library(PRTS40_NAME, PRTS40_SOURCES))
        .as_ref()
        .map_err(Clone::clone)
}

/// Both libraries with their file names, in link order (`-l rts40.lib -l prts40.lib`).
pub fn libraries() -> Result<Vec<(&'static str, &'static Archive)>, BuildError> {
    Ok(vec![(RTS40_NAME, rts40()?), (PRTS40_NAME, prts40()?)])
}

/// The libraries as linker inputs, in link order.
pub fn link_inputs() -> Result<Vec<crate::link::Input>, BuildError> {
    Ok(libraries()?
        .into_iter()
        .map(|(n, a)| crate::link::Input::library(n, a.clone()))
        .collect())
}

/// Error of [`write_libraries`].
#[derive(Debug)]
pub enum WriteError {
    Build(BuildError),
    Io(PathBuf, std::io::Error),
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WriteError::Build(e) => write!(f, "{e}"),
            WriteError::Io(p, e) => write!(f, "{}: {}", p.display(), c40_loader::input::io_message(e)),
        }
    }
}

impl std::error::Error for WriteError {}

/// Write `rts40.lib` and `prts40.lib` into `dir` (created if missing), and with
/// `with_headers` also the headers; each file is written atomically. Returns the paths
/// written.
pub fn write_libraries(dir: &Path, with_headers: bool) -> Result<Vec<PathBuf>, WriteError> {
    std::fs::create_dir_all(dir).map_err(|e| WriteError::Io(dir.to_path_buf(), e))?;
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    for (name, lib) in libraries().map_err(WriteError::Build)? {
        files.push((dir.join(name), lib.to_bytes()));
    }
    if with_headers {
        for (name, text) in HEADERS {
            files.push((dir.join(name), text.as_bytes().to_vec()));
        }
    }
    let mut written = Vec::new();
    for (p, bytes) in files {
        c40_loader::coff::write_file_atomic(&p, &bytes).map_err(|e| WriteError::Io(p.clone(), e))?;
        written.push(p);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn libraries_build() {
        let r = rts40().unwrap();
        let p = prts40().unwrap();
        for sym in ["c_int00", "_c_int00", "DIV_F40", "DIV_I40", "DIV_U40", "DIV_U", "MOD_I40", "MOD_U40", "_sqrt", "_fabs"] {
            assert!(r.index.iter().any(|(s, _)| s == sym), "rts40 lacks {sym}");
        }
        for sym in [
            "_set_ivtp",
            "_install_int_vector",
            "_load_iif",
            "_set_iie",
            "_reset_iie",
            "__vector_table",
            "_send_msg",
            "_chk_dma",
            "_out_msg",
        ] {
            assert!(p.index.iter().any(|(s, _)| s == sym), "prts40 lacks {sym}");
        }
    }

    #[test]
    fn header_lookup() {
        assert!(header("c:\\dsptools\\math.h").unwrap().contains("double sqrt(double x);"));
        assert!(header("INTPT40.H").is_some());
        assert!(header("carrier.h").unwrap().contains("DM1_INT_STATUS"));
        assert!(header("stdio.h").is_none());
    }
}
