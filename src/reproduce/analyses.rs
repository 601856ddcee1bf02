//! The metrics of a run's own analyses (issue #18's description fields): the off-line least
//! squares on its DM samples (`offline = true`), the response spectrum (`spectrum = true`)
//! and probed globals (`probe`).
//!
//! | name | what |
//! |---|---|
//! | `offline_w{1…7}` | the off-line weights (eq. 3.1, W = pinv(P)·Y): W1–W3 for PCSDOF, W1–W7 for the two-mode kernels |
//! | `offline_f{m}_hz`, `offline_zeta{m}`, `offline_a{m}` | mode m of the fit (m = 1 the lower) by eq. 2.8–2.10 |
//! | `offline_f{m}_corr_hz`, `offline_zeta{m}_corr` | the same mode by §5.5's eq. 5.6–5.8 |
//! | `spectrum_peak{k}_hz` | the response spectrum's highest bin within ±35 % of bench mode k's own frequency (a Tustin plant pulls the second mode down to (fs/π)·atan(π·f/fs), Fig. 3.10's 45 Hz for 52) |
//! | `e_rms` | RMS of the probed global `e` (the kernel's error y − yout, `probe = { symbols = ["e"] }`) over the second half of the ISR exits |

use crate::lab::Outcome;

use super::metrics::Metrics;

/// Half-width of the window `spectrum_peak{k}_hz` looks in, relative to the mode.
pub const PEAK_WINDOW: f64 = 0.35;

/// Whether `name` is one of these metrics.
pub fn known(name: &str) -> bool {
    let n = |prefix: &str, suffix: &str, range: std::ops::RangeInclusive<u32>| {
        name.strip_prefix(prefix).and_then(|r| r.strip_suffix(suffix)).and_then(|k| k.parse::<u32>().ok()).is_some_and(|k| range.contains(&k))
    };
    name == "e_rms"
        || n("offline_w", "", 1..=7)
        || n("offline_f", "_hz", 1..=2)
        || n("offline_zeta", "", 1..=2)
        || n("offline_a", "", 1..=2)
        || n("offline_f", "_corr_hz", 1..=2)
        || n("offline_zeta", "_corr", 1..=2)
        || n("spectrum_peak", "_hz", 1..=3)
}

/// Puts the analyses' metrics of `o` into `m`.
pub(crate) fn measure(o: &Outcome, m: &mut Metrics) {
    if let Some(Ok(off)) = &o.offline {
        for (k, w) in off.weights.iter().enumerate() {
            m.put(format!("offline_w{}", k + 1), Some(*w));
        }
        let mut modes: Vec<_> = off.modes.iter().collect();
        modes.sort_by(|a, b| {
            let f = |s: &&c40_peripherals::identify::SectionFit| s.bilinear.map_or(f64::INFINITY, |e| e.omega);
            f(a).total_cmp(&f(b))
        });
        for (i, s) in modes.iter().enumerate().take(2) {
            let k = i + 1;
            if let Some(e) = s.bilinear {
                m.put(format!("offline_f{k}_hz"), Some(e.omega / std::f64::consts::TAU));
                m.put(format!("offline_zeta{k}"), Some(e.zeta));
                m.put(format!("offline_a{k}"), Some(e.modal_constant));
            }
            if let Some(e) = s.corrected {
                m.put(format!("offline_f{k}_corr_hz"), Some(e.omega / std::f64::consts::TAU));
                m.put(format!("offline_zeta{k}_corr"), Some(e.zeta));
            }
        }
    }
    if let (Some(Ok(sp)), Some(b)) = (&o.spectra, &o.facts.bench) {
        for (k, mode) in b.modes.iter().enumerate().take(3) {
            m.put(format!("spectrum_peak{}_hz", k + 1), peak(&sp.response.f_hz, &sp.response.psd, mode.f_hz));
        }
    }
    if let Some(p) = &o.probes {
        if let Some(j) = p.probes.iter().position(|q| q.name == "e") {
            let fmt = p.probes[j].format;
            let v: Vec<f64> = (p.rows() / 2..p.rows()).map(|i| fmt.value(p.row(i)[j])).filter(|x| x.is_finite()).collect();
            if !v.is_empty() {
                m.put("e_rms", Some((v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()));
            }
        }
    }
}

/// The frequency of the highest bin of `psd` within ±[`PEAK_WINDOW`] of `f_hz`.
fn peak(f: &[f64], psd: &[f64], f_hz: f64) -> Option<f64> {
    let (lo, hi) = (f_hz * (1.0 - PEAK_WINDOW), f_hz * (1.0 + PEAK_WINDOW));
    f.iter().zip(psd).filter(|(x, p)| (lo..=hi).contains(*x) && p.is_finite()).max_by(|a, b| a.1.total_cmp(b.1)).map(|(x, _)| *x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_the_peak_window() {
        for n in ["offline_w7", "offline_f2_hz", "offline_zeta1_corr", "offline_f1_corr_hz", "spectrum_peak3_hz", "e_rms", "offline_a2"] {
            assert!(known(n), "{n}");
        }
        for n in ["offline_w8", "offline_w0", "spectrum_peak4_hz", "offline_f3_hz", "e_mean"] {
            assert!(!known(n), "{n}");
        }
        // Bins 0, 10, …, 100 Hz; the highest within 35 % of 50 Hz (32.5–67.5) is at 40 Hz,
        // not the higher 80 Hz bin outside.
        let f: Vec<f64> = (0..=10).map(|k| k as f64 * 10.0).collect();
        let psd = [0.0, 1.0, 0.0, 0.0, 5.0, 2.0, 3.0, 0.0, 9.0, 0.0, 0.0];
        assert_eq!(peak(&f, &psd, 50.0), Some(40.0));
        assert_eq!(peak(&f, &psd, 1.0), None);
    }
}
