//! The linker's command-file reader (lnk30 syntax: options, MEMORY, SECTIONS).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = c40_isr_kernel::link::cmdfile::parse(&text, "f.cmd");
});
