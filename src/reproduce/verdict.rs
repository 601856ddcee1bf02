//! Rows of the reproduction: each report item next to the emulated value (median over the
//! seeds, with the spread), the difference and the verdict.
//!
//! - ✓ (`pass`): a number within its tolerance, a range holding the median, a phenomenon
//!   holding on the median (for `than`: against the other case's median);
//! - ≈ (`close`): a number within twice its tolerance, a range within its slack, a
//!   phenomenon that holds on some seeds but not on the median (for `than`: seed by seed);
//! - ✗ (`fail`): otherwise, or no value (the run failed, or the metric does not exist for it),
//!   with the row's reason category and reason;
//! - `not-runnable`: the case needs a feature the lab does not have yet.
//!
//! A convergence time that never came (`conv_…` absent) counts as ∞.

use serde::{Deserialize, Serialize};

use super::cases::{tan_law, CaseFile, Category, Criterion, Op};
use super::metrics::{absent_is_infinite, RunRecord};
use super::Plan;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Pass,
    Close,
    Fail,
    NotRunnable,
}

impl Verdict {
    pub fn symbol(self) -> &'static str {
        match self {
            Verdict::Pass => "✓",
            Verdict::Close => "≈",
            Verdict::Fail => "✗",
            Verdict::NotRunnable => "–",
        }
    }
}

/// One seed's value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedValue {
    pub seed: u64,
    /// `None`: no value (the run failed or has none); ∞ is written as `None` with `never`.
    pub value: Option<f64>,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub never: bool,
}

/// One row of the tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RowResult {
    pub section: String,
    pub case: String,
    pub case_title: String,
    pub cite: String,
    pub setting: String,
    pub item: String,
    pub report: String,
    pub metric: String,
    pub unit: Option<String>,
    /// The expected value or bound, in words ("11 ± 5 %", "65–70", "< 0.7 × t51-c1").
    pub expected: String,
    /// The numeric target where there is one (a value, the tan law, the other case's median × factor).
    pub target: Option<f64>,
    pub values: Vec<SeedValue>,
    pub median: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The median is ∞ (never converged).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub never: bool,
    pub difference: String,
    pub verdict: Verdict,
    pub category: Option<Category>,
    pub reason: String,
    pub needs: Vec<String>,
    pub inconsistency: Option<String>,
    /// The case's identification rate (median over its runs).
    pub fs_hz: Option<f64>,
    /// The continuous frequency of a `tan_law` row.
    pub tan_law_f_hz: Option<f64>,
}

/// Per section: its rows, and the cycle tables of its runs with per-path budgets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionResult {
    pub id: String,
    pub title: String,
    pub intro: Option<String>,
    pub rows: Vec<RowResult>,
    pub budgets: Vec<BudgetTable>,
}

/// The cycles per ISR of one case (seed 1's run), by path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BudgetTable {
    pub case: String,
    pub title: String,
    pub seed: u64,
    pub budget: super::metrics::BudgetPaths,
}

/// The whole evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    pub seeds: u32,
    pub sections: Vec<SectionResult>,
}

/// A number with 4 significant digits (scientific beyond 1e5 or below 1e-3).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x > 0.0 { "∞".into() } else if x < 0.0 { "−∞".into() } else { "NaN".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    let s = if !(1e-3..1e5).contains(&a) {
        format!("{x:.3e}")
    } else {
        let digits = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    s.replace('-', "−")
}

fn median(v: &[f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    // (An even count with an infinite middle value: the upper one, not ∞ − ∞.)
    Some(if n % 2 == 1 || v[n / 2 - 1].is_infinite() || v[n / 2].is_infinite() { v[n / 2] } else { (v[n / 2 - 1] + v[n / 2]) / 2.0 })
}

/// The values of `metric` in the runs of `case`, by seed (∞ for a convergence never reached
/// in a run that completed).
fn values(plan: &Plan, records: &[RunRecord], case: &str, metric: &str) -> Vec<(u64, Option<f64>)> {
    plan.runs_of(case)
        .map(|(k, p)| {
            let r = records.iter().find(|r| r.run == k);
            let v = r.and_then(|r| match r.metrics.get(metric) {
                Some(v) => Some(*v),
                None if absent_is_infinite(metric) && r.status != crate::lab::Status::Fault => Some(f64::INFINITY),
                None => None,
            });
            (p.seed, v)
        })
        .collect()
}

fn failures(plan: &Plan, records: &[RunRecord], case: &str) -> Vec<String> {
    plan.runs_of(case)
        .filter_map(|(k, p)| {
            let r = records.iter().find(|r| r.run == k)?;
            (r.status == crate::lab::Status::Fault).then(|| format!("seed {}: {}", p.seed, r.message.as_deref().unwrap_or("failed")))
        })
        .collect()
}

fn with_unit(s: String, unit: &Option<String>) -> String {
    match unit {
        Some(u) if !u.is_empty() => format!("{s} {u}"),
        _ => s,
    }
}

/// Evaluates the rows of `plan`'s sections from `records` (the runs of the plan, any order).
pub fn evaluate(file: &CaseFile, plan: &Plan, records: &[RunRecord]) -> Result<Evaluation, String> {
    let mut sections = Vec::new();
    for sid in &plan.sections {
        let s = file.section(sid).ok_or_else(|| format!("unknown section `{sid}`"))?;
        let mut rows = Vec::new();
        let mut budgets = Vec::new();
        for c in file.cases.iter().filter(|c| &c.section == sid) {
            for r in &c.rows {
                rows.push(row(file, plan, records, c, r)?);
            }
            if let Some((k, p)) = plan.runs_of(&c.id).next() {
                if let Some(b) = records.iter().find(|r| r.run == k).and_then(|r| r.budget.clone()) {
                    budgets.push(BudgetTable { case: c.id.clone(), title: c.title.clone(), seed: p.seed, budget: b });
                }
            }
        }
        sections.push(SectionResult { id: s.id.clone(), title: s.title.clone(), intro: s.intro.clone(), rows, budgets });
    }
    Ok(Evaluation { seeds: plan.seeds, sections })
}

fn row(file: &CaseFile, plan: &Plan, records: &[RunRecord], c: &super::cases::Case, r: &super::cases::RowDef) -> Result<RowResult, String> {
    let crit = r.criterion().map_err(|e| format!("case `{}`: {e}", c.id))?;
    let mut out = RowResult {
        section: c.section.clone(),
        case: c.id.clone(),
        case_title: c.title.clone(),
        cite: c.cite.clone(),
        setting: c.setting.clone(),
        item: r.item.clone(),
        report: r.report.clone(),
        metric: r.metric.clone(),
        unit: r.unit.clone(),
        expected: String::new(),
        target: None,
        values: Vec::new(),
        median: None,
        min: None,
        max: None,
        never: false,
        difference: String::new(),
        verdict: Verdict::NotRunnable,
        category: None,
        reason: String::new(),
        needs: c.needs.iter().map(|n| file.feature(n).map_or(n.clone(), |f| f.text.clone())).collect(),
        inconsistency: r.inconsistency.clone(),
        fs_hz: None,
        tan_law_f_hz: match &crit {
            Criterion::TanLaw { f_hz, .. } => Some(*f_hz),
            _ => None,
        },
    };
    out.expected = expected_text(&crit, r);
    if c.run.is_none() {
        out.reason = format!("not yet runnable: needs {}", out.needs.join("; "));
        if let Some(n) = &r.note {
            out.reason.push_str(&format!(". {n}"));
        }
        return Ok(out);
    }
    let fs: Vec<f64> = values(plan, records, &c.id, "fs_hz").into_iter().filter_map(|v| v.1).collect();
    out.fs_hz = median(&fs);
    let vals = values(plan, records, &c.id, &r.metric);
    out.values = vals.iter().map(|&(seed, v)| SeedValue { seed, value: v.filter(|x| x.is_finite()), never: v.is_some_and(f64::is_infinite) }).collect();
    let present: Vec<f64> = vals.iter().filter_map(|v| v.1).collect();
    let med = median(&present);
    out.median = med.filter(|x| x.is_finite());
    out.never = med.is_some_and(f64::is_infinite);
    let finite: Vec<f64> = present.iter().copied().filter(|x| x.is_finite()).collect();
    out.min = finite.iter().copied().reduce(f64::min);
    out.max = finite.iter().copied().reduce(f64::max);
    let fails = failures(plan, records, &c.id);
    let Some(x) = med else {
        no_value(&mut out, r, &fails);
        return Ok(out);
    };
    let (verdict, target, diff) = judge(&crit, x, &present, plan, records, c, r)?;
    out.verdict = verdict;
    out.target = target;
    out.difference = diff;
    explain(&mut out, r);
    if !fails.is_empty() {
        out.reason.push_str(&format!(" [failed runs, left out: {}]", fails.join("; ")));
    }
    Ok(out)
}

/// A row none of whose runs has a value: ✗, with why (the row's own explanation when the
/// runs ran but never produced one).
fn no_value(out: &mut RowResult, r: &super::cases::RowDef, fails: &[String]) {
    out.verdict = Verdict::Fail;
    out.difference = "no value".into();
    let why = if fails.is_empty() {
        format!("no run has a value of `{}`", r.metric)
    } else {
        format!("the runs failed: {}", fails.join("; "))
    };
    match (&r.miss, fails.is_empty()) {
        (Some(m), true) => {
            out.category = Some(m.category);
            out.reason = format!("{} ({why})", m.reason);
        }
        _ => {
            out.category = Some(Category::EmulatorLimitation);
            out.reason = why;
        }
    }
}

/// The reason column of a judged row: its note when it passes, else its explanation of the
/// miss (or an open question) and the note.
fn explain(out: &mut RowResult, r: &super::cases::RowDef) {
    if out.verdict == Verdict::Pass {
        out.reason = r.note.clone().unwrap_or_default();
        return;
    }
    match &r.miss {
        Some(m) => {
            out.category = Some(m.category);
            out.reason = m.reason.clone();
        }
        None => {
            out.category = Some(Category::OpenQuestion);
            out.reason = "not explained yet".into();
        }
    }
    if let Some(n) = &r.note {
        out.reason.push_str(&format!(" ({n})"));
    }
}

fn expected_text(crit: &Criterion, r: &super::cases::RowDef) -> String {
    let u = |s: String| with_unit(s, &r.unit);
    match crit {
        Criterion::Target { value, tol, relative: true } => u(format!("{} ± {} %", num(*value), num(tol * 100.0))),
        Criterion::Target { value, tol, relative: false } => u(format!("{} ± {}", num(*value), num(*tol))),
        Criterion::TanLaw { f_hz, rel } => format!("(fs/π)·tan(π·{}/fs) ± {} %", num(*f_hz), num(rel * 100.0)),
        Criterion::Range { min, max, .. } if min.is_finite() && max.is_finite() => u(format!("{}–{}", num(*min), num(*max))),
        Criterion::Range { min, .. } if min.is_finite() => u(format!("≥ {}", num(*min))),
        Criterion::Range { max, .. } => u(format!("≤ {}", num(*max))),
        Criterion::Compare { op, value } => u(format!("{} {}", op.text(), num(*value))),
        Criterion::Than { op, case, metric, factor } => {
            let f = if *factor == 1.0 { String::new() } else { format!("{} × ", num(*factor)) };
            let m = if *metric == r.metric { String::new() } else { format!(" {metric}") };
            format!("{} {f}{case}{m}", op.text())
        }
    }
}

type Judged = (Verdict, Option<f64>, String);

fn judge(
    crit: &Criterion,
    x: f64,
    all: &[f64],
    plan: &Plan,
    records: &[RunRecord],
    c: &super::cases::Case,
    r: &super::cases::RowDef,
) -> Result<Judged, String> {
    let some_seed = |f: &dyn Fn(f64) -> bool| all.iter().any(|&v| f(v));
    Ok(match crit {
        Criterion::Target { value, tol, relative } => judge_target(x, *value, *tol, *relative),
        Criterion::TanLaw { f_hz, rel } => {
            let fs: Vec<f64> = values(plan, records, &c.id, "fs_hz").into_iter().filter_map(|v| v.1).collect();
            let fs = median(&fs).ok_or_else(|| format!("case `{}`: no run has its rate (fs_hz)", c.id))?;
            match tan_law(*f_hz, fs) {
                Some(w) => {
                    let (v, t, d) = judge_target(x, w, *rel, true);
                    (v, t, format!("{d} (tan law at {} Hz: {})", num(fs), num(w)))
                }
                None => (Verdict::Fail, None, format!("{} Hz is above fs/2 = {} Hz", num(*f_hz), num(fs / 2.0))),
            }
        }
        Criterion::Range { min, max, slack } => judge_range(x, *min, *max, *slack),
        Criterion::Compare { op, value } => {
            let v = if op.holds(x, *value) {
                Verdict::Pass
            } else if some_seed(&|s| op.holds(s, *value)) {
                Verdict::Close
            } else {
                Verdict::Fail
            };
            let n = all.iter().filter(|&&s| op.holds(s, *value)).count();
            (v, Some(*value), format!("{n}/{} seeds {} {}", all.len(), op.text(), num(*value)))
        }
        Criterion::Than { op, case, metric, factor } => judge_than(x, *op, case, metric, *factor, plan, records, c, r),
    })
}

/// A number against `value` within `tol` (relative or absolute): ✓ inside, ≈ within twice.
fn judge_target(x: f64, value: f64, tol: f64, relative: bool) -> Judged {
    let d = x - value;
    let bound = if relative { tol * value.abs() } else { tol };
    let v = if d.abs() <= bound {
        Verdict::Pass
    } else if d.abs() <= 2.0 * bound {
        Verdict::Close
    } else {
        Verdict::Fail
    };
    let diff = if !x.is_finite() {
        "never".into()
    } else if relative && value != 0.0 {
        format!("{}{} %", if d >= 0.0 { "+" } else { "" }, num(d / value.abs() * 100.0))
    } else {
        format!("{}{}", if d >= 0.0 { "+" } else { "" }, num(d))
    };
    (v, Some(value), diff)
}

/// A number in `min..=max`: ≈ within the range widened by `slack` (relative).
fn judge_range(x: f64, min: f64, max: f64, slack: f64) -> Judged {
    let (lo, hi) = (min - slack * min.abs(), max + slack * max.abs());
    let v = if (min..=max).contains(&x) {
        Verdict::Pass
    } else if (lo..=hi).contains(&x) {
        Verdict::Close
    } else {
        Verdict::Fail
    };
    let d = if x < min {
        format!("{} below {}", num(min - x), num(min))
    } else if x > max {
        format!("{} above {}", num(x - max), num(max))
    } else {
        "inside".into()
    };
    (v, None, d)
}

/// A phenomenon against another case's median (`factor ×` it): ≈ when some seed holds it
/// against the same seed of the other case.
#[allow(clippy::too_many_arguments)]
fn judge_than(
    x: f64,
    op: Op,
    case: &str,
    metric: &str,
    factor: f64,
    plan: &Plan,
    records: &[RunRecord],
    c: &super::cases::Case,
    r: &super::cases::RowDef,
) -> Judged {
    let other = values(plan, records, case, metric);
    let ov: Vec<f64> = other.iter().filter_map(|v| v.1).collect();
    let Some(om) = median(&ov) else {
        return (Verdict::Fail, None, format!("no value of {metric} in {case}"));
    };
    let bound = factor * om;
    let holds = |a: f64, b: f64| match (a.is_infinite(), b.is_infinite()) {
        // never vs never: not faster, not slower
        (true, true) => matches!(op, Op::Le | Op::Ge),
        _ => op.holds(a, b),
    };
    let mine = values(plan, records, &c.id, &r.metric);
    let pairs: Vec<(f64, f64)> = mine
        .iter()
        .filter_map(|(s, a)| Some((a.as_ref().copied()?, other.iter().find(|o| o.0 == *s)?.1? * factor)))
        .collect();
    let v = if holds(x, bound) {
        Verdict::Pass
    } else if pairs.iter().any(|&(a, b)| holds(a, b)) {
        Verdict::Close
    } else {
        Verdict::Fail
    };
    let d = if x.is_finite() && bound.is_finite() && bound != 0.0 {
        format!("{} × {case} ({})", num(x / om), num(om))
    } else {
        format!("{} against {case}'s {}", num(x), num(om))
    };
    (v, bound.is_finite().then_some(bound), d)
}

/// Counts of ✓, ≈, ✗ and not-runnable rows.
pub fn counts(rows: &[RowResult]) -> [usize; 4] {
    let n = |v: Verdict| rows.iter().filter(|r| r.verdict == v).count();
    [n(Verdict::Pass), n(Verdict::Close), n(Verdict::Fail), n(Verdict::NotRunnable)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(num(11.4432), "11.44");
        assert_eq!(num(0.010832), "0.01083");
        assert_eq!(num(3683.0), "3683");
        assert_eq!(num(-0.98026), "−0.9803");
        assert_eq!(num(3.4028e38), "3.403e38");
        assert_eq!(num(f64::INFINITY), "∞");
        assert_eq!(num(12.0), "12");
    }
}
