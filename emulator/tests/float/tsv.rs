//! Every row of the binutils golden float table: the exact nearest conversion of the
//! `decimal` column must give `nearest_float_hex` (single) and `nearest_short_hex` (short),
//! `-` meaning "not representable" (golden README: those two columns are the truth, gas's
//! own `float_hex` is not).

use c40_emulator::float::{Decimal, F40};

struct Row {
    decimal: String,
    single: Option<u32>,
    short: Option<u16>,
    /// gas's `.ieee` word; `None` where gas rejected the value
    ieee: Option<u32>,
}

fn rows() -> Vec<Row> {
    let path =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/fixtures/golden/c4x-floats-dev.tsv");
    let text = std::fs::read_to_string(path).expect("golden float table");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (cd, cf, cs, ci) =
        (col("decimal"), col("nearest_float_hex"), col("nearest_short_hex"), col("ieee_hex"));
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            let hex = |s: &str| (s != "-").then(|| u32::from_str_radix(s, 16).unwrap());
            Row {
                decimal: f[cd].to_string(),
                single: hex(f[cf]),
                short: hex(f[cs]).map(|v| v as u16),
                ieee: hex(f[ci]),
            }
        })
        .collect()
}

#[test]
fn every_row_single_and_short() {
    let rows = rows();
    assert!(rows.len() >= 150, "expected the whole dev table, got {} rows", rows.len());
    let mut bad = Vec::new();
    for r in &rows {
        let d = Decimal::parse(&r.decimal).unwrap_or_else(|e| panic!("{}: {e}", r.decimal));
        if d.to_single() != r.single {
            bad.push(format!("{}: single {:08x?} want {:08x?}", r.decimal, d.to_single(), r.single));
        }
        if d.to_short() != r.short {
            bad.push(format!("{}: short {:04x?} want {:04x?}", r.decimal, d.to_short(), r.short));
        }
    }
    assert!(bad.is_empty(), "{} mismatches:\n{}", bad.len(), bad.join("\n"));
}

/// The extended nearest value is within half a single ulp (plus half an extended ulp) of the
/// single nearest value; the ulp is taken one binade up so that `−2^k` (stored with exponent
/// k−1) is covered.
#[test]
fn extended_is_consistent_with_single() {
    for r in rows() {
        let d = Decimal::parse(&r.decimal).unwrap();
        let (Some(w), Some(x)) = (r.single, d.to_extended()) else { continue };
        let single = F40::from_single(w);
        let ulp = 2f64.powi(single.exp as i32 + 1 - 23);
        let diff = (x.to_f64() - single.to_f64()).abs();
        assert!(diff <= ulp * (0.5 + 1.0 / 512.0), "{}: {x:?} vs {w:08x}", r.decimal);
    }
}

/// The `ieee_hex` column is gas's `.ieee` (nearest IEEE single). For rows where that IEEE
/// word and the C4x nearest single are the same value, FRIEEE/TOIEEE must map one to the
/// other (C3x guide Tables 5-1/5-2).
#[test]
fn ieee_column_matches_frieee_toieee_when_exact() {
    use c40_emulator::float::{frieee, toieee};
    let mut checked = 0;
    for r in rows() {
        let (Some(w), Some(iw)) = (r.single, r.ieee) else { continue };
        let ieee = f32::from_bits(iw);
        let c40 = F40::from_single(w);
        if !(ieee.is_normal() || ieee == 0.0) || ieee as f64 != c40.to_f64() {
            continue;
        }
        assert_eq!(frieee(iw).value.to_single(), w, "{}", r.decimal);
        // Table 5-2 sends every zero to +0, and e2 = −127 too: −2^−126 (IEEE 80800000, C4x
        // 81800000) comes back as +0 (case 2).
        let want = if ieee == 0.0 || iw == 0x8080_0000 { 0 } else { iw };
        assert_eq!(toieee(c40).0, want, "{}", r.decimal);
        checked += 1;
    }
    assert!(checked > 50, "only {checked} rows checked");
}
