//! The three host programs against a scripted target that sends known count words and
//! float arrays: the .dat files byte for byte (the expected text is computed here
//! independently, in integer arithmetic from the C4x words), the call sequence and console
//! text, the CSV and JSON, read failures, determinism, and atomic writes.

use c40_loader::coff::{self, styp, Coff, Section};
use c40_loader::host::{
    self, Executable, HostError, HostOptions, IsrCycles, OutputOptions, Program, ReadPolicy,
    RunFacts, TimeAxis,
};
use c40_loader::netapi::mock::{ScriptEnd, ScriptTarget};
use c40_loader::netapi::{NetApi, Rc};
use std::path::{Path, PathBuf};

const H1: u64 = 25_000_000;
const N: usize = 3000;

fn exe() -> Vec<u8> {
    let mut c = Coff::new_executable(0x8000_0000);
    let mut s = Section::with_data(".text", styp::TEXT, vec![0x0C80_0000; 8]);
    s.paddr = 0x8000_0000;
    s.vaddr = 0x8000_0000;
    c.sections.push(s);
    c.finish_executable();
    coff::to_bytes(&c).unwrap()
}

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("c40-host-programs-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Deterministic C4x single words of every kind: zero, exponent −127, the most negative
/// value (→ −∞), exact printf ties (k/64), huge (10^38-class) and tiny values, ordinary ones.
fn words(seed: u64) -> Vec<u32> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 33) as u32
    };
    (0..N)
        .map(|i| {
            let r = next();
            let f = next() & 0x00FF_FFFF; // sign + fraction
            let e: i32 = match (i % 40, r % 8) {
                (7, _) => return 0x8000_0000,                           // 0.0
                (8, _) => return 0x8100_0000 | f,                       // exponent -127 -> +0
                (9, _) if seed.is_multiple_of(3) => return 0x7F80_0000, // most negative -> -inf
                (10, _) => return 0xFA00_0000, // 1/64 = 0.015625: a tie at %.5f
                (11, _) => return 0xFB40_0000, // 3/64 = 0.046875: a tie the other way
                (12, _) => return 0xFA80_0000, // -1/32 (two's complement mantissa)
                (_, 0) => 100 + (r as i32 >> 3) % 28, // huge
                (_, 1) => -126 + (r as i32 >> 3) % 100, // tiny
                _ => -12 + (r as i32 >> 3) % 20, // ordinary
            };
            ((e as u8 as u32) << 24) | f
        })
        .collect()
}

/// The exact text `printf("%0.5f\n", (double)x)` gives for the IEEE value of C4x word `w`,
/// computed in integers: value = ±M·2^k exactly, then ×10^5 rounded half to even.
fn expected_line(w: u32) -> String {
    let e = (w >> 24) as u8 as i8 as i32;
    let neg = w & 0x0080_0000 != 0;
    let f = (w & 0x007F_FFFF) as u128;
    if e <= -127 {
        return "0.00000\n".into();
    }
    if neg && f == 0 && e == 127 {
        return "-inf\n".into();
    }
    // Magnitude M·2^(e−23): positive 1.f, negative −(2 − 0.f) = −(2^24 − f)·2^(e−23).
    let m: u128 = if neg { (1 << 24) - f } else { (1 << 23) | f };
    let k = e - 23;
    let sign = if neg { "-" } else { "" };
    if k >= 0 {
        return format!("{sign}{}.00000\n", m << k);
    }
    let sh = (-k) as u32;
    let scaled = m * 100_000; // value·10^5 = scaled / 2^sh
    let q = if sh >= 120 { 0 } else { scaled >> sh };
    let rem_twice = if sh >= 120 {
        0
    } else {
        (scaled - (q << sh)) << 1
    };
    let half = if sh >= 120 { 1 } else { 1u128 << sh };
    let q = if sh >= 120 {
        0
    } else if rem_twice > half || (rem_twice == half && q & 1 == 1) {
        q + 1
    } else {
        q
    };
    format!("{sign}{}.{:05}\n", q / 100_000, q % 100_000)
}

fn expected_dat(arrays: &[&Vec<u32>]) -> String {
    arrays
        .iter()
        .flat_map(|a| a[1..].iter().map(|&w| expected_line(w)))
        .collect()
}

struct Run {
    arrays: Vec<Vec<u32>>,
    target: ScriptTarget,
}

/// The kernel's stream: six `send_msg`s after `delay_s` of sampling, then (as the kernel's
/// main loop does) the first array again.
fn kernel_stream(seed: u64, delay_s: f64) -> Run {
    let arrays: Vec<Vec<u32>> = (0..6).map(|k| words(seed * 10 + k)).collect();
    let mut t = ScriptTarget::new(H1).wait_s(delay_s);
    for a in &arrays {
        t = t.send_msg(1, a);
    }
    t = t.send_msg(1, &arrays[0]).end(ScriptEnd::RunForever);
    Run { arrays, target: t }
}

fn run(
    program: Program,
    target: ScriptTarget,
    dir: &Path,
    policy: ReadPolicy,
) -> (
    Result<host::Received, HostError>,
    NetApi<ScriptTarget>,
    String,
) {
    let mut api = NetApi::with_seed_config(target);
    let mut console = Vec::new();
    let bytes = exe();
    let opts = HostOptions {
        out_dir: Some(dir.to_path_buf()),
        read_policy: policy,
        buf_size: None,
    };
    let r = host::run_program(
        &mut api,
        program,
        Executable::Bytes {
            name: program.spec().c40_file,
            bytes: &bytes,
        },
        &opts,
        &mut console,
    );
    (r, api, String::from_utf8(console).unwrap())
}

#[test]
fn expected_line_agrees_with_known_printf_outputs() {
    // Values checked against glibc printf("%0.5f") by hand.
    assert_eq!(expected_line(0x0000_0000), "1.00000\n");
    assert_eq!(expected_line(0xFA00_0000), "0.01562\n"); // 0.015625, tie to even
    assert_eq!(expected_line(0xFB40_0000), "0.04688\n"); // 0.046875, tie to even
    assert_eq!(expected_line(0xFA80_0000), "-0.03125\n");
    assert_eq!(expected_line(0xF9C0_0000), "-0.01172\n"); // -(2 - 0.5)·2^-7
    assert_eq!(expected_line(0xFF80_0000), "-1.00000\n");
    assert_eq!(expected_line(0xEC00_0000), "0.00000\n"); // 2^-20
    assert_eq!(expected_line(0xEC80_0000), "-0.00000\n"); // -2^-19
    assert_eq!(expected_line(0x7F80_0000), "-inf\n");
    assert_eq!(
        expected_line(0x7E00_0000),
        "85070591730234615865843651857942052864.00000\n"
    ); // 2^126
}

#[test]
fn pcsdof_files_calls_and_console() {
    let dir = tmpdir("sdof");
    let Run { arrays, target } = kernel_stream(1, 9.0);
    let (r, api, console) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let r = r.unwrap();

    let modpar = std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap();
    let weight = std::fs::read_to_string(dir.join("SDWeight.dat")).unwrap();
    assert_eq!(modpar, expected_dat(&[&arrays[0], &arrays[1], &arrays[2]]));
    assert_eq!(weight, expected_dat(&[&arrays[3], &arrays[4], &arrays[5]]));
    assert_eq!(modpar.lines().count(), 8997);
    assert_eq!(weight.lines().count(), 8997);
    assert!(
        modpar.contains("\n0.01562\n")
            && modpar.contains("\n0.04688\n")
            && modpar.contains("\n-0.03125\n")
    );
    assert!(
        modpar.contains("\n-inf\n"),
        "array a (seed 12) holds the most negative value"
    );
    assert_eq!(
        r.dat_files,
        [dir.join("SDModPar.dat"), dir.join("SDWeight.dat")]
    );
    assert_eq!(r.counts, [3000; 6]);
    assert!(r.read_failures.is_empty());

    let calls: Vec<&str> = api.calls().iter().map(|c| c.function).collect();
    let mut want = vec![
        "Global_Network_Reboot",
        "Open_Processor_ID",
        "Load_And_Run_File_LIA",
    ];
    for _ in 0..6 {
        want.extend(["Read_LIA_Words_32", "Read_LIA_Floats_32"]);
    }
    want.extend(["Close_Processor_ID", "Clear_All_Lib_Memory"]);
    assert_eq!(calls, want);
    assert!(api.calls().iter().all(|c| c.rc == Rc::NoError));
    // Exactly six count words and six arrays were taken; the kernel's repeat is left.
    let mut api = api;
    assert_eq!(api.target().pending(1), 0);
    assert_eq!(
        c40_loader::netapi::Target::run_until_words(api.target_mut(), 1, 3001, u64::MAX),
        c40_loader::netapi::RunStop::Ready
    );
    assert_eq!(api.target().pending(1), 3001);
    assert_eq!(
        console,
        "\nRebooting the C40 network ....\nOpening processors ..... \n\nLoading program C40SDOF.OUT to C40 in Site A....\nTraining ..... \n Data has been successfully received.\n"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pcddof_and_pcddoff_files() {
    for (program, f1, f2, seed) in [
        (Program::Pcddof, "DDMP1.dat", "DDMP2.dat", 2),
        (Program::Pcddoff, "ModPar1.dat", "ModPar2.dat", 3),
    ] {
        let dir = tmpdir(program.spec().name);
        let Run { arrays, target } = kernel_stream(seed, 15.0);
        let (r, _api, console) = run(program, target, &dir, ReadPolicy::Strict);
        r.unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join(f1)).unwrap(),
            expected_dat(&[&arrays[0], &arrays[1], &arrays[2]])
        );
        assert_eq!(
            std::fs::read_to_string(dir.join(f2)).unwrap(),
            expected_dat(&[&arrays[3], &arrays[4], &arrays[5]])
        );
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, [f1, f2]);
        let c40 = program.spec().c40_file;
        assert_eq!(
            console,
            format!("\nRebooting the C40 system ....\nOpening processors ..... \n\nLoading program {c40} to C40 in Site A.....\nTraining . . . . . \nData has been successfully received.\n")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn csv_and_json() {
    let dir = tmpdir("csvjson");
    let Run { arrays, target } = kernel_stream(4, 9.0);
    let (r, _api, _) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let r = r.unwrap();
    let axis = TimeAxis {
        first_sample_s: 0.25,
        ..TimeAxis::for_program(Program::Pcsdof)
    };
    assert_eq!(axis.samples_per_point, 12);
    let facts = RunFacts {
        kernel: Some("embedded C40SDOF.OUT".into()),
        cycle_unit: Some("H1 (CLKIN/2, 40 ns)".into()),
        cycles_per_isr: Some(IsrCycles {
            min: 900,
            mean: 1234.5,
            max: 3100,
            calls: 36000,
            period: Some(6250),
        }),
        lost_samples: Some(0),
        emulated_s: Some(9.5),
        emulated_cycles: Some(237_500_000),
        wall_s: Some(1.25),
        speed: None,
        unmapped: None,
        bench: None,
        offline: None,
    };
    let files = host::write_outputs(
        &dir,
        &r,
        &axis,
        &facts,
        &OutputOptions {
            average_from: None,
            plots: false,
        },
    )
    .unwrap();
    assert_eq!(files, [dir.join("PCSDOF.csv"), dir.join("PCSDOF.json")]);

    // CSV: header, one row per .dat row, t = lag + (i+1)·12/4000, values exact.
    let csv = std::fs::read_to_string(dir.join("PCSDOF.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "i,t_s,omega1_rad_s,f1_hz,zeta1,modal_constant1,W1,W2,W3,f1_corrected_hz,zeta1_corrected"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), N - 1);
    for (row, i) in rows.iter().zip(1..) {
        let c: Vec<&str> = row.split(',').collect();
        assert_eq!(c.len(), 11);
        // §5.5 on the stored weights (eq. 5.6–5.8), at 4000/12 Hz.
        let (a1, a2) = (-(r.arrays[4][i] as f64), -(r.arrays[5][i] as f64));
        if a1.is_finite() && a2.is_finite() && a2 - a1 * a1 / 4.0 > 0.0 {
            let fs = 4000.0 / 12.0;
            let (lnr, th) = (0.5 * a2.ln(), (a2 - a1 * a1 / 4.0).sqrt().atan2(-a1 / 2.0));
            let w = fs * (lnr * lnr + th * th).sqrt();
            let (cf, cz): (f64, f64) = (c[9].parse().unwrap_or_else(|_| panic!("{row}")), c[10].parse().unwrap());
            assert!((cf - w / std::f64::consts::TAU).abs() <= 1e-9 * cf, "{row}");
            assert!((cz - (fs * lnr).abs() / w).abs() <= 1e-9 * cz.max(1e-12), "{row}");
        } else {
            assert_eq!((c[9], c[10]), ("", ""), "{row}");
        }
        assert_eq!(c[0].parse::<usize>().unwrap(), i);
        let t: f64 = c[1].parse().unwrap();
        assert!(
            (t - (0.25 + (i as f64 + 1.0) * 12.0 / 4000.0)).abs() < 1e-12,
            "{row}"
        );
        let ieee = |k: usize| r.arrays[k][i];
        for (col, k) in [(2, 0), (4, 1), (5, 2), (6, 3), (7, 4), (8, 5)] {
            let v: f32 = c[col].parse().unwrap();
            assert!(
                v.to_bits() == ieee(k).to_bits() || (v == 0.0 && ieee(k) == 0.0),
                "{row}"
            );
        }
        let f: f64 = c[3].parse().unwrap();
        let w = ieee(0) as f64;
        assert!(
            f == w / std::f64::consts::TAU || (w.is_infinite() && f.is_infinite()),
            "{row}"
        );
    }
    assert!(rows[0].starts_with("1,0.256,"), "{}", rows[0]);
    assert!(rows[N - 2].starts_with("2999,9.25,"), "{}", rows[N - 2]);

    // JSON.
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("PCSDOF.json")).unwrap()).unwrap();
    assert_eq!(j["program"], "PCSDOF");
    assert_eq!(j["source"], "PCSDOF.C");
    assert_eq!(j["c40_file"], "C40SDOF.OUT");
    assert_eq!(j["buf_size"], 3000);
    assert_eq!(
        j["count_words"],
        serde_json::json!([3000, 3000, 3000, 3000, 3000, 3000])
    );
    assert_eq!(j["dat_files"][0]["name"], "SDModPar.dat");
    assert_eq!(
        j["dat_files"][0]["arrays"],
        serde_json::json!(["w", "z", "a"])
    );
    assert_eq!(
        j["dat_files"][1]["arrays"],
        serde_json::json!(["W1", "W2", "W3"])
    );
    assert_eq!(j["dat_files"][1]["lines"], 8997);
    assert_eq!(j["time_axis"]["samples_per_point"], 12);
    assert_eq!(j["time_axis"]["first_sample_s"], 0.25);
    assert_eq!(j["time_axis"]["t_last_s"], 9.25);
    assert_eq!(j["average_window"]["from_index"], 1500);
    assert_eq!(j["average_window"]["to_index"], 2999);
    let ieee = |k: usize| -> Vec<f32> { r.arrays[k].clone() };
    let fin = |v: f32| v.is_finite().then_some(v as f64);
    let mean = |a: &[f32]| {
        // Estimates only: a saturated 3.4e38 (a division by ω = 0) is left out.
        let v: Vec<f64> = a[1500..]
            .iter()
            .filter(|x| x.is_finite() && x.abs() < 1e30)
            .map(|&x| x as f64)
            .collect();
        Some(v.iter().sum::<f64>() / v.len() as f64)
    };
    // serde_json's default float parser may be an ulp off: compare to 1e-15 relative.
    let num = |j: &serde_json::Value, want: Option<f64>| match want {
        None => assert!(j.is_null(), "{j} should be null"),
        Some(w) => {
            let g = j.as_f64().unwrap_or_else(|| panic!("{j} should be {w}"));
            assert!((g - w).abs() <= 1e-15 * w.abs(), "{g} != {w}");
        }
    };
    let m = &j["modes"][0];
    assert_eq!(j["modes"].as_array().unwrap().len(), 1);
    assert_eq!(m["mode"], 1);
    num(&m["final"]["omega_rad_s"], fin(ieee(0)[2999]));
    num(&m["final"]["zeta"], fin(ieee(1)[2999]));
    num(&m["final"]["modal_constant"], fin(ieee(2)[2999]));
    num(&m["average"]["omega_rad_s"], mean(&ieee(0)));
    num(&m["average"]["zeta"], mean(&ieee(1)));
    let w = m["average"]["omega_rad_s"].as_f64().unwrap();
    num(&m["average"]["f_hz"], Some(w / std::f64::consts::TAU));
    num(&j["weights"]["final"][2], fin(ieee(5)[2999]));
    num(&j["weights"]["average"][0], mean(&ieee(3)));
    assert_eq!(j["read_failures"], serde_json::json!([]));
    assert_eq!(
        j["run"],
        serde_json::json!({
            "kernel": "embedded C40SDOF.OUT", "cycle_unit": "H1 (CLKIN/2, 40 ns)",
            "cycles_per_isr": {"min": 900, "mean": 1234.5, "max": 3100, "calls": 36000, "period": 6250},
            "lost_samples": 0, "emulated_s": 9.5, "emulated_cycles": 237500000, "wall_s": 1.25
        })
    );
    let _ = arrays;

    // Two modes: two mode entries, no weights; DDOFF keeps every 2nd result (32 samples).
    let Run { target, .. } = kernel_stream(5, 24.0);
    let (r2, _, _) = run(
        Program::Pcddoff,
        target,
        &dir.join("ddoff"),
        ReadPolicy::Strict,
    );
    let r2 = r2.unwrap();
    let ax = TimeAxis::for_program(Program::Pcddoff);
    assert_eq!(ax.samples_per_point, 32);
    assert_eq!(ax.t(N - 1), 24.0);
    let s = host::summary(&r2, &ax, &RunFacts::default(), Some(10));
    assert_eq!(s.modes.len(), 2);
    assert!(s.weights.is_none());
    assert_eq!(s.average_window.from_index, 10);
    let j2: serde_json::Value = serde_json::from_str(&host::format_summary(&s)).unwrap();
    assert_eq!(j2["run"]["wall_s"], serde_json::Value::Null);
    num(&j2["modes"][1]["final"]["zeta"], fin(r2.arrays[4][2999]));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn read_failures_strict_and_as_printed() {
    // The DSP halts after two of the six arrays.
    let stream = || {
        let a = words(7);
        ScriptTarget::new(H1)
            .send_msg(1, &a)
            .send_msg(1, &a)
            .send(1, &[3000])
            .send(1, &a[..100])
            .end(ScriptEnd::Halt("unexpected interrupt vector".into()))
    };
    let dir = tmpdir("strict");
    let (r, _, _) = run(Program::Pcsdof, stream(), &dir, ReadPolicy::Strict);
    let e = r.unwrap_err();
    assert_eq!(e.rc(), Some(Rc::DspError));
    match &e {
        HostError::Read {
            function,
            array,
            dsp,
            error,
        } => {
            assert_eq!(
                (*function, *array, *dsp),
                ("Read_LIA_Floats_32", "a", "TempM")
            );
            assert_eq!(error.transferred, 100);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("RC_DSP_ERROR"), "{e}");
    assert!(
        !dir.exists() || std::fs::read_dir(&dir).unwrap().next().is_none(),
        "no file written"
    );

    let dir = tmpdir("asprinted");
    let (r, api, _) = run(Program::Pcsdof, stream(), &dir, ReadPolicy::AsPrinted);
    let r = r.unwrap();
    let a = words(7);
    // a: 100 words then calloc's zeros; W1..W3 all zeros (0x80000000 is C4x 0.0).
    let mut third = a[..100].to_vec();
    third.resize(N, 0x8000_0000);
    let zeros = vec![0x8000_0000u32; N];
    assert_eq!(
        std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap(),
        expected_dat(&[&a, &a, &third])
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("SDWeight.dat")).unwrap(),
        expected_dat(&[&zeros, &zeros, &zeros])
    );
    assert_eq!(r.counts, [3000, 3000, 3000, 0, 0, 0]);
    let failed: Vec<(usize, &str, Rc)> = r
        .read_failures
        .iter()
        .map(|f| (f.array, f.function, f.error.rc))
        .collect();
    assert_eq!(failed[0], (2, "Read_LIA_Floats_32", Rc::DspError));
    assert_eq!(failed.len(), 7);
    assert!(api
        .calls()
        .iter()
        .any(|c| c.function == "Clear_All_Lib_Memory"));
    let s = host::summary(
        &r,
        &TimeAxis::for_program(Program::Pcsdof),
        &RunFacts::default(),
        None,
    );
    assert_eq!(s.read_failures.len(), 7);
    assert_eq!(s.read_failures[0].code, 0x17);
    assert_eq!(s.read_failures[0].words_received, 100);
    assert!(s.read_failures[0]
        .dsp
        .as_deref()
        .unwrap()
        .contains("halted"));
    std::fs::remove_dir_all(&dir).unwrap();

    // checkReturnCode stops the program: a file that is not COFF.
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    let opts = HostOptions {
        out_dir: Some(tmpdir("bad")),
        read_policy: ReadPolicy::Strict,
        buf_size: None,
    };
    let e = host::run_program(
        &mut api,
        Program::Pcddof,
        Executable::Bytes {
            name: "C40DDOF.OUT",
            bytes: b"garbage",
        },
        &opts,
        &mut std::io::sink(),
    )
    .unwrap_err();
    assert_eq!(e.rc(), Some(Rc::InvalidFormat));
    assert!(
        e.to_string()
            .starts_with("Load_And_Run_File_LIA: NetAPI error 0x05 RC_INVALID_FORMAT"),
        "{e}"
    );
    let e = host::run_program(
        &mut api,
        Program::Pcddof,
        Executable::File(Path::new("/nonexistent/C40DDOF.OUT")),
        &opts,
        &mut std::io::sink(),
    )
    .unwrap_err();
    assert_eq!(e.rc(), Some(Rc::CannotOpenFile));
}

fn all_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn same_inputs_give_byte_identical_files() {
    let make = |tag: &str| {
        let dir = tmpdir(tag);
        let Run { target, .. } = kernel_stream(6, 15.0);
        let (r, _, _) = run(Program::Pcddof, target, &dir, ReadPolicy::Strict);
        let r = r.unwrap();
        let facts = RunFacts {
            lost_samples: Some(3),
            ..RunFacts::default()
        };
        host::write_outputs(
            &dir,
            &r,
            &TimeAxis::for_program(Program::Pcddof),
            &facts,
            &OutputOptions {
                average_from: None,
                plots: true,
            },
        )
        .unwrap();
        dir
    };
    let (a, b) = (make("det-a"), make("det-b"));
    let fa = all_files(&a);
    let fb = all_files(&b);
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    if cfg!(feature = "plot") {
        assert_eq!(
            names,
            [
                "DDMP1.dat",
                "DDMP1.png",
                "DDMP1.svg",
                "DDMP2.dat",
                "DDMP2.png",
                "DDMP2.svg",
                "PCDDOF.csv",
                "PCDDOF.json"
            ]
        );
    } else {
        assert_eq!(
            names,
            ["DDMP1.dat", "DDMP2.dat", "PCDDOF.csv", "PCDDOF.json"]
        );
    }
    assert_eq!(fa, fb);
    for (n, bytes) in &fa {
        if n.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        if n.ends_with(".svg") {
            let t = std::str::from_utf8(bytes).unwrap();
            assert!(t.starts_with("<svg") && t.trim_end().ends_with("</svg>"));
            let title = if n.starts_with("DDMP1") {
                "First Mode Frequency (w1)"
            } else {
                "Second Mode Frequency (w2)"
            };
            assert!(
                t.contains(title) && t.contains("time (s)") && t.contains("Modal Constant"),
                "text is drawn"
            );
        }
    }
    std::fs::remove_dir_all(&a).unwrap();
    std::fs::remove_dir_all(&b).unwrap();
}

#[test]
fn a_failed_write_leaves_no_partial_file() {
    let dir = tmpdir("atomic");
    std::fs::create_dir_all(dir.join("SDWeight.dat")).unwrap(); // a directory where the file should go
    let Run { arrays, target } = kernel_stream(8, 9.0);
    let (r, _, console) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let e = r.unwrap_err();
    assert!(
        matches!(&e, HostError::Io { path, .. } if path == &dir.join("SDWeight.dat")),
        "{e}"
    );
    assert!(console.ends_with("File could not be opened.\n"));
    // The first file is complete, the second is untouched, no temporary file is left.
    assert_eq!(
        std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap(),
        expected_dat(&[&arrays[0], &arrays[1], &arrays[2]])
    );
    assert!(dir.join("SDWeight.dat").is_dir());
    assert!(std::fs::read_dir(dir.join("SDWeight.dat"))
        .unwrap()
        .next()
        .is_none());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");

    // The same for the summary: the CSV before it is whole, nothing half-written remains.
    std::fs::remove_dir_all(dir.join("SDWeight.dat")).unwrap();
    let Run { target, .. } = kernel_stream(8, 9.0);
    let (r, _, _) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let r = r.unwrap();
    std::fs::create_dir_all(dir.join("PCSDOF.json")).unwrap();
    let axis = TimeAxis::for_program(Program::Pcsdof);
    let e = host::write_outputs(
        &dir,
        &r,
        &axis,
        &RunFacts::default(),
        &OutputOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, HostError::Io { path, .. } if path == &dir.join("PCSDOF.json")),
        "{e}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("PCSDOF.csv")).unwrap(),
        host::format_csv(&r, &axis)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["PCSDOF.csv", "PCSDOF.json", "SDModPar.dat", "SDWeight.dat"]
    );
    assert!(dir.join("PCSDOF.json").is_dir());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A PCSDOF run whose arrays are replaced by designed ones: ω around 2π·11.44 rad/s, ζ
/// around 0.012 with two of the kernel's ω = 0 spikes (f32::MAX, as C40SDOF.C's division
/// gives them), modal constant around 0.3; the bench mode is Table 5.1's beam mode at the
/// kernel's 333 Hz (4 kHz / 12).
#[cfg(feature = "plot")]
fn designed_sdof(tag: &str) -> (PathBuf, host::Received, TimeAxis, RunFacts, Vec<usize>) {
    use c40_loader::host::output::{BenchFacts, ExpectedMode};
    let dir = tmpdir(tag);
    let Run { target, .. } = kernel_stream(2, 9.0);
    let (r, _, _) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let mut r = r.unwrap();
    let n = r.arrays[0].len();
    let tau = std::f32::consts::TAU;
    r.arrays[0] = (0..n).map(|i| tau * (11.44 + 0.3 * ((i % 17) as f32 / 17.0 - 0.5))).collect();
    r.arrays[1] = (0..n).map(|i| 0.012 + 0.002 * ((i % 13) as f32 / 13.0 - 0.5)).collect();
    let spikes = vec![500, 2100];
    for &k in &spikes {
        r.arrays[1][k] = f32::MAX;
    }
    r.arrays[2] = (0..n).map(|i| 0.3 + 0.01 * ((i % 7) as f32 / 7.0)).collect();
    // The weights of the section whose poles are exactly those of 11.44 Hz, ζ 0.012 at the
    // kernel's rate (z = e^{sT}; a1 = −2|z|cos∠z, a2 = |z|², W2 = −a1, W3 = −a2).
    let (w, z, t) = (std::f64::consts::TAU * 11.44, 0.012, 12.0 / 4000.0);
    let (re, im) = (-z * w * t, w * (1.0 - z * z).sqrt() * t);
    let (a1, a2) = (-2.0 * re.exp() * im.cos(), (2.0 * re).exp());
    r.arrays[3] = vec![1.0; n];
    r.arrays[4] = vec![-a1 as f32; n];
    r.arrays[5] = vec![-a2 as f32; n];
    host::write_dat_files(&dir, &r).unwrap();
    let axis = TimeAxis::for_program(Program::Pcsdof);
    let fs = axis.kernel_rate_hz();
    let f = 11.3;
    let facts = RunFacts {
        bench: Some(BenchFacts {
            bench: "test".into(),
            modes: vec![ExpectedMode {
                f_hz: f,
                zeta: 0.01,
                modal_constant_per_kg: 1.0,
                modal_constant_v_per_v: 0.305,
                f_warped_hz: Some(fs / std::f64::consts::PI * (std::f64::consts::PI * f / fs).tan()),
            }],
            ..BenchFacts::default()
        }),
        ..RunFacts::default()
    };
    (dir, r, axis, facts, spikes)
}

#[cfg(feature = "plot")]
#[test]
fn the_frequency_panel_is_in_hz_from_the_dat_rows() {
    let (dir, r, axis, facts, _) = designed_sdof("plot-hz");
    let figs = host::plot::figures(&r, &axis, &facts, Some(2700));
    let p = &figs[0].panels[0];
    assert!(p.y_label.contains("Hz"), "{}", p.y_label);
    // SDModPar.dat: ω's 2999 rows (elements 1..3000) first. The panel starts at element 1
    // (the m-file's w(1:…)), so its point j is .dat row j.
    let dat = std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap();
    let rows: Vec<f64> = dat.lines().take(2999).map(|l| l.parse().unwrap()).collect();
    assert_eq!(p.points.len(), rows.len());
    for (j, (&(t, v), w)) in p.points.iter().zip(&rows).enumerate() {
        // %0.5f rounds ω by at most 0.5e-5 rad/s.
        assert!((v - w / std::f64::consts::TAU).abs() <= 0.5e-5 / std::f64::consts::TAU + 1e-12, "row {j}: {v} vs {w}");
        assert_eq!(t, axis.t(j + 1));
    }
    // The reference lines: the bench's 11.3 Hz and its warped value at 4000/12 Hz.
    let fs = 4000.0 / 12.0;
    let warped = 2.0 * fs * (std::f64::consts::PI * 11.3 / fs).tan() / std::f64::consts::TAU;
    let refs: Vec<f64> = p.refs.iter().map(|r| r.1).collect();
    assert_eq!(refs.len(), 2);
    assert!((refs[0] - 11.3).abs() < 1e-12 && (refs[1] - warped).abs() < 1e-9, "{refs:?}");
    // §5.5's corrected overlay is in Hz too: the weights' exact poles are 11.44 Hz.
    let (_, corrected) = &p.overlays[0];
    assert_eq!(corrected.len(), rows.len());
    assert!(corrected.iter().all(|q| (q.1 - 11.44).abs() < 1e-3), "{:?}", &corrected[..3]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(feature = "plot")]
#[test]
fn a_damping_spike_is_clipped_and_marked_and_the_reference_stays_in_range() {
    let (dir, r, axis, facts, spikes) = designed_sdof("plot-spike");
    let figs = host::plot::figures(&r, &axis, &facts, Some(2700));
    let p = &figs[0].panels[1];
    assert_eq!(p.y_label, "ζ (–)");
    let yr = p.y_range();
    assert!(yr.lo.is_finite() && yr.hi.is_finite() && yr.hi - yr.lo < 1.0, "{yr:?}");
    // Every non-spike value (0.011 … 0.013), the bench's ζ and its warped value
    // ζ·2θ/sin 2θ (θ = π f/fs) are inside; the two spikes are counted off scale.
    let theta = std::f64::consts::PI * 11.3 / (4000.0 / 12.0);
    let warped = 0.01 * 2.0 * theta / (2.0 * theta).sin();
    for want in [0.01, warped] {
        assert!(yr.contains(want), "{want} in {yr:?}");
        assert!(p.refs.iter().any(|r| (r.1 - want).abs() < 1e-12), "{:?}", p.refs);
    }
    let rest: Vec<f64> = (1..r.arrays[1].len()).filter(|k| !spikes.contains(k)).map(|k| r.arrays[1][k] as f64).collect();
    assert!(rest.iter().all(|&v| yr.contains(v)));
    assert_eq!((yr.below, yr.above), (0, spikes.len()));
    // The note in the drawn figure, and the modal-constant panel's unit and reference.
    let svg = host::plot::render_svg(&figs[0]).unwrap();
    assert!(svg.contains("2 points off scale"), "the note is drawn");
    assert!(svg.contains("3.4028e38"), "the note names the largest value");
    let a = &figs[0].panels[2];
    assert_eq!(a.y_label, "modal constant (V/V)");
    assert_eq!(a.refs.iter().map(|r| r.1).collect::<Vec<_>>(), [0.305]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_summary_mean_leaves_out_saturated_points() {
    // ζ with a 3.4028e38 point (k = 2100) inside the averaging window (the second half,
    // points 1499…2998): the mean is that of the other values, computed here.
    let (dir, r, axis, facts, spikes) = designed_sdof("mean-spike");
    let s = host::output::summary(&r, &axis, &facts, None);
    let z = &r.arrays[1];
    let from = z.len() / 2;
    assert!(spikes.iter().any(|&k| k >= from), "a spike in the window");
    let rest: Vec<f64> = (from..z.len()).filter(|k| !spikes.contains(k)).map(|k| z[k] as f64).collect();
    let want = rest.iter().sum::<f64>() / rest.len() as f64;
    let got = s.modes[0].average.zeta.unwrap();
    assert!((got - want).abs() < 1e-9, "mean ζ {got}, want {want}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn two_identified_modes_never_share_a_bench_mode() {
    use c40_loader::host::output::{match_modes, ExpectedMode};
    let mode = |f: f64, w: Option<f64>| ExpectedMode { f_hz: f, f_warped_hz: w, ..ExpectedMode::default() };
    // The beam at 250 Hz: 11 and 50 Hz represented (warped 11.07, 52.0 by the tan law),
    // 178 Hz above the point rate's Nyquist frequency (compared by its true value).
    let tan = |f: f64| 250.0 / std::f64::consts::PI * (std::f64::consts::PI * f / 250.0).tan();
    let beam = [mode(11.0, Some(tan(11.0))), mode(50.0, Some(tan(50.0))), mode(178.0, None)];
    // C40DDOFF.C's 11.2 and 27.1 Hz: the second is nearer 11.07 (16.0) than 52.0 (24.9)
    // but 11.07 goes to the first (0.13 away).
    assert_eq!(match_modes(&[Some(11.2), Some(27.1)], &beam), [Some(0), Some(1)]);
    // Order does not matter, only distance: the closer of two near-11-Hz modes takes it.
    assert_eq!(match_modes(&[Some(11.6), Some(11.1)], &beam), [Some(1), Some(0)]);
    // More identified modes than bench modes: the farther one has none.
    assert_eq!(match_modes(&[Some(11.0), Some(12.0)], &beam[..1]), [Some(0), None]);
    // No mean frequency: no match, and the bench mode stays free for the other.
    assert_eq!(match_modes(&[None, Some(150.0)], &beam), [None, Some(2)]);
}
