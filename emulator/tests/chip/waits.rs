//! Wait states on the chip: the board's RDY timing ([`Board::wait_states`]) and the
//! memory-interface control registers reach the pipeline through `Bus::access_timing`
//! and are counted exactly once.
use crate::chip_common;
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

/// The fast data path (`Bus::read_plain`/`write_plain`: on-chip RAM and the plain banks'
/// pages served from one lookup) against the full map decode. The same random programs
/// of loads and stores run twice: as they are, and with a watchpoint set on an address
/// nothing touches, which sends every data access down the full path (`System::read` /
/// `write` / `access_timing`) and changes nothing else. Cycle counts, registers, rule
/// cycles, memory and the board's log of device accesses (with their timestamps) must be
/// identical. The programs touch on-chip RAM, a bank with whole 4K-word pages, a bank
/// whose first and last pages it covers only partly, walks that run off each bank's end
/// into the board's own memory, a device word, the memory-interface control registers
/// (their writes change the wait states and empty the timing cache) and the timer
/// counter, and store instruction words over the program's own code in a bank (the
/// decode cache must see them).
mod fast_path {
    use super::*;
    use c40_emulator::bus::{BusError, FlatBus};
    use c40_emulator::chip::board::PlainBank;
    use c40_emulator::chip::debug::WatchKind;
    use c40_emulator::chip::{Board, ExtAccess, Reply};
    use c40_emulator::isa::{Ind, Instr, Op, Src};

    const BANK_A: u32 = 0x30_0000; // 0x2000 words: two whole table pages
    const BANK_B: u32 = 0x8000_0100; // 0x2000 words: partial first and last table pages
    const DEVICE: u32 = 0xB000_0300;
    const CODE: u32 = BANK_A;

    struct BankBoard {
        banks: Vec<PlainBank>,
        other: FlatBus,
        reads: u32,
        log: Vec<(u64, u32, bool, u32)>,
    }

    impl Board for BankBoard {
        fn read(&mut self, a: &ExtAccess) -> Result<Reply, BusError> {
            let value = if a.addr == DEVICE {
                self.reads += 1;
                self.reads
            } else {
                self.other.read(a.addr)?
            };
            self.log.push((a.cycle, a.addr, false, value));
            Ok(Reply { value, waits: 0 })
        }
        fn write(&mut self, a: &ExtAccess, value: u32) -> Result<u64, BusError> {
            self.log.push((a.cycle, a.addr, true, value));
            self.other.write(a.addr, value)?;
            Ok(0)
        }
        /// RDY per 1K-word page (the `Board::take_plain_banks` rule), 2 on the device.
        fn wait_states(&self, addr: u32, _kind: c40_emulator::chip::AccessKind) -> u32 {
            if addr == DEVICE {
                2
            } else {
                (addr >> 10) % 3
            }
        }
        fn iiof(&self) -> u8 {
            0xF
        }
        fn next_event(&self) -> Option<u64> {
            None
        }
        fn advance(&mut self, _cycle: u64) {}
        fn is_plain(&self, addr: u32) -> bool {
            addr != DEVICE
        }
        fn take_plain_banks(&mut self) -> Vec<PlainBank> {
            std::mem::take(&mut self.banks)
        }
        fn peek(&self, addr: u32) -> Option<u32> {
            Some(self.other.peek(addr))
        }
        fn poke(&mut self, addr: u32, value: u32) -> bool {
            self.other.load(addr, &[value]);
            true
        }
    }

    struct Rng(u64);
    impl Rng {
        fn below(&mut self, n: u32) -> u32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 % n as u64) as u32
        }
    }

    const IND: fn(u8) -> Src = |ar| Src::Ind(Ind { mode: 0x04, ar, disp: 1 }); // *ARn++(1)

    /// One random data instruction (or a DP change, or a code overwrite pair's store).
    fn any(rng: &mut Rng, body: u32) -> Vec<Instr> {
        let r = rng.below(7) as u8; // R0–R6
        let ar = rng.below(5) as u8; // AR0–AR4
        let off = [0x0000, 0x0010, 0x03FF, 0x0400, 0x0300, 0x0024, 0x0004, 0x0000][rng.below(8) as usize];
        match rng.below(12) {
            0 => vec![ldi_dir(off as u16, r)],
            1 => vec![sti_dir(r, off as u16 | 0x800)],
            2 => vec![gen(Op::LDI, IND(ar), r)],
            3 => vec![Instr::Store { op: Op::STI, src: r, dst: IND(ar) }],
            4 => vec![gen(Op::LDF, IND(ar), r)],
            5 => vec![Instr::Store { op: Op::STF, src: r, dst: IND(ar) }],
            6 => vec![gen(Op::ADDI, IND(ar), r)],
            7 => vec![gen(Op::MPYF, Src::Direct(off as u16), r)],
            // DP: the code's bank page, the device's page, bank B, the peripheral bus
            8 => vec![ldi([0x30, 0xFFFF_B000, 0xFFFF_8000, 0x10, 0x2F][rng.below(5) as usize], DP)],
            // a memory-interface control register write (LMCR or GMCR): new waits
            9 => {
                // STRB ACTIVE 30 (bits 28–24; LDHI), SWW0 and WTCNT0 random
                let v = (rng.below(4) << 4) | (rng.below(8) << 8);
                let hi = gen(Op::LDHI, Src::Imm(0x1E00 << 16), R1);
                vec![ldi(0x10, DP), hi, or(v, R1), sti_dir(R1, [0, 4][rng.below(2) as usize])]
            }
            // overwrite a word of the body with R7 (an encoded `LDI 77,R6`)
            10 => vec![ldi(0x30, DP), sti_dir(7, (rng.below(body)) as u16)],
            _ => vec![ldi_dir(0x0300, r)],
        }
    }

    fn program(seed: u64) -> Vec<Instr> {
        let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
        let body = 40;
        let mut p = Vec::new();
        while p.len() < body as usize {
            p.extend(any(&mut rng, body));
        }
        p.truncate(body as usize);
        p.push(br(CODE));
        p
    }

    fn run(seed: u64, full_path: bool) -> (C40<BankBoard>, Vec<u32>) {
        let board = BankBoard {
            banks: vec![
                PlainBank { base: BANK_A, words: (0..0x2000).map(|k| k * 3 + 1).collect() },
                PlainBank { base: BANK_B, words: (0..0x2000).map(|k| k ^ 0x5A5A).collect() },
            ],
            other: FlatBus::new(),
            reads: 0,
            log: Vec::new(),
        };
        let mut c = C40::new(board);
        let prog = program(seed);
        for (k, i) in prog.iter().enumerate() {
            let a = CODE + k as u32;
            assert!(c.poke(a, c40_emulator::encode::encode(i, a).unwrap()));
        }
        let ar = [0x2F_F900, BANK_A + 0x400, BANK_A + 0x1FF8, BANK_B + 0xEF8, BANK_B + 0x1FF8];
        for (k, &a) in ar.iter().enumerate() {
            c.cpu.r[AR0 as usize + k] = a;
        }
        for r in 0..7 {
            c.cpu.r[r] = 0x100 * r as u32 + seed as u32;
        }
        c.cpu.r[7] = c40_emulator::encode::encode(&ldi(77, R6), 0).unwrap();
        c.cpu.r[DP as usize] = 0x30;
        c.cpu.pc = CODE;
        if full_path {
            c.add_watchpoint(0x7000_0000, WatchKind::ReadWrite);
        }
        c.run_until(8_000);
        let mut mem = Vec::new();
        for (base, n) in [(0x2F_F800, 0x800), (BANK_A, 0x2010), (BANK_B - 0x100, 0x2110)] {
            mem.extend((base..base + n).map(|a| c.peek(a).unwrap_or(0xDEAD)));
        }
        (c, mem)
    }

    #[test]
    fn matches_the_full_map_decode() {
        for seed in 1..=40 {
            let (fast, fm) = run(seed, false);
            let (full, um) = run(seed, true);
            assert!(fast.cpu.instructions > 100, "seed {seed}: {} instructions", fast.cpu.instructions);
            assert_eq!(fast.cycles(), full.cycles(), "seed {seed}: cycles");
            assert_eq!(fast.cpu.instructions, full.cpu.instructions, "seed {seed}");
            assert_eq!(fast.cpu.r, full.cpu.r, "seed {seed}: registers");
            assert_eq!(fast.cpu.exp, full.cpu.exp, "seed {seed}: exponents");
            assert_eq!(fast.cpu.rule_cycles(), full.cpu.rule_cycles(), "seed {seed}: rules");
            assert!(fm == um, "seed {seed}: memory");
            assert_eq!(fast.sys.board.log, full.sys.board.log, "seed {seed}: device log");
        }
    }
}
