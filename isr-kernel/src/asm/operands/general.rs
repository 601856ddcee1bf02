//! The operand fields of the general-form classes, LDP, the stores and the branches:
//! registers of a set, addressing modes, immediates of each kind, direct addresses,
//! branch targets, with the relocations they need.

use super::*;

pub(super) fn want_reg(o: &Op1, set: RegSet, name: &str, what: &str) -> MR<u8> {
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
pub(super) fn gen_src(o: &Op1, ik: ImmKind, set: RegSet, modes: Modes, name: &str) -> MR<(Src, Option<RelocReq>)> {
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
pub(super) fn build_general(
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
pub(super) fn build_ldp(ops: &[Op1], mcol: u32, _cx: &Ctx) -> MR<Built> {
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

pub(super) fn build_store(d: &'static InsnDef, name: &str, sset: RegSet, ops: &[Op1], mcol: u32) -> MR<Built> {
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

pub(super) fn build_storeimm(_d: &'static InsnDef, name: &str, ops: &[Op1], mcol: u32) -> MR<Built> {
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
pub(super) fn branch_target(o: &Op1, bits: u32, delayed: bool, cx: &Ctx, name: &str) -> MR<(Target, Option<RelocReq>)> {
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
