//! Run a TI COFF executable on the chip with the TIM-40 module's memory (`c40emu exec`):
//! load, start at the entry point, stop at a `B $` halt, IDLE with nothing to wake it, a
//! fault, SWI, a blocked comm-port access, or the cycle limit; then read symbols.

use crate::coff::{Coff, ReadError};
use c40_emulator::chip::{Stop, C40};
use c40_emulator::float::F40;
use c40_peripherals::tim40::Tim40Board;
use std::fmt;
use std::str::FromStr;

/// How to print a dumped word.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DumpFormat {
    /// signed integer
    Int,
    /// unsigned integer
    Uint,
    /// C40 single-precision float
    Float,
    /// hexadecimal word
    Hex,
}

/// `SYM[:COUNT][:i|u|f|x]`: COUNT words from the symbol's address (default 1). Without a
/// format letter the symbol's COFF type decides (float/double → f, unsigned → u, as
/// `cl30 -g` and the embedded compiler write them), signed for an untyped symbol.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DumpSpec {
    pub symbol: String,
    pub count: usize,
    pub format: DumpFormat,
    /// No format letter was given: [`DumpSpec::format`] is the default, the type may change it.
    pub by_type: bool,
}

impl DumpFormat {
    /// The format for a symbol of COFF type `typ` (basic type in bits 0–3; pointers are
    /// unsigned addresses), if the type says one.
    pub fn of_coff_type(typ: u16) -> Option<DumpFormat> {
        if typ & 0x30 == 0x10 {
            return Some(DumpFormat::Uint);
        }
        match typ & 0xF {
            6 | 7 => Some(DumpFormat::Float),
            12..=15 => Some(DumpFormat::Uint),
            2..=5 => Some(DumpFormat::Int),
            _ => None,
        }
    }
}

impl FromStr for DumpSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let mut parts = s.split(':');
        let symbol = parts.next().unwrap_or("").to_string();
        if symbol.is_empty() {
            return Err(format!("--dump {s:?}: no symbol"));
        }
        let mut spec = DumpSpec { symbol, count: 1, format: DumpFormat::Int, by_type: true };
        for p in parts {
            let f = match p {
                "i" => Some(DumpFormat::Int),
                "u" => Some(DumpFormat::Uint),
                "f" => Some(DumpFormat::Float),
                "x" => Some(DumpFormat::Hex),
                _ => None,
            };
            if let Some(f) = f {
                spec.format = f;
                spec.by_type = false;
                continue;
            }
            spec.count = p
                .parse()
                .ok()
                .filter(|&c| c > 0)
                .ok_or_else(|| format!("--dump {s:?}: {p:?} is neither a count nor one of i, u, f, x"))?;
            if spec.count > MAX_DUMP_WORDS {
                return Err(format!("--dump {s:?}: count {} is more than {MAX_DUMP_WORDS} words", spec.count));
            }
        }
        Ok(spec)
    }
}

/// What to do.
#[derive(Clone, Debug)]
pub struct ExecOptions {
    /// Stop after this many cycles (H1). `None`: no limit.
    pub max_cycles: Option<u64>,
    pub fast_forward: bool,
    pub dumps: Vec<DumpSpec>,
}

impl Default for ExecOptions {
    fn default() -> Self {
        ExecOptions { max_cycles: None, fast_forward: true, dumps: Vec::new() }
    }
}

/// A dumped symbol.
#[derive(Clone, Debug, PartialEq)]
pub struct Dump {
    pub spec: DumpSpec,
    /// The symbol as found (with or without the leading underscore).
    pub name: String,
    pub addr: u32,
    pub words: Vec<u32>,
}

impl Dump {
    fn value(&self, w: u32) -> String {
        match self.spec.format {
            DumpFormat::Int => (w as i32).to_string(),
            DumpFormat::Uint => w.to_string(),
            DumpFormat::Hex => format!("0x{w:08x}"),
            // the value exactly (every C40 single is an f64), shortest round-trip digits
            DumpFormat::Float => format!("{:?}", F40::from_single(w).to_f64()),
        }
    }
}

impl fmt::Display for Dump {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let vals: Vec<String> = self.words.iter().map(|&w| self.value(w)).collect();
        if self.words.len() == 1 {
            write!(f, "{} = {}", self.spec.symbol, vals[0])
        } else {
            write!(f, "{}[0..{}] = {}", self.spec.symbol, self.words.len(), vals.join(" "))
        }
    }
}

/// The result of a run.
pub struct ExecReport {
    pub stop: Stop,
    pub cycles: u64,
    pub instructions: u64,
    pub dumps: Vec<Dump>,
    /// The chip as the run left it.
    pub chip: C40<Tim40Board>,
}

impl ExecReport {
    /// Did the program end by itself (halt loop, IDLE for good, SWI)?
    pub fn finished(&self) -> bool {
        matches!(self.stop, Stop::Halt { .. } | Stop::Idle { .. } | Stop::Swi { .. })
    }

    /// One line on why the run stopped (faults name PC, instruction word and address).
    pub fn stop_message(&self) -> String {
        let word = |pc: u32| self.chip.peek(pc).map_or("unmapped".to_string(), |w| format!("0x{w:08x}"));
        match self.stop {
            Stop::Halt { pc } => format!("halted (branch to self) at PC 0x{pc:08x}"),
            Stop::Idle { pc } => format!("IDLE with no interrupt able to wake it, PC 0x{pc:08x}"),
            Stop::Swi { pc } => format!("SWI at PC 0x{pc:08x}"),
            Stop::Limit => format!("stopped at the cycle limit ({} cycles)", self.cycles),
            Stop::Blocked { pc, why } => {
                format!("blocked on a comm port ({why:?}) at PC 0x{pc:08x}")
            }
            // exec sets no debugger stops; a chip that had some says where it stopped
            Stop::Break { pc } | Stop::Watch { pc, .. } | Stop::Interrupt { pc, .. } | Stop::Overrun { pc, .. } => {
                format!("stopped by a debugger stop ({:?}) at PC 0x{pc:08x}", self.stop)
            }
            Stop::Fault(f) => {
                use c40_emulator::cpu::Fault;
                match f {
                    Fault::Bus { pc, addr, write } => format!(
                        "fault: bus error, {} of unmapped address 0x{addr:08x} by the instruction at PC 0x{pc:08x} (word {})",
                        if write { "write" } else { "read" },
                        word(pc)
                    ),
                    Fault::Illegal { pc, word: w, reason } => {
                        format!("fault: illegal instruction word 0x{w:08x} at PC 0x{pc:08x} ({reason}), address 0x{pc:08x}")
                    }
                    Fault::Sequence { pc, word: w, .. } => {
                        format!("fault: {f} — PC 0x{pc:08x}, word 0x{w:08x}, address 0x{pc:08x}")
                    }
                }
            }
        }
    }
}

impl fmt::Display for ExecReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for d in &self.dumps {
            writeln!(f, "{d}")?;
        }
        writeln!(f, "cycles: {} ({} instructions; {})", self.cycles, self.instructions, self.stop_message())?;
        for d in crate::host::DmaFacts::of_chip(&self.chip) {
            writeln!(f, "dma: {d}")?;
        }
        Ok(())
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ExecError {
    #[error("not a TI COFF file: {0}")]
    Coff(#[from] ReadError),
    #[error("the file has no entry point (an object, not an executable?)")]
    NoEntry,
    #[error("section word at 0x{0:08x} is outside the TIM-40's memory ({map}); link with a command file whose MEMORY places the sections there (the seed's isr-kernel/cmd/C40SDOF.CMD; `c40emu build FILE.c` without --cmd uses it)", map = memory_map())]
    Load(u32),
    #[error("--dump: no symbol {0:?} (nor _{0})")]
    UnknownSymbol(String),
    #[error("--dump {0}: word 0x{1:08x} of its range is outside the TIM-40's memory")]
    DumpUnmapped(String, u32),
}

/// The memory `exec` loads into: the on-chip RAM and the module's regions.
fn memory_map() -> String {
    let mut parts = vec!["on-chip RAM 0x002ff800-0x002fffff".to_string()];
    parts.extend(c40_peripherals::tim40::REGIONS.iter().map(|r| format!("{} 0x{:08x}-0x{:08x}", r.name, r.base, r.base + r.words - 1)));
    parts.join(", ")
}

/// Most words one `--dump` prints (issue #20: `sym:100000000` built a 6 GB table).
pub const MAX_DUMP_WORDS: usize = 65536;

/// Find `name` (or `_name`) among the symbols.
pub fn symbol_address(coff: &Coff, name: &str) -> Option<(String, u32)> {
    dump_symbol(coff, name).map(|s| (s.name.clone(), s.value))
}

fn dump_symbol<'a>(coff: &'a Coff, name: &str) -> Option<&'a crate::coff::Symbol> {
    let alt = format!("_{name}");
    [name, alt.as_str()]
        .iter()
        .find_map(|n| coff.symbols.iter().find(|s| s.name == *n && s.section != crate::coff::symbol::N_DEBUG))
}

/// Load `coff` onto a fresh chip (PC at the entry point), with IVTP and TVTP where the
/// lab's loader leaves them (NetAPI's boot-table trailer, 0x2FF800: `netapi::boot`), so a
/// program that installs its interrupt vectors through IVTP (the PRSL's
/// `install_int_vector`) runs under `exec` as it does under `run` and `debug`; at reset's 0
/// the table would lie in the boot ROM's space, which the TIM-40 board does not map.
pub fn load_chip(coff: &Coff) -> Result<C40<Tim40Board>, ExecError> {
    let mut chip = C40::new(Tim40Board::new());
    let mut bad = None;
    let entry = crate::load::load(coff, |a, w| {
        if !chip.poke(a, w) && bad.is_none() {
            bad = Some(a);
        }
    });
    if let Some(a) = bad {
        return Err(ExecError::Load(a));
    }
    chip.cpu.pc = entry.ok_or(ExecError::NoEntry)?;
    chip.cpu.ivtp = crate::netapi::boot::NETAPI_TRAILER.ivtp;
    chip.cpu.tvtp = crate::netapi::boot::NETAPI_TRAILER.tvtp;
    Ok(chip)
}

/// Run an executable already parsed.
pub fn exec_coff(coff: &Coff, opts: &ExecOptions) -> Result<ExecReport, ExecError> {
    exec_coff_traced(coff, opts, None)
}

/// [`exec_coff`] with a trace attached to the chip for the run (left attached on the
/// returned chip: detach it and finish its tracer).
pub fn exec_coff_traced(
    coff: &Coff,
    opts: &ExecOptions,
    trace: Option<c40_emulator::chip::ChipTrace>,
) -> Result<ExecReport, ExecError> {
    let mut places = Vec::new();
    for d in &opts.dumps {
        let s = dump_symbol(coff, &d.symbol).ok_or_else(|| ExecError::UnknownSymbol(d.symbol.clone()))?;
        let mut d = d.clone();
        if d.by_type {
            d.format = DumpFormat::of_coff_type(s.typ).unwrap_or(d.format);
        }
        places.push((d, s.name.clone(), s.value));
    }
    let mut chip = load_chip(coff)?;
    // Every dumped word must be memory the board has, checked before the run.
    for (d, _, addr) in &places {
        if let Some(a) = (0..d.count as u32).map(|i| addr.wrapping_add(i)).find(|&a| chip.peek(a).is_none()) {
            return Err(ExecError::DumpUnmapped(format!("{}:{}", d.symbol, d.count), a));
        }
    }
    chip.fast_forward = opts.fast_forward;
    if let Some(t) = trace {
        chip.attach_trace(t);
    }
    let stop = chip.run_until(opts.max_cycles.unwrap_or(u64::MAX));
    let dumps = places
        .into_iter()
        .map(|(spec, name, addr)| {
            let words = (0..spec.count as u32).map(|i| chip.peek(addr.wrapping_add(i)).unwrap_or(0)).collect();
            Dump { spec, name, addr, words }
        })
        .collect();
    Ok(ExecReport { stop, cycles: chip.cycles(), instructions: chip.cpu.instructions, dumps, chip })
}

/// Parse and run the COFF executable in `bytes`.
pub fn exec(bytes: &[u8], opts: &ExecOptions) -> Result<ExecReport, ExecError> {
    let coff = crate::coff::parse(bytes)?;
    exec_coff(&coff, opts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dump_specs() {
        let d: DumpSpec = "x".parse().unwrap();
        assert_eq!((d.count, d.format), (1, DumpFormat::Int));
        let d: DumpSpec = "_buf:4:f".parse().unwrap();
        assert_eq!((d.symbol.as_str(), d.count, d.format), ("_buf", 4, DumpFormat::Float));
        let d: DumpSpec = "y:x".parse().unwrap();
        assert_eq!((d.count, d.format), (1, DumpFormat::Hex));
        assert!("z:0".parse::<DumpSpec>().is_err());
        assert!("z:q".parse::<DumpSpec>().is_err());
        assert!(":3".parse::<DumpSpec>().is_err());
    }
}
