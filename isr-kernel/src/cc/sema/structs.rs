//! Structs and unions (C89 §3.5.2.1–3.5.2.3, §3.3.2.3): tags in block scopes, member
//! lists laid out as [`super::super::types::StructDef`] does, member access as address
//! arithmetic (`s.m` is `*(&s + offset)`, so every later pass sees only the scalar
//! lvalues it already knows), struct assignment as a word-by-word copy, and brace
//! initializers.

use super::*;
use crate::cc::types::{StructDef, MAX_WORDS};

/// Largest struct assignment, in words: the copy is unrolled, one load and store per word.
const MAX_COPY: u32 = 1024;

/// The scope key of a tag: not a C identifier, so it cannot meet an ordinary name.
fn tag_key(tag: &str) -> String {
    format!(" tag {tag}")
}

impl Sema {
    fn find_tag(&self, tag: &str, here_only: bool) -> Option<Rc<StructDef>> {
        let key = tag_key(tag);
        let scopes: &[HashMap<String, Sym>] = if here_only { &self.scopes[self.scopes.len() - 1..] } else { &self.scopes };
        scopes.iter().rev().find_map(|s| match s.get(&key) {
            Some(Sym::Tag(d)) => Some(d.clone()),
            _ => None,
        })
    }

    fn new_tag(&mut self, tag: Option<&String>, union: bool) -> Rc<StructDef> {
        let d = StructDef::new(tag.cloned(), union);
        if let (Some(t), Some(s)) = (tag, self.scopes.last_mut()) {
            s.insert(tag_key(t), Sym::Tag(d.clone()));
        }
        d
    }

    fn check_kind(d: &StructDef, union: bool, loc: Loc) -> PR<()> {
        if d.union != union {
            let (was, now) = if d.union { ("union", "struct") } else { ("struct", "union") };
            let tag = d.tag.clone().unwrap_or_default();
            return Err(Msg::error(loc, format!("`{tag}` was declared as a {was}, used here as a {now}")));
        }
        Ok(())
    }

    /// `struct TAG;` alone: a new incomplete type in this scope (C89 §3.5.2.3), unless
    /// this scope already has the tag.
    pub(super) fn declare_tag(&mut self, union: bool, tag: &str, loc: Loc) -> PR<()> {
        match self.find_tag(tag, true) {
            Some(d) => Self::check_kind(&d, union, loc),
            None => {
                self.new_tag(Some(&tag.to_string()), union);
                Ok(())
            }
        }
    }

    /// The type a `struct`/`union` specifier names: an earlier tag, a new incomplete one,
    /// or the definition its member list gives.
    pub(super) fn struct_type(&mut self, union: bool, tag: Option<&String>, members: Option<&Vec<ast::Declaration>>, loc: Loc) -> PR<Type> {
        let kw = if union { "union" } else { "struct" };
        let Some(members) = members else {
            let t = tag.cloned().unwrap_or_default();
            let d = match self.find_tag(&t, false) {
                Some(d) => {
                    Self::check_kind(&d, union, loc)?;
                    d
                }
                None => self.new_tag(tag, union),
            };
            return Ok(Type::new(TK::Struct(d)));
        };
        let d = match tag.and_then(|t| self.find_tag(t, true)) {
            Some(d) => {
                Self::check_kind(&d, union, loc)?;
                if d.is_complete() {
                    return Err(Msg::error(loc, format!("redefinition of `{}`", d.name())));
                }
                d
            }
            None => self.new_tag(tag, union),
        };
        let mut list: Vec<(String, Type)> = Vec::new();
        let mut total: u64 = 0;
        for md in members {
            let base = self.base_type(&md.specs)?;
            let declares_tag = matches!(&md.specs.base, ast::BaseSpec::Struct { tag: Some(_), .. } | ast::BaseSpec::Enum { .. });
            if md.decls.is_empty() && !declares_tag {
                return Err(Msg::error(md.loc, format!("a {kw} member needs a name")));
            }
            for id in &md.decls {
                let name = id.decl.name.clone().unwrap_or_default();
                let mloc = id.decl.loc;
                let ty = self.apply(base.clone(), &id.decl.derived, mloc)?;
                if ty.is_func() {
                    return Err(Msg::error(mloc, format!("member `{name}` cannot be a function (a pointer to one can)")));
                }
                let Some(size) = ty.size() else {
                    return Err(Msg::error(mloc, format!("member `{name}` has the incomplete type `{ty}` (a pointer to it is allowed)")));
                };
                if list.iter().any(|(n, _)| *n == name) {
                    return Err(Msg::error(mloc, format!("duplicate member `{name}` in `{}`", d.name())));
                }
                total = if union { total.max(size as u64) } else { total + size as u64 };
                if total > MAX_WORDS {
                    return Err(Msg::error(mloc, format!("{kw} too large (more than 16M words)")));
                }
                list.push((name, ty));
            }
        }
        if list.is_empty() {
            return Err(Msg::error(loc, format!("a {kw} needs at least one named member")));
        }
        d.complete(list);
        Ok(Type::new(TK::Struct(d)))
    }

    /// `base.name` / `base->name`: the member as an lvalue at the struct's address plus
    /// the member's offset; the struct's qualifiers pass to the member (C89 §3.3.2.3).
    pub(super) fn member(&mut self, base: &ast::Expr, name: &str, arrow: bool, loc: Loc, name_loc: Loc) -> PR<TExpr> {
        let (addr, sty) = if arrow {
            let p = self.rval(base)?;
            match p.ty.pointee() {
                Some(t) if t.is_struct() && p.ty.is_ptr() => {
                    let t = t.clone();
                    (p, t)
                }
                _ if p.ty.is_struct() => return Err(Msg::error(loc, format!("`->` needs a pointer to a struct or union, not `{}` (use `.`)", p.ty))),
                _ => return Err(Msg::error(loc, format!("`->` needs a pointer to a struct or union, not `{}`", p.ty))),
            }
        } else {
            let s = self.expr(base)?;
            if !s.ty.is_struct() {
                let hint = if s.ty.pointee().is_some_and(|t| t.is_struct()) { " (use `->` on a pointer)" } else { "" };
                return Err(Msg::error(loc, format!("`.` needs a struct or union, not `{}`{hint}", s.ty)));
            }
            let sty = s.ty.clone();
            (self.address_of(s, loc)?, sty)
        };
        let Some(d) = sty.struct_def() else { return Err(Msg::error(loc, "internal: member of a non-struct")) };
        if !d.is_complete() {
            return Err(Msg::error(loc, format!("`{}` is an incomplete type (its members are not declared here)", d.name())));
        }
        let Some(m) = d.member(name) else {
            return Err(Msg::error(name_loc, format!("`{}` has no member named `{name}`", d.name())));
        };
        let mut mty = m.ty.clone();
        mty.konst |= sty.konst;
        mty.vol |= sty.vol;
        let a = offset_addr(addr, m.off, mty, loc);
        self.deref(a, loc)
    }

    /// The address of a struct object (a variable, `*p`, `a[i]`, `s.m`).
    fn address_of(&self, s: TExpr, loc: Loc) -> PR<TExpr> {
        let pt = Type::ptr(s.ty.clone());
        match s.kind {
            TE::Var(p) => Ok(mk(pt, TE::Addr(p, 0), loc)),
            TE::Deref(p) => Ok(TExpr { ty: pt, ..*p }),
            _ => Err(Msg::error(loc, format!("this `{}` value is not an object (only variables, `*p`, `a[i]` and members have members and can be copied)", s.ty))),
        }
    }

    /// `dst = src` for structs: a word-by-word copy (LDI/STI keep every bit, floats
    /// too). An address with side effects or of some cost is computed once into a frame
    /// temporary. The result has no value (`a = b = c` is refused).
    /// `init`: an initialization, which may set `const` members.
    pub(super) fn struct_copy(&mut self, dst: TExpr, src: TExpr, init: bool, loc: Loc) -> PR<TExpr> {
        let d = dst.ty.struct_def().cloned().ok_or_else(|| Msg::error(loc, "internal: struct copy of a non-struct"))?;
        // A struct assignment has no value here, so `a = b = c` ends up here too.
        if !src.is_lvalue() && (src.ty.is_struct() || src.ty.is_void()) {
            return Err(Msg::error(src.loc, format!("the value assigned to a `{}` must be an object (a variable, `*p`, `a[i]` or a member)", d.name())));
        }
        if !src.ty.unqual().compatible(&dst.ty.unqual()) {
            return Err(Msg::error(src.loc, format!("incompatible types in assignment: cannot convert `{}` to `{}`", src.ty, dst.ty)));
        }
        if let Some(m) = const_member(&d).filter(|_| !init) {
            return Err(Msg::error(loc, format!("assignment: `{}` has the `const` member `{m}`, so it cannot be assigned as a whole", d.name())));
        }
        let Some(words) = d.size() else {
            return Err(Msg::error(loc, format!("cannot assign the incomplete type `{}`", d.name())));
        };
        if words > MAX_COPY {
            return Err(Msg::error(loc, format!("struct assignment of {words} words: at most {MAX_COPY} are copied inline (copy it with a loop)")));
        }
        let mut steps = Vec::new();
        let sa = self.address_of(src, loc)?;
        let sa = self.once(sa, &mut steps)?;
        let da = self.address_of(dst, loc)?;
        let da = self.once(da, &mut steps)?;
        for k in 0..words {
            let to = self.deref(offset_addr(da.clone(), k, Type::uint(), loc), loc)?;
            let from = self.deref(offset_addr(sa.clone(), k, Type::uint(), loc), loc)?;
            steps.push(mk(Type::uint(), TE::Assign(Box::new(to), Box::new(from)), loc));
        }
        let mut it = steps.into_iter();
        let first = it.next().ok_or_else(|| Msg::error(loc, "internal: empty struct copy"))?;
        let all = it.fold(first, |a, b| mk(Type::void(), TE::Comma(Box::new(a), Box::new(b)), loc));
        Ok(TExpr { ty: Type::void(), ..all })
    }

    /// An address usable several times: constant addresses and plain pointer variables
    /// as they are, anything else stored once in a new frame word.
    fn once(&mut self, a: TExpr, steps: &mut Vec<TExpr>) -> PR<TExpr> {
        let cheap = match &a.kind {
            TE::Addr(..) | TE::Int(_) => true,
            TE::Var(_) => !a.ty.vol,
            _ => false,
        };
        if cheap {
            return Ok(a);
        }
        if !self.in_func {
            return Err(Msg::error(a.loc, "internal: struct copy outside a function"));
        }
        let t = self.frame_next;
        if t > 32000 {
            return Err(Msg::error(a.loc, "local variables too large for the frame (more than 32000 words)"));
        }
        self.frame_next += 1;
        let tv = mk(a.ty.unqual(), TE::Var(Place::Frame(t)), a.loc);
        let loc = a.loc;
        steps.push(mk(a.ty.unqual(), TE::Assign(Box::new(tv.clone()), Box::new(a)), loc));
        Ok(tv)
    }

    /// The `.cinit` words of a braced struct or union initializer: members in order,
    /// the missing ones zero; a union's first member only (C89 §3.5.7).
    pub(super) fn struct_init_words(&mut self, d: &StructDef, items: &[Init], lloc: Loc, loc: Loc, out: &mut Vec<InitWord>) -> PR<()> {
        let Some(members) = d.members() else {
            return Err(Msg::error(loc, format!("cannot initialize the incomplete type `{}`", d.name())));
        };
        let limit = if d.union { 1 } else { members.len() };
        if items.len() > limit {
            let what = if d.union { " (a union initializer sets its first member only)" } else { "" };
            return Err(Msg::error(lloc, format!("too many initializers for `{}`{what}", d.name())));
        }
        let start = out.len();
        for (k, m) in members.iter().take(limit).enumerate() {
            match items.get(k) {
                Some(it) => {
                    let mut mt = m.ty.clone();
                    self.init_words(&mut mt, it, loc, out)?;
                }
                None => zero_words(&m.ty, out),
            }
        }
        let size = d.size().unwrap_or(0) as usize;
        while out.len() < start + size {
            out.push(InitWord::Word(0));
        }
        Ok(())
    }

    /// Assignments initializing an automatic struct from a braced list (missing members
    /// zero; a union's first member) or from another struct object (a copy).
    pub(super) fn struct_local_init(&mut self, ty: &Type, base: i32, off: i32, init: &Init, loc: Loc, out: &mut Vec<TExpr>) -> PR<()> {
        let Some(d) = ty.struct_def().cloned() else { return unreachable_init(loc) };
        let Some(members) = d.members() else {
            return Err(Msg::error(loc, format!("cannot initialize the incomplete type `{}`", d.name())));
        };
        match init {
            Init::Expr(e) => {
                let src = self.expr(e)?;
                let dst = mk(ty.unqual(), TE::Var(Place::Frame(base + off)), loc);
                out.push(self.struct_copy(dst, src, true, e.loc)?);
                Ok(())
            }
            Init::List(items, lloc) => {
                let limit = if d.union { 1 } else { members.len() };
                if items.len() > limit {
                    return Err(Msg::error(*lloc, format!("too many initializers for `{}`", d.name())));
                }
                for (k, m) in members.iter().take(limit).enumerate() {
                    let moff = off + m.off as i32;
                    match items.get(k) {
                        Some(it) => self.local_init(&m.ty, Place::Frame(base), moff, it, loc, out)?,
                        None => self.local_zero(&m.ty, base, moff, loc, out),
                    }
                }
                Ok(())
            }
        }
    }
}

/// The first `const` member (at any depth) of a struct: such a struct is not a modifiable
/// lvalue (C89 §3.2.2.1).
fn const_member(d: &StructDef) -> Option<String> {
    for m in d.members().unwrap_or_default() {
        let mut t = &m.ty;
        while let TK::Array(e, _) = &t.k {
            t = e;
        }
        if t.konst {
            return Some(m.name);
        }
        if let Some(inner) = t.struct_def().and_then(|i| const_member(i)) {
            return Some(format!("{}.{inner}", m.name));
        }
    }
    None
}

/// `addr + off` words, typed as a pointer to `to` (constant addresses folded).
pub(super) fn offset_addr(addr: TExpr, off: u32, to: Type, loc: Loc) -> TExpr {
    let pt = Type::ptr(to);
    match addr.kind {
        TE::Addr(p, o) => mk(pt, TE::Addr(p, o.wrapping_add(off as i32)), loc),
        TE::Int(v) => mk(pt, TE::Int(v.wrapping_add(off)), loc),
        k if off == 0 => mk(pt, k, loc),
        // `p->a.b`: one constant offset, which `*+ARn`-style operands take whole.
        TE::Bin(BOp::Add, base, c) if matches!(c.kind, TE::Int(_)) => {
            let v = c.int_const().unwrap_or(0).wrapping_add(off);
            mk(pt, TE::Bin(BOp::Add, base, Box::new(int_c(v, Type::int(), loc))), loc)
        }
        k => {
            let a = TExpr { kind: k, ..addr };
            mk(pt, TE::Bin(BOp::Add, Box::new(a), Box::new(int_c(off, Type::int(), loc))), loc)
        }
    }
}

/// The `.cinit` words of a zero of this type (a float zero is 0x80000000, not the
/// word 0, which is 1.0).
pub(super) fn zero_words(t: &Type, out: &mut Vec<InitWord>) {
    match &t.k {
        TK::Array(e, n) => {
            for _ in 0..n.unwrap_or(0) {
                zero_words(e, out);
            }
        }
        TK::Struct(d) => {
            let start = out.len();
            for m in d.members().unwrap_or_default().iter().take(if d.union { 1 } else { usize::MAX }) {
                zero_words(&m.ty, out);
            }
            let size = d.size().unwrap_or(0) as usize;
            while out.len() < start + size {
                out.push(InitWord::Word(0));
            }
        }
        _ => out.push(zero_word(t)),
    }
}
