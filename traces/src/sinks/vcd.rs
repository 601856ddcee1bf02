//! Value Change Dump (IEEE 1364 §18) of the chip's and the board's activity, for GTKWave.
//!
//! # Time
//! `$timescale 1ns $end`; a cycle stamp `c` is written as `#(c × cycle_ns)`. The default
//! `cycle_ns` is 40 (the H1 cycle of a 50 MHz C40). VCD only allows 1/10/100 multiples of a
//! unit, so 40 ns cannot be the timescale itself; with [`VcdSink::with_cycle_ns`]`(1)` the
//! time axis is in cycles (read "ns" as "cycles"). The header's `$comment` says which.
//!
//! # Signals
//! Scope `c40`:
//! - `iiof0`..`iiof3`, `nmi`: pin levels (active low, idle high) from [`PinChange`].
//! - `isr`: 1 while an ISR runs ([`IrqTaken`] .. [`Reti`]), `isr_vector[7:0]`.
//! - `strb0`, `strb1`, `lstrb0`, `lstrb1`: high for 1 + wait cycles per external access;
//!   `strb0_addr[31:0]`.. the last address on that strobe.
//! - `cpN_in`, `cpN_out` (N = 0..5): one-cycle pulse per comm-port word; `cpN_data[31:0]`.
//! - `dmaN` (N = 0..5): channel active ([`DmaState`]); `dmaN_word`: pulse per word moved.
//!
//! Scope `board`: `dm_sample`, `dm_lost` pulses, `dsplink` (1 + wait cycles per access),
//! `lia_in`, `lia_out` pulses and `lia_data[31:0]`.
//!
//! Time never goes backwards in the file: an event stamped earlier than one already
//! written is drawn at the current time and counted in [`VcdSink::clamped`].
//! Memory is fixed (one small table of signals).

use crate::event::*;
use crate::tracer::{Sink, Sticky};
use std::io::{self, BufWriter, Write};

const NONE: u64 = u64::MAX;

struct Sig {
    name: String,
    scope: u8,
    width: u8,
    id: [u8; 4],
    id_len: u8,
    value: u64,
    fall_at: u64,
}

// Signal indices.
const PIN0: usize = 0; // 5 pins
const ISR: usize = 5;
const ISR_VEC: usize = 6;
const STRB0: usize = 7; // 4 wires, then 4 addresses
const STRB_ADDR0: usize = 11;
const CP0: usize = 15; // per port: in, out, data
const DMA0: usize = 33; // per channel: active, word
const DM_SAMPLE: usize = 45;
const DM_LOST: usize = 46;
const DSPLINK: usize = 47;
const LIA_IN: usize = 48;
const LIA_OUT: usize = 49;
const LIA_DATA: usize = 50;
const NSIG: usize = 51;

/// Streaming VCD writer. See the module docs.
pub struct VcdSink<W: Write> {
    w: BufWriter<W>,
    err: Sticky,
    sigs: Vec<Sig>,
    cycle_ns: u64,
    header: bool,
    /// Current time (ns) and whether `#cur` has been written.
    cur: u64,
    cur_written: bool,
    next_fall: u64,
    isr_stack: [u8; 16],
    isr_depth: usize,
    clamped: u64,
    finished: bool,
}

impl<W: Write> VcdSink<W> {
    pub fn new(w: W) -> Self {
        let mut sigs = Vec::with_capacity(NSIG);
        let mut add = |name: String, scope: u8, width: u8, init: u64| {
            let mut id = [0u8; 4];
            let mut n = sigs.len();
            let mut len = 0;
            loop {
                id[len] = b'!' + (n % 94) as u8;
                len += 1;
                n /= 94;
                if n == 0 {
                    break;
                }
            }
            sigs.push(Sig {
                name,
                scope,
                width,
                id,
                id_len: len as u8,
                value: init,
                fall_at: NONE,
            });
        };
        for p in Pin::ALL {
            add(p.name().into(), 0, 1, 1);
        }
        add("isr".into(), 0, 1, 0);
        add("isr_vector".into(), 0, 8, 0);
        for s in &Strobe::ALL[1..] {
            add(s.name().into(), 0, 1, 0);
        }
        for s in &Strobe::ALL[1..] {
            add(format!("{}_addr", s.name()), 0, 32, 0);
        }
        for p in 0..6 {
            add(format!("cp{p}_in"), 0, 1, 0);
            add(format!("cp{p}_out"), 0, 1, 0);
            add(format!("cp{p}_data"), 0, 32, 0);
        }
        for c in 0..6 {
            add(format!("dma{c}"), 0, 1, 0);
            add(format!("dma{c}_word"), 0, 1, 0);
        }
        add("dm_sample".into(), 1, 1, 0);
        add("dm_lost".into(), 1, 1, 0);
        add("dsplink".into(), 1, 1, 0);
        add("lia_in".into(), 1, 1, 0);
        add("lia_out".into(), 1, 1, 0);
        add("lia_data".into(), 1, 32, 0);
        debug_assert_eq!(sigs.len(), NSIG);
        VcdSink {
            w: BufWriter::with_capacity(64 * 1024, w),
            err: Sticky::default(),
            sigs,
            cycle_ns: 40,
            header: false,
            cur: 0,
            cur_written: false,
            next_fall: NONE,
            isr_stack: [0; 16],
            isr_depth: 0,
            clamped: 0,
            finished: false,
        }
    }

    /// Nanoseconds per cycle (default 40; 1 = time axis in cycles).
    pub fn with_cycle_ns(mut self, ns: u64) -> Self {
        self.cycle_ns = ns.max(1);
        self
    }

    /// Events drawn later than their stamp because time had already moved past it.
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// The signal names in declaration order (`scope.name`), for tests and tools.
    pub fn signal_names(&self) -> Vec<String> {
        self.sigs
            .iter()
            .map(|s| format!("{}.{}", if s.scope == 0 { "c40" } else { "board" }, s.name))
            .collect()
    }

    fn write_header(&mut self) -> io::Result<()> {
        let w = &mut self.w;
        writeln!(
            w,
            "$version c40emu c40-traces {} $end",
            env!("CARGO_PKG_VERSION")
        )?;
        if self.cycle_ns == 1 {
            writeln!(w, "$comment time unit = 1 H1 cycle (written as 1 ns) $end")?;
        } else {
            writeln!(w, "$comment 1 H1 cycle = {} ns $end", self.cycle_ns)?;
        }
        writeln!(w, "$timescale 1ns $end")?;
        for scope in 0..2u8 {
            writeln!(
                w,
                "$scope module {} $end",
                if scope == 0 { "c40" } else { "board" }
            )?;
            for s in self.sigs.iter().filter(|s| s.scope == scope) {
                let kind = if s.width == 1 { "wire" } else { "reg" };
                w.write_all(format!("$var {kind} {} ", s.width).as_bytes())?;
                w.write_all(&s.id[..s.id_len as usize])?;
                if s.width == 1 {
                    writeln!(w, " {} $end", s.name)?;
                } else {
                    writeln!(w, " {} [{}:0] $end", s.name, s.width - 1)?;
                }
            }
            writeln!(w, "$upscope $end")?;
        }
        writeln!(w, "$enddefinitions $end")?;
        writeln!(w, "#0")?;
        writeln!(w, "$dumpvars")?;
        for i in 0..self.sigs.len() {
            Self::write_value(w, &self.sigs[i])?;
        }
        writeln!(w, "$end")?;
        self.cur = 0;
        self.cur_written = true;
        Ok(())
    }

    fn write_value(w: &mut BufWriter<W>, s: &Sig) -> io::Result<()> {
        if s.width == 1 {
            w.write_all(if s.value != 0 { b"1" } else { b"0" })?;
        } else {
            let mut buf = [0u8; 66];
            buf[0] = b'b';
            let mut n = 1;
            let bits = 64 - s.value.leading_zeros() as usize;
            if bits == 0 {
                buf[1] = b'0';
                n = 2;
            } else {
                for b in (0..bits).rev() {
                    buf[n] = b'0' + ((s.value >> b) & 1) as u8;
                    n += 1;
                }
            }
            buf[n] = b' ';
            n += 1;
            w.write_all(&buf[..n])?;
        }
        w.write_all(&s.id[..s.id_len as usize])?;
        w.write_all(b"\n")
    }

    /// Move the current time to `t` (ns), writing `#t` lazily.
    fn set_time(&mut self, t: u64) {
        if t != self.cur {
            self.cur = t;
            self.cur_written = false;
        }
    }

    fn change(&mut self, i: usize, v: u64) -> io::Result<()> {
        if self.sigs[i].value == v {
            return Ok(());
        }
        self.sigs[i].value = v;
        if !self.cur_written {
            writeln!(self.w, "#{}", self.cur)?;
            self.cur_written = true;
        }
        Self::write_value(&mut self.w, &self.sigs[i])
    }

    /// Emit every pending pulse end at or before `upto`, in time order.
    fn flush_falls(&mut self, upto: u64) -> io::Result<()> {
        while self.next_fall <= upto {
            let ft = self.next_fall;
            self.set_time(ft);
            let mut next = NONE;
            for i in 0..self.sigs.len() {
                let f = self.sigs[i].fall_at;
                if f == ft {
                    self.sigs[i].fall_at = NONE;
                    self.change(i, 0)?;
                } else if f < next {
                    next = f;
                }
            }
            self.next_fall = next;
        }
        Ok(())
    }

    fn pulse(&mut self, i: usize, cycles: u64) -> io::Result<()> {
        let end = self.cur + cycles.max(1) * self.cycle_ns;
        let s = &mut self.sigs[i];
        if s.value != 0 && s.fall_at != NONE {
            s.fall_at = s.fall_at.max(end);
        } else {
            s.fall_at = end;
            self.change(i, 1)?;
        }
        self.next_fall = self.next_fall.min(end);
        Ok(())
    }

    fn apply(&mut self, e: &Event) -> io::Result<()> {
        if !self.header {
            self.header = true;
            self.write_header()?;
        }
        let mut t = e.cycle().saturating_mul(self.cycle_ns);
        if t < self.cur {
            self.clamped += 1;
            t = self.cur;
        }
        self.flush_falls(t)?;
        self.set_time(t);
        match *e {
            Event::Instr(_) | Event::IrqLatched(_) | Event::Marker(_) => {}
            Event::Pin(p) => self.change(PIN0 + p.pin.index(), p.high as u64)?,
            Event::IrqTaken(it) => {
                if self.isr_depth < self.isr_stack.len() {
                    self.isr_stack[self.isr_depth] = it.vector;
                }
                self.isr_depth += 1;
                self.change(ISR, 1)?;
                self.change(ISR_VEC, it.vector as u64)?;
            }
            Event::Reti(_) => {
                self.isr_depth = self.isr_depth.saturating_sub(1);
                if self.isr_depth == 0 {
                    self.change(ISR, 0)?;
                    self.change(ISR_VEC, 0)?;
                } else if self.isr_depth <= self.isr_stack.len() {
                    let v = self.isr_stack[self.isr_depth - 1];
                    self.change(ISR_VEC, v as u64)?;
                }
            }
            Event::Bus(b) => {
                if b.strobe != Strobe::Internal {
                    let k = b.strobe as usize - 1;
                    self.change(STRB_ADDR0 + k, b.addr as u64)?;
                    self.pulse(STRB0 + k, 1 + b.wait as u64)?;
                }
            }
            Event::Comm(c) if c.port < 6 => {
                let base = CP0 + 3 * c.port as usize;
                self.change(base + 2, c.value as u64)?;
                self.pulse(base + if c.dir == Dir::Read { 0 } else { 1 }, 1)?;
            }
            Event::Comm(_) => {}
            Event::DmaState(d) if d.channel < 6 => {
                self.change(DMA0 + 2 * d.channel as usize, d.active as u64)?
            }
            Event::DmaWord(d) if d.channel < 6 => {
                self.pulse(DMA0 + 2 * d.channel as usize + 1, 1)?
            }
            Event::DmaState(_) | Event::DmaWord(_) => {}
            Event::Dsplink(d) => self.pulse(DSPLINK, 1 + d.wait as u64)?,
            Event::DmSample(_) => self.pulse(DM_SAMPLE, 1)?,
            Event::DmLost(_) => self.pulse(DM_LOST, 1)?,
            Event::Lia(l) => {
                self.change(LIA_DATA, l.value as u64)?;
                self.pulse(if l.dir == Dir::Read { LIA_IN } else { LIA_OUT }, 1)?;
            }
        }
        Ok(())
    }
}

impl<W: Write> Sink for VcdSink<W> {
    fn event(&mut self, e: &Event) {
        if self.err.ok() && !self.finished {
            let r = self.apply(e);
            self.err.keep(r);
        }
    }

    fn finish(&mut self) -> io::Result<()> {
        if !self.finished && self.err.ok() {
            self.finished = true;
            let r = (|| {
                if !self.header {
                    self.header = true;
                    self.write_header()?;
                }
                self.flush_falls(NONE - 1)?;
                // A closing stamp so the last values have a visible extent.
                let end = self.cur + self.cycle_ns;
                writeln!(self.w, "#{end}")?;
                self.w.flush()
            })();
            self.err.keep(r);
        }
        self.err.take()
    }
}
