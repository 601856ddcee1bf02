//! ISR cycles counted again from the instruction events alone ([`IsrCounter`],
//! [`isr_cycles_from_instructions`]) and the cross-check against the collector's
//! invocations ([`cross_check`]).

use super::*;

/// ISR cycles counted from instruction events alone (no `IrqTaken`/`Reti`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct IsrCount {
    /// Cycle of the ISR's first instruction.
    pub first: Cycle,
    /// End of its last instruction (`cycle + cycles` of the RETI or of its last delay slot).
    pub end: Cycle,
    /// Sum of the `cycles` of its instructions (nested ISRs included).
    pub sum: u64,
    pub instructions: u64,
}

impl IsrCount {
    pub fn span(&self) -> u64 {
        self.end - self.first
    }
}

#[derive(Clone, Copy, Debug)]
struct PendingEnd {
    slots: u8,
    conditional: bool,
    /// PC that follows if the RETI (or its last slot) falls through.
    fall_through: u32,
    end: Cycle,
}

/// Streaming form of [`isr_cycles_from_instructions`] (a [`Sink`]; reads `Instr` only).
#[derive(Clone, Debug, Default)]
pub struct IsrCounter {
    entries: Vec<u32>,
    open: Vec<IsrCount>,
    pending: Option<PendingEnd>,
    done: Vec<IsrCount>,
}

impl IsrCounter {
    /// `entries`: the ISR entry addresses (the vector table's targets, e.g. `c_int04`).
    pub fn new(entries: &[u32]) -> Self {
        IsrCounter {
            entries: entries.to_vec(),
            ..Default::default()
        }
    }

    fn close(&mut self, end: Cycle) {
        if let Some(mut c) = self.open.pop() {
            c.end = end;
            self.done.push(c);
        }
    }

    pub fn instr(&mut self, i: &Instr) {
        // A conditional RETI whose condition we cannot see: it returned if the next
        // instruction is not the one after it.
        if let Some(p) = self.pending {
            if p.slots == 0 {
                self.pending = None;
                if !p.conditional || i.pc != p.fall_through {
                    self.close(p.end);
                }
            }
        }
        if self.entries.contains(&i.pc) {
            self.open.push(IsrCount {
                first: i.cycle,
                ..Default::default()
            });
        }
        if self.open.is_empty() {
            return;
        }
        for c in &mut self.open {
            c.sum += i.cycles as u64;
            c.instructions += 1;
        }
        let end = i.cycle + i.cycles as u64;
        match &mut self.pending {
            Some(p) => {
                p.slots -= 1;
                p.fall_through = i.pc.wrapping_add(1);
                p.end = end;
                if p.slots == 0 && !p.conditional {
                    self.pending = None;
                    self.close(end);
                }
            }
            None => {
                if let Some((slots, uncond)) = reti_word(i.word) {
                    if slots == 0 && uncond {
                        self.close(end);
                    } else {
                        self.pending = Some(PendingEnd {
                            slots,
                            conditional: !uncond,
                            fall_through: i.pc.wrapping_add(1),
                            end,
                        });
                    }
                }
            }
        }
    }

    /// Completed invocations in order of completion (an inner one before its outer one).
    /// A conditional RETI at the very end of the stream is taken as returning.
    pub fn finish_counts(mut self) -> Vec<IsrCount> {
        if let Some(p) = self.pending.take() {
            if p.slots == 0 {
                self.close(p.end);
            }
        }
        self.done
    }

    pub fn counts(&self) -> &[IsrCount] {
        &self.done
    }
}

impl Sink for IsrCounter {
    fn event(&mut self, e: &Event) {
        if let Event::Instr(i) = e {
            self.instr(i);
        }
    }
    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Count ISR invocations and their cycles from the instruction events alone: an
/// invocation starts at an instruction whose PC is one of `entries` and ends with the
/// RETIcond that returns (recognised from the word, [`reti_word`]; a RETIcondD after its
/// three delay slots; a conditional one when the next instruction does not fall through).
pub fn isr_cycles_from_instructions<'a>(
    events: impl IntoIterator<Item = &'a Event>,
    entries: &[u32],
) -> Vec<IsrCount> {
    let mut c = IsrCounter::new(entries);
    for e in events {
        c.event(e);
    }
    c.finish_counts()
}

/// Compare the collector's invocations (kept with [`BudgetConfig::keep_invocations`]) with
/// counts from [`isr_cycles_from_instructions`]: same number, and for each (both sorted by
/// first instruction) the same first cycle, `service == span` and `service == sum` (the
/// instructions account for every ISR cycle). Returns the mismatches.
pub fn cross_check(invocations: &[Invocation], counts: &[IsrCount]) -> Result<(), Vec<String>> {
    let mut errs = Vec::new();
    if invocations.len() != counts.len() {
        errs.push(format!(
            "{} invocations in the report, {} counted from instructions",
            invocations.len(),
            counts.len()
        ));
    }
    let mut inv: Vec<&Invocation> = invocations.iter().collect();
    inv.sort_by_key(|i| i.first);
    let mut cnt: Vec<&IsrCount> = counts.iter().collect();
    cnt.sort_by_key(|c| c.first);
    for (i, c) in inv.iter().zip(cnt.iter()) {
        if i.first != c.first {
            errs.push(format!(
                "invocation #{}: first instruction at {} in the report, {} counted",
                i.n, i.first, c.first
            ));
            continue;
        }
        if i.service() != c.span() {
            errs.push(format!(
                "invocation #{}: service {} cycles, instructions span {}",
                i.n,
                i.service(),
                c.span()
            ));
        }
        if i.service() != c.sum {
            errs.push(format!(
                "invocation #{}: service {} cycles, instruction cycles sum to {}",
                i.n,
                i.service(),
                c.sum
            ));
        }
    }
    if errs.is_empty() {
        Ok(())
    } else {
        Err(errs)
    }
}
