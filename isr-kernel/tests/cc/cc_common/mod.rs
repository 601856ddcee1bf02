//! Shared by the compiler tests: compile C, assemble, link with the runtime's rts40.lib
//! and prts40.lib and a test `.cmd`, run on the emulator until the halt loop after `main`,
//! read globals by COFF symbol; and the C40 float model the differential tests compute
//! expectations with. The model's `div` and `sqrt` are the runtime's own `DIV_F40` and
//! `sqrt`, run on the emulator (they are tested against exact arithmetic by the runtime's
//! tests; here they are oracles, so the model reproduces the compiled code bit for bit).
#![allow(dead_code)]

use std::sync::OnceLock;

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::float::{self, Decimal, F40};
use c40_emulator::regs::num;
use c40_isr_kernel::asm::{self, AsmOptions};
use c40_isr_kernel::cc::{self, BuildOptions, CcOptions};
use c40_isr_kernel::link::LinkOutput;

/// A test linker command file: the seed's memory map and libraries, .cinit in ERAM2
/// (tests may have more initialized data than IRAM1 holds).
pub const CMD: &str = "-c\n-x\n-stack 0x300\nt.obj\n-l rts40.lib\n-l prts40.lib\n-e c_int00\n\
MEMORY {\n IRAM0: origin = 002FF800h length = 0400h\n IRAM1: origin = 002FFC00h length = 0400h\n \
ERAM0: origin = 00300000h length = 10000h\n ERAM2: origin = 80000000h length = 8000h\n}\n\
SECTIONS {\n .text : {} > ERAM2\n .data : {} > ERAM0\n .vector align=512 : {} > IRAM1\n .cinit : {} > ERAM2\n .bss : {} > ERAM0\n .stack : {} > IRAM0\n}\n";

/// Headers the tests include besides the runtime's: none needed beyond `math.h`; kept as
/// an alias so test sources can say `#include "testmath.h"`.
pub fn headers() -> Vec<(String, String)> {
    vec![("testmath.h".into(), "#include <math.h>\n".into())]
}

pub struct Built {
    pub out: LinkOutput,
    pub asm: String,
}

pub fn build(src: &str) -> Built {
    let mut loader = cc::memory_loader(headers());
    match cc::build_full(src, "t.c", CMD, "t.cmd", &BuildOptions::default(), &mut loader) {
        Ok(b) => Built { out: b.link, asm: b.asm },
        Err(e) => {
            let asm = cc::compile(src, "t.c", &CcOptions::default()).unwrap_or_default();
            panic!("build failed:\n{e}\n--- source ---\n{src}\n--- asm ---\n{asm}");
        }
    }
}

pub struct Machine {
    pub cpu: Cpu,
    pub bus: FlatBus,
    pub out: LinkOutput,
    pub asm: String,
}

pub fn load(b: Built) -> Machine {
    let mut bus = FlatBus::new();
    for s in b.out.coff.loadable_sections() {
        bus.load(s.load_addr, s.words);
    }
    let mut cpu = Cpu::new();
    cpu.pc = b.out.entry;
    Machine { cpu, bus, out: b.out, asm: b.asm }
}

impl Machine {
    /// Run until the halt loop (`c_int00` halts when `main` returns).
    pub fn run(&mut self) {
        let r = self.cpu.run(&mut self.bus, 50_000_000);
        assert!(matches!(r, StopReason::Halt { .. }), "did not reach the halt loop: {r:?}\n{}", self.asm);
    }
    pub fn addr(&self, sym: &str) -> u32 {
        self.out.global(sym).unwrap_or_else(|| panic!("no global {sym}"))
    }
    pub fn word(&self, sym: &str) -> u32 {
        self.bus.peek(self.addr(sym))
    }
    pub fn at(&self, sym: &str, k: u32) -> u32 {
        self.bus.peek(self.addr(sym) + k)
    }
    pub fn int(&self, sym: &str) -> i32 {
        self.word(sym) as i32
    }
}

/// Compile, link, run; the machine after `main` returned.
pub fn run(src: &str) -> Machine {
    let mut m = load(build(src));
    m.run();
    m
}

// ---------------------------------------------------------------------- oracles

/// A linked program holding the runtime's `DIV_F40` and `sqrt`.
fn oracle_image() -> &'static (LinkOutput, u32) {
    static IMG: OnceLock<(LinkOutput, u32)> = OnceLock::new();
    IMG.get_or_init(|| {
        let b = build("#include <math.h>\nfloat r; void main(void) { r = sqrt(r) / r; }\n");
        let halt = asm::assemble("\t.text\nH:\tBR\tH\n", "h.asm", &AsmOptions::default()).unwrap().coff.sections[0].data[0];
        (b.out, halt)
    })
}

/// Call a runtime routine (stack convention) with R0, R1 and an optional stack argument.
pub fn call_runtime(routine: &str, r0: F40, r1: F40, stack_arg: Option<u32>) -> F40 {
    const HALT_AT: u32 = 0x0030_FF00;
    let (out, halt) = oracle_image();
    let mut bus = FlatBus::new();
    for s in out.coff.loadable_sections() {
        bus.load(s.load_addr, s.words);
    }
    bus.load(HALT_AT, &[*halt]);
    let mut cpu = Cpu::new();
    cpu.set_ext(0, r0);
    cpu.set_ext(1, r1);
    let mut sp = 0x002F_FA00;
    if let Some(a) = stack_arg {
        sp += 1;
        bus.load(sp, &[a]);
    }
    sp += 1;
    bus.load(sp, &[HALT_AT]);
    cpu.r[num::SP as usize] = sp;
    cpu.r[num::DP as usize] = out.global(".bss").unwrap_or(0) >> 16;
    cpu.pc = out.global(routine).unwrap_or_else(|| panic!("no {routine}"));
    assert_eq!(cpu.run(&mut bus, 100_000), StopReason::Halt { pc: HALT_AT }, "{routine}");
    cpu.ext(0)
}

// ---------------------------------------------------------------------- the C40 model

/// A float constant as the compiler places it: the nearest single of the decimal text.
pub fn c(text: &str) -> F40 {
    F40::from_single(Decimal::parse(text).unwrap().to_single().unwrap())
}
/// Memory single → register.
pub fn ld(w: u32) -> F40 {
    F40::from_single(w)
}
/// Register → memory (STF truncates).
pub fn st(x: F40) -> u32 {
    x.to_single()
}
/// Round trip through memory.
pub fn mem(x: F40) -> F40 {
    F40::from_single(x.to_single())
}
pub fn add(a: F40, b: F40) -> F40 {
    float::addf(a, b).value
}
pub fn sub(a: F40, b: F40) -> F40 {
    float::subf(a, b).value
}
pub fn mul(a: F40, b: F40) -> F40 {
    float::mpyf(a, b).value
}
pub fn neg(a: F40) -> F40 {
    float::negf(a).value
}
pub fn fl(i: i32) -> F40 {
    float::float_int(i).value
}
/// `(float)u` for unsigned: FLOAT, plus 2^32 when negative as signed.
pub fn flu(u: u32) -> F40 {
    let f = fl(u as i32);
    if (u as i32) < 0 {
        add(f, ld(0x2000_0000))
    } else {
        f
    }
}
/// C's `(int)x`: truncation toward zero.
pub fn trunc(x: F40) -> i32 {
    // FIX floors; the compiler adds 1 to a negative, non-integral result.
    let v = float::fix(x).0 as i32;
    if v >= 0 || eq(x, fl(v)) {
        v
    } else {
        v.wrapping_add(1)
    }
}
/// The float value of `cmpf(a, b)`'s N and Z: a < b etc.
pub fn lt(a: F40, b: F40) -> bool {
    float::cmpf(a, b) & float::FLAG_N != 0
}
pub fn eq(a: F40, b: F40) -> bool {
    float::cmpf(a, b) & float::FLAG_Z != 0
}
/// `n / d` as compiled code computes it: the runtime's DIV_F40 on R0 = n, R1 = d.
pub fn div(n: F40, d: F40) -> F40 {
    call_runtime("DIV_F40", n, d, None)
}
/// `sqrt(x)` as compiled code calls it: the argument pushed with PUSHF (truncated).
pub fn sqrt(x: F40) -> F40 {
    call_runtime("_sqrt", F40::ZERO, F40::ZERO, Some(st(x)))
}

/// Each `(source, line:col, text)` of `corpus` compiles (as `bad.c`) to exactly one error,
/// at that place, containing that text — and never panics.
pub fn assert_one_error_each(corpus: &[(&str, &str, &str)]) {
    for (src, at, text) in corpus {
        let r = std::panic::catch_unwind(|| cc::compile(src, "bad.c", &CcOptions::default()));
        let r = r.unwrap_or_else(|_| panic!("panic on:\n{src}"));
        let diags = match r {
            Ok(asm) => panic!("no error for:\n{src}\n--- asm ---\n{asm}"),
            Err(d) => d,
        };
        let errors: Vec<String> = diags.iter().filter(|d| d.is_error()).map(|d| d.to_string()).collect();
        assert_eq!(errors.len(), 1, "one error for:\n{src}\ngot: {errors:#?}");
        let want = format!("bad.c:{at}: error: ");
        assert!(errors[0].starts_with(&want), "position of\n{src}\nwant {want}…, got {}", errors[0]);
        assert!(errors[0].contains(text), "message for\n{src}\nwant …{text}…, got {}", errors[0]);
    }
}
