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
