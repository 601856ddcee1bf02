//! [`Instr`] → TI assembler text (`LDF *AR0++(1),R0`, `ADDF3 R1,*AR2,R0 || STF R3,*AR4`).
//!
//! Style (TI's debugger in the seed's Figure 4.6, TMS320C4x User's Guide syntax):
//! uppercase mnemonics and registers, one space after the mnemonic, operands separated by
//! `,` without spaces, parallel halves joined by ` || `.
//! - integer immediates in decimal, signed or unsigned as the instruction extends them
//!   (`LDI 47,DP`, `CMPI -1,AR0`, `AND 65535,R0`); LDHI prints the 16-bit field;
//! - direct addresses and branch targets in TI hex: lowercase digits, `H` suffix, a
//!   leading `0` when the first digit is a letter (`@0f862H`, `@1234H`, `BU 0aH`);
//!   branch targets are absolute addresses (the PC-relative field already resolved);
//! - float immediates as the exact decimal value of the short float (`LDF 1.0,R0`,
//!   `LDF 0.100006103515625,R0`);
//! - triadic mnemonics always carry the `3` (`CMPI3 AR1,*+AR0(1)`): the 2-operand
//!   spelling would re-assemble to the 2-operand encoding (binutils' bug);
//! - conditions by their preferred names (`BEQ`, TI's debugger says `BZ`; both are the
//!   same code), `U` written out (`BU`, `RETSU`, `LDIU`).
//!
//! The text is meant to be read back by a TI-syntax assembler and give the same word.

use std::fmt::{self, Display, Formatter, Write};

use crate::decode::decode;
use crate::isa::{find_row, Class, Cond, ImmKind, Ind, Instr, Op, PSrc, Src, Target};
use crate::regs::{EXP_REG_NAMES, REG_NAMES};

/// The TI text of a decoded (or assembler-built) instruction.
pub fn disasm(instr: &Instr) -> String {
    instr.to_string()
}

/// Disassemble one word fetched at `addr`; an illegal word prints as
/// `.word 0x12345678 ; illegal: <reason>`.
pub fn disasm_word(word: u32, addr: u32) -> String {
    match decode(word, addr) {
        Ok(i) => i.to_string(),
        Err(e) => format!(".word 0x{word:08x} ; illegal: {e}"),
    }
}

/// A register number as TI names it (never panics: out-of-range numbers print as `R?n`).
struct Reg(u8);

impl Display for Reg {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match REG_NAMES.get(self.0 as usize) {
            Some(n) => f.write_str(n),
            None => write!(f, "R?{}", self.0),
        }
    }
}

/// TI hex constant: `0f862H`, `1234H`, `0H`.
struct Hex(u32);

impl Display for Hex {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let mut buf = [0u8; 8];
        let mut n = self.0;
        let mut i = buf.len();
        loop {
            i -= 1;
            buf[i] = b"0123456789abcdef"[(n & 0xF) as usize];
            n >>= 4;
            if n == 0 {
                break;
            }
        }
        if buf[i] >= b'a' {
            f.write_char('0')?;
        }
        for &c in &buf[i..] {
            f.write_char(c as char)?;
        }
        f.write_char('H')
    }
}

impl Display for Ind {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let ar = self.ar;
        let m = self.mode;
        if m == 0x18 {
            return write!(f, "*AR{ar}");
        }
        if m == 0x19 {
            return write!(f, "*AR{ar}++(IR0)B");
        }
        let idx: &dyn Display = match m >> 3 {
            0 => &self.disp,
            1 => &"IR0",
            2 => &"IR1",
            _ => return write!(f, "*AR{ar}(?mode {m:#x})"),
        };
        match m & 7 {
            0 => write!(f, "*+AR{ar}({idx})"),
            1 => write!(f, "*-AR{ar}({idx})"),
            2 => write!(f, "*++AR{ar}({idx})"),
            3 => write!(f, "*--AR{ar}({idx})"),
            4 => write!(f, "*AR{ar}++({idx})"),
            5 => write!(f, "*AR{ar}--({idx})"),
            6 => write!(f, "*AR{ar}++({idx})%"),
            _ => write!(f, "*AR{ar}--({idx})%"),
        }
    }
}

/// A source operand printed with the immediate reading `imm`.
struct Opnd<'a>(&'a Src, ImmKind);

impl Display for Opnd<'_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match *self.0 {
            Src::Reg(r) => Reg(r).fmt(f),
            Src::Direct(o) => write!(f, "@{}", Hex(o as u32)),
            Src::Ind(i) => i.fmt(f),
            Src::Imm(v) => match self.1 {
                ImmKind::Unsigned => write!(f, "{v}"),
                ImmKind::High => write!(f, "{}", v >> 16),
                _ => write!(f, "{}", v as i32),
            },
            Src::FImm(x) => write_f40(f, x.exp, x.man),
        }
    }
}

impl Display for PSrc {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match *self {
            PSrc::Reg(r) => Reg(r).fmt(f),
            PSrc::Ind(i) => i.fmt(f),
        }
    }
}

/// Write an extended float exactly as a decimal (always with a `.` or an exponent).
/// value = M · 2^(exp − 31) with M the signed mantissa `s:!s:f` (reference §3.2).
fn write_f40(f: &mut Formatter<'_>, exp: i8, man: u32) -> fmt::Result {
    if exp == -128 {
        return f.write_str("0.0");
    }
    let neg = man & 0x8000_0000 != 0;
    let frac = (man & 0x7FFF_FFFF) as i64;
    let m: i64 = if neg { -(2i64 << 31) + frac } else { (1i64 << 31) + frac };
    let mut mag = m.unsigned_abs() as u128;
    let mut k = exp as i32 - 31;
    while k < 0 && mag & 1 == 0 {
        mag >>= 1;
        k += 1;
    }
    let sign = if neg { "-" } else { "" };
    if k >= 0 {
        // An integer; |value| < 2^129 fits u128 only for k ≤ 94: beyond, use f64.
        if k <= 94 {
            return write!(f, "{sign}{}.0", mag << k);
        }
    } else if k >= -38 {
        // mag / 2^n = mag·5^n / 10^n, exact in u128 for n ≤ 38 (mag < 2^33 … reduced).
        let n = (-k) as u32;
        let int = mag >> n;
        let rem = mag & ((1u128 << n) - 1);
        if let Some(scaled) = 5u128.checked_pow(n).and_then(|p| p.checked_mul(rem)) {
            let mut digits = [0u8; 40];
            let mut s = scaled;
            for i in (0..n as usize).rev() {
                digits[i] = b'0' + (s % 10) as u8;
                s /= 10;
            }
            let mut end = n as usize;
            while end > 1 && digits[end - 1] == b'0' {
                end -= 1;
            }
            write!(f, "{sign}{int}.")?;
            for &d in &digits[..end] {
                f.write_char(d as char)?;
            }
            return Ok(());
        }
    }
    // Far outside the short-float range: not exact, but round-trips through f64.
    let v = (m as f64) * (2f64).powi(exp as i32 - 31);
    write!(f, "{v:e}")
}

/// The table row that prints this op (first row of its kind).
fn mnemonic(op: Op, f: impl Fn(&Class) -> bool) -> &'static str {
    find_row(op, f).map(|d| d.mnemonic).unwrap_or("???")
}

/// A general-form instruction (`OP src,dst`, one-operand and register-only forms) as its
/// table row prints it.
fn fmt_gen(f: &mut Formatter<'_>, op: Op, src: &Src, dst: u8) -> fmt::Result {
    let Some(d) = find_row(op, |c| {
        matches!(c, Class::General { .. } | Class::RegOnly { .. })
    }) else {
        return write!(f, "{op:?} {},{}", Opnd(src, ImmKind::Signed), Reg(dst));
    };
    match d.class {
        Class::RegOnly { .. } => write!(f, "{} {}", d.mnemonic, Reg(dst)),
        Class::General { imm, dst: dset, .. } => {
            let s = Opnd(src, imm);
            match dset {
                crate::isa::RegSet::Fixed(_) | crate::isa::RegSet::None => {
                    // `NOP` without operand is the register-0 form (0c800000).
                    if op == Op::NOP && *src == Src::Reg(0) {
                        f.write_str("NOP")
                    } else {
                        write!(f, "{} {s}", d.mnemonic)
                    }
                }
                _ => write!(f, "{} {s},{}", d.mnemonic, Reg(dst)),
            }
        }
        _ => Ok(()),
    }
}

/// A triadic instruction: `OP src2,src1[,dst]` (TI's text order).
fn fmt_tri(
    f: &mut Formatter<'_>,
    op: Op,
    src1: &Src,
    src2: &Src,
    dst: u8,
    type2: bool,
) -> fmt::Result {
    let d = find_row(op, |c| matches!(c, Class::Triadic { type2: t, .. } if *t == type2));
    let (m, has_dst) = match d {
        Some(&crate::isa::InsnDef { mnemonic, class: Class::Triadic { dst, .. }, .. }) => {
            (mnemonic, dst)
        }
        _ => ("???", true),
    };
    write!(f, "{m} {},{}", Opnd(src2, ImmKind::Signed), Opnd(src1, ImmKind::Signed))?;
    if has_dst {
        write!(f, ",{}", Reg(dst))?;
    }
    Ok(())
}

/// A branch, call or repeat: its table row's mnemonic (with the condition where it has
/// one) and the register or absolute target.
fn fmt_branch(f: &mut Formatter<'_>, op: Op, cond: Cond, target: Target) -> fmt::Result {
    let Some(d) = find_row(op, |c| match target {
        Target::Reg(_) => !matches!(c, Class::Rel24 { .. }),
        Target::Abs(_) => !matches!(c, Class::RptbReg),
    }) else {
        return write!(f, "{op:?} ???");
    };
    f.write_str(d.mnemonic)?;
    if d.is_conditional() {
        write!(f, "{}{}", cond.name(), d.suffix)?;
    }
    match target {
        Target::Reg(r) => write!(f, " {}", Reg(r)),
        Target::Abs(a) => write!(f, " {}", Hex(a)),
    }
}

impl Display for Instr {
    /// One arm per instruction form, in binutils' operand syntax (the golden rows), kept
    /// whole beside `encode` and `decode_row`; the longer forms are `fmt_gen`, `fmt_tri` and
    /// `fmt_branch`.
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        match *self {
            Instr::Gen { op, ref src, dst } => fmt_gen(f, op, src, dst),
            Instr::Store { op, src, ref dst } => {
                let m = mnemonic(op, |c| matches!(c, Class::Store { .. }));
                write!(f, "{m} {},{}", Reg(src), Opnd(dst, ImmKind::Signed))
            }
            Instr::StoreImm { imm, ref dst } => {
                write!(f, "STIK {},{}", imm as i32, Opnd(dst, ImmKind::Signed))
            }
            Instr::Tri { op, ref src1, ref src2, dst, type2 } => {
                fmt_tri(f, op, src1, src2, dst, type2)
            }
            Instr::CondLoad { op, cond, ref src, dst } => {
                let imm = if op == Op::LDFcond { ImmKind::Float } else { ImmKind::Signed };
                let m = mnemonic(op, |c| matches!(c, Class::CondLoad { .. }));
                write!(f, "{m}{} {},{}", cond.name(), Opnd(src, imm), Reg(dst))
            }
            Instr::ParStore { op, src1, src2, dst1, st_op, src3, dst2 } => {
                let m = mnemonic(op, |c| matches!(c, Class::ParStore { .. }));
                match src1 {
                    // TI's text order: register first (`ADDF3 R1,*AR2,R0`); for SUBx3 the
                    // result is src2 − src1, ASH3/LSH3 shift src2 by src1.
                    Some(s1) => write!(f, "{m} {},{src2},{}", Reg(s1), Reg(dst1))?,
                    None => write!(f, "{m} {src2},{}", Reg(dst1))?,
                }
                let sm = mnemonic(st_op, |c| matches!(c, Class::Store { .. }));
                write!(f, " || {sm} {},{dst2}", Reg(src3))
            }
            Instr::ParLoad { op, src_a, dst_a, src_b, dst_b } => {
                let m = mnemonic(op, |c| matches!(c, Class::ParLoad));
                write!(f, "{m} {src_a},{} || {m} {src_b},{}", Reg(dst_a), Reg(dst_b))
            }
            Instr::ParStore2 { op, src_a, dst_a, src_b, dst_b } => {
                let m = mnemonic(op, |c| matches!(c, Class::ParStore2));
                write!(f, "{m} {},{dst_a} || {m} {},{dst_b}", Reg(src_a), Reg(src_b))
            }
            Instr::ParMpy { op, add_op, ma, mb, aa, ab, d1, d2 } => {
                let m = mnemonic(op, |c| matches!(c, Class::ParMpy { .. }));
                let a = mnemonic(add_op, |c| matches!(c, Class::Triadic { .. }));
                write!(f, "{m} {ma},{mb},{} || {a} {aa},{ab},{}", Reg(d1), Reg(d2))
            }
            Instr::Branch { op, cond, target } => fmt_branch(f, op, cond, target),
            Instr::DecBranch { op, cond, ar, target } => {
                let suffix = if op == Op::DBcondD { "D" } else { "" };
                write!(f, "DB{}{suffix} AR{ar},", cond.name())?;
                match target {
                    Target::Reg(r) => Reg(r).fmt(f),
                    Target::Abs(a) => Hex(a).fmt(f),
                }
            }
            Instr::Trap { op, cond, n } => {
                let m = if op == Op::LATcond { "LAT" } else { "TRAP" };
                write!(f, "{m}{} {n}", cond.name())
            }
            Instr::Return { op, cond } => match op {
                Op::RETIcondD => write!(f, "RETI{}D", cond.name()),
                Op::RETScond => write!(f, "RETS{}", cond.name()),
                _ => write!(f, "RETI{}", cond.name()),
            },
            Instr::Ldep { ex, dst } => {
                let x = EXP_REG_NAMES.get(ex as usize).unwrap_or(&"?");
                write!(f, "LDEP {x},{}", Reg(dst))
            }
            Instr::Ldpe { src, ex } => {
                let x = EXP_REG_NAMES.get(ex as usize).unwrap_or(&"?");
                write!(f, "LDPE {},{x}", Reg(src))
            }
            Instr::Plain { op } => {
                f.write_str(mnemonic(op, |c| matches!(c, Class::NoOperand)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_style() {
        assert_eq!(Hex(0xf862).to_string(), "0f862H");
        assert_eq!(Hex(0x1234).to_string(), "1234H");
        assert_eq!(Hex(0).to_string(), "0H");
        assert_eq!(Hex(0xffff_ffff).to_string(), "0ffffffffH");
    }

    #[test]
    fn floats_exact() {
        let s = |w: u32| disasm_word(w, 0);
        assert_eq!(s(0x0760_0000), "LDF 1.0,R0");
        assert_eq!(s(0x0761_F800), "LDF -1.0,R1");
        assert_eq!(s(0x0760_C4CD), "LDF 0.100006103515625,R0");
        assert_eq!(s(0x0760_8000), "LDF 0.0,R0");
        assert_eq!(s(0x0760_7800), "LDF -256.0,R0");
        assert_eq!(s(0x0760_77FF), "LDF 255.9375,R0");
        assert_eq!(s(0x0760_9000), "LDF 0.0078125,R0");
    }
}

/// Hex number of 1–8 digits with an optional `0x`/`0X` prefix.
pub fn parse_hex(s: &str) -> Option<u32> {
    let d = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")).unwrap_or(s);
    if d.is_empty() || d.len() > 8 || !d.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(d, 16).ok()
}

/// The words of `c40emu dis` input: hex words (1–8 digits, optional `0x`) separated by
/// white space, `ADDR:` setting the address of the words that follow (also `ADDR:WORD`),
/// `;`/`#` comments. (address, word) pairs, or (line, column, message) of the first bad
/// token (1-based).
pub fn parse_hex_words(text: &str, base: u32) -> Result<Vec<(u32, u32)>, (usize, usize, String)> {
    let mut addr = base;
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let code = line.split([';', '#']).next().unwrap_or("");
        let mut col = 0;
        for tok in code.split_inclusive(char::is_whitespace) {
            let start = col;
            col += tok.chars().count();
            let tok = tok.trim_end();
            if tok.is_empty() {
                continue;
            }
            let (a, w) = match tok.split_once(':') {
                Some((a, w)) => (Some(a), w),
                None => (None, tok),
            };
            if let Some(a) = a {
                addr = parse_hex(a).ok_or_else(|| {
                    (ln + 1, start + 1, format!("`{a}:` is not a hex address (1-8 hex digits)"))
                })?;
            }
            if !w.is_empty() {
                let c = start + 1 + a.map_or(0, |a| a.chars().count() + 1);
                let v = parse_hex(w).ok_or_else(|| {
                    (ln + 1, c, format!("`{w}` is not a hex word (1-8 hex digits, optional 0x)"))
                })?;
                out.push((addr, v));
                addr = addr.wrapping_add(1);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod hex_words_tests {
    use super::*;

    #[test]
    fn parses_prefixes_and_comments() {
        let t = "0870002f 0x0834f862 ; init\n10: 080b0014\n20:0828f863 # x\n";
        assert_eq!(
            parse_hex_words(t, 5).unwrap(),
            vec![(5, 0x0870002f), (6, 0x0834f862), (0x10, 0x080b0014), (0x20, 0x0828f863)]
        );
        assert_eq!(parse_hex_words("  12 zz", 0).unwrap_err().0, 1);
        assert_eq!(parse_hex_words("1\n  12 zz", 0).unwrap_err().1, 6);
        assert_eq!(parse_hex_words("q: 1", 0).unwrap_err().1, 1);
        assert_eq!(parse_hex_words("123456789", 0).unwrap_err().1, 1);
    }
}
