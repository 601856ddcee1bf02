//! `c40emu reproduce` end to end (a module of `run`).
//!
//! - §5.5 with the embedded cases, two seeds: every row's emulated value against what the
//!   report's own equations give for the case's setting, evaluated here (eq. 2.8–2.9 on the
//!   exactly sampled continuous pole; eq. 5.6–5.8 on the same pole), and every verdict
//!   against the row's printed value and tolerance;
//! - a tiny cases file (short runs on §3.1's bench): the same bytes for `--jobs 1`,
//!   `--jobs 2` and two shards merged; verdict rules (✓, ≈, ✗, not yet runnable, `than`);
//! - errors: an unknown section, a bad cases file (file:line:col), a bad row;
//! - the README's "How close to the report" section is the committed output's summary.

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::{c40emu, ok};

fn dir(tag: &str) -> crate::TestDir {
    super::temp_dir(&format!("repro-{tag}"))
}

fn json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The rows of reproduction.json.
fn rows(out: &Path) -> Vec<serde_json::Value> {
    let j = json(&out.join("reproduction.json"));
    j["evaluation"]["sections"].as_array().unwrap().iter().flat_map(|s| s["rows"].as_array().unwrap().clone()).collect()
}

fn row<'a>(rows: &'a [serde_json::Value], item_starts: &str) -> &'a serde_json::Value {
    rows.iter().find(|r| r["item"].as_str().unwrap().starts_with(item_starts)).unwrap_or_else(|| panic!("no row `{item_starts}`"))
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// A continuous pole (f Hz, ζ) sampled exactly at fs: the coefficients of z² + a₁z + a₂
/// whose roots are e^{sT}.
fn sampled_pole(f_hz: f64, zeta: f64, fs: f64) -> (f64, f64) {
    let w = TAU * f_hz;
    let (re, im) = (-zeta * w / fs, w * (1.0 - zeta * zeta).sqrt() / fs);
    (-2.0 * re.exp() * im.cos(), (2.0 * re).exp())
}

/// Eq. 2.8 and 2.9 (the bilinear inverse the kernel computes): (f Hz, ζ).
fn bilinear(a1: f64, a2: f64, fs: f64) -> (f64, f64) {
    let w = 2.0 * fs * ((1.0 + a1 + a2) / (1.0 - a1 + a2)).sqrt();
    (w / TAU, 2.0 * fs * (1.0 - a2) / (w * (1.0 - a1 + a2)))
}

/// Eq. 5.6–5.8: z = −a₁/2 ± j√(a₂ − a₁²/4), s = fs·ln z, ωn = |s|, ζ = |Re s|/ωn.
fn z_domain(a1: f64, a2: f64, fs: f64) -> (f64, f64) {
    let (re, im) = (-a1 / 2.0, (a2 - a1 * a1 / 4.0).sqrt());
    let (sr, si) = (fs * (re * re + im * im).sqrt().ln(), fs * im.atan2(re));
    let wn = (sr * sr + si * si).sqrt();
    (wn / TAU, sr.abs() / wn)
}

/// The verdict a row with `value ± rel` must get for `x` (the rule of REPRODUCTION.md).
fn verdict(x: f64, value: f64, rel: f64) -> &'static str {
    let d = (x - value).abs() / value.abs();
    if d <= rel {
        "pass"
    } else if d <= 2.0 * rel {
        "close"
    } else {
        "fail"
    }
}

fn sec_5_5() -> &'static Path {
    static R: OnceLock<PathBuf> = OnceLock::new();
    R.get_or_init(|| {
        let d = crate::shared_test_dir("c40-cli-run-repro-s55");
        ok(&d, &["reproduce", "sec-5.5", "--seeds", "2", "--jobs", "2", "--no-progress", "--out", "out"]);
        d.join("out")
    })
}

#[test]
fn sec_5_5_rows_follow_the_reports_equations() {
    let out = sec_5_5();
    let rows = rows(out);
    assert_eq!(rows.len(), 6, "{rows:?}");
    // §5.5's setting: §3.1's system (11 Hz, ζ 0.01), the continuous plant, the kernel at
    // 64 Hz (`fs = 64`: the DM at 8 kHz over 125).
    let fs = 64.0;
    let (a1, a2) = sampled_pole(11.0, 0.01, fs);
    let (fb, zb) = bilinear(a1, a2, fs);
    let (fz, zz) = z_domain(a1, a2, fs);
    // The report's equations agree with each other: eq. 2.8 of a sampled pole is the tan law
    // (eq. 5.2, Ω = ωT) to first order in ζ, and eq. 5.6–5.8 give the pole back.
    assert!((fb - fs / PI * (PI * 11.0 / fs).tan()).abs() < 0.01, "{fb}");
    assert!((fz - 11.0).abs() < 1e-9 && (zz - 0.01).abs() < 1e-12, "{fz} {zz}");
    // …and the report's printed values are what they give (12.2 Hz, 0.012; 11 Hz, 0.01).
    assert!((fb - 12.2).abs() < 0.05 && (zb - 0.012).abs() < 0.0006, "{fb} {zb}");
    for (item, want, tol_emulated, printed, rel) in [
        ("f, old", fb, 0.01, 12.2, 0.02),
        ("ζ, old", zb, 0.05, 0.012, 0.15),
        ("f, new", fz, 0.01, 11.0, 0.02),
        ("ζ, new", zz, 0.05, 0.01, 0.2),
        // C40SDOFZ.C: eq. 5.6–5.8 on the C40 itself.
        ("f, computed in the ISR", fz, 0.01, 11.0, 0.02),
        ("ζ, computed in the ISR", zz, 0.05, 0.01, 0.2),
    ] {
        let r = row(&rows, item);
        let m = f(&r["median"]);
        assert!((m - want).abs() <= tol_emulated * want, "{item}: emulated {m}, the report's equations give {want}");
        assert_eq!(f(&r["target"]), printed, "{item}");
        assert_eq!(r["verdict"].as_str().unwrap(), verdict(m, printed, rel), "{item}: {r}");
        assert_eq!(r["verdict"].as_str().unwrap(), "pass", "{item}: {r}");
        let vals = r["values"].as_array().unwrap();
        assert_eq!(vals.iter().map(|v| v["seed"].as_u64().unwrap()).collect::<Vec<_>>(), [1, 2], "{item}");
        let (lo, hi) = (f(&r["min"]), f(&r["max"]));
        assert!(lo <= m && m <= hi, "{item}: {lo} {m} {hi}");
    }
    let md = std::fs::read_to_string(out.join("REPRODUCTION.md")).unwrap();
    assert!(md.contains("| f, old approach (eq. 2.8) | 12.2 Hz |") && md.contains("| ✓ |"), "{md}");
    let csv = std::fs::read_to_string(out.join("reproduction.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7, "{csv}");
    assert!(out.join("plots/fig-s55.png").is_file() && out.join("summary.md").is_file());
    assert_eq!(f(&row(&rows, "f, old")["fs_hz"]), fs, "the kernel's rate");
    // The figure's reference lines: §3.1's mode, true and warped by the tan law (eq. 5.2).
    let runs = json(&out.join("runs.json"));
    let refs = runs["records"].as_array().unwrap().iter().find_map(|r| r["series"]["refs"].as_array().cloned()).expect("a series with references");
    let of = |col: &str| -> Vec<f64> {
        let c = refs.iter().find(|c| c[0] == col).unwrap_or_else(|| panic!("no references for {col}: {refs:?}"));
        c[1].as_array().unwrap().iter().map(|l| f(&l[1])).collect()
    };
    let warped = fs / PI * (PI * 11.0 / fs).tan();
    let fr = of("f1_hz");
    assert!(fr.len() == 2 && fr[0] == 11.0 && (fr[1] - warped).abs() < 1e-9, "{fr:?} against 11 and {warped}");
    assert_eq!(of("zeta1")[0], 0.01);
    let svg = std::fs::read_to_string(out.join("plots/fig-s55.svg")).unwrap();
    assert!(svg.contains("bench f = 11.000 Hz") && svg.contains(&format!("{warped:.3} Hz")), "the figure draws the references");
}

/// A cases file of short runs on §3.1's bench (150 stored points after a 0.1 s lag): α 0.1
/// identifies the 11 Hz mode, α 3 diverges (NLMS is stable only for 0 < α < 2).
const TINY: &str = r#"
version = 7
default_seeds = 2
[[features]]
id = "later"
text = "something later"
[[sections]]
id = "one"
title = "One"
[[sections]]
id = "two"
title = "Two"
[[cases]]
id = "a"
section = "one"
title = "α 0.1, 400 Hz"
cite = "here"
setting = "short"
run = { kernel = "sdof", bench = "sdof", decimate = 10, points = 150, adc_lag = 0.1, set = { alpha = 0.1 } }
figure = "Fig. X"
[[cases.rows]]
item = "f within 50 %"
report = "11 Hz"
metric = "f1_med_hz"
value = 11.0
rel = 0.5
[[cases.rows]]
item = "f within 0.0001 %"
report = "11 Hz"
metric = "f1_med_hz"
value = 11.0
rel = 0.000001
miss = { category = "bench-uncertainty", reason = "too tight on purpose" }
[[cases.rows]]
item = "settles"
report = "in 100 s"
metric = "settle_f1_s"
op = "<"
value = 100
[[cases.rows]]
item = "stable"
report = "no overflow"
metric = "diverged"
op = "<="
value = 0
[[cases]]
id = "b"
section = "two"
title = "α 3"
cite = "there"
setting = "short"
run = { kernel = "sdof", bench = "sdof", decimate = 10, points = 150, adc_lag = 0.1, set = { alpha = 3.0 } }
[[cases.rows]]
item = "diverges more than a"
report = "-"
metric = "diverged"
op = ">"
than = "a"
[[cases]]
id = "c"
section = "two"
title = "later"
cite = "nowhere"
setting = "-"
needs = ["later"]
[[cases.rows]]
item = "some day"
report = "-"
metric = "not_yet_a_metric"
value = 1
rel = 0.1
"#;

const OUTPUTS: [&str; 9] = [
    "REPRODUCTION.md",
    "reproduction.csv",
    "reproduction.json",
    "summary.md",
    "runs.json",
    "plots/fig-a.png",
    "plots/fig-a.svg",
    "plots/convergence-one.png",
    "plots/warping.png",
];

fn same(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        match (x, y) {
            (Ok(x), Ok(y)) => assert!(x == y, "{f} differs between {} and {}", a.display(), b.display()),
            (Err(_), Err(_)) => {}
            _ => panic!("{f}: in one of {} and {} only", a.display(), b.display()),
        }
    }
}

#[test]
fn tiny_cases_same_bytes_for_any_jobs_or_shards_and_the_verdict_rules() {
    let d = dir("tiny");
    std::fs::write(d.join("cases.toml"), TINY).unwrap();
    let base = ["reproduce", "--cases", "cases.toml", "--no-progress"];
    let so = ok(&d, &[&base[..], &["--jobs", "1", "--out", "j1"]].concat());
    assert!(so.contains("one") && so.contains("files"), "{so}");
    ok(&d, &[&base[..], &["all", "--jobs", "2", "--out", "j2"]].concat());
    ok(&d, &[&base[..], &["--shard", "0/2", "--out", "s0"]].concat());
    ok(&d, &[&base[..], &["--shard", "1/2", "--out", "s1"]].concat());
    assert!(!d.join("s0/REPRODUCTION.md").exists(), "a shard writes only runs.json");
    ok(&d, &["reproduce", "merge", "s0", "s1", "--out", "merged"]);
    same(&d.join("j1"), &d.join("j2"), &OUTPUTS);
    same(&d.join("j1"), &d.join("merged"), &OUTPUTS);
    let r = rows(&d.join("j1"));
    let v = |item: &str| row(&r, item)["verdict"].as_str().unwrap().to_string();
    assert_eq!(v("f within 50"), "pass");
    assert_eq!(v("f within 0.0001"), "fail");
    assert_eq!(row(&r, "f within 0.0001")["category"], "bench-uncertainty");
    assert_eq!(v("stable"), "pass");
    assert_eq!(v("diverges more"), "pass", "α 3 diverges, α 0.1 does not");
    assert_eq!(v("some day"), "not-runnable");
    assert!(row(&r, "some day")["reason"].as_str().unwrap().contains("needs something later"));
    // Two seeds, one run each per case and seed: 4 runs.
    assert_eq!(json(&d.join("j1/runs.json"))["records"].as_array().unwrap().len(), 4);
    // One section: only its cases run, plus the ones its rows compare with.
    ok(&d, &[&base[..], &["two", "--seeds", "1", "--out", "two"]].concat());
    assert_eq!(json(&d.join("two/runs.json"))["records"].as_array().unwrap().len(), 2);
    let md = std::fs::read_to_string(d.join("two/REPRODUCTION.md")).unwrap();
    assert!(md.contains("## Two") && !md.contains("## One"), "{md}");
    // A merge refuses a missing shard.
    let (code, _, se) = c40emu(&d, &["reproduce", "merge", "s0", "--out", "m2"]);
    assert!(code != Some(0) && se.contains("shards 1/2 are missing"), "{se}");
}

#[test]
fn reproduce_errors_are_one_clear_message() {
    let d = dir("errors");
    let (code, _, se) = c40emu(&d, &["reproduce", "table-9.9"]);
    assert!(code != Some(0) && se.contains("unknown section `table-9.9`") && se.contains("table-5.1"), "{se}");
    std::fs::write(d.join("bad.toml"), "version = 1\ndefault_seeds = 1\nsections = 3\n").unwrap();
    let (code, _, se) = c40emu(&d, &["reproduce", "--cases", "bad.toml"]);
    assert!(code != Some(0) && se.contains("bad.toml:3:"), "{se}");
    std::fs::write(d.join("row.toml"), TINY.replace("rel = 0.5\n", "")).unwrap();
    let (code, _, se) = c40emu(&d, &["reproduce", "--cases", "row.toml"]);
    assert!(code != Some(0) && se.contains("case `a`: row 1 (`f within 50 %`)") && se.contains("exactly one of `rel` and `abs`"), "{se}");
    std::fs::write(d.join("sym.toml"), TINY.replace("alpha = 0.1", "alfa = 0.1")).unwrap();
    let (code, _, se) = c40emu(&d, &["reproduce", "--cases", "sym.toml"]);
    assert!(code != Some(0) && se.contains("case a") && se.contains("alfa"), "{se}");
    // A case's run with keys that exclude each other: at the second key, as `run --config`.
    let conf = TINY.replace("decimate = 10, points", "decimate = 10, fs = 400, points");
    let line = conf.lines().position(|l| l.contains("fs = 400")).unwrap() + 1;
    let col = conf.lines().nth(line - 1).unwrap().find("fs = 400").unwrap() + 1;
    std::fs::write(d.join("conf.toml"), &conf).unwrap();
    let (code, _, se) = c40emu(&d, &["reproduce", "--cases", "conf.toml"]);
    let want = format!("conf.toml:{line}:{col}: case `a`: `decimate` and `fs` (--decimate, --fs) exclude each other");
    assert!(code != Some(0) && se.contains(&want), "{se}\nwanted {want}");
    let (code, _, se) = c40emu(&d, &["reproduce", "--seeds", "0"]);
    assert!(code != Some(0) && se.contains("--seeds 0"), "{se}");
    let (code, _, se) = c40emu(&d, &["reproduce", "--seeds", "100000"]);
    assert!(code != Some(0) && se.contains("--seeds 100000: 1 to 100"), "{se}");
    let (code, _, se) = c40emu(&d, &["reproduce", "--cases", "."]);
    assert!(code != Some(0) && se.contains("--cases .: is a directory"), "{se}");
}

#[test]
fn readme_section_is_the_committed_summary() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let begin = "<!-- reproduce:summary begin";
    let end = "<!-- reproduce:summary end -->";
    let b = readme.find(begin).expect("README has the reproduce:summary section");
    let b = b + readme[b..].find('\n').unwrap() + 1;
    let e = readme.find(end).unwrap();
    let summary = std::fs::read_to_string(root.join("docs/reproduction/summary.md")).unwrap();
    let linked = summary.replace("](REPRODUCTION.md", "](docs/reproduction/REPRODUCTION.md");
    assert_eq!(&readme[b..e], linked, "README's section is not docs/reproduction/summary.md: rerun `c40emu reproduce all --out docs/reproduction --readme README.md`");
    assert!(root.join("docs/reproduction/REPRODUCTION.md").is_file());
}
