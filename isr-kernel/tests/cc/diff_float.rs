//! Differential tests, floats: each program's results are compared bit for bit with the
//! same computation in the C40 float model (`c40_emulator::float` via cc_common), which
//! follows the compiler's documented semantics: singles in memory, 40-bit values in
//! registers, left-to-right evaluation, DIV_F40/sqrt as the test runtime computes them.

use crate::cc_common;
use c40_emulator::float::F40;
use cc_common::*;

fn f(m: &Machine, sym: &str, k: u32) -> u32 {
    m.at(sym, k)
}
fn g(text: &str) -> F40 {
    // A global initialized with a decimal literal, as loaded.
    ld(st(c(text)))
}

#[test]
fn float_arithmetic_chains() {
    let m = run("float a = 1.25, b = -3.5, c = 0.1, d = 1.0e-8, r[4];\n\
        void main(void) { r[0] = a*b + c - d; r[1] = a*b*c; r[2] = a - b - c; r[3] = a + (b - c * d); }");
    let (a, b, cc, d) = (g("1.25"), g("-3.5"), g("0.1"), g("1.0e-8"));
    assert_eq!(f(&m, "_r", 0), st(sub(add(mul(a, b), cc), d)));
    assert_eq!(f(&m, "_r", 1), st(mul(mul(a, b), cc)));
    assert_eq!(f(&m, "_r", 2), st(sub(sub(a, b), cc)));
    assert_eq!(f(&m, "_r", 3), st(add(a, sub(b, mul(cc, d)))));
}

#[test]
fn float_constants_short_and_from_the_table() {
    let texts = ["2.5", "0.1", "1.33226763e-015", "-0.921181929", "3.4e38", "1e-38", "255.0", "-1.0", "0.0", "1.0e-04", "9.44691844e-04", "0.5f"];
    let body: String = texts.iter().enumerate().map(|(k, t)| format!("r[{k}] = {t}; ")).collect();
    let m = run(&format!("float r[12];\n void main(void) {{ {body} }}"));
    for (k, t) in texts.iter().enumerate() {
        assert_eq!(f(&m, "_r", k as u32), st(c(t.trim_end_matches('f'))), "{t}");
    }
    assert!(m.asm.contains("LDF\t2.5,R0"), "2.5 is a short immediate");
    assert!(m.asm.contains(".float\t0.1"), "0.1 comes from the constant table");
}

#[test]
fn int_to_float_conversions() {
    let m = run("int i = -123456; unsigned u = 0xF0000001, v = 0x7FFFFFFF; float r[6];\n\
        void main(void) { r[0] = i; r[1] = u; r[2] = (float)(i * 1000); r[3] = 16777217; r[4] = v; r[5] = (float)0xF0000001u; }");
    assert_eq!(f(&m, "_r", 0), st(fl(-123456)));
    assert_eq!(f(&m, "_r", 1), st(flu(0xF000_0001)));
    assert_eq!(f(&m, "_r", 2), st(fl(-123456i32.wrapping_mul(1000))));
    assert_eq!(f(&m, "_r", 3), st(c("16777217")));
    assert_eq!(f(&m, "_r", 4), st(fl(0x7FFF_FFFF)));
    assert_eq!(f(&m, "_r", 5), st(c("4026531841")));
}

#[test]
fn float_to_int_truncates_toward_zero() {
    let xs = ["2.75", "-2.75", "-3.0", "-0.5", "-2147483648.0", "0.999", "1e9", "-1e9", "0.0", "7.0"];
    let bigs = ["3000000000.0", "2147483648.0", "12.5", "4294967040.0"];
    let m = run(&format!("float x[10] = {{{}}}; int r[10]; float big[4] = {{{}}}; unsigned u[4]; float a = 1.7, b = -2.3; int p[2];\n\
        void main(void) {{ int k; for (k = 0; k < 10; k++) r[k] = x[k]; for (k = 0; k < 4; k++) u[k] = big[k]; p[0] = (int)(a * b); p[1] = a * b * 10; }}",
        xs.join(", "), bigs.join(", ")));
    for (k, t) in xs.iter().enumerate() {
        assert_eq!(m.at("_r", k as u32) as i32, trunc(g(t)), "(int){t}");
    }
    for (k, t) in bigs.iter().enumerate() {
        let x = g(t);
        let two31 = ld(0x1F00_0000);
        let want = if lt(x, two31) { trunc(x) as u32 } else { (c40_emulator::float::fix(sub(x, two31)).0).wrapping_add(0x8000_0000) };
        assert_eq!(m.at("_u", k as u32), want, "(unsigned){t}");
    }
    let (a, b) = (g("1.7"), g("-2.3"));
    assert_eq!(m.at("_p", 0) as i32, trunc(mul(a, b)));
    assert_eq!(m.at("_p", 1) as i32, trunc(mul(mul(a, b), c("10"))));
    assert_eq!(m.at("_p", 0) as i32, -3);
    assert_eq!(m.at("_r", 4) as i32, i32::MIN);
}

#[test]
fn float_comparisons() {
    let x = ["1.0", "-2.0", "0.0", "3.5", "-0.25", "1e-30", "5.0"];
    let y = ["2.0", "-2.0", "-1.0", "3.5000001", "-0.5", "0.0", "5.0"];
    let m = run(&format!("float x[7] = {{{}}}, y[7] = {{{}}}; int r[7], s[3]; float z = 0.0, w = -0.5;\n\
        void main(void) {{ int i; for (i = 0; i < 7; i++) r[i] = (x[i] < y[i]) + 2*(x[i] <= y[i]) + 4*(x[i] > y[i]) + 8*(x[i] >= y[i]) + 16*(x[i] == y[i]) + 32*(x[i] != y[i]);\n\
        s[0] = !z; s[1] = z ? 5 : 6; if (w) s[2] = 1; else s[2] = 2; }}", x.join(", "), y.join(", ")));
    for k in 0..7 {
        let (a, b) = (g(x[k]), g(y[k]));
        let (l, e) = (lt(a, b), eq(a, b));
        let want = l as i32 + 2 * (l || e) as i32 + 4 * (!l && !e) as i32 + 8 * (!l) as i32 + 16 * e as i32 + 32 * (!e) as i32;
        assert_eq!(m.at("_r", k as u32) as i32, want, "{} vs {}", x[k], y[k]);
    }
    assert_eq!((0..3).map(|k| m.at("_s", k) as i32).collect::<Vec<_>>(), vec![1, 6, 1]);
}

#[test]
fn float_division_calls_div_f40() {
    let m = run("float a = 7.5, b = -0.3, c = 3.0, r[5];\n\
        void main(void) { r[0] = a / b; r[1] = a / b / c; r[2] = 1.0 / a; r[3] = (a + b) / (a - b); r[4] = a / 16384; }");
    let (a, b, cc) = (g("7.5"), g("-0.3"), g("3.0"));
    assert_eq!(f(&m, "_r", 0), st(div(a, b)));
    assert_eq!(f(&m, "_r", 1), st(div(div(a, b), cc)));
    assert_eq!(f(&m, "_r", 2), st(div(c("1.0"), a)));
    assert_eq!(f(&m, "_r", 3), st(div(add(a, b), sub(a, b))));
    assert_eq!(f(&m, "_r", 4), st(div(a, c("16384"))));
}

#[test]
fn float_negation_forms() {
    let m = run("float a = 2.2, b = -0.7, r[4];\n void main(void) { r[0] = -a; r[1] = -1*a; r[2] = -(a*b); r[3] = 0 - a; }");
    let (a, b) = (g("2.2"), g("-0.7"));
    assert_eq!(f(&m, "_r", 0), st(neg(a)));
    assert_eq!(f(&m, "_r", 1), st(mul(c("-1.0"), a)));
    assert_eq!(f(&m, "_r", 2), st(neg(mul(a, b))));
    assert_eq!(f(&m, "_r", 3), st(sub(F40::ZERO, a)));
}

#[test]
fn mixed_int_and_float_arithmetic() {
    let m = run("int i = 7; float x = 0.3, r[4];\n void main(void) { r[0] = i + x; r[1] = x * 3; r[2] = i / 2 * x; r[3] = i * x / 2; }");
    let x = g("0.3");
    assert_eq!(f(&m, "_r", 0), st(add(fl(7), x)));
    assert_eq!(f(&m, "_r", 1), st(mul(x, c("3"))));
    assert_eq!(f(&m, "_r", 2), st(mul(fl(3), x)));
    assert_eq!(f(&m, "_r", 3), st(div(mul(fl(7), x), c("2"))));
}

#[test]
fn float_compound_assignment() {
    let m = run("float x; int i = 5, j; float y = 2.6;\n void main(void) { x = 1.5; x += i; x -= 0.25; x *= 3; x /= 7; i += y; j = 10; j *= 0.75; }");
    let mut x = c("1.5");
    x = mem(add(x, fl(5)));
    x = mem(sub(x, c("0.25")));
    x = mem(mul(x, c("3")));
    x = mem(div(x, c("7")));
    assert_eq!(m.word("_x"), st(x));
    assert_eq!(m.int("_i"), trunc(add(fl(5), g("2.6"))));
    assert_eq!(m.int("_j"), trunc(mul(fl(10), c("0.75"))));
}

#[test]
fn assignment_value_is_the_stored_single() {
    let m = run("float x = 1.1, y = 3.3, z = 0.7, a, b, r;\n void main(void) { a = b = x * y; r = (a = x * y) + z; }");
    let (x, y, z) = (g("1.1"), g("3.3"), g("0.7"));
    assert_eq!(m.word("_b"), st(mul(x, y)));
    assert_eq!(m.word("_a"), st(mul(x, y)));
    assert_eq!(m.word("_r"), st(add(mem(mul(x, y)), z)));
}

#[test]
fn float_increment_and_decrement() {
    let m = run("float x, r[3];\n void main(void) { x = 1.5; x++; r[0] = x--; r[1] = ++x; r[2] = x; }");
    let one = c("1.0");
    let x1 = add(c("1.5"), one);
    assert_eq!(f(&m, "_r", 0), st(x1));
    let x2 = sub(x1, one);
    assert_eq!(f(&m, "_r", 1), st(add(x2, one)));
    assert_eq!(f(&m, "_r", 2), st(add(x2, one)));
}

#[test]
fn float_arguments_and_40_bit_returns() {
    let m = run("float x = 1.1, y = 3.3, z = 0.7, r[3];\n float mulf(float a, float b) { return a * b; }\n\
        void main(void) { r[0] = mulf(x, y) + z; r[1] = mulf(x + y, z); r[2] = mulf(mulf(x, y), mulf(y, z)); }");
    let (x, y, z) = (g("1.1"), g("3.3"), g("0.7"));
    assert_eq!(f(&m, "_r", 0), st(add(mul(x, y), z)));
    assert_eq!(f(&m, "_r", 1), st(mul(mem(add(x, y)), z)));
    assert_eq!(f(&m, "_r", 2), st(mul(mem(mul(x, y)), mem(mul(y, z)))));
}

#[test]
fn float_recursion() {
    let m = run("float r;\n float power(float x, int n) { if (n == 0) return 1.0; return x * power(x, n - 1); }\n void main(void) { r = power(1.1, 10); }");
    let x = c("1.1");
    let mut p = c("1.0");
    for _ in 0..10 {
        p = mul(p, x);
    }
    assert_eq!(m.word("_r"), st(p));
}

#[test]
fn sqrt_including_negative_arguments() {
    let xs = ["4.0", "2.0", "0.0", "-1.0", "1e-10", "12345.678", "-0.001"];
    let m = run(&format!("#include \"testmath.h\"\n float x[7] = {{{}}}, r[7]; float s;\n\
        void main(void) {{ int i; for (i = 0; i < 7; i++) r[i] = sqrt(x[i]); s = 2 * x[4] * sqrt(x[5] * 2.0) + 1.0; }}", xs.join(", ")));
    for (k, t) in xs.iter().enumerate() {
        assert_eq!(f(&m, "_r", k as u32), st(sqrt(g(t))), "sqrt({t})");
    }
    assert_eq!(f(&m, "_r", 3), 0x8000_0000, "sqrt(-1) is 0");
    let (x4, x5) = (g("1e-10"), g("12345.678"));
    assert_eq!(m.word("_s"), st(add(mul(mul(c("2"), x4), sqrt(mul(x5, c("2.0")))), c("1.0"))));
}

#[test]
fn unsigned_and_float_edges() {
    let m = run("unsigned u[4] = {0, 1, 0x80000000, 0xFFFFFFFF}; float r[4]; unsigned back[4];\n\
        void main(void) { int k; for (k = 0; k < 4; k++) { r[k] = u[k]; back[k] = r[k]; } }");
    let us = [0u32, 1, 0x8000_0000, 0xFFFF_FFFF];
    for (k, &u) in us.iter().enumerate() {
        let x = flu(u);
        assert_eq!(f(&m, "_r", k as u32), st(x), "(float){u:#x}");
        let y = ld(st(x));
        let two31 = ld(0x1F00_0000);
        let want = if lt(y, two31) { trunc(y) as u32 } else { c40_emulator::float::fix(sub(y, two31)).0.wrapping_add(0x8000_0000) };
        assert_eq!(m.at("_back", k as u32), want, "(unsigned)(float){u:#x}");
    }
}

/// The seed's 4th-order Butterworth filter line (C40SDOF.C), run over a test input.
#[test]
fn kernel_filter_recurrence() {
    let src = "float ya1=0, ya2=0, ya3=0, ya4=0, xa=0, xa1=0, xa2=0, xa3=0, xa4=0, FY=0, TY; float in[12], out[12];\n\
        void step(void) { xa4=xa3; xa3=xa2; xa2=xa1; xa1=xa; xa=TY; ya4=ya3; ya3=ya2; ya2=ya1; ya1=FY;\n\
        FY=3.917907865*ya1-5.757076379*ya2+3.760349508*ya3-\n0.921181929*ya4+1.0e-08*(5.845142437*xa+23.380569747*xa1+\n\
        35.070854487*xa2+23.380569747*xa3+5.845142437*xa4); }\n\
        void main(void) { int k; for (k = 0; k < 12; k++) in[k] = (k % 5) * 0.25 - 0.5; for (k = 0; k < 12; k++) { TY = in[k]; step(); out[k] = FY; } }";
    let m = run(src);
    let k = |t: &str| c(t);
    let z = ld(st(c("0")));
    let (mut ya, mut xa) = ([z; 5], [z; 5]);
    let mut fy = z;
    for n in 0..12 {
        let input = mem(sub(mul(fl(n % 5), c("0.25")), c("0.5")));
        assert_eq!(m.at("_in", n as u32), st(input));
        xa = [input, xa[0], xa[1], xa[2], xa[3]];
        ya = [z, fy, ya[1], ya[2], ya[3]];
        let inner = add(add(add(add(mul(k("5.845142437"), xa[0]), mul(k("23.380569747"), xa[1])), mul(k("35.070854487"), xa[2])), mul(k("23.380569747"), xa[3])), mul(k("5.845142437"), xa[4]));
        let v = add(sub(add(sub(mul(k("3.917907865"), ya[1]), mul(k("5.757076379"), ya[2])), mul(k("3.760349508"), ya[3])), mul(k("0.921181929"), ya[4])), mul(k("1.0e-08"), inner));
        fy = mem(v);
        assert_eq!(m.at("_out", n as u32), st(fy), "step {n}");
    }
}

/// The SDOF kernel's identification step (C40SDOF.C, NLMS and modal parameters).
#[test]
fn kernel_identification_step() {
    let src = "#include \"testmath.h\"\n\
        float yk=0,yk1=0,yk2=0,uk=0,uk1=0,uk2=0, P1=0, P2=0, P3=0, alpha=0.01, fs=333.33;\n\
        float W1=0, W2=0, W3=0, yout=0, val=0, temp=0, e=0, omega=0, zeta=0, ms=0, b=0, a1=0, a2=0;\n\
        float FY, FU; float res[4][3];\n\
        void ident(void) { yk2=yk1; yk1=yk; yk=FY; uk2=uk1; uk1=uk; uk=FU;\n\
        P1 = uk-(2*uk1)+uk2; P2 = yk1; P3 = yk2; val = P1*P1+P2*P2+P3*P3; yout = P1*W1+P2*W2+P3*W3;\n\
        e = yk-yout; W1 = W1+e*alpha*(P1/val); W2 = W2+e*alpha*(P2/val); W3 = W3+e*alpha*(P3/val);\n\
        b = W1; a1 = -W2; a2 = -W3; temp = (1+a1+a2)/(1-a1+a2); omega = 2*fs*sqrt(temp);\n\
        zeta = 2*fs*(1-a2)/(omega*(1-a1+a2)); ms = 4*b/(1-a1+a2); }\n\
        void main(void) { int k; for (k = 0; k < 4; k++) { FY = 0.3 * k - 0.2; FU = 1.0 - 0.45 * k; ident(); res[k][0] = omega; res[k][1] = zeta; res[k][2] = ms; } }";
    let m = run(src);
    let z = ld(st(c("0")));
    let (alpha, fs) = (g("0.01"), g("333.33"));
    let (one, two, four) = (c("1"), c("2"), c("4"));
    let (mut yk, mut yk1, mut uk, mut uk1) = (z, z, z, z);
    let (mut w1, mut w2, mut w3) = (z, z, z);
    for k in 0..4 {
        let fyv = mem(sub(mul(c("0.3"), fl(k)), c("0.2")));
        let fuv = mem(sub(c("1.0"), mul(c("0.45"), fl(k))));
        let yk2 = yk1;
        yk1 = yk;
        yk = fyv;
        let uk2 = uk1;
        uk1 = uk;
        uk = fuv;
        let p1 = mem(add(sub(uk, mul(two, uk1)), uk2));
        let (p2, p3) = (yk1, yk2);
        let val = mem(add(add(mul(p1, p1), mul(p2, p2)), mul(p3, p3)));
        let yout = mem(add(add(mul(p1, w1), mul(p2, w2)), mul(p3, w3)));
        let e = mem(sub(yk, yout));
        w1 = mem(add(mul(mul(e, alpha), div(p1, val)), w1));
        w2 = mem(add(mul(mul(e, alpha), div(p2, val)), w2));
        w3 = mem(add(mul(mul(e, alpha), div(p3, val)), w3));
        let b = w1;
        let a1 = mem(neg(w2));
        let a2 = mem(neg(w3));
        let temp = mem(div(add(add(one, a1), a2), add(sub(one, a1), a2)));
        let omega = mem(mul(mul(two, fs), sqrt(temp)));
        let zeta = mem(div(mul(mul(two, fs), sub(one, a2)), mul(omega, add(sub(one, a1), a2))));
        let ms = mem(div(mul(four, b), add(sub(one, a1), a2)));
        let k = k as u32;
        assert_eq!([m.at("_res", 3 * k), m.at("_res", 3 * k + 1), m.at("_res", 3 * k + 2)], [st(omega), st(zeta), st(ms)], "step {k}");
    }
}

#[test]
fn static_initializers_fold_float_constant_expressions_on_the_host() {
    let m = run("float dt = 1.0/4000, w = 2*3.14159265*50, n = -(1.5 + 2); int k = (int)(2.5 * 3); float r;\n\
        void main(void) { r = dt * 4000; }");
    let s = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    assert_eq!(m.word("_dt"), s(1.0 / 4000.0));
    // The literal is a single (double = float here) before the host multiplies.
    assert_eq!(m.word("_w"), s(2.0 * c("3.14159265").to_f64() * 50.0));
    assert_eq!(m.word("_n"), s(-3.5));
    assert_eq!(m.int("_k"), 7);
    assert_eq!(m.word("_r"), st(mul(ld(s(1.0 / 4000.0)), c("4000"))), "run-time arithmetic is the C40's");
}
