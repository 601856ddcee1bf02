//! Helpers shared by the linker tests: building COFF objects through the loader's model, and
//! reading the binutils dumps of the golden fixtures.
#![allow(dead_code)]

use c40_loader::coff::{styp, Coff, Reloc, RelocType, Section, StorageClass, Symbol, N_UNDEF};

pub fn manifest() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn golden(name: &str) -> std::path::PathBuf {
    manifest().join("../tests/fixtures/golden/coff").join(name)
}

pub fn golden_text(name: &str) -> String {
    std::fs::read_to_string(golden(name)).unwrap()
}

fn hex(s: &str) -> u32 {
    u32::from_str_radix(s.trim_start_matches("0x"), 16).unwrap_or_else(|_| panic!("not hex: {s:?}"))
}

/// A row of objdump's "Sections:" table.
#[derive(Debug)]
pub struct DumpSection {
    pub name: String,
    pub size: u32,
    pub vma: u32,
    pub lma: u32,
    pub attrs: Vec<String>,
}

pub fn dump_sections(text: &str) -> Vec<DumpSection> {
    let mut out = Vec::new();
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with("Sections:"))
        .skip(2);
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
            name: f[1].into(),
            size: hex(f[2]),
            vma: hex(f[3]),
            lma: hex(f[4]),
            attrs,
        });
    }
    out
}

/// A symbol of objdump's "SYMBOL TABLE:" (`[ 11](sec  1)(fl 0x00)(ty 0)(scl 3) (nx 1) 0x… name`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DumpSymbol {
    pub sec: i16,
    pub scl: u8,
    pub value: u32,
    pub name: String,
}

pub fn dump_symbols(text: &str) -> Vec<DumpSymbol> {
    let mut out = Vec::new();
    for l in text
        .lines()
        .skip_while(|l| !l.starts_with("SYMBOL TABLE:"))
        .skip(1)
    {
        if l.trim().is_empty() {
            break;
        }
        if !l.starts_with('[') {
            continue;
        }
        let field = |key: &str| -> String {
            let start = l.find(&format!("({key} ")).unwrap() + key.len() + 2;
            let end = start + l[start..].find(')').unwrap();
            l[start..end].trim().to_string()
        };
        let tail: Vec<&str> = l[l.find("(nx").unwrap()..].split_whitespace().collect();
        out.push(DumpSymbol {
            sec: field("sec").parse().unwrap(),
            scl: field("scl").parse().unwrap(),
            value: hex(tail[2]),
            name: tail[3].to_string(),
        });
    }
    out
}

/// "Contents of section X:" blocks of `objdump -s`, as words (bytes in file order are
/// little-endian words).
pub fn dump_contents(text: &str) -> Vec<(String, Vec<u32>)> {
    let mut out: Vec<(String, Vec<u32>)> = Vec::new();
    let mut in_contents = false;
    for l in text.lines() {
        if let Some(n) = l.strip_prefix("Contents of section ") {
            out.push((n.trim_end_matches(':').to_string(), Vec::new()));
            in_contents = true;
        } else if in_contents && l.starts_with(' ') && !l.trim().is_empty() {
            let hexpart = &l[..l.find("  ").unwrap_or(l.len())];
            let mut f = hexpart.split_whitespace();
            f.next();
            for g in f {
                if g.len() == 8 && g.chars().all(|c| c.is_ascii_hexdigit()) {
                    out.last_mut()
                        .unwrap()
                        .1
                        .push(u32::from_le_bytes(hex(g).to_be_bytes()));
                }
            }
        } else {
            in_contents = false;
        }
    }
    out
}

/// Builder of test objects through the loader's model.
pub struct Obj {
    pub c: Coff,
}

impl Obj {
    pub fn new(file: &str) -> Self {
        let mut c = Coff::new_object();
        c.symbols.push(Symbol::file_symbol(file));
        Obj { c }
    }
    /// Add a section (data = None: uninitialized of `size` words); returns its number.
    pub fn section(&mut self, name: &str, data: Option<Vec<u32>>, size: u32) -> i16 {
        let flags = match (name, &data) {
            (".text", _) => styp::TEXT,
            (_, Some(_)) => styp::DATA,
            (_, None) => styp::BSS,
        };
        let s = match data {
            Some(d) => Section::with_data(name, flags, d),
            None => {
                let mut s = Section::new(name, flags);
                s.size = size;
                s
            }
        };
        self.c.sections.push(s);
        let n = self.c.sections.len() as i16;
        let sym = Symbol::section_symbol(&self.c.sections[n as usize - 1], n);
        self.c.symbols.push(sym);
        n
    }
    pub fn global(&mut self, name: &str, sec: i16, value: u32) {
        self.c
            .symbols
            .push(Symbol::new(name, value, sec, StorageClass::C_EXT));
    }
    pub fn local(&mut self, name: &str, sec: i16, value: u32) {
        self.c
            .symbols
            .push(Symbol::new(name, value, sec, StorageClass::C_STAT));
    }
    /// An undefined reference; returns its symbol-table index.
    pub fn extern_ref(&mut self, name: &str) -> i32 {
        if let Some(i) = self.index_of(name) {
            return i;
        }
        self.c
            .symbols
            .push(Symbol::new(name, 0, N_UNDEF, StorageClass::C_EXT));
        self.index_of(name).unwrap()
    }
    pub fn index_of(&self, name: &str) -> Option<i32> {
        let idx = self.c.symbol_file_indices();
        self.c
            .symbols
            .iter()
            .zip(idx)
            .find(|(s, _)| s.name == name)
            .map(|(_, i)| i as i32)
    }
    pub fn reloc(&mut self, sec: i16, at: u32, symndx: i32, kind: RelocType) {
        self.c.sections[sec as usize - 1].relocs.push(Reloc {
            vaddr: at,
            symndx,
            reserved: 0,
            kind,
        });
        // keep the section aux's nreloc in step (as gas writes it)
        let n = self.c.sections[sec as usize - 1].relocs.len() as u16;
        let name = self.c.sections[sec as usize - 1].name.clone();
        for s in &mut self.c.symbols {
            if s.name == name {
                if let Some(c40_loader::coff::Aux::Section { nreloc, .. }) = s.aux.first_mut() {
                    *nreloc = n;
                }
            }
        }
    }
    pub fn bytes(&self) -> Vec<u8> {
        c40_loader::coff::to_bytes(&self.c).unwrap()
    }
}
