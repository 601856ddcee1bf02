//! The runtime library's integration tests in one binary: the boot loader, DIV_F40, integer
//! division, the libraries as libraries, prts40 (interrupt set-up, send_msg/chk_dma/out_msg)
//! and sqrt. `runtime_common` holds their shared assemble-link-run helper and
//! exact-arithmetic references.

mod runtime_common;

mod boot;
mod divf;
mod divi;
mod libs;
mod prsl;
mod sqrt;
