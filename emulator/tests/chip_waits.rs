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
    // STRB0 fields (chip::memif: SWW0 bits 5–4, WTCNT0 10–8), STRB ACTIVE 30: the whole
    // bus on STRB0
    let sww = |m: u32, wtcnt: u32| m << 4 | wtcnt << 8 | 30 << 24;
    // SWW 01: the internal count only (board's 3 ignored): 2
    assert_eq!(run(3, sww(1, 2)).cycles() - base, 2);
    // SWW 00: the board's RDY only (WTCNT 5 ignored, no cap): 3
    assert_eq!(run(3, sww(0, 5)).cycles() - base, 3);
    // SWW 10 [U]: whichever ends first: min(3, 5) = 3
    assert_eq!(run(3, sww(2, 5)).cycles() - base, 3);
    // SWW 11 [U]: both: max(3, 5) = 5
    assert_eq!(run(3, sww(3, 5)).cycles() - base, 5);
}

#[test]
fn strobe_active_selects_strb1() {
    let base = run(0, 0x1F00_0000).cycles();
    // STRB ACTIVE (bits 28–24) = 20: STRB0 serves bus offsets below 2^21 words; 0x300010
    // is above, on STRB1, whose fields apply (SWW1 bits 7–6 = 01, WTCNT1 13–11 = 4).
    let ctl = 20 << 24 | 1 << 6 | 4 << 11 | 1 << 4 | 1 << 8;
    assert_eq!(run(3, ctl).cycles() - base, 4);
    // STRB ACTIVE 21: 2^22 words = 0x400000 > 0x300010: STRB0 (SWW0 01, WTCNT0 1)
    let ctl = 21 << 24 | 1 << 6 | 4 << 11 | 1 << 4 | 1 << 8;
    assert_eq!(run(3, ctl).cycles() - base, 1);
}

/// The seed's module: NetAPI programs LSI's MDC40S1_32K LMCR 0x3DEBA050 (reference
/// memory-interface §2.1). The report (§4.1.2) calls the module's SRAM banks "zero wait
/// state", and the decode gives STRB0 (everything below 0x40000000) SWW 01 / WTCNT 0: the
/// pipeline charges no wait state to the `.bss` read at 0x300010, even on a board whose
/// RDY would add 3. The PEROM at 0x40000000 is on STRB1: SWW 01 / WTCNT 4.
#[test]
fn seed_lmcr_gives_zero_wait_sram() {
    let c = run(3, 0x3DEB_A050);
    assert_eq!(c.cpu.rule_cycles()[RuleId::DataWait as usize], 0, "no wait state on the local SRAM");
    let t = |addr| c40_emulator::chip::memif::strobe_waits(0x3DEB_A050, addr, 3);
    use c40_emulator::bus::Strobe;
    assert_eq!(t(0x30_0010), (Strobe::Strb0, 0));
    assert_eq!(t(0x4000_0000), (Strobe::Strb1, 4), "PEROM: 4 wait states");
    assert_eq!(t(0x7000_0000), (Strobe::Strb1, 4), "IDROM: 4 wait states");
}

/// One row of the reference's decode table (`c4x-memory-interface.md` §2 and §2.2): the
/// fields as the reference lists them, decoded by hand (or by its script) from the value.
struct Row {
    value: u32,
    sww: [u8; 2],
    wtcnt: [u8; 2],
    pagesize: [u8; 2],
    active: u8,
    /// STRB0's extent from the bus's start, words (None = the whole bus).
    strb0_words: Option<u64>,
    switch: bool,
}

const fn row(value: u32, sww: [u8; 2], wtcnt: [u8; 2], pagesize: [u8; 2], active: u8, strb0_words: Option<u64>, switch: bool) -> Row {
    Row { value, sww, wtcnt, pagesize, active, strb0_words, switch }
}

const ALL: Option<u64> = None;
const fn below(n: u64) -> Option<u64> {
    Some(n)
}

/// Every GMCR/LMCR value of the reference file, with its row.
const TABLE: &[Row] = &[
    // §2: LSI-H (the seed's NetAPI header), LSI-C44, Helios, RTEMS, Ariel, Spectrum
    row(0x3DEB_A050, [1, 1], [0, 4], [14, 29], 29, below(0x4000_0000), true), // MDC40S1_32K LMCR
    row(0x2F77_8010, [1, 0], [0, 0], [30, 14], 15, below(0x1_0000), true),    // MDC40S1_32K GMCR
    row(0x3EEB_8550, [1, 1], [5, 0], [14, 29], 30, ALL, true),                // MDC40S1_32K_PEROM LMCR
    row(0x3DEC_2050, [1, 1], [0, 4], [16, 29], 29, below(0x4000_0000), true), // MDC40S2_128K LMCR
    row(0x303B_C010, [1, 0], [0, 0], [15, 7], 16, below(0x2_0000), true),     // MDC40S2_128K GMCR
    row(0x3EE9_0550, [1, 1], [5, 0], [4, 29], 30, ALL, true),                 // MDC40S2_128K_PEROM LMCR
    row(0x3DEA_2540, [0, 1], [5, 4], [8, 29], 29, below(0x4000_0000), true),  // MDC40D LMCR
    row(0x1E73_8510, [1, 0], [5, 0], [14, 14], 30, ALL, false),               // MDC40T1 LMCR
    row(0x344A_4000, [0, 0], [0, 0], [9, 9], 20, below(0x20_0000), true),     // MDC40B1 GMCR
    row(0x3DBC_8010, [1, 0], [0, 0], [18, 23], 29, below(0x4000_0000), true), // LSI-C44 GMCR
    row(0x3D74_A050, [1, 1], [0, 4], [18, 14], 29, below(0x4000_0000), true), // LSI-C44 LMCR
    row(0x3E39_FFF0, [3, 3], [7, 7], [7, 7], 30, ALL, true),                  // Helios "same as C40 reset"
    row(0x3EF7_8050, [1, 1], [0, 0], [30, 30], 30, ALL, true),                // RTEMS c4xsim
    row(0x154D_4010, [1, 0], [0, 0], [21, 9], 21, below(0x40_0000), false),   // Helios DSP1 LBCR
    row(0x1DEA_4000, [0, 0], [0, 0], [9, 29], 29, below(0x4000_0000), false), // Ariel global, external only
    row(0x1DEA_4050, [1, 1], [0, 0], [9, 29], 29, below(0x4000_0000), false), // Ariel global, internal only
    row(0x3D84_0000, [0, 0], [0, 0], [16, 16], 29, below(0x4000_0000), true), // Spectrum F5
    row(0x1E4A_4000, [0, 0], [0, 0], [9, 9], 30, ALL, false),                 // Hunt HEPC2 (HEL-ID), MDC40B1 LMCR
    row(0x3D74_8010, [1, 0], [0, 0], [18, 14], 29, below(0x4000_0000), true), // LSI-C44 "for node A"
    // §2.2: the rest of LSI-H's module table
    row(0x1EEA_0000, [0, 0], [0, 0], [8, 29], 30, ALL, false),                // MDC40D GMCR
    row(0x3EEA_2540, [0, 1], [5, 4], [8, 29], 30, ALL, true),                 // MDC40D_PEROM LMCR
    row(0x0F73_8000, [0, 0], [0, 0], [14, 14], 15, below(0x1_0000), false),   // MDC40T1 GMCR
    row(0x1E84_0510, [1, 0], [5, 0], [16, 16], 30, ALL, false),               // MDC40T2 LMCR
    row(0x1084_0000, [0, 0], [0, 0], [16, 16], 16, below(0x2_0000), false),   // MDC40T2 GMCR
    row(0x354A_4000, [0, 0], [0, 0], [9, 9], 21, below(0x40_0000), true),     // MDC40B2 GMCR
    row(0x364A_4000, [0, 0], [0, 0], [9, 9], 22, below(0x80_0000), true),     // MDC40B3 GMCR
];

#[test]
fn reference_values_decode_to_their_rows() {
    use c40_emulator::bus::Strobe;
    use c40_emulator::chip::memif::MemIfControl;
    for r in TABLE {
        let d = MemIfControl::decode(r.value);
        let got = (
            [d.strb[0].sww, d.strb[1].sww],
            [d.strb[0].wtcnt, d.strb[1].wtcnt],
            [d.strb[0].pagesize, d.strb[1].pagesize],
            d.strb_active,
            d.strb0_words(),
            d.strb_switch,
        );
        assert_eq!(got, (r.sww, r.wtcnt, r.pagesize, r.active, r.strb0_words, r.switch), "{:#010x}", r.value);
        assert_eq!((d.enables, d.high), (0, 0), "{:#010x}: bits 3–0 and 31–30 are 0 in every value found", r.value);
        // the strobe boundary: the last STRB0 word and the first STRB1 word
        if let Some(n) = r.strb0_words {
            assert_eq!(d.strobe_of((n - 1) as u32), Strobe::Strb0);
            assert_eq!(d.strobe_of(n as u32), Strobe::Strb1);
        } else {
            assert_eq!(d.strobe_of(0x7FFF_FFFF), Strobe::Strb0);
        }
    }
}
