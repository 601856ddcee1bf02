//! The TMS320C40 chip around the CPU: time base and event scheduling ([`sched`]), on-chip
//! RAM and peripherals (two [`timer`]s, six comm ports ([`comm`]), six [`dma`] channels,
//! the memory-interface control registers), the IIOF pins and IIF flags ([`irq`]), and the
//! [`Board`] / [`CommLink`] interfaces the outside world plugs into. Timing rules: [`rules`].
//!
//! # Running
//! [`C40::run_until`] alternates between the devices and the CPU. Time at the chip level
//! is the CPU's next **fetch slot** (where the next step starts and where an interrupt is
//! acknowledged, reference §6.5): the chip handles every event before it, updates the
//! interrupt requests, then runs the CPU ([`crate::cpu::Cpu::run_until`]) until its next
//! fetch slot is past the next event — an event at cycle t is handled before any step
//! fetched after t. The CPU model executes an instruction at once and schedules its
//! stages (`cpu::timing`), so the accesses of the last ≤ 3 instructions fetched before t
//! (their R and E stages) may be timestamped up to 3 cycles after t although the event is
//! handled after them. IDLE waits for the next event (time passes, nothing executes) and
//! wakes in the cycle after it. `run_until(limit)` runs the steps fetched before `limit`;
//! [`C40::cycles`] (the last E) is then a few cycles past it.
//!
//! Wait states are the pipeline's: the CPU asks [`System`]'s `Bus::access_timing` for
//! every external access (port, strobe, the board's [`Board::wait_states`] combined with
//! the memory-interface control registers' SWW/WTCNT, [`rules::strobe_waits`]) and
//! places them in its stages. Comm-port READY stalls and DMA cycle stealing are charged
//! after the step as a stall, which shifts the whole pipeline (`Cpu::cycles` moved from
//! outside; rule `mem.data_wait`).
//!
//! # Idle fast-forward
//! With [`C40::fast_forward`] on, the chip probes, step by step, whether the CPU is in a
//! loop that provably changes nothing until the next event: one pass that returns to the
//! same complete CPU state (registers, ST, PC, pending requests, no delay slots, no RPTS)
//! **and the same pipeline state relative to `cycles`** ([`Cpu::pipeline_key`]: the
//! lockstep form, compared exactly) having written nothing and read only internal RAM or
//! memory the board calls plain (no peripheral register, no IACK). Such a pass repeats
//! identically until an event, so the chip adds the whole passes whose fetches all come
//! before the event ([`Cpu::repeat_passes`]: the pipeline shifted, cycles, instruction
//! count and rule counters grown) and steps the partial one: the state at the event
//! equals the stepped state. `B $` wait loops, `while (index <= N)` polls of a global the
//! ISR changes, are this. Off or on, results are identical (test `chip_fast_forward`).
//!
//! # Interrupt latency
//! A request raised in cycle N (an IIOF pin sampled low, a timer or DMA flag set by an
//! event at N) is acknowledged at the first fetch slot after N at which the CPU may take
//! it (GIE = 1, no delay slots, no RPTS; reference §6.5 step 0): N + 1 in straight-line
//! code, later when a standard transfer's refill or a slot is in the way. The ISR's
//! first instruction is fetched 5 cycles after the acknowledge and is in E 8 cycles
//! after it with the vector table and stack on chip (CPU rule `irq.latency`, C4x guide
//! p.7-20 "at least 8 cycles"; wait states of the vector read and the push add). So the
//! documented latency from the request to the ISR's first E is **9 cycles**
//! ([`rules::IRQ_LATENCY_FROM_REQUEST`]; reference §6.6: t0 + 1 acknowledge, ≥ t0 + 9).
//! Tests: `chip_interrupts` (level IIOF1, GIE masking, delay slots, a level still low
//! after RETI, an edge latched while GIE = 0), `timing_pipeline` T13.
//!
//! The CPU reads IIOFn's enable EIIOFn at IIF bit 4n+3 (Helios c40.m, the seed's
//! `load_iif(0xB0)` = FUNC1|TYPE1|EIIOF1); the chip raises IIOF requests only when
//! FUNCn & EIIOFn & FLAGn.

pub mod board;
pub mod bootrom;
pub mod comm;
pub mod debug;
pub mod dma;
pub mod irq;
pub mod isr_dist;
pub mod memif;
pub mod observe;
mod plain;
pub mod rules;
pub mod sched;
pub mod system;
pub mod timer;

pub use board::{AccessKind, Board, CommLink, ExtAccess, ExtBus, IsrWindow, PlainBank, Reply};
pub use debug::{OpenIsr, WatchHit, WatchKind};
pub use isr_dist::{CycleDist, IsrDist};
pub use observe::{timer_of_vector, ChipTrace, CycleStats, IsrStats, TimerJudge};
pub use system::{Blocked, System};

use crate::cpu::hooks::RunStop;
use crate::cpu::{Cpu, Fault};
use crate::regs::{num, St};

/// Why [`C40::run`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The cycle limit was reached.
    Limit,
    /// `B $` with no interrupt able to leave it.
    Halt {
        pc: u32,
    },
    /// IDLE with nothing able to wake it.
    Idle {
        pc: u32,
    },
    /// SWI (emulation breakpoint) at `pc`.
    Swi {
        pc: u32,
    },
    Fault(Fault),
    /// A CPU access to a comm-port FIFO that can never complete.
    Blocked {
        pc: u32,
        why: Blocked,
    },
    /// A breakpoint ([`C40::add_breakpoint`]): the instruction at `pc` is next. The run
    /// after this one executes it.
    Break {
        pc: u32,
    },
    /// A watched CPU data access ([`C40::add_watchpoint`]) by the instruction that just
    /// completed; `pc` is the next one's.
    Watch {
        hit: WatchHit,
        pc: u32,
    },
    /// The CPU took interrupt `vector` ([`C40::set_break_on_interrupt`]); the ISR's first
    /// instruction, at `pc`, is next.
    Interrupt {
        vector: u8,
        pc: u32,
    },
    /// The innermost open ISR (of `vector`, requested at cycle `asserted`) has run up to
    /// the response threshold of [`C40::set_break_on_overrun`]; `pc` is next.
    Overrun {
        vector: u8,
        asserted: u64,
        pc: u32,
    },
}

/// Cycles before the first retry of a failed fast-forward probe (doubling up to
/// [`PROBE_MAX_INTERVAL`] while probes keep failing).
const PROBE_INTERVAL: u64 = 32;
const PROBE_MAX_INTERVAL: u64 = 1 << 16;
/// Longest loop pass a probe looks for (cycles).
const PASS_CYCLES: u64 = 512;
/// A probe starts only with more than this many cycles before the next event.
const PROBE_ROOM: u64 = 64;

#[derive(Clone, PartialEq)]
struct Snapshot {
    r: [u32; 32],
    exp: [i8; 32],
    pc: u32,
    ivtp: u32,
    tvtp: u32,
    pending: u64,
    /// The pipeline's state relative to `cycles` (only comparable in its lockstep form).
    pipe: [u64; 8],
}

impl Snapshot {
    fn of(c: &Cpu) -> Option<Snapshot> {
        if c.in_delay_slots() || c.in_rpts() || c.is_idle() {
            return None;
        }
        let pipe = c.pipeline_key()?;
        Some(Snapshot { r: c.r, exp: c.exp, pc: c.pc, ivtp: c.ivtp, tvtp: c.tvtp, pending: c.pending_interrupts(), pipe })
    }

    /// `Snapshot::of(c).as_ref() == Some(self)`, compared in place (the cheap fields
    /// first, no copy of the registers).
    fn matches(&self, c: &Cpu) -> bool {
        if c.in_delay_slots() || c.in_rpts() || c.is_idle() {
            return false;
        }
        c.pc == self.pc
            && c.pending_interrupts() == self.pending
            && c.ivtp == self.ivtp
            && c.tvtp == self.tvtp
            && c.r == self.r
            && c.exp == self.exp
            && c.pipeline_key() == Some(self.pipe)
    }
}

struct Probe {
    start: Snapshot,
    cycles: u64,
    instructions: u64,
    rules: [u64; crate::cpu::N_RULES],
}

/// Fast-forward statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FastForwardStats {
    pub probes: u64,
    pub jumps: u64,
    pub cycles_skipped: u64,
    /// Instructions of the skipped passes (counted in `Cpu::instructions`, not executed).
    pub instructions_skipped: u64,
}

/// The chip: CPU + on-chip RAM and peripherals + the board.
pub struct C40<B: Board> {
    pub cpu: Cpu,
    pub sys: System<B>,
    /// Idle fast-forward (see the module doc). On by default.
    pub fast_forward: bool,
    pub ff_stats: FastForwardStats,
    probe: Option<Probe>,
    next_probe: u64,
    probe_interval: u64,
    /// Tests: the longest slice (see [`C40::set_slice_cap`]).
    slice_cap: Option<u64>,
    /// Measure ISR cycles on untraced runs (see [`observe`]). On by default; off gives
    /// the bare fast path (the `trace_cost` benchmark's baseline).
    pub observe_isrs: bool,
    /// ISR bookkeeping (see [`observe`]).
    isr: observe::IsrWatch,
    /// The attached trace, if any.
    trace: Option<Box<ChipTrace>>,
    /// Cycle the last interrupt entry began (set by the stepping loop).
    entry_cycle: u64,
    /// Debugger stops (see [`debug`]).
    dbg: debug::DebugStops,
    /// What the last interrupt update left (IIF, IIE, IIOF pins, pending requests), while
    /// no comm-port request was enabled: with the same inputs and no new flag or edge the
    /// update would change nothing (see [`C40::update_irqs`]).
    irq_view: Option<(u32, u32, u8, u64)>,
}

impl<B: Board> C40<B> {
    pub fn new(board: B) -> Self {
        C40 {
            cpu: Cpu::new(),
            sys: System::new(board),
            fast_forward: true,
            ff_stats: FastForwardStats::default(),
            probe: None,
            next_probe: 0,
            probe_interval: PROBE_INTERVAL,
            slice_cap: None,
            observe_isrs: true,
            isr: observe::IsrWatch::default(),
            trace: None,
            entry_cycle: 0,
            dbg: debug::DebugStops::default(),
            irq_view: None,
        }
    }

    /// Reset: CPU registers (IIF = 0), peripherals, pending requests. Memory is kept.
    pub fn reset(&mut self) {
        self.cpu.reset();
        self.sys.reset_peripherals();
        self.end_probe();
        self.probe_soon();
        self.isr.close_all();
        self.sys.board.isr_window(self.isr.window);
    }

    pub fn board(&self) -> &B {
        &self.sys.board
    }
    pub fn board_mut(&mut self) -> &mut B {
        &mut self.sys.board
    }

    /// The master clock (H1 cycles).
    pub fn cycles(&self) -> u64 {
        self.cpu.cycles
    }

    /// DMA channel `c`'s (0–5) words and waits since reset ([`dma::DmaStats`]), a wait
    /// still on counted up to now.
    pub fn dma_stats(&self, c: usize) -> dma::DmaStats {
        self.sys.dma_stats(c % 6, self.cpu.cycles.max(self.sys.now))
    }

    /// The wait DMA channel `c`'s engines (primary, auxiliary) are in: since which cycle,
    /// and for what.
    pub fn dma_waits(&self, c: usize) -> [Option<(u64, dma::WaitOn)>; 2] {
        self.sys.dma[c % 6].waits
    }

    /// Timer `n`'s (0, 1) H1 cycles between two TINTn with its present control and period
    /// ([`timer::Timer::tint_interval`]); `None` while it does not count.
    pub fn timer_tint_interval(&self, n: usize) -> Option<u64> {
        self.sys.timers[n % 2].tint_interval()
    }

    /// Read any address without side effects.
    pub fn peek(&self, addr: u32) -> Option<u32> {
        self.sys.peek(addr)
    }
    /// Store into internal RAM or board memory without side effects.
    pub fn poke(&mut self, addr: u32, value: u32) -> bool {
        self.sys.poke(addr, value)
    }

    /// Connect the far end of comm port `n`.
    pub fn attach_link(&mut self, n: usize, link: Box<dyn CommLink>) {
        self.sys.attach_link(n, link);
    }

    /// The CPU's next fetch slot: where the next step starts (and an interrupt is
    /// acknowledged).
    fn fetch_slot(&self) -> u64 {
        self.cpu.next_fetch_cycle()
    }

    /// Bring devices up to the CPU's next fetch slot (every event before it) and the CPU's
    /// interrupt view up to date. Returns that fetch slot and the next event's time, as
    /// [`Self::fetch_slot`] and [`System::next_event_time`] would answer now (the interrupt
    /// update changes neither), so the run loop does not ask twice.
    fn sync(&mut self) -> (u64, Option<u64>) {
        let (f, next) = loop {
            self.sys.set_die(self.cpu.r[num::DIE as usize]);
            let f = self.fetch_slot();
            let next = if f > 0 { self.sys.run_events(f - 1) } else { self.sys.next_event_time() };
            let steal = std::mem::take(&mut self.sys.steal);
            if steal == 0 {
                break (f, next);
            }
            let c = self.cpu.cycles + steal;
            self.cpu.advance_to(c);
        };
        self.update_irqs();
        if self.trace.is_some() {
            self.flush_pins();
        }
        (f, next)
    }

    fn update_irqs(&mut self) {
        let s = &mut self.sys;
        // The update is idempotent: the pins set the level flags the same way again, an
        // edge flag changes only with a new edge, and the requests follow IIF alone while
        // no comm-port level is enabled. So with nothing new since the last one, skip it.
        let view = (self.cpu.r[num::IIF as usize], self.cpu.r[num::IIE as usize], s.pins, self.cpu.pending_interrupts());
        if s.iif_set == 0 && s.edges == 0 && !s.nmi_edge && self.irq_view == Some(view) {
            return;
        }
        let mut iif = self.cpu.r[num::IIF as usize] | std::mem::take(&mut s.iif_set);
        iif = irq::iif_from_pins(iif, s.pins, std::mem::take(&mut s.edges));
        if std::mem::take(&mut s.nmi_edge) {
            iif |= irq::IIF_NMI;
        }
        self.cpu.r[num::IIF as usize] = iif;
        // Comm-port levels are raised only when IIE enables them (IIE writes end a run
        // slice), so the CPU does not carry a dozen always-true OCRDY/OCEMPTY requests;
        // with none enabled the ports' FIFO states are not even looked at.
        let comm_enabled = (self.cpu.r[num::IIE as usize] as u64 & 0x01FF_FFFE) << (irq::V_COMM0 - 1);
        let conds: [u8; 6] = if comm_enabled == 0 { [0; 6] } else { std::array::from_fn(|n| s.ports[n].conditions()) };
        let comm = irq::COMM_VECTORS;
        let req = irq::requests(iif, &conds) & (!comm | comm_enabled);
        let pend = self.cpu.pending_interrupts();
        let mut diff = (req ^ pend) & irq::MANAGED;
        while diff != 0 {
            let v = diff.trailing_zeros() as u8;
            if req >> v & 1 != 0 {
                self.cpu.raise_interrupt(v);
                let vi = v as usize & 63;
                self.isr.raised_at[vi] = match v.checked_sub(irq::V_IIOF0) {
                    Some(n) if n < 4 => s.pin_fell[n as usize].max(self.isr.acked_at[vi]),
                    _ => self.cpu.cycles,
                };
            } else {
                self.cpu.clear_interrupt(v);
            }
            diff &= diff - 1;
        }
        self.irq_view = (comm_enabled == 0).then(|| {
            let r = &self.cpu.r;
            (r[num::IIF as usize], r[num::IIE as usize], self.sys.pins, self.cpu.pending_interrupts())
        });
    }

    /// The CPU took vector `v`: the acknowledge clears its IIF flag.
    fn acknowledge(&mut self, v: u8) {
        self.cpu.r[num::IIF as usize] &= !irq::ack_flag(v);
    }

    /// Could an interrupt ever end IDLE or a `B $` (approximation used only to decide that
    /// a run has stopped: some source is enabled and something is still scheduled)?
    fn can_wake(&self) -> bool {
        let st = self.cpu.st();
        if !st.contains(St::GIE) {
            return false;
        }
        if self.cpu.acceptable_interrupt().is_some() {
            return true;
        }
        let iie = self.cpu.reg(num::IIE);
        let iif = self.cpu.reg(num::IIF);
        let pins = (0..4).any(|n| iif & irq::func(n) != 0 && iif & irq::eiiof(n) != 0);
        (iie != 0 || pins) && self.sys.next_event_time().is_some()
    }

    /// Run until `limit` (an absolute cycle) or a stop condition.
    pub fn run_until(&mut self, limit: u64) -> Stop {
        self.sys.limit = limit;
        if let Some(s) = self.dbg.pending.take() {
            return s;
        }
        loop {
            let (f, mut next_event) = self.sync();
            if let Some(why) = self.sys.blocked.take() {
                if why == Blocked::Limit {
                    self.cpu.advance_to(limit);
                    return Stop::Limit;
                }
                return Stop::Blocked { pc: self.cpu.pc, why };
            }
            // A FIFO write still waiting for room (its wait reached a run's end): time
            // passes event by event, the CPU stays held until the word is taken.
            let held = self.sys.held_write.is_some();
            if !self.sys.retry_held_write() {
                match self.sys.next_event_time() {
                    Some(t) if t < limit => self.cpu.advance_to(t.max(self.cpu.cycles + 1)),
                    Some(_) => {
                        self.cpu.advance_to(limit);
                        return Stop::Limit;
                    }
                    None => {
                        let n = self.sys.held_write.and_then(|(a, _)| system::fifo_reg(a)).map_or(0, |(n, _)| n);
                        return Stop::Blocked { pc: self.cpu.pc, why: Blocked::OutputFull(n) };
                    }
                }
                continue;
            }
            if held {
                // the completed write may have scheduled a transfer
                next_event = self.sys.next_event_time();
            }
            if f >= limit {
                return Stop::Limit;
            }
            if self.dbg.any {
                if let Some(s) = self.debug_stop_before(f) {
                    return s;
                }
            }
            // An event at cycle t is handled before any step fetched after t.
            let next = next_event.map_or(limit, |t| t.saturating_add(1).min(limit));
            let ff = self.ff_allowed();
            self.sys.deadline = if ff { self.ff_deadline(f, next) } else { next };
            if let Some(d) = self.slice_cap {
                self.sys.deadline = self.sys.deadline.min(f + d);
            }
            if self.dbg.any {
                self.sys.deadline = self.debug_deadline(self.sys.deadline);
            }
            let r = self.run_slice();
            match r {
                RunStop::Deadline | RunStop::FlagWrite | RunStop::Break { .. } => {}
                RunStop::Interrupt(v) => {
                    self.acknowledge(v);
                    let entry = match self.entry_cycle {
                        u64::MAX => self.cpu.entry_start,
                        c => c,
                    };
                    if self.observe_isrs || self.trace.is_some() {
                        self.isr_enter(v, entry);
                    }
                    if self.dbg.vectors >> (v & 63) & 1 != 0 {
                        self.dbg.pending = Some(Stop::Interrupt { vector: v, pc: self.cpu.pc });
                    }
                }
                RunStop::Reti { pc, target, delayed } => self.isr_reti(pc, target, delayed),
                RunStop::Idle { pc } => {
                    self.probe = None;
                    self.sync();
                    if self.cpu.acceptable_interrupt().is_some() {
                        continue;
                    }
                    if !self.can_wake() {
                        // As for `B $` below: transfers in flight still finish.
                        match self.sys.next_transfer_time() {
                            Some(t) if t < limit => {
                                self.cpu.advance_to(t.max(self.cpu.cycles + 1));
                                continue;
                            }
                            Some(_) => {
                                self.cpu.advance_to(limit);
                                return Stop::Limit;
                            }
                            None => return Stop::Idle { pc },
                        }
                    }
                    // Woken in the cycle after the next event (its fetch boundary).
                    let next = self.sys.next_event_time().map_or(limit, |t| t.saturating_add(1).min(limit));
                    self.cpu.advance_to(next);
                    continue;
                }
                RunStop::Halt { pc } => {
                    // `B $` that nothing can interrupt stops the run — but only once the DMA
                    // and the comm ports, which run on their own (C4UG ch. 12: DMA is
                    // concurrent with the CPU), have no word left in flight. Until then the
                    // loop keeps spinning as on the chip (fast-forwarded like any idle loop),
                    // so every word still reaches the far end.
                    if !self.can_wake() && self.sys.next_transfer_time().is_none() {
                        self.end_probe();
                        return Stop::Halt { pc };
                    }
                }
                RunStop::Swi { pc } => {
                    self.end_probe();
                    return Stop::Swi { pc };
                }
                RunStop::Fault(f) => {
                    self.end_probe();
                    return Stop::Fault(f);
                }
            }
            if ff {
                self.probe_end(r, next);
            }
            if self.dbg.any || self.sys.watch.on {
                if let Some(s) = self.debug_stop_after() {
                    return s;
                }
            }
        }
    }

    /// One run of the CPU up to `sys.deadline`: the stepping loop while a trace listens
    /// (or an ISR's RETIcondD slots are still to come), else the CPU's own loop, which
    /// stops at the RETI of a measured ISR.
    /// A trace that needs only the instruction fields keeps the fast loop, logged
    /// (`observe`'s logged runs).
    fn run_slice(&mut self) -> RunStop {
        let logged = self.trace.is_some() && self.logged_slice();
        if (self.trace.is_some() && !logged) || self.isr.stepping() {
            return self.step_until();
        }
        self.entry_cycle = u64::MAX;
        let watch = (self.observe_isrs || logged) && self.isr.active();
        self.cpu.set_watch_reti(watch);
        let (c0, i0) = (self.cpu.cycles, self.cpu.instructions);
        let r = if logged { self.run_logged() } else { self.cpu.run_until(&mut self.sys) };
        if watch && self.cpu.instructions > i0 {
            // the first step was an instruction (an entry would have stopped the run)
            self.isr.first_step(c0);
        }
        r
    }

    /// The deadline of a slice with fast-forward on (see the module doc): a probe pass
    /// when one is due and there is room before the next event, else up to the next
    /// event or the next probe.
    fn ff_deadline(&mut self, f: u64, next: u64) -> u64 {
        self.sys.volatile = false;
        if self.isr.active() {
            // an ISR is no idle loop: probe after its return
            return next;
        }
        if self.probe.is_none() && f >= self.next_probe {
            if next - f <= PROBE_ROOM {
                // nothing to gain before the event: probe after it
                return next;
            }
            if self.cpu.acceptable_interrupt().is_some() {
                // the slice's first fetch takes the interrupt, which ends any pass: probe
                // after the ISR returns (its return asks for a probe)
                return next;
            }
            match Snapshot::of(&self.cpu) {
                Some(s) => {
                    self.ff_stats.probes += 1;
                    self.cpu.add_breakpoint(s.pc);
                    self.probe = Some(Probe {
                        start: s,
                        cycles: self.cpu.cycles,
                        instructions: self.cpu.instructions,
                        rules: self.cpu.rule_cycles(),
                    });
                }
                None => self.probe_failed(f),
            }
        }
        if self.probe.is_some() {
            next.min(f + PASS_CYCLES)
        } else {
            next.min(self.next_probe.max(f + 1))
        }
    }

    /// A probe failed (or could not start): try again later, twice as late each time
    /// in a row, so code that never idles pays almost nothing.
    fn probe_failed(&mut self, f: u64) {
        self.next_probe = f + self.probe_interval;
        self.probe_interval = (self.probe_interval * 2).min(PROBE_MAX_INTERVAL);
    }

    /// Forget an active probe (the run stops).
    fn end_probe(&mut self) {
        if let Some(p) = self.probe.take() {
            self.remove_probe_break(p.start.pc);
        }
    }

    /// The probe's breakpoint goes, unless it is also a user's.
    fn remove_probe_break(&mut self, pc: u32) {
        if !self.dbg.is_break(pc) {
            self.cpu.remove_breakpoint(pc);
        }
    }

    /// Probe soon (an idle loop is likely now: an ISR returned, a `B $` ran).
    pub(crate) fn probe_soon(&mut self) {
        self.next_probe = 0;
        self.probe_interval = PROBE_INTERVAL;
    }

    /// A slice ran with fast-forward on: if it was a probe pass that came back to its
    /// start in the same state having changed nothing, repeat the pass up to the event.
    fn probe_end(&mut self, r: RunStop, next: u64) {
        let f = self.fetch_slot();
        if matches!(r, RunStop::Halt { .. }) && self.probe.is_none() {
            self.probe_soon();
        }
        let Some(start_pc) = self.probe.as_ref().map(|p| p.start.pc) else { return };
        self.remove_probe_break(start_pc);
        // A user's breakpoint at the start stops every pass: no pass may be skipped.
        let back = matches!(r, RunStop::Break { pc } | RunStop::Halt { pc } if pc == start_pc) && !self.dbg.is_break(start_pc);
        let same = back
            && !self.sys.volatile
            && self.sys.blocked.is_none()
            && f < next
            && self.probe.as_ref().is_some_and(|p| p.start.matches(&self.cpu));
        // The probe ends here either way; it is read in place (a few hundred bytes).
        if !same {
            self.probe = None;
            self.probe_failed(f);
            return;
        }
        let Some(p) = self.probe.as_ref() else { return };
        // One pass came back to the same state having changed nothing: repeat it.
        let len = self.cpu.cycles - p.cycles;
        let n = self.cpu.instructions - p.instructions;
        let now = self.cpu.rule_cycles();
        let rules: [u64; crate::cpu::N_RULES] = std::array::from_fn(|i| now[i] - p.rules[i]);
        self.probe = None;
        if len == 0 {
            self.probe_failed(f);
            return;
        }
        // Stepping would run every instruction fetched before `next`; pass j (j = 1..k)
        // fetches in [f + (j−1)·len, f + j·len).
        let k = (next - f) / len;
        self.cpu.repeat_passes(k, len, n, &rules);
        self.ff_stats.jumps += 1;
        self.ff_stats.cycles_skipped += k * len;
        self.ff_stats.instructions_skipped += k * n;
        self.probe_interval = PROBE_INTERVAL;
        self.next_probe = next;
    }

    /// Force every run slice to end `cycles` after its first fetch slot (`Some(1)`: one
    /// step per slice), for tests that check that slicing never changes results.
    #[doc(hidden)]
    pub fn set_slice_cap(&mut self, cycles: Option<u64>) {
        self.slice_cap = cycles;
    }

    /// Instructions the CPU really executed (those of fast-forwarded passes left out).
    pub fn instructions_executed(&self) -> u64 {
        self.cpu.instructions - self.ff_stats.instructions_skipped
    }

    /// H1 cycles spent in ISRs (first instruction to return, every vector, invocations
    /// that returned).
    pub fn isr_cycles(&self) -> u64 {
        self.isr.stats.iter().map(|s| s.service.sum).sum()
    }

    /// Run for `n` more cycles.
    pub fn run_for(&mut self, n: u64) -> Stop {
        let l = self.cpu.cycles.saturating_add(n);
        self.run_until(l)
    }
}
