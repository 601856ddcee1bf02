//! Text dump of a TI COFF file for `c40emu objdump` (kept here, in a library, so the output
//! can be snapshot-tested without running the binary).
//!
//! The layout follows GNU objdump where that helps comparing with the binutils dumps in
//! `tests/fixtures/golden/coff/`, with two deliberate differences: sizes and addresses are
//! shown as the file stores them (in 32-bit words; bfd shows section-aux `scnlen` in bytes),
//! and symbols keep their file names (bfd shows the `.file` symbol under its aux name).

use crate::coff::{fflags, styp, Aux, ByteOrder, Coff, Reloc, Section, StorageClass};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Disassembler hook: `(word, word_address) -> text`.
pub type DisasmFn<'a> = &'a dyn Fn(u32, u32) -> String;

/// What to print.
#[derive(Clone, Copy, Default)]
pub struct Options<'a> {
    /// File header, optional header and section headers (`-h`).
    pub headers: bool,
    /// Symbol table (`-t`).
    pub syms: bool,
    /// Relocations per section (`-r`).
    pub relocs: bool,
    /// Disassembly of STYP_TEXT sections (`-d`), with this disassembler.
    pub disasm: Option<DisasmFn<'a>>,
    /// In the disassembly, `FILE:LINE` before the first word of each C line (`-l`; from
    /// the COFF line numbers, [`crate::coff::line_table`]).
    pub lines: bool,
}

/// bfd's target name for the flavour (binutils 2.40 calls the C4x COFF2 vector
/// `coff2-tic4x`; the big-endian-header vectors have `-beh`).
pub fn format_name(c: &Coff) -> String {
    let beh = if c.header.byte_order == ByteOrder::Big {
        "-beh"
    } else {
        ""
    };
    format!("coff{}{beh}-tic4x", c.header.version.number())
}

/// The whole dump. `file_name` is printed in the first line.
pub fn format(c: &Coff, file_name: &str, o: &Options) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "\n{file_name}:     file format {}\n", format_name(c));
    if o.headers {
        headers(&mut out, c);
    }
    if o.syms {
        symbols(&mut out, c);
    }
    if o.relocs {
        relocations(&mut out, c);
    }
    if let Some(d) = o.disasm {
        disassembly(&mut out, c, d, o.lines);
    }
    out
}

fn headers(out: &mut String, c: &Coff) {
    let h = &c.header;
    let order = match h.byte_order {
        ByteOrder::Little => "little-endian",
        ByteOrder::Big => "big-endian",
    };
    let _ = writeln!(
        out,
        "File header: TI COFF{} ({order} headers), target ID {:#06x}, timestamp {}, {} sections, {} symbol entries",
        h.version.number(),
        h.target_id,
        h.timestamp,
        c.sections.len(),
        c.symbol_entries()
    );
    let _ = writeln!(
        out,
        "flags {:#06x}: {}",
        h.flags,
        fflags::names(h.flags).join(" ")
    );
    match &c.optional {
        Some(a) => {
            let _ = writeln!(
                out,
                "Optional header: magic {:#06x}, vstamp {}",
                a.magic, a.vstamp
            );
            let _ = writeln!(out, "  entry      0x{:08x}", a.entry);
            for (n, v) in [("tsize", a.tsize), ("dsize", a.dsize), ("bsize", a.bsize)] {
                let _ = writeln!(out, "  {n}      {v} bytes ({} words)", v / 4);
            }
            let _ = writeln!(out, "  text_start 0x{:08x}", a.text_start);
            let _ = writeln!(out, "  data_start 0x{:08x}", a.data_start);
        }
        None => out.push_str("No optional header\n"),
    }
    out.push_str("\nSections (size in words, word addresses; file offsets in bytes):\n");
    out.push_str("Idx Name          Size      VMA       LMA       File off  Relocs Lines Flags\n");
    for (i, s) in c.sections.iter().enumerate() {
        let _ = write!(
            out,
            "{i:3} {:<13} {:08x}  {:08x}  {:08x}  {:08x}  {:6} {:5} {:08x} {}",
            s.name,
            s.size,
            s.vaddr,
            s.paddr,
            s.placement.data_ptr,
            s.relocs.len(),
            s.lines.len(),
            s.flags,
            styp::names(s.flags).join(" ")
        );
        if s.page != 0 {
            let _ = write!(out, " page {}", s.page);
        }
        out.push('\n');
    }
    out.push('\n');
}

fn symbols(out: &mut String, c: &Coff) {
    out.push_str("SYMBOL TABLE:\n");
    let idx = c.symbol_file_indices();
    for (s, i) in c.symbols.iter().zip(idx) {
        let _ = writeln!(
            out,
            "[{i:3}](sec {:2})(ty {:4x})(scl {:3} {:<9}) (nx {}) 0x{:08x} {}",
            s.section,
            s.typ,
            s.class.0,
            s.class.to_string(),
            s.aux.len(),
            s.value,
            s.name
        );
        for a in &s.aux {
            match a {
                Aux::Section {
                    scnlen,
                    nreloc,
                    nlnno,
                    rest,
                } => {
                    let _ = write!(
                        out,
                        "AUX scnlen {scnlen:#x} words nreloc {nreloc} nlnno {nlnno}"
                    );
                    if rest.iter().any(|&b| b != 0) {
                        let _ = write!(out, " rest {}", hex(rest));
                    }
                    out.push('\n');
                }
                Aux::File { name } => {
                    let _ = writeln!(out, "AUX file {name}");
                }
                Aux::Raw(b) => {
                    let _ = writeln!(out, "AUX raw {}", hex(b));
                }
            }
        }
    }
    out.push('\n');
}

fn hex(b: &[u8]) -> String {
    b.iter()
        .map(|x| format!("{x:02x}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `r_symndx` → symbol, precomputed (a linear search per relocation would make large files
/// quadratic).
struct SymIndex<'c> {
    by_entry: std::collections::HashMap<u32, &'c str>,
}

impl<'c> SymIndex<'c> {
    fn new(c: &'c Coff) -> Self {
        let by_entry = c
            .symbol_file_indices()
            .into_iter()
            .zip(c.symbols.iter().map(|s| s.name.as_str()))
            .collect();
        SymIndex { by_entry }
    }

    /// Name of the symbol a relocation refers to.
    fn target(&self, symndx: i32) -> String {
        if symndx == -1 {
            return "(containing section)".to_string();
        }
        match u32::try_from(symndx)
            .ok()
            .and_then(|i| self.by_entry.get(&i))
        {
            Some(n) => n.to_string(),
            None => format!("<bad symbol index {symndx}>"),
        }
    }
}

fn relocations(out: &mut String, c: &Coff) {
    let syms = SymIndex::new(c);
    for s in c.sections.iter().filter(|s| !s.relocs.is_empty()) {
        let _ = writeln!(out, "RELOCATION RECORDS FOR [{}]:", s.name);
        out.push_str("VADDR    TYPE      VALUE\n");
        for r in &s.relocs {
            let _ = write!(
                out,
                "{:08x} {:<9} {}",
                r.vaddr,
                r.kind.to_string(),
                syms.target(r.symndx)
            );
            if r.reserved != 0 {
                let _ = write!(out, " (r_reserved {:#06x})", r.reserved);
            }
            out.push('\n');
        }
        out.push('\n');
    }
}

/// Labels of section number `scnum` by address: every symbol of the section but section
/// symbols and debugging entries, in symbol-table order.
fn labels<'c>(c: &'c Coff, scnum: i16, s: &Section) -> BTreeMap<u32, Vec<&'c str>> {
    let mut m: BTreeMap<u32, Vec<&str>> = BTreeMap::new();
    for y in &c.symbols {
        if y.section == scnum
            && y.class != StorageClass::C_FILE
            && y.class != StorageClass::C_FCN
            && y.class != StorageClass::C_BLOCK
            && !(y.name == s.name && y.section_aux().is_some())
        {
            m.entry(y.value).or_default().push(&y.name);
        }
    }
    m
}

fn disassembly(out: &mut String, c: &Coff, d: DisasmFn<'_>, with_lines: bool) {
    let syms = SymIndex::new(c);
    let clines: BTreeMap<u32, (String, u32)> = if with_lines {
        crate::coff::line_table(c).into_iter().map(|l| (l.addr, (l.file, l.line))).collect()
    } else {
        BTreeMap::new()
    };
    for (i, s) in c.sections.iter().enumerate() {
        if !s.is_text() || s.data.is_empty() {
            continue;
        }
        let scnum = (i + 1) as i16;
        let labels = labels(c, scnum, s);
        let mut relocs: BTreeMap<u32, Vec<&Reloc>> = BTreeMap::new();
        for r in &s.relocs {
            relocs.entry(r.vaddr).or_default().push(r);
        }
        let _ = writeln!(out, "Disassembly of section {}:", s.name);
        for (k, &w) in s.data.iter().enumerate() {
            let addr = s.vaddr.wrapping_add(k as u32);
            for l in labels.get(&addr).into_iter().flatten() {
                let _ = writeln!(out, "\n{addr:08x} <{l}>:");
            }
            if let Some((f, l)) = clines.get(&addr) {
                let _ = writeln!(out, "{f}:{l}");
            }
            let _ = writeln!(out, "{addr:08x}:  {w:08x}  {}", d(w, addr));
            for r in relocs.get(&addr).into_iter().flatten() {
                let _ = writeln!(
                    out,
                    "                    {:08x}: {} {}",
                    r.vaddr,
                    r.kind,
                    syms.target(r.symndx)
                );
            }
        }
        out.push('\n');
    }
}
