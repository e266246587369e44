//! TOML text into a config type: syntax errors, unknown or missing keys and wrong types name
//! the file, the line and the column ([`parse_toml`], [`read_toml`]); and which command some
//! TOML is for ([`ConfigKind`], [`with_kind_hint`]).

use std::path::Path;

use super::error::ConfigError;
use crate::quote::quoted;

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

/// The TOML parser's `message`, which quotes keys and values of the file between backticks or
/// double quotes, with each piece between those marks (and around them) passed through
/// [`quoted`]: control characters escaped, each piece cut to 200 characters. An ordinary
/// message comes back unchanged.
fn quoted_pieces(message: &str) -> String {
    message
        .split_inclusive(['`', '"'])
        .map(|piece| {
            let (text, mark) = match piece.strip_suffix(['`', '"']) {
                Some(text) => (text, &piece[text.len()..]),
                None => (piece, ""),
            };
            quoted(text) + mark
        })
        .collect()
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
            message: quoted_pieces(e.message().trim()),
        }
    })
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_and_column_are_one_based() {
        assert_eq!(line_column("ab\ncd", 0), (1, 1));
        assert_eq!(line_column("ab\ncd", 4), (2, 2));
    }
}
