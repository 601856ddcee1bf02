//! `c40emu debug [FILE.out | --kernel NAME] [run options] [--script FILE] [--batch]`: the
//! lab of `c40emu run` (same options, same board, bench or recording, same NetAPI host
//! program, same output files) with the C40 stopped at the kernel's entry point and a
//! DB40-style command line ([`c40emu::debug`]; `help` lists the commands).
//!
//! Commands come from `--script FILE` first (each line echoed after the prompt, so the
//! output is the session's transcript), then from the terminal (line editing and history)
//! or standard input; `--batch` ends the session at the end of the script. Ctrl-C during
//! a run halts the C40 at an instruction boundary, state intact (a second Ctrl-C before
//! it stops ends the program). When the host program has all its data the files are
//! written and `run`'s summary printed, then a last prompt allows a look at the chip.
//! `quit` before that abandons the run (no files written).

use std::collections::VecDeque;
use std::io::{BufRead, IsTerminal, Read};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use c40emu::debug::symbols::Program;
use c40emu::debug::{Debugger, Lines, Options};
use c40emu::lab::{self, H1_HZ};

#[derive(clap::Args)]
pub struct Args {
    /// The run (every `c40emu run` option).
    #[command(flatten)]
    pub run: super::run::Args,
    /// Commands to run first, one per line (`#` starts a comment line).
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// End the session at the end of the script instead of reading commands from the
    /// terminal or standard input.
    #[arg(long)]
    pub batch: bool,
}

const PROMPT: &str = "c40> ";

/// The script's lines, then the terminal or standard input (unless `--batch`).
struct Input {
    script: VecDeque<String>,
    rest: Rest,
}

enum Rest {
    None,
    Terminal(Box<rustyline::DefaultEditor>),
    Stdin(std::io::StdinLock<'static>),
}

impl Lines for Input {
    fn next_line(&mut self) -> Option<(String, bool)> {
        if let Some(l) = self.script.pop_front() {
            return Some((l, true));
        }
        match &mut self.rest {
            Rest::None => None,
            Rest::Terminal(ed) => loop {
                match ed.readline(PROMPT) {
                    Ok(l) => {
                        if !l.trim().is_empty() {
                            let _ = ed.add_history_entry(l.as_str());
                        }
                        return Some((l, false));
                    }
                    Err(rustyline::error::ReadlineError::Interrupted) => println!("(Ctrl-C halts a run; quit ends the session)"),
                    Err(_) => return None,
                }
            },
            Rest::Stdin(s) => {
                let mut l = String::new();
                // a line is at most 64 KiB: a longer one is an error line, not a growing buffer
                match s.by_ref().take(1 << 16).read_line(&mut l) {
                    Ok(0) | Err(_) => None,
                    Ok(_) => Some((l.trim_end_matches(['\n', '\r']).to_string(), true)),
                }
            }
        }
    }
}

fn script_lines(p: &std::path::Path) -> Result<VecDeque<String>, super::Error> {
    let meta = std::fs::metadata(p).map_err(|e| format!("debug: --script {}: {e}", p.display()))?;
    if meta.len() > 16 << 20 {
        return Err(format!("debug: --script {}: larger than 16 MiB", p.display()).into());
    }
    let text = std::fs::read(p).map_err(|e| format!("debug: --script {}: {e}", p.display()))?;
    let text = String::from_utf8(text).map_err(|e| format!("debug: --script {}: not UTF-8 text ({e})", p.display()))?;
    Ok(text.lines().map(str::to_string).collect())
}

/// Ctrl-C: halt the run at the next slice end; a second one before that ends the process.
fn halt_flag() -> Arc<AtomicBool> {
    let flag = Arc::new(AtomicBool::new(false));
    let f = flag.clone();
    let _ = ctrlc::set_handler(move || {
        if f.swap(true, Ordering::SeqCst) {
            eprintln!("c40emu debug: interrupted twice: ending");
            std::process::exit(130);
        }
    });
    flag
}

pub fn run(a: Args) -> Result<(), super::Error> {
    let wall = std::time::Instant::now();
    // first: a Ctrl-C from now on halts the run instead of ending the process
    let halt = halt_flag();
    let d = a.run.description()?;
    if let Some(p) = &a.run.dump_config {
        return super::run::dump(&d, p);
    }
    let script = match &a.script {
        Some(p) => script_lines(p)?,
        None => VecDeque::new(),
    };
    let prep = lab::prepare(&d).map_err(|e| format!("debug: {e}"))?;
    lab::checks::probe_dir("--out", &a.run.out).map_err(|e| format!("debug: {e}"))?;
    let dir = d.file.as_ref().and_then(|f| f.parent()).map(PathBuf::from);
    let source = prep.source.as_ref().map(|(s, f)| (s.as_str(), f.as_str()));
    let prog = Program::new(&prep.coff, source, dir.as_deref());
    let rest = if a.batch {
        Rest::None
    } else if std::io::stdin().is_terminal() {
        Rest::Terminal(Box::new(rustyline::DefaultEditor::new().map_err(|e| format!("debug: the terminal: {e}"))?))
    } else {
        Rest::Stdin(std::io::stdin().lock())
    };
    let opts = Options { period: (H1_HZ / prep.axis.adc_rate_hz).round() as u64, h1_hz: H1_HZ, prompt: PROMPT.to_string() };
    let dbg = Debugger::new(prog, opts, Box::new(Input { script, rest }), Box::new(std::io::stdout()), halt);
    let sinks = lab::observe::open_trace_sinks(&d.observe.trace, &prep.coff).map_err(|e| format!("debug: {e}"))?;
    let mut console = std::io::stdout();
    let hooks = lab::Hooks { progress: None, console: Some(&mut console), trace_sinks: sinks, waiting: None };
    let (mut out, mut target) = match prep.run_supervised(hooks, dbg.supervisor()) {
        Ok(r) => r,
        Err(_) if dbg.quit() => {
            dbg.say("the run was abandoned: no output files written");
            return Ok(());
        }
        Err(e) => return Err(format!("debug: {e}").into()),
    };
    let wopts = lab::WriteOptions { plots: !a.run.no_plots, json_wall_time: a.run.json_wall_time };
    out.wall_s = wall.elapsed().as_secs_f64();
    // as `run`: all of --out or none of it, then the budget reports
    let no_plots = a.run.no_plots;
    let written = lab::checks::write_staged(&a.run.out, |dir| {
        let mut w = out.write_files(dir, &wopts)?;
        if let Some(p) = &out.probes {
            w.extend(super::probe::write(p, dir, !no_plots).map_err(|e| format!("--probe: {e}"))?);
        }
        if let Some(s) = &out.spectra {
            let s = s.as_ref().map_err(|e| format!("--spectrum: {e}"))?;
            w.extend(super::spectrum::write(dir, s, !no_plots)?);
        }
        Ok(w)
    })
    .map_err(|e| format!("debug: {e}"))?;
    if let Some(r) = &out.budget {
        lab::observe::write_budget_reports(r, &d.observe.budget_report).map_err(|e| format!("debug: {e}"))?;
    }
    super::run::report(&prep, &out, &written, wall)?;
    super::run::stale_note(&a.run.out, &written)?;
    let summary = format!(
        "the host program has all its data ({} points); the run is over at cycle {}",
        prep.points, out.figures.emulated_cycles
    );
    dbg.finish(target.chip_mut(), &summary);
    Ok(())
}
