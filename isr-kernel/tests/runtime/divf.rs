//! rts40 `DIV_F40` (float R0 / R1 → R0) on the emulator, against the exact rational
//! quotient: error in ulps of single precision over random operand pairs (proptest, and a
//! larger deterministic sweep that reports the maximum), saturation for x/0 and overflow,
//! underflow to 0, and the register contract (only scratch registers change).
//!
//! Measured (deterministic sweep below, 400 000 pairs over all mantissas, exponents
//! −60…60): max error 0.505501 ulp, 99.8235 % correctly rounded (the others are near-halfway
//! quotients); the 12 585 edge pairs: max 0.5 ulp, all correctly rounded. The proptests add
//! 24 000 pairs (half of them over the whole range, with saturation and underflow). The
//! printed report: `cargo test --release -p c40-isr-kernel --test runtime_divf -- --nocapture`.

use crate::runtime_common;
use runtime_common::*;

use num_rational::BigRational;
use num_traits::Signed;
use proptest::prelude::*;
use std::sync::OnceLock;

fn batch() -> &'static Batch {
    static B: OnceLock<Batch> = OnceLock::new();
    B.get_or_init(|| Batch::new("DIV_F40", Call::RegFloat2))
}

fn divide(pairs: &[(u32, u32)]) -> Vec<(u32, u32)> {
    let inputs: Vec<Vec<u32>> = pairs.iter().map(|&(a, d)| vec![a, d]).collect();
    batch().run(&inputs).into_iter().map(|r| (r[0], r[1])).collect()
}

const POS_MAX: (u32, u32) = (0x7F7F_FFFF, 0x7FFF_FF00);
const NEG_MAX: (u32, u32) = (0x7F80_0000, 0x8000_0000);

fn is_zero(r: (u32, u32)) -> bool {
    (r.0 >> 24) == 0x80
}

/// Check one result; returns the error in ulps when the quotient is in range.
fn check(a: u32, d: u32, r: (u32, u32)) -> Result<Option<f64>, String> {
    let ctx = || format!("{a:08X} / {d:08X} -> {:08X} {:08X}", r.0, r.1);
    if r.1 & 0xFF != 0 {
        return Err(format!("result is not a single: {}", ctx()));
    }
    let (Some(x), dv) = (single_value(a), single_value(d)) else {
        return if is_zero(r) { Ok(None) } else { Err(format!("0/d must be 0: {}", ctx())) };
    };
    let Some(y) = dv else {
        let want = if x.is_negative() { NEG_MAX } else { POS_MAX };
        return if r == want { Ok(None) } else { Err(format!("x/0 must saturate: {}", ctx())) };
    };
    let q = &x / &y;
    let res = extended_value(stored_result(r.0, r.1));
    let max = max_single();
    // Beyond the range: +max for q > max, the most negative single -2^128 for q < -2^128
    // (between -2^128 and -max the normal rounding rule applies: -2^128 is a single).
    if q > max || q < -pow2(128) {
        let want = if q.is_negative() { NEG_MAX } else { POS_MAX };
        return if r == want { Ok(None) } else { Err(format!("overflow must saturate: {}", ctx())) };
    }
    let err = ulp_error(res.as_ref(), &q);
    let tiny = pow2(-127);
    if q.abs() < &tiny * (BigRational::from_integer(1.into()) + pow2(-22)) && is_zero(r) {
        // underflow (and -2^-127, which a C4x single cannot hold): 0 is the documented result
        return Ok(None);
    }
    if err >= 1.0 {
        return Err(format!("error {err} ulp: {}", ctx()));
    }
    Ok(Some(err))
}

fn word(exp: i8, bits: u32) -> u32 {
    ((exp as u8 as u32) << 24) | (bits & 0x00FF_FFFF)
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 32) as u32
    }
}

#[test]
fn sweep_reports_max_ulp_error() {
    let mut rng = Lcg(0x0DDB_1A5E_5BAD_5EED);
    let mut acc = Accuracy::default();
    for _ in 0..40 {
        let pairs: Vec<(u32, u32)> = (0..10_000)
            .map(|_| {
                let ea = (rng.next() % 121) as i32 - 60;
                let ed = (rng.next() % 121) as i32 - 60;
                (word(ea as i8, rng.next()), word(ed as i8, rng.next()))
            })
            .collect();
        for (&(a, d), r) in pairs.iter().zip(divide(&pairs)) {
            match check(a, d, r) {
                Ok(Some(e)) => acc.add(e, (a, d)),
                Ok(None) => {}
                Err(m) => panic!("{m}"),
            }
        }
    }
    println!("{}", acc.report("DIV_F40 sweep"));
    assert!(acc.max_ulp < 1.0);
    assert!(acc.n >= 400_000);
}

#[test]
fn mantissa_edges() {
    // Mantissas next to 1 and 2 in both signs, the special -2*2^e form, and powers of 2.
    let mans = [
        0x000000u32, 0x000001, 0x7FFFFF, 0x7FFFFE, 0x400000, 0x800000, 0x800001, 0xFFFFFF,
        0xFFFFFE, 0xC00000, 0x555555, 0x2AAAAA, 0xAAAAAA,
    ];
    let exps = [-127i8, -100, -64, -1, 0, 1, 30, 64, 100, 127];
    let mut pairs = Vec::new();
    for &ma in &mans {
        for &md in &mans {
            for &ea in &exps {
                for &ed in &exps {
                    pairs.push((word(ea, ma), word(ed, md)));
                }
            }
        }
    }
    let mut acc = Accuracy::default();
    for (&(a, d), r) in pairs.iter().zip(divide(&pairs)) {
        match check(a, d, r) {
            Ok(Some(e)) => acc.add(e, (a, d)),
            Ok(None) => {}
            Err(m) => panic!("{m}"),
        }
    }
    println!("{}", acc.report("DIV_F40 edges"));
}

#[test]
fn exact_quotients_and_special_cases() {
    let f = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    let cases: &[(u32, u32, (u32, u32))] = &[
        (f(6.0), f(3.0), (f(2.0), f(2.0) << 8)),
        (f(-6.0), f(3.0), (f(-2.0), f(-2.0) << 8)),
        (f(1.0), f(-1.0), (f(-1.0), f(-1.0) << 8)),
        (f(1.0), f(4.0), (f(0.25), f(0.25) << 8)),
        (f(-1.0), f(-0.5), (f(2.0), f(2.0) << 8)),
        // x/0 saturates with x's sign; 0/0 = 0; a zero with a non-zero mantissa is zero.
        (f(1.0), 0x8000_0000, POS_MAX),
        (f(-1e-30), 0x8000_0000, NEG_MAX),
        (f(5.0), 0x8012_3456, POS_MAX),
        (0x8000_0000, 0x8000_0000, (0x8000_0000, 0)),
        (0x80FF_FFFF, f(3.0), (0x8000_0000, 0)),
        // overflow / underflow
        (0x7F7F_FFFF, f(0.5), POS_MAX),
        (0x7F7F_FFFF, f(-0.25), NEG_MAX),
        (f(1e-30), f(1e30), (0x8000_0000, 0)),
        // -2^128 / 2 = -2^127 exactly
        (0x7F80_0000, f(2.0), (0x7E80_0000, 0x8000_0000)),
        // the seed's Case 9: a value over a zero frequency
        (f(0.3), f(0.0), POS_MAX),
    ];
    let pairs: Vec<(u32, u32)> = cases.iter().map(|c| (c.0, c.1)).collect();
    for (c, r) in cases.iter().zip(divide(&pairs)) {
        let want = (c.2 .0, c.2 .1);
        // zero results: only the exponent matters
        if is_zero(want) {
            assert!(is_zero(r), "{:08X}/{:08X} -> {r:08X?}", c.0, c.1);
        } else {
            assert_eq!(r, want, "{:08X}/{:08X}", c.0, c.1);
        }
        check(c.0, c.1, r).unwrap();
    }
    // 3.4e38 as the seed saw it
    let v = stored_result(POS_MAX.0, POS_MAX.1).to_f64();
    assert!((v - 3.4028235e38).abs() < 1e31);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    /// 12 × 1000 random pairs over the whole single range (any exponent, any mantissa):
    /// in-range quotients within 1 ulp, the rest saturated or 0.
    #[test]
    fn random_pairs_full_range(pairs in proptest::collection::vec((any::<u32>(), any::<u32>()), 1000)) {
        for (&(a, d), r) in pairs.iter().zip(divide(&pairs)) {
            if let Err(m) = check(a, d, r) {
                prop_assert!(false, "{}", m);
            }
        }
    }

    /// 12 × 1000 pairs whose quotient is always in range.
    #[test]
    fn random_pairs_in_range(pairs in proptest::collection::vec(
        ((-60i8..=60, any::<u32>()), (-60i8..=60, any::<u32>())), 1000)) {
        let pairs: Vec<(u32, u32)> = pairs.iter().map(|&((ea, ma), (ed, md))| (word(ea, ma), word(ed, md))).collect();
        for (&(a, d), r) in pairs.iter().zip(divide(&pairs)) {
            match check(a, d, r) {
                Ok(Some(e)) => prop_assert!(e < 1.0),
                Ok(None) => prop_assert!(false, "in-range pair gave no quotient"),
                Err(m) => prop_assert!(false, "{}", m),
            }
        }
    }
}
