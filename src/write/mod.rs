//! Writing plans and scans into folders: the layer above the report.
//! [`Plan::write`](crate::Plan::write), [`Plan::new_and_write`](crate::Plan::new_and_write) and
//! [`Scan::write`](crate::Scan::write) fill the tables (CSV or Parquet) from the ticks, write
//! `summary.json` and draw the report from the same pass, into an [`OutputDir`] that changes
//! only when every file is complete.
//!
//! The planner and the scan compute and know nothing of files or figures; the report draws
//! from what they computed; this module is the only one that calls both, so every import of
//! the library runs down the layers (`docs/architecture.md`).
//!
//! Files: `plan.rs` (a plan's tables on writer threads, its summary and report), `scan.rs` (a
//! scan's table, triggers, figures and page), `error.rs` ([`WriteError`]).

mod error;
mod plan;
mod scan;

pub use error::WriteError;

use std::path::{Path, PathBuf};

use crate::io::config::CONFIG_FILE;
use crate::io::output::{OutputDir, OutputError};
use crate::io::sink::OutputFormat;
use crate::orientation::Method;
use crate::report::PaperRow;

/// How the trajectory files are named.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FileNames {
    /// `trajectory.csv` for the plan's method, `trajectory-<rival>.csv` for each rival
    /// (`lieplan plan`).
    #[default]
    Plan,
    /// `trajectory-<method>.csv` for every method (`lieplan demo`).
    EveryMethod,
}

impl FileNames {
    /// The CSV file of `method`; `primary` when it is the plan's own.
    pub fn trajectory(self, method: Method, primary: bool) -> String {
        self.trajectory_in(method, primary, OutputFormat::Csv)
    }

    /// The file of `method` in `format` (`trajectory.parquet`, …).
    pub fn trajectory_in(self, method: Method, primary: bool, format: OutputFormat) -> String {
        format.file_name(&self.trajectory_stem(method, primary))
    }

    /// The name of `method`'s file without its extension.
    pub fn trajectory_stem(self, method: Method, primary: bool) -> String {
        match (self, primary) {
            (FileNames::Plan, true) => "trajectory".to_string(),
            _ => format!("trajectory-{}", method.name()),
        }
    }
}

/// What [`Plan::write`](crate::Plan::write) and [`Scan::write`](crate::Scan::write) write, and
/// how.
#[derive(Debug, Clone)]
pub struct WriteOptions {
    /// Draw `figures/*.svg` and `report.html` (default true).
    pub report: bool,
    /// How the trajectory files are named (default [`FileNames::Plan`]).
    pub file_names: FileNames,
    /// Format and write each file on a thread of its own (true, the default: formatting is
    /// most of a plan's time, so one plan uses every core), or everything on the calling
    /// thread (false: for callers that plan several lines in parallel, one per core).
    pub writer_threads: bool,
    /// The report's title (default `lieplan plan CONFIG`, the config's path).
    pub title: Option<String>,
    /// The paper's printed values beside lieplan's, shown in the report (`lieplan demo`).
    #[doc(hidden)]
    pub paper_table: Option<Vec<PaperRow>>,
    /// The format of the tables (trajectories, joints, scan): CSV (the default) or Parquet.
    /// `summary.json` and the report are the same in both.
    pub format: OutputFormat,
}

impl Default for WriteOptions {
    fn default() -> Self {
        WriteOptions {
            report: true,
            file_names: FileNames::Plan,
            writer_threads: true,
            title: None,
            paper_table: None,
            format: OutputFormat::Csv,
        }
    }
}

/// Runs `write` on a new [`OutputDir`] over `dir` and commits it: the folder changes only
/// when `write` has succeeded and every file is complete, and is left as it was otherwise.
/// Returns the paths committed.
fn committed(
    dir: &Path,
    write: impl FnOnce(&mut OutputDir) -> Result<Vec<String>, WriteError>,
) -> Result<Vec<PathBuf>, WriteError> {
    let mut out = OutputDir::new(dir)?;
    write(&mut out)?;
    Ok(out.commit()?)
}

/// Writes `config` (a plan's or a scan's resolved config) into `out` as `config.toml`
/// ([`CONFIG_FILE`]), through the same all-or-nothing output as the run's other files, and
/// returns its name.
fn write_config(out: &mut OutputDir, config: &impl serde::Serialize) -> Result<String, WriteError> {
    let text = toml::to_string(config).map_err(|e| OutputError::Io {
        path: out.dir().join(CONFIG_FILE),
        source: std::io::Error::other(e),
    })?;
    out.write(CONFIG_FILE, text.as_bytes())?;
    Ok(CONFIG_FILE.to_string())
}
