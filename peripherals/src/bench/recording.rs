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

enum Frames {
    Wav {
        samples: hound::WavIntoSamples<BufReader<File>, i16>,
        promised_frames: u64,
    },
    Csv {
        lines: CsvLines,
        volts: bool,
        prev_sample: Option<i64>,
        prev_cycle: Option<u64>,
        first_cycle: Option<u64>,
        t0: Option<f64>,
        prev_t: Option<f64>,
    },
}

/// A recording played into the DM, one row (frame) per DM sample.
pub struct RecordingSource {
    path: PathBuf,
    fs: f64,
    frames: Frames,
    on_end: EndOfRecording,
    allow_rate_mismatch: bool,
    /// Next frame index the reader will deliver.
    next_frame: u64,
    /// Frame read ahead at open (so that an empty or malformed start fails at open).
    lookahead: Option<[f64; 2]>,
    last: Option<(u64, [f64; 2])>,
    /// Number of frames in the file, once its end has been reached.
    end: Option<u64>,
    file_rate: Option<f64>,
}

impl std::fmt::Debug for RecordingSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordingSource")
            .field("path", &self.path)
            .field("fs", &self.fs)
            .field("next_frame", &self.next_frame)
            .field("end", &self.end)
            .finish()
    }
}

fn csv_err(path: &Path, line: u64, msg: impl Into<String>) -> BenchError {
    BenchError::Csv {
        path: path.to_path_buf(),
        line,
        msg: msg.into(),
    }
}

/// A `hound` error as a sentence a user can act on (hound's own texts are terse:
/// "Failed to read enough bytes.", "no RIFF tag found").
fn hound_sentence(e: &hound::Error) -> String {
    match e {
        hound::Error::IoError(io) if hound_short_read(io) => {
            "the file ends before its header or data chunk is complete (truncated?)".into()
        }
        hound::Error::IoError(io) => {
            let s = io.to_string();
            s.find(" (os error").map_or(s.clone(), |i| s[..i].to_string())
        }
        hound::Error::FormatError(m) => format!("the file is not a valid WAV file ({})", m.trim_end_matches('.')),
        hound::Error::TooWide => "its samples are wider than 16 bits".into(),
        hound::Error::UnfinishedSample => "its data chunk ends inside a sample".into(),
        hound::Error::Unsupported => "it uses a WAV feature this reader does not support (compressed or extensible format)".into(),
        hound::Error::InvalidSampleFormat => "its sample format does not match its header".into(),
    }
}

/// A read that found the file shorter than its structure says (hound reports it as an
/// `Other` error with its own text, or as end of file).
fn hound_short_read(io: &std::io::Error) -> bool {
    io.kind() == std::io::ErrorKind::UnexpectedEof || io.to_string().starts_with("Failed to read enough bytes")
}

fn wav_err(path: &Path, msg: impl Into<String>) -> BenchError {
    BenchError::Wav {
        path: path.to_path_buf(),
        msg: msg.into(),
    }
}

/// A minimal line reader for the two CSV layouts. (The `csv` crate was tried: it miscounts
/// line numbers after `#` comment and blank lines, and errors must name the exact
/// `file:line`.) Plain comma-separated fields, surrounding spaces trimmed, no quoting (every
/// field here is a number); blank lines and lines starting with `#` are skipped; a line may
/// be at most 4 KiB, so memory stays bounded on any input.
struct CsvLines {
    reader: BufReader<File>,
    buf: String,
    line: u64,
}

const MAX_LINE: u64 = 4096;

impl CsvLines {
    /// The next non-blank, non-comment line: `(line number, fields)`; `None` at end of file.
    fn next(&mut self, path: &Path) -> Result<Option<(u64, Vec<&str>)>, BenchError> {
        use std::io::{BufRead, Read};
        loop {
            self.buf.clear();
            self.line += 1;
            let n = (&mut self.reader)
                .take(MAX_LINE + 1)
                .read_line(&mut self.buf)
                .map_err(|e| match e.kind() {
                    std::io::ErrorKind::InvalidData => csv_err(path, self.line, "not valid UTF-8"),
                    _ => BenchError::Io {
                        path: path.to_path_buf(),
                        source: e,
                    },
                })?;
            if n == 0 {
                return Ok(None);
            }
            if n as u64 > MAX_LINE {
                return Err(csv_err(
                    path,
                    self.line,
                    format!("line longer than {MAX_LINE} bytes"),
                ));
            }
            let t = self.buf.trim();
            if t.is_empty() || t.starts_with('#') {
                continue;
            }
            return Ok(Some((
                self.line,
                self.buf.trim().split(',').map(str::trim).collect(),
            )));
        }
    }
}

impl RecordingSource {
    /// Opens `rec` for playback at DM rate `fs`; reads the header and the first frame.
    pub fn open(rec: &InputRecording, fs: f64) -> Result<Self, BenchError> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(BenchError::Config(format!(
                "DM sample rate {fs} Hz must be > 0"
            )));
        }
        let path = rec.path.clone();
        let (frames, file_rate) = match rec.resolved_format()? {
            RecordingFormat::Wav => {
                let reader = hound::WavReader::open(&path).map_err(|e| match e {
                    hound::Error::IoError(io) if !hound_short_read(&io) => BenchError::Io {
                        path: path.clone(),
                        source: io,
                    },
                    other => wav_err(&path, format!("not a readable WAV file: {}", hound_sentence(&other))),
                })?;
                let spec = reader.spec();
                if spec.channels != 2 {
                    return Err(wav_err(
                        &path,
                        format!(
                            "{} channel(s); the DM recording format has 2",
                            spec.channels
                        ),
                    ));
                }
                if spec.sample_format != hound::SampleFormat::Int || spec.bits_per_sample != 16 {
                    return Err(wav_err(
                        &path,
                        format!(
                            "{}-bit {:?} samples; the DM recording format is 16-bit integer PCM",
                            spec.bits_per_sample, spec.sample_format
                        ),
                    ));
                }
                let promised_frames = u64::from(reader.len()) / 2;
                let rate = f64::from(spec.sample_rate);
                (
                    Frames::Wav {
                        samples: reader.into_samples::<i16>(),
                        promised_frames,
                    },
                    Some(rate),
                )
            }
            RecordingFormat::Csv => {
                let f = File::open(&path).map_err(|e| BenchError::Io {
                    path: path.clone(),
                    source: e,
                })?;
                let mut lines = CsvLines {
                    reader: BufReader::new(f),
                    buf: String::new(),
                    line: 0,
                };
                let (line, header) = match lines.next(&path)? {
                    Some((l, h)) => (
                        l,
                        h.iter().map(|f| f.to_ascii_lowercase()).collect::<Vec<_>>(),
                    ),
                    None => return Err(csv_err(&path, 1, "empty file: no header line")),
                };
                let volts = match header.iter().map(String::as_str).collect::<Vec<_>>()[..] {
                    ["sample", "cycle", "ch0", "ch1"] => false,
                    ["t", "ch0_volts", "ch1_volts"] => true,
                    _ => {
                        return Err(csv_err(
                            &path,
                            line,
                            format!(
                                "header `{}` is neither `sample,cycle,ch0,ch1` (DM codes) nor \
                                 `t,ch0_volts,ch1_volts` (volts)",
                                header.join(",")
                            ),
                        ));
                    }
                };
                (
                    Frames::Csv {
                        lines,
                        volts,
                        prev_sample: None,
                        prev_cycle: None,
                        first_cycle: None,
                        t0: None,
                        prev_t: None,
                    },
                    None,
                )
            }
        };
        if let Some(r) = file_rate {
            if !rec.allow_rate_mismatch && (r - fs).abs() > 1e-3 * fs {
                return Err(wav_err(
                    &path,
                    format!(
                        "recorded at {r} Hz but the DM samples at {fs} Hz (allow_rate_mismatch, \
                         `c40emu run --input-any-rate`, plays it sample by sample anyway)"
                    ),
                ));
            }
        }
        let mut src = RecordingSource {
            path,
            fs,
            frames,
            on_end: rec.on_end,
            allow_rate_mismatch: rec.allow_rate_mismatch,
            next_frame: 0,
            lookahead: None,
            last: None,
            end: None,
            file_rate,
        };
        match src.read_frame()? {
            Some(v) => src.lookahead = Some(v),
            None => {
                return Err(match src.frames {
                    Frames::Wav { .. } => wav_err(&src.path, "no samples in the data chunk"),
                    Frames::Csv { .. } => csv_err(&src.path, 1, "header only, no samples"),
                });
            }
        }
        Ok(src)
    }

    /// Reads the whole recording once, as playback would, and returns its number of frames:
    /// every malformed row or chunk comes back as the same [`BenchError`] playback would give
    /// (`file:line` for CSV), before any run starts. The rate is not checked (playback checks
    /// it against the DM rate when the DM starts): the WAV header's and the volts CSV's `t`
    /// column are accepted as they are. Bounded memory, any length.
    pub fn check(rec: &InputRecording) -> Result<u64, BenchError> {
        let mut r = rec.clone();
        r.allow_rate_mismatch = true;
        Self::check_at(&r, 4000.0)
    }

    /// [`check`](Self::check) at DM rate `fs`, the rate checked too (the WAV header's, a
    /// volts CSV's `t` column) unless `rec.allow_rate_mismatch`.
    pub fn check_at(rec: &InputRecording, fs: f64) -> Result<u64, BenchError> {
        let mut src = RecordingSource::open(rec, fs)?;
        let mut n = 0u64;
        while src.frame()?.is_some() {
            n += 1;
        }
        Ok(n)
    }

    /// Sample rate stated in the file (WAV header), if any.
    pub fn file_rate(&self) -> Option<f64> {
        self.file_rate
    }

    /// The recording's sample rate as far as the frames read so far show it: the WAV
    /// header's; for a codes CSV, `(n−1)·f_H1 / (last cycle − first cycle)` (the `cycle`
    /// column is the C40's H1 cycle of each conversion, ⌊k·f_H1/f_s⌋, so this is exact to
    /// ~1 cycle over the whole file); for a volts CSV, `(n−1)/(t_last − t_first)`.
    fn rate_so_far(&self) -> Option<f64> {
        if self.file_rate.is_some() {
            return self.file_rate;
        }
        let n = self.next_frame;
        match &self.frames {
            Frames::Csv { volts: false, first_cycle: Some(a), prev_cycle: Some(b), .. } if b > a => {
                Some((n - 1) as f64 * crate::dmcb::F_H1_HZ as f64 / (b - a) as f64)
            }
            Frames::Csv { volts: true, t0: Some(a), prev_t: Some(b), .. } if b > a => {
                Some((n - 1) as f64 / (b - a))
            }
            _ => None,
        }
    }

    /// Reads a whole recording for off-line analysis (`c40emu identify`), keeping every
    /// `every`-th frame starting at frame `phase` (at most `max_kept` of them: more is an
    /// error, memory stays bounded). Returns the kept frames (volts at the DM inputs,
    /// `[ch0 response, ch1 excitation]`), the number of frames in the file, and its rate
    /// ([`Self::file_rate`] or what the `cycle`/`t` column shows; `None` for a one-frame
    /// CSV).
    pub fn read_decimated(
        rec: &InputRecording,
        every: u64,
        phase: u64,
        max_kept: usize,
    ) -> Result<(Vec<[f64; 2]>, u64, Option<f64>), BenchError> {
        if every == 0 || phase >= every {
            return Err(BenchError::Config(format!(
                "decimation {every} with phase {phase}: need every ≥ 1 and phase < every"
            )));
        }
        let mut r = rec.clone();
        r.allow_rate_mismatch = true;
        let mut src = RecordingSource::open(&r, 4000.0)?;
        let mut kept = Vec::new();
        let mut n = 0u64;
        while let Some(v) = src.frame()? {
            if n % every == phase {
                if kept.len() >= max_kept {
                    return Err(BenchError::Config(format!(
                        "{}: more than {max_kept} frames to keep; decimate more",
                        rec.path.display()
                    )));
                }
                kept.push(v);
            }
            n += 1;
        }
        Ok((kept, n, src.rate_so_far()))
    }

    /// The rate and length of a recording without keeping its frames (one streaming pass).
    pub fn rate_and_len(rec: &InputRecording) -> Result<(u64, Option<f64>), BenchError> {
        let mut r = rec.clone();
        r.allow_rate_mismatch = true;
        let mut src = RecordingSource::open(&r, 4000.0)?;
        let mut n = 0u64;
        while src.frame()?.is_some() {
            n += 1;
        }
        Ok((n, src.rate_so_far()))
    }

    /// With [`EndOfRecording::HoldZero`]: the first sample index that got 0 V instead of
    /// recorded data (`None` while the recording lasts).
    pub fn exhausted_at(&self) -> Option<u64> {
        self.end
            .filter(|&n| self.last.map(|(k, _)| k >= n).unwrap_or(false))
    }

    /// Reads the next frame as DM input voltages; `Ok(None)` at a clean end of file.
    fn read_frame(&mut self) -> Result<Option<[f64; 2]>, BenchError> {
        let frame = self.next_frame;
        let out = match &mut self.frames {
            Frames::Wav {
                samples,
                promised_frames,
            } => {
                let mut pair = [0i16; 2];
                for (i, slot) in pair.iter_mut().enumerate() {
                    match samples.next() {
                        None if i == 0 => return Ok(None),
                        None => {
                            return Err(wav_err(
                                &self.path,
                                format!("the data chunk ends in the middle of frame {frame}"),
                            ));
                        }
                        Some(Ok(v)) => *slot = v,
                        Some(Err(e)) => {
                            return Err(wav_err(
                                &self.path,
                                format!(
                                    "truncated or unreadable data at frame {frame} (the header \
                                     promises {promised_frames} frames): {}",
                                    hound_sentence(&e)
                                ),
                            ));
                        }
                    }
                }
                [
                    crystal_dm::code_to_volts(pair[0]),
                    crystal_dm::code_to_volts(pair[1]),
                ]
            }
            Frames::Csv {
                lines,
                volts,
                prev_sample,
                prev_cycle,
                first_cycle,
                t0,
                prev_t,
            } => {
                let path = &self.path;
                let Some((line, fields)) = lines.next(path)? else {
                    return Ok(None);
                };
                let want = if *volts { 3 } else { 4 };
                if fields.len() != want {
                    return Err(csv_err(
                        path,
                        line,
                        format!("{} fields where the header has {want}", fields.len()),
                    ));
                }
                let field = |i: usize| fields.get(i).copied().unwrap_or("");
                if *volts {
                    let num = |i: usize, name: &str| -> Result<f64, BenchError> {
                        let s = field(i);
                        match s.parse::<f64>() {
                            Ok(v) if v.is_finite() => Ok(v),
                            _ => Err(csv_err(
                                path,
                                line,
                                format!("{name} = `{s}` is not a finite number"),
                            )),
                        }
                    };
                    let t = num(0, "t")?;
                    let v0 = num(1, "ch0_volts")?;
                    let v1 = num(2, "ch1_volts")?;
                    if let Some(p) = *prev_t {
                        if t <= p {
                            return Err(csv_err(
                                path,
                                line,
                                format!("t = {t} does not increase (previous {p})"),
                            ));
                        }
                    }
                    let start = *t0.get_or_insert(t);
                    let expect = start + frame as f64 / self.fs;
                    if !self.allow_rate_mismatch && (t - expect).abs() > 0.5 / self.fs {
                        return Err(csv_err(
                            path,
                            line,
                            format!(
                                "t = {t} s but row {frame} plays at {expect} s at the DM rate of {} Hz \
                                 (allow_rate_mismatch, `c40emu run --input-any-rate`, plays it sample by sample anyway)",
                                self.fs
                            ),
                        ));
                    }
                    *prev_t = Some(t);
                    [v0, v1]
                } else {
                    let int = |i: usize, name: &str| -> Result<i64, BenchError> {
                        let s = field(i);
                        s.parse::<i64>().map_err(|_| {
                            csv_err(path, line, format!("{name} = `{s}` is not an integer"))
                        })
                    };
                    let sample = int(0, "sample")?;
                    let cycle = int(1, "cycle")?;
                    let code = |i: usize, name: &str| -> Result<i16, BenchError> {
                        let v = int(i, name)?;
                        i16::try_from(v).map_err(|_| {
                            csv_err(
                                path,
                                line,
                                format!("{name} = {v} is outside the 16-bit code range"),
                            )
                        })
                    };
                    let c0 = code(2, "ch0")?;
                    let c1 = code(3, "ch1")?;
                    if sample < 0 || cycle < 0 {
                        return Err(csv_err(path, line, "sample and cycle must be ≥ 0"));
                    }
                    if let Some(p) = *prev_sample {
                        if sample != p + 1 {
                            return Err(csv_err(
                                path,
                                line,
                                format!("sample {sample} follows sample {p}: samples must count up by one"),
                            ));
                        }
                    }
                    if let Some(pc) = *prev_cycle {
                        if (cycle as u64) < pc {
                            return Err(csv_err(
                                path,
                                line,
                                format!("cycle {cycle} goes back (previous {pc})"),
                            ));
                        }
                    }
                    *prev_sample = Some(sample);
                    *prev_cycle = Some(cycle as u64);
                    first_cycle.get_or_insert(cycle as u64);
                    [crystal_dm::code_to_volts(c0), crystal_dm::code_to_volts(c1)]
                }
            }
        };
        self.next_frame += 1;
        Ok(Some(out))
    }

    fn frame(&mut self) -> Result<Option<[f64; 2]>, BenchError> {
        if let Some(v) = self.lookahead.take() {
            return Ok(Some(v));
        }
        if self.end.is_some() {
            return Ok(None);
        }
        let f = self.read_frame()?;
        if f.is_none() {
            self.end = Some(self.next_frame);
        }
        Ok(f)
    }
}

impl AnalogInput for RecordingSource {
    fn sample_rate(&self) -> f64 {
        self.fs
    }

    fn volts(&mut self, k: u64) -> Result<[f64; 2], BenchError> {
        if let Some((lk, v)) = self.last {
            if k == lk {
                return Ok(v);
            }
            if k < lk {
                return Err(BenchError::Rewind { k, last: lk });
            }
        }
        let mut j = self.last.map(|(lk, _)| lk + 1).unwrap_or(0);
        loop {
            let v = match self.frame()? {
                Some(v) => v,
                None => {
                    let samples = self.end.unwrap_or(j);
                    match self.on_end {
                        EndOfRecording::HoldZeroFrom(n) if k >= n => [0.0, 0.0],
                        EndOfRecording::Error | EndOfRecording::HoldZeroFrom(_) => {
                            return Err(BenchError::EndOfRecording {
                                path: self.path.clone(),
                                samples,
                                k,
                            });
                        }
                        EndOfRecording::HoldZero => [0.0, 0.0],
                    }
                }
            };
            if j == k {
                self.last = Some((k, v));
                return Ok(v);
            }
            j += 1;
        }
    }
}

/// A file being written under a temporary name, renamed into place by `commit`.
struct Pending {
    tmp: PathBuf,
    dest: PathBuf,
}

impl Pending {
    fn new(dest: &Path) -> Result<Self, BenchError> {
        let name = dest
            .file_name()
            .ok_or_else(|| BenchError::Config(format!("{}: not a file name", dest.display())))?;
        let tmp = dest.with_file_name(format!(
            ".{}.{}.tmp",
            name.to_string_lossy(),
            std::process::id()
        ));
        Ok(Pending {
            tmp,
            dest: dest.to_path_buf(),
        })
    }

    fn io(&self, e: std::io::Error) -> BenchError {
        BenchError::Io {
            path: self.tmp.clone(),
            source: e,
        }
    }

    fn commit(&mut self) -> Result<(), BenchError> {
        std::fs::rename(&self.tmp, &self.dest).map_err(|e| BenchError::Io {
            path: self.dest.clone(),
            source: e,
        })?;
        self.tmp = PathBuf::new();
        Ok(())
    }
}

impl Drop for Pending {
    /// An unfinished recording never appears under its final name; its temporary is removed.
    fn drop(&mut self) {
        if !self.tmp.as_os_str().is_empty() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

struct CsvSink {
    out: BufWriter<File>,
    pending: Pending,
}

struct WavSink {
    writer: Option<hound::WavWriter<BufWriter<File>>>,
    file: File,
    pending: Pending,
}

/// What a [`Recorder`] keeps in memory: every `every`-th conversion from the first (frame 0,
/// `every`, `2·every`, …: a kernel's decimated samples), for analyses of the run's own
/// samples without a file (the off-line fit, the spectra of `c40emu run`). At most `max`
/// frames are kept; beyond, [`Capture::overflowed`] says so (memory stays bounded).
#[derive(Debug, Clone, PartialEq)]
pub struct Capture {
    every: u64,
    max: usize,
    kept: Vec<[i16; 2]>,
    frames: u64,
    overflowed: bool,
}

impl Capture {
    /// Keeps every `every`-th frame (≥ 1), at most `max` of them.
    pub fn new(every: u64, max: usize) -> Capture {
        Capture { every: every.max(1), max, kept: Vec::new(), frames: 0, overflowed: false }
    }

    fn push(&mut self, codes: [i16; 2]) {
        if self.frames % self.every == 0 {
            if self.kept.len() < self.max {
                self.kept.push(codes);
            } else {
                self.overflowed = true;
            }
        }
        self.frames += 1;
    }

    /// The kept frames as volts at the DM inputs (`[ch0 response, ch1 excitation]`), as
    /// [`RecordingSource::read_decimated`] reads them back from a codes recording.
    pub fn volts(&self) -> Vec<[f64; 2]> {
        self.kept
            .iter()
            .map(|c| [crystal_dm::code_to_volts(c[0]), crystal_dm::code_to_volts(c[1])])
            .collect()
    }

    /// Frames converted (kept or not).
    pub fn frames(&self) -> u64 {
        self.frames
    }

    pub fn every(&self) -> u64 {
        self.every
    }

    /// More frames were due than `max`: the kept ones are the first `max`.
    pub fn overflowed(&self) -> bool {
        self.overflowed
    }

    pub fn max(&self) -> usize {
        self.max
    }
}

/// Records the DM's conversions to the `sample,cycle,ch0,ch1` CSV and/or a 2-channel 16-bit
/// WAV, and/or into memory ([`Capture`]). The files are written under a temporary name in
/// the destination directory and renamed into place by [`Recorder::finish`] (atomic: a
/// reader never sees half a file); dropping an unfinished recorder removes the temporaries.
pub struct Recorder {
    csv: Option<CsvSink>,
    wav: Option<WavSink>,
    capture: Option<Capture>,
    last_k: Option<u64>,
    count: u64,
}

impl Recorder {
    /// Starts a recording at DM rate `fs` (an integer rate: the DM's are, §4.1.4).
    pub fn create(csv: Option<&Path>, wav: Option<&Path>, fs: f64) -> Result<Self, BenchError> {
        let rate = fs.round();
        if !(fs.is_finite() && fs >= 1.0 && (fs - rate).abs() < 1e-9 && rate <= f64::from(u32::MAX))
        {
            return Err(BenchError::Config(format!(
                "recording rate {fs} Hz must be a positive whole number of Hz"
            )));
        }
        let csv = match csv {
            None => None,
            Some(p) => {
                let pending = Pending::new(p)?;
                let f = File::create(&pending.tmp).map_err(|e| pending.io(e))?;
                let mut out = BufWriter::new(f);
                writeln!(out, "sample,cycle,ch0,ch1").map_err(|e| pending.io(e))?;
                Some(CsvSink { out, pending })
            }
        };
        let wav = match wav {
            None => None,
            Some(p) => {
                let pending = Pending::new(p)?;
                let f = File::create(&pending.tmp).map_err(|e| pending.io(e))?;
                let file = f.try_clone().map_err(|e| pending.io(e))?;
                let spec = hound::WavSpec {
                    channels: 2,
                    sample_rate: rate as u32,
                    bits_per_sample: 16,
                    sample_format: hound::SampleFormat::Int,
                };
                let writer = hound::WavWriter::new(BufWriter::new(f), spec)
                    .map_err(|e| wav_err(&pending.tmp, e.to_string()))?;
                Some(WavSink {
                    writer: Some(writer),
                    file,
                    pending,
                })
            }
        };
        Ok(Recorder {
            csv,
            wav,
            capture: None,
            last_k: None,
            count: 0,
        })
    }

    /// Also keeps the conversions `c` asks for in memory.
    pub fn with_capture(mut self, c: Capture) -> Self {
        self.capture = Some(c);
        self
    }

    /// The in-memory capture so far (taken: later conversions are not kept).
    pub fn take_capture(&mut self) -> Option<Capture> {
        self.capture.take()
    }

    /// Appends DM sample `k`, converted at CPU cycle `cycle`, codes `[ch0, ch1]`.
    pub fn record(&mut self, k: u64, cycle: u64, codes: [i16; 2]) -> Result<(), BenchError> {
        if let Some(l) = self.last_k {
            if k != l + 1 {
                return Err(BenchError::Config(format!(
                    "recorder: sample {k} after sample {l}; samples must be recorded in order \
                     without gaps"
                )));
            }
        }
        if let Some(c) = &mut self.csv {
            writeln!(c.out, "{k},{cycle},{},{}", codes[0], codes[1])
                .map_err(|e| c.pending.io(e))?;
        }
        if let Some(w) = &mut self.wav {
            if let Some(wr) = w.writer.as_mut() {
                for v in codes {
                    wr.write_sample(v)
                        .map_err(|e| wav_err(&w.pending.tmp, e.to_string()))?;
                }
            }
        }
        if let Some(c) = &mut self.capture {
            c.push(codes);
        }
        self.last_k = Some(k);
        self.count += 1;
        Ok(())
    }

    /// Samples recorded so far.
    pub fn len(&self) -> u64 {
        self.count
    }

    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Flushes, syncs and renames the files into place.
    pub fn finish(mut self) -> Result<(), BenchError> {
        if let Some(mut c) = self.csv.take() {
            c.out.flush().map_err(|e| c.pending.io(e))?;
            c.out.get_ref().sync_all().map_err(|e| c.pending.io(e))?;
            c.pending.commit()?;
        }
        if let Some(mut w) = self.wav.take() {
            if let Some(wr) = w.writer.take() {
                wr.finalize()
                    .map_err(|e| wav_err(&w.pending.tmp, e.to_string()))?;
            }
            w.file.sync_all().map_err(|e| w.pending.io(e))?;
            w.pending.commit()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_capture_keeps_every_nth_conversion_up_to_its_bound() {
        let mut r = Recorder::create(None, None, 4000.0).unwrap().with_capture(Capture::new(3, 2));
        for k in 0..10u64 {
            r.record(k, 100 * k, [k as i16, -(k as i16)]).unwrap();
        }
        let c = r.take_capture().unwrap();
        // Frames 0, 3 kept; 6 and 9 were due beyond the bound of 2.
        assert_eq!((c.frames(), c.every(), c.overflowed()), (10, 3, true));
        assert_eq!(c.volts(), vec![[0.0, 0.0], [crystal_dm::code_to_volts(3), crystal_dm::code_to_volts(-3)]]);
        let mut r = Recorder::create(None, None, 4000.0).unwrap().with_capture(Capture::new(3, 4));
        for k in 0..10u64 {
            r.record(k, 0, [1, 2]).unwrap();
        }
        let c = r.take_capture().unwrap();
        assert!(!c.overflowed() && c.volts().len() == 4);
        assert!(r.take_capture().is_none());
    }
}
