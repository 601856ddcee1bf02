//! prog1: the program text of `tests/fixtures/golden/coff/prog1.lst` (its source column,
//! reconstructed as `tests/fixtures/prog1.asm`) assembles to the same object as binutils'
//! `prog1.obj`: section names, flags, sizes and words; relocations (offset, type, symbol);
//! and symbols (name, section, value, storage class, section aux). Compared as models, not
//! bytes. Not compared (documented differences): the C_FILE entry (bfd writes the aux name
//! `fake`, we write the source file name) and the order of the local symbols (bfd's order
//! comes from its hash table; we write definition order).

use std::collections::BTreeSet;

use c40_isr_kernel::asm::{assemble, AsmOptions};
use c40_loader::coff::{self, Coff, StorageClass};

fn read(p: &str) -> Vec<u8> {
    let p = format!("{}/{p}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn ours() -> Coff {
    let src = String::from_utf8(read("tests/fixtures/prog1.asm")).unwrap();
    match assemble(&src, "prog1.asm", &AsmOptions::default()) {
        Ok(o) => {
            assert!(o.warnings.is_empty(), "{:?}", o.warnings);
            o.coff
        }
        Err(d) => panic!("{}", d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n")),
    }
}

fn theirs() -> Coff {
    coff::parse(&read("../tests/fixtures/golden/coff/prog1.obj")).unwrap()
}

fn relocs(c: &Coff) -> Vec<(String, u32, String, String)> {
    let mut v = Vec::new();
    for s in &c.sections {
        for r in &s.relocs {
            let sym = c.symbol_at_index(r.symndx as i64).map(|s| s.name.clone()).unwrap_or_default();
            v.push((s.name.clone(), r.vaddr, r.kind.to_string(), sym));
        }
    }
    v
}

/// (name, section, value, storage class, section aux).
type SymKey = (String, i16, u32, u8, Option<(u32, u16, u16)>);

fn symbols(c: &Coff) -> BTreeSet<SymKey> {
    c.symbols
        .iter()
        .filter(|s| s.class != StorageClass::C_FILE)
        .map(|s| (s.name.clone(), s.section, s.value, s.class.0, s.section_aux()))
        .collect()
}

#[test]
fn sections_match() {
    let (a, b) = (ours(), theirs());
    assert_eq!(a.header.version, b.header.version);
    assert_eq!(a.header.flags, b.header.flags);
    assert_eq!(a.header.target_id, b.header.target_id);
    let names = |c: &Coff| c.sections.iter().map(|s| s.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b));
    for (x, y) in a.sections.iter().zip(&b.sections) {
        assert_eq!(x.flags, y.flags, "{} flags", x.name);
        assert_eq!(x.size, y.size, "{} size", x.name);
        assert_eq!(x.data, y.data, "{} words", x.name);
    }
}

#[test]
fn relocations_match() {
    assert_eq!(relocs(&ours()), relocs(&theirs()));
}

#[test]
fn symbols_match() {
    let (a, b) = (ours(), theirs());
    assert_eq!(symbols(&a), symbols(&b));
    // Order as bfd: locals, section symbols, globals.
    let classes: Vec<u8> = a.symbols.iter().skip(1).map(|s| s.class.0).collect();
    let first_ext = classes.iter().position(|&c| c == 2).unwrap();
    assert!(classes[first_ext..].iter().all(|&c| c == 2));
    assert_eq!(a.symbols[0].class, StorageClass::C_FILE);
    assert_eq!(a.symbols[0].file_name(), Some("prog1.asm"));
}

#[test]
fn object_round_trips_through_the_coff_writer() {
    let a = ours();
    let bytes = coff::to_bytes(&a).unwrap();
    let mut back = coff::parse(&bytes).unwrap();
    back.clear_placement();
    let mut a2 = a.clone();
    a2.clear_placement();
    assert_eq!(back, a2);
}
