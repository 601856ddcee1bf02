//! What the chip (`crate::chip`) needs on [`Cpu`] beyond the executor's public API: a
//! cycle-bounded run that hands the bus the start cycle of every instruction.
//!
//! Built on [`Cpu::run`] one step at a time (the chip's slices are short: every device
//! event and every peripheral write ends one). The contract ([`Cpu::run_until`]):
//!
//! 1. No instruction (and no interrupt entry) *starts* at or after `bus.deadline()`: a
//!    step starts in its fetch slot ([`Cpu::next_fetch_cycle`]; an interrupt entry is
//!    acknowledged there, reference timing §6.5), so the run stops before the first step
//!    whose fetch slot is ≥ the deadline. `cycles` (the last E) is then up to 3 past the
//!    deadline (more after a stall). The deadline is re-read before every step (a
//!    peripheral write may lower it).
//! 2. Before every step, `bus.set_cycle(cycles)` tells the bus the cycle the step starts at
//!    (the chip timestamps peripheral accesses with it).
//! 3. After every step, `bus.take_stall()` cycles (comm-port READY stalls: waits that
//!    are not wait states) are added to `cycles`, which shifts the whole pipeline by that
//!    much (`timing::Pipe::shift`). Wait states are not stalls: the bus reports them
//!    through [`crate::bus::Bus::access_timing`] and the pipeline model places them.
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
    /// The next step's fetch slot is ≥ `bus.deadline()`.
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
            if self.next_fetch_cycle() >= bus.deadline() {
                return RunStop::Deadline;
            }
            bus.set_cycle(self.cycles);
            let iif = self.r[num::IIF as usize];
            let die = self.r[num::DIE as usize];
            let iie = self.r[num::IIE as usize];
            let pending = self.irq_pending;
            let executed = self.instructions;
            let c0 = self.cycles;
            let r = self.run(bus, 1);
            let stall = bus.take_stall();
            if stall != 0 {
                // shift the pipeline now, so the chip sees the delayed fetch slot
                self.advance_to(self.cycles + stall);
            }
            match r {
                StopReason::Limit => {
                    if self.instructions == executed {
                        // no instruction ran: an interrupt entry (its request is gone)
                        let v = (pending & !self.irq_pending).trailing_zeros() as u8;
                        self.entry_start = c0;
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
