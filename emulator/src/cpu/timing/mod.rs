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
//! - Scheduler memo: every decode-cache slot remembers the last few schedulings of its
//!   instruction (a set of [`WAYS`] entries: a loop's warm-up, steady and exit states
//!   each keep one) — the identity of the pipeline state it found (relative to `le`), its
//!   access signature (fetch class, on-chip blocks, buses and wait states, transfer
//!   outcome), its cost, rule counts and the state it left. When the same instruction
//!   meets the same state identity with the same signature it is replayed: `le`
//!   advances, nothing is scheduled, the state stays virtual until an instruction
//!   misses (see [`Memo`] for why identities name states exactly). A steady loop hits
//!   on every instruction from its third pass on.
//! - Path replay (`cpu/trace.rs`, hooks in `path`): chains of memo hits are copied into
//!   a pool of linked entries; the next time the chain's first hit comes, each
//!   instruction is checked only against its entry (instruction, input identity, ST.CE,
//!   flow, data accesses) and the fetch classes are the recorded ones (they hold while
//!   the bus's timing epoch does: `Bus::timing_epoch`, re-read at every execute-loop call
//!   and after a peripheral-bus write). A replay goes on across the chip's slice ends;
//!   it leaves exactly the virtual state the memo hits would have left. State identities
//!   are shared by equal states reached from different instructions (`Pipe::identity`),
//!   so the hits after a subroutine entry or a join chain from every caller.
//! - Time moved from outside (chip stalls, fast-forward) shifts every stage time and
//!   booking ([`Pipe::shift`]): later costs are unchanged.
//!
//! All give exactly the general scheduler's cycles (tests `timing_diff`,
//! `fast_paths_are_exact`, `timing_replay`; the memo's one caveat is in [`Memo`]; the
//! path replay gives exactly the memo's).
//!
//! # Layout
//! [`Pipe`] carries the state from instruction to instruction; its entry points are
//! `pre` (before execution: the fetch, F and D) and `post` (after: R, E, the cost), here.
//! By concern: `instr` (what an instruction needs: [`Static`]), `schedule` (the general
//! scheduler: fetch classes, interlocks, R/E placement, transfers, the interrupt
//! entry), `memory` (data accesses: noted, placed against the resource windows, their
//! cycles attributed), `resources` (the windows) and `icache`, `lockstep` (the
//! conflict-free fast path; time shifted from outside), `memo` (the scheduler memo and
//! state identities), `path` (the path replay's hooks; its store is `cpu/trace.rs`),
//! `repeat` (RPTS), `rules` (the rule table).
//!
//! # Rules
//! Every rule is a row of [`RULES`] (id, value, source, and whether the C4x guide itself
//! confirms it). [`Cpu::rule_cycles`](super::Cpu::rule_cycles) reports per rule the
//! cycles it contributed since the counters were last cleared; the counters are plain
//! array increments on the paths that add cycles (the conflict-free path adds none).

use crate::bus::{AccessTiming, Bus, Port};
use super::trace::Paths;

mod icache;
mod instr;
mod lockstep;
mod memo;
mod memory;
mod path;
mod repeat;
mod resources;
mod rules;
mod schedule;

pub use rules::*;
pub(crate) use instr::{Kind, Static};
pub(crate) use icache::ICache;
pub(crate) use memo::Memo;
use repeat::Rep;
use resources::{res_of, Res, Window};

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
    /// The scheduler memo (see [`Memo`]): [`WAYS`] entries per decode-cache slot.
    memo: Box<[Memo]>,
    /// Memo records so far: the age of an entry (`Memo::used`) for the replacement.
    memo_tick: u16,
    /// Identity of the current pipeline state (see [`Memo`]); 0 = unknown.
    cur_id: u64,
    /// The real fields are stale: the state is the snapshot of `memo[vslot]`, or of
    /// pool entry `vslot − SLOTS` after a path replay (with `le` real).
    virt: bool,
    vslot: u32,
    /// `le − F slot of the next instruction` of the virtual state.
    virt_f: u64,
    /// The instruction in flight: its memo key (`pc << 32 | word`, `u64::MAX` = no memo).
    cur_key: u64,
    /// Source of fresh state identities, and the identities of recent states (see
    /// `Pipe::identity`).
    next_id: u64,
    ids: Box<[memo::Ident]>,
    /// The entries of `memo` and `ids` written since the last [`Pipe::reset`] (marked by
    /// `Pipe::post_record` and `Pipe::identity`, their only writers but for the path
    /// replay's `Memo::link`, which goes to an entry that just hit: one recorded, so
    /// marked, since the tables were last as new).
    memo_written: Written,
    ids_written: Written,
    /// The recorded paths and the replay (see [`Paths`]).
    tr: Paths,
    /// The fetch of the instruction in flight was classified without the instruction
    /// cache and is not a slow one (a trace may record it), and ST.CE if its address is
    /// cacheable.
    f_pure: bool,
    f_ce_mask: u32,
    /// Path replay allowed (tests compare against the memo alone), and how many
    /// replays started.
    pub replay: bool,
    pub replays: u64,
    /// Execute-loop calls that began inside a replay (it went on across the call).
    pub resumed: u64,
    /// The page (`pc >> 10`) whose external fetch answer `fa_at` holds until the next
    /// [`Pipe::trace_reset`] or new timing epoch (`u32::MAX` = none; see
    /// `Pipe::fetch_answer`), and whether it holds across calls (`fa_cross`: the bus
    /// says it is stable while its epoch is; always, for a bus without epochs, whose
    /// every call is a new one).
    fa_page: u32,
    fa_at: AccessTiming,
    fa_cross: bool,
}

/// Sets of the scheduler memo (the decode cache's size: set = pc & (MEMO − 1)).
const MEMO: usize = 1024;

/// Entries per memo set: one instruction meets several states in a loop (its warm-up
/// passes, the steady state, the exit), and each needs its own entry to hit.
const WAYS: usize = 4;

/// Memo entries in all (a memo slot is `set · WAYS + way`).
const SLOTS: usize = MEMO * WAYS;

impl Default for Pipe {
    fn default() -> Self {
        let memo = vec![Memo::default(); SLOTS].into_boxed_slice();
        let ids = vec![memo::Ident::default(); memo::IDS].into_boxed_slice();
        let (memo_written, ids_written) = (Written::new(memo.len()), Written::new(ids.len()));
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
            memo,
            memo_tick: 0,
            cur_id: 0,
            virt: false,
            vslot: 0,
            virt_f: 0,
            cur_key: u64::MAX,
            next_id: 1,
            ids,
            memo_written,
            ids_written,
            tr: Paths::default(),
            f_pure: false,
            f_ce_mask: 0,
            replay: true,
            replays: 0,
            resumed: 0,
            fa_page: u32::MAX,
            fa_at: AccessTiming::zero_wait(Port::Rom),
            fa_cross: false,
        };
        p.restart(0);
        p
    }
}

impl Pipe {
    /// Back to the state of [`Pipe::default`] without allocating (`Cpu::reset`; a
    /// fuzzer resets between runs of a few instructions). The memo and identity entries
    /// written since the last reset are cleared, so both tables are as new. The path
    /// pool is not touched: a new generation makes every entry dead (see `Paths::reset`).
    /// Every field is named here so that a new one says what a reset does with it.
    pub(crate) fn reset(&mut self) {
        self.memo_written.clear(&mut self.memo);
        self.ids_written.clear(&mut self.ids);
        self.tr.reset();
        let Pipe {
            bd, br, be, le, floor, win, defs, be2, le2, icache, cur_bd, cur_br, push_fetch, push_reg,
            rule_reg, f_wait, f_rule, stage_causes, ram, n_ext, ext_sig, counters, counted_base_from, rep,
            lock, sums, streak, lock_le, hold, fc, f_at, fast, memo: _, memo_tick, cur_id, virt, vslot, virt_f,
            cur_key, next_id, ids: _, memo_written: _, ids_written: _, tr: _, f_pure, f_ce_mask, replay, replays,
            resumed, fa_page, fa_at, fa_cross,
        } = self;
        (*bd, *br, *be, *le, *floor) = (0, 0, 0, 0, 0);
        *win = [Window::default(); 5];
        (*defs, *be2, *le2) = (0, 0, 0);
        *icache = ICache::default();
        (*cur_bd, *cur_br, *push_fetch, *push_reg) = (0, 0, 0, 0);
        *rule_reg = RuleId::RegConflict;
        *f_wait = 0;
        *f_rule = RuleId::BusSerial;
        *stage_causes = [(RuleId::DataWait, 0); 6];
        (*ram, *n_ext, *ext_sig) = (0, 0, 0);
        *counters = [0; N_RULES];
        *counted_base_from = 0;
        *rep = Rep::default();
        (*lock, *sums, *streak, *lock_le, *hold) = (false, 0, 0, 0, 0);
        *fc = 0;
        *f_at = AccessTiming::zero_wait(Port::Rom);
        *fast = true;
        *memo_tick = 0;
        (*cur_id, *virt, *vslot, *virt_f, *cur_key, *next_id) = (0, false, 0, 0, u64::MAX, 1);
        (*f_pure, *f_ce_mask) = (false, 0);
        (*replay, *replays, *resumed) = (true, 0, 0);
        *fa_page = u32::MAX;
        *fa_at = AccessTiming::zero_wait(Port::Rom);
        *fa_cross = false;
        self.restart(0);
    }
}

/// Which entries of a table were written since it was last cleared, one bit each: a
/// reset clears those alone (the memo and identity tables are about 1 MB; a reset CPU
/// has usually written a few entries).
#[derive(Clone, Debug)]
pub(super) struct Written(Box<[u64]>);

impl Written {
    fn new(entries: usize) -> Self {
        Written(vec![0; entries.div_ceil(64)].into_boxed_slice())
    }

    /// Entry `i` is (about to be) written.
    #[inline(always)]
    pub(super) fn mark(&mut self, i: usize) {
        self.0[i / 64] |= 1 << (i % 64);
    }

    /// Every entry of `table` written since the last clear back to its default.
    fn clear<T: Default>(&mut self, table: &mut [T]) {
        for (k, w) in self.0.iter_mut().enumerate() {
            let mut bits = std::mem::take(w);
            while bits != 0 {
                table[k * 64 + bits.trailing_zeros() as usize] = T::default();
                bits &= bits - 1;
            }
        }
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

    /// Schedule F and D of the instruction at `pc` (fetched from memory unless
    /// `fetched` is false: an RPTS repetition) and open its access record.
    ///
    /// In the lockstep state (see [`Pipe::lock`]) only the fetch is classified and
    /// the interlocks tested; `post` checks the rest.
    ///
    /// `key` names the instruction as for [`Pipe::post`]. While a path is replayed
    /// (see [`Paths`]) the instruction that matches the next entry takes its fetch class
    /// from there; any other ends the replay first.
    #[inline(always)]
    pub(crate) fn pre<B: Bus>(&mut self, bus: &mut B, pc: u32, st: u32, s: &Static, fetched: bool, key: u64) {
        debug_assert!(!self.rep.on || self.le == self.rep.le0, "RPTS steady state not flushed");
        if self.tr.on {
            if self.replay_pre(key, st, fetched) {
                if s.mem {
                    self.ram = 0;
                    self.n_ext = 0;
                    self.ext_sig = 0;
                }
                return;
            }
            self.replay_exit();
        }
        if self.tr.recheck {
            self.epoch_changed(bus.timing_epoch());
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
            if let Some(c) = self.memo_hit(out) {
                self.path_hit(s.kind != Kind::Rpts && self.f_pure, flow);
                return c;
            }
            self.tr.chain_break();
            self.materialize();
            let fc = self.fc;
            self.pre_sched(s, fc);
        }
        self.tr.chain_break();
        if !self.fast || self.cur_key == u64::MAX {
            self.cur_id = 0;
            return self.post_sched(s, out);
        }
        self.post_record(s, out)
    }
}
