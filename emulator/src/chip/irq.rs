//! IIF bit layout and the interrupt request logic (pins, flags, levels → CPU requests).
//!
//! IIF (Helios `include/ampp/c40.m`, consistent with the seed's `load_iif(0xB0)` "IIOF1
//! level-triggered" and other boards' `OR 90h,IIF` for an edge-triggered IIOF1; the C4x
//! guide's IIF figure (p.3-13) could not be reached): for IIOFn, FUNCn = bit 4n (1 =
//! interrupt pin, 0 = general-purpose I/O), TYPEn = 4n+1 (interrupt pin: 1 = level, 0 =
//! edge; I/O pin: 1 = output), FLAGn = 4n+2 (interrupt flag / pin value; write 0 to
//! clear), EIIOFn = 4n+3 (CPU enable). NMI flag 16, TINT0 flag 24, DMA INT0–5 flags
//! 25–30, TINT1 flag 31.
//!
//! Behaviour (C4x guide p.184, p.189): an edge (1→0, low ≥ 1 cycle) latches FLAGn whatever
//! GIE and EIIOFn are; a level is unlatched — FLAGn follows the pin (set while low) and is
//! seen at instruction boundaries. The acknowledge (the CPU taking the interrupt) clears
//! the flag; a level still low sets it again one cycle later, so RETI with the pin low
//! re-enters the ISR. Comm-port interrupts have no flag (levels from FIFO state).
//!
//! **The CPU's check.** `cpu::interrupts::iif_bit` reads bit 4n (FUNCn) as the enable of
//! IIOFn. The chip raises an IIOFn request to the CPU only when FUNCn, EIIOFn and FLAGn
//! are all set, so the CPU's check passes exactly when it should; the CPU should still
//! test bit 4n+3 (EIIOFn) — see the chip module doc.

pub const fn func(n: u32) -> u32 {
    1 << (4 * n)
}
pub const fn type_level(n: u32) -> u32 {
    1 << (4 * n + 1)
}
pub const fn flag(n: u32) -> u32 {
    1 << (4 * n + 2)
}
pub const fn eiiof(n: u32) -> u32 {
    1 << (4 * n + 3)
}
pub const IIF_NMI: u32 = 1 << 16;
pub const IIF_TINT0: u32 = 1 << 24;
pub const IIF_TINT1: u32 = 1 << 31;
pub const fn iif_dma(c: usize) -> u32 {
    1 << (25 + c)
}

/// Vector numbers (reference timing §6.2).
pub const V_NMI: u8 = 0x01;
pub const V_TINT0: u8 = 0x02;
pub const V_IIOF0: u8 = 0x03;
pub const V_COMM0: u8 = 0x0D;
pub const V_DMA0: u8 = 0x25;
pub const V_TINT1: u8 = 0x2B;

/// The IIF flag a vector's acknowledge clears (0 for comm-port levels).
pub fn ack_flag(v: u8) -> u32 {
    match v {
        V_NMI => IIF_NMI,
        V_TINT0 => IIF_TINT0,
        3..=6 => flag((v - V_IIOF0) as u32),
        0x25..=0x2A => iif_dma((v - V_DMA0) as usize),
        V_TINT1 => IIF_TINT1,
        _ => 0,
    }
}

/// New IIF from the pins: level pins' flags follow the pin, edges latch, general-purpose
/// inputs read the pin.
pub fn iif_from_pins(iif: u32, pins: u8, edges: u8) -> u32 {
    // Bit-parallel over the four pins (asked at every slice boundary): each pin's FUNC,
    // TYPE and pin/edge bits at bit 4n, the new FLAG written at 4n + 2.
    let spread = |b: u8| {
        let b = b as u32;
        (b & 1) | (b & 2) << 3 | (b & 4) << 6 | (b & 8) << 9
    };
    const ONES: u32 = 0x1111;
    let func = iif & ONES;
    let level = iif >> 1 & ONES;
    let high = spread(pins);
    let low = !high & ONES;
    let edge = spread(edges);
    // interrupt pin, level: FLAG = low; edge: a falling edge sets FLAG;
    // general-purpose input (TYPE 0): FLAG = the pin; output: FLAG kept
    let set = func & level & low | func & !level & edge | !func & !level & high & ONES;
    let clear = func & level & high | !func & !level & low & ONES;
    (iif | set << 2) & !(clear << 2)
}

/// The requests to the CPU, bit v = vector v, from IIF and the comm-port conditions
/// (`conds[n]` = ICFULL, ICRDY, OCRDY, OCEMPTY as bits 0–3).
pub fn requests(iif: u32, conds: &[u8; 6]) -> u64 {
    // Bit-parallel (asked at every slice boundary): IIOFn requests where bits 4n (FUNCn),
    // 4n+2 (FLAGn) and 4n+3 (EIIOFn) are all set, gathered from bit 4n to vector 3 + n.
    let iiof = iif & (iif >> 2) & (iif >> 3) & 0x1111;
    let iiof = (iiof | iiof >> 3 | iiof >> 6 | iiof >> 9) & 0xF;
    let mut r = (iif as u64 >> 16 & 1) << V_NMI
        | (iif as u64 >> 24 & 1) << V_TINT0
        | (iiof as u64) << V_IIOF0
        | (iif as u64 >> 25 & 0x3F) << V_DMA0
        | (iif as u64 >> 31) << V_TINT1;
    if conds != &[0; 6] {
        for (n, &c) in conds.iter().enumerate() {
            r |= (c as u64 & 0xF) << (V_COMM0 as usize + 4 * n);
        }
    }
    r
}

/// The comm-port vectors 0x0D–0x24.
pub const COMM_VECTORS: u64 = 0xFF_FFFF << V_COMM0;

/// Every vector the chip drives.
pub const MANAGED: u64 = (1 << V_NMI) | (1 << V_TINT0) | (0xF << V_IIOF0) | (0xFF_FFFF << V_COMM0) | (0x3F << V_DMA0) | (1 << V_TINT1);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_and_demo_iif_values() {
        // load_iif(0xB0): FUNC1, TYPE1 (level), EIIOF1.
        assert_eq!(func(1) | type_level(1) | eiiof(1), 0xB0);
        // OR 90h: FUNC1 + EIIOF1, edge.
        assert_eq!(func(1) | eiiof(1), 0x90);
        let low1 = 0b1101;
        let iif = iif_from_pins(0xB0, low1, 0);
        assert_eq!(iif & flag(1), flag(1));
        assert_eq!(requests(iif, &[0; 6]) & MANAGED, 1 << 4);
        assert_eq!(iif_from_pins(iif, 0xF, 0) & flag(1), 0, "level flag follows the pin");
        // edge: latched, stays after the pin goes high
        let e = iif_from_pins(0x90, 0xF, 0b0010);
        assert_eq!(iif_from_pins(e, 0xF, 0) & flag(1), flag(1));
        // FUNC without EIIOF: no request even with the flag
        assert_eq!(requests(0x10 | flag(1), &[0; 6]), 0);
    }

    /// The bit-parallel pin update against the rules pin by pin (C4x guide p.184, p.189
    /// and the module doc: level pins' FLAG follows the pin, an edge latches FLAG, a
    /// general-purpose input's FLAG reads the pin, an output's FLAG is kept).
    #[test]
    fn pins_update_iif_as_the_rules_say_pin_by_pin() {
        for iif in (0u32..1 << 16).step_by(7).chain([0xFFFF_FFFF, 0xB0, 0x90]) {
            for pins in 0..16u8 {
                for edges in [0u8, 0b0010, 0b1111, 0b0101, !pins & 0xF] {
                    let mut want = iif;
                    for n in 0..4 {
                        let low = pins >> n & 1 == 0;
                        let (f, t) = (iif & func(n) != 0, iif & type_level(n) != 0);
                        let flag_now = match (f, t) {
                            (true, true) => low,
                            (true, false) => iif & flag(n) != 0 || edges >> n & 1 != 0,
                            (false, false) => !low,
                            (false, true) => iif & flag(n) != 0,
                        };
                        want = if flag_now { want | flag(n) } else { want & !flag(n) };
                    }
                    assert_eq!(iif_from_pins(iif, pins, edges), want, "IIF {iif:#X} pins {pins:#b} edges {edges:#b}");
                }
            }
        }
    }

    /// The bit-parallel gather against the IIF layout read bit by bit (C4x guide's IIF
    /// and vector table: NMI 16 → 0x01, TINT0 24 → 0x02, IIOFn → 0x03 + n when FUNCn,
    /// EIIOFn and FLAGn, DMA INTc 25 + c → 0x25 + c, TINT1 31 → 0x2B; comm levels 0x0D +).
    #[test]
    fn requests_follow_the_iif_layout_bit_by_bit() {
        let mut x = 0x0123_4567_89AB_CDEFu64;
        for i in 0..50_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let iif = if i < 64 { 1u32 << (i % 32) | (0x0D << (4 * (i % 4))) } else { x as u32 };
            let conds: [u8; 6] = std::array::from_fn(|n| if i % 3 == 0 { 0 } else { (x >> (32 + 4 * n)) as u8 & 0xF });
            let bit = |b: u32| iif >> b & 1 != 0;
            let mut want = 0u64;
            let mut set = |v: u8, on: bool| want |= (on as u64) << v;
            set(0x01, bit(16));
            set(0x02, bit(24));
            for n in 0..4 {
                set(0x03 + n as u8, bit(4 * n) && bit(4 * n + 2) && bit(4 * n + 3));
            }
            for c in 0..6 {
                set(0x25 + c as u8, bit(25 + c));
            }
            set(0x2B, bit(31));
            for (n, &c) in conds.iter().enumerate() {
                for k in 0..4 {
                    set(0x0D + (4 * n + k) as u8, c >> k & 1 != 0);
                }
            }
            assert_eq!(requests(iif, &conds), want, "IIF {iif:#010X}, conds {conds:?}");
        }
    }
}
