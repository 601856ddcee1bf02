//! The one ISA table: every C4x instruction's encoding is written here once.
//!
//! The decoder ([`crate::decode`]), the disassembler ([`crate::disasm`]) and the assembler
//! (`isr-kernel`) all read [`TABLE`]. Each [`InsnDef`] row gives a mnemonic, the fixed bits
//! of its word (`opcode` under `mask`) and the [`Class`] that says where its operand fields
//! sit. Field layouts follow the TMS320C4x User's Guide ch. 13 and reference
//! `c4x-cpu.md` §4.
//!
//! [`Instr`] is the typed, pre-decoded form the CPU executes: immediates already extended
//! as the instruction needs them, PC-relative targets already absolute.

use crate::float::F40;

/// Every C4x mnemonic, named as TI names it. Conditional families carry their condition
/// in the decoded instruction (`Bcond` prints as `BZ`, `BNED`, …).
#[allow(non_camel_case_types, clippy::upper_case_acronyms)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Op {
    // 2-operand (general G-field format), opcode = bits 28-23
    ABSF, ABSI, ADDC, ADDF, ADDI, AND, ANDN, ASH, CMPF, CMPI, FIX, FLOAT, IDLE, IDLE2, LDE,
    LDF, LDFI, LDI, LDII, LDM, LSH, MPYF, MPYI, NEGB, NEGF, NEGI, NOP, NORM, NOT, POP, POPF,
    PUSH, PUSHF, OR, RND, ROL, ROLC, ROR, RORC, RPTS, STF, STFI, STI, STIK, STII, SIGI, SUBB,
    SUBC, SUBF, SUBI, SUBRB, SUBRF, SUBRI, TSTB, XOR, IACK, TOIEEE, FRIEEE, RSQRF, RCPF,
    MPYSHI, MPYUHI, LDA, LDPK, LDHI,
    // non-word loads (C4x): byte/half selector is part of the mnemonic
    LB0, LB1, LB2, LB3, LBU0, LBU1, LBU2, LBU3, LWL0, LWL1, LWL2, LWL3, LWR0, LWR1, LWR2,
    LWR3, MB0, MB1, MB2, MB3, LH0, LH1, LHU0, LHU1, MH0, MH1, MH2, MH3,
    // 3-operand
    ADDC3, ADDF3, ADDI3, AND3, ANDN3, ASH3, CMPF3, CMPI3, LSH3, MPYF3, MPYI3, OR3, SUBB3,
    SUBF3, SUBI3, TSTB3, XOR3, MPYSHI3, MPYUHI3,
    // conditional loads
    LDFcond, LDIcond,
    // flow control
    BR, BRD, CALL, LAJ, RPTB, RPTBD, SWI, Bcond, BcondD, BcondAT, BcondAF, DBcond, DBcondD,
    CALLcond, LAJcond, TRAPcond, LATcond, LDEP, LDPE, RETIcond, RETIcondD, RETScond,
}

/// Where the fields of an instruction sit, i.e. how to decode/encode its operands.
/// One variant per encoding layout of the guide's ch. 13 (reference `c4x-cpu.md` §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// `000 oooooo GG ddddd ssss…` (reference §4.2): src by G (00 register, 01 direct,
    /// 10 indirect, 11 immediate), dst in bits 20-16. `imm` says how a 16-bit immediate
    /// extends; `src`/`dst` limit the registers; `modes` the allowed G values. Also the
    /// C4x non-word loads (`1011 …`, same fields, §4.2) and LDPK/LDHI/RPTS/NOP/IACK.
    General { imm: ImmKind, src: RegSet, dst: RegSet, modes: Modes },
    /// Stores `STI/STF/STII/STFI src, mem`: register in 20-16, memory by G=01 (direct) or
    /// G=10 (indirect) (reference §4.2, BU-H A7/B7).
    Store { src: RegSet },
    /// `STIK imm5, mem` (C4x): 5-bit signed immediate in 20-16; G=00 direct, G=11 indirect.
    StoreImm,
    /// Only the register in bits 20-16 (PUSH, POP, PUSHF, POPF, ROL, ROLC, ROR, RORC): the
    /// rest of the word is fixed (ROL/ROR are the G=11 forms with count +1/−1).
    RegOnly { reg: RegSet },
    /// Exact word, no operands (IDLE, IDLE2, SWI, C3x-style SIGI).
    NoOperand,
    /// `001 t ooooo TT ddddd src1(8) src2(8)`: type 1 (`t` = 0) or type 2 (`t` = 1, C4x)
    /// (reference §4.3). `float` limits registers to R0–R11 and forbids the type-2
    /// immediate; `dst` is false for CMPF3/CMPI3/TSTB3 (field must be 0).
    Triadic { float: bool, type2: bool, dst: bool },
    /// LDFcond / LDIcond: condition in 27-23, then the General layout (reference §4.2).
    CondLoad { float: bool },
    /// Parallel `op ∥ st` (binutils P, Q, QC classes; reference §4.4). `src1`: the op has
    /// the register operand in bits 21-19 (triadic ops); `commutative` only matters to
    /// assemblers (operand order may be swapped).
    ParStore { st: Op, src1: bool, commutative: bool },
    /// `LDx ∥ LDx` (LL class).
    ParLoad,
    /// `STx ∥ STx` (LS class).
    ParStore2,
    /// `MPYx3 ∥ ADDx3/SUBx3`, P field in bits 25-24; `add` is the second op.
    ParMpy { add: Op },
    /// 24-bit signed PC-relative displacement in bits 23-0 (BR, BRD, CALL, LAJ, RPTB,
    /// RPTBD; C4x: relative, reference §4.5). `delayed`: PC base +3 instead of +1.
    Rel24 { delayed: bool },
    /// Condition in 20-16; bit 25 = 1: 16-bit PC-relative, 0: register in 4-0
    /// (Bcond family, CALLcond, LAJcond).
    CondBranch { delayed: bool },
    /// DBcond ARn: AR in 24-22, condition in 20-16, reg/disp as CondBranch.
    DecBranch { delayed: bool },
    /// TRAPcond / LATcond: condition 20-16, 9-bit vector in 8-0.
    Trap,
    /// RETIcond / RETIcondD / RETScond: condition in 20-16.
    Return,
    /// LDEP expansion → primary: ex in 4-0, dst in 20-16.
    Ldep,
    /// LDPE primary → expansion: src in 4-0, ex in 20-16.
    Ldpe,
    /// RPTB/RPTBD register form: register in 4-0.
    RptbReg,
}

/// How a 16-bit immediate (the G=11 field) is read (reference §5.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImmKind {
    /// sign-extended integer
    Signed,
    /// zero-extended integer (logical ops, LBU/LHU, RPTS, LDPK)
    Unsigned,
    /// short float (16-bit C4x float) converted to extended (§3.5)
    Float,
    /// LDHI: the 16 bits go to bits 31-16, low half 0 ([`Src::Imm`] holds the shifted value)
    High,
}

/// Which registers a field accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RegSet {
    /// all 32 primary registers
    Any,
    /// R0–R11 (register numbers 0–7 and 28–31)
    Ext,
    /// AR0–AR7, DP, IR0, IR1, BK, SP (LDA destination, numbers 8–20)
    Addr,
    /// the field must hold exactly this register (RPTS writes RC, LDPK writes DP);
    /// it is not written in assembler text
    Fixed(u8),
    /// the field is not used and must be 0 (NOP, IACK)
    None,
}

impl RegSet {
    /// Whether register number `r` may sit in a field of this set.
    pub const fn allows(self, r: u8) -> bool {
        match self {
            RegSet::Any => r < 32,
            RegSet::Ext => crate::regs::is_ext(r),
            RegSet::Addr => r >= 8 && r <= 20,
            RegSet::Fixed(f) => r == f,
            RegSet::None => r == 0,
        }
    }
}

/// Which G values (addressing modes) the instruction allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Modes {
    pub reg: bool,
    pub direct: bool,
    pub indirect: bool,
    pub imm: bool,
}

impl Modes {
    pub const ALL: Modes = Modes { reg: true, direct: true, indirect: true, imm: true };
    pub const MEM: Modes = Modes { reg: false, direct: true, indirect: true, imm: false };
    /// NOP: register or indirect (binutils A2 class).
    pub const REG_IND: Modes = Modes { reg: true, direct: false, indirect: true, imm: false };
    /// LDPK/LDHI: immediate only.
    pub const IMM: Modes = Modes { reg: false, direct: false, indirect: false, imm: true };

    /// Whether G value `g` (0..=3) is allowed.
    pub const fn allows(self, g: u32) -> bool {
        match g {
            0 => self.reg,
            1 => self.direct,
            2 => self.indirect,
            3 => self.imm,
            _ => false,
        }
    }
}

/// One row of the ISA table.
#[derive(Clone, Copy, Debug)]
pub struct InsnDef {
    pub op: Op,
    /// TI mnemonic as the assembler accepts it (`"ADDF3"`; conditional families give
    /// the prefix, e.g. `"B"` for Bcond, `"LDI"` for LDIcond, with [`InsnDef::suffix`]).
    pub mnemonic: &'static str,
    /// Text after the condition for conditional families (`"D"`, `"AT"`, `"AF"`, or "").
    pub suffix: &'static str,
    /// The fixed bits of the word.
    pub opcode: u32,
    /// Which bits `opcode` fixes.
    pub mask: u32,
    pub class: Class,
    /// Present on the C4x only (not on the C3x).
    pub c4x_only: bool,
}

impl InsnDef {
    /// True for the conditional families (mnemonic + condition + suffix).
    pub const fn is_conditional(&self) -> bool {
        matches!(
            self.class,
            Class::CondLoad { .. }
                | Class::CondBranch { .. }
                | Class::DecBranch { .. }
                | Class::Trap
                | Class::Return
        )
    }
}

/// A condition code 0x00–0x14 (guide §13.3, reference §6); 0x0B and > 0x14 are illegal
/// and never appear in a decoded instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Cond(pub u8);

/// Preferred condition names, indexed by code (reference §6; "" = reserved).
const COND_NAMES: [&str; 21] = [
    "U", "LO", "LS", "HI", "HS", "EQ", "NE", "LT", "LE", "GT", "GE", "", "NV", "V", "NUF",
    "UF", "NLV", "LV", "NLUF", "LUF", "ZUF",
];

/// Every name the assembler accepts for a condition, with its code: the preferred names
/// and TI's aliases C=LO, NC=HS, Z=EQ, NZ=NE, N=L=LT, P=GT, NN=GE (reference §6).
pub const COND_ALIASES: [(&str, u8); 28] = [
    ("U", 0x00), ("LO", 0x01), ("C", 0x01), ("LS", 0x02), ("HI", 0x03), ("HS", 0x04),
    ("NC", 0x04), ("EQ", 0x05), ("Z", 0x05), ("NE", 0x06), ("NZ", 0x06), ("LT", 0x07),
    ("N", 0x07), ("L", 0x07), ("LE", 0x08), ("GT", 0x09), ("P", 0x09), ("GE", 0x0A),
    ("NN", 0x0A), ("NV", 0x0C), ("V", 0x0D), ("NUF", 0x0E), ("UF", 0x0F), ("NLV", 0x10),
    ("LV", 0x11), ("NLUF", 0x12), ("LUF", 0x13), ("ZUF", 0x14),
];

impl Cond {
    /// Unconditional.
    pub const U: Cond = Cond(0x00);

    /// True for the 20 defined codes (0x0B and 0x15–0x1F are reserved).
    pub const fn is_valid(self) -> bool {
        self.0 <= 0x14 && self.0 != 0x0B
    }

    /// The condition with this 5-bit code, or `None` for a reserved code.
    pub const fn new(code: u8) -> Option<Cond> {
        let c = Cond(code);
        if c.is_valid() {
            Some(c)
        } else {
            None
        }
    }

    /// TI's preferred name (`"EQ"`, not the alias `"Z"`); `"?"` for a reserved code.
    pub fn name(self) -> &'static str {
        match COND_NAMES.get(self.0 as usize) {
            Some(n) if !n.is_empty() => n,
            _ => "?",
        }
    }

    /// Parse a condition name or alias, case-insensitive (`"z"` → EQ).
    pub fn from_name(s: &str) -> Option<Cond> {
        COND_ALIASES
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(s))
            .map(|&(_, c)| Cond(c))
    }
}

/// Indirect addressing: `mode` is the 5-bit mod field 0x00–0x19 (reference §5.2).
/// `disp` is the 8-bit displacement of the long form (modes 0–7), the implied 1 of the
/// short form (modes 0–7), or the 5-bit displacement of type-2 triadic `*+ARn(d)` (then
/// `mode` = 0). For modes 0x08–0x19 `disp` is always 0 in a decoded instruction (the
/// long form's bits 7-0 are not used by those modes and are not kept).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Ind {
    pub mode: u8,
    /// 0..=7
    pub ar: u8,
    pub disp: u8,
}

impl Ind {
    /// `*ARn` (mode 0x18).
    pub const fn plain(ar: u8) -> Ind {
        Ind { mode: 0x18, ar, disp: 0 }
    }

    /// Whether this operand writes its AR back (pre-/post-modify, circular, bit-reversed).
    pub const fn writes_ar(self) -> bool {
        mode_writes_ar(self.mode)
    }
}

/// Modes that write their AR back: pre-/post-modify (`*++ARn`, `*--ARn`, `*ARn++`,
/// `*ARn--`, circular) with d, IR0 or IR1, and bit-reversed `*ARn++(IR0)B` (mods 2–7,
/// 0x0A–0x0F, 0x12–0x17, 0x19). Not: `*+ARn(…)`, `*-ARn(…)` (0, 1, 8, 9, 0x10, 0x11),
/// `*ARn` (0x18) and the reserved 0x1A–0x1F (reference `c4x-cpu.md` §5.2 table).
const AR_WRITING_MODES: u32 = 0x02FC_FCFC;

/// Whether indirect mode `mode` (5 bits) updates its auxiliary register.
#[inline(always)]
pub const fn mode_writes_ar(mode: u8) -> bool {
    (AR_WRITING_MODES >> (mode & 0x1F)) & 1 != 0
}

/// A pre-decoded source operand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Src {
    /// register number 0..=31
    Reg(u8),
    /// direct: DP:offset
    Direct(u16),
    Ind(Ind),
    /// integer immediate, already extended to 32 bits as the instruction requires
    Imm(u32),
    /// float immediate, already converted from the short format
    FImm(F40),
}

/// A branch target: a register's value or an absolute address (PC-relative fields are
/// resolved at decode time from the instruction's own address).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    Reg(u8),
    Abs(u32),
}

/// The typed, pre-decoded instruction the CPU executes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Instr {
    /// General 2-operand and one-operand forms: `OP src, dst`. Also PUSH/POP/PUSHF/POPF/
    /// ROL/ROLC/ROR/RORC (src unused: `Src::Reg(dst)`), NOP/IACK (dst unused, 0; `NOP`
    /// without operand is `src = Src::Reg(0)`), RPTS (dst = RC), LDPK (dst = DP), LDHI
    /// (imm already shifted into bits 31-16). Exact-word instructions decode as
    /// [`Instr::Plain`].
    Gen { op: Op, src: Src, dst: u8 },
    /// `STI/STF/STII/STFI src, dst` with `dst` = `Src::Direct` or `Src::Ind`.
    Store { op: Op, src: u8, dst: Src },
    /// `STIK imm, dst`: immediate already sign-extended.
    StoreImm { imm: u32, dst: Src },
    /// `OP3 src2, src1, dst` computing `dst = src1 OP src2` (dst is 0 and ignored by
    /// CMPF3/CMPI3/TSTB3). `type2`: the word uses the C4x type-2 encoding (bit 28 set:
    /// 8-bit immediate / `*+ARn(disp5)`); only the encoder needs it, because
    /// `*+ARn(1)` has both a type-1 and a type-2 encoding. Build with [`Instr::tri`] to
    /// get the form TI's assembler picks.
    Tri { op: Op, src1: Src, src2: Src, dst: u8, type2: bool },
    /// LDIcond / LDFcond: source read (and AR updated) whatever the condition.
    CondLoad { op: Op, cond: Cond, src: Src, dst: u8 },
    /// `OP src2, dst1 ∥ STx src3, dst2` (unary ops, `src1 = None`) or
    /// `OP3 src1, src2, dst1 ∥ STx src3, dst2` (triadic ops; src1 = register in bits
    /// 21-19, src2 = indirect in bits 7-0). Operation (MAME `*3sti`/`*3stf`, TI's text
    /// order): dst1 = src2 OP src1, i.e. SUBF3/SUBI3 compute `src2 − src1` (memory minus
    /// register) and ASH3/LSH3 shift src2 by the count in src1; the other triadic ops
    /// are commutative.
    ParStore { op: Op, src1: Option<u8>, src2: Ind, dst1: u8, st_op: Op, src3: u8, dst2: Ind },
    /// `LDx srcA, dstA ∥ LDx srcB, dstB` (op = LDF or LDI); A = bits 7-0 → 24-22,
    /// B = bits 15-8 → 21-19.
    ParLoad { op: Op, src_a: Ind, dst_a: u8, src_b: Ind, dst_b: u8 },
    /// `STx srcA, dstA ∥ STx srcB, dstB` (op = STF or STI); A = bits 24-22 → 7-0,
    /// B = bits 18-16 → 15-8.
    ParStore2 { op: Op, src_a: u8, dst_a: Ind, src_b: u8, dst_b: Ind },
    /// `MPYx3 ma, mb, d1 ∥ ADDx3/SUBx3 aa, ab, d2` in assembler text order: product
    /// `ma × mb` → d1 (R0/R1); `ab + aa`, or for SUBx3 `ab − aa` (the usual triadic
    /// order: `SUBF3 a, b, d` is b − a) → d2 (R2/R3). `op` is the MPY op, `add_op` the
    /// second. The P field (bits 25-24) is implied by which operands are registers.
    ParMpy { op: Op, add_op: Op, ma: PSrc, mb: PSrc, aa: PSrc, ab: PSrc, d1: u8, d2: u8 },
    /// BR, BRD, CALL, LAJ, RPTB(D) (cond = U), Bcond(D/AT/AF), CALLcond, LAJcond.
    /// RPTB/RPTBD with `Target::Reg` is the C4x register form.
    Branch { op: Op, cond: Cond, target: Target },
    /// DBcond(D) ARn, target (`ar` 0..=7).
    DecBranch { op: Op, cond: Cond, ar: u8, target: Target },
    /// TRAPcond / LATcond N (N 0..=511).
    Trap { op: Op, cond: Cond, n: u16 },
    /// RETIcond, RETIcondD, RETScond.
    Return { op: Op, cond: Cond },
    /// LDEP ex, dst (`ex` 0 = IVTP, 1 = TVTP).
    Ldep { ex: u8, dst: u8 },
    /// LDPE src, ex.
    Ldpe { src: u8, ex: u8 },
    /// No operands: IDLE, IDLE2, SWI, SIGI (C3x form `16000000`).
    Plain { op: Op },
}

impl Instr {
    /// The operation (for Branch/CondLoad families the family, e.g. `Op::Bcond`).
    pub fn op(&self) -> Op {
        match *self {
            Instr::Gen { op, .. }
            | Instr::Store { op, .. }
            | Instr::Tri { op, .. }
            | Instr::CondLoad { op, .. }
            | Instr::ParStore { op, .. }
            | Instr::ParLoad { op, .. }
            | Instr::ParStore2 { op, .. }
            | Instr::ParMpy { op, .. }
            | Instr::Branch { op, .. }
            | Instr::DecBranch { op, .. }
            | Instr::Trap { op, .. }
            | Instr::Return { op, .. }
            | Instr::Plain { op } => op,
            Instr::StoreImm { .. } => Op::STIK,
            Instr::Ldep { .. } => Op::LDEP,
            Instr::Ldpe { .. } => Op::LDPE,
        }
    }

    /// A triadic instruction in the encoding TI's assembler chooses: type 1 whenever
    /// the operands allow it (registers, short-form indirects), else type 2.
    pub fn tri(op: Op, src1: Src, src2: Src, dst: u8) -> Instr {
        let t1 = |s: &Src| match s {
            Src::Reg(_) => true,
            Src::Ind(i) => (i.mode < 8 && i.disp == 1) || (i.mode >= 8 && i.disp == 0),
            _ => false,
        };
        let type2 = !(t1(&src1) && t1(&src2));
        Instr::Tri { op, src1, src2, dst, type2 }
    }
}

/// Source of a parallel multiply/add: register (R0–R7) or short-form indirect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PSrc {
    Reg(u8),
    Ind(Ind),
}

/// Why a word is not a C40 instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IllegalReason {
    /// No table row matches the opcode bits.
    UnknownOpcode,
    /// Indirect mod field 0x1A–0x1F.
    ReservedIndirectMode,
    /// A register field names a register the instruction cannot use.
    BadRegister,
    /// Condition field 0x0B or > 0x14.
    ReservedCondition,
    /// A field that must be zero (or fixed) is not.
    ReservedBits,
    /// The G/T mode is not allowed for this instruction.
    BadAddressingMode,
}

impl std::fmt::Display for IllegalReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            IllegalReason::UnknownOpcode => "no instruction has this opcode",
            IllegalReason::ReservedIndirectMode => "reserved indirect addressing mode",
            IllegalReason::BadRegister => "register not allowed in this field",
            IllegalReason::ReservedCondition => "reserved condition code",
            IllegalReason::ReservedBits => "reserved bits are not zero",
            IllegalReason::BadAddressingMode => "addressing mode not allowed",
        })
    }
}

impl std::error::Error for IllegalReason {}

// ---------------------------------------------------------------------------------------
// The table. Row helpers keep each row on one line; the field positions they encode are
// the ones of reference §4 (checked against the binutils golden encodings in tests).

use self::ImmKind::{Float as F, High as H, Signed as S, Unsigned as U};
use self::RegSet::{Addr as RA, Any as RN, Ext as RX};

const NONE: RegSet = RegSet::None;
const DP: RegSet = RegSet::Fixed(crate::regs::num::DP);
const RC: RegSet = RegSet::Fixed(crate::regs::num::RC);

/// General format row: `code` = bits 31-23 (reference §4.2 table).
#[allow(clippy::too_many_arguments)]
const fn g(op: Op, m: &'static str, code: u32, imm: ImmKind, src: RegSet, dst: RegSet, modes: Modes, c4x: bool) -> InsnDef {
    InsnDef { op, mnemonic: m, suffix: "", opcode: code << 23, mask: 0xFF80_0000, class: Class::General { imm, src, dst, modes }, c4x_only: c4x }
}

/// Row with an explicit class, opcode and mask.
const fn r(op: Op, m: &'static str, suffix: &'static str, opcode: u32, mask: u32, class: Class, c4x: bool) -> InsnDef {
    InsnDef { op, mnemonic: m, suffix, opcode, mask, class, c4x_only: c4x }
}

/// Triadic row: `code` = bits 27-23; both encodings get their own row.
const fn t(op: Op, m: &'static str, code: u32, float: bool, type2: bool, dst: bool, c4x: bool) -> InsnDef {
    let base = if type2 { 0x3000_0000 } else { 0x2000_0000 };
    InsnDef { op, mnemonic: m, suffix: "", opcode: base | code << 23, mask: 0xFF80_0000, class: Class::Triadic { float, type2, dst }, c4x_only: c4x || type2 }
}

/// Parallel-with-store row: `code` = bits 29-25 (reference §4.4).
const fn p(op: Op, m: &'static str, code: u32, st: Op, src1: bool, commutative: bool, c4x: bool) -> InsnDef {
    InsnDef { op, mnemonic: m, suffix: "", opcode: 0xC000_0000 | code << 25, mask: 0xFE00_0000, class: Class::ParStore { st, src1, commutative }, c4x_only: c4x }
}

const fn ro(op: Op, m: &'static str, word: u32, reg: RegSet) -> InsnDef {
    InsnDef { op, mnemonic: m, suffix: "", opcode: word, mask: 0xFFE0_FFFF, class: Class::RegOnly { reg }, c4x_only: false }
}

const ALL: Modes = Modes::ALL;
const MEM: Modes = Modes::MEM;

/// The ISA table: one row per encoding form. Decoder, encoder, disassembler and
/// assembler all read it. Order matters only where two rows share opcode bits: the
/// decoder takes the first row whose mask matches and whose fields are legal.
pub static TABLE: &[InsnDef] = &[
    // --- General 2-operand format, opcode bits 31-23 (reference §4.2) -----------------
    g(Op::ABSF, "ABSF", 0x00, F, RX, RX, ALL, false),
    g(Op::ABSI, "ABSI", 0x01, S, RN, RN, ALL, false),
    g(Op::ADDC, "ADDC", 0x02, S, RN, RN, ALL, false),
    g(Op::ADDF, "ADDF", 0x03, F, RX, RX, ALL, false),
    g(Op::ADDI, "ADDI", 0x04, S, RN, RN, ALL, false),
    g(Op::AND, "AND", 0x05, U, RN, RN, ALL, false),
    g(Op::ANDN, "ANDN", 0x06, U, RN, RN, ALL, false),
    g(Op::ASH, "ASH", 0x07, S, RN, RN, ALL, false),
    g(Op::CMPF, "CMPF", 0x08, F, RX, RX, ALL, false),
    g(Op::CMPI, "CMPI", 0x09, S, RN, RN, ALL, false),
    // FIX: float source, integer result in any register.
    g(Op::FIX, "FIX", 0x0A, F, RX, RN, ALL, false),
    // FLOAT: integer source (any register), result R0-R11.
    g(Op::FLOAT, "FLOAT", 0x0B, S, RN, RX, ALL, false),
    // IDLE is the exact word 06000000; IDLE2 (06000001) exists on C40 silicon rev >= 5.0
    // and the C44 (binutils OP_IDLE2). Decoded: code that uses it was written for a
    // chip that has it. gas -m40 rejects it without -mrev=5.
    r(Op::IDLE, "IDLE", "", 0x0600_0000, 0xFFFF_FFFF, Class::NoOperand, false),
    r(Op::IDLE2, "IDLE2", "", 0x0600_0001, 0xFFFF_FFFF, Class::NoOperand, true),
    g(Op::LDE, "LDE", 0x0D, F, RX, RX, ALL, false),
    g(Op::LDF, "LDF", 0x0E, F, RX, RX, ALL, false),
    g(Op::LDFI, "LDFI", 0x0F, F, RX, RX, MEM, false),
    g(Op::LDI, "LDI", 0x10, S, RN, RN, ALL, false),
    g(Op::LDII, "LDII", 0x11, S, RN, RN, MEM, false),
    g(Op::LDM, "LDM", 0x12, F, RX, RX, ALL, false),
    g(Op::LSH, "LSH", 0x13, S, RN, RN, ALL, false),
    g(Op::MPYF, "MPYF", 0x14, F, RX, RX, ALL, false),
    g(Op::MPYI, "MPYI", 0x15, S, RN, RN, ALL, false),
    g(Op::NEGB, "NEGB", 0x16, S, RN, RN, ALL, false),
    g(Op::NEGF, "NEGF", 0x17, F, RX, RX, ALL, false),
    g(Op::NEGI, "NEGI", 0x18, S, RN, RN, ALL, false),
    // NOP src: register or indirect (the indirect form updates the AR); dst field 0.
    g(Op::NOP, "NOP", 0x19, S, RN, NONE, Modes::REG_IND, false),
    g(Op::NORM, "NORM", 0x1A, F, RX, RX, ALL, false),
    g(Op::NOT, "NOT", 0x1B, U, RN, RN, ALL, false),
    ro(Op::POP, "POP", 0x0E20_0000, RN),
    ro(Op::POPF, "POPF", 0x0EA0_0000, RX),
    ro(Op::PUSH, "PUSH", 0x0F20_0000, RN),
    ro(Op::PUSHF, "PUSHF", 0x0FA0_0000, RX),
    g(Op::OR, "OR", 0x20, U, RN, RN, ALL, false),
    // 0x21 is LOPOWER/MAXSPEED on some C31/C32 parts only: not a C40 instruction.
    g(Op::RND, "RND", 0x22, F, RX, RX, ALL, false),
    ro(Op::ROL, "ROL", 0x11E0_0001, RN),
    ro(Op::ROLC, "ROLC", 0x1260_0001, RN),
    ro(Op::ROR, "ROR", 0x12E0_FFFF, RN),
    ro(Op::RORC, "RORC", 0x1360_FFFF, RN),
    // RPTS src: dst field fixed to RC (0x1B), immediate zero-extended.
    g(Op::RPTS, "RPTS", 0x27, U, RN, RC, ALL, false),
    r(Op::STF, "STF", "", 0x28 << 23, 0xFF80_0000, Class::Store { src: RX }, false),
    r(Op::STFI, "STFI", "", 0x29 << 23, 0xFF80_0000, Class::Store { src: RX }, false),
    r(Op::STI, "STI", "", 0x2A << 23, 0xFF80_0000, Class::Store { src: RN }, false),
    // STIK reuses STI's G=00 (direct) and G=11 (indirect) (reference §4.2).
    r(Op::STIK, "STIK", "", 0x2A << 23, 0xFF80_0000, Class::StoreImm, true),
    r(Op::STII, "STII", "", 0x2B << 23, 0xFF80_0000, Class::Store { src: RN }, false),
    // SIGI: C3x form without operands (16000000, still accepted by gas -m40) and the
    // C4x form `SIGI src, dst` with direct/indirect src.
    r(Op::SIGI, "SIGI", "", 0x1600_0000, 0xFFFF_FFFF, Class::NoOperand, false),
    g(Op::SIGI, "SIGI", 0x2C, S, RN, RN, MEM, true),
    g(Op::SUBB, "SUBB", 0x2D, S, RN, RN, ALL, false),
    g(Op::SUBC, "SUBC", 0x2E, S, RN, RN, ALL, false),
    g(Op::SUBF, "SUBF", 0x2F, F, RX, RX, ALL, false),
    g(Op::SUBI, "SUBI", 0x30, S, RN, RN, ALL, false),
    g(Op::SUBRB, "SUBRB", 0x31, S, RN, RN, ALL, false),
    g(Op::SUBRF, "SUBRF", 0x32, F, RX, RX, ALL, false),
    g(Op::SUBRI, "SUBRI", 0x33, S, RN, RN, ALL, false),
    g(Op::TSTB, "TSTB", 0x34, U, RN, RN, ALL, false),
    g(Op::XOR, "XOR", 0x35, U, RN, RN, ALL, false),
    g(Op::IACK, "IACK", 0x36, S, RN, NONE, MEM, false),
    g(Op::TOIEEE, "TOIEEE", 0x37, F, RX, RX, ALL, true),
    g(Op::FRIEEE, "FRIEEE", 0x38, F, RX, RX, MEM, true),
    g(Op::RSQRF, "RSQRF", 0x39, F, RX, RX, ALL, true),
    // RCPF: binutils (class BA) and the golden data accept any register as source.
    g(Op::RCPF, "RCPF", 0x3A, F, RN, RX, ALL, true),
    g(Op::MPYSHI, "MPYSHI", 0x3B, S, RN, RN, ALL, true),
    // MPYUHI: binutils reads the immediate signed; the guide was not reachable.
    g(Op::MPYUHI, "MPYUHI", 0x3C, S, RN, RN, ALL, true),
    g(Op::LDA, "LDA", 0x3D, S, RN, RA, ALL, true),
    g(Op::LDPK, "LDPK", 0x3E, U, RN, DP, Modes::IMM, true),
    g(Op::LDHI, "LDHI", 0x3F, H, RN, RN, Modes::IMM, true),
    // --- C4x non-word loads `1011 …`, selector in bits 24-23 (reference §4.2) ----------
    g(Op::LB0, "LB0", 0x160, S, RN, RN, ALL, true),
    g(Op::LB1, "LB1", 0x161, S, RN, RN, ALL, true),
    g(Op::LB2, "LB2", 0x162, S, RN, RN, ALL, true),
    g(Op::LB3, "LB3", 0x163, S, RN, RN, ALL, true),
    g(Op::LBU0, "LBU0", 0x164, U, RN, RN, ALL, true),
    g(Op::LBU1, "LBU1", 0x165, U, RN, RN, ALL, true),
    g(Op::LBU2, "LBU2", 0x166, U, RN, RN, ALL, true),
    g(Op::LBU3, "LBU3", 0x167, U, RN, RN, ALL, true),
    g(Op::LWL0, "LWL0", 0x168, S, RN, RN, ALL, true),
    g(Op::LWL1, "LWL1", 0x169, S, RN, RN, ALL, true),
    g(Op::LWL2, "LWL2", 0x16A, S, RN, RN, ALL, true),
    g(Op::LWL3, "LWL3", 0x16B, S, RN, RN, ALL, true),
    g(Op::LWR0, "LWR0", 0x16C, S, RN, RN, ALL, true),
    g(Op::LWR1, "LWR1", 0x16D, S, RN, RN, ALL, true),
    g(Op::LWR2, "LWR2", 0x16E, S, RN, RN, ALL, true),
    g(Op::LWR3, "LWR3", 0x16F, S, RN, RN, ALL, true),
    g(Op::MB0, "MB0", 0x170, S, RN, RN, ALL, true),
    g(Op::MB1, "MB1", 0x171, S, RN, RN, ALL, true),
    g(Op::MB2, "MB2", 0x172, S, RN, RN, ALL, true),
    g(Op::MB3, "MB3", 0x173, S, RN, RN, ALL, true),
    g(Op::LH0, "LH0", 0x174, S, RN, RN, ALL, true),
    g(Op::LH1, "LH1", 0x175, S, RN, RN, ALL, true),
    g(Op::LHU0, "LHU0", 0x176, U, RN, RN, ALL, true),
    g(Op::LHU1, "LHU1", 0x177, U, RN, RN, ALL, true),
    // MH2/MH3: binutils and the golden data have them; Helios decodes one selector bit.
    g(Op::MH0, "MH0", 0x178, S, RN, RN, ALL, true),
    g(Op::MH1, "MH1", 0x179, S, RN, RN, ALL, true),
    g(Op::MH2, "MH2", 0x17A, S, RN, RN, ALL, true),
    g(Op::MH3, "MH3", 0x17B, S, RN, RN, ALL, true),
    // --- 3-operand, type 1 (`0010`) and type 2 (`0011`, C4x), op bits 27-23 (§4.3) -------
    t(Op::ADDC3, "ADDC3", 0x00, false, false, true, false),
    t(Op::ADDC3, "ADDC3", 0x00, false, true, true, false),
    t(Op::ADDF3, "ADDF3", 0x01, true, false, true, false),
    t(Op::ADDF3, "ADDF3", 0x01, true, true, true, false),
    t(Op::ADDI3, "ADDI3", 0x02, false, false, true, false),
    t(Op::ADDI3, "ADDI3", 0x02, false, true, true, false),
    t(Op::AND3, "AND3", 0x03, false, false, true, false),
    t(Op::AND3, "AND3", 0x03, false, true, true, false),
    t(Op::ANDN3, "ANDN3", 0x04, false, false, true, false),
    t(Op::ANDN3, "ANDN3", 0x04, false, true, true, false),
    t(Op::ASH3, "ASH3", 0x05, false, false, true, false),
    t(Op::ASH3, "ASH3", 0x05, false, true, true, false),
    t(Op::CMPF3, "CMPF3", 0x06, true, false, false, false),
    t(Op::CMPF3, "CMPF3", 0x06, true, true, false, false),
    t(Op::CMPI3, "CMPI3", 0x07, false, false, false, false),
    t(Op::CMPI3, "CMPI3", 0x07, false, true, false, false),
    t(Op::LSH3, "LSH3", 0x08, false, false, true, false),
    t(Op::LSH3, "LSH3", 0x08, false, true, true, false),
    t(Op::MPYF3, "MPYF3", 0x09, true, false, true, false),
    t(Op::MPYF3, "MPYF3", 0x09, true, true, true, false),
    t(Op::MPYI3, "MPYI3", 0x0A, false, false, true, false),
    t(Op::MPYI3, "MPYI3", 0x0A, false, true, true, false),
    t(Op::OR3, "OR3", 0x0B, false, false, true, false),
    t(Op::OR3, "OR3", 0x0B, false, true, true, false),
    t(Op::SUBB3, "SUBB3", 0x0C, false, false, true, false),
    t(Op::SUBB3, "SUBB3", 0x0C, false, true, true, false),
    t(Op::SUBF3, "SUBF3", 0x0D, true, false, true, false),
    t(Op::SUBF3, "SUBF3", 0x0D, true, true, true, false),
    t(Op::SUBI3, "SUBI3", 0x0E, false, false, true, false),
    t(Op::SUBI3, "SUBI3", 0x0E, false, true, true, false),
    t(Op::TSTB3, "TSTB3", 0x0F, false, false, false, false),
    t(Op::TSTB3, "TSTB3", 0x0F, false, true, false, false),
    t(Op::XOR3, "XOR3", 0x10, false, false, true, false),
    t(Op::XOR3, "XOR3", 0x10, false, true, true, false),
    t(Op::MPYSHI3, "MPYSHI3", 0x11, false, false, true, true),
    t(Op::MPYSHI3, "MPYSHI3", 0x11, false, true, true, true),
    t(Op::MPYUHI3, "MPYUHI3", 0x12, false, false, true, true),
    t(Op::MPYUHI3, "MPYUHI3", 0x12, false, true, true, true),
    // --- Conditional loads, condition in bits 27-23 (§4.2) -----------------------------
    r(Op::LDFcond, "LDF", "", 0x4000_0000, 0xF000_0000, Class::CondLoad { float: true }, false),
    r(Op::LDIcond, "LDI", "", 0x5000_0000, 0xF000_0000, Class::CondLoad { float: false }, false),
    // --- Flow control `011…` (§4.5) -----------------------------------------------------
    r(Op::BR, "BR", "", 0x6000_0000, 0xFF00_0000, Class::Rel24 { delayed: false }, false),
    r(Op::BRD, "BRD", "", 0x6100_0000, 0xFF00_0000, Class::Rel24 { delayed: true }, false),
    r(Op::CALL, "CALL", "", 0x6200_0000, 0xFF00_0000, Class::Rel24 { delayed: false }, false),
    r(Op::LAJ, "LAJ", "", 0x6300_0000, 0xFF00_0000, Class::Rel24 { delayed: true }, true),
    r(Op::RPTB, "RPTB", "", 0x6400_0000, 0xFF00_0000, Class::Rel24 { delayed: false }, false),
    r(Op::RPTBD, "RPTBD", "", 0x6500_0000, 0xFF00_0000, Class::Rel24 { delayed: true }, true),
    r(Op::SWI, "SWI", "", 0x6600_0000, 0xFFFF_FFFF, Class::NoOperand, false),
    // Bcond: bits 24-21 = 0000 B, 0001 BD, 0011 BAT, 0101 BAF (HEL-D); bit 25 = relative.
    r(Op::Bcond, "B", "", 0x6800_0000, 0xFDE0_0000, Class::CondBranch { delayed: false }, false),
    r(Op::BcondD, "B", "D", 0x6820_0000, 0xFDE0_0000, Class::CondBranch { delayed: true }, false),
    r(Op::BcondAT, "B", "AT", 0x6860_0000, 0xFDE0_0000, Class::CondBranch { delayed: true }, true),
    r(Op::BcondAF, "B", "AF", 0x68A0_0000, 0xFDE0_0000, Class::CondBranch { delayed: true }, true),
    r(Op::DBcond, "DB", "", 0x6C00_0000, 0xFC20_0000, Class::DecBranch { delayed: false }, false),
    r(Op::DBcondD, "DB", "D", 0x6C20_0000, 0xFC20_0000, Class::DecBranch { delayed: true }, false),
    r(Op::CALLcond, "CALL", "", 0x7000_0000, 0xFDE0_0000, Class::CondBranch { delayed: false }, false),
    r(Op::LAJcond, "LAJ", "", 0x7020_0000, 0xFDE0_0000, Class::CondBranch { delayed: true }, true),
    r(Op::TRAPcond, "TRAP", "", 0x7400_0000, 0xFFE0_FE00, Class::Trap, false),
    r(Op::LATcond, "LAT", "", 0x7480_0000, 0xFFE0_FE00, Class::Trap, true),
    r(Op::LDEP, "LDEP", "", 0x7600_0000, 0xFFE0_FFE0, Class::Ldep, true),
    r(Op::LDPE, "LDPE", "", 0x7680_0000, 0xFFE0_FFE0, Class::Ldpe, true),
    r(Op::RETIcond, "RETI", "", 0x7800_0000, 0xFFE0_FFFF, Class::Return, false),
    r(Op::RETIcondD, "RETI", "D", 0x7820_0000, 0xFFE0_FFFF, Class::Return, true),
    r(Op::RETScond, "RETS", "", 0x7880_0000, 0xFFE0_FFFF, Class::Return, false),
    r(Op::RPTB, "RPTB", "", 0x7900_0000, 0xFFFF_FFE0, Class::RptbReg, true),
    r(Op::RPTBD, "RPTBD", "", 0x7980_0000, 0xFFFF_FFE0, Class::RptbReg, true),
    // --- Parallel multiply ∥ add/subtract `1000 oo PP …` (§4.4) -------------------------
    r(Op::MPYF3, "MPYF3", "", 0x8000_0000, 0xFC00_0000, Class::ParMpy { add: Op::ADDF3 }, false),
    r(Op::MPYF3, "MPYF3", "", 0x8400_0000, 0xFC00_0000, Class::ParMpy { add: Op::SUBF3 }, false),
    r(Op::MPYI3, "MPYI3", "", 0x8800_0000, 0xFC00_0000, Class::ParMpy { add: Op::ADDI3 }, false),
    r(Op::MPYI3, "MPYI3", "", 0x8C00_0000, 0xFC00_0000, Class::ParMpy { add: Op::SUBI3 }, false),
    // --- Parallel store/load pairs `11 ooooo …`, op bits 29-25 (§4.4) -------------------
    r(Op::STF, "STF", "", 0xC000_0000, 0xFE00_0000, Class::ParStore2, false),
    r(Op::STI, "STI", "", 0xC200_0000, 0xFE00_0000, Class::ParStore2, false),
    r(Op::LDF, "LDF", "", 0xC400_0000, 0xFE00_0000, Class::ParLoad, false),
    r(Op::LDI, "LDI", "", 0xC600_0000, 0xFE00_0000, Class::ParLoad, false),
    p(Op::ABSF, "ABSF", 0x04, Op::STF, false, false, false),
    p(Op::ABSI, "ABSI", 0x05, Op::STI, false, false, false),
    p(Op::ADDF3, "ADDF3", 0x06, Op::STF, true, true, false),
    p(Op::ADDI3, "ADDI3", 0x07, Op::STI, true, true, false),
    p(Op::AND3, "AND3", 0x08, Op::STI, true, true, false),
    p(Op::ASH3, "ASH3", 0x09, Op::STI, true, false, false),
    p(Op::FIX, "FIX", 0x0A, Op::STI, false, false, false),
    p(Op::FLOAT, "FLOAT", 0x0B, Op::STF, false, false, false),
    p(Op::LDF, "LDF", 0x0C, Op::STF, false, false, false),
    p(Op::LDI, "LDI", 0x0D, Op::STI, false, false, false),
    p(Op::LSH3, "LSH3", 0x0E, Op::STI, true, false, false),
    p(Op::MPYF3, "MPYF3", 0x0F, Op::STF, true, true, false),
    p(Op::MPYI3, "MPYI3", 0x10, Op::STI, true, true, false),
    p(Op::NEGF, "NEGF", 0x11, Op::STF, false, false, false),
    p(Op::NEGI, "NEGI", 0x12, Op::STI, false, false, false),
    p(Op::NOT, "NOT", 0x13, Op::STI, false, false, false),
    p(Op::OR3, "OR3", 0x14, Op::STI, true, true, false),
    p(Op::SUBF3, "SUBF3", 0x15, Op::STF, true, false, false),
    p(Op::SUBI3, "SUBI3", 0x16, Op::STI, true, false, false),
    p(Op::XOR3, "XOR3", 0x17, Op::STI, true, true, false),
    p(Op::TOIEEE, "TOIEEE", 0x18, Op::STF, false, false, true),
    p(Op::FRIEEE, "FRIEEE", 0x19, Op::STF, false, false, true),
];

/// The first table row for `op` whose class satisfies `f` (for the encoder and the
/// disassembler; the table is small, so a scan is fine outside the decode hot path).
pub fn find_row(op: Op, f: impl Fn(&Class) -> bool) -> Option<&'static InsnDef> {
    TABLE.iter().find(|d| d.op == op && f(&d.class))
}

/// All rows with this mnemonic (case-insensitive), for the assembler. Conditional
/// families are found by their prefix (`"B"`, `"LDI"`, …): see [`InsnDef::is_conditional`].
pub fn rows_by_mnemonic(m: &str) -> impl Iterator<Item = &'static InsnDef> + '_ {
    TABLE.iter().filter(move |d| d.mnemonic.eq_ignore_ascii_case(m))
}
