//! The ranges of every field of a [`BenchConfig`], checked as a whole before a run starts
//! (issue #20: a bad value used to surface only when the emulated DM opened the bench, and
//! 50,000 beam modes asked for an 80 GB state matrix).
//!
//! Each message names the field by its JSON key path, as `--bench-set` and `--bench-config`
//! spell it (`structure.modes.3.freq_hz`), and the allowed range. The bounds are the
//! physical or numerical sense of each field, not the report's values:
//! - counts bound the state order (two states per mode plus the drive filter's ≤ 10), so the
//!   discretization's matrices stay small (64 modes: 138 states, 150 KB per matrix);
//! - frequencies stay below 100 kHz (the DM samples at ≤ 48 kHz, §4.1.4; the oversampled
//!   internal grid at ≤ 64 × that), damping ratios in (0, 1) (an underdamped, stable mode);
//! - volts stay within ±10 V (the ICP conditioner's output span, §5.1.6) and gains within
//!   ±1000 V per unit, forces within 10 kN (the LMT-50 shaker is rated 50 lbf, §5.1.3).

use super::{BenchConfig, BenchError, StructureConfig};

/// Largest number of modes in a beam (modal) model.
pub const MAX_MODES: usize = 64;
/// Highest modal frequency, Hz.
pub const MAX_FREQ_HZ: f64 = 1e5;
/// Largest |value| of a sensitivity (V per unit).
pub const MAX_GAIN: f64 = 1e3;
/// Largest |voltage| of an offset, noise or hum amplitude (V).
pub const MAX_VOLTS: f64 = 10.0;
/// Largest RMS shaker force (N).
pub const MAX_FORCE_N: f64 = 1e4;

/// A number as a message shows it: Rust's shortest round-trip text, in exponent form
/// beyond 1e15 and below 1e-9 (`1e308`, not a line of 309 digits).
pub fn shown(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-9..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn bad(key: &str, v: impl std::fmt::Display, range: &str) -> BenchError {
    BenchError::Config(format!("`{key}` = {v}: must be {range}"))
}

fn within(key: &str, v: f64, lo: f64, hi: f64, open_lo: bool, unit: &str) -> Result<(), BenchError> {
    let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
    if ok {
        return Ok(());
    }
    let l = if open_lo { "(" } else { "[" };
    Err(bad(key, shown(v), &format!("in {l}{lo}, {hi}]{unit}")))
}

fn nonzero(key: &str, v: f64, max: f64, unit: &str) -> Result<(), BenchError> {
    if v.is_finite() && v != 0.0 && v.abs() <= max {
        return Ok(());
    }
    Err(bad(key, shown(v), &format!("non-zero and within ±{max}{unit}")))
}

fn mode(key: &str, f: f64, zeta: f64) -> Result<(), BenchError> {
    within(&format!("{key}freq_hz"), f, 0.0, MAX_FREQ_HZ, true, " Hz")?;
    if !(zeta.is_finite() && zeta > 0.0 && zeta < 1.0) {
        return Err(bad(&format!("{key}zeta"), shown(zeta), "in (0, 1) (an underdamped, stable mode)"));
    }
    Ok(())
}

fn structure(s: &StructureConfig) -> Result<(), BenchError> {
    match s {
        StructureConfig::Sdof(c) => {
            mode("structure.", c.freq_hz, c.zeta)?;
            nonzero("structure.modal_constant", c.modal_constant, 1e6, " 1/kg")
        }
        StructureConfig::TwoDof(t) => {
            for (k, v) in [("m1", t.m1), ("m2", t.m2)] {
                within(&format!("structure.{k}"), v, 0.0, 1e6, true, " kg")?;
            }
            for (k, v) in [("k1", t.k1), ("k2", t.k2)] {
                within(&format!("structure.{k}"), v, 0.0, 1e12, true, " N/m")?;
            }
            within("structure.damping_beta", t.damping_beta, 0.0, 1.0, true, " s")
        }
        StructureConfig::Beam(b) => {
            if b.modes.is_empty() || b.modes.len() > MAX_MODES {
                return Err(bad("structure.modes", format!("a list of {}", b.modes.len()), &format!("1 to {MAX_MODES} modes")));
            }
            for (i, m) in b.modes.iter().enumerate() {
                let key = format!("structure.modes.{i}.");
                mode(&key, m.freq_hz, m.zeta)?;
                for (j, v) in m.shape.iter().enumerate() {
                    within(&format!("{key}shape.{j}"), *v, -1e6, 1e6, false, " 1/√kg")?;
                }
            }
            Ok(())
        }
    }
}

/// Checks every field of `cfg` for a DM rate of `fs` Hz (the cutoff must lie below the
/// internal Nyquist frequency `fs · oversample / 2`). `cfg.input` and the recordings are
/// checked where they are opened.
pub fn check(cfg: &BenchConfig, fs: f64) -> Result<(), BenchError> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(BenchError::Config(format!("DM sample rate {fs} Hz must be > 0")));
    }
    structure(&cfg.structure)?;
    let n = match cfg.structure {
        StructureConfig::Sdof(_) => 1,
        _ => 2,
    };
    for (key, p) in [("excitation_point", cfg.excitation_point), ("response_point", cfg.response_point)] {
        if let Some(p) = p {
            if p == 0 || p > n {
                return Err(bad(key, p, &format!("a point of this structure, 1..={n}")));
            }
        }
    }
    if !(1..=64).contains(&cfg.oversample) {
        return Err(bad("oversample", cfg.oversample, "1..=64 (internal steps per DM sample)"));
    }
    let e = &cfg.excitation;
    within("excitation.force_rms_n", e.force_rms_n, 0.0, MAX_FORCE_N, false, " N")?;
    if !(1..=10).contains(&e.filter_order) {
        return Err(bad("excitation.filter_order", e.filter_order, "1..=10 (Butterworth order)"));
    }
    if let Some(fc) = e.cutoff_hz {
        let nyq = fs * f64::from(cfg.oversample) / 2.0;
        if !(fc.is_finite() && fc > 0.0 && fc < nyq) {
            return Err(bad(
                "excitation.cutoff_hz",
                fc,
                &format!("> 0 and below the internal Nyquist frequency {nyq} Hz (DM rate {fs} Hz × oversample {} / 2), or null for no filter", cfg.oversample),
            ));
        }
    }
    let s = &cfg.sensors;
    nonzero("sensors.accel_v_per_ms2", s.accel_v_per_ms2, MAX_GAIN, " V/(m/s²)")?;
    nonzero("sensors.force_v_per_n", s.force_v_per_n, MAX_GAIN, " V/N")?;
    for ch in 0..2 {
        within(&format!("sensors.noise_rms_v.{ch}"), s.noise_rms_v[ch], 0.0, MAX_VOLTS, false, " V")?;
        within(&format!("sensors.offset_v.{ch}"), s.offset_v[ch], -MAX_VOLTS, MAX_VOLTS, false, " V")?;
        within(&format!("sensors.hum.amplitude_v.{ch}"), s.hum.amplitude_v[ch], -MAX_VOLTS, MAX_VOLTS, false, " V")?;
        within(&format!("sensors.hum.phase_deg.{ch}"), s.hum.phase_deg[ch], -360.0, 360.0, false, "°")?;
    }
    within("sensors.hum.freq_hz", s.hum.freq_hz, 0.0, MAX_FREQ_HZ, false, " Hz")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::structure::{BeamConfig, BeamMode};

    #[test]
    fn every_range_names_its_key() {
        let ok = BenchConfig::default();
        check(&ok, 4000.0).unwrap();
        let with = |f: &dyn Fn(&mut BenchConfig)| {
            let mut c = BenchConfig::default();
            f(&mut c);
            check(&c, 4000.0).unwrap_err().to_string()
        };
        let e = with(&|c| c.excitation.force_rms_n = -1.0);
        assert!(e.contains("`excitation.force_rms_n` = -1: must be in [0, 10000] N"), "{e}");
        let e = with(&|c| c.excitation.cutoff_hz = Some(9000.0));
        assert!(e.contains("`excitation.cutoff_hz` = 9000") && e.contains("8000 Hz"), "{e}");
        let e = with(&|c| c.excitation.filter_order = 0);
        assert!(e.contains("`excitation.filter_order` = 0: must be 1..=10"), "{e}");
        let e = with(&|c| c.oversample = 0);
        assert!(e.contains("`oversample` = 0"), "{e}");
        let e = with(&|c| c.sensors.noise_rms_v[1] = f64::NAN);
        assert!(e.contains("`sensors.noise_rms_v.1` = NaN"), "{e}");
        // A huge value is shown in exponent form, not as 309 digits.
        let e = with(&|c| c.excitation.force_rms_n = 1e308);
        assert!(e.contains("`excitation.force_rms_n` = 1e308: must be in [0, 10000] N"), "{e}");
        assert_eq!((shown(0.5), shown(-1.0), shown(1e-300), shown(0.0), shown(f64::INFINITY)), ("0.5".into(), "-1".into(), "1e-300".into(), "0".into(), "inf".into()));
        let e = with(&|c| c.sensors.force_v_per_n = 0.0);
        assert!(e.contains("`sensors.force_v_per_n` = 0: must be non-zero"), "{e}");
        let e = with(&|c| c.response_point = Some(3));
        assert!(e.contains("`response_point` = 3"), "{e}");
        let e = with(&|c| {
            c.structure = StructureConfig::Beam(BeamConfig { modes: vec![BeamMode { freq_hz: 11.0, zeta: 0.01, shape: [1.0, 1.0] }; 50_000] })
        });
        assert!(e.contains("`structure.modes` = a list of 50000: must be 1 to 64 modes"), "{e}");
        let e = with(&|c| {
            if let StructureConfig::Beam(b) = &mut c.structure {
                b.modes[2].zeta = 1.5;
            }
        });
        assert!(e.contains("`structure.modes.2.zeta` = 1.5"), "{e}");
        // 64 modes is the limit, and builds.
        let mut c = BenchConfig::default();
        c.structure = StructureConfig::Beam(BeamConfig {
            modes: (0..MAX_MODES).map(|i| BeamMode { freq_hz: 5.0 + i as f64, zeta: 0.02, shape: [0.5, 1.0] }).collect(),
        });
        check(&c, 4000.0).unwrap();
        crate::bench::Bench::new(&c, 4000.0).unwrap();
    }
}
