//! Addressing modes (reference §5) and loads, stores, stack, partial-word loads
//! (§7.4, §7.5). Expected addresses/values worked out by hand in the comments.
use crate::common;
use c40_emulator::bus::{Bus, FlatBus};
use c40_emulator::cpu::{Access, Fault};
use c40_emulator::isa::{Cond, Instr, Op, Src};
use common::*;

/// Memory where word `a` holds `0x5000_0000 + a` (so a load reveals its address).
fn marked() -> (c40_emulator::cpu::Cpu, FlatBus) {
    let (cpu, mut bus) = machine();
    for a in 0..0x400u32 {
        bus.load(a, &[0x5000_0000 + a]);
    }
    (cpu, bus)
}

/// LDI through indirect mode `mode` (disp 5) with AR0 = 100, IR0 = 3, IR1 = 7; returns
/// (address read, AR0 after).
fn probe(mode: u8) -> (u32, u32) {
    let (mut cpu, mut bus) = marked();
    cpu.r[AR0 as usize] = 100;
    cpu.r[IR0 as usize] = 3;
    cpu.r[IR1 as usize] = 7;
    let disp = if mode < 8 { 5 } else { 0 };
    let out = exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(mode, 0, disp), R0));
    assert_eq!(out.reads(), &[Access { addr: cpu.reg(R0) - 0x5000_0000, value: cpu.reg(R0) }]);
    (cpu.reg(R0) - 0x5000_0000, cpu.reg(AR0))
}

#[test]
fn indirect_displacement_modes() {
    // mode: (address used, AR0 after) for AR0 = 100, d = 5 (reference §5.2 table).
    assert_eq!(probe(0x00), (105, 100)); // *+AR0(5)
    assert_eq!(probe(0x01), (95, 100)); // *-AR0(5)
    assert_eq!(probe(0x02), (105, 105)); // *++AR0(5)
    assert_eq!(probe(0x03), (95, 95)); // *--AR0(5)
    assert_eq!(probe(0x04), (100, 105)); // *AR0++(5)
    assert_eq!(probe(0x05), (100, 95)); // *AR0--(5)
    assert_eq!(probe(0x18), (100, 100)); // *AR0
}

#[test]
fn indirect_index_register_modes() {
    // IR0 = 3
    assert_eq!(probe(0x08), (103, 100)); // *+AR0(IR0)
    assert_eq!(probe(0x09), (97, 100)); // *-AR0(IR0)
    assert_eq!(probe(0x0A), (103, 103)); // *++AR0(IR0)
    assert_eq!(probe(0x0B), (97, 97)); // *--AR0(IR0)
    assert_eq!(probe(0x0C), (100, 103)); // *AR0++(IR0)
    assert_eq!(probe(0x0D), (100, 97)); // *AR0--(IR0)
    // IR1 = 7
    assert_eq!(probe(0x10), (107, 100));
    assert_eq!(probe(0x11), (93, 100));
    assert_eq!(probe(0x12), (107, 107));
    assert_eq!(probe(0x13), (93, 93));
    assert_eq!(probe(0x14), (100, 107));
    assert_eq!(probe(0x15), (100, 93));
}

#[test]
fn ar_arithmetic_is_32_bit() {
    let (mut cpu, mut bus) = machine();
    cpu.r[AR7 as usize] = 0xFFFF_FFFE;
    exec1(&mut cpu, &mut bus, gen(Op::NOP, sind(0x04, 7, 3), 0)); // *AR7++(3)
    assert_eq!(cpu.reg(AR7), 1); // wraps
}

#[test]
fn circular_addressing() {
    // BK = 6 → K = 3 (2^3 = 8 > 6), mask 7; buffer at 0x100 (low 3 bits 0).
    let (mut cpu, mut bus) = marked();
    cpu.r[BK as usize] = 6;
    assert_eq!(cpu.circular_mask(), 7);
    cpu.r[AR1 as usize] = 0x104; // index 4
    // *AR1++(3)%: access 0x104; index 4 + 3 = 7 ≥ 6 → 1 → AR1 = 0x101.
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x06, 1, 3), R0));
    assert_eq!((cpu.reg(R0), cpu.reg(AR1)), (0x5000_0104, 0x101));
    // *AR1--(3)%: access 0x101; 1 − 3 = −2 < 0 → +6 = 4 → 0x104.
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x07, 1, 3), R0));
    assert_eq!((cpu.reg(R0), cpu.reg(AR1)), (0x5000_0101, 0x104));
    // *AR1++(IR0)% with IR0 = 2: 4 + 2 = 6 ≥ 6 → 0 → 0x100.
    cpu.r[IR0 as usize] = 2;
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x0E, 1, 0), R0));
    assert_eq!(cpu.reg(AR1), 0x100);
    // *AR1--(IR1)% with IR1 = 1: 0 − 1 = −1 → 5 → 0x105.
    cpu.r[IR1 as usize] = 1;
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x17, 1, 0), R0));
    assert_eq!(cpu.reg(AR1), 0x105);
    // *AR1++(IR1)%: 5 + 1 = 6 → 0; the bits above the mask are kept.
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x16, 1, 0), R0));
    assert_eq!(cpu.reg(AR1), 0x100);
    // A full lap of step 1 visits 0x100..0x105 and wraps.
    let mut seen = vec![];
    for _ in 0..7 {
        exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x06, 1, 1), R0));
        seen.push(cpu.reg(R0) - 0x5000_0000);
    }
    assert_eq!(seen, [0x100, 0x101, 0x102, 0x103, 0x104, 0x105, 0x100]);
    // BK = 0: mask 0, AR unchanged.
    cpu.r[BK as usize] = 0;
    exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x06, 1, 1), R0));
    assert_eq!(cpu.reg(AR1), 0x101);
    // BK = 8 → mask 15 (2^4 > 8).
    cpu.r[BK as usize] = 8;
    assert_eq!(cpu.circular_mask(), 15);
}

#[test]
fn bit_reversed_addressing() {
    // 8-point FFT: IR0 = N/2 = 4, buffer at 0x200. *AR2++(IR0)B visits the indices in
    // bit-reversed order 0,4,2,6,1,5,3,7 and wraps to 0 (reverse carry runs from bit 2 to
    // bit 0 and out).
    let (mut cpu, mut bus) = marked();
    cpu.r[AR2 as usize] = 0x200;
    cpu.r[IR0 as usize] = 4;
    let mut seen = vec![];
    for _ in 0..9 {
        exec1(&mut cpu, &mut bus, gen(Op::LDI, sind(0x19, 2, 0), R0));
        seen.push(cpu.reg(R0) - 0x5000_0200);
    }
    assert_eq!(seen, [0, 4, 2, 6, 1, 5, 3, 7, 0]);
}

#[test]
fn direct_addressing_uses_dp_low_16_bits() {
    let (mut cpu, mut bus) = machine();
    bus.load(0x0012_3456, &[77]);
    cpu.r[DP as usize] = 0xFFFF_0012; // only DP[15:0] counts
    exec1(&mut cpu, &mut bus, gen(Op::LDI, Src::Direct(0x3456), R0));
    assert_eq!(cpu.reg(R0), 77);
    assert_eq!(cpu.direct_address(0x3456), 0x0012_3456);
}

#[test]
fn type2_triadic_displacement() {
    // ADDI3 *+AR0(3), R1, R2 — the type-2 5-bit unsigned displacement, no AR update.
    let (mut cpu, mut bus) = marked();
    cpu.r[AR0 as usize] = 0x10;
    cpu.r[R1 as usize] = 1;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, reg(R1), sind(0, 0, 3), R2));
    assert_eq!((cpu.reg(R2), cpu.reg(AR0)), (0x5000_0013 + 1, 0x10));
}

#[test]
fn triadic_same_ar_first_operand_update_wins() {
    // ADDI3 *AR0++(1), *AR0++(1), R0 (both operands through AR0): both addresses from
    // AR0 = 0x20 (so both read 0x20) and AR0 ends at 0x21 — one update, the first
    // operand's (reference gotcha 18, MAME INDIRECT_1_DEF).
    let (mut cpu, mut bus) = marked();
    cpu.r[AR0 as usize] = 0x20;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, sind(4, 0, 1), sind(4, 0, 1), R0));
    assert_eq!(cpu.reg(R0), 2 * (0x5000_0020u32));
    assert_eq!(cpu.reg(AR0), 0x21);
    // Different modes on the same AR: src1 *AR0++(1), src2 *AR0--(IR0) (IR0 = 4): both
    // read 0x21; AR0 ← 0x22 (src1's update kept).
    cpu.r[IR0 as usize] = 4;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, sind(4, 0, 1), sind(0x0D, 0, 0), R0));
    assert_eq!(cpu.reg(AR0), 0x22);
}

#[test]
fn memory_operand_updates_before_register_read() {
    // ADDI3 AR0, *AR0++(1), R0 … here src1 = register AR0, src2 = *AR0++(1): the memory
    // operand is formed first, so the register operand reads the updated AR0 (MAME
    // `*_regind` order).
    let (mut cpu, mut bus) = marked();
    cpu.r[AR0 as usize] = 0x30;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, reg(AR0), sind(4, 0, 1), R0));
    assert_eq!(cpu.reg(R0), 0x31 + 0x5000_0030);
}

#[test]
fn ldi_lda_ldpk_ldhi() {
    let (mut cpu, mut bus) = machine();
    // LDI: N, Z from the value; V, UF cleared; C kept.
    cpu.r[ST as usize] = V | UF | C;
    exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(0x8000_0000), R3));
    assert_eq!((cpu.reg(R3), flags(&cpu)), (0x8000_0000, N | C));
    exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(0), R3));
    assert_eq!(flags(&cpu), Z | C);
    // LDI into an AR: no flags.
    exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(0x8000_0000), AR1));
    assert_eq!(flags(&cpu), Z | C);
    // LDA (C4x): address register ← src, no flags even with SET_COND.
    cpu.r[ST as usize] = SET_COND;
    exec1(&mut cpu, &mut bus, gen(Op::LDA, imm(0xFFFF_FFFF), SP));
    assert_eq!((cpu.reg(SP), flags(&cpu)), (0xFFFF_FFFF, 0));
    // LDPK: DP ← 16-bit immediate.
    exec1(&mut cpu, &mut bus, gen(Op::LDPK, imm(0x1234), DP));
    assert_eq!(cpu.reg(DP), 0x1234);
    // LDHI: the decoder already shifted the immediate into bits 31-16.
    cpu.r[ST as usize] = 0;
    exec1(&mut cpu, &mut bus, gen(Op::LDHI, imm(0xABCD_0000), R1));
    assert_eq!((cpu.reg(R1), flags(&cpu)), (0xABCD_0000, N));
}

#[test]
fn ldicond_reads_and_updates_whatever_the_condition() {
    let (mut cpu, mut bus) = marked();
    cpu.r[AR0 as usize] = 0x40;
    cpu.r[R0 as usize] = 7;
    cpu.r[ST as usize] = Z; // EQ true, NE false
    let ld = |cond| Instr::CondLoad { op: Op::LDIcond, cond: Cond(cond), src: sind(4, 0, 1), dst: R0 };
    // LDINE *AR0++(1), R0 with Z = 1: not loaded, but the read and AR0++ happen; no flags.
    let out = exec1(&mut cpu, &mut bus, ld(0x06));
    assert_eq!((cpu.reg(R0), cpu.reg(AR0), flags(&cpu)), (7, 0x41, Z));
    assert_eq!(out.n_reads, 1);
    // LDIEQ: loaded (0x5000_0041, N-like value) and still no flags.
    exec1(&mut cpu, &mut bus, ld(0x05));
    assert_eq!((cpu.reg(R0), cpu.reg(AR0), flags(&cpu)), (0x5000_0041, 0x42, Z));
}

#[test]
fn partial_word_loads() {
    // src = 0x80C1E2F3: bytes 0..3 = F3, E2, C1, 80; halves 0, 1 = E2F3, 80C1.
    let run = |op: Op, dst0: u32| {
        let (mut cpu, mut bus) = machine();
        cpu.r[R0 as usize] = dst0;
        exec1(&mut cpu, &mut bus, gen(op, imm(0x80C1_E2F3), R0));
        (cpu.reg(R0), flags(&cpu))
    };
    assert_eq!(run(Op::LB0, 0), (0xFFFF_FFF3, N));
    assert_eq!(run(Op::LB1, 0), (0xFFFF_FFE2, N));
    assert_eq!(run(Op::LB2, 0), (0xFFFF_FFC1, N));
    assert_eq!(run(Op::LB3, 0), (0xFFFF_FF80, N));
    assert_eq!(run(Op::LBU0, 0), (0xF3, 0));
    assert_eq!(run(Op::LBU3, 0), (0x80, 0));
    assert_eq!(run(Op::LH0, 0), (0xFFFF_E2F3, N));
    assert_eq!(run(Op::LH1, 0), (0xFFFF_80C1, N));
    assert_eq!(run(Op::LHU0, 0), (0xE2F3, 0));
    assert_eq!(run(Op::LHU1, 0), (0x80C1, 0));
    // byte 1 of 0x00000000 → 0: Z.
    let (mut cpu, mut bus) = machine();
    exec1(&mut cpu, &mut bus, gen(Op::LBU1, imm(0xFF), R0));
    assert_eq!((cpu.reg(R0), flags(&cpu)), (0, Z));
    // Merge / shifted loads into dst = 0x11223344 from src = 0xAABBCCDD.
    let m = |op: Op| {
        let (mut cpu, mut bus) = machine();
        cpu.r[R0 as usize] = 0x1122_3344;
        exec1(&mut cpu, &mut bus, gen(op, imm(0xAABB_CCDD), R0));
        cpu.reg(R0)
    };
    // LWLct: low ct+1 bytes of src → top ct+1 bytes of dst.
    assert_eq!(m(Op::LWL0), 0xDD22_3344);
    assert_eq!(m(Op::LWL1), 0xCCDD_3344);
    assert_eq!(m(Op::LWL2), 0xBBCC_DD44);
    assert_eq!(m(Op::LWL3), 0xAABB_CCDD);
    // LWRct: top 4−ct bytes of src → bottom of dst.
    assert_eq!(m(Op::LWR0), 0xAABB_CCDD);
    assert_eq!(m(Op::LWR1), 0x11AA_BBCC);
    assert_eq!(m(Op::LWR2), 0x1122_AABB);
    assert_eq!(m(Op::LWR3), 0x1122_33AA);
    // MBct: src byte 0 → dst byte ct.
    assert_eq!(m(Op::MB0), 0x1122_33DD);
    assert_eq!(m(Op::MB1), 0x1122_DD44);
    assert_eq!(m(Op::MB2), 0x11DD_3344);
    assert_eq!(m(Op::MB3), 0xDD22_3344);
    // MHct: src half 0 → dst half ct.
    assert_eq!(m(Op::MH0), 0x1122_CCDD);
    assert_eq!(m(Op::MH1), 0xCCDD_3344);
}

#[test]
fn stores() {
    let (mut cpu, mut bus) = machine();
    cpu.r[R1 as usize] = 0xDEAD_BEEF;
    cpu.r[AR0 as usize] = 0x300;
    cpu.r[ST as usize] = N | Z;
    // STI R1, *AR0++(1): write 0x300, AR0 → 0x301; flags untouched.
    let out = exec1(&mut cpu, &mut bus, Instr::Store { op: Op::STI, src: R1, dst: sind(4, 0, 1) });
    assert_eq!(out.writes(), &[Access { addr: 0x300, value: 0xDEAD_BEEF }]);
    assert_eq!((cpu.reg(AR0), flags(&cpu)), (0x301, N | Z));
    // STII: same data movement.
    exec1(&mut cpu, &mut bus, Instr::Store { op: Op::STII, src: R1, dst: Src::Direct(0x10) });
    assert_eq!(bus.peek(0x10), 0xDEAD_BEEF);
    // STIK −1, @0x11 (imm already sign-extended by the decoder).
    exec1(&mut cpu, &mut bus, Instr::StoreImm { imm: 0xFFFF_FFFF, dst: Src::Direct(0x11) });
    assert_eq!(bus.peek(0x11), 0xFFFF_FFFF);
    // LDII / SIGI: loads as LDI (flags N Z).
    exec1(&mut cpu, &mut bus, gen(Op::LDII, Src::Direct(0x11), R2));
    assert_eq!((cpu.reg(R2), flags(&cpu)), (0xFFFF_FFFF, N));
}

#[test]
fn stack_push_pop() {
    // Push pre-increments SP, pop post-decrements (reference §7.4).
    let (mut cpu, mut bus) = machine();
    cpu.r[SP as usize] = 0x1000;
    cpu.r[R0 as usize] = 0x1234_5678;
    let out = exec1(&mut cpu, &mut bus, gen(Op::PUSH, reg(R0), R0));
    assert_eq!(out.writes(), &[Access { addr: 0x1001, value: 0x1234_5678 }]);
    assert_eq!(cpu.reg(SP), 0x1001);
    cpu.r[ST as usize] = Z | V;
    let out = exec1(&mut cpu, &mut bus, gen(Op::POP, reg(R1), R1));
    assert_eq!(out.reads(), &[Access { addr: 0x1001, value: 0x1234_5678 }]);
    // POP R1: value, SP back, flags as LDI (N = 0, Z = 0, V = 0).
    assert_eq!((cpu.reg(R1), cpu.reg(SP), flags(&cpu)), (0x1234_5678, 0x1000, 0));
    // POP into an AR: no flags.
    exec1(&mut cpu, &mut bus, gen(Op::PUSH, reg(R0), R0));
    cpu.r[ST as usize] = Z;
    exec1(&mut cpu, &mut bus, gen(Op::POP, reg(AR3), AR3));
    assert_eq!(flags(&cpu), Z);
}

#[test]
fn st_write_cannot_set_rm_while_rc_is_0_or_minus_1() {
    // "the RM bit cannot be set to 1 if the RC register is 0 or –1" (C4x guide p.7-8).
    let (mut cpu, mut bus) = machine();
    for rc in [0u32, 0xFFFF_FFFF] {
        cpu.r[RC as usize] = rc;
        exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(RM | C), ST));
        assert_eq!(cpu.reg(ST), C, "rc={rc:x}");
    }
    cpu.r[RC as usize] = 5;
    exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(RM | C), ST));
    assert_eq!(cpu.reg(ST), RM | C);
    // Reserved ST bits 31-16 are not kept.
    exec1(&mut cpu, &mut bus, gen(Op::LDI, imm(0xFFFF_0000), ST));
    assert_eq!(cpu.reg(ST), 0);
}

#[test]
fn nop_with_indirect_updates_ar_without_access() {
    let (mut cpu, mut bus) = machine();
    cpu.r[AR0 as usize] = 5;
    let out = exec1(&mut cpu, &mut bus, gen(Op::NOP, sind(4, 0, 2), 0)); // NOP *AR0++(2)
    assert_eq!((cpu.reg(AR0), out.n_reads, out.n_writes), (7, 0, 0));
}

#[test]
fn iack_reads_its_operand_address() {
    struct Spy(FlatBus, Vec<u32>);
    impl Bus for Spy {
        fn read(&mut self, a: u32) -> Result<u32, c40_emulator::bus::BusError> {
            self.0.read(a)
        }
        fn write(&mut self, a: u32, v: u32) -> Result<(), c40_emulator::bus::BusError> {
            self.0.write(a, v)
        }
        fn iack(&mut self, a: u32) -> Result<(), c40_emulator::bus::BusError> {
            self.1.push(a);
            Ok(())
        }
    }
    let mut cpu = c40_emulator::cpu::Cpu::new();
    let mut bus = Spy(FlatBus::new(), vec![]);
    cpu.r[DP as usize] = 0x80;
    let out = cpu.step_instr(&mut bus, 0, gen(Op::IACK, Src::Direct(4), 0));
    assert_eq!(out.fault(), None);
    assert_eq!(bus.1, [0x0080_0004]);
}

#[test]
fn ldep_ldpe() {
    let (mut cpu, mut bus) = machine();
    cpu.r[R0 as usize] = 0x2FF800;
    exec1(&mut cpu, &mut bus, Instr::Ldpe { src: R0, ex: 0 }); // LDPE R0, IVTP
    cpu.r[AR0 as usize] = 0x400;
    exec1(&mut cpu, &mut bus, Instr::Ldpe { src: AR0, ex: 1 }); // LDPE AR0, TVTP
    assert_eq!((cpu.ivtp, cpu.tvtp), (0x2FF800, 0x400));
    exec1(&mut cpu, &mut bus, Instr::Ldep { ex: 1, dst: R4 }); // LDEP TVTP, R4
    exec1(&mut cpu, &mut bus, Instr::Ldep { ex: 0, dst: R7 });
    assert_eq!((cpu.reg(R4), cpu.reg(R7), flags(&cpu)), (0x400, 0x2FF800, 0));
}

#[test]
fn bus_errors_are_faults() {
    let mut cpu = c40_emulator::cpu::Cpu::new();
    let mut bus = FlatBus::strict();
    bus.map(0, 0x100);
    cpu.r[AR0 as usize] = 0x5000;
    let out = cpu.step_instr(&mut bus, 0x1234, gen(Op::LDI, sind(0x18, 0, 0), R0));
    assert_eq!(out.fault(), Some(Fault::Bus { pc: 0, addr: 0x5000, write: false }));
    assert_eq!(cpu.pc, 0, "PC stays on the faulting instruction");
    let out = cpu.step_instr(&mut bus, 0, Instr::Store { op: Op::STI, src: R0, dst: sind(0x18, 0, 0) });
    assert_eq!(out.fault(), Some(Fault::Bus { pc: 0, addr: 0x5000, write: true }));
    // Fetch from unmapped program memory.
    cpu.pc = 0x9000;
    assert_eq!(cpu.step(&mut bus).fault(), Some(Fault::Bus { pc: 0x9000, addr: 0x9000, write: false }));
}
