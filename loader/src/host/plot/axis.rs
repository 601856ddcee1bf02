//! The y range of a panel, chosen so that a few wild values do not flatten the rest.
//!
//! Why: the seed kernels' damping formula divides by ω (C40SDOF.C's
//! `zeta = 2*fs*(1-a2)/(omega*(1-a1+a2))`), so a point where the weights give ω = 0 stores
//! the C40's saturated float, ±3.4028·10³⁸ (SPRU063 §4.3: the largest single-precision
//! value). One such point in 3000 scaled the whole damping axis to 10³⁸ and drew the real
//! values as a flat line at 0.
//!
//! The rule, in order:
//! 1. values of magnitude ≥ [`SATURATED`] (the overflow class; also ±∞) never set the range;
//! 2. robust panels take the core from the 1st to the 99th percentile (nearest rank) of the
//!    rest and keep every value within [`KEEP_SPANS`] core widths of it — an initial
//!    transient that is part of the story stays in view, a spike 10⁶ core widths away does
//!    not; other panels keep all of the rest;
//! 3. the reference values (the bench's true and warped values) are always inside;
//! 4. 5 % padding each side (a flat line gets ±5 % of its magnitude, or ±1 at 0).
//!
//! Values outside the range are counted (`below`, `above`) and drawn as markers on the
//! axis edge with a note, instead of being plotted.

/// (Defined with the summary, which needs it without the `plot` feature.)
pub use crate::host::output::SATURATED;
/// Core widths beyond the 1st–99th percentile core within which values stay in range.
pub const KEEP_SPANS: f64 = 2.0;
/// Padding each side, as a fraction of the range.
pub const PAD: f64 = 0.05;

/// A panel's y range and what falls outside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRange {
    pub lo: f64,
    pub hi: f64,
    /// Values below `lo` (including −∞) and above `hi` (including +∞); NaN is neither.
    pub below: usize,
    pub above: usize,
}

impl AxisRange {
    pub fn off_scale(&self) -> usize {
        self.below + self.above
    }

    pub fn contains(&self, v: f64) -> bool {
        v >= self.lo && v <= self.hi
    }
}

/// Nearest-rank quantile of sorted, non-empty values.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let rank = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len());
    sorted[rank - 1]
}

/// The y range of `values` with `refs` inside it (see the module doc); `robust` selects the
/// percentile core.
pub fn y_range(values: &[f64], refs: &[f64], robust: bool) -> AxisRange {
    let mut data: Vec<f64> = values.iter().copied().filter(|v| v.abs() < SATURATED).collect();
    data.sort_by(f64::total_cmp);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    if let (Some(&first), Some(&last)) = (data.first(), data.last()) {
        (lo, hi) = (first, last);
        if robust {
            let (c0, c1) = (quantile(&data, 0.01), quantile(&data, 0.99));
            let width = c1 - c0;
            let (keep0, keep1) = (c0 - KEEP_SPANS * width, c1 + KEEP_SPANS * width);
            // The most extreme values still within reach of the core (the core's own ends
            // when the core has no width).
            lo = data.iter().copied().find(|&v| v >= keep0).unwrap_or(c0);
            hi = data.iter().rev().copied().find(|&v| v <= keep1).unwrap_or(c1);
        }
    }
    for &r in refs.iter().filter(|r| r.abs() < SATURATED) {
        lo = lo.min(r);
        hi = hi.max(r);
    }
    if lo > hi {
        (lo, hi) = (-1.0, 1.0);
    } else if hi - lo <= 1e-12 * hi.abs().max(lo.abs()) {
        let pad = if hi == 0.0 { 1.0 } else { hi.abs() * PAD };
        (lo, hi) = (lo - pad, hi + pad);
    } else {
        let pad = (hi - lo) * PAD;
        (lo, hi) = (lo - pad, hi + pad);
    }
    let below = values.iter().filter(|&&v| v < lo).count();
    let above = values.iter().filter(|&&v| v > hi).count();
    AxisRange { lo, hi, below, above }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPIKE: f64 = 3.4028234663852886e38; // f32::MAX as the host reads it

    #[test]
    fn a_saturated_spike_is_off_scale_and_the_rest_sets_the_range() {
        // 300 damping values 0.010 … 0.0129 and two ω = 0 spikes.
        let mut v: Vec<f64> = (0..300).map(|k| 0.010 + k as f64 * 1e-5).collect();
        v[100] = SPIKE;
        v[200] = -SPIKE;
        let r = y_range(&v, &[], true);
        let (min, max) = (0.010, 0.010 + 299.0 * 1e-5);
        // The non-spike data span [min, max] (minus two replaced points, which are inside);
        // padding is 5 % of that span each side.
        let pad = (max - min) * PAD;
        assert!((r.lo - (min - pad)).abs() < 1e-15 && (r.hi - (max + pad)).abs() < 1e-15, "{r:?}");
        assert_eq!((r.below, r.above), (1, 1));
        // The same without the robust core: the spikes still never set the range.
        assert_eq!(y_range(&v, &[], false), r);
    }

    #[test]
    fn far_outliers_below_the_saturation_are_clipped_only_on_robust_panels() {
        // 1000 values in [1, 2) plus 5 at 1e6: more than KEEP_SPANS core widths away.
        let mut v: Vec<f64> = (0..1000).map(|k| 1.0 + k as f64 / 1000.0).collect();
        v.extend([1e6; 5]);
        let r = y_range(&v, &[], true);
        let span = 0.999;
        assert!((r.hi - (1.999 + PAD * span)).abs() < 1e-12 && (r.lo - (1.0 - PAD * span)).abs() < 1e-12, "{r:?}");
        assert_eq!((r.below, r.above), (0, 5));
        let full = y_range(&v, &[], false);
        assert_eq!(full.off_scale(), 0);
        assert!(full.hi >= 1e6);
    }

    #[test]
    fn a_transient_within_reach_of_the_core_stays_in_view() {
        // A frequency climbing from 0 to 11 Hz over the first 20 of 1000 points: the core
        // (1st–99th percentile) starts near 11·10/20, and 0 is within two core widths.
        let v: Vec<f64> = (0..1000).map(|k| if k < 20 { 11.0 * k as f64 / 20.0 } else { 11.0 + (k % 7) as f64 * 0.01 }).collect();
        let r = y_range(&v, &[], true);
        assert_eq!(r.off_scale(), 0, "{r:?}");
        let (min, max) = (0.0, 11.06);
        assert!((r.lo - (min - PAD * (max - min))).abs() < 1e-12, "{r:?}");
    }

    #[test]
    fn references_are_inside_the_range() {
        let v = [0.29, 0.30, 0.31];
        let r = y_range(&v, &[0.01, 0.0102], true);
        // lo..hi spans 0.01..0.31 before padding.
        assert!((r.lo - (0.01 - PAD * 0.30)).abs() < 1e-15 && (r.hi - (0.31 + PAD * 0.30)).abs() < 1e-15, "{r:?}");
        assert!(r.contains(0.01) && r.contains(0.0102));
        // A reference at the saturation is ignored, not an axis to 10^38.
        assert!(y_range(&v, &[SPIKE], true).hi < 1.0);
    }

    #[test]
    fn degenerate_inputs_give_a_finite_nonempty_range() {
        let r = y_range(&[], &[], true);
        assert_eq!((r.lo, r.hi), (-1.0, 1.0));
        let r = y_range(&[f64::NAN, f64::INFINITY, SPIKE], &[], true);
        assert_eq!((r.lo, r.hi, r.below, r.above), (-1.0, 1.0, 0, 2));
        let r = y_range(&[2.0; 10], &[], true);
        assert_eq!((r.lo, r.hi), (2.0 - 2.0 * PAD, 2.0 + 2.0 * PAD));
        let r = y_range(&[0.0; 10], &[], true);
        assert_eq!((r.lo, r.hi), (-1.0, 1.0));
    }
}
