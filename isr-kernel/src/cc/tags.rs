//! The structure records of TI's `cl30 -g` (TMS320C3x/C4x Assembly Language Tools,
//! "Symbolic Debugging Directives"; reference §1.7: offsets and sizes in bits) for every
//! struct/union type a global uses, directly, in an array, behind a pointer or as a member
//! of another such type:
//!
//! ```text
//!     .stag  _pt,64                  ; struct pt { float x; int y; }   (.utag for a union)
//!     .member _x,0,6,8,32            ; name, offset, type, C_MOS 8 (C_MOU 11), size
//!     .member _y,32,4,8,32
//!     .eos
//!     .stag  _box,160
//!     .member _a,0,8,8,64,_pt        ; a struct member names its tag
//!     .member _w,64,52,8,96,,3       ; an array member its dimensions (after an empty tag)
//!     .eos
//!     .sym   _b,_b,8,2,160,_box      ; the global names its tag the same way
//! ```
//!
//! A tag is `_` + the C tag, as TI writes it; an anonymous type (or a second type with the
//! tag of one already written, e.g. one declared in a block) is `.fakeN`. Members' types
//! come before the type that holds them; a type reached again through a pointer (a
//! self-referential list) is written once. Incomplete types have no members to write: a
//! pointer to one names no tag.

use std::collections::HashMap;
use std::rc::Rc;

use super::ir::{Global, Item, Program};
use super::types::{StructDef, Type, TK};

/// The records, and the tag of each type written (by definition).
#[derive(Default)]
pub struct Tags {
    pub lines: Vec<String>,
    names: HashMap<*const StructDef, String>,
    used: std::collections::HashSet<String>,
    fakes: u32,
}

impl Tags {
    /// The records for the globals of `prog` (`locals`: and for the parameters and
    /// automatic objects of its functions, which `-g` describes too).
    pub fn for_program(prog: &Program, locals: bool) -> Tags {
        let mut t = Tags::default();
        for it in &prog.items {
            match it {
                Item::Global(Global { ty: Some(ty), .. }) => t.visit(ty),
                Item::Func(f) if locals => {
                    for (_, _, ty) in &f.frame_objects {
                        t.visit(ty);
                    }
                }
                _ => {}
            }
        }
        t
    }

    /// `,TAG[,DIM…]` after a `.sym`'s size, for a type that involves a written struct or
    /// union; empty otherwise (so the scalar globals' `.sym` lines are as before).
    pub fn suffix(&self, ty: &Type) -> String {
        let (base, dims) = base_and_dims(ty);
        match base.struct_def().and_then(|d| self.names.get(&Rc::as_ptr(d))) {
            Some(t) if dims.is_empty() => format!(",{t}"),
            Some(t) => format!(",{t},{}", join(&dims)),
            None => String::new(),
        }
    }

    /// A member's fields after its size: as [`Tags::suffix`], and `,,DIM…` for an array
    /// of a type without a tag.
    fn member_suffix(&self, ty: &Type) -> String {
        let s = self.suffix(ty);
        let (_, dims) = base_and_dims(ty);
        if !s.is_empty() || dims.is_empty() {
            return s;
        }
        format!(",,{}", join(&dims))
    }

    fn visit(&mut self, ty: &Type) {
        let (base, _) = base_and_dims(ty);
        let Some(d) = base.struct_def() else { return };
        let key = Rc::as_ptr(d);
        if self.names.contains_key(&key) {
            return;
        }
        let Some(members) = d.members() else { return };
        let name = match &d.tag {
            Some(t) if !self.used.contains(&format!("_{t}")) => format!("_{t}"),
            _ => self.fake(),
        };
        self.used.insert(name.clone());
        // Named before the members are visited: a pointer back to this type finds it.
        self.names.insert(key, name.clone());
        for m in &members {
            self.visit(&m.ty);
        }
        let bits = 32 * d.size().unwrap_or(0);
        self.lines.push(format!("\t.{}\t{name},{bits}", if d.union { "utag" } else { "stag" }));
        let class = if d.union { 11 } else { 8 };
        for m in &members {
            let size = 32 * m.ty.size().unwrap_or(1);
            let rest = self.member_suffix(&m.ty);
            self.lines.push(format!("\t.member\t_{},{},{},{class},{size}{rest}", m.name, 32 * m.off, m.ty.coff_type()));
        }
        self.lines.push("\t.eos".into());
    }

    fn fake(&mut self) -> String {
        loop {
            let n = format!(".fake{}", self.fakes);
            self.fakes += 1;
            if !self.used.contains(&n) {
                return n;
            }
        }
    }
}

/// The type under the pointers and arrays, and the dimensions of the outermost arrays
/// (before any pointer), outermost first: `int a[4][101]` → (int, [4, 101]).
fn base_and_dims(ty: &Type) -> (&Type, Vec<u32>) {
    let mut dims = Vec::new();
    let mut t = ty;
    let mut arrays = true;
    loop {
        match &t.k {
            TK::Array(e, n) => {
                if arrays {
                    dims.push(n.unwrap_or(0));
                }
                t = e;
            }
            TK::Ptr(e) => {
                arrays = false;
                t = e;
            }
            _ => return (t, dims),
        }
    }
}

fn join(dims: &[u32]) -> String {
    dims.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
}
