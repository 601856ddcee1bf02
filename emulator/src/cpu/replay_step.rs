//! The replayed step: the execute loop while a path replay is on (`cpu/trace.rs`).
//!
//! A replayed instruction's whole timing is known before it runs (its pool entry holds
//! the cost, the data-access signature and the successor), so its step needs only what
//! proves the entry applies and what the loop owes every step: the deadline, the
//! interrupt gate, the fetch (its word proves the code did not change), the entry's key
//! and ST.CE, the decoded form, execution, the flow kind and data accesses (`post`'s
//! replay check), and the loop's stops (breakpoints, flag writes, RETI, halt loops).
//! Nothing else of the general step runs: no fetch classification, no held-word test
//! beyond `busy`, none of `pre`'s general path.
//!
//! Whatever this loop does not handle it leaves, before doing anything for that step,
//! to the general loop body (`cpu/run.rs`), which then takes the step as it always
//! did: an acceptable interrupt or IDLE, an RPTS repetition, a fetch that is not plain
//! memory (it is made once, there), an instruction that does not meet the next entry
//! (the entry's alternative, the end of the replay), a decode-cache miss (a breakpoint's
//! entry is poisoned, so breakpoints are seen there too). So both give the same state,
//! step for step (tests `timing_replay`, `chip_fast_forward`, `trace_cross_check`).

use super::cache::{DecodeCache, Table};
use super::run::{reti_exit, Exit};
use super::{flow, Cpu, Flow, NoRecord, Rpts, Stop};
use crate::bus::Bus;

/// The execute loop's locals that a replayed step updates (`run_loop`).
pub(super) struct Locals {
    pub pc: u32,
    pub executed: u64,
    /// Steps taken against `max_instructions` (unused by the chip's runs).
    pub n: u64,
    pub armed: bool,
}

impl Cpu {
    /// Replayed steps while the replay holds; returns the loop's exit, or `None` when
    /// the next step is the general body's (nothing of it done yet). The limits are
    /// `run_loop`'s. (One body, in `run_loop`'s order, so that the two read side by
    /// side: every test and stop here is one of the general body's.)
    #[inline(never)]
    pub(super) fn replay_steps<B: Bus, const CHIP: bool>(
        &mut self,
        cache: &mut Table<'_>,
        bus: &mut B,
        l: &mut Locals,
        max_instructions: u64,
        limit_t: u64,
        log: bool,
    ) -> Option<Exit> {
        let mut rec = NoRecord;
        let mut p = l.pc;
        let mut k = 0u64;
        if !self.pipe.replaying() {
            return None;
        }
        let stop = loop {
            // The loop's own tests (`run_loop`), then the step's start for the bus's
            // timestamps.
            if !CHIP && l.n >= max_instructions {
                break Some(Exit::Limit);
            }
            if !CHIP && self.pipe.le >= limit_t {
                break Some(Exit::CycleLimit);
            }
            let mut c0 = 0;
            if CHIP {
                let dl = bus.deadline();
                let now = self.pipe.cycles();
                if now >= dl && self.loop_fetch_slot() >= dl {
                    break Some(Exit::Deadline);
                }
                bus.set_cycle(now);
                c0 = now;
            }
            let st = self.r[super::num::ST as usize];
            if (st | 1 << 31) & self.int_gate != 0 && (self.idle || self.acceptable_interrupt().is_some()) {
                break None;
            }
            // (An active RPTS implies `busy`, so `rpts` alone tells: one test, not two.)
            if let Rpts::Active { .. } = self.rpts {
                break None;
            }
            let Some(word) = bus.fetch_pure(p) else { break None };
            let slot = DecodeCache::slot(p);
            let key = super::cache::key(p, word);
            if !cache.hit_key(slot, key) {
                break None;
            }
            let tim = cache.timing(slot);
            let Some(i) = self.pipe.replay_enter(key, st, tim) else { break None };
            if !CHIP {
                l.n += 1;
            }
            let (_, instr, pre) = cache.entry(slot);
            let r = match pre {
                Some(m) => self.execute_pre(bus, &mut rec, p, word, m),
                None => self.execute(bus, &mut rec, p, word, instr),
            };
            let flow = match r {
                Ok(flow) => flow,
                Err(Stop) => break Some(Exit::Fault(self.fault)),
            };
            let next = self.sequence(p, flow);
            // (A peripheral-bus write in the step may have ended the replay: `post`
            // then takes its general path.)
            // (The step log takes an applied entry's rule counts from the entry.)
            let (on, applied) = self.pipe.replay_leave_applied(i, tim, flow.kind(), key);
            k += 1;
            if flow.kind() >= super::FLOW_IDLE {
                if flow == Flow::SWI {
                    break Some(Exit::Swi { pc: p });
                }
                self.int_gate = self.interrupt_gate();
            }
            let full = log
                && if applied {
                    self.log.push_counted(c0, self.pipe.cycles(), p, word, self.pipe.applied_attr(i))
                } else {
                    self.log.push(c0, self.pipe.cycles(), p, word, &self.pipe.counters)
                };
            if next == p {
                if let Rpts::Active { .. } = self.rpts {
                    if !CHIP {
                        // The rest of the RPTS in one go, as the general body does.
                        match self.repeat(bus, &mut rec, p, word, instr, pre, tim, max_instructions, &mut l.n, limit_t) {
                            Ok((j, done)) => {
                                k += j;
                                if done {
                                    p = p.wrapping_add(1);
                                }
                            }
                            Err(j) => {
                                k += j;
                                break Some(Exit::Fault(self.fault));
                            }
                        }
                        if !self.pipe.replaying() {
                            break None;
                        }
                        continue;
                    }
                } else if flow::is_halt_loop(instr) && self.acceptable_interrupt().is_none() {
                    break Some(Exit::Halt { pc: p });
                }
            }
            if CHIP {
                if self.flag_write {
                    p = next;
                    break Some(Exit::FlagWrite);
                }
                if self.watch_reti && flow != Flow::NEXT {
                    if let Some(e) = reti_exit(word, flow, p) {
                        p = next;
                        break Some(e);
                    }
                }
            }
            p = next;
            if full {
                break Some(Exit::Deadline);
            }
            if !on {
                break None;
            }
        };
        l.pc = p;
        l.executed += k;
        l.armed |= k != 0;
        stop
    }
}
