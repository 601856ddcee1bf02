//! C source lines of TI-compiled code: the COFF line-number entries of each section, the
//! function symbols they name and the `.bf` symbols that give each function's first line.
//!
//! TI's symbolic-debug convention (what `cl30 -g` emits and the assembler turns into COFF):
//! `.func L` opens a function whose first C line is `L` (the `.bf` symbol's aux `x_lnno`),
//! `.line n` marks the code of the function's n-th line counting from that one (`n = 1`
//! is line `L`), so the C line of a line entry is `L + n − 1`. A section's line entries
//! are grouped by function: an entry with line 0 holds the symbol-table index of the
//! function symbol, the entries after it (line ≥ 1) a word address and its `n`. The C
//! file is the name of the last `.file` (C_FILE) symbol before the function symbol.

use super::{Aux, ByteOrder, Coff, StorageClass, Symbol};

/// One C line's code: it starts at word `addr`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct CLine {
    pub addr: u32,
    /// The C source file (`.file`), or the function's name when no file is named.
    pub file: String,
    /// The absolute C line number.
    pub line: u32,
    /// The function the line belongs to.
    pub func: String,
}

/// `x_lnno` (bytes 4..6) of a raw aux entry: the line of a `.bf`/`.ef`/`.bb`/`.eb` symbol.
pub fn aux_lnno(sym: &Symbol, order: ByteOrder) -> Option<u16> {
    match sym.aux.first() {
        Some(Aux::Raw(b)) => Some(order.u16([b[4], b[5]])),
        _ => None,
    }
}

/// A raw aux entry holding `x_tagndx` (bytes 0..4), `x_lnno` (4..6) and `x_size` (6..8),
/// little-endian as the writer stores raw aux entries of objects it builds.
pub fn lnno_aux(tagndx: u32, lnno: u16, size: u16) -> Aux {
    let mut b = [0u8; 18];
    b[0..4].copy_from_slice(&tagndx.to_le_bytes());
    b[4..6].copy_from_slice(&lnno.to_le_bytes());
    b[6..8].copy_from_slice(&size.to_le_bytes());
    Aux::Raw(b)
}

/// Every C line of `coff` (sorted by address). Line entries whose function symbol is
/// missing are skipped; a function without a `.bf` counts its lines from 1.
pub fn line_table(coff: &Coff) -> Vec<CLine> {
    let order = coff.header.byte_order;
    // File index → position in `coff.symbols`, and the C file in force at each position.
    let idx = coff.symbol_file_indices();
    let mut by_index = std::collections::HashMap::with_capacity(idx.len());
    for (p, &i) in idx.iter().enumerate() {
        by_index.insert(i, p);
    }
    let mut file_at = Vec::with_capacity(coff.symbols.len());
    let mut cur: Option<String> = None;
    for s in &coff.symbols {
        if s.class == StorageClass::C_FILE {
            cur = s.file_name().map(str::to_string).or_else(|| cur.clone());
        }
        file_at.push(cur.clone());
    }
    let mut out = Vec::new();
    for sec in &coff.sections {
        let mut func: Option<(String, String, u32)> = None;
        for l in &sec.lines {
            if l.line == 0 {
                func = by_index.get(&l.addr).map(|&p| {
                    let s = &coff.symbols[p];
                    let base = coff
                        .symbols
                        .get(p + 1)
                        .filter(|b| b.name == ".bf" && b.class == StorageClass::C_FCN)
                        .and_then(|b| aux_lnno(b, order))
                        .map_or(1, u32::from);
                    let file = file_at[p].clone().unwrap_or_else(|| s.name.clone());
                    (s.name.clone(), file, base)
                });
                continue;
            }
            let Some((name, file, base)) = &func else { continue };
            out.push(CLine { addr: l.addr, file: file.clone(), line: base + l.line as u32 - 1, func: name.clone() });
        }
    }
    out.sort();
    out
}
