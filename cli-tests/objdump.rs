//! `c40emu objdump` run as a program: output on the golden files, and its errors (missing
//! file, a file that is not COFF, a COFF file for another target, no option).

use std::path::PathBuf;
use std::process::{Command, Output};

fn golden(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/golden/coff")
        .join(name)
}

fn objdump(args: &[&str], file: &std::path::Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .arg("objdump")
        .args(args)
        .arg(file)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}
fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

fn tmp(name: &str, bytes: &[u8]) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn headers_and_symbols_of_prog1_out() {
    let o = objdump(&["-h", "-t"], &golden("prog1.out"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("file format coff2-tic4x"));
    assert!(s.contains("  entry      0x80000000"));
    assert!(
        s.contains(
            "  1 .text         00000017  80000000  80000000  00000102       0     0 00000020 TEXT"
        ),
        "{s}"
    );
    assert!(
        s.contains(
            "  3 .bss          00000002  00300007  00300007  00000000       0     0 00000080 BSS"
        ),
        "{s}"
    );
    assert!(
        s.contains("[ 20](sec  2)(ty    0)(scl   2 C_EXT    ) (nx 0) 0x80000000 _start"),
        "{s}"
    );
    assert!(!s.contains("RELOCATION RECORDS"));
}

#[test]
fn relocations_of_prog1_obj() {
    let o = objdump(&["-r"], &golden("prog1.obj"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("RELOCATION RECORDS FOR [.vectors]:\nVADDR    TYPE      VALUE\n00000000 RELLONG   .text\n"), "{s}");
    assert!(s.contains("00000000 PARTMS8   .data\n"), "{s}");
    assert!(!s.contains("SYMBOL TABLE"));
}

#[test]
fn missing_file() {
    let o = objdump(&["-h"], std::path::Path::new("/nonexistent/prog.out"));
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.starts_with("c40emu: objdump: /nonexistent/prog.out: "),
        "{e}"
    );
    assert!(e.contains("no such file"), "{e}");
}

#[test]
fn not_a_coff_file() {
    let p = tmp("not-coff.bin", b"#!/bin/sh\necho hello\n");
    let o = objdump(&["-h"], &p);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("not-coff.bin: not a TI COFF file: magic 0x2123 at byte 0"),
        "{e}"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn coff_for_another_target() {
    let mut b = std::fs::read(golden("prog1.obj")).unwrap();
    b[20..22].copy_from_slice(&0x0098u16.to_le_bytes()); // C54x target ID
    let p = tmp("c54x.obj", &b);
    let o = objdump(&["-t"], &p);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("c54x.obj: TI COFF file for another target: target ID 0x0098 at byte 20"),
        "{e}"
    );
}

#[test]
fn truncated_coff_file() {
    let b = std::fs::read(golden("prog1.out")).unwrap();
    let p = tmp("truncated.out", &b[..300]);
    let o = objdump(&["-h"], &p);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains(
            "truncated.out: f_nsyms (symbol table) at byte offset 12 (0xc): 22 entries of 18 bytes"
        ),
        "{e}"
    );
    assert!(e.contains("but the file has 300 bytes"), "{e}");
}

#[test]
fn no_option() {
    let o = objdump(&[], &golden("prog1.out"));
    assert!(!o.status.success());
    assert!(stderr(&o).contains("at least one of -h, -t, -r, -d"));
}

#[test]
fn disassembly_of_prog1_out() {
    let o = objdump(&["-d"], &golden("prog1.out"));
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    // Only the STYP_TEXT section, with its labels (binutils: "80000000 <_start>:").
    assert!(
        s.contains("Disassembly of section .text:\n\n80000000 <_start>:\n80000000:  50700030  "),
        "{s}"
    );
    assert!(s.contains("\n80000009 <lend>:\n"), "{s}");
    assert!(!s.contains("section .data"), "{s}");
    assert_eq!(
        s.lines()
            .filter(|l| l.starts_with("800000") && l.contains(":  "))
            .count(),
        23
    );
}
