//! Expressions by precedence climbing (C89 §3.3), with chains of left-associative
//! operators counted against [`MAX_CHAIN`], and constants (C89 §3.1.3).

use super::*;

impl Parser<'_> {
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

    pub(super) fn assign(&mut self) -> PResult<Expr> {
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

    pub(super) fn cond(&mut self) -> PResult<Expr> {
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
                let arrow = self.at("->");
                self.bump();
                let name_loc = self.loc();
                let Some(name) = self.ident() else {
                    break Err(self.expected(&format!("a member name after `{}`", if arrow { "->" } else { "." })));
                };
                self.bump();
                e = Expr { kind: ExprKind::Member { base: Box::new(e), name: name.to_string(), arrow, name_loc }, loc };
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
