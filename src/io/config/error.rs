//! A config that cannot be used ([`ConfigError`]), and [`KeyErrors`], which names the file and
//! the key at fault: the bottom of `io/config/`, which every table's checks use.

use std::path::{Path, PathBuf};

use crate::io::points::PointsError;

/// A config that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Read {
        /// The config file.
        file: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, a missing or unknown key, or a value of the wrong type.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The config file.
        file: PathBuf,
        /// Line in the file, from 1.
        line: usize,
        /// Column in the line, from 1.
        column: usize,
        /// The TOML parser's message.
        message: String,
    },
    /// A key whose value is not acceptable.
    #[error("{file}: {key}: {message}")]
    Value {
        /// The config file.
        file: PathBuf,
        /// The key at fault, dotted (`motion.period_s`).
        key: String,
        /// What is wrong with its value.
        message: String,
    },
    /// The file a key names cannot be opened or read (`path.points`, `sections.points`,
    /// `sections.files[2]`): the reader's error says which file and why.
    #[error("{file}: {key}: {source}")]
    Unreadable {
        /// The config file.
        file: PathBuf,
        /// The key that names the file, dotted, with its index in a list.
        key: String,
        /// The reader's error ([`PointsError::Io`]), boxed: it is large beside the other
        /// variants.
        #[source]
        source: Box<PointsError>,
    },
    /// The file a key names holds fewer (distinct) points than any curve needs
    /// ([`PointsError::TooFewPoints`]: a section of one point in `sections.files`): the
    /// reader's error names the file and its last line.
    #[error("{file}: {key}: {source}")]
    TooFewPoints {
        /// The config file.
        file: PathBuf,
        /// The key that names the file, dotted, with its index in a list.
        key: String,
        /// The reader's error, boxed as [`ConfigError::Unreadable`]'s.
        #[source]
        source: Box<PointsError>,
    },
}

/// Builds key errors for one config file.
pub struct KeyErrors<'a> {
    /// The config file.
    pub file: &'a Path,
}

impl KeyErrors<'_> {
    /// An error at `key`.
    pub fn at(&self, key: impl Into<String>, message: impl Into<String>) -> ConfigError {
        ConfigError::Value {
            file: self.file.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// A point file's refusal as read through `key`: a file that cannot be opened or read
    /// ([`PointsError::Io`]) names the key and this config ([`ConfigError::Unreadable`]), as
    /// does one of too few points ([`ConfigError::TooFewPoints`]); every other refusal names
    /// the file and its line already and is returned as it is.
    pub fn points_file<E: From<ConfigError> + From<PointsError>>(
        &self,
        key: impl Into<String>,
        e: PointsError,
    ) -> E {
        match e {
            PointsError::Io { .. } => ConfigError::Unreadable {
                file: self.file.to_path_buf(),
                key: key.into(),
                source: Box::new(e),
            }
            .into(),
            PointsError::TooFewPoints { .. } => ConfigError::TooFewPoints {
                file: self.file.to_path_buf(),
                key: key.into(),
                source: Box::new(e),
            }
            .into(),
            other => other.into(),
        }
    }
}
