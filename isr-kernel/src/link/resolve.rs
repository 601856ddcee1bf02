//! Symbol resolution: loading objects, searching libraries where they appear (and again with
//! `-x`), global definitions, references, commons and undefined symbols (the rules and their
//! sources are in the module doc of [`super`]: "Symbols", "Libraries", TI's `-x`).

use super::archive::Archive;
use super::cmdfile;
use super::diag::Diagnostic;
use super::{AutoInit, Input, LinkOptions};
use c40_loader::coff::{self, Coff, StorageClass, Symbol, N_ABS, N_UNDEF};
use std::collections::{BTreeMap, BTreeSet, HashMap};

/// One object in the link.
pub(super) struct Obj {
    pub(super) name: String,
    /// Names an input list may match: the file name and, for a library member, the member.
    pub(super) match_names: Vec<String>,
    pub(super) coff: Coff,
}

/// The symbols the linker itself can define (see the module doc).
fn linker_symbol_names(opts: &LinkOptions) -> Vec<&'static str> {
    let mut v = vec![".text", ".data", ".bss", "etext", "edata", "end"];
    if opts.autoinit != AutoInit::None {
        v.push("cinit");
    }
    if opts.autoinit != AutoInit::None || opts.stack.is_some() {
        v.push("__STACK_SIZE");
    }
    v.push("__SYSMEM_SIZE");
    v
}

fn is_global_def(s: &Symbol) -> bool {
    s.class == StorageClass::C_EXT && s.section != N_UNDEF && s.section >= N_ABS
}
pub(super) fn is_global_ref(s: &Symbol) -> bool {
    s.class == StorageClass::C_EXT && s.section == N_UNDEF
}

pub(super) struct Linker {
    pub(super) objs: Vec<Obj>,
    /// Global definitions: name → (object, symbol index in its list).
    pub(super) defs: HashMap<String, (usize, usize)>,
    pub(super) def_order: Vec<String>,
    /// Common blocks not (yet) defined: name → size.
    pub(super) commons: BTreeMap<String, u32>,
    pub(super) undef: BTreeSet<String>,
    pub(super) errors: Vec<Diagnostic>,
    pub(super) warnings: Vec<Diagnostic>,
    pub(super) provided: Vec<&'static str>,
}

impl Linker {
    fn add_object(&mut self, name: String, match_names: Vec<String>, coff: Coff) {
        let oi = self.objs.len();
        // Objects made in memory (not read from a file) could disagree with themselves.
        for s in &coff.sections {
            if !s.data.is_empty() && s.data.len() as u64 != s.size as u64 {
                self.errors.push(Diagnostic::in_file(
                    name.clone(),
                    format!(
                        "section `{}` has {} data words but size {}",
                        s.name,
                        s.data.len(),
                        s.size
                    ),
                ));
            }
        }
        for (si, s) in coff.symbols.iter().enumerate() {
            if is_global_def(s) {
                if let Some(&(po, _)) = self.defs.get(&s.name) {
                    let prev = &self.objs.get(po).map_or(name.as_str(), |o| o.name.as_str());
                    self.errors.push(Diagnostic::in_file(
                        name.clone(),
                        format!(
                            "symbol `{}` is defined more than once: in {} and in {}",
                            s.name, prev, name
                        ),
                    ));
                    continue;
                }
                self.defs.insert(s.name.clone(), (oi, si));
                self.def_order.push(s.name.clone());
                self.undef.remove(&s.name);
                self.commons.remove(&s.name);
            }
        }
        for s in &coff.symbols {
            if is_global_ref(s) && !self.defs.contains_key(&s.name) {
                if s.value > 0 {
                    let c = self.commons.entry(s.name.clone()).or_insert(0);
                    *c = (*c).max(s.value);
                    self.undef.remove(&s.name);
                } else if !self.commons.contains_key(&s.name)
                    && !self.provided.contains(&s.name.as_str())
                {
                    self.undef.insert(s.name.clone());
                }
            }
        }
        self.objs.push(Obj {
            name,
            match_names,
            coff,
        });
    }

    /// Search one library (see the module doc); returns how many members it loaded.
    fn search(&mut self, lib_name: &str, lib: &Archive, loaded: &mut BTreeSet<usize>) -> usize {
        let mut n = 0;
        loop {
            let pick = lib
                .index
                .iter()
                .find(|(s, m)| self.undef.contains(s) && !loaded.contains(m))
                .map(|(_, m)| *m);
            let Some(m) = pick else { return n };
            loaded.insert(m);
            let Some(member) = lib.members.get(m) else {
                continue;
            };
            let full = format!("{lib_name}({})", member.name);
            match coff::parse(&member.data) {
                Ok(c) => {
                    self.add_object(full, vec![member.name.clone()], c);
                    n += 1;
                }
                Err(e) => self.errors.push(Diagnostic::in_file(
                    full,
                    format!("not a valid COFF object: {e}"),
                )),
            }
        }
    }
}

/// A [`Linker`] with every input loaded: the entry symbol and `-u` symbols are references,
/// libraries are searched where they appear, and again with `-x`.
pub(super) fn load(inputs: &[Input], opts: &LinkOptions) -> Linker {
    let mut l = Linker {
        objs: Vec::new(),
        defs: HashMap::new(),
        def_order: Vec::new(),
        commons: BTreeMap::new(),
        undef: BTreeSet::new(),
        errors: Vec::new(),
        warnings: Vec::new(),
        provided: linker_symbol_names(opts),
    };
    // The entry symbol and -u symbols are references that libraries can resolve.
    if let Some(e) = &opts.entry {
        if cmdfile::parse_number(e).is_none() && !l.provided.contains(&e.as_str()) {
            l.undef.insert(e.clone());
        }
    }
    for u in &opts.undefine {
        l.undef.insert(u.clone());
    }

    // 1. Load objects; search libraries where they appear; -x: reread.
    let mut libs: Vec<(&str, &Archive, BTreeSet<usize>)> = Vec::new();
    for inp in inputs {
        match inp {
            Input::Object { name, coff } => {
                let base = name.rsplit(['/', '\\']).next().unwrap_or(name).to_string();
                l.add_object(name.clone(), vec![base], coff.clone());
            }
            Input::Library { name, archive } => {
                let mut loaded = BTreeSet::new();
                l.search(name, archive, &mut loaded);
                libs.push((name.as_str(), archive, loaded));
            }
        }
    }
    if opts.reread {
        loop {
            let mut n = 0;
            for (name, lib, loaded) in libs.iter_mut() {
                n += l.search(name, lib, loaded);
            }
            if n == 0 {
                break;
            }
        }
    }
    l
}

/// Report each undefined symbol with the places that refer to it.
pub(super) fn report_undefined(
    objs: &[Obj],
    undef: &BTreeSet<String>,
    opts: &LinkOptions,
    errors: &mut Vec<Diagnostic>,
) {
    // Undefined symbols: each with the places that refer to it.
    for name in undef {
        if opts.entry.as_deref() == Some(name.as_str())
            && !objs
                .iter()
                .any(|o| o.coff.symbols.iter().any(|s| &s.name == name))
        {
            errors.push(Diagnostic::at_opt(
                opts.entry_loc.as_ref(),
                format!("entry point symbol `{name}` is not defined"),
            ));
            continue;
        }
        let mut places = Vec::new();
        for o in objs {
            let idx = o.coff.symbol_file_indices();
            let mine: BTreeSet<i64> = o
                .coff
                .symbols
                .iter()
                .zip(&idx)
                .filter(|(s, _)| &s.name == name && is_global_ref(s))
                .map(|(_, &i)| i as i64)
                .collect();
            if mine.is_empty() {
                continue;
            }
            let mut any = false;
            for s in &o.coff.sections {
                for r in &s.relocs {
                    if mine.contains(&(r.symndx as i64)) {
                        places.push(format!(
                            "{}({}+{:#x})",
                            o.name,
                            s.name,
                            r.vaddr.wrapping_sub(s.vaddr)
                        ));
                        any = true;
                    }
                }
            }
            if !any {
                places.push(o.name.clone());
            }
        }
        let what = if places.is_empty() {
            "named by -u".to_string()
        } else {
            format!("referenced in {}", places.join(", "))
        };
        let msg = format!("undefined symbol `{name}`, {what}");
        errors.push(
            match objs
                .iter()
                .find(|o| places.first().is_some_and(|p| p.starts_with(&o.name)))
            {
                Some(o) => Diagnostic::in_file(o.name.clone(), msg),
                None => Diagnostic::error(msg),
            },
        );
    }
}
