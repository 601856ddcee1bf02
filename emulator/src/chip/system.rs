//! Everything on the chip but the CPU: internal RAM, the peripheral bus, the event engine,
//! and the [`Bus`] the CPU sees (routing to internal RAM, peripherals or the [`Board`]).
//!
//! Time inside a CPU step is `now`: the pipeline model's cycle of the access in progress
//! ([`Bus::set_now`], asked before every peripheral and external access; the hook's
//! `set_cycle` gives the step's last E before that). Every peripheral and board access is
//! timestamped with it. Wait states are the pipeline's: [`Bus::access_timing`] answers
//! with the board's RDY timing and the strobe settings, and the CPU model places them.
//! Device events happen only between steps (the chip runs the CPU up to the next event:
//! an event at cycle t is handled before the first step fetched after t), or inside a
//! step while a CPU access waits on a comm-port FIFO (READY stall: the events run until
//! the FIFO can take or give the word, and the wait is charged to the CPU as a stall,
//! which shifts its pipeline).
//!
//! Anything a CPU access does that changes device state (FIFO push/pop, a timer, DMA or
//! comm-port register write, a board pin change, a board access that moves the board's
//! next event) ends the current run slice (`deadline ← 0`), so the chip re-evaluates
//! interrupts and the next event before the next instruction. A board device access
//! that moves neither a pin nor the board's next event (the ISR's DM data reads) lets
//! the slice go on (test `trace_cross_check::slicing_never_changes_a_run`).

use super::board::{AccessKind, Board, CommLink, ExtAccess, ExtBus};
use super::plain::PlainMemory;
use super::comm::CommPort;
use super::dma::{self, DmaChannel, Phase};
use super::irq;
use super::rules::*;
use super::sched::{Scheduler, Source};
use super::timer::Timer;
use crate::bus::{AccessTiming, Bus, BusError, Port};

mod cpu_view;
mod dma_engine;

/// A word the trace should see (see `System::word_log`).
#[derive(Clone, Copy, Debug)]
pub(crate) enum Logged {
    /// Comm port `port` sent (`out`) or received a word over its link.
    Comm { port: u8, out: bool, value: u32 },
    /// DMA channel `channel` moved `value` from `src` to `dst`.
    Dma { channel: u8, src: u32, dst: u32, value: u32 },
    /// DMA channel `channel` started (`active`) or finished/stopped a transfer.
    DmaState { channel: u8, active: bool },
}

/// On-chip RAM: block 0 at 0x2FF800, block 1 at 0x2FFC00, 1K words each.
pub const RAM_BASE: u32 = 0x002F_F800;
pub const RAM_WORDS: usize = 2048;
/// The peripheral bus.
pub const PERIPH_BASE: u32 = 0x0010_0000;
pub const PERIPH_END: u32 = 0x0010_00FF;

/// Why a CPU access could not complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blocked {
    /// A read of an empty input FIFO (port n) that nothing will ever fill.
    InputEmpty(u8),
    /// A write to a full output FIFO (port n) that nothing will ever drain.
    OutputFull(u8),
    /// The wait reached the run's cycle limit.
    Limit,
}

pub struct System<B: Board> {
    pub board: B,
    ram: Box<[u32; RAM_WORDS]>,
    /// The board's plain external RAM, owned here ([`Board::take_plain_banks`]).
    plain: PlainMemory,
    /// Access timings of external pages (see [`System::access_timing`]).
    timing: TimingCache,
    mem_ctl: [u32; 2],
    analysis: [u32; 4],
    pub(crate) timers: [Timer; 2],
    pub(crate) ports: [CommPort; 6],
    links: [Option<Box<dyn CommLink>>; 6],
    pub(crate) dma: [DmaChannel; 6],
    sched: Scheduler,
    /// Current cycle (start of the CPU step in progress, or of the event being handled).
    pub(crate) now: u64,
    /// The cycle the CPU's present (or last) step started at ([`Bus::set_cycle`]).
    pub(crate) step_start: u64,
    pub(crate) deadline: u64,
    /// The run's cycle limit (a READY stall never waits past it).
    pub(crate) limit: u64,
    stall: u64,
    /// The CPU's DIE as of the last boundary.
    pub(crate) die: u32,
    /// IIF flag bits set by devices, for the chip to OR into IIF at the next boundary.
    pub(crate) iif_set: u32,
    /// IIOF0–3 levels (bit n = high) and NMI as last sampled, falling edges since the
    /// last interrupt update.
    pub(crate) pins: u8,
    pub(crate) nmi_pin: bool,
    pub(crate) edges: u8,
    pub(crate) nmi_edge: bool,
    /// Fast-forward probe: set by any access a skipped loop must not make.
    pub(crate) volatile: bool,
    pub(crate) blocked: Option<Blocked>,
    /// A CPU write to a full output FIFO (address, word) whose READY wait reached the end
    /// of the run: the bus cycle is still in progress (the CPU is held, the word is not
    /// lost); the chip completes it before the CPU runs again.
    pub(crate) held_write: Option<(u32, u32)>,
    /// CPU cycles lost to DMA accesses (DMA PRI 11, external), for the chip to charge.
    pub(crate) steal: u64,
    /// DMA accesses the board refused (the DMA went on with 0).
    pub dma_bus_errors: u64,
    /// Cycle of each IIOFn pin's last falling edge (as sampled).
    pub(crate) pin_fell: [u64; 4],
    /// Log pin changes for a trace (`observe`): (cycle, IIOF0–3 | NMI << 4) after each.
    pub(crate) log_pins: bool,
    /// The chip runs a logged slice (`observe`'s logged runs): a board device access
    /// that left a trace event ends the slice after its step, where the stepping loop
    /// would emit it.
    pub(crate) log_steps: bool,
    pub(crate) pin_log: [(u64, u8); PIN_LOG],
    pub(crate) pin_log_n: u8,
    /// Comm-port and DMA words moved while a trace listens (`log_pins`), in order, for the
    /// chip to emit; empty (never allocated) otherwise.
    pub(crate) word_log: Vec<(u64, Logged)>,
    /// Bit c: DMA channel c was active at the last look (kept while a trace listens).
    pub(crate) dma_active: u8,
    /// The 4K-word page of plain memory the last fetches came from (`addr >> 12`, or
    /// `u32::MAX`) and its first word's store index: sequential fetches skip the lookup.
    fetch_page: u32,
    fetch_base: usize,
    /// The ROMEN pin: the boot-loader ROM ([`super::bootrom`]) answers 0x0–0xFFF.
    romen: bool,
    /// Watchpoints ([`super::debug`]).
    pub(crate) watch: super::debug::Watches,
}

/// Pin changes logged between two flushes (one CPU step or one event batch); more are
/// dropped from the trace (the levels stay right: the next entry carries all pins).
pub(crate) const PIN_LOG: usize = 16;

fn in_ram(addr: u32) -> bool {
    addr.wrapping_sub(RAM_BASE) < RAM_WORDS as u32
}

/// Pages of external access timings kept (direct-mapped by a hash of the page number:
/// the local and global banks' low pages must not share a slot).
const TIMING_PAGES: usize = 64;

#[inline(always)]
fn timing_slot(page: u32) -> usize {
    (page.wrapping_mul(0x9E37_79B9) >> 26) as usize
}

/// The answers of [`Bus::access_timing`] for external addresses, per 1K-word page and
/// access kind: they depend only on the board's RDY timing of the page (constant per
/// page, the `Bus` timing protocol) and the memory-interface control registers (a write
/// to them empties the cache). `epoch` ([`Bus::timing_epoch`]) names the answers of the
/// moment: a fresh value from [`EPOCHS`] at every clear, so that no two configurations
/// of any two systems share one.
#[derive(Clone)]
struct TimingCache {
    page: [u32; TIMING_PAGES],
    at: [[AccessTiming; 4]; TIMING_PAGES],
    /// The page's [`PlainMemory::page_base`]: nonzero where the fast data path
    /// ([`Bus::read_plain`]) may serve the page's words straight from the store.
    base: [u32; TIMING_PAGES],
    epoch: u64,
}

static EPOCHS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

impl Default for TimingCache {
    fn default() -> Self {
        let epoch = EPOCHS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        TimingCache {
            page: [u32::MAX; TIMING_PAGES],
            at: [[AccessTiming::zero_wait(Port::Rom); 4]; TIMING_PAGES],
            base: [0; TIMING_PAGES],
            epoch,
        }
    }
}

impl TimingCache {
    fn clear(&mut self) {
        self.page = [u32::MAX; TIMING_PAGES];
        self.epoch = EPOCHS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }
}

/// Port n's input (`Some((n, false))`) or output (`Some((n, true))`) FIFO register.
pub(crate) fn fifo_reg(addr: u32) -> Option<(u8, bool)> {
    let off = addr.wrapping_sub(PERIPH_BASE);
    if (0x40..0xA0).contains(&off) {
        match off & 0xF {
            1 => Some((((off - 0x40) / 16) as u8, false)),
            2 => Some((((off - 0x40) / 16) as u8, true)),
            _ => None,
        }
    } else {
        None
    }
}

impl<B: Board> System<B> {
    pub fn new(mut board: B) -> Self {
        let pins = board.iiof() & 0xF;
        let nmi_pin = board.nmi();
        let mut banks = board.take_plain_banks();
        // on-chip addresses never reach the board
        banks.retain(|b| b.base >= RAM_BASE + RAM_WORDS as u32 || (b.base as u64 + b.words.len() as u64) <= PERIPH_BASE as u64);
        System {
            board,
            ram: vec![0u32; RAM_WORDS].into_boxed_slice().try_into().unwrap_or_else(|_| unreachable!()),
            plain: PlainMemory::new(banks),
            timing: TimingCache::default(),
            mem_ctl: [0; 2],
            analysis: [0; 4],
            timers: Default::default(),
            ports: std::array::from_fn(|n| CommPort::new(n as u8)),
            links: Default::default(),
            dma: Default::default(),
            sched: Scheduler::new(),
            now: 0,
            step_start: 0,
            deadline: u64::MAX,
            limit: u64::MAX,
            stall: 0,
            die: 0,
            iif_set: 0,
            pins,
            nmi_pin,
            edges: 0,
            nmi_edge: false,
            volatile: false,
            blocked: None,
            held_write: None,
            steal: 0,
            dma_bus_errors: 0,
            pin_fell: [0; 4],
            log_pins: false,
            log_steps: false,
            pin_log: [(0, 0); PIN_LOG],
            pin_log_n: 0,
            word_log: Vec::new(),
            dma_active: 0,
            romen: false,
            fetch_page: u32::MAX,
            fetch_base: 0,
            watch: Default::default(),
        }
    }

    /// The ROMEN pin (a board strap): high maps the boot-loader ROM at 0x0–0xFFF
    /// (reads and fetches from [`super::bootrom::ROM`], writes ignored); low leaves the
    /// range to the board.
    pub fn set_romen(&mut self, high: bool) {
        if high != self.romen {
            self.timing.clear(); // fetches of 0x0–0xFFF change port
        }
        self.romen = high;
    }

    pub fn romen(&self) -> bool {
        self.romen
    }

    #[inline]
    fn in_rom(&self, addr: u32) -> bool {
        self.romen && addr < super::bootrom::ROM_END
    }

    /// Peripherals back to their reset state (RAM and the board are kept).
    pub fn reset_peripherals(&mut self) {
        self.mem_ctl = [0; 2];
        self.timing.clear();
        self.analysis = [0; 4];
        for t in &mut self.timers {
            t.reset();
        }
        for p in &mut self.ports {
            p.reset();
        }
        self.dma = Default::default();
        self.sched = Scheduler::new();
        self.die = 0;
        self.iif_set = 0;
        self.held_write = None;
        self.edges = 0;
        self.nmi_edge = false;
        self.blocked = None;
        self.steal = 0;
    }

    pub fn attach_link(&mut self, n: usize, link: Box<dyn CommLink>) {
        self.links[n] = Some(link);
        self.kick_port(n);
    }

    pub fn link(&self, n: usize) -> Option<&dyn CommLink> {
        self.links[n].as_deref()
    }

    pub fn link_mut(&mut self, n: usize) -> Option<&mut (dyn CommLink + 'static)> {
        self.links[n].as_deref_mut()
    }

    pub fn port(&self, n: usize) -> &CommPort {
        &self.ports[n]
    }

    pub fn dma_channel(&self, c: usize) -> &DmaChannel {
        &self.dma[c]
    }

    // ------------------------------------------------------------------ side-effect-free

    /// Read any address without side effects (internal RAM, peripheral registers, board).
    pub fn peek(&self, addr: u32) -> Option<u32> {
        if in_ram(addr) {
            return Some(self.ram[(addr - RAM_BASE) as usize]);
        }
        if let Some(w) = self.plain.peek(addr) {
            return Some(w);
        }
        if (PERIPH_BASE..=PERIPH_END).contains(&addr) {
            if let Some((n, false)) = fifo_reg(addr) {
                return Some(self.ports[n as usize].inp.front().copied().unwrap_or(0));
            }
            return Some(self.periph_value(addr));
        }
        if self.in_rom(addr) {
            return Some(super::bootrom::word(addr));
        }
        self.board.peek(addr)
    }

    /// Store without side effects: internal RAM or the board (program loading).
    pub fn poke(&mut self, addr: u32, value: u32) -> bool {
        if in_ram(addr) {
            self.ram[(addr - RAM_BASE) as usize] = value;
            return true;
        }
        if let Some(w) = self.plain.word(addr) {
            *w = value;
            return true;
        }
        if self.in_rom(addr) {
            return false;
        }
        self.board.poke(addr, value)
    }

    // ------------------------------------------------------------------ events

    /// The earliest pending event (devices, board, links).
    pub fn next_event_time(&self) -> Option<u64> {
        let mut t = self.sched.next_time();
        if let Some(b) = self.board.next_event() {
            t = t.min(b);
        }
        for l in self.links.iter().flatten() {
            if let Some(x) = l.next_event() {
                t = t.min(x);
            }
        }
        (t != u64::MAX).then_some(t)
    }

    /// The next event of a word transfer: a DMA engine's access, a comm port's word on its
    /// link, or a link's own (the far end frees room). Timers and the board are left out:
    /// they tick for ever, while transfers end.
    pub fn next_transfer_time(&self) -> Option<u64> {
        let first = Source::Dma(0).index();
        let mut t = (first..Source::COUNT).map(|i| self.sched.at_index(i)).min().unwrap_or(u64::MAX);
        for l in self.links.iter().flatten() {
            if let Some(x) = l.next_event() {
                t = t.min(x);
            }
        }
        (t != u64::MAX).then_some(t)
    }

    /// Handle every event at or before `until`, each at its own cycle; `now` ends at
    /// `until` (or at the last event's cycle, if later).
    /// Returns the next event after them ([`Self::next_event_time`] then).
    #[inline]
    pub fn run_events(&mut self, until: u64) -> Option<u64> {
        // Most boundaries have nothing due (the chip syncs several times per event): only
        // time moves, without the event loop's frame.
        let next = self.next_event_time();
        if next.is_none_or(|t| t > until) {
            if until > self.now {
                self.now = until;
            }
            return next;
        }
        self.run_due_events(until)
    }

    /// [`Self::run_events`] with an event due at or before `until`.
    #[inline(never)]
    fn run_due_events(&mut self, until: u64) -> Option<u64> {
        let mut last = u64::MAX;
        let mut same = 0u32;
        let next = loop {
            let Some(t) = self.next_event_time() else { break None };
            if t > until {
                break Some(t);
            }
            if t == last {
                same += 1;
                assert!(same < 100_000, "an event source keeps rescheduling itself at cycle {t}");
            } else {
                last = t;
                same = 0;
            }
            // Each event at its own cycle (the CPU's last access may be a few cycles
            // later: its pipeline runs ahead of the fetch boundary the chip syncs to).
            self.now = t;
            for i in 0..Source::COUNT {
                // the kept earliest past t: no slot left is due
                if self.sched.next_time() > t {
                    break;
                }
                if self.sched.at_index(i) <= t {
                    let s = Source::from_index(i);
                    self.sched.cancel(s);
                    self.fire(s);
                }
            }
            if self.board.next_event().is_some_and(|b| b <= t) {
                self.board.advance(self.now);
                self.sample_pins();
            }
            for n in 0..6 {
                let due = self.links[n].as_ref().and_then(|l| l.next_event()).is_some_and(|x| x <= t);
                if due {
                    let now = self.now;
                    if let Some(l) = self.links[n].as_deref_mut() {
                        l.advance(now);
                    }
                    self.kick_port(n);
                }
            }
        };
        if until > self.now {
            self.now = until;
        }
        next
    }

    fn fire(&mut self, s: Source) {
        let now = self.now;
        match s {
            Source::Timer(n) => {
                let n = n as usize;
                if self.timers[n].on_match(now) {
                    self.iif_set |= if n == 0 { irq::IIF_TINT0 } else { irq::IIF_TINT1 };
                }
                self.schedule_timer(n);
            }
            Source::Port(n) => {
                let n = n as usize;
                let link = self.links[n].as_deref_mut();
                let moved = self.ports[n].complete(link, now);
                if let (true, Some((out, value))) = (self.log_pins, moved) {
                    self.word_log.push((now, Logged::Comm { port: n as u8, out, value }));
                }
                self.kick_port(n);
                self.dma_kick_all();
            }
            Source::Dma(c) => {
                self.dma[c as usize].prim.busy = false;
                self.dma_step(c as usize, false);
            }
            Source::DmaAux(c) => {
                self.dma[c as usize].aux.busy = false;
                self.dma_step(c as usize, true);
            }
        }
    }

    fn schedule_timer(&mut self, n: usize) {
        match self.timers[n].next_match() {
            Some(t) => self.sched.set(Source::Timer(n as u8), t),
            None => self.sched.cancel(Source::Timer(n as u8)),
        }
    }

    fn kick_port(&mut self, n: usize) {
        let now = self.now;
        let link = self.links[n].as_deref_mut();
        if let Some(t) = self.ports[n].kick(link, now) {
            self.sched.set(Source::Port(n as u8), t);
        }
    }

    /// Sample the board's pins after it may have changed them; record falling edges.
    pub(crate) fn sample_pins(&mut self) -> bool {
        let p = self.board.iiof() & 0xF;
        let nmi = self.board.nmi();
        let changed = p != self.pins || nmi != self.nmi_pin;
        let fell = self.pins & !p;
        self.edges |= fell;
        if fell != 0 {
            for n in 0..4 {
                if fell >> n & 1 != 0 {
                    self.pin_fell[n] = self.now;
                }
            }
        }
        if changed && self.log_pins {
            let i = self.pin_log_n as usize;
            let e = (self.now, p | (nmi as u8) << 4);
            if i < PIN_LOG {
                self.pin_log[i] = e;
                self.pin_log_n += 1;
            } else {
                self.pin_log[PIN_LOG - 1] = e;
            }
        }
        if self.nmi_pin && !nmi {
            self.nmi_edge = true;
        }
        self.pins = p;
        self.nmi_pin = nmi;
        changed
    }

    /// The CPU's DIE changed (or may have): DMA channels waiting on sync re-check.
    pub(crate) fn set_die(&mut self, die: u32) {
        if die != self.die {
            self.die = die;
            // A DIE write ends the slice after its step; the DMA sees the new value from
            // that step's start (`set_cycle`), however the step was taken: the accesses
            // inside it leave `now` where their own timing put it (a general step's
            // fetch answer at its F slot, a replayed one nothing), which would make the
            // synchronised transfer's start depend on the run's mode (traced or not).
            self.now = self.step_start;
            self.dma_kick_all();
        }
    }

    /// End the current run slice after this step.
    fn touch(&mut self) {
        self.deadline = 0;
    }

    /// After a board device access: a read or write that (re)scheduled the board's own
    /// events (a read that resets a module, an AMELIA start-conversion) or moved an
    /// IIOF/NMI pin (a status read that releases IIOF1) makes the slice's deadline and
    /// the CPU's pending requests stale, so the slice ends after this step. An access
    /// that changed neither (a DM data word, a DSPLINK control write the module ignores)
    /// leaves the chip's next decisions as they are: the slice goes on, exactly as if it
    /// had ended and been resumed (`next_event` unchanged means the scheduler's answer
    /// and the deadline are unchanged; unchanged pins mean unchanged IIF and requests).
    #[inline]
    fn after_device_access(&mut self, event_before: Option<u64>) {
        let pins = self.sample_pins();
        if pins || self.board.next_event() != event_before || (self.log_steps && self.board.trace_pending()) {
            self.touch();
        }
    }

    /// READY stall: run events until `ok`, charging the wait; false if it never comes.
    /// An input-FIFO read goes on waiting past the run's limit while a word may still
    /// reach the port ([`Self::input_may_come`]): it cannot end without a word (the CPU
    /// would take a 0), and the word is at most one link transfer away.
    fn wait_until(&mut self, ok: impl Fn(&Self) -> bool, why: Blocked) -> bool {
        let t0 = self.now;
        while !ok(self) {
            let past_limit = matches!(why, Blocked::InputEmpty(n) if self.input_may_come(n as usize));
            match self.next_event_time() {
                Some(t) if t <= self.limit || past_limit => {
                    self.run_events(t);
                }
                Some(_) => {
                    self.blocked = Some(Blocked::Limit);
                    self.touch();
                    return false;
                }
                None => {
                    self.blocked = Some(why);
                    self.touch();
                    return false;
                }
            }
        }
        self.stall += self.now - t0;
        self.volatile = true;
        true
    }

    /// Can a word still arrive in port `n`'s input FIFO by itself: a transfer of the port
    /// under way, or its far end has something scheduled.
    fn input_may_come(&self, n: usize) -> bool {
        self.sched.at_index(Source::Port(n as u8).index()) != u64::MAX
            || self.links[n].as_ref().and_then(|l| l.next_event()).is_some()
    }

    // ------------------------------------------------------------------ peripherals

    fn periph_value(&self, addr: u32) -> u32 {
        let off = addr - PERIPH_BASE;
        let now = self.now;
        match off {
            0x00 => self.mem_ctl[0],
            0x04 => self.mem_ctl[1],
            0x10..=0x13 => self.analysis[(off - 0x10) as usize],
            0x20..=0x2F => self.timers[0].read(off - 0x20, now),
            0x30..=0x3F => self.timers[1].read(off - 0x30, now),
            0x40..=0x9F => {
                let p = &self.ports[((off - 0x40) / 16) as usize];
                match off & 0xF {
                    0 => p.control(),
                    1 => p.inp.front().copied().unwrap_or(0),
                    _ => 0,
                }
            }
            0xA0..=0xFF => {
                let ch = &self.dma[((off - 0xA0) / 16) as usize];
                match (off & 0xF) as usize {
                    0 => ch.control(),
                    r @ 1..=8 => ch.regs[r],
                    _ => 0,
                }
            }
            _ => 0,
        }
    }

    /// A read with side effects (an input FIFO pops). The caller made sure a FIFO read
    /// has a word.
    fn periph_read(&mut self, addr: u32) -> u32 {
        if let Some((n, false)) = fifo_reg(addr) {
            let v = self.ports[n as usize].inp.pop_front().unwrap_or(0);
            self.kick_port(n as usize);
            self.dma_kick_all();
            return v;
        }
        self.periph_value(addr)
    }

    /// A write (the caller made sure an output FIFO has room).
    /// Finish a held FIFO write if its port has room now (true if none is left held).
    pub(crate) fn retry_held_write(&mut self) -> bool {
        let Some((addr, v)) = self.held_write else { return true };
        match fifo_reg(addr) {
            Some((n, true)) if self.ports[n as usize].out_full() => false,
            _ => {
                self.held_write = None;
                self.periph_write(addr, v);
                self.volatile = true;
                self.touch();
                true
            }
        }
    }

    fn periph_write(&mut self, addr: u32, v: u32) {
        let off = addr - PERIPH_BASE;
        let now = self.now;
        match off {
            0x00 | 0x04 => {
                self.mem_ctl[(off / 4) as usize] = v;
                self.timing.clear();
            }
            0x10..=0x13 => self.analysis[(off - 0x10) as usize] = v,
            0x20..=0x2F => {
                self.timers[0].write(off - 0x20, v, now);
                self.schedule_timer(0);
            }
            0x30..=0x3F => {
                self.timers[1].write(off - 0x30, v, now);
                self.schedule_timer(1);
            }
            0x40..=0x9F => {
                let n = ((off - 0x40) / 16) as usize;
                match off & 0xF {
                    0 => self.ports[n].write_control(v),
                    2 if !self.ports[n].out_full() => self.ports[n].out.push_back(v),
                    _ => {}
                }
                self.kick_port(n);
                self.dma_kick_all();
            }
            0xA0..=0xFF => {
                let c = ((off - 0xA0) / 16) as usize;
                match (off & 0xF) as usize {
                    0 => self.dma_control_write(c, v),
                    r @ 1..=8 => self.dma[c].regs[r] = v,
                    _ => {}
                }
                self.dma_step(c, false);
                self.dma_step(c, true);
            }
            _ => {}
        }
    }
}
