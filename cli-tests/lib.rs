//! `c40emu lib --out DIR`: the runtime libraries written from the sources embedded in the
//! binary; `c40emu asm` + `c40emu link` with the seed's own C40SDOF.CMD then link against
//! them, and the result runs on the emulator.

use std::path::Path;
use std::process::Command;

fn temp_dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40-cli-lib-{tag}"))
}

fn c40emu(cwd: &Path, args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .current_dir(cwd)
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

#[test]
fn lib_writes_both_libraries() {
    let d = temp_dir("write");
    let (ok, out, err) = c40emu(&d, &["lib", "--out", "libs"]);
    assert!(ok, "{err}");
    for name in ["rts40.lib", "prts40.lib"] {
        let p = d.join("libs").join(name);
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.starts_with(b"!<arch>\n"), "{name} is an archive");
        let a = c40_isr_kernel::link::Archive::parse(&bytes).unwrap();
        assert!(!a.members.is_empty());
        assert!(out.contains(name), "lists {name}: {out}");
    }
    assert!(!d.join("libs/math.h").exists(), "headers only with --headers");
    let (ok, _, err) = c40emu(&d, &["lib", "-o", "libs", "--headers"]);
    assert!(ok, "{err}");
    for h in ["math.h", "intpt40.h", "compt40.h", "carrier.h"] {
        let t = std::fs::read_to_string(d.join("libs").join(h)).unwrap();
        assert_eq!(Some(t.as_str()), c40_isr_kernel::runtime::header(h));
    }
    // byte-identical to the in-memory libraries
    let rts = std::fs::read(d.join("libs/rts40.lib")).unwrap();
    assert_eq!(rts, c40_isr_kernel::runtime::rts40().unwrap().to_bytes());
}

#[test]
fn lib_needs_out() {
    let d = temp_dir("noout");
    let (ok, _, err) = c40emu(&d, &["lib"]);
    assert!(!ok);
    assert!(err.contains("--out"), "{err}");
}

/// A stand-in for the compiled C40SDOF.OBJ: calls what the kernel calls (sqrt, DIV_F40, the
/// PRSL set-up, send_msg/chk_dma) and stores sqrt(2) and 1/3 at 0x480000.
const MAIN: &str = "
        .global _main, _sqrt, DIV_F40, _set_ivtp, _install_int_vector, _load_iif
        .global _send_msg, _chk_dma
        .text
_main:  LDF     2.0,R0
        PUSHF   R0
        CALL    _sqrt
        SUBI    1,SP
        LDHI    48h,AR0
        STF     R0,*AR0
        LDF     1.0,R0
        LDF     3.0,R1
        CALL    DIV_F40
        LDHI    48h,AR0
        STF     R0,*+AR0(1)
        LDI     -1,R0
        PUSH    R0
        CALL    _set_ivtp
        SUBI    1,SP
        RETS
        .end
";

#[test]
fn seed_cmd_links_against_the_written_libraries() {
    let d = temp_dir("link");
    let (ok, _, err) = c40emu(&d, &["lib", "--out", "."]);
    assert!(ok, "{err}");
    std::fs::write(d.join("main.asm"), MAIN).unwrap();
    let (ok, _, err) = c40emu(&d, &["asm", "main.asm", "-o", "C40SDOF.OBJ"]);
    assert!(ok, "{err}");
    // The seed's command file as printed (-i c:\dsptools does not exist here: the libraries
    // are found next to the command file).
    let cmd = Path::new(env!("CARGO_MANIFEST_DIR")).join("isr-kernel/cmd/C40SDOF.CMD");
    std::fs::copy(&cmd, d.join("C40SDOF.CMD")).unwrap();
    let (ok, _, err) = c40emu(&d, &["link", "C40SDOF.CMD"]);
    assert!(ok, "link: {err}");
    let map = std::fs::read_to_string(d.join("C40SDOF.MAP")).unwrap();
    assert!(map.contains("rts40.lib"), "{map}");
    assert!(map.contains("prts40.lib"), "{map}");

    let bytes = std::fs::read(d.join("C40SDOF.OUT")).unwrap();
    let coff = c40_loader::coff::parse(&bytes).unwrap();
    let mut bus = c40_emulator::bus::FlatBus::new();
    let entry = c40_loader::load::load(&coff, |a, w| bus.load(a, &[w])).unwrap();
    let c_int00 = coff.symbols.iter().find(|s| s.name == "c_int00").unwrap().value;
    assert_eq!(entry, c_int00);
    let mut cpu = c40_emulator::cpu::Cpu::new();
    cpu.pc = entry;
    let stop = cpu.run(&mut bus, 100_000);
    assert!(matches!(stop, c40_emulator::cpu::StopReason::Halt { .. }), "{stop:?}");
    let f = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    assert_eq!(bus.peek(0x48_0000), f(std::f64::consts::SQRT_2), "sqrt(2)");
    assert_eq!(bus.peek(0x48_0001), f(1.0 / 3.0), "1/3");
    let table = coff.symbols.iter().find(|s| s.name == "__vector_table").unwrap().value;
    assert_eq!(cpu.ivtp, table);
    assert_eq!(table, 0x002F_FC00);
}

/// A program with every kind of section (.text, .data, .bss, a named initialized `.sect`,
/// a `.usect`, and a `.vector` table): sums data from three sections and stores the result in .bss and in the
/// `.usect` block. Each access sets DP for its own page (`LDP`), because the .cmd files put
/// the sections in different memory ranges (pages).
const SECTIONS_PROGRAM: &str = "
        .global _main, _sum, _buf
        .data
tbl     .word   5, 7
        .bss    _sum,1
_buf    .usect  \".ubuf\",4
        .sect   \".consts\"
k       .word   100
        .sect   \".vector\"
        .word   0, _main
        .text
_main:  LDP     tbl
        LDI     @tbl,R0
        ADDI    @tbl+1,R0
        LDP     k
        ADDI    @k,R0
        LDP     _sum
        STI     R0,@_sum
        LDP     _buf
        STI     R0,@_buf+3
        LDP     _sum
        RETS
        .end
";

/// Issue #4: the test program links with each of the seed's three command files as printed,
/// the sections land where the .cmd says, and the linked program runs on the emulator
/// (`c40emu exec`) with the expected results: 5 + 7 + 100 = 112.
#[test]
fn each_seed_cmd_links_and_runs_a_program_with_all_section_kinds() {
    for stem in ["C40SDOF", "C40DDOF", "C40DDOFF"] {
        let d = temp_dir(&format!("run-{stem}"));
        let (ok, _, err) = c40emu(&d, &["lib", "--out", "."]);
        assert!(ok, "{err}");
        std::fs::write(d.join("prog.asm"), SECTIONS_PROGRAM).unwrap();
        let obj = format!("{stem}.OBJ");
        let (ok, _, err) = c40emu(&d, &["asm", "prog.asm", "-o", &obj]);
        assert!(ok, "asm: {err}");
        let cmd = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("isr-kernel/cmd/{stem}.CMD"));
        std::fs::copy(&cmd, d.join(format!("{stem}.CMD"))).unwrap();
        let (ok, _, err) = c40emu(&d, &["link", &format!("{stem}.CMD")]);
        assert!(ok, "link {stem}: {err}");

        let out_name = format!("{stem}.OUT");
        let coff = c40_loader::coff::parse(&std::fs::read(d.join(&out_name)).unwrap()).unwrap();
        let sym = |n: &str| coff.symbols.iter().find(|s| s.name == n).map(|s| s.value);
        // Placement the seed's .cmd files print: .text > ERAM2, .data and .bss > ERAM0,
        // .stack > IRAM0, .vector 512-aligned in IRAM1.
        let sec = |n: &str| coff.sections.iter().find(|s| s.name == n).map(|s| s.vaddr);
        assert_eq!(sec(".text"), Some(0x8000_0000), "{stem}");
        let data = sec(".data").unwrap();
        let bss = sec(".bss").unwrap();
        assert!((0x30_0000..0x31_0000).contains(&data), "{stem} .data {data:x}");
        assert!((0x30_0000..0x31_0000).contains(&bss), "{stem} .bss {bss:x}");
        assert_eq!(sec(".stack"), Some(0x2F_F800), "{stem}");
        let vector = sec(".vector").unwrap();
        assert_eq!(vector % 512, 0, "{stem} .vector {vector:x}");
        assert!((0x2F_FC00..0x30_0000).contains(&vector), "{stem} .vector {vector:x}");
        assert!(sym("_sum").is_some() && sym("_buf").is_some());

        let (ok, out, err) =
            c40emu(&d, &["exec", &out_name, "--dump", "_sum", "--dump", "_buf:4"]);
        assert!(ok, "exec {stem}: {out}\n{err}");
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines[0], "_sum = 112", "{stem}: {out}");
        assert_eq!(lines[1], "_buf[0..4] = 0 0 0 112", "{stem}: {out}");
        assert!(out.contains("halted (branch to self)"), "{stem}: {out}");
    }
}
