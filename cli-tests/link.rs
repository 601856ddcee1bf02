//! `c40emu link`: object files, libraries, options and command files in any mix, as lnk30
//! takes them.

use c40_loader::coff::{
    self, styp, Coff, Reloc, RelocType, Section, StorageClass, Symbol, N_UNDEF,
};
use std::path::Path;
use std::process::Command;

fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-link-{tag}"))
}

fn c40emu(cwd: &Path, args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .current_dir(cwd)
        .arg("link")
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

/// `start:` calls `_lib` (PCR24), then a word of data.
fn object(def: &str, ext: Option<&str>) -> Vec<u8> {
    let mut c = Coff::new_object();
    c.symbols.push(Symbol::file_symbol("t.asm"));
    let mut s = Section::with_data(".text", styp::TEXT, vec![0x62FF_FFFF, 0x7880_0000]);
    if ext.is_some() {
        // symbol index: .file (2 entries) + .text (2) + def (1) = 5
        s.relocs.push(Reloc {
            vaddr: 0,
            symndx: 5,
            reserved: 0,
            kind: RelocType::PCR24,
        });
    }
    c.symbols.push(Symbol::section_symbol(&s, 1));
    c.sections.push(s);
    c.symbols.push(Symbol::new(def, 0, 1, StorageClass::C_EXT));
    if let Some(e) = ext {
        c.symbols
            .push(Symbol::new(e, 0, N_UNDEF, StorageClass::C_EXT));
    }
    coff::to_bytes(&c).unwrap()
}

const MEM: &str =
    "MEMORY { ERAM2: origin = 80000000h length = 8000h }\nSECTIONS { .text : { } > ERAM2 }\n";

#[test]
fn objects_cmd_and_options_in_any_mix() {
    let d = temp_dir("mix");
    std::fs::write(d.join("a.obj"), object("start", Some("_lib"))).unwrap();
    std::fs::write(d.join("b.obj"), object("_lib", None)).unwrap();
    std::fs::write(d.join("mem.cmd"), MEM).unwrap();
    let (ok, _, err) = c40emu(
        &d,
        &[
            "a.obj", "b.obj", "mem.cmd", "-o", "X.out", "-m", "X.map", "-e", "start",
        ],
    );
    assert!(ok, "{err}");
    let c = coff::parse(&std::fs::read(d.join("X.out")).unwrap()).unwrap();
    assert_eq!(c.entry(), Some(0x8000_0000));
    assert_eq!(
        c.sections[0].data,
        vec![0x6200_0001, 0x7880_0000, 0x62FF_FFFF, 0x7880_0000]
    );
    let map = std::fs::read_to_string(d.join("X.map")).unwrap();
    assert!(
        map.contains("ENTRY POINT SYMBOL: \"start\"  address: 80000000"),
        "{map}"
    );
    assert!(map.contains("80000002  _lib"), "{map}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn everything_named_in_the_cmd_file() {
    // Inputs and outputs named inside the .cmd, relative to the .cmd's directory; the library
    // by -l through --libdir; run from another directory.
    let d = temp_dir("cmd");
    let cwd = temp_dir("cmd-cwd");
    let lib = temp_dir("cmd-lib");
    std::fs::write(d.join("MAIN.OBJ"), object("c_int00", Some("_lib"))).unwrap();
    let archive =
        c40_isr_kernel::link::Archive::from_members(vec![c40_isr_kernel::link::archive::Member {
            name: "lib.obj".into(),
            data: object("_lib", None),
        }]);
    std::fs::write(lib.join("rts40.lib"), archive.to_bytes()).unwrap();
    std::fs::write(
        d.join("K.CMD"),
        format!("-c -o K.OUT -m K.MAP main.obj -i c:\\dsptools -l rts40.lib -e c_int00\n{MEM}"),
    )
    .unwrap();
    let cmd = d.join("K.CMD").display().to_string();
    let libdir = lib.display().to_string();
    let (ok, _, err) = c40emu(&cwd, &[&cmd, "--libdir", &libdir]);
    assert!(ok, "{err}");
    assert!(d.join("K.OUT").is_file() && d.join("K.MAP").is_file());
    let c = coff::parse(&std::fs::read(d.join("K.OUT")).unwrap()).unwrap();
    assert_eq!(c.entry(), Some(0x8000_0000));
    // Without the library directory: a clear error naming the .cmd position, exit code 1.
    let (ok, _, err) = c40emu(&cwd, &[&cmd]);
    assert!(!ok);
    assert!(
        err.contains("K.CMD:1:46: error: cannot find library `rts40.lib`"),
        "{err}"
    );
    assert!(
        err.contains("c40emu: link: 1 error, no output written"),
        "{err}"
    );
    for x in [d, cwd, lib] {
        let _ = std::fs::remove_dir_all(x);
    }
}

#[test]
fn errors_go_to_stderr_with_positions() {
    let d = temp_dir("err");
    std::fs::write(d.join("t.cmd"), "a.obj\nMEMORY { R: origin = 0 }\n").unwrap();
    let (ok, out, err) = c40emu(&d, &["t.cmd"]);
    assert!(!ok);
    assert!(out.is_empty());
    assert!(
        err.starts_with("t.cmd:2:10: error: memory range `R` has no length\n"),
        "{err}"
    );
    let (ok, _, err) = c40emu(&d, &[]);
    assert!(!ok && err.contains("no input files"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// A link with no object files names where its inputs were named: the first command file
/// read, or the command line; a library alone links nothing, unless `-u` pulls a member.
#[test]
fn no_object_files_names_the_command_file() {
    let d = temp_dir("noobj");
    let sub = d.join("sub");
    std::fs::create_dir(&sub).unwrap();
    let archive =
        c40_isr_kernel::link::Archive::from_members(vec![c40_isr_kernel::link::archive::Member {
            name: "lib.obj".into(),
            data: object("_lib", None),
        }]);
    std::fs::write(d.join("l.lib"), archive.to_bytes()).unwrap();
    std::fs::write(sub.join("mem.cmd"), format!("-o x.out\n{MEM}")).unwrap();
    std::fs::write(d.join("top.cmd"), "sub/mem.cmd\n-l l.lib\n").unwrap();
    let (ok, _, err) = c40emu(&d, &["sub/mem.cmd"]);
    assert!(!ok);
    assert!(err.starts_with("sub/mem.cmd: error: no input object files named here\n"), "{err}");
    assert!(err.contains("c40emu: link: 1 error, no output written"), "{err}");
    // The first command file read is named, not one it includes.
    let (ok, _, err) = c40emu(&d, &["top.cmd"]);
    assert!(!ok);
    assert!(err.starts_with("top.cmd: error: no input object files named here\n"), "{err}");
    let (ok, _, err) = c40emu(&d, &["-l", "l.lib", "-o", "y.out"]);
    assert!(!ok);
    assert!(err.starts_with("<command line>: error: no input object files named here\n"), "{err}");
    assert!(!d.join("x.out").exists() && !d.join("y.out").exists());
    // `-u` pulls the member in: an object to link, no error.
    let (ok, _, err) = c40emu(&d, &["top.cmd", "-u", "_lib"]);
    assert!(ok, "{err}");
    assert!(sub.join("x.out").is_file());
}
