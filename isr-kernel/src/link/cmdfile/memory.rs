//! The MEMORY directive: `[PAGE n:]` prefixes and ranges `NAME [(RWIX)] : origin = …,
//! length = …[, fill = …]` (the grammar in the doc of [`super`]; reference
//! `c4x-toolchain-and-board.md` §2.6).

use super::lex::Tok;
use super::{MemRange, Parser};
use crate::link::diag::{Diagnostic, Loc};

impl Parser {
    fn page_prefix(&mut self) -> Result<Option<u16>, Diagnostic> {
        if self.peek_ident(0)?.as_deref() == Some("PAGE")
            && matches!(self.peek_tok(1)?.0, Tok::Num(_))
        {
            self.next_tok()?;
            let (t, l) = self.next_tok()?;
            let Tok::Num(n) = t else {
                return self.err(&l, "expected a page number");
            };
            let Ok(p) = u16::try_from(n) else {
                return self.err(&l, format!("page {n} out of range"));
            };
            self.expect_punct(':', "after the page number")?;
            return Ok(Some(p));
        }
        Ok(None)
    }

    /// The ranges of a MEMORY block (`kw`: where MEMORY is, for an unclosed block), each
    /// checked: origin and length given, inside the 32-bit address space, its name new.
    pub(super) fn memory(&mut self, kw: &Loc) -> Result<Vec<MemRange>, Diagnostic> {
        let mut page = self.page_prefix()?.unwrap_or(0);
        self.expect_punct('{', "after MEMORY")?;
        let mut out: Vec<MemRange> = Vec::new();
        loop {
            if self.eat_punct('}')? {
                break;
            }
            if matches!(self.peek_tok(0)?.0, Tok::Eof) {
                return self.err(kw, "MEMORY block is not closed (missing `}`)");
            }
            if let Some(p) = self.page_prefix()? {
                page = p;
                continue;
            }
            let (name, loc) = self.name("a memory range name")?;
            let attrs = self.attributes(&name, &loc)?;
            self.expect_punct(':', &format!("after the memory range name `{name}`"))?;
            let (origin, length, fill) = self.range_keys(&name)?;
            let Some(origin) = origin else {
                return self.err(&loc, format!("memory range `{name}` has no origin"));
            };
            let Some(length) = length else {
                return self.err(&loc, format!("memory range `{name}` has no length"));
            };
            if u64::from(origin) + length > 1 << 32 {
                return self.err(&loc, format!("memory range `{name}` ({origin:#x} + {length:#x}) goes past the 32-bit address space"));
            }
            if let Some(prev) = out.iter().find(|m| m.name == name) {
                return self.err(
                    &loc,
                    format!("memory range `{name}` is already defined at {}", prev.loc),
                );
            }
            out.push(MemRange {
                name,
                page,
                attrs,
                origin,
                length,
                fill,
                loc,
            });
        }
        Ok(out)
    }

    /// A range's `(RWIX)` attributes, if it has any, in upper case.
    fn attributes(&mut self, name: &str, loc: &Loc) -> Result<Option<String>, Diagnostic> {
        if self.eat_punct('(')? {
            let mut a = String::new();
            while let Some(s) = self.peek_ident(0)? {
                self.next_tok()?;
                a.push_str(&s);
            }
            if let Some(bad) = a.chars().find(|c| !"RWIXrwix".contains(*c)) {
                return self.err(
                    loc,
                    format!("memory attribute `{bad}` of `{name}` is not one of R, W, I, X"),
                );
            }
            self.expect_punct(')', "after the memory attributes")?;
            return Ok(Some(a.to_ascii_uppercase()));
        }
        Ok(None)
    }

    /// A range's `origin`/`length`/`fill` assignments, in any order, each maybe missing.
    #[allow(clippy::type_complexity)]
    fn range_keys(
        &mut self,
        name: &str,
    ) -> Result<(Option<u32>, Option<u64>, Option<u32>), Diagnostic> {
        let (mut origin, mut length, mut fill) = (None, None, None);
        while let Some(key) = self.peek_ident(0)? {
            if !self.is_punct(1, '=')? {
                break;
            }
            let (_, kl) = self.next_tok()?;
            self.next_tok()?; // '='
            match key.to_ascii_lowercase().as_str() {
                "origin" | "org" | "o" => origin = Some(self.expr_u32("origin")?),
                "length" | "len" | "l" => {
                    let l = self.peek_tok(0)?.1.clone();
                    let v = self.expr(0)?;
                    if !(0..=1i64 << 32).contains(&v) {
                        return self
                            .err(&l, format!("length {v:#x} of `{name}` is out of range"));
                    }
                    length = Some(v as u64);
                }
                "fill" | "f" => fill = Some(self.expr_u32("fill value")?),
                _ => {
                    return self.err(
                        &kl,
                        format!(
                            "unknown MEMORY keyword `{key}` (expected origin, length or fill)"
                        ),
                    )
                }
            }
            self.eat_punct(',')?;
        }
        Ok((origin, length, fill))
    }
}
