//! `c40emu asm`: source in, COFF object (and listing) out; errors as file:line:col, no
//! output file and a non-zero exit.
use std::path::Path;
use std::process::Command;

#[path = "robust.rs"]
mod robust;

fn tmpdir(name: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40emu-cli-asm-{name}"))
}

/// The words of an object file's `.text` section.
fn text_section(obj: &Path) -> Vec<u32> {
    let c = c40_loader::coff::parse(&std::fs::read(obj).unwrap()).unwrap();
    c.sections.iter().find(|s| s.name == ".text").unwrap().data.clone()
}

fn run(args: &[&std::ffi::OsStr]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).arg("asm").args(args).output().expect("run c40emu");
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

#[test]
fn assembles_prog1_with_default_output_and_listing() {
    let d = tmpdir("ok");
    let src = d.join("prog1.asm");
    std::fs::copy(concat!(env!("CARGO_MANIFEST_DIR"), "/isr-kernel/tests/fixtures/prog1.asm"), &src).unwrap();
    let lst = d.join("prog1.lst");
    let (ok, _out, err) = run(&[src.as_os_str(), "-l".as_ref(), lst.as_os_str()]);
    assert!(ok, "{err}");
    let obj = std::fs::read(d.join("prog1.obj")).expect("default output name");
    let c = c40_loader::coff::parse(&obj).unwrap();
    let golden = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/golden/coff/prog1.obj")).unwrap();
    let g = c40_loader::coff::parse(&golden).unwrap();
    for (a, b) in c.sections.iter().zip(&g.sections) {
        assert_eq!((&a.name, &a.data), (&b.name, &b.data));
    }
    let l = std::fs::read_to_string(&lst).unwrap();
    assert!(l.contains("_start: ldp"), "{l}");
}

#[test]
fn include_dir_and_output_name() {
    let d = tmpdir("inc");
    std::fs::create_dir_all(d.join("inc")).unwrap();
    std::fs::write(d.join("inc/k.inc"), "K\t.set 42\n").unwrap();
    std::fs::write(d.join("m.asm"), "\t.include \"k.inc\"\n\t.data\n\t.word K\n").unwrap();
    let out = d.join("x.obj");
    let (ok, _, err) = run(&[d.join("m.asm").as_os_str(), "-I".as_ref(), d.join("inc").as_os_str(), "-o".as_ref(), out.as_os_str()]);
    assert!(ok, "{err}");
    let c = c40_loader::coff::parse(&std::fs::read(&out).unwrap()).unwrap();
    assert_eq!(c.sections[1].data, vec![42]);
}

#[test]
fn errors_are_reported_and_nothing_is_written() {
    let d = tmpdir("bad");
    let src = d.join("bad.asm");
    std::fs::write(&src, "\t.text\n\tfrobnicate r0\n\tldi @nowhere,r0\n").unwrap();
    let (ok, _, err) = run(&[src.as_os_str()]);
    assert!(!ok);
    let name = src.display().to_string();
    assert!(err.contains(&format!("{name}:2:2: error: unknown instruction `frobnicate`")), "{err}");
    assert!(err.contains(&format!("{name}:3:7: error: undefined symbol `nowhere`")), "{err}");
    assert!(err.contains("2 errors"), "{err}");
    assert!(!d.join("bad.obj").exists());
}

#[test]
fn missing_file() {
    let (ok, _, err) = run(&["/nonexistent/x.asm".as_ref()]);
    assert!(!ok);
    assert!(err.contains("asm: /nonexistent/x.asm:"), "{err}");
}

/// TI's macro language through the command line: macro definitions from an `-I` include, a
/// listing showing the expansion, an error naming the call and the body line; the object's
/// words equal those of the same program expanded by hand (TI's rules).
#[test]
fn macros_from_an_include_with_listing_and_errors() {
    let d = tmpdir("macro");
    std::fs::create_dir_all(d.join("inc")).unwrap();
    std::fs::write(d.join("inc/m.inc"), "SAVE\t.macro r\n\tpush r\n\t.endm\nWAIT\t.macro n\n\tldi n, AR0\nlp?\tsubi 1, AR0\n\tbnz lp?\n\t.endm\n")
        .unwrap();
    std::fs::write(d.join("m.asm"), "\t.include \"m.inc\"\n\t.text\n\tSAVE AR0\n\tWAIT 3\n\tWAIT 4\n").unwrap();
    std::fs::write(d.join("h.asm"), "\t.text\n\tpush AR0\n\tldi 3, AR0\na1\tsubi 1, AR0\n\tbnz a1\n\tldi 4, AR0\na2\tsubi 1, AR0\n\tbnz a2\n")
        .unwrap();
    let lst = d.join("m.lst");
    let inc = d.join("inc");
    let (ok, _, err) = run(&[d.join("m.asm").as_os_str(), "-I".as_ref(), inc.as_os_str(), "-l".as_ref(), lst.as_os_str()]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&[d.join("h.asm").as_os_str()]);
    assert!(ok, "{err}");
    let text = |f: &str| text_section(&d.join(f));
    assert_eq!(text("m.obj"), text("h.obj"));
    assert_eq!(text("m.obj")[0], 0x0F28_0000, "push AR0 (binutils golden row)");
    let l = std::fs::read_to_string(&lst).unwrap();
    assert!(l.contains("ldi 4, AR0"), "the expansion is listed: {l}");
    std::fs::write(d.join("bad.asm"), "\t.include \"m.inc\"\n\t.text\n\tSAVE R99\n").unwrap();
    let (ok, _, err) = run(&[d.join("bad.asm").as_os_str(), "-I".as_ref(), inc.as_os_str()]);
    assert!(!ok);
    let (bad, m) = (d.join("bad.asm").display().to_string(), inc.join("m.inc").display().to_string());
    assert!(err.contains(&format!("{bad}:3:2: error: in expansion of `SAVE` (defined at {m}:1:1) at {m}:2:7: undefined symbol `R99`")), "{err}");
    assert!(!d.join("bad.obj").exists());
}

/// Built-in substitution functions and structure templates through the command line: the
/// object equals the hand-written program (offsets and values by TI's rules), a listing is
/// written, and an unterminated template fails with its file:line:col and no object.
#[test]
fn builtins_and_structs_through_the_command_line() {
    let d = tmpdir("struct");
    std::fs::write(
        d.join("s.asm"),
        "REC\t.struct\nA\t.int\nB\t.float 2\nLEN\t.endstruct\n\t.bss buf, LEN\nbuf\t.tag REC\n\
         \t.asg \"AR1,R2\", regs\n\t.text\n\t.loop\n\t.break $ismember(r, regs) = 0\n\tpush r\n\t.endloop\n\
         \tldi @buf.B, R0\n\tldi $symlen(regs) + LEN, R1\n",
    )
    .unwrap();
    std::fs::write(d.join("h.asm"), "\t.bss buf, 3\n\t.text\n\tpush AR1\n\tpush R2\n\tldi @buf+1, R0\n\tldi 0 + 3, R1\n").unwrap();
    let lst = d.join("s.lst");
    let (ok, _, err) = run(&[d.join("s.asm").as_os_str(), "-l".as_ref(), lst.as_os_str()]);
    assert!(ok, "{err}");
    let (ok, _, err) = run(&[d.join("h.asm").as_os_str()]);
    assert!(ok, "{err}");
    let text = |f: &str| text_section(&d.join(f));
    assert_eq!(text("s.obj"), text("h.obj"));
    let l = std::fs::read_to_string(&lst).unwrap();
    // push AR1: binutils golden `push AR0` 0f280000 with AR1 (9) in bits 16-20.
    assert!(l.contains("0000 0F290000") && l.contains("ldi @buf.B, R0"), "listing: {l}");
    std::fs::write(d.join("bad.asm"), "\t.data\nT\t.struct\nx\t.word\n").unwrap();
    let (ok, _, err) = run(&[d.join("bad.asm").as_os_str()]);
    assert!(!ok);
    assert!(err.contains(&format!("{}:2:3: error: `.struct` without `.endstruct`", d.join("bad.asm").display())), "{err}");
    assert!(!d.join("bad.obj").exists());
}
