//! Wait states on the chip: the board's RDY timing ([`Board::wait_states`]) and the
//! memory-interface control registers reach the pipeline through `Bus::access_timing`
//! and are counted exactly once.
mod chip_common;
use c40_emulator::bus::Bus;
use c40_emulator::chip::{Stop, C40};
use c40_emulator::cpu::RuleId;
use chip_common::*;

const CODE: u32 = 0x2FFC00; // RAM1: fetches never wait

/// `LDI @0x300010,R0` (local bus, STRB0) then `B $`; run to the halt.
fn run(waits: u64, lmcr: u32) -> C40<TestBoard> {
    let mut b = TestBoard::new();
    b.waits = waits;
    b.mem.load(0x300010, &[1234]);
    let mut c = chip(b, CODE);
    load(&mut c, CODE, &[ldi(0x30, DP), ldi_dir(0x0010, R0), br(CODE + 2)]);
    c.sys.write(0x100004, lmcr).unwrap();
    assert!(matches!(c.run_until(10_000), Stop::Halt { .. }));
    assert_eq!(c.cpu.reg(R0), 1234);
    c
}

#[test]
fn board_wait_states_are_counted_once() {
    let base = run(0, 0);
    assert_eq!(base.cpu.rule_cycles()[RuleId::DataWait as usize], 0);
    // Reset LMCR (SWW0 = 00): the board's RDY decides; the read costs 1 + 3 (ref §4.3):
    // 3 cycles more than zero-wait, all of them rule mem.data_wait.
    let slow = run(3, 0);
    assert_eq!(slow.cycles() - base.cycles(), 3);
    assert_eq!(slow.cpu.rule_cycles()[RuleId::DataWait as usize], 3);
}

#[test]
fn strobe_settings_combine_with_the_board() {
    let base = run(0, 0).cycles();
    // STRB0 fields (rules table), STRB ACTIVE 31: the whole bus on STRB0
    let sww = |m: u32, wtcnt: u32| m << 4 | wtcnt << 6 | 31 << 24;
    // SWW 01: the internal count only (board's 3 ignored): 2
    assert_eq!(run(3, sww(1, 2)).cycles() - base, 2);
    // SWW 10: whichever ends first: min(3, 5) = 3
    assert_eq!(run(3, sww(2, 5)).cycles() - base, 3);
    // SWW 11: both: max(3, 5) = 5
    assert_eq!(run(3, sww(3, 5)).cycles() - base, 5);
}

#[test]
fn strobe_active_selects_strb1() {
    let base = run(0, 0x1F00_0000).cycles();
    // STRB ACTIVE (bits 28–24) = 7: STRB0 serves bus offsets below 2^21 words; 0x300010
    // is above, on STRB1, whose fields apply (SWW1 bits 15–14 = 01, WTCNT1 18–16 = 4).
    let ctl = 7 << 24 | 1 << 14 | 4 << 16 | 1 << 4 | 1 << 6;
    assert_eq!(run(3, ctl).cycles() - base, 4);
    // STRB ACTIVE 31: all of the bus is STRB0 (SWW0 01, WTCNT0 1)
    let ctl = 31 << 24 | 1 << 14 | 4 << 16 | 1 << 4 | 1 << 6;
    assert_eq!(run(3, ctl).cycles() - base, 1);
}
