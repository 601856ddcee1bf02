//! Pipeline timing: what each instruction really costs on the TMS320C40 (H1 cycles).
//!
//! # The model
//! The C4x pipeline has four stages, F (fetch), D (decode and address generation,
//! including every ARn/SP update of indirect addressing and the stack), R (operand reads)
//! and E (execution, register writes, memory writes); one instruction per stage, in
//! order, and a stalled stage holds every stage behind it (reference timing §2.1, §2.2).
//! The executor runs each instruction's semantics at once; this module schedules the same
//! instruction through the four stages **in program order**: for instruction *i*
//!
//! ```text
//! F starts  when i−1 left F (= entered D)          fetch: RAM slot / cache / bus (+waits)
//! D starts  ≥ F done + 1, ≥ i−1 entered R,           ≥ the register interlocks' release
//! R starts  ≥ D + 1,      ≥ i−1 entered E             reads: RAM slots / bus (+waits)
//! E starts  ≥ R done + 1, ≥ i−1 left E                writes: RAM slots / bus (+waits)
//! ```
//!
//! Memory resources are reserved per cycle in small occupancy windows: each on-chip RAM
//! block takes 2 accesses a cycle, each external bus (and the peripheral bus) one access
//! at a time for `1 + wait` cycles. Older instructions are scheduled first, so they win
//! every conflict with younger ones — the E > R > D > F priority of the guide — except
//! that a younger access that is *earlier in time* can use a free gap before an older
//! one (a fetch that fits in before a read). What is not modelled: a younger multi-cycle
//! fetch that has already started blocking an older instruction's later access (the
//! model lets the older one go first; the total bus time is the same), DMA.
//!
//! # Counting
//! [`Cpu::cycles`](super::Cpu::cycles) is the cycle in which the last step's E stage
//! ended, counted so that a straight line of n single-cycle instructions from a fresh CPU
//! ends at n (the "total" of reference §2.7: from the first instruction's E to the last
//! one's, inclusive). A transfer that empties the pipeline (standard branch, call,
//! return, trap, RPTS/RPTB set-up) is charged its refill at once: after a standard
//! branch `cycles` is 3 past its E, and the first instruction at the target then costs
//! one cycle. An interrupt entry is charged likewise: the entry step ends 1 before the
//! ISR's first E.
//!
//! # Fast paths (exact)
//! - Lockstep: while the last three instructions ran undelayed, their stage times follow
//!   from `cycles` and their resource use fits in 16 bits each; an instruction that
//!   keeps the lockstep is checked against those and costs one cycle, without the
//!   windows (rebuilt when the lockstep ends). Not re-entered after an interrupt entry
//!   while an interrupted instruction still books a resource at or after the next fetch
//!   slot ([`Pipe::hold`]).
//! - RPTS steady state: repetitions with the same accesses, cost and relative pipeline
//!   state as the three before are the previous state shifted by the cost.
//!
//! - Scheduler memo: every decode-cache slot remembers the last scheduling of its
//!   instruction — the identity of the pipeline state it found (relative to `le`), its
//!   access signature (fetch class, on-chip blocks, buses and wait states, transfer
//!   outcome), its cost, rule counts and the state it left. When the same instruction
//!   meets the same state identity with the same signature it is replayed: `le`
//!   advances, nothing is scheduled, the state stays virtual until an instruction
//!   misses (see [`Memo`] for why identities name states exactly). A steady loop hits
//!   on every instruction from its third pass on.
//! - Loop replay (`cpu/trace.rs`): once the memo hits of a loop pass close a cycle
//!   (the first instruction met again in the same state), each instruction is checked
//!   only against its entry in the cycle (instruction, flow, data accesses); the fetch
//!   classes are the recorded ones (the bus's answers hold within one execute-loop call,
//!   the timing protocol on `Bus`). It leaves exactly the virtual state the memo hits
//!   would have left.
//! - Time moved from outside (chip stalls, fast-forward) shifts every stage time and
//!   booking ([`Pipe::shift`]): later costs are unchanged.
//!
//! All give exactly the general scheduler's cycles (tests `timing_diff`,
//! `fast_paths_are_exact`, `timing_replay`; the memo's one caveat is in [`Memo`]; the
//! replay gives exactly the memo's).
//!
//! # Rules
//! Every rule is a row of [`RULES`] (id, value, source, and whether the C4x guide itself
//! confirms it). [`Cpu::rule_cycles`](super::Cpu::rule_cycles) reports per rule the
//! cycles it contributed since the counters were last cleared; the counters are plain
//! array increments on the paths that add cycles (the conflict-free path adds none).

use crate::bus::{AccessKind, AccessTiming, Bus, Port};
use crate::isa::{Ind, Instr, Op, PSrc, Src};
use crate::regs::St;
use super::trace::{self, Step, Trace};

/// How far a rule is confirmed by the sources.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Confirmation {
    /// Read in the TMS320C4x User's Guide (SPRU063) or the C40 data sheet.
    C4xGuide,
    /// Read only in the TMS320C3x User's Guide (SPRU031), whose pipeline is the C4x's
    /// predecessor; not contradicted by any C4x source reached.
    C3xGuideOnly,
    /// Only secondary evidence: a textbook paraphrasing the C4x guide, GCC's c4x back
    /// end, MAME's C3x core.
    Secondary,
    /// Not documented in any source reached: the model's decision, argued in the row.
    Decision,
}

/// One timing rule of the model.
#[derive(Clone, Copy, Debug)]
pub struct TimingRule {
    pub id: RuleId,
    /// Short stable name (report key).
    pub name: &'static str,
    pub description: &'static str,
    /// The value the model uses, in H1 cycles.
    pub cycles: &'static str,
    /// Where it comes from (reference `c4x-timing-and-peripherals.md` section / guide
    /// page).
    pub source: &'static str,
    pub confirmed: Confirmation,
}

/// Rule identifiers: the index of the rule's row in [`RULES`] and of its counter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum RuleId {
    Base = 0,
    StdTaken,
    StdNotTaken,
    Trap,
    RptsSetup,
    RptbSetup,
    Delayed,
    Annulled,
    RegConflict,
    RegLda,
    RegReadModify,
    RamDual,
    FetchWait,
    DataWait,
    BusSerial,
    IrqEntry,
    Idle,
    RptsRepeat,
    RptbLoop,
    ICache,
    ICacheControl,
    StdNoPrefetch,
    IrqHold,
    Iack,
}

/// Number of rules (counters).
pub const N_RULES: usize = RuleId::Iack as usize + 1;

use Confirmation::*;

/// Every timing rule of the model, indexed by [`RuleId`].
pub const RULES: &[TimingRule] = &[
    TimingRule {
        id: RuleId::Base,
        name: "base",
        description: "every instruction, and every RPTS repetition, takes one cycle in each stage when nothing conflicts (arithmetic, logic, loads, stores, parallel and 3-operand forms, MPYx, FIX/FLOAT, RCPF/RSQRF, TOIEEE/FRIEEE, LDA/LDPK/LDEP/LDPE, NOP, IACK, IDLE, SWI)",
        cycles: "1",
        source: "reference §3 (textbook S7-49: instruction times assume no conflicts; C40 data sheet S4/S5: one-cycle IEEE conversion, RCPF/RSQRF); C3x guide §8.1 one execution per cycle",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::StdTaken,
        name: "flow.standard",
        description: "standard (non-delayed) transfer that is taken — BR, Bcond, CALL, CALLcond, DBcond, RETScond, RETIcond: the pipeline is emptied, the target is fetched after the transfer's E",
        cycles: "4 (1 + 3 refill)",
        source: "C3x guide §7.2 p.7-9 (PDF p.193, read: standard branches empty the pipeline, 4 cycles; repeats, calls, returns, traps are in the class); Bcond page 'Cycles 4' (PDF p.537, reference S3-537); reference §2.3, T2",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::StdNotTaken,
        name: "flow.standard.not_taken",
        description: "standard conditional transfer whose condition is false (Bcond, CALLcond, DBcond, RETScond, RETIcond): costs the same 4 cycles. Decision for reference Q5: the guide gives Bcond one cycle count (4) with no taken/not-taken split, and the decode unit empties the pipeline when it sees a standard branch, before E evaluates the condition; MAME's 1-cycle not-taken branch is not TI's",
        cycles: "4 (1 + 3)",
        source: "C3x guide Bcond page 'Cycles 4' (reference S3-537) + §7.2; MAME differs (reference §11)",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::Trap,
        name: "flow.trap",
        description: "TRAPcond N, taken or not (the guide's single count): push, vector read, refill",
        cycles: "5 (1 + 4)",
        source: "C3x guide TRAPcond page p.13-243 (manualshive PDF p.701, read: 'Cycles 5', one count for true and false conditions); resolves reference §3's '4 or 5'; MAME: 4 + 1 conditional (reference §11)",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::RptsSetup,
        name: "flow.rpts",
        description: "RPTS: a standard-class transfer (4 cycles), then the next instruction is fetched once",
        cycles: "4 (1 + 3)",
        source: "C3x guide §7.2 (repeats in the standard class); reference §2.6, T10",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::RptbSetup,
        name: "flow.rptb",
        description: "RPTB (standard form): 4-cycle set-up; RPTBD is delayed (1 + 3 slots)",
        cycles: "4 (1 + 3)",
        source: "C3x guide §7.2 (repeats in the standard class); reference §2.6, T11",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::Delayed,
        name: "flow.delayed",
        description: "delayed transfers — BRD, BcondD, DBcondD, LAJ, LAJcond, LATcond, RETIcondD, RPTBD: the three following instructions execute, the target is fetched right after the third; the transfer itself costs one cycle",
        cycles: "1 (+0)",
        source: "C3x guide §7.2 p.7-9 and Example 8-2 (reference S3-193, S3-539, S3-542, T3); C4x forms: GCC c4x.md (S11)",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::Annulled,
        name: "flow.annulled",
        description: "BcondAT/BcondAF whose slots are annulled: the three slots still occupy their cycles as no-ops (the annul decision is made when the branch is in E, after the slots entered the pipeline). The executor skips them without their effects",
        cycles: "+3 (1 per annulled slot)",
        source: "reference §2.3 / T4 [U]; GCC c4x.md annul notes (S11)",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::RegConflict,
        name: "reg.write_then_address",
        description: "an instruction writes (in E) a register of a group used for address generation and one of the next two instructions uses a register of that group in D: that D waits until the cycle after the write's E (2 stalls when adjacent, 1 with one instruction between). Groups: AR0–AR7/IR0/IR1/BK; DP; SP",
        cycles: "+2 adjacent, +1 at distance 2",
        source: "C3x guide §8.2.2 p.8-6 (manualsdump PDF p.242, read: three groups; the decode unit waits until the writing instruction's execution is completed), reference §2.4, T5, T6; GCC's per-register model differs",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::RegLda,
        name: "reg.lda",
        description: "LDA (C4x) writes its address register one stage early (end of R): an immediately following user waits 1 cycle, none at distance 2",
        cycles: "+1 adjacent",
        source: "GCC c4x.c c4x_adjust_cost (LDA set→use cost 2), reference §2.4, T7 [U]",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::RegReadModify,
        name: "reg.read_then_modify",
        description: "an instruction reads an address-group register as data in E and the next instruction modifies the same register in D (indirect update, PUSH/POP SP): the D waits until that E",
        cycles: "+1 adjacent",
        source: "GCC c4x.c c4x_adjust_cost (READ cost 2), reference §2.4 [U]",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::RamDual,
        name: "mem.ram_dual_access",
        description: "each on-chip RAM block serves 2 accesses per cycle (fetch, reads, writes, interrupt vector/push); a third waits a cycle, the lower-priority stage losing (E > R > F)",
        cycles: "+1 per cycle waited",
        source: "C40 data sheet (dual-access RAM, S4); textbook S7-53 Examples 1.3/1.4 (reference T8, T9)",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::FetchWait,
        name: "mem.fetch_wait",
        description: "a program fetch that goes to an external or peripheral bus (cache miss, cache disabled) takes 1 + W cycles, W from the bus timing view (STRB wait-state fields, RDY); everything behind F waits",
        cycles: "+W",
        source: "reference §3 'wait states add directly', §4.3 [D]; W from Bus::access_timing",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::DataWait,
        name: "mem.data_wait",
        description: "a data read (R), write (E), IACK dummy read or interrupt-entry push/vector read on an external or peripheral bus takes 1 + W cycles",
        cycles: "+W",
        source: "reference §3, §4.3, T12 [D]; W from Bus::access_timing",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::BusSerial,
        name: "mem.bus_one_per_cycle",
        description: "each external bus (local, global) and the peripheral bus carries one access at a time: two external operands of one instruction on the same bus, or a fetch and a data access on the same bus, are serialised (one on the global and one on the local bus overlap)",
        cycles: "+1 + W per access waited for",
        source: "C40 data sheet: one word per cycle per bus (S4); reference §2.5, §4.3 [D]",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::IrqEntry,
        name: "irq.latency",
        description: "interrupt entry: acknowledged at a fetch boundary (the fetch slot of the instruction that becomes the return address), the ISR's first instruction executes (E) 8 cycles later when the vector table and stack are zero-wait; wait states of the vector read and the push add",
        cycles: "8 from acknowledge to the ISR's first E",
        source: "C4x guide p.7-20 (PDF p.187, S1-187, as quoted by the reference: at least 8 cycles from acknowledge to the first ISR instruction; the split — vector read at +3, push at +4, ISR fetch at +5 — is the model's), reference §6.5, §6.6, T13",
        confirmed: C4xGuide,
    },
    TimingRule {
        id: RuleId::Idle,
        name: "idle",
        description: "cycles spent halted by IDLE (time advanced by the chip while no interrupt wakes the CPU)",
        cycles: "as elapsed",
        source: "reference §2.6 [E]",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::RptsRepeat,
        name: "flow.rpts.repeat",
        description: "each RPTS repetition: the held instruction re-enters D without a fetch, one cycle per repetition when conflict-free; no interrupt is taken inside",
        cycles: "1 per repetition (in base)",
        source: "C3x guide p.7-? RPTS (fetched once), C4x guide p.7-20 (no interrupts during RPTS); reference §2.6, T10",
        confirmed: C3xGuideOnly,
    },
    TimingRule {
        id: RuleId::RptbLoop,
        name: "flow.rptb.loop",
        description: "RPTB block end: the fetch after RE goes to RS with no extra cycle",
        cycles: "0",
        source: "reference §2.6 (MAME, C3x behaviour) [D], T11",
        confirmed: Secondary,
    },
    TimingRule {
        id: RuleId::ICache,
        name: "icache",
        description: "the 128-word instruction cache: 4 segments of 32 words, a 27-bit segment address per segment, a present bit per word, LRU replacement of whole segments (a segment miss clears the segment's present bits and loads the one word; a word miss loads the word). Only fetches from external memory use it; a hit needs no bus cycle. On-chip RAM and the peripheral space are not cached",
        cycles: "hit: no bus access; miss: the external fetch",
        source: "C4x guide §4.3.1 p.4-10 (hkdtupc PDF p.91, read: 128 words, four 32-word segments, 27-bit SSA, a P flag per word, LRU); algorithm (hit / word miss / segment miss): C3x guide §4.3.2 p.4-21 (read) and the C4x textbook S7 p.17 (read)",
        confirmed: C4xGuide,
    },
    TimingRule {
        id: RuleId::ICacheControl,
        name: "icache.control",
        description: "ST.CE = 0: cache disabled (every external fetch goes to the bus, the cache is not touched; CE = 0 after reset). ST.CF = 1: frozen (hits are served, misses go to the bus, nothing is loaded or reordered). Writing ST.CC = 1 clears every present bit; CC always reads 0",
        cycles: "—",
        source: "ST masks CF 0x400, CE 0x800, CC 0x1000 (RTEMS, reference §2.5); semantics as the C3x guide's cache-control bits (§4.3.3), not read in this pass",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::StdNoPrefetch,
        name: "flow.standard.no_prefetch",
        description: "after a standard transfer the words following it are not fetched (no bus traffic, no cache update) until the target fetch (reference Q6)",
        cycles: "—",
        source: "reference T2 table (fetch column empty after BR) [D]; Q6 open",
        confirmed: Decision,
    },
    TimingRule {
        id: RuleId::IrqHold,
        name: "irq.hold",
        description: "no interrupt is acknowledged inside the three slots of a delayed transfer nor from RPTS to its last repetition; it waits for the next fetch boundary",
        cycles: "as the held instructions take",
        source: "C4x guide p.7-20 (PDF p.187, S1-187)",
        confirmed: C4xGuide,
    },
    TimingRule {
        id: RuleId::Iack,
        name: "iack",
        description: "IACK: one cycle; its dummy read of an external operand address is a data access in R (1 + W, counted under mem.data_wait)",
        cycles: "1 + W",
        source: "C4x guide p.7-20 (PDF p.187: IACK drives the pin, dummy read if external) [V]; cost [U] reference §6.7",
        confirmed: Decision,
    },
];

/// The counters' row for `id`.
#[inline]
pub fn rule(id: RuleId) -> &'static TimingRule {
    &RULES[id as usize]
}

// ------------------------------------------------------------------ static info

/// Registers of the address-generation interlock, one bit each.
mod rb {
    pub const AR_ALL: u16 = 0x00FF;
    pub const IR0: u16 = 1 << 8;
    pub const IR1: u16 = 1 << 9;
    pub const BK: u16 = 1 << 10;
    pub const DP: u16 = 1 << 11;
    pub const SP: u16 = 1 << 12;
    /// Group 1 of the C3x guide §8.2.2: AR0–AR7, IR0, IR1, BK.
    pub const GROUP1: u16 = AR_ALL | IR0 | IR1 | BK;
}

/// Bit of register number `r` in the interlock masks (0 when it is not one of them).
#[inline]
const fn reg_bit(r: u8) -> u16 {
    match r & 31 {
        8..=15 => 1 << ((r & 31) - 8),
        0x10 => rb::DP,
        0x11 => rb::IR0,
        0x12 => rb::IR1,
        0x13 => rb::BK,
        0x14 => rb::SP,
        _ => 0,
    }
}

/// A written register's bit expanded to its group (the C3x guide's group rule).
#[inline]
const fn group_of(bits: u16) -> u16 {
    let mut g = 0;
    if bits & rb::GROUP1 != 0 {
        g |= rb::GROUP1;
    }
    g | (bits & (rb::DP | rb::SP))
}

/// Timing class of an instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) enum Kind {
    #[default]
    Normal,
    /// Standard transfer: BR, Bcond, CALL, CALLcond, DBcond, RETScond, RETIcond.
    Std,
    /// RPTB (standard form).
    Rptb,
    /// RPTS.
    Rpts,
    /// TRAPcond.
    Trap,
    /// Any delayed transfer (annulled ones report `Flow::skip`).
    Delayed,
}

/// What the pipeline needs to know of an instruction, computed once per decode-cache
/// fill.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Static {
    /// Registers the D stage reads to form addresses.
    pub use_: u16,
    /// Registers the D stage modifies (indirect updates, SP of stack operations).
    pub modm: u16,
    /// Registers written in E, expanded to their groups.
    pub def: u16,
    /// Address-group registers read as data in E.
    pub rd: u16,
    /// `def` is written at the end of R (LDA), not in E.
    pub early: bool,
    pub kind: Kind,
    /// `def | early << 13 | rd << 16`: the instruction's entry in the interlock history.
    pub hist: u32,
    /// The instruction can access data memory (memory operands, stack, IACK, vector
    /// reads); without, its access record is never opened.
    pub mem: bool,
}

#[inline]
fn ind_use(i: Ind) -> (u16, u16) {
    let ar = 1u16 << (i.ar & 7);
    let mode = i.mode & 0x1F;
    let mut u = ar;
    match mode {
        0x08..=0x0F | 0x19 => u |= rb::IR0,
        0x10..=0x17 => u |= rb::IR1,
        _ => {}
    }
    if matches!(mode, 0x06 | 0x07 | 0x0E | 0x0F | 0x16 | 0x17) {
        u |= rb::BK;
    }
    // Modes 0/1 (and 8/9, 0x10/0x11) form ARn ± d without update; 0x18 is *ARn.
    let modifies = !matches!(mode & 7, 0 | 1) && mode != 0x18 || mode == 0x19;
    let modifies = modifies && mode < 0x1A;
    (u, if modifies { ar } else { 0 })
}

#[inline]
fn src_use(s: Src) -> (u16, u16, u16) {
    match s {
        Src::Direct(_) => (rb::DP, 0, 0),
        Src::Ind(i) => {
            let (u, m) = ind_use(i);
            (u, m, 0)
        }
        Src::Reg(r) => (0, 0, reg_bit(r)),
        _ => (0, 0, 0),
    }
}

#[inline]
fn psrc_use(s: PSrc) -> (u16, u16, u16) {
    match s {
        PSrc::Ind(i) => {
            let (u, m) = ind_use(i);
            (u, m, 0)
        }
        PSrc::Reg(r) => (0, 0, reg_bit(r)),
    }
}

/// Can `i` make a data access? (Conservative: anything with a memory operand, the stack,
/// traps, returns, IACK.)
fn mem_capable(i: &Instr) -> bool {
    let m = |s: &Src| matches!(s, Src::Direct(_) | Src::Ind(_));
    match i {
        Instr::Gen { op, src, .. } => {
            m(src) || matches!(op, Op::PUSH | Op::PUSHF | Op::POP | Op::POPF | Op::IACK)
        }
        Instr::Tri { src1, src2, .. } => m(src1) || m(src2),
        Instr::CondLoad { src, .. } => m(src),
        Instr::Store { .. } | Instr::StoreImm { .. } => true,
        Instr::ParStore { .. } | Instr::ParLoad { .. } | Instr::ParStore2 { .. } => true,
        Instr::ParMpy { ma, mb, aa, ab, .. } => [ma, mb, aa, ab].iter().any(|p| matches!(p, PSrc::Ind(_))),
        Instr::Branch { op, .. } => matches!(op, Op::CALL | Op::CALLcond),
        Instr::DecBranch { .. } => false,
        Instr::Trap { .. } | Instr::Return { .. } => true,
        Instr::Ldep { .. } | Instr::Ldpe { .. } => false,
        Instr::Plain { .. } => false,
    }
}

impl Static {
    /// The static timing facts of `i`.
    pub(crate) fn of(i: &Instr) -> Static {
        let mut s = Static::default();
        let add = |(u, m, r): (u16, u16, u16), s: &mut Static| {
            s.use_ |= u;
            s.modm |= m;
            s.rd |= r;
        };
        let mut def = 0u16;
        match *i {
            Instr::Gen { op, src, dst } => {
                add(src_use(src), &mut s);
                match op {
                    Op::PUSH | Op::PUSHF => {
                        s.use_ |= rb::SP;
                        s.modm |= rb::SP;
                        s.rd |= reg_bit(dst);
                    }
                    Op::POP | Op::POPF => {
                        s.use_ |= rb::SP;
                        s.modm |= rb::SP;
                        def |= reg_bit(dst);
                    }
                    Op::NOP | Op::IACK | Op::IDLE | Op::IDLE2 | Op::SWI | Op::RPTS => {
                        if op == Op::RPTS {
                            s.kind = Kind::Rpts;
                        }
                    }
                    Op::CMPI | Op::TSTB | Op::CMPF => s.rd |= reg_bit(dst),
                    Op::LDA => {
                        def |= reg_bit(dst);
                        s.early = true;
                    }
                    Op::LDI | Op::LDII | Op::LDF | Op::LDFI | Op::LDPK | Op::LDHI | Op::SIGI
                    | Op::ABSI | Op::NEGI | Op::NEGB | Op::NOT | Op::FIX | Op::FLOAT => {
                        def |= reg_bit(dst)
                    }
                    _ => {
                        // dst OP src → dst: read and written in E.
                        s.rd |= reg_bit(dst);
                        def |= reg_bit(dst);
                    }
                }
            }
            Instr::Store { src, dst, .. } => {
                add(src_use(dst), &mut s);
                s.rd |= reg_bit(src);
            }
            Instr::StoreImm { dst, .. } => add(src_use(dst), &mut s),
            Instr::Tri { op, src1, src2, dst, .. } => {
                add(src_use(src1), &mut s);
                add(src_use(src2), &mut s);
                if !matches!(op, Op::CMPI3 | Op::CMPF3 | Op::TSTB3) {
                    def |= reg_bit(dst);
                }
            }
            Instr::CondLoad { src, dst, .. } => {
                add(src_use(src), &mut s);
                def |= reg_bit(dst);
            }
            Instr::ParStore { src1, src2, dst1, src3, dst2, .. } => {
                add(src_use(Src::Ind(src2)), &mut s);
                add(src_use(Src::Ind(dst2)), &mut s);
                if let Some(r) = src1 {
                    s.rd |= reg_bit(r);
                }
                s.rd |= reg_bit(src3);
                def |= reg_bit(dst1);
            }
            Instr::ParLoad { src_a, dst_a, src_b, dst_b, .. } => {
                add(src_use(Src::Ind(src_a)), &mut s);
                add(src_use(Src::Ind(src_b)), &mut s);
                def |= reg_bit(dst_a) | reg_bit(dst_b);
            }
            Instr::ParStore2 { src_a, dst_a, src_b, dst_b, .. } => {
                add(src_use(Src::Ind(dst_a)), &mut s);
                add(src_use(Src::Ind(dst_b)), &mut s);
                s.rd |= reg_bit(src_a) | reg_bit(src_b);
            }
            Instr::ParMpy { ma, mb, aa, ab, d1, d2, .. } => {
                for p in [ma, mb, aa, ab] {
                    add(psrc_use(p), &mut s);
                }
                def |= reg_bit(d1) | reg_bit(d2);
            }
            Instr::Branch { op, .. } => {
                s.kind = match op {
                    Op::BR | Op::Bcond | Op::CALL | Op::CALLcond => Kind::Std,
                    Op::RPTB => Kind::Rptb,
                    _ => Kind::Delayed,
                };
                if matches!(op, Op::CALL | Op::CALLcond) {
                    s.use_ |= rb::SP;
                    s.modm |= rb::SP;
                }
            }
            Instr::DecBranch { op, ar, .. } => {
                // The AR decrement is address-unit work in D.
                let b = 1u16 << (ar & 7);
                s.use_ |= b;
                s.modm |= b;
                s.kind = if op == Op::DBcond { Kind::Std } else { Kind::Delayed };
            }
            Instr::Trap { op, .. } => {
                s.kind = if op == Op::TRAPcond { Kind::Trap } else { Kind::Delayed };
                if op == Op::TRAPcond {
                    s.use_ |= rb::SP;
                    s.modm |= rb::SP;
                }
            }
            Instr::Return { op, .. } => {
                s.kind = if op == Op::RETIcondD { Kind::Delayed } else { Kind::Std };
                s.use_ |= rb::SP;
                s.modm |= rb::SP;
            }
            Instr::Ldep { dst, .. } => def |= reg_bit(dst),
            Instr::Ldpe { src, .. } => s.rd |= reg_bit(src),
            Instr::Plain { .. } => {}
        }
        s.def = group_of(def);
        s.hist = s.def as u32 | (s.early as u32) << 13 | (s.rd as u32) << 16;
        s.mem = mem_capable(i);
        s
    }
}

// ------------------------------------------------------------------ resources

/// Index of a resource window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Res {
    Ram0 = 0,
    Ram1 = 1,
    Local = 2,
    Global = 3,
    Periph = 4,
    /// On-chip, no contention modelled (boot ROM).
    None = 5,
}

impl Res {
    #[inline(always)]
    fn from(v: u8) -> Res {
        match v {
            0 => Res::Ram0,
            1 => Res::Ram1,
            2 => Res::Local,
            3 => Res::Global,
            4 => Res::Periph,
            _ => Res::None,
        }
    }
}

#[inline]
fn res_of(p: Port) -> Res {
    match p {
        Port::Ram0 => Res::Ram0,
        Port::Ram1 => Res::Ram1,
        Port::Local(_) => Res::Local,
        Port::Global(_) => Res::Global,
        Port::Peripheral => Res::Periph,
        Port::Rom => Res::None,
    }
}

/// Occupancy of one resource over 64 cycles from `base`: bit k of `m1` = at least one
/// access in cycle base+k, of `m2` = a second one (RAM blocks only; `m2 ⊆ m1`).
#[derive(Clone, Copy, Debug, Default)]
struct Window {
    base: u64,
    m1: u64,
    m2: u64,
}

/// Queries beyond this offset from `base` move the window.
const WIN_FIT: u64 = 40;

impl Window {
    /// Make cycle `t` addressable (offset < `WIN_FIT`), dropping history before `floor`
    /// only (no future query is below it). A span beyond the window (a stall of more
    /// than ~40 cycles between an instruction's fetch and its last access) forgets the
    /// oldest entries: an approximation that only matters for such stalls.
    #[inline(always)]
    fn fit(&mut self, t: u64, floor: u64) -> u32 {
        let k = t.wrapping_sub(self.base);
        if k < WIN_FIT {
            return k as u32;
        }
        self.refit(t, floor)
    }

    #[cold]
    #[inline(never)]
    fn refit(&mut self, t: u64, floor: u64) -> u32 {
        if t < self.base {
            // Only after a rebase of the whole pipeline: start afresh.
            *self = Window { base: t, m1: 0, m2: 0 };
            return 0;
        }
        // Keep history back to `floor` when it fits, else as much as fits.
        let lo = t - (WIN_FIT - 8);
        let nb = floor.clamp(lo, t).max(self.base);
        let sh = nb - self.base;
        if sh >= 64 {
            self.m1 = 0;
            self.m2 = 0;
        } else {
            self.m1 >>= sh;
            self.m2 >>= sh;
        }
        self.base = nb;
        (t - nb) as u32
    }

    /// The last cycle with a booking, if any.
    fn last_booked(&self) -> Option<u64> {
        (self.m1 != 0).then(|| self.base + 63 - self.m1.leading_zeros() as u64)
    }

    /// First cycle ≥ t with room for `n` (1 or 2) more RAM accesses; books them.
    #[inline(always)]
    fn take_ram(&mut self, t: u64, n: u32, floor: u64) -> u64 {
        let k = self.fit(t, floor);
        let busy = if n == 1 { self.m2 } else { self.m1 };
        let k2 = k + (!(busy >> k)).trailing_zeros();
        if k2 >= 60 {
            return self.take_ram_far(t + (k2 - k) as u64, n, floor);
        }
        let bit = 1u64 << k2;
        if n == 1 {
            if self.m1 & bit != 0 {
                self.m2 |= bit;
            } else {
                self.m1 |= bit;
            }
        } else {
            self.m1 |= bit;
            self.m2 |= bit;
        }
        self.base + k2 as u64
    }

    #[cold]
    #[inline(never)]
    fn take_ram_far(&mut self, t: u64, n: u32, floor: u64) -> u64 {
        self.refit(t, floor);
        self.take_ram(t, n, floor)
    }

    /// Room for `n` RAM accesses at exactly cycle t?
    #[inline(always)]
    fn ram_room(&mut self, t: u64, n: u32, floor: u64) -> bool {
        let k = self.fit(t, floor);
        let busy = if n == 1 { self.m2 } else { self.m1 };
        (busy >> k) & 1 == 0
    }

    /// Book cycle t on a one-access resource if it is free.
    #[inline(always)]
    fn try_take1(&mut self, t: u64, floor: u64) -> bool {
        let k = self.fit(t, floor);
        let bit = 1u64 << k;
        if self.m1 & bit == 0 {
            self.m1 |= bit;
            true
        } else {
            false
        }
    }

    /// First cycle s ≥ t such that cycles s..s+d are free on a one-access resource;
    /// books them (at most the window's reach for very long accesses) and returns s.
    #[inline(always)]
    fn take_bus(&mut self, t: u64, d: u32, floor: u64) -> u64 {
        let k = self.fit(t, floor);
        if d == 1 {
            let k2 = k + (!(self.m1 >> k)).trailing_zeros();
            if k2 < 60 {
                self.m1 |= 1u64 << k2;
                return self.base + k2 as u64;
            }
        }
        self.take_bus_slow(t, d, floor)
    }

    #[inline(never)]
    fn take_bus_slow(&mut self, t: u64, d: u32, floor: u64) -> u64 {
        let db = d.clamp(1, 20);
        let run = (1u64 << db) - 1;
        let mut s = t;
        loop {
            let mut k = self.fit(s, floor);
            if k + db >= 62 {
                k = self.refit(s + db as u64 + 2, floor);
                let _ = k;
                continue;
            }
            let occ = (self.m1 >> k) & run;
            if occ == 0 {
                self.m1 |= run << k;
                return self.base + k as u64;
            }
            // Skip past the last busy cycle inside the run.
            let last = 63 - occ.leading_zeros();
            s = self.base + (k + last + 1) as u64;
        }
    }
}

// ------------------------------------------------------------------ instruction cache

/// The C4x instruction cache (see [`RuleId::ICache`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ICache {
    /// Segment addresses (pc >> 5); `u32::MAX` = never loaded.
    tag: [u32; 4],
    /// Present bits, bit w = word w of the segment.
    present: [u32; 4],
    /// LRU stack: `lru[0]` most recently used segment … `lru[3]` least.
    lru: [u8; 4],
}

impl Default for ICache {
    fn default() -> Self {
        ICache { tag: [u32::MAX; 4], present: [0; 4], lru: [0, 1, 2, 3] }
    }
}

impl ICache {
    /// Fetch of external word `pc` with the cache enabled: true on a hit. Updates
    /// contents and LRU order unless `frozen`.
    #[inline(always)]
    fn fetch(&mut self, pc: u32, frozen: bool) -> bool {
        let seg = pc >> 5;
        let bit = 1u32 << (pc & 31);
        let m = self.lru[0] as usize & 3;
        if self.tag[m] == seg && self.present[m] & bit != 0 {
            return true;
        }
        self.fetch_slow(seg, bit, frozen)
    }

    #[inline(never)]
    fn fetch_slow(&mut self, seg: u32, bit: u32, frozen: bool) -> bool {
        let hit_seg = (0..4).find(|&s| self.tag[s] == seg);
        match hit_seg {
            Some(s) if self.present[s] & bit != 0 => {
                if !frozen {
                    self.touch(s as u8);
                }
                true
            }
            Some(s) => {
                // Word (subsegment) miss.
                if !frozen {
                    self.present[s] |= bit;
                    self.touch(s as u8);
                }
                false
            }
            None => {
                // Segment miss: the LRU segment is replaced.
                if !frozen {
                    let s = self.lru[3] as usize & 3;
                    self.tag[s] = seg;
                    self.present[s] = bit;
                    self.touch(s as u8);
                }
                false
            }
        }
    }

    fn touch(&mut self, s: u8) {
        let pos = self.lru.iter().position(|&x| x == s).unwrap_or(3);
        let mut k = pos;
        while k > 0 {
            self.lru[k] = self.lru[k - 1];
            k -= 1;
        }
        self.lru[0] = s;
    }

    /// ST.CC: every present bit cleared.
    pub(crate) fn clear(&mut self) {
        self.present = [0; 4];
    }

    /// Words present (tests, debuggers).
    pub(crate) fn words(&self) -> u32 {
        self.present.iter().map(|p| p.count_ones()).sum()
    }
}

// ------------------------------------------------------------------ the pipeline

/// Internal time origin: stage times are `cycles + T0`, so that the pipeline fill before
/// cycle 0 needs no negative numbers.
pub(crate) const T0: u64 = 16;

/// One external (or peripheral) access noted during execution.
#[derive(Clone, Copy, Debug, Default)]
struct Ext {
    res: u8,
    write: bool,
    /// 1 + wait states.
    dur: u32,
}

impl Ext {
    /// 3 bits resource, 1 bit write, 12 bits duration (saturating).
    #[inline(always)]
    fn pack(self) -> u64 {
        (self.res as u64 & 7) | ((self.write as u64) << 3) | ((self.dur.min(4095) as u64) << 4)
    }
    #[inline(always)]
    fn unpack(v: u64) -> Ext {
        Ext { res: (v & 7) as u8, write: v & 8 != 0, dur: ((v >> 4) & 4095) as u32 }
    }
}

/// The pipeline state carried from one instruction to the next.
#[derive(Clone, Debug)]
pub(crate) struct Pipe {
    /// Stage starts of the last scheduled instruction (internal time): D, R, E; and the
    /// end of its E (including any refill charged to it).
    pub bd: u64,
    pub br: u64,
    pub be: u64,
    pub le: u64,
    /// Lower bound of every future resource query (the current instruction's F slot).
    floor: u64,
    win: [Window; 5],
    /// i−1, i−2.
    /// Interlock history: [`Static::hist`] of i−1 (bits 31-0) and i−2 (63-32); i−1's
    /// R start / E end are `be`/`le`, i−2's are `be2`/`le2`.
    defs: u64,
    be2: u64,
    le2: u64,
    pub icache: ICache,
    // The instruction in flight (between `pre` and `post`):
    /// D start and the earliest R start.
    cur_bd: u64,
    cur_br: u64,
    /// Its D push by the fetch and by interlocks (for attribution), with the fetch's
    /// wait states and the rule of the rest of the fetch delay.
    push_fetch: u64,
    push_reg: u64,
    rule_reg: RuleId,
    f_wait: u64,
    f_rule: RuleId,
    /// Delays of the data stages (latest first), valid after `data_stages`.
    stage_causes: [(RuleId, u64); 6],
    /// On-chip RAM accesses, 4 byte counters: reads block 0, block 1, writes block 0, 1.
    ram: u32,
    n_ext: u8,
    /// The external accesses, 16 bits each (see [`Ext::pack`]), first in the low bits.
    ext_sig: u64,
    pub counters: [u64; N_RULES],
    /// `Cpu::instructions` when the counters were last cleared (base = the difference).
    pub counted_base_from: u64,
    /// RPTS periodic steady state (see [`Pipe::rep_end`]).
    rep: Rep,
    /// The lockstep state: the last three instructions ran without any delay, each
    /// stage one cycle after the previous instruction's, so their stage times follow
    /// from `le` (D = le−2, R = le−1, E = le for i−1, each earlier one a cycle before)
    /// and their resource use is `sums`; `bd`, `br`, `be`, `be2`, `le2` and the windows
    /// are stale until [`Pipe::unlock`] rebuilds them. An instruction that keeps the
    /// lockstep (no fetch wait, no interlock, its accesses in their nominal cycles with
    /// room there) costs one cycle and is checked against `sums` only.
    lock: bool,
    /// [`Sum`]s of i−1 (bits 15-0), i−2 (31-16), i−3 (47-32).
    sums: u64,
    /// Consecutive general-path instructions that kept the lockstep shape.
    streak: u32,
    /// `le` when the lockstep began: until 3 lockstep instructions have run, the
    /// windows still hold bookings that `sums` also describes.
    lock_le: u64,
    /// No lockstep while the next fetch slot is at or before this cycle: the last cycle
    /// an instruction interrupted by an entry still books beyond the ISR's fetch slot
    /// (see [`Pipe::entry_end`]; the lockstep cannot see such bookings). 0 = none.
    hold: u64,
    /// The fetch class of the instruction in flight, and a slow fetch's bus answer.
    fc: u8,
    f_at: AccessTiming,
    /// Fast paths on (tests compare against the general path with them off).
    pub fast: bool,
    /// The scheduler memo (see [`Memo`]): one entry per decode-cache slot.
    memo: Box<[Memo]>,
    /// Identity of the current pipeline state (see [`Memo`]); 0 = unknown.
    cur_id: u64,
    /// The real fields are stale: the state is `memo[vslot].snap` (with `le` real).
    virt: bool,
    vslot: u32,
    /// `le − F slot of the next instruction` of the virtual state.
    virt_f: u64,
    /// The instruction in flight: its memo key (`pc << 32 | word`, `u64::MAX` = no memo).
    cur_key: u64,
    /// Source of fresh state identities.
    next_id: u64,
    /// The loop pass collected from memo hits / being replayed (see [`Trace`]).
    tr: Trace,
    /// The fetch of the instruction in flight was classified without the instruction
    /// cache and is not a slow one (a trace may record it), and ST.CE if its address is
    /// cacheable.
    f_pure: bool,
    f_ce_mask: u32,
    /// Loop replay allowed (tests compare against the memo alone), and how many
    /// replays started.
    pub replay: bool,
    pub replays: u64,
}

/// Entries of the scheduler memo (the decode cache's size: slot = pc & (MEMO − 1)).
const MEMO: usize = 4096;

/// The pipeline state relative to `le`, in a canonical form: everything the scheduler's
/// later decisions depend on (see [`Pipe::snap`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Snap {
    lock: bool,
    /// `le −` bd, br, be, floor, be2, le2 (unlocked; be2/le2 0 when i−2 defines
    /// nothing); in the lockstep state only `rel[0]` = min(le − lock_le, 3).
    rel: [u32; 6],
    streak: u32,
    defs: u64,
    sums: u64,
    /// Windows from `floor` (unlocked only): m1, m2.
    win: [(u64, u64); 5],
}

/// Scheduler memo entry: the last general scheduling of the instruction `key` from the
/// state `in_id` with the access signature (`fsig`, `ram`, `ext`, `out`): its cost, the
/// rule counters it added and the state it left (`snap`, identity `out_id`).
///
/// Exactness: the scheduler only compares times with each other, so an instruction's
/// cost and the state it leaves, relative to `le`, are a function of the state it
/// found, relative to `le`, and of its accesses' classification (fetch class, on-chip
/// blocks, external buses and wait states, transfer outcome). A state identity names
/// one relative state: a state left by a recorded scheduling gets a fresh identity
/// unless it equals the state that entry left last time (then it keeps that one), so
/// equal identities mean equal states, and a hit replays exactly what the scheduler
/// would compute. Recorded only when the instruction's E ends within 20 cycles of its
/// fetch slot (its resource queries then stay within 32 cycles of `floor`, where the
/// windows never drop a booking a query can meet, so the canonical snapshot — windows
/// re-based at `floor` — is equivalent to the real one). The one thing a replay can
/// change: after one, a later instruction whose accesses span more than 32 cycles meets
/// windows based at `floor` rather than wherever they were, which moves the model's
/// own approximation for such spans (see [`Window::fit`]). Test `timing_diff` compares
/// against the general scheduler.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
struct Memo {
    key: u64,
    in_id: u64,
    /// [`Pipe::sig`]: fetch signature, transfer outcome, on-chip accesses.
    sig: u64,
    /// The external accesses (their count follows: each packs non-zero).
    ext: u64,
    cost: u32,
    /// `le − next F slot` after.
    f_rel: u32,
    out_id: u64,
    n_attr: u8,
    attr: [(u8, u32); 4],
    snap: Snap,
}

/// The RPTS steady state: once three repetitions in a row had the same accesses (same
/// on-chip blocks, same buses and wait states), the same cost and the same pipeline
/// state relative to their E, every further repetition with the same accesses is that
/// state shifted by the cost: only `le` advances, the rest is shifted once when the
/// steady state ends. Exact, because nothing else enters the pipeline during RPTS (no
/// fetch, no interrupt) and everything older is below the resource floor by then.
#[derive(Clone, Debug)]
struct Rep {
    on: bool,
    /// `le` when the shift was last applied: the repetitions since then are
    /// `(le − le0) / cost`.
    le0: u64,
    cost: u64,
    ram: u32,
    ext: u64,
    rel: [u64; 7],
    streak: u32,
    attr: [(u8, u64); 4],
    n_attr: u8,
    /// The classified accesses of `rep_end_classified`, and the same while the steady
    /// state is on (`u64::MAX` when off: no classified pair equals it).
    sig: u64,
    sig_on: u64,
    /// Per access position: the last external page classified and its class (see
    /// [`Pipe::classify`]).
    memo: [(u32, u32); 2],
}

impl Default for Rep {
    fn default() -> Self {
        Rep {
            on: false,
            le0: 0,
            cost: 0,
            ram: 0,
            ext: 0,
            rel: [0; 7],
            streak: 0,
            attr: [(0, 0); 4],
            n_attr: 0,
            sig: 0,
            sig_on: u64::MAX,
            memo: [(u32::MAX, 0); 2],
        }
    }
}

impl Default for Pipe {
    fn default() -> Self {
        let mut p = Pipe {
            bd: 0,
            br: 0,
            be: 0,
            le: 0,
            floor: 0,
            win: [Window::default(); 5],
            defs: 0,
            be2: 0,
            le2: 0,
            icache: ICache::default(),
            cur_bd: 0,
            cur_br: 0,
            push_fetch: 0,
            push_reg: 0,
            rule_reg: RuleId::RegConflict,
            f_wait: 0,
            f_rule: RuleId::BusSerial,
            stage_causes: [(RuleId::DataWait, 0); 6],
            ram: 0,
            n_ext: 0,
            ext_sig: 0,
            counters: [0; N_RULES],
            counted_base_from: 0,
            rep: Rep::default(),
            lock: false,
            sums: 0,
            streak: 0,
            lock_le: 0,
            hold: 0,
            fc: 0,
            f_at: AccessTiming::zero_wait(Port::Rom),
            fast: true,
            memo: vec![Memo::default(); MEMO].into_boxed_slice(),
            cur_id: 0,
            virt: false,
            vslot: 0,
            virt_f: 0,
            cur_key: u64::MAX,
            next_id: 1,
            tr: Trace::default(),
            f_pure: false,
            f_ce_mask: 0,
            replay: true,
            replays: 0,
        };
        p.restart(0);
        p
    }
}

/// The RPTS steady state as loop locals: `le`, the classified-access signature that
/// takes the fast step, and its cost.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RepFast {
    /// `le` after the last repetition scheduled by the pipe; the loop's repetitions
    /// since then all took the steady state (`cost` each).
    le0: u64,
    sig_on: u64,
    cost: u64,
    /// Per access position: the last external page classified and its class.
    memo: [(u32, u32); 2],
}

impl RepFast {
    /// The class of access `nth` at `addr` (see [`Pipe::classify`]) when known without
    /// asking the bus.
    #[inline(always)]
    pub(crate) fn class(&self, addr: u32, nth: usize) -> Option<u32> {
        let off = addr.wrapping_sub(0x002F_F800);
        if off < 0x800 {
            return Some(1 + (off >> 10));
        }
        let m = self.memo[nth & 1];
        if m.0 == addr >> 10 {
            Some(m.1)
        } else {
            None
        }
    }

    /// Does the repetition with classified reads `c1`, `c2` take the steady state? If
    /// not, call [`Pipe::rep_slow`].
    #[inline(always)]
    pub(crate) fn steady(&self, c1: u32, c2: u32) -> bool {
        ((c1 as u64) << 32) | c2 as u64 == self.sig_on
    }

    /// How many repetitions (counted from `k` = the repetitions already in `le0`) may
    /// run before the cycle limit `limit_t` or the `budget`: with the steady state on,
    /// as many as start before the limit; otherwise one at a time.
    #[inline(always)]
    pub(crate) fn kmax(&self, k: u64, budget: u64, limit_t: u64) -> u64 {
        if self.le0 >= limit_t {
            return k.min(budget);
        }
        let n = if self.sig_on != u64::MAX { (limit_t - self.le0).div_ceil(self.cost.max(1)) } else { 1 };
        budget.min(k.saturating_add(n))
    }
}

// Fetch classes (`Pipe::fc`).
const FC_NONE: u8 = 0;
const FC_RAM0: u8 = 1;
const FC_RAM1: u8 = 2;
const FC_SLOW: u8 = 3;
/// `FC_BUS + Res` for a zero-wait fetch on an external bus.
const FC_BUS: u8 = 8;

/// One instruction's data accesses in the lockstep state, 16 bits: reads in RAM block 0
/// and 1 (2 bits each), writes in block 0 and 1, buses read (bits 8-10 for Local,
/// Global, Periph) and written (bits 11-13).
type Sum = u64;

/// What flowed out of an executed instruction, as the timing sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Out {
    /// Fell through (or a delayed transfer, or RPTB end-of-block).
    Next,
    /// A standard transfer happened: refill.
    RefillTaken,
    /// A standard conditional transfer was not taken: refill all the same.
    RefillNotTaken,
    /// Delayed branch whose slots were annulled.
    Annulled,
}

/// The timing outcome of an instruction of class `kind` that ended with flow kind
/// `flow` (`super::FLOW_*`).
#[inline(always)]
pub(crate) fn out_of(kind: Kind, flow: u64) -> Out {
    match kind {
        Kind::Normal => Out::Next,
        Kind::Delayed => {
            if flow == super::FLOW_SKIP {
                Out::Annulled
            } else {
                Out::Next
            }
        }
        Kind::Std => {
            if flow == super::FLOW_NEXT {
                Out::RefillNotTaken
            } else {
                Out::RefillTaken
            }
        }
        Kind::Rpts | Kind::Rptb | Kind::Trap => Out::RefillTaken,
    }
}

impl Pipe {
    /// An empty pipeline whose next fetch is at cycle `cycles − 2` (as after a refill
    /// ending at `cycles`): a fresh CPU, a reset, time advanced from outside.
    pub(crate) fn restart(&mut self, cycles: u64) {
        self.virt = false;
        self.cur_id = 0;
        let l = cycles + T0 - 3;
        self.flush_after(l);
        self.defs = 0;
        self.be2 = 0;
        self.le2 = 0;
        self.win = [Window { base: l, m1: 0, m2: 0 }; 5];
        self.floor = l;
        self.hold = 0;
        self.relock();
    }

    /// Time moved on by `d` cycles from outside (a comm-port READY stall or DMA cycle
    /// stealing charged by the chip after a step, the chip's idle fast-forward adding
    /// whole loop passes): every stage time, resource booking and the RPTS steady-state
    /// origin move by `d`, so the pipeline continues exactly as if everything in it had
    /// been held `d` cycles (a held stage holds every stage behind it, reference §2.2).
    /// The state relative to `le` is unchanged, so later costs are those of the
    /// unshifted pipeline: the scheduler only ever compares times with each other.
    pub(crate) fn shift(&mut self, d: u64) {
        self.bd += d;
        self.br += d;
        self.be += d;
        self.le += d;
        self.floor += d;
        self.be2 += d;
        self.le2 += d;
        self.lock_le += d;
        self.hold += d;
        self.cur_bd += d;
        self.cur_br += d;
        self.rep.le0 += d;
        for w in &mut self.win {
            w.base += d;
        }
    }

    /// Pipeline emptied by an instruction whose E ended at `l`: the next fetch is at
    /// l+1, its E at l+4; `le` = l+3 charges the refill to that instruction.
    #[inline(always)]
    fn flush_after(&mut self, l: u64) {
        self.bd = l + 1;
        self.br = l + 2;
        self.be = l + 3;
        self.le = l + 3;
    }

    /// After a refill (nothing in flight uses a resource from the next fetch slot on):
    /// lockstep with an empty history.
    #[inline(always)]
    fn relock(&mut self) {
        // Older writers cannot stall anything after a refill (≥ 3 cycles of gap), and
        // the lockstep history would misplace their times: forget them.
        self.defs = 0;
        self.sums = 0;
        self.streak = 3;
        self.lock = self.fast;
        // Every booking so far is before the next fetch slot: the windows need no
        // clearing when the lockstep ends.
        self.lock_le = self.le.saturating_sub(3);
    }

    /// [`Pipe::relock`] where an interrupt entry's [`Pipe::hold`] may still bar the
    /// lockstep (not needed from the lockstep itself: it is never on while barred).
    #[inline(always)]
    fn relock_held(&mut self) {
        self.relock();
        self.lock &= self.le - 2 > self.hold;
    }

    /// Leave the lockstep state: materialise the stage times and rebuild the windows
    /// from `sums` (only what can still meet a future access: from the next fetch slot
    /// `le − 2` on).
    #[inline(never)]
    pub(crate) fn unlock(&mut self) {
        self.materialize();
        if !self.lock {
            return;
        }
        self.lock = false;
        let le = self.le;
        self.bd = le - 2;
        self.br = le - 1;
        self.be = le;
        self.be2 = le - 1;
        self.le2 = le - 1;
        self.floor = le - 2;
        if le - self.lock_le < 3 {
            // Bookings of the instructions in `sums` may still be in the windows.
            self.win = [Window { base: le - 8, m1: 0, m2: 0 }; 5];
        }
        let s1 = self.sums & 0xFFFF;
        let s2 = (self.sums >> 16) & 0xFFFF;
        let s3 = (self.sums >> 32) & 0xFFFF;
        if s1 != 0 {
            self.book_sum(s1, true, le - 1);
            self.book_sum(s1, false, le);
        }
        if s2 != 0 {
            self.book_sum(s2, true, le - 2);
            self.book_sum(s2, false, le - 1);
        }
        if s3 != 0 {
            self.book_sum(s3, false, le - 2);
        }
    }

    /// Book a [`Sum`]'s reads (or writes) at cycle t.
    fn book_sum(&mut self, sum: Sum, reads: bool, t: u64) {
        let floor = self.floor;
        let (ram, buses) = if reads { (sum & 0xF, (sum >> 8) & 7) } else { ((sum >> 4) & 0xF, (sum >> 11) & 7) };
        for b in 0..2 {
            let n = ((ram >> (2 * b)) & 3) as u32;
            if n != 0 {
                self.win[b as usize].take_ram(t, n, floor);
            }
        }
        for k in 0..3 {
            if buses >> k & 1 != 0 {
                self.win[Res::Local as usize + k].take_bus(t, 1, floor);
            }
        }
    }

    /// The [`Sum`] of the instruction in flight, if its accesses fit the lockstep form
    /// (at most 2 per RAM block and stage, zero-wait external accesses, one per bus and
    /// stage).
    #[inline(always)]
    fn cur_sum(&self, s: &Static) -> Option<Sum> {
        if !s.mem {
            return Some(0);
        }
        let ram = self.ram;
        let mut sum: Sum = 0;
        if ram != 0 {
            if ram & 0xFCFC_FCFC != 0 {
                return None; // 3 or more in a block
            }
            let r = ram as u64;
            sum = (r & 3) | ((r >> 8 & 3) << 2) | ((r >> 16 & 3) << 4) | ((r >> 24 & 3) << 6);
        }
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.dur != 1 || !(2..=4).contains(&e.res) {
                return None;
            }
            let bit = 1u64 << (8 + (e.res - 2) as u64 + 3 * e.write as u64);
            if sum & bit != 0 {
                return None;
            }
            sum |= bit;
        }
        Some(sum)
    }

    /// The lockstep test of the instruction in flight with access sum `cur`: its fetch
    /// (at le−2, with i−2's reads and i−3's writes) and its reads (at le, with i−1's
    /// writes) have room; its writes (at le+1) meet only younger stages.
    #[inline(always)]
    fn lock_fits(&self, cur: Sum) -> bool {
        let s1 = self.sums & 0xFFFF;
        let s2 = (self.sums >> 16) & 0xFFFF;
        let s3 = (self.sums >> 32) & 0xFFFF;
        // Reads of i against writes of i−1, per RAM block (2 bits each) and per bus.
        let r_ram = cur & 0xF;
        let w1 = (s1 >> 4) & 0xF;
        let ok_r = (r_ram & 3) + (w1 & 3) <= 2 && (r_ram >> 2) + (w1 >> 2) <= 2 && (cur >> 8) & (s1 >> 11) & 7 == 0;
        let ok_f = match self.fc {
            FC_NONE => true,
            FC_RAM0 => 1 + (s2 & 3) + ((s3 >> 4) & 3) <= 2,
            FC_RAM1 => 1 + ((s2 >> 2) & 3) + ((s3 >> 6) & 3) <= 2,
            FC_SLOW => false,
            r => {
                let bit = 1u64 << ((r - FC_BUS - Res::Local as u8) & 7);
                ((s2 >> 8) | (s3 >> 11)) & bit == 0
            }
        };
        ok_r && ok_f
    }

    /// The pipeline state relative to `le`, when it is compact enough to compare: in
    /// the lockstep state (no RPTS steady state) everything later costs depend on is the
    /// interlock history, the access sums, the streak (≥ 3 all alike), how long ago the
    /// lockstep began (only `< 3` matters, see [`Pipe::unlock`]) and the instruction
    /// cache; the stage times follow from `le` and the resource windows hold nothing a
    /// later access can meet. Two pipelines with equal keys schedule every later
    /// instruction identically up to a shift of time. `None` outside the lockstep state.
    pub(crate) fn steady_key(&self) -> Option<[u64; 8]> {
        let (lock, sums, defs, streak, since) = if self.virt {
            let n = &self.memo[self.vslot as usize].snap;
            (n.lock, n.sums, n.defs, n.streak, n.rel[0] as u64)
        } else {
            (self.lock, self.sums, self.defs, self.streak.min(3), (self.le - self.lock_le).min(3))
        };
        if !lock || self.rep.on {
            return None;
        }
        let c = &self.icache;
        let tp = |k: usize| (c.tag[k] as u64) << 32 | c.present[k] as u64;
        let lru = u32::from_le_bytes(c.lru) as u64;
        let misc = (streak as u64) | since << 8 | (self.fast as u64) << 16 | lru << 32;
        Some([sums, defs, misc, tp(0), tp(1), tp(2), tp(3), 0])
    }

    /// The canonical relative state (see [`Snap`]); `None` if the windows cannot be
    /// re-based at `floor` (a booking before it that still matters cannot happen, one
    /// more than 64 cycles after it).
    fn snap(&self) -> Option<Snap> {
        let le = self.le;
        let mut n = Snap { lock: self.lock, streak: self.streak.min(3), defs: self.defs, sums: self.sums, ..Snap::default() };
        if self.lock {
            n.rel[0] = (le - self.lock_le).min(3) as u32;
            return Some(n);
        }
        let two = (self.defs >> 32) & 0x3FFF != 0;
        let r = |x: u64| le.checked_sub(x).filter(|&d| d < 1 << 20).map(|d| d as u32);
        n.rel = [
            r(self.bd)?,
            r(self.br)?,
            r(self.be)?,
            r(self.floor)?,
            if two { r(self.be2)? } else { 0 },
            if two { r(self.le2)? } else { 0 },
        ];
        let f = self.floor;
        for (k, w) in self.win.iter().enumerate() {
            n.win[k] = if w.base <= f {
                let sh = f - w.base;
                if sh >= 64 {
                    (0, 0)
                } else {
                    (w.m1 >> sh, w.m2 >> sh)
                }
            } else {
                let sh = w.base - f;
                if sh >= 64 || (sh > 0 && w.m1 >> (64 - sh) != 0) {
                    return None;
                }
                (w.m1 << sh, w.m2 << sh)
            };
        }
        Some(n)
    }

    /// Make the real fields the state `n` at the current `le`.
    fn restore(&mut self, n: &Snap) {
        let le = self.le;
        self.lock = n.lock;
        self.streak = n.streak;
        self.defs = n.defs;
        self.sums = n.sums;
        if n.lock {
            self.lock_le = le - n.rel[0] as u64;
            self.bd = le - 2;
            self.br = le - 1;
            self.be = le;
            self.floor = le - 2;
            self.be2 = le;
            self.le2 = le;
            self.win = [Window { base: le - 8, m1: 0, m2: 0 }; 5];
            return;
        }
        self.bd = le - n.rel[0] as u64;
        self.br = le - n.rel[1] as u64;
        self.be = le - n.rel[2] as u64;
        self.floor = le - n.rel[3] as u64;
        self.be2 = le - n.rel[4] as u64;
        self.le2 = le - n.rel[5] as u64;
        self.lock_le = le;
        let f = self.floor;
        for (w, &(m1, m2)) in self.win.iter_mut().zip(n.win.iter()) {
            *w = Window { base: f, m1, m2 };
        }
    }

    /// Leave the virtual state: the real fields become the state it names.
    #[inline(always)]
    fn materialize(&mut self) {
        if self.virt {
            self.materialize_now();
        }
    }

    #[cold]
    #[inline(never)]
    fn materialize_now(&mut self) {
        self.virt = false;
        let n = self.memo[self.vslot as usize].snap;
        self.restore(&n);
    }

    /// `cycles` in H1 cycles.
    #[inline(always)]
    pub(crate) fn cycles(&self) -> u64 {
        self.le - T0
    }

    /// The F slot of the next instruction (cycles): where an interrupt is acknowledged.
    #[inline(always)]
    pub(crate) fn next_fetch_cycle(&self) -> u64 {
        self.f_slot().saturating_sub(T0)
    }

    #[inline(always)]
    fn count(&mut self, r: RuleId, n: u64) {
        self.counters[r as usize] += n;
    }

    // ------------------------------------------------------------ per instruction

    // ------------------------------------------------------------ RPTS repetitions

    /// Open the access record of an RPTS repetition (no fetch; its D/R/E are scheduled
    /// by [`Pipe::rep_end`] once the accesses are known).
    #[inline(always)]
    pub(crate) fn rep_begin(&mut self) {
        self.ram = 0;
        self.n_ext = 0;
        self.ext_sig = 0;
    }

    /// Classify one access of an RPTS repetition for [`Pipe::rep_end_classified`]: 1/2
    /// for RAM block 0/1, else `0x8000_0000 | Ext::pack` (asks the bus; see
    /// [`RepFast::class`] for the cheap cases). Within one run of repetitions an
    /// external-memory answer (local or global bus) is reused for the rest of its
    /// 1024-word page (the memory-interface configuration does not change under RPTS);
    /// peripheral-bus accesses are always asked. `nth` is the access's position in the
    /// instruction (for the `set_now` estimate).
    #[inline(never)]
    fn classify_bus<B: Bus>(&mut self, bus: &mut B, addr: u32, kind: AccessKind, nth: usize) -> u32 {
        let write = kind == AccessKind::Write;
        bus.set_now(self.le - T0 + write as u64 + nth as u64);
        let at: AccessTiming = bus.access_timing(addr, kind);
        if at.port == Port::Peripheral {
            self.trace_reset(); // as in `note`
        }
        let c = match at.port {
            Port::Ram0 | Port::Ram1 if at.wait == 0 => 1 + res_of(at.port) as u32,
            p => 0x8000_0000 | Ext { res: res_of(p) as u8, write, dur: 1 + at.wait }.pack() as u32,
        };
        if at.port.is_external() {
            self.rep.memo[nth & 1] = (addr >> 10, c);
        }
        c
    }

    /// Record a classified access as [`Pipe::note`] would have.
    #[inline(always)]
    fn apply_class(&mut self, c: u32, write: bool) {
        if c & 0x8000_0000 != 0 {
            let e = Ext::unpack((c & 0xFFFF) as u64);
            self.push_ext(Res::from(e.res), e.write, e.dur);
        } else if c != 0 {
            self.ram += 1 << ((c - 1 + 2 * write as u32) * 8);
        }
    }

    /// The steady-state registers of a repetition loop, kept in locals by the loop:
    /// see [`RepFast`].
    #[inline(always)]
    pub(crate) fn rep_fast(&self) -> RepFast {
        RepFast { le0: self.le, sig_on: self.rep.sig_on, cost: self.rep.cost, memo: self.rep.memo }
    }

    /// [`RepFast::class`] did not know: ask the bus (and remember external pages).
    #[inline(never)]
    pub(crate) fn classify_slow<B: Bus>(
        &mut self,
        f: &mut RepFast,
        bus: &mut B,
        addr: u32,
        kind: AccessKind,
        nth: usize,
    ) -> u32 {
        let c = self.classify_bus(bus, addr, kind, nth);
        f.memo = self.rep.memo;
        c
    }

    /// A repetition that is not [`RepFast::steady`], after `fast` steady ones since
    /// `f` was taken: schedule it here and refresh `f`.
    #[inline(never)]
    pub(crate) fn rep_slow(&mut self, f: &mut RepFast, fast: u64, s: &Static, c1: u32, c2: u32) {
        self.le = f.le0 + fast * f.cost;
        self.rep_end_classified(s, c1, c2);
        *f = self.rep_fast();
    }

    /// The loop is done: `fast` steady repetitions since `f` was taken.
    #[inline(always)]
    pub(crate) fn rep_fast_done(&mut self, f: RepFast, fast: u64) {
        self.le = f.le0 + fast * f.cost;
    }

    /// Close an RPTS repetition whose two reads were classified ([`Pipe::classify`]):
    /// the same as noting them and calling [`Pipe::rep_end`], cheaper in the steady
    /// state.
    #[inline(always)]
    pub(crate) fn rep_end_classified(&mut self, s: &Static, c1: u32, c2: u32) {
        let sig = ((c1 as u64) << 32) | c2 as u64;
        if sig == self.rep.sig_on {
            self.le += self.rep.cost;
            return;
        }
        self.rep_begin();
        self.apply_class(c1, false);
        self.apply_class(c2, false);
        self.rep_general(s);
        self.rep.sig = sig;
        self.rep.sig_on = if self.rep.on { sig } else { u64::MAX };
    }

    /// Close an RPTS repetition.
    #[inline(always)]
    pub(crate) fn rep_end(&mut self, s: &Static) {
        if self.rep.on && self.ram == self.rep.ram && self.ext_sig == self.rep.ext {
            self.le += self.rep.cost;
            return;
        }
        self.rep_general(s);
    }

    #[inline(never)]
    fn rep_general(&mut self, s: &Static) {
        self.unlock();
        self.cur_id = 0;
        self.rep_flush();
        let snap = self.counters;
        self.schedule_fd(s, self.bd, self.bd);
        let cost = self.post_general(s, Out::Next);
        // No lockstep under RPTS: the steady state below shifts the materialised times.
        self.lock = false;
        self.streak = 0;
        let le = self.le;
        let rel = [
            le - self.bd,
            le - self.br,
            le - self.be,
            le - self.be2.min(le),
            le - self.le2.min(le),
            0,
            0,
        ];
        let mut attr = [(0u8, 0u64); 4];
        let mut n_attr = 0u8;
        let mut fits = true;
        for (k, (&a, &b)) in self.counters.iter().zip(snap.iter()).enumerate() {
            if a != b {
                if (n_attr as usize) < attr.len() {
                    attr[n_attr as usize] = (k as u8, a - b);
                    n_attr += 1;
                } else {
                    fits = false;
                }
            }
        }
        let r = &mut self.rep;
        let same = fits
            && r.ram == self.ram
            && r.ext == self.ext_sig
            && r.rel == rel
            && r.cost == cost
            && r.n_attr == n_attr
            && r.attr == attr;
        if same {
            r.streak += 1;
        } else {
            r.cost = cost;
            r.ram = self.ram;
            r.ext = self.ext_sig;
            r.rel = rel;
            r.streak = 0;
            r.attr = attr;
            r.n_attr = n_attr;
        }
        r.on = r.streak >= 3 && fits && self.fast;
        r.le0 = le;
    }

    /// Apply the shift of the repetitions taken in the steady state.
    #[inline(always)]
    fn rep_flush(&mut self) {
        if self.rep.on && self.le != self.rep.le0 {
            self.rep_flush_now();
        }
    }

    #[inline(never)]
    fn rep_flush_now(&mut self) {
        let d = self.le - self.rep.le0;
        let n = d / self.rep.cost.max(1);
        self.bd += d;
        self.br += d;
        self.be += d;
        self.floor += d;
        self.be2 += d;
        self.le2 += d;
        for w in &mut self.win {
            w.base += d;
        }
        for k in 0..self.rep.n_attr as usize {
            let (r, a) = self.rep.attr[k];
            self.counters[r as usize] += a * n;
        }
        self.rep.le0 = self.le;
    }

    /// End of an RPTS run of repetitions (last one done, or the loop left early).
    #[inline(always)]
    pub(crate) fn rep_stop(&mut self) {
        self.rep_flush();
        self.rep.on = false;
        self.rep.sig_on = u64::MAX;
        self.rep.streak = 0;
        self.rep.memo = [(u32::MAX, 0); 2];
    }

    /// Schedule F and D of the instruction at `pc` (fetched from memory unless
    /// `fetched` is false: an RPTS repetition) and open its access record.
    ///
    /// In the lockstep state (see [`Pipe::lock`]) only the fetch is classified and
    /// the interlocks tested; `post` checks the rest.
    ///
    /// `key` names the instruction as for [`Pipe::post`]. While a loop pass is replayed
    /// (see [`Trace`]) the instruction that matches the next entry takes its fetch class
    /// from there; any other ends the replay first.
    #[inline(always)]
    pub(crate) fn pre<B: Bus>(&mut self, bus: &mut B, pc: u32, st: u32, s: &Static, fetched: bool, key: u64) {
        debug_assert!(!self.rep.on || self.le == self.rep.le0, "RPTS steady state not flushed");
        if self.tr.on {
            let e = &self.tr.steps[self.tr.i as usize & (trace::MAX - 1)];
            if e.key == key && fetched && st & e.ce_mask == 0 {
                if s.mem {
                    self.ram = 0;
                    self.n_ext = 0;
                    self.ext_sig = 0;
                }
                return;
            }
            self.replay_exit();
        }
        let fc = if !fetched {
            self.f_pure = false;
            FC_NONE
        } else {
            let off = pc.wrapping_sub(0x002F_F800);
            if off < 0x800 {
                self.f_pure = true;
                self.f_ce_mask = 0;
                FC_RAM0 + (off >> 10) as u8
            } else {
                self.fetch_class(bus, pc, st)
            }
        };
        self.fc = fc;
        if s.mem {
            self.ram = 0;
            self.n_ext = 0;
            self.ext_sig = 0;
        }
        if self.deferred() {
            // Scheduling deferred to `post`: a memo hit needs none.
            return;
        }
        self.pre_sched(s, fc);
    }

    /// Is the scheduling of the instruction in flight deferred to `post` (a memo may
    /// replay it)? Nothing between `pre` and `post` changes the answer.
    #[inline(always)]
    fn deferred(&self) -> bool {
        self.virt || (self.cur_id != 0 && self.fast)
    }

    /// The scheduling part of [`Pipe::pre`] (the fetch already classified as `fc`).
    #[inline(always)]
    fn pre_sched(&mut self, s: &Static, fc: u8) {
        if self.lock {
            let h = self.defs;
            let ilk = (s.use_ as u64 & (h | h >> 32) & 0x1FFF) | (s.modm as u64 & (h >> 16) & 0x1FFF);
            if ilk == 0 && fc != FC_SLOW {
                return;
            }
            self.unlock();
        }
        self.pre_general(s, fc);
    }

    /// F and D on the resource windows (the general path).
    #[inline(always)]
    fn pre_general(&mut self, s: &Static, fc: u8) {
        let bf = self.bd;
        self.floor = bf;
        let floor = bf;
        let df = match fc {
            FC_NONE => bf,
            FC_RAM0 | FC_RAM1 => {
                let t = self.win[(fc - FC_RAM0) as usize].take_ram(bf, 1, floor);
                if t != bf {
                    self.f_wait = 0;
                    self.f_rule = RuleId::RamDual;
                }
                t
            }
            FC_SLOW => {
                let at = self.f_at;
                self.fetch_bus_slow(at, bf)
            }
            r => {
                // Zero-wait external fetch on bus `r - FC_BUS`.
                let w = &mut self.win[(r - FC_BUS) as usize & 7];
                if w.try_take1(bf, floor) {
                    bf
                } else {
                    let s = w.take_bus(bf, 1, floor);
                    self.f_wait = 0;
                    self.f_rule = RuleId::BusSerial;
                    s
                }
            }
        };
        self.schedule_fd(s, bf, df);
    }

    /// The F slot of the instruction being classified (internal time).
    #[inline(always)]
    fn f_slot(&self) -> u64 {
        if self.virt {
            self.le - self.virt_f
        } else if self.lock {
            self.le - 2
        } else {
            self.bd
        }
    }

    /// A fetch outside on-chip RAM: the cache (external memory with CE = 1), else a
    /// bus: `FC_NONE` (hit), `FC_BUS + r` (zero-wait external bus r) or `FC_SLOW`
    /// (anything else; the answer kept in `f_at`).
    #[inline(always)]
    fn fetch_class<B: Bus>(&mut self, bus: &mut B, pc: u32, st: u32) -> u8 {
        let cacheable = pc.wrapping_sub(0x0010_0000) >= 0x0020_0000;
        let ce = st & St::CE.bits();
        // Not replayable when the cache's state (changed by every fetch) decides.
        self.f_pure = !(cacheable && ce != 0);
        if !self.f_pure && self.icache.fetch(pc, st & St::CF.bits() != 0) {
            return FC_NONE;
        }
        bus.set_now(self.f_slot() - T0);
        let at = bus.access_timing(pc, AccessKind::Fetch);
        if at.wait == 0 && at.port.is_external() {
            self.f_ce_mask = if cacheable { St::CE.bits() } else { 0 };
            return FC_BUS + res_of(at.port) as u8;
        }
        self.f_pure = false; // the answer (strobe, wait states) is not in the class
        self.f_at = at;
        FC_SLOW
    }

    /// D and the earliest R of the instruction whose F slot was `bf` and whose fetch
    /// ended at `df`.
    #[inline(always)]
    fn schedule_fd(&mut self, s: &Static, bf: u64, df: u64) {
        self.floor = bf;
        let nominal = (bf + 1).max(self.br);
        let mut bd = (df + 1).max(self.br);
        self.push_fetch = bd - nominal;
        let h = self.defs;
        if (s.use_ as u64 & (h | h >> 32) & 0x1FFF) | (s.modm as u64 & (h >> 16) & 0x1FFF) != 0 {
            let b0 = bd;
            bd = self.interlock(s, bd);
            self.push_reg = bd - b0;
        } else {
            self.push_reg = 0;
        }
        self.cur_bd = bd;
        let br = (bd + 1).max(self.be);
        self.cur_br = br;
    }

    #[inline(never)]
    fn fetch_bus_slow(&mut self, at: AccessTiming, bf: u64) -> u64 {
        let floor = self.floor;
        self.f_wait = at.wait as u64;
        self.f_rule = RuleId::BusSerial;
        match res_of(at.port) {
            Res::None => bf + at.wait as u64,
            r @ (Res::Ram0 | Res::Ram1) => {
                self.f_rule = RuleId::RamDual;
                self.win[r as usize].take_ram(bf, 1, floor) + at.wait as u64
            }
            r => {
                let d = 1 + at.wait;
                let s = self.win[r as usize].take_bus(bf, d, floor);
                s + d as u64 - 1
            }
        }
    }

    /// D start after the register interlocks (slow path).
    #[cold]
    #[inline(never)]
    fn interlock(&mut self, s: &Static, bd: u64) -> u64 {
        let mut t = bd;
        let mut why = RuleId::RegConflict;
        for (bits, be, le) in [(self.defs as u32, self.be, self.le), ((self.defs >> 32) as u32, self.be2, self.le2)] {
            let def = (bits & 0x1FFF) as u16;
            let early = bits & 0x2000 != 0;
            if s.use_ & def != 0 {
                let avail = if early { be } else { le + 1 };
                if avail > t {
                    t = avail;
                    why = if early { RuleId::RegLda } else { RuleId::RegConflict };
                }
            }
        }
        let rd0 = ((self.defs >> 16) & 0x1FFF) as u16;
        if s.modm & rd0 != 0 && self.be > t {
            t = self.be;
            why = RuleId::RegReadModify;
        }
        self.rule_reg = why;
        t
    }

    /// Note one data access of the instruction in flight (called by the executor before
    /// the access). On-chip RAM is classified here; anything else asks the bus.
    #[inline(always)]
    pub(crate) fn note<B: Bus>(&mut self, bus: &mut B, addr: u32, kind: AccessKind) {
        let off = addr.wrapping_sub(0x002F_F800);
        let write = kind == AccessKind::Write;
        if off < 0x800 {
            self.ram += 1 << (((off >> 10) + 2 * write as u32) * 8);
        } else {
            // The estimated start of the access's stage: R for reads (in a steady
            // pipeline the cycle the previous instruction's E ended), E for writes, later
            // accesses of the instruction a cycle later each.
            bus.set_now(self.le - T0 + write as u64 + self.n_ext as u64);
            let at: AccessTiming = bus.access_timing(addr, kind);
            match at.port {
                Port::Ram0 | Port::Ram1 => self.note_ram_port(at, write),
                Port::Peripheral => self.note_periph(at, write),
                p => self.push_ext(res_of(p), write, 1 + at.wait),
            }
        }
    }

    /// A peripheral-bus access: fetch answers may change (see [`Pipe::trace_reset`]).
    #[cold]
    fn note_periph(&mut self, at: AccessTiming, write: bool) {
        self.trace_reset();
        self.push_ext(Res::Periph, write, 1 + at.wait);
    }

    /// The bus says on-chip RAM for an address outside the RAM blocks (a board remap).
    #[cold]
    fn note_ram_port(&mut self, at: AccessTiming, write: bool) {
        let res = res_of(at.port);
        self.ram += 1 << ((res as u32 + 2 * write as u32) * 8);
        if at.wait != 0 {
            self.push_ext(Res::None, write, 1 + at.wait);
        }
    }

    #[inline(always)]
    fn push_ext(&mut self, res: Res, write: bool, dur: u32) {
        let n = self.n_ext as u32;
        if n < 4 {
            self.ext_sig |= Ext { res: res as u8, write, dur }.pack() << (16 * n);
            self.n_ext += 1;
        } else {
            self.push_ext_fold(dur);
        }
    }

    /// More than 4 external accesses in one instruction: fold into the last one.
    #[cold]
    fn push_ext_fold(&mut self, dur: u32) {
        let mut e = self.ext_at(3);
        e.dur += dur;
        self.ext_sig = (self.ext_sig & 0x0000_FFFF_FFFF_FFFF) | (e.pack() << 48);
    }

    #[inline(always)]
    fn ext_at(&self, k: usize) -> Ext {
        Ext::unpack(self.ext_sig >> (16 * k))
    }

    /// Schedule R and E of the instruction in flight and close it. Returns the cycles it
    /// cost (the advance of `le`).
    #[inline(always)]
    pub(crate) fn post(&mut self, s: &Static, flow: u64, key: u64) -> u64 {
        if self.tr.on {
            if let Some(c) = self.replay_post(s, flow) {
                return c;
            }
        }
        let out = out_of(s.kind, flow);
        self.cur_key = key;
        if self.deferred() {
            let in_id = self.cur_id;
            if let Some(c) = self.memo_hit(out) {
                if s.kind != Kind::Rpts && self.f_pure {
                    let h = trace::hit(self.vslot, self.fc, flow, self.f_ce_mask != 0);
                    if self.tr.add(key, in_id, h, flow) {
                        self.trace_start();
                    }
                } else {
                    self.tr.n = 0;
                }
                return c;
            }
            self.tr.n = 0; // the chain of hits is broken
            self.materialize();
            let fc = self.fc;
            self.pre_sched(s, fc);
        }
        self.tr.n = 0;
        if !self.fast || self.cur_key == u64::MAX {
            self.cur_id = 0;
            return self.post_sched(s, out);
        }
        self.post_record(s, out)
    }

    /// The replayed instruction in flight against its entry: if it met the recorded
    /// flow and data accesses (an instruction without data accesses keeps the record of
    /// the last one that had some, which the replay saw matched), apply the entry; else
    /// end the replay (the instruction then meets its memo entry as usual).
    #[inline(always)]
    fn replay_post(&mut self, s: &Static, flow: u64) -> Option<u64> {
        let e = &self.tr.steps[self.tr.i as usize & (trace::MAX - 1)];
        if e.flow as u64 == flow && (!s.mem || ((e.ram ^ self.ram) as u64 | (e.ext ^ self.ext_sig)) == 0) {
            let cost = e.cost as u64;
            self.le += cost;
            for k in 0..e.n_attr as usize {
                let (r, a) = e.attr[k];
                self.counters[r as usize] += a as u64;
            }
            self.tr.i = e.next as u32;
            return Some(cost);
        }
        self.replay_exit();
        None
    }

    /// End the replay: the virtual state the last replayed entry's memo hit would have
    /// left (memo entries do not change while a trace replays: nothing records), and the
    /// fetch class of the instruction in flight if it is the next entry's.
    #[cold]
    #[inline(never)]
    fn replay_exit(&mut self) {
        let e = *self.tr.last();
        self.fc = self.tr.steps[self.tr.i as usize & (trace::MAX - 1)].fc;
        self.tr.on = false;
        self.tr.n = 0;
        self.virt = true;
        self.vslot = ((e.key >> 32) as usize & (MEMO - 1)) as u32;
        let m = &self.memo[self.vslot as usize];
        self.virt_f = m.f_rel as u64;
        self.cur_id = m.out_id;
    }

    /// Forget the collected pass and end any replay: at the start and end of every
    /// execute-loop call (fetch answers are kept only within one), before an interrupt
    /// entry and an RPTS run (they move the pipeline outside `pre`/`post`), and after a
    /// peripheral-bus access (memory-interface configuration lives there).
    #[inline(always)]
    pub(crate) fn trace_reset(&mut self) {
        if self.tr.on {
            self.replay_exit();
        }
        self.tr.n = 0;
    }

    /// The collected hits closed a cycle: build its entries from the memo (unchanged
    /// since the hits: only a miss records) and replay it, unless the hits do not chain
    /// (each one's output identity the next one's input; always so between two resets).
    #[cold]
    #[inline(never)]
    fn trace_start(&mut self) {
        let n = self.tr.n as usize;
        if !self.replay {
            self.tr.n = 0;
            return;
        }
        for k in 0..n {
            let h = self.tr.hits[k];
            let m = &self.memo[(h & 0xFFF) as usize];
            let nxt = &self.memo[(self.tr.hits[(k + 1) % n] & 0xFFF) as usize];
            let next_in = if k + 1 == n { self.tr.head_in } else { nxt.in_id };
            if m.out_id != next_in {
                self.tr.n = 0;
                return;
            }
            self.tr.steps[k] = Step {
                key: m.key,
                ext: m.ext,
                ram: (m.sig >> 32) as u32,
                cost: m.cost,
                ce_mask: if h >> 31 != 0 { St::CE.bits() } else { 0 },
                flow: ((h >> 24) & 0xF) as u8,
                fc: ((h >> 16) & 0xF) as u8,
                next: 0,
                n_attr: m.n_attr,
                attr: m.attr,
            };
        }
        self.tr.start();
        self.replays += 1;
    }

    /// The access signature of the instruction in flight with outcome `out`: fetch class
    /// (4 bits; a slow fetch's resource and wait states above), outcome, on-chip
    /// accesses (high half).
    #[inline(always)]
    fn sig(&self, out: Out) -> u64 {
        let mut f = self.fc as u64 | (out as u64) << 4;
        if self.fc == FC_SLOW {
            f |= (res_of(self.f_at.port) as u64) << 8 | (self.f_at.wait.min(0xFFFF) as u64) << 16;
        }
        f | (self.ram as u64) << 32
    }

    /// Replay the memo of the instruction in flight if it matches.
    #[inline(always)]
    fn memo_hit(&mut self, out: Out) -> Option<u64> {
        let slot = ((self.cur_key >> 32) as usize) & (MEMO - 1);
        let m = &self.memo[slot];
        if (m.key ^ self.cur_key) | (m.in_id ^ self.cur_id) | (m.sig ^ self.sig(out)) | (m.ext ^ self.ext_sig) != 0 {
            return None;
        }
        let cost = m.cost as u64;
        self.le += cost;
        self.virt_f = m.f_rel as u64;
        self.cur_id = m.out_id;
        for k in 0..m.n_attr as usize {
            let (r, a) = m.attr[k];
            self.counters[r as usize] += a as u64;
        }
        self.virt = true;
        self.vslot = slot as u32;
        Some(cost)
    }

    /// Schedule the instruction in flight (general or lockstep path) and record it in the
    /// memo.
    #[inline(never)]
    fn post_record(&mut self, s: &Static, out: Out) -> u64 {
        let in_id = self.cur_id;
        let floor0 = self.f_slot();
        let before = self.counters;
        let (sig, ext) = (self.sig(out), self.ext_sig);
        let cost = self.post_sched(s, out);
        self.cur_id = 0;
        if self.le - floor0 > 20 {
            return cost;
        }
        let Some(snap) = self.snap() else { return cost };
        let mut attr = [(0u8, 0u32); 4];
        let mut n_attr = 0usize;
        for (k, (&a, &b)) in self.counters.iter().zip(before.iter()).enumerate() {
            if a != b {
                if n_attr == attr.len() || a - b > u32::MAX as u64 {
                    return cost;
                }
                attr[n_attr] = (k as u8, (a - b) as u32);
                n_attr += 1;
            }
        }
        let f_rel = self.le - self.f_slot();
        let slot = ((self.cur_key >> 32) as usize) & (MEMO - 1);
        let m = &mut self.memo[slot];
        let out_id = if m.key == self.cur_key && m.snap == snap && m.out_id != 0 {
            m.out_id
        } else {
            let id = self.next_id;
            self.next_id += 1;
            id
        };
        *m = Memo {
            key: self.cur_key,
            in_id: if in_id == 0 { u64::MAX } else { in_id },
            sig,
            ext,
            n_attr: n_attr as u8,
            cost: cost as u32,
            f_rel: f_rel as u32,
            attr,
            out_id,
            snap,
        };
        self.cur_id = out_id;
        cost
    }

    /// R and E (lockstep or general path) of the instruction in flight.
    #[inline(always)]
    fn post_sched(&mut self, s: &Static, out: Out) -> u64 {
        if self.lock {
            if let Some(cur) = self.cur_sum(s) {
                if self.lock_fits(cur) {
                    self.le += 1;
                    self.sums = ((self.sums << 16) | cur) & 0xFFFF_FFFF_FFFF;
                    self.defs = (self.defs << 32) | s.hist as u64;
                    if out == Out::Next {
                        return 1;
                    }
                    return 1 + self.lock_transfer(s, out);
                }
            }
            self.unlock();
            let fc = self.fc;
            self.pre_general(s, fc);
        }
        self.post_general(s, out)
    }

    /// A transfer that kept the lockstep up to its own E (`le`): the refill or the
    /// annulled slots, after which the pipeline is lockstep again with an empty
    /// history. Returns the extra cycles.
    #[inline(never)]
    fn lock_transfer(&mut self, s: &Static, out: Out) -> u64 {
        let le = self.le;
        match out {
            Out::Annulled => {
                self.le += 3;
                self.count(RuleId::Annulled, 3);
            }
            _ => {
                let (rule, extra) = match s.kind {
                    Kind::Trap => (RuleId::Trap, 1),
                    Kind::Rpts => (RuleId::RptsSetup, 0),
                    Kind::Rptb => (RuleId::RptbSetup, 0),
                    _ if out == Out::RefillTaken => (RuleId::StdTaken, 0),
                    _ => (RuleId::StdNotTaken, 0),
                };
                self.flush_after(le + extra);
                self.count(rule, 3 + extra);
            }
        }
        self.relock();
        self.le - le
    }

    /// R and E on the resource windows (the general path).
    #[inline(never)]
    fn post_general(&mut self, s: &Static, out: Out) -> u64 {
        let br = self.cur_br;
        let le_prev = self.le;
        let bd_prev = self.bd;
        let prev_shaped = bd_prev + 2 == le_prev && self.br + 1 == le_prev && self.be == le_prev;
        let (de, be, data) = if !s.mem || (self.ram == 0 && self.n_ext == 0) {
            // No data access at all: R and E one cycle each.
            let be = (br + 1).max(le_prev + 1);
            (be, be, false)
        } else if let Some(be) = self.data_nominal(br, le_prev) {
            (be, be, false)
        } else {
            let (de, be) = self.data_stages(br, le_prev);
            (de, be, true)
        };
        // Did this instruction keep the lockstep shape (no delay anywhere)?
        let nominal = prev_shaped
            && !data
            && self.push_fetch == 0
            && self.push_reg == 0
            && self.cur_bd == bd_prev + 1
            && de == le_prev + 1
            && be == de;
        let mut le = de;
        let cost_core = le - le_prev;
        if cost_core > 1 {
            self.attribute(cost_core - 1, data);
        }
        // Interlock history.
        self.be2 = self.be;
        self.le2 = self.le;
        self.defs = (self.defs << 32) | s.hist as u64;
        self.bd = self.cur_bd;
        self.br = br;
        self.be = be;
        self.le = le;
        match out {
            Out::Next => {
                let sum = if nominal { self.cur_sum(s) } else { None };
                match sum {
                    Some(sum) => {
                        self.sums = ((self.sums << 16) | sum) & 0xFFFF_FFFF_FFFF;
                        self.streak += 1;
                        if self.streak >= 3 && self.fast && self.le - 2 > self.hold {
                            self.lock = true;
                            self.lock_le = self.le;
                        }
                    }
                    None => self.streak = 0,
                }
            }
            Out::RefillTaken | Out::RefillNotTaken => {
                let (rule, extra) = match s.kind {
                    Kind::Trap => (RuleId::Trap, 1),
                    Kind::Rpts => (RuleId::RptsSetup, 0),
                    Kind::Rptb => (RuleId::RptbSetup, 0),
                    _ if out == Out::RefillTaken => (RuleId::StdTaken, 0),
                    _ => (RuleId::StdNotTaken, 0),
                };
                self.flush_after(le + extra);
                self.count(rule, 3 + extra);
                le = self.le;
                self.relock_held();
            }
            Out::Annulled => {
                let shaped = self.bd + 2 == self.le && self.br + 1 == self.le && self.be == self.le;
                self.bd += 3;
                self.br += 3;
                self.be += 3;
                self.le += 3;
                self.count(RuleId::Annulled, 3);
                le = self.le;
                if shaped {
                    self.relock_held();
                } else {
                    self.streak = 0;
                }
            }
        }
        le - le_prev
    }

    /// Open an interrupt entry acknowledged at internal time `ack` (its vector read and
    /// push are noted like an instruction's accesses).
    pub(crate) fn entry_begin(&mut self, ack: u64) {
        self.unlock();
        self.cur_id = 0;
        self.floor = self.floor.max(ack.min(self.bd));
        self.ram = 0;
        self.n_ext = 0;
        self.ext_sig = 0;
    }

    /// Close the interrupt entry. The instructions already in D, R and E at the
    /// acknowledge complete by `ack + 2` (later if an older access's wait states held
    /// them: the entry waits for them); the entry then reads the vector (`ack + 3`),
    /// pushes the return address (`ack + 4`) and fetches the ISR's first instruction
    /// (`ack + 5`), whose E is at `ack + 8` (rule irq.latency); the accesses' wait states
    /// and conflicts add. Returns the entry's cost.
    pub(crate) fn entry_end(&mut self, ack: u64) -> u64 {
        let le_prev = self.le;
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, (ram >> 24) & 0xFF);
        let mut late = 0u64;
        let mut waits = 0u64;
        let mut conf = 0u64;
        // The vector read follows the E of every instruction already in the pipeline
        // (the interrupted one's E is at `ack + 2` unless held): the entry cannot end
        // before them, nor its cost be negative (`le` going back, irq.entry wrapping).
        let t0 = (ack + 3).max(le_prev + 1);
        let t = t0;
        let mut cur = if r0 + r1 != 0 { self.ram_cycle(t, r0, r1, floor) } else { t };
        conf += cur - t;
        let mut end = cur;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.write {
                continue;
            }
            let (s, l) = self.ext_access(e, cur, floor);
            conf += s - cur;
            waits += e.dur as u64 - 1;
            cur = l + 1;
            end = end.max(l);
        }
        let t = end + 1;
        let mut cur = if w0 + w1 != 0 { self.ram_cycle(t, w0, w1, floor) } else { t };
        conf += cur - t;
        let mut end = cur;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if !e.write {
                continue;
            }
            let (s, l) = self.ext_access(e, cur, floor);
            conf += s - cur;
            waits += e.dur as u64 - 1;
            cur = l + 1;
            end = end.max(l);
        }
        // ISR fetch at max(vector read + 2, after the push).
        let l = (t0 + 1).max(end);
        late += l - (t0 + 1);
        self.flush_after(l);
        self.defs = 0;
        // An instruction in flight at the acknowledge whose R/E an older one's wait
        // states held (its E after `ack + 2`) could book a resource from the ISR's
        // fetch slot on (before the entry waited for its E, `t0`; kept as a guard): the
        // lockstep would not see it (`relock`'s premise), so it waits
        // until the next fetch slot is past the last such booking (the general path sees
        // it in the windows; tests `interrupt_fetch_meets_a_held_write`, `timing_replay`).
        if let Some(t) = self.win.iter().filter_map(|w| w.last_booked()).max() {
            if t >= self.bd {
                self.hold = self.hold.max(t);
            }
        }
        self.relock_held();
        let cost = self.le - le_prev;
        let w = waits.min(late);
        self.count(RuleId::DataWait, w);
        let c = conf.min(late - w);
        self.count(RuleId::BusSerial, c);
        self.count(RuleId::IrqEntry, cost - w - c);
        cost
    }

    /// The common cases of R and E without conflict: only on-chip accesses, or one
    /// zero-wait external access, each with room in its nominal cycle (reads in R at
    /// `br`, writes in E). Books them and returns the E start, or `None` (nothing
    /// booked) for the general path.
    #[inline(always)]
    fn data_nominal(&mut self, br: u64, le_prev: u64) -> Option<u64> {
        let be = (br + 1).max(le_prev + 1);
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, ram >> 24);
        match self.n_ext {
            0 => {
                let ok = (r0 == 0 || self.win[0].ram_room(br, r0, floor))
                    && (r1 == 0 || self.win[1].ram_room(br, r1, floor))
                    && (w0 == 0 || self.win[0].ram_room(be, w0, floor))
                    && (w1 == 0 || self.win[1].ram_room(be, w1, floor));
                if !ok || r0 > 2 || r1 > 2 || w0 > 2 || w1 > 2 {
                    return None;
                }
                if r0 != 0 {
                    self.win[0].take_ram(br, r0, floor);
                }
                if r1 != 0 {
                    self.win[1].take_ram(br, r1, floor);
                }
                if w0 != 0 {
                    self.win[0].take_ram(be, w0, floor);
                }
                if w1 != 0 {
                    self.win[1].take_ram(be, w1, floor);
                }
                Some(be)
            }
            1 if ram == 0 => {
                let e = self.ext_at(0);
                if e.dur != 1 || e.res >= Res::None as u8 {
                    return None;
                }
                let t = if e.write { be } else { br };
                if !self.win[e.res as usize & 7].try_take1(t, floor) {
                    return None;
                }
                Some(be)
            }
            _ => None,
        }
    }

    /// R and E with data accesses (the general path): (E end, E start).
    #[inline(never)]
    fn data_stages(&mut self, br: u64, le_prev: u64) -> (u64, u64) {
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, (ram >> 24) & 0xFF);
        // --- R: on-chip reads in one cycle (each block 2 per cycle), then the external
        // reads one after another on their buses.
        let mut r_conf = 0u64;
        let mut r_wait = 0u64;
        let mut r_bus = 0u64;
        let mut s = br;
        if r0 + r1 != 0 {
            s = self.ram_cycle(br, r0, r1, floor);
            r_conf += s - br;
        }
        // Each external read starts with the stage on its own bus; two on one bus
        // serialise there.
        let mut dr = s;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.write {
                continue;
            }
            let (start, end) = self.ext_access(e, s, floor);
            r_bus += start - s;
            r_wait += e.dur as u64 - 1;
            dr = dr.max(end);
        }
        // --- E.
        let be = (dr + 1).max(le_prev + 1);
        let mut w_conf = 0u64;
        let mut w_wait = 0u64;
        let mut w_bus = 0u64;
        let mut de = be;
        if w0 + w1 != 0 {
            let t = self.ram_cycle(be, w0, w1, floor);
            w_conf += t - be;
            de = t;
        }
        let ws = de;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if !e.write {
                continue;
            }
            let (start, end) = self.ext_access(e, ws, floor);
            w_bus += start - ws;
            w_wait += e.dur as u64 - 1;
            de = de.max(end);
        }
        self.stage_causes = [
            (RuleId::DataWait, w_wait),
            (RuleId::BusSerial, w_bus),
            (RuleId::RamDual, w_conf),
            (RuleId::DataWait, r_wait),
            (RuleId::BusSerial, r_bus),
            (RuleId::RamDual, r_conf),
        ];
        (de, be)
    }

    /// First cycle ≥ t where block 0 has room for n0 and block 1 for n1 accesses; books.
    fn ram_cycle(&mut self, t: u64, n0: u32, n1: u32, floor: u64) -> u64 {
        let (n0, n1) = (n0.min(2), n1.min(2));
        let mut t = t;
        loop {
            let ok0 = n0 == 0 || self.win[0].ram_room(t, n0, floor);
            let ok1 = n1 == 0 || self.win[1].ram_room(t, n1, floor);
            if ok0 && ok1 {
                if n0 != 0 {
                    self.win[0].take_ram(t, n0, floor);
                }
                if n1 != 0 {
                    self.win[1].take_ram(t, n1, floor);
                }
                return t;
            }
            t += 1;
        }
    }

    /// Book one external access at ≥ t: (start, last cycle).
    fn ext_access(&mut self, e: Ext, t: u64, floor: u64) -> (u64, u64) {
        if e.res == Res::None as u8 {
            return (t, t + e.dur as u64 - 1);
        }
        let s = self.win[e.res as usize & 7].take_bus(t, e.dur, floor);
        (s, s + e.dur as u64 - 1)
    }

    /// Spread an instruction's `extra` cycles over the causes, latest stage first (a
    /// delay of an earlier stage only costs what the later stages did not absorb).
    #[cold]
    #[inline(never)]
    fn attribute(&mut self, extra: u64, data: bool) {
        let mut left = extra;
        if data {
            let causes = self.stage_causes;
            for (r, n) in causes {
                let k = n.min(left);
                if k != 0 {
                    self.count(r, k);
                    left -= k;
                }
            }
        }
        let k = self.push_reg.min(left);
        if k != 0 {
            let r = self.rule_reg;
            self.count(r, k);
            left -= k;
        }
        let k = self.push_fetch.min(left);
        if k != 0 {
            let w = self.f_wait.min(k);
            if w != 0 {
                self.count(RuleId::FetchWait, w);
            }
            if k > w {
                let r = self.f_rule;
                self.count(r, k - w);
            }
            left -= k;
        }
        // Anything left is a conflict the causes above did not name (an E stage held by
        // the previous instruction's long E, counted with it).
        if left != 0 {
            self.count(RuleId::BusSerial, left);
        }
    }
}
