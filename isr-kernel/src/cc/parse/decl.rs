//! Declaration specifiers (storage class, qualifiers, `struct`/`union`/`enum`, typedef
//! names), declarators, parameter lists and type names (C89 §3.5).

use super::*;

impl Parser<'_> {
    // ------------------------------------------------------------------ specifiers

    /// Declaration specifiers (C89 §3.5.1–3.5.3): a loop over storage classes, qualifiers
    /// and type specifiers, kept whole because their combination rules refer to each other.
    pub(super) fn specs(&mut self) -> PResult<Specs> {
        let loc = self.loc();
        let mut storage = None;
        let mut qual = Qual::default();
        let (mut void, mut char, mut short, mut int, mut long, mut float, mut double) = (0, 0, 0, 0, 0, 0, 0);
        let mut signed: Option<bool> = None;
        let mut other: Option<BaseSpec> = None;
        while let Some(t) = self.peek() {
            if t.kind != Kind::Ident {
                break;
            }
            let s = &*t.text;
            let st = match s {
                "typedef" => Some(Storage::Typedef),
                "extern" => Some(Storage::Extern),
                "static" => Some(Storage::Static),
                "auto" => Some(Storage::Auto),
                "register" => Some(Storage::Register),
                _ => None,
            };
            if let Some(st) = st {
                if storage.is_some() {
                    return Err(Msg::error(t.loc, format!("more than one storage class (`{s}`)")));
                }
                storage = Some(st);
                self.bump();
                continue;
            }
            match s {
                "const" => qual.konst = true,
                "volatile" => qual.vol = true,
                "void" => void += 1,
                "char" => char += 1,
                "short" => short += 1,
                "int" => int += 1,
                "long" => long += 1,
                "float" => float += 1,
                "double" => double += 1,
                "signed" | "unsigned" => {
                    if signed.is_some() {
                        return Err(Msg::error(t.loc, "more than one `signed`/`unsigned`"));
                    }
                    signed = Some(s == "signed");
                }
                "struct" | "union" => {
                    if other.is_some() {
                        return Err(Msg::error(t.loc, "two types in one declaration"));
                    }
                    self.bump();
                    other = Some(self.struct_spec(s == "union", t.loc)?);
                    continue;
                }
                "enum" => {
                    if other.is_some() {
                        return Err(Msg::error(t.loc, "two types in one declaration"));
                    }
                    self.bump();
                    other = Some(self.enum_spec()?);
                    continue;
                }
                _ => {
                    let any = void + char + short + int + long + float + double > 0 || signed.is_some() || other.is_some();
                    if !any && self.is_typedef(s) {
                        other = Some(BaseSpec::Typedef(s.to_string()));
                        self.bump();
                        continue;
                    }
                    break;
                }
            }
            self.bump();
        }
        let n = void + char + short + int + long + float + double;
        let bad = || Msg::error(loc, "invalid combination of type specifiers");
        let base = if let Some(o) = other {
            if n > 0 || signed.is_some() {
                return Err(bad());
            }
            o
        } else if void > 0 {
            if n > 1 || signed.is_some() {
                return Err(bad());
            }
            BaseSpec::Void
        } else if float > 0 {
            if n > 1 || signed.is_some() {
                return Err(bad());
            }
            BaseSpec::Float
        } else if double > 0 {
            // `long double` is the same 32-bit float (TI: float = double = C4x single).
            if double > 1 || char + short + int + float > 0 || long > 1 || signed.is_some() {
                return Err(bad());
            }
            BaseSpec::Double
        } else {
            if long > 1 {
                return Err(Msg::error(loc, "`long long` is not C89 (and integers are all 32 bits here)"));
            }
            if char + short + long > 1 || int > 1 || (char > 0 && int > 0) {
                return Err(bad());
            }
            let kind = if char > 0 {
                IntKw::Char
            } else if short > 0 {
                IntKw::Short
            } else if long > 0 {
                IntKw::Long
            } else {
                IntKw::Int
            };
            BaseSpec::Int { kind, signed }
        };
        Ok(Specs { storage, base, qual, loc })
    }

    fn enum_spec(&mut self) -> PResult<BaseSpec> {
        let tag = self.ident().map(str::to_string);
        if tag.is_some() {
            self.bump();
        }
        if !self.at("{") {
            if tag.is_none() {
                return Err(self.expected("an enum tag or `{`"));
            }
            return Ok(BaseSpec::Enum { tag, items: None });
        }
        self.bump();
        let mut items = Vec::new();
        while !self.at("}") {
            let Some(n) = self.ident() else { return Err(self.expected("an enumerator name")) };
            let loc = self.loc();
            let n = n.to_string();
            self.bump();
            self.declare(&n, false);
            let v = if self.eat("=") { Some(self.cond()?) } else { None };
            items.push((n, v, loc));
            if !self.eat(",") {
                break;
            }
        }
        self.expect("}", "to end the enum")?;
        Ok(BaseSpec::Enum { tag, items: Some(items) })
    }

    /// `struct`/`union` specifier (C89 §3.5.2.1), the keyword already read: a tag, a
    /// member list, or both. Bit-fields are refused (every member is whole words here).
    fn struct_spec(&mut self, union: bool, loc: Loc) -> PResult<BaseSpec> {
        let kw = if union { "union" } else { "struct" };
        let tag = self.ident().map(str::to_string);
        if tag.is_some() {
            self.bump();
        }
        if !self.at("{") {
            if tag.is_none() {
                return Err(self.expected(&format!("a {kw} tag or `{{`")));
            }
            return Ok(BaseSpec::Struct { union, tag, members: None, loc });
        }
        self.enter()?;
        self.bump();
        let mut members = Vec::new();
        while !self.at("}") {
            if !self.starts_specs() {
                self.leave();
                return Err(self.expected(&format!("a member declaration or `}}` to end the {kw}")));
            }
            let mloc = self.loc();
            let specs = self.specs()?;
            if specs.storage.is_some() {
                self.leave();
                return Err(Msg::error(specs.loc, format!("a {kw} member cannot have a storage class")));
            }
            let mut decls = Vec::new();
            while !self.at(";") {
                if !self.at(":") {
                    decls.push(InitDecl { decl: self.declarator(false)?, init: None });
                }
                if self.at(":") {
                    self.leave();
                    return Err(Msg::error(self.loc(), "bit-fields are not supported by this compiler (every member is whole 32-bit words): declare an `unsigned int` member and mask it"));
                }
                if !self.eat(",") {
                    break;
                }
            }
            self.expect(";", "after the member declaration")?;
            members.push(Declaration { specs, decls, loc: mloc });
        }
        self.bump();
        self.leave();
        if members.is_empty() {
            return Err(Msg::error(loc, format!("a {kw} needs at least one member (C89)")));
        }
        Ok(BaseSpec::Struct { union, tag, members: Some(members), loc })
    }

    // ------------------------------------------------------------------ declarators

    /// A declarator; with `abstract_ok` the name may be missing (type names, parameters).
    pub(super) fn declarator(&mut self, abstract_ok: bool) -> PResult<Declarator> {
        self.enter()?;
        let loc = self.loc();
        let mut ptrs = Vec::new();
        while self.eat("*") {
            let mut q = Qual::default();
            loop {
                if self.eat("const") {
                    q.konst = true;
                } else if self.eat("volatile") {
                    q.vol = true;
                } else {
                    break;
                }
            }
            ptrs.push(Derived::Ptr(q));
        }
        let mut name = None;
        let mut derived: Vec<Derived> = Vec::new();
        let mut name_loc = self.loc();
        if let Some(n) = self.ident() {
            if !(abstract_ok && self.is_typedef(n)) {
                name = Some(n.to_string());
                name_loc = self.loc();
                self.bump();
            }
        } else if self.at("(") && (self.at_k(1, "*") || self.at_k(1, "(") || (!abstract_ok && self.peek_at(1).is_some_and(|t| t.kind == Kind::Ident && !self.is_typedef(&t.text)))) {
            self.bump();
            let inner = self.declarator(abstract_ok)?;
            self.expect(")", "to close the parenthesized declarator")?;
            name = inner.name;
            name_loc = inner.loc;
            derived = inner.derived;
        }
        if name.is_none() && !abstract_ok {
            self.leave();
            return Err(self.expected("a name in the declarator"));
        }
        loop {
            if self.eat("[") {
                let size = if self.at("]") { None } else { Some(Box::new(self.cond()?)) };
                self.expect("]", "to close the array size")?;
                derived.push(Derived::Array(size));
            } else if self.at("(") {
                self.bump();
                derived.push(self.params()?);
            } else {
                break;
            }
        }
        derived.extend(ptrs.into_iter().rev());
        self.leave();
        if derived.len() > 32 {
            return Err(Msg::error(loc, "declarator too complex (more than 32 levels of pointers, arrays and functions)"));
        }
        Ok(Declarator { name, derived, loc: if name_loc == loc { loc } else { name_loc } })
    }

    /// A parameter list (the `(` already read).
    fn params(&mut self) -> PResult<Derived> {
        if self.eat(")") {
            return Ok(Derived::Func { params: Vec::new(), variadic: false, prototype: false });
        }
        if self.at("void") && self.at_k(1, ")") {
            self.bump();
            self.bump();
            return Ok(Derived::Func { params: Vec::new(), variadic: false, prototype: true });
        }
        if self.ident().is_some() && !self.starts_specs() {
            return Err(Msg::error(self.loc(), "old-style (K&R) parameter lists are not supported: write a prototype, e.g. `int f(int a, float b)`"));
        }
        let mut params = Vec::new();
        let mut variadic = false;
        loop {
            if self.eat("...") {
                variadic = true;
                break;
            }
            if !self.starts_specs() {
                return Err(self.expected("a parameter type"));
            }
            let loc = self.loc();
            let specs = self.specs()?;
            let d = self.declarator(true)?;
            params.push(Param { specs, name: d.name, derived: d.derived, loc: d.loc.max(loc) });
            if !self.eat(",") {
                break;
            }
        }
        self.expect(")", "to close the parameter list")?;
        Ok(Derived::Func { params, variadic, prototype: true })
    }

    pub(super) fn type_name(&mut self) -> PResult<TypeName> {
        let specs = self.specs()?;
        if specs.storage.is_some() {
            return Err(Msg::error(specs.loc, "a storage class is not allowed in a type name"));
        }
        let d = self.declarator(true)?;
        if let Some(n) = d.name {
            return Err(Msg::error(d.loc, format!("unexpected name `{n}` in a type name")));
        }
        Ok(TypeName { specs, derived: d.derived })
    }
}
