//! Assignments: stores (truncating `STF` for floats), the value of an assignment used in
//! an expression, compound assignment and `++`/`--` (the doc of [`super`]).

use super::*;

impl FnGen<'_> {
    pub(super) fn assign(&mut self, lv: &TExpr, rhs: &TExpr, want: bool) -> CG<Option<V>> {
        let k = kind_of(&lv.ty);
        // A computed address and a value: the heavier first.
        let (addr, v) = match &lv.kind {
            TE::Deref(p) if self.addr_form(p, true).is_none() => {
                if self.weight(rhs) >= self.weight(p) {
                    let v = self.value(rhs)?;
                    let a = self.value(p)?;
                    (Lv::Computed(a), v)
                } else {
                    let a = self.value(p)?;
                    let v = self.value(rhs)?;
                    (Lv::Computed(a), v)
                }
            }
            _ => {
                let v = self.value(rhs)?;
                (self.lv(lv)?, v)
            }
        };
        self.store(v, &addr, k)?;
        if let Lv::Computed(a) = addr {
            self.regs.free(a);
        }
        self.finish(v, k, want)
    }

    fn store(&mut self, v: V, addr: &Lv, k: K) -> CG<()> {
        let r = self.r(v)?;
        let dst = self.lv_operand(addr)?;
        let r2 = self.r(v)?;
        debug_assert_eq!(r, r2);
        self.e(Self::st(k), format!("{r2},{dst}"));
        Ok(())
    }

    /// The value of an assignment expression: the stored single for floats.
    fn finish(&mut self, v: V, k: K, want: bool) -> CG<Option<V>> {
        if !want {
            self.regs.free(v);
            return Ok(None);
        }
        if k == K::Float {
            let r = self.r(v)?;
            self.e("ANDN", format!("0FFH,{r}"));
        }
        Ok(Some(v))
    }

    fn load_lv(&mut self, addr: &Lv, k: K) -> CG<V> {
        let v = self.alloc(k)?;
        let s = self.lv_operand(addr)?;
        let r = self.r(v)?;
        self.e(Self::ld(k), format!("{s},{r}"));
        Ok(v)
    }

    pub(super) fn op_assign(&mut self, op: BOp, lv: &TExpr, rhs: &TExpr, opty: &Type, want: bool) -> CG<Option<V>> {
        let lk = kind_of(&lv.ty);
        let ok = kind_of(opty);
        let addr = self.lv(lv)?;
        let needs_reg = !self.is_leaf(rhs) || matches!(op, BOp::Div | BOp::Mod) || (matches!(op, BOp::Shl | BOp::Shr) && rhs.int_const().is_none());
        let vr = if needs_reg { Some(self.value(rhs)?) } else { None };
        let mut v = self.load_lv(&addr, lk)?;
        if lk == K::Int && ok == K::Float {
            v = self.convert(v, Conv::IntToFloat { unsigned: lv.ty.is_unsigned() })?;
        }
        let unsigned = opty.is_unsigned();
        v = match (op, vr) {
            (BOp::Div | BOp::Mod, Some(vr)) => {
                let h = match (ok, op, unsigned) {
                    (K::Float, _, _) => "DIV_F40",
                    (_, BOp::Div, false) => "DIV_I40",
                    (_, BOp::Div, true) => "DIV_U40",
                    (_, _, false) => "MOD_I40",
                    _ => "MOD_U40",
                };
                self.helper(h, v, vr, ok)?
            }
            (BOp::Shl | BOp::Shr, vr) => {
                let ins = if unsigned { "LSH" } else { "ASH" };
                match vr {
                    Some(vr) => {
                        let rb = self.r(vr)?;
                        if op == BOp::Shr {
                            self.e("NEGI", rb);
                        }
                        let ra = self.r(v)?;
                        let rb = self.r(vr)?;
                        self.e(ins, format!("{rb},{ra}"));
                        self.regs.free(vr);
                    }
                    None => {
                        let n = rhs.int_const().unwrap_or(0) as i32;
                        let c = if op == BOp::Shr { n.wrapping_neg() } else { n };
                        let ra = self.r(v)?;
                        self.e(ins, format!("{c},{ra}"));
                    }
                }
                v
            }
            (_, vr) => {
                let (ins, imm, _) = match ok {
                    K::Float => match op {
                        BOp::Add => ("ADDF", Imm::Signed, true),
                        BOp::Sub => ("SUBF", Imm::Signed, false),
                        _ => ("MPYF", Imm::Signed, true),
                    },
                    K::Int => Self::int_op(op),
                };
                match vr {
                    Some(vr) => {
                        let rb = self.r(vr)?;
                        let ra = self.r(v)?;
                        let _ = rb;
                        let rb = self.r(vr)?;
                        self.e(ins, format!("{rb},{ra}"));
                        self.regs.free(vr);
                    }
                    None => {
                        let s = self.leaf(rhs, imm)?;
                        let ra = self.r(v)?;
                        self.e(ins, format!("{s},{ra}"));
                    }
                }
                v
            }
        };
        if ok == K::Float && lk == K::Int {
            v = self.convert(v, Conv::FloatToInt { unsigned: lv.ty.is_unsigned() })?;
        }
        self.store(v, &addr, lk)?;
        if let Lv::Computed(a) = addr {
            self.regs.free(a);
        }
        self.finish(v, lk, want)
    }

    pub(super) fn inc_dec(&mut self, lv: &TExpr, post: bool, delta: Delta, want: bool) -> CG<Option<V>> {
        let k = kind_of(&lv.ty);
        let addr = self.lv(lv)?;
        let v = self.load_lv(&addr, k)?;
        let (target, old) = if want && post {
            let t = self.alloc(k)?;
            let (rv, rt) = (self.r(v)?, self.r(t)?);
            self.e(Self::ld(k), format!("{rv},{rt}"));
            (t, Some(v))
        } else {
            (v, None)
        };
        let r = self.r(target)?;
        match delta {
            Delta::Int(d) if d >= 0 => {
                let s = self.int_src(d as u32, Imm::Signed);
                self.e("ADDI", format!("{s},{r}"));
            }
            Delta::Int(d) => {
                let s = self.int_src(d.wrapping_neg() as u32, Imm::Signed);
                self.e("SUBI", format!("{s},{r}"));
            }
            Delta::Float(up) => self.e(if up { "ADDF" } else { "SUBF" }, format!("1.0,{r}")),
        }
        self.store(target, &addr, k)?;
        if let Lv::Computed(a) = addr {
            self.regs.free(a);
        }
        match old {
            Some(o) => {
                self.regs.free(target);
                Ok(Some(o))
            }
            None => self.finish(target, k, want),
        }
    }
}
