//! The runtime libraries as libraries: what each exports, that they survive being written
//! and read back, that a program referencing everything the seed's kernels reference links
//! into the seed's memory map, and the instruction counts of the helpers.

use crate::runtime_common;
use runtime_common::*;

use c40_isr_kernel::link::{self, Archive, Input};
use c40_isr_kernel::runtime;

fn exported(a: &Archive) -> Vec<String> {
    let mut v: Vec<String> = a.index.iter().map(|(s, _)| s.clone()).collect();
    v.sort();
    v
}

#[test]
fn exports() {
    assert_eq!(
        exported(runtime::rts40().unwrap()),
        ["DIV_F40", "DIV_I40", "DIV_U", "DIV_U40", "MOD_I40", "MOD_U40", "__stack", "_c_int00", "_exit", "_fabs", "_sqrt", "c_int00"]
    );
    assert_eq!(
        exported(runtime::prts40().unwrap()),
        [
            "__unexpected_int",
            "__vector_table",
            "_chk_dma",
            "_install_int_vector",
            "_load_iif",
            "_out_msg",
            "_reset_iie",
            "_send_msg",
            "_set_iie",
            "_set_ivtp"
        ]
    );
    let names: Vec<&str> = runtime::rts40().unwrap().members.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["boot.obj", "divf.obj", "divi.obj", "sqrt.obj", "fabs.obj"]);
}

/// Everything the three kernels need from the runtime once compiled (reference 3.7, the
/// kernels' calls): c_int00 via -e, _sqrt, DIV_F40, and the PRSL calls.
const KERNEL_LIKE: &str = "
        .global _main, _c_int04, _sqrt, DIV_F40, _set_ivtp, _install_int_vector
        .global _load_iif, _send_msg, _chk_dma
        .bss    _TempW,3000
        .text
_main:  RETS
_c_int04:
        CALL    DIV_F40
        CALL    _sqrt
        CALL    _set_ivtp
        CALL    _install_int_vector
        CALL    _load_iif
        CALL    _send_msg
        CALL    _chk_dma
        RETI
        .end
";

#[test]
fn kernel_like_program_fits_the_seed_map() {
    let out = link(&[("C40SDOF.OBJ", KERNEL_LIKE)]);
    let sec = |n: &str| out.section(n).unwrap_or_else(|| panic!("no {n}"));
    assert_eq!(sec(".text").memory.as_deref(), Some("ERAM2"));
    assert_eq!(sec(".vector").memory.as_deref(), Some("IRAM1"));
    assert_eq!(sec(".vector").run, 0x002F_FC00);
    assert_eq!(sec(".stack").memory.as_deref(), Some("IRAM0"));
    assert_eq!(sec(".stack").run, 0x002F_F800);
    assert_eq!(sec(".bss").memory.as_deref(), Some("ERAM0"));
    // Only the members used were loaded (no fabs, DIV_I40, out_msg, set_iie).
    let files = out.files.join(" ");
    for m in ["boot.obj", "divf.obj", "sqrt.obj", "vectors.obj", "setivtp.obj", "sendmsg.obj", "chkdma.obj"] {
        assert!(files.contains(m), "{m} missing: {files}");
    }
    for m in ["fabs.obj", "divi.obj", "outmsg.obj", "setiie.obj"] {
        assert!(!files.contains(m), "{m} loaded: {files}");
    }
    println!(".text of the runtime members: {:?}", sec(".text").pieces.iter().map(|p| (&p.file, p.size)).collect::<Vec<_>>());
}

#[test]
fn libraries_round_trip_through_bytes() {
    let obj = assemble(KERNEL_LIKE, "C40SDOF.OBJ");
    let cf = link::cmdfile::parse(&SEED_CMD, "TEST.CMD").unwrap();
    let opts = cf.summary().options;
    let mut a = vec![Input::object("C40SDOF.OBJ", obj.clone())];
    a.extend(runtime::link_inputs().unwrap());
    let mut b = vec![Input::object("C40SDOF.OBJ", obj)];
    for (n, lib) in runtime::libraries().unwrap() {
        b.push(Input::library(n, Archive::parse(&lib.to_bytes()).unwrap()));
    }
    let oa = link::link(&a, &opts).unwrap();
    let ob = link::link(&b, &opts).unwrap();
    assert_eq!(
        c40_loader::coff::to_bytes(&oa.coff).unwrap(),
        c40_loader::coff::to_bytes(&ob.coff).unwrap()
    );
}

#[test]
fn write_libraries_to_a_directory() {
    // `write_libraries` makes the directory itself: `d` does not exist yet.
    let tmp = tempfile::Builder::new().prefix("c40-runtime-libs-").tempdir().unwrap();
    let d = tmp.path().join("libs");
    let written = runtime::write_libraries(&d, true).unwrap();
    assert_eq!(written.len(), 6);
    assert_eq!(std::fs::read(d.join("prts40.lib")).unwrap(), runtime::prts40().unwrap().to_bytes());
    assert_eq!(std::fs::read_to_string(d.join("compt40.h")).unwrap(), runtime::header("compt40.h").unwrap());
}

/// Instructions per call (the emulator counts one cycle per instruction until the
/// pipeline timing exists): the harness loop's own instructions are measured with an
/// empty batch and subtracted.
fn per_call(routine: &str, call: Call, inputs: Vec<Vec<u32>>) -> f64 {
    let b = Batch::new(routine, call);
    let count = |inp: &[Vec<u32>]| {
        let mut m = Machine::new(&b.out);
        let mut words = vec![inp.len() as u32];
        for r in inp {
            words.extend_from_slice(r);
        }
        m.poke(IN_BASE, &words);
        m.run_to_halt(10_000_000);
        m.cpu.instructions
    };
    let n = inputs.len();
    let one = count(&inputs[..1]);
    let all = count(&inputs);
    (all - one) as f64 / (n - 1) as f64
}

#[test]
fn instruction_counts() {
    let f = |x: f64| c40_emulator::float::single_from_f64(x).unwrap();
    let fl: Vec<Vec<u32>> = (1..200).map(|i| vec![f(i as f64 * 0.37), f(1.0 + i as f64)]).collect();
    let int: Vec<Vec<u32>> = (1..200).map(|i| vec![i * 7919, 13 + i]).collect();
    let one: Vec<Vec<u32>> = (1..200).map(|i| vec![f(i as f64 * 1.7)]).collect();
    // the harness's own loop: 4 (float) / 3 (int) instructions around the CALL + SUBI + BNZ
    let divf = per_call("DIV_F40", Call::RegFloat2, fl) - 6.0;
    let sqrt = per_call("_sqrt", Call::StackFloat1, one) - 7.0;
    let divi = per_call("DIV_I40", Call::RegInt2, int.clone()) - 5.0;
    let divu = per_call("DIV_U40", Call::RegInt2, int) - 5.0;
    println!("instructions per call (incl. CALL/RETS): DIV_F40 {divf:.1}, _sqrt {sqrt:.1}, DIV_I40 {divi:.1}, DIV_U40 {divu:.1}");
    assert!(divf < 70.0 && sqrt < 70.0 && divi < 160.0 && divu < 150.0);
}
