//! The parser: C89 tokens → [`super::ast`] (recursive descent; expressions by precedence
//! climbing). It knows typedef names (the one piece of semantics C's grammar needs) and
//! nothing else. It stops at the first syntax error, reporting what it expected and what
//! it found; when the offending token starts a new line, the error is placed right after
//! the previous token (where the missing `;` or `)` belongs). Nesting deeper than 256
//! levels is an error, so hostile input cannot overflow the stack.
//!
//! Split by job: `decl` (specifiers, declarators, type names), `stmt` (statements), `expr`
//! (expressions); token helpers and the translation unit are here.

mod decl;
mod expr;
mod stmt;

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
}
