//! The C compiler: C89 as TI's cl30 `-v40` compiles it for the seed's kernels (small
//! model, stack parameters, unoptimized style; reference `c4x-toolchain-and-board.md` §3),
//! producing TI-syntax assembly for [`crate::asm`].
//!
//! Pipeline, one module each:
//! - [`lex`]: tokens; [`pp`]: the preprocessor (includes, macros, conditionals);
//! - [`parse`]: recursive-descent parser → [`ast`];
//! - [`sema`]: names, [`types`], conversions, frames → [`ir`];
//! - [`codegen`] (+ [`regs`], [`consts`]): expression and statement code;
//!   [`emit`]: the file (data, prologues/epilogues, interrupt functions, `.cinit`);
//! - [`build`]: compile + assemble + link with a `.cmd` file.
//!
//! Diagnostics are `file:line:col: error: message`, saying what was expected; the
//! compiler stops at the first syntax error, and at the first semantic error of each
//! function. No input makes it panic (a proptest feeds it random and mutated C).

pub mod ast;
pub mod build;
pub mod codegen;
pub mod consts;
pub mod diag;
pub mod emit;
pub mod headers;
pub mod ir;
pub mod lex;
pub mod parse;
pub mod pp;
pub mod regs;
pub mod sema;
pub mod tags;
pub mod types;

use std::path::{Path, PathBuf};

pub use build::{build, build_full, BuildError, BuildOptions, Built};
pub use diag::{Diagnostic, Severity};

/// Options for one compilation (the CLI's `-I`, `-D`, `-s`).
#[derive(Clone, Debug, Default)]
pub struct CcOptions {
    /// Directories searched for `#include` files after the including file's directory and
    /// before the embedded headers.
    pub include_dirs: Vec<PathBuf>,
    /// `-D NAME=VALUE` (`-D NAME` is `("NAME", "1")`).
    pub defines: Vec<(String, String)>,
    /// `-s`: interleave the C source lines, as `;` comments, with the assembly.
    pub listing: bool,
    /// `-g`: cl30 -g's function records too (`.sym` of the function, `.func`/`.endfunc`,
    /// `.line` per statement, `.sym` of each parameter, C_ARG 9, and local, C_AUTO 1).
    pub debug: bool,
}

/// A successful compilation.
#[derive(Clone, Debug)]
pub struct Compiled {
    pub asm: String,
    pub warnings: Vec<Diagnostic>,
}

/// Compile C source text (named `file_name` in diagnostics) to assembly text.
/// `#include` reads the file system ([`fs_loader`]) and the embedded headers.
pub fn compile(src: &str, file_name: &str, opts: &CcOptions) -> Result<String, Vec<Diagnostic>> {
    compile_full(src, file_name, opts, &mut fs_loader(opts.include_dirs.clone())).map(|c| c.asm)
}

/// Compile with `#include` resolved by `loader` (see [`pp::Loader`]), keeping warnings.
pub fn compile_full(src: &str, file_name: &str, opts: &CcOptions, loader: &mut pp::Loader<'_>) -> Result<Compiled, Vec<Diagnostic>> {
    let out = match pp::preprocess(src, file_name, &opts.defines, loader) {
        Ok(o) => o,
        Err((msgs, files)) => return Err(msgs.iter().map(|m| m.resolve(&files)).collect()),
    };
    let files = &out.files;
    let resolve = |v: &[diag::Msg]| -> Vec<Diagnostic> { v.iter().map(|m| m.resolve(files)).collect() };
    let mut warnings = resolve(&out.warnings);
    let eof = out.tokens.last().map_or(diag::Loc { file: out.main, line: 1, col: 1 }, |t| t.loc);
    let mut p = parse::Parser::new(&out.tokens, eof);
    let items = match p.unit() {
        Ok(i) => i,
        Err(e) => {
            let mut d = resolve(&[e]);
            d.extend(resolve(&p.warnings));
            return Err(d);
        }
    };
    warnings.extend(resolve(&p.warnings));
    let (prog, w) = match sema::Sema::new().run(&items) {
        Ok(x) => x,
        Err(errs) => {
            let mut d = resolve(&errs);
            d.extend(warnings);
            return Err(d);
        }
    };
    warnings.extend(resolve(&w));
    let listing = emit::Listing { texts: &out.texts, main: out.main };
    match emit::program(&prog, if opts.listing { Some(&listing) } else { None }, file_name, opts.debug) {
        Ok(asm) => Ok(Compiled { asm, warnings }),
        Err(e) => Err(resolve(&e)),
    }
}

/// `#include` from the file system, then the embedded headers: a quoted name is looked
/// for in the including file's directory, then (both kinds) in each of `dirs`, as written
/// and by its last path component (so `c:\dsptools\math.h` finds `math.h`), then among
/// [`headers`].
pub fn fs_loader(dirs: Vec<PathBuf>) -> impl FnMut(&str, bool, &str) -> Result<(String, String), String> {
    move |name: &str, angled: bool, from: &str| {
        let base = headers::base_name(name);
        let mut tries: Vec<PathBuf> = Vec::new();
        let plain = !name.contains('\\') && !name.contains(':');
        let from_dir = Path::new(from).parent().map(Path::to_path_buf).unwrap_or_default();
        if !angled {
            if plain {
                tries.push(from_dir.join(name));
            }
            tries.push(from_dir.join(base));
        }
        for d in &dirs {
            if plain {
                tries.push(d.join(name));
            }
            tries.push(d.join(base));
        }
        tries.dedup();
        for t in &tries {
            if t.is_file() {
                if let Ok(bytes) = c40_loader::input::read_input(t) {
                    return Ok((t.display().to_string(), String::from_utf8_lossy(&bytes).into_owned()));
                }
            }
        }
        embedded(name, &tries)
    }
}

/// An in-memory loader for tests and the `run` command: `files` by name (matched like
/// headers, by last path component, without case), then the embedded headers.
pub fn memory_loader(files: Vec<(String, String)>) -> impl FnMut(&str, bool, &str) -> Result<(String, String), String> {
    move |name: &str, _angled: bool, _from: &str| {
        let base = headers::base_name(name);
        if let Some((n, t)) = files.iter().find(|(n, _)| headers::base_name(n).eq_ignore_ascii_case(base)) {
            return Ok((n.clone(), t.clone()));
        }
        embedded(name, &[])
    }
}

fn embedded(name: &str, tried: &[PathBuf]) -> Result<(String, String), String> {
    if let Some((n, t)) = headers::find(name) {
        return Ok((format!("<built-in>/{n}"), t.to_string()));
    }
    let looked = tried.iter().map(|t| t.display().to_string()).collect::<Vec<_>>();
    let mut m = format!("cannot find include file `{name}`");
    if !looked.is_empty() {
        m.push_str(&format!(" (looked in {}", looked.join(", ")));
        m.push_str(&format!(" and among the built-in headers: {})", headers::names().join(", ")));
    } else {
        m.push_str(&format!(" (built-in headers: {})", headers::names().join(", ")));
    }
    Err(m)
}
