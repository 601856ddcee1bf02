//! The 3-operand classes (type 1 and type 2 triadic forms).

use super::*;

#[derive(Clone, Copy, Debug)]
enum TOp {
    Reg(u8),
    Ind(Ind),
    Imm(i64),
}

pub(super) fn short_ok(i: &Ind) -> bool {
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
pub(super) fn build_triadic(d: &'static InsnDef, name: &str, ops: &[Op1], mcol: u32) -> MR<Built> {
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
