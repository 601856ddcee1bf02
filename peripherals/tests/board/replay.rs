//! `--record-adc`: every produced sample goes to the recording (read by the CPU or not), and
//! a run replayed from its own recording reads identical codes.

use crate::board_common;
use board_common::*;

use std::path::PathBuf;

use c40_peripherals::bench::{BenchConfig, InputRecording};
use c40_peripherals::dmcb::{DmConfig, Dmcb, F_H1_HZ};
use c40_peripherals::dsplink::{DspLink, DsplinkTiming};
use c40_peripherals::warnings::UnmappedPolicy;

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
fn tmpdir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-board-{name}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

/// Runs `n` sample periods at 8 kHz with an ISR that reads every sample except those
/// where `skip(j)`; returns the codes read (None where skipped) and the DM's counters.
fn run(bench: BenchConfig, n: u64, skip: fn(u64) -> bool) -> (Vec<Option<[i16; 2]>>, u64) {
    // Samples only: recordings hold samples, not the calibration delay's zero frames.
    let cfg = DmConfig {
        lag_cycles: 12_345,
        calibration_frames: false,
        ..DmConfig::default()
    };
    let mut l = DspLink::new(DsplinkTiming::default(), UnmappedPolicy::Fault)
        .with_dmcb(Dmcb::from_bench(cfg, bench), 4);
    let mut cpu = Cpu { now: 500, gap: 1 };
    let start = seed_setup(&mut cpu, &mut l, 0xF3, 0xA8A0); // 8 kHz
    let mut out = Vec::new();
    for j in 0..n {
        let t = l.next_event().unwrap();
        assert_eq!(t, start + 12_345 + j * F_H1_HZ / 8000);
        l.advance(t).unwrap();
        cpu.now = t + 30;
        let _ = cpu.read(&mut l, DM1_INT_STATUS);
        if skip(j) {
            out.push(None);
            continue;
        }
        let y = cpu.read(&mut l, DM1_CH0_IN_DATA);
        let u = cpu.read(&mut l, DM1_CH1_IN_DATA);
        out.push(Some([((y as i32) >> 16) as i16, ((u as i32) >> 16) as i16]));
    }
    let d = l.dmcb_mut().unwrap();
    let produced = d.counters().produced;
    d.finish().unwrap();
    (out, produced)
}

#[test]
fn recorded_run_replays_identically() {
    let (_dir_tmp, dir) = tmpdir("replay");
    let csv = dir.join("adc.csv");
    let wav = dir.join("adc.wav");
    let n = 24_000; // 3 s at 8 kHz
    let mut bench = BenchConfig::beam_two_modes();
    bench.excitation.force_rms_n = 3.0;
    bench.record_csv = Some(csv.clone());
    bench.record_wav = Some(wav.clone());
    // First run: the ISR skips every 7th sample — those must be in the recording too.
    let (first, produced) = run(bench, n, |j| j % 7 == 3);
    assert_eq!(produced, n);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows[0], "sample,cycle,ch0,ch1");
    assert_eq!(rows.len() as u64, n + 1, "one row per produced sample");
    // The cycle column is each sample's exact cycle.
    let row3: Vec<i64> = rows[4]
        .split(',')
        .map(|f| f.trim().parse().unwrap())
        .collect();
    let start = row3[1] as u64 - 3 * F_H1_HZ / 8000;
    let row0: Vec<i64> = rows[1]
        .split(',')
        .map(|f| f.trim().parse().unwrap())
        .collect();
    assert_eq!(row0[1] as u64, start);
    assert!(first.iter().flatten().any(|c| c[0] != 0));

    // Replays (CSV, WAV): every sample read; codes identical where the first run read
    // them, and equal to the recording where it did not.
    for rec in [&csv, &wav] {
        let replay = BenchConfig {
            input: Some(InputRecording::new(rec)),
            ..BenchConfig::default()
        };
        let (second, produced2) = run(replay, n, |_| false);
        assert_eq!(produced2, n);
        for (j, (a, b)) in first.iter().zip(&second).enumerate() {
            let b = b.unwrap();
            if let Some(a) = a {
                assert_eq!(*a, b, "{} sample {j}", rec.display());
            } else {
                let r: Vec<i64> = rows[j + 1]
                    .split(',')
                    .map(|f| f.trim().parse().unwrap())
                    .collect();
                assert_eq!(
                    [r[2] as i16, r[3] as i16],
                    b,
                    "{} unread sample {j}",
                    rec.display()
                );
            }
        }
    }
}

#[test]
fn record_adc_helper_picks_the_format() {
    use c40_peripherals::lab_board::set_record_adc;
    let mut b = BenchConfig::default();
    set_record_adc(&mut b, "x/run.CSV").unwrap();
    set_record_adc(&mut b, "x/run.wav").unwrap();
    assert_eq!(
        b.record_csv.as_deref(),
        Some(std::path::Path::new("x/run.CSV"))
    );
    assert_eq!(
        b.record_wav.as_deref(),
        Some(std::path::Path::new("x/run.wav"))
    );
    let e = set_record_adc(&mut b, "run.txt").unwrap_err().to_string();
    assert!(e.contains("run.txt") && e.contains(".csv or .wav"), "{e}");
}

#[test]
fn a_recording_that_ends_stops_the_dm_with_a_device_fault() {
    let (_dir_tmp, dir) = tmpdir("short");
    let csv = dir.join("short.csv");
    let mut text = String::from("sample,cycle,ch0,ch1\n");
    for k in 0..10 {
        text.push_str(&format!("{k},0,{},{}\n", 100 * k, -k));
    }
    std::fs::write(&csv, text).unwrap();
    let bench = BenchConfig {
        input: Some(InputRecording::new(&csv)),
        ..BenchConfig::default()
    };
    let cfg = DmConfig {
        lag_cycles: 0,
        ..DmConfig::default()
    };
    let mut l = DspLink::new(DsplinkTiming::default(), UnmappedPolicy::Fault)
        .with_dmcb(Dmcb::from_bench(cfg, bench), 4);
    let mut cpu = Cpu { now: 0, gap: 0 };
    let start = seed_setup(&mut cpu, &mut l, 0xF3, 0xA8E0);
    for j in 0..10u64 {
        cpu.now = start + j * 6250 + 10;
        let _ = cpu.read(&mut l, DM1_INT_STATUS);
        assert_eq!(
            (cpu.read(&mut l, DM1_CH0_IN_DATA) as i32 >> 16) as u64,
            100 * j
        );
    }
    let e = l.advance(start + 10 * 6250).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("Crystal DM input") && msg.contains("ends after 10 samples"),
        "{msg}"
    );
    assert!(l.dmcb().unwrap().fault().is_some());
    assert_eq!(l.next_event(), None, "the DM stopped");
    // Its registers now fail (so the ISR's next access stops the CPU).
    assert!(l.read(DM1_INT_STATUS, start + 10 * 6250 + 5).is_err());
}
