//! The step log: what the chip's stepping loop reads off every instruction for a trace
//! that needs no more than [`StepRec`]'s fields (the cycle-budget collector), kept by the
//! execute loop itself (`Cpu::run_until_logged`), so such a run keeps the fast path and
//! the replayed step (`cpu/replay_step.rs`) instead of stepping every instruction.
//!
//! Each record is what the stepping loop (`chip/observe.rs`) computes for the step: its
//! first cycle and its cycle count from `Cpu::cycles` before and after it, and the stall
//! and dominant rule from the rule counters before and after it ([`stall_rules`]). The
//! stepping loop takes the system's stall (comm-port READY) after each step; the fast
//! loop only after its last one (a READY wait ends the slice: `cpu::hooks` rule 3), so the
//! last record is completed then ([`StepLog::stalled`]). The log is bounded: a full log
//! ends the slice (the chip then empties it), and it never allocates after its first use.

use super::timing::N_RULES;

/// Records per slice at most: a full log ends the slice (which never changes results:
/// `cpu::hooks`).
pub(crate) const STEP_LOG_CAP: usize = 4096;

/// One logged step: an instruction or an RPTS repetition (interrupt entries, SWI and
/// faults are not instructions the stepping loop reports).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct StepRec {
    /// `cycles` before the step.
    pub c0: u64,
    pub pc: u32,
    pub word: u32,
    /// `cycles` after it minus `c0` (a READY stall after the last step included).
    pub cycles: u32,
    /// Stall cycles: the rules' other than `base` ([`stall_rules`]), plus the READY
    /// stall of the system, if any.
    pub stall: u32,
    /// The READY stall that ended the slice after this step (0 for all but the last).
    pub sys_stall: u32,
    /// The rule that added most (0 = none).
    pub rule: u8,
}

/// The rule counters (`Pipe::counters`) as the last step left them: most steps add to no
/// rule but `base`, and then there is nothing to copy (before each step, as a snapshot
/// would) and one wide compare answers.
#[derive(Clone, Debug)]
pub(crate) struct RuleWatch {
    prev: [u64; N_RULES],
    /// The counters before the last step that changed them, and that step's number
    /// ([`RuleWatch::step`] calls since [`RuleWatch::reset`]), for a stall charged after
    /// it ([`StepLog::stalled`]).
    before_changed: [u64; N_RULES],
    changed_at: u64,
    steps: u64,
}

impl RuleWatch {
    pub(crate) fn new(now: &[u64; N_RULES]) -> Self {
        RuleWatch { prev: *now, before_changed: *now, changed_at: u64::MAX, steps: 0 }
    }

    /// Start from `now` (a new slice).
    pub(crate) fn reset(&mut self, now: &[u64; N_RULES]) {
        self.prev = *now;
        self.changed_at = u64::MAX;
        self.steps = 0;
    }

    /// The step's stall cycles and rule, as [`stall_rules`] from the counters before it.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // indexed on purpose: see below
    pub(crate) fn step(&mut self, now: &[u64; N_RULES]) -> (u64, usize) {
        self.steps += 1;
        // (indexed over the fixed array, not a slice compare: unrolled, no memcmp call)
        let mut d = 0;
        for i in 1..N_RULES {
            d |= self.prev[i] ^ now[i];
        }
        if d == 0 {
            return (0, 0);
        }
        self.changed(now)
    }

    /// [`RuleWatch::step`] for a step that added exactly `first` and `more` (`n` counts
    /// in all, in rule order) to the counters: a replayed step that applied its pool
    /// entry (`Pipe::applied_attr`). The same answer without the compare: the total of
    /// the counts of rules other than `base`, the rule of the largest, the lowest of
    /// equals (the first in rule order), as [`stall_rules`] finds from the counters; and
    /// the watch's counters follow the step's (all but `base`'s, which no answer reads).
    #[inline(always)]
    pub(crate) fn counted(&mut self, n: u8, first: (u8, u32), more: &[(u8, u32)]) -> (u64, usize) {
        self.steps += 1;
        if n == 0 || (n == 1 && first.0 == 0) {
            return (0, 0);
        }
        self.counted_changed(first, more)
    }

    #[cold]
    #[inline(never)]
    fn counted_changed(&mut self, first: (u8, u32), more: &[(u8, u32)]) -> (u64, usize) {
        let before = self.prev;
        let mut total = 0;
        let mut best = (0u64, 0usize);
        for &(r, a) in std::iter::once(&first).chain(more) {
            let (r, a) = (r as usize, a as u64);
            if r == 0 || r >= N_RULES {
                continue;
            }
            self.prev[r] += a;
            total += a;
            if a > best.0 {
                best = (a, r);
            }
        }
        if total != 0 {
            self.before_changed = before;
            self.changed_at = self.steps;
        }
        (total, best.1)
    }

    /// (Out of line: inlined, its loads are shared with the compare above and spilled.)
    #[cold]
    #[inline(never)]
    fn changed(&mut self, now: &[u64; N_RULES]) -> (u64, usize) {
        let r = stall_rules(&self.prev, now);
        self.before_changed = self.prev;
        self.changed_at = self.steps;
        self.prev = *now;
        r
    }

    /// The counters before the last step.
    fn before_last(&self) -> &[u64; N_RULES] {
        if self.changed_at == self.steps {
            &self.before_changed
        } else {
            &self.prev
        }
    }
}

/// The cycles the rules other than `base` added between two counter snapshots, and the
/// rule that added most (its `RuleId` index, the lowest of equals; 0 = none).
pub(crate) fn stall_rules(before: &[u64; N_RULES], after: &[u64; N_RULES]) -> (u64, usize) {
    let mut total = 0;
    let mut best = (0u64, 0usize);
    for i in 1..N_RULES {
        let d = after[i].saturating_sub(before[i]);
        total += d;
        if d > best.0 {
            best = (d, i);
        }
    }
    (total, best.1)
}

/// The log of one slice (see the module doc).
#[derive(Clone, Debug)]
pub(crate) struct StepLog {
    pub recs: Vec<StepRec>,
    pub watch: RuleWatch,
}

impl Default for StepLog {
    fn default() -> Self {
        StepLog { recs: Vec::new(), watch: RuleWatch::new(&[0; N_RULES]) }
    }
}

impl StepLog {
    /// A new slice from the counters `now` (the records of the last one were taken).
    pub(crate) fn begin(&mut self, now: &[u64; N_RULES]) {
        if self.recs.capacity() < STEP_LOG_CAP {
            self.recs = Vec::with_capacity(STEP_LOG_CAP);
        }
        self.recs.clear();
        self.watch.reset(now);
    }

    /// Log the step at `pc` (`word`) that ran from `c0` to `end`, the counters now
    /// `counters`; true when the log is full (the slice ends).
    #[inline(always)]
    pub(crate) fn push(&mut self, c0: u64, end: u64, pc: u32, word: u32, counters: &[u64; N_RULES]) -> bool {
        let sr = self.watch.step(counters);
        self.record(c0, end, pc, word, sr)
    }

    /// [`StepLog::push`] for a step that added exactly the rule counts `attr` (see
    /// [`RuleWatch::counted`]).
    #[inline(always)]
    pub(crate) fn push_counted(&mut self, c0: u64, end: u64, pc: u32, word: u32, attr: (u8, (u8, u32), &[(u8, u32)])) -> bool {
        let sr = self.watch.counted(attr.0, attr.1, attr.2);
        self.record(c0, end, pc, word, sr)
    }

    #[inline(always)]
    fn record(&mut self, c0: u64, end: u64, pc: u32, word: u32, (stall, rule): (u64, usize)) -> bool {
        let r = StepRec {
            c0,
            pc,
            word,
            cycles: (end - c0).min(u32::MAX as u64) as u32,
            stall: stall.min(u32::MAX as u64) as u32,
            sys_stall: 0,
            rule: rule as u8,
        };
        // (never past the capacity: a full log ends the slice before the next push)
        self.recs.push(r);
        self.recs.len() >= STEP_LOG_CAP
    }

    /// The system charged `stall` READY cycles after the last step (`cycles` is now
    /// `end`, the counters `counters`): the stepping loop counts them in that step, its
    /// stall and its rule.
    pub(crate) fn stalled(&mut self, stall: u64, end: u64, counters: &[u64; N_RULES]) {
        let before = *self.watch.before_last();
        let Some(r) = self.recs.last_mut() else { return };
        let (pipe, rule) = stall_rules(&before, counters);
        r.cycles = (end - r.c0).min(u32::MAX as u64) as u32;
        r.stall = (pipe + stall).min(u32::MAX as u64) as u32;
        r.sys_stall = stall.min(u32::MAX as u64) as u32;
        r.rule = rule as u8;
        self.watch.prev = *counters;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counted_answers_as_the_counter_compare_and_the_watch_follows() {
        let mut now = [0u64; N_RULES];
        let mut w = RuleWatch::new(&now);
        // base 4, rules 2 and 5 three each: 6 stall cycles, rule 2 (the lower of equals)
        assert_eq!(w.counted(3, (0, 4), &[(2, 3), (5, 3)]), (6, 2));
        now[0] += 4;
        now[2] += 3;
        now[5] += 3;
        assert_eq!(stall_rules(&[0; N_RULES], &now), (6, 2));
        // the watch holds the counters after the step: an unchanged step compares equal
        assert_eq!(w.step(&now), (0, 0));
        // base alone: no stall, no rule
        assert_eq!(w.counted(1, (0, 1), &[]), (0, 0));
        // one rule, then the compare sees only what came after it
        assert_eq!(w.counted(2, (0, 1), &[(7, 2)]), (2, 7));
        now[7] += 2;
        let before = now;
        now[9] += 1;
        assert_eq!(w.step(&now), (1, 9));
        // and the counters before the last step are those before rule 9's cycle (but
        // `base`'s, which `counted` leaves behind: nothing reads it)
        assert_eq!(w.before_last()[1..], before[1..]);
    }
}
