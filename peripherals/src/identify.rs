//! Off-line (least-squares) identification as the report does it in §3.1–3.2, for checking the
//! bench's models against the printed numbers. This is the MATLAB side of the report
//! (SDOFSIM.M, DDOFSIM.M) in f64 — not the C40 kernels, which run in the emulator.
//!
//! * Regressors, one mode (eq. 2.15): `P1 = u(k) − 2u(k−1) + u(k−2)`, `P2 = y(k−1)`,
//!   `P3 = y(k−2)`; weights `W = [b, −a₁, −a₂]`.
//! * Regressors, two modes (eq. 2.19): `P1..P4 = y(k−1..k−4)`, `P5..P7 = v(k−2..k−4)` with
//!   `v(k−2) = u(k) − 2u(k−1) + u(k−2)` (eq. 2.18).
//! * `y` is the acceleration response, `u` the force; samples before the first are zero, as
//!   DDOFSIM.M's zero-padded shifted columns (`[0;Resp(1:np-1)]`, …) make them.
//! * `W_off = P⁺ Y` (eq. 3.1 and the text after it; MATLAB `pinv`, SVD-based).
//!
//! [`fit`] and [`sections`] are `c40emu identify`'s engine (off-line weights of a recording,
//! each mode's parameters by eq. 2.8–2.10 and by §5.5's eq. 5.6–5.8);
//! [`correct_bilinear_estimate`] is the host programs' §5.5 correction of a kernel's output.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::bench::structure::ModalParameters;
use crate::bench::BenchError;

/// Modal parameters recovered from one second-order section `b(z²−2z+1)/(z²+a₁z+a₂)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalEstimate {
    /// Natural frequency (rad/s).
    pub omega: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Modal constant (eq. 2.10).
    pub modal_constant: f64,
}

fn lstsq(p: &DMatrix<f64>, y: &DVector<f64>) -> Result<DVector<f64>, BenchError> {
    if p.iter().chain(y.iter()).any(|v| !v.is_finite()) {
        return Err(BenchError::Numeric(
            "least squares on non-finite data".into(),
        ));
    }
    let svd = p.clone().svd(true, true);
    // MATLAB pinv's default tolerance: max(size)·‖P‖·eps.
    let tol = p.nrows().max(p.ncols()) as f64 * svd.singular_values.max() * f64::EPSILON;
    svd.solve(y, tol)
        .map_err(|e| BenchError::Numeric(format!("least squares: {e}")))
}

fn lag(x: &[f64], k: usize, l: usize) -> f64 {
    if k >= l {
        x[k - l]
    } else {
        0.0
    }
}

fn check_lengths(u: &[f64], y: &[f64], min: usize) -> Result<(), BenchError> {
    if u.len() != y.len() {
        return Err(BenchError::Numeric(format!(
            "excitation has {} samples, response {}",
            u.len(),
            y.len()
        )));
    }
    if u.len() < min {
        return Err(BenchError::Numeric(format!(
            "need at least {min} samples, got {}",
            u.len()
        )));
    }
    Ok(())
}

/// Off-line weights of the single-mode linear combiner (eq. 2.15, 3.1).
pub fn offline_weights_sdof(u: &[f64], y: &[f64]) -> Result<[f64; 3], BenchError> {
    check_lengths(u, y, 3)?;
    let n = u.len();
    let p = DMatrix::from_fn(n, 3, |k, j| match j {
        0 => u[k] - 2.0 * lag(u, k, 1) + lag(u, k, 2),
        1 => lag(y, k, 1),
        _ => lag(y, k, 2),
    });
    let w = lstsq(&p, &DVector::from_column_slice(y))?;
    Ok([w[0], w[1], w[2]])
}

/// Off-line weights of the two-mode linear combiner (eq. 2.19), built as DDOFSIM.M builds
/// them.
pub fn offline_weights_2dof(u: &[f64], y: &[f64]) -> Result<[f64; 7], BenchError> {
    check_lengths(u, y, 7)?;
    let n = u.len();
    // v(k−2) = u(k) − 2u(k−1) + u(k−2), stored at index k (DDOFSIM's Vk2).
    let v: Vec<f64> = (0..n)
        .map(|k| u[k] - 2.0 * lag(u, k, 1) + lag(u, k, 2))
        .collect();
    let p = DMatrix::from_fn(n, 7, |k, j| match j {
        0..=3 => lag(y, k, j + 1),
        _ => lag(&v, k, j - 4),
    });
    let w = lstsq(&p, &DVector::from_column_slice(y))?;
    Ok([w[0], w[1], w[2], w[3], w[4], w[5], w[6]])
}

/// Filter coefficients `(b, a₁, a₂)` of one mode under the bilinear transformation (eq. 2.5).
pub fn tustin_section(m: &ModalParameters, fs: f64) -> (f64, f64, f64) {
    let w = 2.0 * std::f64::consts::PI * m.freq_hz;
    let den = 4.0 * fs * fs + 4.0 * m.zeta * w * fs + w * w;
    (
        4.0 * m.modal_constant * fs * fs / den,
        (-8.0 * fs * fs + 2.0 * w * w) / den,
        (4.0 * fs * fs - 4.0 * m.zeta * w * fs + w * w) / den,
    )
}

/// The two-mode weights that eq. 2.19 predicts for two modes at sampling rate `fs`.
pub fn weights_2dof_from_modes(m1: &ModalParameters, m2: &ModalParameters, fs: f64) -> [f64; 7] {
    let (b1, a11, a12) = tustin_section(m1, fs);
    let (b2, a21, a22) = tustin_section(m2, fs);
    [
        -(a11 + a21),
        -(a12 + a21 * a11 + a22),
        -(a21 * a12 + a22 * a11),
        -(a22 * a12),
        b1 + b2,
        a21 * b1 + a11 * b2,
        b1 * a22 + b2 * a12,
    ]
}

/// Eqs. 2.8–2.10: modal parameters of one section by the inverse bilinear transformation.
pub fn modal_from_section_bilinear(b: f64, a1: f64, a2: f64, fs: f64) -> ModalEstimate {
    let omega = 2.0 * fs * ((1.0 + a1 + a2) / (1.0 - a1 + a2)).sqrt();
    ModalEstimate {
        omega,
        zeta: 2.0 * fs * (1.0 - a2) / (omega * (1.0 - a1 + a2)),
        modal_constant: 4.0 * b / (1.0 - a1 + a2),
    }
}

/// §5.5's warping-free extraction (eqs. 5.6–5.8): poles `z = −a₁/2 ± j√(a₂ − a₁²/4)`,
/// `s = f_s ln z`, `ω = |s|`, `ζ = |Re s|/ω`; modal constant still by eq. 2.10.
pub fn modal_from_section_exact(b: f64, a1: f64, a2: f64, fs: f64) -> ModalEstimate {
    let z = nalgebra::Complex::new(-a1 / 2.0, (a2 - a1 * a1 / 4.0).max(0.0).sqrt());
    let s = z.ln() * fs;
    let omega = s.norm();
    ModalEstimate {
        omega,
        zeta: s.re.abs() / omega,
        modal_constant: 4.0 * b / (1.0 - a1 + a2),
    }
}

/// Single-mode modal parameters from the weights (eq. 2.15 then 2.8–2.10).
pub fn modal_from_weights_sdof(w: &[f64; 3], fs: f64) -> ModalEstimate {
    modal_from_section_bilinear(w[0], -w[1], -w[2], fs)
}

/// DDOFSIM.M's extraction of the two modes from the seven weights: Newton on eq. 2.26 from
/// `x₀` for `iterations` steps (DDOFSIM.M: x₀ = 1, 20), then eq. 2.27 and 2.8–2.10. Returns
/// the modes sorted by frequency.
pub fn modal_from_weights_2dof(
    w: &[f64; 7],
    fs: f64,
    x0: f64,
    iterations: usize,
) -> [ModalEstimate; 2] {
    let [w1, w2, w3, w4, w5, _w6, w7] = *w;
    let c = [
        1.0,
        w2,
        w1 * w3 + w4,
        2.0 * w2 * w4 - w3 * w3 + w4 * w1 * w1,
        -w1 * w3 * w4 - w4 * w4,
        w2 * w4 * w4,
        -(w4 * w4 * w4),
    ];
    let mut x = x0;
    for _ in 0..iterations {
        let mut f = 0.0;
        let mut df = 0.0;
        for (i, ci) in c.iter().enumerate() {
            let pw = 6 - i as i32;
            f += ci * x.powi(pw);
            if pw > 0 {
                df += ci * pw as f64 * x.powi(pw - 1);
            }
        }
        x -= f / df;
    }
    let a12 = x;
    let a22 = -w4 / a12;
    let a21 = (a22 * w1 - w3) / (a12 - a22);
    let a11 = -w1 - a21;
    let b2 = (a22 * w5 - w7) / (a22 - a12);
    let b1 = w5 - b2;
    let mut m = [
        modal_from_section_bilinear(b1, a11, a12, fs),
        modal_from_section_bilinear(b2, a21, a22, fs),
    ];
    if m[0].omega > m[1].omega {
        m.swap(0, 1);
    }
    m
}

/// Which linear combiner a fit uses: one mode (eq. 2.15, 3 weights) or two (eq. 2.19, 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    Sdof,
    #[serde(rename = "2dof")]
    TwoDof,
}

impl Model {
    /// Number of weights.
    pub fn weights(self) -> usize {
        match self {
            Model::Sdof => 3,
            Model::TwoDof => 7,
        }
    }

    /// The longest lag a regressor row needs (2 for one mode, 4 for two).
    pub fn lags(self) -> usize {
        match self {
            Model::Sdof => 2,
            Model::TwoDof => 4,
        }
    }
}

/// How the rows before the longest lag are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lead {
    /// Lags before the first sample are 0 (DDOFSIM.M's zero-padded shifted columns): exact
    /// for data that start at rest, as MATLAB's `dlsim` output does.
    ZeroPadded,
    /// Rows whose lags reach before the first sample are left out: right for a recording,
    /// which starts in the middle of the vibration.
    Skip,
}

/// Off-line least-squares weights `W = P⁺ Y` (eq. 3.1) of `model` from excitation `u` and
/// response `y` (same length, same units as the kernels use: any, the weights are ratios).
pub fn fit(model: Model, u: &[f64], y: &[f64], lead: Lead) -> Result<Vec<f64>, BenchError> {
    let first = match lead {
        Lead::ZeroPadded => 0,
        Lead::Skip => model.lags(),
    };
    check_lengths(u, y, first + model.weights())?;
    let n = u.len();
    let v: Vec<f64> = (0..n)
        .map(|k| u[k] - 2.0 * lag(u, k, 1) + lag(u, k, 2))
        .collect();
    let rows = n - first;
    let p = DMatrix::from_fn(rows, model.weights(), |r, j| {
        let k = r + first;
        match (model, j) {
            (Model::Sdof, 0) => v[k],
            (Model::Sdof, j) => lag(y, k, j),
            (Model::TwoDof, 0..=3) => lag(y, k, j + 1),
            (Model::TwoDof, j) => lag(&v, k, j - 4),
        }
    });
    let w = lstsq(&p, &DVector::from_column_slice(&y[first..]))?;
    Ok(w.iter().copied().collect())
}

/// One second-order section `b(z²−2z+1)/(z²+a₁z+a₂)` of an identified model, with its modal
/// parameters both ways: the kernels' inverse bilinear formulas (eq. 2.8–2.10) and §5.5's
/// z-domain mapping (eq. 5.6–5.8). `None` where a formula has no real value (a negative
/// square-root argument in eq. 2.8; real rather than complex poles in eq. 5.6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SectionFit {
    pub b: f64,
    pub a1: f64,
    pub a2: f64,
    pub bilinear: Option<ModalEstimate>,
    pub corrected: Option<ModalEstimate>,
}

impl Serialize for ModalEstimate {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("ModalEstimate", 4)?;
        st.serialize_field("omega_rad_s", &self.omega)?;
        st.serialize_field("f_hz", &(self.omega / std::f64::consts::TAU))?;
        st.serialize_field("zeta", &self.zeta)?;
        st.serialize_field("modal_constant", &self.modal_constant)?;
        st.end()
    }
}

fn finite_estimate(m: ModalEstimate) -> Option<ModalEstimate> {
    (m.omega.is_finite() && m.omega > 0.0 && m.zeta.is_finite() && m.modal_constant.is_finite())
        .then_some(m)
}

/// Eq. 2.8–2.10, `None` where eq. 2.8's square root has a negative argument (the C40's
/// `sqrt` returns 0 there, and eq. 2.9 then divides by zero: the report's Case 9 spikes).
pub fn bilinear_checked(b: f64, a1: f64, a2: f64, fs: f64) -> Option<ModalEstimate> {
    let r = (1.0 + a1 + a2) / (1.0 - a1 + a2);
    if !(r.is_finite() && r > 0.0) {
        return None;
    }
    finite_estimate(modal_from_section_bilinear(b, a1, a2, fs))
}

/// Eq. 5.6–5.8 (`z = −a₁/2 ± j√(a₂ − a₁²/4)`, `s = f_s ln z`, `ω = |s|`, `ζ = |Re s|/ω`,
/// modal constant by eq. 2.10), `None` unless the poles are a complex pair (`a₂ > a₁²/4`).
pub fn corrected_checked(b: f64, a1: f64, a2: f64, fs: f64) -> Option<ModalEstimate> {
    if !(a1.is_finite() && a2.is_finite() && a2 - a1 * a1 / 4.0 > 0.0) {
        return None;
    }
    finite_estimate(modal_from_section_exact(b, a1, a2, fs))
}

impl SectionFit {
    pub fn new(b: f64, a1: f64, a2: f64, fs: f64) -> SectionFit {
        SectionFit {
            b,
            a1,
            a2,
            bilinear: bilinear_checked(b, a1, a2, fs),
            corrected: corrected_checked(b, a1, a2, fs),
        }
    }
}

/// The §5.5 correction of a kernel's own output: eq. 2.8–2.9 inverted back to the section's
/// `a₁, a₂` (which is eq. 2.5 applied to the kernel's ω and ζ), then eq. 5.6–5.8. This is
/// what the host can do with the two-mode kernels' arrays, which hold ω and ζ but not the
/// weights. `None` for a non-finite or non-positive ω, or poles that are not a complex pair.
pub fn correct_bilinear_estimate(omega: f64, zeta: f64, fs: f64) -> Option<ModalEstimate> {
    if !(omega.is_finite() && omega > 0.0 && zeta.is_finite() && fs > 0.0) {
        return None;
    }
    let den = 4.0 * fs * fs + 4.0 * zeta * omega * fs + omega * omega;
    let a1 = (-8.0 * fs * fs + 2.0 * omega * omega) / den;
    let a2 = (4.0 * fs * fs - 4.0 * zeta * omega * fs + omega * omega) / den;
    // The modal constant is still eq. 2.10's, which the kernel computed already: pass b so
    // that 4b/(1−a₁+a₂) = 1, and let the caller keep the kernel's value.
    let b = (1.0 - a1 + a2) / 4.0;
    corrected_checked(b, a1, a2, fs)
}

/// The modes of a fitted weight vector at identification rate `fs`, ascending in frequency
/// (by the corrected frequency where both have one, else the pole angle).
///
/// One mode: `b = W1, a₁ = −W2, a₂ = −W3` (eq. 2.15). Two modes: the four poles are the
/// roots of the denominator `z⁴ − W1 z³ − W2 z² − W3 z − W4` of eq. 2.17/2.19 (a companion
/// matrix's eigenvalues); each conjugate pair is one section (`a_{i1} = −2 Re p`,
/// `a_{i2} = |p|²`, so `a₁₂` and `a₂₂` are eq. 2.26's two real roots), and the `b`s follow
/// from eq. 2.27 (`b₂ = (a₂₂W5 − W7)/(a₂₂ − a₁₂)`, `b₁ = W5 − b₂`). Real poles are paired
/// with each other (such a "mode" has no complex pair, so no corrected value).
pub fn sections(model: Model, w: &[f64], fs: f64) -> Result<Vec<SectionFit>, BenchError> {
    if w.len() != model.weights() || w.iter().any(|v| !v.is_finite()) {
        return Err(BenchError::Numeric(format!(
            "{} finite weights expected, got {w:?}",
            model.weights()
        )));
    }
    match model {
        Model::Sdof => Ok(vec![SectionFit::new(w[0], -w[1], -w[2], fs)]),
        Model::TwoDof => {
            let mut c = DMatrix::<f64>::zeros(4, 4);
            for (j, wj) in w[..4].iter().enumerate() {
                c[(0, j)] = *wj;
            }
            for i in 1..4 {
                c[(i, i - 1)] = 1.0;
            }
            let mut roots: Vec<nalgebra::Complex<f64>> =
                c.complex_eigenvalues().iter().copied().collect();
            roots.sort_by(|x, y| x.arg().abs().total_cmp(&y.arg().abs()));
            let scale = roots.iter().map(|r| r.norm()).fold(1e-300, f64::max);
            let (mut cplx, mut real): (Vec<_>, Vec<_>) =
                roots.into_iter().partition(|r| r.im.abs() > 1e-12 * scale);
            cplx.retain(|r| r.im > 0.0);
            real.sort_by(|x, y| y.re.total_cmp(&x.re));
            let mut pairs: Vec<(f64, f64)> = cplx
                .iter()
                .map(|p| (-2.0 * p.re, p.norm_sqr()))
                .collect();
            for r in real.chunks(2) {
                if let [x, y] = r {
                    pairs.push((-(x.re + y.re), x.re * y.re));
                }
            }
            if pairs.len() != 2 {
                return Err(BenchError::Numeric(format!(
                    "the denominator of weights {w:?} does not split into two sections"
                )));
            }
            let ((a11, a12), (a21, a22)) = (pairs[0], pairs[1]);
            if (a22 - a12).abs() < 1e-15 {
                return Err(BenchError::Numeric(
                    "the two sections have the same a₂: eq. 2.27 cannot separate b₁ and b₂"
                        .into(),
                ));
            }
            let b2 = (a22 * w[4] - w[6]) / (a22 - a12);
            let b1 = w[4] - b2;
            Ok(vec![
                SectionFit::new(b1, a11, a12, fs),
                SectionFit::new(b2, a21, a22, fs),
            ])
        }
    }
}
