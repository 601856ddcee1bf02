//! What observing a run costs, on the seed's SDOF kernel on the lab board (0.2 s emulated
//! after the 1 s ADC delay has been run through once): the bare fast path (ISR observer
//! off: the chip as it was before the traces), the default (ISR cycles measured on every
//! run: the ISRs are stepped), a trace attached with no sink, and one with a counting
//! sink (every instruction stepped and built into an event). Fast-forward on, as `run`.
//! `cargo bench -p c40-tests --bench trace_cost`.

use c40_emulator::chip::{ChipTrace, C40};
use c40_isr_kernel::cc::{self, BuildOptions};
use c40_loader::lab_target::LabTarget;
use c40_loader::netapi::NetApi;
use c40_peripherals::bench::BenchConfig;
use c40_peripherals::lab_board::{LabConfig, SeedBoard};
use c40_traces::{CountSink, Tracer};
use criterion::{criterion_group, criterion_main, Criterion};

const SLICE: u64 = 5_000_000; // 0.2 s of H1 cycles: 800 samples, 66 decimated

fn loaded() -> LabTarget {
    let coff = cc::build(
        include_str!("../../isr-kernel/kernels/C40SDOF.C"),
        "C40SDOF.C",
        include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
        "C40SDOF.CMD",
        &BuildOptions::default(),
    )
    .unwrap()
    .coff;
    let mut api = NetApi::with_seed_config(LabTarget::new(LabConfig::default(), BenchConfig::default()));
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    api.load_and_run_coff_lia(&h, &coff).unwrap();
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
    g.sample_size(10);
    let mut t = loaded();
    t.chip_mut().observe_isrs = false;
    g.bench_function("bare fast path (ISR observer off)", |b| b.iter(|| slice(t.chip_mut())));
    let mut t = loaded();
    g.bench_function("default: ISR cycles measured", |b| b.iter(|| slice(t.chip_mut())));
    let mut t = loaded();
    let mut ct = ChipTrace::new(Tracer::new());
    ct.keep_fast_forward = true;
    t.chip_mut().attach_trace(ct);
    g.bench_function("trace attached, no sink", |b| b.iter(|| slice(t.chip_mut())));
    let mut t = loaded();
    let mut ct = ChipTrace::new(Tracer::new().with(CountSink::default()));
    ct.keep_fast_forward = true;
    t.chip_mut().attach_trace(ct);
    g.bench_function("trace attached, counting sink", |b| b.iter(|| slice(t.chip_mut())));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
