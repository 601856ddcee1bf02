//! Debugger stops on the chip (what `c40emu debug` sets): breakpoints, watchpoints on CPU
//! data accesses, a break on interrupt entry and a break on ISR overrun. Each one ends
//! [`C40::run_until`] with its own [`Stop`]; a run continued from there gives the same
//! cycles and state as a run that never stopped (stopping is one more slice boundary, and
//! slicing never changes results: see the `chip` module doc).
//!
//! Cost with none set: nothing per instruction. Breakpoints are the CPU's poisoned
//! decode-cache entries (`cpu::run`); the chip adds one test of [`DebugStops::any`] per run
//! slice. Watchpoints are one test of a flag on every CPU data access ([`System`]'s
//! `Bus::read`/`write`), false while no watchpoint is set. The interrupt break is a mask
//! test per interrupt entry.
//!
//! Exactness with the idle fast-forward: a probe pass that meets a breakpoint (or a
//! watched access) does not come back to its start unstopped, so the probe fails and no
//! pass is skipped — every pass of a loop with a breakpoint in it stops, on the cycle the
//! stepped run reaches it (test `chip_fast_forward::debug_stops`, against fast-forward
//! off). A breakpoint at the probe's own start address is not taken for the probe's end.
//!
//! Where a run stops:
//! - breakpoint: before the instruction at its address is fetched (not when the next step
//!   is an interrupt entry: the entry runs first, the breakpoint is met on the return);
//!   a run started at a breakpoint's address by [`C40::resume_here`] (and the run after a
//!   [`Stop::Break`]) executes it;
//! - watchpoint: after the instruction that made the access (it cannot be stopped half
//!   way); DMA accesses and instruction fetches are not watched;
//! - interrupt: after the entry, before the ISR's first instruction;
//! - overrun: at the first fetch slot at which the innermost open ISR's response (from its
//!   request, as the ISR statistics count it, `chip::observe`) has reached the threshold;
//!   once per invocation.

use super::system::System;
use super::{Board, Stop, C40};

/// Which CPU data accesses a watchpoint stops on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WatchKind {
    Read,
    Write,
    ReadWrite,
}

impl WatchKind {
    fn matches(self, write: bool) -> bool {
        match self {
            WatchKind::Read => !write,
            WatchKind::Write => write,
            WatchKind::ReadWrite => true,
        }
    }
}

/// A watched access that happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WatchHit {
    pub addr: u32,
    pub write: bool,
    /// The word read or written.
    pub value: u32,
    /// The cycle the accessing step started at.
    pub cycle: u64,
}

/// Watchpoints, held by the system (the bus sees the accesses).
#[derive(Clone, Debug, Default)]
pub(crate) struct Watches {
    /// Some watchpoint is set (the only thing the access path tests).
    pub(crate) on: bool,
    points: Vec<(u32, WatchKind)>,
    /// The first watched access since the last look.
    pub(crate) hit: Option<WatchHit>,
}

impl<B: Board> System<B> {
    /// A CPU data access while watchpoints are set: a watched one ends the run slice after
    /// this step (as a device access does).
    #[cold]
    #[inline(never)]
    pub(crate) fn watch_access(&mut self, addr: u32, write: bool, value: u32) {
        let w = &mut self.watch;
        if w.hit.is_none() && w.points.iter().any(|&(a, k)| a == addr && k.matches(write)) {
            w.hit = Some(WatchHit { addr, write, value, cycle: self.now });
            self.deadline = 0;
        }
    }
}

/// The innermost ISR invocation open on the chip.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpenIsr {
    pub vector: u8,
    /// Cycle its request arose (the statistics' "asserted").
    pub asserted: u64,
    /// Cycle its entry began (the acknowledge's fetch slot).
    pub entry: u64,
    /// Cycle its first instruction started, once it has.
    pub first: Option<u64>,
}

/// The chip's debugger stops (see the module doc).
#[derive(Clone, Debug, Default)]
pub(crate) struct DebugStops {
    /// Anything set: breakpoints, interrupt breaks, an overrun threshold (watchpoints are
    /// the system's own flag).
    pub(crate) any: bool,
    breaks: Vec<u32>,
    /// A run from this state (PC, cycles, instructions) executes the instruction at PC
    /// even if it has a breakpoint.
    resume: Option<(u32, u64, u64)>,
    /// Bit v: stop after the entry of vector v.
    pub(crate) vectors: u64,
    overrun: Option<u64>,
    /// The invocation whose overrun was reported (its asserted cycle).
    overrun_seen: Option<u64>,
    /// A stop found while handling a slice's end, returned once the slice is done.
    pub(crate) pending: Option<Stop>,
}

impl DebugStops {
    fn update(&mut self) {
        self.any = !self.breaks.is_empty() || self.vectors != 0 || self.overrun.is_some();
    }

    pub(crate) fn is_break(&self, pc: u32) -> bool {
        self.breaks.contains(&pc)
    }
}

impl<B: Board> C40<B> {
    /// Stop runs before the instruction at `addr` ([`Stop::Break`]).
    pub fn add_breakpoint(&mut self, addr: u32) {
        if !self.dbg.breaks.contains(&addr) {
            self.dbg.breaks.push(addr);
        }
        self.cpu.add_breakpoint(addr);
        self.dbg.update();
    }

    /// Remove a breakpoint; false if there was none at `addr`.
    pub fn remove_breakpoint(&mut self, addr: u32) -> bool {
        let had = self.dbg.breaks.contains(&addr);
        self.dbg.breaks.retain(|&a| a != addr);
        // (no fast-forward probe is open between runs: the CPU's entry is the user's alone)
        self.cpu.remove_breakpoint(addr);
        self.dbg.update();
        had
    }

    /// The breakpoints, in the order set.
    pub fn breakpoints(&self) -> &[u32] {
        &self.dbg.breaks
    }

    /// Stop runs after a CPU data access to `addr` of `kind` ([`Stop::Watch`]); replaces
    /// the kind of a watchpoint already at `addr`.
    pub fn add_watchpoint(&mut self, addr: u32, kind: WatchKind) {
        let w = &mut self.sys.watch;
        w.points.retain(|&(a, _)| a != addr);
        w.points.push((addr, kind));
        w.on = true;
    }

    /// Remove a watchpoint; false if there was none at `addr`.
    pub fn remove_watchpoint(&mut self, addr: u32) -> bool {
        let w = &mut self.sys.watch;
        let n = w.points.len();
        w.points.retain(|&(a, _)| a != addr);
        w.on = !w.points.is_empty();
        w.points.len() != n
    }

    pub fn watchpoints(&self) -> &[(u32, WatchKind)] {
        &self.sys.watch.points
    }

    /// Stop runs after the entry of interrupt `vector` (0–63; [`Stop::Interrupt`]).
    pub fn set_break_on_interrupt(&mut self, vector: u8, on: bool) {
        let bit = 1u64 << (vector & 63);
        if on {
            self.dbg.vectors |= bit;
        } else {
            self.dbg.vectors &= !bit;
        }
        self.dbg.update();
    }

    /// Vectors with an interrupt break (bit v = vector v).
    pub fn break_vectors(&self) -> u64 {
        self.dbg.vectors
    }

    /// Stop a run when an ISR's response reaches `cycles` ([`Stop::Overrun`]; `None`:
    /// never). Needs the ISR statistics ([`C40::observe_isrs`], on by default).
    pub fn set_break_on_overrun(&mut self, cycles: Option<u64>) {
        self.dbg.overrun = cycles.filter(|&c| c > 0);
        self.dbg.overrun_seen = None;
        self.dbg.update();
    }

    pub fn break_on_overrun(&self) -> Option<u64> {
        self.dbg.overrun
    }

    /// The next run executes the instruction at PC even if it has a breakpoint (a
    /// debugger continuing from where it stopped).
    pub fn resume_here(&mut self) {
        self.dbg.resume = Some((self.cpu.pc, self.cpu.cycles, self.cpu.instructions));
    }

    /// The innermost open ISR invocation, if any (needs the ISR statistics).
    pub fn open_isr(&self) -> Option<OpenIsr> {
        let (vector, asserted, first) = self.isr.top()?;
        Some(OpenIsr {
            vector,
            asserted,
            entry: self.isr.acked_at[vector as usize & 63],
            first: (first != u64::MAX).then_some(first),
        })
    }

    /// The last interrupt entry the chip saw: (vector, cycle the entry began).
    pub fn last_isr_entry(&self) -> Option<(u8, u64)> {
        (0..64u8)
            .filter(|&v| self.isr.stats[v as usize].taken > 0)
            .map(|v| (v, self.isr.acked_at[v as usize]))
            .max_by_key(|&(_, c)| c)
    }

    /// Before a slice (the next step starts at fetch slot `f`): a breakpoint at PC, or an
    /// overrun reached.
    pub(crate) fn debug_stop_before(&mut self, f: u64) -> Option<Stop> {
        if self.user_break_here() {
            self.resume_here();
            return Some(Stop::Break { pc: self.cpu.pc });
        }
        let limit = self.dbg.overrun?;
        let (vector, asserted, _) = self.isr.top()?;
        if self.dbg.overrun_seen != Some(asserted) && f >= asserted.saturating_add(limit) {
            self.dbg.overrun_seen = Some(asserted);
            return Some(Stop::Overrun { vector, asserted, pc: self.cpu.pc });
        }
        None
    }

    /// The deadline of a slice, lowered to the open ISR's overrun instant.
    pub(crate) fn debug_deadline(&self, deadline: u64) -> u64 {
        match (self.dbg.overrun, self.isr.top()) {
            (Some(limit), Some((_, asserted, _))) if self.dbg.overrun_seen != Some(asserted) => {
                deadline.min(asserted.saturating_add(limit))
            }
            _ => deadline,
        }
    }

    /// The next step fetches the instruction at PC, which has a breakpoint, and this is not
    /// the state a run was resumed from.
    pub(crate) fn user_break_here(&self) -> bool {
        let c = &self.cpu;
        self.dbg.is_break(c.pc)
            && self.dbg.resume != Some((c.pc, c.cycles, c.instructions))
            && !c.is_idle()
            && !c.holds_repeat()
            && c.acceptable_interrupt().is_none()
    }

    /// After a slice: a watched access or an interrupt break.
    pub(crate) fn debug_stop_after(&mut self) -> Option<Stop> {
        if let Some(h) = self.sys.watch.hit.take() {
            // an interrupt break of the same step (the entry's push was watched) stays
            // pending: the next run returns it before running
            return Some(Stop::Watch { hit: h, pc: self.cpu.pc });
        }
        self.dbg.pending.take()
    }
}
