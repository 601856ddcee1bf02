//! The CPU integration tests, one test binary (build time is dominated by linking, so the
//! crate keeps a few binaries named after the job, each former test file a module):
//! instructions through the executor, parallel forms, interrupts, programs, random
//! programs. Run one module with e.g. `cargo test --release -p c40-emulator --test cpu int::`.
#[path = "../common/mod.rs"]
mod common;

mod float;
mod flow;
mod fuzz;
mod int;
mod interrupts;
mod logic;
mod mem;
mod parallel;
mod programs;
