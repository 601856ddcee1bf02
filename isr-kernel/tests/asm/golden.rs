//! Golden encodings (binutils 2.40 gas -m40, `tests/fixtures/golden/c4x-encodings-dev.tsv`):
//! every statement assembled alone at address 0 as `\t.text\n\t<asm_text>\n` gives
//! `words_hex` (golden README "How each row was made").

use c40_isr_kernel::asm::{assemble, AsmOptions};

fn fixture(name: &str) -> String {
    let p = format!("{}/../tests/fixtures/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// Assemble one statement; the .text words, or the error text.
pub fn words(stmt: &str) -> Result<Vec<u32>, String> {
    let src = format!("\t.text\n\t{stmt}\n");
    match assemble(&src, "row.asm", &AsmOptions::default()) {
        Ok(o) => {
            let t = o.coff.sections.iter().find(|s| s.name == ".text").unwrap();
            if t.relocs.is_empty() {
                Ok(t.data.clone())
            } else {
                Err(format!("unexpected relocation {:?}", t.relocs))
            }
        }
        Err(d) => Err(d.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("; ")),
    }
}

/// Rows where gas is wrong and we rightly reject: the PC-relative displacement to the
/// written target does not fit its field, and gas silently keeps the low bits (the CPU
/// would branch somewhere else: `bd $-0x7fff` at 0 needs −32770, gas stores +32766).
const EXCEPTIONS: &[(&str, &str)] = &[
    ("bd $-0x7fff", "16-bit displacement overflow must be an error"),
    ("laj $-0x7fffff", "24-bit displacement overflow must be an error"),
];

#[test]
fn encodings_dev_tsv() {
    let text = fixture("c4x-encodings-dev.tsv");
    let mut fails = Vec::new();
    let mut n = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() < 2 {
            continue;
        }
        n += 1;
        if let Some((_, why)) = EXCEPTIONS.iter().find(|(t, _)| *t == f[0]) {
            let e = words(f[0]).expect_err(why);
            assert!(e.contains("outside the"), "{}: {e}", f[0]);
            continue;
        }
        let want: Vec<u32> = f[1].split_whitespace().map(|w| u32::from_str_radix(w, 16).unwrap()).collect();
        match words(f[0]) {
            Ok(w) if w == want => {}
            Ok(w) => fails.push(format!("{:40} want {:08x?} got {:08x?}", f[0], want, w)),
            Err(e) => fails.push(format!("{:40} want {:08x?} got error {e}", f[0], want)),
        }
    }
    assert!(n > 2000, "only {n} rows read");
    if !fails.is_empty() {
        panic!("{} of {n} rows differ:\n{}", fails.len(), fails.join("\n"));
    }
}


/// What we do with each row of `c4x-gas-quirks.tsv`.
enum Q {
    /// Same words as gas.
    Same,
    /// gas rejects it, and so do we (message must contain the text).
    BothReject(&'static str),
    /// gas accepts it; we rightly reject it (message must contain the text). Why: the note.
    WeReject(&'static str, &'static str),
    /// gas rejects it; we accept it with these words (why: the note).
    WeAccept(u32, &'static str),
}

const QUIRKS: &[(&str, Q)] = &[
    ("b 100", Q::Same),
    ("bd 100", Q::Same),
    ("br 100", Q::Same),
    ("call 0x10", Q::Same),
    ("db ar0,5", Q::Same),
    // Direct addressing keeps the 16 LSBs: DP supplies the rest (reference §5.1).
    ("ldi @0x12345,r0", Q::Same),
    ("ldi 40000,r0", Q::Same),
    ("ldi 65535,r0", Q::Same),
    ("addi3 -200,r1,r2", Q::WeReject("-128..127", "gas wraps -256..-129 into the 8-bit field")),
    ("addi3 -129,r1,r2", Q::WeReject("-128..127", "gas wraps -129 to +127")),
    ("addi3 128,r1,r2", Q::BothReject("-128..127")),
    ("and3 255,r0,r1", Q::BothReject("-128..127")),
    ("and3 -1,r0,r1", Q::Same),
    // AND with 2 operands is also AND3 with dst = src1 (the 3-less alias): the 16-bit form
    // cannot hold -1, the 3-operand one can, with the meaning the writer wanted.
    ("and -1,r0", Q::Same),
    ("addi3 *+ar0(40),r1,r2", Q::WeReject("not encodable", "gas masks the 5-bit displacement 40 to 8")),
    ("addi3 *+ar0(32),r1,r2", Q::WeReject("not encodable", "gas masks 32 to 0")),
    ("addi3 *-ar0(3),r1,r2", Q::BothReject("not encodable")),
    ("push ivtp", Q::WeReject("expansion register", "gas masks IVTP (32) to 5 bits: PUSH R0")),
    ("ldi ivtp,r0", Q::WeReject("expansion register", "0x20 is not a C40 register code")),
    ("ldi tvtp,r0", Q::WeReject("expansion register", "0x21 is not a C40 register code")),
    ("ldi ie,r0", Q::WeReject("TMS320C3x", "a C3x register name would silently mean another C40 register (DIE/IIE/IIF), issue #17")),
    ("ldi if,r1", Q::WeReject("TMS320C3x", "a C3x register name would silently mean another C40 register (DIE/IIE/IIF), issue #17")),
    ("ldi iof,r2", Q::WeReject("TMS320C3x", "a C3x register name would silently mean another C40 register (DIE/IIE/IIF), issue #17")),
    ("rcpf ar1,r0", Q::Same),
    ("float ar1,r0", Q::Same),
    ("ldf 4294967296,r0", Q::WeReject("short float", "gas casts to int: 2^32 wraps to 0.0")),
    ("ldf 1099511627776,r0", Q::WeReject("short float", "gas casts to int: 2^40 wraps to 0.0")),
    ("ldf 4294967297,r0", Q::WeReject("short float", "gas casts to int: wraps to 1.0")),
    ("ldf 3,r0", Q::Same),
    ("ldf 256.0,r0", Q::BothReject("short float")),
    ("ldf -256.0,r0", Q::Same),
    ("ldf 1e-3,r0", Q::BothReject("short float")),
    ("ldf 0.1,r0", Q::Same),
    // gas makes `inf` an implicit external (direct + PARTLS16); undeclared undefined
    // symbols are errors here, as in asm30.
    ("ldf inf,r0", Q::WeReject("undefined symbol `inf`", "undeclared symbols are not implicitly external")),
    ("ldf 0f1.5,r0", Q::BothReject("malformed number")),
    ("ldf 0e1.5,r0", Q::Same),
    ("ldi 1010b,r0", Q::WeAccept(0x0860_000A, "TI's binary suffix; gas confuses it with a `1b` local-label reference")),
    ("ldi 017q,r0", Q::Same),
    ("ldi 0ffffh,r0", Q::Same),
    ("ldp 0x12345", Q::BothReject("does not fit 16 bits")),
    ("ldp @0x12345", Q::BothReject("does not fit 16 bits")),
    ("ldp 0x30", Q::Same),
    ("ldpk 0x30", Q::Same),
    ("stik -5,*ar0", Q::Same),
    ("stik 16,*ar0", Q::BothReject("-16..15")),
    ("trap 511", Q::Same),
    ("trap 512", Q::BothReject("0..511")),
    ("rptbd r0", Q::Same),
    ("rptbd ar3", Q::Same),
    ("cmpf3 r1,r2", Q::Same),
    ("cmpi3 -5,r2", Q::Same),
    ("tstb3 *+ar0(5),ar2", Q::Same),
    ("nop", Q::Same),
    ("ldi *ar0++(0),r0", Q::Same),
    ("ldi *ar0++(0)%,r0", Q::Same),
    ("ldi *+ar0(0),r0", Q::Same),
    ("ldi *+ar0(256),r0", Q::BothReject("0..255")),
    ("ldi *ar0++(ir1)b,r0", Q::BothReject("bit-reversed")),
    ("ldi *ar0--(ir0)b,r0", Q::BothReject("bit-reversed")),
    ("lda ar0,ar0", Q::BothReject("different registers")),
    ("call r2", Q::BothReject("CALLU")),
    ("laj r2", Q::BothReject("LAJU")),
    ("idle2", Q::BothReject("revision 5")),
    ("lopower", Q::BothReject("C31/C32")),
    ("sigi", Q::Same),
    ("ldi r0,r0 || sti r1,*ar0", Q::BothReject("indirect")),
    ("ldi *+ar0(2),r0 || sti r1,*ar1", Q::BothReject("displacement 1, IR0 or IR1")),
    ("mpyf3 *ar0,*ar1,r2 || addf3 r4,r5,r2", Q::BothReject("R0 or R1")),
    ("subf3 r1,*+ar0(5),r2", Q::BothReject("no encoding")),
];

#[test]
fn gas_quirks_tsv() {
    let text = fixture("c4x-gas-quirks.tsv");
    let rows: Vec<(String, String)> = text
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            (f.len() >= 2).then(|| (f[0].to_string(), f[1].to_string()))
        })
        .collect();
    assert_eq!(rows.len(), QUIRKS.len(), "every quirk row has an expectation");
    for ((text, gas), (t, q)) in rows.iter().zip(QUIRKS) {
        assert_eq!(text, t);
        let gas_words: Option<Vec<u32>> = (!gas.starts_with("ERROR")).then(|| {
            gas.split(" [").next().unwrap().split_whitespace().map(|w| u32::from_str_radix(w, 16).unwrap()).collect()
        });
        let ours = words(text);
        match q {
            Q::Same => assert_eq!(ours.as_ref().ok(), gas_words.as_ref(), "{text}: {ours:?}"),
            Q::BothReject(m) => {
                assert!(gas_words.is_none(), "{text}: gas accepts it");
                let e = ours.expect_err(text);
                assert!(e.contains(m), "{text}: {e}");
            }
            Q::WeReject(m, why) => {
                assert!(gas_words.is_some(), "{text}: gas rejects it too");
                let e = ours.expect_err(why);
                assert!(e.contains(m), "{text}: {e}");
            }
            Q::WeAccept(w, why) => {
                assert!(gas_words.is_none(), "{text}: gas accepts it");
                assert_eq!(ours, Ok(vec![*w]), "{text}: {why}");
            }
        }
    }
}

#[test]
fn rejects_tsv() {
    let text = fixture("c4x-rejects.tsv");
    let mut n = 0;
    for l in text.lines().skip(1) {
        let stmt = l.split('\t').next().unwrap();
        let e = words(stmt).expect_err(stmt);
        // One clear message at the operand (or mnemonic) with what was expected.
        assert_eq!(e.matches("error:").count(), 1, "{stmt}: {e}");
        assert!(e.contains("short float") || e.contains("CALLU"), "{stmt}: {e}");
        assert!(e.starts_with("row.asm:2:"), "{e}");
        n += 1;
    }
    assert_eq!(n, 13);
}
