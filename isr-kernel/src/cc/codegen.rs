//! Code generation for one function: [`super::ir`] → TI-syntax assembly, in the style of
//! TI's unoptimizing cl30 (reference §3): expression trees evaluated into R0–R3
//! ([`super::regs`]), leaves used straight from memory as the source operand
//! (`ADDF @_x,R0`, `MPYF *-FP(2),R1`), short immediates where they fit, the constant table
//! ([`super::consts`]) otherwise; a fresh AR0 (or IR0) load right before each indirect
//! access.
//!
//! Semantics the tests' C40 model relies on (documented here, kept simple on purpose):
//! - a float variable is a single in memory: loads extend it (`LDF`), stores truncate
//!   (`STF`, no rounding); intermediate results stay in 40-bit registers, including across
//!   spills and calls (spills save all 40 bits), and a float argument is pushed with
//!   `PUSHF` (truncated to single);
//! - binary operators evaluate left to right as written, one instruction each
//!   (`a*b*c` = `(a*b)*c`); the operand order of commutative float operations may be
//!   swapped (ADDF and MPYF are commutative bit for bit);
//! - `float / float` calls `DIV_F40` (R0 / R1 → R0), integer `/` and `%` call `DIV_I40`,
//!   `DIV_U40`, `MOD_I40`, `MOD_U40` (R0 op R1 → R0); every helper may clobber all
//!   caller-saved registers;
//! - int → float is `FLOAT` (exact); unsigned → float adds 2^32 when the top bit is set
//!   (TI's fix-up); float → int truncates toward zero as C requires: `FIX` floors, so for
//!   negative non-integral values 1 is added (`FIX; BGE; FLOAT; CMPF; BEQ; ADDI 1`),
//!   exact for every value in range, including −2^31. (TI's own sequence for this is not
//!   documented in our sources; this one is ours.) Float → unsigned subtracts 2^31 first
//!   for values ≥ 2^31;
//! - the value of a float assignment used in an enclosing expression is the stored
//!   single (`ANDN 0FFh` clears the 8 extra mantissa bits, which is exactly `STF`'s
//!   truncation);
//! - comparisons use CMPI/CMPF and the signed (LT/GE…), unsigned (LO/HS…) conditions;
//!   the C40 takes N from the exact difference, so signed compares are right even when
//!   the subtraction overflows.
//!
//! The generator's methods are split by job: `leaves` (operands straight from memory or
//! constants), `values` (expressions into registers, arithmetic, runtime helpers),
//! `conditions` (compares and branches), `convert` (int/float conversions), `assign`
//! (stores, compound assignment, `++`/`--`), `calls`; statements are here.

mod assign;
mod calls;
mod conditions;
mod convert;
mod leaves;
mod values;

use std::collections::{BTreeSet, HashMap};

use super::consts::{fits, float_text, int_text, is_short, Consts, Entry, Imm};
use super::ir::*;
use super::regs::{rname, Regs, CG, K, V};
use super::types::Type;

/// File-wide state shared by the functions.
#[derive(Default)]
pub struct FileState {
    pub consts: Consts,
    pub labels: u32,
    /// Runtime helpers called (`DIV_F40`, …) — declared `.global`.
    pub helpers: BTreeSet<&'static str>,
    /// Floats 2^31 and 2^32 and the word 2^31 are needed by conversions.
    pub needs_const: bool,
}

impl FileState {
    pub fn label(&mut self) -> String {
        self.labels += 1;
        format!("L{}", self.labels)
    }
}

/// Where an lvalue is, as an operand.
enum Lv {
    /// Ready operand text (`@_x`, `@_A+5`, `*+FP(3)`).
    Text(String),
    /// Frame word beyond the 8-bit displacement: `LDI d,IR0` then `*+FP(IR0)`.
    FarFrame(i32),
    /// Load AR0 from a source operand (`@_p`, `@CONST+3`, `*-FP(2)`), optionally add an
    /// index source, then `*AR0`.
    Ar(String, Option<(bool, String)>),
    /// The address is a computed value.
    Computed(V),
}

pub struct FnGen<'f> {
    pub fs: &'f mut FileState,
    pub out: Vec<String>,
    regs: Regs,
    breaks: Vec<String>,
    conts: Vec<String>,
    pub epilogue: String,
    user_labels: HashMap<LabelId, String>,
    /// Anything called (function or helper).
    pub calls: bool,
    /// Extra frame words codegen needed (indirect-call temporaries), after the locals.
    pub extra_frame: u32,
    pub frame_base: u32,
    /// Source-listing hook: `(line, end_line)` of each statement, in emission order.
    pub listing: Option<&'f dyn Fn(u32, u32, u32) -> Vec<String>>,
    /// `-g`: (file, the `.func` line) — each statement of that file gets a `.line`
    /// relative to it (`.line 1` is the `.func` line).
    pub lines_from: Option<(u32, u32)>,
}

fn kind_of(t: &Type) -> K {
    if t.is_float() {
        K::Float
    } else {
        K::Int
    }
}

fn fp_text(d: i32) -> String {
    if d >= 0 {
        format!("*+FP({d})")
    } else {
        format!("*-FP({})", -d)
    }
}

fn cond_name(c: COp, unsigned: bool) -> &'static str {
    match (c, unsigned) {
        (COp::Eq, _) => "EQ",
        (COp::Ne, _) => "NE",
        (COp::Lt, false) => "LT",
        (COp::Le, false) => "LE",
        (COp::Gt, false) => "GT",
        (COp::Ge, false) => "GE",
        (COp::Lt, true) => "LO",
        (COp::Le, true) => "LS",
        (COp::Gt, true) => "HI",
        (COp::Ge, true) => "HS",
    }
}

impl<'f> FnGen<'f> {
    pub fn new(fs: &'f mut FileState, frame_base: u32) -> Self {
        let epilogue = fs.label();
        FnGen {
            fs,
            out: Vec::new(),
            regs: Regs::new(),
            breaks: Vec::new(),
            conts: Vec::new(),
            epilogue,
            user_labels: HashMap::new(),
            calls: false,
            extra_frame: 0,
            frame_base,
            listing: None,
            lines_from: None,
        }
    }

    fn e(&mut self, op: &str, arg: impl AsRef<str>) {
        self.out.push(format!("\t{op}\t{}", arg.as_ref()));
    }
    fn label(&mut self, l: &str) {
        self.out.push(format!("{l}:"));
    }
    fn r(&mut self, v: V) -> CG<&'static str> {
        Ok(rname(self.regs.reg(&mut self.out, v)?))
    }
    fn alloc(&mut self, k: K) -> CG<V> {
        self.regs.alloc(&mut self.out, k)
    }
    fn user_label(&mut self, id: LabelId) -> String {
        if let Some(l) = self.user_labels.get(&id) {
            return l.clone();
        }
        let l = self.fs.label();
        self.user_labels.insert(id, l.clone());
        l
    }
    fn ld(k: K) -> &'static str {
        if k == K::Float {
            "LDF"
        } else {
            "LDI"
        }
    }
    fn st(k: K) -> &'static str {
        if k == K::Float {
            "STF"
        } else {
            "STI"
        }
    }

    // ------------------------------------------------------------------ statements

    pub fn body(&mut self, stmts: &[TStmt]) -> CG<()> {
        for s in stmts {
            self.stmt(s)?;
        }
        if self.regs.live() != 0 {
            return Err("registers still live at the end of the function".into());
        }
        Ok(())
    }

    fn show(&mut self, s: &TStmt) {
        if let Some((file, first)) = self.lines_from {
            if s.loc.file == file && s.loc.line >= first && s.loc.line - first < 65535 {
                self.out.push(format!("\t.line\t{}", s.loc.line - first + 1));
            }
        }
        if let Some(l) = self.listing {
            let lines = l(s.loc.file, s.loc.line, s.end_line);
            self.out.extend(lines);
        }
    }

    /// Code for one statement. One arm per statement kind, each the instruction pattern
    /// cl30 uses for it; kept whole so the patterns read side by side.
    fn stmt(&mut self, s: &TStmt) -> CG<()> {
        if !matches!(s.kind, TS::Block(_) | TS::Empty) {
            self.show(s);
        }
        match &s.kind {
            TS::Expr(e) => self.effect(e)?,
            TS::Block(v) => {
                for s in v {
                    self.stmt(s)?;
                }
            }
            TS::If(c, a, b) => {
                let lelse = self.fs.label();
                self.branch(c, &lelse, false)?;
                self.stmt(a)?;
                match b {
                    Some(b) => {
                        let lend = self.fs.label();
                        self.e("B", &lend);
                        self.label(&lelse);
                        self.stmt(b)?;
                        self.label(&lend);
                    }
                    None => self.label(&lelse),
                }
            }
            TS::While(c, body) => {
                let (ltop, lend) = (self.fs.label(), self.fs.label());
                self.label(&ltop);
                self.branch(c, &lend, false)?;
                self.loop_body(body, &lend, &ltop)?;
                self.e("B", &ltop);
                self.label(&lend);
            }
            TS::DoWhile(body, c) => {
                let (ltop, lcont, lend) = (self.fs.label(), self.fs.label(), self.fs.label());
                self.label(&ltop);
                self.loop_body(body, &lend, &lcont)?;
                self.label(&lcont);
                self.branch(c, &ltop, true)?;
                self.label(&lend);
            }
            TS::For(init, c, step, body) => {
                if let Some(i) = init {
                    self.effect(i)?;
                }
                let (ltop, lstep, lend) = (self.fs.label(), self.fs.label(), self.fs.label());
                self.label(&ltop);
                if let Some(c) = c {
                    self.branch(c, &lend, false)?;
                }
                self.loop_body(body, &lend, &lstep)?;
                self.label(&lstep);
                if let Some(st) = step {
                    self.effect(st)?;
                }
                self.e("B", &ltop);
                self.label(&lend);
            }
            TS::Break => {
                let l = self.breaks.last().cloned().ok_or("break outside a loop")?;
                self.e("B", l);
            }
            TS::Continue => {
                let l = self.conts.last().cloned().ok_or("continue outside a loop")?;
                self.e("B", l);
            }
            TS::Return(e) => {
                if let Some(e) = e {
                    let v = self.value(e)?;
                    self.regs.move_to(&mut self.out, v, 0)?;
                    self.regs.free(v);
                }
                let l = self.epilogue.clone();
                self.e("B", l);
            }
            TS::Switch { value, cases, default, body } => {
                let lend = self.fs.label();
                let v = self.value(value)?;
                for (k, id) in cases {
                    let src = self.int_src(*k, Imm::Signed);
                    let r = self.r(v)?;
                    self.e("CMPI", format!("{src},{r}"));
                    let l = self.user_label(*id);
                    self.e("BEQ", l);
                }
                self.regs.free(v);
                let d = match default {
                    Some(id) => self.user_label(*id),
                    None => lend.clone(),
                };
                self.e("B", d);
                self.breaks.push(lend.clone());
                let r = self.stmt(body);
                self.breaks.pop();
                r?;
                self.label(&lend);
            }
            TS::Label(id, s) => {
                let l = self.user_label(*id);
                self.label(&l);
                self.stmt(s)?;
            }
            TS::Goto(id) => {
                let l = self.user_label(*id);
                self.e("B", l);
            }
            TS::Asm(text) => {
                // Copied verbatim (reference §3.5): the compiler does not look inside.
                for line in text.split('\n') {
                    self.out.push(line.to_string());
                }
            }
            TS::Empty => {}
        }
        if self.regs.live() != 0 {
            return Err("registers still live after a statement".into());
        }
        Ok(())
    }

    fn loop_body(&mut self, body: &TStmt, brk: &str, cont: &str) -> CG<()> {
        self.breaks.push(brk.to_string());
        self.conts.push(cont.to_string());
        let r = self.stmt(body);
        self.breaks.pop();
        self.conts.pop();
        r
    }

}
