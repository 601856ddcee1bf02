//! The text files: the seed's .dat text and the CSV with a time axis (with §5.5's corrected
//! series beside the kernel's).

use super::super::program::{Program, Quantity, Received};
use serde::Serialize;
use std::fmt::Write as _;

/// The seed's .dat text: each array after the other, elements 1 … len−1 (element 0 is
/// skipped, as `for (i=1; i<BUF_SIZE; i++)`), one `"%0.5f\n"` a line. C passes the float
/// to printf as a double; Rust's `{:.5}` of that double is the exact decimal value rounded
/// half-to-even, as glibc's printf gives it (including `-0.00000` and `-inf`).
pub fn format_dat(arrays: &[&[f32]]) -> String {
    let mut s = String::with_capacity(arrays.iter().map(|a| a.len() * 10).sum());
    for a in arrays {
        for &v in a.iter().skip(1) {
            let _ = writeln!(s, "{:.5}", v as f64);
        }
    }
    s
}

/// When each stored point was computed, in seconds of emulated time. The kernel stores one
/// point per `samples_per_point` ADC samples (decimation × results kept: 12 for SDOF, 20 for
/// DDOF, 16·2 for DDOFF). Counting samples from 1, sample `k` arrives at
/// `first_sample_s + k/adc_rate_hz` and point `i` (C index) is stored in the ISR of sample
/// `(i+1)·spp`, so `t(i) = first_sample_s + (i+1)·spp/adc_rate_hz`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeAxis {
    /// The lag: emulated time from the program's start to the start of sampling, one sample
    /// period before the first sample (the run command knows it: set-up code, DM
    /// calibration). 0 by default.
    pub first_sample_s: f64,
    pub adc_rate_hz: f64,
    /// ADC samples per stored point.
    pub samples_per_point: u32,
    /// ADC samples per kernel sample (the decimation counter): the identification runs at
    /// `adc_rate_hz / decimation`, which is the `fs` of its modal formulas (eq. 2.8–2.10).
    /// A kernel that keeps every k-th result (C40DDOFF.C: 2) stores points at 1/k of that.
    pub decimation: u32,
}

impl TimeAxis {
    /// The program's kernel defaults (4 kHz, its decimation and keep rate), lag 0.
    pub fn for_program(p: Program) -> TimeAxis {
        let s = p.spec();
        TimeAxis {
            first_sample_s: 0.0,
            adc_rate_hz: s.adc_rate_hz,
            samples_per_point: s.decimation * s.keep_every,
            decimation: s.decimation,
        }
    }

    /// The kernel's identification rate (Hz): the `fs` of eq. 2.8–2.10 and 5.7.
    pub fn kernel_rate_hz(&self) -> f64 {
        self.adc_rate_hz / self.decimation.max(1) as f64
    }

    /// The time of stored point `i` (C index), seconds.
    pub fn t(&self, i: usize) -> f64 {
        self.first_sample_s + ((i as f64 + 1.0) * self.samples_per_point as f64) / self.adc_rate_hz
    }

    /// Stored points per second.
    pub fn point_rate_hz(&self) -> f64 {
        self.adc_rate_hz / self.samples_per_point as f64
    }
}

/// Column header of an array in the CSV.
fn column(q: Quantity) -> String {
    match q {
        Quantity::Omega(m) => format!("omega{m}_rad_s"),
        Quantity::Zeta(m) => format!("zeta{m}"),
        Quantity::ModalConstant(m) => format!("modal_constant{m}"),
        Quantity::Weight(k) => format!("W{k}"),
    }
}

/// A value in the CSV/JSON: the shortest text that reads back as the same f32 (`inf`,
/// `-inf`, `NaN` as Rust writes them).
fn f32_text(v: f32) -> String {
    format!("{v}")
}

/// §5.5's correction of one mode of the kernel's output, per stored point (C index): the
/// frequency (rad/s) and damping by eq. 5.6–5.8 at the kernel's rate. `None` where the
/// stored values have no underdamped pole pair (ω = 0, overflowed ζ, real poles).
#[derive(Debug, Clone, PartialEq)]
pub struct CorrectedSeries {
    pub mode: u8,
    pub omega: Vec<Option<f64>>,
    pub zeta: Vec<Option<f64>>,
}

/// How [`corrected_series`] gets each point's section.
pub fn correction_method(p: Program) -> &'static str {
    match p {
        Program::Pcsdof => {
            "eq. 5.6-5.8 on the stored weights (a1 = -W2, a2 = -W3, eq. 2.15) at the kernel's rate"
        }
        _ => {
            "eq. 2.8-2.9 inverted to (a1, a2) (eq. 2.5 of the stored omega and zeta), then eq. \
             5.6-5.8, at the kernel's rate"
        }
    }
}

/// The corrected frequency and damping of every mode at every stored point (see
/// [`correction_method`]): PCSDOF keeps the weights, so its section is read from them; the
/// two-mode programs keep only ω and ζ, which eq. 2.5 turns back into the section the
/// kernel's eq. 2.8–2.9 came from. The rate is [`TimeAxis::kernel_rate_hz`].
pub fn corrected_series(r: &Received, axis: &TimeAxis) -> Vec<CorrectedSeries> {
    use c40_peripherals::identify::{correct_bilinear_estimate, corrected_checked};
    let spec = r.spec();
    let fs = axis.kernel_rate_hz();
    let n = r.arrays.iter().map(|a| a.len()).min().unwrap_or(0);
    let find = |q: Quantity| spec.arrays.iter().position(|a| a.quantity == q);
    (1..=r.program.modes())
        .map(|m| {
            let est: Vec<Option<c40_peripherals::identify::ModalEstimate>> = match (
                r.program,
                find(Quantity::Weight(2)),
                find(Quantity::Weight(3)),
            ) {
                (Program::Pcsdof, Some(k2), Some(k3)) => (0..n)
                    .map(|i| {
                        let (a1, a2) = (-(r.arrays[k2][i] as f64), -(r.arrays[k3][i] as f64));
                        corrected_checked(1.0, a1, a2, fs)
                    })
                    .collect(),
                _ => {
                    let (kw, kz) = (find(Quantity::Omega(m)), find(Quantity::Zeta(m)));
                    (0..n)
                        .map(|i| match (kw, kz) {
                            (Some(kw), Some(kz)) => correct_bilinear_estimate(
                                r.arrays[kw][i] as f64,
                                r.arrays[kz][i] as f64,
                                fs,
                            ),
                            _ => None,
                        })
                        .collect()
                }
            };
            CorrectedSeries {
                mode: m,
                omega: est.iter().map(|e| e.map(|e| e.omega)).collect(),
                zeta: est.iter().map(|e| e.map(|e| e.zeta)).collect(),
            }
        })
        .collect()
}

/// The CSV: `i,t_s,` then one column per array in read order, plus `f{m}_hz = ω/2π` after
/// each frequency, then §5.5's corrected values of each mode (`f{m}_corrected_hz`,
/// `zeta{m}_corrected`, empty where there is none, see [`corrected_series`]); rows for
/// i = 1 … BUF_SIZE−1 (the rows of the .dat files).
pub fn format_csv(r: &Received, axis: &TimeAxis) -> String {
    let corrected = corrected_series(r, axis);
    let spec = r.spec();
    let mut s = String::new();
    s.push_str("i,t_s");
    for a in &spec.arrays {
        let _ = write!(s, ",{}", column(a.quantity));
        if let Quantity::Omega(m) = a.quantity {
            let _ = write!(s, ",f{m}_hz");
        }
    }
    for c in &corrected {
        let _ = write!(s, ",f{m}_corrected_hz,zeta{m}_corrected", m = c.mode);
    }
    s.push('\n');
    let n = r.arrays.iter().map(|a| a.len()).min().unwrap_or(0);
    for i in 1..n {
        let _ = write!(s, "{i},{}", axis.t(i));
        for (a, arr) in spec.arrays.iter().zip(&r.arrays) {
            let v = arr[i];
            let _ = write!(s, ",{}", f32_text(v));
            if let Quantity::Omega(_) = a.quantity {
                let _ = write!(s, ",{}", v as f64 / std::f64::consts::TAU);
            }
        }
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| v.to_string());
        for c in &corrected {
            let _ = write!(
                s,
                ",{},{}",
                opt(c.omega[i].map(|w| w / std::f64::consts::TAU)),
                opt(c.zeta[i])
            );
        }
        s.push('\n');
    }
    s
}
