//! `Load_And_Run_File_LIA` and its variants: the checks before a load, then the load itself
//! by [`LoadMode`] (seed §4.2.3.2; reference §6.7).

use super::{
    boot, cfg, BootDone, Handle, LoadInfo, LoadMode, NetApi, NetError, ProcId, Rc, Target,
    TargetError, GMCR_ADDR, LMCR_ADDR,
};
use crate::coff::Coff;
use std::path::Path;

impl<T: Target> NetApi<T> {
    /// `Load_And_Run_File_LIA(handle, file)`: read the COFF executable `path` and
    /// [load and run](Self::load_and_run_coff_lia) it. RC_CANNOT_OPEN_FILE when it cannot be
    /// read.
    pub fn load_and_run_file_lia(
        &mut self,
        id: &ProcId,
        path: &Path,
    ) -> Result<LoadInfo, NetError> {
        let r = match std::fs::read(path) {
            Ok(b) => self.load_bytes_inner(id, &b, &path.display().to_string()),
            Err(e) => Err(NetError::new(
                Rc::CannotOpenFile,
                format!("{}: {e}", path.display()),
            )),
        };
        self.log("Load_And_Run_File_LIA", r)
    }

    /// As [`Self::load_and_run_file_lia`] for a file already in memory (an embedded
    /// kernel); `name` is used in messages.
    pub fn load_and_run_bytes_lia(
        &mut self,
        id: &ProcId,
        bytes: &[u8],
        name: &str,
    ) -> Result<LoadInfo, NetError> {
        let r = self.load_bytes_inner(id, bytes, name);
        self.log("Load_And_Run_File_LIA", r)
    }

    /// As [`Self::load_and_run_file_lia`] for a parsed executable.
    pub fn load_and_run_coff_lia(
        &mut self,
        id: &ProcId,
        coff: &Coff,
    ) -> Result<LoadInfo, NetError> {
        let r = self.load_coff_inner(id, coff, "COFF image");
        self.log("Load_And_Run_File_LIA", r)
    }

    fn load_bytes_inner(
        &mut self,
        id: &ProcId,
        bytes: &[u8],
        name: &str,
    ) -> Result<LoadInfo, NetError> {
        self.handle(id)?;
        let coff = crate::coff::parse(bytes)
            .map_err(|e| NetError::new(Rc::InvalidFormat, format!("{name}: {e}")))?;
        self.load_coff_inner(id, &coff, name)
    }

    /// The load: every loadable section's words to its load address (`s_paddr`), then GMCR
    /// and LMCR (the handle's [`MemCntrlRegs`]) at 0x100000/0x100004 ("It then sets up the
    /// internal C40 Global and Local Memory Interface Control Register values before
    /// starting the program", seed §4.2.3.2), then the CPU starts at the entry point.
    ///
    /// Errors, checked before anything is written: RC_INVALID_PROCESSOR_ID (closed handle),
    /// RC_INVALID_PATH_TO_DSP (no reboot since the session began or was cleared),
    /// RC_PATH_ALREADY_LOADED (loaded since the last reboot), RC_INVALID_FUNCTION (a board
    /// without LIA), RC_INVALID_FORMAT (not an executable: no optional header),
    /// RC_ZERO_BLOCK_SIZE (a section with raw data of size 0), RC_INVALID_ADDRESS (a section
    /// outside the processor's netapi.cfg memory map); while writing: RC_MEM_ACCESS_ERROR
    /// (the target has no memory there), RC_TARGET_ERROR (the target failed).
    fn load_coff_inner(
        &mut self,
        id: &ProcId,
        coff: &Coff,
        name: &str,
    ) -> Result<LoadInfo, NetError> {
        let (h, processor) = self.load_allowed(id)?;
        let (entry, segs) = loadable_image(coff, name, &processor, &id.name)?;
        let sections: Vec<(String, u32, usize)> = segs
            .iter()
            .map(|s| (s.name.to_string(), s.load_addr, s.words.len()))
            .collect();
        let trailer = boot::NETAPI_TRAILER;
        let boot = match self.load_mode {
            LoadMode::Direct => {
                self.load_direct(&h, &segs, entry, trailer)?;
                None
            }
            LoadMode::CommBoot => {
                Some(self.comm_boot(&h, &segs, entry, trailer, name, &processor)?)
            }
        };
        self.loaded = true;
        Ok(LoadInfo {
            entry,
            sections,
            regs: h.regs,
            trailer,
            mode: self.load_mode,
            boot,
        })
    }

    /// The session allows a load on `id` (see [`Self::load_coff_inner`]): an open handle, a
    /// reboot and no load since, a board with an LIA. Returns the handle and the processor's
    /// netapi.cfg entry.
    fn load_allowed(&self, id: &ProcId) -> Result<(Handle, cfg::Processor), NetError> {
        let h = self.handle(id)?;
        if !self.rebooted {
            return Err(NetError::new(
                Rc::InvalidPathToDsp,
                "Global_Network_Reboot has not been called",
            ));
        }
        if self.loaded {
            return Err(NetError::new(
                Rc::PathAlreadyLoaded,
                "a program was loaded since the last Global_Network_Reboot",
            ));
        }
        let p = self
            .cfg
            .processor(&id.name)
            .expect("open handles name configured processors");
        if !p.board.kind().has_lia() || p.board.lia_block().is_none() {
            return Err(NetError::new(
                Rc::InvalidFunction,
                format!(
                    "Board_Type {} has no Link Interface Adapter (third Host_Connection)",
                    p.board.board_type
                ),
            ));
        }
        Ok((h, p.processor.clone()))
    }

    /// [`LoadMode::Direct`]: the sections, GMCR/LMCR and the vector pointers written into
    /// the target, then the CPU started at `entry`.
    fn load_direct(
        &mut self,
        h: &Handle,
        segs: &[crate::coff::LoadSegment<'_>],
        entry: u32,
        trailer: boot::Trailer,
    ) -> Result<(), NetError> {
        let werr = |e: TargetError| match e {
            TargetError::NoMemory(_) => NetError::new(Rc::MemAccessError, e.to_string()),
            TargetError::Failed(_) => NetError::new(Rc::TargetError, e.to_string()),
        };
        for s in segs {
            self.target
                .write_memory(s.load_addr, s.words)
                .map_err(werr)?;
        }
        self.target
            .write_memory(GMCR_ADDR, &[h.regs.gmcr])
            .map_err(werr)?;
        self.target
            .write_memory(LMCR_ADDR, &[h.regs.lmcr])
            .map_err(werr)?;
        self.target
            .set_vector_pointers(trailer.ivtp, trailer.tvtp)
            .map_err(|e| NetError::new(Rc::TargetError, e.to_string()))?;
        self.target
            .start(entry)
            .map_err(|e| NetError::new(Rc::TargetError, e.to_string()))
    }

    /// The comm-port boot of [`LoadMode::CommBoot`]: the boot table, checked as the boot
    /// loader will take it (an error names the word), streamed through the LIA. A boot that
    /// stops names the table word it stopped at.
    fn comm_boot(
        &mut self,
        h: &Handle,
        segs: &[crate::coff::LoadSegment<'_>],
        entry: u32,
        trailer: boot::Trailer,
        name: &str,
        processor: &cfg::Processor,
    ) -> Result<BootDone, NetError> {
        let secs: Vec<(u32, &[u32])> = segs.iter().map(|s| (s.load_addr, s.words)).collect();
        let table = boot::BootTable::from_sections(&secs, entry, h.regs, trailer)
            .map_err(|e| NetError::new(Rc::InvalidFormat, format!("{name}: {e}")))?;
        let words = table.to_words();
        boot::BootTable::parse(&words, |a, n| processor.covers(a, n))
            .map_err(|e| NetError::new(Rc::InvalidAddress, format!("{name}: {e}")))?;
        let deadline = self.target.now().saturating_add((self.read_timeout_s * h.h1_hz as f64) as u64);
        self.target.comm_boot(h.port, &words, entry, deadline).map_err(|f| {
            let at = f.consumed.max(1);
            let mut e = NetError::new(
                Rc::TargetError,
                format!(
                    "{name}: the C40's boot loader stopped after taking {} of the {} boot-table words from comm port {} (the last: {}): {}",
                    f.consumed,
                    words.len(),
                    h.port,
                    boot::describe_word(&words, at),
                    f.reason
                ),
            );
            e.dsp = Some(f.dsp);
            e.transferred = f.consumed;
            e
        })
    }
}

/// The executable's entry point and loadable sections (reference §1.3–§1.5), or the error
/// [`NetApi::load_coff_inner`] names: no optional header, a section with raw data of size
/// 0, a section outside `processor`'s memory map.
fn loadable_image<'c>(
    coff: &'c Coff,
    name: &str,
    processor: &cfg::Processor,
    proc_name: &str,
) -> Result<(u32, Vec<crate::coff::LoadSegment<'c>>), NetError> {
    let Some(entry) = coff.entry() else {
        return Err(NetError::new(
            Rc::InvalidFormat,
            format!("{name}: no optional header (not an executable)"),
        ));
    };
    for s in &coff.sections {
        if s.placement.data_ptr != 0 && s.size == 0 && !s.is_bss() {
            return Err(NetError::new(
                Rc::ZeroBlockSize,
                format!("{name}: section {} has raw data of size 0", s.name),
            ));
        }
    }
    let segs: Vec<_> = coff.loadable_sections().collect();
    for s in &segs {
        if !processor.covers(s.load_addr, s.words.len() as u64) {
            return Err(NetError::new(
                Rc::InvalidAddress,
                format!(
                    "{name}: section {} (0x{:08X}, {} words) lies outside the memory map of {}",
                    s.name,
                    s.load_addr,
                    s.words.len(),
                    proc_name
                ),
            ));
        }
    }
    Ok((entry, segs))
}
