//! A sweep: a base run description and axes over its fields, from a file (`sweep.toml` or
//! JSON) and/or `--axis NAME=VALUES` switches.
//!
//! ```toml
//! [base]                      # a run description (what `run --dump-config` writes); default: the default run
//! kernel = "sdof"
//! record_s = 3
//! [axes]                      # the grid, first axis slowest
//! alpha = [0.005, 0.01, 0.05, 0.1]
//! decimate = [10, 20, 40]
//! seed = "1..20"              # integers A..B, both ends included; "A..B:STEP" steps
//! [plot]                      # the stability map's axes (default: the first two that are not `seed`)
//! x = "alpha"
//! y = "decimate"
//! ```
//!
//! An axis name is a field of the run description (`seed`, `decimate`, `points`,
//! `adc_lag`, `bench`, `kernel`, …), a dotted path into one (`observe.budget`,
//! `input.file`), `set.SYMBOL` or a bare name that is no field (a kernel symbol, as
//! `--set SYMBOL=VALUE`: `alpha`), or `bench_set.KEY` (a bench field, as
//! `--bench-set KEY=VALUE`: `bench_set.sensors.force_v_per_n`). `fs` is the description's
//! identification rate (`--fs`); the seed kernels' own `fs` global is `set.fs`.

use serde::{Deserialize, Deserializer, Serialize};
use serde_json::Value;

use crate::lab::desc::OrderedVisitor;
use crate::lab::{RunDescription, SetValue};

/// One axis: its name and values, in order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub name: String,
    pub values: Vec<Value>,
}

/// The stability map's axes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlotSpec {
    pub x: Option<String>,
    pub y: Option<String>,
}

/// A whole sweep.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SweepSpec {
    pub base: RunDescription,
    #[serde(deserialize_with = "axes_in_order")]
    pub axes: Vec<Axis>,
    pub plot: PlotSpec,
}

/// `[axes]` as a table in document order (a list form `[{name, values}]` is what the JSON
/// outputs hold and is accepted too).
fn axes_in_order<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Axis>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Form {
        List(Vec<Axis>),
        Table(#[serde(deserialize_with = "table")] Vec<(String, Value)>),
    }
    fn table<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, Value)>, D::Error> {
        d.deserialize_map(OrderedVisitor::<Value>(std::marker::PhantomData))
    }
    match Form::deserialize(d)? {
        Form::List(v) => Ok(v),
        Form::Table(t) => {
            t.into_iter().map(|(name, v)| Ok(Axis { values: axis_values(&name, &v).map_err(serde::de::Error::custom)?, name })).collect()
        }
    }
}

/// An axis's values: a list of scalars, one scalar, or an integer range string.
pub fn axis_values(name: &str, v: &Value) -> Result<Vec<Value>, String> {
    let out = match v {
        Value::Array(a) => a.clone(),
        Value::String(s) if s.contains("..") => range(name, s)?,
        Value::Object(_) => return Err(format!("axis `{name}`: expected a list of values or a range \"A..B\"")),
        other => vec![other.clone()],
    };
    if out.is_empty() {
        return Err(format!("axis `{name}`: no values"));
    }
    if let Some(bad) = out.iter().find(|v| matches!(v, Value::Array(_) | Value::Object(_) | Value::Null)) {
        return Err(format!("axis `{name}`: values must be numbers, strings or booleans, not {bad}"));
    }
    Ok(out)
}

/// Most points a sweep may have.
pub const MAX_POINTS: usize = 1_000_000;

/// `A..B` (both included) or `A..B:STEP`, integers.
fn range(name: &str, s: &str) -> Result<Vec<Value>, String> {
    let bad = |why: &str| format!("axis `{name}`: range `{s}`: {why} (write A..B, both ends included, or A..B:STEP)");
    let (ab, step) = match s.split_once(':') {
        Some((ab, st)) => (ab, st.trim().parse::<i64>().map_err(|_| bad("the step is not an integer"))?),
        None => (s, 1),
    };
    let (a, b) = ab.split_once("..").ok_or_else(|| bad("no `..`"))?;
    let b = b.trim_start_matches('=');
    let a: i64 = a.trim().parse().map_err(|_| bad("the start is not an integer"))?;
    let b: i64 = b.trim().parse().map_err(|_| bad("the end is not an integer"))?;
    if b < a {
        return Err(bad("the end is below the start"));
    }
    if step <= 0 {
        return Err(bad("the step must be positive"));
    }
    // In i128: `i64::MIN..i64::MAX` would wrap in i64 and pass the check.
    if (b as i128 - a as i128) / step as i128 >= MAX_POINTS as i128 {
        return Err(bad("too many values"));
    }
    Ok((a..=b).step_by(step as usize).map(Value::from).collect())
}

/// `--axis NAME=V1,V2,…` or `--axis NAME=A..B`: each value read as JSON (numbers, true,
/// false, "quoted"), else as a plain string.
pub fn parse_axis_flag(s: &str) -> Result<Axis, String> {
    let (name, vals) = s.split_once('=').ok_or_else(|| format!("--axis {s}: expected NAME=V1,V2,… or NAME=A..B"))?;
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("--axis {s}: empty name"));
    }
    let vals = vals.trim();
    let v = if vals.contains("..") && !vals.contains(',') {
        Value::String(vals.to_string())
    } else {
        Value::Array(
            vals.split(',')
                .map(|t| t.trim())
                .map(|t| serde_json::from_str::<Value>(t).unwrap_or_else(|_| Value::String(t.to_string())))
                .collect(),
        )
    };
    Ok(Axis { name: name.to_string(), values: axis_values(name, &v).map_err(|e| format!("--axis {e}"))? })
}

/// A TOML error on one line: `file:line:col: message`.
pub(crate) fn toml_error(text: &str, name: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(sp) => {
            let before = &text[..sp.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!("{name}:{line}:{col}: {msg}")
        }
        None => format!("{name}: {msg}"),
    }
}

/// TOML has `nan` and `inf`, JSON (the run description's form) does not: converted, they
/// became `null`, i.e. the field's default (`seconds = nan` ran with the default read
/// limit). Refused here with the key's path.
pub(crate) fn toml_finite(text: &str, name: &str) -> Result<(), String> {
    fn walk(v: &toml::Value, path: &str) -> Result<(), String> {
        match v {
            toml::Value::Float(f) if !f.is_finite() => Err(format!("`{path}` = {f}: not a finite number")),
            toml::Value::Array(a) => a.iter().enumerate().try_for_each(|(i, x)| walk(x, &format!("{path}.{i}"))),
            toml::Value::Table(t) => t.iter().try_for_each(|(k, x)| walk(x, &if path.is_empty() { k.clone() } else { format!("{path}.{k}") })),
            _ => Ok(()),
        }
    }
    let t: toml::Table = toml::from_str(text).map_err(|e| toml_error(text, name, &e))?;
    t.iter().try_for_each(|(k, v)| walk(v, k)).map_err(|e| format!("{name}: {e}"))
}

impl SweepSpec {
    /// Reads a sweep file: TOML for `.toml`, JSON otherwise; errors carry the file, line and
    /// column.
    pub fn from_file_text(text: &str, name: &str) -> Result<SweepSpec, String> {
        let s: SweepSpec = if name.to_ascii_lowercase().ends_with(".toml") {
            toml_finite(text, name)?;
            toml::from_str(text).map_err(|e| toml_error(text, name, &e))?
        } else {
            serde_json::from_str(text).map_err(|e| format!("{name}:{}:{}: {e}", e.line(), e.column()))?
        };
        s.check().map_err(|e| format!("{name}: {e}"))?;
        Ok(s)
    }

    /// The axes are distinct, the grid is not empty nor too big, the plot axes exist.
    pub fn check(&self) -> Result<(), String> {
        for (i, a) in self.axes.iter().enumerate() {
            if self.axes[..i].iter().any(|b| b.name == a.name) {
                return Err(format!("axis `{}` is given twice", a.name));
            }
            if a.values.is_empty() {
                return Err(format!("axis `{}`: no values", a.name));
            }
        }
        let n = self.axes.iter().try_fold(1usize, |n, a| n.checked_mul(a.values.len()).filter(|&n| n <= MAX_POINTS));
        if n.is_none() {
            return Err(format!("the grid has more than {MAX_POINTS} points"));
        }
        for p in [&self.plot.x, &self.plot.y].into_iter().flatten() {
            if !self.axes.iter().any(|a| &a.name == p) {
                return Err(format!("plot axis `{p}` is not an axis of the sweep"));
            }
        }
        Ok(())
    }

    /// Points in the grid.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The axis value indices of point `k` (the first axis varies slowest).
    pub fn coords(&self, mut k: usize) -> Vec<usize> {
        let mut c = vec![0; self.axes.len()];
        for (i, a) in self.axes.iter().enumerate().rev() {
            c[i] = k % a.values.len();
            k /= a.values.len();
        }
        c
    }

    /// The run description of point `k`.
    pub fn point(&self, k: usize) -> Result<RunDescription, String> {
        let mut d = self.base.clone();
        for (a, &i) in self.axes.iter().zip(&self.coords(k)) {
            d = apply(d, &a.name, &a.values[i]).map_err(|e| format!("axis {}={}: {e}", a.name, a.values[i]))?;
        }
        Ok(d)
    }
}

/// Sets axis `name` to `v` in `d` (see the module doc for the names).
pub fn apply(mut d: RunDescription, name: &str, v: &Value) -> Result<RunDescription, String> {
    let text = match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    if let Some(key) = name.strip_prefix("bench_set.") {
        d.bench_set.push(format!("{key}={text}"));
        return Ok(d);
    }
    let mut j = serde_json::to_value(&d).map_err(|e| e.to_string())?;
    let top = name.split('.').next().unwrap_or(name);
    let is_field = j.get(top).is_some();
    if let Some(sym) = name.strip_prefix("set.").or((!is_field && !name.contains('.')).then_some(name)) {
        let sv = match v {
            Value::Number(n) if n.is_i64() => SetValue::Int(n.as_i64().unwrap_or(0)),
            Value::Number(n) => SetValue::Float(n.as_f64().unwrap_or(f64::NAN)),
            _ => SetValue::parse(&text),
        };
        d.set.insert(sym, sv);
        return Ok(d);
    }
    let mut cur = &mut j;
    for part in name.split('.') {
        let Value::Object(m) = cur else {
            return Err(format!("`{name}`: `{part}` is inside a value that is not an object"));
        };
        if !m.contains_key(part) {
            let known: Vec<&str> = m.keys().map(String::as_str).collect();
            return Err(format!("`{part}` is not a run-description field (known here: {})", known.join(", ")));
        }
        cur = m.get_mut(part).ok_or("unreachable")?;
    }
    *cur = v.clone();
    serde_json::from_value(j).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_axes_keep_their_order_and_ranges_include_both_ends() {
        let t = "[base]\nkernel = \"sdof\"\n[axes]\nalpha = [0.005, 0.1]\ndecimate = [10, 20, 40]\nseed = \"1..20\"\n";
        let s = SweepSpec::from_file_text(t, "s.toml").unwrap();
        let names: Vec<_> = s.axes.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["alpha", "decimate", "seed"]);
        assert_eq!(s.axes[2].values.len(), 20);
        assert_eq!(s.len(), 2 * 3 * 20);
        // The last axis varies fastest.
        let p = s.point(21).unwrap();
        assert_eq!((p.decimate, p.seed), (Some(20), Some(2)));
        assert_eq!(p.set.iter().next().unwrap().1, SetValue::Float(0.005));
        let q = s.point(119).unwrap();
        assert_eq!(q.set.iter().next().unwrap().1.text(), "0.1");
    }

    #[test]
    fn issue_18_fields_are_axes() {
        use crate::lab::Filter;
        let d = apply(RunDescription::default(), "fs", &Value::from(64)).unwrap();
        assert_eq!((d.fs, d.set.iter().count()), (Some(64.0), 0));
        let d = apply(d, "kernel_opt.filter", &Value::from("off")).unwrap();
        let d = apply(d, "kernel_opt.store_every", &Value::from(2)).unwrap();
        assert_eq!((d.kernel_opt.filter, d.kernel_opt.store_every), (Filter::Off, Some(2)));
        let d = apply(d, "offline", &Value::from(true)).unwrap();
        assert_eq!(d.offline, Some(true));
        // The kernel's global of the same name.
        let d = apply(d, "set.fs", &Value::from(100.0)).unwrap();
        assert_eq!(d.set.iter().next().unwrap(), &("fs".to_string(), SetValue::Float(100.0)));
        assert!(apply(d, "kernel_opt.filtr", &Value::from("off")).unwrap_err().contains("`filtr` is not a run-description field"));
    }

    #[test]
    fn bad_sweeps_are_clear_errors() {
        let e = SweepSpec::from_file_text("[axes]\nseed = \"5..1\"\n", "s.toml").unwrap_err();
        assert!(e.contains("s.toml") && e.contains("end is below the start"), "{e}");
        let e = SweepSpec::from_file_text("[axis]\nseed = [1]\n", "s.toml").unwrap_err();
        assert!(e.contains("unknown field `axis`"), "{e}");
        let e = SweepSpec::from_file_text("{\"base\": {\"sed\": 1}}", "s.json").unwrap_err();
        assert!(e.starts_with("s.json:1:") && e.contains("unknown field `sed`"), "{e}");
        let s = SweepSpec { axes: vec![parse_axis_flag("observe.budgt=true").unwrap()], ..Default::default() };
        assert!(s.point(0).unwrap_err().contains("`budgt` is not a run-description field"));
        let s = SweepSpec { axes: vec![parse_axis_flag("decimate=ten").unwrap()], ..Default::default() };
        assert!(s.point(0).unwrap_err().contains("axis decimate=\"ten\""));
        assert!(parse_axis_flag("seed=1..x").unwrap_err().contains("end is not an integer"));
        // TOML's nan/inf would reach the description as null, the field's default.
        let e = SweepSpec::from_file_text("[base]\nseconds = nan\n[axes]\nseed = [1]\n", "s.toml").unwrap_err();
        assert_eq!(e, "s.toml: `base.seconds` = NaN: not a finite number");
        let e = SweepSpec::from_file_text("[axes]\nalpha = [0.1, -inf]\n", "s.toml").unwrap_err();
        assert!(e.contains("`axes.alpha.1` = -inf"), "{e}");
        // The full i64 span: too many values, not a wrapped difference and a capacity panic.
        let e = parse_axis_flag("seed=-9223372036854775808..9223372036854775807").unwrap_err();
        assert!(e.contains("too many values"), "{e}");
        assert_eq!(parse_axis_flag("seed=9223372036854775806..9223372036854775807:5").unwrap().values.len(), 1);
        assert_eq!(parse_axis_flag("bench=sdof,beam").unwrap().values, [Value::from("sdof"), Value::from("beam")]);
        let e = SweepSpec::from_file_text("[axes]\nseed = [1]\n[plot]\nx = \"alpha\"\n", "s.toml").unwrap_err();
        assert!(e.contains("plot axis `alpha`"), "{e}");
    }
}
