//! The summary: the mean without saturated points, and matching modes to the bench's.

use super::*;

#[test]
fn the_summary_mean_leaves_out_saturated_points() {
    // ζ with a 3.4028e38 point (k = 2100) inside the averaging window (the second half,
    // points 1499…2998): the mean is that of the other values, computed here.
    let (_dir_tmp, _, r, axis, facts, spikes) = designed_sdof("mean-spike");
    let s = host::output::summary(&r, &axis, &facts, None);
    let z = &r.arrays[1];
    let from = z.len() / 2;
    assert!(spikes.iter().any(|&k| k >= from), "a spike in the window");
    let rest: Vec<f64> = (from..z.len()).filter(|k| !spikes.contains(k)).map(|k| z[k] as f64).collect();
    let want = rest.iter().sum::<f64>() / rest.len() as f64;
    let got = s.modes[0].average.zeta.unwrap();
    assert!((got - want).abs() < 1e-9, "mean ζ {got}, want {want}");
}

#[test]
fn two_identified_modes_never_share_a_bench_mode() {
    use c40_loader::host::output::{match_modes, ExpectedMode};
    let mode = |f: f64, w: Option<f64>| ExpectedMode { f_hz: f, f_warped_hz: w, ..ExpectedMode::default() };
    // The beam at 250 Hz: 11 and 50 Hz represented (warped 11.07, 52.0 by the tan law),
    // 178 Hz above the point rate's Nyquist frequency (compared by its true value).
    let tan = |f: f64| 250.0 / std::f64::consts::PI * (std::f64::consts::PI * f / 250.0).tan();
    let beam = [mode(11.0, Some(tan(11.0))), mode(50.0, Some(tan(50.0))), mode(178.0, None)];
    // C40DDOFF.C's 11.2 and 27.1 Hz: the second is nearer 11.07 (16.0) than 52.0 (24.9)
    // but 11.07 goes to the first (0.13 away).
    assert_eq!(match_modes(&[Some(11.2), Some(27.1)], &beam), [Some(0), Some(1)]);
    // Order does not matter, only distance: the closer of two near-11-Hz modes takes it.
    assert_eq!(match_modes(&[Some(11.6), Some(11.1)], &beam), [Some(1), Some(0)]);
    // More identified modes than bench modes: the farther one has none.
    assert_eq!(match_modes(&[Some(11.0), Some(12.0)], &beam[..1]), [Some(0), None]);
    // No mean frequency: no match, and the bench mode stays free for the other.
    assert_eq!(match_modes(&[None, Some(150.0)], &beam), [None, Some(2)]);
}
