//! The PNG/SVG plots of a designed PCSDOF run (feature `plot`).

use super::*;

#[cfg(feature = "plot")]
#[test]
fn the_frequency_panel_is_in_hz_from_the_dat_rows() {
    let (_dir_tmp, dir, r, axis, facts, _) = designed_sdof("plot-hz");
    let figs = host::plot::figures(&r, &axis, &facts, Some(2700));
    let p = &figs[0].panels[0];
    assert!(p.y_label.contains("Hz"), "{}", p.y_label);
    // SDModPar.dat: ω's 2999 rows (elements 1..3000) first. The panel starts at element 1
    // (the m-file's w(1:…)), so its point j is .dat row j.
    let dat = std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap();
    let rows: Vec<f64> = dat.lines().take(2999).map(|l| l.parse().unwrap()).collect();
    assert_eq!(p.points.len(), rows.len());
    for (j, (&(t, v), w)) in p.points.iter().zip(&rows).enumerate() {
        // %0.5f rounds ω by at most 0.5e-5 rad/s.
        assert!((v - w / std::f64::consts::TAU).abs() <= 0.5e-5 / std::f64::consts::TAU + 1e-12, "row {j}: {v} vs {w}");
        assert_eq!(t, axis.t(j + 1));
    }
    // The reference lines: the bench's 11.3 Hz and its warped value at 4000/12 Hz.
    let fs = 4000.0 / 12.0;
    let warped = 2.0 * fs * (std::f64::consts::PI * 11.3 / fs).tan() / std::f64::consts::TAU;
    let refs: Vec<f64> = p.refs.iter().map(|r| r.1).collect();
    assert_eq!(refs.len(), 2);
    assert!((refs[0] - 11.3).abs() < 1e-12 && (refs[1] - warped).abs() < 1e-9, "{refs:?}");
    // §5.5's corrected overlay is in Hz too: the weights' exact poles are 11.44 Hz.
    let (_, corrected) = &p.overlays[0];
    assert_eq!(corrected.len(), rows.len());
    assert!(corrected.iter().all(|q| (q.1 - 11.44).abs() < 1e-3), "{:?}", &corrected[..3]);
}

#[cfg(feature = "plot")]
#[test]
fn a_damping_spike_is_clipped_and_marked_and_the_reference_stays_in_range() {
    let (_dir_tmp, _, r, axis, facts, spikes) = designed_sdof("plot-spike");
    let figs = host::plot::figures(&r, &axis, &facts, Some(2700));
    let p = &figs[0].panels[1];
    assert_eq!(p.y_label, "ζ (–)");
    let yr = p.y_range();
    assert!(yr.lo.is_finite() && yr.hi.is_finite() && yr.hi - yr.lo < 1.0, "{yr:?}");
    // Every non-spike value (0.011 … 0.013), the bench's ζ and its warped value
    // ζ·2θ/sin 2θ (θ = π f/fs) are inside; the two spikes are counted off scale.
    let theta = std::f64::consts::PI * 11.3 / (4000.0 / 12.0);
    let warped = 0.01 * 2.0 * theta / (2.0 * theta).sin();
    for want in [0.01, warped] {
        assert!(yr.contains(want), "{want} in {yr:?}");
        assert!(p.refs.iter().any(|r| (r.1 - want).abs() < 1e-12), "{:?}", p.refs);
    }
    let rest: Vec<f64> = (1..r.arrays[1].len()).filter(|k| !spikes.contains(k)).map(|k| r.arrays[1][k] as f64).collect();
    assert!(rest.iter().all(|&v| yr.contains(v)));
    assert_eq!((yr.below, yr.above), (0, spikes.len()));
    // The note in the drawn figure, and the modal-constant panel's unit and reference.
    let svg = host::plot::render_svg(&figs[0]).unwrap();
    assert!(svg.contains("2 points off scale"), "the note is drawn");
    assert!(svg.contains("3.4028e38"), "the note names the largest value");
    let a = &figs[0].panels[2];
    assert_eq!(a.y_label, "modal constant (V/V)");
    assert_eq!(a.refs.iter().map(|r| r.1).collect::<Vec<_>>(), [0.305]);
}
