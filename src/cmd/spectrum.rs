//! `c40emu run --spectrum` (and every `--record-adc`): the spectra of the recorded response
//! and excitation at the kernel's rate (`c40_loader::host::spectrum`), as `spectrum.csv` and
//! (unless `--no-plots`) `spectrum.png`/`.svg` in the output directory, with the bench's true
//! and warped modes marked.

use std::path::{Path, PathBuf};

use c40_loader::host::output::BenchFacts;
use c40_loader::host::spectrum;
use c40_loader::host::TimeAxis;
use c40_peripherals::bench::{InputRecording, RecordingSource};

/// Decimated points kept at most (16 bytes each).
const MAX_POINTS: usize = 20_000_000;

/// Writes the spectra of recording `rec`; returns the files written.
pub fn write(out: &Path, rec: &Path, axis: &TimeAxis, bench: Option<&BenchFacts>, tustin: bool, plots: bool) -> Result<Vec<PathBuf>, String> {
    let fs = axis.kernel_rate_hz();
    let (kept, _, _) = RecordingSource::read_decimated(&InputRecording::new(rec), u64::from(axis.decimation.max(1)), 0, MAX_POINTS)
        .map_err(|e| format!("--spectrum: {e}"))?;
    let resp: Vec<f64> = kept.iter().map(|v| v[0]).collect();
    let exc: Vec<f64> = kept.iter().map(|v| v[1]).collect();
    let (Some(r), Some(e)) = (spectrum::welch(&resp, fs, None), spectrum::welch(&exc, fs, None)) else {
        return Err(format!("--spectrum: {} points at {fs} Hz are too few for a spectrum (16 at least)", kept.len()));
    };
    let modes: Vec<f64> = bench.map(|b| b.modes.iter().map(|m| m.f_hz).collect()).unwrap_or_default();
    let marks = spectrum::marks(&modes, fs, tustin);
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut files = Vec::new();
    let p = out.join("spectrum.csv");
    c40_loader::coff::write_file_atomic(&p, spectrum::format_csv(&r, &e, &marks).as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
    files.push(p);
    if plots {
        let title = format!("DM samples at the kernel's rate, {fs:.2} Hz{}", if tustin { " (Tustin plant)" } else { "" });
        let fig = spectrum::figure(&r, &e, &marks, &title);
        let png = c40_loader::host::plot::render_png(&fig)?;
        let p = out.join("spectrum.png");
        c40_loader::coff::write_file_atomic(&p, &png).map_err(|e| format!("{}: {e}", p.display()))?;
        files.push(p);
        let svg = c40_loader::host::plot::render_svg(&fig)?;
        let p = out.join("spectrum.svg");
        c40_loader::coff::write_file_atomic(&p, svg.as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
        files.push(p);
    }
    Ok(files)
}
