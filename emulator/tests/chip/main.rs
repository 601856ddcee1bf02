//! The chip integration tests (the C40 with its peripherals and a board), one test binary:
//! DMA, idle fast-forward, interrupts, wait states. Run one module with e.g.
//! `cargo test --release -p c40-emulator --test chip dma::`.
mod chip_common;

mod dma;
mod fast_forward;
mod interrupts;
mod waits;
