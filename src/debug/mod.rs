//! `c40emu debug`: a DB40-style source debugger on the emulated lab (report Figure 4.6:
//! TI's DB40 on the lab's C40).
//!
//! The run is the lab's own ([`crate::lab::Prepared::run_supervised`]): the same board,
//! bench and NetAPI host program as `c40emu run`. The debugger is the lab's
//! [`Supervisor`]: it runs each of the lab's emulation slices itself, stopping inside it
//! at breakpoints, watchpoints, interrupt entries, ISR overruns, after steps or on Ctrl-C,
//! and reads commands there; the host program waits meanwhile. Every slice still ends
//! where it ends without the debugger, and a stop is only one more slice boundary for the
//! chip (which never changes results), so a session that stops, steps and continues gives
//! the `.dat` files and cycle counts of `c40emu run` byte for byte — unless a command
//! changes registers or memory.
//!
//! Time is the pipeline model's: `CLK` (`?clk`, `clk = 0`, `runb`) is the difference of
//! the chip's master counter (`C40::cycles`, the cycle the last step's E stage ended, H1
//! cycles) between two stops, so between two stops at the same instruction it is the
//! number of H1 cycles the model spent from one to the other. `?clk` also gives the
//! emulated time, the cycles since the last interrupt entry and, inside an ISR, its
//! latency so far and its headroom against the sample period (the budget report's
//! definitions, `chip::observe`).
//!
//! Modules: [`command`] (the command line), [`expr`] (expressions), [`symbols`]
//! (symbols, C lines, sources), [`show`] (formats, disassembly, registers), `session`
//! (the stops, the watch window and the command loop).

pub mod command;
pub mod expr;
mod session;
pub mod show;
pub mod symbols;

pub use session::{Debugger, Lines, Options};
