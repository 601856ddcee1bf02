//! One lab run as a library call: a [`RunDescription`] in, an [`Outcome`] out.
//!
//! [`prepare`] checks the description and builds everything a run needs before any cycle
//! runs (the kernel compiled and `--set`-patched, the bench configured, a recording read
//! through once, netapi.cfg parsed): bad input fails here, with a message naming the file,
//! line and column, the option or the key. [`Prepared::run`] then runs the chain — NetAPI
//! load onto the emulated lab, the board and bench (or the recording), comm port 1, the LIA,
//! the kernel's host program — and returns the host program's arrays, the time axis and the
//! figures of the run ([`Figures`]: identified and true modes, §5.5's corrected modes,
//! errors, convergence time, cycles per ISR, lost samples, warnings, cycles, wall time) as
//! data, and what the description asked for on top: the off-line least squares and the
//! spectra of the run's own DM samples ([`analysis`]), the probed globals ([`probe`]).
//!
//! A run prints nothing and writes no output file: the caller writes the .dat/CSV/JSON and
//! plots from the outcome ([`Outcome::write_files`]) and says what it wants to say. The only
//! things that write during a run are the observers the caller hands over in [`Hooks`] or
//! names in the description (trace sinks the caller opened, `record_adc`).
//!
//! Every run is independent: it owns its chip, board, bench and host, and the crates hold
//! no mutable global state (the only statics are the decoder's table and the runtime
//! libraries, built once and read-only after), so runs may go on in parallel threads and
//! an outcome depends on its description alone.

pub mod analysis;
pub mod bench_opts;
pub mod checks;
pub mod conflicts;
pub mod desc;
pub mod figures;
pub mod kernel;
pub mod kernel_opts;
pub mod observe;
pub mod verdict;
mod prepare;
pub mod probe;

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use c40_loader::host::{run_program, Executable, HostOptions, IsrCycles, ReadPolicy, Received, RunFacts, TimeAxis, UnmappedAccesses, VectorIsrCycles};
use c40_loader::lab_target::{LabTarget, Supervisor};
use c40_loader::netapi::NetApi;
use c40_peripherals::bench::Capture;
use c40_peripherals::identify::Model;
use c40_peripherals::lab_board::BoardReport;
use c40_traces::{BudgetReport, Sink};

pub use desc::{Filter, InputEnd, InputSpec, KernelOpts, LagFrames, Load, ObserveSpec, ProbeSpec, RunDescription, SetValue, Symbols, Unmapped};
pub use kernel::{KernelRate, RateChoice};
/// Numbers in messages: exponent form beyond 1e15 and below 1e-9.
pub use c40_peripherals::bench::limits::shown as num;
pub use figures::{Figures, Status};
pub use prepare::{default_read_timeout, prepare, prepare_with, KernelCache, Prepared, MAX_ADC_LAG_S, MAX_SECONDS};

/// H1 cycles per second (50 MHz CLKIN / 2).
pub const H1_HZ: f64 = 25.0e6;

/// What the caller lends a run: a progress callback, where the host program's console
/// messages go, and the trace sinks it opened. `Hooks::default()` is a silent run.
#[derive(Default)]
pub struct Hooks<'a> {
    /// Called with the emulated H1 cycle count after every emulation slice (10 ms).
    pub progress: Option<Box<dyn FnMut(u64) + Send>>,
    /// The host program's `printf`s, as it makes them; `None`: dropped.
    pub console: Option<&'a mut dyn Write>,
    /// Sinks for the description's `observe.trace` files ([`observe::open_trace_sinks`]).
    pub trace_sinks: Vec<Box<dyn Sink>>,
    /// Called after every slice the host program spends waiting for the DSP: what it
    /// waits for, and the emulated seconds waited so far and until it gives up.
    pub waiting: Option<WaitingHook>,
}

/// [`Hooks::waiting`]: called with what the host waits for, the emulated seconds waited
/// and the limit.
pub type WaitingHook = Box<dyn FnMut(&str, f64, f64) + Send>;

/// Everything a run produced.
pub struct Outcome {
    /// The host program's arrays (the .dat contents) and what it read.
    pub received: Received,
    /// When each stored point was computed.
    pub axis: TimeAxis,
    /// The facts of the run for the JSON summary (`run` block).
    pub facts: RunFacts,
    /// The board's counters, warnings and unmapped accesses.
    pub board: BoardReport,
    /// The cycles-per-ISR console lines, one per vector taken, the busiest first.
    pub isr_lines: Vec<String>,
    /// Cycles the idle fast-forward skipped.
    pub ff_skipped: u64,
    /// Instructions the CPU executed (fast-forwarded passes not counted) and H1 cycles
    /// of ISR code.
    pub instructions_executed: u64,
    pub isr_cycles: u64,
    /// The cycle-budget report, when the description's `observe` asked for one.
    pub budget: Option<BudgetReport>,
    /// With an input recording: its frame count.
    pub input_frames: Option<usize>,
    /// First stored point of the averages (the last 10 %).
    pub average_from: usize,
    /// The run's figures, as data.
    pub figures: Figures,
    /// Host wall time of the run (prepare excluded), seconds.
    pub wall_s: f64,
    /// What the time axis learned from the run (a FILE kernel's DM rate, its ISR calls per
    /// stored point), one sentence each.
    pub axis_notes: Vec<String>,
    /// The off-line least squares on the run's samples (when the description asked: see
    /// [`RunDescription::offline`]); also in `facts.offline`.
    pub offline: Option<Result<analysis::Offline, String>>,
    /// The spectra of the run's samples (`spectrum`, `record_adc`).
    pub spectra: Option<Result<analysis::Spectra, String>>,
    /// The probed globals (`probe`).
    pub probes: Option<probe::ProbeSamples>,
    /// The DAC conversions (`dac`) and how many did not fit the log.
    pub dac: Option<(Vec<c40_peripherals::dmcb::DacSample>, u64)>,
    /// The bench's plant is chapter 3's Tustin one (the kernel's bilinear model then gives
    /// the structure's own frequencies back, not the warped ones).
    pub tustin: bool,
}

/// Prepares and runs `d` with `hooks`: [`prepare`] then [`Prepared::run`].
pub fn run(d: &RunDescription, hooks: Hooks<'_>) -> Result<Outcome, String> {
    prepare(d)?.run(hooks)
}

impl Prepared {
    /// Runs the lab: see the module doc. An error is the run's failure (a DSP fault, a host
    /// read that failed or timed out, a recording that ran out), named.
    pub fn run(&self, hooks: Hooks<'_>) -> Result<Outcome, String> {
        self.run_with(hooks, None).map(|(o, _)| o)
    }

    /// [`Prepared::run`] with `sup` running the chip's slices after the load (the
    /// debugger, `c40emu debug`: see [`Supervisor`]); also returns the lab as the run left
    /// it (the chip stopped where the host program had all its data).
    pub fn run_supervised(&self, hooks: Hooks<'_>, sup: Box<dyn Supervisor>) -> Result<(Outcome, LabTarget), String> {
        self.run_with(hooks, Some(sup))
    }

    fn run_with(&self, hooks: Hooks<'_>, sup: Option<Box<dyn Supervisor>>) -> Result<(Outcome, LabTarget), String> {
        let wall = Instant::now();
        let Hooks { progress, console, trace_sinks, waiting } = hooks;
        let mut target = LabTarget::new(self.lab.clone(), self.bench.clone());
        target.set_fast_forward(self.desc.fast_forward);
        if self.desc.dac {
            target.set_dac_log();
        }
        if let Some(p) = progress {
            target.set_progress(p);
        }
        if let Some(mut w) = waiting {
            target.set_wait_notice(move |x| w(x.what, (x.now - x.since) as f64 / H1_HZ, (x.deadline - x.since) as f64 / H1_HZ));
        }
        if let Some(s) = sup {
            target.set_supervisor(s);
        }
        let source = self.source.as_ref().map(|(s, f)| (s.as_str(), f.as_str()));
        let (trace, observers) = observe::build(&self.desc.observe, &self.coff, source, trace_sinks, self.axis.adc_rate_hz as u32)?;
        let probe_sink = self.probes.as_ref().map(probe::sink);
        let trace = match (&self.probes, &probe_sink) {
            (Some(p), Some(sink)) => Some(probe::attach(trace, sink.clone(), p.window.clone())),
            _ => trace,
        };
        if let Some(t) = trace {
            target.chip_mut().attach_trace(t);
        }
        let mut api = match &self.netapi_cfg {
            None => NetApi::with_seed_config(target),
            Some(cfg) => NetApi::new(cfg.clone(), target),
        };
        api.set_read_timeout_s(self.read_timeout_s);
        api.set_load_mode(match self.desc.load {
            Load::CommBoot => c40_loader::netapi::LoadMode::CommBoot,
            Load::Direct => c40_loader::netapi::LoadMode::Direct,
        });
        let opts = HostOptions { out_dir: None, read_policy: ReadPolicy::Strict, buf_size: Some(self.points as usize) };
        let mut sink = std::io::sink();
        let console: &mut dyn Write = match console {
            Some(c) => c,
            None => &mut sink,
        };
        let exe = Executable::Bytes { name: &self.name, bytes: &self.bytes };
        let received = match run_program(&mut api, self.program, exe, &opts, console) {
            Ok(r) => r,
            Err(e) => {
                let note = self.overran(&api.into_target()).map(|n| format!("; {n}")).unwrap_or_default();
                return Err(format!("{}: {e}{note}", self.name));
            }
        };
        let mut target = api.into_target();
        let capture = target.chip_mut().board_mut().dm_mut().and_then(|d| d.take_capture());
        let dac = match target.chip().board().dm() {
            Some(d) if self.desc.dac => Some((d.dac_log().to_vec(), d.dac_dropped())),
            _ => None,
        };
        target.finish()?;
        let board = target.report();
        let counters = board.dm.map(|d| c40_traces::BoardCounters { samples: d.produced, late: d.unacknowledged, lost: d.lost });
        let budget = observe::finish(target.chip_mut(), &observers, counters)?;
        let probes = probe_sink.as_ref().map(probe::take);
        let out = self.outcome(&target, Ran { received, board, budget, capture, probes, dac }, wall);
        Ok((out, target))
    }

    /// Why a failed run failed, when its ISR could not keep up with the DM: an ISR service
    /// longer than the DM's sample period (25 MHz / DM rate, H1 cycles; with the samples the
    /// DM overwrote or interrupted again before the ISR took them). A seed kernel's longest
    /// service is known only from a run, so this is said after the fact, with the highest DM
    /// rate of §4.1.4's table whose period holds the longest service seen.
    fn overran(&self, target: &LabTarget) -> Option<String> {
        let dm_hz = self.axis.adc_rate_hz as u32;
        let period = 25_000_000 / u64::from(dm_hz.max(1));
        let service = observe::isr_cycles_at(target.chip(), dm_hz).map(|(_, c)| c.max);
        let dm = target.report().dm?;
        let missed = dm.lost.saturating_sub(dm.lost_after_last_read) + dm.unacknowledged;
        let m = service.filter(|&m| m > period)?;
        let rate = match self.desc.fs {
            Some(fs) => format!("--fs {}", num(fs)),
            None => format!("the DM's {dm_hz} Hz"),
        };
        let mut why = format!(
            "the ISR overran its sample period at {rate} (the DM samples at {dm_hz} Hz: a period of {period} H1 cycles): a service took {m} cycles"
        );
        if missed > 0 {
            why.push_str(&format!("; {missed} samples came before the ISR took the previous one"));
        }
        why.push_str("; ");
        why.push_str(&kernel::fitting_rate(self.axis.kernel_rate_hz(), m, self.source.is_some()));
        Some(why)
    }

    /// The time axis as the run showed it: the first sample's time; for a FILE kernel the DM
    /// rate it really programmed, and a note when its ISR calls per stored point are not the
    /// host program's decimation × keep.
    fn axis_of_run(&self, target: &LabTarget, board: &BoardReport) -> (TimeAxis, Vec<String>) {
        let mut axis = self.axis;
        let mut notes = Vec::new();
        let dm = target.chip().board().dm();
        if let Some(r) = dm.and_then(|d| d.sample_rate()) {
            if (r.hz() - axis.adc_rate_hz).abs() > 1e-6 * r.hz() {
                notes.push(format!("the kernel programmed the DM for {} Hz, not the {} Hz assumed: the time axis uses {} Hz", r.hz(), axis.adc_rate_hz, r.hz()));
                axis.adc_rate_hz = r.hz();
            }
        }
        if let (Some(d), true) = (board.dm, self.desc.file.is_some()) {
            let buf = f64::from(self.points);
            let measured = (d.interrupts as f64 / buf).round();
            if measured >= 1.0 && measured as u32 != axis.samples_per_point {
                notes.push(format!(
                    "the kernel took {} ISR calls for {buf} stored points (≈ {measured} per point), the time axis assumes {} (the {} program's decimation × keep): check the kernel's counters",
                    d.interrupts, axis.samples_per_point, self.program.spec().name
                ));
            }
        }
        // The kernel's first ISR call is the DM's first frame (a calibration frame, or sample 0).
        if let Some(first) = dm.and_then(|d| d.first_frame_cycle()) {
            axis.first_sample_s = first as f64 / H1_HZ - 1.0 / axis.adc_rate_hz;
        }
        (axis, notes)
    }

    /// The off-line fit and the spectra of the captured samples at rate `fs`, as the
    /// description asks.
    #[allow(clippy::type_complexity)]
    fn analyse(&self, capture: Option<&Capture>, fs: f64) -> (Option<Result<analysis::Offline, String>>, Option<Result<analysis::Spectra, String>>) {
        let missing = "the DM made no conversion after its calibration delay";
        let offline = self.desc.wants_offline().then(|| {
            let model = if self.program == c40_loader::host::Program::Pcsdof { Model::Sdof } else { Model::TwoDof };
            capture.map_or_else(|| Err(missing.to_string()), |c| analysis::offline(c, model, fs))
        });
        let spectra = self.desc.wants_spectrum().then(|| {
            capture.map_or_else(|| Err(missing.to_string()), |c| analysis::spectra(c, fs, self.bench_facts.as_ref(), self.tustin))
        });
        (offline, spectra)
    }

    fn outcome(&self, target: &LabTarget, ran: Ran, wall: Instant) -> Outcome {
        let Ran { received, board, budget, capture, probes, dac } = ran;
        let cycles = c40_loader::netapi::Target::now(target);
        let (axis, axis_notes) = self.axis_of_run(target, &board);
        let dm_hz = axis.adc_rate_hz as u32;
        let lost_in_isr = board.dm.map(|d| d.lost_in_isr);
        let isr = observe::isr_cycles_at(target.chip(), dm_hz).map(|(_, c)| IsrCycles { lost_in_isr, ..c });
        let facts = RunFacts {
            kernel: Some(self.kernel_label.clone()),
            cycle_unit: Some("H1 (CLKIN/2, 40 ns)".to_string()),
            cycles_per_isr: isr,
            cycles_per_isr_other: observe::isr_cycles_others(target.chip(), dm_hz).into_iter().map(|(vector, cycles)| VectorIsrCycles { vector, cycles }).collect(),
            lost_samples: board.dm.map(|d| d.lost),
            emulated_s: Some(cycles as f64 / H1_HZ),
            emulated_cycles: Some(cycles),
            wall_s: None,
            speed: None,
            unmapped: Some(UnmappedAccesses {
                policy: match self.desc.unmapped {
                    Unmapped::Fault => "fault",
                    Unmapped::Warn => "warn",
                }
                .to_string(),
                reads: board.unmapped.reads,
                writes: board.unmapped.writes,
            }),
            bench: self.bench_facts.clone(),
            offline: None,
            dma: c40_loader::host::DmaFacts::of_chip(target.chip()),
        };
        let (offline, spectra) = self.analyse(capture.as_ref(), axis.kernel_rate_hz());
        let mut facts = facts;
        facts.offline = offline.as_ref().map(|r| match r {
            Ok(o) => o.json(),
            Err(e) => serde_json::json!({ "error": e }),
        });
        let average_from = self.points as usize - self.points as usize / 10;
        let input_zero = match (self.input_frames, board.dm) {
            (Some(n), Some(d)) if d.produced > n as u64 => Some(d.produced - n as u64),
            _ => None,
        };
        let busiest = observe::isr_cycles(target.chip()).map(|(v, _)| v);
        let stats = busiest.map(|v| target.chip().isr_stats(v));
        let figures = figures::compute(&figures::Inputs {
            received: &received,
            axis: &axis,
            facts: &facts,
            average_from,
            isr: stats,
            isr_dist: busiest.map(|v| target.chip().isr_dist(v)),
            budget: budget.as_ref(),
            board: &board,
            input_zero,
            input_frames: self.input_frames,
            offline: offline.as_ref().and_then(|r| r.as_ref().ok()),
        });
        Outcome {
            isr_lines: observe::isr_lines_at(target.chip(), dm_hz),
            ff_skipped: target.chip().ff_stats.cycles_skipped,
            instructions_executed: target.chip().instructions_executed(),
            isr_cycles: target.chip().isr_cycles(),
            received,
            axis,
            facts,
            board,
            budget,
            input_frames: self.input_frames,
            average_from,
            figures,
            wall_s: wall.elapsed().as_secs_f64(),
            axis_notes,
            offline,
            spectra,
            probes,
            dac,
            tustin: self.tustin,
        }
    }
}

/// What a run leaves for its outcome.
struct Ran {
    received: Received,
    board: BoardReport,
    budget: Option<BudgetReport>,
    capture: Option<Capture>,
    probes: Option<probe::ProbeSamples>,
    dac: Option<(Vec<c40_peripherals::dmcb::DacSample>, u64)>,
}

impl Outcome {
    /// How fast this run went (depends on the host: not part of the deterministic output).
    pub fn speed(&self) -> c40_loader::host::SpeedFacts {
        c40_loader::host::SpeedFacts::of(self.figures.emulated_cycles, self.instructions_executed, self.isr_cycles, self.wall_s)
    }
}

/// What [`Outcome::write_files`] should write.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// Draw the PNG/SVG figures.
    pub plots: bool,
    /// Put the wall time into the JSON (`run.wall_s`; the file then differs between runs).
    pub json_wall_time: bool,
}

impl Outcome {
    /// The host program's .dat files, then the CSV, the JSON summary and the figures, into
    /// `dir` (each atomically); returns the paths in write order.
    pub fn write_files(&self, dir: &std::path::Path, o: &WriteOptions) -> Result<Vec<PathBuf>, String> {
        let mut out = c40_loader::host::write_dat_files(dir, &self.received).map_err(|e| e.to_string())?;
        let mut facts = self.facts.clone();
        if o.json_wall_time {
            facts.wall_s = Some(self.wall_s);
            facts.speed = Some(self.speed());
        }
        let oopts = c40_loader::host::OutputOptions { average_from: Some(self.average_from), plots: o.plots };
        let w = c40_loader::host::write_outputs(dir, &self.received, &self.axis, &facts, &oopts).map_err(|e| e.to_string())?;
        out.extend(w);
        Ok(out)
    }
}
