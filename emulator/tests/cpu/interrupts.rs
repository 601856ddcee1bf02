//! Interrupt acceptance basics (timing reference §6.1–6.5).
use crate::common;
use c40_emulator::cpu::interrupts::{NMI, TINT0};
use c40_emulator::cpu::{StepEvent, StopReason};
use c40_emulator::isa::{Cond, Instr, Op};
use common::*;

fn addi1(r: u8) -> Instr {
    gen(Op::ADDI, imm(1), r)
}

/// IVTP = 0x1000 with vector N → ISR at 0x2000 + N; SP = 0x3000; PC = 0x10.
fn setup() -> (c40_emulator::cpu::Cpu, c40_emulator::bus::FlatBus) {
    let (mut cpu, mut bus) = machine();
    cpu.ivtp = 0x1000;
    for n in 0..64 {
        bus.load(0x1000 + n, &[0x2000 + n]);
    }
    cpu.r[SP as usize] = 0x3000;
    cpu.pc = 0x10;
    (cpu, bus)
}

#[test]
fn taken_only_with_gie_and_enable() {
    let (mut cpu, mut bus) = setup();
    let p = Prog::new(0x10, &[addi1(R0), addi1(R0)]);
    cpu.r[IIE as usize] = 1; // ETINT0
    cpu.raise_interrupt(TINT0);
    // GIE = 0: not taken, the instruction runs.
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Executed);
    // GIE = 1: taken before the next instruction.
    cpu.r[ST as usize] = GIE | CF | C;
    let o = p.step(&mut cpu, &mut bus);
    assert_eq!(o.event, StepEvent::Interrupt { vector: TINT0 });
    assert_eq!(o.writes().len(), 1);
    assert_eq!(o.reads().len(), 1);
    // Return address 0x11 pushed; PC ← mem[IVTP + 2]; PGIE ← GIE, PCF ← CF, GIE ← 0.
    assert_eq!((cpu.pc, cpu.reg(SP), bus.peek(0x3001)), (0x2002, 0x3001, 0x11));
    assert_eq!(cpu.reg(ST), PGIE | PCF | CF | C);
    assert_eq!(cpu.pending_interrupts(), 0);
    // RETI back: GIE restored.
    let p2 = Prog::new(0x2002, &[Instr::Return { op: Op::RETIcond, cond: Cond::U }]);
    p2.step(&mut cpu, &mut bus);
    assert_eq!((cpu.pc, cpu.reg(ST) & GIE), (0x11, GIE));
}

#[test]
fn disabled_source_stays_pending() {
    let (mut cpu, mut bus) = setup();
    cpu.r[ST as usize] = GIE;
    cpu.raise_interrupt(TINT0); // IIE = 0
    let p = Prog::new(0x10, &[addi1(R0)]);
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Executed);
    assert_eq!(cpu.pending_interrupts(), 1 << TINT0);
    cpu.clear_interrupt(TINT0);
    assert_eq!(cpu.pending_interrupts(), 0);
}

#[test]
fn nmi_ignores_gie_and_lowest_vector_wins() {
    let (mut cpu, mut bus) = setup();
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (bit 4n+3)
    cpu.raise_interrupt(4); // IIOF1
    cpu.raise_interrupt(NMI);
    let p = Prog::new(0x10, &[NOP]);
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Interrupt { vector: NMI });
    // GIE is 0 now (and was): IIOF1 waits.
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Executed);
    cpu.r[ST as usize] |= GIE;
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Interrupt { vector: 4 });
}

#[test]
fn not_inside_delay_slots_or_rpts() {
    let (mut cpu, mut bus) = setup();
    cpu.r[ST as usize] = GIE;
    cpu.r[IIE as usize] = 1;
    let p = Prog::new(0x10, &[br(Op::BRD, 0, 0x40), addi1(R0), addi1(R0), addi1(R0)]);
    p.step(&mut cpu, &mut bus);
    cpu.raise_interrupt(TINT0);
    for _ in 0..3 {
        assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Executed);
    }
    // After the third slot, at the branch target: now taken with return address 0x40.
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Interrupt { vector: TINT0 });
    assert_eq!(bus.peek(cpu.reg(SP)), 0x40);
    // RPTS 2: three repetitions, no interrupt until done.
    let (mut cpu, mut bus) = setup();
    cpu.r[ST as usize] = GIE;
    cpu.r[IIE as usize] = 1;
    let p = Prog::new(0x10, &[gen(Op::RPTS, imm(2), RC), addi1(R0), addi1(R1)]);
    p.step(&mut cpu, &mut bus);
    cpu.raise_interrupt(TINT0);
    for _ in 0..3 {
        assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Executed);
    }
    assert_eq!(cpu.reg(R0), 3);
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Interrupt { vector: TINT0 });
    assert_eq!(bus.peek(cpu.reg(SP)), 0x12);
}

#[test]
fn idle_wakes_on_interrupt() {
    let (mut cpu, mut bus) = setup();
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1
    let p = Prog::new(0x10, &[Instr::Plain { op: Op::IDLE }, addi1(R0)]);
    p.step(&mut cpu, &mut bus); // IDLE sets GIE
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Idle);
    cpu.raise_interrupt(4);
    assert_eq!(p.step(&mut cpu, &mut bus).event, StepEvent::Interrupt { vector: 4 });
    // Returns to the instruction after IDLE.
    assert_eq!((cpu.pc, bus.peek(cpu.reg(SP)), cpu.is_idle()), (0x2004, 0x11, false));
}

#[test]
fn run_takes_interrupts_and_halt_respects_them() {
    // 0x10: BR $ ; ISR at 0x2002: LDI 7, R0 ; BR $.
    let (mut cpu, mut bus) = setup();
    load_words(&mut bus, 0x10, &[br(Op::BR, 0, 0x10)]);
    load_words(&mut bus, 0x2002, &[gen(Op::LDI, imm(7), R0), br(Op::BR, 0, 0x2003)]);
    cpu.r[ST as usize] = GIE;
    cpu.r[IIE as usize] = 1;
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 0x10 });
    cpu.raise_interrupt(TINT0);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 0x2003 });
    assert_eq!(cpu.reg(R0), 7);
    // Disabled interrupt pending: still a halt.
    let (mut cpu, mut bus) = setup();
    load_words(&mut bus, 0x10, &[br(Op::BR, 0, 0x10)]);
    cpu.raise_interrupt(TINT0);
    assert_eq!(cpu.run(&mut bus, 100), StopReason::Halt { pc: 0x10 });
}
