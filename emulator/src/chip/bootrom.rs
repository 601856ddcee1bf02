//! The on-chip boot-loader ROM at 0x000000–0x000FFF, mapped while the ROMEN pin is high
//! ([`super::System::set_romen`]): the CPU fetches from it out of reset and runs the C40's
//! comm-port boot for real (the words are instructions, executed like any other).
//!
//! [`ROM`] is `bootrom.asm` (next to this file) assembled and linked at 0 with this
//! project's assembler; a test assembles the source again and compares
//! (`isr-kernel/tests/runtime/boot.rs`). The source says what the loader does and where
//! each behaviour comes from (C4x guide §10.3, PDF p.282; the stream format of Helios'
//! `tload.c` and Ariel's boot files). TI's own ROM image is not public; this is not it.
//!
//! Timing: an internal port, one cycle, no wait states, never cached (`Port::Rom`).
//! Words of the 4K-word area past the code read 0 [U]; writes are ignored (it is a ROM;
//! the guide: the loader "cannot load the source program to any location below
//! 0000 1000h").

/// First word past the ROM area (0x000000–0x000FFF).
pub const ROM_END: u32 = 0x1000;

/// Word 0 is the reset vector (the address of the loader's first instruction).
pub const ROM: [u32; 52] = [
    0x0000_0001, 0x0800_0018, 0x02E0_4440, 0x04E0_4440, 0x6A06_002E, 0x1FE8_0010,
    0x1068_0040, 0x0862_0006, 0x0841_C000, 0x02E1_1E00, 0x6A06_0004, 0x0268_0010,
    0x1862_0001, 0x6A06_FFFA, 0x60FF_FFF2, 0x0268_0001, 0x1FE9_0010, 0x0840_C000,
    0x1540_C100, 0x0840_C000, 0x1540_0104, 0x0841_C000, 0x6A05_000B, 0x084A_C000,
    0x0804_000A, 0x080B_0001, 0x186B_0001, 0x0840_C000, 0x1540_2201, 0x6EC0_FFFD,
    0x0841_C000, 0x6A05_0002, 0x084A_C000, 0x60FF_FFF7, 0x0840_C000, 0x7680_0000,
    0x0840_C000, 0x7681_0000, 0x0849_C000, 0x1B40_C100, 0x0860_0000, 0x0861_0000,
    0x0862_0000, 0x0868_0000, 0x0869_0000, 0x086A_0000, 0x086B_0000, 0x6820_0004,
    0x0864_0000, 0x0875_0000, 0x0C80_0000, 0x60FF_FFFF,
];

/// The word at `addr` (`addr < ROM_END`).
#[inline]
pub fn word(addr: u32) -> u32 {
    ROM.get(addr as usize).copied().unwrap_or(0)
}

/// The reset vector: where the CPU starts when it leaves reset with ROMEN high and
/// RESETLOC(1,0) = 00.
pub const fn reset_vector() -> u32 {
    ROM[0]
}
