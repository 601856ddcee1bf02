//! Macro expansion (C89 §3.8.3): arguments collected and fully expanded, the replacement
//! list substituted with `#` (stringizing) and `##` (pasting), hide sets extended (Prosser's
//! algorithm, the doc of [`super`]).

use super::*;

impl Pp<'_, '_> {
    /// Read the arguments of an invocation of `m` (the `(` already read).
    pub(super) fn collect_args(&mut self, name: &Token, m: &Macro) -> Option<(Vec<Vec<Token>>, Token)> {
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
    pub(super) fn expand_list(&mut self, toks: Vec<Token>, at: Loc) -> Vec<Token> {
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

    pub(super) fn param_index(m: &Macro, t: &Token) -> Option<usize> {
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
    pub(super) fn subst(&mut self, m: &Macro, args: &[Vec<Token>], hs: &HideSet, call: &Token) -> Vec<Token> {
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
