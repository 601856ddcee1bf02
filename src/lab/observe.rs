//! Traces, cycle-budget reports and the cycles-per-ISR line, shared by `run` and `exec`.
//!
//! - `--trace FILE` (repeatable): `.txt` (cycle, PC, word, disassembly, registers changed),
//!   `.jsonl`, `.vcd` (IIOF pins, ISR active), `.json` (Chrome/Perfetto). A full trace
//!   steps every instruction (idle fast-forward is off while it listens).
//! - `--trace-filter SPEC`: comma-separated conditions, all must hold:
//!   `cycles=A..B` (H1 cycles, half-open), `addr=LO..HI` (hex or decimal word addresses),
//!   `sym=NAME` (the function's address range from the COFF symbols; repeatable),
//!   `isrs=N` (the first N ISR invocations) or `isrs=A..B` (invocations A..B, 0-based).
//! - `--budget-report FILE` (repeatable): `.json`, `.txt` or `.svg` (see `c40_traces::budget`).
//!   Without a trace file the chip keeps its fast loop, logging each instruction
//!   (`c40_emulator::chip::observe`, "Logged runs"); [`STEPPING_ENV`] steps every one.
//! - `--fail-over-budget`: exit non-zero when any invocation overruns the sample period
//!   (or a sample is late or lost while an ISR ran). Samples lost while no ISR ran
//!   (interrupts disabled by the program) are reported, not failed.

use std::ops::Range;
use std::path::{Path, PathBuf};

use c40_emulator::chip::{Board, ChipTrace, C40};
use c40_loader::coff::Coff;
use c40_loader::host::output::IsrCycles;
use c40_traces::{sinks, BoardCounters, BudgetCollector, BudgetConfig, BudgetReport, Filter, PathRule, Shared, Sink, Tracer};

use super::desc::ObserveSpec;

/// Functions of a COFF executable: `(name, start, end)`, end exclusive, sorted. A function
/// is a global or static label in a code section; it ends at the next label of its section
/// (or the section's end). Section and file symbols, and labels starting with `.` or `$`,
/// are not functions.
pub fn coff_functions(coff: &Coff) -> Vec<(String, u32, u32)> {
    use c40_loader::coff::symbol::StorageClass;
    let mut v: Vec<(String, u32, usize)> = Vec::new();
    for s in &coff.symbols {
        if s.section <= 0 || !(s.class == StorageClass::C_EXT || s.class == StorageClass::C_STAT) {
            continue;
        }
        let Some(sec) = coff.sections.get(s.section as usize - 1) else {
            continue;
        };
        if s.name.starts_with('.') || s.name.starts_with('$') || s.name == sec.name || !sec.name.starts_with(".text") {
            continue;
        }
        if !(sec.vaddr..sec.vaddr.wrapping_add(sec.size)).contains(&s.value) {
            continue;
        }
        v.push((s.name.clone(), s.value, s.section as usize - 1));
    }
    v.sort_by(|a, b| (a.1, &a.0).cmp(&(b.1, &b.0)));
    v.dedup_by(|b, a| a.1 == b.1);
    let mut out = Vec::with_capacity(v.len());
    for (i, (name, start, sec)) in v.iter().enumerate() {
        let s = &coff.sections[*sec];
        let mut end = s.vaddr.wrapping_add(s.size);
        if let Some(n) = v.get(i + 1) {
            if n.2 == *sec {
                end = end.min(n.1);
            }
        }
        if end > *start {
            out.push((name.clone(), *start, end));
        }
    }
    out
}

/// Line table of a COFF executable (`(addr, file, line)`): the C lines of TI-compiled code
/// from the sections' line-number entries (`c40_loader::coff::line_table`); empty when the
/// executable has none, as the embedded compiler's output.
pub fn coff_lines(coff: &Coff) -> Vec<(u32, String, u32)> {
    c40_loader::coff::line_table(coff).into_iter().map(|l| (l.addr, l.file, l.line)).collect()
}

/// Where an output path will be written, as one key for two spellings of one file
/// (`t.txt`, `./t.txt`, `dir/../t.txt`): the canonical parent directory and the name.
fn output_key(p: &Path) -> PathBuf {
    let name = p.file_name().map(PathBuf::from).unwrap_or_default();
    let parent = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::canonicalize(&parent).unwrap_or(parent).join(name)
}

/// Two `--trace`/`--budget-report` options naming one file: an error before the run (issue
/// #20: the second writer's rename found the first one's file gone).
fn same_output_twice(traces: &[PathBuf], reports: &[PathBuf]) -> Result<(), String> {
    let mut seen: std::collections::HashMap<PathBuf, String> = std::collections::HashMap::new();
    for (opt, p) in traces.iter().map(|p| ("--trace", p)).chain(reports.iter().map(|p| ("--budget-report", p))) {
        let here = format!("{opt} {}", p.display());
        if let Some(first) = seen.insert(output_key(p), here.clone()) {
            return Err(format!("{here}: the same file as {first}; give each output its own file"));
        }
    }
    Ok(())
}

fn parse_num(s: &str) -> Result<u64, String> {
    let s = s.trim();
    let r = if let Some(h) = s.strip_prefix("0x").or_else(|| s.strip_prefix("0X")) {
        u64::from_str_radix(h, 16)
    } else {
        s.parse()
    };
    r.map_err(|_| format!("`{s}` is not a number"))
}

fn parse_range(s: &str) -> Result<Range<u64>, String> {
    let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: expected A..B"))?;
    let (a, b) = (parse_num(a)?, parse_num(b)?);
    if b <= a {
        return Err(format!("`{s}`: empty range"));
    }
    Ok(a..b)
}

/// Parse `--trace-filter`.
pub fn parse_filter(spec: &str, funcs: &[(String, u32, u32)]) -> Result<Filter, String> {
    let mut f = Filter::all();
    let mut addrs: Vec<Range<u32>> = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part.split_once('=').ok_or_else(|| format!("--trace-filter: `{part}`: expected KEY=VALUE"))?;
        let e = |m: String| format!("--trace-filter {part}: {m}");
        match k.trim() {
            "cycles" => f = f.cycles(parse_range(v).map_err(e)?),
            "addr" => {
                let r = parse_range(v).map_err(e)?;
                if r.end > 1 << 32 {
                    return Err(format!("--trace-filter {part}: beyond the 32-bit address space"));
                }
                addrs.push(r.start as u32..r.end as u32);
            }
            "sym" => {
                let n = v.trim();
                let hit = funcs
                    .iter()
                    .find(|(name, ..)| name == n || name.strip_prefix('_') == Some(n))
                    .ok_or_else(|| format!("--trace-filter {part}: no function `{n}` in the executable's symbols"))?;
                addrs.push(hit.1..hit.2);
            }
            "isrs" => {
                if v.contains("..") {
                    f = f.isr_range(parse_range(v).map_err(e)?);
                } else {
                    f = f.first_isrs(parse_num(v).map_err(e)?);
                }
            }
            _ => return Err(format!("--trace-filter: unknown key `{k}` (cycles, addr, sym, isrs)")),
        }
    }
    if !addrs.is_empty() {
        f = f.addr_ranges(addrs);
    }
    Ok(f)
}

/// Set (to anything but `0`), every traced run steps each instruction, even a budget
/// report alone (which otherwise keeps the fast loop): its events, and so its report, are
/// the same either way.
pub const STEPPING_ENV: &str = "C40EMU_BUDGET_STEPPING";

/// The observers of one run.
pub struct Observers {
    pub budget: Option<Shared<BudgetCollector>>,
    pub fail_over_budget: bool,
    pub traced: bool,
}

/// The budget configuration for a kernel: 4 kHz on a 50 MHz C40 (6250 H1 cycles), the
/// COFF functions and lines, the division and square-root routines named, and the
/// identification path = invocations that call `_sqrt` (the modal-parameter step every
/// seed kernel runs only on decimated samples).
/// At another DM rate (`run --fs`) the period is `25 MHz / dm_hz` H1 cycles.
pub fn budget_config(funcs: &[(String, u32, u32)], lines: Vec<(u32, String, u32)>, dm_hz: u32) -> (BudgetConfig, PathRule) {
    let mut named: Vec<String> = ["DIV_F40", "_sqrt"].iter().map(|s| s.to_string()).collect();
    if let Some((n, ..)) = funcs.iter().find(|(n, ..)| n == "NEWTON" || n == "_newton") {
        named.push(n.clone());
    }
    let cfg = BudgetConfig {
        period_cycles: BudgetConfig::period_for(25_000_000, u64::from(dm_hz.max(1))),
        functions: funcs.to_vec(),
        lines,
        named,
        path_names: ["identification (calls _sqrt)".into(), "filter only".into()],
        rules: pipeline_rules(),
        ..BudgetConfig::default()
    };
    let rule = match funcs.iter().find(|(n, ..)| n == "_sqrt") {
        Some((_, a, b)) => PathRule::executed_in(*a..*b),
        None => PathRule::None,
    };
    (cfg, rule)
}

/// The report's own ISR figure for the 2-DOF kernel (§5.4.3), with how it compares with the
/// emulator's (the text of the budget report; STATUS.md has the numbers of the seed run).
pub fn clk_figure() -> c40_traces::ReferenceFigure {
    c40_traces::ReferenceFigure {
        what: "report §5.4.3: the DB40 debugger's ?clk gave the 2-DOF ISR \"approximately 3683 clock cycles\"".into(),
        cycles: 3683,
        notes: vec![
            "units: the report's budget of 12500 \"clock cycles\" is 250 us of 20 ns CLKIN periods (50 MHz); this report counts H1 cycles (CLKIN/2, 40 ns), so the same budget is 6250 here".into(),
            "?clk counts CPU cycles between the two halts of a debugger run [U: DB40's manual not found; TI's C4x debugger's CLK counts instruction cycles]: read as H1, 3683 is 59% of the period, not the 29% of 12500 the report set it against; read as CLKIN periods it would be 1842 H1 cycles, which no identification invocation here comes near".into(),
            "what one ?clk run could not see: it times one invocation with that moment's data; 19 of 20 invocations only filter and decimate (the filter-only path above); in the 20th the Newton loop always makes 11 passes (for(i=0; i<=10; i++) has no exit), DIV_F40's and _sqrt's cycles depend on the operands; the interrupt entry before the ISR's first instruction (latency above) is outside a breakpoint-to-breakpoint count".into(),
            "this model's own footing: the code timed is this project's compiler's (TI cl30 -v40 conventions, no optimisation), not the lab's cl30 output; 0 wait states on the SRAM follow from the inferred [I] GMCR/LMCR decode (facts below); most pipeline rules are modelling decisions (confirmed = no)".into(),
        ],
    }
}

/// The pipeline model's rule table (`cpu::timing::RULES`) for the report: a rule counts as
/// confirmed only when the C4x guide itself states it.
fn pipeline_rules() -> Vec<c40_traces::RuleInfo> {
    use c40_emulator::cpu::timing::{Confirmation, RULES};
    RULES
        .iter()
        .map(|r| c40_traces::RuleInfo {
            id: r.id as u16,
            name: r.name.to_string(),
            confirmed: r.confirmed == Confirmation::C4xGuide,
        })
        .collect()
}

/// Opens the trace files of `paths` (format by extension) as sinks for [`build`]; the text
/// trace names a branch's target function from `coff`'s symbols. The caller's: a run writes
/// no file of its own.
pub fn open_trace_sinks(paths: &[PathBuf], coff: &Coff) -> Result<Vec<Box<dyn Sink>>, String> {
    let funcs = coff_functions(coff);
    let names: std::collections::BTreeMap<u32, String> = funcs.iter().map(|(n, s, _)| (*s, n.clone())).collect();
    let names = std::rc::Rc::new(names);
    // The C line an instruction starts (TI-compiled code with `.line` information).
    let clines: std::collections::BTreeMap<u32, String> =
        coff_lines(coff).into_iter().map(|(addr, f, l)| (addr, format!("{f}:{l}"))).collect();
    let clines = std::rc::Rc::new(clines);
    let mut out = Vec::new();
    for p in paths {
        let names = names.clone();
        let clines = clines.clone();
        // The disassembly, with `<name>` after a branch or call to a function's start.
        let d: sinks::Disasm = Box::new(move |word, pc, out: &mut String| {
            let text = c40_emulator::disasm::disasm_word(word, pc);
            out.push_str(&text);
            let target = text.rsplit([' ', ',']).next().and_then(|t| t.strip_suffix('H'));
            if let Some(n) = target.and_then(|t| u32::from_str_radix(t, 16).ok()).and_then(|a| names.get(&a)) {
                out.push_str(" <");
                out.push_str(n);
                out.push('>');
            }
            if let Some(l) = clines.get(&pc) {
                out.push_str("  ; ");
                out.push_str(l);
            }
        });
        out.push(sinks::open(p, Some(d), 40).map_err(|e| format!("--trace {}: {e}", p.display()))?);
    }
    Ok(out)
}

/// Checks `a`'s options that need no kernel (report formats, a filter without a trace).
pub fn check(a: &ObserveSpec) -> Result<(), String> {
    if a.trace.is_empty() && a.budget_report.is_empty() && !a.fail_over_budget && a.trace_filter.is_some() {
        return Err("--trace-filter needs --trace FILE".into());
    }
    same_output_twice(&a.trace, &a.budget_report)?;
    for p in &a.budget_report {
        let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        if !matches!(ext.as_deref(), Some("json" | "txt" | "text" | "svg")) {
            return Err(format!("--budget-report {}: unknown format (use .json, .txt or .svg)", p.display()));
        }
    }
    Ok(())
}

/// Build the chip trace for `a` (None when nothing was asked for), feeding `sinks` (the
/// trace files, opened by the caller with [`open_trace_sinks`]) through the filter.
/// `source`: the C source and its file name, for a kernel the embedded compiler built
/// (line table, Newton loop). `a.budget` alone gets a lean collector (no profile: ISR
/// statistics, overruns and samples only), which costs little on top of a bare run.
/// `dm_hz`: the DM's sample rate, whose period the budget measures against (`--fs` may
/// choose another than the seed's 4 kHz).
pub fn build(
    a: &ObserveSpec,
    coff: &Coff,
    source: Option<(&str, &str)>,
    sinks: Vec<Box<dyn Sink>>,
    dm_hz: u32,
) -> Result<(Option<ChipTrace>, Observers), String> {
    check(a)?;
    let funcs = coff_functions(coff);
    let mut obs = Observers { budget: None, fail_over_budget: a.fail_over_budget, traced: false };
    if sinks.is_empty() && !a.wants_budget() {
        return Ok((None, obs));
    }
    let filter = match &a.trace_filter {
        Some(s) => parse_filter(s, &funcs)?,
        None => Filter::all(),
    };
    let mut tracer = Tracer::new();
    for s in sinks {
        tracer.add_filtered(s, filter.clone());
        obs.traced = true;
    }
    let full = a.fail_over_budget || a.budget_paths || !a.budget_report.is_empty();
    let (cfg, rule) = if full {
        let mut lines = coff_lines(coff);
        let mut named = Vec::new();
        if let Some((src, file)) = source {
            if lines.is_empty() {
                lines = kernel_lines(src, file, coff);
            }
            named.extend(newton_loop(src, file, &lines));
        }
        let (mut cfg, rule) = budget_config(&funcs, lines, dm_hz);
        if source.is_some_and(|(_, f)| f.starts_with("C40DDOF") && !f.starts_with("C40DDOFF")) {
            cfg.reference = Some(clk_figure());
        }
        for (n, r) in named {
            carve(&mut cfg.functions, &n, r);
            cfg.named.push(n);
        }
        (cfg, rule)
    } else {
        let cfg = BudgetConfig { period_cycles: BudgetConfig::period_for(25_000_000, u64::from(dm_hz.max(1))), ..BudgetConfig::default() };
        (cfg, PathRule::None)
    };
    let b = Shared::new(BudgetCollector::new(cfg, rule));
    tracer.add(b.clone());
    obs.budget = Some(b);
    let mut t = ChipTrace::new(tracer);
    use c40_peripherals::dsplink::{DSPLINK_BASE, DSPLINK_WORDS};
    // DSP-link events only for the trace files (the budget reads none): without them a
    // budget-only run keeps the chip's fast loop (`chip::observe`'s logged runs).
    if obs.traced {
        t.dsplink = Some(DSPLINK_BASE..DSPLINK_BASE + DSPLINK_WORDS);
    }
    // The stepping loop for every instruction anyway: the oracle of the logged runs' test.
    t.stepping = std::env::var_os(STEPPING_ENV).is_some_and(|v| !v.is_empty() && v != "0");
    // Fast-forward skips only main-loop passes: keep it when no trace would show them.
    t.keep_fast_forward = a.trace.is_empty() || filter.isrs.is_some();
    Ok((Some(t), obs))
}

/// The cycles-per-ISR numbers of the run's busiest vector, at the seed's 4 kHz period.
pub fn isr_cycles<B: Board>(chip: &C40<B>) -> Option<(u8, IsrCycles)> {
    isr_cycles_at(chip, 4000)
}

/// The vectors the run took, the busiest first (most taken; of equals, the lower vector).
pub fn isr_vectors_by_use<B: Board>(chip: &C40<B>) -> Vec<u8> {
    let mut v: Vec<u8> = chip.isr_vectors().collect();
    v.sort_by_key(|&v| (std::cmp::Reverse(chip.isr_stats(v).taken), v));
    v
}

/// The cycles-per-ISR numbers of the run's busiest vector, with the period of a DM at `dm_hz`.
pub fn isr_cycles_at<B: Board>(chip: &C40<B>, dm_hz: u32) -> Option<(u8, IsrCycles)> {
    let v = *isr_vectors_by_use(chip).first()?;
    isr_cycles_of(chip, v, dm_hz).map(|c| (v, c))
}

/// The other vectors' numbers, busiest first (a user's kernel with a timer interrupt
/// beside the DM's, say), when the busiest has some; `period` and `overruns` are against
/// [`vector_period`].
pub fn isr_cycles_others<B: Board>(chip: &C40<B>, dm_hz: u32) -> Vec<(u8, IsrCycles)> {
    let vectors = isr_vectors_by_use(chip);
    match vectors.first() {
        Some(&v) if chip.isr_stats(v).service.n > 0 => {
            vectors[1..].iter().filter_map(|&v| isr_cycles_of(chip, v, dm_hz).map(|c| (v, c))).collect()
        }
        _ => Vec::new(),
    }
}

/// The period a vector's ISR must fit: a timer's (TINT0 0x02, TINT1 0x2B) its TINT
/// interval at the last ISR return judged against it ([`C40::timer_isr_judge`]; each
/// return is judged against the interval in force then), else at the end of the run,
/// `None` if it no longer counts; any other vector's the DM's (25 MHz / `dm_hz` H1
/// cycles), the time every ISR shares with the sample ISR.
pub fn vector_period<B: Board>(chip: &C40<B>, v: u8, dm_hz: u32) -> Option<u64> {
    match c40_emulator::chip::timer_of_vector(v) {
        Some(n) => match chip.timer_isr_judge(n) {
            j if j.judged > 0 => Some(j.last_period),
            _ => chip.timer_tint_interval(n),
        },
        None => Some(25_000_000 / u64::from(dm_hz.max(1))),
    }
}

/// A timer vector's shortest and longest TINT interval at its judged returns, when the
/// program changed the period during the run.
fn timer_period_range<B: Board>(chip: &C40<B>, v: u8) -> Option<(u64, u64)> {
    let j = chip.timer_isr_judge(c40_emulator::chip::timer_of_vector(v)?);
    (j.judged > 0 && j.min_period != j.max_period).then_some((j.min_period, j.max_period))
}

/// `vector`'s numbers, `None` when none of its ISRs returned.
fn isr_cycles_of<B: Board>(chip: &C40<B>, v: u8, dm_hz: u32) -> Option<IsrCycles> {
    let s = chip.isr_stats(v);
    if s.service.n == 0 {
        return None;
    }
    let period = vector_period(chip, v, dm_hz);
    let d = chip.isr_dist(v);
    Some(IsrCycles {
        min: s.service.min,
        mean: s.service.mean(),
        max: s.service.max,
        calls: s.service.n,
        period,
        p99: d.service.percentile(99.0),
        worst_response: Some(s.response.max),
        overruns: match c40_emulator::chip::timer_of_vector(v).map(|n| chip.timer_isr_judge(n)) {
            Some(j) if j.judged > 0 => Some(j.overruns),
            _ => period.map(|p| d.response.count_above(p)),
        },
        // the board's count (the DM's), filled in by the lab
        lost_in_isr: None,
    })
}

/// The console lines: `cycles per ISR (vector 0x04, 2400 calls): min … mean … p99 … max …,
/// latency …`, one per vector taken, the busiest first.
pub fn isr_line<B: Board>(chip: &C40<B>) -> String {
    isr_lines_at(chip, 4000).join("\n")
}

/// [`isr_line`]'s lines with the period of a DM at `dm_hz`.
pub fn isr_lines_at<B: Board>(chip: &C40<B>, dm_hz: u32) -> Vec<String> {
    let Some(busiest) = isr_cycles_at(chip, dm_hz) else {
        return vec!["cycles per ISR: no ISR returned".to_string()];
    };
    let line = |(v, c): (u8, IsrCycles)| {
        let s = chip.isr_stats(v);
        format!(
            "cycles per ISR (vector 0x{v:02X}, {} calls, H1): service min {} mean {:.1} p99 {} max {}; latency min {} max {}; worst response {}{}",
            c.calls,
            c.min,
            c.mean,
            c.p99.unwrap_or(c.max),
            c.max,
            s.latency.min,
            s.latency.max,
            s.response.max,
            match (c.period, v, timer_period_range(chip, v)) {
                (Some(p), _, Some((lo, hi))) => format!(
                    " against the timer's period at each return ({lo}–{hi} cycles, {p} at the last; {} overran it)",
                    c.overruns.unwrap_or(0)
                ),
                (Some(p), 0x02 | 0x2B, None) => format!(" of the timer's {p}-cycle period"),
                (Some(p), _, None) => format!(" of a {p}-cycle period"),
                (None, _, _) => " (the timer no longer counts: no period)".to_string(),
            }
        )
    };
    std::iter::once(busiest).chain(isr_cycles_others(chip, dm_hz)).map(line).collect()
}

/// Finish the trace on `chip` (its sinks flush) and return the budget report, if one was
/// collected.
pub fn finish<B: Board>(chip: &mut C40<B>, obs: &Observers, board: Option<BoardCounters>) -> Result<Option<BudgetReport>, String> {
    if let Some(mut t) = chip.detach_trace() {
        t.tracer.finish().map_err(|e| format!("trace: {e}"))?;
    }
    let Some(b) = &obs.budget else {
        return Ok(None);
    };
    let mut r = b.0.borrow().report(board);
    let reg = |a: u32| chip.peek(a).unwrap_or(0);
    r.facts = c40_emulator::chip::memif::facts(reg(0x10_0000), reg(0x10_0004))
        .into_iter()
        .map(|(label, text)| c40_traces::Fact { label: label.to_string(), text })
        .collect();
    Ok(Some(r))
}

/// Write `r` to each `--budget-report` file (format by extension). The caller's.
pub fn write_budget_reports(r: &BudgetReport, paths: &[PathBuf]) -> Result<(), String> {
    for p in paths {
        r.write(p).map_err(|e| format!("--budget-report {}: {e}", p.display()))?;
    }
    Ok(())
}

/// Print the budget verdict (when a report or the verdict was asked for); the
/// `--fail-over-budget` error if asked for and over.
pub fn verdict(r: Option<&BudgetReport>, a: &ObserveSpec, o: &mut dyn std::io::Write) -> Result<(), String> {
    let Some(r) = r else { return Ok(()) };
    if a.budget_report.is_empty() && !a.fail_over_budget {
        return Ok(());
    }
    let io = |e: std::io::Error| e.to_string();
    let reasons = r.over_budget_reasons();
    if reasons.is_empty() {
        writeln!(o, "budget      within budget: worst response {} cycles, headroom {} cycles", r.response.max, r.headroom_cycles)
            .map_err(io)?;
    } else {
        writeln!(o, "budget      OVER BUDGET: {}", reasons.join("; ")).map_err(io)?;
    }
    if let Some(n) = r.idle_loss_note() {
        writeln!(o, "            {n}").map_err(io)?;
    }
    if !reasons.is_empty() && a.fail_over_budget {
        return Err(format!("over budget (--fail-over-budget): {}", reasons.join("; ")));
    }
    Ok(())
}

/// A line table for a kernel built by the embedded compiler (whose COFF has no line
/// numbers): compile `src` again with `-s` (source lines as `;  N|` comments, the code is
/// the same), walk the assembly and give each instruction of `.text` the address its
/// function label has in `coff` plus its index (every C4x instruction is one word; a
/// `||` line is the second half of the word before). Each function's entries are checked
/// against the linked words (the mnemonic the disassembler reads at the address must be
/// the assembly line's); a function that does not check out is left out.
pub fn kernel_lines(src: &str, file: &str, coff: &Coff) -> Vec<(u32, String, u32)> {
    let opts = c40_isr_kernel::cc::CcOptions { listing: true, ..Default::default() };
    let Ok(asm) = c40_isr_kernel::cc::compile(src, file, &opts) else { return Vec::new() };
    let funcs = coff_functions(coff);
    let out = listing_lines(&asm, file, coff, &funcs);
    line_changes(out)
}

/// Walks the `-s` assembly `asm`: each `.text` instruction line of a function in `funcs`
/// at its address with the source line of the last `;  N|` comment (unsorted; the
/// functions that do not check out against `coff`'s words left out).
fn listing_lines(asm: &str, file: &str, coff: &Coff, funcs: &[(String, u32, u32)]) -> Vec<(u32, String, u32)> {
    let mut out = Vec::new();
    let mut cur: Vec<(u32, String, u32)> = Vec::new();
    let mut ok = true;
    let mut addr: Option<u32> = None;
    let mut line = 0u32;
    let mut in_text = true;
    // A function's entries count only if its instructions fill it exactly.
    let mut end: Option<u32> = None;
    let flush = |cur: &mut Vec<(u32, String, u32)>, ok: bool, at: Option<u32>, end: Option<u32>, out: &mut Vec<(u32, String, u32)>| {
        if ok && at.is_some() && at == end {
            out.append(cur);
        }
        cur.clear();
    };
    for raw in asm.lines() {
        if let Some(rest) = raw.strip_prefix(';') {
            if let Some((n, _)) = rest.split_once('|') {
                if let Ok(n) = n.trim().parse::<u32>() {
                    line = n;
                }
            }
            continue;
        }
        let t = raw.split(';').next().unwrap_or("").trim_end();
        if t.is_empty() {
            continue;
        }
        if !t.starts_with([' ', '\t']) {
            // a label
            let name = t.trim_end_matches(':').split_whitespace().next().unwrap_or("");
            if let Some((_, start, e)) = funcs.iter().find(|(n, ..)| n == name) {
                flush(&mut cur, ok, addr, end, &mut out);
                ok = in_text;
                addr = Some(*start);
                end = Some(*e);
            }
            continue;
        }
        let t = t.trim();
        let first = t.split_whitespace().next().unwrap_or("").to_ascii_uppercase();
        if first.starts_with('.') {
            directive(&first, &mut in_text, &mut ok);
            continue;
        }
        if first.starts_with("||") || !in_text {
            continue;
        }
        let Some(a) = addr else { continue };
        if ok && !linked_as(coff, a, &first) {
            ok = false;
        }
        if line > 0 {
            cur.push((a, file.to_string(), line));
        }
        addr = Some(a.wrapping_add(1));
    }
    flush(&mut cur, ok, addr, end, &mut out);
    out
}

/// A directive of the listing: `.text` and the data sections switch `in_text`; any other
/// directive in code (data in code: indices would drift) fails the function (`ok`).
fn directive(first: &str, in_text: &mut bool, ok: &mut bool) {
    match first {
        ".TEXT" => *in_text = true,
        ".DATA" | ".BSS" | ".SECT" | ".USECT" => *in_text = false,
        ".GLOBAL" | ".GLOBL" | ".DEF" | ".REF" => {}
        _ if *in_text => *ok = false,
        _ => {}
    }
}

/// Does the disassembler read the mnemonic `first` (upper case) in `coff`'s word at `a`?
fn linked_as(coff: &Coff, a: u32, first: &str) -> bool {
    let word = coff
        .sections
        .iter()
        .find(|s| s.vaddr <= a && a < s.vaddr.wrapping_add(s.size) && !s.data.is_empty())
        .and_then(|s| s.data.get((a - s.vaddr) as usize).copied());
    let dis = word.map(|w| c40_emulator::disasm::disasm_word(w, a)).unwrap_or_default();
    let dm = dis.split_whitespace().next().unwrap_or("").to_ascii_uppercase();
    // The disassembler's canonical names: B → BU, LDP → LDIU, …
    dm == first || dm.starts_with(first) || (first == "LDP" && dm.starts_with("LDI"))
}

/// The line table sorted, one entry per address, and only where the line changes: an
/// entry covers its address up to the next one.
fn line_changes(mut out: Vec<(u32, String, u32)>) -> Vec<(u32, String, u32)> {
    out.sort();
    out.dedup_by(|b, a| a.0 == b.0);
    let mut last: Option<(u32, u32)> = None;
    out.retain(|e| {
        let keep = last.is_none_or(|(a, l)| l != e.2 || a.wrapping_add(1) != e.0);
        last = Some((e.0, e.2));
        keep
    });
    out
}

/// The address range of the loop after the comment naming Newton's method in `src` (the
/// seed's DDOF kernels), from the line table: `("Newton loop (FILE:A-B)", range)`. None
/// when there is no such loop or its code is not one contiguous range.
pub fn newton_loop(src: &str, file: &str, lines: &[(u32, String, u32)]) -> Option<(String, Range<u32>)> {
    let text: Vec<&str> = src.lines().collect();
    let f = (0..text.len()).find(|&i| {
        text[i].trim_start().starts_with("for")
            && (i.saturating_sub(3)..i).any(|j| text[j].to_ascii_lowercase().contains("newton"))
    })?;
    let mut depth = 0i32;
    let mut end = None;
    'scan: for (i, l) in text.iter().enumerate().skip(f) {
        for ch in l.chars() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = Some(i);
                        break 'scan;
                    }
                }
                _ => {}
            }
        }
    }
    let (a, b) = (f as u32 + 1, end? as u32 + 1);
    // Code of the loop: the table's entries from its first line up to the next line after it.
    let inside = |l: u32| (a..=b).contains(&l);
    let addrs: Vec<u32> = lines.iter().filter(|e| inside(e.2)).map(|e| e.0).collect();
    let (lo, hi) = (*addrs.iter().min()?, addrs.iter().max()?.checked_add(1)?);
    if lines.iter().any(|e| (lo..hi).contains(&e.0) && !inside(e.2)) {
        return None;
    }
    Some((format!("Newton loop ({file}:{a}-{b})"), lo..hi))
}

/// Cut `r` out of the function containing it (so the profile's ranges do not overlap).
fn carve(funcs: &mut Vec<(String, u32, u32)>, name: &str, r: Range<u32>) {
    if let Some(i) = funcs.iter().position(|f| f.1 <= r.start && r.end <= f.2) {
        let (fname, s, e) = funcs.remove(i);
        let mut parts = Vec::new();
        if s < r.start {
            parts.push((fname.clone(), s, r.start));
        }
        parts.push((name.to_string(), r.start, r.end));
        if r.end < e {
            parts.push((format!("{fname} (after {name})"), r.end, e));
        }
        for (k, p) in parts.into_iter().enumerate() {
            funcs.insert(i + k, p);
        }
    } else {
        funcs.push((name.to_string(), r.start, r.end));
        funcs.sort_by_key(|f| f.1);
    }
}
