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
//!
//! The steps of [`link`], each in its module: `resolve` (loading, libraries, undefined
//! symbols), `sections` (output sections and their pieces), `allocate` (addresses), `symbols`
//! (final symbol values, entry point), `contents` (data and relocation), `output` (the
//! executable's symbols, the map's view).

mod allocate;
pub mod archive;
pub mod cmdfile;
mod contents;
mod debug;
pub mod diag;
pub mod driver;
pub mod layout;
pub mod map;
mod output;
pub mod reloc;
mod resolve;
mod sections;
mod symbols;

pub use archive::Archive;
pub use cmdfile::{Alloc, MemRange, SecType, SectionSpec};
pub use diag::{Diagnostic, Loc, Severity};

use c40_loader::coff::{Coff, Section, Symbol};
use debug::debug_lines;
use resolve::{Linker, Obj};
use sections::{OSec, Src};
use symbols::PieceOf;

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
    /// Where the inputs were named, for a link that has none: the first command file read
    /// (as messages name it), or `<command line>`; `None` from the library API.
    pub inputs_named_in: Option<String>,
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

/// Link `inputs` (see the module doc). Returns every error found, or the result. Its body
/// is the sequence of steps (resolve, sections, allocate, symbols, contents, output), each
/// its own module; what is left here is passing their results along.
pub fn link(inputs: &[Input], opts: &LinkOptions) -> Result<LinkOutput, Vec<Diagnostic>> {
    if opts.relocatable {
        return Err(vec![Diagnostic::error(
            "-r (relocatable output) is not supported by this linker",
        )]);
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
    } = load(inputs, opts);

    let (ranges, have_memory) = allocate::memory_ranges(opts, &mut errors);

    // 2. Output sections and their pieces.
    let (mut osecs, cinit_sec, stack_sec, heap_sec) =
        sections::build(&objs, &commons, opts, &mut warnings, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }

    // 3. Allocation (see layout).
    let space = allocate::allocate(&mut osecs, &ranges, have_memory, opts, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }

    // 4. Final addresses of input sections and symbols.
    let (piece_of, common_addr) = symbols::piece_addresses(&osecs);
    let sym_final = |oi: usize, s: &Symbol| final_value(&objs, &piece_of, oi, s);
    let globals = symbols::globals(&objs, &defs, def_order, common_addr, &sym_final, &mut errors);
    let linker_syms = symbols::linker_symbols(
        &osecs, &defs, &commons, opts, cinit_sec, stack_sec, heap_sec,
    );
    let lookup = |name: &str| value_of(&globals, &linker_syms, name);

    let (entry, entry_symbol) = symbols::entry_point(&osecs, &undef, opts, &lookup, &mut errors);

    // 5. Section contents and relocation.
    let out_data =
        contents::contents(&osecs, &objs, &ranges, opts, &sym_final, &lookup, &mut errors);
    if !errors.is_empty() {
        return Err(errors);
    }

    // 6. The executable.
    let mut c = new_executable(entry, &osecs, out_data);
    let out_pos = output::symbols(&mut c, &objs, &defs, &globals, &linker_syms, &sym_final);
    debug_lines(&mut c, &objs, &osecs, &piece_of, &out_pos);
    c.finish_executable();

    let sections = output::out_sections(&osecs);
    let memory = output::memory_use(&ranges, &space);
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

/// Step 1: the inputs loaded and the libraries searched (`resolve`), then what is still
/// undefined and a link without objects reported.
fn load(inputs: &[Input], opts: &LinkOptions) -> Linker {
    let mut l = resolve::load(inputs, opts);
    resolve::report_undefined(&l.objs, &l.undef, opts, &mut l.errors);
    if l.objs.is_empty() {
        l.errors.push(match &opts.inputs_named_in {
            Some(f) => Diagnostic::in_file(f.clone(), "no input object files named here"),
            None => Diagnostic::error("no input object files"),
        });
    }
    l
}

/// Final value and output section number of symbol `s` of object `oi`, its section's
/// piece placed at `piece_of`.
fn final_value(objs: &[Obj], piece_of: &PieceOf, oi: usize, s: &Symbol) -> Option<(u32, i16)> {
    if s.section > 0 {
        let si = s.section as usize - 1;
        let in_sec = objs[oi].coff.sections.get(si)?;
        let &(i, base) = piece_of.get(&(oi, si))?;
        let v = base as i64 + (s.value as i64 - in_sec.vaddr as i64);
        Some((v as u32, i as i16 + 1))
    } else {
        Some((s.value, s.section))
    }
}

/// The value of global `name`: the inputs' globals first, then the linker-defined symbols.
fn value_of(globals: &[Global], linker_syms: &[Global], name: &str) -> Option<u32> {
    globals
        .iter()
        .chain(linker_syms)
        .find(|g| g.name == name)
        .map(|g| g.value)
}

/// The executable's section headers and raw data, one per output section in order.
fn new_executable(entry: u32, osecs: &[OSec], out_data: Vec<Vec<u32>>) -> Coff {
    let mut c = Coff::new_executable(entry);
    for (os, data) in osecs.iter().zip(out_data) {
        let mut s = Section::new(os.name.clone(), os.flags);
        s.paddr = os.load as u32;
        s.vaddr = os.run as u32;
        s.size = os.size as u32;
        s.data = data;
        c.sections.push(s);
    }
    c
}
