//! Linker features beyond the seed's command files: -cr, commons, load/run addresses, input
//! section lists, unlisted sections, align/block/fill, -heap, DSECT, -u, libraries made by
//! GNU ar, nested command files, TI internal relocations.

use crate::link_common;
use c40_isr_kernel::link::{self, cmdfile, driver, AutoInit, Input, LinkOptions};
use c40_loader::coff::{styp, RelocType, StorageClass, Symbol, N_UNDEF};
use link_common::*;
use std::path::PathBuf;

fn opts(text: &str) -> LinkOptions {
    cmdfile::parse(text, "t.cmd").unwrap().summary().options
}

fn ok(inputs: &[Input], o: &LinkOptions) -> link::LinkOutput {
    link::link(inputs, o).unwrap_or_else(|e| {
        panic!(
            "{}",
            e.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        )
    })
}

const MEM: &str = "MEMORY { IRAM0: o = 002FF800h l = 0400h  IRAM1: o = 002FFC00h l = 0400h
                          ERAM0: o = 00300000h l = 10000h  ERAM2: o = 80000000h l = 8000h }";

fn simple(file: &str, text: Vec<u32>, def: &str) -> Obj {
    let mut o = Obj::new(file);
    let t = o.section(".text", Some(text), 0);
    o.global(def, t, 0);
    o
}

#[test]
fn ram_autoinit_marks_cinit_copy() {
    let mut o = simple("a.asm", vec![0; 2], "_c_int00");
    o.section(".cinit", Some(vec![1, 0, 5]), 0);
    let mut op = opts(&format!(
        "{MEM} SECTIONS {{ .text: > ERAM2 .cinit: > IRAM1 .bss: > ERAM0 .stack: > IRAM0 }}"
    ));
    op.autoinit = AutoInit::Ram;
    op.stack = Some(0x80);
    let r = ok(&[Input::object("a.obj", o.c.clone())], &op);
    let ci = r.section(".cinit").unwrap();
    assert_eq!((ci.size, ci.flags & styp::COPY), (4, styp::COPY));
    assert_eq!(r.global("cinit"), Some(0xFFFF_FFFF), "-cr: cinit = -1");
    assert_eq!(
        r.memory.iter().find(|m| m.name == "IRAM1").unwrap().used,
        0,
        "a COPY section occupies no memory"
    );
    assert_eq!(r.section(".stack").unwrap().size, 0x80);
    assert_eq!(r.global("__STACK_SIZE"), Some(0x80));
    assert_eq!(
        r.entry, 0x8000_0000,
        "no -e: _c_int00 when autoinitializing"
    );
    // -c without any .cinit input: cinit = -1 too.
    let mut op2 = op.clone();
    op2.autoinit = AutoInit::Rom;
    let r = ok(
        &[Input::object(
            "b.obj",
            simple("b.asm", vec![0], "_c_int00").c,
        )],
        &op2,
    );
    assert_eq!(r.global("cinit"), Some(0xFFFF_FFFF));
    // -c with .cinit: loaded, cinit = its start.
    let r = ok(&[Input::object("a.obj", o.c)], &op2);
    assert_eq!(r.global("cinit"), Some(0x2F_FC00));
    assert_eq!(
        r.coff
            .sections
            .iter()
            .find(|s| s.name == ".cinit")
            .unwrap()
            .data,
        vec![1, 0, 5, 0]
    );
}

#[test]
fn commons_go_to_the_end_of_bss() {
    let mut a = simple("a.asm", vec![0x0820_0000], "_start");
    a.section(".bss", None, 3);
    a.c.symbols
        .push(Symbol::new("_buf", 4, N_UNDEF, StorageClass::C_EXT));
    let ix = a.index_of("_buf").unwrap();
    a.reloc(1, 0, ix, RelocType::PARTLS16);
    let mut b = simple("b.asm", vec![0], "_b");
    b.c.symbols
        .push(Symbol::new("_buf", 8, N_UNDEF, StorageClass::C_EXT));
    let r = ok(
        &[Input::object("a.obj", a.c), Input::object("b.obj", b.c)],
        &opts(&format!(
            "{MEM} SECTIONS {{ .text: > ERAM2 .bss: > ERAM0 }}"
        )),
    );
    assert_eq!(
        r.section(".bss").unwrap().size,
        3 + 8,
        "largest common size"
    );
    assert_eq!(r.global("_buf"), Some(0x30_0003));
    assert_eq!(r.coff.sections[0].data[0], 0x0820_0003);
    assert!(r.map.contains("*COMMON* (_buf)"));
}

#[test]
fn separate_load_and_run_addresses() {
    let mut a = simple("a.asm", vec![0x0820_0000], "_start");
    let fast = a.section(".fast", Some(vec![7, 8]), 0);
    a.global("_f", fast, 1);
    let ix = a.index_of("_f").unwrap();
    a.reloc(1, 0, ix, RelocType::PARTLS16);
    a.c.sections[0].data[0] = 0x0820_0001; // field holds _f's value in the object
    let r = ok(
        &[Input::object("a.obj", a.c)],
        &opts(&format!(
            "{MEM} SECTIONS {{ .text: > ERAM2 .fast: load = ERAM2, run = IRAM0 }}"
        )),
    );
    let f = r.section(".fast").unwrap();
    assert_eq!((f.load, f.run), (0x8000_0001, 0x2F_F800));
    let s = r.coff.sections.iter().find(|s| s.name == ".fast").unwrap();
    assert_eq!((s.paddr, s.vaddr), (0x8000_0001, 0x2F_F800));
    assert_eq!(
        r.global("_f"),
        Some(0x2F_F801),
        "symbols at the run address"
    );
    assert_eq!(r.coff.sections[0].data[0], 0x0820_F801);
    assert!(r.map.contains("RUN ADDR = 002ff800"));
}

#[test]
fn input_lists_unlisted_sections_and_placement_rules() {
    let a = simple("a.asm", vec![1, 1], "_a");
    let b = simple("b.asm", vec![2, 2, 2], "_b");
    let mut c = simple("c.asm", vec![3], "_c");
    c.section(".big", Some(vec![9; 0x500]), 0);
    c.section(".small", Some(vec![9; 0x10]), 0);
    let inputs = [
        Input::object("a.obj", a.c),
        Input::object("dir/b.obj", b.c),
        Input::object("c.obj", c.c),
    ];
    let r = ok(&inputs, &opts(&format!("{MEM} SECTIONS {{ .text: {{ b.obj(.text) a.obj }} > ERAM2  rest: {{ *(.text) }} > ERAM2 }}")));
    let t = r.section(".text").unwrap();
    let files: Vec<(&str, u32)> = t.pieces.iter().map(|p| (p.file.as_str(), p.addr)).collect();
    assert_eq!(files, [("dir/b.obj", 0x8000_0000), ("a.obj", 0x8000_0003)]);
    assert_eq!(r.section("rest").unwrap().run, 0x8000_0005);
    // Unlisted .big (0x500 words) skips IRAM0/IRAM1 (0x400 each): first range that fits is ERAM0.
    assert_eq!(
        (
            r.section(".big").unwrap().run,
            r.section(".big").unwrap().memory.as_deref()
        ),
        (0x30_0000, Some("ERAM0"))
    );
    assert_eq!(
        r.section(".small").unwrap().run,
        0x2F_F800,
        "lowest free space (ranges by address)"
    );
}

#[test]
fn align_block_fill_heap_dsect() {
    let mut a = simple("a.asm", vec![1], "_a");
    let d = a.section(".d1", Some(vec![5]), 0);
    let _ = d;
    a.c.sections[d as usize - 1].flags |= 2 << 8; // input alignment 4 (STYP alignment field)
    let mut b = Obj::new("b.asm");
    b.section(".d1", Some(vec![6]), 0);
    b.section(".dummy", Some(vec![1, 2, 3]), 0);
    b.section(".blk", Some(vec![0; 0x20]), 0);
    let mut op = opts(&format!(
        "{MEM} SECTIONS {{ .text: > ERAM2 .d1: fill = 0xABCD > ERAM0 .v align(512): {{ a.obj(.text) }} > IRAM1 \
         .dummy: type = DSECT, > ERAM0  .pad: {{ }} > ERAM0  .blk: block = 0x40, > IRAM0 .sysmem: > IRAM0 }}"
    ));
    op.heap = Some(0x30);
    op.sections.retain(|s| s.name != ".v");
    let r = ok(
        &[Input::object("a.obj", a.c), Input::object("b.obj", b.c)],
        &op,
    );
    let d1 = r.coff.sections.iter().find(|s| s.name == ".d1").unwrap();
    // a's piece aligned to 4 words at 0x300000, then b's piece at 0x300001 (alignment 1).
    assert_eq!(d1.data, vec![5, 6]);
    assert_eq!(d1.vaddr, 0x30_0000);
    let dummy = r.section(".dummy").unwrap();
    assert_eq!(dummy.flags & styp::DSECT, styp::DSECT);
    assert_eq!(r.section(".sysmem").unwrap().size, 0x30);
    assert_eq!(r.global("__SYSMEM_SIZE"), Some(0x30));
    let blk = r.section(".blk").unwrap();
    assert_eq!(blk.run, 0x2F_F800);
    let sm = r.section(".sysmem").unwrap();
    assert_eq!(sm.run, 0x2F_F820);

    // align=512 on an output section, and fill of the hole between pieces.
    let mut x = simple("x.asm", vec![1], "_x");
    let d = x.section(".v", Some(vec![7]), 0);
    x.c.sections[d as usize - 1].flags |= 2 << 8; // align 4
    let mut y = Obj::new("y.asm");
    let yv = y.section(".v", Some(vec![8, 8]), 0);
    y.c.sections[yv as usize - 1].flags |= 2 << 8;
    let r = ok(
        &[Input::object("x.obj", x.c), Input::object("y.obj", y.c)],
        &opts(&format!(
            "{MEM} SECTIONS {{ .text: > IRAM1 .v align = 512: {{}} = 0xFFFF > IRAM1 }}"
        )),
    );
    let v = r.coff.sections.iter().find(|s| s.name == ".v").unwrap();
    assert_eq!(v.vaddr, 0x2F_FE00);
    assert_eq!(v.data, vec![7, 0xFFFF, 0xFFFF, 0xFFFF, 8, 8]);
}

#[test]
fn internal_relocation_and_minus_u() {
    // r_symndx = -1: relocate by the amount the containing section moved.
    let mut a = simple("a.asm", vec![0x0000_0001, 0], "_start");
    a.reloc(1, 0, -1, RelocType::RELLONG);
    let mut op = opts(&format!("{MEM} SECTIONS {{ .text: > ERAM2 }}"));
    let lib = link::Archive::from_objects(&[(
        "extra.obj".into(),
        simple("extra.asm", vec![0], "_extra").c,
    )])
    .unwrap();
    op.undefine = vec!["_extra".into()];
    let r = ok(
        &[Input::object("a.obj", a.c), Input::library("x.lib", lib)],
        &op,
    );
    assert_eq!(r.coff.sections[0].data[0], 0x8000_0001);
    assert_eq!(r.files, ["a.obj", "x.lib(extra.obj)"]);
}

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
fn temp_dir(tag: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-linkfeat-{tag}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

#[test]
fn gnu_ar_reads_our_libraries_and_we_read_its() {
    let Ok(v) = std::process::Command::new("ar").arg("--version").output() else {
        eprintln!("no `ar` on this machine; skipped");
        return;
    };
    if !v.status.success() {
        return;
    }
    let (_d_tmp, d) = temp_dir("ar");
    let lib = link::Archive::from_objects(&[
        ("one.obj".into(), simple("one.asm", vec![0], "_one").c),
        (
            "a_member_with_a_long_name.obj".into(),
            simple("two.asm", vec![0], "_two").c,
        ),
    ])
    .unwrap();
    std::fs::write(d.join("ours.lib"), lib.to_bytes()).unwrap();
    let t = std::process::Command::new("ar")
        .arg("t")
        .arg(d.join("ours.lib"))
        .output()
        .unwrap();
    assert!(t.status.success());
    assert_eq!(
        String::from_utf8_lossy(&t.stdout),
        "one.obj\na_member_with_a_long_name.obj\n"
    );
    // An archive GNU ar made (it writes no index for TI COFF): we build the index ourselves.
    std::fs::write(d.join("x.obj"), simple("x.asm", vec![0x11], "_x").bytes()).unwrap();
    let st = std::process::Command::new("ar")
        .current_dir(&d)
        .args(["rc", "gnu.lib", "x.obj"])
        .status()
        .unwrap();
    assert!(st.success());
    std::fs::write(d.join("main.obj"), {
        let mut m = simple("m.asm", vec![0], "_start");
        m.extern_ref("_x");
        m.bytes()
    })
    .unwrap();
    let cfg = driver::Config {
        cwd: d.clone(),
        lib_dirs: vec![],
    };
    let r = driver::run(
        &[
            "main.obj".into(),
            "-l".into(),
            "gnu.lib".into(),
            "-o".into(),
            "m.out".into(),
        ],
        &cfg,
    )
    .unwrap();
    assert_eq!(r.output.files, ["main.obj", "gnu.lib(x.obj)"]);
}

#[test]
fn nested_command_files() {
    let (_d_tmp, d) = temp_dir("nest");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    std::fs::write(
        d.join("sub/a.obj"),
        simple("a.asm", vec![0], "_start").bytes(),
    )
    .unwrap();
    std::fs::write(d.join("sub/mem.cmd"), format!("a.obj\n{MEM}\n")).unwrap();
    std::fs::write(
        d.join("top.cmd"),
        "sub/mem.cmd -o top.out\nSECTIONS { .text : > ERAM2 }",
    )
    .unwrap();
    let cfg = driver::Config {
        cwd: d.clone(),
        lib_dirs: vec![],
    };
    let r = driver::run(&["top.cmd".into()], &cfg).unwrap();
    assert_eq!(r.output.section(".text").unwrap().run, 0x8000_0000);
    assert!(d.join("top.out").is_file());
    std::fs::write(d.join("loop.cmd"), "loop.cmd").unwrap();
    let e = driver::run(&["loop.cmd".into()], &cfg).unwrap_err();
    assert_eq!(
        e.iter().map(|x| x.to_string()).collect::<Vec<_>>(),
        ["loop.cmd:1:1: error: command file `/".to_string()
            + &d.join("loop.cmd").display().to_string()[1..]
            + "` includes itself"]
    );
}
