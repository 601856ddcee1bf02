//! Bounded reading of input files (issue #20: `c40emu dis /dev/zero`, `.include "/dev/zero"`
//! grew memory without bound). Every reader of the toolchain goes through here: at most
//! [`MAX_INPUT_BYTES`] are read from one file or stream, and errors are plain sentences
//! (no `(os error N)` suffixes).

use std::io::Read;
use std::path::Path;

/// Largest input file (source, object, library, command file, hex words): 64 MiB.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// An I/O error as a sentence.
pub fn io_message(e: &std::io::Error) -> String {
    use std::io::ErrorKind as K;
    match e.kind() {
        K::NotFound => "no such file".into(),
        K::PermissionDenied => "permission denied".into(),
        K::IsADirectory => "is a directory, not a file".into(),
        K::InvalidData => "not valid text".into(),
        _ => {
            let s = e.to_string();
            match s.find(" (os error") {
                Some(i) => s[..i].to_string(),
                None => s,
            }
        }
    }
}

/// All bytes of `r`, or an error when there are more than `limit`.
pub fn read_stream(r: impl Read, limit: u64) -> Result<Vec<u8>, String> {
    let mut buf = Vec::new();
    r.take(limit + 1).read_to_end(&mut buf).map_err(|e| io_message(&e))?;
    if buf.len() as u64 > limit {
        return Err(format!("larger than {} MiB, the limit for an input", limit >> 20));
    }
    Ok(buf)
}

/// The bytes of file `p` (at most `limit`; a directory or a device that never ends is an
/// error, not an endless read).
pub fn read_limited(p: &Path, limit: u64) -> Result<Vec<u8>, String> {
    let f = std::fs::File::open(p).map_err(|e| io_message(&e))?;
    if let Ok(m) = f.metadata() {
        if m.is_dir() {
            return Err("is a directory, not a file".into());
        }
        if m.is_file() && m.len() > limit {
            return Err(format!("{} bytes: larger than {} MiB, the limit for an input", m.len(), limit >> 20));
        }
    }
    read_stream(f, limit)
}

/// [`read_limited`] with [`MAX_INPUT_BYTES`].
pub fn read_input(p: &Path) -> Result<Vec<u8>, String> {
    read_limited(p, MAX_INPUT_BYTES)
}
