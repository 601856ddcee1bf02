//! prog1.obj / prog1.out (written by GNU binutils 2.40 for tic4x-coff) read back with exactly
//! the sections, symbols, relocations and contents their objdump dumps show. The expected
//! values come from parsing the dump text (`objdump -x -D -s` output) and, for the header
//! fields the dumps do not show, from the listing/map transcribed by hand — never from our
//! own reader.

use c40_loader::coff::{self, styp, Aux, ByteOrder, Coff, StorageClass, Version};

fn fixture(name: &str) -> Vec<u8> {
    let p = format!(
        "{}/../tests/fixtures/golden/coff/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}
fn fixture_text(name: &str) -> String {
    String::from_utf8(fixture(name)).unwrap()
}

#[derive(Debug)]
struct DumpSection {
    name: String,
    size: u32,
    vma: u32,
    lma: u32,
    file_off: u32,
    attrs: Vec<String>,
}

#[derive(Debug)]
struct DumpSymbol {
    index: u32,
    sec: i16,
    ty: u16,
    scl: u8,
    nx: usize,
    value: u32,
    name: String,
    /// (scnlen in bytes, nreloc, nlnno) of an `AUX scnlen` line.
    aux_scn: Option<(u32, u16, u16)>,
}

fn hex(s: &str) -> u32 {
    u32::from_str_radix(s, 16).unwrap_or_else(|_| panic!("not hex: {s:?}"))
}

/// The "Sections:" table of `objdump -h`/`-x`.
fn dump_sections(text: &str) -> Vec<DumpSection> {
    let mut out = Vec::new();
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with("Sections:"))
        .skip(2)
        .peekable();
    while let Some(l) = lines.next() {
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != 7 || f[0].parse::<u32>().is_err() {
            break;
        }
        let attrs = lines
            .next()
            .unwrap()
            .split(',')
            .map(|a| a.trim().to_string())
            .collect();
        out.push(DumpSection {
            name: f[1].to_string(),
            size: hex(f[2]),
            vma: hex(f[3]),
            lma: hex(f[4]),
            file_off: hex(f[5]),
            attrs,
        });
    }
    out
}

/// The "SYMBOL TABLE:" of `objdump -x`:
/// `[ 11](sec  1)(fl 0x00)(ty    0)(scl   3) (nx 1) 0x00000000 .text`, then AUX lines.
fn dump_symbols(text: &str) -> Vec<DumpSymbol> {
    let mut out: Vec<DumpSymbol> = Vec::new();
    for l in text
        .lines()
        .skip_while(|l| !l.starts_with("SYMBOL TABLE:"))
        .skip(1)
    {
        if l.trim().is_empty() {
            break;
        }
        if let Some(rest) = l.strip_prefix("AUX scnlen ") {
            let f: Vec<&str> = rest.split_whitespace().collect();
            let last = out.last_mut().unwrap();
            last.aux_scn = Some((
                hex(f[0].trim_start_matches("0x")),
                f[2].parse().unwrap(),
                f[4].parse().unwrap(),
            ));
            continue;
        }
        if !l.starts_with('[') {
            continue; // "File " aux line of the C_FILE symbol
        }
        let field = |key: &str| -> String {
            let start = l.find(&format!("({key} ")).unwrap() + key.len() + 2;
            let end = start + l[start..].find(')').unwrap();
            l[start..end].trim().to_string()
        };
        let index = l[1..l.find(']').unwrap()].trim().parse().unwrap();
        let tail: Vec<&str> = l[l.find("(nx").unwrap()..].split_whitespace().collect();
        out.push(DumpSymbol {
            index,
            sec: field("sec").parse().unwrap(),
            ty: hex(&field("ty")) as u16,
            scl: field("scl").parse().unwrap(),
            nx: field("nx").parse().unwrap(),
            value: hex(tail[2].trim_start_matches("0x")),
            name: tail[3].to_string(),
            aux_scn: None,
        });
    }
    out
}

/// "Contents of section X:" blocks of `objdump -s`: the words, from the bytes in file order
/// (little-endian words).
fn dump_contents(text: &str) -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = Vec::new();
    for l in text.lines() {
        if let Some(n) = l.strip_prefix("Contents of section ") {
            out.push((n.trim_end_matches(':').to_string(), Vec::new()));
        } else if l.starts_with(' ') && !out.is_empty() && !l.trim().is_empty() {
            // " 0000 00007050 00002008 01006002 00002015  ..pP.. ...`... ."
            let hexpart = &l[..l.find("  ").unwrap_or(l.len())];
            let mut f = hexpart.split_whitespace();
            f.next(); // address
            for g in f {
                if g.len() == 8 && g.chars().all(|c| c.is_ascii_hexdigit()) {
                    let b = hex(g).to_be_bytes(); // bytes in file order
                    out.last_mut().unwrap().1.push(u32::from_le_bytes(b));
                }
            }
        } else if l.starts_with("Disassembly") {
            break;
        }
    }
    out
}

/// Relocations shown in the disassembly of `objdump -D -r`: `\t\t\t1: PARTLS16\t.data`
/// under "Disassembly of section X:".
fn dump_relocs(text: &str) -> Vec<(String, u32, String, String)> {
    let mut out = Vec::new();
    let mut sec = String::new();
    for l in text.lines() {
        if let Some(n) = l.strip_prefix("Disassembly of section ") {
            sec = n.trim_end_matches(':').to_string();
        } else if l.starts_with("\t\t\t") {
            let t = l.trim();
            let (addr, rest) = t.split_once(": ").unwrap();
            let (ty, sym) = rest.split_once('\t').unwrap();
            out.push((sec.clone(), hex(addr), ty.to_string(), sym.to_string()));
        }
    }
    out
}

fn check_sections(c: &Coff, dump: &[DumpSection]) {
    assert_eq!(c.sections.len(), dump.len());
    for (s, d) in c.sections.iter().zip(dump) {
        assert_eq!(s.name, d.name);
        assert_eq!(s.size, d.size, "{}: size in words", d.name);
        assert_eq!(s.vaddr, d.vma, "{}", d.name);
        assert_eq!(s.paddr, d.lma, "{}", d.name);
        assert_eq!(s.placement.data_ptr, d.file_off, "{}", d.name);
        let has = |a: &str| d.attrs.iter().any(|x| x == a);
        assert_eq!(!s.data.is_empty(), has("CONTENTS"), "{}", d.name);
        assert_eq!(
            s.data.len() as u32,
            if has("CONTENTS") { d.size } else { 0 }
        );
        assert_eq!(!s.relocs.is_empty(), has("RELOC"), "{}", d.name);
        assert_eq!(s.flags & styp::TEXT != 0, has("CODE"), "{}", d.name);
        assert_eq!(s.flags & styp::DATA != 0, has("DATA"), "{}", d.name);
        // bfd shows a STYP_BSS section as ALLOC only.
        assert_eq!(s.flags & styp::BSS != 0, d.attrs == ["ALLOC"], "{}", d.name);
        assert_eq!(s.is_loadable(), has("LOAD"), "{}", d.name);
    }
}

fn check_symbols(c: &Coff, dump: &[DumpSymbol]) {
    assert_eq!(c.symbols.len(), dump.len());
    let idx = c.symbol_file_indices();
    for ((s, d), i) in c.symbols.iter().zip(dump).zip(idx) {
        assert_eq!(i, d.index, "{}", d.name);
        assert_eq!(s.section, d.sec, "{}", d.name);
        assert_eq!(s.typ, d.ty, "{}", d.name);
        assert_eq!(s.class.0, d.scl, "{}", d.name);
        assert_eq!(s.aux.len(), d.nx, "{}", d.name);
        assert_eq!(s.value, d.value, "{}", d.name);
        if s.class == StorageClass::C_FILE {
            // bfd shows a C_FILE symbol under its aux file name.
            assert_eq!(s.name, ".file");
            assert_eq!(s.file_name(), Some(d.name.as_str()));
        } else {
            assert_eq!(s.name, d.name);
        }
        match d.aux_scn {
            // bfd prints x_scnlen in bytes (× OCTETS_PER_BYTE 4); the file has words.
            Some((bytes, nreloc, nlnno)) => {
                assert_eq!(
                    s.section_aux(),
                    Some((bytes / 4, nreloc, nlnno)),
                    "{}",
                    d.name
                )
            }
            None => assert!(s.section_aux().is_none(), "{}", d.name),
        }
    }
    assert_eq!(c.symbol_entries(), 22); // f_nsyms, also the dump's last index 21 + 1
}

fn check_contents(c: &Coff, dump: &[(String, Vec<u32>)]) {
    let with_data: Vec<_> = c.sections.iter().filter(|s| !s.data.is_empty()).collect();
    assert_eq!(with_data.len(), dump.len());
    for (s, (name, words)) in with_data.iter().zip(dump) {
        assert_eq!(&s.name, name);
        assert_eq!(&s.data, words, "{name}");
    }
}

#[test]
fn prog1_obj_matches_objdump() {
    let c = coff::parse(&fixture("prog1.obj")).unwrap();
    let text = fixture_text("prog1.obj.objdump.txt");
    check_sections(&c, &dump_sections(&text));
    check_symbols(&c, &dump_symbols(&text));
    check_contents(&c, &dump_contents(&text));

    let expected = dump_relocs(&text);
    assert_eq!(expected.len(), 12); // 7 in .text, 1 in .data, 4 in .vectors
    let mut got = Vec::new();
    for s in &c.sections {
        for r in &s.relocs {
            let sym = c.symbol_at_index(r.symndx as i64).expect("reloc symbol");
            got.push((
                s.name.clone(),
                r.vaddr,
                r.kind.to_string(),
                sym.name.clone(),
            ));
            assert_eq!(r.reserved, 0);
        }
    }
    assert_eq!(got, expected);
}

#[test]
fn prog1_obj_header_fields() {
    // Transcribed by hand from the file (README: magic 0xC2, target 0x93, flags 0x0114,
    // timestamp 0, no optional header) and the dump ("HAS_RELOC, HAS_SYMS").
    let c = coff::parse(&fixture("prog1.obj")).unwrap();
    assert_eq!(c.header.version, Version::V2);
    assert_eq!(c.header.byte_order, ByteOrder::Little);
    assert_eq!(c.header.target_id, 0x0093);
    assert_eq!(c.header.flags, 0x0114);
    assert_eq!(c.header.timestamp, 0);
    assert_eq!(c.optional, None);
    assert_eq!(c.entry(), None);
    // Relocation types by TI name and number (README: RELLONG=17, PARTLS16=32, PARTMS8=33).
    let text = &c.sections[0];
    assert_eq!(text.relocs[0].kind, coff::RelocType::PARTMS8);
    assert_eq!(text.relocs[0].kind.0, 33);
    assert_eq!(text.relocs[1].kind.0, 32);
    assert_eq!(c.sections[3].relocs[0].kind.0, 17);
    // `.data`'s section symbol is entry 13 (the dump's "[ 13]").
    assert_eq!(text.relocs[0].symndx, 13);
    // The listing: `_start: ldp @counter` assembles to 50700000, `b _start` to 6a00fff3.
    assert_eq!(text.data[0], 0x5070_0000);
    assert_eq!(text.data[0xc], 0x6a00_fff3);
    // C_FILE aux entry decoded; section aux kept with its counts.
    assert_eq!(
        c.symbols[0].aux,
        vec![Aux::File {
            name: "fake".into()
        }]
    );
    assert_eq!(
        c.symbols.iter().find(|s| s.name == "_start").unwrap().class,
        StorageClass::C_EXT
    );
}

#[test]
fn prog1_out_matches_objdump() {
    let c = coff::parse(&fixture("prog1.out")).unwrap();
    let x = fixture_text("prog1.out.objdump-x.txt");
    let ds = fixture_text("prog1.out.objdump-Ds.txt");
    check_sections(&c, &dump_sections(&x));
    check_symbols(&c, &dump_symbols(&x));
    check_contents(&c, &dump_contents(&ds));
    assert!(dump_relocs(&ds).is_empty());
    assert!(c.sections.iter().all(|s| s.relocs.is_empty()));
    // "start address 0x80000000"
    assert!(x.contains("start address 0x80000000"));
    assert_eq!(c.entry(), Some(0x8000_0000));
}

#[test]
fn prog1_out_header_fields() {
    // README: flags 0x0117 for executables, optional header magic 0x0108 with sizes in bytes
    // (tsize 92 for 23 words); the map puts .text at 0x80000000 and .data at 0x00300000.
    let c = coff::parse(&fixture("prog1.out")).unwrap();
    assert_eq!(c.header.flags, 0x0117);
    let o = c.optional.as_ref().unwrap();
    assert_eq!(o.magic, 0x0108);
    assert_eq!((o.tsize, o.dsize, o.bsize), (92, 28, 8));
    assert_eq!(
        (o.entry, o.text_start, o.data_start),
        (0x8000_0000, 0x8000_0000, 0x0030_0000)
    );
    // The optional header bfd writes is the one we compute from the sections.
    assert_eq!(
        &coff::OptionalHeader::for_sections(&c.sections, 0x8000_0000),
        o
    );
}

#[test]
fn prog1_out_load_image() {
    // What the emulator loads: .vectors, .text, .data at their addresses (the map), not .bss.
    let c = coff::parse(&fixture("prog1.out")).unwrap();
    let segs: Vec<_> = c
        .loadable_sections()
        .map(|s| (s.name, s.load_addr, s.words.len()))
        .collect();
    assert_eq!(
        segs,
        vec![
            (".vectors", 0x002f_fc00, 4),
            (".text", 0x8000_0000, 23),
            (".data", 0x0030_0000, 7)
        ]
    );
    let mut mem = std::collections::BTreeMap::new();
    let entry = c40_loader::load::load(&c, |a, w| {
        mem.insert(a, w);
    });
    assert_eq!(entry, Some(0x8000_0000));
    assert_eq!(mem.len(), 34);
    // objdump -D: "80000000: 50700030  ldiu 48,dp", "2ffc01: 80000011", "300001: 00300002".
    assert_eq!(mem[&0x8000_0000], 0x5070_0030);
    assert_eq!(mem[&0x002f_fc01], 0x8000_0011);
    assert_eq!(mem[&0x0030_0001], 0x0030_0002);
    assert!(!mem.contains_key(&0x0030_0007)); // .bss
}

#[test]
fn prog1_rewrites_byte_identical() {
    for name in ["prog1.obj", "prog1.out"] {
        let bytes = fixture(name);
        let c = coff::parse(&bytes).unwrap();
        let again = coff::to_bytes(&c).unwrap();
        assert!(again == bytes, "{name}: rewritten file differs");
        // And the layout the writer assigns is the one bfd used.
        let mut laid = c.clone();
        coff::write::assign_layout(&mut laid).unwrap();
        assert_eq!(laid, c, "{name}");
    }
}
