//! Integer arithmetic: one test per mnemonic, result and every flag. Expected values are
//! derived by hand (comments) from the reference `c4x-cpu.md` §7.1 and the C4x guide's
//! flag rule (§14.2, PDF p.417: flags from the infinitely precise result when the
//! operation overflows; from the written value otherwise).
use crate::common;
use c40_emulator::isa::Op;
use common::*;

/// Run `op src, R0` with R0 = `a`, ST = `st0`; return (R0, ST flag byte).
fn two_op(op: Op, a: u32, src: u32, st0: u32) -> (u32, u32) {
    let (mut cpu, mut bus) = machine();
    cpu.r[R0 as usize] = a;
    cpu.exp[R0 as usize] = 0x55;
    cpu.r[ST as usize] = st0;
    exec1(&mut cpu, &mut bus, gen(op, imm(src), R0));
    // Integer ops leave bits 39-32 alone (reference §1.3).
    assert_eq!(cpu.exp[R0 as usize], 0x55, "{op:?} touched the exponent byte");
    (cpu.reg(R0), cpu.reg(ST) & 0xFF)
}

#[test]
fn addi() {
    // 2 + 3 = 5: no carry, no overflow, positive non-zero → all of C V Z N UF clear.
    assert_eq!(two_op(Op::ADDI, 2, 3, UF | V | N | Z | C), (5, 0));
    // 0xFFFFFFFF + 1: carry out of bit 31 (C); exact −1 + 1 = 0 → Z; no signed overflow.
    assert_eq!(two_op(Op::ADDI, 0xFFFF_FFFF, 1, 0), (0, C | Z));
    // 0x7FFFFFFF + 1: exact 2^31 does not fit → V and LV; N from the exact (positive)
    // result = 0; no unsigned carry; written value wraps to 0x80000000.
    assert_eq!(two_op(Op::ADDI, 0x7FFF_FFFF, 1, 0), (0x8000_0000, V | LV));
    // Same with OVM: saturates to the most positive integer.
    assert_eq!(two_op(Op::ADDI, 0x7FFF_FFFF, 1, OVM), (0x7FFF_FFFF, V | LV | OVM));
    // 0x80000000 + 0x80000000: exact −2^32 → V, N (exact negative), C (carry out),
    // Z = 0 although the wrapped value is 0; OVM would give 0x80000000.
    assert_eq!(two_op(Op::ADDI, 0x8000_0000, 0x8000_0000, 0), (0, V | N | C | LV));
    assert_eq!(two_op(Op::ADDI, 0x8000_0000, 0x8000_0000, OVM), (0x8000_0000, V | N | C | LV | OVM));
    // LV is sticky: a later non-overflowing ADDI keeps it.
    assert_eq!(two_op(Op::ADDI, 1, 1, LV), (2, LV));
}

#[test]
fn addc() {
    // 0xFFFFFFFF + 0 + C(1) = 2^32 → 0, carry; exact −1 + 0 + 1 = 0 → Z.
    assert_eq!(two_op(Op::ADDC, 0xFFFF_FFFF, 0, C), (0, C | Z));
    // 5 + 6 + 0 = 11.
    assert_eq!(two_op(Op::ADDC, 5, 6, 0), (11, 0));
    // 0x7FFFFFFF + 0 + 1 overflows: V, LV; N = 0 (exact +2^31).
    assert_eq!(two_op(Op::ADDC, 0x7FFF_FFFF, 0, C), (0x8000_0000, V | LV));
}

#[test]
fn subi() {
    // 5 − 7 = −2: borrow (7 >u 5) → C; N.
    assert_eq!(two_op(Op::SUBI, 5, 7, 0), (0xFFFF_FFFE, C | N));
    // 7 − 7 = 0: Z only.
    assert_eq!(two_op(Op::SUBI, 7, 7, C | N), (0, Z));
    // 0x80000000 − 1: exact −2^31 − 1 → V, LV, N (exact negative; the wrapped value
    // 0x7FFFFFFF would say positive); no borrow (1 ≤u 0x80000000).
    assert_eq!(two_op(Op::SUBI, 0x8000_0000, 1, 0), (0x7FFF_FFFF, V | N | LV));
    assert_eq!(two_op(Op::SUBI, 0x8000_0000, 1, OVM), (0x8000_0000, V | N | LV | OVM));
}

#[test]
fn subb() {
    // 10 − 3 − C(1) = 6.
    assert_eq!(two_op(Op::SUBB, 10, 3, C), (6, 0));
    // 3 − 3 − 1 = −1: borrow of the full subtraction → C, N.
    assert_eq!(two_op(Op::SUBB, 3, 3, C), (0xFFFF_FFFF, C | N));
}

#[test]
fn subri() {
    // SUBRI src, dst: dst ← src − dst = 10 − 3 = 7.
    assert_eq!(two_op(Op::SUBRI, 3, 10, 0), (7, 0));
    // 3 − 10 = −7: borrow, N.
    assert_eq!(two_op(Op::SUBRI, 10, 3, 0), (0xFFFF_FFF9, C | N));
}

#[test]
fn subrb() {
    // src − dst − C = 10 − 3 − 1 = 6.
    assert_eq!(two_op(Op::SUBRB, 3, 10, C), (6, 0));
}

#[test]
fn negi() {
    let neg = |src, st| two_op(Op::NEGI, 0x1234, src, st);
    // 0 − 5 = −5 = 0xFFFFFFFB: borrow → C; N.
    assert_eq!(neg(5, 0), (0xFFFF_FFFB, C | N));
    // 0 − 0 = 0: Z, no borrow.
    assert_eq!(neg(0, C), (0, Z));
    // 0 − 0x80000000: exact +2^31 overflows: V, LV, N = 0, C (borrow).
    assert_eq!(neg(0x8000_0000, 0), (0x8000_0000, V | C | LV));
    assert_eq!(neg(0x8000_0000, OVM), (0x7FFF_FFFF, V | C | LV | OVM));
}

#[test]
fn negb() {
    // 0 − 5 − C(1) = −6.
    assert_eq!(two_op(Op::NEGB, 0, 5, C), (0xFFFF_FFFA, C | N));
    // 0 − 0 − 0 = 0.
    assert_eq!(two_op(Op::NEGB, 0, 0, 0), (0, Z));
}

#[test]
fn absi() {
    // |−7| = 7; C unaffected (stays set).
    assert_eq!(two_op(Op::ABSI, 0, (-7i32) as u32, C | N), (7, C));
    // |0| = 0: Z.
    assert_eq!(two_op(Op::ABSI, 9, 0, 0), (0, Z));
    // |0x80000000|: V, LV; N = 0 (exact +2^31); value stays 0x80000000 without OVM,
    // 0x7FFFFFFF with it.
    assert_eq!(two_op(Op::ABSI, 0, 0x8000_0000, 0), (0x8000_0000, V | LV));
    assert_eq!(two_op(Op::ABSI, 0, 0x8000_0000, OVM), (0x7FFF_FFFF, V | LV | OVM));
}

#[test]
fn cmpi() {
    // CMPI src, dst: flags of dst − src, nothing written. 3 − 5 = −2: C (borrow), N.
    assert_eq!(two_op(Op::CMPI, 3, 5, 0), (3, C | N));
    // 5 − 5 = 0: Z.
    assert_eq!(two_op(Op::CMPI, 5, 5, N), (5, Z));
    // −2^31 − 1 overflows: V, LV and N from the exact result (negative), so LT
    // (N alone) is right: −2^31 < 1.
    assert_eq!(two_op(Op::CMPI, 0x8000_0000, 1, 0), (0x8000_0000, V | N | LV));
    // OVM has no effect on compares.
    assert_eq!(two_op(Op::CMPI, 0x8000_0000, 1, OVM), (0x8000_0000, V | N | LV | OVM));
}

#[test]
fn cmpi_always_sets_flags() {
    // Compares set flags whatever the destination (reference §2.2): dst = AR0.
    let (mut cpu, mut bus) = machine();
    cpu.r[AR0 as usize] = 1;
    exec1(&mut cpu, &mut bus, gen(Op::CMPI, imm(1), AR0));
    assert_eq!(flags(&cpu), Z);
}

#[test]
fn mpyi() {
    // −3 × 5 = −15 (C4x: 32×32 → low 32): N.
    assert_eq!(two_op(Op::MPYI, (-3i32) as u32, 5, 0), ((-15i32) as u32, N));
    // 2^16 × 2^16 = 2^32: low word 0, but the exact product does not fit → V, LV; Z = 0
    // (exact non-zero), N = 0. C unaffected (stays set).
    assert_eq!(two_op(Op::MPYI, 0x1_0000, 0x1_0000, C), (0, V | LV | C));
    assert_eq!(two_op(Op::MPYI, 0x1_0000, 0x1_0000, OVM), (0x7FFF_FFFF, V | LV | OVM));
    // 0x10000 × −0x10000 = −2^32 → OVM saturates negative.
    assert_eq!(
        two_op(Op::MPYI, 0x1_0000, (-0x1_0000i32) as u32, OVM),
        (0x8000_0000, V | N | LV | OVM)
    );
    // 0 × anything: Z.
    assert_eq!(two_op(Op::MPYI, 0, 1234, 0), (0, Z));
    // Full 32-bit operands are used (a C3x would use 24): 0x01000001 × 3 = 0x03000003.
    assert_eq!(two_op(Op::MPYI, 0x0100_0001, 3, 0), (0x0300_0003, 0));
}

#[test]
fn mpyshi() {
    // signed: −2^31 × 2 = −2^32 → bits 63-32 = 0xFFFFFFFF: N.
    assert_eq!(two_op(Op::MPYSHI, 0x8000_0000, 2, V), (0xFFFF_FFFF, N));
    // 0x40000000 × 4 = 2^32 → high word 1.
    assert_eq!(two_op(Op::MPYSHI, 0x4000_0000, 4, 0), (1, 0));
    // 3 × 5: high word 0 → Z.
    assert_eq!(two_op(Op::MPYSHI, 3, 5, 0), (0, Z));
}

#[test]
fn mpyuhi() {
    // unsigned: 0x80000000 × 2 = 2^32 → high word 1 (signed would give −1).
    assert_eq!(two_op(Op::MPYUHI, 0x8000_0000, 2, 0), (1, 0));
    // 0xFFFFFFFF × 0xFFFFFFFF = 0xFFFFFFFE_00000001 → 0xFFFFFFFE: N (bit 31).
    assert_eq!(two_op(Op::MPYUHI, 0xFFFF_FFFF, 0xFFFF_FFFF, 0), (0xFFFF_FFFE, N));
}

#[test]
fn subc() {
    // dst − src = 10 − 3 = 7 ≥ 0 → (7 << 1) | 1 = 15. No flags (ST unchanged).
    assert_eq!(two_op(Op::SUBC, 10, 3, N | C), (15, N | C));
    // 2 − 3 < 0 → 2 << 1 = 4.
    assert_eq!(two_op(Op::SUBC, 2, 3, 0), (4, 0));
    // The division loop SUBC exists for: with the divisor shifted left by k, k+1 steps
    // leave the quotient in the low k+1 bits and the remainder above them. 100 / 7 with
    // k = 16: 100·2^i first reaches 7·2^16 at i = 13, so steps 14–17 produce the
    // quotient bits 1,1,1,0 = 14, and 100 − 14·7 = 2 is left above bit 16.
    let (mut cpu, mut bus) = machine();
    cpu.r[R0 as usize] = 100;
    for _ in 0..17 {
        exec1(&mut cpu, &mut bus, gen(Op::SUBC, imm(7 << 16), R0));
    }
    assert_eq!(cpu.reg(R0) & 0x1_FFFF, 14);
    assert_eq!(cpu.reg(R0) >> 17, 2);
}

#[test]
fn flags_only_for_extended_destinations() {
    // ADDI to AR0 with SET_COND = 0: value written, flags untouched (C4x guide §14.2).
    let (mut cpu, mut bus) = machine();
    cpu.r[AR0 as usize] = 0xFFFF_FFFF;
    exec1(&mut cpu, &mut bus, gen(Op::ADDI, imm(1), AR0));
    assert_eq!((cpu.reg(AR0), flags(&cpu)), (0, 0));
    // With SET_COND = 1 the same instruction sets C and Z.
    cpu.r[AR0 as usize] = 0xFFFF_FFFF;
    cpu.r[ST as usize] = SET_COND;
    exec1(&mut cpu, &mut bus, gen(Op::ADDI, imm(1), AR0));
    assert_eq!((cpu.reg(AR0), flags(&cpu)), (0, C | Z));
    // R8–R11 (numbers 28–31) are extended registers: flags update.
    let (mut cpu, mut bus) = machine();
    cpu.r[R11 as usize] = 0xFFFF_FFFF;
    exec1(&mut cpu, &mut bus, gen(Op::ADDI, imm(1), R11));
    assert_eq!(flags(&cpu), C | Z);
}

#[test]
fn st_destination_gets_value_not_flags() {
    // AND 0xFFFF, ST with SET_COND: ST is excluded from flag updates, gets the AND.
    let (mut cpu, mut bus) = machine();
    cpu.r[ST as usize] = SET_COND | N | C;
    exec1(&mut cpu, &mut bus, gen(Op::AND, imm(0x8001), ST));
    // 0x8009 & 0x8001 = 0x8001: SET_COND | C; no N/Z/V changes from the logical flags.
    assert_eq!(cpu.reg(ST), SET_COND | C);
}
