//! Output files that appear whole or not at all.
//!
//! Every file of a run is written under a hidden temporary name in the output folder and
//! renamed to its final name only when the whole run has succeeded ([`OutputDir::commit`]). A
//! run that fails — bad input, an unreachable pose, a full disk — drops the [`OutputDir`]
//! uncommitted, which removes its temporary files: the folder is left as it was, and the
//! results of an earlier run in it stay whole. A killed process leaves at most hidden
//! `.lieplan-*.tmp` files, never a truncated result.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An I/O failure, with the path at fault.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output path exists and is not a folder.
    #[error("output path {0} exists and is not a folder: refusing to touch it")]
    NotADirectory(PathBuf),
    /// A file system operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A folder stands where an output file is to go.
    #[error("output file {0} exists as a folder: refusing to replace it")]
    IsADirectory(PathBuf),
    /// An existing file of that name was not written by lieplan.
    #[error("{0} exists and was not written by lieplan: refusing to replace it")]
    NotOurs(PathBuf),
    /// A file name outside the output folder, or one given twice.
    #[error("invalid output file name {0:?}")]
    BadName(String),
    /// The Parquet writer failed (an I/O error underneath, or a table it refused).
    #[error("{path}: writing Parquet: {source}")]
    Parquet {
        /// The Parquet file.
        path: PathBuf,
        /// The Parquet writer's error.
        #[source]
        source: parquet::errors::ParquetError,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A file being written under its temporary name.
pub struct PendingFile {
    writer: BufWriter<File>,
    temp: PathBuf,
}

impl PendingFile {
    /// The writer.
    pub fn writer(&mut self) -> &mut BufWriter<File> {
        &mut self.writer
    }

    /// Writes bytes, naming the file on failure.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), OutputError> {
        let temp = &self.temp;
        self.writer.write_all(bytes).map_err(io_err(temp))
    }

    /// The temporary path (for error messages).
    pub fn temp_path(&self) -> &Path {
        &self.temp
    }
}

/// The Parquet writer writes through the file's buffer; errors are plain `io::Error`s (the
/// writer names the file in [`OutputError::Parquet`]).
impl Write for PendingFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.writer.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.flush()
    }
}

/// A set of output files committed together.
pub struct OutputDir {
    dir: PathBuf,
    created: Vec<PathBuf>,
    pending: Vec<(PathBuf, PathBuf)>,
    committed: bool,
}

impl OutputDir {
    /// Opens (or will create) `dir`. Refuses a path that exists and is not a folder. Folders
    /// are created only on [`OutputDir::commit`], so a failed run leaves no empty folder either.
    pub fn new(dir: &Path) -> Result<OutputDir, OutputError> {
        if dir.exists() && !dir.is_dir() {
            return Err(OutputError::NotADirectory(dir.to_path_buf()));
        }
        remove_stale_temporaries(dir);
        remove_stale_temporaries(&dir.join("figures"));
        Ok(OutputDir {
            dir: dir.to_path_buf(),
            created: Vec::new(),
            pending: Vec::new(),
            committed: false,
        })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn ensure_dir(&mut self, dir: &Path) -> Result<(), OutputError> {
        if dir.is_dir() {
            return Ok(());
        }
        if dir.exists() {
            return Err(OutputError::NotADirectory(dir.to_path_buf()));
        }
        // remember which folders this run made, to remove them again on failure
        let mut missing = Vec::new();
        let mut d = dir.to_path_buf();
        while !d.as_os_str().is_empty() && !d.exists() {
            missing.push(d.clone());
            if !d.pop() {
                break;
            }
        }
        fs::create_dir_all(dir).map_err(io_err(dir))?;
        missing.reverse();
        self.created.extend(missing);
        Ok(())
    }

    /// Starts the file `name` (a relative path such as `figures/profile.svg`) under a temporary
    /// name beside its final place.
    pub fn create(&mut self, name: &str) -> Result<PendingFile, OutputError> {
        let rel = Path::new(name);
        if name.is_empty()
            || rel.is_absolute()
            || rel
                .components()
                .any(|c| !matches!(c, std::path::Component::Normal(_)))
            || self.pending.iter().any(|(_, f)| f == &self.dir.join(rel))
        {
            return Err(OutputError::BadName(name.to_string()));
        }
        let final_path = self.dir.join(rel);
        let parent = final_path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| self.dir.clone());
        self.ensure_dir(&parent)?;
        let file_name = final_path
            .file_name()
            .and_then(|f| f.to_str())
            .ok_or_else(|| OutputError::BadName(name.to_string()))?;
        let temp = parent.join(format!(".lieplan-{}-{file_name}.tmp", std::process::id()));
        let file = File::create(&temp).map_err(io_err(&temp))?;
        self.pending.push((temp.clone(), final_path));
        Ok(PendingFile {
            writer: BufWriter::with_capacity(1 << 16, file),
            temp,
        })
    }

    /// Flushes a file (it keeps its temporary name, and is synced to disk, at commit).
    pub fn close(&mut self, file: PendingFile) -> Result<(), OutputError> {
        let PendingFile { writer, temp } = file;
        writer.into_inner().map(drop).map_err(|e| OutputError::Io {
            path: temp,
            source: e.into_error(),
        })
    }

    /// Syncs every pending file to disk, several at once: the waits for the disk overlap
    /// instead of adding up.
    fn sync_pending(&self) -> Result<(), OutputError> {
        let temps: Vec<&PathBuf> = self.pending.iter().map(|(t, _)| t).collect();
        let chunk = temps.len().div_ceil(8).max(1);
        std::thread::scope(|scope| {
            let handles: Vec<_> = temps
                .chunks(chunk)
                .map(|group| {
                    scope.spawn(move || -> Result<(), OutputError> {
                        for temp in group {
                            File::open(temp)
                                .and_then(|f| f.sync_all())
                                .map_err(io_err(temp))?;
                        }
                        Ok(())
                    })
                })
                .collect();
            handles
                .into_iter()
                .try_for_each(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
        })
    }

    /// Writes a whole small file at once.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), OutputError> {
        let mut f = self.create(name)?;
        f.write_all(bytes)?;
        self.close(f)
    }

    /// Renames every file to its final name and returns the final paths. Each rename is
    /// atomic; a failure part-way leaves every file either old and whole or new and whole.
    ///
    /// A file lieplan did not write is never replaced: the folder's [`MANIFEST`] lists the
    /// files earlier runs wrote, and an existing file of the same name that is not in it is
    /// refused before anything is renamed.
    ///
    /// A folder describes one run: once the new files are in place, the files an earlier run
    /// wrote (by the manifest) that this run did not write are removed, and the manifest then
    /// lists exactly this run's files. The manifest is trusted no further than that: a name in
    /// it is removed only if it is a plain relative path inside the folder naming a regular
    /// file (not a link, not a folder); anything else is ignored.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        let manifest_path = self.dir.join(MANIFEST);
        let mut known = read_manifest(&manifest_path);
        for (_, final_path) in &self.pending {
            if final_path.is_dir() {
                return Err(OutputError::IsADirectory(final_path.clone()));
            }
            let rel = self.relative(final_path);
            if final_path.exists() && !known.contains(&rel) {
                return Err(OutputError::NotOurs(final_path.clone()));
            }
        }
        // every new file on disk before any is renamed into place
        self.sync_pending()?;
        // the manifest first: a crash after it only lists files that do not exist yet
        for (_, final_path) in &self.pending {
            let rel = self.relative(final_path);
            if !known.contains(&rel) {
                known.push(rel);
            }
        }
        known.sort();
        self.write_manifest(&known)?;
        let mut done = Vec::with_capacity(self.pending.len());
        for (temp, final_path) in &self.pending {
            fs::rename(temp, final_path).map_err(io_err(final_path))?;
            done.push(final_path.clone());
        }
        self.pending.clear();
        self.committed = true;
        // the earlier runs' files this run did not write, then the manifest of this run alone
        let mut written: Vec<String> = done.iter().map(|p| self.relative(p)).collect();
        written.sort();
        for stale in known.iter().filter(|k| !written.contains(k)) {
            self.remove_stale(stale)?;
        }
        self.write_manifest(&written)?;
        // and the renames themselves (the folder entries) on disk
        let mut dirs: Vec<PathBuf> = done
            .iter()
            .filter_map(|p| p.parent().map(Path::to_path_buf))
            .collect();
        dirs.sort();
        dirs.dedup();
        for d in dirs {
            File::open(&d)
                .and_then(|f| f.sync_all())
                .map_err(io_err(&d))?;
        }
        Ok(done)
    }

    /// Writes the manifest listing `files` (relative names), atomically.
    fn write_manifest(&self, files: &[String]) -> Result<(), OutputError> {
        let manifest_path = self.dir.join(MANIFEST);
        let temp = self
            .dir
            .join(format!(".lieplan-{}-{MANIFEST}.tmp", std::process::id()));
        let text: String = files.iter().map(|f| format!("{f}\n")).collect();
        fs::write(&temp, format!("{MANIFEST_HEADER}{text}")).map_err(io_err(&temp))?;
        fs::rename(&temp, &manifest_path).map_err(io_err(&manifest_path))
    }

    /// Removes an earlier run's file named `rel` by the manifest, if it is a plain relative
    /// path inside the folder to a regular file; then its folder, if that is now empty and
    /// inside the folder. Anything else the manifest says is ignored.
    fn remove_stale(&self, rel: &str) -> Result<(), OutputError> {
        let path = Path::new(rel);
        let plain = !rel.is_empty()
            && path
                .components()
                .all(|c| matches!(c, std::path::Component::Normal(_)))
            && rel != MANIFEST;
        if !plain {
            return Ok(());
        }
        let full = self.dir.join(path);
        // every folder on the way must be a real folder, not a link out of the output folder
        let mut d = self.dir.clone();
        for c in path.parent().into_iter().flat_map(Path::components) {
            d.push(c);
            match fs::symlink_metadata(&d) {
                Ok(m) if m.file_type().is_dir() => {}
                _ => return Ok(()),
            }
        }
        match fs::symlink_metadata(&full) {
            Ok(m) if m.file_type().is_file() => {
                fs::remove_file(&full).map_err(io_err(&full))?;
            }
            _ => return Ok(()),
        }
        if let Some(parent) = full.parent() {
            if parent != self.dir {
                let _ = fs::remove_dir(parent); // only when empty
            }
        }
        Ok(())
    }

    fn relative(&self, path: &Path) -> String {
        path.strip_prefix(&self.dir)
            .unwrap_or(path)
            .to_string_lossy()
            .into_owned()
    }
}

/// Removes `.lieplan-<pid>-*.tmp` files left in `dir` by a lieplan process that no longer
/// runs (one killed mid-run): they are lieplan's own, never a result, and would otherwise stay
/// for ever. Files of a live process are left alone. Best effort: errors are ignored.
fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let Some(rest) = name.strip_prefix(".lieplan-") else {
            continue;
        };
        if !name.ends_with(".tmp") {
            continue;
        }
        let Some(pid) = rest.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        let alive = pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists();
        if !alive && Path::new("/proc/self").exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// The file in an output folder that lists what lieplan wrote there, one relative path a line.
pub const MANIFEST: &str = ".lieplan-files";

const MANIFEST_HEADER: &str =
    "# files written by lieplan in this folder; lieplan replaces only these\n";

fn read_manifest(path: &Path) -> Vec<String> {
    fs::read_to_string(path)
        .map(|s| {
            s.lines()
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        for (temp, _) in &self.pending {
            let _ = fs::remove_file(temp);
        }
        // folders this run made, deepest first; remove_dir refuses a folder that is not empty
        for d in self.created.iter().rev() {
            let _ = fs::remove_dir(d);
        }
    }
}
