//! netapi.cfg and board000.cfg: the parser, then the emulated board's check of what it
//! accepted (issue #20).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(cfg) = c40_loader::netapi::cfg::parse_bytes(data, "f") {
        let _ = c40_loader::netapi::emulated::check(&cfg);
        let _ = cfg.processor("CPU_A").map(|p| p.processor.covers(0x300000, 0x10000));
    }
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = c40_loader::netapi::cfg::parse_jtag_chain(text, "b");
    }
});
