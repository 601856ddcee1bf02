//! The `c40emu float` subcommand, run as a binary: every row of the golden float table
//! through `to-c40` (single and short), plus `from-c40` and the error paths.

use std::process::{Command, Output};

fn c40emu(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_c40emu")).args(args).output().expect("run c40emu")
}

fn ok_line(args: &[&str]) -> String {
    let o = c40emu(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8(o.stdout).unwrap();
    assert_eq!(s.lines().count(), 1, "{args:?} printed {s:?}");
    s.trim_end().to_string()
}

fn fails(args: &[&str]) -> String {
    let o = c40emu(args);
    assert_eq!(o.status.code(), Some(1), "{args:?} should fail");
    assert!(o.stdout.is_empty());
    String::from_utf8(o.stderr).unwrap()
}

#[test]
fn golden_table_through_the_cli() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/golden/c4x-floats-dev.tsv");
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (cd, cf, cs) = (col("decimal"), col("nearest_float_hex"), col("nearest_short_hex"));
    let mut n = 0;
    for l in lines.filter(|l| !l.trim().is_empty()) {
        let f: Vec<&str> = l.split('\t').collect();
        for (fmt, want) in [("single", f[cf]), ("short", f[cs])] {
            let args = ["float", "to-c40", f[cd], "--format", fmt];
            if want == "-" {
                let err = fails(&args);
                assert!(err.contains("not representable"), "{args:?}: {err}");
            } else {
                let line = ok_line(&args);
                let (hex, value) = line.split_once("  ").unwrap();
                assert_eq!(hex, want, "{args:?}");
                // the printed value is the exact value of that word: feed it back
                assert_eq!(ok_line(&["float", "from-c40", hex]).split_once("  ").unwrap().0, value);
            }
        }
        n += 1;
    }
    assert!(n >= 150);
}

#[test]
fn to_c40_output_format() {
    assert_eq!(ok_line(&["float", "to-c40", "0.1"]), "fc4ccccd  0.100000001490116119384765625");
    assert_eq!(ok_line(&["float", "to-c40", "-1", "--format", "short"]), "f800  -1");
    assert_eq!(ok_line(&["float", "to-c40", "-1", "--format", "extended"]), "ff80000000  -1");
    assert_eq!(ok_line(&["float", "to-c40", "0", "--format", "extended"]), "8000000000  0");
    assert_eq!(ok_line(&["float", "to-c40", "-0.0"]), "80000000  0");
    assert_eq!(
        ok_line(&["float", "to-c40", "0.1", "--format", "extended"]),
        "fc4ccccccd  0.10000000000582076609134674072265625"
    );
    // ties to even, exact decimal parsing beyond f64 precision
    assert_eq!(ok_line(&["float", "to-c40", "1.00000005960464477539062501"]), "00000001  1.00000011920928955078125");
    assert_eq!(ok_line(&["float", "to-c40", "1.000000059604644775390625"]), "00000000  1");
    assert_eq!(ok_line(&["float", "to-c40", "-1e6"]), "138bdc00  -1000000");
    assert_eq!(ok_line(&["float", "to-c40", "255.9375", "--format", "short"]), "77ff  255.9375");
}

#[test]
fn from_c40_output_format() {
    assert_eq!(ok_line(&["float", "from-c40", "fc4ccccd"]), "0.100000001490116119384765625  e=-4 s=0 f=0x4ccccd");
    assert_eq!(ok_line(&["float", "from-c40", "0xFF800000"]), "-1  e=-1 s=1 f=0x000000");
    assert_eq!(ok_line(&["float", "from-c40", "80000000"]), "0  e=-128 s=0 f=0x000000");
    assert_eq!(ok_line(&["float", "from-c40", "8fff"]), "0  e=-8 s=1 f=0x7ff");
    assert_eq!(ok_line(&["float", "from-c40", "7800"]), "-256  e=7 s=1 f=0x000");
    assert_eq!(ok_line(&["float", "from-c40", "0733c16f00"]), "179.7555999755859375  e=7 s=0 f=0x33c16f00");
    assert_eq!(
        ok_line(&["float", "from-c40", "7f7fffff"]),
        "340282346638528859811704183484516925440  e=127 s=0 f=0x7fffff"
    );
    assert_eq!(
        ok_line(&["float", "from-c40", "81000000"]),
        format!("0.{}58774717541114375398436826861112283890933277838604376075437585313920862972736358642578125  e=-127 s=0 f=0x000000", "0".repeat(38))
    );
}

#[test]
fn errors_are_clean() {
    for bad in ["", "xyz", "0x", "123", "12345", "1234567", "123456789", "12345678901", "-1", "0x1g"] {
        let err = fails(&["float", "from-c40", bad]);
        assert!(err.contains("bad C40 word"), "{bad:?}: {err}");
    }
    for bad in ["abc", "1e", "-", "1.2.3", "inf", "nan", "0x10", "-e5"] {
        let err = fails(&["float", "to-c40", bad]);
        assert!(err.contains("not a decimal number") || err.contains("empty"), "{bad:?}: {err}");
    }
    assert!(fails(&["float", "to-c40", "1", "--format", "double"]).contains("unknown format"));
    assert!(fails(&["float", "to-c40", "1e39"]).contains("not representable in the single format"));
    assert!(fails(&["float", "to-c40", "256", "--format", "short"]).contains("not representable in the short format"));
    assert!(fails(&["float", "to-c40", "1e-400", "--format", "extended"]).contains("extended"));
}

/// A value alone: a `0x…` word is read (from-c40), a decimal encoded as a single (to-c40),
/// the same lines the subcommands print (the golden rows above: 0.1 → fc4ccccd; word 0 is
/// 1.0, the C40's exponent-0 zero-fraction value).
#[test]
fn a_value_alone_is_read_or_encoded() {
    assert_eq!(ok_line(&["float", "0.1"]), ok_line(&["float", "to-c40", "0.1"]));
    assert_eq!(ok_line(&["float", "0x00000000"]), ok_line(&["float", "from-c40", "00000000"]));
    assert!(ok_line(&["float", "0x00000000"]).starts_with("1  "));
    assert_eq!(ok_line(&["float", "--", "-0.5"]), ok_line(&["float", "to-c40", "-0.5"]));
    let e = fails(&["float", "abc"]);
    assert!(e.contains("'abc' is not a decimal number") && e.contains("float to-c40 VALUE"), "{e}");
    let e = fails(&["float", "1", "2"]);
    assert!(e.contains("expected one value, got `1 2`"), "{e}");
}
