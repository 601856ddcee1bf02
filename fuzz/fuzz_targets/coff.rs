//! TI COFF reader, and objdump's formatting of whatever it accepts (lines included).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(c) = c40_loader::coff::parse(data) {
        let dis = |w: u32, a: u32| c40_emulator::disasm::disasm_word(w, a);
        let o = c40_loader::objdump::Options { headers: true, syms: true, relocs: true, disasm: Some(&dis), lines: true };
        let _ = c40_loader::objdump::format(&c, "f", &o);
    }
});
