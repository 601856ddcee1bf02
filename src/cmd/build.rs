//! `c40emu build FILE.c --cmd FILE.cmd [-o FILE.out] [-I DIR]… [-D NAME[=VAL]]…`: compile,
//! assemble and link in one go, as the seed's `cl30` + `lnk30 FILE.CMD` did
//! (`c40_isr_kernel::cc::build`). The object the `.cmd` names (`C40SDOF.OBJ`) is the one
//! just compiled; `-l` libraries are read from the `.cmd`'s `-i` directories (relative
//! to the `.cmd`'s own directory) or, when not there, taken from the runtime built into
//! the tool (`rts40.lib`, `prts40.lib`). `-o` overrides the `.cmd`'s output; the map the
//! `.cmd` names (`-m`) is written next to the output.
//!
//! Without `--cmd` the program is linked with the seed's C40SDOF.CMD, built into the tool:
//! the TIM-40 module's memory as the lab used it (`.text` in ERAM2 at 0x80000000, `.data`
//! and `.bss` in ERAM0 at 0x300000, `.cinit` and the vectors in IRAM1, the stack in IRAM0),
//! so a program for `c40emu exec` needs no linker command file of its own. The output is
//! then FILE.out (not the `.cmd`'s C40SDOF.OUT) and no map is written.

use std::path::{Path, PathBuf};

use c40_isr_kernel::cc::{self, BuildOptions, CcOptions};
use c40_isr_kernel::link::{cmdfile, Archive};
use c40_loader::coff;

#[derive(clap::Args)]
pub struct Args {
    /// C source file.
    pub file: PathBuf,
    /// Linker command file (default: the seed's C40SDOF.CMD, the TIM-40 module's memory).
    #[arg(long = "cmd")]
    pub cmd: Option<PathBuf>,
    /// Output executable (default: the `.cmd`'s `-o`; FILE.out without `--cmd`).
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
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

fn base(n: &str) -> &str {
    n.rsplit(['/', '\\']).next().unwrap_or(n)
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let src = c40_loader::input::read_input(&a.file).map_err(|e| format!("build: {}: {e}", a.file.display()))?;
    let src = String::from_utf8_lossy(&src).into_owned();
    let (cmd, cmd_name, cmd_dir) = match &a.cmd {
        Some(path) => {
            let cmd = c40_loader::input::read_input(path).map_err(|e| format!("build: {}: {e}", path.display()))?;
            (String::from_utf8_lossy(&cmd).into_owned(), path.display().to_string(), path.parent().map(Path::to_path_buf).unwrap_or_default())
        }
        None => {
            let seed = c40emu::lab::kernel::seed_kernel("sdof").map_err(|e| format!("build: {e}"))?;
            eprintln!("build: no --cmd: linking with the seed's C40SDOF.CMD (built in: the TIM-40 module's memory; .text in ERAM2 at 0x80000000, .data and .bss in ERAM0 at 0x300000, the stack in IRAM0)");
            (seed.cmd.to_string(), "C40SDOF.CMD (built in)".to_string(), PathBuf::new())
        }
    };
    let parsed = cmdfile::parse(&cmd, &cmd_name).map_err(|d| d.to_string())?;
    let sum = parsed.summary();
    let mut libraries = Vec::new();
    let mut objects = Vec::new();
    let stem = a.file.file_stem().map(|s| s.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    for n in &sum.files {
        let b = base(&n.name);
        let mut dirs: Vec<PathBuf> = vec![cmd_dir.clone()];
        for d in &sum.search_dirs {
            let p = PathBuf::from(d.replace('\\', "/"));
            dirs.push(if p.is_absolute() { p } else { cmd_dir.join(p) });
        }
        let on_disk = dirs.iter().map(|d| d.join(b)).find(|p| p.is_file());
        if n.library {
            let arch = match on_disk {
                Some(p) => {
                    let bytes = c40_loader::input::read_input(&p).map_err(|e| format!("build: {}: {e}", p.display()))?;
                    Archive::parse(&bytes).map_err(|e| format!("build: {}: {e}", p.display()))?
                }
                None => match cc::build::embedded_library(b) {
                    Some(a) => a.map_err(|e| format!("build: the built-in {b}: {e}"))?,
                    None => continue, // reported by the build as missing
                },
            };
            libraries.push((n.name.clone(), arch));
        } else if base(&n.name).rsplit_once('.').map_or(b, |(s, _)| s).to_ascii_lowercase() != stem {
            if let Some(p) = on_disk {
                let bytes = c40_loader::input::read_input(&p).map_err(|e| format!("build: {}: {e}", p.display()))?;
                objects.push((n.name.clone(), coff::parse(&bytes).map_err(|e| format!("build: {}: {e}", p.display()))?));
            }
        }
    }
    let opts = BuildOptions {
        cc: CcOptions { include_dirs: a.include.clone(), defines: a.define.iter().map(|d| super::cc::parse_define(d)).collect(), listing: false, debug: a.debug },
        libraries,
        objects,
        // (Without --cmd the built-in .cmd's C40SDOF.OUT is not the user's file's name.)
        output: a.output.clone().or_else(|| a.cmd.is_none().then(|| a.file.with_extension("out"))).map(|p| p.display().to_string()),
    };
    let name = a.file.display().to_string();
    let built = cc::build_full(&src, &name, &cmd, &cmd_name, &opts, &mut cc::fs_loader(opts.cc.include_dirs.clone())).map_err(|e| format!("{e}\nbuild: failed"))?;
    for w in &built.warnings {
        eprintln!("{w}");
    }
    let out = a.output.clone().or_else(|| built.output.as_ref().map(PathBuf::from)).unwrap_or_else(|| a.file.with_extension("out"));
    let data = coff::to_bytes(&built.link.coff).map_err(|e| format!("build: {e}"))?;
    coff::write_file_atomic(&out, &data).map_err(|e| format!("build: {}: {}", out.display(), c40_loader::input::io_message(&e)))?;
    if let Some(m) = built.map.as_ref().filter(|_| a.cmd.is_some()) {
        let p = out.parent().map(Path::to_path_buf).unwrap_or_default().join(base(m));
        coff::write_file_atomic(&p, built.link.map.as_bytes()).map_err(|e| format!("build: {}: {}", p.display(), c40_loader::input::io_message(&e)))?;
    }
    Ok(())
}
