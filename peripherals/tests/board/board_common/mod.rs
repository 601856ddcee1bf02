//! Shared helpers of the board_* tests: a programmable analog input and the seed's
//! DSPLINK set-up sequence as bus accesses.
#![allow(dead_code)]

use c40_peripherals::bench::{AnalogInput, BenchError};
use c40_peripherals::crystal_dm::DmInputs;
use c40_peripherals::dmcb::{DmConfig, Dmcb, InputFactory};
use c40_peripherals::dsplink::{DspLink, DsplinkTiming};
use c40_peripherals::warnings::UnmappedPolicy;

pub const DM1_CH0_IN_DATA: u32 = 0xB000_0300;
pub const DM1_RESET: u32 = 0xB000_0301;
pub const DM1_INT_STATUS: u32 = 0xB000_0303;
pub const DM1_INT_MASK: u32 = 0xB000_0303;
pub const DM1_CH1_IN_DATA: u32 = 0xB000_0304;
pub const DM1_AMELIA_CTRL: u32 = 0xB000_0305;
pub const DM1_ROUTE: u32 = 0xB000_0307;
pub const DM1_USER_CONTROL: u32 = 0xB000_0307;
pub const DM1_CONFIGURATION: u32 = 0xB000_0307;

/// Volts as a function of the sample index.
pub struct FnInput {
    pub fs: f64,
    pub f: Box<dyn FnMut(u64) -> [f64; 2] + Send>,
}

impl AnalogInput for FnInput {
    fn sample_rate(&self) -> f64 {
        self.fs
    }
    fn volts(&mut self, k: u64) -> Result<[f64; 2], BenchError> {
        Ok((self.f)(k))
    }
}

/// A factory for a constant-voltage input.
pub fn constant(v: [f64; 2]) -> InputFactory {
    Box::new(move |fs| {
        Ok(DmInputs::new(Box::new(FnInput {
            fs,
            f: Box::new(move |_| v),
        })))
    })
}

/// A factory for an input given per sample index.
pub fn per_sample(f: fn(u64) -> [f64; 2]) -> InputFactory {
    Box::new(move |fs| Ok(DmInputs::new(Box::new(FnInput { fs, f: Box::new(f) }))))
}

/// DSPLINK with the PC/DMCB in space 4 (the seed's board).
pub fn link(cfg: DmConfig, factory: InputFactory) -> DspLink {
    DspLink::new(DsplinkTiming::default(), UnmappedPolicy::Fault)
        .with_dmcb(Dmcb::new(cfg, factory), 4)
}

/// A bus master with its own clock: every access takes the cycles DSPLINK says (1 + wait
/// states), plus `gap` cycles of "other instructions".
pub struct Cpu {
    pub now: u64,
    pub gap: u64,
}

impl Cpu {
    pub fn read(&mut self, l: &mut DspLink, addr: u32) -> u32 {
        let a = l.read(addr, self.now).unwrap_or_else(|e| panic!("{e}"));
        self.now += 1 + u64::from(a.wait_states) + self.gap;
        a.value
    }
    pub fn write(&mut self, l: &mut DspLink, addr: u32, v: u32) {
        let ws = l.write(addr, v, self.now).unwrap_or_else(|e| panic!("{e}"));
        self.now += 1 + u64::from(ws) + self.gap;
    }
}

/// The seed's set-up (App. B, all three kernels), with AMELIA Control `ctrl_run` (CM6 = 1
/// value; the first write clears CM6) and User Control `uc`. Returns the cycle of the last
/// write (the key), at which the DM starts.
pub fn seed_setup(cpu: &mut Cpu, l: &mut DspLink, ctrl_run: u8, uc: u16) -> u64 {
    let _ = cpu.read(l, DM1_RESET);
    cpu.write(l, DM1_ROUTE, 0x0000);
    cpu.write(l, DM1_INT_MASK, 0x0001_0000);
    cpu.write(l, DM1_AMELIA_CTRL, u32::from(ctrl_run & !0x40) << 16);
    cpu.write(l, DM1_AMELIA_CTRL, u32::from(ctrl_run) << 16);
    cpu.write(l, DM1_USER_CONTROL, u32::from(uc) << 16);
    let t = cpu.now;
    cpu.write(l, DM1_CONFIGURATION, 0xB390_0000);
    t
}

/// What the seed's ISR computes from a bus word: `−(y >> 16) / 16384`.
pub fn isr_volts(word: u32) -> f64 {
    let y = (word as i32) >> 16;
    -(y as f64) / 16384.0
}
