//! `c40emu run`'s bench and kernel options: `--bench-config FILE.json`, `--bench-set
//! KEY=VALUE`, `--decimate N`, and the bench's own modal parameters for the summary.
//!
//! The bench is plain serde data ([`BenchConfig`]); the options edit its JSON form, so every
//! field the library has is reachable without a switch per field, and a misspelt key is an
//! error that names it rather than a silently ignored setting.

use std::path::Path;

use c40_loader::host::output::{BenchFacts, ExpectedMode};
use c40_peripherals::bench::BenchConfig;
use serde_json::Value;

/// Applies `--bench-config FILE` (a partial JSON object merged over the `--bench` preset),
/// then each `--bench-set KEY=VALUE` in order.
pub fn configure_bench(mut bench: BenchConfig, file: Option<&Path>, sets: &[String]) -> Result<BenchConfig, String> {
    if file.is_none() && sets.is_empty() {
        return Ok(bench);
    }
    let mut v = serde_json::to_value(&bench).map_err(|e| format!("bench: {e}"))?;
    if let Some(p) = file {
        let text = std::fs::read_to_string(p).map_err(|e| format!("--bench-config {}: {e}", p.display()))?;
        let patch: Value = serde_json::from_str(&text)
            .map_err(|e| format!("--bench-config {}:{}:{}: {e}", p.display(), e.line(), e.column()))?;
        merge(&mut v, &patch, "").map_err(|e| format!("--bench-config {}: {e}", p.display()))?;
    }
    for s in sets {
        set_path(&mut v, s).map_err(|e| format!("--bench-set {s}: {e}"))?;
    }
    bench = serde_json::from_value(v).map_err(|e| format!("bench options: {e}"))?;
    if bench.input.is_some() || bench.record_csv.is_some() || bench.record_wav.is_some() {
        // Those have their own switches (--input, --record-adc), which check the files.
        return Err("bench options: use --input / --record-adc for recordings, not the bench config".into());
    }
    Ok(bench)
}

/// Deep merge of `patch` into `base`; every key of `patch` must exist in `base` (the
/// serialized config has every field), except inside a list (replaced whole) or where
/// `base` is null (an unset option).
fn merge(base: &mut Value, patch: &Value, at: &str) -> Result<(), String> {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            // A different structure kind brings its own fields: replace, don't merge.
            if p.get("kind").is_some_and(|k| Some(k) != b.get("kind")) {
                *b = p.clone();
                return Ok(());
            }
            for (k, pv) in p {
                let key = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                match b.get_mut(k) {
                    Some(bv) => merge(bv, pv, &key)?,
                    None => return Err(format!("unknown key `{key}` (known here: {})", keys(b))),
                }
            }
            Ok(())
        }
        (b, p) => {
            *b = p.clone();
            Ok(())
        }
    }
}

fn keys(m: &serde_json::Map<String, Value>) -> String {
    m.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
}

/// `a.b.0.c=VALUE`: VALUE is read as JSON (number, true/false, null, a quoted string, a
/// list or an object), else taken as a plain string (`structure.kind=sdof`).
fn set_path(v: &mut Value, spec: &str) -> Result<(), String> {
    let (path, raw) = spec.split_once('=').ok_or("expected KEY=VALUE, e.g. sensors.force_v_per_n=0.1")?;
    let path = path.trim();
    if path.is_empty() {
        return Err("empty key".into());
    }
    let raw = raw.trim();
    let value = serde_json::from_str::<Value>(raw).unwrap_or_else(|_| Value::String(raw.to_string()));
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let here = parts[..=i].join(".");
        cur = match cur {
            Value::Object(m) => {
                if !m.contains_key(*part) {
                    return Err(format!("unknown key `{here}` (known here: {})", keys(m)));
                }
                m.get_mut(*part).ok_or("unreachable")?
            }
            Value::Array(a) => {
                let k: usize = part.parse().map_err(|_| format!("`{here}`: a list needs an index"))?;
                let n = a.len();
                a.get_mut(k).ok_or_else(|| format!("`{here}`: index {k} out of range (the list has {n})"))?
            }
            _ => return Err(format!("`{}` is not an object or a list", parts[..i].join("."))),
        };
    }
    *cur = value;
    Ok(())
}

/// `--decimate N` on a seed kernel's C text: its one decimation test `counter == D` becomes
/// `counter == N`, and its `fs=` initializer (the effective rate the modal formulas use)
/// becomes `4000/N`, as §5.4 describes ("selecting a desired counter value"; Table 5.1 ran
/// 100, 200 and 400 Hz: N = 40, 20, 10). Line numbers are unchanged, so traces still point
/// at the printed lines.
pub fn decimate(src: &str, file: &str, n: u32, adc_rate_hz: f64) -> Result<String, String> {
    if !(1..=4000).contains(&n) {
        return Err(format!("--decimate {n}: must be 1..=4000"));
    }
    let one = |pat: &str| -> Result<usize, String> {
        let hits: Vec<usize> = src.match_indices(pat).map(|(i, _)| i).collect();
        match hits.as_slice() {
            [i] => Ok(*i),
            [] => Err(format!("--decimate: {file} has no `{pat}`")),
            _ => Err(format!("--decimate: {file} has {} `{pat}`; which one is the decimation is unclear", hits.len())),
        }
    };
    let c = one("if(counter == ")? + "if(counter == ".len();
    let c_end = c + src[c..].find(')').ok_or_else(|| format!("--decimate: {file}: unclosed `if(counter ==`"))?;
    let f = one(", fs=")? + ", fs=".len();
    let f_end = f + src[f..].find(';').ok_or_else(|| format!("--decimate: {file}: `fs=` without `;`"))?;
    let fs = adc_rate_hz / f64::from(n);
    let (first, second) = if c < f { ((c, c_end, n.to_string()), (f, f_end, fmt_fs(fs))) } else { ((f, f_end, fmt_fs(fs)), (c, c_end, n.to_string())) };
    let mut out = String::with_capacity(src.len() + 16);
    out.push_str(&src[..first.0]);
    out.push_str(&first.2);
    out.push_str(&src[first.1..second.0]);
    out.push_str(&second.2);
    out.push_str(&src[second.1..]);
    Ok(out)
}

/// What `--fs HZ` chose: a DM rate of the AMELIA/DM table (§4.1.4's eight register sets)
/// and the decimation counter that give `fs` (or the nearest rate they can give).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateChoice {
    pub dm_hz: u32,
    /// AMELIA Control with CM6 = 1 (the second write; the first is the same with CM6 = 0).
    pub control: u8,
    pub user_control: u16,
    pub decimation: u32,
    /// The rate the kernel really gets: `dm_hz / decimation`.
    pub fs_hz: f64,
}

impl RateChoice {
    pub fn exact(&self, asked: f64) -> bool {
        (self.fs_hz - asked).abs() <= 1e-9 * asked
    }
}

/// `--fs HZ`: the lowest DM rate of the table (most ISR cycles per sample) with a decimation
/// 1..=4000 giving `fs` exactly; if none does, the lowest DM rate that comes within 0.1 % of
/// it (a lower DM rate leaves the ISR more cycles per sample), else the nearest achievable
/// rate. The seed kernels' own choice is 4 kHz.
pub fn choose_rate(fs: f64) -> Result<RateChoice, String> {
    use c40_peripherals::amelia::SEED_SETS;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(format!("--fs {fs}: must be a positive rate in Hz"));
    }
    // The best counter for each DM rate, in table order (ascending rate).
    let mut per_rate: Vec<(f64, RateChoice)> = Vec::new();
    for &(dm, control, user_control) in SEED_SETS.iter() {
        let n0 = (f64::from(dm) / fs).round().clamp(1.0, 4000.0);
        let best = [n0 - 1.0, n0, n0 + 1.0]
            .into_iter()
            .filter(|n| (1.0..=4000.0).contains(n))
            .map(|n| {
                let got = f64::from(dm) / n;
                ((got - fs).abs() / fs, RateChoice { dm_hz: dm, control, user_control, decimation: n as u32, fs_hz: got })
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        per_rate.extend(best);
    }
    let exact = per_rate.iter().find(|(e, _)| *e <= 1e-12);
    let close = per_rate.iter().find(|(e, _)| *e <= 1e-3);
    let nearest = per_rate.iter().min_by(|a, b| a.0.total_cmp(&b.0));
    exact.or(close).or(nearest).map(|b| b.1).ok_or_else(|| format!("--fs {fs}: no DM rate and decimation reach it"))
}

/// `--fs` on a seed kernel's C text: its AMELIA Control writes (`0xB30000`, `0xF30000`) and
/// its User Control write (`0xA8E00000`) get the chosen register set, then [`decimate`] sets
/// the counter and `fs`. Each pattern must occur exactly once.
pub fn set_rate(src: &str, file: &str, c: &RateChoice) -> Result<String, String> {
    let mut out = src.to_string();
    for (from, to) in [
        ("= 0xB30000;", format!("= 0x{:02X}0000;", c.control & !c40_peripherals::amelia::CM6)),
        ("= 0xF30000;", format!("= 0x{:02X}0000;", c.control)),
        ("= 0xA8E00000;", format!("= 0x{:04X}0000;", c.user_control)),
    ] {
        let hits = out.matches(from).count();
        if hits != 1 {
            return Err(format!("--fs: {file} has {hits} `{from}` (expected the seed's one DM register write)"));
        }
        out = out.replacen(from, &to, 1);
    }
    decimate(&out, file, c.decimation, f64::from(c.dm_hz))
}

/// The printed kernels write fs with two decimals (333.33) or none (200).
fn fmt_fs(fs: f64) -> String {
    if fs.fract() == 0.0 {
        format!("{fs:.0}")
    } else {
        format!("{fs:.2}")
    }
}

/// What the bench itself says the kernel should find: every mode between the excitation and
/// the response point, with the modal constant also in the kernel's units (volts of the
/// response channel per volt of the excitation channel: `TY`, `TU` of App. B) and the
/// frequency the bilinear model reports at the kernel's rate fs (its decimated rate, not the
/// rate it stores points at), 2·fs·tan(π f/fs)/(2π) (§5.4's warping).
pub fn bench_facts(bench: &BenchConfig, name: &str, kernel_rate_hz: f64) -> Result<BenchFacts, String> {
    let modes = bench.modal_parameters().map_err(|e| format!("bench: {e}"))?;
    let (q, p) = bench.points();
    let volts_per_volt = bench.sensors.accel_v_per_ms2 / bench.sensors.force_v_per_n;
    Ok(BenchFacts {
        bench: name.to_string(),
        excitation_point: q,
        response_point: p,
        seed: bench.seed,
        accel_v_per_ms2: bench.sensors.accel_v_per_ms2,
        force_v_per_n: bench.sensors.force_v_per_n,
        modes: modes
            .iter()
            .map(|m| ExpectedMode {
                f_hz: m.freq_hz,
                zeta: m.zeta,
                modal_constant_per_kg: m.modal_constant,
                modal_constant_v_per_v: m.modal_constant * volts_per_volt,
                f_warped_hz: (m.freq_hz < kernel_rate_hz / 2.0).then(|| {
                    (kernel_rate_hz / std::f64::consts::PI) * (std::f64::consts::PI * m.freq_hz / kernel_rate_hz).tan()
                }),
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bench_set_reaches_nested_fields_and_rejects_typos() {
        let b = configure_bench(BenchConfig::default(), None, &["sensors.force_v_per_n=0.1".into(), "excitation.cutoff_hz=20".into()]).unwrap();
        assert_eq!(b.sensors.force_v_per_n, 0.1);
        assert_eq!(b.excitation.cutoff_hz, Some(20.0));
        let e = configure_bench(BenchConfig::default(), None, &["sensors.forc_v_per_n=0.1".into()]).unwrap_err();
        assert!(e.contains("unknown key `sensors.forc_v_per_n`") && e.contains("force_v_per_n"), "{e}");
        let e = configure_bench(BenchConfig::default(), None, &["sensors.force_v_per_n=abc".into()]).unwrap_err();
        assert!(e.contains("bench options"), "{e}");
        let b = configure_bench(BenchConfig::default(), None, &["structure.modes.0.zeta=0.02".into()]).unwrap();
        assert!(b.modal_parameters().unwrap()[0].zeta == 0.02);
    }

    #[test]
    fn fs_picks_the_lowest_dm_rate_that_gives_it() {
        // §4.1.4's rates: 4, 6, 8, 12, 16, 24, 32, 48 kHz. 64 Hz = 8000/125 (4000/62.5 and
        // 6000/93.75 are not whole counters); 200 Hz = 4000/20; 128 Hz = 16000/125; 110 Hz is
        // nowhere exact.
        let c = choose_rate(64.0).unwrap();
        assert_eq!((c.dm_hz, c.decimation, c.control, c.user_control), (8000, 125, 0xF3, 0xA8A0));
        assert!(c.exact(64.0));
        assert_eq!((choose_rate(200.0).unwrap().dm_hz, choose_rate(200.0).unwrap().decimation), (4000, 20));
        assert_eq!(choose_rate(128.0).unwrap().decimation, 125);
        // 110 Hz: the first table rate within 0.1 % is 12000/109 = 110.092 Hz (4000/36 =
        // 111.1, 6000/55 = 109.09, 8000/73 = 109.59 are further); 32000/291 = 109.966 is nearer
        // but would leave the ISR 781 cycles.
        let c = choose_rate(110.0).unwrap();
        assert!(!c.exact(110.0));
        assert_eq!((c.dm_hz, c.decimation), (12000, 109));
        // 0.9 Hz is below 4000/4000 = 1 Hz at every rate: the nearest, 1 Hz.
        assert_eq!(choose_rate(0.9).unwrap().fs_hz, 1.0);
        assert!(choose_rate(0.0).is_err() && choose_rate(f64::NAN).is_err());
        let src = "x = 0xB30000;\ny = 0xF30000;\nz = 0xA8E00000;\nfloat a=1, fs=200;\nif(counter == 20){}";
        let out = set_rate(src, "K.C", &choose_rate(64.0).unwrap()).unwrap();
        assert_eq!(out, "x = 0xB30000;\ny = 0xF30000;\nz = 0xA8A00000;\nfloat a=1, fs=64;\nif(counter == 125){}");
    }

    #[test]
    fn decimate_patches_counter_and_fs_once() {
        let src = "float alpha=0.01, fs=333.33;\nif(counter == 12){ x; }\n";
        let out = decimate(src, "K.C", 40, 4000.0).unwrap();
        assert_eq!(out, "float alpha=0.01, fs=100;\nif(counter == 40){ x; }\n");
        let out = decimate(src, "K.C", 12, 4000.0).unwrap();
        assert_eq!(out, src);
        assert!(decimate("if(counter == 1){} if(counter == 2){} , fs=1;", "K.C", 3, 4000.0).unwrap_err().contains("2 `if(counter == `"));
        assert!(decimate(src, "K.C", 0, 4000.0).is_err());
    }
}
