//! The timing model's loop replay is exact: random loops (DB, DBD with slots, Bcond,
//! RPTB; bodies with interlocks, on-chip / external operands whose wait states change
//! from page to page, stores, parallel multiply-adds, the stack, an occasional
//! peripheral read, the instruction cache on or off), run with the replay, with the
//! scheduler memo alone and with every fast path off, in one call, in several calls
//! around an interrupt, and in random cycle slices, must give the same cycles, rule
//! counters, registers and memory.
use crate::common;
mod nested;
use c40_emulator::bus::{port_of, AccessKind, AccessTiming, Bus, BusError, FlatBus, Port};
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::encode::encode;
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src};
use common::*;

/// Local bus: 0 or 1 wait state by 1024-word page; global bus 2 (3 for reads in odd
/// pages); peripherals 1. Answers depend on the range only (the bus protocol).
struct Board(FlatBus);
impl Bus for Board {
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        self.0.fetch_pure(addr)
    }
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.0.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.0.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, kind: AccessKind) -> AccessTiming {
        let port = port_of(addr);
        let odd = (addr >> 10) & 1;
        let wait = match port {
            Port::Local(_) => odd,
            Port::Global(_) => 2 + (odd & (kind == AccessKind::Read) as u32),
            Port::Peripheral => 1,
            _ => 0,
        };
        AccessTiming { port, wait }
    }
}

const BASES: [u32; 4] = [0x2FFF80, 0x0030_0000, 0x8000_0000, 0x0000_0100];
const ISR: u32 = 0x0040_0100;
const IVTP: u32 = 0x0040_0000;
/// AR6 points here (peripheral bus), AR7 counts DB loops; bodies touch neither.
const PERIPH: u32 = 0x0010_0040;

fn ind(mode: u8, ar: u8) -> Ind {
    Ind { mode, ar, disp: if mode == 4 || mode == 5 || mode == 0 { 1 } else { 0 } }
}

/// The benchmark kernel's step, `MPYF3 *AR0++, *AR1++, R0 ∥ ADDF3 R0, R2, R2`.
fn dot_product_step() -> Instr {
    Instr::ParMpy {
        op: Op::MPYF3,
        add_op: Op::ADDF3,
        ma: PSrc::Ind(ind(4, 0)),
        mb: PSrc::Ind(ind(4, 1)),
        aa: PSrc::Reg(0),
        ab: PSrc::Reg(2),
        d1: 0,
        d2: 2,
    }
}

/// Post-increment or post-decrement (the pointers are reloaded on every outer pass, so
/// they stay within a few hundred words of their start, away from the code).
fn step_mode(r: &mut Rng) -> u8 {
    [4, 5][r.below(2) as usize]
}

/// A random loop-body instruction (no flow control).
fn body_instr(r: &mut Rng) -> Instr {
    let ar = r.below(4) as u8; // AR0–AR3: data pointers
    let mode = [0x18u8, 4, 5, 0][r.below(4) as usize];
    let d = r.below(6) as u8; // R0–R5
    match r.below(14) {
        0 => gen(Op::ADDI, imm(r.below(100) as u32), d),
        1 => gen(Op::LDI, imm(r.below(50) as u32), 12 + r.below(2) as u8), // AR4/AR5: interlocks
        2 => gen(Op::LDI, Src::Ind(ind(mode, ar)), d),
        3 => Instr::Store { op: Op::STI, src: d, dst: Src::Ind(ind(mode, ar)) },
        4 => Instr::ParLoad { op: Op::LDF, src_a: ind(0x18, ar), dst_a: 0, src_b: ind(step_mode(r), r.below(4) as u8), dst_b: 1 },
        5 | 6 => Instr::ParMpy {
            op: Op::MPYF3,
            add_op: Op::ADDF3,
            ma: PSrc::Ind(ind(step_mode(r), ar)),
            mb: PSrc::Ind(ind(step_mode(r), r.below(4) as u8)),
            aa: PSrc::Reg(0),
            ab: PSrc::Reg(2),
            d1: 0,
            d2: 2,
        },
        7 => tri(Op::ADDI3, Src::Ind(ind(0x18, ar)), Src::Ind(ind(step_mode(r), r.below(4) as u8)), d),
        8 => gen(Op::LDA, imm(r.below(50) as u32), 12 + r.below(2) as u8),
        9 => gen(Op::CMPI, imm(r.below(3) as u32), d),
        10 | 11 => gen(Op::PUSH, reg(d), d), // followed by a POP (see `program`)
        12 if r.below(6) == 0 => gen(Op::LDI, Src::Ind(ind(0x18, 6)), d), // *AR6: peripheral
        _ => gen(Op::LDI, Src::Direct(r.below(0x100) as u16), d),
    }
}

fn enc(words: &mut Vec<u32>, i: &Instr, pc: u32) {
    words.push(encode(i, pc).unwrap_or_else(|e| panic!("encode {i:?}: {e}")));
}

/// `pointers ; loop set-up ; head: body ; loop close ; BR base` at `base`.
fn program(r: &mut Rng, base: u32) -> Vec<u32> {
    let mut w = Vec::new();
    let n = 1 + r.below(8) as u32;
    let passes = 2 + r.below(19) as u32;
    let mut body = Vec::new();
    while body.len() < n as usize {
        let i = body_instr(r);
        body.push(i);
        if matches!(i, Instr::Gen { op: Op::PUSH, .. }) {
            body.push(gen(Op::POP, reg(4), 4)); // the stack stays put
        }
    }
    let n = body.len() as u32;
    let kind = r.below(4);
    let mut pc = base;
    // The data pointers from the table at DP:0xFFF0.
    for k in 0..4 {
        enc(&mut w, &gen(Op::LDI, Src::Direct(0xFFF0 + k as u16), AR0 + k), pc);
        pc += 1;
    }
    let put = |w: &mut Vec<u32>, i: Instr, pc: &mut u32| {
        enc(w, &i, *pc);
        *pc += 1;
    };
    match kind {
        0 | 1 => put(&mut w, gen(Op::LDI, imm(passes), 15), &mut pc), // AR7
        2 => put(&mut w, gen(Op::LDI, imm(passes), 7), &mut pc),      // R7
        _ => {
            put(&mut w, gen(Op::LDI, imm(passes), RC), &mut pc);
            put(&mut w, br(Op::RPTB, 0, pc + n), &mut pc);
        }
    }
    let head = pc;
    match kind {
        0 => {
            for i in &body {
                put(&mut w, *i, &mut pc);
            }
            put(&mut w, Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 7, target: c40_emulator::isa::Target::Abs(head) }, &mut pc);
        }
        1 => {
            // DBD with the last three body instructions (or NOPs) in its slots.
            let k = body.len().saturating_sub(3);
            for i in &body[..k] {
                put(&mut w, *i, &mut pc);
            }
            put(&mut w, Instr::DecBranch { op: Op::DBcondD, cond: Cond::U, ar: 7, target: c40_emulator::isa::Target::Abs(head) }, &mut pc);
            for s in 0..3 {
                put(&mut w, body.get(k + s).copied().unwrap_or(NOP), &mut pc);
            }
        }
        2 => {
            for i in &body {
                put(&mut w, *i, &mut pc);
            }
            put(&mut w, gen(Op::SUBI, imm(1), 7), &mut pc);
            put(&mut w, br(Op::Bcond, 0x06, head), &mut pc); // BNE
        }
        _ => {
            for i in &body {
                put(&mut w, *i, &mut pc);
            }
        }
    }
    put(&mut w, NOP, &mut pc);
    put(&mut w, br(Op::BR, 0, base), &mut pc);
    w
}

struct Case {
    cpu: Cpu,
    bus: Board,
    steps: u64,
    irq_at: u64,
}

fn case(seed: u64) -> Case {
    let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let base = BASES[r.below(4) as usize];
    let words = program(&mut r, base);
    let (mut cpu, mut mem) = machine();
    mem.load(base, &words);
    let isr = [gen(Op::ADDI, imm(1), 6), Instr::Return { op: Op::RETIcond, cond: Cond::U }];
    load_words(&mut mem, ISR, &isr);
    cpu.ivtp = IVTP;
    mem.load(IVTP + 4, &[ISR]);
    cpu.pc = base;
    // RAM0; RAM1 (well below the code at its top); local and global, near a page
    // boundary (other wait states on the far side).
    let dp = [0x2F, 0x30, 0x30][r.below(3) as usize];
    mem.load(dp << 16 | 0xFFF0, &[0x2FFA00, 0x2FFC80, 0x0030_83F0, 0x8000_87F8]);
    cpu.r[14] = PERIPH; // AR6
    cpu.r[SP as usize] = [0x2FFA00, 0x0031_0000][r.below(2) as usize];
    cpu.r[DP as usize] = dp;
    cpu.r[IIF as usize] = 1 << 7; // EIIOF1
    cpu.r[ST as usize] = GIE | if r.below(3) == 0 { 0x800 } else { 0 };
    let steps = 2000 + r.below(6000);
    let irq_at = if r.below(2) == 0 { r.below(steps) } else { steps };
    Case { cpu, bus: Board(mem), steps, irq_at }
}

type Print = (u64, u64, u32, [u32; 32], Vec<u64>, u32, Vec<u32>);

fn print(c: &Case) -> Print {
    let cpu = &c.cpu;
    let mut mem = Vec::new();
    for (a, n) in [(0x2FF800u32, 0x800u32), (0x0030_7000, 0x3000), (0x8000_7000, 0x3000), (0x0031_0000 - 0x100, 0x200)] {
        mem.extend((a..a + n).map(|x| c.bus.0.peek(x)));
    }
    (cpu.cycles, cpu.instructions, cpu.pc, cpu.r, cpu.rule_cycles().to_vec(), cpu.icache_words(), mem)
}

/// Run the case in two `run` calls around the interrupt request.
fn by_run(mut c: Case, seed: u64) -> (Print, u64) {
    assert_eq!(c.cpu.run(&mut c.bus, c.irq_at), StopReason::Limit, "seed {seed}");
    c.cpu.raise_interrupt(4);
    assert_eq!(c.cpu.run(&mut c.bus, c.steps - c.irq_at), StopReason::Limit, "seed {seed}");
    (print(&c), c.cpu.loop_replays())
}

/// `run_cycles` in random slices (the interrupt after `irq_at` steps as in `by_run`).
fn by_slices(mut c: Case, seed: u64) -> Print {
    slices(&mut c.cpu, &mut c.bus, c.steps, c.irq_at, seed);
    print(&c)
}

fn slices<B: Bus>(cpu: &mut Cpu, bus: &mut B, steps: u64, irq_at: u64, seed: u64) {
    let mut r = Rng(seed ^ 0x5555);
    let mut done = 0u64;
    let mut raised = false;
    while done < steps {
        if done == irq_at && !raised {
            cpu.raise_interrupt(4);
            raised = true;
        }
        let goal = if raised { steps } else { irq_at };
        let limit = cpu.cycles + 1 + r.below(300);
        let i0 = cpu.instructions;
        let p0 = cpu.pending_interrupts();
        let stop = cpu.run_cycles(bus, limit, goal - done);
        let entries = u64::from(p0 != 0 && cpu.pending_interrupts() == 0);
        done += cpu.instructions - i0 + entries;
        assert!(matches!(stop, StopReason::CycleLimit | StopReason::Limit), "seed {seed}: {stop:?}");
    }
}

#[test]
fn loop_replay_is_exact() {
    let mut replayed = 0;
    for seed in 1..=400 {
        let (with, n) = by_run(case(seed), seed);
        replayed += (n > 0) as u32;
        let mut memo_only = case(seed);
        memo_only.cpu.set_loop_replay(false);
        let (memo, n0) = by_run(memo_only, seed);
        assert_eq!(n0, 0);
        assert_eq!(with, memo, "seed {seed}: replay vs memo alone");
        // The general scheduler (every fast path off): the same cycles, rule counters,
        // registers and memory (seeds 19 and 215 once departed by one `mem.bus_serial`
        // cycle: see `interrupt_fetch_meets_a_held_write`).
        let mut general = case(seed);
        general.cpu.set_timing_fast_paths(false);
        let (gen_p, _) = by_run(general, seed);
        assert_eq!(with, gen_p, "seed {seed}: replay vs general scheduler");
        assert_eq!(with, by_slices(case(seed), seed), "seed {seed}: replay in cycle slices");
        assert_eq!(with.4.iter().sum::<u64>(), with.0, "seed {seed}: rule sum");
    }
    // Many cases reach a replayed steady loop (not those with the instruction cache on,
    // nor those reading the peripheral bus every pass).
    eprintln!("{replayed} of 400 replayed");
    assert!(replayed > 120, "only {replayed} of 400 cases replayed");
}

/// The benchmark kernel shape: one instruction and DB, external operands; the replay
/// takes nearly every pass, and a page boundary with other wait states in the middle
/// of the vectors ends it and it restarts.
#[test]
fn dot_product_loop_replays() {
    let (mut cpu, mut mem) = machine();
    let mac = dot_product_step();
    // The pointers run on over the passes: through pages of 0 and 1 wait states.
    let prog = [
        gen(Op::LDI, imm(999), 10),
        mac,
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 2, target: c40_emulator::isa::Target::Abs(0x101) },
        br(Op::BR, 0, 0x100),
    ];
    load_words(&mut mem, 0x100, &prog);
    cpu.pc = 0x100;
    cpu.r[AR0 as usize] = 0x0030_0200;
    cpu.r[AR1 as usize] = 0x8000_0300;
    let mut b = cpu.clone();
    let mut c = cpu.clone();
    let (mut bus, mut bus_b, mut bus_c) = (Board(mem), Board(FlatBus::new()), Board(FlatBus::new()));
    load_words(&mut bus_b.0, 0x100, &prog);
    load_words(&mut bus_c.0, 0x100, &prog);
    cpu.run(&mut bus, 10_000);
    b.set_loop_replay(false);
    b.run(&mut bus_b, 10_000);
    c.set_timing_fast_paths(false);
    c.run(&mut bus_c, 10_000);
    assert!(cpu.loop_replays() >= 4, "{} replays", cpu.loop_replays());
    for o in [&b, &c] {
        assert_eq!((cpu.cycles, cpu.r, cpu.rule_cycles()), (o.cycles, o.r, o.rule_cycles()));
    }
}

/// The reduced cases of seeds 19 and 215 (and of 2622, 6678, 7042, 7743, 13727, 18449,
/// 19350 beyond the 400 seeds), once 1- or 2-cycle departures of the fast paths from the
/// general scheduler. An interrupt is acknowledged in the fetch slot behind an
/// instruction whose R waited for older external accesses with wait states, so the held
/// instruction still uses the local bus after the ISR's fetch slot: (a) `STI R1,*AR2`
/// writes it at its E in the very cycle of the ISR's first fetch; (b) `POP R4` reads the
/// stack as late as the ISR's `RETI` pops it (the entry once even ended before the
/// interrupted instruction did: see `interrupt_entry_never_goes_back`; the entry now waits
/// for its E); (c) the same behind two global-bus stores. The bus serialises them
/// (`mem.bus_serial`); the lockstep, re-entered after the entry, must not hide them.
#[test]
fn interrupt_fetch_meets_a_held_write() {
    let progs = held_programs();
    let run = |prog: &[Instr], fast: bool, irq_after: u64| {
        let (mut cpu, mut bus) = held_machine(prog, fast);
        assert_eq!(cpu.run(&mut bus, irq_after), StopReason::Limit);
        cpu.raise_interrupt(4);
        assert_eq!(cpu.run(&mut bus, 8), StopReason::Limit);
        (cpu.cycles, cpu.r, cpu.rule_cycles())
    };
    for (k, prog) in progs.iter().enumerate() {
        for irq_after in 0..8 {
            let general = run(prog, false, irq_after);
            assert_eq!(run(prog, true, irq_after), general, "program {k}, interrupt after {irq_after} instructions");
        }
    }
}

/// The programs of `interrupt_fetch_meets_a_held_write`.
fn held_programs() -> [Vec<Instr>; 3] {
    let mac = Instr::ParMpy {
        op: Op::MPYF3,
        add_op: Op::ADDF3,
        ma: PSrc::Ind(ind(4, 3)),
        mb: PSrc::Ind(ind(4, 3)),
        aa: PSrc::Reg(0),
        ab: PSrc::Reg(2),
        d1: 0,
        d2: 2,
    };
    let sti = |r: u8, ar: u8| Instr::Store { op: Op::STI, src: r, dst: Src::Ind(ind(0x18, ar)) };
    [
        vec![gen(Op::LDI, Src::Ind(ind(0x18, 3)), 0), sti(1, 2), NOP, NOP],
        vec![mac, gen(Op::POP, reg(4), 4), NOP],
        vec![sti(1, 3), sti(1, 3), gen(Op::PUSH, reg(5), 5), gen(Op::POP, reg(4), 4), NOP],
    ]
}

/// A held program looping at 0x2FFF80 (`BR` back), AR3 on the global bus (3 wait
/// states for reads, 2 for writes), AR2 and SP on the zero-wait local bus.
fn held_machine(prog: &[Instr], fast: bool) -> (Cpu, Board) {
    let (mut cpu, mut mem) = machine();
    let mut prog = prog.to_vec();
    prog.push(br(Op::BR, 0, 0x2F_FF80));
    load_words(&mut mem, 0x2F_FF80, &prog);
    load_words(&mut mem, ISR, &[gen(Op::ADDI, imm(1), 6), Instr::Return { op: Op::RETIcond, cond: Cond::U }]);
    mem.load(IVTP + 4, &[ISR]);
    cpu.set_timing_fast_paths(fast);
    cpu.ivtp = IVTP;
    cpu.pc = 0x2F_FF80;
    cpu.r[AR2 as usize] = 0x0030_0000;
    cpu.r[AR3 as usize] = 0x8000_0400;
    cpu.r[SP as usize] = 0x0031_0000;
    cpu.r[IIF as usize] = 1 << 7;
    cpu.r[ST as usize] = GIE;
    (cpu, Board(mem))
}

/// Step `n` times, checking after each step that `cycles` did not go back, that an
/// interrupt entry (a step that executed no instruction) cost at least its nominal 5
/// cycles (rule irq.latency: the vector read, the push and the ISR's fetch all follow
/// the interrupted instruction's E), and that no rule counter wrapped below 0 (an entry
/// that ended before the interrupted instruction once had a cost of 1 or less, even
/// negative).
fn step_checked(cpu: &mut Cpu, bus: &mut Board, n: u64, what: &str) {
    for k in 0..n {
        let (c0, i0) = (cpu.cycles, cpu.instructions);
        assert_eq!(cpu.run(bus, 1), StopReason::Limit, "{what}, step {k}");
        assert!(cpu.cycles >= c0, "{what}, step {k}: cycles {c0} -> {}", cpu.cycles);
        if cpu.instructions == i0 {
            assert!(cpu.cycles >= c0 + 5, "{what}, step {k}: entry cycles {c0} -> {}", cpu.cycles);
        }
        let big = cpu.rule_cycles().iter().position(|&n| n > 1 << 40);
        assert_eq!(big, None, "{what}, step {k}: rule counter wrapped: {:?}", cpu.rule_cycles());
    }
}

/// Across an interrupt entry `cycles` never decreases and no rule counter wraps: the
/// entry waits for the instructions already in the pipeline, even when an older
/// external read's wait states hold the interrupted instruction's R/E (program (b) of
/// `interrupt_fetch_meets_a_held_write` at every interrupt point; random loops of
/// seeds beyond the 400 of `loop_replay_is_exact` where the entry once went back).
#[test]
fn interrupt_entry_never_goes_back() {
    for fast in [false, true] {
        for (k, prog) in held_programs().iter().enumerate() {
            for irq_after in 0..8 {
                let what = format!("program {k}, interrupt after {irq_after}, fast {fast}");
                let (mut cpu, mut bus) = held_machine(prog, fast);
                step_checked(&mut cpu, &mut bus, irq_after, &what);
                cpu.raise_interrupt(4);
                step_checked(&mut cpu, &mut bus, 8, &what);
            }
        }
        for seed in [2622, 6678, 7042, 13727, 18449] {
            let mut c = case(seed);
            c.cpu.set_timing_fast_paths(fast);
            let what = format!("seed {seed}, fast {fast}");
            step_checked(&mut c.cpu, &mut c.bus, c.irq_at, &what);
            c.cpu.raise_interrupt(4);
            step_checked(&mut c.cpu, &mut c.bus, c.steps - c.irq_at, &what);
        }
    }
}

/// A bus whose cycle-bounded runs stop at `dl` (the chip's deadline, `cpu::hooks`).
struct Sliced {
    b: Board,
    dl: u64,
}
impl Bus for Sliced {
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        self.b.fetch_pure(addr)
    }
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.b.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.b.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, kind: AccessKind) -> AccessTiming {
        self.b.access_timing(addr, kind)
    }
    fn deadline(&self) -> u64 {
        self.dl
    }
}

/// The chip's runs stop before the first step whose fetch slot reaches the deadline;
/// during a loop replay the fetch slot must be the one the memo hits would leave (it was
/// the value of the last hit before the replay began: a run then stopped a step late or
/// early, and an event was handled one step off). Random deadlines, with the replay and
/// with the memo alone: the same stop points and the same state at each.
#[test]
fn fetch_slot_stops_are_exact_during_a_replay() {
    let stops = |seed: u64, replay: bool| {
        let c = case(seed);
        let (mut cpu, mut bus) = (c.cpu, Sliced { b: c.bus, dl: 0 });
        cpu.set_loop_replay(replay);
        let mut r = Rng(seed ^ 0xA5A5);
        let mut out = Vec::new();
        for _ in 0..60 {
            bus.dl = cpu.next_fetch_cycle() + 1 + r.below(400);
            let stop = cpu.run_until(&mut bus);
            out.push((format!("{stop:?}"), cpu.cycles, cpu.pc, cpu.instructions, cpu.next_fetch_cycle()));
            assert!(cpu.next_fetch_cycle() >= bus.dl || !matches!(stop, c40_emulator::cpu::hooks::RunStop::Deadline));
        }
        (out, cpu.loop_replays())
    };
    let mut replayed = 0;
    for seed in 1..=200 {
        let (with, n) = stops(seed, true);
        let (memo, _) = stops(seed, false);
        replayed += (n > 0) as u32;
        assert_eq!(with, memo, "seed {seed}");
    }
    assert!(replayed > 50, "only {replayed} of 200 cases replayed");
}

/// [`Board`] saying that its answers hold across calls (they depend on the address
/// range only, `Bus::timing_epoch`): the timing model then keeps its fetch answers and
/// recorded paths from one call to the next, and a replay goes on across calls.
struct Stable(Board);
impl Bus for Stable {
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        self.0.fetch_pure(addr)
    }
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.0.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.0.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, kind: AccessKind) -> AccessTiming {
        self.0.access_timing(addr, kind)
    }
    fn timing_epoch(&self) -> Option<u64> {
        Some(7)
    }
}

/// How [`paths_across_calls_are_exact`] runs a case: one `run` call per `chunk` steps
/// (the interrupt raised after `irq_at` steps), toggling ST.CE (the instruction cache)
/// after every call if `toggle_ce`.
fn by_chunks(c: Case, chunk: u64, toggle_ce: bool, replay: bool, fast: bool) -> (Print, u64, u64) {
    let Case { mut cpu, bus, steps, irq_at } = c;
    let mut bus = Stable(bus);
    cpu.set_loop_replay(replay);
    cpu.set_timing_fast_paths(fast);
    let mut done = 0;
    while done < steps {
        let n = chunk.min(steps - done).min(if done < irq_at { irq_at - done } else { u64::MAX });
        assert_eq!(cpu.run(&mut bus, n), StopReason::Limit);
        done += n;
        if done == irq_at {
            cpu.raise_interrupt(4);
        }
        if toggle_ce {
            cpu.r[ST as usize] ^= 0x800;
        }
    }
    let (replays, resumed) = (cpu.loop_replays(), cpu.replays_resumed());
    (print(&Case { cpu, bus: bus.0, steps, irq_at }), replays, resumed)
}

/// Paths recorded in one call and replayed in later ones (a bus with a timing epoch):
/// the random loops of [`loop_replay_is_exact`] (DB, DBD with its delay slots, Bcond,
/// RPTB; interlocks, wait states changing from page to page, peripheral reads, an
/// interrupt entry in the middle of a replayed pass) run in one call per step, in calls
/// of 1–97 steps and in random cycle slices, with the instruction cache switched on and
/// off between calls (ST.CE), must give the same cycles, rule counters, registers and
/// memory as with the path replay off, as the scheduler memo alone and as the general
/// scheduler; and replays must go on across calls.
#[test]
fn paths_across_calls_are_exact() {
    let (mut resumed, mut cases) = (0, 0);
    for seed in 1..=150u64 {
        let (reference, _) = by_run(case(seed), seed);
        let mut r = Rng(seed ^ 0x3C3C);
        let chunk = 1 + r.below(97);
        let (long, _, _) = by_chunks(case(seed), u64::MAX, false, true, true);
        assert_eq!(long, reference, "seed {seed}: one call each side of the interrupt");
        let (one, _, n1) = by_chunks(case(seed), 1, false, true, true);
        assert_eq!(one, reference, "seed {seed}: one step per call");
        let (some, _, n2) = by_chunks(case(seed), chunk, false, true, true);
        assert_eq!(some, reference, "seed {seed}: {chunk} steps per call");
        resumed += n1 + n2;
        cases += (n1 > 0) as u32;
        // The instruction cache switched between calls: against the memo alone and the
        // general scheduler doing the same.
        let (ce, _, _) = by_chunks(case(seed), chunk, true, true, true);
        let (ce_memo, _, _) = by_chunks(case(seed), chunk, true, false, true);
        let (ce_general, _, _) = by_chunks(case(seed), chunk, true, false, false);
        assert_eq!(ce, ce_memo, "seed {seed}: CE toggled every {chunk} steps, replay vs memo alone");
        assert_eq!(ce, ce_general, "seed {seed}: CE toggled every {chunk} steps, replay vs general scheduler");
        // Cycle slices (the chip's way), on the stable bus.
        let Case { mut cpu, bus, steps, irq_at } = case(seed);
        let mut bus = Stable(bus);
        slices(&mut cpu, &mut bus, steps, irq_at, seed);
        assert_eq!(print(&Case { cpu, bus: bus.0, steps, irq_at }), reference, "seed {seed}: cycle slices");
    }
    eprintln!("{cases} of 150 cases went on with a replay across calls ({resumed} calls)");
    assert!(cases > 50, "only {cases} of 150 cases resumed a replay");
}

/// A bus whose fetch answers for one page change between calls, with a new timing
/// epoch each time: the local-bus page 0x300400 has 0 or `wait` wait states.
struct Epochs {
    mem: FlatBus,
    wait: u32,
    epoch: u64,
}
impl Bus for Epochs {
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        self.mem.fetch_pure(addr)
    }
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.mem.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.mem.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, _kind: AccessKind) -> AccessTiming {
        let wait = if addr >> 10 == 0x300400 >> 10 { self.wait } else { 0 };
        AccessTiming { port: port_of(addr), wait }
    }
    fn timing_epoch(&self) -> Option<u64> {
        Some(self.epoch)
    }
}

/// `Cpu::reset` gives a new CPU's timing model: after a case that filled the scheduler
/// memo, the state identities and the path pool (stopped anywhere: in delay slots, an
/// ISR, a replay), a reset CPU set up like a new one runs a case with exactly a new
/// CPU's cycles, rule counters, registers, memory and replays started — the very same
/// case too, whose old memo entries and paths would all hit at once if any survived
/// (a new CPU needs a few passes before its first replay), in one call or in slices.
#[test]
fn reset_cpu_is_a_new_cpu() {
    let mut filled = 0;
    for a in 1..=40u64 {
        let b = if a % 2 == 0 { a } else { a * 7 + 1 };
        let mut used = case(a);
        let n = used.steps / 2 + a * 13 % 97;
        assert_eq!(used.cpu.run(&mut used.bus, n), StopReason::Limit, "seed {a}");
        filled += (used.cpu.loop_replays() > 0) as u32;
        let mut cpu = used.cpu;
        cpu.reset();
        let fresh = case(b);
        (cpu.r, cpu.exp, cpu.pc, cpu.ivtp, cpu.tvtp) = (fresh.cpu.r, fresh.cpu.exp, fresh.cpu.pc, fresh.cpu.ivtp, fresh.cpu.tvtp);
        let (steps, irq_at) = (fresh.steps, fresh.irq_at);
        let again = |cpu: &Cpu| Case { cpu: cpu.clone(), bus: case(b).bus, steps, irq_at };
        let (print_new, replays_new) = by_run(case(b), b);
        let (print_reset, replays_reset) = by_run(again(&cpu), b);
        assert_eq!(print_reset, print_new, "seeds {a}, {b}: reset CPU vs new");
        assert_eq!(replays_reset, replays_new, "seeds {a}, {b}: replays of the reset CPU vs new");
        let mut sliced = again(&cpu);
        let mut sliced_new = case(b);
        slices(&mut sliced.cpu, &mut sliced.bus, steps, irq_at, b);
        slices(&mut sliced_new.cpu, &mut sliced_new.bus, steps, irq_at, b);
        assert_eq!(print(&sliced), print(&sliced_new), "seeds {a}, {b}: in slices");
        let counts = |c: &Cpu| (c.loop_replays(), c.replays_resumed());
        assert_eq!(counts(&sliced.cpu), counts(&sliced_new.cpu), "seeds {a}, {b}: replays in slices");
    }
    assert!(filled > 10, "only {filled} of 40 cases replayed before the reset");
}

/// `Cpu::reset` frees the whole path pool, as on a new CPU, with a bus whose timing
/// epoch never changes (so no execute-loop call starts a generation of its own): a loop
/// longer than half the pool, run before the reset up to a point where the pool is
/// partly written, then again from its start, fills the pool and starts its next
/// generation where a new CPU does — same cycles, rule counters and replays.
#[test]
fn reset_frees_the_path_pool() {
    let head = 0x0030_0000u32;
    let mut prog: Vec<Instr> = (0..5000).map(|k| gen(Op::ADDI, imm(k % 7), (k % 4) as u8)).collect();
    prog.push(br(Op::BR, 0, head));
    let run = |cpu: &mut Cpu, steps: u64| {
        let mut mem = FlatBus::new();
        load_words(&mut mem, head, &prog);
        let mut bus = Epochs { mem, wait: 0, epoch: 1 };
        cpu.pc = head;
        for _ in 0..steps / 1000 {
            assert_eq!(cpu.run(&mut bus, 1000), StopReason::Limit);
        }
        (cpu.cycles, cpu.instructions, cpu.r, cpu.rule_cycles(), cpu.loop_replays(), cpu.replays_resumed())
    };
    let mut new = Cpu::new();
    let fresh = run(&mut new, 60_000);
    assert!(fresh.4 > 2, "{} replays", fresh.4);
    for before in [3_000, 12_000, 14_000, 21_000] {
        let mut cpu = Cpu::new();
        run(&mut cpu, before);
        cpu.reset();
        assert_eq!(run(&mut cpu, 60_000), fresh, "reset after {before} steps");
    }
}

/// Recorded paths end with the timing epoch: a loop whose body crosses from a page
/// whose fetches never change into one whose wait states change between calls (each
/// change a new epoch) — a path recorded while the second page had none must not be
/// replayed once it has some, though the loop's head, on the first page, still meets
/// its memo entry. Replay, memo alone and general scheduler, in calls of 1–300 steps.
#[test]
fn paths_end_with_the_timing_epoch() {
    let head = 0x0030_03F0u32;
    let mut prog = vec![gen(Op::LDI, imm(1000), AR7)];
    for k in 0..30 {
        prog.push(gen(Op::ADDI, imm(k), (k % 4) as u8));
    }
    prog.push(Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 7, target: c40_emulator::isa::Target::Abs(head + 1) });
    prog.push(br(Op::BR, 0, head));
    for seed in 1..=20u64 {
        let run = |replay: bool, fast: bool| {
            let (mut cpu, mut mem) = machine();
            load_words(&mut mem, head, &prog);
            cpu.pc = head;
            cpu.set_loop_replay(replay);
            cpu.set_timing_fast_paths(fast);
            let mut bus = Epochs { mem, wait: 0, epoch: 1 };
            let mut r = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
            for _ in 0..40 {
                assert_eq!(cpu.run(&mut bus, 1 + r.below(300)), StopReason::Limit);
                if r.below(2) == 0 {
                    bus.wait = if bus.wait == 0 { 1 + r.below(3) as u32 } else { 0 };
                    bus.epoch += 1;
                }
            }
            (cpu.cycles, cpu.instructions, cpu.r, cpu.rule_cycles(), cpu.loop_replays())
        };
        let with = run(true, true);
        assert!(with.4 > 0, "seed {seed}: no replay");
        let memo = run(false, true);
        assert_eq!((with.0, with.1, with.2, with.3), (memo.0, memo.1, memo.2, memo.3), "seed {seed}: replay vs memo alone");
        let general = run(false, false);
        assert_eq!((with.0, with.1, with.2, with.3), (general.0, general.1, general.2, general.3), "seed {seed}: replay vs general scheduler");
    }
}

/// A loop whose body writes ST's GIE (OR / ANDN), IIF's IIOF1 enable and IIE among
/// ordinary instructions, with IIOF1 requests and NMIs raised at random steps: the
/// execute loop's interrupt-possible gate (recomputed only at entries and IDLE, with GIE
/// read from ST at every step) must take every interrupt exactly where the stepping API
/// (`Cpu::step`, which asks `acceptable_interrupt` whenever a request is pending) and
/// one-step runs do, with the path replay on and off.
fn gate_case(seed: u64) -> (Case, Vec<(u64, u8)>) {
    let mut r = Rng(seed.wrapping_mul(0xD1B5_4A32_D192_ED03) | 1);
    let base = BASES[r.below(4) as usize];
    let mut w = Vec::new();
    let mut pc = base;
    let mut put = |w: &mut Vec<u32>, i: Instr| {
        enc(w, &i, pc);
        pc += 1;
    };
    for k in 0..4 {
        put(&mut w, gen(Op::LDI, Src::Direct(0xFFF0 + k as u16), AR0 + k));
    }
    let head = base + 4;
    for _ in 0..3 + r.below(10) {
        let i = match r.below(9) {
            0 => gen(Op::OR, imm(GIE), ST),
            1 => gen(Op::ANDN, imm(GIE), ST),
            2 => gen(Op::LDI, imm([0, 1 << 7][r.below(2) as usize]), IIF), // EIIOF1
            3 => gen(Op::LDI, imm(r.below(4) as u32), IIE),
            _ => body_instr(&mut r),
        };
        put(&mut w, i);
        if matches!(i, Instr::Gen { op: Op::PUSH, .. }) {
            put(&mut w, gen(Op::POP, reg(4), 4));
        }
    }
    put(&mut w, br(Op::BR, 0, head));
    let (mut cpu, mut mem) = machine();
    mem.load(base, &w);
    let isr = [gen(Op::ADDI, imm(1), 6), Instr::Return { op: Op::RETIcond, cond: Cond::U }];
    load_words(&mut mem, ISR, &isr);
    cpu.ivtp = IVTP;
    mem.load(IVTP + 1, &[ISR]); // NMI
    mem.load(IVTP + 4, &[ISR]); // IIOF1
    let dp = [0x2F, 0x30, 0x30][r.below(3) as usize];
    mem.load(dp << 16 | 0xFFF0, &[0x2FFA00, 0x2FFC80, 0x0030_83F0, 0x8000_87F8]);
    cpu.r[14] = PERIPH;
    cpu.r[SP as usize] = 0x2FFA00;
    cpu.r[DP as usize] = dp;
    cpu.r[IIF as usize] = 1 << 7;
    cpu.r[ST as usize] = if r.below(2) == 0 { GIE } else { 0 };
    let steps = 1500 + r.below(3000);
    let mut raises: Vec<(u64, u8)> = (0..1 + r.below(8)).map(|_| (r.below(steps), if r.below(5) == 0 { 1 } else { 4 })).collect();
    raises.sort_unstable();
    (Case { cpu, bus: Board(mem), steps, irq_at: 0 }, raises)
}

/// Run `c.steps` steps (instructions and interrupt entries), raising each request before
/// its step: in `run` calls of `chunk` steps at most (0: up to the next request), or
/// by `Cpu::step`.
fn gate_run(mut c: Case, raises: &[(u64, u8)], chunk: u64, by_step: bool, seed: u64) -> Print {
    let mut done = 0u64;
    let mut next = 0;
    while done < c.steps {
        while next < raises.len() && raises[next].0 <= done {
            c.cpu.raise_interrupt(raises[next].1);
            next += 1;
        }
        let until = raises.get(next).map_or(c.steps, |r| r.0);
        if by_step {
            let o = c.cpu.step(&mut c.bus);
            assert_eq!(o.fault(), None, "seed {seed}");
            done += 1;
            continue;
        }
        let n = if chunk == 0 { until - done } else { chunk.min(until - done) };
        assert_eq!(c.cpu.run(&mut c.bus, n), StopReason::Limit, "seed {seed}");
        done += n;
    }
    print(&c)
}

#[test]
fn interrupt_gate_is_exact() {
    let (mut taken, mut nmi) = (0, 0);
    for seed in 1..=150 {
        let (c, raises) = gate_case(seed);
        let stepped = gate_run(c, &raises, 0, true, seed);
        let (c, _) = gate_case(seed);
        assert_eq!(gate_run(c, &raises, 0, false, seed), stepped, "seed {seed}: run vs step");
        let (c, _) = gate_case(seed);
        assert_eq!(gate_run(c, &raises, 1, false, seed), stepped, "seed {seed}: one-step runs vs step");
        let (mut c, _) = gate_case(seed);
        c.cpu.set_loop_replay(false);
        assert_eq!(gate_run(c, &raises, 0, false, seed), stepped, "seed {seed}: replay off vs step");
        taken += (stepped.3[6] > 0) as u32;
        nmi += raises.iter().any(|r| r.1 == 1) as u32;
    }
    // The requests are taken in many cases (R6 counts ISR entries), NMIs among them.
    assert!(taken > 50 && nmi > 20, "taken in {taken} cases, NMI raised in {nmi}");
}
