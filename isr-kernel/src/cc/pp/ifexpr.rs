//! `#if` expressions (C89 §3.8.1): `defined`, macro expansion, then integer constant
//! expressions over i64.

use super::*;

impl Pp<'_, '_> {
    // ------------------------------------------------------------------ #if expressions

    pub(super) fn eval_if(&mut self, loc: Loc, rest: Vec<Token>) -> bool {
        // `defined X` / `defined(X)` first, before macro expansion.
        let mut v = Vec::new();
        let mut i = 0;
        while i < rest.len() {
            let t = &rest[i];
            if t.kind == Kind::Ident && &*t.text == "defined" {
                let (name, skip) = match (rest.get(i + 1), rest.get(i + 2), rest.get(i + 3)) {
                    (Some(p), Some(n), Some(c)) if p.is("(") && n.kind == Kind::Ident && c.is(")") => (n.text.clone(), 4),
                    (Some(n), _, _) if n.kind == Kind::Ident => (n.text.clone(), 2),
                    _ => {
                        self.err(t.loc, "`defined` expects a macro name, as `defined(NAME)` or `defined NAME`");
                        return false;
                    }
                };
                let d = self.macros.contains_key(&name);
                v.push(tok(Kind::Number, if d { "1" } else { "0" }, t.loc));
                i += skip;
                continue;
            }
            v.push(t.clone());
            i += 1;
        }
        let toks = self.expand_list(v, loc);
        if toks.is_empty() {
            self.err(loc, "#if with no expression");
            return false;
        }
        let mut p = IfExpr { t: &toks, i: 0, err: None, depth: 0 };
        let r = p.cond();
        if p.err.is_none() && p.i < toks.len() {
            p.err = Some((toks[p.i].loc, format!("unexpected `{}` in #if expression", toks[p.i].text)));
        }
        match p.err {
            Some((l, m)) => {
                self.err(l, m);
                false
            }
            None => r != 0,
        }
    }
}

/// `#if` expression evaluator: C's integer operators over i64 (wrapping), identifiers left
/// after macro expansion are 0 (C89 §3.8.1).
struct IfExpr<'t> {
    t: &'t [Token],
    i: usize,
    err: Option<(Loc, String)>,
    depth: usize,
}

impl IfExpr<'_> {
    fn peek(&self) -> Option<&Token> {
        self.t.get(self.i)
    }
    fn fail(&mut self, m: impl Into<String>) -> i64 {
        if self.err.is_none() {
            let loc = self.peek().or(self.t.last()).map(|t| t.loc).unwrap_or_default();
            self.err = Some((loc, m.into()));
        }
        0
    }
    fn eat(&mut self, p: &str) -> bool {
        if self.peek().is_some_and(|t| t.kind == Kind::Punct && &*t.text == p) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn cond(&mut self) -> i64 {
        self.depth += 1;
        if self.depth > 200 {
            return self.fail("#if expression nested too deeply");
        }
        let c = self.binary(0);
        let r = if self.eat("?") {
            let a = self.cond();
            if !self.eat(":") {
                return self.fail("expected `:` in #if expression");
            }
            let b = self.cond();
            if c != 0 {
                a
            } else {
                b
            }
        } else {
            c
        };
        self.depth -= 1;
        r
    }
    fn prec(op: &str) -> Option<u8> {
        Some(match op {
            "||" => 1,
            "&&" => 2,
            "|" => 3,
            "^" => 4,
            "&" => 5,
            "==" | "!=" => 6,
            "<" | ">" | "<=" | ">=" => 7,
            "<<" | ">>" => 8,
            "+" | "-" => 9,
            "*" | "/" | "%" => 10,
            _ => return None,
        })
    }
    fn binary(&mut self, min: u8) -> i64 {
        let mut l = self.unary();
        while self.err.is_none() {
            let Some(t) = self.peek() else { break };
            if t.kind != Kind::Punct {
                break;
            }
            let op = t.text.to_string();
            let Some(p) = Self::prec(&op) else { break };
            if p <= min {
                break;
            }
            self.i += 1;
            let r = self.binary(p);
            l = match op.as_str() {
                "||" => ((l != 0) || (r != 0)) as i64,
                "&&" => ((l != 0) && (r != 0)) as i64,
                "|" => l | r,
                "^" => l ^ r,
                "&" => l & r,
                "==" => (l == r) as i64,
                "!=" => (l != r) as i64,
                "<" => (l < r) as i64,
                ">" => (l > r) as i64,
                "<=" => (l <= r) as i64,
                ">=" => (l >= r) as i64,
                "<<" => l.wrapping_shl((r & 63) as u32),
                ">>" => l.wrapping_shr((r & 63) as u32),
                "+" => l.wrapping_add(r),
                "-" => l.wrapping_sub(r),
                "*" => l.wrapping_mul(r),
                "/" | "%" if r == 0 => return self.fail("division by zero in #if expression"),
                "/" => l.wrapping_div(r),
                _ => l.wrapping_rem(r),
            };
        }
        l
    }
    fn unary(&mut self) -> i64 {
        self.depth += 1;
        if self.depth > 200 {
            return self.fail("#if expression nested too deeply");
        }
        let r = if self.eat("-") {
            self.unary().wrapping_neg()
        } else if self.eat("+") {
            self.unary()
        } else if self.eat("~") {
            !self.unary()
        } else if self.eat("!") {
            (self.unary() == 0) as i64
        } else if self.eat("(") {
            let v = self.cond();
            if !self.eat(")") {
                return self.fail("expected `)` in #if expression");
            }
            v
        } else {
            match self.peek().cloned() {
                Some(t) if t.kind == Kind::Number => {
                    self.i += 1;
                    match crate::cc::parse::parse_int_literal(&t.text) {
                        Ok((v, _, _)) => v as i64,
                        Err(m) => self.fail(m),
                    }
                }
                Some(t) if t.kind == Kind::Char => {
                    self.i += 1;
                    match lex::unescape(&t.text[1..t.text.len() - 1]) {
                        Ok(v) if v.len() == 1 => v[0] as i32 as i64,
                        _ => self.fail("invalid character constant in #if expression"),
                    }
                }
                Some(t) if t.kind == Kind::Ident => {
                    self.i += 1;
                    0
                }
                Some(t) => self.fail(format!("expected a value in #if expression, found `{}`", t.text)),
                None => self.fail("expected a value at the end of the #if expression"),
            }
        };
        self.depth -= 1;
        r
    }
}
