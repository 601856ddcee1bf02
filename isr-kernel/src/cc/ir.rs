//! The typed tree [`super::sema`] makes and [`super::codegen`] reads: names resolved to
//! storage, every implicit conversion explicit, pointer arithmetic scaled, integer
//! constants folded.

use super::diag::Loc;
use super::types::Type;

/// Where an object lives.
#[derive(Clone, Debug, PartialEq)]
pub enum Place {
    /// A `.bss` symbol (global, static local, string literal, constant data).
    Global(String),
    /// A word of the frame, relative to FP (AR3): `+1…` locals, `-2…` arguments
    /// (reference §3.3: `*-FP(2+i)` is argument i).
    Frame(i32),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UOp {
    Neg,
    BitNot,
    LogNot,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BOp {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    Shl,
    Shr,
    And,
    Or,
    Xor,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum COp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

impl COp {
    pub fn swap(self) -> COp {
        match self {
            COp::Lt => COp::Gt,
            COp::Gt => COp::Lt,
            COp::Le => COp::Ge,
            COp::Ge => COp::Le,
            o => o,
        }
    }
    pub fn negate(self) -> COp {
        match self {
            COp::Eq => COp::Ne,
            COp::Ne => COp::Eq,
            COp::Lt => COp::Ge,
            COp::Ge => COp::Lt,
            COp::Le => COp::Gt,
            COp::Gt => COp::Le,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Conv {
    /// `FLOAT` (plus 2^32 when the source is unsigned and its top bit is set).
    IntToFloat { unsigned: bool },
    /// Truncation toward zero (FIX floors; see codegen).
    FloatToInt { unsigned: bool },
}

#[derive(Clone, Debug, PartialEq)]
pub enum Callee {
    Direct(String),
    Indirect(Box<TExpr>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct TExpr {
    pub ty: Type,
    pub kind: TE,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum TE {
    /// Integer (or pointer) constant.
    Int(u32),
    /// Float constant: the C4x single word.
    Float(u32),
    /// Address of an object plus a constant word offset.
    Addr(Place, i32),
    /// Address of a function (its assembler symbol).
    FuncAddr(String),
    /// A function designator (only as a callee).
    Func(String),
    /// An object (lvalue); as a value it is loaded.
    Var(Place),
    /// `*p` (lvalue); as a value it is loaded.
    Deref(Box<TExpr>),
    Unary(UOp, Box<TExpr>),
    /// Arithmetic in the left operand's type (both operands already converted; shift
    /// counts are `int`). `ty` is the value's type, which a conversion may change without
    /// touching the operation.
    Bin(BOp, Box<TExpr>, Box<TExpr>),
    /// Comparison of two operands of the same type; the value is an `int` 0/1.
    Cmp(COp, Box<TExpr>, Box<TExpr>),
    LogAnd(Box<TExpr>, Box<TExpr>),
    LogOr(Box<TExpr>, Box<TExpr>),
    Cond(Box<TExpr>, Box<TExpr>, Box<TExpr>),
    /// `lv = rhs` (rhs converted to the lvalue's type).
    Assign(Box<TExpr>, Box<TExpr>),
    /// `lv op= rhs`: `lv = (type of lv)((opty)lv op rhs)`, rhs already of `opty` (or `int`
    /// for shifts).
    OpAssign { op: BOp, lv: Box<TExpr>, rhs: Box<TExpr>, opty: Type },
    /// `++`/`--`: `delta` is the integer step (pointers: ± element size) or ±1.0.
    IncDec { lv: Box<TExpr>, post: bool, delta: Delta },
    Conv(Conv, Box<TExpr>),
    Call(Callee, Vec<TExpr>),
    Comma(Box<TExpr>, Box<TExpr>),
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Delta {
    Int(i32),
    /// +1.0 (true) or −1.0.
    Float(bool),
}

impl TExpr {
    pub fn is_lvalue(&self) -> bool {
        matches!(self.kind, TE::Var(_) | TE::Deref(_))
    }
    pub fn int_const(&self) -> Option<u32> {
        match self.kind {
            TE::Int(v) => Some(v),
            _ => None,
        }
    }
    /// Does evaluating this expression call anything (a function or a runtime helper)?
    pub fn has_call(&self) -> bool {
        match &self.kind {
            TE::Call(..) => true,
            TE::Bin(op, a, b) => {
                (matches!(op, BOp::Div | BOp::Mod) && (self.ty.is_int() || self.ty.is_float() || self.ty.is_ptr())) || a.has_call() || b.has_call()
            }
            TE::OpAssign { op, lv, rhs, .. } => matches!(op, BOp::Div | BOp::Mod) || lv.has_call() || rhs.has_call(),
            TE::Int(_) | TE::Float(_) | TE::Addr(..) | TE::FuncAddr(_) | TE::Func(_) | TE::Var(_) => false,
            TE::Deref(a) | TE::Unary(_, a) | TE::Conv(_, a) | TE::IncDec { lv: a, .. } => a.has_call(),
            TE::Cmp(_, a, b) | TE::LogAnd(a, b) | TE::LogOr(a, b) | TE::Assign(a, b) | TE::Comma(a, b) => a.has_call() || b.has_call(),
            TE::Cond(a, b, c) => a.has_call() || b.has_call() || c.has_call(),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct TStmt {
    pub kind: TS,
    pub loc: Loc,
    pub end_line: u32,
}

pub type LabelId = u32;

#[derive(Clone, Debug, PartialEq)]
pub enum TS {
    Expr(TExpr),
    If(TExpr, Box<TStmt>, Option<Box<TStmt>>),
    While(TExpr, Box<TStmt>),
    DoWhile(Box<TStmt>, TExpr),
    For(Option<TExpr>, Option<TExpr>, Option<TExpr>, Box<TStmt>),
    Block(Vec<TStmt>),
    Break,
    Continue,
    /// Value already converted to the return type.
    Return(Option<TExpr>),
    Switch { value: TExpr, cases: Vec<(u32, LabelId)>, default: Option<LabelId>, body: Box<TStmt> },
    /// A `case`/`default` or user label in front of a statement.
    Label(LabelId, Box<TStmt>),
    Goto(LabelId),
    Asm(String),
    Empty,
}

/// One word of a static initializer.
#[derive(Clone, Debug, PartialEq)]
pub enum InitWord {
    Word(u32),
    /// Address of a symbol plus a word offset (`.word _x+3`).
    Addr(String, i32),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Global {
    pub sym: String,
    pub size: u32,
    /// Not exported (`static`, string literals).
    pub local: bool,
    /// `None`: no initializer (TI's boot code does not clear `.bss`).
    pub init: Option<Vec<InitWord>>,
    /// The (element) type is floating (for `.float` in the listing).
    pub float: bool,
    /// The COFF `n_type` of its C type (`.sym` in the assembly), 0 for a string literal.
    pub coff_type: u16,
    /// Its C type (`None` for a string literal): the struct/union records it needs.
    pub ty: Option<Type>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Func {
    pub name: String,
    pub sym: String,
    pub local: bool,
    /// `c_intNN`: saves what it touches and ends with RETI (reference §3.4).
    pub interrupt: bool,
    pub ret: Type,
    /// Words of locals (`ADDI L,SP`).
    pub frame: u32,
    pub body: Vec<TStmt>,
    pub loc: Loc,
    pub end: Loc,
    /// The parameters and block-scope automatic objects by name, FP offset (negative for
    /// a parameter) and type, in declaration order: what `-g`'s `.sym` lines describe.
    pub frame_objects: Vec<(String, i32, Type)>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Global(Global),
    Func(Func),
    Asm(String, Loc),
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Program {
    pub items: Vec<Item>,
    /// Symbols referenced but not defined here (`.global` references).
    pub externs: Vec<String>,
}
