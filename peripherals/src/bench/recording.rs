//! Recordings: playing a WAV/CSV file into the DM instead of the simulation, and recording
//! what the DM converted.
//!
//! Formats (all two-channel; channel 0 = response/accelerometer, channel 1 =
//! excitation/force transducer, as on the DM, App. B):
//!
//! * **WAV** — 16-bit integer PCM, 2 channels. Values are the DM's codes (what the C40 reads
//!   in D31–D16, sign-inverted by the DM's input stage), so full scale ±32768 = ∓2 V. The
//!   header's sample rate must equal the DM rate (see [`InputRecording::allow_rate_mismatch`]).
//! * **CSV, codes** — header `sample,cycle,ch0,ch1`: DM sample index, CPU cycle at which the
//!   sample was taken (informational on playback), signed 16-bit codes. This is what
//!   [`Recorder`] writes. `sample` must count up by one per row (a gap would be lost data).
//! * **CSV, volts** — header `t,ch0_volts,ch1_volts`: time (s) and the voltages at the DM
//!   inputs. Rows are played one per DM sample; `t` must advance by `1/f_s` per row (within
//!   half a sample period), unless the mismatch is allowed.
//!
//! CSV files may have `#` comment lines and spaces around fields. Any malformed line is a
//! [`BenchError::Csv`] naming `file:line`; a malformed WAV is a [`BenchError::Wav`] naming the
//! problem. Files are read as a stream (bounded memory, any length).
//!
//! **A recording shorter than the run** ([`EndOfRecording`]): by default the input ends with
//! [`BenchError::EndOfRecording`] at the first sample past the end — the run must stop, it
//! never continues on made-up data without being told to. `HoldZero` instead feeds 0 V (code
//! 0) on both channels from there on, and [`RecordingSource::exhausted_at`] says from which
//! sample, so a caller can report it.

mod formats;
mod playback;
mod recorder;

use formats::*;
pub use playback::RecordingSource;
pub use recorder::{Capture, Recorder};

use std::fs::File;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{AnalogInput, BenchError};
use crate::crystal_dm;

/// What happens when the run asks for a sample past the end of the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum EndOfRecording {
    /// The input fails with [`BenchError::EndOfRecording`].
    #[default]
    Error,
    /// 0 V on both inputs from then on.
    HoldZero,
    /// [`Error`](Self::Error) for a sample before this index, [`HoldZero`](Self::HoldZero)
    /// from it on. The lab sets it to the samples the kernel's record needs: a seed kernel
    /// disables interrupts once its arrays are full (`INT_DISABLE()` before its
    /// `send_msg`s), so what the DM converts while the host reads is never read by it.
    HoldZeroFrom(u64),
}

/// File format of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordingFormat {
    Wav,
    /// Either CSV flavour; the header tells which.
    Csv,
}

/// A recording to play into the DM.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputRecording {
    pub path: PathBuf,
    /// `None`: from the file extension (`.wav`, `.csv`).
    #[serde(default)]
    pub format: Option<RecordingFormat>,
    #[serde(default)]
    pub on_end: EndOfRecording,
    /// Play a WAV whose header rate, or a volts CSV whose `t` column, disagrees with the DM
    /// rate anyway (sample by sample, i.e. time-scaled). Default: refuse.
    #[serde(default)]
    pub allow_rate_mismatch: bool,
}

impl InputRecording {
    pub fn new(path: impl Into<PathBuf>) -> Self {
        InputRecording {
            path: path.into(),
            format: None,
            on_end: EndOfRecording::Error,
            allow_rate_mismatch: false,
        }
    }

    fn resolved_format(&self) -> Result<RecordingFormat, BenchError> {
        if let Some(f) = self.format {
            return Ok(f);
        }
        let ext = self
            .path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        match ext.as_deref() {
            Some("wav") => Ok(RecordingFormat::Wav),
            Some("csv") => Ok(RecordingFormat::Csv),
            _ => Err(BenchError::Config(format!(
                "{}: cannot tell the recording format from the extension (use .wav or .csv, \
                 or set `format`)",
                self.path.display()
            ))),
        }
    }
}
