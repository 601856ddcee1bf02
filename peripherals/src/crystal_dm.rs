//! The Crystal analog daughter module's A/D conversion (seed §4.1.4; reference
//! `c4x-toolchain-and-board.md` §5.5).
//!
//! Facts used:
//! * 16-bit, two channels sampled simultaneously; inputs span ±2 V (§4.1.4).
//! * "The analog inputs are inverted through a unity gain stage before being presented to the
//!   analog-to-digital converter. As a result, the values read by the C40 have to be inverted
//!   back (multiply by −1)" (§4.1.4), and the kernels compute volts as
//!   `TY = -1*((float)y)/16384` after `y = (y >> 16)` (App. B, C40SDOF.C's ISR). So
//!   16384 codes per volt, and the code is in the upper half word D31–D16 (DSPLINK carries
//!   16-bit data on D16–D31, Table 4.2 / carrier.h).
//!
//! Choices (not documented by the seed, made here):
//! * **Transfer function**: `code = clamp(round(−V · 16384), −32768, 32767)`. Rounding is to
//!   the nearest code with ties away from zero (`f64::round`); a real delta-sigma converter
//!   has no defined tie rule, and exact ties only occur for voltages that are exact multiples
//!   of 1/32768 V, e.g. from volts CSV files.
//! * **Clipping** saturates (no wrap-around): the ADC sees −V, so +2 V at the DM input gives
//!   −32768 (in range) and −2 V gives +32768 → clipped to +32767. The usable input range is
//!   therefore [−32767/16384, +2] V = [−1.99994, +2] V.
//! * **Lower half word**: D15–D0 read as 0. The seed's ISR shifts them away (`>> 16`); the
//!   hardware's value there is unknown.
//! * Non-finite voltages (only possible from a buggy source) convert to code 0.

use crate::bench::{AnalogInput, BenchError, Recorder};

/// Codes per volt (App. B: `volts = −code / 16384`).
pub const CODES_PER_VOLT: f64 = 16384.0;

/// A/D conversion of one input voltage to the 16-bit code the C40 reads.
pub fn adc_code(volts: f64) -> i16 {
    if !volts.is_finite() {
        return 0;
    }
    let x = (-volts * CODES_PER_VOLT).round();
    x.clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
}

/// The 32-bit word a C40 read of `DM1_CHn_IN_DATA` returns: the code in D31–D16, two's
/// complement, D15–D0 zero — so the seed's arithmetic `y >> 16` gives the signed code back.
pub fn bus_word(code: i16) -> u32 {
    u32::from(code as u16) << 16
}

/// The code from a bus word (what `y >> 16` on a `long` gives).
pub fn code_from_bus_word(word: u32) -> i16 {
    ((word as i32) >> 16) as i16
}

/// What the seed's ISR computes from a code: `−code / 16384` volts. Also the voltage a code
/// recording stands for (an exact binary fraction, so `adc_code(code_to_volts(c)) == c`).
pub fn code_to_volts(code: i16) -> f64 {
    -f64::from(code) / CODES_PER_VOLT
}

/// The DM's two input channels: an [`AnalogInput`] behind the A/D converter, optionally
/// recording every conversion. A DM bus device asks it for sample `k`.
pub struct DmInputs {
    source: Box<dyn AnalogInput>,
    recorder: Option<Recorder>,
    last: Option<(u64, [i16; 2])>,
}

impl DmInputs {
    pub fn new(source: Box<dyn AnalogInput>) -> Self {
        DmInputs {
            source,
            recorder: None,
            last: None,
        }
    }

    /// Records every new conversion from now on.
    pub fn with_recorder(mut self, recorder: Recorder) -> Self {
        self.recorder = Some(recorder);
        self
    }

    /// DM sample rate (Hz) of the source.
    pub fn sample_rate(&self) -> f64 {
        self.source.sample_rate()
    }

    /// Converts sample `k` (taken at `t = k/f_s`; `cycle` is the CPU cycle the emulator
    /// assigns to it, kept in the recording): codes `[ch0, ch1]`. Asking for the same `k`
    /// again returns the same codes and records nothing new.
    pub fn convert(&mut self, k: u64, cycle: u64) -> Result<[i16; 2], BenchError> {
        if let Some((lk, c)) = self.last {
            if lk == k {
                return Ok(c);
            }
        }
        let v = self.source.volts(k)?;
        let codes = [adc_code(v[0]), adc_code(v[1])];
        if let Some(r) = self.recorder.as_mut() {
            r.record(k, cycle, codes)?;
        }
        self.last = Some((k, codes));
        Ok(codes)
    }

    /// The two bus words for sample `k` (`[DM1_CH0_IN_DATA, DM1_CH1_IN_DATA]`).
    pub fn bus_words(&mut self, k: u64, cycle: u64) -> Result<[u32; 2], BenchError> {
        let c = self.convert(k, cycle)?;
        Ok([bus_word(c[0]), bus_word(c[1])])
    }

    /// The recorder's in-memory capture, if it keeps one (taken).
    pub fn take_capture(&mut self) -> Option<crate::bench::Capture> {
        self.recorder.as_mut().and_then(Recorder::take_capture)
    }

    /// Ends the run: renames the recording into place.
    pub fn finish(mut self) -> Result<(), BenchError> {
        match self.recorder.take() {
            Some(r) => r.finish(),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_is_zero() {
        assert_eq!(adc_code(f64::NAN), 0);
        assert_eq!(adc_code(f64::INFINITY), 0);
    }
}
