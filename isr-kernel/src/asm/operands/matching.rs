//! (mnemonic, operands) → [`Built`]: the ISA table rows a mnemonic may name (with its
//! condition), the operand count and per-row matching, the best error when none fits.

use super::*;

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

pub(super) type MR<T> = Result<T, MErr>;

/// What the matcher needs to know about the statement.
pub struct Ctx {
    /// Address (section offset) of the statement.
    pub addr: u32,
    /// Section the statement is in.
    pub sect: usize,
    /// Allow IDLE2 (C40 silicon rev ≥ 5, golden README: gas needs -mrev=5).
    pub idle2: bool,
}

pub(super) fn reg_name(r: u8) -> &'static str {
    REG_NAMES.get(r as usize).copied().unwrap_or("?")
}

pub(super) fn set_desc(s: RegSet) -> &'static str {
    match s {
        RegSet::Any => "any register",
        RegSet::Ext => "R0–R11",
        RegSet::Addr => "AR0–AR7, DP, IR0, IR1, BK or SP",
        RegSet::Fixed(_) | RegSet::None => "no register",
    }
}

pub(super) fn sext16(v: i64) -> u32 {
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
pub(super) fn tri_commutative(op: Op) -> bool {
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

pub(super) fn count_err(name: &str, want: &str, col: u32) -> MErr {
    MErr { col, msg: format!("{name} takes {want}"), fit: 0 }
}

/// Apply the optional-operand rule (module comment): `n` slots, operands `ops`; if one
/// short and the last is a register, repeat it.
pub(super) fn fill(ops: &[Op1], n: usize) -> Option<Vec<&Op1>> {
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

/// Every condition alias (for the disassembly round-trip generator and docs).
pub fn all_condition_names() -> impl Iterator<Item = &'static str> {
    COND_ALIASES.iter().map(|(n, _)| *n)
}
