//! Every command line the README shows runs as shown: the `c40emu …` (and `cargo run --release
//! -- …`) lines of its indented code blocks are read from README.md, section by section, and
//! run with the built binary in one fresh directory per section, in the README's order (a
//! block's later line reads the files an earlier one wrote: `identify rec.csv` after the
//! `--record-adc rec.csv` run, `--config run.json` after `--dump-config run.json`).
//!
//! How a line becomes a command: a line ending in `\` goes on with the next; `&&` splits a
//! line into commands run one after the other; a word starting with `#` ends the line (a
//! comment); '…' and "…" quote as in the shell. A block whose first line names a file in a
//! comment (`# sweep.toml`, `… ; x.asm`) and holds no command before it is that file's text,
//! written before the block's commands run. Lines `c40> …` after a `debug` command are its
//! input (the prompt and comments removed).
//!
//! The command text is run unchanged except for these rewrites ([`rewrite`]), each of which
//! keeps what the line shows and only shortens it:
//! - `cargo run --release -- ARGS` → the built `c40emu ARGS`;
//! - an argument under `isr-kernel/` or `tests/fixtures/` (the README runs from the repository
//!   root) → that file of the repository;
//! - `run … --budget-report F` gets `--points 300` (a budget report steps every instruction,
//!   4–6× the run time; 23 s for the full sdof-z record at 64 Hz);
//! - `sweep FILE|--base …` (not `merge`) gets `--shard 0/20` (12 of the 240 points of the
//!   README's sweep.toml, 2 of the 40 of its `--axis` line; `--resume` resumes that shard);
//! - `reproduce SECTIONS…` (not `merge`) runs `sec-5.5` with `--seeds 1` instead of the named
//!   sections and seeds (`all` is 2.5 minutes wall: [`readme_reproduce_all_as_printed`], ignored
//!   by default, runs it as printed); a `--shard 0/N --out s0` line whose comment goes on
//!   `… 1/N, …` runs every shard `I/N --out sI`, so the `merge s0 s1 s2 s3` after it has them.
//!
//! Files only the user has (a placeholder `MYISR.OUT`, `f.obj`, the corpus files an example
//! assembles) are made by [`provide`] before the section's commands run; a command that
//! cannot run at all is in [`SKIP`] with its reason. [`readme_every_command_is_run_or_skipped`]
//! fails when a README section with commands has no test here, or a skip names no README line.
//! The other lines of the code blocks are not run: the test command (`cargo test --release
//! --workspace`, checked to be `.ci/run`'s), fuzzing (nightly, minutes), `scripts/speed`, `scripts/pgo-profile` and
//! the benchmarks (minutes of measurement).
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The README sections whose commands the tests below run (one `#[test]` each).
const SECTIONS: &[&str] = &[
    "The two commands",
    "Building your own kernel",
    "`run` in a few lines",
    "A run as a description, and sweeps",
    "The report's experiments (issue 18)",
    "Debugging a kernel: `c40emu debug`",
    "Other people's C3x/C4x assembly",
    "Libraries: `c40emu ar` and `.mlib`",
    "How close to the report",
];

/// README command lines (the text as printed, continuation joined, comment removed) that the
/// tests do not run, with the reason. Keep it short: prefer providing a file.
const SKIP: &[(&str, &str)] = &[];

/// One command as the README prints it: its line, its words, its comment, its input.
#[derive(Debug, Clone)]
struct Cmd {
    line: usize,
    words: Vec<String>,
    comment: String,
    stdin: Option<String>,
}

/// An indented code block: the file its first lines define (if any), then its commands.
#[derive(Debug, Default)]
struct Block {
    section: String,
    file: Option<(String, String)>,
    cmds: Vec<Cmd>,
}

/// Shell-like words of `s` and the comment after them (`#` at a word's start, unquoted).
fn words(s: &str) -> (Vec<String>, String) {
    let (mut out, mut cur, mut quote, mut in_word) = (Vec::new(), String::new(), None, false);
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '\'' | '"') => (quote, in_word) = (Some(c), true),
            (None, '#') if !in_word => return (out, s[i + 1..].trim().to_string()),
            (None, c) if c.is_whitespace() => {
                if in_word {
                    out.push(std::mem::take(&mut cur));
                }
                in_word = false;
            }
            (None, c) => {
                cur.push(c);
                in_word = true;
            }
        }
    }
    assert!(quote.is_none(), "unterminated quote in README line `{s}`");
    if in_word {
        out.push(cur);
    }
    (out, String::new())
}

fn is_command(l: &str) -> bool {
    let l = l.trim_start();
    l.starts_with("c40emu ") || l.starts_with("cargo run --release -- ")
}

/// The README's indented code blocks (4 spaces, after a blank line), with their section.
fn blocks(readme: &str) -> Vec<Block> {
    let (mut out, mut section, mut raw) = (Vec::new(), String::new(), Vec::<(usize, &str)>::new());
    let (mut prev_blank, mut in_block) = (true, false);
    let lines: Vec<&str> = readme.lines().collect();
    for (i, l) in lines.iter().enumerate() {
        if let Some(h) = l.strip_prefix("## ").or_else(|| l.strip_prefix("### ")) {
            section = h.trim().to_string();
        }
        if l.starts_with("    ") && (in_block || prev_blank) {
            if !in_block {
                out.push(Block { section: section.clone(), ..Block::default() });
                raw.clear();
            }
            in_block = true;
            raw.push((i + 1, &l[4..]));
        } else if !l.trim().is_empty() && in_block {
            in_block = false;
            parse_block(out.last_mut().unwrap(), &raw);
        }
        prev_blank = l.trim().is_empty();
    }
    if in_block {
        parse_block(out.last_mut().unwrap(), &raw);
    }
    out
}

fn parse_block(b: &mut Block, raw: &[(usize, &str)]) {
    let mut text = Vec::new();
    let mut i = 0;
    while i < raw.len() {
        let (n, l) = raw[i];
        if is_command(l) {
            let mut joined = l.trim().to_string();
            while joined.ends_with('\\') && i + 1 < raw.len() {
                joined.pop();
                i += 1;
                joined = format!("{} {}", joined.trim_end(), raw[i].1.trim());
            }
            let (w, comment) = words(&joined);
            for part in w.split(|w| w == "&&") {
                b.cmds.push(Cmd { line: n, words: part.to_vec(), comment: comment.clone(), stdin: None });
            }
        } else if let (Some(input), Some(c)) = (l.trim_start().strip_prefix("c40> "), b.cmds.last_mut()) {
            let line = words(input).0.join(" ") + "\n";
            c.stdin.get_or_insert_with(String::new).push_str(&line);
        } else if b.cmds.is_empty() {
            text.push(l);
        }
        i += 1;
    }
    let first = text.first().map(|l| l.trim_end()).unwrap_or("");
    let name = first.strip_prefix("# ").or_else(|| first.rsplit_once("; ").map(|(_, n)| n));
    if let Some(name) = name.filter(|n| n.contains('.') && !n.contains(' ')) {
        let body = text.iter().map(|l| format!("{l}\n")).collect::<String>();
        b.file = Some((name.to_string(), body.trim_end().to_string() + "\n"));
    }
}

fn readme() -> String {
    std::fs::read_to_string(Path::new(ROOT).join("README.md")).expect("README.md")
}

fn section_blocks(section: &str) -> Vec<Block> {
    let bs: Vec<Block> = blocks(&readme()).into_iter().filter(|b| b.section == section).collect();
    assert!(bs.iter().any(|b| !b.cmds.is_empty()), "README section `{section}` shows no command");
    bs
}

fn has(w: &[String], s: &str) -> bool {
    w.iter().any(|x| x == s)
}

/// The commands actually run for a README command (see the module doc): its words after
/// `c40emu`, one list per command.
fn rewrite(c: &Cmd, reduced: bool) -> Vec<Vec<String>> {
    let mut w: Vec<String> = match c.words.first().map(String::as_str) {
        Some("cargo") => c.words[4..].to_vec(),
        _ => c.words[1..].to_vec(),
    };
    for a in w.iter_mut() {
        if a.starts_with("isr-kernel/") || a.starts_with("tests/fixtures/") {
            *a = format!("{ROOT}/{a}");
        }
    }
    let sub = w.first().cloned().unwrap_or_default();
    let merge = w.get(1).is_some_and(|s| s == "merge");
    if sub == "run" && has(&w, "--budget-report") && !has(&w, "--points") && reduced {
        w.extend(["--points".into(), "300".into()]);
    }
    if sub == "sweep" && !merge && !has(&w, "--shard") && reduced {
        w.extend(["--shard".into(), "0/20".into()]);
    }
    if sub == "reproduce" && !merge && reduced {
        let mut r = vec![sub.clone(), "sec-5.5".into()];
        let mut it = w[1..].iter().skip_while(|a| !a.starts_with('-'));
        while let Some(a) = it.next() {
            if a == "--seeds" {
                it.next();
            } else {
                r.push(a.clone());
            }
        }
        r.extend(["--seeds".into(), "1".into()]);
        w = r;
    }
    let shard = w.iter().position(|a| a == "--shard").map(|i| i + 1);
    let out = w.iter().position(|a| a == "--out").map(|i| i + 1);
    if let (Some(s), Some(o), true) = (shard, out, c.comment.starts_with('…')) {
        let n: usize = w[s].strip_prefix("0/").and_then(|n| n.parse().ok()).expect("a `--shard 0/N` line");
        let stem = w[o].strip_suffix('0').expect("its `--out` ends in 0").to_string();
        return (0..n)
            .map(|i| {
                let mut v = w.clone();
                (v[s], v[o]) = (format!("{i}/{n}"), format!("{stem}{i}"));
                v
            })
            .collect();
    }
    vec![w]
}

/// Runs `args` in `dir` (at most `limit_s`); panics naming the README line when it fails.
fn run_one(dir: &Path, c: &Cmd, args: &[String], limit_s: u64) -> String {
    let logs = crate::test_dir("c40-cli-readme-log");
    let (so, se) = (logs.join("stdout"), logs.join("stderr"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_c40emu"))
        .args(args)
        .current_dir(dir)
        .stdin(if c.stdin.is_some() { Stdio::piped() } else { Stdio::null() })
        .stdout(std::fs::File::create(&so).unwrap())
        .stderr(std::fs::File::create(&se).unwrap())
        .spawn()
        .expect("run c40emu");
    if let (Some(input), Some(mut pipe)) = (&c.stdin, child.stdin.take()) {
        use std::io::Write;
        pipe.write_all(input.as_bytes()).unwrap();
    }
    let start = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed().as_secs() > limit_s {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let (out, err) = (std::fs::read_to_string(&so).unwrap_or_default(), std::fs::read_to_string(&se).unwrap_or_default());
    let shown = c.words.join(" ");
    // Seen with --nocapture: what ran, and how long it took.
    eprintln!("README.md:{}: c40emu {}  ({:.1} s)", c.line, args.join(" "), start.elapsed().as_secs_f64());
    let how = match status {
        None => format!("killed after {limit_s} s"),
        Some(s) => s.code().map_or_else(|| format!("{s}"), |c| format!("exit {c}")),
    };
    assert!(
        status.is_some_and(|s| s.success()),
        "README.md:{}: `{shown}` (run as `c40emu {}`) failed ({how}, {:.1} s)\nstdout:\n{out}\nstderr:\n{err}",
        c.line,
        args.join(" "),
        start.elapsed().as_secs_f64()
    );
    out
}

/// Runs a README section's commands in one fresh directory after `provide`; the stdout of
/// each command that ran, by README line.
fn run_section(section: &str, reduced: bool) -> (crate::TestDir, Vec<(usize, String)>) {
    let dir = crate::test_dir("c40-cli-readme");
    provide(section, &dir);
    let mut outs = Vec::new();
    for b in section_blocks(section) {
        if let Some((name, text)) = &b.file {
            std::fs::write(dir.join(name), text).unwrap();
        }
        for c in &b.cmds {
            if SKIP.iter().any(|(s, _)| *s == c.words.join(" ")) {
                continue;
            }
            for args in rewrite(c, reduced) {
                // As printed, `reproduce all` takes 4.6 minutes wall at load 5 on 2 cores.
                outs.push((c.line, run_one(&dir, c, &args, if reduced { 300 } else { 1800 })));
            }
        }
    }
    (dir, outs)
}

/// `c40emu args` in `dir`, which must succeed (building the files a section's commands take).
fn c40emu(dir: &Path, args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).args(args).current_dir(dir).output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

/// The files a section's commands name that only the user has, made here.
fn provide(section: &str, dir: &Path) {
    let root = PathBuf::from(ROOT);
    let (sdof_c, sdof_cmd) = (root.join("isr-kernel/kernels/C40SDOF.C"), root.join("isr-kernel/cmd/C40SDOF.CMD"));
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    match section {
        // MY.OUT: what "Building your own kernel" builds, as it builds it.
        "`run` in a few lines" => c40emu(dir, &["build", sdof_c.to_str().unwrap(), "--cmd", sdof_cmd.to_str().unwrap(), "-o", "MY.OUT"]),
        // MYISR.OUT: a kernel that writes the DAC — C40SDOF.C echoing its response to channel 0.
        "The report's experiments (issue 18)" => {
            let src = std::fs::read_to_string(&sdof_c).unwrap();
            let at = "  u = (u >> 16);\n";
            assert!(src.contains(at), "C40SDOF.C changed: {at:?}");
            write("MYISR.C", &src.replacen(at, &format!("{at}  *DM1_CH0_IN_DATA = y << 16;\n"), 1));
            c40emu(dir, &["build", "MYISR.C", "--cmd", sdof_cmd.to_str().unwrap(), "-o", "MYISR.OUT"]);
        }
        // The corpus files the example names (the README points at tests/fixtures/ti-corpus/).
        "Other people's C3x/C4x assembly" => {
            for f in ["fir_v430.asm", "start.asm", "fir.cmd"] {
                std::fs::copy(root.join("tests/fixtures/ti-corpus").join(f), dir.join(f)).unwrap();
            }
        }
        // f.obj/g.obj (two functions), main.obj (calls _f), and the macros SAVE and ADD3.
        "Libraries: `c40emu ar` and `.mlib`" => {
            write("f.asm", "\t.global _f\n\t.text\n_f:\tldi 1, R0\n\trets\n");
            write("g.asm", "\t.global _g\n\t.text\n_g:\tldi 2, R0\n\trets\n");
            write("main.asm", "\t.global _start, _f\n\t.text\n_start:\tcall _f\nhalt:\tbr halt\n");
            for f in ["f.asm", "g.asm", "main.asm"] {
                c40emu(dir, &["asm", f]);
            }
            write("SAVE.asm", "SAVE\t.macro reg\n\tpush reg\n\t.endm\n");
            write("ADD3.asm", "ADD3\t.macro a, b, c\n\taddi a, c\n\taddi b, c\n\t.endm\n");
        }
        // `--readme README.md` rewrites the file's summary: a copy of it.
        "How close to the report" => {
            std::fs::copy(root.join("README.md"), dir.join("README.md")).unwrap();
        }
        _ => {}
    }
}

/// The output of the command at README `line` containing `needle`, or a panic saying so.
fn output_at<'a>(outs: &'a [(usize, String)], readme_text: &str, needle: &str) -> &'a str {
    let line = readme_text.lines().position(|l| is_command(l) && l.contains(needle)).expect(needle) + 1;
    &outs.iter().find(|(n, _)| *n == line).unwrap_or_else(|| panic!("README.md:{line} did not run")).1
}

#[test]
fn readme_the_two_commands() {
    let text = readme();
    // Stated exactly: the set-up lines, and the test command is .ci/run's.
    assert!(text.contains("\n    cargo run --release -- run\n"), "README's first command");
    assert!(text.contains("\n    cargo test --release --workspace\n"), "README's test command");
    let ci = std::fs::read_to_string(Path::new(ROOT).join(".ci/run")).unwrap();
    assert!(ci.lines().any(|l| l == "cargo test --release --workspace"), ".ci/run runs the README's test command");
    let (dir, outs) = run_section("The two commands", true);
    // "writes `c40emu-out/`", and the summary the README describes.
    assert!(dir.join("c40emu-out/SDModPar.dat").is_file() && dir.join("c40emu-out/PCSDOF.json").is_file());
    let so = output_at(&outs, &text, "cargo run --release -- run");
    assert!(so.contains("the identification matches the bench within the tolerances"), "{so}");
}

#[test]
fn readme_building_your_own_kernel() {
    let (dir, _) = run_section("Building your own kernel", true);
    assert!(dir.join("MY.OUT").is_file());
}

#[test]
fn readme_run_in_a_few_lines() {
    let (dir, _) = run_section("`run` in a few lines", true);
    // "replay it: same .dat bytes"
    for f in ["SDModPar.dat", "SDWeight.dat"] {
        assert_eq!(std::fs::read(dir.join("a").join(f)).unwrap(), std::fs::read(dir.join("b").join(f)).unwrap(), "{f}");
    }
}

#[test]
fn readme_descriptions_and_sweeps() {
    let (dir, _) = run_section("A run as a description, and sweeps", true);
    assert!(dir.join("again/SDModPar.dat").is_file() && dir.join("sw/sweep.csv").is_file());
}

#[test]
fn readme_the_reports_experiments() {
    let text = readme();
    let (dir, outs) = run_section("The report's experiments (issue 18)", true);
    // "§3.2's seven weights 1.2213 … 0.0857" (the report's §3.2 figures).
    let so = output_at(&outs, &text, "c40emu identify rec.csv --model 2dof");
    assert!(so.contains("W1          1.2213") && so.contains("W7          0.0857"), "{so}");
    // The kernel's NLMS on the same samples ends near them (§3.2 Case 2, α 1.0 at 128 Hz).
    let so = output_at(&outs, &text, "c40emu identify rec.csv --online");
    assert!(so.contains("W1          1.2211") && so.contains("W7          0.0859") && so.contains("C40's"), "{so}");
    assert!(dir.join("online.csv").is_file());
    // §5.4.2.1 Case 1 replayed with α₂ 0.5: ζ₂ within the case's ±25 % of the bench's 0.021
    // warped at 400 Hz (0.0233, as the run's bench line prints it), where α₂ 0.015 stays low.
    let zeta2 = |so: &str| -> f64 {
        let mean = so.lines().filter(|l| l.contains("mean of the last 10 %")).last().unwrap_or_else(|| panic!("{so}"));
        mean.split("ζ = ").nth(1).and_then(|t| t.split(',').next()).and_then(|t| t.parse().ok()).unwrap_or_else(|| panic!("{mean}"))
    };
    let (fast, slow) = (zeta2(output_at(&outs, &text, "--alpha2 0.5")), zeta2(output_at(&outs, &text, "--alpha2 0.015")));
    assert!((fast / 0.0233 - 1.0).abs() < 0.25 && slow < 0.5 * 0.0233, "ζ₂ {fast} at α₂ 0.5, {slow} at 0.015");
    assert!(dir.join("dd.csv").is_file() && dir.join("dd/PCDDOFF.csv").is_file());
    for f in ["b.txt", "c40emu-out/spectrum.csv", "c40emu-out/probes.csv", "c40emu-out/dac.csv"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
}

#[test]
fn readme_debug_session() {
    let text = readme();
    let (_dir, outs) = run_section("Debugging a kernel: `c40emu debug`", true);
    let so = output_at(&outs, &text, "c40emu debug --kernel sdof");
    assert!(so.contains("breakpoint 1 at") && so.contains("<_c_int04>  C40SDOF.C:163"), "{so}");
    assert!(so.contains("breakpoint 2 at") && so.contains("<DIV_F40>"), "{so}");
    assert!(!so.contains("error"), "a README debugger command was refused:\n{so}");
}

#[test]
fn readme_other_peoples_assembly() {
    let text = readme();
    let (dir, outs) = run_section("Other people's C3x/C4x assembly", true);
    assert!(dir.join("x.lst").is_file() && dir.join("fir.out").is_file());
    let so = output_at(&outs, &text, "c40emu exec fir.out");
    assert!(so.contains("_result = "), "{so}");
}

#[test]
fn readme_ar_and_mlib() {
    let (dir, _) = run_section("Libraries: `c40emu ar` and `.mlib`", true);
    assert!(dir.join("macs.lib").is_file());
}

#[test]
fn readme_reproduce_reduced() {
    let (dir, _) = run_section("How close to the report", true);
    assert!(dir.join("r/REPRODUCTION.md").is_file() && dir.join("docs/reproduction/REPRODUCTION.md").is_file());
}

/// The reproduction commands as printed (`all`, 3 and 5 seeds, four shards): minutes.
#[test]
#[ignore]
fn readme_reproduce_all_as_printed() {
    let (dir, _) = run_section("How close to the report", false);
    assert!(dir.join("r/REPRODUCTION.md").is_file());
}

/// The command table of "What you can do with it": each row two cells (a `|` inside a code
/// span escaped, or the row falls apart when rendered), and every `--option` a synopsis names
/// is one its subcommand's `--help` lists (an option renamed leaves no stale synopsis).
#[test]
fn readme_command_table_names_existing_options() {
    let text = readme();
    let rows: Vec<(usize, &str)> = text.lines().enumerate().filter(|(_, l)| l.starts_with("| `c40emu ")).collect();
    assert!(rows.len() > 15, "the command table has {} rows", rows.len());
    for (n, row) in rows {
        let cells = row.replace("\\|", "").matches('|').count() - 1;
        assert_eq!(cells, 2, "README.md:{}: {cells} cells (an unescaped `|`?)", n + 1);
        let synopsis = row.split(" | ").next().unwrap();
        for span in synopsis.split('`').skip(1).step_by(2).filter(|s| s.starts_with("c40emu ")) {
            let w: Vec<&str> = span.split_whitespace().collect();
            let sub: Vec<&str> = w[1..].iter().take_while(|a| a.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-') && !a.starts_with('-')).copied().collect();
            let o = Command::new(env!("CARGO_BIN_EXE_c40emu")).args(&sub).arg("--help").output().unwrap();
            let help = String::from_utf8_lossy(&o.stdout);
            assert!(o.status.success(), "README.md:{}: `c40emu {} --help` fails", n + 1, sub.join(" "));
            for opt in span.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-')).filter(|t| t.starts_with("--")) {
                assert!(help.contains(opt), "README.md:{}: `c40emu {}` has no {opt}:\n{help}", n + 1, sub.join(" "));
            }
        }
    }
}

/// What is wrong with the README's commands against [`SECTIONS`] and [`SKIP`]: a command in
/// a section no test runs, a skip naming no command, a tested section without commands.
fn uncovered(bs: &[Block]) -> Vec<String> {
    let mut bad = Vec::new();
    for b in bs {
        for c in &b.cmds {
            if !SECTIONS.contains(&b.section.as_str()) {
                let s = &b.section;
                bad.push(format!("README.md:{}: `{}` is in section `{s}`, which no test of cli-tests/readme.rs runs: add it", c.line, c.words.join(" ")));
            }
            if c.words.len() < 2 {
                bad.push(format!("README.md:{}: an empty command", c.line));
            }
        }
    }
    for (s, why) in SKIP {
        if !bs.iter().flat_map(|b| &b.cmds).any(|c| c.words.join(" ") == *s) {
            bad.push(format!("skip entry `{s}` ({why}) names no README command"));
        }
    }
    for s in SECTIONS {
        if !bs.iter().any(|b| b.section == *s && !b.cmds.is_empty()) {
            bad.push(format!("section `{s}` has no command any more"));
        }
    }
    bad
}

#[test]
fn readme_every_command_is_run_or_skipped() {
    let bs = blocks(&readme());
    let n = bs.iter().map(|b| b.cmds.len()).sum::<usize>();
    assert!(n > 30, "{n} commands found: the README's layout changed?");
    let bad = uncovered(&bs);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    // A command in a new section is caught.
    let mut more = blocks(&readme());
    more.extend(blocks("### New things\n\n    c40emu frobnicate --now\n"));
    assert_eq!(uncovered(&more), ["README.md:3: `c40emu frobnicate --now` is in section `New things`, which no test of cli-tests/readme.rs runs: add it"]);
}

#[test]
fn readme_lines_become_commands() {
    let text = "## S\n\n    # a.toml\n    k = 1\n\n    c40emu run --x 'a b' \\\n        --y [0,0]   # note\n    c40emu lib --out . && c40emu asm \"q.asm\"\n    c40emu debug\n    c40> ba X   # why\n    c40> run\n";
    let bs = blocks(text);
    assert_eq!(bs.len(), 1);
    assert_eq!(bs[0].file, Some(("a.toml".to_string(), "# a.toml\nk = 1\n".to_string())));
    let w: Vec<Vec<&str>> = bs[0].cmds.iter().map(|c| c.words.iter().map(String::as_str).collect()).collect();
    assert_eq!(w, [vec!["c40emu", "run", "--x", "a b", "--y", "[0,0]"], vec!["c40emu", "lib", "--out", "."], vec!["c40emu", "asm", "q.asm"], vec!["c40emu", "debug"]]);
    assert_eq!(bs[0].cmds[0].comment, "note");
    assert_eq!(bs[0].cmds[3].stdin.as_deref(), Some("ba X\nrun\n"));
    let c = Cmd { line: 1, words: words("c40emu reproduce all --shard 0/3 --out s0").0, comment: "… 1/3".into(), stdin: None };
    let r = rewrite(&c, true);
    assert_eq!(r.len(), 3);
    assert_eq!(r[2], ["reproduce", "sec-5.5", "--shard", "2/3", "--out", "s2", "--seeds", "1"]);
}
