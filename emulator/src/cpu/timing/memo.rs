//! The scheduler memo ([`Memo`]) and the loop-pass replay's hooks (`cpu/trace.rs`): state
//! snapshots, identities, hits and records.

use super::*;

/// The pipeline state relative to `le`, in a canonical form: everything the scheduler's
/// later decisions depend on (see [`Pipe::snap`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Snap {
    pub(super) lock: bool,
    /// `le −` bd, br, be, floor, be2, le2 (unlocked; be2/le2 0 when i−2 defines
    /// nothing); in the lockstep state only `rel[0]` = min(le − lock_le, 3).
    pub(super) rel: [u32; 6],
    pub(super) streak: u32,
    pub(super) defs: u64,
    pub(super) sums: u64,
    /// Windows from `floor` (unlocked only): m1, m2.
    pub(super) win: [(u64, u64); 5],
}

/// Scheduler memo entry: a general scheduling of the instruction `key` from the
/// state `in_id` with the access signature (`fsig`, `ram`, `ext`, `out`): its cost, the
/// rule counters it added and the state it left (`snap`, identity `out_id`).
///
/// Exactness: the scheduler only compares times with each other, so an instruction's
/// cost and the state it leaves, relative to `le`, are a function of the state it
/// found, relative to `le`, and of its accesses' classification (fetch class, on-chip
/// blocks, external buses and wait states, transfer outcome). A state identity names
/// one relative state: a state left by a recorded scheduling gets a fresh identity
/// unless it equals the state that entry left last time (then it keeps that one), so
/// equal identities mean equal states, and a hit replays exactly what the scheduler
/// would compute. Recorded only when the instruction's E ends within 20 cycles of its
/// fetch slot (its resource queries then stay within 32 cycles of `floor`, where the
/// windows never drop a booking a query can meet, so the canonical snapshot — windows
/// re-based at `floor` — is equivalent to the real one). The one thing a replay can
/// change: after one, a later instruction whose accesses span more than 32 cycles meets
/// windows based at `floor` rather than wherever they were, which moves the model's
/// own approximation for such spans (see [`Window::fit`]). Test `timing_diff` compares
/// against the general scheduler.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub(crate) struct Memo {
    pub(super) key: u64,
    pub(super) in_id: u64,
    /// [`Pipe::sig`]: fetch signature, transfer outcome, on-chip accesses.
    pub(super) sig: u64,
    /// The external accesses (their count follows: each packs non-zero).
    pub(super) ext: u64,
    pub(super) out_id: u64,
    pub(super) cost: u32,
    /// `le − next F slot` after.
    pub(super) f_rel: u32,
    /// Path replay (`cpu/trace.rs`): index of the pool entry that followed this hit
    /// when it was last recorded (0 = none).
    pub(super) link: u32,
    pub(super) n_attr: u8,
    /// `Pipe::memo_tick` when it was recorded (the replacement's age; 16 bits keep the
    /// entry at its size, and an age past them only picks a worse victim).
    pub(super) used: u16,
    pub(super) attr: [(u8, u32); 4],
    pub(super) snap: Snap,
}

/// Entries of the identity table (a power of two; direct-mapped by [`snap_hash`]).
pub(super) const IDS: usize = 1024;

/// A state and its identity (`id` 0 = empty).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Ident {
    snap: Snap,
    id: u64,
}

fn snap_hash(n: &Snap) -> usize {
    let mut h = n.lock as u64 ^ (n.streak as u64) << 8;
    let mut mix = |x: u64| h = (h ^ x).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29);
    for &r in &n.rel {
        mix(r as u64);
    }
    mix(n.defs);
    mix(n.sums);
    for &(a, b) in &n.win {
        mix(a);
        mix(b);
    }
    (h >> 20) as usize
}

impl Pipe {

    /// The pipeline state relative to `le`, when it is compact enough to compare: in
    /// the lockstep state (no RPTS steady state) everything later costs depend on is the
    /// interlock history, the access sums, the streak (≥ 3 all alike), how long ago the
    /// lockstep began (only `< 3` matters, see [`Pipe::unlock`]) and the instruction
    /// cache; the stage times follow from `le` and the resource windows hold nothing a
    /// later access can meet. Two pipelines with equal keys schedule every later
    /// instruction identically up to a shift of time. `None` outside the lockstep state.
    pub(crate) fn steady_key(&self) -> Option<[u64; 8]> {
        let (lock, sums, defs, streak, since) = if self.virt {
            let n = &self.vmemo().snap;
            (n.lock, n.sums, n.defs, n.streak, n.rel[0] as u64)
        } else {
            (self.lock, self.sums, self.defs, self.streak.min(3), (self.le - self.lock_le).min(3))
        };
        if !lock || self.rep.on {
            return None;
        }
        let c = &self.icache;
        let tp = |k: usize| (c.tag[k] as u64) << 32 | c.present[k] as u64;
        let lru = u32::from_le_bytes(c.lru) as u64;
        let misc = (streak as u64) | since << 8 | (self.fast as u64) << 16 | lru << 32;
        Some([sums, defs, misc, tp(0), tp(1), tp(2), tp(3), 0])
    }

    /// The canonical relative state (see [`Snap`]); `None` if the windows cannot be
    /// re-based at `floor` (a booking before it that still matters cannot happen, one
    /// more than 64 cycles after it).
    pub(super) fn snap(&self) -> Option<Snap> {
        let le = self.le;
        let mut n = Snap { lock: self.lock, streak: self.streak.min(3), defs: self.defs, sums: self.sums, ..Snap::default() };
        if self.lock {
            n.rel[0] = (le - self.lock_le).min(3) as u32;
            return Some(n);
        }
        let two = (self.defs >> 32) & 0x3FFF != 0;
        let r = |x: u64| le.checked_sub(x).filter(|&d| d < 1 << 20).map(|d| d as u32);
        n.rel = [
            r(self.bd)?,
            r(self.br)?,
            r(self.be)?,
            r(self.floor)?,
            if two { r(self.be2)? } else { 0 },
            if two { r(self.le2)? } else { 0 },
        ];
        let f = self.floor;
        for (k, w) in self.win.iter().enumerate() {
            n.win[k] = if w.base <= f {
                let sh = f - w.base;
                if sh >= 64 {
                    (0, 0)
                } else {
                    (w.m1 >> sh, w.m2 >> sh)
                }
            } else {
                let sh = w.base - f;
                if sh >= 64 || (sh > 0 && w.m1 >> (64 - sh) != 0) {
                    return None;
                }
                (w.m1 << sh, w.m2 << sh)
            };
        }
        Some(n)
    }

    /// Make the real fields the state `n` at the current `le`.
    pub(super) fn restore(&mut self, n: &Snap) {
        let le = self.le;
        self.lock = n.lock;
        self.streak = n.streak;
        self.defs = n.defs;
        self.sums = n.sums;
        if n.lock {
            self.lock_le = le - n.rel[0] as u64;
            self.bd = le - 2;
            self.br = le - 1;
            self.be = le;
            self.floor = le - 2;
            self.be2 = le;
            self.le2 = le;
            self.win = [Window { base: le - 8, m1: 0, m2: 0 }; 5];
            return;
        }
        self.bd = le - n.rel[0] as u64;
        self.br = le - n.rel[1] as u64;
        self.be = le - n.rel[2] as u64;
        self.floor = le - n.rel[3] as u64;
        self.be2 = le - n.rel[4] as u64;
        self.le2 = le - n.rel[5] as u64;
        self.lock_le = le;
        let f = self.floor;
        for (w, &(m1, m2)) in self.win.iter_mut().zip(n.win.iter()) {
            *w = Window { base: f, m1, m2 };
        }
    }

    /// Leave the virtual state: the real fields become the state it names.
    #[inline(always)]
    pub(super) fn materialize(&mut self) {
        if self.virt {
            self.materialize_now();
        }
    }

    /// (A replay needs the virtual state: it ends.)
    #[cold]
    #[inline(never)]
    pub(super) fn materialize_now(&mut self) {
        self.replay_sync();
        self.virt = false;
        self.tr.on = false;
        let n = self.vmemo().snap;
        self.restore(&n);
    }

    /// The access signature of the instruction in flight with outcome `out`: fetch class
    /// (4 bits; a slow fetch's resource and wait states above), outcome, on-chip
    /// accesses (high half).
    #[inline(always)]
    pub(super) fn sig(&self, out: Out) -> u64 {
        let mut f = self.fc as u64 | (out as u64) << 4;
        if self.fc == FC_SLOW {
            f |= (res_of(self.f_at.port) as u64) << 8 | (self.f_at.wait.min(0xFFFF) as u64) << 16;
        }
        f | (self.ram as u64) << 32
    }

    /// The identity of the state `snap` left by a scheduling of the instruction in
    /// flight about to be recorded: the one it already has in the identity table, else
    /// the one an entry of the instruction's memo set gave it (the last time it left that
    /// state), else a fresh one (entered in the table). Equal states reached by
    /// different instructions (a subroutine's entry from two calls, a loop head from the
    /// loop and from before it) so get one identity, and the memo entries after them
    /// hit from either; an identity still never names two states (each is given to one
    /// snapshot only).
    pub(super) fn identity(&mut self, snap: &Snap) -> u64 {
        let h = snap_hash(snap) & (IDS - 1);
        let t = &mut self.ids[h];
        if t.id != 0 && t.snap == *snap {
            return t.id;
        }
        let base = self.set_base();
        let old = self.memo[base..base + WAYS].iter().find(|m| m.key == self.cur_key && m.snap == *snap && m.out_id != 0);
        let id = match old {
            Some(m) => m.out_id,
            None => {
                let id = self.next_id;
                self.next_id += 1;
                id
            }
        };
        self.ids[h] = Ident { snap: *snap, id };
        self.ids_written.mark(h);
        id
    }

    /// The first memo slot of the instruction in flight's set.
    #[inline(always)]
    fn set_base(&self) -> usize {
        (((self.cur_key >> 32) as usize) & (MEMO - 1)) * WAYS
    }

    /// Replay the memo of the instruction in flight if one of its set's entries matches
    /// (at most one can: a record replaces an entry with the same inputs).
    #[inline(always)]
    pub(super) fn memo_hit(&mut self, out: Out) -> Option<u64> {
        let base = self.set_base();
        let sig = self.sig(out);
        let set = &self.memo[base..base + WAYS];
        let way = set.iter().position(|m| {
            (m.key ^ self.cur_key) | (m.in_id ^ self.cur_id) | (m.sig ^ sig) | (m.ext ^ self.ext_sig) == 0
        })?;
        let slot = base + way;
        let m = &self.memo[slot];
        let cost = m.cost as u64;
        self.le += cost;
        self.virt_f = m.f_rel as u64;
        self.cur_id = m.out_id;
        for k in 0..m.n_attr as usize {
            let (r, a) = m.attr[k];
            self.counters[r as usize] += a as u64;
        }
        self.virt = true;
        self.vslot = slot as u32;
        Some(cost)
    }

    /// The slot a new record of the instruction in flight from state `in_id` with the
    /// accesses (`sig`, `ext`) goes to: the entry with those very inputs if there is one
    /// (a record without a memo lookup, from an unknown state), else an empty one, else
    /// the one recorded longest ago. Which entry goes never changes a result, only what
    /// hits later: each entry is a fact on its own.
    fn victim(&self, in_id: u64, sig: u64, ext: u64) -> usize {
        let base = self.set_base();
        let set = &self.memo[base..base + WAYS];
        let same = |m: &Memo| m.key == self.cur_key && m.in_id == in_id && m.sig == sig && m.ext == ext;
        let way = set.iter().position(same).or_else(|| set.iter().position(|m| m.in_id == 0)).unwrap_or_else(|| {
            let age = |k: usize| self.memo_tick.wrapping_sub(set[k].used);
            (0..WAYS).max_by_key(|&k| age(k)).unwrap_or(0)
        });
        base + way
    }

    /// Schedule the instruction in flight (general or lockstep path) and record it in the
    /// memo.
    #[inline(never)]
    pub(super) fn post_record(&mut self, s: &Static, out: Out) -> u64 {
        let in_id = self.cur_id;
        let floor0 = self.f_slot();
        let before = self.counters;
        let (sig, ext) = (self.sig(out), self.ext_sig);
        let cost = self.post_sched(s, out);
        self.cur_id = 0;
        if self.le - floor0 > 20 {
            return cost;
        }
        let Some(snap) = self.snap() else { return cost };
        let mut attr = [(0u8, 0u32); 4];
        let mut n_attr = 0usize;
        for (k, (&a, &b)) in self.counters.iter().zip(before.iter()).enumerate() {
            if a != b {
                if n_attr == attr.len() || a - b > u32::MAX as u64 {
                    return cost;
                }
                attr[n_attr] = (k as u8, (a - b) as u32);
                n_attr += 1;
            }
        }
        let f_rel = self.le - self.f_slot();
        let in_id = if in_id == 0 { u64::MAX } else { in_id };
        let slot = self.victim(in_id, sig, ext);
        self.memo_written.mark(slot);
        let out_id = self.identity(&snap);
        self.memo_tick = self.memo_tick.wrapping_add(1);
        let used = self.memo_tick;
        let m = &mut self.memo[slot];
        *m = Memo {
            key: self.cur_key,
            in_id,
            used,
            sig,
            ext,
            n_attr: n_attr as u8,
            cost: cost as u32,
            f_rel: f_rel as u32,
            attr,
            out_id,
            snap,
            ..Memo::default()
        };
        self.cur_id = out_id;
        cost
    }
}
