//! A config that cannot be used ([`ConfigError`]), and [`KeyErrors`], which names the file and
//! the key at fault: the bottom of `io/config/`, which every table's checks use.

use std::path::{Path, PathBuf};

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
}
