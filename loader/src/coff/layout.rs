//! The shape of a struct/union object from the COFF structure records ([`super::tags`]):
//! its members by name with word offsets, nested records and arrays with their element
//! counts, so that a debugger finds `state.a.x` or `pts[1].y` and, when a member is not
//! there, names the tag that lacks it. Offsets in the records are in bits (TI's `.member`
//! value, SPRU035 "symbolic debugging directives"); every C4x object is whole words, so a
//! member's word offset is its bit offset / 32.

use std::collections::HashMap;
use std::sync::Arc;

use super::tags::{aux_desc, basic, inner, outer, tag_at, tag_members, Field, MAX_FIELDS, MAX_VISITS};
use super::{Coff, StorageClass};

/// What an object is: a scalar word (of COFF type `typ`), an array, or a struct/union.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layout {
    Scalar { typ: u16 },
    /// `count` elements, `step` words apart.
    Array { elem: Arc<Layout>, count: u32, step: u32 },
    /// A struct or union by its tag's name (C's, without the leading `_`; anonymous types
    /// are the compiler's `.fakeN`).
    Record { tag: String, union: bool, words: u32, members: Vec<Member> },
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Member {
    pub name: String,
    /// Words from the start of the record.
    pub offset: u32,
    pub layout: Arc<Layout>,
}

/// One step of a member path: `.name` or `[index]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Step {
    Member(String),
    Index(i64),
}

/// Deepest nesting of records and arrays (a malformed file's tag may name itself).
const MAX_DEPTH: u32 = 16;

/// The layout of the object `coff.symbols[pos]` describes, if its type is a struct or
/// union (or an array of them) whose tag its aux entry names.
pub fn layout(coff: &Coff, pos: usize) -> Option<Layout> {
    let s = coff.symbols.get(pos)?;
    if !matches!(basic(s.typ), 8 | 9) || outer(s.typ) == 1 {
        return None;
    }
    let at: HashMap<u32, usize> = coff.symbol_file_indices().iter().enumerate().map(|(p, &i)| (i, p)).collect();
    let (tag, size, dims) = aux_desc(s)?;
    let tag = tag_at(coff, &at, tag)?;
    let mut b = Builder { coff, at: &at, done: HashMap::new() };
    Some(b.object(s.typ, Some(tag), u32::from(size), &dims, 0))
}

struct Builder<'a> {
    coff: &'a Coff,
    at: &'a HashMap<u32, usize>,
    /// Records already built, by tag position (`None` while one is being built: a tag
    /// that contains itself is cut there).
    done: HashMap<usize, Option<Arc<Layout>>>,
}

impl Builder<'_> {
    fn object(&mut self, typ: u16, tag: Option<usize>, size_bits: u32, dims: &[u16; 4], depth: u32) -> Layout {
        let scalar = Layout::Scalar { typ };
        if depth > MAX_DEPTH {
            return scalar;
        }
        if outer(typ) == 3 {
            let elem_bits = match (dims[1], tag) {
                (0, Some(t)) => tag_members(self.coff, t).1,
                (0, None) => 32,
                _ => size_bits / u32::from(dims[0]).max(1),
            };
            let step = (elem_bits / 32).max(1);
            let count = match dims[0] {
                0 => size_bits / 32 / step,
                d => u32::from(d),
            };
            let rest = [dims[1], dims[2], dims[3], 0];
            let elem = Arc::new(self.object(inner(typ), tag, elem_bits, &rest, depth + 1));
            return Layout::Array { elem, count, step };
        }
        match tag {
            Some(t) if matches!(basic(typ), 8 | 9) && outer(typ) != 1 => match self.record(t, depth) {
                Some(r) => (*r).clone(),
                None => scalar,
            },
            _ => scalar,
        }
    }

    fn record(&mut self, t: usize, depth: u32) -> Option<Arc<Layout>> {
        if let Some(r) = self.done.get(&t) {
            return r.clone();
        }
        self.done.insert(t, None);
        let (syms, bits) = tag_members(self.coff, t);
        let descs: Vec<_> = syms.iter().map(|m| (m.name.clone(), m.value, m.typ, aux_desc(m))).collect();
        let mut members = Vec::new();
        for (name, value, typ, desc) in descs {
            let sub = desc.filter(|_| matches!(basic(typ), 8 | 9) && outer(typ) != 1).and_then(|d| tag_at(self.coff, self.at, d.0));
            let bits = desc.map_or(32, |d| u32::from(d.1));
            let dims = desc.map_or([0; 4], |d| d.2);
            let layout = Arc::new(self.object(typ, sub, bits, &dims, depth + 1));
            members.push(Member { name: c_name(&name).to_string(), offset: value / 32, layout });
        }
        let s = &self.coff.symbols[t];
        let r = Arc::new(Layout::Record { tag: c_name(&s.name).to_string(), union: s.class == StorageClass::C_UNTAG, words: bits / 32, members });
        self.done.insert(t, Some(r.clone()));
        Some(r)
    }
}

fn c_name(n: &str) -> &str {
    n.strip_prefix('_').unwrap_or(n)
}

impl Layout {
    /// `struct pt`, `union num`, `an array of 3`, `a scalar`: what a message calls it.
    pub fn kind(&self) -> String {
        match self {
            Layout::Record { tag, union: false, .. } => format!("struct {tag}"),
            Layout::Record { tag, union: true, .. } => format!("union {tag}"),
            Layout::Array { count, .. } => format!("an array of {count}"),
            Layout::Scalar { .. } => "a scalar".into(),
        }
    }

    /// Follow `steps` from this object (named `shown` in messages): the word offset and
    /// layout of what they reach, or a message naming the member and the tag, or the
    /// index and the bounds.
    pub fn find(&self, shown: &str, steps: &[Step]) -> Result<(u32, &Layout), String> {
        let mut at = self;
        let mut off = 0u32;
        let mut path = shown.to_string();
        for s in steps {
            match (s, at) {
                (Step::Member(n), Layout::Record { members, .. }) => {
                    let Some(m) = members.iter().find(|m| m.name == *n || m.name == c_name(n)) else {
                        return Err(format!("`{path}` ({}) has no member `{n}`", at.kind()));
                    };
                    off = off.wrapping_add(m.offset);
                    at = &m.layout;
                    path = format!("{path}.{n}");
                }
                (Step::Index(k), Layout::Array { elem, count, step }) => {
                    if *k < 0 || *k >= i64::from(*count) {
                        return Err(format!("`{path}[{k}]`: index out of bounds (`{path}` has {count} elements, 0 to {})", count.saturating_sub(1)));
                    }
                    off = off.wrapping_add((*k as u32).wrapping_mul(*step));
                    at = elem;
                    path = format!("{path}[{k}]");
                }
                (Step::Member(n), _) => return Err(format!("`{path}` is {}: it has no member `{n}`", at.kind())),
                (Step::Index(k), _) => return Err(format!("`{path}` is {}: it has no element [{k}]", at.kind())),
            }
        }
        Ok((off, at))
    }

    /// Words the object takes.
    pub fn words(&self) -> u32 {
        match self {
            Layout::Scalar { .. } => 1,
            Layout::Array { count, step, .. } => count.saturating_mul(*step),
            Layout::Record { words, .. } => *words,
        }
    }

    /// The object's scalar fields (a run of scalars in an array kept together), with paths
    /// from it (`x`, `a.y`, `[1].x`, `w` of 3 words) as [`super::struct_fields`] gives them;
    /// at most [`MAX_FIELDS`].
    pub fn fields(&self) -> Vec<Field> {
        let mut out = Vec::new();
        let mut budget = MAX_VISITS;
        self.flatten(String::new(), 0, &mut out, &mut budget);
        out
    }

    /// `budget`: nodes left to visit, so that a malformed file's array of 65535⁴ empty
    /// structs ends (it adds no fields to stop at).
    fn flatten(&self, path: String, off: u32, out: &mut Vec<Field>, budget: &mut u32) {
        if out.len() >= MAX_FIELDS || *budget == 0 {
            return;
        }
        *budget -= 1;
        match self {
            Layout::Scalar { typ } => out.push(Field { path, offset: off, typ: *typ, count: 1 }),
            Layout::Array { .. } if self.scalar_type().is_some() => {
                let typ = self.scalar_type().unwrap_or(0);
                out.push(Field { path, offset: off, typ, count: self.words() });
            }
            Layout::Array { elem, count, step } => {
                for k in 0..*count {
                    if out.len() >= MAX_FIELDS {
                        return;
                    }
                    if *budget == 0 {
                        return;
                    }
                    elem.flatten(format!("{path}[{k}]"), off.wrapping_add(k.wrapping_mul(*step)), out, budget);
                }
            }
            Layout::Record { members, .. } => {
                for m in members {
                    let p = if path.is_empty() { m.name.clone() } else { format!("{path}.{}", m.name) };
                    m.layout.flatten(p, off.wrapping_add(m.offset), out, budget);
                }
            }
        }
    }

    /// The element type of an array of scalars (any number of dimensions).
    pub fn scalar_type(&self) -> Option<u16> {
        match self {
            Layout::Scalar { typ } => Some(*typ),
            Layout::Array { elem, .. } => elem.scalar_type(),
            Layout::Record { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coff::{Aux, Symbol, N_DEBUG};

    /// An aux entry: tag index, size (bits), dimensions (SysV layout, as `aux_desc` reads).
    fn aux(tag: u32, size: u16, dims: [u16; 4]) -> Aux {
        let mut b = [0u8; 18];
        b[0..4].copy_from_slice(&tag.to_le_bytes());
        b[6..8].copy_from_slice(&size.to_le_bytes());
        for (k, d) in dims.iter().enumerate() {
            b[8 + 2 * k..10 + 2 * k].copy_from_slice(&d.to_le_bytes());
        }
        Aux::Raw(b)
    }

    fn sym(name: &str, value: u32, typ: u16, class: StorageClass, a: Aux) -> Symbol {
        let mut s = Symbol::new(name, value, N_DEBUG, class);
        s.typ = typ;
        s.aux = vec![a];
        s
    }

    /// Every symbol has one aux entry, so symbol k is at file index 2k.
    fn coff(symbols: Vec<Symbol>) -> Coff {
        Coff { symbols, ..Coff::new_object() }
    }

    #[test]
    fn members_by_path_with_word_offsets() {
        // struct pt { float x; int y; } (64 bits); struct box { int k; struct pt p[2]; }
        let c = coff(vec![
            sym("_pt", 0, 8, StorageClass::C_STRTAG, aux(0, 64, [0; 4])),
            sym("_x", 0, 6, StorageClass::C_MOS, aux(0, 32, [0; 4])),
            sym("_y", 32, 4, StorageClass::C_MOS, aux(0, 32, [0; 4])),
            sym(".eos", 64, 0, StorageClass::C_EOS, aux(0, 64, [0; 4])),
            sym("_box", 0, 8, StorageClass::C_STRTAG, aux(0, 160, [0; 4])),
            sym("_k", 0, 4, StorageClass::C_MOS, aux(0, 32, [0; 4])),
            sym("_p", 32, 8 | (3 << 4), StorageClass::C_MOS, aux(0, 128, [2, 0, 0, 0])),
            sym(".eos", 160, 0, StorageClass::C_EOS, aux(8, 160, [0; 4])),
            sym("_b", 0, 8, StorageClass::C_EXT, aux(8, 160, [0; 4])),
        ]);
        let l = layout(&c, 8).expect("a struct");
        let step = |s: &str| Step::Member(s.to_string());
        let (off, m) = l.find("b", &[step("p"), Step::Index(1), step("y")]).unwrap();
        assert_eq!((off, m), (1 + 2 + 1, &Layout::Scalar { typ: 4 }));
        assert_eq!(l.find("b", &[step("q")]).unwrap_err(), "`b` (struct box) has no member `q`");
        assert!(l.find("b", &[step("p"), Step::Index(2)]).unwrap_err().contains("out of bounds"));
        let paths: Vec<(String, u32)> = l.fields().into_iter().map(|f| (f.path, f.offset)).collect();
        let want = [("k", 0), ("p[0].x", 1), ("p[0].y", 2), ("p[1].x", 3), ("p[1].y", 4)];
        assert_eq!(paths, want.map(|(p, o)| (p.to_string(), o)));
    }

    #[test]
    fn malformed_records_end() {
        // a tag whose member is the tag itself, and an array of 65535⁴ of an empty struct
        let c = coff(vec![
            sym("_t", 0, 8, StorageClass::C_STRTAG, aux(0, 64, [0; 4])),
            sym("_me", 0, 8, StorageClass::C_MOS, aux(0, 64, [0; 4])),
            sym(".eos", 64, 0, StorageClass::C_EOS, aux(0, 64, [0; 4])),
            sym("_e", 0, 8, StorageClass::C_STRTAG, aux(0, 0, [0; 4])),
            sym(".eos", 0, 0, StorageClass::C_EOS, aux(6, 0, [0; 4])),
            sym("_s", 0, 8, StorageClass::C_EXT, aux(0, 64, [0; 4])),
            sym("_big", 0, 8 | (3 << 4) | (3 << 6) | (3 << 8) | (3 << 10), StorageClass::C_EXT, aux(6, 0xFFFF, [0xFFFF; 4])),
        ]);
        let s = layout(&c, 5).expect("a struct");
        assert_eq!(s.fields().len(), 1);
        let big = layout(&c, 6).expect("an array");
        assert!(big.fields().is_empty());
        // `exec --dump`'s flattening (tags.rs) ends on the same records (the self-naming
        // tag at its depth limit, the huge array at its visit budget).
        assert!(crate::coff::struct_fields(&c, 5).is_some());
        assert_eq!(crate::coff::struct_fields(&c, 6), Some(Vec::new()));
    }
}
