//! The lieplan binary, run from a test.

use std::ffi::OsStr;
use std::process::{Command, Output};

/// Runs `lieplan args` (from the current folder) and returns what it did.
pub fn lieplan<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .output()
        .expect("the lieplan binary runs")
}

/// `lieplan`, and the test fails with its stderr unless it succeeded.
pub fn lieplan_ok<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let run = lieplan(args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    run
}
