//! `c40emu exec FILE.out [--max-cycles N] [--dump SYM[:COUNT][:i|u|f|x]]… [--no-fast-forward]
//! [--json FILE [--json-wall-time]]`: run a COFF program on the chip with the TIM-40's memory
//! (`c40_loader::exec`). Prints the dumped symbols and the cycle count, and with `--json`
//! writes the same as a file for scripts; exits non-zero on a fault, a blocked comm port or
//! the cycle limit (after writing the JSON, which says why it stopped).

use c40_loader::exec::{exec_coff_traced, DumpSpec, ExecOptions};
use c40emu::lab::observe;

#[derive(clap::Args)]
pub struct Args {
    /// The COFF executable.
    pub file: std::path::PathBuf,
    /// Stop after N H1 cycles (40 ns each at 50 MHz CLKIN). Default 250000000 (10 s
    /// emulated), so a program that never halts ends; 0: no limit.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_CYCLES)]
    pub max_cycles: u64,
    /// Print COUNT words at symbol SYM (with or without its leading underscore) after the
    /// run, as i (signed), u (unsigned), f (C40 float) or x (hex); without a letter as the
    /// symbol's C type says (float → f, unsigned or pointer → u), else i. A struct or
    /// union given by name alone prints each member (`state.x1 = 0.125`), by its type.
    #[arg(long, value_name = "SYM[:COUNT][:i|u|f|x]")]
    pub dump: Vec<String>,
    /// Step idle loops instead of skipping them (same results, slower).
    #[arg(long)]
    pub no_fast_forward: bool,
    /// Write the run's summary as JSON to FILE (written atomically): cycles, instructions,
    /// why it stopped, the dumps' words and values, the DMA channels, cycles per ISR.
    #[arg(long, value_name = "FILE")]
    pub json: Option<std::path::PathBuf>,
    /// Put the wall time and the speed (real-time factor, instructions/s) into the JSON; left
    /// out by default, since they differ from run to run and the rest does not.
    #[arg(long, requires = "json")]
    pub json_wall_time: bool,
    /// Traces and the cycle-budget report (see `c40emu::lab::observe`).
    #[command(flatten)]
    pub observe: super::trace_args::TraceArgs,
}

/// `exec`'s cycle limit when `--max-cycles` is not given: 10 s of emulated time.
pub const DEFAULT_MAX_CYCLES: u64 = 250_000_000;

pub fn run(a: Args) -> Result<(), super::Error> {
    let shown = a.file.display();
    let mut dumps = a.dump.iter().map(|s| s.parse::<DumpSpec>()).collect::<Result<Vec<_>, _>>()?;
    let bytes = c40_loader::input::read_input(&a.file).map_err(|e| format!("exec: {shown}: {e}"))?;
    let coff = c40_loader::coff::parse(&bytes).map_err(|e| format!("exec: {shown}: {e}"))?;
    let fields = struct_dumps(&coff, &a.dump, &mut dumps);
    let opts = ExecOptions { max_cycles: (a.max_cycles > 0).then_some(a.max_cycles), fast_forward: !a.no_fast_forward, dumps };
    let spec = a.observe.spec();
    observe::check(&spec).map_err(|e| format!("exec: {e}"))?;
    if let (Some(f), false) = (&spec.trace_filter, spec.trace.is_empty()) {
        observe::parse_filter(f, &observe::coff_functions(&coff)).map_err(|e| format!("exec: {e}"))?;
    }
    let sinks = observe::open_trace_sinks(&spec.trace, &coff).map_err(|e| format!("exec: {e}"))?;
    let (trace, observers) = observe::build(&spec, &coff, None, sinks, 4000).map_err(|e| format!("exec: {e}"))?;
    let wall = std::time::Instant::now();
    let mut r = exec_coff_traced(&coff, &opts, trace).map_err(|e| format!("exec: {shown}: {e}"))?;
    let wall_s = wall.elapsed().as_secs_f64();
    let budget = observe::finish(&mut r.chip, &observers, None).map_err(|e| format!("exec: {e}"))?;
    if let Some(b) = &budget {
        observe::write_budget_reports(b, &spec.budget_report).map_err(|e| format!("exec: {e}"))?;
    }
    print_report(&mut r, &fields);
    let speed = c40_loader::host::SpeedFacts::of(r.cycles, r.chip.instructions_executed(), r.chip.isr_cycles(), wall_s);
    println!("speed: {speed} ({wall_s:.2} s wall)");
    if let Some(path) = &a.json {
        let wall = a.json_wall_time.then_some((wall_s, speed));
        let text = serde_json::to_string_pretty(&summary(&r, &fields, &shown.to_string(), wall)).map_err(|e| format!("exec: --json: {e}"))? + "\n";
        c40_loader::coff::write_file_atomic(path, text.as_bytes()).map_err(|e| format!("exec: --json {}: {}", path.display(), c40_loader::input::io_message(&e)))?;
    }
    if r.chip.isr_vectors().next().is_some() {
        println!("{}", observe::isr_line(&r.chip));
    }
    observe::verdict(budget.as_ref(), &spec, &mut std::io::stdout())?;
    if r.finished() {
        Ok(())
    } else if matches!(r.stop, c40_emulator::chip::Stop::Limit) {
        let how = if a.max_cycles == DEFAULT_MAX_CYCLES { "the default --max-cycles, 10 s emulated" } else { "--max-cycles" };
        Err(format!("exec: {shown}: {} ({how}; a larger --max-cycles N, or 0 for none, runs longer)", r.stop_message()).into())
    } else {
        Err(format!("exec: {shown}: {}", r.stop_message()).into())
    }
}

/// For each `--dump` that names a struct/union object alone (no `:COUNT`, no format), its
/// fields from the COFF structure records ([`c40_loader::coff::tags`]); its dump then
/// covers the whole object.
fn struct_dumps(coff: &c40_loader::coff::Coff, raw: &[String], dumps: &mut [DumpSpec]) -> Vec<Option<Vec<c40_loader::coff::Field>>> {
    let find = |name: &str| {
        let alt = format!("_{name}");
        [name, alt.as_str()].iter().find_map(|n| coff.symbols.iter().position(|s| s.name == *n && s.section != c40_loader::coff::N_DEBUG))
    };
    raw.iter()
        .zip(dumps.iter_mut())
        .map(|(r, d)| {
            if r.contains(':') {
                return None;
            }
            let f = c40_loader::coff::struct_fields(coff, find(&d.symbol)?).filter(|f| !f.is_empty())?;
            d.count = f.iter().map(|x| (x.offset + x.count) as usize).max().unwrap_or(1).min(c40_loader::exec::MAX_DUMP_WORDS);
            Some(f)
        })
        .collect()
}

/// The report, a struct dump as one line per field (`state.x1 = 0.125`).
fn print_report(r: &mut c40_loader::exec::ExecReport, fields: &[Option<Vec<c40_loader::coff::Field>>]) {
    use c40_loader::exec::{Dump, DumpFormat};
    for (d, f) in r.dumps.iter().zip(fields) {
        let Some(f) = f else {
            println!("{d}");
            continue;
        };
        for x in f {
            let words: Vec<u32> = (x.offset..x.offset + x.count).filter_map(|i| d.words.get(i as usize).copied()).collect();
            let sep = if x.path.starts_with('[') { "" } else { "." };
            let format = DumpFormat::of_coff_type(x.typ).unwrap_or(DumpFormat::Int);
            let spec = DumpSpec { symbol: format!("{}{sep}{}", d.spec.symbol, x.path), count: words.len(), format, by_type: false };
            println!("{}", Dump { spec, name: d.name.clone(), addr: d.addr + x.offset, words });
        }
    }
    // The rest of the report (cycles, DMA) without the dumps printed above.
    let dumps = std::mem::take(&mut r.dumps);
    print!("{r}");
    r.dumps = dumps;
}

/// Words as JSON values in a dump format: its letter and the values.
fn json_values(format: c40_loader::exec::DumpFormat, words: &[u32]) -> (&'static str, Vec<serde_json::Value>) {
    use c40_loader::exec::DumpFormat;
    use serde_json::json;
    match format {
        DumpFormat::Int => ("i", words.iter().map(|&w| json!(w as i32)).collect()),
        DumpFormat::Uint => ("u", words.iter().map(|&w| json!(w)).collect()),
        DumpFormat::Hex => ("x", words.iter().map(|&w| json!(format!("0x{w:08x}"))).collect()),
        // every C40 single is exactly an f64
        DumpFormat::Float => ("f", words.iter().map(|&w| json!(c40_emulator::float::F40::from_single(w).to_f64())).collect()),
    }
}

/// A struct dump's members as JSON, each by its type: `{"path": "state.a.x", "address",
/// "format", "words", "values"}`.
fn json_members(d: &c40_loader::exec::Dump, fields: &[c40_loader::coff::Field]) -> Vec<serde_json::Value> {
    use c40_loader::exec::DumpFormat;
    fields
        .iter()
        .map(|x| {
            let words: Vec<u32> = (x.offset..x.offset + x.count).filter_map(|i| d.words.get(i as usize).copied()).collect();
            let sep = if x.path.starts_with('[') { "" } else { "." };
            let (letter, values) = json_values(DumpFormat::of_coff_type(x.typ).unwrap_or(DumpFormat::Int), &words);
            let path = format!("{}{sep}{}", d.spec.symbol, x.path);
            serde_json::json!({ "path": path, "address": d.addr + x.offset, "format": letter, "words": words, "values": values })
        })
        .collect()
}

/// `--json`'s document: what the console says, as values (a struct dump's members too).
fn summary(r: &c40_loader::exec::ExecReport, fields: &[Option<Vec<c40_loader::coff::Field>>], file: &str, wall: Option<(f64, c40_loader::host::SpeedFacts)>) -> serde_json::Value {
    use serde_json::json;
    let dumps: Vec<serde_json::Value> = r
        .dumps
        .iter()
        .zip(fields)
        .map(|(d, f)| {
            let (letter, values) = json_values(d.spec.format, &d.words);
            let mut v = json!({ "symbol": d.spec.symbol, "found_as": d.name, "address": d.addr, "format": letter, "words": d.words, "values": values });
            if let Some(f) = f {
                v["members"] = json!(json_members(d, f));
            }
            v
        })
        .collect();
    let isr: Vec<serde_json::Value> = observe::isr_cycles_at(&r.chip, 4000)
        .into_iter()
        .chain(observe::isr_cycles_others(&r.chip, 4000))
        .map(|(vector, cycles)| json!(c40_loader::host::output::VectorIsrCycles { vector, cycles }))
        .collect();
    let mut v = json!({
        "file": file,
        "cycles": r.cycles,
        "emulated_s": r.cycles as f64 / 25.0e6,
        "instructions": r.instructions,
        "stop": { "finished": r.finished(), "message": r.stop_message() },
        "dumps": dumps,
        "dma": c40_loader::host::DmaFacts::of_chip(&r.chip),
        "cycles_per_isr": isr,
    });
    if let Some((wall_s, speed)) = wall {
        v["wall_s"] = json!(wall_s);
        v["speed"] = json!(speed);
    }
    v
}
