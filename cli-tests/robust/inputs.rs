//! The robustness suites' inputs, from a fixed seed: the generator, byte mutations, the
//! seed files of the toolchain readers and of the run's readers, generated sources and
//! generated run arguments.

use std::path::Path;

/// xorshift64*: fixed seed, so every run of the suite feeds the same inputs.
pub(super) struct Rng(pub(super) u64);

/// The suite's seed: its fixed `default`, or, with `C40_ROBUST_SEED=HEX|DEC` (`0x1f`, `1f`,
/// `31`) set, that value mixed in (splitmix64 of it, xored), so a campaign with another seed
/// feeds other inputs while the default run stays exactly the same.
pub(super) fn suite_seed(default: u64) -> u64 {
    let Ok(v) = std::env::var("C40_ROBUST_SEED") else { return default };
    let v = v.trim();
    let hex = v.strip_prefix("0x").or_else(|| v.strip_prefix("0X"));
    let n = match hex {
        Some(h) => u64::from_str_radix(h, 16).ok(),
        None => v.parse().ok().or_else(|| u64::from_str_radix(v, 16).ok()),
    };
    let n = n.unwrap_or_else(|| panic!("C40_ROBUST_SEED={v:?}: not a 64-bit hex or decimal number"));
    // splitmix64: nearby values (1, 2, 3) give unrelated states.
    let mut z = n.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    // xorshift's state must not be 0.
    match default ^ z {
        0 => default,
        s => s,
    }
}

/// `C40_ROBUST_SEED` as given, for the messages (a failure names the seed that found it).
pub(super) fn seed_note() -> String {
    std::env::var("C40_ROBUST_SEED").map(|v| format!(", C40_ROBUST_SEED={v}")).unwrap_or_default()
}
impl Rng {
    pub(super) fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub(super) fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Byte-level mutations: flip, insert, delete, duplicate a slice, truncate.
pub(super) fn mutate(r: &mut Rng, src: &[u8]) -> Vec<u8> {
    let mut v = src.to_vec();
    for _ in 0..1 + r.below(8) {
        let n = v.len();
        match r.below(6) {
            0 if n > 0 => {
                let i = r.below(n);
                v[i] ^= 1 << r.below(8);
            }
            1 => {
                let i = r.below(n + 1);
                let b = b"()+-*,;:|@\"'\\\n\x1a\x00\xff.$%#{}[]0123456789aeirxAR*"[r.below(43)];
                v.insert(i, b);
            }
            2 if n > 0 => {
                let i = r.below(n);
                let k = (i + 1 + r.below(16)).min(n);
                v.drain(i..k);
            }
            3 if n > 0 => {
                let i = r.below(n);
                let k = (i + 1 + r.below(64)).min(n);
                let s: Vec<u8> = v[i..k].to_vec();
                for _ in 0..1 + r.below(4) {
                    v.splice(i..i, s.iter().copied());
                }
            }
            4 if n > 0 => v.truncate(r.below(n)),
            _ => {}
        }
    }
    v
}

pub(super) fn seeds() -> Vec<(&'static str, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rd = |p: &str| std::fs::read(root.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
    vec![
        ("asm", rd("isr-kernel/tests/fixtures/prog1.asm")),
        ("asm", rd("tests/fixtures/ti-corpus/fir_v430.asm")),
        ("asm", rd("tests/fixtures/ti-corpus/lms_v511.asm")),
        ("asm", rd("tests/fixtures/ti-corpus/c3xsum.asm")),
        ("cc", rd("isr-kernel/kernels/C40SDOF.C")),
        ("cmd", rd("isr-kernel/tests/fixtures/prog1.cmd")),
        ("coff", rd("tests/fixtures/golden/coff/prog1.obj")),
        ("coff", rd("tests/fixtures/golden/coff/prog1.out")),
        ("dis", b"00001800 1a950015\n0870002f 0834f862\n080b0014 0828f863\n04e8ffff 6a05000f 085b2001\n".to_vec()),
    ]
}

/// Generated inputs: long operator chains, deep parentheses, many lines of random tokens.
pub(super) fn generated(r: &mut Rng) -> (&'static str, Vec<u8>) {
    let toks = ["ldi", "addf3", "*ar0++(1)", "*+ar3(ir0)", "r0", ",", "||", ".word", ".if", ".endif", ".sect", "\"x\"", "1", "-", "+", "(", ")", "$", "lab:", "\n", "\t", ".set", ".asg", ".include", ".func", ".line", ".sym"];
    match r.below(4) {
        0 => {
            let n = 1 + r.below(5000);
            let text: String = (0..n).map(|_| toks[r.below(toks.len())]).collect::<Vec<_>>().join(" ");
            ("asm", text.into_bytes())
        }
        1 => {
            let depth = r.below(3000);
            ("cc", format!("int a = {}1{};\nint f(int x) {{ return {}; }}\n", "(".repeat(depth), ")".repeat(depth), vec!["x"; r.below(2000) + 1].join("*")).into_bytes())
        }
        2 => {
            let n = r.below(3000);
            ("cmd", format!("-o x.out\nMEMORY {{ {} }}\nSECTIONS {{ {} }}\n", (0..n).map(|i| format!("M{i}: o = {i}h l = 1h ")).collect::<String>(), "{ ".repeat(r.below(500))).into_bytes())
        }
        _ => ("dis", (0..r.below(20000)).map(|_| format!("{:x} ", r.next())).collect::<String>().into_bytes()),
    }
}

pub(super) fn run_seeds() -> Vec<(&'static str, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = std::fs::read(root.join("loader/netapi/netapi.cfg")).unwrap();
    let bench = br#"{"structure": {"kind": "beam", "modes": [{"freq_hz": 11, "zeta": 0.01, "shape": [0.68, 2.0]}, {"freq_hz": 50, "zeta": 0.02, "shape": [1.43, -2.0]}]}, "excitation": {"force_rms_n": 0.5, "cutoff_hz": 20, "filter_order": 4}, "sensors": {"force_v_per_n": 0.1, "noise_rms_v": [0.001, 0.002], "hum": {"amplitude_v": [0.01, 0], "freq_hz": 60}}, "oversample": 2, "start": "rest", "seed": 7}"#.to_vec();
    let csv: String = std::iter::once("t,ch0_volts,ch1_volts\n".to_string()).chain((0..400).map(|k| format!("{},{:.4},{:.4}\n", k as f64 / 4000.0, (k as f64 * 0.07).sin() * 0.3, (k as f64 * 0.11).cos() * 0.1))).collect();
    let codes: String = std::iter::once("sample,cycle,ch0,ch1\n".to_string()).chain((0..400).map(|k| format!("{k},{},{},{}\n", 2_000_000 + k * 6250, (k * 37) % 2000 - 1000, (k * 11) % 500))).collect();
    vec![("netapi", cfg), ("bench", bench), ("csv", csv.into_bytes()), ("csv", codes.into_bytes()), ("wav", wav(4000, 400))]
}

/// A random value for a number option: ordinary, edge, huge, non-finite, negative, junk.
pub(super) fn value(r: &mut Rng) -> String {
    let pool = ["0", "-1", "1", "0.5", "1e-9", "1e9", "1e300", "nan", "inf", "-inf", "3000", "4000", "4001", "65536", "18446744073709551616", "0x10", "1..2", "", " ", "[]", "{}", "null", "true", "\"x\"", "[1,2,3]", "-0"];
    match r.below(3) {
        0 => pool[r.below(pool.len())].to_string(),
        1 => format!("{}", (r.next() as i64 as f64) / 2f64.powi(r.below(70) as i32)),
        _ => format!("{}", r.below(5000)),
    }
}

/// Generated `--set` / `--bench-set` / option values.
pub(super) fn run_args(r: &mut Rng) -> Vec<String> {
    let keys = ["excitation.force_rms_n", "excitation.cutoff_hz", "excitation.filter_order", "oversample", "sensors.force_v_per_n", "sensors.noise_rms_v", "sensors.offset_v.1", "sensors.hum.freq_hz", "structure.modes", "structure.modes.0.freq_hz", "structure.modes.1.zeta", "structure.modes.2.shape", "structure.kind", "start", "seed", "excitation_point", "response_point", "input", "nope", "structure.modes.99.zeta"];
    let syms = ["alpha", "fs", "counter", "index", "TempW", "TempW[2999]", "TempW[3000]", "P1", "nosuch", "_alpha", "alpha[1]"];
    let opts = ["--seconds", "--adc-lag", "--record-s", "--decimate", "--points", "--seed"];
    let mut a = Vec::new();
    for _ in 0..1 + r.below(3) {
        match r.below(3) {
            0 => a.extend(["--bench-set".to_string(), format!("{}={}", keys[r.below(keys.len())], value(r))]),
            1 => a.extend(["--set".to_string(), format!("{}={}", syms[r.below(syms.len())], value(r))]),
            _ => a.push(format!("{}={}", opts[r.below(opts.len())], value(r))),
        }
    }
    a
}

/// A 2-channel 16-bit PCM WAV of `frames` zero frames at `rate` Hz (the header by hand:
/// RIFF/WAVE, a 16-byte `fmt ` chunk, `data`).
pub(super) fn wav(rate: u32, frames: u32) -> Vec<u8> {
    let data = frames * 4;
    let mut v = Vec::new();
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&(36 + data).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&2u16.to_le_bytes());
    v.extend_from_slice(&rate.to_le_bytes());
    v.extend_from_slice(&(rate * 4).to_le_bytes());
    v.extend_from_slice(&4u16.to_le_bytes());
    v.extend_from_slice(&16u16.to_le_bytes());
    v.extend_from_slice(b"data");
    v.extend_from_slice(&data.to_le_bytes());
    v.resize(v.len() + data as usize, 0);
    v
}
