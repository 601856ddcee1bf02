//! Running `c40emu` under the robustness suite's caps and judging what came back: the
//! memory cap (RLIMIT_AS, set in the child with setrlimit) and the time cap, a clean
//! outcome, a refusal (before the run, for `run`), a run that was still waiting as asked.

use std::io::Write;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const MEM_CAP: u64 = 1 << 30;
pub(super) const TIME_CAP: Duration = Duration::from_secs(20);

pub(super) struct Outcome {
    pub code: Option<i32>,
    pub signal: Option<i32>,
    pub stdout: String,
    pub stderr: String,
    pub elapsed: Duration,
}

/// Run `c40emu args` in `cwd` with `stdin`, under the memory and time caps.
pub(super) fn capped(cwd: &Path, args: &[&str], stdin: Option<&[u8]>) -> Outcome {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_c40emu"));
    cmd.current_dir(cwd).args(args).stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(Stdio::piped());
    // SAFETY: setrlimit is async-signal-safe; nothing else runs between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let lim = libc::rlimit { rlim_cur: MEM_CAP as libc::rlim_t, rlim_max: MEM_CAP as libc::rlim_t };
            if libc::setrlimit(libc::RLIMIT_AS, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("spawn c40emu");
    let mut pipe = child.stdin.take().unwrap();
    let input = stdin.map(<[u8]>::to_vec);
    let writer = std::thread::spawn(move || {
        if let Some(b) = input {
            let _ = pipe.write_all(&b);
        }
    });
    let pid = child.id();
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let d2 = done.clone();
    let watchdog = std::thread::spawn(move || {
        let t = Instant::now();
        while t.elapsed() < TIME_CAP {
            if d2.load(std::sync::atomic::Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        // SAFETY: kill(2) of our own child by its pid.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGKILL);
        }
    });
    let out = child.wait_with_output().expect("wait c40emu");
    done.store(true, std::sync::atomic::Ordering::Relaxed);
    let _ = watchdog.join();
    let _ = writer.join();
    Outcome {
        code: out.status.code(),
        signal: out.status.signal(),
        stdout: String::from_utf8_lossy(&out.stdout).into(),
        stderr: String::from_utf8_lossy(&out.stderr).into(),
        elapsed: t0.elapsed(),
    }
}

/// The outcome is a clean success or a clean error message.
pub(super) fn clean(o: &Outcome, what: &str) {
    assert!(o.signal.is_none() && o.elapsed < TIME_CAP, "{what}: killed or aborted (signal {:?}, {:?}): {}", o.signal, o.elapsed, o.stderr);
    // 2: clap's own refusal of a switch value (`--seed=-1`), a message of its own.
    let clap = o.code == Some(2) && o.stderr.starts_with("error:");
    assert!(matches!(o.code, Some(0) | Some(1)) || clap, "{what}: exit {:?}: {}", o.code, o.stderr);
    assert!(!o.stderr.contains("panicked"), "{what}: {}", o.stderr);
    if o.code == Some(1) {
        assert!(o.stderr.contains("c40emu:") || o.stderr.contains(": error:"), "{what}: no message: {}", o.stderr);
        assert!(!o.stderr.contains("os error"), "{what}: a raw library error: {}", o.stderr);
    }
}

pub(super) fn dir(tag: &str) -> crate::TestDir {
    crate::test_dir(&format!("c40emu-robust-{tag}"))
}

/// An error, quickly, whose message contains `msg`.
pub(super) fn rejected(o: &Outcome, msg: &str, what: &str) {
    clean(o, what);
    assert_eq!(o.code, Some(1), "{what}: accepted: {}", o.stdout);
    assert!(o.stderr.contains(msg), "{what}: {}", o.stderr);
}

/// `run ARGS… --no-plots` in `d` under the caps.
pub(super) fn run(d: &Path, args: &[&str]) -> Outcome {
    let mut a = vec!["run", "--no-plots", "--no-progress"];
    a.extend_from_slice(args);
    capped(d, &a, None)
}

/// Rejected before the run started: an error naming `msg`, quickly, and the host program
/// never began (its first console line is "Rebooting"/"Loading").
pub(super) fn rejected_up_front(o: &Outcome, msg: &str, what: &str) {
    rejected(o, msg, what);
    assert!(!o.stdout.contains("Loading program") && !o.stdout.contains("Rebooting"), "{what}: the run started: {}", o.stdout);
    assert!(!o.stderr.contains("RC_"), "{what}: a NetAPI error chain: {}", o.stderr);
    assert!(o.elapsed < Duration::from_secs(10), "{what}: {:?}", o.elapsed);
}

/// `C40_ROBUST_LOG=FILE`: each run's description and its `c40emu:`/`error:` lines appended
/// to FILE, to read the messages of a campaign (are they clear, do they name the place?).
pub(super) fn log_messages(what: &str, o: &Outcome) {
    let Ok(p) = std::env::var("C40_ROBUST_LOG") else { return };
    let msgs: String = o.stderr.lines().filter(|l| l.starts_with("c40emu:") || l.starts_with("error:")).map(|l| format!("\t{l}\n")).collect();
    let mut f = std::fs::OpenOptions::new().create(true).append(true).open(&p).unwrap_or_else(|e| panic!("C40_ROBUST_LOG={p}: {e}"));
    let _ = write!(f, "{what}: exit {:?}\n{msgs}", o.code);
}

/// A run stopped by the time cap while the host was visibly waiting out the `--seconds` it
/// was given: a kernel stalled by its `--set` values (`counter=-1e12` is stored as a float's
/// bits in the `long int`: `counter == 12` never comes) and `--seconds=1495`, which the
/// emulator runs at ≈ 14× real time, so 100 s wall and then the RC_TIMEOUT message
/// ([`robust14_a_stalled_kernel_is_waited_for_up_to_seconds_then_named`]). Not a hang: the
/// host's notices show emulated time advancing (two or more, rising) toward a limit it had
/// not reached; a run killed in silence or without progress is still a failure.
pub(super) fn waited_as_asked(o: &Outcome) -> bool {
    if o.signal != Some(libc::SIGKILL) || o.elapsed < TIME_CAP || o.stderr.contains("panicked") {
        return false;
    }
    let lines: Vec<&str> = o.stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    let notice = |l: &str| -> Option<(f64, f64)> {
        let rest = l.strip_prefix("run: still waiting for ")?;
        let so_far = rest.split(" s of emulated time so far").next()?.rsplit(": ").next()?.parse().ok()?;
        let limit = rest.split("the host gives up at ").nth(1)?.strip_suffix(" s (--seconds)")?.parse().ok()?;
        Some((so_far, limit))
    };
    // The lines before the notices are the host's console; the notices are the last ones.
    let waits: Vec<(f64, f64)> = lines.iter().rev().map_while(|l| notice(l)).collect();
    waits.len() >= 2 && waits.windows(2).all(|w| w[0].0 > w[1].0 && w[0].1 == w[1].1) && waits[0].0 < waits[0].1
}
