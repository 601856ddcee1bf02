//! `c40emu run`'s bench options (`--bench-config`, `--bench-set`), the kernels' effective
//! rate (`--decimate`) and the bench's own modal parameters in the summary.

use std::path::Path;
use std::process::Command;

fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-bench-{tag}"))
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
/// converge in 3000 points (`run::sdof_kernel_modal_constant_within_15_percent`).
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

/// `c40emu identify …` in `d`: (exit code, stdout, stderr).
fn identify_in(d: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).current_dir(d).arg("identify").args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Where eq. 2.8–2.9 put a continuous mode (f Hz, ζ) sampled at fs: the exact sampled pole
/// z = exp(sT), s = −ζω + jω√(1−ζ²), is the section z² + a₁z + a₂ with a₁ = −2 Re z, a₂ = |z|²;
/// then eq. 2.8 and 2.9 as the report prints them. (f_bilinear Hz, ζ_bilinear)
fn bilinear_of_sampled_mode(f_hz: f64, zeta: f64, fs: f64) -> (f64, f64) {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let (re, im) = (-zeta * w / fs, w * (1.0 - zeta * zeta).sqrt() / fs);
    let (a1, a2) = (-2.0 * re.exp() * im.cos(), (2.0 * re).exp());
    let omega = 2.0 * fs * ((1.0 + a1 + a2) / (1.0 - a1 + a2)).sqrt();
    (omega / std::f64::consts::TAU, 2.0 * fs * (1.0 - a2) / (omega * (1.0 - a1 + a2)))
}

/// The issue's acceptance command: §5.5's numerical example on the emulated lab. At 64 Hz
/// the kernel's bilinear formulas put the 11 Hz / 0.01 system at ≈ 12.2 Hz / 0.012; the
/// corrected values (eq. 5.6–5.8) are ≈ 11 Hz / 0.01.
#[test]
fn fs_64_sdof_prints_the_kernels_and_the_corrected_mode() {
    let d = temp_dir("fs64");
    let (code, so, se) = run_in(&d, "o", &["--kernel", "sdof", "--bench", "sdof", "--fs", "64", "--set", "alpha=0.1", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    // 64 Hz = 8000 Hz / 125 (§4.1.4's 8 kHz set: AMELIA Control 0xF3, User Control 0xA8A0).
    assert!(so.contains("--fs 64: DM at 8000 Hz (AMELIA Control 0xF3, User Control 0xA8A0), counter == 125: fs = 64.0000 Hz exactly"), "{so}");
    let j = json(&d.join("o/PCSDOF.json"));
    assert_eq!(j["time_axis"]["adc_rate_hz"], 8000.0);
    assert_eq!(j["time_axis"]["decimation"], 125);
    let (fb, zb) = bilinear_of_sampled_mode(11.0, 0.01, 64.0);
    println!("eq. 2.8-2.9 of the sampled 11 Hz / 0.01 mode at 64 Hz: {fb:.4} Hz, ζ {zb:.5}\n{so}");
    assert!((fb - 12.2).abs() < 0.05 && (zb - 0.012).abs() < 0.001, "{fb} {zb}");
    let avg = &j["modes"][0]["average"];
    let (kf, kz) = (f(&avg["f_hz"]), f(&avg["zeta"]));
    assert!((kf - fb).abs() < 0.01 * fb, "kernel {kf} Hz vs {fb}");
    assert!((kz - zb).abs() < 0.25 * zb, "kernel ζ {kz} vs {zb}");
    let c = &j["corrected"]["modes"][0]["average"];
    let (cf, cz) = (f(&c["f_hz"]), f(&c["zeta"]));
    assert!((cf - 11.0).abs() < 0.01 * 11.0, "corrected {cf} Hz");
    assert!((cz - 0.01).abs() < 0.25 * 0.01, "corrected ζ {cz}");
    assert_eq!(j["corrected"]["fs_hz"], 64.0);
    // Both on the console.
    assert!(so.contains(&format!("f = {kf:.4} Hz")) && so.contains(&format!("mean of last 10 % f = {cf:.4} Hz")), "{so}");
    // The CSV has the corrected columns; the budget period follows the DM rate.
    let csv = std::fs::read_to_string(d.join("o/PCSDOF.csv")).unwrap();
    assert!(csv.starts_with("i,t_s,omega1_rad_s,f1_hz,zeta1,modal_constant1,W1,W2,W3,f1_corrected_hz,zeta1_corrected\n"));
    assert!(so.contains("of a 3125-cycle period"), "{so}");
}

/// The same correction computed on the DSP (C40SDOFZ.C, our compiler): its stored ω and ζ
/// equal the host's eq. 5.6–5.8 of the stored weights to single precision, and the ISR fits
/// its period with the log/atan it carries.
#[test]
fn sdof_z_kernel_computes_the_correction_in_the_isr() {
    let d = temp_dir("sdofz");
    let (code, so, se) = run_in(
        &d,
        "o",
        &["--kernel", "sdof-z", "--bench", "sdof", "--fs", "64", "--set", "alpha=0.1", "--kernel-opt", "record_points=600", "--budget-report", "b.json", "--fail-over-budget", "--no-progress"],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    let csv = std::fs::read_to_string(d.join("o/PCSDOF.csv")).unwrap();
    let mut compared = 0;
    for row in csv.lines().skip(100) {
        let c: Vec<&str> = row.split(',').collect();
        let (dsp_f, dsp_z) = (c[3].parse::<f64>().unwrap(), c[4].parse::<f64>().unwrap());
        // W2, W3 (columns 7, 8) → eq. 5.6–5.8 here, in f64, independently of the host code.
        let (a1, a2) = (-c[7].parse::<f64>().unwrap(), -c[8].parse::<f64>().unwrap());
        if a2 - a1 * a1 / 4.0 <= 0.0 {
            continue;
        }
        let (lnr, th) = (0.5 * a2.ln(), (a2 - a1 * a1 / 4.0).sqrt().atan2(-a1 / 2.0));
        let w = 64.0 * (lnr * lnr + th * th).sqrt();
        let z = (64.0 * lnr).abs() / w;
        assert!((dsp_f - w / std::f64::consts::TAU).abs() < 2e-5 * dsp_f, "{row}: {}", w / std::f64::consts::TAU);
        assert!((dsp_z - z).abs() < 1e-3 * z + 1e-6, "{row}: {z}");
        compared += 1;
    }
    assert!(compared > 400, "{compared}");
    let b = json(&d.join("b.json"));
    println!("{}", serde_json::to_string(&b["service"]).unwrap_or_default());
    assert!(so.contains("within budget"), "{so}");
}

/// Acceptance of issue 18 item 2: a recording of §3.2's chain at 128 Hz with chapter 3's
/// Tustin plant gives the report's seven off-line weights to 3 decimals.
#[test]
fn identify_a_tustin_recording_gives_the_printed_weights() {
    let d = temp_dir("ident");
    let (code, so, se) = run_in(
        &d,
        "o",
        &["--kernel", "sdof", "--bench", "2dof", "--fs", "128", "--bench-set", "plant.discretization=tustin", "--bench-set", "sensors.noise_rms_v=[0,0]", "--kernel-opt", "record_points=600", "--record-adc", "rec.csv", "--no-progress"],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    let (code, so, se) = identify_in(&d, &["rec.csv", "--model", "2dof", "--fs", "128", "--json", "id.json"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    println!("{so}");
    let j = json(&d.join("id.json"));
    assert_eq!(j["decimation"], 125);
    let printed = [1.2213, -1.1787, 1.1706, -0.9650, 0.0902, 0.1760, 0.0857];
    for (i, p) in printed.iter().enumerate() {
        let w = f(&j["weights"][i]);
        assert!((w - p).abs() < 5e-4, "W{} = {w}, printed {p}", i + 1);
    }
    // §3.2's off-line modes: 74.1 rad/s ζ 0.004, 326 rad/s ζ 0.016.
    let m = &j["modes"];
    assert!((f(&m[0]["bilinear"]["omega_rad_s"]) - 74.1).abs() < 0.1 && (f(&m[0]["bilinear"]["zeta"]) - 0.004).abs() < 5e-4, "{m}");
    assert!((f(&m[1]["bilinear"]["omega_rad_s"]) - 326.0).abs() < 0.5 && (f(&m[1]["bilinear"]["zeta"]) - 0.016).abs() < 5e-4, "{m}");
    // Bad rates are named: 16 kHz is not a whole multiple of 100 Hz·… (160 is).
    let (code, _, err) = identify_in(&d, &["rec.csv", "--model", "2dof", "--fs", "150"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("not a whole multiple") && err.contains("16000"), "{err}");
    let (code, _, err) = identify_in(&d, &["nope.csv", "--model", "sdof", "--fs", "100"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("nope.csv"), "{err}");
}

/// `--kernel-opt` and `--fs`'s nearest rate: the host's reads and time axis follow what the
/// built kernel does; ddoff's bilinear frequency is at its rate, not its stored-point rate.
#[test]
fn kernel_opts_nearest_rate_and_the_ddoff_bilinear_rate() {
    let d = temp_dir("kopt");
    let (code, so, se) = run_in(&d, "o", &["--kernel", "sdof", "--kernel-opt", "record_points=300", "--kernel-opt", "store_every=2", "--kernel-opt", "filter=off", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let j = json(&d.join("o/PCSDOF.json"));
    assert_eq!(j["buf_size"], 300);
    assert_eq!(j["time_axis"]["samples_per_point"], 24);
    assert_eq!(j["time_axis"]["decimation"], 12);
    let lines = std::fs::read_to_string(d.join("o/SDModPar.dat")).unwrap().lines().count();
    assert_eq!(lines, 3 * 299);
    // 300 points × 24 samples / 4 kHz after the first frame (the calibration second).
    let t_last = f(&j["time_axis"]["t_last_s"]);
    assert!((t_last - (f(&j["time_axis"]["first_sample_s"]) + 300.0 * 24.0 / 4000.0)).abs() < 1e-9, "{t_last}");
    let (code, _, err) = run_in(&d, "o2", &["--kernel-opt", "depth=3"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("unknown option `depth`"), "{err}");

    // 110 Hz (§3.2 Case 1) is no table rate over a whole counter: the nearest is 12000/109.
    let (code, so, se) = run_in(&d, "o3", &["--kernel", "sdof", "--fs", "110", "--kernel-opt", "record_points=100", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(so.contains("DM at 12000 Hz") && so.contains("counter == 109") && so.contains("nearest to the 110 Hz asked"), "{so}");

    // C40DDOFF.C identifies at fs = 4000/N and stores every 2nd result: its bilinear model
    // is at fs. At N = 10 (400 Hz) the 50 Hz beam mode shows at (400/π)·tan(π·50/400).
    let (code, so, se) = run_in(&d, "o4", &["--kernel", "ddoff", "--bench", "beam2", "--decimate", "10", "--kernel-opt", "record_points=100", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let want = 400.0 / std::f64::consts::PI * (std::f64::consts::PI * 50.0 / 400.0).tan();
    assert!(so.contains(&format!("bilinear at 400.00 Hz: {want:.4} Hz")), "{want}\n{so}");
}

/// `--spectrum` on chapter 3's Tustin plant at 200 Hz (Fig. 3.10): the response's spectrum
/// peaks at the first mode and at the second mode pulled down by eq. 5.1, (fs/π)·atan(πf/fs)
/// ≈ 43.5 Hz for 51.86 Hz ("around 45 Hz instead of the expected 52 Hz").
#[test]
fn spectrum_of_the_tustin_plant_shows_figure_3_10s_warped_second_mode() {
    let d = temp_dir("spec");
    let (code, so, se) = run_in(&d, "o", &["--kernel", "ddof", "--bench", "2dof", "--bench-set", "plant.discretization=tustin", "--bench-set", "sensors.noise_rms_v=[0,0]", "--spectrum", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    let csv = std::fs::read_to_string(d.join("o/spectrum.csv")).unwrap();
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let c: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            (c[0], c[1])
        })
        .collect();
    let peak_in = |lo: f64, hi: f64| rows.iter().filter(|r| (lo..hi).contains(&r.0)).max_by(|a, b| a.1.total_cmp(&b.1)).unwrap().0;
    let pi = std::f64::consts::PI;
    let (f1, f2) = (11.797, 51.859);
    let (t1, t2) = (200.0 / pi * (pi * f1 / 200.0).atan(), 200.0 / pi * (pi * f2 / 200.0).atan());
    let df = rows[1].0 - rows[0].0;
    let (p1, p2) = (peak_in(5.0, 25.0), peak_in(30.0, 60.0));
    println!("peaks {p1} {p2} Hz; eq. 5.1: {t1:.3} {t2:.3} Hz; bin {df}");
    assert!((p1 - t1).abs() <= 1.5 * df && (p2 - t2).abs() <= 1.5 * df, "{p1} {p2}");
    assert!((p2 - f2).abs() > 5.0);
    assert!(csv.contains(&format!("mode 2 Tustin plant {t2:.2} Hz")), "{csv}");
    // The temporary recording is gone; the files are listed.
    assert!(std::fs::read_dir(d.join("o")).unwrap().all(|e| !e.unwrap().file_name().to_string_lossy().starts_with(".spectrum")));
    assert!(so.contains("spectrum.csv"), "{so}");
    // The off-line column of the summary: the report's least squares on the same samples.
    // On the Tustin plant eq. 2.8 gives the structure's own modes back (§5.5: the two
    // bilinear transforms cancel), §3.2's 11.8 and 52 Hz. (With the default 1 mV sensor
    // noise the equation-error fit is biased: 11.99 Hz, ζ 0.08.)
    let j = json(&d.join("o/PCDDOF.json"));
    let off = &j["run"]["offline"];
    assert_eq!(off["decimation"], 20);
    let fb = |i: usize| f(&off["modes"][i]["bilinear"]["f_hz"]);
    assert!((fb(0) - f1).abs() < 0.005 * f1 && (fb(1) - f2).abs() < 0.005 * f2, "{off}");
    assert!(so.contains("off-line 2  least squares"), "{so}");
}

/// `--probe`: globals watched through the trace path, without changing the kernel. The
/// rows where `index` steps to i+1 hold the W1 the kernel stored in WW1[i] (SDWeight.dat),
/// and every row satisfies the kernel's own `e = yk-yout` (both read from memory).
#[test]
fn probes_sample_globals_at_isr_exits() {
    let d = temp_dir("probe");
    let (code, so, se) = run_in(
        &d,
        "o",
        &["--kernel", "sdof", "--bench", "sdof", "--adc-lag-frames", "none", "--kernel-opt", "record_points=200", "--probe", "index:i", "--probe", "W1", "--probe", "e", "--probe", "yk", "--probe", "yout", "--probe-on-change", "--no-progress"],
    );
    assert_eq!(code, Some(0), "{so}\n{se}");
    let csv = std::fs::read_to_string(d.join("o/probes.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("cycle,t_s,index,W1,e,yk,yout"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let ww1: Vec<f64> = std::fs::read_to_string(d.join("o/SDWeight.dat")).unwrap().lines().take(199).map(|l| l.trim().parse().unwrap()).collect();
    let mut matched = 0;
    for r in &rows {
        assert!((r[1] - r[0] / 25.0e6).abs() < 1e-12);
        assert!((r[4] - (r[5] - r[6])).abs() <= 1e-6 * r[5].abs().max(r[6].abs()).max(1e-9), "{r:?}");
        let i = r[2] as usize;
        if (2..200).contains(&i) {
            // SDWeight.dat holds WW1[1..199] with 5 decimals.
            assert!((r[3] - ww1[i - 2]).abs() <= 6e-6, "index {i}: {} vs {}", r[3], ww1[i - 2]);
            matched += 1;
        }
    }
    assert!(matched >= 190, "{matched}");
    assert!(so.contains("probes      "), "{so}");
    let (code, _, err) = run_in(&d, "o2", &["--probe", "nosuch"]);
    assert_ne!(code, Some(0));
    assert!(err.contains("no symbol `nosuch`"), "{err}");
}

/// A hand-built kernel's time axis follows what it really does: built from C40SDOF.C with
/// the 8 kHz register set (§4.1.4: AMELIA Control 0xF3, User Control 0xA8A0) and counter 24,
/// the DM's programmed rate replaces the assumed 4 kHz, and the ISR calls per stored point
/// (24, not PCSDOF's 12) are reported.
#[test]
fn a_hand_built_kernels_time_axis_follows_the_dm_it_programmed() {
    let d = temp_dir("file");
    let src = include_str!("../isr-kernel/kernels/C40SDOF.C").replace("= 0xA8E00000;", "= 0xA8A00000;").replace("if(counter == 12)", "if(counter == 24)");
    std::fs::write(d.join("K8.C"), src).unwrap();
    std::fs::write(d.join("K8.CMD"), include_str!("../isr-kernel/cmd/C40SDOF.CMD")).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).current_dir(&d).args(["build", "K8.C", "--cmd", "K8.CMD", "-o", "K8.OUT"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (code, so, se) = run_in(&d, "o", &["K8.OUT", "--kernel", "sdof", "--no-progress"]);
    assert_eq!(code, Some(0), "{so}\n{se}");
    assert!(so.contains("the kernel programmed the DM for 8000 Hz, not the 4000 Hz assumed"), "{so}");
    assert!(so.contains("≈ 24 per point"), "{so}");
    let j = json(&d.join("o/PCSDOF.json"));
    assert_eq!(j["time_axis"]["adc_rate_hz"], 8000.0);
}

/// A bench value serde refuses (a whole number given as 2.5) names the option that set it:
/// the `--bench-set KEY=VALUE` or the `--bench-config FILE` that last set the key or a key
/// above it; a later option that set another key is not blamed.
#[test]
fn a_refused_bench_value_names_the_option_that_set_it() {
    let d = temp_dir("setby");
    let refused = |extra: &[&str]| -> String {
        let (code, out, err) = run_in(&d, "o", extra);
        assert_eq!(code, Some(1), "{extra:?}: {out}");
        let msgs: Vec<&str> = err.lines().filter(|l| l.starts_with("c40emu:")).collect();
        assert_eq!(msgs.len(), 1, "{extra:?}: {err}");
        msgs[0].to_string()
    };
    let u32_2_5 = "invalid type: floating point `2.5`, expected u32 (a whole number 0..=4294967295)";
    let m = refused(&["--bench-set", "oversample=2.5"]);
    assert!(m.ends_with(&format!("bench options: `oversample`: {u32_2_5}; set by --bench-set oversample=2.5")), "{m}");
    std::fs::write(d.join("f.json"), r#"{"excitation": {"filter_order": 2.5}}"#).unwrap();
    std::fs::write(d.join("seed.json"), r#"{"seed": 5}"#).unwrap();
    let m = refused(&["--bench-config", "f.json", "--bench-set", "seed=4"]);
    assert!(m.ends_with(&format!("bench options: `excitation.filter_order`: {u32_2_5}; set by --bench-config f.json")), "{m}");
    let m = refused(&["--bench-config", "seed.json", "--bench-set", "excitation.filter_order=2.5"]);
    assert!(m.ends_with("; set by --bench-set excitation.filter_order=2.5"), "{m}");
    // The file set the key, a later --bench-set replaced the object above it: the switch.
    std::fs::write(d.join("order.json"), r#"{"excitation": {"filter_order": 2}}"#).unwrap();
    let m = refused(&["--bench-config", "order.json", "--bench-set", "excitation={\"filter_order\": 2.5}"]);
    assert!(m.ends_with(&format!("`excitation.filter_order`: {u32_2_5}; set by --bench-set excitation={{\"filter_order\": 2.5}}")), "{m}");
    assert!(!d.join("o").exists());
}
