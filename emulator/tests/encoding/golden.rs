//! Every row of the binutils golden encodings (`tests/fixtures/golden/`, README there).
use c40_emulator::decode::decode;

const ENCODINGS: &str =
    include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/golden/c4x-encodings-dev.tsv"));

fn rows() -> Vec<(&'static str, Vec<u32>, &'static str)> {
    ENCODINGS
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let mut c = l.split('\t');
            let asm = c.next().unwrap_or("");
            let words = c
                .next()
                .unwrap_or("")
                .split_whitespace()
                .map(|w| u32::from_str_radix(w, 16).expect("hex word"))
                .collect();
            (asm, words, c.next().unwrap_or(""))
        })
        .collect()
}

#[test]
fn every_row_decodes() {
    let mut bad = 0;
    for (asm, words, obj) in rows() {
        for (i, &w) in words.iter().enumerate() {
            if let Err(e) = decode(w, i as u32) {
                bad += 1;
                eprintln!("{w:08x} {asm:?} ({obj}): {e}");
            }
        }
    }
    assert_eq!(bad, 0);
}

const FAILURES: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../tests/fixtures/golden/c4x-objdump-roundtrip-failures.tsv"
));

/// Triadic base mnemonics: objdump omits the `3` that TI's syntax (and we) print.
const TRIADIC: &[&str] = &[
    "addc", "addf", "addi", "and", "andn", "ash", "cmpf", "cmpi", "lsh", "mpyf", "mpyi", "or",
    "subb", "subf", "subi", "tstb", "xor", "mpyshi", "mpyuhi",
];
/// Commutative ops whose two sources objdump prints in the other order in `op ∥ st`.
const COMMUTATIVE: &[&str] = &["addf", "addi", "and", "mpyf", "mpyi", "or", "xor"];

/// Bring objdump's and our text to one spelling: lowercase, no `<sym>` annotations,
/// numbers in objdump's bases (TI `0f862H` → `f862`), floats to 6 decimals, the triadic
/// `3` and STIK's name dropped, and commutative parallel sources in a fixed order.
fn normalise(s: &str) -> String {
    let mut t = String::new();
    let mut depth = 0;
    for c in s.to_ascii_lowercase().chars() {
        match c {
            '<' => depth += 1,
            '>' if depth > 0 => depth -= 1,
            _ if depth == 0 => t.push(c),
            _ => {}
        }
    }
    // Numbers.
    let mut out = String::new();
    let b: Vec<char> = t.chars().collect();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_alphanumeric() || b[i] == '.' {
            let j = (i..b.len()).find(|&k| !(b[k].is_ascii_alphanumeric() || b[k] == '.')).unwrap_or(b.len());
            let tok: String = b[i..j].iter().collect();
            out.push_str(&number(&tok));
            i = j;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    out.split("||")
        .map(|half| {
            let half = half.trim();
            let (m, ops) = half.split_once(' ').unwrap_or((half, ""));
            let mut m = m.to_string();
            if let Some(base) = m.strip_suffix('3') {
                if TRIADIC.contains(&base) {
                    m = base.to_string();
                }
            }
            if m == "stik" {
                m = "sti".into();
            }
            let mut ops: Vec<String> = ops.trim().split(',').map(|o| o.trim().to_string()).collect();
            if s.contains("||") && ops.len() == 3 && COMMUTATIVE.contains(&m.as_str()) {
                ops[..2].sort();
            }
            let ops = ops.join(",");
            if ops.is_empty() { m } else { format!("{m} {ops}") }
        })
        .collect::<Vec<_>>()
        .join(" || ")
}

fn number(tok: &str) -> String {
    if tok.contains('.') {
        if let Ok(v) = tok.parse::<f64>() {
            return format!("{v:.6}");
        }
    }
    if let Some(h) = tok.strip_suffix('h') {
        if h.starts_with(|c: char| c.is_ascii_digit()) && h.chars().all(|c| c.is_ascii_hexdigit()) {
            if let Ok(v) = u32::from_str_radix(h, 16) {
                return format!("{v:x}");
            }
        }
    }
    tok.to_string()
}

/// Why objdump's text for this row is known to be wrong (golden README, bugs 1–4, and
/// the round-trip failures file), or None.
fn objdump_bug(w: u32, obj: &str, listed: &[u32]) -> Option<&'static str> {
    if listed.contains(&w) {
        return Some("listed in c4x-objdump-roundtrip-failures.tsv");
    }
    if w & 0xFFFF_FFE0 == 0x7980_0000 {
        return Some("bug 1: RPTBD reg printed as RPTB");
    }
    let g = (w >> 21) & 3;
    if w & 0xFF80_0000 == 0x1500_0000 && (g == 0 || g == 3) && (w >> 20) & 1 == 1 {
        return Some("bug 2: STIK immediate printed unsigned");
    }
    if w == 0x0C80_0000 && obj == "nop r0" {
        return Some("bug 4: NOP printed as NOP R0");
    }
    None
}

#[test]
fn disassembly_matches_objdump() {
    let listed: Vec<u32> = FAILURES
        .lines()
        .skip(1)
        .filter_map(|l| l.split('\t').nth(1))
        .filter_map(|w| u32::from_str_radix(w.trim(), 16).ok())
        .collect();
    let (mut same, mut bugs, mut bad) = (0, 0, 0);
    let mut why_count = std::collections::BTreeMap::new();
    for (asm, words, obj) in rows() {
        let w = words[0];
        let ours = c40_emulator::disasm::disasm_word(w, 0);
        if normalise(&ours) == normalise(obj) {
            same += 1;
        } else if let Some(why) = objdump_bug(w, obj, &listed) {
            bugs += 1;
            *why_count.entry(why).or_insert(0) += 1;
        } else {
            bad += 1;
            eprintln!("MISMATCH {w:08x} {asm:?}\n   objdump: {obj}\n   ours:    {ours}\n   norm: {} | {}", normalise(obj), normalise(&ours));
        }
    }
    eprintln!("golden disassembly: {same} agree, {bugs} differ where objdump is known wrong, {bad} unexplained");
    for (why, n) in &why_count {
        eprintln!("  {n:4}  {why}");
    }
    assert_eq!(bad, 0);
}

#[test]
fn every_row_reencodes() {
    let mut bad = 0;
    for (asm, words, _) in rows() {
        for (i, &w) in words.iter().enumerate() {
            let a = i as u32;
            let Ok(x) = decode(w, a) else { continue };
            match c40_emulator::encode::encode(&x, a) {
                Ok(v) if v == w => {}
                r => {
                    bad += 1;
                    eprintln!("{w:08x} {asm:?}: {x:?} re-encodes as {r:?}");
                }
            }
        }
    }
    assert_eq!(bad, 0);
}
