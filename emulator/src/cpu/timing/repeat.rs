//! RPTS repetitions: the steady state ([`Rep`]) and the classified fast path of the
//! repeated multiply-add ([`RepFast`]).

use super::*;
use crate::bus::{AccessKind, AccessTiming, Bus, Port};

/// The RPTS steady state: once three repetitions in a row had the same accesses (same
/// on-chip blocks, same buses and wait states), the same cost and the same pipeline
/// state relative to their E, every further repetition with the same accesses is that
/// state shifted by the cost: only `le` advances, the rest is shifted once when the
/// steady state ends. Exact, because nothing else enters the pipeline during RPTS (no
/// fetch, no interrupt) and everything older is below the resource floor by then.
#[derive(Clone, Debug)]
pub(super) struct Rep {
    pub(super) on: bool,
    /// `le` when the shift was last applied: the repetitions since then are
    /// `(le − le0) / cost`.
    pub(super) le0: u64,
    pub(super) cost: u64,
    pub(super) ram: u32,
    pub(super) ext: u64,
    pub(super) rel: [u64; 7],
    pub(super) streak: u32,
    pub(super) attr: [(u8, u64); 4],
    pub(super) n_attr: u8,
    /// The classified accesses of `rep_end_classified`, and the same while the steady
    /// state is on (`u64::MAX` when off: no classified pair equals it).
    pub(super) sig: u64,
    pub(super) sig_on: u64,
    /// Per access position: the last external page classified and its class (see
    /// [`Pipe::classify`]).
    pub(super) memo: [(u32, u32); 2],
}

impl Default for Rep {
    fn default() -> Self {
        Rep {
            on: false,
            le0: 0,
            cost: 0,
            ram: 0,
            ext: 0,
            rel: [0; 7],
            streak: 0,
            attr: [(0, 0); 4],
            n_attr: 0,
            sig: 0,
            sig_on: u64::MAX,
            memo: [(u32::MAX, 0); 2],
        }
    }
}

/// The RPTS steady state as loop locals: `le`, the classified-access signature that
/// takes the fast step, and its cost.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RepFast {
    /// `le` after the last repetition scheduled by the pipe; the loop's repetitions
    /// since then all took the steady state (`cost` each).
    pub(super) le0: u64,
    pub(super) sig_on: u64,
    pub(super) cost: u64,
    /// Per access position: the last external page classified and its class.
    pub(super) memo: [(u32, u32); 2],
}

impl RepFast {
    /// The class of access `nth` at `addr` (see [`Pipe::classify`]) when known without
    /// asking the bus.
    #[inline(always)]
    pub(crate) fn class(&self, addr: u32, nth: usize) -> Option<u32> {
        let off = addr.wrapping_sub(0x002F_F800);
        if off < 0x800 {
            return Some(1 + (off >> 10));
        }
        let m = self.memo[nth & 1];
        if m.0 == addr >> 10 {
            Some(m.1)
        } else {
            None
        }
    }

    /// Does the repetition with classified reads `c1`, `c2` take the steady state? If
    /// not, call [`Pipe::rep_slow`].
    #[inline(always)]
    pub(crate) fn steady(&self, c1: u32, c2: u32) -> bool {
        ((c1 as u64) << 32) | c2 as u64 == self.sig_on
    }

    /// How many repetitions (counted from `k` = the repetitions already in `le0`) may
    /// run before the cycle limit `limit_t` or the `budget`: with the steady state on,
    /// as many as start before the limit; otherwise one at a time.
    #[inline(always)]
    pub(crate) fn kmax(&self, k: u64, budget: u64, limit_t: u64) -> u64 {
        if self.le0 >= limit_t {
            return k.min(budget);
        }
        let n = if self.sig_on != u64::MAX { (limit_t - self.le0).div_ceil(self.cost.max(1)) } else { 1 };
        budget.min(k.saturating_add(n))
    }
}

impl Pipe {

    // ------------------------------------------------------------ per instruction

    // ------------------------------------------------------------ RPTS repetitions

    /// Open the access record of an RPTS repetition (no fetch; its D/R/E are scheduled
    /// by [`Pipe::rep_end`] once the accesses are known).
    #[inline(always)]
    pub(crate) fn rep_begin(&mut self) {
        self.ram = 0;
        self.n_ext = 0;
        self.ext_sig = 0;
    }

    /// Classify one access of an RPTS repetition for [`Pipe::rep_end_classified`]: 1/2
    /// for RAM block 0/1, else `0x8000_0000 | Ext::pack` (asks the bus; see
    /// [`RepFast::class`] for the cheap cases). Within one run of repetitions an
    /// external-memory answer (local or global bus) is reused for the rest of its
    /// 1024-word page (the memory-interface configuration does not change under RPTS);
    /// peripheral-bus accesses are always asked. `nth` is the access's position in the
    /// instruction (for the `set_now` estimate).
    #[inline(never)]
    pub(super) fn classify_bus<B: Bus>(&mut self, bus: &mut B, addr: u32, kind: AccessKind, nth: usize) -> u32 {
        let write = kind == AccessKind::Write;
        bus.set_now(self.le - T0 + write as u64 + nth as u64);
        let at: AccessTiming = bus.access_timing(addr, kind);
        if at.port == Port::Peripheral {
            self.periph_access(write); // as in `note`
        }
        let c = match at.port {
            Port::Ram0 | Port::Ram1 if at.wait == 0 => 1 + res_of(at.port) as u32,
            p => 0x8000_0000 | Ext { res: res_of(p) as u8, write, dur: 1 + at.wait }.pack() as u32,
        };
        if at.port.is_external() {
            self.rep.memo[nth & 1] = (addr >> 10, c);
        }
        c
    }

    /// Record a classified access as [`Pipe::note`] would have.
    #[inline(always)]
    pub(super) fn apply_class(&mut self, c: u32, write: bool) {
        if c & 0x8000_0000 != 0 {
            let e = Ext::unpack((c & 0xFFFF) as u64);
            self.push_ext(Res::from(e.res), e.write, e.dur);
        } else if c != 0 {
            self.ram += 1 << ((c - 1 + 2 * write as u32) * 8);
        }
    }

    /// The steady-state registers of a repetition loop, kept in locals by the loop:
    /// see [`RepFast`].
    #[inline(always)]
    pub(crate) fn rep_fast(&self) -> RepFast {
        RepFast { le0: self.le, sig_on: self.rep.sig_on, cost: self.rep.cost, memo: self.rep.memo }
    }

    /// [`RepFast::class`] did not know: ask the bus (and remember external pages).
    #[inline(never)]
    pub(crate) fn classify_slow<B: Bus>(
        &mut self,
        f: &mut RepFast,
        bus: &mut B,
        addr: u32,
        kind: AccessKind,
        nth: usize,
    ) -> u32 {
        let c = self.classify_bus(bus, addr, kind, nth);
        f.memo = self.rep.memo;
        c
    }

    /// A repetition that is not [`RepFast::steady`], after `fast` steady ones since
    /// `f` was taken: schedule it here and refresh `f`.
    #[inline(never)]
    pub(crate) fn rep_slow(&mut self, f: &mut RepFast, fast: u64, s: &Static, c1: u32, c2: u32) {
        self.le = f.le0 + fast * f.cost;
        self.rep_end_classified(s, c1, c2);
        *f = self.rep_fast();
    }

    /// The loop is done: `fast` steady repetitions since `f` was taken.
    #[inline(always)]
    pub(crate) fn rep_fast_done(&mut self, f: RepFast, fast: u64) {
        self.le = f.le0 + fast * f.cost;
    }

    /// Close an RPTS repetition whose two reads were classified ([`Pipe::classify`]):
    /// the same as noting them and calling [`Pipe::rep_end`], cheaper in the steady
    /// state.
    #[inline(always)]
    pub(crate) fn rep_end_classified(&mut self, s: &Static, c1: u32, c2: u32) {
        let sig = ((c1 as u64) << 32) | c2 as u64;
        if sig == self.rep.sig_on {
            self.le += self.rep.cost;
            return;
        }
        self.rep_begin();
        self.apply_class(c1, false);
        self.apply_class(c2, false);
        self.rep_general(s);
        self.rep.sig = sig;
        self.rep.sig_on = if self.rep.on { sig } else { u64::MAX };
    }

    /// Close an RPTS repetition.
    #[inline(always)]
    pub(crate) fn rep_end(&mut self, s: &Static) {
        if self.rep.on && self.ram == self.rep.ram && self.ext_sig == self.rep.ext {
            self.le += self.rep.cost;
            return;
        }
        self.rep_general(s);
    }

    #[inline(never)]
    pub(super) fn rep_general(&mut self, s: &Static) {
        self.unlock();
        self.cur_id = 0;
        self.rep_flush();
        let snap = self.counters;
        self.schedule_fd(s, self.bd, self.bd);
        let cost = self.post_general(s, Out::Next);
        // No lockstep under RPTS: the steady state below shifts the materialised times.
        self.lock = false;
        self.streak = 0;
        let le = self.le;
        let rel = [
            le - self.bd,
            le - self.br,
            le - self.be,
            le - self.be2.min(le),
            le - self.le2.min(le),
            0,
            0,
        ];
        let mut attr = [(0u8, 0u64); 4];
        let mut n_attr = 0u8;
        let mut fits = true;
        for (k, (&a, &b)) in self.counters.iter().zip(snap.iter()).enumerate() {
            if a != b {
                if (n_attr as usize) < attr.len() {
                    attr[n_attr as usize] = (k as u8, a - b);
                    n_attr += 1;
                } else {
                    fits = false;
                }
            }
        }
        let r = &mut self.rep;
        let same = fits
            && r.ram == self.ram
            && r.ext == self.ext_sig
            && r.rel == rel
            && r.cost == cost
            && r.n_attr == n_attr
            && r.attr == attr;
        if same {
            r.streak += 1;
        } else {
            r.cost = cost;
            r.ram = self.ram;
            r.ext = self.ext_sig;
            r.rel = rel;
            r.streak = 0;
            r.attr = attr;
            r.n_attr = n_attr;
        }
        r.on = r.streak >= 3 && fits && self.fast;
        r.le0 = le;
    }

    /// Apply the shift of the repetitions taken in the steady state.
    #[inline(always)]
    pub(super) fn rep_flush(&mut self) {
        if self.rep.on && self.le != self.rep.le0 {
            self.rep_flush_now();
        }
    }

    #[inline(never)]
    pub(super) fn rep_flush_now(&mut self) {
        let d = self.le - self.rep.le0;
        let n = d / self.rep.cost.max(1);
        self.bd += d;
        self.br += d;
        self.be += d;
        self.floor += d;
        self.be2 += d;
        self.le2 += d;
        for w in &mut self.win {
            w.base += d;
        }
        for k in 0..self.rep.n_attr as usize {
            let (r, a) = self.rep.attr[k];
            self.counters[r as usize] += a * n;
        }
        self.rep.le0 = self.le;
    }

    /// End of an RPTS run of repetitions (last one done, or the loop left early).
    #[inline(always)]
    pub(crate) fn rep_stop(&mut self) {
        self.rep_flush();
        self.rep.on = false;
        self.rep.sig_on = u64::MAX;
        self.rep.streak = 0;
        self.rep.memo = [(u32::MAX, 0); 2];
    }
}
