//! Why a point file was refused ([`PointsError`]) and the hints its messages give. Text
//! from the file is quoted through `quoted`: escaped and cut.

use crate::quote::quoted;

/// Why a point file was refused. Every variant names the file (`<memory>` or the caller's name
/// for text parsed in memory) and, where one line is at fault, its 1-based number.
#[derive(Debug, thiserror::Error)]
pub enum PointsError {
    /// The file could not be opened or read.
    #[error("cannot read point file {file}: {source}")]
    Io {
        /// File name.
        file: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A coordinate that is not a number.
    #[error("{file}:{line}: {column} value \"{}\" is not a number", quoted(.text))]
    NotANumber {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// "x", "y" or "z".
        column: String,
        /// The offending text.
        text: String,
    },
    /// A coordinate beyond ±[`crate::tol::MAX_ABS_COORDINATE_MM`].
    #[error(
        "{file}:{line}: {column} value \"{}\" is out of range (|x| <= 1e9 mm is accepted)",
        quoted(.text)
    )]
    OutOfRange {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// "x", "y" or "z".
        column: String,
        /// The offending text.
        text: String,
    },
    /// A coordinate that is NaN or infinite (or overflows f64, like `1e400`).
    #[error(
        "{file}:{line}: {column} value \"{}\" is not finite (NaN and infinity are refused)",
        quoted(.text)
    )]
    NonFinite {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// "x", "y" or "z".
        column: String,
        /// The offending text.
        text: String,
    },
    /// A line longer than `MAX_LINE_BYTES` (64 KiB): a point's line holds a
    /// few numbers, and a line of hundreds of MB (a file of NUL bytes, a corrupt export)
    /// would be held whole, with every field, before any could be refused.
    #[error("{file}:{line}: the line is longer than {max_bytes} bytes: a point's line holds a few numbers")]
    LineTooLong {
        /// The file.
        file: String,
        /// Its line (1-based).
        line: usize,
        /// The cap, bytes.
        max_bytes: u64,
    },
    /// A line with fewer fields than the columns it must have.
    #[error("{file}:{line}: missing {column} value (the line has {found} field(s){})", missing_hint(*.found))]
    MissingColumn {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// The missing column: "x", "y", "z" or "section".
        column: String,
        /// Non-empty fields found on the line.
        found: usize,
    },
    /// A `section` value that is not an integer.
    #[error("{file}:{line}: section value \"{}\" is not an integer", quoted(.text))]
    NotAnInteger {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// The offending text.
        text: String,
    },
    /// A header that does not name x, y and z (once each).
    #[error("{file}:{line}: the header must name columns x, y and z: {reason} (header: {})", quoted(.header))]
    BadHeader {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// The header as read.
        header: String,
        /// What is wrong, e.g. "no column named z".
        reason: String,
    },
    /// Fewer points, or fewer distinct points, than needed.
    #[error("{file}: {}", too_few_message(*.needed, *.got, *.distinct, what, *.repeat, *.last_line))]
    TooFewPoints {
        /// File name.
        file: String,
        /// What needs them, e.g. "a degree-2 polynomial".
        what: String,
        /// Distinct points needed.
        needed: usize,
        /// Points read.
        got: usize,
        /// Distinct points among them.
        distinct: usize,
        /// A repeated point: (its line, the line where it first appeared).
        repeat: Option<(usize, usize)>,
        /// Line of the last point read, if any.
        last_line: Option<usize>,
    },
}

pub(super) fn missing_hint(found: usize) -> &'static str {
    if found == 1 {
        "; is the file separated by commas as its format expects?"
    } else {
        ""
    }
}

fn too_few_message(
    needed: usize,
    got: usize,
    distinct: usize,
    what: &str,
    repeat: Option<(usize, usize)>,
    last_line: Option<usize>,
) -> String {
    let mut m = format!("{got} point(s)");
    if distinct < got {
        m.push_str(&format!(" but only {distinct} distinct"));
        if let Some((line, first)) = repeat {
            m.push_str(&format!(" (line {line} repeats line {first})"));
        }
    } else if let Some(line) = last_line {
        m.push_str(&format!(" (the last on line {line})"));
    }
    m.push_str(&format!("; {what} needs at least {needed} distinct points"));
    m
}
