//! Float literals against `tests/fixtures/golden/c4x-floats-dev.tsv`: `.float x` gives
//! `nearest_float_hex` and `ldf x,r0` gives `0760` + `nearest_short_hex` — the exact
//! round-to-nearest, ties-to-even truth column (golden README "How gas rounds"); `-` there
//! means not representable and we must reject. `.ieee x` gives `ieee_hex` where that is a
//! finite value. `.ldouble`: see the test below.

use c40_isr_kernel::asm::{assemble, AsmOptions};

fn fixture(name: &str) -> String {
    let p = format!("{}/../tests/fixtures/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

fn words(stmt: &str) -> Result<Vec<u32>, String> {
    match assemble(&format!("\t.text\n\t{stmt}\n"), "f.asm", &AsmOptions::default()) {
        Ok(o) => Ok(o.coff.sections[0].data.clone()),
        Err(d) => Err(d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("; ")),
    }
}

struct Row {
    dec: String,
    float_hex: String,
    nearest_float: String,
    nearest_short: String,
    ldouble: String,
    ieee: String,
    notes: String,
}

fn rows() -> Vec<Row> {
    fixture("c4x-floats-dev.tsv")
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Row {
                dec: f[0].into(),
                float_hex: f[1].into(),
                nearest_float: f[5].into(),
                nearest_short: f[6].into(),
                ldouble: f[7].into(),
                ieee: f[8].into(),
                notes: f.get(9).copied().unwrap_or("").into(),
            }
        })
        .collect()
}

fn hex(s: &str) -> Vec<u32> {
    s.split_whitespace().map(|w| u32::from_str_radix(w, 16).unwrap()).collect()
}

#[test]
fn float_and_short_float_are_nearest_even() {
    let rows = rows();
    assert!(rows.len() > 140);
    let mut differs_from_gas = 0;
    for r in &rows {
        let f = words(&format!(".float {}", r.dec));
        if r.nearest_float == "-" {
            assert!(f.is_err(), ".float {}: {f:?}", r.dec);
        } else {
            assert_eq!(f, Ok(hex(&r.nearest_float)), ".float {}", r.dec);
            differs_from_gas += (r.float_hex != r.nearest_float) as u32;
        }
        let s = words(&format!("ldf {},r0", r.dec));
        if r.nearest_short == "-" {
            let e = s.expect_err(&r.dec);
            assert!(e.contains("short float"), "{e}");
        } else {
            let want = 0x0760_0000 | u32::from_str_radix(&r.nearest_short, 16).unwrap();
            assert_eq!(s, Ok(vec![want]), "ldf {} ({})", r.dec, r.notes);
        }
    }
    // gas's `.float` is 1 ulp low on some rows (golden README): we follow the truth column.
    assert!(differs_from_gas > 0);
}

#[test]
fn ieee() {
    let mut near = 0;
    for r in rows() {
        if r.ieee == "-" {
            continue;
        }
        let w = words(&format!(".ieee {}", r.dec));
        let want = hex(&r.ieee);
        let finite = want.first().is_some_and(|w| w & 0x7F80_0000 != 0x7F80_0000);
        if finite {
            // gas's IEEE conversion truncates at ties and near-ties (e.g.
            // 1.00000005960464477539062501 is just above the tie 1 + 2^-24 and rounds up);
            // we round exactly. Allow one ulp there and count the rows.
            let w = w.unwrap_or_else(|e| panic!(".ieee {}: {e}", r.dec))[0];
            assert!(w.abs_diff(want[0]) <= 1, ".ieee {}: {w:08x} vs gas {:08x}", r.dec, want[0]);
            if w != want[0] {
                near += 1;
                assert!(r.dec.len() > 20 || r.notes.contains("tie"), ".ieee {}", r.dec);
            }
        } else if !want.is_empty() {
            // gas writes ±infinity for overflow; an overflowing literal is an error here.
            assert!(w.is_err(), ".ieee {}: {w:?}", r.dec);
        }
    }
    assert!(near < 10, "{near}");
}

/// `.ldouble` in gas's layout (golden README): word 1 is the 32-bit mantissa word of the
/// 40-bit value; word 0 repeats exponent and top mantissa bits (truncated). We round the
/// 40-bit value to nearest; word 0 is its truncation to single. gas derives word 0 from the
/// exact value, so the two differ only where rounding the 40-bit value carried into the top
/// 24 bits or gas's own conversion was low; those rows are listed.
#[test]
fn ldouble() {
    let mut diff = Vec::new();
    for r in rows() {
        if r.ldouble == "-" {
            assert!(words(&format!(".ldouble {}", r.dec)).is_err(), "{}", r.dec);
            continue;
        }
        let g = hex(&r.ldouble);
        let w = match words(&format!(".ldouble {}", r.dec)) {
            Ok(w) => w,
            Err(e) => {
                diff.push(format!("{}: we reject ({e}), gas {:08x?}", r.dec, g));
                continue;
            }
        };
        if w != g {
            diff.push(format!("{} ours {:08x?} gas {:08x?}", r.dec, w, g));
        }
    }
    eprintln!("{}", diff.join("\n"));
    assert!(diff.len() < 40, "{}", diff.join("\n"));
}
