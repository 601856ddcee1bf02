//! The execute-loop kernels shared by `benches/execute.rs` and `examples/exec_speed.rs`
//! (real instruction words on a [`FlatBus`], see `execute.rs` for what each measures).

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::Cpu;
use c40_emulator::encode::encode;
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src, Target};

pub const AR0: u8 = 8;
pub const AR1: u8 = 9;
pub const AR2: u8 = 10;
pub const RC: u8 = 0x1B;

pub fn ldi(v: u32, dst: u8) -> Instr {
    Instr::Gen { op: Op::LDI, src: Src::Imm(v), dst }
}

pub fn postinc(ar: u8) -> PSrc {
    PSrc::Ind(Ind { mode: 4, ar, disp: 1 })
}

pub fn mac() -> Instr {
    Instr::ParMpy {
        op: Op::MPYF3,
        add_op: Op::ADDF3,
        ma: postinc(0),
        mb: postinc(1),
        aa: PSrc::Reg(0),
        ab: PSrc::Reg(2),
        d1: 0,
        d2: 2,
    }
}

pub fn load(bus: &mut FlatBus, prog: &[Instr]) {
    for (a, i) in prog.iter().enumerate() {
        let w = encode(i, a as u32).unwrap_or_else(|e| panic!("encode {i:?}: {e}"));
        bus.load(a as u32, &[w]);
    }
}

/// Data: two 1000-element vectors of small floats at 0x1000 and 0x2000.
pub fn data(bus: &mut FlatBus) {
    let a: Vec<u32> = (0..1000).map(|k| F40 { exp: -1, man: (k as u32) << 12 }.to_single()).collect();
    let b: Vec<u32> = (0..1000).map(|k| F40 { exp: -2, man: (k as u32) << 14 }.to_single()).collect();
    bus.load(0x1000, &a);
    bus.load(0x2000, &b);
}

/// A dot product over [`data`]: AR0/AR1 at the vectors, R2 = 0, then `body` (at address 3),
/// loaded at 0 with the data.
fn dot(body: &[Instr]) -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    data(&mut bus);
    let mut prog = vec![ldi(0x1000, AR0), ldi(0x2000, AR1), Instr::Gen { op: Op::LDF, src: Src::FImm(F40::ZERO), dst: 2 }];
    prog.extend_from_slice(body);
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}

pub fn dot_rpts() -> (Cpu, FlatBus) {
    dot(&[
        Instr::Gen { op: Op::RPTS, src: Src::Imm(999), dst: RC },
        mac(),
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ])
}

pub fn dot_db() -> (Cpu, FlatBus) {
    dot(&[
        ldi(999, AR2),
        mac(), // 4
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 2, target: Target::Abs(4) },
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ])
}

pub fn int_loop() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let prog = [
        ldi(0, 0),
        ldi(1000, 1),
        Instr::Gen { op: Op::ADDI, src: Src::Imm(3), dst: 0 }, // 2
        Instr::Gen { op: Op::SUBI, src: Src::Imm(1), dst: 1 },
        Instr::Gen { op: Op::CMPI, src: Src::Imm(0), dst: 1 },
        Instr::Branch { op: Op::Bcond, cond: Cond(0x06), target: Target::Abs(2) }, // BNE
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ];
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}
