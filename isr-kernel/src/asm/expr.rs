//! Expressions: literals, symbols, `$`, operators (reference `c4x-toolchain-and-board.md`
//! §2.2).
//!
//! Literals: decimal `123`; hexadecimal `0x1F`/`0X1F` or TI's suffix form with a leading
//! digit `0FFFFh`, `030H`; binary `1010b` (TI suffix; gas cannot, golden quirk
//! `ldi 1010b,r0` — its `b` clashes with gas's local-label back references, which TI syntax
//! does not have); octal `017q`/`17o`; characters `'a'`; floats `1.5`, `.5`, `1.0e-08`,
//! `2E3` (float instructions and `.float`).
//!
//! Operators, C precedence from loosest to tightest (asm30's own table was not available;
//! reference §2.2 says parenthesize): `|`, `^`, `&`, `== != =`, `< <= > >=`, `<< >>`,
//! `+ -`, `* / %`, unary `+ - ~`. Arithmetic is on 64-bit integers; values are truncated to
//! 32 bits where they are stored.
//!
//! `$` is the address of the current statement; `$n` (digit) is a TI local label.

use super::fp::Decimal;
use super::lexer::{is_ident_char, Cursor};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Or,
    Xor,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Shl,
    Shr,
    Add,
    Sub,
    Mul,
    Div,
    Rem,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
    Plus,
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Int(i64),
    Float(Decimal),
    /// A symbol (or register) name as written.
    Sym(String),
    /// `$`: the current statement's address.
    Here,
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
}

/// An expression node with the column where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub col: u32,
}

/// A parse error: column and message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PErr {
    pub col: u32,
    pub msg: String,
}

fn perr<T>(col: u32, msg: impl Into<String>) -> Result<T, PErr> {
    Err(PErr { col, msg: msg.into() })
}

/// Parse a whole expression from the cursor (stops at the first character that cannot
/// continue it: `,`, `)`, end of text …).
pub fn parse(c: &mut Cursor) -> Result<Expr, PErr> {
    parse_bin(c, 0)
}

/// Parse `text` completely as one expression.
pub fn parse_all(text: &str, col: u32) -> Result<Expr, PErr> {
    let mut c = Cursor::new(text, col);
    c.skip_ws();
    let e = parse(&mut c)?;
    c.skip_ws();
    if !c.at_end() {
        return perr(c.col(), format!("unexpected `{}` after the expression", c.rest()));
    }
    Ok(e)
}

const LEVELS: usize = 8;

fn binop_at(c: &Cursor, level: usize) -> Option<(BinOp, usize)> {
    let r = c.rest();
    let two = |s: &str| r.starts_with(s);
    let op = match level {
        0 if r.starts_with('|') && !two("||") => (BinOp::Or, 1),
        1 if r.starts_with('^') => (BinOp::Xor, 1),
        2 if r.starts_with('&') && !two("&&") => (BinOp::And, 1),
        3 if two("==") => (BinOp::Eq, 2),
        3 if two("!=") => (BinOp::Ne, 2),
        3 if r.starts_with('=') => (BinOp::Eq, 1),
        4 if two("<=") => (BinOp::Le, 2),
        4 if two(">=") => (BinOp::Ge, 2),
        4 if r.starts_with('<') && !two("<<") => (BinOp::Lt, 1),
        4 if r.starts_with('>') && !two(">>") => (BinOp::Gt, 1),
        5 if two("<<") => (BinOp::Shl, 2),
        5 if two(">>") => (BinOp::Shr, 2),
        6 if r.starts_with('+') => (BinOp::Add, 1),
        6 if r.starts_with('-') => (BinOp::Sub, 1),
        7 if r.starts_with('*') => (BinOp::Mul, 1),
        7 if r.starts_with('/') => (BinOp::Div, 1),
        7 if r.starts_with('%') => (BinOp::Rem, 1),
        _ => return None,
    };
    Some(op)
}

fn parse_bin(c: &mut Cursor, level: usize) -> Result<Expr, PErr> {
    if level == LEVELS {
        return parse_unary(c);
    }
    let mut lhs = parse_bin(c, level + 1)?;
    loop {
        c.skip_ws();
        let Some((op, len)) = binop_at(c, level) else { break };
        let col = lhs.col;
        c.ops += 1;
        if c.ops > MAX_OPS {
            return perr(c.col(), format!("expression too long: more than {MAX_OPS} operators (split it with .set)"));
        }
        c.pos += len;
        c.skip_ws();
        let rhs = parse_bin(c, level + 1)?;
        lhs = Expr { kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)), col };
    }
    Ok(lhs)
}

/// Deepest nesting of parentheses and unary operators accepted.
const MAX_DEPTH: u32 = 200;

/// Most binary operators in one expression (issue #20: a flat 40,000-term sum overflowed
/// the stack in evaluation). Real code stays far below; TI's assembler has limits too.
pub const MAX_OPS: u32 = 1000;

fn parse_unary(c: &mut Cursor) -> Result<Expr, PErr> {
    c.skip_ws();
    let col = c.col();
    if c.depth > MAX_DEPTH {
        return perr(col, "expression nested too deeply");
    }
    let op = match c.peek() {
        Some('-') => UnOp::Neg,
        Some('+') => UnOp::Plus,
        Some('~') => UnOp::Not,
        _ => return parse_primary(c),
    };
    c.bump();
    c.depth += 1;
    let e = parse_unary(c);
    c.depth -= 1;
    Ok(Expr { kind: ExprKind::Unary(op, Box::new(e?)), col })
}

fn parse_primary(c: &mut Cursor) -> Result<Expr, PErr> {
    c.skip_ws();
    let col = c.col();
    match c.peek() {
        None => perr(col, "expected an expression"),
        Some('(') => {
            c.bump();
            c.depth += 1;
            let e = parse(c);
            c.depth -= 1;
            let e = e?;
            c.skip_ws();
            if !c.eat(')') {
                return perr(c.col(), "expected `)`");
            }
            Ok(Expr { kind: e.kind, col })
        }
        Some('$') if !matches!(c.peek2(), Some(ch) if is_ident_char(ch)) => {
            c.bump();
            Ok(Expr { kind: ExprKind::Here, col })
        }
        Some('\'') => {
            let r = c.rest().as_bytes();
            if r.len() >= 3 && r[2] == b'\'' && r[1].is_ascii() {
                c.pos += 3;
                Ok(Expr { kind: ExprKind::Int(r[1] as i64), col })
            } else {
                perr(col, "malformed character constant (expected 'c')")
            }
        }
        Some(ch) if ch.is_ascii_digit() || (ch == '.' && matches!(c.peek2(), Some(d) if d.is_ascii_digit())) => {
            number(c)
        }
        Some(ch) if super::lexer::is_ident_start(ch) => {
            let name = c.ident().unwrap_or_default();
            Ok(Expr { kind: ExprKind::Sym(name.to_string()), col })
        }
        Some(ch) => perr(col, format!("unexpected `{ch}` (expected a number, symbol or `(`)")),
    }
}

/// A numeric literal at the cursor (see the module comment for the forms).
fn number(c: &mut Cursor) -> Result<Expr, PErr> {
    let col = c.col();
    let start = c.pos;
    let r = c.rest();
    if r.len() > 1 && (r.starts_with("0x") || r.starts_with("0X")) {
        c.pos += 2;
        let ds = c.pos;
        while matches!(c.peek(), Some(ch) if ch.is_ascii_alphanumeric()) {
            c.bump();
        }
        let digits = &c.s[ds..c.pos];
        return match u64::from_str_radix(digits, 16) {
            Ok(v) if v <= i64::MAX as u64 => Ok(Expr { kind: ExprKind::Int(v as i64), col }),
            Ok(_) => perr(col, "number too large"),
            Err(_) => perr(col, format!("malformed hexadecimal number `{}`", &c.s[start..c.pos])),
        };
    }
    if let Some(e) = gas_float_prefix(c, col) {
        return Ok(e);
    }
    while matches!(c.peek(), Some(ch) if ch.is_ascii_alphanumeric()) {
        c.bump();
    }
    let tok = &c.s[start..c.pos];
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    // Floats: digits '.' …, digits [eE] digits, digits [eE] [+-] digits, '.' digits.
    let is_float_start = tok.is_empty()
        || (all_digits(tok) && c.peek() == Some('.'))
        || {
            let lower = tok.to_ascii_lowercase();
            match lower.find('e') {
                Some(i) => {
                    all_digits(&lower[..i])
                        && (all_digits(&lower[i + 1..])
                            || (i + 1 == lower.len() && matches!(c.peek(), Some('+' | '-'))
                                && matches!(c.peek2(), Some(d) if d.is_ascii_digit())))
                }
                None => false,
            }
        };
    if is_float_start {
        c.pos = start;
        // mantissa digits
        while matches!(c.peek(), Some(ch) if ch.is_ascii_digit()) {
            c.bump();
        }
        if c.eat('.') {
            while matches!(c.peek(), Some(ch) if ch.is_ascii_digit()) {
                c.bump();
            }
        }
        if matches!(c.peek(), Some('e' | 'E')) {
            let save = c.pos;
            c.bump();
            if matches!(c.peek(), Some('+' | '-')) {
                c.bump();
            }
            if matches!(c.peek(), Some(ch) if ch.is_ascii_digit()) {
                while matches!(c.peek(), Some(ch) if ch.is_ascii_digit()) {
                    c.bump();
                }
            } else {
                c.pos = save;
            }
        }
        let text = &c.s[start..c.pos];
        if matches!(c.peek(), Some(ch) if ch.is_ascii_alphanumeric()) {
            return perr(col, format!("malformed number `{}`", &c.s[start..]));
        }
        return match Decimal::parse(text) {
            Some(d) => Ok(Expr { kind: ExprKind::Float(d), col }),
            None => perr(col, format!("malformed floating-point number `{text}`")),
        };
    }
    let (digits, radix) = match tok.as_bytes().last().map(|b| b.to_ascii_lowercase()) {
        Some(b'h') => (&tok[..tok.len() - 1], 16),
        Some(b'b') if tok[..tok.len() - 1].bytes().all(|b| b == b'0' || b == b'1') => {
            (&tok[..tok.len() - 1], 2)
        }
        Some(b'q' | b'o') => (&tok[..tok.len() - 1], 8),
        _ => (tok, 10),
    };
    if digits.is_empty() {
        return perr(col, format!("malformed number `{tok}`"));
    }
    match u64::from_str_radix(digits, radix) {
        Ok(v) if v <= i64::MAX as u64 => Ok(Expr { kind: ExprKind::Int(v as i64), col }),
        // A decimal integer beyond 64 bits is only useful as a float (`.float 1e20` style
        // values written out); keep it exact.
        _ if radix == 10 && digits.bytes().all(|b| b.is_ascii_digit()) => match Decimal::parse(digits) {
            Some(d) => Ok(Expr { kind: ExprKind::Float(d), col }),
            None => perr(col, format!("number `{tok}` is too large")),
        },
        Ok(_) => perr(col, format!("number `{tok}` is too large")),
        Err(_) => perr(
            col,
            match radix {
                16 => format!("malformed hexadecimal number `{tok}`"),
                8 => format!("malformed octal number `{tok}`"),
                _ => format!("malformed number `{tok}` (hex needs a trailing `h` or a `0x` prefix)"),
            },
        ),
    }
}

/// gas's float prefix `0e` (golden rows `ldf 0e-3.5e-1,R0`, quirk `ldf 0e1.5,r0`): `0e`
/// followed by a signed or fractional decimal float (`0e-2.7e-1` = −0.27). Taken only when
/// the rest has a sign or a `.`, so `0e5` stays TI's 0·10^5 and `0e1h` stays hex 0xE1.
fn gas_float_prefix(c: &mut Cursor, col: u32) -> Option<Expr> {
    let r = c.rest();
    if !(r.starts_with("0e") || r.starts_with("0E")) {
        return None;
    }
    let b = r.as_bytes();
    let mut i = 2;
    let neg = match b.get(i) {
        Some(b'-') => {
            i += 1;
            true
        }
        Some(b'+') => {
            i += 1;
            false
        }
        _ => false,
    };
    let signed = i > 2;
    let ds = i;
    while b.get(i).is_some_and(u8::is_ascii_digit) {
        i += 1;
    }
    let mut frac = false;
    if b.get(i) == Some(&b'.') {
        frac = true;
        i += 1;
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
    }
    if i == ds || !(signed || frac) {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if b.get(j).is_some_and(u8::is_ascii_digit) {
            while b.get(j).is_some_and(u8::is_ascii_digit) {
                j += 1;
            }
            i = j;
        }
    }
    if b.get(i).is_some_and(|x| x.is_ascii_alphanumeric()) {
        return None;
    }
    let mut d = Decimal::parse(&r[ds..i])?;
    d.neg = neg;
    c.pos += i;
    Some(Expr { kind: ExprKind::Float(d), col })
}

/// Where a relocatable value is relative to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    /// A section of this file (section index into the assembler's section list).
    Sect(usize),
    /// An undefined (external) symbol (index into the assembler's symbol list).
    Ext(usize),
}

/// The value of an expression.
#[derive(Clone, Debug, PartialEq)]
pub enum Val {
    /// Absolute number.
    Abs(i64),
    /// `base + off` (a label, `$`, or an external symbol, plus a constant).
    Rel { base: Base, off: i64 },
    /// A primary register (number 0..=31).
    Reg(u8),
    /// An expansion register (0 = IVTP, 1 = TVTP).
    XReg(u8),
    /// A floating-point literal (only `+`/`-` apply to it).
    Float(Decimal),
}

impl Val {
    pub fn describe(&self) -> &'static str {
        match self {
            Val::Abs(_) => "a constant",
            Val::Rel { base: Base::Sect(_), .. } => "a relocatable address",
            Val::Rel { base: Base::Ext(_), .. } => "an external symbol",
            Val::Reg(_) | Val::XReg(_) => "a register",
            Val::Float(_) => "a floating-point number",
        }
    }
}

/// What the evaluator asks the assembler.
pub trait Env {
    /// The value of a symbol or register name, or an error message.
    fn lookup(&mut self, name: &str, col: u32) -> Result<Val, PErr>;
    /// The value of `$`.
    fn here(&self) -> Val;
}

/// Evaluate `e`.
pub fn eval(e: &Expr, env: &mut dyn Env) -> Result<Val, PErr> {
    match &e.kind {
        ExprKind::Int(v) => Ok(Val::Abs(*v)),
        ExprKind::Float(d) => Ok(Val::Float(d.clone())),
        ExprKind::Sym(s) => env.lookup(s, e.col),
        ExprKind::Here => Ok(env.here()),
        ExprKind::Unary(op, x) => {
            let v = eval(x, env)?;
            match (op, v) {
                (UnOp::Plus, v) => Ok(v),
                (UnOp::Neg, Val::Abs(a)) => Ok(Val::Abs(a.wrapping_neg())),
                (UnOp::Not, Val::Abs(a)) => Ok(Val::Abs(!a)),
                (UnOp::Neg, Val::Float(d)) => Ok(Val::Float(d.negate())),
                (_, v) => perr(e.col, format!("cannot apply a unary operator to {}", v.describe())),
            }
        }
        ExprKind::Binary(op, a, b) => {
            let x = eval(a, env)?;
            let y = eval(b, env)?;
            binary(*op, x, y, e.col, b.col)
        }
    }
}

fn binary(op: BinOp, x: Val, y: Val, col: u32, rcol: u32) -> Result<Val, PErr> {
    use BinOp::*;
    match (x, y) {
        (Val::Abs(a), Val::Abs(b)) => {
            let v = match op {
                Or => a | b,
                Xor => a ^ b,
                And => a & b,
                Eq => (a == b) as i64,
                Ne => (a != b) as i64,
                Lt => (a < b) as i64,
                Le => (a <= b) as i64,
                Gt => (a > b) as i64,
                Ge => (a >= b) as i64,
                Shl => {
                    if !(0..64).contains(&b) {
                        return perr(rcol, format!("shift count {b} out of range 0..63"));
                    }
                    a.wrapping_shl(b as u32)
                }
                Shr => {
                    if !(0..64).contains(&b) {
                        return perr(rcol, format!("shift count {b} out of range 0..63"));
                    }
                    a >> b
                }
                Add => a.wrapping_add(b),
                Sub => a.wrapping_sub(b),
                Mul => a.wrapping_mul(b),
                Div | Rem => {
                    if b == 0 {
                        return perr(rcol, "division by zero");
                    }
                    if op == Div {
                        a.wrapping_div(b)
                    } else {
                        a.wrapping_rem(b)
                    }
                }
            };
            Ok(Val::Abs(v))
        }
        (Val::Rel { base, off }, Val::Abs(b)) if op == Add => Ok(Val::Rel { base, off: off.wrapping_add(b) }),
        (Val::Rel { base, off }, Val::Abs(b)) if op == Sub => Ok(Val::Rel { base, off: off.wrapping_sub(b) }),
        (Val::Abs(a), Val::Rel { base, off }) if op == Add => Ok(Val::Rel { base, off: off.wrapping_add(a) }),
        (Val::Rel { base: b1, off: o1 }, Val::Rel { base: b2, off: o2 }) if op == Sub && b1 == b2 => {
            Ok(Val::Abs(o1.wrapping_sub(o2)))
        }
        (x @ (Val::Float(_) | Val::Reg(_) | Val::XReg(_)), _) | (_, x @ (Val::Float(_) | Val::Reg(_) | Val::XReg(_))) => {
            perr(col, format!("arithmetic on {} is not supported", x.describe()))
        }
        _ => perr(
            col,
            "this expression of relocatable values cannot be expressed by a relocation (only \
             `symbol ± constant` and the difference of two labels of one section are)",
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct NoEnv;
    impl Env for NoEnv {
        fn lookup(&mut self, name: &str, col: u32) -> Result<Val, PErr> {
            perr(col, format!("undefined `{name}`"))
        }
        fn here(&self) -> Val {
            Val::Abs(100)
        }
    }

    fn v(s: &str) -> Result<Val, PErr> {
        let e = parse_all(s, 1)?;
        eval(&e, &mut NoEnv)
    }

    #[test]
    fn literals() {
        assert_eq!(v("0B390h"), Ok(Val::Abs(0xB390)));
        assert_eq!(v("030H"), Ok(Val::Abs(0x30)));
        assert_eq!(v("0xB390"), Ok(Val::Abs(0xB390)));
        assert_eq!(v("1010b"), Ok(Val::Abs(10)));
        assert_eq!(v("017q"), Ok(Val::Abs(15)));
        assert_eq!(v("0ffffh"), Ok(Val::Abs(0xFFFF)));
        assert_eq!(v("'A'"), Ok(Val::Abs(65)));
        assert_eq!(v("1.0e-08"), Ok(Val::Float(Decimal::parse("1.0e-08").unwrap())));
        assert_eq!(v("2E3"), Ok(Val::Float(Decimal::parse("2E3").unwrap())));
        assert_eq!(v(".5"), Ok(Val::Float(Decimal::parse(".5").unwrap())));
        assert!(v("12ab").is_err());
        let mut m = Decimal::parse("3.5e-1").unwrap();
        m.neg = true;
        assert_eq!(v("0e-3.5e-1"), Ok(Val::Float(m)));
        assert_eq!(v("0e1.5"), Ok(Val::Float(Decimal::parse("1.5").unwrap())));
        assert_eq!(v("0e1h"), Ok(Val::Abs(0xE1)));
        assert_eq!(v("0e5"), Ok(Val::Float(Decimal::parse("0e5").unwrap())));
        assert!(v("0xZZ").is_err());
    }

    #[test]
    fn operators() {
        assert_eq!(v("1+2*3"), Ok(Val::Abs(7)));
        assert_eq!(v("(1+2)*3"), Ok(Val::Abs(9)));
        assert_eq!(v("1<<4|1"), Ok(Val::Abs(17)));
        assert_eq!(v("~0 & 0xFF ^ 1"), Ok(Val::Abs(0xFE)));
        assert_eq!(v("-7/2"), Ok(Val::Abs(-3)));
        assert_eq!(v("7%3"), Ok(Val::Abs(1)));
        assert_eq!(v("$+3"), Ok(Val::Abs(103)));
        assert_eq!(v("$-$"), Ok(Val::Abs(0)));
        assert!(v("1/0").is_err());
        assert!(v("(1").is_err());
        assert!(v("1 +").is_err());
        assert!(v(&format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000))).is_err());
        assert!(v(&format!("{}1", "-".repeat(100_000))).is_err());
    }
}
