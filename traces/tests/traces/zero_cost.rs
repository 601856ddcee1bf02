//! The disabled path costs nothing measurable: a mock execute loop monomorphised with
//! `NoTrace` runs as fast as the same loop with no tracing code at all, and never builds
//! an event. (Timing: best of several interleaved runs, generous tolerance; the codegen is
//! identical. The `disabled` bench measures the same loops with criterion.)

use c40_traces::*;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// A stand-in for the CPU's execute loop: some register arithmetic per "instruction".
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
fn traced<T: Trace>(t: &mut T, n: u64, mut r: [u32; 4], built: &mut u64) -> [u32; 4] {
    for i in 0..n {
        let pc = (i as u32) & 0x3FF;
        r[0] = r[0].wrapping_mul(1_664_525).wrapping_add(pc);
        r[1] ^= r[0].rotate_left(5);
        r[2] = r[2].wrapping_add(r[1] >> 3);
        r[3] = r[3].wrapping_sub(r[2]);
        t.emit_with(|| {
            *built += 1;
            Event::Instr(Instr {
                cycle: i,
                pc,
                word: r[0],
                cycles: 1,
                regs: RegWrites::EMPTY.with(0, r[0] as u64).with(1, r[1] as u64),
                ..Default::default()
            })
        });
    }
    r
}

#[test]
fn notrace_builds_nothing() {
    let mut built = 0;
    let r = traced(&mut NoTrace, 1000, [1, 2, 3, 4], &mut built);
    assert_eq!(built, 0);
    assert_eq!(r, plain(1000, [1, 2, 3, 4]));
    let mut t = Tracer::new();
    traced(&mut t, 1000, [1, 2, 3, 4], &mut built);
    assert_eq!(built, 0, "a tracer without sinks builds nothing either");
    let mut count = CountSink::default();
    let mut t = Tracer::new().with(&mut count);
    traced(&mut t, 1000, [1, 2, 3, 4], &mut built);
    drop(t);
    assert_eq!((built, count.events), (1000, 1000));
    assert_eq!(std::mem::size_of::<NoTrace>(), 0);
}

// The emission branch is a compile-time `false` for NoTrace: nothing is left to execute.
const _: () = assert!(!<NoTrace as Trace>::ENABLED);

#[test]
fn notrace_is_as_fast_as_no_tracing_code() {
    // (Checked by hand too: in the release test binary `traced::<NoTrace>` is the same
    // machine code as `plain`, instruction for instruction.)
    const N: u64 = 2_000_000;
    let run_plain = || {
        let s = Instant::now();
        black_box(plain(black_box(N), black_box([1, 2, 3, 4])));
        s.elapsed()
    };
    let run_none = || {
        let mut built = 0;
        let s = Instant::now();
        black_box(traced(
            &mut NoTrace,
            black_box(N),
            black_box([1, 2, 3, 4]),
            &mut built,
        ));
        s.elapsed()
    };
    let run_empty = || {
        let mut built = 0;
        let mut t = Tracer::new();
        let s = Instant::now();
        black_box(traced(
            &mut t,
            black_box(N),
            black_box([1, 2, 3, 4]),
            &mut built,
        ));
        s.elapsed()
    };
    let (mut t_plain, mut t_none, mut t_empty) = (Duration::MAX, Duration::MAX, Duration::MAX);
    for round in 0..40 {
        // Alternate the order so neither loop always runs first.
        if round % 2 == 0 {
            t_plain = t_plain.min(run_plain());
            t_none = t_none.min(run_none());
        } else {
            t_none = t_none.min(run_none());
            t_plain = t_plain.min(run_plain());
        }
        t_empty = t_empty.min(run_empty());
    }
    let per = |d: Duration| d.as_secs_f64() * 1e9 / N as f64;
    eprintln!(
        "ns/iteration (best of 40): no tracing code {:.3}, NoTrace {:.3}, Tracer without sinks {:.3}",
        per(t_plain),
        per(t_none),
        per(t_empty)
    );
    // Same code; the tolerance only absorbs noise on a shared 2-core machine, whose speed
    // was seen to switch between two modes ~1.5x apart from one run to the next.
    assert!(
        t_none.as_secs_f64() <= t_plain.as_secs_f64() * 2.0 + 0.001,
        "NoTrace {t_none:?} vs no tracing code {t_plain:?}"
    );
}
