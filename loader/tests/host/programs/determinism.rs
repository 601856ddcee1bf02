//! Same inputs give byte-identical output files.

use super::*;

fn all_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().into_string().unwrap(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn same_inputs_give_byte_identical_files() {
    let make = |tag: &str| {
        let (dir_tmp, dir) = tmpdir(tag);
        let Run { target, .. } = kernel_stream(6, 15.0);
        let (r, _, _) = run(Program::Pcddof, target, &dir, ReadPolicy::Strict);
        let r = r.unwrap();
        let facts = RunFacts {
            lost_samples: Some(3),
            ..RunFacts::default()
        };
        host::write_outputs(
            &dir,
            &r,
            &TimeAxis::for_program(Program::Pcddof),
            &facts,
            &OutputOptions {
                average_from: None,
                plots: true,
            },
        )
        .unwrap();
        (dir_tmp, dir)
    };
    let ((_a_tmp, a), (_b_tmp, b)) = (make("det-a"), make("det-b"));
    let fa = all_files(&a);
    let fb = all_files(&b);
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    if cfg!(feature = "plot") {
        assert_eq!(
            names,
            [
                "DDMP1.dat",
                "DDMP1.png",
                "DDMP1.svg",
                "DDMP2.dat",
                "DDMP2.png",
                "DDMP2.svg",
                "PCDDOF.csv",
                "PCDDOF.json"
            ]
        );
    } else {
        assert_eq!(
            names,
            ["DDMP1.dat", "DDMP2.dat", "PCDDOF.csv", "PCDDOF.json"]
        );
    }
    assert_eq!(fa, fb);
    for (n, bytes) in &fa {
        if n.ends_with(".png") {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        }
        if n.ends_with(".svg") {
            let t = std::str::from_utf8(bytes).unwrap();
            assert!(t.starts_with("<svg") && t.trim_end().ends_with("</svg>"));
            let title = if n.starts_with("DDMP1") {
                "First Mode Frequency (w1)"
            } else {
                "Second Mode Frequency (w2)"
            };
            assert!(
                t.contains(title) && t.contains("time (s)") && t.contains("Modal Constant"),
                "text is drawn"
            );
        }
    }
}
