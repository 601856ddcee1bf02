//! `run --set SYMBOL=VALUE`: each line is one, parsed as the command line parses it
//! (`SetValue::parse`) and patched into the embedded C40SDOF.C kernel's .cinit records as
//! `lab::prepare` does (symbol look-up, `[K]` index, float/integer by the COFF type).
#![no_main]
use c40emu::lab::{kernel::apply_set, prepare, RunDescription, SetValue};
use c40_loader::coff::Coff;
use std::sync::OnceLock;

fn kernel() -> &'static Coff {
    static K: OnceLock<Coff> = OnceLock::new();
    K.get_or_init(|| prepare(&RunDescription::default()).expect("the default run prepares").coff)
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut coff = kernel().clone();
    for line in text.lines().take(64) {
        let Some((sym, v)) = line.split_once('=') else { continue };
        let v = SetValue::parse(v);
        if apply_set(&mut coff, &format!("{}={}", sym.trim(), v.text())).is_ok() {
            // What the run loads next: the patched image still serializes.
            let _ = c40_loader::coff::to_bytes(&coff);
        }
    }
});
