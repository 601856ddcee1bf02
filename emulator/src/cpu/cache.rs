//! Pre-decoded instruction cache: direct-mapped by address, each entry validated against
//! the word just fetched, so the hot loop decodes a word once and self-modifying code
//! (or DMA into program memory) stays correct without any invalidation protocol.
//!
//! This is an emulator structure; the C4x's own 128-word instruction cache (ST CE/CF/CC)
//! belongs to the timing model.

use super::exec::Pre;
use super::timing::Static;
use super::trace::POOL;
use crate::isa::{Instr, Op};

/// Entries (a power of two).
const ENTRIES: usize = 4096;
const MASK: u32 = ENTRIES as u32 - 1;

/// An entry's tag and word as one value (see `Entry::key`).
#[inline(always)]
pub(crate) fn key(addr: u32, word: u32) -> u64 {
    (addr as u64) << 32 | word as u64
}

/// Bit 0 of the address in a key (a poisoned entry's tag is `addr ^ 1`).
const ADDR_BIT0: u64 = 1 << 32;

/// Aligned to a power of two so a slot's address is a shift, not a multiply (about 70 bytes
/// unpadded).
#[derive(Clone, Copy)]
#[repr(align(128))]
struct Entry {
    /// `addr << 32 | word`: the tag and the word it decoded, so that a hit is one
    /// compare, and in the replayed step the very key of the path entry
    /// (`cpu/replay_step.rs`).
    key: u64,
    instr: Instr,
    /// The pre-resolved form of the common data instructions and of a parallel
    /// multiply-add (its operand arrangement), made at fill time (`exec::pre`).
    pre: Option<Pre>,
    /// The pipeline facts of the instruction (register use/def masks, timing class).
    tim: Static,
    /// Poisoned for a breakpoint at `addr ^ 1` (the entry is otherwise valid for it).
    bp: bool,
}

/// What a replayed step runs for a path-pool entry (`cpu/trace.rs`), kept beside the
/// pool at the entry's index so that the replayed step reads no decode-cache entry: the
/// entry's key (`addr << 32 | word`, which the step checks against the word it fetched)
/// determines it, since decoding, [`Pre::of`] and [`Static::of`] are functions of the
/// address and word alone. Written whenever a pool entry is (`Table::fill`), from the
/// decode-cache entry of the instruction recorded. Half a cache line, so that the entries
/// of straight-line code (written one after the other) share lines; the instruction's
/// full pipeline facts, read only where the replay leaves the step, are apart
/// ([`Table::tim`]).
#[derive(Clone, Copy)]
#[repr(align(32))]
pub(crate) struct Dec {
    pub form: Form,
    /// [`Static::mem`].
    pub mem: bool,
}

/// A decoded instruction as the execute paths take it: its pre-resolved form if it has
/// one (never flow control), else the instruction.
#[derive(Clone, Copy)]
pub(crate) enum Form {
    Pre(Pre),
    Instr(Instr),
}

impl Form {
    #[inline(always)]
    pub(crate) fn of(instr: &Instr, pre: &Option<Pre>) -> Form {
        match pre {
            Some(m) => Form::Pre(*m),
            None => Form::Instr(*instr),
        }
    }
}

const _: () = assert!(std::mem::size_of::<Dec>() == 32, "a pool entry's decoded form is half a cache line");

/// The entries and the path pool's decoded forms, lent to the execute loop as a whole
/// (`DecodeCache::table_mut`), so that the per-instruction lookups test nothing but the
/// tag.
pub(crate) struct Table<'a> {
    e: &'a mut [Entry; ENTRIES],
    pool: &'a mut [Dec; POOL],
    tims: &'a mut [Static; POOL],
}

/// `entries`, `pool` and `tims` are `None` only in the placeholder left in the CPU while the real
/// cache is lent to the execute loop (no allocation for it); the fixed-size arrays let
/// slot indexing (`addr & MASK`) go without bounds checks.
#[derive(Clone, Default)]
pub(crate) struct DecodeCache {
    entries: Option<Box<[Entry; ENTRIES]>>,
    pool: Option<Box<[Dec; POOL]>>,
    tims: Option<Box<[Static; POOL]>>,
}

fn boxed<T: Copy, const N: usize>(v: T) -> Box<[T; N]> {
    match vec![v; N].into_boxed_slice().try_into() {
        Ok(b) => b,
        Err(_) => unreachable!("length is N"),
    }
}

impl DecodeCache {
    pub(crate) fn new() -> Self {
        let nop = Instr::Plain { op: Op::NOP };
        let e = Entry { key: 0, instr: nop, pre: None, tim: Static::default(), bp: false };
        let d = Dec { form: Form::Instr(nop), mem: false };
        let mut c = DecodeCache { entries: Some(boxed(e)), pool: Some(boxed(d)), tims: Some(boxed(Static::default())) };
        c.clear();
        c
    }

    /// The entries (never the placeholder's).
    #[inline(always)]
    pub(crate) fn table_mut(&mut self) -> Table<'_> {
        match (&mut self.entries, &mut self.pool, &mut self.tims) {
            (Some(e), Some(pool), Some(tims)) => Table { e, pool, tims },
            _ => unreachable!("the placeholder cache is never looked up"),
        }
    }

    #[inline(always)]
    fn table(&self) -> &[Entry; ENTRIES] {
        match &self.entries {
            Some(t) => t,
            None => unreachable!("the placeholder cache is never looked up"),
        }
    }

    /// Make every entry miss: slot `i` gets a tag whose low bits are not `i`, which no
    /// address mapping to slot `i` can equal. (The pool's decoded forms stay: each is
    /// its pool entry's.)
    pub(crate) fn clear(&mut self) {
        if let Some(t) = &mut self.entries {
            for (i, e) in t.iter_mut().enumerate() {
                e.key = key((i as u32) ^ 1, 0);
                e.bp = false;
            }
        }
    }

    /// Make the next lookup of `addr` miss (a breakpoint: the miss path checks for it).
    /// `addr ^ 1` never matches, since the slot of `addr ^ 1` is another one.
    pub(crate) fn poison(&mut self, addr: u32) {
        if self.entries.is_some() {
            self.table_mut().poison(addr);
        }
    }

    #[inline(always)]
    pub(crate) fn slot(addr: u32) -> usize {
        (addr & MASK) as usize
    }

    /// The word, decoded instruction and pre-resolved form in `slot`.
    #[inline(always)]
    pub(crate) fn entry(&self, slot: usize) -> (u32, &Instr, &Option<Pre>) {
        let e = &self.table()[slot & (ENTRIES - 1)];
        (e.key as u32, &e.instr, &e.pre)
    }

    /// The pipeline facts of the instruction in `slot`.
    #[inline(always)]
    pub(crate) fn timing(&self, slot: usize) -> &Static {
        &self.table()[slot & (ENTRIES - 1)].tim
    }
}

impl DecodeCache {
    /// [`Table::fill`] of an instruction the decode cache does not hold (the step API's
    /// given instruction).
    pub(crate) fn fill_given(&mut self, w: u32, instr: &Instr, tim: &Static) {
        let pre = Pre::of(instr);
        self.table_mut().put(w, Form::of(instr, &pre), tim);
    }
}

impl Table<'_> {
    /// The decoded form of pool entry `i`.
    #[inline(always)]
    pub(crate) fn dec(&self, i: u32) -> &Dec {
        &self.pool[i as usize & (POOL - 1)]
    }

    /// The pipeline facts of pool entry `i`'s instruction.
    #[inline(always)]
    pub(crate) fn tim(&self, i: u32) -> &Static {
        &self.tims[i as usize & (POOL - 1)]
    }

    fn put(&mut self, w: u32, form: Form, tim: &Static) {
        let w = w as usize & (POOL - 1);
        self.pool[w] = Dec { form, mem: tim.mem };
        self.tims[w] = *tim;
    }

    /// Pool entry `w` was just written for the instruction in `slot` (the one in
    /// flight): its decoded form goes beside it.
    #[cold]
    #[inline(never)]
    pub(crate) fn fill(&mut self, w: u32, slot: usize) {
        let e = self.e[slot & (ENTRIES - 1)];
        self.put(w, Form::of(&e.instr, &e.pre), &e.tim);
    }

    /// [`Table::fill`] from the decoded form of pool entry `i` (the replayed step's
    /// instruction, recorded again after its replay ended).
    #[cold]
    #[inline(never)]
    pub(crate) fn fill_from(&mut self, w: u32, i: u32) {
        let (d, tim) = (self.pool[i as usize & (POOL - 1)], self.tims[i as usize & (POOL - 1)]);
        self.put(w, d.form, &tim);
    }

    #[inline(always)]
    pub(crate) fn hit(&self, slot: usize, addr: u32, word: u32) -> bool {
        self.hit_key(slot, key(addr, word))
    }

    /// [`Table::hit`] of `key(addr, word)`.
    #[inline(always)]
    pub(crate) fn hit_key(&self, slot: usize, key: u64) -> bool {
        self.e[slot & (ENTRIES - 1)].key == key
    }

    /// `slot` holds `addr`'s decoded `word`, poisoned for a breakpoint.
    #[inline]
    pub(crate) fn poisoned_hit(&self, slot: usize, addr: u32, word: u32) -> bool {
        let e = &self.e[slot & (ENTRIES - 1)];
        e.bp && e.key == key(addr ^ 1, word)
    }

    #[inline(always)]
    pub(crate) fn entry(&self, slot: usize) -> (u32, &Instr, &Option<Pre>) {
        let e = &self.e[slot & (ENTRIES - 1)];
        (e.key as u32, &e.instr, &e.pre)
    }

    #[inline(always)]
    pub(crate) fn timing(&self, slot: usize) -> &Static {
        &self.e[slot & (ENTRIES - 1)].tim
    }

    #[inline]
    pub(crate) fn insert(&mut self, slot: usize, addr: u32, word: u32, instr: Instr) {
        let pre = Pre::of(&instr);
        let tim = Static::of(&instr);
        self.e[slot & (ENTRIES - 1)] = Entry { key: key(addr, word), instr, pre, tim, bp: false };
    }

    /// Undo [`Table::poison`] on a poisoned `slot` (its breakpoint is gone).
    #[inline]
    pub(crate) fn unpoison(&mut self, slot: usize) {
        let e = &mut self.e[slot & (ENTRIES - 1)];
        if e.bp {
            e.key ^= ADDR_BIT0;
            e.bp = false;
        }
    }

    /// Poison the entry of `addr` (see [`DecodeCache::poison`]).
    #[inline]
    pub(crate) fn poison(&mut self, addr: u32) {
        let e = &mut self.e[DecodeCache::slot(addr)];
        if (e.key >> 32) as u32 == addr {
            e.key ^= ADDR_BIT0;
            e.bp = true;
        }
    }
}
