//! Constant expressions in MEMORY/SECTIONS operands: `+ - * / % << >> & | ^ ~` and
//! parentheses, with C's precedence (the doc of [`super`]; reference
//! `c4x-toolchain-and-board.md` §2.6).

use super::lex::Tok;
use super::Parser;
use crate::link::diag::Diagnostic;

/// Largest nesting of parentheses/unary operators in an expression (bounds recursion).
const MAX_EXPR_DEPTH: u32 = 64;

impl Parser {
    pub(super) fn expr_u32(&mut self, what: &str) -> Result<u32, Diagnostic> {
        let l = self.peek_tok(0)?.1.clone();
        let v = self.expr(0)?;
        if (i64::from(i32::MIN)..=i64::from(u32::MAX)).contains(&v) {
            Ok(v as u32)
        } else {
            self.err(&l, format!("{what} {v:#x} does not fit in 32 bits"))
        }
    }

    /// Binary operators by precedence (C's order): | ^ & << >> + - * / %.
    pub(super) fn expr(&mut self, depth: u32) -> Result<i64, Diagnostic> {
        self.binary(0, depth)
    }

    fn binary(&mut self, level: u8, depth: u32) -> Result<i64, Diagnostic> {
        const LEVELS: [&[&str]; 6] = [
            &["|"],
            &["^"],
            &["&"],
            &["<<", ">>"],
            &["+", "-"],
            &["*", "/", "%"],
        ];
        if level as usize >= LEVELS.len() {
            return self.unary(depth);
        }
        let mut v = self.binary(level + 1, depth)?;
        loop {
            let op = match &self.peek_tok(0)?.0 {
                Tok::Punct(c) => c.to_string(),
                Tok::Shl => "<<".into(),
                Tok::Shr => ">>".into(),
                _ => break,
            };
            if !LEVELS[level as usize].contains(&op.as_str()) {
                break;
            }
            let (_, l) = self.next_tok()?;
            let r = self.binary(level + 1, depth)?;
            let res = match op.as_str() {
                "|" => Some(v | r),
                "^" => Some(v ^ r),
                "&" => Some(v & r),
                "<<" => u32::try_from(r)
                    .ok()
                    .filter(|&s| s < 64)
                    .and_then(|s| v.checked_shl(s)),
                ">>" => u32::try_from(r)
                    .ok()
                    .filter(|&s| s < 64)
                    .and_then(|s| v.checked_shr(s)),
                "+" => v.checked_add(r),
                "-" => v.checked_sub(r),
                "*" => v.checked_mul(r),
                "/" => v.checked_div(r),
                _ => v.checked_rem(r),
            };
            v = match res {
                Some(x) => x,
                None if r == 0 && (op == "/" || op == "%") => {
                    return self.err(&l, "division by zero")
                }
                None => return self.err(&l, format!("arithmetic overflow in `{op}`")),
            };
        }
        Ok(v)
    }

    fn unary(&mut self, depth: u32) -> Result<i64, Diagnostic> {
        let (t, l) = self.next_tok()?;
        if depth > MAX_EXPR_DEPTH {
            return self.err(&l, "expression nested too deeply");
        }
        match t {
            Tok::Num(n) => Ok(n),
            Tok::Punct('-') => Ok(self.unary(depth + 1)?.wrapping_neg()),
            Tok::Punct('+') => self.unary(depth + 1),
            Tok::Punct('~') => Ok(!self.unary(depth + 1)?),
            Tok::Punct('(') => {
                let v = self.expr(depth + 1)?;
                self.expect_punct(')', "to close `(`")?;
                Ok(v)
            }
            t => self.err(&l, format!("expected a number, found {}", t.describe())),
        }
    }
}
