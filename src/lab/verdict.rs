//! Did the identification converge? Per mode and parameter (f, ζ, modal constant), the
//! mean of the last 10 % of stored points against what the bench says the kernel should
//! find at its rate, with a tolerance, and a reason when it did not.
//!
//! What "should find" means: the bilinear model of §5.4 reports a mode at the warped
//! frequency 2·fs·tan(π f/fs)/(2π), and its damping formula (2.8)–(2.9) inflates a lightly
//! damped mode's ζ by 2θ/sin 2θ with θ = π f/fs (the beam's ζ₁ note in
//! `c40_peripherals::bench::structure`); the modal constant is compared in the kernel's own
//! units (V/V, the bench's 1/kg times the two sensor gains).
//!
//! The report states no tolerance. These are the project's: the frequency within 5 % (the
//! convergence figure's band, issue #14), the modal constant within 15 % (issue #7's
//! acceptance), ζ within 30 % (Table 5.1 Case 1 reads "an average value of 0.011" for a
//! beam the report puts at ≈ 0.01; a 3000-point NLMS estimate of a 1 % damping scatters by
//! tens of percent from seed to seed).
//!
//! Why not, when not: the estimate is still moving (the mean of the 10 % before the last
//! differs from the last by more than half the tolerance), still drifting (the same test
//! against the 10 % window that ends half-way through the record), or it settled away from the
//! bench's value (a bias: too few points for the kernel's step size, a rate where the
//! model's assumptions fail), or the kernel stored nothing finite.

use c40_loader::host::output::ExpectedMode;
use c40_loader::host::{Quantity, Received};

/// Frequency tolerance (fraction of the warped frequency).
pub const F_TOL: f64 = 0.05;
/// Damping tolerance (fraction of the warped ζ).
pub const ZETA_TOL: f64 = 0.30;
/// Modal-constant tolerance (fraction of the bench's value in V/V).
pub const A_TOL: f64 = 0.15;

/// One parameter's verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// `f`, `ζ`, `modal constant`.
    pub name: &'static str,
    /// Mean of the last 10 % of points (for f: Hz).
    pub got: Option<f64>,
    /// What the bench says the kernel should find.
    pub want: f64,
    pub unit: &'static str,
    pub tolerance: f64,
    pub converged: bool,
    /// Why not, when not converged.
    pub why: Option<String>,
}

/// The verdicts of one identified mode against bench mode `bench` (1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct ModeVerdict {
    pub mode: u8,
    pub bench: usize,
    pub params: Vec<Param>,
}

impl ModeVerdict {
    pub fn converged(&self) -> bool {
        self.params.iter().all(|p| p.converged)
    }
}

fn mean(a: &[f32], from: usize, to: usize, scale: f64) -> Option<f64> {
    // Saturated points (≥ OVERFLOW: the kernel divided by ω = 0) are no estimate.
    let v: Vec<f64> = a.get(from..to)?.iter().map(|&x| x as f64).filter(|x| x.is_finite() && x.abs() < super::figures::OVERFLOW).map(|x| x * scale).collect();
    (!v.is_empty() && v.len() * 2 >= to - from).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn judge(name: &'static str, unit: &'static str, a: Option<&Vec<f32>>, scale: f64, from: usize, want: f64, tol: f64) -> Param {
    let n = a.map_or(0, Vec::len);
    let w = n.saturating_sub(from);
    let got = a.and_then(|a| mean(a, from, n, scale));
    let before = a.and_then(|a| mean(a, from.saturating_sub(w), from, scale));
    // The same-sized window ending half-way through the record: a slow NLMS drift moves
    // too little from one 10 % window to the next to count as moving, but not over half
    // the record (§5.4.2.1's ζ₂ at α₂ 0.015).
    let mid = n / 2;
    let half = (w > 0 && mid >= w && mid < from.saturating_sub(w)).then(|| a.and_then(|a| mean(a, mid - w, mid, scale))).flatten();
    let off = |v: f64| (v - want).abs() / want.abs();
    let converged = got.is_some_and(|g| off(g) <= tol);
    let band = tol / 2.0 * want.abs();
    let why = (!converged).then(|| match (got, before, half) {
        (None, _, _) => "no finite estimate in the last 10 % of points".to_string(),
        (Some(g), Some(b), _) if (g - b).abs() > band => {
            format!("still moving: {b:.4} in the 10 % before, {g:.4} in the last 10 % (more points or a larger α)")
        }
        (Some(g), _, Some(h)) if (g - h).abs() > band => {
            let towards = (g - h).signum() == (want - h).signum();
            format!(
                "still drifting {} the bench's value: {h:.4} half-way through the record (points {}..{}), {g:.4} in the last 10 % ({})",
                if towards { "towards" } else { "away from" },
                mid - w,
                mid - 1,
                if towards { "more points or a larger α" } else { "not a settled bias: the rate or the step size" }
            )
        }
        (Some(g), _, _) => format!(
            "settled {:.0} % {} the bench's value: a bias of the kernel at this rate and step size, not a drift",
            off(g) * 100.0,
            if g > want { "above" } else { "below" }
        ),
    });
    Param { name, got, want, unit, tolerance: tol, converged, why }
}

/// The verdicts of every identified mode that matched a bench mode (`figures.modes`'
/// `bench_mode`), at the kernel's identification rate `fs` (Hz; `TimeAxis::kernel_rate_hz`),
/// averaging from point `from`. On chapter 3's Tustin plant (`tustin`) the kernel should
/// find the modes' own ζ, not the warped one (their frequencies are in `f_warped_hz`).
pub fn judge_modes(received: &Received, figures: &super::Figures, bench: &[ExpectedMode], fs: f64, tustin: bool, from: usize) -> Vec<ModeVerdict> {
    let spec = received.spec();
    let array = |q: Quantity| spec.arrays.iter().position(|a| a.quantity == q).map(|k| &received.arrays[k]);
    figures
        .modes
        .iter()
        .filter_map(|m| {
            let b = &bench[m.bench_mode? - 1];
            let f_want = b.f_warped_hz?;
            let zeta_want = if tustin { b.zeta } else { b.zeta_warped(fs)? };
            let params = vec![
                judge("f", " Hz", array(Quantity::Omega(m.mode)), 1.0 / std::f64::consts::TAU, from, f_want, F_TOL),
                judge("ζ", "", array(Quantity::Zeta(m.mode)), 1.0, from, zeta_want, ZETA_TOL),
                judge("modal constant", " V/V", array(Quantity::ModalConstant(m.mode)), 1.0, from, b.modal_constant_v_per_v, A_TOL),
            ];
            Some(ModeVerdict { mode: m.mode, bench: m.bench_mode?, params })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_parameter_converges_moves_or_is_biased() {
        // Settled on the value: converged.
        let flat = vec![1.0f32; 100];
        let p = judge("A", "", Some(&flat), 1.0, 90, 1.05, 0.15);
        assert!(p.converged && p.why.is_none() && p.got == Some(1.0));
        // A ramp still climbing towards it: not converged, "still moving".
        let ramp: Vec<f32> = (0..100).map(|k| k as f32 / 100.0).collect();
        let p = judge("A", "", Some(&ramp), 1.0, 90, 1.0, 0.05);
        assert!(!p.converged && p.why.as_deref().unwrap().starts_with("still moving: 0.8450"), "{p:?}");
        // Flat but 30 % low: a bias.
        let low = vec![0.7f32; 100];
        let p = judge("A", "", Some(&low), 1.0, 90, 1.0, 0.15);
        assert!(p.why.as_deref().unwrap().starts_with("settled 30 % below"), "{p:?}");
        // A slow drift: each 10 % window moves less than half the tolerance band (0.075)
        // from the one before, but the record's second half moves 0.3 — not "settled".
        let slow: Vec<f32> = (0..100).map(|k| 0.4 + 0.006 * k as f32).collect();
        let p = judge("A", "", Some(&slow), 1.0, 90, 1.5, 0.15);
        let why = p.why.as_deref().unwrap();
        // Half-way window: points 40..49, mean 0.4 + 0.006·44.5 = 0.667; last: 0.4 + 0.006·94.5 = 0.967.
        assert!(!p.converged && why.starts_with("still drifting towards the bench's value: 0.6670 half-way through the record (points 40..49), 0.9670"), "{p:?}");
        // The same drift away from the value.
        let p = judge("A", "", Some(&slow), 1.0, 90, -1.0, 0.15);
        assert!(p.why.as_deref().unwrap().starts_with("still drifting away"), "{p:?}");
        // Nothing finite stored.
        let bad = vec![f32::INFINITY; 100];
        assert!(judge("A", "", Some(&bad), 1.0, 90, 1.0, 0.15).why.unwrap().starts_with("no finite"));
    }
}
