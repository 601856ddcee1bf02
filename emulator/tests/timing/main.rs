//! The timing model's integration tests, one test binary: the CPU-side timing API, the
//! instruction cache, timing differences, the pipeline, loop replay, the rule table. Run one
//! module with e.g. `cargo test --release -p c40-emulator --test timing replay::`.
#[path = "../common/mod.rs"]
mod common;

mod api;
mod cache;
mod diff;
mod pipeline;
mod replay;
mod rules;
