//! The assembly file: header, `.bss` for every global, each function with its prologue
//! and epilogue (reference §3.3–3.4), the `.cinit` records of initialized globals and of
//! the constant table, and the `.global` references — TI v4.30's layout.
//!
//! Frames (reference §3.3):
//! ```text
//! _f:     PUSH  FP            ; caller's FP at *FP
//!         LDI   SP,FP
//!         ADDI  L,SP          ; locals *+FP(1..L)
//!         …                   ; arguments at *-FP(2+i), return address *-FP(1)
//! EPI:    LDI   *-FP(1),R1
//!         LDI   *FP,FP
//!         SUBI  L+2,SP
//!         B     R1
//! ```
//! Compiled code only uses scratch registers (R0–R3, AR0, IR0), so ordinary functions save
//! nothing. An interrupt function (`c_intNN`) pushes ST first, then every register it may
//! touch — when it calls anything, all of R0–R11 in 40 bits (`PUSH`+`PUSHF`) and AR0–AR2,
//! IR0, IR1, BK, RC, RS, RE, like TI v4.30 — then DP, and reloads DP with the `.bss`
//! page (as GCC's `-mparanoid` does: the interrupted code may have changed it); it pops
//! in reverse order (ST last, after every flag-changing POP) and returns with RETI.

use std::cell::RefCell;
use std::collections::BTreeSet;

use super::codegen::{FileState, FnGen};
use super::consts::{float_text, hex_word, Entry};
use super::diag::Msg;
use super::ir::*;

/// Source text for the `-s` listing: file texts by file index, and the main file.
pub struct Listing<'a> {
    pub texts: &'a [String],
    pub main: u32,
}

const SCRATCH_R: [&str; 12] = ["R0", "R1", "R2", "R3", "R4", "R5", "R6", "R7", "R8", "R9", "R10", "R11"];
const SCRATCH_OTHER: [&str; 13] = ["AR0", "AR1", "AR2", "AR4", "AR5", "AR6", "AR7", "IR0", "IR1", "BK", "RC", "RS", "RE"];
const CALL_SAVED_OTHER: [&str; 9] = ["AR0", "AR1", "AR2", "IR0", "IR1", "BK", "RC", "RS", "RE"];

/// Generate the whole file.
/// `debug`: `-g`'s function records ([`function_records`]).
pub fn program(prog: &Program, listing: Option<&Listing<'_>>, source_name: &str, debug: bool) -> Result<String, Vec<Msg>> {
    let mut fs = FileState::default();
    let mut out: Vec<String> = Vec::new();
    let mut errors = Vec::new();
    out.push(";\tTMS320C40 C compiler (c40emu cc): TI cl30 -v40 conventions, small model, stack parameters".into());
    out.push(format!(";\tsource: {source_name}"));
    out.push("FP\t.set\tAR3".into());
    if debug && !source_name.contains('"') {
        // the C file the line entries name, as cl30 -g writes it
        out.push(format!("\t.file\t\"{source_name}\""));
    }
    let shown = RefCell::new(BTreeSet::new());
    let show = |file: u32, line: u32, end: u32| -> Vec<String> {
        let mut v = Vec::new();
        let Some(l) = listing else { return v };
        if file != l.main {
            return v;
        }
        let Some(text) = l.texts.get(file as usize) else { return v };
        let mut sh = shown.borrow_mut();
        for n in line.max(1)..=end.max(line).min(line + 40) {
            if sh.insert(n) {
                if let Some(t) = text.lines().nth(n as usize - 1) {
                    v.push(format!(";{n:>5}| {}", t.trim_end()));
                }
            }
        }
        v
    };

    let mut cinit: Vec<String> = Vec::new();
    let mut has_isr = false;
    // Data first (.bss reservations; TI emits them as it meets the definitions).
    let tags = globals(prog, &show, &mut out, &mut cinit, debug);
    for it in &prog.items {
        match it {
            Item::Global(_) => {}
            Item::Asm(text, loc) => {
                out.extend(show(loc.file, loc.line, loc.line));
                out.extend(text.split('\n').map(str::to_string));
            }
            Item::Func(f) => {
                has_isr |= f.interrupt;
                match function(&mut fs, f, &show, debug) {
                    Ok(lines) if debug => out.extend(function_records(f, &tags, lines)),
                    Ok(lines) => out.extend(lines),
                    Err(m) => errors.push(Msg::error(f.loc, format!("internal compiler error in `{}`: {m}", f.name))),
                }
            }
        }
    }
    if has_isr && fs.consts.entries.is_empty() {
        // The interrupt prologue reloads DP with `LDP CONST`: make sure it exists.
        fs.consts.get(Entry::Int(0));
    }
    if !fs.consts.entries.is_empty() {
        out.push(format!("\t.bss\tCONST,{}", fs.consts.entries.len()));
        cinit.push(format!("\t.word\t{},CONST", fs.consts.entries.len()));
        cinit.extend(fs.consts.entries.iter().map(const_word));
    }
    if !cinit.is_empty() {
        out.push("\t.sect\t\".cinit\"".into());
        out.extend(cinit);
    }
    for s in &prog.externs {
        out.push(format!("\t.global\t{s}"));
    }
    for h in &fs.helpers {
        out.push(format!("\t.global\t{h}"));
    }
    out.push("\t.end".into());
    if !errors.is_empty() {
        return Err(errors);
    }
    let mut text = out.join("\n");
    text.push('\n');
    Ok(text)
}

/// The `.bss` reservation of each global, and its `.cinit` record if it has an initializer.
fn globals(prog: &Program, show: &dyn Fn(u32, u32, u32) -> Vec<String>, out: &mut Vec<String>, cinit: &mut Vec<String>, debug: bool) -> super::tags::Tags {
    let tags = super::tags::Tags::for_program(prog, debug);
    out.extend(tags.lines.iter().cloned());
    for it in &prog.items {
        if let Item::Global(g) = it {
            out.extend(show(g.loc.file, g.loc.line, g.loc.line));
            if !g.local {
                out.push(format!("\t.global\t{}", g.sym));
            }
            out.push(format!("\t.bss\t{},{}", g.sym, g.size.max(1)));
            if g.coff_type != 0 {
                // As `cl30 -g` describes a global (class C_EXT 2, C_STAT 3; size in bits), so
                // that the executable's symbol says the C type: `--set alpha=0` on a float
                // must store 0.0, not the word 0 (which is 1.0).
                let class = if g.local { 3 } else { 2 };
                let rest = g.ty.as_ref().map(|t| tags.suffix(t)).unwrap_or_default();
                out.push(format!("\t.sym\t{0},{0},{1},{class},{2}{rest}", g.sym, g.coff_type, 32 * g.size.max(1)));
            }
            if let Some(words) = &g.init {
                cinit.push(format!("\t.word\t{},{}", words.len(), g.sym));
                for w in words {
                    cinit.push(match w {
                        InitWord::Word(x) if g.float => format!("\t.float\t{}", float_text(*x)),
                        InitWord::Word(x) if (*x as i32).unsigned_abs() < 100_000 => format!("\t.word\t{}", *x as i32),
                        InitWord::Word(x) => format!("\t.word\t{}", hex_word(*x)),
                        InitWord::Addr(s, 0) => format!("\t.word\t{s}"),
                        InitWord::Addr(s, o) if *o > 0 => format!("\t.word\t{s}+{o}"),
                        InitWord::Addr(s, o) => format!("\t.word\t{s}-{}", -o),
                    });
                }
            }
        }
    }
    tags
}

/// A word of the constant table's `.cinit` record.
fn const_word(e: &Entry) -> String {
    match e {
        Entry::Int(x) => format!("\t.word\t{}\t\t; {}", hex_word(*x), *x as i32),
        Entry::Float(w) => format!("\t.float\t{}", float_text(*w)),
        Entry::Addr(s, 0) => format!("\t.word\t{s}"),
        Entry::Addr(s, o) if *o > 0 => format!("\t.word\t{s}+{o}"),
        Entry::Addr(s, o) => format!("\t.word\t{s}-{}", -o),
    }
}

fn function(fs: &mut FileState, f: &Func, show: &dyn Fn(u32, u32, u32) -> Vec<String>, debug: bool) -> Result<Vec<String>, String> {
    let header = show(f.loc.file, f.loc.line, f.loc.line);
    let mut g = FnGen::new(fs, f.frame);
    g.listing = Some(show);
    if debug {
        g.lines_from = Some((f.loc.file, f.loc.line));
    }
    g.body(&f.body)?;
    let calls = g.calls;
    let frame = f.frame + g.extra_frame;
    let epi = g.epilogue.clone();
    let mut body = std::mem::take(&mut g.out);
    // `B EPI` right before `EPI:` is dead.
    if body.last().is_some_and(|l| *l == format!("\tB\t{epi}")) {
        body.pop();
    }
    let mut out = header;
    out.push("\t.text".into());
    if !f.local {
        out.push(format!("\t.global\t{}", f.sym));
    }
    out.push(format!("{}:", f.sym));
    out.push("\tPUSH\tFP".into());
    out.push("\tLDI\tSP,FP".into());
    if frame > 0 {
        out.push(format!("\tADDI\t{frame},SP"));
    }
    if !f.interrupt {
        out.extend(body);
        out.push(format!("{epi}:"));
        out.push("\tLDI\t*-FP(1),R1".into());
        out.push("\tLDI\t*FP,FP".into());
        out.push(format!("\tSUBI\t{},SP", frame + 2));
        out.push("\tB\tR1".into());
        return Ok(out);
    }
    // Interrupt function: what to save.
    let calls = calls || body.iter().any(|l| l.trim_start().to_ascii_uppercase().starts_with("CALL") || l.trim_start().to_ascii_uppercase().starts_with("LAJ") || l.to_ascii_uppercase().contains("TRAP"));
    let (rs, others): (Vec<&str>, Vec<&str>) = if calls {
        (SCRATCH_R.to_vec(), CALL_SAVED_OTHER.to_vec())
    } else {
        let used = registers_used(&body);
        (
            SCRATCH_R.iter().copied().filter(|r| used.contains(*r)).collect(),
            SCRATCH_OTHER.iter().copied().filter(|r| used.contains(*r)).collect(),
        )
    };
    out.push("\tPUSH\tST".into());
    for r in &rs {
        out.push(format!("\tPUSH\t{r}"));
        out.push(format!("\tPUSHF\t{r}"));
    }
    for r in &others {
        out.push(format!("\tPUSH\t{r}"));
    }
    out.push("\tPUSH\tDP".into());
    out.push("\tLDP\tCONST".into());
    out.extend(body);
    out.push(format!("{epi}:"));
    out.push("\tPOP\tDP".into());
    for r in others.iter().rev() {
        out.push(format!("\tPOP\t{r}"));
    }
    for r in rs.iter().rev() {
        out.push(format!("\tPOPF\t{r}"));
        out.push(format!("\tPOP\t{r}"));
    }
    out.push("\tPOP\tST".into());
    if frame > 0 {
        out.push(format!("\tSUBI\t{frame},SP"));
    }
    out.push("\tPOP\tFP".into());
    out.push("\tRETI".into());
    Ok(out)
}

/// Register names appearing in the operand fields of instruction lines (comments and
/// labels excluded). Used for leaf interrupt functions, including their `asm` lines.
fn registers_used(body: &[String]) -> BTreeSet<String> {
    let mut set = BTreeSet::new();
    for l in body {
        let code = l.split(';').next().unwrap_or("");
        if !code.starts_with([' ', '\t']) {
            continue;
        }
        for w in code.split(|c: char| !c.is_ascii_alphanumeric()) {
            let u = w.to_ascii_uppercase();
            if SCRATCH_R.contains(&u.as_str()) || SCRATCH_OTHER.contains(&u.as_str()) {
                set.insert(u);
            }
        }
    }
    set
}

/// `-g`'s records around a function's code, as cl30 -g writes them (TMS320C3x/C4x Assembly
/// Language Tools, "Symbolic Debugging Directives"): `.sym _f,_f,TYPE,C_EXT 2 (C_STAT 3),0`
/// and `.func LINE` before the label, after the prologue a `.sym` per parameter (C_ARG 9,
/// value its FP offset: `*-FP(2)` is the first) and per automatic object (C_AUTO 1, `*+FP(k)`),
/// size in bits (a struct's names its tag), then the body with its `.line`s (relative to
/// the `.func` line, [`FnGen::lines_from`]) and `.endfunc LINE` after the return.
fn function_records(f: &Func, tags: &super::tags::Tags, code: Vec<String>) -> Vec<String> {
    let ret = f.ret.coff_type();
    // DT_FCN 2 as the outermost derivation over the return type's (COFF keeps the
    // outermost in bits 4–5)
    let ftype = (ret & 0xF) | (2 << 4) | ((ret & !0xF) << 2);
    let class = if f.local { 3 } else { 2 };
    let label = format!("{}:", f.sym);
    let mut out = Vec::new();
    let mut objects = Vec::new();
    for (name, k, ty) in &f.frame_objects {
        let bits = 32 * ty.size().unwrap_or(1).max(1);
        let cls = if *k < 0 { 9 } else { 1 };
        objects.push(format!("\t.sym\t_{name},{k},{},{cls},{bits}{}", ty.coff_type(), tags.suffix(ty)));
    }
    let mut code = code;
    if let Some(at) = code.iter().position(|l| *l == label) {
        // after `PUSH FP`, `LDI SP,FP` and the frame's `ADDI N,SP` (when it has one)
        let mut body = (at + 3).min(code.len());
        if code.get(body).is_some_and(|l| l.starts_with("\tADDI\t") && l.ends_with(",SP")) {
            body += 1;
        }
        code.splice(body..body, objects);
        code.splice(at..at, [format!("\t.sym\t{0},{0},{ftype},{class},0", f.sym), format!("\t.func\t{}", f.loc.line.clamp(1, 65535))]);
    }
    out.extend(code);
    out.push(format!("\t.endfunc\t{}", f.end.line.clamp(1, 65535)));
    out
}
