//! A failed write leaves no partial file.

use super::*;

#[test]
fn a_failed_write_leaves_no_partial_file() {
    let (_dir_tmp, dir) = tmpdir("atomic");
    std::fs::create_dir_all(dir.join("SDWeight.dat")).unwrap(); // a directory where the file should go
    let Run { arrays, target } = kernel_stream(8, 9.0);
    let (r, _, console) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let e = r.unwrap_err();
    assert!(
        matches!(&e, HostError::Io { path, .. } if path == &dir.join("SDWeight.dat")),
        "{e}"
    );
    assert!(console.ends_with("File could not be opened.\n"));
    // The first file is complete, the second is untouched, no temporary file is left.
    assert_eq!(
        std::fs::read_to_string(dir.join("SDModPar.dat")).unwrap(),
        expected_dat(&[&arrays[0], &arrays[1], &arrays[2]])
    );
    assert!(dir.join("SDWeight.dat").is_dir());
    assert!(std::fs::read_dir(dir.join("SDWeight.dat"))
        .unwrap()
        .next()
        .is_none());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");

    // The same for the summary: the CSV before it is whole, nothing half-written remains.
    std::fs::remove_dir_all(dir.join("SDWeight.dat")).unwrap();
    let Run { target, .. } = kernel_stream(8, 9.0);
    let (r, _, _) = run(Program::Pcsdof, target, &dir, ReadPolicy::Strict);
    let r = r.unwrap();
    std::fs::create_dir_all(dir.join("PCSDOF.json")).unwrap();
    let axis = TimeAxis::for_program(Program::Pcsdof);
    let e = host::write_outputs(
        &dir,
        &r,
        &axis,
        &RunFacts::default(),
        &OutputOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(&e, HostError::Io { path, .. } if path == &dir.join("PCSDOF.json")),
        "{e}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("PCSDOF.csv")).unwrap(),
        host::format_csv(&r, &axis)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["PCSDOF.csv", "PCSDOF.json", "SDModPar.dat", "SDWeight.dat"]
    );
    assert!(dir.join("PCSDOF.json").is_dir());
}
