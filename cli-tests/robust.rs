//! Issue #20, the toolchain readers: every reader of `c40emu` (asm, cc, link's .cmd files,
//! objdump's COFF and .lib, dis' hex words) under a memory cap (RLIMIT_AS = 1 GiB, set in
//! the child with setrlimit) and a time cap (20 s per run): no abort, no signal, no panic,
//! every error a `c40emu:` message. First the defects of the issue, each a test that failed
//! before its fix (abort 134, gigabytes, minutes, or a wrong message); then generated and
//! mutated inputs from a fixed seed (`robustness_suite`: 1500 runs, ≈ 45 s; `C40_ROBUST_RUNS=N` for more).

use std::io::Write;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MEM_CAP: u64 = 1 << 30;
const TIME_CAP: Duration = Duration::from_secs(20);

pub struct Outcome {
    pub code: Option<i32>,
    pub signal: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub elapsed: Duration,
}

/// Run `c40emu args` in `cwd` with `stdin`, under the memory and time caps.
pub fn capped(cwd: &Path, args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_c40emu"));
    cmd.current_dir(cwd).args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit { rlim_cur: MEM_CAP as libc::rlim_t, rlim_max: MEM_CAP as libc::rlim_t };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("spawn c40emu");
    let mut pipe = child.stdin.take().unwrap();
    let input = stdin.map(<[u8]>::to_vec);
    let writer = std::thread::spawn(move || {
        if let Some(b) = input {
            let _ = pipe.write_all(&b);
        }
    });
    let pid = child.id();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let d2 = done.clone();
    let watchdog = std::thread::spawn(move || {
        let t = Instant::now();
        while t.elapsed() < TIME_CAP {
            if d2.load(std::sync::atomic::Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        // SAFETY: kill(2) of our own child by its pid.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGKILL);
        }
    });
    let out = child.wait_with_output().expect("wait c40emu");
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = watchdog.join();
    let _ = writer.join();
    Outcome {
        code: out.status.code(),
        signal: out.status.signal(),
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
        elapsed: t0.elapsed(),
    }
}

/// The outcome is a clean success or a clean error message.
fn clean(o: &Outcome, what: &str) {
    assert!(o.signal.is_none() && o.elapsed < TIME_CAP, "{what}: killed or aborted (signal {:?}, {:?}): {}", o.signal, o.elapsed, o.stderr);
    assert!(matches!(o.code, Some(0) | Some(1)), "{what}: exit {:?}: {}", o.code, o.stderr);
    assert!(!o.stderr.contains("panicked"), "{what}: {}", o.stderr);
    if o.code == Some(1) {
        assert!(o.stderr.contains("c40emu:") || o.stderr.contains(": error:"), "{what}: no message: {}", o.stderr);
        assert!(!o.stderr.contains("os error"), "{what}: a raw library error: {}", o.stderr);
    }
}

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("c40emu-robust-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An error, quickly, whose message contains `msg`.
fn rejected(o: &Outcome, msg: &str, what: &str) {
    clean(o, what);
    assert_eq!(o.code, Some(1), "{what}: accepted: {}", o.stdout);
    assert!(o.stderr.contains(msg), "{what}: {}", o.stderr);
}

// --------------------------------------------------------------------- the defects

#[test]
fn defect1_flat_40000_term_expressions_are_an_error_not_an_abort() {
    let d = dir("d1");
    let sum = vec!["1"; 40_000].join("+");
    for (k, line) in [format!("\tldi {sum},r0"), format!("\t.word {sum}"), format!("\t.space {sum}"), format!("\t.if {sum}\n\t.endif")]
        .iter()
        .enumerate()
    {
        let f = format!("e{k}.asm");
        std::fs::write(d.join(&f), format!("\t.text\n{line}\n")).unwrap();
        let o = capped(&d, &["asm", &f], None);
        rejected(&o, "expression too long", line.split_whitespace().next().unwrap());
    }
    // 1000 operators still assemble.
    std::fs::write(d.join("ok.asm"), format!("\t.text\n\tldi {},r0\n", vec!["1"; 1001].join("+"))).unwrap();
    let o = capped(&d, &["asm", "ok.asm"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
}

#[test]
fn defect2_readers_of_endless_inputs_stop_at_their_limits() {
    let d = dir("d2");
    let o = capped(&d, &["dis", "/dev/zero"], None);
    rejected(&o, "64 MiB", "dis /dev/zero");
    let o = capped(&d, &["dis", "-"], Some(&vec![b'0'; 70 << 20]));
    rejected(&o, "64 MiB", "dis < 70 MiB");
    std::fs::write(d.join("inc.asm"), "\t.include \"/dev/zero\"\n").unwrap();
    let o = capped(&d, &["asm", "inc.asm"], None);
    rejected(&o, "64 MiB", ".include /dev/zero");
    for args in [&["objdump", "-h", "/dev/zero"][..], &["asm", "/dev/zero"], &["cc", "/dev/zero"], &["exec", "/dev/zero"]] {
        let o = capped(&d, args, None);
        rejected(&o, "64 MiB", args[0]);
    }
    // cc: F(F(…)) 100,000 deep.
    std::fs::write(d.join("ff.c"), format!("#define F(x) x\nint a = {}1{};\n", "F(".repeat(100_000), ")".repeat(100_000))).unwrap();
    let o = capped(&d, &["cc", "ff.c"], None);
    rejected(&o, "nested too deeply", "F(F(…))");
}

#[test]
fn defect2_dump_counts_are_bounded_and_inside_memory() {
    let d = dir("d2b");
    std::fs::write(d.join("p.asm"), "\t.global start\n\t.text\nstart:\tbr start\n\t.data\nv:\t.word 7\n").unwrap();
    std::fs::write(d.join("p.cmd"), "-e start\n-o p.out\np.obj\nMEMORY { E0: o = 300000h l = 100h  E2: o = 80000000h l = 100h }\nSECTIONS { .text : {} > E2  .data : {} > E0 }\n").unwrap();
    assert_eq!(capped(&d, &["asm", "p.asm"], None).code, Some(0));
    let o = capped(&d, &["link", "p.cmd"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let o = capped(&d, &["exec", "p.out", "--dump", "v:100000000"], None);
    rejected(&o, "more than 65536", "dump count");
    // ERAM0 on the TIM-40 is 64K words from 0x300000: 0x10001 words from v run past it.
    let o = capped(&d, &["exec", "p.out", "--max-cycles", "10", "--dump", "v:65536"], None);
    clean(&o, "dump inside");
    let o = capped(&d, &["exec", "p.out", "--max-cycles", "10", "--dump", "v:4"], None);
    assert!(o.stdout.contains("v[0..4] = 7 "), "{}", o.stdout);
}

#[test]
fn defect3_many_sections_and_chained_defines_end_quickly() {
    let d = dir("d3");
    let src: String = (0..66_000).map(|i| format!("\t.sect \"s{i}\"\n\t.word {i}\n")).collect();
    std::fs::write(d.join("s.asm"), src).unwrap();
    let o = capped(&d, &["asm", "s.asm"], None);
    rejected(&o, "65535", "66,000 sections");
    assert!(o.elapsed < Duration::from_secs(10), "{:?}", o.elapsed);
    let mut c = String::from("#define A0 1\n");
    for i in 1..=100_000 {
        c.push_str(&format!("#define A{i} A{}+1\n", i - 1));
    }
    c.push_str("int a = A100000;\n");
    std::fs::write(d.join("c.c"), c).unwrap();
    let o = capped(&d, &["cc", "c.c"], None);
    rejected(&o, "nested more than 4096", "chained #defines");
    assert!(o.elapsed < Duration::from_secs(10), "{:?}", o.elapsed);
}

#[test]
fn defect7_the_same_trace_file_twice_is_an_error_up_front() {
    let d = dir("d7");
    std::fs::write(d.join("p.asm"), "\t.global start\n\t.text\nstart:\tbr start\n").unwrap();
    std::fs::write(d.join("p.cmd"), "-e start\n-o p.out\np.obj\nMEMORY { E2: o = 80000000h l = 100h }\nSECTIONS { .text : {} > E2 }\n").unwrap();
    assert_eq!(capped(&d, &["asm", "p.asm"], None).code, Some(0));
    assert_eq!(capped(&d, &["link", "p.cmd"], None).code, Some(0));
    let o = capped(&d, &["exec", "p.out", "--trace", "same.txt", "--trace", "./same.txt"], None);
    rejected(&o, "the same file as --trace same.txt", "--trace twice");
    assert!(!d.join("same.txt").exists(), "nothing written before the error");
    let o = capped(&d, &["exec", "p.out", "--trace", "a.json", "--budget-report", "a.json"], None);
    rejected(&o, "the same file", "--trace and --budget-report");
}

#[test]
fn defect8_long_sums_and_else_if_chains_compile() {
    let d = dir("d8");
    std::fs::write(d.join("s.c"), format!("int f(int x) {{ return {}; }}\n", vec!["x"; 250].join("+"))).unwrap();
    let o = capped(&d, &["cc", "s.c"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    let chain: String = (1..=300).map(|i| format!(" else if (x == {i}) return {i};\n")).collect();
    std::fs::write(d.join("e.c"), format!("int f(int x) {{ if (x == 0) return 0;\n{chain} return -1; }}\n")).unwrap();
    let o = capped(&d, &["cc", "e.c"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    // Real nesting still has its limit, with its own message.
    std::fs::write(d.join("p.c"), format!("int a = {}1{};\n", "(".repeat(300), ")".repeat(300))).unwrap();
    rejected(&capped(&d, &["cc", "p.c"], None), "nested too deeply", "300 parentheses");
}

#[test]
fn defect10_objdump_lists_library_members() {
    let d = dir("d10");
    assert_eq!(capped(&d, &["lib", "--out", "."], None).code, Some(0));
    let o = capped(&d, &["objdump", "-t", "rts40.lib"], None);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert!(o.stdout.starts_with("In archive rts40.lib: 5 members"), "{}", &o.stdout[..200.min(o.stdout.len())]);
    for m in ["boot.obj", "divf.obj", "divi.obj", "sqrt.obj", "fabs.obj"] {
        assert!(o.stdout.contains(&format!("{m} (in rts40.lib):")), "{m}");
    }
    // A truncated library: a message naming the file, not a library's error text.
    let b = std::fs::read(d.join("rts40.lib")).unwrap();
    std::fs::write(d.join("cut.lib"), &b[..b.len() / 2]).unwrap();
    let o = capped(&d, &["objdump", "-h", "cut.lib"], None);
    clean(&o, "cut.lib");
    assert_eq!(o.code, Some(1));
    assert!(o.stderr.contains("cut.lib"), "{}", o.stderr);
}

// --------------------------------------------------------------------- the suite

/// xorshift64*: fixed seed, so every run of the suite feeds the same inputs.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Byte-level mutations: flip, insert, delete, duplicate a slice, truncate.
fn mutate(r: &mut Rng, src: &[u8]) -> Vec<u8> {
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

fn seeds() -> Vec<(&'static str, Vec<u8>)> {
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
fn generated(r: &mut Rng) -> (&'static str, Vec<u8>) {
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

#[test]
fn robustness_suite() {
    let d = dir("suite");
    let mut r = Rng(0x1998_0417_C40E_u64);
    let seeds = seeds();
    let t0 = Instant::now();
    let mut runs = 0;
    let n = std::env::var("C40_ROBUST_RUNS").ok().and_then(|v| v.parse().ok()).unwrap_or(1500usize);
    for k in 0..n {
        let (kind, bytes) = if k % 4 == 3 {
            generated(&mut r)
        } else {
            let (kind, s) = &seeds[r.below(seeds.len())];
            (*kind, mutate(&mut r, s))
        };
        let (file, args): (&str, Vec<&str>) = match kind {
            "asm" => ("i.asm", vec!["asm", "i.asm", "-o", "i.obj"]),
            "cc" => ("i.c", vec!["cc", "i.c", "-o", "i.s"]),
            "cmd" => ("i.cmd", vec!["link", "i.cmd"]),
            "coff" => ("i.obj", vec!["objdump", "-h", "-t", "-r", "-d", "-l", "i.obj"]),
            _ => ("i.hex", vec!["dis", "i.hex"]),
        };
        std::fs::write(d.join(file), &bytes).unwrap();
        let o = capped(&d, &args, None);
        clean(&o, &format!("run {k} ({kind}, {} bytes)", bytes.len()));
        runs += 1;
    }
    eprintln!("robustness_suite: {runs} runs in {:?}", t0.elapsed());
}
