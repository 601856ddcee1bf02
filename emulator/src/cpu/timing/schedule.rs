//! The general scheduler: F and D (fetch classes, interlocks), the post-execution
//! scheduling of R and E, transfers and the interrupt entry.

use super::*;
use crate::bus::{AccessKind, AccessTiming, Bus};
use crate::regs::St;

impl Pipe {

    /// Is the scheduling of the instruction in flight deferred to `post` (a memo may
    /// replay it)? Nothing between `pre` and `post` changes the answer.
    #[inline(always)]
    pub(super) fn deferred(&self) -> bool {
        self.virt || (self.cur_id != 0 && self.fast)
    }

    /// The scheduling part of [`Pipe::pre`] (the fetch already classified as `fc`).
    #[inline(always)]
    pub(super) fn pre_sched(&mut self, s: &Static, fc: u8) {
        if self.lock {
            let h = self.defs;
            let ilk = (s.use_ as u64 & (h | h >> 32) & 0x1FFF) | (s.modm as u64 & (h >> 16) & 0x1FFF);
            if ilk == 0 && fc != FC_SLOW {
                return;
            }
            self.unlock();
        }
        self.pre_general(s, fc);
    }

    /// F and D on the resource windows (the general path).
    #[inline(always)]
    pub(super) fn pre_general(&mut self, s: &Static, fc: u8) {
        let bf = self.bd;
        self.floor = bf;
        let floor = bf;
        let df = match fc {
            FC_NONE => bf,
            FC_RAM0 | FC_RAM1 => {
                let t = self.win[(fc - FC_RAM0) as usize].take_ram(bf, 1, floor);
                if t != bf {
                    self.f_wait = 0;
                    self.f_rule = RuleId::RamDual;
                }
                t
            }
            FC_SLOW => {
                let at = self.f_at;
                self.fetch_bus_slow(at, bf)
            }
            r => {
                // Zero-wait external fetch on bus `r - FC_BUS`.
                let w = &mut self.win[(r - FC_BUS) as usize & 7];
                if w.try_take1(bf, floor) {
                    bf
                } else {
                    let s = w.take_bus(bf, 1, floor);
                    self.f_wait = 0;
                    self.f_rule = RuleId::BusSerial;
                    s
                }
            }
        };
        self.schedule_fd(s, bf, df);
    }

    /// The F slot of the instruction being classified (internal time).
    #[inline(always)]
    pub(super) fn f_slot(&self) -> u64 {
        if self.virt {
            self.le - self.virt_f_now()
        } else if self.lock {
            self.le - 2
        } else {
            self.bd
        }
    }

    /// A fetch outside on-chip RAM: the cache (external memory with CE = 1), else a
    /// bus: `FC_NONE` (hit), `FC_BUS + r` (zero-wait external bus r) or `FC_SLOW`
    /// (anything else; the answer kept in `f_at`).
    #[inline(always)]
    pub(super) fn fetch_class<B: Bus>(&mut self, bus: &mut B, pc: u32, st: u32) -> u8 {
        let cacheable = pc.wrapping_sub(0x0010_0000) >= 0x0020_0000;
        let ce = st & St::CE.bits();
        // Not replayable when the cache's state (changed by every fetch) decides.
        self.f_pure = !(cacheable && ce != 0);
        if !self.f_pure && self.icache.fetch(pc, st & St::CF.bits() != 0) {
            return FC_NONE;
        }
        let at = if pc >> 10 == self.fa_page { self.fa_at } else { self.fetch_answer(bus, pc) };
        if at.wait == 0 && at.port.is_external() {
            self.f_ce_mask = if cacheable { St::CE.bits() } else { 0 };
            // A path records the class only if the answer holds for the generation.
            self.f_pure &= self.fa_cross;
            return FC_BUS + res_of(at.port) as u8;
        }
        self.f_pure = false; // the answer (strobe, wait states) is not in the class
        self.f_at = at;
        FC_SLOW
    }

    /// Ask the bus how the fetch at `pc` is served, and keep a local- or global-bus
    /// answer for the rest of its 1024-word page until [`Pipe::trace_reset`] (a
    /// peripheral-bus write) or, unless the bus calls it stable, the end of the
    /// execute-loop call (`Pipe::begin_call`): the fetch-answer exception of the timing
    /// protocol on [`Bus`] — an external page's answer depends only on the
    /// memory-interface configuration, which changes only through the peripheral bus or
    /// between calls. A fast path: off with the others.
    #[inline(never)]
    pub(super) fn fetch_answer<B: Bus>(&mut self, bus: &mut B, pc: u32) -> AccessTiming {
        bus.set_now(self.f_slot().saturating_sub(T0)); // a fresh pipeline's first F slot is at −2
        let at = bus.access_timing(pc, AccessKind::Fetch);
        self.fa_cross = bus.timing_epoch().is_none() || bus.timing_stable(pc);
        if self.fast && at.port.is_external() {
            self.fa_page = pc >> 10;
            self.fa_at = at;
        }
        at
    }

    /// D and the earliest R of the instruction whose F slot was `bf` and whose fetch
    /// ended at `df`.
    #[inline(always)]
    pub(super) fn schedule_fd(&mut self, s: &Static, bf: u64, df: u64) {
        self.floor = bf;
        let nominal = (bf + 1).max(self.br);
        let mut bd = (df + 1).max(self.br);
        self.push_fetch = bd - nominal;
        let h = self.defs;
        if (s.use_ as u64 & (h | h >> 32) & 0x1FFF) | (s.modm as u64 & (h >> 16) & 0x1FFF) != 0 {
            let b0 = bd;
            bd = self.interlock(s, bd);
            self.push_reg = bd - b0;
        } else {
            self.push_reg = 0;
        }
        self.cur_bd = bd;
        let br = (bd + 1).max(self.be);
        self.cur_br = br;
    }

    #[inline(never)]
    pub(super) fn fetch_bus_slow(&mut self, at: AccessTiming, bf: u64) -> u64 {
        let floor = self.floor;
        self.f_wait = at.wait as u64;
        self.f_rule = RuleId::BusSerial;
        match res_of(at.port) {
            Res::None => bf + at.wait as u64,
            r @ (Res::Ram0 | Res::Ram1) => {
                self.f_rule = RuleId::RamDual;
                self.win[r as usize].take_ram(bf, 1, floor) + at.wait as u64
            }
            r => {
                let d = 1 + at.wait;
                let s = self.win[r as usize].take_bus(bf, d, floor);
                s + d as u64 - 1
            }
        }
    }

    /// D start after the register interlocks (slow path).
    #[cold]
    #[inline(never)]
    pub(super) fn interlock(&mut self, s: &Static, bd: u64) -> u64 {
        let mut t = bd;
        let mut why = RuleId::RegConflict;
        for (bits, be, le) in [(self.defs as u32, self.be, self.le), ((self.defs >> 32) as u32, self.be2, self.le2)] {
            let def = (bits & 0x1FFF) as u16;
            let early = bits & 0x2000 != 0;
            if s.use_ & def != 0 {
                let avail = if early { be } else { le + 1 };
                if avail > t {
                    t = avail;
                    why = if early { RuleId::RegLda } else { RuleId::RegConflict };
                }
            }
        }
        let rd0 = ((self.defs >> 16) & 0x1FFF) as u16;
        if s.modm & rd0 != 0 && self.be > t {
            t = self.be;
            why = RuleId::RegReadModify;
        }
        self.rule_reg = why;
        t
    }

    /// R and E (lockstep or general path) of the instruction in flight.
    #[inline(always)]
    pub(super) fn post_sched(&mut self, s: &Static, out: Out) -> u64 {
        if self.lock {
            if let Some(cur) = self.cur_sum(s) {
                if self.lock_fits(cur) {
                    self.le += 1;
                    self.sums = ((self.sums << 16) | cur) & 0xFFFF_FFFF_FFFF;
                    self.defs = (self.defs << 32) | s.hist as u64;
                    if out == Out::Next {
                        return 1;
                    }
                    return 1 + self.lock_transfer(s, out);
                }
            }
            self.unlock();
            let fc = self.fc;
            self.pre_general(s, fc);
        }
        self.post_general(s, out)
    }

    /// A transfer that kept the lockstep up to its own E (`le`): the refill or the
    /// annulled slots, after which the pipeline is lockstep again with an empty
    /// history. Returns the extra cycles.
    #[inline(never)]
    pub(super) fn lock_transfer(&mut self, s: &Static, out: Out) -> u64 {
        let le = self.le;
        match out {
            Out::Annulled => {
                self.le += 3;
                self.count(RuleId::Annulled, 3);
            }
            _ => {
                let (rule, extra) = match s.kind {
                    Kind::Trap => (RuleId::Trap, 1),
                    Kind::Rpts => (RuleId::RptsSetup, 0),
                    Kind::Rptb => (RuleId::RptbSetup, 0),
                    _ if out == Out::RefillTaken => (RuleId::StdTaken, 0),
                    _ => (RuleId::StdNotTaken, 0),
                };
                self.flush_after(le + extra);
                self.count(rule, 3 + extra);
            }
        }
        self.relock();
        self.le - le
    }

    /// R and E on the resource windows (the general path).
    #[inline(never)]
    pub(super) fn post_general(&mut self, s: &Static, out: Out) -> u64 {
        let br = self.cur_br;
        let le_prev = self.le;
        let bd_prev = self.bd;
        let prev_shaped = bd_prev + 2 == le_prev && self.br + 1 == le_prev && self.be == le_prev;
        let (de, be, data) = if !s.mem || (self.ram == 0 && self.n_ext == 0) {
            // No data access at all: R and E one cycle each.
            let be = (br + 1).max(le_prev + 1);
            (be, be, false)
        } else if let Some(be) = self.data_nominal(br, le_prev) {
            (be, be, false)
        } else {
            let (de, be) = self.data_stages(br, le_prev);
            (de, be, true)
        };
        // Did this instruction keep the lockstep shape (no delay anywhere)?
        let nominal = prev_shaped
            && !data
            && self.push_fetch == 0
            && self.push_reg == 0
            && self.cur_bd == bd_prev + 1
            && de == le_prev + 1
            && be == de;
        let mut le = de;
        let cost_core = le - le_prev;
        if cost_core > 1 {
            self.attribute(cost_core - 1, data);
        }
        // Interlock history.
        self.be2 = self.be;
        self.le2 = self.le;
        self.defs = (self.defs << 32) | s.hist as u64;
        self.bd = self.cur_bd;
        self.br = br;
        self.be = be;
        self.le = le;
        match out {
            Out::Next => {
                let sum = if nominal { self.cur_sum(s) } else { None };
                match sum {
                    Some(sum) => {
                        self.sums = ((self.sums << 16) | sum) & 0xFFFF_FFFF_FFFF;
                        self.streak += 1;
                        if self.streak >= 3 && self.fast && self.le - 2 > self.hold {
                            self.lock = true;
                            self.lock_le = self.le;
                        }
                    }
                    None => self.streak = 0,
                }
            }
            Out::RefillTaken | Out::RefillNotTaken => {
                let (rule, extra) = match s.kind {
                    Kind::Trap => (RuleId::Trap, 1),
                    Kind::Rpts => (RuleId::RptsSetup, 0),
                    Kind::Rptb => (RuleId::RptbSetup, 0),
                    _ if out == Out::RefillTaken => (RuleId::StdTaken, 0),
                    _ => (RuleId::StdNotTaken, 0),
                };
                self.flush_after(le + extra);
                self.count(rule, 3 + extra);
                le = self.le;
                self.relock_held();
            }
            Out::Annulled => {
                let shaped = self.bd + 2 == self.le && self.br + 1 == self.le && self.be == self.le;
                self.bd += 3;
                self.br += 3;
                self.be += 3;
                self.le += 3;
                self.count(RuleId::Annulled, 3);
                le = self.le;
                if shaped {
                    self.relock_held();
                } else {
                    self.streak = 0;
                }
            }
        }
        le - le_prev
    }

    /// Open an interrupt entry acknowledged at internal time `ack` (its vector read and
    /// push are noted like an instruction's accesses).
    pub(crate) fn entry_begin(&mut self, ack: u64) {
        self.unlock();
        self.cur_id = 0;
        self.floor = self.floor.max(ack.min(self.bd));
        self.ram = 0;
        self.n_ext = 0;
        self.ext_sig = 0;
    }

    /// Close the interrupt entry. The instructions already in D, R and E at the
    /// acknowledge complete by `ack + 2` (later if an older access's wait states held
    /// them: the entry waits for them); the entry then reads the vector (`ack + 3`),
    /// pushes the return address (`ack + 4`) and fetches the ISR's first instruction
    /// (`ack + 5`), whose E is at `ack + 8` (rule irq.latency); the accesses' wait states
    /// and conflicts add. Returns the entry's cost.
    pub(crate) fn entry_end(&mut self, ack: u64) -> u64 {
        let le_prev = self.le;
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, (ram >> 24) & 0xFF);
        let mut late = 0u64;
        let mut waits = 0u64;
        let mut conf = 0u64;
        // The vector read follows the E of every instruction already in the pipeline
        // (the interrupted one's E is at `ack + 2` unless held): the entry cannot end
        // before them, nor its cost be negative (`le` going back, irq.entry wrapping).
        let t0 = (ack + 3).max(le_prev + 1);
        let t = t0;
        let mut cur = if r0 + r1 != 0 { self.ram_cycle(t, r0, r1, floor) } else { t };
        conf += cur - t;
        let mut end = cur;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.write {
                continue;
            }
            let (s, l) = self.ext_access(e, cur, floor);
            conf += s - cur;
            waits += e.dur as u64 - 1;
            cur = l + 1;
            end = end.max(l);
        }
        let t = end + 1;
        let mut cur = if w0 + w1 != 0 { self.ram_cycle(t, w0, w1, floor) } else { t };
        conf += cur - t;
        let mut end = cur;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if !e.write {
                continue;
            }
            let (s, l) = self.ext_access(e, cur, floor);
            conf += s - cur;
            waits += e.dur as u64 - 1;
            cur = l + 1;
            end = end.max(l);
        }
        // ISR fetch at max(vector read + 2, after the push).
        let l = (t0 + 1).max(end);
        late += l - (t0 + 1);
        self.flush_after(l);
        self.defs = 0;
        // An instruction in flight at the acknowledge whose R/E an older one's wait
        // states held (its E after `ack + 2`) could book a resource from the ISR's
        // fetch slot on (before the entry waited for its E, `t0`; kept as a guard): the
        // lockstep would not see it (`relock`'s premise), so it waits
        // until the next fetch slot is past the last such booking (the general path sees
        // it in the windows; tests `interrupt_fetch_meets_a_held_write`, `timing_replay`).
        if let Some(t) = self.win.iter().filter_map(|w| w.last_booked()).max() {
            if t >= self.bd {
                self.hold = self.hold.max(t);
            }
        }
        self.relock_held();
        let cost = self.le - le_prev;
        let w = waits.min(late);
        self.count(RuleId::DataWait, w);
        let c = conf.min(late - w);
        self.count(RuleId::BusSerial, c);
        self.count(RuleId::IrqEntry, cost - w - c);
        cost
    }
}
