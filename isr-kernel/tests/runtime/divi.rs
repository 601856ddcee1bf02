//! rts40 `DIV_I40`, `DIV_U40`, `MOD_I40`, `MOD_U40` (int R0 op R1 → R0) on the emulator,
//! against Rust's integer semantics: C truncation, remainder with the dividend's sign,
//! two's-complement wrap for INT_MIN / -1, and the documented division-by-zero results
//! (the RISC-V rule: x/0 = all ones (unsigned) / -1 (signed), x%0 = x).

use crate::runtime_common;
use runtime_common::*;

use proptest::prelude::*;
use std::sync::OnceLock;

#[derive(Clone, Copy, Debug)]
enum Op {
    DivI,
    DivU,
    ModI,
    ModU,
}

impl Op {
    const ALL: [Op; 4] = [Op::DivI, Op::DivU, Op::ModI, Op::ModU];
    fn name(self) -> &'static str {
        match self {
            Op::DivI => "DIV_I40",
            Op::DivU => "DIV_U40",
            Op::ModI => "MOD_I40",
            Op::ModU => "MOD_U40",
        }
    }
    fn batch(self) -> &'static Batch {
        static B: [OnceLock<Batch>; 4] = [OnceLock::new(), OnceLock::new(), OnceLock::new(), OnceLock::new()];
        B[self as usize].get_or_init(|| Batch::new(self.name(), Call::RegInt2))
    }
    /// Rust's reference result.
    fn reference(self, n: u32, d: u32) -> u32 {
        let (ni, di) = (n as i32, d as i32);
        match self {
            Op::DivI => match ni.checked_div(di) {
                Some(q) => q as u32,
                None if di == 0 => u32::MAX, // documented: -1
                None => ni.wrapping_div(di) as u32,
            },
            Op::DivU => n.checked_div(d).unwrap_or(u32::MAX),
            Op::ModI => match ni.checked_rem(di) {
                Some(r) => r as u32,
                None if di == 0 => n,
                None => ni.wrapping_rem(di) as u32,
            },
            Op::ModU => n.checked_rem(d).unwrap_or(n),
        }
    }
}

fn run(op: Op, pairs: &[(u32, u32)]) -> Vec<u32> {
    let inputs: Vec<Vec<u32>> = pairs.iter().map(|&(n, d)| vec![n, d]).collect();
    op.batch().run(&inputs).into_iter().map(|r| r[0]).collect()
}

fn check_all(op: Op, pairs: &[(u32, u32)]) -> Result<(), String> {
    for (&(n, d), got) in pairs.iter().zip(run(op, pairs)) {
        let want = op.reference(n, d);
        if got != want {
            return Err(format!(
                "{}({:#010x}, {:#010x}) = {:#010x}, expected {:#010x} ({} op {})",
                op.name(),
                n,
                d,
                got,
                want,
                n as i32,
                d as i32
            ));
        }
    }
    Ok(())
}

fn edge_values() -> Vec<u32> {
    let mut v = vec![
        0,
        1,
        2,
        3,
        7,
        10,
        0x7FFF_FFFF,
        0x8000_0000,
        0x8000_0001,
        0xFFFF_FFFF,
        0xFFFF_FFFE,
        0xFFFF_FFF9,
        0x4000_0000,
        0xC000_0000,
        0x0001_0000,
        0xFFFF,
        12345,
        (-12345i32) as u32,
    ];
    for k in 0..32 {
        v.push(1 << k);
        v.push((1u32 << k).wrapping_sub(1));
        v.push((1u32 << k).wrapping_add(1));
    }
    v
}

#[test]
fn edge_pairs() {
    let e = edge_values();
    let pairs: Vec<(u32, u32)> = e.iter().flat_map(|&n| e.iter().map(move |&d| (n, d))).collect();
    for op in Op::ALL {
        check_all(op, &pairs).unwrap();
    }
}

#[test]
fn named_cases() {
    let min = i32::MIN as u32;
    let m1 = -1i32 as u32;
    assert_eq!(run(Op::DivI, &[(min, m1)]), vec![min], "INT_MIN / -1 wraps");
    assert_eq!(run(Op::ModI, &[(min, m1)]), vec![0], "INT_MIN % -1");
    assert_eq!(run(Op::DivI, &[(-7i32 as u32, 2)]), vec![-3i32 as u32], "truncation toward zero");
    assert_eq!(run(Op::ModI, &[(-7i32 as u32, 2)]), vec![-1i32 as u32], "dividend's sign");
    assert_eq!(run(Op::ModI, &[(7, -2i32 as u32)]), vec![1]);
    assert_eq!(run(Op::DivU, &[(0xFFFF_FFFF, 0x8000_0000)]), vec![1]);
    assert_eq!(run(Op::ModU, &[(0xFFFF_FFFF, 0x8000_0000)]), vec![0x7FFF_FFFF]);
    // division by zero (documented)
    assert_eq!(run(Op::DivU, &[(5, 0), (0, 0)]), vec![u32::MAX, u32::MAX]);
    assert_eq!(run(Op::DivI, &[(5, 0), (-5i32 as u32, 0), (0, 0)]), vec![m1, m1, m1]);
    assert_eq!(run(Op::ModU, &[(5, 0)]), vec![5]);
    assert_eq!(run(Op::ModI, &[(-5i32 as u32, 0)]), vec![-5i32 as u32]);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, failure_persistence: None, ..ProptestConfig::default() })]

    /// Uniform 32-bit operands.
    #[test]
    fn random_operands(pairs in proptest::collection::vec((any::<u32>(), any::<u32>()), 500)) {
        for op in Op::ALL {
            if let Err(m) = check_all(op, &pairs) { prop_assert!(false, "{}", m); }
        }
    }

    /// Operands of random magnitude (small divisors and quotients of every size).
    #[test]
    fn random_magnitudes(pairs in proptest::collection::vec(
        (any::<u32>(), 0u32..32, any::<u32>(), 0u32..32), 500)) {
        let pairs: Vec<(u32, u32)> = pairs.iter().map(|&(n, sn, d, sd)| (n >> sn, d >> sd)).collect();
        for op in Op::ALL {
            if let Err(m) = check_all(op, &pairs) { prop_assert!(false, "{}", m); }
        }
    }
}
