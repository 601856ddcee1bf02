//! Final addresses: where each input section and common block went, the output's global
//! symbols, the linker-defined symbols (`.text`, `etext`, `cinit`, `__STACK_SIZE`, ...) and
//! the entry point (TI C54x assembly language tools guide §7.14.4–7.14.5, SPRU513 "Symbols
//! Automatically Defined by the Linker"; the rules are in the module doc of [`super`]).

use super::contents::SymFinal;
use super::diag::Diagnostic;
use super::resolve::Obj;
use super::sections::{OSec, Src};
use super::{cmdfile, AutoInit, Global, LinkOptions};
use c40_loader::coff::N_ABS;
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// Where each input section and common block went.
pub(super) type PieceOf = HashMap<(usize, usize), (usize, u64)>;

/// Output section index and run address of each input piece (`(object, section)`) and of
/// each common block.
pub(super) fn piece_addresses(osecs: &[OSec]) -> (PieceOf, BTreeMap<String, (usize, u64)>) {
    // piece_of[(obj, sec)] = (output index, run address of the piece)
    let mut piece_of: HashMap<(usize, usize), (usize, u64)> = HashMap::new();
    let mut common_addr: BTreeMap<String, (usize, u64)> = BTreeMap::new();
    for (i, os) in osecs.iter().enumerate() {
        for p in &os.pieces {
            match p.src {
                Src::Input(oi, si) => {
                    piece_of.insert((oi, si), (i, os.run + p.offset));
                }
                Src::Common => {
                    common_addr.insert(p.section.clone(), (i, os.run + p.offset));
                }
                Src::Zero { .. } => {}
            }
        }
    }
    (piece_of, common_addr)
}

/// The globals defined by the inputs, in order of definition, then the commons.
pub(super) fn globals(
    objs: &[Obj],
    defs: &HashMap<String, (usize, usize)>,
    def_order: Vec<String>,
    common_addr: BTreeMap<String, (usize, u64)>,
    sym_final: &SymFinal,
    errors: &mut Vec<Diagnostic>,
) -> Vec<Global> {
    let mut globals: Vec<Global> = Vec::new();
    for name in &def_order {
        let Some(&(oi, si)) = defs.get(name) else {
            continue;
        };
        let s = &objs[oi].coff.symbols[si];
        match sym_final(oi, s) {
            Some((v, sec)) => globals.push(Global {
                name: name.clone(),
                value: v,
                section: sec,
                origin: objs[oi].name.clone(),
            }),
            None => errors.push(Diagnostic::in_file(
                objs[oi].name.clone(),
                format!(
                    "symbol `{name}` is in section number {}, which the file does not have",
                    s.section
                ),
            )),
        }
    }
    for (n, &(i, a)) in &common_addr {
        globals.push(Global {
            name: n.clone(),
            value: a as u32,
            section: i as i16 + 1,
            origin: "*COMMON*".into(),
        });
    }
    globals
}

/// The linker-defined symbols, unless an input defines the name.
pub(super) fn linker_symbols(
    osecs: &[OSec],
    defs: &HashMap<String, (usize, usize)>,
    commons: &BTreeMap<String, u32>,
    opts: &LinkOptions,
    cinit_sec: Option<usize>,
    stack_sec: Option<usize>,
    heap_sec: Option<usize>,
) -> Vec<Global> {
    let osec_index = |n: &str| osecs.iter().position(|x| x.name == n);
    // Linker-defined symbols, unless an input defines the name.
    let mut linker_syms: Vec<Global> = Vec::new();
    {
        let mut def = |name: &str, value: u64, section: i16| {
            if !defs.contains_key(name) && !commons.contains_key(name) {
                linker_syms.push(Global {
                    name: name.into(),
                    value: value as u32,
                    section,
                    origin: "*linker*".into(),
                });
            }
        };
        for (start, endsym, sec) in [
            (".text", "etext", ".text"),
            (".data", "edata", ".data"),
            (".bss", "end", ".bss"),
        ] {
            match osec_index(sec) {
                Some(i) => {
                    def(start, osecs[i].run, i as i16 + 1);
                    def(endsym, osecs[i].run + osecs[i].size, i as i16 + 1);
                }
                None => {
                    def(start, 0, N_ABS);
                    def(endsym, 0, N_ABS);
                }
            }
        }
        if opts.autoinit != AutoInit::None {
            match (opts.autoinit, cinit_sec.and_then(|_| osec_index(".cinit"))) {
                (AutoInit::Rom, Some(i)) => def("cinit", osecs[i].run, i as i16 + 1),
                _ => def("cinit", 0xFFFF_FFFF, N_ABS),
            }
        }
        if stack_sec.is_some() {
            if let Some(i) = osec_index(".stack") {
                def("__STACK_SIZE", osecs[i].size, N_ABS);
            }
        }
        if heap_sec.is_some() {
            if let Some(i) = osec_index(".sysmem") {
                def("__SYSMEM_SIZE", osecs[i].size, N_ABS);
            }
        }
    }
    linker_syms
}

/// The entry point and the symbol that gave it.
pub(super) fn entry_point(
    osecs: &[OSec],
    undef: &BTreeSet<String>,
    opts: &LinkOptions,
    lookup: &dyn Fn(&str) -> Option<u32>,
    errors: &mut Vec<Diagnostic>,
) -> (u32, Option<String>) {
    let osec_index = |n: &str| osecs.iter().position(|x| x.name == n);
    // Entry point.
    let (entry, entry_symbol) = match &opts.entry {
        Some(e) => match cmdfile::parse_number(e) {
            Some(v) => (v as u32, None),
            None => match lookup(e) {
                Some(v) => (v, Some(e.clone())),
                None => {
                    if !undef.contains(e) {
                        errors.push(Diagnostic::at_opt(
                            opts.entry_loc.as_ref(),
                            format!("entry point symbol `{e}` is not defined"),
                        ));
                    }
                    (0, None)
                }
            },
        },
        None => {
            let ci = if opts.autoinit != AutoInit::None {
                lookup("_c_int00")
            } else {
                None
            };
            match ci {
                Some(v) => (v, Some("_c_int00".to_string())),
                None => (osec_index(".text").map_or(0, |i| osecs[i].run as u32), None),
            }
        }
    };
    (entry, entry_symbol)
}
