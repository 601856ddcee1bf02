//! What the chip (`crate::chip`) needs on [`Cpu`] beyond the executor's public API: a
//! cycle-bounded run that stops wherever the world outside the CPU could change what it
//! sees (the loop itself is `cpu::run`, shared with [`Cpu::run`]).
//!
//! The contract ([`Cpu::run_until`]):
//!
//! 1. No instruction (and no interrupt entry) *starts* at or after [`Bus::deadline`]: a
//!    step starts in its fetch slot ([`Cpu::next_fetch_cycle`]; an interrupt entry is
//!    acknowledged there, reference timing §6.5), so the run stops before the first step
//!    whose fetch slot is ≥ the deadline. `cycles` (the last E) is then up to 3 past the
//!    deadline (more after a stall). The deadline is re-read before every step (a
//!    peripheral access may lower it). Each RPTS repetition is a step.
//! 2. Before every step, [`Bus::set_cycle`]`(cycles)` tells the bus the cycle the step starts at
//!    (the chip timestamps peripheral accesses with it).
//! 3. A step that waits on the bus beyond its wait states (comm-port READY) must end the
//!    run (the bus lowers the deadline); the run then adds [`Bus::take_stall`] cycles to
//!    `cycles`, which shifts the whole pipeline by that much (`timing::Pipe::shift`).
//!    Wait states are not stalls: the bus reports them through
//!    [`crate::bus::Bus::access_timing`] and the pipeline model places them.
//! 4. The run returns right after a step that took an interrupt (the chip acknowledges it:
//!    IIF flag clearing, level re-triggering), or that wrote IIF, IIE or DIE (the chip
//!    owns the interrupt-flag and DMA-synchronisation logic that depends on them), after
//!    a RETIcond(D) that returns while the chip measures an ISR ([`Cpu::watch_reti`]),
//!    before an instruction with a breakpoint (not the first step), and on IDLE, a
//!    `BR $` halt loop with nothing acceptable pending, SWI and faults.
//!
//! Stopping early never changes results: the chip may run the same program in slices of
//! one step (test `chip_slicing`).

use super::run::Exit;
use super::steplog::StepRec;
use super::{Cpu, Fault};
use crate::bus::Bus;

/// Why [`Cpu::run_until`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStop {
    /// The next step's fetch slot is ≥ `bus.deadline()`.
    Deadline,
    /// The last step was the entry of interrupt `vector`.
    Interrupt(u8),
    /// The last instruction changed IIF, IIE or DIE.
    FlagWrite,
    /// While [`Cpu::watch_reti`]: the RETIcond(D) at `pc` returned to `target`; for the
    /// delayed form (`delayed`) its three slots have not run yet.
    Reti { pc: u32, target: u32, delayed: bool },
    /// The next instruction, at `pc`, has a breakpoint.
    Break { pc: u32 },
    /// Halted by IDLE with nothing acceptable pending (`pc` = after the IDLE).
    Idle { pc: u32 },
    /// An unconditional non-delayed branch to itself executed with nothing acceptable
    /// pending (as [`super::StopReason::Halt`]); `pc` is the branch. The loop goes on
    /// if the caller runs again.
    Halt { pc: u32 },
    Swi { pc: u32 },
    Fault(Fault),
}

impl Cpu {
    /// Run until one of the [`RunStop`] conditions (see the module doc for the contract).
    pub fn run_until<B: Bus>(&mut self, bus: &mut B) -> RunStop {
        run_stop(self.run_slice(bus))
    }

    /// [`Cpu::run_until`] logging every instruction (`cpu/steplog.rs`; the records are
    /// [`Cpu::step_log`] until the next run). A full log ends the run with
    /// [`RunStop::Deadline`].
    pub(crate) fn run_until_logged<B: Bus>(&mut self, bus: &mut B) -> RunStop {
        run_stop(self.run_slice_logged(bus))
    }

    /// The records of the last [`Cpu::run_until_logged`], in order.
    pub(crate) fn step_log(&self) -> &[StepRec] {
        &self.log.recs
    }

    /// Stop the chip's runs after a RETIcond(D) that returns (the chip's ISR measurement).
    pub(crate) fn set_watch_reti(&mut self, on: bool) {
        self.watch_reti = on;
    }
}

/// The chip's view of the loop's exit.
#[inline(always)]
fn run_stop(e: Exit) -> RunStop {
    match e {
        Exit::Interrupt(v) => RunStop::Interrupt(v),
        Exit::FlagWrite => RunStop::FlagWrite,
        Exit::Reti { pc, target, delayed } => RunStop::Reti { pc, target, delayed },
        Exit::Break { pc } => RunStop::Break { pc },
        Exit::Halt { pc } => RunStop::Halt { pc },
        Exit::Idle { pc } => RunStop::Idle { pc },
        Exit::Swi { pc } => RunStop::Swi { pc },
        Exit::Fault(f) => RunStop::Fault(f),
        Exit::Deadline | Exit::Limit | Exit::CycleLimit => RunStop::Deadline,
    }
}
