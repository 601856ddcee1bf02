//! `c40emu exec`: programs built with `c40emu asm` + `c40emu link` from the fixtures in
//! cli-tests/fixtures/exec, run on the chip with the TIM-40's memory.

use std::path::Path;
use std::process::Command;

#[path = "ti_corpus.rs"]
mod ti_corpus;

/// A fresh directory per call: tests run in parallel and several build the same fixture, so a
/// shared directory let one test's `remove_dir_all` delete another's `sum.out` mid-run.
fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-exec-{tag}"))
}

fn c40emu(cwd: &Path, args: &[&str]) -> (Option<i32>, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).current_dir(cwd).args(args).output().unwrap();
    (o.status.code(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

/// Assemble and link fixture `name` in a fresh directory; returns the directory.
fn build(name: &str) -> crate::TestDir {
    let d = temp_dir(name);
    let fx = Path::new(env!("CARGO_MANIFEST_DIR")).join("cli-tests/fixtures/exec");
    for ext in ["asm", "cmd"] {
        std::fs::copy(fx.join(format!("{name}.{ext}")), d.join(format!("{name}.{ext}"))).unwrap();
    }
    let (code, _, err) = c40emu(&d, &["asm", &format!("{name}.asm"), "-o", &format!("{name}.obj")]);
    assert_eq!(code, Some(0), "asm: {err}");
    let (code, _, err) = c40emu(&d, &["link", &format!("{name}.cmd")]);
    assert_eq!(code, Some(0), "link: {err}");
    d
}

#[test]
fn dumps_symbols_and_cycles() {
    let d = build("sum");
    let (code, out, err) = c40emu(
        &d,
        &["exec", "sum.out", "--dump", "_result", "--dump", "squares:4", "--dump", "scaled:f", "--dump", "neg", "--dump", "neg:u", "--dump", "_result:x"],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "_result = 55");
    assert_eq!(lines[1], "squares[0..4] = 1 4 9 16");
    assert_eq!(lines[2], "scaled = 3.75");
    assert_eq!(lines[3], "neg = -7");
    assert_eq!(lines[4], "neg = 4294967289");
    assert_eq!(lines[5], "_result = 0x00000037");
    assert!(lines[6].starts_with("cycles: "), "{out}");
    assert!(lines[6].contains("halted (branch to self) at PC 0x8000"), "{out}");
    // same cycle count with the fast-forward off
    let (code, out2, _) = c40emu(&d, &["exec", "sum.out", "--no-fast-forward", "--dump", "result"]);
    assert_eq!(code, Some(0));
    // (the cycles line: the last one, `speed:`, has the wall time)
    let cycles = |o: &str| o.lines().find(|l| l.starts_with("cycles: ")).map(str::to_string);
    assert_eq!(cycles(&out2), cycles(&out));
}

/// `--json FILE`: the console's summary as values (the same numbers: 1 + … + 10 = 55,
/// squares 1 4 9 16, 3.75 exact in the C40's float); deterministic without
/// `--json-wall-time`, with it the speed as well; a run stopped by the cycle limit still
/// writes its JSON, saying so.
#[test]
fn json_summary_has_the_consoles_numbers() {
    let d = build("sum");
    let (code, out, err) = c40emu(&d, &["exec", "sum.out", "--dump", "_result", "--dump", "squares:4", "--dump", "scaled:f", "--dump", "neg:x", "--json", "a.json"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let text = std::fs::read_to_string(d.join("a.json")).unwrap();
    let j: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cycles_line = out.lines().find(|l| l.starts_with("cycles: ")).unwrap();
    assert!(cycles_line.starts_with(&format!("cycles: {} ({} instructions; ", j["cycles"], j["instructions"])), "{cycles_line} / {j}");
    assert_eq!(j["stop"]["finished"], true);
    assert!(j["stop"]["message"].as_str().unwrap().starts_with("halted (branch to self) at PC 0x8000"), "{j}");
    let dumps = j["dumps"].as_array().unwrap();
    assert_eq!(dumps[0]["values"], serde_json::json!([55]));
    assert_eq!(dumps[1]["values"], serde_json::json!([1, 4, 9, 16]));
    assert_eq!((dumps[1]["found_as"].as_str(), dumps[1]["format"].as_str()), (Some("_squares"), Some("i")));
    assert_eq!(dumps[2]["values"], serde_json::json!([3.75]));
    assert_eq!(dumps[3]["values"], serde_json::json!(["0xfffffff9"]));
    assert!(j.get("speed").is_none() && j.get("wall_s").is_none(), "{j}");
    // The same run gives the same file.
    c40emu(&d, &["exec", "sum.out", "--dump", "_result", "--dump", "squares:4", "--dump", "scaled:f", "--dump", "neg:x", "--json", "b.json"]);
    assert_eq!(std::fs::read_to_string(d.join("b.json")).unwrap(), text);
    let (_, _, _) = c40emu(&d, &["exec", "sum.out", "--json", "w.json", "--json-wall-time"]);
    let w: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("w.json")).unwrap()).unwrap();
    assert!(w["speed"]["instructions_per_s"].as_f64().unwrap() > 0.0 && w["wall_s"].as_f64().unwrap() > 0.0, "{w}");
    let (code, _, _) = c40emu(&d, &["exec", "sum.out", "--max-cycles", "50", "--json", "l.json"]);
    assert_eq!(code, Some(1));
    let l: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("l.json")).unwrap()).unwrap();
    assert_eq!(l["stop"]["finished"], false);
    assert!(l["stop"]["message"].as_str().unwrap().starts_with("stopped at the cycle limit"), "{l}");
}

/// A program that installs its ISR through IVTP (the PRSL's `install_int_vector`) runs under
/// `exec` as under the lab's loader, which leaves IVTP at 0x2FF800 (at reset's 0 the table
/// would be in the boot ROM's space: a bus error). Timer 0 in pulse mode on the internal
/// clock, period 1250: a TINT0 every 2 × 1250 H1 cycles (the timer clock is f(H1)/2), so
/// 100 ticks take 250000 cycles plus the set-up.
#[test]
fn a_timer_isr_installed_through_ivtp_runs() {
    let d = temp_dir("timer");
    let src = "#include <intpt40.h>\nlong ticks;\nvoid c_int02(void) { ticks = ticks + 1; }\nint main(void)\n{\n  install_int_vector((void *)c_int02, 0x02);\n  *((unsigned long *) 0x100028) = 1250;\n  *((unsigned long *) 0x100020) = 0x2C1;\n  set_iie(1);\n  INT_ENABLE();\n  while (ticks < 100) ;\n  return 0;\n}\n";
    std::fs::write(d.join("tim.c"), src).unwrap();
    let (code, out, err) = c40emu(&d, &["build", "tim.c"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let (code, out, err) = c40emu(&d, &["exec", "tim.out", "--dump", "ticks"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(out.starts_with("ticks = 100\n"), "{out}");
    let cycles: u64 = out.lines().find_map(|l| l.strip_prefix("cycles: ")).and_then(|l| l.split(' ').next()).unwrap().parse().unwrap();
    assert!((250_000..251_000).contains(&cycles), "{cycles}: {out}");
    assert!(out.contains("cycles per ISR (vector 0x02, 100 calls, H1)") && out.contains("of the timer's 2500-cycle period"), "{out}");
}

/// A program that shortens its timer's period mid-run is judged against the period in
/// force at each ISR return, not the last one for all: the 49 returns before the 50th ISR
/// wrote period 15 (and cleared the counter) met 2 × 1250 = 2500 cycles with room to spare;
/// from the 50th on the interval is 2 × 15 = 30 cycles, less than the ISR's own service,
/// so every later return overran it. (Against the end's period, all would have.)
#[test]
fn a_timer_period_changed_mid_run_judges_each_isr_against_its_own() {
    let d = temp_dir("timer-change");
    let src = "#include <intpt40.h>\nlong ticks;\nvoid c_int02(void)\n{\n  ticks = ticks + 1;\n  if (ticks == 50) { *((unsigned long *) 0x100028) = 15; *((unsigned long *) 0x100024) = 0; }\n}\nint main(void)\n{\n  install_int_vector((void *)c_int02, 0x02);\n  *((unsigned long *) 0x100028) = 1250;\n  *((unsigned long *) 0x100020) = 0x2C1;\n  set_iie(1);\n  INT_ENABLE();\n  while (ticks < 100) ;\n  return 0;\n}\n";
    std::fs::write(d.join("tim.c"), src).unwrap();
    let (code, out, err) = c40emu(&d, &["build", "tim.c"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    // The ISRs then run back to back (service > interval): stop at a cycle limit.
    let (_, out, err) = c40emu(&d, &["exec", "tim.out", "--max-cycles", "200000", "--json", "t.json"]);
    let line = out.lines().find(|l| l.starts_with("cycles per ISR (vector 0x02")).unwrap_or_else(|| panic!("{out}\n{err}"));
    assert!(line.contains("against the timer's period at each return (30–2500 cycles, 30 at the last;"), "{line}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("t.json")).unwrap()).unwrap();
    let c = &j["cycles_per_isr"][0];
    let (calls, overruns, min) = (c["calls"].as_u64().unwrap(), c["overruns"].as_u64().unwrap(), c["min"].as_u64().unwrap());
    assert!(min > 30 && c["worst_response"].as_u64().unwrap() < 2500, "{c}");
    assert!(calls > 100, "{c}");
    assert_eq!(calls - overruns, 49, "{c}");
    assert_eq!(c["period"].as_u64(), Some(30), "{c}");
}

/// Linked without a MEMORY directive the sections start at 0, which the module does not
/// have: the message says what it has (the C4x's on-chip RAM blocks 0x2FF800-0x2FFFFF, the
/// seed's .cmd's ERAM0 0x300000 and ERAM2 0x80000000) and how to link for it.
#[test]
fn a_program_linked_outside_the_modules_memory_is_told_where_it_is() {
    let d = temp_dir("nomem");
    std::fs::write(d.join("t.asm"), "        .global start\n        .text\nstart:  BR      $\n").unwrap();
    assert_eq!(c40emu(&d, &["asm", "t.asm"]).0, Some(0));
    assert_eq!(c40emu(&d, &["link", "t.obj", "-o", "t.out"]).0, Some(0));
    let (code, _, err) = c40emu(&d, &["exec", "t.out"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("section word at 0x00000000 is outside the TIM-40's memory (on-chip RAM 0x002ff800-0x002fffff, "), "{err}");
    assert!(err.contains("0x00300000-0x0030ffff") && err.contains("0x80000000-0x80007fff") && err.contains("isr-kernel/cmd/C40SDOF.CMD"), "{err}");
}

#[test]
fn unknown_symbol_is_an_error() {
    let d = build("sum");
    let (code, _, err) = c40emu(&d, &["exec", "sum.out", "--dump", "nosuch"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("no symbol \"nosuch\""), "{err}");
    let (code, _, err) = c40emu(&d, &["exec", "sum.out", "--dump", "result:zz"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("zz"), "{err}");
}

#[test]
fn fault_names_pc_word_and_address() {
    let d = build("fault");
    let (code, out, err) = c40emu(&d, &["exec", "fault.out"]);
    assert_eq!(code, Some(1), "{out}");
    assert!(err.contains("bus error"), "{err}");
    assert!(err.contains("0x12340000"), "address: {err}");
    assert!(err.contains("PC 0x80000002"), "pc: {err}");
    assert!(err.contains("word 0x"), "word: {err}");
    assert!(out.contains("cycles: 2 "), "{out}");
}

#[test]
fn max_cycles_stops_with_a_message() {
    let d = build("spin");
    let (code, out, err) = c40emu(&d, &["exec", "spin.out", "--max-cycles", "1000", "--dump", "start:x"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("cycle limit"), "{err}");
    // `ADDI` 1 cycle + `B start` 4 (rule flow.standard): 5 per pass, pass j's ADDI
    // fetched at 5j − 2 and its B at 5j − 1. The limit stops before the first step
    // fetched at ≥ 1000, so pass 200's B (fetched at 999) runs and ends at 1005:
    // 201 passes, 402 instructions.
    assert!(out.contains("cycles: 1005 (402 instructions"), "{out}");
}

#[test]
fn missing_file_and_bad_file() {
    let d = temp_dir("bad");
    let (code, _, err) = c40emu(&d, &["exec", "none.out"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("none.out"), "{err}");
    std::fs::write(d.join("junk.out"), b"not coff").unwrap();
    let (code, _, err) = c40emu(&d, &["exec", "junk.out"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("COFF"), "{err}");
}

/// TI COFF names are bytes: an object whose symbol and section names carry Latin-1 bytes
/// (`_r\xE9sult`, `.d\xE4ta`, patched into the assembled object) links, runs and lists, the
/// names shown escaped and written back as the same bytes; before, the reader refused the file
/// ("name bytes … are not UTF-8").
#[test]
fn latin1_names_load_run_and_list_escaped() {
    let d = build("sum");
    let mut obj = std::fs::read(d.join("sum.obj")).unwrap();
    let patch = |b: &mut Vec<u8>, from: &[u8], to: &[u8]| {
        let mut n = 0;
        let mut i = 0;
        while let Some(k) = b[i..].windows(from.len()).position(|w| w == from) {
            b[i + k..i + k + to.len()].copy_from_slice(to);
            i += k + from.len();
            n += 1;
        }
        n
    };
    // Inline 8-byte names, NUL-padded: the symbol, and the section with its section symbol.
    assert_eq!(patch(&mut obj, b"_result\0", b"_r\xe9sult\0"), 1);
    assert!(patch(&mut obj, b".data\0\0\0", b".d\xe4ta\0\0\0") >= 2);
    std::fs::write(d.join("sum.obj"), &obj).unwrap();
    let (code, out, err) = c40emu(&d, &["objdump", "-h", "-t", "sum.obj"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("_r\\xE9sult") && out.contains(".d\\xE4ta"), "{out}");
    // The command file names `.data`; the patched object's section is another one now.
    let cmd = std::fs::read_to_string(d.join("sum.cmd")).unwrap().replace(".data : { } > ERAM0", ".d\\xE4ta : { } > ERAM0");
    std::fs::write(d.join("sum.cmd"), cmd).unwrap();
    let (code, _, err) = c40emu(&d, &["link", "sum.cmd"]);
    assert_eq!(code, Some(0), "link: {err}");
    let exe = std::fs::read(d.join("sum.out")).unwrap();
    assert!(exe.windows(8).any(|w| w == b"_r\xe9sult\0"), "the raw bytes are written back");
    assert!(exe.windows(8).any(|w| w == b".d\xe4ta\0\0\0"));
    assert!(!exe.windows(4).any(|w| w == b"\\xE9"), "not the escape");
    let map = std::fs::read_to_string(d.join("sum.map")).unwrap();
    assert!(map.contains(".d\\xE4ta") && map.contains("_r\\xE9sult"), "{map}");
    let (code, out, err) = c40emu(&d, &["exec", "sum.out", "--dump", "_r\\xE9sult"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(out.lines().next(), Some("_r\\xE9sult = 55"), "{out}");
    let (code, out, err) = c40emu(&d, &["objdump", "-h", "-t", "-d", "-r", "sum.out"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("_r\\xE9sult") && out.contains(".d\\xE4ta"), "{out}");
    // A name the user types wrong is an error naming it, not a panic.
    let (code, _, err) = c40emu(&d, &["exec", "sum.out", "--dump", "_r\\xZZsult"]);
    assert!(code == Some(1) && err.contains("_r\\xZZsult") && !err.contains("panicked"), "{err}");
}

/// `exec` says what each DMA channel that ran did: the fixture's memory-to-memory copy of 16
/// words by channel 0 (no synchronisation, no comm port) moves 16 words and never waits; the
/// copy itself is checked with `--dump`.
#[test]
fn dma_channels_say_their_words_and_waits() {
    let d = build("dmacopy");
    let (code, out, err) = c40emu(&d, &["exec", "dmacopy.out", "--dump", "_dst:16"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let want: Vec<String> = (1..=16).map(|k| k.to_string()).collect();
    assert!(out.contains(&format!("_dst[0..16] = {}", want.join(" "))), "{out}");
    let dma: Vec<&str> = out.lines().filter(|l| l.starts_with("dma: ")).collect();
    assert_eq!(dma, ["dma: channel 0: 16 words; no waits"], "{out}");
}

/// `--dump SYM` without a format prints the word as the global's C type says (the compiled
/// symbol's COFF type: float 6 → f, unsigned 14 → u, int 4 → i); a letter still wins.
/// Expected words by hand: 0.25 = 2^−2 is exponent −2, mantissa 0 (0xFE000000 in the C40's
/// single format); 4000000000 is past i32.
#[test]
fn dump_follows_the_globals_c_type() {
    let d = temp_dir("dump-typed");
    std::fs::write(d.join("t.c"), "float alpha = 0.25; unsigned u = 4000000000; int k = -3;\nint main(void) { return k; }\n").unwrap();
    let cmd = Path::new(env!("CARGO_MANIFEST_DIR")).join("isr-kernel/cmd/C40SDOF.CMD");
    let (code, _, err) = c40emu(&d, &["build", "t.c", "--cmd", cmd.to_str().unwrap(), "-o", "t.out"]);
    assert_eq!(code, Some(0), "build: {err}");
    let (code, out, err) = c40emu(&d, &["exec", "t.out", "--dump", "alpha", "--dump", "u", "--dump", "k", "--dump", "alpha:x", "--dump", "alpha:i"]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[..5], ["alpha = 0.25", "u = 4000000000", "k = -3", "alpha = 0xfe000000", &format!("alpha = {}", 0xFE00_0000u32 as i32)], "{out}");
}

/// `exec --dump STRUCT --json`: the dump carries each member by its type (path, address,
/// format, words, values). Values from the C initialisers; the words of the floats by hand
/// in C40 single precision (C4x guide §5.3.3: 0.25 = 2^-2 → 0xFE000000, -2.0 = (−2 + 0) × 2^0
/// → exponent 0, sign 1, fraction 0 → 0x00800000).
#[test]
fn json_dump_of_a_struct_has_each_member() {
    let d = temp_dir("json-members");
    std::fs::write(
        d.join("m.c"),
        "struct pt { float x; int y; };\nstruct box { struct pt a; float w[2]; struct pt p[2]; unsigned k; };\n\
         struct box bx = { { 0.25, -7 }, { 1.5, 4.0 }, { { 0.5, 1 }, { -2.0, 2 } }, 9 };\n\
         int main(void)\n{\n  return 0;\n}\n",
    )
    .unwrap();
    let (code, _, err) = c40emu(&d, &["build", "m.c"]);
    assert_eq!(code, Some(0), "build: {err}");
    let (code, out, err) = c40emu(&d, &["exec", "m.out", "--dump", "bx", "--json", "m.json"]);
    assert_eq!(code, Some(0), "exec: {err}");
    assert!(out.contains("bx.p[1].x = -2.0"), "{out}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(d.join("m.json")).unwrap()).unwrap();
    let dump = &j["dumps"][0];
    let base = dump["address"].as_u64().unwrap();
    let m = dump["members"].as_array().expect("members");
    let got: Vec<(String, u64, String, serde_json::Value)> = m
        .iter()
        .map(|x| (x["path"].as_str().unwrap().to_string(), x["address"].as_u64().unwrap() - base, x["format"].as_str().unwrap().to_string(), x["values"].clone()))
        .collect();
    let v = |s: &str| serde_json::from_str::<serde_json::Value>(s).unwrap();
    let want = [
        ("bx.a.x", 0, "f", v("[0.25]")),
        ("bx.a.y", 1, "i", v("[-7]")),
        ("bx.w", 2, "f", v("[1.5, 4.0]")),
        ("bx.p[0].x", 4, "f", v("[0.5]")),
        ("bx.p[0].y", 5, "i", v("[1]")),
        ("bx.p[1].x", 6, "f", v("[-2.0]")),
        ("bx.p[1].y", 7, "i", v("[2]")),
        ("bx.k", 8, "u", v("[9]")),
    ];
    let want: Vec<(String, u64, String, serde_json::Value)> = want.into_iter().map(|(p, o, f, v)| (p.to_string(), o, f.to_string(), v)).collect();
    assert_eq!(got, want, "{j}");
    assert_eq!(m[0]["words"], v("[4261412864]"), "0xFE000000");
    assert_eq!(m[5]["words"], v("[8388608]"), "0x00800000");
}
