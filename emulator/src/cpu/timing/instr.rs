//! What the pipeline needs to know of an instruction ([`Static`], computed once per
//! decode-cache fill): its timing class, the registers it reads and defines for the
//! interlocks, whether it can access memory.

use crate::isa::{Ind, Instr, Op, PSrc, Src};

// ------------------------------------------------------------------ static info

/// Registers of the address-generation interlock, one bit each.
mod rb {
    pub const AR_ALL: u16 = 0x00FF;
    pub const IR0: u16 = 1 << 8;
    pub const IR1: u16 = 1 << 9;
    pub const BK: u16 = 1 << 10;
    pub const DP: u16 = 1 << 11;
    pub const SP: u16 = 1 << 12;
    /// Group 1 of the C3x guide §8.2.2: AR0–AR7, IR0, IR1, BK.
    pub const GROUP1: u16 = AR_ALL | IR0 | IR1 | BK;
}

/// Bit of register number `r` in the interlock masks (0 when it is not one of them).
#[inline]
pub(super) const fn reg_bit(r: u8) -> u16 {
    match r & 31 {
        8..=15 => 1 << ((r & 31) - 8),
        0x10 => rb::DP,
        0x11 => rb::IR0,
        0x12 => rb::IR1,
        0x13 => rb::BK,
        0x14 => rb::SP,
        _ => 0,
    }
}

/// A written register's bit expanded to its group (the C3x guide's group rule).
#[inline]
pub(super) const fn group_of(bits: u16) -> u16 {
    let mut g = 0;
    if bits & rb::GROUP1 != 0 {
        g |= rb::GROUP1;
    }
    g | (bits & (rb::DP | rb::SP))
}

/// Timing class of an instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) enum Kind {
    #[default]
    Normal,
    /// Standard transfer: BR, Bcond, CALL, CALLcond, DBcond, RETScond, RETIcond.
    Std,
    /// RPTB (standard form).
    Rptb,
    /// RPTS.
    Rpts,
    /// TRAPcond.
    Trap,
    /// Any delayed transfer (annulled ones report `Flow::skip`).
    Delayed,
}

/// What the pipeline needs to know of an instruction, computed once per decode-cache
/// fill.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Static {
    /// Registers the D stage reads to form addresses.
    pub use_: u16,
    /// Registers the D stage modifies (indirect updates, SP of stack operations).
    pub modm: u16,
    /// Registers written in E, expanded to their groups.
    pub def: u16,
    /// Address-group registers read as data in E.
    pub rd: u16,
    /// `def` is written at the end of R (LDA), not in E.
    pub early: bool,
    pub kind: Kind,
    /// `def | early << 13 | rd << 16`: the instruction's entry in the interlock history.
    pub hist: u32,
    /// The instruction can access data memory (memory operands, stack, IACK, vector
    /// reads); without, its access record is never opened.
    pub mem: bool,
}

#[inline]
pub(super) fn ind_use(i: Ind) -> (u16, u16) {
    let ar = 1u16 << (i.ar & 7);
    let mode = i.mode & 0x1F;
    let mut u = ar;
    match mode {
        0x08..=0x0F | 0x19 => u |= rb::IR0,
        0x10..=0x17 => u |= rb::IR1,
        _ => {}
    }
    if matches!(mode, 0x06 | 0x07 | 0x0E | 0x0F | 0x16 | 0x17) {
        u |= rb::BK;
    }
    // Modes 0/1 (and 8/9, 0x10/0x11) form ARn ± d without update; 0x18 is *ARn.
    let modifies = !matches!(mode & 7, 0 | 1) && mode != 0x18 || mode == 0x19;
    let modifies = modifies && mode < 0x1A;
    (u, if modifies { ar } else { 0 })
}

#[inline]
pub(super) fn src_use(s: Src) -> (u16, u16, u16) {
    match s {
        Src::Direct(_) => (rb::DP, 0, 0),
        Src::Ind(i) => {
            let (u, m) = ind_use(i);
            (u, m, 0)
        }
        Src::Reg(r) => (0, 0, reg_bit(r)),
        _ => (0, 0, 0),
    }
}

#[inline]
pub(super) fn psrc_use(s: PSrc) -> (u16, u16, u16) {
    match s {
        PSrc::Ind(i) => {
            let (u, m) = ind_use(i);
            (u, m, 0)
        }
        PSrc::Reg(r) => (0, 0, reg_bit(r)),
    }
}

/// Can `i` make a data access? (Conservative: anything with a memory operand, the stack,
/// traps, returns, IACK.)
pub(super) fn mem_capable(i: &Instr) -> bool {
    let m = |s: &Src| matches!(s, Src::Direct(_) | Src::Ind(_));
    match i {
        Instr::Gen { op, src, .. } => {
            m(src) || matches!(op, Op::PUSH | Op::PUSHF | Op::POP | Op::POPF | Op::IACK)
        }
        Instr::Tri { src1, src2, .. } => m(src1) || m(src2),
        Instr::CondLoad { src, .. } => m(src),
        Instr::Store { .. } | Instr::StoreImm { .. } => true,
        Instr::ParStore { .. } | Instr::ParLoad { .. } | Instr::ParStore2 { .. } => true,
        Instr::ParMpy { ma, mb, aa, ab, .. } => [ma, mb, aa, ab].iter().any(|p| matches!(p, PSrc::Ind(_))),
        Instr::Branch { op, .. } => matches!(op, Op::CALL | Op::CALLcond),
        Instr::DecBranch { .. } => false,
        Instr::Trap { .. } | Instr::Return { .. } => true,
        Instr::Ldep { .. } | Instr::Ldpe { .. } => false,
        Instr::Plain { .. } => false,
    }
}

impl Static {
    /// The static timing facts of `i`.
    pub(crate) fn of(i: &Instr) -> Static {
        let mut s = Static::default();
        let add = |(u, m, r): (u16, u16, u16), s: &mut Static| {
            s.use_ |= u;
            s.modm |= m;
            s.rd |= r;
        };
        let mut def = 0u16;
        match *i {
            Instr::Gen { op, src, dst } => {
                add(src_use(src), &mut s);
                match op {
                    Op::PUSH | Op::PUSHF => {
                        s.use_ |= rb::SP;
                        s.modm |= rb::SP;
                        s.rd |= reg_bit(dst);
                    }
                    Op::POP | Op::POPF => {
                        s.use_ |= rb::SP;
                        s.modm |= rb::SP;
                        def |= reg_bit(dst);
                    }
                    Op::NOP | Op::IACK | Op::IDLE | Op::IDLE2 | Op::SWI | Op::RPTS => {
                        if op == Op::RPTS {
                            s.kind = Kind::Rpts;
                        }
                    }
                    Op::CMPI | Op::TSTB | Op::CMPF => s.rd |= reg_bit(dst),
                    Op::LDA => {
                        def |= reg_bit(dst);
                        s.early = true;
                    }
                    Op::LDI | Op::LDII | Op::LDF | Op::LDFI | Op::LDPK | Op::LDHI | Op::SIGI
                    | Op::ABSI | Op::NEGI | Op::NEGB | Op::NOT | Op::FIX | Op::FLOAT => {
                        def |= reg_bit(dst)
                    }
                    _ => {
                        // dst OP src → dst: read and written in E.
                        s.rd |= reg_bit(dst);
                        def |= reg_bit(dst);
                    }
                }
            }
            Instr::Store { src, dst, .. } => {
                add(src_use(dst), &mut s);
                s.rd |= reg_bit(src);
            }
            Instr::StoreImm { dst, .. } => add(src_use(dst), &mut s),
            Instr::Tri { op, src1, src2, dst, .. } => {
                add(src_use(src1), &mut s);
                add(src_use(src2), &mut s);
                if !matches!(op, Op::CMPI3 | Op::CMPF3 | Op::TSTB3) {
                    def |= reg_bit(dst);
                }
            }
            Instr::CondLoad { src, dst, .. } => {
                add(src_use(src), &mut s);
                def |= reg_bit(dst);
            }
            Instr::ParStore { src1, src2, dst1, src3, dst2, .. } => {
                add(src_use(Src::Ind(src2)), &mut s);
                add(src_use(Src::Ind(dst2)), &mut s);
                if let Some(r) = src1 {
                    s.rd |= reg_bit(r);
                }
                s.rd |= reg_bit(src3);
                def |= reg_bit(dst1);
            }
            Instr::ParLoad { src_a, dst_a, src_b, dst_b, .. } => {
                add(src_use(Src::Ind(src_a)), &mut s);
                add(src_use(Src::Ind(src_b)), &mut s);
                def |= reg_bit(dst_a) | reg_bit(dst_b);
            }
            Instr::ParStore2 { src_a, dst_a, src_b, dst_b, .. } => {
                add(src_use(Src::Ind(dst_a)), &mut s);
                add(src_use(Src::Ind(dst_b)), &mut s);
                s.rd |= reg_bit(src_a) | reg_bit(src_b);
            }
            Instr::ParMpy { ma, mb, aa, ab, d1, d2, .. } => {
                for p in [ma, mb, aa, ab] {
                    add(psrc_use(p), &mut s);
                }
                def |= reg_bit(d1) | reg_bit(d2);
            }
            Instr::Branch { op, .. } => {
                s.kind = match op {
                    Op::BR | Op::Bcond | Op::CALL | Op::CALLcond => Kind::Std,
                    Op::RPTB => Kind::Rptb,
                    _ => Kind::Delayed,
                };
                if matches!(op, Op::CALL | Op::CALLcond) {
                    s.use_ |= rb::SP;
                    s.modm |= rb::SP;
                }
            }
            Instr::DecBranch { op, ar, .. } => {
                // The AR decrement is address-unit work in D.
                let b = 1u16 << (ar & 7);
                s.use_ |= b;
                s.modm |= b;
                s.kind = if op == Op::DBcond { Kind::Std } else { Kind::Delayed };
            }
            Instr::Trap { op, .. } => {
                s.kind = if op == Op::TRAPcond { Kind::Trap } else { Kind::Delayed };
                if op == Op::TRAPcond {
                    s.use_ |= rb::SP;
                    s.modm |= rb::SP;
                }
            }
            Instr::Return { op, .. } => {
                s.kind = if op == Op::RETIcondD { Kind::Delayed } else { Kind::Std };
                s.use_ |= rb::SP;
                s.modm |= rb::SP;
            }
            Instr::Ldep { dst, .. } => def |= reg_bit(dst),
            Instr::Ldpe { src, .. } => s.rd |= reg_bit(src),
            Instr::Plain { .. } => {}
        }
        s.def = group_of(def);
        s.hist = s.def as u32 | (s.early as u32) << 13 | (s.rd as u32) << 16;
        s.mem = mem_capable(i);
        s
    }
}

