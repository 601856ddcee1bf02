//! IIOF pins, IIF flags and interrupt timing on the chip.
//!
//! Latency (pipeline model, reference §6.5/§6.6): a request raised at cycle N (the pin
//! sampled in cycle N) is acknowledged at the first fetch slot after N that may take it
//! (GIE, no delay slots, no RPTS): N + 1 in straight-line single-cycle code. The ISR's
//! first instruction is fetched at ack + 5 and is in E at ack + 8 (CPU rule irq.latency,
//! C4x guide p.7-20 "≥ 8 cycles"): N + 9 = `IRQ_LATENCY_FROM_REQUEST` after the request.
//!
//! Main here runs from external local memory (zero-wait, cache off): one cycle per ADDI,
//! instruction k of a straight line (k = 0, 1, …) in E at cycle k + 1 and fetched at k − 2;
//! `BR` costs 4 (rule flow.standard). `run_until(L)` runs the steps fetched before L.
use crate::chip_common;
use c40_emulator::chip::{Stop, C40};
use chip_common::*;

const MAIN: u32 = 0x300000;
const V_IIOF1: u32 = 4;

/// Main: 200 × `ADDI 1,R0`, then `BR MAIN`. ISR of IIOF1: `ADDI 1,R5`, then `instr`s, RETI.
fn program(c: &mut C40<TestBoard>, isr_body: &[c40_emulator::isa::Instr]) {
    let mut main = vec![addi(1, R0); 200];
    main.push(br(MAIN));
    load(c, MAIN, &main);
    let mut body = vec![addi(1, R5)];
    body.extend_from_slice(isr_body);
    body.push(reti());
    load(c, isr(V_IIOF1), &body);
}

fn level_iif1() -> u32 {
    0xB0 // FUNC1 | TYPE1 (level) | EIIOF1
}

#[test]
fn level_iiof1_reaches_the_isr_at_the_documented_latency() {
    use c40_emulator::chip::rules::IRQ_LATENCY_FROM_REQUEST;
    assert_eq!(IRQ_LATENCY_FROM_REQUEST, 9);
    let n = 1000;
    let board = TestBoard::new().at(n, 0b1101).at(n + 3, 0xF);
    let mut c = chip(board, MAIN);
    program(&mut c, &[]);
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = level_iif1();
    assert_eq!(c.run_until(n + 1), Stop::Limit);
    assert_eq!(c.cpu.reg(R5), 0);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0x40, "FLAG1 set at cycle N while the pin is low");
    assert!(c.cpu.pc >= MAIN && c.cpu.pc < MAIN + 201);
    assert_eq!(c.run_until(n + 2), Stop::Limit);
    assert_eq!(c.cpu.pc, isr(V_IIOF1), "acknowledged at N + 1");
    assert_eq!(c.cpu.last_interrupt_ack(), n + 1);
    assert_eq!(c.cpu.reg(ST) & GIE, 0);
    // Passes are 204 cycles (200 ADDIs + BR 4): cycle 1001 is the fetch slot of the
    // instruction in E at 1004 = 4·204 + 188, the 188th ADDI of pass 4 (MAIN + 187): the
    // return address.
    assert_eq!(c.peek(c.cpu.reg(SP)).unwrap(), MAIN + 187);
    c.run_until(n + 6);
    assert_eq!(c.cpu.reg(R5), 0, "the ISR's first instruction is fetched at ack + 5");
    c.run_until(n + 7);
    assert_eq!(c.cpu.reg(R5), 1);
    assert_eq!(c.cycles(), n + IRQ_LATENCY_FROM_REQUEST, "ISR's first E at N + 9");
}

#[test]
fn gie_masks_until_set() {
    let board = TestBoard::new().at(100, 0b1101);
    let mut c = chip(board, MAIN);
    // Main sets GIE at MAIN+150 (instead of an ADDI).
    program(&mut c, &[]);
    load(&mut c, MAIN + 150, &[or(GIE, ST)]);
    c.cpu.r[IIF as usize] = level_iif1();
    // The OR (MAIN + 150) is fetched at 148 and in E at 151.
    c.run_until(148);
    assert_eq!(c.cpu.reg(R5), 0, "GIE = 0: not taken");
    assert_eq!(c.cpu.reg(ST) & GIE, 0);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0x40, "but the flag is set");
    c.run_until(149);
    assert_eq!(c.cpu.reg(ST) & GIE, GIE);
    assert_eq!(c.cpu.pc, MAIN + 151, "not taken before the OR");
    // The model lets the new GIE act at the next fetch slot (149, that of MAIN + 151):
    // no instruction after a GIE change is needed on the C40 (RTEMS, reference §6.1).
    c.run_until(150);
    assert_eq!(c.cpu.pc, isr(V_IIOF1));
    assert_eq!(c.cpu.last_interrupt_ack(), 149);
    assert_eq!(c.peek(c.cpu.reg(SP)).unwrap(), MAIN + 151);
}

#[test]
fn no_interrupt_inside_delay_slots() {
    // MAIN: 10 ADDIs, BRD MAIN+20 at MAIN+10 (fetched at 8), slots MAIN+11..13 fetched at
    // 9, 10, 11, the target MAIN+20 at 12. The pin falls at 9: the fetch boundaries 10
    // and 11 are slots (held, reference §6.5 step 0), the acknowledge is at 12.
    let mut c = chip(TestBoard::new().at(9, 0b1101), MAIN);
    let mut main = vec![addi(1, R0); 40];
    main[10] = c40_emulator::isa::Instr::Branch {
        op: c40_emulator::isa::Op::BRD,
        cond: c40_emulator::isa::Cond::U,
        target: c40_emulator::isa::Target::Abs(MAIN + 20),
    };
    main[39] = br(MAIN + 39);
    load(&mut c, MAIN, &main);
    load(&mut c, isr(V_IIOF1), &[addi(1, R5), reti()]);
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = level_iif1();
    c.run_until(12);
    assert_eq!(c.cpu.reg(R0), 13, "10 + 3 slots");
    assert_eq!(c.cpu.pc, MAIN + 20, "slots done, at the target");
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0x40, "requested since 9");
    c.run_until(13);
    assert_eq!(c.cpu.pc, isr(V_IIOF1));
    assert_eq!(c.cpu.last_interrupt_ack(), 12);
    assert_eq!(c.peek(c.cpu.reg(SP)).unwrap(), MAIN + 20, "returns to the branch target");
}

#[test]
fn level_still_low_after_reti_re_enters() {
    // Pin low from 100 to 200: the ISR re-enters while low. Entry acknowledged at a: the
    // ISR's ADDI in E at a + 8, NOP a + 9, RETI a + 10 (standard: refill, next fetch slot
    // a + 11), where the still-low level is acknowledged again: a = 101, 112, …, 200
    // (the pin's release at 200 is seen by the fetch slots after 200): 10 entries.
    let mut c = chip(TestBoard::new().at(100, 0b1101).at(200, 0xF), MAIN);
    program(&mut c, &[NOP]);
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = level_iif1();
    c.run_until(300);
    assert_eq!(c.cpu.reg(R5), 10);
    assert_eq!(c.cpu.last_interrupt_ack(), 200);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0, "flag follows the released pin");
    // Main ran the ADDIs fetched before 101 (MAIN + 0..102: 103) and, after the last
    // RETI (E at 210), those fetched at 211..299 (89): 192.
    assert_eq!(c.cpu.reg(R0), 192);
}

#[test]
fn edge_while_gie_clear_is_latched_and_taken_when_gie_is_set() {
    // Edge mode (OR 90h,IIF style): a 2-cycle low pulse at 50 while GIE = 0.
    let mut c = chip(TestBoard::new().at(50, 0b1101).at(52, 0xF), MAIN);
    program(&mut c, &[]);
    load(&mut c, MAIN + 120, &[or(GIE, ST)]);
    c.cpu.r[IIF as usize] = 0x90;
    c.run_until(100);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0x40, "latched");
    assert_eq!(c.cpu.reg(R5), 0);
    // The OR at MAIN + 120 is fetched at 118; the latched flag is acknowledged at the
    // next fetch slot, 119.
    c.run_until(119);
    assert_eq!(c.cpu.reg(ST) & GIE, GIE);
    assert_eq!(c.cpu.reg(R5), 0);
    c.run_until(120);
    assert_eq!(c.cpu.pc, isr(V_IIOF1), "taken right after GIE was set");
    assert_eq!(c.cpu.last_interrupt_ack(), 119);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0, "the acknowledge cleared the flag");
    c.run_until(400);
    assert_eq!(c.cpu.reg(R5), 1, "taken once");
}

#[test]
fn func_without_eiiof_requests_nothing() {
    // FUNC1 | TYPE1 without EIIOF1: the CPU's own check (bit 4n) would accept; the chip
    // must not raise the request.
    let mut c = chip(TestBoard::new().at(10, 0b1101), MAIN);
    program(&mut c, &[]);
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = 0x30;
    c.run_until(500);
    assert_eq!(c.cpu.reg(R5), 0);
    assert_eq!(c.cpu.reg(IIF) & 0x40, 0x40);
}

#[test]
fn iack_is_an_external_cycle_the_board_sees() {
    use c40_emulator::chip::AccessKind;
    let mut b = TestBoard::new();
    b.log = Some(Vec::new());
    let mut c = chip(b, 0x2FF900);
    load(
        &mut c,
        0x2FF900,
        &[
            ldi(0x30, DP),
            gen(c40_emulator::isa::Op::IACK, c40_emulator::isa::Src::Direct(0x0042), 0),
            br(0x2FF902),
        ],
    );
    c.run_until(10);
    let log = c.board().log.as_ref().unwrap();
    let iack: Vec<_> = log.iter().filter(|a| a.kind == AccessKind::Iack).collect();
    assert_eq!(iack.len(), 1, "{log:?}");
    assert_eq!((iack[0].addr, iack[0].cycle), (0x300042, 1));
}

#[test]
fn timer_interrupts_on_exact_cycles_with_the_isr() {
    // Timer 0, period 50 → TINT0 every 100 cycles; the ISR counts in R5.
    let mut c = chip(TestBoard::new(), MAIN);
    let mut main = vec![addi(1, R0); 200];
    main.push(br(MAIN));
    load(&mut c, MAIN, &main);
    load(&mut c, isr(2), &[addi(1, R5), reti()]);
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIE as usize] = 1;
    use c40_emulator::bus::Bus;
    c.sys.write(0x100028, 50).unwrap();
    c.sys.write(0x100020, 0x2C1).unwrap(); // started at cycle 0
    // TINT0 at 100k is acknowledged at the first fetch slot after 100k: 100k + 1 in
    // straight-line code, up to 100k + 4 when main's `BR` refill (4 cycles) is in the way.
    // The first one exactly: at 100 main is in its first straight line.
    c.run_until(101);
    assert_eq!(c.cpu.reg(R5), 0);
    c.run_until(102);
    assert_eq!((c.cpu.pc, c.cpu.last_interrupt_ack()), (isr(2), 101));
    for k in 2..=20u64 {
        c.run_until(100 * k + 1);
        assert_eq!(c.cpu.reg(R5) as u64, k - 1, "before the entry after {}", 100 * k);
        c.run_until(100 * k + 5);
        let ack = c.cpu.last_interrupt_ack();
        assert!(ack > 100 * k && ack <= 100 * k + 4, "entry after {}: {ack}", 100 * k);
    }
}
