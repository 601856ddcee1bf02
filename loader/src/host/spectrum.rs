//! Spectra of the response and the excitation, as the report shows them (Figs 3.10, 5.3, 5.4,
//! 5.27: the FFT of the response, with its modes): Welch's averaged periodogram (Hann
//! window, 50 % overlap, one-sided power spectral density in V²/Hz) of the signals the
//! kernel identifies from — the DM's samples decimated to the kernel's rate — through
//! `realfft` (a real-input wrapper of `rustfft`).
//!
//! The marks tell the bench's modes apart from where a method puts them (§5.4's warping):
//! the structure's own frequency `f`; `(fs/π)·tan(πf/fs)`, where the kernels' bilinear
//! formulas (eq. 2.8) report a sampled continuous mode; and, for chapter 3's Tustin plant,
//! `(fs/π)·atan(πf/fs)`, where that plant's spectrum peaks (eq. 5.1: Fig. 3.10's second mode
//! "around 45 Hz instead of the expected 52 Hz" at 200 Hz).

use std::fmt::Write as _;

use realfft::RealFftPlanner;

/// One-sided PSD estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies (Hz), 0 … fs/2.
    pub f_hz: Vec<f64>,
    /// V²/Hz per bin.
    pub psd: Vec<f64>,
    /// Segments averaged.
    pub segments: usize,
    pub segment_len: usize,
}

/// Welch's PSD of `x` at rate `fs`: segments of `len` (rounded down to a power of two ≤
/// x.len(); `None`: the largest ≤ min(4096, x.len()/4), i.e. at least 7 averaged segments),
/// Hann window, 50 % overlap, mean removed per segment. `None` for fewer than 16 samples.
pub fn welch(x: &[f64], fs: f64, len: Option<usize>) -> Option<Psd> {
    if x.len() < 16 || !(fs.is_finite() && fs > 0.0) {
        return None;
    }
    let mut l = len.unwrap_or((x.len() / 4).clamp(16, 4096)).min(x.len());
    l = 1 << (usize::BITS - 1 - l.leading_zeros());
    let hop = l / 2;
    let window: Vec<f64> = (0..l)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / l as f64).cos())
        .collect();
    let wss: f64 = window.iter().map(|w| w * w).sum();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(l);
    let mut input = fft.make_input_vec();
    let mut spec = fft.make_output_vec();
    let mut acc = vec![0.0; l / 2 + 1];
    let mut segments = 0;
    let mut start = 0;
    while start + l <= x.len() {
        let seg = &x[start..start + l];
        let mean = seg.iter().sum::<f64>() / l as f64;
        for ((d, s), w) in input.iter_mut().zip(seg).zip(&window) {
            *d = (s - mean) * w;
        }
        fft.process(&mut input, &mut spec).ok()?;
        for (a, c) in acc.iter_mut().zip(&spec) {
            *a += c.norm_sqr();
        }
        segments += 1;
        start += hop;
    }
    let scale = 1.0 / (fs * wss * segments as f64);
    let psd = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || k == l / 2 { 1.0 } else { 2.0 };
            a * scale * one_sided
        })
        .collect();
    Some(Psd {
        f_hz: (0..=l / 2).map(|k| k as f64 * fs / l as f64).collect(),
        psd,
        segments,
        segment_len: l,
    })
}

/// A labelled frequency to mark on the spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Mark {
    pub label: String,
    pub f_hz: f64,
}

/// The marks for modes `(f, plant is Tustin)` at kernel rate `fs` (see the module doc);
/// frequencies at or above fs/2 are left out.
pub fn marks(modes: &[f64], fs: f64, tustin: bool) -> Vec<Mark> {
    let mut v = Vec::new();
    let pi = std::f64::consts::PI;
    for (i, &f) in modes.iter().enumerate() {
        if f >= fs / 2.0 {
            continue;
        }
        v.push(Mark { label: format!("mode {} true {f:.2} Hz", i + 1), f_hz: f });
        let bil = fs / pi * (pi * f / fs).tan();
        if bil < fs / 2.0 {
            v.push(Mark { label: format!("mode {} bilinear {bil:.2} Hz", i + 1), f_hz: bil });
        }
        if tustin {
            let t = fs / pi * (pi * f / fs).atan();
            v.push(Mark { label: format!("mode {} Tustin plant {t:.2} Hz", i + 1), f_hz: t });
        }
    }
    v
}

/// The spectrum CSV: `f_hz,response_v2_per_hz,excitation_v2_per_hz,response_db,excitation_db`
/// (dB re 1 V²/Hz), then `# mark` comment lines.
pub fn format_csv(resp: &Psd, exc: &Psd, marks: &[Mark]) -> String {
    let db = |p: f64| 10.0 * p.max(1e-300).log10();
    let mut s = String::from("f_hz,response_v2_per_hz,excitation_v2_per_hz,response_db,excitation_db\n");
    for k in 0..resp.f_hz.len().min(exc.f_hz.len()) {
        let _ = writeln!(s, "{},{},{},{},{}", resp.f_hz[k], resp.psd[k], exc.psd[k], db(resp.psd[k]), db(exc.psd[k]));
    }
    for m in marks {
        let _ = writeln!(s, "# mark,{},{}", m.f_hz, m.label);
    }
    s
}

/// The spectrum figure: response and excitation in dB against frequency, modes marked.
#[cfg(feature = "plot")]
pub fn figure(resp: &Psd, exc: &Psd, marks: &[Mark], title: &str) -> super::plot::Figure {
    use super::plot::{Figure, Panel};
    let db = |p: &Psd| -> Vec<(f64, f64)> {
        p.f_hz.iter().zip(&p.psd).map(|(f, v)| (*f, 10.0 * v.max(1e-300).log10())).collect()
    };
    let panel = |name: &str, p: &Psd| {
        let mut pl = Panel::line(format!("{name} PSD (Welch, {} segments of {})", p.segments, p.segment_len), "dB re 1 V²/Hz".into(), db(p));
        pl.x_label = "frequency (Hz)".into();
        pl.marks = marks.iter().map(|m| (m.label.clone(), m.f_hz)).collect();
        pl
    };
    Figure {
        stem: "spectrum".into(),
        title: title.to_string(),
        panels: vec![panel("response (ch0)", resp), panel("excitation (ch1)", exc)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_peaks_at_its_bin_and_the_psd_integrates_to_the_variance() {
        let fs = 128.0;
        let n = 8192;
        // 12.5 Hz, amplitude 0.3 V: variance 0.045 V²; plus a small 40 Hz tone.
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                0.3 * (2.0 * std::f64::consts::PI * 12.5 * t).sin() + 0.01 * (2.0 * std::f64::consts::PI * 40.0 * t).cos()
            })
            .collect();
        let p = welch(&x, fs, Some(1024)).unwrap();
        assert_eq!(p.segment_len, 1024);
        assert_eq!(p.segments, (n - 1024) / 512 + 1);
        let k = (0..p.psd.len()).max_by(|&a, &b| p.psd[a].total_cmp(&p.psd[b])).unwrap();
        assert!((p.f_hz[k] - 12.5).abs() < 1e-9, "{}", p.f_hz[k]);
        let df = fs / 1024.0;
        let var: f64 = x.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let integral: f64 = p.psd.iter().sum::<f64>() * df;
        assert!((integral - var).abs() < 0.01 * var, "{integral} vs {var}");
        assert!(welch(&x[..10], fs, None).is_none());
    }

    #[test]
    fn marks_follow_eq_5_1() {
        let m = marks(&[51.86, 150.0], 200.0, true);
        // The second mode's Tustin-plant peak is Fig. 3.10's "around 45 Hz" (§5.4: "44 Hz"),
        // read off a plot.
        let t = m.iter().find(|m| m.label.contains("Tustin")).unwrap().f_hz;
        assert!((t - 200.0 / std::f64::consts::PI * (std::f64::consts::PI * 51.86 / 200.0).atan()).abs() < 1e-12);
        assert!((43.0..46.0).contains(&t), "{t}");
        assert!(m.iter().all(|m| m.f_hz < 100.0));
    }
}
