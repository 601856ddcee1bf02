//! Differential tests, integers and control flow: each C program is compiled, assembled,
//! linked with the test runtime, run on the emulator, and its globals compared with the
//! same computation in Rust (32-bit wrap-around, C's truncating division).

use crate::cc_common;
use cc_common::*;

fn ints(m: &Machine, sym: &str, n: u32) -> Vec<i32> {
    (0..n).map(|k| m.at(sym, k) as i32).collect()
}

#[test]
fn int_arithmetic_wraps() {
    let m = run("int a = 123456, b = -789, r1, r2, r3, r4, r5;\n\
        void main(void) { r1 = a + b; r2 = a - b * 3; r3 = a * b * 1000; r4 = 0x7FFFFFFF; r4 = r4 + 1; r5 = -a + (b - 40000); }");
    let (a, b) = (123456i32, -789i32);
    assert_eq!(m.int("_r1"), a + b);
    assert_eq!(m.int("_r2"), a - b * 3);
    assert_eq!(m.int("_r3"), a.wrapping_mul(b).wrapping_mul(1000));
    assert_eq!(m.int("_r4"), i32::MIN);
    assert_eq!(m.int("_r5"), -a + (b - 40000));
}

#[test]
fn signed_division_truncates_toward_zero() {
    let m = run("int n[9] = {100, -100, 100, -100, 7, -7, 0, 2147483647, -2147483647};\n\
        int d[9] = {7, 7, -7, -7, 100, 100, 5, -1, 3};\n int q[9], r[9];\n\
        void main(void) { int i; for (i = 0; i < 9; i++) { q[i] = n[i] / d[i]; r[i] = n[i] % d[i]; } }");
    let n = [100, -100, 100, -100, 7, -7, 0, 2147483647, -2147483647i32];
    let d = [7, 7, -7, -7, 100, 100, 5, -1, 3i32];
    let q: Vec<i32> = n.iter().zip(&d).map(|(a, b)| a.wrapping_div(*b)).collect();
    let r: Vec<i32> = n.iter().zip(&d).map(|(a, b)| a.wrapping_rem(*b)).collect();
    assert_eq!(ints(&m, "_q", 9), q);
    assert_eq!(ints(&m, "_r", 9), r);
}

#[test]
fn unsigned_division_and_modulo() {
    let m = run("unsigned n[5] = {0xFFFFFFFF, 0x80000000, 4000000000, 12345, 7};\n\
        unsigned d[5] = {3, 0x10000, 7, 12345, 0xFFFFFFFF};\n unsigned q[5], r[5], s;\n\
        void main(void) { int i; for (i = 0; i < 5; i++) { q[i] = n[i] / d[i]; r[i] = n[i] % d[i]; } s = n[0] / 16 + n[2] % 1000; }");
    let n = [0xFFFF_FFFFu32, 0x8000_0000, 4_000_000_000, 12345, 7];
    let d = [3u32, 0x10000, 7, 12345, 0xFFFF_FFFF];
    for k in 0..5 {
        assert_eq!(m.at("_q", k as u32), n[k] / d[k], "q[{k}]");
        assert_eq!(m.at("_r", k as u32), n[k] % d[k], "r[{k}]");
    }
    assert_eq!(m.word("_s"), n[0] / 16 + n[2] % 1000);
}

#[test]
fn shifts_arithmetic_for_signed_logical_for_unsigned() {
    let m = run("int s = -1000; unsigned u = 0xF0000000; int n = 3; int r[9];\n\
        void main(void) { r[0] = s >> 4; r[1] = s << 2; r[2] = u >> 4; r[3] = u << 1; r[4] = s >> n;\n\
        r[5] = u >> n; r[6] = 1 << n; r[7] = (s >> 16) & 0xFFFF; r[8] = (int)(u >> 28) << n; }");
    let (s, u, n) = (-1000i32, 0xF000_0000u32, 3);
    let want = [s >> 4, s << 2, (u >> 4) as i32, (u << 1) as i32, s >> n, (u >> n) as i32, 1 << n, (s >> 16) & 0xFFFF, ((u >> 28) as i32) << n];
    assert_eq!(ints(&m, "_r", 9), want);
}

#[test]
fn bitwise_with_large_and_small_constants() {
    let m = run("int a = 0x5A5AC3C3; int r[7];\n\
        void main(void) { r[0] = a & 0xFFFF0000; r[1] = a | 0x12345678; r[2] = a ^ 0xFFFF; r[3] = ~a; r[4] = a & 255;\n\
        r[5] = (a | 1) ^ (a & 0xF0F0); r[6] = ~0; }");
    let a = 0x5A5A_C3C3u32;
    let want = [a & 0xFFFF_0000, a | 0x1234_5678, a ^ 0xFFFF, !a, a & 255, (a | 1) ^ (a & 0xF0F0), u32::MAX];
    for (k, w) in want.iter().enumerate() {
        assert_eq!(m.at("_r", k as u32), *w, "r[{k}]");
    }
}

#[test]
fn comparisons_signed_and_unsigned() {
    let m = run("int a = -1, b = 1, big = 0x7FFFFFFF, neg = -2; unsigned ua = 0xFFFFFFFF, ub = 1; int r[13];\n\
        void main(void) { r[0] = a < b; r[1] = ua < ub; r[2] = a >= b; r[3] = ua >= ub; r[4] = a == -1;\n\
        r[5] = ua != 0xFFFFFFFF; r[6] = a <= -1; r[7] = b > a; r[8] = ua > 0x7FFFFFFF;\n\
        r[9] = big > neg; r[10] = (a < b) + (b < a) * 2; r[11] = ua <= ub; r[12] = neg < big; }");
    assert_eq!(ints(&m, "_r", 13), vec![1, 0, 0, 1, 1, 0, 1, 1, 1, 1, 1, 0, 1]);
}

#[test]
fn logical_operators_short_circuit() {
    let m = run("int calls; int f(int x) { calls++; return x; } int r[6];\n\
        void main(void) { calls = 0; r[0] = f(0) && f(1); r[1] = f(1) || f(0); r[2] = !f(5);\n\
        r[3] = f(2) && f(3); r[4] = f(0) || f(0); r[5] = calls; }");
    assert_eq!(ints(&m, "_r", 6), vec![0, 1, 0, 1, 0, 7]);
}

#[test]
fn conditional_operator_nested() {
    let m = run("int x[4] = {3, 9, -2, 5}, y[4] = {7, 1, -8, 5}, z[4] = {5, 4, -1, 6}, r[4];\n\
        void main(void) { int i, a, b, c; for (i = 0; i < 4; i++) { a = x[i]; b = y[i]; c = z[i];\n\
        r[i] = a > b ? (a > c ? a : c) : (b > c ? b : c); } }");
    let (x, y, z) = ([3, 9, -2, 5], [7, 1, -8, 5], [5, 4, -1, 6]);
    let want: Vec<i32> = (0..4).map(|i| x[i].max(y[i]).max(z[i])).collect();
    assert_eq!(ints(&m, "_r", 4), want);
}

#[test]
fn compound_assignment_operators() {
    let m = run("int x, r[11]; unsigned u, s[3];\n\
        void main(void) { x = 100; x += 5; r[0] = x; x -= 3; r[1] = x; x *= -7; r[2] = x; x /= 4; r[3] = x;\n\
        x %= 9; r[4] = x; x <<= 3; r[5] = x; x >>= 1; r[6] = x; x &= 0xFF0; r[7] = x; x |= 0x10000; r[8] = x;\n\
        x ^= 3; r[9] = x; r[10] = (x += 2) * 2;\n\
        u = 0xF0000000; u >>= 4; s[0] = u; u /= 3; s[1] = u; u %= 1000; s[2] = u; }");
    let mut x = 100i32;
    let mut want = vec![];
    x += 5;
    want.push(x);
    x -= 3;
    want.push(x);
    x *= -7;
    want.push(x);
    x /= 4;
    want.push(x);
    x %= 9;
    want.push(x);
    x <<= 3;
    want.push(x);
    x >>= 1;
    want.push(x);
    x &= 0xFF0;
    want.push(x);
    x |= 0x10000;
    want.push(x);
    x ^= 3;
    want.push(x);
    x += 2;
    want.push(x * 2);
    assert_eq!(ints(&m, "_r", 11), want);
    let mut u = 0xF000_0000u32 >> 4;
    let mut s = vec![u];
    u /= 3;
    s.push(u);
    u %= 1000;
    s.push(u);
    assert_eq!((0..3).map(|k| m.at("_s", k)).collect::<Vec<_>>(), s);
}

#[test]
fn increment_and_decrement() {
    let m = run("int i, r[8]; int arr[6]; int *p, *q;\n\
        void main(void) { i = 5; r[0] = i++; r[1] = ++i; r[2] = i--; r[3] = --i; r[4] = i;\n\
        p = arr; p++; *p++ = 7; *++p = 9; q = p--; r[5] = q - arr; r[6] = p - arr; r[7] = arr[1] * 10 + arr[3]; }");
    assert_eq!(ints(&m, "_r", 8), vec![5, 7, 7, 5, 5, 3, 2, 79]);
}

#[test]
fn all_integer_types_are_32_bits() {
    let m = run("char c = 300; short s = 70000; long l = -5; unsigned char uc = 0xFFFFFFFF; int r[3];\n\
        void main(void) { r[0] = c + s; r[1] = uc > 255; r[2] = sizeof(char) + sizeof(short)*10 + sizeof(long)*100\n\
        + sizeof(float)*1000 + sizeof(double)*10000 + sizeof(int *)*100000 + l; }");
    assert_eq!(ints(&m, "_r", 3), vec![70300, 1, 111111 - 5]);
}

#[test]
fn sizeof_arrays_and_expressions() {
    let m = run("int a[10]; float mat[3][4]; int r[5];\n\
        void main(void) { r[0] = sizeof(a); r[1] = sizeof(mat); r[2] = sizeof(mat[0]); r[3] = sizeof a / sizeof a[0]; r[4] = sizeof(a[0] + 1.0); }");
    assert_eq!(ints(&m, "_r", 5), vec![10, 12, 4, 10, 1]);
}

#[test]
fn integer_constants_of_every_form() {
    let m = run("unsigned r[9];\n\
        void main(void) { r[0] = 0xB0000301; r[1] = 017; r[2] = '\\n'; r[3] = 'A' + 1; r[4] = -32768; r[5] = 32768;\n\
        r[6] = 65535; r[7] = -65536; r[8] = 4294967295u; }");
    let want = [0xB000_0301u32, 15, 10, 66, (-32768i32) as u32, 32768, 65535, (-65536i32) as u32, u32::MAX];
    assert_eq!((0..9).map(|k| m.at("_r", k)).collect::<Vec<_>>(), want);
}

#[test]
fn if_else_chains() {
    let m = run("int r[7];\n\
        void main(void) { int x; for (x = -3; x <= 3; x++) { int k; if (x < -1) k = 1; else if (x == 0) k = 2; else if (x > 1) k = 3; else k = 4; r[x + 3] = k; } }");
    assert_eq!(ints(&m, "_r", 7), vec![1, 1, 4, 2, 4, 3, 3]);
}

#[test]
fn loops_break_continue() {
    let m = run("int r[4];\n\
        void main(void) { int i, s; s = 0; i = 0; while (i < 100) { i++; if (i % 3 == 0) continue; if (i > 50) break; s += i; } r[0] = s; r[1] = i;\n\
        s = 0; i = 10; do { s = s * 2 + i; i--; } while (i > 0); r[2] = s;\n\
        s = 0; for (i = 0; ; i++) { if (i == 20) break; if (i & 1) continue; s += i * i; } r[3] = s; }");
    let (mut s, mut i) = (0, 0);
    while i < 100 {
        i += 1;
        if i % 3 == 0 {
            continue;
        }
        if i > 50 {
            break;
        }
        s += i;
    }
    let (r0, r1) = (s, i);
    let (mut s, mut i) = (0i32, 10);
    loop {
        s = s.wrapping_mul(2) + i;
        i -= 1;
        if i <= 0 {
            break;
        }
    }
    let r2 = s;
    let r3: i32 = (0..20).filter(|i| i & 1 == 0).map(|i| i * i).sum();
    assert_eq!(ints(&m, "_r", 4), vec![r0, r1, r2, r3]);
}

#[test]
fn nested_loops_matrix_product() {
    let m = run("int a[3][3] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}, b[3][3] = {{9, -8, 7}, {6, -5, 4}, {3, -2, 1}}, c[3][3];\n\
        void main(void) { int i, j, k; for (i = 0; i < 3; i++) for (j = 0; j < 3; j++) { c[i][j] = 0; for (k = 0; k < 3; k++) c[i][j] += a[i][k] * b[k][j]; } }");
    let a = [[1, 2, 3], [4, 5, 6], [7, 8, 9]];
    let b = [[9, -8, 7], [6, -5, 4], [3, -2, 1]];
    for (i, row) in a.iter().enumerate() {
        for (j, _) in b.iter().enumerate() {
            let v: i32 = (0..3).map(|k| row[k] * b[k][j]).sum();
            assert_eq!(m.at("_c", (i * 3 + j) as u32) as i32, v);
        }
    }
}

#[test]
fn switch_with_fallthrough_and_default() {
    let m = run("int r[8];\n\
        int classify(int x) { int k = 0; switch (x) { case 1: k += 1; case 2: k += 10; break; case 0x10000: k = 100; break;\n\
        case -5: return -1; default: k = 7; } return k; }\n\
        void main(void) { r[0] = classify(1); r[1] = classify(2); r[2] = classify(0x10000); r[3] = classify(-5); r[4] = classify(3);\n\
        r[5] = classify(0); switch (r[0]) { case 11: r[6] = 1; } switch (5) { default: r[7] = 2; } }");
    assert_eq!(ints(&m, "_r", 8), vec![11, 10, 100, -1, 7, 7, 1, 2]);
}

#[test]
fn goto_loop() {
    let m = run("int r;\n void main(void) { int i = 0, s = 0; again: s += i; i++; if (i < 10) goto again; goto out; s = -1; out: r = s; }");
    assert_eq!(m.int("_r"), 45);
}

#[test]
fn arguments_arrive_in_order() {
    let m = run("int r[3];\n int sub3(int a, int b, int c) { return a - b * c; }\n\
        int many(int a, int b, int c, int d, int e, int f, int g, int h) { return a + 2*b + 3*c + 4*d + 5*e + 6*f + 7*g + 8*h; }\n\
        void main(void) { r[0] = sub3(100, 7, 3); r[1] = many(1, 2, 3, 4, 5, 6, 7, 8); r[2] = sub3(many(1,1,1,1,1,1,1,1), sub3(9, 2, 2), 3); }");
    assert_eq!(ints(&m, "_r", 3), vec![79, 204, 36 - 5 * 3]);
}

#[test]
fn recursion_factorial_and_fibonacci() {
    let m = run("int r[2];\n int fact(int n) { if (n <= 1) return 1; return n * fact(n - 1); }\n\
        int fib(int n) { return n < 2 ? n : fib(n - 1) + fib(n - 2); }\n\
        void main(void) { r[0] = fact(10); r[1] = fib(15); }");
    assert_eq!(ints(&m, "_r", 2), vec![3628800, 610]);
}

#[test]
fn calls_inside_expressions_spill_live_values() {
    let m = run("int r[3]; int a = 5, b = 6, c = 7, d = 8;\n int f(int x) { return x * 3; } int g(int x) { return x - 1; } int h(int x) { return x / 2; }\n\
        void main(void) { r[0] = a + f(b) * g(c) - h(d); r[1] = (a * b) + (c * d) + f(a + b) * (g(c) + h(d + f(1))); r[2] = f(f(f(a))) - g(g(b)); }");
    let (a, b, c, d) = (5, 6, 7, 8);
    let f = |x: i32| x * 3;
    let g = |x: i32| x - 1;
    let h = |x: i32| x / 2;
    assert_eq!(ints(&m, "_r", 3), vec![a + f(b) * g(c) - h(d), a * b + c * d + f(a + b) * (g(c) + h(d + f(1))), f(f(f(a))) - g(g(b))]);
}

#[test]
fn function_pointers() {
    let m = run("int add(int a, int b) { return a + b; } int sub(int a, int b) { return a - b; } int mul(int a, int b) { return a * b; }\n\
        int (*tab[3])(int, int) = {add, sub, mul}; int (*op)(int, int); int r[5];\n\
        int apply(int (*f)(int, int), int x) { return f(x, x + 1); }\n\
        void main(void) { int i; for (i = 0; i < 3; i++) r[i] = tab[i](7, 3); op = add; r[3] = (*op)(4, 5) + op(1, 1); r[4] = apply(mul, 6); }");
    assert_eq!(ints(&m, "_r", 5), vec![10, 4, 21, 11, 42]);
}

#[test]
fn static_locals_keep_their_value() {
    let m = run("int r[3];\n int next(void) { static int n = 10; return n++; }\n\
        void main(void) { r[0] = next(); r[1] = next(); r[2] = next() * 100; }");
    assert_eq!(ints(&m, "_r", 3), vec![10, 11, 1200]);
}

#[test]
fn pointer_parameters() {
    let m = run("int x = 3, y = 4; int arr[5] = {1, 2, 3, 4, 5}; int r;\n void swap(int *a, int *b) { int t = *a; *a = *b; *b = t; }\n\
        void scale(int *v, int n, int k) { int i; for (i = 0; i < n; i++) v[i] = v[i] * k; }\n\
        int sum(int *v, int n) { int s = 0; while (n--) s += *v++; return s; }\n\
        void main(void) { swap(&x, &y); scale(arr + 1, 3, -2); r = sum(arr, 5); }");
    assert_eq!((m.int("_x"), m.int("_y")), (4, 3));
    assert_eq!(ints(&m, "_arr", 5), vec![1, -4, -6, -8, 5]);
    assert_eq!(m.int("_r"), 1 - 4 - 6 - 8 + 5);
}

#[test]
fn pointer_arithmetic_and_difference() {
    let m = run("int arr[10]; int r[4];\n\
        void main(void) { int *p = arr + 2; int i; for (i = 0; i < 10; i++) arr[i] = i * i; *(p + 3) = -5; r[0] = p[1]; r[1] = &arr[7] - p; r[2] = *p--; r[3] = p[3] + *(arr + 5); }");
    assert_eq!(ints(&m, "_r", 4), vec![9, 5, 4, 16 - 5]);
}

#[test]
fn two_dimensional_arrays() {
    let m = run("int mat[3][4]; int r[2];\n\
        void main(void) { int i, j; for (i = 0; i < 3; i++) for (j = 0; j < 4; j++) mat[i][j] = i * 10 + j; r[0] = mat[2][3] + mat[1][0]; r[1] = *(*(mat + 1) + 2); }");
    assert_eq!(ints(&m, "_r", 2), vec![23 + 10, 12]);
}

#[test]
fn local_arrays_with_initializers() {
    let m = run("int r[3];\n\
        void main(void) { int a[5] = {1, 2, 3}; int b[] = {10, 20}; char s[4] = \"ab\"; r[0] = a[0] + a[2] + a[4]; r[1] = b[1] + sizeof(b); r[2] = s[0] + s[1] + s[2] + s[3]; }");
    assert_eq!(ints(&m, "_r", 3), vec![4, 22, 97 + 98]);
}

#[test]
fn global_initializers_and_address_constants() {
    let m = run("int tab[5] = {1, -2, 3}; int x = 7; int *px = &x; int *pq = tab + 2; char s[] = \"hi\"; char *msg = \"abc\"; int r[5];\n\
        void main(void) { r[0] = *px; r[1] = *pq + tab[4]; r[2] = s[1] + sizeof(s); r[3] = msg[2]; r[4] = tab[1]; }");
    assert_eq!(ints(&m, "_r", 5), vec![7, 3, 105 + 3, 99, -2]);
}

#[test]
fn deep_expressions_spill_registers() {
    let m = run("int a = 1, b = 2, c = 3, d = 4, e = 5, f = 6, g = 7, h = 8, r[2];\n\
        void main(void) { r[0] = ((a+b)*(c+d))*((e+f)*(g+h)) + ((a-b)*(c-d) - (e-f)*(g-h)) * ((a*h)-(b*g)+((c*f)-(d*e)));\n\
        r[1] = a+(b+(c+(d+(e+(f+(g+(h+(a*(b+(c*(d+(e*(f+g))))))))))))); }");
    let (a, b, c, d, e, f, g, h) = (1, 2, 3, 4, 5, 6, 7, 8);
    let r0 = ((a + b) * (c + d)) * ((e + f) * (g + h)) + ((a - b) * (c - d) - (e - f) * (g - h)) * ((a * h) - (b * g) + ((c * f) - (d * e)));
    let r1 = a + (b + (c + (d + (e + (f + (g + (h + (a * (b + (c * (d + (e * (f + g)))))))))))));
    assert_eq!(ints(&m, "_r", 2), vec![r0, r1]);
}

#[test]
fn big_frames_use_index_registers() {
    let m = run("int r[2];\n int big(int a) { int pad[300]; int i; for (i = 0; i < 300; i++) pad[i] = i + a; return pad[299] + pad[0]; }\n\
        void main(void) { r[0] = big(5); { int loc[400]; loc[399] = 9; loc[1] = loc[399] * 2; r[1] = loc[1]; } }");
    assert_eq!(ints(&m, "_r", 2), vec![299 + 5 + 5, 18]);
}

#[test]
fn volatile_memory_mapped_registers() {
    // 0x0030F000.. is unused memory in the test map: the harness plays the device.
    let src = "#define REG_IN ((volatile unsigned long *) 0x0030F000)\n#define REG_OUT ((unsigned long *) 0x0030F001)\n\
        long y; int reads; unsigned long last;\n\
        void main(void) { volatile int dummy; int i; dummy = *REG_IN; y = *REG_IN; y = y >> 16; *REG_OUT = 0xB3900000;\n\
        for (i = 0; i < 3; i++) { last = *(volatile unsigned long *)0x0030F002; *(unsigned long *)(0x0030F003 + i) = i * 0x10000; } reads = dummy; }";
    let mut mach = load(build(src));
    mach.bus.load(0x0030_F000, &[0xFFFE_1234, 0, 0xABCD]);
    mach.run();
    assert_eq!(mach.int("_y"), (0xFFFE_1234u32 as i32) >> 16);
    assert_eq!(mach.bus.peek(0x0030_F001), 0xB390_0000);
    assert_eq!(mach.word("_last"), 0xABCD);
    assert_eq!((0..3).map(|k| mach.bus.peek(0x0030_F003 + k)).collect::<Vec<_>>(), vec![0, 0x10000, 0x20000]);
    assert_eq!(mach.word("_reads"), 0xFFFE_1234);
}

/// Evaluates a tree given a leaf value and an operator function.
type Eval = Box<dyn Fn(&dyn Fn(char) -> i64, &dyn Fn(char, i64, i64) -> i64) -> i64>;

/// A full binary tree of depth `d` over the globals a…h: `(x op y)`, ops by level.
fn tree(d: u32, next: &mut u32) -> (String, Eval) {
    if d == 0 {
        let n = *next;
        *next += 1;
        let c = b"abcdefgh"[((n * 3 + n / 8) % 8) as usize] as char;
        return (c.to_string(), Box::new(move |leaf, _| leaf(c)));
    }
    let op = ['+', '*', '-', '*', '-'][(d - 1) as usize];
    let (ls, lf) = tree(d - 1, next);
    let (rs, rf) = tree(d - 1, next);
    (format!("({ls} {op} {rs})"), Box::new(move |leaf, f| f(op, lf(leaf, f), rf(leaf, f))))
}

#[test]
fn register_pressure_spills_ints_and_floats_in_full() {
    let (e, eval) = tree(5, &mut 0);
    let vals = [-13i64, -6, 1, 8, 15, 22, 29, 37];
    // The float expression is the same tree over fa…fh.
    let fe: String = e.chars().flat_map(|c| if c.is_ascii_lowercase() { vec!['f', c] } else { vec![c] }).collect();
    let src = format!("int a = -13, b = -6, c = 1, d = 8, e = 15, f = 22, g = 29, h = 37, r;\n\
        float fa = -1.3, fb = 0.6, fc = 1.1, fd = 8.25, fe = 1.5, ff = -2.2, fg = 0.29, fh = 3.7, fr;\n\
        void main(void) {{ r = {e}; fr = {fe}; }}");
    let m = run(&src);
    assert!(m.asm.contains("PUSHF\tR"), "the float tree must spill:\n{}", m.asm);
    let iv = eval(&|c| vals[(c as u8 - b'a') as usize], &|op, x, y| {
        let (x, y) = (x as i32, y as i32);
        (match op {
            '+' => x.wrapping_add(y),
            '-' => x.wrapping_sub(y),
            _ => x.wrapping_mul(y),
        }) as i64
    });
    assert_eq!(m.int("_r"), iv as i32);
    let fvals: Vec<u32> = ["-1.3", "0.6", "1.1", "8.25", "1.5", "-2.2", "0.29", "3.7"].iter().map(|t| st(c(t))).collect();
    let enc = |x: c40_emulator::float::F40| x.to_bits40() as i64;
    let dec = |b: i64| c40_emulator::float::F40::from_bits40(b as u64);
    let fv = eval(&|ch| enc(ld(fvals[(ch as u8 - b'a') as usize])), &|op, x, y| {
        enc(match op {
            '+' => add(dec(x), dec(y)),
            '-' => sub(dec(x), dec(y)),
            _ => mul(dec(x), dec(y)),
        })
    });
    assert_eq!(m.word("_fr"), st(dec(fv)));
}

#[test]
fn preprocessor_enums_typedefs_and_pointers_to_pointers() {
    let src = "#define SQR(x) ((x) * (x))\n#define CAT(a, b) a ## b\n#define STR(x) #x\n#define SWAP(t, a, b) do { t tmp_ = (a); (a) = (b); (b) = tmp_; } while (0)\n\
        #if defined(SQR) && !defined(NOPE) && (3 * 4 == 12)\n#define MODE 2\n#elif 1\n#define MODE 3\n#else\n#define MODE 4\n#endif\n\
        #ifdef MODE\ntypedef int word; typedef word *wptr; typedef float (*fop)(float);\n#endif\n\
        enum color { RED, GREEN = 5, BLUE }; enum color col = BLUE;\n\
        word r[12]; word v1 = 3, v2 = 9; word *pv = &v1; wptr *ppv = &pv; char s[] = STR(hello);\n\
        float half(float x) { return x * 0.5; } fop op = half; float fr[2];\n\
        static int sum(int n, ...) { return n; }\n\
        void main(void) { int CAT(my, var) = 4; r[0] = SQR(myvar + 1); r[1] = MODE; r[2] = col + GREEN; r[3] = sizeof(s);\n\
        r[4] = **ppv; *ppv = &v2; r[5] = **ppv; SWAP(word, v1, v2); r[6] = v1 * 10 + v2; r[7] = __LINE__;\n\
        r[8] = s[4]; r[9] = (r[0], r[1] + 1); r[10] = sum(7, 1.5, 2); r[11] = RED;\n\
        fr[0] = op(3.0); fr[1] = v1 > v2 ? fr[0] * 2 : -fr[0]; }";
    let m = run(src);
    assert_eq!(ints(&m, "_r", 12), vec![25, 2, 11, 6, 3, 9, 93, 20, 'o' as i32, 3, 7, 0]);
    let f0 = mul(c("3.0"), c("0.5"));
    assert_eq!(m.at("_fr", 0), st(f0));
    assert_eq!(m.at("_fr", 1), st(mul(f0, c("2"))));
}
