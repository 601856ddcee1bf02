//! The data accesses of an instruction: noted during execution, then placed in the R and
//! E stages against the resource windows (on-chip dual access, bus serialisation, wait
//! states) and the cycles attributed to their rules.

use super::*;
use crate::bus::{AccessKind, AccessTiming, Bus, BusError, Port};

impl Pipe {

    /// Note one data access of the instruction in flight (called by the executor before
    /// the access). On-chip RAM is classified here; anything else asks the bus.
    #[inline(always)]
    pub(crate) fn note<B: Bus>(&mut self, bus: &mut B, addr: u32, kind: AccessKind) {
        let off = addr.wrapping_sub(0x002F_F800);
        let write = kind == AccessKind::Write;
        if off < 0x800 {
            self.note_onchip(off, write);
        } else {
            bus.set_now(self.ext_now(write));
            let at: AccessTiming = bus.access_timing(addr, kind);
            self.note_timed(at, write);
        }
    }

    /// A data read of the instruction in flight, noted and made: on-chip RAM classified
    /// here; outside it, the fast path (a plain page the bus serves with its timing from
    /// one lookup, [`Bus::read_plain`]) or else the full path (`access_timing`, then
    /// `read`). Noted exactly as [`Pipe::note`] notes it, before the access.
    #[inline(always)]
    pub(crate) fn read<B: Bus>(&mut self, bus: &mut B, addr: u32) -> Result<u32, BusError> {
        let off = addr.wrapping_sub(0x002F_F800);
        if off < 0x800 {
            self.note_onchip(off, false);
            if let Some((v, _)) = bus.read_plain(addr) {
                return Ok(v);
            }
            return bus.read(addr);
        }
        bus.set_now(self.ext_now(false));
        if let Some((v, at)) = bus.read_plain(addr) {
            self.note_timed(at, false);
            return Ok(v);
        }
        let at = bus.access_timing(addr, AccessKind::Read);
        self.note_timed(at, false);
        bus.read(addr)
    }

    /// [`Pipe::read`] for a data write ([`Bus::write_plain`]).
    #[inline(always)]
    pub(crate) fn write<B: Bus>(&mut self, bus: &mut B, addr: u32, value: u32) -> Result<(), BusError> {
        let off = addr.wrapping_sub(0x002F_F800);
        if off < 0x800 {
            self.note_onchip(off, true);
            if bus.write_plain(addr, value).is_some() {
                return Ok(());
            }
            return bus.write(addr, value);
        }
        bus.set_now(self.ext_now(true));
        if let Some(at) = bus.write_plain(addr, value) {
            self.note_timed(at, true);
            return Ok(());
        }
        let at = bus.access_timing(addr, AccessKind::Write);
        self.note_timed(at, true);
        bus.write(addr, value)
    }

    /// An on-chip RAM access (`off` from the start of block 0).
    #[inline(always)]
    fn note_onchip(&mut self, off: u32, write: bool) {
        self.ram += 1 << (((off >> 10) + 2 * write as u32) * 8);
    }

    /// The estimated start of an external access's stage: R for reads (in a steady
    /// pipeline the cycle the previous instruction's E ended), E for writes, later
    /// accesses of the instruction a cycle later each.
    #[inline(always)]
    fn ext_now(&self, write: bool) -> u64 {
        self.le - T0 + write as u64 + self.n_ext as u64
    }

    /// An access outside the RAM blocks, as the bus timed it.
    #[inline(always)]
    fn note_timed(&mut self, at: AccessTiming, write: bool) {
        match at.port {
            Port::Ram0 | Port::Ram1 => self.note_ram_port(at, write),
            Port::Peripheral => self.note_periph(at, write),
            p => self.push_ext(res_of(p), write, 1 + at.wait),
        }
    }

    /// A peripheral-bus access: a write may change fetch answers (see
    /// [`Pipe::periph_access`]).
    #[cold]
    pub(super) fn note_periph(&mut self, at: AccessTiming, write: bool) {
        self.periph_access(write);
        self.push_ext(Res::Periph, write, 1 + at.wait);
    }

    /// The bus says on-chip RAM for an address outside the RAM blocks (a board remap).
    #[cold]
    pub(super) fn note_ram_port(&mut self, at: AccessTiming, write: bool) {
        let res = res_of(at.port);
        self.ram += 1 << ((res as u32 + 2 * write as u32) * 8);
        if at.wait != 0 {
            self.push_ext(Res::None, write, 1 + at.wait);
        }
    }

    #[inline(always)]
    pub(super) fn push_ext(&mut self, res: Res, write: bool, dur: u32) {
        let n = self.n_ext as u32;
        if n < 4 {
            self.ext_sig |= Ext { res: res as u8, write, dur }.pack() << (16 * n);
            self.n_ext += 1;
        } else {
            self.push_ext_fold(dur);
        }
    }

    /// More than 4 external accesses in one instruction: fold into the last one.
    #[cold]
    pub(super) fn push_ext_fold(&mut self, dur: u32) {
        let mut e = self.ext_at(3);
        e.dur += dur;
        self.ext_sig = (self.ext_sig & 0x0000_FFFF_FFFF_FFFF) | (e.pack() << 48);
    }

    #[inline(always)]
    pub(super) fn ext_at(&self, k: usize) -> Ext {
        Ext::unpack(self.ext_sig >> (16 * k))
    }

    /// The common cases of R and E without conflict: only on-chip accesses, or one
    /// zero-wait external access, each with room in its nominal cycle (reads in R at
    /// `br`, writes in E). Books them and returns the E start, or `None` (nothing
    /// booked) for the general path.
    #[inline(always)]
    pub(super) fn data_nominal(&mut self, br: u64, le_prev: u64) -> Option<u64> {
        let be = (br + 1).max(le_prev + 1);
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, ram >> 24);
        match self.n_ext {
            0 => {
                let ok = (r0 == 0 || self.win[0].ram_room(br, r0, floor))
                    && (r1 == 0 || self.win[1].ram_room(br, r1, floor))
                    && (w0 == 0 || self.win[0].ram_room(be, w0, floor))
                    && (w1 == 0 || self.win[1].ram_room(be, w1, floor));
                if !ok || r0 > 2 || r1 > 2 || w0 > 2 || w1 > 2 {
                    return None;
                }
                if r0 != 0 {
                    self.win[0].take_ram(br, r0, floor);
                }
                if r1 != 0 {
                    self.win[1].take_ram(br, r1, floor);
                }
                if w0 != 0 {
                    self.win[0].take_ram(be, w0, floor);
                }
                if w1 != 0 {
                    self.win[1].take_ram(be, w1, floor);
                }
                Some(be)
            }
            1 if ram == 0 => {
                let e = self.ext_at(0);
                if e.dur != 1 || e.res >= Res::None as u8 {
                    return None;
                }
                let t = if e.write { be } else { br };
                if !self.win[e.res as usize & 7].try_take1(t, floor) {
                    return None;
                }
                Some(be)
            }
            _ => None,
        }
    }

    /// R and E with data accesses (the general path): (E end, E start).
    #[inline(never)]
    pub(super) fn data_stages(&mut self, br: u64, le_prev: u64) -> (u64, u64) {
        let floor = self.floor;
        let ram = self.ram;
        let (r0, r1, w0, w1) = (ram & 0xFF, (ram >> 8) & 0xFF, (ram >> 16) & 0xFF, (ram >> 24) & 0xFF);
        // --- R: on-chip reads in one cycle (each block 2 per cycle), then the external
        // reads one after another on their buses.
        let mut r_conf = 0u64;
        let mut r_wait = 0u64;
        let mut r_bus = 0u64;
        let mut s = br;
        if r0 + r1 != 0 {
            s = self.ram_cycle(br, r0, r1, floor);
            r_conf += s - br;
        }
        // Each external read starts with the stage on its own bus; two on one bus
        // serialise there.
        let mut dr = s;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if e.write {
                continue;
            }
            let (start, end) = self.ext_access(e, s, floor);
            r_bus += start - s;
            r_wait += e.dur as u64 - 1;
            dr = dr.max(end);
        }
        // --- E.
        let be = (dr + 1).max(le_prev + 1);
        let mut w_conf = 0u64;
        let mut w_wait = 0u64;
        let mut w_bus = 0u64;
        let mut de = be;
        if w0 + w1 != 0 {
            let t = self.ram_cycle(be, w0, w1, floor);
            w_conf += t - be;
            de = t;
        }
        let ws = de;
        for k in 0..self.n_ext as usize {
            let e = self.ext_at(k);
            if !e.write {
                continue;
            }
            let (start, end) = self.ext_access(e, ws, floor);
            w_bus += start - ws;
            w_wait += e.dur as u64 - 1;
            de = de.max(end);
        }
        self.stage_causes = [
            (RuleId::DataWait, w_wait),
            (RuleId::BusSerial, w_bus),
            (RuleId::RamDual, w_conf),
            (RuleId::DataWait, r_wait),
            (RuleId::BusSerial, r_bus),
            (RuleId::RamDual, r_conf),
        ];
        (de, be)
    }

    /// First cycle ≥ t where block 0 has room for n0 and block 1 for n1 accesses; books.
    pub(super) fn ram_cycle(&mut self, t: u64, n0: u32, n1: u32, floor: u64) -> u64 {
        let (n0, n1) = (n0.min(2), n1.min(2));
        let mut t = t;
        loop {
            let ok0 = n0 == 0 || self.win[0].ram_room(t, n0, floor);
            let ok1 = n1 == 0 || self.win[1].ram_room(t, n1, floor);
            if ok0 && ok1 {
                if n0 != 0 {
                    self.win[0].take_ram(t, n0, floor);
                }
                if n1 != 0 {
                    self.win[1].take_ram(t, n1, floor);
                }
                return t;
            }
            t += 1;
        }
    }

    /// Book one external access at ≥ t: (start, last cycle).
    pub(super) fn ext_access(&mut self, e: Ext, t: u64, floor: u64) -> (u64, u64) {
        if e.res == Res::None as u8 {
            return (t, t + e.dur as u64 - 1);
        }
        let s = self.win[e.res as usize & 7].take_bus(t, e.dur, floor);
        (s, s + e.dur as u64 - 1)
    }

    /// Spread an instruction's `extra` cycles over the causes, latest stage first (a
    /// delay of an earlier stage only costs what the later stages did not absorb).
    #[cold]
    #[inline(never)]
    pub(super) fn attribute(&mut self, extra: u64, data: bool) {
        let mut left = extra;
        if data {
            let causes = self.stage_causes;
            for (r, n) in causes {
                let k = n.min(left);
                if k != 0 {
                    self.count(r, k);
                    left -= k;
                }
            }
        }
        let k = self.push_reg.min(left);
        if k != 0 {
            let r = self.rule_reg;
            self.count(r, k);
            left -= k;
        }
        let k = self.push_fetch.min(left);
        if k != 0 {
            let w = self.f_wait.min(k);
            if w != 0 {
                self.count(RuleId::FetchWait, w);
            }
            if k > w {
                let r = self.f_rule;
                self.count(r, k - w);
            }
            left -= k;
        }
        // Anything left is a conflict the causes above did not name (an E stage held by
        // the previous instruction's long E, counted with it).
        if left != 0 {
            self.count(RuleId::BusSerial, left);
        }
    }
}
