//! Point files: the laser profilometer's section points (a Gocator exports them as text), in mm.
//!
//! Two formats:
//! - **CSV** (`.csv`): a header naming the columns `x`, `y` and `z` (case-insensitive, any
//!   order, optionally with a unit suffix `x_mm`, `x (mm)`, `x [mm]`); other columns are
//!   ignored except an optional integer `section` column. Quoted fields (on one line) are
//!   understood. A file whose first record is all numbers is read as headerless, x y z being
//!   the first three columns.
//! - **Whitespace** (`.xyz`, `.txt`, `.asc`, `.pts`): the first three numbers of each line are
//!   x y z, separated by spaces or tabs (a trailing `,` or `;` on a value is ignored, and a
//!   line without spaces may be separated by `,` or `;`: `1,2,3`). A first line made only of
//!   names is read as a header, as for CSV.
//!
//! In both, a line whose first non-blank character is `#` is a comment (in whitespace files,
//! `#` also ends a line's data), blank lines are skipped, and line numbers in errors are
//! 1-based lines of the file. NaN and infinity are refused. Files are streamed line by line:
//! memory and time are linear in the number of points.

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use nalgebra::Vector3;

mod columns;
mod error;
mod fields;

use columns::Columns;
pub use error::PointsError;
use fields::{sniff_csv, split_csv, split_whitespace};

/// How to read a point file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointFormat {
    /// Comma-separated with a header naming x, y, z.
    Csv,
    /// Whitespace-separated, x y z first on each line.
    Whitespace,
    /// By extension (`.csv` → CSV; `.xyz`, `.txt`, `.asc`, `.pts` → whitespace); otherwise, and
    /// for text in memory, by the first non-comment line: a line with letters and commas (and
    /// a field that is no number) is a CSV header, anything else is read as
    /// whitespace-separated (which also reads `1,2,3` lines).
    Auto,
}

/// Points read from a file, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// The points, mm.
    pub points: Vec<Vector3<f64>>,
    /// The `section` column of each point, if the file has one.
    pub sections: Option<Vec<i64>>,
    /// 1-based source line of each point.
    pub lines: Vec<usize>,
    /// The file name (as given to [`read_points`] or [`parse_points`]).
    pub source: String,
}

/// Every curve needs two distinct points: fewer is refused when reading.
pub const MIN_POINTS: usize = 2;

impl PointSet {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points (never true for a set returned by this module).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The file's first point, which decides the default scan direction.
    pub fn first_point(&self) -> Option<Vector3<f64>> {
        self.points.first().copied()
    }

    /// Refuses, naming the file and a repeated point's lines, a set with fewer than `needed`
    /// distinct points; `what` names the consumer ("a degree-2 polynomial"). O(n·needed).
    pub fn require_distinct(&self, needed: usize, what: &str) -> Result<(), PointsError> {
        // (point, line of its first appearance) for the distinct points seen, up to `needed`.
        let mut seen: Vec<(Vector3<f64>, usize)> = Vec::with_capacity(needed);
        let mut repeat = None;
        for (p, &line) in self.points.iter().zip(&self.lines) {
            match seen.iter().find(|(q, _)| q == p) {
                Some(&(_, first)) => {
                    if repeat.is_none() {
                        repeat = Some((line, first));
                    }
                }
                None => {
                    seen.push((*p, line));
                    if seen.len() >= needed {
                        return Ok(());
                    }
                }
            }
        }
        if seen.len() >= needed {
            return Ok(());
        }
        Err(PointsError::TooFewPoints {
            file: self.source.clone(),
            what: what.to_string(),
            needed,
            got: self.points.len(),
            distinct: seen.len(),
            repeat,
            last_line: self.lines.last().copied(),
        })
    }
}

/// Reads a point file, its format chosen by extension or content ([`PointFormat::Auto`]).
pub fn read_points(path: &Path) -> Result<PointSet, PointsError> {
    read_points_as(path, PointFormat::Auto)
}

/// Reads a point file in the given format.
pub fn read_points_as(path: &Path, format: PointFormat) -> Result<PointSet, PointsError> {
    let file = path.display().to_string();
    let handle = crate::input::open(path, crate::input::InputKind::Points).map_err(|source| {
        PointsError::Io {
            file: file.clone(),
            source,
        }
    })?;
    let format = match format {
        PointFormat::Auto => format_by_extension(path),
        f => f,
    };
    parse_reader(BufReader::with_capacity(1 << 16, handle), &file, format)
}

/// Parses point text held in memory; `source` names it in errors (e.g. `<memory>`).
/// Never panics, whatever the text.
pub fn parse_points(
    text: &str,
    source: &str,
    format: PointFormat,
) -> Result<PointSet, PointsError> {
    parse_reader(text.as_bytes(), source, format)
}

fn format_by_extension(path: &Path) -> PointFormat {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("csv") => PointFormat::Csv,
        Some("xyz" | "txt" | "asc" | "pts") => PointFormat::Whitespace,
        _ => PointFormat::Auto,
    }
}

/// The longest line a points file may have, bytes with its newline (64 KiB): a point's line
/// holds a few numbers, and a longer one is refused before it is split into fields.
pub const MAX_LINE_BYTES: u64 = 64 * 1024;

/// Parses from any buffered reader, line by line (streaming), no line longer than
/// `MAX_LINE_BYTES`.
pub fn parse_reader<R: BufRead>(
    mut reader: R,
    source: &str,
    format: PointFormat,
) -> Result<PointSet, PointsError> {
    let mut csv = match format {
        PointFormat::Csv => Some(true),
        PointFormat::Whitespace => Some(false),
        PointFormat::Auto => None,
    };
    let mut buf = Vec::with_capacity(256);
    let mut line = 0usize;
    let mut columns: Option<Columns> = None;
    let mut out = Builder::new(source);
    loop {
        buf.clear();
        let n = (&mut reader)
            .take(MAX_LINE_BYTES + 1)
            .read_until(b'\n', &mut buf)
            .map_err(|e| PointsError::Io {
                file: source.to_string(),
                source: e,
            })?;
        if n == 0 {
            break;
        }
        line += 1;
        if n as u64 > MAX_LINE_BYTES {
            return Err(PointsError::LineTooLong {
                file: source.to_string(),
                line,
                max_bytes: MAX_LINE_BYTES,
            });
        }
        // Invalid UTF-8 is replaced (and then refused as not a number, the replacement shown).
        let text = String::from_utf8_lossy(&buf);
        let mut data: &str = &text;
        if line == 1 {
            data = data.trim_start_matches('\u{feff}');
        }
        let data = data.trim();
        if data.is_empty() || data.starts_with('#') {
            continue;
        }
        let is_csv = *csv.get_or_insert_with(|| sniff_csv(data));
        let fields: Vec<std::borrow::Cow<'_, str>> = if is_csv {
            split_csv(data)
        } else {
            split_whitespace(data)
                .into_iter()
                .map(std::borrow::Cow::Borrowed)
                .collect()
        };
        let fields: Vec<&str> = fields.iter().map(|f| f.as_ref()).collect();
        if fields.iter().all(|f| f.is_empty()) {
            continue;
        }
        if columns.is_none() {
            let header = Columns::from_header(&fields, source, line)?;
            let is_header = header.is_some();
            columns = Some(header.unwrap_or(Columns::PLAIN));
            if is_header {
                continue;
            }
        }
        let Some(cols) = &columns else { continue };
        let (p, section) = cols.read(&fields, source, line)?;
        out.push(p, section, line);
    }
    finish(out.build(columns.as_ref()))
}

/// The minimum every curve needs, checked once the file is read.
fn finish(set: PointSet) -> Result<PointSet, PointsError> {
    set.require_distinct(MIN_POINTS, "any curve")?;
    Ok(set)
}

/// Accumulates points and sections.
struct Builder {
    set: PointSet,
    sections: Vec<i64>,
}

impl Builder {
    fn new(source: &str) -> Self {
        Builder {
            set: PointSet {
                points: Vec::new(),
                sections: None,
                lines: Vec::new(),
                source: source.to_string(),
            },
            sections: Vec::new(),
        }
    }

    fn push(&mut self, p: Vector3<f64>, section: Option<i64>, line: usize) {
        self.set.points.push(p);
        self.set.lines.push(line);
        if let Some(s) = section {
            self.sections.push(s);
        }
    }

    fn build(mut self, columns: Option<&Columns>) -> PointSet {
        if columns.is_some_and(|c| c.section.is_some()) {
            self.set.sections = Some(self.sections);
        }
        self.set
    }
}
