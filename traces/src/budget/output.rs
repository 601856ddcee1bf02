//! The report's verdict and its renderings: the over-budget reasons, the text table,
//! the hand-written SVG histogram and JSON, written atomically (chosen by file extension).

use super::*;

impl BudgetReport {
    /// Why the run is over budget: any overrun, late or lost sample, or negative headroom.
    /// Empty when within budget.
    pub fn over_budget_reasons(&self) -> Vec<String> {
        let mut r = Vec::new();
        if self.overruns > 0 {
            r.push(format!(
                "{} of {} invocations overran the {}-cycle period",
                self.overruns, self.invocations, self.period_cycles
            ));
        }
        if self.headroom_cycles < 0 {
            r.push(format!(
                "worst response {} cycles exceeds the {}-cycle period by {}",
                self.response.max, self.period_cycles, -self.headroom_cycles
            ));
        }
        if self.samples.late_in_isr() > 0 {
            r.push(format!("{} samples late while an ISR ran", self.samples.late_in_isr()));
        }
        if self.samples.lost_in_isr() > 0 {
            r.push(format!("{} samples lost while an ISR ran", self.samples.lost_in_isr()));
        }
        r
    }

    /// Samples late or lost while no ISR ran: not a budget overrun, but data the program
    /// did not take (its interrupts were disabled or masked). `None` when there were none.
    pub fn idle_loss_note(&self) -> Option<String> {
        let (late, lost) = (self.samples.late_isr_idle, self.samples.lost_isr_idle);
        (late > 0 || lost > 0).then(|| {
            format!(
                "{lost} samples lost and {late} late while no ISR was running (interrupts disabled \
                 or masked by the program; not an overrun)"
            )
        })
    }

    /// The `--fail-over-budget` verdict: true when the run is over budget.
    pub fn fail_over_budget(&self) -> bool {
        !self.over_budget_reasons().is_empty()
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("report serializes")
    }

    fn us(&self, cycles: f64) -> f64 {
        cycles * self.cycle_ns / 1000.0
    }

    /// The human table.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Cycle budget — cycles are {}; sample period {} cycles ({:.3} us)",
            self.clock,
            self.period_cycles,
            self.us(self.period_cycles as f64)
        );
        let vec = if self.vectors.is_empty() {
            "all vectors".to_string()
        } else {
            self.vectors
                .iter()
                .map(|v| format!("0x{v:02x}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            s,
            "ISR invocations: {} ({vec}), unfinished at end: {}",
            self.invocations, self.unfinished
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<26} {:>9} {:>9} {:>11} {:>9} {:>9} {:>9}",
            "cycles", "count", "min", "mean", "p50", "p99", "max"
        );
        let row = |s: &mut String, name: &str, st: &Stats| {
            let _ = writeln!(
                s,
                "{:<26} {:>9} {:>9} {:>11.2} {:>9} {:>9} {:>9}",
                name, st.count, st.min, st.mean, st.p50, st.p99, st.max
            );
        };
        row(&mut s, "latency", &self.latency);
        row(&mut s, "service (first instr-RETI)", &self.service);
        row(&mut s, "response (assert-RETI)", &self.response);
        for p in &self.paths {
            row(&mut s, &format!("  {} service", p.name), &p.service);
            row(&mut s, &format!("  {} response", p.name), &p.response);
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "budget {} cycles, worst response {} -> headroom {} cycles ({:.1}%), mean load {:.1}%, overruns {}",
            self.period_cycles,
            self.response.max,
            self.headroom_cycles,
            self.headroom_pct,
            self.mean_load_pct,
            self.overruns
        );
        let _ = writeln!(
            s,
            "samples: converted {}, late {}, lost {} (from {}); while no ISR ran: late {}, lost {}",
            self.samples.converted,
            self.samples.late,
            self.samples.lost,
            self.samples.source,
            self.samples.late_isr_idle,
            self.samples.lost_isr_idle
        );
        if let Some(r) = &self.reference {
            let _ = writeln!(s);
            let _ = writeln!(s, "{}: {} cycles", r.figure.what, r.figure.cycles);
            let _ = writeln!(
                s,
                "  this run ({}): every invocation min {} mean {:.2} max {}; {} min {} mean {:.2} max {} ({:.1}% of them at or below {})",
                self.clock,
                r.service.min,
                r.service.mean,
                r.service.max,
                r.path,
                r.path_service.min,
                r.path_service.mean,
                r.path_service.max,
                100.0 * r.path_at_or_below,
                r.figure.cycles
            );
            for n in &r.figure.notes {
                let _ = writeln!(s, "  {n}");
            }
        }
        let h = &self.service_histogram;
        if !h.bins.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(s, "service histogram (bin {} cycles)", h.bin_cycles);
            let top = h.bins.iter().map(|b| b.count).max().unwrap_or(1).max(1);
            for b in &h.bins {
                let bar = (b.count * 40).div_ceil(top) as usize;
                let l = format!(
                    "  {:>8}..{:<8} {:>8} {}",
                    b.lo,
                    b.hi,
                    b.count,
                    "#".repeat(bar)
                );
                let _ = writeln!(s, "{}", l.trim_end());
            }
        }
        if let Some(w) = &self.worst {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "worst invocation #{} (vector 0x{:02x}, asserted at cycle {}): latency {}, service {}, response {}, path {}",
                w.n, w.vector, w.asserted, w.latency, w.service, w.response, w.path
            );
            for f in &w.functions {
                let _ = writeln!(
                    s,
                    "  {:<24} {:>9} {:>7.1}%",
                    f.name,
                    f.cycles,
                    100.0 * f.share
                );
            }
            if !w.named.is_empty() {
                let parts: Vec<String> = w
                    .named
                    .iter()
                    .map(|n| {
                        if n.known {
                            format!("{} {:.1}%", n.name, 100.0 * n.share)
                        } else {
                            format!("{} (not in the symbol table)", n.name)
                        }
                    })
                    .collect();
                let _ = writeln!(s, "  named: {}", parts.join(", "));
            }
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "instructions {}, instruction cycles {} (in ISRs {})",
            self.instructions, self.instruction_cycles, self.isr_instruction_cycles
        );
        if self.functions.iter().any(|f| f.instructions > 0) {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "{:<24} {:>10} {:>10} {:>12} {:>12}",
                "function", "start", "cycles", "isr cycles", "instructions"
            );
            let mut fs: Vec<&FunctionProfile> = self
                .functions
                .iter()
                .filter(|f| f.instructions > 0)
                .collect();
            fs.sort_by_key(|f| std::cmp::Reverse(f.cycles));
            for f in fs {
                let _ = writeln!(
                    s,
                    "{:<24} {:>10} {:>10} {:>12} {:>12}",
                    f.name,
                    format!("{:08x}", f.start),
                    f.cycles,
                    f.isr_cycles,
                    f.instructions
                );
            }
        }
        if !self.lines.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "  {:<30} {:>10} {:>12} {:>12}",
                "source line (top 20)", "cycles", "isr cycles", "instructions"
            );
            let mut ls: Vec<&LineProfile> = self.lines.iter().collect();
            ls.sort_by(|a, b| b.cycles.cmp(&a.cycles).then(a.addr.cmp(&b.addr)));
            for l in ls.iter().take(20) {
                let _ = writeln!(
                    s,
                    "  {:<30} {:>10} {:>12} {:>12}",
                    format!("{}:{}", l.file, l.line),
                    l.cycles,
                    l.isr_cycles,
                    l.instructions
                );
            }
        }
        if !self.rules.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(
                s,
                "{:>6} {:<30} {:>9} {:>9} {:>10} {:>9} {:>10}",
                "rule", "name", "confirmed", "hits", "cycles", "isr hits", "isr cycles"
            );
            for r in &self.rules {
                let _ = writeln!(
                    s,
                    "{:>6} {:<30} {:>9} {:>9} {:>10} {:>9} {:>10}",
                    r.id,
                    r.name,
                    if r.confirmed { "yes" } else { "no" },
                    r.hits,
                    r.cycles,
                    r.isr_hits,
                    r.isr_cycles
                );
            }
        }
        if !self.facts.is_empty() {
            let _ = writeln!(s);
            let _ = writeln!(s, "what the wait states rest on ([I] inferred, [U] unverified, [D] derived, [Q] quoted):");
            for f in &self.facts {
                let _ = writeln!(s, "  {} {}", f.label, f.text);
            }
        }
        let _ = writeln!(s);
        let reasons = self.over_budget_reasons();
        if reasons.is_empty() {
            let _ = writeln!(s, "verdict: within budget");
        } else {
            let _ = writeln!(s, "verdict: OVER BUDGET: {}", reasons.join("; "));
        }
        if let Some(n) = self.idle_loss_note() {
            let _ = writeln!(s, "note: {n}");
        }
        s
    }

    /// An SVG histogram of service cycles (one `<rect>` per non-empty bin after the white
    /// background), with the period drawn as a red line. Written by hand, text as SVG
    /// `<text>`: no plotting library and no fonts are involved, so the bytes do not depend
    /// on which features of a plotting crate other packages of the build enable.
    pub fn to_svg(&self) -> String {
        const W: f64 = 900.0;
        const H: f64 = 480.0;
        const L: f64 = 72.0; // plot area left
        const R: f64 = 888.0; // right
        const T: f64 = 42.0; // top
        const B: f64 = 428.0; // bottom (x axis)
        let h = &self.service_histogram;
        let xmax = h
            .bins
            .last()
            .map_or(self.period_cycles, |b| b.hi)
            .max(self.period_cycles + self.period_cycles / 20)
            .max(1);
        let xmin = h.bins.first().map_or(0, |b| b.lo.min(self.period_cycles));
        let xmax = xmax.max(xmin + 1);
        let ymax = h.bins.iter().map(|b| b.count).max().unwrap_or(0).max(1);
        let ytop = ymax + ymax / 10 + 1;
        let x = |c: u64| L + (c.saturating_sub(xmin)) as f64 / (xmax - xmin) as f64 * (R - L);
        let y = |n: u64| B - n as f64 / ytop as f64 * (B - T);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\">"
        );
        let _ = writeln!(
            s,
            "<rect x=\"0\" y=\"0\" width=\"{W}\" height=\"{H}\" fill=\"#ffffff\"/>"
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"24\" font-size=\"18\" text-anchor=\"middle\">ISR service cycles ({} invocations, budget {} cycles)</text>",
            W / 2.0,
            self.invocations,
            self.period_cycles
        );
        for b in h.bins.iter().filter(|b| b.count > 0) {
            let (x0, x1, y1) = (x(b.lo), x(b.hi), y(b.count));
            let _ = writeln!(
                s,
                "<rect x=\"{x0:.2}\" y=\"{y1:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"#0000ff\" fill-opacity=\"0.6\"><title>[{}, {}) cycles: {}</title></rect>",
                (x1 - x0).max(0.5),
                B - y1,
                b.lo,
                b.hi,
                b.count
            );
        }
        // axes, ticks and labels
        let _ = writeln!(
            s,
            "<path d=\"M{L} {T} L{L} {B} L{R} {B}\" stroke=\"#000000\" fill=\"none\"/>"
        );
        for i in 0..=5u64 {
            let c = xmin + (xmax - xmin) * i / 5;
            let n = ytop * i / 5;
            let _ = writeln!(
                s,
                "<text x=\"{:.2}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{c}</text>",
                x(c),
                B + 16.0
            );
            let _ = writeln!(
                s,
                "<text x=\"{}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"end\">{n}</text>",
                L - 6.0,
                y(n) + 4.0
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"14\" text-anchor=\"middle\">cycles ({})</text>",
            (L + R) / 2.0,
            H - 12.0,
            self.clock
        );
        let _ = writeln!(
            s,
            "<text x=\"16\" y=\"{}\" font-size=\"14\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">invocations</text>",
            (T + B) / 2.0,
            (T + B) / 2.0
        );
        let px = x(self.period_cycles);
        let _ = writeln!(
            s,
            "<path d=\"M{px:.2} {T} L{px:.2} {B}\" stroke=\"#ff0000\" stroke-width=\"2\"/>"
        );
        let _ = writeln!(s, "</svg>");
        s
    }

    /// Write the report, format by extension: `.json`, `.txt`/`.text`, `.svg`.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let body = match ext.as_deref() {
            Some("json") => self.to_json() + "\n",
            Some("txt") | Some("text") => self.to_text(),
            Some("svg") => self.to_svg(),
            _ => {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!(
                        "{}: unknown budget-report format (use .json, .txt or .svg)",
                        path.display()
                    ),
                ))
            }
        };
        write_atomic(path, body.as_bytes())
    }
}

/// The temporary file an atomic write of `path` goes through: hidden, beside it (so
/// the rename stays on one file system), named by the process.
pub(crate) fn temp_beside(path: &Path) -> io::Result<std::path::PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    Ok(path.with_file_name(tmp_name))
}

/// Write `bytes` to `path` atomically: a temporary file beside it, then a rename, so a
/// reader never sees a half-written report.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = temp_beside(path)?;
    let r = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}
