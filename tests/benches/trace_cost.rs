//! What observing a run costs, on the seed's SDOF kernel on the lab board: 0.2 s emulated
//! (800 samples) from a fresh chip that has just run through the 1 s ADC delay, each
//! iteration (the setup is not timed, so every iteration measures the acquisition phase,
//! not the send phase after the arrays are full). Variants: the bare fast path (ISR
//! observer off: the chip as it was before the traces), the default (ISR cycles measured
//! on every run: the ISRs are stepped), a trace attached with no sink, and one with a
//! counting sink (every instruction stepped and built into an event). Fast-forward on, as
//! `run`.
//! `cargo bench -p c40-tests --bench trace_cost`.

use c40_emulator::chip::{ChipTrace, C40};
use c40_isr_kernel::cc::{self, BuildOptions};
use c40_loader::coff::Coff;
use c40_loader::lab_target::LabTarget;
use c40_loader::netapi::NetApi;
use c40_peripherals::bench::BenchConfig;
use c40_peripherals::lab_board::{LabConfig, SeedBoard};
use c40_traces::{CountSink, Tracer};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::time::Duration;

const SLICE: u64 = 5_000_000; // 0.2 s of H1 cycles: 800 samples, 66 decimated

fn kernel() -> &'static Coff {
    static K: std::sync::OnceLock<Coff> = std::sync::OnceLock::new();
    K.get_or_init(|| {
        cc::build(
            include_str!("../../isr-kernel/kernels/C40SDOF.C"),
            "C40SDOF.C",
            include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
            "C40SDOF.CMD",
            &BuildOptions::default(),
        )
        .unwrap()
        .coff
    })
}

fn loaded() -> LabTarget {
    let mut api = NetApi::with_seed_config(LabTarget::new(LabConfig::default(), BenchConfig::default()));
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    api.load_and_run_coff_lia(&h, kernel()).unwrap();
    let mut t = api.into_target();
    // Past the ADC delay and the first samples.
    let c = t.chip_mut();
    let end = c.cycles() + 26_000_000;
    c.run_until(end);
    t
}

fn slice(c: &mut C40<SeedBoard>) {
    let end = c.cycles() + SLICE;
    c.run_until(end);
}

fn bench(cr: &mut Criterion) {
    let mut g = cr.benchmark_group("SDOF on the lab board, 0.2 s emulated");
    g.sample_size(10).warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    // What one iteration covers (printed once).
    let mut t = loaded();
    let before = t.chip().isr_stats(4).service.n;
    slice(t.chip_mut());
    let after = t.chip().isr_stats(4).service.n;
    eprintln!("one iteration: {} ISR invocations, {} samples lost so far", after - before, t.report().dm.map_or(0, |d| d.lost));
    let setup = |variant: u8| {
        move || {
            let mut t = loaded();
            let c = t.chip_mut();
            match variant {
                0 => c.observe_isrs = false,
                1 => {}
                _ => {
                    let tracer = if variant == 2 { Tracer::new() } else { Tracer::new().with(CountSink::default()) };
                    let mut ct = ChipTrace::new(tracer);
                    ct.keep_fast_forward = true;
                    c.attach_trace(ct);
                }
            }
            t
        }
    };
    let names = [
        "bare fast path (ISR observer off)",
        "default: ISR cycles measured",
        "trace attached, no sink",
        "trace attached, counting sink",
    ];
    for (v, name) in names.iter().enumerate() {
        g.bench_function(*name, |b| {
            b.iter_batched(
                setup(v as u8),
                |mut t| {
                    slice(t.chip_mut());
                    t // dropped outside the timing
                },
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
