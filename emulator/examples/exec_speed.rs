//! Best-of-N throughput of the execute-loop kernels of `benches/execute.rs` (robust
//! against other load on the machine): `cargo run --release -p c40-emulator --example
//! exec_speed`.
#[path = "../benches/kernels/mod.rs"]
mod kernels;

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::encode::encode;
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Ind, Instr, Op, Src, Target};
use kernels::*;

/// CPU time of this thread in seconds (/proc schedstat: time actually on a CPU, so other
/// processes competing for the cores do not count).
fn cpu_time() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next().and_then(|t| t.parse::<u64>().ok()))
        .map(|ns| ns as f64 * 1e-9)
        .unwrap_or(0.0)
}

fn nop_loop() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let mut prog = vec![Instr::Gen { op: Op::NOP, src: Src::Reg(0), dst: 0 }; 100];
    prog.push(Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) });
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}

fn nop_rpts() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let prog = [
        Instr::Gen { op: Op::RPTS, src: Src::Imm(999), dst: RC },
        Instr::Gen { op: Op::NOP, src: Src::Reg(0), dst: 0 },
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ];
    load(&mut bus, &prog);
    (Cpu::new(), bus)
}

fn ldi_rpts() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let prog = [
        ldi(0x1000, AR0),
        Instr::Gen { op: Op::RPTS, src: Src::Imm(999), dst: RC },
        Instr::Gen { op: Op::ADDI, src: Src::Ind(Ind { mode: 4, ar: 0, disp: 1 }), dst: 2 },
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(0) },
    ];
    load(&mut bus, &prog);
    data(&mut bus);
    (Cpu::new(), bus)
}

/// Timing variants: the same kernels with code and data where a C40 program keeps them
/// (on-chip RAM, or external code with the instruction cache on), so the pipeline model
/// runs its conflict-free paths.
fn load_at(bus: &mut FlatBus, base: u32, prog: &[Instr]) {
    for (a, i) in prog.iter().enumerate() {
        let addr = base + a as u32;
        let w = encode(i, addr).unwrap_or_else(|e| panic!("encode {i:?}: {e}"));
        bus.load(addr, &[w]);
    }
}

const RAM0: u32 = 0x2FF800;
const RAM1: u32 = 0x2FFC00;
/// Code at the top of RAM1, above the 1000-word vector.
const CODE: u32 = 0x2FFFE8;

fn dot_db_onchip() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let a: Vec<u32> = (0..1000).map(|k| F40 { exp: -1, man: (k as u32) << 12 }.to_single()).collect();
    bus.load(RAM0, &a);
    bus.load(RAM1, &a);
    let prog = [
        Instr::Gen { op: Op::LDA, src: Src::Imm(0), dst: AR0 }, // placeholder, patched below
        Instr::Gen { op: Op::LDF, src: Src::FImm(F40::ZERO), dst: 2 },
        ldi(999, AR2),
        mac(), // CODE + 3
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 2, target: Target::Abs(CODE + 3) },
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(CODE) },
    ];
    // The vector pointers are set by the loop start: AR0/AR1 reloaded from memory.
    let prog = [
        Instr::Gen { op: Op::LDI, src: Src::Direct(0xFFF0), dst: AR0 },
        Instr::Gen { op: Op::LDI, src: Src::Direct(0xFFF1), dst: AR1 },
        prog[1],
        prog[2],
        prog[3],
        prog[4],
        prog[5],
    ];
    let fix: Vec<Instr> = prog
        .iter()
        .map(|i| match *i {
            Instr::DecBranch { op, cond, ar, .. } => Instr::DecBranch { op, cond, ar, target: Target::Abs(CODE + 4) },
            x => x,
        })
        .collect();
    load_at(&mut bus, CODE, &fix);
    bus.load(0x2FFFF0, &[RAM0, RAM1]);
    let mut cpu = Cpu::new();
    cpu.pc = CODE;
    cpu.r[0x10] = 0x2F; // DP
    (cpu, bus)
}

fn dot_rpts_onchip() -> (Cpu, FlatBus) {
    let (mut cpu, mut bus) = dot_db_onchip();
    let prog = [
        Instr::Gen { op: Op::LDI, src: Src::Direct(0xFFF0), dst: AR0 },
        Instr::Gen { op: Op::LDI, src: Src::Direct(0xFFF1), dst: AR1 },
        Instr::Gen { op: Op::LDF, src: Src::FImm(F40::ZERO), dst: 2 },
        Instr::Gen { op: Op::RPTS, src: Src::Imm(999), dst: RC },
        mac(),
        Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(CODE) },
    ];
    load_at(&mut bus, CODE, &prog);
    cpu.pc = CODE;
    (cpu, bus)
}

fn int_loop_cached() -> (Cpu, FlatBus) {
    let (mut cpu, bus) = int_loop();
    cpu.r[0x15] = 0x800; // ST.CE
    (cpu, bus)
}

fn nop_loop_onchip() -> (Cpu, FlatBus) {
    let mut bus = FlatBus::new();
    let mut prog = vec![Instr::Gen { op: Op::NOP, src: Src::Reg(0), dst: 0 }; 100];
    prog.push(Instr::Branch { op: Op::BR, cond: Cond::U, target: Target::Abs(RAM1) });
    load_at(&mut bus, RAM1, &prog);
    let mut cpu = Cpu::new();
    cpu.pc = RAM1;
    (cpu, bus)
}

/// The `speed-vs-mame` loop (`tests/fixtures/perf/dbloop.asm`, `dbloop.out`'s `.text`
/// word for word at 0x2FF800): MPYF3 || ADDF3 + DB over two 256-word vectors in RAM
/// block 1, 195312 outer passes; `scripts/speed` sets it beside `c40emu exec` of the
/// same file.
fn dbloop() -> (Cpu, FlatBus) {
    const TEXT: [u32; 13] = [
        0x5070_002F, 0x082B_F80A, 0x0828_F80B, 0x0829_F80C, 0x086A_00FF, 0x0762_8000, 0x8010_2120, 0x6E80_FFFE,
        0x6EC0_FFF9, 0x60FF_FFFF, 0x0002_FAEF, 0x002F_FC00, 0x002F_FD00,
    ];
    let mut bus = FlatBus::new();
    bus.load(RAM0, &TEXT);
    bus.map(RAM1, 0x400);
    let mut cpu = Cpu::new();
    cpu.pc = RAM0;
    (cpu, bus)
}

fn main() {
    let steps: u64 = std::env::var("C40_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(20_000_000);
    for (name, make) in [
        ("dot_rpts", dot_rpts as fn() -> (Cpu, FlatBus)),
        ("dot_db", dot_db),
        ("int_loop", int_loop),
        ("nop_loop", nop_loop),
        ("nop_rpts", nop_rpts),
        ("addi_rpts", ldi_rpts),
        ("dot_rpts_onchip", dot_rpts_onchip),
        ("dot_db_onchip", dot_db_onchip),
        ("int_loop_cached", int_loop_cached),
        ("nop_loop_onchip", nop_loop_onchip),
        ("dbloop", dbloop),
    ] {
        if let Some(only) = std::env::args().nth(1) {
            if only != name {
                continue;
            }
        }
        let (mut cpu, mut bus) = make();
        let mut best = f64::MAX;
        let mut best_wall = f64::MAX;
        for _ in 0..std::env::args().nth(2).and_then(|n| n.parse().ok()).unwrap_or(5) {
            let t = cpu_time();
            let w = std::time::Instant::now();
            assert_eq!(cpu.run(&mut bus, steps), StopReason::Limit);
            best_wall = best_wall.min(w.elapsed().as_secs_f64());
            best = best.min(cpu_time() - t);
        }
        println!(
            "{name:10} {:7.1} M instr/s CPU time ({:.2} ns/instr), {:7.1} M instr/s wall clock",
            steps as f64 / best / 1e6,
            best * 1e9 / steps as f64,
            steps as f64 / best_wall / 1e6
        );
    }
}
