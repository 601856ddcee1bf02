//! The output: the executable's symbol table (each file's `.file` entry and locals, then the
//! globals once, then the linker-defined symbols, as the module doc of [`super`] states), and
//! the map's view of the output sections and memory ranges.

use super::contents::SymFinal;
use super::layout::{Range, Space};
use super::resolve::Obj;
use super::sections::OSec;
use super::{Global, MemUse, OutSection, Piece};
use c40_loader::coff::{Coff, StorageClass, Symbol};
use std::collections::HashMap;

/// Write the symbols into `c`; returns where each input symbol that line numbers or debug aux
/// entries refer to went: (object, input file index) → position in `c.symbols`.
pub(super) fn symbols(
    c: &mut Coff,
    objs: &[Obj],
    defs: &HashMap<String, (usize, usize)>,
    globals: &[Global],
    linker_syms: &[Global],
    sym_final: &SymFinal,
) -> HashMap<(usize, u32), usize> {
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
    for g in globals.iter().chain(linker_syms) {
        if g.name.starts_with('.') && g.origin == "*linker*" {
            continue; // `.text` etc. are the section symbols
        }
        if placed_globals.contains(&g.name) && g.origin != "*linker*" {
            continue; // written with its debug entries
        }
        let mut s = Symbol::new(g.name.clone(), g.value, g.section, StorageClass::C_EXT);
        if let Some(&(oi, si)) = defs.get(&g.name) {
            let d = &objs[oi].coff.symbols[si];
            s.typ = d.typ;
            // A struct/union object keeps the aux entry naming its tag (debug::debug_lines
            // moves the index).
            if matches!(d.typ & 0xF, 8 | 9) && g.origin != "*linker*" {
                s.aux = d.aux.clone();
                out_pos.insert((oi, objs[oi].coff.symbol_file_indices()[si]), c.symbols.len());
            }
        }
        c.symbols.push(s);
    }
    out_pos
}

/// The output sections as the map lists them.
pub(super) fn out_sections(osecs: &[OSec]) -> Vec<OutSection> {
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
    sections
}

/// Each memory range with its use.
pub(super) fn memory_use(ranges: &[Range], space: &Space) -> Vec<MemUse> {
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
    memory
}
