//! Idle fast-forward on vs off: a seed-like busy loop (`while (index <= 3000)` on a global
//! the ISR changes) with a 4 kHz level interrupt on IIOF1, 10 emulated seconds. Both runs
//! must end in the same state; the wall times are printed (`cargo test --release -p
//! c40-emulator --test chip fast_forward:: -- --nocapture`).
use crate::chip_common;
use c40_emulator::chip::sched::Rate;
use c40_emulator::chip::{Stop, C40};
use c40_emulator::isa::{Ind, Op, Src};
use chip_common::*;
use std::time::Instant;

const MAIN: u32 = 0x8000_0000;
const INDEX: u16 = 0x0100; // 0x300100 with DP = 0x30
const R2: u8 = 2;
const R3: u8 = 3;

/// The machine on a board whose every external access has `waits` wait states (RDY).
fn machine_with_waits(waits: u64) -> C40<TestBoard> {
    let mut board = TestBoard::new();
    board.waits = waits;
    board.periodic = Some((Rate::new(25_000_000, 4000, 0), 1, 1));
    let mut c = chip(board, MAIN);
    let l = MAIN + 3;
    load(
        &mut c,
        MAIN,
        &[
            ldi(0x30, DP),
            ldi(0, R0),
            sti_dir(R0, INDEX),
            ldi_dir(INDEX, R1), // L
            cmpi(3000, R1),
            b(LE, l),
            ldi(0, R1),
            sti_dir(R1, INDEX),
            addi(1, R6),
            br(l),
        ],
    );
    let at_ar0 = Src::Ind(Ind { mode: 0x18, ar: 0, disp: 0 });
    load(
        &mut c,
        isr(4),
        &[
            gen(Op::PUSH, Src::Reg(ST), ST),
            gen(Op::LDI, at_ar0, R2), // read the board's status: releases IIOF1
            ldi_dir(INDEX, R3),
            addi(1, R3),
            sti_dir(R3, INDEX),
            addi(1, R5),
            gen(Op::POP, Src::Reg(ST), ST),
            reti(),
        ],
    );
    c.cpu.r[AR0 as usize] = ACK_ADDR;
    c.cpu.r[ST as usize] = GIE;
    c.cpu.r[IIF as usize] = 0xB0;
    c
}

struct Outcome {
    cycles: u64,
    instructions: u64,
    regs: [u32; 32],
    index: u32,
    acks: u64,
}

fn run(ff: bool, cycles: u64) -> (Outcome, f64, c40_emulator::chip::FastForwardStats) {
    run_waits(ff, cycles, 0)
}

fn run_waits(ff: bool, cycles: u64, waits: u64) -> (Outcome, f64, c40_emulator::chip::FastForwardStats) {
    let mut c = machine_with_waits(waits);
    c.fast_forward = ff;
    let t = Instant::now();
    assert_eq!(c.run_until(cycles), Stop::Limit);
    let wall = t.elapsed().as_secs_f64();
    let o = Outcome {
        cycles: c.cycles(),
        instructions: c.cpu.instructions,
        regs: c.cpu.r,
        index: c.peek(0x300100).unwrap(),
        acks: c.board().acks,
    };
    (o, wall, c.ff_stats)
}

fn same(a: &Outcome, b: &Outcome) {
    assert_eq!(a.cycles, b.cycles);
    assert_eq!(a.instructions, b.instructions);
    assert_eq!(a.regs, b.regs);
    assert_eq!(a.index, b.index);
    assert_eq!(a.acks, b.acks);
}

#[test]
fn fast_forward_on_and_off_agree_over_ten_seconds() {
    let ten_s = 250_000_000;
    let (on, t_on, st) = run(true, ten_s);
    let (off, t_off, _) = run(false, ten_s);
    println!(
        "fast-forward on: {t_on:.3} s wall, off: {t_off:.3} s wall ({} emulated cycles = 10 s; {} jumps skipped {} cycles)",
        on.cycles, st.jumps, st.cycles_skipped
    );
    same(&on, &off);
    // 4 kHz for 10 s: the interrupt at exactly 10 s is still pending
    assert_eq!(on.regs[R5 as usize], 40_000 - 1);
    assert_eq!(on.regs[R6 as usize], (40_000 - 1) / 3001);
    assert!(st.cycles_skipped > ten_s / 2, "{st:?}");
}

#[test]
fn same_program_twice_gives_the_same_result() {
    let (a, _, _) = run(true, 30_000_000);
    let (b, _, _) = run(true, 30_000_000);
    same(&a, &b);
    // and the unforwarded run over a shorter span, against partial spans
    let (c, _, _) = run(false, 3_000_001);
    let (d, _, _) = run(true, 3_000_001);
    same(&c, &d);
}

#[test]
fn fast_forward_agrees_with_wait_states() {
    // Every fetch and data access 1 + 2 cycles (the pipeline places the waits): 0.4
    // emulated seconds, fast-forward on and off identical.
    let span = 10_000_000;
    let (on, _, st) = run_waits(true, span, 2);
    let (off, _, _) = run_waits(false, span, 2);
    same(&on, &off);
    assert_eq!(on.regs[R5 as usize], 1600 - 1, "4 kHz for 0.4 s");
    println!("with wait states: {st:?}");
}

/// Random programs on the chip, run in one long `run_until` (the CPU runs up to each
/// event), in one step per slice, in short random slices, and with fast-forward off: the
/// same cycles, registers, memory, ISR statistics and board traffic. Each program is an
/// outer loop reloading its pointers around an inner DB loop of random instructions
/// (on-chip and external operands, parallel multiply-adds, RPTS, timer-counter reads on
/// the peripheral bus, DIE/IIE writes (IIE with and without comm-port enables), IACK),
/// with timer 0 interrupting at a random period and the board's 4 kHz IIOF1 source, both
/// with ISRs of their own; with the timing model's path replay off, and with the program
/// in plain RAM (the paths then go on across slices, and across interrupt entries and
/// returns).
#[test]
fn random_programs_give_the_same_run_in_any_slicing() {
    let mut resumed = 0;
    for seed in 1..=40u64 {
        let mut r = Rng::new(seed);
        let m = random_machine(&mut r, false);
        let run = |cap: Option<u64>, ff: bool, replay: bool| {
            let mut c = m.chip(ff, cap);
            c.cpu.set_loop_replay(replay);
            let stop = c.run_until(400_000);
            end_state(&c, stop)
        };
        let long = run(None, true, true);
        assert!(long.7 .0.taken > 10 && long.7 .1.taken > 10, "seed {seed}: {:?}", long.7);
        assert_eq!(run(Some(1), true, true), long, "seed {seed}: one step per slice");
        assert_eq!(run(Some(2 + r.below(40)), true, true), long, "seed {seed}: short slices");
        assert_eq!(run(None, false, true), long, "seed {seed}: fast-forward off");
        assert_eq!(run(None, true, false), long, "seed {seed}: path replay off");
        assert_eq!(run(Some(1), true, false), long, "seed {seed}: path replay off, one step per slice");
        // The program in plain RAM: the timing model's paths go on across slices.
        let plain = |cap: Option<u64>, replay: bool| {
            let mut c = m.chip_plain(true, cap);
            c.cpu.set_loop_replay(replay);
            let stop = c.run_until(400_000);
            (end_state(&c, stop), c.cpu.replays_resumed())
        };
        let (p, n) = plain(None, true);
        resumed += n;
        assert_eq!(p, long, "seed {seed}: plain RAM");
        assert_eq!(plain(Some(1), true).0, long, "seed {seed}: plain RAM, one step per slice");
        assert_eq!(plain(Some(2 + r.below(40)), true).0, long, "seed {seed}: plain RAM, short slices");
        assert_eq!(plain(None, false).0, long, "seed {seed}: plain RAM, path replay off");
    }
    assert!(resumed > 100, "replays went on across slices {resumed} times");
}

/// As [`random_programs_give_the_same_run_in_any_slicing`], with GMCR writes among the
/// random instructions: each adds 1 to STRB0's WTCNT (SWW 01, the internal count only),
/// so the wait states of the program's own fetches from the global bus change in the
/// middle of a run, and the timing model's reuse of a page's fetch answer within one
/// execute-loop call (`Pipe::fetch_answer`) must end at the peripheral-bus write; with
/// the program in plain RAM (answers kept across slices), the recorded paths must end
/// at the new timing epoch too. With the path replay off: the same.
#[test]
fn random_programs_with_gmcr_writes_give_the_same_run_in_any_slicing() {
    let mut written = 0;
    for seed in 1..=20u64 {
        let mut r = Rng::new(seed);
        let m = random_machine(&mut r, true);
        let run = |cap: Option<u64>, fast: bool, replay: bool| {
            let mut c = m.chip(true, cap);
            c.cpu.set_timing_fast_paths(fast);
            c.cpu.set_loop_replay(replay);
            let stop = c.run_until(200_000);
            (end_state(&c, stop), c.peek(0x0010_0000))
        };
        let long = run(None, true, true);
        written += (long.1 != Some(0)) as u32;
        assert_eq!(run(Some(1), true, true), long, "seed {seed}: one step per slice");
        assert_eq!(run(Some(2 + r.below(40)), true, true), long, "seed {seed}: short slices");
        assert_eq!(run(None, false, true), long, "seed {seed}: the timing model's fast paths off");
        assert_eq!(run(None, true, false), long, "seed {seed}: path replay off");
        // The program in plain RAM: paths go on across slices, and every GMCR write
        // (a new timing epoch) ends them.
        let plain = |cap: Option<u64>, fast: bool, replay: bool| {
            let mut c = m.chip_plain(true, cap);
            c.cpu.set_timing_fast_paths(fast);
            c.cpu.set_loop_replay(replay);
            let stop = c.run_until(200_000);
            ((end_state(&c, stop), c.peek(0x0010_0000)), c.cpu.replays_resumed())
        };
        assert_eq!(plain(None, true, true).0, long, "seed {seed}: plain RAM");
        assert_eq!(plain(Some(1), true, true).0, long, "seed {seed}: plain RAM, one step per slice");
        assert_eq!(plain(Some(2 + r.below(40)), true, true).0, long, "seed {seed}: plain RAM, short slices");
        assert_eq!(plain(None, true, false).0, long, "seed {seed}: plain RAM, path replay off");
        assert_eq!(plain(Some(1), false, false).0, long, "seed {seed}: plain RAM, fast paths off, one step per slice");
    }
    assert_eq!(written, 20, "every program writes GMCR");
}

struct Rng(u64);
impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n
    }
}

/// A random program of [`random_programs_give_the_same_run_in_any_slicing`].
struct Machine {
    prog: Vec<c40_emulator::isa::Instr>,
    period: u32,
}

const BASE: u32 = 0x8000_0000;

/// `gmcr`: a 14th kind of random instruction and one at the end of the loop body, a
/// GMCR write from AR4, register 12 (see
/// [`random_programs_with_gmcr_writes_give_the_same_run_in_any_slicing`]).
fn random_machine(r: &mut Rng, gmcr: bool) -> Machine {
    use c40_emulator::isa::{Cond, Ind, Instr, PSrc, Target};
    let ind = |mode: u8, ar: u8| Ind { mode, ar, disp: if matches!(mode, 0 | 4 | 5) { 1 } else { 0 } };
    let body = |r: &mut Rng| -> Vec<Instr> {
        let ar = r.below(3) as u8;
        let d = r.below(5) as u8;
        match r.below(13 + gmcr as u64) {
            0 => vec![addi(r.below(99) as u32, d)],
            1 => vec![gen(Op::LDI, Src::Ind(ind([4, 5, 0x18][r.below(3) as usize], ar)), d)],
            2 => vec![Instr::Store { op: Op::STI, src: d, dst: Src::Ind(ind(4, ar)) }],
            3 | 4 => vec![Instr::ParMpy {
                op: Op::MPYF3,
                add_op: Op::ADDF3,
                ma: PSrc::Ind(ind(4, ar)),
                mb: PSrc::Ind(ind(4, r.below(3) as u8)),
                aa: PSrc::Reg(0),
                ab: PSrc::Reg(2),
                d1: 0,
                d2: 2,
            }],
            5 => vec![gen(Op::RPTS, Src::Imm(r.below(5) as u32), 0x1B), addi(1, d)],
            6 => vec![gen(Op::LDI, Src::Direct(0x0024), d)], // timer 0 counter (DP 0x10)
            7 => vec![gen(Op::OR, Src::Imm(0), DIE)],          // a flag write that changes nothing
            // ETINT0 (kept), alone or with ICFULL0|ICRDY0: port 0 has no link, its input
            // stays empty, so the chip reads the comm levels and none rises
            8 => vec![gen(Op::LDI, Src::Imm([1, 7][r.below(2) as usize]), IIE)],
            9 => vec![gen(Op::IACK, Src::Ind(ind(0x18, ar)), 0)],
            10 => vec![gen(Op::PUSH, Src::Reg(d), d), gen(Op::POP, Src::Reg(4), 4)],
            13 => vec![addi(0x100, 12), Instr::Store { op: Op::STI, src: 12, dst: Src::Direct(0x0000) }],
            _ => vec![gen(Op::CMPI, Src::Imm(r.below(3) as u32), d)],
        }
    };
    let mut prog = vec![ldi(0x10, DP)];
    if gmcr {
        // GMCR 0x1E000050: STRB0 everywhere (STRB ACTIVE 30), SWW 01 on both strobes,
        // WTCNT 0 (chip::memif's layout)
        prog.push(gen(Op::LDHI, Src::Imm(0x1E00_0000), 12)); // AR4
        prog.push(or(0x0050, 12));
    }
    for (ar, p) in [(AR0, 0x2FF900u32), (9, 0x0030_0200), (10, 0x8000_4000)] {
        prog.push(gen(Op::LDHI, Src::Imm(p & 0xFFFF_0000), ar));
        prog.push(or(p & 0xFFFF, ar));
    }
    prog.push(ldi(2 + r.below(30) as u32, 15));
    let head = BASE + prog.len() as u32;
    for _ in 0..1 + r.below(8) {
        prog.extend(body(r));
    }
    if gmcr {
        // at least one GMCR write a pass
        prog.extend([addi(0x100, 12), Instr::Store { op: Op::STI, src: 12, dst: Src::Direct(0x0000) }]);
    }
    prog.push(Instr::DecBranch { op: Op::DBcond, cond: Cond::U, ar: 7, target: Target::Abs(head) });
    prog.push(br(BASE));
    Machine { prog, period: 50 + r.below(2000) as u32 }
}

impl Machine {
    fn chip(&self, ff: bool, cap: Option<u64>) -> C40<TestBoard> {
        self.chip_on(TestBoard::new(), ff, cap)
    }

    /// [`Machine::chip`] with the program's global-bus range (code, data, ISRs) in a
    /// plain bank, whose timing answers the chip keeps across runs: the timing model
    /// keeps its fetch answers and recorded paths from one slice to the next (until a
    /// GMCR write gives a new timing epoch).
    fn chip_plain(&self, ff: bool, cap: Option<u64>) -> C40<TestBoard> {
        let mut board = TestBoard::new();
        board.plain_bank = Some((BASE, 0x8000));
        self.chip_on(board, ff, cap)
    }

    fn chip_on(&self, mut board: TestBoard, ff: bool, cap: Option<u64>) -> C40<TestBoard> {
        use c40_emulator::bus::Bus;
        use c40_emulator::isa::Ind;
        board.periodic = Some((Rate::new(25_000_000, 4000, 0), 1, 1));
        let mut c = chip(board, BASE);
        load(&mut c, BASE, &self.prog);
        load(&mut c, isr(2), &[addi(1, R6), gen(Op::PUSH, Src::Reg(R6), R6), gen(Op::POP, Src::Reg(R5), R5), reti()]);
        let at_ack = Src::Ind(Ind { mode: 0x18, ar: 3, disp: 0 });
        load(&mut c, isr(4), &[gen(Op::LDI, at_ack, 7), addi(1, 6), reti()]);
        c.cpu.r[11] = ACK_ADDR; // AR3
        c.cpu.r[ST as usize] = GIE;
        c.cpu.r[IIE as usize] = 1;
        c.cpu.r[IIF as usize] = 0xB0;
        c.sys.write(0x100028, self.period).unwrap();
        c.sys.write(0x100020, 0x2C1).unwrap();
        c.fast_forward = ff;
        c.set_slice_cap(cap);
        c
    }
}

type EndState = (String, u64, u64, [u32; 32], [i8; 32], u32, u64, (c40_emulator::chip::IsrStats, c40_emulator::chip::IsrStats), u64);

fn end_state(c: &C40<TestBoard>, stop: Stop) -> EndState {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for a in (0x2FF800..0x30_0000).chain(0x30_0000..0x30_0800).chain(0x8000_3C00..0x8000_4800) {
        h = (h ^ c.peek(a).unwrap_or(0) as u64).wrapping_mul(0x100_0000_01b3);
    }
    let isrs = (*c.isr_stats(2), *c.isr_stats(4));
    (format!("{stop:?}"), c.cycles(), c.cpu.instructions, c.cpu.r, c.cpu.exp, c.cpu.pc, h, isrs, c.board().acks)
}

/// The debugger's stops (`chip::debug`): breakpoints, watchpoints, interrupt and overrun
/// breaks stop on the cycle a stepped run reaches them, with fast-forward on or off, and a
/// run continued from each stop ends as the run that never stopped.
mod debug_stops {
    use super::*;
    use c40_emulator::chip::WatchKind;

    type Seen = Vec<(String, u32, u64)>;

    /// Run to `end` on `c`, continuing from every debugger stop (after `max` stops, with
    /// them all removed): the stops (kind, PC, cycle) and `state` of the end.
    fn run_stops<S>(mut c: C40<TestBoard>, end: u64, max: usize, state: impl Fn(&C40<TestBoard>, Stop) -> S) -> (Seen, S) {
        let mut seen = Vec::new();
        loop {
            let s = c.run_until(end);
            let what = match s {
                Stop::Break { pc } => ("break".to_string(), pc),
                Stop::Watch { hit, pc } => (format!("watch {:08x} {} {}", hit.addr, hit.write, hit.value), pc),
                Stop::Interrupt { vector, pc } => (format!("interrupt {vector}"), pc),
                Stop::Overrun { vector, asserted, pc } => (format!("overrun {vector} {asserted}"), pc),
                other => return (seen, state(&c, other)),
            };
            assert_eq!(what.1, c.cpu.pc, "{s:?}: the PC the stop names is the next instruction's");
            seen.push((what.0, what.1, c.cycles()));
            if seen.len() == max {
                for a in c.breakpoints().to_vec() {
                    c.remove_breakpoint(a);
                }
                for (a, _) in c.watchpoints().to_vec() {
                    c.remove_watchpoint(a);
                }
                for v in 0..64 {
                    c.set_break_on_interrupt(v, false);
                }
                c.set_break_on_overrun(None);
            }
        }
    }

    /// The idle-loop machine of this file with `setup` applied, fast-forward on and off,
    /// over 30 ms: the same stops, and the end state of the run without any.
    fn both(setup: impl Fn(&mut C40<TestBoard>), max: usize) -> Seen {
        let end = 750_000;
        let plain = {
            let mut c = machine_with_waits(0);
            let s = c.run_until(end);
            end_state_idle(&c, s)
        };
        let mut out = Vec::new();
        for ff in [true, false] {
            let mut c = machine_with_waits(0);
            c.fast_forward = ff;
            setup(&mut c);
            let (seen, state) = run_stops(c, end, max, end_state_idle);
            assert_eq!(state, plain, "ff {ff}: continued from every stop, the run ends as the one without stops");
            out.push(seen);
        }
        assert_eq!(out[0], out[1], "fast-forward on and off stop on the same cycles");
        out.remove(0)
    }

    type IdleState = (String, u64, u64, [u32; 32], u32, u32, u64);

    fn end_state_idle(c: &C40<TestBoard>, s: Stop) -> IdleState {
        (format!("{s:?}"), c.cycles(), c.cpu.instructions, c.cpu.r, c.cpu.pc, c.peek(0x300100).unwrap(), c.board().acks)
    }

    const PERIOD: u64 = 25_000_000 / 4000;

    #[test]
    fn a_breakpoint_in_the_isr_is_hit_once_per_interrupt_across_fast_forwarded_idling() {
        let seen = both(|c| c.add_breakpoint(isr(4)), 40);
        assert_eq!(seen.len(), 40);
        assert!(seen.iter().all(|(k, pc, _)| k == "break" && *pc == isr(4)));
        // one sample period apart, up to the latency's jitter (the request lands anywhere
        // in the idle loop's pass, whose length bounds the jitter)
        for w in seen.windows(2) {
            let d = w[1].2 as i64 - w[0].2 as i64;
            assert!((d - PERIOD as i64).abs() <= 12, "{d}");
        }
        // the ISR breakpoint does not keep the idle loop from being fast-forwarded
        let mut c = machine_with_waits(0);
        c.add_breakpoint(isr(4));
        for _ in 0..40 {
            assert!(matches!(c.run_until(750_000), Stop::Break { .. }));
        }
        assert!(c.ff_stats.cycles_skipped > 40 * PERIOD / 2, "{:?}", c.ff_stats);
    }

    #[test]
    fn a_breakpoint_at_any_address_of_the_idle_loop_stops_every_pass_on_the_stepped_cycle() {
        // the idle pass of `machine_with_waits`: L = MAIN + 3 (load index), compare,
        // `BLE L`; MAIN + 6 runs only once index passes 3000
        for a in MAIN + 3..=MAIN + 5 {
            let seen = both(|c| c.add_breakpoint(a), 60);
            assert_eq!(seen.len(), 60, "0x{a:08x}");
            assert!(seen.iter().all(|(_, pc, _)| *pc == a));
            assert!(seen.windows(2).all(|w| w[1].2 > w[0].2), "time goes on between two hits");
        }
        assert!(both(|c| c.add_breakpoint(MAIN + 6), 60).is_empty(), "never reached: never stops");
    }

    #[test]
    fn watchpoints_stop_after_the_access() {
        // the ISR writes index (+1); the idle loop reads it every pass
        let seen = both(|c| c.add_watchpoint(0x300100, WatchKind::Write), 30);
        assert_eq!(seen.len(), 30);
        for (k, (what, pc, _)) in seen.iter().enumerate() {
            // write k+1 (the main loop wrote 0 first)
            let want = if k == 0 { "watch 00300100 true 0".to_string() } else { format!("watch 00300100 true {k}") };
            assert_eq!(what, &want);
            assert!(*pc == MAIN + 3 || *pc == isr(4) + 5, "stopped right after the store: {pc:08x}");
        }
        let reads = both(|c| c.add_watchpoint(0x300100, WatchKind::Read), 50);
        assert!(reads.iter().all(|(w, ..)| w.starts_with("watch 00300100 false")));
        assert_eq!(reads.len(), 50);
    }

    #[test]
    fn interrupt_and_overrun_breaks() {
        let seen = both(|c| c.set_break_on_interrupt(4, true), 1000);
        // 4 kHz over 30 ms: 120 requests, the one at exactly 30 ms not taken
        assert_eq!(seen.len(), 119);
        assert!(seen.iter().all(|(k, pc, _)| k == "interrupt 4" && *pc == isr(4)));
        // the ISR's response (request to RETI) is > 5 cycles: every invocation overruns 5
        let seen = both(|c| c.set_break_on_overrun(Some(5)), 1000);
        assert_eq!(seen.len(), 119);
        for (k, _, cycle) in &seen {
            let asserted: u64 = k.rsplit(' ').next().unwrap().parse().unwrap();
            assert!(k.starts_with("overrun 4 "));
            assert!(*cycle + 3 >= asserted + 5 && *cycle < asserted + 5 + 8, "{k} at {cycle}");
        }
        // nothing overruns a full period
        assert!(both(|c| c.set_break_on_overrun(Some(PERIOD)), 1000).is_empty());
    }

    /// Random programs (timer and IIOF1 interrupts, RPTS, delayed branches, comm-port
    /// reads): with breakpoints at random addresses, a watchpoint and an interrupt break,
    /// each continued, the run ends as the unstopped one — in long slices and one step per
    /// slice, fast-forward on and off, with the same stops.
    #[test]
    fn random_programs_continued_from_every_stop_end_as_unstopped_runs() {
        let mut kinds = std::collections::BTreeSet::new();
        for seed in 1..=24u64 {
            let mut r = Rng::new(seed);
            let m = random_machine(&mut r, false);
            let unstopped = {
                let mut c = m.chip(true, None);
                let s = c.run_until(400_000);
                end_state(&c, s)
            };
            let bps: Vec<u32> = (0..3).map(|_| BASE + r.below(m.prog.len() as u64) as u32).chain([isr(2) + 1]).collect();
            let watch = 0x2FF900 + r.below(8) as u32;
            let mut runs = Vec::new();
            for (ff, cap) in [(true, None), (false, None), (true, Some(1))] {
                let mut c = m.chip(ff, cap);
                for &a in &bps {
                    c.add_breakpoint(a);
                }
                c.add_watchpoint(watch, WatchKind::ReadWrite);
                c.set_break_on_interrupt(4, true);
                let (seen, state) = run_stops(c, 400_000, 400, end_state);
                assert_eq!(state, unstopped, "seed {seed} ff {ff} cap {cap:?}");
                runs.push(seen);
            }
            assert!(!runs[0].is_empty(), "seed {seed}: some stop");
            kinds.extend(runs[0].iter().map(|(k, ..)| k.split(' ').next().unwrap().to_string()));
            assert_eq!(runs[0], runs[1], "seed {seed}: fast-forward off");
            assert_eq!(runs[0], runs[2], "seed {seed}: one step per slice");
        }
        assert_eq!(kinds.into_iter().collect::<Vec<_>>(), ["break", "interrupt", "watch"], "every kind of stop was met");
    }
}

/// What [`replayed_steps_meet_changes_between_slices`] does between two stretches of a run.
#[derive(Clone, Copy, Debug)]
enum Change {
    Break(u32),
    Unbreak(u32),
    Watch(u32),
    Unwatch(u32),
    /// Overwrite the word at the address with `ADDI 1, R5` (the old word comes back at
    /// the next `Restore`).
    Overwrite(u32),
    Restore,
    ToggleCe,
}

/// The replayed step (`cpu/replay_step.rs`) on the chip: random programs in a plain bank,
/// whose recorded paths go on across slices, run in stretches of random length; between
/// two stretches a breakpoint or watchpoint is set or removed, a word of the loop body is
/// overwritten (and later restored) while a replay of it may be in progress, or ST.CE is
/// toggled. In long slices and one step per slice, with the path replay on and off: the
/// same stops on the same cycles and the same end state.
#[test]
fn replayed_steps_meet_changes_between_slices() {
    use c40_emulator::chip::WatchKind;
    use c40_emulator::isa::{Instr, Target};
    let (mut replayed, mut resumed, mut stops) = (0, 0, 0);
    for seed in 1..=16u64 {
        let mut r = Rng::new(seed ^ 0x7E57);
        let m = random_machine(&mut r, false);
        let n = m.prog.len();
        let Instr::DecBranch { target: Target::Abs(head), .. } = m.prog[n - 2] else { panic!("the loop ends with DB") };
        // The loop body's words but its stack pair (a PUSH without its POP would run
        // the stack into the ISRs).
        let body: Vec<u32> = (head..BASE + n as u32 - 2)
            .filter(|&a| !matches!(m.prog[(a - BASE) as usize], Instr::Gen { op: Op::PUSH | Op::POP, .. }))
            .collect();
        let mut plan = Vec::new();
        let mut at = 0u64;
        for _ in 0..14 {
            at += 2_000 + r.below(30_000);
            let pc = BASE + r.below(n as u64) as u32;
            let change = match r.below(7) {
                0 => Change::Break(pc),
                1 => Change::Unbreak(pc),
                2 => Change::Watch(0x2FF900 + r.below(8) as u32),
                3 => Change::Unwatch(0x2FF900 + r.below(8) as u32),
                4 if !body.is_empty() => Change::Overwrite(body[r.below(body.len() as u64) as usize]),
                4 | 5 => Change::Restore,
                _ => Change::ToggleCe,
            };
            plan.push((at, change));
        }
        let end = at + 20_000;
        let run = |cap: Option<u64>, replay: bool| {
            let mut c = m.chip_plain(true, cap);
            c.cpu.set_loop_replay(replay);
            let mut seen = Vec::new();
            let mut saved: Option<(u32, u32)> = None;
            let go = |c: &mut C40<TestBoard>, to: u64, seen: &mut Vec<String>| loop {
                match c.run_until(to) {
                    s @ (Stop::Break { .. } | Stop::Watch { .. }) => seen.push(format!("{s:?} at {}", c.cycles())),
                    s => return s,
                }
            };
            for &(to, change) in &plan {
                let s = go(&mut c, to, &mut seen);
                assert_eq!(s, Stop::Limit, "seed {seed}");
                match change {
                    Change::Break(a) => c.add_breakpoint(a),
                    Change::Unbreak(a) => {
                        c.remove_breakpoint(a);
                    }
                    Change::Watch(a) => c.add_watchpoint(a, WatchKind::ReadWrite),
                    Change::Unwatch(a) => {
                        c.remove_watchpoint(a);
                    }
                    Change::Overwrite(a) if saved.is_none() => {
                        saved = Some((a, c.peek(a).unwrap()));
                        load(&mut c, a, &[addi(1, R5)]);
                    }
                    Change::Overwrite(_) => {}
                    Change::Restore => {
                        if let Some((a, w)) = saved.take() {
                            assert!(c.poke(a, w));
                        }
                    }
                    Change::ToggleCe => c.cpu.r[ST as usize] ^= 0x800,
                }
            }
            let s = go(&mut c, end, &mut seen);
            (seen, end_state(&c, s), c.cpu.loop_replays(), c.cpu.replays_resumed())
        };
        let long = run(None, true);
        stops += long.0.len();
        replayed += (long.2 > 0) as u32;
        resumed += long.3;
        let off = run(None, false);
        assert_eq!((&off.0, &off.1), (&long.0, &long.1), "seed {seed}: path replay off");
        let one = run(Some(1), true);
        assert_eq!((&one.0, &one.1), (&long.0, &long.1), "seed {seed}: one step per slice");
        let short = run(Some(2 + r.below(40)), true);
        assert_eq!((&short.0, &short.1), (&long.0, &long.1), "seed {seed}: short slices");
    }
    assert!(stops > 50, "only {stops} debugger stops");
    assert!(replayed >= 12, "only {replayed} of 16 programs replayed paths");
    assert!(resumed > 100, "replays went on across slices {resumed} times");
}

/// A breakpoint set (and removed) between two slices while the loop it is in is being
/// replayed (`cpu/replay_step.rs`: the replayed step reads no decode-cache entry, so it
/// must see the breakpoint some other way). The loop `L: ADDI 1,R0; ADDI 1,R1; BR L` runs
/// from on-chip RAM with nothing else going on: ADDI takes one cycle, the standard
/// branch BR four (the pipeline drained; C3x guide p. 13-79 Bcond "Cycles 4" and p. 7-9,
/// as `../shared/reference/c4x-timing-and-peripherals.md` sets out for the C4x), so a
/// pass is 6 cycles, and the stop before `ADDI 1,R1` with R1 = n
/// passes done comes 6·n cycles after the one with R1 = 0 (the stop before `L` one cycle
/// earlier still); a run stops at the first arrival at a breakpoint, so within one pass
/// of where it resumed.
#[test]
fn a_breakpoint_set_inside_a_replayed_loop_stops_on_the_cycle_of_the_loop_arithmetic() {
    const L: u32 = 0x2FFA00;
    const PASS: u64 = 1 + 1 + 4;
    let machine = || {
        let mut c = chip(TestBoard::new(), L);
        c.fast_forward = false;
        load(&mut c, L, &[addi(1, R0), addi(1, R1), br(L)]);
        c
    };
    // The stop with R1 = 0: the breakpoint is there from the start, before any replay.
    let mut c = machine();
    c.add_breakpoint(L + 1);
    assert_eq!(c.run_until(1_000), Stop::Break { pc: L + 1 });
    assert_eq!((c.cpu.r[R0 as usize], c.cpu.r[R1 as usize]), (1, 0));
    let t0 = c.cycles();
    assert_eq!(c.cpu.loop_replays(), 0, "the first pass is no replay");

    let mut c = machine();
    assert_eq!(c.run_until(30_000), Stop::Limit);
    assert_eq!(c.run_until(31_000), Stop::Limit);
    assert!(c.cpu.loop_replays() > 0 && c.cpu.replays_resumed() > 0, "the loop is replayed across slices");
    let resume = c.cycles();
    c.add_breakpoint(L + 1);
    let mut last = None;
    for _ in 0..5 {
        assert_eq!(c.run_until(40_000), Stop::Break { pc: L + 1 });
        assert_eq!(c.cpu.pc, L + 1);
        let n = c.cpu.r[R1 as usize] as u64;
        assert_eq!(c.cpu.r[R0 as usize] as u64, n + 1, "stopped between the two ADDIs");
        assert_eq!(c.cycles(), t0 + PASS * n, "{n} passes after the first stop");
        match last {
            None => assert!((resume..resume + PASS).contains(&c.cycles()), "the first arrival after the breakpoint stops"),
            Some(m) => assert_eq!(n, m + 1, "every pass stops"),
        }
        last = Some(n);
    }
    // Removed: the loop runs on without stopping (and is replayed again).
    assert!(c.remove_breakpoint(L + 1));
    let (replays, resumed) = (c.cpu.loop_replays(), c.cpu.replays_resumed());
    assert_eq!(c.run_until(60_000), Stop::Limit);
    assert_eq!(c.run_until(61_000), Stop::Limit);
    assert!(c.cpu.loop_replays() > replays || c.cpu.replays_resumed() > resumed, "replayed again");
    // Another address of the loop, now: the branch target.
    let resume = c.cycles();
    c.add_breakpoint(L);
    assert_eq!(c.run_until(70_000), Stop::Break { pc: L });
    let n = c.cpu.r[R1 as usize] as u64;
    assert_eq!(c.cpu.r[R0 as usize] as u64, n, "stopped before the pass's first ADDI");
    assert_eq!(c.cycles(), t0 + PASS * n - 1, "one ADDI before the stop of the same pass at L + 1");
    // (Here the slice ended with L next: a breakpoint at PC stops before its fetch, at
    // once, `chip::debug`.)
    assert!((resume..resume + PASS).contains(&c.cycles()), "stop at {} after resuming at {resume}", c.cycles());
}
