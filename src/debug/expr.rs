//! Debugger expressions (`? EXPR`, `wa`, `set`, addresses): C operators on 32-bit words
//! over numbers, registers, symbols and memory.
//!
//! - numbers: decimal `123`, hex `0x7B` or TI's `7Bh`/`07BH`; a float literal (`0.5`,
//!   `-1e-3`) only as the whole value of an expression (there is no float arithmetic);
//! - registers: the C40's (C4x guide ch. 3): `R0`–`R11` (40 bits: the float view is the
//!   extended value), `AR0`–`AR7`, `DP`, `IR0`, `IR1`, `BK`, `SP`, `ST`, `DIE`, `IIE`,
//!   `IIF`, `RS`, `RE`, `RC`, `IVTP`, `TVTP`, and `PC`; `CLK`, the cycle counter. The C3x
//!   names `IE`/`IF`/`IOF` are errors naming the C40's;
//! - symbols: with or without C's `_`; in a value a data symbol is its variable (the word
//!   at its address, as in C), a code symbol its address; `&SYM` is the address,
//!   `SYM[i]` the word at address + i, `*EXPR` the word at an address. Where the command
//!   wants an address (`mem`, `dasm`, `ba`, `wp`, `disp`), every symbol is its address;
//! - members of a struct/union global (from its COFF structure records): `state.a.x`,
//!   `pts[i + 1].y`, `state.w[2]` are the member's word (its address where the command
//!   wants one, and after `&`); a member that is itself a struct is its first word;
//! - operators, C's precedence: unary `- ~ ! * &`, `* / %`, `+ -`, `<< >>` (arithmetic),
//!   `&`, `^`, `|`; parentheses.

use c40_emulator::float::F40;

/// A value: a 32-bit word (an R register's also carries its 40-bit form), or a float
/// literal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Val {
    Word { bits: u32, ext: Option<F40> },
    Float(f64),
}

impl Val {
    pub fn word(bits: u32) -> Val {
        Val::Word { bits, ext: None }
    }

    fn int(self) -> Result<i64, String> {
        match self {
            Val::Word { bits, .. } => Ok(bits as i32 as i64),
            Val::Float(_) => Err("a float literal must be the whole value (there is no float arithmetic)".into()),
        }
    }
}

/// What an expression reads: the debugger's view of the chip and the program.
pub trait Env {
    /// A register or pseudo-register by name (any case); `None`: not a register name.
    fn reg(&self, name: &str) -> Option<Result<Val, String>>;
    /// A symbol: (address, names code).
    fn sym(&self, name: &str) -> Option<(u32, bool)>;
    /// The word at `addr` (an error names the address).
    fn mem(&self, addr: u32) -> Result<u32, String>;
    /// The address of a member path from symbol `name` (`None`: the symbol is not a
    /// struct/union object; an error names the member and the tag, or the bounds).
    fn member(&self, _name: &str, _steps: &[Step]) -> Option<Result<u32, String>> {
        None
    }
}

pub use c40_loader::coff::Step;

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(i64),
    Float(f64),
    Ident(String),
    Op(&'static str),
}

const OPS: [&str; 18] = ["<<", ">>", "+", "-", "*", "/", "%", "&", "|", "^", "~", "!", "(", ")", "[", "]", ",", "."];

fn lex(s: &str) -> Result<Vec<Tok>, String> {
    let b = s.as_bytes();
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let c = b[i] as char;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c.is_ascii_digit() || (c == '.' && b.get(i + 1).is_some_and(|d| d.is_ascii_digit())) {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'.' || ((b[i] == b'-' || b[i] == b'+') && matches!(b[i - 1], b'e' | b'E') && !s[start..i].starts_with("0x") && !s[start..i].starts_with("0X"))) {
                i += 1;
            }
            out.push(number(&s[start..i])?);
            continue;
        }
        if c.is_ascii_alphabetic() || c == '_' || c == '$' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_' || b[i] == b'$' || b[i] == b'.') {
                i += 1;
            }
            out.push(Tok::Ident(s[start..i].to_string()));
            continue;
        }
        match OPS.iter().find(|o| s[i..].starts_with(**o)) {
            Some(o) => {
                out.push(Tok::Op(o));
                i += o.len();
            }
            None => return Err(format!("unexpected `{}` in `{s}`", &s[i..].chars().next().unwrap_or(' '))),
        }
    }
    Ok(out)
}

/// A number token: decimal, `0x` hex, TI's `…h` hex, or a float literal.
fn number(t: &str) -> Result<Tok, String> {
    let bad = || format!("`{t}` is not a number");
    let hex = |h: &str| u64::from_str_radix(h, 16).ok().filter(|v| *v <= u32::MAX as u64).map(|v| Tok::Num(v as i64));
    if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        return hex(h).ok_or_else(bad);
    }
    if let Some(h) = t.strip_suffix(['h', 'H']) {
        if h.bytes().all(|c| c.is_ascii_hexdigit()) && !h.is_empty() {
            return hex(h).ok_or_else(bad);
        }
    }
    if t.bytes().all(|c| c.is_ascii_digit()) {
        return t.parse::<u64>().ok().filter(|v| *v <= u32::MAX as u64).map(|v| Tok::Num(v as i64)).ok_or_else(|| format!("`{t}` does not fit in 32 bits"));
    }
    if t.contains(['.', 'e', 'E']) && !t.bytes().any(|c| c.is_ascii_alphabetic() && c != b'e' && c != b'E') {
        return t.parse::<f64>().ok().filter(|v| v.is_finite()).map(Tok::Float).ok_or_else(bad);
    }
    if t.bytes().all(|c| c.is_ascii_hexdigit()) {
        return Err(format!("`{t}`: a hex number needs 0x (0x{t}) or a trailing H ({t}H)"));
    }
    Err(bad())
}

struct Parser<'a> {
    toks: Vec<Tok>,
    i: usize,
    env: &'a dyn Env,
    /// Symbols are addresses (the command wants an address).
    addr: bool,
    text: &'a str,
}

/// Evaluate `text` as a value (`? EXPR`, `wa`, `set … = EXPR`).
pub fn eval(text: &str, env: &dyn Env) -> Result<Val, String> {
    run(text, env, false)
}

/// Evaluate `text` as an address (symbols are their addresses).
pub fn eval_addr(text: &str, env: &dyn Env) -> Result<u32, String> {
    match run(text, env, true)? {
        Val::Word { bits, .. } => Ok(bits),
        Val::Float(_) => Err(format!("`{text}`: an address, not a float")),
    }
}

/// `text` as a member path alone (`state.a.x`, `pts[i].y`, indexes evaluated): the symbol
/// and the steps; `None` when it is anything else (a bare symbol, an expression).
pub fn member_path(text: &str, env: &dyn Env) -> Option<(String, Vec<Step>)> {
    let toks = lex(text).ok()?;
    let Some(Tok::Ident(n)) = toks.first().cloned() else { return None };
    let mut p = Parser { toks, i: 1, env, addr: false, text };
    let r = p.steps(&n, 0).ok()??;
    (p.i == p.toks.len()).then_some(r)
}

fn run(text: &str, env: &dyn Env, addr: bool) -> Result<Val, String> {
    if text.trim().is_empty() {
        return Err("expected an expression".into());
    }
    let toks = lex(text)?;
    let mut p = Parser { toks, i: 0, env, addr, text };
    let v = p.binary(0, 0)?;
    if p.i != p.toks.len() {
        return Err(format!("`{text}`: unexpected `{}`", p.show(p.i)));
    }
    Ok(v)
}

/// The deepest nesting of an expression (unary operators, parentheses, brackets).
const MAX_DEPTH: usize = 200;

/// Binary operators by precedence level (lowest first).
const LEVELS: [&[&str]; 6] = [&["|"], &["^"], &["&"], &["<<", ">>"], &["+", "-"], &["*", "/", "%"]];

impl Parser<'_> {
    fn show(&self, i: usize) -> String {
        match self.toks.get(i) {
            Some(Tok::Num(n)) => n.to_string(),
            Some(Tok::Float(f)) => f.to_string(),
            Some(Tok::Ident(s)) => s.clone(),
            Some(Tok::Op(o)) => o.to_string(),
            None => "end".into(),
        }
    }

    fn peek_op(&self) -> Option<&'static str> {
        match self.toks.get(self.i) {
            Some(Tok::Op(o)) => Some(o),
            _ => None,
        }
    }

    fn expect(&mut self, op: &str) -> Result<(), String> {
        if self.peek_op() == Some(op) {
            self.i += 1;
            Ok(())
        } else {
            Err(format!("`{}`: expected `{op}` at `{}`", self.text, self.show(self.i)))
        }
    }

    /// `depth` counts every nesting (unary operators, parentheses, brackets), so that no
    /// input can recurse more than [`MAX_DEPTH`] levels: a script line of 100 000 `(` is an
    /// error, not a stack overflow.
    fn binary(&mut self, level: usize, depth: usize) -> Result<Val, String> {
        if level == LEVELS.len() {
            return self.unary(depth);
        }
        let mut v = self.binary(level + 1, depth)?;
        while let Some(op) = self.peek_op().filter(|o| LEVELS[level].contains(o)) {
            self.i += 1;
            let r = self.binary(level + 1, depth)?;
            let (a, b) = (v.int()?, r.int()?);
            let x = match op {
                "|" => a | b,
                "^" => a ^ b,
                "&" => a & b,
                "<<" => a.wrapping_shl((b & 63) as u32),
                ">>" => a.wrapping_shr((b & 63) as u32),
                "+" => a.wrapping_add(b),
                "-" => a.wrapping_sub(b),
                "*" => a.wrapping_mul(b),
                "/" | "%" if b == 0 => return Err(format!("`{}`: division by zero", self.text)),
                "/" => a.wrapping_div(b),
                _ => a.wrapping_rem(b),
            };
            v = Val::word(x as u32);
        }
        Ok(v)
    }

    fn unary(&mut self, depth: usize) -> Result<Val, String> {
        if depth > MAX_DEPTH {
            return Err(format!("`{}`: nested too deeply (more than {MAX_DEPTH} levels)", self.text));
        }
        match self.peek_op() {
            Some("-") => {
                self.i += 1;
                // `-0.5` stays a float literal
                if let Some(Tok::Float(f)) = self.toks.get(self.i) {
                    let f = *f;
                    self.i += 1;
                    return Ok(Val::Float(-f));
                }
                let v = self.unary(depth + 1)?.int()?;
                Ok(Val::word(v.wrapping_neg() as u32))
            }
            Some("~") => {
                self.i += 1;
                Ok(Val::word(!self.unary(depth + 1)?.int()? as u32))
            }
            Some("!") => {
                self.i += 1;
                Ok(Val::word((self.unary(depth + 1)?.int()? as u32 == 0) as u32))
            }
            Some("*") => {
                self.i += 1;
                let a = self.unary(depth + 1)?.int()? as u32;
                Ok(Val::word(self.env.mem(a)?))
            }
            Some("&") => {
                self.i += 1;
                match self.toks.get(self.i).cloned() {
                    Some(Tok::Ident(n)) => {
                        self.i += 1;
                        match self.path(&n, depth)? {
                            Some(a) => Ok(Val::word(a)),
                            None => Ok(Val::word(self.symbol(&n)?.0)),
                        }
                    }
                    _ => Err(format!("`{}`: `&` takes a symbol", self.text)),
                }
            }
            _ => self.postfix(depth),
        }
    }

    fn symbol(&self, n: &str) -> Result<(u32, bool), String> {
        self.env.sym(n).ok_or_else(|| format!("unknown symbol `{n}`"))
    }

    /// A member path from `n` (`state.a.x`, `pts[1].y`: the lexer keeps `a.b` one name),
    /// if `n` starts one: the member's address. `None` leaves `n` to the plain rules
    /// (a register, a symbol, `SYM[i]` of a symbol that is no struct).
    fn path(&mut self, n: &str, depth: usize) -> Result<Option<u32>, String> {
        let start = self.i;
        let Some((base, steps)) = self.steps(n, depth)? else { return Ok(None) };
        match self.env.member(&base, &steps) {
            Some(r) => r.map(Some),
            None if steps.len() == 1 && matches!(steps[0], Step::Index(_)) && base == n => {
                // `SYM[i]` of a plain symbol: the word rule of `postfix`
                self.i = start;
                Ok(None)
            }
            None => {
                self.symbol(&base)?;
                let m = steps.iter().find_map(|s| match s {
                    Step::Member(m) => Some(format!("no member `{m}`")),
                    Step::Index(_) => None,
                });
                Err(format!("`{base}` is not a struct or union: {}", m.unwrap_or_else(|| "one index only".into())))
            }
        }
    }

    /// The symbol and the steps of a path from `n`; `None` when no step follows.
    fn steps(&mut self, n: &str, depth: usize) -> Result<Option<(String, Vec<Step>)>, String> {
        let whole = self.env.sym(n).is_some() || self.env.reg(n).is_some();
        let (base, mut steps) = match n.split_once('.') {
            Some((b, rest)) if !whole && !b.is_empty() => (b, rest.split('.').map(|m| Step::Member(m.to_string())).collect()),
            _ => (n, Vec::new()),
        };
        loop {
            match self.peek_op() {
                Some("[") => {
                    self.i += 1;
                    let k = self.binary(0, depth + 1)?.int()?;
                    self.expect("]")?;
                    steps.push(Step::Index(k));
                }
                Some(".") => {
                    self.i += 1;
                    match self.toks.get(self.i).cloned() {
                        Some(Tok::Ident(m)) => {
                            self.i += 1;
                            steps.extend(m.split('.').map(|x| Step::Member(x.to_string())));
                        }
                        _ => return Err(format!("`{}`: expected a member name after `.`", self.text)),
                    }
                }
                _ => break,
            }
        }
        if steps.iter().any(|s| matches!(s, Step::Member(m) if m.is_empty())) {
            return Err(format!("`{}`: an empty member name", self.text));
        }
        Ok((!steps.is_empty()).then(|| (base.to_string(), steps)))
    }

    fn postfix(&mut self, depth: usize) -> Result<Val, String> {
        let t = self.toks.get(self.i).cloned();
        self.i += 1;
        match t {
            Some(Tok::Num(n)) => Ok(Val::word(n as u32)),
            Some(Tok::Float(f)) => Ok(Val::Float(f)),
            Some(Tok::Op("(")) => {
                let v = self.binary(0, depth + 1)?;
                self.expect(")")?;
                Ok(v)
            }
            Some(Tok::Ident(n)) => {
                if let Some(a) = self.path(&n, depth)? {
                    return Ok(Val::word(if self.addr { a } else { self.env.mem(a)? }));
                }
                if self.peek_op() == Some("[") {
                    self.i += 1;
                    let k = self.binary(0, depth + 1)?.int()?;
                    self.expect("]")?;
                    let (a, _) = self.symbol(&n)?;
                    // Element k's address where the command wants one (`set W[1] = …`,
                    // `mem W[1]`, `wp W[1]`), else its word.
                    let at = a.wrapping_add(k as u32);
                    return Ok(Val::word(if self.addr { at } else { self.env.mem(at)? }));
                }
                if let Some(r) = self.env.reg(&n) {
                    return r;
                }
                let (a, code) = self.symbol(&n)?;
                if self.addr || code {
                    Ok(Val::word(a))
                } else {
                    Ok(Val::word(self.env.mem(a)?))
                }
            }
            _ => {
                Err(format!("`{}`: expected a value at `{}`", self.text, self.show(self.i - 1)))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct E;
    impl Env for E {
        fn reg(&self, n: &str) -> Option<Result<Val, String>> {
            match n.to_ascii_uppercase().as_str() {
                "AR0" => Some(Ok(Val::word(0x300000))),
                "IE" => Some(Err("IE is a C3x register".into())),
                _ => None,
            }
        }
        fn sym(&self, n: &str) -> Option<(u32, bool)> {
            match n {
                "W1" | "_W1" => Some((0x300010, false)),
                "main" | "_main" => Some((0x80000000, true)),
                _ => None,
            }
        }
        fn mem(&self, a: u32) -> Result<u32, String> {
            match a {
                0x300010 => Ok(7),
                0x300011 => Ok(9),
                0x300000 => Ok(0x40),
                _ => Err(format!("0x{a:08X}: no memory there")),
            }
        }
        fn member(&self, n: &str, steps: &[Step]) -> Option<Result<u32, String>> {
            let m = |s: &str| Step::Member(s.to_string());
            (n == "S").then(|| match steps {
                [a] if *a == m("a") => Ok(0x300010),
                [Step::Index(1), x] if *x == m("x") => Ok(0x300011),
                _ => Err("no such member".into()),
            })
        }
    }

    fn w(s: &str) -> u32 {
        match eval(s, &E).unwrap() {
            Val::Word { bits, .. } => bits,
            v => panic!("{v:?}"),
        }
    }

    #[test]
    fn numbers_operators_and_precedence() {
        assert_eq!(w("1+2*3"), 7);
        assert_eq!(w("(1+2)*3"), 9);
        assert_eq!(w("0x10 | 1"), 17);
        assert_eq!(w("0FFh & 0x0F"), 15);
        assert_eq!(w("-1"), u32::MAX);
        assert_eq!(w("1 << 4 >> 2"), 4);
        assert_eq!(w("-8 >> 1"), (-4i32) as u32);
        assert_eq!(w("7 % 4 + 10 / 3"), 6);
        assert_eq!(w("~0"), u32::MAX);
        assert_eq!(eval("-0.5", &E).unwrap(), Val::Float(-0.5));
        assert_eq!(eval("1e-3", &E).unwrap(), Val::Float(1e-3));
    }

    #[test]
    fn symbols_registers_and_memory() {
        assert_eq!(w("W1"), 7);
        assert_eq!(w("_W1"), 7);
        assert_eq!(w("&W1"), 0x300010);
        assert_eq!(w("W1[1]"), 9);
        assert_eq!(w("*AR0"), 0x40);
        assert_eq!(w("main"), 0x80000000);
        assert_eq!(eval_addr("W1+1", &E).unwrap(), 0x300011);
        // An element where a command wants an address: its address, not its word (9).
        assert_eq!(eval_addr("W1[1]", &E).unwrap(), 0x300011);
    }

    #[test]
    fn member_paths_are_words_or_addresses() {
        assert_eq!(w("S.a"), 7);
        assert_eq!(w("S[1].x"), 9);
        assert_eq!(w("S[2 - 1].x + 1"), 10);
        assert_eq!(w("&S[1].x"), 0x300011);
        assert_eq!(eval_addr("S.a", &E).unwrap(), 0x300010);
        assert_eq!(member_path("S[1].x", &E), Some(("S".into(), vec![Step::Index(1), Step::Member("x".into())])));
        assert_eq!(member_path("S.a + 1", &E), None);
        assert_eq!(member_path("W1", &E), None);
        for (e, want) in [("S.q", "no such member"), ("W1.x", "`W1` is not a struct or union: no member `x`"), ("S.", "member name")] {
            let m = eval(e, &E).unwrap_err();
            assert!(m.contains(want), "{e}: {m}");
        }
    }

    #[test]
    fn errors_are_one_line_messages() {
        for (e, want) in [
            ("nosuch", "unknown symbol `nosuch`"),
            ("800000c4", "a hex number needs 0x"),
            ("1/0", "division by zero"),
            ("*0x12345678", "no memory there"),
            ("(1", "expected `)`"),
            ("1 2", "unexpected `2`"),
            ("0.5 + 1", "no float arithmetic"),
            ("IE", "C3x"),
            ("4294967296", "does not fit"),
            ("", "expected an expression"),
            ("1 @ 2", "unexpected `@`"),
            (format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000)).as_str(), "nested too deeply"),
            (format!("W1{}{}", "[W1".repeat(50_000), "]".repeat(50_000)).as_str(), "nested too deeply"),
            (format!("{}1", "-".repeat(100_000)).as_str(), "nested too deeply"),
        ] {
            let m = eval(e, &E).unwrap_err();
            assert!(m.contains(want), "{e}: {m}");
            assert!(!m.contains('\n'));
        }
    }
}
