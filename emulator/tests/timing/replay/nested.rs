//! Nested loops whose inner instructions meet several pipeline states in turn: each
//! outer pass enters the inner loop from its set-up code (warm-up states), runs the
//! steady lockstep and leaves it (the closing branch not taken: another outcome), and
//! the memo set of each inner address must keep them all apart. Variants: the inner
//! count alternating between two values from pass to pass (two exit states), and one
//! inner loop as a subroutine called from two sites with different states before it
//! (shared addresses). Replay, memo alone, the general scheduler, and cycle slices
//! must agree exactly.
use super::*;

/// `R7` counts the outer passes, `AR7` the inner ones; the body keeps off both.
fn nested_program(r: &mut Rng, base: u32) -> Vec<u32> {
    let mut w = Vec::new();
    let mut pc = base;
    let put = |w: &mut Vec<u32>, i: Instr, pc: &mut u32| {
        enc(w, &i, *pc);
        *pc += 1;
    };
    let inner: Vec<Instr> = (0..1 + r.below(3)).map(|_| body_instr(r)).filter(|i| !matches!(i, Instr::Gen { op: Op::PUSH, .. })).collect();
    let n = inner.len().max(1) as u32;
    let inner = if inner.is_empty() { vec![NOP] } else { inner };
    let k = r.below(6) as u32;
    let variant = r.below(3);
    put(&mut w, gen(Op::LDI, imm(2 + r.below(30) as u32), R7), &mut pc);
    let oloop = pc;
    for a in 0..4 {
        put(&mut w, gen(Op::LDI, Src::Direct(0xFFF0 + a as u16), AR0 + a), &mut pc);
    }
    let dbl = |t: u32| Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 7, target: c40_emulator::isa::Target::Abs(t) };
    if variant < 2 {
        if variant == 0 {
            put(&mut w, gen(Op::LDI, imm(k), AR7), &mut pc);
        } else {
            // k or k + 1 passes, by the outer count's parity.
            put(&mut w, gen(Op::LDI, reg(R7), AR7), &mut pc);
            put(&mut w, gen(Op::AND, imm(1), AR7), &mut pc);
            put(&mut w, gen(Op::ADDI, imm(k), AR7), &mut pc);
        }
        let head = pc;
        for i in &inner {
            put(&mut w, *i, &mut pc);
        }
        put(&mut w, dbl(head), &mut pc);
        put(&mut w, gen(Op::SUBI, imm(1), R7), &mut pc);
        put(&mut w, br(Op::Bcond, 0x06, oloop), &mut pc); // BNE
        put(&mut w, br(Op::BR, 0, base), &mut pc);
    } else {
        // sub = the address after the outer loop: the two calls with their set-up (3
        // and 2 words), SUBI, BNE, BR.
        let sub = pc + 3 + 2 + 3;
        put(&mut w, gen(Op::LDI, imm(k), AR7), &mut pc);
        put(&mut w, br(Op::CALL, 0, sub), &mut pc);
        put(&mut w, gen(Op::LDI, imm(r.below(50) as u32), 12), &mut pc); // AR4: an interlock before
        put(&mut w, gen(Op::LDI, imm(n), AR7), &mut pc);
        put(&mut w, br(Op::CALL, 0, sub), &mut pc);
        put(&mut w, gen(Op::SUBI, imm(1), R7), &mut pc);
        put(&mut w, br(Op::Bcond, 0x06, oloop), &mut pc);
        put(&mut w, br(Op::BR, 0, base), &mut pc);
        assert_eq!(pc, sub);
        for i in &inner {
            put(&mut w, *i, &mut pc);
        }
        put(&mut w, dbl(sub), &mut pc);
        put(&mut w, Instr::Return { op: Op::RETScond, cond: Cond::U }, &mut pc);
    }
    w
}

fn nested_case(seed: u64) -> Case {
    let mut c = case(seed);
    let mut r = Rng(seed.wrapping_mul(0xD1B5_4A32_D192_ED03) | 1);
    let base = c.cpu.pc;
    let words = nested_program(&mut r, base);
    c.bus.0.load(base, &words);
    c.steps = 3000 + r.below(5000);
    c.irq_at = if r.below(3) == 0 { r.below(c.steps) } else { c.steps };
    c
}

#[test]
fn nested_loops_keep_their_memo_states() {
    let mut replayed = 0;
    for seed in 1..=150 {
        let (with, n) = by_run(nested_case(seed), seed);
        replayed += (n > 0) as u32;
        let mut memo_only = nested_case(seed);
        memo_only.cpu.set_loop_replay(false);
        assert_eq!(with, by_run(memo_only, seed).0, "seed {seed}: replay vs memo alone");
        let mut general = nested_case(seed);
        general.cpu.set_timing_fast_paths(false);
        assert_eq!(with, by_run(general, seed).0, "seed {seed}: replay vs general scheduler");
        assert_eq!(with, by_slices(nested_case(seed), seed), "seed {seed}: replay in cycle slices");
    }
    assert!(replayed > 50, "only {replayed} of 150 cases replayed");
}

/// The benchmark's shape (`MPYF3 ∥ ADDF3` and DB inside a DB loop, on-chip vectors):
/// once each inner address keeps its warm-up, steady and exit states, whole outer
/// passes replay, so replays start far less often than once a pass; the cycles are the
/// general scheduler's.
#[test]
fn dot_product_passes_replay_whole() {
    let mac = dot_product_step();
    let (base, passes, inner) = (0x2FF800u32, 400u32, 15u32);
    let prog = [
        gen(Op::LDI, imm(passes - 1), AR3),
        gen(Op::LDI, Src::Direct(0xFFF0), AR0),
        gen(Op::LDI, Src::Direct(0xFFF1), AR1),
        gen(Op::LDI, imm(inner), AR2),
        gen(Op::LDF, reg(R3), R2), // R3 = 0.0
        mac,
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 2, target: c40_emulator::isa::Target::Abs(base + 5) },
        Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 3, target: c40_emulator::isa::Target::Abs(base + 1) },
        br(Op::BR, 0, base + 8),
    ];
    let run = |replay: bool, fast: bool| {
        let (mut cpu, mut mem) = machine();
        load_words(&mut mem, base, &prog);
        mem.load(0x2F_FFF0, &[0x2FFC00, 0x2FFD00]);
        cpu.pc = base;
        cpu.r[DP as usize] = 0x2F;
        cpu.set_loop_replay(replay);
        cpu.set_timing_fast_paths(fast);
        let n = 1 + passes as u64 * (5 + 2 * (inner as u64 + 2)) + 20;
        cpu.run(&mut mem, n);
        assert_eq!(cpu.pc, base + 8, "the program ends at its halt loop");
        cpu
    };
    let (fast, memo, general) = (run(true, true), run(false, true), run(false, false));
    for o in [&memo, &general] {
        assert_eq!((fast.cycles, fast.r, fast.rule_cycles()), (o.cycles, o.r, o.rule_cycles()));
    }
    assert!(fast.loop_replays() < passes as u64 / 10, "{} replays in {passes} passes", fast.loop_replays());
}
