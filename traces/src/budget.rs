//! Cycle-budget report: how long each ISR invocation waited and ran, against the sample
//! period, with a profile of where the cycles went.
//!
//! # Inputs
//! [`BudgetCollector`] is a [`Sink`]: put it on the [`Tracer`](crate::Tracer) (borrowed,
//! `tracer.add(&mut collector)`) with no filter, then call [`BudgetCollector::report`].
//! It reads:
//! - [`IrqTaken`] (`asserted` = latency start), the first [`Instr`] after it (the ISR's
//!   first instruction) and [`Reti`] (`cycle` = first cycle after the ISR);
//! - every [`Instr`] for the profile (its `cycles` are charged to the function and source
//!   line containing its PC) and for the pipeline rules (`rule`, `stall`);
//! - [`DmSample`] / [`DmLost`] to count samples when the board's counters are not given;
//! - the events the [`PathRule`] looks at.
//!
//! Configuration ([`BudgetConfig`], plain data): the sample period in cycles (6250 = 4 kHz
//! on a 50 MHz C40, cycles = H1 = 40 ns), the vectors to measure, functions as
//! `(name, start, end)` with `end` **exclusive** (start + size), a line table
//! `(addr, file, line)` (an entry covers its address up to the next entry's, and not past
//! the end of the function holding it), the function names whose share of the worst
//! invocation is wanted ("DIV_F40", "_sqrt"), the pipeline-rule table (id, name,
//! confirmed) and the two path names.
//!
//! # Definitions (all in cycles)
//! - latency = first ISR instruction − asserted; service = RETI − first instruction;
//!   response = RETI − asserted = latency + service.
//! - percentiles are nearest-rank: p-th = the value of rank ⌈p/100 · n⌉ (1-based) in
//!   sorted order (p50 of 5 values is the 3rd, p99 of 5 is the 5th). They are exact: the
//!   distributions are kept as value → count maps (memory grows with distinct values, not
//!   with invocations).
//! - histogram: bins `[lo, hi)` of width `bin_cycles` (default ⌈(max − min + 1)/20⌉),
//!   aligned to multiples of the width, from the bin holding the minimum to the bin holding
//!   the maximum, empty bins included.
//! - overrun: an invocation whose response exceeds the period. headroom = period − worst
//!   response (negative when over); headroom % = headroom / period.
//! - the worst invocation is the one with the largest response (the first of equals); its
//!   per-function cycles are self cycles by PC range (a callee's cycles are its own, not
//!   the caller's), shares are of its service cycles.
//! - nesting: an interrupt taken inside an ISR is its own invocation (if its vector is
//!   measured); its cycles also count in the outer invocation's service time and profile.
//!
//! # Outputs
//! [`BudgetReport`] (serde-serializable): JSON, a text table, an SVG histogram (written
//! by hand: no plotting library, no fonts), chosen by file extension in [`BudgetReport::write`].
//! [`BudgetReport::fail_over_budget`] is the `--fail-over-budget` verdict.
//!
//! [`isr_cycles_from_instructions`] counts ISR cycles again from the instruction events
//! alone, and [`cross_check`] compares the two.

use crate::event::*;
use crate::tracer::Sink;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write as _;
use std::io;
use std::ops::Range;
use std::path::Path;

/// One entry of the caller's pipeline-rule table.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleInfo {
    pub id: u16,
    pub name: String,
    /// True if the rule was confirmed against TI's documentation or hardware.
    pub confirmed: bool,
}

/// A figure from outside the run to set beside its ISR cycles (the report's DB40 `?clk`
/// for the 2-DOF ISR), with the lines that say how the two compare.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ReferenceFigure {
    /// Where it comes from and what it counted.
    pub what: String,
    pub cycles: u64,
    /// How it compares (units, what was measured, what the measurement could not see).
    pub notes: Vec<String>,
}

/// The reference figure beside this run's service cycles: every invocation, and the first
/// path's (the invocations the [`PathRule`] picked, e.g. the identification code).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReferenceComparison {
    pub figure: ReferenceFigure,
    pub service: Stats,
    pub path: String,
    pub path_service: Stats,
    /// Fraction (0..1) of the path's invocations whose service is at most the figure.
    pub path_at_or_below: f64,
}

/// A fact the report's numbers rest on, labelled as the reference files label them
/// (`[Q]` quoted, `[D]` derived, `[I]` inferred, `[U]` unverified).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fact {
    pub label: String,
    pub text: String,
}

/// Plain-data configuration of a budget report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BudgetConfig {
    /// The sample period: 6250 cycles at 4 kHz on a 50 MHz C40.
    pub period_cycles: u64,
    /// Nanoseconds per counted cycle (40 for H1 on a 50 MHz C40).
    pub cycle_ns: f64,
    /// What a cycle is, for the reader.
    pub clock: String,
    /// Vectors measured; empty = all.
    pub vectors: Vec<u8>,
    /// Histogram bin width; `None` = about 20 bins.
    pub bin_cycles: Option<u64>,
    /// `(name, start, end)`, `end` exclusive.
    pub functions: Vec<(String, u32, u32)>,
    /// `(addr, file, line)`.
    pub lines: Vec<(u32, String, u32)>,
    /// Functions whose share of the worst invocation is reported by name.
    pub named: Vec<String>,
    pub rules: Vec<RuleInfo>,
    /// Names of the path where the [`PathRule`] held, and of the other one.
    pub path_names: [String; 2],
    /// Keep a record of every invocation (for [`cross_check`]); memory grows with the run.
    pub keep_invocations: bool,
    /// A figure to compare the ISR's cycles with (text and JSON: `reference`).
    pub reference: Option<ReferenceFigure>,
}

impl Default for BudgetConfig {
    fn default() -> Self {
        BudgetConfig {
            period_cycles: 6250,
            cycle_ns: 40.0,
            clock: "H1 (CLKIN/2), 40 ns at 50 MHz CLKIN".into(),
            vectors: Vec::new(),
            bin_cycles: None,
            functions: Vec::new(),
            lines: Vec::new(),
            named: Vec::new(),
            rules: Vec::new(),
            path_names: ["identification".into(), "filter only".into()],
            keep_invocations: false,
            reference: None,
        }
    }
}

impl BudgetConfig {
    /// The period for a sample rate (Hz) at an H1 frequency (Hz), rounded down: 4 kHz at
    /// 25 MHz H1 gives 6250.
    pub fn period_for(h1_hz: u64, sample_hz: u64) -> u64 {
        h1_hz / sample_hz.max(1)
    }
}

/// Which invocations took the "first" path (e.g. ran the identification code).
pub enum PathRule {
    /// No split: every invocation is on the second path.
    None,
    /// The invocation executed an instruction in one of these ranges.
    Executed(Vec<Range<u32>>),
    /// The invocation wrote a value different from the one last seen (written or read)
    /// at an address in these ranges (e.g. a symbol's storage). The first write to an
    /// address never seen before counts as a change.
    ValueChanged(Vec<Range<u32>>),
    /// Any caller test, called on every event inside an invocation.
    Custom(Box<dyn FnMut(&Event) -> bool>),
}

impl PathRule {
    /// [`PathRule::Executed`] with one range (e.g. a function's `start..end`).
    pub fn executed_in(r: Range<u32>) -> PathRule {
        PathRule::Executed(vec![r])
    }
    /// [`PathRule::ValueChanged`] with one range (e.g. a symbol's storage).
    pub fn value_changed_in(r: Range<u32>) -> PathRule {
        PathRule::ValueChanged(vec![r])
    }
}

/// Counters the board keeps (they override the counts from events).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BoardCounters {
    /// Samples converted.
    pub samples: u64,
    /// Samples read after their deadline but not lost.
    pub late: u64,
    /// Samples overwritten before they were read.
    pub lost: u64,
}

/// One finished invocation (kept when [`BudgetConfig::keep_invocations`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Invocation {
    pub n: u64,
    pub vector: u8,
    pub asserted: Cycle,
    pub taken: Cycle,
    pub first: Cycle,
    pub reti: Cycle,
    /// True if the [`PathRule`] held.
    pub path0: bool,
}

impl Invocation {
    pub fn latency(&self) -> u64 {
        self.first.saturating_sub(self.asserted)
    }
    pub fn service(&self) -> u64 {
        self.reti.saturating_sub(self.first)
    }
    pub fn response(&self) -> u64 {
        self.reti.saturating_sub(self.asserted)
    }
}

/// An exact distribution: value → count.
#[derive(Clone, Debug, Default)]
struct Dist {
    m: BTreeMap<u64, u64>,
    n: u64,
    sum: u128,
}

impl Dist {
    fn add(&mut self, v: u64) {
        *self.m.entry(v).or_default() += 1;
        self.n += 1;
        self.sum += v as u128;
    }

    fn rank(&self, r: u64) -> u64 {
        let mut seen = 0;
        for (&v, &c) in &self.m {
            seen += c;
            if seen >= r {
                return v;
            }
        }
        0
    }

    fn percentile(&self, p: f64) -> u64 {
        if self.n == 0 {
            return 0;
        }
        let r = ((p / 100.0) * self.n as f64).ceil().max(1.0) as u64;
        self.rank(r.min(self.n))
    }

    fn stats(&self) -> Stats {
        if self.n == 0 {
            return Stats::default();
        }
        Stats {
            count: self.n,
            min: *self.m.keys().next().unwrap_or(&0),
            mean: self.sum as f64 / self.n as f64,
            p50: self.percentile(50.0),
            p99: self.percentile(99.0),
            max: *self.m.keys().next_back().unwrap_or(&0),
        }
    }

    fn histogram(&self, bin: Option<u64>) -> Histogram {
        let (Some((&min, _)), Some((&max, _))) = (self.m.iter().next(), self.m.iter().next_back())
        else {
            return Histogram {
                bin_cycles: bin.unwrap_or(1).max(1),
                bins: Vec::new(),
            };
        };
        let w = bin.unwrap_or_else(|| (max - min + 1).div_ceil(20)).max(1);
        let lo0 = min / w * w;
        let nb = (max / w - min / w + 1) as usize;
        let mut bins: Vec<Bin> = (0..nb)
            .map(|i| Bin {
                lo: lo0 + i as u64 * w,
                hi: lo0 + (i as u64 + 1) * w,
                count: 0,
            })
            .collect();
        for (&v, &c) in &self.m {
            bins[((v - lo0) / w) as usize].count += c;
        }
        Histogram {
            bin_cycles: w,
            bins,
        }
    }
}

/// Summary statistics of a distribution (all 0 when `count` is 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    pub count: u64,
    pub min: u64,
    pub mean: f64,
    pub p50: u64,
    pub p99: u64,
    pub max: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Bin {
    /// Inclusive.
    pub lo: u64,
    /// Exclusive.
    pub hi: u64,
    pub count: u64,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Histogram {
    pub bin_cycles: u64,
    pub bins: Vec<Bin>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathReport {
    pub name: String,
    pub invocations: u64,
    pub latency: Stats,
    pub service: Stats,
    pub response: Stats,
    pub overruns: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Share {
    pub name: String,
    pub cycles: u64,
    /// Fraction (0..1) of the worst invocation's service cycles.
    pub share: f64,
    /// False for a name the function table does not have.
    pub known: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Worst {
    pub n: u64,
    pub vector: u8,
    pub asserted: Cycle,
    pub first: Cycle,
    pub reti: Cycle,
    pub latency: u64,
    pub service: u64,
    pub response: u64,
    pub path: String,
    /// Every function with cycles in this invocation, most cycles first;
    /// "(other)" for PCs outside the function table.
    pub functions: Vec<Share>,
    /// The configured names, in the configured order.
    pub named: Vec<Share>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FunctionProfile {
    pub name: String,
    pub start: u32,
    pub end: u32,
    pub cycles: u64,
    pub isr_cycles: u64,
    pub instructions: u64,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LineProfile {
    pub file: String,
    pub line: u32,
    pub addr: u32,
    pub cycles: u64,
    pub isr_cycles: u64,
    pub instructions: u64,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RuleReport {
    pub id: u16,
    pub name: String,
    pub confirmed: bool,
    /// Instructions the rule applied to, and the stall cycles it added (whole run).
    pub hits: u64,
    pub cycles: u64,
    /// The same inside ISR invocations.
    pub isr_hits: u64,
    pub isr_cycles: u64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Samples {
    pub converted: u64,
    pub late: u64,
    pub lost: u64,
    /// Of `late` and `lost`: those that happened while no ISR invocation was open (counted
    /// from the DmSample/DmLost events). Not overruns: the program had interrupts disabled
    /// or IIOF masked (the seed kernels' main loop sends its arrays under INT_DISABLE), or
    /// its ISR returned without reading the sample.
    pub late_isr_idle: u64,
    pub lost_isr_idle: u64,
    /// "board" (counters passed in) or "events" (counted from DmSample/DmLost).
    pub source: &'static str,
}

impl Samples {
    /// Late samples whose interrupt came while an ISR was still running.
    pub fn late_in_isr(&self) -> u64 {
        self.late.saturating_sub(self.late_isr_idle)
    }
    /// Lost samples overwritten while an ISR was still running.
    pub fn lost_in_isr(&self) -> u64 {
        self.lost.saturating_sub(self.lost_isr_idle)
    }
}

/// The report. Every number is in the cycles named by `clock`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BudgetReport {
    pub clock: String,
    pub cycle_ns: f64,
    pub period_cycles: u64,
    pub vectors: Vec<u8>,
    pub invocations: u64,
    /// Invocations still open when the stream ended (not in the statistics).
    pub unfinished: u64,
    pub latency: Stats,
    pub service: Stats,
    pub response: Stats,
    pub latency_histogram: Histogram,
    pub service_histogram: Histogram,
    pub paths: Vec<PathReport>,
    pub overruns: u64,
    /// period − worst response (negative when over budget).
    pub headroom_cycles: i64,
    pub headroom_pct: f64,
    /// Mean response / period, in percent.
    pub mean_load_pct: f64,
    pub samples: Samples,
    pub worst: Option<Worst>,
    pub instructions: u64,
    pub instruction_cycles: u64,
    pub isr_instruction_cycles: u64,
    pub functions: Vec<FunctionProfile>,
    pub lines: Vec<LineProfile>,
    pub rules: Vec<RuleReport>,
    pub reference: Option<ReferenceComparison>,
    /// Facts the wait states and cycle counts rest on (the caller adds them, e.g. the
    /// memory-interface decode in force), each with its label.
    pub facts: Vec<Fact>,
}

#[derive(Clone, Debug)]
struct Open {
    n: u64,
    vector: u8,
    counted: bool,
    asserted: Cycle,
    taken: Cycle,
    first: Option<Cycle>,
    path0: bool,
}

#[derive(Clone, Copy, Default)]
struct Prof {
    cycles: u64,
    isr: u64,
    n: u64,
}

#[derive(Clone, Copy, Default)]
struct RuleCount {
    hits: u64,
    cycles: u64,
    isr_hits: u64,
    isr_cycles: u64,
}

const MAX_NEST: usize = 64;

/// Collects the budget from the event stream (a [`Sink`]). Memory: fixed tables sized by
/// the function and line tables, plus value → count maps (see the module docs).
pub struct BudgetCollector {
    cfg: BudgetConfig,
    rule: PathRule,
    known: HashMap<u32, u32>,
    /// Function table sorted by start; index = position.
    funcs: Vec<(u32, u32)>,
    func_order: Vec<usize>,
    /// Line table sorted by address, with the end of each entry's extent.
    lines: Vec<(u32, u32)>,
    line_order: Vec<usize>,
    fprof: Vec<Prof>,
    lprof: Vec<Prof>,
    /// Self cycles per function (+1 for "other") of the open outermost invocation.
    cur: Vec<u64>,
    worst: Option<(Invocation, Vec<u64>)>,
    stack: Vec<Open>,
    taken: u64,
    latency: Dist,
    service: Dist,
    response: Dist,
    path: [(Dist, Dist, Dist); 2],
    overruns: [u64; 2],
    samples: u64,
    lost: u64,
    late: u64,
    lost_idle: u64,
    late_idle: u64,
    /// (taken, RETI) of the last outermost invocation that ended.
    last_closed: Option<(u64, u64)>,
    instructions: u64,
    icycles: u64,
    isr_icycles: u64,
    rules: BTreeMap<u16, RuleCount>,
    log: Vec<Invocation>,
}

impl BudgetCollector {
    pub fn new(cfg: BudgetConfig, rule: PathRule) -> Self {
        let mut func_order: Vec<usize> = (0..cfg.functions.len()).collect();
        func_order.sort_by_key(|&i| (cfg.functions[i].1, cfg.functions[i].2));
        let funcs: Vec<(u32, u32)> = func_order
            .iter()
            .map(|&i| (cfg.functions[i].1, cfg.functions[i].2))
            .collect();
        let mut line_order: Vec<usize> = (0..cfg.lines.len()).collect();
        line_order.sort_by_key(|&i| cfg.lines[i].0);
        let starts: Vec<u32> = line_order.iter().map(|&i| cfg.lines[i].0).collect();
        let lines = starts
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                let mut end = starts.get(k + 1).copied().unwrap_or(u32::MAX);
                if let Some(f) = find(&funcs, a) {
                    end = end.min(funcs[f].1);
                }
                (a, end)
            })
            .collect();
        let nf = funcs.len();
        let nl = cfg.lines.len();
        BudgetCollector {
            cfg,
            rule,
            known: HashMap::new(),
            funcs,
            func_order,
            lines,
            line_order,
            fprof: vec![Prof::default(); nf],
            lprof: vec![Prof::default(); nl],
            cur: vec![0; nf + 1],
            worst: None,
            stack: Vec::with_capacity(8),
            taken: 0,
            latency: Dist::default(),
            service: Dist::default(),
            response: Dist::default(),
            path: Default::default(),
            overruns: [0; 2],
            samples: 0,
            lost: 0,
            late: 0,
            lost_idle: 0,
            late_idle: 0,
            last_closed: None,
            instructions: 0,
            icycles: 0,
            isr_icycles: 0,
            rules: BTreeMap::new(),
            log: Vec::new(),
        }
    }

    /// Finished invocations, if [`BudgetConfig::keep_invocations`] was set.
    pub fn invocations(&self) -> &[Invocation] {
        &self.log
    }

    fn measured(&self, v: u8) -> bool {
        self.cfg.vectors.is_empty() || self.cfg.vectors.contains(&v)
    }

    fn path_hit(&mut self, e: &Event) -> bool {
        match &mut self.rule {
            PathRule::None => false,
            PathRule::Executed(r) => match e {
                Event::Instr(i) => r.iter().any(|r| r.contains(&i.pc)),
                _ => false,
            },
            PathRule::ValueChanged(r) => match e {
                Event::Bus(b) if r.iter().any(|r| r.contains(&b.addr)) => {
                    let prev = self.known.insert(b.addr, b.value);
                    b.dir == Dir::Write && prev != Some(b.value)
                }
                _ => false,
            },
            PathRule::Custom(f) => f(e),
        }
    }

    /// Values seen outside invocations still set the baseline for `ValueChanged`.
    fn observe(&mut self, e: &Event) {
        if let (PathRule::ValueChanged(r), Event::Bus(b)) = (&self.rule, e) {
            if r.iter().any(|r| r.contains(&b.addr)) {
                self.known.insert(b.addr, b.value);
            }
        }
    }

    fn instr(&mut self, i: &Instr) {
        let in_isr = !self.stack.is_empty();
        self.instructions += 1;
        let c = i.cycles as u64;
        self.icycles += c;
        if in_isr {
            self.isr_icycles += c;
        }
        let f = find(&self.funcs, i.pc);
        if let Some(f) = f {
            let p = &mut self.fprof[f];
            p.cycles += c;
            p.n += 1;
            if in_isr {
                p.isr += c;
            }
        }
        if let Some(l) = find(&self.lines, i.pc) {
            let p = &mut self.lprof[l];
            p.cycles += c;
            p.n += 1;
            if in_isr {
                p.isr += c;
            }
        }
        if in_isr {
            let k = f.unwrap_or(self.funcs.len());
            self.cur[k] += c;
        }
        if i.rule != NO_RULE {
            let r = self.rules.entry(i.rule).or_default();
            r.hits += 1;
            r.cycles += i.stall as u64;
            if in_isr {
                r.isr_hits += 1;
                r.isr_cycles += i.stall as u64;
            }
        }
        if let Some(top) = self.stack.last_mut() {
            if top.first.is_none() {
                top.first = Some(i.cycle);
            }
        }
    }

    fn reti(&mut self, r: &Reti) {
        let Some(o) = self.stack.pop() else { return };
        if self.stack.is_empty() {
            self.last_closed = Some((o.taken, r.cycle));
        }
        let first = o.first.unwrap_or(r.cycle);
        let inv = Invocation {
            n: o.n,
            vector: o.vector,
            asserted: o.asserted,
            taken: o.taken,
            first,
            reti: r.cycle,
            path0: o.path0,
        };
        // The outer invocation also took this one's path (it contains it).
        if o.path0 {
            if let Some(outer) = self.stack.last_mut() {
                outer.path0 = true;
            }
        }
        if o.counted {
            let (l, s, rs) = (inv.latency(), inv.service(), inv.response());
            self.latency.add(l);
            self.service.add(s);
            self.response.add(rs);
            let p = if inv.path0 { 0 } else { 1 };
            self.path[p].0.add(l);
            self.path[p].1.add(s);
            self.path[p].2.add(rs);
            if rs > self.cfg.period_cycles {
                self.overruns[p] += 1;
            }
            if self.cfg.keep_invocations {
                self.log.push(inv);
            }
            if self.stack.is_empty() && self.worst.as_ref().is_none_or(|(w, _)| rs > w.response()) {
                match &mut self.worst {
                    Some((w, prof)) => {
                        *w = inv;
                        prof.copy_from_slice(&self.cur);
                    }
                    None => self.worst = Some((inv, self.cur.clone())),
                }
            }
        }
        if self.stack.is_empty() {
            self.cur.iter_mut().for_each(|c| *c = 0);
        }
    }

    /// The report, with the board's sample counters if given (else counted from events).
    pub fn report(&self, board: Option<BoardCounters>) -> BudgetReport {
        let cfg = &self.cfg;
        let period = cfg.period_cycles;
        let response = self.response.stats();
        let worst_resp = response.max;
        let headroom = period as i64 - worst_resp as i64;
        let samples = match board {
            Some(b) => Samples {
                converted: b.samples,
                late: b.late,
                lost: b.lost,
                late_isr_idle: self.late_idle.min(b.late),
                lost_isr_idle: self.lost_idle.min(b.lost),
                source: "board",
            },
            None => Samples {
                converted: self.samples,
                late: self.late,
                lost: self.lost,
                late_isr_idle: self.late_idle,
                lost_isr_idle: self.lost_idle,
                source: "events",
            },
        };
        let paths = (0..2)
            .map(|p| PathReport {
                name: cfg.path_names[p].clone(),
                invocations: self.path[p].1.n,
                latency: self.path[p].0.stats(),
                service: self.path[p].1.stats(),
                response: self.path[p].2.stats(),
                overruns: self.overruns[p],
            })
            .collect();
        let fname = |k: usize| -> String {
            if k < self.funcs.len() {
                cfg.functions[self.func_order[k]].0.clone()
            } else {
                "(other)".into()
            }
        };
        let worst = self.worst.as_ref().map(|(w, prof)| {
            let svc = w.service().max(1) as f64;
            let mut functions: Vec<Share> = prof
                .iter()
                .enumerate()
                .filter(|(_, &c)| c > 0)
                .map(|(k, &c)| Share {
                    name: fname(k),
                    cycles: c,
                    share: c as f64 / svc,
                    known: true,
                })
                .collect();
            functions.sort_by(|a, b| b.cycles.cmp(&a.cycles).then(a.name.cmp(&b.name)));
            let named = cfg
                .named
                .iter()
                .map(|n| {
                    let ks: Vec<usize> =
                        (0..self.funcs.len()).filter(|&k| &fname(k) == n).collect();
                    let c: u64 = ks.iter().map(|&k| prof[k]).sum();
                    Share {
                        name: n.clone(),
                        cycles: c,
                        share: c as f64 / svc,
                        known: !ks.is_empty(),
                    }
                })
                .collect();
            Worst {
                n: w.n,
                vector: w.vector,
                asserted: w.asserted,
                first: w.first,
                reti: w.reti,
                latency: w.latency(),
                service: w.service(),
                response: w.response(),
                path: cfg.path_names[if w.path0 { 0 } else { 1 }].clone(),
                functions,
                named,
            }
        });
        let functions = (0..self.funcs.len())
            .map(|k| {
                let (name, start, end) = &cfg.functions[self.func_order[k]];
                let p = self.fprof[k];
                FunctionProfile {
                    name: name.clone(),
                    start: *start,
                    end: *end,
                    cycles: p.cycles,
                    isr_cycles: p.isr,
                    instructions: p.n,
                }
            })
            .collect();
        // One row per source line: a line's code may be in several pieces (a loop's test
        // after its body); `addr` is its lowest address.
        let mut by_line: BTreeMap<(&str, u32), LineProfile> = BTreeMap::new();
        for k in (0..self.lines.len()).filter(|&k| self.lprof[k].n > 0) {
            let (addr, file, line) = &cfg.lines[self.line_order[k]];
            let p = self.lprof[k];
            let e = by_line.entry((file.as_str(), *line)).or_insert_with(|| LineProfile {
                file: file.clone(),
                line: *line,
                addr: *addr,
                cycles: 0,
                isr_cycles: 0,
                instructions: 0,
            });
            e.addr = e.addr.min(*addr);
            e.cycles += p.cycles;
            e.isr_cycles += p.isr;
            e.instructions += p.n;
        }
        let mut lines: Vec<LineProfile> = by_line.into_values().collect();
        lines.sort_by_key(|l| l.addr);
        let rules = self
            .rules
            .iter()
            .map(|(&id, c)| {
                let info = cfg.rules.iter().find(|r| r.id == id);
                RuleReport {
                    id,
                    name: info.map(|r| r.name.clone()).unwrap_or_default(),
                    confirmed: info.is_some_and(|r| r.confirmed),
                    hits: c.hits,
                    cycles: c.cycles,
                    isr_hits: c.isr_hits,
                    isr_cycles: c.isr_cycles,
                }
            })
            .collect();
        BudgetReport {
            clock: cfg.clock.clone(),
            cycle_ns: cfg.cycle_ns,
            period_cycles: period,
            vectors: cfg.vectors.clone(),
            invocations: self.service.n,
            unfinished: self.stack.iter().filter(|o| o.counted).count() as u64,
            latency: self.latency.stats(),
            service: self.service.stats(),
            response,
            latency_histogram: self.latency.histogram(cfg.bin_cycles),
            service_histogram: self.service.histogram(cfg.bin_cycles),
            paths,
            overruns: self.overruns[0] + self.overruns[1],
            headroom_cycles: headroom,
            headroom_pct: if period > 0 {
                100.0 * headroom as f64 / period as f64
            } else {
                0.0
            },
            mean_load_pct: if period > 0 {
                100.0 * response.mean / period as f64
            } else {
                0.0
            },
            samples,
            worst,
            instructions: self.instructions,
            instruction_cycles: self.icycles,
            isr_instruction_cycles: self.isr_icycles,
            functions,
            lines,
            rules,
            reference: cfg.reference.clone().map(|figure| {
                let d = &self.path[0].1;
                let below: u64 = d.m.range(..=figure.cycles).map(|(_, &c)| c).sum();
                ReferenceComparison {
                    service: self.service.stats(),
                    path: cfg.path_names[0].clone(),
                    path_service: d.stats(),
                    path_at_or_below: if d.n > 0 { below as f64 / d.n as f64 } else { 0.0 },
                    figure,
                }
            }),
            facts: Vec::new(),
        }
    }
}

impl BudgetCollector {
    /// Was an ISR invocation running in cycle `c`? Board events can reach the collector
    /// after the CPU events of the same slice, so the last closed invocation counts too.
    fn isr_running_at(&self, c: u64) -> bool {
        if self.stack.first().is_some_and(|o| o.taken <= c) {
            return true;
        }
        self.last_closed.is_some_and(|(a, b)| a <= c && c < b)
    }
}

/// Index of the range in `t` (sorted by start, half-open) containing `a`: the last range
/// starting at or before `a`, if it extends past `a`.
fn find(t: &[(u32, u32)], a: u32) -> Option<usize> {
    let k = t.partition_point(|&(s, _)| s <= a);
    (k > 0 && a < t[k - 1].1).then(|| k - 1)
}

impl Sink for BudgetCollector {
    fn event(&mut self, e: &Event) {
        if !self.stack.is_empty() && self.path_hit(e) {
            if let Some(top) = self.stack.last_mut() {
                top.path0 = true;
            }
        } else if self.stack.is_empty() {
            self.observe(e);
        }
        match e {
            Event::Instr(i) => self.instr(i),
            Event::IrqTaken(t) => {
                let counted = self.measured(t.vector);
                if self.stack.len() < MAX_NEST {
                    self.stack.push(Open {
                        n: self.taken,
                        vector: t.vector,
                        counted,
                        asserted: t.asserted,
                        taken: t.cycle,
                        first: None,
                        path0: false,
                    });
                }
                self.taken += 1;
            }
            Event::Reti(r) => self.reti(r),
            Event::DmSample(d) => {
                self.samples += 1;
                if d.late {
                    self.late += 1;
                    self.late_idle += u64::from(!self.isr_running_at(d.cycle));
                }
            }
            Event::DmLost(l) => {
                self.lost += 1;
                self.lost_idle += u64::from(!self.isr_running_at(l.cycle));
            }
            _ => {}
        }
    }

    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl BudgetReport {
    /// Why the run is over budget: any overrun, late or lost sample, or negative headroom.
    /// Empty when within budget.
    pub fn over_budget_reasons(&self) -> Vec<String> {
        let mut r = Vec::new();
        if self.overruns > 0 {
            r.push(format!(
                "{} of {} invocations overran the {}-cycle period",
                self.overruns, self.invocations, self.period_cycles
            ));
        }
        if self.headroom_cycles < 0 {
            r.push(format!(
                "worst response {} cycles exceeds the {}-cycle period by {}",
                self.response.max, self.period_cycles, -self.headroom_cycles
            ));
        }
        if self.samples.late_in_isr() > 0 {
            r.push(format!("{} samples late while an ISR ran", self.samples.late_in_isr()));
        }
        if self.samples.lost_in_isr() > 0 {
            r.push(format!("{} samples lost while an ISR ran", self.samples.lost_in_isr()));
        }
        r
    }

    /// Samples late or lost while no ISR ran: not a budget overrun, but data the program
    /// did not take (its interrupts were disabled or masked). `None` when there were none.
    pub fn idle_loss_note(&self) -> Option<String> {
        let (late, lost) = (self.samples.late_isr_idle, self.samples.lost_isr_idle);
        (late > 0 || lost > 0).then(|| {
            format!(
                "{lost} samples lost and {late} late while no ISR was running (interrupts disabled \
                 or masked by the program; not an overrun)"
            )
        })
    }

    /// The `--fail-over-budget` verdict: true when the run is over budget.
    pub fn fail_over_budget(&self) -> bool {
        !self.over_budget_reasons().is_empty()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("report serializes")
    }

    fn us(&self, cycles: f64) -> f64 {
        cycles * self.cycle_ns / 1000.0
    }

    /// The human table.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Cycle budget — cycles are {}; sample period {} cycles ({:.3} us)",
            self.clock,
            self.period_cycles,
            self.us(self.period_cycles as f64)
        );
        let vec = if self.vectors.is_empty() {
            "all vectors".to_string()
        } else {
            self.vectors
                .iter()
                .map(|v| format!("0x{v:02x}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "ISR invocations: {} ({vec}), unfinished at end: {}",
            self.invocations, self.unfinished
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<26} {:>9} {:>9} {:>11} {:>9} {:>9} {:>9}",
            "cycles", "count", "min", "mean", "p50", "p99", "max"
        );
        let row = |s: &mut String, name: &str, st: &Stats| {
            let _ = writeln!(
                s,
                "{:<26} {:>9} {:>9} {:>11.2} {:>9} {:>9} {:>9}",
                name, st.count, st.min, st.mean, st.p50, st.p99, st.max
            );
        };
        row(&mut s, "latency", &self.latency);
        row(&mut s, "service (first instr-RETI)", &self.service);
        row(&mut s, "response (assert-RETI)", &self.response);
        for p in &self.paths {
            row(&mut s, &format!("  {} service", p.name), &p.service);
            row(&mut s, &format!("  {} response", p.name), &p.response);
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "budget {} cycles, worst response {} -> headroom {} cycles ({:.1}%), mean load {:.1}%, overruns {}",
            self.period_cycles,
            self.response.max,
            self.headroom_cycles,
            self.headroom_pct,
            self.mean_load_pct,
            self.overruns
        );
        let _ = writeln!(
            s,
            "samples: converted {}, late {}, lost {} (from {}); while no ISR ran: late {}, lost {}",
            self.samples.converted,
            self.samples.late,
            self.samples.lost,
            self.samples.source,
            self.samples.late_isr_idle,
            self.samples.lost_isr_idle
        );
        if let Some(r) = &self.reference {
            let _ = writeln!(s);
            let _ = writeln!(s, "{}: {} cycles", r.figure.what, r.figure.cycles);
            let _ = writeln!(
                s,
                "  this run ({}): every invocation min {} mean {:.2} max {}; {} min {} mean {:.2} max {} ({:.1}% of them at or below {})",
                self.clock,
                r.service.min,
                r.service.mean,
                r.service.max,
                r.path,
                r.path_service.min,
                r.path_service.mean,
                r.path_service.max,
                100.0 * r.path_at_or_below,
                r.figure.cycles
            );
            for n in &r.figure.notes {
                let _ = writeln!(s, "  {n}");
            }
        }
        let h = &self.service_histogram;
        if !h.bins.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(s, "service histogram (bin {} cycles)", h.bin_cycles);
            let top = h.bins.iter().map(|b| b.count).max().unwrap_or(1).max(1);
            for b in &h.bins {
                let bar = (b.count * 40).div_ceil(top) as usize;
                let l = format!(
                    "  {:>8}..{:<8} {:>8} {}",
                    b.lo,
                    b.hi,
                    b.count,
                    "#".repeat(bar)
                );
                let _ = writeln!(s, "{}", l.trim_end());
            }
        }
        if let Some(w) = &self.worst {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "worst invocation #{} (vector 0x{:02x}, asserted at cycle {}): latency {}, service {}, response {}, path {}",
                w.n, w.vector, w.asserted, w.latency, w.service, w.response, w.path
            );
            for f in &w.functions {
                let _ = writeln!(
                    s,
                    "  {:<24} {:>9} {:>7.1}%",
                    f.name,
                    f.cycles,
                    100.0 * f.share
                );
            }
            if !w.named.is_empty() {
                let parts: Vec<String> = w
                    .named
                    .iter()
                    .map(|n| {
                        if n.known {
                            format!("{} {:.1}%", n.name, 100.0 * n.share)
                        } else {
                            format!("{} (not in the symbol table)", n.name)
                        }
                    })
                    .collect();
                let _ = writeln!(s, "  named: {}", parts.join(", "));
            }
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "instructions {}, instruction cycles {} (in ISRs {})",
            self.instructions, self.instruction_cycles, self.isr_instruction_cycles
        );
        if self.functions.iter().any(|f| f.instructions > 0) {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "{:<24} {:>10} {:>10} {:>12} {:>12}",
                "function", "start", "cycles", "isr cycles", "instructions"
            );
            let mut fs: Vec<&FunctionProfile> = self
                .functions
                .iter()
                .filter(|f| f.instructions > 0)
                .collect();
            fs.sort_by_key(|f| std::cmp::Reverse(f.cycles));
            for f in fs {
                let _ = writeln!(
                    s,
                    "{:<24} {:>10} {:>10} {:>12} {:>12}",
                    f.name,
                    format!("{:08x}", f.start),
                    f.cycles,
                    f.isr_cycles,
                    f.instructions
                );
            }
        }
        if !self.lines.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "  {:<30} {:>10} {:>12} {:>12}",
                "source line (top 20)", "cycles", "isr cycles", "instructions"
            );
            let mut ls: Vec<&LineProfile> = self.lines.iter().collect();
            ls.sort_by(|a, b| b.cycles.cmp(&a.cycles).then(a.addr.cmp(&b.addr)));
            for l in ls.iter().take(20) {
                let _ = writeln!(
                    s,
                    "  {:<30} {:>10} {:>12} {:>12}",
                    format!("{}:{}", l.file, l.line),
                    l.cycles,
                    l.isr_cycles,
                    l.instructions
                );
            }
        }
        if !self.rules.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "{:>6} {:<30} {:>9} {:>9} {:>10} {:>9} {:>10}",
                "rule", "name", "confirmed", "hits", "cycles", "isr hits", "isr cycles"
            );
            for r in &self.rules {
                let _ = writeln!(
                    s,
                    "{:>6} {:<30} {:>9} {:>9} {:>10} {:>9} {:>10}",
                    r.id,
                    r.name,
                    if r.confirmed { "yes" } else { "no" },
                    r.hits,
                    r.cycles,
                    r.isr_hits,
                    r.isr_cycles
                );
            }
        }
        if !self.facts.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(s, "what the wait states rest on ([I] inferred, [U] unverified, [D] derived, [Q] quoted):");
            for f in &self.facts {
                let _ = writeln!(s, "  {} {}", f.label, f.text);
            }
        }
        let _ = writeln!(s);
        let reasons = self.over_budget_reasons();
        if reasons.is_empty() {
            let _ = writeln!(s, "verdict: within budget");
        } else {
            let _ = writeln!(s, "verdict: OVER BUDGET: {}", reasons.join("; "));
        }
        if let Some(n) = self.idle_loss_note() {
            let _ = writeln!(s, "note: {n}");
        }
        s
    }

    /// An SVG histogram of service cycles (one `<rect>` per non-empty bin after the white
    /// background), with the period drawn as a red line. Written by hand, text as SVG
    /// `<text>`: no plotting library and no fonts are involved, so the bytes do not depend
    /// on which features of a plotting crate other packages of the build enable.
    pub fn to_svg(&self) -> String {
        const W: f64 = 900.0;
        const H: f64 = 480.0;
        const L: f64 = 72.0; // plot area left
        const R: f64 = 888.0; // right
        const T: f64 = 42.0; // top
        const B: f64 = 428.0; // bottom (x axis)
        let h = &self.service_histogram;
        let xmax = h
            .bins
            .last()
            .map_or(self.period_cycles, |b| b.hi)
            .max(self.period_cycles + self.period_cycles / 20)
            .max(1);
        let xmin = h.bins.first().map_or(0, |b| b.lo.min(self.period_cycles));
        let xmax = xmax.max(xmin + 1);
        let ymax = h.bins.iter().map(|b| b.count).max().unwrap_or(0).max(1);
        let ytop = ymax + ymax / 10 + 1;
        let x = |c: u64| L + (c.saturating_sub(xmin)) as f64 / (xmax - xmin) as f64 * (R - L);
        let y = |n: u64| B - n as f64 / ytop as f64 * (B - T);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\">"
        );
        let _ = writeln!(
            s,
            "<rect x=\"0\" y=\"0\" width=\"{W}\" height=\"{H}\" fill=\"#ffffff\"/>"
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"24\" font-size=\"18\" text-anchor=\"middle\">ISR service cycles ({} invocations, budget {} cycles)</text>",
            W / 2.0,
            self.invocations,
            self.period_cycles
        );
        for b in h.bins.iter().filter(|b| b.count > 0) {
            let (x0, x1, y1) = (x(b.lo), x(b.hi), y(b.count));
            let _ = writeln!(
                s,
                "<rect x=\"{x0:.2}\" y=\"{y1:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#0000ff\" fill-opacity=\"0.6\"><title>[{}, {}) cycles: {}</title></rect>",
                (x1 - x0).max(0.5),
                B - y1,
                b.lo,
                b.hi,
                b.count
            );
        }
        // axes, ticks and labels
        let _ = writeln!(
            s,
            "<path d=\"M{L} {T} L{L} {B} L{R} {B}\" stroke=\"#000000\" fill=\"none\"/>"
        );
        for i in 0..=5u64 {
            let c = xmin + (xmax - xmin) * i / 5;
            let n = ytop * i / 5;
            let _ = writeln!(
                s,
                "<text x=\"{:.2}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{c}</text>",
                x(c),
                B + 16.0
            );
            let _ = writeln!(
                s,
                "<text x=\"{}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"end\">{n}</text>",
                L - 6.0,
                y(n) + 4.0
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"14\" text-anchor=\"middle\">cycles ({})</text>",
            (L + R) / 2.0,
            H - 12.0,
            self.clock
        );
        let _ = writeln!(
            s,
            "<text x=\"16\" y=\"{}\" font-size=\"14\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">invocations</text>",
            (T + B) / 2.0,
            (T + B) / 2.0
        );
        let px = x(self.period_cycles);
        let _ = writeln!(
            s,
            "<path d=\"M{px:.2} {T} L{px:.2} {B}\" stroke=\"#ff0000\" stroke-width=\"2\"/>"
        );
        let _ = writeln!(s, "</svg>");
        s
    }

    /// Write the report, format by extension: `.json`, `.txt`/`.text`, `.svg`.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let body = match ext.as_deref() {
            Some("json") => self.to_json() + "\n",
            Some("txt") | Some("text") => self.to_text(),
            Some("svg") => self.to_svg(),
            _ => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "{}: unknown budget-report format (use .json, .txt or .svg)",
                        path.display()
                    ),
                ))
            }
        };
        write_atomic(path, body.as_bytes())
    }
}

/// ISR cycles counted from instruction events alone (no `IrqTaken`/`Reti`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IsrCount {
    /// Cycle of the ISR's first instruction.
    pub first: Cycle,
    /// End of its last instruction (`cycle + cycles` of the RETI or of its last delay slot).
    pub end: Cycle,
    /// Sum of the `cycles` of its instructions (nested ISRs included).
    pub sum: u64,
    pub instructions: u64,
}

impl IsrCount {
    pub fn span(&self) -> u64 {
        self.end - self.first
    }
}

#[derive(Clone, Copy, Debug)]
struct PendingEnd {
    slots: u8,
    conditional: bool,
    /// PC that follows if the RETI (or its last slot) falls through.
    fall_through: u32,
    end: Cycle,
}

/// Streaming form of [`isr_cycles_from_instructions`] (a [`Sink`]; reads `Instr` only).
#[derive(Clone, Debug, Default)]
pub struct IsrCounter {
    entries: Vec<u32>,
    open: Vec<IsrCount>,
    pending: Option<PendingEnd>,
    done: Vec<IsrCount>,
}

impl IsrCounter {
    /// `entries`: the ISR entry addresses (the vector table's targets, e.g. `c_int04`).
    pub fn new(entries: &[u32]) -> Self {
        IsrCounter {
            entries: entries.to_vec(),
            ..Default::default()
        }
    }

    fn close(&mut self, end: Cycle) {
        if let Some(mut c) = self.open.pop() {
            c.end = end;
            self.done.push(c);
        }
    }

    pub fn instr(&mut self, i: &Instr) {
        // A conditional RETI whose condition we cannot see: it returned if the next
        // instruction is not the one after it.
        if let Some(p) = self.pending {
            if p.slots == 0 {
                self.pending = None;
                if !p.conditional || i.pc != p.fall_through {
                    self.close(p.end);
                }
            }
        }
        if self.entries.contains(&i.pc) {
            self.open.push(IsrCount {
                first: i.cycle,
                ..Default::default()
            });
        }
        if self.open.is_empty() {
            return;
        }
        for c in &mut self.open {
            c.sum += i.cycles as u64;
            c.instructions += 1;
        }
        let end = i.cycle + i.cycles as u64;
        match &mut self.pending {
            Some(p) => {
                p.slots -= 1;
                p.fall_through = i.pc.wrapping_add(1);
                p.end = end;
                if p.slots == 0 && !p.conditional {
                    self.pending = None;
                    self.close(end);
                }
            }
            None => {
                if let Some((slots, uncond)) = reti_word(i.word) {
                    if slots == 0 && uncond {
                        self.close(end);
                    } else {
                        self.pending = Some(PendingEnd {
                            slots,
                            conditional: !uncond,
                            fall_through: i.pc.wrapping_add(1),
                            end,
                        });
                    }
                }
            }
        }
    }

    /// Completed invocations in order of completion (an inner one before its outer one).
    /// A conditional RETI at the very end of the stream is taken as returning.
    pub fn finish_counts(mut self) -> Vec<IsrCount> {
        if let Some(p) = self.pending.take() {
            if p.slots == 0 {
                self.close(p.end);
            }
        }
        self.done
    }

    pub fn counts(&self) -> &[IsrCount] {
        &self.done
    }
}

impl Sink for IsrCounter {
    fn event(&mut self, e: &Event) {
        if let Event::Instr(i) = e {
            self.instr(i);
        }
    }
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Count ISR invocations and their cycles from the instruction events alone: an
/// invocation starts at an instruction whose PC is one of `entries` and ends with the
/// RETIcond that returns (recognised from the word, [`reti_word`]; a RETIcondD after its
/// three delay slots; a conditional one when the next instruction does not fall through).
pub fn isr_cycles_from_instructions<'a>(
    events: impl IntoIterator<Item = &'a Event>,
    entries: &[u32],
) -> Vec<IsrCount> {
    let mut c = IsrCounter::new(entries);
    for e in events {
        c.event(e);
    }
    c.finish_counts()
}

/// Compare the collector's invocations (kept with [`BudgetConfig::keep_invocations`]) with
/// counts from [`isr_cycles_from_instructions`]: same number, and for each (both sorted by
/// first instruction) the same first cycle, `service == span` and `service == sum` (the
/// instructions account for every ISR cycle). Returns the mismatches.
pub fn cross_check(invocations: &[Invocation], counts: &[IsrCount]) -> Result<(), Vec<String>> {
    let mut errs = Vec::new();
    if invocations.len() != counts.len() {
        errs.push(format!(
            "{} invocations in the report, {} counted from instructions",
            invocations.len(),
            counts.len()
        ));
    }
    let mut inv: Vec<&Invocation> = invocations.iter().collect();
    inv.sort_by_key(|i| i.first);
    let mut cnt: Vec<&IsrCount> = counts.iter().collect();
    cnt.sort_by_key(|c| c.first);
    for (i, c) in inv.iter().zip(cnt.iter()) {
        if i.first != c.first {
            errs.push(format!(
                "invocation #{}: first instruction at {} in the report, {} counted",
                i.n, i.first, c.first
            ));
            continue;
        }
        if i.service() != c.span() {
            errs.push(format!(
                "invocation #{}: service {} cycles, instructions span {}",
                i.n,
                i.service(),
                c.span()
            ));
        }
        if i.service() != c.sum {
            errs.push(format!(
                "invocation #{}: service {} cycles, instruction cycles sum to {}",
                i.n,
                i.service(),
                c.sum
            ));
        }
    }
    if errs.is_empty() {
        Ok(())
    } else {
        Err(errs)
    }
}

/// Write `bytes` to `path` atomically: a temporary file beside it, then a rename, so a
/// reader never sees a half-written report.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let r = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let mut d = Dist::default();
        for v in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10] {
            d.add(v);
        }
        assert_eq!(d.percentile(50.0), 5);
        assert_eq!(d.percentile(99.0), 10);
        assert_eq!(d.percentile(10.0), 1);
        assert_eq!(d.percentile(11.0), 2);
    }

    #[test]
    fn find_ranges() {
        let t = [(10, 20), (20, 25), (30, 40)];
        assert_eq!(find(&t, 9), None);
        assert_eq!(find(&t, 10), Some(0));
        assert_eq!(find(&t, 20), Some(1));
        assert_eq!(find(&t, 25), None);
        assert_eq!(find(&t, 39), Some(2));
        assert_eq!(find(&t, 40), None);
    }
}
