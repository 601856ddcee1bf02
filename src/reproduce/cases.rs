//! The cases file (`reproduce/cases.toml`, embedded in the binary): every item of the
//! report that `c40emu reproduce` reruns, as data.
//!
//! ```toml
//! version = 1
//! default_seeds = 3
//! [[features]]            # what a case may wait for
//! id = "tustin"
//! text = "a Tustin discrete plant (issue 18 item 1)"
//! [[sections]]
//! id = "table-5.1"
//! title = "§5.4.1, Table 5.1: single mode on the beam"
//! [[inconsistencies]]     # the report's own contradictions, cited
//! id = "w3"
//! cite = "§3.1"
//! printed = "W3off = −0.903"
//! consistent = "−0.980 (eq. 2.5 at fs = 32 Hz)"
//! text = "…"
//! [[report_points]]       # the report's (fs, f) pairs, drawn on the warping plot
//! label = "Table 5.2 Case 1"
//! fs_hz = 200
//! f_hz = 74
//! [[cases]]               # one report setting: a run (or what it needs), and its rows
//! id = "t51-c1"
//! section = "table-5.1"
//! title = "Case 1: 100 Hz, α 0.01, filtered"
//! cite = "§5.4.1 Case 1, Table 5.1, Fig. 5.5"
//! setting = "beam, tip response, 15 Hz drive, SDOF kernel at 100 Hz"
//! run = { kernel = "sdof", decimate = 40, set = { alpha = 0.01 } }   # a run description
//! figure = "Fig. 5.5"     # draw f, ζ, modal constant against time
//! [[cases.rows]]          # one reported number or phenomenon
//! item = "f₁"
//! report = "11 Hz"
//! metric = "f1_med_hz"
//! value = 11.0
//! rel = 0.05
//! miss = { category = "bench-uncertainty", reason = "…" }
//! ```
//!
//! A case has either `run` (a run description, checked as `run --config` checks one) or
//! `needs` (feature ids) with `pending` (the settings it will use, free-form). A row has one
//! criterion: `value` with `rel` or `abs` (✓ within, ≈ within twice), `tan_law` (the value
//! 2·fs·tan(π·f/fs)/(2π) at the run's rate, with `rel`), `min`/`max` (a range; ≈ within
//! `rel` of its ends, default 5 %), `op` with `value` (a phenomenon: ✓ on the median, ≈ on
//! some seeds), or `op` with `than` (another case's median of `than_metric`, default the
//! same metric, times `factor`). Errors name the file, line and column, or the case and row.

use serde::{Deserialize, Serialize};

use super::metrics;
use crate::lab::RunDescription;

/// The cases file shipped with the binary.
pub const EMBEDDED: &str = include_str!("../../reproduce/cases.toml");
pub const EMBEDDED_NAME: &str = "reproduce/cases.toml";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseFile {
    pub version: u32,
    /// Seeds per case when `--seeds` is not given.
    pub default_seeds: u32,
    #[serde(default)]
    pub features: Vec<Feature>,
    pub sections: Vec<SectionDef>,
    #[serde(default)]
    pub inconsistencies: Vec<Inconsistency>,
    #[serde(default)]
    pub report_points: Vec<ReportPoint>,
    pub cases: Vec<Case>,
}

/// Something a case needs that the emulated lab does not have yet.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Feature {
    pub id: String,
    pub text: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionDef {
    /// The command-line name (`table-5.1`).
    pub id: String,
    pub title: String,
    #[serde(default)]
    pub intro: Option<String>,
}

/// A place where the report contradicts itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inconsistency {
    pub id: String,
    pub cite: String,
    /// What the report prints.
    pub printed: String,
    /// What its own equations or numbers give instead.
    pub consistent: String,
    pub text: String,
}

/// A frequency the report states for a sampling rate (the warping plot's marks).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportPoint {
    pub label: String,
    pub cite: String,
    pub fs_hz: f64,
    /// A single value, or a range `f_lo_hz`..`f_hi_hz`.
    #[serde(default)]
    pub f_hz: Option<f64>,
    #[serde(default)]
    pub f_lo_hz: Option<f64>,
    #[serde(default)]
    pub f_hi_hz: Option<f64>,
}

/// One setting of the report and what it found there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub id: String,
    pub section: String,
    pub title: String,
    pub cite: String,
    /// The report's setting, in words (rate, α, filter, record length, points, bench).
    pub setting: String,
    #[serde(default)]
    pub run: Option<RunDescription>,
    /// Run what another case runs (its `run`, the same runs: they are made once).
    #[serde(default)]
    pub same_run: Option<String>,
    /// Feature ids this case waits for (then `run` is absent).
    #[serde(default)]
    pub needs: Vec<String>,
    /// The settings the case will run with once its features exist (not read).
    #[serde(default)]
    pub pending: Option<serde_json::Value>,
    /// At most this many seeds (e.g. 1 for a case whose result does not depend on the seed).
    #[serde(default)]
    pub seeds: Option<u32>,
    /// The report's figure this case has a counterpart of: draws f, ζ and the modal constant
    /// against time for every seed.
    #[serde(default)]
    pub figure: Option<String>,
    pub rows: Vec<RowDef>,
}

/// Why an emulated value differs from the report's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Category {
    /// The report contradicts itself (the row names which inconsistency).
    ReportInconsistency,
    /// The real beam's (and lab's) parameters are only estimated.
    BenchUncertainty,
    /// The emulated lab cannot yet do what the report did.
    EmulatorLimitation,
    /// Not understood.
    OpenQuestion,
}

impl Category {
    pub fn text(self) -> &'static str {
        match self {
            Category::ReportInconsistency => "report inconsistency",
            Category::BenchUncertainty => "bench uncertainty",
            Category::EmulatorLimitation => "emulator limitation",
            Category::OpenQuestion => "open question",
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Miss {
    pub category: Category,
    pub reason: String,
}

/// `op`: how a phenomenon's metric compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Op {
    #[serde(rename = "<")]
    Lt,
    #[serde(rename = "<=")]
    Le,
    #[serde(rename = ">")]
    Gt,
    #[serde(rename = ">=")]
    Ge,
}

impl Op {
    pub fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Op::Lt => a < b,
            Op::Le => a <= b,
            Op::Gt => a > b,
            Op::Ge => a >= b,
        }
    }
    pub fn text(self) -> &'static str {
        match self {
            Op::Lt => "<",
            Op::Le => "≤",
            Op::Gt => ">",
            Op::Ge => "≥",
        }
    }
}

/// `tan_law`: the bilinear transform's frequency of a continuous mode at the run's rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TanLaw {
    pub f_hz: f64,
}

/// Eq. 5.2 with Ω = ω·T (what eq. 2.8 reports for a continuous mode of `f_hz` sampled at
/// `fs_hz`): 2·fs·tan(π·f/fs)/(2π), in Hz. `None` at or above fs/2.
pub fn tan_law(f_hz: f64, fs_hz: f64) -> Option<f64> {
    let x = std::f64::consts::PI * f_hz / fs_hz;
    (f_hz > 0.0 && f_hz < fs_hz / 2.0).then(|| fs_hz * x.tan() / std::f64::consts::PI)
}

/// One reported number or phenomenon.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RowDef {
    pub item: String,
    /// The report's statement, as printed (quoted or paraphrased, with its numbers).
    pub report: String,
    pub metric: String,
    #[serde(default)]
    pub value: Option<f64>,
    #[serde(default)]
    pub rel: Option<f64>,
    #[serde(default)]
    pub abs: Option<f64>,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    #[serde(default)]
    pub tan_law: Option<TanLaw>,
    #[serde(default)]
    pub op: Option<Op>,
    #[serde(default)]
    pub than: Option<String>,
    #[serde(default)]
    pub than_metric: Option<String>,
    #[serde(default)]
    pub factor: Option<f64>,
    /// The unit the values are shown in (`Hz`, `s`, `H1 cycles`).
    #[serde(default)]
    pub unit: Option<String>,
    /// The inconsistency (id) this row shows.
    #[serde(default)]
    pub inconsistency: Option<String>,
    #[serde(default)]
    pub note: Option<String>,
    /// Why it is expected to differ, when it does.
    #[serde(default)]
    pub miss: Option<Miss>,
}

/// The criterion of a row, checked and resolved.
#[derive(Debug, Clone, PartialEq)]
pub enum Criterion {
    /// |x − value| ≤ tol (✓), ≤ 2·tol (≈).
    Target { value: f64, tol: f64, relative: bool },
    /// The tan law at the run's rate, relative tolerance.
    TanLaw { f_hz: f64, rel: f64 },
    /// min ≤ x ≤ max (✓), within `slack` (relative) of the ends (≈).
    Range { min: f64, max: f64, slack: f64 },
    /// x op value.
    Compare { op: Op, value: f64 },
    /// x op factor · (the other case's median of `metric`).
    Than { op: Op, case: String, metric: String, factor: f64 },
}

impl RowDef {
    /// The row's criterion, or what is wrong with its fields.
    pub fn criterion(&self) -> Result<Criterion, String> {
        let r = self;
        let has = |o: &Option<f64>| o.is_some();
        let kinds = [
            r.tan_law.is_some(),
            r.than.is_some(),
            has(&r.min) || has(&r.max),
            r.op.is_some() && r.than.is_none(),
            has(&r.value) && r.op.is_none(),
        ];
        let n = kinds.iter().filter(|&&k| k).count();
        if n != 1 {
            return Err("give exactly one criterion: value with rel|abs, tan_law with rel, min/max, op with value, or op with than".into());
        }
        if (r.tan_law.is_some() || r.than.is_some() || has(&r.min) || has(&r.max)) && r.value.is_some() {
            return Err("`value` does not go with tan_law, than or min/max".into());
        }
        let positive = |name: &str, v: Option<f64>| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(format!("`{name}` = {x} must be a positive number")),
            _ => Ok(()),
        };
        positive("rel", r.rel)?;
        positive("abs", r.abs)?;
        positive("factor", r.factor)?;
        if r.factor.is_some() && r.than.is_none() {
            return Err("`factor` needs `than`".into());
        }
        if r.than_metric.is_some() && r.than.is_none() {
            return Err("`than_metric` needs `than`".into());
        }
        if let Some(t) = &r.tan_law {
            if r.abs.is_some() || r.op.is_some() {
                return Err("tan_law takes `rel` only".into());
            }
            positive("tan_law.f_hz", Some(t.f_hz))?;
            return Ok(Criterion::TanLaw { f_hz: t.f_hz, rel: r.rel.ok_or("tan_law needs `rel`")? });
        }
        if let Some(case) = &r.than {
            if r.rel.is_some() || r.abs.is_some() {
                return Err("`than` takes `op` and `factor`, not rel/abs".into());
            }
            return Ok(Criterion::Than {
                op: r.op.ok_or("`than` needs `op`")?,
                case: case.clone(),
                metric: r.than_metric.clone().unwrap_or_else(|| r.metric.clone()),
                factor: r.factor.unwrap_or(1.0),
            });
        }
        if has(&r.min) || has(&r.max) {
            if r.abs.is_some() || r.op.is_some() {
                return Err("min/max take `rel` (the ≈ slack) only".into());
            }
            let (min, max) = (r.min.unwrap_or(f64::NEG_INFINITY), r.max.unwrap_or(f64::INFINITY));
            if min > max {
                return Err(format!("min {min} is above max {max}"));
            }
            return Ok(Criterion::Range { min, max, slack: r.rel.unwrap_or(0.05) });
        }
        let value = r.value.ok_or("`op` needs `value` or `than`")?;
        if !value.is_finite() {
            return Err("`value` must be finite".into());
        }
        if let Some(op) = r.op {
            if r.rel.is_some() || r.abs.is_some() {
                return Err("`op` with `value` takes no rel/abs".into());
            }
            return Ok(Criterion::Compare { op, value });
        }
        match (r.rel, r.abs) {
            (Some(t), None) => Ok(Criterion::Target { value, tol: t, relative: true }),
            (None, Some(t)) => Ok(Criterion::Target { value, tol: t, relative: false }),
            _ => Err("`value` needs exactly one of `rel` and `abs`".into()),
        }
    }
}

/// Reads a cases file (TOML) and checks it: errors carry `name:line:col` or the case and row.
pub fn parse(text: &str, name: &str) -> Result<CaseFile, String> {
    crate::sweep::spec::toml_finite(text, name)?;
    let mut f: CaseFile = toml::from_str(text).map_err(|e| crate::sweep::spec::toml_error(text, name, &e))?;
    conflicts_at_their_keys(&f, text, name)?;
    f.resolve_same_run().map_err(|e| format!("{name}: {e}"))?;
    f.check().map_err(|e| format!("{name}: {e}"))?;
    Ok(f)
}

/// A case's `run` with keys that exclude each other (`decimate` and `fs`, …), refused at
/// the second key's `file:line:col` as `run --config` does.
fn conflicts_at_their_keys(f: &CaseFile, text: &str, name: &str) -> Result<(), String> {
    for (i, c) in f.cases.iter().enumerate() {
        let Some((key, why)) = c.run.as_ref().and_then(crate::lab::conflicts::conflict) else { continue };
        let doc = toml::de::DeTable::parse(text).map_err(|e| crate::sweep::spec::toml_error(text, name, &e))?;
        let at = crate::sweep::spec::toml_key_span(doc.get_ref(), &format!("cases.{i}.run.{key}"))
            .map_or_else(|| name.to_string(), |sp| crate::sweep::spec::place(text, name, sp.start));
        return Err(format!("{at}: case `{}`: {why}", c.id));
    }
    Ok(())
}

/// The embedded cases file.
pub fn embedded() -> Result<CaseFile, String> {
    parse(EMBEDDED, EMBEDDED_NAME)
}

impl CaseFile {
    /// Copies the `run` of each `same_run` case's other case.
    fn resolve_same_run(&mut self) -> Result<(), String> {
        for i in 0..self.cases.len() {
            let Some(o) = self.cases[i].same_run.clone() else { continue };
            let id = &self.cases[i].id;
            if self.cases[i].run.is_some() {
                return Err(format!("case `{id}`: give `run` or `same_run`, not both"));
            }
            let other = self.cases.iter().find(|c| c.id == o).ok_or_else(|| format!("case `{id}`: same_run names case `{o}`, which does not exist"))?;
            if other.same_run.is_some() || other.run.is_none() {
                return Err(format!("case `{id}`: same_run names case `{o}`, which has no `run` of its own"));
            }
            self.cases[i].run = other.run.clone();
        }
        Ok(())
    }

    pub fn check(&self) -> Result<(), String> {
        if !(1..=super::MAX_SEEDS).contains(&self.default_seeds) {
            return Err(format!("default_seeds = {}: 1 to {}", self.default_seeds, super::MAX_SEEDS));
        }
        let unique = |what: &str, ids: Vec<&str>| -> Result<(), String> {
            for (i, a) in ids.iter().enumerate() {
                if ids[..i].contains(a) {
                    return Err(format!("{what} `{a}` is defined twice"));
                }
            }
            Ok(())
        };
        unique("section", self.sections.iter().map(|s| s.id.as_str()).collect())?;
        unique("feature", self.features.iter().map(|s| s.id.as_str()).collect())?;
        unique("inconsistency", self.inconsistencies.iter().map(|s| s.id.as_str()).collect())?;
        unique("case", self.cases.iter().map(|s| s.id.as_str()).collect())?;
        for s in &self.sections {
            if s.id == "all" || s.id == "merge" {
                return Err(format!("section id `{}` is reserved", s.id));
            }
        }
        for c in &self.cases {
            self.check_case(c).map_err(|e| format!("case `{}`: {e}", c.id))?;
        }
        Ok(())
    }

    fn check_case(&self, c: &Case) -> Result<(), String> {
        if !self.sections.iter().any(|s| s.id == c.section) {
            return Err(format!("section `{}` is not in [[sections]]", c.section));
        }
        match (&c.run, c.needs.is_empty()) {
            (Some(_), false) => return Err("a case with `run` needs nothing (drop `needs`, or move `run` to `pending`)".into()),
            (None, true) => return Err("give `run` (a run description) or `needs` (feature ids)".into()),
            _ => {}
        }
        for n in &c.needs {
            if !self.features.iter().any(|f| &f.id == n) {
                return Err(format!("needs `{n}`, which is not in [[features]]"));
            }
        }
        if c.seeds.is_some_and(|k| !(1..=super::MAX_SEEDS).contains(&k)) {
            return Err(format!("seeds must be 1 to {}", super::MAX_SEEDS));
        }
        if let Some(r) = &c.run {
            if !r.observe.trace.is_empty() || !r.observe.budget_report.is_empty() || r.record_adc.is_some() || r.input.is_some() {
                return Err("traces, budget reports, recordings and inputs are files: a reproduction runs the bench only".into());
            }
            if r.seed.is_some() {
                return Err("`run.seed` is set by the reproduction (seeds 1..=K)".into());
            }
            if r.dac {
                return Err("`run.dac` is a per-run file (dac.csv) a reproduction does not write; use `c40emu run --dac`".into());
            }
        }
        if c.rows.is_empty() {
            return Err("no [[cases.rows]]".into());
        }
        for (i, r) in c.rows.iter().enumerate() {
            let e = |m: String| format!("row {} (`{}`): {m}", i + 1, r.item);
            let crit = r.criterion().map_err(e)?;
            // A case that is not runnable yet may name the metric it will have.
            if c.run.is_some() && !metrics::known(&r.metric) {
                return Err(e(format!("unknown metric `{}` ({})", r.metric, metrics::KNOWN_HELP)));
            }
            if let Criterion::Than { case, metric, .. } = &crit {
                let other = self.cases.iter().find(|o| &o.id == case).ok_or_else(|| e(format!("`than` names case `{case}`, which does not exist")))?;
                if other.id == c.id && *metric == r.metric {
                    return Err(e("`than` names its own case and metric".into()));
                }
                if c.run.is_some() && other.run.is_some() && !metrics::known(metric) {
                    return Err(e(format!("unknown metric `{metric}`")));
                }
                if other.run.is_none() && c.run.is_some() {
                    return Err(e(format!("`than` names case `{case}`, which is not runnable yet")));
                }
            }
            if let Some(i) = &r.inconsistency {
                if !self.inconsistencies.iter().any(|x| &x.id == i) {
                    return Err(e(format!("inconsistency `{i}` is not in [[inconsistencies]]")));
                }
            }
        }
        Ok(())
    }

    pub fn section(&self, id: &str) -> Option<&SectionDef> {
        self.sections.iter().find(|s| s.id == id)
    }

    pub fn case(&self, id: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.id == id)
    }

    pub fn feature(&self, id: &str) -> Option<&Feature> {
        self.features.iter().find(|f| f.id == id)
    }

    /// The sections named on the command line (`all` = every one), in file order; an
    /// unknown name is an error listing the known ones.
    pub fn select(&self, names: &[String]) -> Result<Vec<String>, String> {
        if names.is_empty() || names.iter().any(|n| n == "all") {
            return Ok(self.sections.iter().map(|s| s.id.clone()).collect());
        }
        for n in names {
            if self.section(n).is_none() {
                let known: Vec<&str> = self.sections.iter().map(|s| s.id.as_str()).collect();
                return Err(format!("unknown section `{n}` (all, {})", known.join(", ")));
            }
        }
        Ok(self.sections.iter().filter(|s| names.contains(&s.id)).map(|s| s.id.clone()).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_file_is_valid() {
        let f = embedded().unwrap();
        assert!(!f.cases.is_empty());
    }

    #[test]
    fn tan_law_is_eq_5_2() {
        // §5.5's example: 11 Hz sampled at 64 Hz shows at 12.2 Hz.
        assert!((tan_law(11.0, 64.0).unwrap() - 12.21).abs() < 0.01);
        assert!(tan_law(40.0, 64.0).is_none());
    }

    #[test]
    fn bad_rows_are_named() {
        let base = "version = 1\ndefault_seeds = 1\n[[sections]]\nid = \"s\"\ntitle = \"S\"\n[[cases]]\nid = \"c\"\nsection = \"s\"\ntitle = \"t\"\ncite = \"§1\"\nsetting = \"x\"\nrun = { kernel = \"sdof\" }\n[[cases.rows]]\nitem = \"f\"\nreport = \"11 Hz\"\n";
        let e = parse(&format!("{base}metric = \"f1_med_hz\"\nvalue = 11.0\n"), "c.toml").unwrap_err();
        assert!(e.contains("case `c`: row 1 (`f`)") && e.contains("exactly one of `rel` and `abs`"), "{e}");
        let e = parse(&format!("{base}metric = \"f9_bogus\"\nvalue = 11.0\nrel = 0.1\n"), "c.toml").unwrap_err();
        assert!(e.contains("unknown metric `f9_bogus`"), "{e}");
        let e = parse(&format!("{base}metric = \"f1_med_hz\"\nop = \"<\"\nthan = \"zz\"\n"), "c.toml").unwrap_err();
        assert!(e.contains("case `zz`, which does not exist"), "{e}");
        let e = parse(&format!("{base}metric = \"f1_med_hz\"\nvalue = 11.0\nrel = 0.1\nbogus = 1\n"), "c.toml").unwrap_err();
        assert!(e.starts_with("c.toml:") && e.contains("bogus"), "{e}");
        assert!(parse(&format!("{base}metric = \"f1_med_hz\"\nvalue = 11.0\nrel = 0.1\n"), "c.toml").is_ok());
        let bad_run = base.replace("{ kernel = \"sdof\" }", "{ kernel = \"sdof\", decimat = 3 }");
        let e = parse(&format!("{bad_run}metric = \"f1_med_hz\"\nvalue = 11.0\nrel = 0.1\n"), "c.toml").unwrap_err();
        assert!(e.starts_with("c.toml:") && e.contains("decimat"), "{e}");
    }
}
