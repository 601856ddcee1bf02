//! Human-readable instruction trace, one line per event.
//!
//! ```text
//! # c40emu trace: cycle (H1) pc word instruction, registers changed, stalls
//!           10 00000100 08700030  LDI 48,DP                    DP=00000030
//!           12 00000101 15600000  STI R0,*AR0                  ; +2 register rule 5
//!           14 ; irq taken vector 04 isr 00000200 return 00000102 asserted 9
//! ```
//!
//! Instruction lines: cycle right-aligned in 12 columns, PC and word in hex, then (if a
//! disassembler callback was given) the text padded to [`TextSink::TEXT_WIDTH`] columns,
//! then `REG=value` for each register changed (10 hex digits for the 40-bit R0–R11, 8
//! otherwise; `+n` if more changed than the event holds), then `; +stall cause rule id` for
//! a stalled instruction. Other events are `cycle ; description` lines. Trailing spaces
//! are trimmed. One `String` buffer is reused: no allocation per event once it has grown
//! (unless the disassembler callback allocates).

use crate::event::*;
use crate::tracer::{Sink, Sticky};
use std::fmt::Write as _;
use std::io::{self, BufWriter, Write};

/// Disassembler callback: append the text for `(word, pc)` to the buffer.
pub type Disasm = Box<dyn FnMut(u32, u32, &mut String)>;

/// Streaming text trace. See the module docs for the format.
pub struct TextSink<W: Write> {
    w: BufWriter<W>,
    err: Sticky,
    line: String,
    disasm: Option<Disasm>,
    reg_name: fn(u8) -> &'static str,
    header: bool,
}

impl<W: Write> TextSink<W> {
    /// Width of the disassembly column.
    pub const TEXT_WIDTH: usize = 28;

    pub fn new(w: W) -> Self {
        TextSink {
            w: BufWriter::with_capacity(64 * 1024, w),
            err: Sticky::default(),
            line: String::with_capacity(256),
            disasm: None,
            reg_name,
            header: false,
        }
    }

    /// Disassembly appended into a reused buffer (no allocation needed).
    pub fn with_disasm(mut self, f: impl FnMut(u32, u32, &mut String) + 'static) -> Self {
        self.disasm = Some(Box::new(f));
        self
    }

    /// Disassembly from a `Fn(word, pc) -> String` (allocates one string per instruction).
    pub fn with_disasm_fn(self, f: impl Fn(u32, u32) -> String + 'static) -> Self {
        self.with_disasm(move |w, pc, out| out.push_str(&f(w, pc)))
    }

    /// Register names other than the C4x defaults of [`reg_name`].
    pub fn with_reg_names(mut self, f: fn(u8) -> &'static str) -> Self {
        self.reg_name = f;
        self
    }

    /// The line for `e` in `self.line`, newline-terminated, trailing spaces trimmed.
    fn format(&mut self, e: &Event) {
        let l = &mut self.line;
        l.clear();
        let _ = write!(l, "{:>12} ", e.cycle());
        match e {
            Event::Instr(i) => Self::instr_line(l, i, self.disasm.as_mut(), self.reg_name),
            Event::Bus(b) => bus_line(l, b),
            Event::Pin(p) => {
                let _ = write!(
                    l,
                    "; pin {} {}",
                    p.pin.name(),
                    if p.high { "high" } else { "low" }
                );
            }
            Event::IrqLatched(i) => {
                let _ = write!(l, "; irq latched vector {:02x}", i.vector);
            }
            Event::IrqTaken(t) => {
                let _ = write!(
                    l,
                    "; irq taken vector {:02x} isr {:08x} return {:08x} asserted {}",
                    t.vector, t.isr_pc, t.return_pc, t.asserted
                );
            }
            Event::Reti(r) => {
                let _ = write!(l, "; reti at {:08x} return {:08x}", r.pc, r.return_pc);
            }
            Event::DmaWord(d) => {
                let _ = write!(
                    l,
                    "; dma{} {:08x} -> {:08x} = {:08x}",
                    d.channel, d.src, d.dst, d.value
                );
            }
            Event::DmaState(d) => {
                let _ = write!(
                    l,
                    "; dma{} {}",
                    d.channel,
                    if d.active { "start" } else { "stop" }
                );
            }
            Event::Comm(c) => {
                let d = if c.dir == Dir::Read { "in" } else { "out" };
                let _ = write!(l, "; comm{} {} {:08x}", c.port, d, c.value);
            }
            Event::Dsplink(d) => dsplink_line(l, d),
            Event::DmSample(s) => dm_sample_line(l, s),
            Event::DmLost(s) => {
                let _ = write!(l, "; dm lost sample {}", s.k);
            }
            Event::Lia(w) => lia_line(l, w),
            Event::Marker(m) => {
                let _ = write!(l, "; marker {} arg {}", m.id, m.arg);
            }
        }
        let t = l.trim_end().len();
        l.truncate(t);
        l.push('\n');
    }

    /// An instruction line after the cycle (module doc): PC and word, the disassembly padded
    /// to [`Self::TEXT_WIDTH`], the registers changed, then the stall and its rule.
    fn instr_line(
        l: &mut String,
        i: &Instr,
        disasm: Option<&mut Disasm>,
        reg_name: fn(u8) -> &'static str,
    ) {
        let _ = write!(l, "{:08x} {:08x}", i.pc, i.word);
        if let Some(d) = disasm {
            l.push_str("  ");
            let start = l.len();
            d(i.word, i.pc, l);
            let used = l[start..].chars().count();
            for _ in used..Self::TEXT_WIDTH {
                l.push(' ');
            }
        }
        for (r, v) in i.regs.iter() {
            let name = reg_name(r);
            if reg_is_ext(r) {
                let _ = write!(l, " {name}={v:010x}");
            } else {
                let _ = write!(l, " {name}={:08x}", v as u32);
            }
        }
        if i.regs.dropped() > 0 {
            let _ = write!(l, " +{}", i.regs.dropped());
        }
        if i.stall > 0 {
            let _ = write!(l, " ; +{} {}", i.stall, i.cause.name());
            if i.rule != NO_RULE {
                let _ = write!(l, " rule {}", i.rule);
            }
        }
    }
}

/// An external-bus access: direction, strobe, address, value, wait states and who asked.
fn bus_line(l: &mut String, b: &BusAccess) {
    let _ = write!(
        l,
        "; bus {} {} {:08x} = {:08x} wait {} by ",
        rw(b.dir),
        b.strobe.name(),
        b.addr,
        b.value,
        b.wait
    );
    match b.by {
        Initiator::Cpu => l.push_str("cpu"),
        Initiator::Fetch => l.push_str("fetch"),
        Initiator::Dma(c) => {
            let _ = write!(l, "dma{c}");
        }
    }
}

/// A DSPLINK access: direction, address, value and wait states.
fn dsplink_line(l: &mut String, d: &Dsplink) {
    let _ = write!(
        l,
        "; dsplink {} {:08x} = {:08x} wait {}",
        rw(d.dir),
        d.addr,
        d.value,
        d.wait
    );
}

/// A daughter-module sample: its number, both channels' codes, and whether it was late.
fn dm_sample_line(l: &mut String, s: &DmSample) {
    let _ = write!(l, "; dm sample {} codes {} {}", s.k, s.codes[0], s.codes[1]);
    if s.late {
        let _ = write!(l, " late");
    }
}

/// A LIA word, named by the host's side of the transfer.
fn lia_line(l: &mut String, w: &LiaWord) {
    let d = if w.dir == Dir::Write {
        "to host"
    } else {
        "from host"
    };
    let _ = write!(l, "; lia {} {:08x}", d, w.value);
}

fn rw(d: Dir) -> &'static str {
    match d {
        Dir::Read => "r",
        Dir::Write => "w",
    }
}

impl<W: Write> Sink for TextSink<W> {
    fn event(&mut self, e: &Event) {
        if !self.err.ok() {
            return;
        }
        if !self.header {
            self.header = true;
            let r = self.w.write_all(
                b"# c40emu trace: cycle (H1) pc word instruction, registers changed, stalls\n",
            );
            self.err.keep(r);
        }
        self.format(e);
        let r = self.w.write_all(self.line.as_bytes());
        self.err.keep(r);
    }

    fn finish(&mut self) -> io::Result<()> {
        let r = self.w.flush();
        self.err.keep(r);
        self.err.take()
    }
}
