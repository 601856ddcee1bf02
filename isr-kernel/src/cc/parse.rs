//! The parser: C89 tokens → [`super::ast`] (recursive descent; expressions by precedence
//! climbing). It knows typedef names (the one piece of semantics C's grammar needs) and
//! nothing else. It stops at the first syntax error, reporting what it expected and what
//! it found; when the offending token starts a new line, the error is placed right after
//! the previous token (where the missing `;` or `)` belongs). Nesting deeper than 256
//! levels is an error, so hostile input cannot overflow the stack.

use std::collections::HashMap;

use super::ast::*;
use super::diag::{Loc, Msg};
use super::lex::{self, Kind, Token};

type PResult<T> = Result<T, Msg>;

const MAX_DEPTH: usize = 256;
/// Longest left-associative chain (`a+b+…`, `a,b,…`, `else if …`) in one expression or
/// statement: such chains are not nesting (issue #20: a 250-term sum was refused with a
/// message about parentheses), but every pass recurses over the tree they make.
const MAX_CHAIN: usize = 1024;

pub struct Parser<'t> {
    toks: &'t [Token],
    i: usize,
    /// Scopes of ordinary identifiers: `true` = typedef name.
    scopes: Vec<HashMap<String, bool>>,
    depth: usize,
    /// Operators of the open left-associative chains (bounded by [`MAX_CHAIN`]).
    chain: usize,
    eof: Loc,
    pub warnings: Vec<Msg>,
}

const KEYWORDS: [&str; 34] = [
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else", "enum", "extern", "float",
    "for", "goto", "if", "int", "long", "register", "return", "short", "signed", "sizeof", "static", "struct",
    "switch", "typedef", "union", "unsigned", "void", "volatile", "while", "asm", "__asm",
];

fn is_keyword(s: &str) -> bool {
    KEYWORDS.contains(&s)
}

/// Value, `u` suffix, `l` suffix of an integer constant's spelling (C89 §3.1.3.2).
pub fn parse_int_literal(text: &str) -> Result<(u64, bool, bool), String> {
    let t = text;
    let end = t.trim_end_matches(['u', 'U', 'l', 'L']).len();
    let (digits, suffix) = t.split_at(end);
    let su = suffix.to_ascii_lowercase();
    let (unsigned, long) = match su.as_str() {
        "" => (false, false),
        "u" => (true, false),
        "l" => (false, true),
        "ul" | "lu" => (true, true),
        _ => return Err(format!("invalid suffix `{suffix}` on integer constant `{text}`")),
    };
    let (radix, body) = if let Some(h) = digits.strip_prefix("0x").or_else(|| digits.strip_prefix("0X")) {
        if h.is_empty() {
            return Err(format!("hexadecimal constant `{text}` has no digits"));
        }
        (16, h)
    } else if digits.len() > 1 && digits.starts_with('0') {
        (8, &digits[1..])
    } else {
        (10, digits)
    };
    let mut v: u64 = 0;
    for ch in body.chars() {
        let Some(d) = ch.to_digit(radix) else {
            let what = match radix {
                8 => "octal",
                16 => "hexadecimal",
                _ => "decimal",
            };
            return Err(format!("invalid digit `{ch}` in {what} constant `{text}`"));
        };
        v = v * radix as u64 + d as u64;
        if v > u32::MAX as u64 {
            return Err(format!("integer constant `{text}` is too large (integers are 32 bits on the C40)"));
        }
    }
    Ok((v, unsigned, long))
}

fn describe(t: Option<&Token>) -> String {
    match t {
        None => "the end of the file".into(),
        Some(t) if t.kind == Kind::Str => "a string literal".into(),
        Some(t) if t.kind == Kind::Other => format!("the stray character `{}`", t.text),
        Some(t) => format!("`{}`", t.text),
    }
}

impl<'t> Parser<'t> {
    pub fn new(toks: &'t [Token], eof: Loc) -> Self {
        Parser { toks, i: 0, scopes: vec![HashMap::new()], depth: 0, chain: 0, eof, warnings: Vec::new() }
    }

    // ------------------------------------------------------------------ token helpers

    fn peek(&self) -> Option<&'t Token> {
        self.toks.get(self.i)
    }
    fn peek_at(&self, k: usize) -> Option<&'t Token> {
        self.toks.get(self.i + k)
    }
    fn at(&self, p: &str) -> bool {
        self.peek().is_some_and(|t| t.kind != Kind::Str && t.kind != Kind::Char && &*t.text == p)
    }
    fn at_k(&self, k: usize, p: &str) -> bool {
        self.peek_at(k).is_some_and(|t| t.kind != Kind::Str && t.kind != Kind::Char && &*t.text == p)
    }
    fn loc(&self) -> Loc {
        self.peek().map_or(self.eof, |t| t.loc)
    }
    fn bump(&mut self) -> Option<&'t Token> {
        let t = self.toks.get(self.i);
        if t.is_some() {
            self.i += 1;
        }
        t
    }
    fn eat(&mut self, p: &str) -> bool {
        if self.at(p) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn last_line(&self) -> u32 {
        self.i.checked_sub(1).and_then(|k| self.toks.get(k)).map_or(self.loc().line, |t| t.loc.line)
    }
    /// An "expected …" error: at the next token, or right after the previous one when the
    /// next token is on a later line (where a forgotten `;` belongs).
    fn expected(&self, what: &str) -> Msg {
        let next = self.peek();
        let prev = self.i.checked_sub(1).and_then(|k| self.toks.get(k));
        let loc = match (prev, next) {
            (Some(p), Some(n)) if n.loc.line > p.loc.line && n.loc.file == p.loc.file => {
                Loc { col: p.loc.col + p.text.chars().count() as u32, ..p.loc }
            }
            (Some(p), None) => Loc { col: p.loc.col + p.text.chars().count() as u32, ..p.loc },
            _ => self.loc(),
        };
        Msg::error(loc, format!("expected {what}, found {}", describe(next)))
    }
    fn expect(&mut self, p: &str, ctx: &str) -> PResult<()> {
        if self.eat(p) {
            Ok(())
        } else {
            Err(self.expected(&format!("`{p}` {ctx}")))
        }
    }
    fn enter(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            Err(Msg::error(self.loc(), "nested too deeply (more than 256 levels of parentheses, blocks or declarators)"))
        } else {
            Ok(())
        }
    }
    fn leave(&mut self) {
        self.depth -= 1;
    }

    fn ident(&self) -> Option<&'t str> {
        self.peek().filter(|t| t.kind == Kind::Ident && !is_keyword(&t.text)).map(|t| &*t.text)
    }

    fn is_typedef(&self, name: &str) -> bool {
        for s in self.scopes.iter().rev() {
            if let Some(&t) = s.get(name) {
                return t;
            }
        }
        false
    }
    fn declare(&mut self, name: &str, typedef: bool) {
        if let Some(s) = self.scopes.last_mut() {
            s.insert(name.to_string(), typedef);
        }
    }

    /// Does the next token start a declaration (a specifier or qualifier)?
    fn starts_specs(&self) -> bool {
        match self.peek() {
            Some(t) if t.kind == Kind::Ident => matches!(
                &*t.text,
                "auto" | "char" | "const" | "double" | "enum" | "extern" | "float" | "int" | "long" | "register"
                    | "short" | "signed" | "static" | "struct" | "typedef" | "union" | "unsigned" | "void" | "volatile"
            ) || self.is_typedef(&t.text),
            _ => false,
        }
    }

    // ------------------------------------------------------------------ translation unit

    pub fn unit(&mut self) -> PResult<Vec<Item>> {
        let mut items = Vec::new();
        while self.peek().is_some() {
            if self.eat(";") {
                continue;
            }
            if self.at("asm") || self.at("__asm") {
                let loc = self.loc();
                let s = self.asm_string()?;
                self.expect(";", "after `asm(…)`")?;
                items.push(Item::Asm(s, loc));
                continue;
            }
            let loc = self.loc();
            let specs = if self.starts_specs() {
                self.specs()?
            } else if self.ident().is_some() && self.at_k(1, "(") {
                // C89 implicit `int` (`main() { … }`).
                self.warnings.push(Msg::warning(loc, "no type given: `int` assumed (C89 implicit int)"));
                Specs { storage: None, base: BaseSpec::Int { kind: IntKw::Int, signed: None }, qual: Qual::default(), loc }
            } else {
                return Err(self.expected("a declaration or function definition"));
            };
            if self.eat(";") {
                items.push(Item::Decl(Declaration { specs, decls: Vec::new(), loc }));
                continue;
            }
            let d = self.declarator(false)?;
            if matches!(d.derived.first(), Some(Derived::Func { .. })) && self.at("{") {
                if d.name.is_none() {
                    return Err(Msg::error(d.loc, "a function definition needs a name"));
                }
                if specs.storage == Some(Storage::Typedef) {
                    return Err(Msg::error(loc, "a typedef cannot have a function body"));
                }
                let name = d.name.clone().unwrap_or_default();
                self.declare(&name, false);
                let (body, end) = self.func_body(&d)?;
                items.push(Item::Func(FuncDef { specs, decl: d, body, loc, end }));
                continue;
            }
            if matches!(d.derived.first(), Some(Derived::Func { .. })) && self.ident().is_some() && !self.at_k(1, "(") {
                return Err(Msg::error(self.loc(), "old-style (K&R) parameter declarations are not supported: write a prototype, e.g. `int f(int a, float b)`"));
            }
            let decl = self.init_decl_list(specs, d, loc)?;
            items.push(Item::Decl(decl));
        }
        Ok(items)
    }

    fn func_body(&mut self, d: &Declarator) -> PResult<(Vec<Stmt>, Loc)> {
        self.scopes.push(HashMap::new());
        if let Some(Derived::Func { params, .. }) = d.derived.first() {
            for p in params {
                if let Some(n) = &p.name {
                    self.declare(n, false);
                }
            }
        }
        self.expect("{", "to start the function body")?;
        let mut body = Vec::new();
        while !self.at("}") {
            if self.peek().is_none() {
                self.scopes.pop();
                return Err(self.expected("`}` to end the function body"));
            }
            body.push(self.stmt()?);
        }
        let end = self.loc();
        self.bump();
        self.scopes.pop();
        Ok((body, end))
    }

    /// After the first declarator: `= init`, more `, declarator [= init]`, `;`.
    fn init_decl_list(&mut self, specs: Specs, first: Declarator, loc: Loc) -> PResult<Declaration> {
        let typedef = specs.storage == Some(Storage::Typedef);
        let mut decls = Vec::new();
        let mut d = first;
        loop {
            if d.name.is_none() {
                return Err(Msg::error(d.loc, "expected a name in the declaration"));
            }
            let name = d.name.clone().unwrap_or_default();
            self.declare(&name, typedef);
            let init = if self.eat("=") {
                if typedef {
                    return Err(Msg::error(self.loc(), "a typedef cannot have an initializer"));
                }
                Some(self.initializer()?)
            } else {
                None
            };
            decls.push(InitDecl { decl: d, init });
            if self.eat(",") {
                d = self.declarator(false)?;
                continue;
            }
            if self.eat(";") {
                break;
            }
            return Err(self.expected("`,` or `;` after the declarator"));
        }
        Ok(Declaration { specs, decls, loc })
    }

    fn initializer(&mut self) -> PResult<Init> {
        self.enter()?;
        let r = if self.at("{") {
            let loc = self.loc();
            self.bump();
            let mut v = Vec::new();
            while !self.at("}") {
                v.push(self.initializer()?);
                if !self.eat(",") {
                    break;
                }
            }
            self.expect("}", "to end the initializer list")?;
            Init::List(v, loc)
        } else {
            Init::Expr(self.assign()?)
        };
        self.leave();
        Ok(r)
    }

    // ------------------------------------------------------------------ specifiers

    fn specs(&mut self) -> PResult<Specs> {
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
                    return Err(Msg::error(t.loc, format!("`{s}` types are not supported by this compiler (scalars, pointers and arrays only)")));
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

    // ------------------------------------------------------------------ declarators

    /// A declarator; with `abstract_ok` the name may be missing (type names, parameters).
    fn declarator(&mut self, abstract_ok: bool) -> PResult<Declarator> {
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

    fn type_name(&mut self) -> PResult<TypeName> {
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

    // ------------------------------------------------------------------ statements

    fn stmt(&mut self) -> PResult<Stmt> {
        self.enter()?;
        let r = self.stmt_inner();
        self.leave();
        r
    }

    fn mk(&self, kind: StmtKind, loc: Loc) -> Stmt {
        Stmt { kind, loc, end_line: self.last_line() }
    }

    fn stmt_inner(&mut self) -> PResult<Stmt> {
        let loc = self.loc();
        let Some(t) = self.peek() else { return Err(self.expected("a statement")) };
        if self.starts_specs() {
            let specs = self.specs()?;
            if self.eat(";") {
                return Ok(self.mk(StmtKind::Decl(Declaration { specs, decls: Vec::new(), loc }), loc));
            }
            let d = self.declarator(false)?;
            let decl = self.init_decl_list(specs, d, loc)?;
            return Ok(self.mk(StmtKind::Decl(decl), loc));
        }
        if t.kind == Kind::Ident {
            match &*t.text {
                "if" => {
                    self.bump();
                    self.expect("(", "after `if`")?;
                    let c = self.expr()?;
                    self.expect(")", "after the `if` condition")?;
                    let end_line = self.last_line();
                    let a = self.stmt()?;
                    let b = if self.eat("else") {
                        if self.at("if") {
                            // `else if`: a chain, not nesting.
                            self.chain += 1;
                            if self.chain > MAX_CHAIN {
                                return Err(Msg::error(self.loc(), format!("more than {MAX_CHAIN} `else if` branches in one chain (split it)")));
                            }
                            let r = self.stmt_inner();
                            self.chain -= 1;
                            Some(Box::new(r?))
                        } else {
                            Some(Box::new(self.stmt()?))
                        }
                    } else {
                        None
                    };
                    return Ok(Stmt { kind: StmtKind::If(c, Box::new(a), b), loc, end_line });
                }
                "while" => {
                    self.bump();
                    self.expect("(", "after `while`")?;
                    let c = self.expr()?;
                    self.expect(")", "after the `while` condition")?;
                    let end_line = self.last_line();
                    let b = self.stmt()?;
                    return Ok(Stmt { kind: StmtKind::While(c, Box::new(b)), loc, end_line });
                }
                "do" => {
                    self.bump();
                    let b = self.stmt()?;
                    if !self.eat("while") {
                        return Err(self.expected("`while` after the `do` body"));
                    }
                    self.expect("(", "after `while`")?;
                    let c = self.expr()?;
                    self.expect(")", "after the `do … while` condition")?;
                    self.expect(";", "after `do … while (…)`")?;
                    return Ok(self.mk(StmtKind::DoWhile(Box::new(b), c), loc));
                }
                "for" => {
                    self.bump();
                    self.expect("(", "after `for`")?;
                    self.scopes.push(HashMap::new());
                    let r = self.for_rest(loc);
                    self.scopes.pop();
                    return r;
                }
                "break" | "continue" => {
                    self.bump();
                    self.expect(";", &format!("after `{}`", t.text))?;
                    let k = if &*t.text == "break" { StmtKind::Break } else { StmtKind::Continue };
                    return Ok(self.mk(k, loc));
                }
                "return" => {
                    self.bump();
                    let e = if self.at(";") { None } else { Some(self.expr()?) };
                    self.expect(";", "after the `return` statement")?;
                    return Ok(self.mk(StmtKind::Return(e), loc));
                }
                "switch" => {
                    self.bump();
                    self.expect("(", "after `switch`")?;
                    let c = self.expr()?;
                    self.expect(")", "after the `switch` expression")?;
                    let end_line = self.last_line();
                    let b = self.stmt()?;
                    return Ok(Stmt { kind: StmtKind::Switch(c, Box::new(b)), loc, end_line });
                }
                "case" => {
                    self.bump();
                    let e = self.cond()?;
                    self.expect(":", "after the `case` value")?;
                    let end_line = self.last_line();
                    let s = self.stmt()?;
                    return Ok(Stmt { kind: StmtKind::Case(e, Box::new(s)), loc, end_line });
                }
                "default" => {
                    self.bump();
                    self.expect(":", "after `default`")?;
                    let end_line = self.last_line();
                    let s = self.stmt()?;
                    return Ok(Stmt { kind: StmtKind::Default(Box::new(s)), loc, end_line });
                }
                "goto" => {
                    self.bump();
                    let Some(n) = self.ident() else { return Err(self.expected("a label name after `goto`")) };
                    let n = n.to_string();
                    self.bump();
                    self.expect(";", "after the `goto` statement")?;
                    return Ok(self.mk(StmtKind::Goto(n), loc));
                }
                "asm" | "__asm" => {
                    let s = self.asm_string()?;
                    self.expect(";", "after `asm(…)`")?;
                    return Ok(self.mk(StmtKind::Asm(s), loc));
                }
                "else" => return Err(Msg::error(loc, "`else` without a matching `if`")),
                _ => {}
            }
            if self.ident().is_some() && self.at_k(1, ":") {
                let n = t.text.to_string();
                self.bump();
                self.bump();
                let end_line = self.last_line();
                let s = self.stmt()?;
                return Ok(Stmt { kind: StmtKind::Label(n, Box::new(s)), loc, end_line });
            }
        }
        if self.eat(";") {
            return Ok(self.mk(StmtKind::Empty, loc));
        }
        if self.at("{") {
            self.bump();
            let end_line = self.last_line();
            self.scopes.push(HashMap::new());
            let mut v = Vec::new();
            while !self.at("}") {
                if self.peek().is_none() {
                    self.scopes.pop();
                    return Err(self.expected("`}` to end the block"));
                }
                match self.stmt() {
                    Ok(s) => v.push(s),
                    Err(e) => {
                        self.scopes.pop();
                        return Err(e);
                    }
                }
            }
            self.bump();
            self.scopes.pop();
            return Ok(Stmt { kind: StmtKind::Compound(v), loc, end_line });
        }
        let e = self.expr()?;
        self.expect(";", "after the expression")?;
        Ok(self.mk(StmtKind::Expr(e), loc))
    }

    fn for_rest(&mut self, loc: Loc) -> PResult<Stmt> {
        let init = if self.eat(";") {
            None
        } else if self.starts_specs() {
            let l = self.loc();
            let specs = self.specs()?;
            let d = self.declarator(false)?;
            let decl = self.init_decl_list(specs, d, l)?;
            Some(Box::new(Stmt { kind: StmtKind::Decl(decl), loc: l, end_line: self.last_line() }))
        } else {
            let l = self.loc();
            let e = self.expr()?;
            self.expect(";", "after the `for` initialization")?;
            Some(Box::new(Stmt { kind: StmtKind::Expr(e), loc: l, end_line: self.last_line() }))
        };
        let c = if self.at(";") { None } else { Some(self.expr()?) };
        self.expect(";", "after the `for` condition")?;
        let s = if self.at(")") || self.at("{") || self.at("}") || self.at(";") { None } else { Some(self.expr()?) };
        self.expect(")", "after the `for` clauses")?;
        let end_line = self.last_line();
        let b = self.stmt()?;
        Ok(Stmt { kind: StmtKind::For(init, c, s, Box::new(b)), loc, end_line })
    }

    /// `asm ( "string"… )` — the string's characters, escapes decoded.
    fn asm_string(&mut self) -> PResult<String> {
        self.bump();
        self.expect("(", "after `asm`")?;
        let mut s = String::new();
        let mut any = false;
        while let Some(t) = self.peek().filter(|t| t.kind == Kind::Str) {
            let body = &t.text[1..t.text.len() - 1];
            let v = lex::unescape(body).map_err(|m| Msg::error(t.loc, m))?;
            s.extend(v.iter().map(|&c| char::from_u32(c).unwrap_or('?')));
            self.bump();
            any = true;
        }
        if !any {
            return Err(self.expected("a string literal in `asm(…)`"));
        }
        self.expect(")", "to close `asm(`")?;
        Ok(s)
    }

    // ------------------------------------------------------------------ expressions

    /// Each operator of a left-associative chain deepens the tree by one: count it
    /// against the nesting limit (later passes recurse over the tree).
    fn chain(&mut self, links: &mut usize) -> PResult<()> {
        *links += 1;
        self.chain += 1;
        if self.chain > MAX_CHAIN {
            return Err(Msg::error(self.loc(), format!("expression too long: more than {MAX_CHAIN} operators in a row (split it into several statements)")));
        }
        Ok(())
    }
    fn unchain(&mut self, links: usize) {
        self.chain -= links;
    }

    pub fn expr(&mut self) -> PResult<Expr> {
        let mut e = self.assign()?;
        let mut links = 0;
        while self.at(",") {
            let loc = self.loc();
            self.bump();
            self.chain(&mut links)?;
            let r = self.assign()?;
            e = Expr { kind: ExprKind::Comma(Box::new(e), Box::new(r)), loc };
        }
        self.unchain(links);
        Ok(e)
    }

    fn assign(&mut self) -> PResult<Expr> {
        self.enter()?;
        let l = self.cond()?;
        let op = match self.peek().map(|t| &*t.text) {
            Some("=") => Some(None),
            Some("*=") => Some(Some(BinOp::Mul)),
            Some("/=") => Some(Some(BinOp::Div)),
            Some("%=") => Some(Some(BinOp::Mod)),
            Some("+=") => Some(Some(BinOp::Add)),
            Some("-=") => Some(Some(BinOp::Sub)),
            Some("<<=") => Some(Some(BinOp::Shl)),
            Some(">>=") => Some(Some(BinOp::Shr)),
            Some("&=") => Some(Some(BinOp::BitAnd)),
            Some("^=") => Some(Some(BinOp::BitXor)),
            Some("|=") => Some(Some(BinOp::BitOr)),
            _ => None,
        };
        let r = match op {
            Some(op) if self.peek().is_some_and(|t| t.kind == Kind::Punct) => {
                let loc = self.loc();
                self.bump();
                let r = self.assign()?;
                Expr { kind: ExprKind::Assign(op, Box::new(l), Box::new(r)), loc }
            }
            _ => l,
        };
        self.leave();
        Ok(r)
    }

    fn cond(&mut self) -> PResult<Expr> {
        self.enter()?;
        let c = self.binary(0)?;
        let r = if self.at("?") {
            let loc = self.loc();
            self.bump();
            let a = self.expr()?;
            self.expect(":", "in the conditional expression `?:`")?;
            let b = self.cond()?;
            Expr { kind: ExprKind::Cond(Box::new(c), Box::new(a), Box::new(b)), loc }
        } else {
            c
        };
        self.leave();
        Ok(r)
    }

    fn binop(&self) -> Option<(BinOp, u8)> {
        let t = self.peek()?;
        if t.kind != Kind::Punct {
            return None;
        }
        use BinOp::*;
        Some(match &*t.text {
            "||" => (LogOr, 1),
            "&&" => (LogAnd, 2),
            "|" => (BitOr, 3),
            "^" => (BitXor, 4),
            "&" => (BitAnd, 5),
            "==" => (Eq, 6),
            "!=" => (Ne, 6),
            "<" => (Lt, 7),
            ">" => (Gt, 7),
            "<=" => (Le, 7),
            ">=" => (Ge, 7),
            "<<" => (Shl, 8),
            ">>" => (Shr, 8),
            "+" => (Add, 9),
            "-" => (Sub, 9),
            "*" => (Mul, 10),
            "/" => (Div, 10),
            "%" => (Mod, 10),
            _ => return None,
        })
    }

    fn binary(&mut self, min: u8) -> PResult<Expr> {
        self.enter()?;
        let mut l = self.cast()?;
        let mut links = 0;
        while let Some((op, p)) = self.binop() {
            if p <= min {
                break;
            }
            let loc = self.loc();
            self.bump();
            self.chain(&mut links)?;
            let r = self.binary(p)?;
            l = Expr { kind: ExprKind::Binary(op, Box::new(l), Box::new(r)), loc };
        }
        self.unchain(links);
        self.leave();
        Ok(l)
    }

    /// Is `(` at the cursor the start of a cast / `sizeof (type)`?
    fn paren_type(&self) -> bool {
        self.at("(")
            && self.peek_at(1).is_some_and(|t| {
                t.kind == Kind::Ident
                    && (matches!(
                        &*t.text,
                        "char" | "const" | "double" | "enum" | "float" | "int" | "long" | "short" | "signed" | "struct"
                            | "union" | "unsigned" | "void" | "volatile"
                    ) || self.is_typedef(&t.text))
            })
    }

    fn cast(&mut self) -> PResult<Expr> {
        if self.paren_type() {
            self.enter()?;
            let loc = self.loc();
            self.bump();
            let tn = self.type_name()?;
            self.expect(")", "to close the cast")?;
            let e = self.cast()?;
            self.leave();
            return Ok(Expr { kind: ExprKind::Cast(Box::new(tn), Box::new(e)), loc });
        }
        self.unary()
    }

    fn unary(&mut self) -> PResult<Expr> {
        self.enter()?;
        let loc = self.loc();
        let op = match self.peek().filter(|t| t.kind == Kind::Punct).map(|t| &*t.text) {
            Some("-") => Some(UnOp::Neg),
            Some("+") => Some(UnOp::Plus),
            Some("!") => Some(UnOp::Not),
            Some("~") => Some(UnOp::BitNot),
            Some("*") => Some(UnOp::Deref),
            Some("&") => Some(UnOp::Addr),
            Some("++") => Some(UnOp::PreInc),
            Some("--") => Some(UnOp::PreDec),
            _ => None,
        };
        let r = if let Some(op) = op {
            self.bump();
            let e = if matches!(op, UnOp::PreInc | UnOp::PreDec) { self.unary()? } else { self.cast()? };
            Expr { kind: ExprKind::Unary(op, Box::new(e)), loc }
        } else if self.at("sizeof") {
            self.bump();
            if self.paren_type() {
                self.bump();
                let tn = self.type_name()?;
                self.expect(")", "to close `sizeof(`")?;
                Expr { kind: ExprKind::SizeofType(Box::new(tn)), loc }
            } else {
                let e = self.unary()?;
                Expr { kind: ExprKind::SizeofExpr(Box::new(e)), loc }
            }
        } else {
            self.postfix()?
        };
        self.leave();
        Ok(r)
    }

    fn postfix(&mut self) -> PResult<Expr> {
        let mut e = self.primary()?;
        let mut links = 0;
        let r = loop {
            if let Err(m) = self.chain(&mut links) {
                break Err(m);
            }
            let loc = self.loc();
            if self.eat("[") {
                let i = self.expr()?;
                self.expect("]", "to close the subscript")?;
                e = Expr { kind: ExprKind::Index(Box::new(e), Box::new(i)), loc };
            } else if self.eat("(") {
                let mut args = Vec::new();
                if !self.at(")") {
                    loop {
                        args.push(self.assign()?);
                        if !self.eat(",") {
                            break;
                        }
                    }
                }
                self.expect(")", "to close the argument list")?;
                e = Expr { kind: ExprKind::Call(Box::new(e), args), loc };
            } else if self.eat("++") {
                e = Expr { kind: ExprKind::Unary(UnOp::PostInc, Box::new(e)), loc };
            } else if self.eat("--") {
                e = Expr { kind: ExprKind::Unary(UnOp::PostDec, Box::new(e)), loc };
            } else if self.at(".") || self.at("->") {
                break Err(Msg::error(loc, "`.` and `->` need struct types, which this compiler does not support"));
            } else {
                break Ok(e);
            }
        };
        self.unchain(links);
        r
    }

    fn primary(&mut self) -> PResult<Expr> {
        let loc = self.loc();
        let Some(t) = self.peek() else { return Err(self.expected("an expression")) };
        match t.kind {
            Kind::Ident if !is_keyword(&t.text) => {
                self.bump();
                Ok(Expr { kind: ExprKind::Ident(t.text.to_string()), loc })
            }
            Kind::Number => {
                self.bump();
                number(t)
            }
            Kind::Char => {
                self.bump();
                let v = lex::unescape(&t.text[1..t.text.len() - 1]).map_err(|m| Msg::error(loc, m))?;
                match v.as_slice() {
                    [c] => Ok(Expr { kind: ExprKind::Char(*c), loc }),
                    [] => Err(Msg::error(loc, "empty character constant")),
                    _ => Err(Msg::error(loc, "character constant with more than one character")),
                }
            }
            Kind::Str => {
                let mut s = Vec::new();
                while let Some(t) = self.peek().filter(|t| t.kind == Kind::Str) {
                    s.extend(lex::unescape(&t.text[1..t.text.len() - 1]).map_err(|m| Msg::error(t.loc, m))?);
                    self.bump();
                }
                Ok(Expr { kind: ExprKind::Str(s), loc })
            }
            _ if t.is("(") => {
                self.enter()?;
                self.bump();
                let e = self.expr()?;
                self.expect(")", "to close the parenthesis")?;
                self.leave();
                Ok(e)
            }
            Kind::Other => Err(Msg::error(loc, format!("unexpected character `{}`", t.text))),
            _ => Err(self.expected("an expression")),
        }
    }
}

/// An integer or floating constant from a pp-number.
fn number(t: &Token) -> PResult<Expr> {
    let s = &*t.text;
    let hex = s.starts_with("0x") || s.starts_with("0X");
    let is_float = !hex && (s.contains('.') || s.contains(['e', 'E']));
    if is_float {
        let body = s.trim_end_matches(['f', 'F', 'l', 'L']);
        if s.len() - body.len() > 1 {
            return Err(Msg::error(t.loc, format!("invalid suffix on floating constant `{s}`")));
        }
        if c40_emulator::float::Decimal::parse(body).is_err() || body.starts_with(['+', '-']) {
            return Err(Msg::error(t.loc, format!("invalid floating constant `{s}`")));
        }
        return Ok(Expr { kind: ExprKind::Float(body.to_string()), loc: t.loc });
    }
    let (value, unsigned, long) = parse_int_literal(s).map_err(|m| Msg::error(t.loc, m))?;
    let decimal = !(hex || (s.len() > 1 && s.starts_with('0')));
    Ok(Expr { kind: ExprKind::Int { value, unsigned, long, decimal }, loc: t.loc })
}
