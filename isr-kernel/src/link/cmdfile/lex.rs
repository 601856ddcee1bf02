//! The command-file lexer: characters with line/column, whitespace and non-nesting C
//! comments, and the tokens of MEMORY/SECTIONS blocks (grammar: reference
//! `c4x-toolchain-and-board.md` §2.6, in the doc of [`super`]).

use super::{parse_number, Parser};
use crate::link::diag::{Diagnostic, Loc};

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Ident(String),
    Str(String),
    Num(i64),
    Punct(char),
    /// `<<`
    Shl,
    /// `>>`
    Shr,
    Eof,
}

impl Tok {
    pub(super) fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Str(s) => format!("\"{s}\""),
            Tok::Num(n) => format!("number {n}"),
            Tok::Punct(c) => format!("`{c}`"),
            Tok::Shl => "`<<`".into(),
            Tok::Shr => "`>>`".into(),
            Tok::Eof => "end of file".into(),
        }
    }
}

fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == '.' || c == '$'
}
pub(super) fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '$' || c == '\\'
}

impl Parser {
    pub(super) fn loc(&self) -> Loc {
        Loc {
            file: self.file.clone(),
            line: self.line,
            col: self.col,
        }
    }
    pub(super) fn err<T>(&self, loc: &Loc, msg: impl Into<String>) -> Result<T, Diagnostic> {
        Err(Diagnostic::at(loc, msg))
    }
    pub(super) fn peek_char(&self, k: usize) -> Option<char> {
        self.chars.get(self.pos + k).copied()
    }
    pub(super) fn bump(&mut self) -> Option<char> {
        let c = self.chars.get(self.pos).copied()?;
        self.pos += 1;
        if c == '\n' {
            self.line += 1;
            self.col = 1;
        } else {
            self.col += 1;
        }
        Some(c)
    }

    /// Skip white space and comments. An unterminated comment is an error at its start.
    pub(super) fn skip_ws(&mut self) -> Result<(), Diagnostic> {
        loop {
            match self.peek_char(0) {
                Some(c) if c.is_whitespace() => {
                    self.bump();
                }
                Some('/') if self.peek_char(1) == Some('*') => {
                    let start = self.loc();
                    self.bump();
                    self.bump();
                    // Non-nesting: the first "*/" ends the comment, whatever "/*" came between.
                    loop {
                        match self.bump() {
                            None => {
                                return self.err(&start, "unterminated comment (`/*` without `*/`)")
                            }
                            Some('*') if self.peek_char(0) == Some('/') => {
                                self.bump();
                                break;
                            }
                            Some(_) => {}
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    fn lex(&mut self) -> Result<(Tok, Loc), Diagnostic> {
        self.skip_ws()?;
        let loc = self.loc();
        let Some(c) = self.peek_char(0) else {
            return Ok((Tok::Eof, loc));
        };
        if is_ident_start(c) {
            let mut s = String::new();
            while let Some(c) = self.peek_char(0).filter(|&c| is_ident_char(c)) {
                s.push(c);
                self.bump();
            }
            return Ok((Tok::Ident(s), loc));
        }
        if c.is_ascii_digit() {
            let mut s = String::new();
            while let Some(c) = self
                .peek_char(0)
                .filter(|c| c.is_ascii_alphanumeric() || *c == '_')
            {
                s.push(c);
                self.bump();
            }
            return match parse_number(&s) {
                Some(v) => Ok((Tok::Num(v), loc)),
                None => self.err(&loc, format!("bad number `{s}`")),
            };
        }
        if c == '"' {
            let (s, l) = self.raw_word()?.unwrap_or((String::new(), loc));
            return Ok((Tok::Str(s), l));
        }
        self.bump();
        if c == '<' && self.peek_char(0) == Some('<') {
            self.bump();
            return Ok((Tok::Shl, loc));
        }
        if c == '>' && self.peek_char(0) == Some('>') {
            self.bump();
            return Ok((Tok::Shr, loc));
        }
        if "{}():=,>;+-*/%&|^~<!".contains(c) {
            return Ok((Tok::Punct(c), loc));
        }
        self.err(&loc, format!("unexpected character `{}`", c.escape_debug()))
    }

    pub(super) fn peek_tok(&mut self, k: usize) -> Result<&(Tok, Loc), Diagnostic> {
        while self.ahead.len() <= k {
            let t = self.lex()?;
            self.ahead.push(t);
        }
        Ok(&self.ahead[k])
    }
    pub(super) fn next_tok(&mut self) -> Result<(Tok, Loc), Diagnostic> {
        if self.ahead.is_empty() {
            self.lex()
        } else {
            Ok(self.ahead.remove(0))
        }
    }
    pub(super) fn is_punct(&mut self, k: usize, c: char) -> Result<bool, Diagnostic> {
        Ok(self.peek_tok(k)?.0 == Tok::Punct(c))
    }
    pub(super) fn expect_punct(&mut self, c: char, what: &str) -> Result<Loc, Diagnostic> {
        let (t, l) = self.next_tok()?;
        if t == Tok::Punct(c) {
            Ok(l)
        } else {
            self.err(&l, format!("expected `{c}` {what}, found {}", t.describe()))
        }
    }
    pub(super) fn eat_punct(&mut self, c: char) -> Result<bool, Diagnostic> {
        if self.is_punct(0, c)? {
            self.next_tok()?;
            Ok(true)
        } else {
            Ok(false)
        }
    }
    /// A name: identifier or quoted string.
    pub(super) fn name(&mut self, what: &str) -> Result<(String, Loc), Diagnostic> {
        let (t, l) = self.next_tok()?;
        match t {
            Tok::Ident(s) | Tok::Str(s) => Ok((s, l)),
            t => self.err(&l, format!("expected {what}, found {}", t.describe())),
        }
    }
    pub(super) fn peek_ident(&mut self, k: usize) -> Result<Option<String>, Diagnostic> {
        Ok(match &self.peek_tok(k)?.0 {
            Tok::Ident(s) => Some(s.clone()),
            _ => None,
        })
    }
}
