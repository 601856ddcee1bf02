//! Property tests of the C4x float unit against an exact big-rational reference.
//!
//! The reference is written from the manual's definitions, independently of the code under
//! test (no shifts of packed mantissas): a C4x value is decoded with the formula
//! `((s ? −2 : 1) + f/2^31) · 2^e` (guide §5.3), operations are done exactly on rationals,
//! and the result is brought back to the format the way the chip does it:
//! - ADDF/SUBF: the smaller-exponent operand is first floored to a multiple of the larger
//!   operand's LSB `2^(e_max − 31)` (alignment discards LSBs, C3x guide Fig. 5-17), then the
//!   exact sum is floored to a 32-bit mantissa at its own exponent;
//! - MPYF: operands floored to 24-bit mantissas (their 8 LSBs ignored), exact product
//!   floored to a 32-bit mantissa (Fig. 5-16);
//! - FLOAT is exact, FIX is `floor`, NEGF/ABSF/NORM are exact, RND rounds half up to a
//!   24-bit mantissa (§5.8);
//! - exponent > 127 saturates with V, < −127 gives 0 with UF.

use c40_emulator::float::*;
use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use proptest::prelude::*;

type Q = BigRational;

fn pow2(k: i64) -> Q {
    if k >= 0 {
        Q::from_integer(BigInt::one() << k as usize)
    } else {
        Q::new(BigInt::one(), BigInt::one() << (-k) as usize)
    }
}

/// Exact value of an extended register, from the guide's formula.
fn val(x: F40) -> Q {
    if x.exp == -128 {
        return Q::zero();
    }
    let s = x.man >> 31;
    let f = (x.man & 0x7FFF_FFFF) as i64;
    let lead = if s == 1 { -2 } else { 1 };
    let m = Q::from_integer(BigInt::from(lead)) + Q::new(BigInt::from(f), BigInt::one() << 31usize);
    m * pow2(x.exp as i64)
}

/// floor(log2(v)) for v > 0.
fn floor_log2(v: &Q) -> i64 {
    let mut e = v.numer().bits() as i64 - v.denom().bits() as i64;
    if *v < pow2(e) {
        e -= 1;
    }
    e
}

/// The exponent of v in C4x normal form: v/2^e ∈ [1, 2) or [−2, −1).
fn c4x_exp(v: &Q) -> i64 {
    if v.is_positive() {
        floor_log2(v)
    } else {
        let a = -v.clone();
        let e = floor_log2(&a);
        if a == pow2(e) {
            e - 1
        } else {
            e
        }
    }
}

/// The chip's result for an exact value v: floor to a mantissa with `frac` fraction bits
/// at v's own exponent, then the exponent range rules. `frac` ≤ 31.
fn floor_to(v: &Q, frac: u32) -> FResult {
    if v.is_zero() {
        return FResult { value: F40::ZERO, flags: FLAG_Z };
    }
    let e = c4x_exp(v);
    if e > 127 {
        return if v.is_negative() {
            FResult { value: F40::MOST_NEGATIVE, flags: FLAG_V | FLAG_N }
        } else {
            FResult { value: F40::MOST_POSITIVE, flags: FLAG_V }
        };
    }
    if e < -127 {
        return FResult { value: F40::ZERO, flags: FLAG_UF | FLAG_Z };
    }
    let s = (v * pow2(frac as i64 - e)).floor().to_integer().to_i64().unwrap();
    // s ∈ [2^frac, 2^(frac+1)) or [−2^(frac+1), −2^frac): place it at bit 31 and drop the
    // hidden bit by flipping bit 31 (s : !s : f layout).
    let man = ((s << (31 - frac)) as u32) ^ 0x8000_0000;
    FResult {
        value: F40 { exp: e as i8, man },
        flags: if v.is_negative() { FLAG_N } else { 0 },
    }
}

fn exact(v: &Q) -> FResult {
    floor_to(v, 31)
}

fn floor_mult(v: &Q, unit: &Q) -> Q {
    (v / unit).floor() * unit
}

fn ref_add(a: F40, b: F40, sub: bool) -> FResult {
    let (va, vb) = (val(a), val(b));
    if a.exp == -128 || b.exp == -128 {
        return exact(&if sub { va - vb } else { va + vb });
    }
    let unit = pow2(a.exp.max(b.exp) as i64 - 31);
    let (va, vb) = if a.exp >= b.exp { (va, floor_mult(&vb, &unit)) } else { (floor_mult(&va, &unit), vb) };
    exact(&if sub { va - vb } else { va + vb })
}

fn single_part(x: F40) -> F40 {
    F40 { exp: x.exp, man: x.man & 0xFFFF_FF00 }
}

fn ref_mpy(a: F40, b: F40) -> FResult {
    exact(&(val(single_part(a)) * val(single_part(b))))
}

fn ref_fix(a: F40) -> (u32, Flags) {
    let v = val(a).floor().to_integer();
    match v.to_i32() {
        Some(i) => (i as u32, if i == 0 { FLAG_Z } else if i < 0 { FLAG_N } else { 0 }),
        None if v.is_negative() => (0x8000_0000, FLAG_V | FLAG_N),
        None => (0x7FFF_FFFF, FLAG_V),
    }
}

fn ref_rnd(a: F40) -> FResult {
    if a.exp == -128 {
        return FResult { value: F40::ZERO, flags: FLAG_UF };
    }
    // half an LSB of the single mantissa at the source exponent, then floor to that LSB
    let lsb = pow2(a.exp as i64 - 23);
    let r = floor_mult(&(val(a) + &lsb / Q::from_integer(BigInt::from(2))), &lsb);
    let mut out = exact(&r);
    if out.flags & FLAG_V != 0 {
        out.value = F40 { exp: 127, man: 0x7FFF_FF00 };
    }
    out.flags &= !FLAG_Z;
    out
}

fn ref_norm(a: F40) -> FResult {
    if a.exp == -128 {
        return if a.man == 0 {
            FResult { value: F40::ZERO, flags: FLAG_Z }
        } else {
            FResult { value: F40::ZERO, flags: FLAG_UF }
        };
    }
    let v = Q::from_integer(BigInt::from(a.man as i32)) * pow2(a.exp as i64 - 31);
    exact(&v)
}

// ---------------------------------------------------------------- strategies

fn exp_s() -> impl Strategy<Value = i8> {
    prop_oneof![
        4 => any::<i8>(),
        4 => -3i8..=3,
        1 => Just(-128i8),
        1 => Just(127i8),
        1 => Just(-127i8),
        1 => 125i8..=127,
        1 => -127i8..=-124,
    ]
}

fn man_s() -> impl Strategy<Value = u32> {
    prop_oneof![
        6 => any::<u32>(),
        1 => Just(0u32),
        1 => Just(0x8000_0000u32),
        1 => Just(0x7FFF_FFFFu32),
        1 => Just(0xFFFF_FFFFu32),
        1 => (0u32..0x200).prop_map(|x| x << 8),
        1 => (0u32..0x200).prop_map(|x| 0x8000_0000 | x),
        1 => 0u32..0x100,
        1 => (0u32..0x100).prop_map(|x| 0xFFFF_FF00 | x),
    ]
}

fn f40() -> impl Strategy<Value = F40> {
    (exp_s(), man_s()).prop_map(|(exp, man)| F40 { exp, man })
}

/// Pairs whose exponents are close, so that alignment, cancellation and carries all happen.
fn pair() -> impl Strategy<Value = (F40, F40)> {
    prop_oneof![
        (f40(), f40()),
        (f40(), -40i32..=40, man_s()).prop_map(|(a, d, m)| {
            let e = (a.exp as i32 + d).clamp(-127, 127) as i8;
            (a, F40 { exp: e, man: m })
        }),
        // b ≈ −a: heavy cancellation
        (f40(), 0u32..4).prop_map(|(a, d)| {
            let n = negf(a).value;
            (a, F40 { exp: n.exp, man: n.man ^ d })
        }),
    ]
}

fn cfg(cases: u32) -> ProptestConfig {
    ProptestConfig { cases, ..ProptestConfig::default() }
}

proptest! {
    #![proptest_config(cfg(3000))]

    #[test]
    fn addf_matches_reference((a, b) in pair()) {
        prop_assert_eq!(addf(a, b), ref_add(a, b, false), "{:?} + {:?}", a, b);
    }

    #[test]
    fn subf_matches_reference((a, b) in pair()) {
        prop_assert_eq!(subf(a, b), ref_add(a, b, true), "{:?} - {:?}", a, b);
        prop_assert_eq!(cmpf(a, b), ref_add(a, b, true).flags);
    }

    #[test]
    fn mpyf_matches_reference((a, b) in pair()) {
        prop_assert_eq!(mpyf(a, b), ref_mpy(a, b), "{:?} * {:?}", a, b);
    }

    #[test]
    fn float_matches_reference(i in prop_oneof![any::<i32>(), -4i32..4, Just(i32::MIN), Just(i32::MAX)]) {
        let r = float_int(i);
        prop_assert_eq!(r, exact(&Q::from_integer(BigInt::from(i))));
        // FLOAT then FIX is the identity (FLOAT is exact).
        prop_assert_eq!(fix(r.value).0, i as u32);
    }

    #[test]
    fn fix_matches_reference(a in f40()) {
        prop_assert_eq!(fix(a), ref_fix(a), "{:?}", a);
    }

    #[test]
    fn negf_absf_norm_rnd_match_reference(a in f40()) {
        prop_assert_eq!(negf(a), exact(&-val(a)), "negf {:?}", a);
        prop_assert_eq!(absf(a), exact(&val(a).abs()), "absf {:?}", a);
        prop_assert_eq!(norm(a), ref_norm(a), "norm {:?}", a);
        prop_assert_eq!(rnd(a), ref_rnd(a), "rnd {:?}", a);
    }

    #[test]
    fn rcpf_is_floor_of_reciprocal_to_8_bits(a in f40()) {
        let r = rcpf(a);
        if a.exp == -128 {
            prop_assert_eq!(r, FResult { value: F40::MOST_POSITIVE, flags: FLAG_V });
        } else {
            prop_assert_eq!(r, floor_to(&(Q::one() / val(a)), 8), "{:?}", a);
        }
    }

    #[test]
    fn rsqrf_is_floor_of_rsqrt_to_8_bits(a in f40()) {
        let r = rsqrf(a);
        if a.exp == -128 {
            prop_assert_eq!(r, FResult { value: F40::MOST_POSITIVE, flags: FLAG_V });
        } else {
            // r ≤ 1/√|a| < r + ulp  ⇔  r²·|a| ≤ 1 < (r + ulp)²·|a|, with 8 fraction bits.
            prop_assert_eq!(r.flags, 0);
            prop_assert_eq!(r.value.man & 0x007F_FFFF, 0);
            let v = val(a).abs();
            let y = val(r.value);
            let ulp = pow2(r.value.exp as i64 - 8);
            prop_assert!(&y * &y * &v <= Q::one(), "{:?} -> {:?} too big", a, r);
            let y1 = &y + ulp;
            prop_assert!(&y1 * &y1 * &v > Q::one(), "{:?} -> {:?} too small", a, r);
        }
    }

    #[test]
    fn frieee_toieee_against_host_ieee(w in any::<u32>()) {
        let f = f32::from_bits(w);
        let r = frieee(w);
        if f.is_normal() {
            // exact for every normal IEEE single (Table 5-1 cases 3-5)
            prop_assert_eq!(r.value.to_f64(), f as f64);
            prop_assert_eq!(r.value.man & 0xFF, 0);
            // and back (Table 5-2), except −2^−126, which the table sends to +0 (e2 = −127).
            let back = toieee(r.value).0;
            if w == 0x8080_0000 { prop_assert_eq!(back, 0); } else { prop_assert_eq!(back, w); }
        } else if f.is_nan() || f.is_infinite() {
            prop_assert!(r.flags & FLAG_V != 0);
            prop_assert_eq!(r.value.exp, 127);
        } else {
            prop_assert_eq!(r.value, F40::ZERO); // zeros and denormals flush
        }
    }

    #[test]
    fn toieee_is_exact_on_truncated_single(a in f40()) {
        let (w, _) = toieee(a);
        let t = single_part(a);
        if a.exp > -127 && !(a.exp == 127 && a.man & 0xFFFF_FF00 == 0x8000_0000) {
            prop_assert_eq!(f32::from_bits(w) as f64, t.to_f64(), "{:?}", a);
        }
    }

    /// Every f32 the C4x single format can hold converts to it exactly and back.
    #[test]
    fn f32_roundtrip(w in any::<u32>()) {
        let f = f32::from_bits(w);
        let holdable = f == 0.0 || f.is_normal()
            || (f.is_subnormal() && f.abs() >= 2f32.powi(-127) && f != -(2f32.powi(-127)));
        if holdable {
            let c = single_from_f64(f as f64);
            prop_assert!(c.is_some(), "{:e} ({:08x}) not converted", f, w);
            let back = F40::from_single(c.unwrap()).to_f64() as f32;
            prop_assert!(back == f, "{:e} -> {:08x?} -> {:e}", f, c, back);
            // the exact decimal text of the f32 converts to the same word
            let text = exact_decimal_of_f32(f);
            prop_assert_eq!(Decimal::parse(&text).unwrap().to_single(), c);
        }
    }
}

/// Exact decimal of an f32 via the reference rationals (independent of the code's printer).
fn exact_decimal_of_f32(f: f32) -> String {
    let q = Q::from_float(f as f64).unwrap_or_else(Q::zero);
    if q.is_zero() {
        return "0".into();
    }
    // q = n / 2^k → n·5^k / 10^k
    let (n, d) = (q.numer().clone(), q.denom().clone());
    let k = d.bits() - 1;
    let digits = (n.abs() * BigInt::from(5).pow(k as u32)).to_string();
    let (neg, k) = (n.is_negative(), k as usize);
    let body = if k == 0 {
        digits
    } else if digits.len() <= k {
        format!("0.{}{}", "0".repeat(k - digits.len()), digits)
    } else {
        format!("{}.{}", &digits[..digits.len() - k], &digits[digits.len() - k..])
    };
    if neg { format!("-{body}") } else { body }
}

proptest! {
    #![proptest_config(cfg(1000))]

    /// The nearest conversions agree with a rational reference: the chosen word's value is
    /// at least as close to x as its two neighbours (ties: the even one).
    #[test]
    fn nearest_single_is_nearest(bits in any::<u64>()) {
        let x = f64::from_bits(bits);
        let Some(q) = Q::from_float(x) else { return Ok(()) };
        let got = single_from_f64(x);
        if q.is_zero() { prop_assert_eq!(got, Some(0x8000_0000)); return Ok(()); }
        // candidate = floor and ceil at 23 fraction bits of x's own exponent
        let e = c4x_exp(&q);
        let unit = pow2(e - 23);
        let lo = floor_mult(&q, &unit);
        let hi = &lo + &unit;
        let (dl, dh) = (&q - &lo, &hi - &q);
        let pick = if dl < dh { lo } else if dh < dl { hi } else {
            // tie: even mantissa integer
            let m = (&lo / &unit).to_integer();
            if m.is_even() { lo } else { hi }
        };
        let r = floor_to(&pick, 23);
        let want = if r.flags & (FLAG_V | FLAG_UF) != 0 || pick.is_zero() { None } else { Some(r.value.to_single()) };
        prop_assert_eq!(got, want, "{:e}", x);
    }
}

proptest! {
    #![proptest_config(cfg(2000))]

    /// Bad input never panics: any bit pattern through every operation and conversion.
    #[test]
    fn no_panics(ea in any::<i8>(), ma in any::<u32>(), eb in any::<i8>(), mb in any::<u32>(),
                 i in any::<i32>(), w in any::<u32>(), b40 in any::<u64>(), fbits in any::<u64>(),
                 s in any::<i64>(), k in -2000i16..2000) {
        let (a, b) = (F40 { exp: ea, man: ma }, F40 { exp: eb, man: mb });
        let _ = (addf(a, b), subf(a, b), mpyf(a, b), cmpf(a, b), negf(a), absf(a), norm(a), rnd(a));
        let _ = (fix(a), float_int(i), toieee(a), frieee(w), rcpf(a), rsqrf(a));
        let _ = (F40::from_bits40(b40).to_decimal(), a.to_f64(), a.to_single(), F40::from_single(w));
        let _ = F40::from_short(w as u16).to_decimal();
        let x = f64::from_bits(fbits);
        let _ = (single_from_f64(x), short_from_f64(x), extended_from_f64(x));
        let _ = exact_decimal(s, k);
    }

    #[test]
    fn exact_decimal_is_exact(s in any::<i64>(), k in -300i16..300) {
        let text = exact_decimal(s, k);
        let want = Q::from_integer(BigInt::from(s)) * pow2(k as i64);
        // parse the text back as a rational
        let (neg, body) = match text.strip_prefix('-') { Some(b) => (true, b), None => (false, text.as_str()) };
        let (int, frac) = body.split_once('.').unwrap_or((body, ""));
        prop_assert!(!frac.ends_with('0'));
        let n: BigInt = format!("{int}{frac}").parse().unwrap();
        let mut got = Q::new(n, BigInt::from(10).pow(frac.len() as u32));
        if neg { got = -got; }
        prop_assert_eq!(got, want);
    }

    #[test]
    fn decimal_parse_never_panics(s in "[-+0-9.eE ]{0,40}", t in ".{0,20}") {
        for text in [&s, &t] {
            if let Ok(d) = Decimal::parse(text) {
                let _ = (d.to_short(), d.to_single(), d.to_extended());
            }
        }
    }
}

/// The flag-update rule examples from the reference §9 once more, through the public API.
#[test]
fn reference_section_9_vectors() {
    assert_eq!(addf(F40::from_single(0), F40::from_single(0xFF80_0000)).flags, FLAG_Z);
    assert_eq!(mpyf(F40::from_single(0x0100_0000), F40::from_single(0x0080_0000)).value.to_single(), 0x0180_0000);
    assert_eq!(float_int(1).value, F40 { exp: 0, man: 0 });
    assert_eq!(float_int(-1).value, F40 { exp: -1, man: 0x8000_0000 });
    assert_eq!(fix(F40::from_single(0xFE80_0000)).0, -1i32 as u32);
    assert_eq!(fix(F40 { exp: 31, man: 0 }), (0x7FFF_FFFF, FLAG_V));
    assert_eq!(norm(F40 { exp: 0, man: 0x0000_1001 }).value, F40 { exp: -19, man: 0x0008_0000 });
}
