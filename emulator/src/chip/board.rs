//! The two interfaces the world outside the chip plugs into: [`Board`] (everything on the
//! external buses, the IIOF/NMI pins) and [`CommLink`] (the far end of a comm port).

use crate::bus::BusError;

/// Which external bus an access uses. The C40's split of the address space: the local bus
/// below 0x80000000, the global bus from 0x80000000 [U: ref §4.1; consistent with the
/// seed's memory map, ERAM0 local at 0x300000, ERAM2 global at 0x80000000].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExtBus {
    Local,
    Global,
}

impl ExtBus {
    pub fn of(addr: u32) -> ExtBus {
        if addr >= 0x8000_0000 {
            ExtBus::Global
        } else {
            ExtBus::Local
        }
    }
}

/// What an external bus cycle is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccessKind {
    /// CPU program fetch.
    Fetch,
    /// CPU data read.
    Read,
    /// CPU data write.
    Write,
    /// The IACK instruction's dummy read (the IACK pin is asserted during it).
    Iack,
    /// DMA read.
    DmaRead,
    /// DMA write.
    DmaWrite,
}

impl AccessKind {
    pub fn is_write(self) -> bool {
        matches!(self, AccessKind::Write | AccessKind::DmaWrite)
    }
}

/// One external bus cycle as the board sees it (also what a trace records: cycle, address,
/// direction and strobe).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExtAccess {
    /// H1 cycle the access starts.
    pub cycle: u64,
    pub addr: u32,
    pub kind: AccessKind,
    pub bus: ExtBus,
}

/// External plain RAM handed from the board to the chip ([`Board::take_plain_banks`]):
/// `words.len()` words from `base`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlainBank {
    pub base: u32,
    pub words: Vec<u32>,
}

/// A read's answer: the word and the wait states it cost (0 = a one-cycle access).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reply {
    pub value: u32,
    pub waits: u64,
}

/// The board around the chip: external memory and devices, the IIOF0–3 and NMI pins.
///
/// Time: the board's own events (a sample clock, a host) are reported by
/// [`Board::next_event`]; the chip calls [`Board::advance`] exactly at each such cycle
/// (never past one) and samples the pins afterwards. Accesses carry their own cycle, which
/// is never earlier than the last `advance`.
pub trait Board {
    /// An external read (fetch, data read, DMA read). An address nothing decodes is an
    /// error (the CPU faults on it).
    fn read(&mut self, a: &ExtAccess) -> Result<Reply, BusError>;
    /// An external write; returns the wait states.
    fn write(&mut self, a: &ExtAccess, value: u32) -> Result<u64, BusError>;
    /// The IACK dummy read of an external address; returns the wait states. The default
    /// reads and discards.
    fn iack(&mut self, a: &ExtAccess) -> Result<u64, BusError> {
        self.read(a).map(|r| r.waits)
    }
    /// The wait states the device at `addr` adds to a CPU access of `kind` (its RDY
    /// timing: extra cycles beyond the one-cycle access), without side effects. The chip
    /// asks this for the pipeline model (`Bus::access_timing`) and combines it with the
    /// strobe's SWW/WTCNT settings; the `waits` a CPU access's [`Board::read`] /
    /// [`Board::write`] returns are not added again (DMA accesses still use them).
    /// Default: 0.
    fn wait_states(&self, _addr: u32, _kind: AccessKind) -> u32 {
        0
    }
    /// Levels of IIOF0–IIOF3, bit n = 1 if IIOFn is high (inactive). All high by default.
    fn iiof(&self) -> u8 {
        0xF
    }
    /// Level of NMI (true = high, inactive).
    fn nmi(&self) -> bool {
        true
    }
    /// The next cycle at which the board changes by itself (pins, device state).
    fn next_event(&self) -> Option<u64> {
        None
    }
    /// Bring the board to `cycle` (called exactly at the cycles `next_event` named).
    fn advance(&mut self, _cycle: u64) {}
    /// True if reads of `addr` have no side effect and its value changes only in
    /// [`Board::advance`] or by writes (plain memory). The idle fast-forward only skips
    /// loops whose reads are all plain.
    fn is_plain(&self, _addr: u32) -> bool {
        false
    }
    /// A trace attached (`true`) or detached: the board may keep its own events (ADC
    /// conversions, lost samples) for [`Board::drain_trace`]. Default: none.
    fn set_trace(&mut self, _on: bool) {}
    /// Hand the events kept since the last call to `emit`, oldest first.
    fn drain_trace(&mut self, _emit: &mut dyn FnMut(&c40_traces::Event)) {}
    /// False when [`Board::drain_trace`] would hand nothing (the chip then skips asking it
    /// after a traced step). Default: true (always ask).
    fn trace_pending(&self) -> bool {
        true
    }
    /// Hand the chip the board's plain RAM banks, contents included: from then on the
    /// chip reads, writes, peeks and pokes them itself (CPU and DMA), and the board is
    /// never asked about their addresses again except for [`Board::wait_states`], which
    /// must then be the same throughout each 1K-word page of a bank (an IACK of a bank
    /// address is the chip's dummy read alone: boards that decode IACK keep such
    /// addresses). Plain RAM has no
    /// behaviour of its own, so owning it where the CPU looks it up first saves every
    /// access a trip through the board's address decoding (MAME's address spaces keep
    /// RAM apart from device handlers the same way). Called once, by [`super::C40::new`].
    /// Default: none (the board serves all its addresses).
    fn take_plain_banks(&mut self) -> Vec<PlainBank> {
        Vec::new()
    }
    /// The chip's ISR bookkeeping changed (an outermost ISR was entered or returned): for
    /// devices that count what happens while an ISR runs (the DM's samples lost during
    /// one). Called only on runs that measure ISRs; default: ignored.
    fn isr_window(&mut self, _w: IsrWindow) {}
    /// Read without side effects (debuggers, `--dump`); `None` if nothing is there.
    fn peek(&self, addr: u32) -> Option<u32>;
    /// Store without side effects (program loading); false if nothing is there.
    fn poke(&mut self, addr: u32, value: u32) -> bool;
}

/// When ISRs ran, as far as a device acting at the present cycle can ask: the entry cycle
/// of the outermost open ISR, and the last outermost one that returned (entry, return
/// cycle). The CPU may be up to one step past the device's cycle (a step that starts
/// before a device event completes), so an ISR whose RETI ended after that cycle still
/// ran at it: the same rule as the budget collector's, which sees the same cycles in the
/// IrqTaken and Reti events.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IsrWindow {
    pub open_since: Option<u64>,
    pub last_closed: Option<(u64, u64)>,
}

impl IsrWindow {
    /// An ISR was running at cycle `c`: entered at or before it and not returned before it.
    pub fn running_at(&self, c: u64) -> bool {
        self.open_since.is_some_and(|a| a <= c) || self.last_closed.is_some_and(|(a, b)| a <= c && c < b)
    }
}

/// The far end of one comm port (another processor's port, the host's link adapter, a test
/// reader). Words cross the link one at a time, [`crate::chip::rules::COMM_WORD_CYCLES`]
/// each; the far end's readiness is its flow control — a slow reader stalls the sender and
/// nothing is lost.
pub trait CommLink {
    /// Can a word whose transfer starts at `now` be taken (the far end has room)?
    fn can_accept(&mut self, now: u64) -> bool;
    /// A word sent by the chip arrived completely at `now`.
    fn deliver(&mut self, now: u64, word: u32);
    /// The word the far end wants to send to the chip next, if any.
    fn peek_send(&mut self, _now: u64) -> Option<u32> {
        None
    }
    /// The word offered by `peek_send` has arrived at the chip at `now`.
    fn sent(&mut self, _now: u64) {}
    /// The next cycle at which the far end changes by itself (e.g. a reader frees room).
    fn next_event(&self) -> Option<u64> {
        None
    }
    /// Bring the far end to `cycle` (called exactly at the cycles `next_event` named).
    fn advance(&mut self, _cycle: u64) {}
}
