//! Differential tests of the float unit's fast paths against the implementation they
//! replaced.
//!
//! `old` below is the float arithmetic as it was at commit `aea970f` (before the speed
//! work on `pack`, `addf`, `subf`, `mpyf`): `pack`, `pass`, `sig` and every public
//! function built on them, copied verbatim apart from `F40` methods becoming free
//! functions (`sig`, `pass`). It is the oracle: the current functions must give the
//! same value word **and** the same flags on every input, including zeros with stray
//! mantissa bits, the exponent extremes −128/−127/127 and the special mantissas.
//!
//! Three kinds of input: an exhaustive cross product of edge exponents × edge mantissas
//! (all pairs), millions of pseudo-random pairs from a fixed-seed generator biased toward
//! the edges, close exponents and cancellation, and a proptest over the same shapes
//! (shrinking gives a minimal counterexample if anything ever differs).

use c40_emulator::float::{
    absf, addf, cmpf, float_int, mpyf, negf, norm, rcpf, rnd, rsqrf, subf, FResult, F40,
};
use proptest::prelude::*;

/// The old implementation (oracle). Keep this module byte-for-byte in its semantics.
mod old {
    use c40_emulator::float::{FResult, Flags, F40, FLAG_N, FLAG_UF, FLAG_V, FLAG_Z};

    const ZERO_RESULT: FResult = FResult { value: F40::ZERO, flags: FLAG_Z };

    #[inline]
    pub fn sig(x: F40) -> i64 {
        ((x.man as i32) as i64) ^ (1 << 31)
    }

    pub fn pack(s: i64, e: i32) -> FResult {
        if s == 0 {
            return ZERO_RESULT;
        }
        let shift = (s ^ (s >> 63)).leading_zeros() as i32 - 32;
        let m = if shift >= 0 { s << shift } else { s >> -shift };
        let e = e - shift;
        if e > 127 {
            return if s < 0 {
                FResult { value: F40::MOST_NEGATIVE, flags: FLAG_V | FLAG_N }
            } else {
                FResult { value: F40::MOST_POSITIVE, flags: FLAG_V }
            };
        }
        if e < -127 {
            return FResult { value: F40::ZERO, flags: FLAG_UF | FLAG_Z };
        }
        FResult {
            value: F40 { exp: e as i8, man: (m as u32) ^ 0x8000_0000 },
            flags: if s < 0 { FLAG_N } else { 0 },
        }
    }

    pub fn pass(x: F40) -> FResult {
        if x.is_zero() {
            ZERO_RESULT
        } else {
            FResult { value: x, flags: if x.sign() { FLAG_N } else { 0 } }
        }
    }

    pub fn addf(a: F40, b: F40) -> FResult {
        if a.is_zero() {
            return pass(b);
        }
        if b.is_zero() {
            return pass(a);
        }
        let (ea, eb) = (a.exp as i32, b.exp as i32);
        let d = ea - eb;
        if d >= 0 {
            pack(sig(a) + (sig(b) >> d.min(63)), ea)
        } else {
            pack((sig(a) >> (-d).min(63)) + sig(b), eb)
        }
    }

    pub fn subf(a: F40, b: F40) -> FResult {
        if b.is_zero() {
            return pass(a);
        }
        if a.is_zero() {
            return negf(b);
        }
        let (ea, eb) = (a.exp as i32, b.exp as i32);
        let d = ea - eb;
        if d >= 0 {
            pack(sig(a) - (sig(b) >> d.min(63)), ea)
        } else {
            pack((sig(a) >> (-d).min(63)) - sig(b), eb)
        }
    }

    pub fn cmpf(a: F40, b: F40) -> Flags {
        subf(a, b).flags
    }

    pub fn mpyf(a: F40, b: F40) -> FResult {
        if a.is_zero() || b.is_zero() {
            return ZERO_RESULT;
        }
        let p = (sig(a) >> 8) * (sig(b) >> 8);
        pack(p, a.exp as i32 + b.exp as i32 - 15)
    }

    pub fn negf(a: F40) -> FResult {
        if a.is_zero() {
            return ZERO_RESULT;
        }
        pack(-sig(a), a.exp as i32)
    }

    pub fn absf(a: F40) -> FResult {
        if a.is_zero() {
            return ZERO_RESULT;
        }
        if !a.sign() {
            return FResult { value: a, flags: 0 };
        }
        pack(-sig(a), a.exp as i32)
    }

    pub fn norm(a: F40) -> FResult {
        if a.is_zero() {
            return if a.man == 0 {
                ZERO_RESULT
            } else {
                FResult { value: F40::ZERO, flags: FLAG_UF }
            };
        }
        pack(a.man as i32 as i64, a.exp as i32)
    }

    pub fn rnd(a: F40) -> FResult {
        if a.is_zero() {
            return FResult { value: F40::ZERO, flags: FLAG_UF };
        }
        let r = pack((sig(a) + 0x80) & !0xFF, a.exp as i32);
        let value = if r.flags & FLAG_V != 0 { F40 { exp: 127, man: 0x7FFF_FF00 } } else { r.value };
        FResult { value, flags: r.flags & !FLAG_Z }
    }

    pub fn float_int(i: i32) -> FResult {
        pack(i as i64, 31)
    }

    const APPROX_FRACTION_BITS: u32 = 8;
    const APPROX_MASK: u32 = !((1u32 << (31 - APPROX_FRACTION_BITS)) - 1);

    fn approx(r: FResult) -> FResult {
        if r.flags & (FLAG_V | FLAG_UF) != 0 || r.value.is_zero() {
            return r;
        }
        FResult { value: F40 { exp: r.value.exp, man: r.value.man & APPROX_MASK }, flags: r.flags }
    }

    fn floor_div(n: i64, d: i64) -> i64 {
        let q = n / d;
        if n % d != 0 && d < 0 {
            q - 1
        } else {
            q
        }
    }

    pub fn rcpf(a: F40) -> FResult {
        if a.is_zero() {
            return FResult { value: F40::MOST_POSITIVE, flags: FLAG_V };
        }
        let q = floor_div(1 << 42, sig(a));
        approx(pack(q, 20 - a.exp as i32))
    }

    pub fn rsqrf(a: F40) -> FResult {
        if a.is_zero() {
            return FResult { value: F40::MOST_POSITIVE, flags: FLAG_V };
        }
        let mut m = sig(a).unsigned_abs();
        let mut k = a.exp as i32 - 31;
        if k & 1 != 0 {
            m <<= 1;
            k -= 1;
        }
        let q = ((1u64 << 54) / m).isqrt();
        approx(pack(q as i64, 4 - k / 2))
    }
}

// ---------------------------------------------------------------- comparison

#[track_caller]
fn same(op: &str, a: F40, b: F40, new: FResult, old: FResult) {
    if new != old {
        panic!(
            "{op}({:010x}, {:010x}): new {:010x} flags {:02x}, old {:010x} flags {:02x}",
            a.to_bits40(),
            b.to_bits40(),
            new.value.to_bits40(),
            new.flags,
            old.value.to_bits40(),
            old.flags
        );
    }
}

/// Every binary operation on (a, b) and every unary one on a.
fn check_pair(a: F40, b: F40) {
    same("addf", a, b, addf(a, b), old::addf(a, b));
    same("subf", a, b, subf(a, b), old::subf(a, b));
    same("mpyf", a, b, mpyf(a, b), old::mpyf(a, b));
    let (cn, co) = (cmpf(a, b), old::cmpf(a, b));
    assert_eq!(cn, co, "cmpf({:010x}, {:010x})", a.to_bits40(), b.to_bits40());
}

fn check_unary(a: F40) {
    let z = F40::ZERO;
    same("negf", a, z, negf(a), old::negf(a));
    same("absf", a, z, absf(a), old::absf(a));
    same("norm", a, z, norm(a), old::norm(a));
    same("rnd", a, z, rnd(a), old::rnd(a));
    same("rcpf", a, z, rcpf(a), old::rcpf(a));
    same("rsqrf", a, z, rsqrf(a), old::rsqrf(a));
    let i = a.man as i32;
    let (n, o) = (float_int(i), old::float_int(i));
    assert_eq!(n, o, "float_int({i:#x})");
}

// ---------------------------------------------------------------- inputs

const EDGE_EXPS: [i8; 17] = [-128, -127, -126, -125, -64, -32, -16, -2, -1, 0, 1, 2, 31, 64, 125, 126, 127];

const EDGE_MANS: [u32; 20] = [
    0x0000_0000, 0x8000_0000, 0x7FFF_FFFF, 0xFFFF_FFFF, 0x0000_0001, 0x8000_0001, 0x7FFF_FFFE,
    0xFFFF_FFFE, 0x4000_0000, 0xC000_0000, 0x3FFF_FFFF, 0xBFFF_FFFF, 0x0000_00FF, 0x0000_0100,
    0x7FFF_FF00, 0xFFFF_FF00, 0x8000_00FF, 0x8000_0100, 0x0000_0080, 0x1234_5678,
];

fn edge_values() -> Vec<F40> {
    let mut v = Vec::new();
    for &exp in &EDGE_EXPS {
        for &man in &EDGE_MANS {
            v.push(F40 { exp, man });
        }
    }
    v
}

#[test]
fn edge_cross_product() {
    let v = edge_values();
    for &a in &v {
        check_unary(a);
        for &b in &v {
            check_pair(a, b);
        }
    }
}

/// All 256 exponents × the edge mantissas, against each other on close exponents and
/// against the full edge set.
#[test]
fn every_exponent() {
    let edges = edge_values();
    for e in -128i32..=127 {
        for &man in &EDGE_MANS {
            let a = F40 { exp: e as i8, man };
            check_unary(a);
            for &b in &edges {
                check_pair(a, b);
                check_pair(b, a);
            }
        }
    }
}

/// SplitMix64: a fixed-seed generator, so a failure is reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }

    fn exp(&mut self) -> i8 {
        match self.below(8) {
            0..=2 => self.next() as i8,
            3 => EDGE_EXPS[self.below(EDGE_EXPS.len() as u64) as usize],
            4 => [-128i8, -127, 127][self.below(3) as usize],
            5 => (self.below(7) as i8) - 3,
            6 => 120 + self.below(8) as i8,
            _ => -128 + self.below(8) as i8,
        }
    }

    fn man(&mut self) -> u32 {
        let r = self.next();
        match self.below(10) {
            0..=4 => r as u32,
            5 => EDGE_MANS[self.below(EDGE_MANS.len() as u64) as usize],
            6 => [0u32, 0x8000_0000, 0x7FFF_FFFF, 0xFFFF_FFFF][(r & 3) as usize],
            // few set bits (after NORM: big left shifts), low bits only, high bits only
            7 => (r as u32) >> ((r >> 40) % 32),
            8 => ((r as u32) >> ((r >> 40) % 32)) | 0x8000_0000,
            _ => (r as u32) & 0xFFFF_FF00,
        }
    }

    fn f40(&mut self) -> F40 {
        F40 { exp: self.exp(), man: self.man() }
    }

    /// A pair shaped to reach every normalisation case: random, close exponents,
    /// near-cancellation (b ≈ −a or b ≈ a), and equal exponents.
    fn pair(&mut self) -> (F40, F40) {
        let a = self.f40();
        let b = match self.below(6) {
            0 | 1 => self.f40(),
            2 => {
                let d = self.below(81) as i32 - 40;
                F40 { exp: (a.exp as i32 + d).clamp(-128, 127) as i8, man: self.man() }
            }
            3 => {
                // b ≈ −a (addf cancels)
                let n = old::negf(a).value;
                let delta = (self.next() as u32) >> (self.below(32) as u32);
                F40 { exp: n.exp.wrapping_add(self.below(3) as i8 - 1), man: n.man ^ delta }
            }
            4 => {
                // b ≈ a (subf cancels)
                let delta = (self.next() as u32) >> (self.below(32) as u32);
                F40 { exp: a.exp.wrapping_add(self.below(3) as i8 - 1), man: a.man ^ delta }
            }
            _ => F40 { exp: a.exp, man: self.man() },
        };
        if self.below(2) == 0 {
            (a, b)
        } else {
            (b, a)
        }
    }
}

/// Millions of pairs (the count can be raised with `C40_FLOAT_DIFF_PAIRS`).
#[test]
fn random_pairs() {
    let n: u64 = std::env::var("C40_FLOAT_DIFF_PAIRS").ok().and_then(|s| s.parse().ok()).unwrap_or(4_000_000);
    let mut rng = Rng(0xC40_F10A7);
    for _ in 0..n {
        let (a, b) = rng.pair();
        check_pair(a, b);
        check_unary(a);
    }
}

/// Uniformly random 40-bit words (no bias at all).
#[test]
fn uniform_pairs() {
    let mut rng = Rng(0x5EED_0040);
    for _ in 0..2_000_000 {
        let (x, y) = (rng.next(), rng.next());
        let (a, b) = (F40::from_bits40(x), F40::from_bits40(y));
        check_pair(a, b);
        check_unary(a);
    }
}

/// MPYF sees single-precision operands in the MAC loops: memory words.
#[test]
fn single_word_pairs() {
    let mut rng = Rng(0x51_6E1E);
    for _ in 0..2_000_000 {
        let (a, b) = (F40::from_single(rng.next() as u32), F40::from_single(rng.next() as u32));
        check_pair(a, b);
    }
}

// ---------------------------------------------------------------- proptest

fn exp_s() -> impl Strategy<Value = i8> {
    prop_oneof![
        4 => any::<i8>(),
        2 => -3i8..=3,
        1 => Just(-128i8),
        1 => Just(-127i8),
        1 => Just(127i8),
        1 => 120i8..=127,
        1 => -128i8..=-120,
    ]
}

fn man_s() -> impl Strategy<Value = u32> {
    prop_oneof![
        6 => any::<u32>(),
        1 => Just(0u32),
        1 => Just(0x8000_0000u32),
        1 => Just(0x7FFF_FFFFu32),
        1 => Just(0xFFFF_FFFFu32),
        1 => (0u32..32, any::<u32>()).prop_map(|(k, x)| x >> k),
        1 => (0u32..32, any::<u32>()).prop_map(|(k, x)| (x >> k) | 0x8000_0000),
    ]
}

fn f40() -> impl Strategy<Value = F40> {
    (exp_s(), man_s()).prop_map(|(exp, man)| F40 { exp, man })
}

fn pair() -> impl Strategy<Value = (F40, F40)> {
    prop_oneof![
        (f40(), f40()),
        (f40(), -40i32..=40, man_s()).prop_map(|(a, d, m)| {
            (a, F40 { exp: (a.exp as i32 + d).clamp(-128, 127) as i8, man: m })
        }),
        (f40(), -1i8..=1, 0u32..32, any::<u32>()).prop_map(|(a, de, k, x)| {
            let n = old::negf(a).value;
            (a, F40 { exp: n.exp.wrapping_add(de), man: n.man ^ (x >> k) })
        }),
        (f40(), -1i8..=1, 0u32..32, any::<u32>()).prop_map(|(a, de, k, x)| {
            (a, F40 { exp: a.exp.wrapping_add(de), man: a.man ^ (x >> k) })
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 50_000, ..ProptestConfig::default() })]

    #[test]
    fn prop_same_as_old((a, b) in pair()) {
        check_pair(a, b);
        check_pair(b, a);
        check_unary(a);
        check_unary(b);
    }
}
