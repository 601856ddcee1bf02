//! Conditions: compares (CMPI/CMPF with the signed or unsigned condition), branches on a
//! condition with `&&`/`||`/`!` short-circuited, and a condition's 0/1 value (the doc of
//! [`super`]).

use super::*;

impl FnGen<'_> {
    /// A comparison's flags; returns the condition (for `l ? r` as written) to branch on.
    fn compare(&mut self, c: COp, l: &TExpr, r: &TExpr) -> CG<&'static str> {
        let k = kind_of(&l.ty);
        let unsigned = l.ty.is_unsigned();
        let ins = if k == K::Float { "CMPF" } else { "CMPI" };
        if self.is_leaf(r) {
            let v = self.value(l)?;
            let s = self.leaf(r, Imm::Signed)?;
            let rr = self.r(v)?;
            self.e(ins, format!("{s},{rr}"));
            self.regs.free(v);
            return Ok(cond_name(c, unsigned));
        }
        if self.is_leaf(l) {
            let v = self.value(r)?;
            let s = self.leaf(l, Imm::Signed)?;
            let rr = self.r(v)?;
            self.e(ins, format!("{s},{rr}"));
            self.regs.free(v);
            return Ok(cond_name(c.swap(), unsigned));
        }
        let (va, vb) = self.two_values(l, r)?;
        let rb = self.r(vb)?;
        let ra = self.r(va)?;
        self.e(ins, format!("{rb},{ra}"));
        self.regs.free(va);
        self.regs.free(vb);
        Ok(cond_name(c, unsigned))
    }

    /// Jump to `label` when `e` is true (`when`) or false (`!when`). No register may be
    /// live across the jump (callers spill first inside expressions).
    pub(super) fn branch(&mut self, e: &TExpr, label: &str, when: bool) -> CG<()> {
        match &e.kind {
            TE::Int(c) => {
                if (*c != 0) == when {
                    self.e("B", label);
                }
            }
            TE::Unary(UOp::LogNot, x) => self.branch(x, label, !when)?,
            TE::LogAnd(a, b) => {
                if when {
                    let skip = self.fs.label();
                    self.branch(a, &skip, false)?;
                    self.branch(b, label, true)?;
                    self.label(&skip);
                } else {
                    self.branch(a, label, false)?;
                    self.branch(b, label, false)?;
                }
            }
            TE::LogOr(a, b) => {
                if when {
                    self.branch(a, label, true)?;
                    self.branch(b, label, true)?;
                } else {
                    let skip = self.fs.label();
                    self.branch(a, &skip, true)?;
                    self.branch(b, label, false)?;
                    self.label(&skip);
                }
            }
            TE::Cmp(c, l, r) => {
                let c = if when { *c } else { c.negate() };
                let cond = self.compare(c, l, r)?;
                self.e(&format!("B{cond}"), label);
            }
            _ => {
                let v = self.value(e)?;
                let rr = self.r(v)?;
                if self.regs.kind(v) == K::Float {
                    self.e("CMPF", format!("0.0,{rr}"));
                } else {
                    self.e("CMPI", format!("0,{rr}"));
                }
                self.regs.free(v);
                self.e(if when { "BNE" } else { "BEQ" }, label);
            }
        }
        Ok(())
    }

    /// 0 or 1 from a comparison or logical operator.
    pub(super) fn bool_value(&mut self, e: &TExpr) -> CG<V> {
        match &e.kind {
            TE::Cmp(c, l, r) => {
                let cond = self.compare(*c, l, r)?;
                let v = self.alloc(K::Int)?;
                let rr = self.r(v)?;
                let neg = negate_cond(cond);
                // LDIcond does not change the flags, so both loads see the compare.
                self.e(&format!("LDI{cond}"), format!("1,{rr}"));
                self.e(&format!("LDI{neg}"), format!("0,{rr}"));
                Ok(v)
            }
            TE::Unary(UOp::LogNot, x) if !matches!(x.kind, TE::LogAnd(..) | TE::LogOr(..)) => {
                if let TE::Cmp(c, l, r) = &x.kind {
                    let n = TExpr { kind: TE::Cmp(c.negate(), l.clone(), r.clone()), ..(**x).clone() };
                    return self.bool_value(&n);
                }
                let v = self.value(x)?;
                let rr = self.r(v)?;
                if self.regs.kind(v) == K::Float {
                    self.e("CMPF", format!("0.0,{rr}"));
                } else {
                    self.e("CMPI", format!("0,{rr}"));
                }
                self.regs.set_kind(v, K::Int);
                self.e("LDIEQ", format!("1,{rr}"));
                self.e("LDINE", format!("0,{rr}"));
                Ok(v)
            }
            _ => {
                self.regs.spill_all(&mut self.out);
                let (lf, lend) = (self.fs.label(), self.fs.label());
                self.branch(e, &lf, false)?;
                let v = self.regs.claim(0, K::Int);
                self.e("LDI", "1,R0");
                self.e("B", &lend);
                self.label(&lf);
                self.e("LDI", "0,R0");
                self.label(&lend);
                Ok(v)
            }
        }
    }
}

fn negate_cond(c: &str) -> &'static str {
    match c {
        "EQ" => "NE",
        "NE" => "EQ",
        "LT" => "GE",
        "GE" => "LT",
        "LE" => "GT",
        "GT" => "LE",
        "LO" => "HS",
        "HS" => "LO",
        "LS" => "HI",
        _ => "LS",
    }
}
