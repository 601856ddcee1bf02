//! Probes (`--probe SYMBOL[:f|i|u|x]…`, `--probe-at PC|SYMBOL`, `--probe-on-change`; the
//! description's `probe`): watch a kernel's globals without changing its code (the report
//! plots the error signal e(k), which no printed kernel stores). Their values at every ISR
//! exit (or after every execution of the instruction at `at`) are the outcome's
//! [`ProbeSamples`], with the H1 cycle of each row; `c40emu run` writes them as `probes.csv`
//! and plots them.
//!
//! How: through the chip's trace/observer path (the emulator is not changed for this). A
//! [`ChipTrace`] is attached with its data-access window (`ChipTrace::dsplink`, the range
//! whose CPU data accesses the chip reports as `Dsplink` events with their values) widened
//! to the probed words; the probe sink follows every read and write of them, and takes a row
//! at each `Reti` event (or `Instr` at the chosen PC). A probed word starts at its `.cinit`
//! value (0 without one). Cost: with a trace attached the chip steps every instruction it
//! does not fast-forward (about 1.3× the run time of an untraced run). When `--trace` is
//! given as well, its `Dsplink` events cover the same widened window.
//!
//! Memory is bounded: at most [`MAX_WORDS`] probed words are kept (rows × probes); rows
//! beyond are counted in [`ProbeSamples::dropped`], not kept.

use std::ops::Range;

use c40_emulator::chip::ChipTrace;
use c40_loader::coff::Coff;
use c40_traces::{Dir, Event, Shared, Sink, Tracer};

use super::desc::ProbeSpec;

/// Words a probe window may span (the probed globals' lowest to highest address).
const MAX_SPAN: u32 = 1 << 20;
/// Probed words kept in memory at most (rows × probes; 4 bytes each, plus 8 per row).
pub const MAX_WORDS: usize = 16 << 20;

/// How a probed word is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeFormat {
    /// C40 single-precision float.
    F,
    /// Signed 32-bit integer.
    I,
    /// Unsigned 32-bit integer.
    U,
    /// Hex.
    X,
}

impl ProbeFormat {
    /// The word's value as a number (for plots).
    pub fn value(self, w: u32) -> f64 {
        match self {
            ProbeFormat::F => c40_emulator::float::F40::from_single(w).to_f64(),
            ProbeFormat::I => w as i32 as f64,
            ProbeFormat::U | ProbeFormat::X => w as f64,
        }
    }

    /// The word as `probes.csv` writes it.
    pub fn text(self, w: u32) -> String {
        match self {
            ProbeFormat::F => format!("{}", c40_emulator::float::F40::from_single(w).to_f64() as f32),
            ProbeFormat::I => (w as i32).to_string(),
            ProbeFormat::U => w.to_string(),
            ProbeFormat::X => format!("0x{w:08X}"),
        }
    }
}

/// One probed word.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// `e`, `WW1[3]` (the symbol without its `_`).
    pub name: String,
    pub addr: u32,
    pub format: ProbeFormat,
}

/// The probes of a run, resolved against its executable (before the run).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbePlan {
    pub probes: Vec<Probe>,
    /// Rows after the instruction at this address instead of at ISR exits.
    pub at_pc: Option<u32>,
    pub on_change: bool,
    /// The words' `.cinit` values (0 without one): what they hold before the first write.
    initial: Vec<u32>,
    /// The data-access window the probes need.
    pub window: Range<u32>,
}

/// What the probes saw: one row per ISR exit (or per execution of the `at` instruction;
/// with `on_change`, only rows whose values differ from the row before).
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeSamples {
    pub probes: Vec<Probe>,
    pub at_pc: Option<u32>,
    /// The H1 cycle of each row.
    pub cycles: Vec<u64>,
    /// Row-major: `probes.len()` words per row.
    pub words: Vec<u32>,
    /// Rows not kept (beyond [`MAX_WORDS`]).
    pub dropped: u64,
}

impl ProbeSamples {
    /// Rows kept.
    pub fn rows(&self) -> usize {
        self.cycles.len()
    }

    /// Row `i`'s words, in probe order.
    pub fn row(&self, i: usize) -> &[u32] {
        let n = self.probes.len();
        &self.words[i * n..(i + 1) * n]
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

/// `addr` lies in one of `coff`'s sections (by run address; with `loaded`, only sections
/// with raw data, i.e. words the loader puts in memory).
fn in_section(coff: &Coff, addr: u32, loaded: bool) -> bool {
    coff.sections
        .iter()
        .filter(|s| !loaded || !s.data.is_empty())
        .any(|s| addr >= s.vaddr && u64::from(addr) < u64::from(s.vaddr) + u64::from(s.size))
}

/// Resolves `a`'s probes on `coff`; `None` when no probe was asked for. Errors name the
/// probe (`--probe e:q: format …`, `no symbol …`).
pub fn plan(a: &ProbeSpec, coff: &Coff) -> Result<Option<ProbePlan>, String> {
    if a.symbols.is_empty() {
        if a.at.is_some() || a.on_change {
            return Err("--probe-at and --probe-on-change need --probe SYMBOL".into());
        }
        return Ok(None);
    }
    let mut probes = Vec::new();
    for spec in &a.symbols {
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
        let format = match fmt {
            Some("f") => ProbeFormat::F,
            Some("i") => ProbeFormat::I,
            Some("u") => ProbeFormat::U,
            Some("x") => ProbeFormat::X,
            Some(o) => return Err(format!("--probe {spec}: format `{o}` is not f, i, u or x")),
            // COFF basic types char..long and their unsigned forms.
            None if (2..=5).contains(&basic) || (12..=15).contains(&basic) => ProbeFormat::I,
            None => ProbeFormat::F,
        };
        let shown = if index > 0 { format!("{name}[{index}]") } else { name.trim_start_matches('_').to_string() };
        let addr = sym.value.wrapping_add(index);
        // An element past every section of the program reads nothing the kernel keeps (and
        // may lie outside the board's map): refused here rather than probed as zeros.
        if index > 0 && !in_section(coff, addr, false) {
            return Err(format!("--probe {spec}: 0x{addr:08X} (`{name}` + {index}) is in no section of the executable"));
        }
        probes.push(Probe { name: shown, addr, format });
    }
    let lo = probes.iter().map(|p| p.addr).min().unwrap_or(0);
    let hi = probes.iter().map(|p| p.addr).max().unwrap_or(0);
    if hi - lo >= MAX_SPAN {
        return Err(format!("--probe: the probed words span 0x{lo:08X}..0x{hi:08X}, more than {MAX_SPAN} words"));
    }
    let at_pc = match &a.at {
        None => None,
        Some(s) => Some(match s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
            Some(h) => {
                let pc = u32::from_str_radix(h, 16).map_err(|_| format!("--probe-at {s}: not a hex address"))?;
                // A PC where the program has no code is never executed: no row would be taken.
                if !in_section(coff, pc, true) {
                    return Err(format!("--probe-at {s}: PC 0x{pc:08X} is in no loaded section of the executable (no code there)"));
                }
                pc
            }
            None => find_symbol(coff, s).ok_or_else(|| format!("--probe-at {s}: no symbol `{s}` and not 0x…"))?.value,
        }),
    };
    let initial = probes.iter().map(|p| cinit_word(coff, p.addr).unwrap_or(0)).collect();
    Ok(Some(ProbePlan { probes, at_pc, on_change: a.on_change, initial, window: lo..hi + 1 }))
}

/// The sink: the current word of each probe, the rows so far.
pub struct ProbeSink {
    cur: Vec<u32>,
    last: Option<Vec<u32>>,
    samples: ProbeSamples,
    on_change: bool,
}

impl ProbeSink {
    fn row(&mut self, cycle: u64) {
        if self.on_change && self.last.as_ref() == Some(&self.cur) {
            return;
        }
        self.last = Some(self.cur.clone());
        let s = &mut self.samples;
        if s.words.len() + self.cur.len() > MAX_WORDS {
            s.dropped += 1;
            return;
        }
        s.cycles.push(cycle);
        s.words.extend_from_slice(&self.cur);
    }
}

impl Sink for ProbeSink {
    fn event(&mut self, e: &Event) {
        match e {
            Event::Dsplink(d) => {
                for (p, c) in self.samples.probes.iter().zip(self.cur.iter_mut()) {
                    if p.addr == d.addr && (d.dir == Dir::Write || d.dir == Dir::Read) {
                        *c = d.value;
                    }
                }
            }
            Event::Reti(r) if self.samples.at_pc.is_none() => self.row(r.cycle),
            Event::Instr(i) if self.samples.at_pc == Some(i.pc) => self.row(i.cycle + u64::from(i.cycles)),
            _ => {}
        }
    }
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The sink for `p` (keep a clone to read the samples after the run).
pub fn sink(p: &ProbePlan) -> Shared<ProbeSink> {
    Shared::new(ProbeSink {
        cur: p.initial.clone(),
        last: None,
        samples: ProbeSamples { probes: p.probes.clone(), at_pc: p.at_pc, cycles: Vec::new(), words: Vec::new(), dropped: 0 },
        on_change: p.on_change,
    })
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

/// The samples, after the run (the sink stays empty).
pub fn take(sink: &Shared<ProbeSink>) -> ProbeSamples {
    let mut s = sink.0.borrow_mut();
    let empty = ProbeSamples { probes: s.samples.probes.clone(), at_pc: s.samples.at_pc, cycles: Vec::new(), words: Vec::new(), dropped: 0 };
    std::mem::replace(&mut s.samples, empty)
}
