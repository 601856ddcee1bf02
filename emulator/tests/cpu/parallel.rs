//! Parallel instructions (reference §4.4, gotchas 17-18): all sources read before any
//! write; operand roles (the register operand of `op3 ∥ st` is the second operand: SUBI3
//! gives memory − register, ASH3 shifts the memory operand by the register count — MAME
//! `subi3sti`, `ash3sti`); which AR update survives when two operands use the same AR.
use crate::common;
use c40_emulator::isa::{Ind, Instr, Op, PSrc, Src};
use common::*;

/// Memory 0x10 = 1, 0x11 = 0x80000000, 0x12 = 5; AR0 = 0x10, AR1 = 0x20.
fn setup() -> (c40_emulator::cpu::Cpu, c40_emulator::bus::FlatBus) {
    let (mut cpu, mut bus) = machine();
    bus.load(0x10, &[1, 0x8000_0000, 5]);
    cpu.r[AR0 as usize] = 0x10;
    cpu.r[AR1 as usize] = 0x20;
    (cpu, bus)
}

fn pst(op: Op, src1: Option<u8>, dst1: u8) -> Instr {
    // OP *AR0, [src1,] dst1 ∥ STI R3, *AR1
    Instr::ParStore { op, src1, src2: at(0), dst1, st_op: Op::STI, src3: R3, dst2: at(1) }
}

#[test]
fn op_and_store() {
    let run = |op: Op, r1: u32| {
        let (mut cpu, mut bus) = setup();
        cpu.r[R1 as usize] = r1;
        cpu.r[R3 as usize] = 0xAAAA;
        let out = exec1(&mut cpu, &mut bus, pst(op, Some(R1), R2));
        assert_eq!(bus.peek(0x20), 0xAAAA);
        assert_eq!((out.n_reads, out.n_writes), (1, 1));
        (cpu.reg(R2), flags(&cpu))
    };
    // mem (1) OP R1:
    assert_eq!(run(Op::ADDI3, 0xFFFF_FFFF), (0, Z | C)); // 1 + (−1)
    assert_eq!(run(Op::SUBI3, 3), (0xFFFF_FFFE, N | C)); // 1 − 3 (memory − register)
    assert_eq!(run(Op::MPYI3, 7), (7, 0));
    assert_eq!(run(Op::AND3, 3), (1, 0));
    assert_eq!(run(Op::OR3, 6), (7, 0));
    assert_eq!(run(Op::XOR3, 1), (0, Z));
    assert_eq!(run(Op::ASH3, 4), (16, 0)); // 1 << 4 (count in the register)
    assert_eq!(run(Op::LSH3, (-1i32) as u32), (0, Z | C)); // 1 >> 1, bit 0 out
    // Unary ops on the memory operand.
    let un = |op: Op| {
        let (mut cpu, mut bus) = setup();
        exec1(&mut cpu, &mut bus, pst(op, None, R2));
        (cpu.reg(R2), flags(&cpu))
    };
    assert_eq!(un(Op::NEGI), (0xFFFF_FFFF, N | C));
    assert_eq!(un(Op::NOT), (0xFFFF_FFFE, N));
    assert_eq!(un(Op::ABSI), (1, 0));
    // LDI ∥ STI: no flags.
    let (mut cpu, mut bus) = setup();
    cpu.r[ST as usize] = Z;
    exec1(&mut cpu, &mut bus, pst(Op::LDI, None, R2));
    assert_eq!((cpu.reg(R2), flags(&cpu)), (1, Z));
}

#[test]
fn store_reads_the_register_before_the_op_writes_it() {
    // ADDI3 *AR0, R1, R3 ∥ STI R3, *AR1: the store takes R3's old value.
    let (mut cpu, mut bus) = setup();
    cpu.r[R1 as usize] = 10;
    cpu.r[R3 as usize] = 0x77;
    exec1(&mut cpu, &mut bus, pst(Op::ADDI3, Some(R1), R3));
    assert_eq!((cpu.reg(R3), bus.peek(0x20)), (11, 0x77));
    // Store to the address being read: the read sees the old memory.
    let (mut cpu, mut bus) = setup();
    cpu.r[R3 as usize] = 0x99;
    let i = Instr::ParStore { op: Op::LDI, src1: None, src2: at(0), dst1: R2, st_op: Op::STI, src3: R3, dst2: at(0) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.reg(R2), bus.peek(0x10)), (1, 0x99));
}

#[test]
fn op_store_same_ar() {
    // LDI *AR0++(1), R2 ∥ STI R3, *AR0--(IR0), IR0 = 5: both addresses from AR0 = 0x10;
    // the read operand (bits 7-0, decoded first) keeps its update → AR0 = 0x11.
    let (mut cpu, mut bus) = setup();
    cpu.r[IR0 as usize] = 5;
    cpu.r[R3 as usize] = 0x55;
    let i = Instr::ParStore { op: Op::LDI, src1: None, src2: postinc(0), dst1: R2, st_op: Op::STI, src3: R3, dst2: ind(0x0D, 0, 0) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.reg(R2), bus.peek(0x10), cpu.reg(AR0)), (1, 0x55, 0x11));
}

#[test]
fn load_load_and_store_store() {
    // LDI *AR0, R1 ∥ LDI *AR1, R2
    let (mut cpu, mut bus) = setup();
    bus.load(0x20, &[9]);
    let o = exec1(&mut cpu, &mut bus, Instr::ParLoad { op: Op::LDI, src_a: at(0), dst_a: R1, src_b: at(1), dst_b: R2 });
    assert_eq!((cpu.reg(R1), cpu.reg(R2), o.n_reads), (1, 9, 2));
    // Same AR: A *AR0++(1), B *AR0++(IR0) (IR0 = 4): both read 0x10; B (bits 15-8,
    // decoded first) keeps its update → AR0 = 0x14 (MAME `ldildi`).
    let (mut cpu, mut bus) = setup();
    cpu.r[IR0 as usize] = 4;
    exec1(&mut cpu, &mut bus, Instr::ParLoad { op: Op::LDI, src_a: postinc(0), dst_a: R1, src_b: ind(0x0C, 0, 0), dst_b: R2 });
    assert_eq!((cpu.reg(R1), cpu.reg(R2), cpu.reg(AR0)), (1, 1, 0x14));
    // Same destination: A is written last and remains.
    let (mut cpu, mut bus) = setup();
    bus.load(0x20, &[9]);
    exec1(&mut cpu, &mut bus, Instr::ParLoad { op: Op::LDI, src_a: at(0), dst_a: R1, src_b: at(1), dst_b: R1 });
    assert_eq!(cpu.reg(R1), 1);
    // STI R1, *AR0 ∥ STI R2, *AR1; then both to one address: A remains.
    let (mut cpu, mut bus) = setup();
    cpu.r[R1 as usize] = 0x11;
    cpu.r[R2 as usize] = 0x22;
    let o = exec1(&mut cpu, &mut bus, Instr::ParStore2 { op: Op::STI, src_a: R1, dst_a: at(0), src_b: R2, dst_b: at(1) });
    assert_eq!((bus.peek(0x10), bus.peek(0x20), o.n_writes), (0x11, 0x22, 2));
    exec1(&mut cpu, &mut bus, Instr::ParStore2 { op: Op::STI, src_a: R1, dst_a: at(1), src_b: R2, dst_b: at(1) });
    assert_eq!(bus.peek(0x20), 0x11);
}

fn imac(add_op: Op, ma: PSrc, mb: PSrc, aa: PSrc, ab: PSrc) -> Instr {
    Instr::ParMpy { op: Op::MPYI3, add_op, ma, mb, aa, ab, d1: R1, d2: R3 }
}

#[test]
fn mpyi3_with_addi3_subi3() {
    // P=0 shape: MPYI3 *AR0(=1)… use 0x12 (5) × 0x10 (1)… AR0 → 0x12, AR1 → 0x10.
    let (mut cpu, mut bus) = setup();
    cpu.r[AR0 as usize] = 0x12;
    cpu.r[AR1 as usize] = 0x12;
    cpu.r[R5 as usize] = 10;
    cpu.r[R6 as usize] = 3;
    // d1 = 5 × 5 = 25; d2 = ab + aa = 3 + 10 = 13.
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(at(0)), pind(at(1)), preg(R5), preg(R6)));
    assert_eq!((cpu.reg(R1), cpu.reg(R3), flags(&cpu)), (25, 13, 0));
    // SUBI3: ab − aa = 3 − 10 = −7: the add/sub's flags (N, C).
    exec1(&mut cpu, &mut bus, imac(Op::SUBI3, pind(at(0)), pind(at(1)), preg(R5), preg(R6)));
    assert_eq!((cpu.reg(R3), flags(&cpu)), ((-7i32) as u32, N | C));
    // The multiply's overflow latches LV even though the add's V ends clear.
    let (mut cpu, mut bus) = setup();
    bus.load(0x30, &[0x1_0000]);
    cpu.r[AR0 as usize] = 0x30;
    cpu.r[AR1 as usize] = 0x30;
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(at(0)), pind(at(1)), preg(R5), preg(R6)));
    assert_eq!((cpu.reg(R1), flags(&cpu) & (V | LV)), (0, LV));
}

#[test]
fn mpy_add_same_ar_src3_update_wins() {
    // P=0 decodes ma = src4 (bits 7-0), mb = src3 (bits 15-8). ma = *AR0++(1),
    // mb = *AR0++(IR0), IR0 = 2: both read 0x10 (= 1); src3's (mb's) update remains:
    // AR0 = 0x12 (MAME mpyaddi_0: INDIRECT_1_DEF on src3).
    let (mut cpu, mut bus) = setup();
    cpu.r[IR0 as usize] = 2;
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(postinc(0)), pind(ind(0x0C, 0, 0)), preg(R5), preg(R6)));
    assert_eq!((cpu.reg(R1), cpu.reg(AR0)), (1, 0x12));
    // P=1 shape (ma = src3 indirect, mb register, aa register, ab = src4 indirect):
    // ma = *AR0++(IR0), ab = *AR0++(1) → src3 = ma keeps its update: AR0 = 0x12 + 2.
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(ind(0x0C, 0, 0)), preg(R5), preg(R6), pind(postinc(0))));
    assert_eq!(cpu.reg(AR0), 0x14);
}

#[test]
fn ovm_saturates_parallel_integer_results() {
    let (mut cpu, mut bus) = setup();
    bus.load(0x30, &[0x7FFF_FFFF, 1]);
    cpu.r[AR0 as usize] = 0x30;
    cpu.r[AR1 as usize] = 0x31;
    cpu.r[ST as usize] = OVM;
    // ADDI3 *AR0, R1, R2 ∥ STI with R1 = 1: 0x7FFFFFFF + 1 saturates.
    cpu.r[R1 as usize] = 1;
    exec1(&mut cpu, &mut bus, pst(Op::ADDI3, Some(R1), R2));
    assert_eq!((cpu.reg(R2), flags(&cpu)), (0x7FFF_FFFF, V | LV));
}

/// The RPTS fast path for MPYF3 ∥ ADDF3/SUBF3 (operands resolved once, registers carried
/// in locals) must give exactly the state single-stepping gives, for every P shape, any
/// register overlap, same or different ARs, and any repeat count.
#[test]
fn rpts_mac_fast_path_matches_single_stepping() {
    let mut seed = 0x1234_5678_9ABC_DEF0u64;
    let mut rnd = move |n: u32| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as u32
    };
    let short_ind = |r: &mut dyn FnMut(u32) -> u32| {
        let mode = [0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08, 0x0C, 0x0E, 0x10, 0x14, 0x18, 0x19]
            [r(15) as usize];
        ind(mode, r(3) as u8, if mode < 8 { 1 } else { 0 })
    };
    let mut tried = 0;
    for _ in 0..400 {
        let i3 = short_ind(&mut rnd);
        let i4 = short_ind(&mut rnd);
        let (r1, r2) = (rnd(8) as u8, rnd(8) as u8);
        let (p3, p4) = (pind(i3), pind(i4));
        let (s1, s2) = (preg(r1), preg(r2));
        // The decoder's four shapes ([ma, mb, aa, ab]).
        let [ma, mb, aa, ab] = match rnd(4) {
            0 => [p4, p3, s2, s1],
            1 => [p3, s1, s2, p4],
            2 => [s2, s1, p4, p3],
            _ => [p3, s1, p4, s2],
        };
        let add_op = if rnd(2) == 0 { Op::ADDF3 } else { Op::SUBF3 };
        let mac = Instr::ParMpy { op: Op::MPYF3, add_op, ma, mb, aa, ab, d1: rnd(2) as u8, d2: 2 + rnd(2) as u8 };
        let count = rnd(12);
        let prog = [gen(Op::RPTS, imm(count), RC), mac, br(Op::BR, 0, 2)];
        let mut words = Vec::new();
        let mut ok = true;
        for (a, i) in prog.iter().enumerate() {
            match c40_emulator::encode::encode(i, a as u32) {
                Ok(w) => words.push(w),
                Err(_) => ok = false,
            }
        }
        if !ok {
            continue;
        }
        tried += 1;
        let (mut a, mut bus_a) = machine();
        bus_a.load(0, &words);
        // Data: small floats around the ARs; ARs, IR0/IR1, BK and R0–R7 random.
        for k in 0..0x200u32 {
            bus_a.load(0x800 + k, &[F40w(rnd(0x40) as i8 - 0x20, rnd(u32::MAX))]);
        }
        for r in 0..8 {
            a.r[AR0 as usize + r] = 0x900 + rnd(0x40);
            let e = rnd(8) as i8 - 4;
            a.set_ext(r as u8, c40_emulator::float::F40 { exp: e, man: rnd(u32::MAX) });
        }
        a.r[IR0 as usize] = rnd(5);
        a.r[IR1 as usize] = rnd(5);
        a.r[BK as usize] = 1 + rnd(16);
        a.r[ST as usize] = rnd(0x80);
        let (mut b, mut bus_b) = (a.clone(), c40_emulator::bus::FlatBus::new());
        for k in 0..0xC00u32 {
            bus_b.load(k, &[bus_a.peek(k)]);
        }
        let stop = a.run(&mut bus_a, 1000);
        assert_eq!(stop, c40_emulator::cpu::StopReason::Halt { pc: 2 });
        while b.pc != 2 {
            assert_eq!(b.step(&mut bus_b).fault(), None);
        }
        b.step(&mut bus_b); // the BR $ the run also executed
        assert_eq!((a.r, a.exp), (b.r, b.exp), "{mac:?} ×{}", count + 1);
        assert_eq!((a.pc, a.cycles, a.instructions), (b.pc, b.cycles, b.instructions));
    }
    assert!(tried > 100, "only {tried} encodable cases");
}

#[allow(non_snake_case)]
fn F40w(exp: i8, man: u32) -> u32 {
    c40_emulator::float::F40 { exp, man }.to_single()
}

// ---------------------------------------------------------------------------------------
// Issue #17: the manual's rules for two operands through the same AR.
//
// TMS320C3x User's Guide (SPRU031; the C4x shares these encodings), §13.4.2 p. 13-24 (PDF
// page 482), 3-operand instructions: "If the src1 and src2 fields both modify the same
// auxiliary register, both addresses are correctly generated. However, only the value
// created by the src1 field is saved in the auxiliary register specified. The assembler
// issues a warning if you specify this condition." §13.4.3 p. 13-26 (PDF page 484), the
// parallel multiply/add forms: the same for src3 (bits 15-8) and src4 (bits 7-0). A mode
// that does not modify its AR creates no value: the other operand's update stays.

/// `*+AR0(1)`: pre-displacement, AR0 unchanged (mod 0).
fn pre(ar: u8) -> Ind {
    ind(0x00, ar, 1)
}

#[test]
fn triadic_both_modify_same_ar_src1_value_saved() {
    // ADDI3 *AR0++(1) [src2], *AR0++(IR0) [src1], R2 with IR0 = 2: both addresses are
    // AR0 = 0x10 (1 + 1), AR0 ends at 0x12 (src1's value).
    let (mut cpu, mut bus) = setup();
    cpu.r[IR0 as usize] = 2;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, Src::Ind(ind(0x0C, 0, 0)), Src::Ind(postinc(0)), R2));
    assert_eq!((cpu.reg(R2), cpu.reg(AR0)), (2, 0x12));
}

#[test]
fn triadic_one_modifies_its_update_is_kept() {
    // src2 = *AR0++(1) modifies, src1 = *+AR0(1) does not: 0x10 (1) + 0x11 (0x80000000),
    // AR0 → 0x11 (issue #17: the non-modifying operand used to write 0x10 back).
    let (mut cpu, mut bus) = setup();
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, Src::Ind(pre(0)), Src::Ind(postinc(0)), R2));
    assert_eq!((cpu.reg(R2), cpu.reg(AR0)), (0x8000_0001, 0x11));
    // The other way round: src1 modifies (*AR0--(1)), src2 = *AR0 does not.
    let (mut cpu, mut bus) = setup();
    cpu.r[AR0 as usize] = 0x12;
    exec1(&mut cpu, &mut bus, tri(Op::ADDI3, Src::Ind(ind(0x05, 0, 1)), Src::Ind(at(0)), R2));
    assert_eq!((cpu.reg(R2), cpu.reg(AR0)), (10, 0x11));
}

#[test]
fn ldf_ldf_post_increment_with_pre_displacement_keeps_the_increment() {
    // LDF *AR0++,R2 || LDF *+AR0,R3 — the example. The first half is A (bits 7-0,
    // dst bits 24-22), the second B (bits 15-8). R2 ← [0x10], R3 ← [0x11], AR0 → 0x11.
    let (mut cpu, mut bus) = setup();
    bus.load(0x10, &[0x0100_0000, 0x0200_0000]); // C4x floats 2.0 and 4.0
    exec1(&mut cpu, &mut bus, Instr::ParLoad { op: Op::LDF, src_a: postinc(0), dst_a: R2, src_b: pre(0), dst_b: R3 });
    assert_eq!((cpu.exp[R2 as usize], cpu.exp[R3 as usize], cpu.reg(AR0)), (1, 2, 0x11));
    // Swapped halves: the modifying operand is now B.
    let (mut cpu, mut bus) = setup();
    exec1(&mut cpu, &mut bus, Instr::ParLoad { op: Op::LDI, src_a: pre(0), dst_a: R2, src_b: postinc(0), dst_b: R3 });
    assert_eq!((cpu.reg(R2), cpu.reg(R3), cpu.reg(AR0)), (0x8000_0000, 1, 0x11));
}

#[test]
fn mpy_add_one_operand_modifies_its_update_is_kept() {
    // MPYI3 *AR0++(1), *+AR0(1), R1 || ADDI3 R5, R6, R3 (P=0: ma = src4, mb = src3).
    // src3 = *+AR0(1) (0x11 = 0x80000000) does not modify, src4 = *AR0++(1) (0x10 = 1)
    // does: product 0x80000000, AR0 → 0x11 (was left at 0x10 before the fix).
    let (mut cpu, mut bus) = setup();
    cpu.r[R5 as usize] = 2;
    cpu.r[R6 as usize] = 3;
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(postinc(0)), pind(pre(0)), preg(R5), preg(R6)));
    assert_eq!((cpu.reg(R1), cpu.reg(R3), cpu.reg(AR0)), (0x8000_0000, 5, 0x11));
    // src3 modifies (*AR0++(IR0), IR0 = 2), src4 = *AR0 does not: AR0 0x11 → 0x13.
    cpu.r[IR0 as usize] = 2;
    exec1(&mut cpu, &mut bus, imac(Op::ADDI3, pind(at(0)), pind(ind(0x0C, 0, 0)), preg(R5), preg(R6)));
    assert_eq!(cpu.reg(AR0), 0x13);
}

#[test]
fn op_store_one_operand_modifies_its_update_is_kept() {
    // LDI *+AR0(1), R2 || STI R3, *AR0++(1): the read does not modify, the store does:
    // R2 ← [0x11], [0x10] ← R3, AR0 → 0x11.
    let (mut cpu, mut bus) = setup();
    cpu.r[R3 as usize] = 0x66;
    let i = Instr::ParStore { op: Op::LDI, src1: None, src2: pre(0), dst1: R2, st_op: Op::STI, src3: R3, dst2: postinc(0) };
    exec1(&mut cpu, &mut bus, i);
    assert_eq!((cpu.reg(R2), bus.peek(0x10), cpu.reg(AR0)), (0x8000_0000, 0x66, 0x11));
    // STI R1, *AR0++(1) || STI R2, *+AR0(1): [0x10] ← R1, [0x11] ← R2, AR0 → 0x11.
    let (mut cpu, mut bus) = setup();
    cpu.r[R1 as usize] = 0x11;
    cpu.r[R2 as usize] = 0x22;
    exec1(&mut cpu, &mut bus, Instr::ParStore2 { op: Op::STI, src_a: R1, dst_a: postinc(0), src_b: R2, dst_b: pre(0) });
    assert_eq!((bus.peek(0x10), bus.peek(0x11), cpu.reg(AR0)), (0x11, 0x22, 0x11));
}

