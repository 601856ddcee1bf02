//! `c40emu run --spectrum` (and every `--record-adc`): the run's spectra
//! (`c40emu::lab::analysis::Spectra`: the response and excitation at the kernel's rate) as
//! `spectrum.csv` and (unless `--no-plots`) `spectrum.png`/`.svg` in the output directory,
//! with the bench's true and warped modes marked.

use std::path::{Path, PathBuf};

use c40_loader::host::spectrum;
use c40emu::lab::analysis::Spectra;

/// Writes `s` into `out` (atomically); returns the files written.
pub fn write(out: &Path, s: &Spectra, plots: bool) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut files = Vec::new();
    let p = out.join("spectrum.csv");
    let csv = spectrum::format_csv(&s.response, &s.excitation, &s.marks);
    c40_loader::coff::write_file_atomic(&p, csv.as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
    files.push(p);
    if plots {
        let title = format!("DM samples at the kernel's rate, {:.2} Hz{}", s.fs_hz, if s.tustin { " (Tustin plant)" } else { "" });
        let fig = spectrum::figure(&s.response, &s.excitation, &s.marks, &title);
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
