//! The PC/DMCB carrier's site-A registers — its AMELIA and the Crystal DM behind it — as a
//! bus device that drives the C40's IIOF1 (seed §4.1.4–4.1.6, Table 4.2, App. B carrier.h;
//! reference `c4x-toolchain-and-board.md` §5.4–5.5).
//!
//! # Registers (offset from the carrier base, 0xB0000300 in DSPLINK space 4)
//!
//! | off | read | write |
//! |---|---|---|
//! | 0 | Ch0 input data (latest sample, code in D31–D16) | Ch0 output (DAC) data |
//! | 1 | Reset: the read resets all DM logic, returns 0 | Timer1 (stored, no effect: "not used by this DM") |
//! | 2 | Ch2 data: absent on the 2-channel DM, reads 0 (warning) | ignored (warning) |
//! | 3 | Interrupt Status (bit 0 input full, bit 1 output empty, bit 2 = 0); **the read clears it** | Interrupt Mask (bits 2–0) |
//! | 4 | Ch1 input data | Ch1 output (DAC) data |
//! | 5 | AMELIA Status: undocumented, reads 0 (warning) | AMELIA Control (8 bits; CM6 = bit 6, CM4 = bit 4) |
//! | 6 | Ch3 data: absent, reads 0 (warning) | ignored (warning) |
//! | 7 | "not used": reads 0 (warning) | Route / User Control / Configuration (see below) |
//!
//! The device is 16 bits wide on D31–D16: every read puts its 16-bit value in D31–D16 with
//! D15–D0 = 0, every write takes the register value from D31–D16. A write with non-zero
//! D15–D0 gets a warning (the value was probably not shifted left by 16).
//!
//! **Offset 7** holds three write registers; how the AMELIA tells them apart is not
//! documented. Model (reference §5.4's proposal): a value of 0xB390 is always the
//! Configuration key; otherwise, counting since the last Reset read, the 1st write is Route,
//! the 2nd User Control, the 3rd a Configuration write with a wrong key (warning, AMELIA
//! stays locked), later ones are ignored with a warning.
//!
//! # Starting the DM, and time
//!
//! The DM starts as soon as, since the last Reset read, (a) AMELIA Control has been written with
//! CM6 = 1 after being 0 (the reset value is 0, so the seed's 0xB3 → 0xF3 and a bare 0xF3
//! both qualify), (b) User Control has been written and (c) the key is in. The cycle at
//! which the last of these happens is the **start**; the rate is decoded then
//! ([`crate::amelia::decode`]; warnings for combinations the seed does not list). After the
//! calibration delay `lag_cycles` (default 1.0 s; not documented for the real board) sample
//! `j` of this start is taken at CPU cycle
//!
//! ```text
//!   start + lag_cycles + ⌊ j · f_H1 · P · N / MCLK1 ⌋      (exact integer arithmetic)
//! ```
//!
//! i.e. `start + lag + ⌊j·f_H1/f_s⌋`. Writing CM6 = 0 stops the DM; CM6 = 1 again restarts it
//! (new start, new calibration delay). Other changes while it runs are ignored with a
//! warning (the rate is fixed at start).
//!
//! At each sample: both input codes are latched (the DM samples the two channels
//! simultaneously), status bits 0 and 1 are set (whatever the mask: the mask gates only the
//! line, so status can be polled), the DAC takes the output registers (logged once the CPU
//! has written an output), and IIOF1 is driven low if `status & mask ≠ 0`. The line stays
//! low until Interrupt Status is read (the read returns the status and clears it). A sample whose data registers were not
//! read (neither channel) before the next one overwrote them is **lost**. The analog input
//! keeps its own sample index `k` across restarts at the same rate, so the bench (and an ADC
//! recording) runs on without a gap; a restart at another rate reopens the input at `t = 0`
//! (warning: a recording is started again).

use crate::amelia::{self, SampleRate, CM6, KEY, MCLK1_HZ};
use crate::bench::{BenchConfig, BenchError};
use crate::crystal_dm::{bus_word, DmInputs};
use crate::warnings::{BoardFault, Warnings};
use c40_emulator::chip::IsrWindow;

mod registers;

/// The C40's H1 clock on the seed's 50 MHz module (Hz): the counted cycle.
pub const F_H1_HZ: u64 = 25_000_000;

/// Register offsets (Table 4.2, carrier.h).
pub mod reg {
    pub const CH0_DATA: u32 = 0;
    pub const RESET_TIMER1: u32 = 1;
    pub const CH2_DATA: u32 = 2;
    pub const INT_STATUS_MASK: u32 = 3;
    pub const CH1_DATA: u32 = 4;
    pub const AMELIA_STATUS_CTRL: u32 = 5;
    pub const CH3_DATA: u32 = 6;
    pub const ROUTE_USER_CONFIG: u32 = 7;
    /// Number of registers (offsets 0..=7).
    pub const COUNT: u32 = 8;
}

/// The carrier's address in the seed's set-up (LK3 = 0x300: DSPLINK space 4).
pub const DEFAULT_BASE: u32 = 0xB000_0300;

/// Interrupt Status / Mask bit 0: input data registers full.
pub const INT_INPUT_FULL: u8 = 1;
/// Interrupt Status / Mask bit 1: output data registers empty.
pub const INT_OUTPUT_EMPTY: u8 = 2;

/// Timing options of the DM.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DmConfig {
    /// CPU H1 clock (Hz); 25 MHz for the 50 MHz C40.
    pub f_h1_hz: u64,
    /// Calibration delay from the start to sample 0, in H1 cycles (the CLI's `--adc-lag`).
    pub lag_cycles: u64,
    /// During the calibration delay the frame clock already runs: the DM delivers frames
    /// (status, IIOF1) at the sample rate with 0 codes, so the ISR runs on flat data —
    /// §5.4.1: "a lag of almost one second between the moment the C40 executes the code and
    /// starts the training process and the actual arrival of the first samples of data ...
    /// appears mostly as a flat region at the beginning of the time history. When the
    /// sampling rate is high, the problem becomes more apparent." `false`: silence until
    /// sample 0 (the CLI's `--adc-lag-frames none`).
    pub calibration_frames: bool,
}

impl Default for DmConfig {
    /// 25 MHz H1, 1.0 s calibration delay.
    fn default() -> Self {
        DmConfig {
            f_h1_hz: F_H1_HZ,
            lag_cycles: F_H1_HZ,
            calibration_frames: true,
        }
    }
}

impl DmConfig {
    /// The zero frames delivered before sample 0 at a rate of `mclk_per_sample` MCLK1
    /// periods per sample: those one, two, … periods before sample 0 that still fall after
    /// the start (0 when [`calibration_frames`](Self::calibration_frames) is off).
    pub fn calibration_frames_at(&self, mclk_per_sample: u64) -> u64 {
        if !self.calibration_frames {
            return 0;
        }
        // offset(n) < lag  ⇔  n·f_H1·P < lag·MCLK1 (exact integers).
        let per = u128::from(self.f_h1_hz) * u128::from(mclk_per_sample);
        let lim = u128::from(self.lag_cycles) * u128::from(MCLK1_HZ);
        if per == 0 || lim == 0 {
            return 0;
        }
        ((lim - 1) / per).min(u128::from(u64::MAX)) as u64
    }

    /// The calibration delay given in seconds (rounded to the nearest H1 cycle).
    pub fn with_lag_seconds(mut self, seconds: f64) -> Result<Self, BenchError> {
        if !(seconds.is_finite() && (0.0..1.0e6).contains(&seconds)) {
            return Err(BenchError::Config(format!(
                "ADC calibration delay {seconds} s must be between 0 and 1e6 s"
            )));
        }
        self.lag_cycles = (seconds * self.f_h1_hz as f64).round() as u64;
        Ok(self)
    }
}

/// Run counters of the DM.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DmCounters {
    /// Samples converted (each one is in an ADC recording).
    pub produced: u64,
    /// Samples whose data the CPU read (Ch0 or Ch1, at least once).
    pub read: u64,
    /// Samples overwritten by the next one before the CPU read either channel.
    pub lost: u64,
    /// Of `lost`, those after the CPU's last read of a sample: at the end of a run, the
    /// conversions the DM went on making after the kernel stopped reading (the seed kernels
    /// turn interrupts off once the record is full and `send_msg` runs), not a late ISR.
    pub lost_after_last_read: u64,
    /// Of `lost`, those overwritten while an ISR ran (the chip's [`IsrWindow`], told
    /// through `Board::isr_window`; 0 on a chip that does not measure ISRs): the ISR did not
    /// take the sample before the next one came, so it overran.
    pub lost_in_isr: u64,
    /// Times IIOF1 went from high to low.
    pub interrupts: u64,
    /// Samples that arrived while the previous input-full status was still unread (the
    /// ISR had not acknowledged the previous interrupt).
    pub unacknowledged: u64,
    /// Interrupt Status reads.
    pub status_reads: u64,
    /// Writes to the Ch0/Ch1 output registers.
    pub dac_writes: u64,
    /// Starts of the DM (0 → running transitions).
    pub starts: u64,
    /// Zero frames delivered during calibration delays ([`DmConfig::calibration_frames`]);
    /// not samples: not in `produced`, `lost`, `unacknowledged` or a recording.
    pub calibration_frames: u64,
}

/// The most DAC conversions [`Dmcb::enable_dac_log`] keeps: 2²² (17.5 minutes at
/// 4 kHz, 96 MiB).
pub const MAX_DAC_LOG: usize = 1 << 22;

/// One DAC conversion: the output registers as the DM took them at sample `k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DacSample {
    pub k: u64,
    pub cycle: u64,
    /// `[ch0, ch1]` codes (D31–D16 of the last writes). The output stage inverts, as the
    /// input stage does: the output voltage is `crystal_dm::code_to_volts(code)`.
    pub codes: [i16; 2],
}

/// Builds the analog input at a sample rate (Hz), when the DM starts.
pub type InputFactory = Box<dyn FnMut(f64) -> Result<DmInputs, BenchError> + Send>;

#[derive(Debug, Clone, Copy)]
struct Schedule {
    /// Cycle of sample j = 0 (start + lag).
    first: u64,
    rate: SampleRate,
    /// Next frame of this start: j < 0 are calibration frames, one sample period apart
    /// back from sample 0, all after the start.
    j: i64,
    /// Input sample index of j = 0.
    k0: u64,
}

/// The PC/DMCB site-A registers with the AMELIA and the Crystal DM.
pub struct Dmcb {
    cfg: DmConfig,
    /// Bus address of register 0 (for messages): 0xB0000300 in DSPLINK space 4.
    base: u32,
    factory: InputFactory,
    inputs: Option<(SampleRate, DmInputs)>,
    /// Next input sample index.
    k_next: u64,
    // Registers.
    int_mask: u8,
    int_status: u8,
    control: u8,
    route: u16,
    user_control: Option<u16>,
    timer1: u16,
    key: bool,
    offset7_writes: u8,
    /// CM6 went 0 → 1 since the last reset / stop.
    cm6_started: bool,
    latched: [i16; 2],
    unread: bool,
    /// The latched frame is a sample (not a calibration frame).
    latched_sample: bool,
    out: [i16; 2],
    out_written: bool,
    run: Option<Schedule>,
    /// The cycle of `run`'s next frame, kept with `run` ([`Self::set_run`]): the chip asks
    /// for it at every event boundary and it costs a 128-bit division to compute.
    next_at: Option<u64>,
    line_low: bool,
    last_interrupt: Option<u64>,
    /// `(asserted, released)` cycles of every IIOF1 assertion, when enabled.
    irq_log: Option<Vec<(u64, Option<u64>)>>,
    counters: DmCounters,
    warnings: Warnings,
    /// The DAC conversions, when enabled ([`Dmcb::enable_dac_log`]), at most
    /// [`MAX_DAC_LOG`]; the conversions past it are counted in `dac_dropped`.
    dac: Option<Vec<DacSample>>,
    dac_dropped: u64,
    fault: Option<BoardFault>,
    /// Conversions and lost samples for a listening trace (`None`: not tracing).
    trace: Option<Vec<c40_traces::Event>>,
    /// When the chip's ISRs ran ([`Dmcb::set_isr_window`]).
    isr_window: IsrWindow,
}

impl std::fmt::Debug for Dmcb {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dmcb")
            .field("cfg", &self.cfg)
            .field("running", &self.run)
            .field("counters", &self.counters)
            .finish_non_exhaustive()
    }
}

impl Dmcb {
    /// A DM whose analog input `factory` opens at the decoded rate when the DM starts.
    pub fn new(cfg: DmConfig, factory: InputFactory) -> Self {
        Dmcb {
            cfg,
            base: DEFAULT_BASE,
            factory,
            inputs: None,
            k_next: 0,
            int_mask: 0,
            int_status: 0,
            control: 0,
            route: 0,
            user_control: None,
            timer1: 0,
            key: false,
            offset7_writes: 0,
            cm6_started: false,
            latched: [0; 2],
            unread: false,
            latched_sample: false,
            out: [0; 2],
            out_written: false,
            run: None,
            next_at: None,
            line_low: false,
            last_interrupt: None,
            irq_log: None,
            counters: DmCounters::default(),
            trace: None,
            warnings: Warnings::new(),
            dac: None,
            dac_dropped: 0,
            fault: None,
            isr_window: IsrWindow::default(),
        }
    }

    /// A DM measuring the analog bench (or the recording it plays), recording the
    /// conversions where the bench configuration says ([`BenchConfig::dm_inputs`]).
    pub fn from_bench(cfg: DmConfig, bench: BenchConfig) -> Self {
        Self::new(cfg, Box::new(move |fs| bench.dm_inputs(fs)))
    }

    /// Sets the bus address of register 0 (used in messages only; decoding is the
    /// DSPLINK's).
    pub fn set_base(&mut self, base: u32) {
        self.base = base;
    }

    pub fn base(&self) -> u32 {
        self.base
    }

    pub fn config(&self) -> &DmConfig {
        &self.cfg
    }

    // ----- state queries -----

    /// True while IIOF1 is driven low (an enabled interrupt status is pending).
    pub fn iiof1_asserted(&self) -> bool {
        self.line_low
    }

    /// The electrical level of the IIOF1 line: `true` = high (inactive), `false` = low.
    pub fn iiof1_level(&self) -> bool {
        !self.line_low
    }

    /// The cycle of the next sample, if the DM runs.
    pub fn next_event(&self) -> Option<u64> {
        self.next_at
    }

    /// The only way `run` changes: keeps [`Self::next_event`]'s answer with it.
    fn set_run(&mut self, run: Option<Schedule>) {
        self.run = run;
        self.next_at = run.map(|s| self.sample_cycle_of(&s, s.j));
    }

    /// The DM's rate since its last start.
    pub fn sample_rate(&self) -> Option<SampleRate> {
        self.run.map(|s| s.rate)
    }

    /// Cycle of sample `j` of the current start (`None` if the DM is not running).
    pub fn sample_cycle(&self, j: u64) -> Option<u64> {
        self.run.map(|s| self.sample_cycle_of(&s, j as i64))
    }

    /// The start cycle + calibration delay (cycle of sample 0) of the current run.
    pub fn first_sample_cycle(&self) -> Option<u64> {
        self.run.map(|s| s.first)
    }

    /// The cycle of the current run's first frame: its first calibration frame, or sample 0
    /// when there are none.
    pub fn first_frame_cycle(&self) -> Option<u64> {
        self.run.map(|s| self.sample_cycle_of(&s, -self.calibration_frame_count(&s)))
    }

    /// Calibration frames of a start: those one, two, … periods before sample 0 that
    /// still fall after the start (none when `calibration_frames` is off).
    fn calibration_frame_count(&self, s: &Schedule) -> i64 {
        (self.cfg.calibration_frames_at(s.rate.mclk_per_sample()).min(i64::MAX as u64 / 2)) as i64
    }

    /// Cycle at which IIOF1 last went low.
    pub fn last_interrupt_cycle(&self) -> Option<u64> {
        self.last_interrupt
    }

    /// The chip's ISRs as of now (the board forwards `Board::isr_window`).
    pub fn set_isr_window(&mut self, w: IsrWindow) {
        self.isr_window = w;
    }

    pub fn counters(&self) -> DmCounters {
        self.counters
    }

    pub fn warnings(&self) -> &Warnings {
        &self.warnings
    }

    /// Keeps each DAC conversion from now on, from the first sample after the CPU writes
    /// an output register: 24 bytes a sample, at most [`MAX_DAC_LOG`] of them (the rest
    /// are counted, [`Dmcb::dac_dropped`]). Off by default: a run that does not ask for
    /// the outputs keeps nothing per sample.
    pub fn enable_dac_log(&mut self) {
        self.dac.get_or_insert_with(Vec::new);
    }

    /// Every DAC conversion since the CPU first wrote an output register (empty unless
    /// [`Dmcb::enable_dac_log`]).
    pub fn dac_log(&self) -> &[DacSample] {
        self.dac.as_deref().unwrap_or(&[])
    }

    /// Conversions after the log held [`MAX_DAC_LOG`] (not kept).
    pub fn dac_dropped(&self) -> u64 {
        self.dac_dropped
    }

    /// The codes in the input data registers now.
    pub fn latched_codes(&self) -> [i16; 2] {
        self.latched
    }

    /// Why the DM is not running (empty when it runs): for a run that saw no samples.
    pub fn start_blockers(&self) -> Vec<String> {
        if self.run.is_some() {
            return Vec::new();
        }
        let mut v = Vec::new();
        if !self.cm6_started {
            v.push(format!(
                "AMELIA Control ({:#010x}) was never written with CM6 = 1 (calibration start)",
                self.base + reg::AMELIA_STATUS_CTRL
            ));
        }
        if self.user_control.is_none() {
            v.push(format!(
                "User Control (2nd non-key write to {:#010x}) was never written",
                self.base + reg::ROUTE_USER_CONFIG
            ));
        }
        if !self.key {
            v.push(format!(
                "the Configuration key 0xB390 was never written to {:#010x}",
                self.base + reg::ROUTE_USER_CONFIG
            ));
        }
        v
    }

    /// A sticky device failure (input recording ended, recorder I/O error).
    pub fn fault(&self) -> Option<&BoardFault> {
        self.fault.as_ref()
    }

    // ----- time -----

    fn sample_cycle_of(&self, s: &Schedule, j: i64) -> u64 {
        let num = u128::from(j.unsigned_abs())
            * u128::from(self.cfg.f_h1_hz)
            * u128::from(s.rate.mclk_per_sample());
        let off = (num / u128::from(MCLK1_HZ)) as u64;
        if j >= 0 {
            s.first + off
        } else {
            s.first - off
        }
    }

    /// Keep conversions and lost samples for a trace (on) or stop (off).
    pub fn set_trace(&mut self, on: bool) {
        self.trace = on.then(Vec::new);
    }

    /// Hand the kept trace events to `emit`, oldest first.
    pub fn drain_trace(&mut self, emit: &mut dyn FnMut(&c40_traces::Event)) {
        // (Asked after every traced step; mostly there is nothing.)
        if let Some(t) = self.trace.as_mut().filter(|t| !t.is_empty()) {
            for e in t.drain(..) {
                emit(&e);
            }
        }
    }

    /// True when [`Dmcb::drain_trace`] has events to hand.
    #[inline]
    pub fn trace_pending(&self) -> bool {
        self.trace.as_ref().is_some_and(|t| !t.is_empty())
    }

    /// Takes every sample due at or before `now`.
    pub fn advance(&mut self, now: u64) -> Result<(), BoardFault> {
        if let Some(f) = &self.fault {
            return Err(f.clone());
        }
        while let Some(c) = self.next_event() {
            if c > now {
                break;
            }
            self.produce(c)?;
        }
        Ok(())
    }

    fn produce(&mut self, cycle: u64) -> Result<(), BoardFault> {
        let Some(mut s) = self.run else { return Ok(()) };
        if s.j < 0 {
            return self.calibration_frame(cycle, s);
        }
        let k = s.k0 + s.j as u64;
        let codes = match self.inputs.as_mut() {
            Some((_, inp)) => inp.convert(k, cycle),
            None => Err(BenchError::Config("DM running without an input".into())),
        };
        let codes = match codes {
            Ok(c) => c,
            Err(e) => {
                let f = BoardFault::Device {
                    cycle,
                    message: format!("Crystal DM input: {e}"),
                };
                self.fault = Some(f.clone());
                self.set_run(None);
                return Err(f);
            }
        };
        if self.unread && self.latched_sample {
            self.counters.lost += 1;
            self.counters.lost_after_last_read += 1;
            self.counters.lost_in_isr += u64::from(self.isr_window.running_at(cycle));
            if let Some(t) = &mut self.trace {
                t.push(c40_traces::Event::DmLost(c40_traces::DmLost { cycle, k: k.saturating_sub(1) }));
            }
        }
        if let Some(t) = &mut self.trace {
            let late = self.int_status & INT_INPUT_FULL != 0;
            t.push(c40_traces::Event::DmSample(c40_traces::DmSample { cycle, k, codes, late }));
        }
        self.latched = codes;
        self.unread = true;
        self.latched_sample = true;
        self.counters.produced += 1;
        if self.out_written {
            if let Some(log) = &mut self.dac {
                if log.len() < MAX_DAC_LOG {
                    log.push(DacSample { k, cycle, codes: self.out });
                } else {
                    self.dac_dropped += 1;
                }
            }
        }
        if self.int_status & INT_INPUT_FULL != 0 {
            self.counters.unacknowledged += 1;
        }
        self.int_status |= INT_INPUT_FULL | INT_OUTPUT_EMPTY;
        s.j += 1;
        self.k_next = k + 1;
        self.set_run(Some(s));
        self.update_line(cycle);
        Ok(())
    }

    /// A frame of the calibration delay: 0 codes, status and IIOF1 as for a sample; no
    /// input is read, nothing recorded, no sample counted.
    fn calibration_frame(&mut self, cycle: u64, mut s: Schedule) -> Result<(), BoardFault> {
        self.latched = [0; 2];
        self.unread = true;
        self.latched_sample = false;
        self.counters.calibration_frames += 1;
        self.int_status |= INT_INPUT_FULL | INT_OUTPUT_EMPTY;
        s.j += 1;
        self.set_run(Some(s));
        self.update_line(cycle);
        Ok(())
    }

    fn update_line(&mut self, cycle: u64) {
        let low = self.int_status & self.int_mask & 0b011 != 0;
        if low && !self.line_low {
            self.counters.interrupts += 1;
            self.last_interrupt = Some(cycle);
            if let Some(l) = &mut self.irq_log {
                l.push((cycle, None));
            }
        }
        if !low && self.line_low {
            if let Some((_, r @ None)) = self.irq_log.as_mut().and_then(|l| l.last_mut()) {
                *r = Some(cycle);
            }
        }
        self.line_low = low;
    }

    /// Keeps the cycles of every IIOF1 assertion and release from now on (for latency
    /// checks and traces; 16 bytes an interrupt).
    pub fn enable_interrupt_log(&mut self) {
        self.irq_log.get_or_insert_with(Vec::new);
    }

    /// `(asserted, released)` cycles of each IIOF1 assertion since
    /// [`enable_interrupt_log`](Self::enable_interrupt_log); `None` = still low.
    pub fn interrupt_log(&self) -> &[(u64, Option<u64>)] {
        self.irq_log.as_deref().unwrap_or(&[])
    }

    fn stop(&mut self) {
        self.set_run(None);
        self.cm6_started = false;
    }

    fn reset(&mut self, now: u64) {
        self.stop();
        self.int_status = 0;
        self.update_line(now);
        self.int_mask = 0;
        self.int_status = 0;
        self.control = 0;
        self.route = 0;
        self.user_control = None;
        self.timer1 = 0;
        self.key = false;
        self.offset7_writes = 0;
        self.latched = [0; 2];
        self.unread = false;
        self.latched_sample = false;
        self.out = [0; 2];
        self.out_written = false;
    }

    fn try_start(&mut self, now: u64) -> Result<(), BoardFault> {
        if self.run.is_some() || !self.cm6_started || !self.key {
            return Ok(());
        }
        let Some(uc) = self.user_control else {
            return Ok(());
        };
        let d = amelia::decode(self.route, self.control, uc);
        for w in d.warnings {
            self.warnings.warn(now, w);
        }
        let fs = d.rate.hz();
        let reuse = matches!(&self.inputs, Some((r, _)) if *r == d.rate);
        if !reuse {
            if let Some((old, inp)) = self.inputs.take() {
                self.warnings.warn(
                    now,
                    format!(
                        "DM restarted at {fs} Hz after running at {} Hz: the analog input \
                         starts again at t = 0 and an ADC recording is started again \
                         (overwriting the earlier one)",
                        old.hz()
                    ),
                );
                if let Err(e) = inp.finish() {
                    return Err(self.device_fault(now, format!("ADC recording: {e}")));
                }
            }
            match (self.factory)(fs) {
                Ok(inp) => self.inputs = Some((d.rate, inp)),
                Err(e) => return Err(self.device_fault(now, format!("Crystal DM input: {e}"))),
            }
            self.k_next = 0;
        }
        let mut sched = Schedule {
            first: now + self.cfg.lag_cycles,
            rate: d.rate,
            j: 0,
            k0: self.k_next,
        };
        sched.j = -self.calibration_frame_count(&sched);
        self.set_run(Some(sched));
        self.counters.starts += 1;
        Ok(())
    }

    fn device_fault(&mut self, cycle: u64, message: String) -> BoardFault {
        let f = BoardFault::Device { cycle, message };
        self.fault = Some(f.clone());
        f
    }

    /// The DM inputs' in-memory capture (`BenchConfig::capture`), taken; `None` when the
    /// bench asked for none or the DM never started.
    pub fn take_capture(&mut self) -> Option<crate::bench::Capture> {
        self.inputs.as_mut().and_then(|(_, i)| i.take_capture())
    }

    /// Ends the run: puts the ADC recording in place.
    pub fn finish(&mut self) -> Result<(), BenchError> {
        match self.inputs.take() {
            Some((_, inp)) => inp.finish(),
            None => Ok(()),
        }
    }

    /// The DAC log as `sample,cycle,ch0,ch1` CSV text.
    pub fn dac_csv(&self) -> String {
        let mut s = String::from("sample,cycle,ch0,ch1\n");
        for d in self.dac_log() {
            s.push_str(&format!(
                "{},{},{},{}\n",
                d.k, d.cycle, d.codes[0], d.codes[1]
            ));
        }
        s
    }
}
