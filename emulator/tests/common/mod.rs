//! Shared helpers for the CPU tests: build pre-decoded instructions directly (no decoder
//! needed) and run small programs held as address → instruction maps.
#![allow(dead_code)]

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StepOutcome};
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src, Target};
use std::collections::HashMap;

pub const C: u32 = 0x01;
pub const V: u32 = 0x02;
pub const Z: u32 = 0x04;
pub const N: u32 = 0x08;
pub const UF: u32 = 0x10;
pub const LV: u32 = 0x20;
pub const LUF: u32 = 0x40;
pub const OVM: u32 = 0x80;
pub const RM: u32 = 0x100;
pub const PCF: u32 = 0x200;
pub const CF: u32 = 0x400;
pub const GIE: u32 = 0x2000;
pub const PGIE: u32 = 0x4000;
pub const SET_COND: u32 = 0x8000;

// register numbers
pub const R0: u8 = 0;
pub const R1: u8 = 1;
pub const R2: u8 = 2;
pub const R3: u8 = 3;
pub const R4: u8 = 4;
pub const R5: u8 = 5;
pub const R6: u8 = 6;
pub const R7: u8 = 7;
pub const AR0: u8 = 8;
pub const AR1: u8 = 9;
pub const AR2: u8 = 10;
pub const AR3: u8 = 11;
pub const AR7: u8 = 15;
pub const DP: u8 = 0x10;
pub const IR0: u8 = 0x11;
pub const IR1: u8 = 0x12;
pub const BK: u8 = 0x13;
pub const SP: u8 = 0x14;
pub const ST: u8 = 0x15;
pub const IIE: u8 = 0x17;
pub const IIF: u8 = 0x18;
pub const RS: u8 = 0x19;
pub const RE: u8 = 0x1A;
pub const RC: u8 = 0x1B;
pub const R8: u8 = 0x1C;
pub const R11: u8 = 0x1F;

pub fn reg(n: u8) -> Src {
    Src::Reg(n)
}
pub fn imm(v: u32) -> Src {
    Src::Imm(v)
}
pub fn ind(mode: u8, ar: u8, disp: u8) -> Ind {
    Ind { mode, ar, disp }
}
pub fn sind(mode: u8, ar: u8, disp: u8) -> Src {
    Src::Ind(ind(mode, ar, disp))
}
/// `*ARn` (mod 0x18)
pub fn at(ar: u8) -> Ind {
    ind(0x18, ar, 0)
}
/// `*ARn++(1)` (mod 4, disp 1)
pub fn postinc(ar: u8) -> Ind {
    ind(4, ar, 1)
}
pub fn gen(op: Op, src: Src, dst: u8) -> Instr {
    Instr::Gen { op, src, dst }
}
pub fn tri(op: Op, src1: Src, src2: Src, dst: u8) -> Instr {
    Instr::tri(op, src1, src2, dst)
}
pub fn br(op: Op, cond: u8, target: u32) -> Instr {
    Instr::Branch { op, cond: Cond(cond), target: Target::Abs(target) }
}
pub fn preg(n: u8) -> PSrc {
    PSrc::Reg(n)
}
pub fn pind(i: Ind) -> PSrc {
    PSrc::Ind(i)
}
pub const NOP: Instr = Instr::Gen { op: Op::NOP, src: Src::Reg(0), dst: 0 };

/// A CPU with data RAM everywhere (auto-mapping FlatBus), PC = 0.
pub fn machine() -> (Cpu, FlatBus) {
    (Cpu::new(), FlatBus::new())
}

/// Execute one instruction at the current PC.
pub fn exec1(cpu: &mut Cpu, bus: &mut FlatBus, i: Instr) -> StepOutcome {
    let out = cpu.step_instr(bus, 0, i);
    assert_eq!(out.fault(), None, "unexpected fault executing {i:?}");
    out
}

/// A program: instructions by address (unlisted addresses hold NOP).
#[derive(Default)]
pub struct Prog {
    pub at: HashMap<u32, Instr>,
}

impl Prog {
    pub fn new(base: u32, instrs: &[Instr]) -> Self {
        let mut p = Prog::default();
        for (k, i) in instrs.iter().enumerate() {
            p.at.insert(base + k as u32, *i);
        }
        p
    }
    pub fn set(&mut self, addr: u32, i: Instr) -> &mut Self {
        self.at.insert(addr, i);
        self
    }
    pub fn step(&self, cpu: &mut Cpu, bus: &mut FlatBus) -> StepOutcome {
        let i = self.at.get(&cpu.pc).copied().unwrap_or(NOP);
        cpu.step_instr(bus, 0, i)
    }
    /// Step `n` times, panicking on a fault; returns the outcomes' PCs (the trace).
    pub fn run(&self, cpu: &mut Cpu, bus: &mut FlatBus, n: usize) -> Vec<u32> {
        let mut trace = Vec::new();
        for _ in 0..n {
            let o = self.step(cpu, bus);
            assert_eq!(o.fault(), None, "fault at {:08x}", o.pc);
            trace.push(o.pc);
        }
        trace
    }
}

/// Encode `instrs` with the ISA encoder and store them at `base` (for tests that run
/// real instruction words through fetch, decode and the decode cache).
pub fn load_words(bus: &mut FlatBus, base: u32, instrs: &[Instr]) {
    for (k, i) in instrs.iter().enumerate() {
        let a = base + k as u32;
        let w = c40_emulator::encode::encode(i, a).unwrap_or_else(|e| panic!("encode {i:?}: {e}"));
        bus.load(a, &[w]);
    }
}

/// ST's flag byte (bits 6-0) — what conditions test.
pub fn flags(cpu: &Cpu) -> u32 {
    cpu.reg(ST) & 0x7F
}

/// xorshift64: the random-program tests' deterministic stream (seed = the state).
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}
