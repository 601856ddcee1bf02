//! `c40emu identify --online`: the seed kernels' identification re-run off the board on a
//! `run --record-adc` recording. With `--precision c40` every stored point must be the run's
//! own, bit for bit: the expected values are what the emulated C40 computed running the
//! compiled kernel (PCSDOF.csv/PCDDOF.csv), not anything `identify` computes, so a
//! difference is a break somewhere in the chain (DM codes, the ISR's conversion and
//! filter, the counter and the calibration frames, the compiler's evaluation order, the
//! float model).

use std::path::Path;
use std::process::Command;

use crate::test_dir;

/// `c40emu ARGS…` in `d`: (exit code, stdout, stderr).
fn c40emu(d: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).current_dir(d).args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

/// A CSV file as its header and rows of fields.
fn csv(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let t = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = t.lines();
    let head = lines.next().unwrap().split(',').map(String::from).collect();
    (head, lines.map(|l| l.split(',').map(String::from).collect()).collect())
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name} in {head:?}"))
}

/// The run's host CSV (`i` = the kernel's array index, from 1: the host skips element 0)
/// against `identify --csv` (`index`): the named columns, as text (both write the kernel's
/// singles as their shortest f32 text, so equal text is equal bits).
fn same_points(run: &Path, online: &Path, cols: &[&str]) -> usize {
    let (rh, rows) = csv(run);
    let (oh, orows) = csv(online);
    let (ri, oi) = (col(&rh, "i"), col(&oh, "index"));
    let mut n = 0;
    for r in &rows {
        let i: usize = r[ri].parse().unwrap();
        let o = &orows[i];
        assert_eq!(o[oi], r[ri], "row order");
        for c in cols {
            assert_eq!(o[col(&oh, c)], r[col(&rh, c)], "point {i}, {c}");
        }
        n += 1;
    }
    n
}

/// How many of the run's stored points (`i`) have the replay's row `index == i` equal in
/// every named column, and the indices of those that differ.
fn equal_points(run: &Path, online: &Path, cols: &[&str]) -> (usize, Vec<usize>) {
    let (rh, rows) = csv(run);
    let (oh, orows) = csv(online);
    let ri = col(&rh, "i");
    let (mut equal, mut differ) = (0, Vec::new());
    for r in &rows {
        let i: usize = r[ri].parse().unwrap();
        match cols.iter().all(|c| orows[i][col(&oh, c)] == r[col(&rh, c)]) {
            true => equal += 1,
            false => differ.push(i),
        }
    }
    (equal, differ)
}

/// A run made with `--kernel-opt store_every=3` (`run`'s options, `points` points) against `identify --online … --store-every 3` (`id_args`): bit for bit. Without
/// `--store-every 3` the replay stores other steps: every row the store_every=3 replay has on
/// a recorded frame (frame ≥ 0; on the calibration zeros the state may not move) differs.
/// Returns the stdout of the `--store-every 3` replay.
fn store_every_3(name: &str, run: &[&str], id: &[&str], points: usize, run_csv: &str, cols: &[&str]) -> String {
    let d = test_dir(name);
    let pts = points.to_string();
    let pts = pts.as_str();
    let mut args = vec!["run"];
    args.extend_from_slice(run);
    args.extend_from_slice(&["--kernel-opt", "store_every=3", "--points", pts, "--record-adc", "rec.csv", "--out", "o", "--no-plots", "--no-progress"]);
    let (code, so, se) = c40emu(&d, &args);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let replay = |extra: &[&str], out: &str| {
        let mut args = vec!["identify", "rec.csv", "--online"];
        args.extend_from_slice(id);
        args.extend_from_slice(&["--precision", "c40", "--calibration-frames", CAL_FRAMES, "--points", pts, "--csv", out]);
        args.extend_from_slice(extra);
        let (code, so, se) = c40emu(&d, &args);
        assert_eq!(code, Some(0), "{args:?}\n{so}\n{se}");
        so
    };
    let so = replay(&["--store-every", "3", "--json", "on.json"], "on3.csv");
    let run_csv = d.join("o").join(run_csv);
    assert_eq!(same_points(&run_csv, &d.join("on3.csv"), cols), points - 1);
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("on.json")).unwrap()).unwrap();
    assert_eq!(j["online"]["store_every"], 3);
    let (oh, orows) = csv(&d.join("on3.csv"));
    assert!(orows.iter().all(|r| r[col(&oh, "store_every")] == "3"), "the CSV's store_every column");
    let recorded: Vec<usize> = orows.iter().filter(|r| r[col(&oh, "frame")].parse::<i64>().unwrap() >= 0).map(|r| r[col(&oh, "index")].parse().unwrap()).collect();
    assert!(recorded.len() >= 50, "{} stored steps on recorded frames", recorded.len());
    replay(&[], "own.csv");
    let (equal, differ) = equal_points(&run_csv, &d.join("own.csv"), cols);
    assert!(recorded.iter().all(|i| differ.contains(i)), "without --store-every 3: {equal} of {} points equal the run's, differing {differ:?}", points - 1);
    so
}

/// C40SDOF.C with the `kept` patch (`--kernel-opt store_every=3`; Table 5.1 Case 5's set-up)
/// replayed with `--store-every 3`.
#[test]
fn online_c40_sdof_store_every_3_is_the_runs_own() {
    let cols = ["W1", "W2", "W3", "omega1_rad_s", "f1_hz", "zeta1", "modal_constant1"];
    let so = store_every_3("c40-cli-online-sdof-se3", &["--kernel", "sdof", "--bench", "sdof", "--decimate", "40", "--set", "alpha=0.1"],
        &["--model", "sdof", "--fs", "100", "--alpha", "0.1"], 150, "PCSDOF.csv", &cols);
    assert!(so.contains("150 steps stored, step 3 of every 3 (kept == 3"), "{so}");
}

/// C40DDOF.C with `if(count2 == 3)` replayed with `--store-every 3`.
#[test]
fn online_c40_ddof_store_every_3_is_the_runs_own() {
    let cols = ["omega1_rad_s", "zeta1", "modal_constant1", "omega2_rad_s", "zeta2", "modal_constant2"];
    let so = store_every_3("c40-cli-online-ddof-se3", &["--kernel", "ddof", "--bench", "2dof"], &["--model", "2dof", "--fs", "200", "--alpha", "0.1"], 200, "PCDDOF.csv", &cols);
    assert!(so.contains("200 steps stored, step 3 of every 3 (count2 == 3"), "{so}");
}

/// C40DDOFF.C with `if(count2 == 3)` (its own is 2) replayed with `--store-every 3`.
#[test]
fn online_c40_ddoff_store_every_3_is_the_runs_own() {
    let cols = ["omega1_rad_s", "zeta1", "modal_constant1", "omega2_rad_s", "zeta2", "modal_constant2"];
    store_every_3("c40-cli-online-ddoff-se3", &["--kernel", "ddoff", "--bench", "beam2", "--decimate", "10", "--set", "alpha1=0.003", "--set", "alpha2=0.015"],
        &["--model", "ddoff", "--fs", "400", "--alpha", "0.003", "--alpha2", "0.015"], 300, "PCDDOFF.csv", &cols);
}

/// The DM's zero calibration frames before a recording's frame 0 at 4 kHz with the default
/// 1 s `--adc-lag` (README: "3999 at 4 kHz with the 1 s lag"; the run's ISR line says so).
const CAL_FRAMES: &str = "3999";

/// The key cross-check (SDOF): Table 5.1 Case 5's set-up (fs = 100 Hz, α = 0.1), 600 points.
#[test]
fn online_c40_sdof_is_the_runs_own_bit_for_bit() {
    let d = test_dir("c40-cli-online-sdof");
    let (code, so, se) = c40emu(&d, &["run", "--kernel", "sdof", "--bench", "sdof", "--decimate", "40", "--set", "alpha=0.1", "--points", "600", "--record-adc", "rec.csv", "--out", "o", "--no-plots", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(so.contains("(3999 on the DM's zero calibration frames)"), "{so}");
    let (code, so, se) = c40emu(&d, &["identify", "rec.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--precision", "c40", "--calibration-frames", CAL_FRAMES, "--points", "600", "--csv", "on.csv", "--json", "on.json"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let n = same_points(&d.join("o/PCSDOF.csv"), &d.join("on.csv"), &["W1", "W2", "W3", "omega1_rad_s", "f1_hz", "zeta1", "modal_constant1"]);
    assert_eq!(n, 599);
    // The final weights in the JSON: the run's last stored W1..W3 (SDWeight.dat's layout is
    // "%0.5f": compare with the CSV's full text instead).
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("on.json")).unwrap()).unwrap();
    let (rh, rows) = csv(&d.join("o/PCSDOF.csv"));
    let last = rows.last().unwrap();
    for k in 0..3 {
        let want: f32 = last[col(&rh, &format!("W{}", k + 1))].parse().unwrap();
        assert_eq!(j["weights"][k].as_f64().unwrap(), f64::from(want), "W{}", k + 1);
    }
    assert_eq!(j["online"]["first_recorded_frame"], 0, "counter == 40 after 3999 zero frames: frame 0 is the 100th step");
    // Double precision on the same samples: the same algorithm in other bits (NLMS at
    // α = 0.1 is still moving after 600 points, so the two are apart by ~10 % here).
    let (code, so, se) = c40emu(&d, &["identify", "rec.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--precision", "double", "--calibration-frames", CAL_FRAMES, "--points", "600", "--json", "dbl.json"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let dj: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("dbl.json")).unwrap()).unwrap();
    for k in 0..3 {
        let (a, b) = (dj["weights"][k].as_f64().unwrap(), j["weights"][k].as_f64().unwrap());
        assert!(a != b && a.is_finite() && a.signum() == b.signum(), "W{}: double {a}, c40 {b}", k + 1);
    }
}

/// The same for C40DDOF.C (§3.2's 2dof bench at the printed 200 Hz): both modes' ω, ζ and
/// modal constant at every stored point, through the 11 warm-started Newton steps.
#[test]
fn online_c40_ddof_is_the_runs_own_bit_for_bit() {
    let d = test_dir("c40-cli-online-ddof");
    let (code, so, se) = c40emu(&d, &["run", "--kernel", "ddof", "--bench", "2dof", "--points", "400", "--record-adc", "rec.csv", "--out", "o", "--no-plots", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let (code, so, se) = c40emu(&d, &["identify", "rec.csv", "--online", "--model", "2dof", "--fs", "200", "--alpha", "0.1", "--calibration-frames", CAL_FRAMES, "--points", "400", "--csv", "on.csv"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let cols = ["omega1_rad_s", "zeta1", "modal_constant1", "omega2_rad_s", "zeta2", "modal_constant2"];
    assert_eq!(same_points(&d.join("o/PCDDOF.csv"), &d.join("on.csv"), &cols), 399);
}

/// The same for C40DDOFF.C (§5.4.2.1 Case 1's set-up: beam2, 400 Hz, α₁ 0.003, α₂ 0.015):
/// both filters' modes at every stored point (`count2 == 2`: every second step). 1000
/// points = 20000 ISR calls, 16001 of them on recorded frames.
#[test]
fn online_c40_ddoff_is_the_runs_own_bit_for_bit() {
    let d = test_dir("c40-cli-online-ddoff");
    let (code, so, se) = c40emu(&d, &["run", "--kernel", "ddoff", "--bench", "beam2", "--decimate", "10", "--set", "alpha1=0.003", "--set", "alpha2=0.015", "--points", "1000", "--record-adc", "rec.csv", "--out", "o", "--no-plots", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let (code, so, se) = c40emu(&d, &["identify", "rec.csv", "--online", "--model", "ddoff", "--fs", "400", "--alpha", "0.003", "--alpha2", "0.015", "--calibration-frames", CAL_FRAMES, "--points", "1000", "--csv", "on.csv", "--json", "on.json"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let cols = ["omega1_rad_s", "zeta1", "modal_constant1", "omega2_rad_s", "zeta2", "modal_constant2"];
    assert_eq!(same_points(&d.join("o/PCDDOFF.csv"), &d.join("on.csv"), &cols), 999);
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("on.json")).unwrap()).unwrap();
    assert_eq!(j["weights"].as_array().map(Vec::len), Some(6), "W1-W3 and W1b-W3b");
    assert_eq!((j["model"].as_str(), j["online"]["alpha2"].as_f64()), (Some("ddoff"), Some(0.015)));
    // counter == 10 after 3999 zero frames: steps at frames -3990 … -10, 0, …; the stored
    // ones are every second (the 400th step, frame 0, is stored: 400 is even).
    assert_eq!(j["online"]["first_recorded_frame"], 0);
    // C40DDOFF.C's own misuse: no alpha2, alpha2 on another model, ddoff off-line.
    let cases: &[(&[&str], &str)] = &[
        (&["identify", "rec.csv", "--online", "--model", "ddoff", "--fs", "400", "--alpha", "0.003"], "needs --alpha2"),
        (&["identify", "rec.csv", "--online", "--model", "ddoff", "--fs", "400", "--alpha", "0.003", "--alpha2=-1"], "--alpha2 -1"),
        (&["identify", "rec.csv", "--online", "--model", "sdof", "--fs", "400", "--alpha", "0.003", "--alpha2", "0.1"], "for --model ddoff only"),
        (&["identify", "rec.csv", "--model", "ddoff", "--fs", "400"], "on-line identification"),
        (&["identify", "rec.csv", "--model", "sdof", "--fs", "400", "--alpha2", "0.1"], "--alpha2 is an option of --online"),
    ];
    for (args, want) in cases {
        let (code, so, se) = c40emu(&d, args);
        assert_eq!(code, Some(1), "{args:?}\n{so}\n{se}");
        assert!(se.contains(want) && !se.contains("panicked"), "{args:?}: {se}");
    }
}

/// Bad input: each message names the option or the file; nothing panics.
#[test]
fn online_bad_input_is_named() {
    let d = test_dir("c40-cli-online-bad");
    let rows: String = (0..200).map(|k| format!("{k},{},{},{}\n", 6250 * k, (k % 7) * 100, (k % 5) * 50)).collect();
    std::fs::write(d.join("r.csv"), format!("sample,cycle,ch0,ch1\n{rows}")).unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100"], "--alpha"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha=-1"], "--alpha -1"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0"], "--alpha 0"),
        (&["identify", "r.csv", "--model", "sdof", "--fs", "100", "--alpha", "0.1"], "--alpha is an option of --online"),
        (&["identify", "r.csv", "--model", "sdof", "--fs", "100", "--csv", "x.csv"], "--csv is an option of --online"),
        (&["identify", "nope.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1"], "nope.csv"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--points", "1"], "need at least 2"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "20", "--alpha", "0.1"], "need at least 2"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--phase", "40"], "--phase 40"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--skip", "3"], "--skip"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "1e60"], "no C40 single"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--csv", "no/such/dir/x.csv"], "--csv no/such/dir/x.csv"),
        (&["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--store-every", "0"], "--store-every 0: must be 1..=100000"),
        (&["identify", "r.csv", "--online", "--model", "ddoff", "--fs", "100", "--alpha", "0.1", "--alpha2", "0.1", "--store-every", "100001"], "--store-every 100001"),
        (&["identify", "r.csv", "--model", "sdof", "--fs", "100", "--store-every", "3"], "--store-every is an option of --online"),
    ];
    for (args, want) in cases {
        let (code, so, se) = c40emu(&d, args);
        assert_eq!(code, Some(1), "{args:?}\n{so}\n{se}");
        assert!(se.contains(want) && !se.contains("panicked"), "{args:?}: {se}");
    }
    // Not a number: clap's usage error (exit 2), naming the option.
    let (code, _, se) = c40emu(&d, &["identify", "r.csv", "--online", "--model", "sdof", "--fs", "100", "--alpha", "0.1", "--store-every=-1"]);
    assert_eq!(code, Some(2), "{se}");
    assert!(se.contains("'--store-every <K>'") && !se.contains("panicked"), "{se}");
    // A good line on the same file, and the --csv written (atomically: no leftovers).
    let (code, so, se) = c40emu(&d, &["identify", "r.csv", "--online", "--model", "sdof", "--fs", "400", "--alpha", "0.1", "--csv", "ok.csv"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let (_, rows) = csv(&d.join("ok.csv"));
    assert_eq!(rows.len(), 20, "200 frames at counter == 10");
}
