//! Address generation: the two auxiliary-register arithmetic units (reference
//! `c4x-cpu.md` §5; TMS320C4x User's Guide ch. 6).
//!
//! - Direct: `DP[15:0] : offset16` (C4x: 16-bit DP, 32-bit space; BU-D prints
//!   `arg + (dp << 16)` with a 16-bit DP — the C4x width is UNVERIFIED against the
//!   guide's §6.2 but the 32-bit address space requires it).
//! - Indirect: the 5-bit mod field of [`Ind`] (reference §5.2 table), 32-bit wrapping AR
//!   arithmetic; displacement = the 8-bit field (long form), the implied 1 (short form),
//!   or the C4x type-2 5-bit displacement (mode 0 `*+ARn(d)`), all already in `Ind::disp`.
//! - Circular (mods 0x06/0x07/0x0E/0x0F/0x16/0x17, post-modify): the buffer index is
//!   `ARn & mask` where `mask` = 2^K − 1, K the smallest integer with 2^K > BK; the step
//!   (d, IR0 or IR1) is unsigned; `i = index ± step`, then `i −= BK` if `i ≥ BK`, else
//!   `i += BK` if `i < 0` (C3x guide p.175–176; reference §5.3). BK = 0 leaves ARn as is.
//! - Bit-reversed (mod 0x19, `*ARn++(IR0)B`): after the access ARn ← ARn + IR0 with the
//!   carry propagating from the MSB down (reference §5.4). Computed over all 32 bits:
//!   reverse-carry addition only moves carries towards bit 0, so the buffer-base bits
//!   above the FFT size never change, and the 24- vs 32-bit question (§5.4 UNVERIFIED)
//!   only matters for IR0 ≥ 2^24.

use super::Cpu;
use crate::isa::Ind;
use crate::regs::num;

impl Cpu {
    /// Direct address DP:offset.
    #[inline(always)]
    pub fn direct_address(&self, offset: u16) -> u32 {
        (self.r[num::DP as usize] << 16) | offset as u32
    }

    /// The circular-buffer mask for the current BK (all ones up to BK's MSB).
    #[inline(always)]
    pub fn circular_mask(&self) -> u32 {
        let bk = self.r[num::BK as usize];
        if bk == 0 {
            0
        } else {
            u32::MAX >> bk.leading_zeros()
        }
    }

    /// `ar` moved by ±`step` inside the circular buffer of length BK.
    #[inline(always)]
    fn circular(&self, ar: u32, step: u32, up: bool) -> u32 {
        let bk = self.r[num::BK as usize] as i64;
        let mask = self.circular_mask();
        let index = (ar & mask) as i64;
        let mut i = if up { index + step as i64 } else { index - step as i64 };
        if i >= bk {
            i -= bk;
        } else if i < 0 {
            i += bk;
        }
        (ar & !mask) | (i as u32 & mask)
    }

    /// Evaluate an indirect operand against the current registers: the effective address
    /// and the new value of its AR (equal to the old one when the mode does not update).
    /// Nothing is written, so two operands can be formed from the same register values.
    /// Reserved modes 0x1A–0x1F never reach here from the decoder; they act as `*ARn`.
    #[inline(always)]
    pub fn indirect(&self, ind: Ind) -> (u32, u32) {
        let arn = (num::AR0 + (ind.ar & 7)) as usize;
        let ar = self.r[arn];
        let mode = ind.mode & 0x1F;
        if mode == 0x04 {
            // `*ARn++(d)`: the streaming mode of every DSP loop, first.
            return (ar, ar.wrapping_add(ind.disp as u32));
        }
        if mode >= 0x18 {
            return match mode {
                0x19 => {
                    let ir0 = self.r[num::IR0 as usize];
                    (ar, ar.reverse_bits().wrapping_add(ir0.reverse_bits()).reverse_bits())
                }
                _ => (ar, ar),
            };
        }
        let step = match mode >> 3 {
            0 => ind.disp as u32,
            1 => self.r[num::IR0 as usize],
            _ => self.r[num::IR1 as usize],
        };
        match mode & 7 {
            0 => (ar.wrapping_add(step), ar),
            1 => (ar.wrapping_sub(step), ar),
            2 => {
                let a = ar.wrapping_add(step);
                (a, a)
            }
            3 => {
                let a = ar.wrapping_sub(step);
                (a, a)
            }
            4 => (ar, ar.wrapping_add(step)),
            5 => (ar, ar.wrapping_sub(step)),
            6 => (ar, self.circular(ar, step, true)),
            _ => (ar, self.circular(ar, step, false)),
        }
    }

    /// Evaluate one indirect operand and perform its AR update; returns the address.
    #[inline(always)]
    pub(crate) fn indirect_update(&mut self, ind: Ind) -> u32 {
        let (addr, new) = self.indirect(ind);
        self.r[(num::AR0 + (ind.ar & 7)) as usize] = new;
        addr
    }

    /// Two indirect operands of one instruction (triadic, parallel). Both addresses are
    /// formed from the register values before either update; then the updates are
    /// written: `second`'s, then `first`'s **only if `first`'s mode modifies its AR**.
    /// So when both name the same AR and both modify it, the first operand's update is the
    /// one that remains, and when only one of them modifies it, that update remains.
    ///
    /// TI's rule (TMS320C3x User's Guide SPRU031, §13.4.2 p. 13-24, manual PDF page 482:
    /// "If the src1 and src2 fields both modify the same auxiliary register, both addresses
    /// are correctly generated. However, only the value created by the src1 field is
    /// saved"; §13.4.3 p. 13-26, PDF page 484, the same for src3/src4 of the parallel
    /// multiply/add forms; the C4x shares the encodings). A mode that does not modify its
    /// AR creates no value, so it must not write the old one back over the other
    /// operand's update (issue #17: `LDF *AR0++,R2 || LDF *+AR0,R3` lost its increment).
    /// "First" is the operand the hardware decodes first: src1 (bits 15-8) of a triadic,
    /// src3 (bits 15-8) of MPY∥ADD, the read operand (bits 7-0) of a parallel op∥store
    /// (MAME `*sti`/`*stf` handlers), the bits 15-8 load/store of LDx∥LDx / STx∥STx.
    #[inline(always)]
    pub(crate) fn indirect_pair(&mut self, first: Ind, second: Ind) -> (u32, u32) {
        let (a1, n1) = self.indirect(first);
        let (a2, n2) = self.indirect(second);
        self.r[(num::AR0 + (second.ar & 7)) as usize] = n2;
        if modifies_ar(first.mode) {
            self.r[(num::AR0 + (first.ar & 7)) as usize] = n1;
        }
        (a1, a2)
    }
}

/// Whether indirect mode `mode` updates its auxiliary register ([`Ind::writes_ar`]).
#[inline(always)]
pub(crate) const fn modifies_ar(mode: u8) -> bool {
    crate::isa::mode_writes_ar(mode)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writing_modes_are_those_whose_ar_changes() {
        // Independent of the mask: a mode writes its AR iff evaluating it with a non-zero
        // step moves the AR (every non-writing mode leaves it, every writing mode moves it
        // with disp = IR0 = IR1 = 3 and BK = 0x100, AR = 0x1000).
        let mut cpu = Cpu::new();
        cpu.r[num::IR0 as usize] = 3;
        cpu.r[num::IR1 as usize] = 3;
        cpu.r[num::BK as usize] = 0x100;
        cpu.r[num::AR0 as usize] = 0x1000;
        for mode in 0..0x1Au8 {
            let (_, new) = cpu.indirect(Ind { mode, ar: 0, disp: 3 });
            assert_eq!(new != 0x1000, modifies_ar(mode), "mode {mode:#x}");
        }
        for mode in 0x1A..0x20u8 {
            assert!(!modifies_ar(mode), "reserved mode {mode:#x}");
        }
    }
}
