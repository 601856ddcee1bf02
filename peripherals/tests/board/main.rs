//! The 1998 board around the emulated C40, one test binary: the board CPU, the Crystal DM,
//! DSPLINK, the LIA and replay. Run one module with e.g.
//! `cargo test --release -p c40-peripherals --test board dm::`.
mod board_common;

mod cpu;
mod dm;
mod dsplink;
mod lia;
mod replay;
