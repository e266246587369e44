//! Places a test writes to: scratch folders under the temporary folder, and a small tmpfs
//! for the full-disk tests.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// What a scratch folder is when the test gets it: whatever an earlier run left is removed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scratch {
    /// Not there: the test (or lieplan, as an output folder) makes it.
    Absent,
    /// Made, and empty.
    Empty,
}

/// The scratch folder `name` of this test file and process:
/// `$TMPDIR/lieplan-<test file>-<pid>-<name>`, so test files and concurrent runs never share
/// one.
pub fn scratch(name: &str, start: Scratch) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "lieplan-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    fresh(dir, start)
}

/// `dir` with whatever was in it removed, made again if `start` is `Scratch::Empty`.
pub fn fresh(dir: PathBuf, start: Scratch) -> PathBuf {
    let _ = fs::remove_dir_all(&dir);
    if start == Scratch::Empty {
        fs::create_dir_all(&dir).expect("a scratch folder");
    }
    dir
}

/// A tmpfs mounted on a folder, unmounted (and its mount point removed) on drop.
pub struct Tmpfs(PathBuf);

impl Tmpfs {
    /// A tmpfs of `mib` MiB on `dir` (made if missing), or `None` when it cannot be mounted
    /// (`mount -t tmpfs` needs root).
    pub fn mount(dir: &Path, mib: u32) -> Option<Tmpfs> {
        fs::create_dir_all(dir).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={mib}m"), "tmpfs"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tmpfs(dir.to_path_buf()))
    }

    /// The mount point.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = fs::remove_dir(&self.0);
    }
}

/// `Tmpfs::mount`, or `None` when the test `test` is skipped visibly (`LIEPLAN_SKIP_TMPFS=1`,
/// see `skip`); without it and without a tmpfs the test fails with the fix.
pub fn tmpfs_or_skip(test: &str, dir: &Path, mib: u32) -> Option<Tmpfs> {
    let mounted = Tmpfs::mount(dir, mib);
    if mounted.is_none() {
        super::skip(
            test,
            "LIEPLAN_SKIP_TMPFS",
            "cannot mount a tmpfs here (not root?)",
        );
    }
    mounted
}
