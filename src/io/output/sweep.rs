//! What a run removes besides its own temporary files: the stale files of an earlier run
//! (only while they are still the file the manifest recorded, by device and inode, with the
//! content it recorded, by size and digest) and the temporary files a killed run recorded
//! (only those, and only once their process is gone).

use std::path::Path;

use super::dir::{self, Entry};
use super::manifest::{FileId, Listed};
use super::pending::Digest;
use super::{io_err, same_file, split, OutputDir, OutputError};

/// Whether process `pid` may still be running (so its temporary files are left alone):
/// this process, one `/proc` lists, or any where there is no `/proc` to ask.
fn alive(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new(&format!("/proc/{pid}")).exists()
}

impl OutputDir {
    /// Removes an earlier run's file `rel` (plain, by the manifest) if it is still what the
    /// manifest says lieplan wrote: the same content (size and digest) in the same file
    /// (device and inode); then its folder, if now empty. Whether it stays listed: a file whose
    /// content changed does not (it is the user's now); one with the content recorded that
    /// cannot be told the file lieplan wrote (no inode recorded, by a lieplan before inodes; or
    /// another inode: a copy, a restore from a backup) does, kept; so does an older lieplan's
    /// name without a digest.
    pub(super) fn remove_stale(&mut self, rel: &str, listed: &Listed) -> Result<bool, OutputError> {
        let (dir_rel, name) = split(rel);
        let Some(dir) = self.walk(dir_rel, false)? else {
            return Ok(false);
        };
        let Ok(Entry::File(st)) = dir.entry(name) else {
            return Ok(false);
        };
        let Listed::Written(digest, at) = listed else {
            return Ok(true); // no digest to prove it lieplan's: kept, and still listed
        };
        if dir::size_of(&st) != digest.size {
            return Ok(false);
        }
        let Ok(file) = dir.open_file(name) else {
            return Ok(false);
        };
        let opened = rustix::fs::fstat(&file).ok();
        let path = self.path.join(rel);
        match Digest::of_file(file, digest.size).map_err(io_err(&path))? {
            Some(d) if d == *digest => {}
            _ => return Ok(false), // changed since: the user's now
        }
        // lieplan's content; removed only if in lieplan's file: a byte-identical copy listed
        // with the digest of lieplan's file has the digest, never the inode
        let ours = |st: &rustix::fs::Stat| at.is_some_and(|at| FileId::of(st) == at);
        if !ours(&st) || !opened.as_ref().is_some_and(ours) {
            return Ok(true);
        }
        // the file read is still the one at the name
        let still = matches!((dir.entry(name), opened), (Ok(Entry::File(now)), Some(read)) if same_file(&now, &read));
        if !still {
            return Ok(false);
        }
        dir.remove_file(name).map_err(io_err(&path))?;
        if !dir_rel.is_empty() {
            let (up, last) = split(dir_rel);
            if let Ok(Some(parent)) = self.walk(up, false) {
                if parent.remove_dir(last).is_ok() {
                    // only when empty
                    self.dirs.remove(dir_rel);
                }
            }
        }
        Ok(false)
    }

    /// Removes the temporary files the manifest records for processes that no longer run
    /// (one killed mid-run): lieplan's own, never a result. A file is removed only if the
    /// manifest names it (so a user's file named like one stays), it has the shape of
    /// lieplan's random names, and it is a regular file reached through no link. Best effort.
    pub(super) fn remove_stale_temporaries(&mut self) {
        let temps = self.manifest.temps.clone();
        let mut changed = false;
        for (rel, pid) in temps {
            if alive(pid) {
                continue;
            }
            let (dir_rel, name) = split(&rel);
            if let Ok(Some(dir)) = self.walk(dir_rel, false) {
                if matches!(dir.entry(name), Ok(Entry::File(_))) {
                    let _ = dir.remove_file(name);
                }
            }
            self.manifest.temps.retain(|(n, _)| n != &rel);
            changed = true;
        }
        if changed {
            let _ = self.write_manifest(false);
        }
    }
}
