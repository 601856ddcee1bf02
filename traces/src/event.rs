//! The event stream: plain, `Copy`, allocation-free records of what the chip and the board
//! did, each stamped with the master cycle counter.
//!
//! # Units and conventions (every emitter must follow these)
//! - `cycle` is the master cycle counter: **H1 cycles** (CLKIN/2; 40 ns on the seed's
//!   50 MHz C40). It is the same counter for CPU, chip peripherals and board devices.
//! - Addresses are 32-bit word addresses (`u32`), data words are `u32`. Extended-precision
//!   register values (R0–R11, 40 bits) are carried as `u64` (exponent in bits 39–32).
//! - Events are emitted in nondecreasing `cycle` order as far as the emitter can manage.
//!   Sinks tolerate small disorder (the VCD sink clamps an early stamp to the current
//!   time; nothing else depends on order except the ISR bracketing below).
//! - [`Instr`]: `cycle` is the first cycle the instruction is charged for; `cycles` is the
//!   number of cycles charged to it (base cost + `stall`). So `cycle + cycles` is the next
//!   instruction's `cycle` when nothing else (interrupt entry, IDLE) intervenes.
//! - ISR bracketing: [`IrqTaken`] is emitted when the CPU accepts the interrupt, before the
//!   ISR's first [`Instr`]; the first `Instr` after an `IrqTaken` **is** the ISR's first
//!   instruction (nothing else marks it). [`Reti`] is emitted after the `Instr` of the
//!   RETIcond that returned (for RETIcondD: after its third delay slot), with `cycle` = the
//!   first cycle after the ISR (= `cycle + cycles` of the ISR's last instruction).

use serde::{Deserialize, Serialize};

/// Master cycle counter value (H1 cycles).
pub type Cycle = u64;

/// Why an instruction was charged more cycles than its base cost.
///
/// A coarse classification for humans and filters; the exact rule of the pipeline-timing
/// table is carried beside it as a numeric id ([`Instr::rule`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StallCause {
    /// No stall (`stall == 0`).
    #[default]
    None,
    /// Program-flow conflict: a standard branch, call, return or trap flushing the fetch.
    Branch,
    /// Register conflict: an address register written then used for addressing.
    Register,
    /// Memory conflict: two accesses to one internal block or bus in a cycle.
    Memory,
    /// Wait states of an external access (STRB/LSTRB `STRBn SWW`/`WTCNT`, or READY).
    WaitState,
    /// Instruction-cache miss (fetch from external memory).
    Cache,
    /// A comm-port FIFO was empty (read) or full (write): the CPU waited.
    CommPort,
    /// A DMA channel of higher priority won the bus.
    Dma,
    /// Several causes; `rule` names the dominant one.
    Mixed,
}

impl StallCause {
    /// Short lower-case name (as in JSON).
    pub const fn name(self) -> &'static str {
        match self {
            StallCause::None => "none",
            StallCause::Branch => "branch",
            StallCause::Register => "register",
            StallCause::Memory => "memory",
            StallCause::WaitState => "wait_state",
            StallCause::Cache => "cache",
            StallCause::CommPort => "comm_port",
            StallCause::Dma => "dma",
            StallCause::Mixed => "mixed",
        }
    }
}

/// Pipeline-rule id meaning "no rule" (no stall).
pub const NO_RULE: u16 = 0;

/// Registers an instruction changed: up to [`RegWrites::CAP`] (register number, value)
/// pairs, filled by the emitter. Register numbers are the C4x instruction-field numbers
/// (R0–R7 = 0x00–0x07, AR0–AR7 = 0x08–0x0F, DP 0x10, IR0, IR1, BK, SP, ST 0x15, DIE, IIE,
/// IIF, RS, RE, RC 0x1B, R8–R11 = 0x1C–0x1F; see [`reg_name`]); 0x20/0x21 are the
/// expansion registers IVTP/TVTP. Values are 40-bit for R0–R11, 32-bit otherwise.
///
/// Fixed size, no allocation. Pushing more than `CAP` registers keeps the first `CAP` and
/// counts the rest in [`RegWrites::dropped`].
#[derive(Clone, Copy, Default, PartialEq, Eq, Hash)]
pub struct RegWrites {
    n: u8,
    dropped: u8,
    reg: [u8; Self::CAP],
    /// Bits 39–32 of each value.
    hi: [u8; Self::CAP],
    lo: [u32; Self::CAP],
}

impl RegWrites {
    /// Most registers one event carries (a parallel MPYF3||ADDF3 with two AR updates
    /// writes 4 besides ST; ST may be the 5th and is then dropped and counted).
    pub const CAP: usize = 4;

    /// No registers.
    pub const EMPTY: RegWrites = RegWrites {
        n: 0,
        dropped: 0,
        reg: [0; 4],
        hi: [0; 4],
        lo: [0; 4],
    };

    /// Record that register `reg` now holds `value` (40 bits kept).
    #[inline]
    pub fn push(&mut self, reg: u8, value: u64) {
        let i = self.n as usize;
        if i < Self::CAP {
            self.reg[i] = reg;
            self.hi[i] = (value >> 32) as u8;
            self.lo[i] = value as u32;
            self.n += 1;
        } else {
            self.dropped = self.dropped.saturating_add(1);
        }
    }

    /// Builder form of [`push`](Self::push).
    #[inline]
    pub fn with(mut self, reg: u8, value: u64) -> Self {
        self.push(reg, value);
        self
    }

    pub fn len(&self) -> usize {
        self.n as usize
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Writes that did not fit.
    pub fn dropped(&self) -> u8 {
        self.dropped
    }

    /// The `i`-th (register, value) pair.
    pub fn get(&self, i: usize) -> Option<(u8, u64)> {
        (i < self.len()).then(|| {
            (
                self.reg[i],
                (u64::from(self.hi[i]) << 32) | u64::from(self.lo[i]),
            )
        })
    }

    /// The pairs in push order.
    pub fn iter(&self) -> impl Iterator<Item = (u8, u64)> + '_ {
        (0..self.len()).filter_map(|i| self.get(i))
    }
}

impl std::fmt::Debug for RegWrites {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut l = f.debug_map();
        for (r, v) in self.iter() {
            l.entry(&reg_name(r), &format_args!("{v:#x}"));
        }
        l.finish()
    }
}

/// Serialized as `[[reg, value], ...]` (the dropped count is not serialized).
impl Serialize for RegWrites {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = s.serialize_seq(Some(self.len()))?;
        for p in self.iter() {
            seq.serialize_element(&p)?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for RegWrites {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v: Vec<(u8, u64)> = Vec::deserialize(d)?;
        let mut r = RegWrites::EMPTY;
        for (reg, val) in v {
            r.push(reg, val);
        }
        Ok(r)
    }
}

/// TI name of a register number as used in [`RegWrites`] ("?" for unknown numbers).
pub fn reg_name(reg: u8) -> &'static str {
    const NAMES: [&str; 34] = [
        "R0", "R1", "R2", "R3", "R4", "R5", "R6", "R7", "AR0", "AR1", "AR2", "AR3", "AR4", "AR5",
        "AR6", "AR7", "DP", "IR0", "IR1", "BK", "SP", "ST", "DIE", "IIE", "IIF", "RS", "RE", "RC",
        "R8", "R9", "R10", "R11", "IVTP", "TVTP",
    ];
    NAMES.get(reg as usize).copied().unwrap_or("?")
}

/// True for the 40-bit extended-precision registers R0–R11.
pub const fn reg_is_ext(reg: u8) -> bool {
    reg < 8 || (reg >= 28 && reg < 32)
}

/// An instruction retired (executed). One per execution: an instruction repeated by RPTS
/// is one event per repetition.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Instr {
    /// First cycle charged to the instruction.
    pub cycle: Cycle,
    pub pc: u32,
    pub word: u32,
    /// Cycles charged to it, stalls included (≥ 1).
    pub cycles: u32,
    /// Of `cycles`, those that were stalls.
    pub stall: u32,
    pub cause: StallCause,
    /// Pipeline-rule table id of the (dominant) stall; [`NO_RULE`] if none.
    pub rule: u16,
    /// Registers changed (may be empty if the emitter does not track them).
    pub regs: RegWrites,
}

/// Read or write.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dir {
    #[default]
    Read,
    Write,
}

/// Which strobe/port an access went out on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strobe {
    /// On-chip RAM, ROM or the peripheral bus (no external strobe).
    #[default]
    Internal,
    /// Global bus, STRB0.
    Strb0,
    /// Global bus, STRB1.
    Strb1,
    /// Local bus, LSTRB0.
    Lstrb0,
    /// Local bus, LSTRB1.
    Lstrb1,
}

impl Strobe {
    pub const ALL: [Strobe; 5] = [
        Strobe::Internal,
        Strobe::Strb0,
        Strobe::Strb1,
        Strobe::Lstrb0,
        Strobe::Lstrb1,
    ];
    pub const fn name(self) -> &'static str {
        match self {
            Strobe::Internal => "internal",
            Strobe::Strb0 => "strb0",
            Strobe::Strb1 => "strb1",
            Strobe::Lstrb0 => "lstrb0",
            Strobe::Lstrb1 => "lstrb1",
        }
    }
}

/// Who made a bus access.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Initiator {
    /// CPU data access.
    #[default]
    Cpu,
    /// CPU program fetch.
    Fetch,
    /// DMA channel (0–5).
    Dma(u8),
}

/// One bus access (CPU data, program fetch or DMA).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct BusAccess {
    /// First cycle of the access (strobe low).
    pub cycle: Cycle,
    pub addr: u32,
    pub value: u32,
    pub dir: Dir,
    pub strobe: Strobe,
    pub by: Initiator,
    /// Wait states inserted (0 for a zero-wait access).
    pub wait: u16,
}

/// An external interrupt/reset pin.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Pin {
    #[default]
    Iiof0,
    Iiof1,
    Iiof2,
    Iiof3,
    Nmi,
}

impl Pin {
    pub const ALL: [Pin; 5] = [Pin::Iiof0, Pin::Iiof1, Pin::Iiof2, Pin::Iiof3, Pin::Nmi];
    pub const fn name(self) -> &'static str {
        match self {
            Pin::Iiof0 => "iiof0",
            Pin::Iiof1 => "iiof1",
            Pin::Iiof2 => "iiof2",
            Pin::Iiof3 => "iiof3",
            Pin::Nmi => "nmi",
        }
    }
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// An interrupt pin changed level (as the chip samples it). `high` is the electrical level;
/// IIOFn and NMI are active low.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PinChange {
    pub cycle: Cycle,
    pub pin: Pin,
    pub high: bool,
}

/// An interrupt flag was latched (an IIF/IF bit set).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IrqLatched {
    pub cycle: Cycle,
    /// Vector number (IVTP + vector holds the ISR address; 0x04 = IIOF1).
    pub vector: u8,
}

/// The CPU accepted an interrupt.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IrqTaken {
    /// Cycle the acceptance (return-address push, vector fetch) begins.
    pub cycle: Cycle,
    pub vector: u8,
    /// Latency start: the cycle the request was asserted (pin edge or level seen by the
    /// chip, or the internal flag set). Latency = first ISR instruction − this.
    pub asserted: Cycle,
    /// Address pushed as the return address.
    pub return_pc: u32,
    /// The ISR address read from the vector table.
    pub isr_pc: u32,
}

/// Return from interrupt: control is back at `return_pc`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Reti {
    /// First cycle after the ISR.
    pub cycle: Cycle,
    /// Address of the RETIcond(D) instruction.
    pub pc: u32,
    pub return_pc: u32,
}

/// A DMA channel moved one word.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DmaWord {
    pub cycle: Cycle,
    pub channel: u8,
    pub src: u32,
    pub dst: u32,
    pub value: u32,
}

/// A DMA channel started (`active`) or finished/stopped a transfer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DmaState {
    pub cycle: Cycle,
    pub channel: u8,
    pub active: bool,
}

/// A word entered (`Read`: the CPU/DMA took it from the input FIFO) or left (`Write`: put
/// in the output FIFO) a comm port.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommWord {
    pub cycle: Cycle,
    /// Port 0–5.
    pub port: u8,
    pub dir: Dir,
    pub value: u32,
}

/// An access to DSPLINK (the TIM-40 board's expansion bus, 0xB0000000..).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Dsplink {
    pub cycle: Cycle,
    pub addr: u32,
    pub dir: Dir,
    /// The full 32-bit bus word (PC/DMCB data is on D16–D31).
    pub value: u32,
    pub wait: u16,
}

/// The Crystal DM converted sample `k` (both channels).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DmSample {
    pub cycle: Cycle,
    pub k: u64,
    /// The two 16-bit ADC codes (two's complement, as the converter outputs them).
    pub codes: [i16; 2],
    /// The previous sample's input-full status was still unacknowledged (its interrupt not
    /// yet serviced) when this one completed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub late: bool,
}

/// Sample `k` was overwritten before the DSP read it (the input-full condition was still
/// set when the next conversion finished).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DmLost {
    pub cycle: Cycle,
    pub k: u64,
}

/// A word crossed the LIA (link interface adapter) between the host and comm port 1.
/// `Write` = DSP → host, `Read` = host → DSP.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LiaWord {
    pub cycle: Cycle,
    pub dir: Dir,
    pub value: u32,
}

/// A caller-defined marker (e.g. "host read done", a breakpoint), id and argument free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Marker {
    pub cycle: Cycle,
    pub id: u32,
    pub arg: u32,
}

/// One event. `Copy`, at most 64 bytes (checked by a test), no heap data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Event {
    Instr(Instr),
    Bus(BusAccess),
    Pin(PinChange),
    IrqLatched(IrqLatched),
    IrqTaken(IrqTaken),
    Reti(Reti),
    DmaWord(DmaWord),
    DmaState(DmaState),
    Comm(CommWord),
    Dsplink(Dsplink),
    DmSample(DmSample),
    DmLost(DmLost),
    Lia(LiaWord),
    Marker(Marker),
}

/// Event kinds, for filters (a `u16` bit set; see [`KindMask`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum Kind {
    Instr,
    Bus,
    Pin,
    IrqLatched,
    IrqTaken,
    Reti,
    DmaWord,
    DmaState,
    Comm,
    Dsplink,
    DmSample,
    DmLost,
    Lia,
    Marker,
}

impl Kind {
    pub const ALL: [Kind; 14] = [
        Kind::Instr,
        Kind::Bus,
        Kind::Pin,
        Kind::IrqLatched,
        Kind::IrqTaken,
        Kind::Reti,
        Kind::DmaWord,
        Kind::DmaState,
        Kind::Comm,
        Kind::Dsplink,
        Kind::DmSample,
        Kind::DmLost,
        Kind::Lia,
        Kind::Marker,
    ];
}

/// A set of [`Kind`]s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct KindMask(pub u16);

impl KindMask {
    pub const ALL: KindMask = KindMask((1 << Kind::ALL.len()) - 1);
    pub const NONE: KindMask = KindMask(0);
    /// Interrupt pins, latches, acceptance and RETI.
    pub const INTERRUPTS: KindMask = KindMask(
        1 << Kind::Pin as u8
            | 1 << Kind::IrqLatched as u8
            | 1 << Kind::IrqTaken as u8
            | 1 << Kind::Reti as u8,
    );

    pub const fn of(kinds: &[Kind]) -> KindMask {
        let mut m = 0u16;
        let mut i = 0;
        while i < kinds.len() {
            m |= 1 << kinds[i] as u8;
            i += 1;
        }
        KindMask(m)
    }
    #[inline]
    pub const fn contains(self, k: Kind) -> bool {
        self.0 & (1 << k as u8) != 0
    }
    pub const fn with(self, k: Kind) -> KindMask {
        KindMask(self.0 | 1 << k as u8)
    }
    pub const fn without(self, k: Kind) -> KindMask {
        KindMask(self.0 & !(1 << k as u8))
    }
    pub const fn union(self, o: KindMask) -> KindMask {
        KindMask(self.0 | o.0)
    }
}

impl Event {
    /// The event's cycle stamp.
    #[inline]
    pub fn cycle(&self) -> Cycle {
        match self {
            Event::Instr(e) => e.cycle,
            Event::Bus(e) => e.cycle,
            Event::Pin(e) => e.cycle,
            Event::IrqLatched(e) => e.cycle,
            Event::IrqTaken(e) => e.cycle,
            Event::Reti(e) => e.cycle,
            Event::DmaWord(e) => e.cycle,
            Event::DmaState(e) => e.cycle,
            Event::Comm(e) => e.cycle,
            Event::Dsplink(e) => e.cycle,
            Event::DmSample(e) => e.cycle,
            Event::DmLost(e) => e.cycle,
            Event::Lia(e) => e.cycle,
            Event::Marker(e) => e.cycle,
        }
    }

    #[inline]
    pub fn kind(&self) -> Kind {
        match self {
            Event::Instr(_) => Kind::Instr,
            Event::Bus(_) => Kind::Bus,
            Event::Pin(_) => Kind::Pin,
            Event::IrqLatched(_) => Kind::IrqLatched,
            Event::IrqTaken(_) => Kind::IrqTaken,
            Event::Reti(_) => Kind::Reti,
            Event::DmaWord(_) => Kind::DmaWord,
            Event::DmaState(_) => Kind::DmaState,
            Event::Comm(_) => Kind::Comm,
            Event::Dsplink(_) => Kind::Dsplink,
            Event::DmSample(_) => Kind::DmSample,
            Event::DmLost(_) => Kind::DmLost,
            Event::Lia(_) => Kind::Lia,
            Event::Marker(_) => Kind::Marker,
        }
    }

    /// The addresses an address filter looks at: the PC of an instruction, the address of
    /// a bus or DSPLINK access, the source and destination of a DMA word, the ISR address of
    /// an acceptance and the RETI's address. `None` for events that carry no address.
    #[inline]
    pub fn addrs(&self) -> Option<(u32, u32)> {
        match self {
            Event::Instr(e) => Some((e.pc, e.pc)),
            Event::Bus(e) => Some((e.addr, e.addr)),
            Event::Dsplink(e) => Some((e.addr, e.addr)),
            Event::DmaWord(e) => Some((e.src, e.dst)),
            Event::IrqTaken(e) => Some((e.isr_pc, e.isr_pc)),
            Event::Reti(e) => Some((e.pc, e.pc)),
            _ => None,
        }
    }
}

macro_rules! from_impls {
    ($($t:ident => $v:ident),* $(,)?) => {
        $(impl From<$t> for Event {
            #[inline]
            fn from(e: $t) -> Event { Event::$v(e) }
        })*
    };
}
from_impls!(
    Instr => Instr, BusAccess => Bus, PinChange => Pin, IrqLatched => IrqLatched,
    IrqTaken => IrqTaken, Reti => Reti, DmaWord => DmaWord, DmaState => DmaState,
    CommWord => Comm, Dsplink => Dsplink, DmSample => DmSample, DmLost => DmLost,
    LiaWord => Lia, Marker => Marker,
);

/// RETIcond / RETIcondD recognition from the instruction word alone (the C4x encodings
/// `0x7800_0000`/`0x7820_0000`, mask `0xFFE0_FFFF`, condition in bits 20–16).
///
/// Returns `None` if `word` is not a RETI, else `(delay_slots, unconditional)`: 0 slots for
/// RETIcond, 3 for RETIcondD; `unconditional` when the condition is U (0).
pub fn reti_word(word: u32) -> Option<(u8, bool)> {
    let uncond = (word >> 16) & 0x1F == 0;
    match word & 0xFFE0_FFFF {
        0x7800_0000 => Some((0, uncond)),
        0x7820_0000 => Some((3, uncond)),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn event_is_small() {
        assert!(
            std::mem::size_of::<Event>() <= 64,
            "{}",
            std::mem::size_of::<Event>()
        );
    }

    #[test]
    fn regwrites_roundtrip_40_bits() {
        let mut r = RegWrites::EMPTY;
        r.push(0, 0x81_2345_6789);
        r.push(8, 0x300);
        r.push(0x15, 1);
        r.push(1, 2);
        r.push(2, 3);
        assert_eq!(r.len(), 4);
        assert_eq!(r.dropped(), 1);
        assert_eq!(r.get(0), Some((0, 0x81_2345_6789)));
        let j = serde_json::to_string(&r).unwrap();
        assert_eq!(j, "[[0,554642532233],[8,768],[21,1],[1,2]]");
        let back: RegWrites = serde_json::from_str(&j).unwrap();
        assert_eq!(
            back.iter().collect::<Vec<_>>(),
            r.iter().collect::<Vec<_>>()
        );
    }

    #[test]
    fn reti_words() {
        assert_eq!(reti_word(0x7800_0000), Some((0, true))); // RETIU
        assert_eq!(reti_word(0x7820_0000), Some((3, true))); // RETIUD
        assert_eq!(reti_word(0x7801_0000), Some((0, false))); // RETILO
        assert_eq!(reti_word(0x7880_0000), None); // RETScond
        assert_eq!(reti_word(0x0870_002F), None);
    }

    #[test]
    fn json_is_tagged() {
        let e = Event::from(DmLost { cycle: 5, k: 2 });
        assert_eq!(
            serde_json::to_string(&e).unwrap(),
            r#"{"type":"dm_lost","cycle":5,"k":2}"#
        );
        let back: Event = serde_json::from_str(r#"{"type":"dm_lost","cycle":5,"k":2}"#).unwrap();
        assert_eq!(back, e);
    }
}
