//! Execute-loop benchmark: emulated instructions per second of [`Cpu::run`] on two kernels
//! held as real instruction words in memory (fetched and validated against the decode
//! cache every instruction, as in any run):
//!
//! 1. float dot product, `MPYF3 *AR0++(1),*AR1++(1),R0 || ADDF3 R0,R2,R2`
//!    - `dot_rpts`: repeated by RPTS 999 (fetched once per RPTS, the C4x way);
//!    - `dot_db`: a loop closed by `DB AR2` (fetch + decode-cache hit each time);
//! 2. integer loop `ADDI 3,R0 / SUBI 1,R1 / CMPI 0,R1 / BNE loop`.
//!
//! Throughput is reported in elements = emulated instructions. `dot_db` and `int_loop`
//! measure the timing model's loop replay (their passes repeat from the third on, see
//! `cpu/trace.rs`); `dot_rpts` its RPTS steady state.
//! `cargo bench -p c40-emulator --bench execute -- --quick`
//!
//! Criterion measures wall-clock time, which on a shared machine includes the time other
//! processes hold the cores; `cargo run --release -p c40-emulator --example exec_speed`
//! runs the same kernels (and a few diagnostic ones) best-of-N in thread CPU time.

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::encode::encode;
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src, Target};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};

const AR0: u8 = 8;
const AR1: u8 = 9;
const AR2: u8 = 10;
const RC: u8 = 0x1B;

fn ldi(v: u32, dst: u8) -> Instr {
    Instr::Gen { op: Op::LDI, src: Src::Imm(v), dst }
}

fn postinc(ar: u8) -> PSrc {
    PSrc::Ind(Ind { mode: 4, ar, disp: 1 })
}

fn mac() -> Instr {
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

fn load(bus: &mut FlatBus, prog: &[Instr]) {
    for (a, i) in prog.iter().enumerate() {
        let w = encode(i, a as u32).unwrap_or_else(|e| panic!("encode {i:?}: {e}"));
        bus.load(a as u32, &[w]);
    }
}

/// Data: two 1000-element vectors of small floats at 0x1000 and 0x2000.
fn data(bus: &mut FlatBus) {
    let a: Vec<u32> = (0..1000).map(|k| F40 { exp: -1, man: (k as u32) << 12 }.to_single()).collect();
    let b: Vec<u32> = (0..1000).map(|k| F40 { exp: -2, man: (k as u32) << 14 }.to_single()).collect();
    bus.load(0x1000, &a);
    bus.load(0x2000, &b);
}

fn dot_rpts() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    data(&mut bus);
    let prog = [
        ldi(0x1000, AR0),
        ldi(0x2000, AR1),
        Instr::Gen { op: Op::LDF, src: Src::FImm(F40::ZERO), dst: 2 },
        Instr::Gen { op: Op::RPTS, src: Src::Imm(999), dst: RC },
        mac(),
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ];
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}

fn dot_db() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    data(&mut bus);
    let prog = [
        ldi(0x1000, AR0),
        ldi(0x2000, AR1),
        Instr::Gen { op: Op::LDF, src: Src::FImm(F40::ZERO), dst: 2 },
        ldi(999, AR2),
        mac(), // 4
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 2, target: Target::Abs(4) },
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ];
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}

fn int_loop() -> (Cpu, FlatBus) {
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

const STEPS: u64 = 1_000_000;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("execute");
    g.throughput(Throughput::Elements(STEPS));
    for (name, make) in [
        ("dot_rpts", dot_rpts as fn() -> (Cpu, FlatBus)),
        ("dot_db", dot_db),
        ("int_loop", int_loop),
    ] {
        let (mut cpu, mut bus) = make();
        g.bench_function(name, |b| {
            b.iter(|| {
                let r = cpu.run(&mut bus, black_box(STEPS));
                assert_eq!(r, StopReason::Limit);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
