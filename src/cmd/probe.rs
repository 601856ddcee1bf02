//! `c40emu run --probe SYMBOL[:f|i|u|x]… [--probe-at PC|SYMBOL] [--probe-on-change]`: watch
//! a kernel's globals without changing its code (the report plots the error signal e(k),
//! which no printed kernel stores): their values at every ISR exit (or after every execution
//! of the instruction at `--probe-at`) go to `probes.csv` with the emulated time, and (unless
//! `--no-plots`) `probes.png`/`.svg`.
//!
//! How: through the chip's trace/observer path (the emulator is not changed for this). A
//! [`ChipTrace`] is attached with its data-access window (`ChipTrace::dsplink`, the range
//! whose CPU data accesses the chip reports as `Dsplink` events with their values) widened
//! to the probed words; the probe sink follows every read and write of them, and takes a row
//! at each `Reti` event (or `Instr` at the chosen PC). A probed word starts at its `.cinit`
//! value (0 without one). Cost: with a trace attached the chip steps every instruction it
//! does not fast-forward (about 1.3× the run time of an untraced run). When `--trace` is
//! given as well, its `Dsplink` events cover the same widened window.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

use c40_emulator::chip::ChipTrace;
use c40_loader::coff::Coff;
use c40_traces::{Dir, Event, Shared, Sink, Tracer};

/// Points kept for the plot (rows beyond are thinned evenly; the CSV has all of them).
const PLOT_POINTS: usize = 20_000;
/// Words a probe window may span (the probed globals' lowest to highest address).
const MAX_SPAN: u32 = 1 << 20;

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

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fmt {
    F,
    I,
    U,
    X,
}

struct Probe {
    name: String,
    addr: u32,
    fmt: Fmt,
}

/// The sink: current word of each probe, rows to a temporary CSV.
pub struct ProbeSink {
    probes: Vec<Probe>,
    cur: Vec<u32>,
    last: Option<Vec<u32>>,
    at_pc: Option<u32>,
    on_change: bool,
    out: Option<BufWriter<File>>,
    tmp: PathBuf,
    dest: PathBuf,
    rows: u64,
    stride: u64,
    plot: Vec<(f64, Vec<f64>)>,
    error: Option<std::io::Error>,
}

fn value(w: u32, f: Fmt) -> f64 {
    match f {
        Fmt::F => c40_emulator::float::F40::from_single(w).to_f64(),
        Fmt::I => w as i32 as f64,
        Fmt::U | Fmt::X => w as f64,
    }
}

fn text(w: u32, f: Fmt) -> String {
    match f {
        Fmt::F => format!("{}", c40_emulator::float::F40::from_single(w).to_f64() as f32),
        Fmt::I => (w as i32).to_string(),
        Fmt::U => w.to_string(),
        Fmt::X => format!("0x{w:08X}"),
    }
}

impl ProbeSink {
    fn row(&mut self, cycle: u64) {
        if self.on_change && self.last.as_ref() == Some(&self.cur) {
            return;
        }
        self.last = Some(self.cur.clone());
        let t = cycle as f64 / 25.0e6;
        if let Some(o) = self.out.as_mut() {
            let mut line = format!("{cycle},{t}");
            for (p, w) in self.probes.iter().zip(&self.cur) {
                line.push(',');
                line.push_str(&text(*w, p.fmt));
            }
            line.push('\n');
            if let Err(e) = o.write_all(line.as_bytes()) {
                self.error.get_or_insert(e);
                self.out = None;
            }
        }
        // The plot keeps every `stride`-th row; when it holds twice its budget, every other
        // point goes and the stride doubles (bounded memory, evenly thinned).
        if self.rows % self.stride == 0 {
            let vals = self.probes.iter().zip(&self.cur).map(|(p, w)| value(*w, p.fmt)).collect();
            self.plot.push((t, vals));
            if self.plot.len() > 2 * PLOT_POINTS {
                let mut k = 0;
                self.plot.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.stride *= 2;
            }
        }
        self.rows += 1;
    }
}

impl Sink for ProbeSink {
    fn event(&mut self, e: &Event) {
        match e {
            Event::Dsplink(d) => {
                for (p, c) in self.probes.iter().zip(self.cur.iter_mut()) {
                    if p.addr == d.addr && (d.dir == Dir::Write || d.dir == Dir::Read) {
                        *c = d.value;
                    }
                }
            }
            Event::Reti(r) if self.at_pc.is_none() => self.row(r.cycle),
            Event::Instr(i) if self.at_pc == Some(i.pc) => self.row(i.cycle + u64::from(i.cycles)),
            _ => {}
        }
    }
    fn finish(&mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        if let Some(mut o) = self.out.take() {
            o.flush()?;
            drop(o);
            std::fs::rename(&self.tmp, &self.dest)?;
        }
        Ok(())
    }
}

impl Drop for ProbeSink {
    fn drop(&mut self) {
        if self.out.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

fn find_symbol<'a>(coff: &'a Coff, name: &str) -> Option<&'a c40_loader::coff::symbol::Symbol> {
    coff.symbols
        .iter()
        .find(|s| s.name == name)
        .or_else(|| coff.symbols.iter().find(|s| s.name == format!("_{name}")))
        .or_else(|| name.strip_prefix('_').and_then(|n| coff.symbols.iter().find(|s| s.name == n)))
}

/// The word `.cinit` initializes `addr` with, if any.
fn cinit_word(coff: &Coff, addr: u32) -> Option<u32> {
    let d = &coff.sections.iter().find(|s| s.name == ".cinit")?.data;
    let mut i = 0usize;
    while i + 1 < d.len() && d[i] != 0 {
        let (n, base) = (d[i] as usize, d[i + 1]);
        if addr >= base && ((addr - base) as usize) < n && i + 2 + n <= d.len() {
            return Some(d[i + 2 + (addr - base) as usize]);
        }
        i += 2 + n;
    }
    None
}

/// The probe sink for `a` on `coff`, writing `out/probes.csv`, and the address window it
/// needs; `None` when no probe was asked for.
pub fn build(a: &ProbeArgs, coff: &Coff, out: &Path) -> Result<Option<(Shared<ProbeSink>, Range<u32>)>, String> {
    if a.probe.is_empty() {
        return Ok(None);
    }
    let mut probes = Vec::new();
    for spec in &a.probe {
        let (lhs, fmt) = match spec.rsplit_once(':') {
            Some((l, f)) => (l, Some(f)),
            None => (spec.as_str(), None),
        };
        let (name, index) = match lhs.split_once('[') {
            Some((n, rest)) => {
                let k = rest.trim_end_matches(']').trim().parse::<u32>().map_err(|_| format!("--probe {spec}: bad index"))?;
                (n.trim(), k)
            }
            None => (lhs.trim(), 0),
        };
        let sym = find_symbol(coff, name).ok_or_else(|| format!("--probe {spec}: no symbol `{name}` (nor `_{name}`) in the executable"))?;
        let basic = sym.typ & 0xF;
        let fmt = match fmt {
            Some("f") => Fmt::F,
            Some("i") => Fmt::I,
            Some("u") => Fmt::U,
            Some("x") => Fmt::X,
            Some(o) => return Err(format!("--probe {spec}: format `{o}` is not f, i, u or x")),
            None if (2..=5).contains(&basic) || (12..=15).contains(&basic) => Fmt::I,
            None => Fmt::F,
        };
        probes.push(Probe { name: if index > 0 { format!("{name}[{index}]") } else { name.trim_start_matches('_').to_string() }, addr: sym.value.wrapping_add(index), fmt });
    }
    let lo = probes.iter().map(|p| p.addr).min().unwrap_or(0);
    let hi = probes.iter().map(|p| p.addr).max().unwrap_or(0);
    if hi - lo >= MAX_SPAN {
        return Err(format!("--probe: the probed words span 0x{lo:08X}..0x{hi:08X}, more than {MAX_SPAN} words"));
    }
    let at_pc = match &a.probe_at {
        None => None,
        Some(s) => Some(match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
            Some(h) => u32::from_str_radix(h, 16).map_err(|_| format!("--probe-at {s}: not a hex address"))?,
            None => find_symbol(coff, s).ok_or_else(|| format!("--probe-at {s}: no symbol `{s}` and not 0x…"))?.value,
        }),
    };
    std::fs::create_dir_all(out).map_err(|e| format!("--probe: {}: {e}", out.display()))?;
    let dest = out.join("probes.csv");
    let tmp = out.join(format!(".probes.csv.{}.tmp", std::process::id()));
    let mut w = BufWriter::new(File::create(&tmp).map_err(|e| format!("--probe: {}: {e}", tmp.display()))?);
    let header = std::iter::once("cycle,t_s".to_string()).chain(probes.iter().map(|p| p.name.clone())).collect::<Vec<_>>().join(",");
    writeln!(w, "{header}").map_err(|e| format!("--probe: {e}"))?;
    let cur = probes.iter().map(|p| cinit_word(coff, p.addr).unwrap_or(0)).collect();
    let sink = ProbeSink { probes, cur, last: None, at_pc, on_change: a.probe_on_change, out: Some(w), tmp, dest, rows: 0, stride: 1, plot: Vec::new(), error: None };
    Ok(Some((Shared::new(sink), lo..hi + 1)))
}

/// Adds the probe sink to the run's trace (or attaches a minimal one that keeps idle
/// fast-forward), widening its data-access window to cover `window`.
pub fn attach(trace: Option<ChipTrace>, sink: Shared<ProbeSink>, window: Range<u32>) -> ChipTrace {
    let mut t = trace.unwrap_or_else(|| {
        let mut t = ChipTrace::new(Tracer::new());
        t.keep_fast_forward = true;
        t
    });
    t.dsplink = Some(match t.dsplink.take() {
        None => window,
        Some(r) => r.start.min(window.start)..r.end.max(window.end),
    });
    t.tracer.add(sink);
    t
}

/// After the run: the plot of the probes (one panel each), if asked; returns the files.
pub fn finish(sink: &Shared<ProbeSink>, out: &Path, plots: bool) -> Result<Vec<PathBuf>, String> {
    let s = sink.0.borrow();
    let mut files = vec![s.dest.clone()];
    if plots && !s.plot.is_empty() {
        use c40_loader::host::plot::{render_png, render_svg, Figure, Panel};
        let panels = s
            .probes
            .iter()
            .enumerate()
            .map(|(k, p)| Panel::line(format!("{} at 0x{:08X}", p.name, p.addr), p.name.clone(), s.plot.iter().map(|(t, v)| (*t, v[k])).collect()))
            .collect();
        let what = if s.at_pc.is_some() { "after the probed instruction" } else { "at ISR exits" };
        let fig = Figure { stem: "probes".into(), title: format!("probed globals {what} ({} rows)", s.rows), panels };
        for (ext, bytes) in [("png", render_png(&fig)?), ("svg", render_svg(&fig)?.into_bytes())] {
            let p = out.join(format!("probes.{ext}"));
            c40_loader::coff::write_file_atomic(&p, &bytes).map_err(|e| format!("{}: {e}", p.display()))?;
            files.push(p);
        }
    }
    Ok(files)
}

/// Rows written (for the console).
pub fn rows(sink: &Shared<ProbeSink>) -> u64 {
    sink.0.borrow().rows
}
