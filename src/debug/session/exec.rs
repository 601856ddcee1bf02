//! The commands at a stop: what each does to the session, the stops and the chip.

use std::io::Write;

use c40_emulator::regs::{num, REG_NAMES};

use super::super::command::{self, Cmd};
use super::super::expr::{self, Val};
use super::super::show::{self, Fmt};
use super::super::symbols::Line;
use super::{c3x_name, no_memory, not_writable, word_of, After, Chip, Entry, Kind, Mode, Session, Why};
use c40_emulator::chip::WatchKind;

impl Session {
    /// One command at a stop (`why`).
    pub(super) fn exec(&mut self, chip: &mut Chip, cmd: Cmd, why: &Why) -> Result<After, String> {
        match cmd {
            Cmd::Run | Cmd::Go(_) | Cmd::Runb | Cmd::Step(_) | Cmd::Next(_) => return self.resume(chip, cmd, why),
            Cmd::Ba(_) | Cmd::Bd(_) | Cmd::Bl | Cmd::Br | Cmd::Wp(..) | Cmd::Bi(_) | Cmd::Bo(_) => self.stop_cmd(chip, cmd)?,
            Cmd::Halt => say!(self, "the run is stopped (Ctrl-C halts a running session)"),
            Cmd::Help => say!(self, "{}", command::HELP),
            Cmd::Quit => return Ok(After::Quit),
            Cmd::Nothing => {}
            other => self.look(chip, other)?,
        }
        Ok(After::Stay)
    }

    /// `run`, `go`, `runb`, `step`, `next`: how the chip goes on.
    fn resume(&mut self, chip: &mut Chip, cmd: Cmd, why: &Why) -> Result<After, String> {
        let what = match &cmd {
            Cmd::Go(_) => "go",
            Cmd::Runb => "runb",
            Cmd::Step(_) => "step",
            Cmd::Next(_) => "next",
            _ => "run",
        };
        self.can_run(why, what)?;
        self.mode = match cmd {
            Cmd::Go(loc) => {
                let (addr, _) = self.location(chip, &loc)?;
                chip.peek(addr).ok_or_else(|| no_memory(addr))?;
                if !self.prog.is_code(addr) {
                    say!(self, "note: 0x{addr:08X} is not in a code section: only an instruction fetched from there stops");
                }
                if !chip.breakpoints().contains(&addr) {
                    chip.add_breakpoint(addr);
                    self.temp = Some(addr);
                }
                Mode::Run
            }
            Cmd::Runb => {
                self.clk_base = chip.cycles();
                self.runb = true;
                Mode::Run
            }
            Cmd::Step(n) => Mode::Step { left: n },
            Cmd::Next(n) => {
                if self.prog.line_of(chip.cpu.pc).is_none() {
                    return Err(format!("next: no C line information at PC 0x{:08X}; use step", chip.cpu.pc));
                }
                Mode::Next { left: n, over: None, steps: 0 }
            }
            _ => Mode::Run,
        };
        Ok(After::Resume)
    }

    /// Breakpoints, watchpoints, `bi`, `bo`.
    fn stop_cmd(&mut self, chip: &mut Chip, cmd: Cmd) -> Result<(), String> {
        match cmd {
            Cmd::Ba(loc) => self.ba(chip, &loc)?,
            Cmd::Bd(what) => self.bd(chip, &what)?,
            Cmd::Bl => self.bl(),
            Cmd::Br => {
                let all: Vec<u32> = self.stops.iter().map(|e| e.id).collect();
                for id in all {
                    self.delete(chip, id);
                }
                say!(self, "all stops deleted");
            }
            Cmd::Wp(a, kind) => {
                let addr = expr::eval_addr(&a, &self.view(chip))?;
                chip.peek(addr).ok_or_else(|| no_memory(addr))?;
                chip.add_watchpoint(addr, kind);
                self.stops.retain(|e| !matches!(e.kind, Kind::Watch(x, _) if x == addr));
                let id = self.add(Kind::Watch(addr, kind));
                say!(self, "watchpoint {id}: {} {}", kind_name(kind), self.place(addr));
            }
            Cmd::Bi(v) => {
                let v = show::parse_vector(&v)?;
                chip.set_break_on_interrupt(v, true);
                if self.entry_of(&|k| matches!(k, Kind::Interrupt(x) if *x == v)).is_none() {
                    self.add(Kind::Interrupt(v));
                }
                say!(self, "stop after the entry of {} (vector 0x{v:02X})", show::vector_name(v));
            }
            Cmd::Bo(arg) => {
                self.stops.retain(|e| !matches!(e.kind, Kind::Overrun(_)));
                match arg.unwrap_or(Some(self.opts.period)) {
                    None => {
                        chip.set_break_on_overrun(None);
                        say!(self, "no overrun stop");
                    }
                    Some(c) => {
                        chip.set_break_on_overrun(Some(c));
                        self.add(Kind::Overrun(c));
                        say!(self, "stop when an ISR's response (from its request) reaches {c} cycles");
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// The watch window, values, memory, disassembly, registers, and changing them.
    fn look(&mut self, chip: &mut Chip, cmd: Cmd) -> Result<(), String> {
        match cmd {
            Cmd::Wa(e, f) => {
                let n = self.watch.len() + 1;
                for l in self.value_lines(chip, &e, f)? {
                    say!(self, "  [{n}] {l}");
                }
                self.watch.push((e, f));
            }
            Cmd::Wd(n) => {
                if n == 0 || n > self.watch.len() {
                    return Err(format!("wd: no watch-window entry {n} ({} entries)", self.watch.len()));
                }
                self.watch.remove(n - 1);
            }
            Cmd::Wr => self.watch.clear(),
            Cmd::Disp(sym, n, f) => self.disp(chip, &sym, n, f)?,
            Cmd::Eval(e, f) => {
                for l in self.value_lines(chip, &e, f)? {
                    say!(self, "{l}");
                }
            }
            Cmd::Clk => self.clk(chip),
            Cmd::Mem(a, n, f) => {
                let addr = expr::eval_addr(&a, &self.view(chip))?;
                self.rows(chip, addr, n, f, false)?;
            }
            Cmd::Dasm(a, n) => {
                let addr = match a {
                    Some(a) => self.location(chip, &a)?.0,
                    None => chip.cpu.pc,
                };
                let text = show::dasm(chip, &self.prog, addr, n)?;
                let _ = self.out.write_all(text.as_bytes());
            }
            Cmd::Reg => {
                let text = show::registers(chip);
                let _ = self.out.write_all(text.as_bytes());
            }
            Cmd::Dma => {
                let text = show::dma(chip);
                let _ = self.out.write_all(text.as_bytes());
            }
            Cmd::Fill(a, n, v) => {
                let addr = expr::eval_addr(&a, &self.view(chip))?;
                let w = word_of(expr::eval(&v, &self.view(chip))?)?;
                for k in 0..n {
                    let at = addr.wrapping_add(k);
                    if !chip.poke(at, w) {
                        return Err(format!("fill: stopped after {k} words: {}", not_writable(chip, at)));
                    }
                }
                say!(self, "filled {n} words from {} with 0x{w:08X}", self.place(addr));
            }
            Cmd::Set(t, v) => self.set(chip, &t, &v)?,
            _ => {}
        }
        Ok(())
    }

    /// `FILE:LINE`, or an address expression (symbols are addresses). Returns the address
    /// and, for a line, the line it was put on.
    fn location(&mut self, chip: &Chip, loc: &str) -> Result<(u32, Option<Line>), String> {
        if let Some((file, line)) = loc.rsplit_once(':') {
            if let Ok(n) = line.trim().parse::<u32>() {
                let (addr, at) = self.prog.line_address(file.trim(), n)?;
                if at != n {
                    say!(self, "{}:{n} has no code: using line {at}", file.trim());
                }
                return Ok((addr, Some(Line { addr, file: file.trim().to_string(), line: at })));
            }
        }
        Ok((expr::eval_addr(loc, &self.view(chip))?, None))
    }

    fn add(&mut self, kind: Kind) -> u32 {
        let id = self.next_id;
        self.next_id += 1;
        self.stops.push(Entry { id, kind, hits: 0 });
        id
    }

    fn ba(&mut self, chip: &mut Chip, loc: &str) -> Result<(), String> {
        let (addr, _) = self.location(chip, loc)?;
        chip.peek(addr).ok_or_else(|| no_memory(addr))?;
        if let Some(id) = self.entry_of(&|k| matches!(k, Kind::Break(a) if *a == addr)) {
            say!(self, "breakpoint {id} is already at {}", self.place(addr));
            return Ok(());
        }
        if self.temp == Some(addr) {
            self.temp = None;
        }
        chip.add_breakpoint(addr);
        let id = self.add(Kind::Break(addr));
        let line = self.c_line(addr).map_or(String::new(), |l| format!("  {l}"));
        say!(self, "breakpoint {id} at {}{line}", self.place(addr));
        if !self.prog.is_code(addr) {
            say!(self, "note: 0x{addr:08X} is not in a code section: only an instruction fetched from there stops");
        }
        Ok(())
    }

    fn delete(&mut self, chip: &mut Chip, id: u32) {
        let Some(i) = self.stops.iter().position(|e| e.id == id) else { return };
        let e = self.stops.remove(i);
        match e.kind {
            Kind::Break(a) => {
                chip.remove_breakpoint(a);
            }
            Kind::Watch(a, _) => {
                chip.remove_watchpoint(a);
            }
            Kind::Interrupt(v) => chip.set_break_on_interrupt(v, false),
            Kind::Overrun(_) => chip.set_break_on_overrun(None),
        }
    }

    fn bd(&mut self, chip: &mut Chip, what: &str) -> Result<(), String> {
        let ids: Vec<u32> = if what.trim() == "*" {
            self.stops.iter().map(|e| e.id).collect()
        } else if let Ok(id) = what.trim().parse::<u32>() {
            if !self.stops.iter().any(|e| e.id == id) {
                return Err(format!("bd: no stop {id} (bl lists them)"));
            }
            vec![id]
        } else if let Some(v) = (1..64u8).find(|&v| show::vector_name(v).eq_ignore_ascii_case(what.trim())) {
            self.stops.iter().filter(|e| matches!(e.kind, Kind::Interrupt(x) if x == v)).map(|e| e.id).collect()
        } else {
            let (addr, _) = self.location(chip, what)?;
            let ids: Vec<u32> =
                self.stops.iter().filter(|e| matches!(e.kind, Kind::Break(a) | Kind::Watch(a, _) if a == addr)).map(|e| e.id).collect();
            if ids.is_empty() {
                return Err(format!("bd: no breakpoint or watchpoint at {}", self.place(addr)));
            }
            ids
        };
        for id in &ids {
            self.delete(chip, *id);
        }
        say!(self, "deleted {}", if ids.is_empty() { "nothing".to_string() } else { ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ") });
        Ok(())
    }

    fn bl(&mut self) {
        if self.stops.is_empty() {
            say!(self, "no stops set");
            return;
        }
        let rows: Vec<String> = self
            .stops
            .iter()
            .map(|e| {
                let what = match e.kind {
                    Kind::Break(a) => {
                        let l = self.c_line(a).map_or(String::new(), |l| format!("  {l}"));
                        format!("break      {}{l}", self.place(a))
                    }
                    Kind::Watch(a, k) => format!("watch {:<4} {}", kind_name(k), self.place(a)),
                    Kind::Interrupt(v) => format!("interrupt  {} (vector 0x{v:02X})", show::vector_name(v)),
                    Kind::Overrun(c) => format!("overrun    ISR response >= {c} cycles"),
                };
                format!("{:>3}  {what}  (hits {})", e.id, e.hits)
            })
            .collect();
        for r in rows {
            say!(self, "{r}");
        }
    }

    /// `disp SYM [N] [fmt]` (`n` 0: no count given): N words from SYM; a struct/union
    /// object (or a member path to one, or to an array) without a count member by member.
    fn disp(&mut self, chip: &Chip, sym: &str, n: u32, f: Option<Fmt>) -> Result<(), String> {
        if n == 0 {
            if let Some((addr, fields)) = self.aggregate(chip, sym)? {
                let words = fields.iter().map(|x| x.offset + x.count).max().unwrap_or(0);
                let what = self.member_at(chip, sym)?.map_or_else(|| self.prog.lookup(sym.trim()).and_then(|s| s.layout.as_ref().map(|l| l.kind())), |(_, l)| Some(l.kind()));
                let what = what.map_or(String::new(), |k| format!(", {k}"));
                say!(self, "{sym} at {}{what}, {words} word{}:", self.place(addr), if words == 1 { "" } else { "s" });
                for l in self.field_lines(chip, sym.trim(), addr, &fields, f)? {
                    say!(self, "  {l}");
                }
                return Ok(());
            }
        }
        let n = n.max(1);
        let addr = expr::eval_addr(sym, &self.view(chip))?;
        let f = f.unwrap_or(self.fmt_of(chip, sym));
        say!(self, "{sym} at {}, {n} word{}, {}:", self.place(addr), if n == 1 { "" } else { "s" }, f.name());
        self.rows(chip, addr, n, f, true)
    }

    /// Memory rows of 4 words: `ADDR:  w w w w` (`indexed`: `[k] w` entries).
    fn rows(&mut self, chip: &Chip, addr: u32, n: u32, f: Fmt, indexed: bool) -> Result<(), String> {
        chip.peek(addr).ok_or_else(|| no_memory(addr))?;
        let per = if f == Fmt::All && indexed { 1 } else { 4 };
        let mut k = 0;
        while k < n {
            let mut cells = Vec::new();
            for j in k..(k + per).min(n) {
                let at = addr.wrapping_add(j);
                let Some(w) = chip.peek(at) else {
                    for c in cells {
                        say!(self, "{c}");
                    }
                    return Err(no_memory(at));
                };
                let v = if indexed { show::value(Val::word(w), f) } else { show::cell(w, f) };
                cells.push(if indexed { format!("[{j}] {v:<14}") } else { format!("{v:>12}") });
            }
            let row = if indexed { format!("  {}", cells.join("  ")) } else { format!("{:08x}:  {}", addr.wrapping_add(k), cells.join(" ")) };
            say!(self, "{}", row.trim_end());
            k += per;
        }
        Ok(())
    }

    fn clk(&mut self, chip: &Chip) {
        let c = chip.cycles();
        say!(self, "CLK = {} H1 cycles (since cycle {})", c.wrapping_sub(self.clk_base), self.clk_base);
        say!(self, "cycle {c} = {:.9} s emulated", c as f64 / self.opts.h1_hz);
        let period = self.opts.period;
        match (chip.open_isr(), chip.last_isr_entry()) {
            (Some(o), _) => {
                let lat = match o.first {
                    Some(f) => (f - o.asserted).to_string(),
                    None => format!("{} (the ISR's first instruction is next)", c.saturating_sub(o.asserted)),
                };
                let used = c.saturating_sub(o.asserted);
                say!(
                    self,
                    "in ISR {} (vector 0x{:02X}): requested at cycle {}, entry at cycle {} ({} cycles ago), latency {lat}",
                    show::vector_name(o.vector),
                    o.vector,
                    o.asserted,
                    o.entry,
                    c.saturating_sub(o.entry)
                );
                say!(self, "  response so far {used} cycles: headroom {} of the {period}-cycle period", period as i64 - used as i64);
            }
            (None, Some((v, e))) => {
                say!(self, "not in an ISR; the last interrupt entry ({}, vector 0x{v:02X}) began {} cycles ago", show::vector_name(v), c.saturating_sub(e))
            }
            (None, None) => say!(self, "no interrupt taken yet"),
        }
    }

    /// The word `set` stores in memory: as C assigns it when the target is a symbol whose
    /// COFF type is known (the embedded compiler writes them, `cl30 -g` too): a decimal
    /// integer given to a float becomes that float (`alpha = 0` is 0.0, not the word 0,
    /// which is 1.0), a fraction given to an integer is refused; else the value's own word.
    fn typed_word(&self, chip: &Chip, t: &str, v: &str, val: Val) -> Result<u32, String> {
        let member = self.member_type(chip, t);
        let name = if member.is_some() { t.trim() } else { t.trim().split('[').next().unwrap_or("").trim() };
        let local = self.view(chip).local(name).map(|(_, l)| l.typ);
        // a pointer is no float or integer here; an array's element is its basic type
        let scalar = |t: u16| if (t >> 4) & 3 == 1 { 0 } else { t & 0xF };
        let basic = member.or(local).map(scalar).unwrap_or_else(|| self.prog.lookup(name).filter(|s| !s.code).map_or(0, |s| s.basic_type));
        match (basic, &val) {
            (6 | 7, Val::Word { .. }) => {
                if let Ok(i) = v.trim().parse::<i64>() {
                    return word_of(Val::Float(i as f64));
                }
            }
            (2..=5 | 12..=15, Val::Float(x)) => return Err(format!("`{name}` is an integer: {x} is not one (give a whole number)")),
            _ => {}
        }
        word_of(val)
    }

    fn set(&mut self, chip: &mut Chip, t: &str, v: &str) -> Result<(), String> {
        let val = expr::eval(v, &self.view(chip))?;
        let name = t.trim().to_ascii_uppercase();
        let reg = REG_NAMES.iter().position(|r| *r == name).map(|n| n as u8);
        match (name.as_str(), reg) {
            ("CLK", _) => {
                let w = match val {
                    Val::Word { bits, .. } => bits as u64,
                    Val::Float(_) => return Err("CLK takes an integer".into()),
                };
                self.clk_base = chip.cycles().wrapping_sub(w);
                say!(self, "CLK = {w}");
                return Ok(());
            }
            ("PC", _) => chip.cpu.pc = word_of(val)?,
            ("IVTP", _) => chip.cpu.ivtp = word_of(val)?,
            ("TVTP", _) => chip.cpu.tvtp = word_of(val)?,
            ("IE" | "IF" | "IOF", _) => return Err(c3x_name(t.trim())),
            (_, Some(n)) => {
                let ext = c40_emulator::regs::is_ext(n);
                match val {
                    Val::Float(x) if ext => {
                        let e = c40_emulator::float::extended_from_f64(x).ok_or_else(|| format!("{x} has no C40 extended value"))?;
                        chip.cpu.set_ext(n, e);
                    }
                    Val::Word { ext: Some(e), .. } if ext => chip.cpu.set_ext(n, e),
                    // ST raw (a debugger sets what it is told; set_reg would apply RM's rule)
                    v if n == num::ST => chip.cpu.r[num::ST as usize] = word_of(v)?,
                    v => chip.cpu.set_reg(n, word_of(v)?),
                }
            }
            (_, None) => {
                let addr = expr::eval_addr(t, &self.view(chip))?;
                let w = self.typed_word(chip, t, v, val)?;
                if !chip.poke(addr, w) {
                    return Err(not_writable(chip, addr));
                }
                // (The value as its type reads it; an untyped word as a float, as before.)
                let typed = if self.member_type(chip, t).is_some() { t } else { t.split('[').next().unwrap_or("") };
                let shown = match self.fmt_of(chip, typed) {
                    Fmt::All => show::single(w),
                    f => show::value(Val::word(w), f),
                };
                say!(self, "{} = 0x{w:08X} ({shown})", self.place(addr));
                return Ok(());
            }
        }
        let shown = expr::eval(t, &self.view(chip)).map(|v| show::value(v, Fmt::All)).unwrap_or_default();
        say!(self, "{} = {shown}", t.trim());
        Ok(())
    }
}

fn kind_name(k: WatchKind) -> &'static str {
    match k {
        WatchKind::Read => "r",
        WatchKind::Write => "w",
        WatchKind::ReadWrite => "rw",
    }
}
