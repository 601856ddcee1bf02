//! The path replay's hooks in the pipeline (the store and why it is exact:
//! `cpu/trace.rs`): starting, following and ending a replay, recording the chain of memo
//! hits, and the timing epoch.

use super::*;
use crate::cpu::trace::{Step, NONE, POOL};
use crate::regs::St;

impl Pipe {
    /// The entry whose snapshot is the virtual state: a memo slot (`vslot < SLOTS`) or a
    /// pool entry (`SLOTS + index`) left by a replay.
    #[inline(always)]
    pub(super) fn vmemo(&self) -> &Memo {
        let v = self.vslot as usize;
        if v < SLOTS {
            &self.memo[v]
        } else {
            &self.tr.memos[(v - SLOTS) & (POOL - 1)]
        }
    }

    /// `pre` during a replay: does the instruction `key` (fetched unless an RPTS
    /// repetition, with status `st`) meet the next entry, or else the alternative
    /// successor of the last one applied? Its fetch class is the entry's.
    #[inline(always)]
    pub(super) fn replay_pre(&mut self, key: u64, st: u32, fetched: bool) -> bool {
        self.fits_pre(self.tr.i, key, st, fetched) || self.alt_pre(key, st, fetched)
    }

    /// A replay is in progress.
    #[inline(always)]
    pub(crate) fn replaying(&self) -> bool {
        self.tr.on
    }

    /// `pre` of a fetched instruction that meets the replay's next entry (the common
    /// case of [`Pipe::replay_pre`], for the replayed step: `cpu/replay_step.rs`): opens
    /// its access record and returns true; else changes nothing (the general step then
    /// tries the alternative or ends the replay). Returns the entry's index for
    /// [`Pipe::replay_leave_applied`].
    #[inline(always)]
    pub(crate) fn replay_enter(&mut self, key: u64, st: u32, s: &Static) -> Option<u32> {
        let i = self.tr.i;
        if !self.fits_pre(i, key, st, true) {
            return None;
        }
        if s.mem {
            self.ram = 0;
            self.n_ext = 0;
            self.ext_sig = 0;
        }
        Some(i)
    }

    /// `post` of a replayed step (`cpu/replay_step.rs`): the replay's check and apply
    /// inline, the rest of [`Pipe::post`] (the entry's alternative, the end of the
    /// replay, the general path after a peripheral-bus write ended it) out of line.
    /// Returns whether the replay goes on, and whether the step applied entry `i` (then `apply`
    /// alone changed the rule counters, by the entry's counts: [`Pipe::applied_attr`], which
    /// the step log reads). `i` is `replay_enter`'s entry: while the
    /// replay is on, execution leaves `tr.i` alone (only `pre`/`post` and a replay's
    /// end move it, and a peripheral-bus write in the step ends the replay), so it need
    /// not be read again.
    #[inline(always)]
    pub(crate) fn replay_leave_applied(&mut self, i: u32, s: &Static, flow: u64, key: u64) -> (bool, bool) {
        if self.tr.on {
            debug_assert_eq!(i, self.tr.i, "the replay moved during execution");
            if self.fits_post(i, s, flow) {
                self.apply(i);
                return (true, true);
            }
        }
        self.post_out_of_line(s, flow, key);
        (self.tr.on, false)
    }

    /// The rule counts applying entry `i` adds (`apply`): how many, the first, and those
    /// after it (the memo copy's, read only when there are some), in rule order (as the
    /// memo recorded them: `post_record`).
    #[inline(always)]
    pub(crate) fn applied_attr(&self, i: u32) -> (u8, (u8, u32), &[(u8, u32)]) {
        let i = i as usize & (POOL - 1);
        let e = &self.tr.steps[i];
        let more: &[(u8, u32)] = if e.n_attr > 1 { &self.tr.memos[i].attr[1..e.n_attr as usize] } else { &[] };
        (e.n_attr, (e.attr_r, e.attr_n), more)
    }

    #[inline(never)]
    fn post_out_of_line(&mut self, s: &Static, flow: u64, key: u64) {
        self.post(s, flow, key);
    }

    /// (The entry's input identity is the state's: it follows the entry applied last,
    /// see `cpu/trace.rs`.)
    #[inline(always)]
    fn fits_pre(&self, i: u32, key: u64, st: u32, fetched: bool) -> bool {
        let e = self.tr.step(i);
        debug_assert!(i & (POOL as u32 - 1) == 0 || e.in_id == self.cur_id_now(), "a link to another state");
        e.key == key && fetched && st & e.ce_mask == 0
    }

    /// The pool entry applied last and its alternative successor (index + 1), if any.
    #[inline(always)]
    fn alt_of_last(&self) -> Option<(u32, u32)> {
        let v = self.vslot as usize;
        if v < SLOTS {
            return None; // nothing applied since the replay started at a memo hit
        }
        let p = (v - SLOTS) as u32;
        let a = self.tr.step(p).alt;
        (a != 0).then_some((p, a))
    }

    /// Entry `p`'s alternative successor `a` happened: it goes first from now on.
    #[inline(always)]
    fn take_alt(&mut self, p: u32, a: u32) {
        let e = &mut self.tr.steps[p as usize & (POOL - 1)];
        e.alt = e.link;
        e.link = a;
        self.tr.i = a;
    }

    #[cold]
    #[inline(never)]
    fn alt_pre(&mut self, key: u64, st: u32, fetched: bool) -> bool {
        match self.alt_of_last() {
            Some((p, a)) if self.fits_pre(a, key, st, fetched) => {
                self.take_alt(p, a);
                true
            }
            _ => false,
        }
    }

    /// `post` during a replay: if the instruction in flight met the entry's flow and
    /// data accesses (an instruction without data accesses keeps the record of the last
    /// one that had some, which an earlier check matched), or those of an alternative of
    /// the same instruction from the same state, apply it and follow its link; else end
    /// the replay (the instruction then meets its memo entry as usual).
    #[inline(always)]
    pub(super) fn replay_post(&mut self, s: &Static, flow: u64) -> Option<u64> {
        let i = self.tr.i;
        if self.fits_post(i, s, flow) {
            return Some(self.apply(i));
        }
        self.alt_post(s, flow)
    }

    #[inline(always)]
    fn fits_post(&self, i: u32, s: &Static, flow: u64) -> bool {
        let e = self.tr.step(i);
        let data = (e.ram ^ self.ram) as u64 | (e.ext ^ self.ext_sig);
        e.flow as u64 == flow && (!s.mem || data == 0)
    }

    #[cold]
    #[inline(never)]
    fn alt_post(&mut self, s: &Static, flow: u64) -> Option<u64> {
        let e = *self.tr.step(self.tr.i);
        if let Some((p, a)) = self.alt_of_last() {
            let c = self.tr.step(a);
            let same = c.key == e.key && c.in_id == e.in_id && c.ce_mask == e.ce_mask && c.fc == e.fc;
            if same && self.fits_post(a, s, flow) {
                self.take_alt(p, a);
                return Some(self.apply(a));
            }
        }
        self.replay_exit();
        None
    }

    /// Apply entry `i` (the instruction in flight met it) and follow its link.
    #[inline(always)]
    fn apply(&mut self, i: u32) -> u64 {
        let i = i as usize & (POOL - 1);
        let e = &self.tr.steps[i];
        let cost = e.cost as u64;
        self.le += cost;
        // `virt_f` and `cur_id` are left stale: while the replay is on they are the
        // entry's (`replay_sync`), which saves two stores a step.
        self.vslot = (SLOTS + i) as u32;
        // No successor is link 0, the sentinel entry that no instruction meets: the
        // replay then ends at the next `pre`.
        self.tr.i = e.link;
        let n_attr = e.n_attr;
        if n_attr != 0 {
            self.counters[e.attr_r as usize] += e.attr_n as u64;
            if n_attr > 1 {
                self.more_attr(i);
            }
        }
        cost
    }

    /// Is `vslot` a pool entry applied by the replay in progress (so `virt_f` and
    /// `cur_id` are that entry's, not the fields')?
    #[inline(always)]
    fn replay_lazy(&self) -> bool {
        self.tr.on && self.vslot as usize >= SLOTS
    }

    /// The virtual state's `le − next F slot` (see [`Pipe::replay_sync`]).
    #[inline(always)]
    pub(super) fn virt_f_now(&self) -> u64 {
        if self.replay_lazy() {
            self.tr.step(self.vslot - SLOTS as u32).f_rel as u64
        } else {
            self.virt_f
        }
    }

    /// The state identity (see [`Pipe::replay_sync`]).
    #[inline(always)]
    fn cur_id_now(&self) -> u64 {
        if self.replay_lazy() {
            self.tr.step(self.vslot - SLOTS as u32).out_id
        } else {
            self.cur_id
        }
    }

    /// A replay step writes neither `virt_f` nor `cur_id` (`apply`): while the replay is
    /// on, they are those of the entry applied last. Their readers are the scheduler
    /// paths a replay never takes (`deferred`, the memo hit and record: reached only
    /// after `replay_exit`), `f_slot` (which asks [`Pipe::virt_f_now`]), `materialize_now`
    /// and the pipeline's users between execute-loop calls: this writes them back, at
    /// replay exit, at materialisation and at the end of every execute-loop call.
    #[inline(always)]
    pub(crate) fn replay_sync(&mut self) {
        if self.replay_lazy() {
            let e = self.tr.step(self.vslot - SLOTS as u32);
            self.virt_f = e.f_rel as u64;
            self.cur_id = e.out_id;
        }
    }

    /// The rule counts of entry `i` after its first.
    #[cold]
    #[inline(never)]
    fn more_attr(&mut self, i: usize) {
        let m = &self.tr.memos[i & (POOL - 1)];
        for k in 1..m.n_attr as usize {
            let (r, a) = m.attr[k];
            self.counters[r as usize] += a as u64;
        }
    }

    /// End the replay. The virtual state is already the one the last applied entry's
    /// memo hit would have left (each step writes it); the instruction in flight, if it
    /// met the next entry in `pre`, takes that entry's fetch class (harmless between
    /// instructions: `pre` classifies again). Later hits are recorded after the last
    /// applied entry (or after the hit that started the replay).
    #[cold]
    #[inline(never)]
    pub(super) fn replay_exit(&mut self) {
        self.replay_sync();
        let e = self.tr.step(self.tr.i);
        self.fc = e.fc;
        self.f_ce_mask = e.ce_mask;
        self.f_pure = true;
        self.tr.on = false;
        let v = self.vslot;
        if (v as usize) < SLOTS {
            self.tr.rec_slot = v;
            self.tr.rec_pool = NONE;
        } else {
            self.tr.rec_slot = NONE;
            self.tr.rec_pool = v - SLOTS as u32;
        }
    }

    /// A peripheral-bus access of the instruction in flight, before it is made: a write
    /// may change the memory-interface configuration, and so fetch answers
    /// ([`Pipe::trace_reset`]); a read changes nothing the timing keeps.
    #[inline(always)]
    pub(crate) fn periph_access(&mut self, write: bool) {
        if write {
            self.trace_reset();
        }
    }

    /// A peripheral-bus write (fetch answers may change: the memory-interface
    /// configuration lives there), or a single step through the public step API: end any
    /// replay and the chain, forget the kept fetch answer, and read the bus's epoch again
    /// before the next instruction.
    #[inline(always)]
    pub(crate) fn trace_reset(&mut self) {
        if self.tr.on {
            self.replay_exit();
        }
        self.tr.chain_break();
        self.tr.recheck = true;
        self.fa_page = u32::MAX;
    }

    /// The pipeline moves outside `pre`/`post` (an interrupt entry, an RPTS run): end any
    /// replay and the chain (the fetch answers stay).
    #[inline(always)]
    pub(crate) fn trace_break(&mut self) {
        if self.tr.on {
            self.replay_exit();
        }
        self.tr.chain_break();
    }

    /// Start of an execute-loop call: a replay stays on and the fetch answer is kept
    /// while the bus's timing epoch holds (a bus without one may change its answers
    /// between any two calls: a new generation each time).
    #[inline(always)]
    pub(crate) fn begin_call(&mut self, epoch: Option<u64>) {
        if epoch.is_none() || epoch != self.tr.epoch || self.tr.recheck {
            self.epoch_changed(epoch);
        } else if !self.fa_cross {
            self.fa_page = u32::MAX;
        }
        self.resumed += self.tr.on as u64;
    }

    /// [`Pipe::begin_call`] and the re-read after a peripheral-bus write (`pre`).
    #[cold]
    #[inline(never)]
    pub(super) fn epoch_changed(&mut self, epoch: Option<u64>) {
        self.tr.recheck = false;
        if epoch.is_none() || epoch != self.tr.epoch {
            if self.tr.on {
                self.replay_exit();
            }
            self.tr.new_gen();
            self.tr.epoch = epoch;
            self.fa_page = u32::MAX;
        } else if !self.fa_cross {
            self.fa_page = u32::MAX;
        }
    }

    /// After a memo hit (not replayed) of the instruction in flight (`ok`: its fetch
    /// class may be recorded; `flow` its flow kind): start the replay its entry links
    /// to, after joining the chain recorded so far to it; or record the hit.
    #[inline(always)]
    pub(super) fn path_hit(&mut self, ok: bool, flow: u64) {
        if !ok || !self.replay || self.tr.recheck {
            self.tr.chain_break();
            return;
        }
        let sx = self.vslot as usize & (SLOTS - 1);
        let m = &self.memo[sx];
        let l = m.link as usize;
        let live = l != 0 && {
            let p = self.tr.step(l as u32);
            p.gen == self.tr.gen && p.in_id == m.out_id
        };
        if !live && self.tr.rec_slot == NONE && self.tr.rec_pool == NONE {
            // The head of a chain: nothing to link it from.
            self.tr.rec_slot = sx as u32;
            return;
        }
        self.path_record(sx, l as u32, live, flow);
    }

    /// [`Pipe::path_hit`]'s recording: a pool copy of the hit in memo slot `sx` after
    /// the chain's last hit (the one it already leads to if it is this very step), then
    /// the replay of `link` if `live`, else the chain goes on from the copy.
    #[inline(never)]
    fn path_record(&mut self, sx: usize, link: u32, live: bool, flow: u64) {
        if self.tr.full() {
            // A new generation; the chain starts again from the next hit.
            self.tr.new_gen();
            return;
        }
        let ce_mask = if self.f_ce_mask != 0 { St::CE.bits() } else { 0 };
        let (rs, rp) = (self.tr.rec_slot, self.tr.rec_pool);
        let m = self.memo[sx];
        let gen = self.tr.gen;
        let same = |e: &Step, c: &Memo| {
            e.key == m.key
                && e.in_id == m.in_id
                && e.out_id == m.out_id
                && c.sig == m.sig
                && e.ext == m.ext
                && e.flow as u64 == flow
                && e.ce_mask == ce_mask
                && e.gen == gen
        };
        let found = |p: u32| {
            let e = self.tr.step(p);
            [e.link, e.alt].into_iter().find(|&l| l != 0 && same(self.tr.step(l), &self.tr.memos[l as usize & (POOL - 1)]))
        };
        let reuse = if rp != NONE { found(rp) } else { None };
        let (Ok(cost), Ok(f_rel)) = (u16::try_from(m.cost), u16::try_from(m.f_rel)) else {
            self.tr.chain_break();
            return;
        };
        let c = match (rs, rp, reuse) {
            (NONE, NONE, _) => NONE,
            (_, _, Some(l)) => l,
            _ => {
                let w = self.tr.alloc();
                let (r0, a0) = m.attr[0];
                self.tr.steps[w as usize & (POOL - 1)] = Step {
                    key: m.key,
                    in_id: m.in_id,
                    ext: m.ext,
                    out_id: m.out_id,
                    ram: (m.sig >> 32) as u32,
                    cost,
                    f_rel,
                    link: 0,
                    alt: 0,
                    ce_mask,
                    gen,
                    attr_n: a0,
                    flow: flow as u8,
                    n_attr: m.n_attr,
                    attr_r: r0,
                    fc: (m.sig & 0xF) as u8,
                };
                self.tr.memos[w as usize & (POOL - 1)] = m;
                if rp != NONE {
                    let e = &mut self.tr.steps[rp as usize & (POOL - 1)];
                    e.alt = e.link;
                    e.link = w;
                }
                if rs != NONE {
                    self.memo[rs as usize & (SLOTS - 1)].link = w;
                }
                w
            }
        };
        if live {
            if c != NONE {
                self.tr.steps[c as usize & (POOL - 1)].link = link;
            }
            self.tr.chain_break();
            self.tr.on = true;
            self.tr.i = link;
            self.replays += 1;
        } else {
            self.tr.rec_slot = sx as u32;
            self.tr.rec_pool = c;
        }
    }
}
