//! Property tests: the compiler never panics on random or mutated C (it returns a
//! diagnostic or assembly, and its assembly always assembles); random integer and float
//! expression programs compute, on the emulator, exactly what the C40 model computes.

use crate::cc_common;
use c40_emulator::float::F40;
use c40_isr_kernel::asm::{self, AsmOptions};
use c40_isr_kernel::cc::{self, CcOptions};
use cc_common::*;
use proptest::prelude::*;

const KERNELS: [&str; 3] = [
    include_str!("../../kernels/C40SDOF.C"),
    include_str!("../../kernels/C40DDOF.C"),
    include_str!("../../kernels/C40DDOFF.C"),
];

const FRAGMENTS: &[&str] = &[
    "int", "float", "double", "char", "unsigned", "long", "short", "void", "volatile", "const", "static", "extern", "typedef", "enum",
    "struct", "if", "else", "while", "do", "for", "switch", "case", "default", "break", "continue", "return", "goto", "sizeof", "asm",
    "x", "y", "main", "c_int04", "sqrt", "f", "T", "(", ")", "{", "}", "[", "]", ";", ",", "=", "+", "-", "*", "/", "%", "<<", ">>",
    "<", ">", "<=", ">=", "==", "!=", "&", "|", "^", "~", "!", "&&", "||", "?", ":", "++", "--", "+=", "<<=", "...", ".", "->", "0",
    "1", "7", "0x7FFFFFFF", "0xB0000301", "2.5", "1e-8", "1.33226763e-015", "'a'", "'\\n'", "\"str\"", "\"\\x41\"", "\n", "\n#define ",
    "\n#if ", "\n#ifdef ", "\n#else\n", "\n#endif\n", "\n#undef ", "\n#include \"carrier.h\"\n", "#", "##", "\\\n", "/*", "*/", "//", "@",
    "$", "\u{e9}", "\t", " ", "defined", "__LINE__", "__FILE__", "DM1_RESET", "F(", "(void *)", "(float)", "*DM1_ROUTE",
];

fn compile(src: &str) -> Result<String, Vec<cc::Diagnostic>> {
    let mut l = cc::memory_loader(headers());
    cc::compile_full(src, "p.c", &CcOptions { listing: true, ..Default::default() }, &mut l).map(|c| c.asm)
}

/// Whatever comes in: no panic, no internal error, and generated code assembles.
fn check(src: &str) {
    match compile(src) {
        Ok(asm_text) => {
            if !src.contains("asm") {
                if let Err(d) = asm::assemble(&asm_text, "p.asm", &AsmOptions::default()) {
                    panic!("generated assembly does not assemble: {}\n--- source ---\n{src}\n--- asm ---\n{asm_text}", d[0]);
                }
            }
        }
        Err(d) => {
            assert!(!d.is_empty());
            for x in &d {
                assert!(!x.message.contains("internal compiler error"), "{x}\n--- source ---\n{src}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn token_soup_never_panics(frags in prop::collection::vec(prop::sample::select(FRAGMENTS), 0..120)) {
        check(&frags.join(" "));
    }

    #[test]
    fn arbitrary_text_never_panics(s in "\\PC{0,300}") {
        check(&s);
    }

    #[test]
    fn mutated_kernels_never_panic(k in 0usize..3, edits in prop::collection::vec((0.0f64..1.0, 0usize..40, prop::sample::select(FRAGMENTS)), 1..6)) {
        let mut s: Vec<char> = KERNELS[k].chars().collect();
        for (pos, len, ins) in edits {
            let at = ((s.len() as f64) * pos) as usize;
            let end = (at + len % 12).min(s.len());
            if len % 3 == 0 {
                s.splice(at..end, ins.chars());
            } else if len % 3 == 1 {
                s.drain(at..end);
            } else {
                s.splice(at..at, ins.chars());
            }
        }
        check(&s.into_iter().collect::<String>());
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_crash() {
    for src in [
        format!("int x = {}1{};", "(".repeat(5000), ")".repeat(5000)),
        format!("int x = 1{};", " + 1".repeat(20000)),
        format!("void main(void) {{ {} }}", "{".repeat(3000)),
        format!("int {}p;", "*".repeat(5000)),
        format!("void main(void) {{ int x; x = {}1; }}", "-".repeat(5000)),
        format!("int x = {}1{};", "{".repeat(3000), "}".repeat(3000)),
        format!("#define A(x) x\nint y = {}1{};", "A(".repeat(3000), ")".repeat(3000)),
        format!("void main(void) {{ int a[2]; a{}; }}", "[0]".repeat(5000)),
        format!("void main(void) {{ {} }}", "if (1) ".repeat(3000) + ";"),
    ] {
        check(&src);
    }
    // Exponential macros stop at the expansion limit.
    check("#define A x x\n#define B A A\n#define C B B\n#define D C C\n#define E D D\n#define F E E\n#define G F F\n#define H G G\n#define I H H\n#define J I I\n#define K J J\n#define L K K\n#define M L L\n#define N M M\n#define O N N\n#define P O O\n#define Q P P\n#define R Q Q\n#define S R R\n#define U S S\n#define V U U\nint v = V;\n");
}

// ------------------------------------------------------------------ random expressions

#[derive(Clone, Debug)]
enum IE {
    Var(usize),
    Const(i32),
    Un(u8, Box<IE>),
    Bin(u8, Box<IE>, Box<IE>),
    Shift(bool, Box<IE>, u32),
    Cond(Box<IE>, Box<IE>, Box<IE>),
    Call(Box<IE>),
}

const IOPS: [&str; 13] = ["+", "-", "*", "&", "|", "^", "<", "<=", "==", "!=", "&&", "||", "/"];

fn ie() -> impl Strategy<Value = IE> {
    let leaf = prop_oneof![(0usize..4).prop_map(IE::Var), prop_oneof![-40i32..40, any::<i32>()].prop_map(IE::Const)];
    leaf.prop_recursive(6, 48, 3, |inner| {
        prop_oneof![
            (0u8..3, inner.clone()).prop_map(|(o, a)| IE::Un(o, Box::new(a))),
            (0u8..IOPS.len() as u8, inner.clone(), inner.clone()).prop_map(|(o, a, b)| IE::Bin(o, Box::new(a), Box::new(b))),
            (any::<bool>(), inner.clone(), 0u32..32).prop_map(|(l, a, k)| IE::Shift(l, Box::new(a), k)),
            (inner.clone(), inner.clone(), inner.clone()).prop_map(|(a, b, c)| IE::Cond(Box::new(a), Box::new(b), Box::new(c))),
            inner.prop_map(|a| IE::Call(Box::new(a))),
        ]
    })
}

impl IE {
    fn c(&self) -> String {
        match self {
            IE::Var(k) => ["a", "b", "c", "d"][*k].into(),
            IE::Const(v) if *v == i32::MIN => "(-2147483647 - 1)".into(),
            IE::Const(v) => format!("({v})"),
            IE::Un(o, a) => format!("({}{})", ["-", "~", "!"][*o as usize], a.c()),
            IE::Bin(12, a, b) => format!("({} / ({} | 1))", a.c(), b.c()),
            IE::Bin(o, a, b) => format!("({} {} {})", a.c(), IOPS[*o as usize], b.c()),
            IE::Shift(l, a, k) => format!("({} {} {k})", a.c(), if *l { "<<" } else { ">>" }),
            IE::Cond(a, b, c) => format!("({} ? {} : {})", a.c(), b.c(), c.c()),
            IE::Call(a) => format!("id({})", a.c()),
        }
    }
    fn eval(&self, v: &[i32; 4]) -> i32 {
        match self {
            IE::Var(k) => v[*k],
            IE::Const(c) => *c,
            IE::Un(o, a) => {
                let x = a.eval(v);
                [x.wrapping_neg(), !x, (x == 0) as i32][*o as usize]
            }
            IE::Bin(o, a, b) => {
                let (x, y) = (a.eval(v), b.eval(v));
                match o {
                    0 => x.wrapping_add(y),
                    1 => x.wrapping_sub(y),
                    2 => x.wrapping_mul(y),
                    3 => x & y,
                    4 => x | y,
                    5 => x ^ y,
                    6 => (x < y) as i32,
                    7 => (x <= y) as i32,
                    8 => (x == y) as i32,
                    9 => (x != y) as i32,
                    10 => (x != 0 && y != 0) as i32,
                    11 => (x != 0 || y != 0) as i32,
                    _ => x.wrapping_div(y | 1),
                }
            }
            IE::Shift(l, a, k) => {
                let x = a.eval(v);
                if *l {
                    x.wrapping_shl(*k)
                } else {
                    x >> k
                }
            }
            IE::Cond(a, b, c) => {
                if a.eval(v) != 0 {
                    b.eval(v)
                } else {
                    c.eval(v)
                }
            }
            IE::Call(a) => a.eval(v),
        }
    }
}

#[derive(Clone, Debug)]
enum FE {
    Var(usize),
    Const(&'static str),
    Neg(Box<FE>),
    Bin(u8, Box<FE>, Box<FE>),
    FromInt(i32),
    Call(Box<FE>),
}

const FCONSTS: [&str; 8] = ["2.5", "0.1", "-3.75", "1e-3", "12345.678", "0.0", "1.0", "-0.333"];

fn fe() -> impl Strategy<Value = FE> {
    let leaf = prop_oneof![(0usize..4).prop_map(FE::Var), prop::sample::select(&FCONSTS[..]).prop_map(FE::Const), (-1000i32..1000).prop_map(FE::FromInt)];
    leaf.prop_recursive(6, 48, 2, |inner| {
        prop_oneof![
            inner.clone().prop_map(|a| FE::Neg(Box::new(a))),
            (0u8..3, inner.clone(), inner.clone()).prop_map(|(o, a, b)| FE::Bin(o, Box::new(a), Box::new(b))),
            inner.prop_map(|a| FE::Call(Box::new(a))),
        ]
    })
}

impl FE {
    fn c(&self) -> String {
        match self {
            FE::Var(k) => ["fa", "fb", "fc", "fd"][*k].into(),
            FE::Const(t) => format!("({t})"),
            FE::Neg(a) => format!("(-{})", a.c()),
            FE::Bin(o, a, b) => format!("({} {} {})", a.c(), ["+", "-", "*"][*o as usize], b.c()),
            FE::FromInt(i) => format!("((float)(i0 + ({i})))"),
            FE::Call(a) => format!("fid({})", a.c()),
        }
    }
    fn eval(&self, v: &[F40; 4], i0: i32) -> F40 {
        match self {
            FE::Var(k) => v[*k],
            FE::Const(t) => c(t),
            FE::Neg(a) => neg(a.eval(v, i0)),
            FE::Bin(o, a, b) => {
                let (x, y) = (a.eval(v, i0), b.eval(v, i0));
                [add(x, y), sub(x, y), mul(x, y)][*o as usize]
            }
            FE::FromInt(i) => fl(i0.wrapping_add(*i)),
            FE::Call(a) => mem(a.eval(v, i0)), // passed with PUSHF
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, ..ProptestConfig::default() })]

    #[test]
    fn random_int_expressions_match_the_model(e in ie(), vals in prop::array::uniform4(prop_oneof![-100i32..100, any::<i32>()])) {
        let src = format!("int a = {}, b = {}, c = {}, d = {}, r;\n int id(int x) {{ return x; }}\n void main(void) {{ r = {}; }}",
            vals[0].wrapping_add(0), vals[1], vals[2], vals[3], e.c()).replace("= -2147483648", "= -2147483647 - 1");
        let m = run(&src);
        prop_assert_eq!(m.int("_r"), e.eval(&vals), "{}", src);
    }

    #[test]
    fn random_float_expressions_match_the_model(e in fe(), i0 in -50i32..50) {
        let src = format!("float fa = 1.5, fb = -0.7, fc = 3.25, fd = 1e-5, fr; int i0 = {i0};\n float fid(float x) {{ return x; }}\n void main(void) {{ fr = {}; }}", e.c());
        let m = run(&src);
        let v = [c("1.5"), c("-0.7"), c("3.25"), c("1e-5")].map(|x| ld(st(x)));
        prop_assert_eq!(m.word("_fr"), st(e.eval(&v, i0)), "{}", src);
    }
}
