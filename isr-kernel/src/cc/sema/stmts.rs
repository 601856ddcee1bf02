//! Statements: control flow, loops, `switch`, block-scope declarations and the
//! assignments local initializers become.

use super::*;

impl Sema {
    // ------------------------------------------------------------------ statements

    /// Check and type one statement. One arm per statement kind (kept whole, as the
    /// parser's `stmt_inner`, so each kind's rules read beside the others).
    pub(super) fn stmt(&mut self, s: &ast::Stmt) -> PR<TStmt> {
        let kind = match &s.kind {
            StmtKind::Expr(e) => TS::Expr(self.rval_any(e)?),
            StmtKind::Decl(d) => self.local_decl(d)?,
            StmtKind::Compound(v) => {
                self.scopes.push(HashMap::new());
                let r: PR<Vec<TStmt>> = v.iter().map(|s| self.stmt(s)).collect();
                self.scopes.pop();
                TS::Block(r?)
            }
            StmtKind::If(c, a, b) => {
                let c = self.condition(c)?;
                let a = self.stmt(a)?;
                let b = match b {
                    Some(b) => Some(Box::new(self.stmt(b)?)),
                    None => None,
                };
                TS::If(c, Box::new(a), b)
            }
            StmtKind::While(c, b) => {
                let c = self.condition(c)?;
                let b = self.loop_body(b)?;
                TS::While(c, Box::new(b))
            }
            StmtKind::DoWhile(b, c) => {
                let b = self.loop_body(b)?;
                let c = self.condition(c)?;
                TS::DoWhile(Box::new(b), c)
            }
            StmtKind::For(init, c, step, b) => {
                self.scopes.push(HashMap::new());
                let r = self.for_stmt(init.as_deref(), c.as_ref(), step.as_ref(), b);
                self.scopes.pop();
                r?
            }
            StmtKind::Break => {
                if self.breakable == 0 {
                    return Err(Msg::error(s.loc, "`break` outside a loop or `switch`"));
                }
                TS::Break
            }
            StmtKind::Continue => {
                if self.loops == 0 {
                    return Err(Msg::error(s.loc, "`continue` outside a loop"));
                }
                TS::Continue
            }
            StmtKind::Return(e) => match e {
                None => {
                    if !self.ret.is_void() {
                        self.warn(s.loc, "`return` without a value in a function returning a value");
                    }
                    TS::Return(None)
                }
                Some(e) => {
                    if self.ret.is_void() {
                        return Err(Msg::error(e.loc, "a `void` function cannot return a value"));
                    }
                    let v = self.rval(e)?;
                    let rt = self.ret.clone();
                    TS::Return(Some(self.assign_conv(v, &rt, "return")?))
                }
            },
            StmtKind::Switch(e, b) => {
                let v = self.rval(e)?;
                if !v.ty.is_int() {
                    return Err(Msg::error(e.loc, format!("`switch` needs an integer value, not `{}`", v.ty)));
                }
                let pt = v.ty.promoted();
                let v = self.convert(v, &pt);
                self.switches.push(SwitchCtx { ty: pt, cases: Vec::new(), default: None });
                self.breakable += 1;
                let b = self.stmt(b);
                self.breakable -= 1;
                let ctx = self.switches.pop();
                let b = b?;
                let ctx = ctx.ok_or_else(|| Msg::error(s.loc, "internal: switch context"))?;
                TS::Switch { value: v, cases: ctx.cases, default: ctx.default, body: Box::new(b) }
            }
            StmtKind::Case(e, body) => {
                if self.switches.is_empty() {
                    return Err(Msg::error(s.loc, "`case` outside a `switch`"));
                }
                let v = self.rval(e)?;
                let ty = self.switches.last().map(|c| c.ty.clone()).unwrap_or_else(Type::int);
                let v = match self.convert(v, &ty).kind {
                    TE::Int(x) if true => x,
                    _ => return Err(Msg::error(e.loc, "a `case` value must be an integer constant expression")),
                };
                if self.switches.last().is_some_and(|c| c.cases.iter().any(|(x, _)| *x == v)) {
                    return Err(Msg::error(e.loc, format!("duplicate `case` value {}", v as i32)));
                }
                let l = self.new_label();
                if let Some(c) = self.switches.last_mut() {
                    c.cases.push((v, l));
                }
                TS::Label(l, Box::new(self.stmt(body)?))
            }
            StmtKind::Default(body) => {
                if self.switches.is_empty() {
                    return Err(Msg::error(s.loc, "`default` outside a `switch`"));
                }
                if self.switches.last().is_some_and(|c| c.default.is_some()) {
                    return Err(Msg::error(s.loc, "more than one `default` in a `switch`"));
                }
                let l = self.new_label();
                if let Some(c) = self.switches.last_mut() {
                    c.default = Some(l);
                }
                TS::Label(l, Box::new(self.stmt(body)?))
            }
            StmtKind::Label(n, body) => {
                let l = match self.labels.get(n) {
                    Some((_, true, _)) => return Err(Msg::error(s.loc, format!("label `{n}` defined twice"))),
                    Some((l, false, _)) => *l,
                    None => self.new_label(),
                };
                self.labels.insert(n.clone(), (l, true, s.loc));
                TS::Label(l, Box::new(self.stmt(body)?))
            }
            StmtKind::Goto(n) => {
                let l = match self.labels.get(n) {
                    Some((l, _, _)) => *l,
                    None => {
                        let l = self.new_label();
                        self.labels.insert(n.clone(), (l, false, s.loc));
                        l
                    }
                };
                TS::Goto(l)
            }
            StmtKind::Empty => TS::Empty,
            StmtKind::Asm(a) => TS::Asm(a.clone()),
        };
        Ok(TStmt { kind, loc: s.loc, end_line: s.end_line })
    }

    fn loop_body(&mut self, b: &ast::Stmt) -> PR<TStmt> {
        self.loops += 1;
        self.breakable += 1;
        let r = self.stmt(b);
        self.loops -= 1;
        self.breakable -= 1;
        r
    }

    fn for_stmt(&mut self, init: Option<&ast::Stmt>, c: Option<&ast::Expr>, step: Option<&ast::Expr>, b: &ast::Stmt) -> PR<TS> {
        let mut pre = None;
        let i = match init {
            None => None,
            Some(s) => match &s.kind {
                StmtKind::Expr(e) => Some(self.rval_any(e)?),
                _ => {
                    pre = Some(self.stmt(s)?);
                    None
                }
            },
        };
        let c = match c {
            Some(c) => Some(self.condition(c)?),
            None => None,
        };
        let st = match step {
            Some(e) => Some(self.rval_any(e)?),
            None => None,
        };
        let b = self.loop_body(b)?;
        let f = TS::For(i, c, st, Box::new(b));
        Ok(match pre {
            Some(p) => {
                let loc = p.loc;
                let end_line = p.end_line;
                TS::Block(vec![p, TStmt { kind: f, loc, end_line }])
            }
            None => f,
        })
    }

    pub(super) fn condition(&mut self, e: &ast::Expr) -> PR<TExpr> {
        let v = self.rval(e)?;
        if !v.ty.is_scalar() {
            return Err(Msg::error(e.loc, format!("a condition needs a scalar value, not `{}`", v.ty)));
        }
        Ok(v)
    }

    fn local_decl(&mut self, d: &ast::Declaration) -> PR<TS> {
        if let (ast::BaseSpec::Struct { union, tag: Some(tag), members: None, loc }, true) = (&d.specs.base, d.decls.is_empty()) {
            self.declare_tag(*union, tag, *loc)?;
            return Ok(TS::Empty);
        }
        let base = self.base_type(&d.specs)?;
        let mut out = Vec::new();
        for id in &d.decls {
            let name = id.decl.name.clone().unwrap_or_default();
            let loc = id.decl.loc;
            let mut ty = self.apply(base.clone(), &id.decl.derived, loc)?;
            match d.specs.storage {
                Some(Storage::Typedef) => {
                    self.bind(&name, Sym::Typedef(ty), loc)?;
                    continue;
                }
                Some(Storage::Extern) => {
                    if id.init.is_some() {
                        return Err(Msg::error(loc, "an `extern` declaration in a block cannot have an initializer"));
                    }
                    if ty.is_func() {
                        self.declare_func(&name, ty, false, loc)?;
                    } else {
                        self.declare_global(&name, ty, false, false, None, loc)?;
                    }
                    continue;
                }
                _ => {}
            }
            if ty.is_func() {
                if d.specs.storage == Some(Storage::Static) {
                    return Err(Msg::error(loc, "a function declared in a block cannot be `static`"));
                }
                self.declare_func(&name, ty, false, loc)?;
                continue;
            }
            if ty.is_void() {
                return Err(Msg::error(loc, format!("variable `{name}` declared `void`")));
            }
            if d.specs.storage == Some(Storage::Static) {
                self.gen_names += 1;
                let sym = format!("SL{}", self.gen_names);
                let words = match &id.init {
                    Some(i) => Some(self.static_init(&mut ty, i, loc)?),
                    None => None,
                };
                let size = ty.size().ok_or_else(|| unknown_size(&name, &ty, loc))?;
                self.items.push(Item::Global(Global { sym: sym.clone(), size, local: true, init: words, float: elem_float(&ty), coff_type: ty.coff_type(), ty: Some(ty.clone()), loc }));
                self.bind(&name, Sym::Obj { ty, place: Place::Global(sym) }, loc)?;
                continue;
            }
            // An automatic variable: words of the frame.
            if ty.size().is_none() {
                if let (TK::Array(_, None), Some(init)) = (&ty.k, &id.init) {
                    // Complete `int a[] = {…}` from its initializer.
                    let mut t2 = ty.clone();
                    let saved = self.items.len();
                    let _ = self.static_init(&mut t2, init, loc);
                    self.items.truncate(saved);
                    if let TK::Array(_, Some(n)) = t2.k {
                        if let TK::Array(e, _) = &ty.k {
                            ty = Type::new(TK::Array(e.clone(), Some(n)));
                        }
                    }
                }
            }
            let size = ty.size().ok_or_else(|| unknown_size(&name, &ty, loc))?;
            let off = self.frame_next;
            if off as i64 + size as i64 > 32000 {
                return Err(Msg::error(loc, "local variables too large for the frame (more than 32000 words)"));
            }
            self.frame_next += size as i32;
            self.bind(&name, Sym::Obj { ty: ty.clone(), place: Place::Frame(off) }, loc)?;
            if let Some(init) = &id.init {
                let mut v = Vec::new();
                self.local_init(&ty, Place::Frame(off), 0, init, loc, &mut v)?;
                out.extend(v.into_iter().map(|e| TStmt { loc: e.loc, end_line: loc.line, kind: TS::Expr(e) }));
            }
        }
        Ok(if out.is_empty() { TS::Empty } else { TS::Block(out) })
    }

    /// Assignments that initialize an automatic object at `place + off`.
    pub(super) fn local_init(&mut self, ty: &Type, place: Place, off: i32, init: &Init, loc: Loc, out: &mut Vec<TExpr>) -> PR<()> {
        let Place::Frame(base) = place else { return Ok(()) };
        match (&ty.k, init) {
            (TK::Array(elem, n), _) => {
                let n = n.unwrap_or(0);
                let esize = elem.size().unwrap_or(1) as i32;
                let items: Vec<Init> = match init {
                    Init::List(v, _) => v.clone(),
                    Init::Expr(e) => match &e.kind {
                        ExprKind::Str(s) => s.iter().map(|&c| Init::Expr(ast::Expr { kind: ExprKind::Char(c), loc: e.loc })).collect(),
                        _ => return Err(Msg::error(e.loc, "an array needs a brace-enclosed initializer `{ … }`")),
                    },
                };
                let items: Vec<Init> = match items.as_slice() {
                    [Init::Expr(e)] if matches!(e.kind, ExprKind::Str(_)) && elem.is_int() => {
                        let ExprKind::Str(s) = &e.kind else { unreachable_init(loc)? };
                        s.iter().map(|&c| Init::Expr(ast::Expr { kind: ExprKind::Char(c), loc: e.loc })).collect()
                    }
                    _ => items,
                };
                if items.len() > n as usize {
                    return Err(Msg::error(loc, format!("too many initializers for an array of {n}")));
                }
                for k in 0..n as i32 {
                    match items.get(k as usize) {
                        Some(it) => self.local_init(elem, Place::Frame(base), off + k * esize, it, loc, out)?,
                        None => self.local_zero(elem, base, off + k * esize, loc, out),
                    }
                }
                Ok(())
            }
            (TK::Struct(_), _) => self.struct_local_init(ty, base, off, init, loc, out),
            (_, Init::List(items, lloc)) => match items.as_slice() {
                [one] => self.local_init(ty, place, off, one, loc, out),
                _ => Err(Msg::error(*lloc, "a scalar needs exactly one initializer")),
            },
            (_, Init::Expr(e)) => {
                let v = self.rval(e)?;
                let v = self.assign_conv(v, ty, "initialization")?;
                let lv = mk(ty.unqual(), TE::Var(Place::Frame(base + off)), loc);
                out.push(mk(ty.unqual(), TE::Assign(Box::new(lv), Box::new(v)), e.loc));
                Ok(())
            }
        }
    }

    pub(super) fn local_zero(&mut self, ty: &Type, base: i32, off: i32, loc: Loc, out: &mut Vec<TExpr>) {
        match &ty.k {
            TK::Struct(d) => {
                // A union's first member (C89 §3.5.7: as if assigned 0).
                for m in d.members().unwrap_or_default().iter().take(if d.union { 1 } else { usize::MAX }) {
                    self.local_zero(&m.ty, base, off + m.off as i32, loc, out);
                }
            }
            TK::Array(e, n) => {
                let es = e.size().unwrap_or(1) as i32;
                for k in 0..n.unwrap_or(0) as i32 {
                    self.local_zero(e, base, off + k * es, loc, out);
                }
            }
            _ => {
                let z = if ty.is_float() { mk(Type::float(), TE::Float(0x8000_0000), loc) } else { int_c(0, ty.unqual(), loc) };
                let lv = mk(ty.unqual(), TE::Var(Place::Frame(base + off)), loc);
                out.push(mk(ty.unqual(), TE::Assign(Box::new(lv), Box::new(z)), loc));
            }
        }
    }
}

/// The error for an object whose size is not known.
fn unknown_size(name: &str, ty: &Type, loc: Loc) -> Msg {
    if ty.is_struct() {
        Msg::error(loc, format!("`{name}` has the incomplete type `{ty}` (declare its members first, or use a pointer)"))
    } else {
        Msg::error(loc, format!("the size of `{name}` is not known"))
    }
}
