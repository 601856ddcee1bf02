//! The NetAPI mirror against the scripted mock target: loading (sections, memory-interface
//! registers, entry point), return codes, reads that can never be satisfied (halted,
//! faulted, idle, silent: a code and the DSP's state, never a hang), writes, float
//! conversion, checkReturnCode.

use c40_emulator::float::F40;
use c40_loader::coff::{self, styp, Coff, Section};
use c40_loader::netapi::mock::{ScriptEnd, ScriptTarget};
use c40_loader::netapi::{
    c4x_to_ieee, check_return_code, ieee_to_c4x, BootDone, BootFailure, DspState, DspStatus, LoadMode,
    MemCntrlRegs, NetApi, Rc, RunStop, Target, TargetError, GMCR_ADDR, LMCR_ADDR,
};
use proptest::prelude::*;
use std::sync::mpsc;
use std::time::Duration;

const H1: u64 = 25_000_000;

/// Run `f` on a thread; fail the test if it takes longer than 20 s of wall time.
fn within<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(20))
        .expect("the NetAPI call did not return (hang)")
}

fn section(name: &str, flags: u32, addr: u32, data: Vec<u32>) -> Section {
    let mut s = Section::with_data(name, flags, data);
    s.paddr = addr;
    s.vaddr = addr;
    s
}

/// An executable laid out like the seed's .cmd: .text in ERAM2, .data in ERAM0, .cinit in
/// IRAM1, .bss without data.
fn exe() -> Vec<u8> {
    let mut c = Coff::new_executable(0x8000_0001);
    c.sections.push(section(
        ".text",
        styp::TEXT,
        0x8000_0000,
        vec![0x1111_0000, 0x1111_0001, 0x1111_0002],
    ));
    c.sections.push(section(
        ".data",
        styp::DATA,
        0x0030_0000,
        vec![0x2222_0000, 0x2222_0001],
    ));
    c.sections.push(section(
        ".cinit",
        styp::DATA,
        0x002F_FC00,
        vec![0x3333_0000],
    ));
    let mut bss = Section::new(".bss", styp::BSS);
    bss.paddr = 0x0030_0002;
    bss.vaddr = 0x0030_0002;
    bss.size = 100;
    c.sections.push(bss);
    c.finish_executable();
    coff::to_bytes(&c).unwrap()
}

/// A direct load (the script's times then count from cycle 0).
fn session(t: ScriptTarget) -> (NetApi<ScriptTarget>, c40_loader::netapi::ProcId) {
    let mut api = NetApi::with_seed_config(t);
    api.set_load_mode(LoadMode::Direct);
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    api.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
    (api, h)
}

#[test]
fn load_writes_sections_then_memory_interface_then_starts_at_entry() {
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    api.set_load_mode(LoadMode::Direct);
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    assert_eq!(h.name(), "CPU_A");
    let info = api.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
    assert_eq!(info.entry, 0x8000_0001);
    assert_eq!(
        info.regs,
        MemCntrlRegs {
            gmcr: 0x2F77_8010,
            lmcr: 0x3DEB_A050
        }
    );
    assert_eq!(
        info.sections,
        [
            (".text".to_string(), 0x8000_0000, 3),
            (".data".to_string(), 0x0030_0000, 2),
            (".cinit".to_string(), 0x002F_FC00, 1)
        ]
    );
    let t = api.target();
    assert_eq!(
        t.writes,
        [
            (0x8000_0000, vec![0x1111_0000, 0x1111_0001, 0x1111_0002]),
            (0x0030_0000, vec![0x2222_0000, 0x2222_0001]),
            (0x002F_FC00, vec![0x3333_0000]),
            (GMCR_ADDR, vec![0x2F77_8010]),
            (LMCR_ADDR, vec![0x3DEB_A050]),
        ]
    );
    assert_eq!((GMCR_ADDR, LMCR_ADDR), (0x0010_0000, 0x0010_0004));
    assert_eq!(t.entry, Some(0x8000_0001));
    // IVTP/TVTP as NetAPI's boot trailer carries them (LSI's IVTP_ADDR, TVTP_ADDR).
    assert_eq!(t.vector_pointers, Some((0x002F_F800, 0x002F_F800)));
    assert_eq!(t.state().status, DspStatus::Running);
    assert_eq!(t.reboots, 1);
    assert!(t.word(0x0030_0002).is_none(), ".bss is not loaded");
    let calls: Vec<(&str, u16)> = api
        .calls()
        .iter()
        .map(|c| (c.function, c.rc.code()))
        .collect();
    assert_eq!(
        calls,
        [
            ("Global_Network_Reboot", 0),
            ("Open_Processor_ID", 0),
            ("Load_And_Run_File_LIA", 0)
        ]
    );

    // Memory-interface values given to Open_Processor_ID are the ones written.
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    api.global_network_reboot().unwrap();
    let regs = MemCntrlRegs {
        gmcr: 0x1234_5678,
        lmcr: 0x9ABC_DEF0,
    };
    let h = api.open_processor_id("CPU_A", Some(regs)).unwrap();
    api.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
    assert_eq!(api.target().word(GMCR_ADDR), Some(0x1234_5678));
    assert_eq!(api.target().word(LMCR_ADDR), Some(0x9ABC_DEF0));
}

/// netapi.cfg's `Module_Type` selects the GMCR/LMCR pair Load_And_Run_File_LIA programs,
/// from LSI's module table (the values as the reference `c4x-memory-interface.md` §0/§2
/// quotes LSI's c4xapp.h: MDC40S1_32K, MDC40S2_128K, MDC40D, MDC40T1_32K, MDC40B1 and the
/// PEROM variants). An unknown type is RC_UNKNOWN_MODULE_TYPE naming the file, line and
/// column of its `Module_Type:` value.
#[test]
fn module_type_selects_the_memory_interface_values() {
    let cases: &[(&str, u32, u32)] = &[
        ("MDC40S1", 0x2F77_8010, 0x3DEB_A050),
        ("MDC40S1_32K", 0x2F77_8010, 0x3DEB_A050),
        ("MDC40S2", 0x303B_C010, 0x3DEC_2050),
        ("MDC40D", 0x1EEA_0000, 0x3DEA_2540),
        ("MDC40T1", 0x0F73_8000, 0x1E73_8510),
        ("MDC40B1", 0x344A_4000, 0x1E4A_4000),
        ("MDC40S1_PEROM", 0x2F77_8010, 0x3EEB_8550),
        ("MDC40S2_128K_PEROM", 0x303B_C010, 0x3EE9_0550),
        ("mdc40d_perom", 0x1EEA_0000, 0x3EEA_2540),
    ];
    for &(module, gmcr, lmcr) in cases {
        let text = c40_loader::netapi::SEED_NETAPI_CFG.replace("Module_Type: MDC40S1", &format!("Module_Type: {module}"));
        let cfg = c40_loader::netapi::cfg::parse(&text, "n.cfg").unwrap();
        let mut api = NetApi::new(cfg, ScriptTarget::new(H1));
        api.global_network_reboot().unwrap();
        let h = api.open_processor_id("CPU_A", None).unwrap();
        let info = api.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
        assert_eq!(info.regs, MemCntrlRegs { gmcr, lmcr }, "{module}");
        assert_eq!(api.target().word(GMCR_ADDR), Some(gmcr), "{module}");
        assert_eq!(api.target().word(LMCR_ADDR), Some(lmcr), "{module}");
    }
    let text = c40_loader::netapi::SEED_NETAPI_CFG.replace("Module_Type: MDC40S1", "Module_Type: MDC40Q9");
    let line = text.lines().position(|l| l.contains("MDC40Q9")).unwrap() + 1;
    let col = text.lines().nth(line - 1).unwrap().find("MDC40Q9").unwrap() + 1;
    let cfg = c40_loader::netapi::cfg::parse(&text, "n.cfg").unwrap();
    let mut api = NetApi::new(cfg, ScriptTarget::new(H1));
    api.global_network_reboot().unwrap();
    let e = api.open_processor_id("CPU_A", None).unwrap_err();
    assert_eq!(e.rc, Rc::UnknownModuleType);
    assert!(e.detail.starts_with(&format!("n.cfg:{line}:{col}: Module_Type `MDC40Q9`")), "{e}");
    assert!(e.detail.contains("MDC40S1") && e.detail.contains("MDC40T1"), "the known types are listed: {e}");
}

/// `--load comm-boot` (the default): the COFF becomes a boot table — GMCR, LMCR, the block
/// that starts at the entry point first (its section split there), then every section in
/// file order (the split one's head in its place), a 0, then IVTP, TVTP and the IACK address (C4x guide §10.3; Helios
/// tload.c's stream) — and the target boots from it. The memory, the memory-interface
/// values, IVTP/TVTP and the entry point come out as the direct load leaves them.
#[test]
fn comm_boot_streams_a_boot_table_with_the_same_result_as_direct() {
    let mut direct = NetApi::with_seed_config(ScriptTarget::new(H1));
    direct.set_load_mode(LoadMode::Direct);
    direct.global_network_reboot().unwrap();
    let h = direct.open_processor_id("CPU_A", None).unwrap();
    let di = direct.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
    assert_eq!((di.mode, di.boot), (LoadMode::Direct, None));

    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    assert_eq!(api.load_mode(), LoadMode::CommBoot, "the default");
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    let info = api.load_and_run_bytes_lia(&h, &exe(), "T.OUT").unwrap();
    let t = api.target();
    assert_eq!(
        t.boot_tables,
        [vec![
            0x2F77_8010, 0x3DEB_A050, // GMCR, LMCR
            2, 0x8000_0001, 0x1111_0001, 0x1111_0002, // .text from the entry
            1, 0x8000_0000, 0x1111_0000, // the head of .text, in its file place
            2, 0x0030_0000, 0x2222_0000, 0x2222_0001, // .data
            1, 0x002F_FC00, 0x3333_0000, // .cinit
            0, 0x002F_F800, 0x002F_F800, 0x0030_0000, // end; IVTP, TVTP, IACK (LSI's)
        ]]
    );
    assert!(t.writes.is_empty(), "nothing written behind the boot loader's back");
    assert_eq!(t.memory(), direct.target().memory());
    assert_eq!(t.vector_pointers, direct.target().vector_pointers);
    assert_eq!(t.entry, Some(0x8000_0001));
    assert_eq!((info.mode, info.boot.map(|b| b.words)), (LoadMode::CommBoot, Some(20)));
}

#[test]
fn load_from_a_file() {
    let tmp = tempfile::Builder::new().prefix("c40-host-netapi-").tempdir().unwrap();
    let dir = tmp.path();
    let p = dir.join("C40SDOF.OUT");
    std::fs::write(&p, exe()).unwrap();
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    assert_eq!(
        api.load_and_run_file_lia(&h, &p).unwrap().entry,
        0x8000_0001
    );
    let missing = api
        .load_and_run_file_lia(&h, &dir.join("NONE.OUT"))
        .unwrap_err();
    assert_eq!(missing.rc, Rc::CannotOpenFile);
}

#[test]
fn return_codes() {
    let t = || ScriptTarget::new(H1);
    // Open: unknown processor.
    let mut api = NetApi::with_seed_config(t());
    assert_eq!(
        api.open_processor_id("CPU_B", None).unwrap_err().code(),
        0x16
    );
    // Load before the reboot.
    let h = api.open_processor_id("CPU_A", None).unwrap();
    assert_eq!(
        api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap_err().rc,
        Rc::InvalidPathToDsp
    );
    api.global_network_reboot().unwrap();
    // Not COFF / not an executable.
    assert_eq!(
        api.load_and_run_bytes_lia(&h, b"not a coff file", "T")
            .unwrap_err()
            .rc,
        Rc::InvalidFormat
    );
    let mut obj = Coff::new_object();
    obj.sections
        .push(section(".text", styp::TEXT, 0x8000_0000, vec![1]));
    let e = api.load_and_run_coff_lia(&h, &obj).unwrap_err();
    assert_eq!((e.rc, e.code()), (Rc::InvalidFormat, 5));
    // A section outside netapi.cfg's memory map (DSPLINK), then one running off BANK2's end.
    for (addr, len) in [(0xB000_0300u32, 1usize), (0x8000_7FFF, 2)] {
        let mut c = Coff::new_executable(0x8000_0000);
        c.sections
            .push(section(".text", styp::TEXT, addr, vec![0; len]));
        c.finish_executable();
        assert_eq!(
            api.load_and_run_coff_lia(&h, &c).unwrap_err().rc,
            Rc::InvalidAddress
        );
    }
    assert!(
        api.target().writes.is_empty(),
        "nothing is written before the checks pass"
    );
    // A good load, then a second one without a reboot.
    api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap();
    assert_eq!(
        api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap_err().rc,
        Rc::PathAlreadyLoaded
    );
    // Closed handles.
    let h2 = h.clone();
    api.close_processor_id(h).unwrap();
    assert_eq!(
        api.close_processor_id(h2.clone()).unwrap_err().rc,
        Rc::InvalidProcessorId
    );
    assert_eq!(
        api.read_lia_words_32(&h2, &mut [0; 1]).unwrap_err().rc,
        Rc::InvalidProcessorId
    );
    // Clear_All_Lib_Memory: handles gone, reboot needed again.
    let h3 = api.open_processor_id("CPU_A", None).unwrap();
    api.clear_all_lib_memory();
    assert_eq!(
        api.read_lia_words_32(&h3, &mut [0; 1]).unwrap_err().rc,
        Rc::InvalidProcessorId
    );
    let h4 = api.open_processor_id("CPU_A", None).unwrap();
    assert_eq!(
        api.load_and_run_bytes_lia(&h4, &exe(), "T").unwrap_err().rc,
        Rc::InvalidPathToDsp
    );

    // The target has no memory where the file says there is: RC_MEM_ACCESS_ERROR.
    let mut api = NetApi::with_seed_config(t().with_memory(&[(0x8000_0000, 0x8000_7FFF)]));
    api.set_load_mode(LoadMode::Direct);
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    let e = api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap_err();
    assert_eq!(e.rc, Rc::MemAccessError);
    assert!(e.detail.contains("0x00300000"), "{e}");
    // Booted over the comm port, the boot loader stops at the block it cannot store: the
    // error names that table word (.data's destination, word 11: after GMCR, LMCR, .text's
    // 2 + 2, its head's 2 + 1 and .data's size).
    let mut api = NetApi::with_seed_config(t().with_memory(&[(0x8000_0000, 0x8000_7FFF)]));
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    let e = api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap_err();
    assert_eq!(e.rc, Rc::TargetError);
    assert!(e.detail.contains("word 11 = 0x00300000, block 3's destination"), "{e}");

    // A board NetAPI does not know; a module without memory-interface defaults; a board
    // without a LIA; a second processor of the file that this session does not emulate.
    let cfg = |edit: &dyn Fn(String) -> String| {
        c40_loader::netapi::cfg::parse(
            &edit(c40_loader::netapi::SEED_NETAPI_CFG.to_string()),
            "n.cfg",
        )
        .unwrap()
    };
    let mut api = NetApi::new(cfg(&|s| s.replace("QPC/C40B", "XYZ/C40")), t());
    assert_eq!(
        api.global_network_reboot().unwrap_err().rc,
        Rc::InvalidBoardType
    );
    let mut api = NetApi::new(cfg(&|s| s.replace("MDC40S1", "MDC40Q9")), t());
    assert_eq!(
        api.open_processor_id("CPU_A", None).unwrap_err().rc,
        Rc::UnknownModuleType
    );
    assert!(api
        .open_processor_id("CPU_A", Some(MemCntrlRegs::MDC40S1_32K))
        .is_ok());
    let mut api = NetApi::new(
        cfg(&|s| s.replace("    Host_Connection: 0400h     ; LIA Base Address\n", "")),
        t(),
    );
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    assert_eq!(
        api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap_err().rc,
        Rc::InvalidFunction
    );
    let two = cfg(&|s| {
        s.replace(
            "      Processor CPU_A {",
            "      Processor CPU_X {\n        Processor_Type: C40\n        Clock_Speed: 50\n      }\n      Processor CPU_A {",
        )
    });
    let mut api = NetApi::new(two.clone(), t());
    assert_eq!(
        api.open_processor_id("CPU_A", None).unwrap_err().rc,
        Rc::TargetError
    );
    let mut api = NetApi::new(two, t());
    api.bind("CPU_A");
    assert!(api.open_processor_id("CPU_A", None).is_ok());
}

#[test]
fn reads_count_then_floats_converted() {
    let data = [
        0x0000_0000u32,
        0x8000_0000,
        0xFF80_0000,
        0xFF00_0000,
        0x0140_0000,
        0x7F80_0000,
        0x8100_0001,
    ];
    let t = ScriptTarget::new(H1)
        .wait_s(9.0)
        .send_msg(1, &data)
        .end(ScriptEnd::RunForever);
    let (mut api, h) = session(t);
    let mut n = [0u32; 1];
    api.read_lia_words_32(&h, &mut n).unwrap();
    assert_eq!(n[0], data.len() as u32);
    let mut f = [9f32; 7];
    api.read_lia_floats_32(&h, &mut f).unwrap();
    // 1.0, 0.0, -1.0, 0.5, 3.0, most negative -> -inf, exponent -127 -> +0.
    assert_eq!(f[..5], [1.0, 0.0, -1.0, 0.5, 3.0]);
    assert_eq!(f[5], f32::NEG_INFINITY);
    assert_eq!(f[6].to_bits(), 0);
    assert!(
        api.target().now() >= 9 * H1,
        "emulated time advanced to the data"
    );
}

fn read_3000_after(end: ScriptEnd, words_before: usize) -> c40_loader::netapi::NetError {
    within(move || {
        let t = ScriptTarget::new(H1)
            .send(1, &vec![0x0000_0000; words_before])
            .end(end);
        let (mut api, h) = session(t);
        let mut buf = vec![0u32; 3000];
        let e = api.read_lia_words_32(&h, &mut buf).unwrap_err();
        assert!(
            buf[..words_before].iter().all(|&w| w == 0),
            "the words that came are in the buffer"
        );
        assert!(buf[words_before..].iter().all(|&w| w == 0));
        e
    })
}

#[test]
fn unsatisfiable_reads_return_a_code_with_the_dsp_state() {
    let e = read_3000_after(
        ScriptEnd::Halt("unexpected interrupt vector 0x09".into()),
        17,
    );
    assert_eq!((e.rc, e.code(), e.transferred), (Rc::DspError, 0x17, 17));
    assert_eq!(
        e.dsp.as_ref().unwrap().status,
        DspStatus::Halted("unexpected interrupt vector 0x09".into())
    );
    assert!(
        e.to_string().contains("RC_DSP_ERROR (0x17)") && e.to_string().contains("halted"),
        "{e}"
    );

    let e = read_3000_after(
        ScriptEnd::Fault("read of unmapped address 0x00500000".into()),
        0,
    );
    assert_eq!((e.rc, e.transferred), (Rc::DspError, 0));
    assert!(matches!(e.dsp.unwrap().status, DspStatus::Faulted(_)));

    let e = read_3000_after(ScriptEnd::IdleForever, 2999);
    assert_eq!((e.rc, e.transferred), (Rc::DspError, 2999));
    assert_eq!(e.dsp.unwrap().status, DspStatus::Idle { can_wake: false });

    // Still running but silent: the deadline (emulated time) ends the read.
    let e = read_3000_after(ScriptEnd::RunForever, 5);
    assert_eq!((e.rc, e.code(), e.transferred), (Rc::Timeout, 2, 5));
    assert_eq!(e.dsp.as_ref().unwrap().status, DspStatus::Running);
    assert_eq!(e.dsp.unwrap().cycle, 60 * H1);

    // A stop in the middle of the script (later words never come).
    let e = within(|| {
        let t = ScriptTarget::new(H1)
            .send(1, &[1, 2])
            .stop(ScriptEnd::Halt("HALT".into()))
            .send(1, &[3, 4]);
        let (mut api, h) = session(t);
        api.read_lia_words_32(&h, &mut [0; 4]).unwrap_err()
    });
    assert_eq!((e.rc, e.transferred), (Rc::DspError, 2));
}

#[test]
fn read_timeout_is_emulated_time() {
    let (mut api, h) = session(ScriptTarget::new(H1).wait_s(3.0).send(1, &[7]));
    api.set_read_timeout_s(2.0);
    let e = api.read_lia_words_32(&h, &mut [0; 1]).unwrap_err();
    assert_eq!(e.rc, Rc::Timeout);
    assert_eq!(api.target().now(), 2 * H1);
    // The next read's deadline counts from now: the word comes at 3 s.
    let mut w = [0u32; 1];
    api.read_lia_words_32(&h, &mut w).unwrap();
    assert_eq!(w[0], 7);

    // Before any load nothing can come: at once, no running.
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    api.global_network_reboot().unwrap();
    let h = api.open_processor_id("CPU_A", None).unwrap();
    let e = api.read_lia_floats_32(&h, &mut [0.0; 3]).unwrap_err();
    assert_eq!(e.rc, Rc::DspError);
    assert_eq!(e.dsp.unwrap().status, DspStatus::Reset);
    assert_eq!(api.target().run_calls, 0);
}

/// A broken target that claims words are ready but never delivers any.
struct Liar;
impl Target for Liar {
    fn reboot(&mut self) -> Result<(), TargetError> {
        Ok(())
    }
    fn write_memory(&mut self, _: u32, _: &[u32]) -> Result<(), TargetError> {
        Ok(())
    }
    fn start(&mut self, _: u32) -> Result<(), TargetError> {
        Ok(())
    }
    fn set_vector_pointers(&mut self, _: u32, _: u32) -> Result<(), TargetError> {
        Ok(())
    }
    fn comm_boot(&mut self, _: u8, table: &[u32], _: u32, _: u64) -> Result<BootDone, BootFailure> {
        Ok(BootDone { cycles: 0, words: table.len() })
    }
    fn now(&self) -> u64 {
        0
    }
    fn run_until_words(&mut self, _: u8, _: usize, _: u64) -> RunStop {
        RunStop::Ready
    }
    fn read_port_words(&mut self, _: u8, _: &mut [u32]) -> usize {
        0
    }
    fn write_port_words(&mut self, _: u8, _: &[u32]) -> Result<(), TargetError> {
        Err(TargetError::Failed("port 1 is not connected".into()))
    }
    fn state(&self) -> DspState {
        DspState {
            status: DspStatus::Running,
            pc: 0x8000_0000,
            cycle: 0,
        }
    }
}

#[test]
fn a_broken_target_cannot_hang_a_read() {
    let e = within(|| {
        let mut api = NetApi::with_seed_config(Liar);
        api.global_network_reboot().unwrap();
        let h = api.open_processor_id("CPU_A", None).unwrap();
        api.load_and_run_bytes_lia(&h, &exe(), "T").unwrap();
        assert_eq!(
            api.write_lia_words_32(&h, &[1]).unwrap_err().rc,
            Rc::TargetError
        );
        api.read_lia_words_32(&h, &mut [0; 10]).unwrap_err()
    });
    assert_eq!(e.rc, Rc::TargetError);
}

#[test]
fn writes_reach_the_port_converted() {
    let (mut api, h) = session(ScriptTarget::new(H1));
    api.write_lia_words_32(&h, &[1, 2, 3]).unwrap();
    api.write_lia_floats_32(
        &h,
        &[1.0, 0.0, -1.0, 0.5, f32::INFINITY, f32::NEG_INFINITY, 1e-45],
    )
    .unwrap();
    assert_eq!(
        api.target().written(1),
        [
            1,
            2,
            3,
            0x0000_0000,
            0x8000_0000,
            0xFF80_0000,
            0xFF00_0000,
            0x7F7F_FFFF,
            0x7F80_0000,
            0x8000_0000
        ]
    );
    // Nothing can read a halted DSP's port.
    let (mut api, h) = session(ScriptTarget::new(H1).end(ScriptEnd::Halt("done".into())));
    let _ = api.read_lia_words_32(&h, &mut [0; 1]);
    let e = api.write_lia_words_32(&h, &[1]).unwrap_err();
    assert_eq!(e.rc, Rc::DspError);
}

#[test]
fn check_return_code_and_the_table() {
    assert!(check_return_code(0).is_ok());
    let e = check_return_code(2).unwrap_err();
    assert_eq!(
        e.to_string(),
        "NetAPI error 0x02 RC_TIMEOUT: timeout: the function could not complete"
    );
    assert_eq!(check_return_code(7).unwrap_err().message, "UNKNOWN ERROR");
    let e = check_return_code(0x99).unwrap_err();
    assert_eq!((e.name, e.message), ("UNKNOWN", "UNKNOWN ERROR"));
    assert_eq!(Rc::ALL.len(), 0x1F);
    for (i, rc) in Rc::ALL.iter().enumerate() {
        assert_eq!(rc.code() as usize, i);
        assert_eq!(Rc::from_code(i as u16), Some(*rc));
        assert!(rc.name().starts_with("RC_"));
    }
    assert_eq!(Rc::from_code(0x1F), None);
    assert_eq!(Rc::InvalidBoardType.code(), 0x1E);
    assert_eq!(Rc::DspError.name(), "RC_DSP_ERROR");
}

proptest! {
    #[test]
    fn c4x_to_ieee_is_exact_for_every_representable_value(w in any::<u32>()) {
        let x = c4x_to_ieee(w);
        let f = F40::from_single(w);
        let e = (w >> 24) as u8 as i8;
        if e <= -127 {
            prop_assert_eq!(x.to_bits(), 0);
        } else if w == 0x7F80_0000 {
            prop_assert_eq!(x, f32::NEG_INFINITY);
        } else {
            prop_assert_eq!(x as f64, f.to_f64());
            prop_assert_eq!(ieee_to_c4x(x), w);
        }
    }

    #[test]
    fn ieee_round_trips_through_c4x(bits in any::<u32>()) {
        let x = f32::from_bits(bits);
        prop_assume!(x.is_normal());
        // -2^-126 becomes the C4x value with exponent -127, which TOIEEE flushes to +0.
        prop_assume!(bits != 0x8080_0000);
        prop_assert_eq!(c4x_to_ieee(ieee_to_c4x(x)).to_bits(), bits);
    }
}
