//! DSPLINK: the QPC/C40B's memory-mapped expansion bus in the site-A module's global memory
//! (seed §4.1.3.2; reference `c4x-toolchain-and-board.md` §5.3).
//!
//! * Base 0xB0000000, four spaces of 256 words: space 1 at +0x000, 2 at +0x100, 3 at
//!   +0x200, 4 at +0x300. Space 1 is the fastest, space 4 the slowest (the one guaranteed
//!   to work with every LSI slave; the seed's PC/DMCB sits there, LK3 = 0x300).
//! * The PC/DMCB is a 16-bit slave on D31–D16 (its registers are at space offsets 0–7; the
//!   [`Dmcb`] does the half-word placement).
//! * Nothing else is fitted: every other DSPLINK address (the rest of the carrier's space,
//!   the other three spaces) is **unmapped**: a [`BoardFault`] naming the address and the
//!   space, or under [`UnmappedPolicy::Warn`] a warning, a count, read 0.
//!
//! # Access time
//!
//! Neither the seed nor any source found gives the wait states per space (reference §5.3,
//! §7 question 10). Chosen, per access, as extra H1 cycles beyond the single-cycle access
//! ([`DsplinkTiming::default`]): **space 1 = 1, space 2 = 3, space 3 = 5, space 4 = 7**.
//! Reasons, none of them a measurement:
//! * the seed's order (§4.1.3.2: space 1 fastest … space 4 slowest);
//! * a ribbon-cable peripheral needs several 40 ns cycles (timing reference §4.3's worked
//!   example: a 150 ns board device → 3 wait states);
//! * the GMCR value NetAPI loads for this module, 0x2F778010 (LSI's MDC40S1_32K), decoded
//!   with the inferred layout of `c40_emulator::chip::memif` (reference
//!   `c4x-memory-interface.md` §1–§2.1): the global bus's STRB0 ends at 0x80010000 (SRAM
//!   bank 2, SWW 01 / WTCNT 0: zero-wait) and everything above, DSPLINK included, is on
//!   STRB1 with SWW 00: the access lasts as long as the device's RDY holds it, with no
//!   internal cap. So the DSPLINK spaces' own timing is all there is (the seed, §4.1.3.2:
//!   the QPC/C40B "supports interrupt and wait signals on the DSPLINK 50 way connector").
//!
//! They are this device's RDY timing, a configuration ([`DsplinkTiming`]), not a fact. The
//! chip combines them with the strobe's SWW/WTCNT (under NetAPI's GMCR: RDY only, so they
//! count as they are).

use crate::dmcb::Dmcb;
use crate::warnings::{AccessKind, BoardFault, UnmappedPolicy, Warnings};

/// DSPLINK base address.
pub const DSPLINK_BASE: u32 = 0xB000_0000;
/// Words per DSPLINK space.
pub const SPACE_WORDS: u32 = 0x100;
/// Words of the four spaces.
pub const DSPLINK_WORDS: u32 = 4 * SPACE_WORDS;

/// Wait states per DSPLINK access, per space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DsplinkTiming {
    /// `wait_states[n - 1]` for space n.
    pub wait_states: [u32; 4],
}

impl Default for DsplinkTiming {
    /// Spaces 1–4: 1, 3, 5, 7 wait states (see the module notes for the reasons).
    fn default() -> Self {
        DsplinkTiming {
            wait_states: [1, 3, 5, 7],
        }
    }
}

/// A served read: the value and the wait states it cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BusAccess {
    pub value: u32,
    pub wait_states: u32,
}

/// Counts of unmapped accesses served under [`UnmappedPolicy::Warn`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct UnmappedCounts {
    pub reads: u64,
    pub writes: u64,
}

/// The DSPLINK bus with what is fitted on it.
#[derive(Debug)]
pub struct DspLink {
    timing: DsplinkTiming,
    policy: UnmappedPolicy,
    /// The PC/DMCB and its space (1–4, LK3).
    dmcb: Option<(u8, Dmcb)>,
    unmapped: UnmappedCounts,
    warnings: Warnings,
}

impl DspLink {
    /// An empty DSPLINK (nothing fitted).
    pub fn new(timing: DsplinkTiming, policy: UnmappedPolicy) -> Self {
        DspLink {
            timing,
            policy,
            dmcb: None,
            unmapped: UnmappedCounts::default(),
            warnings: Warnings::new(),
        }
    }

    /// Fits the PC/DMCB in `space` (1–4; the seed's LK3 setting is 4).
    pub fn with_dmcb(mut self, mut dmcb: Dmcb, space: u8) -> Self {
        let space = space.clamp(1, 4);
        dmcb.set_base(DSPLINK_BASE + u32::from(space - 1) * SPACE_WORDS);
        self.dmcb = Some((space, dmcb));
        self
    }

    /// True if `addr` is a DSPLINK address (0xB0000000..=0xB00003FF).
    pub fn contains(addr: u32) -> bool {
        addr.wrapping_sub(DSPLINK_BASE) < DSPLINK_WORDS
    }

    /// Space (1–4) of a DSPLINK address.
    pub fn space_of(addr: u32) -> Option<u8> {
        Self::contains(addr).then(|| ((addr - DSPLINK_BASE) / SPACE_WORDS) as u8 + 1)
    }

    /// Wait states of an access to `addr` (0 outside DSPLINK).
    pub fn wait_states(&self, addr: u32) -> u32 {
        Self::space_of(addr).map_or(0, |s| self.timing.wait_states[usize::from(s - 1)])
    }

    pub fn timing(&self) -> DsplinkTiming {
        self.timing
    }

    pub fn policy(&self) -> UnmappedPolicy {
        self.policy
    }

    pub fn set_policy(&mut self, policy: UnmappedPolicy) {
        self.policy = policy;
    }

    pub fn dmcb(&self) -> Option<&Dmcb> {
        self.dmcb.as_ref().map(|(_, d)| d)
    }

    pub fn dmcb_mut(&mut self) -> Option<&mut Dmcb> {
        self.dmcb.as_mut().map(|(_, d)| d)
    }

    pub fn unmapped_counts(&self) -> UnmappedCounts {
        self.unmapped
    }

    /// DSPLINK's own warnings (unmapped accesses); the DM's are [`Dmcb::warnings`].
    pub fn warnings(&self) -> &Warnings {
        &self.warnings
    }

    /// The DMCB register offset of `addr`, if it is one of its eight registers.
    fn dmcb_offset(&self, addr: u32) -> Option<u32> {
        let (space, _) = self.dmcb.as_ref()?;
        let base = DSPLINK_BASE + u32::from(space - 1) * SPACE_WORDS;
        let off = addr.wrapping_sub(base);
        (off < crate::dmcb::reg::COUNT).then_some(off)
    }

    fn region(&self, addr: u32) -> String {
        match Self::space_of(addr) {
            None => "not a DSPLINK address".into(),
            Some(s) => {
                let off = (addr - DSPLINK_BASE) % SPACE_WORDS;
                match &self.dmcb {
                    Some((ds, _)) if *ds == s => format!(
                        "DSPLINK space {s} offset {off:#05x}: the PC/DMCB decodes only offsets \
                         0-7 (site A, Table 4.2)"
                    ),
                    _ => format!("DSPLINK space {s} (nothing fitted)"),
                }
            }
        }
    }

    fn unmapped(
        &mut self,
        kind: AccessKind,
        addr: u32,
        value: Option<u32>,
        now: u64,
    ) -> Result<(), BoardFault> {
        let region = self.region(addr);
        match self.policy {
            UnmappedPolicy::Fault => Err(BoardFault::Unmapped {
                kind,
                addr,
                value,
                cycle: now,
                pc: None,
                region,
            }),
            UnmappedPolicy::Warn => {
                match kind {
                    AccessKind::Write => self.unmapped.writes += 1,
                    _ => self.unmapped.reads += 1,
                }
                let what = if kind == AccessKind::Write {
                    "dropped"
                } else {
                    "reads 0"
                };
                self.warnings.warn(
                    now,
                    format!("{kind} of unmapped address {addr:#010x} ({region}): {what}"),
                );
                Ok(())
            }
        }
    }

    /// A CPU (or DMA) read of `addr` at cycle `now`.
    pub fn read(&mut self, addr: u32, now: u64) -> Result<BusAccess, BoardFault> {
        let wait_states = self.wait_states(addr);
        if let Some(off) = self.dmcb_offset(addr) {
            let value = self.dmcb_mut().map_or(Ok(0), |d| d.read(off, now))?;
            return Ok(BusAccess { value, wait_states });
        }
        self.unmapped(AccessKind::Read, addr, None, now)?;
        Ok(BusAccess {
            value: 0,
            wait_states,
        })
    }

    /// A CPU (or DMA) write; returns the wait states.
    pub fn write(&mut self, addr: u32, value: u32, now: u64) -> Result<u32, BoardFault> {
        let ws = self.wait_states(addr);
        if let Some(off) = self.dmcb_offset(addr) {
            if let Some(d) = self.dmcb_mut() {
                d.write(off, value, now)?;
            }
            return Ok(ws);
        }
        self.unmapped(AccessKind::Write, addr, Some(value), now)?;
        Ok(ws)
    }

    /// True if a fitted device decodes `addr`.
    pub fn maps(&self, addr: u32) -> bool {
        self.dmcb_offset(addr).is_some()
    }

    /// A side-effect-free read (debugger/host view).
    pub fn peek(&self, addr: u32) -> u32 {
        match (self.dmcb_offset(addr), self.dmcb()) {
            (Some(off), Some(d)) => d.peek(off),
            _ => 0,
        }
    }

    /// True while a DSPLINK slave drives the interrupt line (IIOF1) low.
    pub fn iiof1_asserted(&self) -> bool {
        self.dmcb().is_some_and(Dmcb::iiof1_asserted)
    }

    /// Next cycle at which something on DSPLINK changes by itself.
    pub fn next_event(&self) -> Option<u64> {
        self.dmcb().and_then(Dmcb::next_event)
    }

    /// Brings the slaves to cycle `now`.
    pub fn advance(&mut self, now: u64) -> Result<(), BoardFault> {
        match self.dmcb_mut() {
            Some(d) => d.advance(now),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaces_and_wait_states() {
        let l = DspLink::new(DsplinkTiming::default(), UnmappedPolicy::Fault);
        assert_eq!(DspLink::space_of(0xB000_0000), Some(1));
        assert_eq!(DspLink::space_of(0xB000_01FF), Some(2));
        assert_eq!(DspLink::space_of(0xB000_0300), Some(4));
        assert_eq!(DspLink::space_of(0xB000_0400), None);
        assert_eq!(DspLink::space_of(0xAFFF_FFFF), None);
        assert_eq!(l.wait_states(0xB000_0305), 7);
        assert_eq!(l.wait_states(0xB000_0005), 1);
    }
}
