//! Every timing rule the chip's peripherals use, in one table (the CPU's own rules are in
//! `cpu/timing.rs`, the pipeline engineer's). The cycle-budget report lists the rows whose
//! [`Rule::confirmed`] is not [`Confirmed::C4xGuide`].
//!
//! Sources: "C4UG p.N" = TMS320C4x User's Guide (SPRU063), PDF page N as served by the
//! reference's S1 mirror; "C3UG" = TMS320C3x User's Guide; "ref §" =
//! `shared/reference/c4x-timing-and-peripherals.md`.

/// How far a rule is backed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Confirmed {
    /// Read on a page of the C4x guide or the C40 data sheet.
    C4xGuide,
    /// Read in the C3x guide only (the C4x block is believed identical).
    C3xGuide,
    /// Derived from confirmed figures (the arithmetic is in the note).
    Derived,
    /// A modelling choice where no source was found.
    Assumed,
}

/// One row of the rules table.
#[derive(Clone, Copy, Debug)]
pub struct Rule {
    pub name: &'static str,
    pub value: u64,
    pub unit: &'static str,
    pub source: &'static str,
    pub confirmed: Confirmed,
}

/// Timer clock (internal source, CLKSRC = 1): one count every this many H1 cycles (f(H1)/2).
pub const TIMER_CLOCK_DIVIDER: u64 = 2;
/// Comm-port link: H1 cycles per 32-bit word when both ends are ready.
pub const COMM_WORD_CYCLES: u64 = 5;
/// Comm-port token hand-over (direction change).
pub const COMM_TOKEN_CYCLES: u64 = 4;
/// Comm-port FIFO depth, words, each direction.
pub const COMM_FIFO_WORDS: usize = 8;
/// DMA read of internal RAM or an on-chip peripheral register.
pub const DMA_INTERNAL_READ_CYCLES: u64 = 1;
/// DMA write of internal RAM or an on-chip peripheral register (a comm-port FIFO).
pub const DMA_INTERNAL_WRITE_CYCLES: u64 = 1;
/// DMA external access: this many cycles plus the board's wait states.
pub const DMA_EXTERNAL_BASE_CYCLES: u64 = 1;
/// CPU cycles lost per DMA access when the channel's DMA PRI is 11 (DMA first) and the
/// access is external (the CPU is assumed to want the same bus); 0 otherwise, since the DMA
/// has its own internal buses.
pub const DMA_STEAL_PER_EXTERNAL_ACCESS: u64 = 1;
/// Edge-triggered IIOFn: low for at least this many H1 cycles after the 1→0 edge.
pub const IIOF_EDGE_MIN_LOW: u64 = 1;

/// The table (also printed by the budget report).
pub const RULES: &[Rule] = &[
    Rule {
        name: "H1 cycle = 2 CLKIN periods (the counted cycle)",
        value: 2,
        unit: "CLKIN periods",
        source: "C40 data sheet SPRS038 speed grades (C40-50: 40 ns); ref §1",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "timer internal clock = f(H1)/2",
        value: TIMER_CLOCK_DIVIDER,
        unit: "H1 cycles per count",
        source: "C3UG p.12-7 (S3-386); ref §7",
        confirmed: Confirmed::C3xGuide,
    },
    Rule {
        name: "timer pulse mode: TINT every 2·P cycles (counter reset on reaching period P)",
        value: 2,
        unit: "× period",
        source: "C3UG p.12-6/12-7; MAME CAGE; ref §7",
        confirmed: Confirmed::C3xGuide,
    },
    Rule {
        name: "timer clock mode: TSTAT toggles each period, TINT on 0→1 = every 4·P cycles",
        value: 4,
        unit: "× period",
        source: "C3UG p.12-6; ref §7 [D]",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "comm-port word transfer (4 bytes, both ends ready)",
        value: COMM_WORD_CYCLES,
        unit: "H1 cycles per word",
        source: "ref §8.4: 20 MB/s per port at C40-50 = 4 bytes per 200 ns",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "comm-port token transfer (direction change)",
        value: COMM_TOKEN_CYCLES,
        unit: "H1 cycles",
        source: "none found (ref §8.4 'a few cycles')",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "comm-port FIFOs",
        value: COMM_FIFO_WORDS as u64,
        unit: "words per direction",
        source: "C4UG p.363 (S2) §12.2",
        confirmed: Confirmed::C4xGuide,
    },
    Rule {
        name: "DMA internal read (RAM block or peripheral register)",
        value: DMA_INTERNAL_READ_CYCLES,
        unit: "H1 cycles",
        source: "none found; DMA has its own buses (data sheet)",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "DMA internal write (RAM block or peripheral register)",
        value: DMA_INTERNAL_WRITE_CYCLES,
        unit: "H1 cycles",
        source: "none found",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "DMA external access = base + board wait states",
        value: DMA_EXTERNAL_BASE_CYCLES,
        unit: "H1 cycles + W",
        source: "ref §4.3 (1 word per cycle per bus) [D]",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "CPU cost of a DMA access: 0 unless DMA PRI = 11 and the access is external",
        value: DMA_STEAL_PER_EXTERNAL_ACCESS,
        unit: "CPU cycles per external DMA access",
        source: "C4UG p.313 Table 11-1 (DMA PRI arbitration); cost per conflict assumed",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "DMA transfer counter decrements when the write completes",
        value: 1,
        unit: "per transfer",
        source: "none found",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "edge-triggered IIOF: low ≥ 1 H1 cycle after the falling edge; latched even while GIE = 0",
        value: IIOF_EDGE_MIN_LOW,
        unit: "H1 cycles",
        source: "C4UG p.189 (7-22)",
        confirmed: Confirmed::C4xGuide,
    },
    Rule {
        name: "level-triggered IIOF: sampled at instruction boundaries (fetch→decode), not latched; flag clears for one cycle at acknowledge and sets again while low",
        value: 1,
        unit: "H1 cycles",
        source: "C4UG p.184 (7-17), p.189 (7-22)",
        confirmed: Confirmed::C4xGuide,
    },
    Rule {
        name: "interrupt latency: a request raised (pin sampled, flag set) in cycle N is acknowledged at the first fetch slot after N (N + 1 in straight-line code); the ISR's first instruction is in E 8 cycles after the acknowledge (CPU rule irq.latency): N + 9",
        value: IRQ_LATENCY_FROM_REQUEST,
        unit: "H1 cycles",
        source: "ref §6.6 (t0 + 1 acknowledge, ≥ t0 + 9 first ISR E); C4UG p.187 (7-20) '≥ 8 cycles' from the acknowledge",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "memory-interface control (0x100000 global, 0x100004 local): SWW0 bits 5–4, WTCNT0 8–6, SWW1 15–14, WTCNT1 18–16, STRB ACTIVE 28–24 (C3x-style positions, as peripherals::dsplink reads NetAPI's GMCR); STRB0 serves bus offsets below 2^(STRB ACTIVE + 14) words, STRB1 the rest",
        value: 0,
        unit: "bit layout",
        source: "ref §4.1/§4.2 (field names; positions and STRB ACTIVE meaning [U], Q1)",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "strobe wait states: SWW 00 = the device's RDY only, 01 = WTCNT only, 10 = whichever ends first (min), 11 = both (max); reset value 0 (SWW 00: the board's own wait states)",
        value: 0,
        unit: "H1 cycles per access",
        source: "ref §4.2 (SWW encoding, C3x-style [U]); ref §4.3 (1 + W per access)",
        confirmed: Confirmed::Assumed,
    },
];

/// From the cycle a request is raised to the E of the ISR's first instruction, straight-line
/// single-cycle code, vector table and stack on chip: 1 (to the next fetch boundary) + 8.
pub const IRQ_LATENCY_FROM_REQUEST: u64 = 9;

/// The strobe and wait states of an external CPU access under the memory-interface control
/// register `ctl` of its bus (layout and semantics: the rows above), given the board's
/// own wait states `rdy` for the address (its RDY timing). `offset` is the address's
/// offset in its bus (0x80000000 subtracted on the global bus).
pub fn strobe_waits(ctl: u32, offset: u32, rdy: u32) -> (crate::bus::Strobe, u32) {
    use crate::bus::Strobe;
    let active = (ctl >> 24) & 0x1F;
    let strb1 = active + 14 < 32 && offset >> (active + 14) != 0;
    let (sww, wtcnt, strobe) = if strb1 {
        ((ctl >> 14) & 3, (ctl >> 16) & 7, Strobe::Strb1)
    } else {
        ((ctl >> 4) & 3, (ctl >> 6) & 7, Strobe::Strb0)
    };
    let w = match sww {
        0 => rdy,
        1 => wtcnt,
        2 => rdy.min(wtcnt),
        _ => rdy.max(wtcnt),
    };
    (strobe, w)
}

#[cfg(test)]
mod tests {
    #[test]
    fn strobe_decode() {
        use super::strobe_waits;
        use crate::bus::Strobe;
        // reset: SWW 00, the board's RDY decides
        assert_eq!(strobe_waits(0, 0, 3), (Strobe::Strb0, 3));
        // NetAPI's GMCR 0x2F778010: STRB ACTIVE 15 → STRB0 below 2^29 words; STRB0
        // SWW 01 WTCNT 0; STRB1 SWW 10 WTCNT 7
        assert_eq!(strobe_waits(0x2F77_8010, 0, 5), (Strobe::Strb0, 0));
        assert_eq!(strobe_waits(0x2F77_8010, 0x3000_0300, 7), (Strobe::Strb1, 7));
        assert_eq!(strobe_waits(0x2F77_8010, 0x3000_0300, 9), (Strobe::Strb1, 7));
        // SWW 11: the longer of the two
        assert_eq!(strobe_waits(3 << 4 | 2 << 6, 0, 1), (Strobe::Strb0, 2));
    }

    #[test]
    fn every_rule_has_a_source() {
        for r in super::RULES {
            assert!(!r.source.is_empty() && !r.name.is_empty());
        }
    }
}
