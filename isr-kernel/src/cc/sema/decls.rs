//! File scope and functions: declarations and definitions, globals with their `.cinit`
//! words from static initializers, function definitions and their bodies' frames.

use super::*;

impl Sema {
    // ------------------------------------------------------------------ file scope

    pub(super) fn file_decl(&mut self, d: &ast::Declaration) -> PR<()> {
        if let (ast::BaseSpec::Struct { union, tag: Some(tag), members: None, loc }, true) = (&d.specs.base, d.decls.is_empty()) {
            return self.declare_tag(*union, tag, *loc);
        }
        let base = self.base_type(&d.specs)?;
        let names_tag = matches!(&d.specs.base, ast::BaseSpec::Struct { tag: Some(_), .. });
        if d.decls.is_empty() && !matches!(d.specs.base, ast::BaseSpec::Enum { .. }) && !names_tag {
            self.warn(d.loc, "declaration declares nothing");
        }
        for id in &d.decls {
            let name = id.decl.name.clone().unwrap_or_default();
            let loc = id.decl.loc;
            let ty = self.apply(base.clone(), &id.decl.derived, loc)?;
            match d.specs.storage {
                Some(Storage::Typedef) => {
                    self.bind(&name, Sym::Typedef(ty), loc)?;
                    continue;
                }
                Some(Storage::Auto) | Some(Storage::Register) => {
                    return Err(Msg::error(d.specs.loc, "`auto` and `register` are not allowed at file scope"));
                }
                _ => {}
            }
            let local = d.specs.storage == Some(Storage::Static);
            if ty.is_func() {
                if id.init.is_some() {
                    return Err(Msg::error(loc, format!("function `{name}` cannot have an initializer")));
                }
                self.declare_func(&name, ty, local, loc)?;
                continue;
            }
            if ty.is_void() {
                return Err(Msg::error(loc, format!("variable `{name}` declared `void`")));
            }
            let is_def = d.specs.storage != Some(Storage::Extern) || id.init.is_some();
            self.declare_global(&name, ty, local, is_def, id.init.as_ref(), loc)?;
        }
        Ok(())
    }

    pub(super) fn declare_func(&mut self, name: &str, ty: Type, local: bool, loc: Loc) -> PR<String> {
        let sym = format!("_{name}");
        if let Some(g) = self.globals.get_mut(name) {
            if !g.func {
                return Err(Msg::error(loc, format!("`{name}` redeclared as a function (it is a variable)")));
            }
            if !g.ty.compatible(&ty) {
                return Err(Msg::error(loc, format!("conflicting types for `{name}`: `{ty}`, earlier `{}`{}", g.ty, same_name_hint(&ty, &g.ty))));
            }
            // A prototype refines an earlier unprototyped declaration.
            if ty.func().is_some_and(|f| f.params.is_some()) {
                g.ty = ty.clone();
            }
            let t = g.ty.clone();
            self.scopes[0].insert(name.to_string(), Sym::Func { ty: t.clone(), sym: sym.clone() });
            if self.scopes.len() > 1 {
                self.bind(name, Sym::Func { ty: t, sym: sym.clone() }, loc)?;
            }
            return Ok(sym);
        }
        self.globals.insert(name.to_string(), GInfo { ty: ty.clone(), sym: sym.clone(), func: true, item: None, has_init: false, has_body: false, local });
        self.scopes[0].insert(name.to_string(), Sym::Func { ty: ty.clone(), sym: sym.clone() });
        if self.scopes.len() > 1 {
            self.bind(name, Sym::Func { ty, sym: sym.clone() }, loc)?;
        }
        Ok(sym)
    }

    pub(super) fn declare_global(&mut self, name: &str, ty: Type, local: bool, is_def: bool, init: Option<&Init>, loc: Loc) -> PR<()> {
        let sym = format!("_{name}");
        let mut ty = ty;
        if let Some(g) = self.globals.get(name) {
            if g.func {
                return Err(Msg::error(loc, format!("`{name}` redeclared as a variable (it is a function)")));
            }
            if !g.ty.unqual().compatible(&ty.unqual()) {
                return Err(Msg::error(loc, format!("conflicting types for `{name}`: `{ty}`, earlier `{}`", g.ty)));
            }
            if init.is_some() && g.has_init {
                return Err(Msg::error(loc, format!("redefinition of `{name}` (it already has an initializer)")));
            }
            if ty.size().is_none() {
                ty = g.ty.clone();
            }
        }
        if is_def && ty.is_struct() && ty.size().is_none() {
            // C89 §3.7.2: without an initializer this is a tentative definition, whose
            // type may be completed later in the file; one with internal linkage may not.
            if init.is_some() || local || self.scopes.len() > 1 {
                return Err(Msg::error(loc, format!("`{name}` has the incomplete type `{ty}` (declare its members first, or use a pointer)")));
            }
            if !self.tentative.iter().any(|(n, _)| n == name) {
                self.tentative.push((name.to_string(), loc));
            }
        }
        let words = match init {
            Some(i) => Some(self.static_init(&mut ty, i, loc)?),
            None => None,
        };
        let size = ty.size();
        let (item, had_init) = match self.globals.get(name) {
            Some(g) => (g.item, g.has_init),
            None => (None, false),
        };
        let mut item = item;
        if is_def {
            let gl = Global { sym: sym.clone(), size: size.unwrap_or(0), local, init: words.clone(), float: elem_float(&ty), coff_type: ty.coff_type(), ty: Some(ty.clone()), loc };
            match item {
                Some(i) => {
                    if let Some(Item::Global(old)) = self.items.get_mut(i) {
                        old.size = gl.size;
                        old.coff_type = gl.coff_type;
                        old.ty = gl.ty.clone();
                        if words.is_some() {
                            old.init = words;
                        }
                    }
                }
                None => {
                    self.items.push(Item::Global(gl));
                    item = Some(self.items.len() - 1);
                }
            }
        }
        let has_init = had_init || init.is_some();
        let local = local || self.globals.get(name).is_some_and(|g| g.local);
        self.globals.insert(name.to_string(), GInfo { ty: ty.clone(), sym: sym.clone(), func: false, item, has_init, has_body: false, local });
        self.scopes[0].insert(name.to_string(), Sym::Obj { ty: ty.clone(), place: Place::Global(sym.clone()) });
        if self.scopes.len() > 1 {
            self.bind(name, Sym::Obj { ty, place: Place::Global(sym) }, loc)?;
        }
        Ok(())
    }

    /// End of the file: each tentative definition of an incomplete struct/union type
    /// takes the size its type has now, or is an error where it was declared.
    pub(super) fn complete_tentative(&mut self) {
        for (name, loc) in std::mem::take(&mut self.tentative) {
            let Some(g) = self.globals.get(&name) else { continue };
            let (ty, item) = (g.ty.clone(), g.item);
            let Some(size) = ty.size() else {
                self.errors.push(Msg::error(loc, format!("`{name}` has the incomplete type `{ty}` at the end of the file (declare its members, or use a pointer)")));
                continue;
            };
            if let Some(Item::Global(gl)) = item.and_then(|i| self.items.get_mut(i)) {
                gl.size = size;
                gl.coff_type = ty.coff_type();
                gl.ty = Some(ty);
            }
        }
    }

    /// The `.cinit` words of a static initializer; completes `int a[] = {…}`.
    pub(super) fn static_init(&mut self, ty: &mut Type, init: &Init, loc: Loc) -> PR<Vec<InitWord>> {
        let mut out = Vec::new();
        self.init_words(ty, init, loc, &mut out)?;
        Ok(out)
    }

    pub(super) fn init_words(&mut self, ty: &mut Type, init: &Init, loc: Loc, out: &mut Vec<InitWord>) -> PR<()> {
        match (&mut ty.k, init) {
            (TK::Array(elem, n), _) => {
                // `char s[] = "…"`
                let str_init = match init {
                    Init::Expr(e) => Some(e),
                    Init::List(v, _) if v.len() == 1 => match &v[0] {
                        Init::Expr(e) if matches!(e.kind, ExprKind::Str(_)) => Some(e),
                        _ => None,
                    },
                    _ => None,
                };
                if let Some(e) = str_init {
                    let ExprKind::Str(s) = &e.kind else {
                        return Err(Msg::error(e.loc, "an array needs a brace-enclosed initializer `{ … }`"));
                    };
                    if !elem.is_int() {
                        return Err(Msg::error(e.loc, "a string literal can only initialize a `char` array"));
                    }
                    let len = n.unwrap_or(s.len() as u32 + 1);
                    if (s.len() as u32) > len {
                        return Err(Msg::error(e.loc, format!("string of {} characters does not fit in an array of {len}", s.len())));
                    }
                    *n = Some(len);
                    for k in 0..len as usize {
                        out.push(InitWord::Word(s.get(k).copied().unwrap_or(0)));
                    }
                    return Ok(());
                }
                let Init::List(items, lloc) = init else { unreachable_init(loc)? };
                if let Some(len) = *n {
                    if items.len() > len as usize {
                        return Err(Msg::error(*lloc, format!("too many initializers for an array of {len}")));
                    }
                }
                for it in items {
                    let mut et = (**elem).clone();
                    self.init_words(&mut et, it, loc, out)?;
                }
                let len = n.unwrap_or(items.len() as u32);
                *n = Some(len);
                // Missing elements are zeros of the element type (float zero is not the word 0).
                for _ in items.len()..len as usize {
                    structs::zero_words(elem, out);
                }
                Ok(())
            }
            (TK::Struct(d), Init::List(items, lloc)) => {
                let d = d.clone();
                self.struct_init_words(&d, items, *lloc, loc, out)
            }
            (TK::Struct(d), Init::Expr(e)) => {
                Err(Msg::error(e.loc, format!("`{}` needs a brace-enclosed initializer `{{ … }}` here", d.name())))
            }
            (_, Init::List(items, lloc)) => {
                match items.as_slice() {
                    [one] => self.init_words(ty, one, loc, out),
                    [] => Err(Msg::error(*lloc, "empty initializer for a scalar")),
                    _ => Err(Msg::error(*lloc, "too many initializers for a scalar")),
                }
            }
            (_, Init::Expr(e)) => {
                let v = self.rval(e)?;
                let v = self.assign_conv(v, ty, "initialization")?;
                let v = fold_static(v);
                out.push(match v.kind {
                    TE::Int(x) => InitWord::Word(x),
                    TE::Float(w) => InitWord::Word(w),
                    TE::Addr(Place::Global(s), off) => {
                        self.referenced.insert(s.clone());
                        InitWord::Addr(s, off)
                    }
                    TE::FuncAddr(s) => {
                        self.referenced.insert(s.clone());
                        InitWord::Addr(s, 0)
                    }
                    _ => return Err(Msg::error(e.loc, "initializer of a global or static variable must be a constant")),
                });
                Ok(())
            }
        }
    }

    // ------------------------------------------------------------------ functions

    pub(super) fn func_def(&mut self, f: &ast::FuncDef) -> PR<()> {
        let name = f.decl.name.clone().unwrap_or_default();
        let base = self.base_type(&f.specs)?;
        self.defining = true;
        self.def_scope = None;
        let ty = self.apply(base, &f.decl.derived, f.decl.loc);
        self.defining = false;
        // the tags of the parameter list, for the body's scope
        let params_scope = self.def_scope.take().unwrap_or_default();
        let ty = ty?;
        let Some(sig) = ty.func().cloned() else { return Err(Msg::error(f.decl.loc, format!("`{name}` is not a function"))) };
        if !sig.ret.is_void() && sig.ret.size().is_none() {
            return Err(Msg::error(f.decl.loc, "invalid return type"));
        }
        let local = f.specs.storage == Some(Storage::Static);
        let sym = self.declare_func(&name, ty.clone(), local, f.decl.loc)?;
        if let Some(g) = self.globals.get_mut(&name) {
            if g.has_body {
                return Err(Msg::error(f.decl.loc, format!("redefinition of function `{name}`")));
            }
            g.has_body = true;
        }
        let interrupt = is_interrupt_name(&name);
        let Some(Derived::Func { params, .. }) = f.decl.derived.first() else {
            return Err(Msg::error(f.decl.loc, format!("`{name}` is not a function")));
        };
        if interrupt && !params.is_empty() {
            return Err(Msg::error(f.decl.loc, format!("interrupt function `{name}` cannot take parameters (an interrupt passes none)")));
        }
        self.frame_next = 1;
        self.frame_objects.clear();
        self.loops = 0;
        self.breakable = 0;
        self.switches.clear();
        self.labels.clear();
        self.ret = sig.ret.clone();
        self.in_func = true;
        self.scopes.push(params_scope);
        let r = self.func_body(f, &sig, params);
        self.scopes.pop();
        self.in_func = false;
        let body = r?;
        for (n, (_, defined, l)) in &self.labels {
            if !defined {
                return Err(Msg::error(*l, format!("label `{n}` used but not defined")));
            }
        }
        let frame = (self.frame_next - 1) as u32;
        self.items.push(Item::Func(Func { name, sym, local, interrupt, ret: sig.ret.clone(), frame, body, loc: f.loc, end: f.end, frame_objects: std::mem::take(&mut self.frame_objects) }));
        Ok(())
    }

    fn func_body(&mut self, f: &ast::FuncDef, sig: &FuncSig, params: &[ast::Param]) -> PR<Vec<TStmt>> {
        let pts = sig.params.clone().unwrap_or_default();
        for (i, (p, t)) in params.iter().zip(pts.iter()).enumerate() {
            let Some(n) = &p.name else {
                return Err(Msg::error(p.loc, format!("parameter {} has no name (a definition needs names)", i + 1)));
            };
            if i > 250 {
                return Err(Msg::error(p.loc, "too many parameters (at most 250)"));
            }
            self.bind(n, Sym::Obj { ty: t.clone(), place: Place::Frame(-(2 + i as i32)) }, p.loc)?;
        }
        let mut out = Vec::new();
        for s in &f.body {
            out.push(self.stmt(s)?);
        }
        Ok(out)
    }
}
