//! prts40 on the emulator: the seed's interrupt set-up sequence (INT_DISABLE,
//! set_ivtp(DEFAULT), install_int_vector(c_int04, 4), load_iif(0xB0), INT_ENABLE) and the
//! interrupt it enables; set_iie/reset_iie; send_msg/chk_dma/out_msg register effects on a
//! bus that records the on-chip peripheral writes (the emulator has no DMA yet).

use crate::runtime_common;
use runtime_common::*;

use c40_emulator::bus::{Bus, BusError, FlatBus};
use c40_emulator::cpu::{Cpu, StopReason};
use c40_emulator::regs::num;

/// The seed's main up to INT_ENABLE, written as our compiler's stack convention calls it,
/// then a spin loop; c_int04 counts its calls in OUT[10].
fn seed_main() -> String {
    format!(
        "
        .global _main, _c_int04, _set_ivtp, _install_int_vector, _load_iif
        .global _set_iie, _reset_iie
        .text
_main:
{SENTINEL_ASM}
{before}
        LDI     0F0Fh,R0
        LDI     R0,IIF          ; load_iif must load, not OR
        ANDN    2000h,ST        ; INT_DISABLE()
        LDI     -1,R0           ; set_ivtp(DEFAULT)
        PUSH    R0
        CALL    _set_ivtp
        SUBI    1,SP
        LDI     4,R0            ; install_int_vector((void *)c_int04, 0x04)
        PUSH    R0
        PUSH    DP
        LDP     isr_a
        LDI     @isr_a,R0
        POP     DP
        PUSH    R0
        CALL    _install_int_vector
        SUBI    2,SP
        LDHI    48h,AR0
        STI     R0,*AR0         ; OUT[0]: the entry's previous contents
        LDI     0B0h,R0         ; load_iif(0x00B0)
        PUSH    R0
        CALL    _load_iif
        SUBI    1,SP
        LDI     100h,R0
        LDI     R0,IIE
        LDI     3,R0            ; set_iie(3)
        PUSH    R0
        CALL    _set_iie
        SUBI    1,SP
        LDHI    48h,AR0
        STI     IIE,*+AR0(1)    ; OUT[1]
        LDI     101h,R0         ; reset_iie(0x101)
        PUSH    R0
        CALL    _reset_iie
        SUBI    1,SP
        LDHI    48h,AR0
        STI     IIE,*+AR0(2)    ; OUT[2]
        LDI     0,R0
        LDI     R0,IIE
        LDEP    IVTP,R0
        STI     R0,*+AR0(3)     ; OUT[3]: IVTP
        STI     IIF,*+AR0(4)    ; OUT[4]: IIF
{after}
        OR      2000h,ST        ; INT_ENABLE()
spin:   BR      spin

_c_int04:
        PUSH    ST
        PUSH    R0
        PUSH    AR0
        LDHI    48h,AR0
        LDI     *+AR0(10),R0
        ADDI    1,R0
        STI     R0,*+AR0(10)
        POP     AR0
        POP     R0
        POP     ST
        RETI

isr_a   .word   _c_int04
        .end
",
        before = dump_asm(BEFORE),
        after = dump_asm(0)
    )
}

#[test]
fn seed_interrupt_setup_and_iiof1() {
    let out = link(&[("main.asm", &seed_main())]);
    let table = out.global("__vector_table").unwrap();
    let isr = out.global("_c_int04").unwrap();
    let unexpected = out.global("__unexpected_int").unwrap();
    let vector = out.section(".vector").unwrap();
    assert_eq!(vector.run, table);
    assert_eq!(vector.size, 64);
    assert_eq!(table % 512, 0, ".vector is 512-aligned");
    assert_eq!(table, 0x002F_FC00, "first in IRAM1");
    assert_eq!(vector.memory.as_deref(), Some("IRAM1"));

    let mut m = Machine::new(&out);
    let spin = m.run_to_halt(100_000);
    let stack = out.global("__stack").unwrap();
    let bss = out.section(".bss").map_or(0, |s| s.run);
    check_preserved(&m, stack + 1, stack, bss >> 16);
    let r = m.words(OUT_BASE, 5);
    assert_eq!(r[0], unexpected, "install_int_vector returns the old entry");
    assert_eq!(r[1], 0x103, "set_iie ORs");
    assert_eq!(r[2], 0x002, "reset_iie clears");
    assert_eq!(r[3], table, "IVTP = the .vector table");
    assert_eq!(m.cpu.ivtp, table);
    assert_eq!(r[4], 0xB0, "load_iif loads IIF");
    assert_eq!(m.cpu.reg(num::IIF), 0xB0);
    let t = m.words(table, 64);
    for (i, &w) in t.iter().enumerate() {
        assert_eq!(w, if i == 4 { isr } else { unexpected }, "vector {i}");
    }
    assert_ne!(m.cpu.st().bits() & 0x2000, 0, "INT_ENABLE set GIE");

    // IIOF1 now reaches c_int04 through IVTP + 4, and returns to the loop.
    for n in 1..=3 {
        m.cpu.raise_interrupt(4);
        assert_eq!(m.run_to_halt(1000), spin);
        assert_eq!(m.peek(OUT_BASE + 10), n);
    }
    // An interrupt nobody installed (NMI, vector 1) halts in __unexpected_int.
    m.cpu.raise_interrupt(1);
    assert_eq!(m.run_to_halt(1000), unexpected);
}

#[test]
fn set_ivtp_with_an_address() {
    let src = "
        .global _main, _set_ivtp
        .text
_main:  LDHI    2Fh,R0
        OR      0F800h,R0       ; 0x2FF800
        PUSH    R0
        CALL    _set_ivtp
        SUBI    1,SP
        RETS
        .end
";
    let out = link(&[("main.asm", src)]);
    let mut m = Machine::new(&out);
    m.run_to_halt(10_000);
    assert_eq!(m.cpu.ivtp, 0x002F_F800);
}

// ---------------------------------------------------------------------------------------
// Comm port / DMA routines on a recording bus.

const PERIPH: std::ops::Range<u32> = 0x0010_0000..0x0010_0100;

/// FlatBus plus a log of writes to the peripheral page; reads of comm-port control
/// registers report "output FIFO full" (OUTPUT LEVEL 1111, bits 8-5) `busy_polls` times.
struct PortBus {
    mem: FlatBus,
    log: Vec<(u32, u32)>,
    busy_polls: u32,
    polls: u32,
}

impl Bus for PortBus {
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        let v = self.mem.read(addr)?;
        if (0x0010_0040..0x0010_00A0).contains(&addr) && addr & 0xF == 0 {
            self.polls += 1;
            if self.busy_polls > 0 {
                self.busy_polls -= 1;
                return Ok(v | 0x1E0);
            }
        }
        Ok(v)
    }
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        if PERIPH.contains(&addr) {
            self.log.push((addr, value));
        }
        self.mem.write(addr, value)
    }
}

fn port_machine(out: &link::LinkOutput, busy_polls: u32) -> (Cpu, PortBus) {
    let mut mem = FlatBus::new();
    let entry = c40_loader::load::load(&out.coff, |a, w| mem.load(a, &[w])).unwrap();
    let mut cpu = Cpu::new();
    cpu.pc = entry;
    (cpu, PortBus { mem, log: Vec::new(), busy_polls, polls: 0 })
}

fn run(cpu: &mut Cpu, bus: &mut PortBus) {
    match cpu.run(bus, 200_000) {
        StopReason::Halt { .. } => {}
        other => panic!("did not halt: {other:?}"),
    }
}

use c40_isr_kernel::link;

/// send_msg(ch, buf, count, step) from asm; buf = 0x400000. Afterwards chk_dma(ch) three
/// times: as left, with the counter cleared, with START = 10 (halted after the block).
fn send_main(ch: u32, count: u32, step: u32, die: u32) -> String {
    format!(
        "
        .global _main, _send_msg, _chk_dma
        .text
_main:
{SENTINEL_ASM}
{before}
        LDHI    0{die_hi:X}h,R0
        OR      0{die_lo:X}h,R0
        LDI     R0,DIE
        LDI     {step},R0
        PUSH    R0
        LDI     {count},R0
        PUSH    R0
        LDHI    40h,R0          ; buf
        PUSH    R0
        LDI     {ch},R0
        PUSH    R0
        CALL    _send_msg
        SUBI    4,SP
        LDHI    48h,AR4
        STI     DIE,*AR4++      ; OUT[0] = DIE
        CALL    chk
        STI     R0,*AR4++       ; OUT[1] = chk_dma as left
        LDHI    10h,AR5
        OR      0{dma:X}h,AR5
        LDI     *+AR5(3),R5
        LDI     0,R0
        STI     R0,*+AR5(3)     ; counter 0 (the DMA finished)
        CALL    chk
        STI     R0,*AR4++       ; OUT[2]
        STI     R5,*+AR5(3)     ; counter back
        LDHI    0080h,R0        ; START = 10 (halted after the block)
        STI     R0,*AR5
        CALL    chk
        STI     R0,*AR4++       ; OUT[3]
        LDHI    0A5A5h,R5       ; restore the sentinel
        OR      05A5Ah,R5
{after}
        RETS
chk:    LDI     {ch},R0
        PUSH    R0
        CALL    _chk_dma
        SUBI    1,SP
        RETS
        .end
",
        die_hi = die >> 16,
        die_lo = die & 0xFFFF,
        dma = 0xA0 + 16 * ch,
        before = dump_asm(BEFORE),
        after = dump_asm(0)
    )
}

fn check_send(ch: u32, count: u32, step: u32, die_before: u32, die_after: u32) {
    let out = link(&[("main.asm", &send_main(ch, count, step, die_before))]);
    let (mut cpu, mut bus) = port_machine(&out, 3);
    run(&mut cpu, &mut bus);
    let dma = 0x0010_00A0 + 16 * ch;
    let port = 0x0010_0040 + 16 * ch;
    let r: Vec<u32> = (0..4).map(|i| bus.mem.peek(OUT_BASE + i)).collect();
    assert_eq!(r[0], die_after, "DIE after send_msg({ch}): {:#010x}", r[0]);
    // The peripheral writes in order: reset, count word (after the FIFO-full polls), then
    // the channel registers, control last (the test's own writes follow).
    let mut want = vec![(dma, 0), (port + 2, count)];
    if count > 0 {
        want.extend([
            (dma + 1, IN_BASE),
            (dma + 2, step),
            (dma + 3, count),
            (dma + 4, port + 2),
            (dma + 5, 0),
            (dma + 6, 0),
            (dma, 0x00C0_0084),
        ]);
    }
    assert_eq!(&bus.log[..want.len()], &want[..], "send_msg({ch}, .., {count}, {step}) writes");
    assert!(bus.polls >= 4, "polled the FIFO-full bit until clear");
    if count > 0 {
        assert_eq!(&r[1..4], &[1, 0, 0], "chk_dma: running / counter 0 / START 10");
    } else {
        assert_eq!(&r[1..4], &[0, 0, 0], "count 0: no DMA");
    }
    let stack = out.global("__stack").unwrap();
    let before: Vec<u32> = (0..11).map(|i| bus.mem.peek(REGS_BASE + BEFORE + i)).collect();
    let after: Vec<u32> = (0..11).map(|i| bus.mem.peek(REGS_BASE + i)).collect();
    assert_eq!(before, after, "callee-saved registers");
    assert_eq!(after[8], stack + 1);
}

#[test]
fn send_msg_channel_1_as_the_seed_calls_it() {
    // send_msg(1, TempW, 3000, 1): write sync of DMA channel 1 = DIE bits 7-6 = 01.
    check_send(1, 3000, 1, 0, 0x0000_0040);
    // Only channel 1's write-sync field changes.
    check_send(1, 3000, 1, 0xFFFF_FFFF, 0xFFFF_FF7F);
}

#[test]
fn send_msg_other_channels() {
    check_send(0, 5, 1, 0xFFFF_FFFF, 0xFFFF_FFF7); // bits 3-2 = 01
    check_send(2, 7, 2, 0, 1 << 11); // 3-bit field at 11
    check_send(3, 7, 1, 0xFFFF_FFFF, !(7 << 17) | (1 << 17));
    check_send(5, 1, 1, 0, 1 << 29);
    check_send(4, 0, 1, 0, 0); // count 0: only the count word, no DMA, DIE untouched
}

#[test]
fn out_msg_writes_count_then_words_polling_full() {
    let src = "
        .global _main, _out_msg
        .text
_main:  LDI     2,R0            ; step 2
        PUSH    R0
        LDI     4,R0            ; count
        PUSH    R0
        LDHI    40h,R0
        PUSH    R0
        LDI     1,R0            ; port 1
        PUSH    R0
        CALL    _out_msg
        SUBI    4,SP
        RETS
        .end
";
    let out = link(&[("main.asm", src)]);
    let (mut cpu, mut bus) = port_machine(&out, 5);
    bus.mem.load(IN_BASE, &[10, 11, 12, 13, 14, 15, 16, 17]);
    run(&mut cpu, &mut bus);
    let words: Vec<u32> = bus.log.iter().filter(|w| w.0 == 0x0010_0052).map(|w| w.1).collect();
    assert_eq!(words, vec![4, 10, 12, 14, 16]);
    assert_eq!(bus.log.len(), 5, "nothing but the output FIFO written");
    assert!(bus.polls >= 5 + 5, "one poll per word plus the busy ones");
}
