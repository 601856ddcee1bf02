//! Determinism and step/run equivalence of the timing: random straight-line and branchy
//! programs (register interlocks, on-chip and external operands with wait states,
//! parallel operations, delayed and standard branches, RPTS, calls, an interrupt),
//! executed by `step`, by `run` and by `run_cycles` in random cycle slices, must give the
//! same cycles, state and rule counters.
use crate::common;
use c40_emulator::bus::{port_of, AccessKind, AccessTiming, Bus, BusError, FlatBus, Port};
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::encode::encode;
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src, Target};
use common::*;

/// Local bus 1 wait state, global bus 2, peripherals 1.
struct Board(FlatBus);
impl Bus for Board {
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.0.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.0.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, _: AccessKind) -> AccessTiming {
        let port = port_of(addr);
        let wait = match port {
            Port::Local(_) => 1,
            Port::Global(_) => 2,
            Port::Peripheral => 1,
            _ => 0,
        };
        AccessTiming { port, wait }
    }
}

const BASES: [u32; 3] = [0x2FFC00, 0x0030_0000, 0x8000_0000];
const ISR: u32 = 0x2FFF00;

fn ind(mode: u8, ar: u8) -> Ind {
    Ind { mode, ar, disp: if mode == 4 || mode == 0 { 1 } else { 0 } }
}

/// A random instruction at `pc` of a program of `len` words at `base`.
fn random_instr(r: &mut Rng, base: u32, pc: u32, len: u32) -> Instr {
    let ar = r.below(4) as u8; // AR0–AR3 are the data pointers
    let mode = [0x18u8, 4, 0][r.below(3) as usize];
    match r.below(16) {
        0 => gen(Op::ADDI, imm(r.below(100) as u32), r.below(8) as u8),
        1 => gen(Op::LDI, imm(r.below(50) as u32), 12 + r.below(4) as u8), // AR4–AR7: interlocks
        2 => gen(Op::LDI, Src::Ind(ind(mode, ar)), r.below(8) as u8),
        3 => Instr::Store { op: Op::STI, src: r.below(8) as u8, dst: Src::Ind(ind(mode, ar)) },
        4 => Instr::ParLoad { op: Op::LDF, src_a: ind(0x18, ar), dst_a: 0, src_b: ind(0x18, r.below(4) as u8), dst_b: 1 },
        5 => Instr::ParMpy {
            op: Op::MPYF3,
            add_op: Op::ADDF3,
            ma: PSrc::Ind(ind(4, ar)),
            mb: PSrc::Ind(ind(4, r.below(4) as u8)),
            aa: PSrc::Reg(0),
            ab: PSrc::Reg(2),
            d1: 0,
            d2: 2,
        },
        6 => tri(Op::ADDI3, Src::Ind(ind(0x18, ar)), Src::Ind(ind(0x18, r.below(4) as u8)), r.below(8) as u8),
        7 => gen(Op::LDA, imm(r.below(50) as u32), 12 + r.below(4) as u8),
        8 => gen(Op::CMPI, imm(r.below(3) as u32), r.below(2) as u8),
        9 if pc + 6 < base + len => {
            // Forward conditional branch (taken or not on the flags).
            let t = pc + 1 + r.below(5) as u32;
            Instr::Branch { op: Op::Bcond, cond: Cond([0x05, 0x06, 0x07][r.below(3) as usize]), target: Target::Abs(t) }
        }
        10 if pc + 9 < base + len => {
            let t = pc + 4 + r.below(4) as u32;
            Instr::Branch { op: Op::BcondD, cond: Cond([0x00, 0x05, 0x06][r.below(3) as usize]), target: Target::Abs(t) }
        }
        11 if pc + 9 < base + len => {
            let t = pc + 4 + r.below(4) as u32;
            Instr::Branch { op: [Op::BcondAT, Op::BcondAF][r.below(2) as usize], cond: Cond(0x05), target: Target::Abs(t) }
        }
        12 => gen(Op::PUSH, reg(r.below(8) as u8), r.below(8) as u8),
        13 => gen(Op::POP, reg(4), 4),
        14 => gen(Op::LDI, imm(r.below(0x40) as u32), 0x10), // DP: direct operands interlock
        _ => gen(Op::LDI, Src::Direct(r.below(0x100) as u16), r.below(8) as u8),
    }
}

/// A random program; returns the words and whether it encodes.
fn program(r: &mut Rng, base: u32, len: u32) -> Vec<u32> {
    let mut words = Vec::new();
    let mut pc = base;
    let mut slots = 0;
    while pc < base + len - 3 {
        let mut i = random_instr(r, base, pc, len - 3);
        let in_slot = slots > 0;
        if in_slot {
            // Delay slots: no flow control.
            if matches!(i, Instr::Branch { .. }) {
                i = NOP;
            }
            slots -= 1;
        } else if matches!(i, Instr::Branch { op: Op::BcondD | Op::BcondAT | Op::BcondAF, .. }) {
            slots = 3;
        }
        if !in_slot && slots == 0 && r.below(25) == 0 {
            // RPTS n ; a repeatable instruction.
            if let Ok(w) = encode(&gen(Op::RPTS, imm(r.below(6) as u32), RC), pc) {
                let body = match r.below(3) {
                    0 => gen(Op::ADDI, Src::Ind(ind(4, r.below(4) as u8)), 5),
                    1 => Instr::Store { op: Op::STI, src: 3, dst: Src::Ind(ind(4, r.below(4) as u8)) },
                    _ => Instr::ParMpy {
                        op: Op::MPYF3,
                        add_op: Op::ADDF3,
                        ma: PSrc::Ind(ind(4, 0)),
                        mb: PSrc::Ind(ind(4, r.below(4) as u8)),
                        aa: PSrc::Reg(0),
                        ab: PSrc::Reg(2),
                        d1: 0,
                        d2: 2,
                    },
                };
                if let Ok(b) = encode(&body, pc + 1) {
                    words.push(w);
                    words.push(b);
                    pc += 2;
                    continue;
                }
            }
        }
        match encode(&i, pc) {
            Ok(w) => words.push(w),
            Err(_) => words.push(encode(&NOP, pc).unwrap()),
        }
        pc += 1;
    }
    // Loop back to the start (a standard branch, so the program runs forever).
    words.push(encode(&NOP, pc).unwrap());
    words.push(encode(&NOP, pc + 1).unwrap());
    words.push(encode(&br(Op::BR, 0, base), pc + 2).unwrap());
    words
}

fn machine_for(seed: u64) -> (Cpu, Board, u64, u64) {
    let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let base = BASES[r.below(3) as usize];
    let len = 20 + r.below(60) as u32;
    let words = program(&mut r, base, len);
    let (mut cpu, mut mem) = machine();
    mem.load(base, &words);
    // ISR: ADDI 1,R7 ; RETI.
    let isr = [gen(Op::ADDI, imm(1), 7), Instr::Return { op: Op::RETIcond, cond: Cond::U }];
    load_words(&mut mem, ISR, &isr);
    cpu.ivtp = 0x2FFE00;
    mem.load(0x2FFE04, &[ISR]);
    cpu.pc = base;
    cpu.r[AR0 as usize] = 0x2FF900; // RAM0
    cpu.r[AR1 as usize] = 0x2FFD00; // RAM1
    cpu.r[AR2 as usize] = 0x0030_8000; // local
    cpu.r[AR3 as usize] = 0x8000_8000; // global
    cpu.r[SP as usize] = [0x2FFA00, 0x0031_0000][r.below(2) as usize];
    cpu.r[DP as usize] = 0x2F;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1 (IIF bit 4n+3)
    cpu.r[ST as usize] = GIE | if r.below(2) == 0 { 0x800 } else { 0 };
    let steps = 200 + r.below(800);
    let irq_at = r.below(steps);
    (cpu, Board(mem), steps, irq_at)
}

/// Everything that must agree.
fn fingerprint(c: &Cpu) -> (u64, u64, u32, [u32; 32], Vec<u64>, u32) {
    (c.cycles, c.instructions, c.pc, c.r, c.rule_cycles().to_vec(), c.icache_words())
}

fn by_steps(seed: u64) -> (u64, u64, u32, [u32; 32], Vec<u64>, u32) {
    let (mut cpu, mut bus, steps, irq_at) = machine_for(seed);
    for k in 0..steps {
        if k == irq_at {
            cpu.raise_interrupt(4);
        }
        let o = cpu.step(&mut bus);
        assert_eq!(o.fault(), None, "seed {seed}: fault {:?}", o.fault());
    }
    fingerprint(&cpu)
}

fn by_run(seed: u64) -> (u64, u64, u32, [u32; 32], Vec<u64>, u32) {
    let (mut cpu, mut bus, steps, irq_at) = machine_for(seed);
    assert_eq!(cpu.run(&mut bus, irq_at), StopReason::Limit, "seed {seed}");
    cpu.raise_interrupt(4);
    assert_eq!(cpu.run(&mut bus, steps - irq_at), StopReason::Limit, "seed {seed}");
    fingerprint(&cpu)
}

/// `run_cycles` in random slices, counting steps; the interrupt raised after the same
/// number of steps as the others.
fn by_slices(seed: u64) -> (u64, u64, u32, [u32; 32], Vec<u64>, u32) {
    let (mut cpu, mut bus, steps, irq_at) = machine_for(seed);
    let mut r = Rng(seed ^ 0x5555);
    let mut done = 0u64;
    let mut raised = false;
    while done < steps {
        if done == irq_at && !raised {
            cpu.raise_interrupt(4);
            raised = true;
        }
        let goal = if raised { steps } else { irq_at };
        let limit = cpu.cycles + 1 + r.below(40);
        let i0 = cpu.instructions;
        let p0 = cpu.pending_interrupts();
        let stop = cpu.run_cycles(&mut bus, limit, goal - done);
        // Interrupt entries count as steps (run's max_instructions counts them).
        let entries = u64::from(p0 != 0 && cpu.pending_interrupts() == 0);
        done += cpu.instructions - i0 + entries;
        match stop {
            StopReason::CycleLimit => assert!(cpu.cycles >= limit, "seed {seed}"),
            StopReason::Limit => {}
            s => panic!("seed {seed}: {s:?}"),
        }
    }
    fingerprint(&cpu)
}

#[test]
fn step_run_and_slices_agree() {
    for seed in 1..=300 {
        let a = by_steps(seed);
        let b = by_run(seed);
        assert_eq!(a, b, "seed {seed}: step vs run");
        let c = by_slices(seed);
        assert_eq!(a, c, "seed {seed}: step vs run_cycles slices");
        // The counters add up.
        assert_eq!(a.4.iter().sum::<u64>(), a.0, "seed {seed}: rule sum");
    }
}

/// The fast paths (lockstep, RPTS steady state) give exactly the general scheduler's
/// cycles.
#[test]
fn fast_paths_are_exact() {
    for seed in 1..=300 {
        let fast = by_run(seed);
        let (mut cpu, mut bus, steps, irq_at) = machine_for(seed);
        cpu.set_timing_fast_paths(false);
        cpu.run(&mut bus, irq_at);
        cpu.raise_interrupt(4);
        cpu.run(&mut bus, steps - irq_at);
        assert_eq!(fast, fingerprint(&cpu), "seed {seed}: fast paths vs general");
    }
}

#[test]
fn deterministic() {
    for seed in [3, 17, 99] {
        assert_eq!(by_run(seed), by_run(seed));
    }
}

#[test]
fn coverage_of_the_rules() {
    // The random programs exercise most rules (sanity of the generator).
    let mut total = [0u64; c40_emulator::cpu::N_RULES];
    for seed in 1..=300 {
        let f = by_run(seed);
        for (t, v) in total.iter_mut().zip(f.4.iter()) {
            *t += v;
        }
    }
    for r in c40_emulator::cpu::RULES {
        eprintln!("{:28} {}", r.name, total[r.id as usize]);
    }
    use c40_emulator::cpu::RuleId::*;
    for id in [Base, StdTaken, StdNotTaken, RptsSetup, Delayed, Annulled, RegConflict, RegLda, RamDual, FetchWait, DataWait, BusSerial, IrqEntry] {
        if id == Delayed {
            continue; // contributes no cycles by definition
        }
        assert!(total[id as usize] > 0, "{id:?} never contributed");
    }
}

/// The scheduler memo over long runs: every random program loops many times (its memo
/// entries hit from the third pass on), with interrupts at several points; cycles,
/// state and every rule counter equal the general scheduler's.
#[test]
fn memo_is_exact_over_long_runs() {
    let run = |seed: u64, fast: bool| {
        let (mut cpu, mut bus, _, irq_at) = machine_for(seed);
        cpu.set_timing_fast_paths(fast);
        let mut stops = Vec::new();
        for k in 0..4u64 {
            // (a program that overwrites itself may fault: both runs alike)
            stops.push(cpu.run(&mut bus, 4000 + irq_at * k));
            cpu.raise_interrupt(4);
        }
        stops.push(cpu.run(&mut bus, 3000));
        (stops, fingerprint(&cpu))
    };
    for seed in 1..=150 {
        assert_eq!(run(seed, true), run(seed, false), "seed {seed}: memo vs general");
    }
}
