//! [`Sink`], the [`Trace`] emitter interface with its zero-cost [`NoTrace`], the fan-out
//! [`Tracer`] and its [`Filter`]s.
//!
//! # Design: how an emitter stays free when nobody listens
//! Emitters (CPU, chip peripherals, board devices) are generic over `T: Trace` and emit
//! through [`Trace::emit_with`], which takes a closure building the event:
//!
//! ```
//! use c40_traces::{Trace, Event, Instr};
//! fn retire<T: Trace>(t: &mut T, cycle: u64, pc: u32, word: u32) {
//!     t.emit_with(|| Event::Instr(Instr { cycle, pc, word, cycles: 1, ..Default::default() }));
//! }
//! ```
//!
//! - With `T = NoTrace` (`ENABLED = false`), `emit_with` is `if false && .. {}`: the
//!   closure, the event construction and any bookkeeping done only to fill it vanish at
//!   compile time. The CPU's fast loop should be monomorphised with `NoTrace` when the
//!   user asked for no trace (the `disabled` bench and `tests/traces/zero_cost.rs` show it costs
//!   nothing measurable).
//! - With `T = Tracer` the cost when it has no sinks is one predictable branch on a
//!   `bool` (`Tracer::on`), so a single monomorphisation can also be used and tracing
//!   switched on and off at run time.
//! - Extra work only a trace needs (e.g. collecting the registers an instruction
//!   changed) goes under `if T::ENABLED && t.on() { .. }` ([`Trace::active`]).
//!
//! Sinks never return errors per event: a sink keeps its first I/O error and returns it
//! from [`Sink::finish`] (and stops writing after it).

use crate::event::{Cycle, Event, Instr, Kind, KindMask};
use std::io;
use std::ops::Range;

/// A consumer of events.
pub trait Sink {
    /// Consume one event. Must not fail; I/O errors are kept for `finish`.
    fn event(&mut self, e: &Event);
    /// Flush and close; returns the first error seen. Called once at the end of a run
    /// (a second call is harmless).
    fn finish(&mut self) -> io::Result<()>;
    /// False when the sink never reads [`Instr::regs`](crate::Instr): a tracer whose sinks
    /// all say so lets the emitter leave the registers out of its instruction events (and
    /// skip comparing them every step). Asked when the sink is added.
    fn wants_registers(&self) -> bool {
        true
    }
    /// True when the sink reads of a run no more than the cycle-budget collector does:
    /// [`Instr`](crate::Instr)'s cycle, PC, word, cycles, stall, cause and rule (no
    /// registers), [`IrqTaken`](crate::IrqTaken), [`Reti`](crate::Reti) and the board's
    /// events, in their order, and nothing else of a step (no DSP-link or bus access).
    /// A tracer whose sinks all say so lets the chip keep its fast execute loop and
    /// hand it the instruction events at the end of each run slice. Asked when the
    /// sink is added.
    fn instr_fields_only(&self) -> bool {
        false
    }
    /// Consecutive instruction events, as [`Sink::event`] on each in order: a sink that
    /// takes a run slice's instructions at once (the chip's logged run) overrides it to
    /// pay its per-event dispatch once per slice.
    fn instrs(&mut self, is: &[Instr]) {
        for i in is {
            self.event(&Event::Instr(*i));
        }
    }
}

impl<S: Sink + ?Sized> Sink for &mut S {
    #[inline]
    fn event(&mut self, e: &Event) {
        (**self).event(e)
    }
    fn finish(&mut self) -> io::Result<()> {
        (**self).finish()
    }
    fn wants_registers(&self) -> bool {
        (**self).wants_registers()
    }
    fn instr_fields_only(&self) -> bool {
        (**self).instr_fields_only()
    }
    fn instrs(&mut self, is: &[Instr]) {
        (**self).instrs(is)
    }
}

impl<S: Sink + ?Sized> Sink for Box<S> {
    #[inline]
    fn event(&mut self, e: &Event) {
        (**self).event(e)
    }
    fn finish(&mut self) -> io::Result<()> {
        (**self).finish()
    }
    fn wants_registers(&self) -> bool {
        (**self).wants_registers()
    }
    fn instr_fields_only(&self) -> bool {
        (**self).instr_fields_only()
    }
    fn instrs(&mut self, is: &[Instr]) {
        (**self).instrs(is)
    }
}

/// A sink shared with its owner: the tracer feeds it, the owner reads it after the run
/// (e.g. a `BudgetCollector` on a tracer owned by the chip).
#[derive(Debug, Default)]
pub struct Shared<S>(pub std::rc::Rc<std::cell::RefCell<S>>);

impl<S> Shared<S> {
    pub fn new(s: S) -> Self {
        Shared(std::rc::Rc::new(std::cell::RefCell::new(s)))
    }
}

impl<S> Clone for Shared<S> {
    fn clone(&self) -> Self {
        Shared(self.0.clone())
    }
}

impl<S: Sink> Sink for Shared<S> {
    #[inline]
    fn event(&mut self, e: &Event) {
        self.0.borrow_mut().event(e)
    }
    fn finish(&mut self) -> io::Result<()> {
        self.0.borrow_mut().finish()
    }
    fn wants_registers(&self) -> bool {
        self.0.borrow().wants_registers()
    }
    fn instr_fields_only(&self) -> bool {
        self.0.borrow().instr_fields_only()
    }
    /// (One borrow for the whole run of instructions.)
    fn instrs(&mut self, is: &[Instr]) {
        self.0.borrow_mut().instrs(is)
    }
}

/// A sink that counts events and drops them (tests, benchmarks).
#[derive(Clone, Debug, Default)]
pub struct CountSink {
    pub events: u64,
    pub last_cycle: Cycle,
    pub finished: bool,
}

impl Sink for CountSink {
    #[inline]
    fn event(&mut self, e: &Event) {
        self.events += 1;
        self.last_cycle = e.cycle();
    }
    fn finish(&mut self) -> io::Result<()> {
        self.finished = true;
        Ok(())
    }
}

/// A sink that keeps every event in memory (tests only: unbounded).
#[derive(Clone, Debug, Default)]
pub struct VecSink(pub Vec<Event>);

impl Sink for VecSink {
    fn event(&mut self, e: &Event) {
        self.0.push(*e);
    }
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// What an emitter is generic over. See the module docs.
pub trait Trace {
    /// False only for [`NoTrace`]: lets the compiler delete every emission site.
    const ENABLED: bool;
    /// Run-time switch: true when at least one sink listens.
    fn on(&self) -> bool;
    /// Deliver an event.
    fn emit(&mut self, e: &Event);

    /// True when events would go somewhere (compile-time false for `NoTrace`).
    #[inline(always)]
    fn active(&self) -> bool {
        Self::ENABLED && self.on()
    }

    /// Build and deliver an event only if someone listens.
    #[inline(always)]
    fn emit_with<F: FnOnce() -> Event>(&mut self, f: F) {
        if Self::ENABLED && self.on() {
            let e = f();
            self.emit(&e);
        }
    }
}

/// The tracer that is never on: monomorphise emitters with it for untraced runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoTrace;

impl Trace for NoTrace {
    const ENABLED: bool = false;
    #[inline(always)]
    fn on(&self) -> bool {
        false
    }
    #[inline(always)]
    fn emit(&mut self, _: &Event) {}
}

impl<T: Trace + ?Sized> Trace for &mut T {
    const ENABLED: bool = T::ENABLED;
    #[inline(always)]
    fn on(&self) -> bool {
        (**self).on()
    }
    #[inline(always)]
    fn emit(&mut self, e: &Event) {
        (**self).emit(e)
    }
}

/// Which events a sink receives. All conditions must hold; the default passes everything.
///
/// - `kinds`: event kinds.
/// - `cycles`: a half-open cycle window.
/// - `addrs`: address ranges (half-open, word addresses; symbols are resolved to ranges by
///   the caller). Applies to events that carry an address ([`Event::addrs`]: instruction
///   PC, bus/DSPLINK address, DMA source or destination, ISR entry, RETI address); events
///   without an address pass this condition.
/// - `isrs`: ISR invocations by index (0 = the first interrupt taken). When set, only
///   events inside those invocations pass (from the `IrqTaken` to its `Reti`, both
///   included; nested interrupts count as part of the outer invocation and also get their
///   own index). The invocation count is kept per filter from every event, filtered or not.
#[derive(Clone, Debug)]
pub struct Filter {
    pub kinds: KindMask,
    pub cycles: Option<Range<Cycle>>,
    pub addrs: Vec<Range<u32>>,
    pub isrs: Option<Range<u64>>,
}

impl Default for Filter {
    fn default() -> Self {
        Filter::all()
    }
}

impl Filter {
    /// Everything passes.
    pub fn all() -> Filter {
        Filter {
            kinds: KindMask::ALL,
            cycles: None,
            addrs: Vec::new(),
            isrs: None,
        }
    }
    pub fn kinds(mut self, k: KindMask) -> Filter {
        self.kinds = k;
        self
    }
    pub fn only(self, k: &[Kind]) -> Filter {
        self.kinds(KindMask::of(k))
    }
    pub fn cycles(mut self, r: Range<Cycle>) -> Filter {
        self.cycles = Some(r);
        self
    }
    pub fn addr_range(mut self, r: Range<u32>) -> Filter {
        self.addrs.push(r);
        self
    }
    pub fn addr_ranges(mut self, r: impl IntoIterator<Item = Range<u32>>) -> Filter {
        self.addrs.extend(r);
        self
    }
    /// The first `n` ISR invocations only.
    pub fn first_isrs(mut self, n: u64) -> Filter {
        self.isrs = Some(0..n);
        self
    }
    pub fn isr_range(mut self, r: Range<u64>) -> Filter {
        self.isrs = Some(r);
        self
    }

    /// True if the filter passes everything (the tracer then skips it).
    pub fn is_all(&self) -> bool {
        self.kinds == KindMask::ALL
            && self.cycles.is_none()
            && self.addrs.is_empty()
            && self.isrs.is_none()
    }

    #[inline]
    fn static_pass(&self, e: &Event) -> bool {
        if !self.kinds.contains(e.kind()) {
            return false;
        }
        if let Some(w) = &self.cycles {
            if !w.contains(&e.cycle()) {
                return false;
            }
        }
        if !self.addrs.is_empty() {
            if let Some((a, b)) = e.addrs() {
                if !self.addrs.iter().any(|r| r.contains(&a) || r.contains(&b)) {
                    return false;
                }
            }
        }
        true
    }
}

/// Per-filter ISR bookkeeping for the `isrs` condition.
#[derive(Clone, Debug, Default)]
struct IsrState {
    /// Invocations started so far.
    taken: u64,
    /// Index of the outermost open invocation and the nesting depth.
    outer: u64,
    depth: u32,
}

struct Entry<'a> {
    filter: Filter,
    all: bool,
    isr: IsrState,
    sink: Box<dyn Sink + 'a>,
}

/// Fans events out to zero or more sinks, each behind its own filter.
///
/// `'a` lets a sink be borrowed (`&mut BudgetCollector`) so the caller reads it after the
/// run; owned sinks make a `Tracer<'static>`.
#[derive(Default)]
pub struct Tracer<'a> {
    entries: Vec<Entry<'a>>,
    on: bool,
    /// Some sink reads `Instr::regs` ([`Sink::wants_registers`]).
    regs: bool,
    /// Some sink reads more than the instruction fields ([`Sink::instr_fields_only`]).
    more: bool,
    events: u64,
}

impl<'a> Tracer<'a> {
    /// No sinks: `on()` is false and emission sites skip event construction.
    pub fn new() -> Self {
        Tracer {
            entries: Vec::new(),
            on: false,
            regs: false,
            more: false,
            events: 0,
        }
    }

    /// Add a sink that receives every event.
    pub fn add(&mut self, sink: impl Sink + 'a) -> &mut Self {
        self.add_filtered(sink, Filter::all())
    }

    /// Add a sink behind a filter.
    pub fn add_filtered(&mut self, sink: impl Sink + 'a, filter: Filter) -> &mut Self {
        let all = filter.is_all();
        self.regs |= sink.wants_registers();
        self.more |= !sink.instr_fields_only();
        self.entries.push(Entry {
            filter,
            all,
            isr: IsrState::default(),
            sink: Box::new(sink),
        });
        self.on = true;
        self
    }

    /// Builder form of [`add`](Self::add).
    pub fn with(mut self, sink: impl Sink + 'a) -> Self {
        self.add(sink);
        self
    }

    /// Builder form of [`add_filtered`](Self::add_filtered).
    pub fn with_filtered(mut self, sink: impl Sink + 'a, filter: Filter) -> Self {
        self.add_filtered(sink, filter);
        self
    }

    pub fn sinks(&self) -> usize {
        self.entries.len()
    }

    /// Whether an emitter must fill `Instr::regs`: some sink reads them.
    pub fn wants_registers(&self) -> bool {
        self.regs
    }

    /// Whether every sink reads no more than the instruction fields
    /// ([`Sink::instr_fields_only`]; true without sinks).
    pub fn instr_fields_only(&self) -> bool {
        !self.more
    }

    /// Events delivered to `emit` so far (before filtering).
    pub fn events(&self) -> u64 {
        self.events
    }

    /// Deliver consecutive instruction events, as [`Trace::emit`] on each in order. A lone
    /// sink that takes every event gets them at once ([`Sink::instrs`]); with several
    /// sinks or a filter each event goes through [`Trace::emit`], so that every sink
    /// still sees the events interleaved as they were emitted.
    pub fn emit_instrs(&mut self, is: &[Instr]) {
        if let [en] = &mut self.entries[..] {
            if en.all {
                self.events += is.len() as u64;
                en.sink.instrs(is);
                return;
            }
        }
        for i in is {
            self.emit(&Event::Instr(*i));
        }
    }

    /// Finish every sink (all are finished even if one fails); returns the first error.
    pub fn finish(&mut self) -> io::Result<()> {
        let mut first = Ok(());
        for en in &mut self.entries {
            let r = en.sink.finish();
            if first.is_ok() {
                first = r;
            }
        }
        first
    }
}

impl Trace for Tracer<'_> {
    const ENABLED: bool = true;
    #[inline(always)]
    fn on(&self) -> bool {
        self.on
    }
    fn emit(&mut self, e: &Event) {
        self.events += 1;
        for en in &mut self.entries {
            if en.all {
                en.sink.event(e);
                continue;
            }
            let pass_isr = match &en.filter.isrs {
                None => true,
                Some(r) => {
                    let st = &mut en.isr;
                    match e {
                        Event::IrqTaken(_) => {
                            if st.depth == 0 {
                                st.outer = st.taken;
                            }
                            st.taken += 1;
                            st.depth += 1;
                            r.contains(&st.outer)
                        }
                        Event::Reti(_) => {
                            let inside = st.depth > 0 && r.contains(&st.outer);
                            st.depth = st.depth.saturating_sub(1);
                            inside
                        }
                        _ => st.depth > 0 && r.contains(&st.outer),
                    }
                }
            };
            if pass_isr && en.filter.static_pass(e) {
                en.sink.event(e);
            }
        }
    }
}

/// A tracer is itself a sink (trees of tracers, or a tracer inside another).
impl Sink for Tracer<'_> {
    fn event(&mut self, e: &Event) {
        self.emit(e)
    }
    fn finish(&mut self) -> io::Result<()> {
        Tracer::finish(self)
    }
    fn instrs(&mut self, is: &[Instr]) {
        self.emit_instrs(is)
    }
}

/// Keeps the first I/O error of a writer-backed sink.
#[derive(Debug, Default)]
pub(crate) struct Sticky(Option<io::Error>);

impl Sticky {
    #[inline]
    pub(crate) fn ok(&self) -> bool {
        self.0.is_none()
    }
    #[inline]
    pub(crate) fn keep(&mut self, r: io::Result<()>) {
        if let Err(e) = r {
            if self.0.is_none() {
                self.0 = Some(e);
            }
        }
    }
    pub(crate) fn take(&mut self) -> io::Result<()> {
        match self.0.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::event::*;

    fn instr(cycle: u64, pc: u32) -> Event {
        Event::Instr(Instr {
            cycle,
            pc,
            cycles: 1,
            ..Default::default()
        })
    }

    #[test]
    fn notrace_never_builds() {
        let mut t = NoTrace;
        t.emit_with(|| panic!("built an event with no listener"));
        assert!(!t.active());
        let mut t = Tracer::new();
        t.emit_with(|| panic!("built an event with no sink"));
        assert_eq!(t.events(), 0);
    }

    #[test]
    fn filters() {
        let mut all = VecSink::default();
        let mut cyc = VecSink::default();
        let mut addr = VecSink::default();
        let mut isr1 = VecSink::default();
        let mut kinds = VecSink::default();
        {
            let mut t = Tracer::new()
                .with(&mut all)
                .with_filtered(&mut cyc, Filter::all().cycles(2..4))
                .with_filtered(&mut addr, Filter::all().addr_range(0x100..0x110))
                .with_filtered(&mut isr1, Filter::all().isr_range(1..2))
                .with_filtered(&mut kinds, Filter::all().kinds(KindMask::INTERRUPTS));
            let taken = |c| {
                Event::IrqTaken(IrqTaken {
                    cycle: c,
                    vector: 4,
                    isr_pc: 0x100,
                    ..Default::default()
                })
            };
            let reti = |c| {
                Event::Reti(Reti {
                    cycle: c,
                    pc: 0x105,
                    return_pc: 0x10,
                })
            };
            let evs = [
                instr(0, 0x10),
                taken(1),
                instr(2, 0x100),
                reti(3),
                instr(4, 0x11),
                taken(5),
                instr(6, 0x100),
                Event::DmLost(DmLost { cycle: 7, k: 1 }),
                reti(8),
                instr(9, 0x12),
            ];
            for e in &evs {
                t.emit(e);
            }
            t.finish().unwrap();
        }
        assert_eq!(all.0.len(), 10);
        assert_eq!(
            cyc.0.iter().map(|e| e.cycle()).collect::<Vec<_>>(),
            vec![2, 3]
        );
        assert_eq!(
            addr.0.iter().map(|e| e.cycle()).collect::<Vec<_>>(),
            vec![1, 2, 3, 5, 6, 7, 8]
        );
        assert_eq!(
            isr1.0.iter().map(|e| e.cycle()).collect::<Vec<_>>(),
            vec![5, 6, 7, 8]
        );
        assert_eq!(
            kinds.0.iter().map(|e| e.cycle()).collect::<Vec<_>>(),
            vec![1, 3, 5, 8]
        );
    }

    /// Logs what it was handed: `instrs` runs as (name, 1000 + length), then each event
    /// as (name, cycle).
    struct Logs(&'static str, std::rc::Rc<std::cell::RefCell<Vec<(&'static str, u64)>>>);

    impl Sink for Logs {
        fn event(&mut self, e: &Event) {
            self.1.borrow_mut().push((self.0, e.cycle()));
        }
        fn finish(&mut self) -> io::Result<()> {
            Ok(())
        }
        fn instrs(&mut self, is: &[Instr]) {
            self.1.borrow_mut().push((self.0, 1000 + is.len() as u64));
            for i in is {
                self.event(&Event::Instr(*i));
            }
        }
    }

    #[test]
    fn emit_instrs_hands_a_lone_sink_the_run_and_interleaves_several() {
        let is: Vec<Instr> = [5, 6].iter().map(|&c| Instr { cycle: c, cycles: 1, ..Default::default() }).collect();
        let log = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
        let mut t = Tracer::new().with(Logs("a", log.clone()));
        t.emit_instrs(&is);
        assert_eq!(t.events(), 2);
        assert_eq!(*log.borrow(), vec![("a", 1002), ("a", 5), ("a", 6)]);
        // Two sinks: event by event, each to both in turn.
        log.borrow_mut().clear();
        let mut t = Tracer::new().with(Logs("a", log.clone())).with(Logs("b", log.clone()));
        t.emit_instrs(&is);
        assert_eq!(t.events(), 2);
        assert_eq!(*log.borrow(), vec![("a", 5), ("b", 5), ("a", 6), ("b", 6)]);
        // A filtered sink: through the filter, one event at a time.
        log.borrow_mut().clear();
        let mut t = Tracer::new().with_filtered(Logs("a", log.clone()), Filter::all().cycles(6..7));
        t.emit_instrs(&is);
        assert_eq!(*log.borrow(), vec![("a", 6)]);
    }
}
