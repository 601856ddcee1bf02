//! What the run knows besides the received arrays: the run's facts (kernel, ISR cycles, DMA,
//! speed), the bench's modes and which identified mode each is compared with.

use serde::Serialize;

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
