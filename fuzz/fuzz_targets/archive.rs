//! `.lib` archives (what `c40emu lib` writes and the linker and objdump read).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(a) = c40_isr_kernel::link::Archive::parse(data) {
        for m in &a.members {
            let _ = c40_loader::coff::parse(&m.data);
        }
    }
});
