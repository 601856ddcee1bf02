//! Pre-decoded instruction cache: direct-mapped by address, each entry validated against
//! the word just fetched, so the hot loop decodes a word once and self-modifying code
//! (or DMA into program memory) stays correct without any invalidation protocol.
//!
//! This is an emulator structure; the C4x's own 128-word instruction cache (ST CE/CF/CC)
//! belongs to the timing model.

use super::exec::Pre;
use super::timing::Static;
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

/// The entries, lent to the execute loop as a whole (`DecodeCache::table_mut`), so
/// that the per-instruction lookups test nothing but the tag.
pub(crate) struct Table<'a>(&'a mut [Entry; ENTRIES]);

/// `entries` is `None` only in the placeholder left in the CPU while the real cache is
/// lent to the execute loop (no allocation for it); the fixed-size array lets slot
/// indexing (`addr & MASK`) go without bounds checks.
#[derive(Clone, Default)]
pub(crate) struct DecodeCache {
    entries: Option<Box<[Entry; ENTRIES]>>,
}

impl DecodeCache {
    pub(crate) fn new() -> Self {
        let e = Entry { key: 0, instr: Instr::Plain { op: Op::NOP }, pre: None, tim: Static::default(), bp: false };
        let entries: Box<[Entry; ENTRIES]> = match vec![e; ENTRIES].into_boxed_slice().try_into() {
            Ok(b) => b,
            Err(_) => unreachable!("length is ENTRIES"),
        };
        let mut c = DecodeCache { entries: Some(entries) };
        c.clear();
        c
    }

    /// The entries (never the placeholder's).
    #[inline(always)]
    pub(crate) fn table_mut(&mut self) -> Table<'_> {
        match &mut self.entries {
            Some(t) => Table(t),
            None => unreachable!("the placeholder cache is never looked up"),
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
    /// address mapping to slot `i` can equal.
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

impl Table<'_> {
    #[inline(always)]
    pub(crate) fn hit(&self, slot: usize, addr: u32, word: u32) -> bool {
        self.hit_key(slot, key(addr, word))
    }

    /// [`Table::hit`] of `key(addr, word)`.
    #[inline(always)]
    pub(crate) fn hit_key(&self, slot: usize, key: u64) -> bool {
        self.0[slot & (ENTRIES - 1)].key == key
    }

    /// `slot` holds `addr`'s decoded `word`, poisoned for a breakpoint.
    #[inline]
    pub(crate) fn poisoned_hit(&self, slot: usize, addr: u32, word: u32) -> bool {
        let e = &self.0[slot & (ENTRIES - 1)];
        e.bp && e.key == key(addr ^ 1, word)
    }

    #[inline(always)]
    pub(crate) fn entry(&self, slot: usize) -> (u32, &Instr, &Option<Pre>) {
        let e = &self.0[slot & (ENTRIES - 1)];
        (e.key as u32, &e.instr, &e.pre)
    }

    #[inline(always)]
    pub(crate) fn timing(&self, slot: usize) -> &Static {
        &self.0[slot & (ENTRIES - 1)].tim
    }

    #[inline]
    pub(crate) fn insert(&mut self, slot: usize, addr: u32, word: u32, instr: Instr) {
        let pre = Pre::of(&instr);
        let tim = Static::of(&instr);
        self.0[slot & (ENTRIES - 1)] = Entry { key: key(addr, word), instr, pre, tim, bp: false };
    }

    /// Undo [`Table::poison`] on a poisoned `slot` (its breakpoint is gone).
    #[inline]
    pub(crate) fn unpoison(&mut self, slot: usize) {
        let e = &mut self.0[slot & (ENTRIES - 1)];
        if e.bp {
            e.key ^= ADDR_BIT0;
            e.bp = false;
        }
    }

    /// Poison the entry of `addr` (see [`DecodeCache::poison`]).
    #[inline]
    pub(crate) fn poison(&mut self, addr: u32) {
        let e = &mut self.0[DecodeCache::slot(addr)];
        if (e.key >> 32) as u32 == addr {
            e.key ^= ADDR_BIT0;
            e.bp = true;
        }
    }
}
