//! `run --config FILE.json` (what `--dump-config` writes, and a sweep's `--base`): the
//! description's reader, then the checks `lab::prepare` makes before it builds a kernel
//! (`--set` values, kernel options, the record length), without building one.
#![no_main]
use c40emu::lab::RunDescription;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(d) = RunDescription::from_json(text, "fuzz.json") {
        let _ = d.kernel_opt.check();
        let _ = c40emu::lab::KernelRate::of(d.decimate, d.fs);
        // Written back, it reads as the same description.
        let again = RunDescription::from_json(&d.to_json(), "again.json").expect("a dumped description reads back");
        assert_eq!(again, d);
    }
});
