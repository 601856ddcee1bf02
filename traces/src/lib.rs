//! Event stream, trace sinks and the cycle-budget report.
//!
//! - [`event`]: the `Copy`, allocation-free event types every emitter produces, and their
//!   conventions (cycle units, ISR bracketing).
//! - [`tracer`]: the [`Sink`] trait, the [`Trace`] emitter interface with the zero-cost
//!   [`NoTrace`], the fan-out [`Tracer`] and its [`Filter`]s.
//! - [`sinks`]: text, JSON Lines, VCD and Chrome/Perfetto trace writers
//!   ([`sinks::open`] picks one by file extension).
//! - [`budget`]: the cycle-budget report (ISR latency/service statistics against the
//!   sample period, profile, pipeline rules, verdict) and the independent ISR cycle count.
//!
//! This crate depends on nothing in the workspace: addresses and words are `u32`, cycles
//! `u64` (H1 cycles, 40 ns at the seed's 50 MHz CLKIN).
//!
//! # Wired today
//! The chip (`c40_emulator::chip::observe`) owns an optional `ChipTrace` (a
//! `Tracer<'static>`; share a [`BudgetCollector`] with [`Shared`]). With one attached it
//! steps the CPU and emits [`Instr`] (registers changed; `stall` = bus wait states, cause
//! `WaitState`), [`IrqTaken`], [`Reti`], [`PinChange`] and (CPU data accesses in the range the
//! caller names) [`Dsplink`]; without one it keeps its fast path
//! and measures ISR cycles itself. `c40emu run/exec --trace/--trace-filter/--budget-report`
//! build it. Not emitted yet: [`BusAccess`], [`DmaWord`]/[`DmaState`], [`CommWord`],
//! [`DmSample`]/[`DmLost`], [`LiaWord`], [`IrqLatched`], pipeline rule ids.
//!
//! # Wiring plan (for the CPU, chip and board)
//! One [`Tracer`] per run, owned by the top-level run loop (the CLI builds it from
//! `--trace FILE...` with [`sinks::open`] and a borrowed [`BudgetCollector`] for
//! `--budget-report`). Every emitter is generic over `T: Trace` and reaches it as
//! `&mut T`; the run loop is monomorphised twice: with [`NoTrace`] when no trace and no
//! report was asked for, with `Tracer` otherwise.
//!
//! - **CPU** (`emulator/src/cpu`): after each executed instruction (each RPTS repetition
//!   too), `t.emit_with(|| Instr { cycle: start_cycle, pc, word, cycles, stall, cause, rule,
//!   regs }.into())`, where `start_cycle` is the master counter before the instruction
//!   and `cycles` all it was charged (so `cycle + cycles` is the next instruction's
//!   `cycle`). Fill `regs` only under `if t.active() { .. }`. On interrupt acceptance emit
//!   [`IrqTaken`] (`asserted` = the cycle the chip latched the request, from the
//!   interrupt block) **before** the ISR's first `Instr`; after the `Instr` of a RETIcond
//!   that returns (RETIcondD: after its third slot) emit [`Reti`] with `cycle` = the first
//!   cycle after it. Data accesses and fetches that leave the chip: [`BusAccess`] with the
//!   strobe and wait states (the memory-interface model knows both).
//! - **Chip** (`emulator/src/chip`): the interrupt block emits [`PinChange`] when it
//!   samples a new IIOFn/NMI level and [`IrqLatched`] when it sets an IIF/IF bit; DMA
//!   emits [`DmaState`] on start/stop and a [`DmaWord`] per word (plus its [`BusAccess`]es
//!   with `by: Initiator::Dma(ch)`); comm ports emit [`CommWord`] when a word enters the
//!   input FIFO's reader or the output FIFO.
//! - **Board** (`peripherals`): DSPLINK decoding emits [`Dsplink`] per access; the Crystal
//!   DM emits [`DmSample`] when conversion `k` completes and [`DmLost`] when it overwrites
//!   an unread sample; the LIA emits [`LiaWord`] per word crossing to/from the host. The
//!   board's own late/lost counters go to [`BudgetCollector::report`] as
//!   [`BoardCounters`].
//! - Devices scheduled ahead of the CPU (the DM's exact-integer sample times) stamp the
//!   cycle their event happens at; emit in nondecreasing cycle order where possible (the
//!   VCD sink clamps small disorder, nothing else depends on it).
//! - The pipeline engineer numbers the rule table (`u16`, 0 = [`NO_RULE`]) and passes
//!   `(id, name, confirmed)` to [`BudgetConfig::rules`]; the symbol table and line table
//!   from the COFF loader go to [`BudgetConfig::functions`]/[`BudgetConfig::lines`].
//! - A test of the wired CPU should run [`budget::IsrCounter`] beside the collector and
//!   assert [`budget::cross_check`] (the report's ISR cycles equal the cycles counted from
//!   the instruction events).
//!
//! # Example
//! ```
//! use c40_traces::*;
//! let mut budget = BudgetCollector::new(BudgetConfig::default(), PathRule::None);
//! let mut jsonl = Vec::new();
//! {
//!     let mut t = Tracer::new()
//!         .with(&mut budget)
//!         .with_filtered(JsonlSink::new(&mut jsonl), Filter::all().first_isrs(1));
//!     let taken = IrqTaken { cycle: 10, vector: 4, asserted: 8, return_pc: 0x41, isr_pc: 0x100 };
//!     t.emit(&taken.into());
//!     t.emit_with(|| Instr { cycle: 14, pc: 0x100, word: 0x7800_0000, cycles: 4, ..Default::default() }.into());
//!     t.emit(&Reti { cycle: 18, pc: 0x100, return_pc: 0x41 }.into());
//!     t.finish().unwrap();
//! }
//! let r = budget.report(None);
//! assert_eq!((r.latency.max, r.service.max, r.headroom_cycles), (6, 4, 6250 - 10));
//! assert!(!r.fail_over_budget());
//! assert_eq!(String::from_utf8(jsonl).unwrap().lines().count(), 3);
//! ```

pub mod budget;
pub mod event;
pub mod sinks;
pub mod tracer;

pub use budget::{BoardCounters, BudgetCollector, BudgetConfig, BudgetReport, Fact, PathRule, ReferenceComparison, ReferenceFigure, RuleInfo};
pub use event::*;
pub use sinks::{JsonlSink, PerfettoSink, TextSink, VcdSink};
pub use tracer::{CountSink, Filter, NoTrace, Shared, Sink, Trace, Tracer, VecSink};
