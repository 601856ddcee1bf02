//! What the chip (`crate::chip`) needs on [`Cpu`] beyond the executor's public API: a
//! cycle-bounded run that hands the bus the start cycle of every instruction.
//!
//! **For the timing engineer.** This is the simple, exact version built on [`Cpu::run`]
//! one instruction at a time;
//! replace it by a faster one with the same signature and contract when the pipeline
//! model lands. The contract ([`Cpu::run_until`]):
//!
//! 1. No instruction (and no interrupt entry) *starts* at or after `bus.deadline()`; the
//!    deadline is re-read before every step (a peripheral write may lower it).
//! 2. Before every step, `bus.set_cycle(cycles)` tells the bus the cycle the step starts at
//!    (the chip timestamps peripheral accesses with it).
//! 3. After every step, `bus.take_stall()` cycles (wait states, comm-port READY stalls)
//!    are added to `cycles`.
//! 4. The run returns right after a step that took an interrupt (the chip acknowledges it:
//!    IIF flag clearing, level re-triggering), or that changed IIF, IIE or DIE (the chip
//!    owns the interrupt-flag and DMA-synchronisation logic that depends on them), and on
//!    IDLE, a `BR $` halt loop with nothing acceptable pending, SWI and faults.

use super::{Cpu, Fault, StopReason};
use crate::bus::Bus;
use crate::regs::num;

/// A bus that takes part in cycle-bounded runs (implemented by the chip).
pub trait Clocked: Bus {
    /// The cycle at which the next step starts.
    fn set_cycle(&mut self, cycle: u64);
    /// No step may start at or after this cycle.
    fn deadline(&self) -> u64;
    /// Extra cycles the last step spent waiting on the bus; reading resets it.
    fn take_stall(&mut self) -> u64;
}

/// Why [`Cpu::run_until`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunStop {
    /// `cycles >= bus.deadline()`.
    Deadline,
    /// The last step was the entry of interrupt `vector`.
    Interrupt(u8),
    /// The last instruction changed IIF, IIE or DIE.
    FlagWrite,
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
    /// One instruction per `run(bus, 1)` (cheaper than `step`: no outcome record).
    pub fn run_until<B: Clocked>(&mut self, bus: &mut B) -> RunStop {
        loop {
            if self.cycles >= bus.deadline() {
                return RunStop::Deadline;
            }
            bus.set_cycle(self.cycles);
            let iif = self.r[num::IIF as usize];
            let die = self.r[num::DIE as usize];
            let iie = self.r[num::IIE as usize];
            let pending = self.irq_pending;
            let executed = self.instructions;
            let r = self.run(bus, 1);
            self.cycles += bus.take_stall();
            match r {
                StopReason::Limit => {
                    if self.instructions == executed {
                        // no instruction ran: an interrupt entry (its request is gone)
                        let v = (pending & !self.irq_pending).trailing_zeros() as u8;
                        return RunStop::Interrupt(v);
                    }
                    if self.r[num::IIF as usize] != iif
                        || self.r[num::DIE as usize] != die
                        || self.r[num::IIE as usize] != iie
                    {
                        return RunStop::FlagWrite;
                    }
                }
                // run(bus, 1) has no cycle limit
                StopReason::CycleLimit => return RunStop::Deadline,
                StopReason::Halt { pc } => return RunStop::Halt { pc },
                StopReason::Idle { pc } => return RunStop::Idle { pc },
                StopReason::Swi { pc } => return RunStop::Swi { pc },
                StopReason::Fault(f) => return RunStop::Fault(f),
            }
        }
    }
}
