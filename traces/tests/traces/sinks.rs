//! Each sink on the synthetic stream of `common`.

use crate::common;

use c40_traces::*;
use std::collections::{BTreeMap, HashMap};

fn run(sink: &mut dyn Sink, evs: &[Event]) {
    for e in evs {
        sink.event(e);
    }
    sink.finish().unwrap();
}

#[test]
fn text_snapshot() {
    let mut out = Vec::new();
    run(
        &mut TextSink::new(&mut out).with_disasm(common::disasm),
        &common::stream(),
    );
    insta::assert_snapshot!("text", String::from_utf8(out).unwrap());
}

#[test]
fn text_without_disassembler() {
    let mut out = Vec::new();
    run(&mut TextSink::new(&mut out), &common::stream()[..2]);
    assert_eq!(
        String::from_utf8(out).unwrap(),
        "# c40emu trace: cycle (H1) pc word instruction, registers changed, stalls\n\
         \x20        100 00300040 0870002f\n\
         \x20        101 00300041 0834f862 SP=002ff900 ; +2 register rule 5\n"
    );
}

#[test]
fn jsonl_snapshot_and_roundtrip() {
    let mut out = Vec::new();
    let evs = common::stream();
    run(&mut JsonlSink::new(&mut out), &evs);
    let s = String::from_utf8(out).unwrap();
    insta::assert_snapshot!("jsonl", s);
    let back: Vec<Event> = s
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(back, evs);
}

/// A small VCD checker: header sections, unique var ids, every value change names a
/// declared id with a legal value, timestamps strictly increasing.
struct Vcd {
    /// name -> id
    vars: HashMap<String, String>,
    widths: HashMap<String, u32>,
    timescale: String,
    /// id -> [(time, value)]
    changes: HashMap<String, Vec<(u64, u64)>>,
    times: Vec<u64>,
}

fn parse_vcd(s: &str) -> Vcd {
    let (head, body) = s
        .split_once("$enddefinitions $end")
        .expect("no $enddefinitions");
    let mut vars = HashMap::new();
    let mut widths = HashMap::new();
    let mut ids = std::collections::HashSet::new();
    let mut timescale = String::new();
    let mut scope: Vec<String> = Vec::new();
    let toks: Vec<&str> = head.split_whitespace().collect();
    let mut i = 0;
    while i < toks.len() {
        match toks[i] {
            "$timescale" => {
                let mut t = String::new();
                i += 1;
                while toks[i] != "$end" {
                    t.push_str(toks[i]);
                    i += 1;
                }
                timescale = t;
            }
            "$scope" => {
                assert_eq!(toks[i + 1], "module");
                scope.push(toks[i + 2].to_string());
                assert_eq!(toks[i + 3], "$end");
                i += 3;
            }
            "$upscope" => {
                scope.pop().expect("unbalanced $upscope");
                i += 1;
            }
            "$var" => {
                let kind = toks[i + 1];
                assert!(kind == "wire" || kind == "reg", "{kind}");
                let w: u32 = toks[i + 2].parse().unwrap();
                let id = toks[i + 3].to_string();
                assert!(id.bytes().all(|b| (33..=126).contains(&b)), "bad id {id:?}");
                assert!(ids.insert(id.clone()), "duplicate id {id}");
                let name = format!("{}.{}", scope.join("."), toks[i + 4]);
                let mut j = i + 5;
                while toks[j] != "$end" {
                    j += 1;
                }
                widths.insert(id.clone(), w);
                assert!(vars.insert(name, id).is_none());
                i = j;
            }
            _ => {}
        }
        i += 1;
    }
    assert!(scope.is_empty(), "unclosed scope");
    let mut changes: HashMap<String, Vec<(u64, u64)>> = HashMap::new();
    let mut times = Vec::new();
    let mut t: Option<u64> = None;
    for line in body.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if let Some(ts) = line.strip_prefix('#') {
            let ts: u64 = ts.parse().unwrap();
            if let Some(prev) = t {
                assert!(ts > prev, "timestamps not increasing: {prev} then {ts}");
            }
            t = Some(ts);
            times.push(ts);
            continue;
        }
        if line == "$dumpvars" || line == "$end" {
            continue;
        }
        let now = t.expect("value change before the first timestamp");
        let (id, v) = if let Some(rest) = line.strip_prefix('b') {
            let (bits, id) = rest.split_once(' ').unwrap();
            assert!(bits.bytes().all(|b| b == b'0' || b == b'1'), "{line}");
            assert!(bits.len() as u32 <= widths[id], "{line} wider than its var");
            (id.to_string(), u64::from_str_radix(bits, 2).unwrap())
        } else {
            let (v, id) = line.split_at(1);
            assert!(v == "0" || v == "1", "{line}");
            assert_eq!(widths[id], 1, "{line}: scalar change of a vector");
            (id.to_string(), v.parse().unwrap())
        };
        assert!(widths.contains_key(&id), "undeclared id in {line}");
        changes.entry(id).or_default().push((now, v));
    }
    Vcd {
        vars,
        widths,
        timescale,
        changes,
        times,
    }
}

impl Vcd {
    fn of(&self, name: &str) -> &[(u64, u64)] {
        let id = &self.vars[name];
        self.changes.get(id).map(Vec::as_slice).unwrap_or(&[])
    }
}

#[test]
fn vcd_is_valid_and_shows_the_activity() {
    let mut out = Vec::new();
    let mut sink = VcdSink::new(&mut out);
    let names = sink.signal_names();
    run(&mut sink, &common::stream());
    drop(sink);
    let s = String::from_utf8(out).unwrap();
    let vcd = parse_vcd(&s);
    assert_eq!(vcd.timescale, "1ns");
    assert_eq!(vcd.vars.len(), names.len());
    assert!(vcd.widths.len() == names.len());
    assert!(s.contains("$comment 1 H1 cycle = 40 ns $end"));
    for n in &names {
        assert!(vcd.vars.contains_key(n), "{n}");
        // every signal has its initial value in $dumpvars at time 0
        assert_eq!(vcd.of(n)[0].0, 0, "{n}");
    }
    let ns = |c: u64| c * 40;
    assert_eq!(vcd.of("c40.iiof1"), &[(0, 1), (ns(104), 0), (ns(130), 1)]);
    assert_eq!(vcd.of("c40.isr"), &[(0, 0), (ns(105), 1), (ns(129), 0)]);
    assert_eq!(
        vcd.of("c40.isr_vector"),
        &[(0, 0), (ns(105), 4), (ns(129), 0)]
    );
    // STRB0: 1 + 2 wait states
    assert_eq!(vcd.of("c40.strb0"), &[(0, 0), (ns(111), 1), (ns(114), 0)]);
    assert_eq!(vcd.of("c40.strb0_addr"), &[(0, 0), (ns(111), 0xB000_0300)]);
    assert_eq!(vcd.of("c40.dma0"), &[(0, 0), (ns(131), 1), (ns(138), 0)]);
    assert_eq!(
        vcd.of("c40.dma0_word"),
        &[
            (0, 0),
            (ns(132), 1),
            (ns(133), 0),
            (ns(134), 1),
            (ns(135), 0),
            (ns(136), 1),
            (ns(137), 0)
        ]
    );
    assert_eq!(vcd.of("c40.cp1_out").len(), 7);
    assert_eq!(vcd.of("c40.cp1_data").last(), Some(&(ns(136), 0x102)));
    assert_eq!(
        vcd.of("board.dsplink"),
        &[(0, 0), (ns(111), 1), (ns(114), 0)]
    );
    assert_eq!(
        vcd.of("board.dm_lost"),
        &[(0, 0), (ns(6354), 1), (ns(6355), 0)]
    );
    assert_eq!(vcd.of("board.lia_out").len(), 7);
    assert_eq!(*vcd.times.last().unwrap(), ns(6401));
}

#[test]
fn vcd_in_cycle_units_and_clamping() {
    let mut out = Vec::new();
    let mut sink = VcdSink::new(&mut out).with_cycle_ns(1);
    let evs = [
        Event::Pin(PinChange {
            cycle: 10,
            pin: Pin::Iiof0,
            high: false,
        }),
        Event::Pin(PinChange {
            cycle: 8,
            pin: Pin::Iiof0,
            high: true,
        }), // late
        Event::Bus(BusAccess {
            cycle: 12,
            strobe: Strobe::Lstrb1,
            wait: 0,
            ..Default::default()
        }),
        Event::Bus(BusAccess {
            cycle: 12,
            strobe: Strobe::Lstrb1,
            wait: 3,
            ..Default::default()
        }),
    ];
    for e in &evs {
        sink.event(e);
    }
    assert_eq!(sink.clamped(), 1);
    sink.finish().unwrap();
    drop(sink);
    let s = String::from_utf8(out).unwrap();
    assert!(s.contains("time unit = 1 H1 cycle"));
    let vcd = parse_vcd(&s);
    // The late rise is drawn at 10, after the fall (last change at a time wins).
    assert_eq!(vcd.of("c40.iiof0"), &[(0, 1), (10, 0), (10, 1)]);
    // Two overlapping LSTRB1 pulses merge: 12..13 extended to 12..16.
    assert_eq!(vcd.of("c40.lstrb1"), &[(0, 0), (12, 1), (16, 0)]);
}

#[test]
fn perfetto_parses_and_has_the_events() {
    let mut out = Vec::new();
    run(
        &mut PerfettoSink::new(&mut out).with_vector_name(4, "c_int04"),
        &common::stream(),
    );
    let v: serde_json::Value = serde_json::from_slice(&out).expect("valid JSON");
    assert_eq!(v["displayTimeUnit"], "ns");
    let evs = v["traceEvents"].as_array().unwrap();
    let by_name = |n: &str| evs.iter().filter(|e| e["name"] == n).collect::<Vec<_>>();
    let isr = by_name("c_int04");
    assert_eq!(isr.len(), 1);
    let isr = isr[0];
    assert_eq!(isr["ph"], "X");
    assert_eq!(isr["tid"], 1);
    assert_eq!(isr["ts"].as_f64().unwrap(), 110.0 * 0.040);
    assert!((isr["dur"].as_f64().unwrap() - 19.0 * 0.040).abs() < 1e-9);
    assert_eq!(isr["args"]["latency"], 6);
    assert_eq!(isr["args"]["cycles"], 19);
    assert_eq!(isr["args"]["n"], 0);
    let lat = by_name("latency");
    assert_eq!(lat.len(), 1);
    assert_eq!(lat[0]["args"]["cycles"], 6);
    let dma = by_name("DMA 0 transfer");
    assert_eq!(dma.len(), 1);
    assert_eq!(dma[0]["tid"], 10);
    assert_eq!(dma[0]["args"]["words"], 3);
    assert_eq!(dma[0]["args"]["start"], 131);
    assert_eq!(dma[0]["args"]["end"], 138);
    let lost = by_name("lost sample");
    assert_eq!(lost.len(), 1);
    assert_eq!(lost[0]["ph"], "i");
    let counters: BTreeMap<String, usize> =
        evs.iter()
            .filter(|e| e["ph"] == "C")
            .fold(BTreeMap::new(), |mut m, e| {
                *m.entry(e["name"].as_str().unwrap().to_string())
                    .or_default() += 1;
                m
            });
    assert_eq!(
        counters,
        BTreeMap::from([
            ("dma 0 words".to_string(), 1),
            ("isr cycles".to_string(), 1),
            ("latency cycles".to_string(), 1),
            ("lost samples".to_string(), 1),
        ])
    );
    // thread names for the UI
    let threads: Vec<_> = evs
        .iter()
        .filter(|e| e["ph"] == "M" && e["name"] == "thread_name")
        .map(|e| e["args"]["name"].as_str().unwrap().to_string())
        .collect();
    assert!(threads.contains(&"ISR".to_string()) && threads.contains(&"DMA 0".to_string()));
}

#[test]
fn perfetto_closes_unfinished_isr() {
    let mut out = Vec::new();
    let evs = &common::stream()[..10]; // stops inside the ISR
    run(&mut PerfettoSink::new(&mut out), evs);
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let isr: Vec<_> = v["traceEvents"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["name"] == "vector 0x04")
        .collect();
    assert_eq!(isr.len(), 1);
    assert_eq!(isr[0]["args"]["unfinished"], true);
}

#[test]
fn open_by_extension() {
    let tmp = tempfile::Builder::new().prefix("c40-traces-").tempdir().unwrap();
    let dir = tmp.path();
    for ext in ["txt", "jsonl", "vcd", "json"] {
        let p = dir.join(format!("t.{ext}"));
        let mut s = sinks::open(&p, None, 40).unwrap();
        run(&mut s, &common::stream());
        assert!(std::fs::metadata(&p).unwrap().len() > 100, "{ext}");
    }
    assert!(sinks::open(&dir.join("t.xyz"), None, 40).is_err());
}

#[test]
fn io_errors_are_kept_for_finish() {
    struct Broken;
    impl std::io::Write for Broken {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::other("disk full"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Err(std::io::Error::other("disk full"))
        }
    }
    let mut sinks: Vec<Box<dyn Sink>> = vec![
        Box::new(TextSink::new(Broken)),
        Box::new(JsonlSink::new(Broken)),
        Box::new(VcdSink::new(Broken)),
        Box::new(PerfettoSink::new(Broken)),
    ];
    for s in &mut sinks {
        for e in common::stream() {
            s.event(&e);
        }
        let err = s.finish().unwrap_err();
        assert_eq!(err.to_string(), "disk full");
    }
}

/// The snapshot tests of this workspace depend on insta's workspace root being fixed at
/// compile time (`.cargo/config.toml`), not found by a `cargo metadata` subprocess at run
/// time (whose failure made insta look for snapshots under `traces/traces/`).
#[test]
fn insta_workspace_root_is_fixed_at_compile_time() {
    let root = env!("INSTA_WORKSPACE_ROOT");
    let snap =
        std::path::Path::new(root).join("traces/tests/traces/snapshots/traces__sinks__text.snap");
    assert!(snap.is_file(), "{}", snap.display());
}
