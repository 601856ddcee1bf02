//! The lexer shared by both files: words, strings, punctuation and `;` comments (a comment
//! after an entry is its label), each token with its `line:col`; and the number forms
//! (`…h` and `0x` hex, decimal).

use super::*;
use std::iter::Peekable;
use std::str::Chars;

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    /// A run of characters other than blanks and `{ } : , ; "`.
    Word(String),
    Colon,
    Comma,
    LBrace,
    RBrace,
    /// `"…"` (board000.cfg names; not used by netapi.cfg itself).
    Str(String),
    /// `; text` (text trimmed).
    Comment(String),
    Eof,
}

#[derive(Debug, Clone)]
pub(super) struct Token {
    pub(super) tok: Tok,
    pub(super) pos: Pos,
}

pub(super) fn describe(t: &Tok) -> String {
    match t {
        Tok::Word(w) => format!("`{w}`"),
        Tok::Colon => "`:`".into(),
        Tok::Comma => "`,`".into(),
        Tok::LBrace => "`{`".into(),
        Tok::RBrace => "`}`".into(),
        Tok::Str(s) => format!("string \"{s}\""),
        Tok::Comment(_) => "a comment".into(),
        Tok::Eof => "end of file".into(),
    }
}

/// Tokenize a netapi.cfg file: one arm per token class (the longer ones in `comment`,
/// `string` and `word`), so every error names its line and column from one place.
pub(super) fn lex(text: &str, file: &str) -> Result<Vec<Token>, CfgError> {
    let mut out = Vec::new();
    let mut line = 1u32;
    let mut col = 1u32;
    let mut it = text.chars().peekable();
    let err = |pos: Pos, m: String| CfgError {
        file: file.to_string(),
        pos,
        message: m,
    };
    while let Some(&c) = it.peek() {
        let pos = Pos { line, col };
        match c {
            '\n' => {
                it.next();
                line += 1;
                col = 1;
            }
            c if c.is_whitespace() => {
                it.next();
                col += 1;
            }
            ';' => {
                let s = comment(&mut it, &mut col);
                out.push(Token {
                    tok: Tok::Comment(s.trim().to_string()),
                    pos,
                });
            }
            '{' | '}' | ':' | ',' => {
                it.next();
                col += 1;
                let tok = match c {
                    '{' => Tok::LBrace,
                    '}' => Tok::RBrace,
                    ':' => Tok::Colon,
                    _ => Tok::Comma,
                };
                out.push(Token { tok, pos });
            }
            '"' => {
                let Some(s) = string(&mut it, &mut col) else {
                    return Err(err(
                        pos,
                        "unterminated string (no closing `\"` on this line)".into(),
                    ));
                };
                out.push(Token {
                    tok: Tok::Str(s),
                    pos,
                });
            }
            c if c.is_control() => {
                return Err(err(
                    pos,
                    format!("unexpected control character U+{:04X}", c as u32),
                ));
            }
            _ => {
                let s = word(&mut it, &mut col);
                out.push(Token {
                    tok: Tok::Word(s),
                    pos,
                });
            }
        }
    }
    out.push(Token {
        tok: Tok::Eof,
        pos: Pos { line, col },
    });
    Ok(out)
}

/// The text of a `;` comment after the `;` (the rest of the line, not trimmed yet).
fn comment(it: &mut Peekable<Chars<'_>>, col: &mut u32) -> String {
    let mut s = String::new();
    it.next();
    *col += 1;
    while let Some(&d) = it.peek() {
        if d == '\n' {
            break;
        }
        s.push(d);
        it.next();
        *col += 1;
    }
    s
}

/// The text of a `"…"` string; `None` when the line or the file ends before its `"`.
fn string(it: &mut Peekable<Chars<'_>>, col: &mut u32) -> Option<String> {
    it.next();
    *col += 1;
    let mut s = String::new();
    loop {
        match it.next() {
            Some('"') => {
                *col += 1;
                break;
            }
            Some('\n') | None => return None,
            Some(d) => {
                s.push(d);
                *col += 1;
            }
        }
    }
    Some(s)
}

/// A word: characters up to a blank, a control character or one of `{ } : , ; "`.
fn word(it: &mut Peekable<Chars<'_>>, col: &mut u32) -> String {
    let mut s = String::new();
    while let Some(&d) = it.peek() {
        if d.is_whitespace() || matches!(d, '{' | '}' | ':' | ',' | ';' | '"') || d.is_control() {
            break;
        }
        s.push(d);
        it.next();
        *col += 1;
    }
    s
}

/// A number as the file writes it: `0300h` / `0002FF800h` (hex, trailing `h`, leading
/// digit), `0x300` (accepted too), or decimal `50`.
pub(super) fn parse_number(w: &str) -> Result<u32, String> {
    let bad = || format!("`{w}` is not a number (hex is written like 0300h, decimal like 50)");
    let (digits, radix) = if let Some(h) = w.strip_suffix(['h', 'H']) {
        if !h.starts_with(|c: char| c.is_ascii_digit()) {
            return Err(format!(
                "hex number `{w}` must start with a digit (write 0{w})"
            ));
        }
        (h, 16)
    } else if let Some(h) = w.strip_prefix("0x").or_else(|| w.strip_prefix("0X")) {
        (h, 16)
    } else {
        (w, 10)
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return Err(bad());
    }
    u32::from_str_radix(digits, radix).map_err(|_| format!("number `{w}` does not fit in 32 bits"))
}
