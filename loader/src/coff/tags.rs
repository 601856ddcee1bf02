//! Structure tags of the symbolic-debug records (TI's `.stag`/`.utag` … `.member` … `.eos`,
//! reference `c4x-toolchain-and-board.md` §1.7): a C_STRTAG 10 / C_UNTAG 12 symbol, its
//! members C_MOS 8 / C_MOU 11 (value = offset in **bits**, aux `x_size` in bits, a struct
//! member's aux `x_tagndx` naming its own tag, an array's `x_dimen`), then C_EOS 102. A
//! symbol of struct/union type names its tag in its aux `x_tagndx` (SysV layout: tag index
//! bytes 0..4, `x_size` 6..8, `x_dimen` 8..16).
//!
//! [`struct_fields`] flattens an object of such a type into its scalar (and scalar-array)
//! fields with word offsets, for `exec --dump` and the debugger.

use std::cell::Cell;
use std::collections::HashMap;

use super::{Aux, Coff, StorageClass, Symbol};

/// One field of a struct/union object: `x`, `a.x`, `pts[1].y`; `count` words of `typ`
/// (an array of scalars keeps its elements together).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    pub path: String,
    /// Words from the start of the object.
    pub offset: u32,
    /// The COFF type of one element (an array's derivation removed).
    pub typ: u16,
    pub count: u32,
}

/// Most fields one object is flattened into (an array of many structs is cut there).
pub const MAX_FIELDS: usize = 4096;
const MAX_DEPTH: u32 = 16;
/// Most nodes one flattening visits, so that a malformed file's array of 65535⁴ empty
/// structs (no fields to fill [`MAX_FIELDS`]) ends.
pub(super) const MAX_VISITS: u32 = 1 << 20;

/// The bits of a symbol's first aux entry as a tag index, size and dimensions.
pub(super) fn aux_desc(s: &Symbol) -> Option<(u32, u16, [u16; 4])> {
    let Some(Aux::Raw(b)) = s.aux.first() else { return None };
    let tag = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let size = u16::from_le_bytes([b[6], b[7]]);
    let mut dims = [0u16; 4];
    for (k, d) in dims.iter_mut().enumerate() {
        *d = u16::from_le_bytes([b[8 + 2 * k], b[9 + 2 * k]]);
    }
    Some((tag, size, dims))
}

/// Is `typ` (with its derivations) a struct or union, or an array of them?
pub(super) fn basic(typ: u16) -> u16 {
    typ & 0xF
}
pub(super) fn outer(typ: u16) -> u16 {
    (typ >> 4) & 3
}
/// `typ` with its outermost derivation removed (COFF keeps the outermost in bits 4–5).
pub(super) fn inner(typ: u16) -> u16 {
    (typ & 0xF) | ((typ >> 2) & !0xF)
}

/// The fields of the object that `coff.symbols[pos]` describes, if its type is a struct or
/// union (or an array of one) whose tag its aux entry names; `None` otherwise.
pub fn struct_fields(coff: &Coff, pos: usize) -> Option<Vec<Field>> {
    let s = coff.symbols.get(pos)?;
    if !matches!(basic(s.typ), 8 | 9) || outer(s.typ) == 1 {
        return None;
    }
    let idx = coff.symbol_file_indices();
    let at: HashMap<u32, usize> = idx.iter().enumerate().map(|(p, &i)| (i, p)).collect();
    let (tag, size, dims) = aux_desc(s)?;
    let tag = tag_at(coff, &at, tag)?;
    let mut out = Vec::new();
    let w = Walk { coff, at: &at, budget: Cell::new(MAX_VISITS) };
    w.object(s.typ, tag, u32::from(size), &dims, String::new(), 0, &mut out, 0);
    Some(out)
}

/// The position of the tag at file index `i`, if a C_STRTAG/C_UNTAG entry is there.
pub(super) fn tag_at(coff: &Coff, at: &HashMap<u32, usize>, i: u32) -> Option<usize> {
    let p = *at.get(&i)?;
    matches!(coff.symbols[p].class, StorageClass::C_STRTAG | StorageClass::C_UNTAG).then_some(p)
}

/// The members of the tag at `tag` (up to its `.eos`) and its size in bits (the `.eos`
/// value; the aux `x_size` is only 16 bits).
pub fn tag_members(coff: &Coff, tag: usize) -> (Vec<&Symbol>, u32) {
    let mut v = Vec::new();
    for s in coff.symbols.iter().skip(tag + 1) {
        match s.class {
            StorageClass::C_MOS | StorageClass::C_MOU => v.push(s),
            StorageClass::C_EOS => return (v, s.value),
            _ => break,
        }
    }
    (v, 0)
}

struct Walk<'a> {
    coff: &'a Coff,
    at: &'a HashMap<u32, usize>,
    /// Nodes left to visit ([`MAX_VISITS`]).
    budget: Cell<u32>,
}

impl Walk<'_> {
    /// An object of type `typ` at word `off`: a struct/union (tag `tag`) or an array of
    /// them (`dims`, else `size_bits` over the tag's size).
    #[allow(clippy::too_many_arguments)]
    fn object(&self, typ: u16, tag: usize, size_bits: u32, dims: &[u16; 4], path: String, off: u32, out: &mut Vec<Field>, depth: u32) {
        if depth > MAX_DEPTH || out.len() >= MAX_FIELDS || self.budget.get() == 0 {
            return;
        }
        self.budget.set(self.budget.get() - 1);
        let (members, tag_bits) = tag_members(self.coff, tag);
        let elem_words = (tag_bits / 32).max(1);
        if outer(typ) == 3 {
            let n = match dims[0] {
                0 => size_bits / 32 / elem_words,
                d => u32::from(d),
            };
            let rest = [dims[1], dims[2], dims[3], 0];
            let elem_bits = if dims[1] != 0 { size_bits / n.max(1) } else { tag_bits };
            let step = (elem_bits / 32).max(1);
            for k in 0..n {
                if self.budget.get() == 0 {
                    return;
                }
                self.object(inner(typ), tag, elem_bits, &rest, format!("{path}[{k}]"), off.wrapping_add(k.wrapping_mul(step)), out, depth + 1);
            }
            return;
        }
        for m in members {
            if out.len() >= MAX_FIELDS {
                return;
            }
            let name = m.name.strip_prefix('_').unwrap_or(&m.name);
            let p = if path.is_empty() { name.to_string() } else { format!("{path}.{name}") };
            let moff = off.wrapping_add(m.value / 32);
            let desc = aux_desc(m);
            let bits = desc.map_or(32, |d| u32::from(d.1));
            let sub = desc.filter(|_| matches!(basic(m.typ), 8 | 9) && outer(m.typ) != 1).and_then(|d| tag_at(self.coff, self.at, d.0).map(|t| (t, d.2)));
            match sub {
                Some((t, dims)) => self.object(m.typ, t, bits, &dims, p, moff, out, depth + 1),
                None if outer(m.typ) == 3 => out.push(Field { path: p, offset: moff, typ: strip_arrays(m.typ), count: (bits / 32).max(1) }),
                None => out.push(Field { path: p, offset: moff, typ: m.typ, count: 1 }),
            }
        }
    }
}

/// The element type of a (multi-dimensional) array.
fn strip_arrays(mut typ: u16) -> u16 {
    while outer(typ) == 3 {
        typ = inner(typ);
    }
    typ
}
