//! TI-syntax assembler for the TMS320C40 (asm30 as GNU as' tic4x port accepts it; reference
//! `c4x-toolchain-and-board.md` §2, golden data in `tests/fixtures/golden/`).
//!
//! Source → relocatable TI COFF2 object ([`c40_loader::coff::Coff`]):
//!
//! - [`lexer`]: line fields (label in column 1, mnemonic, operands, comments, `||`).
//! - [`expr`]: literals, symbols, `$`, operators.
//! - [`fp`]: exact decimal → C4x float conversion (round to nearest, ties to even).
//! - [`operands`]: operand syntax and the per-[`Class`](c40_emulator::isa::Class) matching
//!   of text to [`Instr`](c40_emulator::isa::Instr); words come from
//!   [`c40_emulator::encode`], i.e. from the ISA table.
//! - [`directives`]: `.text`, `.sect`, `.word`, `.float`, `.set`, `.copy`, …
//! - [`section`]: sections, symbols and the COFF object.
//! - [`listing`]: the `-l` listing.
//!
//! Two passes: pass 1 reads every line (following `.copy`/`.include`), sizes every
//! statement (each instruction is one word) and defines labels; pass 2 evaluates the
//! operands with all symbols known, encodes, and records relocations. Errors are collected
//! (`file:line:col: error: message`), the assembler never panics on any input.
//!
//! Library API: [`assemble`] (includes read from the file system) and
//! [`assemble_with_loader`] (includes through a callback).

pub mod debug;
pub mod directives;
pub mod expr;
pub mod fp;
pub mod lexer;
pub mod listing;
pub mod operands;
pub mod section;

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use c40_loader::coff::Coff;

use expr::{Base, Env, Expr, ExprKind, PErr, Val};
use operands::Operand;
use section::{SectKind, Sections, SymDef, Symbols};

/// Options for one assembly.
#[derive(Clone, Debug, Default)]
pub struct AsmOptions {
    /// Directories searched for `.copy`/`.include` files after the including file's own
    /// directory (CLI `-I`), used by [`assemble`] and [`fs_loader`].
    pub include_dirs: Vec<PathBuf>,
    /// Produce a listing ([`Object::listing`]).
    pub listing: bool,
    /// Accept IDLE2 (C40 silicon revision ≥ 5; gas needs `-mrev=5`).
    pub idle2: bool,
}

/// The result of a successful assembly.
#[derive(Clone, Debug)]
pub struct Object {
    /// The relocatable COFF2 object (write it with `c40_loader::coff::to_bytes`).
    pub coff: Coff,
    /// The listing, when [`AsmOptions::listing`] was set.
    pub listing: Option<String>,
    /// Warnings (the object is still good).
    pub warnings: Vec<Diagnostic>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Error,
    Warning,
}

/// One message, located at `file:line:col` (1-based; col counts bytes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub file: String,
    pub line: u32,
    pub col: u32,
    pub severity: Severity,
    pub message: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{}:{}:{}: {}: {}", self.file, self.line, self.col, s, self.message)
    }
}

/// Resolves `.copy`/`.include`: `(requested name, including file's name)` →
/// `(name to report in diagnostics, text)` or an error message.
pub type Loader<'a> = dyn FnMut(&str, &str) -> Result<(String, String), String> + 'a;

/// A loader reading from the file system: the name as given if absolute, else relative to
/// the including file's directory, then each of `dirs`.
pub fn fs_loader(dirs: Vec<PathBuf>) -> impl FnMut(&str, &str) -> Result<(String, String), String> {
    move |name: &str, from: &str| {
        let p = Path::new(name);
        let mut tries: Vec<PathBuf> = Vec::new();
        if p.is_absolute() {
            tries.push(p.to_path_buf());
        } else {
            let base = Path::new(from).parent().map(Path::to_path_buf).unwrap_or_default();
            tries.push(base.join(p));
            for d in &dirs {
                tries.push(d.join(p));
            }
        }
        for t in &tries {
            match c40_loader::input::read_input(t) {
                Ok(bytes) => return Ok((t.display().to_string(), String::from_utf8_lossy(&bytes).into_owned())),
                // A file that is there but cannot be used is reported as such.
                Err(e) if t.exists() => return Err(format!("`{}`: {e}", t.display())),
                Err(_) => {}
            }
        }
        Err(format!(
            "cannot find `{name}` (looked in {})",
            tries.iter().map(|t| t.display().to_string()).collect::<Vec<_>>().join(", ")
        ))
    }
}

/// Assemble `source` (named `file_name` in diagnostics); `.copy`/`.include` files are read
/// from the file system ([`fs_loader`] with `opts.include_dirs`).
pub fn assemble(source: &str, file_name: &str, opts: &AsmOptions) -> Result<Object, Vec<Diagnostic>> {
    let mut l = fs_loader(opts.include_dirs.clone());
    assemble_with_loader(source, file_name, opts, &mut l)
}

/// Assemble `source`, resolving `.copy`/`.include` through `loader`. On failure every
/// error (and warning) found is returned, in source order.
pub fn assemble_with_loader(
    source: &str,
    file_name: &str,
    opts: &AsmOptions,
    loader: &mut Loader<'_>,
) -> Result<Object, Vec<Diagnostic>> {
    let mut a = Asm::new(opts, file_name);
    a.pass1_file(0, source, loader, 0);
    a.finish_pass1();
    a.pass2();
    let listing = if opts.listing { Some(listing::render(&a)) } else { None };
    let coff = if a.has_errors() { None } else { a.build_object() };
    let mut diags = std::mem::take(&mut a.diags);
    diags.sort_by_key(|d| d.seq);
    let diags: Vec<Diagnostic> = diags.into_iter().map(|d| d.d).collect();
    match coff {
        Some(coff) if !diags.iter().any(|d| d.severity == Severity::Error) => {
            Ok(Object { coff, listing, warnings: diags })
        }
        _ => Err(diags),
    }
}

// ---------------------------------------------------------------------------------------
// Assembler state

/// A source position: file index, line, column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Loc {
    pub file: usize,
    pub line: u32,
    pub col: u32,
}

impl Loc {
    fn at(self, col: u32) -> Loc {
        Loc { col, ..self }
    }
}

pub(crate) struct SeqDiag {
    /// Order: pass-1 diagnostics by position of reading, pass-2 by statement order; both
    /// keyed by the statement sequence number so that the output follows the source.
    seq: (u64, u32),
    d: Diagnostic,
}

/// Data items of a data directive.
#[derive(Clone, Debug)]
pub enum DataItem {
    Expr(Expr),
    /// Characters of a string (one per word).
    Str(Vec<u8>),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DataKind {
    /// `.word`/`.int`/`.long`: 32 bits, relocatable → RELLONG.
    Word,
    /// `.byte`/`.string` character data: 8 bits per word.
    Byte,
    /// `.hword`/`.half`/`.short`: 16 bits per word.
    Half,
    /// `.float`/`.single`/`.double`: C4x single.
    Float,
    /// `.ieee`: IEEE-754 single.
    Ieee,
    /// `.ldouble`/`.lfloat`: 2 words, 40-bit extended.
    Ldouble,
}

impl DataKind {
    fn words_per_item(self) -> u32 {
        if self == DataKind::Ldouble {
            2
        } else {
            1
        }
    }
}

/// What a statement puts into its section.
#[derive(Clone, Debug)]
pub enum SKind {
    /// One instruction word; `par` is the second half of a parallel pair.
    Insn { m: String, mcol: u32, ops: Vec<Operand>, par: Option<(String, u32, Vec<Operand>, Loc)> },
    /// Data words.
    Data { kind: DataKind, items: Vec<(DataItem, u32)> },
    /// `.field value, width` at bit `bit` of the word at `addr`.
    Field { expr: Expr, width: u32, bit: u32 },
    /// Fill words (alignment padding in code: NOP).
    Fill { count: u32, word: u32 },
    /// An instruction that already failed in pass 1: its word stays reserved (0) so that
    /// the addresses after it, and so the other diagnostics, do not shift.
    Failed,
}

/// A statement that emits words, with its address.
#[derive(Clone, Debug)]
pub struct Stmt {
    pub loc: Loc,
    pub sect: usize,
    pub addr: u32,
    pub size: u32,
    pub kind: SKind,
    /// Index of the listing line.
    pub list: usize,
}

/// One source line for the listing.
#[derive(Clone, Debug)]
pub struct ListLine {
    pub file: usize,
    pub line: u32,
    pub text: String,
    /// Include depth (0 = the main file).
    pub depth: usize,
    /// Section and address at the start of the line (for lines that emit or define).
    pub addr: Option<(usize, u32)>,
    /// Words emitted by this line (filled in pass 2).
    pub words: Vec<u32>,
}

/// Conditional-assembly frame (`.if`/`.elseif`/`.else`/`.endif`).
#[derive(Clone, Copy, Debug)]
struct CondFrame {
    /// Lines are being assembled now.
    active: bool,
    /// Some branch of this `.if` was already taken.
    taken: bool,
    /// The enclosing frame was active.
    parent: bool,
    loc: Loc,
}

pub struct Asm<'o> {
    pub opts: &'o AsmOptions,
    pub files: Vec<String>,
    pub(crate) diags: Vec<SeqDiag>,
    pub sections: Sections,
    pub cur: usize,
    pub syms: Symbols,
    pub stmts: Vec<Stmt>,
    pub list: Vec<ListLine>,
    /// Section words (pass 2).
    pub images: Vec<Vec<u32>>,
    /// Relocations (pass 2): section, word offset, type, base.
    pub relocs: Vec<(usize, u32, c40_loader::coff::RelocType, Base)>,
    /// TI local-label block (`$n`), bumped by `.newblock`, section changes and include
    /// entry/exit.
    block: u32,
    ended: bool,
    conds: Vec<CondFrame>,
    /// `.asg` substitutions.
    asg: HashMap<String, String>,
    /// Line sequence counter for diagnostics order.
    seq: u64,
    cur_loc: Loc,
    /// Symbolic-debug directives (`.sym`, `.func`, `.line`, …).
    pub(crate) debug: debug::DebugInfo,
    /// `.version 30/31/32/33` seen: C3x source (warned once).
    c3x: bool,
    /// Diagnostics already reported (deduplication without a quadratic search).
    diag_seen: std::collections::HashSet<(u32, u32, String, String)>,
    /// (file, line) → first listing line (pass-2 diagnostic order), built on first use.
    line_seq: HashMap<(usize, u32), u64>,
    /// Words of instructions and data items kept so far (not `.space` fills): bounded by
    /// [`MAX_SOURCE_WORDS`].
    source_words: u64,
}

/// The most instruction and data words one assembly keeps (each costs up to ~1 KB until
/// pass 2; 3 M instruction lines, a 48 MB file, took 3 GB): 256 Ki words, twice the lab
/// board's whole TIM-40 memory (128 Ki words, `c40_peripherals::tim40::REGIONS`).
pub const MAX_SOURCE_WORDS: u64 = 1 << 18;

impl<'o> Asm<'o> {
    fn new(opts: &'o AsmOptions, file_name: &str) -> Self {
        Asm {
            opts,
            files: vec![file_name.to_string()],
            diags: Vec::new(),
            sections: Sections::new(),
            cur: 0,
            syms: Symbols::new(),
            stmts: Vec::new(),
            list: Vec::new(),
            images: Vec::new(),
            relocs: Vec::new(),
            block: 0,
            ended: false,
            conds: Vec::new(),
            asg: HashMap::new(),
            seq: 0,
            cur_loc: Loc::default(),
            debug: debug::DebugInfo::default(),
            c3x: false,
            diag_seen: Default::default(),
            line_seq: HashMap::new(),
            source_words: 0,
        }
    }

    pub fn has_errors(&self) -> bool {
        self.diags.iter().any(|d| d.d.severity == Severity::Error)
    }

    fn diag(&mut self, loc: Loc, sev: Severity, msg: impl Into<String>, seq: (u64, u32)) {
        let file = self.files.get(loc.file).cloned().unwrap_or_default();
        let d = Diagnostic { file, line: loc.line, col: loc.col.max(1), severity: sev, message: msg.into() };
        // One diagnostic per position is enough (e.g. a bad line may fail twice).
        if !self.diag_seen.insert((d.line, d.col, d.message.clone(), d.file.clone())) {
            return;
        }
        self.diags.push(SeqDiag { seq, d });
    }

    /// Pass-1 error at `loc`.
    pub fn error(&mut self, loc: Loc, msg: impl Into<String>) {
        let s = (self.seq, loc.col);
        self.diag(loc, Severity::Error, msg, s);
    }

    pub fn warn(&mut self, loc: Loc, msg: impl Into<String>) {
        let s = (self.seq, loc.col);
        self.diag(loc, Severity::Warning, msg, s);
    }

    fn perr(&mut self, loc: Loc, e: PErr) {
        self.error(loc.at(e.col), e.msg);
    }

    // --- pass 1 -------------------------------------------------------------------------

    fn pass1_file(&mut self, file: usize, text: &str, loader: &mut Loader<'_>, depth: usize) {
        let text = self.strip_dos_eof(file, text);
        let nlines = text.split('\n').count();
        for (i, raw) in text.split('\n').enumerate() {
            if self.ended {
                break;
            }
            self.seq += 1;
            let line_no = i as u32 + 1;
            let raw = raw.strip_suffix('\r').unwrap_or(raw);
            let loc = Loc { file, line: line_no, col: 1 };
            self.cur_loc = loc;
            self.list.push(ListLine { file, line: line_no, text: raw.to_string(), depth, addr: None, words: vec![] });
            let li = self.list.len() - 1;
            // The last line of a file ending in '\n' is empty: keep it out of the listing.
            if i > 0 && raw.is_empty() && i == nlines - 1 {
                self.list.pop();
                continue;
            }
            self.line(raw, loc, li, loader, depth);
        }
    }

    /// A DOS end-of-file byte (^Z, 0x1A) ends the text, as it did for TI's DOS tools: at the
    /// end of the file (also right after `.end`) it is ignored; text after it is an error.
    fn strip_dos_eof<'t>(&mut self, file: usize, text: &'t str) -> &'t str {
        let Some(i) = text.find('\x1A') else { return text };
        let rest = &text[i..];
        if !rest.bytes().all(|b| b == 0x1A || b.is_ascii_whitespace()) {
            let line = text[..i].matches('\n').count() as u32 + 1;
            let col = (i - text[..i].rfind('\n').map_or(0, |n| n + 1)) as u32 + 1;
            self.error(Loc { file, line, col }, "DOS end-of-file mark (^Z, 0x1A) before the end of the file: the text after it would be lost");
        }
        &text[..i]
    }

    /// `.asg` substitution: every identifier of the line's code (outside strings and the
    /// comment) that is a substitution symbol is replaced, repeatedly (a symbol may stand
    /// for another), as TI's assembler substitutes wherever a symbol may appear. `None`:
    /// nothing to replace.
    fn substitute(&mut self, raw: &str, loc: Loc) -> Option<String> {
        if self.asg.is_empty() {
            return None;
        }
        let mut cur = raw.to_string();
        let mut changed = false;
        for _ in 0..32 {
            let end = lexer::code_end(&cur);
            let (code, comment) = cur.split_at(end);
            let mut out = String::with_capacity(cur.len());
            let mut hit = false;
            let mut quote = false;
            let mut it = code.char_indices().peekable();
            let mut first_token = true;
            while let Some((i, c)) = it.next() {
                if quote {
                    out.push(c);
                    if c == '"' {
                        quote = false;
                    }
                    continue;
                }
                if c == '"' {
                    quote = true;
                    out.push(c);
                    continue;
                }
                if lexer::is_ident_start(c) && (i == 0 || !code[..i].ends_with(|p: char| lexer::is_ident_char(p))) {
                    let mut j = i + c.len_utf8();
                    while let Some(&(k, d)) = it.peek() {
                        if lexer::is_ident_char(d) {
                            j = k + d.len_utf8();
                            it.next();
                        } else {
                            break;
                        }
                    }
                    let word = &code[i..j];
                    // A column-1 label is a definition, not a use.
                    let is_label = first_token && i == 0;
                    first_token = false;
                    match self.asg.get(word) {
                        Some(t) if !is_label => {
                            out.push_str(t);
                            hit = true;
                        }
                        _ => out.push_str(word),
                    }
                    continue;
                }
                if !c.is_whitespace() {
                    first_token = false;
                }
                out.push(c);
            }
            if !hit {
                return changed.then_some(cur);
            }
            out.push_str(comment);
            if out.len() > 1 << 16 {
                self.error(loc, ".asg substitution makes this line longer than 65536 characters");
                return Some(String::new());
            }
            cur = out;
            changed = true;
        }
        self.error(loc, ".asg substitution does not end (a substitution symbol stands for itself?)");
        Some(String::new())
    }

    fn line(&mut self, raw: &str, loc: Loc, li: usize, loader: &mut Loader<'_>, depth: usize) {
        // `.asg` lines define substitution symbols: their operands are not substituted.
        if !self.asg.is_empty() {
            let is_asg = matches!(lexer::split_line(raw), Ok(Some(f)) if f.op.is_some_and(|(o, _)| o.eq_ignore_ascii_case(".asg")));
            if !is_asg {
                if let Some(t) = self.substitute(raw, loc) {
                    return self.line_fields(&t, loc, li, loader, depth);
                }
            }
        }
        self.line_fields(raw, loc, li, loader, depth)
    }

    fn line_fields(&mut self, raw: &str, loc: Loc, li: usize, loader: &mut Loader<'_>, depth: usize) {
        let f = match lexer::split_line(raw) {
            Ok(None) => return,
            Ok(Some(f)) => f,
            Err(e) => {
                self.error(loc.at(e.col), e.msg);
                return;
            }
        };
        // Conditional assembly: only the conditional directives are looked at in skipped
        // regions.
        let op_lower = f.op.map(|(o, _)| o.to_ascii_lowercase());
        if let Some(o) = op_lower.as_deref() {
            if matches!(o, ".if" | ".elseif" | ".else" | ".endif") {
                self.cond_directive(o, f.operands, loc.at(f.op.map(|x| x.1).unwrap_or(1)));
                return;
            }
        }
        if self.conds.last().is_some_and(|c| !c.active) {
            return;
        }
        if f.par_continuation {
            if let Some((l, c)) = f.label {
                let _ = l;
                self.error(loc.at(c), "a `||` line cannot have a label");
            }
            self.par_continuation(&f, loc);
            return;
        }
        let op = f.op;
        let is_dir = op.is_some_and(|(o, _)| o.starts_with('.'));
        // Label handling depends on the directive (.set/.usect/.sect take it themselves).
        let label_kind = match op_lower.as_deref() {
            Some(".set" | ".equ" | ".usect" | ".sect" | ".text" | ".data") => None,
            _ => f.label,
        };
        if let Some((name, col)) = label_kind {
            if op.is_none() && (operands::is_mnemonic(name) || name.starts_with('.')) {
                // `nop` in column 1 is a label (TI, gas): almost always a missing indent.
                self.warn(
                    loc.at(col),
                    format!("`{name}` in column 1 is taken as a label; indent it to use it as an instruction or directive"),
                );
            }
            self.define_label(name, loc.at(col));
            self.list[li].addr = Some((self.cur, self.sections.cur_addr(self.cur)));
        }
        let Some((m, mcol)) = op else { return };
        if is_dir {
            self.directive(&m.to_ascii_lowercase(), mcol, f.label, f.operands, loc, li, loader, depth);
            return;
        }
        // An instruction.
        if self.sections.get(self.cur).kind == SectKind::Bss {
            self.error(
                loc.at(mcol),
                format!("instructions cannot go into the uninitialized section {}", self.sections.get(self.cur).name),
            );
            return;
        }
        if !operands::is_mnemonic(m) {
            if let Some(msg) = c3x_only_instruction(m) {
                self.error(loc.at(mcol), msg);
                self.push_stmt(loc, 1, SKind::Failed, li);
                return;
            }
            let hint = if m.starts_with('$') || m.chars().next().is_some_and(|c| c.is_ascii_digit()) {
                ""
            } else {
                " (a label must start in column 1)"
            };
            self.error(loc.at(mcol), format!("unknown instruction `{m}`{}", if f.label.is_none() { hint } else { "" }));
            self.push_stmt(loc, 1, SKind::Failed, li);
            return;
        }
        let ops = self.parse_operands(f.operands.0, f.operands.1, loc);
        let par = match f.second {
            Some((m2, c2, o2, oc2)) => {
                if !operands::is_mnemonic(m2) {
                    self.error(loc.at(c2), format!("unknown instruction `{m2}`"));
                    self.push_stmt(loc, 1, SKind::Failed, li);
                    return;
                }
                let ops2 = self.parse_operands(o2, oc2, loc);
                Some((m2.to_string(), c2, ops2, loc))
            }
            None => None,
        };
        let failed = ops.is_none() || matches!(&par, Some((_, _, None, _)));
        let (Some(ops), false) = (ops, failed) else {
            self.push_stmt(loc, 1, SKind::Failed, li);
            return;
        };
        let par = par.map(|(a, b, c, d)| (a, b, c.unwrap_or_default(), d));
        let addr = self.sections.cur_addr(self.cur);
        self.list[li].addr = Some((self.cur, addr));
        self.push_stmt(loc, 1, SKind::Insn { m: m.to_string(), mcol, ops, par }, li);
    }

    fn par_continuation(&mut self, f: &lexer::Fields, loc: Loc) {
        let Some((m, mcol)) = f.op else {
            self.error(loc, "expected an instruction after `||`");
            return;
        };
        if matches!(self.stmts.last(), Some(Stmt { kind: SKind::Failed, .. })) {
            return; // the first half was already reported
        }
        let prev_ok = matches!(self.stmts.last(), Some(Stmt { kind: SKind::Insn { par: None, .. }, .. }))
            && self.stmts.last().is_some_and(|s| s.list + 1 == self.list.len() - 1 || self.prev_is_blankish(s.list));
        if !prev_ok {
            self.error(loc.at(mcol), "`||` must follow a single instruction on the previous line");
            return;
        }
        if f.second.is_some() {
            self.error(loc.at(mcol), "a parallel instruction has at most two halves");
            return;
        }
        if !operands::is_mnemonic(m) {
            self.error(loc.at(mcol), format!("unknown instruction `{m}`"));
            return;
        }
        let Some(ops) = self.parse_operands(f.operands.0, f.operands.1, loc) else { return };
        let li = self.list.len() - 1;
        if let Some(Stmt { kind: SKind::Insn { par, .. }, list, .. }) = self.stmts.last_mut() {
            *par = Some((m.to_string(), mcol, ops, loc));
            let _ = list;
        }
        let _ = li;
    }

    /// Only comment/blank lines between the instruction and the `||` line.
    fn prev_is_blankish(&self, from: usize) -> bool {
        self.list[from + 1..self.list.len() - 1].iter().all(|l| matches!(lexer::split_line(&l.text), Ok(None)))
    }

    fn parse_operands(&mut self, text: &str, col: u32, loc: Loc) -> Option<Vec<Operand>> {
        let mut out = Vec::new();
        let mut ok = true;
        for (t, c) in lexer::split_operands(text, col) {
            if t.is_empty() {
                self.error(loc.at(c), "empty operand");
                ok = false;
                continue;
            }
            match operands::parse_operand(t, c) {
                Ok(mut o) => {
                    self.rename_locals_operand(&mut o);
                    out.push(o)
                }
                Err(e) => {
                    self.perr(loc, e);
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    /// `$n` → this block's unique name (TI local labels, reference §2.1).
    pub fn local_name(&self, name: &str) -> Option<String> {
        let d = name.strip_prefix('$')?;
        if !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()) {
            Some(format!("{name}@{}", self.block))
        } else {
            None
        }
    }

    pub fn rename_locals(&self, e: &mut Expr) {
        match &mut e.kind {
            ExprKind::Sym(s) => {
                if let Some(n) = self.local_name(s) {
                    *s = n;
                }
            }
            ExprKind::Unary(_, x) => self.rename_locals(x),
            ExprKind::Binary(_, a, b) => {
                self.rename_locals(a);
                self.rename_locals(b);
            }
            _ => {}
        }
    }

    fn rename_locals_operand(&self, o: &mut Operand) {
        use operands::OperandAst as A;
        match &mut o.ast {
            A::Ind { disp, .. } => {
                if let Some(d) = disp {
                    self.rename_locals(d);
                }
            }
            A::Direct(e) | A::Imm(e) | A::High(e) | A::Expr(e) => self.rename_locals(e),
        }
    }

    pub fn new_block(&mut self) {
        self.block += 1;
    }

    pub fn push_stmt(&mut self, loc: Loc, size: u32, kind: SKind, li: usize) {
        if !matches!(kind, SKind::Fill { .. }) {
            let before = self.source_words;
            self.source_words += u64::from(size.max(1));
            if self.source_words > MAX_SOURCE_WORDS {
                if before <= MAX_SOURCE_WORDS {
                    self.error(loc, format!("more than {MAX_SOURCE_WORDS} words of instructions and data in one file; the rest is not assembled"));
                }
                return;
            }
        }
        let addr = self.sections.cur_addr(self.cur);
        self.sections.close_field(self.cur);
        self.sections.get_mut(self.cur).size += size;
        if self.list[li].addr.is_none() {
            self.list[li].addr = Some((self.cur, addr));
        }
        self.stmts.push(Stmt { loc, sect: self.cur, addr, size, kind, list: li });
    }

    /// Define a column-1 label at the current location.
    fn define_label(&mut self, name: &str, loc: Loc) {
        let here = SymDef::Label { sect: self.cur, off: self.sections.cur_addr(self.cur) };
        self.define(name, here, loc);
        self.debug.label_defined(name);
    }

    /// Define `name` (a label or `.set`), reporting redefinitions and reserved names.
    pub fn define(&mut self, name: &str, def: SymDef, loc: Loc) {
        if !valid_symbol(name) {
            self.error(loc, format!("`{name}` is not a valid symbol name"));
            return;
        }
        if section::register(name).is_some() {
            self.error(loc, format!("`{name}` is a register name and cannot be defined as a symbol"));
            return;
        }
        let internal = self.local_name(name).unwrap_or_else(|| name.to_string());
        let file_name = self.files.clone();
        match self.syms.define(&internal, def, loc) {
            Ok(()) => {}
            Err(prev) => {
                let pf = file_name.get(prev.file).cloned().unwrap_or_default();
                self.error(loc, format!("symbol `{name}` is already defined (at {pf}:{})", prev.line));
            }
        }
    }

    fn cond_directive(&mut self, d: &str, operands: (&str, u32), loc: Loc) {
        let parent_active = self.conds.last().is_none_or(|c| c.active);
        match d {
            ".if" => {
                let v = if parent_active { self.eval_abs_text(operands, loc) } else { Some(0) };
                let t = v.unwrap_or(0) != 0;
                self.conds.push(CondFrame { active: parent_active && t, taken: t, parent: parent_active, loc });
            }
            ".elseif" => {
                let Some(top) = self.conds.last().copied() else {
                    self.error(loc, "`.elseif` without `.if`");
                    return;
                };
                let t = if top.parent && !top.taken { self.eval_abs_text(operands, loc).unwrap_or(0) != 0 } else { false };
                let f = self.conds.last_mut().unwrap();
                f.active = f.parent && !f.taken && t;
                f.taken |= t;
            }
            ".else" => {
                let Some(f) = self.conds.last_mut() else {
                    self.error(loc, "`.else` without `.if`");
                    return;
                };
                f.active = f.parent && !f.taken;
                f.taken = true;
            }
            _ => {
                if self.conds.pop().is_none() {
                    self.error(loc, "`.endif` without `.if`");
                }
            }
        }
    }

    /// Evaluate operand text as an absolute expression in pass 1 (symbols must be defined
    /// above).
    pub fn eval_abs_text(&mut self, operands: (&str, u32), loc: Loc) -> Option<i64> {
        let mut e = match expr::parse_all(operands.0, operands.1) {
            Ok(e) => e,
            Err(e) => {
                self.perr(loc, e);
                return None;
            }
        };
        self.rename_locals(&mut e);
        self.eval_abs(&e, loc)
    }

    pub fn eval_abs(&mut self, e: &Expr, loc: Loc) -> Option<i64> {
        match self.eval1(e) {
            Ok(Val::Abs(v)) => Some(v),
            Ok(v) => {
                self.error(loc.at(e.col), format!("expected an absolute value here, not {}", v.describe()));
                None
            }
            Err(err) => {
                self.perr(loc, err);
                None
            }
        }
    }

    /// Pass-1 evaluation.
    pub fn eval1(&mut self, e: &Expr) -> Result<Val, PErr> {
        let here = Val::Rel { base: Base::Sect(self.cur), off: self.sections.cur_addr(self.cur) as i64 };
        let mut env = EvalEnv { syms: &mut self.syms, here, pass2: false, depth: 0 };
        expr::eval(e, &mut env)
    }

    fn finish_pass1(&mut self) {
        if let Some(c) = self.conds.last().copied() {
            self.error(c.loc, "`.if` without `.endif`");
        }
        self.finish_debug();
        // `.set` values that referred forward: evaluate them now, in definition order, so
        // that an error (undefined symbol, cycle) is reported once, at the `.set`.
        for id in 0..self.syms.list.len() {
            let (e, here) = match &self.syms.list[id].def {
                SymDef::Pending(e, h) => (e.clone(), h.clone()),
                _ => continue,
            };
            let loc = self.syms.list[id].def_loc.unwrap_or_default();
            self.syms.list[id].def = SymDef::Evaluating;
            let r = {
                let mut env = EvalEnv { syms: &mut self.syms, here: here.clone(), pass2: true, depth: 0 };
                expr::eval(&e, &mut env)
            };
            match r {
                Ok(v) => self.syms.list[id].def = SymDef::Val(v),
                Err(err) => {
                    let name = self.syms.list[id].name.clone();
                    // Poison it so that uses do not repeat the error.
                    self.syms.list[id].def = SymDef::Val(Val::Abs(0));
                    let msg = if err.msg.contains("in terms of itself") {
                        format!("`{}` is defined in terms of itself", display_name(&name))
                    } else {
                        format!("in the value of `{}`: {}", display_name(&name), err.msg)
                    };
                    self.error(loc, msg);
                }
            }
        }
    }

    // --- pass 2 -------------------------------------------------------------------------

    fn pass2(&mut self) {
        self.images = self
            .sections
            .list
            .iter()
            .map(|s| if s.kind == SectKind::Bss { Vec::new() } else { vec![0; s.size as usize] })
            .collect();
        let stmts = std::mem::take(&mut self.stmts);
        for (i, st) in stmts.iter().enumerate() {
            self.stmt2(st, i as u64);
        }
        self.stmts = stmts;
        // Fill the listing words.
        for st in &self.stmts {
            if let Some(img) = self.images.get(st.sect) {
                let a = st.addr as usize;
                let words = img.get(a..a + st.size as usize).map(|w| w.to_vec()).unwrap_or_default();
                if let SKind::Field { .. } = st.kind {
                    // A .field shares its word: show it once, on the line that opened it.
                    if st.size == 0 {
                        continue;
                    }
                }
                self.list[st.list].words.extend(words);
            }
        }
    }

    fn err2(&mut self, st_seq: u64, loc: Loc, msg: impl Into<String>) {
        // Pass-2 diagnostics sort after pass-1 ones of the same line.
        let _ = st_seq;
        let s = (self.seq_of(loc), loc.col);
        self.diag(loc, Severity::Error, msg, s);
    }

    fn warn2(&mut self, loc: Loc, msg: impl Into<String>) {
        let s = (self.seq_of(loc), loc.col);
        self.diag(loc, Severity::Warning, msg, s);
    }

    /// Sequence number of the listing line at `loc` (for ordering diagnostics).
    fn seq_of(&mut self, loc: Loc) -> u64 {
        if self.line_seq.is_empty() && !self.list.is_empty() {
            for (p, l) in self.list.iter().enumerate().rev() {
                self.line_seq.insert((l.file, l.line), p as u64 + 1);
            }
        }
        self.line_seq.get(&(loc.file, loc.line)).copied().unwrap_or(u64::MAX)
    }

    fn eval2(&mut self, e: &Expr, st: &Stmt) -> Result<Val, PErr> {
        self.eval2_at(e, st.sect, st.addr)
    }

    /// Pass-2 evaluation with `$` = word `addr` of section `sect` (data items: the address
    /// of the item itself, as the location counter stands when it is emitted).
    fn eval2_at(&mut self, e: &Expr, sect: usize, addr: u32) -> Result<Val, PErr> {
        let here = Val::Rel { base: Base::Sect(sect), off: addr as i64 };
        let mut env = EvalEnv { syms: &mut self.syms, here, pass2: true, depth: 0 };
        expr::eval(e, &mut env)
    }

    fn put(&mut self, sect: usize, addr: u32, w: u32) {
        if let Some(slot) = self.images.get_mut(sect).and_then(|i| i.get_mut(addr as usize)) {
            *slot = w;
        }
    }

    fn stmt2(&mut self, st: &Stmt, seq: u64) {
        match &st.kind {
            SKind::Insn { m, mcol, ops, par } => self.insn2(st, m, *mcol, ops, par.as_ref(), seq),
            SKind::Data { kind, items } => directives::data2(self, st, *kind, items),
            SKind::Field { expr, width, bit } => directives::field2(self, st, expr, *width, *bit),
            SKind::Failed => {}
            SKind::Fill { count, word } => {
                for i in 0..*count {
                    self.put(st.sect, st.addr + i, *word);
                }
            }
        }
    }

    fn eval_ops(&mut self, ops: &[Operand], st: &Stmt, loc: Loc) -> Option<Vec<operands::Op1>> {
        let here = Val::Rel { base: Base::Sect(st.sect), off: st.addr as i64 };
        let mut out = Vec::new();
        let mut ok = true;
        for o in ops {
            let r = {
                let mut env = EvalEnv { syms: &mut self.syms, here: here.clone(), pass2: true, depth: 0 };
                operands::eval_operand(o, &mut env)
            };
            match r {
                Ok(v) => out.push(v),
                Err(e) => {
                    self.err2(0, loc.at(e.col), e.msg);
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    fn insn2(
        &mut self,
        st: &Stmt,
        m: &str,
        mcol: u32,
        ops: &[Operand],
        par: Option<&(String, u32, Vec<Operand>, Loc)>,
        seq: u64,
    ) {
        let cx = operands::Ctx { addr: st.addr, sect: st.sect, idle2: self.opts.idle2 };
        let Some(v1) = self.eval_ops(ops, st, st.loc) else { return };
        let (built, loc) = match par {
            None => (operands::build(m, mcol, &v1, &cx), st.loc),
            Some((m2, c2, ops2, loc2)) => {
                let Some(v2) = self.eval_ops(ops2, st, *loc2) else { return };
                let a = operands::Half { m, col: mcol, ops: &v1 };
                let b = operands::Half { m: m2, col: *c2, ops: &v2 };
                let r = operands::build_parallel(&a, &b, &cx);
                // Errors about the second half's operands point into its own line.
                let loc = match &r {
                    Err(e) if *loc2 != st.loc && (e.col == *c2 || v2.iter().any(|o| o.col == e.col)) => *loc2,
                    _ => st.loc,
                };
                (r, loc)
            }
        };
        match built {
            Ok(b) => {
                for (c, w) in &b.warnings {
                    self.warn2(loc.at(*c), w.clone());
                }
                if let Some(w) = operands::ar_conflict(&b.instr) {
                    self.warn2(loc.at(mcol), w);
                }
                match c40_emulator::encode::encode(&b.instr, st.addr) {
                    Ok(w) => {
                        self.put(st.sect, st.addr, w);
                        if let Some(r) = b.reloc {
                            self.relocs.push((st.sect, st.addr, r.kind, r.base));
                        }
                    }
                    Err(e) => self.err2(seq, loc.at(mcol), format!("cannot encode `{m}`: {e}")),
                }
            }
            Err(e) => {
                let col = if e.col == 0 { mcol } else { e.col };
                let msg = if e.msg.is_empty() { format!("invalid operands for `{m}`") } else { e.msg };
                self.err2(seq, loc.at(col), msg)
            }
        }
    }
}

/// C31/C32-only instructions (reference `c4x-cpu.md` §4: opcode 0x21 is LOPOWER/MAXSPEED
/// on some C31/C32 parts only): named, so that C3x source fails with the reason.
fn c3x_only_instruction(m: &str) -> Option<String> {
    let u = m.to_ascii_uppercase();
    matches!(u.as_str(), "LOPOWER" | "MAXSPEED")
        .then(|| format!("`{u}` is a TMS320C31/C32 power-down instruction; the TMS320C40 has no such instruction"))
}

/// TI symbol names: letters, digits, `_`, `$`, `.`; not starting with a digit.
pub(crate) fn valid_symbol(name: &str) -> bool {
    let mut c = name.chars();
    match c.next() {
        Some(f) if lexer::is_ident_start(f) => c.all(lexer::is_ident_char),
        _ => false,
    }
}

/// Symbol lookup for the evaluator.
pub(crate) struct EvalEnv<'s> {
    syms: &'s mut Symbols,
    here: Val,
    pass2: bool,
    depth: u32,
}

impl Env for EvalEnv<'_> {
    fn lookup(&mut self, name: &str, col: u32) -> Result<Val, PErr> {
        if let Some(r) = section::register(name) {
            return Ok(r);
        }
        if let Some(msg) = section::c3x_register(name) {
            if self.syms.find(name).is_none_or(|id| matches!(self.syms.list[id].def, SymDef::Undef)) {
                return Err(PErr { col, msg: msg.to_string() });
            }
        }
        if let Some(v) = section::predefined(name) {
            return Ok(Val::Abs(v));
        }
        let Some(id) = self.syms.find(name) else {
            if self.pass2 {
                return Err(PErr {
                    col,
                    msg: format!(
                        "undefined symbol `{}` (declare it with .global or .ref if another file defines it)",
                        display_name(name)
                    ),
                });
            }
            return Err(PErr { col, msg: format!("`{}` must be defined before it is used here", display_name(name)) });
        };
        self.syms.list[id].used = true;
        match self.syms.list[id].def.clone() {
            SymDef::Label { sect, off } => Ok(Val::Rel { base: Base::Sect(sect), off: off as i64 }),
            SymDef::Val(v) => Ok(v),
            SymDef::Pending(e, here) => {
                if self.depth > 64 {
                    return Err(PErr { col, msg: format!("`{name}` is defined in terms of itself") });
                }
                self.syms.list[id].def = SymDef::Evaluating;
                let saved = std::mem::replace(&mut self.here, here.clone());
                self.depth += 1;
                let r = expr::eval(&e, self);
                self.depth -= 1;
                self.here = saved;
                match r {
                    Ok(v) => {
                        self.syms.list[id].def = SymDef::Val(v.clone());
                        Ok(v)
                    }
                    Err(err) => {
                        self.syms.list[id].def = SymDef::Pending(e, here);
                        Err(err)
                    }
                }
            }
            SymDef::Evaluating => Err(PErr { col, msg: format!("`{name}` is defined in terms of itself") }),
            SymDef::Undef => {
                if self.syms.list[id].global {
                    if self.pass2 {
                        Ok(Val::Rel { base: Base::Ext(id), off: 0 })
                    } else {
                        Err(PErr { col, msg: format!("external symbol `{name}` cannot be used here (the value must be known now)") })
                    }
                } else if self.pass2 {
                    Err(PErr {
                        col,
                        msg: format!(
                            "undefined symbol `{}` (declare it with .global or .ref if another file defines it)",
                            display_name(name)
                        ),
                    })
                } else {
                    Err(PErr { col, msg: format!("`{}` must be defined before it is used here", display_name(name)) })
                }
            }
        }
    }
    fn here(&self) -> Val {
        self.here.clone()
    }
}

/// A local label's internal name `$1@7` shown as `$1`.
pub fn display_name(name: &str) -> &str {
    match name.find('@') {
        Some(i) if name.starts_with('$') => &name[..i],
        _ => name,
    }
}
