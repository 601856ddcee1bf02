//! `c40emu debug` (issue #15) on the SDOF kernel, scripted (`--script FILE --batch`):
//! expected values come from elsewhere than the debugger — the seed's 4 kHz sample rate
//! and 25 MHz H1 clock, the text trace and the budget report of a `c40emu run` of the
//! same lab, the host program's .dat files, `objdump -d` of the linked kernel — and the
//! transcripts are reviewed insta snapshots.

use super::*;
use std::io::Write;

/// H1 cycles per sample at the seed's 4 kHz (§4.1.4) on the 50 MHz C40 (25 MHz H1).
const PERIOD: u64 = 25_000_000 / 4000;

/// The short SDOF lab of these tests: 30 stored points, no calibration frames (the first
/// ISR runs on the first real sample), no figures.
fn lab(out: &Path) -> Vec<String> {
    ["--kernel", "sdof", "--points", "30", "--adc-lag-frames", "none", "--no-plots", "--out"]
        .iter()
        .map(|s| s.to_string())
        .chain([out.display().to_string()])
        .collect()
}

use std::path::Path;

/// `c40emu debug ARGS --script (lines) --batch`: the transcript.
fn debug(d: &Path, name: &str, args: &[String], script: &str) -> String {
    let s = d.join(format!("{name}.script"));
    std::fs::write(&s, script).unwrap();
    let mut a: Vec<String> = vec!["debug".into()];
    a.extend(args.iter().cloned());
    a.extend(["--script".into(), s.display().to_string(), "--batch".into()]);
    let refs: Vec<&str> = a.iter().map(String::as_str).collect();
    ok(&c40emu(&refs))
}

/// The transcript without what depends on the host (wall time, speed) or on the
/// fast-forward's own bookkeeping.
fn stable(t: &str) -> String {
    t.lines()
        .filter(|l| !l.starts_with("speed ") && !l.starts_with("files "))
        .map(|l| match l.find("; fast-forward skipped") {
            Some(i) if l.starts_with("time ") => format!("{}) [wall time]", &l[..i]),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every `CLK = N` of `?clk`.
fn clks(t: &str) -> Vec<u64> {
    t.lines().filter_map(|l| l.strip_prefix("CLK = ")).map(|r| r.split_whitespace().next().unwrap().parse().unwrap()).collect()
}

fn same_files(a: &Path, b: &Path) {
    for f in ["SDModPar.dat", "SDWeight.dat", "PCSDOF.csv", "PCSDOF.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f}");
    }
}

fn run_lab(d: &Path, name: &str, extra: &[&str]) -> String {
    let mut a: Vec<String> = vec!["run".into()];
    a.extend(lab(&d.join(name)));
    a.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = a.iter().map(String::as_str).collect();
    ok(&c40emu(&refs))
}

/// Acceptance: a breakpoint on the ISR's first C line; `?clk` at one hit and the next
/// differ by the sample period plus the change in interrupt latency, and each CLK is the
/// cycle the run's text trace gives that instruction.
#[test]
fn isr_breakpoint_clk_is_the_period_plus_the_latency_jitter() {
    let d = dir("debug-clk");
    let t = debug(&d, "clk", &lab(&d.join("dbg")), "ba C40SDOF.C:163\nrun\n?clk\nrun\n?clk\nrun\n?clk\nrun\n?clk\nbd *\nrun\n");
    let c = clks(&t);
    assert_eq!(c.len(), 4, "{t}");
    // the same lab, traced: invocations 0..4
    run_lab(&d, "run", &["--trace", &d.join("t.txt").display().to_string(), "--trace-filter", "isrs=0..4", "--budget-report", &d.join("b.json").display().to_string()]);
    same_files(&d.join("dbg"), &d.join("run"));
    let trace = std::fs::read_to_string(d.join("t.txt")).unwrap();
    let lines = parse(&trace);
    let inv = invocations(&lines);
    assert_eq!(inv.len(), 4);
    let mut first = Vec::new();
    for i in &inv {
        let Line::Event { text, .. } = &i[0] else { panic!() };
        let w: Vec<&str> = text.split_whitespace().collect();
        let isr = u32::from_str_radix(w[5], 16).unwrap();
        let asserted: u64 = w[9].parse().unwrap();
        let Line::Instr { cycle, pc, .. } = &i[1] else { panic!() };
        assert_eq!(*pc, isr);
        first.push((isr, asserted, *cycle));
    }
    // the breakpoint is the ISR's first instruction: C40SDOF.C:163 is `void c_int04(void)`
    let src = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    assert_eq!(src.lines().nth(162).unwrap().trim(), "void c_int04(void)");
    assert!(t.contains(&format!("breakpoint 1 at {:08x} <_c_int04>", first[0].0)), "{t}");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("b.json")).unwrap()).unwrap();
    let jitter = j["latency"]["max"].as_u64().unwrap() - j["latency"]["min"].as_u64().unwrap();
    for k in 0..4 {
        let (_, asserted, cycle) = first[k];
        assert_eq!(c[k], cycle, "CLK at hit {k} is the trace's cycle of the ISR's first instruction");
        assert!(t.contains(&format!("latency {}", cycle - asserted)), "the latency ?clk gives at hit {k}");
        if k > 0 {
            let (_, a0, c0) = first[k - 1];
            assert_eq!(asserted - a0, PERIOD, "requests one sample period apart");
            let lat = |a: u64, c: u64| c as i64 - a as i64;
            let diff = c[k] as i64 - c[k - 1] as i64;
            assert_eq!(diff, PERIOD as i64 + lat(asserted, cycle) - lat(a0, c0));
            assert!((diff - PERIOD as i64).unsigned_abs() <= jitter, "within the budget report's latency spread {jitter}");
        }
    }
    insta::assert_snapshot!("debug_clk", stable(&t));
    let _ = std::fs::remove_dir_all(&d);
}

/// Acceptance: after N hits of a breakpoint on the line that stores the weights, `disp`
/// shows W1, W2, W3 and WW1 as the host program writes them into SDWeight.dat for point N.
#[test]
fn disp_of_the_weights_equals_what_the_host_writes() {
    let d = dir("debug-disp");
    let n = 7usize;
    let script = format!("ba C40SDOF.C:238\n{}disp W1 1 f\ndisp W2 1 f\ndisp W3 1 f\ndisp WW1 {n} f\nbd *\nrun\n", "run\n".repeat(n));
    let t = debug(&d, "disp", &lab(&d.join("dbg")), &script);
    let src = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    assert_eq!(src.lines().nth(237).unwrap().trim(), "index += 1;", "the line after the stores");
    // the host's file: W1, W2, W3 blocks of points 1..29 (index 0 is not written)
    let dat = std::fs::read_to_string(d.join("dbg/SDWeight.dat")).unwrap();
    let rows: Vec<&str> = dat.lines().collect();
    let block = 29;
    assert_eq!(rows.len(), 3 * block);
    // the hits' values: `[k] v` entries after each `disp` header
    let entries = |sym: &str| -> Vec<f32> {
        let i = t.find(&format!("{sym} at ")).unwrap_or_else(|| panic!("{t}"));
        let body = &t[i..];
        let next = body[1..].find("\nc40> ").map_or(body.len(), |k| k + 1);
        body[..next]
            .split('[')
            .skip(1)
            .map(|e| e.split_once(']').unwrap().1.split_whitespace().next().unwrap().parse().unwrap())
            .collect()
    };
    let idx = n - 1; // the 7th stored point is index 6 (line 5 of each block)
    for (b, sym) in ["W1", "W2", "W3"].iter().enumerate() {
        let v = entries(sym);
        assert_eq!(v.len(), 1);
        assert_eq!(format!("{:.5}", v[0] as f64), rows[b * block + idx - 1], "{sym} at point {idx}");
    }
    let ww1 = entries("WW1");
    assert_eq!(ww1.len(), n);
    for k in 1..n {
        assert_eq!(format!("{:.5}", ww1[k] as f64), rows[k - 1], "WW1[{k}]");
    }
    assert!(ww1[1..].iter().any(|v| *v != 0.0), "real data");
    run_lab(&d, "run", &[]);
    same_files(&d.join("dbg"), &d.join("run"));
    insta::assert_snapshot!("debug_disp", stable(&t));
    let _ = std::fs::remove_dir_all(&d);
}

/// Acceptance: single-stepping through DIV_F40 shows the instructions objdump -d prints
/// at those addresses (the kernel built with `c40emu build`, debugged as a file).
#[test]
fn single_steps_through_div_f40_are_objdumps_instructions() {
    let d = dir("debug-step");
    let out = d.join("K.OUT");
    let (src, cmd) = (root().join("isr-kernel/kernels/C40SDOF.C"), root().join("isr-kernel/cmd/C40SDOF.CMD"));
    ok(&c40emu(&["build", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
    let dis = ok(&c40emu(&["objdump", "-d", &out.display().to_string()]));
    let by_addr: std::collections::HashMap<u32, &str> =
        dis.lines().filter(|l| l.len() > 10 && &l[8..11] == ":  ").map(|l| (u32::from_str_radix(&l[..8], 16).unwrap(), l)).collect();
    let syms = ok(&c40emu(&["objdump", "-t", &out.display().to_string()]));
    let div = syms.lines().find(|l| l.ends_with(" DIV_F40")).unwrap();
    let div = u32::from_str_radix(div.split_whitespace().rev().nth(1).unwrap().trim_start_matches("0x"), 16).unwrap();
    let args: Vec<String> = [out.display().to_string(), "--kernel".into(), "sdof".into(), "--no-plots".into(), "--out".into(), d.join("o").display().to_string()].into();
    let t = debug(&d, "step", &args, "ba DIV_F40\nrun\nbd 1\nstep 60\nquit\n");
    assert!(t.contains(&format!("breakpoint 1 at {div:08x} <DIV_F40>")), "{t}");
    let steps: Vec<&str> = t
        .lines()
        .skip_while(|l| *l != "c40> step 60")
        .skip(1)
        .take_while(|l| !l.starts_with("stepped"))
        .collect();
    assert_eq!(steps.len(), 60, "{t}");
    assert!(steps[0].starts_with(&format!("{div:08x}:")));
    for s in &steps {
        let a = u32::from_str_radix(&s[..8], 16).unwrap();
        assert_eq!(Some(s), by_addr.get(&a), "objdump's line for {a:08x}");
    }
    // the path through DIV_F40: each step is the next word or where a branch took it
    let addrs: Vec<u32> = steps.iter().map(|s| u32::from_str_radix(&s[..8], 16).unwrap()).collect();
    assert!(addrs.windows(2).filter(|w| w[1] != w[0] + 1).count() >= 1, "some branch was taken");
    assert!(t.ends_with("the run was abandoned: no output files written\n"), "{t}");
    assert!(!d.join("o").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// Stopping, stepping, watching and resuming change nothing: the session below (steps,
/// `next`, watchpoints, interrupt and overrun breaks, `go`, `runb`) gives the files and
/// cycle count of `c40emu run`; its stops come on the same cycles with fast-forward off.
#[test]
fn stopping_stepping_and_watching_change_no_result() {
    let d = dir("debug-same");
    let script = "step 300\nba DIV_F40\nrun\nstep 120\nbd *\nba C40SDOF.C:222\nrun\nnext 12\nwp W2 rw\nrun\nrun\nbd *\n\
bi IIOF1\nrun\nrun\nstep 40\nbd *\nbo 400\nrun\nrun\nbo off\nba C40SDOF.C:140\nrun\nrun\nnext\nbd *\ngo c_int04\nrunb\n?clk\nbr\nrun\n";
    let on = debug(&d, "on", &lab(&d.join("on")), script);
    let mut off_args = lab(&d.join("off"));
    off_args.push("--no-fast-forward".into());
    let off = debug(&d, "off", &off_args, script);
    let r = run_lab(&d, "run", &[]);
    same_files(&d.join("on"), &d.join("run"));
    same_files(&d.join("off"), &d.join("run"));
    let time = |t: &str| t.lines().find(|l| l.starts_with("time ")).unwrap().split(';').next().unwrap().to_string();
    assert_eq!(time(&on), time(&r), "the same emulated cycles");
    assert_eq!(stable(&on), stable(&off), "the same stops with fast-forward off");
    for stop in ["breakpoint 1 (hit 1)", "watchpoint", "interrupt IIOF1 (vector 0x04) taken", "ISR overrun: IIOF1", "runb: "] {
        assert!(on.contains(stop), "{stop}: {on}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Acceptance: bad commands, unknown symbols and addresses out of the map give one-line
/// errors, and the session goes on (the last command still answers).
#[test]
fn bad_commands_give_one_line_errors_and_the_session_goes_on() {
    let d = dir("debug-bad");
    let bad = [
        "frobnicate",
        "? nosuch",
        "ba nosuch",
        "ba NOFILE.C:10",
        "ba C40SDOF.C:9999",
        "mem 0x12345678",
        "dasm 0x12345678",
        "wp 0x12345678",
        "set 0x12345678 = 1",
        "fill 0x00000000 2 0",
        "disp WW1 0 f",
        "mem W1 4 q",
        "step -1",
        "? 800000c4",
        "? 1/0",
        "? (W1",
        "? IE",
        "set IF = 0",
        "bi IIOF9",
        "bd 42",
        "wd 3",
        "next",
        "run now",
        "? 0.5 + W1",
        "set CLK = 0.5",
    ];
    let mut script: String = bad.iter().map(|l| format!("{l}\n")).collect();
    script.push_str("? PC x\nquit\n");
    let t = debug(&d, "bad", &lab(&d.join("o")), &script);
    let lines: Vec<&str> = t.lines().collect();
    for b in bad {
        let i = lines.iter().position(|l| *l == format!("c40> {b}")).unwrap_or_else(|| panic!("{b}: {t}"));
        let answer = &lines[i + 1..];
        let n = answer.iter().take_while(|l| !l.starts_with("c40> ")).count();
        // `ba` on a line past the end and `fill` of the boot ROM are refused as well
        assert_eq!(n, 1, "{b}: one line: {answer:?}");
        assert!(answer[0].starts_with("error: "), "{b}: {}", answer[0]);
    }
    assert!(t.contains("c40> ? PC x\nPC = 0x80000217\n"), "{t}");
    insta::assert_snapshot!("debug_bad_commands", stable(&t));
    let _ = std::fs::remove_dir_all(&d);
}

/// Ctrl-C (SIGINT) while the lab runs halts the C40 at an instruction boundary with the
/// session at its prompt; continuing from there gives the files of `c40emu run`.
#[test]
fn ctrl_c_halts_the_run_and_the_state_is_intact() {
    use std::process::{Command, Stdio};
    let d = dir("debug-halt");
    let s = d.join("halt.script");
    std::fs::write(&s, "run\n").unwrap();
    // the whole default record (9 emulated seconds), stepped: long enough to interrupt
    let mut a = lab(&d.join("dbg"));
    a.retain(|x| x != "--points" && x != "30");
    a.push("--no-fast-forward".into());
    let mut child = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .arg("debug")
        .args(&a)
        .args(["--script", &s.display().to_string()])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // the commands after the halt wait in standard input
    child.stdin.take().unwrap().write_all(b"?clk\nreg\nrun\n").unwrap();
    // once the script's `run` is under way, Ctrl-C
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut t = String::new();
    loop {
        let mut l = String::new();
        assert!(std::io::BufRead::read_line(&mut out, &mut l).unwrap() > 0, "{t}");
        t.push_str(&l);
        if l == "c40> run\n" {
            break;
        }
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: a plain signal to the child this test started.
    assert_eq!(unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) }, 0);
    std::io::Read::read_to_string(&mut out, &mut t).unwrap();
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{t}\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(t.contains("halted (Ctrl-C): "), "{t}");
    let halt = t.find("halted (Ctrl-C)").unwrap();
    assert!(t[halt..].contains("c40> ?clk\nCLK = "), "{t}");
    let mut r: Vec<String> = vec!["run".into()];
    let mut la = lab(&d.join("run"));
    la.retain(|x| x != "--points" && x != "30");
    r.extend(la);
    let refs: Vec<&str> = r.iter().map(String::as_str).collect();
    ok(&c40emu(&refs));
    same_files(&d.join("dbg"), &d.join("run"));
    let _ = std::fs::remove_dir_all(&d);
}

/// A session through the commands (the transcript is the reviewed snapshot): registers at
/// the entry point, a breakpoint on a C line, the watch window, `next`, `dasm` with the C
/// lines, memory in float, `runb`, `bl`.
#[test]
fn sdof_session_transcript() {
    let d = dir("debug-tour");
    let script = "\
# a tour of the commands
reg
ba C40SDOF.C:222
run
wa W1 f
wa e f
? alpha f
? &W1 x
next
next 2
dasm PC 6
mem WW1 8 f
disp TempW 4 f
? *AR3 x
set W1 = 0.25
? W1 f
set W1 = 0.0
runb
bl
bd 1
ba DIV_F40
run
step 4
reg
?clk
clk = 0
br
run
? index d
";
    let t = debug(&d, "tour", &lab(&d.join("o")), script);
    insta::assert_snapshot!("debug_tour", stable(&t));
    let _ = std::fs::remove_dir_all(&d);
}

/// `dma` shows the six channels. At the first `chk_dma` the kernel's first `send_msg`
/// (TempW, BUF_SIZE = --points = 30 words, to comm port 1) is under way on channel 1:
/// START 11, TRANSFER MODE 01, writes synchronised; the words moved plus the transfer
/// counter make the 30 words, and the source address has advanced past &TempW by the
/// words moved (index +1). Before the run every channel is idle.
#[test]
fn dma_shows_send_msgs_transfer_in_flight() {
    let d = dir("debug-dma");
    let t = debug(&d, "dma", &lab(&d.join("dbg")), "dma\nba _chk_dma\nrun\n? &TempW x\ndma\nquit\n");
    let idle = t.lines().filter(|l| l.contains("idle (control 00000000, nothing moved)")).count();
    assert_eq!(idle, 6 + 5, "all six idle at the start, five at the stop: {t}");
    let temp_w = t.lines().find_map(|l| l.strip_prefix("&TempW = 0x")).map(|h| u32::from_str_radix(h.trim(), 16).unwrap()).expect(&t);
    let line = t.lines().find(|l| l.starts_with("DMA1  control")).expect(&t);
    assert!(line.contains("[START 11 TMODE 01 sync write PRI 00]") && line.contains("dst 00100052+0"), "{line}");
    let field = |k: &str| line.split(k).nth(1).unwrap().split_whitespace().next().unwrap().to_string();
    let count: u64 = field("count ").parse().unwrap();
    let src = u32::from_str_radix(field("src ").trim_end_matches("+1"), 16).unwrap();
    let next = t.lines().skip_while(|l| !l.starts_with("DMA1  control")).nth(1).unwrap();
    let words: u64 = next.trim().split(' ').next().unwrap().parse().unwrap();
    assert!(next.contains("words moved in the run;"), "{next}");
    assert_eq!(words + count, 30, "{line} / {next}");
    assert_eq!(src, temp_w + words as u32, "{line} / {next}");
}

/// `SYM[i]` where a command wants an address is element i's address, as `&SYM[i]`: `set
/// WW1[1] = 0.5` writes the word after WW1's first (the float array's second element, 0.5
/// in the C40's format: exponent −1, 0xFF000000), `mem WW1[1]` starts there.
#[test]
fn an_indexed_symbol_is_the_elements_address_where_a_command_wants_one() {
    let d = dir("debug-set-element");
    let t = debug(&d, "elem", &lab(&d.join("o")), "ba main\nrun\nset WW1[1] = 0.5\nmem WW1 2 x\nmem WW1[1] 1 x\n? &WW1 x\nquit\n");
    let base = t.lines().find_map(|l| l.strip_prefix("&WW1 = 0x")).map(|h| u32::from_str_radix(h.trim(), 16).unwrap()).expect(&t);
    let row = |a: u32| t.lines().find(|l| l.starts_with(&format!("{a:08x}:"))).unwrap_or_else(|| panic!("no row at {a:08x}: {t}")).to_string();
    let words = |l: &str| l.split(':').nth(1).unwrap().split_whitespace().map(|w| u32::from_str_radix(w.trim_start_matches("0x"), 16).unwrap()).collect::<Vec<_>>();
    assert!(!t.contains("error"), "{t}");
    assert_eq!(words(&row(base))[1], 0xFF00_0000, "{t}");
    assert_eq!(words(&row(base + 1))[0], 0xFF00_0000, "{t}");
}

/// `set` follows the global's C type, as C's assignment does: a whole number given to the
/// float `alpha` is that float (the word 0 would read as 1.0 in the C40's format: 0.0 is
/// 0x80000000, exponent −128), a fraction for the int `counter` is refused, and the echo and
/// `?` show each as its type.
#[test]
fn set_follows_the_globals_c_type() {
    let d = dir("debug-set-typed");
    let t = debug(&d, "set", &lab(&d.join("o")), "ba main\nrun\nset alpha = 0\n? alpha\nset counter = 1.5\nset counter = 7\n? counter\nquit\n");
    assert!(t.contains("<_alpha> = 0x80000000 (0)\n"), "{t}");
    assert!(t.contains("c40> ? alpha\nalpha = 0\n"), "{t}");
    assert!(t.contains("error: `counter` is an integer: 1.5 is not one"), "{t}");
    assert!(t.contains(" = 0x00000007 (7)\n") && t.contains("c40> ? counter\ncounter = 7\n"), "{t}");
    let _ = std::fs::remove_dir_all(&d);
}

/// `? state` of a struct global shows each member by the COFF structure records the
/// compiler writes (floats as floats, ints as ints); a format letter keeps the one word.
/// The seed kernel with one more global, initialized in .cinit (so read after `main`
/// starts): 0.125, -3, {7, 8}.
#[test]
fn eval_shows_a_struct_global_member_by_member() {
    let d = dir("debug-struct");
    let (out, src) = (d.join("K.OUT"), d.join("K.C"));
    let text = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    std::fs::write(&src, text + "\nstruct dbg { float x; int y; unsigned w[2]; } dbgst = { 0.125, -3, { 7, 8 } };\n").unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&c40emu(&["build", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
    let args: Vec<String> = [out.display().to_string(), "--kernel".into(), "sdof".into(), "--no-plots".into(), "--out".into(), d.join("o").display().to_string()].into();
    let t = debug(&d, "struct", &args, "ba main\nrun\n? dbgst\n? dbgst,x\nquit\n");
    let after: Vec<&str> = t.lines().skip_while(|l| *l != "c40> ? dbgst").skip(1).take(4).collect();
    assert_eq!(after, ["dbgst.x = 0.125", "dbgst.y = -3", "dbgst.w[0..2] = 7 8", "c40> ? dbgst,x"], "{t}");
    assert!(t.lines().any(|l| l.starts_with("dbgst = 0x")), "{t}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The lines a command printed in a transcript: after its `c40> CMD` echo, up to the next
/// prompt.
fn after<'a>(t: &'a str, cmd: &str) -> Vec<&'a str> {
    let echo = format!("c40> {cmd}");
    t.lines().skip_while(|l| *l != echo).skip(1).take_while(|l| !l.starts_with("c40> ")).collect()
}

/// Members by path in `?`, `disp`, the watch window and `set`. Values from the program's
/// own initialisers; offsets by hand (struct dbg2: a.g 0, a.n 1, w 2–4, p[0] 5–6, p[1]
/// 7–8, k 9); the words `set` stores in C40 single precision by hand (C4x guide §5.3.3:
/// 0.5 = 2^-1 × 1.0 → exponent −1 = 0xFF, sign 0, fraction 0 → 0xFF000000; 3.0 = 2^1 ×
/// 1.5 → 0x01400000).
#[test]
fn members_by_path_in_eval_disp_watch_and_set() {
    let d = dir("debug-members");
    let (out, src) = (d.join("K.OUT"), d.join("K.C"));
    let text = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let extra = "\nstruct pt { float x; int y; };\nstruct inner { float g; int n; };\n\
        struct dbg2 { struct inner a; float w[3]; struct pt p[2]; unsigned k; } dbgs = { { 0.25, -7 }, { 1.5, -0.03125, 4.0 }, { { 0.5, 1 }, { -2.0, 2 } }, 9 };\n\
        struct pt pts[2] = { { 0.75, 10 }, { -1.25, 11 } };\n";
    std::fs::write(&src, text + extra).unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&c40emu(&["build", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).unwrap();
    let base = c.symbols.iter().find(|s| s.name == "_dbgs").expect("_dbgs").value;
    let args: Vec<String> = [out.display().to_string(), "--kernel".into(), "sdof".into(), "--no-plots".into(), "--out".into(), d.join("o").display().to_string()].into();
    let script = "ba main\nrun\n? dbgs.a.g\n? dbgs.a\n? dbgs.w[2]\n? dbgs.w\n? dbgs.p[1].x\n? pts[1].y\n? pts[0]\n? &dbgs.k,x\n\
        ? dbgs.p[1 + 0].y + 1\n? dbgs.zz\n? dbgs.a.zz\n? pts[2].x\n? pts.x\n? W1.x\n\
        disp dbgs\ndisp dbgs.w\nwa dbgs.a\nwa pts[1].x\nset dbgs.a.g = 0.5\ndbgs.p[0].y = 42\nset dbgs.w[1] = 3\nset dbgs.a.n = 0.5\n? dbgs.a.g,x\nstep\nquit\n";
    let t = debug(&d, "members", &args, script);
    let want: [(&str, &[&str]); 17] = [
        ("? dbgs.a.g", &["dbgs.a.g = 0.25"]),
        ("? dbgs.a", &["dbgs.a.g = 0.25", "dbgs.a.n = -7"]),
        ("? dbgs.w[2]", &["dbgs.w[2] = 4"]),
        ("? dbgs.w", &["dbgs.w[0..3] = 1.5 -0.03125 4"]),
        ("? dbgs.p[1].x", &["dbgs.p[1].x = -2"]),
        ("? pts[1].y", &["pts[1].y = 11"]),
        ("? pts[0]", &["pts[0].x = 0.75", "pts[0].y = 10"]),
        ("? &dbgs.k,x", &[&format!("&dbgs.k = 0x{:08X}", base + 9)]),
        ("? dbgs.p[1 + 0].y + 1", &["dbgs.p[1 + 0].y + 1 = 0x00000003  (d 3, f 1.0000004)"]),
        ("? dbgs.zz", &["error: `dbgs` (struct dbg2) has no member `zz`"]),
        ("? dbgs.a.zz", &["error: `dbgs.a` (struct inner) has no member `zz`"]),
        ("? pts[2].x", &["error: `pts[2]`: index out of bounds (`pts` has 2 elements, 0 to 1)"]),
        ("? pts.x", &["error: `pts` is an array of 2: it has no member `x`"]),
        ("? W1.x", &["error: `W1` is not a struct or union: no member `x`"]),
        ("wa dbgs.a", &["  [1] dbgs.a.g = 0.25", "  [1] dbgs.a.n = -7"]),
        ("set dbgs.a.g = 0.5", &[&format!("{:08x} <_dbgs> = 0xFF000000 (0.5)", base)]),
        ("set dbgs.w[1] = 3", &[&format!("{:08x} <_dbgs+3> = 0x01400000 (3)", base + 3)]),
    ];
    for (cmd, lines) in want {
        assert_eq!(after(&t, cmd), lines, "{cmd}:\n{t}");
    }
    assert_eq!(
        after(&t, "disp dbgs"),
        [
            format!("dbgs at {base:08x} <_dbgs>, struct dbg2, 10 words:").as_str(),
            "  dbgs.a.g = 0.25",
            "  dbgs.a.n = -7",
            "  dbgs.w[0..3] = 1.5 -0.03125 4",
            "  dbgs.p[0].x = 0.5",
            "  dbgs.p[0].y = 1",
            "  dbgs.p[1].x = -2",
            "  dbgs.p[1].y = 2",
            "  dbgs.k = 9",
        ],
        "{t}"
    );
    assert_eq!(after(&t, "disp dbgs.w")[1..], ["  dbgs.w[0..3] = 1.5 -0.03125 4"], "{t}");
    assert_eq!(after(&t, "dbgs.p[0].y = 42"), [format!("{:08x} <_dbgs+6> = 0x0000002A (42)", base + 6)], "{t}");
    assert_eq!(after(&t, "set dbgs.a.n = 0.5"), ["error: `dbgs.a.n` is an integer: 0.5 is not one (give a whole number)"], "{t}");
    assert_eq!(after(&t, "? dbgs.a.g,x"), ["dbgs.a.g = 0xFF000000"], "{t}");
    // the watch window at the next stop: the member that `set` changed, by path
    let stop = after(&t, "step");
    assert!(stop.ends_with(&["  [1] dbgs.a.g = 0.5", "  [1] dbgs.a.n = -7", "  [2] pts[1].x = -1.25"]), "{t}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A `build -g` kernel: the parameters and locals of the function the PC is in, by name
/// (C_ARG/C_AUTO at AR3 + offset; at the function's first instruction the frame pointer
/// the prologue is about to set). Values by hand from the C: probe(3, 0.5, &ptv) with
/// ptv = { 0.75, 4 }: t = 3 × 2 = 6, loc.x = 0.5 + 1.5 = 2, loc.y = ptv.y = 4; q = the
/// address of `_ptv` in the COFF.
#[test]
fn parameters_and_locals_of_a_minus_g_build_by_name() {
    let d = dir("debug-locals");
    let (out, src) = (d.join("P.OUT"), d.join("P.C"));
    let text = std::fs::read_to_string(root().join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let defs = "struct dpt { float x; int y; };\nstruct dpt ptv = { 0.75, 4 };\nint probe_out;\n\
        int probe(int a, float b, struct dpt *q)\n{\n    int t;\n    struct dpt loc;\n    t = a * 2;\n\
        loc.x = b + 1.5;\n    loc.y = q->y;\n    return t + loc.y;\n}\n";
    assert!(text.contains("void main(void)\n{") && text.contains("index=0;\n\nasm("));
    let text = text.replacen("void main(void)\n{", &format!("{defs}void main(void)\n{{"), 1).replacen("index=0;\n\nasm(", "index=0;\nprobe_out = probe(3, 0.5, &ptv);\n\nasm(", 1);
    let line = text.lines().position(|l| l.trim() == "return t + loc.y;").unwrap() + 1;
    std::fs::write(&src, &text).unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&c40emu(&["build", "-g", &src.display().to_string(), "--cmd", &cmd.display().to_string(), "-o", &out.display().to_string()]));
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).unwrap();
    let ptv = c.symbols.iter().find(|s| s.name == "_ptv").expect("_ptv").value;
    let args: Vec<String> = [out.display().to_string(), "--kernel".into(), "sdof".into(), "--no-plots".into(), "--out".into(), d.join("o").display().to_string()].into();
    let script = format!("ba probe\nrun\n? a\n? b\n? q,u\nba P.C:{line}\nrun\n? t\n? loc.x\n? loc\nset t = 7\n? t\n? loc.z\nquit\n");
    let t = debug(&d, "locals", &args, &script);
    let q = format!("q = {ptv}");
    let want: [(&str, &[&str]); 8] = [
        ("? a", &["a = 3"]),
        ("? b", &["b = 0.5"]),
        ("? q,u", &[q.as_str()]),
        ("? t", &["t = 6"]),
        ("? loc.x", &["loc.x = 2"]),
        ("? loc", &["loc.x = 2", "loc.y = 4"]),
        ("set t = 7", &[]),
        ("? loc.z", &["error: `loc` (struct dpt) has no member `z`"]),
    ];
    for (cmd, lines) in want {
        if !lines.is_empty() {
            assert_eq!(after(&t, cmd), lines, "{cmd}:\n{t}");
        }
    }
    assert!(after(&t, "set t = 7")[0].ends_with("= 0x00000007 (7)"), "{t}");
    let second = t.lines().skip_while(|l| *l != "c40> ? t").nth(1);
    assert_eq!(second, Some("t = 6"), "{t}");
    assert_eq!(t.lines().filter(|l| *l == "t = 7").count(), 1, "{t}");
    let _ = std::fs::remove_dir_all(&d);
}
