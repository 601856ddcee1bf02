//! `c40emu dis [FILE|-] [--base ADDR]`: disassemble hex instruction words.
//!
//! Input: hex words (1–8 digits, optional `0x`), separated by whitespace or newlines.
//! `ADDR:` sets the address of the words that follow (also `ADDR:WORD`); `;` or `#`
//! starts a comment to the end of the line. Output, one line per word:
//! `ADDR  WORD  TEXT` (8 hex digits each, TI-syntax text from the disassembler).

use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// File of hex words (whitespace separated, optional `ADDR:` prefixes); `-` or none: stdin.
    pub file: Option<std::path::PathBuf>,
    /// Address of the first word (hex).
    #[arg(long)]
    pub base: Option<String>,
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let base = match &a.base {
        Some(s) => parse_hex(s).ok_or_else(|| format!("dis: --base: `{s}` is not a hex address"))?,
        None => 0,
    };
    let (name, text) = match &a.file {
        Some(p) if p.as_os_str() != "-" => {
            let b = c40_loader::input::read_input(p).map_err(|e| format!("dis: {}: {e}", p.display()))?;
            let t = String::from_utf8(b).map_err(|_| format!("dis: {}: not text (hex words expected)", p.display()))?;
            (p.display().to_string(), t)
        }
        _ => {
            let b = c40_loader::input::read_stream(std::io::stdin().lock(), c40_loader::input::MAX_INPUT_BYTES)
                .map_err(|e| format!("dis: <stdin>: {e}"))?;
            let t = String::from_utf8(b).map_err(|_| "dis: <stdin>: not text (hex words expected)".to_string())?;
            ("<stdin>".to_string(), t)
        }
    };
    let words = parse(&text, base).map_err(|(line, col, msg)| format!("dis: {name}:{line}:{col}: {msg}"))?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    for (addr, w) in words {
        let line = c40_emulator::disasm::disasm_word(w, addr);
        if let Err(e) = writeln!(out, "{addr:08x}  {w:08x}  {line}") {
            if e.kind() == std::io::ErrorKind::BrokenPipe {
                return Ok(());
            }
            return Err(e.into());
        }
    }
    match out.flush() {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

/// Hex number of 1–8 digits with an optional `0x`/`0X` prefix.
fn parse_hex(s: &str) -> Option<u32> {
    let d = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")).unwrap_or(s);
    if d.is_empty() || d.len() > 8 || !d.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    u32::from_str_radix(d, 16).ok()
}

/// (address, word) pairs, or (line, column, message) of the first bad token (1-based).
fn parse(text: &str, base: u32) -> Result<Vec<(u32, u32)>, (usize, usize, String)> {
    let mut addr = base;
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let code = line.split([';', '#']).next().unwrap_or("");
        let mut col = 0;
        for tok in code.split_inclusive(char::is_whitespace) {
            let start = col;
            col += tok.chars().count();
            let tok = tok.trim_end();
            if tok.is_empty() {
                continue;
            }
            let (a, w) = match tok.split_once(':') {
                Some((a, w)) => (Some(a), w),
                None => (None, tok),
            };
            if let Some(a) = a {
                addr = parse_hex(a).ok_or_else(|| {
                    (ln + 1, start + 1, format!("`{a}:` is not a hex address (1-8 hex digits)"))
                })?;
            }
            if !w.is_empty() {
                let c = start + 1 + a.map_or(0, |a| a.chars().count() + 1);
                let v = parse_hex(w).ok_or_else(|| {
                    (ln + 1, c, format!("`{w}` is not a hex word (1-8 hex digits, optional 0x)"))
                })?;
                out.push((addr, v));
                addr = addr.wrapping_add(1);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_prefixes_and_comments() {
        let t = "0870002f 0x0834f862 ; init\n10: 080b0014\n20:0828f863 # x\n";
        assert_eq!(
            parse(t, 5).unwrap(),
            vec![(5, 0x0870002f), (6, 0x0834f862), (0x10, 0x080b0014), (0x20, 0x0828f863)]
        );
        assert_eq!(parse("  12 zz", 0).unwrap_err().0, 1);
        assert_eq!(parse("1\n  12 zz", 0).unwrap_err().1, 6);
        assert_eq!(parse("q: 1", 0).unwrap_err().1, 1);
        assert_eq!(parse("123456789", 0).unwrap_err().1, 1);
    }
}
