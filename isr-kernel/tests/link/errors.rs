//! Every error is a clear message with file:line:col (command files) or the file name
//! (objects), never a panic.

use crate::link_common;
use c40_isr_kernel::link::{self, cmdfile, driver, Input, LinkOptions};
use c40_loader::coff::RelocType;
use link_common::*;
use proptest::prelude::*;
use std::path::PathBuf;

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
fn temp_dir(tag: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-linkerr-{tag}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

/// A small object: .text of `text` words defining `_start`, calling `ext` if given.
fn obj(file: &str, text: u32, def: &str, ext: Option<&str>) -> Obj {
    let mut o = Obj::new(file);
    let mut words = vec![0x0C80_0000u32; text as usize];
    if ext.is_some() {
        words[0] = 0x62FF_FFFF;
    }
    let t = o.section(".text", Some(words), 0);
    o.global(def, t, 0);
    if let Some(e) = ext {
        let i = o.extern_ref(e);
        o.reloc(t, 0, i, RelocType::PCR24);
    }
    o
}

const MEM: &str =
    "MEMORY { IRAM0: o = 002FF800h l = 0400h\n ERAM2: org = 80000000h len = 8000h }\n";

/// Run the driver on a .cmd with `text` and the given objects; the error messages.
fn errors(tag: &str, text: &str, objs: &[(&str, Obj)]) -> Vec<String> {
    let (_dir_tmp, dir) = temp_dir(tag);
    for (n, o) in objs {
        std::fs::write(dir.join(n), o.bytes()).unwrap();
    }
    std::fs::write(dir.join("t.cmd"), text).unwrap();
    let cfg = driver::Config {
        cwd: dir.clone(),
        lib_dirs: vec![],
    };
    let r = driver::run(&["t.cmd".to_string()], &cfg);
    match r {
        Ok(_) => vec![],
        Err(e) => e.iter().map(|d| d.to_string()).collect(),
    }
}

fn one(tag: &str, text: &str, objs: &[(&str, Obj)]) -> String {
    let e = errors(tag, text, objs);
    assert_eq!(e.len(), 1, "{e:#?}");
    e[0].clone()
}

#[test]
fn overflow_of_a_memory_range() {
    let e = one(
        "overflow",
        &format!("a.obj -e _start\n{MEM}SECTIONS {{\n  .text : > ERAM2\n}}"),
        &[("a.obj", obj("a.asm", 0x8001, "_start", None))],
    );
    assert_eq!(
        e,
        "t.cmd:5:3: error: output section `.text` (0x8001 words, aligned to 1) does not fit in memory range `ERAM2` \
         (origin 0x80000000, length 0x8000, 0x0 words used, largest free gap 0x8000)"
    );
}

#[test]
fn overflow_without_a_binding() {
    // Not listed: goes to the first range that fits; none does.
    let e = one(
        "nofit",
        &format!("a.obj\n{MEM}"),
        &[("a.obj", obj("a.asm", 0x9000, "_start", None))],
    );
    assert_eq!(
        e,
        "error: output section `.text` (0x9000 words) does not fit in any memory range"
    );
}

#[test]
fn overlapping_sections_and_ranges() {
    let mut a = obj("a.asm", 8, "_start", None);
    a.section(".data", Some(vec![1, 2, 3]), 0);
    let e = one(
        "overlap",
        &format!("a.obj\n{MEM}SECTIONS {{ .text : 0x80000000\n .data : 0x80000004 }}"),
        &[("a.obj", a)],
    );
    assert_eq!(
        e,
        "t.cmd:5:2: error: output section `.data` (0x80000004..0x80000007) overlaps output section `.text` (0x80000000..0x80000008)"
    );
    let e = one(
        "memoverlap",
        "a.obj MEMORY { A: o = 0x100 l = 0x100\n B: o = 0x180 l = 0x10 }",
        &[("a.obj", obj("a.asm", 1, "_start", None))],
    );
    assert_eq!(e, "t.cmd:2:2: error: memory range `B` (0x00000180..0x00000190) overlaps memory range `A` (0x00000100..0x00000200)");
    // An explicit address outside every configured range.
    let e = one(
        "outside",
        &format!("a.obj\n{MEM}SECTIONS {{ .text : 0x1000 }}"),
        &[("a.obj", obj("a.asm", 1, "_start", None))],
    );
    assert_eq!(e, "t.cmd:4:12: error: output section `.text` (0x00001000..0x00001001) is not inside any configured MEMORY range");
}

#[test]
fn undefined_and_duplicate_symbols() {
    let e = one(
        "undef",
        &format!("a.obj b.obj\n{MEM}"),
        &[
            ("a.obj", obj("a.asm", 2, "_start", Some("_missing"))),
            ("b.obj", obj("b.asm", 2, "_other", Some("_missing"))),
        ],
    );
    assert_eq!(e, "a.obj: error: undefined symbol `_missing`, referenced in a.obj(.text+0x0), b.obj(.text+0x0)");
    let e = one(
        "dup",
        &format!("a.obj b.obj\n{MEM}"),
        &[
            ("a.obj", obj("a.asm", 2, "_start", None)),
            ("b.obj", obj("b.asm", 2, "_start", None)),
        ],
    );
    assert_eq!(
        e,
        "b.obj: error: symbol `_start` is defined more than once: in a.obj and in b.obj"
    );
    let e = one(
        "entry",
        &format!("a.obj -e c_int00\n{MEM}"),
        &[("a.obj", obj("a.asm", 2, "_start", None))],
    );
    assert_eq!(
        e,
        "t.cmd:1:7: error: entry point symbol `c_int00` is not defined"
    );
}

#[test]
fn pc_relative_out_of_range() {
    // A call in ERAM2 (0x80000000) to a function in IRAM0 (0x2FF800): far beyond ±2^23.
    let e = one(
        "pcrel",
        &format!("a.obj b.obj\n{MEM}SECTIONS {{ .text : {{ a.obj(.text) }} > ERAM2\n fast : {{ b.obj(.text) }} > IRAM0 }}"),
        &[("a.obj", obj("a.asm", 2, "_start", Some("_far"))), ("b.obj", obj("b.asm", 1, "_far", None))],
    );
    assert_eq!(
        e,
        "a.obj: error: PCR24 at a.obj(.text+0x0): PC-relative displacement to `_far` is -2144339969 words, outside the signed 24-bit range"
    );
    // PCRWORD (16-bit): 0x9000 words away is out of range, 0x10 is not.
    let mut a = Obj::new("c.asm");
    let t = a.section(".text", Some(vec![0x6A00_FFFF]), 0);
    a.global("_start", t, 0);
    let i = a.extern_ref("_t");
    a.reloc(t, 0, i, RelocType::PCRWORD);
    let mut b = Obj::new("d.asm");
    let bt = b.section(".text", Some(vec![0; 0x9000]), 0);
    b.global("_pad", bt, 0);
    let mut c = Obj::new("e.asm");
    let ct = c.section(".text", Some(vec![0]), 0);
    c.global("_t", ct, 0);
    let inputs = [
        Input::object("c.obj", a.c.clone()),
        Input::object("d.obj", b.c),
        Input::object("e.obj", c.c.clone()),
    ];
    let e = link::link(&inputs, &LinkOptions::default()).unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(e[0].to_string().contains("PCRWORD at c.obj(.text+0x0): PC-relative displacement to `_t` is 36864 words, outside the signed 16-bit range"), "{}", e[0]);
    let ok = link::link(
        &[Input::object("c.obj", a.c), Input::object("e.obj", c.c)],
        &LinkOptions::default(),
    )
    .unwrap();
    assert_eq!(
        ok.coff.sections[0].data,
        vec![0x6A00_0000, 0],
        "target right after the branch: displacement 0"
    );
}

#[test]
fn missing_input_file_and_library() {
    let e = one("missing", "nothere.obj\n", &[]);
    assert!(
        e.starts_with("t.cmd:1:1: error: cannot find input file `nothere.obj` (looked for "),
        "{e}"
    );
    let e = one(
        "missinglib",
        "a.obj\n  -l rts40.lib\n",
        &[("a.obj", obj("a.asm", 1, "_start", None))],
    );
    assert!(
        e.starts_with("t.cmd:2:3: error: cannot find library `rts40.lib` (looked for "),
        "{e}"
    );
    let e = one("notcoff", "a.obj\n", &[]);
    assert!(e.contains("cannot find input file `a.obj`"), "{e}");
}

#[test]
fn bad_command_file_syntax() {
    let cases: &[(&str, &str)] = &[
        ("a.obj /* never closed\n", "t.cmd:1:7: error: unterminated comment (`/*` without `*/`)"),
        ("MEMORY { R: length = 10h }", "t.cmd:1:10: error: memory range `R` has no origin"),
        ("-z a.obj", "t.cmd:1:1: error: unknown linker option `-z`"),
        ("SECTIONS {\n  .text > ERAM2\n}", "t.cmd:2:9: error: expected `:` after output section `.text`, found `>`"),
        ("MEMORY { R: o = 12z l = 1 }", "t.cmd:1:17: error: bad number `12z`"),
        ("MEMORY { R: o = 0 l = 1 ", "t.cmd:1:1: error: MEMORY block is not closed (missing `}`)"),
        ("a.obj -o", "t.cmd:1:7: error: option `-o` needs an argument"),
        ("SECTIONS { .v align=500 : {} }", "t.cmd:1:21: error: align = 500 is not a power of 2"),
        ("MEMORY { R: start = 0 }", "t.cmd:1:13: error: unknown MEMORY keyword `start` (expected origin, length or fill)"),
        ("MEMORY { R: o=0 l=1\n R: o=2 l=1 }", "t.cmd:2:2: error: memory range `R` is already defined at t.cmd:1:10"),
        ("SECTIONS { .t : type = ROM }", "t.cmd:1:24: error: unknown section type `ROM` (expected COPY, DSECT or NOLOAD)"),
        ("a.obj }", "t.cmd:1:7: error: unexpected `}` outside MEMORY or SECTIONS"),
        ("MEMORY { R: o = 10/0 l = 1 }", "t.cmd:1:19: error: division by zero"),
        ("SECTIONS { .t : { a.obj(.text } }", "t.cmd:1:31: error: expected an input section name or `)`, found `}`"),
        ("MEMORY { R: o = 0FFFFFFFFh l = 2 }", "t.cmd:1:10: error: memory range `R` (0xffffffff + 0x2) goes past the 32-bit address space"),
        ("-stack big", "t.cmd:1:1: error: option `-stack` needs a number, not `big`"),
        ("SECTIONS { .t : > A > B }", "t.cmd:1:21: error: output section `.t` is allocated twice"),
        ("SECTIONS { .t : {} .t : {} }", "t.cmd:1:20: error: output section `.t` is already specified at t.cmd:1:12"),
        ("MEMORY { R(RWZ): o = 0 l = 1 }", "t.cmd:1:10: error: memory attribute `Z` of `R` is not one of R, W, I, X"),
    ];
    for (text, want) in cases {
        let e = errors("syntax", text, &[]);
        assert_eq!(e, vec![want.to_string()], "for {text:?}");
    }
}

#[test]
fn undefined_memory_range_in_sections() {
    let e = one(
        "nomem",
        &format!("a.obj\n{MEM}SECTIONS {{\n .text : > ERAM9 }}"),
        &[("a.obj", obj("a.asm", 1, "_start", None))],
    );
    assert_eq!(e, "t.cmd:5:2: error: memory range `ERAM9` for output section `.text` is not defined in MEMORY");
}

#[test]
fn bad_object_file() {
    let (_dir_tmp, dir) = temp_dir("badobj");
    let mut bytes = obj("a.asm", 1, "_start", None).bytes();
    bytes.truncate(40);
    std::fs::write(dir.join("a.obj"), &bytes).unwrap();
    let cfg = driver::Config {
        cwd: dir.clone(),
        lib_dirs: vec![],
    };
    let e = driver::run(&["a.obj".to_string()], &cfg).unwrap_err();
    assert_eq!(e.len(), 1);
    assert!(
        e[0].to_string()
            .contains("a.obj: error: not a valid COFF object: "),
        "{}",
        e[0]
    );
}

fn seed_text() -> String {
    std::fs::read_to_string(manifest().join("cmd/C40SDOF.CMD")).unwrap()
}

/// Link a small object under whatever MEMORY/SECTIONS `text` gives (errors are fine).
fn try_link(text: &str) {
    if let Ok(c) = cmdfile::parse(text, "p.cmd") {
        let mut opts = LinkOptions::default();
        for it in c.items {
            match it {
                cmdfile::Item::Memory(m) => opts.memory.extend(m),
                cmdfile::Item::Sections(s) => opts.sections.extend(s),
                cmdfile::Item::Opt(cmdfile::Opt::Stack(n), _) => opts.stack = Some(n),
                cmdfile::Item::Opt(cmdfile::Opt::RomInit, _) => opts.autoinit = link::AutoInit::Rom,
                _ => {}
            }
        }
        let mut o = obj("p.asm", 3, "_start", None);
        o.section(".vector", Some(vec![0; 4]), 0);
        o.section(".bss", None, 5);
        let _ = link::link(&[Input::object("p.obj", o.c)], &opts);
    }
}

fn prog1_options() -> LinkOptions {
    let cmd = manifest().join("tests/fixtures/prog1.cmd");
    let cfg = driver::Config {
        cwd: manifest(),
        lib_dirs: vec![],
    };
    driver::collect(&[cmd.display().to_string()], &cfg)
        .unwrap()
        .options
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Libraries: random bytes after the magic, and a valid library with bytes changed.
    #[test]
    fn archives_never_panic(tail in proptest::collection::vec(any::<u8>(), 0..400),
                            edits in proptest::collection::vec((0usize..2000, any::<u8>()), 1..8)) {
        let mut b = b"!<arch>\n".to_vec();
        b.extend(&tail);
        let _ = link::Archive::parse(&b);
        let mut o = Obj::new("m.asm");
        let t = o.section(".text", Some(vec![1, 2, 3]), 0);
        o.global("_f", t, 0);
        let lib = link::Archive::from_objects(&[("m.obj".into(), o.c.clone()), ("a_long_member_name.obj".into(), o.c)]).unwrap();
        let mut b = lib.to_bytes();
        for (at, v) in edits {
            let n = b.len();
            b[at % n] = v;
        }
        if let Ok(a) = link::Archive::parse(&b) {
            let main = obj("x.asm", 1, "_start", Some("_f"));
            let _ = link::link(&[Input::object("x.obj", main.c), Input::library("m.lib", a)], &LinkOptions::default());
        }
    }

    /// prog1.obj with bytes changed: whatever the reader accepts, the linker takes without
    /// panicking (relocations, symbols and sizes may now be anything).
    #[test]
    fn mutated_objects_never_panic(edits in proptest::collection::vec((0usize..894, any::<u8>()), 1..12)) {
        let mut b = std::fs::read(golden("prog1.obj")).unwrap();
        for (at, v) in edits {
            let n = b.len();
            b[at % n] = v;
        }
        if let Ok(c) = c40_loader::coff::parse(&b) {
            let _ = link::link(&[Input::object("prog1.obj", c.clone())], &prog1_options());
            let _ = link::link(&[Input::object("prog1.obj", c)], &LinkOptions::default());
        }
    }

    #[test]
    fn random_text_never_panics(s in "\\PC{0,200}") {
        let _ = cmdfile::parse(&s, "p.cmd");
        try_link(&s);
    }

    #[test]
    fn token_soup_never_panics(toks in proptest::collection::vec(prop_oneof![
        Just("MEMORY"), Just("SECTIONS"), Just("{"), Just("}"), Just(":"), Just("="), Just(">"), Just("("), Just(")"),
        Just(","), Just("origin"), Just("length"), Just("o"), Just("l"), Just("align"), Just("load"), Just("run"),
        Just("fill"), Just("type"), Just("COPY"), Just("PAGE"), Just("0"), Just("400h"), Just("0x80000000"),
        Just("0FFFFFFFFh"), Just("-1"), Just("*"), Just(".text"), Just(".bss"), Just("R"), Just("-x"), Just("-o"),
        Just("/*"), Just("*/"), Just("+"), Just("<<"), Just("~"), Just("\""), Just("a.obj"), Just("block"), Just("-stack")
    ], 0..60)) {
        let s = toks.join(" ");
        let _ = cmdfile::parse(&s, "p.cmd");
        try_link(&s);
    }

    #[test]
    fn mutated_seed_cmd_never_panics(pos in 0usize..4000, len in 0usize..40, ins in "\\PC{0,8}") {
        let t = seed_text();
        let chars: Vec<char> = t.chars().collect();
        let p = pos.min(chars.len());
        let e = (p + len).min(chars.len());
        let mutated: String = chars[..p].iter().chain(ins.chars().collect::<Vec<_>>().iter()).chain(chars[e..].iter()).collect();
        let _ = cmdfile::parse(&mutated, "p.cmd");
        try_link(&mutated);
    }
}
