//! Exact decimal → C4x floating-point conversion for the assembler (`.float`, `.ldouble`,
//! short-float immediates of float instructions).
//!
//! Formats (reference `c4x-cpu.md` §3.1–3.2): two's-complement exponent, then a sign bit and
//! F fraction bits (F = 11 short, 23 single, 31 extended); the value is `(1 + f/2^F)·2^e`
//! (s = 0) or `(-2 + f/2^F)·2^e` (s = 1); the most negative exponent means zero.
//!
//! Rounding: the value is rounded to the **nearest** representable number, **ties to even**
//! (even = the stored fraction's LSB is 0). This is the `nearest_float_hex` /
//! `nearest_short_hex` truth column of the golden float table (golden README "How gas
//! rounds"); gas itself rounds ties away from zero and is sometimes 1 ulp low, so our words
//! differ from gas's `float_hex`/`short_hex` exactly on those rows (tested in
//! `tests/asm/float.rs`). Values whose rounded exponent does not fit are errors, never
//! clamped (gas: "Cannot represent exponent").
//!
//! The arithmetic is exact: a small unsigned big integer is enough (the literals are at most
//! a few hundred bits), so no host float is involved and no double rounding can happen.

use std::cmp::Ordering;

/// Little-endian base-2^32 unsigned integer, just the operations the conversion needs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BigUint(Vec<u32>);

impl BigUint {
    pub fn from_u64(v: u64) -> Self {
        let mut b = BigUint(vec![v as u32, (v >> 32) as u32]);
        b.trim();
        b
    }
    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }
    /// Number of significant bits (0 for zero).
    pub fn bit_len(&self) -> u32 {
        match self.0.last() {
            None => 0,
            Some(&top) => (self.0.len() as u32 - 1) * 32 + (32 - top.leading_zeros()),
        }
    }
    /// `self * m + a`.
    pub fn mul_add_small(&mut self, m: u32, a: u32) {
        let mut carry = a as u64;
        for limb in &mut self.0 {
            let t = *limb as u64 * m as u64 + carry;
            *limb = t as u32;
            carry = t >> 32;
        }
        if carry != 0 {
            self.0.push(carry as u32);
        }
        self.trim();
    }
    pub fn shl(&self, bits: u32) -> Self {
        if self.is_zero() {
            return self.clone();
        }
        let (w, b) = ((bits / 32) as usize, bits % 32);
        let mut out = vec![0u32; w];
        let mut carry = 0u32;
        for &limb in &self.0 {
            if b == 0 {
                out.push(limb);
            } else {
                out.push(limb << b | carry);
                carry = limb >> (32 - b);
            }
        }
        if carry != 0 {
            out.push(carry);
        }
        let mut r = BigUint(out);
        r.trim();
        r
    }
    /// `self - o`, requires `self >= o`.
    pub fn sub(&self, o: &BigUint) -> Self {
        let mut out = self.0.clone();
        let mut borrow = 0i64;
        for (i, limb) in out.iter_mut().enumerate() {
            let s = *limb as i64 - borrow - *o.0.get(i).unwrap_or(&0) as i64;
            if s < 0 {
                *limb = (s + (1i64 << 32)) as u32;
                borrow = 1;
            } else {
                *limb = s as u32;
                borrow = 0;
            }
        }
        debug_assert_eq!(borrow, 0);
        let mut r = BigUint(out);
        r.trim();
        r
    }
    fn cmp_big(&self, o: &BigUint) -> Ordering {
        self.0.len().cmp(&o.0.len()).then_with(|| {
            for i in (0..self.0.len()).rev() {
                match self.0[i].cmp(&o.0[i]) {
                    Ordering::Equal => continue,
                    x => return x,
                }
            }
            Ordering::Equal
        })
    }
    fn pow10(n: u32) -> Self {
        let mut b = BigUint::from_u64(1);
        for _ in 0..n {
            b.mul_add_small(10, 0);
        }
        b
    }
}

impl PartialOrd for BigUint {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for BigUint {
    fn cmp(&self, o: &Self) -> Ordering {
        self.cmp_big(o)
    }
}

/// An exact decimal value `(-1)^neg · digits · 10^exp10`, as written in the source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decimal {
    pub neg: bool,
    pub digits: BigUint,
    pub exp10: i32,
}

impl Decimal {
    pub fn from_i64(v: i64) -> Self {
        Decimal { neg: v < 0, digits: BigUint::from_u64(v.unsigned_abs()), exp10: 0 }
    }

    pub fn negate(mut self) -> Self {
        self.neg = !self.neg;
        self
    }

    /// Parse `123`, `1.5`, `.5`, `1.0e-08`, `2E3` (no sign). `None` if malformed or absurdly
    /// long (more than 800 digits or a decimal exponent beyond ±100000).
    pub fn parse(s: &str) -> Option<Decimal> {
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], Some(&s[i + 1..])),
            None => (s, None),
        };
        let (int, frac) = match mant.find('.') {
            Some(i) => (&mant[..i], &mant[i + 1..]),
            None => (mant, ""),
        };
        if int.is_empty() && frac.is_empty() {
            return None;
        }
        if !int.bytes().chain(frac.bytes()).all(|c| c.is_ascii_digit()) || int.len() + frac.len() > 800 {
            return None;
        }
        let mut e: i64 = match exp {
            None => 0,
            Some(x) => {
                let (neg, d) = match x.as_bytes().first() {
                    Some(b'+') => (false, &x[1..]),
                    Some(b'-') => (true, &x[1..]),
                    _ => (false, x),
                };
                if d.is_empty() || d.len() > 6 || !d.bytes().all(|c| c.is_ascii_digit()) {
                    return None;
                }
                let v: i64 = d.parse().ok()?;
                if neg {
                    -v
                } else {
                    v
                }
            }
        };
        let mut digits = BigUint::from_u64(0);
        for c in int.bytes().chain(frac.bytes()) {
            digits.mul_add_small(10, (c - b'0') as u32);
        }
        e -= frac.len() as i64;
        Some(Decimal { neg: false, digits, exp10: e as i32 })
    }
}

/// A C4x float format: `frac_bits` fraction bits, exponent range `-emax+1 ..= emax-1`
/// usable (the most negative exponent `-emax` means zero).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Format {
    pub frac_bits: u32,
    pub exp_bits: u32,
}

/// 16-bit short float (immediates of float instructions).
pub const SHORT: Format = Format { frac_bits: 11, exp_bits: 4 };
/// 32-bit single (`.float`, memory).
pub const SINGLE: Format = Format { frac_bits: 23, exp_bits: 8 };
/// 40-bit extended (R0–R11; `.ldouble`).
pub const EXTENDED: Format = Format { frac_bits: 31, exp_bits: 8 };

/// A rounded value in some [`Format`]: `exp` (zero: the format's most negative exponent),
/// `sign`, `frac` (F bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Encoded {
    pub exp: i32,
    pub sign: bool,
    pub frac: u64,
}

/// Why a value cannot be encoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FpError {
    /// |value| too large for the exponent field.
    TooLarge,
    /// |value| too small (non-zero but below the smallest normal number).
    TooSmall,
}

/// Round `d` to the nearest value of format `f`, ties to even.
pub fn encode(d: &Decimal, f: Format) -> Result<Encoded, FpError> {
    let emax = 1i32 << (f.exp_bits - 1); // exponent -emax means zero
    let zero = Encoded { exp: -emax, sign: false, frac: 0 };
    if d.digits.is_zero() {
        return Ok(zero);
    }
    // Reject absurd magnitudes before building huge integers: the decimal magnitude is
    // about digits·10^exp10; anything beyond 10^±60 is far outside every C4x format
    // (2^±128 ≈ 10^±38.5).
    let dec_mag = d.digits.bit_len() as i64 * 30103 / 100000 + d.exp10 as i64;
    if dec_mag > 60 {
        return Err(FpError::TooLarge);
    }
    if dec_mag < -60 {
        return Err(FpError::TooSmall);
    }
    // |v| = n / q exactly.
    let (n, q) = if d.exp10 >= 0 {
        let mut n = d.digits.clone();
        for _ in 0..d.exp10 {
            n.mul_add_small(10, 0);
        }
        (n, BigUint::from_u64(1))
    } else {
        (d.digits.clone(), BigUint::pow10((-d.exp10) as u32))
    };
    // e2 = floor(log2 |v|).
    let mut e2 = n.bit_len() as i32 - q.bit_len() as i32;
    let ge_pow2 = |e: i32| -> bool {
        // |v| >= 2^e ?
        if e >= 0 {
            n >= q.shl(e as u32)
        } else {
            n.shl((-e) as u32) >= q
        }
    };
    while !ge_pow2(e2) {
        e2 -= 1;
    }
    while ge_pow2(e2 + 1) {
        e2 += 1;
    }
    let exact_pow2 = {
        // |v| == 2^e2 ?
        let (a, b) = if e2 >= 0 { (n.clone(), q.shl(e2 as u32)) } else { (n.shl((-e2) as u32), q.clone()) };
        a == b
    };
    let fb = f.frac_bits as i32;
    // Negative values live on the grid of exponent e where |v| ∈ (2^e, 2^(e+1)]
    // ((-2 + f)·2^e covers [-2^(e+1), -2^e)); positive ones on |v| ∈ [2^e, 2^(e+1)).
    let mut e = if d.neg && exact_pow2 { e2 - 1 } else { e2 };
    // a = round_half_even(|v| · 2^(F - e)).
    let k = fb - e;
    let (num, den) = if k >= 0 { (n.shl(k as u32), q.clone()) } else { (n.clone(), q.shl((-k) as u32)) };
    // Quotient has at most F + 2 bits.
    let mut rem = num;
    let mut a: u64 = 0;
    for i in (0..=(fb as u32 + 1)).rev() {
        let t = den.shl(i);
        if rem >= t {
            rem = rem.sub(&t);
            a |= 1u64 << i;
        }
    }
    let twice = rem.shl(1);
    match twice.cmp(&den) {
        Ordering::Greater => a += 1,
        Ordering::Equal => {
            if a & 1 == 1 {
                a += 1
            }
        }
        Ordering::Less => {}
    }
    let one = 1u64 << fb;
    let (sign, frac) = if !d.neg {
        if a == one << 1 {
            e += 1;
            (false, 0)
        } else {
            (false, a - one)
        }
    } else if a == one {
        // Rounded to exactly -2^e: that is -2·2^(e-1) (reference §3.2).
        e -= 1;
        (true, 0)
    } else {
        (true, (one << 1) - a)
    };
    if e >= emax {
        return Err(FpError::TooLarge);
    }
    if e <= -emax {
        return Err(FpError::TooSmall);
    }
    Ok(Encoded { exp: e, sign, frac })
}

/// The 16-bit short-float word.
pub fn short_word(e: Encoded) -> u16 {
    (((e.exp as u32 & 0xF) << 12) | (e.sign as u32) << 11 | e.frac as u32) as u16
}

/// The 32-bit single-precision word.
pub fn single_word(e: Encoded) -> u32 {
    (e.exp as u32 & 0xFF) << 24 | (e.sign as u32) << 23 | e.frac as u32
}

/// `.ldouble`'s two words, laid out as gas lays them (golden README `.ldouble`): word 0 =
/// exponent<<24 | the top 24 bits of the mantissa word (sign + 23 fraction bits, i.e. the
/// extended value truncated to single, as STF does — reference §3.5), word 1 = the 32-bit
/// mantissa word (sign<<31 | 31-bit fraction) of the rounded extended value.
pub fn ldouble_words(e: Encoded) -> [u32; 2] {
    let man = (e.sign as u32) << 31 | e.frac as u32;
    [(e.exp as u32 & 0xFF) << 24 | man >> 8, man]
}

/// IEEE-754 single of `d` (`.ieee`), round to nearest even; overflow → error (gas gives
/// infinity; an assembler source that overflows a float is a mistake). Subnormals are
/// produced as IEEE defines them.
pub fn ieee_single(d: &Decimal) -> Result<u32, FpError> {
    let sign = (d.neg as u32) << 31;
    if d.digits.is_zero() {
        return Ok(sign);
    }
    // Reuse the exact rounding with a 23-bit fraction, then map C4x-style fields to IEEE.
    // Normal range: exponent -126..=127. Subnormals need a wider exponent field first.
    let wide = Format { frac_bits: 23, exp_bits: 10 };
    let pos = Decimal { neg: false, ..d.clone() };
    let r = encode(&pos, wide)?;
    if r.exp > 127 {
        return Err(FpError::TooLarge);
    }
    if r.exp >= -126 {
        return Ok(sign | ((r.exp + 127) as u32) << 23 | r.frac as u32);
    }
    // Subnormal: value = m · 2^-149 with m < 2^23.
    let m = round_scaled(&pos, 149);
    if m >= 1 << 23 {
        return Ok(sign | 1 << 23); // rounded up to the smallest normal
    }
    if m == 0 {
        return Err(FpError::TooSmall);
    }
    Ok(sign | m as u32)
}

/// round_half_even(|d| · 2^k) for small results (k ≥ 0).
fn round_scaled(d: &Decimal, k: u32) -> u64 {
    let (n, q) = if d.exp10 >= 0 {
        let mut n = d.digits.clone();
        for _ in 0..d.exp10 {
            n.mul_add_small(10, 0);
        }
        (n.shl(k), BigUint::from_u64(1))
    } else {
        (d.digits.shl(k), BigUint::pow10((-d.exp10) as u32))
    };
    let mut rem = n;
    let mut a = 0u64;
    for i in (0..=40u32).rev() {
        let t = q.shl(i);
        if rem >= t {
            rem = rem.sub(&t);
            a |= 1 << i;
        }
    }
    match rem.shl(1).cmp(&q) {
        Ordering::Greater => a + 1,
        Ordering::Equal => a + (a & 1),
        Ordering::Less => a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn single(s: &str) -> Result<u32, FpError> {
        let (neg, t) = match s.strip_prefix('-') {
            Some(t) => (true, t),
            None => (false, s),
        };
        let mut d = Decimal::parse(t).unwrap();
        d.neg = neg;
        encode(&d, SINGLE).map(single_word)
    }

    #[test]
    fn reference_examples() {
        // reference c4x-cpu.md §3.4
        for (s, w) in [
            ("0.0", 0x8000_0000u32),
            ("1.0", 0x0000_0000),
            ("-1.0", 0xFF80_0000),
            ("0.5", 0xFF00_0000),
            ("-0.5", 0xFE80_0000),
            ("2.0", 0x0100_0000),
            ("-2.0", 0x0080_0000),
            ("1.5", 0x0040_0000),
            ("-1.5", 0x00C0_0000),
            ("0.75", 0xFF40_0000),
            ("3.0", 0x0140_0000),
            ("-3.0", 0x01C0_0000),
            ("6.0", 0x0240_0000),
            ("10.0", 0x0320_0000),
            ("0.1", 0xFC4C_CCCD),
            ("-0.1", 0xFCB3_3333),
            ("15.0", 0x0370_0000),
            ("175.295", 0x072F_4B85),
        ] {
            assert_eq!(single(s), Ok(w), "{s}");
        }
    }

    #[test]
    fn short_examples() {
        for (s, w) in [("1.0", 0x0000u16), ("-1.0", 0xF800), ("0.5", 0xF000), ("2.0", 0x1000), ("-4.0", 0x1800), ("6.0", 0x2400), ("-0.75", 0xFC00), ("0", 0x8000), ("-256", 0x7800), ("255.9375", 0x77FF)] {
            let (neg, t) = match s.strip_prefix('-') {
                Some(t) => (true, t),
                None => (false, s),
            };
            let mut d = Decimal::parse(t).unwrap();
            d.neg = neg;
            assert_eq!(encode(&d, SHORT).map(short_word), Ok(w), "{s}");
        }
        assert_eq!(encode(&Decimal::parse("256.0").unwrap(), SHORT), Err(FpError::TooLarge));
        assert_eq!(encode(&Decimal::parse("1e-3").unwrap(), SHORT), Err(FpError::TooSmall));
    }
}
