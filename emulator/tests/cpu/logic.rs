//! Logical operations, shifts and rotates (reference §7.2, §7.3): result and every flag,
//! derived by hand.
use crate::common;
use c40_emulator::isa::Op;
use common::*;

fn two_op(op: Op, a: u32, src: u32, st0: u32) -> (u32, u32) {
    let (mut cpu, mut bus) = machine();
    cpu.r[R0 as usize] = a;
    cpu.exp[R0 as usize] = -3;
    cpu.r[ST as usize] = st0;
    exec1(&mut cpu, &mut bus, gen(op, imm(src), R0));
    assert_eq!(cpu.exp[R0 as usize], -3, "{op:?} touched the exponent byte");
    (cpu.reg(R0), cpu.reg(ST) & 0xFF)
}

// Logical: N = bit 31, Z, V = 0, UF = 0, C unaffected (C3x guide p.13-28).

#[test]
fn and() {
    // 0xF0F0 & 0x0FF0 = 0x00F0; V and UF cleared, C kept.
    assert_eq!(two_op(Op::AND, 0xF0F0, 0x0FF0, V | UF | C), (0x00F0, C));
    // 0xF0 & 0x0F = 0: Z.
    assert_eq!(two_op(Op::AND, 0xF0, 0x0F, 0), (0, Z));
}

#[test]
fn andn() {
    // dst AND NOT src: 0xFFFFFFFF & !0xFF = 0xFFFFFF00: N.
    assert_eq!(two_op(Op::ANDN, 0xFFFF_FFFF, 0xFF, 0), (0xFFFF_FF00, N));
}

#[test]
fn or() {
    assert_eq!(two_op(Op::OR, 0x8000_0000, 1, Z), (0x8000_0001, N));
}

#[test]
fn xor() {
    // x ^ x = 0.
    assert_eq!(two_op(Op::XOR, 0x1234, 0x1234, N | V), (0, Z));
}

#[test]
fn not() {
    // NOT src, dst: dst ← ~src. ~0 = 0xFFFFFFFF: N.
    assert_eq!(two_op(Op::NOT, 0x5555, 0, C), (0xFFFF_FFFF, N | C));
}

#[test]
fn tstb() {
    // TSTB: flags of dst AND src, nothing written; always sets flags (compare rule).
    assert_eq!(two_op(Op::TSTB, 0xF0, 0x0F, 0), (0xF0, Z));
    let (mut cpu, mut bus) = machine();
    cpu.r[AR1 as usize] = 0x8000_0000;
    exec1(&mut cpu, &mut bus, gen(Op::TSTB, imm(0x8000_0000), AR1));
    assert_eq!(flags(&cpu), N);
}

// Shifts: 7-bit signed count; C = last bit out; V = 0, UF = 0 (C3UGm p.529).

#[test]
fn ash() {
    let x = 0x8000_0001;
    // left 1: bit 31 (1) shifted out → C; result 2.
    assert_eq!(two_op(Op::ASH, x, 1, V), (2, C));
    // right 1 (count −1 = 0x7F in 7 bits; the field's upper bits are ignored):
    // sign fill → 0xC0000000, bit 0 (1) out → C; N.
    assert_eq!(two_op(Op::ASH, x, 0xFFFF_FFFF, 0), (0xC000_0000, C | N));
    assert_eq!(two_op(Op::ASH, x, 0x7F, 0), (0xC000_0000, C | N));
    // count 0: unchanged, C cleared.
    assert_eq!(two_op(Op::ASH, x, 0, C), (x, N));
    // left 32: result 0, C = bit 0 of the source.
    assert_eq!(two_op(Op::ASH, x, 32, 0), (0, C | Z));
    // left 33: 0 with C = 0.
    assert_eq!(two_op(Op::ASH, x, 33, C), (0, Z));
    // right 32 and right 64 (count 0x40): all sign bits, C = sign.
    assert_eq!(two_op(Op::ASH, x, (-32i32) as u32, 0), (0xFFFF_FFFF, C | N));
    assert_eq!(two_op(Op::ASH, x, 0x40, 0), (0xFFFF_FFFF, C | N));
    // positive value right by 4: 0x100 >> 4 = 0x10, last bit out (bit 3) = 0.
    assert_eq!(two_op(Op::ASH, 0x100, (-4i32) as u32, C), (0x10, 0));
    // count 0x81: only the 7 LSBs count → +1.
    assert_eq!(two_op(Op::ASH, 1, 0x81, 0), (2, 0));
}

#[test]
fn lsh() {
    let x = 0x8000_0001;
    // right 1: zero fill → 0x40000000, C = bit 0.
    assert_eq!(two_op(Op::LSH, x, (-1i32) as u32, 0), (0x4000_0000, C));
    // right 31: 1, C = bit 30 = 0.
    assert_eq!(two_op(Op::LSH, x, (-31i32) as u32, C), (1, 0));
    // right 32: 0, C = bit 31.
    assert_eq!(two_op(Op::LSH, x, (-32i32) as u32, 0), (0, C | Z));
    // right 33: 0, C = 0.
    assert_eq!(two_op(Op::LSH, x, (-33i32) as u32, C), (0, Z));
    // left 4: 0x00000010, C = bit 28 = 0.
    assert_eq!(two_op(Op::LSH, x, 4, 0), (0x10, 0));
    // left 31: bit 0 → bit 31; C = bit 1 = 0; N.
    assert_eq!(two_op(Op::LSH, x, 31, 0), (0x8000_0000, N));
}

fn rot(op: Op, a: u32, st0: u32) -> (u32, u32) {
    let (mut cpu, mut bus) = machine();
    cpu.r[R2 as usize] = a;
    cpu.r[ST as usize] = st0;
    exec1(&mut cpu, &mut bus, gen(op, reg(R2), R2));
    (cpu.reg(R2), cpu.reg(ST) & 0xFF)
}

#[test]
fn rol() {
    // 0x80000001 rotl 1 = 0x00000003, C = old bit 31.
    assert_eq!(rot(Op::ROL, 0x8000_0001, 0), (3, C));
    assert_eq!(rot(Op::ROL, 0x4000_0000, C | V), (0x8000_0000, N));
}

#[test]
fn ror() {
    // 0x80000001 rotr 1 = 0xC0000000, C = old bit 0.
    assert_eq!(rot(Op::ROR, 0x8000_0001, 0), (0xC000_0000, C | N));
}

#[test]
fn rolc() {
    // through carry: (0x80000000 << 1) | C(0) = 0, C = 1 → Z | C.
    assert_eq!(rot(Op::ROLC, 0x8000_0000, 0), (0, Z | C));
    // (1 << 1) | C(1) = 3, C = 0.
    assert_eq!(rot(Op::ROLC, 1, C), (3, 0));
}

#[test]
fn rorc() {
    // (1 >> 1) | C(1) << 31 = 0x80000000, C = 1.
    assert_eq!(rot(Op::RORC, 1, C), (0x8000_0000, N | C));
    // (2 >> 1) | 0 = 1, C = 0.
    assert_eq!(rot(Op::RORC, 2, 0), (1, 0));
}

#[test]
fn triadic_forms() {
    // OP3 src2, src1, dst: dst ← src1 OP src2. src1 = R1 = 10, src2 = R2 = 3.
    let run = |op: Op| {
        let (mut cpu, mut bus) = machine();
        cpu.r[R1 as usize] = 10;
        cpu.r[R2 as usize] = 3;
        exec1(&mut cpu, &mut bus, tri(op, reg(R1), reg(R2), R3));
        (cpu.reg(R3), flags(&cpu))
    };
    assert_eq!(run(Op::ADDI3), (13, 0));
    assert_eq!(run(Op::SUBI3), (7, 0)); // 10 − 3
    assert_eq!(run(Op::MPYI3), (30, 0));
    assert_eq!(run(Op::AND3), (2, 0)); // 1010 & 0011
    assert_eq!(run(Op::ANDN3), (8, 0)); // 1010 & !0011
    assert_eq!(run(Op::OR3), (11, 0));
    assert_eq!(run(Op::XOR3), (9, 0));
    assert_eq!(run(Op::ASH3), (80, 0)); // 10 << 3
    assert_eq!(run(Op::LSH3), (80, 0));
    assert_eq!(run(Op::MPYSHI3), (0, Z));
    assert_eq!(run(Op::MPYUHI3), (0, Z));
    // ADDC3/SUBB3 with C = 0 as ADDI3/SUBI3.
    assert_eq!(run(Op::ADDC3), (13, 0));
    assert_eq!(run(Op::SUBB3), (7, 0));
    // CMPI3 / TSTB3: flags only; R3 stays 0.
    assert_eq!(run(Op::CMPI3), (0, 0)); // 10 − 3 > 0
    assert_eq!(run(Op::TSTB3), (0, 0)); // 10 & 3 = 2 ≠ 0
}
