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
//!
//! # Layout
//! Here the configuration and input types; `collector` (the sink), `dist` (exact
//! distributions), `report` (the report's data), `output` (verdict and renderings),
//! `isr_count` (the independent count and the cross-check).

mod collector;
mod dist;
mod isr_count;
mod output;
mod report;

pub use collector::BudgetCollector;
use dist::Dist;
pub use isr_count::{cross_check, isr_cycles_from_instructions, IsrCount, IsrCounter};
pub use output::write_atomic;
pub(crate) use output::temp_beside;
pub use report::{Bin, BudgetReport, FunctionProfile, Histogram, LineProfile, PathReport, RuleReport, Samples, Share, Stats, Worst};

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
