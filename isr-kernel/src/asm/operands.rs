//! Operand text → operand values, and (mnemonic, operands) → [`Instr`] per ISA [`Class`].
//!
//! This module knows TI/asm30 *syntax* only; every encoding comes from the ISA table
//! (`c40_emulator::isa::TABLE`) through `c40_emulator::encode` (the assembler builds an
//! [`Instr`] and the encoder turns it into the word).
//!
//! Operand forms (reference `c4x-toolchain-and-board.md` §2.4, binutils `tic4x.h` argument
//! letters): registers; `*ARn`, `*+ARn(d)`, `*-ARn(d)`, `*++ARn(d)`, `*--ARn(d)`,
//! `*ARn++(d)`, `*ARn--(d)`, `*ARn++(d)%`, `*ARn--(d)%`, the same with `IR0`/`IR1` for `d`,
//! `*ARn++(IR0)B`; an omitted `(d)` means 1; `@expr` direct; a bare expression is an
//! immediate when absolute and a direct address when relocatable (gas's TI-compatible
//! reading, reference §2.4 "bare symbol"); `#expr` immediate (gas), `^expr` the high 16
//! bits.
//!
//! Optional operands (gas `;` in the templates): where TI lets the destination be omitted
//! the last operand, if it is a register, is used again (`ABSF R0` = `ABSF R0,R0`,
//! `ADDI3 R1,R2` = `ADDI3 R1,R2,R2`, `MPYF3 R2,R0 || …` = `MPYF3 R2,R0,R0 || …`).

use c40_emulator::isa::{
    Class, Cond, ImmKind, Ind, InsnDef, Instr, Modes, Op, PSrc, RegSet, Src, Target, COND_ALIASES, TABLE,
};
use c40_emulator::regs::{num, REG_NAMES};
use c40_loader::coff::RelocType;

use super::expr::{self, Base, Expr, PErr, Val};
use super::fp;
use super::lexer::Cursor;

// ---------------------------------------------------------------------------------------
// Operand syntax (pass 1: parsed, not evaluated)

/// How an indirect operand modifies ARn (reference `c4x-cpu.md` §5.2 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IndKind {
    /// `*+ARn(d)`
    PreAdd,
    /// `*-ARn(d)`
    PreSub,
    /// `*++ARn(d)`
    PreInc,
    /// `*--ARn(d)`
    PreDec,
    /// `*ARn++(d)`
    PostInc,
    /// `*ARn--(d)`
    PostDec,
    /// `*ARn`
    Plain,
}

/// An operand as written.
#[derive(Clone, Debug, PartialEq)]
pub enum OperandAst {
    Ind { kind: IndKind, ar: Expr, disp: Option<Expr>, circ: bool, bitrev: bool },
    /// `@expr`
    Direct(Expr),
    /// `#expr`
    Imm(Expr),
    /// `^expr`
    High(Expr),
    /// bare expression (register, constant, float, symbol)
    Expr(Expr),
}

/// One parsed operand with its column.
#[derive(Clone, Debug, PartialEq)]
pub struct Operand {
    pub ast: OperandAst,
    pub col: u32,
    pub text: String,
}

/// Parse one operand's text (already split at top-level commas).
pub fn parse_operand(text: &str, col: u32) -> Result<Operand, PErr> {
    let mut c = Cursor::new(text, col);
    c.skip_ws();
    let ast = match c.peek() {
        Some('*') => {
            c.bump();
            parse_indirect(&mut c)?
        }
        Some('@') => {
            c.bump();
            OperandAst::Direct(expr::parse(&mut c)?)
        }
        Some('#') => {
            c.bump();
            OperandAst::Imm(expr::parse(&mut c)?)
        }
        Some('^') => {
            c.bump();
            OperandAst::High(expr::parse(&mut c)?)
        }
        Some('%') => {
            // gas's optional register prefix `%R0`.
            c.bump();
            OperandAst::Expr(expr::parse(&mut c)?)
        }
        _ => OperandAst::Expr(expr::parse(&mut c)?),
    };
    c.skip_ws();
    if !c.at_end() {
        return Err(PErr { col: c.col(), msg: format!("unexpected `{}` in operand", c.rest()) });
    }
    Ok(Operand { ast, col, text: text.to_string() })
}

fn parse_indirect(c: &mut Cursor) -> Result<OperandAst, PErr> {
    let pre = if c.eat_str("++") {
        Some(IndKind::PreInc)
    } else if c.eat_str("--") {
        Some(IndKind::PreDec)
    } else if c.eat('+') {
        Some(IndKind::PreAdd)
    } else if c.eat('-') {
        Some(IndKind::PreSub)
    } else {
        None
    };
    c.skip_ws();
    let acol = c.col();
    let name = match c.ident() {
        Some(n) => n,
        None => {
            return Err(PErr {
                col: acol,
                msg: "expected an auxiliary register AR0–AR7 after `*` (indirect addressing)".into(),
            })
        }
    };
    let ar = Expr { kind: expr::ExprKind::Sym(name.to_string()), col: acol };
    let kind = match pre {
        Some(k) => k,
        None => {
            if c.eat_str("++") {
                IndKind::PostInc
            } else if c.eat_str("--") {
                IndKind::PostDec
            } else {
                IndKind::Plain
            }
        }
    };
    let mut disp = None;
    c.skip_ws();
    if c.peek() == Some('(') {
        let pcol = c.col();
        c.bump();
        let e = expr::parse(c)?;
        c.skip_ws();
        if !c.eat(')') {
            return Err(PErr { col: c.col(), msg: "expected `)` after the displacement".into() });
        }
        if kind == IndKind::Plain {
            return Err(PErr {
                col: pcol,
                msg: "`*ARn` takes no displacement (write *+ARn(d), *-ARn(d), *++ARn(d), …)".into(),
            });
        }
        disp = Some(e);
    }
    let circ = c.eat('%');
    let bitrev = !circ && (c.eat('B') || c.eat('b'));
    Ok(OperandAst::Ind { kind, ar, disp, circ, bitrev })
}

// ---------------------------------------------------------------------------------------
// Evaluated operands (pass 2)

/// An operand with its expressions evaluated.
#[derive(Clone, Debug, PartialEq)]
pub enum Opnd {
    Reg(u8),
    /// IVTP (0) / TVTP (1)
    XReg(u8),
    /// Canonical indirect: a zero displacement in modes 0-7 already became `*ARn` (0x18)
    /// as gas does (golden README "Surprises" 7); `disp` is 0 for modes ≥ 8.
    Ind(Ind),
    Direct(Val),
    Imm(Val),
    High(Val),
    /// A bare absolute, relocatable or float value.
    Val(Val),
}

/// An evaluated operand with its column and text (for messages).
#[derive(Clone, Debug, PartialEq)]
pub struct Op1 {
    pub o: Opnd,
    pub col: u32,
    pub text: String,
}

/// Evaluate an operand.
pub fn eval_operand(op: &Operand, env: &mut dyn expr::Env) -> Result<Op1, PErr> {
    let o = match &op.ast {
        OperandAst::Ind { kind, ar, disp, circ, bitrev } => {
            Opnd::Ind(eval_ind(*kind, ar, disp.as_ref(), *circ, *bitrev, op.col, env)?)
        }
        OperandAst::Direct(e) => {
            let v = expr::eval(e, env)?;
            match v {
                Val::Abs(a) if a < 0 => {
                    return Err(PErr { col: op.col, msg: format!("direct address {a} is negative") })
                }
                Val::Abs(_) | Val::Rel { .. } => Opnd::Direct(v),
                v => {
                    return Err(PErr {
                        col: e.col,
                        msg: format!("`@` needs an address, not {}", v.describe()),
                    })
                }
            }
        }
        OperandAst::Imm(e) => Opnd::Imm(scalar(expr::eval(e, env)?, e.col)?),
        OperandAst::High(e) => Opnd::High(scalar(expr::eval(e, env)?, e.col)?),
        OperandAst::Expr(e) => match expr::eval(e, env)? {
            Val::Reg(r) => Opnd::Reg(r),
            Val::XReg(r) => Opnd::XReg(r),
            v => Opnd::Val(v),
        },
    };
    Ok(Op1 { o, col: op.col, text: op.text.clone() })
}

fn scalar(v: Val, col: u32) -> Result<Val, PErr> {
    match v {
        Val::Reg(_) | Val::XReg(_) => Err(PErr { col, msg: "expected a value, not a register".into() }),
        v => Ok(v),
    }
}

fn eval_ind(
    kind: IndKind,
    ar: &Expr,
    disp: Option<&Expr>,
    circ: bool,
    bitrev: bool,
    col: u32,
    env: &mut dyn expr::Env,
) -> Result<Ind, PErr> {
    let arn = match expr::eval(ar, env) {
        Ok(Val::Reg(r)) if (num::AR0..=num::AR7).contains(&r) => r - num::AR0,
        Ok(_) | Err(_) => {
            return Err(PErr {
                col: ar.col,
                msg: format!("indirect addressing needs an auxiliary register AR0–AR7, not `{}`", sym_text(ar)),
            })
        }
    };
    // Displacement: a constant 0..255, or IR0/IR1.
    enum D {
        Num(u8),
        Ir0,
        Ir1,
    }
    let d = match disp {
        None => D::Num(1),
        Some(e) => match expr::eval(e, env)? {
            Val::Reg(num::IR0) => D::Ir0,
            Val::Reg(num::IR1) => D::Ir1,
            Val::Abs(v) if (0..=255).contains(&v) => D::Num(v as u8),
            Val::Abs(v) => {
                return Err(PErr { col: e.col, msg: format!("displacement {v} out of range 0..255") })
            }
            Val::Reg(_) => {
                return Err(PErr { col: e.col, msg: "index register must be IR0 or IR1".into() })
            }
            v => {
                return Err(PErr {
                    col: e.col,
                    msg: format!("displacement must be a constant 0..255, IR0 or IR1, not {}", v.describe()),
                })
            }
        },
    };
    let base: u8 = match kind {
        IndKind::PreAdd => 0,
        IndKind::PreSub => 1,
        IndKind::PreInc => 2,
        IndKind::PreDec => 3,
        IndKind::PostInc => 4,
        IndKind::PostDec => 5,
        IndKind::Plain => {
            if circ || bitrev {
                return Err(PErr { col, msg: "`%`/`B` need a post-increment/decrement (*ARn++(d)%)".into() });
            }
            return Ok(Ind::plain(arn));
        }
    };
    if circ && base < 4 {
        return Err(PErr { col, msg: "circular addressing (`%`) is only post-modify: *ARn++(d)% or *ARn--(d)%".into() });
    }
    if bitrev {
        if kind == IndKind::PostInc && matches!(d, D::Ir0) {
            return Ok(Ind { mode: 0x19, ar: arn, disp: 0 });
        }
        return Err(PErr { col, msg: "bit-reversed addressing is only *ARn++(IR0)B".into() });
    }
    let m = base + if circ { 2 } else { 0 };
    Ok(match d {
        // Zero displacement is *ARn (gas, golden README "Surprises" 7).
        D::Num(0) => Ind::plain(arn),
        D::Num(v) => Ind { mode: m, ar: arn, disp: v },
        D::Ir0 => Ind { mode: m + 8, ar: arn, disp: 0 },
        D::Ir1 => Ind { mode: m + 16, ar: arn, disp: 0 },
    })
}

fn sym_text(e: &Expr) -> String {
    match &e.kind {
        expr::ExprKind::Sym(s) => s.clone(),
        _ => "?".into(),
    }
}

// ---------------------------------------------------------------------------------------
// Matching

/// A relocation the instruction needs: type and what it is against. The instruction's
/// field already holds the addend (gas-style, reference §1.6 "Addend rule").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RelocReq {
    pub kind: RelocType,
    pub base: Base,
}

/// A matched instruction.
#[derive(Clone, Debug, PartialEq)]
pub struct Built {
    pub instr: Instr,
    pub reloc: Option<RelocReq>,
    /// Non-fatal remarks (e.g. both halves of LDx ∥ LDx write one register).
    pub warnings: Vec<(u32, String)>,
}

/// Why operands do not fit a form. `fit` ranks candidate forms so that the error of the
/// closest one is reported (2 = operand count fits, 0 = it does not).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MErr {
    pub col: u32,
    pub msg: String,
    pub fit: u8,
}

type MR<T> = Result<T, MErr>;

/// What the matcher needs to know about the statement.
pub struct Ctx {
    /// Address (section offset) of the statement.
    pub addr: u32,
    /// Section the statement is in.
    pub sect: usize,
    /// Allow IDLE2 (C40 silicon rev ≥ 5, golden README: gas needs -mrev=5).
    pub idle2: bool,
}

fn reg_name(r: u8) -> &'static str {
    REG_NAMES.get(r as usize).copied().unwrap_or("?")
}

fn set_desc(s: RegSet) -> &'static str {
    match s {
        RegSet::Any => "any register",
        RegSet::Ext => "R0–R11",
        RegSet::Addr => "AR0–AR7, DP, IR0, IR1, BK or SP",
        RegSet::Fixed(_) | RegSet::None => "no register",
    }
}

fn sext16(v: i64) -> u32 {
    v as u16 as i16 as i32 as u32
}

/// TI name of a row as written (prefix + condition + suffix for the families).
fn row_name(d: &InsnDef, cond: Option<Cond>) -> String {
    match cond {
        Some(c) => format!("{}{}{}", d.mnemonic, c.name(), d.suffix),
        None => format!("{}{}", d.mnemonic, d.suffix),
    }
}

/// The triadic operations whose two sources may be swapped (binutils TC/SC/T2C classes:
/// commutative), which lets a type-2 operand stand on either side.
fn tri_commutative(op: Op) -> bool {
    matches!(
        op,
        Op::ADDC3 | Op::ADDF3 | Op::ADDI3 | Op::AND3 | Op::MPYF3 | Op::MPYI3 | Op::OR3 | Op::XOR3
            | Op::MPYSHI3 | Op::MPYUHI3 | Op::TSTB3
    )
}

/// Families whose condition may be left out (meaning U): binutils lists `b`, `bd`, `baf`,
/// `bat`, `db`, `dbd`, `trap`, `reti`, `retid`, `rets` as aliases; `LDI`/`LDF` without a
/// condition are the unconditional loads and `CALL`/`LAJ` the 24-bit forms.
fn cond_optional(op: Op) -> bool {
    matches!(
        op,
        Op::Bcond | Op::BcondD | Op::BcondAT | Op::BcondAF | Op::DBcond | Op::DBcondD | Op::TRAPcond
            | Op::RETIcond | Op::RETIcondD | Op::RETScond
    )
}

#[derive(Clone, Copy, Debug)]
enum Cand {
    Row(&'static InsnDef, Option<Cond>),
    /// Triadic row reached by its name without `3` (`ADDI r1,r2,r3`).
    TriAlias(&'static InsnDef),
    /// `STI imm, mem` = STIK (binutils: "Alias for stik").
    StiImm(&'static InsnDef),
}

fn is_par_class(c: &Class) -> bool {
    matches!(c, Class::ParStore { .. } | Class::ParLoad | Class::ParStore2 | Class::ParMpy { .. })
}

/// Candidate forms of a mnemonic (case-insensitive), in the order they are tried.
fn candidates(m: &str) -> Vec<Cand> {
    let up = m.to_ascii_uppercase();
    let mut out = Vec::new();
    let mut seen_tri: Vec<Op> = Vec::new();
    for d in TABLE.iter() {
        if is_par_class(&d.class) {
            continue;
        }
        if d.is_conditional() {
            if let Some(mid) = up.strip_prefix(d.mnemonic).and_then(|r| r.strip_suffix(d.suffix)) {
                if mid.is_empty() {
                    if cond_optional(d.op) {
                        out.push(Cand::Row(d, Some(Cond::U)));
                    }
                } else if let Some(c) = Cond::from_name(mid) {
                    out.push(Cand::Row(d, Some(c)));
                }
            }
            continue;
        }
        if d.mnemonic == up {
            if let Class::Triadic { .. } = d.class {
                if seen_tri.contains(&d.op) {
                    continue;
                }
                seen_tri.push(d.op);
            }
            out.push(Cand::Row(d, None));
        }
    }
    if up == "STI" {
        if let Some(d) = TABLE.iter().find(|d| matches!(d.class, Class::StoreImm)) {
            out.push(Cand::StiImm(d));
        }
    }
    // Triadic aliases come after the 2-operand forms (binutils tries A/B classes first).
    let with3 = format!("{up}3");
    for d in TABLE.iter() {
        if let Class::Triadic { .. } = d.class {
            if d.mnemonic == with3 && !seen_tri.contains(&d.op) {
                seen_tri.push(d.op);
                out.push(Cand::TriAlias(d));
            }
        }
    }
    out
}

/// True if `m` names any instruction (for "unknown mnemonic" vs "bad operands").
pub fn is_mnemonic(m: &str) -> bool {
    let up = m.to_ascii_uppercase();
    up == "LDP" || !candidates(m).is_empty() || par_name_known(&up)
}

fn par_name_known(up: &str) -> bool {
    matches!(up, "LDF1" | "LDF2" | "LDI1" | "LDI2" | "STF1" | "STF2" | "STI1" | "STI2")
        || TABLE.iter().any(|d| is_par_class(&d.class) && (d.mnemonic == up || d.mnemonic.strip_suffix('3') == Some(up)))
}

fn count_err(name: &str, want: &str, col: u32) -> MErr {
    MErr { col, msg: format!("{name} takes {want}"), fit: 0 }
}

/// Apply the optional-operand rule (module comment): `n` slots, operands `ops`; if one
/// short and the last is a register, repeat it.
fn fill(ops: &[Op1], n: usize) -> Option<Vec<&Op1>> {
    let mut v: Vec<&Op1> = ops.iter().collect();
    if v.len() + 1 == n {
        match v.last() {
            Some(l) if matches!(l.o, Opnd::Reg(_)) => v.push(l),
            _ => return None,
        }
    }
    if v.len() == n {
        Some(v)
    } else {
        None
    }
}

/// Assemble one (non-parallel) instruction.
pub fn build(m: &str, mcol: u32, ops: &[Op1], cx: &Ctx) -> MR<Built> {
    let up = m.to_ascii_uppercase();
    if up == "LDP" {
        return build_ldp(ops, mcol, cx);
    }
    let cands = candidates(m);
    if cands.is_empty() {
        if par_name_known(&up) {
            return Err(MErr { col: mcol, msg: format!("`{m}` is only valid in a parallel pair (`… || …`)"), fit: 0 });
        }
        return Err(MErr { col: mcol, msg: format!("unknown instruction `{m}`"), fit: 0 });
    }
    let mut best: Option<MErr> = None;
    for c in cands {
        let r = match c {
            Cand::Row(d, cond) => build_row(d, cond, ops, mcol, cx),
            Cand::TriAlias(d) => build_triadic(d, &d.mnemonic[..d.mnemonic.len() - 1], ops, mcol),
            Cand::StiImm(d) => build_storeimm(d, "STI", ops, mcol),
        };
        match r {
            Ok(b) => return Ok(b),
            Err(e) => {
                if best.as_ref().is_none_or(|b| e.fit > b.fit) {
                    best = Some(e);
                }
            }
        }
    }
    Err(best.unwrap_or(MErr { col: mcol, msg: format!("invalid operands for `{m}`"), fit: 0 }))
}

fn build_row(d: &'static InsnDef, cond: Option<Cond>, ops: &[Op1], mcol: u32, cx: &Ctx) -> MR<Built> {
    let name = row_name(d, cond);
    let plain = |instr| Ok(Built { instr, reloc: None, warnings: vec![] });
    match d.class {
        Class::General { imm, src, dst, modes } => build_general(d, &name, imm, src, dst, modes, ops, mcol),
        Class::Store { src } => build_store(d, &name, src, ops, mcol),
        Class::StoreImm => build_storeimm(d, &name, ops, mcol),
        Class::RegOnly { reg } => {
            if ops.len() != 1 {
                return Err(count_err(&name, "one register operand", mcol));
            }
            let r = want_reg(&ops[0], reg, &name, "operand")?;
            plain(Instr::Gen { op: d.op, src: Src::Reg(r), dst: r })
        }
        Class::NoOperand => {
            if !ops.is_empty() {
                return Err(MErr { col: ops[0].col, msg: format!("{name} takes no operands"), fit: 0 });
            }
            if d.op == Op::IDLE2 && !cx.idle2 {
                return Err(MErr {
                    col: mcol,
                    msg: "IDLE2 exists only on C40 silicon revision 5 and later (enable it with the idle2 option)".into(),
                    fit: 2,
                });
            }
            plain(Instr::Plain { op: d.op })
        }
        Class::Triadic { .. } => build_triadic(d, d.mnemonic, ops, mcol),
        Class::CondLoad { float } => {
            let cond = cond.unwrap_or(Cond::U);
            let (ik, set) = if float { (ImmKind::Float, RegSet::Ext) } else { (ImmKind::Signed, RegSet::Any) };
            let Some(v) = fill(ops, 2) else {
                return Err(count_err(&name, "`src, dst`", mcol));
            };
            let dstr = want_reg(v[1], set, &name, "destination")?;
            let (src, reloc) = gen_src(v[0], ik, set, Modes::ALL, &name)?;
            Ok(Built { instr: Instr::CondLoad { op: d.op, cond, src, dst: dstr }, reloc, warnings: vec![] })
        }
        Class::Rel24 { delayed } => {
            if ops.len() != 1 {
                return Err(count_err(&name, "one operand (a label, `$±n` or a displacement)", mcol));
            }
            if let Opnd::Reg(_) = ops[0].o {
                return Err(MErr {
                    col: ops[0].col,
                    msg: match d.op {
                        Op::CALL | Op::LAJ => format!("{name} has no register form (write {name}U {})", ops[0].text),
                        _ => format!("{name} needs a label, `$±n` or a displacement"),
                    },
                    fit: 1,
                });
            }
            let (target, reloc) = branch_target(&ops[0], 24, delayed, cx, &name)?;
            Ok(Built { instr: Instr::Branch { op: d.op, cond: Cond::U, target }, reloc, warnings: vec![] })
        }
        Class::RptbReg => {
            if ops.len() != 1 {
                return Err(count_err(&name, "one operand", mcol));
            }
            let Opnd::Reg(r) = ops[0].o else {
                return Err(MErr { col: ops[0].col, msg: format!("{name} expects a register or a label"), fit: 1 });
            };
            plain(Instr::Branch { op: d.op, cond: Cond::U, target: Target::Reg(r) })
        }
        Class::CondBranch { delayed } => {
            let cond = cond.unwrap_or(Cond::U);
            if ops.len() != 1 {
                return Err(count_err(&name, "one operand (a register, label, `$±n` or displacement)", mcol));
            }
            let (target, reloc) = match ops[0].o {
                Opnd::Reg(r) => (Target::Reg(r), None),
                _ => branch_target(&ops[0], 16, delayed, cx, &name)?,
            };
            Ok(Built { instr: Instr::Branch { op: d.op, cond, target }, reloc, warnings: vec![] })
        }
        Class::DecBranch { delayed } => {
            let cond = cond.unwrap_or(Cond::U);
            if ops.len() != 2 {
                return Err(count_err(&name, "`ARn, target`", mcol));
            }
            let ar = match ops[0].o {
                Opnd::Reg(r) if (num::AR0..=num::AR7).contains(&r) => r - num::AR0,
                _ => {
                    return Err(MErr {
                        col: ops[0].col,
                        msg: format!("{name}: the counter must be AR0–AR7, not `{}`", ops[0].text),
                        fit: 2,
                    })
                }
            };
            let (target, reloc) = match ops[1].o {
                Opnd::Reg(r) => (Target::Reg(r), None),
                _ => branch_target(&ops[1], 16, delayed, cx, &name)?,
            };
            Ok(Built { instr: Instr::DecBranch { op: d.op, cond, ar, target }, reloc, warnings: vec![] })
        }
        Class::Trap => {
            let cond = cond.unwrap_or(Cond::U);
            if ops.len() != 1 {
                return Err(count_err(&name, "one operand (trap number 0..511)", mcol));
            }
            let n = match &ops[0].o {
                Opnd::Val(Val::Abs(v)) | Opnd::Imm(Val::Abs(v)) if (0..=511).contains(v) => *v as u16,
                Opnd::Val(Val::Abs(v)) | Opnd::Imm(Val::Abs(v)) => {
                    return Err(MErr { col: ops[0].col, msg: format!("trap number {v} out of range 0..511"), fit: 2 })
                }
                _ => {
                    return Err(MErr { col: ops[0].col, msg: format!("{name} needs a constant trap number 0..511"), fit: 2 })
                }
            };
            plain(Instr::Trap { op: d.op, cond, n })
        }
        Class::Return => {
            if !ops.is_empty() {
                return Err(MErr { col: ops[0].col, msg: format!("{name} takes no operands"), fit: 0 });
            }
            plain(Instr::Return { op: d.op, cond: cond.unwrap_or(Cond::U) })
        }
        Class::Ldep => {
            if ops.len() != 2 {
                return Err(count_err(&name, "`IVTP|TVTP, register`", mcol));
            }
            let Opnd::XReg(ex) = ops[0].o else {
                return Err(MErr { col: ops[0].col, msg: "LDEP: the source must be IVTP or TVTP".into(), fit: 2 });
            };
            let dst = want_reg(&ops[1], RegSet::Any, &name, "destination")?;
            plain(Instr::Ldep { ex, dst })
        }
        Class::Ldpe => {
            if ops.len() != 2 {
                return Err(count_err(&name, "`register, IVTP|TVTP`", mcol));
            }
            let src = want_reg(&ops[0], RegSet::Any, &name, "source")?;
            let Opnd::XReg(ex) = ops[1].o else {
                return Err(MErr { col: ops[1].col, msg: "LDPE: the destination must be IVTP or TVTP".into(), fit: 2 });
            };
            plain(Instr::Ldpe { src, ex })
        }
        Class::ParStore { .. } | Class::ParLoad | Class::ParStore2 | Class::ParMpy { .. } => Err(MErr {
            col: mcol,
            msg: format!("{name}: parallel form needs `||`"),
            fit: 0,
        }),
    }
}

fn want_reg(o: &Op1, set: RegSet, name: &str, what: &str) -> MR<u8> {
    match o.o {
        Opnd::Reg(r) if set.allows(r) => Ok(r),
        Opnd::Reg(r) => Err(MErr {
            col: o.col,
            msg: format!("{name}: {} is not allowed as the {what} (expected {})", reg_name(r), set_desc(set)),
            fit: 2,
        }),
        Opnd::XReg(_) => Err(MErr {
            col: o.col,
            msg: format!(
                "{name}: {} is an expansion register, usable only with LDEP/LDPE (expected {} as the {what})",
                o.text,
                set_desc(set)
            ),
            fit: 2,
        }),
        _ => Err(MErr {
            col: o.col,
            msg: format!("{name}: the {what} must be a register ({}), not `{}`", set_desc(set), o.text),
            fit: 2,
        }),
    }
}

/// The PARTLS16 field of a relocatable value (low 16 bits of the addend).
fn lo16(base: Base) -> Option<RelocReq> {
    Some(RelocReq { kind: RelocType::PARTLS16, base })
}

/// General-format source (G field; reference §4.2, §5.5).
fn gen_src(o: &Op1, ik: ImmKind, set: RegSet, modes: Modes, name: &str) -> MR<(Src, Option<RelocReq>)> {
    let expected = || {
        let mut v = Vec::new();
        if modes.reg {
            v.push(set_desc(set).to_string());
        }
        if modes.direct {
            v.push("@direct".into());
        }
        if modes.indirect {
            v.push("*indirect".into());
        }
        if modes.imm {
            v.push(match ik {
                ImmKind::Float => "a short-float immediate".into(),
                ImmKind::Unsigned => "an unsigned 16-bit immediate".into(),
                _ => "a 16-bit immediate".into(),
            });
        }
        v.join(", ")
    };
    let bad = |what: &str| MErr {
        col: o.col,
        msg: format!("{name}: {what} is not allowed as the source (expected {})", expected()),
        fit: 2,
    };
    match &o.o {
        Opnd::Reg(r) => {
            if !modes.reg {
                return Err(bad("a register"));
            }
            if !set.allows(*r) {
                return Err(bad(reg_name(*r)));
            }
            Ok((Src::Reg(*r), None))
        }
        Opnd::XReg(_) => Err(bad(&format!("{} (expansion registers only work with LDEP/LDPE)", o.text))),
        Opnd::Ind(i) => {
            if !modes.indirect {
                return Err(bad("indirect addressing"));
            }
            Ok((Src::Ind(*i), None))
        }
        Opnd::Direct(v) => {
            if !modes.direct {
                return Err(bad("direct addressing"));
            }
            Ok(direct(v))
        }
        Opnd::Val(Val::Rel { base, off }) => {
            if !modes.direct {
                return Err(bad("a relocatable address (direct addressing)"));
            }
            Ok((Src::Direct(*off as u16), lo16(*base)))
        }
        Opnd::Val(v) | Opnd::Imm(v) => {
            if !modes.imm {
                return Err(bad("an immediate"));
            }
            immediate(v, ik, o, name)
        }
        Opnd::High(v) => {
            if !modes.imm {
                return Err(bad("an immediate"));
            }
            let (f, r) = high16(v, o, name)?;
            immediate(&Val::Abs(f as i64), ik, o, name).map(|(s, _)| (s, r))
        }
    }
}

/// `@expr`: the 16 LSBs of the address (DP supplies the rest, reference §5.1). A constant
/// above 0xFFFF is truncated like gas does (golden quirk `ldi @0x12345`): the high bits are
/// DP's business, which the assembler cannot check.
fn direct(v: &Val) -> (Src, Option<RelocReq>) {
    match v {
        Val::Abs(a) => (Src::Direct(*a as u16), None),
        Val::Rel { base, off } => (Src::Direct(*off as u16), lo16(*base)),
        _ => (Src::Direct(0), None),
    }
}

/// The 16 high bits of an address for LDP/LDPK/LDHI/`^`: a relocatable value gives a
/// PARTMS8 relocation whose field holds `addend >> 16` (gas `md_apply_fix` HI16).
fn high16(v: &Val, o: &Op1, name: &str) -> MR<(u32, Option<RelocReq>)> {
    match v {
        Val::Abs(a) => Ok(((*a >> 16) as u32 & 0xFFFF, None)),
        Val::Rel { base, off } => {
            Ok(((*off >> 16) as u32 & 0xFFFF, Some(RelocReq { kind: RelocType::PARTMS8, base: *base })))
        }
        _ => Err(MErr { col: o.col, msg: format!("{name}: `^` needs an address or constant"), fit: 2 }),
    }
}

fn immediate(v: &Val, ik: ImmKind, o: &Op1, name: &str) -> MR<(Src, Option<RelocReq>)> {
    let err = |msg: String| MErr { col: o.col, msg: format!("{name}: {msg}"), fit: 2 };
    match ik {
        ImmKind::Float => {
            let d = match v {
                Val::Float(d) => d.clone(),
                Val::Abs(i) => fp::Decimal::from_i64(*i),
                _ => return Err(err(format!("the immediate must be a number, not {}", v.describe()))),
            };
            match fp::encode(&d, fp::SHORT) {
                Ok(e) => Ok((Src::FImm(short_to_f40(fp::short_word(e))), None)),
                Err(_) => Err(err(format!(
                    "cannot represent `{}` as a short float: its exponent must be -7..7 (|x| from 2^-7 up to 255.9375, or -256)",
                    o.text
                ))),
            }
        }
        _ => {
            let (a, reloc) = match v {
                Val::Abs(a) => (*a, None),
                Val::Rel { base, off } => (*off & 0xFFFF, lo16(*base)),
                Val::Float(_) => return Err(err("a floating-point immediate needs a float instruction".into())),
                _ => return Err(err(format!("expected an immediate, not {}", v.describe()))),
            };
            match ik {
                // gas accepts -32768..65535 for the signed 16-bit field and stores the bit
                // pattern (golden rows `ldiu 0x8000,ar1`, `ldiu 65535,ar1`; quirk
                // `ldi 40000,r0`): hex constants for a signed field are common TI usage.
                ImmKind::Signed => {
                    if !(-32768..=65535).contains(&a) {
                        return Err(err(format!("immediate {a} out of range -32768..65535 (16-bit field)")));
                    }
                    Ok((Src::Imm(sext16(a)), reloc))
                }
                ImmKind::Unsigned => {
                    if !(0..=65535).contains(&a) {
                        return Err(err(format!("immediate {a} out of range 0..65535 (unsigned 16-bit field)")));
                    }
                    Ok((Src::Imm(a as u32), reloc))
                }
                ImmKind::High => {
                    if !(0..=65535).contains(&a) {
                        return Err(err(format!("immediate {a} out of range 0..65535")));
                    }
                    Ok((Src::Imm((a as u32) << 16), reloc))
                }
                ImmKind::Float => unreachable!(),
            }
        }
    }
}

/// A 16-bit short-float word as the decoder reads it (reference §3.5).
fn short_to_f40(h: u16) -> c40_emulator::float::F40 {
    let e = ((h as i16) >> 12) as i8;
    if e == -8 {
        return c40_emulator::float::F40::ZERO;
    }
    c40_emulator::float::F40 { exp: e, man: ((h as u32) & 0x0FFF) << 20 }
}

#[allow(clippy::too_many_arguments)]
fn build_general(
    d: &'static InsnDef,
    name: &str,
    ik: ImmKind,
    sset: RegSet,
    dset: RegSet,
    modes: Modes,
    ops: &[Op1],
    mcol: u32,
) -> MR<Built> {
    let ok = |src, dst, reloc| Ok(Built { instr: Instr::Gen { op: d.op, src, dst }, reloc, warnings: vec![] });
    match (d.op, dset) {
        // LDPK/LDHI: the 16 high address bits; LDHI also has a destination.
        (Op::LDPK, _) | (Op::LDHI, _) => {
            let want = if d.op == Op::LDPK { 1 } else { 2 };
            if ops.len() != want {
                return Err(count_err(name, if want == 1 { "one operand" } else { "`imm, dst`" }, mcol));
            }
            let (field, reloc) = hi_operand(&ops[0], name)?;
            let dst = if d.op == Op::LDPK { num::DP } else { want_reg(&ops[1], dset, name, "destination")? };
            let src = if d.op == Op::LDHI { Src::Imm(field << 16) } else { Src::Imm(field) };
            ok(src, dst, reloc)
        }
        (_, RegSet::Fixed(f)) => {
            // RPTS src (dst = RC).
            if ops.len() != 1 {
                return Err(count_err(name, "one operand", mcol));
            }
            let (src, reloc) = gen_src(&ops[0], ik, sset, modes, name)?;
            ok(src, f, reloc)
        }
        (_, RegSet::None) => {
            // NOP [src], IACK src.
            if ops.is_empty() && modes.reg {
                return ok(Src::Reg(0), 0, None);
            }
            if ops.len() != 1 {
                return Err(count_err(name, if modes.reg { "at most one operand" } else { "one operand" }, mcol));
            }
            let (src, reloc) = gen_src(&ops[0], ik, sset, modes, name)?;
            ok(src, 0, reloc)
        }
        _ => {
            let v = if d.op == Op::LDA { (ops.len() == 2).then(|| ops.iter().collect::<Vec<_>>()) } else { fill(ops, 2) };
            let Some(v) = v else {
                return Err(count_err(name, "`src, dst`", mcol));
            };
            let dst = want_reg(v[1], dset, name, "destination")?;
            let (src, reloc) = gen_src(v[0], ik, sset, modes, name)?;
            if d.op == Op::LDA && src == Src::Reg(dst) {
                // gas: "Source and destination register should not be equal" (golden quirk
                // `lda ar0,ar0`); binutils AY class note "Q and Y should never be the same".
                return Err(MErr {
                    col: v[0].col,
                    msg: "LDA: source and destination must be different registers".into(),
                    fit: 2,
                });
            }
            ok(src, dst, reloc)
        }
    }
}

/// LDP/LDPK/LDHI operand: the DP value / high half itself when constant (0..65535; gas takes
/// it verbatim, golden README "Surprises" 3), or the high 16 bits of a relocatable address
/// (PARTMS8).
fn hi_operand(o: &Op1, name: &str) -> MR<(u32, Option<RelocReq>)> {
    let v = match &o.o {
        Opnd::Val(v) | Opnd::Direct(v) | Opnd::Imm(v) => v,
        Opnd::High(v) => return high16(v, o, name),
        _ => {
            return Err(MErr { col: o.col, msg: format!("{name} needs a constant or an address, not `{}`", o.text), fit: 2 })
        }
    };
    match v {
        Val::Abs(a) if (0..=0xFFFF).contains(a) => Ok((*a as u32, None)),
        Val::Abs(a) => Err(MErr {
            col: o.col,
            msg: format!(
                "{name}: value {a:#x} does not fit 16 bits; a constant operand is the 16-bit value itself \
                 (write {:#x} for the page of address {a:#x}, or use a symbol)",
                *a >> 16
            ),
            fit: 2,
        }),
        Val::Rel { base, off } => {
            Ok(((*off >> 16) as u32 & 0xFFFF, Some(RelocReq { kind: RelocType::PARTMS8, base: *base })))
        }
        _ => Err(MErr { col: o.col, msg: format!("{name} needs a constant or an address, not {}", v.describe()), fit: 2 }),
    }
}

/// `LDP addr[, DP]` = `LDIU hi16, DP` (reference §4.2, binutils `ldp` "synonym for ldiu #,dp").
fn build_ldp(ops: &[Op1], mcol: u32, _cx: &Ctx) -> MR<Built> {
    if ops.is_empty() || ops.len() > 2 {
        return Err(count_err("LDP", "one operand (an address or a 16-bit DP value)", mcol));
    }
    if ops.len() == 2 && ops[1].o != Opnd::Reg(num::DP) {
        return Err(MErr { col: ops[1].col, msg: "LDP: the destination can only be DP".into(), fit: 2 });
    }
    let (field, reloc) = hi_operand(&ops[0], "LDP")?;
    let row = TABLE.iter().find(|d| d.op == Op::LDIcond).map(|d| d.op).unwrap_or(Op::LDIcond);
    Ok(Built {
        instr: Instr::CondLoad { op: row, cond: Cond::U, src: Src::Imm(sext16(field as i64)), dst: num::DP },
        reloc,
        warnings: vec![],
    })
}

/// Memory destination of a store: `@dir`, `*ind` or a bare relocatable symbol.
fn mem_operand(o: &Op1, name: &str) -> MR<(Src, Option<RelocReq>)> {
    match &o.o {
        Opnd::Ind(i) => Ok((Src::Ind(*i), None)),
        Opnd::Direct(v) => Ok(direct(v)),
        Opnd::Val(Val::Rel { base, off }) => Ok((Src::Direct(*off as u16), lo16(*base))),
        _ => Err(MErr {
            col: o.col,
            msg: format!("{name}: the destination must be @direct or *indirect memory, not `{}`", o.text),
            fit: 2,
        }),
    }
}

fn build_store(d: &'static InsnDef, name: &str, sset: RegSet, ops: &[Op1], mcol: u32) -> MR<Built> {
    if ops.len() != 2 {
        return Err(count_err(name, "`src, dst`", mcol));
    }
    let src = match ops[0].o {
        Opnd::Val(Val::Abs(_)) | Opnd::Imm(_) if d.op == Op::STI => {
            // STI imm, mem is STIK: let that candidate report.
            return Err(MErr { col: ops[0].col, msg: String::new(), fit: 0 });
        }
        _ => want_reg(&ops[0], sset, name, "source")?,
    };
    let (dst, reloc) = mem_operand(&ops[1], name)?;
    Ok(Built { instr: Instr::Store { op: d.op, src, dst }, reloc, warnings: vec![] })
}

fn build_storeimm(_d: &'static InsnDef, name: &str, ops: &[Op1], mcol: u32) -> MR<Built> {
    if ops.len() != 2 {
        return Err(count_err(name, "`imm, dst`", mcol));
    }
    let imm = match &ops[0].o {
        Opnd::Val(Val::Abs(v)) | Opnd::Imm(Val::Abs(v)) => *v,
        _ => {
            return Err(MErr {
                col: ops[0].col,
                msg: format!("{name}: the source must be a register or a constant -16..15 (STIK)"),
                fit: 2,
            })
        }
    };
    if !(-16..=15).contains(&imm) {
        return Err(MErr {
            col: ops[0].col,
            msg: format!("{name}: immediate {imm} out of range -16..15 (STIK stores a 5-bit signed value)"),
            fit: 2,
        });
    }
    let (dst, reloc) = mem_operand(&ops[1], name)?;
    Ok(Built { instr: Instr::StoreImm { imm: imm as i32 as u32, dst }, reloc, warnings: vec![] })
}

/// A PC-relative target (reference §4.5, golden README "Surprises" 1–2): a constant is the
/// raw displacement field; a label/`$` expression in this section gives the displacement to
/// it; anything else (another section, an external) a PCR24/PCRWORD relocation with the
/// field holding `offset − (addr + base)` (README "COFF format facts").
fn branch_target(o: &Op1, bits: u32, delayed: bool, cx: &Ctx, name: &str) -> MR<(Target, Option<RelocReq>)> {
    let pcb: u32 = if delayed { 3 } else { 1 };
    let base_addr = cx.addr.wrapping_add(pcb);
    let mask = (1u64 << bits) - 1;
    let sext = |v: u64| -> i64 { ((v << (64 - bits)) as i64) >> (64 - bits) };
    let v = match &o.o {
        Opnd::Val(v) | Opnd::Direct(v) | Opnd::Imm(v) => v,
        _ => return Err(MErr { col: o.col, msg: format!("{name}: expected a label, `$±n` or a displacement, not `{}`", o.text), fit: 2 }),
    };
    let max_raw: i64 = if bits == 24 { (1 << 24) - 1 } else { (1 << 15) - 1 };
    let min_raw: i64 = -(1 << (bits - 1));
    match v {
        Val::Abs(d) => {
            if !(min_raw..=max_raw).contains(d) {
                return Err(MErr {
                    col: o.col,
                    msg: format!(
                        "{name}: constant displacement {d} out of range {min_raw}..{max_raw} (a constant operand is the \
                         raw {bits}-bit displacement; use a label or `$+n` for a target address)"
                    ),
                    fit: 2,
                });
            }
            let disp = sext(*d as u64 & mask);
            Ok((Target::Abs(base_addr.wrapping_add(disp as u32)), None))
        }
        Val::Rel { base: Base::Sect(s), off } if *s == cx.sect => {
            let disp = *off - base_addr as i64;
            if disp < min_raw || disp > (1 << (bits - 1)) - 1 {
                return Err(MErr {
                    col: o.col,
                    msg: format!("{name}: target is {disp} words away, outside the {bits}-bit displacement"),
                    fit: 2,
                });
            }
            Ok((Target::Abs(*off as u32), None))
        }
        Val::Rel { base, off } => {
            let field = (*off - base_addr as i64) as u64 & mask;
            let kind = if bits == 24 { RelocType::PCR24 } else { RelocType::PCRWORD };
            Ok((Target::Abs(base_addr.wrapping_add(sext(field) as u32)), Some(RelocReq { kind, base: *base })))
        }
        _ => Err(MErr { col: o.col, msg: format!("{name}: expected a label, `$±n` or a displacement, not {}", v.describe()), fit: 2 }),
    }
}

// --- 3-operand ---------------------------------------------------------------------------

#[derive(Clone, Copy, Debug)]
enum TOp {
    Reg(u8),
    Ind(Ind),
    Imm(i64),
}

fn short_ok(i: &Ind) -> bool {
    i.mode >= 8 || i.disp == 1
}

fn t2_ind(i: &Ind) -> Option<Ind> {
    match i.mode {
        0 if i.disp <= 31 => Some(*i),
        0x18 => Some(Ind { mode: 0, ar: i.ar, disp: 0 }),
        _ => None,
    }
}

/// `OP3 src2, src1[, dst]` (reference §4.3): type 1 when both sources are registers or
/// short-form indirects, else the C4x type 2 (8-bit signed immediate, `*+ARn(0..31)`).
fn build_triadic(d: &'static InsnDef, name: &str, ops: &[Op1], mcol: u32) -> MR<Built> {
    let Class::Triadic { float, dst: has_dst, .. } = d.class else {
        return Err(MErr { col: mcol, msg: "internal: not a triadic row".into(), fit: 0 });
    };
    let set = if float { RegSet::Ext } else { RegSet::Any };
    let v: Vec<&Op1> = if has_dst {
        match fill(ops, 3) {
            Some(v) => v,
            None => return Err(count_err(name, "`src2, src1, dst`", mcol)),
        }
    } else {
        if ops.len() != 2 {
            return Err(count_err(name, "`src2, src1` (no destination)", mcol));
        }
        ops.iter().collect()
    };
    let dst = if has_dst { want_reg(v[2], set, name, "destination")? } else { 0 };
    let conv = |o: &Op1| -> MR<TOp> {
        match &o.o {
            Opnd::Reg(r) if set.allows(*r) => Ok(TOp::Reg(*r)),
            Opnd::Reg(_) | Opnd::XReg(_) => {
                Err(MErr { col: o.col, msg: format!("{name}: `{}` is not allowed (expected {})", o.text, set_desc(set)), fit: 2 })
            }
            Opnd::Ind(i) => Ok(TOp::Ind(*i)),
            Opnd::Val(Val::Abs(a)) | Opnd::Imm(Val::Abs(a)) if !float => Ok(TOp::Imm(*a)),
            _ if float => Err(MErr {
                col: o.col,
                msg: format!("{name}: operands must be R0–R11 or indirect (float 3-operand forms have no immediate)"),
                fit: 2,
            }),
            _ => Err(MErr {
                col: o.col,
                msg: format!("{name}: operands must be registers, indirect or an 8-bit constant, not `{}`", o.text),
                fit: 2,
            }),
        }
    };
    let a = conv(v[0])?; // src2 (bits 7-0)
    let b = conv(v[1])?; // src1 (bits 15-8)
    let t1 = |x: &TOp| match x {
        TOp::Reg(r) => Some(Src::Reg(*r)),
        TOp::Ind(i) if short_ok(i) => Some(Src::Ind(*i)),
        _ => None,
    };
    if let (Some(s2), Some(s1)) = (t1(&a), t1(&b)) {
        return Ok(Built { instr: Instr::Tri { op: d.op, src1: s1, src2: s2, dst, type2: false }, reloc: None, warnings: vec![] });
    }
    // Type 2 (C4x). Allowed (src1, src2): (reg, imm), (reg, ind), (ind, imm), (ind, ind);
    // float ops only with an indirect src2.
    let try2 = |src1: &TOp, src2: &TOp| -> Option<(Src, Src)> {
        let s1 = match src1 {
            TOp::Reg(r) => Src::Reg(*r),
            TOp::Ind(i) => Src::Ind(t2_ind(i)?),
            TOp::Imm(_) => return None,
        };
        let s2 = match src2 {
            TOp::Imm(v) if !float && (-128..=127).contains(v) => Src::Imm(*v as i32 as u32),
            TOp::Ind(i) => Src::Ind(t2_ind(i)?),
            _ => return None,
        };
        Some((s1, s2))
    };
    let pair = try2(&b, &a).or_else(|| if tri_commutative(d.op) { try2(&a, &b) } else { None });
    if let Some((s1, s2)) = pair {
        return Ok(Built { instr: Instr::Tri { op: d.op, src1: s1, src2: s2, dst, type2: true }, reloc: None, warnings: vec![] });
    }
    // Explain why.
    for (x, o) in [(&a, v[0]), (&b, v[1])] {
        match x {
            TOp::Imm(val) if !(-128..=127).contains(val) => {
                return Err(MErr {
                    col: o.col,
                    msg: format!("{name}: immediate {val} out of range -128..127 (8-bit signed field of the 3-operand form)"),
                    fit: 2,
                })
            }
            TOp::Ind(i) if !short_ok(i) && t2_ind(i).is_none() => {
                return Err(MErr {
                    col: o.col,
                    msg: format!(
                        "{name}: `{}` is not encodable in a 3-operand instruction (allowed: *ARn, displacement 1/IR0/IR1 \
                         with any update, or *+ARn(0..31))",
                        o.text
                    ),
                    fit: 2,
                })
            }
            _ => {}
        }
    }
    Err(MErr {
        col: v[0].col,
        msg: format!(
            "{name}: this operand combination has no encoding (with an immediate or *+ARn(d>1) the other source must be \
             a register or *+ARn(d){}; the immediate must come first)",
            if tri_commutative(d.op) { "" } else { ", and for this non-commutative operation the displacement form must be the first operand" }
        ),
        fit: 2,
    })
}

// --- parallel ----------------------------------------------------------------------------

/// One half of a parallel pair.
pub struct Half<'a> {
    pub m: &'a str,
    pub col: u32,
    pub ops: &'a [Op1],
}

fn r7(o: &Op1, name: &str, what: &str) -> MR<u8> {
    match o.o {
        Opnd::Reg(r) if r < 8 => Ok(r),
        _ => Err(MErr {
            col: o.col,
            msg: format!("{name}: the {what} must be R0–R7 in a parallel instruction, not `{}`", o.text),
            fit: 2,
        }),
    }
}

fn par_ind(o: &Op1, name: &str) -> MR<Ind> {
    match &o.o {
        Opnd::Ind(i) if short_ok(i) => Ok(*i),
        Opnd::Ind(_) => Err(MErr {
            col: o.col,
            msg: format!(
                "{name}: `{}`: parallel instructions allow only *ARn or displacement 1, IR0 or IR1 (golden quirk \
                 `ldi *+ar0(2),r0 || sti …`)",
                o.text
            ),
            fit: 2,
        }),
        _ => Err(MErr {
            col: o.col,
            msg: format!(
                "{name}: expected an indirect operand (*ARn…) here, not `{}` (register sources in parallel pairs are a \
                 C3x-only enhancement)",
                o.text
            ),
            fit: 2,
        }),
    }
}

fn psrc(o: &Op1, name: &str) -> MR<PSrc> {
    match o.o {
        Opnd::Reg(_) => r7(o, name, "source").map(PSrc::Reg),
        _ => par_ind(o, name).map(PSrc::Ind),
    }
}

/// Split `LDF1`/`STI2` style names: (base, 0 | 1 | 2).
fn ls_name(up: &str) -> Option<(&str, u8)> {
    for base in ["LDF", "LDI", "STF", "STI"] {
        if up == base {
            return Some((base, 0));
        }
        if let Some(s) = up.strip_prefix(base) {
            if s == "1" {
                return Some((base, 1));
            }
            if s == "2" {
                return Some((base, 2));
            }
        }
    }
    None
}

/// Assemble a parallel pair `a || b` (reference §4.4; operand orders as binutils'
/// P, Q, QC, LL, LS and M classes).
pub fn build_parallel(a: &Half, b: &Half, _cx: &Ctx) -> MR<Built> {
    let ua = a.m.to_ascii_uppercase();
    let ub = b.m.to_ascii_uppercase();
    let pair_name = format!("{} || {}", ua, ub);
    // LDx || LDx and STx || STx, with the x1/x2 order aliases.
    if let (Some((ba, na)), Some((bb, nb))) = (ls_name(&ua), ls_name(&ub)) {
        if ba == bb {
            let swap = match (na, nb) {
                (0, 0) | (2, 1) => false,
                (1, 2) => true,
                _ => {
                    return Err(MErr {
                        col: a.col,
                        msg: format!("{pair_name}: write the order suffixes as {ba}1 || {ba}2 or {ba}2 || {ba}1"),
                        fit: 0,
                    })
                }
            };
            let (first, second) = if swap { (b, a) } else { (a, b) };
            let op = match ba {
                "LDF" => Op::LDF,
                "LDI" => Op::LDI,
                "STF" => Op::STF,
                _ => Op::STI,
            };
            if first.ops.len() != 2 || second.ops.len() != 2 {
                let h = if first.ops.len() != 2 { first } else { second };
                return Err(count_err(&pair_name, "two operands in each half", h.col));
            }
            if ba.starts_with("LD") {
                let src_a = par_ind(&first.ops[0], &pair_name)?;
                let dst_a = r7(&first.ops[1], &pair_name, "destination")?;
                let src_b = par_ind(&second.ops[0], &pair_name)?;
                let dst_b = r7(&second.ops[1], &pair_name, "destination")?;
                let mut warnings = vec![];
                if dst_a == dst_b {
                    warnings.push((
                        second.ops[1].col,
                        "both loads write the same register; one result is lost".to_string(),
                    ));
                }
                return Ok(Built { instr: Instr::ParLoad { op, src_a, dst_a, src_b, dst_b }, reloc: None, warnings });
            }
            let src_a = r7(&first.ops[0], &pair_name, "source")?;
            let dst_a = par_ind(&first.ops[1], &pair_name)?;
            let src_b = r7(&second.ops[0], &pair_name, "source")?;
            let dst_b = par_ind(&second.ops[1], &pair_name)?;
            return Ok(Built { instr: Instr::ParStore2 { op, src_a, dst_a, src_b, dst_b }, reloc: None, warnings: vec![] });
        }
    }
    // op || STx (either order).
    let is_st = |u: &str| u == "STF" || u == "STI";
    if is_st(&ua) != is_st(&ub) {
        let (oph, sth, ust) = if is_st(&ub) { (a, b, &ub) } else { (b, a, &ua) };
        return build_par_store(oph, sth, ust, &pair_name);
    }
    // MPYx3 || ADDx3/SUBx3 (either order).
    let mpy = |u: &str| matches!(u, "MPYF3" | "MPYF" | "MPYI3" | "MPYI");
    if mpy(&ua) != mpy(&ub) {
        let (mh, ah) = if mpy(&ua) { (a, b) } else { (b, a) };
        return build_par_mpy(mh, ah, &pair_name);
    }
    Err(MErr {
        col: a.col,
        msg: format!(
            "`{pair_name}` is not a parallel instruction (pairs: LDx||LDx, STx||STx, op||STF/STI, MPYx3||ADDx3/SUBx3)"
        ),
        fit: 0,
    })
}

fn build_par_store(oph: &Half, sth: &Half, ust: &str, pair: &str) -> MR<Built> {
    let st_op = if ust == "STF" { Op::STF } else { Op::STI };
    let uo = oph.m.to_ascii_uppercase();
    let row = TABLE.iter().find(|d| match d.class {
        Class::ParStore { st, src1, .. } => {
            st == st_op && (d.mnemonic == uo || (src1 && d.mnemonic.strip_suffix('3') == Some(uo.as_str())))
        }
        _ => false,
    });
    let Some(d) = row else {
        let other = TABLE.iter().any(|d| matches!(d.class, Class::ParStore { .. }) && (d.mnemonic == uo || d.mnemonic.strip_suffix('3') == Some(uo.as_str())));
        return Err(MErr {
            col: oph.col,
            msg: if other {
                format!("{pair}: {uo} pairs with {} , not {ust}", if ust == "STF" { "STI" } else { "STF" })
            } else {
                format!("{pair}: {uo} has no parallel-store form")
            },
            fit: 0,
        });
    };
    let Class::ParStore { src1: has1, commutative, .. } = d.class else { unreachable!() };
    if sth.ops.len() != 2 {
        return Err(count_err(pair, &format!("`{ust} Rn, *ARn` as the store half"), sth.col));
    }
    let src3 = r7(&sth.ops[0], pair, "store source")?;
    let dst2 = par_ind(&sth.ops[1], pair)?;
    let (src1, src2, dst1) = if !has1 {
        if oph.ops.len() != 2 {
            return Err(count_err(pair, &format!("`{uo} *ARn, Rn`"), oph.col));
        }
        (None, par_ind(&oph.ops[0], pair)?, r7(&oph.ops[1], pair, "destination")?)
    } else {
        let Some(v) = fill(oph.ops, 3) else {
            return Err(count_err(pair, &format!("`{uo} src2, src1, dst`"), oph.col));
        };
        let dst1 = r7(v[2], pair, "destination")?;
        // Q: `op Rk, *ind, Rd` (binutils "K,i;L"); QC also `op *ind, Rk, Rd` ("i;K;L").
        match (&v[0].o, &v[1].o) {
            (Opnd::Reg(_), _) => (Some(r7(v[0], pair, "register source")?), par_ind(v[1], pair)?, dst1),
            (Opnd::Ind(_), Opnd::Reg(_)) if commutative => {
                (Some(r7(v[1], pair, "register source")?), par_ind(v[0], pair)?, dst1)
            }
            (Opnd::Ind(_), Opnd::Reg(_)) => {
                return Err(MErr {
                    col: v[0].col,
                    msg: format!("{pair}: {uo} is not commutative: write the register first (`{uo} Rk, *ARn, Rd`)"),
                    fit: 2,
                })
            }
            _ => {
                return Err(MErr {
                    col: v[0].col,
                    msg: format!("{pair}: {uo} needs one register (R0–R7) and one indirect source"),
                    fit: 2,
                })
            }
        }
    };
    Ok(Built {
        instr: Instr::ParStore { op: d.op, src1, src2, dst1, st_op, src3, dst2 },
        reloc: None,
        warnings: vec![],
    })
}

fn build_par_mpy(mh: &Half, ah: &Half, pair: &str) -> MR<Built> {
    let um = mh.m.to_ascii_uppercase();
    let ua = ah.m.to_ascii_uppercase();
    let float = um.starts_with("MPYF");
    let (op, add_op) = match (float, ua.trim_end_matches('3')) {
        (true, "ADDF") => (Op::MPYF3, Op::ADDF3),
        (true, "SUBF") => (Op::MPYF3, Op::SUBF3),
        (false, "ADDI") => (Op::MPYI3, Op::ADDI3),
        (false, "SUBI") => (Op::MPYI3, Op::SUBI3),
        _ => {
            return Err(MErr {
                col: ah.col,
                msg: format!("{pair}: {um} pairs with {}", if float { "ADDF3 or SUBF3" } else { "ADDI3 or SUBI3" }),
                fit: 0,
            })
        }
    };
    let Some(mv) = fill(mh.ops, 3) else {
        return Err(count_err(pair, &format!("`{um} src, src, R0|R1`"), mh.col));
    };
    let Some(av) = fill(ah.ops, 3) else {
        return Err(count_err(pair, &format!("`{ua} src, src, R2|R3`"), ah.col));
    };
    let mut ma = psrc(mv[0], pair)?;
    let mut mb = psrc(mv[1], pair)?;
    let aa = psrc(av[0], pair)?;
    let ab = psrc(av[1], pair)?;
    let d1 = match mv[2].o {
        Opnd::Reg(r) if r <= 1 => r,
        _ => return Err(MErr { col: mv[2].col, msg: format!("{pair}: the multiply destination must be R0 or R1"), fit: 2 }),
    };
    let d2 = match av[2].o {
        Opnd::Reg(r) if r == 2 || r == 3 => r,
        _ => {
            return Err(MErr { col: av[2].col, msg: format!("{pair}: the add/subtract destination must be R2 or R3"), fit: 2 })
        }
    };
    // Multiplication commutes: binutils accepts `reg, ind` for the P=01/P=11 forms, which
    // the encoder knows as `ind, reg`.
    if let (PSrc::Reg(_), PSrc::Ind(_)) = (ma, mb) {
        std::mem::swap(&mut ma, &mut mb);
    }
    let ok = matches!(
        (ma, mb, aa, ab),
        (PSrc::Ind(_), PSrc::Ind(_), PSrc::Reg(_), PSrc::Reg(_))
            | (PSrc::Ind(_), PSrc::Reg(_), PSrc::Reg(_), PSrc::Ind(_))
            | (PSrc::Reg(_), PSrc::Reg(_), PSrc::Ind(_), PSrc::Ind(_))
            | (PSrc::Ind(_), PSrc::Reg(_), PSrc::Ind(_), PSrc::Reg(_))
    );
    if !ok {
        return Err(MErr {
            col: mv[0].col,
            msg: format!(
                "{pair}: the four sources must be two registers and two indirects in one of the forms \
                 mpy ind,ind || add reg,reg; mpy ind,reg || add reg,ind; mpy reg,reg || add ind,ind; \
                 mpy ind,reg || add ind,reg"
            ),
            fit: 2,
        });
    }
    Ok(Built { instr: Instr::ParMpy { op, add_op, ma, mb, aa, ab, d1, d2 }, reloc: None, warnings: vec![] })
}

/// Every condition alias (for the disassembly round-trip generator and docs).
pub fn all_condition_names() -> impl Iterator<Item = &'static str> {
    COND_ALIASES.iter().map(|(n, _)| *n)
}

/// The warning TI's assembler gives when two indirect operands of one instruction modify
/// the same AR (TMS320C3x User's Guide, §13.4.2 p. 13-24 and §13.4.3 p. 13-26: "both
/// addresses are correctly generated, but only the value created by the src1 [src3] field
/// is saved … The assembler issues a warning if you specify this condition"). `None` when
/// at most one of them modifies it: that update is then the one kept (no conflict).
pub fn ar_conflict(i: &Instr) -> Option<String> {
    let pair = |kept: Ind, lost: Ind, kept_name: &str| -> Option<String> {
        (kept.ar == lost.ar && kept.writes_ar() && lost.writes_ar()).then(|| {
            format!(
                "both indirect operands modify AR{}: both addresses use its old value and only the update of {kept_name} is kept",
                kept.ar
            )
        })
    };
    match *i {
        Instr::Tri { src1: Src::Ind(a), src2: Src::Ind(b), .. } => pair(a, b, "src1 (the second operand)"),
        Instr::ParStore { src2, dst2, .. } => pair(src2, dst2, "the first instruction's operand"),
        Instr::ParLoad { src_a, src_b, .. } => pair(src_b, src_a, "the second instruction's operand"),
        Instr::ParStore2 { dst_a, dst_b, .. } => {
            if dst_a == dst_b && !dst_a.writes_ar() {
                return Some("both stores write the same address; one value is lost".into());
            }
            pair(dst_b, dst_a, "the second instruction's operand")
        }
        Instr::ParMpy { ma, mb, aa, ab, .. } => {
            let inds: Vec<Ind> = [ma, mb, aa, ab]
                .iter()
                .filter_map(|p| match p {
                    PSrc::Ind(x) => Some(*x),
                    _ => None,
                })
                .collect();
            match inds[..] {
                [x, y] => pair(x, y, "src3 (the word's bits 15-8)"),
                _ => None,
            }
        }
        _ => None,
    }
}
