//! Relocations, symbols, sections and directives on small programs (facts: golden README
//! "COFF format facts", reference `c4x-toolchain-and-board.md` §1.6–1.7, §2).

use c40_isr_kernel::asm::{assemble, assemble_with_loader, AsmOptions, Object};
use c40_loader::coff::{styp, Coff, StorageClass, N_ABS, N_UNDEF};

fn asm(src: &str) -> Object {
    match assemble(src, "t.asm", &AsmOptions::default()) {
        Ok(o) => o,
        Err(d) => panic!("{}", d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n")),
    }
}

fn sect<'a>(c: &'a Coff, n: &str) -> &'a c40_loader::coff::Section {
    c.sections.iter().find(|s| s.name == n).unwrap_or_else(|| panic!("no section {n}"))
}

/// (offset, type, symbol) of a section's relocations.
fn relocs(c: &Coff, n: &str) -> Vec<(u32, String, String)> {
    sect(c, n)
        .relocs
        .iter()
        .map(|r| (r.vaddr, r.kind.to_string(), c.symbol_at_index(r.symndx as i64).unwrap().name.clone()))
        .collect()
}

fn sym<'a>(c: &'a Coff, n: &str) -> &'a c40_loader::coff::Symbol {
    c.symbols.iter().find(|s| s.name == n).unwrap_or_else(|| panic!("no symbol {n}"))
}

#[test]
fn pc_relative_to_externals_and_other_sections() {
    let o = asm("\t.global ext\n\t.text\n\tcall ext\n\tlaj ext\n\tbd ext\n\tcallnz helper\n\tb local\nlocal:\trets\n\
                 \t.sect \".text2\"\n\tnop\nhelper:\trets\n");
    let c = &o.coff;
    let t = sect(c, ".text");
    // Field = −(addr + 1) or −(addr + 3) plus the target's offset in its section.
    assert_eq!(t.data[0], 0x62FF_FFFF); // call ext at 0: -(0+1)
    assert_eq!(t.data[1], 0x63FF_FFFC); // laj ext at 1: -(1+3)
    assert_eq!(t.data[2], 0x6A20_FFFB); // bd ext at 2: -(2+3), PCRWORD
    assert_eq!(t.data[3], 0x7206_FFFD); // callnz helper (.text2+1) at 3: 1-(3+1)
    assert_eq!(t.data[4], 0x6A00_0000); // b local (same section): resolved, disp 0
    assert_eq!(
        relocs(c, ".text"),
        vec![
            (0, "PCR24".into(), "ext".into()),
            (1, "PCR24".into(), "ext".into()),
            (2, "PCRWORD".into(), "ext".into()),
            (3, "PCRWORD".into(), ".text2".into()),
        ]
    );
    let e = sym(c, "ext");
    assert_eq!((e.section, e.class), (N_UNDEF, StorageClass::C_EXT));
    // Labels in .sect sections are C_STAT (the section is STYP_DATA, as bfd marks it).
    assert_eq!(sect(c, ".text2").flags, styp::DATA);
    assert_eq!(sym(c, "helper").class, StorageClass::C_STAT);
    assert_eq!(sym(c, "local").class, StorageClass::C_LABEL);
}

#[test]
fn direct_high_and_word_relocations() {
    let o = asm("\t.global ext\n\t.data\n\t.space 3\nvar:\t.word var, ext+3, $\n\t.text\n\tldp var\n\tldi var,r0\n\
                 \tldhi var,r1\n\tldpk @ext\n\tsti r0,@var+1\n\tldi ^var,r2\n\tor #var,r3\n");
    let c = &o.coff;
    assert_eq!(sect(c, ".data").data, vec![0, 0, 0, 3, 3, 5]);
    assert_eq!(
        relocs(c, ".data"),
        vec![(3, "RELLONG".into(), ".data".into()), (4, "RELLONG".into(), "ext".into()), (5, "RELLONG".into(), ".data".into())]
    );
    let t = &sect(c, ".text").data;
    assert_eq!(t[0], 0x5070_0000); // LDIU 0,DP (PARTMS8: 3 >> 16)
    assert_eq!(t[1], 0x0820_0003); // LDI @3,R0
    assert_eq!(t[2], 0x1FE1_0000); // LDHI 0,R1
    assert_eq!(t[3], 0x1F70_0000); // LDPK 0
    assert_eq!(t[4], 0x1520_0004); // STI R0,@4
    assert_eq!(t[5], 0x0862_0000); // LDI ^var → immediate, PARTMS8
    assert_eq!(t[6], 0x1063_0003); // OR #var → immediate, PARTLS16
    let r: Vec<(u32, String)> = relocs(c, ".text").into_iter().map(|(a, k, _)| (a, k)).collect();
    let want = [(0, "PARTMS8"), (1, "PARTLS16"), (2, "PARTMS8"), (3, "PARTMS8"), (4, "PARTLS16"), (5, "PARTMS8"), (6, "PARTLS16")];
    assert_eq!(r, want.iter().map(|(a, k)| (*a, k.to_string())).collect::<Vec<_>>());
    assert_eq!(relocs(c, ".text")[3].2, "ext");
}

#[test]
fn local_labels_sets_and_register_aliases() {
    let o = asm("FP\t.set AR3\nN\t.set LAST-FIRST\n\t.text\nFIRST:\n$1:\tldi *FP,r0\n\tb $1\n\tb $2\n$2:\tnop\n\
                 \t.newblock\n$1:\tb $1\nLAST:\n\t.word N\n");
    let c = &o.coff;
    let t = &sect(c, ".text").data;
    assert_eq!(t[0], 0x0840_C300); // LDI *AR3,R0
    assert_eq!(t[1], 0x6A00_FFFE); // b $1 → -2
    assert_eq!(t[2], 0x6A00_0000); // b $2 → next
    assert_eq!(t[4], 0x6A00_FFFF); // the second $1 (after .newblock) is itself
    assert_eq!(t[5], 5); // N = LAST - FIRST, a forward .set
    assert!(c.symbols.iter().all(|s| !s.name.starts_with('$')), "TI local labels are not in the symbol table");
    assert!(c.symbols.iter().all(|s| s.name != "FP"), "register aliases are not written");
    let n = sym(c, "N");
    assert_eq!((n.section, n.value, n.class), (N_ABS, 5, StorageClass::C_STAT));
}

#[test]
fn bss_usect_field_align_and_data_forms() {
    let o = asm("\t.global gbuf\n\t.bss buf,4\n\t.bss gbuf,2\nstk\t.usect \".stack\",16\n\t.data\n\t.field 3,4\n\
                 \t.field 1,4\n\t.field 0x12345678\n\t.byte -1,'A'\n\t.string \"hi\"\n\t.hword 0xFFFF\n\
                 \t.float 1.5, -2\n\t.ieee 1.0\n\t.ldouble 1.5\n\t.text\n\tnop\n\t.align 4\n\tnop\n");
    let c = &o.coff;
    assert_eq!(sect(c, ".bss").size, 6);
    assert_eq!(sect(c, ".stack").size, 16);
    assert_eq!(sect(c, ".stack").flags, styp::BSS);
    assert_eq!(
        sect(c, ".data").data,
        vec![0x13, 0x1234_5678, 0xFF, 0x41, 0x68, 0x69, 0xFFFF, 0x0040_0000, 0x0080_0000, 0x3F80_0000, 0x0040_0000, 0x4000_0000]
    );
    assert_eq!(sect(c, ".text").data, vec![0x0C80_0000, 0x0C80_0000, 0x0C80_0000, 0x0C80_0000, 0x0C80_0000]);
    assert_eq!(sect(c, ".text").alignment(), 4);
    let b = sym(c, "buf");
    assert_eq!((b.section, b.value, b.class), (3, 0, StorageClass::C_STAT));
    let g = sym(c, "gbuf");
    assert_eq!((g.section, g.value, g.class), (3, 4, StorageClass::C_EXT));
    assert_eq!(sym(c, "stk").class, StorageClass::C_STAT);
}

#[test]
fn parallel_on_two_lines_and_one_line() {
    let a = asm("\tldf *ar0++,r0\n||\tstf r1,*ar1++\n\tmpyf3 *ar0++,*ar1++,r0\n||\taddf3 r2,r3,r2\n");
    let b = asm("\tldf *ar0++,r0 || stf r1,*ar1++\n\tmpyf3 *ar0++,*ar1++,r0 || addf3 r2,r3,r2\n");
    assert_eq!(sect(&a.coff, ".text").data, sect(&b.coff, ".text").data);
    assert_eq!(sect(&a.coff, ".text").data.len(), 2);
}

#[test]
fn includes_conditionals_and_end() {
    let mut l = |n: &str, from: &str| -> Result<(String, String), String> {
        assert_eq!(from, "main.asm");
        match n {
            "defs.inc" => Ok(("inc/defs.inc".into(), "ONE\t.set 1\n$1:\t.word $1\n".into())),
            _ => Err("nope".into()),
        }
    };
    let src = "\t.data\n\t.copy \"defs.inc\"\n\t.include defs2\n";
    let e = assemble_with_loader(src, "main.asm", &AsmOptions::default(), &mut l).unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(e[0].to_string().starts_with("main.asm:3:11: error: .include: nope"), "{}", e[0]);
    let src = "\t.data\n\t.copy \"defs.inc\"\n\t.if ONE == 1\n\t.word 10\n\t.else\n\t.word 20\n\t.endif\n\
               \t.if .TMS320C40\n\t.word 30\n\t.endif\n\t.end\n\tthis is not assembled\n";
    let o = assemble_with_loader(src, "main.asm", &AsmOptions::default(), &mut l).unwrap();
    assert_eq!(sect(&o.coff, ".data").data, vec![0, 10, 30]);
}

#[test]
fn listing() {
    let o = assemble(
        "; demo\n\t.text\nstart:\tldi 5,r0\n\t.word 1,2\n",
        "t.asm",
        &AsmOptions { listing: true, ..Default::default() },
    )
    .unwrap();
    let l = o.listing.unwrap();
    assert!(l.contains("    3 0000 08600005  start:"), "{l}");
    assert!(l.contains("    4 0001 00000001  "), "{l}");
    assert!(l.contains("    4 0002 00000002"), "{l}");
}

#[test]
fn case_and_syntax_variants() {
    // Mnemonics, registers and directives are case-insensitive; labels with or without
    // `:`; `*`/`;` comment lines; hex/binary/char literals; `#` immediates.
    let o = asm("* header\n; also\n\t.TEXT\nLab\tLDI 030H,AR0 ; TI hex\nlab2:\tldi #0B390h,r1\n\tLdI 'a',R2\n\tldi 101b,r3\n");
    assert_eq!(sect(&o.coff, ".text").data, vec![0x0868_0030, 0x0861_B390, 0x0862_0061, 0x0863_0005]);
    assert_eq!(sym(&o.coff, "Lab").value, 0);
    assert_eq!(sym(&o.coff, "lab2").value, 1);
}

// ---------------------------------------------------------------------------------------
// Issue #17: what real C3x/C4x files need.

fn asm_err(src: &str) -> String {
    match assemble(src, "t.asm", &AsmOptions::default()) {
        Ok(_) => panic!("assembled: {src}"),
        Err(d) => d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n"),
    }
}

fn text_words(src: &str) -> Vec<u32> {
    sect(&asm(src).coff, ".text").data.clone()
}

#[test]
fn dos_end_of_file_mark_is_ignored_at_the_end_only() {
    let plain = text_words("\t.text\n\tldi 5,r0\n\t.end\n");
    assert_eq!(text_words("\t.text\r\n\tldi 5,r0\r\n\t.end\x1a"), plain, "glued to .end");
    assert_eq!(text_words("\t.text\r\n\tldi 5,r0\r\n\t.end\r\n\x1a\x1a"), plain);
    assert_eq!(text_words("\t.text\n\tldi 5,r0\n\x1a"), plain, "without .end");
    let e = asm_err("\t.text\n\tldi 5,r0\x1a\n\tldi 6,r0\n");
    assert!(e.contains("t.asm:2:") && e.contains("^Z"), "{e}");
}

#[test]
fn regalias_is_accepted() {
    let o = asm("\t.regalias\t; TI v5.x\n\t.text\n\tldi 1,r0\n");
    assert!(o.warnings.is_empty());
    assert!(asm_err("\t.regalias r0\n").contains("no operands"));
}

#[test]
fn asg_substitutes_wherever_a_symbol_may_appear() {
    let with = "\t.asg AR3, FP\n\t.asg 4, N\n\t.asg OFF, O\nOFF\t.set 2\nM\t.set N * 2\n\t.if N == 4\n\t.text\n\
                \tldi *+FP(O),r0\n\tldi *-FP(N),r1\n\taddi3 *+FP(N-3),r0,r2\n\tldi M,r3\n\trpts N-1\n\tnop\n\t.endif\n\
                \t.data\n\t.word N, O+1\n\t.space N\n";
    let without = "\t.text\n\tldi *+ar3(2),r0\n\tldi *-ar3(4),r1\n\taddi3 *+ar3(1),r0,r2\n\tldi 8,r3\n\trpts 3\n\tnop\n\
                   \t.data\n\t.word 4, 3\n\t.space 4\n";
    let (a, b) = (asm(with).coff, asm(without).coff);
    assert_eq!(sect(&a, ".text").data, sect(&b, ".text").data);
    assert_eq!(sect(&a, ".data").data, sect(&b, ".data").data);
    // A false .if on a substituted symbol skips its block; a label is not substituted.
    let o = asm("\t.asg 0, ON\n\t.if ON\n\t.bogus\n\t.endif\nON:\tnop\n");
    assert!(o.coff.symbols.iter().any(|s| s.name == "ON"));
    // Substitution that never ends is an error, not a hang.
    assert!(asm_err("\t.asg B, A\n\t.asg A, B\n\tldi A,r0\n").contains(".asg substitution does not end"));
}

#[test]
fn version_3x_is_c40_code_with_one_warning() {
    for v in [30, 31, 32] {
        let src = format!("\t.version {v}\n\t.version {v}\n\t.text\n\tldi 1,r0\n");
        let o = asm(&src);
        assert_eq!(o.warnings.len(), 1, "{:?}", o.warnings);
        assert!(o.warnings[0].message.contains("TMS320C3x source"), "{}", o.warnings[0]);
        assert_eq!(sect(&o.coff, ".text").data, text_words("\t.text\n\tldi 1,r0\n"));
    }
    assert!(asm("\t.version 40\n").warnings.is_empty());
    assert!(asm_err("\t.version 50\n").contains("30–33"));
}

#[test]
fn c3x_register_names_and_c31_instructions_are_errors() {
    for (r, c40) in [("ie", "DIE"), ("if", "IIF"), ("iof", "IIF")] {
        let e = asm_err(&format!("\t.version 31\n\t.text\n\tldi {r},r0\n"));
        assert!(e.contains("TMS320C3x") && e.contains(c40), "{e}");
    }
    // The C40's names still work.
    assert_eq!(text_words("\t.text\n\tldi die,r0\n\tldi iie,r1\n\tldi iif,r2\n"), vec![0x0800_0016, 0x0801_0017, 0x0802_0018]);
    for m in ["lopower", "maxspeed"] {
        assert!(asm_err(&format!("\t.text\n\t{m}\n")).contains("C31/C32"));
    }
}

#[test]
fn parallel_operands_modifying_the_same_ar_warn() {
    let warns = |s: &str| asm(&format!("\t.text\n{s}\n")).warnings.iter().map(|w| w.message.clone()).collect::<Vec<_>>();
    // C3x guide §13.4.2/13.4.3: both modify → warning; one modifies → none (defined).
    assert!(warns("\taddi3 *ar0++,*ar0++(ir0),r1")[0].contains("both indirect operands modify AR0"));
    assert!(warns("\tmpyf3 *ar2++(ir0),*ar2++,r0 || addf3 r0,r2,r2")[0].contains("modify AR2"));
    assert!(warns("\tldf *ar1++,r2 || ldf *ar1--,r3")[0].contains("modify AR1"));
    assert!(warns("\tldf *+ar0(1),r2 || stf r3,*ar0++").is_empty());
    assert!(warns("\taddi3 *ar0++,*+ar0(1),r1").is_empty());
    assert!(warns("\tldf *ar0++(ir0),r2 || ldf *+ar0(1),r3").is_empty());
    assert!(warns("\tmpyf3 *ar2++(ir0),*+ar2(1),r0 || addf3 r0,r2,r2").is_empty());
    // Same destination of both loads, same address of both stores.
    assert!(warns("\tldf *ar0,r2 || ldf *ar1,r2")[0].contains("same register"));
    assert!(warns("\tsti r1,*ar0 || sti r2,*ar0")[0].contains("same address"));
}

#[test]
fn ti_debug_directives_become_coff_symbols_and_line_numbers() {
    let src = "\t.file \"m.c\"\n\t.stag _pt,64\n\t.member _x,0,4,8,32\n\t.member _y,32,4,8,32\n\t.eos\n\
               \t.sym _f,_f,36,2,0\n\t.global _f\n\t.func 20\n_f:\n\t.sym _a,-2,4,9,32\n\t.sym _t,1,4,1,32\n\
               \t.line 1\n\tnop\n\t.block 21\n\t.line 3\n\tnop\n\tnop\n\t.endblock 22\n\t.line 4\n\trets\n\t.endfunc 23,000000000H\n";
    let c = asm(src).coff;
    let names: Vec<&str> = c.symbols.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(&names[..12], &[".file", "_pt", "_x", "_y", ".eos", "_f", ".bf", "_a", "_t", ".bb", ".eb", ".ef"]);
    assert_eq!(c.symbols[0].file_name(), Some("m.c"));
    assert_eq!(sym(&c, "_f").class, StorageClass::C_EXT);
    assert_eq!(sym(&c, "_f").typ, 36);
    assert_eq!(sym(&c, "_a").class, StorageClass(9));
    assert_eq!(sym(&c, "_pt").class, StorageClass(10));
    // _f appears once (not again among the globals).
    assert_eq!(names.iter().filter(|n| **n == "_f").count(), 1);
    let lines = c40_loader::coff::line_table(&c);
    let got: Vec<(u32, String, u32)> = lines.into_iter().map(|l| (l.addr, l.file, l.line)).collect();
    // `.func 20`: `.line n` is C line 20 + n − 1.
    assert_eq!(got, vec![(0, "m.c".into(), 20), (1, "m.c".into(), 22), (3, "m.c".into(), 23)]);
    let t = sect(&c, ".text");
    assert_eq!(t.lines[0].line, 0);
    // Errors name the directive.
    assert!(asm_err("\t.line 3\n").contains(".line outside a function"));
    assert!(asm_err("\t.func 3\n_g:\tnop\n").contains(".func without .endfunc"));
    assert!(asm_err("\t.eos\n").contains(".eos without"));
}

/// cl30 -g's structure records (TI assembly tools, "Symbolic Debugging Directives"; sizes
/// and offsets in bits, reference §1.7): the tag's aux `x_size` and `x_endndx` (the entry
/// after its `.eos`), members' values and aux sizes, a struct member's and a global's
/// `x_tagndx`, an array member's `x_dimen`. Indices by hand: every entry here has one aux
/// entry, so symbol k of the table is at index 2k (.file 0, _pt 2, _x 4, _y 6, .eos 8, _box 10).
#[test]
fn structure_records_become_tags_members_and_tag_indices() {
    let src = "\t.file \"s.c\"\n\t.stag _pt,64\n\t.member _x,0,6,8,32\n\t.member _y,32,4,8,32\n\t.eos\n\
               \t.stag _box,128\n\t.member _a,0,8,8,64,_pt\n\t.member _w,64,52,8,64,,2\n\t.eos\n\
               \t.utag _u,32\n\t.member _i,0,4,11,32\n\t.eos\n\
               \t.global _state\n\t.bss _state,4\n\t.sym _state,_state,8,2,128,_box\n";
    let c = asm(src).coff;
    let raw = |n: &str| match sym(&c, n).aux.first() {
        Some(c40_loader::coff::Aux::Raw(b)) => *b,
        other => panic!("{n}: {other:?}"),
    };
    let u32_at = |b: [u8; 18], o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
    let u16_at = |b: [u8; 18], o: usize| u16::from_le_bytes([b[o], b[o + 1]]);
    assert_eq!((sym(&c, "_pt").class, u16_at(raw("_pt"), 6), u32_at(raw("_pt"), 12)), (StorageClass(10), 64, 10));
    assert_eq!((sym(&c, "_y").class, sym(&c, "_y").value, u16_at(raw("_y"), 6)), (StorageClass(8), 32, 32));
    assert_eq!((sym(&c, "_box").class, u16_at(raw("_box"), 6), u32_at(raw("_box"), 12)), (StorageClass(10), 128, 18));
    assert_eq!((sym(&c, "_a").value, u32_at(raw("_a"), 0), u16_at(raw("_a"), 6)), (0, 2, 64));
    assert_eq!((sym(&c, "_w").value, u16_at(raw("_w"), 6), u16_at(raw("_w"), 8)), (64, 64, 2));
    assert_eq!((sym(&c, "_u").class, sym(&c, "_i").class), (StorageClass(12), StorageClass(11)));
    let eos: Vec<(u32, u32)> = c.symbols.iter().filter(|s| s.name == ".eos").map(|s| (s.value, u32_at(match s.aux.first() {
        Some(c40_loader::coff::Aux::Raw(b)) => *b,
        _ => [0; 18],
    }, 0))).collect();
    assert_eq!(eos, vec![(64, 2), (128, 10), (32, 18)]);
    // The global names _box (index 10) and keeps its size in bits.
    assert_eq!((sym(&c, "_state").class, sym(&c, "_state").typ, u32_at(raw("_state"), 0), u16_at(raw("_state"), 6)), (StorageClass::C_EXT, 8, 10, 128));
    // A tag that is not there, and nesting, are errors at the directive.
    assert!(asm_err("\t.member _a,0,8,8,64,_nope\n").contains("tag `_nope` is not defined"));
    assert!(asm_err("\t.stag _a,32\n\t.stag _b,32\n").contains("inside a structure"));
}
