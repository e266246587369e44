//! A folder written by one whole lieplan run, read back for a consumer of it (the streamer of
//! issue 28, the programs, the comparison): [`RunFolder::open`] takes the folder only if its
//! manifest ([`MANIFEST`]) lists every file with its digest and every file listed is there,
//! a regular file inside the folder, with that size and that digest. A consumer reads the
//! folder's files through [`RunFolder::read`], which checks the bytes it returns against the
//! manifest again, so that what it reads is what the run wrote (and what its report showed),
//! not what stands at the name a moment later.
//!
//! Nothing here is trusted: the manifest is parsed as the writer parses it (a name is taken
//! only if it is a plain relative path inside the folder; anything else is ignored), every file
//! is opened relative to the folder's handle with `O_NOFOLLOW` (a link is refused, never
//! followed, and so is a link where a sub-folder goes), FIFOs and devices are refused before a
//! byte is read, and no file is read past the size the manifest gives it.
//!
//! What makes a folder "one whole run": a manifest; no temporary file listed (a run is writing
//! the folder, or one was killed: its files may be half of an old run and half of a new); no
//! name listed without a digest (an older lieplan's, which cannot be checked); `summary.json`
//! and `config.toml` among the files; every file as the manifest says.

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::dir::{Dir, Entry};
use super::manifest::{self, Listed, Manifest, MANIFEST};
use super::pending::Digest;
use crate::io::verdict::Verdict;

/// Why a folder is not one whole lieplan run, or a file of it cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum RunFolderError {
    /// The folder or a file of it cannot be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The folder or the file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The folder has no manifest: lieplan did not write it (or only a lieplan older than the
    /// manifest).
    #[error("{0}: no {MANIFEST}: not a folder written by lieplan plan or lieplan scan")]
    NoManifest(PathBuf),
    /// The manifest is a link, a folder or a device.
    #[error("{0}: not a regular file: not a folder written by lieplan")]
    BadManifest(PathBuf),
    /// The manifest lists temporary files: a run is writing the folder, or one was killed in
    /// it.
    #[error(
        "{path}: the manifest lists {count} temporary file(s): a run is writing this folder \
         or was killed in it; run lieplan again into it, or use a folder of one whole run"
    )]
    InProgress {
        /// The folder.
        path: PathBuf,
        /// Temporary files listed.
        count: usize,
    },
    /// A file listed without a digest (an older lieplan's): it cannot be checked.
    #[error("{0}: listed by a lieplan too old to record its digest: cannot check it; plan again")]
    Unchecked(PathBuf),
    /// A file every run writes is not listed.
    #[error("{path}: not listed in {MANIFEST}: not one whole run of lieplan plan or scan")]
    NotListed {
        /// The file.
        path: PathBuf,
    },
    /// A file listed is not there.
    #[error("{0}: listed in {MANIFEST} but missing: the folder is not the run it was")]
    Missing(PathBuf),
    /// A link, a folder or a device stands where a listed file goes.
    #[error("{0}: not a regular file (a link, a folder or a device): lieplan follows no link")]
    NotAFile(PathBuf),
    /// A file listed is not what the run wrote.
    #[error("{path}: {why}, not what the run wrote: the folder was changed after the run")]
    Changed {
        /// The file.
        path: PathBuf,
        /// Its size, or its digest, against the manifest's.
        why: String,
    },
    /// `summary.json` does not give what a consumer needs (its layout's version, its verdict).
    #[error("{path}: {message}")]
    Summary {
        /// `summary.json`.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Which command wrote the folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// `lieplan plan` (or `Plan::write`): `trajectory.csv` (or `.parquet`), with a robot
    /// `joints.csv` (or `.parquet`).
    Plan,
    /// `lieplan scan` (or `Scan::write`): `scan.csv` (or `.parquet`) with the joints and the
    /// external axes.
    Scan,
}

/// What a consumer reads of `summary.json` before anything else.
#[derive(Debug, Clone, Deserialize)]
struct SummaryHead {
    schema_version: u32,
    verdict: Verdict,
    period_s: f64,
}

/// A folder of one whole lieplan run, every file checked against its manifest.
#[derive(Debug)]
pub struct RunFolder {
    path: PathBuf,
    root: Dir,
    manifest: Manifest,
    kind: RunKind,
    verdict: Verdict,
    period_s: f64,
}

/// The files every run writes.
const REQUIRED: [&str; 2] = ["summary.json", "config.toml"];

/// The most of `summary.json` or `config.toml` that is read through [`RunFolder::read_text`]
/// (a scan's summary takes 2.9 kB a line, docs/hardening.md section 12: 45,000 lines, about
/// 130 MB; a file is read no further than its size in the manifest, this bounds a manifest
/// that lies).
const MAX_TEXT_BYTES: u64 = 1 << 30;

impl RunFolder {
    /// Opens `dir` and checks it is one whole run: its manifest, then every file it lists
    /// (size and XXH3-128 digest: every byte is read, at disk speed), then `summary.json`'s
    /// version and verdict.
    ///
    /// # Errors
    /// [`RunFolderError`] naming the folder or the file at fault.
    pub fn open(dir: &Path) -> Result<RunFolder, RunFolderError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| RunFolderError::Io { path, source }
        };
        let root = Dir::open_path(dir).map_err(io(dir))?;
        let manifest_path = dir.join(MANIFEST);
        let bytes = match root.entry(MANIFEST).map_err(io(&manifest_path))? {
            Entry::Missing => return Err(RunFolderError::NoManifest(dir.to_path_buf())),
            Entry::File(_) => manifest::read_bytes(&root).map_err(io(&manifest_path))?,
            _ => return Err(RunFolderError::BadManifest(manifest_path)),
        };
        let manifest = Manifest::of_bytes(Some(&bytes));
        if !manifest.temps.is_empty() {
            return Err(RunFolderError::InProgress {
                path: dir.to_path_buf(),
                count: manifest.temps.len(),
            });
        }
        for name in REQUIRED {
            if !manifest.files.contains_key(name) {
                return Err(RunFolderError::NotListed {
                    path: dir.join(name),
                });
            }
        }
        let kind = if ["scan.csv", "scan.parquet"]
            .iter()
            .any(|n| manifest.files.contains_key(*n))
        {
            RunKind::Scan
        } else {
            RunKind::Plan
        };
        let mut folder = RunFolder {
            path: dir.to_path_buf(),
            root,
            manifest,
            kind,
            verdict: Verdict {
                kind: crate::io::verdict::VerdictKind::Fail,
                binding: String::new(),
            },
            period_s: f64::NAN,
        };
        let names: Vec<String> = folder.manifest.files.keys().cloned().collect();
        for name in &names {
            folder.check(name, None)?;
        }
        let summary_path = dir.join("summary.json");
        let text = folder.read_text("summary.json")?;
        let head: SummaryHead =
            serde_json::from_str(&text).map_err(|e| RunFolderError::Summary {
                path: summary_path.clone(),
                message: format!("no schema_version and verdict lieplan can read: {e}"),
            })?;
        if head.schema_version != crate::io::summary::SCHEMA_VERSION {
            return Err(RunFolderError::Summary {
                path: summary_path,
                message: format!(
                    "schema_version {} is not this lieplan's ({}): written by another version; plan again",
                    head.schema_version,
                    crate::io::summary::SCHEMA_VERSION
                ),
            });
        }
        if !(head.period_s.is_finite() && head.period_s > 0.0) {
            return Err(RunFolderError::Summary {
                path: dir.join("summary.json"),
                message: format!("period_s = {} is not a period", head.period_s),
            });
        }
        folder.verdict = head.verdict;
        folder.period_s = head.period_s;
        Ok(folder)
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Which command wrote it.
    pub fn kind(&self) -> RunKind {
        self.kind
    }

    /// `summary.json`'s verdict: the report's banner.
    pub fn verdict(&self) -> &Verdict {
        &self.verdict
    }

    /// `summary.json`'s `period_s`: the controller's tick the run was planned at, s (> 0).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Whether the run wrote `name` (a relative name, as the manifest lists it).
    pub fn has(&self, name: &str) -> bool {
        self.manifest.files.contains_key(name)
    }

    /// The files the run wrote, by relative name, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.manifest.files.keys().map(String::as_str)
    }

    /// The bytes of the run's file `name`, checked again against the manifest as they are
    /// read.
    ///
    /// # Errors
    /// [`RunFolderError::NotListed`] for a name the run did not write; the errors of
    /// [`RunFolder::open`] for a file changed since.
    pub fn read(&self, name: &str) -> Result<Vec<u8>, RunFolderError> {
        let mut bytes = Vec::new();
        self.check(name, Some(&mut bytes))?;
        Ok(bytes)
    }

    /// [`RunFolder::read`] as UTF-8 text, for `summary.json` and `config.toml`.
    ///
    /// # Errors
    /// As [`RunFolder::read`]; [`RunFolderError::Changed`] for a file that is not UTF-8 or
    /// larger than 1 GiB.
    pub fn read_text(&self, name: &str) -> Result<String, RunFolderError> {
        let path = self.path.join(name);
        if let Some(Listed::Written(d, _)) = self.manifest.files.get(name) {
            if d.size > MAX_TEXT_BYTES {
                return Err(RunFolderError::Changed {
                    path,
                    why: format!("{} bytes, more than lieplan reads as text", d.size),
                });
            }
        }
        String::from_utf8(self.read(name)?).map_err(|_| RunFolderError::Changed {
            path,
            why: "not UTF-8".to_string(),
        })
    }

    /// Checks the listed file `name` against its size and digest (read no further than one
    /// byte past its recorded size), its bytes kept in `out` when asked for.
    fn check(&self, name: &str, out: Option<&mut Vec<u8>>) -> Result<(), RunFolderError> {
        let path = self.path.join(name);
        let recorded = match self.manifest.files.get(name) {
            None => return Err(RunFolderError::NotListed { path }),
            Some(Listed::Older) => return Err(RunFolderError::Unchecked(path)),
            Some(Listed::Written(d, _)) => *d,
        };
        let io = |source| RunFolderError::Io {
            path: path.clone(),
            source,
        };
        // every folder on the way opened by handle, a link refused
        let (dirs, file) = name.rsplit_once('/').unwrap_or(("", name));
        let mut at: Option<Dir> = None;
        for part in dirs.split('/').filter(|p| !p.is_empty()) {
            let here = at.as_ref().unwrap_or(&self.root);
            match here.entry(part).map_err(io)? {
                Entry::Dir => {}
                Entry::Missing => return Err(RunFolderError::Missing(path)),
                _ => return Err(RunFolderError::NotAFile(path)),
            }
            at = Some(here.open_dir(part).map_err(io)?);
        }
        let here = at.as_ref().unwrap_or(&self.root);
        match here.entry(file).map_err(io)? {
            Entry::File(_) => {}
            Entry::Missing => return Err(RunFolderError::Missing(path)),
            _ => return Err(RunFolderError::NotAFile(path)),
        }
        let handle = here.open_file(file).map_err(io)?;
        // one byte past the recorded size tells a longer file
        let found = match out {
            Some(bytes) => {
                handle
                    .take(recorded.size + 1)
                    .read_to_end(bytes)
                    .map_err(io)?;
                Some(Digest::of_bytes(bytes))
            }
            None => Digest::of_file(handle, recorded.size).map_err(io)?,
        };
        let why = match found {
            Some(d) if d == recorded => return Ok(()),
            Some(d) if d.size == recorded.size => format!(
                "digest {} against the manifest's {}",
                d.hex(),
                recorded.hex()
            ),
            Some(d) if d.size < recorded.size => format!(
                "{} bytes against the {} the manifest records",
                d.size, recorded.size
            ),
            _ => format!(
                "longer than the {} bytes the manifest records",
                recorded.size
            ),
        };
        Err(RunFolderError::Changed { path, why })
    }
}
