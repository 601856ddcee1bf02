//! From a command line (lnk30 style) to files on disk: reads command files, finds and reads
//! the input files, calls [`super::link`], and writes the `.out` (atomically) and `.map`.
//!
//! Arguments are taken as lnk30 takes them: object files, libraries, options and command
//! files in any mix and order; a command file may name further command files (up to
//! [`MAX_DEPTH`] deep; a file that includes itself is an error). What a file is comes from its
//! contents, as with lnk30: TI COFF magic → object, `!<arch>` → library, anything else →
//! command file. The last `-o`, `-m`, `-e`, `-stack`, `-heap` wins; MEMORY and SECTIONS
//! directives add up.
//!
//! **Where files are looked for** (our rules, documented here):
//! - an input file named in a command file: relative to that command file's directory, then
//!   to the current directory; named on the command line: the current directory;
//! - `-l LIB`: a name with a directory part is an input file as above; otherwise `LIB` is
//!   looked up by file name in, in order: each `-i` directory (all of them, wherever they
//!   appear), the directories given to the driver ([`Config::lib_dirs`]: the CLI's
//!   `--libdir` and the `C40_LIBDIR` environment variable), the command file's directory,
//!   the current directory;
//! - `-i DIR` relative to the command file's directory (then the current directory). A DOS
//!   path such as the seed's `c:\dsptools` is mapped: drive letter dropped, `\` read as `/`;
//!   if no such directory exists it is skipped, and the library is then found by file name in
//!   the other directories — the same rule the C compiler uses for `#include "c:\dsptools\…"`;
//! - every lookup falls back to a case-insensitive match of the file name in the directory
//!   (DOS names: `C40SDOF.OBJ` finds `c40sdof.obj`);
//! - `-o`/`-m` paths are relative to the directory of the command file that names them (the
//!   current directory on the command line); a DOS path keeps only its file name.
//!   Without `-o` the output is `a.out` (lnk30's default); without `-m` no map is written.

use super::cmdfile::{self, Item, Opt};
use super::diag::{Diagnostic, Loc};
use super::{archive::Archive, AutoInit, Input, LinkOptions, LinkOutput};
use std::path::{Path, PathBuf};

/// Deepest nesting of command files.
pub const MAX_DEPTH: usize = 16;

/// Where the driver runs.
#[derive(Debug, Clone, Default)]
pub struct Config {
    /// The current directory (relative names resolve against it).
    pub cwd: PathBuf,
    /// Extra library directories, searched after the `-i` ones.
    pub lib_dirs: Vec<PathBuf>,
}

/// What a successful run produced.
#[derive(Debug, Clone)]
pub struct Report {
    pub output: LinkOutput,
    pub out_path: PathBuf,
    pub map_path: Option<PathBuf>,
}

enum Entry {
    Object {
        name: String,
        path: PathBuf,
        bytes: Vec<u8>,
    },
    Library {
        name: String,
        path: PathBuf,
        bytes: Vec<u8>,
    },
    /// `-l NAME`, resolved once all `-i` directories are known.
    LibName {
        name: String,
        base: PathBuf,
        loc: Loc,
    },
}

struct State<'a> {
    cfg: &'a Config,
    entries: Vec<Entry>,
    opts: LinkOptions,
    out: Option<PathBuf>,
    map: Option<PathBuf>,
    search: Vec<PathBuf>,
    errors: Vec<Diagnostic>,
    stack: Vec<PathBuf>,
}

fn is_dos_path(s: &str) -> bool {
    s.contains('\\')
        || (s.len() >= 2 && s.as_bytes()[1] == b':' && s.as_bytes()[0].is_ascii_alphabetic())
}

/// `c:\dsptools\x` → `dsptools/x` (drive dropped, backslashes as slashes).
fn dos_to_unix(s: &str) -> String {
    let s = if s.len() >= 2 && s.as_bytes()[1] == b':' {
        &s[2..]
    } else {
        s
    };
    s.replace('\\', "/").trim_start_matches('/').to_string()
}

fn base_name(s: &str) -> &str {
    s.rsplit(['/', '\\']).next().unwrap_or(s)
}

/// `p` if it is a file, else a case-insensitive match of its file name in its directory
/// (DOS file names, as command files written there use them, ignore case).
fn existing(p: &Path) -> Option<PathBuf> {
    existing_where(p, Path::is_file)
}

/// As [`existing`], for a directory.
fn existing_dir(p: &Path) -> Option<PathBuf> {
    existing_where(p, Path::is_dir)
}

fn existing_where(p: &Path, kind: fn(&Path) -> bool) -> Option<PathBuf> {
    if kind(p) {
        return Some(p.to_path_buf());
    }
    let name = p.file_name()?.to_str()?;
    let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let mut hits: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_str().is_some_and(|n| n.eq_ignore_ascii_case(name)))
        .map(|e| e.path())
        .filter(|p| kind(p))
        .collect();
    hits.sort();
    hits.into_iter().next()
}

fn is_coff(b: &[u8]) -> bool {
    if b.len() < 2 {
        return false;
    }
    let le = u16::from_le_bytes([b[0], b[1]]);
    let be = u16::from_be_bytes([b[0], b[1]]);
    [le, be]
        .iter()
        .any(|m| matches!(m, 0x00C2 | 0x00C1 | 0x0093))
}

impl State<'_> {
    /// Candidates for a file named `name` in a file whose directory is `base`.
    fn find_input(&self, name: &str, base: &Path) -> (Option<PathBuf>, Vec<PathBuf>) {
        let mut tried = Vec::new();
        let names: Vec<String> = if is_dos_path(name) {
            vec![dos_to_unix(name), base_name(name).to_string()]
        } else {
            vec![name.to_string()]
        };
        for n in &names {
            let p = Path::new(n);
            let cands = if p.is_absolute() {
                vec![p.to_path_buf()]
            } else {
                vec![base.join(p), self.cfg.cwd.join(p)]
            };
            for c in cands {
                if tried.contains(&c) {
                    continue;
                }
                if let Some(f) = existing(&c) {
                    return (Some(f), tried);
                }
                tried.push(c);
            }
        }
        (None, tried)
    }

    fn resolve_out(name: &str, base: &Path) -> PathBuf {
        if is_dos_path(name) {
            base.join(base_name(name))
        } else {
            base.join(name)
        }
    }

    fn read(&mut self, path: &Path, loc: &Loc) -> Option<Vec<u8>> {
        match c40_loader::input::read_input(path) {
            Ok(b) => Some(b),
            Err(e) => {
                self.errors.push(Diagnostic::at(
                    loc,
                    format!("cannot read `{}`: {e}", path.display()),
                ));
                None
            }
        }
    }

    /// Process one input file name (object, library or command file).
    fn input(&mut self, name: &str, base: &Path, loc: &Loc) {
        let (found, tried) = self.find_input(name, base);
        let Some(path) = found else {
            let t: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
            self.errors.push(Diagnostic::at(
                loc,
                format!(
                    "cannot find input file `{name}` (looked for {})",
                    t.join(", ")
                ),
            ));
            return;
        };
        let Some(bytes) = self.read(&path, loc) else {
            return;
        };
        if Archive::is_archive(&bytes) {
            self.entries.push(Entry::Library {
                name: name.to_string(),
                path,
                bytes,
            });
        } else if is_coff(&bytes) {
            self.entries.push(Entry::Object {
                name: name.to_string(),
                path,
                bytes,
            });
        } else {
            self.cmd_file(&path, &bytes, Some(loc));
        }
    }

    fn cmd_file(&mut self, path: &Path, bytes: &[u8], from: Option<&Loc>) {
        let canon = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if self.stack.contains(&canon) {
            self.errors.push(Diagnostic::at_opt(
                from,
                format!("command file `{}` includes itself", path.display()),
            ));
            return;
        }
        if self.stack.len() >= MAX_DEPTH {
            self.errors.push(Diagnostic::at_opt(
                from,
                format!("command files nested more than {MAX_DEPTH} deep"),
            ));
            return;
        }
        // Messages name the file relative to the current directory when it is below it.
        let display = path
            .strip_prefix(&self.cfg.cwd)
            .unwrap_or(path)
            .display()
            .to_string();
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t.to_string(),
            Err(e) => {
                // Old DOS files may hold stray 8-bit bytes in comments: read them as Latin-1,
                // but a file with NUL bytes is no command file.
                if bytes.contains(&0) {
                    self.errors.push(Diagnostic::at_opt(
                        from,
                        format!("`{display}` is neither a COFF object, a library nor a command file ({e})"),
                    ));
                    return;
                }
                bytes.iter().map(|&b| b as char).collect()
            }
        };
        self.opts.inputs_named_in.get_or_insert_with(|| display.clone());
        let parsed = match cmdfile::parse(&text, &display) {
            Ok(p) => p,
            Err(d) => {
                self.errors.push(d);
                return;
            }
        };
        let base = path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| self.cfg.cwd.clone());
        let base = if base.as_os_str().is_empty() {
            self.cfg.cwd.clone()
        } else {
            base
        };
        self.stack.push(canon);
        self.items(parsed.items, &base);
        self.stack.pop();
    }

    fn items(&mut self, items: Vec<Item>, base: &Path) {
        for it in items {
            match it {
                Item::Input(name, loc) => self.input(&name, base, &loc),
                Item::Memory(m) => self.opts.memory.extend(m),
                Item::Sections(s) => self.opts.sections.extend(s),
                Item::Opt(o, loc) => match o {
                    Opt::Reread => self.opts.reread = true,
                    Opt::RomInit => self.opts.autoinit = AutoInit::Rom,
                    Opt::RamInit => self.opts.autoinit = AutoInit::Ram,
                    Opt::Relocatable => self.opts.relocatable = true,
                    Opt::Output(n) => self.out = Some(Self::resolve_out(&n, base)),
                    Opt::Map(n) => self.map = Some(Self::resolve_out(&n, base)),
                    Opt::SearchDir(d) => {
                        let unix = if is_dos_path(&d) {
                            dos_to_unix(&d)
                        } else {
                            d.clone()
                        };
                        let p = Path::new(&unix);
                        let cands = if p.is_absolute() && !is_dos_path(&d) {
                            vec![p.to_path_buf()]
                        } else {
                            vec![base.join(p), self.cfg.cwd.join(p)]
                        };
                        // A directory that does not exist here (e.g. c:\dsptools) is skipped.
                        if let Some(found) = cands.iter().find_map(|c| existing_dir(c)) {
                            if !self.search.contains(&found) {
                                self.search.push(found);
                            }
                        }
                    }
                    Opt::Library(n) => {
                        if n.contains(['/', '\\']) {
                            self.input(&n, base, &loc);
                        } else {
                            self.entries.push(Entry::LibName {
                                name: n,
                                base: base.to_path_buf(),
                                loc,
                            });
                        }
                    }
                    Opt::Entry(e) => {
                        self.opts.entry = Some(e);
                        self.opts.entry_loc = Some(loc);
                    }
                    Opt::Undefine(u) => self.opts.undefine.push(u),
                    Opt::Fill(f) => self.opts.fill = Some(f),
                    Opt::Stack(n) => self.opts.stack = Some(n),
                    Opt::Heap(n) => self.opts.heap = Some(n),
                    Opt::Ignored(_) => {}
                },
            }
        }
    }

    /// Find a `-l` library by file name (module doc).
    fn find_lib(&self, name: &str, base: &Path) -> (Option<PathBuf>, Vec<PathBuf>) {
        let mut dirs: Vec<PathBuf> = self.search.clone();
        dirs.extend(self.cfg.lib_dirs.iter().cloned());
        dirs.push(base.to_path_buf());
        dirs.push(self.cfg.cwd.clone());
        let mut tried = Vec::new();
        for d in dirs {
            let c = d.join(name);
            if tried.contains(&c) {
                continue;
            }
            if let Some(f) = existing(&c) {
                return (Some(f), tried);
            }
            tried.push(c);
        }
        (None, tried)
    }
}

/// Turn command-line arguments into command-file text, one quoted word each, so they are
/// read by the same parser (and an option's argument may be the next argument).
fn args_text(args: &[String]) -> Result<String, Diagnostic> {
    let mut t = String::new();
    for a in args {
        if a.contains(['"', '\n']) {
            return Err(Diagnostic::in_file(
                "<command line>",
                format!("argument {a:?} contains a quote or a newline"),
            ));
        }
        t.push('"');
        t.push_str(a);
        t.push_str("\" ");
    }
    Ok(t)
}

/// What [`collect`] found: the inputs in order, the options, and where the output and map go.
#[derive(Debug, Clone)]
pub struct Collected {
    pub inputs: Vec<Input>,
    pub options: LinkOptions,
    pub out_path: PathBuf,
    pub map_path: Option<PathBuf>,
}

/// Parse `args` (module doc), find and read every file, and return the inputs and options
/// with the output and map paths, without linking.
pub fn collect(args: &[String], cfg: &Config) -> Result<Collected, Vec<Diagnostic>> {
    let mut st = State {
        cfg,
        entries: Vec::new(),
        opts: LinkOptions::default(),
        out: None,
        map: None,
        search: Vec::new(),
        errors: Vec::new(),
        stack: Vec::new(),
    };
    let text = args_text(args).map_err(|d| vec![d])?;
    match cmdfile::parse(&text, "<command line>") {
        Ok(p) => {
            let cwd = cfg.cwd.clone();
            st.items(p.items, &cwd);
        }
        Err(d) => return Err(vec![d]),
    }
    let entries = std::mem::take(&mut st.entries);
    let inputs = read_inputs(&mut st, entries);
    if !st.errors.is_empty() {
        return Err(st.errors);
    }
    st.opts.inputs_named_in.get_or_insert_with(|| "<command line>".to_string());
    let out = st.out.unwrap_or_else(|| cfg.cwd.join("a.out"));
    st.opts.output_name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    Ok(Collected {
        inputs,
        options: st.opts,
        out_path: out,
        map_path: st.map,
    })
}

/// The inputs of `entries` in order: objects and libraries parsed, `-l` names found on the
/// search path (a COFF file there is an object); each failure an error in `st`.
fn read_inputs(st: &mut State, entries: Vec<Entry>) -> Vec<Input> {
    let mut inputs = Vec::new();
    for e in entries {
        let (name, path, bytes) = match e {
            Entry::Object { name, path, bytes } => {
                match c40_loader::coff::parse(&bytes) {
                    Ok(c) => inputs.push(Input::object(name, c)),
                    Err(err) => st.errors.push(Diagnostic::in_file(
                        path.display().to_string(),
                        format!("not a valid COFF object: {err}"),
                    )),
                }
                continue;
            }
            Entry::Library { name, path, bytes } => (name, path, bytes),
            Entry::LibName { name, base, loc } => {
                let (found, tried) = st.find_lib(&name, &base);
                let Some(path) = found else {
                    let t: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
                    st.errors.push(Diagnostic::at(
                        &loc,
                        format!("cannot find library `{name}` (looked for {})", t.join(", ")),
                    ));
                    continue;
                };
                let Some(bytes) = st.read(&path, &loc) else {
                    continue;
                };
                if is_coff(&bytes) {
                    match c40_loader::coff::parse(&bytes) {
                        Ok(c) => inputs.push(Input::object(name, c)),
                        Err(err) => st.errors.push(Diagnostic::in_file(
                            path.display().to_string(),
                            format!("not a valid COFF object: {err}"),
                        )),
                    }
                    continue;
                }
                (name, path, bytes)
            }
        };
        match Archive::parse(&bytes) {
            Ok(a) => inputs.push(Input::library(name, a)),
            Err(err) => st.errors.push(Diagnostic::in_file(
                path.display().to_string(),
                format!("not a valid library: {err}"),
            )),
        }
    }
    inputs
}

/// [`collect`], [`super::link`], then write the output (atomically) and the map.
pub fn run(args: &[String], cfg: &Config) -> Result<Report, Vec<Diagnostic>> {
    let Collected {
        inputs,
        options: opts,
        out_path,
        map_path,
    } = collect(args, cfg)?;
    let output = super::link(&inputs, &opts)?;
    let bytes = c40_loader::coff::to_bytes(&output.coff).map_err(|e| {
        vec![Diagnostic::in_file(
            out_path.display().to_string(),
            e.to_string(),
        )]
    })?;
    c40_loader::coff::write_file_atomic(&out_path, &bytes).map_err(|e| {
        vec![Diagnostic::in_file(
            out_path.display().to_string(),
            format!("cannot write: {}", c40_loader::input::io_message(&e)),
        )]
    })?;
    if let Some(m) = &map_path {
        c40_loader::coff::write_file_atomic(m, output.map.as_bytes()).map_err(|e| {
            vec![Diagnostic::in_file(
                m.display().to_string(),
                format!("cannot write: {}", c40_loader::input::io_message(&e)),
            )]
        })?;
    }
    Ok(Report {
        output,
        out_path,
        map_path,
    })
}
