//! Putting a run's files in place at commit, all or none: each file is put in place so that
//! the step can be undone (the file it replaces is kept aside, not removed), and a step that
//! fails undoes those before it, the last first. Only once every file is in place are the
//! files they replaced removed.
//!
//! A file where none stood is renamed with `RENAME_NOREPLACE` (nothing appeared there since
//! the check, or the step fails); one replacing an earlier run's file swaps with it
//! (`RENAME_EXCHANGE`): the earlier file then stands under the temporary name, recorded in the
//! manifest, and swapping again undoes the step. Where the file system cannot swap (NFS, a
//! kernel without `renameat2`) the earlier file is first renamed aside to a fresh random
//! name, then the new one into place: the name is empty for a moment, never wrong.

use std::io;

use rustix::fs::Stat;

use super::atomic::temp_name;
use super::dir::{Dir, Entry};
use super::same_file;

/// Whether this platform can swap two names in one step (a file system may still refuse:
/// [`put_in_place`] then renames aside).
pub(super) const SWAP: bool = cfg!(any(target_os = "linux", target_os = "android"));

/// How a file was put in place, so that the step can be undone.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Placed {
    /// Renamed to a name where nothing stood.
    Moved,
    /// Swapped with the earlier file at the name, which now stands at the temporary name.
    Swapped,
    /// The earlier file renamed aside to this name first, then the new one into place.
    Aside(String),
}

fn changed() -> io::Error {
    io::Error::other("the file there changed while the run committed")
}

/// Puts the temporary file `temp` of `dir` in place at `name`. `replaces`: the file the
/// commit's check found there (an earlier run's, listed), or `None` if nothing stood there.
/// Fails, having changed nothing, if the name now holds anything else; the file replaced is
/// kept aside until [`drop_replaced`]. `swap`: try `RENAME_EXCHANGE` first.
pub(super) fn put_in_place(
    dir: &Dir,
    temp: &str,
    name: &str,
    replaces: Option<&Stat>,
    swap: bool,
) -> io::Result<Placed> {
    let Some(old) = replaces else {
        dir.rename_noreplace(temp, name)?;
        return Ok(Placed::Moved);
    };
    let holds_old = |at: &str| matches!(dir.entry(at), Ok(Entry::File(st)) if same_file(&st, old));
    if swap {
        match dir.exchange(temp, name) {
            Ok(()) if holds_old(temp) => return Ok(Placed::Swapped),
            Ok(()) => {
                // another file stood there since the check: swapped back, nothing replaced
                let _ = dir.exchange(temp, name);
                return Err(changed());
            }
            Err(e) if e.kind() == io::ErrorKind::Unsupported => {}
            Err(e) => return Err(e),
        }
    }
    let aside = temp_name(name)?;
    dir.rename_noreplace(name, &aside)?;
    if !holds_old(&aside) {
        let _ = dir.rename_noreplace(&aside, name);
        return Err(changed());
    }
    if let Err(e) = dir.rename_noreplace(temp, name) {
        let _ = dir.rename_noreplace(&aside, name);
        return Err(e);
    }
    Ok(Placed::Aside(aside))
}

/// Undoes [`put_in_place`]: the new file back at `temp`, the earlier one (if any) at `name`.
pub(super) fn take_back(dir: &Dir, temp: &str, name: &str, placed: &Placed) -> io::Result<()> {
    match placed {
        Placed::Moved => dir.rename_noreplace(name, temp),
        Placed::Swapped => dir.exchange(temp, name),
        Placed::Aside(aside) => {
            dir.rename_noreplace(name, temp)?;
            dir.rename_noreplace(aside, name)
        }
    }
}

/// Once every file of the commit is in place: removes the earlier file a step kept aside, if
/// that name still holds it (best effort: what is left there stays recorded or random).
pub(super) fn drop_replaced(dir: &Dir, temp: &str, placed: &Placed, replaces: Option<&Stat>) {
    let aside = match placed {
        Placed::Moved => return,
        Placed::Swapped => temp,
        Placed::Aside(aside) => aside.as_str(),
    };
    if let Some(old) = replaces {
        if matches!(dir.entry(aside), Ok(Entry::File(st)) if same_file(&st, old)) {
            let _ = dir.remove_file(aside);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;
    use std::path::Path;

    fn stat(dir: &Dir, name: &str) -> Stat {
        match dir.entry(name).unwrap() {
            Entry::File(st) => st,
            other => panic!("{name}: {other:?}"),
        }
    }

    fn read(base: &Path, name: &str) -> String {
        fs::read_to_string(base.join(name)).unwrap()
    }

    /// Each way of putting a file in place (a new name; a swap; renamed aside, as where the
    /// file system cannot swap) is undone by `take_back` to the bytes before, and after
    /// `drop_replaced` leaves the new file alone at the name.
    #[test]
    fn every_step_undoes_and_settles() {
        let base = std::env::temp_dir().join(format!("lieplan-place-{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        fs::create_dir_all(&base).unwrap();
        let dir = Dir::open_path(&base).unwrap();
        for swap in [true, false] {
            fs::write(base.join("a.csv"), "old").unwrap();
            fs::write(base.join("t"), "new").unwrap();
            let old = stat(&dir, "a.csv");
            let placed = put_in_place(&dir, "t", "a.csv", Some(&old), swap).unwrap();
            assert_eq!(matches!(placed, Placed::Swapped), swap, "{placed:?}");
            assert_eq!(read(&base, "a.csv"), "new");
            take_back(&dir, "t", "a.csv", &placed).unwrap();
            assert_eq!(
                (read(&base, "a.csv"), read(&base, "t")),
                ("old".into(), "new".into())
            );
            let placed = put_in_place(&dir, "t", "a.csv", Some(&old), swap).unwrap();
            drop_replaced(&dir, "t", &placed, Some(&old));
            assert_eq!(read(&base, "a.csv"), "new");
            let names: Vec<_> = fs::read_dir(&base)
                .unwrap()
                .map(|e| e.unwrap().file_name())
                .collect();
            assert_eq!(names, ["a.csv"], "swap {swap}");
            fs::remove_file(base.join("a.csv")).unwrap();
        }
        // a new name: moved, and moved back
        fs::write(base.join("t"), "new").unwrap();
        let placed = put_in_place(&dir, "t", "b.csv", None, true).unwrap();
        assert_eq!(placed, Placed::Moved);
        take_back(&dir, "t", "b.csv", &placed).unwrap();
        assert!(!base.join("b.csv").exists());
        // something appeared at a name that was free, or another file at a replaced one:
        // refused, nothing changed
        fs::write(base.join("b.csv"), "the user's").unwrap();
        assert!(put_in_place(&dir, "t", "b.csv", None, true).is_err());
        let other = stat(&dir, "t");
        for swap in [true, false] {
            assert!(put_in_place(&dir, "t", "b.csv", Some(&other), swap).is_err());
            assert_eq!(
                (read(&base, "b.csv"), read(&base, "t")),
                ("the user's".into(), "new".into())
            );
        }
        assert_eq!(fs::read_dir(&base).unwrap().count(), 2);
        fs::remove_dir_all(&base).unwrap();
    }
}
