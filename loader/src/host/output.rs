//! The host programs' outputs: the seed's .dat text, and the additions — a CSV with a time
//! axis, a JSON summary and (feature `plot`) the figures. Every file is formatted whole in
//! memory and written atomically (temporary file in the same directory, then rename), so an
//! error never leaves a partial file; the same inputs give byte-identical files.

use super::program::{Program, Quantity, Received};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

/// Facts of the run that only the `run` command knows; `None` where it does not say.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct RunFacts {
    /// Which executable ran (file name, or "embedded C40SDOF.OUT").
    pub kernel: Option<String>,
    /// The counted cycle, e.g. "H1 (CLKIN/2, 40 ns)".
    pub cycle_unit: Option<String>,
    /// Cycles spent in the ISR per sample (the busiest vector's).
    pub cycles_per_isr: Option<IsrCycles>,
    /// The other vectors the run took, busiest first (omitted when it took one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub cycles_per_isr_other: Vec<VectorIsrCycles>,
    /// ADC samples the ISR missed (overruns).
    pub lost_samples: Option<u64>,
    /// Emulated time of the run, seconds.
    pub emulated_s: Option<f64>,
    /// Emulated cycles of the run.
    pub emulated_cycles: Option<u64>,
    /// Host wall-clock time of the run, seconds. `c40emu run` leaves it out (null) unless
    /// asked (`--json-wall-time`): it differs from run to run, the rest of the file does not.
    pub wall_s: Option<f64>,
    /// How fast the emulation ran (with `wall_s` only: it depends on the host).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed: Option<SpeedFacts>,
    /// Accesses to unmapped addresses and the policy that served them (omitted when the
    /// caller does not say).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unmapped: Option<UnmappedAccesses>,
    /// What the simulated bench says the kernel should find (omitted for recorded input,
    /// whose truth is unknown).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bench: Option<BenchFacts>,
    /// The report's off-line least squares (eq. 3.1) on the run's recorded DM samples at the
    /// kernel's rate, next to the kernel's on-line result (`c40emu identify`'s JSON; only
    /// when the run recorded: `--record-adc`, `--spectrum`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offline: Option<serde_json::Value>,
    /// The DMA channels that moved words or waited, in channel order (omitted when none
    /// did).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub dma: Vec<DmaFacts>,
}

/// One DMA channel's words and waits over the run (H1 cycles; the chip's
/// `DmaStats`): a wait runs from the cycle the channel could have started its next
/// access to the cycle it did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DmaFacts {
    pub channel: u8,
    pub words: u64,
    /// Waits for room in a comm port's output FIFO (the far end slower than the DMA).
    pub output_waits: u64,
    pub output_wait_cycles: u64,
    /// Waits for a word in a comm port's input FIFO.
    pub input_waits: u64,
    pub input_wait_cycles: u64,
    /// Waits for another synchronisation interrupt.
    pub sync_waits: u64,
    pub sync_wait_cycles: u64,
    /// Cycles its external accesses took from the CPU (DMA priority over the CPU).
    pub cpu_cycles_taken: u64,
}

impl DmaFacts {
    /// The DMA channels of `chip` that moved words or waited, in channel order.
    pub fn of_chip<B: c40_emulator::chip::Board>(chip: &c40_emulator::chip::C40<B>) -> Vec<DmaFacts> {
        (0..6u8)
            .filter_map(|c| {
                let s = chip.dma_stats(c as usize);
                (!s.is_empty()).then_some(DmaFacts {
                    channel: c,
                    words: s.words,
                    output_waits: s.output_waits,
                    output_wait_cycles: s.output_wait_cycles,
                    input_waits: s.input_waits,
                    input_wait_cycles: s.input_wait_cycles,
                    sync_waits: s.sync_waits,
                    sync_wait_cycles: s.sync_wait_cycles,
                    cpu_cycles_taken: s.cpu_cycles_taken,
                })
            })
            .collect()
    }
}

/// `channel 1: 18006 words; waited 97.8 ms (2445120 H1 cycles) in 17997 waits for room in
/// an output FIFO` (ms at the TIM-40's 25 MHz H1).
impl std::fmt::Display for DmaFacts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use c40_emulator::chip::dma::WaitOn;
        let waits = [
            (self.output_waits, self.output_wait_cycles, WaitOn::OutputFull),
            (self.input_waits, self.input_wait_cycles, WaitOn::InputEmpty),
            (self.sync_waits, self.sync_wait_cycles, WaitOn::Sync),
        ];
        let said: Vec<String> = waits
            .iter()
            .filter(|w| w.0 > 0)
            .map(|&(n, c, on)| format!("{:.1} ms ({c} H1 cycles) in {n} wait{} for {}", c as f64 / 25e3, if n == 1 { "" } else { "s" }, on.what()))
            .collect();
        write!(f, "channel {}: {} words; ", self.channel, self.words)?;
        if said.is_empty() {
            write!(f, "no waits")?;
        } else {
            write!(f, "waited {}", said.join(", "))?;
        }
        if self.cpu_cycles_taken > 0 {
            write!(f, "; took {} cycles from the CPU (DMA priority)", self.cpu_cycles_taken)?;
        }
        Ok(())
    }
}

/// Emulation speed of a run: emulated time over wall time, and the CPU's throughput.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct SpeedFacts {
    /// Emulated seconds per wall second.
    pub real_time_factor: f64,
    /// Instructions the CPU executed (fast-forwarded idle passes not counted).
    pub instructions_executed: u64,
    pub instructions_per_s: f64,
    /// H1 cycles of ISR code (first instruction to return) per wall second.
    pub isr_cycles_per_s: f64,
}

impl SpeedFacts {
    /// From the emulated cycles (H1 at 25 MHz), the instructions executed, the ISR
    /// cycles and the wall time.
    pub fn of(cycles: u64, instructions: u64, isr_cycles: u64, wall_s: f64) -> SpeedFacts {
        let w = wall_s.max(1e-9);
        SpeedFacts {
            real_time_factor: cycles as f64 / 25.0e6 / w,
            instructions_executed: instructions,
            instructions_per_s: instructions as f64 / w,
            isr_cycles_per_s: isr_cycles as f64 / w,
        }
    }
}

impl std::fmt::Display for SpeedFacts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.1}× real time; {:.1} M instructions/s ({} executed)",
            self.real_time_factor,
            self.instructions_per_s / 1e6,
            self.instructions_executed
        )?;
        if self.isr_cycles_per_s > 0.0 {
            write!(f, ", ISR code {:.1} M cycles/s", self.isr_cycles_per_s / 1e6)?;
        }
        Ok(())
    }
}

/// The simulated bench's own modal parameters, to compare the identified ones with.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BenchFacts {
    /// The `--bench` preset.
    pub bench: String,
    pub excitation_point: u8,
    pub response_point: u8,
    pub seed: u64,
    /// Channel 0 (response) sensitivity, V per m/s².
    pub accel_v_per_ms2: f64,
    /// Channel 1 (excitation) sensitivity, V per N.
    pub force_v_per_n: f64,
    pub modes: Vec<ExpectedMode>,
}

/// One mode of the bench between its excitation and response point.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ExpectedMode {
    /// Natural frequency of the structure (Hz).
    pub f_hz: f64,
    pub zeta: f64,
    /// ᵢA_pq = ᵢφ_p ᵢφ_q (1/kg), eq. 2.2.
    pub modal_constant_per_kg: f64,
    /// The same in the kernel's units (response volts per excitation volt): what its
    /// modal-constant array should approach.
    pub modal_constant_v_per_v: f64,
    /// Where the kernel's bilinear model puts the frequency at its point rate:
    /// 2·fs·tan(π f/fs)/(2π) (§5.4's warping); `None` at or above the point rate's Nyquist
    /// frequency, which the model cannot represent (the mode aliases). On chapter 3's Tustin
    /// plant (the structure discretised by the bilinear transform at the kernel's rate) the
    /// kernel's inverse bilinear formulas give the mode's own frequency: then `f_hz`.
    pub f_warped_hz: Option<f64>,
}

impl ExpectedMode {
    /// The damping the kernel's eq. 2.8–2.9 report for this mode at rate `fs_hz`: the
    /// bilinear model inflates a lightly damped mode's ζ by 2θ/sin 2θ, θ = π f/fs (§5.4);
    /// `None` where the rate cannot represent the mode (f ≥ fs/2).
    pub fn zeta_warped(&self, fs_hz: f64) -> Option<f64> {
        let theta = std::f64::consts::PI * self.f_hz / fs_hz;
        (self.f_hz < fs_hz / 2.0).then(|| if theta == 0.0 { self.zeta } else { self.zeta * 2.0 * theta / (2.0 * theta).sin() })
    }
}

/// The bench mode each identified mode is compared with (index into `bench`), from the
/// identified modes' mean frequencies (Hz): the closest (identified, bench) pair first, each
/// bench mode and each identified mode used once, the distance taken to the warped
/// frequency where the rate represents the mode, else to the true one. A kernel that
/// identifies more modes than the bench has leaves the farthest unmatched (`None`), and two
/// kernel modes never share a bench mode.
pub fn match_modes(means_hz: &[Option<f64>], bench: &[ExpectedMode]) -> Vec<Option<usize>> {
    let reference = |b: &ExpectedMode| b.f_warped_hz.unwrap_or(b.f_hz);
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (m, f) in means_hz.iter().enumerate() {
        for (k, b) in bench.iter().enumerate() {
            if let Some(f) = f.filter(|f| f.is_finite()) {
                pairs.push(((reference(b) - f).abs(), m, k));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut out = vec![None; means_hz.len()];
    let mut used = vec![false; bench.len()];
    for (_, m, k) in pairs {
        if out[m].is_none() && !used[k] {
            out[m] = Some(k);
            used[k] = true;
        }
    }
    out
}

/// Accesses to addresses where nothing is mapped, under `c40emu run --unmapped`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct UnmappedAccesses {
    /// `"fault"` (the first one stops the run) or `"warn"` (counted; reads give 0, writes
    /// are dropped).
    pub policy: String,
    pub reads: u64,
    pub writes: u64,
}

/// ISR cost statistics (in [`RunFacts::cycle_unit`] cycles).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct IsrCycles {
    pub min: u64,
    pub mean: f64,
    pub max: u64,
    /// How many ISR calls the statistics cover.
    pub calls: u64,
    /// The sample period in the same cycles (6250 H1 cycles at 4 kHz), for comparison.
    pub period: Option<u64>,
    /// The service's 99th percentile (nearest rank), when the run measured it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub p99: Option<u64>,
    /// The largest response (request → end of the RETI: latency + service).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_response: Option<u64>,
    /// Invocations whose response exceeded `period`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overruns: Option<u64>,
    /// Samples the DM overwrote, unread, while an ISR ran (the ISR did not take one sample
    /// before the next came), when the board counts them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lost_in_isr: Option<u64>,
}

/// One more vector's [`IsrCycles`], its fields beside `vector`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct VectorIsrCycles {
    /// The vector number (offset from IVTP: 0x02 TINT0, 0x04 IIOF1, …).
    pub vector: u8,
    #[serde(flatten)]
    pub cycles: IsrCycles,
}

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

/// File names of the additions: `<PROGRAM>.csv`, `<PROGRAM>.json` (e.g. `PCSDOF.csv`).
pub fn csv_name(p: Program) -> String {
    format!("{}.csv", p.spec().name)
}
pub fn summary_name(p: Program) -> String {
    format!("{}.json", p.spec().name)
}

/// Options of [`write_outputs`].
#[derive(Debug, Clone, Default)]
pub struct OutputOptions {
    /// First stored point of the averages (`None`: the second half).
    pub average_from: Option<usize>,
    /// Draw the PNG and SVG figures (feature `plot`; ignored without it).
    pub plots: bool,
}

/// Write the CSV, the JSON summary and (if asked) the figures into `dir` (created if
/// missing); returns the paths in write order.
pub fn write_outputs(
    dir: &Path,
    r: &Received,
    axis: &TimeAxis,
    facts: &RunFacts,
    opts: &OutputOptions,
) -> Result<Vec<PathBuf>, super::HostError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| super::HostError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut out = Vec::new();
    let p = dir.join(csv_name(r.program));
    crate::coff::write_file_atomic(&p, format_csv(r, axis).as_bytes()).map_err(io(&p))?;
    out.push(p);
    let p = dir.join(summary_name(r.program));
    let s = summary(r, axis, facts, opts.average_from);
    crate::coff::write_file_atomic(&p, format_summary(&s).as_bytes()).map_err(io(&p))?;
    out.push(p);
    #[cfg(feature = "plot")]
    if opts.plots {
        for fig in super::plot::figures(r, axis, facts, opts.average_from) {
            let png = super::plot::render_png(&fig).map_err(|e| super::HostError::Io {
                path: dir.join(&fig.stem),
                error: std::io::Error::other(e),
            })?;
            let p = dir.join(format!("{}.png", fig.stem));
            crate::coff::write_file_atomic(&p, &png).map_err(io(&p))?;
            out.push(p);
            let svg = super::plot::render_svg(&fig).map_err(|e| super::HostError::Io {
                path: dir.join(&fig.stem),
                error: std::io::Error::other(e),
            })?;
            let p = dir.join(format!("{}.svg", fig.stem));
            crate::coff::write_file_atomic(&p, svg.as_bytes()).map_err(io(&p))?;
            out.push(p);
        }
    }
    Ok(out)
}
