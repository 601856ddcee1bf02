//! Memory resources: the occupancy windows of the on-chip RAM blocks and the buses
//! (two accesses a cycle per RAM block, one bus cycle of `1 + wait` per external access;
//! reference timing §2.3, §3).

use crate::bus::Port;

// ------------------------------------------------------------------ resources

/// Index of a resource window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(crate) enum Res {
    Ram0 = 0,
    Ram1 = 1,
    Local = 2,
    Global = 3,
    Periph = 4,
    /// On-chip, no contention modelled (boot ROM).
    None = 5,
}

impl Res {
    #[inline(always)]
    pub(super) fn from(v: u8) -> Res {
        match v {
            0 => Res::Ram0,
            1 => Res::Ram1,
            2 => Res::Local,
            3 => Res::Global,
            4 => Res::Periph,
            _ => Res::None,
        }
    }
}

#[inline]
pub(super) fn res_of(p: Port) -> Res {
    match p {
        Port::Ram0 => Res::Ram0,
        Port::Ram1 => Res::Ram1,
        Port::Local(_) => Res::Local,
        Port::Global(_) => Res::Global,
        Port::Peripheral => Res::Periph,
        Port::Rom => Res::None,
    }
}

/// Occupancy of one resource over 64 cycles from `base`: bit k of `m1` = at least one
/// access in cycle base+k, of `m2` = a second one (RAM blocks only; `m2 ⊆ m1`).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Window {
    pub(super) base: u64,
    pub(super) m1: u64,
    pub(super) m2: u64,
}

/// Queries beyond this offset from `base` move the window.
pub(super) const WIN_FIT: u64 = 40;

impl Window {
    /// Make cycle `t` addressable (offset < `WIN_FIT`), dropping history before `floor`
    /// only (no future query is below it). A span beyond the window (a stall of more
    /// than ~40 cycles between an instruction's fetch and its last access) forgets the
    /// oldest entries: an approximation that only matters for such stalls.
    #[inline(always)]
    pub(super) fn fit(&mut self, t: u64, floor: u64) -> u32 {
        let k = t.wrapping_sub(self.base);
        if k < WIN_FIT {
            return k as u32;
        }
        self.refit(t, floor)
    }

    #[cold]
    #[inline(never)]
    pub(super) fn refit(&mut self, t: u64, floor: u64) -> u32 {
        if t < self.base {
            // Only after a rebase of the whole pipeline: start afresh.
            *self = Window { base: t, m1: 0, m2: 0 };
            return 0;
        }
        // Keep history back to `floor` when it fits, else as much as fits.
        let lo = t - (WIN_FIT - 8);
        let nb = floor.clamp(lo, t).max(self.base);
        let sh = nb - self.base;
        if sh >= 64 {
            self.m1 = 0;
            self.m2 = 0;
        } else {
            self.m1 >>= sh;
            self.m2 >>= sh;
        }
        self.base = nb;
        (t - nb) as u32
    }

    /// The last cycle with a booking, if any.
    pub(super) fn last_booked(&self) -> Option<u64> {
        (self.m1 != 0).then(|| self.base + 63 - self.m1.leading_zeros() as u64)
    }

    /// First cycle ≥ t with room for `n` (1 or 2) more RAM accesses; books them.
    #[inline(always)]
    pub(super) fn take_ram(&mut self, t: u64, n: u32, floor: u64) -> u64 {
        let k = self.fit(t, floor);
        let busy = if n == 1 { self.m2 } else { self.m1 };
        let k2 = k + (!(busy >> k)).trailing_zeros();
        if k2 >= 60 {
            return self.take_ram_far(t + (k2 - k) as u64, n, floor);
        }
        let bit = 1u64 << k2;
        if n == 1 {
            if self.m1 & bit != 0 {
                self.m2 |= bit;
            } else {
                self.m1 |= bit;
            }
        } else {
            self.m1 |= bit;
            self.m2 |= bit;
        }
        self.base + k2 as u64
    }

    #[cold]
    #[inline(never)]
    pub(super) fn take_ram_far(&mut self, t: u64, n: u32, floor: u64) -> u64 {
        self.refit(t, floor);
        self.take_ram(t, n, floor)
    }

    /// Room for `n` RAM accesses at exactly cycle t?
    #[inline(always)]
    pub(super) fn ram_room(&mut self, t: u64, n: u32, floor: u64) -> bool {
        let k = self.fit(t, floor);
        let busy = if n == 1 { self.m2 } else { self.m1 };
        (busy >> k) & 1 == 0
    }

    /// Book cycle t on a one-access resource if it is free.
    #[inline(always)]
    pub(super) fn try_take1(&mut self, t: u64, floor: u64) -> bool {
        let k = self.fit(t, floor);
        let bit = 1u64 << k;
        if self.m1 & bit == 0 {
            self.m1 |= bit;
            true
        } else {
            false
        }
    }

    /// First cycle s ≥ t such that cycles s..s+d are free on a one-access resource;
    /// books them (at most the window's reach for very long accesses) and returns s.
    #[inline(always)]
    pub(super) fn take_bus(&mut self, t: u64, d: u32, floor: u64) -> u64 {
        let k = self.fit(t, floor);
        if d == 1 {
            let k2 = k + (!(self.m1 >> k)).trailing_zeros();
            if k2 < 60 {
                self.m1 |= 1u64 << k2;
                return self.base + k2 as u64;
            }
        }
        self.take_bus_slow(t, d, floor)
    }

    #[inline(never)]
    pub(super) fn take_bus_slow(&mut self, t: u64, d: u32, floor: u64) -> u64 {
        let db = d.clamp(1, 20);
        let run = (1u64 << db) - 1;
        let mut s = t;
        loop {
            let mut k = self.fit(s, floor);
            if k + db >= 62 {
                k = self.refit(s + db as u64 + 2, floor);
                let _ = k;
                continue;
            }
            let occ = (self.m1 >> k) & run;
            if occ == 0 {
                self.m1 |= run << k;
                return self.base + k as u64;
            }
            // Skip past the last busy cycle inside the run.
            let last = 63 - occ.leading_zeros();
            s = self.base + (k + last + 1) as u64;
        }
    }
}

