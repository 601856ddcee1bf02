//! The C compiler's integration tests in one binary: diagnostics, the differential integer
//! and float tests, interrupt functions, the seed's kernels, generated programs, and structs/unions.
//! `cc_common` is their shared compile-link-run helper.

mod cc_common;

mod diagnostics;
mod diff_float;
mod diff_int;
mod isr;
mod kernels;
mod proptests;
mod structs;
mod struct_debug;
