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
    let mut origin: Vec<Option<usize>> = vec![None; n];
    for (&(oi, _), &p) in out_pos {
        if let Some(o) = origin.get_mut(p) {
            *o = Some(oi);
        }
    }
    for p in 0..n {
        let is_fn = c.symbols.get(p + 1).is_some_and(|b| b.name == ".bf" && b.class == StorageClass::C_FCN);
        if is_fn {
            let end = (p + 1..n).find(|&q| c.symbols[q].name == ".ef").map_or(total, |q| idx.get(q + 1).copied().unwrap_or(total));
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                b[12..16].copy_from_slice(&end.to_le_bytes());
            }
        }
        if matches!(c.symbols[p].class.0, 10 | 12 | 15) {
            let end = (p + 1..n).find(|&q| c.symbols[q].class == StorageClass::C_EOS).map_or(total, |q| idx.get(q + 1).copied().unwrap_or(total));
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                b[12..16].copy_from_slice(&end.to_le_bytes());
            }
        } else if matches!(c.symbols[p].typ & 0xF, 8 | 9) && c.symbols[p].class != StorageClass::C_EOS {
            let Some(oi) = origin[p] else { continue };
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                let old = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                if old != 0 {
                    b[0..4].copy_from_slice(&map(oi, old).unwrap_or(0).to_le_bytes());
                }
            }
        }
        if c.symbols[p].class == StorageClass::C_EOS {
            let tag = (0..p).rev().find(|&q| matches!(c.symbols[q].class.0, 10 | 12 | 15)).map_or(0, |q| idx[q]);
            if let Some(Aux::Raw(b)) = c.symbols[p].aux.first_mut() {
                b[0..4].copy_from_slice(&tag.to_le_bytes());
            }
        }
    }
}
