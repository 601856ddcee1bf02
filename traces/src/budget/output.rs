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

    /// The human table: its parts in report order, each empty part left out.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.text_invocations(&mut s);
        self.text_budget(&mut s);
        self.text_reference(&mut s);
        self.text_histogram(&mut s);
        self.text_worst(&mut s);
        self.text_functions(&mut s);
        self.text_lines(&mut s);
        self.text_rules(&mut s);
        self.text_facts(&mut s);
        self.text_verdict(&mut s);
        s
    }

    /// Title, ISR invocations and the latency/service/response statistics, overall and per
    /// path.
    fn text_invocations(&self, s: &mut String) {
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
        row(s, "latency", &self.latency);
        row(s, "service (first instr-RETI)", &self.service);
        row(s, "response (assert-RETI)", &self.response);
        for p in &self.paths {
            row(s, &format!("  {} service", p.name), &p.service);
            row(s, &format!("  {} response", p.name), &p.response);
        }
    }

    /// Headroom, load and overruns against the sample period, and the sample counts.
    fn text_budget(&self, s: &mut String) {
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
    }

    /// The report's reference figure beside this run's service cycles.
    fn text_reference(&self, s: &mut String) {
        let Some(r) = &self.reference else {
            return;
        };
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

    /// The service histogram as rows of `#` bars, the fullest bin 40 wide.
    fn text_histogram(&self, s: &mut String) {
        let h = &self.service_histogram;
        if h.bins.is_empty() {
            return;
        }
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

    /// The worst invocation, the functions its cycles went to and the named functions' shares.
    fn text_worst(&self, s: &mut String) {
        let Some(w) = &self.worst else {
            return;
        };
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

    /// Instruction totals and the per-function profile, most cycles first.
    fn text_functions(&self, s: &mut String) {
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "instructions {}, instruction cycles {} (in ISRs {})",
            self.instructions, self.instruction_cycles, self.isr_instruction_cycles
        );
        if !self.functions.iter().any(|f| f.instructions > 0) {
            return;
        }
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

    /// The 20 source lines with the most cycles (ties by address).
    fn text_lines(&self, s: &mut String) {
        if self.lines.is_empty() {
            return;
        }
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

    /// The pipeline rules that fired, with their hits and cycles.
    fn text_rules(&self, s: &mut String) {
        if self.rules.is_empty() {
            return;
        }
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

    /// The labelled facts the wait states rest on.
    fn text_facts(&self, s: &mut String) {
        if self.facts.is_empty() {
            return;
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "what the wait states rest on ([I] inferred, [U] unverified, [D] derived, [Q] quoted):");
        for f in &self.facts {
            let _ = writeln!(s, "  {} {}", f.label, f.text);
        }
    }

    /// The verdict and, when samples went missing outside ISRs, the note saying so.
    fn text_verdict(&self, s: &mut String) {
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
    }

    /// An SVG histogram of service cycles (one `<rect>` per non-empty bin after the white
    /// background), with the period drawn as a red line. Written by hand, text as SVG
    /// `<text>`: no plotting library and no fonts are involved, so the bytes do not depend
    /// on which features of a plotting crate other packages of the build enable.
    pub fn to_svg(&self) -> String {
        let p = SvgPlot::for_report(self);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\">",
            W = SvgPlot::W,
            H = SvgPlot::H
        );
        let _ = writeln!(
            s,
            "<rect x=\"0\" y=\"0\" width=\"{W}\" height=\"{H}\" fill=\"#ffffff\"/>",
            W = SvgPlot::W,
            H = SvgPlot::H
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"24\" font-size=\"18\" text-anchor=\"middle\">ISR service cycles ({} invocations, budget {} cycles)</text>",
            SvgPlot::W / 2.0,
            self.invocations,
            self.period_cycles
        );
        self.svg_bars(&mut s, &p);
        self.svg_axes(&mut s, &p);
        let px = p.x(self.period_cycles);
        let _ = writeln!(
            s,
            "<path d=\"M{px:.2} {T} L{px:.2} {B}\" stroke=\"#ff0000\" stroke-width=\"2\"/>",
            T = SvgPlot::T,
            B = SvgPlot::B
        );
        let _ = writeln!(s, "</svg>");
        s
    }

    /// One `<rect>` per non-empty histogram bin, with its range and count as a tooltip.
    fn svg_bars(&self, s: &mut String, p: &SvgPlot) {
        const B: f64 = SvgPlot::B;
        for b in self.service_histogram.bins.iter().filter(|b| b.count > 0) {
            let (x0, x1, y1) = (p.x(b.lo), p.x(b.hi), p.y(b.count));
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
    }

    /// Axes, five ticks on each with their labels, and the axis titles.
    fn svg_axes(&self, s: &mut String, p: &SvgPlot) {
        const H: f64 = SvgPlot::H;
        const L: f64 = SvgPlot::L;
        const R: f64 = SvgPlot::R;
        const T: f64 = SvgPlot::T;
        const B: f64 = SvgPlot::B;
        let _ = writeln!(
            s,
            "<path d=\"M{L} {T} L{L} {B} L{R} {B}\" stroke=\"#000000\" fill=\"none\"/>"
        );
        for i in 0..=5u64 {
            let c = p.xmin + (p.xmax - p.xmin) * i / 5;
            let n = p.ytop * i / 5;
            let _ = writeln!(
                s,
                "<text x=\"{:.2}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{c}</text>",
                p.x(c),
                B + 16.0
            );
            let _ = writeln!(
                s,
                "<text x=\"{}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"end\">{n}</text>",
                L - 6.0,
                p.y(n) + 4.0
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

/// The SVG histogram's page and scales: cycles on x from the first bin (or the period, if
/// lower) to past the period, invocations on y with a tenth of headroom.
struct SvgPlot {
    xmin: u64,
    xmax: u64,
    ytop: u64,
}

impl SvgPlot {
    const W: f64 = 900.0;
    const H: f64 = 480.0;
    const L: f64 = 72.0; // plot area left
    const R: f64 = 888.0; // right
    const T: f64 = 42.0; // top
    const B: f64 = 428.0; // bottom (x axis)

    fn for_report(r: &BudgetReport) -> Self {
        let h = &r.service_histogram;
        let xmax = h
            .bins
            .last()
            .map_or(r.period_cycles, |b| b.hi)
            .max(r.period_cycles + r.period_cycles / 20)
            .max(1);
        let xmin = h.bins.first().map_or(0, |b| b.lo.min(r.period_cycles));
        let xmax = xmax.max(xmin + 1);
        let ymax = h.bins.iter().map(|b| b.count).max().unwrap_or(0).max(1);
        let ytop = ymax + ymax / 10 + 1;
        SvgPlot { xmin, xmax, ytop }
    }

    fn x(&self, c: u64) -> f64 {
        Self::L
            + (c.saturating_sub(self.xmin)) as f64 / (self.xmax - self.xmin) as f64
                * (Self::R - Self::L)
    }

    fn y(&self, n: u64) -> f64 {
        Self::B - n as f64 / self.ytop as f64 * (Self::B - Self::T)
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
