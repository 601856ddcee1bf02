//! LSI's TIM-40 modules and the memory-interface control values NetAPI programs for each:
//! the `*_LMCR` / `*_GMCR` table of LSI's `c4xapp.h` v1.12 ("320C40 library header file
//! for JTAG interface for mixed libraries", 1993–96; reference `c4x-memory-interface.md`
//! §0 LSI-H, decoded in §2). `Open_Processor_ID(…, NULL)` takes a module's pair from here
//! by netapi.cfg's `Module_Type`.
//!
//! The names a netapi.cfg uses are not documented (LSI's `c4xinit.c` is not public); the
//! seed's file says `MDC40S1`, and the header names its EDRAM module `"MDC40ED"` in a
//! string, so a type is matched, without regard to case, against the header's macro stem
//! (`MDC40S1_32K`, `MDC40S1_32K_PEROM`) and against the stem without its memory size
//! (`MDC40S1`, `MDC40S1_PEROM`) [U: the spellings].
//!
//! `_PEROM` variants are the values for a module started from its PEROM: on the MDC40S1
//! they put the whole local bus on STRB0 with 5 wait states (reference §2.1); the seed's
//! `Module_Type: MDC40S1` is the plain entry.

use super::MemCntrlRegs;

/// One module type of LSI's table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModuleEntry {
    /// The header's macro stem (`MDC40S1_32K` for `MDC40S1_32K_LMCR`).
    pub stem: &'static str,
    /// The stem without the memory size, where it has one (`MDC40S1`).
    pub short: Option<&'static str>,
    pub regs: MemCntrlRegs,
}

const fn m(stem: &'static str, short: Option<&'static str>, gmcr: u32, lmcr: u32) -> ModuleEntry {
    ModuleEntry { stem, short, regs: MemCntrlRegs { gmcr, lmcr } }
}

/// The header's table, in its order.
pub const MODULES: &[ModuleEntry] = &[
    m("MDC40D", None, 0x1EEA_0000, 0x3DEA_2540),
    m("MDC40D_PEROM", None, 0x1EEA_0000, 0x3EEA_2540),
    m("MDC40S1_32K", Some("MDC40S1"), 0x2F77_8010, 0x3DEB_A050),
    m("MDC40S2_128K", Some("MDC40S2"), 0x303B_C010, 0x3DEC_2050),
    m("MDC40S1_32K_PEROM", Some("MDC40S1_PEROM"), 0x2F77_8010, 0x3EEB_8550),
    m("MDC40S2_128K_PEROM", Some("MDC40S2_PEROM"), 0x303B_C010, 0x3EE9_0550),
    m("MDC40T1_32K", Some("MDC40T1"), 0x0F73_8000, 0x1E73_8510),
    m("MDC40T2_128K", Some("MDC40T2"), 0x1084_0000, 0x1E84_0510),
    m("MDC40B1", None, 0x344A_4000, 0x1E4A_4000),
    m("MDC40B2", None, 0x354A_4000, 0x1E4A_4000),
    m("MDC40B3", None, 0x364A_4000, 0x1E4A_4000),
    m("MDC40HB1", None, 0x344A_4000, 0x1E4A_4000),
    m("MDC40HB2", None, 0x354A_4000, 0x1E4A_4000),
    m("MDC40HB3", None, 0x364A_4000, 0x1E4A_4000),
    m("MDC40X_FS2", None, 0x304C_0010, 0x3D74_0000),
    m("MDC40X_CS2", None, 0x304C_0010, 0x3D74_0000),
    m("MDC40ED1", None, 0x3372_0000, 0x3672_1870),
    m("MDC40ED2", None, 0x3372_0000, 0x3672_1870),
    m("MDC40IC1", None, 0x3274_0010, 0x3DF2_2040),
    m("MDC40IC2", None, 0x3274_0010, 0x3DF2_2040),
    m("MDC40IM1", None, 0x3074_0010, 0x3DF2_2040),
    m("MDC40IM2", None, 0x3074_0010, 0x3DF2_2040),
    m("MDC40ILA1", None, 0x3284_0010, 0x3DF3_A040),
    m("MDC40ILA2", None, 0x3381_C000, 0x3DF4_2040),
    m("MDC40ILA3", None, 0x3581_C000, 0x3DF4_2040),
    m("MDC40ILB1", None, 0x3284_0010, 0x3DF3_A040),
    m("MDC40ILB2", None, 0x3381_C000, 0x3DF4_2040),
    m("MDC40ILB3", None, 0x3581_C000, 0x3DF4_2040),
    m("MDC40ILC1", None, 0x3381_C000, 0x3DF4_2040),
    m("MDC40ILC2", None, 0x3581_C000, 0x3DF4_2040),
    m("MDC44S3", None, 0x3474_0010, 0x1D74_1050),
    m("MDC44S4", None, 0x3474_0010, 0x1D74_1050),
    m("MDC44S5", None, 0x3474_8010, 0x1D74_9050),
    m("MDC44S6", None, 0x3474_8010, 0x1D74_9050),
    m("MDC44T3", None, 0x3474_0010, 0x1D74_1050),
    m("MDC44T4", None, 0x3474_8010, 0x1D74_9050),
];

/// The entry for a netapi.cfg `Module_Type` (see the module doc for the spellings).
pub fn find(module_type: &str) -> Option<&'static ModuleEntry> {
    let t = module_type.trim();
    MODULES
        .iter()
        .find(|e| e.stem.eq_ignore_ascii_case(t) || e.short.is_some_and(|s| s.eq_ignore_ascii_case(t)))
}

/// The names [`find`] knows, short form first where there is one (for error messages).
pub fn known_names() -> Vec<&'static str> {
    MODULES.iter().map(|e| e.short.unwrap_or(e.stem)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_module_and_spellings() {
        let s1 = find("MDC40S1").unwrap();
        assert_eq!(s1.regs, MemCntrlRegs { gmcr: 0x2F77_8010, lmcr: 0x3DEB_A050 });
        assert_eq!(find("mdc40s1_32k"), Some(s1));
        assert_eq!(find("MDC40S1_PEROM").unwrap().regs.lmcr, 0x3EEB_8550);
        assert!(find("MDC40S9").is_none());
        // every name is unique
        let mut names: Vec<String> = MODULES
            .iter()
            .flat_map(|e| std::iter::once(e.stem).chain(e.short))
            .map(str::to_ascii_uppercase)
            .collect();
        names.sort();
        let n = names.len();
        names.dedup();
        assert_eq!(names.len(), n);
    }
}
