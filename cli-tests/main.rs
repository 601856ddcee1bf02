//! The `c40emu` command line end to end, as one test binary (`cargo test --release --test cli`):
//! one module per subcommand or job, each a file of this folder that used to be a test binary
//! of its own (binary `cli_NAME` became module `NAME`; its tests keep their names under it).
//! One binary links the dependency graph once instead of eleven times. The tests run the built
//! program (`env!("CARGO_BIN_EXE_c40emu")`) in per-test temporary directories; no module sets
//! process-wide state (the robustness suite's memory cap is set in its child processes).
//!
//! Every module is declared with `#[path]` so that its own `mod x;` lines (run.rs' `lab_sweep`
//! and `reproduce`) still resolve beside it, as they did when the file was a crate root: rustc
//! treats a `#[path]` file like a `mod.rs` file.

/// `c40emu ar` (object and macro libraries).
#[path = "ar.rs"]
mod ar;
/// `c40emu asm`; its module `robust` is the toolchain readers' robustness suite (issue #20).
#[path = "asm.rs"]
mod asm;
/// `run --bench-config/--bench-set/--decimate` and the bench facts of the summary.
#[path = "run_bench_opts.rs"]
mod bench_opts;
/// `c40emu cc` / `c40emu build` end to end.
#[path = "cc.rs"]
mod cc;
/// `c40emu dis`.
#[path = "dis.rs"]
mod dis;
/// `c40emu exec` (asm + link fixtures, then run on the chip); module `ti_corpus` (issue #17).
#[path = "exec.rs"]
mod exec;
/// `c40emu float`.
#[path = "float.rs"]
mod float;
/// `c40emu identify --online` (the kernels' identification off the board, against the run).
#[path = "identify_online.rs"]
mod identify_online;
/// `c40emu lib`.
#[path = "lib.rs"]
mod lib;
/// `c40emu link`.
#[path = "link.rs"]
mod link;
/// `c40emu objdump` (runs the built binary).
#[path = "objdump.rs"]
mod objdump;
/// Every command line of README.md's code blocks, run as printed.
#[path = "readme.rs"]
mod readme;
/// `c40emu run`, the whole chain on the emulated lab; modules `lab_sweep`, `reproduce`.
#[path = "run.rs"]
mod run;
/// `run --trace/--budget-report` and objdump of the seed kernels (insta snapshots); module
/// `debug` (issue #15).
#[path = "trace.rs"]
mod trace;

/// A test's own temporary directory under the system temp dir, removed when the test ends,
/// pass or fail (the guard drops while a failed assertion unwinds). `prefix` (`c40-cli-run-err`)
/// names it so a directory kept by a killed run is still recognisable; the random suffix keeps
/// tests that run in parallel apart. It derefs to its path, so tests use it as a `Path`.
pub struct TestDir {
    tmp: tempfile::TempDir,
    path: std::path::PathBuf,
}

pub fn test_dir(prefix: &str) -> TestDir {
    let tmp = tempfile::Builder::new().prefix(&format!("{prefix}-")).tempdir().unwrap();
    TestDir { path: tmp.path().to_path_buf(), tmp }
}

impl TestDir {
    /// The path `sub` inside, the whole directory still removed when it drops: what a helper
    /// that makes a run's output directory in a fresh one returns (a bare `PathBuf` into the
    /// directory would outlive it).
    pub fn into_sub(self, sub: &str) -> TestDir {
        TestDir { path: self.path.join(sub), tmp: self.tmp }
    }
}

impl std::ops::Deref for TestDir {
    type Target = std::path::Path;

    fn deref(&self) -> &std::path::Path {
        &self.path
    }
}

impl AsRef<std::path::Path> for TestDir {
    fn as_ref(&self) -> &std::path::Path {
        &self.path
    }
}

impl AsRef<std::ffi::OsStr> for TestDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.path.as_os_str()
    }
}

/// A directory made once and read by several tests (a `OnceLock` of the run's outputs). A
/// static is never dropped, so these are removed at process exit by an `atexit` handler: the
/// test harness leaves through `exit` both when all tests pass and when some fail.
pub fn shared_test_dir(prefix: &str) -> std::path::PathBuf {
    static SHARED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());
    static HANDLER: std::sync::Once = std::sync::Once::new();
    extern "C" fn remove_shared() {
        let dirs = std::mem::take(&mut *SHARED.lock().unwrap_or_else(|e| e.into_inner()));
        for d in dirs {
            let _ = std::fs::remove_dir_all(d);
        }
    }
    HANDLER.call_once(|| {
        // SAFETY: `remove_shared` is a plain `extern "C" fn()` that takes no arguments.
        assert_eq!(unsafe { libc::atexit(remove_shared) }, 0, "atexit");
    });
    let d = test_dir(prefix).tmp.keep();
    SHARED.lock().unwrap_or_else(|e| e.into_inner()).push(d.clone());
    d
}

#[test]
fn test_dirs_are_removed_when_the_test_ends() {
    let d = test_dir("c40-cli-selfcheck");
    let kept = d.to_path_buf();
    assert!(kept.file_name().unwrap().to_str().unwrap().starts_with("c40-cli-selfcheck-"), "{kept:?}");
    std::fs::write(d.join("f.txt"), "x").unwrap();
    assert_ne!(kept, test_dir("c40-cli-selfcheck").to_path_buf(), "two calls share a directory");
    drop(d);
    assert!(!kept.exists(), "{kept:?} outlived its test");
    // A failing test: the guard drops while the panic unwinds.
    let (tx, rx) = std::sync::mpsc::channel();
    let failed = std::panic::catch_unwind(move || {
        let d = test_dir("c40-cli-selfcheck-panic");
        std::fs::write(d.join("f.txt"), "x").unwrap();
        tx.send(d.to_path_buf()).unwrap();
        panic!("a failed assertion");
    });
    assert!(failed.is_err());
    let kept = rx.recv().unwrap();
    assert!(!kept.exists(), "{kept:?} outlived its failed test");
}
