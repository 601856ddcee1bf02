//! The pipeline examples of the timing reference §2.7 (T1–T13) and the guides' pipeline
//! conflict examples, as cycle totals. "Total" (reference §2.7): from the cycle the first
//! listed instruction is in E to the cycle the last one is in E, inclusive. From a fresh
//! CPU the first instruction's E is cycle 1 (`cycles` counts E cycles), so the total is
//! `cpu.cycles` after the last listed instruction, when that instruction is not itself a
//! transfer (a transfer is charged its refill at once).
//!
//! Convention (reference §2.7): code in RAM block 1 (0x2FFC00), data in RAM block 0
//! (0x2FF800), unless a test says otherwise.
use crate::common;
use c40_emulator::bus::{AccessKind, AccessTiming, Bus, BusError, FlatBus};
use c40_emulator::cpu::{Cpu, RuleId, StepEvent, StopReason};
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Instr, Op, Src};
use common::*;

pub const RAM0: u32 = 0x2FF800;
pub const RAM1: u32 = 0x2FFC00;

/// A flat bus whose external accesses take `wait(addr)` wait states.
pub struct WaitBus {
    pub mem: FlatBus,
    pub wait: fn(u32, AccessKind) -> u32,
}

impl Bus for WaitBus {
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.mem.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.mem.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, kind: AccessKind) -> AccessTiming {
        AccessTiming { port: c40_emulator::bus::port_of(addr), wait: (self.wait)(addr, kind) }
    }
}

/// Run `steps` steps of `prog` at `base` with `setup` applied, once by `step` and once by
/// `run`; both must agree on the cycles (and the state). Returns the cycles.
fn total_with<B: Bus>(
    prog: &[Instr],
    base: u32,
    steps: u64,
    setup: &dyn Fn(&mut Cpu, &mut FlatBus),
    make: &dyn Fn(FlatBus) -> B,
) -> (u64, Cpu) {
    let build = || {
        let (mut cpu, mut bus) = machine();
        load_words(&mut bus, base, prog);
        cpu.pc = base;
        setup(&mut cpu, &mut bus);
        (cpu, make(bus))
    };
    let (mut a, mut bus_a) = build();
    for _ in 0..steps {
        let o = a.step(&mut bus_a);
        assert_eq!(o.fault(), None, "fault at {:08x}", o.pc);
    }
    let (mut b, mut bus_b) = build();
    let stop = b.run(&mut bus_b, steps);
    assert!(matches!(stop, StopReason::Limit | StopReason::Halt { .. }), "{stop:?}");
    assert_eq!((a.cycles, a.pc, a.r), (b.cycles, b.pc, b.r), "step and run differ");
    let sum: u64 = a.rule_cycles().iter().sum();
    assert_eq!(sum, a.cycles, "rule counters must add up to the cycles: {:?}", a.rule_cycles());
    (a.cycles, a)
}

fn total(prog: &[Instr], base: u32, steps: u64, setup: &dyn Fn(&mut Cpu, &mut FlatBus)) -> (u64, Cpu) {
    total_with(prog, base, steps, setup, &|b| b)
}

fn none(_: &mut Cpu, _: &mut FlatBus) {}

fn nop() -> Instr {
    NOP
}

#[test]
fn t1_straight_line() {
    let p = [gen(Op::ADDI, reg(R1), R2), gen(Op::SUBI, reg(R3), R4), gen(Op::MPYI, reg(R5), R6)];
    assert_eq!(total(&p, RAM1, 3, &none).0, 3);
}

#[test]
fn t2_standard_branch_costs_4() {
    let l1 = RAM1 + 4;
    let p = [br(Op::BR, 0, l1), gen(Op::ADDI, reg(R1), R2), gen(Op::ADDI, reg(R1), R3), gen(Op::ADDI, reg(R1), R4), nop()];
    let (t, cpu) = total(&p, RAM1, 2, &none);
    assert_eq!(t, 5);
    assert_eq!(cpu.reg(R2), 0);
    assert_eq!(cpu.rule_cycles()[RuleId::StdTaken as usize], 3);
}

#[test]
fn t3_delayed_branch_costs_1() {
    let l1 = RAM1 + 5;
    let p = [
        br(Op::BRD, 0, l1),
        gen(Op::MPYF, reg(R1), R1),
        gen(Op::ADDF, reg(R1), R2),
        gen(Op::SUBF, reg(R1), R3),
        gen(Op::AND, reg(R1), R4), // skipped
        gen(Op::MPYF, reg(R1), R5),
    ];
    assert_eq!(total(&p, RAM1, 5, &none).0, 5);
}

/// T4 (reference: [U]; decision recorded as rule flow.annulled): annulled slots still
/// take their cycles.
#[test]
fn t4_annulled_slots_take_their_cycles() {
    let p = [
        gen(Op::CMPI, imm(0), R0),
        br(Op::BcondAF, 0x05, RAM1 + 20), // BEQAF: EQ false → slots annulled
        gen(Op::ADDI, imm(1), R1),
        gen(Op::ADDI, imm(1), R2),
        gen(Op::ADDI, imm(1), R3),
        nop(),
    ];
    let (t, cpu) = total(&p, RAM1, 3, &|c, _| c.r[R0 as usize] = 1);
    assert_eq!(t, 6);
    assert_eq!((cpu.reg(R1), cpu.reg(R2), cpu.reg(R3), cpu.pc), (0, 0, 0, RAM1 + 6));
    assert_eq!(cpu.rule_cycles()[RuleId::Annulled as usize], 3);
    // BcondAT taken: annulled too, target after the slots' cycles.
    let p = [
        gen(Op::CMPI, imm(0), R0),
        br(Op::BcondAT, 0x05, RAM1 + 8), // BEQAT: EQ true → taken, slots annulled
        gen(Op::ADDI, imm(1), R1),
        gen(Op::ADDI, imm(1), R2),
        gen(Op::ADDI, imm(1), R3),
        nop(),
        nop(),
        nop(),
        nop(),
    ];
    let (t, cpu) = total(&p, RAM1, 3, &none);
    assert_eq!((t, cpu.reg(R1), cpu.pc), (6, 0, RAM1 + 9));
    // Not annulled (AF, condition true): the slots execute, 1 cycle each.
    let p = [
        gen(Op::CMPI, imm(0), R0),
        br(Op::BcondAF, 0x05, RAM1 + 8),
        gen(Op::ADDI, imm(1), R1),
        gen(Op::ADDI, imm(1), R2),
        gen(Op::ADDI, imm(1), R3),
        nop(),
        nop(),
        nop(),
        nop(),
    ];
    let (t, cpu) = total(&p, RAM1, 6, &none);
    assert_eq!((t, cpu.reg(R3), cpu.pc), (6, 1, RAM1 + 9));
}

#[test]
fn t5_ar_written_then_used_stalls_2() {
    let p = [gen(Op::LDI, imm(5), AR2), gen(Op::LDI, sind(0x18, 2, 0), R0)];
    let (t, cpu) = total(&p, RAM1, 2, &none);
    assert_eq!(t, 4);
    assert_eq!(cpu.rule_cycles()[RuleId::RegConflict as usize], 2);
}

#[test]
fn t6_one_instruction_between_stalls_1() {
    let p = [gen(Op::LDI, imm(5), AR2), gen(Op::ADDI, reg(R1), R2), gen(Op::LDI, sind(0x18, 2, 0), R0)];
    assert_eq!(total(&p, RAM1, 3, &none).0, 4);
    // Two between: no stall.
    let p = [
        gen(Op::LDI, imm(5), AR2),
        gen(Op::ADDI, reg(R1), R2),
        gen(Op::ADDI, reg(R1), R3),
        gen(Op::LDI, sind(0x18, 2, 0), R0),
    ];
    assert_eq!(total(&p, RAM1, 4, &none).0, 4);
}

/// The C3x guide's groups: a write to IR0 blocks address generation with AR3
/// (group 1); DP and SP are their own groups.
#[test]
fn register_conflict_groups() {
    let p = [gen(Op::LDI, imm(1), IR0), gen(Op::LDI, sind(0x18, 3, 0), R0)];
    assert_eq!(total(&p, RAM1, 2, &none).0, 4);
    // DP written, then direct addressing.
    let p = [gen(Op::LDI, imm(0x2F), DP), gen(Op::LDI, Src::Direct(0xF800), R0)];
    assert_eq!(total(&p, RAM1, 2, &none).0, 4);
    // DP written, then an indirect AR access: different group, no stall.
    let p = [gen(Op::LDI, imm(0x2F), DP), gen(Op::LDI, sind(0x18, 3, 0), R0)];
    assert_eq!(total(&p, RAM1, 2, &none).0, 2);
    // SP written, then PUSH.
    let p = [gen(Op::LDI, imm(0x100), SP), gen(Op::PUSH, reg(R0), R0)];
    assert_eq!(total(&p, RAM1, 2, &none).0, 4);
    // An AR changed by indirect addressing (in D) does not interlock.
    let p = [gen(Op::LDI, sind(4, 2, 1), R0), gen(Op::LDI, sind(4, 2, 1), R1)];
    assert_eq!(total(&p, RAM1, 2, &|c, _| c.r[AR2 as usize] = RAM0).0, 2);
}

#[test]
fn t7_lda_stalls_1() {
    let p = [gen(Op::LDA, imm(5), AR2), gen(Op::LDI, sind(0x18, 2, 0), R0)];
    let (t, cpu) = total(&p, RAM1, 2, &none);
    assert_eq!(t, 3);
    assert_eq!(cpu.rule_cycles()[RuleId::RegLda as usize], 1);
}

#[test]
fn read_then_modify_stalls_1() {
    // LDI AR0,R1 reads AR0 in E; the next instruction's D post-increments AR0.
    let p = [gen(Op::LDI, reg(AR0), R1), gen(Op::LDI, sind(4, 0, 1), R2)];
    let (t, cpu) = total(&p, RAM1, 2, &|c, _| c.r[AR0 as usize] = RAM0);
    assert_eq!(t, 3);
    assert_eq!(cpu.reg(R1), RAM0);
    assert_eq!(cpu.rule_cycles()[RuleId::RegReadModify as usize], 1);
}

fn par_load(a: u8, b: u8) -> Instr {
    Instr::ParLoad { op: Op::LDF, src_a: at(a), dst_a: R0, src_b: at(b), dst_b: R1 }
}

/// T8 (textbook Example 1.3): code in RAM0 with two RAM0 reads in R: the fetch in that
/// cycle is the third access and waits one cycle.
#[test]
fn t8_fetch_loses_to_two_reads_in_the_same_block() {
    let ars = |c: &mut Cpu, _: &mut FlatBus| {
        c.r[AR0 as usize] = RAM0 + 0x300;
        c.r[AR1 as usize] = RAM0 + 0x301;
    };
    let p = [par_load(0, 1), nop(), nop(), nop()];
    let (t, cpu) = total(&p, RAM0, 4, &ars);
    assert_eq!(t, 5);
    assert_eq!(cpu.rule_cycles()[RuleId::RamDual as usize], 1);
    // T8b: the same code in RAM1 — no conflict.
    assert_eq!(total(&p, RAM1, 4, &ars).0, 4);
    // Data split over both blocks, code in RAM0: 1 read in RAM0 + the fetch = 2, fine.
    let split = |c: &mut Cpu, _: &mut FlatBus| {
        c.r[AR0 as usize] = RAM0 + 0x300;
        c.r[AR1 as usize] = RAM1 + 0x301;
    };
    assert_eq!(total(&p, RAM0, 4, &split).0, 4);
}

/// T9 (textbook Example 1.4): a store in E and two reads in R of the next instruction in
/// the same block: the reads wait one cycle.
#[test]
fn t9_store_in_e_and_two_reads_in_r() {
    let setup = |c: &mut Cpu, _: &mut FlatBus| {
        c.r[AR0 as usize] = RAM0 + 0x10;
        c.r[AR1 as usize] = RAM0 + 0x11;
        c.r[AR2 as usize] = RAM0 + 0x12;
    };
    let p = [Instr::Store { op: Op::STF, src: R0, dst: Src::Ind(at(2)) }, par_load(0, 1)];
    let (t, cpu) = total(&p, RAM1, 2, &setup);
    assert_eq!(t, 3);
    assert_eq!(cpu.rule_cycles()[RuleId::RamDual as usize], 1);
    // Store to RAM1 instead: no conflict.
    let other = |c: &mut Cpu, b: &mut FlatBus| {
        setup(c, b);
        c.r[AR2 as usize] = RAM1 + 0x200;
    };
    assert_eq!(total(&p, RAM1, 2, &other).0, 2);
}

#[test]
fn t10_rpts() {
    let p = [gen(Op::RPTS, imm(9), RC), gen(Op::ADDF, sind(4, 0, 1), R0), br(Op::BR, 0, RAM1 + 2)];
    let (t, cpu) = total(&p, RAM1, 11, &|c, b| {
        c.r[AR0 as usize] = RAM0;
        c.set_ext(R0, F40::ZERO);
        for k in 0..10 {
            b.load(RAM0 + k, &[F40 { exp: 0, man: 0 }.to_single()]);
        }
    });
    assert_eq!(t, 14);
    assert_eq!(cpu.ext(R0).to_f64(), 10.0);
    assert_eq!(cpu.rule_cycles()[RuleId::RptsSetup as usize], 3);
}

#[test]
fn t11_rptb() {
    let end = RAM1 + 4;
    let p = [
        gen(Op::LDI, imm(4), RC),
        br(Op::RPTB, 0, end),
        gen(Op::ADDI, imm(1), R1),
        gen(Op::ADDI, imm(1), R2),
        gen(Op::ADDI, imm(1), R3),
        nop(),
    ];
    let (t, cpu) = total(&p, RAM1, 17, &none);
    assert_eq!(t, 20);
    assert_eq!((cpu.reg(R1), cpu.reg(R3), cpu.pc), (5, 5, RAM1 + 5));
}

fn global3(addr: u32, _: AccessKind) -> u32 {
    if addr >= 0x8000_0000 {
        3
    } else {
        0
    }
}

/// T12: an operand on the global bus with 3 wait states, code on chip: 4 cycles.
#[test]
fn t12_external_operand_with_wait_states() {
    let p = [gen(Op::LDI, Src::Direct(0x0010), R0)];
    let dp = |c: &mut Cpu, b: &mut FlatBus| {
        c.r[DP as usize] = 0x8000;
        b.load(0x8000_0010, &[77]);
    };
    let (t, cpu) = total_with(&p, RAM1, 1, &dp, &|m| WaitBus { mem: m, wait: global3 });
    assert_eq!((t, cpu.reg(R0)), (4, 77));
    assert_eq!(cpu.rule_cycles()[RuleId::DataWait as usize], 3);
    // A store there: E holds 1 + 3 as well.
    let p = [Instr::Store { op: Op::STI, src: R0, dst: Src::Direct(0x0010) }];
    assert_eq!(total_with(&p, RAM1, 1, &dp, &|m| WaitBus { mem: m, wait: global3 }).0, 4);
    // Code fetched from that bus (cache off): every fetch takes 1 + 3.
    let p = [nop(), nop(), nop(), nop()];
    let (t, cpu) = total_with(&p, 0x8000_0100, 4, &none, &|m| WaitBus { mem: m, wait: global3 });
    assert_eq!(t, 16);
    assert_eq!(cpu.rule_cycles()[RuleId::FetchWait as usize], 12);
}

/// Two external operands of one instruction on the same bus are serialised; on
/// different buses they overlap.
#[test]
fn two_external_operands() {
    let tri = |a: u8, b: u8| tri(Op::ADDI3, Src::Ind(at(a)), Src::Ind(at(b)), R0);
    let p = [tri(0, 1)];
    let same = |c: &mut Cpu, _: &mut FlatBus| {
        c.r[AR0 as usize] = 0x8000_0000;
        c.r[AR1 as usize] = 0x8000_0001;
    };
    let zero = |m| WaitBus { mem: m, wait: |_, _| 0 };
    assert_eq!(total_with(&p, RAM1, 1, &same, &zero).0, 2);
    let diff = |c: &mut Cpu, _: &mut FlatBus| {
        c.r[AR0 as usize] = 0x8000_0000;
        c.r[AR1 as usize] = 0x0030_0000;
    };
    assert_eq!(total_with(&p, RAM1, 1, &diff, &zero).0, 1);
    // With 3 wait states each on the same bus: 4 + 4.
    assert_eq!(total_with(&p, RAM1, 1, &same, &|m| WaitBus { mem: m, wait: global3 }).0, 8);
}

/// External code without cache and external data on the same bus: the fetches and the
/// data accesses share the bus.
#[test]
fn fetch_and_data_share_the_bus() {
    let p = [gen(Op::LDI, sind(0x18, 0, 0), R0), nop(), nop(), nop()];
    let setup = |c: &mut Cpu, _: &mut FlatBus| c.r[AR0 as usize] = 0x0030_1000;
    let zero = |m| WaitBus { mem: m, wait: |_, _| 0 };
    // Zero wait: the fetch of the second instruction happens before the read, the third
    // one's fetch is in the read's cycle and waits one cycle.
    let (t, _) = total_with(&p, 0x0030_0000, 4, &setup, &zero);
    assert_eq!(t, 5);
    // Same program from on-chip RAM: no conflict.
    assert_eq!(total_with(&p, RAM1, 4, &setup, &zero).0, 4);
}

/// T13 / rule irq.latency: from the acknowledge (a fetch slot) to the ISR's first E,
/// 8 cycles with the vector table and stack on chip.
#[test]
fn t13_interrupt_latency() {
    let (mut cpu, mut bus) = machine();
    let body: Vec<Instr> = vec![gen(Op::ADDI, imm(1), R0); 16];
    load_words(&mut bus, RAM1, &body);
    load_words(&mut bus, RAM1 + 0x100, &[gen(Op::ADDI, imm(1), R5), nop()]);
    cpu.ivtp = RAM0; // 512-word boundary
    bus.load(RAM0 + 4, &[RAM1 + 0x100]);
    cpu.r[SP as usize] = RAM0 + 0x200;
    cpu.pc = RAM1;
    cpu.r[ST as usize] = GIE;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    for _ in 0..5 {
        cpu.step(&mut bus);
    }
    let before = cpu.cycles;
    cpu.raise_interrupt(4);
    let ack = cpu.next_fetch_cycle();
    let o = cpu.step(&mut bus);
    assert_eq!(o.event, StepEvent::Interrupt { vector: 4 });
    assert_eq!(cpu.last_interrupt_ack(), ack);
    // The acknowledge is the fetch slot of the next instruction: 2 cycles before the
    // E of the last one executed (steady pipeline).
    assert_eq!(ack, before - 2);
    let o = cpu.step(&mut bus);
    assert_eq!((o.pc, cpu.reg(R5)), (RAM1 + 0x100, 1));
    assert_eq!(cpu.cycles - ack, 8);
    assert_eq!(cpu.rule_cycles()[RuleId::IrqEntry as usize], cpu.cycles - before - 1);
    // The same with run: identical cycles.
    let (mut b, mut bus_b) = machine();
    load_words(&mut bus_b, RAM1, &body);
    load_words(&mut bus_b, RAM1 + 0x100, &[gen(Op::ADDI, imm(1), R5), nop()]);
    b.ivtp = RAM0;
    bus_b.load(RAM0 + 4, &[RAM1 + 0x100]);
    b.r[SP as usize] = RAM0 + 0x200;
    b.pc = RAM1;
    b.r[ST as usize] = GIE;
    b.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    b.run(&mut bus_b, 5);
    b.raise_interrupt(4);
    b.run(&mut bus_b, 2);
    assert_eq!((b.cycles, b.pc), (cpu.cycles, cpu.pc));
}

/// Vector table and stack in external memory with wait states: the entry takes longer.
#[test]
fn interrupt_latency_with_external_vector_and_stack() {
    let (mut cpu, mem) = machine();
    let mut bus = WaitBus { mem, wait: |a, _| if a >= 0x8000_0000 { 2 } else { 0 } };
    load_words(&mut bus.mem, RAM1, &[nop(), nop(), nop(), nop()]);
    load_words(&mut bus.mem, RAM1 + 0x100, &[nop()]);
    cpu.ivtp = 0x8000_0000;
    bus.mem.load(0x8000_0004, &[RAM1 + 0x100]);
    cpu.r[SP as usize] = 0x8000_1000;
    cpu.pc = RAM1;
    cpu.r[ST as usize] = GIE;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    cpu.step(&mut bus);
    cpu.step(&mut bus);
    cpu.raise_interrupt(4);
    let ack = cpu.next_fetch_cycle();
    cpu.step(&mut bus);
    cpu.step(&mut bus);
    // 8 + 2 (vector read) + 2 (push) wait states.
    assert_eq!(cpu.cycles - ack, 12);
}

/// No acknowledge inside delay slots nor under RPTS (rule irq.hold).
#[test]
fn interrupts_held_by_slots_and_rpts() {
    let (mut cpu, mut bus) = machine();
    let p = [br(Op::BRD, 0, RAM1 + 8), nop(), nop(), nop(), nop(), nop(), nop(), nop(), nop(), nop()];
    load_words(&mut bus, RAM1, &p);
    load_words(&mut bus, RAM1 + 0x100, &[nop()]);
    cpu.ivtp = RAM0;
    bus.load(RAM0 + 4, &[RAM1 + 0x100]);
    cpu.r[SP as usize] = RAM0 + 0x200;
    cpu.pc = RAM1;
    cpu.r[ST as usize] = GIE;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    cpu.step(&mut bus); // BRD
    cpu.raise_interrupt(4);
    for _ in 0..3 {
        assert_eq!(cpu.step(&mut bus).event, StepEvent::Executed);
    }
    assert_eq!(cpu.step(&mut bus).event, StepEvent::Interrupt { vector: 4 });
}

/// IDLE: time advanced by the chip, then the interrupt: acknowledged at the advanced
/// cycle, first ISR instruction 8 later.
#[test]
fn idle_wake_up_latency() {
    let (mut cpu, mut bus) = machine();
    load_words(&mut bus, RAM1, &[Instr::Plain { op: Op::IDLE }, nop()]);
    load_words(&mut bus, RAM1 + 0x100, &[nop()]);
    cpu.ivtp = RAM0;
    bus.load(RAM0 + 4, &[RAM1 + 0x100]);
    cpu.r[SP as usize] = RAM0 + 0x200;
    cpu.pc = RAM1;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    assert_eq!(cpu.run(&mut bus, 10), StopReason::Idle { pc: RAM1 + 1 });
    let idle_at = cpu.cycles;
    cpu.advance_to(1000);
    cpu.raise_interrupt(4);
    assert_eq!(cpu.run(&mut bus, 2), StopReason::Limit);
    assert_eq!(cpu.last_interrupt_ack(), 1000);
    assert_eq!(cpu.cycles, 1008);
    assert_eq!(cpu.rule_cycles()[RuleId::Idle as usize], 1000 - idle_at);
    let sum: u64 = cpu.rule_cycles().iter().sum();
    assert_eq!(sum, cpu.cycles);
}

#[test]
fn calls_returns_traps() {
    // CALL (4) ; target: RETS (4) ; back: NOP (1).
    let p = [
        Instr::Branch { op: Op::CALL, cond: Cond::U, target: c40_emulator::isa::Target::Abs(RAM1 + 4) },
        nop(),
        nop(),
        nop(),
        Instr::Return { op: Op::RETScond, cond: Cond::U },
    ];
    let sp = |c: &mut Cpu, _: &mut FlatBus| c.r[SP as usize] = RAM0 + 0x100;
    assert_eq!(total(&p, RAM1, 3, &sp).0, 4 + 4 + 1);
    // Not-taken standard conditionals cost 4 (rule flow.standard.not_taken).
    let p = [br(Op::Bcond, 0x05, RAM1 + 8), nop()];
    let (t, cpu) = total(&p, RAM1, 2, &|c, _| c.r[ST as usize] = 0); // EQ false
    assert_eq!(t, 5);
    assert_eq!(cpu.rule_cycles()[RuleId::StdNotTaken as usize], 3);
    // DBcond not taken (AR0 = 0 → −1), then NOP.
    let p = [Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 0, target: c40_emulator::isa::Target::Abs(RAM1) }, nop()];
    assert_eq!(total(&p, RAM1, 2, &none).0, 5);
    // TRAPcond: 5.
    let p = [Instr::Trap { op: Op::TRAPcond, cond: Cond::U, n: 3 }];
    let trap = |c: &mut Cpu, b: &mut FlatBus| {
        c.tvtp = RAM0;
        b.load(RAM0 + 3, &[RAM1 + 0x80]);
        c.r[SP as usize] = RAM0 + 0x100;
        load_words(b, RAM1 + 0x80, &[NOP]);
    };
    let (t, cpu) = total(&p, RAM1, 2, &trap);
    assert_eq!(t, 6);
    assert_eq!(cpu.rule_cycles()[RuleId::Trap as usize], 4);
    // Delayed call LAJ: 1 + 3 slots.
    let p = [
        Instr::Branch { op: Op::LAJ, cond: Cond::U, target: c40_emulator::isa::Target::Abs(RAM1 + 8) },
        nop(),
        nop(),
        nop(),
    ];
    assert_eq!(total(&p, RAM1, 4, &none).0, 4);
}

/// IACK (rule iack): its dummy read of an external operand is a data access in R.
#[test]
fn iack_external_cycle() {
    let dp = |c: &mut Cpu, _: &mut FlatBus| c.r[DP as usize] = 0x8000;
    let p = [gen(Op::IACK, Src::Direct(0x0040), 0)];
    let (t, cpu) = total_with(&p, RAM1, 1, &dp, &|m| WaitBus { mem: m, wait: global3 });
    assert_eq!(t, 4);
    assert_eq!(cpu.rule_cycles()[RuleId::DataWait as usize], 3);
    // On chip: one cycle.
    let on = |c: &mut Cpu, _: &mut FlatBus| c.r[DP as usize] = 0x2F;
    let p = [gen(Op::IACK, Src::Direct(0xF840), 0)];
    assert_eq!(total(&p, RAM1, 1, &on).0, 1);
}
