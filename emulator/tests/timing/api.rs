//! The CPU-side API the chip consumes: `Cpu::run_cycles` and the bus timing view.
use crate::common;
use c40_emulator::bus::{port_of, ram_block, AccessKind, AccessTiming, Bus, FlatBus, Port, Strobe};
use c40_emulator::cpu::StopReason;
use c40_emulator::isa::Op;
use common::*;

#[test]
fn port_of_follows_the_c40_map() {
    assert_eq!(port_of(0x0000_0000), Port::Local(Strobe::Strb0));
    assert_eq!(port_of(0x000F_FFFF), Port::Local(Strobe::Strb0));
    assert_eq!(port_of(0x0010_0000), Port::Peripheral);
    assert_eq!(port_of(0x002F_F7FF), Port::Peripheral);
    assert_eq!(port_of(0x002F_F800), Port::Ram0);
    assert_eq!(port_of(0x002F_FBFF), Port::Ram0);
    assert_eq!(port_of(0x002F_FC00), Port::Ram1);
    assert_eq!(port_of(0x002F_FFFF), Port::Ram1);
    assert_eq!(port_of(0x0030_0000), Port::Local(Strobe::Strb0));
    assert_eq!(port_of(0x7FFF_FFFF), Port::Local(Strobe::Strb0));
    assert_eq!(port_of(0x8000_0000), Port::Global(Strobe::Strb0));
    assert_eq!(port_of(0xFFFF_FFFF), Port::Global(Strobe::Strb0));
    assert_eq!(ram_block(0x2FF7FF), None);
    assert!(Port::Global(Strobe::Strb1).is_external() && !Port::Ram1.is_external());
    let mut b = FlatBus::new();
    assert_eq!(b.access_timing(0xB000_0300, AccessKind::Read), AccessTiming { port: Port::Global(Strobe::Strb0), wait: 0 });
    b.set_now(5);
}

#[test]
fn run_cycles_stops_before_the_first_step_at_or_after_the_limit() {
    let mut prog = vec![NOP; 20];
    prog.push(br(Op::BR, 0, 0x2FF800 + 20));
    let run = |slices: &[u64]| {
        let (mut cpu, mut bus) = machine();
        cpu.r[RC as usize] = 0;
        load_words(&mut bus, 0x2FF800, &prog);
        cpu.pc = 0x2FF800;
        let mut stops = Vec::new();
        for &limit in slices {
            let s = cpu.run_cycles(&mut bus, limit, u64::MAX);
            assert!(cpu.cycles >= limit || s != StopReason::CycleLimit);
            stops.push((s, cpu.cycles, cpu.instructions));
        }
        let s = cpu.run(&mut bus, 1000);
        (stops, s, cpu.cycles, cpu.instructions)
    };
    let (stops, s, cycles, instrs) = run(&[3, 3, 7, 12]);
    assert_eq!(stops[0], (StopReason::CycleLimit, 3, 3));
    // Already at the limit: nothing runs.
    assert_eq!(stops[1], (StopReason::CycleLimit, 3, 3));
    assert_eq!(stops[2], (StopReason::CycleLimit, 7, 7));
    let whole = run(&[]);
    assert_eq!((s, cycles, instrs), (whole.1, whole.2, whole.3));
}
