//! Interrupt functions (`c_intNN`, reference §3.4): taken through a simulated interrupt on
//! the emulator after `main` has reached the halt loop, with every register loaded with a
//! known 40-bit pattern first — the routine must do its work and hand back every register
//! (and ST's flags, DP, SP, FP) exactly as it found them.

use crate::cc_common;
use c40_emulator::regs::num;
use cc_common::*;

/// Registers an interrupt must preserve: R0–R11 (40 bits), AR0–AR7, DP, IR0, IR1, BK, RS,
/// RE, RC (SP and ST checked separately).
const SAVED: [u8; 26] = [
    0, 1, 2, 3, 4, 5, 6, 7, 0x1C, 0x1D, 0x1E, 0x1F, 8, 9, 10, 11, 12, 13, 14, 15, num::DP, num::IR0, num::IR1, num::BK, num::RS, num::RE,
];

fn scramble(m: &mut Machine) {
    for (k, &r) in SAVED.iter().enumerate() {
        let v = 0x1357_9BDFu32.wrapping_mul(k as u32 + 3) ^ 0xA5A5_0F0F;
        m.cpu.r[r as usize] = v;
        if !(8..0x1C).contains(&r) {
            m.cpu.exp[r as usize] = (k as i8).wrapping_mul(37);
        }
    }
    m.cpu.r[num::RC as usize] = 77;
    m.cpu.r[num::ST as usize] = (m.cpu.r[num::ST as usize] & !0x1F) | 0x000D; // N, Z, C: flags to preserve
}

type Snapshot = (Vec<u32>, Vec<i8>, u32, u32);

fn snapshot(m: &Machine) -> Snapshot {
    let mut regs: Vec<u32> = SAVED.iter().map(|&r| m.cpu.r[r as usize]).collect();
    regs.push(m.cpu.r[num::RC as usize]);
    regs.push(m.cpu.r[num::SP as usize]);
    let exps = SAVED.iter().filter(|&&r| !(8..0x1C).contains(&r)).map(|&r| m.cpu.exp[r as usize]).collect();
    (regs, exps, m.cpu.r[num::ST as usize] & 0x1FFF, m.cpu.pc)
}

/// Take interrupt `vector` (IIOFn) once and run back to the halt loop. `iif` is what the
/// seed's `load_iif` writes for that pin (0xB0 for IIOF1: function, level, enable bits).
fn interrupt(m: &mut Machine, vector: u8, iif: u32) {
    let ivtp = 0x002F_FC00; // IRAM1: unused by the test .cmd
    m.cpu.ivtp = ivtp;
    let isr = m.addr(&format!("_c_int{:02}", vector));
    m.bus.load(ivtp + vector as u32, &[isr]);
    m.cpu.r[num::IIF as usize] = iif;
    m.cpu.r[num::ST as usize] |= 0x2000; // GIE
    m.cpu.raise_interrupt(vector);
    assert_eq!(m.cpu.acceptable_interrupt(), Some(vector));
    m.run();
}

#[test]
fn isr_that_calls_saves_everything_and_works() {
    let src = "#include \"testmath.h\"\n int count; float acc; float in[4] = {1.5, -2.25, 3.0, 0.5}; unsigned long seen;\n\
        void c_int04(void) { volatile long clear; clear = *(volatile unsigned long *)0x0030F000; seen = clear;\n\
        acc = acc + sqrt(in[count & 3]) / 2.0; count++; }\n\
        void main(void) { count = 0; acc = 0; }";
    let mut m = load(build(src));
    m.bus.load(0x0030_F000, &[0xFEED]);
    m.run();
    let mut acc = ld(st(c("0")));
    for n in 0..4u32 {
        scramble(&mut m);
        let before = snapshot(&m);
        interrupt(&mut m, 4, 0xB0); // IIOF1, as the seed's load_iif(0x00B0)
        let after = snapshot(&m);
        assert_eq!(before, after, "interrupt {n} changed registers");
        let x = ld(st(c(["1.5", "-2.25", "3.0", "0.5"][n as usize])));
        acc = mem(add(div(sqrt(x), c("2.0")), acc));
        assert_eq!(m.int("_count"), n as i32 + 1);
        assert_eq!(m.word("_acc"), st(acc), "acc after {n}");
    }
    assert_eq!(m.word("_seen"), 0xFEED);
    // The save list is TI v4.30's: all of R0–R11 in 40 bits and the scratch ARs.
    let isr: String = m.asm.lines().skip_while(|l| !l.starts_with("_c_int04:")).take_while(|l| !l.contains("RETI")).collect::<Vec<_>>().join("\n");
    for r in ["PUSH\tST", "PUSH\tR11\n\tPUSHF\tR11", "PUSH\tRE", "PUSH\tDP\n\tLDP\tCONST"] {
        assert!(isr.contains(r), "missing `{r}` in\n{isr}");
    }
}

#[test]
fn leaf_isr_saves_only_what_it_uses() {
    let src = "int x; float y = 1.5;\n void c_int05(void) { x = x + 1; y = y * 2.0 - 0.25; }\n void main(void) { x = 40; }";
    let mut m = load(build(src));
    m.run();
    scramble(&mut m);
    let before = snapshot(&m);
    interrupt(&mut m, 5, 0xB00); // IIOF2
    assert_eq!(before, snapshot(&m));
    assert_eq!(m.int("_x"), 41);
    assert_eq!(m.word("_y"), st(sub(mul(c("1.5"), c("2.0")), c("0.25"))));
    let isr: String = m.asm.lines().skip_while(|l| !l.starts_with("_c_int05:")).take_while(|l| !l.contains("RETI")).collect::<Vec<_>>().join("\n");
    assert!(isr.contains("PUSH\tR0\n\tPUSHF\tR0"), "{isr}");
    assert!(!isr.contains("PUSH\tR5") && !isr.contains("PUSH\tR11"), "a leaf ISR saves only the registers it touches:\n{isr}");
}
