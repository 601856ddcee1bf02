//! The two on-chip timers (global control, counter, period at 0x100020/24/28 and
//! 0x100030/34/38).
//!
//! Control bits (Helios `c40mmap.m`; C3x guide §12.1 names and meanings, the C4x block is
//! believed identical — RTEMS found only the address different): FUNC 0, I/O 1, DATOUT 2,
//! DATIN 3, GO 6, HLD 7 (0 = hold), C/P 8 (1 = clock mode), CLKSRC 9 (1 = internal),
//! INV 10, TSTAT 11 (read only). 0x2C1 = FUNC|GO|HLD|CLKSRC starts a pulse-mode timer on
//! the internal clock.
//!
//! Counting: the counter advances once per timer clock (internal: f(H1)/2, rules table);
//! when it increments to the period value it is reset to 0 and TSTAT pulses (pulse mode)
//! or toggles (clock mode); a 0→1 of TSTAT is TINTn. A counter above the period counts to
//! 0xFFFFFFFF, wraps and goes on. Period 0 is treated as "no events" [U]. External TCLK
//! is not wired on this chip model: with CLKSRC = 0 the counter holds [U].
//!
//! The counter is not stepped: it is `c0 + (now − t0)/2` from the last rebase, and the
//! next period match is scheduled as an event.

use super::rules::TIMER_CLOCK_DIVIDER as DIV;

pub const GO: u32 = 1 << 6;
pub const HLD: u32 = 1 << 7;
pub const CP: u32 = 1 << 8;
pub const CLKSRC: u32 = 1 << 9;
pub const TSTAT: u32 = 1 << 11;
/// Bits software can write (GO reads back 0, TSTAT is read only).
const WRITABLE: u32 = 0x0000_07BF & !GO;

#[derive(Clone, Debug, Default)]
pub struct Timer {
    ctl: u32,
    period: u32,
    /// Counter value at `t0` (a timer-clock edge).
    c0: u32,
    t0: u64,
    counting: bool,
    tstat: bool,
}

impl Timer {
    pub fn reset(&mut self) {
        *self = Timer::default();
    }

    fn ticks(&self, now: u64) -> u64 {
        if self.counting && now > self.t0 {
            (now - self.t0) / DIV
        } else {
            0
        }
    }

    /// The counter at `now` (never past the next scheduled match).
    pub fn counter(&self, now: u64) -> u32 {
        self.c0.wrapping_add(self.ticks(now) as u32)
    }

    /// Re-base `(c0, t0)` to the last timer-clock edge at or before `now`.
    fn rebase(&mut self, now: u64) {
        let k = self.ticks(now);
        self.c0 = self.c0.wrapping_add(k as u32);
        if self.counting {
            self.t0 += k * DIV;
        } else {
            self.t0 = now;
        }
    }

    pub fn read(&self, reg: u32, now: u64) -> u32 {
        match reg {
            0 => self.ctl | if self.tstat { TSTAT } else { 0 },
            4 => self.counter(now),
            8 => self.period,
            _ => 0,
        }
    }

    pub fn write(&mut self, reg: u32, v: u32, now: u64) {
        match reg {
            0 => {
                self.rebase(now);
                self.ctl = v & WRITABLE;
                if v & GO != 0 {
                    self.c0 = 0;
                    self.t0 = now;
                    self.tstat = false;
                }
                let run = self.ctl & HLD != 0 && self.ctl & CLKSRC != 0;
                if run && !self.counting {
                    self.t0 = now;
                }
                self.counting = run;
            }
            4 => {
                self.rebase(now);
                self.c0 = v;
            }
            8 => {
                self.rebase(now);
                self.period = v;
            }
            _ => {}
        }
    }

    /// The cycle of the next period match, if the timer counts.
    pub fn next_match(&self) -> Option<u64> {
        if !self.counting || self.period == 0 {
            return None;
        }
        let to_go = if self.c0 < self.period {
            (self.period - self.c0) as u64
        } else {
            (1u64 << 32) - self.c0 as u64 + self.period as u64
        };
        Some(self.t0 + to_go * DIV)
    }

    /// H1 cycles between two TINTn while the timer counts with its present period: one
    /// match per `period` timer clocks (f(H1)/2), TINTn at each in pulse mode, at every
    /// second (TSTAT's 0→1) in clock mode (C/P = 1). `None` while it holds or with period 0.
    pub fn tint_interval(&self) -> Option<u64> {
        if !self.counting || self.period == 0 {
            return None;
        }
        let matches = if self.ctl & CP != 0 { 2 } else { 1 };
        Some(u64::from(self.period) * DIV * matches)
    }

    /// The match at `now` (= `next_match()`): counter to 0, TSTAT pulse/toggle. Returns
    /// true if TSTAT went 0→1 (TINTn).
    pub fn on_match(&mut self, now: u64) -> bool {
        self.c0 = 0;
        self.t0 = now;
        if self.ctl & CP != 0 {
            self.tstat = !self.tstat;
            self.tstat
        } else {
            // pulse mode: TSTAT is high for one cycle; as a level it reads 0 again.
            self.tstat = false;
            true
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pulse_mode_period() {
        let mut t = Timer::default();
        t.write(8, 10, 0);
        t.write(0, 0x2C1, 100);
        assert_eq!(t.next_match(), Some(120));
        assert_eq!(t.counter(111), 5);
        assert!(t.on_match(120));
        assert_eq!(t.next_match(), Some(140));
        assert_eq!(t.read(0, 121) & GO, 0);
        // TINT0 every 2 · 10 H1 cycles (the matches at 120, 140 above).
        assert_eq!(t.tint_interval(), Some(20));
    }

    #[test]
    fn clock_mode_interrupts_every_other_period() {
        let mut t = Timer::default();
        t.write(8, 3, 0);
        t.write(0, 0x2C1 | CP, 0);
        assert!(t.on_match(6));
        assert!(!t.on_match(12));
        assert!(t.on_match(18));
        // TINT at 6 and 18: every 12 H1 cycles.
        assert_eq!(t.tint_interval(), Some(12));
        t.write(0, 0x241, 20); // hold
        assert_eq!(t.tint_interval(), None);
    }

    #[test]
    fn hold_and_counter_above_period() {
        let mut t = Timer::default();
        t.write(8, 4, 0);
        t.write(0, 0x2C1, 0);
        t.write(0, 0x241, 5); // HLD = 0: hold (GO set again resets)
        assert_eq!(t.counter(50), 0);
        t.write(0, 0x2C1 & !GO, 7); // resume
        t.write(4, 0xFFFF_FFFE, 7);
        assert_eq!(t.next_match(), Some(7 + 2 * (2 + 4)));
    }
}
