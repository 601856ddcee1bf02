//! Robustness: executing arbitrary words / arbitrary pre-decoded instructions from
//! arbitrary register state never panics; faults leave PC on the faulting instruction;
//! `step` and `run` agree.
use c40_emulator::bus::{Bus, BusError};
use c40_emulator::cpu::{Cpu, Fault, StepEvent, StopReason};
use c40_emulator::float::F40;
use c40_emulator::isa::{Cond, Ind, Instr, Op, PSrc, Src, Target, TABLE};

/// xorshift64*: deterministic, seeded.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn u32(&mut self) -> u32 {
        (self.next() >> 32) as u32
    }
    fn below(&mut self, n: u32) -> u32 {
        ((self.next() >> 33) % n as u64) as u32
    }
}

/// A bus with no storage: the program word sits at `pc` (and the next few words are
/// random instructions), data reads return a hash of the address, writes are dropped,
/// and one address region refuses every access.
#[derive(Clone)]
struct FuzzBus {
    pc: u32,
    words: [u32; 8],
}
impl FuzzBus {
    fn bad(addr: u32) -> bool {
        addr >> 28 == 0xE
    }
}
impl Bus for FuzzBus {
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        if Self::bad(addr) {
            return Err(BusError::UnmappedRead { addr });
        }
        let k = addr.wrapping_sub(self.pc);
        if k < 8 {
            return Ok(self.words[k as usize]);
        }
        Ok(addr.wrapping_mul(0x9E37_79B9).rotate_left(7))
    }
    fn write(&mut self, addr: u32, _: u32) -> Result<(), BusError> {
        if Self::bad(addr) {
            return Err(BusError::UnmappedWrite { addr });
        }
        Ok(())
    }
}

/// Registers' bits 31-0: small values, values around 0x80000000 and any.
fn random_words(cpu: &mut Cpu, rng: &mut Rng) {
    for r in cpu.r.iter_mut() {
        *r = match rng.below(4) {
            0 => rng.below(16),
            1 => 0x8000_0000u32.wrapping_add(rng.below(3)).wrapping_sub(1),
            _ => rng.u32(),
        };
    }
}

fn randomize(cpu: &mut Cpu, rng: &mut Rng) {
    cpu.reset();
    random_words(cpu, rng);
    for e in cpu.exp.iter_mut() {
        *e = rng.u32() as i8;
    }
    cpu.ivtp = rng.u32();
    cpu.tvtp = rng.u32();
    cpu.pc = rng.u32();
    if rng.below(4) == 0 {
        cpu.raise_interrupt(rng.below(64) as u8);
    }
}

fn same_state(a: &Cpu, b: &Cpu) -> bool {
    a.r == b.r && a.exp == b.exp && a.pc == b.pc && a.ivtp == b.ivtp && a.tvtp == b.tvtp
        && a.cycles == b.cycles && a.instructions == b.instructions
}

#[test]
fn random_words_never_panic() {
    let mut rng = Rng(0x0C40_C40C_40C4_0C40);
    let n = if cfg!(debug_assertions) { 100_000 } else { 1_000_000 };
    let (mut faults, mut illegal) = (0u32, 0u32);
    let mut cpu = Cpu::new();
    let mut twin = Cpu::new();
    for k in 0..n {
        randomize(&mut cpu, &mut rng);
        let mut bus = FuzzBus { pc: cpu.pc, words: [0; 8] };
        for w in bus.words.iter_mut() {
            *w = rng.u32();
        }
        let pc0 = cpu.pc;
        // step vs run(1) on identical copies (every 8th word: cloning costs).
        let check = k % 8 == 0;
        if check {
            twin.clone_from(&cpu);
        }
        let mut twin_bus = bus.clone();
        let o = cpu.step(&mut bus);
        let stop = if check { twin.run(&mut twin_bus, 1) } else { StopReason::Limit };
        match o.event {
            StepEvent::Fault(f) => {
                faults += 1;
                if matches!(f, Fault::Illegal { .. }) {
                    illegal += 1;
                }
                assert_eq!(cpu.pc, pc0, "a fault leaves PC on the instruction: {f}");
                if check {
                    assert_eq!(stop, StopReason::Fault(f));
                }
            }
            _ => {
                if check {
                    assert!(same_state(&cpu, &twin), "step and run(1) differ for {:08x}", o.word);
                }
            }
        }
        // A few more steps from wherever it went (delay slots, RPTS, interrupts…).
        for _ in 0..3 {
            bus.pc = cpu.pc;
            let o = cpu.step(&mut bus);
            if o.fault().is_some() {
                break;
            }
        }
    }
    // Most random words are illegal or fault; many execute. Both paths were exercised.
    assert!(illegal > 0 && faults < n);
}

fn any_op(rng: &mut Rng) -> Op {
    TABLE[rng.below(TABLE.len() as u32) as usize].op
}

fn any_ind(rng: &mut Rng) -> Ind {
    Ind { mode: rng.below(32) as u8, ar: rng.below(8) as u8, disp: rng.u32() as u8 }
}

fn any_src(rng: &mut Rng) -> Src {
    match rng.below(5) {
        0 => Src::Reg(rng.below(32) as u8),
        1 => Src::Direct(rng.u32() as u16),
        2 => Src::Ind(any_ind(rng)),
        3 => Src::Imm(rng.u32()),
        _ => Src::FImm(F40 { exp: rng.u32() as i8, man: rng.u32() }),
    }
}

fn any_psrc(rng: &mut Rng) -> PSrc {
    if rng.below(2) == 0 {
        PSrc::Reg(rng.below(32) as u8)
    } else {
        PSrc::Ind(any_ind(rng))
    }
}

fn any_target(rng: &mut Rng) -> Target {
    if rng.below(2) == 0 {
        Target::Reg(rng.below(32) as u8)
    } else {
        Target::Abs(rng.u32())
    }
}

/// Any structurally possible `Instr`, including combinations no decoder produces (float
/// ops on non-extended registers, reserved indirect modes, wrong ops for a variant…).
fn any_instr(rng: &mut Rng) -> Instr {
    let op = any_op(rng);
    let r = |rng: &mut Rng| rng.below(32) as u8;
    let cond = Cond(rng.below(32) as u8);
    match rng.below(16) {
        0 => Instr::Gen { op, src: any_src(rng), dst: r(rng) },
        1 => Instr::Store { op, src: r(rng), dst: any_src(rng) },
        2 => Instr::StoreImm { imm: rng.u32(), dst: any_src(rng) },
        3 => Instr::Tri { op, src1: any_src(rng), src2: any_src(rng), dst: r(rng), type2: rng.below(2) == 0 },
        4 => Instr::CondLoad { op, cond, src: any_src(rng), dst: r(rng) },
        5 => Instr::ParStore {
            op,
            src1: if rng.below(2) == 0 { None } else { Some(r(rng)) },
            src2: any_ind(rng),
            dst1: r(rng),
            st_op: any_op(rng),
            src3: r(rng),
            dst2: any_ind(rng),
        },
        6 => Instr::ParLoad { op, src_a: any_ind(rng), dst_a: r(rng), src_b: any_ind(rng), dst_b: r(rng) },
        7 => Instr::ParStore2 { op, src_a: r(rng), dst_a: any_ind(rng), src_b: r(rng), dst_b: any_ind(rng) },
        8 => Instr::ParMpy {
            op,
            add_op: any_op(rng),
            ma: any_psrc(rng),
            mb: any_psrc(rng),
            aa: any_psrc(rng),
            ab: any_psrc(rng),
            d1: r(rng),
            d2: r(rng),
        },
        9 => Instr::Branch { op, cond, target: any_target(rng) },
        10 => Instr::DecBranch { op, cond, ar: r(rng), target: any_target(rng) },
        11 => Instr::Trap { op, cond, n: rng.u32() as u16 },
        12 => Instr::Return { op, cond },
        13 => Instr::Ldep { ex: r(rng), dst: r(rng) },
        14 => Instr::Ldpe { src: r(rng), ex: r(rng) },
        _ => Instr::Plain { op },
    }
}

#[test]
fn random_instructions_never_panic() {
    let mut rng = Rng(0x5EED_0000_1998);
    let n = if cfg!(debug_assertions) { 50_000 } else { 500_000 };
    let mut cpu = Cpu::new();
    for _ in 0..n {
        randomize(&mut cpu, &mut rng);
        let mut bus = FuzzBus { pc: cpu.pc, words: [0; 8] };
        for _ in 0..4 {
            let i = any_instr(&mut rng);
            let pc0 = cpu.pc;
            let o = cpu.step_instr(&mut bus, 0, i);
            if let Some(f) = o.fault() {
                assert_eq!(cpu.pc, pc0, "{f} for {i:?}");
                break;
            }
        }
    }
}

/// Differential test of the execute paths: every general, triadic, store and parallel
/// encoding of the ISA table, with random operand fields, executed from random register
/// state through the execute loop (`run`: the decode cache's pre-resolved form where the
/// instruction has one, one dispatch into the operation's method), through `step` (the
/// cached decoded instruction, the full `Instr` dispatch) and through the plain decode →
/// execute path (`step_instr` with `decode`'s result). Registers (all 40 bits, ST among
/// them), PC, instruction and cycle counts, faults and the memory writes must agree
/// exactly; also under RPTS, where the execute loop repeats the pre-resolved form.
mod execute_paths {
    use super::*;
    use c40_emulator::decode::decode;
    use c40_emulator::isa::Class;

    /// Memory that remembers the writes in order; unwritten words are a hash of the
    /// address (every float/integer bit pattern occurs), and one region faults.
    #[derive(Clone)]
    struct MemBus {
        pc: u32,
        /// The program at `pc`, `pc + 1`, … (the rest is data).
        prog: Vec<u32>,
        writes: Vec<(u32, u32)>,
    }

    impl Bus for MemBus {
        fn read(&mut self, addr: u32) -> Result<u32, BusError> {
            if FuzzBus::bad(addr) {
                return Err(BusError::UnmappedRead { addr });
            }
            if let Some(&w) = self.prog.get(addr.wrapping_sub(self.pc) as usize) {
                return Ok(w);
            }
            match self.writes.iter().rev().find(|w| w.0 == addr) {
                Some(&(_, v)) => Ok(v),
                None => Ok(addr.wrapping_mul(0x9E37_79B9).rotate_left(13) ^ 0x5A5A_0F0F),
            }
        }
        fn write(&mut self, addr: u32, v: u32) -> Result<(), BusError> {
            if FuzzBus::bad(addr) {
                return Err(BusError::UnmappedWrite { addr });
            }
            self.writes.push((addr, v));
            Ok(())
        }
    }

    /// Random registers without a pending interrupt (so the instruction itself runs).
    fn state(cpu: &mut Cpu, rng: &mut Rng) {
        cpu.reset();
        super::random_words(cpu, rng);
        for e in cpu.exp.iter_mut() {
            *e = match rng.below(4) {
                0 => -128,
                1 => 127,
                _ => rng.u32() as i8,
            };
        }
        cpu.pc = 0x0080_0000 | rng.below(0x1000);
    }

    /// The table's rows of the data-instruction forms.
    fn data_rows() -> Vec<&'static c40_emulator::isa::InsnDef> {
        TABLE
            .iter()
            .filter(|d| {
                matches!(
                    d.class,
                    Class::General { .. }
                        | Class::Store { .. }
                        | Class::StoreImm
                        | Class::Triadic { .. }
                        | Class::CondLoad { .. }
                        | Class::ParStore { .. }
                        | Class::ParLoad
                        | Class::ParStore2
                        | Class::ParMpy { .. }
                )
            })
            .collect()
    }

    #[test]
    fn cached_run_and_plain_paths_agree_on_every_data_encoding() {
        let rows = data_rows();
        assert!(rows.len() > 100, "the table's data forms: {}", rows.len());
        let per_row = if cfg!(debug_assertions) { 20 } else { 150 };
        let mut rng = Rng(0xE7EC_0013_C40D_1FF5);
        let (mut cpu_c, mut cpu_r, mut cpu_p) = (Cpu::new(), Cpu::new(), Cpu::new());
        let (mut executed, mut decoded) = (0u32, 0u32);
        for d in &rows {
            for _ in 0..per_row {
                let word = d.opcode | (rng.u32() & !d.mask);
                let Ok(instr) = decode(word, 0) else { continue };
                decoded += 1;
                // The same state three times from one seed (a clone would copy the
                // decode cache).
                let seed = rng.next() | 1;
                for cpu in [&mut cpu_c, &mut cpu_r, &mut cpu_p] {
                    state(cpu, &mut Rng(seed));
                }
                let bus0 = MemBus { pc: cpu_c.pc, prog: vec![word], writes: Vec::new() };
                let (mut bus_c, mut bus_r, mut bus_p) = (bus0.clone(), bus0.clone(), bus0);
                let oc = cpu_c.step(&mut bus_c);
                let sr = cpu_r.run(&mut bus_r, 1);
                let op = cpu_p.step_instr(&mut bus_p, word, instr);
                let what = || format!("{} {word:08x} {instr:?}", d.mnemonic);
                assert_eq!(oc.fault(), op.fault(), "fault, cached vs plain: {}", what());
                match op.fault() {
                    Some(f) => assert_eq!(sr, StopReason::Fault(f), "run(1): {}", what()),
                    None => {
                        executed += 1;
                        assert!(same_state(&cpu_c, &cpu_p), "state, cached vs plain: {}", what());
                        assert!(same_state(&cpu_r, &cpu_p), "state, run(1) vs plain: {}", what());
                        assert_eq!(oc.cycles, op.cycles, "cycles: {}", what());
                    }
                }
                assert_eq!(bus_c.writes, bus_p.writes, "writes, cached vs plain: {}", what());
                assert_eq!(bus_r.writes, bus_p.writes, "writes, run(1) vs plain: {}", what());
            }
        }
        // Most random fills decode (only reserved fields and modes are refused) and most
        // of those execute (the faulting region is 1/16 of the address space).
        assert!(decoded > rows.len() as u32 * per_row / 2, "decoded {decoded}");
        assert!(executed > decoded / 2, "executed {executed} of {decoded}");
    }

    /// `RPTS n` then a random data instruction: stepped (each repetition through the
    /// `Instr` dispatch) and run (the execute loop's repeat path, on the pre-resolved
    /// form) must end in the same state with the same writes.
    #[test]
    fn rpts_of_every_data_encoding_runs_as_stepped() {
        let rows = data_rows();
        let per_row = if cfg!(debug_assertions) { 10 } else { 60 };
        let mut rng = Rng(0x4E75_0013_0000_C40E);
        let (mut cpu_s, mut cpu_r) = (Cpu::new(), Cpu::new());
        let mut repeated = 0u32;
        for d in &rows {
            for _ in 0..per_row {
                let word = d.opcode | (rng.u32() & !d.mask);
                if decode(word, 1).is_err() {
                    continue;
                }
                let n = rng.below(5);
                // RPTS #n: opcode 0x27 (bits 28-23), G = 11 (immediate), dst = RC (0x1B).
                let rpts = 0x27 << 23 | 3 << 21 | 0x1B << 16 | n;
                assert_eq!(
                    decode(rpts, 0),
                    Ok(Instr::Gen { op: Op::RPTS, src: Src::Imm(n), dst: 0x1B }),
                    "the RPTS word"
                );
                let seed = rng.next() | 1;
                state(&mut cpu_s, &mut Rng(seed));
                state(&mut cpu_r, &mut Rng(seed));
                let bus0 = MemBus { pc: cpu_s.pc, prog: vec![rpts, word], writes: Vec::new() };
                let (mut bus_s, mut bus_r) = (bus0.clone(), bus0);
                // RPTS, then the n + 1 passes.
                let total = n as u64 + 2;
                let mut fault = None;
                for _ in 0..total {
                    if let Some(f) = cpu_s.step(&mut bus_s).fault() {
                        fault = Some(f);
                        break;
                    }
                }
                let stop = cpu_r.run(&mut bus_r, total);
                let what = || format!("RPTS {n} || {} {word:08x}", d.mnemonic);
                match fault {
                    Some(f) => assert_eq!(stop, StopReason::Fault(f), "fault: {}", what()),
                    None => {
                        assert_eq!(stop, StopReason::Limit, "stop: {}", what());
                        repeated += 1;
                    }
                }
                assert!(same_state(&cpu_s, &cpu_r), "state, stepped vs run: {}", what());
                assert_eq!(bus_s.writes, bus_r.writes, "writes, stepped vs run: {}", what());
            }
        }
        assert!(repeated > rows.len() as u32 * per_row / 4, "repeated {repeated}");
    }
}
