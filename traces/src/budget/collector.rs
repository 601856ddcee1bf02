//! [`BudgetCollector`]: the sink that follows ISR invocations through the event stream,
//! profiles their cycles by function and line, counts pipeline rules and samples, and
//! builds the [`BudgetReport`].

use super::*;

#[derive(Clone, Debug)]
struct Open {
    n: u64,
    vector: u8,
    counted: bool,
    asserted: Cycle,
    taken: Cycle,
    first: Option<Cycle>,
    path0: bool,
}

#[derive(Clone, Copy, Default)]
struct Prof {
    cycles: u64,
    isr: u64,
    n: u64,
}

#[derive(Clone, Copy, Default)]
struct RuleCount {
    hits: u64,
    cycles: u64,
    isr_hits: u64,
    isr_cycles: u64,
}

const MAX_NEST: usize = 64;

/// Collects the budget from the event stream (a [`Sink`]). Memory: fixed tables sized by
/// the function and line tables, plus value → count maps (see the module docs).
pub struct BudgetCollector {
    cfg: BudgetConfig,
    rule: PathRule,
    known: HashMap<u32, u32>,
    /// Function table sorted by start; index = position.
    funcs: Vec<(u32, u32)>,
    func_order: Vec<usize>,
    /// Line table sorted by address, with the end of each entry's extent.
    lines: Vec<(u32, u32)>,
    line_order: Vec<usize>,
    /// The last `funcs` and `lines` entries found (tried first: see `find_from`).
    last_at: (usize, usize),
    fprof: Vec<Prof>,
    lprof: Vec<Prof>,
    /// Self cycles per function (+1 for "other") of the open outermost invocation.
    cur: Vec<u64>,
    worst: Option<(Invocation, Vec<u64>)>,
    stack: Vec<Open>,
    taken: u64,
    latency: Dist,
    service: Dist,
    response: Dist,
    path: [(Dist, Dist, Dist); 2],
    overruns: [u64; 2],
    samples: u64,
    lost: u64,
    late: u64,
    lost_idle: u64,
    late_idle: u64,
    /// (taken, RETI) of the last outermost invocation that ended.
    last_closed: Option<(u64, u64)>,
    instructions: u64,
    icycles: u64,
    isr_icycles: u64,
    /// Per rule id (index), grown to the largest id seen; ids with no hits are not reported.
    rules: Vec<RuleCount>,
    log: Vec<Invocation>,
}

impl BudgetCollector {
    pub fn new(cfg: BudgetConfig, rule: PathRule) -> Self {
        let mut func_order: Vec<usize> = (0..cfg.functions.len()).collect();
        func_order.sort_by_key(|&i| (cfg.functions[i].1, cfg.functions[i].2));
        let funcs: Vec<(u32, u32)> = func_order
            .iter()
            .map(|&i| (cfg.functions[i].1, cfg.functions[i].2))
            .collect();
        let mut line_order: Vec<usize> = (0..cfg.lines.len()).collect();
        line_order.sort_by_key(|&i| cfg.lines[i].0);
        let starts: Vec<u32> = line_order.iter().map(|&i| cfg.lines[i].0).collect();
        let lines = starts
            .iter()
            .enumerate()
            .map(|(k, &a)| {
                let mut end = starts.get(k + 1).copied().unwrap_or(u32::MAX);
                if let Some(f) = find(&funcs, a) {
                    end = end.min(funcs[f].1);
                }
                (a, end)
            })
            .collect();
        let nf = funcs.len();
        let nl = cfg.lines.len();
        BudgetCollector {
            cfg,
            rule,
            known: HashMap::new(),
            funcs,
            func_order,
            lines,
            line_order,
            last_at: (0, 0),
            fprof: vec![Prof::default(); nf],
            lprof: vec![Prof::default(); nl],
            cur: vec![0; nf + 1],
            worst: None,
            stack: Vec::with_capacity(8),
            taken: 0,
            latency: Dist::default(),
            service: Dist::default(),
            response: Dist::default(),
            path: Default::default(),
            overruns: [0; 2],
            samples: 0,
            lost: 0,
            late: 0,
            lost_idle: 0,
            late_idle: 0,
            last_closed: None,
            instructions: 0,
            icycles: 0,
            isr_icycles: 0,
            rules: Vec::new(),
            log: Vec::new(),
        }
    }

    /// Finished invocations, if [`BudgetConfig::keep_invocations`] was set.
    pub fn invocations(&self) -> &[Invocation] {
        &self.log
    }

    fn measured(&self, v: u8) -> bool {
        self.cfg.vectors.is_empty() || self.cfg.vectors.contains(&v)
    }

    fn path_hit(&mut self, e: &Event) -> bool {
        match &mut self.rule {
            PathRule::None => false,
            PathRule::Executed(r) => match e {
                Event::Instr(i) => r.iter().any(|r| r.contains(&i.pc)),
                _ => false,
            },
            PathRule::ValueChanged(r) => match e {
                Event::Bus(b) if r.iter().any(|r| r.contains(&b.addr)) => {
                    let prev = self.known.insert(b.addr, b.value);
                    b.dir == Dir::Write && prev != Some(b.value)
                }
                _ => false,
            },
            PathRule::Custom(f) => f(e),
        }
    }

    /// Values seen outside invocations still set the baseline for `ValueChanged`.
    fn observe(&mut self, e: &Event) {
        if let (PathRule::ValueChanged(r), Event::Bus(b)) = (&self.rule, e) {
            if r.iter().any(|r| r.contains(&b.addr)) {
                self.known.insert(b.addr, b.value);
            }
        }
    }

    /// The instruction's part of [`Sink::event`]: a path hit inside an invocation (an
    /// instruction never sets a `ValueChanged` baseline), then the profiles.
    #[inline(always)]
    fn instr_event(&mut self, i: &Instr) {
        if !self.stack.is_empty() {
            let hit = match &mut self.rule {
                PathRule::None | PathRule::ValueChanged(_) => false,
                PathRule::Executed(r) => r.iter().any(|r| r.contains(&i.pc)),
                PathRule::Custom(f) => f(&Event::Instr(*i)),
            };
            if hit {
                if let Some(top) = self.stack.last_mut() {
                    top.path0 = true;
                }
            }
        }
        self.instr(i);
    }

    #[inline(always)]
    fn instr(&mut self, i: &Instr) {
        if let Some(top) = self.stack.last_mut() {
            if top.first.is_none() {
                top.first = Some(i.cycle);
            }
            self.counts::<true>(i);
        } else {
            self.counts::<false>(i);
        }
    }

    /// [`Sink::instrs`]: no invocation starts or ends within a run of instructions, so
    /// the one open (if any) is asked once: its path hit (the rule asked of every
    /// instruction, in order, as [`Sink::event`] would) and its first instruction.
    fn instr_run(&mut self, is: &[Instr]) {
        let Some(i0) = is.first() else { return };
        if self.stack.is_empty() {
            for i in is {
                self.counts::<false>(i);
            }
            return;
        }
        let hit = match &mut self.rule {
            PathRule::None | PathRule::ValueChanged(_) => false,
            PathRule::Executed(r) => is.iter().any(|i| r.iter().any(|r| r.contains(&i.pc))),
            PathRule::Custom(f) => is.iter().fold(false, |h, i| f(&Event::Instr(*i)) | h),
        };
        for i in is {
            self.counts::<true>(i);
        }
        if let Some(top) = self.stack.last_mut() {
            top.path0 |= hit;
            if top.first.is_none() {
                top.first = Some(i0.cycle);
            }
        }
    }

    /// An instruction's counts and profiles (`ISR`: an invocation is open).
    #[inline(always)]
    fn counts<const ISR: bool>(&mut self, i: &Instr) {
        self.instructions += 1;
        let c = i.cycles as u64;
        self.icycles += c;
        if ISR {
            self.isr_icycles += c;
        }
        let f = find_from(&self.funcs, i.pc, &mut self.last_at.0);
        if let Some(f) = f {
            let p = &mut self.fprof[f];
            p.cycles += c;
            p.n += 1;
            if ISR {
                p.isr += c;
            }
        }
        if let Some(l) = find_from(&self.lines, i.pc, &mut self.last_at.1) {
            let p = &mut self.lprof[l];
            p.cycles += c;
            p.n += 1;
            if ISR {
                p.isr += c;
            }
        }
        if ISR {
            let k = f.unwrap_or(self.funcs.len());
            self.cur[k] += c;
        }
        if i.rule != NO_RULE {
            let id = i.rule as usize;
            if id >= self.rules.len() {
                // (bounded: ids are u16)
                self.rules.resize(id + 1, RuleCount::default());
            }
            let r = &mut self.rules[id];
            r.hits += 1;
            r.cycles += i.stall as u64;
            if ISR {
                r.isr_hits += 1;
                r.isr_cycles += i.stall as u64;
            }
        }
    }

    fn reti(&mut self, r: &Reti) {
        let Some(o) = self.stack.pop() else { return };
        if self.stack.is_empty() {
            self.last_closed = Some((o.taken, r.cycle));
        }
        let first = o.first.unwrap_or(r.cycle);
        let inv = Invocation {
            n: o.n,
            vector: o.vector,
            asserted: o.asserted,
            taken: o.taken,
            first,
            reti: r.cycle,
            path0: o.path0,
        };
        // The outer invocation also took this one's path (it contains it).
        if o.path0 {
            if let Some(outer) = self.stack.last_mut() {
                outer.path0 = true;
            }
        }
        if o.counted {
            let (l, s, rs) = (inv.latency(), inv.service(), inv.response());
            self.latency.add(l);
            self.service.add(s);
            self.response.add(rs);
            let p = if inv.path0 { 0 } else { 1 };
            self.path[p].0.add(l);
            self.path[p].1.add(s);
            self.path[p].2.add(rs);
            if rs > self.cfg.period_cycles {
                self.overruns[p] += 1;
            }
            if self.cfg.keep_invocations {
                self.log.push(inv);
            }
            if self.stack.is_empty() && self.worst.as_ref().is_none_or(|(w, _)| rs > w.response()) {
                match &mut self.worst {
                    Some((w, prof)) => {
                        *w = inv;
                        prof.copy_from_slice(&self.cur);
                    }
                    None => self.worst = Some((inv, self.cur.clone())),
                }
            }
        }
        if self.stack.is_empty() {
            self.cur.iter_mut().for_each(|c| *c = 0);
        }
    }

    /// The report, with the board's sample counters if given (else counted from events).
    pub fn report(&self, board: Option<BoardCounters>) -> BudgetReport {
        let cfg = &self.cfg;
        let period = cfg.period_cycles;
        let response = self.response.stats();
        let worst_resp = response.max;
        let headroom = period as i64 - worst_resp as i64;
        BudgetReport {
            clock: cfg.clock.clone(),
            cycle_ns: cfg.cycle_ns,
            period_cycles: period,
            vectors: cfg.vectors.clone(),
            invocations: self.service.n,
            unfinished: self.stack.iter().filter(|o| o.counted).count() as u64,
            latency: self.latency.stats(),
            service: self.service.stats(),
            response,
            latency_histogram: self.latency.histogram(cfg.bin_cycles),
            service_histogram: self.service.histogram(cfg.bin_cycles),
            paths: self.path_reports(),
            overruns: self.overruns[0] + self.overruns[1],
            headroom_cycles: headroom,
            headroom_pct: if period > 0 {
                100.0 * headroom as f64 / period as f64
            } else {
                0.0
            },
            mean_load_pct: if period > 0 {
                100.0 * response.mean / period as f64
            } else {
                0.0
            },
            samples: self.samples_report(board),
            worst: self.worst_report(),
            instructions: self.instructions,
            instruction_cycles: self.icycles,
            isr_instruction_cycles: self.isr_icycles,
            functions: self.function_profiles(),
            lines: self.line_profiles(),
            rules: self.rule_reports(),
            reference: self.reference_comparison(),
            facts: Vec::new(),
        }
    }

    /// Sample counts: the board's counters when given (the idle shares from events, capped
    /// by them), else those counted from events.
    fn samples_report(&self, board: Option<BoardCounters>) -> Samples {
        match board {
            Some(b) => Samples {
                converted: b.samples,
                late: b.late,
                lost: b.lost,
                late_isr_idle: self.late_idle.min(b.late),
                lost_isr_idle: self.lost_idle.min(b.lost),
                source: "board",
            },
            None => Samples {
                converted: self.samples,
                late: self.late,
                lost: self.lost,
                late_isr_idle: self.late_idle,
                lost_isr_idle: self.lost_idle,
                source: "events",
            },
        }
    }

    /// The two paths' statistics (path 0: the rule matched; path 1: it did not).
    fn path_reports(&self) -> Vec<PathReport> {
        (0..2)
            .map(|p| PathReport {
                name: self.cfg.path_names[p].clone(),
                invocations: self.path[p].1.n,
                latency: self.path[p].0.stats(),
                service: self.path[p].1.stats(),
                response: self.path[p].2.stats(),
                overruns: self.overruns[p],
            })
            .collect()
    }

    /// Name of profile slot `k`: a function in start order, or "(other)" past the table.
    fn function_name(&self, k: usize) -> String {
        if k < self.funcs.len() {
            self.cfg.functions[self.func_order[k]].0.clone()
        } else {
            "(other)".into()
        }
    }

    /// The worst invocation, its cycles by function (most first) and the named functions'
    /// shares.
    fn worst_report(&self) -> Option<Worst> {
        let cfg = &self.cfg;
        self.worst.as_ref().map(|(w, prof)| {
            let svc = w.service().max(1) as f64;
            let mut functions: Vec<Share> = prof
                .iter()
                .enumerate()
                .filter(|(_, &c)| c > 0)
                .map(|(k, &c)| Share {
                    name: self.function_name(k),
                    cycles: c,
                    share: c as f64 / svc,
                    known: true,
                })
                .collect();
            functions.sort_by(|a, b| b.cycles.cmp(&a.cycles).then(a.name.cmp(&b.name)));
            let named = cfg
                .named
                .iter()
                .map(|n| {
                    let ks: Vec<usize> = (0..self.funcs.len())
                        .filter(|&k| &self.function_name(k) == n)
                        .collect();
                    let c: u64 = ks.iter().map(|&k| prof[k]).sum();
                    Share {
                        name: n.clone(),
                        cycles: c,
                        share: c as f64 / svc,
                        known: !ks.is_empty(),
                    }
                })
                .collect();
            Worst {
                n: w.n,
                vector: w.vector,
                asserted: w.asserted,
                first: w.first,
                reti: w.reti,
                latency: w.latency(),
                service: w.service(),
                response: w.response(),
                path: cfg.path_names[if w.path0 { 0 } else { 1 }].clone(),
                functions,
                named,
            }
        })
    }

    /// One profile per function of the table, in start order.
    fn function_profiles(&self) -> Vec<FunctionProfile> {
        (0..self.funcs.len())
            .map(|k| {
                let (name, start, end) = &self.cfg.functions[self.func_order[k]];
                let p = self.fprof[k];
                FunctionProfile {
                    name: name.clone(),
                    start: *start,
                    end: *end,
                    cycles: p.cycles,
                    isr_cycles: p.isr,
                    instructions: p.n,
                }
            })
            .collect()
    }

    /// One row per source line that ran, by lowest address: a line's code may be in several
    /// pieces (a loop's test after its body); `addr` is its lowest address.
    fn line_profiles(&self) -> Vec<LineProfile> {
        let cfg = &self.cfg;
        let mut by_line: BTreeMap<(&str, u32), LineProfile> = BTreeMap::new();
        for k in (0..self.lines.len()).filter(|&k| self.lprof[k].n > 0) {
            let (addr, file, line) = &cfg.lines[self.line_order[k]];
            let p = self.lprof[k];
            let e = by_line.entry((file.as_str(), *line)).or_insert_with(|| LineProfile {
                file: file.clone(),
                line: *line,
                addr: *addr,
                cycles: 0,
                isr_cycles: 0,
                instructions: 0,
            });
            e.addr = e.addr.min(*addr);
            e.cycles += p.cycles;
            e.isr_cycles += p.isr;
            e.instructions += p.n;
        }
        let mut lines: Vec<LineProfile> = by_line.into_values().collect();
        lines.sort_by_key(|l| l.addr);
        lines
    }

    /// The pipeline rules that fired, by id, named from the configuration's rule table.
    fn rule_reports(&self) -> Vec<RuleReport> {
        self.rules
            .iter()
            .enumerate()
            .filter(|(_, c)| c.hits > 0)
            .map(|(id, c)| {
                let id = id as u16;
                let info = self.cfg.rules.iter().find(|r| r.id == id);
                RuleReport {
                    id,
                    name: info.map(|r| r.name.clone()).unwrap_or_default(),
                    confirmed: info.is_some_and(|r| r.confirmed),
                    hits: c.hits,
                    cycles: c.cycles,
                    isr_hits: c.isr_hits,
                    isr_cycles: c.isr_cycles,
                }
            })
            .collect()
    }

    /// This run's service cycles beside the configured reference figure, if any: all
    /// invocations, and path 0 with the share at or below the figure.
    fn reference_comparison(&self) -> Option<ReferenceComparison> {
        let cfg = &self.cfg;
        cfg.reference.clone().map(|figure| {
            let d = &self.path[0].1;
            let below: u64 = d.m.range(..=figure.cycles).map(|(_, &c)| c).sum();
            ReferenceComparison {
                service: self.service.stats(),
                path: cfg.path_names[0].clone(),
                path_service: d.stats(),
                path_at_or_below: if d.n > 0 { below as f64 / d.n as f64 } else { 0.0 },
                figure,
            }
        })
    }
}

impl BudgetCollector {
    /// Was an ISR invocation running in cycle `c`? Board events can reach the collector
    /// after the CPU events of the same slice, so the last closed invocation counts too.
    fn isr_running_at(&self, c: u64) -> bool {
        if self.stack.first().is_some_and(|o| o.taken <= c) {
            return true;
        }
        self.last_closed.is_some_and(|(a, b)| a <= c && c < b)
    }
}

/// Index of the range in `t` (sorted by start, half-open) containing `a`: the last range
/// starting at or before `a`, if it extends past `a`.
fn find(t: &[(u32, u32)], a: u32) -> Option<usize> {
    let k = t.partition_point(|&(s, _)| s <= a);
    (k > 0 && a < t[k - 1].1).then(|| k - 1)
}

/// [`find`] trying entry `*last` first, which answers when it is the last entry starting at
/// or below `a` (consecutive instructions mostly stay in one function and one line);
/// `*last` follows that entry, also when `a` is past its extent (code outside the table,
/// such as a kernel's own loop, then stays as cheap).
fn find_from(t: &[(u32, u32)], a: u32, last: &mut usize) -> Option<usize> {
    let k = *last;
    if k < t.len() && t[k].0 <= a && t.get(k + 1).is_none_or(|n| n.0 > a) {
        return (a < t[k].1).then_some(k);
    }
    let k = t.partition_point(|&(s, _)| s <= a);
    if k == 0 {
        return None;
    }
    *last = k - 1;
    (a < t[k - 1].1).then(|| k - 1)
}

impl Sink for BudgetCollector {
    fn event(&mut self, e: &Event) {
        if let Event::Instr(i) = e {
            self.instr_event(i);
            return;
        }
        if !self.stack.is_empty() && self.path_hit(e) {
            if let Some(top) = self.stack.last_mut() {
                top.path0 = true;
            }
        } else if self.stack.is_empty() {
            self.observe(e);
        }
        match e {
            Event::IrqTaken(t) => {
                let counted = self.measured(t.vector);
                if self.stack.len() < MAX_NEST {
                    self.stack.push(Open {
                        n: self.taken,
                        vector: t.vector,
                        counted,
                        asserted: t.asserted,
                        taken: t.cycle,
                        first: None,
                        path0: false,
                    });
                }
                self.taken += 1;
            }
            Event::Reti(r) => self.reti(r),
            Event::DmSample(d) => {
                self.samples += 1;
                if d.late {
                    self.late += 1;
                    self.late_idle += u64::from(!self.isr_running_at(d.cycle));
                }
            }
            Event::DmLost(l) => {
                self.lost += 1;
                self.lost_idle += u64::from(!self.isr_running_at(l.cycle));
            }
            _ => {}
        }
    }

    fn instrs(&mut self, is: &[Instr]) {
        self.instr_run(is);
    }

    fn finish(&mut self) -> io::Result<()> {
        Ok(())
    }

    /// The budget never looks at the registers an instruction wrote.
    fn wants_registers(&self) -> bool {
        false
    }

    /// Its path rules `None` and `Executed` read only the instruction fields (the others
    /// look at bus accesses or at any event).
    fn instr_fields_only(&self) -> bool {
        matches!(self.rule, PathRule::None | PathRule::Executed(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn find_ranges() {
        let t = [(10, 20), (20, 25), (30, 40)];
        assert_eq!(find(&t, 9), None);
        assert_eq!(find(&t, 10), Some(0));
        assert_eq!(find(&t, 20), Some(1));
        assert_eq!(find(&t, 25), None);
        assert_eq!(find(&t, 39), Some(2));
        assert_eq!(find(&t, 40), None);
    }

    #[test]
    fn find_from_agrees_with_find_whatever_it_tried_first() {
        // Overlapping and equal starts too: the answer is the last entry starting at or below.
        let t = [(10, 20), (10, 30), (20, 25), (30, 40), (35, 36)];
        for last in 0..t.len() + 1 {
            for a in 0..45 {
                let mut l = last;
                assert_eq!(find_from(&t, a, &mut l), find(&t, a), "a = {a}, last = {last}");
            }
        }
    }

    #[test]
    fn find_from_keeps_the_entry_below_a_gap() {
        let t = [(10, 20), (30, 40)];
        let mut l = 1;
        // 25 is past entry 0's extent: no answer, but entry 0 is the one to try next
        assert_eq!(find_from(&t, 25, &mut l), None);
        assert_eq!(l, 0);
        assert_eq!(find_from(&t, 26, &mut l), None);
        assert_eq!(find_from(&t, 15, &mut l), Some(0));
        assert_eq!(find_from(&t, 45, &mut l), None);
        assert_eq!(l, 1);
        // below every entry: no answer, the last tried stays
        assert_eq!(find_from(&t, 5, &mut l), None);
        assert_eq!(l, 1);
        assert_eq!(find_from(&t, 30, &mut l), Some(1));
        // a walk over every address, `l` carried along, answers as `find`
        let mut l = 0;
        for a in (0..50).chain((0..50).rev()) {
            assert_eq!(find_from(&t, a, &mut l), find(&t, a), "a = {a}");
        }
    }
}
