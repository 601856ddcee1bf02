//! Conditions, branches (standard, delayed, annulled), DBcond, calls, returns, traps,
//! link-and-jump, repeat modes, IDLE/SWI and the run loop's stop reasons (reference §4.5,
//! §6, §7.7, §7.8). Traces are the PCs of the executed steps.
use crate::common;
use c40_emulator::cpu::{condition, Fault, SequenceFault, StepEvent, StopReason};
use c40_emulator::isa::{Cond, Instr, Op, Target};
use common::*;

#[test]
fn the_twenty_conditions() {
    // Hand truth table (reference §6) for five ST values; order of codes:
    // U LO LS HI HS EQ NE LT LE GT GE (0B) NV V NUF UF NLV LV NLUF LUF ZUF
    let codes = [0u8, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20];
    let rows: [(u32, [u8; 21]); 5] = [
        // ST = 0: HI, HS, NE, GT, GE and all the "not" ones true.
        (0, [1, 0, 0, 1, 1, 0, 1, 0, 0, 1, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 0]),
        // C: LO, LS true; HI, HS false.
        (C, [1, 1, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 0]),
        // Z: LS, EQ, LE, GE, ZUF.
        (Z, [1, 0, 1, 0, 1, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1]),
        // N | V: LT, LE (N alone, V ignored by signed conditions), V.
        (N | V, [1, 0, 0, 1, 1, 0, 1, 1, 1, 0, 0, 0, 0, 1, 1, 0, 1, 0, 1, 0, 0]),
        // UF | LV | LUF: UF, LV, LUF, ZUF.
        (UF | LV | LUF, [1, 0, 0, 1, 1, 0, 1, 0, 0, 1, 1, 0, 1, 0, 0, 1, 0, 1, 0, 1, 1]),
    ];
    for (st, expect) in rows {
        for (k, &code) in codes.iter().enumerate() {
            assert_eq!(condition(Cond(code), st), expect[k] == 1, "st={st:#x} cond={code:#x}");
        }
    }
    // Codes above 0x14 are never true.
    assert!(!condition(Cond(0x15), 0x7F) && !condition(Cond(0x1F), 0));
}

fn addi1(r: u8) -> Instr {
    gen(Op::ADDI, imm(1), r)
}

#[test]
fn standard_branches() {
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::Bcond, 0x05, 10)]); // BZ 10
    cpu.r[ST as usize] = Z;
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, o.branch.map(|b| (b.target, b.taken, b.delayed))), (10, Some((10, true, false))));
    cpu.pc = 0;
    cpu.r[ST as usize] = 0;
    p.step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc, 1);
    // BR and a register target (Bcond U, R7).
    let (mut cpu, mut bus) = machine();
    cpu.r[R7 as usize] = 0x1234;
    let p = Prog::new(0, &[Instr::Branch { op: Op::Bcond, cond: Cond::U, target: Target::Reg(R7) }]);
    p.step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc, 0x1234);
    let p = Prog::new(0x1234, &[br(Op::BR, 0, 0x10)]);
    p.step(&mut cpu, &mut bus);
    assert_eq!(cpu.pc, 0x10);
}

#[test]
fn delayed_branch_runs_three_slots() {
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::BRD, 0, 20), addi1(R0), addi1(R0), addi1(R0), addi1(R1)]);
    let t = p.run(&mut cpu, &mut bus, 4);
    assert_eq!(t, [0, 1, 2, 3]);
    assert_eq!((cpu.pc, cpu.reg(R0), cpu.reg(R1)), (20, 3, 0));
    // BcondD not taken: slots run, then fall through to 4.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::BcondD, 0x05, 20), addi1(R0), addi1(R0), addi1(R0)]);
    p.run(&mut cpu, &mut bus, 4);
    assert_eq!((cpu.pc, cpu.reg(R0)), (4, 3));
}

#[test]
fn annulled_branches() {
    let prog = |op| Prog::new(0, &[br(op, 0x05, 20), addi1(R0), addi1(R0), addi1(R0)]);
    // BZAT taken (Z = 1): slots annulled, PC = 20 right away.
    let (mut cpu, mut bus) = machine();
    cpu.r[ST as usize] = Z;
    prog(Op::BcondAT).step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(R0)), (20, 0));
    // BZAT not taken: slots execute, continue at 4.
    let (mut cpu, mut bus) = machine();
    prog(Op::BcondAT).run(&mut cpu, &mut bus, 4);
    assert_eq!((cpu.pc, cpu.reg(R0)), (4, 3));
    // BZAF taken: slots execute, then 20.
    let (mut cpu, mut bus) = machine();
    cpu.r[ST as usize] = Z;
    prog(Op::BcondAF).run(&mut cpu, &mut bus, 4);
    assert_eq!((cpu.pc, cpu.reg(R0)), (20, 3));
    // BZAF not taken: slots annulled, PC = 4.
    let (mut cpu, mut bus) = machine();
    prog(Op::BcondAF).step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(R0)), (4, 0));
}

#[test]
fn branch_in_delay_slot_faults() {
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::BRD, 0, 20), NOP, br(Op::BR, 0, 30)]);
    p.run(&mut cpu, &mut bus, 2);
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!(o.fault(), Some(Fault::Sequence { pc: 2, word: 0, reason: SequenceFault::BranchInDelaySlot }));
    // RPTS and IDLE count too.
    for bad in [gen(Op::RPTS, imm(1), RC), Instr::Plain { op: Op::IDLE }] {
        let (mut cpu, mut bus) = machine();
        let p = Prog::new(0, &[br(Op::BRD, 0, 20), bad]);
        p.step(&mut cpu, &mut bus);
        assert!(matches!(p.step(&mut cpu, &mut bus).fault(), Some(Fault::Sequence { .. })));
    }
}

#[test]
fn db_loops() {
    // AR0 = 2: the body runs 3 times (DB decrements, branches while AR0 ≥ 0 after the
    // decrement: 1, 0 branch; −1 falls through).
    let (mut cpu, mut bus) = machine();
    cpu.r[AR0 as usize] = 2;
    let db = Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 0, target: Target::Abs(0) };
    let p = Prog::new(0, &[addi1(R0), db]);
    let t = p.run(&mut cpu, &mut bus, 6);
    assert_eq!(t, [0, 1, 0, 1, 0, 1]);
    assert_eq!((cpu.pc, cpu.reg(R0), cpu.reg(AR0)), (2, 3, 0xFFFF_FFFF));
    // Condition false: AR still decremented, no branch.
    let (mut cpu, mut bus) = machine();
    cpu.r[AR1 as usize] = 5;
    let p = Prog::new(0, &[Instr::DecBranch { op: Op::DBcond, cond: Cond(0x05), ar: 1, target: Target::Abs(9) }]);
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(AR1)), (1, 4));
    // DBD: delayed; AR2 = 1 → branch once after three slots.
    let (mut cpu, mut bus) = machine();
    cpu.r[AR2 as usize] = 1;
    let dbd = Instr::DecBranch { op: Op::DBcondD, cond: Cond::U, ar: 2, target: Target::Abs(0) };
    let p = Prog::new(0, &[dbd, addi1(R0), addi1(R0), addi1(R0)]);
    let t = p.run(&mut cpu, &mut bus, 8);
    assert_eq!(t, [0, 1, 2, 3, 0, 1, 2, 3]);
    assert_eq!((cpu.pc, cpu.reg(R0), cpu.reg(AR2)), (4, 6, 0xFFFF_FFFF));
}

#[test]
fn call_and_rets() {
    let (mut cpu, mut bus) = machine();
    cpu.r[SP as usize] = 0x500;
    let mut p = Prog::new(0, &[br(Op::CALL, 0, 10)]);
    p.set(10, Instr::Return { op: Op::RETScond, cond: Cond::U });
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(SP), bus.peek(0x501)), (10, 0x501, 1));
    assert_eq!(o.writes().len(), 1);
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(SP)), (1, 0x500));
    // CALLcond false: no push, fall through. RETScond false: nothing.
    let (mut cpu, mut bus) = machine();
    cpu.r[SP as usize] = 0x500;
    let p = Prog::new(0, &[br(Op::CALLcond, 0x05, 10), Instr::Return { op: Op::RETScond, cond: Cond(0x05) }]);
    p.run(&mut cpu, &mut bus, 2);
    assert_eq!((cpu.pc, cpu.reg(SP)), (2, 0x500));
}

#[test]
fn trap_and_reti() {
    let (mut cpu, mut bus) = machine();
    cpu.tvtp = 0x600;
    bus.load(0x605, &[0x40]);
    cpu.r[SP as usize] = 0x700;
    cpu.r[ST as usize] = GIE | CF | N;
    let mut p = Prog::new(0, &[Instr::Trap { op: Op::TRAPcond, cond: Cond::U, n: 5 }]);
    p.set(0x40, Instr::Return { op: Op::RETIcond, cond: Cond::U });
    p.step(&mut cpu, &mut bus);
    // Pushed 1, vector mem[TVTP + 5]; GIE → PGIE, CF → PCF, GIE ← 0 (flags untouched).
    assert_eq!((cpu.pc, cpu.reg(SP), bus.peek(0x701)), (0x40, 0x701, 1));
    assert_eq!(cpu.reg(ST), PGIE | PCF | CF | N);
    // RETI: PC ← 1; GIE ← PGIE, CF ← PCF.
    cpu.r[ST as usize] &= !CF;
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(SP)), (1, 0x700));
    assert_eq!(cpu.reg(ST), PGIE | PCF | GIE | CF | N);
    // TRAP with a false condition does nothing.
    let (mut cpu, mut bus) = machine();
    cpu.r[ST as usize] = GIE;
    let p = Prog::new(0, &[Instr::Trap { op: Op::TRAPcond, cond: Cond(0x05), n: 1 }]);
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(ST), cpu.reg(SP)), (1, GIE, 0));
}

#[test]
fn laj_links_r11_past_the_slots() {
    let (mut cpu, mut bus) = machine();
    cpu.exp[R11 as usize] = 9;
    let p = Prog::new(0x100, &[br(Op::LAJ, 0, 0x300), addi1(R0), addi1(R0), addi1(R0)]);
    cpu.pc = 0x100;
    let t = p.run(&mut cpu, &mut bus, 4);
    assert_eq!(t, [0x100, 0x101, 0x102, 0x103]);
    // R11 = LAJ address + 4 (an integer write: exponent kept); then the target.
    assert_eq!((cpu.pc, cpu.reg(R11), cpu.exp[R11 as usize], cpu.reg(R0)), (0x300, 0x104, 9, 3));
    // LAJcond false: no link, slots run, continue.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::LAJcond, 0x05, 0x300), NOP, NOP, NOP]);
    p.run(&mut cpu, &mut bus, 4);
    assert_eq!((cpu.pc, cpu.reg(R11)), (4, 0));
    // Return through R11 with a delayed branch (BUD R11).
    let (mut cpu, mut bus) = machine();
    cpu.r[R11 as usize] = 0x104;
    let bud = Instr::Branch { op: Op::BcondD, cond: Cond::U, target: Target::Reg(R11) };
    let p = Prog::new(0, &[bud, NOP, NOP, NOP]);
    p.run(&mut cpu, &mut bus, 4);
    assert_eq!(cpu.pc, 0x104);
}

#[test]
fn lat_links_and_traps_after_the_slots() {
    let (mut cpu, mut bus) = machine();
    cpu.tvtp = 0x800;
    bus.load(0x802, &[0x50]);
    cpu.r[ST as usize] = GIE;
    cpu.r[SP as usize] = 0x900;
    let p = Prog::new(0, &[Instr::Trap { op: Op::LATcond, cond: Cond::U, n: 2 }, addi1(R0), addi1(R0), addi1(R0)]);
    p.run(&mut cpu, &mut bus, 4);
    assert_eq!((cpu.pc, cpu.reg(R11), cpu.reg(R0), cpu.reg(SP)), (0x50, 4, 3, 0x900));
    assert_eq!(cpu.reg(ST), PGIE);
}

#[test]
fn retid_is_delayed() {
    let (mut cpu, mut bus) = machine();
    cpu.r[SP as usize] = 0x10;
    bus.load(0x10, &[0x77]);
    cpu.r[ST as usize] = PGIE;
    let p = Prog::new(0, &[Instr::Return { op: Op::RETIcondD, cond: Cond::U }, addi1(R0), addi1(R0), addi1(R0)]);
    p.step(&mut cpu, &mut bus);
    assert_eq!((cpu.reg(SP), cpu.reg(ST) & GIE), (0xF, GIE));
    p.run(&mut cpu, &mut bus, 3);
    assert_eq!((cpu.pc, cpu.reg(R0)), (0x77, 3));
}

#[test]
fn rpts_repeats_rc_plus_one_times() {
    // RPTS 4: the next instruction runs 5 times, fetched once; RC ends at −1, RM cleared.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[gen(Op::RPTS, imm(4), RC), addi1(R0), addi1(R1)]);
    let t = p.run(&mut cpu, &mut bus, 6);
    assert_eq!(t, [0, 1, 1, 1, 1, 1]);
    assert_eq!((cpu.pc, cpu.reg(R0), cpu.reg(RC), cpu.reg(ST) & RM), (2, 5, 0xFFFF_FFFF, 0));
    assert_eq!((cpu.reg(RS), cpu.reg(RE)), (1, 1));
    // RPTS 0: once.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[gen(Op::RPTS, imm(0), RC), addi1(R0), addi1(R1)]);
    p.run(&mut cpu, &mut bus, 3);
    assert_eq!((cpu.reg(R0), cpu.reg(R1)), (1, 1));
    // RPTS of a branch: fault.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[gen(Op::RPTS, imm(3), RC), br(Op::BR, 0, 0)]);
    p.step(&mut cpu, &mut bus);
    assert!(matches!(p.step(&mut cpu, &mut bus).fault(), Some(Fault::Sequence { reason: SequenceFault::FlowUnderRpts, .. })));
}

#[test]
fn rptb_runs_the_block_rc_plus_one_times() {
    // RC = 2, RPTB 2: block 1..=2 three times, then 3.
    let (mut cpu, mut bus) = machine();
    cpu.r[RC as usize] = 2;
    let p = Prog::new(0, &[br(Op::RPTB, 0, 2), addi1(R0), addi1(R1), addi1(R2)]);
    let t = p.run(&mut cpu, &mut bus, 8);
    assert_eq!(t, [0, 1, 2, 1, 2, 1, 2, 3]);
    assert_eq!((cpu.reg(R0), cpu.reg(R1), cpu.reg(R2)), (3, 3, 1));
    assert_eq!((cpu.reg(RS), cpu.reg(RE), cpu.reg(RC), cpu.reg(ST) & RM), (1, 2, 0xFFFF_FFFF, 0));
    // One-instruction block (RS = RE), RC = 0: once.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[br(Op::RPTB, 0, 1), addi1(R0), addi1(R1)]);
    p.run(&mut cpu, &mut bus, 3);
    assert_eq!((cpu.reg(R0), cpu.reg(R1)), (1, 1));
}

#[test]
fn rptbd_block_starts_after_the_slots() {
    // RPTBD 5: slots 1–3 run once, the block 4..=5 runs RC+1 = 2 times.
    let (mut cpu, mut bus) = machine();
    cpu.r[RC as usize] = 1;
    let p = Prog::new(0, &[br(Op::RPTBD, 0, 5), addi1(R0), addi1(R0), addi1(R0), addi1(R1), addi1(R2), addi1(R3)]);
    let t = p.run(&mut cpu, &mut bus, 9);
    assert_eq!(t, [0, 1, 2, 3, 4, 5, 4, 5, 6]);
    assert_eq!((cpu.reg(R0), cpu.reg(R1), cpu.reg(R2), cpu.reg(RS)), (3, 2, 2, 4));
}

#[test]
fn idle_and_swi() {
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[Instr::Plain { op: Op::IDLE }]);
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!((o.event, cpu.pc, cpu.is_idle(), cpu.reg(ST) & GIE), (StepEvent::Executed, 1, true, GIE));
    // Nothing pending: the next step reports Idle and executes nothing.
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!((o.event, cpu.pc, cpu.instructions), (StepEvent::Idle, 1, 1));
    // SWI stops with PC on it.
    let (mut cpu, mut bus) = machine();
    let p = Prog::new(0, &[Instr::Plain { op: Op::SWI }]);
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Swi);
    assert_eq!(cpu.pc, 0);
}

#[test]
fn run_stop_reasons() {
    // Real words through fetch/decode: LDI 5,R0 ; BR $  → Halt at 1.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &[gen(Op::LDI, imm(5), R0), br(Op::BR, 0, 1)]);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 1 });
    assert_eq!((cpu.reg(R0), cpu.instructions), (5, 2));
    // B $ (Bcond U) halts too; a conditional one does not.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &[br(Op::Bcond, 0, 0)]);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 0 });
    let (mut cpu, mut bus) = machine();
    cpu.r[ST as usize] = Z;
    load_words(&mut bus, 0, &[br(Op::Bcond, 5, 0)]);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Limit);
    assert_eq!(cpu.instructions, 100);
    // IDLE with nothing pending.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &[NOP, Instr::Plain { op: Op::IDLE }]);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Idle { pc: 2 });
    // SWI.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &[Instr::Plain { op: Op::SWI }]);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Swi { pc: 0 });
    // Illegal word.
    let (mut cpu, mut bus) = machine();
    bus.load(0, &[0xFFFF_FFFF]);
    assert!(matches!(cpu.run(&mut bus, 100), StopReason::Fault(Fault::Illegal { pc: 0, word: 0xFFFF_FFFF, .. })));
}

#[test]
fn self_modifying_code_is_seen() {
    // 0: STI R1, @2 (DP = 0) overwrites the instruction at 2 before it runs; the decode
    // cache entry for 2 (filled by a first pass) is revalidated against the new word.
    let (mut cpu, mut bus) = machine();
    let ldi7 = c40_emulator::encode::encode(&gen(Op::LDI, imm(7), R0), 2).unwrap();
    load_words(&mut bus, 0, &[NOP, NOP, gen(Op::LDI, imm(1), R0), br(Op::BR, 0, 3)]);
    assert_eq!(cpu.run(&mut bus, 10), StopReason::Halt { pc: 3 });
    assert_eq!(cpu.reg(R0), 1);
    cpu.pc = 0;
    cpu.r[R1 as usize] = ldi7;
    load_words(&mut bus, 0, &[Instr::Store { op: Op::STI, src: R1, dst: c40_emulator::isa::Src::Direct(2) }]);
    assert_eq!(cpu.run(&mut bus, 10), StopReason::Halt { pc: 3 });
    assert_eq!(cpu.reg(R0), 7);
}

#[test]
fn step_reports_accesses_and_next_pc() {
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &[gen(Op::LDI, imm(3), R0)]);
    let o = cpu.step(&mut bus);
    assert_eq!((o.pc, o.next_pc, o.event, o.cycles), (0, 1, StepEvent::Executed, 1));
    assert_eq!(o.word, c40_emulator::encode::encode(&gen(Op::LDI, imm(3), R0), 0).unwrap());
    assert_eq!(cpu.cycles, 1);
}

#[test]
fn rpts_fast_path_limits_faults_and_interrupts() {
    // RPTS 9 ; ADDI 1,R0 ; BR $ as real words through `run`.
    let prog = [gen(Op::RPTS, imm(9), RC), gen(Op::ADDI, imm(1), R0), br(Op::BR, 0, 2)];
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0, &prog);
    // The limit can fall inside the repetitions; the next run continues them.
    assert_eq!(cpu.run(&mut bus, 5), StopReason::Limit);
    assert_eq!((cpu.reg(R0), cpu.instructions, cpu.pc, cpu.in_rpts()), (4, 5, 1, true));
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 2 });
    // Pipeline timing: RPTS 4 (standard class), 10 repetitions × 1, BR 4.
    assert_eq!((cpu.reg(R0), cpu.instructions, cpu.cycles), (10, 12, 18));
    // step and run agree on the whole sequence.
    let (mut a, mut bus_a) = machine();
    load_words(&mut bus_a, 0, &prog);
    for _ in 0..11 {
        a.step(&mut bus_a);
    }
    assert_eq!((a.reg(R0), a.pc, a.reg(RC)), (10, 2, 0xFFFF_FFFF));
    // A bus fault in a repetition: PC stays on the repeated instruction, RC tells how many
    // passes were left.
    let mut cpu = c40_emulator::cpu::Cpu::new();
    let mut bus = c40_emulator::bus::FlatBus::strict();
    bus.map(0, 0x1000);
    load_words(&mut bus, 0, &[gen(Op::RPTS, imm(5), RC), gen(Op::LDI, sind(4, 0, 1), R0)]);
    cpu.r[AR0 as usize] = 0xFFE; // reads 0xFFE, 0xFFF, then 0x1000 faults
    let stop = cpu.run(&mut bus, 100);
    assert!(matches!(stop, StopReason::Fault(Fault::Bus { pc: 1, addr: 0x1000, write: false })), "{stop:?}");
    assert_eq!((cpu.pc, cpu.reg(RC), cpu.instructions), (1, 3, 3));
    // An interrupt raised before the RPTS is taken only after the last repetition.
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, 0x10, &prog.map(|i| match i {
        Instr::Branch { op: Op::BR, .. } => br(Op::BR, 0, 0x12),
        other => other,
    }));
    cpu.pc = 0x10;
    cpu.ivtp = 0x100;
    bus.load(0x102, &[0x200]);
    load_words(&mut bus, 0x200, &[br(Op::BR, 0, 0x200)]);
    cpu.r[SP as usize] = 0x300;
    cpu.r[IIE as usize] = 1;
    cpu.r[ST as usize] = GIE;
    let _ = cpu.run(&mut bus, 1); // RPTS
    cpu.raise_interrupt(2);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 0x200 });
    assert_eq!((cpu.reg(R0), bus.peek(0x301)), (10, 0x12));
}
