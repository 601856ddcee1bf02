//! The host side in one binary: the NetAPI mirror, netapi.cfg/board .cfg parsing, and the
//! three host programs (PCSDOF, PCDDOF, PCDDOFF) against a scripted target.

mod netapi;
mod netapi_cfg;
mod programs;
