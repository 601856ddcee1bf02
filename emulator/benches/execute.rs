//! Execute-loop benchmark: emulated instructions per second of [`Cpu::run`] on two kernels
//! held as real instruction words in memory (fetched and validated against the decode
//! cache every instruction, as in any run):
//!
//! 1. float dot product, `MPYF3 *AR0++(1),*AR1++(1),R0 || ADDF3 R0,R2,R2`
//!    - `dot_rpts`: repeated by RPTS 999 (fetched once per RPTS, the C4x way);
//!    - `dot_db`: a loop closed by `DB AR2` (fetch + decode-cache hit each time);
//! 2. integer loop `ADDI 3,R0 / SUBI 1,R1 / CMPI 0,R1 / BNE loop`.
//!
//! Throughput is reported in elements = emulated instructions. `dot_db` and `int_loop`
//! measure the timing model's loop replay (their passes repeat from the third on, see
//! `cpu/trace.rs`); `dot_rpts` its RPTS steady state.
//! `cargo bench -p c40-emulator --bench execute -- --quick`
//!
//! Criterion measures wall-clock time, which on a shared machine includes the time other
//! processes hold the cores; `cargo run --release -p c40-emulator --example exec_speed`
//! runs the same kernels (and a few diagnostic ones) best-of-N in thread CPU time.

mod kernels;

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use kernels::{dot_db, dot_rpts, int_loop};

const STEPS: u64 = 1_000_000;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("execute");
    g.throughput(Throughput::Elements(STEPS));
    for (name, make) in [
        ("dot_rpts", dot_rpts as fn() -> (Cpu, FlatBus)),
        ("dot_db", dot_db),
        ("int_loop", int_loop),
    ] {
        let (mut cpu, mut bus) = make();
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = cpu.run(&mut bus, black_box(STEPS));
                assert_eq!(r, StopReason::Limit);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
