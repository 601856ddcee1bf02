//! The trace switches of `run` and `exec` (`c40emu::lab::observe` does the work).

use std::path::PathBuf;

use c40emu::lab::ObserveSpec;

#[derive(clap::Args, Clone, Debug, Default)]
pub struct TraceArgs {
    /// Write an event trace; format by extension: .txt, .jsonl, .vcd, .json (Perfetto).
    #[arg(long = "trace", value_name = "FILE")]
    pub trace: Vec<PathBuf>,
    /// Which events the traces get: cycles=A..B, addr=LO..HI, sym=NAME, isrs=N or isrs=A..B
    /// (comma-separated, all must hold).
    #[arg(long = "trace-filter", value_name = "SPEC")]
    pub trace_filter: Option<String>,
    /// Write the cycle-budget report (.json, .txt or .svg).
    #[arg(long = "budget-report", value_name = "FILE")]
    pub budget_report: Vec<PathBuf>,
    /// Exit non-zero when an ISR invocation overruns the sample period (or a sample is
    /// late or lost while an ISR ran; those lost with interrupts disabled are only reported).
    #[arg(long)]
    pub fail_over_budget: bool,
}

impl TraceArgs {
    /// The switches given, over `o` (lists are added to).
    pub fn apply(&self, o: &mut ObserveSpec) {
        o.trace.extend(self.trace.iter().cloned());
        if self.trace_filter.is_some() {
            o.trace_filter.clone_from(&self.trace_filter);
        }
        o.budget_report.extend(self.budget_report.iter().cloned());
        o.fail_over_budget |= self.fail_over_budget;
    }

    pub fn spec(&self) -> ObserveSpec {
        let mut o = ObserveSpec::default();
        self.apply(&mut o);
        o
    }
}
