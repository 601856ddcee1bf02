//! `c40emu asm FILE.asm [-o FILE.obj] [-l FILE.lst] [-I DIR]…`: assemble TI-syntax source
//! into a relocatable TI COFF2 object (`c40_isr_kernel::asm`).
//!
//! Diagnostics go to stderr as `file:line:col: error: message`; any error means no output
//! file and a non-zero exit. The object is written atomically (temporary file + rename,
//! `c40_loader::coff::write_file_atomic`), so a failed run never leaves a half-written file.

use std::path::PathBuf;

use c40_isr_kernel::asm::{self, AsmOptions};
use c40_loader::coff;

#[derive(clap::Args)]
pub struct Args {
    /// Source file.
    pub file: PathBuf,
    /// Output object (default: the source name with `.obj`).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Write a listing (line, address, words, source).
    #[arg(short = 'l', long = "listing")]
    pub listing: Option<PathBuf>,
    /// Directory searched for `.copy`/`.include` files (after the including file's own).
    #[arg(short = 'I', long = "include")]
    pub include: Vec<PathBuf>,
    /// Accept IDLE2 (C40 silicon revision 5 and later).
    #[arg(long)]
    pub idle2: bool,
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let bytes = c40_loader::input::read_input(&a.file).map_err(|e| format!("asm: {}: {e}", a.file.display()))?;
    let text = String::from_utf8_lossy(&bytes);
    let name = a.file.display().to_string();
    let opts = AsmOptions { include_dirs: a.include.clone(), listing: a.listing.is_some(), idle2: a.idle2 };
    let obj = match asm::assemble(&text, &name, &opts) {
        Ok(o) => o,
        Err(diags) => {
            for d in &diags {
                eprintln!("{d}");
            }
            let n = diags.iter().filter(|d| d.severity == asm::Severity::Error).count();
            return Err(format!("asm: {n} error{} in {name}; no object written", if n == 1 { "" } else { "s" }).into());
        }
    };
    for w in &obj.warnings {
        eprintln!("{w}");
    }
    let out = a.output.clone().unwrap_or_else(|| a.file.with_extension("obj"));
    let data = coff::to_bytes(&obj.coff).map_err(|e| format!("asm: {e}"))?;
    coff::write_file_atomic(&out, &data).map_err(|e| format!("asm: {}: {}", out.display(), c40_loader::input::io_message(&e)))?;
    if let (Some(p), Some(l)) = (&a.listing, &obj.listing) {
        coff::write_file_atomic(p, l.as_bytes()).map_err(|e| format!("asm: {}: {}", p.display(), c40_loader::input::io_message(&e)))?;
    }
    Ok(())
}
