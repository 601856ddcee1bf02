//! TI's symbolic-debug directives (what TI's C compilers v4.x/v5.x emit with `-g`; TI
//! TMS320C3x/C4x Assembly Language Tools, "Symbolic Debugging Directives") and where COFF
//! keeps them:
//!
//! | directive | COFF |
//! |---|---|
//! | `.file "x.c"` | the C_FILE symbol's name (instead of the assembly file's) |
//! | `.sym name, value, type, class[, size]` | class 2/3 (C_EXT/C_STAT) of a label of this file: that symbol's `n_type`; any other class (C_AUTO, C_REG, C_ARG, …): a symbol of that class (N_ABS, or the section of a relocatable value), in the function's symbol group when inside `.func` |
//! | `.stag`/`.utag`/`.etag name[, size]` | C_STRTAG/C_UNTAG/C_ENTAG symbol (N_DEBUG), aux `x_size` (bits), `x_endndx` = the index after its `.eos` |
//! | `.member name, value[, type, class, size, tag, dims…]` | C_MOS (or the given class: C_MOU 11, C_MOE 16) symbol, value = offset in bits; aux `x_size` (bits), `x_tagndx` of `tag`, `x_dimen` |
//! | `.eos` | `.eos` C_EOS symbol (value = the size in bits), aux `x_tagndx` = the tag's index, `x_size` |
//! | `.func L` / `.endfunc L` | the function symbol (+ aux: `x_fsize`, `x_endndx`) then `.bf` (C_FCN, aux `x_lnno` = L) … `.ef` (aux `x_lnno` = L); a line-number entry 0 naming the function |
//! | `.block L` / `.endblock L` | `.bb` / `.eb` (C_BLOCK, aux `x_lnno` = L) |
//! | `.line n[, addr]` | a line-number entry (`n`, the current address or `addr`) in the function's section |
//!
//! The function symbol of a `.func` is the last `.sym` of a function type (DT_FCN) seen since
//! the previous function, else the first label defined after the `.func`. `.line`
//! numbers are relative to the `.func` line (`.line 1` is that line): see
//! [`c40_loader::coff::line_table`].
//!
//! The fields after the size are `tag, dim1, dim2, …` as TI's cl30 `-g` writes them
//! (`.member _v,64,8,8,96,_pt` for a `struct pt` member, `.member _w,0,54,8,96,,3` for
//! `float w[3]`; sizes and offsets in bits, reference §1.7): a tag names a `.stag`/`.utag`/
//! `.etag` of this file (before or after) and becomes the aux `x_tagndx`, up to four
//! dimensions go to `x_dimen`. A `.sym` of a label of this file with a tag or dimensions
//! gives that label's symbol the aux entry (`x_tagndx`, `x_size`, `x_dimen`); without them
//! a label's `.sym` only sets its `n_type`.
//! `.block` is TI's debug directive here, not gas' synonym of `.space`.

use c40_loader::coff::{lnno_aux, Aux, LineNumber, StorageClass, Symbol, N_ABS, N_DEBUG};

use super::expr::{self, Base, Val};
use super::lexer;
use super::section::SymDef;
use super::{Asm, Loc};

/// A value of a debug symbol: a number, or a symbol of this file resolved when the object
/// is built (its address and section).
#[derive(Clone, Debug)]
pub(crate) enum DVal {
    Abs(i64),
    Sym(String),
}

#[derive(Clone, Debug)]
pub(crate) enum DEntry {
    Sym { name: String, value: DVal, typ: u16, class: u8, size: u32, desc: Desc, loc: Loc },
    Tag { name: String, class: u8, size: u32 },
    Eos { size: u32, tag: Option<usize> },
    FuncStart(usize),
    FuncEnd(usize),
    Block { begin: bool, line: u16, sect: usize, off: u32 },
}

/// The tag and dimensions of a `.sym`/`.member` (fields 6 and after).
#[derive(Clone, Debug, Default)]
pub(crate) struct Desc {
    pub tag: Option<String>,
    pub dims: Vec<u16>,
}

/// A label described by a `.sym` with a tag or dimensions: its aux entry.
#[derive(Clone, Debug)]
pub(crate) struct LabelDesc {
    pub size: u32,
    pub desc: Desc,
    pub loc: Loc,
}

#[derive(Clone, Debug)]
pub(crate) struct Func {
    pub name: Option<String>,
    pub sect: usize,
    pub start: u32,
    pub line: u16,
    pub end: Option<(u32, u16)>,
    /// `(offset in the section, relative line)`.
    pub lines: Vec<(u32, u16)>,
    pub loc: Loc,
}

#[derive(Clone, Debug, Default)]
pub(crate) struct DebugInfo {
    pub c_file: Option<String>,
    pub entries: Vec<DEntry>,
    pub funcs: Vec<Func>,
    /// `.sym` types of this file's labels (class C_EXT/C_STAT/C_LABEL).
    pub types: std::collections::HashMap<String, u16>,
    /// `.sym` tags and dimensions of this file's labels.
    pub labels: std::collections::HashMap<String, LabelDesc>,
    open: Option<usize>,
    /// The last function-typed `.sym` since the previous function.
    fn_sym: Option<String>,
    open_tag: Option<usize>,
}

/// DT_FCN in bits 5-4 of a COFF type (TI: derived type 2 = function).
fn is_function_type(t: i64) -> bool {
    (t >> 4) & 3 == 2
}

impl DebugInfo {
    /// A label was just defined: it names an open function that has no name yet.
    pub fn label_defined(&mut self, name: &str) {
        if let Some(f) = self.open.and_then(|i| self.funcs.get_mut(i)) {
            if f.name.is_none() && !name.starts_with('$') {
                f.name = Some(name.to_string());
            }
        }
    }
}

pub(crate) const DEBUG_DIRECTIVES: &[&str] =
    &[".file", ".sym", ".stag", ".utag", ".etag", ".member", ".eos", ".func", ".endfunc", ".block", ".endblock", ".line"];

impl Asm<'_> {
    /// One debug directive (`d` is in [`DEBUG_DIRECTIVES`]).
    pub(crate) fn debug_directive(&mut self, d: &str, operands: (&str, u32), loc: Loc) {
        let (otext, ocol) = operands;
        let parts = lexer::split_operands(otext, ocol);
        let oloc = loc.at(ocol);
        let num = |a: &mut Self, p: Option<&(&str, u32)>, what: &str| -> Option<i64> {
            match p {
                Some(&(t, c)) if !t.is_empty() => a.eval_abs_text((t, c), loc),
                _ => {
                    a.error(oloc, format!("{d}: missing {what}"));
                    None
                }
            }
        };
        let line16 = |a: &mut Self, v: i64| -> Option<u16> {
            if (0..=0xFFFF).contains(&v) {
                Some(v as u16)
            } else {
                a.error(oloc, format!("{d}: line {v} out of range 0..65535"));
                None
            }
        };
        match d {
            ".file" => {
                let Some(&(t, _)) = parts.first() else { return self.error(oloc, ".file needs a file name") };
                let name = t.trim().trim_matches('"').to_string();
                if name.is_empty() {
                    return self.error(oloc, ".file needs a file name");
                }
                self.debug.c_file = Some(name);
            }
            ".func" => {
                let Some(l) = num(self, parts.first(), "the function's first line") else { return };
                let Some(line) = line16(self, l) else { return };
                if self.debug.open.is_some() {
                    return self.error(loc, ".func inside a function (missing .endfunc)");
                }
                let name = self.debug.fn_sym.take();
                let start = self.sections.cur_addr(self.cur);
                self.debug.funcs.push(Func { name, sect: self.cur, start, line, end: None, lines: vec![], loc });
                let i = self.debug.funcs.len() - 1;
                self.debug.open = Some(i);
                self.debug.entries.push(DEntry::FuncStart(i));
            }
            ".endfunc" => {
                let Some(l) = num(self, parts.first(), "the function's last line") else { return };
                let Some(line) = line16(self, l) else { return };
                let Some(i) = self.debug.open.take() else { return self.error(loc, ".endfunc without .func") };
                let here = self.sections.cur_addr(self.debug.funcs[i].sect);
                self.debug.funcs[i].end = Some((here, line));
                self.debug.entries.push(DEntry::FuncEnd(i));
            }
            ".line" => {
                let Some(l) = num(self, parts.first(), "a line number") else { return };
                let Some(line) = line16(self, l) else { return };
                if line == 0 {
                    return self.error(oloc, ".line 0: line numbers start at 1 (0 marks a function in COFF)");
                }
                let Some(i) = self.debug.open else {
                    return self.error(loc, ".line outside a function (.func … .endfunc)");
                };
                let sect = self.debug.funcs[i].sect;
                let off = match parts.get(1) {
                    Some(&p) => match self.eval1_text(p, loc) {
                        Some(Val::Abs(v)) if (0..=u32::MAX as i64).contains(&v) => v as u32,
                        Some(Val::Rel { base: Base::Sect(s), off }) if s == sect => off as u32,
                        Some(_) => return self.error(loc.at(p.1), ".line: the address must be in the function's section"),
                        None => return,
                    },
                    None => self.sections.cur_addr(sect),
                };
                self.debug.funcs[i].lines.push((off, line));
            }
            ".block" | ".endblock" => {
                let Some(l) = num(self, parts.first(), "a line number") else { return };
                let Some(line) = line16(self, l) else { return };
                let off = self.sections.cur_addr(self.cur);
                self.debug.entries.push(DEntry::Block { begin: d == ".block", line, sect: self.cur, off });
            }
            ".stag" | ".utag" | ".etag" => {
                let Some(&(n, _)) = parts.first() else { return self.error(oloc, format!("{d} needs a tag name")) };
                let size = match parts.get(1) {
                    Some(&p) => self.eval_abs_text(p, loc).unwrap_or(0),
                    None => 0,
                };
                let class = match d {
                    ".stag" => 10,
                    ".utag" => 12,
                    _ => 15,
                };
                if self.debug.open_tag.is_some() {
                    return self.error(loc, format!("{d} inside a structure (missing .eos)"));
                }
                self.debug.entries.push(DEntry::Tag { name: n.to_string(), class, size: size.clamp(0, u32::MAX as i64) as u32 });
                self.debug.open_tag = Some(self.debug.entries.len() - 1);
            }
            ".eos" => {
                let tag = self.debug.open_tag.take();
                let size = match tag.map(|t| &self.debug.entries[t]) {
                    Some(DEntry::Tag { size, .. }) => *size,
                    _ => {
                        self.error(loc, ".eos without .stag/.utag/.etag");
                        0
                    }
                };
                self.debug.entries.push(DEntry::Eos { size, tag });
            }
            ".sym" | ".member" => {
                if parts.len() < 2 {
                    return self.error(oloc, format!("{d} takes `name, value[, type, storage class, size, …]`"));
                }
                let name = parts[0].0.to_string();
                let (vt, vc) = parts[1];
                let field = |a: &mut Self, k: usize, default: i64| -> i64 {
                    parts.get(k).and_then(|&p| a.eval_abs_text(p, loc)).unwrap_or(default)
                };
                let typ = field(self, 2, 0);
                let default_class = if d == ".member" { 8 } else { 3 };
                let class = field(self, 3, default_class);
                let size = field(self, 4, 0);
                if !(0..=255).contains(&class) || !(0..=0xFFFF).contains(&typ) {
                    return self.error(oloc, format!("{d}: storage class {class} / type {typ} out of range"));
                }
                let value = if lexer::is_ident_start(vt.chars().next().unwrap_or(' ')) && super::valid_symbol(vt) && self.asg_free(vt) {
                    DVal::Sym(vt.to_string())
                } else {
                    match self.eval_abs_text((vt, vc), loc) {
                        Some(v) => DVal::Abs(v),
                        None => return,
                    }
                };
                let desc = self.debug_desc(&parts, loc);
                if d == ".sym" && is_function_type(typ) {
                    self.debug.fn_sym = Some(name.clone());
                }
                // A label of this file described by its own name: annotate it.
                if let (".sym", DVal::Sym(v), 2 | 3 | 6) = (d, &value, class) {
                    if *v == name {
                        if desc.tag.is_some() || !desc.dims.is_empty() {
                            let size = size.clamp(0, u32::MAX as i64) as u32;
                            self.debug.labels.insert(name.clone(), LabelDesc { size, desc, loc });
                        }
                        self.debug.types.insert(name, typ as u16);
                        return;
                    }
                }
                self.debug.entries.push(DEntry::Sym { name, value, typ: typ as u16, class: class as u8, size: size.clamp(0, u32::MAX as i64) as u32, desc, loc });
            }
            _ => unreachable!("not a debug directive: {d}"),
        }
    }

    /// Fields 6 and after of a `.sym`/`.member`: the tag name (may be empty) and the
    /// dimensions (COFF keeps four: more are an error).
    fn debug_desc(&mut self, parts: &[(&str, u32)], loc: Loc) -> Desc {
        let mut desc = Desc::default();
        if let Some(&(t, c)) = parts.get(5) {
            let t = t.trim();
            if !t.is_empty() {
                if super::valid_symbol(t) {
                    desc.tag = Some(t.to_string());
                } else {
                    self.error(loc.at(c), format!("`{t}` is not a tag name"));
                }
            }
        }
        for (k, &(t, c)) in parts.iter().enumerate().skip(6) {
            let Some(v) = self.eval_abs_text((t, c), loc) else { continue };
            if k >= 10 {
                self.error(loc.at(c), "COFF keeps at most four dimensions (x_dimen)");
                break;
            }
            if !(0..=0xFFFF).contains(&v) {
                self.error(loc.at(c), format!("dimension {v} out of range 0..65535"));
                continue;
            }
            desc.dims.push(v as u16);
        }
        desc
    }

    /// `name` is not an `.asg` substitution symbol (it would have been replaced).
    fn asg_free(&self, name: &str) -> bool {
        !self.asg.contains_key(name)
    }

    fn eval1_text(&mut self, p: (&str, u32), loc: Loc) -> Option<Val> {
        let mut e = match expr::parse_all(p.0, p.1) {
            Ok(e) => e,
            Err(e) => {
                self.perr(loc, e);
                return None;
            }
        };
        self.rename_locals(&mut e);
        match self.eval1(&e) {
            Ok(v) => Some(v),
            Err(err) => {
                self.perr(loc, err);
                None
            }
        }
    }

    /// End of pass 1: functions left open.
    pub(crate) fn finish_debug(&mut self) {
        if let Some(i) = self.debug.open {
            let loc = self.debug.funcs[i].loc;
            self.error(loc, ".func without .endfunc");
        }
        let unnamed: Vec<Loc> = self.debug.funcs.iter().filter(|f| f.name.is_none()).map(|f| f.loc).collect();
        for loc in unnamed {
            {
                self.warn(loc, ".func names no function (no function-typed .sym before it and no label after it): its lines are dropped");
            }
        }
    }

    /// (value, section number) of this file's symbol `name` for a debug entry.
    fn dsym(&self, name: &str) -> Option<(u32, i16)> {
        let id = self.syms.find(name)?;
        match &self.syms.list[id].def {
            SymDef::Label { sect, off } => Some((*off, *sect as i16 + 1)),
            SymDef::Val(Val::Abs(v)) => Some((*v as u32, N_ABS)),
            SymDef::Val(Val::Rel { base: Base::Sect(s), off }) => Some((*off as u32, *s as i16 + 1)),
            SymDef::Val(Val::Reg(r)) => Some((*r as u32, N_ABS)),
            _ => None,
        }
    }

    /// The debug symbols in source order, and the names of this file's symbols they place
    /// (function symbols), so that the normal symbol lists leave them out. Also the
    /// sections' line-number entries: `(section, entries)`, with entry 0 of each function
    /// holding the position of its symbol in the returned list (made a file index by
    /// [`fix_debug_indices`]).
    pub(crate) fn debug_symbols(&mut self, global: &dyn Fn(&str) -> bool) -> DebugOut {
        let mut out = DebugOut::default();
        let mut tag_pos: std::collections::HashMap<usize, usize> = Default::default();
        let mut func_pos: Vec<Option<usize>> = vec![None; self.debug.funcs.len()];
        let entries = self.debug.entries.clone();
        // Tag references (`.member`/`.sym` field 6) resolve to a tag anywhere in the file.
        let mut tag_refs: Vec<(usize, String, Loc)> = Vec::new();
        for (k, e) in entries.iter().enumerate() {
            match e {
                DEntry::Sym { name, value, typ, class, size, desc, loc } => {
                    let (v, sec) = match value {
                        DVal::Abs(v) => (*v as u32, N_ABS),
                        DVal::Sym(s) => match self.dsym(s) {
                            Some(x) => x,
                            None => {
                                out.errors.push((*loc, format!("`.sym {name}`: `{s}` is not defined in this file")));
                                continue;
                            }
                        },
                    };
                    let mut s = Symbol::new(name.clone(), v, sec, StorageClass(*class));
                    s.typ = *typ;
                    if *size > 0 || desc.tag.is_some() || !desc.dims.is_empty() {
                        s.aux.push(desc_aux(*size, &desc.dims));
                    }
                    if let Some(t) = &desc.tag {
                        tag_refs.push((out.syms.len(), t.clone(), *loc));
                    }
                    out.syms.push(s);
                }
                DEntry::Tag { name, class, size } => {
                    let mut s = Symbol::new(name.clone(), 0, N_DEBUG, StorageClass(*class));
                    s.typ = match class {
                        10 => 8,
                        12 => 9,
                        _ => 10,
                    };
                    s.aux.push(lnno_aux(0, 0, (*size).min(u16::MAX as u32) as u16));
                    tag_pos.insert(k, out.syms.len());
                    out.tag_names.entry(name.clone()).or_insert(out.syms.len());
                    out.syms.push(s);
                }
                DEntry::Eos { size, tag } => {
                    let mut s = Symbol::new(".eos", *size, N_ABS, StorageClass::C_EOS);
                    s.aux.push(lnno_aux(0, 0, (*size).min(u16::MAX as u32) as u16));
                    if let Some(&p) = tag.and_then(|t| tag_pos.get(&t)) {
                        out.patch_tag.push((out.syms.len(), p));
                        // The tag's x_endndx: the entry after its .eos.
                        out.patch_end.push((p, out.syms.len() + 1));
                    }
                    out.syms.push(s);
                }
                DEntry::FuncStart(i) => {
                    let f = self.debug.funcs[*i].clone();
                    let Some(name) = f.name.clone() else { continue };
                    let Some((v, sec)) = self.dsym(&name) else {
                        out.errors.push((f.loc, format!(".func: function `{name}` is not defined in this file")));
                        continue;
                    };
                    let class = if global(&name) { StorageClass::C_EXT } else { StorageClass::C_STAT };
                    let mut s = Symbol::new(name.clone(), v, sec, class);
                    s.typ = self.debug.types.get(&name).copied().unwrap_or(0x20);
                    let fsize = f.end.map_or(0, |(e, _)| e.saturating_sub(v));
                    let mut b = [0u8; 18];
                    b[4..8].copy_from_slice(&fsize.to_le_bytes());
                    s.aux.push(Aux::Raw(b));
                    func_pos[*i] = Some(out.syms.len());
                    out.placed.push(name);
                    out.syms.push(s);
                    let mut bf = Symbol::new(".bf", v, sec, StorageClass::C_FCN);
                    bf.aux.push(lnno_aux(0, f.line, 0));
                    out.syms.push(bf);
                    let mut lines = vec![LineNumber { addr: 0, line: 0 }];
                    lines.extend(f.lines.iter().map(|&(off, l)| LineNumber { addr: off, line: l }));
                    out.lines.push((f.sect, func_pos[*i].unwrap_or(0), lines));
                }
                DEntry::FuncEnd(i) => {
                    let f = &self.debug.funcs[*i];
                    let Some(p) = func_pos[*i] else { continue };
                    let (end, line) = f.end.unwrap_or((f.start, f.line));
                    let mut ef = Symbol::new(".ef", end, f.sect as i16 + 1, StorageClass::C_FCN);
                    ef.aux.push(lnno_aux(0, line, 0));
                    out.syms.push(ef);
                    out.patch_end.push((p, out.syms.len()));
                }
                DEntry::Block { begin, line, sect, off } => {
                    let n = if *begin { ".bb" } else { ".eb" };
                    let mut s = Symbol::new(n, *off, *sect as i16 + 1, StorageClass::C_BLOCK);
                    s.aux.push(lnno_aux(0, *line, 0));
                    out.syms.push(s);
                }
            }
        }
        self.resolve_tags(&mut out, tag_refs);
        out
    }

    /// Tag references of `.member`/`.sym` entries (position in `out.syms`) and of labels
    /// become `x_tagndx` patches, or errors where a tag is not in the file.
    fn resolve_tags(&self, out: &mut DebugOut, tag_refs: Vec<(usize, String, Loc)>) {
        for (p, t, loc) in tag_refs {
            match out.tag_names.get(&t) {
                Some(&q) => out.patch_tag.push((p, q)),
                None => out.errors.push((loc, format!("tag `{t}` is not defined in this file (.stag/.utag/.etag)"))),
            }
        }
        let mut missing: Vec<(Loc, String)> = (self.debug.labels.values())
            .filter_map(|l| l.desc.tag.as_ref().filter(|t| !out.tag_names.contains_key(*t)).map(|t| (l.loc, t.clone())))
            .collect();
        missing.sort_by_key(|(l, _)| (l.file, l.line, l.col));
        for (loc, t) in missing {
            out.errors.push((loc, format!("tag `{t}` is not defined in this file (.stag/.utag/.etag)")));
        }
    }

    /// The aux entry of a label that a `.sym` gave a tag or dimensions (its `x_tagndx` is
    /// filled by [`fix_debug_indices`]).
    pub(crate) fn label_aux(&self, name: &str) -> Option<Aux> {
        let l = self.debug.labels.get(name)?;
        Some(desc_aux(l.size, &l.desc.dims))
    }
}

/// A symbol's aux entry: `x_size` (bits, as a u16: TI's field), `x_dimen` (SysV layout:
/// tag index 0..4, lnno 4..6, size 6..8, dimensions 8..16).
fn desc_aux(size: u32, dims: &[u16]) -> Aux {
    let mut a = lnno_aux(0, 0, size.min(u16::MAX as u32) as u16);
    if let Aux::Raw(b) = &mut a {
        for (k, d) in dims.iter().take(4).enumerate() {
            b[8 + 2 * k..10 + 2 * k].copy_from_slice(&d.to_le_bytes());
        }
    }
    a
}

/// What [`Asm::debug_symbols`] makes.
#[derive(Default)]
pub(crate) struct DebugOut {
    pub syms: Vec<Symbol>,
    /// Names of this file's symbols written among `syms`.
    pub placed: Vec<String>,
    /// `(section, position of the function symbol in syms, entries)`.
    pub lines: Vec<(usize, usize, Vec<LineNumber>)>,
    /// `(function symbol, position after its .ef)`, `(tag, position after its .eos)`:
    /// aux `x_endndx`.
    pub patch_end: Vec<(usize, usize)>,
    /// `(.eos, its tag)`, `(member or symbol, the tag it names)`: aux `x_tagndx`.
    pub patch_tag: Vec<(usize, usize)>,
    /// Tag name → its position in `syms` (the first, if a name is used twice).
    pub tag_names: std::collections::HashMap<String, usize>,
    pub errors: Vec<(Loc, String)>,
}

/// Turn the positions in `out` (relative to `first`, the position of `out.syms[0]` in the
/// object's symbol list) into file indices.
pub(crate) fn fix_debug_indices(coff: &mut c40_loader::coff::Coff, first: usize, out: &DebugOut, labels: &std::collections::HashMap<String, LabelDesc>) {
    let idx = coff.symbol_file_indices();
    let total: u32 = coff.symbols.iter().map(|s| s.entries() as u32).sum();
    let at = |p: usize| idx.get(first + p).copied().unwrap_or(total);
    for &(f, after) in &out.patch_end {
        let v = at(after);
        if let Some(Aux::Raw(b)) = coff.symbols[first + f].aux.first_mut() {
            b[12..16].copy_from_slice(&v.to_le_bytes());
        }
    }
    for &(e, t) in &out.patch_tag {
        let v = at(t);
        if let Some(Aux::Raw(b)) = coff.symbols[first + e].aux.first_mut() {
            b[0..4].copy_from_slice(&v.to_le_bytes());
        }
    }
    // Labels with a tagged `.sym` (after the debug symbols in the file).
    for p in first + out.syms.len()..coff.symbols.len() {
        let Some(t) = labels.get(&coff.symbols[p].name).and_then(|l| l.desc.tag.as_ref()) else { continue };
        let Some(&q) = out.tag_names.get(t) else { continue };
        let v = at(q);
        if let Some(Aux::Raw(b)) = coff.symbols[p].aux.first_mut() {
            b[0..4].copy_from_slice(&v.to_le_bytes());
        }
    }
    for (sect, p, lines) in &out.lines {
        let mut lines = lines.clone();
        lines[0].addr = at(*p);
        coff.sections[*sect].lines.extend(lines);
    }
}
