//! The execute loop: [`Cpu::run`] / [`Cpu::run_cycles`] on any [`Bus`], and the chip's
//! cycle-bounded form behind [`Cpu::run_until`](super::hooks) (one loop, monomorphised
//! twice by `CHIP`).
//!
//! The chip form runs uninterrupted until the earliest instant at which anything outside
//! the CPU can change what it sees (`cpu::hooks` states the contract): the bus's
//! deadline (the next device event; a device access lowers it), an interrupt entry, a
//! write of IIF, IIE or DIE (the chip owns the logic that depends on them), a RETI while
//! the chip measures an ISR, a breakpoint. Nothing is polled per instruction beyond the
//! deadline word and ST against the interrupt gate (`interrupt_gate`, recomputed only
//! where the requests or IDLE change); the stop reasons that come from an
//! instruction's own effects are tested only on the paths that produce them (register
//! writes of DIE/IIE/IIF set [`Cpu::flag_write`]; RETI is tested only after a taken
//! transfer).
//!
//! Breakpoints cost nothing while none is set: a breakpoint's decode-cache entry is
//! poisoned, so the lookup misses and the (cold) miss path looks the address up.
//!
//! While a path replay is on, the steps are taken by the replayed step
//! (`cpu/replay_step.rs`), which hands every step it does not handle back to the body
//! here before doing anything for it.

use super::cache::{DecodeCache, Table};
use super::replay_step::Locals;
use super::exec;
use super::{flow, timing, Cpu, Fault, Flow, NoRecord, Rpts, Stop, StopReason};
use crate::bus::Bus;
use crate::decode::decode;

/// Why the execute loop stopped (mapped to [`StopReason`] and to the chip's `RunStop`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Exit {
    /// `max_instructions` steps were taken.
    Limit,
    /// The next step would start at or after the cycle limit.
    CycleLimit,
    /// Chip: the next step's fetch slot is at or after `bus.deadline()`.
    Deadline,
    /// Chip: the last step was the entry of this vector.
    Interrupt(u8),
    /// Chip: the last instruction wrote IIF, IIE or DIE.
    FlagWrite,
    /// Chip, while [`Cpu::watch_reti`]: the last instruction was a RETIcond(D) that
    /// returned to `target` (the delayed form's three slots still follow).
    Reti { pc: u32, target: u32, delayed: bool },
    /// Chip: the next instruction, at `pc`, has a breakpoint (never at the first step).
    Break { pc: u32 },
    Halt { pc: u32 },
    Idle { pc: u32 },
    Swi { pc: u32 },
    Fault(Fault),
}

/// RETIcond (non-delayed) and RETIcondD word patterns (C4x guide, RETIcond/RETIcondD
/// encodings: 0111 1000 00D0 cond 0…0).
pub(crate) const RETI_MASK: u32 = 0xFFE0_FFFF;
pub(crate) const RETI: u32 = 0x7800_0000;
pub(crate) const RETID: u32 = 0x7820_0000;

impl Cpu {
    /// The fast execute loop: at most `max_instructions` steps (interrupt entries count as
    /// steps), no outcome collection. Same as [`Cpu::run_cycles`] without a cycle limit.
    pub fn run<B: Bus>(&mut self, bus: &mut B, max_instructions: u64) -> StopReason {
        self.run_cycles(bus, u64::MAX, max_instructions)
    }

    /// The fast execute loop bounded by time, for a scheduler that runs the CPU in slices
    /// between device events.
    ///
    /// Exactly: before each step (an instruction, one RPTS repetition, or an interrupt
    /// entry) the loop stops with [`StopReason::CycleLimit`] if [`Cpu::cycles`] (the
    /// step's start cycle) is ≥ `cycle_limit`, and with [`StopReason::Limit`] if
    /// `max_instructions` steps were taken; a step that starts before the limit always
    /// completes, so `cycles` may end past `cycle_limit` by at most the cost of one step
    /// (less one). Interrupts raised between two calls are seen at the first step of the
    /// next call. `run_cycles(bus, c, n)` followed by `run_cycles(bus, u64::MAX, m)` executes
    /// the same instructions with the same cycle counts as one `run` (slicing never
    /// changes timing).
    pub fn run_cycles<B: Bus>(&mut self, bus: &mut B, cycle_limit: u64, max_instructions: u64) -> StopReason {
        match self.run_lent::<B, false>(bus, max_instructions, cycle_limit, false) {
            Exit::Limit => StopReason::Limit,
            Exit::Halt { pc } => StopReason::Halt { pc },
            Exit::Idle { pc } => StopReason::Idle { pc },
            Exit::Swi { pc } => StopReason::Swi { pc },
            Exit::Fault(f) => StopReason::Fault(f),
            // the chip-only exits never happen without `CHIP`
            _ => StopReason::CycleLimit,
        }
    }

    /// The chip's run: no step limit, the bus's deadline and the chip's stop reasons.
    pub(crate) fn run_slice<B: Bus>(&mut self, bus: &mut B) -> Exit {
        self.run_lent::<B, true>(bus, u64::MAX, u64::MAX, false)
    }

    /// [`Cpu::run_slice`] keeping the step log (`cpu/steplog.rs`): a record per
    /// instruction, the slice ending when the log is full.
    pub(crate) fn run_slice_logged<B: Bus>(&mut self, bus: &mut B) -> Exit {
        self.run_lent::<B, true>(bus, u64::MAX, u64::MAX, true)
    }

    /// The decode cache is lent to the loop for its whole duration, so instructions
    /// execute in place from their cache entries (no copies).
    #[inline(always)]
    fn run_lent<B: Bus, const CHIP: bool>(&mut self, bus: &mut B, max_instructions: u64, cycle_limit: u64, log: bool) -> Exit {
        let mut cache = std::mem::take(&mut self.cache);
        let r = self.run_loop::<B, CHIP>(&mut cache, bus, max_instructions, cycle_limit, log);
        self.cache = cache;
        r
    }

    /// The next fetch slot inside the loop (`cycles` is only written back on exit).
    #[inline(always)]
    pub(super) fn loop_fetch_slot(&self) -> u64 {
        let f = self.pipe.next_fetch_cycle();
        if self.idle {
            f.max(self.pipe.cycles())
        } else {
            f
        }
    }

    /// The "interrupt possible" gate of the loop ([`Cpu::int_gate`], a field: a local
    /// cost a register the loop spilled other values for): a step asks
    /// `acceptable_interrupt` only when `(ST | 1 << 31) & gate != 0`, i.e. while IDLE or with NMI pending
    /// (bit 31: always; ST's bits 31-16 read 0), with another request pending only while
    /// GIE is set (with GIE clear only NMI is acceptable, `acceptable_interrupt`), never
    /// with nothing pending. So an ISR running with a request pending does not scan the
    /// requests at every instruction, and no step loads `irq_pending` or `idle`.
    ///
    /// Inside the loop `irq_pending` changes only at an interrupt entry and `idle` only
    /// at an entry or an IDLE (the bus cannot reach the CPU; requests are raised between
    /// calls): the gate is recomputed exactly there. GIE itself is read from ST at every
    /// step (it is the step's ST anyway), so no write of ST needs to tell the loop.
    #[inline(always)]
    pub(super) fn interrupt_gate(&self) -> u32 {
        if self.idle || self.irq_pending & (1 << super::interrupts::NMI) != 0 {
            1 << 31
        } else if self.irq_pending != 0 {
            crate::regs::St::GIE.bits()
        } else {
            0
        }
    }

    /// The held word of an active RPTS (nothing is fetched), tested only while `busy`
    /// (which an active RPTS implies).
    #[inline(always)]
    fn held_word(&self) -> Option<u32> {
        if !self.busy {
            return None;
        }
        match self.rpts {
            Rpts::Active { word } => Some(word),
            _ => None,
        }
    }

    /// The loop keeps PC and the counters in locals (written back on exit and before
    /// anything that reads them: interrupt entry), so the per-instruction path stores
    /// nothing but the machine state the instruction itself changes.
    #[inline(always)]
    fn run_loop<B: Bus, const CHIP: bool>(
        &mut self,
        cache: &mut DecodeCache,
        bus: &mut B,
        max_instructions: u64,
        cycle_limit: u64,
        log: bool,
    ) -> Exit {
        debug_assert!(!CHIP || (max_instructions == u64::MAX && cycle_limit == u64::MAX));
        debug_assert!(CHIP || !log);
        let mut rec = NoRecord;
        let mut cache = cache.table_mut();
        self.sync_time();
        self.pipe.begin_call(bus.timing_epoch());
        if CHIP {
            self.flag_write = false;
        }
        let mut pc = self.pc;
        // Stop before a step that would start at or after the limit (internal time).
        let limit_t = cycle_limit.saturating_add(timing::T0);
        let mut executed = 0u64;
        let mut n = 0u64;
        // Breakpoints are not checked at the step the run starts with (resuming from one).
        let mut armed = false;
        self.int_gate = self.interrupt_gate();
        if log {
            self.log.begin(&self.pipe.counters);
        }
        let stop = 'run: loop {
            // While a replay is on, the steps are replayed steps (`cpu/replay_step.rs`)
            // until one needs this general body.
            if self.pipe.replaying() {
                let mut l = Locals { pc, executed, n, armed };
                let e = self.replay_steps::<B, CHIP>(&mut cache, bus, &mut l, max_instructions, limit_t, log);
                Locals { pc, executed, n, armed } = l;
                if let Some(e) = e {
                    break e;
                }
            }
            // The chip's runs have neither limit (`run_slice`).
            if !CHIP && n >= max_instructions {
                break Exit::Limit;
            }
            if !CHIP && self.pipe.le >= limit_t {
                break Exit::CycleLimit;
            }
            // (the step's first cycle, for the step log)
            let mut c0 = 0;
            if CHIP {
                // The fetch slot is never after `cycles`: compare it only near the deadline.
                let dl = bus.deadline();
                let now = self.pipe.cycles();
                if now >= dl && self.loop_fetch_slot() >= dl {
                    break Exit::Deadline;
                }
                bus.set_cycle(now);
                c0 = now;
            }
            if !CHIP {
                n += 1;
            }
            if (self.r[super::num::ST as usize] | 1 << 31) & self.int_gate != 0 {
                if let Some(v) = self.acceptable_interrupt() {
                    self.pc = pc;
                    self.pipe.trace_break();
                    let c0 = self.pipe.cycles();
                    if self.take_interrupt(bus, &mut rec, v).is_err() {
                        break Exit::Fault(self.fault);
                    }
                    pc = self.pc;
                    armed = true;
                    if CHIP {
                        self.entry_start = c0;
                        break Exit::Interrupt(v);
                    }
                    self.int_gate = self.interrupt_gate();
                    continue;
                }
                if self.idle {
                    break Exit::Idle { pc };
                }
            }
            let held = self.held_word();
            let fetched = held.is_none();
            let brk = CHIP && armed && fetched;
            let slot = match Self::fetch_decode_in(&mut cache, held, bus, pc, brk, &self.breakpoints) {
                Ok(x) => x,
                Err(Some(f)) => break Exit::Fault(f),
                Err(None) => break Exit::Break { pc },
            };
            armed = true;
            let (word, instr, pre) = cache.entry(slot);
            let tim = cache.timing(slot);
            let st = self.r[super::num::ST as usize];
            let key = (pc as u64) << 32 | word as u64;
            self.pipe.pre(bus, pc, st, tim, fetched, key);
            let r = match pre {
                Some(m) => self.execute_pre(bus, &mut rec, pc, word, m),
                None => self.execute(bus, &mut rec, pc, word, instr),
            };
            let flow = match r {
                Ok(flow) => flow,
                Err(Stop) => break Exit::Fault(self.fault),
            };
            let next = self.sequence(pc, flow);
            self.pipe.post(tim, flow.kind(), key);
            executed += 1;
            // SWI and IDLE (the last two flow kinds) in one test.
            if flow.kind() >= super::FLOW_IDLE {
                if flow == Flow::SWI {
                    break Exit::Swi { pc };
                }
                self.int_gate = self.interrupt_gate();
            }
            // (a full log ends the slice after the step's own stops)
            let full = log && self.log.push(c0, self.pipe.cycles(), pc, word, &self.pipe.counters);
            if next == pc {
                if let Rpts::Active { .. } = self.rpts {
                    // The chip runs each repetition as a step of its own (below), so the
                    // deadline is tested between repetitions exactly as between
                    // instructions.
                    if !CHIP {
                        match self.repeat(bus, &mut rec, pc, word, instr, pre, tim, max_instructions, &mut n, limit_t) {
                            Ok((k, done)) => {
                                executed += k;
                                if done {
                                    pc = pc.wrapping_add(1);
                                }
                            }
                            Err(k) => {
                                executed += k;
                                break 'run Exit::Fault(self.fault);
                            }
                        }
                        continue;
                    }
                } else if flow::is_halt_loop(instr) && self.acceptable_interrupt().is_none() {
                    break Exit::Halt { pc };
                }
            }
            if CHIP {
                if self.flag_write {
                    pc = next;
                    break Exit::FlagWrite;
                }
                if flow != Flow::NEXT && self.watch_reti {
                    if let Some(e) = reti_exit(word, flow, pc) {
                        pc = next;
                        break e;
                    }
                }
            }
            pc = next;
            if full {
                break Exit::Deadline;
            }
        };
        // A path replay in progress stays on: the next call goes on with it while the
        // bus's timing epoch holds (`Pipe::begin_call`); its lazy fields are written
        // back for the pipeline's users between calls.
        self.pipe.replay_sync();
        self.pc = pc;
        self.cycles = self.pipe.cycles();
        self.instructions += executed;
        if CHIP {
            // A comm-port READY wait inside the last step (a FIFO access ends the slice):
            // shift the pipeline now, so the chip sees the delayed fetch slot.
            let stall = bus.take_stall();
            if stall != 0 {
                self.advance_to(self.cycles + stall);
                // (the stall is the last step's when that was a logged instruction)
                let logged = matches!(stop, Exit::Deadline | Exit::FlagWrite | Exit::Reti { .. } | Exit::Halt { .. });
                if log && logged {
                    self.log.stalled(stall, self.cycles, &self.pipe.counters);
                }
            }
        }
        stop
    }

    /// The rest of an RPTS after its first repetition, in one go (the RPTS fast path):
    /// the held instruction repeats with nothing fetched and no interrupt acceptance
    /// (reference timing §6.5), so only execution, its pipeline timing and the RC count
    /// remain. It is not flow control (checked on its first execution), so every
    /// repetition's flow is NEXT. The canonical DSP kernel, RPTS ∥ MPYF3/ADDF3, gets its
    /// operand arrangement resolved once for all repetitions. Returns the repetitions
    /// executed and whether the repeat ended (`Err`: a fault, with the repetitions before
    /// it).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn repeat<B: Bus>(
        &mut self,
        bus: &mut B,
        rec: &mut NoRecord,
        pc: u32,
        word: u32,
        instr: &crate::isa::Instr,
        pre: &Option<exec::Pre>,
        tim: &timing::Static,
        max_instructions: u64,
        n: &mut u64,
        limit_t: u64,
    ) -> Result<(u64, bool), u64> {
        self.pipe.trace_break();
        if let Some(m) = pre.filter(|m| m.float_ext()) {
            let mut ctx = exec::Ctx { cpu: self, bus, rec, pc, word };
            let (k, r) = ctx.mac_repeat_f(&m, max_instructions - *n, tim, limit_t);
            *n += k;
            return match r {
                Err(Stop) => Err(k),
                Ok(true) => {
                    self.rpts = Rpts::Off;
                    self.busy = self.delay_left != 0;
                    Ok((k, true))
                }
                Ok(false) => Ok((k, false)),
            };
        }
        let mut k = 0;
        let mut done = false;
        while *n < max_instructions && self.pipe.le < limit_t {
            *n += 1;
            self.pipe.rep_begin();
            let mut ctx = exec::Ctx { cpu: self, bus, rec, pc, word };
            let ok = match pre {
                Some(m) => ctx.pre_step(m).is_ok(),
                None => ctx.exec(instr).is_ok(),
            };
            if !ok {
                self.pipe.rep_stop();
                return Err(k);
            }
            self.pipe.rep_end(tim);
            k += 1;
            if !self.rpts_continue() {
                self.rpts = Rpts::Off;
                self.busy = self.delay_left != 0;
                done = true;
                break;
            }
        }
        self.pipe.rep_stop();
        Ok((k, done))
    }

    /// Fetch the word at `pc` and make sure the decode cache holds its decoded form;
    /// returns the cache slot. Under an active RPTS the held word is used without a fetch.
    /// (The slot index, not the 28-byte instruction, crosses this boundary: returning the
    /// instruction through a `Result` made the compiler repack it byte-wise, and the
    /// store-forwarding stalls halved the loop's speed.) `Err(None)`: `pc` has a
    /// breakpoint and `brk` asks to stop at breakpoints.
    #[inline(always)]
    pub(super) fn fetch_decode<B: Bus>(
        cache: &mut DecodeCache,
        rpts: Rpts,
        bus: &mut B,
        pc: u32,
        brk: bool,
        breakpoints: &[u32],
    ) -> Result<usize, Option<Fault>> {
        let held = match rpts {
            Rpts::Active { word } => Some(word),
            _ => None,
        };
        Self::fetch_decode_in(&mut cache.table_mut(), held, bus, pc, brk, breakpoints)
    }

    /// [`Cpu::fetch_decode`] on the lent entries, with the held word of an active RPTS.
    #[inline(always)]
    fn fetch_decode_in<B: Bus>(
        cache: &mut Table<'_>,
        held: Option<u32>,
        bus: &mut B,
        pc: u32,
        brk: bool,
        breakpoints: &[u32],
    ) -> Result<usize, Option<Fault>> {
        let word = if let Some(word) = held {
            word
        } else {
            match bus.fetch(pc) {
                Ok(w) => w,
                Err(_) => return Err(Some(Fault::Bus { pc, addr: pc, write: false })),
            }
        };
        let slot = DecodeCache::slot(pc);
        if cache.hit(slot, pc, word) {
            return Ok(slot);
        }
        Self::decode_miss(cache, slot, pc, word, brk, breakpoints)
    }

    /// A breakpoint's entry stays decoded (poisoned, so that every visit comes here and
    /// the breakpoint is seen): it is not decoded again.
    #[cold]
    #[inline(never)]
    fn decode_miss(
        cache: &mut Table<'_>,
        slot: usize,
        pc: u32,
        word: u32,
        brk: bool,
        breakpoints: &[u32],
    ) -> Result<usize, Option<Fault>> {
        let bp = breakpoints.contains(&pc);
        if bp && brk {
            return Err(None);
        }
        if cache.poisoned_hit(slot, pc, word) {
            if !bp {
                cache.unpoison(slot);
            }
            return Ok(slot);
        }
        match decode(word, pc) {
            Ok(i) => {
                cache.insert(slot, pc, word, i);
                if bp {
                    // keep missing here, so the next pass stops again
                    cache.poison(pc);
                }
                Ok(slot)
            }
            Err(reason) => Err(Some(Fault::Illegal { pc, word, reason })),
        }
    }

    // ----------------------------------------------------------------- breakpoints

    /// Stop [`Cpu::run_until`] runs before executing the instruction at `addr` (not at
    /// the step a run starts with). Costs nothing on other addresses.
    pub fn add_breakpoint(&mut self, addr: u32) {
        if !self.breakpoints.contains(&addr) {
            self.breakpoints.push(addr);
        }
        self.cache.poison(addr);
    }

    pub fn remove_breakpoint(&mut self, addr: u32) {
        self.breakpoints.retain(|&a| a != addr);
    }

    pub fn breakpoints(&self) -> &[u32] {
        &self.breakpoints
    }
}

/// The chip's ISR-return exit for a RETIcond(D) at `pc` that returned (its condition
/// true).
#[inline]
pub(super) fn reti_exit(word: u32, flow: Flow, pc: u32) -> Option<Exit> {
    match word & RETI_MASK {
        RETI if flow.kind() == super::FLOW_JUMP => Some(Exit::Reti { pc, target: flow.target(), delayed: false }),
        RETID if flow.kind() == super::FLOW_DELAYED && flow.taken() => {
            Some(Exit::Reti { pc, target: flow.target(), delayed: true })
        }
        _ => None,
    }
}
