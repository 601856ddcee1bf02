//! A small synthetic event stream shared by the sink tests: a main loop, one DM sample,
//! IIOF1 asserted, the ISR (a DSPLINK read, a stalled external access, a call into a
//! "DIV_F40" range, RETI), then a DMA transfer to comm port 1 and the LIA, and a lost sample.
#![allow(dead_code)]

use c40_traces::*;

pub const ISR: u32 = 0x0030_0100;
pub const DIV: u32 = 0x0030_0200;

pub fn ins(cycle: u64, pc: u32, word: u32, cycles: u32) -> Event {
    Event::Instr(Instr {
        cycle,
        pc,
        word,
        cycles,
        ..Default::default()
    })
}

#[allow(clippy::vec_init_then_push)]
pub fn stream() -> Vec<Event> {
    let mut v = Vec::new();
    // main: busy loop
    v.push(ins(100, 0x0030_0040, 0x0870_002F, 1));
    v.push(Event::Instr(Instr {
        cycle: 101,
        pc: 0x0030_0041,
        word: 0x0834_F862,
        cycles: 3,
        stall: 2,
        cause: StallCause::Register,
        rule: 5,
        regs: RegWrites::EMPTY.with(0x14, 0x002F_F900),
    }));
    v.push(Event::DmSample(DmSample {
        cycle: 104,
        k: 0,
        codes: [-1234, 567],
        late: false,
    }));
    v.push(Event::Pin(PinChange {
        cycle: 104,
        pin: Pin::Iiof1,
        high: false,
    }));
    v.push(Event::IrqLatched(IrqLatched {
        cycle: 105,
        vector: 4,
    }));
    v.push(Event::IrqTaken(IrqTaken {
        cycle: 105,
        vector: 4,
        asserted: 104,
        return_pc: 0x0030_0042,
        isr_pc: ISR,
    }));
    // ISR
    v.push(ins(110, ISR, 0x0F20_0000, 1));
    v.push(Event::Dsplink(Dsplink {
        cycle: 111,
        addr: 0xB000_0300,
        dir: Dir::Read,
        value: 0xFB2E_0000,
        wait: 2,
    }));
    v.push(Event::Bus(BusAccess {
        cycle: 111,
        addr: 0xB000_0300,
        value: 0xFB2E_0000,
        dir: Dir::Read,
        strobe: Strobe::Strb0,
        by: Initiator::Cpu,
        wait: 2,
    }));
    v.push(Event::Instr(Instr {
        cycle: 111,
        pc: ISR + 1,
        word: 0x0840_0000,
        cycles: 3,
        stall: 2,
        cause: StallCause::WaitState,
        rule: 12,
        regs: RegWrites::EMPTY.with(0, 0xFB_2E00_0000),
    }));
    v.push(ins(114, ISR + 2, 0x6200_0200, 4)); // CALL DIV_F40
    v.push(ins(118, DIV, 0x1380_0000, 1));
    v.push(ins(119, DIV + 1, 0x1380_0001, 1));
    v.push(ins(120, DIV + 2, 0x7880_0000, 4)); // RETSU
    v.push(Event::Instr(Instr {
        cycle: 124,
        pc: ISR + 3,
        word: 0x1560_0000,
        cycles: 1,
        regs: RegWrites::EMPTY.with(0x0A, 0x0030_0801).with(0x15, 0x40),
        ..Default::default()
    }));
    v.push(ins(125, ISR + 4, 0x7800_0000, 4)); // RETIU
    v.push(Event::Reti(Reti {
        cycle: 129,
        pc: ISR + 4,
        return_pc: 0x0030_0042,
    }));
    v.push(Event::Pin(PinChange {
        cycle: 130,
        pin: Pin::Iiof1,
        high: true,
    }));
    // main: send_msg → DMA → comm port 1 → LIA
    v.push(ins(129, 0x0030_0042, 0x0870_002F, 1));
    v.push(Event::DmaState(DmaState {
        cycle: 131,
        channel: 0,
        active: true,
    }));
    for i in 0..3u32 {
        let c = 132 + 2 * i as u64;
        v.push(Event::DmaWord(DmaWord {
            cycle: c,
            channel: 0,
            src: 0x0030_0800 + i,
            dst: 0x0010_0052,
            value: 0x100 + i,
        }));
        v.push(Event::Comm(CommWord {
            cycle: c,
            port: 1,
            dir: Dir::Write,
            value: 0x100 + i,
        }));
        v.push(Event::Lia(LiaWord {
            cycle: c + 1,
            dir: Dir::Write,
            value: 0x100 + i,
        }));
    }
    v.push(Event::DmaState(DmaState {
        cycle: 138,
        channel: 0,
        active: false,
    }));
    v.push(Event::DmLost(DmLost { cycle: 6354, k: 1 }));
    v.push(Event::Marker(Marker {
        cycle: 6400,
        id: 7,
        arg: 1,
    }));
    v
}

/// A toy disassembler for the words in `stream()`.
pub fn disasm(word: u32, _pc: u32, out: &mut String) {
    use std::fmt::Write;
    let t = match word {
        0x0870_002F => "LDI 47,DP",
        0x0834_F862 => "LDI @0f862H,SP",
        0x7800_0000 => "RETIU",
        0x7880_0000 => "RETSU",
        0x6200_0200 => "CALL DIV_F40",
        _ => {
            let _ = write!(out, ".word {word:08x}h");
            return;
        }
    };
    out.push_str(t);
}
