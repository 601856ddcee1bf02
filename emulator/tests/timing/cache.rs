//! The 128-word instruction cache (rules icache, icache.control): a loop in external
//! memory with wait states runs slowly on its first pass and at internal speed afterwards
//! when it fits in 128 words; CF freezes the cache, CC clears it, CE = 0 sends every
//! fetch to the bus.
use crate::common;
use c40_emulator::bus::{port_of, AccessKind, AccessTiming, Bus, BusError, FlatBus};
use c40_emulator::cpu::{Cpu, RuleId};
use c40_emulator::isa::{Instr, Op};
use common::*;

const CE: u32 = 0x800;
const CC: u32 = 0x1000;
const EXT: u32 = 0x0030_0000;

/// Flat memory; external accesses take 2 wait states.
struct Slow(FlatBus);

impl Bus for Slow {
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        self.0.read(addr)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        self.0.write(addr, value)
    }
    fn access_timing(&mut self, addr: u32, _: AccessKind) -> AccessTiming {
        let port = port_of(addr);
        AccessTiming { port, wait: if port.is_external() { 2 } else { 0 } }
    }
}

/// `LDI passes-1,RC ; RPTB end ; body × len` at EXT; returns the CPU (PC at the LDI) and
/// the bus.
fn looped(len: u32, passes: u32, st: u32) -> (Cpu, Slow) {
    let (mut cpu, mut mem) = machine();
    let mut prog = vec![gen(Op::LDI, imm(passes - 1), RC), br(Op::RPTB, 0, EXT + 1 + len)];
    for k in 0..len {
        prog.push(gen(Op::ADDI, imm(1), (k % 4) as u8));
    }
    prog.push(NOP);
    load_words(&mut mem, EXT, &prog);
    cpu.pc = EXT;
    cpu.r[ST as usize] = st;
    (cpu, Slow(mem))
}

/// Cycles of each pass of the block (from the E of one pass's last instruction to the
/// next's), the first pass measured from the RPTB.
fn pass_costs(cpu: &mut Cpu, bus: &mut Slow, len: u32, passes: u32) -> Vec<u64> {
    let end = EXT + 1 + len;
    cpu.step(bus); // LDI RC
    cpu.step(bus); // RPTB
    let mut last = cpu.cycles;
    let mut costs = Vec::new();
    while costs.len() < passes as usize {
        let o = cpu.step(bus);
        assert_eq!(o.fault(), None);
        if o.pc == end {
            costs.push(cpu.cycles - last);
            last = cpu.cycles;
        }
    }
    costs
}

#[test]
fn loop_fits_first_pass_slow_then_internal_speed() {
    let (mut cpu, mut bus) = looped(8, 5, CE);
    let c = pass_costs(&mut cpu, &mut bus, 8, 5);
    // First pass: every fetch misses, 1 + 2 cycles each.
    assert_eq!(c[0], 8 * 3);
    // Later passes: all hits, one cycle per instruction.
    assert_eq!(&c[1..], &[8, 8, 8, 8]);
    assert_eq!(cpu.icache_words(), 8 + 2 - 1 + 1); // LDI, RPTB and the block
    assert!(cpu.rule_cycles()[RuleId::FetchWait as usize] >= 8 * 2);
}

#[test]
fn cache_disabled_every_fetch_external() {
    let (mut cpu, mut bus) = looped(8, 4, 0);
    let c = pass_costs(&mut cpu, &mut bus, 8, 4);
    assert_eq!(c, vec![24, 24, 24, 24]);
    assert_eq!(cpu.icache_words(), 0);
}

#[test]
fn freeze_keeps_the_contents() {
    // Frozen from the start: nothing is ever loaded.
    let (mut cpu, mut bus) = looped(8, 3, CE | CF);
    assert_eq!(pass_costs(&mut cpu, &mut bus, 8, 3), vec![24, 24, 24]);
    assert_eq!(cpu.icache_words(), 0);
    // Warm, then frozen: the cached loop stays fast, nothing else gets in.
    let (mut cpu, mut bus) = looped(8, 6, CE);
    let c = pass_costs(&mut cpu, &mut bus, 8, 2);
    assert_eq!(c, vec![24, 8]);
    let words = cpu.icache_words();
    cpu.set_reg(ST, cpu.reg(ST) | CF); // keep RM: the block is still repeating
    let c = pass_costs_more(&mut cpu, &mut bus, 8, 3);
    assert_eq!(c, vec![8, 8, 8]);
    assert_eq!(cpu.icache_words(), words);
}

/// Continue counting passes (without the LDI/RPTB prologue).
fn pass_costs_more(cpu: &mut Cpu, bus: &mut Slow, len: u32, passes: u32) -> Vec<u64> {
    let end = EXT + 1 + len;
    let mut last = cpu.cycles;
    let mut costs = Vec::new();
    while costs.len() < passes as usize {
        let o = cpu.step(bus);
        assert!(cpu.in_rpts() || cpu.reg(ST) & 0x100 != 0, "left the block");
        if o.pc == end {
            costs.push(cpu.cycles - last);
            last = cpu.cycles;
        }
    }
    costs
}

#[test]
fn clear_empties_the_cache() {
    let (mut cpu, mut bus) = looped(8, 6, CE);
    assert_eq!(pass_costs(&mut cpu, &mut bus, 8, 2), vec![24, 8]);
    assert!(cpu.icache_words() > 0);
    // Writing CC clears every present bit; CC reads back 0.
    cpu.set_reg(ST, cpu.reg(ST) | CC); // keep RM: the block is still repeating
    assert_eq!((cpu.icache_words(), cpu.reg(ST) & CC), (0, 0));
    assert_eq!(pass_costs_more(&mut cpu, &mut bus, 8, 2), vec![24, 8]);
}

/// An instruction writing CC (OR 1000h,ST) clears the cache the same way.
#[test]
fn clear_by_instruction() {
    let (mut cpu, mut mem) = machine();
    load_words(&mut mem, EXT, &[NOP, NOP, gen(Op::OR, imm(CC), ST), NOP]);
    cpu.pc = EXT;
    cpu.r[ST as usize] = CE;
    let mut bus = Slow(mem);
    cpu.step(&mut bus);
    cpu.step(&mut bus);
    assert_eq!(cpu.icache_words(), 2);
    cpu.step(&mut bus);
    assert_eq!((cpu.icache_words(), cpu.reg(ST)), (0, CE));
}

/// A loop larger than the cache (5 segments of a sequential loop, LRU) never hits.
#[test]
fn loop_larger_than_the_cache_thrashes() {
    let len = 160;
    let (mut cpu, mut bus) = looped(len, 3, CE);
    let c = pass_costs(&mut cpu, &mut bus, len, 3);
    assert_eq!(c, vec![160 * 3, 160 * 3, 160 * 3]);
    // 4 × 32 words fit: a 120-word loop (4 segments with the prologue) is fast again.
    let len = 120;
    let (mut cpu, mut bus) = looped(len, 3, CE);
    let c = pass_costs(&mut cpu, &mut bus, len, 3);
    assert_eq!(c, vec![120 * 3, 120, 120]);
}

/// On-chip code never uses the cache.
#[test]
fn on_chip_code_is_not_cached() {
    let (mut cpu, mut mem) = machine();
    load_words(&mut mem, 0x2FFC00, &[NOP, NOP, NOP]);
    cpu.pc = 0x2FFC00;
    cpu.r[ST as usize] = CE;
    let mut bus = Slow(mem);
    for _ in 0..3 {
        cpu.step(&mut bus);
    }
    assert_eq!((cpu.icache_words(), cpu.cycles), (0, 3));
}

#[test]
fn step_and_run_agree_on_cached_loops() {
    for st in [0, CE, CE | CF] {
        let (mut a, mut bus_a) = looped(40, 7, st);
        let (mut b, mut bus_b) = looped(40, 7, st);
        for _ in 0..300 {
            a.step(&mut bus_a);
        }
        b.run(&mut bus_b, 300);
        assert_eq!((a.cycles, a.pc, a.icache_words()), (b.cycles, b.pc, b.icache_words()));
    }
    let _ = Instr::Plain { op: Op::NOP };
}
