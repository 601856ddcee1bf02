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

use crate::lab::kernel_opts::MAX_STORE_EVERY;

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

impl Model {
    /// The kernel's own store_every as printed: C40SDOF.C stores every step (`index += 1`
    /// each time), C40DDOF.C too (`count2 == 1`), C40DDOFF.C every second (`count2 == 2`).
    pub fn own_store_every(self) -> u64 {
        match self {
            Model::Sdof | Model::TwoDof => 1,
            Model::Ddoff => DDOFF_STORE_EVERY,
        }
    }
}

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
    /// Store the K-th of every K identification steps (`--kernel-opt store_every=K`: the
    /// `count2 == K` of C40DDOF.C/C40DDOFF.C, the `kept == K` patch of C40SDOF.C); the
    /// NLMS state advances on every step. [`Model::own_store_every`] for the printed kernel.
    pub store_every: u64,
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
    if !(1..=u64::from(MAX_STORE_EVERY)).contains(&s.store_every) {
        return Err(format!("--store-every {}: must be 1..={MAX_STORE_EVERY} (as --kernel-opt store_every)", s.store_every));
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
/// if any. Of the steps' points the K-th of every K is stored (`count2 += 1; if(count2 ==
/// K){ … count2 = 0; }`; C40SDOF.C's `kept` patch overwrites `TempW[index]` on every step and
/// moves `index` on the K-th, which leaves the same point in each slot); stops at
/// `--points` stored points.
fn each_frame<A: Arith>(a: &mut A, s: &Setup, codes: &[[i16; 2]], mut isr: impl FnMut(&mut A, A::V, A::V, Option<i64>) -> Option<Point>) -> Vec<Point> {
    let zero = [0i16, 0];
    let frames = (0..s.zero_frames).map(|_| &zero).chain(codes.iter());
    let mut out = Vec::new();
    let mut counter = s.counter_start % s.decimation;
    let mut count2 = 0;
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
        if let Some(p) = isr(a, ty, tu, step) {
            count2 += 1;
            if count2 == s.store_every {
                count2 = 0;
                out.push(p);
            }
        }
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
/// at `counter == N` (stored as `count2 == K` picks them, [`each_frame`]).
fn run_ddoff<A: Arith>(a: &mut A, s: &Setup, codes: &[[i16; 2]]) -> Vec<Point> {
    let mut k = Separated::new(a);
    let alpha = [a.global(s.alpha), a.global(s.alpha2)];
    let fs = a.k(&s.fs_text);
    each_frame(a, s, codes, |a, ty, tu, step| {
        k.filter(a, ty, tu, s.filter);
        let frame = step?;
        let m = k.step(a, alpha, fs);
        let weights = k.first.w.iter().chain(&k.second.w).map(|&w| a.f64(w)).collect();
        Some(Point { frame, weights, modes: vec![mode_f64(a, m[0]), mode_f64(a, m[1])] })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 600 frames of a made-up response and excitation (any codes do: the test is which
    /// steps are stored, not their values).
    fn codes() -> Vec<[i16; 2]> {
        (0..600i32).map(|k| [((k * 37) % 2001 - 1000) as i16 * 8, ((k * 91) % 1201 - 600) as i16 * 10]).collect()
    }

    fn setup(model: Model, store_every: u64) -> Setup {
        Setup {
            model,
            precision: Precision::Double,
            decimation: 4,
            zero_frames: 0,
            counter_start: 0,
            alpha: 0.1,
            alpha2: 0.2,
            fs_text: "1000".into(),
            filter: true,
            store_every,
            points: None,
        }
    }

    /// A point's weights and modes as bits (a negative root's NaN equals itself).
    fn bits(p: &Point) -> Vec<u64> {
        p.weights.iter().chain(p.modes.iter().flatten()).map(|v| v.to_bits()).collect()
    }

    /// `count2 += 1; if(count2 == K)`: of the steps (frames 3, 7, 11, … at `counter == 4`)
    /// the K-th of each K is stored, with the state every step left it in.
    #[test]
    fn store_every_keeps_the_kth_of_each_k_steps() {
        let c = codes();
        for model in [Model::Sdof, Model::TwoDof, Model::Ddoff] {
            let all = identify(&setup(model, 1), &c).unwrap();
            assert_eq!(all.len(), 150, "{model:?}");
            let three = identify(&setup(model, 3), &c).unwrap();
            assert_eq!(three.len(), 50, "{model:?}");
            assert_eq!(three.iter().take(3).map(|p| p.frame).collect::<Vec<_>>(), [11, 23, 35], "{model:?}");
            for (i, p) in three.iter().enumerate() {
                let q = &all[3 * i + 2];
                assert_eq!((p.frame, bits(p)), (q.frame, bits(q)), "{model:?} point {i}");
            }
            let mut s = setup(model, 3);
            s.points = Some(5);
            let five = identify(&s, &c).unwrap();
            assert_eq!(five.iter().map(|p| p.frame).collect::<Vec<_>>(), [11, 23, 35, 47, 59], "{model:?}: --points counts stored steps");
        }
        // C40DDOFF.C as printed: `count2 == 2`, steps 2, 4, … (frames 7, 15, …).
        let own = identify(&setup(Model::Ddoff, Model::Ddoff.own_store_every()), &c).unwrap();
        assert_eq!(own.iter().take(2).map(|p| p.frame).collect::<Vec<_>>(), [7, 15]);
        assert_eq!((Model::Sdof.own_store_every(), Model::TwoDof.own_store_every()), (1, 1));
    }

    #[test]
    fn store_every_out_of_range_is_named() {
        for k in [0, u64::from(MAX_STORE_EVERY) + 1] {
            let e = identify(&setup(Model::Sdof, k), &codes()).unwrap_err();
            assert!(e.contains(&format!("--store-every {k}")), "{e}");
        }
    }
}
