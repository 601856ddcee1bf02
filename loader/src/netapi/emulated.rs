//! What of a netapi.cfg the emulated lab can honour (issue #20: `Clock_Speed: 40` changed
//! nothing and `Processor_Type: Z80` was accepted). A file is parsed by [`super::cfg`] for
//! any board NetAPI knows; this check is for the one board the emulator builds, before a run
//! starts, and every refusal names `file:line:col` and the values that would work.
//!
//! - `Processor_Type`: the emulator is a TMS320C40. `C40` is the seed's spelling (App. B),
//!   `TI320C40` the scan-chain file's (§4.2.1); `TMS320C40` is TI's part name.
//! - `Clock_Speed`: the board's time base is fixed at CLKIN = 50 MHz (H1 = 25 MHz, 40 ns per
//!   cycle): the seed's MDC40S1 runs "from a 50 MHz clock" (chapter 4, the TIM-40 module),
//!   and the DM's sample instants, the LIA's word rate and every emulated second are counted
//!   against that H1. Another speed would be a different module; it is refused rather than
//!   half-applied (NetAPI itself takes the value only as a description of the hardware).
//! - `Module_Type`: one of LSI's modules ([`super::modules`]), which give the GMCR/LMCR
//!   values the load programs.

use super::cfg::{CfgError, NetConfig};
use super::modules;

/// The only CLKIN the emulated board has, MHz.
pub const CLOCK_SPEED_MHZ: u32 = 50;

/// The `Processor_Type` spellings of a C40.
pub const C40_NAMES: [&str; 3] = ["C40", "TI320C40", "TMS320C40"];

/// Checks the processor a session emulates (the file's first, the seed's CPU_A) and its
/// module against what the emulated board is.
pub fn check(cfg: &NetConfig) -> Result<(), CfgError> {
    let Some(p) = cfg.processors().next() else {
        return Err(CfgError { file: cfg.file.clone(), pos: Default::default(), message: "describes no processor (the host programs open CPU_A)".into() });
    };
    let err = |pos, message: String| CfgError { file: cfg.file.clone(), pos, message };
    let proc = p.processor;
    if !C40_NAMES.iter().any(|n| n.eq_ignore_ascii_case(proc.processor_type.trim())) {
        return Err(err(
            proc.processor_type_pos,
            format!(
                "Processor_Type `{}` of {}: the emulator is a TMS320C40 (write {})",
                proc.processor_type,
                proc.name,
                C40_NAMES.join(", ")
            ),
        ));
    }
    if proc.clock_speed_mhz != CLOCK_SPEED_MHZ {
        return Err(err(
            proc.clock_speed_pos,
            format!(
                "Clock_Speed {} MHz of {}: the emulated board's C40 runs at {CLOCK_SPEED_MHZ} MHz (CLKIN; H1 25 MHz), the seed's MDC40S1; other clock speeds are not emulated",
                proc.clock_speed_mhz, proc.name
            ),
        ));
    }
    if modules::find(&p.module.module_type).is_none() {
        return Err(err(
            p.module.module_type_pos,
            format!("Module_Type `{}` is not one of LSI's modules (known: {})", p.module.module_type, modules::known_names().join(", ")),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::netapi::cfg::parse;
    use crate::netapi::SEED_NETAPI_CFG;

    #[test]
    fn the_seed_file_passes_and_other_hardware_is_refused_at_its_line() {
        check(&NetConfig::seed()).unwrap();
        let line_of = |s: &str, pat: &str| s.lines().position(|l| l.contains(pat)).unwrap() as u32 + 1;
        let z80 = SEED_NETAPI_CFG.replace("Processor_Type: C40", "Processor_Type: Z80");
        let e = check(&parse(&z80, "n.cfg").unwrap()).unwrap_err();
        assert_eq!(e.pos.line, line_of(&z80, "Z80"));
        assert!(e.to_string().contains("Processor_Type `Z80`") && e.to_string().contains("TMS320C40"), "{e}");
        let c40 = SEED_NETAPI_CFG.replace("Clock_Speed: 50", "Clock_Speed: 40");
        let e = check(&parse(&c40, "n.cfg").unwrap()).unwrap_err();
        assert_eq!((e.pos.line, e.pos.col), (line_of(&c40, "Clock_Speed"), 22));
        assert!(e.message.contains("Clock_Speed 40 MHz") && e.message.contains("50 MHz"), "{e}");
        let m = SEED_NETAPI_CFG.replace("Module_Type: MDC40S1", "Module_Type: MDC99");
        assert!(check(&parse(&m, "n.cfg").unwrap()).unwrap_err().message.contains("MDC99"));
        let t = SEED_NETAPI_CFG.replace("Processor_Type: C40", "Processor_Type: tms320c40");
        check(&parse(&t, "n.cfg").unwrap()).unwrap();
    }
}
