//! decode ∘ encode = id on generated valid instructions (every table row, every mode);
//! random words never panic and re-encode up to the documented don't-care bits.
use c40_emulator::decode::decode;
use c40_emulator::disasm::{disasm, disasm_word};
use c40_emulator::encode::encode;
use c40_emulator::float::F40;
use c40_emulator::isa::*;
use proptest::prelude::*;

/// Entropy source for building an instruction from a row.
struct Bits<'a>(&'a [u32], usize);
impl Bits<'_> {
    fn next(&mut self) -> u32 {
        let v = self.0[self.1 % self.0.len()].rotate_left((self.1 / self.0.len()) as u32 * 7);
        self.1 += 1;
        v
    }
    fn below(&mut self, n: u32) -> u32 {
        self.next() % n
    }
    fn reg(&mut self, set: RegSet) -> u8 {
        match set {
            RegSet::Any => self.below(32) as u8,
            RegSet::Ext => [0, 1, 2, 3, 4, 5, 6, 7, 28, 29, 30, 31][self.below(12) as usize],
            RegSet::Addr => 8 + self.below(13) as u8,
            RegSet::Fixed(r) => r,
            RegSet::None => 0,
        }
    }
    fn r7(&mut self) -> u8 {
        self.below(8) as u8
    }
    fn long_ind(&mut self) -> Ind {
        let mode = self.below(0x1A) as u8;
        Ind { mode, ar: self.r7(), disp: if mode < 8 { self.next() as u8 } else { 0 } }
    }
    fn short_ind(&mut self) -> Ind {
        let mode = self.below(0x1A) as u8;
        Ind { mode, ar: self.r7(), disp: (mode < 8) as u8 }
    }
    fn t2_ind(&mut self) -> Ind {
        Ind { mode: 0, ar: self.r7(), disp: self.below(32) as u8 }
    }
    fn cond(&mut self) -> Cond {
        let c = self.below(20) as u8;
        Cond(if c >= 0x0B { c + 1 } else { c })
    }
    fn short_float(&mut self) -> F40 {
        let h = self.next() as u16;
        let e = ((h as i16) >> 12) as i8;
        if e == -8 { F40 { exp: -128, man: 0 } } else { F40 { exp: e, man: (h as u32 & 0xFFF) << 20 } }
    }
    fn gsrc(&mut self, imm: ImmKind, set: RegSet, modes: Modes) -> Src {
        let allowed: Vec<u32> = (0..4).filter(|&g| modes.allows(g)).collect();
        match allowed[self.below(allowed.len() as u32) as usize] {
            0 => Src::Reg(self.reg(set)),
            1 => Src::Direct(self.next() as u16),
            2 => Src::Ind(self.long_ind()),
            _ => match imm {
                ImmKind::Signed => Src::Imm(self.next() as i16 as i32 as u32),
                ImmKind::Unsigned => Src::Imm(self.next() & 0xFFFF),
                ImmKind::High => Src::Imm(self.next() & 0xFFFF_0000),
                ImmKind::Float => Src::FImm(self.short_float()),
            },
        }
    }
    fn target(&mut self, addr: u32, delayed: bool, bits: u32) -> u32 {
        let d = ((self.next() << (32 - bits)) as i32) >> (32 - bits);
        addr.wrapping_add(if delayed { 3 } else { 1 }).wrapping_add(d as u32)
    }
}

fn build(d: &InsnDef, b: &mut Bits, addr: u32) -> Instr {
    let op = d.op;
    match d.class {
        Class::General { imm, src, dst, modes } => {
            let s = b.gsrc(imm, src, modes);
            Instr::Gen { op, src: s, dst: b.reg(dst) }
        }
        Class::Store { src } => {
            let dst = if b.below(2) == 0 { Src::Direct(b.next() as u16) } else { Src::Ind(b.long_ind()) };
            Instr::Store { op, src: b.reg(src), dst }
        }
        Class::StoreImm => {
            let imm = (((b.next() as i32) << 27) >> 27) as u32;
            let dst = if b.below(2) == 0 { Src::Direct(b.next() as u16) } else { Src::Ind(b.long_ind()) };
            Instr::StoreImm { imm, dst }
        }
        Class::RegOnly { reg } => {
            let r = b.reg(reg);
            Instr::Gen { op, src: Src::Reg(r), dst: r }
        }
        Class::NoOperand => Instr::Plain { op },
        Class::Triadic { float, type2, dst } => {
            let set = if float { RegSet::Ext } else { RegSet::Any };
            let t = if type2 && float { [1, 3][b.below(2) as usize] } else { b.below(4) };
            let imm = |b: &mut Bits| Src::Imm(b.next() as i8 as i32 as u32);
            let (s1, s2) = match (type2, t) {
                (false, 0) => (Src::Reg(b.reg(set)), Src::Reg(b.reg(set))),
                (false, 1) => (Src::Ind(b.short_ind()), Src::Reg(b.reg(set))),
                (false, 2) => (Src::Reg(b.reg(set)), Src::Ind(b.short_ind())),
                (false, _) => (Src::Ind(b.short_ind()), Src::Ind(b.short_ind())),
                (true, 0) => (Src::Reg(b.reg(set)), imm(b)),
                (true, 1) => (Src::Reg(b.reg(set)), Src::Ind(b.t2_ind())),
                (true, 2) => (Src::Ind(b.t2_ind()), imm(b)),
                (true, _) => (Src::Ind(b.t2_ind()), Src::Ind(b.t2_ind())),
            };
            Instr::Tri { op, src1: s1, src2: s2, dst: if dst { b.reg(set) } else { 0 }, type2 }
        }
        Class::CondLoad { float } => {
            let (imm, set) = if float { (ImmKind::Float, RegSet::Ext) } else { (ImmKind::Signed, RegSet::Any) };
            let cond = b.cond();
            let src = b.gsrc(imm, set, Modes::ALL);
            Instr::CondLoad { op, cond, src, dst: b.reg(set) }
        }
        Class::ParStore { st, src1, .. } => Instr::ParStore {
            op,
            src1: if src1 { Some(b.r7()) } else { None },
            src2: b.short_ind(),
            dst1: b.r7(),
            st_op: st,
            src3: b.r7(),
            dst2: b.short_ind(),
        },
        Class::ParLoad => Instr::ParLoad { op, src_a: b.short_ind(), dst_a: b.r7(), src_b: b.short_ind(), dst_b: b.r7() },
        Class::ParStore2 => Instr::ParStore2 { op, src_a: b.r7(), dst_a: b.short_ind(), src_b: b.r7(), dst_b: b.short_ind() },
        Class::ParMpy { add } => {
            let (g, i) = (|b: &mut Bits| PSrc::Reg(b.r7()), |b: &mut Bits| PSrc::Ind(b.short_ind()));
            let (ma, mb, aa, ab) = match b.below(4) {
                0 => (i(b), i(b), g(b), g(b)),
                1 => (i(b), g(b), g(b), i(b)),
                2 => (g(b), g(b), i(b), i(b)),
                _ => (i(b), g(b), i(b), g(b)),
            };
            Instr::ParMpy { op, add_op: add, ma, mb, aa, ab, d1: b.below(2) as u8, d2: 2 + b.below(2) as u8 }
        }
        Class::Rel24 { delayed } => Instr::Branch { op, cond: Cond::U, target: Target::Abs(b.target(addr, delayed, 24)) },
        Class::CondBranch { delayed } => {
            let cond = b.cond();
            let target = if b.below(2) == 0 { Target::Reg(b.reg(RegSet::Any)) } else { Target::Abs(b.target(addr, delayed, 16)) };
            Instr::Branch { op, cond, target }
        }
        Class::DecBranch { delayed } => {
            let cond = b.cond();
            let ar = b.r7();
            let target = if b.below(2) == 0 { Target::Reg(b.reg(RegSet::Any)) } else { Target::Abs(b.target(addr, delayed, 16)) };
            Instr::DecBranch { op, cond, ar, target }
        }
        Class::Trap => Instr::Trap { op, cond: b.cond(), n: b.below(512) as u16 },
        Class::Return => Instr::Return { op, cond: b.cond() },
        Class::Ldep => Instr::Ldep { ex: b.below(2) as u8, dst: b.reg(RegSet::Any) },
        Class::Ldpe => Instr::Ldpe { src: b.reg(RegSet::Any), ex: b.below(2) as u8 },
        Class::RptbReg => Instr::Branch { op, cond: Cond::U, target: Target::Reg(b.reg(RegSet::Any)) },
    }
}

/// The bits `decode` ignores (decode.rs module comment): set in the returned mask.
fn dont_care(w: u32, x: &Instr) -> u32 {
    let gsrc = |s: &Src| match s {
        Src::Reg(_) => 0xFFE0,
        Src::Ind(i) if i.mode >= 8 => 0x00FF,
        Src::FImm(f) if f.exp == -128 => 0x0FFF,
        _ => 0,
    };
    match x {
        Instr::Gen { src, .. } | Instr::CondLoad { src, .. } if (w >> 21) & 3 != 3 || matches!(src, Src::FImm(_)) => gsrc(src),
        Instr::Store { dst, .. } | Instr::StoreImm { dst, .. } => gsrc(dst),
        Instr::Tri { src1, src2, .. } => {
            (if matches!(src1, Src::Reg(_)) { 0xE000 } else { 0 }) | (if matches!(src2, Src::Reg(_)) { 0x00E0 } else { 0 })
        }
        _ => 0,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, .. ProptestConfig::default() })]

    #[test]
    fn decode_inverts_encode(row in 0..TABLE.len(), bits in prop::array::uniform8(any::<u32>()), addr in any::<u32>()) {
        let d = &TABLE[row];
        let x = build(d, &mut Bits(&bits, 0), addr);
        let w = encode(&x, addr).map_err(|e| TestCaseError::fail(format!("{x:?}: {e}")))?;
        prop_assert_eq!(decode(w, addr), Ok(x), "word {:08x} text {}", w, disasm(&x));
    }

    #[test]
    fn random_words(w in any::<u32>(), addr in any::<u32>()) {
        let _ = disasm_word(w, addr);
        if let Ok(x) = decode(w, addr) {
            let v = encode(&x, addr).map_err(|e| TestCaseError::fail(format!("{w:08x} {x:?}: {e}")))?;
            prop_assert_eq!((v ^ w) & !dont_care(w, &x), 0, "{:08x} -> {:?} -> {:08x}", w, x, v);
            prop_assert_eq!(decode(v, addr), Ok(x));
        }
    }
}

/// Every table row, every mode: a deterministic sweep as well as the random one.
#[test]
fn every_row_builds_and_roundtrips() {
    let mut s = 0x9E37_79B9u32;
    for (i, d) in TABLE.iter().enumerate() {
        for k in 0..400u32 {
            let mut bits = [0u32; 8];
            for b in &mut bits {
                s ^= s << 13;
                s ^= s >> 17;
                s ^= s << 5;
                *b = s;
            }
            let addr = s.wrapping_mul(k);
            let x = build(d, &mut Bits(&bits, 0), addr);
            let w = encode(&x, addr).unwrap_or_else(|e| panic!("row {i} {x:?}: {e}"));
            assert_eq!(decode(w, addr), Ok(x), "row {i} word {w:08x}");
        }
    }
}

/// 10^6 random words through decode + disasm: no panic (seeded, a few seconds).
#[test]
fn million_random_words_never_panic() {
    let mut s = 0x0C40_0C40_DEAD_BEEFu64;
    let (mut ok, mut bad) = (0u32, 0u32);
    let mut text = String::new();
    for _ in 0..1_000_000 {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        let w = s as u32;
        match decode(w, (s >> 32) as u32) {
            Ok(x) => {
                ok += 1;
                text.clear();
                use std::fmt::Write;
                let _ = write!(text, "{x}");
            }
            Err(_) => {
                bad += 1;
                text = disasm_word(w, 0);
            }
        }
    }
    eprintln!("random words: {ok} decode, {bad} illegal");
    assert_eq!(ok + bad, 1_000_000);
}

#[test]
fn c3x_only_and_reserved_forms_are_rejected() {
    use IllegalReason::*;
    for (w, why) in [
        (0x6A0B_0000u32, ReservedCondition), // BXX cond 0x0B
        (0x6A15_0000, ReservedCondition),
        (0x0840_D000, ReservedIndirectMode), // mod 0x1A
        (0x1080_0001, UnknownOpcode),        // LOPOWER (C31/C32 only)
        (0x1080_0000, UnknownOpcode),        // MAXSPEED
        (0xDA01_C0E0, ReservedIndirectMode), // LDI R0,R0 || STI (C3x "enhanced" register source)
        (0x000F_0000, BadRegister),          // ABSF …,AR7
        (0x0000_0008, BadRegister),          // ABSF AR0,…
        (0x0180_0000 | 0x0060_0000 | 0x0008_0000, BadRegister), // ADDF imm,AR0
        (0x0C81_0000, ReservedBits),         // NOP with a dst field
        (0x13FA_0000, ReservedBits),         // RPTS with dst ≠ RC
        (0x0620_0000, UnknownOpcode),        // IDLE with G=01
        (0x7602_0000 | 2, BadRegister),      // LDEP expansion register 2
        (0x6800_0020, ReservedBits),         // BU R0 with bits 15-5 set
        (0x3080_0100, BadAddressingMode),    // ADDF3 type 2 with immediate (T=00 float)
        (0x0E20_0001, ReservedBits),         // POP with low bits set
    ] {
        assert_eq!(decode(w, 0), Err(why), "{w:08x}");
    }
}

/// All 2^32 words (about four minutes in release: `cargo test --release -- --ignored`):
/// decode never panics, and every legal word re-encodes to itself up to don't-care bits.
#[test]
#[ignore]
fn all_words_reencode() {
    let mut legal = 0u64;
    for w in 0..=u32::MAX {
        if let Ok(x) = decode(w, w ^ 0x5555) {
            legal += 1;
            let v = encode(&x, w ^ 0x5555).unwrap_or_else(|e| panic!("{w:08x} {x:?}: {e}"));
            assert_eq!((v ^ w) & !dont_care(w, &x), 0, "{w:08x} {x:?} {v:08x}");
            if w & 0xFFF == 0 {
                let _ = disasm(&x);
            }
        }
    }
    eprintln!("legal words: {legal} of 2^32");
}
