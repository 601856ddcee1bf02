//! Loop-pass replay for the timing model's scheduler memo.
//!
//! In a steady loop every instruction hits its memo entry (`timing::Memo`) and the
//! hits form a chain: each entry's output state identity is the next one's input. A
//! hit still costs its checks: the fetch classified (the bus asked), the entry looked
//! up and compared. Once the chain returns to the entry it started from (same
//! instruction, same state identity), the pass is a cycle of entries that will repeat
//! as long as each instruction meets the same accesses and outcome. [`Trace`] keeps
//! that cycle in order, and while it is on the pipeline checks each instruction only
//! against its next entry: same instruction, same transfer outcome, same data
//! accesses. The fetch class is the recorded one — within one call of the execute loop
//! the bus's fetch answer for an address does not change until a peripheral-bus access
//! (the timing protocol on `Bus`), on-chip RAM never changes, and entries whose fetch
//! went through the instruction cache (whose state changes on every fetch) or took a
//! slow fetch are never recorded; ST.CE is checked per instruction. The state
//! identity, the memo slot and the next fetch slot (the virtual state a memo hit
//! leaves) are written only when the replay ends, from the last entry replayed, so
//! leaving at any instruction boundary gives exactly the state the memo hits would
//! have left.

/// Longest loop pass replayed (instructions; a power of two).
pub(crate) const MAX: usize = 128;

/// `Trace::n` after a pass overflowed: collect again after the next transfer.
const WAIT: u32 = u32::MAX;

/// One memo hit of the pass, with what its replay checks and applies.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Step {
    /// `pc << 32 | word`.
    pub key: u64,
    /// The data accesses (`Pipe::ext_sig`, `Pipe::ram`).
    pub ext: u64,
    pub ram: u32,
    pub cost: u32,
    /// `le − next F slot` after it (the memo entry's `f_rel`): the next fetch slot stays
    /// exact during the replay (the chip stops a run at a fetch slot).
    pub f_rel: u32,
    /// ST.CE if the fetch address is cacheable: the recorded class holds while CE = 0.
    pub ce_mask: u32,
    /// The flow kind the instruction ended with (`super::FLOW_*`; equal flow kinds of one
    /// instruction mean equal timing outcomes).
    pub flow: u8,
    /// Fetch class.
    pub fc: u8,
    /// Index of the entry after this one.
    pub next: u8,
    pub n_attr: u8,
    pub attr: [(u8, u32); 4],
}

/// The pass being collected (`on` false) or replayed (`on` true).
#[derive(Clone, Debug)]
pub(crate) struct Trace {
    pub on: bool,
    /// Replay: the entry the next instruction must match.
    pub i: u32,
    pub steps: [Step; MAX],
    /// Collection: the memo hits so far (`Trace::hit`), and the first one's key and input
    /// state identity.
    pub n: u32,
    pub head_key: u64,
    pub head_in: u64,
    pub hits: [u32; MAX],
}

impl Default for Trace {
    fn default() -> Self {
        Trace {
            on: false,
            i: 0,
            steps: [Step::default(); MAX],
            n: 0,
            head_key: 0,
            head_in: 0,
            hits: [0; MAX],
        }
    }
}

/// A collected memo hit: memo slot (bits 11-0), fetch class (19-16), flow kind (27-24),
/// ST.CE mattered (bit 31).
#[inline(always)]
pub(crate) fn hit(slot: u32, fc: u8, flow: u64, ce: bool) -> u32 {
    slot | (fc as u32) << 16 | (flow as u32 & 0xF) << 24 | (ce as u32) << 31
}

impl Trace {
    /// Note the memo hit `h` of the instruction `key` met in state `in_id`. Returns true
    /// when it closes the cycle (it is the first hit again, met in the same state): the
    /// caller then builds the replay ([`Trace::start`]). A pass longer than [`MAX`]
    /// is dropped, and collecting resumes after the next transfer (likely a loop head,
    /// so straight-line code longer than `MAX` costs nearly nothing here).
    #[inline(always)]
    pub(crate) fn add(&mut self, key: u64, in_id: u64, h: u32, flow: u64) -> bool {
        let n = self.n as usize;
        if n == WAIT as usize {
            if flow != super::FLOW_NEXT {
                self.n = 0;
            }
            return false;
        }
        if n != 0 && key == self.head_key && in_id == self.head_in {
            return true;
        }
        if n == MAX {
            self.n = WAIT;
            return false;
        }
        if n == 0 {
            self.head_key = key;
            self.head_in = in_id;
        }
        self.hits[n] = h;
        self.n = n as u32 + 1;
        false
    }

    /// Replay the collected cycle (`steps[..n]` filled by the caller): entry 0 just ran.
    pub(crate) fn start(&mut self) {
        let n = self.n as usize;
        for k in 0..n {
            self.steps[k].next = ((k + 1) % n) as u8;
        }
        self.on = true;
        self.i = self.steps[0].next as u32;
    }

    /// The entry before the next one (the last replayed).
    #[inline(always)]
    pub(crate) fn last(&self) -> &Step {
        let n = self.n as usize;
        let i = self.i as usize;
        &self.steps[(i + n - 1) % n]
    }
}
