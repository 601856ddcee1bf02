//! Time base and event scheduling in exact integer time.
//!
//! The master clock is [`crate::cpu::Cpu::cycles`], counting H1 cycles (CLKIN/2: 40 ns on
//! a 50 MHz C40). Devices with a crystal of their own (an ADC's sample clock, a host link)
//! convert their event numbers to H1 cycles with a [`Rate`]: event `k` lands on cycle
//! `origin + ⌊k·f_H1 / f_dev⌋`, computed afresh from `k` each time (128-bit products), so
//! no error accumulates however long the run.
//!
//! On-chip devices keep one pending time per source in a [`Scheduler`]; the chip asks
//! it for the earliest one and runs the CPU up to it.

/// A device clock in exact integer ratio to the H1 clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rate {
    /// H1 frequency, Hz (or any unit shared with `dev_hz`).
    pub h1_hz: u64,
    /// Device event frequency, same unit.
    pub dev_hz: u64,
    /// Cycle of event 0.
    pub origin: u64,
}

impl Rate {
    /// `dev_hz` events per second against an H1 clock of `h1_hz`, event 0 at `origin`.
    pub fn new(h1_hz: u64, dev_hz: u64, origin: u64) -> Rate {
        assert!(h1_hz > 0 && dev_hz > 0, "rates must be positive");
        Rate { h1_hz, dev_hz, origin }
    }

    /// The cycle event `k` happens on: `origin + ⌊k·h1_hz/dev_hz⌋`.
    pub fn cycle_of(&self, k: u64) -> u64 {
        let t = (k as u128 * self.h1_hz as u128) / self.dev_hz as u128;
        self.origin + t as u64
    }

    /// The number of the first event at or after `cycle` (the inverse of [`Self::cycle_of`]).
    pub fn first_at_or_after(&self, cycle: u64) -> u64 {
        if cycle <= self.origin {
            return 0;
        }
        let d = (cycle - self.origin) as u128;
        // smallest k with ⌊k·h/f⌋ ≥ d  ⇔  k·h ≥ d·f  ⇔  k = ⌈d·f/h⌉
        let k = (d * self.dev_hz as u128).div_ceil(self.h1_hz as u128);
        k as u64
    }
}

/// An event source of the chip (one pending time each).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Source {
    Timer(u8),
    /// DMA channel c (the primary engine).
    Dma(u8),
    /// DMA channel c's auxiliary engine (split mode).
    DmaAux(u8),
    /// Comm port n: the word on the link (either direction) or the token transfer.
    Port(u8),
}

impl Source {
    /// Slot index (also the tie-break order of simultaneous events: timers, then DMA
    /// channels, then auxiliary DMA engines, then ports, lowest number first).
    pub const fn index(self) -> usize {
        match self {
            Source::Timer(n) => n as usize,
            Source::Dma(c) => 2 + c as usize,
            Source::DmaAux(c) => 8 + c as usize,
            Source::Port(n) => 14 + n as usize,
        }
    }
    pub const COUNT: usize = 20;
    pub fn from_index(i: usize) -> Source {
        match i {
            0..=1 => Source::Timer(i as u8),
            2..=7 => Source::Dma((i - 2) as u8),
            8..=13 => Source::DmaAux((i - 8) as u8),
            _ => Source::Port((i - 14) as u8),
        }
    }
}

/// One pending time per [`Source`] (`u64::MAX` = none). Small and fixed: the earliest
/// (ties to the lower slot) is kept with the times, so the chip's question "when is the
/// next event?", asked at every slice boundary, costs a load; it is found afresh (a linear
/// scan) only when the earliest slot moves later or is cancelled.
#[derive(Clone, Debug)]
pub struct Scheduler {
    at: [u64; Source::COUNT],
    /// The earliest time in `at` and its (lowest) slot.
    best: u64,
    best_slot: usize,
}

impl Default for Scheduler {
    fn default() -> Self {
        Scheduler { at: [u64::MAX; Source::COUNT], best: u64::MAX, best_slot: 0 }
    }
}

impl Scheduler {
    pub fn new() -> Self {
        Self::default()
    }
    /// Schedule (or move) the event of `s` to `cycle`.
    pub fn set(&mut self, s: Source, cycle: u64) {
        let i = s.index();
        self.at[i] = cycle;
        if cycle < self.best || (cycle == self.best && i < self.best_slot) {
            self.best = cycle;
            self.best_slot = i;
        } else if i == self.best_slot {
            self.rescan();
        }
    }
    pub fn cancel(&mut self, s: Source) {
        let i = s.index();
        self.at[i] = u64::MAX;
        if i == self.best_slot {
            self.rescan();
        }
    }
    fn rescan(&mut self) {
        // min, then its first slot: two branch-free passes over 20 words
        let best = self.at.iter().copied().fold(u64::MAX, u64::min);
        self.best = best;
        self.best_slot = self.at.iter().position(|&t| t == best).unwrap_or(0);
    }
    /// The pending time of slot `i` (`u64::MAX` = none).
    pub fn at_index(&self, i: usize) -> u64 {
        self.at[i]
    }
    pub fn get(&self, s: Source) -> Option<u64> {
        let t = self.at[s.index()];
        (t != u64::MAX).then_some(t)
    }
    /// The earliest pending time (`u64::MAX` = none).
    #[inline]
    pub fn next_time(&self) -> u64 {
        self.best
    }
    /// The earliest pending event.
    pub fn next(&self) -> Option<(u64, Source)> {
        (self.best != u64::MAX).then(|| (self.best, Source::from_index(self.best_slot)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_is_exact_over_long_runs() {
        // 4 kHz against 25 MHz: 6250 cycles apart exactly.
        let r = Rate::new(25_000_000, 4000, 0);
        assert_eq!(r.cycle_of(1), 6250);
        assert_eq!(r.cycle_of(4000 * 3600), 25_000_000 * 3600);
        // 12.288 MHz / 256 = 48 kHz: 520.833… cycles, floor each time from k.
        let r = Rate::new(25_000_000, 48_000, 7);
        assert_eq!(r.cycle_of(3), 7 + 1562);
        assert_eq!(r.cycle_of(48_000), 7 + 25_000_000);
        for k in [0u64, 1, 2, 5, 999, 48_001, 10_000_000] {
            assert_eq!(r.first_at_or_after(r.cycle_of(k)), k);
            assert_eq!(r.first_at_or_after(r.cycle_of(k) + 1), k + 1);
        }
    }

    #[test]
    fn scheduler_orders_and_breaks_ties_by_slot() {
        let mut s = Scheduler::new();
        assert_eq!(s.next(), None);
        s.set(Source::Port(3), 10);
        s.set(Source::Dma(1), 10);
        s.set(Source::Timer(1), 12);
        assert_eq!(s.next(), Some((10, Source::Dma(1))));
        s.cancel(Source::Dma(1));
        assert_eq!(s.next(), Some((10, Source::Port(3))));
        assert_eq!(s.get(Source::Timer(1)), Some(12));
    }

    /// The kept earliest equals a fresh linear scan after every set and cancel.
    #[test]
    fn kept_earliest_matches_a_scan() {
        let mut s = Scheduler::new();
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let src = Source::from_index((x % Source::COUNT as u64) as usize);
            if x >> 40 & 3 == 0 {
                s.cancel(src);
            } else {
                s.set(src, x >> 48 & 63);
            }
            let mut want = None;
            for i in 0..Source::COUNT {
                let t = s.at_index(i);
                if t != u64::MAX && want.is_none_or(|(b, _)| t < b) {
                    want = Some((t, Source::from_index(i)));
                }
            }
            assert_eq!(s.next(), want);
        }
    }
}
