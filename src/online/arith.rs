//! The two arithmetics the on-line identification runs in: `f64` throughout (the report's
//! MATLAB runs), and the C40's as the seed kernels' compiled code does it — 40-bit extended
//! floats in registers, singles in memory (STF/PUSHF truncate: [`F40::to_single`]), `/` by the
//! runtime's `DIV_F40` and `sqrt` by rts40's `sqrt`, both run on the emulated C40 so that
//! the model gives the compiled kernel's bits.

use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::float::{self, Decimal, F40};
use c40_emulator::regs::num;
use c40_isr_kernel::asm::{self, AsmOptions};
use c40_isr_kernel::cc::{self, BuildOptions};

/// One arithmetic: the operations the kernels' C uses, in the order the compiler emits them.
pub trait Arith {
    type V: Copy;
    /// A decimal constant of the C text, as the compiler places it.
    fn k(&mut self, text: &str) -> Self::V;
    /// A global the run sets (`--set alpha=…`, `fs`): the single nearest `x`.
    fn global(&mut self, x: f64) -> Self::V;
    /// `(float)code`, the ISR's conversion of a DM sample.
    fn int(&mut self, i: i32) -> Self::V;
    fn add(&mut self, a: Self::V, b: Self::V) -> Self::V;
    fn sub(&mut self, a: Self::V, b: Self::V) -> Self::V;
    fn mul(&mut self, a: Self::V, b: Self::V) -> Self::V;
    fn neg(&mut self, a: Self::V) -> Self::V;
    fn div(&mut self, n: Self::V, d: Self::V) -> Self::V;
    fn sqrt(&mut self, a: Self::V) -> Self::V;
    /// An assignment to a global: what a later read of it gives.
    fn mem(&mut self, a: Self::V) -> Self::V;
    fn zero(&mut self) -> Self::V;
    /// The ISR's `-1*((float)code)/16384` (FLOAT, MPYF −1.0, DIV_F40 by 16384, STF).
    fn volts(&mut self, code: i16) -> Self::V {
        let f = self.int(i32::from(code));
        let m1 = self.k("-1.0");
        let n = self.mul(f, m1);
        let d = self.k("16384");
        let q = self.div(n, d);
        self.mem(q)
    }
    fn f64(&self, a: Self::V) -> f64;
}

/// IEEE double throughout.
pub struct Double;

impl Arith for Double {
    type V = f64;
    fn k(&mut self, text: &str) -> f64 {
        text.parse().unwrap_or(f64::NAN)
    }
    fn global(&mut self, x: f64) -> f64 {
        x
    }
    fn int(&mut self, i: i32) -> f64 {
        f64::from(i)
    }
    fn add(&mut self, a: f64, b: f64) -> f64 {
        a + b
    }
    fn sub(&mut self, a: f64, b: f64) -> f64 {
        a - b
    }
    fn mul(&mut self, a: f64, b: f64) -> f64 {
        a * b
    }
    fn neg(&mut self, a: f64) -> f64 {
        -a
    }
    /// `0/0` is 0: the normaliser is 0 only when every regressor is (the DM's zero
    /// calibration frames), and the C40's `DIV_F40` gives 0 there too, so the weights stay
    /// put instead of becoming NaN.
    fn div(&mut self, n: f64, d: f64) -> f64 {
        if n == 0.0 && d == 0.0 {
            0.0
        } else {
            n / d
        }
    }
    /// rts40's `sqrt` of a negative argument is 0 (C40SDOF.C's note); MATLAB's would be
    /// imaginary. NaN here: the frequency then has no real value.
    fn sqrt(&mut self, a: f64) -> f64 {
        a.sqrt()
    }
    fn mem(&mut self, a: f64) -> f64 {
        a
    }
    fn zero(&mut self) -> f64 {
        0.0
    }
    fn f64(&self, a: f64) -> f64 {
        a
    }
}

/// The C40's arithmetic (`c40_emulator::float`), `DIV_F40` and `sqrt` run on a C40.
pub struct C40 {
    rt: Runtime,
    /// `-1*((float)code)/16384` per code, computed once (the ISR does it twice per frame).
    volts: Vec<Option<F40>>,
}

impl C40 {
    pub fn new() -> Result<C40, String> {
        Ok(C40 { rt: Runtime::new()?, volts: vec![None; 1 << 16] })
    }

    /// Why a runtime call failed, if one did (its result was taken as 0).
    pub fn fault(&self) -> Option<&str> {
        self.rt.fault.as_deref()
    }
}

impl Arith for C40 {
    type V = F40;
    fn k(&mut self, text: &str) -> F40 {
        Decimal::parse(text).ok().and_then(|d| d.to_single()).map_or(F40::ZERO, F40::from_single)
    }
    fn global(&mut self, x: f64) -> F40 {
        float::single_from_f64(x).map_or(F40::ZERO, F40::from_single)
    }
    fn int(&mut self, i: i32) -> F40 {
        float::float_int(i).value
    }
    fn add(&mut self, a: F40, b: F40) -> F40 {
        float::addf(a, b).value
    }
    fn sub(&mut self, a: F40, b: F40) -> F40 {
        float::subf(a, b).value
    }
    fn mul(&mut self, a: F40, b: F40) -> F40 {
        float::mpyf(a, b).value
    }
    fn neg(&mut self, a: F40) -> F40 {
        float::negf(a).value
    }
    fn div(&mut self, n: F40, d: F40) -> F40 {
        self.rt.call(self.rt.div_f40, n, d, None)
    }
    /// The compiled call pushes its argument with PUSHF (a single).
    fn sqrt(&mut self, a: F40) -> F40 {
        self.rt.call(self.rt.sqrt, F40::ZERO, F40::ZERO, Some(a.to_single()))
    }
    fn mem(&mut self, a: F40) -> F40 {
        F40::from_single(a.to_single())
    }
    fn zero(&mut self) -> F40 {
        F40::from_single(F40::ZERO.to_single())
    }
    fn f64(&self, a: F40) -> f64 {
        a.to_f64()
    }
    fn volts(&mut self, code: i16) -> F40 {
        let i = usize::from(code as u16);
        if let Some(v) = self.volts[i] {
            return v;
        }
        let f = self.int(i32::from(code));
        let m1 = self.k("-1.0");
        let n = self.mul(f, m1);
        let d = self.k("16384");
        let q = self.div(n, d);
        let v = self.mem(q);
        self.volts[i] = Some(v);
        v
    }
}

/// The runtime's `DIV_F40` and `sqrt`, linked into a small program and called on a C40
/// with the compiler's conventions (R0, R1; a stack argument for `sqrt`).
struct Runtime {
    bus: FlatBus,
    cpu: Cpu,
    div_f40: u32,
    sqrt: u32,
    dp: u32,
    /// The first call that did not return (a broken build, not bad input).
    fault: Option<String>,
}

/// Where the called routine returns to: a `BR` to itself, which the CPU reports as a halt.
const HALT_AT: u32 = 0x0030_FF00;
/// The stack of the calls (on-chip RAM block 0, as the seed's `.cmd` files place `.stack`).
const STACK_AT: u32 = 0x002F_FA00;
/// The routines take ~100 instructions; far more means the model is broken.
const MAX_INSTRUCTIONS: u64 = 100_000;

const CMD: &str = "-c\n-x\n-stack 0x300\nt.obj\n-l rts40.lib\n-l prts40.lib\n-e c_int00\n\
MEMORY {\n IRAM0: origin = 002FF800h length = 0400h\n IRAM1: origin = 002FFC00h length = 0400h\n \
ERAM0: origin = 00300000h length = 8000h\n ERAM2: origin = 80000000h length = 8000h\n}\n\
SECTIONS {\n .text : {} > ERAM2\n .data : {} > ERAM0\n .vector align=512 : {} > IRAM1\n .cinit : {} > ERAM2\n .bss : {} > ERAM0\n .stack : {} > IRAM0\n}\n";

impl Runtime {
    fn new() -> Result<Runtime, String> {
        let src = "#include <math.h>\nfloat r; void main(void) { r = sqrt(r) / r; }\n";
        let mut loader = cc::memory_loader(Vec::new());
        let b = cc::build_full(src, "t.c", CMD, "t.cmd", &BuildOptions::default(), &mut loader)
            .map_err(|e| format!("the runtime's DIV_F40 and sqrt did not build: {e}"))?;
        let out = b.link;
        let mut bus = FlatBus::new();
        for s in out.coff.loadable_sections() {
            bus.load(s.load_addr, s.words);
        }
        let halt = asm::assemble("\t.text\nH:\tBR\tH\n", "h.asm", &AsmOptions::default())
            .map_err(|e| format!("the halt loop did not assemble: {e:?}"))?;
        let word = halt.coff.sections.first().and_then(|s| s.data.first().copied()).ok_or("the halt loop assembled to nothing")?;
        bus.load(HALT_AT, &[word]);
        let find = |n: &str| out.global(n).ok_or_else(|| format!("the runtime has no `{n}`"));
        Ok(Runtime { cpu: Cpu::new(), div_f40: find("DIV_F40")?, sqrt: find("_sqrt")?, dp: out.global(".bss").unwrap_or(0) >> 16, bus, fault: None })
    }

    fn call(&mut self, pc: u32, r0: F40, r1: F40, stack_arg: Option<u32>) -> F40 {
        // A reset keeps the decode cache: a new Cpu per call costs ~0.1 ms.
        let cpu = &mut self.cpu;
        cpu.reset();
        cpu.set_ext(0, r0);
        cpu.set_ext(1, r1);
        let mut sp = STACK_AT;
        if let Some(a) = stack_arg {
            sp += 1;
            self.bus.load(sp, &[a]);
        }
        sp += 1;
        self.bus.load(sp, &[HALT_AT]);
        cpu.r[num::SP as usize] = sp;
        cpu.r[num::DP as usize] = self.dp;
        cpu.pc = pc;
        match cpu.run(&mut self.bus, MAX_INSTRUCTIONS) {
            StopReason::Halt { pc } if pc == HALT_AT => cpu.ext(0),
            r => {
                self.fault.get_or_insert_with(|| format!("the runtime routine at {pc:#010x} did not return: {r:?}"));
                F40::ZERO
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected values by hand: 16384 = 2¹⁴, so −code/16384 is exact in a single; 0/0 is
    /// what `Double::div` says DIV_F40 gives; 6/3, sqrt(2.25) and sqrt(−1) = 0 (C40SDOF.C's
    /// note on rts40) are exact.
    #[test]
    fn c40_runtime_calls_give_the_exact_cases() {
        let mut a = C40::new().unwrap();
        for code in [0i16, 1, -1, 2462, -83, i16::MAX, i16::MIN] {
            assert_eq!(a.volts(code).to_f64(), -f64::from(code) / 16384.0, "code {code}");
        }
        let z = a.zero();
        assert_eq!(a.div(z, z).to_f64(), 0.0, "DIV_F40(0, 0)");
        let (six, three) = (a.k("6.0"), a.k("3.0"));
        assert_eq!(a.div(six, three).to_f64(), 2.0);
        let x = a.k("2.25");
        assert_eq!(a.sqrt(x).to_f64(), 1.5);
        let m = a.k("-1.0");
        assert_eq!(a.sqrt(m).to_f64(), 0.0);
        assert!(a.fault().is_none());
        let mut d = Double;
        assert_eq!(d.div(0.0, 0.0), 0.0);
        assert_eq!(d.volts(-83), 83.0 / 16384.0);
    }
}
