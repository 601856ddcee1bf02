//! The pre-resolved forms the decode cache keeps beside a decoded instruction: for the
//! operations that make up straight-line compiled code (the SDOF ISR: LDF, LDI,
//! ADDF/SUBF/MPYF, CMPI, ADDI/SUBI, PUSH/POP[F], STF/STI) the operation is resolved at
//! fill time into one variant, and the destination register masked, so executing one is
//! a single dispatch instead of the instruction-form, operation and operand dispatches
//! of [`Ctx::exec`]; the multiply-add's operand arrangement likewise ([`Mac`]). Every
//! variant runs the very method [`Ctx::exec`] runs for that operation (`exec/general.rs`),
//! so the two paths share their semantics; a differential test (`cpu_fuzz`,
//! `execute_paths`) checks them against each other on every data encoding.
//!
//! None of these forms is flow control, writes PC or changes the sequencing (each
//! completes with `Flow::NEXT`), which is what lets the execute loop run them without
//! its flow-control checks.

use super::{mac_spec, Ctx, Mac};
use crate::bus::Bus;
use crate::cpu::{Recorder, Stop};
use crate::isa::{Instr, Op, Src};

/// A pre-resolved instruction (see the module doc). `d`/`r` are register numbers already
/// masked to 0–31; `src`/`dst` are the decoded operands.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Pre {
    Mac(Mac),
    Ldf { src: Src, d: u8 },
    Ldi { src: Src, d: u8 },
    Addf { src: Src, d: u8 },
    Subf { src: Src, d: u8 },
    Mpyf { src: Src, d: u8 },
    Cmpi { src: Src, d: u8 },
    Addi { src: Src, d: u8 },
    Subi { src: Src, d: u8 },
    Push { r: u8 },
    Pushf { r: u8 },
    Pop { d: u8 },
    Popf { d: u8 },
    Stf { r: u8, dst: Src },
    Sti { r: u8, dst: Src },
}

impl Pre {
    /// The pre-resolved form of `instr`, if it has one.
    pub(crate) fn of(instr: &Instr) -> Option<Pre> {
        use Op::*;
        Some(match *instr {
            Instr::Gen { op, src, dst } => {
                let d = dst & 31;
                match op {
                    LDF | LDFI => Pre::Ldf { src, d },
                    LDI | LDII => Pre::Ldi { src, d },
                    ADDF => Pre::Addf { src, d },
                    SUBF => Pre::Subf { src, d },
                    MPYF => Pre::Mpyf { src, d },
                    CMPI => Pre::Cmpi { src, d },
                    ADDI => Pre::Addi { src, d },
                    SUBI => Pre::Subi { src, d },
                    PUSH => Pre::Push { r: d },
                    PUSHF => Pre::Pushf { r: d },
                    POP => Pre::Pop { d },
                    POPF => Pre::Popf { d },
                    _ => return None,
                }
            }
            Instr::Store { op: STF | STFI, src, dst } => Pre::Stf { r: src & 31, dst },
            Instr::Store { op: STI | STII, src, dst } => Pre::Sti { r: src & 31, dst },
            Instr::ParMpy { op, add_op, ma, mb, aa, ab, d1, d2 } => {
                Pre::Mac(mac_spec(op, add_op, [ma, mb, aa, ab], d1, d2)?)
            }
            _ => return None,
        })
    }

    /// A float multiply-add with every register operand extended (the decoded case):
    /// the form the RPTS fast path repeats ([`Ctx::mac_repeat_f`]).
    #[inline(always)]
    pub(crate) fn float_ext(&self) -> bool {
        matches!(self, Pre::Mac(m) if m.float_ext())
    }
}

impl<B: Bus, R: Recorder> Ctx<'_, B, R> {
    /// Execute a pre-resolved instruction (its flow is always `Flow::NEXT`).
    #[inline(always)]
    pub(crate) fn pre_step(&mut self, pre: &Pre) -> Result<(), Stop> {
        match *pre {
            Pre::Mac(ref m) => self.mac_once(m),
            Pre::Ldf { src, d } => self.ldf(src, d),
            Pre::Ldi { src, d } => self.ldi(src, d),
            Pre::Addf { src, d } => self.addf(src, d),
            Pre::Subf { src, d } => self.subf(src, d),
            Pre::Mpyf { src, d } => self.mpyf(src, d),
            Pre::Cmpi { src, d } => self.cmpi(src, d),
            Pre::Addi { src, d } => self.addi(src, d),
            Pre::Subi { src, d } => self.subi(src, d),
            Pre::Push { r } => self.push_r(r),
            Pre::Pushf { r } => self.pushf_r(r),
            Pre::Pop { d } => self.pop_r(d),
            Pre::Popf { d } => self.popf_r(d),
            Pre::Stf { r, dst } => self.stf(r, dst),
            Pre::Sti { r, dst } => self.sti(r, dst),
        }
    }
}
