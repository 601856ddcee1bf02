//! The trace crate's integration tests, one test binary: the cycle budget, the sinks, and
//! the disabled path's zero cost. (`bounded_memory` stays a binary of its own: it installs a
//! counting `#[global_allocator]`, which would apply to every test of a shared binary.)
//! Run one module with e.g. `cargo test --release -p c40-traces --test traces sinks::`.
mod common;

mod budget;
mod sinks;
mod zero_cost;
