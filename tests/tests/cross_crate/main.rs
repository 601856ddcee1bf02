//! The cross-crate integration tests (emulator + peripherals + loader + isr-kernel + traces),
//! as one test binary (`cargo test --release -p c40-tests --test cross_crate`): each module
//! used to be a test binary of its own and its tests keep their names under it. None sets
//! process-wide state; the one temporary directory (board_pipeline) is per test.

mod board_pipeline;
mod chip_send_msg;
mod objdump_snapshot;
mod trace_cross_check;
