//! What a step did and why a run stopped, as values: faults, memory accesses, branch
//! decisions, the step outcome and its recorder (the fast loop records nothing).

use crate::isa::IllegalReason;

/// Why an instruction could not complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// The word is not a C40 instruction (decoder verdict).
    Illegal { pc: u32, word: u32, reason: IllegalReason },
    /// A fetch, read or write reached an address the bus refuses.
    Bus { pc: u32, addr: u32, write: bool },
    /// A flow-control instruction where the C4x forbids one (see [`SequenceFault`]).
    Sequence { pc: u32, word: u32, reason: SequenceFault },
}

/// Sequencing rules the program broke. The guide documents these as forbidden, not as
/// having a defined effect, so the emulator stops instead of guessing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceFault {
    /// One of the three instructions after a delayed branch (BRD, BcondD/AT/AF, DBcondD,
    /// LAJ, LAJcond, LATcond, RETIcondD, RPTBD) is itself a branch, call, DBcond, trap,
    /// return, RPTB/RPTS or IDLE. TI: "none of the three instructions that follow a
    /// delayed branch can be a Bcond, BcondD, BR, BRD, DBcond, DBcondD, CALL, CALLcond,
    /// TRAPcond, RETIcond, RETScond, RPTB, RPTS, or IDLE" (C3x guide §7.2, restated in
    /// GCC's c4x.md delay-slot notes with the C4x additions; reference §4.5).
    BranchInDelaySlot,
    /// The instruction repeated by RPTS is a flow-control instruction (the repeat
    /// mechanism reloads PC from RS/RE; a branch there has no documented effect —
    /// reference timing §2.6 "should not be a flow-control instruction").
    FlowUnderRpts,
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Fault::Illegal { pc, word, reason } => {
                write!(f, "illegal instruction {word:08x} at {pc:08x}: {reason}")
            }
            Fault::Bus { pc, addr, write } => write!(
                f,
                "bus error: {} of {addr:08x} by the instruction at {pc:08x}",
                if write { "write" } else { "read" }
            ),
            Fault::Sequence { pc, word, reason } => write!(
                f,
                "{} at {pc:08x} (word {word:08x})",
                match reason {
                    SequenceFault::BranchInDelaySlot => "flow-control instruction in a delay slot",
                    SequenceFault::FlowUnderRpts => "flow-control instruction repeated by RPTS",
                }
            ),
        }
    }
}

impl std::error::Error for Fault {}

/// One memory access: address and the value read or written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Access {
    pub addr: u32,
    pub value: u32,
}

/// What a step did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepEvent {
    /// An instruction executed (the word at `pc`).
    Executed,
    /// No instruction: an interrupt was taken (return address pushed, vector read).
    Interrupt { vector: u8 },
    /// The CPU is halted by IDLE and nothing woke it.
    Idle,
    /// SWI: the emulation breakpoint; PC stays on it.
    Swi,
    /// The step faulted; nothing after the faulting access happened.
    Fault(Fault),
}

/// A branch decision made by the step's instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BranchInfo {
    /// Where control goes if taken (for delayed forms: after the three slots).
    pub target: u32,
    pub taken: bool,
    /// Delayed form (three slots follow).
    pub delayed: bool,
}

/// Everything one [`Cpu::step`] did, without allocation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepOutcome {
    /// Address of the instruction (or the return address, for an interrupt).
    pub pc: u32,
    /// The instruction word (0 for interrupt/idle steps).
    pub word: u32,
    pub event: StepEvent,
    pub reads: [Access; 2],
    pub n_reads: u8,
    pub writes: [Access; 2],
    pub n_writes: u8,
    pub branch: Option<BranchInfo>,
    /// PC after the step.
    pub next_pc: u32,
    /// Cycles the step cost.
    pub cycles: u64,
}

impl StepOutcome {
    pub(super) fn new(pc: u32) -> Self {
        StepOutcome {
            pc,
            word: 0,
            event: StepEvent::Executed,
            reads: [Access::default(); 2],
            n_reads: 0,
            writes: [Access::default(); 2],
            n_writes: 0,
            branch: None,
            next_pc: pc,
            cycles: 0,
        }
    }
    /// The data reads, in bus order.
    pub fn reads(&self) -> &[Access] {
        &self.reads[..self.n_reads as usize]
    }
    /// The data writes, in bus order.
    pub fn writes(&self) -> &[Access] {
        &self.writes[..self.n_writes as usize]
    }
    pub fn fault(&self) -> Option<Fault> {
        match self.event {
            StepEvent::Fault(f) => Some(f),
            _ => None,
        }
    }
}

/// Why [`Cpu::run`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `max_instructions` steps were taken.
    Limit,
    Fault(Fault),
    /// IDLE with no enabled interrupt pending (`pc` = the instruction after IDLE).
    Idle { pc: u32 },
    /// An unconditional non-delayed branch to itself (`BR $`, `B $`) with no interrupt
    /// able to leave it.
    Halt { pc: u32 },
    /// SWI reached (emulation breakpoint), `pc` = its address.
    Swi { pc: u32 },
    /// [`Cpu::run_cycles`]: the next instruction (or interrupt entry) would start at or
    /// after the cycle limit; nothing of it has happened.
    CycleLimit,
}

/// Observes memory traffic and branch decisions during execution. The fast loop uses a
/// no-op implementation, [`StepOutcome`] records.
pub(crate) trait Recorder {
    fn read(&mut self, addr: u32, value: u32);
    fn write(&mut self, addr: u32, value: u32);
    fn branch(&mut self, info: BranchInfo);
}

pub(crate) struct NoRecord;

impl Recorder for NoRecord {
    #[inline(always)]
    fn read(&mut self, _: u32, _: u32) {}
    #[inline(always)]
    fn write(&mut self, _: u32, _: u32) {}
    #[inline(always)]
    fn branch(&mut self, _: BranchInfo) {}
}

impl Recorder for StepOutcome {
    #[inline]
    fn read(&mut self, addr: u32, value: u32) {
        if let Some(slot) = self.reads.get_mut(self.n_reads as usize) {
            *slot = Access { addr, value };
            self.n_reads += 1;
        }
    }
    #[inline]
    fn write(&mut self, addr: u32, value: u32) {
        if let Some(slot) = self.writes.get_mut(self.n_writes as usize) {
            *slot = Access { addr, value };
            self.n_writes += 1;
        }
    }
    #[inline]
    fn branch(&mut self, info: BranchInfo) {
        self.branch = Some(info);
    }
}
