//! Interrupt acceptance (reference `c4x-timing-and-peripherals.md` §6; TMS320C4x User's
//! Guide §7.4, PDF p.182–189). The basics only: requests are latched per vector by
//! [`Cpu::raise_interrupt`] (the board / peripherals call it), checked between
//! instructions, and taken with the documented entry sequence. Latency: `timing`
//! (rule `irq.latency`: acknowledged in a fetch slot, first ISR instruction in E 8 cycles
//! later). Pin sampling and IIF flag bits are the chip's.
//!
//! Acceptance: only at an instruction boundary that is not inside the three slots of a
//! delayed branch nor inside RPTS (from the RPTS instruction to its last repetition) —
//! "interrupts are acknowledged only on fetch boundaries … not during RPTS … not until
//! the delay slots are done" (PDF p.187, S1-187). A maskable request needs ST.GIE = 1 and
//! its enable bit; NMI (vector 1) ignores GIE (PDF p.189). Several pending: the lowest
//! vector number wins (PDF p.182: priority by position in the table).
//!
//! Entry: SP ← SP + 1, mem(SP) ← PC (the return address: the instruction not yet
//! executed); PGIE ← GIE, PCF ← CF, GIE ← 0 (PDF p.189); PC ← mem[IVTP + N] — each table
//! entry is the ISR address (PDF p.182). IDLE is left by the entry; the return address is
//! the instruction after IDLE.

use super::exec::Ctx;
use super::{Cpu, Recorder, Stop};
use crate::bus::Bus;
use crate::regs::{num, St};

/// NMI's vector number (reference timing §6.2).
pub const NMI: u8 = 0x01;
/// Timer 0.
pub const TINT0: u8 = 0x02;
/// IIOF0–IIOF3 are vectors 3–6.
pub const IIOF0: u8 = 0x03;
/// Timer 1.
pub const TINT1: u8 = 0x2B;

/// Enable bit in IIE for internal vector `v`, if it has one: TINT0 → bit 0 (ETINT0,
/// verified by RTEMS/board code), comm-port and DMA vectors 0x0D–0x2A → bit v − 0x0C,
/// TINT1 → bit 31 [UNVERIFIED hypothesis of reference timing §6.2: bit = N − 0x0C;
/// guide p.3-11 not reached].
#[inline]
fn iie_bit(v: u8) -> Option<u32> {
    match v {
        TINT0 => Some(0),
        0x0D..=0x2A => Some((v - 0x0C) as u32),
        TINT1 => Some(31),
        _ => None,
    }
}

/// Enable bit in IIF for IIOFn: EIIOFn = bit 4n+3 (the IIF nibble per pin is FUNCn 4n,
/// TYPEn 4n+1, FLAGn 4n+2, EIIOFn 4n+3 — Helios `c40.m`, the toolchain reference §4.1, and
/// the seed's `load_iif(0x00B0)` = FUNC1|TYPE1|EIIOF1 "IIOF1 level-triggered interrupt";
/// see `crate::regs::Iif`). [UNVERIFIED against the guide's IIF figure, p.3-13.]
#[inline]
fn iif_bit(v: u8) -> Option<u32> {
    match v {
        3..=6 => Some(4 * (v - IIOF0) as u32 + 3),
        _ => None,
    }
}

impl Cpu {
    /// Latch a request for interrupt vector `vector` (0–63; reference timing §6.2 numbers:
    /// 1 NMI, 2 TINT0, 3–6 IIOF0–3, 0x0D–0x24 comm ports, 0x25–0x2A DMA, 0x2B TINT1).
    /// Stays pending until taken or cleared.
    pub fn raise_interrupt(&mut self, vector: u8) {
        if vector < 64 {
            self.irq_pending |= 1u64 << vector;
        }
    }

    /// Withdraw a pending request (a level-triggered source going inactive, or software
    /// clearing a flag).
    pub fn clear_interrupt(&mut self, vector: u8) {
        if vector < 64 {
            self.irq_pending &= !(1u64 << vector);
        }
    }

    /// Pending requests, bit N = vector N.
    pub fn pending_interrupts(&self) -> u64 {
        self.irq_pending
    }

    /// Is vector `v` individually enabled (IIE / IIF bit; NMI always)? GIE not included.
    pub fn interrupt_enabled(&self, v: u8) -> bool {
        if v == NMI {
            return true;
        }
        if let Some(b) = iie_bit(v) {
            return self.r[num::IIE as usize] >> b & 1 != 0;
        }
        if let Some(b) = iif_bit(v) {
            return self.r[num::IIF as usize] >> b & 1 != 0;
        }
        false
    }

    /// The vector that would be taken now, if any.
    pub fn acceptable_interrupt(&self) -> Option<u8> {
        if self.irq_pending == 0 || self.busy {
            return None;
        }
        let gie = self.r[num::ST as usize] & St::GIE.bits() != 0;
        let mut p = self.irq_pending;
        while p != 0 {
            let v = p.trailing_zeros() as u8;
            if (v == NMI || gie) && self.interrupt_enabled(v) {
                return Some(v);
            }
            p &= p - 1;
        }
        None
    }

    pub(crate) fn take_interrupt<B: Bus, R: Recorder>(
        &mut self,
        bus: &mut B,
        rec: &mut R,
        v: u8,
    ) -> Result<(), Stop> {
        let ret = self.pc;
        let ivtp = self.ivtp;
        // Acknowledged in the fetch slot of the instruction that becomes the return
        // address (while IDLE: now). Timing: rule irq.latency.
        let ack = self.next_fetch_cycle() + super::timing::T0;
        self.pipe.entry_begin(ack);
        let mut ctx = Ctx { cpu: self, bus, rec, pc: ret, word: 0 };
        ctx.push(ret)?;
        let target = ctx.load(ivtp.wrapping_add(v as u32))?;
        ctx.save_status_for_trap();
        self.irq_pending &= !(1u64 << v);
        self.idle = false;
        self.pc = target;
        self.pipe.entry_end(ack);
        self.last_ack = ack - super::timing::T0;
        self.cycles = self.pipe.cycles();
        Ok(())
    }
}
