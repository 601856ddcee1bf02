//! The structure records `cl30 -g` writes (`.stag`/`.utag`, `.member`, `.eos`; TI's
//! assembly tools, "Symbolic Debugging Directives"; sizes and offsets in bits, reference
//! §1.7) for the struct/union types of the globals, and what they become in the linked
//! COFF: C_STRTAG 10 / C_UNTAG 12 with aux `x_size` (bits) and `x_endndx`, C_MOS 8 / C_MOU
//! 11 (value = offset in bits), C_EOS 102, a global naming its tag in aux `x_tagndx`.
//! Expected values are laid out by hand: every scalar one word (32 bits), no padding.

use crate::cc_common::*;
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
