//! The cross-crate integration tests (emulator + peripherals + loader + isr-kernel + traces),
//! as one test binary (`cargo test --release -p c40-tests --test cross_crate`): each module
//! used to be a test binary of its own and its tests keep their names under it. None sets
//! process-wide state; the one temporary directory (board_pipeline) is per test.

mod board_pipeline;
mod chip_send_msg;
mod objdump_snapshot;
mod trace_cross_check;

/// The linker command file of both seed-shaped test programs (board_pipeline, chip_send_msg):
/// the seed's memory map (on-chip RAM blocks, the TIM-40's local and global SRAM).
pub const SEED_MAP_CMD: &str = r"
-x
-c
-o TEST.OUT
-e c_int00
MEMORY
{
    IRAM0: origin = 002FF800h    length = 0400h
    IRAM1: origin = 002FFC00h    length = 0400h
    ERAM0: origin = 00300000h    length = 10000h
    PEROM: origin = 40000000h    length = 8000h
    ERAM2: origin = 80000000h    length = 8000h
}
SECTIONS
{
    .text      : { } > ERAM2
    .data      : { } > ERAM0
    .vector align=512 : { } > IRAM1
    .cinit     : { } > IRAM1
    .bss       : { } > ERAM0
    .stack     : { } > IRAM0
}
";
