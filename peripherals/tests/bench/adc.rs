//! The Crystal DM's A/D conversion: sign inversion, 16384 codes/V, clipping, D31–D16.

use c40_peripherals::bench::{Bench, BenchConfig};
use c40_peripherals::crystal_dm::{adc_code, bus_word, code_from_bus_word, code_to_volts};
use proptest::prelude::*;

#[test]
fn known_voltages() {
    // §4.1.4: inverting unity-gain stage; App. B: volts = −code/16384.
    assert_eq!(adc_code(0.0), 0);
    assert_eq!(adc_code(1.0), -16384);
    assert_eq!(adc_code(-1.0), 16384);
    assert_eq!(adc_code(0.5), -8192);
    assert_eq!(adc_code(1.0 / 16384.0), -1);
    assert_eq!(adc_code(-1.0 / 16384.0), 1);
    // Round to nearest: 0.4 code → 0, 0.6 code → ∓1.
    assert_eq!(adc_code(0.4 / 16384.0), 0);
    assert_eq!(adc_code(0.6 / 16384.0), -1);
    assert_eq!(adc_code(-0.6 / 16384.0), 1);
    // Full scale and clipping: +2 V → −32768 exactly; −2 V → +32768 → clipped to +32767.
    assert_eq!(adc_code(2.0), -32768);
    assert_eq!(adc_code(-2.0), 32767);
    assert_eq!(adc_code(-32767.0 / 16384.0), 32767);
    assert_eq!(adc_code(2.5), -32768);
    assert_eq!(adc_code(-2.5), 32767);
    assert_eq!(adc_code(1e9), -32768);
    assert_eq!(adc_code(-1e9), 32767);
}

#[test]
fn upper_half_word() {
    assert_eq!(bus_word(0), 0);
    assert_eq!(bus_word(1), 0x0001_0000);
    assert_eq!(bus_word(-1), 0xFFFF_0000);
    assert_eq!(bus_word(-16384), 0xC000_0000);
    assert_eq!(bus_word(i16::MAX), 0x7FFF_0000);
    assert_eq!(bus_word(i16::MIN), 0x8000_0000);
    // The seed's ISR: y = *DM1_CH0_IN_DATA; y = (y >> 16); TY = -1*((float)y)/16384.
    let y = bus_word(adc_code(0.75)) as i32 >> 16;
    assert_eq!(-(y as f64) / 16384.0, 0.75);
}

proptest! {
    #[test]
    fn codes_round_trip(c in any::<i16>()) {
        prop_assert_eq!(adc_code(code_to_volts(c)), c);
        prop_assert_eq!(code_from_bus_word(bus_word(c)), c);
        prop_assert_eq!(bus_word(c) & 0xFFFF, 0);
    }

    #[test]
    fn monotone_and_within_half_a_code(v in -2.5f64..2.5) {
        let c = adc_code(v);
        prop_assert!(adc_code(v + 1e-4) <= c);
        if v > -32767.0 / 16384.0 && v < 2.0 {
            prop_assert!((f64::from(c) + v * 16384.0).abs() <= 0.5 + 1e-9);
        }
    }
}

#[test]
fn a_dm_device_asks_for_sample_k() {
    // The flow a DM bus device follows: open the inputs at the DM rate, then for each sample
    // k (at t = k/fs; `cycle` is when the CPU sees it) read the two bus words.
    let cfg = BenchConfig::default();
    let mut dm = cfg.dm_inputs(4000.0).unwrap();
    let mut bench = Bench::new(&cfg, 4000.0).unwrap();
    for k in 0..2000u64 {
        let cycle = k * 25_000_000 / 4000;
        let [w0, w1] = dm.bus_words(k, cycle).unwrap();
        let s = bench.next_sample();
        assert_eq!(s.t, k as f64 / 4000.0);
        // What the kernel computes: TY = -1*((float)(y >> 16))/16384.
        let ty = code_to_volts(code_from_bus_word(w0));
        let tu = code_to_volts(code_from_bus_word(w1));
        assert!((ty - s.volts[0]).abs() <= 0.5 / 16384.0 + 1e-12);
        assert!((tu - s.volts[1]).abs() <= 0.5 / 16384.0 + 1e-12);
    }
    dm.finish().unwrap();
}
