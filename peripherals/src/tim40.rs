//! The TIM-40 module's memory as the seed links it (netapi.cfg, C40SDOF.CMD), as a chip
//! [`Board`]: SRAM banks 0/1 at 0x300000 (64K words, local bus), bank 2 at 0x80000000 (32K
//! words, global bus), PEROM at 0x40000000 (32K words), zero wait states. No DSPLINK
//! devices and no host: the IIOF pins stay high. Anything else is a bus error.

use c40_emulator::bus::BusError;
use c40_emulator::chip::{Board, ExtAccess, PlainBank, Reply};

/// One memory region of the module.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub name: &'static str,
    pub base: u32,
    pub words: u32,
}

/// The regions of the minimal module.
pub const REGIONS: [Region; 3] = [
    Region { name: "ERAM0/1 (SRAM banks 0-1, local)", base: 0x0030_0000, words: 0x1_0000 },
    Region { name: "PEROM", base: 0x4000_0000, words: 0x8000 },
    Region { name: "ERAM2 (SRAM bank 2, global)", base: 0x8000_0000, words: 0x8000 },
];

/// Plain zero-wait memory in [`REGIONS`].
pub struct Tim40Board {
    mem: Vec<Vec<u32>>,
}

impl Default for Tim40Board {
    fn default() -> Self {
        Self::new()
    }
}

impl Tim40Board {
    pub fn new() -> Self {
        Tim40Board { mem: REGIONS.iter().map(|r| vec![0; r.words as usize]).collect() }
    }

    #[inline]
    fn locate(&self, addr: u32) -> Option<(usize, usize)> {
        REGIONS.iter().enumerate().find_map(|(i, r)| {
            let off = addr.wrapping_sub(r.base);
            // a bank handed to the chip is empty here
            (off < r.words && (off as usize) < self.mem[i].len()).then_some((i, off as usize))
        })
    }
}

impl Board for Tim40Board {
    #[inline]
    fn read(&mut self, a: &ExtAccess) -> Result<Reply, BusError> {
        match self.locate(a.addr) {
            Some((i, o)) => Ok(Reply { value: self.mem[i][o], waits: 0 }),
            None => Err(BusError::UnmappedRead { addr: a.addr }),
        }
    }

    #[inline]
    fn write(&mut self, a: &ExtAccess, value: u32) -> Result<u64, BusError> {
        match self.locate(a.addr) {
            Some((i, o)) => {
                self.mem[i][o] = value;
                Ok(0)
            }
            None => Err(BusError::UnmappedWrite { addr: a.addr }),
        }
    }

    fn is_plain(&self, _addr: u32) -> bool {
        true
    }

    /// All of the module's memory is plain: the chip takes it (this board then holds none).
    fn take_plain_banks(&mut self) -> Vec<PlainBank> {
        REGIONS
            .iter()
            .zip(self.mem.iter_mut())
            .map(|(r, m)| PlainBank { base: r.base, words: std::mem::take(m) })
            .collect()
    }

    fn peek(&self, addr: u32) -> Option<u32> {
        self.locate(addr).map(|(i, o)| self.mem[i][o])
    }

    fn poke(&mut self, addr: u32, value: u32) -> bool {
        match self.locate(addr) {
            Some((i, o)) => {
                self.mem[i][o] = value;
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use c40_emulator::chip::{AccessKind, ExtBus};

    #[test]
    fn regions_and_faults() {
        let mut b = Tim40Board::new();
        assert!(b.poke(0x30FFFF, 7) && b.poke(0x80007FFF, 8) && b.poke(0x40000000, 9));
        assert!(!b.poke(0x310000, 1) && !b.poke(0x80008000, 1));
        let a = |addr| ExtAccess { cycle: 0, addr, kind: AccessKind::Read, bus: ExtBus::of(addr) };
        assert_eq!(b.read(&a(0x30FFFF)).unwrap(), Reply { value: 7, waits: 0 });
        assert_eq!(b.read(&a(0x1234)), Err(BusError::UnmappedRead { addr: 0x1234 }));
    }
}
