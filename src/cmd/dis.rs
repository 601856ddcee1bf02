//! `c40emu dis [FILE|-|WORD…] [--base ADDR]`: disassemble hex instruction words, from a
//! file, stdin, or the command line (`c40emu dis 07608000 0f2b0000`: arguments that are no
//! file and read as hex words are the words).
//!
//! Input: hex words (1–8 digits, optional `0x`), separated by whitespace or newlines.
//! `ADDR:` sets the address of the words that follow (also `ADDR:WORD`); `;` or `#`
//! starts a comment to the end of the line. Output, one line per word:
//! `ADDR  WORD  TEXT` (8 hex digits each, TI-syntax text from the disassembler).

use std::io::Write;

#[derive(clap::Args)]
pub struct Args {
    /// File of hex words (whitespace separated, optional `ADDR:` prefixes); `-` or none:
    /// stdin; or the hex words themselves (`dis 07608000 0f2b0000`).
    #[arg(value_name = "FILE|WORD")]
    pub file: Vec<std::path::PathBuf>,
    /// Address of the first word (hex).
    #[arg(long)]
    pub base: Option<String>,
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let base = match &a.base {
        Some(s) => c40_emulator::disasm::parse_hex(s).ok_or_else(|| format!("dis: --base: `{s}` is not a hex address"))?,
        None => 0,
    };
    let words_given = !a.file.is_empty()
        && a.file.iter().all(|p| !p.exists() && p.to_str().is_some_and(|t| c40_emulator::disasm::parse_hex_words(t, 0).is_ok_and(|w| !w.is_empty())));
    if a.file.len() > 1 && !words_given {
        return Err(format!("dis: one FILE (or `-`), or hex words; got `{}`", a.file.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" ")).into());
    }
    let (name, text) = match a.file.first() {
        _ if words_given => ("<arguments>".to_string(), a.file.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" ")),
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
    let words = c40_emulator::disasm::parse_hex_words(&text, base).map_err(|(line, col, msg)| format!("dis: {name}:{line}:{col}: {msg}"))?;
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

