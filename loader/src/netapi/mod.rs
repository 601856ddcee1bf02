//! The NetAPI application library (`c4xapp.h`/`c4xapp.lib`) as the seed's host programs use
//! it, mirrored over an emulated [`Target`].
//!
//! | C (c4xapp.h) | here |
//! |---|---|
//! | `UINT Global_Network_Reboot(void)` | [`NetApi::global_network_reboot`] |
//! | `UINT Open_Processor_ID(PROC_ID **, char *name, MEM_CNTRL_REGS *)` | [`NetApi::open_processor_id`] |
//! | `UINT Close_Processor_ID(PROC_ID *)` | [`NetApi::close_processor_id`] |
//! | `void Clear_All_Lib_Memory(void)` | [`NetApi::clear_all_lib_memory`] |
//! | `UINT Load_And_Run_File_LIA(PROC_ID *, char *file)` | [`NetApi::load_and_run_file_lia`] (+ `_bytes`, `_coff`) |
//! | `UINT Read_LIA_Words_32(PROC_ID *, UINT len, ULONG *)` | [`NetApi::read_lia_words_32`] |
//! | `UINT Read_LIA_Floats_32(PROC_ID *, UINT len, float *)` | [`NetApi::read_lia_floats_32`] |
//! | `UINT Write_LIA_Words_32(PROC_ID *, UINT len, ULONG *)` | [`NetApi::write_lia_words_32`] |
//! | `UINT Write_LIA_Floats_32(PROC_ID *, UINT len, float *)` | [`NetApi::write_lia_floats_32`] |
//! | `checkReturnCode(UINT)` (CHKERROR.C) | [`check_return_code`] |
//!
//! Each function returns `Result<_, NetError>`; [`NetError::rc`] is the C function's return
//! code and `Rc::code()` its numeric value. Lengths are the slices' lengths (`len`).
//!
//! ## Semantics chosen where the sources are silent (each one documented at its function)
//! - Calls before `Global_Network_Reboot`, or a second load without a reboot between:
//!   RC_INVALID_PATH_TO_DSP / RC_PATH_ALREADY_LOADED (the reboot is what loads the boot
//!   monitors that a load consumes).
//! - Reads are bounded in emulated time ([`NetApi::set_read_timeout_s`], default
//!   [`DEFAULT_READ_TIMEOUT_S`]): RC_TIMEOUT when the deadline passes with the DSP still
//!   able to go on, RC_DSP_ERROR at once when it cannot (halted, faulted, idle with nothing
//!   to wake it, never started). The error carries the DSP's state and how many words
//!   arrived; the caller's buffer holds those words, as the C library's would.
//! - A `NetApi` drives one emulated processor (the seed's CPU_A): opening another processor
//!   that netapi.cfg describes answers RC_TARGET_ERROR ("cannot talk to the target").

pub mod boot;
pub mod cfg;
pub mod emulated;
mod load;
pub mod mock;
pub mod modules;
pub mod rc;
pub mod target;

pub use cfg::{NetConfig, SEED_BOARD000_CFG, SEED_NETAPI_CFG};
pub use rc::{check_return_code, CheckError, Rc};
pub use target::{BootDone, BootFailure, DspState, DspStatus, RunStop, Target, TargetError};

use c40_emulator::float::{frieee, toieee, F40};
use std::fmt;

/// Word address of the C40's global memory interface control register (GMCR).
pub const GMCR_ADDR: u32 = 0x0010_0000;
/// Word address of the C40's local memory interface control register (LMCR).
pub const LMCR_ADDR: u32 = 0x0010_0004;

/// Emulated seconds a read waits for the DSP by default. The seed's longest wait is the
/// first array of C40DDOFF (3000 results × 32 samples at 4 kHz = 24 s).
pub const DEFAULT_READ_TIMEOUT_S: f64 = 60.0;

/// `MEM_CNTRL_REGS`: the memory-interface control values `Load_And_Run_File_LIA` programs
/// before it starts the program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MemCntrlRegs {
    /// Global memory interface control (0x100000).
    pub gmcr: u32,
    /// Local memory interface control (0x100004).
    pub lmcr: u32,
}

impl MemCntrlRegs {
    /// LSI's defaults for the seed's module, c4xapp.h `MDC40S1_32K` (the 32K × 32 SRAM
    /// variant; zero-wait-state banks): GMCR 0x2F778010, LMCR 0x3DEBA050 (reference §5.2).
    pub const MDC40S1_32K: MemCntrlRegs = MemCntrlRegs {
        gmcr: 0x2F77_8010,
        lmcr: 0x3DEB_A050,
    };

    /// What `Open_Processor_ID(…, NULL)` takes for a module type: LSI's table
    /// ([`modules::MODULES`]; `None`: not in it, which the open answers with
    /// RC_UNKNOWN_MODULE_TYPE naming the netapi.cfg line).
    pub fn for_module(module_type: &str) -> Option<MemCntrlRegs> {
        modules::find(module_type).map(|e| e.regs)
    }
}

/// A NetAPI failure: the return code, what went wrong, and for reads the DSP's state and
/// how many words had arrived.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NetError {
    pub rc: Rc,
    pub detail: String,
    pub dsp: Option<DspState>,
    /// Words moved before the failure (reads and writes).
    pub transferred: usize,
}

impl NetError {
    fn new(rc: Rc, detail: impl Into<String>) -> NetError {
        NetError {
            rc,
            detail: detail.into(),
            dsp: None,
            transferred: 0,
        }
    }
    /// The numeric return code.
    pub fn code(&self) -> u16 {
        self.rc.code()
    }
}

impl fmt::Display for NetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.rc, self.detail)?;
        if let Some(d) = &self.dsp {
            write!(f, " (DSP {d})")?;
        }
        Ok(())
    }
}

impl std::error::Error for NetError {}

/// The return code of a NetAPI result (`RC_NO_ERROR` for `Ok`), for C-style checking.
pub fn rc_of<T>(r: &Result<T, NetError>) -> Rc {
    match r {
        Ok(_) => Rc::NoError,
        Err(e) => e.rc,
    }
}

/// `PROC_ID *`: a handle from [`NetApi::open_processor_id`]. Stale after
/// [`NetApi::close_processor_id`] or [`NetApi::clear_all_lib_memory`] (then
/// RC_INVALID_PROCESSOR_ID).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ProcId {
    serial: u64,
    name: String,
}

impl ProcId {
    /// The processor's netapi.cfg name.
    pub fn name(&self) -> &str {
        &self.name
    }
}

#[derive(Debug, Clone)]
struct Handle {
    serial: u64,
    regs: MemCntrlRegs,
    port: u8,
    h1_hz: u64,
}

/// One NetAPI call as the session saw it (for checking a host program's call sequence).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Call {
    pub function: &'static str,
    pub rc: Rc,
}

/// How `Load_And_Run_File_LIA` puts the program on the DSP.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LoadMode {
    /// As the lab did: the COFF becomes a boot table ([`boot::BootTable`]) streamed through
    /// the LIA into the comm port while the C40 runs its on-chip boot loader (the load
    /// takes emulated time, [`LoadInfo::boot`]).
    #[default]
    CommBoot,
    /// Debugger style: the sections, GMCR/LMCR and IVTP/TVTP written into the target with no
    /// emulated time, then the CPU started at the entry point. The program starts in the
    /// same state as after a comm-port boot, at cycle 0.
    Direct,
}

impl LoadMode {
    pub fn name(self) -> &'static str {
        match self {
            LoadMode::CommBoot => "comm-boot",
            LoadMode::Direct => "direct",
        }
    }
}

/// What [`NetApi::load_and_run_file_lia`] did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LoadInfo {
    pub entry: u32,
    /// (section name, load address, words) of every section written, in file order.
    pub sections: Vec<(String, u32, usize)>,
    pub regs: MemCntrlRegs,
    /// IVTP, TVTP and the boot loader's IACK address the program starts with (NetAPI's
    /// [`boot::NETAPI_TRAILER`] in both modes).
    pub trailer: boot::Trailer,
    pub mode: LoadMode,
    /// Comm-port boot: the table's length and the emulated time it took.
    pub boot: Option<BootDone>,
}

/// A NetAPI library session over one emulated processor.
pub struct NetApi<T: Target> {
    cfg: NetConfig,
    target: T,
    /// The netapi.cfg processor the target emulates.
    bound: String,
    rebooted: bool,
    loaded: bool,
    handles: Vec<Handle>,
    next_serial: u64,
    read_timeout_s: f64,
    load_mode: LoadMode,
    calls: Vec<Call>,
    /// What the host program reads next (`w (TempW)`), for [`Target::waiting_for`].
    read_context: String,
}

impl<T: Target> NetApi<T> {
    /// A session with `cfg` (netapi.cfg) whose target emulates the first processor the file
    /// describes (the seed's CPU_A).
    pub fn new(cfg: NetConfig, target: T) -> NetApi<T> {
        let bound = cfg
            .processors()
            .next()
            .map(|p| p.processor.name.clone())
            .unwrap_or_default();
        NetApi {
            cfg,
            target,
            bound,
            rebooted: false,
            loaded: false,
            handles: Vec::new(),
            next_serial: 1,
            read_timeout_s: DEFAULT_READ_TIMEOUT_S,
            load_mode: LoadMode::default(),
            calls: Vec::new(),
            read_context: String::new(),
        }
    }

    /// A session on the seed's netapi.cfg.
    pub fn with_seed_config(target: T) -> NetApi<T> {
        NetApi::new(NetConfig::seed(), target)
    }

    /// Let the target stand for another processor of the file.
    pub fn bind(&mut self, processor: &str) {
        self.bound = processor.to_string();
    }

    pub fn config(&self) -> &NetConfig {
        &self.cfg
    }
    pub fn target(&self) -> &T {
        &self.target
    }
    pub fn target_mut(&mut self) -> &mut T {
        &mut self.target
    }
    pub fn into_target(self) -> T {
        self.target
    }
    /// The comm port the LIA serves for `id`'s site (site A: 1).
    pub fn lia_port(&self, id: &ProcId) -> Result<u8, NetError> {
        self.handle(id).map(|h| h.port)
    }

    /// Every call so far with its return code.
    pub fn calls(&self) -> &[Call] {
        &self.calls
    }

    /// How long (emulated seconds, at the processor's H1 rate from netapi.cfg) a read waits.
    pub fn set_read_timeout_s(&mut self, s: f64) {
        self.read_timeout_s = if s.is_finite() && s > 0.0 { s } else { 0.0 };
    }
    pub fn read_timeout_s(&self) -> f64 {
        self.read_timeout_s
    }

    /// How the next `Load_And_Run_File_LIA` loads ([`LoadMode`]; default comm-boot).
    pub fn set_load_mode(&mut self, mode: LoadMode) {
        self.load_mode = mode;
    }
    pub fn load_mode(&self) -> LoadMode {
        self.load_mode
    }

    fn log<R>(&mut self, function: &'static str, r: Result<R, NetError>) -> Result<R, NetError> {
        self.calls.push(Call {
            function,
            rc: rc_of(&r),
        });
        r
    }

    /// `Global_Network_Reboot()`: put the carrier and module into a known state (the
    /// target's reboot: CPU in reset, FIFOs empty). Must come first, then a load.
    /// Errors: RC_NO_MODULES (no board or module in netapi.cfg), RC_INVALID_BOARD_TYPE (a
    /// board type NetAPI does not know), RC_SOFTWARE_RESET_ERROR (the target failed).
    pub fn global_network_reboot(&mut self) -> Result<(), NetError> {
        let r = self.reboot_inner();
        self.log("Global_Network_Reboot", r)
    }

    fn reboot_inner(&mut self) -> Result<(), NetError> {
        if self.cfg.boards.is_empty() || self.cfg.boards.iter().all(|b| b.modules.is_empty()) {
            return Err(NetError::new(
                Rc::NoModules,
                format!("{} describes no module", self.cfg.file),
            ));
        }
        if let Some(b) = self
            .cfg
            .boards
            .iter()
            .find(|b| b.kind() == cfg::BoardType::Unknown)
        {
            return Err(NetError::new(
                Rc::InvalidBoardType,
                format!("Board_Type {}", b.board_type),
            ));
        }
        self.target
            .reboot()
            .map_err(|e| NetError::new(Rc::SoftwareResetError, e.to_string()))?;
        self.rebooted = true;
        self.loaded = false;
        Ok(())
    }

    /// `Open_Processor_ID(&handle, name, regs)`: a handle for the netapi.cfg processor
    /// `name`. `regs = None` (the seed's NULL) takes the module's defaults
    /// ([`MemCntrlRegs::for_module`]).
    /// Errors: RC_INVALID_PROCESSOR_ID (no such processor), RC_UNKNOWN_MODULE_TYPE (NULL
    /// regs for a module without known defaults), RC_TARGET_ERROR (a processor of the file
    /// that this session does not emulate).
    pub fn open_processor_id(
        &mut self,
        name: &str,
        regs: Option<MemCntrlRegs>,
    ) -> Result<ProcId, NetError> {
        let r = self.open_inner(name, regs);
        self.log("Open_Processor_ID", r)
    }

    fn open_inner(&mut self, name: &str, regs: Option<MemCntrlRegs>) -> Result<ProcId, NetError> {
        let Some(p) = self.cfg.processor(name) else {
            return Err(NetError::new(
                Rc::InvalidProcessorId,
                format!("no processor \"{name}\" in {}", self.cfg.file),
            ));
        };
        let regs = match regs.or_else(|| MemCntrlRegs::for_module(&p.module.module_type)) {
            Some(r) => r,
            None => {
                return Err(NetError::new(
                    Rc::UnknownModuleType,
                    format!(
                        "{}:{}: Module_Type `{}` is not one of LSI's modules, so there are no GMCR/LMCR values to program (known: {})",
                        self.cfg.file,
                        p.module.module_type_pos,
                        p.module.module_type,
                        modules::known_names().join(", ")
                    ),
                ))
            }
        };
        if name != self.bound {
            return Err(NetError::new(
                Rc::TargetError,
                format!(
                    "no emulated processor behind {name} (this session emulates {})",
                    self.bound
                ),
            ));
        }
        let h = Handle {
            serial: self.next_serial,
            regs,
            port: p.module.lia_comm_port(),
            h1_hz: p.processor.h1_hz(),
        };
        self.next_serial += 1;
        let id = ProcId {
            serial: h.serial,
            name: name.to_string(),
        };
        self.handles.push(h);
        Ok(id)
    }

    fn handle(&self, id: &ProcId) -> Result<Handle, NetError> {
        self.handles
            .iter()
            .find(|h| h.serial == id.serial)
            .cloned()
            .ok_or_else(|| {
                NetError::new(
                    Rc::InvalidProcessorId,
                    format!("the handle of {} is closed", id.name),
                )
            })
    }

    /// `Close_Processor_ID(handle)`: free the handle. Errors: RC_INVALID_PROCESSOR_ID for a
    /// handle already closed.
    pub fn close_processor_id(&mut self, id: ProcId) -> Result<(), NetError> {
        let r = match self.handles.iter().position(|h| h.serial == id.serial) {
            Some(i) => {
                self.handles.remove(i);
                Ok(())
            }
            None => Err(NetError::new(
                Rc::InvalidProcessorId,
                format!("the handle of {} is already closed", id.name),
            )),
        };
        self.log("Close_Processor_ID", r)
    }

    /// `Clear_All_Lib_Memory()`: free everything the session holds (all handles); a new
    /// `Global_Network_Reboot` is needed before the next load. Returns nothing, as in C
    /// (the seed's `checkReturnCode(ret)` after it re-checks the previous call's code).
    pub fn clear_all_lib_memory(&mut self) {
        self.handles.clear();
        self.rebooted = false;
        self.calls.push(Call {
            function: "Clear_All_Lib_Memory",
            rc: Rc::NoError,
        });
    }

    /// `Read_LIA_Words_32(handle, len, data)`: `data.len()` words the DSP sends on the
    /// processor's LIA comm port (site A: port 1), running the emulation until they have
    /// come. On error `data[..e.transferred]` holds what came. Errors: RC_TIMEOUT (the
    /// deadline passed), RC_DSP_ERROR (the DSP can send nothing more, or no program was
    /// loaded), RC_INVALID_PROCESSOR_ID.
    pub fn read_lia_words_32(&mut self, id: &ProcId, data: &mut [u32]) -> Result<(), NetError> {
        self.announce("Read_LIA_Words_32", id, data.len());
        let r = self.read_inner(id, data);
        self.log("Read_LIA_Words_32", r)
    }

    /// `Read_LIA_Floats_32(handle, len, data)`: as [`Self::read_lia_words_32`], each word
    /// converted from C4x single to IEEE single with TI's TOIEEE mapping
    /// ([`c4x_to_ieee`]).
    pub fn read_lia_floats_32(&mut self, id: &ProcId, data: &mut [f32]) -> Result<(), NetError> {
        let mut words = vec![0u32; data.len()];
        self.announce("Read_LIA_Floats_32", id, data.len());
        let r = self.read_inner(id, &mut words);
        let n = match &r {
            Ok(()) => words.len(),
            Err(e) => e.transferred,
        };
        for (d, &w) in data.iter_mut().zip(&words[..n]) {
            *d = c4x_to_ieee(w);
        }
        self.log("Read_LIA_Floats_32", r)
    }

    /// Names what the next reads are for (`w (TempW)`): the progress display of a target
    /// that waits says so ([`Target::waiting_for`]).
    pub fn set_read_context(&mut self, what: impl Into<String>) {
        self.read_context = what.into();
    }

    fn announce(&mut self, function: &str, id: &ProcId, n: usize) {
        let port = self.handle(id).map(|h| h.port).unwrap_or(0);
        let of = if self.read_context.is_empty() { String::new() } else { format!(" of {}", self.read_context) };
        let s = if n == 1 { "" } else { "s" };
        self.target.waiting_for(&format!("{function}{of}: {n} word{s} on comm port {port}"));
    }

    fn read_inner(&mut self, id: &ProcId, data: &mut [u32]) -> Result<(), NetError> {
        let h = self.handle(id)?;
        let fail = |rc, detail: String, dsp: DspState, got| {
            Err(NetError {
                rc,
                detail,
                dsp: Some(dsp),
                transferred: got,
            })
        };
        if !self.loaded {
            let st = self.target.state();
            return fail(
                Rc::DspError,
                "no program has been loaded since the last reboot".into(),
                st,
                0,
            );
        }
        let budget = (self.read_timeout_s * h.h1_hz as f64) as u64;
        let deadline = self.target.now().saturating_add(budget);
        let mut got = 0;
        let mut empty_ready = 0;
        while got < data.len() {
            let n = self.target.read_port_words(h.port, &mut data[got..]);
            got += n;
            if got == data.len() {
                break;
            }
            match self
                .target
                .run_until_words(h.port, data.len() - got, deadline)
            {
                RunStop::Ready => {
                    // A target that says "ready" twice without delivering is broken; don't spin.
                    empty_ready = if n == 0 { empty_ready + 1 } else { 0 };
                    if empty_ready > 1 {
                        let st = self.target.state();
                        return fail(
                            Rc::TargetError,
                            format!(
                                "the target reported words on port {} but delivered none",
                                h.port
                            ),
                            st,
                            got,
                        );
                    }
                }
                stop => {
                    got += self.target.read_port_words(h.port, &mut data[got..]);
                    if got == data.len() {
                        break;
                    }
                    let st = self.target.state();
                    let want = data.len();
                    return match stop {
                        RunStop::Stuck(st) => fail(
                            Rc::DspError,
                            format!("{got} of {want} words came on comm port {} before the DSP stopped", h.port),
                            st,
                            got,
                        ),
                        _ => fail(
                            Rc::Timeout,
                            format!("{got} of {want} words came on comm port {} within {} s of emulated time", h.port, self.read_timeout_s),
                            st,
                            got,
                        ),
                    };
                }
            }
        }
        Ok(())
    }

    /// `Write_LIA_Words_32(handle, len, data)`: queue `data` for the DSP to read on the
    /// LIA comm port. Errors: RC_DSP_ERROR when the DSP can read nothing any more (halted,
    /// faulted, idle with nothing to wake it) or no program was loaded.
    pub fn write_lia_words_32(&mut self, id: &ProcId, data: &[u32]) -> Result<(), NetError> {
        let r = self.write_inner(id, data);
        self.log("Write_LIA_Words_32", r)
    }

    /// `Write_LIA_Floats_32(handle, len, data)`: IEEE → C4x single (TI's FRIEEE mapping,
    /// [`ieee_to_c4x`]), then as [`Self::write_lia_words_32`].
    pub fn write_lia_floats_32(&mut self, id: &ProcId, data: &[f32]) -> Result<(), NetError> {
        let words: Vec<u32> = data.iter().map(|&x| ieee_to_c4x(x)).collect();
        let r = self.write_inner(id, &words);
        self.log("Write_LIA_Floats_32", r)
    }

    fn write_inner(&mut self, id: &ProcId, data: &[u32]) -> Result<(), NetError> {
        let h = self.handle(id)?;
        let st = self.target.state();
        if !self.loaded || !st.can_progress() {
            return Err(NetError {
                rc: Rc::DspError,
                detail: if self.loaded {
                    "the DSP can read nothing more".into()
                } else {
                    "no program has been loaded since the last reboot".into()
                },
                dsp: Some(st),
                transferred: 0,
            });
        }
        self.target
            .write_port_words(h.port, data)
            .map_err(|e| NetError {
                rc: Rc::TargetError,
                detail: e.to_string(),
                dsp: Some(self.target.state()),
                transferred: 0,
            })
    }
}

/// C4x single-precision word → IEEE single, as `Read_LIA_Floats_32` converts (TI's TOIEEE
/// table, reference §6.6): zero and exponent −127 → +0.0, the most negative value → −∞,
/// every other value exactly.
pub fn c4x_to_ieee(w: u32) -> f32 {
    f32::from_bits(toieee(F40::from_single(w)).0)
}

/// IEEE single → C4x single word, as `Write_LIA_Floats_32` converts (TI's FRIEEE table):
/// ±0 and denormals → 0 (0x80000000), ±∞/NaN saturate, normal numbers exactly.
pub fn ieee_to_c4x(x: f32) -> u32 {
    let v = frieee(x.to_bits()).value;
    if v.is_zero() {
        0x8000_0000
    } else {
        v.to_single()
    }
}
