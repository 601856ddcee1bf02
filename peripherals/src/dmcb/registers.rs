//! The PC/DMCB's register interface as the CPU sees it: reads, writes and the offset-7
//! register sequence (the table and the model are in the parent module's doc).

use super::*;

impl Dmcb {
    fn check_low_half(&mut self, now: u64, what: &str, addr_off: u32, value: u32) {
        if value & 0xFFFF != 0 {
            self.warnings.warn(
                now,
                format!(
                    "write of {value:#010x} to {what} ({:#010x}): D15-D0 do not reach the \
                     16-bit PC/DMCB (DSPLINK D31-D16 only), the register gets {:#06x}; was the \
                     value meant to be shifted left by 16?",
                    self.base + addr_off,
                    value >> 16
                ),
            );
        }
    }

    // ----- bus side -----

    /// A CPU read of register `offset` (0..=7) at cycle `now`.
    pub fn read(&mut self, offset: u32, now: u64) -> Result<u32, BoardFault> {
        self.advance(now)?;
        let v16: u16 = match offset {
            reg::CH0_DATA | reg::CH1_DATA => {
                let ch = (offset / 4) as usize;
                if self.unread {
                    self.unread = false;
                    self.counters.read += u64::from(self.latched_sample);
                    if self.latched_sample {
                        self.counters.lost_after_last_read = 0;
                    }
                }
                return Ok(bus_word(self.latched[ch]));
            }
            reg::RESET_TIMER1 => {
                self.reset(now);
                0
            }
            reg::CH2_DATA | reg::CH3_DATA => {
                let ch = if offset == reg::CH2_DATA { 2 } else { 3 };
                self.warnings.warn(
                    now,
                    format!(
                        "read of Ch{ch} data ({:#010x}): the 2-channel Crystal DM has no \
                         channel {ch}; reads 0",
                        self.base + offset
                    ),
                );
                0
            }
            reg::INT_STATUS_MASK => {
                let s = self.int_status & 0b011;
                self.int_status = 0;
                self.counters.status_reads += 1;
                self.update_line(now);
                u16::from(s)
            }
            reg::AMELIA_STATUS_CTRL => {
                let a = self.base + offset;
                self.warnings.warn(
                    now,
                    format!(
                        "read of AMELIA Status ({a:#010x}): its bits are not documented; reads 0"
                    ),
                );
                0
            }
            reg::ROUTE_USER_CONFIG => {
                let a = self.base + offset;
                self.warnings.warn(
                    now,
                    format!("read of {a:#010x} (\"not used\" for reads, Table 4.2); reads 0"),
                );
                0
            }
            _ => 0,
        };
        Ok(u32::from(v16) << 16)
    }

    /// What a read would return, without its side effects (for debuggers and host peeks).
    pub fn peek(&self, offset: u32) -> u32 {
        match offset {
            reg::CH0_DATA => bus_word(self.latched[0]),
            reg::CH1_DATA => bus_word(self.latched[1]),
            reg::INT_STATUS_MASK => u32::from(self.int_status & 0b011) << 16,
            _ => 0,
        }
    }

    /// A CPU write of `value` (register value in D31–D16) to register `offset` at `now`.
    pub fn write(&mut self, offset: u32, value: u32, now: u64) -> Result<(), BoardFault> {
        self.advance(now)?;
        let v = (value >> 16) as u16;
        match offset {
            reg::CH0_DATA | reg::CH1_DATA => {
                self.check_low_half(now, "a Ch output register", offset, value);
                self.out[(offset / 4) as usize] = v as i16;
                self.out_written = true;
                self.counters.dac_writes += 1;
            }
            reg::RESET_TIMER1 => {
                self.check_low_half(now, "Timer1", offset, value);
                self.timer1 = v;
                let a = self.base + offset;
                self.warnings.warn(
                    now,
                    format!(
                        "write to Timer1 ({a:#010x}): not used by the Crystal DM or the \
                         PC/DMCB (seed 4.1.4); no effect"
                    ),
                );
            }
            reg::CH2_DATA | reg::CH3_DATA => {
                let ch = if offset == reg::CH2_DATA { 2 } else { 3 };
                self.warnings.warn(
                    now,
                    format!(
                        "write to Ch{ch} output ({:#010x}): the 2-channel Crystal DM has no \
                         channel {ch}; ignored",
                        self.base + offset
                    ),
                );
            }
            reg::INT_STATUS_MASK => {
                self.check_low_half(now, "Interrupt Mask", offset, value);
                if v & !0b111 != 0 {
                    self.warnings.warn(
                        now,
                        format!("Interrupt Mask {v:#06x}: only bits 2-0 exist; the rest ignored"),
                    );
                }
                if v & 0b100 != 0 {
                    self.warnings.warn(
                        now,
                        "Interrupt Mask bit 2 set: its function is not described (seed 4.1.4); \
                         the emulator never raises it",
                    );
                }
                self.int_mask = (v & 0b111) as u8;
                self.update_line(now);
            }
            reg::AMELIA_STATUS_CTRL => {
                self.check_low_half(now, "AMELIA Control", offset, value);
                if v > 0xFF {
                    self.warnings.warn(
                        now,
                        format!("AMELIA Control {v:#06x}: an 8-bit register; bits 15-8 ignored"),
                    );
                }
                self.write_control(v as u8, now)?;
            }
            reg::ROUTE_USER_CONFIG => {
                self.check_low_half(now, "Route/User Control/Configuration", offset, value);
                self.write_offset7(v, now)?;
            }
            _ => {}
        }
        Ok(())
    }

    fn write_control(&mut self, c: u8, now: u64) -> Result<(), BoardFault> {
        let old = self.control;
        self.control = c;
        let (was, is) = (old & CM6 != 0, c & CM6 != 0);
        match (was, is) {
            (_, false) => {
                // CM6 = 0: DM held in reset.
                if self.run.is_some() {
                    self.int_status = 0;
                    self.update_line(now);
                }
                self.stop();
            }
            (false, true) => {
                self.cm6_started = true;
                self.try_start(now)?;
            }
            (true, true) => {
                if c != old && self.run.is_some() {
                    self.warnings.warn(
                        now,
                        format!(
                            "AMELIA Control changed from {old:#04X} to {c:#04X} while the DM \
                             runs: ignored until the DM is restarted (CM6 = 0, then CM6 = 1)"
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    fn write_offset7(&mut self, v: u16, now: u64) -> Result<(), BoardFault> {
        if v == KEY {
            self.key = true;
            return self.try_start(now);
        }
        let a = self.base + reg::ROUTE_USER_CONFIG;
        let n = self.offset7_writes;
        self.offset7_writes = n.saturating_add(1);
        match n {
            0 => self.route = v,
            1 => {
                self.user_control = Some(v);
                self.try_start(now)?;
            }
            2 => self.warnings.warn(
                now,
                format!(
                    "Configuration write {v:#06X} (3rd write to {a:#010x} since reset) is not \
                     the key {KEY:#06X}: the AMELIA stays locked"
                ),
            ),
            _ => self.warnings.warn(
                now,
                format!(
                    "write {v:#06X} to {a:#010x} after Route, User Control and Configuration \
                     (write no. {}) since the last reset: ignored (read {:#010x} to reset \
                     and configure again)",
                    u32::from(n) + 1,
                    self.base + reg::RESET_TIMER1
                ),
            ),
        }
        Ok(())
    }
}
