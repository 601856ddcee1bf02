//! Parallel pairs (`||`): load/store halves and the multiply-add pairs, and TI's warning
//! for two indirect operands that modify one AR.

use super::*;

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
