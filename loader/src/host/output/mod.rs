//! The host programs' outputs: the seed's .dat text, and the additions — a CSV with a time
//! axis, a JSON summary and (feature `plot`) the figures. Every file is formatted whole in
//! memory and written atomically (temporary file in the same directory, then rename), so an
//! error never leaves a partial file; the same inputs give byte-identical files.

use super::program::{Program, Received};
use std::path::{Path, PathBuf};

mod dat_csv;
mod facts;
mod summary;

pub use dat_csv::{
    corrected_series, correction_method, format_csv, format_dat, CorrectedSeries, TimeAxis,
};
pub use facts::{
    match_modes, BenchFacts, DmaFacts, ExpectedMode, IsrCycles, RunFacts, SpeedFacts,
    UnmappedAccesses, VectorIsrCycles,
};
pub use summary::{
    format_summary, summary, AverageWindow, CorrectedMode, CorrectedSummary, CorrectedValue,
    DatFileSummary, ModalParameters, ModeSummary, ReadFailureSummary, Summary, TimeAxisSummary,
    WeightsSummary, SATURATED,
};

/// File names of the additions: `<PROGRAM>.csv`, `<PROGRAM>.json` (e.g. `PCSDOF.csv`).
pub fn csv_name(p: Program) -> String {
    format!("{}.csv", p.spec().name)
}
pub fn summary_name(p: Program) -> String {
    format!("{}.json", p.spec().name)
}

/// Options of [`write_outputs`].
#[derive(Debug, Clone, Default)]
pub struct OutputOptions {
    /// First stored point of the averages (`None`: the second half).
    pub average_from: Option<usize>,
    /// Draw the PNG and SVG figures (feature `plot`; ignored without it).
    pub plots: bool,
}

/// Write the CSV, the JSON summary and (if asked) the figures into `dir` (created if
/// missing); returns the paths in write order.
pub fn write_outputs(
    dir: &Path,
    r: &Received,
    axis: &TimeAxis,
    facts: &RunFacts,
    opts: &OutputOptions,
) -> Result<Vec<PathBuf>, super::HostError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| super::HostError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut out = Vec::new();
    let p = dir.join(csv_name(r.program));
    crate::coff::write_file_atomic(&p, format_csv(r, axis).as_bytes()).map_err(io(&p))?;
    out.push(p);
    let p = dir.join(summary_name(r.program));
    let s = summary(r, axis, facts, opts.average_from);
    crate::coff::write_file_atomic(&p, format_summary(&s).as_bytes()).map_err(io(&p))?;
    out.push(p);
    #[cfg(feature = "plot")]
    if opts.plots {
        for fig in super::plot::figures(r, axis, facts, opts.average_from) {
            let png = super::plot::render_png(&fig).map_err(|e| super::HostError::Io {
                path: dir.join(&fig.stem),
                error: std::io::Error::other(e),
            })?;
            let p = dir.join(format!("{}.png", fig.stem));
            crate::coff::write_file_atomic(&p, &png).map_err(io(&p))?;
            out.push(p);
            let svg = super::plot::render_svg(&fig).map_err(|e| super::HostError::Io {
                path: dir.join(&fig.stem),
                error: std::io::Error::other(e),
            })?;
            let p = dir.join(format!("{}.svg", fig.stem));
            crate::coff::write_file_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
            out.push(p);
        }
    }
    Ok(out)
}
