//! Sections, the symbol table and the COFF object (reference `c4x-toolchain-and-board.md`
//! §1, golden README "COFF format facts").
//!
//! What the object looks like, as bfd writes it for gas (and prog1.obj shows):
//! - sections `.text` (STYP_TEXT), `.data` (STYP_DATA), `.bss` (STYP_BSS) always, in that
//!   order, then named sections in order of first use; `.sect` sections are STYP_DATA even
//!   when they hold code, `.usect` sections STYP_BSS;
//! - relocations against symbols defined in this file use the **section symbol**, with the
//!   symbol's offset in the patched field; undefined (external) symbols are relocated
//!   against themselves;
//! - symbols: a `.file` entry, then local symbols (labels in `.text` are C_LABEL, labels
//!   elsewhere, `.bss` symbols and `.set` constants C_STAT), the section symbols (C_STAT,
//!   one aux entry), then the globals (C_EXT), defined before undefined. TI `$n` local labels
//!   and register aliases are not written. bfd's C_FILE aux name `fake` is replaced by the
//!   source file's name.

use std::collections::HashMap;

use c40_loader::coff::{styp, Coff, Reloc, Section, StorageClass, Symbol, N_ABS, N_UNDEF};

use super::expr::{Base, Expr, Val};
use super::{Asm, Loc};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectKind {
    Text,
    Data,
    Bss,
}

/// A section being assembled.
#[derive(Clone, Debug)]
pub struct Sect {
    pub name: String,
    pub kind: SectKind,
    /// COFF `s_flags` type bits.
    pub flags: u32,
    /// Size in words (including a partly filled `.field` word).
    pub size: u32,
    /// Bits of the last word used by `.field` (0: no open field word).
    pub field_bits: u32,
    /// Largest `.align` seen (words, power of two).
    pub align: u32,
}

#[derive(Clone, Debug)]
pub struct Sections {
    pub list: Vec<Sect>,
    /// name → index (a file may have tens of thousands of sections: no linear search).
    index: HashMap<String, usize>,
}

impl Sections {
    pub fn new() -> Self {
        let mk = |n: &str, kind, flags| Sect { name: n.into(), kind, flags, size: 0, field_bits: 0, align: 1 };
        let list = vec![
            mk(".text", SectKind::Text, styp::TEXT),
            mk(".data", SectKind::Data, styp::DATA),
            mk(".bss", SectKind::Bss, styp::BSS),
        ];
        let index = list.iter().enumerate().map(|(i, s)| (s.name.clone(), i)).collect();
        Sections { list, index }
    }
    pub fn get(&self, i: usize) -> &Sect {
        &self.list[i]
    }
    pub fn get_mut(&mut self, i: usize) -> &mut Sect {
        &mut self.list[i]
    }
    pub fn find(&self, name: &str) -> Option<usize> {
        self.index.get(name).copied()
    }
    /// The section `name`, created as `kind` if new.
    pub fn find_or_add(&mut self, name: &str, kind: SectKind) -> usize {
        if let Some(i) = self.find(name) {
            return i;
        }
        let flags = if kind == SectKind::Bss { styp::BSS } else { styp::DATA };
        self.list.push(Sect { name: name.into(), kind, flags, size: 0, field_bits: 0, align: 1 });
        self.index.insert(name.to_string(), self.list.len() - 1);
        self.list.len() - 1
    }
    /// Current location counter of section `i`.
    pub fn cur_addr(&self, i: usize) -> u32 {
        self.list[i].size
    }
    /// End a partly filled `.field` word: the next statement starts a new word.
    pub fn close_field(&mut self, i: usize) {
        self.list[i].field_bits = 0;
    }
}

impl Default for Sections {
    fn default() -> Self {
        Self::new()
    }
}

/// How a symbol is defined.
#[derive(Clone, Debug)]
pub enum SymDef {
    /// Declared (`.global`/`.ref`) or referenced only.
    Undef,
    /// A label: section and word offset.
    Label { sect: usize, off: u32 },
    /// `.set`/`.equ`/`.eval` value (constant, register alias, float, relocatable).
    Val(Val),
    /// `.set` whose value could not be computed yet (forward reference): the expression and
    /// the `$` it was written at.
    Pending(Expr, Val),
    /// Being evaluated (cycle detection).
    Evaluating,
}

#[derive(Clone, Debug)]
pub struct Sym {
    pub name: String,
    pub def: SymDef,
    /// `.global`/`.globl`/`.def`/`.ref`/`.xdef`.
    pub global: bool,
    pub used: bool,
    pub def_loc: Option<Loc>,
    /// Defined with `.set`/`.equ` (a constant, not a location) or `.bss`/`.usect`.
    pub is_set: bool,
}

#[derive(Clone, Debug, Default)]
pub struct Symbols {
    pub list: Vec<Sym>,
    map: HashMap<String, usize>,
}

impl Symbols {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn find(&self, name: &str) -> Option<usize> {
        self.map.get(name).copied()
    }
    pub fn get_or_add(&mut self, name: &str) -> usize {
        if let Some(i) = self.find(name) {
            return i;
        }
        self.list.push(Sym { name: name.into(), def: SymDef::Undef, global: false, used: false, def_loc: None, is_set: false });
        self.map.insert(name.into(), self.list.len() - 1);
        self.list.len() - 1
    }
    /// Define; on redefinition returns where the first definition was.
    pub fn define(&mut self, name: &str, def: SymDef, loc: Loc) -> Result<(), Loc> {
        let i = self.get_or_add(name);
        if let Some(prev) = self.list[i].def_loc {
            return Err(prev);
        }
        self.list[i].is_set = matches!(def, SymDef::Val(_) | SymDef::Pending(..));
        self.list[i].def = def;
        self.list[i].def_loc = Some(loc);
        Ok(())
    }
}

/// Register names (case-insensitive), including the C3x aliases gas accepts with -m40
/// (`F0`–`F11` = R0–R11,
/// binutils tic4x.h) and the expansion registers IVTP/TVTP.
pub fn register(name: &str) -> Option<Val> {
    if name.len() > 4 {
        return None;
    }
    let up = name.to_ascii_uppercase();
    if let Some(i) = c40_emulator::regs::REG_NAMES.iter().position(|r| *r == up) {
        return Some(Val::Reg(i as u8));
    }
    match up.as_str() {
        "IVTP" => Some(Val::XReg(0)),
        "TVTP" => Some(Val::XReg(1)),
        _ => {
            let d = up.strip_prefix('F')?;
            if d.is_empty() || (d.len() > 1 && d.starts_with('0')) {
                return None;
            }
            let n: u8 = d.parse().ok()?;
            (n <= 11).then(|| Val::Reg(c40_emulator::regs::ext_reg(n)))
        }
    }
}

/// The TMS320C3x register names whose numbers the C40 gives to other registers (reference
/// `c4x-cpu.md` §1.1: C3x IE/IF/IOF are 0x13/0x14/0x15; on the C40 those numbers are
/// DIE/IIE/IIF with other layouts). Taking them as the C40's registers would silently
/// change the meaning of C3x code, so they are an error naming the C40's registers.
pub fn c3x_register(name: &str) -> Option<&'static str> {
    Some(match name.to_ascii_uppercase().as_str() {
        "IE" => "`IE` is the TMS320C3x interrupt-enable register; the C40 has none (its register number is the C40's DIE, the DMA interrupt enable): write DIE, IIE (internal interrupt enable) or IIF (IIOF flags) for what the C40 code means",
        "IF" => "`IF` is the TMS320C3x interrupt-flag register; the C40 has none (its register number is the C40's IIE, the internal interrupt enable): write IIF (IIOF flags) or IIE for what the C40 code means",
        "IOF" => "`IOF` is the TMS320C3x I/O-flag register; the C40 has none (its register number is the C40's IIF, the IIOF flag register, with another layout): write IIF",
        _ => return None,
    })
}

/// Predefined symbols gas provides for TI compatibility (reference §2.3, SPRU035C
/// p. 3-17/3-18 as cited by gas), for `-v40` small model with stack arguments.
pub fn predefined(name: &str) -> Option<i64> {
    Some(match name {
        ".TMS320C40" | ".tms320C40" | ".C4X" | ".C4x" | ".C40" | ".MEMPARM" => 1,
        ".TMS320C30" | ".tms320C30" | ".TMS320C31" | ".TMS320C32" | ".TMS320C33" | ".TMS320C44" | ".tms320C44"
        | ".C3X" | ".C3x" | ".C30" | ".C31" | ".C32" | ".C44" | ".REGPARM" | ".BIGMODEL" | ".C30INTERRUPT"
        | ".TMX320C40" => 0,
        ".TMS320xx" => 40,
        _ => return None,
    })
}

impl Asm<'_> {
    /// Build the COFF object from the sections, symbols and relocations of pass 2.
    pub(crate) fn build_object(&mut self) -> Option<Coff> {
        let mut coff = Coff::new_object();
        let nsect = self.sections.list.len();
        for (i, s) in self.sections.list.iter().enumerate() {
            let mut flags = s.flags;
            if s.align > 1 {
                flags |= (s.align.trailing_zeros().min(15)) << 8;
            }
            let sec = if s.kind == SectKind::Bss {
                let mut x = Section::new(s.name.clone(), flags);
                x.size = s.size;
                x
            } else {
                Section::with_data(s.name.clone(), flags, self.images[i].clone())
            };
            coff.sections.push(sec);
        }
        // Symbols.
        let file = std::path::Path::new(&self.files[0])
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| self.files[0].clone());
        let file = self.debug.c_file.clone().unwrap_or(file);
        coff.symbols.push(Symbol::file_symbol(file));
        // Symbolic-debug symbols (functions with .bf/.ef, .sym, tags) in source order.
        let globals: std::collections::HashSet<String> =
            self.syms.list.iter().filter(|s| s.global).map(|s| s.name.clone()).collect();
        let dbg = self.debug_symbols(&|n: &str| globals.contains(n));
        for (loc, e) in &dbg.errors {
            self.error(*loc, e.clone());
        }
        let dbg_first = coff.symbols.len();
        coff.symbols.extend(dbg.syms.iter().cloned());
        let placed: std::collections::HashSet<&str> = dbg.placed.iter().map(String::as_str).collect();
        let text_like = |sect: usize| self.sections.list[sect].flags & styp::TEXT != 0;
        let mut locals = Vec::new();
        let mut gdef = Vec::new();
        let mut gundef = Vec::new();
        for (id, s) in self.syms.list.iter().enumerate() {
            if s.name.starts_with('$') && s.name.contains('@') {
                continue; // TI local label
            }
            let entry = match &s.def {
                SymDef::Label { sect, off } => Some((*off, *sect as i16 + 1, text_like(*sect) && !s.is_set)),
                SymDef::Val(Val::Abs(v)) => Some((*v as u32, N_ABS, false)),
                SymDef::Val(Val::Rel { base: Base::Sect(sect), off }) => Some((*off as u32, *sect as i16 + 1, false)),
                // Register aliases, floats and aliases of externals are not written.
                SymDef::Val(_) | SymDef::Pending(..) | SymDef::Evaluating => None,
                SymDef::Undef => {
                    if s.global || s.used {
                        gundef.push(id);
                    }
                    None
                }
            };
            if placed.contains(s.name.as_str()) {
                continue; // written with its debug entries
            }
            if let Some((value, section, label)) = entry {
                let class = if s.global {
                    StorageClass::C_EXT
                } else if label {
                    StorageClass::C_LABEL
                } else {
                    StorageClass::C_STAT
                };
                let mut sym = Symbol::new(s.name.clone(), value, section, class);
                sym.typ = self.debug.types.get(&s.name).copied().unwrap_or(0);
                sym.aux.extend(self.label_aux(&s.name));
                if s.global {
                    gdef.push(sym);
                } else {
                    locals.push(sym);
                }
            }
        }
        coff.symbols.extend(locals);
        // Relocations (need the section symbols' indices).
        let first_sect_sym = coff.symbols.len();
        for (sect, vaddr, kind, base) in &self.relocs {
            let _ = base;
            coff.sections[*sect].relocs.push(Reloc { vaddr: *vaddr, symndx: 0, reserved: 0, kind: *kind });
        }
        for i in 0..nsect {
            let s = Symbol::section_symbol(&coff.sections[i], i as i16 + 1);
            coff.symbols.push(s);
        }
        coff.symbols.extend(gdef);
        let undef_start = coff.symbols.len();
        for &id in &gundef {
            coff.symbols.push(Symbol::new(self.syms.list[id].name.clone(), 0, N_UNDEF, StorageClass::C_EXT));
        }
        if !dbg.syms.is_empty() || !dbg.lines.is_empty() {
            super::debug::fix_debug_indices(&mut coff, dbg_first, &dbg, &self.debug.labels);
            // The section symbols' aux entries count the line numbers now there.
            for i in 0..nsect {
                let n = coff.sections[i].lines.len().min(u16::MAX as usize) as u16;
                if let Some(c40_loader::coff::Aux::Section { nlnno, .. }) = coff.symbols[first_sect_sym + i].aux.first_mut() {
                    *nlnno = n;
                }
            }
        }
        let idx = coff.symbol_file_indices();
        let undef_pos: HashMap<usize, usize> = gundef.iter().enumerate().map(|(p, &id)| (id, p)).collect();
        let mut per_sect_counter = vec![0usize; nsect];
        for (sect, _vaddr, _kind, base) in &self.relocs {
            let symndx = match base {
                Base::Sect(s) => idx[first_sect_sym + *s],
                Base::Ext(id) => match undef_pos.get(id).copied() {
                    Some(p) => idx[undef_start + p],
                    None => 0,
                },
            };
            let k = per_sect_counter[*sect];
            coff.sections[*sect].relocs[k].symndx = symndx as i32;
            per_sect_counter[*sect] += 1;
        }
        Some(coff)
    }
}
