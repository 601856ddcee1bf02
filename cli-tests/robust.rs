//! Issue #20, the toolchain readers: every reader of `c40emu` (asm, cc, link's .cmd files,
//! objdump's COFF and .lib, dis' hex words) under a memory cap (RLIMIT_AS = 1 GiB, set in
//! the child with setrlimit) and a time cap (20 s per run): no abort, no signal, no panic,
//! every error a `c40emu:` message. First the defects of the issue, each a test that failed
//! before its fix (abort 134, gigabytes, minutes, or a wrong message); then generated and
//! mutated inputs from a fixed seed (`robustness_suite`: 1500 runs, ≈ 45 s; `C40_ROBUST_RUNS=N` for more).
//! A longer campaign with other inputs: `C40_ROBUST_SEED=HEX|DEC` is mixed into the fixed
//! seed of both suites (unset, the default run is unchanged), e.g.
//! `C40_ROBUST_SEED=1 C40_ROBUST_RUNS=6000 cargo test --release --test cli robust::robustness_suite -- --nocapture`
//! and `C40_ROBUST_SEED=1 C40_ROBUST_RUN_RUNS=1200 … robust::run_robustness_suite`; a failure
//! names its run number and the seed. `C40_ROBUST_LOG=FILE` appends every run's messages
//! to FILE, for reading them. The tests are here (their names are `asm::robust::NAME`); what
//! they share is beside them: `robust/caps.rs` runs `c40emu` under the caps and judges the
//! outcome, `robust/inputs.rs` makes the suites' inputs.

use std::path::Path;
use std::time::{Duration, Instant};

#[path = "robust/caps.rs"]
mod caps;
#[path = "robust/inputs.rs"]
mod inputs;

use caps::{capped, clean, dir, log_messages, rejected, rejected_up_front, run, waited_as_asked, Outcome, TIME_CAP};
use inputs::{generated, mutate, run_args, run_seeds, seed_note, seeds, suite_seed, wav, Rng};

// --------------------------------------------------------------------- the defects

#[test]
fn defect1_flat_40000_term_expressions_are_an_error_not_an_abort() {
    let d = dir("d1");
    let sum = vec!["1"; 40_000].join("+");
    for (k, line) in [format!("\tldi {sum},r0"), format!("\t.word {sum}"), format!("\t.space {sum}"), format!("\t.if {sum}\n\t.endif")]
        .iter()
        .enumerate()
    {
        let f = format!("e{k}.asm");
        std::fs::write(d.join(&f), format!("\t.text\n{line}\n")).unwrap();
        let o = capped(&d, &["asm", &f], None);
        rejected(&o, "expression too long", line.split_whitespace().next().unwrap());
    }
    // 1000 operators still assemble.
    std::fs::write(d.join("ok.asm"), format!("\t.text\n\tldi {},r0\n", vec!["1"; 1001].join("+"))).unwrap();
    let o = capped(&d, &["asm", "ok.asm"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

#[test]
fn defect2_readers_of_endless_inputs_stop_at_their_limits() {
    let d = dir("d2");
    let o = capped(&d, &["dis", "/dev/zero"], None);
    rejected(&o, "64 MiB", "dis /dev/zero");
    let o = capped(&d, &["dis", "-"], Some(&vec![b'0'; 70 << 20]));
    rejected(&o, "64 MiB", "dis < 70 MiB");
    std::fs::write(d.join("inc.asm"), "\t.include \"/dev/zero\"\n").unwrap();
    let o = capped(&d, &["asm", "inc.asm"], None);
    rejected(&o, "64 MiB", ".include /dev/zero");
    for args in [&["objdump", "-h", "/dev/zero"][..], &["asm", "/dev/zero"], &["cc", "/dev/zero"], &["exec", "/dev/zero"]] {
        let o = capped(&d, args, None);
        rejected(&o, "64 MiB", args[0]);
    }
    // cc: F(F(…)) 100,000 deep.
    std::fs::write(d.join("ff.c"), format!("#define F(x) x\nint a = {}1{};\n", "F(".repeat(100_000), ")".repeat(100_000))).unwrap();
    let o = capped(&d, &["cc", "ff.c"], None);
    rejected(&o, "nested too deeply", "F(F(…))");
}

#[test]
fn defect2_dump_counts_are_bounded_and_inside_memory() {
    let d = dir("d2b");
    std::fs::write(d.join("p.asm"), "\t.global start\n\t.text\nstart:\tbr start\n\t.data\nv:\t.word 7\n").unwrap();
    std::fs::write(d.join("p.cmd"), "-e start\n-o p.out\np.obj\nMEMORY { E0: o = 300000h l = 100h  E2: o = 80000000h l = 100h }\nSECTIONS { .text : {} > E2  .data : {} > E0 }\n").unwrap();
    assert_eq!(capped(&d, &["asm", "p.asm"], None).code, Some(0));
    let o = capped(&d, &["link", "p.cmd"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let o = capped(&d, &["exec", "p.out", "--dump", "v:100000000"], None);
    rejected(&o, "more than 65536", "dump count");
    // ERAM0 on the TIM-40 is 64K words from 0x300000: 0x10001 words from v run past it.
    let o = capped(&d, &["exec", "p.out", "--max-cycles", "10", "--dump", "v:65536"], None);
    clean(&o, "dump inside");
    let o = capped(&d, &["exec", "p.out", "--max-cycles", "10", "--dump", "v:4"], None);
    assert!(o.stdout.contains("v[0..4] = 7 "), "{}", o.stdout);
}

#[test]
fn defect3_many_sections_and_chained_defines_end_quickly() {
    let d = dir("d3");
    let src: String = (0..66_000).map(|i| format!("\t.sect \"s{i}\"\n\t.word {i}\n")).collect();
    std::fs::write(d.join("s.asm"), src).unwrap();
    let o = capped(&d, &["asm", "s.asm"], None);
    rejected(&o, "65535", "66,000 sections");
    assert!(o.elapsed < Duration::from_secs(10), "{:?}", o.elapsed);
    let mut c = String::from("#define A0 1\n");
    for i in 1..=100_000 {
        c.push_str(&format!("#define A{i} A{}+1\n", i - 1));
    }
    c.push_str("int a = A100000;\n");
    std::fs::write(d.join("c.c"), c).unwrap();
    let o = capped(&d, &["cc", "c.c"], None);
    rejected(&o, "nested more than 4096", "chained #defines");
    assert!(o.elapsed < Duration::from_secs(10), "{:?}", o.elapsed);
}

#[test]
fn defect7_the_same_trace_file_twice_is_an_error_up_front() {
    let d = dir("d7");
    std::fs::write(d.join("p.asm"), "\t.global start\n\t.text\nstart:\tbr start\n").unwrap();
    std::fs::write(d.join("p.cmd"), "-e start\n-o p.out\np.obj\nMEMORY { E2: o = 80000000h l = 100h }\nSECTIONS { .text : {} > E2 }\n").unwrap();
    assert_eq!(capped(&d, &["asm", "p.asm"], None).code, Some(0));
    assert_eq!(capped(&d, &["link", "p.cmd"], None).code, Some(0));
    let o = capped(&d, &["exec", "p.out", "--trace", "same.txt", "--trace", "./same.txt"], None);
    rejected(&o, "the same file as --trace same.txt", "--trace twice");
    assert!(!d.join("same.txt").exists(), "nothing written before the error");
    let o = capped(&d, &["exec", "p.out", "--trace", "a.json", "--budget-report", "a.json"], None);
    rejected(&o, "the same file", "--trace and --budget-report");
}

#[test]
fn defect8_long_sums_and_else_if_chains_compile() {
    let d = dir("d8");
    std::fs::write(d.join("s.c"), format!("int f(int x) {{ return {}; }}\n", vec!["x"; 250].join("+"))).unwrap();
    let o = capped(&d, &["cc", "s.c"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let chain: String = (1..=300).map(|i| format!(" else if (x == {i}) return {i};\n")).collect();
    std::fs::write(d.join("e.c"), format!("int f(int x) {{ if (x == 0) return 0;\n{chain} return -1; }}\n")).unwrap();
    let o = capped(&d, &["cc", "e.c"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // Real nesting still has its limit, with its own message.
    std::fs::write(d.join("p.c"), format!("int a = {}1{};\n", "(".repeat(300), ")".repeat(300))).unwrap();
    rejected(&capped(&d, &["cc", "p.c"], None), "nested too deeply", "300 parentheses");
}

#[test]
fn defect10_objdump_lists_library_members() {
    let d = dir("d10");
    assert_eq!(capped(&d, &["lib", "--out", "."], None).code, Some(0));
    let o = capped(&d, &["objdump", "-t", "rts40.lib"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.starts_with("In archive rts40.lib: 5 members"), "{}", &o.stdout[..200.min(o.stdout.len())]);
    for m in ["boot.obj", "divf.obj", "divi.obj", "sqrt.obj", "fabs.obj"] {
        assert!(o.stdout.contains(&format!("{m} (in rts40.lib):")), "{m}");
    }
    // A truncated library: a message naming the file, not a library's error text.
    let b = std::fs::read(d.join("rts40.lib")).unwrap();
    std::fs::write(d.join("cut.lib"), &b[..b.len() / 2]).unwrap();
    let o = capped(&d, &["objdump", "-h", "cut.lib"], None);
    clean(&o, "cut.lib");
    assert_eq!(o.code, Some(1));
    assert!(o.stderr.contains("cut.lib"), "{}", o.stderr);
}

// --------------------------------------------------------------------- the run side

#[test]
fn defect1b_50000_beam_modes_are_an_error_naming_the_key() {
    let d = dir("d1b");
    let mode = r#"{"freq_hz":11,"zeta":0.01,"shape":[1,1]}"#;
    let modes = vec![mode; 50_000].join(",");
    std::fs::write(d.join("m.json"), format!(r#"{{"structure":{{"kind":"beam","modes":[{modes}]}}}}"#)).unwrap();
    let o = run(&d, &["--bench-config", "m.json"]);
    rejected_up_front(&o, "`structure.modes` = a list of 50000: must be 1 to 64 modes", "50,000 modes");
    let few = vec![mode; 1000].join(",");
    let o = run(&d, &["--bench-set", &format!("structure.modes=[{few}]")]);
    rejected_up_front(&o, "must be 1 to 64 modes", "1,000 modes by --bench-set");
    // Counts and sizes of the JSON itself: a 5 MiB file is refused unread.
    std::fs::write(d.join("huge.json"), vec![b' '; 5 << 20]).unwrap();
    rejected_up_front(&run(&d, &["--bench-config", "huge.json"]), "larger than 4 MiB", "5 MiB JSON");
}

#[test]
fn defect4_bad_numbers_non_objects_and_other_hardware_are_rejected() {
    let d = dir("d4");
    for (opt, v) in [("--seconds", "nan"), ("--seconds", "inf"), ("--seconds", "-1"), ("--seconds", "0"), ("--adc-lag", "nan"), ("--adc-lag", "-0.5"), ("--adc-lag", "1e9"), ("--record-s", "inf"), ("--record-s", "-1")] {
        let o = run(&d, &[opt, v]);
        rejected_up_front(&o, &format!("{opt} "), &format!("{opt} {v}"));
        assert!(o.stderr.contains("must be a number in"), "{opt} {v}: {}", o.stderr);
        assert!(!o.stderr.contains("tip:"), "clap's tip instead of the range: {}", o.stderr);
    }
    std::fs::write(d.join("arr.json"), "[]").unwrap();
    rejected_up_front(&run(&d, &["--bench-config", "arr.json"]), "must be a JSON object", "[]");
    std::fs::write(d.join("s.json"), r#"{"sensors": []}"#).unwrap();
    rejected_up_front(&run(&d, &["--bench-config", "s.json"]), "`sensors` is an object here, not a list", "sensors: []");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = std::fs::read_to_string(root.join("loader/netapi/netapi.cfg")).unwrap();
    let line = cfg.lines().position(|l| l.contains("Clock_Speed")).unwrap() + 1;
    std::fs::write(d.join("c40.cfg"), cfg.replace("Clock_Speed: 50", "Clock_Speed: 40")).unwrap();
    rejected_up_front(&run(&d, &["--netapi-cfg", "c40.cfg"]), &format!("c40.cfg:{line}:22: Clock_Speed 40 MHz"), "Clock_Speed 40");
    let line = cfg.lines().position(|l| l.contains("Processor_Type")).unwrap() + 1;
    std::fs::write(d.join("z80.cfg"), cfg.replace("Processor_Type: C40", "Processor_Type: Z80")).unwrap();
    rejected_up_front(&run(&d, &["--netapi-cfg", "z80.cfg"]), &format!("z80.cfg:{line}:25: Processor_Type `Z80`"), "Z80");
}

#[test]
fn defect5_bad_bench_values_recordings_and_record_paths_fail_before_the_run() {
    let d = dir("d5");
    for (set, key) in [
        ("excitation.force_rms_n=-1", "`excitation.force_rms_n` = -1: must be in [0, 10000] N"),
        ("excitation.cutoff_hz=9000", "`excitation.cutoff_hz` = 9000: must be > 0 and below the internal Nyquist frequency 8000 Hz"),
        ("excitation.filter_order=0", "`excitation.filter_order` = 0: must be 1..=10"),
        ("oversample=0", "`oversample` = 0: must be 1..=64"),
        ("oversample=-1", "`oversample`: invalid value: integer `-1`, expected u32"),
        ("sensors.noise_rms_v=[-1,0]", "`sensors.noise_rms_v.0` = -1"),
        ("structure.modes.0.zeta=2", "`structure.modes.0.zeta` = 2: must be in (0, 1)"),
    ] {
        rejected_up_front(&run(&d, &["--bench-set", set]), key, set);
    }
    std::fs::write(d.join("r8k.wav"), wav(8000, 100)).unwrap();
    rejected_up_front(&run(&d, &["--input", "r8k.wav"]), "r8k.wav: recorded at 8000 Hz but the DM samples at 4000 Hz", "8 kHz WAV");
    let mut cut = wav(4000, 100);
    cut.truncate(30);
    std::fs::write(d.join("cut.wav"), cut).unwrap();
    let o = run(&d, &["--input", "cut.wav"]);
    rejected_up_front(&o, "cut.wav: not a readable WAV file: the file ends before its header", "truncated WAV");
    assert!(!o.stderr.contains("Failed to read enough bytes"), "{}", o.stderr);
    std::fs::write(d.join("afile"), "x").unwrap();
    rejected_up_front(&run(&d, &["--record-adc", "afile/rec.csv"]), "--record-adc afile/rec.csv: afile is not a directory", "record path");
    rejected_up_front(&run(&d, &["--record-adc", "/proc/rec.wav"]), "--record-adc /proc/rec.wav: cannot create files in /proc", "record in /proc");
}

/// A recording shorter than the seed kernel's record is refused before the run, naming
/// `--input`, both durations and a `--points` that fits; one exactly as long as the record
/// runs to the end (what the DM converts while the host reads, with the kernel's interrupts
/// off, is never read).
#[test]
fn defect5_a_recording_shorter_than_the_record_is_refused_before_the_run() {
    let d = dir("d5-short");
    // C40SDOF.C as `--input` runs it: BUF_SIZE 3000 points, one per `counter == 12` samples
    // at the 4 kHz DM; the DM's default 1 s calibration delay delivers zero frames at the
    // sample rate, the ones 1, 2, … periods before sample 0 that fall after the start:
    // ⌈1 s · 4000 Hz⌉ − 1 of them, before the recording's frame 0.
    let (points, spp, rate) = (3000u64, 12u64, 4000u64);
    let calibration = rate - 1;
    let need = points * spp - calibration;
    std::fs::write(d.join("short.wav"), wav(rate as u32, 8000)).unwrap();
    let o = run(&d, &["--input", "short.wav"]);
    let fit = (8000 + calibration) / spp;
    rejected_up_front(&o, "--input short.wav: the recording is 8000 frames (2.000 s at the DM's 4000 Hz)", "8000 frames");
    let want = format!("record of 3000 points needs {need} ({:.3} s: 3000 points × 12 samples, less the {calibration} zero frames", need as f64 / rate as f64);
    assert!(o.stderr.contains(&want), "{want}\n{}", o.stderr);
    assert!(o.stderr.contains(&format!("give --points {fit} or fewer")) && o.stderr.contains("--input-end zero"), "{}", o.stderr);
    // One frame short of the record: refused; without calibration frames all 36000 count.
    std::fs::write(d.join("one-short.wav"), wav(rate as u32, need as u32 - 1)).unwrap();
    rejected_up_front(&run(&d, &["--input", "one-short.wav"]), &format!("needs {need} "), "one frame short");
    std::fs::write(d.join("exact.wav"), wav(rate as u32, need as u32)).unwrap();
    let o = run(&d, &["--input", "exact.wav", "--adc-lag-frames", "none"]);
    rejected_up_front(&o, &format!("needs {} ({:.3} s: 3000 points × 12 samples)", points * spp, (points * spp) as f64 / rate as f64), "no calibration frames");
    // Exactly the record: the run completes, and says the kernel read none of the 0 V tail.
    let o = run(&d, &["--input", "exact.wav", "--out", "exact"]);
    assert_eq!(o.code, Some(0), "{}\n{}", o.stdout, o.stderr);
    assert!(o.stdout.contains("Data has been successfully received"), "{}", o.stdout);
    assert!(o.stdout.contains(", 0 of them read by the kernel"), "{}", o.stdout);
}

#[test]
fn defect5_a_record_too_short_for_the_spectra_is_refused_before_the_run() {
    let d = dir("d5-spectra");
    // C40SDOF.C: a point per 12 samples of the 4 kHz DM, the kernel's rate 4000/12 Hz; the
    // 1 s calibration delay's 4000 − 1 zero frames come first and are not captured. The
    // spectra (Welch) need 16 kernel samples: 16·12 + 3999 = 4191 frames, ⌈4191/12⌉ = 350
    // points. 200 points end inside the calibration delay.
    let (spp, calibration, min) = (12u64, 3999u64, 16u64);
    let points = (min * spp + calibration).div_ceil(spp);
    for (opt, args) in [
        ("--spectrum", vec!["--kernel", "sdof", "--points", "200", "--spectrum"]),
        ("--record-adc", vec!["--kernel", "sdof", "--points", "200", "--record-adc", "x.wav"]),
    ] {
        let o = run(&d, &args);
        rejected_up_front(&o, opt, opt);
        assert!(o.stderr.contains("holds 0 kernel samples") && o.stderr.contains(&format!("give --points {points} or more")), "{}", o.stderr);
        assert!(!d.join("x.wav").exists(), "nothing written");
    }
    let below = (points - 1).to_string();
    rejected_up_front(&run(&d, &["--kernel", "sdof", "--points", &below, "--spectrum"]), "holds 15 kernel samples", "one point short");
    let at = points.to_string();
    let o = run(&d, &["--kernel", "sdof", "--points", &at, "--spectrum", "--out", "ok"]);
    assert_eq!(o.code, Some(0), "{}\n{}", o.stdout, o.stderr);
    assert!(d.join("ok/spectrum.csv").is_file(), "{}", o.stdout);
}

#[test]
fn defect6_output_paths_are_checked_first_and_a_failed_run_leaves_nothing() {
    let d = dir("d6");
    std::fs::write(d.join("afile"), "x").unwrap();
    for (args, msg) in [
        (vec!["--out", "/proc/x"], "--out /proc/x: cannot create files in /proc"),
        (vec!["--out", "afile"], "--out afile: exists and is not a directory"),
        (vec!["--out", "afile/sub"], "--out afile/sub: afile is not a directory"),
        (vec!["--budget-report", "afile/b.json"], "--budget-report afile/b.json"),
        (vec!["--budget-report", "/proc/b.txt"], "--budget-report /proc/b.txt"),
        (vec!["--trace", "/proc/t.txt"], "--trace /proc/t.txt"),
    ] {
        rejected_up_front(&run(&d, &args), msg, msg);
    }
    // A run that fails while it runs (a kernel reading an unmapped address): --out keeps
    // what it had, and no staging directory or half-written file is left.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    std::fs::write(d.join("BAD.C"), src.replacen("dummy = *DM1_RESET;", "dummy = *DM1_RESET; dummy = *((volatile long *) 0xB0000000);", 1)).unwrap();
    std::fs::copy(root.join("isr-kernel/cmd/C40SDOF.CMD"), d.join("C40SDOF.CMD")).unwrap();
    assert_eq!(capped(&d, &["build", "BAD.C", "--cmd", "C40SDOF.CMD", "-o", "BAD.OUT"], None).code, Some(0));
    std::fs::create_dir(d.join("o")).unwrap();
    std::fs::write(d.join("o/old.txt"), "old").unwrap();
    let before: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    let o = run(&d, &["BAD.OUT", "--out", "o", "--budget-report", "o/b.json", "--trace", "t.jsonl", "--trace-filter", "cycles=0..1000"]);
    rejected(&o, "unmapped address", "a failing run");
    let after: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(before.len(), after.len(), "{before:?} → {after:?}");
    let inside: Vec<_> = std::fs::read_dir(d.join("o")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(inside, ["old.txt"]);
}

#[test]
fn defect9_exec_ends_by_default_and_a_silent_kernel_is_named_while_waited_for() {
    let d = dir("d9");
    std::fs::write(d.join("p.asm"), "\t.global start\n\t.text\nstart:\tldi 0,r0\nl:\taddi 1,r0\n\tbr l\n").unwrap();
    std::fs::write(d.join("p.cmd"), "-e start\n-o p.out\np.obj\nMEMORY { E2: o = 80000000h l = 100h }\nSECTIONS { .text : {} > E2 }\n").unwrap();
    assert_eq!(capped(&d, &["asm", "p.asm"], None).code, Some(0));
    assert_eq!(capped(&d, &["link", "p.cmd"], None).code, Some(0));
    let o = capped(&d, &["exec", "p.out"], None);
    rejected(&o, "stopped at the cycle limit (2500000", "exec spin");
    assert!(o.stderr.contains("(the default --max-cycles, 10 s emulated; a larger --max-cycles N, or 0 for none, runs longer)"), "{}", o.stderr);
    let o = capped(&d, &["exec", "--help"], None);
    assert!(o.stdout.contains("Default 250000000 (10 s") && o.stdout.contains("[default: 250000000]"), "{}", o.stdout);
    // A kernel that never sends: the host gives up after the record's time + 25 % + 5 s
    // (9 s → 16.25 s), and says on the way what it waits for.
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    std::fs::write(d.join("MUTE.C"), src.replacen("dummy = *DM1_RESET;", "dummy = *DM1_RESET; while(1) dummy = 0;", 1)).unwrap();
    std::fs::copy(root.join("isr-kernel/cmd/C40SDOF.CMD"), d.join("C40SDOF.CMD")).unwrap();
    assert_eq!(capped(&d, &["build", "MUTE.C", "--cmd", "C40SDOF.CMD", "-o", "MUTE.OUT"], None).code, Some(0));
    let o = run(&d, &["MUTE.OUT"]);
    rejected(&o, "within 16.25 s of emulated time", "a mute kernel");
    assert!(o.stderr.contains("run: still waiting for Read_LIA_Words_32 of w (TempW): 1 word on comm port 1: 10."), "{}", o.stderr);
    assert!(o.stderr.contains("the host gives up at 16.2 s (--seconds)"), "{}", o.stderr);
}

#[test]
fn defect10_messages_state_ranges_and_name_files() {
    let d = dir("d10r");
    let o = capped(&d, &["run", "--help"], None);
    assert!(o.stdout.contains("N is 1..=4000 (fs 4000 Hz down to 1 Hz)"), "--decimate's range: {}", o.stdout);
    rejected_up_front(&run(&d, &["--decimate", "4001"]), "--decimate 4001: must be 1..=4000", "decimate");
    rejected_up_front(&run(&d, &["--points", "20000"]), "--points 20000: must be 2..=10000", "points");
    rejected_up_front(&run(&d, &["--input", "none.wav"]), "none.wav: no such file", "missing WAV");
    std::fs::write(d.join("junk.wav"), b"RIFF\x10\x00\x00\x00JUNKjunkjunkjunk").unwrap();
    let o = run(&d, &["--input", "junk.wav"]);
    rejected_up_front(&o, "junk.wav: not a readable WAV file: the file is not a valid WAV file", "junk WAV");
}

// --------------------------------------------------------------------- session 9's cases

/// A debugger script line of 100 000 `(` (or `[`) used to overflow the main thread's stack
/// (abort 134): nesting through parentheses and brackets restarted the depth count.
#[test]
fn robust9_deep_debugger_expressions_are_an_error_not_a_stack_overflow() {
    let d = dir("r9dbg");
    let script = format!("? {}1{}\n? W1{}{}\n? 1+2\nquit\n", "(".repeat(100_000), ")".repeat(100_000), "[W1".repeat(50_000), "]".repeat(50_000));
    std::fs::write(d.join("deep.txt"), script).unwrap();
    let o = capped(&d, &["debug", "--kernel", "sdof", "--script", "deep.txt", "--batch", "--no-plots", "--no-progress", "--points", "40", "--out", "o"], None);
    clean(&o, "debug deep.txt");
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(o.stdout.matches("nested too deeply (more than 200 levels)").count(), 2, "{}", &o.stdout[o.stdout.len().saturating_sub(2000)..]);
    // The session went on after the errors.
    assert!(o.stdout.contains("1+2 = 0x00000003"), "{}", &o.stdout[o.stdout.len().saturating_sub(2000)..]);
}

/// `--axis seed=i64::MIN..i64::MAX` wrapped the size check and panicked ("capacity
/// overflow", exit 101); `--jobs 100000` spent minutes starting threads.
#[test]
fn robust9_sweep_ranges_and_jobs_are_bounded() {
    let d = dir("r9sweep");
    let o = capped(&d, &["sweep", "--axis", "seed=-9223372036854775808..9223372036854775807", "--out", "sw", "--no-plots", "--no-progress"], None);
    rejected(&o, "too many values", "full i64 range");
    for args in [&["sweep", "--axis", "seed=1..2", "--jobs", "100000", "--out", "sw"][..], &["reproduce", "ch3", "--jobs", "100000", "--out", "rp"]] {
        let o = capped(&d, args, None);
        rejected(&o, "--jobs 100000: 1 to 1024", args[0]);
    }
    // TOML's nan became JSON's null, i.e. the default: the run went ahead.
    std::fs::write(d.join("nan.toml"), "[base]\nseconds = nan\n[axes]\nseed = [1]\n").unwrap();
    let o = capped(&d, &["sweep", "nan.toml", "--out", "sw", "--no-plots", "--no-progress"], None);
    rejected(&o, "nan.toml:2:11: `base.seconds` = nan: not a finite number", "seconds = nan");
    assert!(!d.join("sw").exists() && !d.join("rp").exists(), "nothing written");
}

/// `--probe-at 0xFFFFFFFF` (no code there) ran and wrote an empty probes.csv, `--probe
/// e[4000000000]` probed a word outside the program; `--fs 1e308` ran at "the nearest"
/// rate, 4 kHz, and `--fs 100000` at 48 kHz until the DSP faulted: all refused up front
/// now. Large numbers are shown in exponent form, not as 309 digits.
#[test]
fn robust9_probe_addresses_rates_and_huge_numbers_are_refused_before_the_run() {
    let d = dir("r9probe");
    let base = ["--kernel", "sdof", "--points", "40", "--adc-lag", "0.01", "--out", "o"];
    let with = |extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend_from_slice(extra);
        run(&d, &a)
    };
    rejected_up_front(&with(&["--probe", "e", "--probe-at", "0xFFFFFFFF"]), "--probe-at 0xFFFFFFFF: PC 0xFFFFFFFF is in no loaded section", "probe-at");
    rejected_up_front(&with(&["--probe", "e[4000000000]"]), "is in no section of the executable", "probe index");
    for fs in ["1e308", "100000", "0.5", "1e-300"] {
        rejected_up_front(&with(&["--fs", fs]), "outside 1..48000 Hz", fs);
    }
    rejected_up_front(&with(&["--fs", "-5"]), "--fs -5: must be a positive rate", "negative fs");
    let o = with(&["--seconds", "1e308"]);
    rejected_up_front(&o, "--seconds 1e308: must be a number in (0, 1000000] s", "seconds");
    let o = with(&["--bench-set", "excitation.force_rms_n=1e308"]);
    rejected_up_front(&o, "`excitation.force_rms_n` = 1e308: must be in [0, 10000] N", "bench value");
    assert!(!d.join("o").exists(), "a refused run wrote its --out");
}

/// 1 M instruction lines (16 MB, under the 64 MiB input limit) took about 1 GB and
/// aborted under the suite's 1 GiB cap (3 M lines: 3 GB, 48 s); 8 M `.word` items (21 MB)
/// took 980 MB. Now at most 256 Ki words of instructions and data per file, an error past it.
#[test]
fn robust9_the_assembler_keeps_a_bounded_number_of_words() {
    let d = dir("r9asm");
    let mut big = String::from("\t.text\n");
    for _ in 0..300_000 {
        big.push_str("\taddi3 r1,r2,r3\n");
    }
    std::fs::write(d.join("big.asm"), &big).unwrap();
    let o = capped(&d, &["asm", "big.asm", "-o", "big.obj"], None);
    rejected(&o, "big.asm:262146:1: error: more than 262144 words of instructions and data in one file", "300 000 lines");
    assert_eq!(o.stderr.matches("error:").count(), 1, "one error, not one per line: {}", &o.stderr[..o.stderr.len().min(2000)]);
    let words = format!("\t.data\n{}", format!("\t.word {}\n", vec!["1"; 10].join(",")).repeat(30_000));
    std::fs::write(d.join("words.asm"), &words).unwrap();
    rejected(&capped(&d, &["asm", "words.asm", "-o", "words.obj"], None), "more than 262144 words", "300 000 .word items");
    // 262144 words still assemble.
    std::fs::write(d.join("ok.asm"), format!("\t.text\n{}", "\tnop\n".repeat(1 << 18))).unwrap();
    let o = capped(&d, &["asm", "ok.asm", "-o", "ok.obj"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(!d.join("big.obj").exists() && !d.join("words.obj").exists());
}

/// TI's macro language (`.macro`, `.loop`): a macro that calls itself, twice per expansion
/// (2^32 calls), a `.loop` of 10^9 and nested loops of 65536 each are errors with a message,
/// quickly and inside the memory cap, never a hang.
#[test]
fn robust10_the_macro_language_is_bounded() {
    let d = dir("r10mac");
    for (k, (src, msg)) in [
        ("R\t.macro\n\tR\n\tR\n\t.endm\n\tR\n", "nested more than 32 deep"),
        ("\t.loop 1000000000\n\tnop\n\t.endloop\n", "m1.asm:1:8: error: `.loop` count 1000000000 is outside 0..65536"),
        ("\t.loop 65536\n\t.loop 65536\n\tnop\n\t.endloop\n\t.endloop\n", "macro and .loop expansion passes 1048576 lines"),
    ]
    .iter()
    .enumerate()
    {
        let f = format!("m{k}.asm");
        std::fs::write(d.join(&f), src).unwrap();
        let o = capped(&d, &["asm", &f, "-o", "m.obj"], None);
        rejected(&o, msg, src);
        assert!(o.elapsed < Duration::from_secs(20), "{src}: {:?}", o.elapsed);
    }
    assert!(!d.join("m.obj").exists());
}

/// `c40emu run --fs 64` (the kernel not named) took the first-hour default's --decimate 40
/// and was refused with "decimate and fs exclude each other", options never given.
#[test]
fn robust9_fs_alone_leaves_the_first_hour_defaults() {
    let d = dir("r9fs");
    let o = run(&d, &["--fs", "64", "--points", "40", "--adc-lag", "0.01", "--out", "o", "--dump-config", "-"]);
    clean(&o, "--fs 64");
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let j: serde_json::Value = serde_json::from_str(&o.stdout).expect("--dump-config - prints JSON");
    assert_eq!(j["fs"], 64.0);
    assert_eq!(j["decimate"], serde_json::Value::Null);
    assert_eq!(j["bench_set"], serde_json::json!([]));
}

// --------------------------------------------------------------------- session 10's cases

/// A `--config` file with keys that exclude each other was refused without its name; now
/// at the key's line and column, before anything is built.
#[test]
fn robust10_config_conflicts_name_the_file_and_key() {
    let d = dir("r10cfg");
    for (text, want) in [
        ("{\n  \"decimate\": 10,\n  \"fs\": 100\n}\n", "c.json:3:3: `decimate` and `fs` (--decimate, --fs) exclude each other"),
        ("{\"points\": 40,\n\"record_s\": 1}", "c.json:2:1: `points` and `record_s` (--points, --record-s) exclude each other"),
        ("{\"file\": \"k.out\", \"points\": 40}", "c.json:1:19: `points` (--points) needs an embedded kernel, not a `file` (FILE)"),
        ("{\"input\": {\"file\": \"r.wav\"},\n \"seed\": 3}", "c.json:2:2: `input` (--input) replaces the bench: `seed` (--seed) does not apply"),
    ] {
        std::fs::write(d.join("c.json"), text).unwrap();
        rejected_up_front(&run(&d, &["--config", "c.json"]), &format!("run: --config {want}"), text);
    }
    // A sweep's base: the same, at the key in the sweep file.
    std::fs::write(d.join("s.toml"), "[base]\nfs = 64\ndecimate = 4\n[axes]\nseed = [1]\n").unwrap();
    let o = capped(&d, &["sweep", "s.toml", "--out", "sw", "--no-plots", "--no-progress"], None);
    rejected(&o, "s.toml:2:1: `decimate` and `fs` (--decimate, --fs) exclude each other", "sweep base");
}

/// A `--config` key contradicted by a switch was refused naming only the options; now
/// the key's place in the file too (session 10's known gap).
#[test]
fn robust11_config_key_against_a_switch_names_the_key_place() {
    let d = dir("r11cfg");
    for (text, args, want) in [
        (
            "{\n  \"kernel\": \"sdof\",\n  \"record_s\": 2\n}\n",
            &["--points", "40"][..],
            "run: `points` and `record_s` (--points, --record-s) exclude each other: `record_s` is at c.json:3:3 (--config), `points` from the command line",
        ),
        (
            "{\"seed\": 3}",
            &["--input", "r.wav"][..],
            "run: `input` (--input) replaces the bench: `seed` (--seed) does not apply: `seed` is at c.json:1:2 (--config), `input` from the command line",
        ),
        (
            "{\"file\": \"k.out\"}",
            &["--fs", "64"][..],
            "run: `fs` (--fs) needs an embedded kernel, not a `file` (FILE): `file` is at c.json:1:2 (--config), `fs` from the command line",
        ),
    ] {
        std::fs::write(d.join("c.json"), text).unwrap();
        let mut a = vec!["--config", "c.json"];
        a.extend_from_slice(args);
        rejected_up_front(&run(&d, &a), want, text);
    }
}

/// A WAV whose header says 0 Hz got "recorded at 0 Hz but the DM samples at 4000 Hz", and
/// `--input-any-rate` played it.
#[test]
fn robust10_a_0_hz_wav_header_is_invalid() {
    let d = dir("r10wav");
    std::fs::write(d.join("z.wav"), wav(0, 100)).unwrap();
    for args in [&["--input", "z.wav"][..], &["--input", "z.wav", "--input-any-rate"]] {
        let o = run(&d, args);
        rejected_up_front(&o, "z.wav: the header's sample rate is 0 Hz (invalid", &args.join(" "));
        assert!(!o.stderr.contains("recorded at"), "{}", o.stderr);
    }
}

/// `--fs 48000` faulted mid-run with an unmapped read and nothing about the rate: the
/// seed kernel's ISR is longer than the 48 kHz DM period. The fault now says so, with the
/// period (H1 = CLKIN/2 = 25 MHz on the board's 50 MHz oscillator, reference
/// c4x-timing-and-peripherals.md "Relation CLKIN → instruction cycle": 25e6 / 48000 cycles)
/// and the nearest rate whose DM period holds the service; that rate runs.
#[test]
fn robust10_an_isr_longer_than_the_fs_period_is_named() {
    let d = dir("r10fs");
    let o = run(&d, &["--fs", "48000", "--points", "40", "--adc-lag", "0.01", "--out", "o"]);
    clean(&o, "--fs 48000");
    assert_eq!(o.code, Some(1), "a run that failed: {}", o.stdout);
    let period = 25_000_000 / 48_000;
    let want = format!("the ISR overran its sample period at --fs 48000 (the DM samples at 48000 Hz: a period of {period} H1 cycles): a service took ");
    assert!(o.stderr.contains(&want), "{}", o.stderr);
    let tail = &o.stderr[o.stderr.find(&want).unwrap() + want.len()..];
    let took: u64 = tail.split(' ').next().unwrap().parse().unwrap();
    assert!(took > period, "{took}");
    let fits = tail.split("`--fs ").nth(1).and_then(|t| t.split('`').next()).expect("a rate that fits");
    // Counter 1: the kernel's rate is the DM's (the nearest to 48 kHz whose period holds it).
    let r: u64 = fits.parse().unwrap();
    assert!(25_000_000 / r > took, "{r} Hz: {}", o.stderr);
    assert!(tail.contains(&format!("(the {r} Hz DM, counter 1: a {}-cycle period)", 25_000_000 / r)), "{}", o.stderr);
    let o = run(&d, &["--fs", fits, "--points", "40", "--adc-lag", "0.01", "--out", "o2"]);
    assert_eq!(o.code, Some(0), "--fs {fits}: {}", o.stderr);
}

// --------------------------------------------------------------------- the suite

#[test]
fn robustness_suite() {
    let d = dir("suite");
    let mut r = Rng(suite_seed(0x1998_0417_C40E_u64));
    let note = seed_note();
    let seeds = seeds();
    let t0 = Instant::now();
    let mut runs = 0;
    let n = std::env::var("C40_ROBUST_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(1500usize);
    for k in 0..n {
        let (kind, bytes) = if k % 4 == 3 {
            generated(&mut r)
        } else {
            let (kind, s) = &seeds[r.below(seeds.len())];
            (*kind, mutate(&mut r, s))
        };
        let (file, args): (&str, Vec<&str>) = match kind {
            "asm" => ("i.asm", vec!["asm", "i.asm", "-o", "i.obj"]),
            "cc" => ("i.c", vec!["cc", "i.c", "-o", "i.s"]),
            "cmd" => ("i.cmd", vec!["link", "i.cmd"]),
            "coff" => ("i.obj", vec!["objdump", "-h", "-t", "-r", "-d", "-l", "i.obj"]),
            _ => ("i.hex", vec!["dis", "i.hex"]),
        };
        std::fs::write(d.join(file), &bytes).unwrap();
        let o = capped(&d, &args, None);
        let what = format!("run {k}{note} ({kind}, {} bytes)", bytes.len());
        log_messages(&what, &o);
        clean(&o, &what);
        runs += 1;
    }
    eprintln!("robustness_suite: {runs} runs{note} in {:?}", t0.elapsed());
}

// --------------------------------------------------------------------- the run's readers


/// What [`waited_as_asked`] takes for a long wait, and what it does not.
#[test]
fn robust14_waited_as_asked_needs_rising_notices_below_the_limit() {
    let w = |s: f64| format!("run: still waiting for Read_LIA_Words_32 of w (TempW): 1 word on comm port 1: {s:.1} s of emulated time so far (the kernel should have answered after 0.4 s); the host gives up at 1495.0 s (--seconds)\n");
    let o = |code, signal, elapsed, stderr: String| Outcome { code, signal, stdout: String::new(), stderr, elapsed };
    let long = TIME_CAP + Duration::from_millis(10);
    let rising = format!("Training ..... \n{}{}{}", w(1.4), w(11.4), w(21.4));
    assert!(waited_as_asked(&o(None, Some(libc::SIGKILL), long, rising.clone())));
    // Killed before the cap (not by the watchdog), or not killed at all.
    assert!(!waited_as_asked(&o(None, Some(libc::SIGKILL), TIME_CAP / 2, rising.clone())));
    assert!(!waited_as_asked(&o(Some(1), None, long, rising)));
    // One notice, or notices that do not advance, or a line after them: no proof of progress.
    assert!(!waited_as_asked(&o(None, Some(libc::SIGKILL), long, w(1.4))));
    assert!(!waited_as_asked(&o(None, Some(libc::SIGKILL), long, format!("{}{}", w(11.4), w(11.4)))));
    assert!(!waited_as_asked(&o(None, Some(libc::SIGKILL), long, format!("{}{}stuck\n", w(1.4), w(11.4)))));
    assert!(!waited_as_asked(&o(None, Some(libc::SIGKILL), long, String::new())));
}

/// Found by `C40_ROBUST_SEED=2 C40_ROBUST_RUN_RUNS=1200` (run 1013): `--set counter=…` far from
/// the ISR's `counter == 12` stalls C40SDOF's decimation counter (the campaign's value was
/// float-looking, stored as its bits before the compiled symbols carried their C type; now
/// such a value is refused for the `long` counter), and the host waits for TempW up
/// to `--seconds`. With a short `--seconds` the wait is seen to its end: the notices every
/// 10 emulated seconds, then one message naming the read, RC_TIMEOUT and the limit.
#[test]
fn robust14_a_stalled_kernel_is_waited_for_up_to_seconds_then_named() {
    let d = dir("r14stall");
    let o = run(&d, &["--points", "40", "--adc-lag", "0.01", "--out", "o", "--set", "counter=-2000000000", "--seconds=22"]);
    clean(&o, "stalled");
    assert_eq!(o.code, Some(1), "{}", o.stdout);
    let msgs: Vec<&str> = o.stderr.lines().filter(|l| l.starts_with("c40emu:")).collect();
    assert_eq!(msgs.len(), 1, "{}", o.stderr);
    for part in ["Read_LIA_Words_32 of w (TempW)", "RC_TIMEOUT (0x02)", "0 of 1 words came on comm port 1 within 22 s of emulated time"] {
        assert!(msgs[0].contains(part), "{part}: {}", msgs[0]);
    }
    // The host's rule: a notice 1 s past the record's end, then every 10 emulated seconds;
    // the notice says the record ends at 0.4 s, so 1.4, 11.4 and 21.4 s come before 22 s.
    assert!(o.stderr.contains("(the kernel should have answered after 0.4 s)"), "{}", o.stderr);
    let waits = o.stderr.lines().filter(|l| l.starts_with("run: still waiting for Read_LIA_Words_32 of w (TempW)")).count();
    assert_eq!(waits, 3, "{}", o.stderr);
    assert!(o.stderr.contains("the host gives up at 22.0 s (--seconds)"), "{}", o.stderr);
}

/// Found reading the messages of `C40_ROBUST_SEED=13 C40_ROBUST_RUN_RUNS=1200`: the bench
/// options' messages named Rust types (`expected struct InputRecording`, `expected u32`) and
/// a `--bench-config` syntax error gave its place twice (`b.json:1:28: … at line 1 column 28`).
#[test]
fn robust14_bench_option_messages_are_in_the_users_words() {
    let d = dir("r14bench");
    let base = ["--points", "40", "--adc-lag", "0.01", "--out", "o"];
    let go = |extra: &[&str]| run(&d, &[&base[..], extra].concat());
    let one = |o: &Outcome, want: &str, what: &str| {
        rejected_up_front(o, want, what);
        let msgs: Vec<&str> = o.stderr.lines().filter(|l| l.starts_with("c40emu:")).collect();
        assert_eq!(msgs.len(), 1, "{what}: {}", o.stderr);
        assert!(!msgs[0].contains("struct"), "{what}: {}", msgs[0]);
    };
    // A recording set as a bench field: the switch to use, for every form of the key.
    for set in ["input=0.5", "input=", "input.file=r.wav", "record_csv=\"r.csv\""] {
        let key = set.split(['=', '.']).next().unwrap();
        let want = format!("--bench-set {set}: `{key}`: use --input / --record-adc for recordings, not the bench config");
        one(&go(&["--bench-set", set]), &want, set);
    }
    std::fs::write(d.join("rec.json"), "{\"input\": 3}").unwrap();
    one(&go(&["--bench-config", "rec.json"]), "--bench-config rec.json: `input`: use --input / --record-adc for recordings", "rec.json");
    // Whole numbers: the range after the Rust type (u32 is 0..=4294967295, u64 0..=2^64-1).
    one(&go(&["--bench-set", "oversample=2.5"]), "bench options: `oversample`: invalid type: floating point `2.5`, expected u32 (a whole number 0..=4294967295)", "oversample");
    one(&go(&["--bench-set", "seed=-3"]), "bench options: `seed`: invalid value: integer `-3`, expected u64 (a whole number 0..=18446744073709551615)", "seed");
    // A syntax error: the place once, first. `{"oversample": 2 "seed": 1}`: col 18 is `"`.
    std::fs::write(d.join("b.json"), "{\"oversample\": 2 \"seed\": 1}").unwrap();
    let o = go(&["--bench-config", "b.json"]);
    one(&o, "--bench-config b.json:1:18: expected `,` or `}`", "b.json");
    assert!(!o.stderr.contains("at line"), "{}", o.stderr);
}

/// The run's readers (netapi.cfg, bench JSON, WAV/CSV recordings, `--set`/`--bench-set`
/// values, option values), mutated and generated from a fixed seed, each through a short
/// real run (40 points, 10 ms calibration delay) under the caps: every outcome a result or
/// one `c40emu:` message. 400 runs (≈ 40 s); `C40_ROBUST_RUN_RUNS=N` for more, and
/// `C40_ROBUST_SEED` (see [`suite_seed`]) for other inputs.
#[test]
fn run_robustness_suite() {
    let d = dir("runsuite");
    let mut r = Rng(suite_seed(0x1178_2026_0020_u64));
    let note = seed_note();
    let seeds = run_seeds();
    let n = std::env::var("C40_ROBUST_RUN_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(400usize);
    let t0 = Instant::now();
    let (mut ok, mut refused, mut waited) = (0, 0, 0);
    for k in 0..n {
        let mut args: Vec<String> = ["run", "--no-plots", "--no-progress", "--points", "40", "--adc-lag", "0.01", "--out", "o"].iter().map(|s| s.to_string()).collect();
        let what = if k % 3 == 2 {
            args.extend(run_args(&mut r));
            format!("run {k}{note} (values {:?})", &args[9..])
        } else {
            let (kind, s) = &seeds[r.below(seeds.len())];
            let bytes = mutate(&mut r, s);
            let (file, opt) = match *kind {
                "netapi" => ("n.cfg", "--netapi-cfg"),
                "bench" => ("b.json", "--bench-config"),
                "csv" => ("i.csv", "--input"),
                _ => ("i.wav", "--input"),
            };
            std::fs::write(d.join(file), &bytes).unwrap();
            args.extend([opt.to_string(), file.to_string()]);
            if opt == "--input" && r.below(2) == 0 {
                args.extend(["--input-end".to_string(), "zero".to_string()]);
            }
            format!("run {k}{note} ({kind}, {} bytes)", bytes.len())
        };
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = capped(&d, &a, None);
        log_messages(&what, &o);
        if waited_as_asked(&o) {
            waited += 1;
            continue;
        }
        clean(&o, &what);
        if o.code == Some(0) {
            ok += 1;
        } else {
            refused += 1;
            let msgs = o.stderr.trim().lines().filter(|l| l.starts_with("c40emu:") || l.starts_with("error:")).count();
            assert_eq!(msgs, 1, "{what}: {}", o.stderr);
        }
    }
    eprintln!("run_robustness_suite: {n} runs{note} ({ok} ran, {refused} refused with a message, {waited} still waiting at the time cap) in {:?}", t0.elapsed());
    assert!(ok > n / 25 && refused > n / 10, "the inputs should both pass and fail: {ok} / {refused}");
}

/// A reader that stops early (`c40emu identify … | head -1`): a print to the closed pipe
/// panicked in `println!` ("failed printing to stdout: Broken pipe"); the process now ends
/// by SIGPIPE's default action, quietly, like `cat`. The pipe's read end is closed before
/// the command starts, so its first print meets it.
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_ends_the_command_quietly() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    for args in [&["float", "to-c40", "1.5"][..], &["dis", "-"][..]] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        // (stdin an empty pipe, closed by `output`, not /dev/null: on a machine whose
        // /dev/null had become a regular file `dis -` read another program's errors there.)
        let o = Command::new(env!("CARGO_BIN_EXE_c40emu"))
            .args(args)
            .stdin(Stdio::piped())
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!err.contains("panicked") && !err.contains("Broken pipe"), "{args:?}: {err}");
        assert!(o.status.success() || o.status.signal() == Some(libc::SIGPIPE), "{args:?}: {:?} {err}", o.status);
    }
}
