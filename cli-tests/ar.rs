//! `c40emu ar`: TI's archiver (SPRU035 "Archiver Description"): add, replace, delete, list
//! and extract members; a library of two objects made with it links and runs; a macro
//! library made with it serves `.mlib`; bad input is one message naming the file or member,
//! and a failed command leaves the library as it was.

use std::path::Path;
use std::process::Command;

fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-ar-{tag}"))
}

fn c40emu(cwd: &Path, args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).current_dir(cwd).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

fn ok(cwd: &Path, args: &[&str]) -> String {
    let (good, out, err) = c40emu(cwd, args);
    assert!(good, "c40emu {args:?}: {err}");
    out
}

/// Fails with exactly one line on stderr; returns it.
fn fails(cwd: &Path, args: &[&str]) -> String {
    let (good, out, err) = c40emu(cwd, args);
    assert!(!good, "c40emu {args:?} succeeded: {out}");
    assert_eq!(err.lines().count(), 1, "{err}");
    err.trim_end().to_string()
}

#[test]
fn add_table_replace_delete_extract() {
    let d = temp_dir("cmds");
    std::fs::write(d.join("one.asm"), "ONE\t.macro\n\t.word 1\n\t.endm\n").unwrap();
    std::fs::write(d.join("two.asm"), "TWO .macro\n .word 2\n .endm\n").unwrap();
    // Odd length, binary bytes, a name longer than 15 bytes (the `//` table).
    std::fs::write(d.join("a_long_member_name.bin"), [0u8, 0xFF, b'\n', 0x80, 7]).unwrap();
    ok(&d, &["ar", "-a", "m.lib", "one.asm", "two.asm"]);
    ok(&d, &["ar", "a", "m.lib", "a_long_member_name.bin"]);
    assert_eq!(ok(&d, &["ar", "-t", "m.lib"]), "one.asm\ntwo.asm\na_long_member_name.bin\n");
    assert_eq!(ok(&d, &["ar", "-tv", "m.lib", "two.asm"]), format!("{:>10}  two.asm\n", 27));

    // -a of a member already there is refused and changes nothing.
    let before = std::fs::read(d.join("m.lib")).unwrap();
    let e = fails(&d, &["ar", "-a", "m.lib", "two.asm"]);
    assert_eq!(e, "c40emu: ar: m.lib: `two.asm` is already a member (replace it with -r)");
    assert_eq!(std::fs::read(d.join("m.lib")).unwrap(), before);

    // -r replaces in place and adds what is missing; -v tells which.
    std::fs::write(d.join("one.asm"), "ONE\t.macro\n\t.word 11\n\t.endm\n").unwrap();
    std::fs::write(d.join("three.asm"), "x").unwrap();
    assert_eq!(ok(&d, &["ar", "-r", "-v", "m.lib", "one.asm", "three.asm"]), "r - one.asm\na - three.asm\n");
    assert_eq!(ok(&d, &["ar", "-t", "m.lib"]), "one.asm\ntwo.asm\na_long_member_name.bin\nthree.asm\n");

    // -d deletes; a member not there is an error and the library stays.
    assert_eq!(ok(&d, &["ar", "-dv", "m.lib", "three.asm"]), "d - three.asm\n");
    let before = std::fs::read(d.join("m.lib")).unwrap();
    assert_eq!(fails(&d, &["ar", "-d", "m.lib", "two.asm", "nope.asm"]), "c40emu: ar: m.lib: no member `nope.asm`");
    assert_eq!(std::fs::read(d.join("m.lib")).unwrap(), before);
    assert_eq!(ok(&d, &["ar", "-t", "m.lib"]), "one.asm\ntwo.asm\na_long_member_name.bin\n");

    // -x gives the files back byte for byte, all or named, here or in --out DIR.
    let out = d.join("x");
    ok(&d, &["ar", "-x", "m.lib", "--out", out.to_str().unwrap()]);
    for n in ["one.asm", "two.asm", "a_long_member_name.bin"] {
        assert_eq!(std::fs::read(out.join(n)).unwrap(), std::fs::read(d.join(n)).unwrap(), "{n}");
    }
    std::fs::remove_file(d.join("two.asm")).unwrap();
    assert_eq!(ok(&d, &["ar", "-xv", "m.lib", "two.asm"]), "x - two.asm\n");
    assert_eq!(std::fs::read(d.join("two.asm")).unwrap(), b"TWO .macro\n .word 2\n .endm\n");
    assert!(!d.join("m.lib.tmp").exists());
}

#[test]
fn the_library_is_a_unix_ar_archive() {
    // The bytes of the ar(5) format, written out by hand: global header, one member header
    // (name/ mtime uid gid mode size `\n), the data padded to even length.
    let d = temp_dir("bytes");
    std::fs::write(d.join("k.asm"), "abc").unwrap();
    ok(&d, &["ar", "-a", "k.lib", "k.asm"]);
    let mut want = b"!<arch>\n".to_vec();
    want.extend_from_slice(format!("{:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n", "k.asm/", 0, 0, 0, 644, 3).as_bytes());
    want.extend_from_slice(b"abc\n");
    assert_eq!(std::fs::read(d.join("k.lib")).unwrap(), want);
}

#[test]
fn a_library_of_two_objects_links_and_runs() {
    let d = temp_dir("link");
    std::fs::write(
        d.join("main.asm"),
        "\t.global start, _result, _triple, _add7\n\t.text\nstart:\tldp @_result\n\tldi @stk, sp\n\
         \tldi 5, r0\n\tcall _triple\n\tcall _add7\n\tsti r0, @_result\nhalt:\tbr halt\n\
         \t.data\nstk:\t.word stack\n_result: .word 0\n\t.bss stack, 16\n",
    )
    .unwrap();
    std::fs::write(d.join("triple.asm"), "\t.global _triple\n\t.text\n_triple: mpyi 3, r0\n\trets\n").unwrap();
    std::fs::write(d.join("add7.asm"), "\t.global _add7\n\t.text\n_add7:\taddi 7, r0\n\trets\n").unwrap();
    for n in ["main", "triple", "add7"] {
        ok(&d, &["asm", &format!("{n}.asm"), "-o", &format!("{n}.obj")]);
    }
    ok(&d, &["ar", "-a", "mylib.lib", "triple.obj", "add7.obj"]);
    std::fs::write(
        d.join("prog.cmd"),
        "-e start\n-o prog.out\nmain.obj\n-l mylib.lib\n\
         MEMORY\n{\n    ERAM0: origin = 00300000h  length = 10000h\n    ERAM2: origin = 80000000h  length = 8000h\n}\n\
         SECTIONS\n{\n    .text : { } > ERAM2\n    .data : { } > ERAM0\n    .bss  : { } > ERAM0\n}\n",
    )
    .unwrap();
    ok(&d, &["link", "prog.cmd"]);
    // (5 * 3) + 7, by hand.
    let out = ok(&d, &["exec", "prog.out", "--dump", "_result"]);
    assert_eq!(out.lines().next(), Some("_result = 22"), "{out}");
}

#[test]
fn a_macro_library_made_with_ar_serves_mlib() {
    let d = temp_dir("mlib");
    std::fs::write(d.join("PUT.asm"), "PUT\t.macro v\n\t.word v * 2\n\t.endm\n").unwrap();
    ok(&d, &["ar", "-a", "macs.lib", "PUT.asm"]);
    std::fs::remove_file(d.join("PUT.asm")).unwrap();
    std::fs::write(d.join("t.asm"), "\t.mlib \"macs.lib\"\n\t.data\n\tPUT 21\n").unwrap();
    ok(&d, &["asm", "t.asm", "-o", "t.obj"]);
    let c = c40_loader::coff::parse(&std::fs::read(d.join("t.obj")).unwrap()).unwrap();
    let data = c.sections.iter().find(|s| s.name == ".data").unwrap();
    assert_eq!(data.data, [42]);
}

#[test]
fn bad_input_is_one_message_and_the_library_stays() {
    let d = temp_dir("bad");
    std::fs::write(d.join("plain.txt"), "not an archive").unwrap();
    std::fs::write(d.join("a.asm"), "x").unwrap();
    assert_eq!(fails(&d, &["ar", "-t", "plain.txt"]), "c40emu: ar: plain.txt: not an archive (no `!<arch>` header)");
    // Adding to a file that is not an archive does not overwrite it.
    assert_eq!(fails(&d, &["ar", "-a", "plain.txt", "a.asm"]), "c40emu: ar: plain.txt: not an archive (no `!<arch>` header)");
    assert_eq!(std::fs::read(d.join("plain.txt")).unwrap(), b"not an archive");
    assert!(fails(&d, &["ar", "-t", "gone.lib"]).starts_with("c40emu: ar: gone.lib: no such file"));
    // A missing file: nothing written, not even a new library.
    assert!(fails(&d, &["ar", "-a", "new.lib", "a.asm", "missing.obj"]).starts_with("c40emu: ar: missing.obj: no such file"));
    assert!(!d.join("new.lib").exists());
    ok(&d, &["ar", "-a", "k.lib", "a.asm"]);
    assert_eq!(fails(&d, &["ar", "-x", "k.lib", "b.asm"]), "c40emu: ar: k.lib: no member `b.asm`");
    assert_eq!(fails(&d, &["ar", "-q", "k.lib"]), "c40emu: ar: `-q` is not a command (a, r, d, t or x)");
    assert_eq!(fails(&d, &["ar", "-tz", "k.lib"]), "c40emu: ar: unknown option `z` in `-tz` (the options are e, q, s, u and v)");
    assert_eq!(fails(&d, &["ar", "-d", "k.lib"]), "c40emu: ar: `-d` needs the files or members to work on");
    assert_eq!(fails(&d, &["ar", "-t"]), "c40emu: ar: missing the library name");
    // A hostile archive naming a member `../evil` extracts nothing.
    let mut evil = b"!<arch>\n".to_vec();
    let long = b"../evil/\n";
    evil.extend_from_slice(format!("{:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n", "//", 0, 0, 0, 644, long.len()).as_bytes());
    evil.extend_from_slice(long);
    evil.push(b'\n');
    evil.extend_from_slice(format!("{:<16}{:<12}{:<6}{:<6}{:<8}{:<10}`\n", "/0", 0, 0, 0, 644, 2).as_bytes());
    evil.extend_from_slice(b"hi");
    std::fs::write(d.join("evil.lib"), evil).unwrap();
    let sub = d.join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    let e = fails(&sub, &["ar", "-x", "../evil.lib"]);
    assert!(e.starts_with("c40emu: ar: ../evil.lib: member `../evil` cannot be a member name"), "{e}");
    assert!(!d.join("evil").exists());
}

/// Set `f`'s modification time to `secs` after 1970.
fn set_mtime(f: &Path, secs: u64) {
    let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(secs);
    std::fs::OpenOptions::new().write(true).open(f).unwrap().set_modified(t).unwrap();
}

#[test]
fn a_library_name_without_extension_gets_lib_and_a_member_name_obj_unless_e() {
    let d = temp_dir("ext");
    std::fs::write(d.join("a.asm"), "x").unwrap();
    ok(&d, &["ar", "-a", "mylib", "a.asm"]);
    assert!(d.join("mylib.lib").is_file());
    assert!(!d.join("mylib").exists());
    // Every command takes the name the same way; messages name the file used.
    assert_eq!(ok(&d, &["ar", "t", "mylib"]), "a.asm\n");
    assert_eq!(fails(&d, &["ar", "-x", "mylib", "b.asm"]), "c40emu: ar: mylib.lib: no member `b.asm`");
    // A name with an extension is never changed.
    ok(&d, &["ar", "-a", "objs.a", "a.asm"]);
    assert!(d.join("objs.a").is_file());
    assert!(!d.join("objs.a.lib").exists());
    // A member named without an extension is the .obj file; -e takes it as given.
    std::fs::write(d.join("f.obj"), "obj").unwrap();
    std::fs::write(d.join("f"), "bare").unwrap();
    ok(&d, &["ar", "-a", "m.lib", "f"]);
    ok(&d, &["ar", "-ae", "m.lib", "f"]);
    assert_eq!(ok(&d, &["ar", "-tv", "m.lib"]), format!("{:>10}  f.obj\n{:>10}  f\n", 3, 4));
    ok(&d, &["ar", "-x", "m.lib", "f", "--out", "o"]);
    assert_eq!(std::fs::read(d.join("o/f.obj")).unwrap(), b"obj");
    assert!(!d.join("o/f").exists());
    ok(&d, &["ar", "-de", "m.lib", "f"]);
    assert_eq!(ok(&d, &["ar", "-t", "m.lib"]), "f.obj\n");
}

#[test]
fn quiet_silences_the_status_lines_not_the_listings() {
    let d = temp_dir("quiet");
    std::fs::write(d.join("a.asm"), "x").unwrap();
    std::fs::write(d.join("b.asm"), "yy").unwrap();
    assert_eq!(ok(&d, &["ar", "-avq", "q.lib", "a.asm"]), "");
    assert_eq!(ok(&d, &["ar", "-rv", "-q", "q.lib", "b.asm"]), "");
    assert_eq!(ok(&d, &["ar", "-dqv", "q.lib", "a.asm"]), "");
    assert_eq!(ok(&d, &["ar", "-xqv", "q.lib", "--out", "o"]), "");
    assert_eq!(std::fs::read(d.join("o/b.asm")).unwrap(), b"yy");
    // What -t is asked for is not status.
    assert_eq!(ok(&d, &["ar", "-tq", "q.lib"]), "b.asm\n");
    assert_eq!(ok(&d, &["ar", "-tvq", "q.lib"]), format!("{:>10}  b.asm\n", 2));
}

#[test]
fn s_lists_the_global_symbols_the_object_members_define() {
    let d = temp_dir("syms");
    // Globals defined: _a1, _a2 (a.obj), _b (b.obj). `_ext` is only referenced and `local`
    // is not global: neither is in the index.
    std::fs::write(d.join("a.asm"), "\t.global _a1, _a2, _ext\n\t.text\n_a1:\tcall _ext\n_a2:\trets\nlocal:\trets\n").unwrap();
    std::fs::write(d.join("b.asm"), "\t.global _b\n\t.data\n_b:\t.word 1\n").unwrap();
    std::fs::write(d.join("M.asm"), "M\t.macro\n\t.endm\n").unwrap();
    for n in ["a", "b"] {
        ok(&d, &["asm", &format!("{n}.asm"), "-o", &format!("{n}.obj")]);
    }
    assert_eq!(ok(&d, &["ar", "-as", "s.lib", "a.obj", "M.asm", "b.obj"]), "_a1 in a.obj\n_a2 in a.obj\n_b in b.obj\n");
    // With -t the members, then the symbols; after -d the library as it now is.
    assert_eq!(ok(&d, &["ar", "-ts", "s.lib"]), "a.obj\nM.asm\nb.obj\n_a1 in a.obj\n_a2 in a.obj\n_b in b.obj\n");
    assert_eq!(ok(&d, &["ar", "-d", "-s", "s.lib", "a.obj"]), "_b in b.obj\n");
    // -q does not silence it; a library of macros alone has no symbols.
    assert_eq!(ok(&d, &["ar", "-rsqv", "s.lib", "a.obj"]), "_b in b.obj\n_a1 in a.obj\n_a2 in a.obj\n");
    ok(&d, &["ar", "-a", "m.lib", "M.asm"]);
    assert_eq!(ok(&d, &["ar", "-ts", "m.lib"]), "M.asm\n");
}

#[test]
fn u_replaces_a_member_only_with_a_newer_file() {
    let d = temp_dir("update");
    let x = d.join("x.asm");
    std::fs::write(&x, "old").unwrap();
    set_mtime(&x, 1_000_000_000);
    assert_eq!(ok(&d, &["ar", "-ruv", "u.lib", "x.asm"]), "creating u.lib\na - x.asm\n");
    // The member's header records the file's time: name[16] then mtime[12], by hand.
    let lib = std::fs::read(d.join("u.lib")).unwrap();
    assert_eq!(&lib[8..36], b"x.asm/          1000000000  ");

    // An older file, or one of the same time, leaves the member (and the library) as it was.
    std::fs::write(&x, "new").unwrap();
    for t in [999_999_900, 1_000_000_000] {
        set_mtime(&x, t);
        assert_eq!(ok(&d, &["ar", "-r", "-uv", "u.lib", "x.asm"]), "u - x.asm kept (the member is not older than the file)\n");
        assert_eq!(std::fs::read(d.join("u.lib")).unwrap(), lib, "mtime {t}");
    }
    // A newer file replaces it and its time is recorded; a file not there yet is added.
    set_mtime(&x, 1_000_000_100);
    std::fs::write(d.join("y.asm"), "y").unwrap();
    assert_eq!(ok(&d, &["ar", "-ruv", "u.lib", "x.asm", "y.asm"]), "r - x.asm\na - y.asm\n");
    let lib = std::fs::read(d.join("u.lib")).unwrap();
    assert_eq!(&lib[8..36], b"x.asm/          1000000100  ");
    ok(&d, &["ar", "-x", "u.lib", "x.asm", "--out", "o"]);
    assert_eq!(std::fs::read(d.join("o/x.asm")).unwrap(), b"new");

    // -r without -u writes date 0, which any file is newer than.
    ok(&d, &["ar", "-r", "u.lib", "x.asm"]);
    assert_eq!(&std::fs::read(d.join("u.lib")).unwrap()[8..36], b"x.asm/          0           ");
    set_mtime(&x, 5);
    assert_eq!(ok(&d, &["ar", "-ruv", "u.lib", "x.asm"]), "r - x.asm\n");
}

#[test]
fn u_without_r_and_unknown_options_are_refused_and_nothing_is_written() {
    let d = temp_dir("badopt");
    std::fs::write(d.join("a.asm"), "x").unwrap();
    assert_eq!(
        fails(&d, &["ar", "-au", "n.lib", "a.asm"]),
        "c40emu: ar: option `u` (replace only older members) needs the command r, not `-au`"
    );
    assert!(!d.join("n.lib").exists());
    ok(&d, &["ar", "-a", "k.lib", "a.asm"]);
    let before = std::fs::read(d.join("k.lib")).unwrap();
    assert_eq!(
        fails(&d, &["ar", "-d", "-u", "k.lib", "a.asm"]),
        "c40emu: ar: option `u` (replace only older members) needs the command r, not `-d`"
    );
    assert_eq!(
        fails(&d, &["ar", "tu", "k.lib"]),
        "c40emu: ar: option `u` (replace only older members) needs the command r, not `tu`"
    );
    assert_eq!(fails(&d, &["ar", "-rk", "k.lib", "a.asm"]), "c40emu: ar: unknown option `k` in `-rk` (the options are e, q, s, u and v)");
    assert_eq!(fails(&d, &["ar", "-r", "-sw", "k.lib", "a.asm"]), "c40emu: ar: unknown option `w` in `-sw` (the options are e, q, s, u and v)");
    assert_eq!(std::fs::read(d.join("k.lib")).unwrap(), before);
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2, "no other file written");
}
