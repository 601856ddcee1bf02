//! `c40emu dis`: hex words in, `ADDR  WORD  TEXT` out; bad input names line:col.
use std::io::Write;
use std::process::{Command, Stdio};

fn dis(args: &[&str], input: &str) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .arg("dis")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run c40emu");
    c.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    let o = c.wait_with_output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

#[test]
fn figure_4_6_with_addresses() {
    let input = "; TI's c_int00 (seed Figure 4.6)\n\
                 2ff800: 00001800 1a950015\n\
                 0870002f 0834f862\n\
                 2ff810:6a05000f\n\
                 085b2001 12345678\n";
    let (ok, out, err) = dis(&["-"], input);
    assert!(ok, "{err}");
    assert_eq!(
        out,
        "002ff800  00001800  ABSF R0,R0\n\
         002ff801  1a950015  XOR ST,ST\n\
         002ff802  0870002f  LDI 47,DP\n\
         002ff803  0834f862  LDI @0f862H,SP\n\
         002ff810  6a05000f  BEQ 2ff820H\n\
         002ff811  085b2001  LDI *AR0++(1),RC\n\
         002ff812  12345678  .word 0x12345678 ; illegal: no instruction has this opcode\n"
    );
}

#[test]
fn base_and_file() {
    let d = crate::test_dir("c40emu-dis");
    let p = d.join("words.hex");
    std::fs::write(&p, "6a000009\n0c800000\n").unwrap();
    let (ok, out, err) = dis(&[p.to_str().unwrap(), "--base", "0x100"], "");
    assert!(ok, "{err}");
    assert_eq!(out, "00000100  6a000009  BU 10aH\n00000101  0c800000  NOP\n");
}

#[test]
fn bad_input_names_line_and_column() {
    let (ok, out, err) = dis(&[], "0870002f\n  0834f862 08zz0000\n");
    assert!(!ok);
    assert!(out.is_empty(), "{out}");
    assert!(err.contains("<stdin>:2:12:"), "{err}");
    assert!(err.contains("08zz0000"), "{err}");
    let (ok, _, err) = dis(&["--base", "xyz"], "");
    assert!(!ok);
    assert!(err.contains("--base"), "{err}");
}

/// Words on the command line (no such files): the same lines as from stdin; an argument
/// that is neither a file nor a hex word is "no such file".
#[test]
fn words_on_the_command_line() {
    let (ok, out, err) = dis(&["1a950015", "0870002f"], "");
    assert!(ok, "{err}");
    let (_, from_stdin, _) = dis(&["-"], "1a950015 0870002f\n");
    assert_eq!(out, from_stdin);
    assert!(out.starts_with("00000000  1a950015  XOR ST,ST\n"), "{out}");
    let (ok, out, _) = dis(&["2ff800:1a950015"], "");
    assert!(ok && out.starts_with("002ff800  1a950015  "), "{out}");
    let (ok, _, err) = dis(&["no-such-file.hex"], "");
    assert!(!ok && err.contains("no-such-file.hex: no such file"), "{err}");
    let (ok, _, err) = dis(&["no-such-file.hex", "1a950015"], "");
    assert!(!ok && err.contains("one FILE (or `-`), or hex words"), "{err}");
}
