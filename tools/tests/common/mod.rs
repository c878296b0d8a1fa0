//! What the command-line tests share: running `lucent` with a deadline, so that a command that
//! hangs fails its test instead of stalling the suite, and a panic is never taken for an error.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// How one run of `lucent` ended.
pub struct Outcome {
    pub ok: bool,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `lucent` with `args`, killing it (and failing the test) after `deadline`; fails the test
/// if it panicked.
pub fn run_lucent(args: &[&dyn AsRef<std::ffi::OsStr>], deadline: Duration) -> Outcome {
    run_lucent_with(args, &[], deadline)
}

/// [`run_lucent`] with the environment variables `vars` set.
pub fn run_lucent_with(
    args: &[&dyn AsRef<std::ffi::OsStr>],
    vars: &[(&str, &str)],
    deadline: Duration,
) -> Outcome {
    let mut child = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(args.iter().map(|a| a.as_ref()))
        .envs(vars.iter().copied())
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > deadline {
            let _ = child.kill();
            panic!(
                "lucent {:?} still ran after {} s",
                args.iter().map(|a| a.as_ref()).collect::<Vec<_>>(),
                deadline.as_secs()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let outcome = Outcome {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(
        !outcome.stderr.contains("panicked") && out.status.code() != Some(101),
        "lucent panicked:\n{}",
        outcome.stderr
    );
    outcome
}
