//! The C4x floating-point format and arithmetic against independent references, one test
//! binary: exact big-rational properties, the earlier reference implementation, and the
//! binutils golden values. Run one module with e.g.
//! `cargo test --release -p c40-emulator --test float tsv::`.
mod props;
mod reference_impl;
mod tsv;
