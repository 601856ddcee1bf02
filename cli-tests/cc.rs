//! `c40emu cc` and `c40emu build` end to end (runs the built binary): outputs by
//! extension, `-s`, `-I`, `-D`, errors as file:line:col with nothing written, and the
//! seed's kernel built with its own .cmd file.
use std::path::Path;
use std::process::Command;

fn tmpdir(name: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40emu-cli-cc-{name}"))
}

fn run(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).args(args).output().expect("run c40emu");
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn os(s: &str) -> &std::ffi::OsStr {
    s.as_ref()
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const PROG: &str = "#include \"defs.h\"\nint g = SCALE;\nfloat f = 0.5;\nint twice(int x) { return x * 2; }\nvoid main(void)\n{\n    g = twice(g) + OFFSET;\n    f = f * g;\n}\n";

#[test]
fn cc_writes_assembly_next_to_the_source_by_default() {
    let d = tmpdir("asm");
    std::fs::create_dir_all(d.join("inc")).unwrap();
    std::fs::write(d.join("inc/defs.h"), "#define SCALE 21\n").unwrap();
    let src = d.join("p.c");
    std::fs::write(&src, PROG).unwrap();
    let (ok, _, err) = run(&[os("cc"), src.as_os_str(), os("-I"), d.join("inc").as_os_str(), os("-D"), os("OFFSET=3")]);
    assert!(ok, "{err}");
    let asm = std::fs::read_to_string(d.join("p.asm")).expect("default output p.asm");
    assert!(asm.contains("_main:") && asm.contains("CALL\t_twice") && asm.contains("ADDI\t3,R0"), "{asm}");
    assert!(!asm.contains(";    7|"), "no source lines without -s");
}

#[test]
fn cc_s_interleaves_the_source_and_obj_output_assembles() {
    let d = tmpdir("obj");
    std::fs::write(d.join("defs.h"), "#define SCALE 2\n#define OFFSET 1\n").unwrap();
    let src = d.join("p.c");
    std::fs::write(&src, PROG).unwrap();
    let obj = d.join("out.obj");
    let (ok, _, err) = run(&[os("cc"), src.as_os_str(), os("-s"), os("-o"), obj.as_os_str()]);
    assert!(ok, "{err}");
    let c = c40_loader::coff::parse(&std::fs::read(&obj).unwrap()).expect("a COFF object");
    assert!(c.symbols.iter().any(|s| s.name == "_main"));
    assert!(c.sections.iter().any(|s| s.name == ".text" && !s.data.is_empty()));
    let listing = std::fs::read_to_string(d.join("out.asm")).expect("-s keeps the listing next to the object");
    assert!(listing.contains(";    7|     g = twice(g) + OFFSET;"), "{listing}");
}

#[test]
fn cc_reports_errors_and_writes_nothing() {
    let d = tmpdir("bad");
    let src = d.join("bad.c");
    std::fs::write(&src, "void main(void)\n{\n    int x;\n    x = 1\n    x = 2;\n}\n").unwrap();
    let (ok, _, err) = run(&[os("cc"), src.as_os_str()]);
    assert!(!ok);
    let name = src.display().to_string();
    assert!(err.contains(&format!("{name}:4:10: error: expected `;` after the expression, found `x`")), "{err}");
    assert!(err.contains("1 error"), "{err}");
    assert!(!d.join("bad.asm").exists());
}

#[test]
fn cc_compiles_the_seed_kernels_with_the_builtin_headers() {
    let d = tmpdir("kern");
    for k in ["C40SDOF", "C40DDOF", "C40DDOFF"] {
        let out = d.join(format!("{k}.asm"));
        let src = root().join(format!("isr-kernel/kernels/{k}.C"));
        let (ok, _, err) = run(&[os("cc"), src.as_os_str(), os("-s"), os("-o"), out.as_os_str()]);
        assert!(ok, "{k}: {err}");
        let asm = std::fs::read_to_string(&out).unwrap();
        assert!(asm.contains("_c_int04:") && asm.contains("RETI"), "{k}");
    }
}

#[test]
fn build_links_the_kernel_with_its_cmd_and_writes_the_map_next_to_the_output() {
    let d = tmpdir("build");
    let out = d.join("SDOF.OUT");
    let src = root().join("isr-kernel/kernels/C40SDOF.C");
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    let (ok, _, err) = run(&[os("build"), src.as_os_str(), os("--cmd"), cmd.as_os_str(), os("-o"), out.as_os_str()]);
    assert!(ok, "{err}");
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).expect("an executable");
    let text = c.sections.iter().find(|s| s.name == ".text").unwrap();
    assert_eq!(text.paddr, 0x8000_0000, ".text > ERAM2");
    let vector = c.sections.iter().find(|s| s.name == ".vector").unwrap();
    assert_eq!(vector.paddr, 0x002F_FC00, ".vector align=512 > IRAM1");
    let map = std::fs::read_to_string(d.join("C40SDOF.MAP")).expect("the map the .cmd names, next to the output");
    assert!(map.contains("<SDOF.OUT>") && map.contains(".cinit") && map.contains("rts40.lib(boot.obj)"), "{map}");
}

/// A program for `exec` needs no .cmd: without `--cmd` `build` links with the seed's
/// C40SDOF.CMD (built in), writes FILE.out and no map.
#[test]
fn build_without_a_cmd_links_with_the_seeds_tim40_map() {
    let d = tmpdir("buildnocmd");
    let src = d.join("dot.c");
    // 1·0.5 + 2·0.25 + 3·0.125 + 4·0.0625 = 1.625, exact in the C40's float.
    std::fs::write(&src, "float x[4] = {1, 2, 3, 4};\nfloat h[4] = {0.5, 0.25, 0.125, 0.0625};\nfloat result;\nint main(void)\n{\n  int i; float acc = 0;\n  for (i = 0; i < 4; i++) acc += x[i] * h[i];\n  result = acc;\n  return 0;\n}\n").unwrap();
    let (ok, _, err) = run(&[os("build"), src.as_os_str()]);
    assert!(ok, "{err}");
    assert!(err.contains("build: no --cmd: linking with the seed's C40SDOF.CMD"), "{err}");
    let out = d.join("dot.out");
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).expect("an executable named after the source");
    assert_eq!(c.sections.iter().find(|s| s.name == ".text").unwrap().paddr, 0x8000_0000, ".text > ERAM2");
    assert_eq!(c.sections.iter().find(|s| s.name == ".bss").unwrap().paddr & 0xFFFF_0000, 0x0030_0000, ".bss > ERAM0");
    assert!(!d.join("C40SDOF.MAP").exists() && !d.join("C40SDOF.OUT").exists());
    let (ok, stdout, err) = run(&[os("exec"), out.as_os_str(), os("--dump"), os("_result:f")]);
    assert!(ok, "{err}");
    assert!(stdout.contains("_result = 1.625"), "{stdout}");
}

#[test]
fn build_reports_compile_errors() {
    let d = tmpdir("buildbad");
    let src = d.join("C40SDOF.C");
    std::fs::write(&src, "void main(void) { undefined_var = 1; }\n").unwrap();
    let cmd = root().join("isr-kernel/cmd/C40SDOF.CMD");
    let (ok, _, err) = run(&[os("build"), src.as_os_str(), os("--cmd"), cmd.as_os_str(), os("-o"), d.join("x.out").as_os_str()]);
    assert!(!ok);
    assert!(err.contains("C40SDOF.C:1:19: error: `undefined_var` is not declared"), "{err}");
    assert!(!d.join("x.out").exists());
}

/// A program with structs (a linked list walked with `->`, a struct copy) built with
/// `c40emu build` and run with `exec`: 10 + 20 + 30 = 60; the copy's float is 2.5.
#[test]
fn build_and_exec_a_program_with_structs() {
    let d = tmpdir("buildstructs");
    let src = d.join("list.c");
    std::fs::write(&src, "struct node { int v; float f; struct node *next; };\n\
        struct node a = { 10, 2.5 }, b = { 20 }, c = { 30 }, copy;\n\
        int sum = 0; float copied;\n\
        int main(void)\n{\n  struct node *p;\n  a.next = &b; b.next = &c; c.next = 0;\n\
        for (p = &a; p; p = p->next) sum += p->v;\n  copy = a; copied = copy.f;\n  return 0;\n}\n").unwrap();
    let (ok, _, err) = run(&[os("build"), src.as_os_str()]);
    assert!(ok, "{err}");
    let out = d.join("list.out");
    let (ok, stdout, err) = run(&[os("exec"), out.as_os_str(), os("--dump"), os("_sum:i"), os("--dump"), os("_copied:f")]);
    assert!(ok, "{err}");
    assert!(stdout.contains("_sum = 60"), "{stdout}");
    assert!(stdout.contains("_copied = 2.5"), "{stdout}");
}

/// `exec --dump state` of a struct global prints each member by the COFF structure records
/// the compiler writes (`.stag`/`.member`/`.eos`), floats as floats and ints as ints; a
/// `:COUNT` or format letter dumps words as before. Values by hand: the C40 single 2.0 is
/// exponent 1, mantissa 0 = 0x01000000 = 16777216 read as an int (the union's other member).
#[test]
fn exec_dumps_a_struct_global_member_by_member() {
    let d = tmpdir("structdump");
    let src = d.join("st.c");
    std::fs::write(&src, "struct pt { float x; int y; };\nunion num { int i; float f; };\n\
        typedef struct { struct pt a; float w[3]; union num n; struct pt *next; unsigned k; } Box;\n\
        Box state;\nstruct pt pts[2];\n\
        int main(void)\n{\n  state.a.x = 0.125; state.a.y = -3; state.w[0] = 1.5; state.w[1] = -0.03125; state.w[2] = 4.0;\n\
        state.n.f = 2.0; state.next = &pts[1]; state.k = 7; pts[0].x = 0.0; pts[1].x = -0.5; pts[0].y = 9; pts[1].y = 0;\n  return 0;\n}\n").unwrap();
    let (ok, _, err) = run(&[os("build"), src.as_os_str()]);
    assert!(ok, "{err}");
    let out = d.join("st.out");
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).unwrap();
    let pts = c.symbols.iter().find(|s| s.name == "_pts").expect("_pts").value;
    let json = d.join("st.json");
    let (ok, stdout, err) = run(&[os("exec"), out.as_os_str(), os("--dump"), os("state"), os("--dump"), os("pts"), os("--dump"), os("state:f"), os("--json"), json.as_os_str()]);
    assert!(ok, "{err}");
    let next = format!("state.next = {}", pts + 2);
    let want = [
        "state.a.x = 0.125",
        "state.a.y = -3",
        "state.w[0..3] = 1.5 -0.03125 4.0",
        "state.n.i = 16777216",
        "state.n.f = 2.0",
        next.as_str(),
        "state.k = 7",
        "pts[0].x = 0.0",
        "pts[0].y = 9",
        "pts[1].x = -0.5",
        "pts[1].y = 0",
        "state = 0.125",
    ];
    let got: Vec<&str> = stdout.lines().take(want.len()).collect();
    assert_eq!(got, want, "{stdout}");
    // The JSON's dump covers the whole object: 8 words.
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["dumps"][0]["words"].as_array().map(Vec::len), Some(8), "{j}");
    // objdump -t lists the records: the tag (N_DEBUG), a member at bit 32, the .eos of a
    // 64-bit struct, the union's member (C_MOU) at 0.
    let (ok, syms, err) = run(&[os("objdump"), os("-t"), out.as_os_str()]);
    assert!(ok, "{err}");
    for want in [
        "(sec -2)(ty    8)(scl  10 C_STRTAG ) (nx 1) 0x00000000 _pt",
        "(sec -1)(ty    4)(scl   8 C_MOS    ) (nx 1) 0x00000020 _y",
        "(sec -1)(ty    0)(scl 102 C_EOS    ) (nx 1) 0x00000040 .eos",
        "(sec -2)(ty    9)(scl  12 C_UNTAG  ) (nx 1) 0x00000000 _num",
        "(sec -1)(ty    6)(scl  11 C_MOU    ) (nx 1) 0x00000000 _f",
    ] {
        assert!(syms.contains(want), "{want} missing:\n{syms}");
    }
}
