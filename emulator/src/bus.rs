//! The memory interface the CPU reaches memory through.
//!
//! The board (peripherals crate) implements [`Bus`] with its own address decoding; the
//! [`FlatBus`] here is enough for tests and benchmarks: a sparse set of RAM pages.

use thiserror::Error;

/// A failed bus access.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum BusError {
    #[error("read of unmapped address {addr:#010x}")]
    UnmappedRead { addr: u32 },
    #[error("write of unmapped address {addr:#010x}")]
    UnmappedWrite { addr: u32 },
}

/// The path one access takes through the C40 (reference timing §5.1, §2.5, §4).
///
/// The on-chip instruction cache is not a port: it sits in front of the external ports
/// for program fetches and is the CPU's (the CPU asks [`Bus::access_timing`] about a fetch
/// only when the fetch really goes to a bus, i.e. on a cache miss or with the cache
/// disabled; see `cpu::timing`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Port {
    /// On-chip RAM block 0, 0x2FF800–0x2FFBFF: dual-access (2 accesses per cycle).
    Ram0,
    /// On-chip RAM block 1, 0x2FFC00–0x2FFFFF: dual-access.
    Ram1,
    /// On-chip boot-loader ROM (0x000000–0x000FFF while ROMEN = 1): internal, single
    /// cycle, not cached. [`port_of`] never returns it (it assumes ROMEN = 0); the chip
    /// answers it while its ROMEN pin is high (`chip::System::set_romen`, `chip::bootrom`).
    Rom,
    /// The on-chip peripheral bus, 0x100000–0x2FF7FF (memory-interface, timer, comm-port,
    /// DMA registers; the rest reserved).
    Peripheral,
    /// The external local bus (addresses below 0x80000000 outside the on-chip ranges),
    /// with the strobe that serves the address.
    Local(Strobe),
    /// The external global bus (0x80000000–0xFFFFFFFF), with its strobe.
    Global(Strobe),
}

impl Port {
    /// An external bus (local or global): one access per bus cycle, wait states apply,
    /// program fetches from it go through the instruction cache.
    #[inline(always)]
    pub const fn is_external(self) -> bool {
        matches!(self, Port::Local(_) | Port::Global(_))
    }
}

/// The two memory strobes of each external bus (STRB0, STRB1; reference timing §4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strobe {
    Strb0,
    Strb1,
}

/// What an access is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AccessKind {
    /// Program fetch (F stage).
    Fetch,
    /// Data read (R stage; also the pop of a return, the interrupt-vector read).
    Read,
    /// Data write (E stage; also the pushes of CALL/TRAP/interrupt entry).
    Write,
    /// The IACK instruction's dummy read (IACK pin asserted; reference timing §6.7).
    Iack,
}

/// How an access is served: the port, and the wait states it adds (0 = the 1-cycle
/// access; an access costs `1 + wait` cycles of its bus, reference timing §3, §4.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct AccessTiming {
    pub port: Port,
    /// Wait states: from the strobe's SWW/WTCNT fields and/or the device's RDY.
    pub wait: u32,
}

impl AccessTiming {
    /// `port` with no wait states.
    #[inline(always)]
    pub const fn zero_wait(port: Port) -> Self {
        AccessTiming { port, wait: 0 }
    }
}

/// The on-chip RAM block of `addr`, if it is in on-chip RAM (the CPU's own decode: the
/// RAM blocks are fixed on the chip, so the CPU classifies these without asking the bus).
#[inline(always)]
pub const fn ram_block(addr: u32) -> Option<Port> {
    if addr.wrapping_sub(0x002F_F800) < 0x800 {
        Some(if addr & 0x400 == 0 { Port::Ram0 } else { Port::Ram1 })
    } else {
        None
    }
}

/// The default classifier: the port of `addr` from the TMS320C40 memory map (reference
/// timing §5.1), STRB0 for every external address (the memory-interface control
/// registers' STRB ACTIVE field, which can hand part of each bus's range to STRB1, is the
/// chip's: `chip` overrides [`Bus::access_timing`]). Boot ROM is taken as disabled
/// (ROMEN = 0; the chip maps `chip::bootrom` itself when ROMEN is high), so
/// 0x000000–0x0FFFFF is local memory.
///
/// | range | port |
/// |---|---|
/// | 0x00000000–0x000FFFFF | local bus |
/// | 0x00100000–0x002FF7FF | peripheral bus |
/// | 0x002FF800–0x002FFBFF | RAM block 0 |
/// | 0x002FFC00–0x002FFFFF | RAM block 1 |
/// | 0x00300000–0x7FFFFFFF | local bus |
/// | 0x80000000–0xFFFFFFFF | global bus |
#[inline(always)]
pub const fn port_of(addr: u32) -> Port {
    if addr >= 0x8000_0000 {
        Port::Global(Strobe::Strb0)
    } else if let Some(p) = ram_block(addr) {
        p
    } else if addr.wrapping_sub(0x0010_0000) < 0x002F_F800 - 0x0010_0000 {
        Port::Peripheral
    } else {
        Port::Local(Strobe::Strb0)
    }
}

/// Word-addressed 32-bit memory as the CPU sees it.
///
/// # Timing protocol (for boards and the chip)
/// - [`Bus::access_timing`] is asked once per access that leaves the CPU core: every data
///   access outside the on-chip RAM blocks (the CPU classifies those itself with
///   [`ram_block`]) and every program fetch that really goes to a bus (a fetch from
///   on-chip RAM never asks; an external fetch asks only when the instruction cache
///   misses or is disabled). It is asked **before** the access itself
///   ([`Bus::read`] / [`Bus::write`] / [`Bus::fetch`] / [`Bus::iack`]), and its answer
///   only affects cycle counts, never values. One exception: under RPTS the parallel
///   multiply-add reuses an answer for a **local- or global-bus** address for the rest of
///   its 1024-word page until the repeat ends (the memory-interface configuration
///   cannot change in between); peripheral-bus accesses are always asked. So the answer
///   for external memory should depend on the address range and the configuration, not
///   on the individual word. Second exception, program fetches: the timing model reuses
///   a **local- or global-bus** fetch answer for the rest of its 1024-word page, and the
///   answers a recorded path got (its path replay), within one call of `Cpu::run` /
///   `run_cycles` until the next peripheral-bus write; and across calls while
///   [`Bus::timing_epoch`] returns the same `Some` value, for the addresses
///   [`Bus::timing_stable`] names. So a fetch answer may change only through a
///   peripheral-bus write, or between calls (a bus whose epoch is `None`: the default),
///   or with a new epoch.
/// - [`Bus::set_now`] is called right before each `access_timing` with the model's
///   estimate of the cycle in which the access happens, counted like `Cpu::cycles`:
///   fetches their F slot; data reads the cycle the previous instruction's E ended (the
///   R cycle in a steady pipeline), writes one later, a second access of the same
///   instruction one later again. Conflicts and wait states of the instruction itself
///   can move the real cycle by a few. It is called only on those same slow-path
///   accesses, so a board that needs the time of a peripheral or external access (a
///   timer counter read, a FIFO) gets it without the fast path paying.
pub trait Bus {
    /// Program fetch of the word at `addr`.
    fn fetch(&mut self, addr: u32) -> Result<u32, BusError> {
        self.read(addr)
    }
    /// Data read of the word at `addr`.
    fn read(&mut self, addr: u32) -> Result<u32, BusError>;
    /// Data write of `value` to `addr`.
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError>;
    /// The IACK instruction: a dummy read of its operand address while the IACK pin is
    /// asserted (reference timing §6.7). Boards that decode IACK override this; the
    /// default is a plain read whose value is discarded.
    fn iack(&mut self, addr: u32) -> Result<(), BusError> {
        self.read(addr).map(|_| ())
    }
    /// The fast data path (cpu::timing::memory, `Pipe::read_plain`): a data read of a
    /// word with no effect beyond its value (memory that is neither a device nor watched),
    /// answered with the same [`AccessTiming`] `access_timing` would give, in one lookup;
    /// `None` (nothing done) sends the access down the full path (`set_now`,
    /// `access_timing`, `read`). The timing of an on-chip RAM word is not used (the CPU
    /// classifies those itself). Default: always the full path.
    #[inline(always)]
    fn read_plain(&mut self, addr: u32) -> Option<(u32, AccessTiming)> {
        let _ = addr;
        None
    }
    /// A program fetch of `addr` that has no effect beyond its value (memory that is no
    /// device), or `None` (nothing done: the caller then makes the full [`Bus::fetch`]).
    /// The replayed step (`cpu/replay_step.rs`) fetches through it, so that giving up
    /// on a step after its fetch leaves nothing done twice. Default: always `None`.
    #[inline(always)]
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        let _ = addr;
        None
    }
    /// [`Bus::read_plain`] for a data write (`None`: nothing written).
    #[inline(always)]
    fn write_plain(&mut self, addr: u32, value: u32) -> Option<AccessTiming> {
        let _ = (addr, value);
        None
    }
    /// How the access `kind` to `addr` is served (see the trait doc for when it is
    /// asked). Default: [`port_of`]'s port, no wait states.
    #[inline(always)]
    fn access_timing(&mut self, addr: u32, kind: AccessKind) -> AccessTiming {
        let _ = kind;
        AccessTiming::zero_wait(port_of(addr))
    }
    /// The cycle of the access about to be made (see the trait doc). Default: ignored.
    #[inline(always)]
    fn set_now(&mut self, cycle: u64) {
        let _ = cycle;
    }
    /// Cycle-bounded runs ([`crate::cpu::Cpu::run_until`], `cpu::hooks`): the cycle at
    /// which the next step starts. Default: ignored.
    #[inline(always)]
    fn set_cycle(&mut self, cycle: u64) {
        let _ = cycle;
    }
    /// Cycle-bounded runs: no step may start at or after this cycle (re-read before every
    /// step). Default: never.
    #[inline(always)]
    fn deadline(&self) -> u64 {
        u64::MAX
    }
    /// Names the configuration the fetch answers of [`Bus::timing_stable`] addresses
    /// depend on (see the timing protocol): while it returns the same `Some` value
    /// between two calls, those answers have not changed. It must change whenever they
    /// may (a memory-interface control write, a remap), and two configurations the CPU
    /// may meet must never share a value. `None` (the default): any answer may change
    /// between any two calls.
    #[inline(always)]
    fn timing_epoch(&self) -> Option<u64> {
        None
    }
    /// Whether the fetch answer for `addr` holds as long as [`Bus::timing_epoch`] does
    /// (asked only for local- and global-bus addresses, and only when the epoch is
    /// `Some`). Default: yes.
    #[inline(always)]
    fn timing_stable(&self, addr: u32) -> bool {
        let _ = addr;
        true
    }
    /// Cycle-bounded runs: extra cycles the last step spent waiting on the bus (READY),
    /// reset by reading. Default: none.
    #[inline(always)]
    fn take_stall(&mut self) -> u64 {
        0
    }
}

const PAGE_BITS: u32 = 12;
const PAGE_WORDS: usize = 1 << PAGE_BITS;
/// Pages in the 32-bit space.
const PAGES: usize = 1 << (32 - PAGE_BITS);

type Page = [u32; PAGE_WORDS];

/// Sparse flat RAM: any address may be mapped in 4K-word pages; reads of unmapped
/// addresses fail unless `auto_map` is set (then they read 0 and writes map the page).
///
/// The page table is one flat array of 2^20 page pointers (8 MiB of address space,
/// allocated zeroed, so only the parts touched become resident): a lookup is one indexed
/// load and no hashing, because the execute loop fetches every instruction through here.
/// The pages themselves are owned by `owned`; the table holds raw pointers into them so
/// that dropping the bus does not walk the 2^20 entries.
pub struct FlatBus {
    table: Box<[*mut Page; PAGES]>,
    owned: Vec<Box<Page>>,
    auto_map: bool,
}

// SAFETY: the raw pointers in `table` point only into the boxes in `owned`, which the bus
// owns exclusively; moving the bus to another thread moves that ownership with it.
unsafe impl Send for FlatBus {}

impl Default for FlatBus {
    fn default() -> Self {
        Self::new()
    }
}

fn empty_table() -> Box<[*mut Page; PAGES]> {
    // `vec![null; n]` of a zero-representable type allocates zeroed memory (no 8 MiB
    // write).
    match vec![std::ptr::null_mut(); PAGES].into_boxed_slice().try_into() {
        Ok(b) => b,
        Err(_) => unreachable!("length is PAGES"),
    }
}

impl FlatBus {
    /// Every address is RAM (pages appear on first write, unwritten words read 0).
    pub fn new() -> Self {
        FlatBus { table: empty_table(), owned: Vec::new(), auto_map: true }
    }

    /// Only explicitly mapped ranges exist; other accesses fail.
    pub fn strict() -> Self {
        FlatBus { table: empty_table(), owned: Vec::new(), auto_map: false }
    }

    /// Map `len` words of zeroed RAM starting at `base`.
    pub fn map(&mut self, base: u32, len: u32) {
        let mut a = base as u64;
        let end = base as u64 + len as u64;
        while a < end {
            self.page_mut(a as u32);
            a = ((a >> PAGE_BITS) + 1) << PAGE_BITS;
        }
    }

    /// Store `words` at `base` (maps the pages).
    pub fn load(&mut self, base: u32, words: &[u32]) {
        for (i, w) in words.iter().enumerate() {
            let a = base.wrapping_add(i as u32);
            self.page_mut(a)[(a as usize) & (PAGE_WORDS - 1)] = *w;
        }
    }

    /// Read without side effects (unmapped reads 0).
    pub fn peek(&self, addr: u32) -> u32 {
        self.page(addr).map_or(0, |p| p[(addr as usize) & (PAGE_WORDS - 1)])
    }

    /// True if the page holding `addr` is mapped.
    pub fn is_mapped(&self, addr: u32) -> bool {
        self.page(addr).is_some()
    }

    #[inline(always)]
    fn page(&self, addr: u32) -> Option<&Page> {
        let p = self.table[(addr >> PAGE_BITS) as usize];
        // SAFETY: non-null entries point into boxes of `self.owned`, alive as long as self;
        // the shared borrow of self excludes writers.
        unsafe { p.as_ref() }
    }

    #[inline(always)]
    fn page_existing_mut(&mut self, addr: u32) -> Option<&mut Page> {
        let p = self.table[(addr >> PAGE_BITS) as usize];
        // SAFETY: as in `page`; the exclusive borrow of self makes this the only access.
        unsafe { p.as_mut() }
    }

    fn page_mut(&mut self, addr: u32) -> &mut Page {
        let slot = (addr >> PAGE_BITS) as usize;
        if self.table[slot].is_null() {
            let mut b: Box<Page> = Box::new([0; PAGE_WORDS]);
            self.table[slot] = &mut *b as *mut Page;
            self.owned.push(b);
        }
        // SAFETY: the entry is non-null and points into a box of `self.owned` (a Box's
        // contents never move when the Vec holding it reallocates).
        unsafe { &mut *self.table[slot] }
    }
}

impl Bus for FlatBus {
    /// Every answer is [`port_of`]'s with no wait states, for ever.
    #[inline(always)]
    fn timing_epoch(&self) -> Option<u64> {
        Some(0)
    }

    /// Every word of a flat bus is plain memory.
    #[inline(always)]
    fn fetch_pure(&mut self, addr: u32) -> Option<u32> {
        self.page(addr).map(|p| p[(addr as usize) & (PAGE_WORDS - 1)])
    }

    #[inline(always)]
    fn read(&mut self, addr: u32) -> Result<u32, BusError> {
        match self.page(addr) {
            Some(p) => Ok(p[(addr as usize) & (PAGE_WORDS - 1)]),
            None if self.auto_map => Ok(0),
            None => Err(BusError::UnmappedRead { addr }),
        }
    }

    #[inline(always)]
    fn write(&mut self, addr: u32, value: u32) -> Result<(), BusError> {
        let auto = self.auto_map;
        match self.page_existing_mut(addr) {
            Some(p) => {
                p[(addr as usize) & (PAGE_WORDS - 1)] = value;
                Ok(())
            }
            None if auto => {
                self.page_mut(addr)[(addr as usize) & (PAGE_WORDS - 1)] = value;
                Ok(())
            }
            None => Err(BusError::UnmappedWrite { addr }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_bus_maps_and_faults() {
        let mut b = FlatBus::strict();
        assert_eq!(b.read(5), Err(BusError::UnmappedRead { addr: 5 }));
        assert_eq!(b.write(5, 1), Err(BusError::UnmappedWrite { addr: 5 }));
        b.map(0x1000, 0x2000);
        assert!(b.is_mapped(0x2FFF) && !b.is_mapped(0x3000));
        b.write(0x2FFF, 7).unwrap();
        assert_eq!(b.read(0x2FFF), Ok(7));
        let mut a = FlatBus::new();
        assert_eq!(a.read(0xFFFF_FFFF), Ok(0));
        a.write(0xFFFF_FFFF, 9).unwrap();
        a.load(0x8000_0000, &[1, 2, 3]);
        assert_eq!((a.peek(0xFFFF_FFFF), a.peek(0x8000_0002)), (9, 3));
    }
}
