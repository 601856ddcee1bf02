//! Issue #17's corpus (tests/fixtures/ti-corpus): code in the styles of other people's
//! C3x/C4x assembly — TI C compiler v4.30 and v5.11 output with their debug directives, a
//! DOS-edited C31 routine (CR LF, ^Z glued to `.end`), a complex matrix product and an LMS
//! filter using `*ARn++ || *+ARn` parallel forms — assembled, linked (with `c40emu lib`'s
//! rts40 where TI's v4.x `DIV_U` is called) and run with `c40emu exec`. Expected values are
//! computed here from the fixtures' data (f64; the C40's single precision within 1e-5).

use super::c40emu;
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ti-corpus")
}

/// Copy the corpus into a fresh directory, write rts40.lib there, assemble `objs`, link `cmd`.
fn build(tag: &str, objs: &[&str], cmd: &str) -> crate::TestDir {
    let d = super::temp_dir(&format!("ti-{tag}"));
    for e in std::fs::read_dir(corpus()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, d.join(p.file_name().unwrap())).unwrap();
    }
    let (code, _, err) = c40emu(&d, &["lib", "--out", "."]);
    assert_eq!(code, Some(0), "lib: {err}");
    for o in objs {
        let (code, _, err) = c40emu(&d, &["asm", &format!("{o}.asm"), "-o", &format!("{o}.obj")]);
        assert_eq!(code, Some(0), "asm {o}: {err}");
    }
    let (code, _, err) = c40emu(&d, &["link", cmd]);
    assert_eq!(code, Some(0), "link: {err}");
    d
}

/// `name[0..n] = v v v` or `name = v` → the values.
fn values(out: &str, name: &str) -> Vec<f64> {
    let l = out.lines().find(|l| l.starts_with(&format!("{name} ")) || l.starts_with(&format!("{name}["))).unwrap_or_else(|| panic!("{name} not in {out}"));
    l.split(" = ").nth(1).unwrap().split_whitespace().map(|v| v.parse().unwrap()).collect()
}

fn close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * w.abs().max(1.0), "{what}[{k}]: {g} vs {w}");
    }
}

#[test]
fn ti_v430_fir_with_debug_directives_runs_and_names_c_lines() {
    let d = build("fir", &["start", "fir_v430"], "fir.cmd");
    let (code, out, err) = c40emu(&d, &["exec", "fir.out", "--dump", "_result:f", "--dump", "_quot:u", "--budget-report", "b.txt"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let x = [1.0, 2.0, 3.0, 4.0, 0.5, -1.5, 2.25, -0.125];
    let h = [0.5, 0.25, -0.75, 1.0, 2.0, 0.375, -1.0, 4.0];
    let fir: f64 = x.iter().zip(&h).map(|(a, b)| a * b).sum();
    close(&values(&out, "_result"), &[fir], 1e-6, "fir");
    // quot = total / count in unsigned arithmetic (TI v4.x's DIV_U from rts40).
    assert_eq!(values(&out, "_quot"), vec![(4_000_000_007u32 / 7) as f64]);
    // objdump -l: the C line before the first word of its code. `.func 5` + `.line 6` =
    // fir.c:10, the loop body at label L2.
    let (code, dump, err) = c40emu(&d, &["objdump", "-l", "fir.out"]);
    assert_eq!(code, Some(0), "{err}");
    let at = dump.find("<L2>:").expect("L2");
    assert!(dump[at..].lines().nth(1) == Some("fir.c:10"), "{}", &dump[at..at + 200]);
    for l in ["fir.c:7", "fir.c:9", "fir.c:11", "fir.c:12", "fir.c:16", "fir.c:17", "fir.c:18"] {
        assert!(dump.lines().any(|x| x == l), "{l} missing:\n{dump}");
    }
    // The budget report's per-line profile names the same C lines; line 10 runs 8 times
    // (7 instructions each).
    let b = std::fs::read_to_string(d.join("b.txt")).unwrap();
    let row = b.lines().find(|l| l.trim_start().starts_with("fir.c:10 ")).unwrap_or_else(|| panic!("{b}"));
    assert_eq!(row.split_whitespace().last(), Some("56"), "{row}");
    // The debug symbols are in the executable: function, .bf/.ef, arguments, locals, tags.
    let (_, syms, _) = c40emu(&d, &["objdump", "-t", "fir.out"]);
    for s in ["C_FCN    ) (nx 1) 0x80000006 .bf", "C_ARG    ) (nx 1) 0xfffffffe _x", "C_AUTO   ) (nx 1) 0x00000001 _acc", "C_STRTAG", "C_EOS", "C_BLOCK", "AUX file fir.c"] {
        assert!(syms.contains(s), "{s} missing:\n{syms}");
    }
    // A text trace names the C line of each instruction that starts one.
    let (code, _, err) = c40emu(&d, &["exec", "fir.out", "--trace", "t.txt"]);
    assert_eq!(code, Some(0), "{err}");
    let t = std::fs::read_to_string(d.join("t.txt")).unwrap();
    assert!(t.lines().any(|l| l.contains(" 8000000f ") && l.contains("; fir.c:10")), "{}", &t[..2000.min(t.len())]);
}

#[test]
fn ti_v511_lms_filter_matches_the_f64_model() {
    let d = build("lms", &["start", "lms_v511"], "lms.cmd");
    let (code, out, err) = c40emu(&d, &["exec", "lms.out", "--dump", "_w:4:f", "--dump", "_err:24:f"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let xs = [
        1.0, -0.5, 0.75, 0.25, -1.0, 0.5, 1.5, -0.25, 0.125, -0.75, 1.0, 0.375, -1.25, 0.5, 0.875, -0.5, 0.25, 1.125,
        -0.625, 0.75, -0.375, 1.0, -1.5, 0.625,
    ];
    // The fixture's desired signal: the system h filtering xs.
    let h = [0.5, -0.25, 0.125, 0.0625];
    let (mut w, mut xb, mu) = ([0.0f64; 4], [0.0f64; 4], 0.0625);
    let mut errs = Vec::new();
    for k in 0..xs.len() {
        let d: f64 = (0..4).filter(|&i| k >= i).map(|i| h[i] * xs[k - i]).sum();
        xb.rotate_right(1);
        xb[0] = xs[k];
        let y: f64 = w.iter().zip(&xb).map(|(a, b)| a * b).sum();
        let e = d - y;
        for i in 0..4 {
            w[i] += mu * e * xb[i];
        }
        errs.push(e);
    }
    close(&values(&out, "_w"), &w, 1e-5, "w");
    close(&values(&out, "_err"), &errs, 1e-5, "err");
}

#[test]
fn c3x_dos_file_with_ctrl_z_and_asg_substitution() {
    let raw = std::fs::read(corpus().join("c3xsum.asm")).unwrap();
    assert!(raw.ends_with(b".end\x1a") && raw.windows(2).any(|w| w == b"\r\n"), "the fixture is a DOS file");
    let d = super::temp_dir("ti-c3x");
    for f in ["c3xsum.asm", "c3x_start.asm", "c3xsum.cmd"] {
        std::fs::copy(corpus().join(f), d.join(f)).unwrap();
    }
    let (code, _, err) = c40emu(&d, &["asm", "c3xsum.asm", "-o", "c3xsum.obj"]);
    assert_eq!(code, Some(0), "{err}");
    // One warning: the .version.
    assert_eq!(err.matches("warning").count(), 1, "{err}");
    assert!(err.contains(".version 31"), "{err}");
    let (code, _, err) = c40emu(&d, &["asm", "c3x_start.asm", "-o", "c3x_start.obj"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, _, err) = c40emu(&d, &["link", "c3xsum.cmd"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, out, err) = c40emu(&d, &["exec", "c3xsum.out", "--dump", "_wsum", "--dump", "_tmax", "--dump", "_nwords"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let tab = [3i64, -5, 12, 7, 40, -2, 9, 1];
    let wsum: i64 = tab.iter().enumerate().map(|(i, v)| v * (i as i64 + 1)).sum();
    assert_eq!(values(&out, "_wsum"), vec![wsum as f64]);
    assert_eq!(values(&out, "_tmax"), vec![*tab.iter().max().unwrap() as f64]);
    assert_eq!(values(&out, "_nwords"), vec![16.0]); // LEN * (LEN / 4)
}

#[test]
fn complex_matrix_product_with_post_increment_and_pre_displacement_pairs() {
    let d = build("cmat", &["cmat_start", "cmatmul"], "cmatmul.cmd");
    let (code, out, err) = c40emu(&d, &["exec", "cmatmul.out", "--dump", "_C:18:f", "--dump", "_reim:f", "--dump", "_guard:f"]);
    assert_eq!(code, Some(0), "{out}{err}");
    let a = [
        1.0, 0.5, -2.0, 1.0, 0.25, -1.5, 3.0, -0.75, 0.5, 2.0, -1.0, 0.0, -0.5, 1.25, 2.5, -2.0, 1.5, 0.75,
    ];
    let b = [
        0.5, -1.0, 1.0, 0.25, -0.75, 2.0, 2.0, 1.5, -1.25, 0.5, 0.0, -0.5, 1.0, 1.0, 0.25, -2.0, 3.0, 0.125,
    ];
    let el = |m: &[f64; 18], r: usize, c: usize| (m[2 * (3 * r + c)], m[2 * (3 * r + c) + 1]);
    let mut want = Vec::new();
    let mut reim = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            let (mut re, mut im) = (0.0, 0.0);
            for k in 0..3 {
                let ((ar, ai), (br, bi)) = (el(&a, i, k), el(&b, k, j));
                re += ar * br - ai * bi;
                im += ar * bi + ai * br;
            }
            want.extend([re, im]);
            reim += re * im;
        }
    }
    close(&values(&out, "_C"), &want, 1e-6, "C");
    close(&values(&out, "_reim"), &[reim], 1e-6, "reim");
    assert_eq!(values(&out, "_guard"), vec![99.0], "the word before the output is left alone");
}
