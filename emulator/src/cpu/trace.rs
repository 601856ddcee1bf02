//! Path replay for the timing model's scheduler memo: the store of recorded paths.
//!
//! Once code has run a few times every instruction hits its memo entry (`timing::Memo`)
//! and the hits form a chain: each entry's output state identity is the next one's
//! input. A hit still costs its checks: the fetch classified (the bus asked), the entry
//! looked up and compared. The ISR code of the lab kernels is straight-line compiled C
//! that repeats the same chain on every interrupt, in pieces cut by the chip's slice
//! ends, so the replay works on *paths*, not only on closed loops:
//!
//! - **Recording.** While hits chain, each one is copied (with its fetch class, the
//!   flow kind it ended with and whether ST.CE mattered) into the [`Paths::pool`], a
//!   ring of entries, and linked from its predecessor: from the predecessor's memo entry
//!   and, when the predecessor has a pool copy, from that copy (`Memo::link`: index of
//!   the pool entry that followed, 0 = none). A hit whose memo entry already links to
//!   a live pool entry starts a replay instead, and the chain recorded so far is joined
//!   to it, so a loop closes on itself and a path extended later flows into the old one.
//! - **Replay.** The pipeline checks each instruction only against the next entry:
//!   same instruction word and address, the same state identity (the entry's input is
//!   the previous entry's output), ST.CE clear where it mattered, then the same flow
//!   kind and data accesses; it applies the entry's cost, rule counts and output state
//!   (the virtual state a memo hit leaves, with the entry as its snapshot) and follows
//!   the link (or, when the instruction does not meet that entry, the entry's
//!   alternative: the successor it had before, so that a branch whose outcome alternates
//!   keeps both). Any other mismatch ends the replay at an instruction boundary with
//!   exactly the state the memo hits would have left; the instruction in flight then
//!   meets its memo entry as usual, and the chain recorded from there is linked after
//!   the last entry replayed.
//!
//! Why an entry stays true: it is a memo fact (an instruction from a state identity
//! with given accesses costs this and leaves that state), which holds for ever, plus its
//! fetch class, which holds as long as the bus's fetch answer for the address does:
//! on-chip RAM always; external memory until the bus's timing epoch changes
//! (`Bus::timing_epoch`, read at the start of every execute-loop call and after every
//! peripheral-bus write, the only way the CPU itself changes the memory-interface
//! configuration). A new epoch starts a new *generation*: a replay starts only at a
//! pool entry of the current one, and every entry reachable from such an entry is of
//! the current one (links are set only to entries of the generation of the moment).
//! Entries are never overwritten within a generation (a full pool starts a new one), so
//! a link always leads to the entry it was set for, whose input identity is the output
//! of the entry it follows (a replay's first entry is checked against the memo hit that
//! starts it). Entries whose fetch went through the instruction cache (its state
//! changes on every fetch), took a slow fetch, or RPTS are never recorded. So a replay
//! survives the chip's slice ends (it stays on between calls while the epoch holds),
//! and ends at interrupt entries (the entry moves the pipeline outside the memo).

use super::timing::Memo;

/// Pool entries (a power of two).
pub(crate) const POOL: usize = 4096;

/// No entry / no memo slot.
pub(crate) const NONE: u32 = u32::MAX;

/// What a replay checks and applies for one pool entry, in one cache line (the rest of
/// the memo entry, its snapshot above all, is in [`Paths::memos`], read when a replay
/// ends there).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(crate) struct Step {
    /// `pc << 32 | word`, the input and output state identities, the data accesses
    /// (`Pipe::ext_sig`, `Pipe::ram`).
    pub key: u64,
    pub in_id: u64,
    pub ext: u64,
    pub out_id: u64,
    pub ram: u32,
    /// The cost, and `le − next F slot` after it: the next fetch slot stays exact during
    /// the replay (the chip stops a run at a fetch slot). Both are at most about 20 (the
    /// memo records nothing longer).
    pub cost: u16,
    pub f_rel: u16,
    /// Index of the entry that follows (0 = none: entry 0 is a sentinel that no
    /// instruction meets, [`NO_KEY`]), and of the one that followed before it (another outcome of a
    /// branch, the other side of a delayed branch whose flow kind is the same taken or
    /// not).
    pub link: u32,
    pub alt: u32,
    /// ST.CE if the fetch address is cacheable: the recorded class holds while CE = 0.
    pub ce_mask: u32,
    pub gen: u32,
    /// The first rule count (`n_attr` of them in all: the others are in the memo copy).
    pub attr_n: u32,
    /// The flow kind the instruction ended with (`cpu::FLOW_*`: equal flow kinds of one
    /// instruction mean equal timing outcomes).
    pub flow: u8,
    pub n_attr: u8,
    pub attr_r: u8,
    /// Fetch class.
    pub fc: u8,
}

/// The recorded paths, the replay in progress and the recording chain.
#[derive(Clone, Debug)]
pub(crate) struct Paths {
    /// A replay is in progress: the next instruction must match `steps[i]`.
    pub on: bool,
    pub i: u32,
    pub steps: Box<[Step; POOL]>,
    /// The memo entry each step was copied from.
    pub memos: Box<[Memo; POOL]>,
    /// Next pool entry to write (0: the pool is full).
    pub w: u32,
    /// The chain being recorded: the memo slot of its last hit (`NONE` if that hit
    /// was a replayed entry) and that hit's pool copy (`NONE` if it has none).
    pub rec_slot: u32,
    pub rec_pool: u32,
    /// The current generation (pool entries of others are dead), and the bus's timing
    /// epoch it belongs to.
    pub gen: u32,
    pub epoch: Option<u64>,
    /// A peripheral-bus write happened: the epoch is read again before the next
    /// instruction, and no replay starts or recording goes on until then.
    pub recheck: bool,
}

fn boxed<T: Copy + Default>() -> Box<[T; POOL]> {
    match vec![T::default(); POOL].into_boxed_slice().try_into() {
        Ok(b) => b,
        Err(_) => unreachable!("length is POOL"),
    }
}

/// The sentinel's key: `pc << 32 | word` of no instruction the CPU executes (the word
/// 0xFFFFFFFF does not decode).
const NO_KEY: u64 = u64::MAX;

impl Default for Paths {
    fn default() -> Self {
        let mut steps: Box<[Step; POOL]> = boxed();
        steps[0].key = NO_KEY;
        Paths {
            on: false,
            i: 0,
            steps,
            memos: boxed(),
            w: 1,
            rec_slot: NONE,
            rec_pool: NONE,
            gen: 1,
            epoch: None,
            recheck: false,
        }
    }
}

impl Paths {
    /// Forget the chain being recorded.
    #[inline(always)]
    pub(crate) fn chain_break(&mut self) {
        self.rec_slot = NONE;
        self.rec_pool = NONE;
    }

    /// Make every pool entry dead (a new timing epoch): no replay, no chain.
    pub(crate) fn new_gen(&mut self) {
        self.on = false;
        self.chain_break();
        self.w = 1;
        self.gen = self.gen.wrapping_add(1);
        if self.gen == 0 {
            // Wrapped: no old entry may come back to life.
            for e in self.steps.iter_mut() {
                e.gen = 0;
            }
            self.gen = 1;
        }
    }

    /// Back to the state of [`Paths::default`] as far as any replay can tell, without
    /// touching the pool (`Pipe::reset`). A new generation makes every entry dead
    /// exactly as a new timing epoch does (the module comment: a replay starts only at an
    /// entry of the current generation, and links lead only to such entries), the whole
    /// pool is free again (`w` = 1, so it fills up after as many entries as a new one)
    /// and the epoch is unknown, so the first execute-loop call starts a generation as
    /// on a new CPU. Generation numbers are only ever compared for equality, so their
    /// values differ from a new CPU's to no effect. The memo entries that could link
    /// into the pool are cleared by the caller.
    pub(crate) fn reset(&mut self) {
        self.new_gen();
        self.i = 0;
        self.epoch = None;
        self.recheck = false;
    }

    /// The next pool entry to write (never the sentinel, entry 0); the pool is full
    /// after the last one (`full`).
    #[inline(always)]
    pub(crate) fn alloc(&mut self) -> u32 {
        let w = self.w;
        self.w = (w + 1) & (POOL as u32 - 1);
        w
    }

    /// Every entry of the generation is written: the next write starts a new one.
    #[inline(always)]
    pub(crate) fn full(&self) -> bool {
        self.w == 0
    }

    /// The entry `i` (taken modulo the pool size).
    #[inline(always)]
    pub(crate) fn step(&self, i: u32) -> &Step {
        &self.steps[i as usize & (POOL - 1)]
    }
}
