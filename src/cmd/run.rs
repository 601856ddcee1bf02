//! `c40emu run [KERNEL.out] [--kernel sdof|sdof-z|ddof|ddof-printed|ddoff]
//! [--bench beam|beam2|beam2-55|sdof|2dof|2dof-lsim] [--input FILE.wav|FILE.csv [--input-any-rate]] [--seed N]
//! [--seconds S] [--out DIR] [--set SYMBOL=VALUE]… [--decimate N|--fs HZ] [--kernel-opt KEY=VALUE]…
//! [--adc-lag S] [--record-adc FILE] [--spectrum] [--probe SYMBOL[:fmt]… [--probe-at PC|SYMBOL] [--probe-on-change]]
//! [--netapi-cfg|--board FILE] [--load comm-boot|direct] [--unmapped fault|warn] [--no-fast-forward] [--no-plots]
//! [--no-progress] [--json-wall-time] [--points N|--record-s S] [--config F.json] [--dump-config F.json]`:
//! the whole chain of one lab run.
//!
//! The switches (and `--config`) make a [`RunDescription`]; [`c40emu::lab`] runs it (the
//! kernel through the NetAPI mirror onto the emulated lab, the kernel's host program reading
//! its six arrays) and returns everything as data; this command writes the .dat files, the
//! CSV, the JSON summary and the plots into `--out` — and the probes (`probes.csv`,
//! [`super::probe`]) and spectra (`spectrum.csv`, [`super::spectrum`]) when the run has them —
//! and prints the summary. See `c40emu::lab::kernel` for `--set`, `--decimate` and `--fs`,
//! `c40emu::lab::kernel_opts` for `--kernel-opt`, and the README for the rest.
//!
//! `--input FILE` plays a recording into the DM instead of the simulated bench (formats:
//! [`c40_peripherals::bench::recording`]): frame 0 of the file is the DM's **first conversion
//! after its calibration delay** (`--adc-lag`), frame `k` its `k`-th, at the DM rate the kernel
//! programs — the same numbering `--record-adc` writes. So a run replayed from its own
//! recording feeds the kernel the same codes at the same cycles and gives byte-identical
//! output, whatever the lag (with `--adc-lag-frames none`). The file is read through once
//! before the run, so a malformed row fails at once with `file:line`; a recording shorter
//! than the run stops it with an error naming the sample it ran out at.
//!
//! `--load comm-boot` (default) boots the kernel as the lab did: NetAPI streams it as a C40
//! boot table through the LIA while the emulated C40 runs its on-chip boot loader, and the
//! console's `load` line gives the emulated load time. It is the default because it is
//! the lab's own path (the run's emulated time includes the load, the table is checked as
//! the boot loader takes it) and costs a few milliseconds of wall time; the kernel's output
//! is the same as with `--load direct` (sections written into memory at cycle 0, the
//! debugger's way), which stays for comparing cycle numbers with `exec` and older runs.
//!
//! `--unmapped fault` (default): the first access to an address nothing decodes stops the run
//! with the address, the cycle and the PC. `--unmapped warn`: such reads give 0, writes are
//! dropped, each address is warned about once, and the counts go into the summary and the
//! JSON (`run.unmapped`).
//!
//! Determinism: the .dat, CSV and JSON files depend only on the inputs and the seed. The wall
//! time is printed; it goes into the JSON (`run.wall_s`) only with `--json-wall-time`, which
//! makes that file differ from run to run.

use std::io::Write;
use std::path::{Path, PathBuf};

use c40emu::lab::{self, desc::BenchPatch, InputSpec, Outcome, Prepared, RunDescription, SetValue, H1_HZ};

#[derive(clap::Args)]
pub struct Args {
    /// A COFF executable to run instead of an embedded seed kernel.
    pub file: Option<PathBuf>,
    /// The seed kernel: sdof (default), sdof-z (C40SDOF.C with §5.5's z-domain correction
    /// computed in the ISR), ddof, ddof-printed (C40DDOF.C with its printed `+W4³` sign),
    /// ddoff. With FILE: which host program reads it (default: guessed from
    /// the file name, else sdof).
    #[arg(long, value_name = "NAME")]
    pub kernel: Option<String>,
    /// The analog bench: beam (default: §5.4.1's cantilever, modes at 11, 50 and 178 Hz
    /// driven through a 15 Hz low-pass, so the first dominates), beam2 (the same beam driven
    /// to 60 Hz: the first two modes),
    /// sdof (§3.1: 11 Hz, ζ 0.01, modal constant 1), 2dof (§3.2's chain, excite 1, respond 2);
    /// from what the report's numbers imply: beam2-55 (second beam mode at 55 Hz, Table 5.2),
    /// 2dof-lsim (C = 0.8e-4·K: §5.4's "actual" ζ 0.003 / 0.013).
    #[arg(long)]
    pub bench: Option<String>,
    /// Play a recording into the DM instead of the simulated bench: a 2-channel 16-bit WAV
    /// of DM codes (channel 0 response, 1 excitation; ±32768 = ∓2 V), a `sample,cycle,ch0,ch1`
    /// CSV (what --record-adc writes) or a `t,ch0_volts,ch1_volts` CSV. Frame 0 is the first
    /// conversion after the calibration delay.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["bench", "seed"])]
    pub input: Option<PathBuf>,
    /// With --input: play a WAV whose header rate, or a volts CSV whose `t` column, differs
    /// from the DM rate anyway, one frame per DM sample (time-scaled).
    #[arg(long, requires = "input")]
    pub input_any_rate: bool,
    /// With --input: what the DM reads once the recording is used up: `error` (stop the run,
    /// naming the sample) or `zero` (0 V on both inputs; the run goes on and says how many
    /// samples were zero).
    #[arg(long, value_enum, requires = "input")]
    pub input_end: Option<InputEnd>,
    /// Seed of the bench's random streams (0..=2^64-1).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// A JSON object merged over the `--bench` preset: any field of the bench (structure and
    /// its modes, excitation and response points, `excitation.force_rms_n`, `.cutoff_hz`,
    /// `.filter_order`, `sensors.accel_v_per_ms2`, `.force_v_per_n`, `.noise_rms_v`,
    /// `.offset_v`, `.hum`, `oversample`, `start`). Unknown keys are errors.
    #[arg(long, value_name = "FILE.json", conflicts_with = "input")]
    pub bench_config: Option<PathBuf>,
    /// Set one bench field after `--bench-config`, e.g. `sensors.force_v_per_n=0.1`,
    /// `excitation.cutoff_hz=20`, `structure.modes.0.zeta=0.02` (repeatable).
    #[arg(long, value_name = "KEY=VALUE", conflicts_with = "input")]
    pub bench_set: Vec<String>,
    /// The seed kernel's decimation counter (its `counter == 12` / `== 20` / `== 16`), with
    /// its `fs` set to 4000/N to match: the effective sampling rate of §5.4's Table 5.1
    /// (100, 200, 400 Hz: N = 40, 20, 10). Only for the embedded kernels.
    ///
    /// N is 1..=4000 (fs 4000 Hz down to 1 Hz); the run then lasts points × N / 4000 s of
    /// emulated time (the default --seconds follows).
    #[arg(long, value_name = "N", conflicts_with = "file", allow_negative_numbers = true)]
    pub decimate: Option<u32>,
    /// The kernel's identification rate (Hz): picks a DM rate from §4.1.4's table (4, 6, 8,
    /// 12, 16, 24, 32, 48 kHz; the lowest that gives HZ exactly) and the decimation counter,
    /// patching the seed kernel's AMELIA/User Control writes, `counter ==` and `fs`; if no
    /// combination is exact, the nearest achievable rate, with a message. HZ is 1..=48000
    /// (4000/4000 to 48000/1). Only for the embedded kernels.
    #[arg(long, value_name = "HZ", conflicts_with_all = ["file", "decimate"], allow_negative_numbers = true)]
    pub fs: Option<f64>,
    /// A build option of the embedded kernel (repeatable): `filter=off` (no Butterworth
    /// pre-filter: Table 5.1 Cases 2, 4), `record_points=N` (BUF_SIZE), `store_every=N`
    /// (keep every N-th result). The host's reads and time axis follow.
    #[arg(long = "kernel-opt", value_name = "KEY=VALUE", conflicts_with = "file")]
    pub kernel_opt: Vec<String>,
    /// The system configuration file NetAPI reads (default: the seed's, App. B). The host
    /// programs open its processor CPU_A. `--board` is the same switch (the name).
    #[arg(long, visible_alias = "board", value_name = "FILE")]
    pub netapi_cfg: Option<PathBuf>,
    /// Emulated-time limit of each host read, seconds, in (0, 1e6]. Default: the time the
    /// kernel needs to store its record, plus a quarter and 5 s (16.25 s for the default run;
    /// NetAPI's own default is 60 s).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub seconds: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "c40emu-out")]
    pub out: PathBuf,
    /// Patch an initialized global (its .cinit record) before the load.
    #[arg(long = "set", value_name = "SYMBOL=VALUE")]
    pub set: Vec<String>,
    /// ADC calibration delay before the first sample, seconds, in [0, 3600] (default 1).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub adc_lag: Option<f64>,
    /// What the DM delivers during the calibration delay: zero (frames and IIOF1 at the
    /// sample rate with 0 codes, so the ISR runs on flat data: §5.4.1's "flat region at
    /// the beginning of the time history") or none (nothing until the first sample).
    #[arg(long, value_enum)]
    pub adc_lag_frames: Option<LagFrames>,
    /// Record every DM conversion to FILE (.csv or .wav; its directory must exist, or be
    /// --out, which is then made first); also writes the spectra (see --spectrum).
    #[arg(long, value_name = "FILE")]
    pub record_adc: Option<PathBuf>,
    /// Write the spectra of the response and the excitation at the kernel's rate
    /// (spectrum.csv, spectrum.png/.svg), the bench's true and warped modes marked.
    #[arg(long)]
    pub spectrum: bool,
    /// Write the DM's DAC conversions to dac.csv in --out (sample, cycle, time, the two
    /// output codes and their volts), one row per DM sample from the first sample after
    /// the kernel writes an output register (at most 2^22 rows; the rest are counted).
    #[arg(long)]
    pub dac: bool,
    /// Step the main loop instead of fast-forwarding it (same results, slower).
    #[arg(long)]
    pub no_fast_forward: bool,
    /// Skip the PNG/SVG figures.
    #[arg(long)]
    pub no_plots: bool,
    /// How Load_And_Run_File_LIA puts the kernel on the C40: comm-boot (as the lab did: the
    /// COFF as a boot table through the LIA into comm port 1, taken by the C40's on-chip
    /// boot loader; the load takes emulated time) or direct (sections written into memory,
    /// no emulated time). Same program, same start state, same .dat files.
    #[arg(long, value_enum)]
    pub load: Option<Load>,
    /// Accesses to unmapped addresses: fault (stop the run, naming address and PC) or warn
    /// (read 0 / drop the write, count them in the summary and the JSON).
    #[arg(long, value_enum)]
    pub unmapped: Option<Unmapped>,
    /// No progress bar (it is drawn on stderr only when stderr is a terminal).
    #[arg(long)]
    pub no_progress: bool,
    /// Also write the wall time into the JSON summary (`run.wall_s`): the file then differs
    /// from run to run.
    #[arg(long)]
    pub json_wall_time: bool,
    /// The kernel's record length: points stored (and read by the host program) per array,
    /// its BUF_SIZE (default 3000; 2..=10000: the six arrays share ERAM0's 64K words). Only
    /// for the embedded kernels.
    #[arg(long, value_name = "N", conflicts_with_all = ["file", "record_s"], allow_negative_numbers = true)]
    pub points: Option<u32>,
    /// The record length in seconds of stored points: points = ⌈S · point rate⌉ (> 0, at
    /// most 10000 points).
    #[arg(long, value_name = "S", conflicts_with = "file", allow_negative_numbers = true)]
    pub record_s: Option<f64>,
    /// Run C40SDOF.C as printed (333 Hz, the default bench's 0.03 V/N force channel) instead
    /// of the first-hour default (the same kernel at --decimate 40 with the force channel at
    /// 0.1 V/N). The same as --kernel sdof.
    #[arg(long, conflicts_with_all = ["kernel", "file", "config"])]
    pub printed: bool,
    /// Read the run description from FILE.json (what --dump-config writes); switches given
    /// too override its fields (--set and --bench-set add to its lists).
    #[arg(long, value_name = "FILE.json")]
    pub config: Option<PathBuf>,
    /// Write the run description (the file and switches combined) to FILE.json (`-`:
    /// stdout) and exit without running.
    #[arg(long, value_name = "FILE.json")]
    pub dump_config: Option<PathBuf>,
    /// Probes: globals sampled at ISR exits into probes.csv (see `cmd::probe`).
    #[command(flatten)]
    pub probes: super::probe::ProbeArgs,
    /// Traces and the cycle-budget report (`--trace`, `--trace-filter`, `--budget-report`,
    /// `--fail-over-budget`; see `cmd::trace_args`).
    #[command(flatten)]
    pub observe: super::trace_args::TraceArgs,
}

/// `--adc-lag-frames`.
pub type LagFrames = lab::LagFrames;
/// `--input-end`.
pub type InputEnd = lab::InputEnd;
/// `--load`.
pub type Load = lab::Load;
/// `--unmapped`.
pub type Unmapped = lab::Unmapped;

impl Args {
    /// The run description: `--config`'s (or the default), with the switches given over it.
    pub fn description(&self) -> Result<RunDescription, super::Error> {
        let Some(p) = &self.config else {
            return self.over(RunDescription::default());
        };
        let text = std::fs::read_to_string(p).map_err(|e| format!("run: --config {}: {e}", p.display()))?;
        let name = p.display().to_string();
        let d = self.over(RunDescription::from_json(&text, &name).map_err(|e| format!("run: --config {e}"))?)?;
        // A key of the file that a switch now contradicts: name the key's place (the file
        // alone was consistent, so at most one key of the pair is in it).
        if let Some((a, b, why)) = lab::conflicts::conflict_pair(&d) {
            if let Some((k, (l, c))) = [a, b].into_iter().find_map(|k| lab::conflicts::json_key_place(&text, k).map(|at| (k, at))) {
                let other = if k == a { b } else { a };
                return Err(format!("run: {why}: `{k}` is at {name}:{l}:{c} (--config), `{other}` from the command line").into());
            }
        }
        Ok(d)
    }

    /// The switches given, over `d`.
    fn over(&self, mut d: RunDescription) -> Result<RunDescription, super::Error> {
        let some = |o: &Option<PathBuf>, to: &mut Option<PathBuf>| {
            if o.is_some() {
                to.clone_from(o);
            }
        };
        some(&self.file, &mut d.file);
        d.kernel = self.kernel.clone().or(d.kernel);
        if let Some(b) = &self.bench {
            d.bench.clone_from(b);
        }
        if let Some(f) = &self.input {
            let mut i = d.input.take().unwrap_or(InputSpec { file: f.clone(), any_rate: false, end: lab::InputEnd::Error });
            i.file.clone_from(f);
            d.input = Some(i);
        }
        if let Some(i) = d.input.as_mut() {
            i.any_rate |= self.input_any_rate;
            i.end = self.input_end.unwrap_or(i.end);
        }
        d.seed = self.seed.or(d.seed);
        if let Some(p) = &self.bench_config {
            d.bench_config = Some(BenchPatch::File(p.clone()));
        }
        d.bench_set.extend(self.bench_set.iter().cloned());
        // --decimate and --fs exclude each other: either switch replaces the file's rate.
        if self.decimate.is_some() || self.fs.is_some() {
            d.decimate = self.decimate;
            d.fs = self.fs;
        }
        for o in &self.kernel_opt {
            d.kernel_opt.set(o).map_err(|e| format!("run: {e}"))?;
        }
        d.spectrum |= self.spectrum;
        d.dac |= self.dac;
        self.probes.apply(&mut d.probe);
        d.points = self.points.or(d.points);
        d.record_s = self.record_s.or(d.record_s);
        some(&self.netapi_cfg, &mut d.netapi_cfg);
        d.seconds = self.seconds.or(d.seconds);
        for s in &self.set {
            let (sym, v) = s.split_once('=').ok_or_else(|| format!("run: --set {s}: expected SYMBOL=VALUE"))?;
            d.set.insert(sym.trim(), SetValue::parse(v));
        }
        d.adc_lag = self.adc_lag.or(d.adc_lag);
        d.adc_lag_frames = self.adc_lag_frames.unwrap_or(d.adc_lag_frames);
        some(&self.record_adc, &mut d.record_adc);
        d.fast_forward &= !self.no_fast_forward;
        d.unmapped = self.unmapped.unwrap_or(d.unmapped);
        d.load = self.load.unwrap_or(d.load);
        self.observe.apply(&mut d.observe);
        if self.printed {
            d.kernel = Some("sdof".into());
        }
        if self.config.is_none() && first_hour(&d) {
            d.decimate = Some(FIRST_HOUR_DECIMATE);
            d.bench_set.push(FIRST_HOUR_FORCE.into());
        }
        Ok(d)
    }
}

/// The first-hour run's decimation: fs = 100 Hz, Table 5.1 Case 1's rate (§5.4), where
/// C40SDOF.C's α = 0.01 identifies the beam's first mode within 3000 points.
pub const FIRST_HOUR_DECIMATE: u32 = 40;
/// ... with the force channel at 0.1 V/N (a conditioner gain; the report gives none), which
/// keeps the modal constant's NLMS step large enough to settle in those points.
pub const FIRST_HOUR_FORCE: &str = "sensors.force_v_per_n=0.1";

/// A bare `c40emu run` (the embedded kernel not named, the beam, no bench option, no
/// recording, no decimation or rate): the first-hour run, in which the report's identification
/// works. Naming the kernel (`--kernel sdof`, `--printed`) or any of those options runs
/// exactly what is named.
fn first_hour(d: &RunDescription) -> bool {
    d.kernel.is_none()
        && d.file.is_none()
        && d.decimate.is_none()
        && d.fs.is_none()
        && d.input.is_none()
        && d.bench.eq_ignore_ascii_case("beam")
        && d.bench_config.is_none()
        && d.bench_set.is_empty()
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let wall = std::time::Instant::now();
    let d = a.description()?;
    if let Some(p) = &a.dump_config {
        return dump(&d, p);
    }
    if let Some(r) = &d.record_adc {
        // A recording into the output directory (`--record-adc OUT/rec.csv`): the directory
        // must exist when the DM starts, before the outputs are written.
        if r.parent().is_some_and(|p| !p.as_os_str().is_empty() && p.starts_with(&a.out)) {
            std::fs::create_dir_all(&a.out).map_err(|e| format!("run: --out {}: {e}", a.out.display()))?;
        }
    }
    let prep = lab::prepare(&d).map_err(|e| format!("run: {e}"))?;
    lab::checks::probe_dir("--out", &a.out).map_err(|e| format!("run: {e}"))?;
    let bar = progress_bar(&a, &prep);
    let progress = bar.as_ref().map(|b| {
        let b = b.clone();
        Box::new(move |cycles: u64| {
            let ms = cycles * 1000 / H1_HZ as u64;
            if b.length().is_some_and(|l| ms > l) {
                b.set_length(ms);
            }
            b.set_position(ms);
        }) as Box<dyn FnMut(u64) + Send>
    });
    let sinks = lab::observe::open_trace_sinks(&d.observe.trace, &prep.coff).map_err(|e| format!("run: {e}"))?;
    let stdout = std::io::stdout();
    let mut console = stdout.lock();
    let waiting = Some(wait_notice(&prep, bar.clone()));
    let hooks = lab::Hooks { progress, console: Some(&mut console), trace_sinks: sinks, waiting };
    let out = prep.run(hooks);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    drop(console);
    let out = out.map_err(|e| format!("run: {e}"))?;
    let wopts = lab::WriteOptions { plots: !a.no_plots, json_wall_time: a.json_wall_time };
    let mut out = out;
    out.wall_s = wall.elapsed().as_secs_f64();
    // All of --out or none of it; the budget reports after it (each atomic), so a run that
    // fails writing leaves no half of its outputs.
    let written = lab::checks::write_staged(&a.out, |dir| {
        let mut w = out.write_files(dir, &wopts)?;
        if let Some(p) = &out.probes {
            w.extend(super::probe::write(p, dir, !a.no_plots).map_err(|e| format!("--probe: {e}"))?);
        }
        if let Some((log, _)) = &out.dac {
            w.push(write_dac(log, dir).map_err(|e| format!("--dac: {e}"))?);
        }
        if let Some(s) = &out.spectra {
            let s = s.as_ref().map_err(|e| format!("--spectrum: {e}"))?;
            w.extend(super::spectrum::write(dir, s, !a.no_plots)?);
        }
        Ok(w)
    })
    .map_err(|e| format!("run: {e}"))?;
    if let Some(r) = &out.budget {
        lab::observe::write_budget_reports(r, &d.observe.budget_report).map_err(|e| format!("run: {e}"))?;
    }
    report(&prep, &out, &written, wall)?;
    stale_note(&a.out, &written)
}

/// A note naming the files in `dir` this run did not write, when there are any: an
/// earlier run's `spectrum.csv` or `probes.csv` left beside this run's outputs is easily
/// taken for this run's.
pub(super) fn stale_note(dir: &Path, written: &[PathBuf]) -> Result<(), super::Error> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    let mine: std::collections::HashSet<&std::ffi::OsStr> = written.iter().filter_map(|p| p.file_name()).collect();
    let mut others: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name())
        .filter(|n| !mine.contains(n.as_os_str()) && !n.to_string_lossy().starts_with('.'))
        .map(|n| n.to_string_lossy().into_owned())
        .collect();
    if others.is_empty() {
        return Ok(());
    }
    others.sort();
    let n = others.len();
    let shown = if n > 8 { format!("{} and {} more", others[..8].join(", "), n - 8) } else { others.join(", ") };
    let noun = if n == 1 { "file" } else { "files" };
    writeln!(std::io::stdout().lock(), "note        {} also holds {n} {noun} this run did not write (an earlier run's?): {shown}", dir.display())?;
    Ok(())
}

/// The line a late answer gets on stderr: once the host has waited longer than the kernel
/// needs for its record (plus 1 s), then every 10 emulated seconds, what it waits for and
/// when it gives up — a kernel that never answers is not waited for in silence.
fn wait_notice(prep: &Prepared, bar: Option<indicatif::ProgressBar>) -> lab::WaitingHook {
    let first = prep.record_s + 1.0;
    let mut next = first;
    Box::new(move |what: &str, waited: f64, limit: f64| {
        if waited < next {
            return;
        }
        next = waited + 10.0;
        let line = format!(
            "run: still waiting for {what}: {waited:.1} s of emulated time so far (the kernel should have answered after {:.1} s); the host gives up at {limit:.1} s (--seconds)",
            first - 1.0
        );
        match &bar {
            Some(b) => b.suspend(|| eprintln!("{line}")),
            None => eprintln!("{line}"),
        }
    })
}

/// `--dump-config FILE`: the description as JSON (`-`: stdout).
pub(super) fn dump(d: &RunDescription, p: &std::path::Path) -> Result<(), super::Error> {
    let text = d.to_json();
    if p.as_os_str() == "-" {
        std::io::stdout().write_all(text.as_bytes())?;
        return Ok(());
    }
    c40_loader::coff::write_file_atomic(p, text.as_bytes()).map_err(|e| format!("run: --dump-config {}: {e}", p.display()))?;
    Ok(())
}

fn mode_text(p: &c40_loader::host::output::ModalParameters) -> String {
    format!(
        "f = {} Hz (ω = {} rad/s), ζ = {}",
        p.f_hz.map_or("-".into(), |v| format!("{v:.4}")),
        p.omega_rad_s.map_or("-".into(), |v| format!("{v:.3}")),
        p.zeta.map_or("-".into(), |v| format!("{v:.5}")),
    )
}

/// The console summary.
pub(super) fn report(prep: &Prepared, out: &Outcome, written: &[PathBuf], wall: std::time::Instant) -> Result<(), super::Error> {
    let mut o = std::io::stdout().lock();
    writeln!(o)?;
    rate_lines(prep, &mut o)?;
    mode_lines(prep, out, &mut o)?;
    for n in &out.axis_notes {
        writeln!(o, "time axis   {n}")?;
    }
    verdicts(prep, out, &mut o)?;
    board_lines(prep, out, &mut o)?;
    run_lines(prep, out, wall, &mut o)?;
    lab::observe::verdict(out.budget.as_ref(), &prep.desc.observe, &mut o).map_err(|e| format!("run: {e}"))?;
    let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
    writeln!(o, "files       {}", files.join(", "))?;
    Ok(())
}

/// `--fs`: the DM rate and counter chosen.
fn rate_lines(prep: &Prepared, o: &mut dyn Write) -> Result<(), super::Error> {
    let d = &prep.desc;
    if let (lab::KernelRate::Fs(c), Some(f)) = (prep.rate, d.fs) {
        let how = if c.exact(f) { "exactly".to_string() } else { format!("nearest to the {f} Hz asked (no table rate and counter give it exactly)") };
        writeln!(
            o,
            "rate        --fs {f}: DM at {} Hz (AMELIA Control 0x{:02X}, User Control 0x{:04X}), counter == {}: fs = {:.4} Hz {how}",
            c.dm_hz, c.control, c.user_control, c.decimation, c.fs_hz
        )?;
        if c.dm_hz != 4000 {
            writeln!(o, "            (the kernel's Butterworth prefilters were designed for 4 kHz: at {} Hz their cutoffs are {}x higher)", c.dm_hz, c.dm_hz / 4000)?;
        }
    }
    Ok(())
}

/// The kernel, its identified modes (final, mean of the last 10 %, §5.5's correction), the
/// off-line fit and the bench's own modes.
fn mode_lines(prep: &Prepared, out: &Outcome, o: &mut dyn Write) -> Result<(), super::Error> {
    let d = &prep.desc;
    let spec = prep.program.spec();
    let sum = c40_loader::host::summary(&out.received, &out.axis, &out.facts, Some(out.average_from));
    match (&d.input, out.input_frames) {
        (Some(i), Some(n)) => writeln!(o, "kernel      {} ({}), input {} ({n} frames)", prep.kernel_label, spec.name, i.file.display())?,
        _ => writeln!(o, "kernel      {} ({}), bench {}", prep.kernel_label, spec.name, d.bench)?,
    }
    for m in &sum.modes {
        writeln!(o, "mode {}      final: {}", m.mode, mode_text(&m.last))?;
        let w = &sum.average_window;
        writeln!(o, "            mean of last 10 % (points {}..{}): {}", w.from_index, w.to_index, mode_text(&m.average))?;
        let a_last = m.last.modal_constant.map_or("-".into(), |v| format!("{v:.4}"));
        let a_avg = m.average.modal_constant.map_or("-".into(), |v| format!("{v:.4}"));
        writeln!(o, "            modal constant: final {a_last}, mean of last 10 % {a_avg} (V/V)")?;
        if let Some(c) = sum.corrected.modes.iter().find(|c| c.mode == m.mode) {
            let g = |v: &c40_loader::host::output::CorrectedValue| {
                format!("f = {} Hz, ζ = {}", v.f_hz.map_or("-".into(), |v| format!("{v:.4}")), v.zeta.map_or("-".into(), |v| format!("{v:.5}")))
            };
            // §5.5 undoes the bilinear model's warping of a continuous structure; a Tustin
            // plant has none, so there the uncorrected values are the modes'.
            let tustin = if out.tustin { " (a Tustin plant has no warping: the values above are the modes')" } else { "" };
            writeln!(o, "            corrected (§5.5, eq. 5.6-5.8 at {:.2} Hz): final {}; mean of last 10 % {}{tustin}", sum.corrected.fs_hz, g(&c.last), g(&c.average))?;
        }
    }
    let show = |m: &Option<c40_peripherals::identify::ModalEstimate>| match m {
        Some(m) => format!("f = {:.4} Hz, ζ = {:.5}, modal constant {:.4}", m.omega / std::f64::consts::TAU, m.zeta, m.modal_constant),
        None => "-".into(),
    };
    if let Some(Ok(off)) = &out.offline {
        for (i, s) in off.modes.iter().enumerate() {
            writeln!(o, "off-line {}  least squares on the recording (eq. 3.1): bilinear {}; corrected {}", i + 1, show(&s.bilinear), show(&s.corrected))?;
        }
    }
    if let Some(b) = &prep.bench_facts {
        for (i, m) in b.modes.iter().enumerate() {
            writeln!(
                o,
                "bench {}     f = {:.4} Hz ({}), ζ = {:.5}, modal constant {:.4} 1/kg = {:.4} V/V",
                i + 1,
                m.f_hz,
                match (out.tustin, m.f_warped_hz) {
                    (true, _) => format!("a Tustin plant at {:.2} Hz: no warping", out.axis.kernel_rate_hz()),
                    (false, Some(w)) => format!("bilinear at {:.2} Hz: {w:.4} Hz", out.axis.kernel_rate_hz()),
                    (false, None) => format!("bilinear at {:.2} Hz: above Nyquist, aliased", out.axis.kernel_rate_hz()),
                },
                m.zeta,
                m.modal_constant_per_kg,
                m.modal_constant_v_per_v
            )?;
        }
    }
    Ok(())
}

/// What samples lost inside ISRs mean for the identification (none: no warning). A DM
/// sample that arrives while the ISR still runs overwrites the last one (§4.1.4's DM has no
/// FIFO), and the seed kernels' `counter` counts ISR calls, not samples, so their points are
/// then unevenly spaced in time: the identification no longer measures the algorithm.
/// `rate`: the kernel's rate (Hz) and whether it is an embedded kernel (`--fs` applies).
fn lost_in_isr_warning(lost_in_isr: u64, isr: Option<&c40_loader::host::output::IsrCycles>, dm_hz: f64, rate: (f64, bool)) -> Option<String> {
    if lost_in_isr == 0 {
        return None;
    }
    let service = isr.map_or(String::new(), |c| {
        let period = c.period.map_or(String::new(), |p| format!(" against the {p}-cycle period"));
        format!(" (service up to {} H1 cycles{period})", c.max)
    });
    let instead = isr.map_or("a slower DM gives the ISR time".to_string(), |c| lab::kernel::fitting_rate(rate.0, c.max, rate.1));
    Some(format!(
        "{lost_in_isr} DM samples were lost while the ISR ran: it overran the {:.0} Hz DM's period{service}, so the kernel's counter, which counts ISR calls, stepped on unevenly spaced samples and the identification is not the algorithm's; {instead}; `identify --online` on a `--record-adc` recording replays what the kernel computes without the loss",
        dm_hz
    ))
}

/// The ISR's and the board's counts, the load, unmapped accesses and warnings.
fn board_lines(prep: &Prepared, out: &Outcome, o: &mut dyn Write) -> Result<(), super::Error> {
    let r = &out.board;
    if let Some(dm) = r.dm {
        // (The ISR share is said only when there is one: a loss inside an ISR is an overrun.)
        let in_isr = match dm.lost_in_isr {
            0 => String::new(),
            n => format!("; lost while an ISR ran: {n}"),
        };
        writeln!(
            o,
            "ISR         {} IIOF1 interrupts ({} on the DM's zero calibration frames), {} samples read, {} lost, {} unacknowledged; lost after the kernel's last read: {}{in_isr}",
            dm.interrupts, dm.calibration_frames, dm.read, dm.lost, dm.unacknowledged, dm.lost_after_last_read
        )?;
    }
    for l in &out.isr_lines {
        writeln!(o, "            {l}")?;
    }
    if let Some(w) = r.dm.and_then(|dm| lost_in_isr_warning(dm.lost_in_isr, out.facts.cycles_per_isr.as_ref(), out.axis.adc_rate_hz, (out.axis.kernel_rate_hz(), prep.source.is_some()))) {
        writeln!(o, "warning     {w}")?;
    }
    for d in &out.facts.dma {
        writeln!(o, "dma         {d}")?;
    }
    writeln!(o, "{}", load_line(&out.received.load))?;
    if prep.desc.unmapped == lab::Unmapped::Warn {
        writeln!(o, "unmapped    {} reads (returned 0), {} writes (dropped)", r.unmapped.reads, r.unmapped.writes)?;
    }
    if let (Some(n), Some(dm)) = (out.input_frames, r.dm) {
        if dm.produced > n as u64 {
            let w = lab::figures::input_zero_warning(dm.produced - n as u64, Some(dm.read), Some(n));
            writeln!(o, "warning     {w} (the recording has {n} frames)")?;
        }
    }
    for w in r.warnings.entries() {
        writeln!(o, "warning     {w}")?;
    }
    Ok(())
}

/// Emulated and wall time, speed, and what the run kept on top (probes, DAC conversions).
fn run_lines(prep: &Prepared, out: &Outcome, wall: std::time::Instant, o: &mut dyn Write) -> Result<(), super::Error> {
    let cycles = out.figures.emulated_cycles;
    writeln!(
        o,
        "time        {:.3} s emulated ({cycles} H1 cycles; fast-forward skipped {} cycles), {:.2} s wall",
        cycles as f64 / H1_HZ,
        out.ff_skipped,
        wall.elapsed().as_secs_f64()
    )?;
    writeln!(o, "speed       {}", out.speed())?;
    if let Some(p) = &out.probes {
        writeln!(o, "probes      {} rows ({})", p.rows(), prep.desc.probe.symbols.join(", "))?;
        if p.dropped > 0 {
            writeln!(o, "warning     --probe: {} more rows were not kept (at most {} probed words per run)", p.dropped, lab::probe::MAX_WORDS)?;
        }
    }
    if let Some((log, dropped)) = &out.dac {
        match log.first() {
            Some(f) => writeln!(o, "dac         {} conversions from sample {} (dac.csv)", log.len(), f.k)?,
            None => writeln!(o, "dac         the kernel wrote no DAC output register: dac.csv has its header only")?,
        }
        if *dropped > 0 {
            writeln!(o, "warning     --dac: {dropped} more conversions were not kept (at most {} per run)", c40_peripherals::dmcb::MAX_DAC_LOG)?;
        }
    }
    Ok(())
}

/// Per identified mode and parameter: converged or not against the bench (see
/// `c40emu::lab::verdict`), and why not; then one line for the whole identification.
fn verdicts(prep: &Prepared, out: &Outcome, o: &mut dyn Write) -> Result<(), super::Error> {
    let Some(b) = &prep.bench_facts else { return Ok(()) };
    // The warping is the kernel's fs's (eq. 2.8-2.9), not the stored-point rate: C40DDOFF.C
    // identifies at fs and keeps every 2nd result.
    let vs = lab::verdict::judge_modes(&out.received, &out.figures, &b.modes, out.axis.kernel_rate_hz(), out.tustin, out.average_from);
    for v in &vs {
        for p in &v.params {
            let got = p.got.map_or("-".into(), |g| format!("{g:.4}{}", p.unit));
            let off = p.got.map_or(String::new(), |g| format!("{:.1} % off; ", (g - p.want).abs() / p.want.abs() * 100.0));
            let head = format!("mode {} {}: {}", v.mode, p.name, if p.converged { "converged" } else { "NOT converged" });
            let what = match (p.name == "modal constant", out.tustin) {
                (true, _) => "the bench's",
                (false, true) => "the bench's (a Tustin plant at the kernel's rate: no warping)",
                (false, false) => "the bench's, warped at this rate:",
            };
            writeln!(o, "verdict     {head}, {got} against {what} {:.4}{} ({off}tolerance {:.0} %)", p.want, p.unit, p.tolerance * 100.0)?;
            if let Some(w) = &p.why {
                writeln!(o, "            why: {w}")?;
            }
        }
    }
    if !vs.is_empty() {
        let all = vs.iter().all(|v| v.converged());
        let line = if all {
            "the identification matches the bench within the tolerances (f 5 %, ζ 30 %, modal constant 15 %)".to_string()
        } else {
            let n: usize = vs.iter().map(|v| v.params.iter().filter(|p| !p.converged).count()).sum();
            format!("the identification does NOT match the bench: {n} parameter(s) outside the tolerances (f 5 %, ζ 30 %, modal constant 15 %)")
        };
        writeln!(o, "identified  {line}")?;
    }
    if prep.desc.decimate == Some(FIRST_HOUR_DECIMATE) && prep.desc.kernel.is_none() && prep.desc.bench_set.iter().any(|s| s == FIRST_HOUR_FORCE) {
        writeln!(o, "defaults    the first-hour run: C40SDOF.C at --decimate 40 (fs 100 Hz, Table 5.1 Case 1) on the beam, force channel 0.1 V/N; --printed runs the kernel as printed (333 Hz)")?;
    }
    Ok(())
}

/// The console's `load` line: how the kernel got onto the C40, and the emulated time of a
/// comm-port boot.
fn load_line(l: &c40_loader::netapi::LoadInfo) -> String {
    let words: usize = l.sections.iter().map(|s| s.2).sum();
    match l.boot {
        Some(b) => format!(
            "load        comm-boot: {} boot-table words ({words} loaded) through the LIA, {:.3} ms emulated ({} H1 cycles) from reset to the first fetch at 0x{:08X}",
            b.words,
            b.cycles as f64 * 1000.0 / H1_HZ,
            b.cycles,
            l.entry
        ),
        None => format!("load        direct: {words} words written with no emulated time, started at 0x{:08X}", l.entry),
    }
}

/// The progress bar (emulated time, ms) on stderr, when stderr is a terminal and
/// `--no-progress` is not given. Its length is the emulated time a seed kernel needs:
/// the calibration delay plus BUF_SIZE stored points (a FILE kernel may take longer; the bar
/// then stays full).
fn progress_bar(a: &Args, p: &Prepared) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if a.no_progress || !std::io::stderr().is_terminal() {
        return None;
    }
    let expect_s = p.silent_lag_s + p.points as f64 * p.axis.samples_per_point as f64 / p.axis.adc_rate_hz;
    let bar = indicatif::ProgressBar::with_draw_target(Some((expect_s * 1000.0).ceil() as u64), indicatif::ProgressDrawTarget::stderr());
    let style = indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ms emulated, {elapsed} wall")
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar.set_message(p.program.spec().name);
    Some(bar)
}

/// `dac.csv` (atomic): `sample,cycle,t_s,ch0,ch1,ch0_v,ch1_v`, the codes as the DM took
/// them and their output voltages (the output stage inverts as the input stage does:
/// `crystal_dm::code_to_volts`).
fn write_dac(log: &[c40_peripherals::dmcb::DacSample], dir: &Path) -> Result<PathBuf, String> {
    use c40_peripherals::crystal_dm::code_to_volts;
    use std::fmt::Write as _;
    let mut text = String::from("sample,cycle,t_s,ch0,ch1,ch0_v,ch1_v\n");
    for s in log {
        let [a, b] = s.codes;
        let _ = writeln!(text, "{},{},{},{a},{b},{},{}", s.k, s.cycle, s.cycle as f64 / H1_HZ, code_to_volts(a) + 0.0, code_to_volts(b) + 0.0);
    }
    let p = dir.join("dac.csv");
    c40_loader::coff::write_file_atomic(&p, text.as_bytes()).map_err(|e| format!("{}: {e}", p.display()))?;
    Ok(p)
}
