//! `c40emu dis` input: hex words, then the disassembler on each.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(words) = c40_emulator::disasm::parse_hex_words(&text, 0) {
        for (a, w) in words.into_iter().take(4096) {
            let _ = c40_emulator::disasm::disasm_word(w, a);
        }
    }
});
