//! The debugging session: the stops it set, the watch window, the cycle counter, and the
//! loop that runs the lab's slices ([`Supervisor`]) and reads commands where it stops.

use std::cell::RefCell;
use std::io::Write;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use c40_emulator::chip::{Stop, WatchHit, WatchKind, C40};
use c40_emulator::regs::{num, REG_NAMES};
use c40_loader::lab_target::Supervisor;
use c40_peripherals::lab_board::SeedBoard;

use super::command;
use super::expr::{self, Env, Val};
use super::show::{self, Fmt};
use super::symbols::Program;

type Chip = C40<SeedBoard>;

/// Where commands come from.
pub trait Lines {
    /// The next command line, and whether to echo it after the prompt (a script's lines
    /// are echoed so the transcript shows them); `None`: the input has ended.
    fn next_line(&mut self) -> Option<(String, bool)>;
}

/// The session's settings.
pub struct Options {
    /// The sample period (H1 cycles): the ISR budget `?clk` and `bo` measure against.
    pub period: u64,
    /// H1 cycles per second.
    pub h1_hz: f64,
    /// The prompt echoed before a script's lines.
    pub prompt: String,
}

/// The debugger: give [`Debugger::supervisor`] to the lab, run, then [`Debugger::finish`].
pub struct Debugger(Rc<RefCell<Session>>);

struct Handle(Rc<RefCell<Session>>);

impl Supervisor for Handle {
    fn run_until(&mut self, chip: &mut Chip, limit: u64) -> Result<Stop, String> {
        self.0.borrow_mut().slice(chip, limit)
    }
}

/// Longest `next`: instructions without reaching a new C line.
const NEXT_LIMIT: u64 = 20_000_000;

#[derive(Clone, Debug)]
enum Kind {
    Break(u32),
    Watch(u32, WatchKind),
    Interrupt(u8),
    Overrun(u64),
}

struct Entry {
    id: u32,
    kind: Kind,
    hits: u64,
}

#[derive(Clone, Copy, Debug)]
enum Mode {
    Run,
    Step { left: u64 },
    /// `next`: lines left, the SP a call or interrupt entry was made from while its code
    /// is being stepped over, instructions so far.
    Next { left: u64, over: Option<u32>, steps: u64 },
}

#[derive(Clone, Debug)]
enum Why {
    Entry,
    Break(u32),
    Watch(WatchHit),
    Interrupt(u8),
    Overrun(u8, u64),
    Halt,
    Step,
    NextGaveUp(u64),
    /// The chip stopped for good (halt loop, IDLE, SWI, fault, a comm port never ready).
    Ended(Stop),
    Finished(String),
}

struct Session {
    prog: Program,
    opts: Options,
    input: Box<dyn Lines>,
    out: Box<dyn Write>,
    halt: Arc<AtomicBool>,
    stops: Vec<Entry>,
    next_id: u32,
    watch: Vec<(String, Option<Fmt>)>,
    clk_base: u64,
    mode: Mode,
    pause: Option<Why>,
    /// `go ADDR`'s breakpoint, when it is not one of the user's.
    temp: Option<u32>,
    runb: bool,
    quit: bool,
    started: bool,
    /// The host program has all its data.
    over: bool,
}

macro_rules! say {
    ($s:expr, $($a:tt)*) => {{ let _ = writeln!($s.out, $($a)*); }};
}

// the commands (after `say!`, which they use)
mod exec;
mod members;

enum After {
    Stay,
    Resume,
    Quit,
}

impl Debugger {
    pub fn new(prog: Program, opts: Options, input: Box<dyn Lines>, out: Box<dyn Write>, halt: Arc<AtomicBool>) -> Debugger {
        Debugger(Rc::new(RefCell::new(Session {
            prog,
            opts,
            input,
            out,
            halt,
            stops: Vec::new(),
            next_id: 1,
            watch: Vec::new(),
            clk_base: 0,
            mode: Mode::Run,
            pause: None,
            temp: None,
            runb: false,
            quit: false,
            started: false,
            over: false,
        })))
    }

    /// The lab's supervisor: runs the slices, stops and reads commands.
    pub fn supervisor(&self) -> Box<dyn Supervisor> {
        Box::new(Handle(self.0.clone()))
    }

    /// The user quit (or the input ended) before the run was over.
    pub fn quit(&self) -> bool {
        self.0.borrow().quit
    }

    /// Print a line into the transcript.
    pub fn say(&self, text: &str) {
        let mut s = self.0.borrow_mut();
        say!(s, "{text}");
        let _ = s.out.flush();
    }

    /// The run is over (`summary` says how): a last stop where the chip can still be
    /// looked at, until `quit` or the end of the input.
    pub fn finish(&self, chip: &mut Chip, summary: &str) {
        let mut s = self.0.borrow_mut();
        s.over = true;
        let _ = s.command_loop(chip, Why::Finished(summary.to_string()));
        let _ = s.out.flush();
    }
}

/// The expression environment over the stopped chip.
struct View<'a> {
    chip: &'a Chip,
    prog: &'a Program,
    clk: u64,
}

impl Env for View<'_> {
    fn reg(&self, name: &str) -> Option<Result<Val, String>> {
        let u = name.to_ascii_uppercase();
        let c = &self.chip.cpu;
        let w = |v: u32| Some(Ok(Val::word(v)));
        match u.as_str() {
            "PC" => return w(c.pc),
            "IVTP" => return w(c.ivtp),
            "TVTP" => return w(c.tvtp),
            "CLK" => return w(self.clk as u32),
            "IE" | "IF" | "IOF" => {
                return Some(Err(c3x_name(name)))
            }
            _ => {}
        }
        let n = REG_NAMES.iter().position(|r| *r == u)? as u8;
        let ext = c40_emulator::regs::is_ext(n).then(|| c.ext(n));
        Some(Ok(Val::Word { bits: c.r[n as usize], ext }))
    }

    fn sym(&self, name: &str) -> Option<(u32, bool)> {
        if let Some((a, _)) = self.local(name) {
            return Some((a, false));
        }
        self.prog.lookup(name).map(|s| (s.addr, s.code))
    }

    fn mem(&self, addr: u32) -> Result<u32, String> {
        self.chip.peek(addr).ok_or_else(|| no_memory(addr))
    }

    fn member(&self, name: &str, steps: &[expr::Step]) -> Option<Result<u32, String>> {
        if let Some((a, l)) = self.local(name) {
            let layout = l.layout.as_deref()?;
            return Some(layout.find(name, steps).map(|(off, _)| a.wrapping_add(off)));
        }
        self.prog.member(name, steps).map(|r| r.map(|(a, _)| a))
    }
}

impl View<'_> {
    /// A parameter or local of the function the PC is in, and its address: the frame
    /// pointer (AR3) plus its offset. In the prologue (`PUSH FP`, `LDI SP,FP`) the frame
    /// pointer is the one it is about to set: SP + 1 before the push, SP after it.
    fn local(&self, name: &str) -> Option<(u32, &super::symbols::Local)> {
        let pc = self.chip.cpu.pc;
        let l = self.prog.local(pc, name)?;
        let sp = self.chip.cpu.r[num::SP as usize];
        let fp = match pc.wrapping_sub(self.prog.function_start(pc)?) {
            0 => sp.wrapping_add(1),
            1 => sp,
            _ => self.chip.cpu.r[(num::AR0 + 3) as usize],
        };
        Some((fp.wrapping_add(l.offset as u32), l))
    }
}

/// The C3x's IE/IF/IOF are other registers on the C40 (C4x guide ch. 3: DIE, IIE, IIF).
fn c3x_name(n: &str) -> String {
    format!("`{n}` is a C3x register name: on the C40 the interrupt enables are DIE and IIE, the flags (and the IIOF pins) IIF")
}

fn no_memory(addr: u32) -> String {
    format!("0x{addr:08X}: no memory there (outside the board's map)")
}

/// Why `chip.poke(addr)` failed.
fn not_writable(chip: &Chip, addr: u32) -> String {
    match chip.peek(addr) {
        Some(_) => format!("0x{addr:08X}: not writable (the boot ROM, or a device register)"),
        None => no_memory(addr),
    }
}

/// The word a value stores into memory: a float literal as a C40 single.
fn word_of(v: Val) -> Result<u32, String> {
    match v {
        Val::Word { bits, .. } => Ok(bits),
        Val::Float(x) => c40_emulator::float::single_from_f64(x).ok_or_else(|| format!("{x} has no C40 single-precision value")),
    }
}

fn is_call(word: u32, pc: u32) -> bool {
    let t = c40_emulator::disasm::disasm_word(word, pc);
    ["CALL", "LAJ", "TRAP", "LAT"].iter().any(|p| t.starts_with(p))
}

impl Session {
    fn view<'a>(&'a self, chip: &'a Chip) -> View<'a> {
        View { chip, prog: &self.prog, clk: chip.cycles().wrapping_sub(self.clk_base) }
    }

    /// The supervisor's slice (see [`Supervisor::run_until`]).
    fn slice(&mut self, chip: &mut Chip, limit: u64) -> Result<Stop, String> {
        if !self.started {
            self.started = true;
            self.pause = Some(Why::Entry);
        }
        loop {
            if let Some(why) = self.pause.take() {
                let ended = match why {
                    Why::Ended(s) => Some(s),
                    _ => None,
                };
                self.command_loop(chip, why)?;
                if let Some(s) = ended {
                    return Ok(s);
                }
                chip.resume_here();
                self.halt.store(false, Ordering::SeqCst);
            }
            if self.halt.swap(false, Ordering::SeqCst) {
                self.pause = Some(Why::Halt);
                continue;
            }
            if let Mode::Run = self.mode {
                let stop = chip.run_until(limit);
                match self.stopped(chip, stop) {
                    Some(why) => self.pause = Some(why),
                    None => return Ok(stop),
                }
                continue;
            }
            let f = chip.cpu.next_fetch_cycle();
            if f >= limit {
                return Ok(Stop::Limit);
            }
            self.one_step(chip, f);
        }
    }

    /// A run stopped: why to pause (`None`: the slice is done).
    fn stopped(&mut self, chip: &mut Chip, stop: Stop) -> Option<Why> {
        if stop == Stop::Limit {
            return None;
        }
        if let Some(t) = self.temp.take() {
            chip.remove_breakpoint(t);
        }
        let hit = |s: &mut Self, f: &dyn Fn(&Kind) -> bool| {
            for e in s.stops.iter_mut().filter(|e| f(&e.kind)) {
                e.hits += 1;
            }
        };
        Some(match stop {
            Stop::Break { pc } => {
                hit(self, &|k| matches!(k, Kind::Break(a) if *a == pc));
                Why::Break(pc)
            }
            Stop::Watch { hit: h, .. } => {
                hit(self, &|k| matches!(k, Kind::Watch(a, _) if *a == h.addr));
                Why::Watch(h)
            }
            Stop::Interrupt { vector, .. } => {
                hit(self, &|k| matches!(k, Kind::Interrupt(v) if *v == vector));
                Why::Interrupt(vector)
            }
            Stop::Overrun { vector, asserted, .. } => {
                hit(self, &|k| matches!(k, Kind::Overrun(_)));
                Why::Overrun(vector, asserted)
            }
            other => Why::Ended(other),
        })
    }

    /// One step of `step`/`next` (the next fetch slot `f` is inside the slice).
    fn one_step(&mut self, chip: &mut Chip, f: u64) {
        let pc0 = chip.cpu.pc;
        let word = chip.peek(pc0).unwrap_or(0);
        let sp0 = chip.cpu.r[num::SP as usize];
        let (i0, ack0) = (chip.cpu.instructions, chip.cpu.last_interrupt_ack());
        let stop = chip.run_until(f + 1);
        let instr = chip.cpu.instructions != i0;
        let entry = !instr && chip.cpu.last_interrupt_ack() != ack0;
        let stepped = instr || entry;
        if let Mode::Step { .. } = self.mode {
            if instr {
                say!(self, "{}", show::dis_line(pc0, word));
            } else if entry {
                let v = chip.open_isr().map(|o| o.vector).unwrap_or(0);
                let at = self.place(chip.cpu.pc);
                say!(self, "-- interrupt {} (vector 0x{v:02X}) taken: the ISR starts at {at}", show::vector_name(v));
            }
        }
        match &mut self.mode {
            Mode::Step { left } => {
                if stepped {
                    *left -= 1;
                    if *left == 0 {
                        self.pause = Some(Why::Step);
                    }
                }
            }
            Mode::Next { left, over, steps } => {
                *steps += stepped as u64;
                // a call or an interrupt entry pushes: its code is stepped over until the
                // stack is back (a call not taken pushes nothing)
                let sp = chip.cpu.r[num::SP as usize];
                if over.is_none() && (entry || (instr && is_call(word, pc0))) {
                    *over = Some(sp0);
                }
                if over.is_some_and(|o| sp <= o) {
                    *over = None;
                }
                let pc = chip.cpu.pc;
                if over.is_none() && stepped && self.prog.line_starting(pc).is_some() {
                    *left -= 1;
                    if *left == 0 {
                        self.pause = Some(Why::Step);
                    }
                } else if *steps >= NEXT_LIMIT {
                    self.pause = Some(Why::NextGaveUp(*steps));
                }
            }
            Mode::Run => {}
        }
        if let Some(why) = self.stopped(chip, stop) {
            self.pause = Some(why);
        }
    }

    /// `<label>` of an address with its hex.
    fn place(&self, addr: u32) -> String {
        match self.prog.describe(addr) {
            Some(d) => format!("{addr:08x} {d}"),
            None => format!("{addr:08x}"),
        }
    }

    /// The C line of an address, `FILE:N  text`.
    fn c_line(&self, addr: u32) -> Option<String> {
        self.prog.line_of(addr).map(|l| self.prog.line_text(l))
    }

    fn entry_of(&self, k: &dyn Fn(&Kind) -> bool) -> Option<u32> {
        self.stops.iter().find(|e| k(&e.kind)).map(|e| e.id)
    }

    fn reason(&self, chip: &Chip, why: &Why) -> String {
        match why {
            Why::Entry if chip.cpu.pc == self.prog.entry => "stopped at the entry point".into(),
            Why::Entry => "stopped".into(),
            Why::Break(pc) => match self.entry_of(&|k| matches!(k, Kind::Break(a) if a == pc)) {
                Some(id) => {
                    let hits = self.stops.iter().find(|e| e.id == id).map_or(0, |e| e.hits);
                    format!("breakpoint {id} (hit {hits})")
                }
                None => "reached".into(),
            },
            Why::Watch(h) => {
                let id = self.entry_of(&|k| matches!(k, Kind::Watch(a, _) if *a == h.addr)).unwrap_or(0);
                format!(
                    "watchpoint {id}: {} 0x{:08X} ({}) at {} by the instruction that started at cycle {}",
                    if h.write { "write of" } else { "read of" },
                    h.value,
                    show::single(h.value),
                    self.place(h.addr),
                    h.cycle
                )
            }
            Why::Interrupt(v) => {
                let o = chip.open_isr();
                let at = o.map_or(String::new(), |o| format!(": requested at cycle {}, entry at cycle {}", o.asserted, o.entry));
                format!("interrupt {} (vector 0x{v:02X}) taken{at}", show::vector_name(*v))
            }
            Why::Overrun(v, asserted) => format!(
                "ISR overrun: {} (vector 0x{v:02X}) still running {} cycles after its request at cycle {asserted} (threshold {})",
                show::vector_name(*v),
                chip.cpu.next_fetch_cycle().saturating_sub(*asserted),
                chip.break_on_overrun().unwrap_or(0)
            ),
            Why::Halt => "halted (Ctrl-C)".into(),
            Why::Step => "stepped".into(),
            Why::NextGaveUp(n) => format!("next: no new C line after {n} instructions; stopped"),
            Why::Ended(s) => format!("the DSP stopped for good: {}", ended(s)),
            Why::Finished(s) => s.clone(),
        }
    }

    /// What a stop shows: why, where (label, C line, the next instruction), when, the
    /// watch window.
    fn show_stop(&mut self, chip: &Chip, why: &Why) {
        if let Why::Entry | Why::Halt = why {
            // after the host program's console line (`Training ..... `), or the `^C`
            say!(self, "");
        }
        let r = self.reason(chip, why);
        let pc = chip.cpu.pc;
        say!(self, "{r}: {}", self.place(pc));
        if let Some(l) = self.c_line(pc) {
            say!(self, "{l}");
        }
        match chip.peek(pc) {
            Some(w) => say!(self, "{}", show::dis_line(pc, w)),
            None => say!(self, "{pc:08x}:  (no memory)"),
        }
        let c = chip.cycles();
        say!(self, "cycle {c} ({:.9} s emulated), CLK {}", c as f64 / self.opts.h1_hz, c.wrapping_sub(self.clk_base));
        if std::mem::take(&mut self.runb) {
            say!(self, "runb: {} cycles", c.wrapping_sub(self.clk_base));
        }
        self.show_watch(chip);
    }

    fn show_watch(&mut self, chip: &Chip) {
        let mut lines = Vec::new();
        for (i, (e, f)) in self.watch.iter().enumerate() {
            match self.value_lines(chip, e, *f) {
                Ok(v) => lines.extend(v.into_iter().map(|l| format!("  [{}] {l}", i + 1))),
                Err(m) => lines.push(format!("  [{}] {e}: {m}", i + 1)),
            }
        }
        for l in lines {
            say!(self, "{l}");
        }
    }

    /// The default format of an expression: its symbol's type when it is one symbol, its
    /// member's when it is a member path (`state.a.x`).
    fn fmt_of(&self, chip: &Chip, e: &str) -> Fmt {
        if let Some(t) = self.member_type(chip, e) {
            return members::coff_fmt(t);
        }
        let e = e.trim().trim_start_matches('&');
        if let Some((_, l)) = self.view(chip).local(e) {
            return members::coff_fmt(l.typ);
        }
        self.prog.lookup(e).filter(|s| !s.code).map_or(Fmt::All, |s| Fmt::for_type(s.basic_type))
    }

    fn command_loop(&mut self, chip: &mut Chip, why: Why) -> Result<(), String> {
        self.show_stop(chip, &why);
        loop {
            let _ = self.out.flush();
            let Some((line, echo)) = self.input.next_line() else {
                say!(self, "end of input: the session ends");
                if !self.over {
                    self.quit = true;
                }
                return Err("quit from the debugger".into());
            };
            if echo {
                say!(self, "{}{line}", self.opts.prompt);
            }
            match command::parse(&line).and_then(|c| self.exec(chip, c, &why)) {
                Ok(After::Stay) => {}
                Ok(After::Resume) => return Ok(()),
                Ok(After::Quit) => {
                    if !self.over {
                        self.quit = true;
                    }
                    return Err("quit from the debugger".into());
                }
                Err(e) => say!(self, "error: {e}"),
            }
        }
    }

    /// May the chip run on from this stop?
    fn can_run(&self, why: &Why, what: &str) -> Result<(), String> {
        if self.over {
            return Err(format!("{what}: the run is over (the host program has all its data); quit ends the session"));
        }
        if matches!(why, Why::Ended(_)) && what != "run" {
            return Err(format!("{what}: the DSP has stopped for good; run lets the lab end the run, quit abandons it"));
        }
        Ok(())
    }

}


/// A final chip stop in words.
fn ended(s: &Stop) -> String {
    match s {
        Stop::Halt { pc } => format!("halt loop (B $) at PC 0x{pc:08X} with no interrupt able to leave it"),
        Stop::Idle { pc } => format!("IDLE with nothing able to wake it, PC 0x{pc:08X}"),
        Stop::Swi { pc } => format!("SWI at PC 0x{pc:08X}"),
        Stop::Fault(f) => format!("{f}"),
        Stop::Blocked { pc, why } => format!("a comm-port access at PC 0x{pc:08X} that can never complete ({why:?})"),
        other => format!("{other:?}"),
    }
}
