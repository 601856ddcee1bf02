//! The syntax tree the parser builds: C89 declarations, statements and expressions as
//! written (no types resolved, no conversions; see [`super::sema`]).

use super::diag::Loc;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Qual {
    pub konst: bool,
    pub vol: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Storage {
    Typedef,
    Extern,
    Static,
    Auto,
    Register,
}

/// The type-specifier part of a declaration, as combined from its keywords.
#[derive(Clone, Debug, PartialEq)]
pub enum BaseSpec {
    Void,
    /// `char`, `short`, `int`, `long` with their signedness (`None` = no `signed`/`unsigned`).
    Int { kind: IntKw, signed: Option<bool> },
    Float,
    Double,
    Typedef(String),
    Enum { tag: Option<String>, items: Option<Vec<(String, Option<Expr>, Loc)>> },
    /// `struct`/`union` (`union` true) with its tag and, when written, its member
    /// declarations (no storage class, no initializers).
    Struct { union: bool, tag: Option<String>, members: Option<Vec<Declaration>>, loc: Loc },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntKw {
    Char,
    Short,
    Int,
    Long,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Specs {
    pub storage: Option<Storage>,
    pub base: BaseSpec,
    pub qual: Qual,
    pub loc: Loc,
}

/// One step of a declarator, outermost (nearest the name) first: in `*a[3]` the name is an
/// array of 3 pointers: `[Array(3), Ptr]`.
#[derive(Clone, Debug, PartialEq)]
pub enum Derived {
    Ptr(Qual),
    Array(Option<Box<Expr>>),
    Func { params: Vec<Param>, variadic: bool, prototype: bool },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub specs: Specs,
    pub name: Option<String>,
    pub derived: Vec<Derived>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Declarator {
    pub name: Option<String>,
    pub derived: Vec<Derived>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Init {
    Expr(Expr),
    List(Vec<Init>, Loc),
}

#[derive(Clone, Debug, PartialEq)]
pub struct InitDecl {
    pub decl: Declarator,
    pub init: Option<Init>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Declaration {
    pub specs: Specs,
    pub decls: Vec<InitDecl>,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub struct TypeName {
    pub specs: Specs,
    pub derived: Vec<Derived>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Plus,
    Not,
    BitNot,
    Deref,
    Addr,
    PreInc,
    PreDec,
    PostInc,
    PostDec,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    Mul,
    Div,
    Mod,
    Add,
    Sub,
    Shl,
    Shr,
    Lt,
    Gt,
    Le,
    Ge,
    Eq,
    Ne,
    BitAnd,
    BitXor,
    BitOr,
    LogAnd,
    LogOr,
}

impl BinOp {
    pub fn text(self) -> &'static str {
        use BinOp::*;
        match self {
            Mul => "*",
            Div => "/",
            Mod => "%",
            Add => "+",
            Sub => "-",
            Shl => "<<",
            Shr => ">>",
            Lt => "<",
            Gt => ">",
            Le => "<=",
            Ge => ">=",
            Eq => "==",
            Ne => "!=",
            BitAnd => "&",
            BitXor => "^",
            BitOr => "|",
            LogAnd => "&&",
            LogOr => "||",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    Ident(String),
    /// Value, unsigned suffix, long suffix, written in decimal.
    Int { value: u64, unsigned: bool, long: bool, decimal: bool },
    /// The literal's text (without suffix); `single` when suffixed `f`/`F`.
    Float(String),
    Char(u32),
    Str(Vec<u32>),
    Unary(UnOp, Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `a = b` (`None`) or `a op= b`.
    Assign(Option<BinOp>, Box<Expr>, Box<Expr>),
    Cond(Box<Expr>, Box<Expr>, Box<Expr>),
    Comma(Box<Expr>, Box<Expr>),
    Call(Box<Expr>, Vec<Expr>),
    Index(Box<Expr>, Box<Expr>),
    Cast(Box<TypeName>, Box<Expr>),
    SizeofExpr(Box<Expr>),
    SizeofType(Box<TypeName>),
    /// `base.name` or `base->name` (`arrow`), the member name at `name_loc`.
    Member { base: Box<Expr>, name: String, arrow: bool, name_loc: Loc },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub loc: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    Expr(Expr),
    Decl(Declaration),
    Compound(Vec<Stmt>),
    If(Expr, Box<Stmt>, Option<Box<Stmt>>),
    While(Expr, Box<Stmt>),
    DoWhile(Box<Stmt>, Expr),
    /// init (expression or declaration), condition, step, body.
    For(Option<Box<Stmt>>, Option<Expr>, Option<Expr>, Box<Stmt>),
    Break,
    Continue,
    Return(Option<Expr>),
    Switch(Expr, Box<Stmt>),
    Case(Expr, Box<Stmt>),
    Default(Box<Stmt>),
    Goto(String),
    Label(String, Box<Stmt>),
    Empty,
    /// `asm(" …")`: the string, copied verbatim into the output.
    Asm(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    pub kind: StmtKind,
    pub loc: Loc,
    /// Last line of the statement's own text (for compound statements: of the header,
    /// e.g. `if (…)`), for the `-s` listing.
    pub end_line: u32,
}

#[derive(Clone, Debug, PartialEq)]
pub struct FuncDef {
    pub specs: Specs,
    pub decl: Declarator,
    pub body: Vec<Stmt>,
    pub loc: Loc,
    /// Position of the closing `}`.
    pub end: Loc,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    Decl(Declaration),
    Func(FuncDef),
    Asm(String, Loc),
}
