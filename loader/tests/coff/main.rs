//! The TI COFF reader and writer in one binary: malformed files, prog1 against the
//! binutils golden data, and write/read round trips. The reader's allocation-bounded fuzz
//! loop is the separate `robustness` binary (it installs a counting global allocator).

mod malformed;
mod prog1;
mod roundtrip;
