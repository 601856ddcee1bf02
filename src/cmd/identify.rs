//! `c40emu identify REC.csv|REC.wav --model sdof|2dof --fs HZ [--phase K] [--skip N]
//! [--json FILE]`: the report's off-line least-squares identification (§3.1, §3.2: eq. 3.1,
//! MATLAB's `pinv`) on a recording — what `c40emu run --record-adc` writes, or any file in
//! the `--input` formats (channel 0 = response, channel 1 = excitation).
//!
//! The recording's rate comes from the file (WAV header; the `cycle` column of a codes CSV;
//! the `t` column of a volts CSV). `--fs` is the identification rate: the recording is
//! decimated by `rate / fs`, which must be a whole number (the kernels' `counter == N`),
//! keeping frames `phase, phase + N, …`. Each mode is printed twice: by the kernels' inverse
//! bilinear formulas (eq. 2.8–2.10) and by §5.5's z-domain mapping (eq. 5.6–5.8, "corrected").
//! (`c40emu run` computes the same fit on the run's own samples: `c40emu::lab::analysis`.)
//!
//! `--online --alpha A [--precision c40|double]`: the kernels' own identification instead
//! ([`online`]); `--model ddoff` (C40DDOFF.C, `--alpha2 B` too) is on-line only.

mod online;

use std::path::PathBuf;

use c40_peripherals::bench::{InputRecording, RecordingSource};
use c40_peripherals::identify::{fit, sections, Lead, Model};

/// At most this many decimated frames are kept (16 bytes each): 10 M = 160 MB.
const MAX_POINTS: usize = 10_000_000;

#[derive(clap::Args)]
pub struct Args {
    /// The recording (.csv or .wav).
    pub file: PathBuf,
    /// The linear combiner: sdof (eq. 2.15, 3 weights) or 2dof (eq. 2.19, 7 weights); with
    /// --online also ddoff (C40DDOFF.C: sdof twice, behind a low-pass and a band-pass).
    #[arg(long, value_enum)]
    pub model: ModelArg,
    /// Identification rate (Hz); the recording's rate must be a whole multiple of it.
    #[arg(long, value_name = "HZ")]
    pub fs: f64,
    /// Which frame of each group of rate/fs the decimation keeps (0-based; default 0, or
    /// with --online where the kernel's counter puts it after --calibration-frames).
    #[arg(long, value_name = "K")]
    pub phase: Option<u64>,
    /// Leave out the first N decimated points (e.g. a transient).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub skip: usize,
    /// Write the result as JSON (atomically).
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    #[command(flatten)]
    pub online: online::Args,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    Sdof,
    #[value(name = "2dof")]
    TwoDof,
    Ddoff,
}

/// The decimation that takes `rate` to `fs`, or an error naming both and the nearest rates.
pub fn decimation(rate: f64, fs: f64) -> Result<u64, String> {
    if !(fs.is_finite() && fs > 0.0) {
        return Err(format!("--fs {fs}: must be a positive rate in Hz"));
    }
    if fs > rate * (1.0 + 1e-9) {
        return Err(format!("--fs {fs}: above the recording's rate of {rate} Hz"));
    }
    let n = (rate / fs).round().max(1.0);
    // The rate of a codes CSV is measured from whole H1 cycles: allow that much.
    if ((rate / n) - fs).abs() > 1e-6 * fs {
        let lo = (rate / fs).floor().max(1.0);
        return Err(format!(
            "--fs {fs}: the recording's rate {rate} Hz is not a whole multiple of it ({:.4} samples \
             per point); nearest: {} Hz (÷{lo}) or {} Hz (÷{})",
            rate / fs,
            rate / lo,
            rate / (lo + 1.0),
            lo + 1.0
        ));
    }
    Ok(n as u64)
}

pub fn run(a: Args) -> Result<(), super::Error> {
    if a.online.online {
        return online::run(a);
    }
    online::refuse_online_only(&a.online)?;
    let phase = a.phase.unwrap_or(0);
    let shown = a.file.display().to_string();
    let model = match a.model {
        ModelArg::Sdof => Model::Sdof,
        ModelArg::TwoDof => Model::TwoDof,
        ModelArg::Ddoff => {
            return Err("identify: --model ddoff is C40DDOFF.C's on-line identification: add --online --alpha A --alpha2 B (off-line, fit each band with --model sdof)".into())
        }
    };
    let rec = InputRecording::new(&a.file);
    let (frames, rate) = RecordingSource::rate_and_len(&rec).map_err(|e| format!("identify: {e}"))?;
    let rate = rate.ok_or_else(|| format!("identify: {shown}: one frame only, no rate can be read from it"))?;
    let n = decimation(rate, a.fs).map_err(|e| format!("identify: {shown}: {e}"))?;
    if phase >= n {
        return Err(format!("identify: --phase {phase}: must be below the decimation {n}").into());
    }
    let (kept, _, _) = RecordingSource::read_decimated(&rec, n, phase, MAX_POINTS).map_err(|e| format!("identify: {e}"))?;
    let kept = kept.get(a.skip..).unwrap_or(&[]);
    let y: Vec<f64> = kept.iter().map(|v| v[0]).collect();
    let u: Vec<f64> = kept.iter().map(|v| v[1]).collect();
    let w = fit(model, &u, &y, Lead::Skip).map_err(|e| format!("identify: {shown}: {e}"))?;
    let secs = sections(model, &w, a.fs).map_err(|e| format!("identify: {shown}: {e}"))?;

    println!("recording   {shown}: {frames} frames at {rate:.3} Hz; every {n}th from frame {phase}, {} points at {} Hz", kept.len(), a.fs);
    println!("model       {} (eq. {}), least squares W = P⁺Y (eq. 3.1) on {} rows", match model {
        Model::Sdof => "one mode",
        Model::TwoDof => "two modes",
    }, match model {
        Model::Sdof => "2.15",
        Model::TwoDof => "2.19",
    }, kept.len().saturating_sub(model.lags()));
    for (i, wi) in w.iter().enumerate() {
        println!("W{}          {wi:.4}   ({wi:e})", i + 1);
    }
    let show = |m: &Option<c40_peripherals::identify::ModalEstimate>| match m {
        Some(m) => format!("f = {:.4} Hz (ω = {:.3} rad/s), ζ = {:.5}, modal constant {:.4}", m.omega / std::f64::consts::TAU, m.omega, m.zeta, m.modal_constant),
        None => "- (no real value: not an underdamped pole pair)".into(),
    };
    for (i, s) in secs.iter().enumerate() {
        println!("mode {}      bilinear (eq. 2.8-2.10):  {}", i + 1, show(&s.bilinear));
        println!("            corrected (eq. 5.6-5.8): {}", show(&s.corrected));
    }
    if let Some(p) = &a.json {
        let j = serde_json::json!({
            "recording": shown,
            "frames": frames,
            "rate_hz": rate,
            "fs_hz": a.fs,
            "decimation": n,
            "phase": phase,
            "skip": a.skip,
            "points": kept.len(),
            "model": match model { Model::Sdof => "sdof", Model::TwoDof => "2dof" },
            "weights": w,
            "modes": secs,
        });
        let mut t = serde_json::to_string_pretty(&j)?;
        t.push('\n');
        c40_loader::coff::write_file_atomic(p, t.as_bytes()).map_err(|e| format!("identify: --json {}: {e}", p.display()))?;
        println!("files       {}", p.display());
    }
    Ok(())
}
