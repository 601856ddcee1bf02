//! TI COFF (versions 0, 1 and 2) for the TMS320C3x/C4x (target ID 0x0093).
//!
//! The C4x is word-addressed: section sizes, addresses, symbol values and relocation
//! addresses count 32-bit words, while file offsets count bytes (binutils `coff/tic4x.h`:
//! OCTETS_PER_BYTE_POWER 2). Raw data are little-endian words.
//!
//! - [`read`]: bytes → [`Coff`] (never panics; every count is bounded by the file size).
//! - [`write`](mod@write): [`Coff`] → bytes, and [`write::write_file_atomic`].
//!
//! File layout written (the layout bfd uses, TI COFF appendix figure "COFF file structure"):
//! file header, optional header, section headers, raw data of each section, relocations of
//! each section, line numbers of each section, symbol table, string table.

pub mod header;
pub mod layout;
pub mod lines;
pub mod name;
pub mod read;
pub mod reloc;
pub mod section;
pub mod symbol;
pub mod tags;
pub mod write;

pub use lines::{aux_lnno, line_table, lnno_aux, CLine};
pub use header::{fflags, ByteOrder, FileHeader, OptionalHeader, Version, TARGET_ID_C4X};
pub use read::{parse, ReadError};
pub use reloc::{Reloc, RelocType};
pub use section::{styp, LineNumber, Placement, Section};
pub use symbol::{Aux, StorageClass, Symbol, N_ABS, N_DEBUG, N_UNDEF};
pub use layout::{layout, Layout, Step};
pub use tags::{struct_fields, Field};
pub use write::{to_bytes, write_file_atomic, WriteError};

/// A whole TI COFF file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Coff {
    pub header: FileHeader,
    /// Present in executables (f_opthdr = 28), usually absent in objects.
    pub optional: Option<OptionalHeader>,
    pub sections: Vec<Section>,
    /// Symbols in file order, each with its aux entries.
    pub symbols: Vec<Symbol>,
}

impl Coff {
    /// An empty COFF2 relocatable object.
    pub fn new_object() -> Self {
        Coff {
            header: FileHeader::object(),
            optional: None,
            sections: Vec::new(),
            symbols: Vec::new(),
        }
    }

    /// An empty COFF2 executable with the given entry point. Add the sections, then call
    /// [`Coff::finish_executable`] to fill the optional header's sizes and starts.
    pub fn new_executable(entry: u32) -> Self {
        Coff {
            header: FileHeader::executable(),
            optional: Some(OptionalHeader::for_sections(&[], entry)),
            sections: Vec::new(),
            symbols: Vec::new(),
        }
    }

    /// Recompute the optional header from the sections (as bfd's linker does), keeping the
    /// entry point and version stamp.
    pub fn finish_executable(&mut self) {
        let (entry, vstamp) = self
            .optional
            .as_ref()
            .map_or((0, 0), |o| (o.entry, o.vstamp));
        let mut o = OptionalHeader::for_sections(&self.sections, entry);
        o.vstamp = vstamp;
        self.optional = Some(o);
    }

    /// Entry point (word address) from the optional header.
    pub fn entry(&self) -> Option<u32> {
        self.optional.as_ref().map(|o| o.entry)
    }

    /// The file's symbol-table index of each symbol (aux entries count, as in `r_symndx`).
    pub fn symbol_file_indices(&self) -> Vec<u32> {
        let mut next = 0u32;
        self.symbols
            .iter()
            .map(|s| {
                let i = next;
                next = next.saturating_add(s.entries() as u32);
                i
            })
            .collect()
    }

    /// The symbol at file symbol-table index `index` (`r_symndx`), if an entry (not an aux
    /// entry) starts there. A linear search: for many look-ups build a map from
    /// [`Coff::symbol_file_indices`].
    pub fn symbol_at_index(&self, index: i64) -> Option<&Symbol> {
        let mut next = 0i64;
        for s in &self.symbols {
            if next == index {
                return Some(s);
            }
            if next > index {
                return None;
            }
            next += s.entries() as i64;
        }
        None
    }

    /// Total number of symbol-table entries (`f_nsyms`).
    pub fn symbol_entries(&self) -> usize {
        self.symbols.iter().map(Symbol::entries).sum()
    }

    /// The section with 1-based section number `scnum`.
    pub fn section_by_number(&self, scnum: i16) -> Option<&Section> {
        if scnum <= 0 {
            return None;
        }
        self.sections.get(scnum as usize - 1)
    }

    /// Sections a loader copies to target memory, with their load address (`s_paddr`) and
    /// words: DSECT, NOLOAD, COPY and BSS sections and sections without raw data are skipped
    /// (see [`Section::is_loadable`]).
    pub fn loadable_sections(&self) -> impl Iterator<Item = LoadSegment<'_>> {
        self.sections
            .iter()
            .filter(|s| s.is_loadable())
            .map(|s| LoadSegment {
                name: &s.name,
                load_addr: s.paddr,
                run_addr: s.vaddr,
                words: &s.data,
            })
    }

    /// Set every [`Placement`] and `header.symptr` to zero (compare models by content only).
    pub fn clear_placement(&mut self) {
        self.header.symptr = 0;
        for s in &mut self.sections {
            s.placement = Placement::default();
        }
    }
}

/// One section to load: its words go to consecutive word addresses from `load_addr`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LoadSegment<'a> {
    pub name: &'a str,
    /// `s_paddr`, where the loader puts the words (TI: load address).
    pub load_addr: u32,
    /// `s_vaddr`, the run address; equal to `load_addr` unless the link asked for separate
    /// load/run addresses (then the program copies the section itself).
    pub run_addr: u32,
    pub words: &'a [u32],
}
