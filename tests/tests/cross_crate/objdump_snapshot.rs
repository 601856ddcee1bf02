//! Snapshot of `c40emu objdump -h -t` on prog1.out (the formatting is
//! `c40_loader::objdump::format`, which the CLI prints). Checked by eye against binutils'
//! `objdump -x` of the same file (`fixtures/golden/coff/prog1.out.objdump-x.txt`): same
//! sections, sizes (words), addresses, file offsets, symbols, classes and values; our AUX
//! scnlen is in words where bfd prints bytes (0x17 words = bfd's 0x5c), and the C_FILE
//! symbol keeps its file name `.file` (bfd shows its aux name `fake`).

use c40_loader::{coff, objdump};

fn dump(name: &str, opts: &objdump::Options) -> String {
    let bytes = std::fs::read(c40_tests::fixture(&format!("golden/coff/{name}"))).unwrap();
    let c = coff::parse(&bytes).unwrap();
    objdump::format(&c, name, opts)
}

#[test]
fn objdump_h_t_prog1_out() {
    let o = objdump::Options {
        headers: true,
        syms: true,
        ..Default::default()
    };
    insta::assert_snapshot!(dump("prog1.out", &o));
}

#[test]
fn objdump_r_d_prog1_obj_with_stand_in_disassembler() {
    // The real disassembler lives in c40-emulator; a stand-in shows where its text goes and
    // how labels and relocations are interleaved.
    let dis = |w: u32, a: u32| format!("<word {w:08x} at {a:x}>");
    let o = objdump::Options {
        relocs: true,
        disasm: Some(&dis),
        ..Default::default()
    };
    insta::assert_snapshot!(dump("prog1.obj", &o));
}

#[test]
fn objdump_d_prog1_out() {
    // With the C40 disassembler, as `c40emu objdump -d` prints it. Checked against binutils'
    // `objdump -D` (prog1.out.objdump-Ds.txt): same 23 words and labels; the text is TI
    // syntax (`LDIU 48,DP`, `RPTB 80000009H`) where binutils prints `ldiu 48,dp`,
    // `rptb 80000009 <lend>`.
    let dis = c40_emulator::disasm::disasm_word;
    let o = objdump::Options {
        disasm: Some(&dis),
        ..Default::default()
    };
    insta::assert_snapshot!(dump("prog1.out", &o));
}
