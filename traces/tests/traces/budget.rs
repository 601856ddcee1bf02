//! The budget report on a synthetic stream whose numbers are worked out by hand.
//!
//! Five IIOF1 invocations, period 6250 cycles. ISR `c_int04` = [0x100, 0x200): an entry
//! instruction at 0x100 (4 cycles), loops in 0x101..0x140, identification code in
//! 0x180..0x1A0 (5-cycle instructions, 4 of them a rule-7 stall), RETIU at 0x1FF (4).
//! DIV_F40 = [0x300, 0x340), _sqrt = [0x400, 0x440), main = [0x40, 0x80).
//!
//! | # | asserted | latency | service | response | path           |
//! |---|----------|---------|---------|----------|----------------|
//! | 0 |     1000 |      10 |    2000 |     2010 | filter only    |
//! | 1 |     7250 |      12 |    2500 |     2512 | identification |
//! | 2 |    13500 |      10 |    2000 |     2010 | filter only    |
//! | 3 |    19750 |      14 |    6300 |     6314 | identification (overrun; DIV_F40, _sqrt) |
//! | 4 |    26000 |      70 |    2000 |     2070 | filter only (asserted while #3 ran) |

use c40_traces::budget::*;
use c40_traces::*;

const ENTRY: u32 = 0x100;

struct Gen {
    v: Vec<Event>,
    c: u64,
}

impl Gen {
    fn ins(&mut self, pc: u32, word: u32, cycles: u32, stall: u32, rule: u16) {
        let cause = if stall > 0 {
            StallCause::Register
        } else {
            StallCause::None
        };
        self.v.push(Event::Instr(Instr {
            cycle: self.c,
            pc,
            word,
            cycles,
            stall,
            cause,
            rule,
            ..Default::default()
        }));
        self.c += cycles as u64;
    }
    /// `count` instructions cycling through [start, start+len), `cyc` cycles each.
    fn seg(&mut self, start: u32, len: u32, count: u32, cyc: u32, stall: u32, rule: u16) {
        for i in 0..count {
            self.ins(start + i % len, 0x0800_0000, cyc, stall, rule);
        }
    }
    fn isr(&mut self, asserted: u64, latency: u64, body: impl FnOnce(&mut Gen)) {
        self.v.push(Event::DmSample(DmSample {
            cycle: asserted,
            k: 0,
            codes: [0, 0],
            late: false,
        }));
        self.v.push(Event::Pin(PinChange {
            cycle: asserted,
            pin: Pin::Iiof1,
            high: false,
        }));
        let first = asserted + latency;
        self.v.push(Event::IrqTaken(IrqTaken {
            cycle: first - 4,
            vector: 4,
            asserted,
            return_pc: 0x41,
            isr_pc: ENTRY,
        }));
        self.c = first;
        self.ins(ENTRY, 0x0F20_0000, 4, 0, NO_RULE);
        body(self);
        self.ins(0x1FF, 0x7800_0000, 4, 0, NO_RULE); // RETIU
        self.v.push(Event::Reti(Reti {
            cycle: self.c,
            pc: 0x1FF,
            return_pc: 0x41,
        }));
    }
    fn main_loop(&mut self, from: u64, n: u32) {
        self.c = from;
        self.seg(0x40, 0x40, n, 1, 0, NO_RULE);
    }
}

fn filter(g: &mut Gen) {
    g.seg(0x101, 0x3F, 996, 2, 0, NO_RULE);
}

fn ident(g: &mut Gen) {
    g.seg(0x101, 0x3F, 496, 2, 0, NO_RULE);
    g.seg(0x180, 0x20, 300, 5, 4, 7);
}

fn stream() -> Vec<Event> {
    let mut g = Gen {
        v: Vec::new(),
        c: 0,
    };
    g.main_loop(0, 100);
    g.ins(0x45, 0x0800_0000, 3, 2, 3); // one rule-3 stall outside any ISR
    g.isr(1000, 10, filter);
    g.main_loop(3010, 500);
    g.isr(7250, 12, ident);
    g.main_loop(9762, 10);
    g.isr(13500, 10, filter);
    g.isr(19750, 14, |g| {
        ident(g);
        g.seg(0x300, 0x40, 1000, 2, 0, NO_RULE); // DIV_F40: 2000
        g.seg(0x400, 0x40, 400, 2, 0, NO_RULE); // _sqrt: 800
        g.seg(0x140, 0x40, 500, 2, 0, NO_RULE); // more c_int04: 1000
    });
    assert_eq!(g.c, 19764 + 6300);
    // Sample 4 is overwritten at 26000 while that invocation still runs (a board event
    // reaches the trace after the CPU events of its slice).
    g.v.push(Event::DmLost(DmLost { cycle: 26000, k: 4 }));
    g.isr(26000, 70, filter);
    g.main_loop(28070, 10);
    // One lost while no ISR runs (main had interrupts disabled): not an overrun.
    g.v.push(Event::DmLost(DmLost { cycle: 28075, k: 5 }));
    g.v
}

fn config() -> BudgetConfig {
    BudgetConfig {
        period_cycles: 6250,
        vectors: vec![4],
        bin_cycles: Some(1000),
        functions: vec![
            ("c_int04".into(), 0x100, 0x200),
            ("DIV_F40".into(), 0x300, 0x340),
            ("_sqrt".into(), 0x400, 0x440),
            ("_main".into(), 0x40, 0x80),
        ],
        lines: vec![
            (0x180, "C40SDOF.C".into(), 120),
            (0x100, "C40SDOF.C".into(), 100),
            (0x1FF, "C40SDOF.C".into(), 130),
            (0x300, "div.asm".into(), 1),
        ],
        named: vec!["DIV_F40".into(), "_sqrt".into(), "MOD_I40".into()],
        rules: vec![
            RuleInfo {
                id: 7,
                name: "AR write then use (T5)".into(),
                confirmed: false,
            },
            RuleInfo {
                id: 3,
                name: "memory conflict".into(),
                confirmed: true,
            },
        ],
        keep_invocations: true,
        ..Default::default()
    }
}

fn collect(cfg: BudgetConfig) -> BudgetCollector {
    let mut b = BudgetCollector::new(cfg, PathRule::executed_in(0x180..0x1A0));
    let mut t = Tracer::new();
    t.add(&mut b);
    for e in &stream() {
        t.emit(e);
    }
    t.finish().unwrap();
    drop(t);
    b
}

fn stats(count: u64, min: u64, mean: f64, p50: u64, p99: u64, max: u64) -> Stats {
    Stats {
        count,
        min,
        mean,
        p50,
        p99,
        max,
    }
}

#[test]
fn numbers_by_hand() {
    let b = collect(config());
    let r = b.report(None);
    assert_eq!(r.invocations, 5);
    assert_eq!(r.unfinished, 0);
    // latencies 10 12 10 14 70 -> sorted 10 10 12 14 70
    assert_eq!(r.latency, stats(5, 10, 23.2, 12, 70, 70));
    // services 2000 2500 2000 6300 2000 -> sorted 2000 2000 2000 2500 6300
    assert_eq!(r.service, stats(5, 2000, 2960.0, 2000, 6300, 6300));
    // responses 2010 2512 2010 6314 2070 -> sorted 2010 2010 2070 2512 6314
    assert_eq!(r.response, stats(5, 2010, 2983.2, 2070, 6314, 6314));
    assert_eq!(r.overruns, 1);
    assert_eq!(r.headroom_cycles, -64);
    assert!((r.headroom_pct - -1.024).abs() < 1e-9);
    assert!((r.mean_load_pct - 100.0 * 2983.2 / 6250.0).abs() < 1e-9);

    // histogram of service, 1000-cycle bins from the bin of 2000 to the bin of 6300
    assert_eq!(r.service_histogram.bin_cycles, 1000);
    let bins: Vec<(u64, u64, u64)> = r
        .service_histogram
        .bins
        .iter()
        .map(|b| (b.lo, b.hi, b.count))
        .collect();
    assert_eq!(
        bins,
        vec![
            (2000, 3000, 4),
            (3000, 4000, 0),
            (4000, 5000, 0),
            (5000, 6000, 0),
            (6000, 7000, 1)
        ]
    );
    let lat: Vec<(u64, u64)> = r
        .latency_histogram
        .bins
        .iter()
        .map(|b| (b.lo, b.count))
        .collect();
    assert_eq!(lat, vec![(0, 5)]);

    // paths
    let id = &r.paths[0];
    assert_eq!(id.name, "identification");
    assert_eq!(id.invocations, 2);
    assert_eq!(id.service, stats(2, 2500, 4400.0, 2500, 6300, 6300));
    assert_eq!(id.latency, stats(2, 12, 13.0, 12, 14, 14));
    assert_eq!(id.overruns, 1);
    let fo = &r.paths[1];
    assert_eq!(fo.name, "filter only");
    assert_eq!(fo.invocations, 3);
    assert_eq!(fo.service, stats(3, 2000, 2000.0, 2000, 2000, 2000));
    assert_eq!(fo.latency, stats(3, 10, 30.0, 10, 70, 70));
    assert_eq!(fo.response, stats(3, 2010, 2030.0, 2010, 2070, 2070));
    assert_eq!(fo.overruns, 0);

    // samples from events
    assert_eq!(
        (
            r.samples.converted,
            r.samples.late,
            r.samples.lost,
            r.samples.source
        ),
        (5, 0, 2, "events")
    );
    assert_eq!((r.samples.lost_in_isr(), r.samples.lost_isr_idle), (1, 1));

    // the worst invocation and its function shares
    let w = r.worst.as_ref().unwrap();
    assert_eq!((w.n, w.asserted, w.first, w.reti), (3, 19750, 19764, 26064));
    assert_eq!((w.latency, w.service, w.response), (14, 6300, 6314));
    assert_eq!(w.path, "identification");
    let f: Vec<(&str, u64)> = w
        .functions
        .iter()
        .map(|s| (s.name.as_str(), s.cycles))
        .collect();
    assert_eq!(
        f,
        vec![("c_int04", 3500), ("DIV_F40", 2000), ("_sqrt", 800)]
    );
    let sum: f64 = w.functions.iter().map(|s| s.share).sum();
    assert!((sum - 1.0).abs() < 1e-12);
    assert_eq!(w.named.len(), 3);
    assert!((w.named[0].share - 2000.0 / 6300.0).abs() < 1e-12 && w.named[0].known);
    assert!((w.named[1].share - 800.0 / 6300.0).abs() < 1e-12 && w.named[1].known);
    assert!(!w.named[2].known && w.named[2].cycles == 0);

    // whole-run function profile
    assert_hand_function_profile(&r);

    // source lines: 100 = [0x100,0x180), 120 = [0x180,0x1FF), 130 = [0x1FF,0x200), div.asm:1
    let lp: Vec<(&str, u32, u64)> = r
        .lines
        .iter()
        .map(|l| (l.file.as_str(), l.line, l.cycles))
        .collect();
    assert_eq!(
        lp,
        vec![
            ("C40SDOF.C", 100, 3 * 1996 + 996 + 1996),
            ("C40SDOF.C", 120, 3000),
            ("C40SDOF.C", 130, 20),
            ("div.asm", 1, 2000),
        ]
    );

    // pipeline rules
    let rr: Vec<(u16, &str, bool, u64, u64, u64, u64)> = r
        .rules
        .iter()
        .map(|x| {
            (
                x.id,
                x.name.as_str(),
                x.confirmed,
                x.hits,
                x.cycles,
                x.isr_hits,
                x.isr_cycles,
            )
        })
        .collect();
    assert_eq!(
        rr,
        vec![
            (3, "memory conflict", true, 1, 2, 0, 0),
            (7, "AR write then use (T5)", false, 600, 2400, 600, 2400)
        ]
    );

    // verdict
    assert!(r.fail_over_budget());
    let reasons = r.over_budget_reasons();
    assert_eq!(reasons.len(), 3, "{reasons:?}"); // overrun, negative headroom, lost sample
    assert_eq!(reasons[2], "1 samples lost while an ISR ran");
    assert!(r.idle_loss_note().unwrap().starts_with("1 samples lost and 0 late while no ISR was running"));
}

#[test]
fn board_counters_and_a_passing_budget() {
    let cfg = BudgetConfig {
        period_cycles: 10_000,
        ..config()
    };
    let r = collect(cfg).report(Some(BoardCounters {
        samples: 5,
        late: 0,
        lost: 0,
    }));
    assert_eq!(r.samples.source, "board");
    assert_eq!(r.overruns, 0);
    assert_eq!(r.headroom_cycles, 10_000 - 6314);
    assert!(!r.fail_over_budget(), "{:?}", r.over_budget_reasons());
    let r = collect(BudgetConfig {
        period_cycles: 10_000,
        ..config()
    })
    .report(Some(BoardCounters {
        samples: 5,
        late: 2,
        lost: 0,
    }));
    // The board's late samples with no events saying when: counted as during an ISR.
    assert_eq!(r.over_budget_reasons(), vec!["2 samples late while an ISR ran".to_string()]);
}

#[test]
fn vector_filter_and_value_changed_path() {
    // Measuring another vector: nothing counted.
    let r = collect(BudgetConfig {
        vectors: vec![2],
        ..config()
    })
    .report(None);
    assert_eq!(r.invocations, 0);
    assert!(r.worst.is_none());

    // "a symbol's value changed": the ISR writes a counter; only some writes change it.
    let mut evs = Vec::new();
    let mut c = 0;
    for (n, v) in [5u32, 5, 6, 6, 7].iter().enumerate() {
        evs.push(Event::IrqTaken(IrqTaken {
            cycle: c,
            vector: 4,
            asserted: c,
            isr_pc: ENTRY,
            return_pc: 0,
        }));
        evs.push(Event::Instr(Instr {
            cycle: c + 1,
            pc: ENTRY,
            cycles: 1,
            ..Default::default()
        }));
        evs.push(Event::Bus(BusAccess {
            cycle: c + 1,
            addr: 0x809F00,
            value: *v,
            dir: Dir::Write,
            ..Default::default()
        }));
        evs.push(Event::Reti(Reti {
            cycle: c + 10 + n as u64,
            pc: 0x1FF,
            return_pc: 0,
        }));
        c += 100;
    }
    let mut b = BudgetCollector::new(config(), PathRule::value_changed_in(0x809F00..0x809F01));
    for e in &evs {
        b.event(e);
    }
    let r = b.report(None);
    // changes: 5 (first write), 6, 7 -> invocations 0, 2, 4
    assert_eq!(r.paths[0].invocations, 3);
    assert_eq!(r.paths[0].service.min, 9);
    assert_eq!(r.paths[0].service.max, 13);
    assert_eq!(r.paths[1].invocations, 2);
    let paths: Vec<bool> = b.invocations().iter().map(|i| i.path0).collect();
    assert_eq!(paths, vec![true, false, true, false, true]);

    // A custom predicate.
    let mut b = BudgetCollector::new(
        config(),
        PathRule::Custom(Box::new(|e| matches!(e, Event::Bus(x) if x.value == 6))),
    );
    for e in &evs {
        b.event(e);
    }
    assert_eq!(b.report(None).paths[0].invocations, 2);
}

#[test]
fn cross_check_against_the_instruction_trace() {
    let evs = stream();
    let b = collect(config());
    let counts = isr_cycles_from_instructions(&evs, &[ENTRY]);
    assert_eq!(counts.len(), 5);
    let sums: Vec<u64> = counts.iter().map(|c| c.sum).collect();
    assert_eq!(sums, vec![2000, 2500, 2000, 6300, 2000]);
    cross_check(b.invocations(), &counts).unwrap();

    // An instruction the CPU forgot to report is caught.
    let mut broken = evs.clone();
    let k = broken
        .iter()
        .position(|e| matches!(e, Event::Instr(i) if i.pc == 0x300))
        .unwrap();
    broken.remove(k);
    let counts = isr_cycles_from_instructions(&broken, &[ENTRY]);
    let errs = cross_check(b.invocations(), &counts).unwrap_err();
    assert_eq!(
        errs,
        vec!["invocation #3: service 6300 cycles, instruction cycles sum to 6298".to_string()]
    );

    // A RETI stamped one cycle late is caught too.
    let mut late = evs.clone();
    for e in &mut late {
        if let Event::Reti(r) = e {
            if r.cycle == 3010 {
                r.cycle += 1;
            }
        }
    }
    let mut b2 = BudgetCollector::new(config(), PathRule::None);
    for e in &late {
        b2.event(e);
    }
    let errs = cross_check(
        b2.invocations(),
        &isr_cycles_from_instructions(&late, &[ENTRY]),
    )
    .unwrap_err();
    assert_eq!(errs.len(), 2, "{errs:?}"); // span and sum both differ from 2001
}

#[test]
fn isr_counter_conditional_delayed_and_nested() {
    let ins = |cycle: u64, pc: u32, word: u32, cycles: u32| {
        Event::Instr(Instr {
            cycle,
            pc,
            word,
            cycles,
            ..Default::default()
        })
    };
    let evs = vec![
        ins(0, 0x40, 0, 1),
        ins(1, 0x100, 0, 2),           // entry
        ins(3, 0x101, 0x7801_0000, 1), // RETILO, falls through
        ins(4, 0x102, 0, 1),
        ins(5, 0x200, 0, 1),            // nested ISR entry (second vector)
        ins(6, 0x201, 0x7800_0000, 4),  // RETIU: inner ends at 10
        ins(10, 0x103, 0x7820_0000, 1), // RETIUD + 3 slots
        ins(11, 0x104, 0, 1),
        ins(12, 0x105, 0, 1),
        ins(13, 0x106, 0, 2), // last slot: outer ends at 15
        ins(15, 0x41, 0, 1),
        ins(16, 0x100, 0, 1),           // entry again
        ins(17, 0x101, 0x7801_0000, 3), // RETILO, taken (next is not 0x102)
        ins(20, 0x42, 0, 1),
    ];
    let c = isr_cycles_from_instructions(&evs, &[0x100, 0x200]);
    assert_eq!(
        c,
        vec![
            IsrCount {
                first: 5,
                end: 10,
                sum: 5,
                instructions: 2
            },
            IsrCount {
                first: 1,
                end: 15,
                sum: 14,
                instructions: 9
            },
            IsrCount {
                first: 16,
                end: 20,
                sum: 4,
                instructions: 2
            },
        ]
    );
    assert_eq!(c[1].span(), 14);
}

#[test]
fn unfinished_and_empty() {
    let evs = stream();
    let cut = evs
        .iter()
        .position(|e| matches!(e, Event::Reti(r) if r.cycle == 26064))
        .unwrap();
    let mut b = BudgetCollector::new(config(), PathRule::None);
    for e in &evs[..cut] {
        b.event(e);
    }
    let r = b.report(None);
    assert_eq!(r.invocations, 3);
    assert_eq!(r.unfinished, 1);
    let empty = BudgetCollector::new(config(), PathRule::None).report(None);
    assert_eq!(empty.invocations, 0);
    assert_eq!(empty.service, Stats::default());
    assert!(empty.service_histogram.bins.is_empty());
    assert_eq!(empty.headroom_cycles, 6250);
    // all three outputs work on an empty report
    assert!(empty.to_text().contains("verdict: within budget"));
    assert!(empty.to_svg().starts_with("<svg"));
    serde_json::from_str::<serde_json::Value>(&empty.to_json()).unwrap();
}

#[test]
fn outputs_by_extension() {
    let r = collect(config()).report(None);
    // A directory of its own per run: parallel test processes (other worktrees, CI) must not
    // read each other's half-written files. Removed when the guard drops, pass or fail.
    let tmp = tempfile::Builder::new().prefix("c40-budget-").tempdir().unwrap();
    let dir = tmp.path();
    r.write(&dir.join("b.json")).unwrap();
    r.write(&dir.join("b.txt")).unwrap();
    r.write(&dir.join("b.svg")).unwrap();
    assert!(r.write(&dir.join("b.csv")).is_err());

    let j: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("b.json")).unwrap()).unwrap();
    assert_eq!(j["service"]["p99"], 6300);
    assert_eq!(j["overruns"], 1);
    assert_eq!(j["worst"]["named"][0]["name"], "DIV_F40");
    assert_eq!(j["period_cycles"], 6250);

    let svg = std::fs::read_to_string(dir.join("b.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(
        svg.matches("<rect").count() - 1,
        2,
        "background + two non-empty bins"
    ); // minus the background
    assert!(svg.contains("budget 6250 cycles"));

    let txt = std::fs::read_to_string(dir.join("b.txt")).unwrap();
    insta::assert_snapshot!("budget_text", txt);
}

/// A reference figure (the report's `?clk`) is set beside the run's service cycles and the
/// first path's: the identification invocations are #1 (2500) and #3 (6300), so with a
/// figure of 3683 half of them are at or below it. Facts the caller adds are printed with
/// their labels.
#[test]
fn reference_figure_and_facts() {
    let mut cfg = config();
    cfg.reference = Some(ReferenceFigure {
        what: "report §5.4.3: DB40 ?clk".into(),
        cycles: 3683,
        notes: vec!["a note".into()],
    });
    let mut r = collect(cfg).report(None);
    let c = r.reference.clone().unwrap();
    assert_eq!(c.figure.cycles, 3683);
    assert_eq!(c.service, stats(5, 2000, 2960.0, 2000, 6300, 6300));
    assert_eq!(c.path, "identification");
    assert_eq!((c.path_service.count, c.path_service.min, c.path_service.max), (2, 2500, 6300));
    assert_eq!(c.path_at_or_below, 0.5);
    r.facts.push(Fact { label: "[I]".into(), text: "LMCR layout".into() });
    let t = r.to_text();
    assert!(t.contains("report §5.4.3: DB40 ?clk: 3683 cycles"), "{t}");
    assert!(t.contains("identification min 2500 mean 4400.00 max 6300 (50.0% of them at or below 3683)"), "{t}");
    assert!(t.contains("\n  a note\n") && t.contains("\n  [I] LMCR layout\n"), "{t}");
    let j = serde_json::to_value(&r).unwrap();
    assert_eq!(j["reference"]["figure"]["cycles"], 3683);
    assert_eq!(j["facts"][0]["label"], "[I]");
    // Without a figure the report has none.
    assert!(collect(config()).report(None).reference.is_none());
}

/// The budget collector reads no `Instr::regs`, so a tracer feeding only it (shared, as the
/// chip's is) tells the emitter to leave them out; any sink that may read them turns them
/// back on.
#[test]
fn a_budget_alone_needs_no_registers() {
    let shared = Shared::new(BudgetCollector::new(config(), PathRule::None));
    assert!(!Tracer::new().with(shared.clone()).wants_registers());
    assert!(Tracer::new().with(shared).with(CountSink::default()).wants_registers());
    assert!(!Tracer::new().wants_registers());
}

/// The same stream with its instructions handed over in runs (`Tracer::emit_instrs`, as
/// the chip's logged run does, through a `Shared` collector): runs of at most 7, so some
/// end inside an invocation and some inside the identification code.
#[test]
fn numbers_by_hand_from_instruction_runs() {
    let b = Shared::new(BudgetCollector::new(config(), PathRule::executed_in(0x180..0x1A0)));
    let mut t = Tracer::new();
    t.add(b.clone());
    let mut run: Vec<Instr> = Vec::new();
    let events = stream();
    for e in &events {
        if let Event::Instr(i) = e {
            run.push(*i);
            if run.len() < 7 {
                continue;
            }
        }
        t.emit_instrs(&run);
        run.clear();
        if !matches!(e, Event::Instr(_)) {
            t.emit(e);
        }
    }
    t.emit_instrs(&run);
    assert_eq!(t.events(), events.len() as u64);
    t.finish().unwrap();
    drop(t);
    let r = b.0.borrow().report(None);
    assert_eq!(r.invocations, 5);
    assert_eq!(r.service, stats(5, 2000, 2960.0, 2000, 6300, 6300));
    assert_eq!(r.response, stats(5, 2010, 2983.2, 2070, 6314, 6314));
    assert_eq!((r.paths[0].invocations, r.paths[1].invocations), (2, 3));
    assert_eq!(r.paths[0].service, stats(2, 2500, 4400.0, 2500, 6300, 6300));
    let w = r.worst.as_ref().unwrap();
    assert_eq!((w.n, w.asserted, w.first, w.reti), (3, 19750, 19764, 26064));
    assert_eq!(w.path, "identification");
    let f: Vec<(&str, u64)> = w.functions.iter().map(|s| (s.name.as_str(), s.cycles)).collect();
    assert_eq!(f, vec![("c_int04", 3500), ("DIV_F40", 2000), ("_sqrt", 800)]);
    assert_hand_function_profile(&r);
}

/// The hand-worked stream's whole-run function profile and instruction cycles.
fn assert_hand_function_profile(r: &BudgetReport) {
    let fp: Vec<(&str, u64, u64)> = r.functions.iter().map(|f| (f.name.as_str(), f.cycles, f.isr_cycles)).collect();
    assert_eq!(
        fp,
        vec![
            ("_main", 100 + 3 + 500 + 10 + 10, 0),
            ("c_int04", 3 * 2000 + 2500 + 3500, 12000),
            ("DIV_F40", 2000, 2000),
            ("_sqrt", 800, 800),
        ]
    );
    assert_eq!(r.instruction_cycles, 623 + 12000 + 2800);
    assert_eq!(r.isr_instruction_cycles, 14800);
}
