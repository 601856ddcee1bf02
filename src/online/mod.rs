//! The seed kernels' on-line identification (C40SDOF.C, C40DDOF.C, C40DDOFF.C: the ISR's input
//! conversion and Butterworth pre-filter at the DM rate, the `counter == N` decimation, the
//! NLMS update of eq. 2.15/2.19 and the modal formulas eq. 2.8–2.10) run on a recording's DM
//! codes off the emulated board, in a chosen arithmetic ([`arith`]): `f64`, as the report's
//! MATLAB runs did, or the C40's, as the compiled kernel does it. The engine behind
//! `c40emu identify --online`; with the C40 arithmetic its weights are the run's own.

pub mod arith;
pub mod ddoff;
pub mod kernels;

use arith::{Arith, Double, C40};
use ddoff::Separated;
use kernels::{Channel, Ddof, Mode, Sdof, DDOF_FILTER, SDOF_FILTER};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// C40SDOF.C: one mode, 3 weights (eq. 2.15).
    Sdof,
    /// C40DDOF.C: two modes, 7 weights (eq. 2.19), Newton on eq. 2.26.
    TwoDof,
    /// C40DDOFF.C (§5.4.2.1): the single-mode algorithm twice, behind a low-pass and a
    /// band-pass, 3 + 3 weights; it stores every second step (`count2 == 2`).
    Ddoff,
}

/// C40DDOFF.C's `if(count2 == 2)`: the steps it stores.
pub const DDOFF_STORE_EVERY: u64 = 2;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    Double,
    C40,
}

/// What the kernel is given: the run's `counter == N`, `alpha`, `fs`, and its filter.
#[derive(Clone, Debug)]
pub struct Setup {
    pub model: Model,
    pub precision: Precision,
    /// The kernel's decimation counter N (ISR calls per identification step).
    pub decimation: u64,
    /// The DM's zero calibration frames before the recording's frame 0: the ISR runs on
    /// them too (`--adc-lag-frames zero`, 3999 at 4 kHz with the 1 s lag).
    pub zero_frames: u64,
    /// The counter's value before the first frame (0 in the kernels).
    pub counter_start: u64,
    /// The `alpha` global (a `--set` value: the single nearest it); C40DDOFF.C's `alpha1`.
    pub alpha: f64,
    /// C40DDOFF.C's `alpha2` (the second mode's step size); unused by the other two.
    pub alpha2: f64,
    /// The `fs=` initializer's text as the kernel's C has it (`333.33`, `100`).
    pub fs_text: String,
    /// `false`: `--kernel-opt filter=off` (`FY=TY; FU=TU;`).
    pub filter: bool,
    /// Stop after this many stored steps (the kernel's BUF_SIZE).
    pub points: Option<usize>,
}

/// One identification step: what the kernel stores in its arrays.
#[derive(Clone, Debug)]
pub struct Point {
    /// The recording frame of the step (negative: a zero calibration frame before it).
    pub frame: i64,
    pub weights: Vec<f64>,
    /// Per mode: ω (rad/s), ζ, modal constant, as the kernel computes them.
    pub modes: Vec<[f64; 3]>,
}

/// Runs the kernel over `codes` (`[ch0 response, ch1 excitation]` per DM frame).
pub fn identify(s: &Setup, codes: &[[i16; 2]]) -> Result<Vec<Point>, String> {
    if s.decimation == 0 {
        return Err("decimation 0: the kernel's counter must be at least 1".into());
    }
    let alphas = [("--alpha", s.alpha), ("--alpha2", s.alpha2)];
    let used = if s.model == Model::Ddoff { &alphas[..] } else { &alphas[..1] };
    for &(name, v) in used {
        if !(v.is_finite() && v > 0.0) {
            return Err(format!("{name} {v}: must be a positive number"));
        }
    }
    if s.fs_text.parse::<f64>().map_or(true, |f| !(f.is_finite() && f > 0.0)) {
        return Err(format!("the kernel's fs `{}`: must be a positive number", s.fs_text));
    }
    match s.precision {
        Precision::Double => Ok(run(&mut Double, s, codes)),
        Precision::C40 => {
            for &(name, v) in used {
                if c40_emulator::float::single_from_f64(v).is_none() {
                    return Err(format!("{name} {v}: has no C40 single value"));
                }
            }
            let mut a = C40::new()?;
            let out = run(&mut a, s, codes);
            match a.fault() {
                Some(f) => Err(f.to_string()),
                None => Ok(out),
            }
        }
    }
}

/// The ISR over the DM's frames (the calibration zeros, then the recording): `isr` gets
/// each frame's volts TY, TU, and at `counter == N` (the kernel's decimation; a start at or
/// past N would never match) also the frame's number, when it returns the point to store,
/// if any; stops at `--points` stored points.
fn each_frame<A: Arith>(a: &mut A, s: &Setup, codes: &[[i16; 2]], mut isr: impl FnMut(&mut A, A::V, A::V, Option<i64>) -> Option<Point>) -> Vec<Point> {
    let zero = [0i16, 0];
    let frames = (0..s.zero_frames).map(|_| &zero).chain(codes.iter());
    let mut out = Vec::new();
    let mut counter = s.counter_start % s.decimation;
    let first = -(s.zero_frames as i64);
    for (k, c) in frames.enumerate() {
        if s.points.is_some_and(|p| out.len() >= p) {
            break;
        }
        let ty = a.volts(c[0]);
        let tu = a.volts(c[1]);
        counter += 1;
        let step = (counter == s.decimation).then(|| first + k as i64);
        if step.is_some() {
            counter = 0;
        }
        out.extend(isr(a, ty, tu, step));
    }
    out
}

/// A mode's ω, ζ and modal constant as stored.
fn mode_f64<A: Arith>(a: &A, m: Mode<A::V>) -> [f64; 3] {
    [a.f64(m.omega), a.f64(m.zeta), a.f64(m.ms)]
}

fn run<A: Arith>(a: &mut A, s: &Setup, codes: &[[i16; 2]]) -> Vec<Point> {
    if s.model == Model::Ddoff {
        return run_ddoff(a, s, codes);
    }
    let (filter, two) = match s.model {
        Model::TwoDof => (DDOF_FILTER.resolve(a), true),
        _ => (SDOF_FILTER.resolve(a), false),
    };
    let z = a.zero();
    let (mut fy, mut fu) = (Channel::new(z), Channel::new(z));
    let mut sdof = Sdof::new(z);
    let mut ddof = Ddof::new(a);
    let alpha = a.global(s.alpha);
    let fs = a.k(&s.fs_text);
    each_frame(a, s, codes, |a, ty, tu, step| {
        fy.step(a, &filter, ty, s.filter);
        fu.step(a, &filter, tu, s.filter);
        let frame = step?;
        let (weights, modes) = if two {
            let m = ddof.step(a, fy.out, fu.out, alpha, fs);
            (ddof.w.iter().map(|&w| a.f64(w)).collect(), vec![mode_f64(a, m[0]), mode_f64(a, m[1])])
        } else {
            let m = sdof.step(a, fy.out, fu.out, alpha, fs);
            (sdof.w.iter().map(|&w| a.f64(w)).collect(), vec![mode_f64(a, m)])
        };
        Some(Point { frame, weights, modes })
    })
}

/// C40DDOFF.C's ISR over the frames: the four filters at every frame, both identifications
/// at `counter == N`, every second of them stored (`count2 == 2`).
fn run_ddoff<A: Arith>(a: &mut A, s: &Setup, codes: &[[i16; 2]]) -> Vec<Point> {
    let mut k = Separated::new(a);
    let alpha = [a.global(s.alpha), a.global(s.alpha2)];
    let fs = a.k(&s.fs_text);
    let mut count2 = 0;
    each_frame(a, s, codes, |a, ty, tu, step| {
        k.filter(a, ty, tu, s.filter);
        let frame = step?;
        let m = k.step(a, alpha, fs);
        count2 += 1;
        if count2 != DDOFF_STORE_EVERY {
            return None;
        }
        count2 = 0;
        let weights = k.first.w.iter().chain(&k.second.w).map(|&w| a.f64(w)).collect();
        Some(Point { frame, weights, modes: vec![mode_f64(a, m[0]), mode_f64(a, m[1])] })
    })
}
