//! The reader survives arbitrary bytes: a seeded loop over more than a million inputs —
//! random bytes (half of them with a valid TI COFF magic and target ID planted, so they get
//! past the first check) and random mutations and truncations of prog1.obj/prog1.out and of
//! their COFF0/COFF1/big-endian re-encodings. No input may panic, no parse may allocate
//! more than a fixed multiple of the input size (counted by a global allocator wrapper), and
//! every accepted input, written back by the writer, reads back as the same model.
//!
//! This file holds a single test so that the allocation counter sees only the reader, and it
//! stays its own test binary (not a module of `coff`): its `#[global_allocator]` is
//! process-wide, so tests of other modules running in parallel threads would be counted.

use c40_loader::coff::{self, ByteOrder, Version};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

struct Counting;
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let now = CURRENT.fetch_add(l.size(), Relaxed) + l.size();
        PEAK.fetch_max(now, Relaxed);
        System.alloc(l)
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        CURRENT.fetch_sub(l.size(), Relaxed);
        System.dealloc(p, l)
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        if new > l.size() {
            let now = CURRENT.fetch_add(new - l.size(), Relaxed) + (new - l.size());
            PEAK.fetch_max(now, Relaxed);
        } else {
            CURRENT.fetch_sub(l.size() - new, Relaxed);
        }
        System.realloc(p, l, new)
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Allowed peak heap use of one parse: the model's structs are a few times larger than the
/// file entries they come from, goblin's string-table index takes 24 bytes per string, and
/// names may take up to 16 bytes per file byte (read.rs NAME_BUDGET_FACTOR).
const ALLOC_FACTOR: usize = 128;
const ALLOC_SLACK: usize = 64 * 1024;

/// SplitMix64: small, fast, deterministic.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(format!(
        "{}/../tests/fixtures/golden/coff/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Values that tend to break offset and count arithmetic.
fn interesting(rng: &mut Rng, len: usize) -> u32 {
    let l = len as u32;
    match rng.below(12) {
        0 => 0,
        1 => 1,
        2 => 0xFFFF_FFFF,
        3 => 0x7FFF_FFFF,
        4 => 0x8000_0000,
        5 => 0xFFFF,
        6 => l,
        7 => l.wrapping_sub(rng.below(40) as u32),
        8 => l.wrapping_add(rng.below(40) as u32),
        9 => 4,
        10 => rng.below(64) as u32,
        _ => rng.next() as u32,
    }
}

fn mutate(rng: &mut Rng, base: &[u8]) -> Vec<u8> {
    let mut b = base.to_vec();
    for _ in 0..1 + rng.below(6) {
        let len = b.len();
        match rng.below(9) {
            0 if len > 0 => {
                let i = rng.below(len);
                b[i] = rng.next() as u8;
            }
            1 if len > 0 => {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
            // A u16 or u32 field, in either byte order, with an interesting value; biased to
            // the headers where the counts and pointers live.
            2..=4 if len >= 4 => {
                let i = if rng.below(2) == 0 {
                    rng.below(len.min(300) - 3)
                } else {
                    rng.below(len - 3)
                };
                let v = interesting(rng, len);
                let bytes = if rng.below(2) == 0 {
                    v.to_le_bytes()
                } else {
                    v.to_be_bytes()
                };
                let n = if rng.below(2) == 0 { 2 } else { 4 };
                b[i..i + n].copy_from_slice(&bytes[..n]);
            }
            5 => b.truncate(rng.below(len + 1)),
            6 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(16).min(len - i);
                b.drain(i..i + n);
            }
            7 => {
                let i = rng.below(len + 1);
                let junk: Vec<u8> = (0..rng.below(16)).map(|_| rng.next() as u8).collect();
                b.splice(i..i, junk);
            }
            _ if len > 8 => {
                // Copy one chunk of the file over another (e.g. a header over a symbol).
                let n = 1 + rng.below(48.min(len / 2));
                let from = rng.below(len - n);
                let to = rng.below(len - n);
                let chunk = b[from..from + n].to_vec();
                b[to..to + n].copy_from_slice(&chunk);
            }
            _ => {}
        }
    }
    b
}

fn random_bytes(rng: &mut Rng) -> Vec<u8> {
    let len = rng.below(700);
    let mut b: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
    if rng.below(2) == 0 && len >= 22 {
        let (magic, le) = [
            (0x00C2u16, true),
            (0x00C1, true),
            (0x0093, true),
            (0x00C2, false),
            (0x0093, false),
        ][rng.below(5)];
        let put = |b: &mut Vec<u8>, at: usize, v: u16| {
            let x = if le { v.to_le_bytes() } else { v.to_be_bytes() };
            b[at..at + 2].copy_from_slice(&x);
        };
        put(&mut b, 0, magic);
        put(&mut b, 20, 0x0093);
        // Small counts, so that parsing goes further.
        put(&mut b, 2, rng.below(6) as u16);
        put(&mut b, 16, [0, 28][rng.below(2)]);
    }
    b
}

/// Parse `input` under the allocation limit; whether it parsed.
fn check(input: &[u8], worst: &mut usize) -> bool {
    let base = CURRENT.load(Relaxed);
    PEAK.store(base, Relaxed);
    let r = std::hint::black_box(coff::parse(input));
    let peak = PEAK.load(Relaxed) - base;
    *worst = (*worst).max(peak.saturating_sub(input.len() * ALLOC_FACTOR));
    assert!(
        peak <= input.len() * ALLOC_FACTOR + ALLOC_SLACK,
        "parse of {} bytes allocated {peak} bytes at peak: {:02x?}",
        input.len(),
        input
    );
    match r {
        // Every error says something; building the message must not panic either.
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
        // Whatever the reader accepts, the writer can write, and it reads back the same.
        Ok(mut c) => {
            let bytes = coff::to_bytes(&c).unwrap_or_else(|e| panic!("{e}: {input:02x?}"));
            let back = coff::parse(&bytes).unwrap_or_else(|e| panic!("{e}: {input:02x?}"));
            coff::write::assign_layout(&mut c).unwrap();
            assert_eq!(back, c, "{input:02x?}");
            true
        }
    }
}

#[test]
fn reader_survives_a_million_inputs() {
    let obj = fixture("prog1.obj");
    let out = fixture("prog1.out");
    let mut bases = vec![obj.clone(), out.clone()];
    // The same programs as COFF0, COFF1 and with big-endian headers, to reach those paths.
    for src in [&obj, &out] {
        let c = coff::parse(src).unwrap();
        for (v, o) in [
            (Version::V0, ByteOrder::Little),
            (Version::V1, ByteOrder::Big),
            (Version::V2, ByteOrder::Big),
        ] {
            let mut c2 = c.clone();
            c2.header.version = v;
            c2.header.byte_order = o;
            let bytes = coff::to_bytes(&c2).unwrap();
            assert!(coff::parse(&bytes).is_ok());
            bases.push(bytes);
        }
    }

    let mut rng = Rng(0xC40_C0FF);
    let mut worst = 0;
    let (mut ok, mut n) = (0usize, 0usize);
    let total = 1_050_000;
    for i in 0..total {
        let input = if i % 5 == 0 {
            random_bytes(&mut rng)
        } else {
            let k = rng.below(bases.len());
            mutate(&mut rng, &bases[k])
        };
        if check(&input, &mut worst) {
            ok += 1;
        }
        n += 1;
    }
    assert_eq!(n, total);
    // Sanity: the mutations are not all fatal (some files still parse), nor all harmless.
    assert!(
        ok > 10_000 && ok < total - 10_000,
        "{ok} of {total} inputs parsed"
    );
    eprintln!("{n} inputs, {ok} parsed; worst allocation over {ALLOC_FACTOR}×len: {worst} bytes");
}
