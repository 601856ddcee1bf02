//! Leaves: operands used straight from memory or as immediates (`@_x`, `*-FP(2)`, short
//! immediates, the constant table), lvalue addresses, and the Sethi–Ullman-style weight
//! that orders a binary operator's operands (reference §3, TI cl30's operand forms).

use super::*;

impl FnGen<'_> {
    pub(super) fn int_src(&mut self, v: u32, imm: Imm) -> String {
        if fits(v, imm) {
            int_text(v, imm)
        } else {
            self.fs.consts.operand(Entry::Int(v))
        }
    }

    fn float_src(&mut self, w: u32) -> String {
        if is_short(w) {
            float_text(w)
        } else {
            self.fs.consts.operand(Entry::Float(w))
        }
    }

    /// Classify an lvalue's address without emitting code, except that a computed
    /// address is evaluated (to a value).
    pub(super) fn lv(&mut self, e: &TExpr) -> CG<Lv> {
        Ok(match &e.kind {
            TE::Var(Place::Global(s)) => Lv::Text(format!("@{s}")),
            TE::Var(Place::Frame(d)) => self.frame_lv(*d),
            TE::Deref(p) => match self.addr_form(p, false) {
                Some(l) => l,
                None => Lv::Computed(self.value(p)?),
            },
            _ => return Err("not an lvalue".into()),
        })
    }

    pub(super) fn frame_lv(&self, d: i32) -> Lv {
        if (-255..=255).contains(&d) {
            Lv::Text(fp_text(d))
        } else {
            Lv::FarFrame(d)
        }
    }

    /// A constant-table operand; `dry` only asks whether one would do (no entry made).
    fn cop(&mut self, e: Entry, dry: bool) -> String {
        if dry {
            String::new()
        } else {
            self.fs.consts.operand(e)
        }
    }

    /// Addresses that need no value register (`dry`: classify only, add no constant).
    pub(super) fn addr_form(&mut self, p: &TExpr, dry: bool) -> Option<Lv> {
        match &p.kind {
            TE::Addr(Place::Global(s), off) => Some(Lv::Text(if *off == 0 { format!("@{s}") } else if *off > 0 { format!("@{s}+{off}") } else { format!("@{s}-{}", -off) })),
            TE::Addr(Place::Frame(d), off) => Some(self.frame_lv(d.wrapping_add(*off))),
            TE::Int(v) => Some(Lv::Ar(self.cop(Entry::Int(*v), dry), None)),
            TE::Var(_) => self.simple_src(p, dry).map(|s| Lv::Ar(s, None)),
            TE::Bin(op @ (BOp::Add | BOp::Sub), base, idx) if p.ty.is_ptr() => {
                let b = match &base.kind {
                    TE::Addr(Place::Global(s), off) => Some(self.cop(Entry::Addr(s.clone(), *off), dry)),
                    TE::Var(_) => self.simple_src(base, dry),
                    _ => None,
                }?;
                let i = self.simple_src(idx, dry)?;
                Some(Lv::Ar(b, Some((*op == BOp::Sub, i))))
            }
            _ => None,
        }
    }

    /// A source operand that needs no register at all: a scalar variable at a direct or
    /// small frame address, or an integer constant (`Imm::Signed` immediates).
    fn simple_src(&mut self, e: &TExpr, dry: bool) -> Option<String> {
        match &e.kind {
            TE::Var(Place::Global(s)) if e.ty.is_scalar() => Some(format!("@{s}")),
            TE::Var(Place::Frame(d)) if e.ty.is_scalar() && (-255..=255).contains(d) => Some(fp_text(*d)),
            TE::Int(v) if fits(*v, Imm::Signed) => Some(int_text(*v, Imm::Signed)),
            TE::Int(v) => Some(self.cop(Entry::Int(*v), dry)),
            _ => None,
        }
    }

    /// The operand text of an lvalue, emitting the AR0/IR0 load it needs (so use it in
    /// the very next instruction).
    pub(super) fn lv_operand(&mut self, l: &Lv) -> CG<String> {
        Ok(match l {
            Lv::Text(t) => t.clone(),
            Lv::FarFrame(d) => {
                self.e("LDI", format!("{},IR0", d.abs()));
                if *d >= 0 { "*+FP(IR0)".into() } else { "*-FP(IR0)".into() }
            }
            Lv::Ar(src, idx) => {
                self.e("LDI", format!("{src},AR0"));
                if let Some((sub, i)) = idx {
                    self.e(if *sub { "SUBI" } else { "ADDI" }, format!("{i},AR0"));
                }
                "*AR0".into()
            }
            Lv::Computed(v) => {
                let r = self.r(*v)?;
                self.e("LDI", format!("{r},AR0"));
                "*AR0".into()
            }
        })
    }

    /// Can `e` be a source operand without a register of its own?
    pub(super) fn is_leaf(&mut self, e: &TExpr) -> bool {
        match &e.kind {
            TE::Int(_) | TE::Float(_) | TE::FuncAddr(_) => true,
            TE::Addr(Place::Global(_), _) => true,
            TE::Var(_) => e.ty.is_scalar(),
            TE::Deref(p) => e.ty.is_scalar() && self.addr_form(p, true).is_some(),
            _ => false,
        }
    }

    /// The source operand of a leaf (see [`Self::is_leaf`]), for an instruction with
    /// integer immediates of class `imm`.
    pub(super) fn leaf(&mut self, e: &TExpr, imm: Imm) -> CG<String> {
        Ok(match &e.kind {
            TE::Int(v) => self.int_src(*v, imm),
            TE::Float(w) => self.float_src(*w),
            TE::FuncAddr(s) => self.fs.consts.operand(Entry::Addr(s.clone(), 0)),
            TE::Addr(Place::Global(s), off) => self.fs.consts.operand(Entry::Addr(s.clone(), *off)),
            TE::Var(_) | TE::Deref(_) => {
                let l = self.lv(e)?;
                if matches!(l, Lv::Computed(_)) {
                    return Err("leaf with a computed address".into());
                }
                self.lv_operand(&l)?
            }
            _ => return Err("not a leaf".into()),
        })
    }

    /// Registers an expression needs (Sethi–Ullman), calls counting as many.
    pub(super) fn weight(&mut self, e: &TExpr) -> u32 {
        if e.has_call() {
            return 100;
        }
        if self.is_leaf(e) {
            return 1;
        }
        match &e.kind {
            TE::Bin(_, a, b) | TE::Cmp(_, a, b) => {
                let (x, y) = (self.weight(a), self.weight(b));
                if x == y {
                    x + 1
                } else {
                    x.max(y)
                }
            }
            TE::Unary(_, a) | TE::Conv(_, a) | TE::Deref(a) => self.weight(a).max(2),
            _ => 2,
        }
    }
}
