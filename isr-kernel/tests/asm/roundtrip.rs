//! Round trip over every instruction form: for every ISA table row, words with random
//! operand fields (registers, addressing modes, conditions, displacements, immediates) that
//! decode are disassembled (`c40_emulator::disasm`), the text is assembled, and the word
//! must be the canonical encoding of the decoded instruction; assembling the disassembly of
//! *that* word gives it again (assemble → disassemble → assemble is the identity).
//!
//! Two adjustments, both about the text, not the words:
//! - the disassembler prints branch targets as absolute addresses (`BU 0aH`); asm30/gas
//!   read a constant branch operand as the raw displacement (golden README "Surprises" 1),
//!   so targets are rewritten as `$±n` (the golden data's own convention);
//! - an indirect `*+ARn(0)` (any mode 0-7 with displacement 0) is `*ARn` for TI/gas
//!   (golden README "Surprises" 7), so words holding one re-assemble to the equivalent `*ARn`
//!   word (for a 3-operand instruction possibly the type-1 encoding): counted, and checked
//!   to be the same instruction;
//! - likewise a type-2 triadic word whose operands also fit type 1 (`*+ARn(1)`, registers)
//!   re-assembles to the type-1 word: TI/gas pick type 1 whenever possible
//!   (`Instr::tri`, binutils template order).

use c40_emulator::decode::decode;
use c40_emulator::disasm::disasm;
use c40_emulator::encode::encode;
use c40_emulator::isa::{Ind, Instr, Op, Src, Target, TABLE};
use c40_isr_kernel::asm::{assemble, AsmOptions};
use proptest::prelude::*;

fn asm1(text: &str) -> Result<u32, String> {
    let src = format!("\t.text\n\t{text}\n");
    match assemble(&src, "rt.asm", &AsmOptions { idle2: true, ..Default::default() }) {
        Ok(o) => {
            let t = &o.coff.sections[0];
            if t.data.len() != 1 {
                return Err(format!("{} words", t.data.len()));
            }
            Ok(t.data[0])
        }
        Err(d) => Err(d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("; ")),
    }
}

/// Disassembly with branch targets as `$±n` (instruction at address 0).
fn text_of(i: &Instr) -> String {
    let t = disasm(i);
    let target = match i {
        Instr::Branch { target: Target::Abs(a), .. } | Instr::DecBranch { target: Target::Abs(a), .. } => *a,
        _ => return t,
    };
    let cut = t.rfind([',', ' ']).unwrap();
    let d = target as i32;
    format!("{}{}", &t[..=cut], if d < 0 { format!("$-{}", -(d as i64)) } else { format!("$+{d}") })
}

/// The instruction with every zero-displacement indirect written `*ARn` (mode 0x18) and
/// the triadic type flag dropped: what the assembler's canonical choice must preserve.
fn normal(i: &Instr) -> Instr {
    let n = |s: Src| match s {
        Src::Ind(x) if x.mode < 8 && x.disp == 0 => Src::Ind(Ind::plain(x.ar)),
        s => s,
    };
    match *i {
        Instr::Gen { op, src, dst } => Instr::Gen { op, src: n(src), dst },
        Instr::Store { op, src, dst } => Instr::Store { op, src, dst: n(dst) },
        Instr::StoreImm { imm, dst } => Instr::StoreImm { imm, dst: n(dst) },
        Instr::CondLoad { op, cond, src, dst } => Instr::CondLoad { op, cond, src: n(src), dst },
        Instr::Tri { op, src1, src2, dst, .. } => Instr::Tri { op, src1: n(src1), src2: n(src2), dst, type2: false },
        i => i,
    }
}

/// Has an indirect operand with displacement 0 in modes 0-7 (`*+ARn(0)`): TI/gas write it as
/// `*ARn` (golden README "Surprises" 7), so it re-assembles to the `*ARn` encoding.
fn has_zero_disp(i: &Instr) -> bool {
    let z = |s: &Src| matches!(s, Src::Ind(x) if x.mode < 8 && x.disp == 0);
    match i {
        Instr::Gen { src, .. } | Instr::CondLoad { src, .. } => z(src),
        Instr::Store { dst, .. } | Instr::StoreImm { dst, .. } => z(dst),
        Instr::Tri { src1, src2, .. } => z(src1) || z(src2),
        _ => false,
    }
}

/// Check one word; Ok(true) if it went through the type-1 canonicalisation.
fn check(w: u32) -> Result<bool, String> {
    let Ok(i) = decode(w, 0) else { return Ok(false) };
    // `LDA ARn,ARn` decodes, but the assembler refuses it as gas does (golden quirk
    // `lda ar0,ar0`; binutils: "Q and Y should never be the same register").
    if let Instr::Gen { op: Op::LDA, src: Src::Reg(r), dst } = i {
        if r == dst {
            return Ok(false);
        }
    }
    let canon = encode(&i, 0).map_err(|e| format!("{w:08x}: encode: {e}"))?;
    let t1 = text_of(&i);
    let w1 = asm1(&t1).map_err(|e| format!("{w:08x} `{t1}`: {e}"))?;
    if w1 != canon {
        if !has_zero_disp(&i) && !matches!(i, Instr::Tri { type2: true, .. }) {
            return Err(format!("{w:08x} `{t1}` → {w1:08x}, want {canon:08x}"));
        }
        match decode(w1, 0) {
            Ok(j) if normal(&j) == normal(&i) => {}
            other => return Err(format!("{w:08x} `{t1}` → {w1:08x} = {other:?}, not equivalent")),
        }
    }
    let i1 = decode(w1, 0).map_err(|e| format!("{w1:08x}: {e}"))?;
    let t2 = text_of(&i1);
    let w2 = asm1(&t2).map_err(|e| format!("{w1:08x} `{t2}`: {e}"))?;
    if w2 != w1 {
        return Err(format!("`{t1}` → {w1:08x} → `{t2}` → {w2:08x}"));
    }
    Ok(w1 != canon)
}

/// xorshift64*: deterministic operand fields.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u32 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) as u32
    }
}

#[test]
fn every_table_row() {
    let mut rng = Rng(0xC40_C40);
    let mut fails = Vec::new();
    let (mut checked, mut canonicalised) = (0usize, 0usize);
    for (k, d) in TABLE.iter().enumerate() {
        let mut ok_row = 0;
        for n in 0..400 {
            // Bias some fields: small values make the register/mode fields valid more often.
            let mut r = rng.next();
            if n % 3 == 0 {
                r &= 0xFFE0_1F1F;
            }
            if n % 5 == 0 {
                r &= 0xFFFF_00FF;
            }
            let w = d.opcode | (r & !d.mask);
            match decode(w, 0) {
                Ok(_) => {}
                Err(_) => continue,
            }
            ok_row += 1;
            checked += 1;
            match check(w) {
                Ok(c) => canonicalised += c as usize,
                Err(e) => fails.push(e),
            }
        }
        assert!(ok_row > 0 || d.op == c40_emulator::isa::Op::SIGI, "row {k} {:?} never decoded", d.op);
    }
    assert!(checked > 20_000, "{checked}");
    if !fails.is_empty() {
        fails.sort();
        fails.dedup();
        panic!("{} of {checked} words fail:\n{}", fails.len(), fails[..fails.len().min(60)].join("\n"));
    }
    eprintln!("{checked} words, {canonicalised} re-assembled as the equivalent *ARn form");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, .. ProptestConfig::default() })]
    #[test]
    fn random_words(w: u32) {
        if let Err(e) = check(w) {
            prop_assert!(false, "{}", e);
        }
    }
}
