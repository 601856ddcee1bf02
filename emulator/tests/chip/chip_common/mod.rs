//! Shared helpers for the chip tests: a board of plain RAM with scripted IIOF pins and an
//! optional periodic interrupt source, and small program builders.
#![allow(dead_code)]

use c40_emulator::bus::{Bus, BusError, FlatBus};
use c40_emulator::chip::sched::Rate;
use c40_emulator::chip::{Board, CommLink, ExtAccess, PlainBank, Reply, C40};
use c40_emulator::isa::{Cond, Instr, Op, Src, Target};
use std::collections::VecDeque;

pub const GIE: u32 = 0x2000;
pub const R0: u8 = 0;
pub const R1: u8 = 1;
pub const R5: u8 = 5;
pub const R6: u8 = 6;
pub const AR0: u8 = 8;
pub const DP: u8 = 0x10;
pub const SP: u8 = 0x14;
pub const ST: u8 = 0x15;
pub const DIE: u8 = 0x16;
pub const IIE: u8 = 0x17;
pub const IIF: u8 = 0x18;

/// Reading this address releases the periodic source's IIOF pin (like the DM's
/// INT_STATUS read); it is the board's one non-plain address.
pub const ACK_ADDR: u32 = 0xB000_0300;

/// Plain RAM everywhere (external), scripted pin changes, an optional periodic source that
/// pulls IIOF`pin` low at each tick until [`ACK_ADDR`] is read.
pub struct TestBoard {
    pub mem: FlatBus,
    pub script: VecDeque<(u64, u8)>,
    pub pins: u8,
    pub periodic: Option<(Rate, u64, u8)>,
    pub ticks: u64,
    pub acks: u64,
    pub log: Option<Vec<ExtAccess>>,
    pub waits: u64,
    /// `(base, words)`: hand this range to the chip as plain RAM
    /// ([`Board::take_plain_banks`]: zeroed, loaded through the chip), whose timing
    /// answers the chip keeps across runs.
    pub plain_bank: Option<(u32, u32)>,
}

impl TestBoard {
    pub fn new() -> Self {
        TestBoard {
            mem: FlatBus::new(),
            script: VecDeque::new(),
            pins: 0xF,
            periodic: None,
            ticks: 0,
            acks: 0,
            log: None,
            waits: 0,
            plain_bank: None,
        }
    }
    /// Pins become `pins` (bit n = IIOFn high) at `cycle`.
    pub fn at(mut self, cycle: u64, pins: u8) -> Self {
        self.script.push_back((cycle, pins));
        self
    }
    fn next_tick(&self) -> Option<u64> {
        self.periodic.map(|(r, k, _)| r.cycle_of(k))
    }
}

impl Board for TestBoard {
    fn read(&mut self, a: &ExtAccess) -> Result<Reply, BusError> {
        if let Some(l) = &mut self.log {
            l.push(*a);
        }
        if a.addr == ACK_ADDR {
            if let Some((_, _, pin)) = self.periodic {
                self.pins |= 1 << pin;
            }
            self.acks += 1;
            return Ok(Reply { value: self.acks as u32, waits: self.waits });
        }
        Ok(Reply { value: self.mem.read(a.addr)?, waits: self.waits })
    }
    fn write(&mut self, a: &ExtAccess, value: u32) -> Result<u64, BusError> {
        if let Some(l) = &mut self.log {
            l.push(*a);
        }
        self.mem.write(a.addr, value)?;
        Ok(self.waits)
    }
    fn wait_states(&self, _addr: u32, _kind: c40_emulator::chip::AccessKind) -> u32 {
        self.waits as u32
    }
    fn iiof(&self) -> u8 {
        self.pins
    }
    fn next_event(&self) -> Option<u64> {
        let s = self.script.front().map(|&(t, _)| t);
        match (s, self.next_tick()) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }
    fn advance(&mut self, cycle: u64) {
        while let Some(&(t, p)) = self.script.front() {
            if t > cycle {
                break;
            }
            self.pins = p;
            self.script.pop_front();
        }
        if let Some((r, k, pin)) = &mut self.periodic {
            while r.cycle_of(*k) <= cycle {
                *k += 1;
                self.ticks += 1;
                self.pins &= !(1 << *pin);
            }
        }
    }
    fn is_plain(&self, addr: u32) -> bool {
        addr != ACK_ADDR
    }
    fn take_plain_banks(&mut self) -> Vec<PlainBank> {
        self.plain_bank.map(|(base, words)| PlainBank { base, words: vec![0; words as usize] }).into_iter().collect()
    }
    fn peek(&self, addr: u32) -> Option<u32> {
        Some(self.mem.peek(addr))
    }
    fn poke(&mut self, addr: u32, value: u32) -> bool {
        self.mem.load(addr, &[value]);
        true
    }
}

/// A comm-port far end that takes one word every `k` cycles (an 8-word input FIFO of its
/// own, drained at one word per `k` cycles).
pub struct SlowReader {
    pub k: u64,
    pub fifo: VecDeque<u32>,
    pub got: Vec<(u64, u32)>,
    pub next_read: Option<u64>,
    pub stalls: u64,
}

impl SlowReader {
    pub fn new(k: u64) -> Self {
        SlowReader { k, fifo: VecDeque::new(), got: Vec::new(), next_read: None, stalls: 0 }
    }
}

impl CommLink for SlowReader {
    fn can_accept(&mut self, _now: u64) -> bool {
        let ok = self.fifo.len() < 8;
        if !ok {
            self.stalls += 1;
        }
        ok
    }
    fn deliver(&mut self, now: u64, word: u32) {
        self.fifo.push_back(word);
        if self.next_read.is_none() {
            self.next_read = Some(now + self.k);
        }
    }
    fn next_event(&self) -> Option<u64> {
        self.next_read
    }
    fn advance(&mut self, cycle: u64) {
        if let Some(w) = self.fifo.pop_front() {
            self.got.push((cycle, w));
        }
        self.next_read = if self.fifo.is_empty() { None } else { Some(cycle + self.k) };
    }
}

// ---------------------------------------------------------------------- programs

pub fn gen(op: Op, src: Src, dst: u8) -> Instr {
    Instr::Gen { op, src, dst }
}
pub fn ldi(v: u32, dst: u8) -> Instr {
    gen(Op::LDI, Src::Imm(v), dst)
}
pub fn addi(v: u32, dst: u8) -> Instr {
    gen(Op::ADDI, Src::Imm(v), dst)
}
pub fn or(v: u32, dst: u8) -> Instr {
    gen(Op::OR, Src::Imm(v), dst)
}
/// `LDI @off,dst` (DP-relative).
pub fn ldi_dir(off: u16, dst: u8) -> Instr {
    gen(Op::LDI, Src::Direct(off), dst)
}
pub fn sti_dir(src: u8, off: u16) -> Instr {
    Instr::Store { op: Op::STI, src, dst: Src::Direct(off) }
}
pub fn cmpi(v: u32, r: u8) -> Instr {
    gen(Op::CMPI, Src::Imm(v), r)
}
pub fn b(cond: u8, target: u32) -> Instr {
    Instr::Branch { op: Op::Bcond, cond: Cond(cond), target: Target::Abs(target) }
}
pub fn bd(cond: u8, target: u32) -> Instr {
    Instr::Branch { op: Op::BcondD, cond: Cond(cond), target: Target::Abs(target) }
}
pub fn br(target: u32) -> Instr {
    Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(target) }
}
pub fn reti() -> Instr {
    Instr::Return { op: Op::RETIcond, cond: Cond::U }
}
pub const NOP: Instr = Instr::Gen { op: Op::NOP, src: Src::Reg(0), dst: 0 };
pub const IDLE: Instr = Instr::Plain { op: Op::IDLE };
pub const LE: u8 = 0x08;
pub const NE: u8 = 0x06;

/// Store encoded `instrs` at `base` through the chip's side-effect-free poke.
pub fn load<B: Board>(c: &mut C40<B>, base: u32, instrs: &[Instr]) {
    for (k, i) in instrs.iter().enumerate() {
        let a = base + k as u32;
        let w = c40_emulator::encode::encode(i, a).unwrap_or_else(|e| panic!("encode {i:?}: {e}"));
        assert!(c.poke(a, w));
    }
}

/// The ISR address of vector `v` in [`chip`]'s table (16 words each in RAM block 1).
pub const fn isr(v: u32) -> u32 {
    0x2FFC00 + 16 * v
}

/// A chip on a [`TestBoard`] with IVTP = 0x2FF800 (vector table in RAM block 0, vector v
/// pointing to [`isr`]`(v)`), SP = 0x2FFB00, PC = `pc`.
pub fn chip(board: TestBoard, pc: u32) -> C40<TestBoard> {
    let mut c = C40::new(board);
    c.cpu.ivtp = 0x2FF800;
    for v in 0..64 {
        c.poke(0x2FF800 + v, isr(v));
    }
    c.cpu.r[SP as usize] = 0x2FFB00;
    c.cpu.pc = pc;
    c
}
