//! The TOML configs of `lieplan plan` (README, "Config") and `lieplan scan` (docs/scan.md,
//! "Config"): unknown keys are refused, and every error names the file and line, or the key
//! and the value at fault. The tables both commands read are declared once here:
//!
//! - `error.rs`: [`ConfigError`], [`KeyErrors`] (the file and key at fault);
//! - `checks.rs`: the value checks many tables share (finite > 0, vectors, directions, ranges);
//! - `motion.rs`: `[motion]`, the plan's and (with its angular speed limit) the scan's;
//! - `fit.rs`: the fit keys of `[path]` and `[sections]`, one parser into a [`FitSpec`];
//! - `path.rs`: `[path]`; `orientation.rs`: `[orientation]` and its poses;
//! - this file: the plan's whole [`Config`], TOML parsing with file, line and column, and
//!   [`ConfigKind`] (which command some TOML is for).
//!
//! [`FitSpec`]: crate::path::FitSpec

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::robot::RobotConfig;

pub mod checks;
pub mod error;
pub mod fit;
pub mod motion;
pub mod orientation;
pub mod path;

pub use error::{ConfigError, KeyErrors};
pub(crate) use fit::fit_table;
pub use fit::{AxisConfig, FitKeys, FitName, FitRules, SmoothingConfig, ThresholdConfig};
pub(crate) use motion::motion_table;
pub use motion::{MotionConfig, ProfileKind, SlowdownKind};
pub use orientation::{OrientationConfig, PoseConfig};
pub use path::{LineConfig, PathConfig};

/// The whole config file.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub motion: MotionConfig,
    pub path: PathConfig,
    pub orientation: OrientationConfig,
    pub robot: Option<RobotConfig>,
}

/// 1-based line and column of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = offset
        - before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |p| p + 1)
        + 1;
    (line, column)
}

/// Parses TOML text into `T`; syntax errors, unknown or missing keys and wrong types name
/// `file`, the line and the column.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &Path,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(text, s.start));
        ConfigError::Syntax {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })
}

/// Reads a TOML file and parses it into `T` (see [`parse_toml`]).
pub fn read_toml<T: serde::de::DeserializeOwned>(file: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
        file: file.to_path_buf(),
        source,
    })?;
    parse_toml(&text, file)
}

/// Which of lieplan's two configs some TOML text looks like, by its top-level tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigKind {
    /// `lieplan plan`: `[path]`, `[orientation]`.
    Plan,
    /// `lieplan scan`: `[sections]`, `[probe]`.
    Scan,
}

impl ConfigKind {
    /// The kind `text` looks like, when its top-level tables say so unambiguously.
    pub fn of(text: &str) -> Option<ConfigKind> {
        let table: toml::Table = toml::from_str(text).ok()?;
        let has = |k: &str| table.contains_key(k);
        let plan = has("path") || has("orientation");
        let scan = has("sections") || has("probe");
        match (plan, scan) {
            (true, false) => Some(ConfigKind::Plan),
            (false, true) => Some(ConfigKind::Scan),
            _ => None,
        }
    }
}

/// A parse error of `text` as a config of kind `wanted`, with a hint when the text is the
/// other kind of config (a scan config given to `lieplan plan`, or the reverse).
pub fn with_kind_hint(error: ConfigError, text: &str, wanted: ConfigKind) -> ConfigError {
    let hint = match (wanted, ConfigKind::of(text)) {
        (ConfigKind::Plan, Some(ConfigKind::Scan)) => {
            "this looks like a scan config: use `lieplan scan`"
        }
        (ConfigKind::Scan, Some(ConfigKind::Plan)) => {
            "this looks like a plan config: use `lieplan plan`"
        }
        _ => return error,
    };
    match error {
        ConfigError::Syntax {
            file,
            line,
            column,
            message,
        } => ConfigError::Syntax {
            file,
            line,
            column,
            message: format!("{message} ({hint})"),
        },
        other => other,
    }
}

impl Config {
    /// Parses config text; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Config, ConfigError> {
        parse_toml(text, file).map_err(|e| with_kind_hint(e, text, ConfigKind::Plan))
    }

    /// Reads and parses a config file.
    pub fn read(file: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        Config::parse(&text, file)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
