//! Real instruction words end to end (fetch → decode → cache → execute), and the
//! remaining mnemonics not covered elsewhere.
use crate::common;
use c40_emulator::cpu::StopReason;
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Instr, Op, Src, Target};
use common::*;

#[test]
fn ti_c_int00_prologue_from_figure_4_6() {
    // The seed's Figure 4.6: TI's debugger disassembling TI's own c_int00.
    let words = [
        0x0000_1800, // ABSF R0,R0   (register form with non-zero unused bits)
        0x1A95_0015, // XOR ST,ST
        0x0870_002F, // LDI 47,DP
        0x0834_F862, // LDI @0f862H,SP
        0x080B_0014, // LDI SP,AR3
        0x0828_F863, // LDI @0f863H,AR0
        0x04E8_FFFF, // CMPI -1,AR0
        0x6A05_000F, // BZ done  (target 7 + 1 + 0xF = 0x17)
        0x085B_2001, // LDI *AR0++(1),RC
    ];
    let (mut cpu, mut bus) = machine();
    bus.load(0, &words);
    load_words(&mut bus, 0x17, &[br(Op::BR, 0, 0x17)]);
    // DP = 47 → page 0x2F0000: the stack address and the cinit pointer (−1: none).
    bus.load(0x002F_F862, &[0x002F_FC00, 0xFFFF_FFFF]);
    cpu.r[ST as usize] = GIE | N | C; // cleared by XOR ST,ST
    assert_eq!(cpu.run(&mut bus, 50), StopReason::Halt { pc: 0x17 });
    assert_eq!((cpu.reg(DP), cpu.reg(SP), cpu.reg(AR3), cpu.reg(AR0)), (47, 0x2F_FC00, 0x2F_FC00, 0xFFFF_FFFF));
    // XOR ST,ST cleared ST; CMPI −1, AR0 (equal) set Z — compares always set flags.
    assert_eq!(cpu.reg(ST), Z);
    assert_eq!(cpu.instructions, 9); // 8 + the BR $ that halts
    // With a cinit table the branch falls through to LDI *AR0++(1),RC.
    let (mut cpu, mut bus) = machine();
    bus.load(0, &words);
    load_words(&mut bus, 9, &[br(Op::BR, 0, 9)]);
    bus.load(0x002F_F862, &[0x002F_FC00, 0x0030_0000]);
    bus.load(0x0030_0000, &[5]);
    assert_eq!(cpu.run(&mut bus, 50), StopReason::Halt { pc: 9 });
    assert_eq!((cpu.reg(RC), cpu.reg(AR0)), (5, 0x30_0001));
}

#[test]
fn idle2_and_sigi() {
    let (mut cpu, mut bus) = machine();
    exec1(&mut cpu, &mut bus, Instr::Plain { op: Op::IDLE2 });
    assert!(cpu.is_idle());
    // SIGI src, dst (C4x form) loads like LDII; the C3x no-operand form is a no-op.
    let (mut cpu, mut bus) = machine();
    bus.load(0x9, &[0x8000_0001]);
    exec1(&mut cpu, &mut bus, gen(Op::SIGI, Src::Direct(9), R1));
    assert_eq!((cpu.reg(R1), flags(&cpu)), (0x8000_0001, N));
    exec1(&mut cpu, &mut bus, Instr::Plain { op: Op::SIGI });
    assert_eq!(cpu.pc, 2);
}

#[test]
fn register_targets_for_rptb_and_call() {
    // RPTB AR0 (C4x register form): RE ← AR0.
    let (mut cpu, mut bus) = machine();
    cpu.r[AR0 as usize] = 2;
    cpu.r[RC as usize] = 1;
    let p = Prog::new(0, &[
        Instr::Branch { op: Op::RPTB, cond: Cond::U, target: Target::Reg(AR0) },
        gen(Op::ADDI, imm(1), R0),
        gen(Op::ADDI, imm(1), R1),
    ]);
    p.run(&mut cpu, &mut bus, 5);
    assert_eq!((cpu.reg(R0), cpu.reg(R1), cpu.pc), (2, 2, 3));
    // CALLU R2 (CALLcond, register target).
    let (mut cpu, mut bus) = machine();
    cpu.r[R2 as usize] = 0x44;
    cpu.r[SP as usize] = 0x100;
    let p = Prog::new(0, &[Instr::Branch { op: Op::CALLcond, cond: Cond::U, target: Target::Reg(R2) }]);
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, bus.peek(0x101)), (0x44, 1));
}

#[test]
fn remaining_parallel_forms() {
    let (mut cpu, mut bus) = machine();
    let one = F40 { exp: 0, man: 0 };
    bus.load(0x10, &[0x00C0_0000]); // −1.5
    cpu.r[AR0 as usize] = 0x10;
    cpu.r[AR1 as usize] = 0x20;
    cpu.set_ext(R1, one);
    cpu.set_ext(R3, F40 { exp: 1, man: 0 }); // 2.0 → stored as 01000000
    let ps = |op, src1| Instr::ParStore { op, src1, src2: at(0), dst1: R2, st_op: Op::STF, src3: R3, dst2: at(1) };
    // ABSF *AR0, R2 ∥ STF R3, *AR1: |−1.5| = 1.5.
    exec1(&mut cpu, &mut bus, ps(Op::ABSF, None));
    assert_eq!((cpu.ext(R2), bus.peek(0x20), flags(&cpu)), (F40 { exp: 0, man: 0x4000_0000 }, 0x0100_0000, 0));
    // ADDF3 R1, *AR0, R2: −1.5 + 1.0 = −0.5 (e −2 m 80000000): N.
    exec1(&mut cpu, &mut bus, ps(Op::ADDF3, Some(R1)));
    assert_eq!((cpu.ext(R2), flags(&cpu)), (F40 { exp: -2, man: 0x8000_0000 }, N));
    // TOIEEE *AR0, R2 ∥ STF: IEEE −1.5 = BFC00000 kept as a single image.
    exec1(&mut cpu, &mut bus, ps(Op::TOIEEE, None));
    assert_eq!(cpu.ext(R2).to_single(), 0xBFC0_0000);
    // FRIEEE *AR0 ∥ STF with memory = IEEE 1.0 (3F800000) → 1.0.
    bus.load(0x10, &[0x3F80_0000]);
    exec1(&mut cpu, &mut bus, ps(Op::FRIEEE, None));
    assert_eq!(cpu.ext(R2), one);
    // FIX *AR0, R2 ∥ STI R3, *AR1: memory 3.0 (01400000) → 3.
    bus.load(0x10, &[0x0140_0000]);
    cpu.r[R3 as usize] = 0x1234;
    let i = Instr::ParStore { op: Op::FIX, src1: None, src2: at(0), dst1: R2, st_op: Op::STI, src3: R3, dst2: at(1) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.reg(R2), bus.peek(0x20), flags(&cpu)), (3, 0x1234, 0));
}
