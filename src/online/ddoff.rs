//! C40DDOFF.C (§5.4.2.1): C40SDOF.C's single-mode identification twice, once behind the
//! 20 Hz low-pass (mode 1, `alpha1`) and once behind a 30–70 Hz band-pass (mode 2,
//! `alpha2`), both filters at the DM rate on both inputs. Written, like [`super::kernels`],
//! as the compiled code evaluates it (`c40emu cc -s` on the kernel: each filter term is
//! `LDF const; MPYF var`, summed left to right).

use super::arith::Arith;
use super::kernels::{Channel, Coeffs, Mode, Sdof, SDOF_FILTER};

/// The printed 4th-order Butterworth band-pass (wl = 30, wh = 70 Hz at 4 kHz): `F = c1·y1 −
/// c2·y2 + c3·y3 − c4·y4 + b0·x + b1·x1 − b2·x2 + b3·x3 + b4·x4`, no common scale. The
/// odd taps are MATLAB's round-off for zeros, kept as printed (the compiler keeps them).
const BAND_C: [&str; 4] = ["3.901065092", "5.717572207", "3.731457273", "0.914975835"];
const BAND_B: [&str; 5] = ["9.44691844e-04", "1.33226763e-015", "1.88938369e-03", "3.55271368e-015", "9.44691844e-04"];

/// The band-pass's constants as the arithmetic holds them.
pub struct BandCoeffs<V> {
    c: [V; 4],
    b: [V; 5],
}

impl<V> BandCoeffs<V> {
    pub fn new<A: Arith<V = V>>(a: &mut A) -> Self {
        BandCoeffs { c: BAND_C.map(|t| a.k(t)), b: BAND_B.map(|t| a.k(t)) }
    }
}

/// One channel's band-pass state (`ya1b…ya4b`, `FYB`); its input taps are the low-pass
/// channel's.
pub struct Band<V> {
    y: [V; 4],
    pub out: V,
}

impl<V: Copy> Band<V> {
    pub fn new(z: V) -> Self {
        Band { y: [z; 4], out: z }
    }

    /// `FYB = …` on the taps `x` = [xa, xa1 … xa4] the low-pass step has just shifted.
    pub fn step<A: Arith<V = V>>(&mut self, a: &mut A, f: &BandCoeffs<V>, x: &[V; 5]) {
        self.y = [self.out, self.y[0], self.y[1], self.y[2]];
        let mut acc = a.mul(f.c[0], self.y[0]);
        for i in 1..4 {
            let p = a.mul(f.c[i], self.y[i]);
            acc = if i % 2 == 1 { a.sub(acc, p) } else { a.add(acc, p) };
        }
        for (i, (&b, &xi)) in f.b.iter().zip(x).enumerate() {
            let p = a.mul(b, xi);
            acc = if i == 2 { a.sub(acc, p) } else { a.add(acc, p) };
        }
        self.out = a.mem(acc);
    }
}

/// C40DDOFF.C's state: the four filters and the two single-mode identifications.
pub struct Separated<V> {
    low: Coeffs<V>,
    band: BandCoeffs<V>,
    /// Response and excitation through the low-pass (FYL, FUL).
    ly: Channel<V>,
    lu: Channel<V>,
    /// And through the band-pass (FYB, FUB).
    by: Band<V>,
    bu: Band<V>,
    pub first: Sdof<V>,
    pub second: Sdof<V>,
}

impl<V: Copy> Separated<V> {
    pub fn new<A: Arith<V = V>>(a: &mut A) -> Self {
        let z = a.zero();
        Separated {
            low: SDOF_FILTER.resolve(a),
            band: BandCoeffs::new(a),
            ly: Channel::new(z),
            lu: Channel::new(z),
            by: Band::new(z),
            bu: Band::new(z),
            first: Sdof::new(z),
            second: Sdof::new(z),
        }
    }

    /// The ISR's filter part on one frame's TY, TU. `on: false` is no kernel's: both
    /// identifications then see the unfiltered signals (a what-if for the filters' effect).
    pub fn filter<A: Arith<V = V>>(&mut self, a: &mut A, ty: V, tu: V, on: bool) {
        self.ly.step(a, &self.low, ty, on);
        self.lu.step(a, &self.low, tu, on);
        if !on {
            (self.by.out, self.bu.out) = (ty, tu);
            return;
        }
        self.by.step(a, &self.band, &self.ly.x);
        self.bu.step(a, &self.band, &self.lu.x);
    }

    /// One identification step (`counter == N`): the first mode on FYL/FUL with `alpha1`,
    /// then the second on FYB/FUB with `alpha2`.
    pub fn step<A: Arith<V = V>>(&mut self, a: &mut A, alpha: [V; 2], fs: V) -> [Mode<V>; 2] {
        let m1 = self.first.step(a, self.ly.out, self.lu.out, alpha[0], fs);
        let m2 = self.second.step(a, self.by.out, self.bu.out, alpha[1], fs);
        [m1, m2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::online::arith::Double;
    use std::f64::consts::{PI, TAU};

    /// A complex number as (re, im): the tests' frequency responses.
    #[derive(Clone, Copy)]
    struct C(f64, f64);

    impl C {
        fn cis(phase: f64) -> C {
            C(phase.cos(), phase.sin())
        }
        fn mul(self, o: C) -> C {
            C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
        fn div(self, o: C) -> C {
            let d = o.0 * o.0 + o.1 * o.1;
            C((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
        }
        fn add(self, o: C) -> C {
            C(self.0 + o.0, self.1 + o.1)
        }
        fn abs2(self) -> f64 {
            self.0 * self.0 + self.1 * self.1
        }
    }

    /// The printed band-pass's response at `f` Hz (4 kHz).
    fn band(f: &BandCoeffs<f64>, fr: f64) -> C {
        let z = |k: usize| C::cis(-(k as f64) * TAU * fr / 4000.0);
        let (mut num, mut den) = (C(0.0, 0.0), C(1.0, 0.0));
        for (k, b) in f.b.iter().enumerate() {
            let s = if k == 2 { -b } else { *b };
            num = num.add(z(k).mul(C(s, 0.0)));
        }
        for (k, c) in f.c.iter().enumerate() {
            let s = if k % 2 == 0 { -c } else { *c };
            den = den.add(z(k + 1).mul(C(s, 0.0)));
        }
        num.div(den)
    }

    /// Against the analog prototype by hand: a 2-pole Butterworth low-pass taken to a
    /// band-pass of centre f0 = √(30·70) Hz and width B = 40 Hz has |H| = 1/√(1 + Ω⁴) with
    /// Ω = (f² − f0²)/(f·B): 0 at DC, 1 at f0, 1/√2 at the edges, 0.0494 at 11 Hz, 0.0445 at
    /// 200 Hz (the bilinear warping is below 0.3 % at 70 Hz of 4 kHz).
    #[test]
    fn band_pass_passes_the_band_and_stops_dc() {
        let f = BandCoeffs::new(&mut Double);
        let h = |fr: f64| band(&f, fr).abs2().sqrt();
        let proto = |fr: f64| {
            let o = (fr * fr - 2100.0) / (fr * 40.0);
            1.0 / (1.0 + o.powi(4)).sqrt()
        };
        assert!(h(0.0) < 1e-6, "DC {}", h(0.0));
        for fr in [2100f64.sqrt(), 30.0, 70.0, 11.0, 200.0] {
            assert!((h(fr) / proto(fr) - 1.0).abs() < 0.02, "{fr} Hz: {} against {}", h(fr), proto(fr));
        }
    }

    /// Why §5.4.2.1's ζ₂ is not a bias of the band-pass (REPRODUCTION's sec-5.4.2.1): the
    /// least-squares weights eq. 2.15 converges to, for one mode `s²/(s² + 2ζω s + ω²)`
    /// (50 Hz, ζ 0.021: beam2's second) sampled at 400 Hz without aliasing, solve the normal
    /// equations Σ Φ(f)·Re(P Pᴴ)·W = Σ Φ(f)·Re(P Yᴴ) over the input spectrum Φ: the 60 Hz 4th
    /// order drive alone, or times the band-pass's |H|². Both give the frequency eq. 2.8
    /// warps to, (fs/π)·tan(πf/fs), and the damping the bilinear model inflates to (§5.4:
    /// ζ·2θ/sin 2θ, θ = πf/fs: 0.0233), within 0.2 % of each other: the band-pass acts on
    /// both inputs and leaves the fixed point where it was.
    #[test]
    fn band_pass_leaves_the_least_squares_damping() {
        let bp = BandCoeffs::new(&mut Double);
        let (fs, f0, z0) = (400.0, 50.0, 0.021);
        let zeta = |with_band: bool| {
            let (mut r, mut q) = ([[0.0; 3]; 3], [0.0; 3]);
            for i in 1..20_000 {
                let fr = fs / 2.0 * f64::from(i) / 20_000.0;
                let s = C(0.0, TAU * fr);
                let w0 = TAU * f0;
                let h = s.mul(s).div(C(w0 * w0, 0.0).add(s.mul(C(2.0 * z0 * w0, 0.0))).add(s.mul(s)));
                let zi = C::cis(-TAU * fr / fs);
                let d = C(1.0, 0.0).add(zi.mul(C(-1.0, 0.0)));
                let p = [d.mul(d), zi.mul(h), zi.mul(zi).mul(h)];
                let mut phi = 1.0 / (1.0 + (fr / 60.0).powi(8));
                if with_band {
                    phi *= band(&bp, fr).abs2();
                }
                for a in 0..3 {
                    q[a] += phi * (p[a].0 * h.0 + p[a].1 * h.1);
                    for b in 0..3 {
                        r[a][b] += phi * (p[a].0 * p[b].0 + p[a].1 * p[b].1);
                    }
                }
            }
            let det = |m: [[f64; 3]; 3]| {
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            };
            let w: Vec<f64> = (0..3)
                .map(|k| {
                    let mut m = r;
                    for (row, qi) in m.iter_mut().zip(q) {
                        row[k] = qi;
                    }
                    det(m) / det(r)
                })
                .collect();
            let (a1, a2) = (-w[1], -w[2]);
            let omega = 2.0 * fs * ((1.0 + a1 + a2) / (1.0 - a1 + a2)).sqrt();
            let f = omega / TAU;
            assert!((f / ((fs / PI) * (PI * f0 / fs).tan()) - 1.0).abs() < 1e-3, "f {f} (band {with_band})");
            2.0 * fs * (1.0 - a2) / (omega * (1.0 - a1 + a2))
        };
        let (plain, banded) = (zeta(false), zeta(true));
        assert!((banded / plain - 1.0).abs() < 2e-3, "ζ {plain} without the band-pass, {banded} with it");
        let theta = PI * f0 / fs;
        let warped = z0 * 2.0 * theta / (2.0 * theta).sin();
        assert!((plain / warped - 1.0).abs() < 0.01, "ζ {plain} against {warped}");
    }
}
