//! The structure records `cl30 -g` writes (`.stag`/`.utag`, `.member`, `.eos`; TI's
//! assembly tools, "Symbolic Debugging Directives"; sizes and offsets in bits, reference
//! §1.7) for the struct/union types of the globals, and what they become in the linked
//! COFF: C_STRTAG 10 / C_UNTAG 12 with aux `x_size` (bits) and `x_endndx`, C_MOS 8 / C_MOU
//! 11 (value = offset in bits), C_EOS 102, a global naming its tag in aux `x_tagndx`.
//! Expected values are laid out by hand: every scalar one word (32 bits), no padding.

use crate::cc_common::*;
use c40_isr_kernel::cc::{self, BuildOptions, CcOptions};
use c40_loader::coff::{struct_fields, Aux, Coff, Field, StorageClass, Symbol};

/// struct pt = {float x; int y} (2 words); union num = {int i; float f} (1 word);
/// Box = {pt a @0; float w[3] @2; num n @5; pt *next @6; unsigned k @7} (8 words).
const SRC: &str = "struct pt { float x; int y; };\n\
    union num { int i; float f; };\n\
    typedef struct { struct pt a; float w[3]; union num n; struct pt *next; unsigned k; } Box;\n\
    Box state;\n\
    struct pt pts[2];\n\
    int plain;\n\
    void main(void) {\n\
      state.a.x = 0.125; state.a.y = -3; state.w[0] = 1.5; state.w[1] = -0.03125; state.w[2] = 4.0;\n\
      state.n.f = 2.0; state.next = &pts[1]; state.k = 7u; pts[1].x = -0.5; pts[0].y = 9; plain = 1;\n\
    }";

fn aux_bytes(s: &Symbol) -> [u8; 18] {
    match s.aux.first() {
        Some(Aux::Raw(b)) => *b,
        other => panic!("{}: no raw aux ({other:?})", s.name),
    }
}
fn tagndx(s: &Symbol) -> u32 {
    let b = aux_bytes(s);
    u32::from_le_bytes([b[0], b[1], b[2], b[3]])
}
fn xsize(s: &Symbol) -> u16 {
    let b = aux_bytes(s);
    u16::from_le_bytes([b[6], b[7]])
}
fn endndx(s: &Symbol) -> u32 {
    let b = aux_bytes(s);
    u32::from_le_bytes([b[12], b[13], b[14], b[15]])
}
fn pos(c: &Coff, name: &str) -> usize {
    c.symbols.iter().position(|s| s.name == name).unwrap_or_else(|| panic!("no symbol {name}"))
}

#[test]
fn struct_records_in_the_assembly() {
    let b = build(SRC);
    let want = "\t.stag\t_pt,64\n\t.member\t_x,0,6,8,32\n\t.member\t_y,32,4,8,32\n\t.eos\n\
        \t.utag\t_num,32\n\t.member\t_i,0,4,11,32\n\t.member\t_f,0,6,11,32\n\t.eos\n\
        \t.stag\t.fake0,256\n\t.member\t_a,0,8,8,64,_pt\n\t.member\t_w,64,54,8,96,,3\n\
        \t.member\t_n,160,9,8,32,_num\n\t.member\t_next,192,24,8,32,_pt\n\t.member\t_k,224,14,8,32\n\t.eos\n";
    assert!(b.asm.contains(want), "records missing:\n{}", b.asm);
    // The globals name their tags; `struct pt pts[2]` is DT_ARY of STRUCT (0x38), 128 bits.
    for l in ["\t.sym\t_state,_state,8,2,256,.fake0", "\t.sym\t_pts,_pts,56,2,128,_pt,2", "\t.sym\t_plain,_plain,4,2,32"] {
        assert!(b.asm.lines().any(|x| x == l), "missing {l:?}:\n{}", b.asm);
    }
}

#[test]
fn struct_records_in_the_linked_coff() {
    let c = build(SRC).out.coff;
    let idx = c.symbol_file_indices();
    let pt = pos(&c, "_pt");
    assert_eq!(c.symbols[pt].class, StorageClass::C_STRTAG);
    assert_eq!(c.symbols[pt].typ, 8);
    assert_eq!(xsize(&c.symbols[pt]), 64);
    // _pt, _x, _y, .eos: each with one aux entry, so the entry after .eos is 8 further.
    assert_eq!(endndx(&c.symbols[pt]), idx[pt] + 8);
    let (x, y, eos) = (&c.symbols[pt + 1], &c.symbols[pt + 2], &c.symbols[pt + 3]);
    assert_eq!((x.name.as_str(), x.class, x.value, x.typ, xsize(x)), ("_x", StorageClass::C_MOS, 0, 6, 32));
    assert_eq!((y.name.as_str(), y.class, y.value, y.typ, xsize(y)), ("_y", StorageClass::C_MOS, 32, 4, 32));
    assert_eq!((eos.name.as_str(), eos.class, eos.value, xsize(eos), tagndx(eos)), (".eos", StorageClass::C_EOS, 64, 64, idx[pt]));
    let num = pos(&c, "_num");
    assert_eq!((c.symbols[num].class, c.symbols[num].typ, xsize(&c.symbols[num])), (StorageClass::C_UNTAG, 9, 32));
    assert_eq!((c.symbols[num + 2].name.as_str(), c.symbols[num + 2].class, c.symbols[num + 2].value), ("_f", StorageClass::C_MOU, 0));
    let bx = pos(&c, ".fake0");
    assert_eq!((c.symbols[bx].class, xsize(&c.symbols[bx])), (StorageClass::C_STRTAG, 256));
    // Members naming tags: a → _pt, n → _num, next (a pointer) → _pt; w has dimension 3.
    let m = |n: &str| &c.symbols[(bx + 1..bx + 7).find(|&p| c.symbols[p].name == n).unwrap()];
    assert_eq!((m("_a").value, tagndx(m("_a")), xsize(m("_a"))), (0, idx[pt], 64));
    assert_eq!((m("_n").value, tagndx(m("_n"))), (160, idx[num]));
    assert_eq!((m("_next").value, m("_next").typ, tagndx(m("_next"))), (192, 24, idx[pt]));
    let w = aux_bytes(m("_w"));
    assert_eq!((m("_w").value, xsize(m("_w")), u16::from_le_bytes([w[8], w[9]])), (64, 96, 3));
    // The global keeps its tag through the link.
    let st = &c.symbols[pos(&c, "_state")];
    assert_eq!((st.class, st.typ, tagndx(st), xsize(st)), (StorageClass::C_EXT, 8, idx[bx], 256));
    // A scalar global has no aux entry (as before).
    assert!(c.symbols[pos(&c, "_plain")].aux.is_empty());
}

#[test]
fn struct_fields_flatten_the_objects() {
    let c = build(SRC).out.coff;
    let f = |p: &str, offset: u32, typ: u16, count: u32| Field { path: p.into(), offset, typ, count };
    assert_eq!(
        struct_fields(&c, pos(&c, "_state")).unwrap(),
        vec![f("a.x", 0, 6, 1), f("a.y", 1, 4, 1), f("w", 2, 6, 3), f("n.i", 5, 4, 1), f("n.f", 5, 6, 1), f("next", 6, 24, 1), f("k", 7, 14, 1)]
    );
    assert_eq!(struct_fields(&c, pos(&c, "_pts")).unwrap(), vec![f("[0].x", 0, 6, 1), f("[0].y", 1, 4, 1), f("[1].x", 2, 6, 1), f("[1].y", 3, 4, 1)]);
    assert_eq!(struct_fields(&c, pos(&c, "_plain")), None);
}

/// A self-referential list type is written once; a block's own `struct pt` (another type
/// with the same tag) gets a `.fake` name.
#[test]
fn self_reference_and_a_second_type_of_one_tag() {
    let b = build("struct node { int v; struct node *next; };\nstruct node head;\n\
        void main(void) { static struct node { float q; } other; other.q = 1.0; head.v = 1; }");
    assert_eq!(b.asm.matches("\t.stag\t_node,64\n").count(), 1, "{}", b.asm);
    assert!(b.asm.contains("\t.member\t_next,32,24,8,32,_node\n"), "{}", b.asm);
    assert!(b.asm.contains("\t.stag\t.fake0,32\n\t.member\t_q,0,6,8,32\n\t.eos\n"), "{}", b.asm);
}

/// `-g` (`CcOptions::debug`): the function records cl30 -g writes, as in TI's own v4.30
/// output (tests/fixtures/ti-corpus/fir_v430.asm: `.sym _fir,_fir,38,2,0`, `.func 5`,
/// `.sym _x,-2,22,9,32`, `.sym _acc,1,6,1,32`, `.line`, `.endfunc`). Types by hand
/// (reference §1.7): float 6, int 4, struct 8; a pointer adds 1 << 4 (float * = 22,
/// struct pt * = 24), a function 2 << 4 (float f() = 38, int f() = 36). Parameters are
/// C_ARG 9 at `*-FP(2+i)`, locals C_AUTO 1 at `*+FP(k)` in declaration order; sizes in bits.
/// Lines: `.func` names the definition's line (2), `.line N` is line 2 + N − 1.
#[test]
fn minus_g_describes_functions_parameters_and_locals() {
    let src = "struct pt { float x; int y; };\n\
        float scale(float *v, int n, struct pt *q)\n{\n    float acc = 0.0;\n    int i;\n    struct pt loc;\n    loc.x = 2.0;\n\
        for (i = 0; i < n; i++)\n        acc += v[i];\n    return acc * loc.x + q->x;\n}\n\
        float data[3] = { 1.0, 2.0, 3.0 };\nstruct pt g = { 0.5, 1 };\nfloat res;\n\
        int main(void)\n{\n    res = scale(data, 3, &g);\n    return 0;\n}\n";
    let opts = CcOptions { debug: true, ..Default::default() };
    let asm = cc::compile(src, "g.c", &opts).unwrap();
    let lines: Vec<&str> = asm.lines().collect();
    let at = lines.iter().position(|l| *l == "_scale:").expect("_scale:");
    assert_eq!(lines[at - 2..at], ["\t.sym\t_scale,_scale,38,2,0", "\t.func\t2"], "{asm}");
    assert_eq!(lines[at + 1..at + 4], ["\tPUSH\tFP", "\tLDI\tSP,FP", "\tADDI\t4,SP"], "{asm}");
    assert_eq!(
        lines[at + 4..at + 10],
        [
            "\t.sym\t_v,-2,22,9,32",
            "\t.sym\t_n,-3,4,9,32",
            "\t.sym\t_q,-4,24,9,32,_pt",
            "\t.sym\t_acc,1,6,1,32",
            "\t.sym\t_i,2,4,1,32",
            "\t.sym\t_loc,3,8,1,64,_pt",
        ],
        "{asm}"
    );
    for l in ["\t.file\t\"g.c\"", "\t.line\t3", "\t.line\t8", "\t.endfunc\t11", "\t.sym\t_main,_main,36,2,0", "\t.func\t15", "\t.endfunc\t19"] {
        assert!(lines.contains(&l), "missing {l:?}:\n{asm}");
    }
    // Without -g the assembly has none of them (as before).
    let plain = cc::compile(src, "g.c", &CcOptions::default()).unwrap();
    assert!(!plain.contains(".func") && !plain.contains(",9,32") && !plain.contains(".line"), "{plain}");

    // Linked: .bf/.ef around the function's group, the arguments and locals in it, C lines.
    let mut loader = cc::memory_loader(headers());
    let b = cc::build_full(src, "g.c", CMD, "t.cmd", &BuildOptions { cc: opts, ..Default::default() }, &mut loader).unwrap();
    let c = &b.link.coff;
    let f = pos(c, "_scale");
    let group: Vec<(&str, StorageClass, u32, u16)> = c.symbols[f + 1..f + 8].iter().map(|s| (s.name.as_str(), s.class, s.value, s.typ)).collect();
    assert_eq!(
        group,
        [
            (".bf", StorageClass::C_FCN, c.symbols[f].value, 0),
            ("_v", StorageClass::C_ARG, (-2i32) as u32, 22),
            ("_n", StorageClass::C_ARG, (-3i32) as u32, 4),
            ("_q", StorageClass::C_ARG, (-4i32) as u32, 24),
            ("_acc", StorageClass::C_AUTO, 1, 6),
            ("_i", StorageClass::C_AUTO, 2, 4),
            ("_loc", StorageClass::C_AUTO, 3, 8),
        ]
    );
    assert_eq!(c.symbols[f].typ, 38);
    assert_eq!(tagndx(&c.symbols[pos(c, "_loc")]), c.symbol_file_indices()[pos(c, "_pt")]);
    let lt: Vec<(String, u32)> = c40_loader::coff::line_table(c).into_iter().filter(|l| l.func == "_scale").map(|l| (l.file, l.line)).collect();
    // each statement's line once, in code order (the for loop's test and step are line 8)
    let first: Vec<u32> = lt.iter().map(|l| l.1).collect();
    assert!(lt.iter().all(|l| l.0 == "g.c"), "{lt:?}");
    for n in [4, 7, 8, 9, 10] {
        assert!(first.contains(&n), "line {n} missing: {lt:?}");
    }
}
