//! Bounded memory: ten million events through a `Tracer` fanning out to every sink (text
//! with a disassembler, JSON Lines, VCD, Perfetto), the budget collector and the ISR
//! counter. A counting global allocator shows that after a short warm-up the sinks
//! allocate nothing per event and the live heap does not grow.
//!
//! A test binary of its own (not a module of `tests/traces/`): the `#[global_allocator]`
//! below replaces the allocator of the whole process, and its live-heap and allocation
//! counters are process-wide statics, so it must not share a binary with other tests.

use c40_traces::budget::{isr_cycles_from_instructions, IsrCounter};
use c40_traces::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::io;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::Relaxed};

struct Counting;

static ALLOCS: AtomicU64 = AtomicU64::new(0);
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
/// Count only on the test's thread (the harness allocates on its own threads).
static ARMED: AtomicBool = AtomicBool::new(false);

thread_local! {
    static MINE: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn counting() -> bool {
    ARMED.load(Relaxed) && MINE.with(|m| m.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Relaxed);
            let now = LIVE.fetch_add(l.size(), Relaxed) + l.size();
            PEAK.fetch_max(now, Relaxed);
        }
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        if counting() {
            LIVE.fetch_sub(l.size(), Relaxed);
        }
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        if counting() {
            ALLOCS.fetch_add(1, Relaxed);
            if new >= l.size() {
                let now = LIVE.fetch_add(new - l.size(), Relaxed) + new - l.size();
                PEAK.fetch_max(now, Relaxed);
            } else {
                LIVE.fetch_sub(l.size() - new, Relaxed);
            }
        }
        System.realloc(p, l, new)
    }
}

#[global_allocator]
static A: Counting = Counting;

/// The `i`-th event of an endless synthetic run: a main loop, and every 6250 cycles an
/// interrupt whose ISR runs 2000–2100 cycles of 1-cycle instructions with bus accesses,
/// then a DMA word to comm port 1 and the LIA.
struct Gen {
    cycle: u64,
    i: u64,
    phase: u32,
    isr_left: u32,
    n_isr: u64,
    entry: bool,
}

impl Gen {
    fn next(&mut self) -> Event {
        self.i += 1;
        let c = self.cycle;
        let period_pos = c % 6250;
        if self.isr_left == 0 && period_pos < 2 && self.phase == 0 {
            self.phase = 1;
            return Event::Pin(PinChange {
                cycle: c,
                pin: Pin::Iiof1,
                high: false,
            });
        }
        match self.phase {
            1 => {
                self.phase = 2;
                self.isr_left = 2000 + (self.n_isr % 101) as u32;
                self.n_isr += 1;
                self.entry = true;
                Event::IrqTaken(IrqTaken {
                    cycle: c,
                    vector: 4,
                    asserted: c,
                    return_pc: 0x41,
                    isr_pc: 0x100,
                })
            }
            2 if self.isr_left > 1 => {
                self.isr_left -= 1;
                self.cycle += 1;
                if self.isr_left.is_multiple_of(7) {
                    self.cycle -= 1;
                    self.phase = 3;
                }
                let pc = if std::mem::take(&mut self.entry) {
                    0x100
                } else {
                    0x101 + self.isr_left % 0x80
                };
                Event::Instr(Instr {
                    cycle: c,
                    pc,
                    word: 0x0800_0000 | self.isr_left,
                    cycles: 1,
                    regs: RegWrites::EMPTY.with(0, c).with(9, self.i),
                    ..Default::default()
                })
            }
            3 => {
                self.phase = 2;
                self.cycle += 1;
                Event::Bus(BusAccess {
                    cycle: c,
                    addr: 0xB000_0300,
                    value: self.i as u32,
                    dir: Dir::Read,
                    strobe: Strobe::Strb0,
                    by: Initiator::Cpu,
                    wait: 0,
                })
            }
            2 => {
                // RETIU, then RETI
                self.isr_left = 0;
                self.phase = 4;
                self.cycle += 1;
                Event::Instr(Instr {
                    cycle: c,
                    pc: 0x1FF,
                    word: 0x7800_0000,
                    cycles: 1,
                    ..Default::default()
                })
            }
            4 => {
                self.phase = 5;
                Event::Reti(Reti {
                    cycle: c,
                    pc: 0x1FF,
                    return_pc: 0x41,
                })
            }
            5 => {
                self.phase = 6;
                Event::Pin(PinChange {
                    cycle: c,
                    pin: Pin::Iiof1,
                    high: true,
                })
            }
            6 => {
                self.phase = 7;
                Event::DmaWord(DmaWord {
                    cycle: c,
                    channel: 0,
                    src: 0x300800,
                    dst: 0x100052,
                    value: self.i as u32,
                })
            }
            7 => {
                self.phase = 8;
                Event::Comm(CommWord {
                    cycle: c,
                    port: 1,
                    dir: Dir::Write,
                    value: self.i as u32,
                })
            }
            8 => {
                self.phase = 0;
                Event::Lia(LiaWord {
                    cycle: c,
                    dir: Dir::Write,
                    value: self.i as u32,
                })
            }
            _ => {
                self.cycle += 1;
                Event::Instr(Instr {
                    cycle: c,
                    pc: 0x40 + (c % 3) as u32,
                    word: 0x0870_002F,
                    cycles: 1,
                    ..Default::default()
                })
            }
        }
    }
}

fn disasm(word: u32, pc: u32, out: &mut String) {
    use std::fmt::Write;
    let _ = write!(out, "LDI {:#x},R{}", word & 0xFFFF, pc & 7);
}

#[test]
fn ten_million_events_bounded() {
    const N: u64 = 10_000_000;
    // Long enough for the budget to have seen every distinct service time (2000..=2100):
    // its exact distributions grow with distinct values, not with invocations.
    const WARMUP: u64 = 1_000_000;
    MINE.with(|m| m.set(true));

    let mut budget = BudgetCollector::new(
        BudgetConfig {
            functions: vec![
                ("c_int04".into(), 0x100, 0x200),
                ("_main".into(), 0x40, 0x80),
            ],
            lines: vec![
                (0x100, "C40SDOF.C".into(), 10),
                (0x140, "C40SDOF.C".into(), 11),
            ],
            ..Default::default()
        },
        PathRule::executed_in(0x150..0x160),
    );
    let mut counter = IsrCounter::new(&[0x100]);
    let mut text = CountingWriter::default();
    let mut jsonl = CountingWriter::default();
    let mut vcd = CountingWriter::default();
    let mut perf = CountingWriter::default();
    let mut gen = Gen {
        cycle: 0,
        i: 0,
        phase: 0,
        isr_left: 0,
        n_isr: 0,
        entry: false,
    };
    let (allocs_after_warmup, live_after_warmup, invocations);
    {
        let mut t = Tracer::new()
            .with(TextSink::new(&mut text).with_disasm(disasm))
            .with(JsonlSink::new(&mut jsonl))
            .with(VcdSink::new(&mut vcd))
            .with(PerfettoSink::new(&mut perf).with_vector_name(4, "c_int04"))
            .with(&mut budget)
            .with_filtered(&mut counter, Filter::all().only(&[Kind::Instr]));
        ARMED.store(true, Relaxed);
        for _ in 0..WARMUP {
            let e = gen.next();
            t.emit(&e);
        }
        allocs_after_warmup = ALLOCS.load(Relaxed);
        live_after_warmup = LIVE.load(Relaxed);
        PEAK.store(live_after_warmup, Relaxed);
        for _ in WARMUP..N {
            let e = gen.next();
            t.emit(&e);
        }
        ARMED.store(false, Relaxed);
        t.finish().unwrap();
        invocations = gen.n_isr;
    }
    let allocs = ALLOCS.load(Relaxed) - allocs_after_warmup;
    let growth = PEAK.load(Relaxed).saturating_sub(live_after_warmup);
    eprintln!(
        "{N} events, {invocations} ISR invocations; after warm-up: {allocs} allocations, peak live-heap growth {growth} bytes; \
         output bytes: text {}, jsonl {}, vcd {}, perfetto {}",
        text.0, jsonl.0, vcd.0, perf.0
    );
    assert!(invocations > 1000, "the stream has ISRs ({invocations})");
    // The ISR counter keeps one small record per invocation (it is a test helper); allow
    // its vector doubling, nothing else.
    assert!(allocs <= 8, "{allocs} allocations after warm-up");
    assert!(growth <= 256 * 1024, "live heap grew by {growth} bytes");
    assert!(
        text.0 > 100_000_000 && jsonl.0 > 100_000_000,
        "sinks wrote their output"
    );

    // The budget saw every invocation, and agrees with the instruction count.
    let r = budget.report(None);
    assert_eq!(r.invocations, invocations);
    assert_eq!(r.service.min, 2000);
    assert_eq!(r.service.max, 2100);
    let counts = counter.counts();
    assert_eq!(counts.len() as u64, invocations);
    assert!(counts
        .iter()
        .all(|c| c.sum == c.span() && (2000..=2100).contains(&c.sum)));
    assert!(isr_cycles_from_instructions([].iter(), &[0x100]).is_empty());
}

/// A writer that counts bytes and keeps none.
#[derive(Default)]
struct CountingWriter(u64);

impl io::Write for CountingWriter {
    fn write(&mut self, b: &[u8]) -> io::Result<usize> {
        self.0 += b.len() as u64;
        Ok(b.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}
