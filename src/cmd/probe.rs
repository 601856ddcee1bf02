//! `c40emu run --probe SYMBOL[:f|i|u|x]… [--probe-at PC|SYMBOL] [--probe-on-change]`: the
//! switches (the description's `probe`; `c40emu::lab::probe` samples the globals) and the
//! files: `probes.csv` (`cycle,t_s,NAME…`, one row per sample, `t_s` = cycle / 25 MHz) and,
//! unless `--no-plots`, `probes.png`/`.svg` (one panel per probe, at most 20 000–40 000
//! points, thinned evenly).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use c40emu::lab::probe::ProbeSamples;
use c40emu::lab::ProbeSpec;

/// Points kept for the plot (rows beyond are thinned evenly; the CSV has all of them).
const PLOT_POINTS: usize = 20_000;

#[derive(clap::Args, Clone, Debug, Default)]
pub struct ProbeArgs {
    /// Sample a global at every ISR exit into probes.csv (repeatable): SYMBOL (with or
    /// without its `_`), SYMBOL[K] for an array element, `:f` C40 float, `:i` signed,
    /// `:u` unsigned, `:x` hex (default: the COFF type's, else f).
    #[arg(long = "probe", value_name = "SYMBOL[:fmt]")]
    pub probe: Vec<String>,
    /// Sample after each execution of the instruction at this address (hex `0x…` or a
    /// function symbol) instead of at ISR exits.
    #[arg(long = "probe-at", value_name = "PC|SYMBOL", requires = "probe")]
    pub probe_at: Option<String>,
    /// Write a row only when a probed value changed since the last row (e.g. e(k) once per
    /// identification step rather than once per ISR).
    #[arg(long = "probe-on-change", requires = "probe")]
    pub probe_on_change: bool,
}

impl ProbeArgs {
    /// The switches given, over `p` (the list is added to).
    pub fn apply(&self, p: &mut ProbeSpec) {
        p.symbols.extend(self.probe.iter().cloned());
        if self.probe_at.is_some() {
            p.at.clone_from(&self.probe_at);
        }
        p.on_change |= self.probe_on_change;
    }
}

/// The rows the plot keeps: every `stride`-th, the stride doubling whenever more than twice
/// [`PLOT_POINTS`] would be kept (so 20 000–40 000 points, evenly spaced).
fn plot_rows(n: usize) -> impl Iterator<Item = usize> {
    let mut stride = 1;
    while n.div_ceil(stride) > 2 * PLOT_POINTS {
        stride *= 2;
    }
    (0..n).step_by(stride)
}

/// Writes `p` into `out` (atomically); returns the files.
pub fn write(p: &ProbeSamples, out: &Path, plots: bool) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut text = std::iter::once("cycle,t_s".to_string()).chain(p.probes.iter().map(|q| q.name.clone())).collect::<Vec<_>>().join(",");
    text.push('\n');
    for i in 0..p.rows() {
        let cycle = p.cycles[i];
        let _ = write!(text, "{cycle},{}", cycle as f64 / 25.0e6);
        for (q, w) in p.probes.iter().zip(p.row(i)) {
            text.push(',');
            text.push_str(&q.format.text(*w));
        }
        text.push('\n');
    }
    let csv = out.join("probes.csv");
    c40_loader::coff::write_file_atomic(&csv, text.as_bytes()).map_err(|e| format!("{}: {e}", csv.display()))?;
    let mut files = vec![csv];
    if plots && p.rows() > 0 {
        use c40_loader::host::plot::{render_png, render_svg, Figure, Panel};
        let rows: Vec<usize> = plot_rows(p.rows()).collect();
        let panels = p
            .probes
            .iter()
            .enumerate()
            .map(|(k, q)| {
                let pts = rows.iter().map(|&i| (p.cycles[i] as f64 / 25.0e6, q.format.value(p.row(i)[k]))).collect();
                Panel::line(format!("{} at 0x{:08X}", q.name, q.addr), q.name.clone(), pts)
            })
            .collect();
        let what = if p.at_pc.is_some() { "after the probed instruction" } else { "at ISR exits" };
        let fig = Figure { stem: "probes".into(), title: format!("probed globals {what} ({} rows)", p.rows()), panels };
        for (ext, bytes) in [("png", render_png(&fig)?), ("svg", render_svg(&fig)?.into_bytes())] {
            let f = out.join(format!("probes.{ext}"));
            c40_loader::coff::write_file_atomic(&f, &bytes).map_err(|e| format!("{}: {e}", f.display()))?;
            files.push(f);
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plot_keeps_between_one_and_two_budgets_of_rows() {
        assert_eq!(plot_rows(10).count(), 10);
        assert_eq!(plot_rows(2 * PLOT_POINTS).count(), 2 * PLOT_POINTS);
        let n = plot_rows(2 * PLOT_POINTS + 1).count();
        assert!((PLOT_POINTS..=2 * PLOT_POINTS).contains(&n), "{n}");
        let n = plot_rows(1_000_003).count();
        assert!((PLOT_POINTS..=2 * PLOT_POINTS).contains(&n), "{n}");
    }
}
