//! Recordings: recorder → reader round trips, malformed files, short recordings.

use std::path::{Path, PathBuf};

use c40_peripherals::bench::recording::RecordingFormat;
use c40_peripherals::bench::{
    AnalogInput, BenchConfig, BenchError, EndOfRecording, InputRecording, Recorder, RecordingSource,
};
use c40_peripherals::crystal_dm::{adc_code, DmInputs};

const FS: f64 = 4000.0;

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
fn tmpdir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-bench-{name}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

fn play_codes(path: &Path, n: u64) -> Result<Vec<[i16; 2]>, BenchError> {
    let mut src = RecordingSource::open(&InputRecording::new(path), FS)?;
    (0..n)
        .map(|k| src.volts(k).map(|v| [adc_code(v[0]), adc_code(v[1])]))
        .collect()
}

fn write(path: &Path, text: &str) {
    std::fs::write(path, text).unwrap();
}

#[test]
fn recorder_round_trip_wav_and_csv() {
    let (_dir_tmp, dir) = tmpdir("roundtrip");
    let (csv, wav) = (dir.join("run.csv"), dir.join("run.wav"));
    // Loud enough to clip sometimes, so the extreme codes are in the file too.
    let mut cfg = BenchConfig::beam_two_modes();
    cfg.excitation.force_rms_n = 5.0;
    let rec = Recorder::create(Some(&csv), Some(&wav), FS).unwrap();
    let mut dm = DmInputs::new(cfg.open(FS).unwrap()).with_recorder(rec);
    let n = 20_000u64;
    let mut codes = Vec::new();
    for k in 0..n {
        let cycle = k * 25_000_000 / 4000; // ⌊k·f_H1/f_s⌋ at 25 MHz
        codes.push(dm.convert(k, cycle).unwrap());
        // Asking again for the same sample neither changes nor re-records it.
        assert_eq!(dm.convert(k, cycle).unwrap(), codes[k as usize]);
    }
    // Nothing under the final names before finish (temp + rename).
    assert!(!csv.exists() && !wav.exists());
    dm.finish().unwrap();
    assert!(csv.exists() && wav.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 2, "{leftovers:?}");
    assert!(
        codes.iter().any(|c| c[0] == i16::MIN || c[0] == i16::MAX),
        "no clipping in the test data"
    );

    assert_eq!(play_codes(&csv, n).unwrap(), codes);
    assert_eq!(play_codes(&wav, n).unwrap(), codes);
    // WAV header as specified: 2 channels, 16-bit, DM rate; channel 0 first.
    let r = hound::WavReader::open(&wav).unwrap();
    assert_eq!(r.spec().channels, 2);
    assert_eq!(r.spec().bits_per_sample, 16);
    assert_eq!(r.spec().sample_rate, 4000);
    let first: Vec<i16> = r
        .into_samples::<i16>()
        .take(2)
        .map(|s| s.unwrap())
        .collect();
    assert_eq!(first, codes[0].to_vec());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("sample,cycle,ch0,ch1"));
    assert_eq!(
        lines.next().unwrap(),
        format!("0,0,{},{}", codes[0][0], codes[0][1])
    );
    assert_eq!(
        lines.next().unwrap(),
        format!("1,6250,{},{}", codes[1][0], codes[1][1])
    );

    // A recording used as the bench input gives the same DM codes again.
    let replay = BenchConfig {
        input: Some(InputRecording::new(&wav)),
        ..Default::default()
    };
    let mut dm2 = DmInputs::new(replay.open(FS).unwrap());
    for k in (0..n).step_by(7) {
        assert_eq!(dm2.convert(k, 0).unwrap(), codes[k as usize]);
    }
}

#[test]
fn dropped_recorder_leaves_nothing() {
    let (_dir_tmp, dir) = tmpdir("dropped");
    let csv = dir.join("x.csv");
    let wav = dir.join("x.wav");
    {
        let mut r = Recorder::create(Some(&csv), Some(&wav), FS).unwrap();
        r.record(0, 0, [1, 2]).unwrap();
        assert!(r.record(5, 0, [1, 2]).is_err(), "a gap must be refused");
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    assert!(Recorder::create(Some(&csv), None, 333.33).is_err());
}

#[test]
fn volts_csv_plays_at_the_dm_rate() {
    let (_dir_tmp, dir) = tmpdir("volts");
    let p = dir.join("v.csv");
    write(
        &p,
        "# bench voltages\nt,ch0_volts,ch1_volts\n0,0.5,-0.25\n0.00025, 1.0 ,2.5\n0.0005,-3,0\n",
    );
    let mut s = RecordingSource::open(&InputRecording::new(&p), FS).unwrap();
    assert_eq!(s.volts(0).unwrap(), [0.5, -0.25]);
    assert_eq!(s.volts(1).unwrap(), [1.0, 2.5]);
    assert_eq!(s.volts(2).unwrap(), [-3.0, 0.0]);
    assert!(matches!(
        s.volts(3),
        Err(BenchError::EndOfRecording {
            samples: 3,
            k: 3,
            ..
        })
    ));
    assert!(matches!(s.volts(1), Err(BenchError::Rewind { .. })));
    // The DM codes of those voltages: clipped as the ADC clips.
    assert_eq!(adc_code(2.5), -32768);
    assert_eq!(adc_code(-3.0), 32767);

    // A t column at another rate is refused (line named) unless allowed.
    write(&p, "t,ch0_volts,ch1_volts\n0,0,0\n0.001,0,0\n");
    let mut s = RecordingSource::open(&InputRecording::new(&p), FS).unwrap();
    s.volts(0).unwrap();
    let e = s.volts(1).unwrap_err().to_string();
    assert!(e.contains("v.csv:3:"), "{e}");
    let mut rec = InputRecording::new(&p);
    rec.allow_rate_mismatch = true;
    let mut s = RecordingSource::open(&rec, FS).unwrap();
    assert_eq!(s.volts(1).unwrap(), [0.0, 0.0]);
}

#[test]
fn short_recording_ends_with_an_error_or_holds_zero() {
    let (_dir_tmp, dir) = tmpdir("short");
    let p = dir.join("r.csv");
    write(&p, "sample,cycle,ch0,ch1\n0,0,100,-200\n1,6250,300,-400\n");
    let mut s = RecordingSource::open(&InputRecording::new(&p), FS).unwrap();
    assert_eq!(s.volts(1).unwrap(), [-300.0 / 16384.0, 400.0 / 16384.0]);
    let e = s.volts(2).unwrap_err();
    assert!(
        matches!(
            e,
            BenchError::EndOfRecording {
                samples: 2,
                k: 2,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("r.csv"), "{e}");
    // Skipping past the end is the same error.
    let mut s = RecordingSource::open(&InputRecording::new(&p), FS).unwrap();
    assert!(matches!(
        s.volts(10),
        Err(BenchError::EndOfRecording {
            samples: 2,
            k: 10,
            ..
        })
    ));

    let mut rec = InputRecording::new(&p);
    rec.on_end = EndOfRecording::HoldZero;
    let mut s = RecordingSource::open(&rec, FS).unwrap();
    assert_eq!(s.volts(1).unwrap(), [-300.0 / 16384.0, 400.0 / 16384.0]);
    assert_eq!(s.exhausted_at(), None);
    assert_eq!(s.volts(5).unwrap(), [0.0, 0.0]);
    assert_eq!(s.exhausted_at(), Some(2));
}

fn open_err(path: &Path) -> String {
    match RecordingSource::open(&InputRecording::new(path), FS) {
        Ok(mut s) => {
            // Malformed later rows show up when they are reached.
            for k in 0..100 {
                if let Err(e) = s.volts(k) {
                    return e.to_string();
                }
            }
            panic!("{} was accepted", path.display());
        }
        Err(e) => e.to_string(),
    }
}

#[test]
fn malformed_csv_names_file_and_line() {
    let (_dir_tmp, dir) = tmpdir("badcsv");
    let p = dir.join("bad.csv");
    let cases: &[(&str, &str)] = &[
        ("", "bad.csv:"),
        ("sample,cycle,ch0\n0,0,1\n", "bad.csv:1:"),
        ("sample,cycle,ch0,ch1\n", "bad.csv:1: header only"),
        (
            "sample,cycle,ch0,ch1\n0,0,1,2\n1,6250,x,2\n",
            "bad.csv:3: ch0 = `x`",
        ),
        (
            "sample,cycle,ch0,ch1\n0,0,1,2\n1,6250,40000,2\n",
            "bad.csv:3: ch0 = 40000 is outside",
        ),
        (
            "sample,cycle,ch0,ch1\n0,0,1,2\n2,6250,1,2\n",
            "bad.csv:3: sample 2 follows sample 0",
        ),
        (
            "sample,cycle,ch0,ch1\n0,0,1,2\n1,6250,1\n",
            "bad.csv:3: 3 fields",
        ),
        (
            "sample,cycle,ch0,ch1\n0,100,1,2\n1,50,1,2\n",
            "bad.csv:3: cycle 50 goes back",
        ),
        (
            "sample,cycle,ch0,ch1\n# comment\n0,0,1,2\n\n1,6250,1,2,3\n",
            "bad.csv:5:",
        ),
        (
            "t,ch0_volts,ch1_volts\n0,NaN,0\n",
            "bad.csv:2: ch0_volts = `NaN`",
        ),
        (
            "t,ch0_volts,ch1_volts\n0,0,0\n0,0,0\n",
            "bad.csv:3: t = 0 does not increase",
        ),
    ];
    for (text, want) in cases {
        write(&p, text);
        let e = open_err(&p);
        assert!(e.contains(want), "for {text:?}: `{e}` lacks `{want}`");
    }
    std::fs::write(&p, [0xffu8, 0xfe, b'\n', b'1']).unwrap();
    let e = open_err(&p);
    assert!(e.contains("bad.csv:"), "{e}");
    // Missing file: an I/O error naming it.
    let e = open_err(&dir.join("missing.csv"));
    assert!(e.contains("missing.csv"), "{e}");
}

#[test]
fn malformed_wav_names_the_problem() {
    let (_dir_tmp, dir) = tmpdir("badwav");
    let p = dir.join("bad.wav");
    let mk = |channels: u16, bits: u16, fmt: hound::SampleFormat, rate: u32, frames: usize| {
        let spec = hound::WavSpec {
            channels,
            sample_rate: rate,
            bits_per_sample: bits,
            sample_format: fmt,
        };
        let mut w = hound::WavWriter::create(&p, spec).unwrap();
        for i in 0..frames * channels as usize {
            match fmt {
                hound::SampleFormat::Float => w.write_sample(i as f32).unwrap(),
                hound::SampleFormat::Int => w.write_sample(i as i16).unwrap(),
            }
        }
        w.finalize().unwrap();
    };
    mk(1, 16, hound::SampleFormat::Int, 4000, 10);
    assert!(open_err(&p).contains("1 channel(s)"), "{}", open_err(&p));
    mk(2, 32, hound::SampleFormat::Float, 4000, 10);
    assert!(
        open_err(&p).contains("16-bit integer PCM"),
        "{}",
        open_err(&p)
    );
    mk(2, 16, hound::SampleFormat::Int, 8000, 10);
    assert!(
        open_err(&p).contains("recorded at 8000 Hz"),
        "{}",
        open_err(&p)
    );
    mk(2, 16, hound::SampleFormat::Int, 4000, 0);
    assert!(open_err(&p).contains("no samples"), "{}", open_err(&p));
    // Degenerate headers, patched into a good file (hound's writer refuses to write them):
    // the 16-byte PCM fmt chunk: channels at byte 22, sample rate at 24, byte rate at 28, bits
    // per sample at 34.
    mk(2, 16, hound::SampleFormat::Int, 4000, 10);
    let good = std::fs::read(&p).unwrap();
    let patched = |at: usize, v: &[u8]| {
        let mut b = good.clone();
        b[at..at + v.len()].copy_from_slice(v);
        std::fs::write(&p, b).unwrap();
        open_err(&p)
    };
    for any_rate in [false, true] {
        let mut b = good.clone();
        // The rate and the byte rate (rate × block align) both 0: hound takes that.
        b[24..32].copy_from_slice(&[0; 8]);
        std::fs::write(&p, b).unwrap();
        let mut rec = InputRecording::new(&p);
        rec.allow_rate_mismatch = any_rate;
        let e = RecordingSource::open(&rec, FS).unwrap_err().to_string();
        assert!(e.contains("bad.wav") && e.contains("sample rate is 0 Hz (invalid"), "{e}");
        assert!(!e.contains("recorded at"), "{e}");
    }
    // A rate with a byte rate that does not match it is refused by hound.
    let e = patched(24, &0u32.to_le_bytes());
    assert!(e.contains("bad.wav: not a readable WAV") && e.contains("inconsistent"), "{e}");
    // 0 channels, 0 bits: hound refuses them, named.
    let e = patched(22, &0u16.to_le_bytes());
    assert!(e.contains("bad.wav: not a readable WAV") && e.contains("zero channels"), "{e}");
    let e = patched(34, &0u16.to_le_bytes());
    assert!(e.contains("bad.wav: not a readable WAV") && e.contains("bits per sample is 0"), "{e}");
    // Truncated data chunk: the header promises more frames than the file holds.
    mk(2, 16, hound::SampleFormat::Int, 4000, 50);
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() - 41]).unwrap();
    let e = open_err(&p);
    assert!(
        e.contains("bad.wav") && (e.contains("truncated") || e.contains("middle of frame")),
        "{e}"
    );
    // Not a WAV at all.
    write(&p, "sample,cycle,ch0,ch1\n");
    let e = open_err(&p);
    assert!(e.contains("bad.wav: not a readable WAV"), "{e}");
    // Half a frame at the end.
    mk(2, 16, hound::SampleFormat::Int, 4000, 3);
    let mut bytes = std::fs::read(&p).unwrap();
    // Patch the data chunk size (last chunk, at offset 40 for hound's canonical header) to
    // claim one extra sample, and append it.
    let data_len = u32::from_le_bytes(bytes[40..44].try_into().unwrap()) + 2;
    bytes[40..44].copy_from_slice(&data_len.to_le_bytes());
    let riff_len = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) + 2;
    bytes[4..8].copy_from_slice(&riff_len.to_le_bytes());
    bytes.extend_from_slice(&[7, 0]);
    std::fs::write(&p, &bytes).unwrap();
    let e = open_err(&p);
    assert!(
        e.contains("bad.wav")
            && (e.contains("middle of frame 3") || e.contains("data chunk length")),
        "{e}"
    );
    // Unknown extension.
    let e = RecordingSource::open(&InputRecording::new(dir.join("x.txt")), FS).unwrap_err();
    assert!(e.to_string().contains("x.txt"), "{e}");
    let mut explicit = InputRecording::new(dir.join("x.txt"));
    explicit.format = Some(RecordingFormat::Csv);
    assert!(matches!(
        RecordingSource::open(&explicit, FS),
        Err(BenchError::Io { .. })
    ));
}

/// `RecordingSource::check` reads the whole file up front: it counts the frames of a good
/// recording (any rate), and finds a malformed row far into the file, naming its line.
#[test]
fn check_reads_the_whole_file() {
    let (_dir_tmp, dir) = tmpdir("check");
    let p = dir.join("rec.csv");
    let mut text = String::from("sample,cycle,ch0,ch1\n");
    for k in 0..5000 {
        text += &format!("{k},{},{},{}\n", k * 6250, k % 100, -(k % 77));
    }
    write(&p, &text);
    assert_eq!(RecordingSource::check(&InputRecording::new(&p)).unwrap(), 5000);
    text += "5000,31256250,1,oops\n";
    write(&p, &text);
    let e = RecordingSource::check(&InputRecording::new(&p)).unwrap_err().to_string();
    assert!(e.contains("rec.csv:5002: ch1 = `oops`"), "{e}");
    // A volts CSV at another rate is not refused by the check (playback checks the rate).
    let v = dir.join("v.csv");
    write(&v, "t,ch0_volts,ch1_volts\n0,0.5,0.25\n0.001,0.5,0.25\n0.002,0,0\n");
    assert_eq!(RecordingSource::check(&InputRecording::new(&v)).unwrap(), 3);
}
