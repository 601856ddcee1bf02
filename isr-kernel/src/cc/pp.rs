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

    /// Read the arguments of an invocation of `m` (the `(` already read).
    fn collect_args(&mut self, name: &Token, m: &Macro) -> Option<(Vec<Vec<Token>>, Token)> {
        let np = m.params.as_ref().map_or(0, |p| p.len());
        let mut args: Vec<Vec<Token>> = vec![Vec::new()];
        let mut depth = 0usize;
        loop {
            let Some(t) = self.next_raw() else {
                self.err(name.loc, format!("unterminated argument list invoking macro `{}` (expected `)`)", name.text));
                self.fatal = true;
                return None;
            };
            if t.is("(") {
                depth += 1;
                if depth > MAX_ARG_NESTING {
                    // Before copying them: each level of F(F(…)) would copy the rest again.
                    self.err(name.loc, format!("macro arguments nested too deeply (more than {MAX_ARG_NESTING} levels of parentheses)"));
                    self.fatal = true;
                    return None;
                }
            } else if t.is(")") {
                if depth == 0 {
                    // `F()` is one empty argument, which is right for a one-parameter macro
                    // and means no arguments for a zero-parameter one.
                    if np == 0 && args.len() == 1 && args[0].is_empty() {
                        args.clear();
                    }
                    let ok = if m.variadic { args.len() + 1 >= np } else { args.len() == np };
                    if !ok {
                        self.err(
                            name.loc,
                            format!(
                                "macro `{}` takes {} argument{}, but {} {} given",
                                name.text,
                                np,
                                if np == 1 { "" } else { "s" },
                                args.len(),
                                if args.len() == 1 { "was" } else { "were" }
                            ),
                        );
                        return None;
                    }
                    while args.len() < np {
                        args.push(Vec::new());
                    }
                    return Some((args, t));
                }
                depth -= 1;
            } else if t.is(",") && depth == 0 && !(m.variadic && args.len() >= np) {
                args.push(Vec::new());
                continue;
            }
            if let Some(a) = args.last_mut() {
                a.push(t);
            }
        }
    }

    /// Fully macro-expand a token list in isolation (a macro argument, an `#if` line).
    fn expand_list(&mut self, toks: Vec<Token>, at: Loc) -> Vec<Token> {
        if self.nesting >= MAX_ARG_NESTING {
            self.err(at, "macro arguments nested too deeply (more than 200 levels)");
            self.fatal = true;
            return Vec::new();
        }
        self.nesting += 1;
        let saved = std::mem::replace(&mut self.pending, toks.into_iter().rev().collect());
        let was = std::mem::replace(&mut self.isolated, true);
        let mut out = Vec::new();
        while let Some(t) = self.next() {
            out.push(t);
        }
        self.isolated = was;
        self.pending = saved;
        self.nesting -= 1;
        out
    }

    fn param_index(m: &Macro, t: &Token) -> Option<usize> {
        if t.kind != Kind::Ident {
            return None;
        }
        let ps = m.params.as_ref()?;
        if m.variadic && &*t.text == "__VA_ARGS__" {
            return Some(ps.len());
        }
        ps.iter().position(|p| **p == *t.text)
    }

    /// Substitute the arguments into the body (`#`, `##`, expanded parameters), every
    /// result token getting hide set `hs`.
    fn subst(&mut self, m: &Macro, args: &[Vec<Token>], hs: &HideSet, call: &Token) -> Vec<Token> {
        let arg = |i: usize| -> &[Token] {
            // The variadic arguments are one argument (`__VA_ARGS__`), the last.
            args.get(i).map_or(&[][..], |v| v.as_slice())
        };
        let mut out: Vec<Token> = Vec::new();
        let mut paste = false;
        let body = &m.body;
        let mut i = 0;
        while i < body.len() {
            let t = &body[i];
            let mut items: Vec<Token>;
            if m.params.is_some() && t.is("#") {
                if let Some(p) = body.get(i + 1).and_then(|n| Self::param_index(m, n)) {
                    items = vec![stringify(arg(p), call.loc)];
                    i += 2;
                } else {
                    items = vec![t.clone()];
                    i += 1;
                }
            } else if t.is("##") {
                paste = true;
                i += 1;
                continue;
            } else if let Some(p) = Self::param_index(m, t) {
                let next_paste = body.get(i + 1).is_some_and(|n| n.is("##"));
                items = if paste || next_paste { arg(p).to_vec() } else { self.expand_list(arg(p).to_vec(), call.loc) };
                if let Some(f) = items.first_mut() {
                    f.space = t.space;
                }
                i += 1;
            } else {
                items = vec![t.clone()];
                i += 1;
            }
            if paste {
                paste = false;
                if !items.is_empty() {
                    if let Some(last) = out.pop() {
                        let text = format!("{}{}", last.text, items[0].text);
                        match lex::lex(&text, call.loc.file) {
                            Ok(v) if v.len() == 1 => {
                                let mut n = v[0].clone();
                                n.space = last.space;
                                n.hide = last.hide.clone();
                                items[0] = n;
                            }
                            _ => {
                                self.err(call.loc, format!("pasting `{}` and `{}` does not give a valid token", last.text, items[0].text));
                                out.push(last);
                            }
                        }
                    }
                }
            }
            out.extend(items);
        }
        for t in &mut out {
            t.hide = union(&t.hide, hs);
            t.bol = false;
        }
        out
    }

    // ------------------------------------------------------------------ directives

    fn directive(&mut self, hash: Loc, line: Vec<Token>) {
        let Some(first) = line.first() else { return }; // the null directive
        let name = first.text.to_string();
        let active = self.active();
        let rest: Vec<Token> = line[1..].to_vec();
        match name.as_str() {
            "if" | "ifdef" | "ifndef" => {
                let v = if !active {
                    false
                } else if name == "if" {
                    self.eval_if(first.loc, rest)
                } else {
                    match rest.first() {
                        Some(t) if t.kind == Kind::Ident => self.macros.contains_key(&t.text) == (name == "ifdef"),
                        _ => {
                            self.err(first.loc, format!("#{name} expects a macro name"));
                            false
                        }
                    }
                };
                if let Some(s) = self.stack.last_mut() {
                    s.conds.push(Cond { parent: active, taken: v || !active, active: v && active, seen_else: false, loc: hash });
                }
            }
            "elif" | "else" | "endif" => self.cond_branch(&name, first.loc, rest),
            _ if !active => {}
            "define" => self.define(first.loc, rest),
            "undef" => match rest.first() {
                Some(t) if t.kind == Kind::Ident => {
                    self.macros.remove(&t.text);
                }
                _ => self.err(first.loc, "#undef expects a macro name"),
            },
            "include" => self.include(first.loc, rest),
            "error" => {
                let text: Vec<String> = rest.iter().map(|t| t.text.to_string()).collect();
                self.err(first.loc, format!("#error {}", text.join(" ")));
            }
            "warning" => {
                let text: Vec<String> = rest.iter().map(|t| t.text.to_string()).collect();
                self.warnings.push(Msg::warning(first.loc, format!("#warning {}", text.join(" "))));
            }
            // TI's pragmas (CODE_SECTION, DATA_SECTION, FUNC_…) only place or annotate; the
            // small model needs none of them.
            "pragma" | "line" | "ident" => {}
            _ if first.kind == Kind::Number => {} // `# 12 "file"` line markers
            _ => self.err(first.loc, format!("unknown preprocessing directive `#{name}`")),
        }
    }

    fn cond_branch(&mut self, name: &str, loc: Loc, rest: Vec<Token>) {
        let Some(top) = self.stack.last().and_then(|s| s.conds.last()) else {
            self.err(loc, format!("#{name} without #if"));
            return;
        };
        let (parent, taken, seen_else) = (top.parent, top.taken, top.seen_else);
        match name {
            "endif" => {
                if let Some(s) = self.stack.last_mut() {
                    s.conds.pop();
                }
            }
            "else" | "elif" if seen_else => self.err(loc, format!("#{name} after #else")),
            "else" => {
                if let Some(c) = self.stack.last_mut().and_then(|s| s.conds.last_mut()) {
                    c.active = parent && !taken;
                    c.taken = true;
                    c.seen_else = true;
                }
            }
            _ => {
                let v = if parent && !taken { self.eval_if(loc, rest) } else { false };
                if let Some(c) = self.stack.last_mut().and_then(|s| s.conds.last_mut()) {
                    c.active = v;
                    c.taken |= v;
                }
            }
        }
    }

    fn define(&mut self, loc: Loc, rest: Vec<Token>) {
        let Some(n) = rest.first() else {
            self.err(loc, "#define expects a macro name");
            return;
        };
        if n.kind != Kind::Ident {
            self.err(n.loc, format!("macro name must be an identifier, found `{}`", n.text));
            return;
        }
        if &*n.text == "defined" {
            self.err(n.loc, "`defined` cannot be used as a macro name");
            return;
        }
        let mut i = 1;
        let mut params = None;
        let mut variadic = false;
        if rest.get(1).is_some_and(|t| t.is("(") && !t.space) {
            let mut ps: Vec<Rc<str>> = Vec::new();
            i = 2;
            loop {
                match rest.get(i) {
                    Some(t) if t.is(")") && ps.is_empty() => {
                        i += 1;
                        break;
                    }
                    Some(t) if t.is("...") => {
                        variadic = true;
                        if !rest.get(i + 1).is_some_and(|t| t.is(")")) {
                            self.err(t.loc, "expected `)` after `...` in the macro parameter list");
                            return;
                        }
                        i += 2;
                        break;
                    }
                    Some(t) if t.kind == Kind::Ident => {
                        if ps.contains(&t.text) {
                            self.err(t.loc, format!("duplicate macro parameter `{}`", t.text));
                            return;
                        }
                        ps.push(t.text.clone());
                        match rest.get(i + 1) {
                            Some(c) if c.is(",") => i += 2,
                            Some(c) if c.is(")") => {
                                i += 2;
                                break;
                            }
                            Some(c) => {
                                self.err(c.loc, format!("expected `,` or `)` in the macro parameter list, found `{}`", c.text));
                                return;
                            }
                            None => {
                                self.err(t.loc, "expected `)` to end the macro parameter list");
                                return;
                            }
                        }
                    }
                    Some(t) => {
                        self.err(t.loc, format!("expected a parameter name in the macro parameter list, found `{}`", t.text));
                        return;
                    }
                    None => {
                        self.err(n.loc, "expected `)` to end the macro parameter list");
                        return;
                    }
                }
            }
            params = Some(ps);
        }
        let body: Vec<Token> = rest[i.min(rest.len())..].to_vec();
        if let (Some(f), Some(l)) = (body.first(), body.last()) {
            if f.is("##") || l.is("##") {
                self.err(f.loc, "`##` cannot be at either end of a macro body");
                return;
            }
        }
        let m = Macro { params, variadic, body, builtin: None };
        if params_is_fn(&m) {
            for (k, t) in m.body.iter().enumerate() {
                if t.is("#") && m.body.get(k + 1).is_none_or(|n| Self::param_index(&m, n).is_none()) {
                    self.err(t.loc, "`#` in a function-like macro must be followed by a parameter name");
                    return;
                }
            }
        }
        self.macros.insert(n.text.clone(), Rc::new(m));
    }

    fn include(&mut self, loc: Loc, rest: Vec<Token>) {
        let mut toks = rest;
        if toks.first().is_some_and(|t| t.kind == Kind::Ident) {
            toks = self.expand_list(toks, loc); // computed include (C89 §3.8.2)
        }
        let (name, angled) = match toks.first() {
            Some(t) if t.kind == Kind::Str => (t.text[1..t.text.len() - 1].to_string(), false),
            Some(t) if t.is("<") => {
                let mut s = String::new();
                let mut closed = false;
                for (k, x) in toks[1..].iter().enumerate() {
                    if x.is(">") {
                        closed = true;
                        break;
                    }
                    if x.space && k > 0 {
                        s.push(' ');
                    }
                    s.push_str(&x.text);
                }
                if !closed {
                    self.err(t.loc, "expected `>` to end the header name");
                    return;
                }
                (s, true)
            }
            _ => {
                self.err(loc, "#include expects \"FILE\" or <FILE>");
                return;
            }
        };
        if self.stack.len() >= MAX_INCLUDE_DEPTH {
            self.err(loc, "#include nested too deeply (more than 64 levels)");
            self.fatal = true;
            return;
        }
        let from = self.files.get(loc.file as usize).cloned().unwrap_or_default();
        match (self.loader)(&name, angled, &from) {
            Ok((disp, text)) => {
                let f = self.add_file(&disp, &text);
                match lex::lex(&text, f) {
                    Ok(t) => self.stack.push(Src { toks: t, pos: 0, conds: Vec::new() }),
                    Err(e) => {
                        self.errors.push(e);
                        self.fatal = true;
                    }
                }
            }
            Err(e) => {
                self.err(loc, e);
                self.fatal = true;
            }
        }
    }

    // ------------------------------------------------------------------ #if expressions

    fn eval_if(&mut self, loc: Loc, rest: Vec<Token>) -> bool {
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

fn params_is_fn(m: &Macro) -> bool {
    m.params.is_some()
}

/// `#x`: the argument's spelling as a string literal (C89 §3.8.3.2).
fn stringify(arg: &[Token], loc: Loc) -> Token {
    let mut s = String::from("\"");
    for (k, t) in arg.iter().enumerate() {
        if k > 0 && t.space {
            s.push(' ');
        }
        if matches!(t.kind, Kind::Str | Kind::Char) {
            s.push_str(&t.text.replace('\\', "\\\\").replace('"', "\\\""));
        } else {
            s.push_str(&t.text);
        }
    }
    s.push('"');
    tok(Kind::Str, &s, loc)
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
                    match super::parse::parse_int_literal(&t.text) {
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
