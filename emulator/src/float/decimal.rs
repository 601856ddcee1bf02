//! Exact conversions between decimal text / `f64` and the three C4x formats, and exact
//! decimal printing of C4x values.
//!
//! Rounding is to nearest, ties to even (the truth column of the binutils golden data,
//! `nearest_float_hex`/`nearest_short_hex`; gas's own encoder has rounding bugs — golden
//! README, "How gas rounds"). "Even" is the parity of the two's-complement mantissa
//! integer. The rounding is done with an unbounded exponent first; the value is *not
//! representable* (`None`) when the rounded exponent falls outside the format's range
//! (−7…7 for short, −127…127 for single/extended; −8 / −128 are the zero encodings). So:
//! values that round to magnitude ≥ 2^128 (single) or ≥ 256 (short) are rejected, as are
//! values whose rounded magnitude is below 2^−127 (2^−7), and −2^−127 itself (it would need
//! exponent −128: golden row `-5.877471754e-39` → `-`); 0 and −0 give the zero word.
//!
//! Decimal text is converted **exactly** with a small big-integer type: some golden rows have
//! more digits than an `f64` holds and round differently through an `f64` (e.g.
//! `1.00000005960464477539062501` is just above the single-precision tie `1 + 2^−24` and
//! must give `00000001`; via `f64` it becomes the tie itself and would give `00000000`).

use super::F40;
use std::cmp::Ordering;
use std::fmt;

/// Minimal unsigned big integer: little-endian `u32` limbs, no zero limbs at the top.
/// Only what exact decimal ↔ binary conversion needs; not on any hot path.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Big(Vec<u32>);

impl Big {
    fn from_u64(v: u64) -> Big {
        let mut b = Big(vec![v as u32, (v >> 32) as u32]);
        b.trim();
        b
    }
    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }
    fn is_zero(&self) -> bool {
        self.0.is_empty()
    }
    /// Number of significant bits (0 for zero).
    fn bits(&self) -> i64 {
        match self.0.last() {
            None => 0,
            Some(&top) => (self.0.len() as i64 - 1) * 32 + (32 - top.leading_zeros()) as i64,
        }
    }
    /// self = self·m + a
    fn mul_add_small(&mut self, m: u32, a: u32) {
        let mut carry = a as u64;
        for limb in &mut self.0 {
            let v = *limb as u64 * m as u64 + carry;
            *limb = v as u32;
            carry = v >> 32;
        }
        if carry != 0 {
            self.0.push(carry as u32);
        }
    }
    /// self = self·base^n
    fn mul_pow(&mut self, base: u32, mut n: u64) {
        // multiply by the largest power of `base` that fits a u32, chunk by chunk
        let mut chunk = 1u32;
        let mut k = 0;
        while let Some(c) = chunk.checked_mul(base) {
            chunk = c;
            k += 1;
        }
        while n >= k {
            self.mul_add_small(chunk, 0);
            n -= k;
        }
        for _ in 0..n {
            self.mul_add_small(base, 0);
        }
    }
    fn shl(&self, n: i64) -> Big {
        debug_assert!(n >= 0);
        if self.is_zero() {
            return Big(Vec::new());
        }
        let (limbs, bits) = ((n / 32) as usize, (n % 32) as u32);
        let mut v = vec![0u32; limbs];
        if bits == 0 {
            v.extend_from_slice(&self.0);
        } else {
            let mut carry = 0u32;
            for &l in &self.0 {
                v.push((l << bits) | carry);
                carry = l >> (32 - bits);
            }
            if carry != 0 {
                v.push(carry);
            }
        }
        Big(v)
    }
    fn cmp_big(&self, o: &Big) -> Ordering {
        self.0.len().cmp(&o.0.len()).then_with(|| self.0.iter().rev().cmp(o.0.iter().rev()))
    }
    /// self −= o, requires self ≥ o.
    fn sub_assign(&mut self, o: &Big) {
        let mut borrow = 0u64;
        for i in 0..self.0.len() {
            let sub = *o.0.get(i).unwrap_or(&0) as u64 + borrow;
            let cur = self.0[i] as u64;
            if cur >= sub {
                self.0[i] = (cur - sub) as u32;
                borrow = 0;
            } else {
                self.0[i] = (cur + (1 << 32) - sub) as u32;
                borrow = 1;
            }
        }
        self.trim();
    }
    /// self = self / d, returns the remainder.
    fn divmod_small(&mut self, d: u32) -> u32 {
        let mut rem = 0u64;
        for limb in self.0.iter_mut().rev() {
            let cur = (rem << 32) | *limb as u64;
            *limb = (cur / d as u64) as u32;
            rem = cur % d as u64;
        }
        self.trim();
        rem as u32
    }
    fn to_decimal(&self) -> String {
        if self.is_zero() {
            return "0".into();
        }
        let mut n = self.clone();
        let mut chunks = Vec::new();
        while !n.is_zero() {
            chunks.push(n.divmod_small(1_000_000_000));
        }
        let mut s = chunks.pop().map(|c| c.to_string()).unwrap_or_default();
        for c in chunks.iter().rev() {
            s.push_str(&format!("{c:09}"));
        }
        s
    }
}

/// Compare p·2^k with q.
fn cmp_scaled(p: &Big, q: &Big, k: i64) -> Ordering {
    if k >= 0 {
        p.shl(k).cmp_big(q)
    } else {
        p.cmp_big(&q.shl(-k))
    }
}

/// The three C4x float formats (reference §3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// 16-bit immediate: 4-bit exponent, sign, 11-bit fraction.
    Short,
    /// 32-bit memory word: 8-bit exponent, sign, 23-bit fraction.
    Single,
    /// 40-bit register: 8-bit exponent, sign, 31-bit fraction.
    Extended,
}

impl Format {
    /// Fraction bits.
    pub const fn fraction_bits(self) -> u32 {
        match self {
            Format::Short => 11,
            Format::Single => 23,
            Format::Extended => 31,
        }
    }
    /// Largest exponent; the smallest non-zero one is its negation (−max−1 is zero).
    pub const fn max_exp(self) -> i64 {
        match self {
            Format::Short => 7,
            Format::Single | Format::Extended => 127,
        }
    }
}

/// Round ±p/q (p, q > 0) to a normalized two's-complement mantissa of `frac` fraction bits,
/// to nearest, ties to even, with an unbounded exponent. Returns `(e, s)`: the value is
/// `s · 2^(e − frac)` with `s ∈ [2^frac, 2^(frac+1))` or `[−2^(frac+1), −2^frac)`.
fn round_ratio(neg: bool, p: &Big, q: &Big, frac: u32) -> (i64, i64) {
    // fl = floor(log2(p/q)): the bit-length difference or one less.
    let mut fl = p.bits() - q.bits();
    if cmp_scaled(p, q, -fl) == Ordering::Less {
        fl -= 1;
    }
    // A negative mantissa covers −2^(e+1) … just above −2^e, so a negative exact power of
    // two 2^fl has exponent fl − 1 (−1.0·2^k is −2·2^(k−1)).
    let e = if neg && cmp_scaled(p, q, -fl) == Ordering::Equal { fl - 1 } else { fl };
    // t = |value| · 2^(frac − e) ∈ [2^frac, 2^(frac+1)] (the top only when negative).
    let sh = frac as i64 - e;
    let (mut num, den) = if sh >= 0 { (p.shl(sh), q.clone()) } else { (p.clone(), q.shl(-sh)) };
    let mut t: i64 = 0;
    for i in (0..=frac as i64 + 1).rev() {
        let d = den.shl(i);
        if num.cmp_big(&d) != Ordering::Less {
            num.sub_assign(&d);
            t |= 1 << i;
        }
    }
    // num is now the remainder: round half to even. The parity of −t is the parity of t,
    // so rounding the magnitude to even rounds the signed mantissa to even.
    match num.shl(1).cmp_big(&den) {
        Ordering::Greater => t += 1,
        Ordering::Equal if t & 1 == 1 => t += 1,
        _ => {}
    }
    if !neg {
        if t == 1 << (frac + 1) {
            (e + 1, 1 << frac)
        } else {
            (e, t)
        }
    } else if t == 1 << frac {
        // rounded to −1.0·2^e: renormalise to −2·2^(e−1)
        (e - 1, -(1 << (frac + 1)))
    } else {
        (e, -t)
    }
}

/// An exact rational `±p/q` (q > 0), or zero when p = 0.
struct Ratio {
    neg: bool,
    p: Big,
    q: Big,
}

/// The value encoded in a format: the exponent and signed mantissa, or zero.
enum Enc {
    Zero,
    Val(i64, i64),
}

impl Ratio {
    fn from_f64(x: f64) -> Option<Ratio> {
        if !x.is_finite() {
            return None;
        }
        let bits = x.to_bits();
        let neg = bits >> 63 != 0;
        let be = ((bits >> 52) & 0x7FF) as i64;
        let frac = bits & ((1 << 52) - 1);
        let (m, e2) = if be == 0 { (frac, -1074) } else { (frac | 1 << 52, be - 1075) };
        let p = Big::from_u64(m);
        Some(if e2 >= 0 {
            Ratio { neg, p: p.shl(e2), q: Big::from_u64(1) }
        } else {
            Ratio { neg, p, q: Big::from_u64(1).shl(-e2) }
        })
    }

    fn encode(&self, fmt: Format) -> Option<Enc> {
        if self.p.is_zero() {
            return Some(Enc::Zero);
        }
        let (e, s) = round_ratio(self.neg, &self.p, &self.q, fmt.fraction_bits());
        (e.abs() <= fmt.max_exp()).then_some(Enc::Val(e, s))
    }
}

fn short_word(enc: Enc) -> u16 {
    match enc {
        Enc::Zero => 0x8000,
        Enc::Val(e, s) => ((((e as u16) & 0xF) << 12) | ((s as u16) & 0xFFF)) ^ 0x800,
    }
}
fn single_word(enc: Enc) -> u32 {
    match enc {
        Enc::Zero => 0x8000_0000,
        Enc::Val(e, s) => (((e as u8 as u32) << 24) | ((s as u32) & 0xFF_FFFF)) ^ 0x80_0000,
    }
}
fn extended_value(enc: Enc) -> F40 {
    match enc {
        Enc::Zero => F40::ZERO,
        Enc::Val(e, s) => F40 { exp: e as i8, man: (s as u32) ^ 0x8000_0000 },
    }
}

/// Nearest C4x single word (ties to even); `None` for NaN, ±Inf and values outside the
/// single range (module doc). Exact: the `f64` is converted as the binary number it is.
pub fn single_from_f64(x: f64) -> Option<u32> {
    Ratio::from_f64(x)?.encode(Format::Single).map(single_word)
}

/// Nearest C4x short float (ties to even); `None` when not representable.
pub fn short_from_f64(x: f64) -> Option<u16> {
    Ratio::from_f64(x)?.encode(Format::Short).map(short_word)
}

/// Nearest C4x extended value (ties to even); `None` when not representable.
pub fn extended_from_f64(x: f64) -> Option<F40> {
    Ratio::from_f64(x)?.encode(Format::Extended).map(extended_value)
}

/// Why a decimal text was rejected.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DecimalError {
    /// Empty input.
    Empty,
    /// Not of the form `[+-]digits[.digits][e[+-]digits]`; carries the offending text.
    Syntax(String),
    /// Longer than [`Decimal::MAX_LEN`] characters.
    TooLong,
}

impl fmt::Display for DecimalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DecimalError::Empty => write!(f, "empty number"),
            DecimalError::Syntax(s) => write!(
                f,
                "'{s}' is not a decimal number (expected [+-]digits[.digits][e[+-]digits])"
            ),
            DecimalError::TooLong => {
                write!(f, "number longer than {} characters", Decimal::MAX_LEN)
            }
        }
    }
}

impl std::error::Error for DecimalError {}

/// An exact decimal number `±digits · 10^exp10`, parsed from text without any rounding.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Decimal {
    neg: bool,
    digits: Big,
    /// number of significant digits in `digits` (0 for zero)
    ndigits: i64,
    exp10: i64,
}

impl Decimal {
    /// Longest text accepted (keeps big-integer work bounded for hostile input).
    pub const MAX_LEN: usize = 10_000;

    /// Parse `[+-]digits[.digits][(e|E)[+-]digits]` (at least one mantissa digit; a bare
    /// `.5` or `5.` is fine). Surrounding whitespace is ignored. One scan over the text: the
    /// sign, `mantissa`, then `exponent`.
    pub fn parse(text: &str) -> Result<Decimal, DecimalError> {
        let t = text.trim();
        if t.is_empty() {
            return Err(DecimalError::Empty);
        }
        if t.len() > Self::MAX_LEN {
            return Err(DecimalError::TooLong);
        }
        let bad = || DecimalError::Syntax(t.to_string());
        let b = t.as_bytes();
        let mut i = 0;
        let neg = match b[0] {
            b'-' => {
                i = 1;
                true
            }
            b'+' => {
                i = 1;
                false
            }
            _ => false,
        };
        let (digits, ndigits, nmant, frac_len) = Self::mantissa(b, &mut i);
        if nmant == 0 {
            return Err(bad());
        }
        let mut exp10: i64 = 0;
        if i < b.len() {
            exp10 = Self::exponent(b, i).ok_or_else(bad)?;
        }
        Ok(Decimal { neg, digits, ndigits, exp10: exp10 - frac_len })
    }

    /// The mantissa's digits from `b[*i]` on, up to the first byte that is neither a digit
    /// nor the first `.`: its significant digits as an integer, how many there are, how
    /// many digits in all and how many after the point; `*i` left at that byte.
    fn mantissa(b: &[u8], i: &mut usize) -> (Big, i64, i32, i64) {
        let mut digits = Big(Vec::new());
        let (mut ndigits, mut nmant, mut frac_len) = (0i64, 0, 0i64);
        let mut seen_point = false;
        // accumulate 9 digits at a time
        let (mut chunk, mut chunk_len) = (0u32, 0u32);
        while *i < b.len() {
            match b[*i] {
                c @ b'0'..=b'9' => {
                    nmant += 1;
                    if seen_point {
                        frac_len += 1;
                    }
                    if ndigits > 0 || c != b'0' {
                        ndigits += 1;
                        chunk = chunk * 10 + (c - b'0') as u32;
                        chunk_len += 1;
                        if chunk_len == 9 {
                            digits.mul_add_small(1_000_000_000, chunk);
                            (chunk, chunk_len) = (0, 0);
                        }
                    }
                }
                b'.' if !seen_point => seen_point = true,
                _ => break,
            }
            *i += 1;
        }
        if chunk_len > 0 {
            digits.mul_add_small(10u32.pow(chunk_len), chunk);
        }
        (digits, ndigits, nmant, frac_len)
    }

    /// The exponent `(e|E)[+-]digits` that must make up all of `b[i..]` (saturated far
    /// outside every format); `None` when it does not.
    fn exponent(b: &[u8], mut i: usize) -> Option<i64> {
        let mut exp10: i64 = 0;
        if b[i] != b'e' && b[i] != b'E' {
            return None;
        }
        i += 1;
        let eneg = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        while i < b.len() && b[i].is_ascii_digit() {
            // saturate: anything this large is far outside every format anyway
            exp10 = (exp10 * 10 + (b[i] - b'0') as i64).min(1_000_000_000_000);
            i += 1;
        }
        if i == start || i != b.len() {
            return None;
        }
        if eneg {
            exp10 = -exp10;
        }
        Some(exp10)
    }

    /// True for any spelling of zero (`0`, `-0.0`, `0e99` …).
    pub fn is_zero(&self) -> bool {
        self.digits.is_zero()
    }

    /// The exact value as a ratio, or `None` when it is certainly far outside every format
    /// (|x| ≥ 10^39 or |x| < 10^−40, bounds that keep the big integers small).
    fn ratio(&self) -> Option<Ratio> {
        if self.is_zero() {
            return Some(Ratio { neg: false, p: Big(Vec::new()), q: Big::from_u64(1) });
        }
        // 10^(exp10 + ndigits − 1) ≤ |x| < 10^(exp10 + ndigits)
        if self.exp10 + self.ndigits - 1 > 39 || self.exp10 + self.ndigits < -40 {
            return None;
        }
        let mut p = self.digits.clone();
        let mut q = Big::from_u64(1);
        if self.exp10 >= 0 {
            p.mul_pow(10, self.exp10 as u64);
        } else {
            q.mul_pow(10, (-self.exp10) as u64);
        }
        Some(Ratio { neg: self.neg, p, q })
    }

    fn encode(&self, fmt: Format) -> Option<Enc> {
        self.ratio()?.encode(fmt)
    }

    /// Nearest short float (ties to even), `None` when not representable.
    pub fn to_short(&self) -> Option<u16> {
        self.encode(Format::Short).map(short_word)
    }
    /// Nearest single word (ties to even), `None` when not representable.
    pub fn to_single(&self) -> Option<u32> {
        self.encode(Format::Single).map(single_word)
    }
    /// Nearest extended value (ties to even), `None` when not representable.
    pub fn to_extended(&self) -> Option<F40> {
        self.encode(Format::Extended).map(extended_value)
    }
}

impl std::str::FromStr for Decimal {
    type Err = DecimalError;
    fn from_str(s: &str) -> Result<Decimal, DecimalError> {
        Decimal::parse(s)
    }
}

/// The exact decimal expansion of `s · 2^k`: `-`, integer digits, and a fraction only when
/// the value is not an integer (no exponent notation, no trailing zeros: every binary
/// fraction has a finite decimal expansion). Zero is `0`. (`k` is an `i16` so that any
/// argument stays cheap: at most ~10^4 digits.)
pub fn exact_decimal(s: i64, k: i16) -> String {
    if s == 0 {
        return "0".into();
    }
    let (mut m, mut k) = (s.unsigned_abs(), k as i32);
    while m & 1 == 0 && k < 0 {
        m >>= 1;
        k += 1;
    }
    let body = if k >= 0 {
        Big::from_u64(m).shl(k as i64).to_decimal()
    } else {
        // m / 2^n = m·5^n / 10^n, and m is odd so the last digit is 5: no trailing zeros.
        let n = k.unsigned_abs() as usize;
        let mut b = Big::from_u64(m);
        b.mul_pow(5, n as u64);
        let d = b.to_decimal();
        if d.len() <= n {
            format!("0.{}{}", "0".repeat(n - d.len()), d)
        } else {
            format!("{}.{}", &d[..d.len() - n], &d[d.len() - n..])
        }
    };
    if s < 0 {
        format!("-{body}")
    } else {
        body
    }
}

impl F40 {
    /// The exact decimal value (see [`exact_decimal`]); zero is `0`.
    pub fn to_decimal(self) -> String {
        if self.is_zero() {
            "0".into()
        } else {
            exact_decimal(self.sig(), self.exp as i16 - 31)
        }
    }
}

/// Exact decimal value of a single word.
pub fn single_to_decimal(w: u32) -> String {
    F40::from_single(w).to_decimal()
}

/// Exact decimal value of a short float.
pub fn short_to_decimal(h: u16) -> String {
    F40::from_short(h).to_decimal()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn d(s: &str) -> Decimal {
        Decimal::parse(s).unwrap()
    }

    #[test]
    fn big_basics() {
        let mut b = Big::from_u64(1);
        b.mul_pow(10, 30);
        assert_eq!(b.to_decimal(), format!("1{}", "0".repeat(30)));
        assert_eq!(b.bits(), 100); // 10^30 ≈ 2^99.66
        let mut c = b.clone();
        c.sub_assign(&Big::from_u64(1));
        assert_eq!(c.to_decimal(), "9".repeat(30));
        assert_eq!(Big::from_u64(3).shl(64).to_decimal(), "55340232221128654848");
    }

    #[test]
    fn parse_forms() {
        assert!(d("0").is_zero());
        assert!(d("-0.0").is_zero());
        assert!(d("0e999999999999999999999").is_zero());
        assert_eq!(d("1.5"), d("15e-1"));
        assert_eq!(d(".5").to_single(), Some(0xFF00_0000));
        assert_eq!(d("5.").to_single(), Some(0x0220_0000));
        assert_eq!(d("+2").to_single(), Some(0x0100_0000));
        assert_eq!(d(" 3 ").to_single(), Some(0x0140_0000));
        for bad in ["", "-", ".", "e5", "1e", "1e+", "1.2.3", "1x", "--1", "inf", "nan", "0x10", "1e5e"] {
            assert!(Decimal::parse(bad).is_err(), "{bad:?}");
        }
        assert_eq!(Decimal::parse(&"1".repeat(20_000)), Err(DecimalError::TooLong));
        // huge and tiny exponents are rejected quickly, not computed
        assert_eq!(d("1e999999999999999999").to_single(), None);
        assert_eq!(d("1e-999999999999999999").to_single(), None);
    }

    #[test]
    fn nearest_single() {
        // reference §3.4 and golden rows
        assert_eq!(d("0.1").to_single(), Some(0xFC4C_CCCD));
        assert_eq!(d("-0.1").to_single(), Some(0xFCB3_3333));
        assert_eq!(d("-1").to_single(), Some(0xFF80_0000));
        assert_eq!(d("255.875").to_single(), Some(0x077F_E000));
        // ties to even: 1 + 2^−24 → 1.0; 1 + 3·2^−24 → 1 + 2^−22 (f = 2).
        assert_eq!(d("1.000000059604644775390625").to_single(), Some(0x0000_0000));
        assert_eq!(d("1.000000178813934326171875").to_single(), Some(0x0000_0002));
        // just above the tie needs the exact digits (module doc).
        assert_eq!(d("1.00000005960464477539062501").to_single(), Some(0x0000_0001));
        // via f64 the extra digits are lost: the literal is the tie itself
        #[allow(clippy::excessive_precision)]
        let via_f64 = 1.000_000_059_604_644_775_390_625_01;
        assert_eq!(single_from_f64(via_f64), Some(0));
        // negative ties: −1 − 2^−24 → −1.0 (even f = 0 after renormalising); −1 − 3·2^−24.
        assert_eq!(d("-1.000000059604644775390625").to_single(), Some(0xFF80_0000));
        assert_eq!(d("-1.000000178813934326171875").to_single(), Some(0x00FF_FFFE));
        // range edges
        assert_eq!(d("-3.40282366920938463e38").to_single(), Some(0x7F80_0000));
        assert_eq!(d("3.4028236e38").to_single(), None);
        assert_eq!(d("-5.877471754e-39").to_single(), None);
        assert_eq!(d("1e-39").to_single(), None);
        assert_eq!(d("1.17549435e-38").to_single(), Some(0x8200_0000));
    }

    #[test]
    fn nearest_short_and_extended() {
        assert_eq!(d("1").to_short(), Some(0x0000));
        assert_eq!(d("-1").to_short(), Some(0xF800));
        assert_eq!(d("0").to_short(), Some(0x8000));
        assert_eq!(d("1.000244140625").to_short(), Some(0x0000)); // tie → even
        assert_eq!(d("1.000732421875").to_short(), Some(0x0002)); // tie → even (up)
        assert_eq!(d("1.9999999").to_short(), Some(0x1000));
        assert_eq!(d("-0.0078125").to_short(), None); // −2^−7 needs e = −8
        assert_eq!(d("256").to_short(), None);
        assert_eq!(d("-256").to_short(), Some(0x7800));
        assert_eq!(d("255.9375").to_short(), Some(0x77FF));
        assert_eq!(d("255.97").to_short(), None); // rounds up to 256
        assert_eq!(d("1").to_extended(), Some(F40::ONE));
        assert_eq!(d("-1").to_extended(), Some(F40 { exp: -1, man: 0x8000_0000 }));
        assert_eq!(d("0.1").to_extended(), Some(F40 { exp: -4, man: 0x4CCC_CCCD }));
        assert_eq!(extended_from_f64(f64::NAN), None);
        assert_eq!(extended_from_f64(-0.0), Some(F40::ZERO));
        assert_eq!(short_from_f64(f64::INFINITY), None);
        assert_eq!(single_from_f64(f64::MIN_POSITIVE / 4.0), None);
    }

    #[test]
    fn exact_decimals() {
        assert_eq!(exact_decimal(0, 5), "0");
        assert_eq!(exact_decimal(3, -1), "1.5");
        assert_eq!(exact_decimal(-1, -3), "-0.125");
        assert_eq!(exact_decimal(1, 4), "16");
        assert_eq!(single_to_decimal(0xFC4C_CCCD), "0.100000001490116119384765625");
        assert_eq!(single_to_decimal(0x8000_0000), "0");
        assert_eq!(single_to_decimal(0xFF80_0000), "-1");
        assert_eq!(single_to_decimal(0x7F80_0000), "-340282366920938463463374607431768211456");
        assert_eq!(short_to_decimal(0x77FF), "255.9375");
        // TI RND example result 07 33C16F00 = 11780463/65536
        assert_eq!(F40 { exp: 7, man: 0x33C1_6F00 }.to_decimal(), "179.7555999755859375");
    }
}
