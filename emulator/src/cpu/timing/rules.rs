//! The rule table: every rule of the model with its value, its source and whether the C4x
//! guide confirms it (module doc of [`super`]).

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

