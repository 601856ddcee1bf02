//! TI COFF, netapi.cfg and the NetAPI host mirror (issues 4 and 7).
//!
//! - [`coff`]: TI COFF0/1/2 reader and writer for the C3x/C4x (target ID 0x0093).
//! - [`objdump`]: the text dump behind `c40emu objdump`.
//! - [`load`]: putting an executable's sections into target memory.
//! - [`exec`]: running an executable on the chip with the TIM-40's memory (`c40emu exec`).
//! - [`netapi`]: netapi.cfg/board000.cfg, the NetAPI application-library mirror over a
//!   [`netapi::Target`], return codes.
//! - [`host`]: the seed's host programs (PCSDOF.C, PCDDOF.C, PCDDOFF.C) and their outputs
//!   (.dat files, CSV, JSON summary, plots).

pub mod coff;
pub mod exec;
pub mod host;
pub mod input;
pub mod lab_target;
pub mod netapi;
pub mod objdump;

pub use coff::{Coff, ReadError, WriteError};

/// Loading an executable into the emulator's memory.
pub mod load {
    use crate::coff::{Coff, ReadError};

    /// Read `bytes` as TI COFF and hand every word of every loadable section to `poke`
    /// (`poke(word_address, word)`, at the section's load address `s_paddr`); returns the
    /// entry point from the optional header (`None` for a file without one, e.g. an object).
    /// Skipped, as TI's loader does: DSECT, NOLOAD, COPY and BSS sections and sections
    /// without raw data ([`crate::coff::Section::is_loadable`]).
    pub fn load_bytes(bytes: &[u8], poke: impl FnMut(u32, u32)) -> Result<Option<u32>, ReadError> {
        let c = crate::coff::parse(bytes)?;
        Ok(load(&c, poke))
    }

    /// Like [`load_bytes`] for an already parsed file.
    pub fn load(c: &Coff, mut poke: impl FnMut(u32, u32)) -> Option<u32> {
        for seg in c.loadable_sections() {
            for (i, &w) in seg.words.iter().enumerate() {
                poke(seg.load_addr.wrapping_add(i as u32), w);
            }
        }
        c.entry()
    }
}
