//! Checks made before a run starts (issue #20): number options in their ranges, output
//! paths that can be written, and the staged output directory that makes a failed run
//! leave nothing behind.
//!
//! Output paths are probed by creating (and removing) a file where the output will go:
//! that is the one test that answers for permissions, read-only mounts, `/proc` and a
//! path through a file alike. A run's files are then written into a temporary directory
//! beside `--out` and renamed into place at the end ([`write_staged`]).

use std::path::{Path, PathBuf};

use c40_loader::input::io_message;

/// `Some(v)` must be finite and in `lo < v ≤ hi` (`open_lo`) or `lo ≤ v ≤ hi`; the message
/// names the option and the range.
pub fn float_in(option: &str, v: Option<f64>, lo: f64, hi: f64, open_lo: bool, unit: &str) -> Result<(), String> {
    let Some(v) = v else { return Ok(()) };
    let ok = v.is_finite() && v <= hi && if open_lo { v > lo } else { v >= lo };
    if ok {
        return Ok(());
    }
    let l = if open_lo { "(" } else { "[" };
    Err(format!("{option} {}: must be a number in {l}{lo}, {hi}]{unit}", crate::lab::num(v)))
}

/// The nearest ancestor of `p` that exists (`.` for a relative path with none).
fn existing_ancestor(p: &Path) -> PathBuf {
    let mut a = p.parent();
    while let Some(d) = a {
        let d = if d.as_os_str().is_empty() { Path::new(".") } else { d };
        if d.exists() {
            return d.to_path_buf();
        }
        a = d.parent();
    }
    PathBuf::from(".")
}

/// Can a file be created in the existing directory `dir`? (Created and removed.)
fn probe_in(dir: &Path) -> Result<(), String> {
    if !dir.is_dir() {
        return Err(format!("{} is not a directory", dir.display()));
    }
    tempfile::Builder::new()
        .prefix(".c40emu-probe")
        .tempfile_in(dir)
        .map(drop)
        .map_err(|e| format!("cannot create files in {}: {}", dir.display(), io_message(&e)))
}

/// An output file `p` (`what`: the option) can be written: not a directory, and its
/// directory (or the nearest existing ancestor, which the write will create it under) takes
/// new files.
pub fn probe_file(what: &str, p: &Path) -> Result<(), String> {
    let fail = |m: String| format!("{what} {}: {m}", p.display());
    if p.is_dir() {
        return Err(fail("is a directory, not a file".into()));
    }
    if p.file_name().is_none() {
        return Err(fail("names no file".into()));
    }
    probe_in(&existing_ancestor(p)).map_err(fail)
}

/// An output directory `p` can be made or written: an existing directory that takes new
/// files, or a path whose nearest existing ancestor does (a file in the way is an error).
pub fn probe_dir(what: &str, p: &Path) -> Result<(), String> {
    let fail = |m: String| format!("{what} {}: {m}", p.display());
    if p.exists() {
        if !p.is_dir() {
            return Err(fail("exists and is not a directory".into()));
        }
        return probe_in(p).map_err(fail);
    }
    if p.file_name().is_none() {
        return Err(fail("names no directory".into()));
    }
    probe_in(&existing_ancestor(p)).map_err(fail)
}

/// Writes a run's files into `target` all or nothing: `write` fills a temporary directory
/// beside `target` (returning the paths it wrote there); then a new `target` is that
/// directory renamed, an existing one gets each file renamed into it. On an error the
/// temporary directory is removed and `target` is as it was. Returns the files' paths
/// under `target`, in `write`'s order.
pub fn write_staged(target: &Path, write: impl FnOnce(&Path) -> Result<Vec<PathBuf>, String>) -> Result<Vec<PathBuf>, String> {
    let fail = |m: String| format!("--out {}: {m}", target.display());
    let parent = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| fail(format!("cannot create {}: {}", parent.display(), io_message(&e))))?;
    let stage = tempfile::Builder::new()
        .prefix(".c40emu-out.tmp")
        .tempdir_in(&parent)
        .map_err(|e| fail(format!("cannot create a directory in {}: {}", parent.display(), io_message(&e))))?;
    let written = write(stage.path())?;
    let names: Vec<std::ffi::OsString> = written
        .iter()
        .map(|p| p.file_name().map(|n| n.to_os_string()).ok_or_else(|| fail(format!("{} has no file name", p.display()))))
        .collect::<Result<_, _>>()?;
    if !target.exists() {
        let tmp = stage.keep();
        if let Err(e) = std::fs::rename(&tmp, target) {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(fail(io_message(&e)));
        }
    } else {
        if !target.is_dir() {
            return Err(fail("exists and is not a directory".into()));
        }
        for n in &names {
            std::fs::rename(stage.path().join(n), target.join(n)).map_err(|e| fail(format!("{}: {}", n.to_string_lossy(), io_message(&e))))?;
        }
    }
    Ok(names.iter().map(|n| target.join(n)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_ranges_name_the_option() {
        assert!(float_in("--seconds", Some(1.0), 0.0, 1e6, true, " s").is_ok());
        assert!(float_in("--seconds", None, 0.0, 1e6, true, " s").is_ok());
        for v in [f64::NAN, f64::INFINITY, -1.0, 0.0, 2e6] {
            let e = float_in("--seconds", Some(v), 0.0, 1e6, true, " s").unwrap_err();
            assert!(e.starts_with(&format!("--seconds {v}: must be a number in (0, 1000000] s")), "{e}");
        }
        assert!(float_in("--adc-lag", Some(0.0), 0.0, 10.0, false, " s").is_ok());
    }

    #[test]
    fn probes_and_staged_writes() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("file");
        std::fs::write(&f, "x").unwrap();
        assert!(probe_dir("--out", &f).unwrap_err().contains("is not a directory"));
        assert!(probe_dir("--out", &f.join("sub")).unwrap_err().contains("not a directory"));
        assert!(probe_file("--budget-report", d.path()).unwrap_err().contains("is a directory"));
        probe_dir("--out", &d.path().join("a/b/c")).unwrap();
        probe_file("--record-adc", &d.path().join("new.csv")).unwrap();
        assert!(probe_dir("--out", Path::new("/proc/x")).is_err());
        assert!(!d.path().join("a").exists(), "a probe creates nothing");

        // A failing writer leaves nothing; a good one renames into place (new, then existing).
        let out = d.path().join("out");
        let e = write_staged(&out, |s| {
            std::fs::write(s.join("half.dat"), "1").unwrap();
            Err("the plot failed".into())
        });
        assert_eq!(e.unwrap_err(), "the plot failed");
        assert!(!out.exists());
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1, "no staging directory left");
        let w = |s: &Path| {
            std::fs::write(s.join("a.dat"), "2").unwrap();
            Ok(vec![s.join("a.dat")])
        };
        assert_eq!(write_staged(&out, w).unwrap(), vec![out.join("a.dat")]);
        std::fs::write(out.join("keep.txt"), "k").unwrap();
        assert_eq!(write_staged(&out, w).unwrap(), vec![out.join("a.dat")]);
        assert!(out.join("keep.txt").exists());
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 2);
    }
}
