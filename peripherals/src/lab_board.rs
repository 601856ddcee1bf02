//! The 1998 lab board as the chip sees it: the TIM-40 module's memory (any [`Board`] —
//! [`Tim40Board`] in a run: [`SeedBoard`], [`seed_chip`]) with DSPLINK and the PC/DMCB + Crystal DM in
//! front of it, IIOF1 from the DM, and the LIA on comm port 1 (attached to the chip as a
//! [`CommLink`](c40_emulator::chip::CommLink), not part of the bus).
//!
//! Address decoding: 0xB0000000–0xB00003FF go to [`DspLink`] (spaces 1–4, wait states per
//! space, the carrier's eight registers in space 4); everything else to the memory board.
//! What nothing decodes follows the [`UnmappedPolicy`]: `Fault` (default) returns the
//! chip's `BusError` — the CPU stops with a bus fault — and keeps a [`BoardFault`] with the
//! region, the cycle and the value ([`LabBoard::take_fault`]; add the PC from the CPU's
//! fault with [`BoardFault::with_pc`]); `Warn` counts, warns once per address, reads 0 and
//! drops writes.
//!
//! A DM failure (an input recording that ended, an ADC-recorder I/O error) is kept as a
//! [`BoardFault::Device`] ([`LabBoard::fault`]); the DM stops, and its registers then fail
//! like unmapped ones, so the ISR's next access stops the CPU. A run should check
//! [`LabBoard::fault`] after every slice.

use c40_emulator::bus::BusError;
use c40_emulator::chip::{AccessKind as ChipAccess, Board, ExtAccess, Reply, C40};

use crate::bench::{BenchConfig, BenchError};
use crate::dmcb::{DmConfig, DmCounters, Dmcb};
use crate::dsplink::{DspLink, DsplinkTiming, UnmappedCounts};
use crate::lia::{Lia, LiaConfig};
use crate::tim40::Tim40Board;
use crate::warnings::{AccessKind, BoardFault, UnmappedPolicy, Warnings};

/// IIOF1's bit in [`Board::iiof`].
const IIOF1_BIT: u8 = 1 << 1;

/// Everything configurable about the lab board (what the CLI exposes).
#[derive(Debug, Clone, PartialEq)]
pub struct LabConfig {
    pub dm: DmConfig,
    pub dsplink: DsplinkTiming,
    /// DSPLINK space of the PC/DMCB (LK3): 4 in the seed.
    pub dmcb_space: u8,
    pub unmapped: UnmappedPolicy,
    pub lia: LiaConfig,
    /// Comm ports routed to the LIA: `[1]` in the seed (site A's port 1).
    pub lia_ports: Vec<usize>,
}

impl Default for LabConfig {
    fn default() -> Self {
        LabConfig {
            dm: DmConfig::default(),
            dsplink: DsplinkTiming::default(),
            dmcb_space: 4,
            unmapped: UnmappedPolicy::Fault,
            lia: LiaConfig::default(),
            lia_ports: vec![1],
        }
    }
}

impl LabConfig {
    /// The LIA these settings describe (attach it with [`Lia::attach`]).
    pub fn lia(&self) -> Lia {
        self.lia_ports
            .iter()
            .fold(Lia::default(), |l, &n| l.with_port(n, self.lia))
    }
}

/// End-of-run figures of the board.
#[derive(Debug, Clone)]
pub struct BoardReport {
    pub dm: Option<DmCounters>,
    pub unmapped: UnmappedCounts,
    pub warnings: Warnings,
    pub fault: Option<BoardFault>,
}

/// The TIM-40 memory `M` + DSPLINK with the PC/DMCB.
pub struct LabBoard<M: Board> {
    pub memory: M,
    pub dsplink: DspLink,
    policy: UnmappedPolicy,
    fault: Option<BoardFault>,
    unmapped: UnmappedCounts,
    warnings: Warnings,
}

impl<M: Board> LabBoard<M> {
    pub fn new(memory: M, dsplink: DspLink) -> Self {
        let policy = dsplink.policy();
        LabBoard {
            memory,
            dsplink,
            policy,
            fault: None,
            unmapped: UnmappedCounts::default(),
            warnings: Warnings::new(),
        }
    }

    /// The seed's board: the PC/DMCB in `cfg.dmcb_space` measuring `bench` (which may
    /// play a recording, and may record the conversions).
    pub fn seed(memory: M, cfg: &LabConfig, bench: BenchConfig) -> Self {
        let link = DspLink::new(cfg.dsplink, cfg.unmapped)
            .with_dmcb(Dmcb::from_bench(cfg.dm, bench), cfg.dmcb_space);
        Self::new(memory, link)
    }

    pub fn policy(&self) -> UnmappedPolicy {
        self.policy
    }

    pub fn set_policy(&mut self, policy: UnmappedPolicy) {
        self.policy = policy;
        self.dsplink.set_policy(policy);
    }

    pub fn dm(&self) -> Option<&Dmcb> {
        self.dsplink.dmcb()
    }

    pub fn dm_mut(&mut self) -> Option<&mut Dmcb> {
        self.dsplink.dmcb_mut()
    }

    /// The first fault of the run (unmapped access under `Fault`, or a device failure).
    pub fn fault(&self) -> Option<&BoardFault> {
        self.fault.as_ref()
    }

    pub fn take_fault(&mut self) -> Option<BoardFault> {
        self.fault.take()
    }

    /// Unmapped accesses served under `Warn` (TIM-40 map and DSPLINK).
    pub fn unmapped_counts(&self) -> UnmappedCounts {
        let d = self.dsplink.unmapped_counts();
        UnmappedCounts {
            reads: self.unmapped.reads + d.reads,
            writes: self.unmapped.writes + d.writes,
        }
    }

    /// All warnings of the board and its devices, in one list.
    pub fn warnings(&self) -> Warnings {
        let mut w = self.warnings.clone();
        w.extend_from(self.dsplink.warnings());
        if let Some(d) = self.dsplink.dmcb() {
            w.extend_from(d.warnings());
        }
        w
    }

    pub fn report(&self) -> BoardReport {
        BoardReport {
            dm: self.dm().map(Dmcb::counters),
            unmapped: self.unmapped_counts(),
            warnings: self.warnings(),
            fault: self.fault.clone(),
        }
    }

    /// Ends the run: puts the ADC recording in place.
    pub fn finish(&mut self) -> Result<(), BenchError> {
        match self.dsplink.dmcb_mut() {
            Some(d) => d.finish(),
            None => Ok(()),
        }
    }

    fn keep(&mut self, f: BoardFault) {
        if self.fault.is_none() {
            self.fault = Some(f);
        }
    }

    fn memory_unmapped(&mut self, a: &ExtAccess, value: Option<u32>) -> Result<(), BusError> {
        let kind = kind_of(a.kind);
        match self.policy {
            UnmappedPolicy::Fault => {
                self.keep(BoardFault::Unmapped {
                    kind,
                    addr: a.addr,
                    value,
                    cycle: a.cycle,
                    pc: None,
                    region: "TIM-40 memory map: nothing decodes this address".into(),
                });
                Err(if kind == AccessKind::Write {
                    BusError::UnmappedWrite { addr: a.addr }
                } else {
                    BusError::UnmappedRead { addr: a.addr }
                })
            }
            UnmappedPolicy::Warn => {
                let what = if kind == AccessKind::Write {
                    self.unmapped.writes += 1;
                    "dropped"
                } else {
                    self.unmapped.reads += 1;
                    "reads 0"
                };
                self.warnings.warn(
                    a.cycle,
                    format!(
                        "{kind} of unmapped address {:#010x} (TIM-40 memory map): {what}",
                        a.addr
                    ),
                );
                Ok(())
            }
        }
    }
}

fn kind_of(k: ChipAccess) -> AccessKind {
    match k {
        ChipAccess::Fetch => AccessKind::Fetch,
        ChipAccess::Write | ChipAccess::DmaWrite => AccessKind::Write,
        ChipAccess::Read | ChipAccess::Iack | ChipAccess::DmaRead => AccessKind::Read,
    }
}

impl<M: Board> Board for LabBoard<M> {
    fn read(&mut self, a: &ExtAccess) -> Result<Reply, BusError> {
        if DspLink::contains(a.addr) {
            return match self.dsplink.read(a.addr, a.cycle) {
                Ok(r) => Ok(Reply {
                    value: r.value,
                    waits: u64::from(r.wait_states),
                }),
                Err(mut f) => {
                    if let BoardFault::Unmapped { kind, .. } = &mut f {
                        *kind = kind_of(a.kind);
                    }
                    self.keep(f);
                    Err(BusError::UnmappedRead { addr: a.addr })
                }
            };
        }
        match self.memory.read(a) {
            Ok(r) => Ok(r),
            Err(_) => self
                .memory_unmapped(a, None)
                .map(|()| Reply { value: 0, waits: 0 }),
        }
    }

    fn write(&mut self, a: &ExtAccess, value: u32) -> Result<u64, BusError> {
        if DspLink::contains(a.addr) {
            return match self.dsplink.write(a.addr, value, a.cycle) {
                Ok(w) => Ok(u64::from(w)),
                Err(f) => {
                    self.keep(f);
                    Err(BusError::UnmappedWrite { addr: a.addr })
                }
            };
        }
        match self.memory.write(a, value) {
            Ok(w) => Ok(w),
            Err(_) => self.memory_unmapped(a, Some(value)).map(|()| 0),
        }
    }

    fn wait_states(&self, addr: u32, kind: ChipAccess) -> u32 {
        if DspLink::contains(addr) {
            self.dsplink.wait_states(addr)
        } else {
            self.memory.wait_states(addr, kind)
        }
    }

    fn iiof(&self) -> u8 {
        let p = self.memory.iiof() & 0xF;
        if self.dsplink.iiof1_asserted() {
            p & !IIOF1_BIT
        } else {
            p
        }
    }

    fn nmi(&self) -> bool {
        self.memory.nmi()
    }

    fn next_event(&self) -> Option<u64> {
        match (self.memory.next_event(), self.dsplink.next_event()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    fn advance(&mut self, cycle: u64) {
        if self.memory.next_event().is_some_and(|t| t <= cycle) {
            self.memory.advance(cycle);
        }
        if let Err(f) = self.dsplink.advance(cycle) {
            self.keep(f);
        }
    }

    fn is_plain(&self, addr: u32) -> bool {
        !DspLink::contains(addr) && self.memory.is_plain(addr)
    }

    fn take_plain_banks(&mut self) -> Vec<c40_emulator::chip::PlainBank> {
        // the module's memory (DSPLINK's spaces are devices, never plain)
        self.memory.take_plain_banks()
    }

    fn set_trace(&mut self, on: bool) {
        if let Some(d) = self.dsplink.dmcb_mut() {
            d.set_trace(on);
        }
    }

    fn drain_trace(&mut self, emit: &mut dyn FnMut(&c40_traces::Event)) {
        if let Some(d) = self.dsplink.dmcb_mut() {
            d.drain_trace(emit);
        }
    }

    #[inline]
    fn trace_pending(&self) -> bool {
        self.dsplink.dmcb().is_some_and(|d| d.trace_pending())
    }

    fn isr_window(&mut self, w: c40_emulator::chip::IsrWindow) {
        if let Some(d) = self.dsplink.dmcb_mut() {
            d.set_isr_window(w);
        }
    }

    fn peek(&self, addr: u32) -> Option<u32> {
        if DspLink::contains(addr) {
            return self.dsplink.maps(addr).then(|| self.dsplink.peek(addr));
        }
        self.memory.peek(addr)
    }

    fn poke(&mut self, addr: u32, value: u32) -> bool {
        !DspLink::contains(addr) && self.memory.poke(addr, value)
    }
}

/// The seed's board: the TIM-40 module's memory ([`Tim40Board`]) + DSPLINK + the DM.
pub type SeedBoard = LabBoard<Tim40Board>;

/// [`lab_chip`] on the TIM-40 module's memory.
pub fn seed_chip(cfg: &LabConfig, bench: BenchConfig) -> (C40<SeedBoard>, Lia) {
    lab_chip(Tim40Board::new(), cfg, bench)
}

/// `--record-adc FILE`: records every DM conversion to `FILE` — a `sample,cycle,ch0,ch1`
/// CSV for `.csv`, a 2-channel 16-bit WAV for `.wav` (case-insensitive) — through the
/// bench's recorder. Any other extension is an error naming the file.
pub fn set_record_adc(
    bench: &mut BenchConfig,
    path: impl Into<std::path::PathBuf>,
) -> Result<(), BenchError> {
    let path = path.into();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("csv") => bench.record_csv = Some(path),
        Some("wav") => bench.record_wav = Some(path),
        _ => {
            return Err(BenchError::Config(format!(
                "--record-adc {}: the file must end in .csv or .wav",
                path.display()
            )))
        }
    }
    Ok(())
}

/// A chip on the lab board, with the LIA attached to its comm ports: what `c40emu run`
/// starts from (load the program, set the PC, run; the host reads through the returned
/// [`Lia`]'s handles).
pub fn lab_chip<M: Board>(
    memory: M,
    cfg: &LabConfig,
    bench: BenchConfig,
) -> (C40<LabBoard<M>>, Lia) {
    let mut chip = C40::new(LabBoard::seed(memory, cfg, bench));
    let lia = cfg.lia();
    lia.attach(&mut chip);
    (chip, lia)
}
