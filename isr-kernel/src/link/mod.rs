//! The linker: TI lnk30's behaviour for the TMS320C40 (issue 5).
//!
//! - [`cmdfile`]: lexer/parser of linker command files (options, file names, MEMORY, SECTIONS);
//! - [`archive`]: libraries (Unix `ar` with a symbol index), reader and writer;
//! - [`layout`]: allocation of output sections into MEMORY ranges;
//! - [`reloc`]: patching relocated fields;
//! - [`map`]: the `.map` listing;
//! - [`driver`]: command lines and command files on disk → [`link`] → `.out`/`.map` files.
//!
//! [`link`] is the library entry point: in-memory objects and libraries plus [`LinkOptions`]
//! give a [`LinkOutput`] (an executable [`Coff`], the map text, the layout) or every error
//! found, as [`Diagnostic`]s.
//!
//! Rules implemented, with their sources:
//! - **Symbols.** A `C_EXT` symbol with a section (or absolute) defines a global; two
//!   definitions are an error naming both files. `C_EXT` with section 0 and value 0 is a
//!   reference; with a value > 0 it is a common block of that many words (SysV COFF), allocated
//!   at the end of `.bss` unless some file defines the symbol. An undefined symbol is an error
//!   listing each place (`file(section+offset)`) that refers to it.
//! - **Libraries** are searched where they appear among the inputs: members that define a
//!   currently undefined symbol are loaded (by the archive's symbol index), repeatedly, until
//!   that library resolves nothing new. With `-x` all libraries are then searched again, in
//!   order, until a whole round loads nothing (TI: "-x reread libraries"). Without `-x` a
//!   symbol first referenced after the library that defines it stays undefined.
//! - **Sections.** Each SECTIONS entry makes an output section from the input sections its list
//!   names (no list or `{ }`: the same-named input sections of every file), in input order;
//!   an input section goes to the first entry that claims it. Input sections no entry claims go
//!   to the output section of the same name (made after the listed ones, in order of first
//!   appearance) — lnk30's rule for unlisted sections. Pieces are concatenated, each at its own
//!   alignment (the STYP alignment field); the output section's alignment is the largest of
//!   those and `align=`. Allocation: see [`layout`].
//! - **Uninitialized** sections (every piece without raw data: `.bss`, `.usect`) take space and
//!   get no data (STYP_BSS). Holes in initialized sections are filled with the section's
//!   `fill`, else the memory range's `fill`, else `-f`, else 0.
//! - **Autoinitialization** (reference §2.6, §3.6): with `-c` the `.cinit` output section is an
//!   ordinary loaded section, the linker appends the terminating zero word, and `cinit` is its
//!   start; with `-cr` `.cinit` gets the same terminator but is marked STYP_COPY (kept in the
//!   file for the loader, occupying no target memory) and `cinit` is −1 (0xFFFFFFFF), which
//!   TI's `c_int00` takes as "nothing to copy". Without any `.cinit` input, `cinit` is −1 too.
//!   With `-c`/`-cr` or `-stack N`, `.stack` is at least N words (default 0x400) and
//!   `__STACK_SIZE` is its size; with `-heap N` (or a `.sysmem` input), `.sysmem` is at least
//!   N words (default 0x400) and `__SYSMEM_SIZE` its size.
//! - **Linker-defined symbols** (TI C54x assembly tools guide §7.14.4–7.14.5 and SPRU513, "Symbols
//!   Automatically Defined by the Linker"; same linker family as lnk30): `.text`,
//!   `.data`, `.bss` (section starts), `etext`, `edata`, `end` (first word after .text, .data,
//!   .bss); 0 when the section does not exist. They resolve references only when no input
//!   defines the name. `etext`/`edata`/`end` and the autoinit/stack/heap symbols are written to
//!   the output as `C_EXT` symbols; `.text`/`.data`/`.bss` are the output's section symbols.
//! - **Entry point**: `-e SYM` (or a number); without it `_c_int00` when autoinitializing and
//!   defined, else the start of `.text`, else 0.
//! - **Output**: COFF2 executable through the loader's writer: optional header, flags
//!   F_RELFLG|F_EXEC|F_LNNO|F_LITTLE|F_VERS (what bfd writes, 0x0117), no relocations or line
//!   numbers; symbols kept: for each input file its `.file` entry (one is made if the file had
//!   none) and its local symbols, then all globals in order of definition, then the commons and
//!   linker-defined symbols. Section-symbol aux entries keep the input's values (as bfd does).

pub mod archive;
pub mod cmdfile;
mod debug;
pub mod diag;
pub mod driver;
pub mod layout;
pub mod map;
pub mod reloc;

pub use archive::Archive;
pub use cmdfile::{Alloc, MemRange, SecType, SectionSpec};
pub use diag::{Diagnostic, Loc, Severity};

use c40_loader::coff::{self, styp, Coff, Section, StorageClass, Symbol, N_ABS, N_DEBUG, N_UNDEF};
use debug::debug_lines;
use layout::{Range, Space};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// One input of a link.
#[derive(Debug, Clone)]
pub enum Input {
    /// A relocatable object; `name` is how messages and the map name it.
    Object { name: String, coff: Coff },
    /// A library.
    Library { name: String, archive: Archive },
}

impl Input {
    pub fn object(name: impl Into<String>, coff: Coff) -> Self {
        Input::Object {
            name: name.into(),
            coff,
        }
    }
    pub fn library(name: impl Into<String>, archive: Archive) -> Self {
        Input::Library {
            name: name.into(),
            archive,
        }
    }
}

/// Autoinitialization model (`-c` / `-cr`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AutoInit {
    #[default]
    None,
    /// `-c`: ROM model, `c_int00` copies `.cinit`.
    Rom,
    /// `-cr`: RAM model, the loader processes `.cinit`.
    Ram,
}

/// What the command files and options say, minus the input files.
#[derive(Debug, Clone, Default)]
pub struct LinkOptions {
    /// MEMORY ranges; empty: the whole address space as one range (see [`layout`]).
    pub memory: Vec<MemRange>,
    pub sections: Vec<SectionSpec>,
    /// `-e`: a symbol name or a number.
    pub entry: Option<String>,
    pub entry_loc: Option<Loc>,
    pub autoinit: AutoInit,
    /// `-x`.
    pub reread: bool,
    /// `-stack N`.
    pub stack: Option<u32>,
    /// `-heap N`.
    pub heap: Option<u32>,
    /// `-u SYM`.
    pub undefine: Vec<String>,
    /// `-f N`.
    pub fill: Option<u32>,
    /// `-r`: not supported (an error).
    pub relocatable: bool,
    /// Output file name, for the map header.
    pub output_name: String,
}

/// Largest initialized output section (words) the linker builds: 16M words = 64 MiB.
pub const MAX_INITIALIZED_WORDS: u64 = 0x0100_0000;

/// Default size of `.stack` and `.sysmem` (words) when `-stack`/`-heap` give none.
pub const DEFAULT_STACK: u32 = 0x400;

/// One input piece of an output section.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piece {
    /// File (`a.obj`, `rts40.lib(boot.obj)`) or what the linker made (`*COMMON*`, `*linker*`).
    pub file: String,
    /// Input section name (`.text`), a common symbol's name, or a description.
    pub section: String,
    /// Run address.
    pub addr: u32,
    pub size: u32,
    /// Whether the piece has raw data.
    pub initialized: bool,
}

/// One output section as allocated.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutSection {
    pub name: String,
    pub load: u32,
    pub run: u32,
    pub size: u32,
    pub flags: u32,
    pub align: u32,
    /// The MEMORY range it went into (the load allocation).
    pub memory: Option<String>,
    pub run_memory: Option<String>,
    pub pieces: Vec<Piece>,
}

/// A global symbol of the output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Global {
    pub name: String,
    pub value: u32,
    /// Output section number (1-based), or N_ABS.
    pub section: i16,
    /// Where it came from (file name, `*COMMON*`, `*linker*`).
    pub origin: String,
}

/// A memory range with its use, for the map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemUse {
    pub name: String,
    pub origin: u32,
    pub length: u64,
    pub used: u64,
    pub attrs: Option<String>,
    pub fill: Option<u32>,
}

/// The result of a link.
#[derive(Debug, Clone)]
pub struct LinkOutput {
    pub coff: Coff,
    pub map: String,
    pub entry: u32,
    pub entry_symbol: Option<String>,
    pub sections: Vec<OutSection>,
    pub globals: Vec<Global>,
    pub memory: Vec<MemUse>,
    /// Names of the files linked (objects and loaded library members), in order.
    pub files: Vec<String>,
    pub warnings: Vec<Diagnostic>,
}

impl LinkOutput {
    pub fn section(&self, name: &str) -> Option<&OutSection> {
        self.sections.iter().find(|s| s.name == name)
    }
    pub fn global(&self, name: &str) -> Option<u32> {
        self.globals
            .iter()
            .find(|g| g.name == name)
            .map(|g| g.value)
    }
}

/// One object in the link.
struct Obj {
    name: String,
    /// Names an input list may match: the file name and, for a library member, the member.
    match_names: Vec<String>,
    coff: Coff,
}

#[derive(Clone, Copy)]
enum Src {
    /// (object, section index)
    Input(usize, usize),
    /// Words the linker adds (`initialized` = filled with data).
    Zero {
        initialized: bool,
    },
    Common,
}

struct PieceB {
    src: Src,
    file: String,
    section: String,
    offset: u64,
    size: u64,
    align: u64,
    initialized: bool,
}

struct OSec {
    name: String,
    spec: Option<usize>,
    pieces: Vec<PieceB>,
    size: u64,
    align: u64,
    flags: u32,
    has_data: bool,
    load: u64,
    run: u64,
    memory: Option<String>,
    run_memory: Option<String>,
}

/// The symbols the linker itself can define (see the module doc).
fn linker_symbol_names(opts: &LinkOptions) -> Vec<&'static str> {
    let mut v = vec![".text", ".data", ".bss", "etext", "edata", "end"];
    if opts.autoinit != AutoInit::None {
        v.push("cinit");
    }
    if opts.autoinit != AutoInit::None || opts.stack.is_some() {
        v.push("__STACK_SIZE");
    }
    v.push("__SYSMEM_SIZE");
    v
}

fn is_global_def(s: &Symbol) -> bool {
    s.class == StorageClass::C_EXT && s.section != N_UNDEF && s.section >= N_ABS
}
fn is_global_ref(s: &Symbol) -> bool {
    s.class == StorageClass::C_EXT && s.section == N_UNDEF
}

struct Linker {
    objs: Vec<Obj>,
    /// Global definitions: name → (object, symbol index in its list).
    defs: HashMap<String, (usize, usize)>,
    def_order: Vec<String>,
    /// Common blocks not (yet) defined: name → size.
    commons: BTreeMap<String, u32>,
    undef: BTreeSet<String>,
    errors: Vec<Diagnostic>,
    warnings: Vec<Diagnostic>,
    provided: Vec<&'static str>,
}

impl Linker {
    fn add_object(&mut self, name: String, match_names: Vec<String>, coff: Coff) {
        let oi = self.objs.len();
        // Objects made in memory (not read from a file) could disagree with themselves.
        for s in &coff.sections {
            if !s.data.is_empty() && s.data.len() as u64 != s.size as u64 {
                self.errors.push(Diagnostic::in_file(
                    name.clone(),
                    format!(
                        "section `{}` has {} data words but size {}",
                        s.name,
                        s.data.len(),
                        s.size
                    ),
                ));
            }
        }
        for (si, s) in coff.symbols.iter().enumerate() {
            if is_global_def(s) {
                if let Some(&(po, _)) = self.defs.get(&s.name) {
                    let prev = &self.objs.get(po).map_or(name.as_str(), |o| o.name.as_str());
                    self.errors.push(Diagnostic::in_file(
                        name.clone(),
                        format!(
                            "symbol `{}` is defined more than once: in {} and in {}",
                            s.name, prev, name
                        ),
                    ));
                    continue;
                }
                self.defs.insert(s.name.clone(), (oi, si));
                self.def_order.push(s.name.clone());
                self.undef.remove(&s.name);
                self.commons.remove(&s.name);
            }
        }
        for s in &coff.symbols {
            if is_global_ref(s) && !self.defs.contains_key(&s.name) {
                if s.value > 0 {
                    let c = self.commons.entry(s.name.clone()).or_insert(0);
                    *c = (*c).max(s.value);
                    self.undef.remove(&s.name);
                } else if !self.commons.contains_key(&s.name)
                    && !self.provided.contains(&s.name.as_str())
                {
                    self.undef.insert(s.name.clone());
                }
            }
        }
        self.objs.push(Obj {
            name,
            match_names,
            coff,
        });
    }

    /// Search one library (see the module doc); returns how many members it loaded.
    fn search(&mut self, lib_name: &str, lib: &Archive, loaded: &mut BTreeSet<usize>) -> usize {
        let mut n = 0;
        loop {
            let pick = lib
                .index
                .iter()
                .find(|(s, m)| self.undef.contains(s) && !loaded.contains(m))
                .map(|(_, m)| *m);
            let Some(m) = pick else { return n };
            loaded.insert(m);
            let Some(member) = lib.members.get(m) else {
                continue;
            };
            let full = format!("{lib_name}({})", member.name);
            match coff::parse(&member.data) {
                Ok(c) => {
                    self.add_object(full, vec![member.name.clone()], c);
                    n += 1;
                }
                Err(e) => self.errors.push(Diagnostic::in_file(
                    full,
                    format!("not a valid COFF object: {e}"),
                )),
            }
        }
    }
}

fn file_matches(obj: &Obj, pat: &str) -> bool {
    let base = |s: &str| {
        s.rsplit(['/', '\\'])
            .next()
            .unwrap_or(s)
            .to_ascii_lowercase()
    };
    let p = base(pat);
    obj.name.eq_ignore_ascii_case(pat) || obj.match_names.iter().any(|n| base(n) == p)
}

fn hex_range(start: u64, size: u64) -> String {
    format!("{start:#010x}..{:#010x}", start + size)
}

/// Link `inputs` (see the module doc). Returns every error found, or the result.
pub fn link(inputs: &[Input], opts: &LinkOptions) -> Result<LinkOutput, Vec<Diagnostic>> {
    let mut l = Linker {
        objs: Vec::new(),
        defs: HashMap::new(),
        def_order: Vec::new(),
        commons: BTreeMap::new(),
        undef: BTreeSet::new(),
        errors: Vec::new(),
        warnings: Vec::new(),
        provided: linker_symbol_names(opts),
    };
    if opts.relocatable {
        return Err(vec![Diagnostic::error(
            "-r (relocatable output) is not supported by this linker",
        )]);
    }
    // The entry symbol and -u symbols are references that libraries can resolve.
    if let Some(e) = &opts.entry {
        if cmdfile::parse_number(e).is_none() && !l.provided.contains(&e.as_str()) {
            l.undef.insert(e.clone());
        }
    }
    for u in &opts.undefine {
        l.undef.insert(u.clone());
    }

    // 1. Load objects; search libraries where they appear; -x: reread.
    let mut libs: Vec<(&str, &Archive, BTreeSet<usize>)> = Vec::new();
    for inp in inputs {
        match inp {
            Input::Object { name, coff } => {
                let base = name.rsplit(['/', '\\']).next().unwrap_or(name).to_string();
                l.add_object(name.clone(), vec![base], coff.clone());
            }
            Input::Library { name, archive } => {
                let mut loaded = BTreeSet::new();
                l.search(name, archive, &mut loaded);
                libs.push((name.as_str(), archive, loaded));
            }
        }
    }
    if opts.reread {
        loop {
            let mut n = 0;
            for (name, lib, loaded) in libs.iter_mut() {
                n += l.search(name, lib, loaded);
            }
            if n == 0 {
                break;
            }
        }
    }
    let Linker {
        objs,
        defs,
        def_order,
        commons,
        undef,
        mut errors,
        mut warnings,
        provided,
        ..
    } = l;

    // Undefined symbols: each with the places that refer to it.
    for name in &undef {
        if opts.entry.as_deref() == Some(name.as_str())
            && !objs
                .iter()
                .any(|o| o.coff.symbols.iter().any(|s| &s.name == name))
        {
            errors.push(Diagnostic::at_opt(
                opts.entry_loc.as_ref(),
                format!("entry point symbol `{name}` is not defined"),
            ));
            continue;
        }
        let mut places = Vec::new();
        for o in &objs {
            let idx = o.coff.symbol_file_indices();
            let mine: BTreeSet<i64> = o
                .coff
                .symbols
                .iter()
                .zip(&idx)
                .filter(|(s, _)| &s.name == name && is_global_ref(s))
                .map(|(_, &i)| i as i64)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let mut any = false;
            for s in &o.coff.sections {
                for r in &s.relocs {
                    if mine.contains(&(r.symndx as i64)) {
                        places.push(format!(
                            "{}({}+{:#x})",
                            o.name,
                            s.name,
                            r.vaddr.wrapping_sub(s.vaddr)
                        ));
                        any = true;
                    }
                }
            }
            if !any {
                places.push(o.name.clone());
            }
        }
        let what = if places.is_empty() {
            "named by -u".to_string()
        } else {
            format!("referenced in {}", places.join(", "))
        };
        let msg = format!("undefined symbol `{name}`, {what}");
        errors.push(
            match objs
                .iter()
                .find(|o| places.first().is_some_and(|p| p.starts_with(&o.name)))
            {
                Some(o) => Diagnostic::in_file(o.name.clone(), msg),
                None => Diagnostic::error(msg),
            },
        );
    }
    if objs.is_empty() {
        errors.push(Diagnostic::error("no input object files"));
    }

    // Memory ranges, validated.
    let mut ranges: Vec<Range> = opts.memory.iter().map(Range::from_cmd).collect();
    let have_memory = !ranges.is_empty();
    if !have_memory {
        ranges.push(Range::default_space());
    }
    for (i, a) in ranges.iter().enumerate() {
        for b in &ranges[..i] {
            if a.origin < b.end && b.origin < a.end && a.length() > 0 && b.length() > 0 {
                errors.push(Diagnostic::at_opt(
                    a.loc.as_ref(),
                    format!(
                        "memory range `{}` ({}) overlaps memory range `{}` ({})",
                        a.name,
                        hex_range(a.origin, a.length()),
                        b.name,
                        hex_range(b.origin, b.length())
                    ),
                ));
            }
        }
    }

    // 2. Output sections and their pieces.
    let mut claimed: Vec<Vec<bool>> = objs
        .iter()
        .map(|o| vec![false; o.coff.sections.len()])
        .collect();
    let mut osecs: Vec<OSec> = Vec::new();
    let new_osec = |name: &str, spec: Option<usize>| OSec {
        name: name.to_string(),
        spec,
        pieces: Vec::new(),
        size: 0,
        align: 1,
        flags: 0,
        has_data: false,
        load: 0,
        run: 0,
        memory: None,
        run_memory: None,
    };
    let input_piece = |oi: usize, si: usize| -> PieceB {
        let o = &objs[oi];
        let s = &o.coff.sections[si];
        PieceB {
            src: Src::Input(oi, si),
            file: o.name.clone(),
            section: s.name.clone(),
            offset: 0,
            size: s.size as u64,
            align: s.alignment() as u64,
            initialized: !s.data.is_empty() && !s.is_bss(),
        }
    };
    for (spi, sp) in opts.sections.iter().enumerate() {
        let mut os = new_osec(&sp.name, Some(spi));
        if sp.takes_same_named() {
            for (oi, o) in objs.iter().enumerate() {
                for (si, s) in o.coff.sections.iter().enumerate() {
                    if s.name == sp.name && !claimed[oi][si] {
                        claimed[oi][si] = true;
                        os.pieces.push(input_piece(oi, si));
                    }
                }
            }
        } else {
            for is in sp.inputs.iter().flatten() {
                let mut matched_file = false;
                for (oi, o) in objs.iter().enumerate() {
                    if let Some(f) = &is.file {
                        if !file_matches(o, f) {
                            continue;
                        }
                    }
                    matched_file = true;
                    for (si, s) in o.coff.sections.iter().enumerate() {
                        let want = is
                            .sections
                            .as_ref()
                            .is_none_or(|v| v.iter().any(|n| n == &s.name));
                        if want && !claimed[oi][si] {
                            claimed[oi][si] = true;
                            os.pieces.push(input_piece(oi, si));
                        }
                    }
                }
                if !matched_file {
                    if let Some(f) = &is.file {
                        warnings.push(
                            Diagnostic::at(
                                &is.loc,
                                format!("no input file `{f}` for output section `{}`", sp.name),
                            )
                            .warning(),
                        );
                    }
                }
            }
        }
        osecs.push(os);
    }
    for (oi, o) in objs.iter().enumerate() {
        for (si, s) in o.coff.sections.iter().enumerate() {
            if claimed[oi][si] {
                continue;
            }
            claimed[oi][si] = true;
            let p = input_piece(oi, si);
            match osecs.iter_mut().find(|x| x.name == s.name) {
                Some(x) => x.pieces.push(p),
                None => {
                    let mut x = new_osec(&s.name, None);
                    x.pieces.push(p);
                    osecs.push(x);
                }
            }
        }
    }
    let find_or_make = |osecs: &mut Vec<OSec>, name: &str| -> usize {
        if let Some(i) = osecs.iter().position(|x| x.name == name) {
            return i;
        }
        let spec = opts.sections.iter().position(|s| s.name == name);
        osecs.push(new_osec(name, spec));
        osecs.len() - 1
    };
    let zero = |name: &str, size: u64, initialized: bool| PieceB {
        src: Src::Zero { initialized },
        file: "*linker*".into(),
        section: name.into(),
        offset: 0,
        size,
        align: 1,
        initialized,
    };
    // Commons at the end of .bss.
    if !commons.is_empty() {
        let bi = find_or_make(&mut osecs, ".bss");
        for (n, sz) in &commons {
            osecs[bi].pieces.push(PieceB {
                src: Src::Common,
                file: "*COMMON*".into(),
                section: n.clone(),
                offset: 0,
                size: *sz as u64,
                align: 1,
                initialized: false,
            });
        }
    }
    // .cinit terminator.
    let mut cinit_sec = None;
    if opts.autoinit != AutoInit::None {
        if let Some(ci) = osecs
            .iter()
            .position(|x| x.name == ".cinit" && !x.pieces.is_empty())
        {
            osecs[ci].pieces.push(zero("terminator", 1, true));
            cinit_sec = Some(ci);
        }
    }
    // .stack / .sysmem minimum sizes.
    let reserve =
        |osecs: &mut Vec<OSec>, name: &str, want: Option<u32>, force: bool| -> Option<usize> {
            let exists = osecs
                .iter()
                .position(|x| x.name == name && !x.pieces.is_empty());
            if exists.is_none() && !force {
                return None;
            }
            let i = find_or_make(osecs, name);
            let have: u64 = osecs[i].pieces.iter().map(|p| p.size).sum();
            let want = want.unwrap_or(DEFAULT_STACK) as u64;
            if have < want {
                osecs[i].pieces.push(zero("reserved", want - have, false));
            }
            Some(i)
        };
    let stack_sec = reserve(
        &mut osecs,
        ".stack",
        opts.stack,
        opts.autoinit != AutoInit::None || opts.stack.is_some(),
    );
    let heap_sec = reserve(&mut osecs, ".sysmem", opts.heap, opts.heap.is_some());
    // Drop listed output sections that received nothing.
    osecs.retain(|x| !x.pieces.is_empty());

    // Sizes, alignment, flags.
    for os in &mut osecs {
        let spec = os.spec.map(|i| &opts.sections[i]);
        let mut off = 0u64;
        let mut align = spec.and_then(|s| s.align).unwrap_or(1) as u64;
        let mut text = false;
        for p in &mut os.pieces {
            off = layout::align_up(off, p.align);
            p.offset = off;
            off += p.size;
            align = align.max(p.align);
            if p.initialized {
                os.has_data = true;
            }
            if let Src::Input(oi, si) = p.src {
                text |= objs[oi].coff.sections[si].is_text();
            }
        }
        os.size = off;
        os.align = align;
        if off > u32::MAX as u64 {
            errors.push(Diagnostic::error(format!(
                "output section `{}` is {off:#x} words, more than 2^32",
                os.name
            )));
        } else if os.has_data && off > MAX_INITIALIZED_WORDS {
            // Its data would be built in memory; no C40 board has this much (the TIM-40 has
            // 96K words of SRAM), so this is a broken input, not a program.
            errors.push(Diagnostic::error(format!(
                "initialized output section `{}` is {off:#x} words (more than {MAX_INITIALIZED_WORDS:#x})",
                os.name
            )));
        }
        let mut flags = if text {
            styp::TEXT
        } else if os.has_data {
            styp::DATA
        } else {
            styp::BSS
        };
        match spec.map(|s| s.kind).unwrap_or_default() {
            SecType::Normal => {}
            SecType::Dsect => flags |= styp::DSECT,
            SecType::Copy => flags |= styp::COPY,
            SecType::Noload => flags |= styp::NOLOAD,
        }
        if spec.and_then(|s| s.block).is_some() {
            flags |= styp::BLOCK;
        }
        if os.name == ".cinit" && opts.autoinit == AutoInit::Ram {
            flags |= styp::COPY;
        }
        os.flags = flags;
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    // 3. Allocation (see layout).
    let mut space = Space::default();
    let range_by_name = |n: &str| ranges.iter().find(|r| r.name == n);
    let occupies = |f: u32| f & (styp::DSECT | styp::COPY) == 0;
    let mut placed = vec![false; osecs.len()];
    let mut run_placed = vec![false; osecs.len()];
    // (a) explicit addresses
    for (i, os) in osecs.iter_mut().enumerate() {
        let Some(sp) = os.spec.map(|i| &opts.sections[i]) else {
            continue;
        };
        for (is_run, a) in [(false, &sp.load), (true, &sp.run)] {
            let Some(Alloc::Address(addr)) = a else {
                continue;
            };
            let addr = *addr as u64;
            if !addr.is_multiple_of(os.align) {
                errors.push(Diagnostic::at(
                    &sp.loc,
                    format!("output section `{}` at {addr:#x} is not aligned to its alignment of {} words", os.name, os.align),
                ));
                continue;
            }
            if addr + os.size > 1 << 32 {
                errors.push(Diagnostic::at(
                    &sp.loc,
                    format!(
                        "output section `{}` at {addr:#x} goes past the address space",
                        os.name
                    ),
                ));
                continue;
            }
            if have_memory
                && os.size > 0
                && !ranges
                    .iter()
                    .any(|r| r.origin <= addr && addr + os.size <= r.end)
            {
                errors.push(Diagnostic::at(
                    &sp.loc,
                    format!(
                        "output section `{}` ({}) is not inside any configured MEMORY range",
                        os.name,
                        hex_range(addr, os.size)
                    ),
                ));
                continue;
            }
            if occupies(os.flags) {
                if let Some(u) = space.overlap(addr, os.size) {
                    errors.push(Diagnostic::at(
                        &sp.loc,
                        format!(
                            "output section `{}` ({}) overlaps output section `{}` ({})",
                            os.name,
                            hex_range(addr, os.size),
                            u.owner,
                            hex_range(u.start, u.end - u.start)
                        ),
                    ));
                    continue;
                }
                space.take(addr, os.size, &os.name);
            }
            let mem = ranges
                .iter()
                .find(|r| r.origin <= addr && addr < r.end)
                .map(|r| r.name.clone());
            if is_run {
                os.run = addr;
                os.run_memory = mem;
                run_placed[i] = true;
            } else {
                os.load = addr;
                os.memory = mem;
                placed[i] = true;
            }
        }
    }
    // (b) bound to a range, (c) the rest (into the lowest free space: ranges by address).
    let mut by_address: Vec<&Range> = ranges.iter().collect();
    by_address.sort_by_key(|r| r.origin);
    for pass in 0..2 {
        for (i, os) in osecs.iter_mut().enumerate() {
            let sp = os.spec.map(|i| &opts.sections[i]);
            let block = sp.and_then(|s| s.block).map(u64::from);
            for is_run in [false, true] {
                let done = if is_run { run_placed[i] } else { placed[i] };
                if done {
                    continue;
                }
                let target = sp.and_then(|s| {
                    if is_run {
                        s.run.as_ref()
                    } else {
                        s.load.as_ref()
                    }
                });
                let target = match (target, is_run) {
                    (Some(Alloc::Memory(m)), _) => Some(m.as_str()),
                    (Some(Alloc::Address(_)), _) => continue, // failed above
                    (None, true) => continue,                 // run = load
                    (None, false) => {
                        // load = run when only run was given.
                        match sp.and_then(|s| s.run.as_ref()) {
                            Some(Alloc::Memory(m)) => Some(m.as_str()),
                            Some(Alloc::Address(_)) => continue,
                            None => None,
                        }
                    }
                };
                if (pass == 0) != target.is_some() {
                    continue;
                }
                let loc = sp.map(|s| &s.loc);
                let found = match target {
                    Some(m) => {
                        let Some(r) = range_by_name(m) else {
                            errors.push(Diagnostic::at_opt(
                                loc,
                                format!("memory range `{m}` for output section `{}` is not defined in MEMORY", os.name),
                            ));
                            continue;
                        };
                        match space.find(r, os.size, os.align, block) {
                            Some(a) => Some((a, r.name.clone())),
                            None => {
                                let used = space.used_in(r);
                                errors.push(Diagnostic::at_opt(
                                    loc,
                                    format!(
                                        "output section `{}` ({:#x} words, aligned to {}) does not fit in memory range `{}` \
                                         (origin {:#010x}, length {:#x}, {:#x} words used, largest free gap {:#x})",
                                        os.name,
                                        os.size,
                                        os.align,
                                        r.name,
                                        r.origin,
                                        r.length(),
                                        used,
                                        layout::largest_gap(&space, r)
                                    ),
                                ));
                                continue;
                            }
                        }
                    }
                    None => by_address.iter().find_map(|r| {
                        space
                            .find(r, os.size, os.align, block)
                            .map(|a| (a, r.name.clone()))
                    }),
                };
                let Some((a, mem)) = found else {
                    errors.push(Diagnostic::at_opt(
                        loc,
                        format!(
                            "output section `{}` ({:#x} words) does not fit in any memory range",
                            os.name, os.size
                        ),
                    ));
                    continue;
                };
                if occupies(os.flags) {
                    space.take(a, os.size, &os.name);
                }
                if is_run {
                    os.run = a;
                    os.run_memory = Some(mem);
                    run_placed[i] = true;
                } else {
                    os.load = a;
                    os.memory = Some(mem);
                    placed[i] = true;
                }
            }
        }
    }
    for (i, os) in osecs.iter_mut().enumerate() {
        if !run_placed[i] {
            os.run = os.load;
            os.run_memory = os.memory.clone();
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    // 4. Final addresses of input sections and symbols.
    // piece_of[(obj, sec)] = (output index, run address of the piece)
    let mut piece_of: HashMap<(usize, usize), (usize, u64)> = HashMap::new();
    let mut common_addr: BTreeMap<String, (usize, u64)> = BTreeMap::new();
    for (i, os) in osecs.iter().enumerate() {
        for p in &os.pieces {
            match p.src {
                Src::Input(oi, si) => {
                    piece_of.insert((oi, si), (i, os.run + p.offset));
                }
                Src::Common => {
                    common_addr.insert(p.section.clone(), (i, os.run + p.offset));
                }
                Src::Zero { .. } => {}
            }
        }
    }
    // Final value and output section number of symbol `s` of object `oi`.
    let sym_final = |oi: usize, s: &Symbol| -> Option<(u32, i16)> {
        if s.section > 0 {
            let si = s.section as usize - 1;
            let in_sec = objs[oi].coff.sections.get(si)?;
            let &(i, base) = piece_of.get(&(oi, si))?;
            let v = base as i64 + (s.value as i64 - in_sec.vaddr as i64);
            Some((v as u32, i as i16 + 1))
        } else {
            Some((s.value, s.section))
        }
    };
    let osec_index = |n: &str| osecs.iter().position(|x| x.name == n);
    let mut globals: Vec<Global> = Vec::new();
    for name in &def_order {
        let Some(&(oi, si)) = defs.get(name) else {
            continue;
        };
        let s = &objs[oi].coff.symbols[si];
        match sym_final(oi, s) {
            Some((v, sec)) => globals.push(Global {
                name: name.clone(),
                value: v,
                section: sec,
                origin: objs[oi].name.clone(),
            }),
            None => errors.push(Diagnostic::in_file(
                objs[oi].name.clone(),
                format!(
                    "symbol `{name}` is in section number {}, which the file does not have",
                    s.section
                ),
            )),
        }
    }
    for (n, &(i, a)) in &common_addr {
        globals.push(Global {
            name: n.clone(),
            value: a as u32,
            section: i as i16 + 1,
            origin: "*COMMON*".into(),
        });
    }
    // Linker-defined symbols, unless an input defines the name.
    let mut linker_syms: Vec<Global> = Vec::new();
    {
        let mut def = |name: &str, value: u64, section: i16| {
            if !defs.contains_key(name) && !commons.contains_key(name) {
                linker_syms.push(Global {
                    name: name.into(),
                    value: value as u32,
                    section,
                    origin: "*linker*".into(),
                });
            }
        };
        for (start, endsym, sec) in [
            (".text", "etext", ".text"),
            (".data", "edata", ".data"),
            (".bss", "end", ".bss"),
        ] {
            match osec_index(sec) {
                Some(i) => {
                    def(start, osecs[i].run, i as i16 + 1);
                    def(endsym, osecs[i].run + osecs[i].size, i as i16 + 1);
                }
                None => {
                    def(start, 0, N_ABS);
                    def(endsym, 0, N_ABS);
                }
            }
        }
        if opts.autoinit != AutoInit::None {
            match (opts.autoinit, cinit_sec.and_then(|_| osec_index(".cinit"))) {
                (AutoInit::Rom, Some(i)) => def("cinit", osecs[i].run, i as i16 + 1),
                _ => def("cinit", 0xFFFF_FFFF, N_ABS),
            }
        }
        if stack_sec.is_some() {
            if let Some(i) = osec_index(".stack") {
                def("__STACK_SIZE", osecs[i].size, N_ABS);
            }
        }
        if heap_sec.is_some() {
            if let Some(i) = osec_index(".sysmem") {
                def("__SYSMEM_SIZE", osecs[i].size, N_ABS);
            }
        }
    }
    let lookup = |name: &str| -> Option<u32> {
        globals
            .iter()
            .chain(&linker_syms)
            .find(|g| g.name == name)
            .map(|g| g.value)
    };

    // Entry point.
    let (entry, entry_symbol) = match &opts.entry {
        Some(e) => match cmdfile::parse_number(e) {
            Some(v) => (v as u32, None),
            None => match lookup(e) {
                Some(v) => (v, Some(e.clone())),
                None => {
                    if !undef.contains(e) {
                        errors.push(Diagnostic::at_opt(
                            opts.entry_loc.as_ref(),
                            format!("entry point symbol `{e}` is not defined"),
                        ));
                    }
                    (0, None)
                }
            },
        },
        None => {
            let ci = if opts.autoinit != AutoInit::None {
                lookup("_c_int00")
            } else {
                None
            };
            match ci {
                Some(v) => (v, Some("_c_int00".to_string())),
                None => (osec_index(".text").map_or(0, |i| osecs[i].run as u32), None),
            }
        }
    };

    // 5. Section contents and relocation.
    let mut out_data: Vec<Vec<u32>> = Vec::with_capacity(osecs.len());
    for os in &osecs {
        if !os.has_data {
            out_data.push(Vec::new());
            continue;
        }
        let sp = os.spec.map(|i| &opts.sections[i]);
        let fill = sp
            .and_then(|s| s.fill)
            .or_else(|| {
                os.memory
                    .as_deref()
                    .and_then(range_by_name)
                    .and_then(|r| r.fill)
            })
            .or(opts.fill)
            .unwrap_or(0);
        let mut data = vec![fill; os.size as usize];
        for p in &os.pieces {
            match p.src {
                Src::Zero { initialized: true } => {
                    for w in data
                        .iter_mut()
                        .skip(p.offset as usize)
                        .take(p.size as usize)
                    {
                        *w = 0;
                    }
                }
                Src::Input(oi, si) => {
                    let o = &objs[oi];
                    let s = &o.coff.sections[si];
                    if s.data.is_empty() {
                        if !s.relocs.is_empty() {
                            errors.push(Diagnostic::in_file(
                                o.name.clone(),
                                format!("section `{}` has relocations but no raw data", s.name),
                            ));
                        }
                        continue;
                    }
                    let base = p.offset as usize;
                    let mut words = s.data.clone();
                    let sec_delta = (os.run + p.offset) as i64 - s.vaddr as i64;
                    relocate(
                        o,
                        oi,
                        si,
                        &mut words,
                        sec_delta,
                        &sym_final,
                        &lookup,
                        &mut errors,
                    );
                    for (k, w) in words.into_iter().enumerate() {
                        if let Some(d) = data.get_mut(base + k) {
                            *d = w;
                        }
                    }
                }
                _ => {}
            }
        }
        out_data.push(data);
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    // 6. The executable.
    let mut c = Coff::new_executable(entry);
    for (os, data) in osecs.iter().zip(out_data) {
        let mut s = Section::new(os.name.clone(), os.flags);
        s.paddr = os.load as u32;
        s.vaddr = os.run as u32;
        s.size = os.size as u32;
        s.data = data;
        c.sections.push(s);
    }
    // Symbol positions in the output of input symbols that line numbers or debug aux
    // entries refer to: (object, input file index) → position in `c.symbols`.
    let mut out_pos: HashMap<(usize, u32), usize> = HashMap::new();
    let mut placed_globals: std::collections::HashSet<String> = std::collections::HashSet::new();
    for (oi, o) in objs.iter().enumerate() {
        if !o
            .coff
            .symbols
            .iter()
            .any(|s| s.class == StorageClass::C_FILE)
        {
            let base = o.name.rsplit(['/', '\\']).next().unwrap_or(&o.name);
            c.symbols.push(Symbol::file_symbol(base));
        }
        let in_idx = o.coff.symbol_file_indices();
        for (k, s) in o.coff.symbols.iter().enumerate() {
            // A global function symbol with its `.bf` after it (symbolic debug): kept in
            // place, so that its debug entries follow it; not repeated with the globals.
            let debug_fn = s.class == StorageClass::C_EXT
                && o.coff.symbols.get(k + 1).is_some_and(|b| b.name == ".bf" && b.class == StorageClass::C_FCN)
                && defs.get(&s.name) == Some(&(oi, k));
            if s.class == StorageClass::C_EXT && !debug_fn {
                continue; // globals follow, once
            }
            if debug_fn {
                placed_globals.insert(s.name.clone());
            }
            out_pos.insert((oi, in_idx[k]), c.symbols.len());
            let mut t = s.clone();
            if s.section > 0 {
                match sym_final(oi, s) {
                    Some((v, sec)) => {
                        t.value = v;
                        t.section = sec;
                    }
                    None => continue, // symbol of a section the file does not have: dropped
                }
            }
            c.symbols.push(t);
        }
    }
    for g in globals.iter().chain(&linker_syms) {
        if g.name.starts_with('.') && g.origin == "*linker*" {
            continue; // `.text` etc. are the section symbols
        }
        if placed_globals.contains(&g.name) && g.origin != "*linker*" {
            continue; // written with its debug entries
        }
        let mut s = Symbol::new(g.name.clone(), g.value, g.section, StorageClass::C_EXT);
        if let Some(&(oi, si)) = defs.get(&g.name) {
            s.typ = objs[oi].coff.symbols[si].typ;
        }
        c.symbols.push(s);
    }
    debug_lines(&mut c, &objs, &osecs, &piece_of, &out_pos);
    c.finish_executable();

    let sections: Vec<OutSection> = osecs
        .iter()
        .map(|os| OutSection {
            name: os.name.clone(),
            load: os.load as u32,
            run: os.run as u32,
            size: os.size as u32,
            flags: os.flags,
            align: os.align as u32,
            memory: os.memory.clone(),
            run_memory: os.run_memory.clone(),
            pieces: os
                .pieces
                .iter()
                .map(|p| Piece {
                    file: p.file.clone(),
                    section: p.section.clone(),
                    addr: (os.run + p.offset) as u32,
                    size: p.size as u32,
                    initialized: p.initialized,
                })
                .collect(),
        })
        .collect();
    let memory: Vec<MemUse> = ranges
        .iter()
        .map(|r| MemUse {
            name: r.name.clone(),
            origin: r.origin as u32,
            length: r.length(),
            used: space.used_in(r),
            attrs: r.attrs.clone(),
            fill: r.fill,
        })
        .collect();
    let mut all_globals = globals;
    all_globals.extend(linker_syms);
    let mut out = LinkOutput {
        coff: c,
        map: String::new(),
        entry,
        entry_symbol,
        sections,
        globals: all_globals,
        memory,
        files: objs.iter().map(|o| o.name.clone()).collect(),
        warnings,
    };
    out.map = map::format(&out, opts);
    let _ = provided;
    Ok(out)
}

/// Final (value, output section number) of a symbol of an object.
type SymFinal<'a> = dyn Fn(usize, &Symbol) -> Option<(u32, i16)> + 'a;

/// Apply the relocations of section `si` of object `o` to `words` (its data).
#[allow(clippy::too_many_arguments)]
fn relocate(
    o: &Obj,
    oi: usize,
    si: usize,
    words: &mut [u32],
    sec_delta: i64,
    sym_final: &SymFinal,
    lookup: &dyn Fn(&str) -> Option<u32>,
    errors: &mut Vec<Diagnostic>,
) {
    let s = &o.coff.sections[si];
    for r in &s.relocs {
        let off = r.vaddr.wrapping_sub(s.vaddr) as usize;
        let place = format!("{}({}+{:#x})", o.name, s.name, off);
        let Some(word) = words.get(off).copied() else {
            errors.push(Diagnostic::in_file(
                o.name.clone(),
                format!(
                    "relocation at {place} is outside the section ({} words)",
                    words.len()
                ),
            ));
            continue;
        };
        let (amount, target) = if r.symndx == -1 {
            (sec_delta, s.name.clone())
        } else {
            let Some(sym) = o.coff.symbol_at_index(r.symndx as i64) else {
                errors.push(Diagnostic::in_file(
                    o.name.clone(),
                    format!(
                        "relocation at {place} names symbol index {}, which is not a symbol",
                        r.symndx
                    ),
                ));
                continue;
            };
            if sym.section > 0 {
                match sym_final(oi, sym) {
                    Some((v, _)) => (v as i64 - sym.value as i64, sym.name.clone()),
                    None => {
                        errors.push(Diagnostic::in_file(
                            o.name.clone(),
                            format!("relocation at {place} names `{}` in a section the file does not have", sym.name),
                        ));
                        continue;
                    }
                }
            } else if sym.section == N_ABS {
                (0, sym.name.clone())
            } else if sym.section == N_DEBUG {
                errors.push(Diagnostic::in_file(
                    o.name.clone(),
                    format!("relocation at {place} names debug symbol `{}`", sym.name),
                ));
                continue;
            } else {
                match lookup(&sym.name) {
                    Some(v) => (v as i64, sym.name.clone()),
                    None => continue, // reported as undefined
                }
            }
        };
        let amount = if reloc::is_pc_relative(r.kind) {
            amount - sec_delta
        } else {
            amount
        };
        match reloc::patch(r.kind, word, amount) {
            Ok(w) => words[off] = w,
            Err(reloc::Problem::Overflow {
                value,
                bits,
                signed,
            }) => {
                let msg = if reloc::is_pc_relative(r.kind) {
                    format!(
                        "{} at {place}: PC-relative displacement to `{target}` is {value} words, outside the signed {bits}-bit range",
                        r.kind
                    )
                } else {
                    format!(
                        "{} at {place}: value {value:#x} for `{target}` does not fit in {bits} bits ({})",
                        r.kind,
                        if signed { "signed" } else { "signed or unsigned" }
                    )
                };
                errors.push(Diagnostic::in_file(o.name.clone(), msg));
            }
            Err(reloc::Problem::Unsupported) => errors.push(Diagnostic::in_file(
                o.name.clone(),
                format!(
                    "relocation type {} at {place} is not supported for the C4x",
                    r.kind
                ),
            )),
        }
    }
}
