//! The seed's three kernels: they compile (with the `-s` listing), build with their own
//! `.cmd` files against the runtime's rts40/prts40 (sections where the `.cmd` puts them),
//! and the SDOF kernel runs on the emulator: `main`'s set-up writes what the seed says, and
//! 36 simulated IIOF1 interrupts with synthetic ADC samples give, bit for bit, what a C40
//! model of its ISR gives (the runtime's `DIV_F40` and `sqrt`, run on the emulator, serve
//! as oracles there: the model reproduces the compiled code, not the library routines).

use crate::cc_common;
use c40_emulator::bus::FlatBus;
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::float::F40;
use c40_emulator::regs::num;
use c40_isr_kernel::asm::{self, AsmOptions};
use c40_isr_kernel::cc::{self, BuildOptions, CcOptions};
use c40_isr_kernel::link::LinkOutput;
use cc_common::{add, c, fl, ld, mem, mul, neg, st, sub};

const KERNELS: [(&str, &str, &str); 4] = [
    ("C40SDOF", include_str!("../../kernels/C40SDOF.C"), include_str!("../../cmd/C40SDOF.CMD")),
    ("C40DDOF", include_str!("../../kernels/C40DDOF.C"), include_str!("../../cmd/C40DDOF.CMD")),
    ("C40DDOFF", include_str!("../../kernels/C40DDOFF.C"), include_str!("../../cmd/C40DDOFF.CMD")),
    ("C40DDOF_PRINTED", include_str!("../../kernels/C40DDOF_PRINTED.C"), include_str!("../../cmd/C40DDOF.CMD")),
];

fn build(name: &str, src: &str, cmd: &str) -> LinkOutput {
    cc::build(src, &format!("{name}.C"), cmd, &format!("{name}.CMD"), &BuildOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn kernels_compile_with_a_readable_listing() {
    for (name, src, _) in KERNELS {
        let asm_text = cc::compile(src, &format!("{name}.C"), &CcOptions { listing: true, ..Default::default() }).unwrap_or_else(|d| panic!("{name}: {}", d[0]));
        asm::assemble(&asm_text, &format!("{name}.asm"), &AsmOptions::default()).unwrap_or_else(|d| panic!("{name}: {}", d[0]));
        let isr: Vec<&str> = asm_text.lines().skip_while(|l| !l.starts_with("_c_int04:")).take_while(|l| !l.contains("RETI")).collect();
        let text = isr.join("\n");
        // TI v4.30's interrupt frame, then the C lines as comments ahead of their code.
        assert!(text.starts_with("_c_int04:\n\tPUSH\tFP\n\tLDI\tSP,FP\n\tADDI\t1,SP\n\tPUSH\tST\n\tPUSH\tR0\n\tPUSHF\tR0"), "{name}:\n{text}");
        assert!(text.contains("PUSH\tDP\n\tLDP\tCONST"), "{name}");
        let at = text.find("clear = *DM1_INT_STATUS;").unwrap_or_else(|| panic!("{name}: no source line\n{text}"));
        assert!(text[at..].lines().nth(1).is_some_and(|l| l.starts_with("\tLDI\t@CONST")), "{name}: code follows its line");
        assert!(text.contains("y = (y >> 16);") && text.contains("ASH\t-16,R0"), "{name}");
        assert!(text.contains("CALL\tDIV_F40") && text.contains("CALL\t_sqrt"), "{name}");
        assert!(asm_text.contains(";  ") && asm_text.lines().filter(|l| l.starts_with(';')).count() > 100, "{name}");
    }
}

#[test]
fn kernels_build_with_their_cmd_files() {
    for (name, src, cmd) in KERNELS {
        let out = build(name, src, cmd);
        let s = |n: &str| out.section(n).unwrap_or_else(|| panic!("{name}: no {n}"));
        let within = |n: &str, lo: u32, len: u32| {
            let x = s(n);
            assert!(x.run >= lo && x.run as u64 + x.size as u64 <= lo as u64 + len as u64, "{name}: {n} at {:#x}+{:#x}", x.run, x.size);
        };
        within(".text", 0x8000_0000, 0x8000);
        within(".bss", 0x0030_0000, 0x10000);
        within(".vector", 0x002F_FC00, 0x400);
        within(".cinit", 0x002F_FC00, 0x400);
        within(".stack", 0x002F_F800, 0x400);
        assert_eq!(s(".vector").run % 512, 0, "{name}: .vector align=512");
        assert_eq!(out.entry, out.global("c_int00").unwrap(), "{name}: -e c_int00");
        assert!(out.map.contains(&format!("<{name}.OUT>").replace("_PRINTED", "")), "{name}: map names the output");
        assert!(out.map.contains(&format!("{}.OBJ (.text)", if name.ends_with("PRINTED") { "C40DDOF" } else { name })), "{name}:\n{}", out.map);
        assert!(out.map.contains("rts40.lib(divf.obj)") && out.map.contains("prts40.lib(vectors.obj)"), "{name}");
        for g in ["_c_int04", "_main", "DIV_F40", "_sqrt", "_set_ivtp", "_send_msg"] {
            assert!(out.global(g).is_some(), "{name}: {g}");
        }
    }
}

// ---------------------------------------------------------------------- running SDOF

struct Board {
    cpu: Cpu,
    bus: FlatBus,
    out: LinkOutput,
}

impl Board {
    fn new(out: LinkOutput) -> Board {
        let mut bus = FlatBus::new();
        for s in out.coff.loadable_sections() {
            bus.load(s.load_addr, s.words);
        }
        let mut cpu = Cpu::new();
        cpu.pc = out.entry;
        Board { cpu, bus, out }
    }
    fn g(&self, sym: &str) -> u32 {
        self.out.global(sym).unwrap_or_else(|| panic!("no {sym}"))
    }
    fn div(&self, n: F40, d: F40) -> F40 {
        cc_common::div(n, d)
    }
    fn sqrt(&self, x: F40) -> F40 {
        cc_common::sqrt(x)
    }
    fn f(&self, sym: &str, k: u32) -> u32 {
        self.bus.peek(self.g(sym) + k)
    }
}

/// The ISR of C40SDOF.C, computed as the compiled code computes it.
struct SdofModel {
    v: std::collections::HashMap<&'static str, F40>,
    counter: i32,
}

impl SdofModel {
    fn get(&self, n: &str) -> F40 {
        self.v[n]
    }
    fn set(&mut self, n: &'static str, x: F40) {
        self.v.insert(n, mem(x));
    }
    fn shift(&mut self, names: &[&'static str], input: F40) {
        for w in names.windows(2).rev() {
            let x = self.get(w[0]);
            self.set(w[1], x);
        }
        self.set(names[0], input);
    }
    fn filter(&self, y: [&str; 4], x: [&str; 5]) -> F40 {
        let k = c;
        let g = |n: &str| self.get(n);
        let inner = add(add(add(add(mul(k("5.845142437"), g(x[0])), mul(k("23.380569747"), g(x[1]))), mul(k("35.070854487"), g(x[2]))), mul(k("23.380569747"), g(x[3]))), mul(k("5.845142437"), g(x[4])));
        add(sub(add(sub(mul(k("3.917907865"), g(y[0])), mul(k("5.757076379"), g(y[1]))), mul(k("3.760349508"), g(y[2]))), mul(k("0.921181929"), g(y[3]))), mul(k("1.0e-08"), inner))
    }
    /// One interrupt; `Some((omega, zeta, ms, W1, W2, W3))` when a result is stored.
    fn isr(&mut self, b: &Board, y: i32, u: i32) -> Option<[F40; 6]> {
        let m1 = c("-1.0");
        let scale = c("16384");
        let ty = b.div(mul(fl(y), m1), scale);
        self.set("TY", ty);
        let tu = b.div(mul(fl(u), m1), scale);
        self.set("TU", tu);
        let ty = self.get("TY");
        self.shift(&["xa", "xa1", "xa2", "xa3", "xa4"], ty);
        let fy = self.get("FY");
        self.shift(&["ya1", "ya2", "ya3", "ya4"], fy);
        let v = self.filter(["ya1", "ya2", "ya3", "ya4"], ["xa", "xa1", "xa2", "xa3", "xa4"]);
        self.set("FY", v);
        let tu = self.get("TU");
        self.shift(&["xf", "xf1", "xf2", "xf3", "xf4"], tu);
        let fu = self.get("FU");
        self.shift(&["yf1", "yf2", "yf3", "yf4"], fu);
        let v = self.filter(["yf1", "yf2", "yf3", "yf4"], ["xf", "xf1", "xf2", "xf3", "xf4"]);
        self.set("FU", v);
        self.counter += 1;
        if self.counter != 12 {
            return None;
        }
        self.counter = 0;
        let g = |s: &Self, n: &str| s.get(n);
        let (fy, fu) = (g(self, "FY"), g(self, "FU"));
        self.shift(&["yk", "yk1", "yk2"], fy);
        self.shift(&["uk", "uk1", "uk2"], fu);
        let (one, two, four) = (c("1"), c("2"), c("4"));
        let p1 = add(sub(g(self, "uk"), mul(two, g(self, "uk1"))), g(self, "uk2"));
        self.set("P1", p1);
        let (p1, p2, p3) = (g(self, "P1"), g(self, "yk1"), g(self, "yk2"));
        self.set("P2", p2);
        self.set("P3", p3);
        let val = mem(add(add(mul(p1, p1), mul(p2, p2)), mul(p3, p3)));
        let yout = mem(add(add(mul(p1, g(self, "W1")), mul(p2, g(self, "W2"))), mul(p3, g(self, "W3"))));
        let e = mem(sub(g(self, "yk"), yout));
        let alpha = ld(st(c("0.01")));
        let fs = ld(st(c("333.33")));
        for (w, p) in [("W1", p1), ("W2", p2), ("W3", p3)] {
            let nw = add(mul(mul(e, alpha), b.div(p, val)), g(self, w));
            self.set(w, nw);
        }
        let bb = g(self, "W1");
        let a1 = mem(neg(g(self, "W2")));
        let a2 = mem(neg(g(self, "W3")));
        let temp = mem(b.div(add(add(one, a1), a2), add(sub(one, a1), a2)));
        let omega = mem(mul(mul(two, fs), b.sqrt(temp)));
        let zeta = mem(b.div(mul(mul(two, fs), sub(one, a2)), mul(omega, add(sub(one, a1), a2))));
        let ms = mem(b.div(mul(four, bb), add(sub(one, a1), a2)));
        Some([omega, zeta, ms, g(self, "W1"), g(self, "W2"), g(self, "W3")])
    }
}

#[test]
fn sdof_kernel_runs_bit_exact_against_the_model() {
    let (name, src, cmd) = KERNELS[0];
    let mut b = Board::new(build(name, src, cmd));
    // main: the set-up, then the endless `while (index <= BUF_SIZE)` loop.
    assert_eq!(b.cpu.run(&mut b.bus, 200_000), StopReason::Limit);
    assert_eq!(b.bus.peek(0xB000_0303), 0x0001_0000, "DM1_INT_MASK");
    assert_eq!(b.bus.peek(0xB000_0305), 0x00F3_0000, "DM1_AMELIA_CTRL, last write");
    assert_eq!(b.bus.peek(0xB000_0307), 0xB390_0000, "DM1_CONFIGURATION, the key, last write");
    let vector = b.out.section(".vector").unwrap().run;
    assert_eq!(b.cpu.ivtp, vector, "set_ivtp(DEFAULT)");
    assert_eq!(b.bus.peek(vector + 4), b.g("_c_int04"), "install_int_vector(c_int04, 4)");
    assert_eq!(b.cpu.r[num::IIF as usize] & 0xFF, 0xB0, "load_iif(0x00B0)");
    assert_ne!(b.cpu.r[num::ST as usize] & 0x2000, 0, "INT_ENABLE");
    assert_eq!(b.f("_index", 0), 0);
    for k in 0..3000 {
        assert_eq!(b.f("_TempW", k), 0x8000_0000, "TempW[{k}] zeroed by main");
    }

    let mut model = SdofModel { v: Default::default(), counter: 0 };
    let zero = ld(st(c("0")));
    for n in ["yk", "yk1", "yk2", "uk", "uk1", "uk2", "P1", "P2", "P3", "FY", "FU", "ya1", "ya2", "ya3", "ya4", "yf1", "yf2", "yf3", "yf4", "xa", "xa1", "xa2", "xa3", "xa4", "xf", "xf1", "xf2", "xf3", "xf4", "W1", "W2", "W3", "TY", "TU"] {
        model.v.insert(n, zero);
    }
    let mut stored = 0u32;
    for n in 0..36 {
        // A response that rings and an excitation with a step in it, as 16-bit codes.
        let t = n as f64;
        let y = (12000.0 * (t * 0.9).sin() * (-t / 40.0).exp()) as i32;
        let u = if n % 7 < 3 { 9000 } else { -3000 - 100 * n };
        b.bus.load(0xB000_0300, &[(y << 16) as u32]);
        b.bus.load(0xB000_0304, &[(u << 16) as u32]);
        b.bus.load(0xB000_0303, &[1]);
        b.cpu.raise_interrupt(4);
        assert_eq!(b.cpu.acceptable_interrupt(), Some(4));
        let before = b.cpu.r;
        assert_eq!(b.cpu.run(&mut b.bus, 20_000), StopReason::Limit);
        assert_eq!(b.cpu.r[num::SP as usize], before[num::SP as usize], "interrupt {n}: SP");
        if let Some(r) = model.isr(&b, y, u) {
            let k = stored;
            let got = [b.f("_TempW", k), b.f("_TempZ", k), b.f("_TempM", k), b.f("_WW1", k), b.f("_WW2", k), b.f("_WW3", k)];
            assert_eq!(got, r.map(st), "result {k} (after interrupt {n})");
            stored += 1;
        }
        assert_eq!(b.f("_TY", 0), st(model.get("TY")), "TY after interrupt {n}");
        assert_eq!(b.f("_FY", 0), st(model.get("FY")), "FY after interrupt {n}");
        assert_eq!(b.f("_FU", 0), st(model.get("FU")), "FU after interrupt {n}");
    }
    assert_eq!((stored, b.f("_index", 0), b.f("_counter", 0)), (3, 3, 0));
    assert_ne!(b.f("_TempW", 2), 0x8000_0000, "a non-zero frequency estimate");
}

/// Each global's C type reaches the executable's symbol as its COFF `n_type`, encoded as the
/// reference's symbol-entry table gives it (basic type in bits 0–3: INT 4, FLOAT 6, DOUBLE 7,
/// UINT 14, CHAR 2; derived types in 2-bit groups from bit 4, the outermost first: DT_PTR 1,
/// DT_ARY 3), and the `.sym` line is `cl30 -g`'s form (class C_EXT 2 or C_STAT 3, size in
/// bits). `--set` and `exec --dump` read it: the word 0 is 1.0 to a float.
#[test]
fn globals_carry_their_c_types_to_the_executable() {
    let src = "float alpha = 0.01; int counter = 40; unsigned u = 3; double d = 2.0; char ch = 1;\n\
        float W[3] = {0, 0, 0}; float *pf = 0; int *pa[2]; static float s = 2;\n\
        int main(void) { return counter + (int)(alpha + s + d) + ch + (int)u + (pa[0] != 0) + (pf != 0) + (int)W[1]; }";
    let b = cc_common::build(src);
    let typ = |name: &str| b.out.coff.symbols.iter().find(|s| s.name == name).unwrap_or_else(|| panic!("no {name}")).typ;
    for (name, want) in [("_alpha", 6), ("_counter", 4), ("_u", 14), ("_d", 7), ("_ch", 2), ("_W", 3 << 4 | 6), ("_pf", 1 << 4 | 6), ("_pa", (1 << 2 | 3) << 4 | 4), ("_s", 6)] {
        assert_eq!(typ(name), want, "{name}");
    }
    assert!(b.asm.contains("\t.sym\t_alpha,_alpha,6,2,32\n"), "{}", b.asm);
    assert!(b.asm.contains("\t.sym\t_W,_W,54,2,96\n"));
    assert!(b.asm.contains("\t.sym\t_s,_s,6,3,32\n"), "a static global is C_STAT");
    // The seed kernel's step size, through its own .cmd file.
    let (name, src, cmd) = KERNELS[0];
    let out = build(name, src, cmd);
    let alpha = out.coff.symbols.iter().find(|s| s.name == "_alpha").expect("_alpha");
    assert_eq!(alpha.typ & 0xF, 6, "C40SDOF.C's alpha is a float");
}
