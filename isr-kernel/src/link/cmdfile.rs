//! Lexer and parser of TI linker command files (lnk30, the TMS320C3x/C4x linker).
//!
//! Grammar: reference `c4x-toolchain-and-board.md` §2.6 (inferred from the seed's three .cmd
//! files and LSI's examples, with TI's linker chapter as the description of the same syntax):
//!
//! ```text
//! cmdfile   := { option | filename | MEMORY | SECTIONS }
//! option    := -x | -c | -cr | -r | -a | -ar | -q | -w | -s | -h | -n
//!            | -o FILE | -m FILE | -i DIR | -l LIB | -e SYM | -u SYM | -f N | -stack N | -heap N
//!              (the argument may also be attached: -lrts40.lib)
//! MEMORY    := "MEMORY" [PAGE n ":"] "{" { [PAGE n ":"] range } "}"
//! range     := NAME [ "(" RWIX ")" ] ":" key "=" expr { [","] key "=" expr }
//! key       := origin | org | o | length | len | l | fill | f
//! SECTIONS  := "SECTIONS" "{" { spec } "}"
//! spec      := NAME { prop } ":" { prop | "{" { input } "}" | "=" expr }
//! prop      := "> MEM" | "> ADDR" | load (=|>) (MEM|ADDR) | run (=|>) (MEM|ADDR)
//!            | align [=] N | block [=] N | fill = N | type = (COPY|DSECT|NOLOAD)
//!            | PAGE = N | ADDR (a bare number after the colon = load address) | ","
//! input     := (FILE | "*") [ "(" SECT { [","] SECT } ")" ]
//! ```
//!
//! Comments are C comments and do **not** nest: the seed's line
//! `/* ERAM1: origin = 00308000h length = 8000h /* External 1, 32k */` is one comment that ends
//! at the first `*/` (reference §2.6). Numbers take the assembler's forms: `002FF800h` (hex
//! suffix), `0x2FF800`, `17q`/`17o` (octal), `101b` (binary), plain decimal. Operands are
//! constant expressions with `+ - * / % << >> & | ^ ~` and parentheses.
//!
//! Outside MEMORY/SECTIONS a file name or option argument is a whitespace-delimited word
//! (so DOS paths such as `c:\dsptools` survive); a word may also be "quoted".
//! The parser never panics; the first error stops it and comes back as a [`Diagnostic`].
//!
//! The parser is split by job: `lex` (characters, comments, tokens), `expr` (constant
//! expressions), `memory` (MEMORY), `sections` (SECTIONS); the top level (options and file
//! names) is here.

mod expr;
mod lex;
mod memory;
mod sections;

use super::diag::{Diagnostic, Loc};
use lex::{is_ident_char, Tok};

/// Everything a command file says, in order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CmdFile {
    pub items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Item {
    Opt(Opt, Loc),
    /// An input file name as written (object, library or another command file).
    Input(String, Loc),
    Memory(Vec<MemRange>),
    Sections(Vec<SectionSpec>),
}

/// A linker option.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Opt {
    /// `-x`: reread libraries until no new symbol resolves.
    Reread,
    /// `-c`: ROM autoinitialization (`.cinit` loaded, copied by `c_int00`).
    RomInit,
    /// `-cr`: RAM autoinitialization (the loader processes `.cinit`).
    RamInit,
    /// `-r`: relocatable output (not supported by the link step; reported there).
    Relocatable,
    Output(String),
    Map(String),
    /// `-i DIR`: library search directory.
    SearchDir(String),
    /// `-l LIB`: library to search.
    Library(String),
    /// `-e SYM` (or a number): entry point.
    Entry(String),
    /// `-u SYM`: make SYM undefined (pulls it from libraries).
    Undefine(String),
    /// `-f N`: fill value for holes.
    Fill(u32),
    /// `-stack N` (words).
    Stack(u32),
    /// `-heap N` (words).
    Heap(u32),
    /// Options accepted and ignored (`-a -ar -q -w -s -h -n`), kept by name.
    Ignored(String),
}

/// One MEMORY range.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MemRange {
    pub name: String,
    pub page: u16,
    /// The `(RWIX)` letters as written, if any.
    pub attrs: Option<String>,
    pub origin: u32,
    /// Length in words (up to 2^32).
    pub length: u64,
    pub fill: Option<u32>,
    pub loc: Loc,
}

/// Where a section goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Alloc {
    /// Into the named MEMORY range.
    Memory(String),
    /// At this word address.
    Address(u32),
}

/// Section type from `type = …`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SecType {
    #[default]
    Normal,
    /// Relocated, not allocated, not loaded.
    Dsect,
    /// Relocated and kept in the file, not allocated.
    Copy,
    /// Allocated, not loaded.
    Noload,
}

/// One entry of SECTIONS.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SectionSpec {
    pub name: String,
    pub load: Option<Alloc>,
    pub run: Option<Alloc>,
    pub align: Option<u32>,
    pub block: Option<u32>,
    pub fill: Option<u32>,
    pub kind: SecType,
    pub page: Option<u16>,
    /// `None`: no braces; `Some(empty)`: `{ }`. Both mean "the input sections of the same
    /// name" (TI: an output section without an input list takes the same-named input sections).
    pub inputs: Option<Vec<InputSpec>>,
    pub loc: Loc,
}

impl SectionSpec {
    pub fn new(name: &str, loc: Loc) -> Self {
        SectionSpec {
            name: name.to_string(),
            load: None,
            run: None,
            align: None,
            block: None,
            fill: None,
            kind: SecType::Normal,
            page: None,
            inputs: None,
            loc,
        }
    }
    /// Whether the input list names the same-named sections only (no list or `{ }`).
    pub fn takes_same_named(&self) -> bool {
        self.inputs.as_ref().is_none_or(|v| v.is_empty())
    }
}

/// One entry of an input list: `file(.text .data)`, `*(.text)`, or `file` (all its sections).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputSpec {
    /// `None` for `*`.
    pub file: Option<String>,
    /// `None`: every section of the file.
    pub sections: Option<Vec<String>>,
    pub loc: Loc,
}

/// A file a command file names, in the order named: an input file, or a `-l` library.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Named {
    pub name: String,
    /// `-l NAME` (searched in the library directories) rather than a plain input file.
    pub library: bool,
    pub loc: Loc,
}

/// What a command file says, folded into [`super::LinkOptions`] the way the driver folds it
/// (last `-o`/`-m`/`-e`/`-stack`/`-heap` wins, MEMORY and SECTIONS add up), with the files it
/// names left for the caller to supply — e.g. the build command, which has its objects and
/// libraries in memory and only wants the MEMORY/SECTIONS of a `.cmd`.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub options: super::LinkOptions,
    pub files: Vec<Named>,
    pub search_dirs: Vec<String>,
    pub output: Option<String>,
    pub map: Option<String>,
}

impl CmdFile {
    pub fn summary(&self) -> Summary {
        use super::AutoInit;
        let mut s = Summary::default();
        for it in &self.items {
            match it {
                Item::Input(n, l) => s.files.push(Named {
                    name: n.clone(),
                    library: false,
                    loc: l.clone(),
                }),
                Item::Memory(m) => s.options.memory.extend(m.iter().cloned()),
                Item::Sections(x) => s.options.sections.extend(x.iter().cloned()),
                Item::Opt(o, l) => match o {
                    Opt::Reread => s.options.reread = true,
                    Opt::RomInit => s.options.autoinit = AutoInit::Rom,
                    Opt::RamInit => s.options.autoinit = AutoInit::Ram,
                    Opt::Relocatable => s.options.relocatable = true,
                    Opt::Output(n) => s.output = Some(n.clone()),
                    Opt::Map(n) => s.map = Some(n.clone()),
                    Opt::SearchDir(d) => s.search_dirs.push(d.clone()),
                    Opt::Library(n) => s.files.push(Named {
                        name: n.clone(),
                        library: true,
                        loc: l.clone(),
                    }),
                    Opt::Entry(e) => {
                        s.options.entry = Some(e.clone());
                        s.options.entry_loc = Some(l.clone());
                    }
                    Opt::Undefine(u) => s.options.undefine.push(u.clone()),
                    Opt::Fill(f) => s.options.fill = Some(*f),
                    Opt::Stack(n) => s.options.stack = Some(*n),
                    Opt::Heap(n) => s.options.heap = Some(*n),
                    Opt::Ignored(_) => {}
                },
            }
        }
        if let Some(o) = &s.output {
            s.options.output_name = o.rsplit(['/', '\\']).next().unwrap_or(o).to_string();
        }
        s
    }
}

/// Parse command-file text. `file` names it in diagnostics.
pub fn parse(text: &str, file: &str) -> Result<CmdFile, Diagnostic> {
    let mut p = Parser {
        chars: text.chars().collect(),
        pos: 0,
        line: 1,
        col: 1,
        file: file.to_string(),
        ahead: Vec::new(),
    };
    p.cmdfile()
}

struct Parser {
    chars: Vec<char>,
    pos: usize,
    line: u32,
    col: u32,
    file: String,
    /// Look-ahead tokens (only used inside MEMORY/SECTIONS blocks).
    ahead: Vec<(Tok, Loc)>,
}

impl Parser {
    // ---------------------------------------------------------------- top level (raw words)

    /// A whitespace-delimited word (stops before a comment), or a "quoted" word.
    fn raw_word(&mut self) -> Result<Option<(String, Loc)>, Diagnostic> {
        self.skip_ws()?;
        let loc = self.loc();
        match self.peek_char(0) {
            None => Ok(None),
            Some('"') => {
                self.bump();
                let mut s = String::new();
                loop {
                    match self.bump() {
                        None | Some('\n') => {
                            return self.err(&loc, "unterminated string (missing closing `\"`)")
                        }
                        Some('"') => break,
                        Some(c) => s.push(c),
                    }
                }
                Ok(Some((s, loc)))
            }
            Some(_) => {
                let mut s = String::new();
                while let Some(c) = self.peek_char(0) {
                    if c.is_whitespace() || (c == '/' && self.peek_char(1) == Some('*')) {
                        break;
                    }
                    s.push(c);
                    self.bump();
                }
                Ok(Some((s, loc)))
            }
        }
    }

    /// Whether the text at the cursor is the keyword `kw` as a whole word.
    fn at_keyword(&self, kw: &str) -> bool {
        let n = kw.chars().count();
        kw.chars()
            .enumerate()
            .all(|(i, c)| self.peek_char(i) == Some(c))
            && !self.peek_char(n).is_some_and(is_ident_char)
    }

    fn cmdfile(&mut self) -> Result<CmdFile, Diagnostic> {
        let mut out = CmdFile::default();
        loop {
            self.skip_ws()?;
            if self.peek_char(0).is_none() {
                return Ok(out);
            }
            if self.at_keyword("MEMORY") {
                let l = self.loc();
                for _ in 0.."MEMORY".len() {
                    self.bump();
                }
                out.items.push(Item::Memory(self.memory(&l)?));
                continue;
            }
            if self.at_keyword("SECTIONS") {
                for _ in 0.."SECTIONS".len() {
                    self.bump();
                }
                out.items.push(Item::Sections(self.sections()?));
                continue;
            }
            let Some((w, loc)) = self.raw_word()? else {
                return Ok(out);
            };
            if w.starts_with('-') && w.len() > 1 {
                let o = self.option(&w, &loc)?;
                out.items.push(Item::Opt(o, loc));
            } else if w == "{" || w == "}" {
                return self.err(&loc, format!("unexpected `{w}` outside MEMORY or SECTIONS"));
            } else {
                out.items.push(Item::Input(w, loc));
            }
        }
    }

    /// The argument of an option: attached (`-lrts40.lib`) or the next word.
    fn opt_arg(&mut self, attached: &str, name: &str, loc: &Loc) -> Result<String, Diagnostic> {
        if !attached.is_empty() {
            return Ok(attached.to_string());
        }
        match self.raw_word()? {
            Some((w, _)) if !(w.starts_with('-') && w.len() > 1) => Ok(w),
            _ => self.err(loc, format!("option `-{name}` needs an argument")),
        }
    }

    fn opt_num(&mut self, attached: &str, name: &str, loc: &Loc) -> Result<u32, Diagnostic> {
        let a = self.opt_arg(attached, name, loc)?;
        match parse_number(&a) {
            Some(v) if (i64::from(i32::MIN)..=i64::from(u32::MAX)).contains(&v) => Ok(v as u32),
            _ => self.err(loc, format!("option `-{name}` needs a number, not `{a}`")),
        }
    }

    fn option(&mut self, w: &str, loc: &Loc) -> Result<Opt, Diagnostic> {
        let body = &w[1..];
        Ok(match body {
            "x" => Opt::Reread,
            "c" => Opt::RomInit,
            "cr" => Opt::RamInit,
            "r" => Opt::Relocatable,
            "a" | "ar" | "q" | "w" | "s" | "h" | "n" => Opt::Ignored(w.to_string()),
            "stack" => Opt::Stack(self.opt_num("", "stack", loc)?),
            "heap" => Opt::Heap(self.opt_num("", "heap", loc)?),
            _ => {
                let (k, rest) = body.split_at(body.chars().next().map_or(0, char::len_utf8));
                match k {
                    "o" => Opt::Output(self.opt_arg(rest, "o", loc)?),
                    "m" => Opt::Map(self.opt_arg(rest, "m", loc)?),
                    "i" => Opt::SearchDir(self.opt_arg(rest, "i", loc)?),
                    "l" => Opt::Library(self.opt_arg(rest, "l", loc)?),
                    "e" => Opt::Entry(self.opt_arg(rest, "e", loc)?),
                    "u" => Opt::Undefine(self.opt_arg(rest, "u", loc)?),
                    "f" => Opt::Fill(self.opt_num(rest, "f", loc)?),
                    _ => return self.err(loc, format!("unknown linker option `{w}`")),
                }
            }
        })
    }
}

/// A number in the assembler's notations (module doc); `None` if malformed or over 64 bits.
pub fn parse_number(s: &str) -> Option<i64> {
    let s = s.trim();
    let (neg, s) = match s.strip_prefix('-') {
        Some(r) => (true, r),
        None => (false, s),
    };
    if !s.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    let (digits, radix) = if let Some(h) = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        (h, 16)
    } else if let Some(h) = s.strip_suffix(['h', 'H']) {
        (h, 16)
    } else if let Some(o) = s.strip_suffix(['q', 'Q', 'o', 'O']) {
        (o, 8)
    } else if let Some(b) = s
        .strip_suffix(['b', 'B'])
        .filter(|b| b.chars().all(|c| c == '0' || c == '1'))
    {
        (b, 2)
    } else {
        (s, 10)
    };
    if digits.is_empty() || digits.starts_with(['+', '-']) {
        return None;
    }
    let v = u64::from_str_radix(digits, radix).ok()?;
    let v = i64::try_from(v).ok()?;
    Some(if neg { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(parse_number("002FF800h"), Some(0x2FF800));
        assert_eq!(parse_number("0x80000000"), Some(0x8000_0000));
        assert_eq!(parse_number("512"), Some(512));
        assert_eq!(parse_number("17q"), Some(15));
        assert_eq!(parse_number("101b"), Some(5));
        assert_eq!(parse_number("0Bh"), Some(11));
        assert_eq!(parse_number("FFh"), None);
        assert_eq!(parse_number("12z"), None);
    }

    #[test]
    fn attached_option_and_dos_path() {
        let c = parse("-lrts40.lib -i c:\\dsptools -cr -stack 0x200", "t.cmd").unwrap();
        assert_eq!(
            c.items
                .iter()
                .filter_map(|i| if let Item::Opt(o, _) = i {
                    Some(o.clone())
                } else {
                    None
                })
                .collect::<Vec<_>>(),
            vec![
                Opt::Library("rts40.lib".into()),
                Opt::SearchDir("c:\\dsptools".into()),
                Opt::RamInit,
                Opt::Stack(0x200)
            ]
        );
    }

    #[test]
    fn sections_forms() {
        let c = parse(
            "SECTIONS { .text : > ERAM2 .a : 0x80000000 .b load = ERAM0, run = IRAM0 : {} \
             .c : { a.obj(.text, .data) *(.x) b.obj } = 0xFF .d: align(16) > M type=NOLOAD }",
            "t.cmd",
        )
        .unwrap();
        let Item::Sections(s) = &c.items[0] else {
            panic!()
        };
        assert_eq!(s.len(), 5);
        assert_eq!(s[0].load, Some(Alloc::Memory("ERAM2".into())));
        assert_eq!(s[1].load, Some(Alloc::Address(0x8000_0000)));
        assert_eq!(s[2].run, Some(Alloc::Memory("IRAM0".into())));
        assert_eq!(s[3].fill, Some(0xFF));
        assert_eq!(s[3].inputs.as_ref().unwrap().len(), 3);
        assert_eq!(s[4].align, Some(16));
        assert_eq!(s[4].kind, SecType::Noload);
    }
}
