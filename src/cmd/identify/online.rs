//! `c40emu identify REC --online --model sdof|2dof|ddoff --fs HZ --alpha A [--alpha2 B]
//! [--precision c40|double] [--filter on|off] [--calibration-frames Z] [--phase K] [--points N]
//! [--store-every K] [--csv F] [--json F]`: the seed kernels' on-line identification
//! (C40SDOF.C, C40DDOF.C, C40DDOFF.C: conversion, pre-filter at the DM rate, `counter == N`,
//! NLMS, eq. 2.8–2.10, the `count2 == K` store) on a recording's DM codes, in the C40's
//! arithmetic as the compiled kernel does it or in double precision
//! ([`c40emu::online`]).

use std::fmt::Write as _;
use std::path::PathBuf;

use c40_peripherals::bench::{InputRecording, RecordingSource};
use c40_peripherals::crystal_dm::adc_code;
use c40emu::online::{self, Model, Point, Precision, Setup};

#[derive(clap::Args)]
pub struct Args {
    /// Run the kernel's on-line identification (NLMS) instead of the off-line least squares.
    #[arg(long)]
    pub online: bool,
    /// The kernel's step size `alpha` (--online).
    #[arg(long, value_name = "A")]
    pub alpha: Option<f64>,
    /// C40DDOFF.C's `alpha2`, the second (band-passed) mode's step size (--online --model
    /// ddoff; --alpha is its `alpha1`).
    #[arg(long, value_name = "B")]
    pub alpha2: Option<f64>,
    /// The arithmetic (--online): c40 (the compiled kernel's, default) or double (f64).
    #[arg(long, value_enum)]
    pub precision: Option<PrecisionArg>,
    /// The kernel's Butterworth pre-filter (--online; off = `--kernel-opt filter=off`; for
    /// ddoff, which no run can do, both modes then see the unfiltered signals).
    #[arg(long, value_enum)]
    pub filter: Option<OnOff>,
    /// The DM's zero calibration frames the ISR ran on before the recording's frame 0
    /// (--online; 3999 for a `run` at 4 kHz with the default 1 s --adc-lag).
    #[arg(long, value_name = "Z")]
    pub calibration_frames: Option<u64>,
    /// Stop after N stored identification steps, those on calibration frames included
    /// (--online; the run's --points, 3000 by default there).
    #[arg(long, value_name = "N")]
    pub points: Option<usize>,
    /// Store the K-th of every K identification steps, as `run --kernel-opt store_every=K`
    /// (--online; the kernel's own by default: 1 for sdof and 2dof, 2 for ddoff).
    #[arg(long, value_name = "K")]
    pub store_every: Option<u64>,
    /// Write every stored step (weights and modes) as CSV, atomically (--online).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum PrecisionArg {
    C40,
    Double,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OnOff {
    On,
    Off,
}

/// The on-line options given without `--online`: an error naming the first.
pub fn refuse_online_only(a: &Args) -> Result<(), String> {
    let given = [
        ("--alpha", a.alpha.is_some()),
        ("--alpha2", a.alpha2.is_some()),
        ("--precision", a.precision.is_some()),
        ("--filter", a.filter.is_some()),
        ("--calibration-frames", a.calibration_frames.is_some()),
        ("--points", a.points.is_some()),
        ("--store-every", a.store_every.is_some()),
        ("--csv", a.csv.is_some()),
    ];
    match given.iter().find(|g| g.1) {
        Some((name, _)) => Err(format!("identify: {name} is an option of --online (the kernel's identification); add --online or leave it out")),
        None => Ok(()),
    }
}

/// How the printed kernels write their `fs=` (two decimals, or none: 333.33, 100), as
/// `run --decimate`/`--fs` write it into the C.
fn fs_text(fs: f64) -> String {
    if fs.fract() == 0.0 {
        format!("{fs:.0}")
    } else {
        format!("{fs:.2}")
    }
}

pub fn run(a: super::Args) -> Result<(), crate::cmd::Error> {
    let o = &a.online;
    let shown = a.file.display().to_string();
    let alpha = o.alpha.ok_or("identify: --online needs --alpha A (the kernel's step size, e.g. 0.1)")?;
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(format!("identify: --alpha {alpha}: must be a positive number").into());
    }
    if a.skip != 0 {
        return Err("identify: --skip is for the off-line fit; --online adapts from the first point (use --points to stop early)".into());
    }
    if o.points == Some(0) {
        return Err("identify: --points 0: must be at least 1".into());
    }
    let model = match a.model {
        super::ModelArg::Sdof => Model::Sdof,
        super::ModelArg::TwoDof => Model::TwoDof,
        super::ModelArg::Ddoff => Model::Ddoff,
    };
    let store_every = o.store_every.unwrap_or(model.own_store_every());
    let max = c40emu::lab::kernel_opts::MAX_STORE_EVERY;
    if !(1..=u64::from(max)).contains(&store_every) {
        return Err(format!("identify: --store-every {store_every}: must be 1..={max} (as run's --kernel-opt store_every)").into());
    }
    let alpha2 = match (model, o.alpha2) {
        (Model::Ddoff, Some(b)) => b,
        (Model::Ddoff, None) => return Err("identify: --model ddoff needs --alpha2 B (C40DDOFF.C's alpha2, the second mode's step size; --alpha is its alpha1)".into()),
        (_, Some(_)) => return Err("identify: --alpha2 is C40DDOFF.C's second step size: for --model ddoff only".into()),
        (_, None) => 0.0,
    };
    if !(alpha2.is_finite() && alpha2 >= 0.0) || (model == Model::Ddoff && alpha2 == 0.0) {
        return Err(format!("identify: --alpha2 {alpha2}: must be a positive number").into());
    }
    let precision = match o.precision.unwrap_or(PrecisionArg::C40) {
        PrecisionArg::C40 => Precision::C40,
        PrecisionArg::Double => Precision::Double,
    };
    let rec = InputRecording::new(&a.file);
    let (volts, frames, rate) = RecordingSource::read_decimated(&rec, 1, 0, super::MAX_POINTS).map_err(|e| {
        let e = e.to_string();
        // The kernel filters every frame: "decimate more" does not apply here.
        match e.contains("frames to keep") {
            true => format!("identify: {shown}: --online reads every frame, at most {} (42 min at 4 kHz); use a shorter recording", super::MAX_POINTS),
            false => format!("identify: {e}"),
        }
    })?;
    let rate = rate.ok_or_else(|| format!("identify: {shown}: one frame only, no rate can be read from it"))?;
    let n = super::decimation(rate, a.fs).map_err(|e| format!("identify: {shown}: {e}"))?;
    let z = o.calibration_frames.unwrap_or(0);
    if z > super::MAX_POINTS as u64 {
        return Err(format!("identify: --calibration-frames {z}: at most {}", super::MAX_POINTS).into());
    }
    let counter_start = match a.phase {
        Some(k) if k >= n => return Err(format!("identify: --phase {k}: must be below the decimation {n}").into()),
        Some(k) => (n - (z + k + 1) % n) % n,
        None => 0,
    };
    let codes: Vec<[i16; 2]> = volts.iter().map(|v| [adc_code(v[0]), adc_code(v[1])]).collect();
    drop(volts);
    let setup = Setup {
        model,
        precision,
        decimation: n,
        zero_frames: z,
        counter_start,
        alpha,
        alpha2,
        fs_text: fs_text(a.fs),
        filter: o.filter != Some(OnOff::Off),
        store_every,
        points: o.points,
    };
    let pts = online::identify(&setup, &codes).map_err(|e| format!("identify: {shown}: {e}"))?;
    if pts.len() < 2 {
        return Err(format!("identify: {shown}: {} identification step(s) from {frames} frames at decimation {n}; need at least 2 (a longer recording or a smaller decimation)", pts.len()).into());
    }
    report(&a, &setup, &pts, frames, rate)?;
    Ok(())
}

fn report(a: &super::Args, s: &Setup, pts: &[Point], frames: u64, rate: f64) -> Result<(), crate::cmd::Error> {
    let shown = a.file.display().to_string();
    let c40 = s.precision == Precision::C40;
    let last = &pts[pts.len() - 1];
    let first_rec = pts.iter().find(|p| p.frame >= 0).map(|p| p.frame);
    let tail = &pts[pts.len() - (pts.len() / 10).max(1)..];
    let (kernel, eq) = match s.model {
        Model::Sdof => ("C40SDOF.C", "2.15"),
        Model::TwoDof => ("C40DDOF.C", "2.19"),
        Model::Ddoff => ("C40DDOFF.C", "2.15 per mode"),
    };
    let alphas = match s.model {
        Model::Ddoff => format!("alpha1 = {}, alpha2 = {}", s.alpha, s.alpha2),
        _ => format!("alpha = {}", s.alpha),
    };
    // C40SDOF.C's store_every patch counts in `kept`, the others' in `count2`.
    let count = if s.model == Model::Sdof { "kept" } else { "count2" };
    let own = if s.store_every == s.model.own_store_every() { "the kernel's own" } else { "as --kernel-opt store_every" };
    let steps = match s.store_every {
        1 => format!("{} steps, every step stored ({own})", pts.len()),
        k => format!("{} steps stored, step {k} of every {k} ({count} == {k}: store_every {k}, {own})", pts.len()),
    };
    println!("recording   {shown}: {frames} frames at {rate:.3} Hz; the kernel's counter == {}, after {} zero calibration frames; first step on a recorded frame: {}", s.decimation, s.zero_frames, first_rec.map_or("none".into(), |f| format!("frame {f}")));
    println!("online      {kernel}'s NLMS (eq. {eq}), {alphas}, fs = {}, filter {}, {} arithmetic; {steps}",
        s.fs_text, if s.filter { "on" } else { "off" },
        if c40 { "the C40's (F40 registers, singles in memory, DIV_F40, rts40 sqrt)" } else { "double-precision" });
    if s.model == Model::Ddoff {
        println!("weights     W1-W3: the low-passed mode's; W4-W6: the band-passed mode's (W1b-W3b)");
    }
    for (i, w) in last.weights.iter().enumerate() {
        println!("W{}          {w:.6}   ({})", i + 1, num(*w, c40));
    }
    let diverged = pts.iter().position(|p| p.weights.iter().any(|w| !w.is_finite() || w.abs() > 1e30));
    if let Some(k) = diverged {
        println!("diverged    a weight is beyond 1e30 or not finite from step {k} (frame {})", pts[k].frame);
    }
    for m in 0..last.modes.len() {
        let show = |v: [f64; 3]| format!("f = {:.4} Hz (ω = {:.3} rad/s), ζ = {:.5}, modal constant {:.4}", v[0] / std::f64::consts::TAU, v[0], v[1], v[2]);
        let mean = mean_mode(tail, m);
        println!("mode {}      final: {}", m + 1, show(last.modes[m]));
        println!("            mean of the last 10 % ({} steps, spikes left out): {}", tail.len(), show(mean));
    }
    let mut files = Vec::new();
    if let Some(p) = &a.online.csv {
        let t = csv(s, pts);
        c40_loader::coff::write_file_atomic(p, t.as_bytes()).map_err(|e| format!("identify: --csv {}: {e}", p.display()))?;
        files.push(p.display().to_string());
    }
    if let Some(p) = &a.json {
        let mut t = serde_json::to_string_pretty(&json(a, s, pts, frames, rate, diverged))?;
        t.push('\n');
        c40_loader::coff::write_file_atomic(p, t.as_bytes()).map_err(|e| format!("identify: --json {}: {e}", p.display()))?;
        files.push(p.display().to_string());
    }
    if !files.is_empty() {
        println!("files       {}", files.join(", "));
    }
    Ok(())
}

/// The `--json` result: the set-up, the final weights, per mode the final step and the mean
/// of the last 10 %.
fn json(a: &super::Args, s: &Setup, pts: &[Point], frames: u64, rate: f64, diverged: Option<usize>) -> serde_json::Value {
    let shown = a.file.display().to_string();
    let c40 = s.precision == Precision::C40;
    let last = &pts[pts.len() - 1];
    let first_rec = pts.iter().find(|p| p.frame >= 0).map(|p| p.frame);
    let tail = &pts[pts.len() - (pts.len() / 10).max(1)..];
    let kernel = match s.model {
        Model::Sdof => "C40SDOF.C",
        Model::TwoDof => "C40DDOF.C",
        Model::Ddoff => "C40DDOFF.C",
    };
    let mode = |v: [f64; 3]| serde_json::json!({"omega_rad_s": v[0], "f_hz": v[0] / std::f64::consts::TAU, "zeta": v[1], "modal_constant": v[2]});
    serde_json::json!({
        "recording": shown,
        "frames": frames,
        "rate_hz": rate,
        "fs_hz": a.fs,
        "online": {
            "kernel": kernel,
            "precision": if c40 { "c40" } else { "double" },
            "alpha": s.alpha,
            "alpha2": (s.model == Model::Ddoff).then_some(s.alpha2),
            "kernel_fs": s.fs_text,
            "filter": s.filter,
            "decimation": s.decimation,
            "calibration_frames": s.zero_frames,
            "counter_start": s.counter_start,
            "store_every": s.store_every,
            "first_recorded_frame": first_rec,
            "diverged_at_step": diverged,
        },
        "points": pts.len(),
        "model": match s.model { Model::Sdof => "sdof", Model::TwoDof => "2dof", Model::Ddoff => "ddoff" },
        "weights": last.weights,
        "modes": (0..last.modes.len()).map(|m| serde_json::json!({"final": mode(last.modes[m]), "mean_last_10pct": mode(mean_mode(tail, m))})).collect::<Vec<_>>(),
    })
}

/// The mean of each of ω, ζ, modal constant over `tail`, of its finite values below 1e30
/// (a negative root makes ω 0 and ζ the C40's largest float, or NaN in double: one such
/// spike would hide the rest).
fn mean_mode(tail: &[Point], m: usize) -> [f64; 3] {
    let mut s = [0.0; 3];
    for (k, sk) in s.iter_mut().enumerate() {
        let ok: Vec<f64> = tail.iter().map(|p| p.modes[m][k]).filter(|v| v.is_finite() && v.abs() < 1e30).collect();
        *sk = if ok.is_empty() { f64::NAN } else { ok.iter().sum::<f64>() / ok.len() as f64 };
    }
    s
}

/// A value as the run's CSV writes the kernel's singles (the shortest text of the f32), or
/// the f64's shortest text.
fn num(v: f64, single: bool) -> String {
    if single {
        format!("{}", v as f32)
    } else {
        format!("{v}")
    }
}

/// `index,frame,W1…,omega1_rad_s,f1_hz,zeta1,modal_constant1…,store_every`: one row per
/// stored step, `index` the kernel's array index (the run's CSV `i`).
fn csv(s: &Setup, pts: &[Point]) -> String {
    let c40 = s.precision == Precision::C40;
    let nw = pts.first().map_or(0, |p| p.weights.len());
    let nm = pts.first().map_or(0, |p| p.modes.len());
    let mut t = String::from("index,frame");
    for i in 1..=nw {
        let _ = write!(t, ",W{i}");
    }
    for m in 1..=nm {
        let _ = write!(t, ",omega{m}_rad_s,f{m}_hz,zeta{m},modal_constant{m}");
    }
    t.push_str(",store_every\n");
    for (k, p) in pts.iter().enumerate() {
        let _ = write!(t, "{k},{}", p.frame);
        for w in &p.weights {
            let _ = write!(t, ",{}", num(*w, c40));
        }
        for v in &p.modes {
            let _ = write!(t, ",{},{},{},{}", num(v[0], c40), v[0] / std::f64::consts::TAU, num(v[1], c40), num(v[2], c40));
        }
        let _ = writeln!(t, ",{}", s.store_every);
    }
    t
}
