//! The simulated vibration bench, one test binary: the A/D conversion, the bench simulation,
//! input recordings, the SDOF and two-DOF structures, and bad input never panicking. Run one
//! module with e.g. `cargo test --release -p c40-peripherals --test bench sdof::`.
mod adc;
mod no_panic;
mod recording;
mod sdof;
mod sim;
mod two_dof;
