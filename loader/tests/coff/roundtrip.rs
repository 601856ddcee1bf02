//! Writer → reader round trips: generated COFF models (objects and executables, COFF0/1/2,
//! both header byte orders) written and read back give the same model, and writing the
//! read-back model gives the same bytes. Plus the writer's own checks and the atomic write.

use c40_loader::coff::{
    self, styp, write, Aux, ByteOrder, Coff, FileHeader, LineNumber, OptionalHeader, Reloc,
    RelocType, Section, StorageClass, Symbol, Version,
};
use proptest::prelude::*;

fn version() -> impl Strategy<Value = Version> {
    prop_oneof![Just(Version::V0), Just(Version::V1), Just(Version::V2)]
}
fn order() -> impl Strategy<Value = ByteOrder> {
    prop_oneof![Just(ByteOrder::Little), Just(ByteOrder::Big)]
}

fn optional() -> impl Strategy<Value = Option<OptionalHeader>> {
    proptest::option::of(
        (any::<u16>(), any::<[u32; 6]>()).prop_map(|(vstamp, w)| OptionalHeader {
            magic: 0x0108,
            vstamp,
            tsize: w[0],
            dsize: w[1],
            bsize: w[2],
            entry: w[3],
            text_start: w[4],
            data_start: w[5],
        }),
    )
}

/// A section valid for version `v` (COFF0/1: 16-bit flags, 8-bit reserved/page, 16-bit
/// symbol indices in COFF0).
fn section(v: Version) -> impl Strategy<Value = Section> {
    let narrow = v != Version::V2;
    let symndx = if v == Version::V0 {
        (i16::MIN as i32..=i16::MAX as i32).boxed()
    } else {
        any::<i32>().boxed()
    };
    let reloc = (any::<u32>(), symndx, any::<u16>(), any::<u16>()).prop_map(
        |(vaddr, symndx, reserved, t)| Reloc {
            vaddr,
            symndx,
            reserved,
            kind: RelocType(t),
        },
    );
    let line = (any::<u32>(), any::<u16>()).prop_map(|(addr, line)| LineNumber { addr, line });
    let flags = if narrow {
        (0u32..=0xFFFF).boxed()
    } else {
        any::<u32>().boxed()
    };
    let small = if narrow {
        (0u16..=0xFF).boxed()
    } else {
        any::<u16>().boxed()
    };
    (
        "\\.[a-z0-9_]{0,11}",
        any::<(u32, u32)>(),
        prop_oneof![
            proptest::collection::vec(any::<u32>(), 1..24).prop_map(|d| (d.len() as u32, d)),
            any::<u32>().prop_map(|size| (size, Vec::new())),
        ],
        proptest::collection::vec(reloc, 0..5),
        proptest::collection::vec(line, 0..4),
        flags,
        small.clone(),
        small,
    )
        .prop_map(
            |(name, (paddr, vaddr), (size, data), relocs, lines, flags, reserved, page)| Section {
                name,
                paddr,
                vaddr,
                size,
                data,
                relocs,
                lines,
                flags,
                reserved,
                page,
                placement: Default::default(),
            },
        )
}

fn raw_aux() -> impl Strategy<Value = Aux> {
    any::<[u8; 18]>().prop_map(Aux::Raw)
}

/// A symbol consistent with what the reader decodes: section symbols (C_STAT, named like
/// their section) carry a section aux first, C_FILE symbols a file aux first; other symbols
/// have names that cannot be section names (no leading '.') and raw aux entries.
fn symbol(sections: Vec<Section>) -> impl Strategy<Value = Symbol> {
    let nsec = sections.len();
    let plain = (
        "([A-Za-z_$][A-Za-z0-9_$]{0,15})?",
        any::<u32>(),
        any::<i16>(),
        any::<u16>(),
        any::<u8>().prop_filter("C_FILE has its own generator", |c| *c != 103),
        proptest::collection::vec(raw_aux(), 0..3),
    )
        .prop_map(|(name, value, section, typ, class, aux)| Symbol {
            name,
            value,
            section,
            typ,
            class: StorageClass(class),
            aux,
        });
    let file = (
        "[a-z._/]{0,24}",
        any::<u32>(),
        any::<i16>(),
        proptest::collection::vec(raw_aux(), 0..2),
    )
        .prop_map(|(f, value, section, extra)| {
            let mut s = Symbol::file_symbol(f);
            s.value = value;
            s.section = section;
            s.aux.extend(extra);
            s
        });
    let secsym = (
        0..nsec.max(1),
        any::<(u32, u16, u16, [u8; 10])>(),
        proptest::collection::vec(raw_aux(), 0..2),
    )
        .prop_map(
            move |(i, (scnlen, nreloc, nlnno, rest), extra)| match sections.get(i) {
                Some(s) => {
                    let mut y = Symbol::section_symbol(s, i as i16 + 1);
                    y.aux[0] = Aux::Section {
                        scnlen,
                        nreloc,
                        nlnno,
                        rest,
                    };
                    y.aux.extend(extra);
                    y
                }
                None => Symbol::new("nosections", 0, 0, StorageClass::C_EXT),
            },
        );
    prop_oneof![6 => plain, 1 => file, 2 => secsym]
}

fn model() -> impl Strategy<Value = Coff> {
    (version(), order(), any::<u32>(), any::<u16>(), optional()).prop_flat_map(
        |(v, o, timestamp, flags, optional)| {
            proptest::collection::vec(section(v), 0..6).prop_flat_map(move |sections| {
                let optional = optional.clone();
                proptest::collection::vec(symbol(sections.clone()), 0..10).prop_map(
                    move |symbols| Coff {
                        header: FileHeader {
                            version: v,
                            byte_order: o,
                            timestamp,
                            flags,
                            target_id: 0x0093,
                            symptr: 0,
                        },
                        optional: optional.clone(),
                        sections: sections.clone(),
                        symbols,
                    },
                )
            })
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn written_models_read_back_identically(m in model()) {
        let bytes = coff::to_bytes(&m).unwrap();
        let back = coff::parse(&bytes).unwrap();
        let mut expected = m.clone();
        write::assign_layout(&mut expected).unwrap();
        prop_assert_eq!(&back, &expected);
        prop_assert_eq!(coff::to_bytes(&back).unwrap(), bytes);
    }
}

/// The sort of object the assembler will produce, built through the public API.
fn sample_object() -> Coff {
    let mut c = Coff::new_object();
    let mut text = Section::with_data(
        ".text",
        styp::TEXT,
        vec![0x5070_0000, 0x0820_0000, 0x6200_0000],
    );
    text.relocs.push(Reloc {
        vaddr: 0,
        symndx: 6,
        reserved: 0,
        kind: RelocType::PARTMS8,
    });
    text.relocs.push(Reloc {
        vaddr: 2,
        symndx: 8,
        reserved: 0,
        kind: RelocType::PCR24,
    });
    let data = Section::with_data(".data", styp::DATA, vec![1, 2, 3]);
    let mut bss = Section::new(".bss", styp::BSS);
    bss.size = 16;
    let long = Section::with_data(".a_very_long_section_name", styp::DATA, vec![7]);
    c.symbols
        .push(Symbol::file_symbol("a_long_source_file_name.asm"));
    for (i, s) in [&text, &data, &bss].into_iter().enumerate() {
        c.symbols.push(Symbol::section_symbol(s, i as i16 + 1));
    }
    c.symbols
        .push(Symbol::new("_start", 0, 1, StorageClass::C_EXT));
    c.symbols.push(Symbol::new(
        "an_undefined_external",
        0,
        0,
        StorageClass::C_EXT,
    ));
    c.sections = vec![text, data, bss, long];
    c
}

#[test]
fn object_round_trip_with_long_names() {
    let c = sample_object();
    // Symbol-table indices count aux entries: .file(+1), .text(+1), .data(+1), .bss(+1).
    assert_eq!(c.symbol_file_indices(), vec![0, 2, 4, 6, 8, 9]);
    let bytes = coff::to_bytes(&c).unwrap();
    let back = coff::parse(&bytes).unwrap();
    assert_eq!(back.sections[3].name, ".a_very_long_section_name");
    assert_eq!(
        back.symbols[0].file_name(),
        Some("a_long_source_file_name.asm")
    );
    assert_eq!(back.symbols[5].name, "an_undefined_external");
    assert_eq!(back.symbol_at_index(6).unwrap().name, ".bss");
    assert_eq!(back.symbol_at_index(7), None); // an aux entry
    let mut expected = c;
    write::assign_layout(&mut expected).unwrap();
    assert_eq!(back, expected);
}

#[test]
fn executable_round_trip_through_a_file() {
    let mut c = Coff::new_executable(0x8000_0000);
    let mut text = Section::with_data(".text", styp::TEXT, vec![0x0820_0000; 5]);
    text.paddr = 0x8000_0000;
    text.vaddr = 0x8000_0000;
    let mut data = Section::with_data(".data", styp::DATA, vec![9; 3]);
    data.paddr = 0x0030_0000;
    data.vaddr = 0x0030_0000;
    let mut bss = Section::new(".bss", styp::BSS);
    bss.size = 2;
    c.sections = vec![text, data, bss];
    c.symbols
        .push(Symbol::new("_start", 0x8000_0000, 1, StorageClass::C_EXT));
    c.finish_executable();
    let o = c.optional.clone().unwrap();
    assert_eq!(
        (o.tsize, o.dsize, o.bsize, o.entry),
        (20, 12, 8, 0x8000_0000)
    );
    assert_eq!((o.text_start, o.data_start), (0x8000_0000, 0x0030_0000));
    assert_eq!(c.header.flags, 0x0117);

    let tmp = tempfile::Builder::new().prefix("c40-coff-test-").tempdir().unwrap();
    let dir = tmp.path();
    let path = dir.join("prog.out");
    std::fs::write(&path, b"old contents").unwrap();
    write::write_coff_file(&path, &c).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    // No temporary file is left behind.
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("prog.out")]);
    drop(tmp);

    let back = coff::parse(&bytes).unwrap();
    assert_eq!(back.entry(), Some(0x8000_0000));
    let segs: Vec<_> = back
        .loadable_sections()
        .map(|s| (s.name, s.load_addr, s.words.len()))
        .collect();
    assert_eq!(
        segs,
        vec![(".text", 0x8000_0000, 5), (".data", 0x0030_0000, 3)]
    );
    let mut expected = c;
    write::assign_layout(&mut expected).unwrap();
    assert_eq!(back, expected);
}

#[test]
fn atomic_write_error_leaves_nothing() {
    // A directory that does not exist, inside one of this test's own (removed with its guard
    // even if the write wrongly made it).
    let tmp = tempfile::Builder::new().prefix("c40-coff-test-missing-").tempdir().unwrap();
    let dir = tmp.path().join("missing");
    let err = write::write_file_atomic(&dir.join("x.out"), b"abc").unwrap_err();
    assert_eq!(err.kind(), std::io::ErrorKind::NotFound);
    assert!(!dir.exists());
}

#[test]
fn loader_skips_what_ti_loader_skips() {
    let mut c = Coff::new_executable(0);
    for (name, flags) in [
        (".text", styp::TEXT),
        (".dsect", styp::DSECT | styp::DATA),
        (".noload", styp::NOLOAD | styp::DATA),
        (".cinit", styp::COPY | styp::DATA),
        (".bssdata", styp::BSS),
        (".data", styp::DATA),
        (".reg", styp::REG),
    ] {
        c.sections.push(Section::with_data(name, flags, vec![1, 2]));
    }
    let mut empty = Section::new(".bss", styp::BSS);
    empty.size = 100;
    c.sections.push(empty);
    let names: Vec<_> = c.loadable_sections().map(|s| s.name).collect();
    assert_eq!(names, vec![".text", ".data", ".reg"]);
}

#[test]
fn writer_rejects_what_the_format_cannot_hold() {
    let mut c = sample_object();
    c.header.version = Version::V0;
    c.sections[0].relocs[0].symndx = 40_000;
    let e = coff::to_bytes(&c).unwrap_err();
    assert!(
        e.to_string().contains("does not fit COFF0's 16 bits"),
        "{e}"
    );

    let mut c = sample_object();
    c.header.version = Version::V1;
    c.sections[0].flags = styp::PADDED;
    assert!(coff::to_bytes(&c)
        .unwrap_err()
        .to_string()
        .contains("16-bit flags"));

    let mut c = sample_object();
    c.sections[1].size = 5; // but 3 data words
    assert!(coff::to_bytes(&c)
        .unwrap_err()
        .to_string()
        .contains("3 data words but s_size = 5"));

    let mut c = sample_object();
    c.symbols[4].name = "nul\0inside".into();
    assert!(coff::to_bytes(&c)
        .unwrap_err()
        .to_string()
        .contains("contains a NUL byte"));

    let mut c = sample_object();
    c.symbols[4].aux = vec![Aux::Raw([0; 18]); 256];
    assert!(coff::to_bytes(&c)
        .unwrap_err()
        .to_string()
        .contains("n_numaux holds 255"));
}

#[test]
fn coff0_coff1_and_big_endian_layouts() {
    // prog1.obj re-encoded in the other flavours; the expected bytes are worked out by hand
    // from ti.h's structs (COFF0: 20-byte file header, 40-byte section headers with 16-bit
    // counts/flags, 10-byte relocations).
    let p = format!(
        "{}/../tests/fixtures/golden/coff/prog1.obj",
        env!("CARGO_MANIFEST_DIR")
    );
    let c = coff::parse(&std::fs::read(p).unwrap()).unwrap();

    let mut v0 = c.clone();
    v0.header.version = Version::V0;
    let b = coff::to_bytes(&v0).unwrap();
    // 894 bytes as COFF2, less 2 (file header), 4 × 8 (section headers), 12 × 2 (relocs).
    assert_eq!(b.len(), 894 - 2 - 32 - 24);
    assert_eq!(&b[0..2], &[0x93, 0x00]); // the target ID is the magic
    assert_eq!(&b[20..28], b".text\0\0\0"); // first section header right after 20 bytes
    assert_eq!(&b[20 + 20..20 + 24], &(20u32 + 4 * 40).to_le_bytes()); // s_scnptr
    assert_eq!(&b[20 + 32..20 + 38], &[7, 0, 0, 0, 0x20, 0]); // nreloc u16, nlnno u16, flags u16
    let relptr = u32::from_le_bytes(b[20 + 24..20 + 28].try_into().unwrap()) as usize;
    // First .text relocation: vaddr 0, symndx 13 (i16), reserved 0, PARTMS8.
    assert_eq!(&b[relptr..relptr + 10], &[0, 0, 0, 0, 13, 0, 0, 0, 0x21, 0]);
    let back = coff::parse(&b).unwrap();
    assert_eq!(back.header.version, Version::V0);
    assert_eq!(back.sections, {
        let mut e = v0.clone();
        write::assign_layout(&mut e).unwrap();
        e.sections
    });

    let mut v1 = c.clone();
    v1.header.version = Version::V1;
    v1.header.byte_order = ByteOrder::Big;
    let b = coff::to_bytes(&v1).unwrap();
    assert_eq!(b.len(), 894 - 32);
    assert_eq!(&b[0..2], &[0x00, 0xC1]);
    assert_eq!(&b[18..22], &[0x01, 0x14, 0x00, 0x93]); // f_flags, f_target_id, big-endian
    assert_eq!(&b[22 + 16..22 + 20], &[0, 0, 0, 0x17]); // .text s_size
    let scnptr = u32::from_be_bytes(b[22 + 20..22 + 24].try_into().unwrap()) as usize;
    assert_eq!(&b[scnptr..scnptr + 4], &[0x00, 0x00, 0x70, 0x50]); // data stay little-endian
    let back = coff::parse(&b).unwrap();
    assert_eq!(back.header.byte_order, ByteOrder::Big);
    assert_eq!(back.sections[0].data, c.sections[0].data);
    assert_eq!(back.symbols.len(), c.symbols.len());
    assert_eq!(back.symbols[0].file_name(), Some("fake"));
    assert_eq!(back.symbols[12].section_aux(), c.symbols[12].section_aux());
}

#[test]
fn large_object_round_trips_and_dumps() {
    // 256k words, 20k symbols with long names, 40k relocations: reading, writing and the
    // objdump text stay linear (this would take minutes with per-relocation symbol searches).
    let mut c = Coff::new_object();
    let mut text = Section::with_data(".text", styp::TEXT, (0..1u32 << 18).collect());
    for i in 0..40_000u32 {
        text.relocs.push(Reloc {
            vaddr: i * 6,
            symndx: (i % 20_000) as i32,
            reserved: 0,
            kind: RelocType::PCR24,
        });
    }
    c.sections.push(text);
    for i in 0..20_000u32 {
        c.symbols.push(Symbol::new(
            format!("a_rather_long_label_{i}"),
            i * 13,
            1,
            StorageClass::C_LABEL,
        ));
    }
    let t = std::time::Instant::now();
    let bytes = coff::to_bytes(&c).unwrap();
    let back = coff::parse(&bytes).unwrap();
    let mut expected = c;
    write::assign_layout(&mut expected).unwrap();
    assert_eq!(back, expected);
    let dis = |w: u32, _a: u32| format!("{w:x}");
    let opts = c40_loader::objdump::Options {
        headers: true,
        syms: true,
        relocs: true,
        disasm: Some(&dis),
        lines: false,
    };
    let text = c40_loader::objdump::format(&back, "big.obj", &opts);
    assert!(text.contains("00000006 PCR24     a_rather_long_label_1\n"));
    assert!(text.contains("\n0000000d <a_rather_long_label_1>:\n"));
    eprintln!(
        "{} bytes, {} bytes of dump in {:?}",
        bytes.len(),
        text.len(),
        t.elapsed()
    );
}
