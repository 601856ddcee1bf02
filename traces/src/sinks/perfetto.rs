//! Chrome trace-event JSON (opens in Perfetto's UI and `chrome://tracing`):
//! `{"displayTimeUnit":"ns","traceEvents":[...]}`.
//!
//! Timestamps (`ts`, `dur`) are microseconds as the format requires: cycle × `cycle_ns`
//! / 1000, written with three decimals (exact for an integer `cycle_ns`; default 40 ns).
//! Every event also carries its cycle stamps in `args` so nothing depends on the clock.
//!
//! What is written (process 1 "c40emu"):
//! - thread 1 "ISR": one complete (`"ph":"X"`) event per ISR invocation, from its first
//!   instruction to RETI, named after the vector (`with_vector_name`, default
//!   "vector 0x04"); args: `n` (invocation index), `vector`, `asserted`, `first`, `reti`
//!   (cycles), `latency`, `cycles`.
//! - thread 2 "interrupt latency": an X event from assertion to the ISR's first instruction.
//! - threads 10+N "DMA N": an X event per transfer ([`DmaState`] start..stop), args `words`.
//! - thread 20 "samples": an instant (`"ph":"i"`) event per lost sample.
//! - counters (`"ph":"C"`): "isr cycles" (value at each RETI), "latency cycles",
//!   "lost samples" (running total), "dma N words" (running total, at each transfer end).
//!
//! Instructions, bus accesses and other per-word events are not written (use the VCD or
//! JSONL sinks); memory is fixed (a small stack of open ISRs, six DMA channel states).

use crate::event::*;
use crate::tracer::{Sink, Sticky};
use std::io::{self, BufWriter, Write};

#[derive(Clone, Copy, Default)]
struct Open {
    n: u64,
    vector: u8,
    asserted: Cycle,
    taken: Cycle,
    first: Option<Cycle>,
}

const MAX_NEST: usize = 16;

/// Streaming Chrome/Perfetto trace-event writer.
pub struct PerfettoSink<W: Write> {
    w: BufWriter<W>,
    err: Sticky,
    cycle_ns: u64,
    names: Vec<(u8, String)>,
    started: bool,
    finished: bool,
    open: [Open; MAX_NEST],
    depth: usize,
    invocations: u64,
    dma_start: [Option<(Cycle, u64)>; 6],
    dma_total: [u64; 6],
    lost: u64,
    last: Cycle,
}

impl<W: Write> PerfettoSink<W> {
    pub fn new(w: W) -> Self {
        PerfettoSink {
            w: BufWriter::with_capacity(64 * 1024, w),
            err: Sticky::default(),
            cycle_ns: 40,
            names: Vec::new(),
            started: false,
            finished: false,
            open: [Open::default(); MAX_NEST],
            depth: 0,
            invocations: 0,
            dma_start: [None; 6],
            dma_total: [0; 6],
            lost: 0,
            last: 0,
        }
    }

    /// Nanoseconds per cycle (default 40).
    pub fn with_cycle_ns(mut self, ns: u64) -> Self {
        self.cycle_ns = ns.max(1);
        self
    }

    /// Name ISR events of `vector` (e.g. `(4, "c_int04")`).
    pub fn with_vector_name(mut self, vector: u8, name: impl Into<String>) -> Self {
        self.names.push((vector, name.into()));
        self
    }

    fn ts(&mut self, c: Cycle) -> io::Result<()> {
        let ns = c.saturating_mul(self.cycle_ns);
        write!(self.w, "{}.{:03}", ns / 1000, ns % 1000)
    }

    /// Start an event object: `{"ph":..,"pid":1,"tid":..,"ts":..` (caller closes it).
    fn begin(&mut self, ph: &str, tid: u32, ts: Cycle) -> io::Result<()> {
        write!(
            self.w,
            ",\n{{\"ph\":\"{ph}\",\"pid\":1,\"tid\":{tid},\"ts\":"
        )?;
        self.ts(ts)
    }

    fn name(&mut self, name: &str) -> io::Result<()> {
        self.w.write_all(b",\"name\":")?;
        serde_json::to_writer(&mut self.w, name).map_err(io::Error::other)
    }

    fn start(&mut self) -> io::Result<()> {
        self.started = true;
        self.w
            .write_all(b"{\"displayTimeUnit\":\"ns\",\"traceEvents\":[\n")?;
        write!(
            self.w,
            "{{\"ph\":\"M\",\"pid\":1,\"tid\":0,\"name\":\"process_name\",\"args\":{{\"name\":\"c40emu\"}}}}"
        )?;
        let mut threads: Vec<(u32, String)> =
            vec![(1, "ISR".into()), (2, "interrupt latency".into())];
        threads.extend((0..6).map(|c| (10 + c, format!("DMA {c}"))));
        threads.push((20, "samples".into()));
        for (tid, n) in threads {
            write!(
                self.w,
                ",\n{{\"ph\":\"M\",\"pid\":1,\"tid\":{tid},\"name\":\"thread_name\",\"args\":{{\"name\":\"{n}\"}}}}"
            )?;
        }
        Ok(())
    }

    fn counter(&mut self, name: &str, ts: Cycle, key: &str, v: u64) -> io::Result<()> {
        self.begin("C", 0, ts)?;
        self.name(name)?;
        write!(self.w, ",\"args\":{{\"{key}\":{v}}}}}")
    }

    fn isr_end(&mut self, o: Open, end: Cycle, unfinished: bool) -> io::Result<()> {
        let first = o.first.unwrap_or(end);
        self.begin("X", 1, first)?;
        self.w.write_all(b",\"dur\":")?;
        self.ts(end - first.min(end))?;
        match self.names.iter().position(|(v, _)| *v == o.vector) {
            Some(i) => {
                let n = std::mem::take(&mut self.names[i].1);
                let r = self.name(&n);
                self.names[i].1 = n;
                r?;
            }
            None => write!(self.w, ",\"name\":\"vector 0x{:02x}\"", o.vector)?,
        }
        write!(
            self.w,
            ",\"cat\":\"isr\",\"args\":{{\"n\":{},\"vector\":{},\"asserted\":{},\"taken\":{},\"first\":{},\"reti\":{},\"latency\":{},\"cycles\":{}{}}}}}",
            o.n,
            o.vector,
            o.asserted,
            o.taken,
            first,
            end,
            first.saturating_sub(o.asserted),
            end.saturating_sub(first),
            if unfinished { ",\"unfinished\":true" } else { "" }
        )?;
        self.counter("isr cycles", end, "cycles", end.saturating_sub(first))
    }

    fn apply(&mut self, e: &Event) -> io::Result<()> {
        if !self.started {
            self.start()?;
        }
        self.last = self.last.max(e.cycle());
        match *e {
            Event::IrqTaken(t) => {
                let o = Open {
                    n: self.invocations,
                    vector: t.vector,
                    asserted: t.asserted,
                    taken: t.cycle,
                    first: None,
                };
                self.invocations += 1;
                if self.depth < MAX_NEST {
                    self.open[self.depth] = o;
                }
                self.depth += 1;
            }
            Event::Instr(i) if self.depth > 0 && self.depth <= MAX_NEST => {
                let top = &mut self.open[self.depth - 1];
                if top.first.is_none() {
                    top.first = Some(i.cycle);
                    let o = *top;
                    let lat = i.cycle.saturating_sub(o.asserted);
                    self.begin("X", 2, o.asserted)?;
                    self.w.write_all(b",\"dur\":")?;
                    self.ts(lat)?;
                    write!(
                        self.w,
                        ",\"name\":\"latency\",\"cat\":\"irq\",\"args\":{{\"n\":{},\"vector\":{},\"cycles\":{lat}}}}}",
                        o.n, o.vector
                    )?;
                    self.counter("latency cycles", i.cycle, "cycles", lat)?;
                }
            }
            Event::Reti(r) if self.depth > 0 => {
                self.depth -= 1;
                if self.depth < MAX_NEST {
                    let o = self.open[self.depth];
                    self.isr_end(o, r.cycle, false)?;
                }
            }
            Event::DmaState(d) if d.channel < 6 => {
                let ch = d.channel as usize;
                if d.active {
                    if self.dma_start[ch].is_none() {
                        self.dma_start[ch] = Some((d.cycle, 0));
                    }
                } else if let Some((s, words)) = self.dma_start[ch].take() {
                    self.dma_end(ch, s, d.cycle, words)?;
                }
            }
            Event::DmaWord(d) if d.channel < 6 => {
                let ch = d.channel as usize;
                self.dma_total[ch] += 1;
                if let Some((_, w)) = &mut self.dma_start[ch] {
                    *w += 1;
                }
            }
            Event::DmLost(l) => {
                self.lost += 1;
                self.begin("i", 20, l.cycle)?;
                write!(
                    self.w,
                    ",\"s\":\"g\",\"name\":\"lost sample\",\"cat\":\"samples\",\"args\":{{\"k\":{}}}}}",
                    l.k
                )?;
                let n = self.lost;
                self.counter("lost samples", l.cycle, "lost", n)?;
            }
            _ => {}
        }
        Ok(())
    }

    fn dma_end(&mut self, ch: usize, s: Cycle, end: Cycle, words: u64) -> io::Result<()> {
        self.begin("X", 10 + ch as u32, s)?;
        self.w.write_all(b",\"dur\":")?;
        self.ts(end.saturating_sub(s))?;
        write!(
            self.w,
            ",\"name\":\"DMA {ch} transfer\",\"cat\":\"dma\",\"args\":{{\"channel\":{ch},\"start\":{s},\"end\":{end},\"words\":{words}}}}}"
        )?;
        let total = self.dma_total[ch];
        let name = [
            "dma 0 words",
            "dma 1 words",
            "dma 2 words",
            "dma 3 words",
            "dma 4 words",
            "dma 5 words",
        ][ch];
        self.counter(name, end, "words", total)
    }
}

impl<W: Write> Sink for PerfettoSink<W> {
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
                if !self.started {
                    self.start()?;
                }
                // Close what is still open at the last cycle seen.
                let end = self.last;
                while self.depth > 0 {
                    self.depth -= 1;
                    if self.depth < MAX_NEST {
                        let o = self.open[self.depth];
                        self.isr_end(o, end, true)?;
                    }
                }
                for ch in 0..6 {
                    if let Some((s, words)) = self.dma_start[ch].take() {
                        self.dma_end(ch, s, end, words)?;
                    }
                }
                self.w.write_all(b"\n]}\n")?;
                self.w.flush()
            })();
            self.err.keep(r);
        }
        self.err.take()
    }
}
