//! A run's bench options: `--bench-config FILE.json`, `--bench-set KEY=VALUE`, and the
//! bench's own modal parameters for the summary.
//!
//! The bench is plain serde data ([`BenchConfig`]); the options edit its JSON form, so every
//! field the library has is reachable without a switch per field, and a misspelt key is an
//! error that names it rather than a silently ignored setting.

use c40_loader::host::output::{BenchFacts, ExpectedMode};
use c40_peripherals::bench::BenchConfig;
use serde_json::Value;

use super::desc::BenchPatch;

/// Applies `--bench-config` (a partial JSON object merged over the `--bench` preset: a
/// file, or inline in a run description), then each `--bench-set KEY=VALUE` in order.
pub fn configure_bench(mut bench: BenchConfig, patch: Option<&BenchPatch>, sets: &[String]) -> Result<BenchConfig, String> {
    if patch.is_none() && sets.is_empty() {
        return Ok(bench);
    }
    let mut v = serde_json::to_value(&bench).map_err(|e| format!("bench: {e}"))?;
    // Which option set which key path, in order, so serde's message can name it.
    let mut origins: Vec<(Vec<String>, String)> = Vec::new();
    match patch {
        Some(BenchPatch::File(p)) => {
            let bytes = c40_loader::input::read_limited(p, MAX_BENCH_JSON_BYTES).map_err(|e| format!("--bench-config {}: {e}", p.display()))?;
            let patch: Value = serde_json::from_slice(&bytes)
                .map_err(|e| format!("--bench-config {}:{}:{}: {}", p.display(), e.line(), e.column(), json_reason(&e)))?;
            if !patch.is_object() {
                return Err(format!(
                    "--bench-config {}: must be a JSON object (a partial bench, e.g. {{\"excitation\": {{\"cutoff_hz\": 20}}}}), not {}",
                    p.display(),
                    kind(&patch)
                ));
            }
            let mut set = Vec::new();
            merge(&mut v, &patch, "", &mut set).map_err(|e| format!("--bench-config {}: {e}", p.display()))?;
            let from = format!("--bench-config {}", p.display());
            origins.extend(set.into_iter().map(|k| (k, from.clone())));
        }
        Some(BenchPatch::Inline(m)) => {
            let mut set = Vec::new();
            merge(&mut v, &Value::Object(m.clone()), "", &mut set).map_err(|e| format!("bench_config: {e}"))?;
            origins.extend(set.into_iter().map(|k| (k, "bench_config".to_string())));
        }
        None => {}
    }
    for s in sets {
        let key = set_path(&mut v, s).map_err(|e| format!("--bench-set {s}: {e}"))?;
        origins.push((key, format!("--bench-set {s}")));
    }
    bench = serde_path_to_error::deserialize(v).map_err(|e| {
        let at = e.path().to_string();
        let by = set_by(&origins, &path_keys(e.path())).map(|o| format!("; set by {o}")).unwrap_or_default();
        format!("bench options: `{at}`: {}{by}", plain_types(&e.into_inner().to_string()))
    })?;
    if bench.input.is_some() || bench.record_csv.is_some() || bench.record_wav.is_some() {
        // Those have their own switches (--input, --record-adc), which check the files.
        return Err("bench options: use --input / --record-adc for recordings, not the bench config".into());
    }
    Ok(bench)
}

/// A serde path as the key path of the JSON (`structure.modes[0].zeta` → structure, modes,
/// 0, zeta), as far as it is known.
fn path_keys(p: &serde_path_to_error::Path) -> Vec<String> {
    use serde_path_to_error::Segment;
    p.iter()
        .map_while(|s| match s {
            Segment::Seq { index } => Some(index.to_string()),
            Segment::Map { key } | Segment::Enum { variant: key } => Some(key.clone()),
            Segment::Unknown => None,
        })
        .collect()
}

/// The option that set the value serde refused at `at`: the last one that set `at` or a key
/// above it (it replaced the whole value), else the last one that set a key inside it.
fn set_by<'a>(origins: &'a [(Vec<String>, String)], at: &[String]) -> Option<&'a str> {
    let last = |f: &dyn Fn(&[String]) -> bool| origins.iter().rev().find(|(k, _)| f(k)).map(|(_, o)| o.as_str());
    last(&|k| at.starts_with(k)).or_else(|| last(&|k| k.starts_with(at)))
}

/// serde_json's message without its " at line L column C": the caller puts the place first
/// (FILE:L:C), once.
fn json_reason(e: &serde_json::Error) -> String {
    let m = e.to_string();
    let at = format!(" at line {} column {}", e.line(), e.column());
    m.strip_suffix(&at).map(str::to_string).unwrap_or(m)
}

/// serde's Rust type names in a bench message (`expected u32`) get the user's words after
/// them (`expected u32 (a whole number 0..=4294967295)`).
fn plain_types(m: &str) -> String {
    let words = [
        ("expected u8", "a whole number 0..=255"),
        ("expected u16", "a whole number 0..=65535"),
        ("expected u32", "a whole number 0..=4294967295"),
        ("expected u64", "a whole number 0..=18446744073709551615"),
        ("expected usize", "a whole number 0..=18446744073709551615"),
        ("expected f64", "a number"),
        ("expected f32", "a number"),
    ];
    match words.iter().find(|(rust, _)| m.ends_with(rust)) {
        Some((_, ours)) => format!("{m} ({ours})"),
        None => m.to_string(),
    }
}

/// The bench's recording fields have their own switches (--input, --record-adc), which check
/// the files; set here they would reach serde as a bare type error (`expected struct …`).
fn no_recording(key: &str, value: &Value) -> Result<(), String> {
    if ["input", "record_csv", "record_wav"].contains(&key) && !value.is_null() {
        return Err(format!("`{key}`: use --input / --record-adc for recordings, not the bench config"));
    }
    Ok(())
}

/// Deep merge of `patch` into `base`; every key of `patch` must exist in `base` (the
/// serialized config has every field), except inside a list (replaced whole) or where
/// `base` is null (an unset option). Each key path replaced goes on `set`.
fn merge(base: &mut Value, patch: &Value, at: &str, set: &mut Vec<Vec<String>>) -> Result<(), String> {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            // A different structure kind brings its own fields: replace, don't merge.
            if p.get("kind").is_some_and(|k| Some(k) != b.get("kind")) {
                *b = p.clone();
                set.push(split_key(at));
                return Ok(());
            }
            for (k, pv) in p {
                if at.is_empty() {
                    no_recording(k, pv)?;
                }
                let key = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                match b.get_mut(k) {
                    Some(bv) => merge(bv, pv, &key, set)?,
                    None => return Err(format!("unknown key `{key}` (known here: {})", keys(b))),
                }
            }
            Ok(())
        }
        (b, p) => {
            same_kind(b, p, at)?;
            *b = p.clone();
            set.push(split_key(at));
            Ok(())
        }
    }
}

/// `a.b.0` → a, b, 0; the whole bench (`""`) → no keys.
fn split_key(at: &str) -> Vec<String> {
    at.split('.').filter(|k| !k.is_empty()).map(str::to_string).collect()
}

/// Largest `--bench-config` file: a bench is a few hundred bytes; 4 MiB leaves room for
/// comments-free hand-written mode lists and still bounds what is read.
pub const MAX_BENCH_JSON_BYTES: u64 = 4 << 20;

/// A value may replace one of its own kind (a number a number, an object an object…), or
/// stand where the preset has `null` (an unset option), or be `null` (unset it). Otherwise
/// serde would take e.g. `[]` for a struct (all defaults) and the typo would run silently.
fn same_kind(base: &Value, patch: &Value, at: &str) -> Result<(), String> {
    if base.is_null() || patch.is_null() || std::mem::discriminant(base) == std::mem::discriminant(patch) {
        return Ok(());
    }
    let key = if at.is_empty() { "the bench".to_string() } else { format!("`{at}`") };
    Err(format!("{key} is {} here, not {}", kind(base), kind(patch)))
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "true/false",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

fn keys(m: &serde_json::Map<String, Value>) -> String {
    m.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
}

/// `a.b.0.c=VALUE`: VALUE is read as JSON (number, true/false, null, a quoted string, a
/// list or an object), else taken as a plain string (`structure.kind=sdof`). Returns the key
/// path set.
fn set_path(v: &mut Value, spec: &str) -> Result<Vec<String>, String> {
    let (path, raw) = spec.split_once('=').ok_or("expected KEY=VALUE, e.g. sensors.force_v_per_n=0.1")?;
    let path = path.trim();
    if path.is_empty() {
        return Err("empty key".into());
    }
    let raw = raw.trim();
    let value = serde_json::from_str::<Value>(raw).unwrap_or_else(|_| Value::String(raw.to_string()));
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    // `input.file=…` sets a recording as much as `input={…}` does.
    no_recording(parts[0], if parts.len() == 1 { &value } else { &Value::Bool(true) })?;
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
    same_kind(cur, &value, path)?;
    *cur = value;
    Ok(split_key(path))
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
    // A Tustin plant at the kernel's rate has its poles where the kernel's inverse bilinear
    // formulas (eq. 2.8–2.10) read the mode's own frequency and damping (§3.1: "hides the
    // warping"); `reproduce` measures it the same way (`metrics`' `seen`).
    let tustin = bench.plant.discretization == c40_peripherals::bench::Discretization::Tustin;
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
                f_warped_hz: match tustin {
                    true => Some(m.freq_hz),
                    false => (m.freq_hz < kernel_rate_hz / 2.0).then(|| {
                        (kernel_rate_hz / std::f64::consts::PI) * (std::f64::consts::PI * m.freq_hz / kernel_rate_hz).tan()
                    }),
                },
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
        assert!(e.contains("`sensors.force_v_per_n` is a number here, not a string"), "{e}");
        let b = configure_bench(BenchConfig::default(), None, &["structure.modes.0.zeta=0.02".into()]).unwrap();
        assert!(b.modal_parameters().unwrap()[0].zeta == 0.02);
    }

    #[test]
    fn a_refused_value_is_blamed_on_the_last_option_that_set_it_or_above_it() {
        let k = |s: &str| split_key(s);
        let o = |p: &str, by: &str| (k(p), by.to_string());
        let origins = [o("structure", "file"), o("structure.modes.0.zeta", "set A"), o("seed", "set B")];
        // At or below a key an option set: the last such option.
        assert_eq!(set_by(&origins, &k("structure.modes.1.freq_hz")), Some("file"));
        assert_eq!(set_by(&origins, &k("structure.modes.0.zeta")), Some("set A"));
        assert_eq!(set_by(&origins, &k("seed")), Some("set B"));
        // Above every key set (a missing field of `structure.modes`): the last one inside it.
        assert_eq!(set_by(&origins[1..], &k("structure.modes")), Some("set A"));
        assert_eq!(set_by(&origins, &k("oversample")), None);
        // A whole object replaced by a later option: that option.
        let origins = [o("excitation.cutoff_hz", "file"), o("excitation", "set C")];
        assert_eq!(set_by(&origins, &k("excitation.cutoff_hz")), Some("set C"));
    }
}
