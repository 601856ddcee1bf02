//! `c40emu objdump [-h] [-t] [-r] [-d] [-l] FILE`: the formatting is `c40_loader::objdump`.

use c40_loader::objdump::{self, Options};
use std::io::Write;

#[derive(clap::Args)]
#[command(disable_help_flag = true)]
pub struct Args {
    /// Print help.
    #[arg(long, action = clap::ArgAction::Help)]
    pub help: Option<bool>,
    /// Section headers.
    #[arg(short = 'h', long = "headers")]
    pub headers: bool,
    /// Symbol table.
    #[arg(short = 't', long = "syms")]
    pub syms: bool,
    /// Relocations.
    #[arg(short = 'r', long = "reloc")]
    pub reloc: bool,
    /// Disassembly of code sections.
    #[arg(short = 'd', long = "disassemble")]
    pub disassemble: bool,
    /// C source lines (`FILE:LINE`) in the disassembly, from the COFF line numbers of
    /// TI-compiled code (`.line`); implies -d.
    #[arg(short = 'l', long = "line-numbers")]
    pub line_numbers: bool,
    pub file: std::path::PathBuf,
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let shown = a.file.display();
    if !(a.headers || a.syms || a.reloc || a.disassemble || a.line_numbers) {
        return Err("objdump: say what to show: at least one of -h, -t, -r, -d, -l".into());
    }
    let bytes = c40_loader::input::read_input(&a.file).map_err(|e| format!("objdump: {shown}: {e}"))?;
    let dis = c40_emulator::disasm::disasm_word;
    let opts = Options {
        headers: a.headers,
        syms: a.syms,
        relocs: a.reloc,
        disasm: if a.disassemble || a.line_numbers { Some(&dis) } else { None },
        lines: a.line_numbers,
    };
    let text = if bytes.starts_with(b"!<arch>\n") {
        // A library (`c40emu lib` writes them): every member, as GNU objdump shows them.
        let lib = c40_isr_kernel::link::Archive::parse(&bytes).map_err(|e| format!("objdump: {shown}: {e}"))?;
        let mut text = format!("In archive {shown}: {} members\n", lib.members.len());
        for m in &lib.members {
            match c40_loader::coff::parse(&m.data) {
                Ok(c) => text.push_str(&objdump::format(&c, &format!("{} (in {shown})", m.name), &opts)),
                Err(e) => return Err(format!("objdump: {shown}: member {}: {e}", m.name).into()),
            }
        }
        text
    } else {
        let coff = c40_loader::coff::parse(&bytes).map_err(|e| format!("objdump: {shown}: {e}"))?;
        objdump::format(&coff, &shown.to_string(), &opts)
    };
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        // `c40emu objdump ... | head` closing the pipe early is not an error.
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(format!("objdump: writing output: {e}").into())
        }
        _ => Ok(()),
    }
}
