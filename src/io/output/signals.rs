//! What lieplan does on SIGHUP, SIGINT and SIGTERM: one handler for the crate, and a registry of the
//! files live at that moment, each with its rule.
//!
//! Every temporary file an [`super::OutputDir`] creates is registered, under the registry's
//! lock, in the same step that creates it, and deregistered in the same step that renames it
//! into place or removes it; a folder with a changed manifest registers how to put the earlier
//! manifest back. [`clean_up_on_signals`] starts a thread that waits for SIGHUP, SIGINT or
//! SIGTERM (a closed terminal, Ctrl-C, a kill);
//! on the first it takes the lock (so no file is created or renamed while it works), applies
//! the rules, and exits with 128 + the signal (129, 130, 143) while still holding the lock.
//!
//! The rules, per registered file:
//!
//! - a temporary file is removed (lieplan's own, and incomplete);
//! - a file registered with [`keep_on_signal`] is flushed by the closure its writer gave and
//!   kept (a record that is useful however far it got, such as a streamer's);
//! - then each folder's manifest is put back as it was before the run;
//! - last, each folder this process made for its output (the output folder and the folders
//!   above it that were missing, a `figures/` made inside) is removed if it is now empty and
//!   still the folder made (device and inode): deepest first, never one that existed before.
//!
//! Without the handler (a library user who did not call [`clean_up_on_signals`]) the registry
//! is kept all the same, and nothing reads it.

use std::collections::BTreeMap;
use std::io;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use rustix::fs::{FileType, Stat};

use super::dir::Dir;
use super::manifest::FileId;

/// Where a folder made for the output is.
#[derive(Debug, Clone)]
pub(super) enum Place {
    /// By path: the output folder, or a folder above it (made by `create_dir_all`).
    Path(PathBuf),
    /// By name inside an open folder (a sub-folder of the output folder).
    In(Arc<Dir>, String),
}

/// A folder this process made for its output: removed again (by a failed run, or on a
/// signal) only if it is empty and still the folder made.
#[derive(Debug, Clone)]
pub(super) struct MadeFolder {
    pub(super) place: Place,
    pub(super) id: FileId,
}

impl MadeFolder {
    /// The folder `st` describes, at `place`.
    pub(super) fn new(place: Place, st: &Stat) -> MadeFolder {
        MadeFolder {
            place,
            id: FileId::of(st),
        }
    }

    /// Removes the folder if it is still the one made and empty (`rmdir` refuses a folder
    /// that is not); whether it is gone.
    fn remove_if_empty(&self) -> bool {
        let is_it = |st: &Stat| {
            FileType::from_raw_mode(st.st_mode) == FileType::Directory && FileId::of(st) == self.id
        };
        match &self.place {
            Place::Path(path) => {
                let st = rustix::fs::lstat(path);
                st.is_ok_and(|st| is_it(&st)) && std::fs::remove_dir(path).is_ok()
            }
            Place::In(dir, name) => {
                dir.stat(name).is_ok_and(|st| is_it(&st)) && dir.remove_dir(name).is_ok()
            }
        }
    }
}

/// Removes the folders of `made` (in the order they were made) that are empty, deepest
/// first: sub-folders inside an output folder (the last made first), then the folders by path,
/// the longest path first. The folders that stay (not empty, or not the folder made).
pub(super) fn remove_made(made: Vec<MadeFolder>) -> Vec<MadeFolder> {
    let (mut inside, mut paths): (Vec<_>, Vec<_>) = made
        .into_iter()
        .partition(|m| matches!(m.place, Place::In(..)));
    inside.reverse();
    paths.reverse();
    paths.sort_by_key(|m| match &m.place {
        Place::Path(p) => std::cmp::Reverse(p.components().count()),
        Place::In(..) => std::cmp::Reverse(0),
    });
    inside
        .into_iter()
        .chain(paths)
        .filter(|m| !m.remove_if_empty())
        .collect()
}

/// What the handler does with one registered entry.
enum Rule {
    /// A temporary file: removed.
    Remove { dir: Arc<Dir>, name: String },
    /// A file kept: its writer's flush is called.
    Keep(Box<dyn Fn() + Send + Sync>),
    /// Put a folder back (after every file rule): its earlier manifest.
    Undo(Box<dyn FnOnce(&mut Registry) + Send>),
    /// A folder made for the output (after the undos): removed if empty.
    Folder(MadeFolder),
}

/// The live entries.
#[derive(Default)]
pub(super) struct Registry {
    next: u64,
    entries: BTreeMap<u64, Rule>,
}

/// A registered entry, by number.
#[derive(Debug, PartialEq, Eq)]
pub(super) struct Ticket(u64);

impl Registry {
    fn add(&mut self, rule: Rule) -> Ticket {
        self.next += 1;
        self.entries.insert(self.next, rule);
        Ticket(self.next)
    }

    /// Registers a temporary file, removed on a signal.
    pub(super) fn temp(&mut self, dir: &Arc<Dir>, name: &str) -> Ticket {
        self.add(Rule::Remove {
            dir: Arc::clone(dir),
            name: name.to_string(),
        })
    }

    /// Registers how to put a folder back, run after the file rules.
    pub(super) fn undo(&mut self, undo: Box<dyn FnOnce(&mut Registry) + Send>) -> Ticket {
        self.add(Rule::Undo(undo))
    }

    /// Registers a folder made for the output, removed on a signal if it is empty then.
    pub(super) fn folder(&mut self, made: MadeFolder) -> Ticket {
        self.add(Rule::Folder(made))
    }

    /// Deregisters an entry (its file was renamed into place, or removed, or the folder
    /// committed).
    pub(super) fn done(&mut self, ticket: Ticket) {
        self.entries.remove(&ticket.0);
    }

    /// Applies every rule: kept files flushed first, temporary files removed, then the
    /// folders put back, then the folders made removed if empty. Errors are ignored: the
    /// process is ending.
    fn clean_up(&mut self) {
        let entries = std::mem::take(&mut self.entries);
        let mut undos = Vec::new();
        let mut removes = Vec::new();
        let mut folders = Vec::new();
        for rule in entries.into_values() {
            match rule {
                Rule::Keep(flush) => flush(),
                Rule::Remove { dir, name } => removes.push((dir, name)),
                Rule::Undo(undo) => undos.push(undo),
                Rule::Folder(made) => folders.push(made),
            }
        }
        for (dir, name) in removes {
            let _ = dir.remove_file(&name);
        }
        for undo in undos {
            undo(self);
        }
        remove_made(folders);
    }
}

static REGISTRY: Mutex<Registry> = Mutex::new(Registry {
    next: 0,
    entries: BTreeMap::new(),
});

/// The registry, locked.
pub(super) type Locked = MutexGuard<'static, Registry>;

/// Locks the registry (a panic elsewhere while it was held does not make it unusable). While
/// the signal handler works it holds the lock until the process exits, so whoever calls this
/// then waits for the end.
pub(super) fn lock() -> Locked {
    REGISTRY.lock().unwrap_or_else(|p| p.into_inner())
}

/// A file kept on SIGINT and SIGTERM, flushed first ([`keep_on_signal`]); dropping it
/// deregisters the file.
#[derive(Debug)]
pub struct KeptFile(Option<Ticket>);

impl Drop for KeptFile {
    fn drop(&mut self) {
        if let Some(t) = self.0.take() {
            lock().done(t);
        }
    }
}

/// Registers a file that [`clean_up_on_signals`]'s handler keeps: on SIGINT or SIGTERM it
/// calls `flush` (which writes out what the file's writer holds, for a writer shared behind
/// a lock, say) before any temporary file is removed, and leaves the file in place. For a
/// command whose output is worth keeping however far it got (a streamed record); the files
/// of an [`super::OutputDir`] are temporary until committed and are removed instead.
pub fn keep_on_signal(flush: impl Fn() + Send + Sync + 'static) -> KeptFile {
    KeptFile(Some(lock().add(Rule::Keep(Box::new(flush)))))
}

/// Installs the crate's handler of SIGHUP, SIGINT and SIGTERM (once; later calls do nothing): a
/// thread that waits for either, then removes every temporary file lieplan has open, flushes
/// and keeps the files registered with [`keep_on_signal`], puts each output folder's manifest
/// back as it was, and exits with status 129 (SIGHUP), 130 (SIGINT) or 143 (SIGTERM). The `lieplan` command
/// calls it first thing; a library user opts in by calling it (and should not if the program
/// handles these signals itself).
///
/// # Errors
/// The handler cannot be registered or its thread cannot start.
pub fn clean_up_on_signals() -> io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    static INSTALLED: AtomicBool = AtomicBool::new(false);
    if INSTALLED.swap(true, Ordering::SeqCst) {
        return Ok(());
    }
    let installed =
        signal_hook::iterator::Signals::new([SIGHUP, SIGINT, SIGTERM]).and_then(|mut s| {
            std::thread::Builder::new()
                .name("lieplan-signals".into())
                .spawn(move || {
                    if let Some(signal) = s.forever().next() {
                        let mut registry = lock();
                        registry.clean_up();
                        // the lock stays held: nothing is created or renamed after the clean-up
                        std::process::exit(128 + signal);
                    }
                })
                .map(drop)
        });
    if installed.is_err() {
        INSTALLED.store(false, Ordering::SeqCst);
    }
    installed
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;

    /// The rules on a registry of its own (the process-wide one serves the real handler,
    /// tested through the binary by `tests/output_confinement.rs`).
    #[test]
    fn a_clean_up_flushes_kept_files_removes_temporaries_then_undoes() {
        let base = std::env::temp_dir().join(format!("lieplan-signals-{}", std::process::id()));
        std::fs::create_dir_all(&base).unwrap();
        let dir = Arc::new(Dir::open_path(&base).unwrap());
        std::fs::write(base.join("temp"), "partial").unwrap();
        std::fs::write(base.join("record"), "kept").unwrap();
        std::fs::write(base.join("settled"), "renamed already").unwrap();
        let mut r = Registry::default();
        let flushed = Arc::new(AtomicUsize::new(0));
        let undone = Arc::new(AtomicUsize::new(0));
        let f = Arc::clone(&flushed);
        r.add(Rule::Keep(Box::new(move || {
            f.fetch_add(1, Ordering::SeqCst);
        })));
        r.temp(&dir, "temp");
        let settled = r.temp(&dir, "settled");
        r.done(settled);
        let (u, fl) = (Arc::clone(&undone), Arc::clone(&flushed));
        r.undo(Box::new(move |_| {
            // after the flush, and after the temporary file is gone
            assert_eq!(fl.load(Ordering::SeqCst), 1);
            u.fetch_add(1, Ordering::SeqCst);
        }));
        r.clean_up();
        assert_eq!(flushed.load(Ordering::SeqCst), 1);
        assert_eq!(undone.load(Ordering::SeqCst), 1);
        assert!(!base.join("temp").exists());
        assert!(base.join("record").exists(), "a kept file stays");
        assert!(
            base.join("settled").exists(),
            "a deregistered file is not touched"
        );
        assert!(r.entries.is_empty());
        std::fs::remove_dir_all(&base).unwrap();
    }

    /// The folder rules: a folder made goes if it is empty, deepest first (a sub-folder by its
    /// handle, then the paths, the longest first, whatever the order they were registered in);
    /// one that is not empty stays, and so does a folder at a made path that is not the folder
    /// made (renamed away and another made there).
    #[test]
    fn made_folders_go_only_if_empty_and_still_the_ones_made() {
        use std::fs;
        let base = std::env::temp_dir().join(format!("lieplan-made-{}", std::process::id()));
        let _ = fs::remove_dir_all(&base);
        let (a, b, c, d) = (
            base.join("a"),
            base.join("a/b"),
            base.join("c"),
            base.join("d"),
        );
        fs::create_dir_all(b.join("figures")).unwrap();
        fs::create_dir_all(&c).unwrap();
        fs::create_dir_all(&d).unwrap();
        let made = |place: Place, path: &std::path::Path| {
            MadeFolder::new(place, &rustix::fs::lstat(path).unwrap())
        };
        let b_dir = Arc::new(Dir::open_path(&b).unwrap());
        let mut r = Registry::default();
        r.folder(made(Place::Path(a.clone()), &a));
        r.folder(made(Place::In(b_dir, "figures".into()), &b.join("figures")));
        r.folder(made(Place::Path(b.clone()), &b));
        r.folder(made(Place::Path(c.clone()), &c));
        r.folder(made(Place::Path(d.clone()), &d));
        fs::rename(&c, base.join("c-made")).unwrap();
        fs::create_dir(&c).unwrap(); // another folder (the one made still exists: another inode)
        fs::write(d.join("notes.txt"), "the user's").unwrap();
        r.clean_up();
        assert!(!a.exists(), "a, a/b and a/b/figures went, deepest first");
        assert!(c.is_dir(), "not the folder made");
        assert!(d.join("notes.txt").is_file(), "not empty");
        assert!(r.entries.is_empty());
        fs::remove_dir_all(&base).unwrap();
    }
}
