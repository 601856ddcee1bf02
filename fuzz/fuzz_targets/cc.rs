//! The C compiler (preprocessor, parser, checks, code generation), headers from memory.
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = c40_isr_kernel::cc::compile(&text, "f.c", &Default::default());
});
