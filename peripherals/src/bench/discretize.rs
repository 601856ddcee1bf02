//! Continuous → discrete conversion of the bench's state-space models.
//!
//! The bench itself only ever uses [`zoh`]: the exact discretization of `ẋ = A x + B w` for an
//! input `w` that is held constant over each step (the shaker drive is generated as a held
//! noise sequence, see `excitation.rs`). For such an input the result is not an approximation:
//! `x((n+1)h) = e^{Ah} x(nh) + (∫₀ʰ e^{Aτ} dτ) B w_n` holds exactly, and it is computed from one
//! matrix exponential of the augmented matrix `[[A, B], [0, 0]]·h` (Van Loan's trick), with
//! nalgebra's scaling-and-squaring Padé `exp`.
//!
//! [`tustin`] (the bilinear transformation of eq. 2.3, MATLAB's `c2dm(...,'tustin')`) is the
//! bench's optional chapter-3 plant (`plant.discretization = tustin`, see `plant.rs`), never
//! its default: the report itself shows (§5.4.2 "Bilinear z-Transformation and Frequency
//! Warping", §5.5) that a Tustin-simulated structure hides the frequency warping that the
//! real, continuous beam shows.

use nalgebra::DMatrix;

use super::BenchError;

/// A continuous-time (or, after conversion, discrete-time) linear state-space model
/// `ẋ = A x + B u`, `y = C x + D u`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

impl StateSpace {
    /// Checks that the four matrices have consistent shapes and finite entries.
    pub fn validate(&self) -> Result<(), BenchError> {
        let n = self.a.nrows();
        if self.a.ncols() != n
            || self.b.nrows() != n
            || self.c.ncols() != n
            || self.d.nrows() != self.c.nrows()
            || self.d.ncols() != self.b.ncols()
        {
            return Err(BenchError::Numeric(format!(
                "state-space shapes do not fit: A {}x{}, B {}x{}, C {}x{}, D {}x{}",
                self.a.nrows(),
                self.a.ncols(),
                self.b.nrows(),
                self.b.ncols(),
                self.c.nrows(),
                self.c.ncols(),
                self.d.nrows(),
                self.d.ncols()
            )));
        }
        for m in [&self.a, &self.b, &self.c, &self.d] {
            if m.iter().any(|v| !v.is_finite()) {
                return Err(BenchError::Numeric(
                    "state-space model has a non-finite entry".into(),
                ));
            }
        }
        Ok(())
    }

    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Continuous transfer matrix `C (sI − A)⁻¹ B + D` at the complex frequency `s`.
    pub fn transfer_continuous(
        &self,
        s: nalgebra::Complex<f64>,
    ) -> Result<DMatrix<nalgebra::Complex<f64>>, BenchError> {
        let n = self.order();
        let ac = self.a.map(|v| nalgebra::Complex::new(v, 0.0));
        let si = DMatrix::<nalgebra::Complex<f64>>::identity(n, n) * s;
        let lu = (si - ac).lu();
        let bc = self.b.map(|v| nalgebra::Complex::new(v, 0.0));
        let x = lu
            .solve(&bc)
            .ok_or_else(|| BenchError::Numeric(format!("sI − A is singular at s = {s}")))?;
        let cc = self.c.map(|v| nalgebra::Complex::new(v, 0.0));
        let dc = self.d.map(|v| nalgebra::Complex::new(v, 0.0));
        Ok(cc * x + dc)
    }
}

/// Matrix exponential `e^M`, refusing non-finite input (nalgebra's Padé solver would panic on
/// a singular denominator, which only a NaN/∞ entry can produce).
pub fn expm(m: &DMatrix<f64>) -> Result<DMatrix<f64>, BenchError> {
    if m.nrows() != m.ncols() {
        return Err(BenchError::Numeric("expm of a non-square matrix".into()));
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(BenchError::Numeric(
            "expm of a matrix with a non-finite entry".into(),
        ));
    }
    // ‖A h‖ this large means a step astronomically long for the dynamics (a nonsensical rate
    // or frequency): refuse it rather than let the Padé solve meet an overflow.
    let norm = m.abs().row_sum().max();
    if norm > 1e12 {
        return Err(BenchError::Numeric(format!(
            "expm: ‖M‖₁ = {norm:e} is beyond any sensible step × dynamics"
        )));
    }
    let e = m.exp();
    if e.iter().any(|v| !v.is_finite()) {
        return Err(BenchError::Numeric("expm overflowed".into()));
    }
    Ok(e)
}

/// Exact zero-order-hold discretization with step `h` (seconds): returns `(Φ, Γ)` with
/// `Φ = e^{A h}` and `Γ = ∫₀ʰ e^{A τ} dτ · B`, from `exp([[A, B], [0, 0]] h)`.
pub fn zoh(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    h: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), BenchError> {
    let n = a.nrows();
    let m = b.ncols();
    if !(h.is_finite() && h > 0.0) {
        return Err(BenchError::Numeric(format!("step {h} s is not positive")));
    }
    if a.ncols() != n || b.nrows() != n {
        return Err(BenchError::Numeric("zoh: A and B shapes do not fit".into()));
    }
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * h));
    let e = expm(&aug)?;
    Ok((
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, m)).into_owned(),
    ))
}

/// Bilinear (Tustin) transformation `s = (2/T)(z−1)/(z+1)` (eq. 2.3) of a state-space model,
/// without pre-warping, as MATLAB's `c2dm(A,B,C,D,T,'tustin')` does. The state coordinates of
/// the result differ from MATLAB's (which splits √T between B and C), the transfer function is
/// the same: `Ad = (I − AT/2)⁻¹(I + AT/2)`, `Bd = (I − AT/2)⁻¹ B T`, `Cd = C (I − AT/2)⁻¹`,
/// `Dd = D + C (I − AT/2)⁻¹ B T/2`.
///
pub fn tustin(ss: &StateSpace, t: f64) -> Result<StateSpace, BenchError> {
    ss.validate()?;
    if !(t.is_finite() && t > 0.0) {
        return Err(BenchError::Numeric(format!(
            "sampling period {t} s is not positive"
        )));
    }
    let n = ss.order();
    let i = DMatrix::<f64>::identity(n, n);
    let minus = &i - &ss.a * (t / 2.0);
    let e = minus
        .try_inverse()
        .ok_or_else(|| BenchError::Numeric("I − AT/2 is singular".into()))?;
    let ad = &e * (&i + &ss.a * (t / 2.0));
    let bd = &e * &ss.b * t;
    let cd = &ss.c * &e;
    let dd = &ss.d + &ss.c * &e * &ss.b * (t / 2.0);
    Ok(StateSpace {
        a: ad,
        b: bd,
        c: cd,
        d: dd,
    })
}

/// Simulates a discrete state-space model from rest (MATLAB's `dlsim`) for a single-input
/// sequence; returns the output rows `y[k]` (one `Vec` per output). Test helper.
pub fn dlsim_siso_input(ss: &StateSpace, input_col: usize, u: &[f64]) -> Vec<Vec<f64>> {
    let n = ss.order();
    let p = ss.c.nrows();
    let mut x = nalgebra::DVector::<f64>::zeros(n);
    let bcol = ss.b.column(input_col).into_owned();
    let dcol = ss.d.column(input_col).into_owned();
    let mut out = vec![Vec::with_capacity(u.len()); p];
    for &uk in u {
        let y = &ss.c * &x + &dcol * uk;
        for (o, v) in out.iter_mut().zip(y.iter()) {
            o.push(*v);
        }
        x = &ss.a * &x + &bcol * uk;
    }
    out
}

/// Stationary state covariance `P = Φ P Φᵀ + Γ Γᵀ` of a stable discrete system driven by unit
/// white noise, by the doubling iteration (`Pₖ₊₁ = Pₖ + Φ_k Pₖ Φ_kᵀ`, `Φₖ₊₁ = Φ_k²`), which
/// needs only ~log₂(settling steps) iterations even for the lightly damped structures here
/// (ζ = 0.004 at 16 kHz settles in ~10⁵ steps: ~17 doublings, plus margin).
pub fn stationary_covariance(
    phi: &DMatrix<f64>,
    gamma: &DMatrix<f64>,
) -> Result<DMatrix<f64>, BenchError> {
    stationary_covariance_of(phi, gamma * gamma.transpose())
}

/// [`stationary_covariance`] from the noise covariance `Q = Γ Γᵀ` itself.
pub fn stationary_covariance_of(
    phi: &DMatrix<f64>,
    q: DMatrix<f64>,
) -> Result<DMatrix<f64>, BenchError> {
    let mut p = q;
    let mut a = phi.clone();
    // Converged once Φ^(2^j) has decayed to nothing (doubly exponential for a stable Φ: 64
    // doublings cover 2^64 steps); an unstable Φ blows up instead.
    for _ in 0..64 {
        if p.iter().chain(a.iter()).any(|v| !v.is_finite()) {
            break;
        }
        if a.amax() < 1e-200 {
            return Ok((&p + p.transpose()) * 0.5);
        }
        p = &p + &a * &p * a.transpose();
        a = &a * &a;
    }
    Err(BenchError::Numeric(
        "the discretized bench is not stable: no stationary state exists".into(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Taylor-series reference for the matrix exponential (small norms only).
    fn expm_taylor(m: &DMatrix<f64>) -> DMatrix<f64> {
        let n = m.nrows();
        let mut s = 0u32;
        let mut norm = m.abs().row_sum().max();
        while norm > 0.25 {
            norm /= 2.0;
            s += 1;
        }
        let a = m / 2f64.powi(s as i32);
        let mut term = DMatrix::<f64>::identity(n, n);
        let mut sum = term.clone();
        for k in 1..30 {
            term = &term * &a / k as f64;
            sum += &term;
        }
        for _ in 0..s {
            sum = &sum * &sum;
        }
        sum
    }

    #[test]
    fn expm_matches_taylor_and_rotation() {
        let w: f64 = 2.0 * std::f64::consts::PI * 11.0;
        let z = 0.01;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w, -2.0 * z * w]);
        for h in [1e-4, 1.0 / 4000.0, 0.01, 0.3] {
            let e1 = expm(&(&a * h)).unwrap();
            let e2 = expm_taylor(&(&a * h));
            assert!((&e1 - &e2).amax() < 1e-10 * e2.amax().max(1.0), "h={h}");
        }
        // Undamped oscillator: a pure rotation.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let e = expm(&(a * 0.7)).unwrap();
        assert!((e[(0, 0)] - 0.7f64.cos()).abs() < 1e-14);
        assert!((e[(0, 1)] - 0.7f64.sin()).abs() < 1e-14);
    }

    #[test]
    fn zoh_of_integrator_and_first_order() {
        // ẋ = −a x + a w: Φ = e^{−ah}, Γ = 1 − e^{−ah}.
        let a = DMatrix::from_element(1, 1, -3.0);
        let b = DMatrix::from_element(1, 1, 3.0);
        let (phi, gamma) = zoh(&a, &b, 0.1).unwrap();
        assert!((phi[(0, 0)] - (-0.3f64).exp()).abs() < 1e-15);
        assert!((gamma[(0, 0)] - (1.0 - (-0.3f64).exp())).abs() < 1e-15);
    }

    #[test]
    fn non_finite_input_is_an_error_not_a_panic() {
        let a = DMatrix::from_element(2, 2, f64::NAN);
        assert!(expm(&a).is_err());
        let b = DMatrix::from_element(2, 1, 1.0);
        assert!(zoh(&a, &b, 0.1).is_err());
        assert!(zoh(&DMatrix::zeros(2, 2), &b, 0.0).is_err());
    }

    #[test]
    fn stationary_covariance_scalar() {
        // x' = φ x + γ w: P = γ²/(1−φ²).
        let phi = DMatrix::from_element(1, 1, 0.9);
        let gamma = DMatrix::from_element(1, 1, 0.5);
        let p = stationary_covariance(&phi, &gamma).unwrap();
        assert!((p[(0, 0)] - 0.25 / (1.0 - 0.81)).abs() < 1e-12);
        let unstable = DMatrix::from_element(1, 1, 1.01);
        assert!(stationary_covariance(&unstable, &gamma).is_err());
    }
}
