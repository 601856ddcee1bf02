//! `run --input` / `identify` recordings: the WAV reader and both CSV flavours, read whole
//! as `lab::prepare` does before a run (issue #20: a truncated WAV gave a library's "Failed
//! to read enough bytes."). The first byte picks the format and the rate check; the rest is
//! the file.
#![no_main]
use c40_peripherals::bench::{InputRecording, RecordingSource};
use std::path::PathBuf;
use std::sync::OnceLock;

/// One scratch file per fuzzing process (the reader takes a path, as the CLI gives it).
fn scratch(ext: &str) -> PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("c40emu-fuzz-recording-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("a scratch directory in the temp dir");
        d
    });
    dir.join(format!("input.{ext}"))
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Some((&mode, file)) = data.split_first() else { return };
    let path = scratch(if mode & 1 == 0 { "wav" } else { "csv" });
    if std::fs::write(&path, file).is_err() {
        return;
    }
    let mut rec = InputRecording::new(&path);
    rec.allow_rate_mismatch = mode & 2 != 0;
    let fs = [4000.0, 8000.0, 48000.0, 6000.0][usize::from(mode >> 2 & 3)];
    let _ = RecordingSource::check_at(&rec, fs);
    let _ = RecordingSource::rate_and_len(&rec);
});
