//! Allocation of the output sections into the MEMORY ranges, in the order of TI's allocation
//! algorithm as [`super::layout`] states and cites it (TI C54x assembly language tools guide
//! §7.12, SPRU513 "Allocation Algorithm"): the MEMORY ranges validated, then explicit
//! addresses, then sections bound to a range, then the rest into the lowest free space.

use super::diag::Diagnostic;
use super::layout::{self, Range, Space};
use super::sections::OSec;
use super::{Alloc, LinkOptions, SectionSpec};
use c40_loader::coff::styp;

pub(super) fn hex_range(start: u64, size: u64) -> String {
    format!("{start:#010x}..{:#010x}", start + size)
}

/// The MEMORY ranges (or the whole space when there is no MEMORY), and whether MEMORY was
/// given; overlapping ranges are errors.
pub(super) fn memory_ranges(opts: &LinkOptions, errors: &mut Vec<Diagnostic>) -> (Vec<Range>, bool) {
    // Memory ranges, validated.
    let mut ranges: Vec<Range> = opts.memory.iter().map(Range::from_cmd).collect();
    let have_memory = !ranges.is_empty();
    if !have_memory {
        ranges.push(Range::default_space());
    }
    for (i, a) in ranges.iter().enumerate() {
        for b in &ranges[..i] {
            if a.origin < b.end && b.origin < a.end && a.length() > 0 && b.length() > 0 {
                errors.push(Diagnostic::at_opt(
                    a.loc.as_ref(),
                    format!(
                        "memory range `{}` ({}) overlaps memory range `{}` ({})",
                        a.name,
                        hex_range(a.origin, a.length()),
                        b.name,
                        hex_range(b.origin, b.length())
                    ),
                ));
            }
        }
    }
    (ranges, have_memory)
}

/// Whether a section with flags `f` takes address space (DSECT and COPY do not).
fn occupies(f: u32) -> bool {
    f & (styp::DSECT | styp::COPY) == 0
}

/// Give every output section its load and run addresses; returns the space taken.
pub(super) fn allocate(
    osecs: &mut [OSec],
    ranges: &[Range],
    have_memory: bool,
    opts: &LinkOptions,
    errors: &mut Vec<Diagnostic>,
) -> Space {
    let mut space = Space::default();
    let mut placed = vec![false; osecs.len()];
    let mut run_placed = vec![false; osecs.len()];
    at_addresses(osecs, ranges, have_memory, opts, &mut space, &mut placed, &mut run_placed, errors);
    in_ranges(osecs, ranges, opts, &mut space, &mut placed, &mut run_placed, errors);
    for (i, os) in osecs.iter_mut().enumerate() {
        if !run_placed[i] {
            os.run = os.load;
            os.run_memory = os.memory.clone();
        }
    }
    space
}

/// (a) Sections with explicit addresses.
#[allow(clippy::too_many_arguments)]
fn at_addresses(
    osecs: &mut [OSec],
    ranges: &[Range],
    have_memory: bool,
    opts: &LinkOptions,
    space: &mut Space,
    placed: &mut [bool],
    run_placed: &mut [bool],
    errors: &mut Vec<Diagnostic>,
) {
    // (a) explicit addresses
    for (i, os) in osecs.iter_mut().enumerate() {
        let Some(sp) = os.spec.map(|i| &opts.sections[i]) else {
            continue;
        };
        for (is_run, a) in [(false, &sp.load), (true, &sp.run)] {
            let Some(Alloc::Address(addr)) = a else {
                continue;
            };
            let addr = *addr as u64;
            if let Some(msg) = address_problem(os, addr, ranges, have_memory, space) {
                errors.push(Diagnostic::at(&sp.loc, msg));
                continue;
            }
            if occupies(os.flags) {
                space.take(addr, os.size, &os.name);
            }
            let mem = ranges
                .iter()
                .find(|r| r.origin <= addr && addr < r.end)
                .map(|r| r.name.clone());
            if is_run {
                os.run = addr;
                os.run_memory = mem;
                run_placed[i] = true;
            } else {
                os.load = addr;
                os.memory = mem;
                placed[i] = true;
            }
        }
    }
}

/// Why output section `os` cannot go at `addr`: misaligned, past the address space, outside
/// every MEMORY range (when there are any), or over a section already placed.
fn address_problem(
    os: &OSec,
    addr: u64,
    ranges: &[Range],
    have_memory: bool,
    space: &Space,
) -> Option<String> {
    if !addr.is_multiple_of(os.align) {
        return Some(format!("output section `{}` at {addr:#x} is not aligned to its alignment of {} words", os.name, os.align));
    }
    if addr + os.size > 1 << 32 {
        return Some(format!(
            "output section `{}` at {addr:#x} goes past the address space",
            os.name
        ));
    }
    if have_memory
        && os.size > 0
        && !ranges
            .iter()
            .any(|r| r.origin <= addr && addr + os.size <= r.end)
    {
        return Some(format!(
            "output section `{}` ({}) is not inside any configured MEMORY range",
            os.name,
            hex_range(addr, os.size)
        ));
    }
    if occupies(os.flags) {
        if let Some(u) = space.overlap(addr, os.size) {
            return Some(format!(
                "output section `{}` ({}) overlaps output section `{}` ({})",
                os.name,
                hex_range(addr, os.size),
                u.owner,
                hex_range(u.start, u.end - u.start)
            ));
        }
    }
    None
}

/// (b) Sections bound to a range, then (c) the rest.
fn in_ranges(
    osecs: &mut [OSec],
    ranges: &[Range],
    opts: &LinkOptions,
    space: &mut Space,
    placed: &mut [bool],
    run_placed: &mut [bool],
    errors: &mut Vec<Diagnostic>,
) {
    // (b) bound to a range, (c) the rest (into the lowest free space: ranges by address).
    let mut by_address: Vec<&Range> = ranges.iter().collect();
    by_address.sort_by_key(|r| r.origin);
    for pass in 0..2 {
        for (i, os) in osecs.iter_mut().enumerate() {
            let sp = os.spec.map(|i| &opts.sections[i]);
            let block = sp.and_then(|s| s.block).map(u64::from);
            for is_run in [false, true] {
                let done = if is_run { run_placed[i] } else { placed[i] };
                if done {
                    continue;
                }
                let Some(target) = bound_range(sp, is_run) else { continue };
                if (pass == 0) != target.is_some() {
                    continue;
                }
                let loc = sp.map(|s| &s.loc);
                let found = match target {
                    Some(m) => match in_named_range(m, ranges, space, os, block) {
                        Ok(found) => Some(found),
                        Err(msg) => {
                            errors.push(Diagnostic::at_opt(loc, msg));
                            continue;
                        }
                    },
                    None => by_address.iter().find_map(|r| {
                        space
                            .find(r, os.size, os.align, block)
                            .map(|a| (a, r.name.clone()))
                    }),
                };
                let Some((a, mem)) = found else {
                    errors.push(Diagnostic::at_opt(
                        loc,
                        format!(
                            "output section `{}` ({:#x} words) does not fit in any memory range",
                            os.name, os.size
                        ),
                    ));
                    continue;
                };
                if occupies(os.flags) {
                    space.take(a, os.size, &os.name);
                }
                if is_run {
                    os.run = a;
                    os.run_memory = Some(mem);
                    run_placed[i] = true;
                } else {
                    os.load = a;
                    os.memory = Some(mem);
                    placed[i] = true;
                }
            }
        }
    }
}

/// The range a section's load (or run) allocation is bound to: `Some(None)` for none (the
/// lowest free space), `None` when this step does not place it (an address, placed or
/// failed before, or a run address that is the load address).
fn bound_range(sp: Option<&SectionSpec>, is_run: bool) -> Option<Option<&str>> {
    let target = sp.and_then(|s| {
        if is_run {
            s.run.as_ref()
        } else {
            s.load.as_ref()
        }
    });
    match (target, is_run) {
        (Some(Alloc::Memory(m)), _) => Some(Some(m.as_str())),
        (Some(Alloc::Address(_)), _) => None, // failed above
        (None, true) => None,                 // run = load
        (None, false) => {
            // load = run when only run was given.
            match sp.and_then(|s| s.run.as_ref()) {
                Some(Alloc::Memory(m)) => Some(Some(m.as_str())),
                Some(Alloc::Address(_)) => None,
                None => Some(None),
            }
        }
    }
}

/// The lowest place for `os` in MEMORY range `m`, or the message saying why there is none.
fn in_named_range(
    m: &str,
    ranges: &[Range],
    space: &Space,
    os: &OSec,
    block: Option<u64>,
) -> Result<(u64, String), String> {
    let Some(r) = ranges.iter().find(|r| r.name == m) else {
        return Err(format!("memory range `{m}` for output section `{}` is not defined in MEMORY", os.name));
    };
    match space.find(r, os.size, os.align, block) {
        Some(a) => Ok((a, r.name.clone())),
        None => Err(format!(
            "output section `{}` ({:#x} words, aligned to {}) does not fit in memory range `{}` \
             (origin {:#010x}, length {:#x}, {:#x} words used, largest free gap {:#x})",
            os.name,
            os.size,
            os.align,
            r.name,
            r.origin,
            r.length(),
            space.used_in(r),
            layout::largest_gap(space, r)
        )),
    }
}
