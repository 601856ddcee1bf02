//! The lockstep fast path (see [`Pipe::lock`]) and time moved from outside: restart,
//! shift, and the rebuild of the general state when the lockstep ends.

use super::*;

impl Pipe {
    /// An empty pipeline whose next fetch is at cycle `cycles − 2` (as after a refill
    /// ending at `cycles`): a fresh CPU, a reset, time advanced from outside.
    pub(crate) fn restart(&mut self, cycles: u64) {
        self.virt = false;
        self.cur_id = 0;
        self.tr.on = false;
        self.tr.chain_break();
        let l = cycles + T0 - 3;
        self.flush_after(l);
        self.defs = 0;
        self.be2 = 0;
        self.le2 = 0;
        self.win = [Window { base: l, m1: 0, m2: 0 }; 5];
        self.floor = l;
        self.hold = 0;
        self.relock();
    }

    /// Time moved on by `d` cycles from outside (a comm-port READY stall or DMA cycle
    /// stealing charged by the chip after a step, the chip's idle fast-forward adding
    /// whole loop passes): every stage time, resource booking and the RPTS steady-state
    /// origin move by `d`, so the pipeline continues exactly as if everything in it had
    /// been held `d` cycles (a held stage holds every stage behind it, reference §2.2).
    /// The state relative to `le` is unchanged, so later costs are those of the
    /// unshifted pipeline: the scheduler only ever compares times with each other.
    pub(crate) fn shift(&mut self, d: u64) {
        self.bd += d;
        self.br += d;
        self.be += d;
        self.le += d;
        self.floor += d;
        self.be2 += d;
        self.le2 += d;
        self.lock_le += d;
        self.hold += d;
        self.cur_bd += d;
        self.cur_br += d;
        self.rep.le0 += d;
        for w in &mut self.win {
            w.base += d;
        }
    }

    /// Pipeline emptied by an instruction whose E ended at `l`: the next fetch is at
    /// l+1, its E at l+4; `le` = l+3 charges the refill to that instruction.
    #[inline(always)]
    pub(super) fn flush_after(&mut self, l: u64) {
        self.bd = l + 1;
        self.br = l + 2;
        self.be = l + 3;
        self.le = l + 3;
    }

    /// After a refill (nothing in flight uses a resource from the next fetch slot on):
    /// lockstep with an empty history.
    #[inline(always)]
    pub(super) fn relock(&mut self) {
        // Older writers cannot stall anything after a refill (≥ 3 cycles of gap), and
        // the lockstep history would misplace their times: forget them.
        self.defs = 0;
        self.sums = 0;
        self.streak = 3;
        self.lock = self.fast;
        // Every booking so far is before the next fetch slot: the windows need no
        // clearing when the lockstep ends.
        self.lock_le = self.le.saturating_sub(3);
    }

    /// [`Pipe::relock`] where an interrupt entry's [`Pipe::hold`] may still bar the
    /// lockstep (not needed from the lockstep itself: it is never on while barred).
    #[inline(always)]
    pub(super) fn relock_held(&mut self) {
        self.relock();
        self.lock &= self.le - 2 > self.hold;
    }

    /// Leave the lockstep state: materialise the stage times and rebuild the windows
    /// from `sums` (only what can still meet a future access: from the next fetch slot
    /// `le − 2` on).
    #[inline(never)]
    pub(crate) fn unlock(&mut self) {
        self.materialize();
        if !self.lock {
            return;
        }
        self.lock = false;
        let le = self.le;
        self.bd = le - 2;
        self.br = le - 1;
        self.be = le;
        self.be2 = le - 1;
        self.le2 = le - 1;
        self.floor = le - 2;
        if le - self.lock_le < 3 {
            // Bookings of the instructions in `sums` may still be in the windows.
            self.win = [Window { base: le - 8, m1: 0, m2: 0 }; 5];
        }
        let s1 = self.sums & 0xFFFF;
        let s2 = (self.sums >> 16) & 0xFFFF;
        let s3 = (self.sums >> 32) & 0xFFFF;
        if s1 != 0 {
            self.book_sum(s1, true, le - 1);
            self.book_sum(s1, false, le);
        }
        if s2 != 0 {
            self.book_sum(s2, true, le - 2);
            self.book_sum(s2, false, le - 1);
        }
        if s3 != 0 {
            self.book_sum(s3, false, le - 2);
        }
    }

    /// Book a [`Sum`]'s reads (or writes) at cycle t.
    pub(super) fn book_sum(&mut self, sum: Sum, reads: bool, t: u64) {
        let floor = self.floor;
        let (ram, buses) = if reads { (sum & 0xF, (sum >> 8) & 7) } else { ((sum >> 4) & 0xF, (sum >> 11) & 7) };
        for b in 0..2 {
            let n = ((ram >> (2 * b)) & 3) as u32;
            if n != 0 {
                self.win[b as usize].take_ram(t, n, floor);
            }
        }
        for k in 0..3 {
            if buses >> k & 1 != 0 {
                self.win[Res::Local as usize + k].take_bus(t, 1, floor);
            }
        }
    }

    /// The [`Sum`] of the instruction in flight, if its accesses fit the lockstep form
    /// (at most 2 per RAM block and stage, zero-wait external accesses, one per bus and
    /// stage).
    #[inline(always)]
    pub(super) fn cur_sum(&self, s: &Static) -> Option<Sum> {
        if !s.mem {
            return Some(0);
        }
        let ram = self.ram;
        let mut sum: Sum = 0;
        if ram != 0 {
            if ram & 0xFCFC_FCFC != 0 {
                return None; // 3 or more in a block
            }
            let r = ram as u64;
            sum = (r & 3) | ((r >> 8 & 3) << 2) | ((r >> 16 & 3) << 4) | ((r >> 24 & 3) << 6);
        }
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.dur != 1 || !(2..=4).contains(&e.res) {
                return None;
            }
            let bit = 1u64 << (8 + (e.res - 2) as u64 + 3 * e.write as u64);
            if sum & bit != 0 {
                return None;
            }
            sum |= bit;
        }
        Some(sum)
    }

    /// The lockstep test of the instruction in flight with access sum `cur`: its fetch
    /// (at le−2, with i−2's reads and i−3's writes) and its reads (at le, with i−1's
    /// writes) have room; its writes (at le+1) meet only younger stages.
    #[inline(always)]
    pub(super) fn lock_fits(&self, cur: Sum) -> bool {
        let s1 = self.sums & 0xFFFF;
        let s2 = (self.sums >> 16) & 0xFFFF;
        let s3 = (self.sums >> 32) & 0xFFFF;
        // Reads of i against writes of i−1, per RAM block (2 bits each) and per bus.
        let r_ram = cur & 0xF;
        let w1 = (s1 >> 4) & 0xF;
        let ok_r = (r_ram & 3) + (w1 & 3) <= 2 && (r_ram >> 2) + (w1 >> 2) <= 2 && (cur >> 8) & (s1 >> 11) & 7 == 0;
        let ok_f = match self.fc {
            FC_NONE => true,
            FC_RAM0 => 1 + (s2 & 3) + ((s3 >> 4) & 3) <= 2,
            FC_RAM1 => 1 + ((s2 >> 2) & 3) + ((s3 >> 6) & 3) <= 2,
            FC_SLOW => false,
            r => {
                let bit = 1u64 << ((r - FC_BUS - Res::Local as u8) & 7);
                ((s2 >> 8) | (s3 >> 11)) & bit == 0
            }
        };
        ok_r && ok_f
    }
}
