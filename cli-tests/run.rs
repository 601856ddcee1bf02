//! `c40emu run`: the whole chain (embedded SDOF kernel → NetAPI load → emulated lab with the
//! default beam bench → PCSDOF → .dat, CSV, JSON, plots). About 2 s per run in release.

use std::path::{Path, PathBuf};
use std::process::Command;

mod lab_sweep;
mod reproduce;

fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-run-{tag}"))
}

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_c40emu")
}

fn c40emu(cwd: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(bin()).current_dir(cwd).args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

/// `c40emu args…` in `cwd`, which must succeed; its stdout.
fn ok(cwd: &Path, args: &[&str]) -> String {
    let (code, so, se) = c40emu(cwd, args);
    assert_eq!(code, Some(0), "{args:?}\nstdout:\n{so}\nstderr:\n{se}");
    so
}

/// Runs `c40emu run --out OUT extra…` in a fresh directory; returns OUT, whose guard removes
/// that directory when it drops.
fn run(tag: &str, extra: &[&str]) -> (crate::TestDir, String) {
    let d = temp_dir(tag);
    let out = d.join("out");
    let mut args = vec!["run", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let (code, so, se) = c40emu(&d, &args);
    assert_eq!(code, Some(0), "stdout:\n{so}\nstderr:\n{se}");
    (d.into_sub("out"), so)
}

#[test]
fn default_run_identifies_the_beam_mode() {
    let (out, so) = run("default", &[]);
    for f in ["SDModPar.dat", "SDWeight.dat", "PCSDOF.csv", "PCSDOF.json", "SDModPar.png", "SDModPar.svg", "SDWeight.png"] {
        assert!(out.join(f).is_file(), "{f} missing; stdout:\n{so}");
    }
    // The first-hour default (issue #20): C40SDOF.C at --decimate 40, fs = 100 Hz (Table 5.1
    // Case 1), force channel 0.1 V/N. Expected values from the report, evaluated here: the
    // beam's first mode at 11 Hz (§5.4.1) seen through the bilinear model at 2·fs·tan(πf/fs)
    // (§5.4's warping), its modal constant "the expected value of 1.0" (§5.4.1; 1.02 1/kg in
    // the beam model) times the gains 0.03 V/(m/s²) / 0.1 V/N.
    let fs = 100.0;
    let warped = fs / std::f64::consts::PI * (std::f64::consts::PI * 11.0 / fs).tan();
    let mean = |k: usize| {
        let v = dat_column(&out.join("SDModPar.dat"), k);
        v[v.len() - 300..].iter().sum::<f64>() / 300.0
    };
    let f = mean(0) / std::f64::consts::TAU;
    assert!((f - warped).abs() / warped < 0.05, "mean frequency {f} Hz against {warped}\n{so}");
    let a = mean(2);
    assert!((a - 1.02 * 0.3).abs() / (1.02 * 0.3) < 0.15, "modal constant {a} V/V\n{so}");
    let z = mean(1);
    assert!((0.007..0.013).contains(&z), "ζ {z}\n{so}");
    for p in ["mode 1 f: converged", "mode 1 ζ: converged", "mode 1 modal constant: converged"] {
        assert!(so.contains(&format!("verdict     {p}")), "{p}\n{so}");
    }
    assert!(so.contains("identified  the identification matches the bench within the tolerances"), "{so}");
    assert!(so.contains("defaults    the first-hour run") && so.contains("--printed"), "{so}");
    assert!(so.contains("mode 1") && so.contains("IIOF1 interrupts"), "{so}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("PCSDOF.json")).unwrap()).unwrap();
    assert!(json["run"]["emulated_cycles"].as_u64().unwrap() > 30 * 25_000_000, "{json}");

    // One flag away: the kernel as printed (333 Hz) does not converge in its 3000 points, and
    // the summary says which parameter and why.
    let (_, so) = run("printed", &["--printed", "--no-plots"]);
    assert!(so.contains("verdict     mode 1 ζ: NOT converged") && so.contains("verdict     mode 1 modal constant: NOT converged"), "{so}");
    assert!(so.contains("            why: "), "{so}");
    assert!(so.contains("identified  the identification does NOT match the bench"), "{so}");
    assert!(!so.contains("first-hour"), "{so}");
}

#[test]
fn same_seed_same_bytes_and_set_patches_cinit() {
    let (a, _) = run("det-a", &["--seed", "7", "--no-plots"]);
    let (b, _) = run("det-b", &["--seed", "7", "--no-plots"]);
    for f in ["SDModPar.dat", "SDWeight.dat", "PCSDOF.csv", "PCSDOF.json"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    // --set alpha (the NLMS step size, 0.01 in C40SDOF.C) changes the identification.
    let (c, _) = run("det-set", &["--seed", "7", "--no-plots", "--set", "alpha=0.02"]);
    assert!(std::fs::read(a.join("SDWeight.dat")).unwrap() != std::fs::read(c.join("SDWeight.dat")).unwrap());
}

/// `--set` follows the global's C type (the compiled kernel's symbols carry it): `alpha=0`
/// stores 0.0, so C40SDOF.C's NLMS update W += e·α·P/val never moves the weights from
/// their initial 0 (the word 0 would be α = 1.0 in the C40's format, and the weights would
/// move); a fraction for the int `counter` is refused before the run.
#[test]
fn set_follows_the_globals_c_type() {
    let d = temp_dir("set-typed");
    let (code, so, err) = run_in(&d, "o", &["--set", "alpha=0"]);
    assert_eq!(code, Some(0), "{so}\n{err}");
    for col in 0..3 {
        assert!(dat_column(&d.join("o/SDWeight.dat"), col).iter().all(|w| *w == 0.0), "W{} moved", col + 1);
    }
    let (code, so, err) = run_in(&d, "o2", &["--set", "counter=1.5"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--set counter=1.5: `_counter` is an integer") && !so.contains("Loading"), "{so}\n{err}");
    assert!(!d.join("o2").exists());
}

/// On chapter 3's Tustin plant the kernel's inverse bilinear formulas read the modes' own
/// frequencies and dampings (§3.1: the Tustin simulation "hides" the warping), so the
/// verdicts compare with the bench's own values, not the tan law's: at 111.1 Hz the 52 Hz
/// mode's tan-law value would be (fs/π)·tan(π·52/fs) ≈ 335 Hz, the 11.8 Hz mode's 12.3 Hz.
#[test]
fn a_tustin_plants_verdicts_use_the_modes_own_values() {
    let d = temp_dir("tustin-verdict");
    let args = ["--kernel", "ddof", "--bench", "2dof", "--decimate", "36", "--set", "alpha=1.0", "--points", "300", "--kernel-opt", "filter=off"];
    let mut a: Vec<&str> = args.to_vec();
    a.extend(["--bench-set", "plant.discretization=tustin", "--bench-set", "sensors.noise_rms_v=[0,0]"]);
    let (code, so, err) = run_in(&d, "o", &a);
    assert_eq!(code, Some(0), "{so}\n{err}");
    let bench_f = |k: usize| -> f64 {
        let l = so.lines().find(|l| l.starts_with(&format!("bench {k} "))).unwrap_or_else(|| panic!("{so}"));
        assert!(l.contains("(a Tustin plant at 111.11 Hz: no warping)"), "{l}");
        l.split("f = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    let (f1, f2) = (bench_f(1), bench_f(2));
    assert!(so.lines().filter(|l| l.trim_start().starts_with("corrected (§5.5")).all(|l| l.ends_with("(a Tustin plant has no warping: the values above are the modes')")), "{so}");
    assert!((f1 - 11.8).abs() < 0.1 && (f2 - 51.86).abs() < 0.1, "{f1} {f2}");
    let wants: Vec<f64> = so
        .lines()
        .filter(|l| l.starts_with("verdict ") && l.contains(" f: "))
        .map(|l| l.split("no warping) ").nth(1).unwrap_or_else(|| panic!("{l}")).split(' ').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(wants.len(), 2, "{so}");
    for w in wants {
        assert!(w == f1 || w == f2, "a verdict against {w} Hz, not the bench's own {f1} or {f2}:\n{so}");
    }
}

#[test]
fn errors_name_their_cause() {
    let d = temp_dir("err");
    let (code, _, err) = c40emu(&d, &["run", "missing.out", "--out", "o"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("missing.out"), "{err}");
    let (code, _, err) = c40emu(&d, &["run", "--set", "no_such_symbol=1", "--out", "o"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("no_such_symbol"), "{err}");
    std::fs::write(d.join("junk.out"), b"not a coff file").unwrap();
    let (code, _, err) = c40emu(&d, &["run", "junk.out", "--out", "o"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("junk.out"), "{err}");
    // A recording into a directory that does not exist is refused before the run starts.
    let (code, so, err) = c40emu(&d, &["run", "--record-adc", "nodir/rec.csv", "--out", "o"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--record-adc nodir/rec.csv") && err.contains("does not exist") && !so.contains("Loading"), "{so}\n{err}");
}

// ---------------------------------------------------------------------------------------
// Helpers for the tests below.

/// `c40emu run --out OUT extra…` in `d`: (exit code, stdout, stderr).
fn run_in(d: &Path, out: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let mut args = vec!["run", "--out", out, "--no-plots"];
    args.extend_from_slice(extra);
    c40emu(d, &args)
}

/// Column `col` (0, 1, 2) of a .dat file: the seed's host programs write three arrays of
/// BUF_SIZE−1 = 2999 lines each, one after the other.
fn dat_column(path: &Path, col: usize) -> Vec<f64> {
    let t = std::fs::read_to_string(path).unwrap();
    let v: Vec<f64> = t.lines().map(|l| l.trim().parse().unwrap()).collect();
    assert_eq!(v.len(), 3 * 2999, "{}", path.display());
    v[col * 2999..(col + 1) * 2999].to_vec()
}

/// The last 10 % (300) of the 2999 stored points.
fn last_tenth(v: &[f64]) -> &[f64] {
    &v[v.len() - 300..]
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn median(v: &[f64]) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    s.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if s.is_empty() {
        return f64::NAN;
    }
    s[s.len() / 2]
}

fn same_file(a: &Path, b: &Path) -> bool {
    std::fs::read(a).unwrap() == std::fs::read(b).unwrap()
}

/// The seed kernel C40SDOF.C with `extra` C statements inserted after its first
/// statement on the board (`dummy = *DM1_RESET;`), built with its .cmd by `c40emu build`.
fn sdof_variant(d: &Path, name: &str, extra: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let anchor = "dummy = *DM1_RESET;";
    assert!(src.contains(anchor));
    let c = d.join(format!("{name}.C"));
    std::fs::write(&c, src.replacen(anchor, &format!("{anchor} {extra}"), 1)).unwrap();
    let cmd = d.join("C40SDOF.CMD");
    std::fs::copy(root.join("isr-kernel/cmd/C40SDOF.CMD"), &cmd).unwrap();
    let out = d.join(format!("{name}.OUT"));
    let (code, so, se) = c40emu(
        d,
        &["build", c.to_str().unwrap(), "--cmd", cmd.to_str().unwrap(), "-o", out.to_str().unwrap()],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    out
}

// ---------------------------------------------------------------------------------------
// Issue #6: recorded input.

/// `--record-adc rec.csv`, then `--input rec.csv` (and the same with a WAV, replayed with
/// another calibration delay, and with the CSV rewritten as volts): the kernel output is
/// byte-identical. Frame 0 of a recording is the first conversion after the calibration
/// delay, so the ISR sees the same sample sequence whatever `--adc-lag` is on replay.
#[test]
fn replay_from_own_recording_gives_identical_kernel_output() {
    let d = temp_dir("replay");
    let opts = ["--bench", "sdof", "--set", "alpha=0.1"];
    let ok = |r: (Option<i32>, String, String)| {
        assert_eq!(r.0, Some(0), "stdout:\n{}\nstderr:\n{}", r.1, r.2);
        r.1
    };
    ok(run_in(&d, "a", &[&opts[..], &["--record-adc", "rec.csv"]].concat()));
    let so = ok(run_in(&d, "b", &["--set", "alpha=0.1", "--input", "rec.csv", "--record-adc", "again.csv"]));
    assert!(so.contains("input rec.csv ("), "{so}");
    for f in ["SDModPar.dat", "SDWeight.dat", "PCSDOF.csv"] {
        assert!(same_file(&d.join("a").join(f), &d.join("b").join(f)), "{f} differs after the CSV replay");
    }
    // Same lag: the replay's own recording is the original, cycle column included.
    assert!(same_file(&d.join("rec.csv"), &d.join("again.csv")));

    // WAV, same lag; a recording inside the (not yet existing) output directory.
    ok(run_in(&d, "c", &[&opts[..], &["--record-adc", "c/rec.wav"]].concat()));
    ok(run_in(&d, "w", &["--set", "alpha=0.1", "--input", "c/rec.wav"]));
    for f in ["SDModPar.dat", "SDWeight.dat"] {
        assert!(same_file(&d.join("a").join(f), &d.join("c").join(f)), "{f}: recording to WAV changed the run");
        assert!(same_file(&d.join("c").join(f), &d.join("w").join(f)), "{f} differs after the WAV replay");
    }
    // Without calibration frames the ISR sees nothing before sample 0, so a replay with
    // another lag (0.75 s instead of 1 s) gives the same kernel output. (With them, a
    // shorter lag means fewer flat points: the output differs, by design.)
    let silent = ["--adc-lag-frames", "none"];
    ok(run_in(&d, "q", &[&opts[..], &silent[..], &["--record-adc", "quiet.wav"]].concat()));
    ok(run_in(&d, "r", &[&["--set", "alpha=0.1", "--input", "quiet.wav", "--adc-lag", "0.75"][..], &silent[..]].concat()));
    for f in ["SDModPar.dat", "SDWeight.dat"] {
        assert!(same_file(&d.join("q").join(f), &d.join("r").join(f)), "{f} differs after the WAV replay with another lag");
    }

    // The `t,ch0_volts,ch1_volts` flavour: code c stands for −c/16384 V (exact in decimal
    // with enough digits), row k at t = k/4000 s.
    let rec = std::fs::read_to_string(d.join("rec.csv")).unwrap();
    let mut volts = String::from("t,ch0_volts,ch1_volts\n");
    for (k, line) in rec.lines().skip(1).enumerate() {
        let f: Vec<i64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(f[0], k as i64);
        volts += &format!("{},{:.17},{:.17}\n", k as f64 / 4000.0, -f[2] as f64 / 16384.0, -f[3] as f64 / 16384.0);
    }
    std::fs::write(d.join("volts.csv"), volts).unwrap();
    ok(run_in(&d, "v", &["--set", "alpha=0.1", "--input", "volts.csv"]));
    for f in ["SDModPar.dat", "SDWeight.dat"] {
        assert!(same_file(&d.join("a").join(f), &d.join("v").join(f)), "{f} differs after the volts replay");
    }
}

/// A canonical 44-byte-header PCM WAV.
fn wav_bytes(channels: u16, bits: u16, rate: u32, data: &[u8]) -> Vec<u8> {
    let block = channels * bits / 8;
    let mut v = Vec::new();
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&channels.to_le_bytes());
    v.extend_from_slice(&rate.to_le_bytes());
    v.extend_from_slice(&(rate * u32::from(block)).to_le_bytes());
    v.extend_from_slice(&block.to_le_bytes());
    v.extend_from_slice(&bits.to_le_bytes());
    v.extend_from_slice(b"data");
    v.extend_from_slice(&(data.len() as u32).to_le_bytes());
    v.extend_from_slice(data);
    v
}

#[test]
fn malformed_input_files_are_clear_errors() {
    let d = temp_dir("badinput");
    let fails = |extra: &[&str], want: &[&str]| {
        let (code, so, se) = run_in(&d, "o", extra);
        assert!(code.is_some() && code != Some(0), "exit {code:?}\n{so}\n{se}");
        for w in want {
            assert!(se.contains(w), "stderr lacks `{w}`:\n{se}");
        }
        assert!(!se.contains("panicked"), "{se}");
    };
    std::fs::write(d.join("badrow.csv"), "sample,cycle,ch0,ch1\n0,100,5,-5\n# a comment\n1,200,x,3\n").unwrap();
    fails(&["--input", "badrow.csv"], &["badrow.csv:4:", "ch0 = `x` is not an integer"]);
    std::fs::write(d.join("gap.csv"), "sample,cycle,ch0,ch1\n0,1,0,0\n1,2,0,0\n3,4,0,0\n").unwrap();
    fails(&["--input", "gap.csv"], &["gap.csv:4:", "sample 3 follows sample 1"]);
    std::fs::write(d.join("range.csv"), "sample,cycle,ch0,ch1\n0,1,40000,0\n").unwrap();
    fails(&["--input", "range.csv"], &["range.csv:2:", "outside the 16-bit code range"]);
    std::fs::write(d.join("header.csv"), "time,a,b\n0,0,0\n").unwrap();
    fails(&["--input", "header.csv"], &["header.csv:1:", "header `time,a,b`"]);
    std::fs::write(d.join("volts.csv"), "t,ch0_volts,ch1_volts\n0,0.1,0.2\n0.00025,0.1\n").unwrap();
    fails(&["--input", "volts.csv"], &["volts.csv:3:", "2 fields where the header has 3"]);
    std::fs::write(d.join("mono.wav"), wav_bytes(1, 16, 4000, &[0; 8])).unwrap();
    fails(&["--input", "mono.wav"], &["mono.wav", "1 channel(s)"]);
    std::fs::write(d.join("eight.wav"), wav_bytes(2, 8, 4000, &[0; 8])).unwrap();
    fails(&["--input", "eight.wav"], &["eight.wav", "16-bit"]);
    std::fs::write(d.join("junk.wav"), b"RIFF....not a wave").unwrap();
    fails(&["--input", "junk.wav"], &["junk.wav", "not a readable WAV"]);
    // A WAV recorded at another rate fails when the kernel starts the DM at 4 kHz.
    std::fs::write(d.join("rate.wav"), wav_bytes(2, 16, 8000, &[0; 400])).unwrap();
    fails(&["--input", "rate.wav"], &["rate.wav", "recorded at 8000 Hz but the DM samples at 4000 Hz"]);
    // … unless told to play it anyway: then its 100 frames are too few for the record.
    fails(&["--input", "rate.wav", "--input-any-rate"], &["rate.wav: the recording is 100 frames", "needs 32001"]);
    fails(&["--input-any-rate"], &["--input"]);
    fails(&["--input", "nothere.csv"], &["nothere.csv"]);
    fails(&["--input", "rec.txt"], &["rec.txt", ".wav or .csv"]);
    // Too short for the record: refused before the run (C40SDOF.C: 3000 points × 12
    // samples, 3999 of them the DM's calibration frames).
    let mut short = String::from("sample,cycle,ch0,ch1\n");
    for k in 0..100 {
        short += &format!("{k},0,{},{}\n", k % 7, -(k % 5));
    }
    std::fs::write(d.join("short.csv"), short).unwrap();
    fails(&["--input", "short.csv"], &["short.csv: the recording is 100 frames", "needs 32001", "--points 341 or fewer"]);
    // --input replaces the bench: --bench/--seed with it is a usage error.
    fails(&["--input", "short.csv", "--bench", "sdof"], &["--bench"]);
}

// ---------------------------------------------------------------------------------------
// Issue #6: unmapped accesses.

/// C40SDOF.C with one extra read of DSPLINK space 1 (nothing fitted there, 0xB0000000):
/// `--unmapped fault` (default) stops the run naming the address and the PC; `--unmapped
/// warn` reads 0, goes on, and counts the access in the summary and the JSON.
#[test]
fn unmapped_access_faults_or_is_counted() {
    let d = temp_dir("unmapped");
    let k = sdof_variant(&d, "UNMAP", "dummy = *((volatile long *) 0xB0000000);");
    let k = k.to_str().unwrap();
    let (code, so, se) = run_in(&d, "f", &[k, "--seconds", "2"]);
    assert!(code.is_some() && code != Some(0), "{so}\n{se}");
    assert!(se.contains("read of unmapped address 0xb0000000") && se.contains("DSPLINK space 1"), "{se}");
    assert!(se.contains("PC 0x"), "{se}");
    let (code, so, se) = run_in(&d, "w", &[k, "--unmapped", "warn"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(so.contains("unmapped    1 reads (returned 0), 0 writes (dropped)"), "{so}");
    assert!(so.contains("read of unmapped address 0xb0000000"), "{so}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("w/PCSDOF.json")).unwrap()).unwrap();
    assert_eq!(j["run"]["unmapped"], serde_json::json!({"policy": "warn", "reads": 1, "writes": 0}));
    let (code, _, se) = run_in(&d, "x", &[k, "--unmapped", "ignore"]);
    assert_ne!(code, Some(0));
    assert!(se.contains("ignore"), "{se}");
}

// ---------------------------------------------------------------------------------------
// Issue #7: identification on the benches whose modal parameters are known.

/// The kernel's 4th-order Butterworth (C40SDOF.C's ISR, the printed coefficients), in f64.
struct Butter {
    x: [f64; 5],
    y: [f64; 5],
}

impl Butter {
    fn step(&mut self, xin: f64) -> f64 {
        self.x.copy_within(0..4, 1);
        self.x[0] = xin;
        self.y.copy_within(1..4, 2);
        self.y[1] = self.y[0];
        let (x, y) = (&self.x, &self.y);
        self.y[0] = 3.917907865 * y[1] - 5.757076379 * y[2] + 3.760349508 * y[3] - 0.921181929 * y[4]
            + 1.0e-08 * (5.845142437 * x[0] + 23.380569747 * x[1] + 35.070854487 * x[2] + 23.380569747 * x[3] + 5.845142437 * x[4]);
        self.y[0]
    }
}

/// The report's off-line identification (§3.1, eq. 3.1: `W = P⁺Y`, here by the normal
/// equations) on a `sample,cycle,ch0,ch1` recording, filtered and decimated by 12 as
/// C40SDOF.C does, in f64: the modal constant `4b/(1−a₁+a₂)` the data hold. Independent of
/// the emulated kernel.
fn offline_modal_constant(rec: &Path) -> f64 {
    let t = std::fs::read_to_string(rec).unwrap();
    let (mut fy, mut fu) = (Butter { x: [0.0; 5], y: [0.0; 5] }, Butter { x: [0.0; 5], y: [0.0; 5] });
    let (mut ys, mut us) = (Vec::new(), Vec::new());
    for (j, line) in t.lines().skip(1).take(36000).enumerate() {
        let f: Vec<i64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        // TY = −code/16384 (volts), as the ISR computes.
        let (y, u) = (fy.step(-(f[2] as f64) / 16384.0), fu.step(-(f[3] as f64) / 16384.0));
        if (j + 1) % 12 == 0 {
            ys.push(y);
            us.push(u);
        }
    }
    let mut a = [[0.0f64; 3]; 3];
    let mut b = [0.0f64; 3];
    for k in 100..ys.len() {
        let p = [us[k] - 2.0 * us[k - 1] + us[k - 2], ys[k - 1], ys[k - 2]];
        for i in 0..3 {
            b[i] += p[i] * ys[k];
            for j in 0..3 {
                a[i][j] += p[i] * p[j];
            }
        }
    }
    // Cramer's rule on the 3×3 normal equations.
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let w: Vec<f64> = (0..3)
        .map(|c| {
            let mut m = a;
            for r in 0..3 {
                m[r][c] = b[r];
            }
            det(&m) / det(&a)
        })
        .collect();
    let (bb, a1, a2) = (w[0], -w[1], -w[2]);
    4.0 * bb / (1.0 - a1 + a2)
}

/// Issue #7's frequency point as written: `c40emu run --kernel sdof --set alpha=0.1` on the
/// default bench (the beam; its first mode at 11 Hz, ₁A₂₁ = 1.018 1/kg = 1.018 V/V with the
/// default sensors). The mean of the last 10 % of the stored frequencies is within 5 % of
/// 11 Hz (the bilinear warp at fs = 333.33 Hz moves 11 Hz to 11.04 Hz only): 10.82 Hz.
/// At α = 0.1 and 333 Hz this depends on the first NLMS update (see the ignored test): over
/// seeds 1998, 1…5, five of six land within 5 % on the beam and on the §3.1 SDOF bench,
/// with or without the calibration frames. The data the kernel saw hold the modal constant:
/// the report's off-line least squares on the recording gives it within 15 %, on the beam
/// and on the §3.1 system (A = 1); the on-line NLMS value does not get there in 3000 points.
#[test]
fn sdof_kernel_identifies_the_beam_mode_and_the_data_hold_the_modal_constant() {
    let d = temp_dir("sdof-id");
    let (code, so, se) = run_in(&d, "o", &["--kernel", "sdof", "--set", "alpha=0.1", "--record-adc", "rec.csv"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let w = dat_column(&d.join("o/SDModPar.dat"), 0);
    let hz = mean(last_tenth(&w)) / std::f64::consts::TAU;
    assert!((hz - 11.0).abs() < 0.05 * 11.0, "mean of the last 10 %: {hz} Hz\n{so}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("o/PCSDOF.json")).unwrap()).unwrap();
    let want = json["run"]["bench"]["modes"][0]["modal_constant_v_per_v"].as_f64().unwrap();
    assert!((want - 1.0184).abs() < 1e-3, "{want}");
    let a = offline_modal_constant(&d.join("rec.csv"));
    assert!((a - want).abs() < 0.15 * want, "off-line modal constant {a} (beam: {want})");
    let (code, so, se) = run_in(&d, "s", &["--bench", "sdof", "--set", "alpha=0.1", "--record-adc", "sdof.csv"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let a = offline_modal_constant(&d.join("sdof.csv"));
    assert!((a - 1.0).abs() < 0.15, "off-line modal constant {a} (§3.1: 1)");
}

/// Issue #7's acceptance as written: the on-line modal constant (mean of the last 10 % of
/// TempM) within 15 % of 1. Fails: C40SDOF.C's first update sets W1 = α·y/u of one sample
/// (about −4.9 at α = 0.1 on the stationary bench), and W1's NLMS step afterwards is
/// α·P1²/(P1²+P2²+P3²) ≈ 1.3·10⁻⁴ per point (P1, the second difference of the 20 Hz
/// low-passed force, is small beside the response), a time constant of ≈ 8000 points
/// against the 3000 stored — the report's own §5.4.1 remark ("the modal constant should
/// have converged to a value near 1, but ... it is slowly moving towards that value").
/// Measured: −4.56 (seed 1998); seeds 1, 2, 3 give 0.83, −0.30, 0.42 (the first jump decides).
/// An independent float64 model of the same bench and kernel (numpy, outside the repo)
/// agrees: at 333 Hz no sensor balance from 0.03 to 0.2 V/N converges for every seed in
/// 3000 points, and the report's Table 5.1 only ever shows the modal constant converging at
/// 100 Hz (Case 7: doubling fs made it worse). At 100 Hz (`--decimate 40`) it does:
/// `bench_opts::table_5_1_case_5_modal_constant_converges_at_100_hz`.
#[test]
#[ignore = "known: the seed kernel's W1 converges too slowly for 3000 points (report §5.4.1)"]
fn sdof_kernel_modal_constant_within_15_percent() {
    let d = temp_dir("sdof-a");
    let (code, so, se) = run_in(&d, "o", &["--bench", "sdof", "--set", "alpha=0.1"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let a = mean(last_tenth(&dat_column(&d.join("o/SDModPar.dat"), 2)));
    assert!((a - 1.0).abs() < 0.15, "on-line modal constant {a}");
}

/// §3.2's chain (m₁ = m₂ = 3 kg, k₁ = 35 kN/m, k₂ = 150 kN/m): undamped modes from the
/// 2×2 eigenproblem of M⁻¹K, then the bilinear warp the kernel's identification sees at
/// fs = 200 Hz: f' = 2·fs·tan(π·f/fs)/(2π).
fn two_dof_warped_modes() -> [f64; 2] {
    let (m, k1, k2): (f64, f64, f64) = (3.0, 35_000.0, 150_000.0);
    let (a, b, c) = ((k1 + k2) / m, -k2 / m, k2 / m);
    let tr = a + c;
    let det = a * c - b * b;
    let disc = (tr * tr - 4.0 * det).sqrt();
    let f = |l: f64| l.sqrt() / std::f64::consts::TAU;
    let (f1, f2) = (f((tr - disc) / 2.0), f((tr + disc) / 2.0));
    assert!((f1 - 11.80).abs() < 0.01 && (f2 - 51.86).abs() < 0.01, "{f1} {f2}");
    let fs = 200.0;
    let warp = |f: f64| 2.0 * fs * (std::f64::consts::PI * f / fs).tan() / std::f64::consts::TAU;
    [warp(f1), warp(f2)]
}

/// The medians of the last 10 % of the two stored frequency arrays (DDMP1.dat, DDMP2.dat).
fn ddof_frequencies(out: &Path) -> [f64; 2] {
    let m = |f: &str| median(last_tenth(&dat_column(&out.join(f), 0))) / std::f64::consts::TAU;
    [m("DDMP1.dat"), m("DDMP2.dat")]
}

fn both_within_5_percent(got: [f64; 2], want: [f64; 2]) -> bool {
    let close = |g: f64, w: f64| (g - w).abs() < 0.05 * w;
    (close(got[0], want[0]) && close(got[1], want[1])) || (close(got[0], want[1]) && close(got[1], want[0]))
}

/// `--kernel ddof` on the 2DOF chain (excite 1, respond 2) identifies both warped modes
/// (≈ 11.9 and ≈ 67.5 Hz); the printed `+W4³` variant does not.
#[test]
fn ddof_kernel_identifies_both_modes_and_the_printed_sign_does_not() {
    let want = two_dof_warped_modes();
    assert!((want[0] - 11.9).abs() < 0.1 && (want[1] - 67.5).abs() < 0.1, "{want:?}");
    let d = temp_dir("ddof-id");
    let (code, so, se) = run_in(&d, "ok", &["--kernel", "ddof", "--bench", "2dof"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let got = ddof_frequencies(&d.join("ok"));
    assert!(both_within_5_percent(got, want), "identified {got:?} Hz, warped modes {want:?} Hz\n{so}");
    let (code, so, se) = run_in(&d, "printed", &["--kernel", "ddof-printed", "--bench", "2dof"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let got = ddof_frequencies(&d.join("printed"));
    assert!(!both_within_5_percent(got, want), "the printed sign identified {got:?} Hz\n{so}");
}

// ---------------------------------------------------------------------------------------
// Issue #7: error paths.

#[test]
fn netapi_cfg_errors_name_line_and_processor() {
    let d = temp_dir("netapi");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let seed = std::fs::read_to_string(root.join("loader/netapi/netapi.cfg")).unwrap();
    // A line of the file with a syntax error: the message names file:line:col.
    let lines: Vec<&str> = seed.lines().collect();
    let at = lines.iter().position(|l| l.trim_start().starts_with("Clock_Speed")).unwrap();
    let mut bad = lines.clone();
    bad[at] = "        Clock_Speed 50 }}";
    std::fs::write(d.join("bad.cfg"), bad.join("\n")).unwrap();
    let (code, _, se) = run_in(&d, "o", &["--netapi-cfg", "bad.cfg"]);
    assert!(code.is_some() && code != Some(0));
    assert!(se.contains(&format!("bad.cfg:{}:", at + 1)), "want line {}:\n{se}", at + 1);
    // The seed file itself runs (same as the embedded one).
    std::fs::write(d.join("netapi.cfg"), &seed).unwrap();
    let (code, so, se) = run_in(&d, "seed", &["--kernel", "sdof", "--netapi-cfg", "netapi.cfg", "--seconds", "20"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    // A file whose processor is CPU_B: PCSDOF opens CPU_A.
    std::fs::write(d.join("cpub.cfg"), seed.replace("Processor CPU_A", "Processor CPU_B")).unwrap();
    let (code, _, se) = run_in(&d, "o", &["--netapi-cfg", "cpub.cfg"]);
    assert!(code.is_some() && code != Some(0));
    assert!(se.contains("no processor \"CPU_A\" in cpub.cfg"), "{se}");
    // `--board` is the issue's name for the same switch.
    let (code, _, se) = run_in(&d, "o", &["--board", "missing.cfg"]);
    assert!(code.is_some() && code != Some(0));
    assert!(se.contains("missing.cfg"), "{se}");
}

/// A COFF file for another TI target (target ID 0x0099, the C6000, at byte 20 of a COFF2
/// header) and a DSP fault during the run (an illegal opcode): clear messages, non-zero exit.
#[test]
fn wrong_target_and_dsp_fault_are_clear_errors() {
    let d = temp_dir("fault");
    let ill = sdof_variant(&d, "ILLEGAL", "asm(\" .word 0FFFFFFFFh\");");
    let mut bytes = std::fs::read(&ill).unwrap();
    assert_eq!(u16::from_le_bytes([bytes[0], bytes[1]]), 0x00c2, "COFF2 magic");
    assert_eq!(u16::from_le_bytes([bytes[20], bytes[21]]), 0x0093, "C3x/C4x target ID");
    bytes[20..22].copy_from_slice(&0x0099u16.to_le_bytes());
    std::fs::write(d.join("C6X.OUT"), &bytes).unwrap();
    let (code, _, se) = run_in(&d, "o", &["C6X.OUT"]);
    assert!(code.is_some() && code != Some(0));
    assert!(se.contains("C6X.OUT") && se.contains("another target") && se.contains("0x0099"), "{se}");

    let (code, so, se) = run_in(&d, "o", &[ill.to_str().unwrap(), "--seconds", "2"]);
    assert!(code.is_some() && code != Some(0), "{so}\n{se}");
    assert!(se.contains("illegal instruction ffffffff at 8000"), "{se}");
    assert!(se.contains("PC 0x8000"), "{se}");
    // Jumping to an address nothing decodes: a fetch fault naming it.
    let jump = sdof_variant(&d, "JUMP", "((void (*)(void)) 0x00500000)();");
    let (code, so, se) = run_in(&d, "o", &[jump.to_str().unwrap(), "--seconds", "2"]);
    assert!(code.is_some() && code != Some(0), "{so}\n{se}");
    assert!(se.contains("fetch of unmapped address 0x00500000") && se.contains("PC 0x00500000"), "{se}");
}

// ---------------------------------------------------------------------------------------
// Issue #7: the JSON's wall time.

/// The JSON summary always has the emulated time; the wall time only with
/// `--json-wall-time` (it would make the file differ between otherwise identical runs —
/// `same_seed_same_bytes_and_set_patches_cinit` compares the default files byte for byte).
#[test]
fn json_wall_time_only_on_request() {
    let d = temp_dir("wall");
    let (code, so, se) = run_in(&d, "a", &["--kernel", "sdof", "--seed", "3"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    // Not a terminal: no progress bar, nothing on stderr.
    assert!(se.is_empty(), "{se}");
    assert!(so.contains(" s wall"), "{so}");
    let (code, so, se) = run_in(&d, "b", &["--kernel", "sdof", "--seed", "3", "--json-wall-time"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let read = |p: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(p)).unwrap()).unwrap()
    };
    let (mut a, mut b) = (read("a/PCSDOF.json"), read("b/PCSDOF.json"));
    assert_eq!(a["run"]["wall_s"], serde_json::Value::Null);
    // 3000 points at 4000/12 Hz = 9 s of ISR calls (the first 1 s on the DM's calibration
    // frames), then the six arrays through the LIA: the run ends a little after 9 s.
    let emulated = a["run"]["emulated_s"].as_f64().unwrap();
    assert!((9.0..9.5).contains(&emulated), "{emulated}");
    let wall = b["run"]["wall_s"].as_f64().unwrap();
    assert!(wall > 0.0 && wall < 600.0, "{wall}");
    // With the wall time, the speed (real-time factor, instructions/s) too.
    assert!(a["run"].get("speed").is_none());
    let speed = &b["run"]["speed"];
    let rt = speed["real_time_factor"].as_f64().unwrap();
    assert!((rt - emulated / wall).abs() < 1e-6 * rt, "{speed}");
    assert!(speed["instructions_executed"].as_u64().unwrap() > 1_000_000, "{speed}");
    // Otherwise the same file.
    a["run"]["wall_s"] = serde_json::Value::Null;
    b["run"]["wall_s"] = serde_json::Value::Null;
    b["run"].as_object_mut().unwrap().remove("speed");
    assert_eq!(a, b);
}

/// A recording shorter than the run: by default refused before the run, with the record's
/// need; `--input-end zero` plays 0 V from its end and says how many samples were zero.
#[test]
fn short_recording_stops_or_plays_zero() {
    let d = temp_dir("short");
    let (code, so, se) = run_in(&d, "a", &["--kernel", "sdof", "--record-adc", "rec.csv"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let rec = std::fs::read_to_string(d.join("rec.csv")).unwrap();
    let short: String = rec.lines().take(30_001).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("short.csv"), short).unwrap();
    // C40SDOF.C's record: 3000 points × 12 samples, the first 3999 the DM's calibration
    // frames (cli-tests/robust.rs has the arithmetic): 32001 recording frames.
    let (code, _, se) = run_in(&d, "b", &["--input", "short.csv"]);
    assert_ne!(code, Some(0));
    assert!(se.contains("short.csv: the recording is 30000 frames (7.500 s at the DM's 4000 Hz), but the sdof kernel's record of 3000 points needs 32001"), "{se}");
    let (code, so, se) = run_in(&d, "c", &["--input", "short.csv", "--input-end", "zero"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let produced = rec.lines().count() as u64 - 1;
    // The kernel read 2001 of the zeros (32001 − 30000); the rest came while the host read.
    let want = format!("--input ended: the DM's last {} conversions were 0 V, 2001 of them read by the kernel (the recording has 30000 frames)", produced - 30_000);
    assert!(so.contains(&want), "{want}\n{so}");
    let (code, _, se) = run_in(&d, "e", &["--input-end", "zero"]);
    assert_ne!(code, Some(0));
    assert!(se.contains("--input"), "{se}");
}

/// `--load comm-boot` (the default: the kernel as a boot table through the LIA, taken by
/// the C40's on-chip boot loader) and `--load direct` (sections written into memory) start
/// the same program in the same state, so the kernel's .dat files are byte-identical; the
/// comm-port boot prints its emulated load time, which shifts the run by that much.
fn comm_boot_and_direct_agree(kernel: &str, bench: &str, dats: [&str; 2]) {
    let go = |mode: &str| run(&format!("load-{kernel}-{mode}"), &["--kernel", kernel, "--bench", bench, "--load", mode, "--no-plots"]);
    let (boot, so_boot) = go("comm-boot");
    let (direct, so_direct) = go("direct");
    for f in dats {
        assert!(same_file(&boot.join(f), &direct.join(f)), "{kernel}: {f} differs between --load comm-boot and direct");
    }
    let line = so_boot.lines().find(|l| l.starts_with("load ")).expect("a load line");
    assert!(line.contains("comm-boot: ") && line.contains(" ms emulated ("), "{line}");
    let cycles: u64 = line.split(" ms emulated (").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    let emu = |so: &str| -> u64 {
        let t = so.lines().find(|l| l.starts_with("time ")).unwrap();
        t.split(" s emulated (").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    // The run ends at a host-read slice (250 000 cycles) after the data came, plus the
    // pipeline's few cycles past it: the boot shifts it by the load time, up to those.
    let (b, d) = (emu(&so_boot), emu(&so_direct) + cycles);
    assert!(b.abs_diff(d) <= 16, "{kernel}: the boot shifts the whole run by its load time: {b} vs {d}");
    assert!(so_direct.lines().any(|l| l.starts_with("load        direct: ")), "{so_direct}");
}

#[test]
fn comm_boot_and_direct_give_identical_dat_sdof() {
    comm_boot_and_direct_agree("sdof", "beam", ["SDModPar.dat", "SDWeight.dat"]);
}

#[test]
fn comm_boot_and_direct_give_identical_dat_ddof() {
    comm_boot_and_direct_agree("ddof", "2dof", ["DDMP1.dat", "DDMP2.dat"]);
}

#[test]
fn comm_boot_and_direct_give_identical_dat_ddoff() {
    comm_boot_and_direct_agree("ddoff", "2dof", ["ModPar1.dat", "ModPar2.dat"]);
}

/// `--dac`: a kernel that echoes each response sample to DAC channel 0 (`C40SDOF.C` with
/// one store added) gets, in dac.csv, at sample k the code the ISR wrote for sample k − 1:
/// the DM converts its output registers once per frame, as it latches the inputs
/// (`--record-adc`'s CSV, the DM's inputs, is the independent record). Without `--dac`
/// there is no dac.csv, and a sweep refuses `dac` as a per-run file.
#[test]
fn dac_log_holds_the_isrs_outputs_one_frame_late() {
    let d = temp_dir("dac");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let at = "  u = (u >> 16);\n";
    assert!(src.contains(at));
    std::fs::write(d.join("ECHO.C"), src.replacen(at, &format!("{at}  *DM1_CH0_IN_DATA = y << 16;\n"), 1)).unwrap();
    let cmd = root.join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&d, &["build", "ECHO.C", "--cmd", cmd.to_str().unwrap(), "-o", "ECHO.OUT"]);
    let so = ok(&d, &["run", "ECHO.OUT", "--kernel", "sdof", "--dac", "--record-adc", "rec.csv", "--no-plots", "--no-progress", "--out", "o"]);
    let rows = |p: &Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(p).unwrap().lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
    };
    let (dac, rec) = (rows(&d.join("o/dac.csv")), rows(&d.join("rec.csv")));
    assert!(so.contains(&format!("dac         {} conversions from sample 0 (dac.csv)", dac.len())), "{so}");
    assert!(dac.len() > 30_000 && dac.len() == rec.len(), "{} vs {}", dac.len(), rec.len());
    // The ISR read samples 0..read; after the kernel's last read (its arrays full) the
    // output register keeps the last code written.
    let isr = so.lines().find(|l| l.starts_with("ISR ")).unwrap();
    let read: usize = isr.split(" samples read").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    assert!(read > 30_000 && read < dac.len(), "{isr}");
    for k in 1..dac.len() {
        assert_eq!(dac[k][0], rec[k][0], "sample numbers");
        assert_eq!(dac[k][1], rec[k][1], "sample {k}: the conversion's cycle");
        let last = (k - 1).min(read - 1);
        assert_eq!(dac[k][3], rec[last][2], "sample {k}: ch0 out = ch0 in of sample {last}");
        assert_eq!(dac[k][4], "0", "ch1 was never written");
        let code: f64 = dac[k][3].parse().unwrap();
        let v: f64 = dac[k][5].parse().unwrap();
        assert_eq!(v, -code / 16384.0, "the output stage inverts as the input does (±2 V over ±32768)");
    }
    ok(&d, &["run", "ECHO.OUT", "--kernel", "sdof", "--no-plots", "--no-progress", "--out", "p"]);
    assert!(d.join("p/SDModPar.dat").is_file() && !d.join("p/dac.csv").exists());
    std::fs::write(d.join("sw.toml"), "[base]\ndac = true\n[axes]\nseed = [1, 2]\n").unwrap();
    let (code, _, err) = c40emu(&d, &["sweep", "sw.toml", "--out", "s"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("dac.csv") && !d.join("s").exists(), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A run into an `--out` that already holds files it does not write this time (an earlier
/// run's `spectrum.csv`) says so after its files line, so nobody takes them for this run's;
/// a run that wrote everything there says nothing.
#[test]
fn files_left_in_out_by_an_earlier_run_are_named() {
    let d = temp_dir("stale");
    let args = ["run", "--points", "200", "--no-plots", "--no-progress", "--out", "o"];
    let first = ok(&d, &[&args[..], &["--spectrum"]].concat());
    assert!(d.join("o/spectrum.csv").is_file() && !first.contains("did not write"), "{first}");
    let second = ok(&d, &args);
    let note = second.lines().last().unwrap();
    assert_eq!(note, "note        o also holds 1 file this run did not write (an earlier run's?): spectrum.csv", "{second}");
    let third = ok(&d, &[&args[..], &["--spectrum"]].concat());
    assert!(!third.contains("did not write"), "{third}");
    // The debugger's run writes the same outputs and says the same.
    std::fs::write(d.join("s.txt"), "run\n").unwrap();
    let dbg = ok(&d, &["debug", "--points", "200", "--no-plots", "--no-progress", "--out", "o", "--script", "s.txt", "--batch"]);
    assert!(dbg.contains("note        o also holds 1 file this run did not write (an earlier run's?): spectrum.csv"), "{dbg}");
}

/// send_msg's DMA (channel 1, writes synchronised on OCRDY1) reports its words and the
/// cycles it waited for room in comm port 1's output FIFO (the LIA drains it at the link's
/// pace). The counts are the machine's, so a traced run and one without fast-forward give
/// the same summary JSON, `dma` block included: before, a traced run let the DMA see a DIE
/// write at another cycle than a plain run did (its step's fetch answer had moved the
/// chip's `now`), two cycles apart here.
#[test]
fn dma_words_and_waits_are_the_same_traced_or_not() {
    let d = temp_dir("dmawaits");
    let args = ["run", "--kernel", "sdof", "--points", "30", "--adc-lag-frames", "none", "--no-plots", "--no-progress"];
    let run = |out: &str, extra: &[&str]| {
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--out", out]);
        a.extend(extra);
        let so = ok(&d, &a);
        (so, std::fs::read_to_string(d.join(out).join("PCSDOF.json")).unwrap())
    };
    let (so, plain) = run("p", &[]);
    let trace = d.join("t.txt").display().to_string();
    let (_, traced) = run("t", &["--trace", &trace, "--trace-filter", "isrs=0..4"]);
    let (_, slow) = run("s", &["--no-fast-forward"]);
    assert_eq!(plain, traced, "traced");
    assert_eq!(plain, slow, "without fast-forward");
    let j: serde_json::Value = serde_json::from_str(&plain).unwrap();
    let dma = j["run"]["dma"].as_array().unwrap_or_else(|| panic!("{}", j["run"]));
    assert_eq!(dma.len(), 1, "{dma:?}");
    let c = &dma[0];
    let n = |k: &str| c[k].as_u64().unwrap();
    assert_eq!(n("channel"), 1);
    assert!(n("words") > 0 && n("output_waits") > 0 && n("input_waits") == 0, "{c}");
    assert!(n("output_wait_cycles") + n("sync_wait_cycles") < j["run"]["emulated_cycles"].as_u64().unwrap(), "{c}");
    let line = so.lines().find(|l| l.starts_with("dma ")).unwrap_or_else(|| panic!("{so}"));
    assert!(line.starts_with(&format!("dma         channel 1: {} words; waited ", n("words"))), "{line}");
    assert!(line.contains(&format!("({} H1 cycles) in {} waits for room in an output FIFO", n("output_wait_cycles"), n("output_waits"))), "{line}");
}

/// A sample the DM overwrites while an ISR runs is an overrun: the board counts those on
/// every run (the chip tells it each outermost ISR's entry and return cycles), so the
/// console, the summary JSON and a sweep have it without a budget collector. The kernel
/// here is the seed's with a busy loop in every 100th ISR call (≈ 23 k cycles, over three
/// 6250-cycle periods). The budget collector classifies the same losses independently (its
/// DmLost events against its IrqTaken/Reti events): the counts must agree, and with the
/// losses while no ISR ran they make up all the DM's losses.
#[test]
fn samples_lost_while_an_isr_ran_are_counted_without_a_budget() {
    let d = temp_dir("lostisr");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(root.join("isr-kernel/kernels/C40SDOF.C")).unwrap();
    let (at, isr) = ("  u = (u >> 16);\n", "void c_int04(void)\n{");
    assert!(src.contains(at) && src.contains(isr));
    let slow = "  if (++slow_n == 100) { long i; slow_n = 0; for (i = 0; i < 1500; i++) clear = i; }\n";
    let src = src.replacen(at, &format!("{at}{slow}"), 1).replacen(isr, &format!("int slow_n;\n{isr}"), 1);
    std::fs::write(d.join("SLOW.C"), src).unwrap();
    let cmd = root.join("isr-kernel/cmd/C40SDOF.CMD");
    ok(&d, &["build", "SLOW.C", "--cmd", cmd.to_str().unwrap(), "-o", "SLOW.OUT"]);
    let plain = ok(&d, &["run", "SLOW.OUT", "--kernel", "sdof", "--no-plots", "--no-progress", "--out", "p"]);
    ok(&d, &["run", "SLOW.OUT", "--kernel", "sdof", "--no-plots", "--no-progress", "--out", "b", "--budget-report", "b.json"]);
    let line = plain.lines().find(|l| l.starts_with("ISR ")).unwrap();
    let n: u64 = line.split("lost while an ISR ran: ").nth(1).unwrap_or_else(|| panic!("{line}")).trim().parse().unwrap();
    let lost: u64 = line.split(" lost,").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    let budget: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("b.json")).unwrap()).unwrap();
    let s = &budget["samples"];
    assert_eq!(s["lost"].as_u64(), Some(lost), "{s}");
    let idle = s["lost_isr_idle"].as_u64().unwrap();
    assert!(n > 0 && idle > 0, "{line} / {s}");
    assert_eq!(n, lost - idle, "the board's count against the budget collector's: {line} / {s}");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("p/PCSDOF.json")).unwrap()).unwrap();
    assert_eq!(json["run"]["cycles_per_isr"]["lost_in_isr"].as_u64(), Some(n), "{}", json["run"]);
    // And a warning says what such losses do to the identification, with the service seen
    // against the 4 kHz DM's period (25 MHz / 4000 = 6250 H1 cycles).
    let w = plain.lines().find(|l| l.starts_with(&format!("warning     {n} DM samples were lost while the ISR ran"))).unwrap_or_else(|| panic!("{plain}"));
    assert!(w.contains("the 4000 Hz DM's period") && w.contains("against the 6250-cycle period") && w.contains("unevenly spaced"), "{w}");
    // Every 100th ISR busy for 1500 loop passes: no DM's period is that long (4 kHz is the
    // slowest, 6250 cycles), so the warning says the ISR must be shorter.
    assert!(w.contains("no DM rate of §4.1.4 gives a period that long (the slowest, 4000 Hz, gives 6250 H1 cycles): the ISR itself must take less"), "{w}");
    // The seed kernel as printed loses none inside its ISR: the line says nothing of it.
    let seed = ok(&d, &["run", "--kernel", "sdof", "--bench", "sdof", "--points", "100", "--no-plots", "--no-progress", "--out", "s"]);
    assert!(!seed.contains("while an ISR ran"), "{seed}");
}
