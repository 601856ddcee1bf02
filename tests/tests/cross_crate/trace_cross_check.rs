//! The ISR measurements checked against each other on the seed kernels running on the lab
//! board (0.1 s emulated, ADC delay 2 ms: > 300 samples, ≥ 18 decimated ones):
//!
//! 1. the budget report's invocations (from `IrqTaken`/`Reti` events) against ISR cycles
//!    counted from the instruction events alone (`IsrCounter`: entry PC, RETI words);
//! 2. the chip's own per-vector statistics (no trace: the ISR-entry/RETI observer every
//!    run has) against the report;
//! 3. a traced run against an untraced one: same cycles, same memory, same statistics
//!    (tracing observes, it does not change the run).

use c40_emulator::chip::{ChipTrace, IsrStats};
use c40_isr_kernel::cc::{self, BuildOptions};
use c40_loader::coff::Coff;
use c40_loader::lab_target::LabTarget;
use c40_loader::netapi::NetApi;
use c40_peripherals::bench::BenchConfig;
use c40_peripherals::lab_board::LabConfig;
use c40_traces::budget::{cross_check, IsrCounter};
use c40_traces::{BudgetCollector, BudgetConfig, PathRule, Shared, Tracer};

const KERNELS: [(&str, &str, &str); 3] = [
    ("C40SDOF", include_str!("../../../isr-kernel/kernels/C40SDOF.C"), include_str!("../../../isr-kernel/cmd/C40SDOF.CMD")),
    ("C40DDOF", include_str!("../../../isr-kernel/kernels/C40DDOF.C"), include_str!("../../../isr-kernel/cmd/C40DDOF.CMD")),
    ("C40DDOFF", include_str!("../../../isr-kernel/kernels/C40DDOFF.C"), include_str!("../../../isr-kernel/cmd/C40DDOFF.CMD")),
];

/// 0.1 s of H1 cycles after the load.
const RUN: u64 = 2_500_000;

fn build(stem: &str, src: &str, cmd: &str) -> Coff {
    cc::build(src, &format!("{stem}.C"), cmd, &format!("{stem}.CMD"), &BuildOptions::default()).unwrap().coff
}

fn isr_address(coff: &Coff) -> u32 {
    coff.symbols.iter().find(|s| s.name == "_c_int04").unwrap().value
}

#[derive(Debug, PartialEq)]
struct Run {
    cycles: u64,
    stats: IsrStats,
    /// FNV-1a of ERAM0 as linked (the kernels' globals and arrays) and of on-chip RAM.
    memory: u64,
    /// The CPU at the end: registers, exponents, PC, instructions executed.
    cpu: ([u32; 32], [i8; 32], u32, u64),
}

fn run(coff: &Coff, trace: Option<ChipTrace>, fast_forward: bool) -> (Run, LabTarget) {
    run_sliced(coff, trace, fast_forward, None)
}

/// [`run`] with every run slice of the chip at most `cap` cycles long (`Some(1)`: one
/// step per slice).
fn run_sliced(coff: &Coff, trace: Option<ChipTrace>, fast_forward: bool, cap: Option<u64>) -> (Run, LabTarget) {
    run_with(coff, trace, fast_forward, cap, true)
}

/// [`run_sliced`] with the timing model's path replay on or off.
fn run_with(coff: &Coff, trace: Option<ChipTrace>, fast_forward: bool, cap: Option<u64>, replay: bool) -> (Run, LabTarget) {
    let mut cfg = LabConfig::default();
    cfg.dm = cfg.dm.with_lag_seconds(0.002).unwrap();
    let mut target = LabTarget::new(cfg, BenchConfig::default());
    target.set_fast_forward(fast_forward);
    target.chip_mut().set_slice_cap(cap);
    target.chip_mut().cpu.set_loop_replay(replay);

    if let Some(t) = trace {
        target.chip_mut().attach_trace(t);
    }
    let mut api = NetApi::with_seed_config(target);
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    api.load_and_run_coff_lia(&h, coff).unwrap();
    let mut target = api.into_target();
    let chip = target.chip_mut();
    let end = chip.cycles() + RUN;
    assert_eq!(chip.run_until(end), c40_emulator::chip::Stop::Limit);
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for a in (0x0030_0000..0x0031_0000u32).chain(0x002F_F800..0x0030_0000) {
        h = (h ^ chip.peek(a).unwrap_or(0) as u64).wrapping_mul(0x100_0000_01b3);
    }
    let cpu = (chip.cpu.r, chip.cpu.exp, chip.cpu.pc, chip.cpu.instructions);
    let r = Run { cycles: chip.cycles(), stats: *chip.isr_stats(4), memory: h, cpu };
    (r, target)
}

#[test]
fn report_instruction_count_and_chip_statistics_agree() {
    for (stem, src, cmd) in KERNELS {
        let coff = build(stem, src, cmd);
        let entry = isr_address(&coff);
        let cfg = BudgetConfig { keep_invocations: true, ..BudgetConfig::default() };
        let budget = Shared::new(BudgetCollector::new(cfg, PathRule::None));
        let counter = Shared::new(IsrCounter::new(&[entry]));
        let tracer = Tracer::new().with(budget.clone()).with(counter.clone());
        let mut t = ChipTrace::new(tracer);
        t.keep_fast_forward = true;
        let (traced, mut target) = run(&coff, Some(t), true);
        let mut t = target.chip_mut().detach_trace().unwrap();
        t.tracer.finish().unwrap();
        drop(t);

        let budget = std::rc::Rc::try_unwrap(budget.0).ok().unwrap().into_inner();
        let counts = std::rc::Rc::try_unwrap(counter.0).ok().unwrap().into_inner().finish_counts();
        let inv = budget.invocations();
        // One invocation per frame the CPU read: the calibration delay's zero frames, then
        // the samples (the DM's own counters); the last one may still be running at the end.
        let dm = target.report().dm.unwrap();
        let read = dm.calibration_frames + dm.read;
        assert!(dm.read > 300 && dm.calibration_frames == 7, "{stem}: {dm:?}");
        assert!(inv.len() as u64 == read || inv.len() as u64 + 1 == read, "{stem}: {} invocations, {read} read", inv.len());
        if let Err(e) = cross_check(inv, &counts) {
            panic!("{stem}: {}", e.join("\n"));
        }
        // Every invocation starts at c_int04 and the counter saw the same service cycles.
        for (i, c) in inv.iter().zip(&counts) {
            assert_eq!(i.service(), c.span(), "{stem}");
        }

        // The chip's statistics (the cheap observer) against the report.
        let r = budget.report(None);
        let s = traced.stats;
        assert_eq!(s.service.n, r.service.count, "{stem}");
        assert_eq!((s.service.min, s.service.max), (r.service.min, r.service.max), "{stem}");
        assert_eq!((s.latency.min, s.latency.max), (r.latency.min, r.latency.max), "{stem}");
        assert!((s.service.mean() - r.service.mean).abs() < 1e-9, "{stem}");
        let sum: u64 = inv.iter().map(|i| i.service()).sum();
        assert_eq!(s.service.sum, sum, "{stem}");

        // The same run without a trace: nothing changes (fast-forward off: see
        // `fast_forward_off_gives_the_same_run`).
        let (plain, _) = run(&coff, None, true);
        assert_eq!(plain.cycles, traced.cycles, "{stem}");
        assert_eq!(plain.memory, traced.memory, "{stem}");
        assert_eq!(plain.stats, traced.stats, "{stem}");
    }
}

/// Fast-forward off and on: the same cycles, memory and ISR statistics for a whole
/// one-slice run of each kernel (the chip's idle skipping is exact).
#[test]
fn fast_forward_off_gives_the_same_run() {
    for (stem, src, cmd) in KERNELS {
        let coff = build(stem, src, cmd);
        let (on, _) = run(&coff, None, true);
        let (off, _) = run(&coff, None, false);
        assert!(on.stats.service.n > 300, "{stem}: {} ISRs", on.stats.service.n);
        assert_eq!(off.memory, on.memory, "{stem} memory");
        assert_eq!(off.stats, on.stats, "{stem}");
        assert_eq!(off.cycles, on.cycles, "{stem}");
    }
}


/// Long run slices (the chip's default: the CPU runs up to the next event) against one
/// step per slice: the same cycles, registers, memory, ISR statistics, DM counters and
/// comm-port words for each kernel, with fast-forward on and off; and, with a trace
/// attached, the same events in the same order. Stopping the CPU between any two steps
/// never changes a run (`cpu::hooks`).
#[test]
fn slicing_never_changes_a_run() {
    use c40_traces::VecSink;
    for (stem, src, cmd) in KERNELS {
        let coff = build(stem, src, cmd);
        for ff in [true, false] {
            let (long, lt) = run_sliced(&coff, None, ff, None);
            let (short, st) = run_sliced(&coff, None, ff, Some(1));
            assert!(long.stats.service.n > 300, "{stem}");
            assert_eq!(long, short, "{stem}, fast-forward {ff}");
            assert_eq!(lt.report().dm, st.report().dm, "{stem}");
            // comm port 1 (the LIA's): FIFO contents, token and activity
            let port = |t: &LabTarget| format!("{:?}", t.chip().sys.port(1));
            assert_eq!(port(&lt), port(&st), "{stem}");
        }
        let traced = |cap| {
            let sink = Shared::new(VecSink::default());
            let mut t = ChipTrace::new(Tracer::new().with(sink.clone()));
            t.keep_fast_forward = true;
            t.dsplink = Some(0xB000_0000..0xB000_0400);
            let (r, mut target) = run_sliced(&coff, Some(t), true, cap);
            drop(target.chip_mut().detach_trace());
            let events = std::mem::take(&mut sink.0.borrow_mut().0);
            (r, events)
        };
        let (a, ea) = traced(None);
        let (b, eb) = traced(Some(1));
        assert_eq!(a, b, "{stem} traced");
        assert!(ea.len() > 10_000, "{stem}: {} events", ea.len());
        assert!(ea == eb, "{stem}: the event streams differ (first at {:?})", ea.iter().zip(&eb).position(|(x, y)| x != y));
    }
}

/// The timing model's path replay (`cpu/trace.rs`: the ISR code's chains of memo hits
/// recorded once and replayed on every interrupt, across the chip's slice ends) is
/// exact: each kernel with it off, in long slices and in one step per slice, gives the
/// same cycles, registers, memory and ISR statistics; and with it on, replays go on
/// across slice ends (the kernels' ISR code runs in several slices per interrupt).
#[test]
fn path_replay_never_changes_a_run() {
    for (stem, src, cmd) in KERNELS {
        let coff = build(stem, src, cmd);
        let (on, t) = run_with(&coff, None, true, None, true);
        let cpu = &t.chip().cpu;
        assert!(cpu.loop_replays() > 300 && cpu.replays_resumed() > 300, "{stem}: {} replays, {} resumed", cpu.loop_replays(), cpu.replays_resumed());
        let (off, _) = run_with(&coff, None, true, None, false);
        assert_eq!(on, off, "{stem}: replay off");
        let (off_short, _) = run_with(&coff, None, true, Some(1), false);
        assert_eq!(on, off_short, "{stem}: replay off, one step per slice");
    }
}

/// The board's own events in a trace: one `DmSample` per conversion the Crystal DM made
/// (consecutive sample numbers, the counter the board keeps), a `DmLost` per overwritten
/// sample, and each traced sample's codes are what the ISR read at 0xB0000300/0xB0000304
/// (the DSPLINK events of the same trace, codes in the upper half word).
#[test]
fn dm_samples_in_the_trace_match_the_board_and_the_isr_reads() {
    use c40_traces::{Dir, Event, VecSink};
    let (stem, src, cmd) = KERNELS[0];
    let coff = build(stem, src, cmd);
    let sink = Shared::new(VecSink::default());
    let mut t = ChipTrace::new(Tracer::new().with(sink.clone()));
    t.keep_fast_forward = true;
    t.dsplink = Some(0xB000_0000..0xB000_0400);
    let (_, mut target) = run(&coff, Some(t), true);
    drop(target.chip_mut().detach_trace());
    let dm = target.report().dm.unwrap();
    let events = std::mem::take(&mut sink.0.borrow_mut().0);
    let samples: Vec<_> = events.iter().filter_map(|e| if let Event::DmSample(s) = e { Some(*s) } else { None }).collect();
    let lost = events.iter().filter(|e| matches!(e, Event::DmLost(_))).count() as u64;
    assert!(samples.len() > 300);
    assert_eq!(samples.len() as u64, dm.produced, "one event per conversion");
    assert_eq!(lost, dm.lost);
    for w in samples.windows(2) {
        assert_eq!(w[1].k, w[0].k + 1);
        assert!(w[1].cycle > w[0].cycle);
    }
    // The ISR's channel reads (ch0 at +0x300, ch1 at +0x304) return the latest sample.
    let mut latest = None;
    let mut checked = 0;
    let mut calibration_reads = 0u64;
    let mut ordered: Vec<&Event> = events.iter().collect();
    ordered.sort_by_key(|e| e.cycle());
    for e in ordered {
        match e {
            Event::DmSample(s) => latest = Some(s.codes),
            Event::Dsplink(d) if d.dir == Dir::Read && (d.addr == 0xB000_0300 || d.addr == 0xB000_0304) => {
                // Before the first conversion: a calibration frame (0 codes, no event).
                let codes = latest.unwrap_or([0, 0]);
                if latest.is_none() {
                    calibration_reads += 1;
                }
                let ch = if d.addr == 0xB000_0300 { 0 } else { 1 };
                assert_eq!((d.value >> 16) as u16 as i16, codes[ch], "read at cycle {}", d.cycle);
                checked += 1;
            }
            _ => {}
        }
    }
    assert!(checked as u64 >= 2 * dm.read - 2, "{checked} reads checked, {} samples read", dm.read);
    assert_eq!(calibration_reads, 2 * dm.calibration_frames, "both channels of every zero frame");
}

