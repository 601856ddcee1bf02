//! The CPU: register file, executor and stepping API (TMS320C4x User's Guide ch. 3, 6, 7,
//! 13; reference `c4x-cpu.md`).
//!
//! Submodules are named after the hardware blocks they model:
//! - [`addressing`]: the auxiliary-register arithmetic units (direct, indirect, circular,
//!   bit-reversed address generation; reference §5);
//! - `alu`: the integer/logical ALU, barrel shifter and integer multiplier with their
//!   flags (reference §7.1–7.3);
//! - `fpu`: the thin adapter to [`crate::float`] (the float engineer's arithmetic);
//! - `flow`: conditions, branches, delayed branches, DBcond, calls, traps, returns,
//!   repeat modes (reference §6, §7.7, §7.8);
//! - `exec`: the per-instruction semantics dispatch;
//! - [`interrupts`]: interrupt acceptance (reference timing §6);
//! - `cache`: the pre-decoded instruction cache (an emulator structure, not the chip's
//!   instruction cache);
//! - `outcome`: what a step did and why a run stopped, as values.
//!
//! # Stepping
//! [`Cpu::step`] executes one instruction (or takes one interrupt, or reports IDLE) and
//! returns a [`StepOutcome`] describing it; [`Cpu::run`] is the fast loop. Both are generic
//! over the [`Bus`] and monomorphised; neither allocates.
//!
//! # Faults
//! Faults are values ([`Fault`]), never panics. After a fault `pc` still addresses the
//! faulting instruction; side effects the instruction made before the fault (an AR
//! post-modify, a first memory write) remain.
//!
//! # Timing
//! [`Cpu::cycles`] counts H1 cycles. Every step (instruction, RPTS repetition, interrupt
//! entry) adds its cost, so `cycles` before a step is that step's **start cycle**, the
//! number [`Cpu::run_cycles`] compares with its limit. The pipeline model ([`timing`]:
//! four stages in order, register interlocks, on-chip RAM dual access, external buses
//! with wait states, the 128-word instruction cache, transfers, RPTS/RPTB, the 8-cycle
//! interrupt latency) computes the costs; every rule it applies is a row of
//! [`timing::RULES`], and [`Cpu::rule_cycles`] reports the cycles each contributed. The
//! bus tells the model, per access that leaves the core, the port and wait states
//! ([`crate::bus::Bus::access_timing`]) and learns the access's cycle from
//! [`crate::bus::Bus::set_now`] (see the `Bus` trait doc). `step`, `run` and
//! `run_cycles` (in any slicing) give the same cycles: tests `timing_diff`.
//!
//! # Facts this executor depends on
//! Checked against TI's guides (PDF page numbers of the TMS320C4x User's Guide, "C4UG",
//! and the C3x guide, "C3UG"):
//! - flag-update scope (R0–R11, SET COND, compares always) **and** "flags from the
//!   infinitely precise result for compares and for operations that overflow or
//!   underflow" — C4UG p.417 (§14.2). The second half means N/Z of an overflowing integer
//!   operation are those of the exact result, which is why signed conditions can test N
//!   alone; the reference's gotcha 8 ("a CMPI that overflows gives wrong LT/GE") follows
//!   MAME and is not what the guide says (see `alu`).
//! - ST.RM cannot be set while RC is 0 or −1 — C4UG p.175 (§7.1.7 note).
//! - RETI/RETIcond: GIE ← PGIE, CF ← PCF; interrupt entry: GIE → PGIE, CF → PCF,
//!   GIE ← 0 — C4UG p.189. Vector table entries are ISR addresses, IVTP on a 512-word
//!   boundary — C4UG p.182. No acceptance during RPTS or delay slots — C4UG p.187.
//! - Delay slots may not hold branches/calls/traps/returns/RPT/IDLE — C3UG §7.2 and GCC's
//!   c4x.md delay-slot table (the C4x guide's page was not reachable): a fault here.
//! - Parallel-instruction operand roles and same-AR update order: MAME's handlers
//!   (`*3sti`, `ldfldf`, `stfstf`, `mpyaddf_0..3`), see `exec` and `addressing`.
//!
//! Still **UNVERIFIED** (marked where used): LAJ/LAT link value (pc+4), TRAP/LAT status
//! save, RPTBD's RS (pc+4), RC ends at −1 after a repeat, IDLE sets GIE, SWI (modelled as
//! a breakpoint), SIGI with operands, LWL/LWR/MB/MH byte movement and flags, LDHI flags,
//! MPYI/MPYSHI/MPYUHI flags, SUBC's signed test, annulled-slot side effects (none here),
//! DBcond width (32 bits here), IIE/IIF enable-bit positions, upper ST bits, TOIEEE's
//! register format, LDM of a memory single, collisions of parallel destinations.

pub mod addressing;
mod alu;
mod cache;
mod exec;
mod replay_step;
mod run;
mod sequence;
pub(crate) mod steplog;
/// The RETIcond(D) word patterns (for the chip's ISR watch).
pub(crate) mod run_words {
    pub(crate) use super::run::{RETI, RETID, RETI_MASK};
}
mod trace;
mod flow;
mod fpu;
pub mod interrupts;
pub mod hooks;
pub mod timing;
mod outcome;

use crate::bus::Bus;
use crate::float::F40;
use crate::isa::Instr;
use crate::regs::{is_ext, num, St};

pub use flow::condition;
pub(crate) use outcome::{NoRecord, Recorder};
pub use outcome::{Fault, SequenceFault, Access, StepEvent, BranchInfo, StepOutcome, StopReason};
pub use timing::{Confirmation, RuleId, TimingRule, N_RULES, RULES};

/// ST bits that exist on the C4x (bits 15-0, reference §2.1). Bits 31-16 are reserved and
/// read as 0 [UNVERIFIED for the C4x: reference §2.1 marks it so; the C4x guide's ST
/// figure (p.3-5) could not be reached]. Writes to ST keep only these bits.
pub const ST_IMPLEMENTED: u32 = 0xFFFF;

/// What an instruction does to the instruction sequence (consumed by [`Cpu::sequence`]).
///
/// A scalar (kind in bits 7-0, "taken" in bit 8, target in bits 63-32) over `NonZeroU64`,
/// so `Result<Flow, Stop>` is one register: an aggregate enum here was built in memory
/// with a byte store and read back with a wide load on every instruction (a
/// store-forwarding stall that cost a quarter of the loop).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Flow(std::num::NonZeroU64);

impl Flow {
    /// Fall through to pc+1.
    pub(crate) const NEXT: Flow = Flow::of(FLOW_NEXT, 0);
    /// RPTS: the next instruction is repeated RC+1 times.
    pub(crate) const RPTS_START: Flow = Flow::of(FLOW_RPTS, 0);
    /// IDLE: halt until an interrupt.
    pub(crate) const IDLE: Flow = Flow::of(FLOW_IDLE, 0);
    /// SWI: stop, PC stays.
    pub(crate) const SWI: Flow = Flow::of(FLOW_SWI, 0);

    #[inline(always)]
    const fn of(kind: u64, rest: u64) -> Flow {
        match std::num::NonZeroU64::new(kind | rest) {
            Some(n) => Flow(n),
            None => panic!("flow kinds are non-zero"),
        }
    }
    /// Standard (non-delayed) transfer.
    #[inline(always)]
    pub(crate) const fn jump(t: u32) -> Flow {
        Flow::of(FLOW_JUMP, (t as u64) << 32)
    }
    /// Delayed: three slots follow, then go to `target` if `taken`.
    #[inline(always)]
    pub(crate) const fn delayed(target: u32, taken: bool) -> Flow {
        Flow::of(FLOW_DELAYED, ((taken as u64) << 8) | ((target as u64) << 32))
    }
    /// Annulled slots: go to the address directly (slots not executed).
    #[inline(always)]
    pub(crate) const fn skip(t: u32) -> Flow {
        Flow::of(FLOW_SKIP, (t as u64) << 32)
    }
    #[inline(always)]
    pub(crate) const fn kind(self) -> u64 {
        self.0.get() & 0xFF
    }
    #[inline(always)]
    pub(crate) const fn target(self) -> u32 {
        (self.0.get() >> 32) as u32
    }
    #[inline(always)]
    pub(crate) const fn taken(self) -> bool {
        self.0.get() & 0x100 != 0
    }
}

const FLOW_NEXT: u64 = 1;
const FLOW_JUMP: u64 = 2;
const FLOW_DELAYED: u64 = 3;
const FLOW_SKIP: u64 = 4;
const FLOW_RPTS: u64 = 5;
const FLOW_IDLE: u64 = 6;
const FLOW_SWI: u64 = 7;

/// The error of the execution internals: the fault itself waits in `Cpu::fault` (so
/// results stay one register wide).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Stop;

/// RPTS state machine.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rpts {
    Off,
    /// RPTS executed; the next fetched instruction becomes the repeated one.
    Armed,
    /// Repeating the (already fetched) instruction `word` at RS; its decoded form stays
    /// in the decode cache (nothing else is fetched meanwhile).
    Active { word: u32 },
}

/// The TMS320C40 CPU state.
///
/// Register numbers are the instruction-field numbers of [`crate::regs::num`].
#[derive(Clone)]
pub struct Cpu {
    /// Bits 31-0 of the 32 primary registers, by register number. Raw access: writing
    /// here bypasses the side effects of [`Cpu::set_reg`] (e.g. the ST.RM rule).
    pub r: [u32; 32],
    /// Bits 39-32 (exponent) of R0–R11, indexed by register number like `r` (entries of
    /// non-extended registers are unused and stay 0). Integer operations never touch it.
    pub exp: [i8; 32],
    /// Address of the next instruction to execute.
    pub pc: u32,
    /// Interrupt-vector table pointer (expansion register 0).
    pub ivtp: u32,
    /// Trap-vector table pointer (expansion register 1).
    pub tvtp: u32,
    /// H1 cycle counter: the cycle in which the last step's E stage ended (refills of
    /// standard transfers and interrupt entries charged to them; module `timing`).
    /// Writing a larger value from outside (the chip's stalls and fast-forward; or use
    /// [`Cpu::advance_to`]) shifts the pipeline at the next step (empties it while IDLE).
    pub cycles: u64,
    /// Instructions executed (each RPTS repetition counts).
    pub instructions: u64,
    /// Slots still to run after a delayed branch (0 = none pending).
    delay_left: u8,
    /// `delay_left != 0 || rpts != Off`, kept in step with both (one test on the hot
    /// path instead of two).
    busy: bool,
    delay_taken: bool,
    delay_target: u32,
    rpts: Rpts,
    idle: bool,
    /// Pending interrupt requests, bit N = vector N (reference timing §6.2).
    irq_pending: u64,
    /// The execute loop's "interrupt possible" gate (`run::interrupt_gate`), valid
    /// inside the loop only.
    int_gate: u32,
    /// Cost of the last executed instruction (for the step outcome).
    last_cost: u64,
    /// `cycles` when the last interrupt entry taken by [`Cpu::run_until`] began (the chip's
    /// ISR observer measures latency from it).
    pub(crate) entry_start: u64,
    /// The fault of the last failed instruction (valid right after a `Stop`).
    fault: Fault,
    cache: cache::DecodeCache,
    /// Pipeline timing state (stage times, resource windows, instruction cache, rule
    /// counters).
    pub(crate) pipe: timing::Pipe,
    /// Cycle of the last interrupt acknowledge.
    last_ack: u64,
    /// An instruction wrote DIE, IIE or IIF (set by [`Cpu::set_reg`]; the chip's run
    /// stops after it and clears it).
    flag_write: bool,
    /// The chip measures an ISR: its run stops after a RETIcond(D) that returns.
    pub(crate) watch_reti: bool,
    /// Addresses the chip's run stops before (see `run`).
    breakpoints: Vec<u32>,
    /// The step log of [`Cpu::run_until_logged`] (`cpu/steplog.rs`).
    pub(crate) log: Box<steplog::StepLog>,
}

impl Default for Cpu {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for Cpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cpu")
            .field("pc", &format_args!("{:08x}", self.pc))
            .field("r", &self.r)
            .field("exp", &self.exp)
            .field("ivtp", &self.ivtp)
            .field("tvtp", &self.tvtp)
            .field("cycles", &self.cycles)
            .field("delay_left", &self.delay_left)
            .field("idle", &self.idle)
            .finish_non_exhaustive()
    }
}

impl Cpu {
    /// All registers 0 (ST = 0: GIE clear), PC = 0, no interrupt pending.
    pub fn new() -> Self {
        Cpu { cache: cache::DecodeCache::new(), ..Self::new_parts() }
    }

    fn new_parts() -> Self {
        Cpu {
            r: [0; 32],
            exp: [0; 32],
            pc: 0,
            ivtp: 0,
            tvtp: 0,
            cycles: 0,
            instructions: 0,
            delay_left: 0,
            busy: false,
            delay_taken: false,
            delay_target: 0,
            rpts: Rpts::Off,
            idle: false,
            irq_pending: 0,
            int_gate: 0,
            last_cost: 0,
            entry_start: 0,
            fault: Fault::Bus { pc: 0, addr: 0, write: false },
            cache: cache::DecodeCache::default(),
            pipe: timing::Pipe::default(),
            last_ack: 0,
            flag_write: false,
            watch_reti: false,
            breakpoints: Vec::new(),
            log: Box::default(),
        }
    }

    /// Back to the state of [`Cpu::new`] (registers, PC, counters, pending interrupts,
    /// delay-slot/RPTS/IDLE state, the timing model with its scheduler memo and path
    /// pool as new) without allocating: the decode cache (valid for any state: each entry
    /// is checked against the word it decoded) and the breakpoints stay. Every field is
    /// named so that a new one says what a reset does with it.
    pub fn reset(&mut self) {
        let Cpu {
            r, exp, pc, ivtp, tvtp, cycles, instructions, delay_left, busy, delay_taken, delay_target, rpts,
            idle, irq_pending, int_gate, last_cost, entry_start, fault, cache: _, pipe, last_ack, flag_write,
            watch_reti, breakpoints: _, log,
        } = self;
        (*r, *exp) = ([0; 32], [0; 32]);
        (*pc, *ivtp, *tvtp, *cycles, *instructions) = (0, 0, 0, 0, 0);
        (*delay_left, *busy, *delay_taken, *delay_target) = (0, false, false, 0);
        (*rpts, *idle, *irq_pending, *int_gate) = (Rpts::Off, false, 0, 0);
        (*last_cost, *entry_start) = (0, 0);
        *fault = Fault::Bus { pc: 0, addr: 0, write: false };
        pipe.reset();
        (*last_ack, *flag_write, *watch_reti) = (0, false, false);
        // (its records are the last slice's, taken by the chip; the next slice starts it anew)
        log.recs.clear();
    }

    // ----------------------------------------------------------------- register file

    /// Bits 31-0 of primary register `n` (0..=31).
    #[inline]
    pub fn reg(&self, n: u8) -> u32 {
        self.r[(n & 31) as usize]
    }

    /// Architectural integer write of register `n` (bits 31-0; an R register keeps its
    /// exponent), with the side effects an instruction's write has:
    /// - ST: only [`ST_IMPLEMENTED`] bits are kept, and RM cannot be set to 1 while RC is
    ///   0 or −1 ("the RM bit cannot be set to 1 if the RC register is 0 or –1", C4x
    ///   guide p.7-8, PDF p.175 — C4UG-k 175; same in the C3x guide p.7-8).
    /// - BK, DIE, IIE, IIF: no cached state depends on them (the circular mask is derived
    ///   from BK at each access; interrupt enables are re-read at each acceptance check).
    #[inline]
    pub fn set_reg(&mut self, n: u8, v: u32) {
        let n = n & 31;
        // ST, DIE, IIE and IIF are adjacent: one test keeps the common case one branch.
        if n.wrapping_sub(num::ST) <= num::IIF - num::ST {
            self.set_control_reg(n, v);
        } else {
            self.r[n as usize] = v;
        }
    }

    /// [`Cpu::set_reg`] of ST (its rules) or of DIE/IIE/IIF (noted for the chip).
    #[inline]
    fn set_control_reg(&mut self, n: u8, v: u32) {
        if n == num::ST {
            self.write_st(v);
        } else {
            self.r[n as usize] = v;
            self.flag_write = true;
        }
    }

    #[inline]
    fn write_st(&mut self, v: u32) {
        let mut v = v & ST_IMPLEMENTED;
        if v & St::CC.bits() != 0 {
            // CC: clear the instruction cache; the bit itself reads 0 (rule
            // icache.control).
            self.pipe.icache.clear();
            v &= !St::CC.bits();
        }
        let rc = self.r[num::RC as usize];
        if rc == 0 || rc == u32::MAX {
            v &= !St::RM.bits();
        }
        self.r[num::ST as usize] = v;
    }

    /// R0–R11 as a 40-bit float (a non-extended register reads as a single-precision
    /// word, as memory does).
    #[inline(always)]
    pub fn ext(&self, n: u8) -> F40 {
        let n = (n & 31) as usize;
        if is_ext(n as u8) {
            F40 { exp: self.exp[n], man: self.r[n] }
        } else {
            fpu::from_single(self.r[n])
        }
    }

    /// Write all 40 bits of R0–R11 (a non-extended register receives the single image).
    #[inline(always)]
    pub fn set_ext(&mut self, n: u8, v: F40) {
        let n = n & 31;
        if is_ext(n) {
            self.r[n as usize] = v.man;
            self.exp[n as usize] = v.exp;
        } else {
            self.set_reg(n, fpu::to_single(v));
        }
    }

    /// The status register.
    #[inline]
    pub fn st(&self) -> St {
        St::from_bits_retain(self.r[num::ST as usize])
    }

    /// Write ST raw (no RM rule; for debuggers/tests).
    #[inline]
    pub fn set_st(&mut self, st: St) {
        self.r[num::ST as usize] = st.bits();
    }

    /// True while halted by IDLE.
    pub fn is_idle(&self) -> bool {
        self.idle
    }

    /// True while the slots of a delayed branch are running.
    pub fn in_delay_slots(&self) -> bool {
        self.delay_left != 0
    }

    /// True from an RPTS until its last repetition.
    pub fn in_rpts(&self) -> bool {
        !matches!(self.rpts, Rpts::Off)
    }

    /// True while an RPTS repeats its held instruction: the next step fetches nothing.
    pub fn holds_repeat(&self) -> bool {
        matches!(self.rpts, Rpts::Active { .. })
    }

    /// Forget all pre-decoded instructions (never needed for correctness: entries are
    /// validated against the fetched word).
    pub fn flush_decode_cache(&mut self) {
        self.cache.clear();
    }

    // ----------------------------------------------------------------- timing

    /// Cycles each timing rule contributed since the counters were last cleared, indexed
    /// like [`RULES`] (by [`RuleId`]). `base` is one per step executed (instruction or
    /// RPTS repetition), the rest come from the counters; over a run they sum to the
    /// cycles elapsed (idle time included).
    pub fn rule_cycles(&self) -> [u64; N_RULES] {
        let mut c = self.pipe.counters;
        c[RuleId::Base as usize] = self.instructions - self.pipe.counted_base_from;
        c
    }

    /// [`Cpu::rule_cycles`] without the copy, for a per-step comparison: every entry but
    /// `base` (index 0, which is not kept here) is the same.
    #[inline]
    pub(crate) fn rule_counters(&self) -> &[u64; N_RULES] {
        &self.pipe.counters
    }

    /// Rules that contributed cycles and are not confirmed by the C4x guide, with their
    /// cycles (for the cycle-budget report).
    pub fn unconfirmed_contributions(&self) -> Vec<(&'static TimingRule, u64)> {
        let c = self.rule_cycles();
        RULES
            .iter()
            .filter(|r| r.confirmed != Confirmation::C4xGuide && c[r.id as usize] != 0)
            .map(|r| (r, c[r.id as usize]))
            .collect()
    }

    /// Turn the timing model's fast paths (the lockstep state, the RPTS steady state) on
    /// or off. They are exact: with them off every instruction goes through the general
    /// scheduler and the cycle counts are the same (tests compare the two).
    #[doc(hidden)]
    pub fn set_timing_fast_paths(&mut self, on: bool) {
        self.pipe.unlock();
        self.pipe.fast = on;
    }

    /// Allow or forbid the timing model's path replay (on by default; exact: tests
    /// compare the two), and count the replays started.
    #[doc(hidden)]
    pub fn set_loop_replay(&mut self, on: bool) {
        self.pipe.trace_break();
        self.pipe.replay = on;
    }

    #[doc(hidden)]
    pub fn loop_replays(&self) -> u64 {
        self.pipe.replays
    }

    /// Execute-loop calls (`run`, `run_cycles`, the chip's slices) that began inside a
    /// path replay of the timing model, which then went on (tests: paths survive slice
    /// ends).
    #[doc(hidden)]
    pub fn replays_resumed(&self) -> u64 {
        self.pipe.resumed
    }

    /// Zero the rule counters.
    pub fn clear_rule_counters(&mut self) {
        self.pipe.counters = [0; N_RULES];
        self.pipe.counted_base_from = self.instructions;
    }

    /// The cycle in which the next instruction's fetch would happen (an interrupt taken
    /// now is acknowledged there; while IDLE, at `cycles`).
    pub fn next_fetch_cycle(&self) -> u64 {
        if self.idle {
            self.cycles.max(self.pipe.next_fetch_cycle())
        } else {
            self.pipe.next_fetch_cycle()
        }
    }

    /// Repeat `k` times a loop pass that took `cycles` cycles, `instructions` steps and
    /// contributed `rules` (the difference of two [`Cpu::rule_cycles`]), without executing
    /// it: the chip's fast-forward, for a pass that returned to the same machine state and
    /// the same [`Cpu::pipeline_key`]. The pipeline is shifted by `k · cycles` (exact, see
    /// `timing::Pipe::shift`) and the rule counters grow by `k · rules`, so cycles,
    /// counters and later costs are those of stepping the `k` passes.
    pub fn repeat_passes(&mut self, k: u64, cycles: u64, instructions: u64, rules: &[u64; N_RULES]) {
        self.sync_time();
        let d = k * cycles;
        self.pipe.shift(d);
        self.cycles += d;
        self.instructions += k * instructions;
        for (i, (c, r)) in self.pipe.counters.iter_mut().zip(rules.iter()).enumerate() {
            if i != RuleId::Base as usize {
                *c += k * r;
            }
        }
    }

    /// The pipeline's timing state relative to [`Cpu::cycles`] when it is in a compact,
    /// comparable form (see `timing::Pipe::steady_key`), else `None`. Equal keys at two
    /// instruction boundaries with equal machine state mean equal costs from there on,
    /// shifted in time: the chip's fast-forward adds whole loop passes only then.
    pub fn pipeline_key(&self) -> Option<[u64; 8]> {
        self.pipe.steady_key()
    }

    /// Cycle at which the last interrupt was acknowledged (its fetch slot); the ISR's
    /// first instruction executes (E) 8 cycles later when the vector and stack are
    /// zero-wait (rule `irq.latency`).
    pub fn last_interrupt_ack(&self) -> u64 {
        self.last_ack
    }

    /// Words held by the instruction cache (0–128).
    pub fn icache_words(&self) -> u32 {
        self.pipe.icache.words()
    }

    /// Advance time to `cycle` (≥ `cycles`) without executing: the chip's idle
    /// fast-forward, or a stall the chip imposes. While IDLE the pipeline is empty
    /// afterwards (an interrupt taken is acknowledged at `cycle`); otherwise the pipeline
    /// state is shifted by the difference (see `resync_time`), so later costs do not
    /// change. Writing [`Cpu::cycles`] directly has the same effect at the next step.
    pub fn advance_to(&mut self, cycle: u64) {
        if cycle > self.cycles {
            self.cycles = cycle;
        }
        self.sync_time();
    }

    /// Re-align the pipeline when `cycles` was changed from outside.
    #[inline(always)]
    fn sync_time(&mut self) {
        if self.cycles != self.pipe.cycles() {
            self.resync_time();
        }
    }

    ///
    /// While IDLE the pipeline is empty: it restarts at the new time (the next fetch, or
    /// an interrupt's acknowledge, at `cycles`; rule `idle`). Otherwise time moved forward
    /// by a stall the chip charged after a step (comm-port READY, DMA cycle stealing) or
    /// by whole loop passes the chip's fast-forward added: the pipeline state is shifted
    /// by the difference ([`timing::Pipe::shift`]), so the following instructions cost
    /// exactly what they would have cost unshifted; the cycles count as data wait
    /// (`mem.data_wait`: the access waited for READY / for the DMA). Time moved backwards
    /// (a test rewinding `cycles`) restarts the pipeline.
    #[cold]
    fn resync_time(&mut self) {
        let now = self.pipe.cycles();
        if self.cycles > now && !self.idle {
            let d = self.cycles - now;
            self.pipe.counters[RuleId::DataWait as usize] += d;
            self.pipe.shift(d);
            return;
        }
        if self.cycles > now {
            self.pipe.counters[RuleId::Idle as usize] += self.cycles - now;
        }
        self.pipe.restart(self.cycles);
    }

    // ----------------------------------------------------------------- stepping

    /// Execute one instruction (or take one interrupt, or report IDLE) and describe it.
    pub fn step<B: Bus>(&mut self, bus: &mut B) -> StepOutcome {
        let mut out = StepOutcome::new(self.pc);
        match self.step_inner(bus, &mut out, None) {
            Ok(ev) => out.event = ev,
            Err(f) => out.event = StepEvent::Fault(f),
        }
        out.next_pc = self.pc;
        out
    }

    /// Like [`Cpu::step`] but executes `instr` as if it had been fetched (as `word`) from
    /// `pc`, bypassing fetch and decode (tests, debuggers, tools that build instructions).
    /// Interrupts and IDLE are handled as in `step`.
    pub fn step_instr<B: Bus>(&mut self, bus: &mut B, word: u32, instr: Instr) -> StepOutcome {
        let mut out = StepOutcome::new(self.pc);
        match self.step_inner(bus, &mut out, Some((word, instr))) {
            Ok(ev) => out.event = ev,
            Err(f) => out.event = StepEvent::Fault(f),
        }
        out.next_pc = self.pc;
        out
    }

    fn step_inner<B: Bus>(
        &mut self,
        bus: &mut B,
        out: &mut StepOutcome,
        given: Option<(u32, Instr)>,
    ) -> Result<StepEvent, Fault> {
        self.sync_time();
        self.pipe.trace_reset();
        if self.irq_pending != 0 || self.idle {
            if let Some(v) = self.acceptable_interrupt() {
                let c0 = self.cycles;
                self.take_interrupt(bus, out, v).map_err(|_| self.fault)?;
                out.cycles = self.cycles - c0;
                return Ok(StepEvent::Interrupt { vector: v });
            }
            if self.idle {
                return Ok(StepEvent::Idle);
            }
        }
        let pc = self.pc;
        let flow = match given {
            Some((word, instr)) => {
                out.word = word;
                let tim = timing::Static::of(&instr);
                // no scheduler memo for an instruction not from memory
                self.execute_counted(bus, out, pc, word, &instr, &tim, u64::MAX).map_err(|_| self.fault)?
            }
            None => {
                // Lend the decode cache out so the instruction executes in place.
                let mut cache = std::mem::take(&mut self.cache);
                let r = match Self::fetch_decode(&mut cache, self.rpts, bus, pc, false, &[]).map_err(|e| e.unwrap_or(self.fault)) {
                    Ok(slot) => {
                        let (word, instr, _) = cache.entry(slot);
                        let tim = cache.timing(slot);
                        out.word = word;
                        self.execute_counted(bus, out, pc, word, instr, tim, (pc as u64) << 32 | word as u64)
                            .map_err(|_| self.fault)
                    }
                    Err(f) => Err(f),
                };
                self.cache = cache;
                r?
            }
        };
        out.cycles = self.last_cost;
        Ok(if flow == Flow::SWI { StepEvent::Swi } else { StepEvent::Executed })
    }

    /// Execute and sequence one instruction for `step` (counters and PC updated). `key`
    /// names the instruction for the scheduler memo (`pc << 32 | word`; `u64::MAX`: none).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn execute_counted<B: Bus, R: Recorder>(
        &mut self,
        bus: &mut B,
        rec: &mut R,
        pc: u32,
        word: u32,
        instr: &Instr,
        tim: &timing::Static,
        key: u64,
    ) -> Result<Flow, Stop> {
        let fetched = !matches!(self.rpts, Rpts::Active { .. });
        let st = self.r[num::ST as usize];
        self.pipe.pre(bus, pc, st, tim, fetched, key);
        let flow = self.execute(bus, rec, pc, word, instr)?;
        self.pc = self.sequence(pc, flow);
        let cost = self.pipe.post(tim, flow.kind(), key);
        self.cycles = self.pipe.cycles();
        self.last_cost = cost;
        self.instructions += 1;
        Ok(flow)
    }

    /// [`Cpu::execute`] for an instruction the decode cache pre-resolved (`exec::Pre`:
    /// never flow control, so only the RPTS arming matters).
    #[inline(always)]
    fn execute_pre<B: Bus, R: Recorder>(
        &mut self,
        bus: &mut B,
        rec: &mut R,
        pc: u32,
        word: u32,
        m: &exec::Pre,
    ) -> Result<Flow, Stop> {
        if matches!(self.rpts, Rpts::Armed) {
            self.rpts = Rpts::Active { word };
        }
        exec::Ctx { cpu: self, bus, rec, pc, word }.pre_step(m)?;
        Ok(Flow::NEXT)
    }

    /// Execute one fetched instruction (sequencing is the caller's: [`Cpu::sequence`]).
    #[inline(always)]
    fn execute<B: Bus, R: Recorder>(
        &mut self,
        bus: &mut B,
        rec: &mut R,
        pc: u32,
        word: u32,
        instr: &Instr,
    ) -> Result<Flow, Stop> {
        if self.busy {
            if flow::is_flow_control(instr) {
                let reason = if self.delay_left != 0 {
                    SequenceFault::BranchInDelaySlot
                } else {
                    SequenceFault::FlowUnderRpts
                };
                self.fault = Fault::Sequence { pc, word, reason };
                return Err(Stop);
            }
            if matches!(self.rpts, Rpts::Armed) {
                self.rpts = Rpts::Active { word };
            }
        }
        exec::Ctx { cpu: self, bus, rec, pc, word }.exec(instr)
    }
}
