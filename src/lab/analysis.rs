//! Analyses of a run's own DM samples, as data: the report's off-line least squares (eq. 3.1,
//! §3.1–3.2) next to the kernel's on-line result, and the spectra of the response and the
//! excitation (Figs 3.10, 5.3, 5.4, 5.27).
//!
//! Both read the conversions the DM made, decimated to the kernel's rate (frames 0, N, 2N, …
//! after the calibration delay: the samples the kernel identifies from), which the run keeps
//! in memory ([`c40_peripherals::bench::Capture`]) — the same codes a `record_adc` recording
//! holds, so [`offline`] of a run equals `c40emu identify` of its recording at `--phase 0`.

use c40_loader::host::output::BenchFacts;
use c40_loader::host::spectrum::{self, Mark, Psd};
use c40_peripherals::bench::Capture;
use c40_peripherals::identify::{fit, sections, Lead, Model, SectionFit};

/// Decimated frames a run keeps for its analyses at most (4 bytes each).
pub const MAX_FRAMES: usize = 10_000_000;

/// The off-line fit of a run (the JSON summary's `run.offline`, the `off-line` console lines).
#[derive(Debug, Clone, PartialEq)]
pub struct Offline {
    pub model: Model,
    /// DM frames converted after the calibration delay.
    pub frames: u64,
    pub decimation: u64,
    /// The kernel's rate, Hz: the `fs` of eq. 2.8–2.10 and 5.7.
    pub fs_hz: f64,
    /// Decimated points fitted.
    pub points: usize,
    pub weights: Vec<f64>,
    /// Each mode's section, by eq. 2.8–2.10 and by §5.5's eq. 5.6–5.8.
    pub modes: Vec<SectionFit>,
}

impl Offline {
    /// The `run.offline` block (what `c40emu identify --json` holds for the fit).
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "method": "least squares W = pinv(P) Y (eq. 3.1) on the recorded DM samples, decimated to the kernel's rate",
            "model": match self.model { Model::Sdof => "sdof", Model::TwoDof => "2dof" },
            "frames": self.frames,
            "decimation": self.decimation,
            "fs_hz": self.fs_hz,
            "points": self.points,
            "weights": self.weights,
            "modes": self.modes,
        })
    }
}

/// Kernel samples the spectra (Welch, [`c40_loader::host::spectrum::welch`]) and the
/// off-line fit need at least.
pub const MIN_POINTS: usize = 16;

fn kept(c: &Capture) -> Result<Vec<[f64; 2]>, String> {
    if c.overflowed() {
        return Err(format!("more than {} frames to keep at decimation {}; decimate more or record less", c.max(), c.every()));
    }
    Ok(c.volts())
}

/// The off-line least squares of `model` on the captured samples at rate `fs`.
pub fn offline(c: &Capture, model: Model, fs: f64) -> Result<Offline, String> {
    let kept = kept(c)?;
    let y: Vec<f64> = kept.iter().map(|v| v[0]).collect();
    let u: Vec<f64> = kept.iter().map(|v| v[1]).collect();
    let w = fit(model, &u, &y, Lead::Skip).map_err(|e| e.to_string())?;
    let modes = sections(model, &w, fs).map_err(|e| e.to_string())?;
    Ok(Offline { model, frames: c.frames(), decimation: c.every(), fs_hz: fs, points: kept.len(), weights: w, modes })
}

/// The spectra of a run: Welch PSDs of the response (channel 0) and the excitation
/// (channel 1) at the kernel's rate, with the bench's modes marked.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectra {
    pub fs_hz: f64,
    /// The bench's plant is chapter 3's Tustin one (its own marks, its title).
    pub tustin: bool,
    pub response: Psd,
    pub excitation: Psd,
    pub marks: Vec<Mark>,
}

/// The spectra of the captured samples (see [`Spectra`]).
pub fn spectra(c: &Capture, fs: f64, bench: Option<&BenchFacts>, tustin: bool) -> Result<Spectra, String> {
    let kept = kept(c)?;
    let resp: Vec<f64> = kept.iter().map(|v| v[0]).collect();
    let exc: Vec<f64> = kept.iter().map(|v| v[1]).collect();
    let (Some(r), Some(e)) = (spectrum::welch(&resp, fs, None), spectrum::welch(&exc, fs, None)) else {
        return Err(format!("{} points at {fs} Hz are too few for a spectrum ({MIN_POINTS} at least)", kept.len()));
    };
    let modes: Vec<f64> = bench.map(|b| b.modes.iter().map(|m| m.f_hz).collect()).unwrap_or_default();
    Ok(Spectra { fs_hz: fs, tustin, marks: spectrum::marks(&modes, fs, tustin), response: r, excitation: e })
}
