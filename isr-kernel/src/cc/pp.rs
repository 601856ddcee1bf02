//! The preprocessor (C89 §3.8): `#include` (quoted and angled, DOS paths mapped to our
//! headers by file name — see [`super::headers`]), `#define` object- and function-like
//! macros (`#`, `##`, `__VA_ARGS__`), `#undef`, `#if/#ifdef/#ifndef/#elif/#else/#endif`
//! with `defined` and integer constant expressions, `#error`, `#line` and `#pragma`
//! (ignored, as TI's pragmas only place code and data).
//!
//! Macro expansion follows Prosser's algorithm (the one the C standard's rescanning rules
//! were written from): every token carries a hide set of the macros it came out of, and a
//! name in its own hide set is not expanded again. Expanded tokens keep the position of the
//! macro invocation, so diagnostics point at the line the user wrote.
//!
//! Limits (errors, never a hang or a stack overflow): 64 nested includes, 200 nested
//! macro-argument expansions, 2 million tokens out of macro expansion.
//!
//! Split by job: `expand` (macro arguments, substitution, `#`/`##`), `directives` (`#define`,
//! `#include`, conditionals, ...), `ifexpr` (`#if` expressions); the token stream with its
//! hide sets is here.

mod directives;
mod expand;
mod ifexpr;

use std::collections::HashMap;
use std::rc::Rc;

use super::diag::{Loc, Msg};
use super::lex::{self, HideSet, Kind, Token};

/// Resolves an `#include`: `(name as written, angled, including file's name)` →
/// `(name for diagnostics, text)`, or an error message.
pub type Loader<'a> = dyn FnMut(&str, bool, &str) -> Result<(String, String), String> + 'a;

/// The result: C tokens (directives done, macros expanded) and the file table.
pub struct Output {
    pub tokens: Vec<Token>,
    /// File names by `Loc::file`.
    pub files: Vec<String>,
    /// File texts by `Loc::file` (for the `-s` listing).
    pub texts: Vec<String>,
    /// Index of the main file.
    pub main: u32,
    pub warnings: Vec<Msg>,
}

struct Macro {
    /// `None` for object-like macros.
    params: Option<Vec<Rc<str>>>,
    variadic: bool,
    body: Vec<Token>,
    builtin: Option<Builtin>,
}

#[derive(Clone, Copy)]
enum Builtin {
    Line,
    File,
}

struct Cond {
    /// Whether the enclosing region is active.
    parent: bool,
    /// Whether some branch of this conditional has been taken.
    taken: bool,
    active: bool,
    seen_else: bool,
    loc: Loc,
}

struct Src {
    toks: Vec<Token>,
    pos: usize,
    conds: Vec<Cond>,
}

const MAX_INCLUDE_DEPTH: usize = 64;
const MAX_ARG_NESTING: usize = 200;
const MAX_EXPANDED: usize = 2_000_000;
/// Deepest macro-within-macro expansion (the size of a token's hide set).
const MAX_MACRO_DEPTH: usize = 4096;

struct Pp<'l, 'a> {
    files: Vec<String>,
    texts: Vec<String>,
    stack: Vec<Src>,
    macros: HashMap<Rc<str>, Rc<Macro>>,
    /// Tokens to read before the sources, in reverse order (`pop` gives the next).
    pending: Vec<Token>,
    /// Reading a macro argument: stop at the end of `pending` instead of reading the sources.
    isolated: bool,
    nesting: usize,
    expanded: usize,
    loader: &'l mut Loader<'a>,
    errors: Vec<Msg>,
    warnings: Vec<Msg>,
    /// Set when a fatal error (limit, unreadable include) stops the preprocessor.
    fatal: bool,
}

/// Preprocess `src` (named `name`). `defines` are `-D` options: `(NAME, value)`.
pub fn preprocess(
    src: &str,
    name: &str,
    defines: &[(String, String)],
    loader: &mut Loader<'_>,
) -> Result<Output, (Vec<Msg>, Vec<String>)> {
    let mut pp = Pp {
        files: Vec::new(),
        texts: Vec::new(),
        stack: Vec::new(),
        macros: HashMap::new(),
        pending: Vec::new(),
        isolated: false,
        nesting: 0,
        expanded: 0,
        loader,
        errors: Vec::new(),
        warnings: Vec::new(),
        fatal: false,
    };
    pp.predefine(defines);
    let main = pp.add_file(name, src);
    match lex::lex(src, main) {
        Ok(t) => pp.stack.push(Src { toks: t, pos: 0, conds: Vec::new() }),
        Err(e) => return Err((vec![e], pp.files)),
    }
    let mut tokens = Vec::new();
    while let Some(t) = pp.next() {
        if pp.fatal {
            break;
        }
        tokens.push(t);
    }
    if pp.errors.is_empty() {
        Ok(Output { tokens, files: pp.files, texts: pp.texts, main, warnings: pp.warnings })
    } else {
        let mut e = pp.errors;
        e.extend(pp.warnings);
        Err((e, pp.files))
    }
}

fn tok(kind: Kind, text: &str, loc: Loc) -> Token {
    Token { kind, text: text.into(), loc, bol: false, space: true, hide: None }
}

fn union(a: &HideSet, b: &HideSet) -> HideSet {
    match (a, b) {
        (None, x) | (x, None) => x.clone(),
        (Some(a), Some(b)) => {
            let mut v: Vec<Rc<str>> = a.to_vec();
            for n in b.iter() {
                if !v.contains(n) {
                    v.push(n.clone());
                }
            }
            Some(Rc::new(v))
        }
    }
}

fn intersect(a: &HideSet, b: &HideSet) -> HideSet {
    match (a, b) {
        (Some(a), Some(b)) => {
            let v: Vec<Rc<str>> = a.iter().filter(|n| b.contains(n)).cloned().collect();
            if v.is_empty() {
                None
            } else {
                Some(Rc::new(v))
            }
        }
        _ => None,
    }
}

impl Pp<'_, '_> {
    fn add_file(&mut self, name: &str, text: &str) -> u32 {
        self.files.push(name.to_string());
        self.texts.push(text.to_string());
        (self.files.len() - 1) as u32
    }

    fn err(&mut self, loc: Loc, m: impl Into<String>) {
        self.errors.push(Msg::error(loc, m));
    }

    fn predefine(&mut self, defines: &[(String, String)]) {
        let mut text = String::new();
        // TI's cl30 -v40 predefines these (target identification macros).
        text.push_str("#define _TMS320C40 1\n#define _TMS320C4x 1\n#define __STDC__ 1\n");
        for (n, v) in defines {
            text.push_str(&format!("#define {n} {v}\n"));
        }
        let f = self.add_file("<command line>", &text);
        for (n, b) in [("__LINE__", Builtin::Line), ("__FILE__", Builtin::File)] {
            self.macros.insert(n.into(), Rc::new(Macro { params: None, variadic: false, body: Vec::new(), builtin: Some(b) }));
        }
        match lex::lex(&text, f) {
            Ok(t) => {
                self.stack.push(Src { toks: t, pos: 0, conds: Vec::new() });
                while self.next().is_some() {}
            }
            Err(e) => self.errors.push(e),
        }
        self.stack.clear();
    }

    fn active(&self) -> bool {
        self.stack.last().and_then(|s| s.conds.last()).is_none_or(|c| c.active)
    }

    /// The next token before macro expansion: from `pending`, else from the sources
    /// (running directives and skipping inactive regions).
    fn next_raw(&mut self) -> Option<Token> {
        loop {
            if let Some(t) = self.pending.pop() {
                return Some(t);
            }
            if self.isolated || self.fatal {
                return None;
            }
            let src = self.stack.last_mut()?;
            if src.pos >= src.toks.len() {
                let src = self.stack.pop()?;
                for c in src.conds.iter().rev() {
                    self.errors.push(Msg::error(c.loc, "unterminated conditional directive (expected `#endif` before the end of the file)"));
                }
                continue;
            }
            let t = src.toks[src.pos].clone();
            src.pos += 1;
            if t.bol && &*t.text == "#" && t.kind == Kind::Punct {
                let mut line = Vec::new();
                while let Some(n) = src.toks.get(src.pos) {
                    if n.bol {
                        break;
                    }
                    line.push(n.clone());
                    src.pos += 1;
                }
                self.directive(t.loc, line);
                continue;
            }
            if !self.active() {
                continue;
            }
            return Some(t);
        }
    }

    /// The next fully macro-expanded token.
    fn next(&mut self) -> Option<Token> {
        loop {
            let t = self.next_raw()?;
            if t.kind != Kind::Ident || t.hidden(&t.text) {
                return Some(t);
            }
            let Some(m) = self.macros.get(&t.text).cloned() else { return Some(t) };
            if let Some(b) = m.builtin {
                let mut r = match b {
                    Builtin::Line => tok(Kind::Number, &t.loc.line.to_string(), t.loc),
                    Builtin::File => {
                        let f = self.files.get(t.loc.file as usize).cloned().unwrap_or_default();
                        tok(Kind::Str, &format!("\"{}\"", f.replace('\\', "\\\\").replace('"', "\\\"")), t.loc)
                    }
                };
                r.space = t.space;
                r.bol = t.bol;
                return Some(r);
            }
            self.expanded += 1;
            if self.expanded > MAX_EXPANDED {
                self.err(t.loc, "macro expansion too large (more than 2 million tokens; recursive macros?)");
                self.fatal = true;
                return None;
            }
            let name: Rc<str> = t.text.clone();
            // Chained macros (`#define A2 A1+1`, …) hide one more name per level; the hide
            // sets are copied per level, so the depth is bounded (issue #20: 100,000 chained
            // #defines took minutes).
            if t.hide.as_ref().is_some_and(|h| h.len() >= MAX_MACRO_DEPTH) {
                self.err(t.loc, format!("macro expansion nested more than {MAX_MACRO_DEPTH} deep (a chain of #defines?)"));
                self.fatal = true;
                return None;
            }
            let body = if m.params.is_none() {
                let hs = union(&t.hide, &Some(Rc::new(vec![name.clone()])));
                self.subst(&m, &[], &hs, &t)
            } else {
                // Function-like: only a following `(` makes an invocation.
                let Some(n) = self.next_raw() else { return Some(t) };
                if !n.is("(") {
                    self.pending.push(n);
                    return Some(t);
                }
                let (args, rparen) = self.collect_args(&t, &m)?;
                let hs = union(&intersect(&t.hide, &rparen.hide), &Some(Rc::new(vec![name.clone()])));
                self.subst(&m, &args, &hs, &t)
            };
            self.expanded += body.len();
            for mut b in body.into_iter().rev() {
                b.loc = t.loc;
                self.pending.push(b);
            }
            if let Some(first) = self.pending.last_mut() {
                first.space = t.space;
                first.bol = false;
            }
        }
    }
}
