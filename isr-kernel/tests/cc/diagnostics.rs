//! Bad C programs: each mistake gives exactly one error, placed at `file:line:col`, saying
//! what was expected or what is wrong — and never a panic.

use c40_isr_kernel::cc::{self, CcOptions};

/// (source, `line:col`, text the message must contain)
const CORPUS: &[(&str, &str, &str)] = &[
    ("int x;\nvoid main(void)\n{\n    x = 1\n    x = 2;\n}\n", "4:10", "expected `;` after the expression, found `x`"),
    ("void main(void)\n{\n    int y;\n    y = (1 + 2;\n}\n", "4:15", "expected `)` to close the parenthesis, found `;`"),
    ("void main(void)\n{\n    z = 3;\n}\n", "3:5", "`z` is not declared"),
    ("void main(void)\n{\n    int a;\n    a = 1;\n", "4:11", "expected `}` to end the function body, found the end of the file"),
    ("int f(int a, int b);\nvoid main(void)\n{\n    f(1);\n}\n", "4:6", "`f` takes 2 arguments, but 1 was given"),
    ("void main(void)\n{\n    float *p; int i;\n    i = p * 2;\n}\n", "4:11", "invalid operands to `*`: `float *` and `int`"),
    ("void main(void)\n{\n    5 = 3;\n}\n", "3:5", "assignment needs an lvalue"),
    ("void main(void)\n{\n    break;\n}\n", "3:5", "`break` outside a loop or `switch`"),
    ("#include \"nosuch.h\"\nvoid main(void) {}\n", "1:2", "cannot find include file `nosuch.h`"),
    ("#if 1\nint x;\nvoid main(void) {}\n", "1:1", "expected `#endif`"),
    ("int x;\nint x = 1;\nint x = 2;\nvoid main(void) {}\n", "3:5", "redefinition of `x`"),
    ("void main(void)\n{\n    float f;\n    f = f % 2.0;\n}\n", "4:11", "`%` needs integer operands"),
    ("void f(void) { return 1; }\nvoid main(void) {}\n", "1:23", "a `void` function cannot return a value"),
    ("void main(void)\n{\n    int a[3];\n    a = 0;\n}\n", "4:5", "an array cannot be assigned"),
    ("struct s { int a : 4; };\nvoid main(void) {}\n", "1:18", "bit-fields are not supported"),
    ("void main(void)\n{\n    int x;\n    x = 0x;\n}\n", "4:9", "hexadecimal constant `0x` has no digits"),
    ("void main(void)\n{\n    char *s = \"abc;\n}\n", "3:15", "unterminated string literal"),
    ("/* unterminated\nvoid main(void) {}\n", "1:1", "unterminated comment (expected `*/`"),
    ("void main(void)\n{\n    int x;\n    x = *x;\n}\n", "4:9", "cannot dereference `int`"),
    ("void main(void)\n{\n    int x;\n    switch (x) { case 1: case 1: break; }\n}\n", "4:31", "duplicate `case` value 1"),
    ("int a[-1];\nvoid main(void) {}\n", "1:7", "array size must be positive"),
    ("#define F(a, b) a + b\nint x = F(1);\nvoid main(void) {}\n", "2:9", "macro `F` takes 2 arguments, but 1 was given"),
    ("void main(void)\n{\n    int x;\n    x = 1 +;\n}\n", "4:12", "expected an expression, found `;`"),
    ("void main(void)\n{\n    if (1) { } else else { }\n}\n", "3:21", "`else` without a matching `if`"),
    ("int main(void)\n{\n    goto nowhere;\n}\n", "3:5", "label `nowhere` used but not defined"),
    ("void main(void)\n{\n    float f; int *p;\n    p = f;\n}\n", "4:9", "cannot convert `float` to `int *`"),
    ("void main(void)\n{\n    int x = 3 @ 4;\n}\n", "3:15", "the stray character `@`"),
    ("void main(void)\n{\n    const int c = 1;\n    c = 2;\n}\n", "4:5", "the object is `const`"),
    ("int x\nvoid main(void) {}\n", "1:6", "expected `,` or `;` after the declarator, found `void`"),
    ("void main(void)\n{\n    unsigned float u;\n}\n", "3:5", "invalid combination of type specifiers"),
    ("void main(void)\n{\n    int f;\n    f(2);\n}\n", "4:5", "is not a function"),
    ("void g(void);\nvoid main(void)\n{\n    int x;\n    x = g();\n}\n", "5:10", "a `void` expression has no value"),
    ("#error stop here\n", "1:2", "#error stop here"),
    ("void main(void)\n{\n    for (;;\n}\n", "3:12", "expected `)` after the `for` clauses"),
    ("int f(a, b) int a; int b; { return a; }\n", "1:7", "old-style (K&R) parameter lists are not supported"),
    ("void main(void)\n{\n    double d = 1e99;\n}\n", "3:16", "out of the C40's float range"),
    ("void c_int04(int x) { }\n", "1:6", "interrupt function `c_int04` cannot take parameters"),
    ("#define X(a) #b\n", "1:14", "`#` in a function-like macro must be followed by a parameter name"),
    ("void main(void)\n{\n    int x;\n    x = 1 / 0.5 % 3;\n}\n", "4:17", "`%` needs integer operands"),
    ("#if 1 +\n#endif\n", "1:7", "expected a value at the end of the #if expression"),
    ("#else\n", "1:2", "#else without #if"),
    ("int a[2] = {1, 2, 3};\n", "1:12", "too many initializers for an array of 2"),
    ("int x = y;\n", "1:9", "`y` is not declared"),
    ("int g; int *p = &g + 1; int n = g;\n", "1:33", "must be a constant"),
    ("void main(void)\n{\n    int i;\n    i = sizeof(void);\n}\n", "4:9", "`sizeof` of `void`"),
    ("void main(void) { continue; }\n", "1:19", "`continue` outside a loop"),
    ("typedef int T;\nvoid main(void) { int x; x = T; }\n", "2:30", "`T` is a type name, not a value"),
    ("void main(void) { int x; x = 09; }\n", "1:30", "invalid digit `9` in octal constant `09`"),
    ("void main(void) { int x; x = 4294967296; }\n", "1:30", "is too large"),
    ("void main(void) { case 3: ; }\n", "1:19", "`case` outside a `switch`"),
];

#[test]
fn each_mistake_gives_one_clear_diagnostic() {
    assert!(CORPUS.len() >= 20);
    crate::cc_common::assert_one_error_each(CORPUS);
}

#[test]
fn one_error_per_function_at_most() {
    let src = "void f(void) { x = 1; y = 2; }\nvoid g(void) { int a; a = *a; a = *a; }\nvoid h(void) { int b; b = 1; }\n";
    let d = cc::compile(src, "m.c", &CcOptions::default()).unwrap_err();
    let e: Vec<String> = d.iter().filter(|d| d.is_error()).map(|d| d.to_string()).collect();
    assert_eq!(e, vec!["m.c:1:16: error: `x` is not declared", "m.c:2:27: error: cannot dereference `int` (not a pointer)"]);
}

#[test]
fn errors_in_headers_name_the_header() {
    let mut loader = cc::memory_loader(vec![("defs.h".into(), "int ok;\nint broken(;\n".into())]);
    let d = cc::compile_full("#include \"defs.h\"\nvoid main(void) {}\n", "main.c", &CcOptions::default(), &mut loader).unwrap_err();
    assert_eq!(d[0].to_string(), "defs.h:2:12: error: expected a parameter type, found `;`");
}

#[test]
fn warnings_do_not_stop_the_compile() {
    let mut l = cc::memory_loader(vec![]);
    let c = cc::compile_full("int *p; void main(void) { p = 5; undeclared(3); }\n", "w.c", &CcOptions::default(), &mut l).unwrap();
    let w: Vec<String> = c.warnings.iter().map(|d| d.to_string()).collect();
    assert!(w.iter().any(|m| m.contains("w.c:1:31: warning: assignment makes a pointer")), "{w:?}");
    assert!(w.iter().any(|m| m.contains("implicit declaration of function `undeclared`")), "{w:?}");
}
