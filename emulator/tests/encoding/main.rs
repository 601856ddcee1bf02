//! Instruction encoding and disassembly, one test binary: the binutils golden encodings,
//! encode/decode round trips, and the seed's Figure 4.6. Run one module with e.g.
//! `cargo test --release -p c40-emulator --test encoding golden::`.
mod figure_4_6;
mod golden;
mod roundtrip;
