//! Bad input never panics: arbitrary configurations and arbitrary file contents give either a
//! working input or an error.

use c40_peripherals::bench::{
    AnalogInput, BeamConfig, Bench, BenchConfig, ExcitationConfig, InputRecording, RecordingSource,
    SdofConfig, StructureConfig, TwoDofConfig,
};
use proptest::prelude::*;

fn num() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-1.0),
        Just(0.0),
        Just(1e-300),
        Just(1e300),
        0.0f64..2.0,
        1.0f64..20000.0,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_configs(kind in 0..3u8, a in num(), b in num(), c in num(), d in num(),
                         fs in num(), os in 0u32..70, order in 0u32..12, q in 0u8..4, p in 0u8..4) {
        let structure = match kind {
            0 => StructureConfig::Sdof(SdofConfig { freq_hz: a, zeta: b, modal_constant: c }),
            1 => StructureConfig::TwoDof(TwoDofConfig { m1: a, m2: 3.0, k1: b, k2: c, damping_beta: d * 1e-4 }),
            _ => {
                let mut beam = BeamConfig::ku_beam();
                beam.modes[0].freq_hz = a;
                beam.modes[1].zeta = b;
                beam.modes[2].shape[0] = c;
                StructureConfig::Beam(beam)
            }
        };
        let cfg = BenchConfig {
            structure,
            excitation_point: Some(q),
            response_point: Some(p),
            excitation: ExcitationConfig { force_rms_n: d, cutoff_hz: Some(b * 100.0), filter_order: order },
            oversample: os,
            ..Default::default()
        };
        if let Ok(mut bench) = Bench::new(&cfg, fs) {
            for _ in 0..10 {
                let s = bench.next_sample();
                prop_assert!(s.volts.iter().all(|v| !v.is_nan()));
            }
        }
    }

    #[test]
    fn arbitrary_csv(body in proptest::collection::vec(any::<u8>(), 0..300), header in 0..3usize) {
        let tmp = tempfile::Builder::new().prefix("c40-nopanic-").tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("fuzz.csv");
        let head: &[u8] = [&b"sample,cycle,ch0,ch1\n"[..], &b"t,ch0_volts,ch1_volts\n"[..], &b""[..]][header];
        std::fs::write(&path, [head, &body].concat()).unwrap();
        if let Ok(mut s) = RecordingSource::open(&InputRecording::new(&path), 4000.0) {
            for k in 0..50 {
                if s.volts(k).is_err() { break; }
            }
        }
        let wav = dir.join("fuzz.wav");
        let mut bytes = b"RIFF\x24\x00\x00\x00WAVEfmt \x10\x00\x00\x00\x01\x00\x02\x00\xa0\x0f\x00\x00\x80\x3e\x00\x00\x04\x00\x10\x00data".to_vec();
        bytes.extend_from_slice(&body);
        std::fs::write(&wav, &bytes).unwrap();
        if let Ok(mut s) = RecordingSource::open(&InputRecording::new(&wav), 4000.0) {
            for k in 0..50 {
                if s.volts(k).is_err() { break; }
            }
        }
    }
}
