//! The bench options of a run: the first line a `--bench-config` JSON object, the others
//! `--bench-set KEY=VALUE`s, over the default bench; what they accept is range-checked and
//! built as the run would (issue #20: 50,000 modes asked for 80 GB).
#![no_main]
use c40emu::lab::bench_opts::configure_bench;
use c40emu::lab::desc::BenchPatch;
use c40_peripherals::bench::BenchConfig;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut lines = text.lines();
    let patch = match lines.next().map(serde_json::from_str::<serde_json::Value>) {
        Some(Ok(serde_json::Value::Object(m))) => Some(BenchPatch::Inline(m)),
        _ => None,
    };
    let sets: Vec<String> = lines.map(str::to_string).collect();
    if let Ok(b) = configure_bench(BenchConfig::default(), patch.as_ref(), &sets) {
        let _ = b.validate(4000.0);
    }
});
