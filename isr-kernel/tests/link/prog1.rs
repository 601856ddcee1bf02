//! prog1.obj (assembled by GNU as 2.40) linked with `tests/fixtures/prog1.cmd`, a TI command
//! file equivalent to the GNU ld script that made the golden prog1.out, compared with what
//! binutils' objdump printed for that prog1.out (values parsed from the dump text, never from
//! our own output).
//!
//! Differences from bfd's prog1.out, by design (checked below):
//! - our symbol table has three more globals, `etext`, `edata` and `end`, which lnk30 defines
//!   for every link (bfd's script defines none);
//! - globals are written in order of definition (`_start`, `counter`, `isr_int0`); bfd writes
//!   them in its hash table's order (`isr_int0`, `_start`, `counter`);
//! - so the file is bfd's byte for byte up to the first global symbol, except `f_nsyms`
//!   (25 entries, bfd 22); checked in `file_bytes_match_up_to_the_globals`.

use crate::link_common;
use c40_isr_kernel::link::{self, driver};
use c40_loader::coff::{self, fflags, StorageClass};
use link_common::*;

fn link_prog1() -> link::LinkOutput {
    let cmd = manifest().join("tests/fixtures/prog1.cmd");
    let cfg = driver::Config {
        cwd: manifest(),
        lib_dirs: vec![],
    };
    let driver::Collected {
        inputs,
        options: opts,
        out_path: out,
        map_path: map,
    } = driver::collect(&[cmd.display().to_string()], &cfg).unwrap_or_else(|e| {
        panic!(
            "{}",
            e.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        )
    });
    assert_eq!(
        out,
        manifest().join("tests/fixtures/prog1.out"),
        "-o is relative to the .cmd"
    );
    assert_eq!(map, Some(manifest().join("tests/fixtures/prog1.map")));
    link::link(&inputs, &opts).unwrap_or_else(|e| {
        panic!(
            "{}",
            e.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join("\n")
        )
    })
}

#[test]
fn sections_match_binutils() {
    let o = link_prog1();
    let want = dump_sections(&golden_text("prog1.out.objdump-x.txt"));
    assert_eq!(want.len(), 4);
    // Written and read back through the loader, as a loader would see the file.
    let back = coff::parse(&coff::to_bytes(&o.coff).unwrap()).unwrap();
    assert_eq!(back.sections.len(), want.len());
    for (w, s) in want.iter().zip(&back.sections) {
        assert_eq!(s.name, w.name);
        assert_eq!(s.size, w.size, "{}", w.name);
        assert_eq!(s.vaddr, w.vma, "{}", w.name);
        assert_eq!(s.paddr, w.lma, "{}", w.name);
        assert_eq!(
            s.is_bss(),
            !w.attrs.contains(&"CONTENTS".to_string()),
            "{}",
            w.name
        );
        assert_eq!(
            s.is_text(),
            w.attrs.contains(&"CODE".to_string()),
            "{}",
            w.name
        );
        assert!(s.relocs.is_empty());
    }
    // "start address 0x80000000"
    let x = golden_text("prog1.out.objdump-x.txt");
    let start = x
        .lines()
        .find_map(|l| l.strip_prefix("start address 0x"))
        .unwrap();
    assert_eq!(back.entry(), Some(u32::from_str_radix(start, 16).unwrap()));
    // README "COFF format facts": executables have flags 0x0117, optional header sizes in bytes.
    assert_eq!(back.header.flags, 0x0117);
    assert_eq!(back.header.flags, fflags::EXECUTABLE);
    let oh = back.optional.unwrap();
    assert_eq!((oh.tsize, oh.dsize, oh.bsize), (23 * 4, 7 * 4, 2 * 4));
}

#[test]
fn relocated_words_match_binutils() {
    let o = link_prog1();
    let want = dump_contents(&golden_text("prog1.out.objdump-Ds.txt"));
    assert_eq!(
        want.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        [".vectors", ".text", ".data"]
    );
    for (name, words) in &want {
        let s = o.coff.sections.iter().find(|s| &s.name == name).unwrap();
        assert_eq!(&s.data, words, "contents of {name}");
    }
    // The raw golden file's section data too (read with the loader's reader).
    let g = coff::parse(&std::fs::read(golden("prog1.out")).unwrap()).unwrap();
    for gs in &g.sections {
        let s = o.coff.sections.iter().find(|s| s.name == gs.name).unwrap();
        assert_eq!(s.data, gs.data, "{}", gs.name);
    }
}

#[test]
fn symbol_values_match_binutils() {
    let o = link_prog1();
    let want = dump_symbols(&golden_text("prog1.out.objdump-x.txt"));
    assert_eq!(want.len(), 17);
    let ours = &o.coff.symbols;
    for w in want.iter().filter(|w| w.scl != StorageClass::C_FILE.0) {
        let s = ours
            .iter()
            .find(|s| s.name == w.name && s.class.0 == w.scl)
            .unwrap_or_else(|| panic!("no symbol {} (class {})", w.name, w.scl));
        assert_eq!((s.value, s.section), (w.value, w.sec), "{}", w.name);
    }
    // The only symbols we add: lnk30's etext/edata/end.
    let extra: Vec<(&str, u32)> = ours
        .iter()
        .filter(|s| s.class != StorageClass::C_FILE && !want.iter().any(|w| w.name == s.name))
        .map(|s| (s.name.as_str(), s.value))
        .collect();
    assert_eq!(
        extra,
        [
            ("etext", 0x8000_0017),
            ("edata", 0x0030_0007),
            ("end", 0x0030_0009)
        ]
    );
    // Same number of C_FILE entries (one, from the object).
    assert_eq!(
        ours.iter()
            .filter(|s| s.class == StorageClass::C_FILE)
            .count(),
        1
    );
    // The map file of bfd names start/isr_int0/counter (underscore stripped) at these addresses.
    assert_eq!(o.global("_start"), Some(0x8000_0000));
    assert_eq!(o.global("isr_int0"), Some(0x8000_0011));
    assert_eq!(o.global("counter"), Some(0x0030_0000));
}

#[test]
fn layout_matches_binutils_map() {
    // prog1.map (GNU ld): .vectors 0x2ffc00 4, .text 0x80000000 0x17, .data 0x300000 7,
    // .bss 0x300007 2 (transcribed by hand).
    let o = link_prog1();
    let got: Vec<(&str, u32, u32, Option<&str>)> = o
        .sections
        .iter()
        .map(|s| (s.name.as_str(), s.run, s.size, s.memory.as_deref()))
        .collect();
    assert_eq!(
        got,
        [
            (".vectors", 0x2F_FC00, 4, Some("RAM1")),
            (".text", 0x8000_0000, 0x17, Some("ERAM2")),
            (".data", 0x30_0000, 7, Some("ERAM0")),
            (".bss", 0x30_0007, 2, Some("ERAM0")),
        ]
    );
    let used: Vec<(&str, u64)> = o.memory.iter().map(|m| (m.name.as_str(), m.used)).collect();
    assert_eq!(used, [("RAM1", 4), ("ERAM0", 9), ("ERAM2", 0x17)]);
}

#[test]
fn map_snapshot() {
    let o = link_prog1();
    insta::assert_snapshot!("prog1_map", o.map);
}

#[test]
fn file_bytes_match_up_to_the_globals() {
    // Our prog1.out is byte-for-byte bfd's up to its global symbols: headers, section
    // headers, raw data and the local/section symbols; only f_nsyms (bytes 12..16) differs
    // before that, because we add etext/edata/end.
    let ours = coff::to_bytes(&link_prog1().coff).unwrap();
    let theirs = std::fs::read(golden("prog1.out")).unwrap();
    let symptr = u32::from_le_bytes(theirs[8..12].try_into().unwrap()) as usize;
    let first_global = symptr + 19 * 18; // "[ 19]" in the objdump -x symbol table
    assert_eq!(ours[..12], theirs[..12]);
    assert_eq!(u32::from_le_bytes(theirs[12..16].try_into().unwrap()), 22);
    assert_eq!(u32::from_le_bytes(ours[12..16].try_into().unwrap()), 25);
    assert_eq!(ours[16..first_global], theirs[16..first_global]);
}
