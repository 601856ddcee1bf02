//! The JSON summary: the last and averaged modal parameters and weights, §5.5's corrected
//! modes, the .dat files and read failures, with the run's facts.

use super::super::program::{Program, Quantity, Received};
use super::{corrected_series, correction_method, RunFacts, TimeAxis};
use serde::Serialize;

/// Which stored points the averages cover: C indices `from_index ..= to_index`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AverageWindow {
    pub from_index: usize,
    pub to_index: usize,
    pub from_s: f64,
    pub to_s: f64,
    /// Points in the window with a finite value in every averaged array.
    pub finite_points: usize,
}

/// One mode's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModalParameters {
    pub omega_rad_s: Option<f64>,
    pub f_hz: Option<f64>,
    pub zeta: Option<f64>,
    pub modal_constant: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeSummary {
    pub mode: u8,
    /// At the last stored point (index BUF_SIZE−1).
    #[serde(rename = "final")]
    pub last: ModalParameters,
    /// Mean over [`Summary::average_window`] (estimates only: no ±∞/NaN, no saturated
    /// value ≥ 1e30).
    pub average: ModalParameters,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WeightsSummary {
    #[serde(rename = "final")]
    pub last: Vec<Option<f64>>,
    pub average: Vec<Option<f64>>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DatFileSummary {
    pub name: String,
    /// The host arrays it holds, in order.
    pub arrays: Vec<String>,
    pub lines: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReadFailureSummary {
    pub array: String,
    pub function: String,
    pub code: u16,
    pub name: String,
    pub detail: String,
    pub words_received: usize,
    pub dsp: Option<String>,
}

/// The JSON summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub program: String,
    pub source: String,
    pub c40_file: String,
    pub buf_size: usize,
    /// The count word `send_msg` sent before each array (NumToRec1), in read order.
    pub count_words: Vec<u32>,
    pub dat_files: Vec<DatFileSummary>,
    pub time_axis: TimeAxisSummary,
    pub average_window: AverageWindow,
    pub modes: Vec<ModeSummary>,
    /// PCSDOF only.
    pub weights: Option<WeightsSummary>,
    /// §5.5's z-domain correction of every mode (eq. 5.6–5.8).
    pub corrected: CorrectedSummary,
    pub read_failures: Vec<ReadFailureSummary>,
    pub run: RunFacts,
}

/// The `corrected` block of the JSON summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrectedSummary {
    /// How each point's section was obtained (see [`correction_method`]).
    pub method: String,
    /// The rate of eq. 5.7 (the kernel's fs).
    pub fs_hz: f64,
    pub modes: Vec<CorrectedMode>,
}

/// One mode's corrected values: at the last point and the mean over the average window
/// (points without a value are left out; `points` says how many had one).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CorrectedMode {
    pub mode: u8,
    #[serde(rename = "final")]
    pub last: CorrectedValue,
    pub average: CorrectedValue,
    pub points_with_value: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CorrectedValue {
    pub omega_rad_s: Option<f64>,
    pub f_hz: Option<f64>,
    pub zeta: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeAxisSummary {
    #[serde(flatten)]
    pub axis: TimeAxis,
    pub point_rate_hz: f64,
    /// t of the first and last rows of the .dat files (indices 1 and BUF_SIZE−1).
    pub t_first_s: f64,
    pub t_last_s: f64,
}

fn finite(v: f32) -> Option<f64> {
    v.is_finite().then_some(v as f64)
}

/// A magnitude at or above this is an overflow, not data (the C40's float saturates at
/// 3.4028·10³⁸): the summary's means leave such values out, the plots' axes ignore them
/// (`plot::axis`) and the lab's divergence test (`c40emu::lab::figures::OVERFLOW`) is this
/// constant.
pub const SATURATED: f64 = 1e30;

/// The mean of the values that are estimates: not ±∞/NaN and below the C40's saturated
/// float ([`SATURATED`]: a kernel's division by ω = 0 returns the largest number, §5.4.2),
/// so a few overflowed points do not make the mean 10³⁷.
fn mean(vals: impl Iterator<Item = f32>) -> Option<f64> {
    let (mut sum, mut n) = (0f64, 0usize);
    for v in vals.filter(|v| v.is_finite() && f64::from(v.abs()) < SATURATED) {
        sum += v as f64;
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

/// The stored points a summary reads: the last one and the averaged window `from ..= last`.
struct Points<'a> {
    r: &'a Received,
    /// Points per array (the shortest array's length).
    n: usize,
    last: usize,
    from: usize,
}

impl<'a> Points<'a> {
    /// `average_from` is a C index; `None`: the second half, BUF_SIZE/2 …; never before
    /// point 1 (element 0 is not stored in the .dat files) when there is one.
    fn new(r: &'a Received, average_from: Option<usize>) -> Self {
        let n = r.arrays.iter().map(|a| a.len()).min().unwrap_or(0);
        let last = n.saturating_sub(1);
        let from = average_from
            .unwrap_or(n / 2)
            .min(last)
            .max(if n > 1 { 1 } else { 0 });
        Points { r, n, last, from }
    }

    fn at_last(&self, a: &[f32]) -> Option<f64> {
        a.get(self.last).copied().and_then(finite)
    }

    fn avg(&self, a: &[f32]) -> Option<f64> {
        mean(
            a[self.from.min(a.len())..=self.last.min(a.len().saturating_sub(1))]
                .iter()
                .copied(),
        )
    }

    /// `f` of the array holding `q`, if the program has one.
    fn pick(&self, q: Quantity, f: &dyn Fn(&[f32]) -> Option<f64>) -> Option<f64> {
        let spec = self.r.spec();
        spec.arrays
            .iter()
            .position(|a| a.quantity == q)
            .and_then(|k| f(&self.r.arrays[k]))
    }

    fn params(&self, m: u8, f: &dyn Fn(&[f32]) -> Option<f64>) -> ModalParameters {
        let omega = self.pick(Quantity::Omega(m), f);
        ModalParameters {
            omega_rad_s: omega,
            f_hz: omega.map(|w| w / std::f64::consts::TAU),
            zeta: self.pick(Quantity::Zeta(m), f),
            modal_constant: self.pick(Quantity::ModalConstant(m), f),
        }
    }

    /// Mean of the values in the window that exist.
    fn mean_opt(&self, v: &[Option<f64>]) -> Option<f64> {
        let xs: Vec<f64> = v
            .get(self.from..=self.last)
            .unwrap_or(&[])
            .iter()
            .flatten()
            .copied()
            .collect();
        (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
    }

    /// Points in the window with a finite value in every array.
    fn finite_points(&self) -> usize {
        if self.n == 0 {
            0
        } else {
            (self.from..=self.last)
                .filter(|&i| self.r.arrays.iter().all(|a| a[i].is_finite()))
                .count()
        }
    }
}

/// The summary of a run. The averages cover the stored points from `average_from` (C
/// index; `None`: the second half, BUF_SIZE/2 …) to the last.
pub fn summary(
    r: &Received,
    axis: &TimeAxis,
    facts: &RunFacts,
    average_from: Option<usize>,
) -> Summary {
    let spec = r.spec();
    let p = Points::new(r, average_from);
    let (from, last) = (p.from, p.last);
    Summary {
        program: spec.name.to_string(),
        source: spec.source.to_string(),
        c40_file: spec.c40_file.to_string(),
        buf_size: p.n,
        count_words: r.counts.to_vec(),
        dat_files: dat_file_summaries(r),
        time_axis: TimeAxisSummary {
            axis: *axis,
            point_rate_hz: axis.point_rate_hz(),
            t_first_s: axis.t(1),
            t_last_s: axis.t(last),
        },
        average_window: AverageWindow {
            from_index: from,
            to_index: last,
            from_s: axis.t(from),
            to_s: axis.t(last),
            finite_points: p.finite_points(),
        },
        modes: mode_summaries(&p),
        weights: weights_summary(&p),
        corrected: corrected_summary(&p, axis),
        read_failures: read_failure_summaries(r),
        run: facts.clone(),
    }
}

/// Each mode's ω, f, ζ and modal constant at the last point and averaged.
fn mode_summaries(p: &Points<'_>) -> Vec<ModeSummary> {
    (1..=p.r.program.modes())
        .map(|m| ModeSummary {
            mode: m,
            last: p.params(m, &|a| p.at_last(a)),
            average: p.params(m, &|a| p.avg(a)),
        })
        .collect()
}

/// PCSDOF's three weights at the last point and averaged; `None` for the other programs.
fn weights_summary(p: &Points<'_>) -> Option<WeightsSummary> {
    let pick = |k: u8, f: &dyn Fn(&[f32]) -> Option<f64>| p.pick(Quantity::Weight(k), f);
    (p.r.program == Program::Pcsdof).then(|| WeightsSummary {
        last: (1..=3).map(|k| pick(k, &|a| p.at_last(a))).collect(),
        average: (1..=3).map(|k| pick(k, &|a| p.avg(a))).collect(),
    })
}

/// §5.5's z-domain correction of every mode (eq. 5.6–5.8) at the last point and averaged.
fn corrected_summary(p: &Points<'_>, axis: &TimeAxis) -> CorrectedSummary {
    let (from, last) = (p.from, p.last);
    let value = |w: Option<f64>, z: Option<f64>| CorrectedValue {
        omega_rad_s: w,
        f_hz: w.map(|w| w / std::f64::consts::TAU),
        zeta: z,
    };
    CorrectedSummary {
        method: correction_method(p.r.program).to_string(),
        fs_hz: axis.kernel_rate_hz(),
        modes: corrected_series(p.r, axis)
            .iter()
            .map(|c| CorrectedMode {
                mode: c.mode,
                last: value(
                    c.omega.get(last).copied().flatten(),
                    c.zeta.get(last).copied().flatten(),
                ),
                average: value(p.mean_opt(&c.omega), p.mean_opt(&c.zeta)),
                points_with_value: c
                    .omega
                    .get(from..=last)
                    .unwrap_or(&[])
                    .iter()
                    .filter(|v| v.is_some())
                    .count(),
            })
            .collect(),
    }
}

/// The seed's .dat files: the host arrays each holds and its line count.
fn dat_file_summaries(r: &Received) -> Vec<DatFileSummary> {
    let spec = r.spec();
    spec.files
        .iter()
        .map(|f| DatFileSummary {
            name: f.name.to_string(),
            arrays: f
                .arrays
                .iter()
                .map(|&k| spec.arrays[k].host.to_string())
                .collect(),
            lines: f
                .arrays
                .iter()
                .map(|&k| r.arrays[k].len().saturating_sub(1))
                .sum(),
        })
        .collect()
}

/// The array reads that failed, with the NetAPI return code and what arrived.
fn read_failure_summaries(r: &Received) -> Vec<ReadFailureSummary> {
    let spec = r.spec();
    r.read_failures
        .iter()
        .map(|f| ReadFailureSummary {
            array: spec.arrays[f.array].host.to_string(),
            function: f.function.to_string(),
            code: f.error.rc.code(),
            name: f.error.rc.name().to_string(),
            detail: f.error.detail.clone(),
            words_received: f.error.transferred,
            dsp: f.error.dsp.as_ref().map(|d| d.to_string()),
        })
        .collect()
}

/// The summary as pretty JSON with a final newline (non-finite numbers become `null`).
pub fn format_summary(s: &Summary) -> String {
    let mut t = serde_json::to_string_pretty(s).expect("the summary serializes");
    t.push('\n');
    t
}
