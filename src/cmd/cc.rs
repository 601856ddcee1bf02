//! `c40emu cc FILE.c [-o FILE.asm|FILE.obj] [-s] [-I DIR]… [-D NAME[=VAL]]…`: compile C
//! as TI's cl30 `-v40` does (`c40_isr_kernel::cc`). The output kind follows the output
//! name's extension: `.asm` (default, next to the source) or `.obj` (compiled and
//! assembled). `-s` interleaves the C source lines with the assembly as `;` comments;
//! with an `.obj` output the listing is written next to it as `.asm` too.
//!
//! Diagnostics go to stderr as `file:line:col: error: message`; on an error nothing is
//! written and the exit status is non-zero.

use std::path::PathBuf;

use c40_isr_kernel::asm;
use c40_isr_kernel::cc::{self, CcOptions};
use c40_loader::coff;

#[derive(clap::Args)]
pub struct Args {
    /// C source file.
    pub file: PathBuf,
    /// Output: FILE.asm (assembly) or FILE.obj (object). Default: the source with `.asm`.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Interleave the C source lines with the assembly.
    #[arg(short = 's')]
    pub source: bool,
    /// Directory searched for #include files.
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Define a macro: NAME or NAME=VALUE.
    #[arg(short = 'D', long = "define")]
    pub define: Vec<String>,
    /// cl30 -g's function records: `.func`/`.endfunc`, `.line` per statement, `.sym` of
    /// each parameter (C_ARG) and local (C_AUTO).
    #[arg(short = 'g')]
    pub debug: bool,
}

/// `NAME=VAL` / `NAME` → (NAME, VAL or 1).
pub fn parse_define(d: &str) -> (String, String) {
    match d.split_once('=') {
        Some((n, v)) => (n.to_string(), v.to_string()),
        None => (d.to_string(), "1".to_string()),
    }
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let bytes = c40_loader::input::read_input(&a.file).map_err(|e| format!("cc: {}: {e}", a.file.display()))?;
    let text = String::from_utf8_lossy(&bytes);
    let name = a.file.display().to_string();
    let opts = CcOptions { include_dirs: a.include.clone(), defines: a.define.iter().map(|d| parse_define(d)).collect(), listing: a.source, debug: a.debug };
    let out = a.output.clone().unwrap_or_else(|| a.file.with_extension("asm"));
    let to_obj = out.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj") || e.eq_ignore_ascii_case("o"));
    let compiled = match cc::compile_full(&text, &name, &opts, &mut cc::fs_loader(opts.include_dirs.clone())) {
        Ok(c) => c,
        Err(diags) => {
            for d in &diags {
                eprintln!("{d}");
            }
            let n = diags.iter().filter(|d| d.is_error()).count();
            return Err(format!("cc: {n} error{} in {name}; nothing written", if n == 1 { "" } else { "s" }).into());
        }
    };
    for w in &compiled.warnings {
        eprintln!("{w}");
    }
    if !to_obj {
        coff::write_file_atomic(&out, compiled.asm.as_bytes()).map_err(|e| format!("cc: {}: {}", out.display(), c40_loader::input::io_message(&e)))?;
        return Ok(());
    }
    let asm_name = out.with_extension("asm").display().to_string();
    let obj = asm::assemble_with_loader(&compiled.asm, &asm_name, &asm::AsmOptions::default(), &mut |n: &str, _: &str| Err(format!("no include `{n}`")))
        .map_err(|d| d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n") + "\ncc: the generated assembly did not assemble")?;
    let data = coff::to_bytes(&obj.coff).map_err(|e| format!("cc: {e}"))?;
    coff::write_file_atomic(&out, &data).map_err(|e| format!("cc: {}: {}", out.display(), c40_loader::input::io_message(&e)))?;
    if a.source {
        let p = out.with_extension("asm");
        coff::write_file_atomic(&p, compiled.asm.as_bytes()).map_err(|e| format!("cc: {}: {}", p.display(), c40_loader::input::io_message(&e)))?;
    }
    Ok(())
}
