//! Semantic analysis: [`super::ast`] → [`super::ir`]. Resolves names (block scopes,
//! file scope, typedefs, enums), checks types (C89 constraints, with TI's word-sized
//! types of [`super::types`]), makes every conversion explicit, scales pointer
//! arithmetic, folds integer constant expressions, lays out frames (locals at
//! `*+FP(1…)`, arguments at `*-FP(2…)`, reference §3.3) and turns initializers into
//! `.cinit` words (globals) or assignments (locals). Structs and unions (`structs`) become
//! address arithmetic on words, so later passes see only scalar lvalues.
//!
//! Errors stop the current function (or file-scope declaration); analysis goes on with the
//! next one, so each function reports at most its first error.


mod decls;
mod exprs;
mod stmts;
mod structs;

use std::collections::{BTreeSet, HashMap};
use std::rc::Rc;

use c40_emulator::float::{negf, single_from_f64, Decimal, F40};

use super::ast::{self, BinOp, Derived, ExprKind, Init, Qual, Specs, StmtKind, Storage, UnOp};
use super::diag::{Loc, Msg};
use super::ir::*;
use super::types::{arith_result, FuncSig, IntKw, Type, TK};

type PR<T> = Result<T, Msg>;

#[derive(Clone)]
enum Sym {
    Obj { ty: Type, place: Place },
    Func { ty: Type, sym: String },
    Enum(u32),
    Typedef(Type),
    /// A struct or union tag (keyed apart from ordinary names, see `structs`).
    Tag(Rc<super::types::StructDef>),
}

/// What file scope knows of an object or function.
struct GInfo {
    ty: Type,
    sym: String,
    func: bool,
    /// Index of its `Item` when defined (objects: tentatively or with an initializer).
    item: Option<usize>,
    has_init: bool,
    has_body: bool,
    local: bool,
}

struct SwitchCtx {
    ty: Type,
    cases: Vec<(u32, LabelId)>,
    default: Option<LabelId>,
}

pub struct Sema {
    scopes: Vec<HashMap<String, Sym>>,
    globals: HashMap<String, GInfo>,
    items: Vec<Item>,
    referenced: BTreeSet<String>,
    /// File-scope tentative definitions of a struct/union type not complete yet
    /// (`struct S s;` before `struct S { … };`, C89 §3.7.2): checked at the end.
    tentative: Vec<(String, Loc)>,
    pub errors: Vec<Msg>,
    pub warnings: Vec<Msg>,
    next_label: LabelId,
    gen_names: u32,
    // per function
    frame_next: i32,
    loops: u32,
    breakable: u32,
    switches: Vec<SwitchCtx>,
    labels: HashMap<String, (LabelId, bool, Loc)>,
    ret: Type,
    in_func: bool,
    /// A function definition's declarator is being read: its own parameter list's scope
    /// (the tags declared there) is kept in `def_scope` for the body (C89 §3.1.2.1: a
    /// definition's parameters have the block scope of its body).
    defining: bool,
    def_scope: Option<HashMap<String, Sym>>,
    /// The function's parameters and autos as they are bound ([`Func::frame_objects`]).
    frame_objects: Vec<(String, i32, Type)>,
}

fn mk(ty: Type, kind: TE, loc: Loc) -> TExpr {
    TExpr { ty, kind, loc }
}

fn int_c(v: u32, ty: Type, loc: Loc) -> TExpr {
    mk(ty, TE::Int(v), loc)
}

/// Nearest C4x single of an integer constant (what `.float N` would hold).
fn int_to_single(v: u32, unsigned: bool) -> u32 {
    let x = if unsigned { v as f64 } else { v as i32 as f64 };
    single_from_f64(x).unwrap_or(0x8000_0000)
}

/// Truncating conversion of a single to an integer (C semantics; out of range saturates).
fn single_to_int(w: u32, unsigned: bool) -> u32 {
    let x = F40::from_single(w).to_f64().trunc();
    if unsigned {
        x as u32
    } else {
        x as i32 as u32
    }
}

/// The nearest single of a decimal literal (`None` when out of the single range).
pub fn float_literal(text: &str) -> Option<u32> {
    Decimal::parse(text).ok()?.to_single()
}

/// Is `name` an interrupt function name (`c_int` + two digits, reference §3.4)?
pub fn is_interrupt_name(name: &str) -> bool {
    name.len() == 7 && name.starts_with("c_int") && name[5..].bytes().all(|b| b.is_ascii_digit())
}

impl Sema {
    pub fn new() -> Self {
        Sema {
            scopes: vec![HashMap::new()],
            globals: HashMap::new(),
            items: Vec::new(),
            referenced: BTreeSet::new(),
            tentative: Vec::new(),
            errors: Vec::new(),
            warnings: Vec::new(),
            next_label: 0,
            gen_names: 0,
            frame_next: 1,
            loops: 0,
            breakable: 0,
            switches: Vec::new(),
            labels: HashMap::new(),
            ret: Type::void(),
            in_func: false,
            defining: false,
            def_scope: None,
            frame_objects: Vec::new(),
        }
    }

    pub fn run(mut self, items: &[ast::Item]) -> Result<(Program, Vec<Msg>), Vec<Msg>> {
        for it in items {
            let r = match it {
                ast::Item::Decl(d) => self.file_decl(d),
                ast::Item::Func(f) => self.func_def(f),
                ast::Item::Asm(s, l) => {
                    self.items.push(Item::Asm(s.clone(), *l));
                    Ok(())
                }
            };
            if let Err(e) = r {
                self.errors.push(e);
            }
        }
        self.complete_tentative();
        for (name, g) in &self.globals {
            if !g.func && g.item.is_some() && g.ty.size().is_none() && !g.ty.is_struct() {
                if let Some(Item::Global(gl)) = g.item.and_then(|i| self.items.get(i)) {
                    self.errors.push(Msg::error(gl.loc, format!("the size of `{name}` is not known (array without a size)")));
                }
            }
        }
        if !self.errors.is_empty() {
            let mut e = self.errors;
            e.sort_by_key(|m| m.loc);
            return Err(e);
        }
        let defined: BTreeSet<&str> = self
            .globals
            .values()
            .filter(|g| g.has_body || g.item.is_some())
            .map(|g| g.sym.as_str())
            .collect();
        let externs = self.referenced.iter().filter(|s| !defined.contains(s.as_str()) && s.starts_with('_')).cloned().collect();
        Ok((Program { items: self.items, externs }, self.warnings))
    }

    fn warn(&mut self, loc: Loc, m: impl Into<String>) {
        self.warnings.push(Msg::warning(loc, m));
    }

    fn lookup(&self, name: &str) -> Option<&Sym> {
        self.scopes.iter().rev().find_map(|s| s.get(name))
    }

    fn bind(&mut self, name: &str, sym: Sym, loc: Loc) -> PR<()> {
        let file_scope = self.scopes.len() == 1;
        let scope = self.scopes.last_mut().ok_or_else(|| Msg::error(loc, "internal: no scope"))?;
        if !file_scope {
            if let Some(old) = scope.get(name) {
                let both_extern = matches!((old, &sym), (Sym::Obj { place: Place::Global(_), .. }, Sym::Obj { place: Place::Global(_), .. }) | (Sym::Func { .. }, Sym::Func { .. }));
                if !both_extern {
                    return Err(Msg::error(loc, format!("`{name}` is already declared in this block")));
                }
            }
        }
        if let Sym::Obj { ty, place: Place::Frame(k) } = &sym {
            self.frame_objects.push((name.to_string(), *k, ty.clone()));
        }
        scope.insert(name.to_string(), sym);
        Ok(())
    }

    fn new_label(&mut self) -> LabelId {
        self.next_label += 1;
        self.next_label
    }

    // ------------------------------------------------------------------ types

    fn base_type(&mut self, s: &Specs) -> PR<Type> {
        let mut t = match &s.base {
            ast::BaseSpec::Void => Type::void(),
            // Plain `char` is signed on TI's C3x/C4x compilers.
            ast::BaseSpec::Int { kind, signed } => Type::new(TK::Int(*kind, signed.unwrap_or(true))),
            ast::BaseSpec::Float => Type::new(TK::Float(false)),
            ast::BaseSpec::Double => Type::new(TK::Float(true)),
            ast::BaseSpec::Typedef(n) => match self.lookup(n) {
                Some(Sym::Typedef(t)) => t.clone(),
                _ => return Err(Msg::error(s.loc, format!("`{n}` is not a type"))),
            },
            ast::BaseSpec::Enum { items, .. } => {
                if let Some(items) = items {
                    let mut next: u32 = 0;
                    for (n, v, l) in items {
                        if let Some(v) = v {
                            next = self.const_int(v, "an enumerator value")?;
                        }
                        self.bind(n, Sym::Enum(next), *l)?;
                        next = next.wrapping_add(1);
                    }
                }
                Type::int()
            }
            ast::BaseSpec::Struct { union, tag, members, loc } => self.struct_type(*union, tag.as_ref(), members.as_ref(), *loc)?,
        };
        t.konst |= s.qual.konst;
        t.vol |= s.qual.vol;
        Ok(t)
    }

    fn apply(&mut self, base: Type, derived: &[Derived], loc: Loc) -> PR<Type> {
        let mut t = base;
        for (i, d) in derived.iter().enumerate().rev() {
            t = match d {
                Derived::Ptr(q) => {
                    let mut p = Type::ptr(t);
                    p.konst = q.konst;
                    p.vol = q.vol;
                    p
                }
                Derived::Array(size) => {
                    if t.is_void() || t.is_func() {
                        return Err(Msg::error(loc, format!("array of `{t}` is not allowed")));
                    }
                    if t.is_struct() && t.size().is_none() {
                        return Err(Msg::error(loc, format!("array of the incomplete type `{t}` (its members are not declared)")));
                    }
                    if t.size().is_none() {
                        return Err(Msg::error(loc, "array of arrays needs every size but the first"));
                    }
                    let n = match size {
                        None => None,
                        Some(e) => {
                            let v = self.const_int(e, "an array size")? as i32;
                            if v <= 0 {
                                return Err(Msg::error(e.loc, format!("array size must be positive, not {v}")));
                            }
                            if (v as u64) * (t.size().unwrap_or(1) as u64) > 0x0100_0000 {
                                return Err(Msg::error(e.loc, "array too large (more than 16M words)"));
                            }
                            Some(v as u32)
                        }
                    };
                    Type::new(TK::Array(Box::new(t), n))
                }
                Derived::Func { params, variadic, prototype } => {
                    // A tag first declared in the parameter list is local to it (C89
                    // §3.1.2.1 prototype scope): a later file-scope tag is another type.
                    // A definition's own list (the first derivation) keeps its scope for
                    // the body.
                    let definition = i == 0 && std::mem::take(&mut self.defining);
                    self.scopes.push(HashMap::new());
                    let r = self.params(params, *variadic, *prototype, t, loc, definition);
                    let scope = self.scopes.pop();
                    if definition {
                        self.def_scope = scope;
                    }
                    r?
                }
            };
        }
        Ok(t)
    }

    /// The function type of a declarator's parameter list (`t`: the return type), in the
    /// prototype scope [`Sema::apply`] opened.
    fn params(&mut self, params: &[ast::Param], variadic: bool, prototype: bool, t: Type, loc: Loc, definition: bool) -> PR<Type> {
        if t.is_array() || t.is_func() {
            return Err(Msg::error(loc, format!("a function cannot return `{t}`")));
        }
        if t.is_struct() {
            return Err(Msg::error(loc, format!("returning `{t}` by value is not supported: pass a pointer to the struct to fill in")));
        }
        let ps = if prototype {
            let mut v = Vec::new();
            for p in params {
                let before = self.scopes.last().map_or(0, HashMap::len);
                let b = self.base_type(&p.specs)?;
                if self.scopes.last().map_or(0, HashMap::len) > before {
                    let msg = if definition {
                        format!("`{b}` declared inside a parameter list is visible only in this function definition (its parameters and body; a later `{b}` outside is another type)")
                    } else {
                        format!("`{b}` declared inside a parameter list is visible only in this declaration (a later `{b}` outside is another type)")
                    };
                    self.warn(p.specs.loc, msg);
                }
                let pt = self.apply(b, &p.derived, p.loc)?;
                if pt.is_void() {
                    return Err(Msg::error(p.loc, "a parameter cannot have type `void`"));
                }
                if pt.is_struct() {
                    return Err(Msg::error(p.loc, format!("passing `{pt}` by value is not supported: pass a pointer to the struct")));
                }
                v.push(adjust_param(pt));
            }
            Some(v)
        } else {
            None
        };
        Ok(Type::new(TK::Func(Rc::new(FuncSig { ret: t, params: ps, variadic }))))
    }

    fn type_name(&mut self, tn: &ast::TypeName, loc: Loc) -> PR<Type> {
        let b = self.base_type(&tn.specs)?;
        self.apply(b, &tn.derived, loc)
    }

    /// An integer constant expression's value (two's-complement word).
    fn const_int(&mut self, e: &ast::Expr, what: &str) -> PR<u32> {
        let t = self.rval(e)?;
        match t.kind {
            TE::Int(v) if t.ty.is_int() => Ok(v),
            _ => Err(Msg::error(e.loc, format!("{what} must be an integer constant expression"))),
        }
    }
}

impl Default for Sema {
    fn default() -> Self {
        Self::new()
    }
}

fn unreachable_init<T>(loc: Loc) -> PR<T> {
    Err(Msg::error(loc, "invalid initializer"))
}

fn elem_float(t: &Type) -> bool {
    match &t.k {
        TK::Array(e, _) => elem_float(e),
        _ => t.is_float(),
    }
}

fn zero_word(t: &Type) -> InitWord {
    // Float zero is the word 0x80000000 (exponent −128); the word 0 is 1.0.
    if t.is_float() {
        InitWord::Word(0x8000_0000)
    } else {
        InitWord::Word(0)
    }
}

/// Parameter type adjustment (C89 §3.7.1): arrays and functions become pointers.
fn adjust_param(t: Type) -> Type {
    match &t.k {
        TK::Array(e, _) => Type::ptr((**e).clone()),
        TK::Func(_) => Type::ptr(t),
        _ => t,
    }
}

/// A floating constant expression in a static initializer (`float dt = 1.0/4000;`),
/// folded as a cross compiler does: on the host, in double precision from the constants'
/// single values (a C40 `double` literal is a single), rounded once to the nearest single. (Run-time expressions are never folded: they keep the C40's
/// arithmetic.) Anything else is returned unchanged.
fn fold_static(e: TExpr) -> TExpr {
    fn val(e: &TExpr) -> Option<f64> {
        Some(match &e.kind {
            TE::Float(w) => F40::from_single(*w).to_f64(),
            TE::Int(v) if e.ty.is_unsigned() => *v as f64,
            TE::Int(v) => *v as i32 as f64,
            TE::Conv(Conv::IntToFloat { .. }, a) => val(a)?,
            TE::Conv(Conv::FloatToInt { .. }, a) => val(a)?.trunc(),
            TE::Unary(UOp::Neg, a) => -val(a)?,
            TE::Bin(op, a, b) if e.ty.is_float() => {
                let (x, y) = (val(a)?, val(b)?);
                match op {
                    BOp::Add => x + y,
                    BOp::Sub => x - y,
                    BOp::Mul => x * y,
                    BOp::Div if y != 0.0 => x / y,
                    _ => return None,
                }
            }
            _ => return None,
        })
    }
    if matches!(e.kind, TE::Int(_) | TE::Float(_)) {
        return e;
    }
    let Some(x) = val(&e) else { return e };
    if !x.is_finite() {
        return e;
    }
    let kind = if e.ty.is_float() {
        match single_from_f64(x) {
            Some(w) => TE::Float(w),
            None => return e,
        }
    } else if e.ty.is_int() {
        TE::Int(if e.ty.is_unsigned() { x as u32 } else { x as i32 as u32 })
    } else {
        return e;
    };
    TExpr { kind, ..e }
}

/// Fold an integer operation as the C40 code computes it (32-bit wrap-around); `None`
/// when the result is left to run time (division by zero, shifts of 32 or more).
pub fn fold_int(op: BOp, x: u32, y: u32, unsigned: bool) -> Option<u32> {
    Some(match op {
        BOp::Add => x.wrapping_add(y),
        BOp::Sub => x.wrapping_sub(y),
        BOp::Mul => x.wrapping_mul(y),
        BOp::Div | BOp::Mod if y == 0 => return None,
        BOp::Div if unsigned => x / y,
        BOp::Div => (x as i32).wrapping_div(y as i32) as u32,
        BOp::Mod if unsigned => x % y,
        BOp::Mod => (x as i32).wrapping_rem(y as i32) as u32,
        BOp::Shl | BOp::Shr if y >= 32 => return None,
        BOp::Shl => x << y,
        BOp::Shr if unsigned => x >> y,
        BOp::Shr => ((x as i32) >> y) as u32,
        BOp::And => x & y,
        BOp::Or => x | y,
        BOp::Xor => x ^ y,
    })
}

#[allow(dead_code)]
fn qual_of(q: Qual) -> (bool, bool) {
    (q.konst, q.vol)
}

/// Why two types that print the same differ: a tag declared in a parameter list or a block
/// is a type of its own (C89 §3.1.2.1, §3.5.2.3). Empty when the texts differ.
fn same_name_hint(a: &Type, b: &Type) -> &'static str {
    if a.to_string() == b.to_string() {
        " (two different types of that name: a tag first declared in a parameter list or a block names a type of its own there)"
    } else {
        ""
    }
}
