//! Read failures: the strict policy and the as-printed one.

use super::*;

#[test]
fn read_failures_strict_and_as_printed() {
    // The DSP halts after two of the six arrays.
    let stream = || {
        let a = words(7);
        ScriptTarget::new(H1)
            .send_msg(1, &a)
            .send_msg(1, &a)
            .send(1, &[3000])
            .send(1, &a[..100])
            .end(ScriptEnd::Halt("unexpected interrupt vector".into()))
    };
    let (_dir_tmp, dir) = tmpdir("strict");
    let (r, _, _) = run(Program::Pcsdof, stream(), &dir, ReadPolicy::Strict);
    let e = r.unwrap_err();
    assert_eq!(e.rc(), Some(Rc::DspError));
    match &e {
        HostError::Read {
            function,
            array,
            dsp,
            error,
        } => {
            assert_eq!(
                (*function, *array, *dsp),
                ("Read_LIA_Floats_32", "a", "TempM")
            );
            assert_eq!(error.transferred, 100);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("RC_DSP_ERROR"), "{e}");
    assert!(
        !dir.exists() || std::fs::read_dir(&dir).unwrap().next().is_none(),
        "no file written"
    );

    let (_dir_tmp, dir) = tmpdir("asprinted");
    let (r, api, _) = run(Program::Pcsdof, stream(), &dir, ReadPolicy::AsPrinted);
    let r = r.unwrap();
    let a = words(7);
    // a: 100 words then calloc's zeros; W1..W3 all zeros (0x80000000 is C4x 0.0).
    let mut third = a[..100].to_vec();
    third.resize(N, 0x8000_0000);
    let zeros = vec![0x8000_0000u32; N];
    assert_eq!(
        std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap(),
        expected_dat(&[&a, &a, &third])
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("SDWeight.dat")).unwrap(),
        expected_dat(&[&zeros, &zeros, &zeros])
    );
    assert_eq!(r.counts, [3000, 3000, 3000, 0, 0, 0]);
    let failed: Vec<(usize, &str, Rc)> = r
        .read_failures
        .iter()
        .map(|f| (f.array, f.function, f.error.rc))
        .collect();
    assert_eq!(failed[0], (2, "Read_LIA_Floats_32", Rc::DspError));
    assert_eq!(failed.len(), 7);
    assert!(api
        .calls()
        .iter()
        .any(|c| c.function == "Clear_All_Lib_Memory"));
    let s = host::summary(
        &r,
        &TimeAxis::for_program(Program::Pcsdof),
        &RunFacts::default(),
        None,
    );
    assert_eq!(s.read_failures.len(), 7);
    assert_eq!(s.read_failures[0].code, 0x17);
    assert_eq!(s.read_failures[0].words_received, 100);
    assert!(s.read_failures[0]
        .dsp
        .as_deref()
        .unwrap()
        .contains("halted"));

    // checkReturnCode stops the program: a file that is not COFF.
    let mut api = NetApi::with_seed_config(ScriptTarget::new(H1));
    let (_bad_tmp, bad) = tmpdir("bad");
    let opts = HostOptions {
        out_dir: Some(bad),
        read_policy: ReadPolicy::Strict,
        buf_size: None,
    };
    let e = host::run_program(
        &mut api,
        Program::Pcddof,
        Executable::Bytes {
            name: "C40DDOF.OUT",
            bytes: b"garbage",
        },
        &opts,
        &mut std::io::sink(),
    )
    .unwrap_err();
    assert_eq!(e.rc(), Some(Rc::InvalidFormat));
    assert!(
        e.to_string()
            .starts_with("Load_And_Run_File_LIA: NetAPI error 0x05 RC_INVALID_FORMAT"),
        "{e}"
    );
    let e = host::run_program(
        &mut api,
        Program::Pcddof,
        Executable::File(Path::new("/nonexistent/C40DDOF.OUT")),
        &opts,
        &mut std::io::sink(),
    )
    .unwrap_err();
    assert_eq!(e.rc(), Some(Rc::CannotOpenFile));
}
