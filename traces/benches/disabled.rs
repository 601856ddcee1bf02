//! The cost of the emission sites: a mock execute loop with no tracing code, monomorphised
//! with `NoTrace`, with a `Tracer` that has no sink (one `bool` test per site), and with a
//! `Tracer` feeding a counting sink. `cargo bench -p c40-traces --bench disabled`.

use c40_traces::*;
use criterion::{black_box, criterion_group, criterion_main, Criterion};

const N: u64 = 100_000;

#[inline(never)]
fn plain(n: u64, mut r: [u32; 4]) -> [u32; 4] {
    for i in 0..n {
        let pc = (i as u32) & 0x3FF;
        r[0] = r[0].wrapping_mul(1_664_525).wrapping_add(pc);
        r[1] ^= r[0].rotate_left(5);
        r[2] = r[2].wrapping_add(r[1] >> 3);
        r[3] = r[3].wrapping_sub(r[2]);
    }
    r
}

#[inline(never)]
fn traced<T: Trace>(t: &mut T, n: u64, mut r: [u32; 4]) -> [u32; 4] {
    for i in 0..n {
        let pc = (i as u32) & 0x3FF;
        r[0] = r[0].wrapping_mul(1_664_525).wrapping_add(pc);
        r[1] ^= r[0].rotate_left(5);
        r[2] = r[2].wrapping_add(r[1] >> 3);
        r[3] = r[3].wrapping_sub(r[2]);
        t.emit_with(|| {
            Event::Instr(Instr {
                cycle: i,
                pc,
                word: r[0],
                cycles: 1,
                regs: RegWrites::EMPTY.with(0, r[0] as u64),
                ..Default::default()
            })
        });
    }
    r
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("emission site, 100k instructions");
    g.bench_function("no tracing code", |b| {
        b.iter(|| plain(black_box(N), black_box([1, 2, 3, 4])))
    });
    g.bench_function("NoTrace", |b| {
        b.iter(|| traced(&mut NoTrace, black_box(N), black_box([1, 2, 3, 4])))
    });
    g.bench_function("Tracer, no sinks", |b| {
        let mut t = Tracer::new();
        b.iter(|| traced(&mut t, black_box(N), black_box([1, 2, 3, 4])))
    });
    g.bench_function("Tracer, CountSink", |b| {
        let mut t = Tracer::new().with(CountSink::default());
        b.iter(|| traced(&mut t, black_box(N), black_box([1, 2, 3, 4])))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
