//! The board under the emulated C40: the seed's DSPLINK set-up executed by the CPU, a tiny
//! IIOF1 ISR that reads Interrupt Status and the two channels and counts, for each of the
//! eight register sets over 10 emulated seconds; a slow ISR losing samples; unmapped
//! accesses stopping the CPU; the LIA on comm port 1 under a CPU writer.

use c40_emulator::chip::{Board, Stop, C40};
use c40_emulator::cpu::Fault;
use c40_emulator::isa::{Cond, Ind, Instr, Op, Src, Target};
use c40_emulator::regs::num::{AR0, IIF, R0, SP, ST};

const R1: u8 = 1;
const R3: u8 = 3;
const R4: u8 = 4;
const R5: u8 = 5;
const R6: u8 = 6;
const R7: u8 = 7;
const AR1: u8 = 9;

use c40_peripherals::amelia::SEED_SETS;
use c40_peripherals::bench::BenchConfig;
use c40_peripherals::dmcb::F_H1_HZ;
use c40_peripherals::lab_board::{lab_chip, LabBoard, LabConfig};
use c40_peripherals::lia::LiaConfig;
use c40_peripherals::tim40::Tim40Board;
use c40_peripherals::warnings::{BoardFault, UnmappedPolicy};

const GIE: u32 = 0x2000;
const MAIN: u32 = 0x8000_0000;
const ISR: u32 = 0x8000_1000;
const IVTP: u32 = 0x002F_F800;
const NE: u8 = 0x06;

fn gen(op: Op, src: Src, dst: u8) -> Instr {
    Instr::Gen { op, src, dst }
}
/// `LDHI v,dst`: `v << 16`.
fn ldhi(v: u16, dst: u8) -> Instr {
    gen(Op::LDHI, Src::Imm(u32::from(v) << 16), dst)
}
fn or(v: u32, dst: u8) -> Instr {
    gen(Op::OR, Src::Imm(v), dst)
}
fn ldi(v: u32, dst: u8) -> Instr {
    gen(Op::LDI, Src::Imm(v), dst)
}
fn addi(v: u32, dst: u8) -> Instr {
    gen(Op::ADDI, Src::Imm(v), dst)
}
/// `*+ARn(d)`, `ar` a register number (AR0..AR7).
fn ind(ar: u8, d: u8) -> Src {
    Src::Ind(Ind {
        mode: 0,
        ar: ar - AR0,
        disp: d,
    })
}
fn ldi_ind(ar: u8, d: u8, dst: u8) -> Instr {
    gen(Op::LDI, ind(ar, d), dst)
}
fn sti_ind(src: u8, ar: u8, d: u8) -> Instr {
    Instr::Store {
        op: Op::STI,
        src,
        dst: ind(ar, d),
    }
}
fn br(t: u32) -> Instr {
    Instr::Branch {
        op: Op::BR,
        cond: Cond::U,
        target: Target::Abs(t),
    }
}
fn bcond(c: u8, t: u32) -> Instr {
    Instr::Branch {
        op: Op::Bcond,
        cond: Cond(c),
        target: Target::Abs(t),
    }
}
fn reti() -> Instr {
    Instr::Return {
        op: Op::RETIcond,
        cond: Cond::U,
    }
}

fn load<B: Board>(c: &mut C40<B>, base: u32, prog: &[Instr]) {
    for (k, i) in prog.iter().enumerate() {
        let a = base + k as u32;
        let w = c40_emulator::encode::encode(i, a).unwrap_or_else(|e| panic!("{i:?}: {e}"));
        assert!(c.poke(a, w), "poke {a:#x}");
    }
}

/// The seed's set-up (App. B) with AMELIA Control `ctrl` (CM6 = 1 value) and User Control
/// `uc`, then IIOF1 level-triggered (`load_iif(0xB0)`), GIE, and `B $`. AR0 = 0xB0000300.
fn seed_main(ctrl: u8, uc: u16) -> Vec<Instr> {
    vec![
        ldhi(0xB000, AR0),
        or(0x300, AR0),
        ldi_ind(AR0, 1, R0), // dummy = *DM1_RESET
        ldi(0, R1),
        sti_ind(R1, AR0, 7), // *DM1_ROUTE = 0
        ldhi(0x0001, R1),
        sti_ind(R1, AR0, 3), // *DM1_INT_MASK = 0x00010000
        ldhi(u16::from(ctrl & !0x40), R1),
        sti_ind(R1, AR0, 5), // *DM1_AMELIA_CTRL = 0xB30000
        ldhi(u16::from(ctrl), R1),
        sti_ind(R1, AR0, 5), // *DM1_AMELIA_CTRL = 0xF30000
        ldhi(uc, R1),
        sti_ind(R1, AR0, 7), // *DM1_USER_CONTROL
        ldhi(0xB390, R1),
        sti_ind(R1, AR0, 7), // *DM1_CONFIGURATION = 0xB3900000
        ldi(0xB0, IIF),      // load_iif(0x00B0)
        or(GIE, ST),         // INT_ENABLE()
        br(MAIN + 17),       // B $
    ]
}

/// ISR: status (clears IIOF1), Ch0 → R6, Ch1 → R7, R5 += 1, RETI; `delay` NOP-free
/// padding (an `RPTS`-less busy loop: R3 counts down) after the status read.
fn isr(delay: u32) -> Vec<Instr> {
    let mut v = vec![ldi_ind(AR0, 3, R4)];
    if delay > 0 {
        let top = ISR + 2;
        v.push(ldi(delay, R3));
        v.push(gen(Op::SUBI, Src::Imm(1), R3)); // top
        v.push(bcond(NE, top));
    }
    v.extend([
        ldi_ind(AR0, 0, R6),
        ldi_ind(AR0, 4, R7),
        addi(1, R5),
        reti(),
    ]);
    v
}

fn chip(
    cfg: &LabConfig,
    bench: BenchConfig,
    main: &[Instr],
    isr_body: &[Instr],
) -> C40<LabBoard<Tim40Board>> {
    let (mut c, _lia) = lab_chip(Tim40Board::new(), cfg, bench);
    c.cpu.ivtp = IVTP;
    for v in 0..64 {
        assert!(c.poke(IVTP + v, ISR));
    }
    c.cpu.r[SP as usize] = 0x002F_FB00;
    load(&mut c, MAIN, main);
    load(&mut c, ISR, isr_body);
    c.cpu.pc = MAIN;
    c
}

fn quiet_bench() -> BenchConfig {
    let mut b = BenchConfig::default();
    b.excitation.force_rms_n = 0.5;
    b
}

#[test]
fn cpu_isr_counts_exactly_fs_times_ten_on_exact_cycles() {
    for (fs, ctrl, uc) in SEED_SETS {
        let mut cfg = LabConfig::default(); // 1.0 s calibration delay
        cfg.dm.calibration_frames = false; // samples only (the frames: the next test)
        let mut c = chip(&cfg, quiet_bench(), &seed_main(ctrl, uc), &isr(0));
        c.board_mut().dm_mut().unwrap().enable_interrupt_log();
        assert_eq!(c.run_until(2_000), Stop::Limit);
        let dm = c.board().dm().unwrap();
        assert!(dm.warnings().is_empty(), "{:?}", dm.warnings().entries());
        assert_eq!(dm.sample_rate().unwrap().hz(), f64::from(fs));
        let first = dm.first_sample_cycle().unwrap();
        assert!(first > F_H1_HZ && first < F_H1_HZ + 2_000, "{first}");
        let end = first + 10 * F_H1_HZ;
        assert_eq!(c.run_until(end), Stop::Limit);
        let n = 10 * u64::from(fs);
        assert_eq!(c.cpu.reg(R5) as u64, n, "{fs} Hz: ISR entries in 10 s");
        let dm = c.board().dm().unwrap();
        let log = dm.interrupt_log();
        // + the sample due exactly at `end` (its ISR has not run yet).
        assert_eq!(log.len() as u64, n + 1);
        for (j, &(asserted, released)) in log.iter().enumerate().take(n as usize) {
            assert_eq!(
                asserted,
                first + j as u64 * F_H1_HZ / u64::from(fs),
                "{fs} Hz: sample {j}"
            );
            let lat = released.unwrap() - asserted;
            assert!(
                lat < 40,
                "{fs} Hz: sample {j} acknowledged after {lat} cycles"
            );
        }
        let k = dm.counters();
        assert_eq!(
            (k.produced, k.read, k.lost, k.unacknowledged),
            (n + 1, n, 0, 0),
            "{fs} Hz"
        );
        // The ISR's last read: Ch0's code in D31-D16.
        assert_eq!(c.cpu.reg(R6) & 0xFFFF, 0);
        assert!(c.board().fault().is_none());
    }
}

/// The default DM delivers zero frames during its 1.0 s calibration delay (§5.4.1's flat
/// region): at each rate, lag·fs − 1 frames one period apart before sample 0, each taken
/// by the ISR, reading 0 codes; none counts as a sample, none is lost.
#[test]
fn cpu_isr_runs_on_zero_frames_during_calibration() {
    for (fs, ctrl, uc) in SEED_SETS {
        let cfg = LabConfig::default();
        let mut c = chip(&cfg, quiet_bench(), &seed_main(ctrl, uc), &isr(0));
        c.board_mut().dm_mut().unwrap().enable_interrupt_log();
        assert_eq!(c.run_until(300), Stop::Limit);
        let dm = c.board().dm().unwrap();
        let first = dm.first_sample_cycle().unwrap();
        let period = F_H1_HZ / u64::from(fs);
        let frames = u64::from(fs) - 1;
        assert_eq!(dm.first_frame_cycle(), Some(first - frames * F_H1_HZ / u64::from(fs)), "{fs} Hz");
        // Up to just before sample 0: every frame taken, all zero.
        assert_eq!(c.run_until(first - 1), Stop::Limit);
        assert_eq!(c.cpu.reg(R5) as u64, frames, "{fs} Hz: ISR entries during calibration");
        assert_eq!(c.cpu.reg(R6) & 0xFFFF_0000, 0);
        assert_eq!(c.cpu.reg(R7) & 0xFFFF_0000, 0);
        let dm = c.board().dm().unwrap();
        let k = dm.counters();
        assert_eq!((k.calibration_frames, k.produced, k.read, k.lost, k.unacknowledged), (frames, 0, 0, 0, 0), "{fs} Hz");
        let log = dm.interrupt_log();
        assert_eq!(log.len() as u64, frames);
        for (i, &(asserted, _)) in log.iter().enumerate() {
            assert_eq!(asserted, first - (frames - i as u64) * F_H1_HZ / u64::from(fs), "{fs} Hz: frame {i}");
        }
        // Then the samples, as without frames.
        assert_eq!(c.run_until(first + 10 * period + period / 2), Stop::Limit);
        let k = c.board().dm().unwrap().counters();
        assert_eq!((k.produced, k.read, k.lost), (11, 11, 0), "{fs} Hz");
        assert_eq!(c.cpu.reg(R5) as u64, frames + 11);
    }
}

#[test]
fn cpu_slow_isr_loses_samples() {
    // 4 kHz (6250 cycles); the ISR spends ~3 × 4000 cycles between the status read and the
    // data reads, so the next sample overwrites the current one before it is read.
    let mut cfg = LabConfig::default();
    cfg.dm.lag_cycles = 1000;
    let mut c = chip(&cfg, quiet_bench(), &seed_main(0xF3, 0xA8E0), &isr(4000));
    c.run_until(1_000 + 1000 * 6250);
    let k = c.board().dm().unwrap().counters();
    assert!(k.produced >= 999, "{k:?}");
    assert!(k.lost > 100, "{k:?}");
    // Every sample was either read or lost (the latest may still be waiting).
    assert!(k.produced - (k.read + k.lost) <= 1, "{k:?}");
    assert!((c.cpu.reg(R5) as u64) < k.produced);
}

#[test]
fn cpu_unmapped_access_stops_with_address_and_pc() {
    let cfg = LabConfig::default();
    // LDI *+AR0(0),R0 with AR0 = 0xB0000100 (DSPLINK space 2: nothing fitted).
    let main = [
        ldhi(0xB000, AR0),
        or(0x100, AR0),
        ldi_ind(AR0, 0, R0),
        br(MAIN + 3),
    ];
    let mut c = chip(&cfg, quiet_bench(), &main, &isr(0));
    let stop = c.run_until(100);
    let pc = match stop {
        Stop::Fault(Fault::Bus { pc, addr, write }) => {
            assert_eq!((addr, write), (0xB000_0100, false));
            pc
        }
        other => panic!("{other:?}"),
    };
    assert_eq!(pc, MAIN + 2);
    let f = c.board_mut().take_fault().unwrap().with_pc(pc);
    let msg = f.to_string();
    assert!(matches!(
        f,
        BoardFault::Unmapped {
            addr: 0xB000_0100,
            ..
        }
    ));
    assert!(
        msg.contains("0xb0000100")
            && msg.contains("DSPLINK space 2")
            && msg.contains("PC 0x80000002"),
        "{msg}"
    );

    // Outside DSPLINK: the TIM-40 map.
    let main = [ldhi(0x5000, AR0), ldi_ind(AR0, 0, R0), br(MAIN + 2)];
    let mut c = chip(&cfg, quiet_bench(), &main, &isr(0));
    assert!(matches!(
        c.run_until(100),
        Stop::Fault(Fault::Bus {
            addr: 0x5000_0000,
            ..
        })
    ));
    assert!(c
        .board()
        .fault()
        .unwrap()
        .to_string()
        .contains("TIM-40 memory map"));

    // Warn mode: reads 0, counted, the program goes on.
    let cfg = LabConfig {
        unmapped: UnmappedPolicy::Warn,
        ..LabConfig::default()
    };
    let main = [
        ldhi(0xB000, AR0),
        or(0x100, AR0),
        ldi(7, R0),
        ldi_ind(AR0, 0, R0),
        ldhi(0x5000, AR1),
        sti_ind(R0, AR1, 0),
        br(MAIN + 6),
    ];
    let mut c = chip(&cfg, quiet_bench(), &main, &isr(0));
    assert_eq!(c.run_until(100), Stop::Halt { pc: MAIN + 6 });
    assert_eq!(c.cpu.reg(R0), 0);
    let u = c.board().unmapped_counts();
    assert_eq!((u.reads, u.writes), (1, 1));
    let w = c.board().warnings();
    assert!(
        w.contains("0xb0000100") && w.contains("0x50000000"),
        "{:?}",
        w.entries()
    );
}

/// The CPU writes 0, 1, 2, … to port 1's output FIFO (0x100052) as fast as it can; the
/// LIA takes a word per 2500 cycles (10 000 words/s).
fn writer(n: u32) -> (C40<LabBoard<Tim40Board>>, c40_peripherals::lia::LiaHost) {
    let cfg = LabConfig {
        lia: LiaConfig {
            words_per_second: 10_000.0,
            ..LiaConfig::default()
        },
        ..LabConfig::default()
    };
    let top = MAIN + 3;
    let main = [
        ldhi(0x0010, AR1),
        or(0x52, AR1),
        ldi(0, R0),
        Instr::Store {
            op: Op::STI,
            src: R0,
            dst: Src::Ind(Ind::plain(AR1 - AR0)),
        }, // top
        addi(1, R0),
        gen(Op::CMPI, Src::Imm(n), R0),
        bcond(NE, top),
        // Not a `B $` (the chip stops at a halt loop while the FIFO still drains).
        addi(1, R3),
        br(MAIN + 7),
    ];
    let (mut c, lia) = lab_chip(Tim40Board::new(), &cfg, quiet_bench());
    load(&mut c, MAIN, &main);
    c.cpu.pc = MAIN;
    let host = lia.host(1).unwrap().clone();
    (c, host)
}

#[test]
fn cpu_writer_on_comm_port_1_slow_lia_complete_in_order() {
    // The writer stalls on the full FIFO (READY), the LIA paces the link; every word
    // arrives, in order, and the host reads them afterwards.
    let n = 200u32;
    let (mut c, host) = writer(n);
    let stop = c.run_until(u64::from(n) * 2500 + 50_000);
    assert_eq!(stop, Stop::Limit);
    assert_eq!(c.cpu.reg(R0), n);
    assert_eq!(host.available(), n as usize);
    assert_eq!(host.pop_n(1000), (0..n).collect::<Vec<_>>());
    let k = host.counters();
    assert_eq!(k.words_to_host, u64::from(n));
    assert!(k.rate_stall_cycles > u64::from(n - 10) * 2000, "{k:?}");
    assert_eq!(k.host_full_stall_cycles, 0);
    assert!(c.cpu.reg(R3) > 0, "the writer finished within the run");
}

/// Same writer, run in 10 000-cycle slices with the host reading between them: a CPU FIFO
/// write whose READY wait crosses the slice limit stays held (the STI's bus cycle goes on
/// in the next slice), so every word arrives, in order.
#[test]
fn cpu_writer_across_run_slices_loses_nothing() {
    let n = 200u32;
    let (mut c, host) = writer(n);
    let mut got = Vec::new();
    for _ in 0..1000 {
        c.run_for(10_000);
        got.extend(host.pop_n(3));
        if got.len() >= n as usize {
            break;
        }
    }
    assert_eq!(got, (0..n).collect::<Vec<_>>());
}
