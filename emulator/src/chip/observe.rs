//! Watching the chip run: ISR cycle statistics on every run, and the traced run loop that
//! feeds a [`c40_traces::Tracer`].
//!
//! # ISR statistics (always on, cheap)
//! The chip knows when the CPU takes an interrupt ([`RunStop::Interrupt`]). From then until
//! the ISR's RETIcond(D) returns, the chip steps the CPU with [`Cpu::step`] (whose outcome
//! names the word and the branch decision) instead of the record-free fast loop, so it sees
//! the ISR's first instruction and its return. Outside ISRs untraced runs keep the fast
//! path (`Cpu::run_until`) untouched: the cost is one branch per run slice.
//!
//! Definitions (H1 cycles, the master counter; same as the budget report's):
//! - asserted: the cycle the request arose — for IIOFn the later of the pin's last falling
//!   edge (sampled by the chip at the event or access that changed it) and the last
//!   acknowledge of the vector (a level still low re-requests at once); for other sources
//!   the instruction boundary at which the chip raised it.
//! - latency = first ISR instruction − asserted; service = end of the returning RETI (for
//!   RETIcondD: of its third delay slot) − first ISR instruction; response = the sum.
//!
//! # Traced runs
//! With a [`ChipTrace`] attached ([`C40::attach_trace`]), every CPU step goes through the
//! stepping loop and emits [`Instr`] (registers changed included), and the chip emits
//! [`IrqTaken`] before the ISR's first instruction, [`Reti`] after its return and
//! [`PinChange`] when it samples a new IIOFn/NMI level, and [`Dsplink`] for CPU data
//! accesses in [`ChipTrace::dsplink`]. Results are identical with and
//! without a trace (`tests/trace_identical.rs`); fast-forward over idle loops is switched
//! off while a trace listens unless [`ChipTrace::keep_fast_forward`] (skipped passes would
//! be missing from an instruction trace).
//!
//! # Logged runs
//! A trace whose sinks read no more than the instruction fields
//! (`c40_traces::Tracer::instr_fields_only`: the cycle-budget collector), with no
//! DSP-link range, keeps the fast execute loop (`Cpu::run_until_logged`:
//! the replayed step too): the loop logs each instruction as the stepping loop sees it
//! (`cpu/steplog.rs`), and at the end of the slice, before anything else is emitted
//! (`IrqTaken`, `Reti`, the board's and the pins' events), the chip turns the records into
//! [`Instr`] events in order. So every event and its place in the stream are the
//! stepping loop's (cli test `trace::budget_report_on_the_fast_loop_equals_the_stepping_loops`):
//! - the slice ends where the stepping loop's events could come between two steps: at an
//!   interrupt entry, at every RETIcond(D) of an open ISR (`watch_reti`, kept on for the
//!   trace whether or not ISR statistics are), after a step that left a board event
//!   (`System::log_steps`: the stepping loop emits it right after the step) or any
//!   access that ends a slice anyway, and when the log is full; ending a slice early
//!   changes nothing (`cpu::hooks`), not even the fast-forward's probes, which start only
//!   at the slice boundaries they would start at anyway;
//! - what it does not do the stepping loop does: a fast-forward probe pass (its end
//!   decides the next probe's time), a RETIcondD's delay slots, the debugger's stops;
//! - a READY stall (charged after the step by the system) is the last step's: the log
//!   completes that record (`StepLog::stalled`).

use super::isr_dist::IsrDist;
use super::{Board, IsrWindow, C40};
use crate::cpu::hooks::RunStop;
use crate::bus::{AccessKind, Bus};
use crate::cpu::steplog::RuleWatch;
use crate::cpu::timing::RuleId;
use crate::cpu::{StepEvent, StepOutcome};
use crate::regs::num;
use super::system::Logged;
use c40_traces::{CommWord, Dir, DmaState, DmaWord, Dsplink, Event, Instr, IrqTaken, Pin, PinChange, RegWrites, Reti, StallCause, Trace, Tracer};

/// What a traced step is compared with afterwards: the registers and their extended-precision
/// bytes (only when a sink reads `Instr::regs`: the budget collector does not).
struct Before {
    regs: Option<([u32; 32], [i8; 32])>,
}

/// Count, min, max and sum of a cycle quantity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CycleStats {
    pub n: u64,
    pub min: u64,
    pub max: u64,
    pub sum: u64,
}

impl CycleStats {
    #[inline]
    pub fn add(&mut self, v: u64) {
        if self.n == 0 || v < self.min {
            self.min = v;
        }
        self.max = self.max.max(v);
        self.sum += v;
        self.n += 1;
    }
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sum as f64 / self.n as f64
        }
    }
}

/// ISR statistics of one vector.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IsrStats {
    /// Times the CPU took the vector.
    pub taken: u64,
    /// Of the invocations that returned: latency, service and response cycles.
    pub latency: CycleStats,
    pub service: CycleStats,
    pub response: CycleStats,
    /// The invocation with the largest response: (first-instruction cycle, response).
    pub worst: (u64, u64),
}

/// A timer ISR's (TINT0 0x02, TINT1 0x2B) response judged against its timer's TINT
/// interval at the ISR's return — the period that times the next TINTn, so a program
/// that changes its timer's period mid-run is judged against the period in force.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TimerJudge {
    /// Returns judged (the timer counted at the return).
    pub judged: u64,
    /// Returns whose response exceeded the interval in force.
    pub overruns: u64,
    /// Shortest and longest interval seen at a judged return.
    pub min_period: u64,
    pub max_period: u64,
    /// The interval at the last judged return.
    pub last_period: u64,
}

impl TimerJudge {
    fn add(&mut self, response: u64, period: u64) {
        if self.judged == 0 || period < self.min_period {
            self.min_period = period;
        }
        self.max_period = self.max_period.max(period);
        self.last_period = period;
        self.judged += 1;
        self.overruns += (response > period) as u64;
    }
}

/// The timer (0 or 1) whose TINTn is `vector`, if it is one (the vector numbers: reference
/// timing §6.2, `irq::V_TINT0`/`V_TINT1`).
pub fn timer_of_vector(vector: u8) -> Option<usize> {
    match vector {
        super::irq::V_TINT0 => Some(0),
        super::irq::V_TINT1 => Some(1),
        _ => None,
    }
}

/// Deepest ISR nesting the chip tracks (deeper entries are counted in `taken` only).
const MAX_NEST: usize = 8;

#[derive(Clone, Copy, Debug, Default)]
struct Open {
    vector: u8,
    asserted: u64,
    /// First instruction's cycle (`u64::MAX` until it ran).
    first: u64,
}

/// A RETIcondD that returned: the ISR ends after its delay slots.
#[derive(Clone, Copy, Debug)]
struct PendingReti {
    slots: u8,
    pc: u32,
    target: u32,
}

/// Per-chip ISR bookkeeping.
#[derive(Clone, Debug)]
pub(crate) struct IsrWatch {
    pub(crate) stats: Box<[IsrStats; 64]>,
    /// Per vector, the distributions behind `stats`' service and response.
    dists: Vec<IsrDist>,
    open: [Open; MAX_NEST],
    pub(crate) depth: usize,
    overflow: usize,
    pending_reti: Option<PendingReti>,
    /// Cycle the current request of each vector arose.
    pub(crate) raised_at: [u64; 64],
    /// Cycle of the last acknowledge of each vector.
    pub(crate) acked_at: [u64; 64],
    /// What the board is told of the outermost ISR ([`Board::isr_window`]).
    pub(crate) window: IsrWindow,
    /// TINT0's and TINT1's ISRs against their timer's interval at each return.
    pub(crate) timer_judge: [TimerJudge; 2],
}

impl Default for IsrWatch {
    fn default() -> Self {
        IsrWatch {
            stats: Box::new([IsrStats::default(); 64]),
            dists: vec![IsrDist::default(); 64],
            open: [Open::default(); MAX_NEST],
            depth: 0,
            overflow: 0,
            pending_reti: None,
            raised_at: [0; 64],
            acked_at: [0; 64],
            window: IsrWindow::default(),
            timer_judge: [TimerJudge::default(); 2],
        }
    }
}

impl IsrWatch {
    /// True while the chip must step (an ISR is open).
    #[inline]
    pub(crate) fn active(&self) -> bool {
        self.depth + self.overflow > 0
    }

    /// The chip must step (a RETIcondD's slots are still to run).
    #[inline]
    pub(crate) fn stepping(&self) -> bool {
        self.pending_reti.is_some()
    }

    /// A fast run's first step was an instruction that started at `c0`: the innermost
    /// open ISR's first instruction, if it had none yet.
    #[inline]
    pub(crate) fn first_step(&mut self, c0: u64) {
        if self.depth > 0 {
            let top = &mut self.open[self.depth - 1];
            if top.first == u64::MAX {
                top.first = c0;
            }
        }
    }

    /// The innermost open invocation: (vector, asserted, first instruction's cycle or
    /// `u64::MAX`).
    pub(crate) fn top(&self) -> Option<(u8, u64, u64)> {
        let o = self.open[..self.depth].last()?;
        Some((o.vector, o.asserted, o.first))
    }

    /// Forget open invocations (reset).
    pub(crate) fn close_all(&mut self) {
        self.depth = 0;
        self.overflow = 0;
        self.pending_reti = None;
        self.window.open_since = None;
    }

    fn enter(&mut self, vector: u8, asserted: u64) {
        self.stats[vector as usize & 63].taken += 1;
        if self.depth < MAX_NEST {
            self.open[self.depth] = Open { vector, asserted, first: u64::MAX };
            self.depth += 1;
        } else {
            self.overflow += 1;
        }
    }

    /// The innermost ISR returned at `end`; `timer_period` is the TINT interval of its
    /// timer at `end` when the vector is a timer's and the timer counts.
    fn close(&mut self, end: u64, timer_period: Option<u64>) {
        if self.overflow > 0 {
            self.overflow -= 1;
            return;
        }
        if self.depth == 0 {
            return;
        }
        self.depth -= 1;
        let o = self.open[self.depth];
        if o.first == u64::MAX {
            return;
        }
        let s = &mut self.stats[o.vector as usize & 63];
        let lat = o.first.saturating_sub(o.asserted);
        let svc = end.saturating_sub(o.first);
        s.latency.add(lat);
        s.service.add(svc);
        s.response.add(lat + svc);
        if lat + svc > s.worst.1 {
            s.worst = (o.first, lat + svc);
        }
        let d = &mut self.dists[o.vector as usize & 63];
        d.service.add(svc);
        d.response.add(lat + svc);
        if let (Some(n), Some(p)) = (timer_of_vector(o.vector), timer_period) {
            self.timer_judge[n].add(lat + svc, p);
        }
    }
}

/// What a traced run feeds: the tracer (owned sinks; share a `BudgetCollector` through
/// [`c40_traces::Shared`] to read it afterwards).
pub struct ChipTrace {
    pub tracer: Tracer<'static>,
    /// Keep idle fast-forward on (for sinks that do not need every main-loop instruction,
    /// such as the budget report alone).
    pub keep_fast_forward: bool,
    /// Addresses of the board's DSPLINK (the caller knows the board): CPU data accesses
    /// there are reported as [`Dsplink`] events (`wait` = the access's wait states).
    pub dsplink: Option<std::ops::Range<u32>>,
    /// Step every instruction even where the sinks would take the logged run (see the
    /// module doc): the oracle the logged run is tested against.
    pub stepping: bool,
    /// Pin levels last reported (bits 0–3 IIOF0–3, bit 4 NMI); `None` before the first.
    pins: Option<u8>,
    /// The logged run may be used ([`C40::attach_trace`]).
    logged: bool,
    /// A logged slice's instruction events, handed to the tracer at once (at most a step
    /// log's worth: `cpu/steplog.rs`).
    instrs: Vec<Instr>,
}

impl ChipTrace {
    pub fn new(tracer: Tracer<'static>) -> Self {
        ChipTrace { tracer, keep_fast_forward: false, dsplink: None, stepping: false, pins: None, logged: false, instrs: Vec::new() }
    }
}

use crate::cpu::run_words::{RETI, RETID, RETI_MASK};

impl<B: Board> C40<B> {
    /// Attach a trace: every following run steps the CPU and emits events to it.
    pub fn attach_trace(&mut self, t: ChipTrace) {
        let mut t = t;
        self.sys.log_pins = true;
        self.sys.board.set_trace(true);
        // The trace starts from the channels' present state (a stop it never saw start
        // would read as a lone edge).
        self.sys.dma_active = (0..6).filter(|&c| self.sys.dma_is_active(c)).fold(0, |m, c| m | 1 << c);
        self.sys.pin_log_n = 0;
        t.pins = Some(self.sys.pins | (self.sys.nmi_pin as u8) << 4);
        t.logged = !t.stepping && t.dsplink.is_none() && !t.tracer.wants_registers() && t.tracer.instr_fields_only();
        self.trace = Some(Box::new(t));
    }

    /// Detach the trace (finish its sinks with `tracer.finish()`).
    pub fn detach_trace(&mut self) -> Option<ChipTrace> {
        self.sys.log_pins = false;
        self.sys.word_log = Vec::new();
        self.sys.board.set_trace(false);
        self.trace.take().map(|b| *b)
    }

    pub fn trace_mut(&mut self) -> Option<&mut ChipTrace> {
        self.trace.as_deref_mut()
    }

    /// ISR statistics of `vector` since the chip was made (or [`C40::reset_isr_stats`]).
    pub fn isr_stats(&self, vector: u8) -> &IsrStats {
        &self.isr.stats[vector as usize & 63]
    }

    /// The distributions of `vector`'s service and response cycles (as [`C40::isr_stats`]).
    pub fn isr_dist(&self, vector: u8) -> &IsrDist {
        &self.isr.dists[vector as usize & 63]
    }

    /// Vectors with at least one interrupt taken.
    pub fn isr_vectors(&self) -> impl Iterator<Item = u8> + '_ {
        (0..64u8).filter(|&v| self.isr.stats[v as usize].taken > 0)
    }

    /// Timer `n`'s (0 or 1) ISR returns judged against its TINT interval at each return
    /// ([`TimerJudge`]).
    pub fn timer_isr_judge(&self, n: usize) -> &TimerJudge {
        &self.isr.timer_judge[n % 2]
    }

    pub fn reset_isr_stats(&mut self) {
        *self.isr.stats = [IsrStats::default(); 64];
        self.isr.timer_judge = [TimerJudge::default(); 2];
        self.isr.dists = vec![IsrDist::default(); 64];
    }

    /// True while an ISR is open (entered, not yet returned).
    pub fn in_isr(&self) -> bool {
        self.isr.active()
    }

    /// Fast-forward allowed now (not while a full trace listens).
    pub(crate) fn ff_allowed(&self) -> bool {
        self.fast_forward && self.trace.as_ref().is_none_or(|t| t.keep_fast_forward)
    }

    /// The CPU took vector `v` (its entry has run; the next step is the ISR's first
    /// instruction). `entry_cycle` = the cycle the entry began.
    pub(crate) fn isr_enter(&mut self, v: u8, entry_cycle: u64) {
        let vi = v as usize & 63;
        let asserted = self.isr.raised_at[vi].min(entry_cycle);
        self.isr.acked_at[vi] = entry_cycle;
        let outermost = !self.isr.active();
        self.isr.enter(v, asserted);
        if outermost {
            self.isr.window.open_since = Some(entry_cycle);
            self.sys.board.isr_window(self.isr.window);
        }
        if let Some(t) = self.trace.as_deref_mut() {
            let sp = self.cpu.r[num::SP as usize];
            let return_pc = self.sys.peek(sp).unwrap_or(0);
            t.tracer.emit(&Event::IrqTaken(IrqTaken {
                cycle: entry_cycle,
                vector: v,
                asserted,
                return_pc,
                isr_pc: self.cpu.pc,
            }));
        }
    }

    /// This slice may be a logged run (see the module doc): a trace that allows it, and
    /// no fast-forward probe or debugger stop the stepping loop takes.
    #[inline]
    pub(crate) fn logged_slice(&self) -> bool {
        self.trace.as_ref().is_some_and(|t| t.logged) && self.probe.is_none() && !self.dbg.any && !self.sys.watch.on
    }

    /// The CPU's run of a logged slice: the step log turned into [`Instr`] events, then
    /// what the stepping loop emits after a step (the logged pins and board events),
    /// except at the stops where it emits that later (interrupt entry, IDLE, SWI, fault)
    /// or after the return (RETI: [`C40::isr_reti`]).
    pub(crate) fn run_logged(&mut self) -> RunStop {
        self.sys.log_steps = true;
        let r = self.cpu.run_until_logged(&mut self.sys);
        self.sys.log_steps = false;
        if let Some(t) = self.trace.as_deref_mut().filter(|t| t.tracer.on()) {
            t.instrs.clear();
            t.instrs.extend(self.cpu.step_log().iter().map(|s| {
                let pipe_stall = s.stall.saturating_sub(s.sys_stall);
                let cause = if s.sys_stall > 0 && s.sys_stall >= pipe_stall {
                    StallCause::WaitState
                } else {
                    stall_cause(s.rule as usize)
                };
                Instr {
                    cycle: s.c0,
                    pc: s.pc,
                    word: s.word,
                    cycles: s.cycles,
                    stall: s.stall,
                    cause,
                    rule: s.rule as _,
                    regs: RegWrites::EMPTY,
                }
            }));
            t.tracer.emit_instrs(&t.instrs);
        }
        match r {
            RunStop::Interrupt(_) | RunStop::Idle { .. } | RunStop::Swi { .. } | RunStop::Fault(_) | RunStop::Reti { .. } => {}
            _ => self.flush_pins(),
        }
        r
    }

    /// Report pin changes the system logged (traced runs only).
    pub(crate) fn flush_pins(&mut self) {
        flush_pins(self.trace.as_deref_mut(), &mut self.sys);
    }

    /// The stepping run loop: same contract as [`crate::cpu::Cpu::run_until`] (see
    /// `cpu::hooks`), one [`crate::cpu::Cpu::step`] at a time, emitting to the trace if
    /// one is attached and closing ISRs at their RETI. Returns as soon as no ISR is open
    /// and no trace listens (the caller goes back to the fast path).
    pub(crate) fn step_until(&mut self) -> RunStop {
        let mut trace = self.trace.take();
        let r = self.step_loop(trace.as_deref_mut());
        self.trace = trace;
        r
    }

    fn step_loop(&mut self, mut trace: Option<&mut ChipTrace>) -> RunStop {
        let mut first = true;
        let want_regs = trace.as_ref().is_some_and(|t| t.tracer.wants_registers());
        let mut rules = RuleWatch::new(self.cpu.rule_counters());
        loop {
            if trace.is_none() && !self.isr.stepping() {
                return RunStop::Deadline;
            }
            if self.cpu.next_fetch_cycle() >= self.sys.deadline() {
                return RunStop::Deadline;
            }
            // As `Cpu::run_until`: stop before a breakpoint's instruction, never at the
            // step the slice starts with (the fast-forward's probes end this way).
            if !first && self.cpu.breakpoints().contains(&self.cpu.pc) {
                return RunStop::Break { pc: self.cpu.pc };
            }
            first = false;
            if self.dbg.any && self.user_break_here() {
                return RunStop::Break { pc: self.cpu.pc };
            }
            let c0 = self.cpu.cycles;
            self.sys.set_cycle(c0);
            let iif = self.cpu.r[num::IIF as usize];
            let die = self.cpu.r[num::DIE as usize];
            let iie = self.cpu.r[num::IIE as usize];
            // Build events only when a sink listens (a sinkless tracer costs the stepping).
            let on = trace.as_ref().is_some_and(|t| t.tracer.on());
            // (Built in place and passed by reference: this runs every traced step.)
            let before = Before { regs: (on && want_regs).then_some((self.cpu.r, self.cpu.exp)) };
            let out = self.cpu.step(&mut self.sys);
            let stall = self.sys.take_stall();
            if stall != 0 {
                // as `Cpu::run_until`: shift the pipeline now (the chip sees the delayed fetch slot)
                self.cpu.advance_to(self.cpu.cycles + stall);
            }
            match out.event {
                StepEvent::Executed => {}
                StepEvent::Interrupt { vector } => {
                    self.entry_cycle = c0;
                    return RunStop::Interrupt(vector);
                }
                StepEvent::Idle => return RunStop::Idle { pc: self.cpu.pc },
                StepEvent::Swi => return RunStop::Swi { pc: out.pc },
                StepEvent::Fault(f) => return RunStop::Fault(f),
            }
            let end = self.cpu.cycles;
            if self.isr.depth > 0 {
                let top = &mut self.isr.open[self.isr.depth - 1];
                if top.first == u64::MAX {
                    top.first = c0;
                }
            }
            // (every traced step, emitted or not: the watch must see each step's counters)
            let pipe = if trace.is_some() { rules.step(self.cpu.rule_counters()) } else { (0, 0) };
            if let Some(t) = trace.as_deref_mut().filter(|_| on) {
                self.emit_step(t, &out, &before, pipe, (c0, end), stall);
            }
            let returned = self.isr_step_return(trace.as_deref_mut(), &out, end);
            if trace.is_some() {
                flush_pins(trace.as_deref_mut(), &mut self.sys);
            }
            if returned {
                // Back in the interrupted code, often an idle loop: end the slice so the
                // chip can probe it for a fast-forward (as `Cpu::run_until` stops at RETI).
                return RunStop::Deadline;
            }
            if self.cpu.r[num::IIF as usize] != iif
                || self.cpu.r[num::DIE as usize] != die
                || self.cpu.r[num::IIE as usize] != iie
            {
                return RunStop::FlagWrite;
            }
            if let Some(b) = out.branch {
                if b.taken && !b.delayed && b.target == out.pc && self.cpu.acceptable_interrupt().is_none() {
                    return RunStop::Halt { pc: out.pc };
                }
            }
        }
    }

    /// Emits a traced step to `t`: its DSP-link accesses and its [`Instr`] (the registers
    /// it changed against `before`, the stall and its cause from the rule counters: `pipe`,
    /// as [`stall_rules`]); `span` is its first and end cycle, `stall` the wait states the
    /// system added.
    fn emit_step(&mut self, t: &mut ChipTrace, out: &StepOutcome, before: &Before, pipe: (u64, usize), span: (u64, u64), stall: u64) {
        let (c0, end) = span;
        let mut regs = RegWrites::EMPTY;
        if let Some((r, e)) = before.regs.as_ref() {
            // Eight registers at a time: a step writes one or two, so most groups are
            // equal and one wide compare skips them (a traced run does this every step).
            let (cr, ce) = (&self.cpu.r, &self.cpu.exp);
            for g in (0..32).step_by(8) {
                if r[g..g + 8] == cr[g..g + 8] && e[g..g + 8] == ce[g..g + 8] {
                    continue;
                }
                for i in (g..g + 8).filter(|&i| r[i] != cr[i] || e[i] != ce[i]) {
                    let v = if !(8..0x1C).contains(&i) { ((ce[i] as u8 as u64) << 32) | cr[i] as u64 } else { cr[i] as u64 };
                    regs.push(i as u8, v);
                }
            }
        }
        let cycles = (end - c0).min(u32::MAX as u64) as u32;
        if let Some(r) = &t.dsplink {
            let rd = out.reads[..out.n_reads as usize].iter().map(|a| (a, Dir::Read, AccessKind::Read));
            let wr = out.writes[..out.n_writes as usize].iter().map(|a| (a, Dir::Write, AccessKind::Write));
            for (a, dir, kind) in rd.chain(wr).filter(|(a, _, _)| r.contains(&a.addr)) {
                // the wait states the pipeline was given for this access
                let wait = self.sys.access_timing(a.addr, kind).wait.min(u16::MAX as u32) as u16;
                t.tracer.emit(&Event::Dsplink(Dsplink { cycle: c0, addr: a.addr, dir, value: a.value, wait }));
            }
        }
        // Stall cycles and their cause from the pipeline model's rule counters.
        let (pipe_stall, rule) = pipe;
        let total_stall = pipe_stall + stall;
        let cause = if stall > 0 && stall >= pipe_stall {
            StallCause::WaitState
        } else {
            stall_cause(rule)
        };
        t.tracer.emit(&Event::Instr(Instr {
            cycle: c0,
            pc: out.pc,
            word: out.word,
            cycles,
            stall: total_stall.min(u32::MAX as u64) as u32,
            cause,
            rule: rule as _,
            regs,
        }));
    }

    /// The ISR's return after a step inside one: a RETIcondD's delay slots counted down, or
    /// a taken RETIcond; true when that closed the last open ISR.
    #[inline]
    fn isr_step_return(&mut self, trace: Option<&mut ChipTrace>, out: &StepOutcome, end: u64) -> bool {
        let mut returned = false;
        if let Some(p) = self.isr.pending_reti.as_mut() {
            p.slots -= 1;
            if p.slots == 0 {
                let p = self.isr.pending_reti.take().unwrap();
                self.isr_return(trace, end, p.pc, p.target);
                returned = !self.isr.active();
            }
        } else if self.isr.active() {
            if let Some(b) = out.branch.filter(|b| b.taken) {
                match out.word & RETI_MASK {
                    RETI => {
                        self.isr_return(trace, end, out.pc, b.target);
                        returned = !self.isr.active();
                    }
                    RETID => self.isr.pending_reti = Some(PendingReti { slots: 3, pc: out.pc, target: b.target }),
                    _ => {}
                }
            }
        }
        returned
    }

    fn isr_return(&mut self, trace: Option<&mut ChipTrace>, end: u64, pc: u32, target: u32) {
        let timer = self.isr.top().and_then(|(v, _, _)| timer_of_vector(v));
        let timer_period = timer.and_then(|n| self.sys.timers[n].tint_interval());
        self.isr.close(end, timer_period);
        if !self.isr.active() {
            if let Some(a) = self.isr.window.open_since.take() {
                self.isr.window.last_closed = Some((a, end));
                self.sys.board.isr_window(self.isr.window);
            }
        }
        if let Some(t) = trace {
            t.tracer.emit(&Event::Reti(Reti { cycle: end, pc, return_pc: target }));
        }
        if !self.isr.active() {
            // back in the interrupted code, often an idle loop
            self.probe_soon();
        }
    }

    /// The fast run stopped at a measured ISR's RETIcond(D) at `pc` (see
    /// `cpu::hooks`): close the ISR now, or after the delayed form's three slots (the
    /// stepping loop counts them).
    /// A logged run's trace gets the `Reti` (with the cycle the stepping loop gives it:
    /// the end of the returning step) and then, as after the stepping loop's step, the
    /// pins' and board's events.
    pub(crate) fn isr_reti(&mut self, pc: u32, target: u32, delayed: bool) {
        if delayed {
            self.isr.pending_reti = Some(PendingReti { slots: 3, pc, target });
        } else {
            let end = self.cpu.cycles;
            let mut trace = self.trace.take();
            self.isr_return(trace.as_deref_mut(), end, pc, target);
            self.trace = trace;
        }
        if self.trace.is_some() {
            self.flush_pins();
        }
    }
}

/// (Asked after every traced step, and mostly nothing was logged: that test is inlined.)
#[inline]
fn flush_pins<B: Board>(t: Option<&mut ChipTrace>, sys: &mut super::System<B>) {
    if sys.pin_log_n == 0 && sys.word_log.is_empty() && !sys.board.trace_pending() {
        return;
    }
    flush_logged(t, sys);
}

#[inline(never)]
fn flush_logged<B: Board>(t: Option<&mut ChipTrace>, sys: &mut super::System<B>) {
    let n = std::mem::take(&mut sys.pin_log_n) as usize;
    let Some(t) = t else {
        sys.word_log.clear();
        return;
    };
    sys.board.drain_trace(&mut |e| t.tracer.emit(e));
    for &(cycle, w) in &sys.word_log {
        match w {
            Logged::Comm { port, out, value } => {
                let dir = if out { Dir::Write } else { Dir::Read };
                t.tracer.emit(&Event::Comm(CommWord { cycle, port, dir, value }));
            }
            Logged::Dma { channel, src, dst, value } => {
                t.tracer.emit(&Event::DmaWord(DmaWord { cycle, channel, src, dst, value }));
            }
            Logged::DmaState { channel, active } => {
                t.tracer.emit(&Event::DmaState(DmaState { cycle, channel, active }));
            }
        }
    }
    sys.word_log.clear();
    let mut prev = t.pins.unwrap_or(sys.pins | (sys.nmi_pin as u8) << 4);
    for &(cycle, now) in &sys.pin_log[..n] {
        let changed = prev ^ now;
        for (b, pin) in Pin::ALL.iter().enumerate() {
            if changed >> b & 1 != 0 {
                t.tracer.emit(&Event::Pin(PinChange { cycle, pin: *pin, high: now >> b & 1 != 0 }));
            }
        }
        prev = now;
    }
    t.pins = Some(prev);
}

/// The trace's stall cause for a timing rule (C4x guide §8: program-flow, register and
/// memory conflicts; wait states; cache).
fn stall_cause(rule: usize) -> StallCause {
    const BRANCH: [RuleId; 8] = [
        RuleId::StdTaken,
        RuleId::StdNotTaken,
        RuleId::Trap,
        RuleId::RptsSetup,
        RuleId::RptbSetup,
        RuleId::Annulled,
        RuleId::StdNoPrefetch,
        RuleId::IrqEntry,
    ];
    if rule == 0 {
        StallCause::None
    } else if BRANCH.iter().any(|r| *r as usize == rule) {
        StallCause::Branch
    } else if [RuleId::RegConflict, RuleId::RegLda, RuleId::RegReadModify].iter().any(|r| *r as usize == rule) {
        StallCause::Register
    } else if [RuleId::RamDual, RuleId::BusSerial].iter().any(|r| *r as usize == rule) {
        StallCause::Memory
    } else if [RuleId::FetchWait, RuleId::DataWait].iter().any(|r| *r as usize == rule) {
        StallCause::WaitState
    } else if [RuleId::ICache, RuleId::ICacheControl].iter().any(|r| *r as usize == rule) {
        StallCause::Cache
    } else {
        StallCause::None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Responses 40, 41, 25 against intervals 2500, 30, 30: only the second overran; the
    /// range is 30..2500 and the last interval 30.
    #[test]
    fn a_timer_judge_counts_against_the_interval_in_force() {
        let mut j = TimerJudge::default();
        j.add(40, 2500);
        j.add(41, 30);
        j.add(25, 30);
        assert_eq!(j, TimerJudge { judged: 3, overruns: 1, min_period: 30, max_period: 2500, last_period: 30 });
        assert_eq!((timer_of_vector(0x02), timer_of_vector(0x2B), timer_of_vector(0x04)), (Some(0), Some(1), None));
    }
}
