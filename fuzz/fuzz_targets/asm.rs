//! The assembler: one source, `.include` of any name answered by a second, small text.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let opts = c40_isr_kernel::asm::AsmOptions::default();
    let mut loader = |name: &str, _from: &str| -> Result<(String, String), String> {
        if name.len() < 3 { Ok((name.to_string(), "\tnop\n".to_string())) } else { Err("no such file".into()) }
    };
    if let Ok(o) = c40_isr_kernel::asm::assemble_with_loader(&text, "f.asm", &opts, &mut loader) {
        let _ = c40_loader::coff::to_bytes(&o.coff);
    }
});
