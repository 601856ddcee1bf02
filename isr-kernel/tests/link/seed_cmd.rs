//! The seed's three linker command files (isr-kernel/cmd/, verbatim from the report): each
//! parses to exactly the printed options, MEMORY and SECTIONS (expected values written by
//! hand from the printed text), and links a test program with .text/.data/.bss/.vector/
//! .cinit/.stack sections plus stand-ins for rts40.lib and prts40.lib.

use crate::link_common;
use c40_isr_kernel::link::cmdfile::{self, Alloc, Item, Opt, SecType};
use c40_isr_kernel::link::{driver, Archive};
use c40_loader::coff::{self, Coff, RelocType};
use link_common::*;
use std::path::{Path, PathBuf};

const CMDS: [&str; 3] = ["C40SDOF", "C40DDOF", "C40DDOFF"];

fn cmd_path(n: &str) -> PathBuf {
    manifest().join(format!("cmd/{n}.CMD"))
}

#[test]
fn seed_cmd_files_parse_to_the_printed_text() {
    for n in CMDS {
        let text = std::fs::read_to_string(cmd_path(n)).unwrap();
        let c = cmdfile::parse(&text, &format!("{n}.CMD")).unwrap();
        let opts: Vec<(Opt, u32)> = c
            .items
            .iter()
            .filter_map(|i| {
                if let Item::Opt(o, l) = i {
                    Some((o.clone(), l.line))
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(
            opts,
            vec![
                (Opt::Reread, 38),
                (Opt::RomInit, 39),
                (Opt::Output(format!("{n}.OUT")), 40),
                (Opt::Map(format!("{n}.MAP")), 41),
                (Opt::SearchDir("c:\\dsptools".into()), 43),
                (Opt::Library("rts40.lib".into()), 44),
                (Opt::Library("prts40.lib".into()), 45),
                (Opt::Entry("c_int00".into()), 46),
            ],
            "{n}"
        );
        let inputs: Vec<(&str, u32, u32)> = c
            .items
            .iter()
            .filter_map(|i| {
                if let Item::Input(f, l) = i {
                    Some((f.as_str(), l.line, l.col))
                } else {
                    None
                }
            })
            .collect();
        let obj = format!("{n}.OBJ");
        assert_eq!(inputs, vec![(obj.as_str(), 42, 1)], "{n}");

        let mem: Vec<_> = c
            .items
            .iter()
            .filter_map(|i| {
                if let Item::Memory(m) = i {
                    Some(m)
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(mem.len(), 1);
        let got: Vec<(&str, u32, u64, u16, Option<&str>)> = mem[0]
            .iter()
            .map(|m| {
                (
                    m.name.as_str(),
                    m.origin,
                    m.length,
                    m.page,
                    m.attrs.as_deref(),
                )
            })
            .collect();
        // The printed MEMORY; ERAM1 is inside a comment (comments do not nest).
        assert_eq!(
            got,
            vec![
                ("IRAM0", 0x002F_F800, 0x400, 0, None),
                ("IRAM1", 0x002F_FC00, 0x400, 0, None),
                ("ERAM0", 0x0030_0000, 0x10000, 0, None),
                ("PEROM", 0x4000_0000, 0x8000, 0, None),
                ("ERAM2", 0x8000_0000, 0x8000, 0, None),
            ],
            "{n}"
        );
        assert_eq!((mem[0][0].loc.line, mem[0][0].loc.col), (53, 5));
        assert_eq!(mem[0][4].loc.line, 58);

        let secs: Vec<_> = c
            .items
            .iter()
            .filter_map(|i| {
                if let Item::Sections(s) = i {
                    Some(s)
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(secs.len(), 1);
        let got: Vec<(&str, Option<Alloc>, Option<u32>)> = secs[0]
            .iter()
            .map(|s| (s.name.as_str(), s.load.clone(), s.align))
            .collect();
        let m = |s: &str| Some(Alloc::Memory(s.into()));
        assert_eq!(
            got,
            vec![
                (".text", m("ERAM2"), None),
                (".data", m("ERAM0"), None),
                (".vector", m("IRAM1"), Some(512)),
                (".cinit", m("IRAM1"), None),
                (".bss", m("ERAM0"), None),
                (".stack", m("IRAM0"), None),
            ],
            "{n}"
        );
        for s in secs[0].iter() {
            assert_eq!(s.inputs, Some(vec![]), "{n} {}: `{{ }}`", s.name);
            assert_eq!(
                (s.run.clone(), s.kind, s.fill, s.block, s.page),
                (None, SecType::Normal, None, None, None)
            );
        }
        assert_eq!(secs[0][0].loc.line, 66);
        assert_eq!(c.items.len(), 8 + 1 + 2);
    }
}

fn pcr24(at: u32) -> u32 {
    // A call whose 24-bit field holds -(insn + 1), as gas leaves it for an external target.
    0x6200_0000 | ((at + 1).wrapping_neg() & 0x00FF_FFFF)
}

/// The test program: what cl30 would make of a kernel (names as TI's compiler spells them).
fn program(name: &str) -> Obj {
    let mut o = Obj::new(name);
    let text = o.section(
        ".text",
        Some(vec![
            pcr24(0),
            0x5070_0000,
            0x1520_0000,
            0x7800_0000,
            pcr24(4),
            0x7880_0000,
        ]),
        0,
    );
    let data = o.section(".data", Some(vec![0x11, 0x22, 0x33]), 0);
    let bss = o.section(".bss", None, 10);
    let mut vec = vec![0u32; 64];
    vec[4] = 3; // `.word _c_int04`, assembled as its offset in .text
    let vector = o.section(".vector", Some(vec), 0);
    let cinit = o.section(".cinit", Some(vec![1, 0, 0x4000_0000]), 0);
    let stack = o.section(".stack", None, 0x100);
    o.global("_main", text, 0);
    o.global("_c_int04", text, 3);
    o.local("_x", bss, 0);
    o.local("tab", data, 1);
    let sqrt = o.extern_ref("_sqrt");
    let ivtp = o.extern_ref("_set_ivtp");
    let bss_sym = o.index_of(".bss").unwrap();
    let c_int04 = o.index_of("_c_int04").unwrap();
    o.reloc(text, 0, sqrt, RelocType::PCR24);
    o.reloc(text, 1, bss_sym, RelocType::PARTMS8);
    o.reloc(text, 2, bss_sym, RelocType::PARTLS16);
    o.reloc(text, 4, ivtp, RelocType::PCR24);
    o.reloc(vector, 4, c_int04, RelocType::RELLONG);
    o.reloc(cinit, 1, bss_sym, RelocType::RELLONG);
    let _ = stack;
    o
}

/// Stand-ins for rts40.lib (boot, sqrt, memcpy, an unused member) and prts40.lib (set_ivtp,
/// which needs memcpy from rts40.lib: only `-x` rereading finds it).
fn libraries() -> (Archive, Archive) {
    let mut boot = Obj::new("boot.asm");
    let t = boot.section(".text", Some(vec![0x0828_0000, pcr24(1)]), 0);
    let st = boot.section(".stack", None, 0);
    boot.global("_c_int00", t, 0);
    boot.global("c_int00", t, 0);
    boot.global("__stack", st, 0);
    let ci = boot.extern_ref("cinit");
    let main = boot.extern_ref("_main");
    boot.reloc(t, 0, ci, RelocType::PARTLS16);
    boot.reloc(t, 1, main, RelocType::PCR24);
    let leaf = |file: &str, sym: &str| {
        let mut o = Obj::new(file);
        let t = o.section(".text", Some(vec![0x7880_0000]), 0);
        o.global(sym, t, 0);
        o.c
    };
    let rts = Archive::from_objects(&[
        ("boot.obj".into(), boot.c),
        ("sqrt.obj".into(), leaf("sqrt.asm", "_sqrt")),
        ("memcpy.obj".into(), leaf("memcpy.asm", "_memcpy")),
        ("unused.obj".into(), leaf("unused.asm", "_never")),
    ])
    .unwrap();
    let mut iv = Obj::new("ivtp.asm");
    let t = iv.section(".text", Some(vec![pcr24(0), 0x7880_0000]), 0);
    iv.global("_set_ivtp", t, 0);
    let mc = iv.extern_ref("_memcpy");
    iv.reloc(t, 0, mc, RelocType::PCR24);
    let prts = Archive::from_objects(&[("ivtp.obj".into(), iv.c)]).unwrap();
    (rts, prts)
}

/// A fresh directory of its own and its path; the directory is removed when the guard (the
/// first element) drops, pass or fail, so bind the guard to a name, never to `_`.
pub fn temp_dir(tag: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-link-{tag}-")).tempdir().unwrap();
    let d = t.path().to_path_buf();
    (t, d)
}

fn write(p: &Path, b: &[u8]) {
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(p, b).unwrap();
}

#[test]
fn seed_cmd_files_link_a_test_program() {
    let (rts, prts) = libraries();
    for (k, n) in CMDS.iter().enumerate() {
        let (_dir_tmp, dir) = temp_dir(&format!("seed-{n}"));
        let (_cwd_tmp, cwd) = temp_dir(&format!("seed-cwd-{n}"));
        // The .cmd copied verbatim; the object beside it (lower case for one: DOS names).
        std::fs::copy(cmd_path(n), dir.join(format!("{n}.CMD"))).unwrap();
        let obj_file = if k == 0 {
            format!("{}.obj", n.to_lowercase())
        } else {
            format!("{n}.OBJ")
        };
        write(&dir.join(obj_file), &program(&format!("{n}.C")).bytes());
        // Where the libraries are: 0: a --libdir; 1: `dsptools/` beside the .cmd (the mapped
        // `-i c:\dsptools`); 2: beside the .cmd.
        let (_lib_tmp, libdir) = match k {
            0 => {
                let (t, d) = temp_dir(&format!("seed-lib-{n}"));
                (Some(t), d)
            }
            1 => (None, dir.join("dsptools")),
            _ => (None, dir.clone()),
        };
        write(&libdir.join("rts40.lib"), &rts.to_bytes());
        write(
            &libdir.join(if k == 1 { "PRTS40.LIB" } else { "prts40.lib" }),
            &prts.to_bytes(),
        );
        let cfg = driver::Config {
            cwd: cwd.clone(),
            lib_dirs: if k == 0 { vec![libdir.clone()] } else { vec![] },
        };
        let cmd = dir.join(format!("{n}.CMD"));
        let r = driver::run(&[cmd.display().to_string()], &cfg).unwrap_or_else(|e| {
            panic!(
                "{n}: {}",
                e.iter()
                    .map(|d| d.to_string())
                    .collect::<Vec<_>>()
                    .join("\n")
            )
        });
        assert_eq!(r.out_path, dir.join(format!("{n}.OUT")));
        assert!(r.out_path.is_file() && dir.join(format!("{n}.MAP")).is_file());
        let o = &r.output;
        assert_eq!(
            o.files,
            vec![
                format!("{n}.OBJ"),
                "rts40.lib(boot.obj)".into(),
                "rts40.lib(sqrt.obj)".into(),
                "prts40.lib(ivtp.obj)".into(),
                "rts40.lib(memcpy.obj)".into()
            ],
            "members loaded, memcpy only by -x rereading"
        );
        let sec = |s: &str| {
            let x = o.section(s).unwrap_or_else(|| panic!("{n}: no {s}"));
            (x.run, x.size, x.memory.clone().unwrap())
        };
        assert_eq!(
            sec(".text"),
            (0x8000_0000, 6 + 2 + 1 + 2 + 1, "ERAM2".into())
        );
        assert_eq!(sec(".data"), (0x0030_0000, 3, "ERAM0".into()));
        assert_eq!(sec(".vector"), (0x002F_FC00, 64, "IRAM1".into()));
        assert_eq!(sec(".vector").0 % 512, 0);
        assert_eq!(
            sec(".cinit"),
            (0x002F_FC40, 3 + 1, "IRAM1".into()),
            "terminator appended (-c)"
        );
        assert_eq!(sec(".bss"), (0x0030_0003, 10, "ERAM0".into()));
        assert_eq!(
            sec(".stack"),
            (0x002F_F800, 0x400, "IRAM0".into()),
            "-c: .stack at least 0x400"
        );
        assert_eq!(
            o.entry, 0x8000_0006,
            "-e c_int00 (boot.obj after the program's 6 words)"
        );
        assert_eq!(o.global("cinit"), Some(0x002F_FC40));
        assert_eq!(o.global("__STACK_SIZE"), Some(0x400));
        assert_eq!(o.global("__stack"), Some(0x002F_F900));
        assert_eq!(o.global("end"), Some(0x0030_000D));

        // Read the written file back and check the relocated words.
        let c: Coff = coff::parse(&std::fs::read(&r.out_path).unwrap()).unwrap();
        let data = |s: &str| {
            c.sections
                .iter()
                .find(|x| x.name == s)
                .unwrap()
                .data
                .clone()
        };
        let text = data(".text");
        assert_eq!(
            text[0], 0x6200_0007,
            "call _sqrt (0x80000008) from 0x80000000"
        );
        assert_eq!(text[1], 0x5070_0030, "ldp @_x");
        assert_eq!(text[2], 0x1520_0003, "sti r0,@_x");
        assert_eq!(
            text[4], 0x6200_0004,
            "call _set_ivtp (0x80000009) from 0x80000004"
        );
        assert_eq!(text[6], 0x0828_FC40, "ldi @cinit,ar0 (PARTLS16)");
        assert_eq!(
            text[7], 0x62FF_FFF8,
            "call _main (0x80000000) from 0x80000007"
        );
        assert_eq!(
            text[9], 0x6200_0001,
            "call _memcpy (0x8000000b) from 0x80000009"
        );
        assert_eq!(data(".vector")[4], 0x8000_0003, "RELLONG to _c_int04");
        assert_eq!(data(".cinit"), vec![1, 0x0030_0003, 0x4000_0000, 0]);
        let bss = c.sections.iter().find(|x| x.name == ".bss").unwrap();
        assert!(bss.data.is_empty() && bss.is_bss());
        assert!(c
            .sections
            .iter()
            .find(|x| x.name == ".stack")
            .unwrap()
            .data
            .is_empty());
        assert_eq!(c.entry(), Some(0x8000_0006));
    }
}

#[test]
fn without_reread_the_late_reference_is_undefined() {
    let (rts, prts) = libraries();
    let (_dir_tmp, dir) = temp_dir("noreread");
    let text = std::fs::read_to_string(cmd_path("C40SDOF"))
        .unwrap()
        .replace("\n-x ", "\n/*-x*/ ");
    write(&dir.join("x.cmd"), text.as_bytes());
    write(&dir.join("C40SDOF.OBJ"), &program("C40SDOF.C").bytes());
    write(&dir.join("rts40.lib"), &rts.to_bytes());
    write(&dir.join("prts40.lib"), &prts.to_bytes());
    let cfg = driver::Config {
        cwd: dir.clone(),
        lib_dirs: vec![],
    };
    let e = driver::run(&[dir.join("x.cmd").display().to_string()], &cfg).unwrap_err();
    let msgs: Vec<String> = e.iter().map(|d| d.to_string()).collect();
    assert_eq!(msgs, vec!["prts40.lib(ivtp.obj): error: undefined symbol `_memcpy`, referenced in prts40.lib(ivtp.obj)(.text+0x0)"]);
}

#[test]
fn in_memory_link_with_a_seed_cmd_summary() {
    // What the build command does: take MEMORY/SECTIONS/options from the .cmd, supply the
    // files it names from memory.
    let text = std::fs::read_to_string(cmd_path("C40SDOF")).unwrap();
    let s = cmdfile::parse(&text, "C40SDOF.CMD").unwrap().summary();
    let names: Vec<(&str, bool)> = s
        .files
        .iter()
        .map(|f| (f.name.as_str(), f.library))
        .collect();
    assert_eq!(
        names,
        [
            ("C40SDOF.OBJ", false),
            ("rts40.lib", true),
            ("prts40.lib", true)
        ]
    );
    assert_eq!(s.search_dirs, ["c:\\dsptools"]);
    assert_eq!(
        (s.output.as_deref(), s.map.as_deref()),
        (Some("C40SDOF.OUT"), Some("C40SDOF.MAP"))
    );
    assert_eq!(s.options.output_name, "C40SDOF.OUT");
    assert!(s.options.reread);
    assert_eq!(s.options.autoinit, c40_isr_kernel::link::AutoInit::Rom);
    assert_eq!(s.options.entry.as_deref(), Some("c_int00"));
    let (rts, prts) = libraries();
    let inputs = [
        c40_isr_kernel::link::Input::object("C40SDOF.OBJ", program("C40SDOF.C").c),
        c40_isr_kernel::link::Input::library("rts40.lib", rts),
        c40_isr_kernel::link::Input::library("prts40.lib", prts),
    ];
    let o = c40_isr_kernel::link::link(&inputs, &s.options).unwrap();
    assert_eq!(o.entry, 0x8000_0006);
    assert_eq!(o.section(".vector").unwrap().run, 0x002F_FC00);
    assert!(o.map.contains("OUTPUT FILE NAME:   <C40SDOF.OUT>"));
}
