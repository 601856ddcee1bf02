//! Idle fast-forward on vs off: a seed-like busy loop (`while (index <= 3000)` on a global
//! the ISR changes) with a 4 kHz level interrupt on IIOF1, 10 emulated seconds. Both runs
//! must end in the same state; the wall times are printed (`cargo test --release -p
//! c40-emulator --test chip_fast_forward -- --nocapture`).
mod chip_common;
use c40_emulator::chip::sched::Rate;
use c40_emulator::chip::{Stop, C40};
use c40_emulator::isa::{Ind, Op, Src};
use chip_common::*;
use std::time::Instant;

const MAIN: u32 = 0x8000_0000;
const INDEX: u16 = 0x0100; // 0x300100 with DP = 0x30
const R2: u8 = 2;
const R3: u8 = 3;

/// The machine on a board whose every external access has `waits` wait states (RDY).
fn machine_with_waits(waits: u64) -> C40<TestBoard> {
    let mut board = TestBoard::new();
    board.waits = waits;
    board.periodic = Some((Rate::new(25_000_000, 4000, 0), 1, 1));
    let mut c = chip(board, MAIN);
    let l = MAIN + 3;
    load(
        &mut c,
        MAIN,
        &[
            ldi(0x30, DP),
            ldi(0, R0),
            sti_dir(R0, INDEX),
            ldi_dir(INDEX, R1), // L
            cmpi(3000, R1),
            b(LE, l),
            ldi(0, R1),
            sti_dir(R1, INDEX),
            addi(1, R6),
            br(l),
        ],
    );
    let at_ar0 = Src::Ind(Ind { mode: 0x18, ar: 0, disp: 0 });
    load(
        &mut c,
        isr(4),
        &[
            gen(Op::PUSH, Src::Reg(ST), ST),
            gen(Op::LDI, at_ar0, R2), // read the board's status: releases IIOF1
            ldi_dir(INDEX, R3),
            addi(1, R3),
            sti_dir(R3, INDEX),
            addi(1, R5),
            gen(Op::POP, Src::Reg(ST), ST),
            reti(),
        ],
    );
    c.cpu.r[AR0 as usize] = ACK_ADDR;
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = 0xB0;
    c
}

struct Outcome {
    cycles: u64,
    instructions: u64,
    regs: [u32; 32],
    index: u32,
    acks: u64,
}

fn run(ff: bool, cycles: u64) -> (Outcome, f64, c40_emulator::chip::FastForwardStats) {
    run_waits(ff, cycles, 0)
}

fn run_waits(ff: bool, cycles: u64, waits: u64) -> (Outcome, f64, c40_emulator::chip::FastForwardStats) {
    let mut c = machine_with_waits(waits);
    c.fast_forward = ff;
    let t = Instant::now();
    assert_eq!(c.run_until(cycles), Stop::Limit);
    let wall = t.elapsed().as_secs_f64();
    let o = Outcome {
        cycles: c.cycles(),
        instructions: c.cpu.instructions,
        regs: c.cpu.r,
        index: c.peek(0x300100).unwrap(),
        acks: c.board().acks,
    };
    (o, wall, c.ff_stats)
}

fn same(a: &Outcome, b: &Outcome) {
    assert_eq!(a.cycles, b.cycles);
    assert_eq!(a.instructions, b.instructions);
    assert_eq!(a.regs, b.regs);
    assert_eq!(a.index, b.index);
    assert_eq!(a.acks, b.acks);
}

#[test]
fn fast_forward_on_and_off_agree_over_ten_seconds() {
    let ten_s = 250_000_000;
    let (on, t_on, st) = run(true, ten_s);
    let (off, t_off, _) = run(false, ten_s);
    println!(
        "fast-forward on: {t_on:.3} s wall, off: {t_off:.3} s wall ({} emulated cycles = 10 s; {} jumps skipped {} cycles)",
        on.cycles, st.jumps, st.cycles_skipped
    );
    same(&on, &off);
    // 4 kHz for 10 s: the interrupt at exactly 10 s is still pending
    assert_eq!(on.regs[R5 as usize], 40_000 - 1);
    assert_eq!(on.regs[R6 as usize], (40_000 - 1) / 3001);
    assert!(st.cycles_skipped > ten_s / 2, "{st:?}");
}

#[test]
fn same_program_twice_gives_the_same_result() {
    let (a, _, _) = run(true, 30_000_000);
    let (b, _, _) = run(true, 30_000_000);
    same(&a, &b);
    // and the unforwarded run over a shorter span, against partial spans
    let (c, _, _) = run(false, 3_000_001);
    let (d, _, _) = run(true, 3_000_001);
    same(&c, &d);
}

#[test]
fn fast_forward_agrees_with_wait_states() {
    // Every fetch and data access 1 + 2 cycles (the pipeline places the waits): 0.4
    // emulated seconds, fast-forward on and off identical.
    let span = 10_000_000;
    let (on, _, st) = run_waits(true, span, 2);
    let (off, _, _) = run_waits(false, span, 2);
    same(&on, &off);
    assert_eq!(on.regs[R5 as usize], 1600 - 1, "4 kHz for 0.4 s");
    println!("with wait states: {st:?}");
}

/// Random programs on the chip, run in one long `run_until` (the CPU runs up to each
/// event), in one step per slice, in short random slices, and with fast-forward off: the
/// same cycles, registers, memory, ISR statistics and board traffic. Each program is an
/// outer loop reloading its pointers around an inner DB loop of random instructions
/// (on-chip and external operands, parallel multiply-adds, RPTS, timer-counter reads on
/// the peripheral bus, DIE/IIE writes, IACK), with timer 0 interrupting at a random
/// period and the board's 4 kHz IIOF1 source, both with ISRs of their own.
#[test]
fn random_programs_give_the_same_run_in_any_slicing() {
    use c40_emulator::bus::Bus;
    use c40_emulator::isa::{Cond, Ind, Instr, PSrc, Target};
    struct Rng(u64);
    impl Rng {
        fn below(&mut self, n: u64) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0 % n
        }
    }
    let ind = |mode: u8, ar: u8| Ind { mode, ar, disp: if matches!(mode, 0 | 4 | 5) { 1 } else { 0 } };
    let body = |r: &mut Rng| -> Vec<Instr> {
        let ar = r.below(3) as u8;
        let d = r.below(5) as u8;
        match r.below(13) {
            0 => vec![addi(r.below(99) as u32, d)],
            1 => vec![gen(Op::LDI, Src::Ind(ind([4, 5, 0x18][r.below(3) as usize], ar)), d)],
            2 => vec![Instr::Store { op: Op::STI, src: d, dst: Src::Ind(ind(4, ar)) }],
            3 | 4 => vec![Instr::ParMpy {
                op: Op::MPYF3,
                add_op: Op::ADDF3,
                ma: PSrc::Ind(ind(4, ar)),
                mb: PSrc::Ind(ind(4, r.below(3) as u8)),
                aa: PSrc::Reg(0),
                ab: PSrc::Reg(2),
                d1: 0,
                d2: 2,
            }],
            5 => vec![gen(Op::RPTS, Src::Imm(r.below(5) as u32), 0x1B), addi(1, d)],
            6 => vec![gen(Op::LDI, Src::Direct(0x0024), d)], // timer 0 counter (DP 0x10)
            7 => vec![gen(Op::OR, Src::Imm(0), DIE)],          // a flag write that changes nothing
            8 => vec![gen(Op::LDI, Src::Imm(1), IIE)],          // ETINT0 (kept)
            9 => vec![gen(Op::IACK, Src::Ind(ind(0x18, ar)), 0)],
            10 => vec![gen(Op::PUSH, Src::Reg(d), d), gen(Op::POP, Src::Reg(4), 4)],
            _ => vec![gen(Op::CMPI, Src::Imm(r.below(3) as u32), d)],
        }
    };
    let base = 0x8000_0000u32;
    for seed in 1..=40u64 {
        let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let mut prog = vec![ldi(0x10, DP)];
        for (ar, p) in [(AR0, 0x2FF900u32), (9, 0x0030_0200), (10, 0x8000_4000)] {
            prog.push(gen(Op::LDHI, Src::Imm(p & 0xFFFF_0000), ar));
            prog.push(or(p & 0xFFFF, ar));
        }
        prog.push(ldi(2 + r.below(30) as u32, 15));
        let head = base + prog.len() as u32;
        for _ in 0..1 + r.below(8) {
            prog.extend(body(&mut r));
        }
        prog.push(Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 7, target: Target::Abs(head) });
        prog.push(br(base));
        let period = 50 + r.below(2000) as u32;
        let run = |cap: Option<u64>, ff: bool| {
            let mut board = TestBoard::new();
            board.periodic = Some((Rate::new(25_000_000, 4000, 0), 1, 1));
            let mut c = chip(board, base);
            load(&mut c, base, &prog);
            load(&mut c, isr(2), &[addi(1, R6), gen(Op::PUSH, Src::Reg(R6), R6), gen(Op::POP, Src::Reg(R5), R5), reti()]);
            let at_ack = Src::Ind(Ind { mode: 0x18, ar: 3, disp: 0 });
            load(&mut c, isr(4), &[gen(Op::LDI, at_ack, 7), addi(1, 6), reti()]);
            c.cpu.r[11] = ACK_ADDR; // AR3
            c.cpu.r[ST as usize] = GIE;
            c.cpu.r[IIE as usize] = 1;
            c.cpu.r[IIF as usize] = 0xB0;
            c.sys.write(0x100028, period).unwrap();
            c.sys.write(0x100020, 0x2C1).unwrap();
            c.fast_forward = ff;
            c.set_slice_cap(cap);
            let stop = c.run_until(400_000);
            let mut h = 0xcbf2_9ce4_8422_2325u64;
            for a in (0x2FF800..0x30_0000).chain(0x30_0000..0x30_0800).chain(0x8000_3C00..0x8000_4800) {
                h = (h ^ c.peek(a).unwrap_or(0) as u64).wrapping_mul(0x100_0000_01b3);
            }
            let isrs = (*c.isr_stats(2), *c.isr_stats(4));
            (format!("{stop:?}"), c.cycles(), c.cpu.instructions, c.cpu.r, c.cpu.exp, c.cpu.pc, h, isrs, c.board().acks)
        };
        let long = run(None, true);
        assert!(long.7 .0.taken > 10 && long.7 .1.taken > 10, "seed {seed}: {:?}", long.7);
        assert_eq!(run(Some(1), true), long, "seed {seed}: one step per slice");
        assert_eq!(run(Some(2 + r.below(40)), true), long, "seed {seed}: short slices");
        assert_eq!(run(None, false), long, "seed {seed}: fast-forward off");
    }
}
