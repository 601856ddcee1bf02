//! c40emu as a library, under the `c40emu` command line (`src/main.rs`, `src/cmd/`):
//!
//! - [`lab`]: one lab run as a value — a serde [`lab::RunDescription`] in, an
//!   [`lab::Outcome`] (the host program's arrays, the time axis, the figures) out, with no
//!   printing and no output files inside.
//! - [`sweep`]: grids of run descriptions (axes over any field), run in parallel, in grid
//!   order, shardable; the engine behind `c40emu sweep`.
//! - [`reproduce`]: the report's tables, figures and numbers as data (`reproduce/cases.toml`),
//!   rerun on the sweep engine and judged against the report; the engine behind
//!   `c40emu reproduce`.
//! - [`debug`]: the DB40-style debugger behind `c40emu debug` (the lab's run under a
//!   supervisor that stops, steps and reads commands).

pub mod lab;
pub mod reproduce;
pub mod sweep;
pub mod debug;
pub mod online;
