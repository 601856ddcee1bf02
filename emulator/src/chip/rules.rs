//! Every timing rule the chip's peripherals use, in one table (the CPU's own rules are in
//! `cpu/timing.rs`, the pipeline engineer's). Each row carries its label
//! ([`Confirmed::label`]: `[Q]`, `[C3x]`, `[D]`, `[I]`, `[U]`); the cycle-budget report
//! lists the memory-interface rows with their labels (`memif::facts`).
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
    /// Inferred from real-world evidence that is not TI's own statement (register values
    /// in board software, the reasoning in the cited reference section): `[I]`.
    Inferred,
    /// A modelling choice where no source was found: `[U]`.
    Assumed,
}

impl Confirmed {
    /// The reference files' label: `[Q]` quoted from the C4x guide or data sheet, `[C3x]`,
    /// `[D]` derived, `[I]` inferred, `[U]` unverified.
    pub const fn label(self) -> &'static str {
        match self {
            Confirmed::C4xGuide => "[Q]",
            Confirmed::C3xGuide => "[C3x]",
            Confirmed::Derived => "[D]",
            Confirmed::Inferred => "[I]",
            Confirmed::Assumed => "[U]",
        }
    }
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
/// DMA external access: this many cycles plus its wait states (the strobe's SWW/WTCNT
/// combined with the device's RDY, `memif`).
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
        name: "DMA external access = base + W (the strobe's SWW/WTCNT with the device's RDY, as for the CPU)",
        value: DMA_EXTERNAL_BASE_CYCLES,
        unit: "H1 cycles + W",
        source: "ref §4.3 (1 word per cycle per bus) [D]; W: chip::memif",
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
        name: "memory-interface control registers: GMCR at 0x100000 (global bus), LMCR at 0x100004 (local bus)",
        value: 0x10_0000,
        unit: "word address",
        source: "ref memory-interface §1 (HEL-VME LOC_A_MICR/GLOB_A_MICR, AS GMICR/LMICR equ)",
        confirmed: Confirmed::Inferred,
    },
    Rule {
        name: "GMCR/LMCR layout (chip::memif): SWW0 5–4, SWW1 7–6, WTCNT0 10–8, WTCNT1 13–11, PAGESIZE0 18–14, PAGESIZE1 23–19, STRB ACTIVE 28–24, STRB SWITCH 29",
        value: 0,
        unit: "bit layout",
        source: "ref memory-interface §1–§2: 23 register values of LSI, Helios, Ariel, RTEMS, Hunt, Spectrum boards decode consistently only so; TI's figure (SPRU063 ch. 9) not reached",
        confirmed: Confirmed::Inferred,
    },
    Rule {
        name: "STRB ACTIVE n: STRB0 serves bus offsets below 2^(n+1) words (global bus: from 0x80000000), STRB1 the rest; n = 30 → STRB0 everywhere",
        value: 1,
        unit: "log2 offset − n",
        source: "ref memory-interface §1.1 (boundaries of the DSP1, PCI/C44S, MDC40S1 and F5 memory maps)",
        confirmed: Confirmed::Inferred,
    },
    Rule {
        name: "STRB ACTIVE 31 (no value found) treated like 30: STRB0 everywhere",
        value: 31,
        unit: "STRB ACTIVE",
        source: "none found",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "SWW 00: the access lasts as long as the device's RDY holds it (WTCNT ignored, no cap); SWW 01: WTCNT wait states, RDY ignored",
        value: 0,
        unit: "H1 cycles per access",
        source: "ref memory-interface §1.3 (Ariel 'external only' ↔ 'internal only' = +0x50; 'Remove/Add external wait state dependency' = bit 4)",
        confirmed: Confirmed::Inferred,
    },
    Rule {
        name: "SWW 10: the earlier of RDY and WTCNT; SWW 11: both (the later); C3x-style",
        value: 0,
        unit: "H1 cycles per access",
        source: "ref timing §4.2 (C3x-style reading); no C4x source",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "an external access takes 1 + W cycles of its bus (W from the strobe's SWW/WTCNT and the device's RDY); CPU and DMA alike",
        value: 1,
        unit: "H1 cycles + W",
        source: "ref timing §4.3; HEL-CON '0 wait state memory takes 1 cycle'",
        confirmed: Confirmed::Derived,
    },
    Rule {
        name: "PAGESIZE n: pages of 2^(n+1) words",
        value: 1,
        unit: "log2 words − n",
        source: "ref memory-interface §1 (MDC40S1 32K → 14, MDC40S2 128K → 16, C44 512K → 18, DRAM 1K → 9)",
        confirmed: Confirmed::Inferred,
    },
    Rule {
        name: "page-boundary crossing: no extra cycle (not modelled)",
        value: 0,
        unit: "H1 cycles",
        source: "none found (ref timing §4.3 '+1' is [U]; Helios IDROM keeps separate in/out-of-page times for DRAM only)",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "STRB SWITCH: no dead cycle between STRB0 and STRB1 accesses (not modelled)",
        value: 0,
        unit: "H1 cycles",
        source: "none found",
        confirmed: Confirmed::Assumed,
    },
    Rule {
        name: "memory-interface registers after reset: 0 (SWW 00, the board's RDY timing), although Helios calls 0x3E39FFF0 'same as C40 reset'; a program loaded without GMCR/LMCR (exec) runs at the board's own timing",
        value: 0,
        unit: "register value",
        source: "HEL-TL comment (ref memory-interface §0); the emulator's choice",
        confirmed: Confirmed::Assumed,
    },
];

/// From the cycle a request is raised to the E of the ISR's first instruction, straight-line
/// single-cycle code, vector table and stack on chip: 1 (to the next fetch boundary) + 8.
pub const IRQ_LATENCY_FROM_REQUEST: u64 = 9;

/// The one decode of GMCR/LMCR lives in [`super::memif`]; the chip's accesses use it
/// through this name.
pub use super::memif::strobe_waits;

#[cfg(test)]
mod tests {
    #[test]
    fn strobe_decode() {
        use super::strobe_waits;
        use crate::bus::Strobe;
        // reset: SWW 00, the board's RDY decides
        assert_eq!(strobe_waits(0, 0, 3), (Strobe::Strb0, 3));
        // NetAPI's GMCR 0x2F778010 (ref memory-interface §2.1): STRB ACTIVE 15 → STRB0
        // below 0x10000 words (SWW 01, WTCNT 0); STRB1 SWW 00: RDY only, no cap
        assert_eq!(strobe_waits(0x2F77_8010, 0, 5), (Strobe::Strb0, 0));
        assert_eq!(strobe_waits(0x2F77_8010, 0x3000_0300, 7), (Strobe::Strb1, 7));
        assert_eq!(strobe_waits(0x2F77_8010, 0x3000_0300, 9), (Strobe::Strb1, 9));
        // SWW 11 (bits 5–4), WTCNT0 2 (bits 10–8): the longer of the two
        assert_eq!(strobe_waits(3 << 4 | 2 << 8, 0, 1), (Strobe::Strb0, 2));
    }

    #[test]
    fn every_rule_has_a_source() {
        for r in super::RULES {
            assert!(!r.source.is_empty() && !r.name.is_empty());
        }
    }
}
