//! The three host programs against a scripted target that sends known count words and
//! float arrays: the .dat files byte for byte (the expected text is computed here
//! independently, in integer arithmetic from the C4x words), the call sequence and console
//! text, the CSV and JSON, read failures, determinism, and atomic writes.
//!
//! This module holds the shared scripted-target helpers; the tests are in its submodules.

use c40_loader::coff::{self, styp, Coff, Section};
use c40_loader::host::{
    self, Executable, HostError, HostOptions, IsrCycles, OutputOptions, Program, ReadPolicy,
    RunFacts, TimeAxis,
};
use c40_loader::netapi::mock::{ScriptEnd, ScriptTarget};
use c40_loader::netapi::{NetApi, Rc};
use std::path::{Path, PathBuf};

mod dat_files;
mod csv_json;
mod read_failures;
mod determinism;
mod atomic_writes;
#[cfg(feature = "plot")]
mod plots;
mod summary;

const H1: u64 = 25_000_000;
const N: usize = 3000;

fn exe() -> Vec<u8> {
    let mut c = Coff::new_executable(0x8000_0000);
    let mut s = Section::with_data(".text", styp::TEXT, vec![0x0C80_0000; 8]);
    s.paddr = 0x8000_0000;
    s.vaddr = 0x8000_0000;
    c.sections.push(s);
    c.finish_executable();
    coff::to_bytes(&c).unwrap()
}

/// A fresh directory of its own and the output path `out` inside it, not yet made: the
/// programs make their output directory themselves, and a failed run must leave it absent or
/// empty. The directory is removed when the guard (the first element) drops, pass or fail,
/// so bind the guard to a name, never to `_`.
fn tmpdir(tag: &str) -> (tempfile::TempDir, PathBuf) {
    let t = tempfile::Builder::new().prefix(&format!("c40-host-programs-{tag}-")).tempdir().unwrap();
    let d = t.path().join("out");
    (t, d)
}

/// Deterministic C4x single words of every kind: zero, exponent −127, the most negative
/// value (→ −∞), exact printf ties (k/64), huge (10^38-class) and tiny values, ordinary ones.
fn words(seed: u64) -> Vec<u32> {
    let mut x = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 33) as u32
    };
    (0..N)
        .map(|i| {
            let r = next();
            let f = next() & 0x00FF_FFFF; // sign + fraction
            let e: i32 = match (i % 40, r % 8) {
                (7, _) => return 0x8000_0000,                           // 0.0
                (8, _) => return 0x8100_0000 | f,                       // exponent -127 -> +0
                (9, _) if seed.is_multiple_of(3) => return 0x7F80_0000, // most negative -> -inf
                (10, _) => return 0xFA00_0000, // 1/64 = 0.015625: a tie at %.5f
                (11, _) => return 0xFB40_0000, // 3/64 = 0.046875: a tie the other way
                (12, _) => return 0xFA80_0000, // -1/32 (two's complement mantissa)
                (_, 0) => 100 + (r as i32 >> 3) % 28, // huge
                (_, 1) => -126 + (r as i32 >> 3) % 100, // tiny
                _ => -12 + (r as i32 >> 3) % 20, // ordinary
            };
            ((e as u8 as u32) << 24) | f
        })
        .collect()
}

/// The exact text `printf("%0.5f\n", (double)x)` gives for the IEEE value of C4x word `w`,
/// computed in integers: value = ±M·2^k exactly, then ×10^5 rounded half to even.
fn expected_line(w: u32) -> String {
    let e = (w >> 24) as u8 as i8 as i32;
    let neg = w & 0x0080_0000 != 0;
    let f = (w & 0x007F_FFFF) as u128;
    if e <= -127 {
        return "0.00000\n".into();
    }
    if neg && f == 0 && e == 127 {
        return "-inf\n".into();
    }
    // Magnitude M·2^(e−23): positive 1.f, negative −(2 − 0.f) = −(2^24 − f)·2^(e−23).
    let m: u128 = if neg { (1 << 24) - f } else { (1 << 23) | f };
    let k = e - 23;
    let sign = if neg { "-" } else { "" };
    if k >= 0 {
        return format!("{sign}{}.00000\n", m << k);
    }
    let sh = (-k) as u32;
    let scaled = m * 100_000; // value·10^5 = scaled / 2^sh
    let q = if sh >= 120 { 0 } else { scaled >> sh };
    let rem_twice = if sh >= 120 {
        0
    } else {
        (scaled - (q << sh)) << 1
    };
    let half = if sh >= 120 { 1 } else { 1u128 << sh };
    let q = if sh >= 120 {
        0
    } else if rem_twice > half || (rem_twice == half && q & 1 == 1) {
        q + 1
    } else {
        q
    };
    format!("{sign}{}.{:05}\n", q / 100_000, q % 100_000)
}

fn expected_dat(arrays: &[&Vec<u32>]) -> String {
    arrays
        .iter()
        .flat_map(|a| a[1..].iter().map(|&w| expected_line(w)))
        .collect()
}

struct Run {
    arrays: Vec<Vec<u32>>,
    target: ScriptTarget,
}

/// The kernel's stream: six `send_msg`s after `delay_s` of sampling, then (as the kernel's
/// main loop does) the first array again.
fn kernel_stream(seed: u64, delay_s: f64) -> Run {
    let arrays: Vec<Vec<u32>> = (0..6).map(|k| words(seed * 10 + k)).collect();
    let mut t = ScriptTarget::new(H1).wait_s(delay_s);
    for a in &arrays {
        t = t.send_msg(1, a);
    }
    t = t.send_msg(1, &arrays[0]).end(ScriptEnd::RunForever);
    Run { arrays, target: t }
}

fn run(
    program: Program,
    target: ScriptTarget,
    dir: &Path,
    policy: ReadPolicy,
) -> (
    Result<host::Received, HostError>,
    NetApi<ScriptTarget>,
    String,
) {
    let mut api = NetApi::with_seed_config(target);
    let mut console = Vec::new();
    let bytes = exe();
    let opts = HostOptions {
        out_dir: Some(dir.to_path_buf()),
        read_policy: policy,
        buf_size: None,
    };
    let r = host::run_program(
        &mut api,
        program,
        Executable::Bytes {
            name: program.spec().c40_file,
            bytes: &bytes,
        },
        &opts,
        &mut console,
    );
    (r, api, String::from_utf8(console).unwrap())
}

/// A PCSDOF run whose arrays are replaced by designed ones: ω around 2π·11.44 rad/s, ζ
/// around 0.012 with two of the kernel's ω = 0 spikes (f32::MAX, as C40SDOF.C's division
/// gives them), modal constant around 0.3; the bench mode is Table 5.1's beam mode at the
/// kernel's 333 Hz (4 kHz / 12). (Not `plot`-gated: the summary tests use it too.)
fn designed_sdof(tag: &str) -> (tempfile::TempDir, PathBuf, host::Received, TimeAxis, RunFacts, Vec<usize>) {
    use c40_loader::host::output::{BenchFacts, ExpectedMode};
    let (dir_tmp, dir) = tmpdir(tag);
    let Run { target, .. } = kernel_stream(2, 9.0);
    let (r, _, _) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let mut r = r.unwrap();
    let n = r.arrays[0].len();
    let tau = std::f32::consts::TAU;
    r.arrays[0] = (0..n).map(|i| tau * (11.44 + 0.3 * ((i % 17) as f32 / 17.0 - 0.5))).collect();
    r.arrays[1] = (0..n).map(|i| 0.012 + 0.002 * ((i % 13) as f32 / 13.0 - 0.5)).collect();
    let spikes = vec![500, 2100];
    for &k in &spikes {
        r.arrays[1][k] = f32::MAX;
    }
    r.arrays[2] = (0..n).map(|i| 0.3 + 0.01 * ((i % 7) as f32 / 7.0)).collect();
    // The weights of the section whose poles are exactly those of 11.44 Hz, ζ 0.012 at the
    // kernel's rate (z = e^{sT}; a1 = −2|z|cos∠z, a2 = |z|², W2 = −a1, W3 = −a2).
    let (w, z, t) = (std::f64::consts::TAU * 11.44, 0.012, 12.0 / 4000.0);
    let (re, im) = (-z * w * t, w * (1.0 - z * z).sqrt() * t);
    let (a1, a2) = (-2.0 * re.exp() * im.cos(), (2.0 * re).exp());
    r.arrays[3] = vec![1.0; n];
    r.arrays[4] = vec![-a1 as f32; n];
    r.arrays[5] = vec![-a2 as f32; n];
    host::write_dat_files(&dir, &r).unwrap();
    let axis = TimeAxis::for_program(Program::Pcsdof);
    let fs = axis.kernel_rate_hz();
    let f = 11.3;
    let facts = RunFacts {
        bench: Some(BenchFacts {
            bench: "test".into(),
            modes: vec![ExpectedMode {
                f_hz: f,
                zeta: 0.01,
                modal_constant_per_kg: 1.0,
                modal_constant_v_per_v: 0.305,
                f_warped_hz: Some(fs / std::f64::consts::PI * (std::f64::consts::PI * f / fs).tan()),
            }],
            ..BenchFacts::default()
        }),
        ..RunFacts::default()
    };
    (dir_tmp, dir, r, axis, facts, spikes)
}
