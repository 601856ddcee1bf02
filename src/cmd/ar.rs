//! `c40emu ar COMMAND[OPTIONS] LIBRARY [FILES...]`: TI's archiver (ar30; SPRU035 "Archiver
//! Description", also SPRU513 §7): libraries of object files for the linker and of `NAME.asm`
//! macro definitions for the assembler's `.mlib`, in the `ar` format of
//! [`c40_isr_kernel::link::archive`] (symbol index of the COFF members kept).
//!
//! Commands (one, first, with or without `-`): `a` add the files (a member of that name
//! already there is refused), `r` replace the members of the files' names in place or add
//! them at the end, `d` delete the named members, `t` list the members (all, or the named
//! ones) in archive order, `x` extract the members (all, or the named ones) into the current
//! directory or `--out DIR`, unchanged byte for byte. A member is named by its file's last
//! path component.
//!
//! Options (TI's letters, in the command word or as `-e`, `-qs`, ...):
//! A library name without an extension gets `.lib`, TI's default library extension
//! (`-a mylib f.obj` writes `mylib.lib`; stated for TI's C6000 archiver in 3L's Diamond manual,
//! help.3l.com/Sundance/libraries.htm — no stored ar30 page gives it).
//! - `e`: take member (file) names as given. Without it a name with no extension is taken
//!   with TI's default object extension, `.obj` (`-a mylib f` adds `f.obj`). This is how TI's
//!   later archiver guides give `-e` ("not to use the default extension .obj for member
//!   names"); no stored page states it for ar30, so it is the recollection of two readers
//!   of those guides, not a cited page.
//! - `q`: quiet. This archiver prints no banner; `q` silences its status lines (the ones `v`
//!   adds for `a`/`r`/`d`/`x`), not the listings `t` and `s` are asked for.
//! - `s`: after the command, list the library's symbol index — every global symbol its COFF
//!   members define — a line `SYMBOL in MEMBER` each, in index order (member order). Taken
//!   with every command.
//! - `u`: only with `r` (else an error): a file whose member is there replaces it only when the
//!   file's modification time is later than the member's header date; the members it writes
//!   record their file's time (seconds since 1970). Members written without `u` are dated 0
//!   (so the library stays reproducible) and so count as older than any file.
//! - `v`: a line per member done (`a`/`r`/`d`/`x - NAME`, `u - NAME kept ...`), sizes with `t`.
//!
//! The stored guide pages give the archiver's purpose and the macro-library rules but not its
//! invocation page; where that is silent this follows the Unix `ar` that ar30 copies: `a`/`r`
//! create a missing library, `-a` of a name already there is an error (the library is left
//! as it was), `-u` compares dates to the second as Unix `ar -ru` does, `-s` prints what
//! `nm --print-armap` does. Every change is written to a temporary file beside the library
//! and renamed over it, so a failed command (a missing file, a member not found, a bad name)
//! leaves the library unchanged.

use c40_isr_kernel::link::archive::{check_member_name, Archive, Member};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// Directory `x` extracts into (created if missing; default: the current directory).
    #[arg(long = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// COMMAND[OPTIONS] LIBRARY [FILES...]: command a (add), r (replace or add), d (delete),
    /// t (table of contents), x (extract); options e (no `.obj` added to member names), q (quiet), s (list
    /// the symbol index), u (with r: only newer files), v (verbose), e.g. `-a lib.lib x.obj`,
    /// `-ru lib x.obj`, `-ts lib.lib`, `-x lib.lib --out DIR`.
    #[arg(required = true, allow_hyphen_values = true, num_args = 1.., value_name = "ARGS")]
    pub args: Vec<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Command {
    Add,
    Replace,
    Delete,
    Table,
    Extract,
}

/// The options after the command letter (SPRU035 "Archiver Description"; see the module doc).
#[derive(Default)]
struct Options {
    /// `e`: member names as given, no `.obj` added.
    no_ext: bool,
    /// `q`: no status lines.
    quiet: bool,
    /// `s`: list the library's symbol index.
    symbols: bool,
    /// `u`: with `r`, replace only members older than their files.
    update: bool,
    /// `v`: a line per member done, sizes with `t`.
    verbose: bool,
}

struct Parsed {
    cmd: Command,
    opt: Options,
    lib: PathBuf,
    files: Vec<String>,
    out: Option<PathBuf>,
}

/// One option letter of `from` into `o`.
fn option(o: &mut Options, c: char, from: &str) -> Result<(), String> {
    let flag = match c {
        'e' => &mut o.no_ext,
        'q' => &mut o.quiet,
        's' => &mut o.symbols,
        'u' => &mut o.update,
        'v' => &mut o.verbose,
        _ => return Err(format!("ar: unknown option `{c}` in `{from}` (the options are e, q, s, u and v)")),
    };
    *flag = true;
    Ok(())
}

/// The library's file name: TI's archiver adds `.lib` to a name without an extension.
fn library_path(name: String) -> PathBuf {
    let p = PathBuf::from(&name);
    if p.extension().is_some() || p.file_name().is_none() {
        return p;
    }
    PathBuf::from(name + ".lib")
}

/// A member's (file's) name: TI's archiver adds `.obj` to a name without an extension
/// unless `-e` is given.
fn member_name(name: String, no_ext: bool) -> String {
    let p = Path::new(&name);
    if no_ext || p.extension().is_some() || p.file_name().is_none() {
        return name;
    }
    name + ".obj"
}

/// The command word, options, `--out`, library and files, in that order (`--out` anywhere).
fn parse(a: Args) -> Result<Parsed, String> {
    let mut out = a.out;
    let mut rest = Vec::new();
    let mut it = a.args.into_iter();
    while let Some(s) = it.next() {
        if s == "--out" {
            out = Some(it.next().ok_or("ar: `--out` needs a directory")?.into());
        } else if let Some(d) = s.strip_prefix("--out=") {
            out = Some(d.into());
        } else {
            rest.push(s);
        }
    }
    let mut rest = rest.into_iter().peekable();
    let word = rest.next().ok_or("ar: missing the command (a, r, d, t or x)")?;
    let letters = word.strip_prefix('-').unwrap_or(&word);
    let mut chars = letters.chars();
    let cmd = match chars.next() {
        Some('a') => Command::Add,
        Some('r') => Command::Replace,
        Some('d') => Command::Delete,
        Some('t') => Command::Table,
        Some('x') => Command::Extract,
        _ => return Err(format!("ar: `{word}` is not a command (a, r, d, t or x)")),
    };
    let mut opt = Options::default();
    for c in chars {
        option(&mut opt, c, &word)?;
    }
    while let Some(o) = rest.next_if(|s| s.starts_with('-') && s.len() > 1) {
        for c in o[1..].chars() {
            option(&mut opt, c, &o)?;
        }
    }
    if opt.update && cmd != Command::Replace {
        return Err(format!("ar: option `u` (replace only older members) needs the command r, not `{word}`"));
    }
    let lib = library_path(rest.next().ok_or("ar: missing the library name")?);
    let files: Vec<String> = rest.map(|f| member_name(f, opt.no_ext)).collect();
    if files.is_empty() && matches!(cmd, Command::Add | Command::Replace | Command::Delete) {
        return Err(format!("ar: `{word}` needs the files or members to work on"));
    }
    Ok(Parsed { cmd, opt, lib, files, out })
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let p = parse(a)?;
    let lib_name = p.lib.display().to_string();
    let creating = matches!(p.cmd, Command::Add | Command::Replace) && !p.lib.exists();
    let mut ar = if creating {
        Archive::default()
    } else {
        let bytes = c40_loader::input::read_input(&p.lib).map_err(|e| format!("ar: {lib_name}: {e}"))?;
        Archive::parse(&bytes).map_err(|e| format!("ar: {lib_name}: {e}"))?
    };
    // Status lines (`-v`, silenced by `-q`); the listings of `-t` and `-s` are not status.
    let status = |line: String| {
        if p.opt.verbose && !p.opt.quiet {
            println!("{line}");
        }
    };
    match p.cmd {
        Command::Add | Command::Replace => {
            if creating {
                status(format!("creating {lib_name}"));
            }
            for f in &p.files {
                add_or_replace(&mut ar, &p, f, &lib_name, &status)?;
            }
            write_atomic(&p.lib, &ar.to_bytes())?;
        }
        Command::Delete => {
            for n in &p.files {
                ar.delete(n).map_err(|e| format!("ar: {lib_name}: {e}"))?;
                status(format!("d - {n}"));
            }
            write_atomic(&p.lib, &ar.to_bytes())?;
        }
        Command::Table => {
            for m in chosen(&ar, &p.files, &lib_name)? {
                if p.opt.verbose {
                    println!("{:>10}  {}", m.data.len(), m.name);
                } else {
                    println!("{}", m.name);
                }
            }
        }
        Command::Extract => extract(&ar, &p, &lib_name, &status)?,
    }
    if p.opt.symbols {
        // The library as it now is: the symbol index the linker searches, in its order.
        for (sym, i) in &ar.index {
            if let Some(m) = ar.members.get(*i) {
                println!("{sym} in {}", m.name);
            }
        }
    }
    Ok(())
}

/// `-a`/`-r` of one file; with `-u`, a member of that name is replaced only when the file's
/// modification time is later than the member's header date (Unix `ar -ru`), and the member
/// then records the file's time.
fn add_or_replace(ar: &mut Archive, p: &Parsed, f: &str, lib: &str, status: &dyn Fn(String)) -> Result<(), String> {
    let m = member_from_file(f)?;
    let name = m.name.clone();
    if p.cmd == Command::Add {
        ar.add(m).map_err(|e| format!("ar: {lib}: {e}"))?;
        status(format!("a - {name}"));
        return Ok(());
    }
    let date = if p.opt.update { Some(modified_seconds(f)?) } else { None };
    if let (Some(d), Some(i)) = (date, ar.position(&name)) {
        if d <= ar.date(i) {
            status(format!("u - {name} kept (the member is not older than the file)"));
            return Ok(());
        }
    }
    let replaced = ar.replace(m).map_err(|e| format!("ar: {lib}: {e}"))?;
    if let (Some(d), Some(i)) = (date, ar.position(&name)) {
        ar.set_date(i, d);
    }
    status(format!("{} - {name}", if replaced { "r" } else { "a" }));
    Ok(())
}

/// A file's modification time in whole seconds since 1970 (before 1970: 0).
fn modified_seconds(f: &str) -> Result<u64, String> {
    let t = std::fs::metadata(f)
        .and_then(|m| m.modified())
        .map_err(|e| format!("ar: {f}: {}", c40_loader::input::io_message(&e)))?;
    Ok(t.duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()))
}

/// `-x`: the members chosen, into `--out DIR` or the current directory.
fn extract(ar: &Archive, p: &Parsed, lib: &str, status: &dyn Fn(String)) -> Result<(), String> {
    let dir = p.out.clone().unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&dir).map_err(|e| format!("ar: --out {}: {}", dir.display(), c40_loader::input::io_message(&e)))?;
    let members = chosen(ar, &p.files, lib)?;
    // Every name is checked before any file is written: an archive made elsewhere may name a
    // member `../x`.
    for m in &members {
        check_member_name(&m.name).map_err(|e| format!("ar: {lib}: member {e}: not extracted"))?;
    }
    for m in members {
        let to = dir.join(&m.name);
        std::fs::write(&to, &m.data).map_err(|e| format!("ar: {}: {}", to.display(), c40_loader::input::io_message(&e)))?;
        status(format!("x - {}", m.name));
    }
    Ok(())
}

/// The members named (all when none are), in archive order; a name not there is an error.
fn chosen<'a>(ar: &'a Archive, names: &[String], lib: &str) -> Result<Vec<&'a Member>, String> {
    if names.is_empty() {
        return Ok(ar.members.iter().collect());
    }
    if let Some(n) = names.iter().find(|n| ar.position(n).is_none()) {
        return Err(format!("ar: {lib}: no member `{n}`"));
    }
    Ok(ar.members.iter().filter(|m| names.contains(&m.name)).collect())
}

/// A file as a member named by its last path component.
fn member_from_file(f: &str) -> Result<Member, String> {
    let p = Path::new(f);
    let name = p
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("ar: {f}: not a file name"))?;
    check_member_name(&name).map_err(|e| format!("ar: {f}: {e}"))?;
    let data = c40_loader::input::read_input(p).map_err(|e| format!("ar: {f}: {e}"))?;
    Ok(Member { name, data })
}

/// Write the library through [`c40_loader::coff::write::write_file_atomic`] (a temporary file
/// beside it, renamed over it): the library is either the old one or the new one.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    c40_loader::coff::write::write_file_atomic(path, bytes)
        .map_err(|e| format!("ar: {}: {}", path.display(), c40_loader::input::io_message(&e)))
}
