//! Expressions: values and decay, explicit conversions, lvalues, unary and binary
//! operators (pointer arithmetic scaled), assignments and calls.

use super::*;

impl Sema {
    // ------------------------------------------------------------------ expressions

    /// An expression whose value may be `void` (expression statements, `for` clauses).
    pub(super) fn rval_any(&mut self, e: &ast::Expr) -> PR<TExpr> {
        let t = self.expr(e)?;
        Ok(self.decay(t))
    }

    /// An expression used for its value.
    pub(super) fn rval(&mut self, e: &ast::Expr) -> PR<TExpr> {
        let t = self.rval_any(e)?;
        if t.ty.is_void() {
            return Err(Msg::error(e.loc, "a `void` expression has no value to use"));
        }
        Ok(t)
    }

    /// Arrays become pointers to their first element, functions pointers to themselves.
    fn decay(&mut self, t: TExpr) -> TExpr {
        match &t.ty.k {
            TK::Array(elem, _) => {
                let pt = Type::ptr((**elem).clone());
                match t.kind {
                    TE::Var(p) => mk(pt, TE::Addr(p, 0), t.loc),
                    TE::Deref(p) => mk(pt, p.kind, t.loc),
                    k => mk(pt, k, t.loc),
                }
            }
            TK::Func(_) => {
                let pt = Type::ptr(t.ty.unqual());
                match t.kind {
                    TE::Func(s) => mk(pt, TE::FuncAddr(s), t.loc),
                    TE::Deref(p) => mk(pt, p.kind, t.loc),
                    k => mk(pt, k, t.loc),
                }
            }
            _ => t,
        }
    }

    /// Convert a value (legality already checked) to `to`.
    pub(super) fn convert(&self, e: TExpr, to: &Type) -> TExpr {
        let to = to.unqual();
        let loc = e.loc;
        if to.is_void() {
            return TExpr { ty: to, ..e };
        }
        if to.is_float() {
            if e.ty.is_float() {
                return TExpr { ty: to, ..e };
            }
            let unsigned = e.ty.is_unsigned();
            return match e.kind {
                TE::Int(v) => mk(to, TE::Float(int_to_single(v, unsigned)), loc),
                _ => mk(to, TE::Conv(Conv::IntToFloat { unsigned }, Box::new(e)), loc),
            };
        }
        if e.ty.is_float() {
            let unsigned = to.is_unsigned() && to.is_int();
            return match e.kind {
                TE::Float(w) => mk(to, TE::Int(single_to_int(w, unsigned)), loc),
                _ => mk(to, TE::Conv(Conv::FloatToInt { unsigned }, Box::new(e)), loc),
            };
        }
        TExpr { ty: to, ..e }
    }

    /// Conversion as by assignment (C89 §3.3.16.1), with its constraints.
    pub(super) fn assign_conv(&mut self, e: TExpr, to: &Type, ctx: &str) -> PR<TExpr> {
        let from = e.ty.clone();
        if from.is_void() {
            return Err(Msg::error(e.loc, "a `void` expression has no value to use"));
        }
        if to.is_arith() && from.is_arith() {
            return Ok(self.convert(e, to));
        }
        if to.is_ptr() {
            if from.is_ptr() {
                let (a, b) = (to.pointee(), from.pointee());
                let ok = match (a, b) {
                    (Some(a), Some(b)) => a.is_void() || b.is_void() || a.unqual().compatible(&b.unqual()),
                    _ => false,
                };
                if !ok {
                    self.warn(e.loc, format!("{ctx} from `{from}` to `{to}`: incompatible pointer types{}", same_name_hint(&from, to)));
                }
                return Ok(self.convert(e, to));
            }
            if from.is_int() {
                if e.int_const() != Some(0) {
                    self.warn(e.loc, format!("{ctx} makes a pointer `{to}` from the integer `{from}` without a cast"));
                }
                return Ok(self.convert(e, to));
            }
        }
        if to.is_int() && from.is_ptr() {
            self.warn(e.loc, format!("{ctx} makes the integer `{to}` from the pointer `{from}` without a cast"));
            return Ok(self.convert(e, to));
        }
        Err(Msg::error(e.loc, format!("incompatible types in {ctx}: cannot convert `{from}` to `{to}`")))
    }

    /// Check and type one expression (C89 §3.3). One arm per expression kind, kept whole
    /// so the conversion rules of each read beside the others.
    pub(super) fn expr(&mut self, e: &ast::Expr) -> PR<TExpr> {
        let loc = e.loc;
        Ok(match &e.kind {
            ExprKind::Ident(n) => match self.lookup(n).cloned() {
                Some(Sym::Obj { ty, place }) => {
                    if let Place::Global(s) = &place {
                        self.referenced.insert(s.clone());
                    }
                    mk(ty, TE::Var(place), loc)
                }
                Some(Sym::Func { ty, sym }) => {
                    self.referenced.insert(sym.clone());
                    mk(ty, TE::Func(sym), loc)
                }
                Some(Sym::Enum(v)) => int_c(v, Type::int(), loc),
                Some(Sym::Typedef(_)) => return Err(Msg::error(loc, format!("`{n}` is a type name, not a value"))),
                Some(Sym::Tag(_)) | None => return Err(Msg::error(loc, format!("`{n}` is not declared"))),
            },
            ExprKind::Int { value, unsigned, decimal, .. } => {
                // C89 §3.1.3.2 with int = long = 32 bits: a decimal constant is int if it fits,
                // else unsigned long; octal/hex the same.
                let fits = *value <= i32::MAX as u64;
                let _ = decimal;
                let ty = if *unsigned || !fits { Type::uint() } else { Type::int() };
                int_c(*value as u32, ty, loc)
            }
            ExprKind::Float(t) => match float_literal(t) {
                Some(w) => mk(Type::new(TK::Float(true)), TE::Float(w), loc),
                None => return Err(Msg::error(loc, format!("floating constant `{t}` is out of the C40's float range (about ±3.4e38)"))),
            },
            ExprKind::Char(c) => int_c(*c, Type::int(), loc),
            ExprKind::Str(s) => {
                self.gen_names += 1;
                let sym = format!("STR{}", self.gen_names);
                let mut words: Vec<InitWord> = s.iter().map(|&c| InitWord::Word(c)).collect();
                words.push(InitWord::Word(0));
                let n = words.len() as u32;
                self.items.push(Item::Global(Global { sym: sym.clone(), size: n, local: true, init: Some(words), float: false, coff_type: 0, ty: None, loc }));
                mk(Type::new(TK::Array(Box::new(Type::new(TK::Int(IntKw::Char, true))), Some(n))), TE::Var(Place::Global(sym)), loc)
            }
            ExprKind::Unary(op, a) => self.unary(*op, a, loc)?,
            ExprKind::Binary(op, a, b) => self.binary(*op, a, b, loc)?,
            ExprKind::Assign(op, a, b) => self.assign(*op, a, b, loc)?,
            ExprKind::Cond(c, a, b) => {
                let c = self.condition(c)?;
                let a = self.rval_any(a)?;
                let b = self.rval_any(b)?;
                let ty = if a.ty.is_arith() && b.ty.is_arith() {
                    arith_result(&a.ty, &b.ty)
                } else if a.ty.is_void() && b.ty.is_void() {
                    Type::void()
                } else if a.ty.is_ptr() && (b.ty.is_ptr() || b.int_const() == Some(0)) {
                    a.ty.unqual()
                } else if b.ty.is_ptr() && a.int_const() == Some(0) {
                    b.ty.unqual()
                } else {
                    return Err(Msg::error(loc, format!("the two results of `?:` have incompatible types `{}` and `{}`", a.ty, b.ty)));
                };
                let a = self.convert(a, &ty);
                let b = self.convert(b, &ty);
                mk(ty, TE::Cond(Box::new(c), Box::new(a), Box::new(b)), loc)
            }
            ExprKind::Comma(a, b) => {
                let a = self.rval_any(a)?;
                let b = self.rval_any(b)?;
                mk(b.ty.clone(), TE::Comma(Box::new(a), Box::new(b)), loc)
            }
            ExprKind::Call(f, args) => self.call(f, args, loc)?,
            ExprKind::Index(a, i) => {
                let a = self.rval(a)?;
                let i = self.rval(i)?;
                let (p, i) = if a.ty.is_ptr() { (a, i) } else { (i, a) };
                if !p.ty.is_ptr() || !i.ty.is_int() {
                    return Err(Msg::error(loc, format!("subscript needs an array or pointer and an integer, not `{}` and `{}`", p.ty, i.ty)));
                }
                let sum = self.ptr_add(p, i, false, loc)?;
                self.deref(sum, loc)?
            }
            ExprKind::Cast(tn, a) => {
                let to = self.type_name(tn, loc)?;
                let v = self.rval_any(a)?;
                if to.is_void() {
                    return Ok(TExpr { ty: Type::void(), ..v });
                }
                if v.ty.is_void() {
                    return Err(Msg::error(loc, "cannot cast a `void` expression to a value"));
                }
                if v.ty.is_struct() {
                    return Err(Msg::error(loc, format!("cannot cast `{}` (only scalar values can be cast)", v.ty)));
                }
                if !to.is_scalar() {
                    return Err(Msg::error(loc, format!("cannot cast to `{to}` (only to scalar types or void)")));
                }
                if (to.is_float() && v.ty.is_ptr()) || (to.is_ptr() && v.ty.is_float()) {
                    return Err(Msg::error(loc, format!("cannot cast `{}` to `{to}`", v.ty)));
                }
                let mut r = self.convert(v, &to);
                r.loc = loc;
                r
            }
            ExprKind::SizeofExpr(a) => {
                let t = self.expr(a)?;
                let n = self.sizeof(&t.ty, loc)?;
                int_c(n, Type::uint(), loc)
            }
            ExprKind::SizeofType(tn) => {
                let t = self.type_name(tn, loc)?;
                let n = self.sizeof(&t, loc)?;
                int_c(n, Type::uint(), loc)
            }
            ExprKind::Member { base, name, arrow, name_loc } => self.member(base, name, *arrow, loc, *name_loc)?,
        })
    }

    /// A call's argument: a scalar (a struct is not passed by value here).
    fn arg(&mut self, a: &ast::Expr) -> PR<TExpr> {
        let v = self.rval(a)?;
        if v.ty.is_struct() {
            return Err(Msg::error(a.loc, format!("passing `{}` by value is not supported: pass a pointer to the struct", v.ty)));
        }
        Ok(v)
    }

    fn sizeof(&self, t: &Type, loc: Loc) -> PR<u32> {
        t.size().ok_or_else(|| Msg::error(loc, format!("`sizeof` of `{t}`, which has no size")))
    }

    pub(super) fn deref(&mut self, p: TExpr, loc: Loc) -> PR<TExpr> {
        let Some(t) = p.ty.pointee().cloned() else {
            return Err(Msg::error(loc, format!("cannot dereference `{}` (not a pointer)", p.ty)));
        };
        if t.is_void() {
            return Err(Msg::error(loc, "cannot dereference a `void *` (cast it to a pointer to an object type first)"));
        }
        Ok(match p.kind {
            TE::Addr(place, 0) if !t.is_func() => mk(t, TE::Var(place), loc),
            _ => mk(t, TE::Deref(Box::new(p)), loc),
        })
    }

    fn lvalue(&self, t: &TExpr, what: &str) -> PR<()> {
        if !t.is_lvalue() || t.ty.is_func() {
            return Err(Msg::error(t.loc, format!("{what} needs an lvalue (a variable, `*p` or `a[i]`)")));
        }
        if t.ty.is_array() {
            return Err(Msg::error(t.loc, format!("{what}: an array cannot be assigned as a whole")));
        }
        if t.ty.konst {
            return Err(Msg::error(t.loc, format!("{what}: the object is `const`")));
        }
        Ok(())
    }

    fn unary(&mut self, op: UnOp, a: &ast::Expr, loc: Loc) -> PR<TExpr> {
        Ok(match op {
            UnOp::Addr => {
                let t = self.expr(a)?;
                match t.kind {
                    TE::Var(p) => mk(Type::ptr(t.ty), TE::Addr(p, 0), loc),
                    TE::Deref(p) => TExpr { ty: Type::ptr(t.ty), kind: p.kind, loc },
                    TE::Func(s) => mk(Type::ptr(t.ty.unqual()), TE::FuncAddr(s), loc),
                    _ => return Err(Msg::error(loc, "`&` needs an lvalue or a function")),
                }
            }
            UnOp::Deref => {
                let p = self.rval(a)?;
                self.deref(p, loc)?
            }
            UnOp::PreInc | UnOp::PreDec | UnOp::PostInc | UnOp::PostDec => {
                let lv = self.expr(a)?;
                let what = match op {
                    UnOp::PreInc | UnOp::PostInc => "`++`",
                    _ => "`--`",
                };
                self.lvalue(&lv, what)?;
                let up = matches!(op, UnOp::PreInc | UnOp::PostInc);
                let delta = if lv.ty.is_float() {
                    Delta::Float(up)
                } else if lv.ty.is_int() {
                    Delta::Int(if up { 1 } else { -1 })
                } else if lv.ty.is_ptr() {
                    let s = lv.ty.pointee().and_then(|t| t.size()).ok_or_else(|| Msg::error(loc, format!("{what} on a pointer to an object of unknown size")))?;
                    Delta::Int(if up { s as i32 } else { -(s as i32) })
                } else {
                    return Err(Msg::error(loc, format!("{what} needs a number or a pointer, not `{}`", lv.ty)));
                };
                let ty = lv.ty.unqual();
                mk(ty, TE::IncDec { lv: Box::new(lv), post: matches!(op, UnOp::PostInc | UnOp::PostDec), delta }, loc)
            }
            UnOp::Neg | UnOp::Plus => {
                let v = self.rval(a)?;
                if !v.ty.is_arith() {
                    return Err(Msg::error(loc, format!("unary `{}` needs a number, not `{}`", if op == UnOp::Neg { "-" } else { "+" }, v.ty)));
                }
                let pt = v.ty.promoted();
                let v = self.convert(v, &pt);
                if op == UnOp::Plus {
                    return Ok(v);
                }
                match v.kind {
                    TE::Int(x) => int_c(x.wrapping_neg(), pt, loc),
                    TE::Float(w) => mk(v.ty, TE::Float(negf(F40::from_single(w)).value.to_single()), loc),
                    _ => mk(pt, TE::Unary(UOp::Neg, Box::new(v)), loc),
                }
            }
            UnOp::BitNot => {
                let v = self.rval(a)?;
                if !v.ty.is_int() {
                    return Err(Msg::error(loc, format!("`~` needs an integer, not `{}`", v.ty)));
                }
                let pt = v.ty.promoted();
                let v = self.convert(v, &pt);
                match v.kind {
                    TE::Int(x) => int_c(!x, pt, loc),
                    _ => mk(pt, TE::Unary(UOp::BitNot, Box::new(v)), loc),
                }
            }
            UnOp::Not => {
                let v = self.rval(a)?;
                if !v.ty.is_scalar() {
                    return Err(Msg::error(loc, format!("`!` needs a scalar value, not `{}`", v.ty)));
                }
                match v.kind {
                    TE::Int(x) => int_c((x == 0) as u32, Type::int(), loc),
                    _ => mk(Type::int(), TE::Unary(UOp::LogNot, Box::new(v)), loc),
                }
            }
        })
    }

    /// `p + i` / `p - i`: the integer scaled by the element size.
    fn ptr_add(&mut self, p: TExpr, i: TExpr, sub: bool, loc: Loc) -> PR<TExpr> {
        let size = p.ty.pointee().and_then(|t| t.size()).ok_or_else(|| Msg::error(loc, format!("arithmetic on `{}`, a pointer to an object of unknown size", p.ty)))?;
        let i = self.convert(i, &Type::int());
        let scaled = match i.kind {
            TE::Int(v) => int_c(v.wrapping_mul(size), Type::int(), loc),
            _ if size == 1 => i,
            _ => mk(Type::int(), TE::Bin(BOp::Mul, Box::new(i), Box::new(int_c(size, Type::int(), loc))), loc),
        };
        let ty = p.ty.unqual();
        Ok(match (&p.kind, &scaled.kind) {
            (TE::Addr(pl, off), TE::Int(v)) => {
                let d = if sub { (*v as i32).wrapping_neg() } else { *v as i32 };
                mk(ty, TE::Addr(pl.clone(), off.wrapping_add(d)), loc)
            }
            (TE::Int(a), TE::Int(v)) => mk(ty, TE::Int(if sub { a.wrapping_sub(*v) } else { a.wrapping_add(*v) }), loc),
            _ => mk(ty, TE::Bin(if sub { BOp::Sub } else { BOp::Add }, Box::new(p), Box::new(scaled)), loc),
        })
    }

    fn binary(&mut self, op: BinOp, a: &ast::Expr, b: &ast::Expr, loc: Loc) -> PR<TExpr> {
        if matches!(op, BinOp::LogAnd | BinOp::LogOr) {
            let l = self.rval(a)?;
            let r = self.rval(b)?;
            for x in [&l, &r] {
                if !x.ty.is_scalar() {
                    return Err(Msg::error(x.loc, format!("`{}` needs scalar operands, not `{}`", op.text(), x.ty)));
                }
            }
            if let (TE::Int(x), TE::Int(y)) = (&l.kind, &r.kind) {
                let v = if op == BinOp::LogAnd { *x != 0 && *y != 0 } else { *x != 0 || *y != 0 };
                return Ok(int_c(v as u32, Type::int(), loc));
            }
            let k = if op == BinOp::LogAnd { TE::LogAnd(Box::new(l), Box::new(r)) } else { TE::LogOr(Box::new(l), Box::new(r)) };
            return Ok(mk(Type::int(), k, loc));
        }
        let l = self.rval(a)?;
        let r = self.rval(b)?;
        self.binary_vals(op, l, r, loc)
    }

    /// A binary operator on checked operands: the usual arithmetic conversions and the
    /// pointer rules (C89 §3.3.5–3.3.14), one arm per operator group.
    fn binary_vals(&mut self, op: BinOp, l: TExpr, r: TExpr, loc: Loc) -> PR<TExpr> {
        let bad = |l: &TExpr, r: &TExpr| Msg::error(loc, format!("invalid operands to `{}`: `{}` and `{}`", op.text(), l.ty, r.ty));
        match op {
            BinOp::Add if l.ty.is_ptr() && r.ty.is_int() => return self.ptr_add(l, r, false, loc),
            BinOp::Add if r.ty.is_ptr() && l.ty.is_int() => return self.ptr_add(r, l, false, loc),
            BinOp::Sub if l.ty.is_ptr() && r.ty.is_int() => return self.ptr_add(l, r, true, loc),
            BinOp::Sub if l.ty.is_ptr() && r.ty.is_ptr() => {
                let (pa, pb) = (l.ty.pointee().cloned(), r.ty.pointee().cloned());
                let size = match (pa, pb) {
                    (Some(x), Some(y)) if x.unqual().compatible(&y.unqual()) => x.size(),
                    _ => return Err(bad(&l, &r)),
                };
                let size = size.ok_or_else(|| Msg::error(loc, "subtraction of pointers to objects of unknown size"))?;
                let d = mk(Type::int(), TE::Bin(BOp::Sub, Box::new(TExpr { ty: Type::int(), ..l }), Box::new(TExpr { ty: Type::int(), ..r })), loc);
                return Ok(if size == 1 { d } else { mk(Type::int(), TE::Bin(BOp::Div, Box::new(d), Box::new(int_c(size, Type::int(), loc))), loc) });
            }
            BinOp::Lt | BinOp::Gt | BinOp::Le | BinOp::Ge | BinOp::Eq | BinOp::Ne => {
                let c = match op {
                    BinOp::Lt => COp::Lt,
                    BinOp::Gt => COp::Gt,
                    BinOp::Le => COp::Le,
                    BinOp::Ge => COp::Ge,
                    BinOp::Eq => COp::Eq,
                    _ => COp::Ne,
                };
                let (l, r) = if l.ty.is_arith() && r.ty.is_arith() {
                    let t = arith_result(&l.ty, &r.ty);
                    (self.convert(l, &t), self.convert(r, &t))
                } else if l.ty.is_ptr() && r.ty.is_ptr() {
                    (l, TExpr { ty: Type::uint(), ..r })
                } else if l.ty.is_ptr() && r.int_const() == Some(0) {
                    let t = l.ty.clone();
                    (l, self.convert(r, &t))
                } else if r.ty.is_ptr() && l.int_const() == Some(0) {
                    let t = r.ty.clone();
                    (self.convert(l, &t), r)
                } else {
                    return Err(bad(&l, &r));
                };
                if let (TE::Int(x), TE::Int(y)) = (&l.kind, &r.kind) {
                    let (x, y) = (*x, *y);
                    let uns = l.ty.is_unsigned();
                    let lt = if uns { x < y } else { (x as i32) < (y as i32) };
                    let v = match c {
                        COp::Eq => x == y,
                        COp::Ne => x != y,
                        COp::Lt => lt,
                        COp::Ge => !lt,
                        COp::Gt => if uns { x > y } else { (x as i32) > (y as i32) },
                        COp::Le => if uns { x <= y } else { (x as i32) <= (y as i32) },
                    };
                    return Ok(int_c(v as u32, Type::int(), loc));
                }
                return Ok(mk(Type::int(), TE::Cmp(c, Box::new(l), Box::new(r)), loc));
            }
            _ => {}
        }
        let bop = match op {
            BinOp::Add => BOp::Add,
            BinOp::Sub => BOp::Sub,
            BinOp::Mul => BOp::Mul,
            BinOp::Div => BOp::Div,
            BinOp::Mod => BOp::Mod,
            BinOp::Shl => BOp::Shl,
            BinOp::Shr => BOp::Shr,
            BinOp::BitAnd => BOp::And,
            BinOp::BitOr => BOp::Or,
            _ => BOp::Xor,
        };
        let int_only = matches!(bop, BOp::Mod | BOp::Shl | BOp::Shr | BOp::And | BOp::Or | BOp::Xor);
        if int_only && l.ty.is_arith() && r.ty.is_arith() && !(l.ty.is_int() && r.ty.is_int()) {
            return Err(Msg::error(loc, format!("`{}` needs integer operands, not `{}` and `{}`", op.text(), l.ty, r.ty)));
        }
        if !(l.ty.is_arith() && r.ty.is_arith()) || (int_only && !(l.ty.is_int() && r.ty.is_int())) {
            return Err(bad(&l, &r));
        }
        let (ty, l, r) = if matches!(bop, BOp::Shl | BOp::Shr) {
            let t = l.ty.promoted();
            (t.clone(), self.convert(l, &t), self.convert(r, &Type::int()))
        } else {
            let t = arith_result(&l.ty, &r.ty);
            (t.clone(), self.convert(l, &t), self.convert(r, &t))
        };
        if let (TE::Int(x), TE::Int(y)) = (&l.kind, &r.kind) {
            if let Some(v) = fold_int(bop, *x, *y, ty.is_unsigned()) {
                return Ok(int_c(v, ty, loc));
            }
        }
        Ok(mk(ty, TE::Bin(bop, Box::new(l), Box::new(r)), loc))
    }

    fn assign(&mut self, op: Option<BinOp>, a: &ast::Expr, b: &ast::Expr, loc: Loc) -> PR<TExpr> {
        let lv = self.expr(a)?;
        self.lvalue(&lv, "assignment")?;
        if lv.ty.is_struct() {
            if let Some(op) = op {
                return Err(Msg::error(loc, format!("`{}=` needs numbers, not `{}`", op.text(), lv.ty)));
            }
            let r = self.expr(b)?;
            return self.struct_copy(lv, r, false, loc);
        }
        let r = self.rval(b)?;
        let lt = lv.ty.unqual();
        let Some(op) = op else {
            let r = self.assign_conv(r, &lt, "assignment")?;
            return Ok(mk(lt, TE::Assign(Box::new(lv), Box::new(r)), loc));
        };
        let bop = match op {
            BinOp::Add => BOp::Add,
            BinOp::Sub => BOp::Sub,
            BinOp::Mul => BOp::Mul,
            BinOp::Div => BOp::Div,
            BinOp::Mod => BOp::Mod,
            BinOp::Shl => BOp::Shl,
            BinOp::Shr => BOp::Shr,
            BinOp::BitAnd => BOp::And,
            BinOp::BitOr => BOp::Or,
            _ => BOp::Xor,
        };
        let bad = || Msg::error(loc, format!("invalid operands to `{}=`: `{}` and `{}`", op.text(), lv.ty, r.ty));
        if lt.is_ptr() {
            if !matches!(bop, BOp::Add | BOp::Sub) || !r.ty.is_int() {
                return Err(bad());
            }
            let size = lt.pointee().and_then(|t| t.size()).ok_or_else(|| Msg::error(loc, "arithmetic on a pointer to an object of unknown size"))?;
            let r = self.convert(r, &Type::int());
            let r = match r.kind {
                TE::Int(v) => int_c(v.wrapping_mul(size), Type::int(), loc),
                _ if size == 1 => r,
                _ => mk(Type::int(), TE::Bin(BOp::Mul, Box::new(r), Box::new(int_c(size, Type::int(), loc))), loc),
            };
            return Ok(mk(lt.clone(), TE::OpAssign { op: bop, lv: Box::new(lv), rhs: Box::new(r), opty: lt }, loc));
        }
        let int_only = matches!(bop, BOp::Mod | BOp::Shl | BOp::Shr | BOp::And | BOp::Or | BOp::Xor);
        if !(lt.is_arith() && r.ty.is_arith()) || (int_only && !(lt.is_int() && r.ty.is_int())) {
            return Err(bad());
        }
        let (opty, r) = if matches!(bop, BOp::Shl | BOp::Shr) {
            (lt.promoted(), self.convert(r, &Type::int()))
        } else {
            let t = arith_result(&lt, &r.ty);
            let r = self.convert(r, &t);
            (t, r)
        };
        Ok(mk(lt, TE::OpAssign { op: bop, lv: Box::new(lv), rhs: Box::new(r), opty }, loc))
    }

    fn call(&mut self, f: &ast::Expr, args: &[ast::Expr], loc: Loc) -> PR<TExpr> {
        // C89: calling an undeclared identifier declares `extern int name()`.
        if let ExprKind::Ident(n) = &f.kind {
            if self.lookup(n).is_none() {
                self.warn(f.loc, format!("implicit declaration of function `{n}` (assumed `int {n}()`)"));
                let ty = Type::new(TK::Func(Rc::new(FuncSig { ret: Type::int(), params: None, variadic: false })));
                let saved = std::mem::take(&mut self.scopes);
                let (outer, inner) = saved.split_at(1);
                self.scopes = outer.to_vec();
                let r = self.declare_func(n, ty, false, f.loc);
                let mut s = std::mem::take(&mut self.scopes);
                s.extend(inner.iter().cloned());
                self.scopes = s;
                r?;
            }
        }
        let c = self.expr(f)?;
        let (callee, sig) = match (&c.kind, c.ty.func().cloned()) {
            (TE::Func(s), Some(sig)) => (Callee::Direct(s.clone()), sig),
            (_, Some(sig)) => {
                let v = self.decay(c.clone());
                if !v.ty.is_ptr() {
                    return Err(Msg::error(loc, format!("called object of type `{}` is not a function", c.ty)));
                }
                (Callee::Indirect(Box::new(v)), sig)
            }
            _ => return Err(Msg::error(f.loc, format!("called object of type `{}` is not a function or a pointer to one", c.ty))),
        };
        let mut targs = Vec::new();
        match &sig.params {
            Some(ps) => {
                let n = ps.len();
                if args.len() < n || (args.len() > n && !sig.variadic) {
                    let name = match &f.kind {
                        ExprKind::Ident(n) => format!("`{n}`"),
                        _ => "the function".into(),
                    };
                    let given = args.len();
                    return Err(Msg::error(loc, format!("{name} takes {n} argument{}, but {given} {} given", if n == 1 { "" } else { "s" }, if given == 1 { "was" } else { "were" })));
                }
                for (k, a) in args.iter().enumerate() {
                    let v = self.arg(a)?;
                    let v = match ps.get(k) {
                        Some(t) => self.assign_conv(v, t, &format!("argument {}", k + 1))?,
                        None => {
                            let t = v.ty.promoted();
                            self.convert(v, &t)
                        }
                    };
                    targs.push(v);
                }
            }
            None => {
                for a in args {
                    let v = self.arg(a)?;
                    let t = v.ty.promoted();
                    targs.push(self.convert(v, &t));
                }
            }
        }
        Ok(mk(sig.ret.unqual(), TE::Call(callee, targs), loc))
    }
}
