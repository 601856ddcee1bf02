//! C types as TI's C40 compiler lays them out (reference `c4x-toolchain-and-board.md`
//! §3.1): every scalar is one 32-bit word — `char`, `short`, `int`, `long` (signed or
//! unsigned), pointers, and `float` = `double` = the C4x single format. `sizeof` counts
//! words, so `sizeof(char) == 1 == sizeof(long)`.
//!
//! A `struct` lays its members out in order, one word per scalar and `n` × the element's
//! size for an array, with no padding (every type is word-aligned); a `union` is as large
//! as its largest member, every member at offset 0 (reference §3.1: word granularity).
//!
//! Conversions (C89 §3.2.1): integer promotion keeps signed types signed and makes
//! unsigned ones `unsigned int` (all integers are the same width, so an `unsigned char`
//! does not fit in `int`); the usual arithmetic conversions give `float` if either operand
//! is floating, else `unsigned int` if either is unsigned, else `int`.

use std::cell::RefCell;
use std::fmt;
use std::rc::Rc;

pub use super::ast::IntKw;

#[derive(Clone, Debug, PartialEq)]
pub struct Type {
    pub k: TK,
    pub konst: bool,
    pub vol: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TK {
    Void,
    Int(IntKw, bool),
    /// `float` (false) or `double` (true): the same 32-bit format.
    Float(bool),
    Ptr(Box<Type>),
    /// Element type and length (`None` = incomplete, `int a[]`).
    Array(Box<Type>, Option<u32>),
    Func(Rc<FuncSig>),
    /// A `struct` or `union` (the same definition for every use of its tag).
    Struct(Rc<StructDef>),
}

/// Largest object, in words (the arrays' limit too).
pub const MAX_WORDS: u64 = 0x0100_0000;

/// A struct or union type (C89 §3.5.2.1); incomplete until its member list is seen.
/// Two uses are the same type exactly when they share the definition, so equality is
/// identity (which also keeps comparisons of self-referential structs finite).
pub struct StructDef {
    pub tag: Option<String>,
    pub union: bool,
    members: RefCell<Option<Vec<Member>>>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Member {
    pub name: String,
    pub ty: Type,
    /// Word offset from the start of the object (0 for every member of a union).
    pub off: u32,
}

impl StructDef {
    pub fn new(tag: Option<String>, union: bool) -> Rc<StructDef> {
        Rc::new(StructDef { tag, union, members: RefCell::new(None) })
    }
    /// Complete the type with its members (each of known size), laying them out.
    pub fn complete(&self, members: Vec<(String, Type)>) {
        let mut off = 0u32;
        let mut v = Vec::new();
        for (name, ty) in members {
            let size = ty.size().unwrap_or(1);
            v.push(Member { name, ty, off: if self.union { 0 } else { off } });
            off = off.saturating_add(size);
        }
        *self.members.borrow_mut() = Some(v);
    }
    pub fn is_complete(&self) -> bool {
        self.members.borrow().is_some()
    }
    pub fn members(&self) -> Option<Vec<Member>> {
        self.members.borrow().clone()
    }
    pub fn member(&self, name: &str) -> Option<Member> {
        self.members.borrow().as_ref()?.iter().find(|m| m.name == name).cloned()
    }
    /// Size in words: the sum of the members' (struct) or the largest (union).
    pub fn size(&self) -> Option<u32> {
        let b = self.members.borrow();
        let mut n = 0u32;
        for m in b.as_ref()? {
            let s = m.ty.size()?;
            n = if self.union { n.max(s) } else { n.checked_add(s)? };
        }
        Some(n)
    }
    /// `struct TAG` / `union TAG` / `struct <anonymous>`.
    pub fn name(&self) -> String {
        let kw = if self.union { "union" } else { "struct" };
        match &self.tag {
            Some(t) => format!("{kw} {t}"),
            None => format!("{kw} <anonymous>"),
        }
    }
}

impl PartialEq for StructDef {
    fn eq(&self, o: &StructDef) -> bool {
        std::ptr::eq(self, o)
    }
}

impl fmt::Debug for StructDef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.name())
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct FuncSig {
    pub ret: Type,
    /// `None` = no prototype (`int f()`).
    pub params: Option<Vec<Type>>,
    pub variadic: bool,
}

impl Type {
    pub fn new(k: TK) -> Type {
        Type { k, konst: false, vol: false }
    }
    pub fn int() -> Type {
        Type::new(TK::Int(IntKw::Int, true))
    }
    pub fn uint() -> Type {
        Type::new(TK::Int(IntKw::Int, false))
    }
    pub fn float() -> Type {
        Type::new(TK::Float(false))
    }
    pub fn void() -> Type {
        Type::new(TK::Void)
    }
    pub fn ptr(to: Type) -> Type {
        Type::new(TK::Ptr(Box::new(to)))
    }
    pub fn unqual(&self) -> Type {
        Type { k: self.k.clone(), konst: false, vol: false }
    }
    pub fn is_void(&self) -> bool {
        matches!(self.k, TK::Void)
    }
    pub fn is_int(&self) -> bool {
        matches!(self.k, TK::Int(..))
    }
    pub fn is_float(&self) -> bool {
        matches!(self.k, TK::Float(_))
    }
    pub fn is_arith(&self) -> bool {
        self.is_int() || self.is_float()
    }
    pub fn is_ptr(&self) -> bool {
        matches!(self.k, TK::Ptr(_))
    }
    pub fn is_scalar(&self) -> bool {
        self.is_arith() || self.is_ptr()
    }
    pub fn is_array(&self) -> bool {
        matches!(self.k, TK::Array(..))
    }
    pub fn is_func(&self) -> bool {
        matches!(self.k, TK::Func(_))
    }
    pub fn is_struct(&self) -> bool {
        matches!(self.k, TK::Struct(_))
    }
    pub fn struct_def(&self) -> Option<&Rc<StructDef>> {
        match &self.k {
            TK::Struct(d) => Some(d),
            _ => None,
        }
    }
    pub fn is_unsigned(&self) -> bool {
        matches!(self.k, TK::Int(_, false)) || self.is_ptr()
    }
    pub fn pointee(&self) -> Option<&Type> {
        match &self.k {
            TK::Ptr(t) => Some(t),
            TK::Array(t, _) => Some(t),
            _ => None,
        }
    }
    pub fn func(&self) -> Option<&Rc<FuncSig>> {
        match &self.k {
            TK::Func(f) => Some(f),
            TK::Ptr(t) => match &t.k {
                TK::Func(f) => Some(f),
                _ => None,
            },
            _ => None,
        }
    }
    /// The COFF `n_type` of an object of this type (reference: c4x-toolchain-and-board.md,
    /// the symbol entry): the basic type in bits 0–3 (CHAR 2, SHORT 3, INT 4, LONG 5, FLOAT 6,
    /// DOUBLE 7, STRUCT 8, UNION 9, UCHAR 12 … ULONG 15, VOID 1) and the derivations above it in 2-bit groups,
    /// the outermost first (DT_PTR 1, DT_FCN 2, DT_ARY 3): `float W[3]` is 0x36. What
    /// `cl30 -g` writes in its `.sym` lines; `--set` and the debugger read it.
    pub fn coff_type(&self) -> u16 {
        let (basic, derived) = self.coff_parts();
        basic | derived << 4
    }
    /// (basic type, derivation groups) of [`Type::coff_type`]; COFF has room for six
    /// derivations, the innermost beyond them are dropped.
    fn coff_parts(&self) -> (u16, u16) {
        let derive = |d: u16, inner: &Type| {
            let (b, rest) = inner.coff_parts();
            (b, (d | rest << 2) & 0xFFF)
        };
        match &self.k {
            TK::Void => (1, 0),
            TK::Int(k, signed) => {
                let b = match k {
                    IntKw::Char => 2,
                    IntKw::Short => 3,
                    IntKw::Int => 4,
                    IntKw::Long => 5,
                };
                (if *signed { b } else { b + 10 }, 0)
            }
            TK::Float(double) => (if *double { 7 } else { 6 }, 0),
            TK::Struct(d) => (if d.union { 9 } else { 8 }, 0),
            TK::Ptr(t) => derive(1, t),
            TK::Func(f) => derive(2, &f.ret),
            TK::Array(t, _) => derive(3, t),
        }
    }
    /// Size in words; `None` for void, functions, incomplete arrays and incomplete
    /// structs/unions.
    pub fn size(&self) -> Option<u32> {
        match &self.k {
            TK::Void | TK::Func(_) => None,
            TK::Int(..) | TK::Float(_) | TK::Ptr(_) => Some(1),
            TK::Array(e, n) => e.size()?.checked_mul((*n)?),
            TK::Struct(d) => d.size(),
        }
    }
    /// Integer promotion / array and function decay: the type of the value an expression
    /// of this type gives.
    pub fn promoted(&self) -> Type {
        match &self.k {
            TK::Int(_, s) => Type::new(TK::Int(IntKw::Int, *s)),
            TK::Float(_) => Type::float(),
            TK::Array(e, _) => Type::ptr((**e).clone()),
            TK::Func(_) => Type::ptr(self.unqual()),
            _ => self.unqual(),
        }
    }
    /// Types compatible for redeclaration and pointer assignment (qualifiers of the
    /// outermost level ignored).
    pub fn compatible(&self, o: &Type) -> bool {
        match (&self.k, &o.k) {
            (TK::Void, TK::Void) => true,
            (TK::Int(a, s), TK::Int(b, t)) => a == b && s == t,
            (TK::Float(a), TK::Float(b)) => a == b,
            (TK::Struct(a), TK::Struct(b)) => Rc::ptr_eq(a, b),
            (TK::Ptr(a), TK::Ptr(b)) => a.compatible(b),
            (TK::Array(a, n), TK::Array(b, m)) => a.compatible(b) && (n.is_none() || m.is_none() || n == m),
            (TK::Func(f), TK::Func(g)) => {
                f.ret.compatible(&g.ret)
                    && match (&f.params, &g.params) {
                        (Some(p), Some(q)) => {
                            f.variadic == g.variadic && p.len() == q.len() && p.iter().zip(q).all(|(a, b)| a.unqual().compatible(&b.unqual()))
                        }
                        _ => true,
                    }
            }
            _ => false,
        }
    }
}

/// The usual arithmetic conversions of two arithmetic types.
pub fn arith_result(a: &Type, b: &Type) -> Type {
    if a.is_float() || b.is_float() {
        Type::float()
    } else if a.is_unsigned() || b.is_unsigned() {
        Type::uint()
    } else {
        Type::int()
    }
}

impl fmt::Display for Type {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fn base(t: &Type, out: &mut String) -> String {
            // Returns the declarator text around which the base is written.
            let mut q = String::new();
            if t.konst {
                q.push_str("const ");
            }
            if t.vol {
                q.push_str("volatile ");
            }
            match &t.k {
                TK::Void => format!("{q}void"),
                TK::Int(k, s) => {
                    let n = match k {
                        IntKw::Char => "char",
                        IntKw::Short => "short",
                        IntKw::Int => "int",
                        IntKw::Long => "long",
                    };
                    format!("{q}{}{n}", if *s { "" } else { "unsigned " })
                }
                TK::Float(d) => format!("{q}{}", if *d { "double" } else { "float" }),
                TK::Struct(d) => format!("{q}{}", d.name()),
                TK::Ptr(inner) => {
                    let needs_paren = matches!(inner.k, TK::Array(..) | TK::Func(_));
                    *out = if needs_paren { format!("(*{}{})", q, out) } else { format!("*{}{}", q, out) };
                    base(inner, out)
                }
                TK::Array(e, n) => {
                    out.push_str(&match n {
                        Some(n) => format!("[{n}]"),
                        None => "[]".into(),
                    });
                    base(e, out)
                }
                TK::Func(sig) => {
                    let ps = match &sig.params {
                        None => String::new(),
                        Some(p) if p.is_empty() && !sig.variadic => "void".into(),
                        Some(p) => {
                            let mut v: Vec<String> = p.iter().map(|t| t.to_string()).collect();
                            if sig.variadic {
                                v.push("...".into());
                            }
                            v.join(", ")
                        }
                    };
                    out.push_str(&format!("({ps})"));
                    base(&sig.ret, out)
                }
            }
        }
        let mut d = String::new();
        let b = base(self, &mut d);
        if d.is_empty() {
            write!(f, "{b}")
        } else {
            write!(f, "{b} {d}")
        }
    }
}
