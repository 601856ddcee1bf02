//! Source lines → fields (label, mnemonic, operand text), and a character cursor for the
//! operand and expression parsers.
//!
//! Line format (reference `c4x-toolchain-and-board.md` §2.1, asm30 as gas accepts it):
//! a label starts in column 1 (its `:` is optional); without a label the line must start
//! with white space; `;` starts a comment anywhere (outside quotes); a line whose column 1
//! is `*`, `;` or `#` is a comment line (gas `line_comment_chars` "#*"). The second half
//! of a parallel pair is written on the next line starting with `||` (any column), or after
//! `||` on the same line.

/// Byte-column cursor over one line. Columns are 1-based byte offsets into the line, the
/// unit the diagnostics report.
#[derive(Clone, Debug)]
pub struct Cursor<'a> {
    pub s: &'a str,
    pub pos: usize,
    /// Column of `s[0]` in the source line, minus 1.
    pub base: u32,
    /// Nesting depth of the expression parser (bounded, so that no input can exhaust the
    /// stack).
    pub depth: u32,
    /// Binary operators parsed so far in this text (bounded: an operator chain makes a
    /// tree as deep as it is long, and every pass over it recurses).
    pub ops: u32,
}

impl<'a> Cursor<'a> {
    pub fn new(s: &'a str, col: u32) -> Self {
        Cursor { s, pos: 0, base: col.saturating_sub(1), depth: 0, ops: 0 }
    }
    pub fn col(&self) -> u32 {
        self.base + self.pos as u32 + 1
    }
    pub fn col_at(&self, pos: usize) -> u32 {
        self.base + pos as u32 + 1
    }
    pub fn rest(&self) -> &'a str {
        &self.s[self.pos..]
    }
    pub fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }
    pub fn peek2(&self) -> Option<char> {
        let mut c = self.rest().chars();
        c.next();
        c.next()
    }
    pub fn bump(&mut self) -> Option<char> {
        let c = self.peek()?;
        self.pos += c.len_utf8();
        Some(c)
    }
    pub fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }
    pub fn eat_str(&mut self, t: &str) -> bool {
        if self.rest().starts_with(t) {
            self.pos += t.len();
            true
        } else {
            false
        }
    }
    /// Case-insensitive ASCII prefix.
    pub fn eat_ci(&mut self, t: &str) -> bool {
        let r = self.rest();
        if r.len() >= t.len() && r.as_bytes()[..t.len()].eq_ignore_ascii_case(t.as_bytes()) {
            self.pos += t.len();
            true
        } else {
            false
        }
    }
    pub fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(' ' | '\t' | '\r' | '\x0c')) {
            self.pos += 1;
        }
    }
    pub fn at_end(&self) -> bool {
        self.pos >= self.s.len()
    }
    /// An identifier `[A-Za-z_.$][A-Za-z0-9_.$]*` (TI symbols may contain `$` and `.`),
    /// or `None`.
    pub fn ident(&mut self) -> Option<&'a str> {
        let start = self.pos;
        match self.peek() {
            Some(c) if is_ident_start(c) => {
                self.bump();
            }
            _ => return None,
        }
        while matches!(self.peek(), Some(c) if is_ident_char(c)) {
            self.bump();
        }
        Some(&self.s[start..self.pos])
    }
}

pub fn is_ident_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == '.' || c == '$'
}
pub fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '$'
}

/// One statement's text fields, with their 1-based columns.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Fields<'a> {
    /// Label in column 1 (without the `:`).
    pub label: Option<(&'a str, u32)>,
    /// The line started with `||` (after optional white space): second half of a
    /// parallel pair begun on the previous line.
    pub par_continuation: bool,
    /// Mnemonic or directive.
    pub op: Option<(&'a str, u32)>,
    /// Operand text up to the comment or `||` (trimmed), with its column.
    pub operands: (&'a str, u32),
    /// `op2 operands2` after `||` on the same line.
    pub second: Option<(&'a str, u32, &'a str, u32)>,
}

/// Why a line could not be split.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LexError {
    pub col: u32,
    pub msg: String,
}

/// Where the comment starts (`;` outside quotes), or the line length. Unterminated quotes
/// are reported by the directive that reads the string.
pub fn code_end(line: &str) -> usize {
    let b = line.as_bytes();
    let mut i = 0;
    let mut quote: Option<u8> = None;
    while i < b.len() {
        let c = b[i];
        match quote {
            Some(q) => {
                if c == b'\\' && q == b'"' {
                    i += 1;
                } else if c == q {
                    // "" inside a string is an escaped quote (TI); harmless here.
                    quote = None;
                }
            }
            None => match c {
                b';' => return i,
                b'"' => quote = Some(b'"'),
                // A character constant 'c' (TI): only when it really is one, so that a
                // stray apostrophe does not swallow the comment.
                b'\'' if i + 2 < b.len() && b[i + 2] == b'\'' => {
                    i += 2;
                }
                _ => {}
            },
        }
        i += 1;
    }
    b.len()
}

/// Position of a `||` outside quotes and parentheses in `s`.
fn find_par(s: &str) -> Option<usize> {
    let b = s.as_bytes();
    let mut i = 0;
    let mut in_str = false;
    while i + 1 < b.len() {
        let c = b[i];
        if in_str {
            if c == b'"' {
                in_str = false;
            }
        } else if c == b'"' {
            in_str = true;
        } else if c == b'|' && b[i + 1] == b'|' {
            return Some(i);
        }
        i += 1;
    }
    None
}

fn split_op(s: &str, col: u32) -> (Option<(&str, u32)>, (&str, u32)) {
    let t = s.trim_start();
    let col = col + (s.len() - t.len()) as u32;
    if t.is_empty() {
        return (None, ("", col));
    }
    let end = t.find(|c: char| c.is_whitespace()).unwrap_or(t.len());
    let op = &t[..end];
    let rest = &t[end..];
    let r = rest.trim_start();
    let rcol = col + (end + rest.len() - r.len()) as u32;
    (Some((op, col)), (r.trim_end(), rcol))
}

/// Split one source line. `None` for blank and comment lines.
pub fn split_line(line: &str) -> Result<Option<Fields<'_>>, LexError> {
    let line = line.strip_suffix('\r').unwrap_or(line);
    match line.as_bytes().first() {
        None => return Ok(None),
        Some(b'*' | b';' | b'#') => return Ok(None),
        _ => {}
    }
    let code = &line[..code_end(line)];
    if code.trim().is_empty() {
        return Ok(None);
    }
    let mut f = Fields::default();
    let mut rest = code;
    let mut col = 1u32;
    let first = code.chars().next().unwrap_or(' ');
    if !first.is_whitespace() && !code.starts_with("||") {
        // Label in column 1: up to white space or ':'.
        let end = code.find(|c: char| c.is_whitespace() || c == ':').unwrap_or(code.len());
        let name = &code[..end];
        if name.is_empty() {
            return Err(LexError { col: 1, msg: "expected a label in column 1".into() });
        }
        f.label = Some((name, 1));
        let mut after = end;
        if code[end..].starts_with(':') {
            after += 1;
        }
        rest = &code[after..];
        col = 1 + after as u32;
    }
    // Parallel continuation `||` at the start of the statement.
    let t = rest.trim_start();
    if let Some(after) = t.strip_prefix("||") {
        col += (rest.len() - t.len()) as u32 + 2;
        rest = after;
        f.par_continuation = true;
    }
    match find_par(rest) {
        Some(i) => {
            let (op, ops) = split_op(&rest[..i], col);
            f.op = op;
            f.operands = ops;
            let scol = col + i as u32 + 2;
            let (op2, ops2) = split_op(&rest[i + 2..], scol);
            match op2 {
                Some((m, c)) => f.second = Some((m, c, ops2.0, ops2.1)),
                None => {
                    return Err(LexError { col: scol, msg: "expected an instruction after `||`".into() })
                }
            }
        }
        None => {
            let (op, ops) = split_op(rest, col);
            f.op = op;
            f.operands = ops;
        }
    }
    Ok(Some(f))
}

/// Split operand text at top-level commas (outside parentheses and quotes). Each piece is
/// trimmed and returned with its column. Empty text gives no operands.
pub fn split_operands(s: &str, col: u32) -> Vec<(&str, u32)> {
    let mut out = Vec::new();
    if s.trim().is_empty() {
        return out;
    }
    let b = s.as_bytes();
    let mut depth = 0i32;
    let mut in_str = false;
    let mut start = 0;
    let mut i = 0;
    fn push<'s>(s: &'s str, col: u32, a: usize, z: usize, out: &mut Vec<(&'s str, u32)>) {
        let piece = &s[a..z];
        let t = piece.trim_start();
        let c = col + (a + piece.len() - t.len()) as u32;
        out.push((t.trim_end(), c));
    }
    while i < b.len() {
        let c = b[i];
        if in_str {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' {
                in_str = false;
            }
        } else {
            match c {
                b'"' => in_str = true,
                b'\'' if i + 2 < b.len() && b[i + 2] == b'\'' => i += 2,
                b'(' => depth += 1,
                b')' => depth -= 1,
                b',' if depth <= 0 => {
                    push(s, col, start, i, &mut out);
                    start = i + 1;
                }
                _ => {}
            }
        }
        i += 1;
    }
    push(s, col, start, b.len(), &mut out);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields() {
        let f = split_line("lend:   addi    r1,r0  ; comment").unwrap().unwrap();
        assert_eq!(f.label, Some(("lend", 1)));
        assert_eq!(f.op, Some(("addi", 9)));
        assert_eq!(f.operands, ("r1,r0", 17));
        assert!(split_line("* comment").unwrap().is_none());
        assert!(split_line("   ; c").unwrap().is_none());
        let f = split_line("\tldf *ar0,r0 || stf r1,*ar1").unwrap().unwrap();
        assert_eq!(f.op, Some(("ldf", 2)));
        assert_eq!(f.operands, ("*ar0,r0", 6));
        assert_eq!(f.second, Some(("stf", 17, "r1,*ar1", 21)));
        let f = split_line("||\tstf r1,*ar1").unwrap().unwrap();
        assert!(f.par_continuation);
        assert_eq!(f.op, Some(("stf", 4)));
        let f = split_line("\t.string \"a;b\" ; c").unwrap().unwrap();
        assert_eq!(f.operands.0, "\"a;b\"");
    }

    #[test]
    fn operands() {
        assert_eq!(split_operands("*+ar0(1), r0", 5), vec![("*+ar0(1)", 5), ("r0", 15)]);
        assert_eq!(split_operands("", 5), vec![]);
        assert_eq!(split_operands("f(1,2), ','", 1), vec![("f(1,2)", 1), ("','", 9)]);
    }
}
