//! `c40emu run [KERNEL.out] [--kernel sdof|ddof|ddof-printed|ddoff] [--bench beam|beam2|sdof|2dof]
//! [--input FILE.wav|FILE.csv [--input-any-rate]] [--seed N] [--seconds S] [--out DIR] [--set SYMBOL=VALUE]…
//! [--adc-lag S] [--record-adc FILE] [--netapi-cfg|--board FILE] [--unmapped fault|warn] [--no-fast-forward] [--no-plots]
//! [--no-progress] [--json-wall-time]`: the whole chain of one lab run.
//!
//! The kernel (a COFF file, or one of the seed's kernels compiled and linked from the
//! embedded sources) goes through the NetAPI mirror onto the emulated lab
//! ([`c40_loader::lab_target::LabTarget`]); the kernel's host program (PCSDOF, PCDDOF,
//! PCDDOFF) reads the six arrays and writes its two .dat files; then the CSV, the JSON
//! summary and the plots go into `--out`.
//!
//! `--set SYMBOL=VALUE` patches an initialized global before the load: the symbol (with or
//! without its leading `_`) is looked up in the COFF symbol table, and the word of the
//! `.cinit` record that initializes its address is replaced (the C runtime's c_int00 copies
//! `.cinit` into `.bss`, so the kernel starts with the new value). The value is stored as a
//! C40 single-precision float when the symbol's COFF type is float/double, or when the
//! type is unknown and VALUE has a `.`, `e` or `E`; otherwise as a 32-bit integer.
//! `SYMBOL[K]=VALUE` patches element K of an array.
//!
//! `--input FILE` plays a recording into the DM instead of the simulated bench (formats:
//! [`c40_peripherals::bench::recording`]): frame 0 of the file is the DM's **first conversion
//! after its calibration delay** (`--adc-lag`), frame `k` its `k`-th, at the DM rate the kernel
//! programs — the same numbering `--record-adc` writes. So a run replayed from its own
//! recording feeds the kernel the same codes at the same cycles and gives byte-identical
//! output, whatever the lag (the recording's `cycle` column is informational; a different
//! `--adc-lag` on replay shifts the whole run in emulated time, not the sample sequence the
//! ISR sees). The file is read through once before the run, so a malformed row fails at
//! once with `file:line`; a recording shorter than the run stops it with an error naming the
//! sample it ran out at.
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
use std::time::Instant;

use c40_isr_kernel::cc::{self, BuildOptions};
use c40_loader::coff::Coff;
use c40_loader::host::{
    run_program, summary, write_outputs, Executable, HostOptions, OutputOptions, Program, ReadPolicy, RunFacts,
    TimeAxis, UnmappedAccesses,
};
use c40_loader::lab_target::LabTarget;
use c40_loader::netapi::NetApi;
use c40_peripherals::bench::{BenchConfig, Discretization, InputRecording, RecordingSource};
use c40_peripherals::lab_board::{set_record_adc, LabConfig};
use c40_peripherals::warnings::UnmappedPolicy;

use super::kernel_opts::KernelOpts;

/// H1 cycles per second (50 MHz CLKIN / 2).
const H1_HZ: f64 = 25.0e6;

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
    /// The analog bench: beam (default: §5.4.1's cantilever, one mode), beam2 (two modes),
    /// sdof (§3.1: 11 Hz, ζ 0.01, modal constant 1), 2dof (§3.2's chain, excite 1, respond 2);
    /// from what the report's numbers imply: beam2-55 (second beam mode at 55 Hz, Table 5.2),
    /// 2dof-lsim (C = 0.8e-4·K: §5.4's "actual" ζ 0.003 / 0.013).
    #[arg(long, default_value = "beam")]
    pub bench: String,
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
    #[arg(long, value_enum, default_value_t = InputEnd::Error, requires = "input")]
    pub input_end: InputEnd,
    /// Seed of the bench's random streams.
    #[arg(long)]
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
    #[arg(long, value_name = "N", conflicts_with = "file")]
    pub decimate: Option<u32>,
    /// The kernel's identification rate (Hz): picks a DM rate from §4.1.4's table (4, 6, 8,
    /// 12, 16, 24, 32, 48 kHz; the lowest that gives HZ exactly) and the decimation counter,
    /// patching the seed kernel's AMELIA/User Control writes, `counter ==` and `fs`; if no
    /// combination is exact, the nearest achievable rate, with a message. Only for the
    /// embedded kernels.
    #[arg(long, value_name = "HZ", conflicts_with_all = ["file", "decimate"])]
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
    /// Emulated-time limit of each host read, seconds (default: NetAPI's 60 s).
    #[arg(long, value_name = "S")]
    pub seconds: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "c40emu-out")]
    pub out: PathBuf,
    /// Patch an initialized global (its .cinit record) before the load.
    #[arg(long = "set", value_name = "SYMBOL=VALUE")]
    pub set: Vec<String>,
    /// ADC calibration delay before the first sample, seconds (default 1).
    #[arg(long, value_name = "S")]
    pub adc_lag: Option<f64>,
    /// What the DM delivers during the calibration delay: zero (frames and IIOF1 at the
    /// sample rate with 0 codes, so the ISR runs on flat data: §5.4.1's "flat region at
    /// the beginning of the time history") or none (nothing until the first sample).
    #[arg(long, value_enum, default_value_t = LagFrames::Zero)]
    pub adc_lag_frames: LagFrames,
    /// Record every DM conversion to FILE (.csv or .wav); also writes the spectra (see
    /// --spectrum).
    #[arg(long, value_name = "FILE")]
    pub record_adc: Option<PathBuf>,
    /// Write the spectra of the response and the excitation at the kernel's rate
    /// (spectrum.csv, spectrum.png/.svg), the bench's true and warped modes marked.
    #[arg(long)]
    pub spectrum: bool,
    /// Step the main loop instead of fast-forwarding it (same results, slower).
    #[arg(long)]
    pub no_fast_forward: bool,
    /// Skip the PNG/SVG figures.
    #[arg(long)]
    pub no_plots: bool,
    /// Accesses to unmapped addresses: fault (stop the run, naming address and PC) or warn
    /// (read 0 / drop the write, count them in the summary and the JSON).
    #[arg(long, value_enum, default_value_t = Unmapped::Fault)]
    pub unmapped: Unmapped,
    /// No progress bar (it is drawn on stderr only when stderr is a terminal).
    #[arg(long)]
    pub no_progress: bool,
    /// Also write the wall time into the JSON summary (`run.wall_s`): the file then differs
    /// from run to run.
    #[arg(long)]
    pub json_wall_time: bool,
    /// Probes: globals sampled at ISR exits into probes.csv (see `cmd::probe`).
    #[command(flatten)]
    pub probes: super::probe::ProbeArgs,
    /// Traces and the cycle-budget report (`--trace`, `--trace-filter`, `--budget-report`,
    /// `--fail-over-budget`; see `cmd::observe`).
    #[command(flatten)]
    pub observe: super::observe::TraceArgs,
}

/// `--adc-lag-frames`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LagFrames {
    Zero,
    None,
}

/// `--input-end`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InputEnd {
    Error,
    Zero,
}

/// `--unmapped`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Unmapped {
    Fault,
    Warn,
}

struct Seed {
    name: &'static str,
    file: &'static str,
    src: &'static str,
    cmd: &'static str,
    program: Program,
}

const SEEDS: [Seed; 5] = [
    Seed {
        name: "sdof",
        file: "C40SDOF",
        src: include_str!("../../isr-kernel/kernels/C40SDOF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
        program: Program::Pcsdof,
    },
    Seed {
        name: "sdof-z",
        file: "C40SDOFZ",
        src: include_str!("../../isr-kernel/kernels/C40SDOFZ.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40SDOF.CMD"),
        program: Program::Pcsdof,
    },
    Seed {
        name: "ddof",
        file: "C40DDOF",
        src: include_str!("../../isr-kernel/kernels/C40DDOF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOF.CMD"),
        program: Program::Pcddof,
    },
    Seed {
        name: "ddof-printed",
        file: "C40DDOF_PRINTED",
        src: include_str!("../../isr-kernel/kernels/C40DDOF_PRINTED.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOF.CMD"),
        program: Program::Pcddof,
    },
    Seed {
        name: "ddoff",
        file: "C40DDOFF",
        src: include_str!("../../isr-kernel/kernels/C40DDOFF.C"),
        cmd: include_str!("../../isr-kernel/cmd/C40DDOFF.CMD"),
        program: Program::Pcddoff,
    },
];

fn seed_kernel(name: &str) -> Result<&'static Seed, super::Error> {
    let n = name.to_ascii_lowercase().replace('_', "-");
    SEEDS.iter().find(|s| s.name == n).ok_or_else(|| {
        format!("run: unknown kernel `{name}` (sdof, sdof-z, ddof, ddof-printed, ddoff)").into()
    })
}

/// How the kernel's rate is set: as printed, `--decimate N` at 4 kHz, or `--fs`'s choice.
#[derive(Clone, Copy)]
enum KernelRate {
    Printed,
    Decimate(u32),
    Fs(super::run_opts::RateChoice),
}

impl KernelRate {
    fn of(a: &Args) -> Result<KernelRate, super::Error> {
        Ok(match (a.decimate, a.fs) {
            (Some(n), _) => KernelRate::Decimate(n),
            (None, Some(f)) => KernelRate::Fs(super::run_opts::choose_rate(f).map_err(|e| format!("run: {e}"))?),
            (None, None) => KernelRate::Printed,
        })
    }
}

/// The seed kernel's C text, with `--decimate` or `--fs`, then `--kernel-opt` applied.
fn kernel_source(s: &Seed, rate: KernelRate, opts: &[String]) -> Result<(String, KernelOpts), super::Error> {
    let file = format!("{}.C", s.file);
    let src = kernel_rate_source(s, rate)?;
    Ok(super::kernel_opts::apply(&src, &file, opts).map_err(|e| format!("run: {e}"))?)
}

fn kernel_rate_source(s: &Seed, rate: KernelRate) -> Result<String, super::Error> {
    let file = format!("{}.C", s.file);
    Ok(match rate {
        KernelRate::Printed => s.src.to_string(),
        KernelRate::Decimate(n) => super::run_opts::decimate(s.src, &file, n, s.program.spec().adc_rate_hz)
            .map_err(|e| format!("run: {e}"))?,
        KernelRate::Fs(c) => super::run_opts::set_rate(s.src, &file, &c).map_err(|e| format!("run: {e}"))?,
    })
}

/// The host's time axis: the program's, with `--decimate`'s counter or `--fs`'s DM rate and
/// counter.
fn time_axis(program: Program, rate: KernelRate, opts: &KernelOpts) -> TimeAxis {
    let mut axis = TimeAxis::for_program(program);
    let n = match rate {
        KernelRate::Printed => program.spec().decimation,
        KernelRate::Decimate(n) => n,
        KernelRate::Fs(c) => {
            axis.adc_rate_hz = f64::from(c.dm_hz);
            c.decimation
        }
    };
    axis.samples_per_point = n * opts.keep_every.unwrap_or(program.spec().keep_every);
    axis.decimation = n;
    axis
}

fn bench_of(name: &str) -> Result<BenchConfig, super::Error> {
    Ok(match name.to_ascii_lowercase().as_str() {
        "beam" => BenchConfig::default(),
        "beam2" | "beam-two-modes" => BenchConfig::beam_two_modes(),
        "sdof" => BenchConfig::sdof(),
        "2dof" | "two-dof" => BenchConfig::two_dof(),
        "beam2-55" => BenchConfig::beam_two_modes_55(),
        "2dof-lsim" => BenchConfig::two_dof_lsim(),
        _ => return Err(format!("run: unknown bench `{name}` (beam, beam2, beam2-55, sdof, 2dof, 2dof-lsim)").into()),
    })
}

/// `--set` on a COFF image: see the module doc.
fn apply_set(coff: &mut Coff, spec: &str) -> Result<(), String> {
    let (lhs, value) = spec.split_once('=').ok_or_else(|| format!("--set {spec}: expected SYMBOL=VALUE"))?;
    let (name, index) = match lhs.split_once('[') {
        Some((n, rest)) => {
            let k = rest.trim_end_matches(']').trim().parse::<u32>().map_err(|_| format!("--set {spec}: bad index"))?;
            (n.trim(), k)
        }
        None => (lhs.trim(), 0),
    };
    let value = value.trim();
    let sym = coff
        .symbols
        .iter()
        .find(|s| s.name == name)
        .or_else(|| coff.symbols.iter().find(|s| s.name == format!("_{name}")))
        .or_else(|| name.strip_prefix('_').and_then(|n| coff.symbols.iter().find(|s| s.name == n)))
        .ok_or_else(|| format!("--set {spec}: no symbol `{name}` (nor `_{name}`) in the executable"))?;
    let addr = sym.value.wrapping_add(index);
    // COFF basic types: T_FLOAT 6, T_DOUBLE 7 (both single precision on the C40).
    let basic = sym.typ & 0xF;
    let as_float = basic == 6 || basic == 7 || (basic == 0 && value.contains(['.', 'e', 'E']));
    let word = if as_float {
        let x: f64 = value.parse().map_err(|_| format!("--set {spec}: `{value}` is not a number"))?;
        c40_emulator::float::single_from_f64(x).ok_or_else(|| format!("--set {spec}: {x} has no C40 single value"))?
    } else {
        let v = value.trim_start_matches('+');
        let x: i64 = if let Some(h) = v.strip_prefix("0x").or_else(|| v.strip_prefix("0X")) {
            i64::from_str_radix(h, 16)
        } else {
            v.parse()
        }
        .map_err(|_| format!("--set {spec}: `{value}` is not an integer (write 1.0 for a float)"))?;
        if !(i32::MIN as i64..=u32::MAX as i64).contains(&x) {
            return Err(format!("--set {spec}: {x} does not fit a 32-bit word"));
        }
        x as u32
    };
    // The .cinit records: [count, address, count words]…, ending with a 0 count.
    let cinit = coff
        .sections
        .iter_mut()
        .find(|s| s.name == ".cinit")
        .ok_or_else(|| format!("--set {spec}: the executable has no .cinit section"))?;
    let d = &mut cinit.data;
    let mut i = 0usize;
    while i + 1 < d.len() && d[i] != 0 {
        let n = d[i] as usize;
        let base = d[i + 1];
        if addr >= base && ((addr - base) as usize) < n && i + 2 + n <= d.len() {
            d[i + 2 + (addr - base) as usize] = word;
            return Ok(());
        }
        i += 2 + n;
    }
    Err(format!(
        "--set {spec}: `{}` (0x{addr:08X}) has no .cinit record (not an initialized global)",
        sym.name
    ))
}

fn program_for_file(path: &Path) -> Program {
    let n = path.file_name().map(|n| n.to_string_lossy().to_ascii_uppercase()).unwrap_or_default();
    if n.contains("DDOFF") {
        Program::Pcddoff
    } else if n.contains("DDOF") {
        Program::Pcddof
    } else {
        Program::Pcsdof
    }
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let wall = Instant::now();
    let rate = KernelRate::of(&a)?;
    // The executable.
    let mut kopts = KernelOpts::default();
    let (mut coff, name, program, kernel_label) = match &a.file {
        Some(p) => {
            let bytes = std::fs::read(p).map_err(|e| format!("run: {}: {e}", p.display()))?;
            let coff = c40_loader::coff::parse(&bytes).map_err(|e| format!("run: {}: {e}", p.display()))?;
            if coff.entry().is_none() {
                return Err(format!("run: {}: not an executable (no optional header)", p.display()).into());
            }
            let program = match &a.kernel {
                Some(k) => seed_kernel(k)?.program,
                None => program_for_file(p),
            };
            let n = p.display().to_string();
            (coff, n.clone(), program, n)
        }
        None => {
            let s = seed_kernel(a.kernel.as_deref().unwrap_or("sdof"))?;
            let (src, k) = kernel_source(s, rate, &a.kernel_opt)?;
            kopts = k;
            let out = cc::build(&src, &format!("{}.C", s.file), s.cmd, &format!("{}.CMD", s.file), &BuildOptions::default())
                .map_err(|e| format!("run: building the embedded {} kernel: {e}", s.file))?;
            (out.coff, format!("{}.OUT", s.file), s.program, format!("embedded {}.C", s.file))
        }
    };
    for s in &a.set {
        apply_set(&mut coff, s).map_err(|e| format!("run: {e}"))?;
    }
    let bytes = c40_loader::coff::to_bytes(&coff).map_err(|e| format!("run: {name}: {e}"))?;

    // The lab.
    let mut bench = bench_of(&a.bench)?;
    if let Some(s) = a.seed {
        bench.seed = s;
    }
    let mut bench = super::run_opts::configure_bench(bench, a.bench_config.as_deref(), &a.bench_set)
        .map_err(|e| format!("run: {e}"))?;
    let mut axis = time_axis(program, rate, &kopts);
    if bench.plant.discretization == Discretization::Tustin && bench.plant.rate_hz.is_none() {
        // Chapter 3's plant is stepped at the identification rate: the kernel's.
        bench.plant.rate_hz = Some(axis.kernel_rate_hz());
    }
    let bench_facts = match &a.input {
        Some(_) => None,
        // The bilinear model's rate is the kernel's (fs), not the stored-point rate: C40DDOFF.C
        // identifies at fs and keeps every 2nd result.
        None => Some(super::run_opts::bench_facts(&bench, &a.bench, axis.kernel_rate_hz()).map_err(|e| format!("run: {e}"))?),
    };
    let mut input_frames = None;
    if let Some(f) = &a.input {
        let mut rec = InputRecording::new(f);
        rec.allow_rate_mismatch = a.input_any_rate;
        rec.on_end = match a.input_end {
            InputEnd::Error => c40_peripherals::bench::EndOfRecording::Error,
            InputEnd::Zero => c40_peripherals::bench::EndOfRecording::HoldZero,
        };
        input_frames = Some(RecordingSource::check(&rec).map_err(|e| format!("run: --input {e}"))?);
        bench.input = Some(rec);
    }
    // The spectra are computed from a recording: --record-adc's, or a temporary one.
    let spectrum_tmp = (a.spectrum && a.record_adc.is_none()).then(|| a.out.join(format!(".spectrum-adc-{}.csv", std::process::id())));
    if let Some(f) = a.record_adc.as_ref().or(spectrum_tmp.as_ref()) {
        if spectrum_tmp.is_some() {
            std::fs::create_dir_all(&a.out).map_err(|e| format!("run: {}: {e}", a.out.display()))?;
        }
        set_record_adc(&mut bench, f).map_err(|e| format!("run: {e}"))?;
    }
    let tustin = bench.plant.discretization == Discretization::Tustin;
    let mut cfg = LabConfig {
        unmapped: match a.unmapped {
            Unmapped::Fault => UnmappedPolicy::Fault,
            Unmapped::Warn => UnmappedPolicy::Warn,
        },
        ..LabConfig::default()
    };
    cfg.dm.calibration_frames = a.adc_lag_frames == LagFrames::Zero;
    let silent_lag = if cfg.dm.calibration_frames { 0.0 } else { a.adc_lag.unwrap_or(1.0) };
    if let Some(l) = a.adc_lag {
        cfg.dm = cfg.dm.with_lag_seconds(l).map_err(|e| format!("run: --adc-lag: {e}"))?;
    }
    let mut target = LabTarget::new(cfg, bench);
    target.set_fast_forward(!a.no_fast_forward);
    // With zero frames the kernel stores points from the start: no silent lag to wait for.
    let bar = progress_bar(&a, &axis, kopts.buf_size.unwrap_or(program.spec().buf_size), silent_lag);
    if let Some(b) = &bar {
        let b = b.clone();
        target.set_progress(move |cycles| {
            let ms = cycles * 1000 / H1_HZ as u64;
            if b.length().is_some_and(|l| ms > l) {
                b.set_length(ms);
            }
            b.set_position(ms);
        });
    }
    let source = match &a.file {
        None => match seed_kernel(a.kernel.as_deref().unwrap_or("sdof")) {
            Ok(s) => Some((kernel_source(s, rate, &a.kernel_opt)?.0, format!("{}.C", s.file))),
            Err(_) => None,
        },
        Some(_) => None,
    };
    let source = source.as_ref().map(|(s, f)| (s.as_str(), f.as_str()));
    let mut observe = a.observe.clone();
    observe.dm_rate_hz = Some(axis.adc_rate_hz as u32);
    let (trace, observers) = super::observe::build(&observe, &coff, source).map_err(|e| format!("run: {e}"))?;
    let probe = super::probe::build(&a.probes, &coff, &a.out).map_err(|e| format!("run: {e}"))?;
    let trace = match &probe {
        Some((sink, window)) => Some(super::probe::attach(trace, sink.clone(), window.clone())),
        None => trace,
    };
    if let Some(t) = trace {
        target.chip_mut().attach_trace(t);
    }
    let mut api = match &a.netapi_cfg {
        None => NetApi::with_seed_config(target),
        Some(p) => {
            let text = std::fs::read(p).map_err(|e| format!("run: --netapi-cfg {}: {e}", p.display()))?;
            let cfg = c40_loader::netapi::cfg::parse_bytes(&text, &p.display().to_string())
                .map_err(|e| format!("run: --netapi-cfg {e}"))?;
            NetApi::new(cfg, target)
        }
    };
    if let Some(s) = a.seconds {
        api.set_read_timeout_s(s);
    }

    // The host program.
    let opts = HostOptions { out_dir: a.out.clone(), read_policy: ReadPolicy::Strict, buf_size: kopts.buf_size };
    let stdout = std::io::stdout();
    let mut console = stdout.lock();
    let received = run_program(&mut api, program, Executable::Bytes { name: &name, bytes: &bytes }, &opts, &mut console);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let received = received.map_err(|e| format!("run: {name}: {e}"))?;
    drop(console);
    let mut target = api.into_target();
    target.finish().map_err(|e| format!("run: {e}"))?;

    // Facts of the run.
    let cycles = c40_loader::netapi::Target::now(&target);
    let report = target.report();
    let board_counters = report.dm.map(|d| c40_traces::BoardCounters { samples: d.produced, late: d.unacknowledged, lost: d.lost });
    let budget = super::observe::finish(target.chip_mut(), &observers, board_counters).map_err(|e| format!("run: {e}"))?;
    let dm = target.chip().board().dm();
    // The time axis follows what the kernel really did: the DM rate it programmed (a FILE
    // kernel may set another than the seed's 4 kHz), and a check of the ISR calls per stored
    // point against the assumed decimation × keep.
    let mut axis_notes = Vec::new();
    if let Some(r) = dm.and_then(|d| d.sample_rate()) {
        if (r.hz() - axis.adc_rate_hz).abs() > 1e-6 * r.hz() {
            axis_notes.push(format!("the kernel programmed the DM for {} Hz, not the {} Hz assumed: the time axis uses {} Hz", r.hz(), axis.adc_rate_hz, r.hz()));
            axis.adc_rate_hz = r.hz();
        }
    }
    if let (Some(d), true) = (report.dm, a.file.is_some()) {
        let buf = kopts.buf_size.unwrap_or(program.spec().buf_size) as f64;
        let measured = (d.interrupts as f64 / buf).round();
        if measured >= 1.0 && measured as u32 != axis.samples_per_point {
            axis_notes.push(format!(
                "the kernel took {} ISR calls for {buf} stored points (≈ {measured} per point), the time axis assumes {} (the {} program's decimation × keep): check the kernel's counters",
                d.interrupts, axis.samples_per_point, program.spec().name
            ));
        }
    }
    // The kernel's first ISR call is the DM's first frame (a calibration frame, or sample 0).
    if let Some(first) = dm.and_then(|d| d.first_frame_cycle()) {
        axis.first_sample_s = first as f64 / H1_HZ - 1.0 / axis.adc_rate_hz;
    }
    let facts = RunFacts {
        kernel: Some(kernel_label.clone()),
        cycle_unit: Some("H1 (CLKIN/2, 40 ns)".to_string()),
        cycles_per_isr: super::observe::isr_cycles_at(target.chip(), axis.adc_rate_hz as u32).map(|(_, c)| c),
        lost_samples: report.dm.map(|d| d.lost),
        emulated_s: Some(cycles as f64 / H1_HZ),
        emulated_cycles: Some(cycles),
        // Wall time is printed, and written only on request: the files stay byte-identical
        // between runs.
        wall_s: a.json_wall_time.then(|| wall.elapsed().as_secs_f64()),
        unmapped: Some(UnmappedAccesses {
            policy: match a.unmapped {
                Unmapped::Fault => "fault",
                Unmapped::Warn => "warn",
            }
            .to_string(),
            reads: report.unmapped.reads,
            writes: report.unmapped.writes,
        }),
        bench: bench_facts.clone(),
        offline: None,
    };
    let mut facts = facts;
    let mut offline_modes = Vec::new();
    if let Some(rec) = a.record_adc.as_ref().or(spectrum_tmp.as_ref()) {
        let model = if program == Program::Pcsdof { c40_peripherals::identify::Model::Sdof } else { c40_peripherals::identify::Model::TwoDof };
        match super::identify::offline_of_recording(rec, model, u64::from(axis.decimation.max(1)), axis.kernel_rate_hz()) {
            Ok((j, secs)) => {
                facts.offline = Some(j);
                offline_modes = secs;
            }
            Err(e) => facts.offline = Some(serde_json::json!({ "error": e })),
        }
    }
    let spec = program.spec();
    let buf = kopts.buf_size.unwrap_or(spec.buf_size);
    let average_from = buf - buf / 10;
    let oopts = OutputOptions { average_from: Some(average_from), plots: !a.no_plots };
    let mut written = write_outputs(&a.out, &received, &axis, &facts, &oopts).map_err(|e| format!("run: {e}"))?;
    if let Some((sink, _)) = &probe {
        written.extend(super::probe::finish(sink, &a.out, !a.no_plots).map_err(|e| format!("run: --probe: {e}"))?);
    }
    if let Some(rec) = a.record_adc.as_ref().or(spectrum_tmp.as_ref()) {
        let r = super::spectrum::write(&a.out, rec, &axis, bench_facts.as_ref(), tustin, !a.no_plots);
        if let Some(t) = &spectrum_tmp {
            let _ = std::fs::remove_file(t);
        }
        written.extend(r.map_err(|e| format!("run: {e}"))?);
    }

    // Console report.
    let sum = summary(&received, &axis, &facts, Some(average_from));
    let mut o = std::io::stdout().lock();
    writeln!(o)?;
    if let (KernelRate::Fs(c), Some(f)) = (rate, a.fs) {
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
    match (&a.input, input_frames) {
        (Some(f), Some(n)) => {
            writeln!(o, "kernel      {kernel_label} ({}), input {} ({n} frames)", spec.name, f.display())?
        }
        _ => writeln!(o, "kernel      {kernel_label} ({}), bench {}", spec.name, a.bench)?,
    }
    for m in &sum.modes {
        let f = |p: &c40_loader::host::output::ModalParameters| {
            format!(
                "f = {} Hz (ω = {} rad/s), ζ = {}",
                p.f_hz.map_or("-".into(), |v| format!("{v:.4}")),
                p.omega_rad_s.map_or("-".into(), |v| format!("{v:.3}")),
                p.zeta.map_or("-".into(), |v| format!("{v:.5}")),
            )
        };
        writeln!(o, "mode {}      final: {}", m.mode, f(&m.last))?;
        writeln!(o, "            mean of last 10 % (points {}..{}): {}", sum.average_window.from_index, sum.average_window.to_index, f(&m.average))?;
        let a_last = m.last.modal_constant.map_or("-".into(), |v| format!("{v:.4}"));
        let a_avg = m.average.modal_constant.map_or("-".into(), |v| format!("{v:.4}"));
        writeln!(o, "            modal constant: final {a_last}, mean of last 10 % {a_avg} (V/V)")?;
        if let Some(c) = sum.corrected.modes.iter().find(|c| c.mode == m.mode) {
            let g = |v: &c40_loader::host::output::CorrectedValue| {
                format!(
                    "f = {} Hz, ζ = {}",
                    v.f_hz.map_or("-".into(), |v| format!("{v:.4}")),
                    v.zeta.map_or("-".into(), |v| format!("{v:.5}"))
                )
            };
            writeln!(o, "            corrected (§5.5, eq. 5.6-5.8 at {:.2} Hz): final {}; mean of last 10 % {}", sum.corrected.fs_hz, g(&c.last), g(&c.average))?;
        }
    }
    let show = |m: &Option<c40_peripherals::identify::ModalEstimate>| match m {
        Some(m) => format!("f = {:.4} Hz, ζ = {:.5}, modal constant {:.4}", m.omega / std::f64::consts::TAU, m.zeta, m.modal_constant),
        None => "-".into(),
    };
    for (i, s) in offline_modes.iter().enumerate() {
        writeln!(o, "off-line {}  least squares on the recording (eq. 3.1): bilinear {}; corrected {}", i + 1, show(&s.bilinear), show(&s.corrected))?;
    }
    if let Some(b) = &bench_facts {
        for (i, m) in b.modes.iter().enumerate() {
            writeln!(
                o,
                "bench {}     f = {:.4} Hz (bilinear at {:.2} Hz: {}), ζ = {:.5}, modal constant {:.4} 1/kg = {:.4} V/V",
                i + 1,
                m.f_hz,
                axis.kernel_rate_hz(),
                m.f_warped_hz.map_or("above Nyquist, aliased".to_string(), |w| format!("{w:.4} Hz")),
                m.zeta,
                m.modal_constant_per_kg,
                m.modal_constant_v_per_v
            )?;
        }
    }
    for n in &axis_notes {
        writeln!(o, "time axis   {n}")?;
    }
    if let Some(d) = report.dm {
        writeln!(
            o,
            "ISR         {} IIOF1 interrupts ({} on the DM's zero calibration frames), {} samples read, {} lost, {} unacknowledged",
            d.interrupts, d.calibration_frames, d.read, d.lost, d.unacknowledged
        )?;
    }
    writeln!(o, "            {}", super::observe::isr_line_at(target.chip(), axis.adc_rate_hz as u32))?;
    if a.unmapped == Unmapped::Warn {
        writeln!(
            o,
            "unmapped    {} reads (returned 0), {} writes (dropped)",
            report.unmapped.reads, report.unmapped.writes
        )?;
    }
    if let (Some(n), Some(d)) = (input_frames, report.dm) {
        if d.produced > n as u64 {
            writeln!(o, "warning     --input ended after {n} frames: the last {} samples were 0 V", d.produced - n as u64)?;
        }
    }
    for w in report.warnings.entries() {
        writeln!(o, "warning     {w}")?;
    }
    let ff = target.chip().ff_stats;
    writeln!(
        o,
        "time        {:.3} s emulated ({cycles} H1 cycles; fast-forward skipped {} cycles), {:.2} s wall",
        cycles as f64 / H1_HZ,
        ff.cycles_skipped,
        wall.elapsed().as_secs_f64()
    )?;
    if let Some((sink, _)) = &probe {
        writeln!(o, "probes      {} rows ({})", super::probe::rows(sink), a.probes.probe.join(", "))?;
    }
    super::observe::verdict(budget.as_ref(), &observers, &mut o).map_err(|e| format!("run: {e}"))?;
    writeln!(o, "files       {}", received.dat_files.iter().chain(written.iter()).map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))?;
    Ok(())
}

/// The progress bar (emulated time, ms) on stderr, when stderr is a terminal and
/// `--no-progress` is not given. Its length is the emulated time a seed kernel needs:
/// the calibration delay plus BUF_SIZE stored points (a FILE kernel may take longer; the bar
/// then stays full).
fn progress_bar(a: &Args, axis: &TimeAxis, points: usize, lag_s: f64) -> Option<indicatif::ProgressBar> {
    use std::io::IsTerminal;
    if a.no_progress || !std::io::stderr().is_terminal() {
        return None;
    }
    let points = points as f64;
    let expect_s = lag_s + points * axis.samples_per_point as f64 / axis.adc_rate_hz;
    let bar = indicatif::ProgressBar::with_draw_target(
        Some((expect_s * 1000.0).ceil() as u64),
        indicatif::ProgressDrawTarget::stderr(),
    );
    let style = indicatif::ProgressStyle::with_template(
        "{msg} [{bar:30}] {pos}/{len} ms emulated, {elapsed} wall",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar.set_message("run");
    Some(bar)
}
