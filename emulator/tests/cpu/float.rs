//! Float instructions through the executor: results (from crate::float) and, above all,
//! how each instruction applies the flags (reference §7.6). Values are the reference's
//! §3.4 worked words: 1.0 = e 0 m 0, −1.0 = e −1 m 80000000, 2.0 = e 1 m 0,
//! −2.0 = e 0 m 80000000, 1.5 = e 0 m 40000000, 3.0 = e 1 m 40000000, 0.5 = e −1 m 0.
use crate::common;
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Instr, Op, Src};
use common::*;

const fn f(exp: i8, man: u32) -> F40 {
    F40 { exp, man }
}
const ONE: F40 = f(0, 0);
const M_ONE: F40 = f(-1, 0x8000_0000);
const TWO: F40 = f(1, 0);
const M_TWO: F40 = f(0, 0x8000_0000);
const HALF: F40 = f(-1, 0);
const ONE_HALF: F40 = f(0, 0x4000_0000);
const THREE: F40 = f(1, 0x4000_0000);
const ZERO: F40 = f(-128, 0);

/// `op src, R0` with R0 = `a`, ST = `st0`: (R0, ST & 0xFF).
fn fop(op: Op, a: F40, src: F40, st0: u32) -> (F40, u32) {
    let (mut cpu, mut bus) = machine();
    cpu.set_ext(R0, a);
    cpu.r[ST as usize] = st0;
    exec1(&mut cpu, &mut bus, gen(op, Src::FImm(src), R0));
    (cpu.ext(R0), cpu.reg(ST) & 0xFF)
}

#[test]
fn ldf() {
    // Copy; N, Z from the value; V, UF cleared; C and latches kept.
    assert_eq!(fop(Op::LDF, ZERO, M_ONE, V | UF | C | LV), (M_ONE, N | C | LV));
    assert_eq!(fop(Op::LDF, ONE, ZERO, 0), (ZERO, Z));
    // From memory: a single word → extended (low 8 mantissa bits 0).
    let (mut cpu, mut bus) = machine();
    bus.load(0x10, &[0x0140_0000]); // 3.0
    exec1(&mut cpu, &mut bus, gen(Op::LDF, Src::Direct(0x10), R8));
    assert_eq!((cpu.ext(R8), flags(&cpu)), (THREE, 0));
    // LDFI: same.
    exec1(&mut cpu, &mut bus, gen(Op::LDFI, Src::Direct(0x10), R1));
    assert_eq!(cpu.ext(R1), THREE);
}

#[test]
fn addf_subf_subrf() {
    // 1.0 + (−1.0) = 0: Z (exponent −128).
    assert_eq!(fop(Op::ADDF, ONE, M_ONE, N), (ZERO, Z));
    // 1.0 + 2.0 = 3.0.
    assert_eq!(fop(Op::ADDF, ONE, TWO, 0), (THREE, 0));
    // SUBF src, dst: dst − src = 3.0 − 1.0 = 2.0.
    assert_eq!(fop(Op::SUBF, THREE, ONE, 0), (TWO, 0));
    // SUBRF: src − dst = 1.0 − 3.0 = −2.0: N.
    assert_eq!(fop(Op::SUBRF, THREE, ONE, 0), (M_TWO, N));
    // C is not touched by float arithmetic.
    assert_eq!(fop(Op::ADDF, ONE, ONE, C), (TWO, C));
    // Overflow: most positive + most positive saturates: V, LV.
    let max = F40::MOST_POSITIVE;
    assert_eq!(fop(Op::ADDF, max, max, 0), (max, V | LV));
}

#[test]
fn mpyf() {
    // 2.0 × −2.0 = −4.0 = e 1 m 80000000 (reference §9): N.
    assert_eq!(fop(Op::MPYF, TWO, M_TWO, 0), (f(1, 0x8000_0000), N));
    // Underflow: 2^−100 × 2^−100 → 0, UF, LUF, Z.
    let tiny = f(-100, 0);
    assert_eq!(fop(Op::MPYF, tiny, tiny, 0), (ZERO, UF | LUF | Z));
    // LUF stays latched after a clean multiply.
    assert_eq!(fop(Op::MPYF, ONE, ONE, LUF), (ONE, LUF));
}

#[test]
fn cmpf() {
    // Flags of dst − src, R0 unchanged: 1.0 − 2.0 < 0 → N.
    assert_eq!(fop(Op::CMPF, ONE, TWO, 0), (ONE, N));
    assert_eq!(fop(Op::CMPF, TWO, TWO, N), (TWO, Z));
    // CMPF3 src2, src1: flags of src1 − src2: R1 = 3.0, R2 = 1.0 → positive.
    let (mut cpu, mut bus) = machine();
    cpu.set_ext(R1, THREE);
    cpu.set_ext(R2, ONE);
    cpu.r[ST as usize] = N | Z;
    exec1(&mut cpu, &mut bus, tri(Op::CMPF3, reg(R1), reg(R2), 0));
    assert_eq!(flags(&cpu), 0);
}

#[test]
fn negf_absf() {
    // NEGF 1.0 = −1.0 (e −1 m 80000000): N.
    assert_eq!(fop(Op::NEGF, ZERO, ONE, 0), (M_ONE, N));
    // NEGF −2.0 = 2.0 (e 1 m 0).
    assert_eq!(fop(Op::NEGF, ZERO, M_TWO, N), (TWO, 0));
    // NEGF most negative overflows to most positive: V, LV.
    assert_eq!(fop(Op::NEGF, ZERO, F40::MOST_NEGATIVE, 0), (F40::MOST_POSITIVE, V | LV));
    // ABSF −1.5 (e 0 m C0000000) = 1.5.
    assert_eq!(fop(Op::ABSF, ZERO, f(0, 0xC000_0000), N), (ONE_HALF, 0));
    // ABSF 0: Z.
    assert_eq!(fop(Op::ABSF, ONE, ZERO, 0), (ZERO, Z));
}

#[test]
fn norm() {
    // TI's example (C3UGh p.142, reference §9): e 0, m 00001001 → e −19, m 00080000.
    assert_eq!(fop(Op::NORM, ZERO, f(0, 0x0000_1001), Z), (f(-19, 0x0008_0000), 0));
}

#[test]
fn rnd_leaves_z_alone() {
    // TI's example (C3UGm p.661): e 07 m 33C16EEF → m 33C16F00.
    assert_eq!(fop(Op::RND, ZERO, f(7, 0x33C1_6EEF), 0), (f(7, 0x33C1_6F00), 0));
    // Z is unaffected: it stays set…
    assert_eq!(fop(Op::RND, ZERO, f(7, 0x33C1_6EEF), Z), (f(7, 0x33C1_6F00), Z));
    // …and RND of 0 sets UF (and latches LUF) without touching Z (use ZUF, gotcha 7).
    let (v, st) = fop(Op::RND, ONE, ZERO, 0);
    assert_eq!((v.exp, st & (Z | UF | LUF)), (-128, UF | LUF));
}

#[test]
fn fix_and_float() {
    // FIX −0.5 (e −2 m 80000000) = −1 (floor): N; R0's exponent byte untouched.
    let (mut cpu, mut bus) = machine();
    cpu.exp[R0 as usize] = 0x12;
    exec1(&mut cpu, &mut bus, gen(Op::FIX, Src::FImm(f(-2, 0x8000_0000)), R0));
    assert_eq!((cpu.reg(R0), cpu.exp[R0 as usize], flags(&cpu)), (0xFFFF_FFFF, 0x12, N));
    // FIX 2^31 (e 31 m 0) overflows: 7FFFFFFF, V, LV.
    exec1(&mut cpu, &mut bus, gen(Op::FIX, Src::FImm(f(31, 0)), R0));
    assert_eq!((cpu.reg(R0), flags(&cpu)), (0x7FFF_FFFF, V | LV));
    // FIX into an AR: integer destination, no flags.
    cpu.r[ST as usize] = 0;
    exec1(&mut cpu, &mut bus, gen(Op::FIX, Src::FImm(THREE), AR0));
    assert_eq!((cpu.reg(AR0), flags(&cpu)), (3, 0));
    // FLOAT 1 = 1.0; FLOAT −1 = −1.0 (N); FLOAT 0 = 0 (Z).
    exec1(&mut cpu, &mut bus, gen(Op::FLOAT, imm(1), R1));
    assert_eq!((cpu.ext(R1), flags(&cpu)), (ONE, 0));
    exec1(&mut cpu, &mut bus, gen(Op::FLOAT, imm(0xFFFF_FFFF), R1));
    assert_eq!((cpu.ext(R1), flags(&cpu)), (M_ONE, N));
    exec1(&mut cpu, &mut bus, gen(Op::FLOAT, imm(0), R1));
    assert_eq!((cpu.ext(R1).exp, flags(&cpu)), (-128, Z));
}

#[test]
fn ldfcond_sets_no_flags_and_always_updates() {
    let (mut cpu, mut bus) = machine();
    bus.load(0x20, &[0xFF80_0000]); // −1.0
    cpu.r[AR0 as usize] = 0x20;
    cpu.set_ext(R2, TWO);
    cpu.r[ST as usize] = 0; // Z = 0 → EQ false
    let ld = |c| Instr::CondLoad { op: Op::LDFcond, cond: Cond(c), src: sind(4, 0, 1), dst: R2 };
    exec1(&mut cpu, &mut bus, ld(0x05));
    assert_eq!((cpu.ext(R2), cpu.reg(AR0), flags(&cpu)), (TWO, 0x21, 0));
    cpu.r[AR0 as usize] = 0x20;
    exec1(&mut cpu, &mut bus, ld(0x06)); // NE true: loaded, still no N
    assert_eq!((cpu.ext(R2), cpu.reg(AR0), flags(&cpu)), (M_ONE, 0x21, 0));
}

#[test]
fn lde_ldm() {
    // LDE: exponent only; LDM: mantissa only; no flags.
    assert_eq!(fop(Op::LDE, ONE_HALF, f(5, 0x1234_5678), N), (f(5, 0x4000_0000), N));
    assert_eq!(fop(Op::LDM, ONE_HALF, f(5, 0x1234_5678), 0), (f(0, 0x1234_5678), 0));
    // LDE of a zero exponent makes the register zero (mantissa cleared).
    assert_eq!(fop(Op::LDE, ONE_HALF, ZERO, 0), (ZERO, 0));
}

#[test]
fn stf_truncates() {
    let (mut cpu, mut bus) = machine();
    cpu.set_ext(R3, f(7, 0x33C1_6EEF));
    exec1(&mut cpu, &mut bus, Instr::Store { op: Op::STF, src: R3, dst: Src::Direct(5) });
    assert_eq!(bus.peek(5), 0x0733_C16E); // e : mantissa bits 31-8
    exec1(&mut cpu, &mut bus, Instr::Store { op: Op::STFI, src: R3, dst: Src::Direct(6) });
    assert_eq!(bus.peek(6), 0x0733_C16E);
}

#[test]
fn push_pushf_popf_pop_round_trip_40_bits() {
    // Saving a full extended register: PUSH Rn, PUSHF Rn; restore POPF Rn, POP Rn
    // (reference §7.4): POPF gives exponent + mantissa 31-8, POP the full low 32 bits.
    let (mut cpu, mut bus) = machine();
    cpu.r[SP as usize] = 0x100;
    let x = f(-7, 0x89AB_CDEF);
    cpu.set_ext(R4, x);
    exec1(&mut cpu, &mut bus, gen(Op::PUSH, reg(R4), R4));
    exec1(&mut cpu, &mut bus, gen(Op::PUSHF, reg(R4), R4));
    assert_eq!((bus.peek(0x101), bus.peek(0x102)), (0x89AB_CDEF, 0xF989_ABCD));
    exec1(&mut cpu, &mut bus, gen(Op::POPF, reg(R8), R8));
    assert_eq!(cpu.ext(R8), f(-7, 0x89AB_CD00));
    exec1(&mut cpu, &mut bus, gen(Op::POP, reg(R8), R8));
    assert_eq!((cpu.ext(R8), cpu.reg(SP)), (x, 0x100));
}

#[test]
fn toieee_frieee() {
    // TOIEEE 1.0 → IEEE 3F800000 (case 3 of the reference table §3.6), kept in the
    // register as a single image so that STF writes the IEEE word.
    let (mut cpu, mut bus) = machine();
    exec1(&mut cpu, &mut bus, gen(Op::TOIEEE, Src::FImm(ONE), R0));
    exec1(&mut cpu, &mut bus, Instr::Store { op: Op::STF, src: R0, dst: Src::Direct(1) });
    assert_eq!(bus.peek(1), 0x3F80_0000);
    // FRIEEE *: IEEE −2.0 (C0000000) → −2.0 = e 0 m 80000000 (case 5), N.
    bus.load(2, &[0xC000_0000]);
    exec1(&mut cpu, &mut bus, gen(Op::FRIEEE, Src::Direct(2), R1));
    assert_eq!((cpu.ext(R1), flags(&cpu) & (N | Z)), (M_TWO, N));
}

#[test]
fn rcpf_rsqrf() {
    // Seeds: 1/2.0 = 0.5 and 1/√4.0 = 0.5 are exact at 8 fraction bits.
    assert_eq!(fop(Op::RCPF, ZERO, TWO, 0).0, HALF);
    assert_eq!(fop(Op::RSQRF, ZERO, f(2, 0), 0).0, HALF);
}

#[test]
fn triadic_float() {
    let (mut cpu, mut bus) = machine();
    cpu.set_ext(R1, THREE);
    cpu.set_ext(R2, ONE);
    exec1(&mut cpu, &mut bus, tri(Op::ADDF3, reg(R1), reg(R2), R3)); // 3 + 1
    assert_eq!(cpu.ext(R3), f(2, 0));
    exec1(&mut cpu, &mut bus, tri(Op::SUBF3, reg(R1), reg(R2), R3)); // src1 − src2 = 2
    assert_eq!(cpu.ext(R3), TWO);
    exec1(&mut cpu, &mut bus, tri(Op::MPYF3, reg(R1), reg(R2), R3));
    assert_eq!(cpu.ext(R3), THREE);
}

#[test]
fn mpyf3_addf3_parallel_reads_before_writes() {
    // MPYF3 *AR0, *AR1, R0 ∥ ADDF3 R0, R2, R2 with R0 = 0.5 (old value used by the add):
    // mem = 2.0, 3.0 → R0 = 6.0; R2 = 1.0 + 0.5 = 1.5.
    let (mut cpu, mut bus) = machine();
    bus.load(0x40, &[0x0100_0000]); // 2.0
    bus.load(0x50, &[0x0140_0000]); // 3.0
    cpu.r[AR0 as usize] = 0x40;
    cpu.r[AR1 as usize] = 0x50;
    cpu.set_ext(R0, HALF);
    cpu.set_ext(R2, ONE);
    let mac = |add_op| Instr::ParMpy {
        op: Op::MPYF3,
        add_op,
        ma: pind(postinc(0)),
        mb: pind(postinc(1)),
        aa: preg(R0),
        ab: preg(R2),
        d1: R0,
        d2: R2,
    };
    let o = exec1(&mut cpu, &mut bus, mac(Op::ADDF3));
    assert_eq!((cpu.ext(R0), cpu.ext(R2)), (f(2, 0x4000_0000), ONE_HALF));
    assert_eq!((cpu.reg(AR0), cpu.reg(AR1), o.n_reads), (0x41, 0x51, 2));
    // SUBF3 R0, R2, R2: R2 − R0 = 1.0 − 0.5 = 0.5.
    let (mut cpu2, mut bus2) = machine();
    bus2.load(0x40, &[0x0100_0000]);
    bus2.load(0x50, &[0x0140_0000]);
    cpu2.r[AR0 as usize] = 0x40;
    cpu2.r[AR1 as usize] = 0x50;
    cpu2.set_ext(R0, HALF);
    cpu2.set_ext(R2, ONE);
    exec1(&mut cpu2, &mut bus2, mac(Op::SUBF3));
    assert_eq!((cpu2.ext(R2), flags(&cpu2)), (HALF, 0));
}

#[test]
fn dot_product_through_real_words() {
    // The benchmark kernel, decoded from words: Σ k·(2k) for k = 1..=4 = 2·30 = 60.
    let (mut cpu, mut bus) = machine();
    let mac = Instr::ParMpy {
        op: Op::MPYF3,
        add_op: Op::ADDF3,
        ma: pind(postinc(0)),
        mb: pind(postinc(1)),
        aa: preg(R0),
        ab: preg(R2),
        d1: R0,
        d2: R2,
    };
    load_words(
        &mut bus,
        0,
        &[
            gen(Op::LDI, imm(0x100), AR0),
            gen(Op::LDI, imm(0x200), AR1),
            gen(Op::LDF, Src::FImm(ZERO), R0),
            gen(Op::LDF, Src::FImm(ZERO), R2),
            gen(Op::RPTS, imm(3), RC),
            mac,
        ],
    );
    // The final product must still be accumulated: ADDF R0, R2.
    load_words(&mut bus, 6, &[gen(Op::ADDF, reg(R0), R2), br(Op::BR, 0, 7)]);
    for k in 1..=4u32 {
        let a = c40_emulator::float::float_int(k as i32).value.to_single();
        let b = c40_emulator::float::float_int(2 * k as i32).value.to_single();
        bus.load(0x100 + k - 1, &[a]);
        bus.load(0x200 + k - 1, &[b]);
    }
    assert_eq!(cpu.run(&mut bus, 100), c40_emulator::cpu::StopReason::Halt { pc: 7 });
    // 60 = 1.875 · 2^5 → e 5, m 0x70000000.
    assert_eq!(cpu.ext(R2), f(5, 0x7000_0000));
}

#[test]
fn parallel_float_with_store() {
    // MPYF3 *AR0, R1, R2 ∥ STF R2, *AR1: the store writes R2's value from before.
    let (mut cpu, mut bus) = machine();
    bus.load(0x10, &[0x0100_0000]); // 2.0
    cpu.r[AR0 as usize] = 0x10;
    cpu.r[AR1 as usize] = 0x20;
    cpu.set_ext(R1, THREE);
    cpu.set_ext(R2, ONE);
    let i = Instr::ParStore { op: Op::MPYF3, src1: Some(R1), src2: at(0), dst1: R2, st_op: Op::STF, src3: R2, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.ext(R2), bus.peek(0x20)), (f(2, 0x4000_0000), 0x0000_0000));
    // SUBF3 R1, *AR0, R2 ∥ STF: memory minus register: 2.0 − 3.0 = −1.0.
    let i = Instr::ParStore { op: Op::SUBF3, src1: Some(R1), src2: at(0), dst1: R2, st_op: Op::STF, src3: R3, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.ext(R2), flags(&cpu) & N), (M_ONE, N));
    // LDF *AR0, R4 ∥ STF: no flags.
    cpu.r[ST as usize] = 0;
    let i = Instr::ParStore { op: Op::LDF, src1: None, src2: at(0), dst1: R4, st_op: Op::STF, src3: R3, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.ext(R4), flags(&cpu)), (TWO, 0));
    // NEGF *AR0, R5 ∥ STF: flags.
    let i = Instr::ParStore { op: Op::NEGF, src1: None, src2: at(0), dst1: R5, st_op: Op::STF, src3: R3, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.ext(R5), flags(&cpu)), (M_TWO, N));
    // FLOAT *AR0 ∥ STF: the word 0x01000000 as an integer = 16777216 = 2^24.
    let i = Instr::ParStore { op: Op::FLOAT, src1: None, src2: at(0), dst1: R4, st_op: Op::STF, src3: R3, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!(cpu.ext(R4), f(24, 0));
    // LDF ∥ LDF.
    bus.load(0x30, &[0xFF00_0000]); // 0.5
    cpu.r[AR1 as usize] = 0x30;
    let i = Instr::ParLoad { op: Op::LDF, src_a: at(0), dst_a: R6, src_b: at(1), dst_b: R7 };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.ext(R6), cpu.ext(R7)), (TWO, HALF));
    // STF ∥ STF.
    cpu.r[AR0 as usize] = 0x60;
    cpu.r[AR1 as usize] = 0x61;
    let i = Instr::ParStore2 { op: Op::STF, src_a: R6, dst_a: at(0), src_b: R7, dst_b: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((bus.peek(0x60), bus.peek(0x61)), (0x0100_0000, 0xFF00_0000));
}

