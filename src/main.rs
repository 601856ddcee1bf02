//! `c40emu`: the command-line front end. Parsing and console/file output; the work is in
//! the crates and the `c40emu` library (`src/lib.rs`: `lab`, `sweep`).

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "c40emu", version, about = "TMS320C40 emulator for the KU-FRL-1178-2 vibration lab")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Assemble TI-syntax source into a relocatable COFF object.
    Asm(cmd::asm::Args),
    /// Disassemble hex instruction words (TI syntax): `ADDR  WORD  TEXT` per word.
    Dis(cmd::dis::Args),
    /// Convert between decimal values and the C40's float formats (`float VALUE` alone: a `0x…` word to decimal, a decimal to the single word; a negative one after `--`).
    #[command(subcommand)]
    Float(cmd::float::FloatCmd),
    /// Show the sections, symbols, relocations and code of a TI COFF file.
    Objdump(cmd::objdump::Args),
    /// Link objects and libraries as TI's lnk30 does (command files, MEMORY/SECTIONS).
    Link(cmd::link::Args),
    /// Compile C (TI cl30 -v40 conventions) to assembly or an object.
    Cc(cmd::cc::Args),
    /// Compile, assemble and link a C file with a linker command file.
    Build(cmd::build::Args),
    /// Write the runtime libraries rts40.lib and prts40.lib (and optionally the headers).
    Lib(cmd::lib::Args),
    /// TI's archiver (ar30): add, replace, delete, list and extract members of a library of
    /// objects (for `link`) or of `NAME.asm` macros (for the assembler's `.mlib`).
    Ar(cmd::ar::Args),
    /// Run a COFF executable on the chip with the TIM-40's memory; print symbols and cycles.
    Exec(cmd::exec::Args),
    /// A whole lab run: kernel → NetAPI load → emulated board and bench → host program → .dat, CSV, JSON, plots.
    Run(cmd::run::Args),
    /// A grid of lab runs over any run-description fields (α × decimation × seed …), in
    /// parallel, resumable and shardable (Slurm job arrays, Kubernetes Indexed Jobs); `merge`
    /// joins shards.
    Sweep(cmd::sweep::Args),
    /// Off-line least-squares identification of a recording (§3.1-3.2), with §5.5's correction;
    /// `--online`: the kernels' own NLMS identification on it, in C40 or double arithmetic.
    Identify(cmd::identify::Args),
    /// The report's tables, figures and numbers rerun on the emulated lab, side by side with
    /// the report's values (REPRODUCTION.md, CSV, JSON, plots); shardable, `merge` joins shards.
    Reproduce(cmd::reproduce::Args),
    /// The lab of `run` under a DB40-style debugger: breakpoints (address, symbol,
    /// FILE:LINE), watchpoints, stepping by instruction and C line, watch window, memory,
    /// registers, disassembly, the `?clk` cycle counter; `--script FILE [--batch]`.
    Debug(cmd::debug::Args),
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so a print to a closed pipe (`c40emu objdump -d F | head`)
    // panicked in `println!`; the default action ends the process quietly, as `cat` does.
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let r = match cli.cmd {
        Cmd::Asm(a) => cmd::asm::run(a),
        Cmd::Dis(a) => cmd::dis::run(a),
        Cmd::Float(a) => cmd::float::run(a),
        Cmd::Objdump(a) => cmd::objdump::run(a),
        Cmd::Link(a) => cmd::link::run(a),
        Cmd::Cc(a) => cmd::cc::run(a),
        Cmd::Build(a) => cmd::build::run(a),
        Cmd::Lib(a) => cmd::lib::run(a),
        Cmd::Ar(a) => cmd::ar::run(a),
        Cmd::Exec(a) => cmd::exec::run(a),
        Cmd::Run(a) => cmd::run::run(a),
        Cmd::Sweep(a) => cmd::sweep::run(a),
        Cmd::Identify(a) => cmd::identify::run(a),
        Cmd::Reproduce(a) => cmd::reproduce::run(a),
        Cmd::Debug(a) => cmd::debug::run(a),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("c40emu: {e}");
            ExitCode::FAILURE
        }
    }
}
