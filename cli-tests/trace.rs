//! `c40emu run --trace … --budget-report …` and `objdump` on the three seed kernels:
//! reviewed insta snapshots (the text trace of the first decimated ISR invocation, the
//! budget report of a run, each kernel's objdump and its ISR's disassembly) and checks
//! whose expected values come from elsewhere than the code under test (the kernels'
//! C source, the linked file, the trace's own cycle stamps). Module `debug`: `c40emu
//! debug` checked against these traces, reports and disassemblies.
//!
//! Cycle numbers in the snapshots come from the emulator (1 cycle per instruction until
//! the pipeline model lands; then re-review the snapshots: `cargo insta review`).

use std::path::PathBuf;
use std::process::{Command, Output};

#[path = "debug.rs"]
mod debug;

/// (`--kernel` name, file stem, decimation factor).
const KERNELS: [(&str, &str, u64); 3] = [("sdof", "C40SDOF", 12), ("ddof", "C40DDOF", 20), ("ddoff", "C40DDOFF", 16)];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn c40emu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_c40emu")).args(args).output().unwrap()
}

fn dir(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("trace-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}\n{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

/// One line of the text trace.
#[derive(Debug)]
enum Line {
    Instr { cycle: u64, pc: u32, word: u32, text: String },
    Event { cycle: u64, text: String },
}

fn parse(trace: &str) -> Vec<Line> {
    trace
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let mut it = l.split_whitespace();
            let cycle: u64 = it.next().unwrap().parse().unwrap();
            let second = it.next().unwrap();
            if second == ";" {
                Line::Event { cycle, text: it.collect::<Vec<_>>().join(" ") }
            } else {
                let pc = u32::from_str_radix(second, 16).unwrap();
                let word = u32::from_str_radix(it.next().unwrap(), 16).unwrap();
                Line::Instr { cycle, pc, word, text: it.collect::<Vec<_>>().join(" ") }
            }
        })
        .collect()
}

/// Invocations of a trace: the lines from each `irq taken` to its `reti`, both included.
fn invocations(lines: &[Line]) -> Vec<&[Line]> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, l) in lines.iter().enumerate() {
        if let Line::Event { text, .. } = l {
            if text.starts_with("irq taken") {
                start = Some(i);
            } else if text.starts_with("reti") {
                out.push(&lines[start.take().unwrap()..=i]);
            }
        }
    }
    out
}

/// Service cycles of an invocation from the trace alone: the `reti` stamp minus the first
/// instruction's, and the same from the stamps of consecutive instructions (each runs
/// until the next starts) — the two must agree.
fn service(inv: &[Line]) -> u64 {
    let stamps: Vec<u64> = inv
        .iter()
        .filter_map(|l| match l {
            Line::Instr { cycle, .. } => Some(*cycle),
            _ => None,
        })
        .collect();
    let Line::Event { cycle: end, .. } = inv.last().unwrap() else { panic!() };
    let sum: u64 = stamps.windows(2).map(|w| w[1] - w[0]).sum::<u64>() + (end - stamps.last().unwrap());
    assert_eq!(sum, end - stamps[0]);
    end - stamps[0]
}

fn calls(inv: &[Line], name: &str) -> usize {
    inv.iter().filter(|l| matches!(l, Line::Instr { text, .. } if text.starts_with("CALL") && text.contains(&format!("<{name}>")))).count()
}

fn kernel_trace_and_budget(kernel: &str, stem: &str, dec: u64) {
    // The decimation factor is the C source's.
    let src = std::fs::read_to_string(root().join(format!("isr-kernel/kernels/{stem}.C"))).unwrap();
    assert!(src.contains(&format!("if(counter == {dec})")), "{stem}: decimation");

    let d = dir(kernel);
    let p = |n: &str| d.join(n).display().to_string();
    // The DM's 3999 calibration frames (1 s at 4 kHz, zero data) come first: invocations
    // 0..3999. Of those on real data, the first decimated one (counter == dec) is n with
    // (n+1) a multiple of dec, n ≥ 3999; traced with the invocation before it, 0-based.
    let n = 4000u64.div_ceil(dec) * dec - 1;
    let filter = format!("isrs={}..{}", n - 1, n + 1);
    let out = ok(&c40emu(&[
        "run", "--kernel", kernel, "--out", &p("out"), "--no-plots", "--trace", &p("isr.txt"), "--trace-filter",
        &filter, "--budget-report", &p("b.txt"), "--budget-report", &p("b.json"), "--budget-report", &p("b.svg"),
    ]));
    let trace = std::fs::read_to_string(d.join("isr.txt")).unwrap();
    let lines = parse(&trace);
    let inv = invocations(&lines);
    assert_eq!(inv.len(), 2, "{kernel}: two invocations traced");
    let (plain, decimated) = (inv[0], inv[1]);
    // The ISR starts at the vector's target and both return where they were taken.
    for i in &inv {
        let Line::Event { text, .. } = &i[0] else { panic!() };
        assert!(text.starts_with("irq taken vector 04 isr "), "{text}");
        let isr = u32::from_str_radix(text.split_whitespace().nth(5).unwrap(), 16).unwrap();
        assert!(matches!(i[1], Line::Instr { pc, .. } if pc == isr));
        let ret = text.split_whitespace().nth(7).unwrap();
        let Line::Event { text: reti, .. } = i.last().unwrap() else { panic!() };
        assert!(reti.ends_with(&format!("return {ret}")), "{reti} vs {text}");
        assert!(matches!(&i[i.len() - 2], Line::Instr { word, .. } if word & 0xFFE0_FFFF == 0x7800_0000), "last is RETI");
    }
    // Only the decimated one runs the identification code (the modal parameters' sqrt:
    // SDOF and DDOF at every decimated sample; DDOFF at every second one).
    assert_eq!(calls(plain, "_sqrt"), 0);
    if kernel != "ddoff" {
        assert!(calls(decimated, "_sqrt") > 0, "{kernel}");
    }
    // Each invocation reads, in the C source's order, INT_STATUS, CH0 and CH1 of the PC/DMCB
    // (carrier.h's addresses), and nothing else on the DSPLINK.
    let carrier = std::fs::read_to_string(root().join("isr-kernel/include/carrier.h")).unwrap();
    let addr_of = |name: &str| -> u32 {
        let l = carrier.lines().find(|l| l.contains(&format!("define {name} "))).unwrap();
        u32::from_str_radix(l.rsplit("0x").next().unwrap().trim_end_matches(')').trim(), 16).unwrap()
    };
    let expect: Vec<String> = ["DM1_INT_STATUS", "DM1_CH0_IN_DATA", "DM1_CH1_IN_DATA"]
        .iter()
        .map(|n| format!("dsplink r {:08x}", addr_of(n)))
        .collect();
    for i in &inv {
        let got: Vec<String> = i
            .iter()
            .filter_map(|l| match l {
                Line::Event { text, .. } if text.starts_with("dsplink") => Some(text[..18].to_string()),
                _ => None,
            })
            .collect();
        assert_eq!(got, expect, "{kernel}");
    }
    let (s_plain, s_dec) = (service(plain), service(decimated));
    assert!(s_dec > s_plain, "{kernel}: decimated {s_dec} vs {s_plain}");

    // The report agrees with the trace: each invocation's service is within its path's range.
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("b.json")).unwrap()).unwrap();
    assert_eq!(j["period_cycles"], 6250, "4 kHz at 25 MHz H1");
    let svc = &j["service"];
    assert!(svc["min"].as_u64().unwrap() <= s_plain && s_dec <= svc["max"].as_u64().unwrap());
    // The console's cycles-per-ISR line carries the same extremes.
    let line = out.lines().find(|l| l.contains("cycles per ISR")).unwrap();
    assert!(line.contains(&format!("service min {} ", svc["min"])) && line.contains(&format!(" max {};", svc["max"])), "{line}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join(format!("out/PC{}.json", &stem[3..]))).unwrap()).unwrap();
    let cpi = &summary["run"]["cycles_per_isr"];
    assert_eq!(cpi["min"], svc["min"]);
    assert_eq!(cpi["max"], svc["max"]);
    assert_eq!(cpi["calls"], svc["count"]);
    // The chip's own p99, worst response and overruns (no event stream) are the collector's.
    assert_eq!(cpi["p99"], svc["p99"]);
    assert_eq!(cpi["worst_response"], j["response"]["max"]);
    assert_eq!(cpi["overruns"], j["overruns"]);
    assert!(line.contains(&format!(" p99 {} max", svc["p99"])), "{line}");
    let svg = std::fs::read_to_string(d.join("b.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("budget 6250 cycles"));

    let text: String = trace.lines().take(1).chain(trace.lines().skip_while(|l| !l.contains("irq taken")).skip(1).skip_while(|l| !l.contains("irq taken"))).collect::<Vec<_>>().join("\n");
    insta::assert_snapshot!(format!("first_decimated_isr_{kernel}"), text);
    insta::assert_snapshot!(format!("budget_{kernel}"), std::fs::read_to_string(d.join("b.txt")).unwrap());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sdof_first_decimated_isr_and_budget() {
    let (k, s, d) = KERNELS[0];
    kernel_trace_and_budget(k, s, d);
}

#[test]
fn ddof_first_decimated_isr_and_budget() {
    let (k, s, d) = KERNELS[1];
    kernel_trace_and_budget(k, s, d);
}

#[test]
fn ddoff_first_decimated_isr_and_budget() {
    let (k, s, d) = KERNELS[2];
    kernel_trace_and_budget(k, s, d);
}

/// The DDOF report names its worst invocation, its cycles and the shares of the division
/// and square-root routines and of the Newton loop (C40DDOF.C's `for(i=0; i<=10; i++)`
/// after the comment naming Newton, lines 258–270).
#[test]
fn ddof_budget_names_worst_invocation_and_shares() {
    let d = dir("ddof-worst");
    let p = |n: &str| d.join(n).display().to_string();
    ok(&c40emu(&["run", "--kernel", "ddof", "--out", &p("out"), "--no-plots", "--budget-report", &p("b.json")]));
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("b.json")).unwrap()).unwrap();
    let w = &j["worst"];
    assert_eq!(w["service"], j["service"]["max"]);
    let named: Vec<(String, u64)> = w["named"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n["name"].as_str().unwrap().to_string(), n["cycles"].as_u64().unwrap()))
        .collect();
    let names: Vec<&str> = named.iter().map(|n| n.0.as_str()).collect();
    assert_eq!(names, ["DIV_F40", "_sqrt", "Newton loop (C40DDOF.C:258-270)"]);
    // Self cycles: the three are disjoint parts of the worst invocation.
    let total: u64 = named.iter().map(|n| n.1).sum();
    assert!(named.iter().all(|n| n.1 > 0) && total < w["service"].as_u64().unwrap());
    // The report's DB40 `?clk` figure for the 2-DOF ISR (§5.4.3: "approximately 3683 clock
    // cycles") stands beside this run's cycles per invocation and its identification path
    // (Newton loop and sqrt); the memory-interface facts carry their labels.
    let r = &j["reference"];
    assert_eq!(r["figure"]["cycles"], 3683);
    assert_eq!(r["service"], j["service"]);
    assert_eq!(r["path_service"], j["paths"][0]["service"]);
    assert!(r["figure"]["notes"].as_array().unwrap().iter().any(|n| n.as_str().unwrap().contains("12500")));
    let facts = j["facts"].as_array().unwrap();
    let has = |label: &str, start: &str| facts.iter().any(|f| f["label"] == label && f["text"].as_str().unwrap().starts_with(start));
    assert!(has("[I]", "local STRB0 0x00000000-0x3FFFFFFF under LMCR 0x3DEBA050") && has("[U]", "page-boundary"), "{facts:?}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The seed run loses ≈ 326 samples, all while main sends its arrays under INT_DISABLE: no
/// ISR runs then, so `--fail-over-budget` reports them and still exits 0. An ISR that
/// spins 2000 loop iterations (≈ 27000 cycles) in each decimated invocation overruns the
/// period: samples are lost while it runs, and the flag fails the run. (Spinning in every
/// invocation starves main, which then never sees `index == BUF_SIZE`; the ISR writes past
/// its arrays until the emulator faults on an unmapped address, as the real board would
/// have crashed.)
#[test]
fn fail_over_budget_sets_the_exit_code() {
    let d = dir("fob");
    let p = |n: &str| d.join(n).display().to_string();
    let o = c40emu(&["run", "--kernel", "sdof", "--out", &p("out"), "--no-plots", "--fail-over-budget", "--budget-report", &p("b.json")]);
    let out = ok(&o);
    // The board's counters (independent of the ISR measurement): samples were lost.
    let lost: u64 = out
        .lines()
        .find(|l| l.starts_with("ISR "))
        .and_then(|l| l.split(", ").find(|p| p.ends_with(" lost")))
        .and_then(|p| p.trim_end_matches(" lost").trim().parse().ok())
        .unwrap();
    assert!(lost > 0);
    assert!(out.contains("budget      within budget") && out.contains(&format!("{lost} samples lost and")), "{out}");
    let b: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("b.json")).unwrap()).unwrap();
    assert_eq!(b["samples"]["lost"], lost);
    assert_eq!(b["samples"]["lost_isr_idle"], lost);

    // The slow ISR.
    let src = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let anchor = "index += 1;";
    assert_eq!(src.matches(anchor).count(), 1);
    let slow = src.replacen(anchor, &format!("{anchor} {{ volatile long i; for(i=0;i<2000;i++); }}"), 1);
    std::fs::write(d.join("SLOW.C"), slow).unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&c40emu(&["build", &p("SLOW.C"), "--cmd", &cmd.display().to_string(), "-o", &p("SLOW.OUT")]));
    let o = c40emu(&["run", &p("SLOW.OUT"), "--kernel", "sdof", "--out", &p("slow"), "--no-plots", "--fail-over-budget", "--budget-report", &p("s.json")]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("over budget") && err.contains("overran") && err.contains("samples lost while an ISR ran"), "{err}");
    let b: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("s.json")).unwrap()).unwrap();
    let (lost, idle) = (b["samples"]["lost"].as_u64().unwrap(), b["samples"]["lost_isr_idle"].as_u64().unwrap());
    assert!(lost > 5_000 && idle < lost / 10, "lost {lost}, of which with no ISR running {idle}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_trace_options_are_errors() {
    let d = dir("bad");
    let p = |n: &str| d.join(n).display().to_string();
    for (args, msg) in [
        (vec!["--trace", "t.xyz"], "unknown trace format"),
        (vec!["--budget-report", "b.csv"], "unknown format"),
        (vec!["--trace-filter", "isrs=1"], "--trace-filter needs --trace"),
        (vec!["--trace", "t.txt", "--trace-filter", "sym=nosuch"], "no function `nosuch`"),
        (vec!["--trace", "t.txt", "--trace-filter", "cycles=5..2"], "empty range"),
        (vec!["--trace", "t.txt", "--trace-filter", "when=3"], "unknown key"),
    ] {
        let o_dir = p("out");
        let mut a = vec!["run", "--out", &o_dir, "--no-plots"];
        a.extend(args.iter().copied());
        let o = c40emu(&a);
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains(msg), "{args:?}: {e}");
        assert!(!e.contains("panicked"));
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Each kernel's objdump (headers, symbols, disassembly), and its ISR's disassembly: the
/// block from `<_c_int04>` to the next function, which starts at the symbol table's
/// `_c_int04` and ends with RETIU.
#[test]
fn objdump_and_isr_disassembly_of_each_kernel() {
    let d = dir("objdump");
    for (kernel, stem, _) in KERNELS {
        let out = d.join(format!("{stem}.OUT"));
        let src = root().join(format!("isr-kernel/kernels/{stem}.C"));
        let cmd = root().join(format!("isr-kernel/cmd/{stem}.CMD"));
        ok(&c40emu(&["build", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
        let dump = ok(&c40emu(&["objdump", "-h", "-t", "-d", &out.display().to_string()]));
        let dump = dump.replace(&out.display().to_string(), &format!("{stem}.OUT"));
        let syms = ok(&c40emu(&["objdump", "-t", &out.display().to_string()]));
        let isr_addr = syms
            .lines()
            .find(|l| l.split_whitespace().last() == Some("_c_int04"))
            .and_then(|l| l.split_whitespace().rev().nth(1))
            .map(|a| u32::from_str_radix(a.trim_start_matches("0x"), 16).unwrap())
            .expect("_c_int04 in the symbol table");
        let dis = ok(&c40emu(&["objdump", "-d", &out.display().to_string()]));
        // Blocks start at `ADDR <NAME>:`; the ISR is its block and the local labels' (`Ln`) after it.
        let mut isr = String::new();
        let mut inside = false;
        for l in dis.lines() {
            if let Some(name) = l.strip_suffix(">:").and_then(|h| h.split_once(" <")).map(|(_, n)| n) {
                let local = name.len() > 1 && name.starts_with('L') && name[1..].chars().all(|c| c.is_ascii_digit());
                if name == "_c_int04" {
                    assert!(l.starts_with(&format!("{isr_addr:08x} ")), "{l}");
                    inside = true;
                } else if !local {
                    inside = false;
                }
            }
            if inside {
                isr.push_str(l);
                isr.push('\n');
            }
        }
        let last = isr.lines().rev().find(|l| !l.is_empty() && !l.ends_with(">:")).unwrap();
        assert!(last.contains("78000000") && last.contains("RETI"), "{kernel}: ISR ends with {last}");
        insta::assert_snapshot!(format!("objdump_{kernel}"), dump);
        insta::assert_snapshot!(format!("isr_disassembly_{kernel}"), isr.trim_end());
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Peak resident memory of `c40emu run` with a full instruction trace of the whole
/// default run (10.08 s emulated, every instruction, fast-forward off) written to disk as
/// text: must stay under 100 MB (the sinks stream; nothing grows with the run). Slow and
/// writes ~17 GB: `cargo test --release --test cli trace:: -- --ignored --nocapture`.
#[test]
#[ignore]
fn full_trace_of_a_ten_second_run_stays_under_100_mb() {
    let d = dir("full");
    let trace = d.join("full.txt");
    let mut child = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .args(["run", "--kernel", "sdof", "--no-plots", "--out"])
        .arg(d.join("out"))
        .arg("--trace")
        .arg(&trace)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let status = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    let t0 = std::time::Instant::now();
    let code = loop {
        if let Ok(s) = std::fs::read_to_string(&status) {
            if let Some(kb) = s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)).and_then(|v| v.parse().ok()) {
                peak_kb = peak_kb.max(kb);
            }
        }
        if let Some(c) = child.try_wait().unwrap() {
            break c;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let out = child.wait_with_output().unwrap();
    assert!(code.success(), "{}", String::from_utf8_lossy(&out.stdout));
    let bytes = std::fs::metadata(&trace).unwrap().len();
    let lines = {
        use std::io::BufRead;
        std::io::BufReader::new(std::fs::File::open(&trace).unwrap()).lines().count() as u64
    };
    println!(
        "full trace: {lines} lines, {:.2} GB, peak RSS {:.1} MB, {:.1} s wall",
        bytes as f64 / 1e9,
        peak_kb as f64 / 1024.0,
        t0.elapsed().as_secs_f64()
    );
    // One line per instruction at least: 252 M cycles at one cycle per instruction, minus
    // the DSPLINK wait states.
    assert!(lines > 200_000_000, "{lines}");
    assert!(peak_kb < 100 * 1024, "peak RSS {peak_kb} kB");
    let _ = std::fs::remove_dir_all(&d);
}

/// `exec --trace`: a JSON Lines trace of the first 20 000 cycles of the SDOF kernel on the
/// TIM-40 memory: one `instr` event per instruction the run reports, each starting where
/// the previous one ended.
#[test]
fn exec_trace_jsonl_has_every_instruction() {
    let d = dir("exec");
    let out = d.join("S.OUT");
    let src = root().join("isr-kernel/kernels/C40SDOF.C");
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&c40emu(&["build", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
    let t = d.join("t.jsonl");
    let o = c40emu(&["exec", &out.display().to_string(), "--max-cycles", "20000", "--trace", &t.display().to_string()]);
    let stdout = String::from_utf8_lossy(&o.stdout).to_string();
    // "cycles: 20000 (N instructions; …"
    let n: u64 = stdout.split('(').nth(1).and_then(|s| s.split_whitespace().next()).and_then(|s| s.parse().ok()).unwrap();
    let text = std::fs::read_to_string(&t).unwrap();
    let evs: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let instrs: Vec<&serde_json::Value> = evs.iter().filter(|e| e["type"] == "instr").collect();
    assert_eq!(instrs.len() as u64, n);
    for w in instrs.windows(2) {
        assert_eq!(w[1]["cycle"].as_u64().unwrap(), w[0]["cycle"].as_u64().unwrap() + w[0]["cycles"].as_u64().unwrap());
    }
    // The entry point is the COFF's (objdump's "entry").
    let dump = ok(&c40emu(&["objdump", "-h", &out.display().to_string()]));
    let entry = dump.lines().find_map(|l| l.trim().strip_prefix("entry")).map(|v| u64::from_str_radix(v.trim().trim_start_matches("0x"), 16).unwrap()).unwrap();
    assert_eq!(instrs[0]["pc"].as_u64().unwrap(), entry);
    assert!(!stdout.contains("budget"), "no budget line without --budget-report");
    let _ = std::fs::remove_dir_all(&d);
}

/// A user's kernel that takes two vectors: C40SDOF.C with a timer-0 ISR beside its IIOF1
/// one (`c_int02`, TINT0 at vector 0x02 of intpt40.h; period 12500 timer clocks of f(H1)/2,
/// i.e. every 25000 H1 cycles, a quarter of the DM's 4 kHz). Without a budget collector the
/// console prints a cycles-per-ISR line per vector, the busiest (IIOF1) first, and the JSON
/// keeps `run.cycles_per_isr` as for one vector with the timer's in
/// `run.cycles_per_isr_other`. Checked against the budget collector (its numbers come from
/// the event stream and cover every vector: the count is the sum, min and max the extremes)
/// and against the timer's period (about one timer call per four DM calls).
#[test]
fn two_vectors_get_a_line_each_and_the_others_in_the_json() {
    let d = dir("twovec");
    let src = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let (proto, anchor) = ("void c_int04(void); /* Function prototype", "dummy = *DM1_RESET;");
    assert!(src.contains(proto) && src.contains(anchor));
    let timer = "install_int_vector((void *)c_int02, 0x02); *((unsigned long*) 0x100028) = 12500; *((unsigned long*) 0x100020) = 0x2C1; set_iie(1);";
    let src = src
        .replacen(proto, &format!("long ticks;\nvoid c_int02(void)\n{{\n  ticks = ticks + 1;\n}}\n{proto}"), 1)
        .replacen(anchor, &format!("{anchor} {timer}"), 1);
    std::fs::write(d.join("TWO.C"), src).unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    let out = d.join("TWO.OUT");
    ok(&c40emu(&["build", d.join("TWO.C").to_str().unwrap(), "--cmd", cmd.to_str().unwrap(), "-o", out.to_str().unwrap()]));
    let run = |o: &str, args: &[&str]| {
        let o = d.join(o);
        let args = [&["run", "--no-plots", "--no-progress", "--out", o.to_str().unwrap()][..], args].concat();
        let console = ok(&c40emu(&args));
        let j: serde_json::Value = serde_json::from_slice(&std::fs::read(o.join("PCSDOF.json")).unwrap()).unwrap();
        (console, j["run"].clone())
    };
    let two = [out.to_str().unwrap(), "--kernel", "sdof"];
    let (console, run_json) = run("p", &two);
    let lines: Vec<&str> = console.lines().filter(|l| l.trim_start().starts_with("cycles per ISR")).collect();
    assert_eq!(lines.len(), 2, "{console}");
    assert!(lines[0].contains("cycles per ISR (vector 0x04, ") && lines[1].contains("cycles per ISR (vector 0x02, "), "{console}");
    let (cpi, other) = (&run_json["cycles_per_isr"], &run_json["cycles_per_isr_other"]);
    assert_eq!(other.as_array().map(Vec::len), Some(1), "{run_json}");
    let t = &other[0];
    assert_eq!(t["vector"], 2);
    let (calls_dm, calls_t) = (cpi["calls"].as_u64().unwrap(), t["calls"].as_u64().unwrap());
    assert!(calls_dm.abs_diff(4 * calls_t) <= 8, "DM {calls_dm} calls, timer {calls_t}");
    for (l, c) in lines.iter().zip([cpi, t]) {
        assert!(l.contains(&format!(", {} calls, H1): service min {} ", c["calls"], c["min"])), "{l} / {c}");
        assert!(l.contains(&format!(" p99 {} max {};", c["p99"], c["max"])), "{l} / {c}");
    }
    // The timer's ISR (one increment) is far shorter than the DM's.
    assert!(t["max"].as_u64().unwrap() < cpi["min"].as_u64().unwrap(), "{t} / {cpi}");
    // Each against its own period: the DM's 25 MHz / 4000 = 6250 H1 cycles; timer 0's, in
    // pulse mode on the internal clock (f(H1)/2; C3x guide §12.1), a TINT0 every
    // 2 × 12500 = 25000 H1 cycles — which no one-increment ISR overruns.
    assert_eq!((cpi["period"].as_u64(), t["period"].as_u64(), t["overruns"].as_u64()), (Some(6250), Some(25000), Some(0)), "{t}");
    assert!(lines[0].ends_with("of a 6250-cycle period") && lines[1].ends_with("of the timer's 25000-cycle period"), "{console}");
    // The busiest's fields are a one-vector run's (the seed kernel's); the other's are those
    // and its vector, without the board's DM count.
    let (seed_console, seed) = run("s", &["--points", "100"]);
    assert_eq!(seed_console.lines().filter(|l| l.trim_start().starts_with("cycles per ISR")).count(), 1, "{seed_console}");
    assert!(seed.get("cycles_per_isr_other").is_none(), "{seed}");
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<std::collections::BTreeSet<_>>();
    assert_eq!(keys(cpi), keys(&seed["cycles_per_isr"]));
    let mut want = keys(cpi);
    want.remove("lost_in_isr");
    want.insert("vector".to_string());
    assert_eq!(keys(t), want);

    // The budget collector's numbers, over both vectors from the event stream.
    let b = d.join("b.json");
    let (_, bud_json) = run("b", &[&two[..], &["--budget-report", b.to_str().unwrap()]].concat());
    assert_eq!(bud_json["cycles_per_isr_other"], *other, "the same run, traced");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&b).unwrap()).unwrap();
    let svc = &j["service"];
    assert_eq!(svc["count"].as_u64(), Some(calls_dm + calls_t), "{svc}");
    assert_eq!(svc["min"], t["min"]);
    assert_eq!(svc["max"], cpi["max"]);
    assert_eq!(j["vectors"], serde_json::json!([]), "the collector measured every vector");
    let _ = std::fs::remove_dir_all(&d);
}

/// A budget report alone keeps the chip's fast loop, logging each instruction
/// (`emulator/src/chip/observe.rs`, "Logged runs"); the stepping loop, which the
/// `C40EMU_BUDGET_STEPPING` switch forces, is the independent oracle: each report format
/// and every run file must be byte for byte the same, and the console the same but for
/// its wall-time lines. An SDOF run (0.9 s emulated, 300 points), a DDOF run of the
/// identification path (0.6 s) and an `exec` of a timer ISR whose period shrinks below
/// its service time (so interrupts follow their RETI at once, the fast-forward probing
/// in between).
#[test]
fn budget_report_on_the_fast_loop_equals_the_stepping_loops() {
    let d = dir("logged");
    let p = |n: &str| d.join(n).display().to_string();
    let reports = |stem: &str| ["json", "txt", "svg"].map(|e| p(&format!("{stem}.{e}")));
    let run = |stepping: bool, args: &[&str], stem: &str| {
        let r = reports(stem);
        let mut a: Vec<&str> = args.to_vec();
        for f in &r {
            a.extend(["--budget-report", f.as_str()]);
        }
        let mut c = Command::new(env!("CARGO_BIN_EXE_c40emu"));
        c.args(&a);
        if stepping {
            c.env("C40EMU_BUDGET_STEPPING", "1");
        } else {
            c.env_remove("C40EMU_BUDGET_STEPPING");
        }
        let o = c.output().unwrap();
        let console: String = String::from_utf8_lossy(&o.stdout)
            .lines()
            .filter(|l| !l.starts_with("speed") && !l.starts_with("time"))
            .map(|l| l.replace(stem, "STEM") + "\n")
            .collect();
        (o.status.code(), console, r.map(|f| std::fs::read(f).unwrap()))
    };
    let same_dirs = |a: &str, b: &str| {
        let mut names: Vec<_> = std::fs::read_dir(d.join(a)).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.sort();
        assert!(!names.is_empty());
        for n in names {
            let (x, y) = (std::fs::read(d.join(a).join(&n)).unwrap(), std::fs::read(d.join(b).join(&n)).unwrap());
            assert!(x == y, "{a}/{n:?} differs from {b}/{n:?}");
        }
    };
    for (name, kernel, points) in [("sdof", "sdof", "300"), ("ddof", "ddof", "120")] {
        let opt = format!("record_points={points}");
        let args = |out: String| {
            vec!["run".to_string(), "--kernel".into(), kernel.into(), "--kernel-opt".into(), opt.clone(), "--no-plots".into(),
                "--no-progress".into(), "--out".into(), out]
        };
        let (fa, sa) = (args(p(&format!("{name}-fast"))), args(p(&format!("{name}-step"))));
        let fa: Vec<&str> = fa.iter().map(String::as_str).collect();
        let sa: Vec<&str> = sa.iter().map(String::as_str).collect();
        let fast = run(false, &fa, &format!("{name}-fast"));
        let step = run(true, &sa, &format!("{name}-step"));
        assert_eq!(fast.0, Some(0), "{}", fast.1);
        assert_eq!(fast.1, step.1, "{name}: the console");
        for (k, (x, y)) in fast.2.iter().zip(&step.2).enumerate() {
            assert!(x == y, "{name}: report {k} differs");
        }
        same_dirs(&format!("{name}-fast"), &format!("{name}-step"));
        // A report of this run: ISR invocations measured, ≥ 0.5 s of emulated time.
        let j: serde_json::Value = serde_json::from_slice(&fast.2[0]).unwrap();
        assert!(j["service"]["count"].as_u64().unwrap() >= 2000, "{name}: {}", j["service"]);
    }
    let src = "#include <intpt40.h>\nlong ticks;\nvoid c_int02(void)\n{\n  ticks = ticks + 1;\n  if (ticks == 50) { *((unsigned long *) 0x100028) = 15; *((unsigned long *) 0x100024) = 0; }\n}\nint main(void)\n{\n  install_int_vector((void *)c_int02, 0x02);\n  *((unsigned long *) 0x100028) = 1250;\n  *((unsigned long *) 0x100020) = 0x2C1;\n  set_iie(1);\n  INT_ENABLE();\n  while (ticks < 100) ;\n  return 0;\n}\n";
    std::fs::write(d.join("tim.c"), src).unwrap();
    ok(&c40emu(&["build", &p("tim.c"), "-o", &p("tim.out")]));
    let exec = |stem: &str| vec!["exec".to_string(), p("tim.out"), "--max-cycles".into(), "200000".into(), "--json".into(), p(&format!("{stem}.e.json"))];
    let (fa, sa) = (exec("x-fast"), exec("x-step"));
    let fast = run(false, &fa.iter().map(String::as_str).collect::<Vec<_>>(), "x-fast");
    let step = run(true, &sa.iter().map(String::as_str).collect::<Vec<_>>(), "x-step");
    assert_eq!((fast.0, &fast.1), (step.0, &step.1), "exec: the console");
    assert!(fast.2 == step.2, "exec: the reports differ");
    assert_eq!(std::fs::read(p("x-fast.e.json")).unwrap(), std::fs::read(p("x-step.e.json")).unwrap());
    let _ = std::fs::remove_dir_all(&d);
}
