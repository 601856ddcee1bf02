//! The budget report's data: statistics, histograms, paths, profiles, rule counts and
//! samples ([`BudgetReport`] and its parts; serde-serializable).

use super::*;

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
