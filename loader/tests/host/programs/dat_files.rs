//! The .dat files byte for byte (PCSDOF's SDModPar/SDWeight, PCDDOF's and PCDDOFF's
//! pairs), PCSDOF's NetAPI call sequence and the console text, and the printf reference.

use super::*;

#[test]
fn expected_line_agrees_with_known_printf_outputs() {
    // Values checked against glibc printf("%0.5f") by hand.
    assert_eq!(expected_line(0x0000_0000), "1.00000\n");
    assert_eq!(expected_line(0xFA00_0000), "0.01562\n"); // 0.015625, tie to even
    assert_eq!(expected_line(0xFB40_0000), "0.04688\n"); // 0.046875, tie to even
    assert_eq!(expected_line(0xFA80_0000), "-0.03125\n");
    assert_eq!(expected_line(0xF9C0_0000), "-0.01172\n"); // -(2 - 0.5)·2^-7
    assert_eq!(expected_line(0xFF80_0000), "-1.00000\n");
    assert_eq!(expected_line(0xEC00_0000), "0.00000\n"); // 2^-20
    assert_eq!(expected_line(0xEC80_0000), "-0.00000\n"); // -2^-19
    assert_eq!(expected_line(0x7F80_0000), "-inf\n");
    assert_eq!(
        expected_line(0x7E00_0000),
        "85070591730234615865843651857942052864.00000\n"
    ); // 2^126
}

#[test]
fn pcsdof_files_calls_and_console() {
    let (_dir_tmp, dir) = tmpdir("sdof");
    let Run { arrays, target } = kernel_stream(1, 9.0);
    let (r, api, console) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let r = r.unwrap();

    let modpar = std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap();
    let weight = std::fs::read_to_string(dir.join("SDWeight.dat")).unwrap();
    assert_eq!(modpar, expected_dat(&[&arrays[0], &arrays[1], &arrays[2]]));
    assert_eq!(weight, expected_dat(&[&arrays[3], &arrays[4], &arrays[5]]));
    assert_eq!(modpar.lines().count(), 8997);
    assert_eq!(weight.lines().count(), 8997);
    assert!(
        modpar.contains("\n0.01562\n")
            && modpar.contains("\n0.04688\n")
            && modpar.contains("\n-0.03125\n")
    );
    assert!(
        modpar.contains("\n-inf\n"),
        "array a (seed 12) holds the most negative value"
    );
    assert_eq!(
        r.dat_files,
        [dir.join("SDModPar.dat"), dir.join("SDWeight.dat")]
    );
    assert_eq!(r.counts, [3000; 6]);
    assert!(r.read_failures.is_empty());

    let calls: Vec<&str> = api.calls().iter().map(|c| c.function).collect();
    let mut want = vec![
        "Global_Network_Reboot",
        "Open_Processor_ID",
        "Load_And_Run_File_LIA",
    ];
    for _ in 0..6 {
        want.extend(["Read_LIA_Words_32", "Read_LIA_Floats_32"]);
    }
    want.extend(["Close_Processor_ID", "Clear_All_Lib_Memory"]);
    assert_eq!(calls, want);
    assert!(api.calls().iter().all(|c| c.rc == Rc::NoError));
    // Exactly six count words and six arrays were taken; the kernel's repeat is left.
    let mut api = api;
    assert_eq!(api.target().pending(1), 0);
    assert_eq!(
        c40_loader::netapi::Target::run_until_words(api.target_mut(), 1, 3001, u64::MAX),
        c40_loader::netapi::RunStop::Ready
    );
    assert_eq!(api.target().pending(1), 3001);
    assert_eq!(
        console,
        "\nRebooting the C40 network ....\nOpening processors ..... \n\nLoading program C40SDOF.OUT to C40 in Site A....\nTraining ..... \n Data has been successfully received.\n"
    );
}

#[test]
fn pcddof_and_pcddoff_files() {
    for (program, f1, f2, seed) in [
        (Program::Pcddof, "DDMP1.dat", "DDMP2.dat", 2),
        (Program::Pcddoff, "ModPar1.dat", "ModPar2.dat", 3),
    ] {
        let (_dir_tmp, dir) = tmpdir(program.spec().name);
        let Run { arrays, target } = kernel_stream(seed, 15.0);
        let (r, _api, console) = run(program, target, &dir, ReadPolicy::Strict);
        r.unwrap();
        assert_eq!(
            std::fs::read_to_string(dir.join(f1)).unwrap(),
            expected_dat(&[&arrays[0], &arrays[1], &arrays[2]])
        );
        assert_eq!(
            std::fs::read_to_string(dir.join(f2)).unwrap(),
            expected_dat(&[&arrays[3], &arrays[4], &arrays[5]])
        );
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, [f1, f2]);
        let c40 = program.spec().c40_file;
        assert_eq!(
            console,
            format!("\nRebooting the C40 system ....\nOpening processors ..... \n\nLoading program {c40} to C40 in Site A.....\nTraining . . . . . \nData has been successfully received.\n")
        );
    }
}
