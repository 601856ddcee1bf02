//! The CSV and JSON beside the .dat files.

use super::*;

#[test]
fn csv_and_json() {
    let (_dir_tmp, dir) = tmpdir("csvjson");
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
            ..IsrCycles::default()
        }),
        cycles_per_isr_other: Vec::new(),
        lost_samples: Some(0),
        emulated_s: Some(9.5),
        emulated_cycles: Some(237_500_000),
        wall_s: Some(1.25),
        speed: None,
        unmapped: None,
        bench: None,
        offline: None,
        dma: Vec::new(),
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
}
