//! rts40 `c_int00`: stack, frame pointer, data page, `.cinit` processing, the halt after
//! `main`; linked with the seed's command-file layout and run on the emulator.

use crate::runtime_common;
use runtime_common::*;

/// A main that records what it finds: the initialised globals, SP, AR3, DP, ST, then
/// returns to c_int00.
const MAIN: &str = "
        .global _main, _x, _y, _arr, _z
        .bss    _x,1
        .bss    _y,1
        .bss    _arr,3
        .bss    _z,1
        .sect   \".cinit\"
        .word   1,_x
        .word   12345678h
        .word   3,_arr
        .float  1.5, -2.0, 0.01
        .word   1,_y
        .word   -5
        .text
_main:
        LDHI    48h,AR0
        LDI     @_x,R0
        STI     R0,*AR0++
        LDI     @_y,R0
        STI     R0,*AR0++
        LDI     @_arr,R0
        STI     R0,*AR0++
        LDI     @_arr+1,R0
        STI     R0,*AR0++
        LDI     @_arr+2,R0
        STI     R0,*AR0++
        LDI     @_z,R0
        STI     R0,*AR0++
        STI     SP,*AR0++
        STI     AR3,*AR0++
        STI     DP,*AR0++
        STI     ST,*AR0++
        LDI     SP,AR1
        LDI     *AR1,R0         ; return address
        STI     R0,*AR0++
        OR      2000h,ST        ; main may leave GIE on: c_int00 must still halt
        RETS
        .end
";

fn float(x: f64) -> u32 {
    c40_emulator::float::single_from_f64(x).unwrap()
}

#[test]
fn c_int00_copies_cinit_and_calls_main() {
    let out = link(&[("main.asm", MAIN)]);
    let mut m = Machine::new(&out);
    assert_eq!(m.entry, out.global("c_int00").unwrap());
    let halt = m.run_to_halt(100_000);
    let stack = out.global("__stack").unwrap();
    let bss = out.section(".bss").unwrap();
    let r = m.words(OUT_BASE, 11);
    assert_eq!(r[0], 0x1234_5678, "_x");
    assert_eq!(r[1], -5i32 as u32, "_y");
    assert_eq!(&r[2..5], &[float(1.5), float(-2.0), float(0.01)], "_arr");
    assert_eq!(r[5], 0, "_z has no initialiser");
    assert_eq!(stack, out.section(".stack").unwrap().run, "__stack = start of .stack");
    assert_eq!(r[6], stack + 1, "SP in main: __stack + the return address");
    assert_eq!(r[7], stack, "FP = initial SP");
    assert_eq!(r[8], bss.run >> 16, "DP = page of .bss");
    assert_eq!(r[9] & 0x2000, 0, "GIE off");
    assert_eq!(r[9] & 0x0180, 0, "RM, OVM off");
    // main returned into the halt loop, with the stack balanced.
    assert_eq!(m.cpu.reg(c40_emulator::regs::num::SP), stack);
    assert_eq!(halt, r[10] + 1, "halts in the BR $ after the ANDN that clears GIE");
    assert_eq!(m.cpu.st().bits() & 0x2000, 0);
    // .stack got the linker's default size with -c.
    assert_eq!(out.section(".stack").unwrap().size, 0x400);
    assert_eq!(out.global("__STACK_SIZE"), Some(0x400));
    // .cinit went to IRAM1; no .vector here (nothing uses set_ivtp, so the table is not
    // linked in).
    assert_eq!(out.section(".cinit").unwrap().run, out.global("cinit").unwrap());
    assert_eq!(out.section(".cinit").unwrap().memory.as_deref(), Some("IRAM1"));
    assert!(out.section(".vector").is_none());
}

#[test]
fn c_int00_skips_cinit_when_cinit_is_minus_one() {
    // -cr: the loader's job; c_int00 must not copy (cinit = -1). The test loader does not
    // process .cinit (a COPY section), so the globals stay 0.
    let cmd = SEED_CMD.replace("\n-c\n", "\n-cr\n");
    let out = link_with_cmd(&[("main.asm", MAIN)], &cmd);
    assert_eq!(out.global("cinit"), Some(0xFFFF_FFFF));
    let mut m = Machine::new(&out);
    m.run_to_halt(100_000);
    let r = m.words(OUT_BASE, 6);
    assert_eq!(r, vec![0; 6]);
}

#[test]
fn exit_halts() {
    let src = "
        .global _main, _exit
        .text
_main:  LDI     7,R0
        PUSH    R0
        CALL    _exit
        LDHI    48h,AR0         ; never reached
        STI     R0,*AR0
        RETS
        .end
";
    let out = link(&[("main.asm", src)]);
    let mut m = Machine::new(&out);
    let pc = m.run_to_halt(10_000);
    assert_eq!(pc, out.global("_exit").unwrap() + 1);
    assert_eq!(m.peek(OUT_BASE), 0);
}

/// The emulator's boot-loader ROM (`c40_emulator::chip::bootrom::ROM`) is its source,
/// `emulator/src/chip/bootrom.asm`, assembled and linked at address 0 by this crate's
/// assembler and linker, word for word.
#[test]
fn boot_rom_source_matches_the_embedded_words() {
    use c40_isr_kernel::asm::{self, AsmOptions};
    use c40_isr_kernel::link::{self, cmdfile, Input};
    let src = include_str!("../../../emulator/src/chip/bootrom.asm");
    let obj = asm::assemble(src, "bootrom.asm", &AsmOptions::default()).unwrap_or_else(|d| panic!("{d:?}"));
    let cmd = "-o BOOTROM.OUT\nMEMORY { ROM: origin = 0h length = 1000h }\nSECTIONS { bootrom : { } > ROM }\n";
    let cf = cmdfile::parse(cmd, "bootrom.cmd").unwrap();
    let out = link::link(&[Input::object("bootrom.obj".to_string(), obj.coff)], &cf.summary().options)
        .unwrap_or_else(|d| panic!("{d:?}"))
        .coff;
    let s = out.sections.iter().find(|s| s.name == "bootrom").expect("the bootrom section");
    assert_eq!(s.paddr, 0, "linked at the ROM's address");
    assert_eq!(s.data, c40_emulator::chip::bootrom::ROM, "bootrom.asm and bootrom::ROM differ");
    assert_eq!(c40_emulator::chip::bootrom::reset_vector(), 1, "the reset vector points past itself");
}
