//! Line numbers and symbolic-debug aux entries through the link: each input section's
//! line-number entries go to its output section with the piece's address added, an
//! entry 0 (a function) naming the function symbol's index in the output; the aux
//! entries that hold symbol indices (a function's `x_endndx`, an `.eos`'s `x_tagndx`) are
//! moved the same way, and so are a tag's `x_endndx` and the `x_tagndx` of a symbol or
//! member of struct/union type (`c40_loader::coff::tags`) (COFF layout:
//! `c40_loader::coff::lines`).

use std::collections::HashMap;

use c40_loader::coff::{Aux, Coff, LineNumber, StorageClass};

use super::{OSec, Obj, Src};

pub(super) fn debug_lines(
    c: &mut Coff,
    objs: &[Obj],
    osecs: &[OSec],
    piece_of: &HashMap<(usize, usize), (usize, u64)>,
    out_pos: &HashMap<(usize, u32), usize>,
) {
    let has_lines = objs.iter().any(|o| o.coff.sections.iter().any(|s| !s.lines.is_empty()));
    let has_debug = objs.iter().any(|o| o.coff.symbols.iter().any(|s| s.class == StorageClass::C_FCN || s.class == StorageClass::C_EOS));
    if !has_lines && !has_debug {
        return;
    }
    let idx = c.symbol_file_indices();
    let total: u32 = c.symbols.iter().map(|s| s.entries() as u32).sum();
    // Input file index of object `oi` → output file index (the next kept symbol when the
    // one named was dropped).
    let map = |oi: usize, i: u32| -> Option<u32> { out_pos.get(&(oi, i)).map(|&p| idx[p]) };
    for (i, os) in osecs.iter().enumerate() {
        let mut lines = Vec::new();
        for p in &os.pieces {
            let Src::Input(oi, si) = p.src else { continue };
            let Some(in_sec) = objs[oi].coff.sections.get(si) else { continue };
            let Some(&(_, base)) = piece_of.get(&(oi, si)) else { continue };
            let mut keep = false;
            for l in &in_sec.lines {
                if l.line == 0 {
                    keep = match map(oi, l.addr) {
                        Some(f) => {
                            lines.push(LineNumber { addr: f, line: 0 });
                            true
                        }
                        None => false,
                    };
                } else if keep {
                    let a = base as i64 + (l.addr as i64 - in_sec.vaddr as i64);
                    lines.push(LineNumber { addr: a as u32, line: l.line });
                }
            }
        }
        if let Some(s) = c.sections.get_mut(i) {
            s.lines = lines;
        }
    }
    // Aux entries holding symbol indices: recompute them from the output's own order.
    let n = c.symbols.len();
    // Output position → the object it came from.
    let origin: HashMap<usize, usize> = out_pos.iter().map(|(&(oi, _), &p)| (p, oi)).collect();
    for p in 0..n {
        let is_fn = c.symbols.get(p + 1).is_some_and(|b| b.name == ".bf" && b.class == StorageClass::C_FCN);
        if is_fn {
            let end = (p + 1..n).find(|&q| c.symbols[q].name == ".ef").map_or(total, |q| idx.get(q + 1).copied().unwrap_or(total));
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                b[12..16].copy_from_slice(&end.to_le_bytes());
            }
        }
        tag_aux(c, p, &idx, total, origin.get(&p).and_then(|&oi| map_aux(oi, c, p, &map)));
        if c.symbols[p].class == StorageClass::C_EOS {
            let tag = (0..p).rev().find(|&q| matches!(c.symbols[q].class.0, 10 | 12 | 15)).map_or(0, |q| idx[q]);
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                b[0..4].copy_from_slice(&tag.to_le_bytes());
            }
        }
    }
}

/// The output index of the tag that symbol `p` (of object `oi`) names in its aux
/// `x_tagndx`, when it is of struct/union type and names one.
fn map_aux(oi: usize, c: &Coff, p: usize, map: &dyn Fn(usize, u32) -> Option<u32>) -> Option<u32> {
    let s = &c.symbols[p];
    if !matches!(s.typ & 0xF, 8 | 9) || matches!(s.class.0, 10 | 12 | 15) || s.class == StorageClass::C_EOS {
        return None;
    }
    let Some(Aux::Raw(b)) = s.aux.first() else { return None };
    let old = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    (old != 0).then(|| map(oi, old).unwrap_or(0))
}

/// A tag's `x_endndx` (the entry after its `.eos`), or a struct/union symbol's or
/// member's `x_tagndx` (`moved`: its tag's output index).
fn tag_aux(c: &mut Coff, p: usize, idx: &[u32], total: u32, moved: Option<u32>) {
    let n = c.symbols.len();
    let (at, v) = if matches!(c.symbols[p].class.0, 10 | 12 | 15) {
        let end = (p + 1..n).find(|&q| c.symbols[q].class == StorageClass::C_EOS).map_or(total, |q| idx.get(q + 1).copied().unwrap_or(total));
        (12, end)
    } else if let Some(t) = moved {
        (0, t)
    } else {
        return;
    };
    if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }
}
