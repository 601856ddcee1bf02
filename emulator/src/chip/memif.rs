//! The memory-interface control registers: GMCR (global bus, 0x100000) and LMCR (local
//! bus, 0x100004), one layout for both. This is the one decode of their fields; every
//! wait state, strobe choice and page size of an external access (CPU and DMA alike)
//! comes from [`MemIfControl`].
//!
//! TI's register figure (SPRU063 ch. 9) is not public in any source reached, so the
//! layout is **inferred [I]** from 23 register values in real C40 board software:
//! LSI's per-module table (the seed's NetAPI header), Helios' IDROM and Ariel monitor
//! code, RTEMS, Hunt, Spectrum (`shared/reference/c4x-memory-interface.md` §1–§2). They
//! decode consistently only like this:
//!
//! | bits | field | meaning |
//! |---|---|---|
//! | 3–0 | CE0, CE1, DE, AE (names [U]) | 0 in every value found; kept, not interpreted |
//! | 5–4 | STRB0 SWW | 00 = the device's RDY only, 01 = the internal count (WTCNT) only [I]; 10, 11 [U] |
//! | 7–6 | STRB1 SWW | same codes |
//! | 10–8 | STRB0 WTCNT | internal wait count 0–7 |
//! | 13–11 | STRB1 WTCNT | internal wait count 0–7 |
//! | 18–14 | STRB0 PAGESIZE | page of 2^(n+1) words [I] |
//! | 23–19 | STRB1 PAGESIZE | page of 2^(n+1) words [I] |
//! | 28–24 | STRB ACTIVE | STRB0 serves bus offsets below 2^(n+1) words, STRB1 the rest; n ≥ 30: STRB0 everywhere [I] (n = 31 [U]) |
//! | 29 | STRB SWITCH | a dead cycle between STRB0 and STRB1 accesses; cost not modelled [U] |
//! | 31–30 | — | 0 in every value found |
//!
//! The evidence in short (reference §1): the STRB ACTIVE boundaries land exactly on the
//! boards' memory maps (DSP1 DRAM at 0x400000, the C44's shared memory at 0xC0000000,
//! the MDC40S1's PEROM at 0x40000000); values meant to be symmetric (Helios' "same as C40
//! reset" 0x3E39FFF0, RTEMS' 0x3EF78050) decode symmetric; Ariel's "external only" →
//! "internal only" toggle is +0x50 = both SWW fields 00 → 01.
//!
//! Not modelled, no source gives a cost [U]: a page-boundary crossing (PAGESIZE is decoded
//! and reported, it adds no cycle), the STRB SWITCH dead cycle, SWW 10/11's exact
//! semantics (kept C3x-style: 10 = whichever of RDY and the count ends first, 11 = both).
//! The offsets are the address within its bus: the local bus from 0, the global bus from
//! 0x80000000.

use crate::bus::Strobe;

/// The fields of one strobe (STRB0 or STRB1) of a memory-interface control register.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct StrobeFields {
    /// SWW, software wait-state mode (2 bits).
    pub sww: u8,
    /// WTCNT, the internal wait count (3 bits).
    pub wtcnt: u8,
    /// PAGESIZE (5 bits): a page of 2^(n+1) words.
    pub pagesize: u8,
}

impl StrobeFields {
    /// Page size in words, 2^(PAGESIZE + 1) [I].
    pub const fn page_words(&self) -> u64 {
        1u64 << (self.pagesize as u32 + 1)
    }

    /// The wait states of an access on this strobe when the device's own RDY timing is
    /// `rdy` wait states: SWW 00 = RDY only, 01 = WTCNT only [I]; 10 = the earlier of the
    /// two, 11 = both (the later) [U, C3x-style].
    pub const fn waits(&self, rdy: u32) -> u32 {
        let w = self.wtcnt as u32;
        match self.sww {
            0 => rdy,
            1 => w,
            2 => {
                if rdy < w {
                    rdy
                } else {
                    w
                }
            }
            _ => {
                if rdy > w {
                    rdy
                } else {
                    w
                }
            }
        }
    }

    /// The SWW mode as a phrase (for reports), with its label.
    pub const fn sww_text(&self) -> &'static str {
        match self.sww {
            0 => "RDY only [I]",
            1 => "WTCNT only [I]",
            2 => "earlier of RDY and WTCNT [U]",
            _ => "both RDY and WTCNT [U]",
        }
    }
}

/// One memory-interface control register (GMCR or LMCR), decoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MemIfControl {
    /// The register as written.
    pub raw: u32,
    /// Bits 3–0 (CE0, CE1, DE, AE in the reference's naming [U]); not interpreted.
    pub enables: u8,
    /// STRB0 and STRB1 fields.
    pub strb: [StrobeFields; 2],
    /// STRB ACTIVE (5 bits).
    pub strb_active: u8,
    /// STRB SWITCH (bit 29).
    pub strb_switch: bool,
    /// Bits 31–30 (0 in every value found).
    pub high: u8,
}

impl MemIfControl {
    /// Decode a register value (the layout of the module doc).
    pub const fn decode(raw: u32) -> MemIfControl {
        const fn f(raw: u32, sww: u32, wtcnt: u32, ps: u32) -> StrobeFields {
            StrobeFields {
                sww: ((raw >> sww) & 3) as u8,
                wtcnt: ((raw >> wtcnt) & 7) as u8,
                pagesize: ((raw >> ps) & 31) as u8,
            }
        }
        MemIfControl {
            raw,
            enables: (raw & 0xF) as u8,
            strb: [f(raw, 4, 8, 14), f(raw, 6, 11, 19)],
            strb_active: ((raw >> 24) & 31) as u8,
            strb_switch: raw >> 29 & 1 != 0,
            high: (raw >> 30) as u8,
        }
    }

    /// Words of the bus that STRB0 serves from offset 0 (2^(STRB ACTIVE + 1));
    /// `None` when it serves the whole bus (STRB ACTIVE ≥ 30: 2^31 words and up cover
    /// each bus's 2 G words).
    pub const fn strb0_words(&self) -> Option<u64> {
        if self.strb_active >= 30 {
            None
        } else {
            Some(1u64 << (self.strb_active as u32 + 1))
        }
    }

    /// The strobe serving bus offset `offset` (the address minus 0x80000000 on the global
    /// bus).
    pub const fn strobe_of(&self, offset: u32) -> Strobe {
        match self.strb0_words() {
            Some(n) if offset as u64 >= n => Strobe::Strb1,
            _ => Strobe::Strb0,
        }
    }

    /// The fields of strobe `s`.
    pub const fn fields(&self, s: Strobe) -> &StrobeFields {
        match s {
            Strobe::Strb0 => &self.strb[0],
            Strobe::Strb1 => &self.strb[1],
        }
    }

    /// The strobe of an access at bus offset `offset` and its wait states, given the
    /// device's RDY timing `rdy` (its own wait states).
    pub const fn access(&self, offset: u32, rdy: u32) -> (Strobe, u32) {
        let s = self.strobe_of(offset);
        (s, self.fields(s).waits(rdy))
    }
}

/// [`MemIfControl::access`] of the raw register `ctl`: the strobe and wait states of an
/// external access at bus offset `offset` whose device adds `rdy` wait states.
#[inline]
pub const fn strobe_waits(ctl: u32, offset: u32, rdy: u32) -> (Strobe, u32) {
    MemIfControl::decode(ctl).access(offset, rdy)
}

/// The register (index into the chip's pair: 0 = GMCR, 1 = LMCR) and bus offset of an
/// external address.
#[inline]
pub const fn bus_of(addr: u32) -> (usize, u32) {
    if addr >= 0x8000_0000 {
        (0, addr - 0x8000_0000)
    } else {
        (1, addr)
    }
}

/// The memory-interface facts a cycle count rests on, each with its label (`[I]`, `[U]`,
/// …): the rows of the chip's rule table about the memory interface, then what `gmcr` and
/// `lmcr` decode to, strobe by strobe (for the budget report).
pub fn facts(gmcr: u32, lmcr: u32) -> Vec<(&'static str, String)> {
    let about = |n: &str| ["GMCR", "STRB", "SWW", "PAGESIZE", "page-boundary", "memory-interface", "external access"].iter().any(|k| n.contains(k));
    let mut v: Vec<(&'static str, String)> = super::rules::RULES
        .iter()
        .filter(|r| about(r.name))
        .map(|r| (r.confirmed.label(), format!("{} ({})", r.name, r.source)))
        .collect();
    for (bus, raw, base) in [("local", lmcr, 0u64), ("global", gmcr, 0x8000_0000u64)] {
        let d = MemIfControl::decode(raw);
        let split = d.strb0_words().map_or(1u64 << 31, |n| n.min(1 << 31));
        let ranges = [(base, base + split), (base + split, base + (1 << 31))];
        for (k, (lo, hi)) in ranges.into_iter().enumerate() {
            if lo >= hi {
                continue;
            }
            let f = &d.strb[k];
            let waits = match f.sww {
                0 => "the device's RDY wait states".to_string(),
                1 => format!("{} wait states", f.wtcnt),
                _ => format!("RDY combined with WTCNT {}", f.wtcnt),
            };
            let label = if f.sww < 2 { "[I]" } else { "[U]" };
            v.push((
                label,
                format!(
                    "{bus} STRB{k} 0x{lo:08X}-0x{:08X} under {} 0x{raw:08X}: SWW {:02b} ({}), WTCNT {} -> {waits}; PAGESIZE {} (pages of {} words, no page cost)",
                    hi - 1,
                    if bus == "local" { "LMCR" } else { "GMCR" },
                    f.sww,
                    f.sww_text(),
                    f.wtcnt,
                    f.pagesize,
                    f.page_words()
                ),
            ));
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reset_value_rdy_only() {
        // The emulator's reset value 0: SWW 00 on both strobes, the device's RDY decides
        // (STRB ACTIVE 0 leaves STRB0 only offsets 0 and 1).
        assert_eq!(strobe_waits(0, 1, 3), (Strobe::Strb0, 3));
        assert_eq!(strobe_waits(0, 0x4000_0000, 3), (Strobe::Strb1, 3));
    }

    #[test]
    fn facts_of_the_seed_module() {
        let f = facts(0x2F77_8010, 0x3DEB_A050);
        let line = |p: &str| f.iter().find(|(_, t)| t.starts_with(p)).map(|(l, t)| (*l, t.clone())).unwrap();
        let (l, t) = line("local STRB0 0x00000000-0x3FFFFFFF");
        assert_eq!(l, "[I]");
        assert!(t.contains("-> 0 wait states"), "{t}");
        assert!(line("local STRB1 0x40000000-0x7FFFFFFF").1.contains("-> 4 wait states"));
        assert!(line("global STRB0 0x80000000-0x8000FFFF").1.contains("-> 0 wait states"));
        assert!(line("global STRB1 0x80010000-0xFFFFFFFF").1.contains("RDY wait states"));
        assert!(f.iter().any(|(l, t)| *l == "[U]" && t.starts_with("page-boundary")));
        assert!(f.iter().any(|(l, t)| *l == "[I]" && t.starts_with("GMCR/LMCR layout")));
    }

    #[test]
    fn boundary_shift_never_overflows() {
        for act in 0..32u32 {
            let c = MemIfControl::decode(act << 24);
            let _ = c.strobe_of(u32::MAX);
            assert_eq!(c.strb0_words().is_none(), act >= 30);
        }
    }
}
