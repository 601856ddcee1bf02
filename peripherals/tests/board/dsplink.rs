//! DSPLINK decoding: spaces, wait states, the PC/DMCB's 8 registers in space 4, unmapped
//! accesses (fault by default, warn mode).

use crate::board_common;
use board_common::*;

use c40_peripherals::dmcb::DmConfig;
use c40_peripherals::dsplink::{DspLink, DsplinkTiming};
use c40_peripherals::warnings::{AccessKind, BoardFault, UnmappedPolicy};

#[test]
fn wait_states_per_space() {
    let mut l = link(DmConfig::default(), constant([0.0; 2]));
    for (addr, ws) in [(0xB000_0300u32, 7u32), (0xB000_0307, 7)] {
        assert_eq!(l.read(addr, 0).unwrap().wait_states, ws);
        assert_eq!(l.write(addr, 0, 0).unwrap(), ws);
    }
    let t = DsplinkTiming {
        wait_states: [0, 2, 4, 6],
    };
    let mut l = DspLink::new(t, UnmappedPolicy::Warn);
    for (s, ws) in [(0u32, 0u32), (1, 2), (2, 4), (3, 6)] {
        assert_eq!(
            l.read(0xB000_0000 + 0x100 * s + 0x42, 0)
                .unwrap()
                .wait_states,
            ws
        );
    }
}

#[test]
fn unmapped_faults_with_the_address() {
    let mut l = link(DmConfig::default(), constant([0.0; 2]));
    for addr in [
        0xB000_0000u32,
        0xB000_0150,
        0xB000_02FF,
        0xB000_0308,
        0xB000_03FF,
    ] {
        let e = l.read(addr, 77).unwrap_err();
        match &e {
            BoardFault::Unmapped {
                kind,
                addr: a,
                cycle,
                ..
            } => {
                assert_eq!((*kind, *a, *cycle), (AccessKind::Read, addr, 77));
            }
            other => panic!("{other:?}"),
        }
        let msg = e.clone().with_pc(0x8000_0123).to_string();
        assert!(msg.contains(&format!("{addr:#010x}")), "{msg}");
        assert!(msg.contains("PC 0x80000123"), "{msg}");
        assert!(msg.contains("DSPLINK space"), "{msg}");
        assert!(l.write(addr, 5, 78).is_err());
    }
    let e = l.read(0xB000_0308, 0).unwrap_err().to_string();
    assert!(e.contains("PC/DMCB decodes only offsets 0-7"), "{e}");
}

#[test]
fn warn_mode_counts_and_reads_zero() {
    let mut l = link(DmConfig::default(), constant([0.0; 2]));
    l.set_policy(UnmappedPolicy::Warn);
    assert_eq!(l.read(0xB000_0100, 0).unwrap().value, 0);
    assert_eq!(l.read(0xB000_0100, 1).unwrap().value, 0);
    l.write(0xB000_0310, 9, 2).unwrap();
    assert_eq!(l.unmapped_counts().reads, 2);
    assert_eq!(l.unmapped_counts().writes, 1);
    let w = l.warnings().entries();
    assert_eq!(w.len(), 2);
    assert_eq!(w[0].count, 2);
    assert!(w[0].message.contains("0xb0000100"), "{}", w[0].message);
}

#[test]
fn carrier_in_another_space() {
    use c40_peripherals::dmcb::Dmcb;
    let mut l = DspLink::new(DsplinkTiming::default(), UnmappedPolicy::Fault)
        .with_dmcb(Dmcb::new(DmConfig::default(), constant([0.5, 0.0])), 2);
    assert!(l.read(0xB000_0300, 0).is_err());
    let a = l.read(0xB000_0101, 0).unwrap(); // Reset
    assert_eq!((a.value, a.wait_states), (0, 3));
}
