//! rts40 `_sqrt` and `_fabs` (math.h, stack convention) on the emulator: sqrt against the
//! exact square root (big-integer square root, 80 extra bits), x < 0 → 0.0 (the seed's
//! Case 9), x = 0 → 0.0; fabs exact. Both called as compiled code calls them: argument
//! pushed, `CALL _sqrt`, caller pops.
//!
//! Measured (sweep below: 200 000 positive singles of every exponent): max error 0.502108
//! ulp, 99.898 % correctly rounded (the rest: near-halfway roots); plus 10 000 arbitrary
//! words by proptest. Printed report:
//! `cargo test --release -p c40-isr-kernel --test runtime_sqrt -- --nocapture`.

use crate::runtime_common;
use runtime_common::*;

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{Signed, Zero};
use proptest::prelude::*;
use std::sync::OnceLock;

fn sqrt_batch() -> &'static Batch {
    static B: OnceLock<Batch> = OnceLock::new();
    B.get_or_init(|| Batch::new("_sqrt", Call::StackFloat1))
}

fn fabs_batch() -> &'static Batch {
    static B: OnceLock<Batch> = OnceLock::new();
    B.get_or_init(|| Batch::new("_fabs", Call::StackFloat1))
}

fn call(b: &Batch, xs: &[u32]) -> Vec<(u32, u32)> {
    let inputs: Vec<Vec<u32>> = xs.iter().map(|&x| vec![x]).collect();
    b.run(&inputs).into_iter().map(|r| (r[0], r[1])).collect()
}

/// √x to within 2^-80 relative (rounded down), for x > 0.
fn sqrt_ref(x: &BigRational) -> BigRational {
    // x = n / 2^s exactly (a C4x value is dyadic).
    let mut n = x.numer().clone();
    let d = x.denom().clone();
    let mut s = d.bits() as i64 - 1;
    assert_eq!(BigInt::from(1) << (s as usize), d);
    if s % 2 != 0 {
        n <<= 1;
        s += 1;
    }
    const P: usize = 100;
    let r = (n << (2 * P)).sqrt();
    BigRational::new(r, BigInt::from(1) << (P + s as usize / 2))
}

fn check_sqrt(x: u32, r: (u32, u32)) -> Result<Option<f64>, String> {
    let ctx = || format!("sqrt({x:08X}) -> {:08X} {:08X}", r.0, r.1);
    if r.1 & 0xFF != 0 {
        return Err(format!("result is not a single: {}", ctx()));
    }
    let res = extended_value(stored_result(r.0, r.1));
    match single_value(x) {
        None if res.is_none() => Ok(None),
        None => Err(format!("sqrt(0) must be 0: {}", ctx())),
        Some(v) if v.is_negative() => {
            if res.is_none() {
                Ok(None)
            } else {
                Err(format!("sqrt(x<0) must be 0: {}", ctx()))
            }
        }
        Some(v) => {
            let err = ulp_error(res.as_ref(), &sqrt_ref(&v));
            if err >= 1.0 {
                Err(format!("error {err} ulp: {}", ctx()))
            } else {
                Ok(Some(err))
            }
        }
    }
}

fn positive(exp: i8, frac: u32) -> u32 {
    ((exp as u8 as u32) << 24) | (frac & 0x007F_FFFF)
}

#[test]
fn sweep_reports_max_ulp_error() {
    let mut xs = Vec::new();
    let mut seed = 0x1234_5678_9ABC_DEF0u64;
    for i in 0..200_000u32 {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let e = (i % 255) as i32 - 127;
        xs.push(positive(e as i8, (seed >> 40) as u32));
    }
    let mut acc = Accuracy::default();
    for chunk in xs.chunks(20_000) {
        for (&x, r) in chunk.iter().zip(call(sqrt_batch(), chunk)) {
            match check_sqrt(x, r) {
                Ok(Some(e)) => acc.add(e, (x, 0)),
                Ok(None) => panic!("positive x gave 0"),
                Err(m) => panic!("{m}"),
            }
        }
    }
    println!("{}", acc.report("sqrt sweep"));
    assert!(acc.max_ulp < 1.0);
}

#[test]
fn special_values() {
    let f = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    let xs = [
        f(4.0),
        f(2.0),
        f(1.0),
        f(0.25),
        f(9.0),
        f(1e-30),
        f(1e30),
        0x7F7F_FFFF,   // largest single
        positive(-127, 0), // 2^-127
        positive(-126, 0), // 2^-126
        0x8000_0000,   // 0
        0x8012_3456,   // 0 with a stray mantissa
        f(-1.0),       // Case 9: sqrt of a negative number
        f(-1e-30),
        0x7F80_0000,   // most negative single
    ];
    let rs = call(sqrt_batch(), &xs);
    for (&x, &r) in xs.iter().zip(&rs) {
        check_sqrt(x, r).unwrap();
    }
    assert_eq!(rs[0], (f(2.0), f(2.0) << 8), "sqrt(4) = 2 exactly");
    assert_eq!(rs[2], (f(1.0), 0), "sqrt(1) = 1");
    assert_eq!(rs[3], (f(0.5), f(0.5) << 8));
    assert_eq!(rs[4], (f(3.0), f(3.0) << 8));
    assert_eq!(rs[9].0 >> 24, 0xC1, "sqrt(2^-126) = 2^-63");
    for r in &rs[10..] {
        assert_eq!(r.0 >> 24, 0x80, "zero or negative -> 0.0");
    }
}

#[test]
fn fabs_is_exact() {
    let f = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    let xs = [f(-2.5), f(2.5), f(-1.0), f(-2.0), 0x8000_0000, f(-1e-38), 0x7F7F_FFFF];
    let rs = call(fabs_batch(), &xs);
    for (&x, &r) in xs.iter().zip(&rs) {
        let v = single_value(x);
        let got = extended_value(stored_result(r.0, r.1));
        assert_eq!(got, v.map(|v| v.abs()), "fabs({x:08X})");
    }
    // most negative single: ABSF saturates
    let r = call(fabs_batch(), &[0x7F80_0000]);
    assert_eq!(r[0], (0x7F7F_FFFF, 0x7FFF_FFFF));
    assert!(BigRational::zero() < extended_value(stored_result(r[0].0, r[0].1)).unwrap());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10, failure_persistence: None, ..ProptestConfig::default() })]

    /// 10 × 1000 arbitrary words: positive ones within 1 ulp of √x, the rest 0.
    #[test]
    fn random_words(xs in proptest::collection::vec(any::<u32>(), 1000)) {
        for (&x, r) in xs.iter().zip(call(sqrt_batch(), &xs)) {
            if let Err(m) = check_sqrt(x, r) { prop_assert!(false, "{}", m); }
        }
    }
}
