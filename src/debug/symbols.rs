//! What the debugger knows about the program: its COFF symbols, its functions, its C line
//! table (TI's `.line` entries, or for a kernel the embedded compiler built, the table
//! rebuilt from `cc -s`: [`crate::lab::observe::kernel_lines`]) and the C source text.

use std::collections::HashMap;

use c40_loader::coff::{symbol::StorageClass, Coff, Layout, Step};

/// A symbol with its address and whether it names code.
#[derive(Clone, Debug, PartialEq)]
pub struct Sym {
    pub name: String,
    pub addr: u32,
    pub code: bool,
    /// The COFF basic type (bits 0–3 of `n_type`: 4 int, 5 long, 6 float, 7 double, …;
    /// 0 when the object carries no type, as the embedded compiler's).
    pub basic_type: u16,
    /// A struct/union object's fields, from the COFF structure records
    /// ([`c40_loader::coff::tags`]): `? state` shows each.
    pub fields: Option<Vec<c40_loader::coff::Field>>,
    /// The same object's members by name (`state.a.x`, `pts[1].y`).
    pub layout: Option<std::sync::Arc<Layout>>,
}

/// A parameter or automatic object of a function (`cl30 -g`'s, or `c40emu cc -g`'s, `.sym`
/// inside `.func`: the COFF symbols between the function's `.bf` and `.ef`): C_ARG 9 or
/// C_AUTO 1, `offset` words from the frame pointer (AR3, cl30's FP: `*-FP(2)` is the first
/// argument, `*+FP(1)` the first local).
#[derive(Clone, Debug, PartialEq)]
pub struct Local {
    pub name: String,
    pub offset: i32,
    /// The COFF type (basic type and derivations).
    pub typ: u16,
    pub layout: Option<std::sync::Arc<Layout>>,
}

/// One C line's code starts at `addr`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Line {
    pub addr: u32,
    pub file: String,
    pub line: u32,
}

/// The program's symbols, functions, lines and sources.
#[derive(Default)]
pub struct Program {
    syms: Vec<Sym>,
    by_name: HashMap<String, usize>,
    /// Labels sorted by address (for `<name+offset>`).
    sorted: Vec<usize>,
    /// Functions: (name, start, end), end exclusive, sorted.
    funcs: Vec<(String, u32, u32)>,
    /// Line starts, sorted by address.
    lines: Vec<Line>,
    /// File name (upper case) → its lines.
    sources: HashMap<String, Vec<String>>,
    /// Code sections' address ranges.
    text: Vec<(u32, u32)>,
    /// Function name → its parameters and locals.
    locals: HashMap<String, Vec<Local>>,
    pub entry: u32,
}

impl Program {
    /// `source`: the C text and file name of a kernel the embedded compiler built;
    /// `dir`: where a TI-compiled file's C sources may be found.
    pub fn new(coff: &Coff, source: Option<(&str, &str)>, dir: Option<&std::path::Path>) -> Program {
        let mut p = Program { entry: coff.entry().unwrap_or(0), ..Program::default() };
        for s in &coff.sections {
            if s.is_text() && s.size > 0 {
                p.text.push((s.vaddr, s.vaddr.wrapping_add(s.size)));
            }
        }
        for (pos, s) in coff.symbols.iter().enumerate() {
            let named = s.class == StorageClass::C_EXT || s.class == StorageClass::C_STAT || s.class == StorageClass::C_LABEL;
            if !named || s.section <= 0 || s.name.starts_with('.') || s.name.starts_with('$') {
                continue;
            }
            let Some(sec) = coff.sections.get(s.section as usize - 1) else { continue };
            if s.name == sec.name {
                continue;
            }
            let fields = c40_loader::coff::struct_fields(coff, pos).filter(|f| !f.is_empty());
            let layout = fields.as_ref().and_then(|_| c40_loader::coff::layout(coff, pos)).map(std::sync::Arc::new);
            let sym = Sym { name: s.name.clone(), addr: s.value, code: sec.is_text(), basic_type: s.typ & 0xF, fields, layout };
            // the first definition of a name wins (statics of two files may share one)
            if !p.by_name.contains_key(&sym.name) {
                p.by_name.insert(sym.name.clone(), p.syms.len());
                p.syms.push(sym);
            }
        }
        p.locals = frame_objects(coff);
        p.sorted = (0..p.syms.len()).collect();
        p.sorted.sort_by_key(|&i| (p.syms[i].addr, !p.syms[i].name.starts_with('_'), i));
        p.funcs = crate::lab::observe::coff_functions(coff);
        let mut lines = crate::lab::observe::coff_lines(coff);
        if let Some((src, file)) = source {
            if lines.is_empty() {
                lines = crate::lab::observe::kernel_lines(src, file, coff);
            }
            p.sources.insert(file.to_ascii_uppercase(), src.lines().map(str::to_string).collect());
        }
        p.lines = lines.into_iter().map(|(addr, file, line)| Line { addr, file, line }).collect();
        p.lines.sort();
        // TI-compiled code names its C files: read them when they are there
        let mut files: Vec<&str> = p.lines.iter().map(|l| l.file.as_str()).collect();
        files.sort();
        files.dedup();
        let found: Vec<(String, Vec<String>)> = files
            .into_iter()
            .filter(|f| !p.sources.contains_key(&f.to_ascii_uppercase()))
            .filter_map(|f| {
                let path = dir.map_or_else(|| std::path::PathBuf::from(f), |d| d.join(f));
                // a plain file of at most 16 MiB (the COFF names it: never a device)
                let meta = std::fs::metadata(&path).ok().filter(|m| m.is_file() && m.len() <= 16 << 20)?;
                let mut text = Vec::with_capacity(meta.len() as usize);
                std::io::Read::read_to_end(&mut std::io::Read::take(std::fs::File::open(&path).ok()?, 16 << 20), &mut text).ok()?;
                Some((f.to_ascii_uppercase(), String::from_utf8_lossy(&text).lines().map(str::to_string).collect()))
            })
            .collect();
        p.sources.extend(found);
        p
    }

    /// A symbol by name: as written, else with C's leading `_` (`W1` finds `_W1`).
    pub fn lookup(&self, name: &str) -> Option<&Sym> {
        let i = self.by_name.get(name).or_else(|| self.by_name.get(&format!("_{name}")))?;
        Some(&self.syms[*i])
    }

    /// Where a member path from symbol `name` leads: its address and layout (`None`: no
    /// such symbol, or one that is no struct/union object).
    pub fn member(&self, name: &str, steps: &[Step]) -> Option<Result<(u32, &Layout), String>> {
        let s = self.lookup(name)?;
        let l = s.layout.as_deref()?;
        Some(l.find(name, steps).map(|(off, m)| (s.addr.wrapping_add(off), m)))
    }

    /// The parameter or local `name` (with or without C's `_`) of the function containing
    /// `pc`.
    pub fn local(&self, pc: u32, name: &str) -> Option<&Local> {
        let (f, _, _) = self.function(pc)?;
        let alt = format!("_{name}");
        self.locals.get(f)?.iter().find(|l| l.name == name || l.name == alt)
    }

    /// The start of the function containing `pc`.
    pub fn function_start(&self, pc: u32) -> Option<u32> {
        self.function(pc).map(|f| f.1)
    }

    /// True if `addr` is in a code section.
    pub fn is_code(&self, addr: u32) -> bool {
        self.text.iter().any(|&(a, b)| (a..b).contains(&addr))
    }

    /// The function containing `addr`.
    pub fn function(&self, addr: u32) -> Option<&(String, u32, u32)> {
        let i = self.funcs.partition_point(|f| f.1 <= addr);
        self.funcs[..i].last().filter(|f| addr < f.2)
    }

    /// `<name>` or `<name+off>` for `addr`: the function containing it, else the nearest
    /// label at or below it in the same kind of section (code or data), within 64K words.
    pub fn describe(&self, addr: u32) -> Option<String> {
        if let Some((n, s, _)) = self.function(addr) {
            return Some(label(n, addr - s));
        }
        let code = self.is_code(addr);
        let i = self.sorted.partition_point(|&k| self.syms[k].addr <= addr);
        let s = self.sorted[..i].iter().rev().map(|&k| &self.syms[k]).find(|s| s.code == code)?;
        (addr - s.addr < 0x1_0000).then(|| label(&s.name, addr - s.addr))
    }

    /// Labels at exactly `addr` (for disassembly headers).
    pub fn labels_at(&self, addr: u32) -> Vec<&str> {
        let i = self.sorted.partition_point(|&k| self.syms[k].addr < addr);
        self.sorted[i..].iter().map(|&k| &self.syms[k]).take_while(|s| s.addr == addr).map(|s| s.name.as_str()).collect()
    }

    /// The C line `addr` belongs to: the last line start at or below it inside its
    /// function.
    pub fn line_of(&self, addr: u32) -> Option<&Line> {
        let (_, start, _) = self.function(addr)?;
        let i = self.lines.partition_point(|l| l.addr <= addr);
        self.lines[..i].last().filter(|l| l.addr >= *start)
    }

    /// The C line that starts at exactly `addr`.
    pub fn line_starting(&self, addr: u32) -> Option<&Line> {
        let i = self.lines.partition_point(|l| l.addr < addr);
        self.lines.get(i).filter(|l| l.addr == addr)
    }

    pub fn has_lines(&self) -> bool {
        !self.lines.is_empty()
    }

    /// Where `FILE:LINE`'s code starts: the lowest address of the line, or of the next
    /// line of that file with code (returned with its number). The file matches without
    /// regard to case or directory.
    pub fn line_address(&self, file: &str, line: u32) -> Result<(u32, u32), String> {
        let want = base_name(file).to_ascii_uppercase();
        let of_file: Vec<&Line> = self.lines.iter().filter(|l| base_name(&l.file).to_ascii_uppercase() == want).collect();
        if of_file.is_empty() {
            return Err(if self.lines.is_empty() {
                "the program has no C line information".to_string()
            } else {
                format!("no C lines of a file `{file}` in the program")
            });
        }
        let best = of_file.iter().filter(|l| l.line >= line).map(|l| l.line).min();
        let Some(at) = best else {
            return Err(format!("{file}:{line}: no code at or after this line"));
        };
        let addr = of_file.iter().filter(|l| l.line == at).map(|l| l.addr).min().unwrap_or(0);
        Ok((addr, at))
    }

    /// The text of a C line, when the source is known.
    pub fn source_text(&self, file: &str, line: u32) -> Option<&str> {
        let f = self.sources.get(&file.to_ascii_uppercase()).or_else(|| self.sources.get(&base_name(file).to_ascii_uppercase()))?;
        f.get(line.checked_sub(1)? as usize).map(|s| s.trim_end())
    }

    /// `FILE:N  text` for a line (the text when known).
    pub fn line_text(&self, l: &Line) -> String {
        match self.source_text(&l.file, l.line) {
            Some(t) if !t.trim().is_empty() => format!("{}:{}  {}", l.file, l.line, t.trim()),
            _ => format!("{}:{}", l.file, l.line),
        }
    }
}

fn label(name: &str, off: u32) -> String {
    if off == 0 {
        format!("<{name}>")
    } else {
        format!("<{name}+{off}>")
    }
}

fn base_name(f: &str) -> &str {
    f.rsplit(['/', '\\', ':']).next().unwrap_or(f)
}

/// Each function's C_ARG/C_AUTO symbols: those after its `.bf` and before its `.ef` (the
/// function symbol is the entry before the `.bf`). Register classes (C_REG 4, C_REGPARM
/// 17: the value is a register number) are left out.
fn frame_objects(coff: &Coff) -> HashMap<String, Vec<Local>> {
    let mut out: HashMap<String, Vec<Local>> = HashMap::new();
    let mut cur: Option<String> = None;
    for (pos, s) in coff.symbols.iter().enumerate() {
        match (s.class, s.name.as_str()) {
            (StorageClass::C_FCN, ".bf") => cur = pos.checked_sub(1).map(|p| coff.symbols[p].name.clone()),
            (StorageClass::C_FCN, ".ef") => cur = None,
            (StorageClass::C_ARG | StorageClass::C_AUTO, _) => {
                if let Some(f) = &cur {
                    let layout = c40_loader::coff::layout(coff, pos).map(std::sync::Arc::new);
                    let l = Local { name: s.name.clone(), offset: s.value as i32, typ: s.typ, layout };
                    let v = out.entry(f.clone()).or_default();
                    if v.len() < 4096 {
                        v.push(l);
                    }
                }
            }
            _ => {}
        }
    }
    out
}
