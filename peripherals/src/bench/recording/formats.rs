//! File-format plumbing shared by playback and recording: the errors naming `file:line`
//! or the WAV problem (hound's errors as sentences) and the bounded CSV line reader.

use super::*;

pub(super) fn csv_err(path: &Path, line: u64, msg: impl Into<String>) -> BenchError {
    BenchError::Csv {
        path: path.to_path_buf(),
        line,
        msg: msg.into(),
    }
}

/// A `hound` error as a sentence a user can act on (hound's own texts are terse:
/// "Failed to read enough bytes.", "no RIFF tag found").
pub(super) fn hound_sentence(e: &hound::Error) -> String {
    match e {
        hound::Error::IoError(io) if hound_short_read(io) => {
            "the file ends before its header or data chunk is complete (truncated?)".into()
        }
        hound::Error::IoError(io) => {
            let s = io.to_string();
            s.find(" (os error").map_or(s.clone(), |i| s[..i].to_string())
        }
        hound::Error::FormatError(m) => format!("the file is not a valid WAV file ({})", m.trim_end_matches('.')),
        hound::Error::TooWide => "its samples are wider than 16 bits".into(),
        hound::Error::UnfinishedSample => "its data chunk ends inside a sample".into(),
        hound::Error::Unsupported => "it uses a WAV feature this reader does not support (compressed or extensible format)".into(),
        hound::Error::InvalidSampleFormat => "its sample format does not match its header".into(),
    }
}

/// A read that found the file shorter than its structure says (hound reports it as an
/// `Other` error with its own text, or as end of file).
pub(super) fn hound_short_read(io: &std::io::Error) -> bool {
    io.kind() == std::io::ErrorKind::UnexpectedEof || io.to_string().starts_with("Failed to read enough bytes")
}

pub(super) fn wav_err(path: &Path, msg: impl Into<String>) -> BenchError {
    BenchError::Wav {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

/// A minimal line reader for the two CSV layouts. (The `csv` crate was tried: it miscounts
/// line numbers after `#` comment and blank lines, and errors must name the exact
/// `file:line`.) Plain comma-separated fields, surrounding spaces trimmed, no quoting (every
/// field here is a number); blank lines and lines starting with `#` are skipped; a line may
/// be at most 4 KiB, so memory stays bounded on any input.
pub(super) struct CsvLines {
    pub(super) reader: BufReader<File>,
    pub(super) buf: String,
    pub(super) line: u64,
}

const MAX_LINE: u64 = 4096;

impl CsvLines {
    /// The next non-blank, non-comment line: `(line number, fields)`; `None` at end of file.
    pub(super) fn next(&mut self, path: &Path) -> Result<Option<(u64, Vec<&str>)>, BenchError> {
        use std::io::{BufRead, Read};
        loop {
            self.buf.clear();
            self.line += 1;
            let n = (&mut self.reader)
                .take(MAX_LINE + 1)
                .read_line(&mut self.buf)
                .map_err(|e| match e.kind() {
                    std::io::ErrorKind::InvalidData => csv_err(path, self.line, "not valid UTF-8"),
                    _ => BenchError::Io {
                        path: path.to_path_buf(),
                        source: e,
                    },
                })?;
            if n == 0 {
                return Ok(None);
            }
            if n as u64 > MAX_LINE {
                return Err(csv_err(
                    path,
                    self.line,
                    format!("line longer than {MAX_LINE} bytes"),
                ));
            }
            let t = self.buf.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            return Ok(Some((
                self.line,
                self.buf.trim().split(',').map(str::trim).collect(),
            )));
        }
    }
}
