//! `.mlib` macro libraries (SPRU035 "Macro Libraries" and the `.mlib` page): a library of
//! `NAME.asm` members, written here with the archive writer, gives the same words as the same
//! macros defined in the source, and some words are checked against the binutils golden rows;
//! errors name the library member, the call, or the `.mlib` line.

use super::macros::{data, golden};
use c40_isr_kernel::asm::{assemble, AsmOptions, Object, Severity};
use c40_isr_kernel::asm::MAX_LIB_BYTES;
use c40_isr_kernel::link::archive::{Archive, Member};
use std::path::{Path, PathBuf};

const SAVE: &str = "SAVE\t.macro reg\n\tpush reg\n\t.endm\n";
const ADD3: &str = "; three-operand add\nADD3\t.macro a, b, d\n\taddi3 a, b, d\n\t.endm\n";

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
fn dir(tag: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-asm-mlib-{tag}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

fn library(path: &Path, members: &[(&str, &[u8])]) {
    let members = members.iter().map(|(n, t)| Member { name: n.to_string(), data: t.to_vec() }).collect();
    std::fs::write(path, Archive::from_members(members).to_bytes()).unwrap();
}

/// Assemble `src` as the file `t.asm` of `d`.
fn assemble_in(d: &Path, src: &str, opts: &AsmOptions) -> Result<Object, Vec<String>> {
    let f = d.join("t.asm");
    std::fs::write(&f, src).unwrap();
    assemble(src, &f.display().to_string(), opts)
        .map_err(|e| e.iter().filter(|d| d.severity == Severity::Error).map(|d| d.to_string()).collect())
}

#[test]
fn library_macros_assemble_as_inline_ones() {
    let (_d_tmp, d) = dir("same");
    library(&d.join("macs.lib"), &[("SAVE.asm", SAVE.as_bytes()), ("ADD3.asm", ADD3.as_bytes())]);
    let calls = "\t.text\n\tSAVE AR0\n\tADD3 AR2, AR1, AR0\n\tADD3 -5, AR0, AR0\n\tSAVE AR0\n";
    let opts = AsmOptions::default();
    let lib = assemble_in(&d, &format!("\t.mlib \"macs.lib\"\n{calls}"), &opts).unwrap();
    let inline = assemble_in(&d, &format!("{SAVE}{ADD3}{calls}"), &opts).unwrap();
    assert_eq!(data(&lib.coff, ".text"), data(&inline.coff, ".text"));
    let want: Vec<u32> = ["push AR0", "addi3 AR2, AR1, AR0", "addi3 -5, AR0", "push AR0"].iter().flat_map(|s| golden(s)).collect();
    assert_eq!(data(&lib.coff, ".text"), want);
    // Hand encoding of `push AR0` (SPRU063 PUSH: 0x0F20_0000 | src register 8 << 16).
    assert_eq!(data(&lib.coff, ".text")[0], 0x0F28_0000);

    // The library is found through -I too, and a name without quotes.
    let sub = d.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::rename(d.join("macs.lib"), sub.join("macs.lib")).unwrap();
    let opts = AsmOptions { include_dirs: vec![sub], ..AsmOptions::default() };
    let o = assemble_in(&d, &format!("\t.mlib macs.lib\n{calls}"), &opts).unwrap();
    assert_eq!(data(&o.coff, ".text"), want);
}

#[test]
fn entries_replace_earlier_macros_and_later_definitions_replace_entries() {
    let (_d_tmp, d) = dir("redef");
    library(&d.join("m.lib"), &[("W.asm", b"W\t.macro\n\t.word 2\n\t.endm\n")]);
    let opts = AsmOptions::default();
    // TI: `.mlib` redefines macros of the members' names; a later `.macro` redefines again.
    let src = "W\t.macro\n\t.word 1\n\t.endm\n\t.data\n\tW\n\t.mlib \"m.lib\"\n\tW\n\tW\nW\t.macro\n\t.word 3\n\t.endm\n\tW\n";
    let o = assemble_in(&d, src, &opts).unwrap();
    assert_eq!(data(&o.coff, ".data"), [1, 2, 2, 3]);
    // A member's text is not listed (TI): the listing shows the call's expansion only.
    let o = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.data\n\tW\n", &AsmOptions { listing: true, ..opts }).unwrap();
    let l = o.listing.unwrap();
    assert!(!l.contains(".endm"), "{l}");
}

#[test]
fn errors_name_the_member_the_call_and_the_mlib_line() {
    let (_d_tmp, d) = dir("errs");
    let bad_body = b"BAD\t.macro\n\tfrobnicate r0\n\t.endm\n";
    let stray = b"STRAY\t.macro\n\tnop\n\t.endm\n\tnop\n";
    let none = b"; nothing here\n";
    let open = b"OPEN\t.macro\n\tnop\n";
    library(&d.join("m.lib"), &[("BAD.asm", bad_body), ("STRAY.asm", stray), ("NONE.asm", none), ("OPEN.asm", open)]);
    let lib = d.join("m.lib").display().to_string();
    let t = d.join("t.asm").display().to_string();
    let opts = AsmOptions::default();

    // A call of a macro no member gives: the call's file:line:col, the libraries named.
    let e = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.text\n\tMISSING r0\n", &opts).unwrap_err();
    assert_eq!(e, [format!("{t}:3:2: error: unknown instruction `MISSING` (a label must start in column 1; no member `MISSING.asm` in the macro libraries {lib})")]);

    // An error in a library macro's body: at the call, naming LIB(member):line:col.
    let e = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.text\n\tBAD\n", &opts).unwrap_err();
    assert_eq!(
        e,
        [format!("{t}:3:2: error: in expansion of `BAD` (defined at {lib}(BAD.asm):1:1) at {lib}(BAD.asm):2:2: unknown instruction `frobnicate` (a label must start in column 1; no member `frobnicate.asm` in the macro libraries {lib})")]
    );

    // A statement outside the definition: at the member's line.
    let e = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.text\n\tSTRAY\n", &opts).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].starts_with(&format!("{lib}(STRAY.asm):4:2: error: a macro library member holds only")), "{e:?}");

    // A member without its macro: at the call; later calls say so too.
    let e = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.text\n\tNONE\n\tNONE\n", &opts).unwrap_err();
    assert_eq!(
        e,
        [
            format!("{t}:3:2: error: macro library member `{lib}(NONE.asm)` does not define macro `NONE` (`NONE .macro` … `.endm`)"),
            format!("{t}:4:2: error: unknown instruction `NONE` (a label must start in column 1; its macro library member `NONE.asm` did not define it)"),
        ]
    );
    let e = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.text\n\tOPEN\n", &opts).unwrap_err();
    assert!(e.contains(&format!("{lib}(OPEN.asm):1:1: error: `.macro` without `.endm`")), "{e:?}");

    // A file that is not an archive, and one that is not there: at the `.mlib` line.
    std::fs::write(d.join("plain.asm"), "W\t.macro\n\t.endm\n").unwrap();
    let e = assemble_in(&d, "\t.text\n\t.mlib \"plain.asm\"\n", &opts).unwrap_err();
    let plain = d.join("plain.asm").display().to_string();
    assert_eq!(e, [format!("{t}:2:8: error: .mlib: `{plain}`: not an archive (no `!<arch>` header)")]);
    let e = assemble_in(&d, "\t.mlib \"gone.lib\"\n", &opts).unwrap_err();
    assert!(e[0].starts_with(&format!("{t}:1:8: error: .mlib: cannot find `gone.lib`")), "{e:?}");
    let e = assemble_in(&d, "\t.mlib\n", &opts).unwrap_err();
    assert!(e[0].starts_with(&format!("{t}:1:")) && e[0].contains(".mlib:"), "{e:?}");
}

#[test]
fn each_member_is_loaded_once_and_other_members_are_no_macros() {
    let (_d_tmp, d) = dir("once");
    // An object member (COFF bytes) and a member not named NAME.asm are no library entries.
    library(&d.join("m.lib"), &[("ONE.asm", b"ONE\t.macro\n\t.word 1\n\t.endm\n"), ("x.obj", &[0xC2, 0x00, 0xFF]), ("notes.txt", b"x")]);
    let opts = AsmOptions::default();
    let o = assemble_in(&d, "\t.mlib \"m.lib\"\n\t.data\n\tONE\n\tONE\n\tONE\n", &opts).unwrap();
    assert_eq!(data(&o.coff, ".data"), [1, 1, 1]);
    // Only one copy of the member among the files diagnostics name: its errors are once.
    library(&d.join("b.lib"), &[("B.asm", b"B\t.macro\n\t.word 1\n\t.endm\n\tnop\n")]);
    let e = assemble_in(&d, "\t.mlib \"b.lib\"\n\t.data\n\tB\n\tB\n", &opts).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    // A library with no NAME.asm member only warns.
    library(&d.join("objs.lib"), &[("x.obj", b"\x00")]);
    let o = assemble_in(&d, "\t.mlib \"objs.lib\"\n", &opts).unwrap();
    assert!(o.warnings[0].message.contains("has no members named `NAME.asm`"), "{:?}", o.warnings);
}

#[test]
fn a_library_over_the_bound_is_refused_unread() {
    let (_d_tmp, d) = dir("big");
    // Sparse: the size is checked before anything is read.
    let f = std::fs::File::create(d.join("big.lib")).unwrap();
    f.set_len(MAX_LIB_BYTES + 1).unwrap();
    let e = assemble_in(&d, "\t.mlib \"big.lib\"\n", &AsmOptions::default()).unwrap_err();
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(e[0].contains(&format!("{} bytes: larger than 16 MiB", MAX_LIB_BYTES + 1)), "{e:?}");
}

#[test]
fn a_library_macro_may_call_another_one() {
    let (_d_tmp, d) = dir("nested");
    let outer = b"OUTER\t.macro v\n\t.word v\n\tINNER v+1\n\t.endm\n";
    let inner = b"INNER\t.macro w\n\t.word w*10\n\t.endm\n";
    library(&d.join("n.lib"), &[("OUTER.asm", outer), ("INNER.asm", inner)]);
    let o = assemble_in(&d, "\t.mlib \"n.lib\"\n\t.data\n\tOUTER 3\n\tINNER 5\n", &AsmOptions::default()).unwrap();
    // `w*10` with w = `3+1` is 3+1*10 = 13: the argument is text (TI's substitution).
    assert_eq!(data(&o.coff, ".data"), [3, 13, 50]);
}
