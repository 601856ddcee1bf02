//! Output sections and their pieces: which input sections each SECTIONS entry takes, the
//! same-named output sections for unlisted input sections, the pieces the linker adds
//! (commons, the `.cinit` terminator, `.stack`/`.sysmem` reservations), then each output
//! section's size, alignment and STYP flags (the rules and their sources are in the module
//! doc of [`super`]: "Sections", "Uninitialized", "Autoinitialization").

use super::cmdfile::{SecType, SectionSpec};
use super::diag::Diagnostic;
use super::layout;
use super::resolve::Obj;
use super::{AutoInit, LinkOptions, DEFAULT_STACK, MAX_INITIALIZED_WORDS};
use c40_loader::coff::styp;
use std::collections::BTreeMap;

#[derive(Clone, Copy)]
pub(super) enum Src {
    /// (object, section index)
    Input(usize, usize),
    /// Words the linker adds (`initialized` = filled with data).
    Zero {
        initialized: bool,
    },
    Common,
}

pub(super) struct PieceB {
    pub(super) src: Src,
    pub(super) file: String,
    pub(super) section: String,
    pub(super) offset: u64,
    pub(super) size: u64,
    pub(super) align: u64,
    pub(super) initialized: bool,
}

pub(super) struct OSec {
    pub(super) name: String,
    pub(super) spec: Option<usize>,
    pub(super) pieces: Vec<PieceB>,
    pub(super) size: u64,
    pub(super) align: u64,
    pub(super) flags: u32,
    pub(super) has_data: bool,
    pub(super) load: u64,
    pub(super) run: u64,
    pub(super) memory: Option<String>,
    pub(super) run_memory: Option<String>,
}

fn file_matches(obj: &Obj, pat: &str) -> bool {
    let base = |s: &str| {
        s.rsplit(['/', '\\'])
            .next()
            .unwrap_or(s)
            .to_ascii_lowercase()
    };
    let p = base(pat);
    obj.name.eq_ignore_ascii_case(pat) || obj.match_names.iter().any(|n| base(n) == p)
}

fn new_osec(name: &str, spec: Option<usize>) -> OSec {
    OSec {
        name: name.to_string(),
        spec,
        pieces: Vec::new(),
        size: 0,
        align: 1,
        flags: 0,
        has_data: false,
        load: 0,
        run: 0,
        memory: None,
        run_memory: None,
    }
}

/// The output sections with their pieces, sized and flagged, and the indices of `.cinit`
/// (when it got the terminator), `.stack` and `.sysmem` (when reserved).
#[allow(clippy::type_complexity)]
pub(super) fn build(
    objs: &[Obj],
    commons: &BTreeMap<String, u32>,
    opts: &LinkOptions,
    warnings: &mut Vec<Diagnostic>,
    errors: &mut Vec<Diagnostic>,
) -> (Vec<OSec>, Option<usize>, Option<usize>, Option<usize>) {
    let mut osecs = claim(objs, opts, warnings);
    add_commons(&mut osecs, commons, opts);
    let cinit_sec = add_cinit_terminator(&mut osecs, opts);
    let stack_sec = reserve(
        &mut osecs,
        opts,
        ".stack",
        opts.stack,
        opts.autoinit != AutoInit::None || opts.stack.is_some(),
    );
    let heap_sec = reserve(&mut osecs, opts, ".sysmem", opts.heap, opts.heap.is_some());
    // Drop listed output sections that received nothing.
    osecs.retain(|x| !x.pieces.is_empty());

    size_and_flag(&mut osecs, objs, opts, errors);
    (osecs, cinit_sec, stack_sec, heap_sec)
}

/// The index of output section `name`, appended (with its SECTIONS entry, if any) when
/// there is none yet.
fn find_or_make(osecs: &mut Vec<OSec>, opts: &LinkOptions, name: &str) -> usize {
    if let Some(i) = osecs.iter().position(|x| x.name == name) {
        return i;
    }
    let spec = opts.sections.iter().position(|s| s.name == name);
    osecs.push(new_osec(name, spec));
    osecs.len() - 1
}

/// A piece of `size` words the linker adds to section `name` (`initialized`: zero words
/// in the output's data).
fn zero(name: &str, size: u64, initialized: bool) -> PieceB {
    PieceB {
        src: Src::Zero { initialized },
        file: "*linker*".into(),
        section: name.into(),
        offset: 0,
        size,
        align: 1,
        initialized,
    }
}

/// Commons at the end of .bss.
fn add_commons(osecs: &mut Vec<OSec>, commons: &BTreeMap<String, u32>, opts: &LinkOptions) {
    if !commons.is_empty() {
        let bi = find_or_make(osecs, opts, ".bss");
        for (n, sz) in commons {
            osecs[bi].pieces.push(PieceB {
                src: Src::Common,
                file: "*COMMON*".into(),
                section: n.clone(),
                offset: 0,
                size: *sz as u64,
                align: 1,
                initialized: false,
            });
        }
    }
}

/// The .cinit terminator (with `-c`/`-cr` and a non-empty `.cinit`); the index of `.cinit`
/// when it got one.
fn add_cinit_terminator(osecs: &mut [OSec], opts: &LinkOptions) -> Option<usize> {
    let mut cinit_sec = None;
    if opts.autoinit != AutoInit::None {
        if let Some(ci) = osecs
            .iter()
            .position(|x| x.name == ".cinit" && !x.pieces.is_empty())
        {
            osecs[ci].pieces.push(zero("terminator", 1, true));
            cinit_sec = Some(ci);
        }
    }
    cinit_sec
}

/// .stack / .sysmem minimum sizes: `name` grown to `want` words (default
/// `DEFAULT_STACK`) when it has input pieces or `force`; its index then.
fn reserve(
    osecs: &mut Vec<OSec>,
    opts: &LinkOptions,
    name: &str,
    want: Option<u32>,
    force: bool,
) -> Option<usize> {
    let exists = osecs
        .iter()
        .position(|x| x.name == name && !x.pieces.is_empty());
    if exists.is_none() && !force {
        return None;
    }
    let i = find_or_make(osecs, opts, name);
    let have: u64 = osecs[i].pieces.iter().map(|p| p.size).sum();
    let want = want.unwrap_or(DEFAULT_STACK) as u64;
    if have < want {
        osecs[i].pieces.push(zero("reserved", want - have, false));
    }
    Some(i)
}

/// Input sections to output sections: each SECTIONS entry in order, then the unclaimed input
/// sections to same-named output sections.
fn claim(objs: &[Obj], opts: &LinkOptions, warnings: &mut Vec<Diagnostic>) -> Vec<OSec> {
    // 2. Output sections and their pieces.
    let mut claimed: Vec<Vec<bool>> = objs
        .iter()
        .map(|o| vec![false; o.coff.sections.len()])
        .collect();
    let mut osecs: Vec<OSec> = Vec::new();
    for (spi, sp) in opts.sections.iter().enumerate() {
        osecs.push(sections_entry(objs, spi, sp, &mut claimed, warnings));
    }
    claim_rest(objs, &mut claimed, &mut osecs);
    osecs
}

/// Input section `si` of object `oi` as a piece of an output section.
fn input_piece(objs: &[Obj], oi: usize, si: usize) -> PieceB {
    let o = &objs[oi];
    let s = &o.coff.sections[si];
    PieceB {
        src: Src::Input(oi, si),
        file: o.name.clone(),
        section: s.name.clone(),
        offset: 0,
        size: s.size as u64,
        align: s.alignment() as u64,
        initialized: !s.data.is_empty() && !s.is_bss(),
    }
}

/// The output section of SECTIONS entry `spi`: the unclaimed input sections it names (or,
/// without an input list, those of its name); a warning for a named file that is no input.
fn sections_entry(
    objs: &[Obj],
    spi: usize,
    sp: &SectionSpec,
    claimed: &mut [Vec<bool>],
    warnings: &mut Vec<Diagnostic>,
) -> OSec {
    let mut os = new_osec(&sp.name, Some(spi));
    if sp.takes_same_named() {
        for (oi, o) in objs.iter().enumerate() {
            for (si, s) in o.coff.sections.iter().enumerate() {
                if s.name == sp.name && !claimed[oi][si] {
                    claimed[oi][si] = true;
                    os.pieces.push(input_piece(objs, oi, si));
                }
            }
        }
    } else {
        for is in sp.inputs.iter().flatten() {
            let mut matched_file = false;
            for (oi, o) in objs.iter().enumerate() {
                if let Some(f) = &is.file {
                    if !file_matches(o, f) {
                        continue;
                    }
                }
                matched_file = true;
                for (si, s) in o.coff.sections.iter().enumerate() {
                    let want = is
                        .sections
                        .as_ref()
                        .is_none_or(|v| v.iter().any(|n| n == &s.name));
                    if want && !claimed[oi][si] {
                        claimed[oi][si] = true;
                        os.pieces.push(input_piece(objs, oi, si));
                    }
                }
            }
            if !matched_file {
                if let Some(f) = &is.file {
                    warnings.push(
                        Diagnostic::at(
                            &is.loc,
                            format!("no input file `{f}` for output section `{}`", sp.name),
                        )
                        .warning(),
                    );
                }
            }
        }
    }
    os
}

/// The input sections no SECTIONS entry claimed, each to the output section of its name
/// (appended when there is none).
fn claim_rest(objs: &[Obj], claimed: &mut [Vec<bool>], osecs: &mut Vec<OSec>) {
    for (oi, o) in objs.iter().enumerate() {
        for (si, s) in o.coff.sections.iter().enumerate() {
            if claimed[oi][si] {
                continue;
            }
            claimed[oi][si] = true;
            let p = input_piece(objs, oi, si);
            match osecs.iter_mut().find(|x| x.name == s.name) {
                Some(x) => x.pieces.push(p),
                None => {
                    let mut x = new_osec(&s.name, None);
                    x.pieces.push(p);
                    osecs.push(x);
                }
            }
        }
    }
}

/// Offsets of the pieces, each output section's size, alignment and flags.
fn size_and_flag(osecs: &mut [OSec], objs: &[Obj], opts: &LinkOptions, errors: &mut Vec<Diagnostic>) {
    // Sizes, alignment, flags.
    for os in osecs {
        let spec = os.spec.map(|i| &opts.sections[i]);
        let mut off = 0u64;
        let mut align = spec.and_then(|s| s.align).unwrap_or(1) as u64;
        let mut text = false;
        for p in &mut os.pieces {
            off = layout::align_up(off, p.align);
            p.offset = off;
            off += p.size;
            align = align.max(p.align);
            if p.initialized {
                os.has_data = true;
            }
            if let Src::Input(oi, si) = p.src {
                text |= objs[oi].coff.sections[si].is_text();
            }
        }
        os.size = off;
        os.align = align;
        if off > u32::MAX as u64 {
            errors.push(Diagnostic::error(format!(
                "output section `{}` is {off:#x} words, more than 2^32",
                os.name
            )));
        } else if os.has_data && off > MAX_INITIALIZED_WORDS {
            // Its data would be built in memory; no C40 board has this much (the TIM-40 has
            // 96K words of SRAM), so this is a broken input, not a program.
            errors.push(Diagnostic::error(format!(
                "initialized output section `{}` is {off:#x} words (more than {MAX_INITIALIZED_WORDS:#x})",
                os.name
            )));
        }
        let mut flags = if text {
            styp::TEXT
        } else if os.has_data {
            styp::DATA
        } else {
            styp::BSS
        };
        match spec.map(|s| s.kind).unwrap_or_default() {
            SecType::Normal => {}
            SecType::Dsect => flags |= styp::DSECT,
            SecType::Copy => flags |= styp::COPY,
            SecType::Noload => flags |= styp::NOLOAD,
        }
        if spec.and_then(|s| s.block).is_some() {
            flags |= styp::BLOCK;
        }
        if os.name == ".cinit" && opts.autoinit == AutoInit::Ram {
            flags |= styp::COPY;
        }
        os.flags = flags;
    }
}
