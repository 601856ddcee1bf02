//! Bad inputs: each gives one clear diagnostic at the right `file:line:col`, never a panic;
//! several errors in one file are all reported; random and mutated text never panics.

use c40_isr_kernel::asm::{assemble_with_loader, AsmOptions, Diagnostic, Severity};
use proptest::prelude::*;

fn run(src: &str) -> Result<c40_isr_kernel::asm::Object, Vec<Diagnostic>> {
    let mut loader = |name: &str, _from: &str| -> Result<(String, String), String> {
        match name {
            "ok.inc" => Ok(("ok.inc".into(), "\t.word 7\n".into())),
            "bad.inc" => Ok(("bad.inc".into(), "\t.word 1\n\tbogus r0\n".into())),
            "self.inc" => Ok(("self.inc".into(), "\t.include \"self.inc\"\n".into())),
            _ => Err(format!("cannot find `{name}`")),
        }
    };
    assemble_with_loader(src, "t.asm", &AsmOptions::default(), &mut loader)
}

fn errors(src: &str) -> Vec<String> {
    match run(src) {
        Ok(_) => vec![],
        Err(d) => d.iter().filter(|d| d.severity == Severity::Error).map(|d| d.to_string()).collect(),
    }
}

/// (source, expected single diagnostic prefix `file:line:col: error: `, text it contains)
const BAD: &[(&str, &str, &str)] = &[
    ("\tfoo r0,r1\n", "t.asm:1:2", "unknown instruction `foo`"),
    ("\tabsf ar1,r0\n", "t.asm:1:7", "AR1 is not allowed as the source"),
    ("\tldi r0,ivtp\n", "t.asm:1:9", "expansion register"),
    ("\taddi 70000,r0\n", "t.asm:1:7", "out of range -32768..65535"),
    ("\tldf 300.0,r0\n", "t.asm:1:6", "short float"),
    ("\tldi @undef_sym,r0\n", "t.asm:1:7", "undefined symbol `undef_sym`"),
    ("\t.space undef\n", "t.asm:1:9", "`undef` must be defined before"),
    ("\t.string \"abc\n", "t.asm:1:10", "unterminated string"),
    ("\t.bss x\n", "t.asm:1:7", ".bss takes `symbol, size"),
    ("\t.align 3\n", "t.asm:1:9", "not a power of two"),
    ("lbl:\tnop\nlbl:\tnop\n", "t.asm:2:1", "symbol `lbl` is already defined (at t.asm:1)"),
    ("\t.include \"missing.inc\"\n", "t.asm:1:11", "cannot find `missing.inc`"),
    ("\tldi *+ar0(300),r0\n", "t.asm:1:12", "displacement 300 out of range 0..255"),
    ("\tldi *+r0(1),r0\n", "t.asm:1:8", "needs an auxiliary register AR0–AR7"),
    ("\tb $+40000\n", "t.asm:1:4", "outside the 16-bit displacement"),
    ("\ttrap 600\n", "t.asm:1:7", "out of range 0..511"),
    ("\t.frob 1\n", "t.asm:1:2", "unknown directive `.frob`"),
    ("\tpush\n", "t.asm:1:2", "PUSH takes one register operand"),
    ("\tmpyf3 *ar0,*ar1,r2 || addf3 r4,r5,r2\n", "t.asm:1:18", "multiply destination must be R0 or R1"),
    ("\tldi r0,r1,r2,r3\n", "t.asm:1:2", "takes"),
    ("\t.word 1.5\n", "t.asm:1:8", "needs .float"),
    ("\tldi 0x1G,r0\n", "t.asm:1:6", "malformed hexadecimal number"),
    ("\tldi (1+2,r0\n", "t.asm:1:10", "expected `)`"),
    ("\t.word 1\n||\tsti r0,*ar0\n", "t.asm:2:4", "`||` must follow a single instruction"),
    ("\tnop\n||\tsti r0,*ar0\n", "t.asm:1:2", "NOP has no parallel-store form"),
    ("\t.bss buf,4\n\t.sect \".bss\"\n\tnop\n", "t.asm:3:2", "uninitialized section"),
    ("\t.include \"bad.inc\"\n", "bad.inc:2:2", "unknown instruction `bogus`"),
    ("\t.include \"self.inc\"\n", "self.inc:1:11", "nested more than 16 deep"),
    ("r0:\tnop\n", "t.asm:1:1", "register name"),
    ("\tlda ar1,ar1\n", "t.asm:1:6", "different registers"),
    ("\t.if 1\n\tnop\n", "t.asm:1:2", "`.if` without `.endif`"),
    ("x\t.set y+1\ny\t.set x+1\n\t.word x\n", "t.asm:1:1", "defined in terms of itself"),
    ("\tldi *ar0++(ir1)b,r0\n", "t.asm:1:6", "bit-reversed addressing is only"),
    ("\tsubf3 r1,*+ar0(5),r2\n", "t.asm:1:8", "no encoding"),
];

#[test]
fn bad_inputs() {
    assert!(BAD.len() >= 15);
    let mut fails = Vec::new();
    for (src, at, msg) in BAD {
        let e = errors(src);
        let ok = e.len() == 1 && e[0].starts_with(&format!("{at}: error: ")) && e[0].contains(msg);
        if !ok {
            fails.push(format!("{src:?}\n    want {at}: …{msg}…\n    got  {e:?}"));
        }
    }
    assert!(fails.is_empty(), "{}", fails.join("\n"));
}

#[test]
fn several_errors_are_all_reported_in_order() {
    let e = errors("\tfoo\n\tldi r0\n\tnop\n\tabsf ar0,r0\n\t.word undefined_x\n");
    assert_eq!(e.len(), 3, "{e:?}");
    assert!(e[0].starts_with("t.asm:1:2:"));
    assert!(e[1].starts_with("t.asm:4:7:"));
    assert!(e[2].starts_with("t.asm:5:8:"));
}

#[test]
fn a_bad_line_keeps_its_word() {
    // Line 2 fails; the branch on line 3 still measures from the right addresses (no
    // second, spurious error), and a `||` after a failed line adds nothing.
    let e = errors("\t.text\n\tfoo r0\n||\tsti r0,*ar0\n\tb $+40000\n\tb x\nx:\tnop\n");
    assert_eq!(e.len(), 2, "{e:?}");
    assert!(e[0].starts_with("t.asm:2:2:"));
    assert!(e[1].starts_with("t.asm:4:4:"));
}

#[test]
fn instruction_in_column_one_warns() {
    let o = run("nop\n").unwrap();
    assert_eq!(o.warnings.len(), 1);
    assert!(o.warnings[0].to_string().starts_with("t.asm:1:1: warning: `nop` in column 1 is taken as a label"));
}

#[test]
fn warnings_do_not_fail() {
    let o = run("\tldi *ar0,r0 || ldi *ar1,r0\n").unwrap();
    assert_eq!(o.warnings.len(), 1);
    assert!(o.warnings[0].to_string().starts_with("t.asm:1:"), "{}", o.warnings[0]);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, .. ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(s in "[ -~\t\n]{0,200}") {
        let _ = run(&s);
    }

    #[test]
    fn random_unicode_never_panics(s in "\\PC{0,120}") {
        let _ = run(&s);
    }

    #[test]
    fn random_statements_never_panic(
        m in "(ldi|ldf|addi3|mpyf3|b|dbnz|sti|stik|lda|.word|.float|.field|.set|.sect|.bss|rptb|ldp|x)",
        ops in "[ -~]{0,40}",
        par in "(| \\|\\| sti r1,\\*ar1| \\|\\| addf3 r2,r3,r2)",
    ) {
        let _ = run(&format!("L1:\t{m} {ops}{par}\n$1:\t{m} {ops}\n"));
    }

    #[test]
    fn mutated_programs_never_panic(
        pos in 0usize..2000,
        del in 0usize..8,
        ins in "[ -~\t\n|*@$%()\"']{0,6}",
    ) {
        const PROG: &str = include_str!("../fixtures/prog1.asm");
        let extra = "\n\tldf 1.0e-3,r0\n$1:\tb $1\n\t.field 3,4\n\t.float -1.5e2\n\taddf3 *+ar0(5),r1,r2\n\
                     \tmpyf3 *ar0++,r1,r0 || addf3 r2,*ar1--,r2\n\t.set x, 1\n";
        let base = format!("{PROG}{extra}");
        let mut b: Vec<char> = base.chars().collect();
        let p = pos.min(b.len());
        let q = (p + del).min(b.len());
        b.splice(p..q, ins.chars());
        let s: String = b.into_iter().collect();
        let _ = run(&s);
    }
}
