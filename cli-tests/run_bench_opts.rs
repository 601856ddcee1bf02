//! `c40emu run`'s bench options (`--bench-config`, `--bench-set`), the kernels' effective
//! rate (`--decimate`) and the bench's own modal parameters in the summary.

use std::path::{Path, PathBuf};
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("c40-cli-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `c40emu run --out OUT --no-plots extra…` in `d`: (exit code, stdout, stderr).
fn run_in(d: &Path, out: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .current_dir(d)
        .args(["run", "--out", out, "--no-plots"])
        .args(extra)
        .output()
        .unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// Column `col` of SDModPar.dat (w, z, a; 2999 lines each).
fn dat_column(path: &Path, col: usize) -> Vec<f64> {
    let t = std::fs::read_to_string(path).unwrap();
    let v: Vec<f64> = t.lines().map(|l| l.trim().parse().unwrap()).collect();
    assert_eq!(v.len(), 3 * 2999, "{}", path.display());
    v[col * 2999..(col + 1) * 2999].to_vec()
}

fn mean_last_tenth(v: &[f64]) -> f64 {
    let t = &v[v.len() - 300..];
    t.iter().sum::<f64>() / t.len() as f64
}

#[test]
fn bench_options_reach_the_bench_and_bad_ones_name_the_key_or_line() {
    let d = temp_dir("opts");
    // Typos and bad values: non-zero exit, the key named, nothing run.
    let (code, _, err) = run_in(&d, "o", &["--bench-set", "sensors.forc_v_per_n=0.1"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("unknown key `sensors.forc_v_per_n`") && err.contains("force_v_per_n"), "{err}");
    let (code, _, err) = run_in(&d, "o", &["--bench-set", "excitation.filter_order=99"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("`excitation.filter_order` = 99: must be 1..=10"), "{err}");
    std::fs::write(d.join("bad.json"), "{\n  \"sensors\": { \"force_v_per_n\": 0.1,, }\n}\n").unwrap();
    let (code, _, err) = run_in(&d, "o", &["--bench-config", "bad.json"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("bad.json:2:"), "{err}");
    let (code, _, err) = run_in(&d, "o", &["--bench-config", "missing.json"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("missing.json"), "{err}");
    assert!(!d.join("o").exists());

    // A file, then a switch over it: both reach the bench and its JSON facts.
    std::fs::write(d.join("b.json"), r#"{"sensors": {"force_v_per_n": 0.06}, "excitation": {"force_rms_n": 0.5}}"#).unwrap();
    let (code, so, se) = run_in(&d, "o", &["--bench", "sdof", "--bench-config", "b.json", "--bench-set", "sensors.force_v_per_n=0.1"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let j = json(&d.join("o/PCSDOF.json"));
    let b = &j["run"]["bench"];
    assert_eq!(b["bench"], "sdof");
    assert_eq!(b["force_v_per_n"], 0.1);
    assert_eq!(b["seed"], 1998);
    let m = &b["modes"][0];
    assert_eq!(m["f_hz"], 11.0);
    assert_eq!(m["modal_constant_per_kg"], 1.0);
    assert!((m["modal_constant_v_per_v"].as_f64().unwrap() - 0.3).abs() < 1e-12, "{m}");
    let warped = m["f_warped_hz"].as_f64().unwrap();
    assert!((warped - 11.0396).abs() < 1e-3, "{warped}");
    assert!(so.contains("bench 1     f = 11.0000 Hz (bilinear at 333.33 Hz: 11.0396 Hz)") && so.contains("= 0.3000 V/V"), "{so}");
    // Half the force, a hotter force channel: the same structure is still found.
    let w = dat_column(&d.join("o/SDModPar.dat"), 0);
    let hz = mean_last_tenth(&w) / std::f64::consts::TAU;
    assert!((hz - 11.0).abs() < 0.55, "{hz}");

    // The recorded input has no bench truth, and bench options conflict with it.
    let (code, _, err) = run_in(&d, "o2", &["--input", "x.csv", "--bench-set", "seed=3"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--bench-set") || err.contains("cannot be used"), "{err}");
}

#[test]
fn decimate_sets_the_kernel_rate_and_the_time_axis() {
    let d = temp_dir("dec");
    let (code, _, err) = run_in(&d, "o", &["--decimate", "0"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("--decimate 0"), "{err}");
    // Table 5.1 Case 1 (fs = 100 Hz, α = 0.01): the report measured ζ ≈ 0.011 and 11 Hz.
    let (code, so, se) = run_in(&d, "o", &["--bench", "sdof", "--decimate", "40"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let j = json(&d.join("o/PCSDOF.json"));
    assert_eq!(j["time_axis"]["samples_per_point"], 40);
    assert_eq!(j["time_axis"]["point_rate_hz"], 100.0);
    // 3000 points at 100 Hz, from the DM's first (calibration) frame.
    let t_last = j["time_axis"]["t_last_s"].as_f64().unwrap();
    assert!((29.9..30.1).contains(&t_last), "{t_last}");
    let warped = j["run"]["bench"]["modes"][0]["f_warped_hz"].as_f64().unwrap();
    assert!((warped - 11.4599).abs() < 1e-3, "{warped}");
    let hz = mean_last_tenth(&dat_column(&d.join("o/SDModPar.dat"), 0)) / std::f64::consts::TAU;
    assert!((hz - warped).abs() < 0.05 * warped, "{hz} vs {warped}\n{so}");
    let zeta = mean_last_tenth(&dat_column(&d.join("o/SDModPar.dat"), 1));
    assert!((0.005..0.02).contains(&zeta), "ζ {zeta}\n{so}");
}

/// Issue #7's modal-constant point where the physics allows it: §5.4.1 Table 5.1 Case 5
/// (fs = 100 Hz, α = 0.1: the report's "mode shape constant ... converges within 10
/// seconds"). With the force channel at 0.1 V/N (the conditioner gain is not in the report;
/// at this level the fs = 100 Hz runs show Table 5.1's trend: α = 0.01 still moving after
/// 3000 points, 0.03 sluggish, 0.1 and 0.2 converged) the on-line modal constant, mean of
/// the last 10 %, is within 15 % of the bench's 0.3 V/V. (The bilinear model at 100 Hz puts
/// it ≈ 8 % high: measured 0.3235.) At the printed kernel's 333 Hz the same bench does not
/// converge in 3000 points (`cli_run::sdof_kernel_modal_constant_within_15_percent`).
#[test]
fn table_5_1_case_5_modal_constant_converges_at_100_hz() {
    let d = temp_dir("case5");
    let (code, so, se) = run_in(
        &d,
        "o",
        &["--bench", "sdof", "--decimate", "40", "--set", "alpha=0.1", "--bench-set", "sensors.force_v_per_n=0.1"],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    let j = json(&d.join("o/PCSDOF.json"));
    let want = j["run"]["bench"]["modes"][0]["modal_constant_v_per_v"].as_f64().unwrap();
    let a = mean_last_tenth(&dat_column(&d.join("o/SDModPar.dat"), 2));
    assert!((a - want).abs() < 0.15 * want, "modal constant {a} vs {want}\n{so}");
    let got = j["modes"][0]["average"]["modal_constant"].as_f64().unwrap();
    assert!((got - a).abs() < 1e-3, "{got} {a}");
    let hz = mean_last_tenth(&dat_column(&d.join("o/SDModPar.dat"), 0)) / std::f64::consts::TAU;
    assert!((hz - 11.46).abs() < 0.05 * 11.46, "{hz}");
}
