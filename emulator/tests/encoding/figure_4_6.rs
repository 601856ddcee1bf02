//! The seed's Figure 4.6: TI's own debugger disassembling TI's c_int00 — real TI words and
//! TI's own reading of them (DESIGN.md). Our text must be TI's, except that TI's debugger
//! spells condition 5 `Z` where we print the preferred name `EQ` (same code).
use c40_emulator::disasm::disasm_word;
use c40_emulator::encode::encode;

#[test]
fn figure_4_6() {
    for (w, ti) in [
        // Register mode with non-zero bits 15-5: TI decodes it (objdump refuses).
        (0x0000_1800u32, "ABSF R0,R0"),
        (0x1A95_0015, "XOR ST,ST"),
        (0x0870_002F, "LDI 47,DP"),
        (0x0834_F862, "LDI @0f862H,SP"),
        (0x080B_0014, "LDI SP,AR3"),
        (0x0828_F863, "LDI @0f863H,AR0"),
        (0x04E8_FFFF, "CMPI -1,AR0"),
        (0x085B_2001, "LDI *AR0++(1),RC"),
    ] {
        assert_eq!(disasm_word(w, 0x100), ti, "{w:08x}");
    }
    // `6a05000f BZ done`: target = address + 1 + 15.
    assert_eq!(disasm_word(0x6A05_000F, 0x100), "BEQ 110H");
    let x = c40_emulator::decode::decode(0x6A05_000F, 0x100).unwrap();
    assert_eq!(x, c40_emulator::isa::Instr::Branch {
        op: c40_emulator::isa::Op::Bcond,
        cond: c40_emulator::isa::Cond::from_name("Z").unwrap(),
        target: c40_emulator::isa::Target::Abs(0x110),
    });
    assert_eq!(encode(&x, 0x100), Ok(0x6A05_000F));
    // The don't-care bits of 00001800 re-encode as 0.
    let x = c40_emulator::decode::decode(0x0000_1800, 0).unwrap();
    assert_eq!(encode(&x, 0), Ok(0));
}
