//! Structs and unions: layout and `sizeof` (cl30's: members in order, one word per scalar,
//! no padding; a union as large as its largest member), member access on globals, locals
//! and through pointers, initializers, struct assignment, and the errors. Expected values
//! are worked out by hand from that layout, or computed in Rust.

use crate::cc_common;
use c40_emulator::float::F40;
use c40_isr_kernel::cc::{self, CcOptions};
use cc_common::*;

fn ints(m: &Machine, sym: &str, n: u32) -> Vec<i32> {
    (0..n).map(|k| m.at(sym, k) as i32).collect()
}

/// The value of a C40 single in memory (exact for the dyadic values used here).
fn flt(m: &Machine, sym: &str, k: u32) -> f64 {
    F40::from_single(m.at(sym, k)).to_f64()
}

#[test]
fn layout_and_sizeof() {
    // struct P {int; float; int[3]} = 1+1+3 = 5 words, offsets 0, 1, 2.
    // struct Q {char; struct P; union U; P *} with union U {int; float[4]; struct P} = 5.
    // Q = 1 + 5 + 5 + 1 = 12; offsets c 0, p 1, u 6, next 11.
    let m = run("struct P { int a; float f; int v[3]; };\n\
        union U { int i; float w[4]; struct P p; };\n\
        struct Q { char c; struct P p; union U u; struct Q *next; };\n\
        typedef struct { int x, y; } Pair;\n\
        struct P arr[4];\n struct Q q; union U u; Pair pr;\n int r[12];\n\
        void main(void) {\n\
          r[0] = sizeof(struct P); r[1] = sizeof(union U); r[2] = sizeof(struct Q); r[3] = sizeof(Pair);\n\
          r[4] = sizeof arr; r[5] = sizeof arr[1]; r[6] = sizeof q.u.w;\n\
          r[7] = (int)&q.p.v[2] - (int)&q; r[8] = (int)&q.u - (int)&q; r[9] = (int)&q.next - (int)&q;\n\
          r[10] = (int)&u.w[3] - (int)&u.p.v[1]; r[11] = (int)&arr[3].f - (int)arr;\n\
        }");
    assert_eq!(ints(&m, "_r", 12), vec![5, 5, 12, 2, 20, 5, 4, 5, 6, 11, 0, 16]);
    // The objects are reserved with those sizes.
    for want in ["\t.bss\t_arr,20", "\t.bss\t_q,12", "\t.bss\t_u,5", "\t.bss\t_pr,2"] {
        assert!(m.asm.lines().any(|l| l == want), "missing {want:?}");
    }
}

#[test]
fn members_of_globals_locals_and_pointers() {
    let m = run("struct S { int a; int b[3]; float f; };\n\
        struct S g; int r[10];\n\
        static struct S sg;\n\
        void fill(struct S *p, int k) { p->a = k; p->b[0] = k + 1; p->b[2] = k * 10; p->f = 2.5; }\n\
        void main(void) {\n\
          struct S l; struct S *p; int i;\n\
          g.a = 7; g.b[1] = 8; g.a += 5; g.b[1]++; --g.b[1]; g.b[1] <<= 2;\n\
          l.a = 3; for (i = 0; i < 3; i++) l.b[i] = i * i; l.a *= l.b[2];\n\
          p = &sg; fill(p, 4); fill(&l, l.a);\n\
          r[0] = g.a; r[1] = g.b[1]; r[2] = l.a; r[3] = l.b[0]; r[4] = l.b[2];\n\
          r[5] = sg.a + sg.b[0] + sg.b[2]; r[6] = (int)(sg.f * 4.0); r[7] = p->b[2]++; r[8] = sg.b[2];\n\
          r[9] = *&l.b[1] + (&l.b[0])[2];\n\
        }");
    // g.a = 7 + 5 = 12; g.b[1] = ((8 + 1) - 1) << 2 = 32; l.a = 3 * (2*2) = 12, then
    // fill(&l, 12): a = 12, b[0] = 13, b[2] = 120 (b[1] stays 1); sg: 4, 5, 40, f = 2.5.
    assert_eq!(ints(&m, "_r", 10), vec![12, 32, 12, 13, 120, 4 + 5 + 40, 10, 40, 41, 1 + 120]);
}

#[test]
fn linked_list_walked_with_arrow() {
    let m = run("struct node { int v; struct node *next; };\n\
        struct node n1, n2, n3; int sum = 0, count = 0, last, second;\n\
        void main(void) {\n\
          struct node *p;\n\
          n1.v = 10; n2.v = 200; n3.v = 3000;\n\
          n1.next = &n2; n2.next = &n3; n3.next = 0;\n\
          second = n1.next->v; last = n1.next->next->v;\n\
          for (p = &n1; p; p = p->next) { sum += p->v; count++; }\n\
        }");
    assert_eq!(m.int("_sum"), 3210);
    assert_eq!(m.int("_count"), 3);
    assert_eq!(m.int("_second"), 200);
    assert_eq!(m.int("_last"), 3000);
}

#[test]
fn arrays_of_structs_and_pointer_steps() {
    // struct T is 3 words: p + 1 steps 3 words, p2 - p1 counts structs.
    let m = run("struct T { int k; int sq; int cube; };\n\
        struct T t[5]; int r[6];\n\
        void main(void) {\n\
          struct T *p, *q; int i;\n\
          for (i = 0; i < 5; i++) { t[i].k = i; t[i].sq = i * i; t[i].cube = i * i * i; }\n\
          p = t; q = p + 3;\n\
          r[0] = q->cube; r[1] = (p + 4)->sq; r[2] = q - p; r[3] = (int)q - (int)p;\n\
          p++; r[4] = p->k; r[5] = (*(q - 1)).sq;\n\
        }");
    assert_eq!(ints(&m, "_r", 6), vec![27, 16, 3, 9, 1, 4]);
}

#[test]
fn iir_state_struct_updated_in_a_loop() {
    // A second-order section (direct form II) whose coefficients and state are struct
    // members; the coefficients and inputs are dyadic so every step is exact in the C40's
    // single format and in f32, and the Rust f32 computation must match bit for value.
    let m = run("typedef struct { float b0, b1, b2, a1, a2; } Coef;\n\
        typedef struct { float w1, w2; } State;\n\
        typedef struct biquad { Coef c; State s; } Biquad;\n\
        Biquad bq = { { 0.5, 0.25, 0.125, -0.5, 0.25 }, { 0.0, 0.0 } };\n\
        float y[8];\n\
        float step(Biquad *q, float x) {\n\
          float w, out;\n\
          w = x - q->c.a1 * q->s.w1 - q->c.a2 * q->s.w2;\n\
          out = q->c.b0 * w + q->c.b1 * q->s.w1 + q->c.b2 * q->s.w2;\n\
          q->s.w2 = q->s.w1; q->s.w1 = w;\n\
          return out;\n\
        }\n\
        void main(void) { int n; for (n = 0; n < 8; n++) y[n] = step(&bq, (float)(n == 0 ? 4 : n % 3)); }");
    let (b0, b1, b2, a1, a2) = (0.5f32, 0.25f32, 0.125f32, -0.5f32, 0.25f32);
    let (mut w1, mut w2) = (0f32, 0f32);
    for n in 0..8u32 {
        let x = if n == 0 { 4.0 } else { (n % 3) as f32 };
        let w = x - a1 * w1 - a2 * w2;
        let out = b0 * w + b1 * w1 + b2 * w2;
        w2 = w1;
        w1 = w;
        assert_eq!(flt(&m, "_y", n), out as f64, "y[{n}]");
    }
    // The state was written back through the pointer: bq = {c (5 words), w1, w2}.
    assert_eq!(flt(&m, "_bq", 5), w1 as f64);
    assert_eq!(flt(&m, "_bq", 6), w2 as f64);
}

#[test]
fn global_and_static_initializers() {
    // Words: s = {1, 2.0, {3, 4}, 0.0 (missing), ptr}; float zero is the word 0x80000000.
    let m = run("struct In { int x, y; };\n\
        struct S { int a; float f; struct In in; float g; int *p; };\n\
        int target[2];\n\
        struct S s = { 1, 2.0, { 3, 4 } };\n\
        struct S t = { -5, 0.5, { 6 }, 1.5, &target[1] };\n\
        struct In arr[3] = { { 1, 2 }, { 3 } };\n\
        union U { float f; int i[2]; } u = { 0.25 };\n\
        int r[3];\n\
        void main(void) { static struct In si = { 9, 10 }; target[1] = 77; r[0] = si.x * si.y; r[1] = *t.p; r[2] = t.in.y; }");
    let words = |sym: &str, n: u32| (0..n).map(|k| m.at(sym, k)).collect::<Vec<u32>>();
    let one_half = cc_common::st(c("0.5"));
    assert_eq!(words("_s", 4), vec![1, cc_common::st(c("2.0")), 3, 4]);
    assert_eq!(m.at("_s", 4), 0x8000_0000, "missing float member is float zero");
    assert_eq!(m.at("_s", 5), 0, "missing pointer member is null");
    assert_eq!(words("_t", 5), vec![(-5i32) as u32, one_half, 6, 0, cc_common::st(c("1.5"))]);
    assert_eq!(m.at("_t", 5), m.addr("_target") + 1);
    assert_eq!(words("_arr", 6), vec![1, 2, 3, 0, 0, 0]);
    assert_eq!(words("_u", 2), vec![cc_common::st(c("0.25")), 0]);
    assert_eq!(ints(&m, "_r", 3), vec![90, 77, 0]);
}

#[test]
fn missing_elements_are_zeros_of_their_own_type() {
    // The zero of a float is the word 0x80000000 (the word 0 is 1.0): a missing row of a
    // float matrix, or a missing struct element with a float member, is float zeros.
    let m = run("struct P { int n; float x; };\n\
        float mat[2][2] = { { 1.0 } };\n\
        struct P ps[2] = { { 1, 2.0 } };\n\
        void main(void) { }");
    let one = cc_common::st(c("1.0"));
    assert_eq!((0..4).map(|k| m.at("_mat", k)).collect::<Vec<_>>(), vec![one, 0x8000_0000, 0x8000_0000, 0x8000_0000]);
    assert_eq!((0..4).map(|k| m.at("_ps", k)).collect::<Vec<_>>(), vec![1, cc_common::st(c("2.0")), 0, 0x8000_0000]);
}

#[test]
fn local_initializers() {
    let m = run("struct In { int x, y; };\n\
        struct S { int a; struct In in[2]; float f; };\n\
        struct K { const int id; int v; } k0 = { 3, 4 };\n\
        int r[8]; float rf;\n\
        void main(void) {\n\
          struct S l = { 11, { { 1, 2 }, { 3 } } };\n\
          struct S copy = l;\n\
          struct K k1 = k0;\n\
          l.a = 0;\n\
          r[0] = l.a; r[1] = copy.a; r[2] = copy.in[0].x; r[3] = copy.in[0].y; r[4] = copy.in[1].x;\n\
          r[5] = copy.in[1].y; r[6] = copy.f == 0.0; rf = copy.f; r[7] = k1.id * k1.v;\n\
        }");
    assert_eq!(ints(&m, "_r", 8), vec![0, 11, 1, 2, 3, 0, 1, 12]);
    assert_eq!(m.word("_rf"), 0x8000_0000);
}

#[test]
fn struct_assignment_copies_every_word() {
    let m = run("struct V { int n; float x[3]; struct V *self; };\n\
        struct V a = { 5, { 1.5, -2.25, 3.0 } }, b, arr[3];\n\
        int r[8]; int k = 0;\n\
        struct V *next(void) { k++; return &arr[k]; }\n\
        void main(void) {\n\
          struct V loc, *p;\n\
          a.self = &a;\n\
          b = a;\n\
          loc = b; loc.n = 6;\n\
          p = &arr[0]; *p = loc;\n\
          *next() = a;\n\
          arr[2] = *p; arr[2].n += 1;\n\
          r[0] = b.n; r[1] = (int)(b.x[1] * 4.0); r[2] = b.self == &a; r[3] = arr[0].n;\n\
          r[4] = arr[1].n; r[5] = k; r[6] = arr[2].n; r[7] = (int)(arr[2].x[2] + arr[1].x[0] * 2.0);\n\
        }");
    // next() runs once (k = 1, arr[1] = a); arr[2] = arr[0] = loc (n 6) then n 7.
    assert_eq!(ints(&m, "_r", 8), vec![5, -9, 1, 6, 5, 1, 7, 6]);
    for (k, w) in [(1u32, "1.5"), (2, "-2.25"), (3, "3.0")] {
        assert_eq!(m.at("_b", k), cc_common::st(c(w)), "b.x[{}]", k - 1);
    }
}

#[test]
fn incomplete_types_through_pointers_and_tag_scopes() {
    let m = run("struct later;\n\
        struct later *lp;\n\
        struct later { int v; struct later *self; };\n\
        struct later obj = { 42 };\n\
        int r[3];\n\
        void main(void) {\n\
          lp = &obj; obj.self = lp;\n\
          r[0] = lp->self->v;\n\
          { struct later { float a, b, c; } inner; r[1] = sizeof inner; }\n\
          r[2] = sizeof(struct later);\n\
        }");
    assert_eq!(ints(&m, "_r", 3), vec![42, 3, 2]);
}

#[test]
fn struct_globals_get_coff_struct_and_union_types() {
    // T_STRUCT 8, T_UNION 9; DT_ARY (3) and DT_PTR (1) derivations from bit 4 as for
    // scalars: an array of structs is 0x38, a pointer to a union 0x19.
    let src = "struct S { int a; float f; };\n union U { int i; float f; };\n\
        struct S s; struct S sa[4]; union U u; union U *up;\n void main(void) { }\n";
    let asm = cc::compile(src, "t.c", &CcOptions::default()).unwrap();
    // Each names its tag as cl30 -g does (cc17: the structure records), an array its length.
    for want in ["\t.sym\t_s,_s,8,2,64,_S", "\t.sym\t_sa,_sa,56,2,256,_S,4", "\t.sym\t_u,_u,9,2,32,_U", "\t.sym\t_up,_up,25,2,32,_U"] {
        assert!(asm.lines().any(|l| l == want), "missing {want:?} in\n{asm}");
    }
}

/// (source, `line:col`, text the message must contain)
const ERRORS: &[(&str, &str, &str)] = &[
    ("struct S { int a; };\nstruct S s;\nvoid main(void) { s.b = 1; }\n", "3:21", "`struct S` has no member named `b`"),
    ("int x;\nvoid main(void) { x.a = 1; }\n", "2:20", "`.` needs a struct or union, not `int`"),
    ("struct S { int a; };\nstruct S s;\nvoid main(void) { s->a = 1; }\n", "3:20", "`->` needs a pointer to a struct or union, not `struct S`"),
    ("struct S { int a; };\nstruct S *p;\nvoid main(void) { p.a = 1; }\n", "3:20", "(use `->` on a pointer)"),
    ("struct S;\nstruct S s;\nvoid main(void) { }\n", "2:10", "`s` has the incomplete type `struct S`"),
    ("struct S;\nstruct S *p;\nvoid main(void) { p->a = 1; }\n", "3:20", "`struct S` is an incomplete type"),
    ("struct S;\nvoid main(void) { struct S l; }\n", "2:28", "`l` has the incomplete type `struct S`"),
    ("struct B { int a : 3; };\n", "1:18", "bit-fields are not supported"),
    ("struct S { int a; };\nvoid f(struct S s);\n", "2:17", "passing `struct S` by value is not supported: pass a pointer to the struct"),
    ("struct S { int a; };\nstruct S f(void);\n", "2:10", "returning `struct S` by value is not supported"),
    ("struct S { int a; };\nstruct S s;\nint g();\nvoid main(void) { g(s); }\n", "4:21", "pass a pointer to the struct"),
    ("struct S { int a; };\nstruct T { int a; };\nstruct S s; struct T t;\nvoid main(void) { s = t; }\n", "4:23", "cannot convert `struct T` to `struct S`"),
    ("struct S { int a; int a; };\n", "1:23", "duplicate member `a`"),
    ("struct S { int a; };\nstruct S { int b; };\n", "2:1", "redefinition of `struct S`"),
    ("struct S { int a; };\nunion S *p;\n", "2:1", "`S` was declared as a struct, used here as a union"),
    ("struct S { int a; };\nstruct S s = { 1, 2 };\n", "2:14", "too many initializers for `struct S`"),
    ("union U { int a; float f; };\nunion U u = { 1, 2.0 };\n", "2:13", "a union initializer sets its first member only"),
    ("struct S { int a; };\nstruct S s;\nint x;\nvoid main(void) { x = s + 1; }\n", "4:25", "invalid operands to `+`: `struct S` and `int`"),
    ("struct S { int a; };\nstruct S s;\nvoid main(void) { s += s; }\n", "3:21", "`+=` needs numbers, not `struct S`"),
    ("struct S { struct S inner; };\n", "1:21", "member `inner` has the incomplete type `struct S`"),
    ("struct S { int a; };\nstruct S s;\nint x;\nvoid main(void) { x = (int)s; }\n", "4:23", "cannot cast `struct S`"),
    ("struct S { int a, b; };\nstruct S t[2] = { 1, 2 };\n", "2:19", "`struct S` needs a brace-enclosed initializer"),
    ("struct S { int a; };\nstruct S s, t;\nvoid main(void) { s = t = s; }\n", "3:25", "must be an object"),
    ("struct S { int; };\n", "1:12", "a struct member needs a name"),
    ("struct S { struct T { int x; }; };\n", "1:1", "a struct needs at least one named member"),
    ("struct S { int a; struct { const int k; } in; };\nstruct S s, t;\nvoid main(void) { s = t; }\n", "3:21", "has the `const` member `in.k`"),
];

#[test]
fn struct_mistakes_give_one_error_at_file_line_col() {
    crate::cc_common::assert_one_error_each(ERRORS);
}

/// C89 §3.7.2: `struct S s;` at file scope is a tentative definition; the type completed
/// later in the file gives its size. S = {int a; float f; int v[2]} = 4 words, and the
/// global declared between them (`after`) is not overlapped: s.v[1] = 7 and after = 99.
#[test]
fn tentative_struct_definition_completed_later() {
    let m = run("struct S s;\nint after;\nstruct S { int a; float f; int v[2]; };\nint r[3];\n\
        void main(void) { after = 99; s.a = 5; s.v[1] = 7; s.f = 0.5; r[0] = sizeof s; r[1] = s.a + s.v[1]; r[2] = after; }");
    assert_eq!(ints(&m, "_r", 3), vec![4, 12, 99]);
    assert_eq!((m.at("_s", 0), m.at("_s", 3), flt(&m, "_s", 1)), (5, 7, 0.5));
    for want in ["\t.bss\t_s,4", "\t.sym\t_s,_s,8,2,128,_S"] {
        assert!(m.asm.lines().any(|l| l == want), "missing {want:?}:\n{}", m.asm);
    }
    // Never completed, or with internal linkage (§3.7.2 forbids an incomplete one): one
    // error where it was declared.
    crate::cc_common::assert_one_error_each(&[
        ("struct S s;\nint x;\n", "1:10", "`s` has the incomplete type `struct S` at the end of the file"),
        ("struct S;\nstatic struct S s;\nstruct S { int a; };\n", "2:17", "`s` has the incomplete type `struct S`"),
        ("struct S s = { 1 };\nstruct S { int a; };\n", "1:10", "`s` has the incomplete type `struct S`"),
    ]);
}

/// A tag first declared in a prototype's parameter list is local to that prototype (C89
/// §3.1.2.1): a warning there, and the later file-scope `struct T` is another type — the
/// call passing one warns at the argument, the definition with the file-scope type is a
/// conflicting redeclaration (as gcc: "declared inside parameter list", "conflicting types").
#[test]
fn a_tag_declared_in_a_parameter_list_is_local_to_it() {
    let src = "void f(struct T *p);\nstruct T { int a; };\nstruct T t;\nvoid main(void) { f(&t); }\n";
    let mut l = cc::memory_loader(vec![]);
    let c = cc::compile_full(src, "p.c", &CcOptions::default(), &mut l).unwrap();
    let w: Vec<String> = c.warnings.iter().map(|d| d.to_string()).collect();
    assert!(w.iter().any(|m| m.starts_with("p.c:1:8: warning: `struct T` declared inside a parameter list")), "{w:?}");
    assert!(w.iter().any(|m| m.starts_with("p.c:4:21: warning: argument 1 from `struct T *` to `struct T *`: incompatible pointer types (two different types")), "{w:?}");
    crate::cc_common::assert_one_error_each(&[(
        "void f(struct T *p);\nstruct T { int a; };\nvoid f(struct T *p) { p->a = 1; }\n",
        "3:6",
        "conflicting types for `f`",
    )]);
    // Declared before the prototype, the tag is the file's: no warning, and the call is fine.
    let ok = "struct T;\nvoid f(struct T *p);\nstruct T { int a; };\nstruct T t;\nvoid f(struct T *p) { p->a = 4; }\nvoid main(void) { f(&t); }\n";
    let c = cc::compile_full(ok, "q.c", &CcOptions::default(), &mut l).unwrap();
    assert!(c.warnings.is_empty(), "{:?}", c.warnings.iter().map(|d| d.to_string()).collect::<Vec<_>>());
    let m = run(ok);
    assert_eq!(m.int("_t"), 4);
}

/// C89 §3.1.2.1: a tag declared in a function *definition*'s parameter list has the block
/// scope of the body, so the body's `struct T` is the parameter's type (gcc and cl30 accept
/// it, with a warning that the tag is not visible outside). After the definition the tag is
/// gone: a file-scope `struct T` is a new type, not a redefinition. `f` gets a pointer to a
/// layout-compatible struct through `void *`: 41 + 1 = 42 by hand.
#[test]
fn a_tag_declared_in_a_definitions_parameter_list_is_visible_in_its_body() {
    let src = "int f(struct T { int a; } *p) { struct T t; t.a = 1; return p->a + t.a; }\n\
               struct U { int a; } g = { 41 };\nstruct T { float z; } later;\nint r;\n\
               void main(void) { r = f((void *)&g); later.z = 0.5; }\n";
    let mut l = cc::memory_loader(vec![]);
    let c = cc::compile_full(src, "p.c", &CcOptions::default(), &mut l).unwrap();
    let w: Vec<String> = c.warnings.iter().map(|d| d.to_string()).collect();
    assert!(
        w.iter().any(|m| m.starts_with("p.c:1:7: warning: `struct T` declared inside a parameter list is visible only in this function definition")),
        "{w:?}"
    );
    let m = run(src);
    assert_eq!(m.int("_r"), 42);
    // A prototype's list tag stays local to the prototype (as before): the body of a later
    // definition cannot name it.
    crate::cc_common::assert_one_error_each(&[(
        "int h(struct V { int a; } *p);\nint k(void) { struct V v; v.a = 1; return v.a; }\n",
        "2:24",
        "`v` has the incomplete type `struct V`",
    )]);
}
