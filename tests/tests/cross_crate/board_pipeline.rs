//! The whole data path of a run on the lab board, with a seed-shaped kernel written in
//! assembly (the C compiler is not needed): prts40's set_ivtp / install_int_vector /
//! load_iif, the seed's DSPLINK set-up of the PC/DMCB (4 kHz), a c_int04 ISR that reads
//! Interrupt Status and Ch0 and stores `y >> 16`, then — after N samples — send_msg of the
//! buffer through DMA to comm port 1 and the LIA to the host. The host gets the count
//! word and the N codes, which must equal the DM's own ADC recording.

use c40_emulator::chip::Stop;
use c40_isr_kernel::asm::{self, AsmOptions};
use c40_isr_kernel::link::{self, cmdfile, Input};
use c40_isr_kernel::runtime;
use c40_peripherals::bench::BenchConfig;
use c40_peripherals::lab_board::{seed_chip, set_record_adc, LabConfig};

const N: u32 = 400;

use crate::SEED_MAP_CMD as CMD;

fn kernel() -> String {
    format!(
        "
        .global _main, _c_int04, _set_ivtp, _install_int_vector, _load_iif
        .global _send_msg, _chk_dma, _buf, _index
        .bss    _buf,{N}
        .bss    _index,1
        .text
_main:  PUSH    AR0             ; the seed's IACK *AR0 with AR0 = 0x300000
        PUSH    DP
        LDI     030H,AR0
        LSH     16,AR0
        IACK    *AR0
        POP     DP
        POP     AR0
        ANDN    2000h,ST        ; INT_DISABLE()
        LDI     -1,R0           ; set_ivtp(DEFAULT)
        PUSH    R0
        CALL    _set_ivtp
        SUBI    1,SP
        LDI     4,R0            ; install_int_vector((void *)c_int04, 0x04)
        PUSH    R0
        PUSH    DP
        LDP     isr_a
        LDI     @isr_a,R0
        POP     DP
        PUSH    R0
        CALL    _install_int_vector
        SUBI    2,SP
        LDI     0B0h,R0         ; load_iif(0x00B0)
        PUSH    R0
        CALL    _load_iif
        SUBI    1,SP
        LDHI    0B000h,AR0      ; carrier.h: DM1_* = 0xB0000300 + n
        OR      300h,AR0
        LDI     *+AR0(1),R0     ; dummy = *DM1_RESET
        LDI     0,R0
        STI     R0,*+AR0(7)     ; *DM1_ROUTE = 0x0000
        LDHI    1,R0
        STI     R0,*+AR0(3)     ; *DM1_INT_MASK = 0x00010000
        LDHI    0B3h,R0
        STI     R0,*+AR0(5)     ; *DM1_AMELIA_CTRL = 0xB30000
        LDHI    0F3h,R0
        STI     R0,*+AR0(5)     ; *DM1_AMELIA_CTRL = 0xF30000
        LDHI    0A8E0h,R0
        STI     R0,*+AR0(7)     ; *DM1_USER_CONTROL = 0xA8E00000
        LDHI    0B390h,R0
        STI     R0,*+AR0(7)     ; *DM1_CONFIGURATION = 0xB3900000
        OR      2000h,ST        ; INT_ENABLE()
wait:   LDP     @_index
        LDI     @_index,R0
        CMPI    {N},R0
        BLT     wait            ; while (index < N)
        ANDN    2000h,ST        ; INT_DISABLE()
        LDI     1,R0
        PUSH    R0              ; step
        LDI     {N},R0
        PUSH    R0              ; count
        LDP     pbuf
        LDI     @pbuf,R0
        PUSH    R0              ; buf
        LDI     1,R0
        PUSH    R0              ; LIA_CHAN_NO
        CALL    _send_msg
        SUBI    4,SP
poll:   LDI     1,R0
        PUSH    R0
        CALL    _chk_dma
        SUBI    1,SP
        LDI     R0,R0
        BNZ     poll
spin:   ADDI    1,R2            ; not a `B $`: the chip stops at a halt loop, and the
        BR      spin            ; FIFO's last words must still go out

_c_int04:
        PUSH    ST
        PUSH    R0
        PUSH    R1
        PUSH    AR0
        PUSH    AR1
        PUSH    DP
        LDHI    0B000h,AR0
        OR      300h,AR0
        LDI     *+AR0(3),R0     ; clear = *DM1_INT_STATUS
        LDI     *AR0,R1         ; y = *DM1_CH0_IN_DATA
        ASH     -16,R1          ; y = y >> 16
        LDP     @_index
        LDI     @_index,R0
        CMPI    {N},R0
        BGE     done
        LDP     pbuf
        LDI     @pbuf,AR1
        ADDI    R0,AR1
        STI     R1,*AR1         ; buf[index] = y
        ADDI    1,R0
        LDP     @_index
        STI     R0,@_index      ; index++
done:   POP     DP
        POP     AR1
        POP     AR0
        POP     R1
        POP     R0
        POP     ST
        RETI

        .data
isr_a:  .word   _c_int04
pbuf:   .word   _buf
        .end
"
    )
}

fn build() -> c40_loader::coff::Coff {
    let obj = asm::assemble(&kernel(), "kernel.asm", &AsmOptions::default()).unwrap_or_else(|d| panic!("{d:?}"));
    let cf = cmdfile::parse(&CMD, "TEST.CMD").unwrap();
    let mut inputs = vec![Input::object("kernel.obj".to_string(), obj.coff)];
    inputs.extend(runtime::link_inputs().unwrap());
    link::link(&inputs, &cf.summary().options).unwrap_or_else(|d| panic!("{d:?}")).coff
}

#[test]
fn dm_to_isr_to_dma_to_lia_to_host() {
    let tmp = tempfile::Builder::new().prefix("c40-board-pipeline-").tempdir().unwrap();
    let dir = tmp.path();
    let csv = dir.join("adc.csv");
    let mut bench = BenchConfig::default();
    set_record_adc(&mut bench, &csv).unwrap();
    let mut cfg = LabConfig::default();
    cfg.dm = cfg.dm.with_lag_seconds(0.01).unwrap();
    // Samples only: the ISR's first N reads are the recording's first N conversions (the
    // zero frames of the calibration delay are `chip`-level behaviour, tested in
    // peripherals' board_cpu).
    cfg.dm.calibration_frames = false;

    let coff = build();
    let (mut chip, lia) = seed_chip(&cfg, bench);
    let entry = c40_loader::load::load(&coff, |a, w| assert!(chip.poke(a, w), "load {a:#x}"));
    chip.cpu.pc = entry.unwrap();
    let host = lia.host(1).unwrap().clone();

    // The host: Read_LIA_Words_32 for the count, then the data, polling between slices.
    let mut got = Vec::new();
    let mut slices = 0;
    while got.len() < (N + 1) as usize {
        let stop = chip.run_for(250_000);
        if let Some(f) = chip.board().fault() {
            panic!("board fault: {f}");
        }
        assert!(matches!(stop, Stop::Limit | Stop::Halt { .. }), "{stop:?} at {}", chip.cpu.pc);
        got.extend(host.pop_n(usize::MAX));
        slices += 1;
        assert!(slices < 400, "{} words after {} cycles", got.len(), chip.cycles());
    }
    let report = chip.board().report();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings.entries());
    let dm = report.dm.unwrap();
    // The ISR read the first N samples; after INT_DISABLE nobody reads, so the DM's later
    // samples are lost (as on the real board while the seed's main loop sends).
    assert_eq!(dm.read, u64::from(N), "{dm:?}");
    assert_eq!(dm.lost + dm.read + 1, dm.produced, "{dm:?}");
    assert_eq!(got[0], N, "the count word first");

    chip.board_mut().finish().unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let rec: Vec<i32> = text
        .lines()
        .skip(1)
        .take(N as usize)
        .map(|l| l.split(',').nth(2).unwrap().trim().parse().unwrap())
        .collect();
    let sent: Vec<i32> = got[1..].iter().map(|&w| w as i32).collect();
    assert_eq!(sent, rec, "the host got exactly the DM's conversions");
    assert!(rec.iter().any(|&c| c != 0));
}

// ---------------------------------------------------------------- comm-port boot

use c40_loader::lab_target::LabTarget;
use c40_loader::netapi::boot::{describe_word, BootTable, NETAPI_TRAILER};
use c40_loader::netapi::{BootFailure, DspStatus, LoadMode, MemCntrlRegs, NetApi, Target};

/// NetAPI's load over the LIA with the C40 running its on-chip boot loader (the ROM's
/// instructions, executed): the program starts at the table's first block — the COFF
/// entry — with every loaded word in place, GMCR/LMCR and IVTP/TVTP as the table carries
/// them, and the registers the loader used back at 0, as after the direct load. The load
/// takes about one LIA word time per table word (the LIA's configured rate).
#[test]
fn comm_boot_runs_the_boot_loader_and_starts_where_the_table_says() {
    let coff = build();
    let entry = coff.entry().unwrap();
    let boot = |mode: LoadMode| {
        let mut api = NetApi::with_seed_config(LabTarget::new(LabConfig::default(), BenchConfig::default()));
        api.set_load_mode(mode);
        api.global_network_reboot().unwrap();
        let h = api.open_processor_id("CPU_A", None).unwrap();
        let info = api.load_and_run_coff_lia(&h, &coff).unwrap();
        (info, api.into_target())
    };
    let (info, t) = boot(LoadMode::CommBoot);
    let (dinfo, d) = boot(LoadMode::Direct);
    let b = info.boot.expect("a comm-port boot");
    let chip = t.chip();
    assert_eq!(chip.cpu.pc, entry, "the program's first fetch is next");
    assert_eq!((chip.cpu.ivtp, chip.cpu.tvtp), (NETAPI_TRAILER.ivtp, NETAPI_TRAILER.tvtp));
    assert_eq!((chip.peek(0x10_0000), chip.peek(0x10_0004)), (Some(0x2F77_8010), Some(0x3DEB_A050)));
    for s in coff.loadable_sections() {
        for (i, &w) in s.words.iter().enumerate() {
            assert_eq!(chip.peek(s.load_addr + i as u32), Some(w), "{} word {i}", s.name);
        }
    }
    // The same start state as the direct load: registers, IVTP/TVTP, PC (only the clock
    // differs).
    let dc = d.chip();
    assert_eq!((dc.cpu.pc, dc.cpu.ivtp, dc.cpu.tvtp), (chip.cpu.pc, chip.cpu.ivtp, chip.cpu.tvtp));
    for r in 0..32u8 {
        if r == 0x18 {
            // IIF's FLAG bits read the IIOF pins once the chip has run (IIOF0-3 high:
            // 0x4444); the direct load has not run yet.
            assert_eq!(chip.cpu.reg(r), 0x4444);
            continue;
        }
        assert_eq!(chip.cpu.reg(r), dc.cpu.reg(r), "register {r}");
    }
    assert_eq!(dinfo.boot, None);
    let table = BootTable::from_sections(
        &coff.loadable_sections().map(|s| (s.load_addr, s.words)).collect::<Vec<_>>(),
        entry,
        MemCntrlRegs::MDC40S1_32K,
        NETAPI_TRAILER,
    )
    .unwrap();
    assert_eq!(b.words, table.to_words().len());
    // One word per LIA word time (250 000 words/s = 100 H1 cycles; the first leaves at
    // once), plus the loader's few instructions after the last word.
    let per = LabConfig::default().lia.cycles_per_word();
    assert!(b.cycles >= (b.words as u64 - 1) * per && b.cycles < b.words as u64 * per + 500, "{b:?}");
    assert_eq!(chip.cpu.next_fetch_cycle(), b.cycles, "the load time ends at the program's first fetch");
}

/// A boot table that goes wrong at run time names the word: the seed's netapi.cfg lists
/// the IDROM at 0x70000000, but the TIM-40 board emulated has no memory there, so a block
/// sent there passes NetAPI's memory-map check and the C40's boot loader faults on its
/// first store. Host-side checks of a corrupted table name the word before anything runs.
#[test]
fn corrupted_boot_tables_name_the_word() {
    let coff = build();
    let entry = coff.entry().unwrap();
    let table = BootTable::from_sections(
        &coff.loadable_sections().map(|s| (s.load_addr, s.words)).collect::<Vec<_>>(),
        entry,
        MemCntrlRegs::MDC40S1_32K,
        NETAPI_TRAILER,
    )
    .unwrap();
    let words = table.to_words();
    let cfg = c40_loader::netapi::NetConfig::seed();
    let cpu = cfg.processor("CPU_A").unwrap().processor.clone();
    let covers = |a: u32, n: u64| cpu.covers(a, n);
    assert!(BootTable::parse(&words, covers).is_ok());
    // block 2's destination: word 2 (GMCR) + 2 + block 1's size word, its destination and data
    let b2 = 2 + 2 + table.blocks[0].words.len();
    assert_eq!(describe_word(&words, b2 + 1).split(", ").nth(1), Some("block 2's size"));
    let mut bad = words.clone();
    bad[b2 + 1] = 0x0000_0800; // into the boot ROM
    let e = BootTable::parse(&bad, covers).unwrap_err();
    assert_eq!(e.word, b2 + 2, "{e}");
    assert!(e.to_string().starts_with(&format!("boot table word {} (0x00000800): block 2", b2 + 2)), "{e}");
    let mut bad = words.clone();
    bad[b2] = 0x00FF_FFFF; // a size past the table's end
    assert_eq!(BootTable::parse(&bad, covers).unwrap_err().word, b2 + 1);
    let cut = &words[..words.len() - 2]; // no TVTP, no IACK address
    let e = BootTable::parse(cut, covers).unwrap_err();
    assert_eq!((e.word, e.value), (words.len() - 1, None), "{e}");
    let mut long = words.clone();
    long.push(7);
    assert_eq!(BootTable::parse(&long, covers).unwrap_err().word, words.len() + 1);
    let mut bad = words.clone();
    bad[b2 + 1] = 0x0800_0000; // in no page of the memory map
    assert!(BootTable::parse(&bad, covers).unwrap_err().to_string().contains("outside the processor's memory map"));

    // At run time: block 2 to the IDROM (in the map, not on the board).
    let mut bad = words.clone();
    bad[b2 + 1] = 0x7000_0000;
    assert!(BootTable::parse(&bad, covers).is_ok(), "the map has the IDROM");
    let mut t = LabTarget::new(LabConfig::default(), BenchConfig::default());
    t.reboot().unwrap();
    let f: BootFailure = t.comm_boot(1, &bad, entry, 25_000_000).unwrap_err();
    assert!(matches!(f.dsp.status, DspStatus::Faulted(ref m) if m.contains("70000000")), "{f:?}");
    // The loader had taken block 2's size, destination and first data word when its
    // store faulted.
    assert_eq!(f.consumed, b2 + 3, "{f:?}");
    assert!(describe_word(&bad, f.consumed).contains("block 2's data word 1 of"), "{}", describe_word(&bad, f.consumed));
    assert!(f.dsp.pc < c40_emulator::chip::bootrom::ROM_END, "stopped in the boot loader: {f:?}");
}
