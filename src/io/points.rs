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

use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::Path;

use nalgebra::Vector3;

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
    #[error("{file}:{line}: {column} value \"{text}\" is not a number")]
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
        "{file}:{line}: {column} value \"{text}\" is out of range (|x| <= 1e9 mm is accepted)"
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
        "{file}:{line}: {column} value \"{text}\" is not finite (NaN and infinity are refused)"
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
    #[error("{file}:{line}: section value \"{text}\" is not an integer")]
    NotAnInteger {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// The offending text.
        text: String,
    },
    /// A header that does not name x, y and z (once each).
    #[error("{file}:{line}: the header must name columns x, y and z: {reason} (header: {header})")]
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

fn missing_hint(found: usize) -> &'static str {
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
    let handle = File::open(path).map_err(|source| PointsError::Io {
        file: file.clone(),
        source,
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

/// Parses from any buffered reader, line by line (streaming).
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
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| PointsError::Io {
                file: source.to_string(),
                source: e,
            })?;
        if n == 0 {
            break;
        }
        line += 1;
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

/// Auto-detection on the first content line: letters and commas, with a field that is no
/// number, make a CSV header.
fn sniff_csv(line: &str) -> bool {
    line.contains(',')
        && line.chars().any(|c| c.is_ascii_alphabetic())
        && line.split(',').any(|f| parse_number(f).is_none())
}

/// Fields of a CSV line: separated by commas, trimmed; a field may be quoted ("a, b" and ""
/// for a quote inside). Quoted fields spanning lines are not supported (point files have none).
fn split_csv(line: &str) -> Vec<std::borrow::Cow<'_, str>> {
    let mut fields = Vec::with_capacity(8);
    let mut rest = line;
    loop {
        let trimmed = rest.trim_start();
        if let Some(quoted) = trimmed.strip_prefix('"') {
            // Quoted: up to the closing quote, "" standing for one quote.
            let mut value = String::new();
            let mut chars = quoted.char_indices();
            let mut after = "";
            while let Some((i, c)) = chars.next() {
                if c == '"' {
                    if quoted[i + 1..].starts_with('"') {
                        value.push('"');
                        chars.next();
                    } else {
                        after = &quoted[i + 1..];
                        break;
                    }
                } else {
                    value.push(c);
                }
            }
            fields.push(std::borrow::Cow::Owned(value.trim().to_string()));
            // Skip anything between the closing quote and the next comma.
            match after.find(',') {
                Some(i) => rest = &after[i + 1..],
                None => break,
            }
        } else {
            match trimmed.find(',') {
                Some(i) => {
                    fields.push(std::borrow::Cow::Borrowed(trimmed[..i].trim()));
                    rest = &trimmed[i + 1..];
                }
                None => {
                    fields.push(std::borrow::Cow::Borrowed(trimmed.trim()));
                    break;
                }
            }
        }
    }
    fields
}

/// Fields of a whitespace line: `#` ends the data; values separated by spaces or tabs, a
/// trailing `,`/`;` dropped; a line without spaces may be separated by `,` or `;`.
fn split_whitespace(line: &str) -> Vec<&str> {
    let data = match line.find('#') {
        Some(i) => line[..i].trim(),
        None => line,
    };
    let fields: Vec<&str> = data
        .split_whitespace()
        .map(|t| t.trim_end_matches([',', ';']))
        .collect();
    if fields.len() == 1 && data.contains([',', ';']) {
        data.split([',', ';']).map(str::trim).collect()
    } else {
        fields
    }
}

/// The minimum every curve needs, checked once the file is read.
fn finish(set: PointSet) -> Result<PointSet, PointsError> {
    set.require_distinct(MIN_POINTS, "any curve")?;
    Ok(set)
}

/// f64 of a trimmed field, `None` if it is no number (NaN and infinity *are* numbers here:
/// they are refused by [`Columns::value`] with their own message).
fn parse_number(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok()
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Which field holds x, y, z (and the section).
#[derive(Debug, Clone)]
struct Columns {
    xyz: [usize; 3],
    section: Option<usize>,
}

impl Columns {
    const PLAIN: Columns = Columns {
        xyz: [0, 1, 2],
        section: None,
    };

    /// From header names; `None` if the fields are not a header (some field is a number).
    fn from_header(
        fields: &[&str],
        file: &str,
        line: usize,
    ) -> Result<Option<Columns>, PointsError> {
        if fields.iter().any(|f| parse_number(f).is_some()) {
            return Ok(None);
        }
        let header = fields.join(",");
        let bad = |reason: String| PointsError::BadHeader {
            file: file.to_string(),
            line,
            header: header.clone(),
            reason,
        };
        let mut xyz = [None; 3];
        let mut section = None;
        for (i, f) in fields.iter().enumerate() {
            match column_name(f) {
                Some(Name::Axis(k)) => {
                    if xyz[k].is_some() {
                        return Err(bad(format!("column {} appears twice", AXES[k])));
                    }
                    xyz[k] = Some(i);
                }
                Some(Name::Section) => {
                    if section.is_some() {
                        return Err(bad("column section appears twice".into()));
                    }
                    section = Some(i);
                }
                None => {}
            }
        }
        match xyz {
            [Some(x), Some(y), Some(z)] => Ok(Some(Columns {
                xyz: [x, y, z],
                section,
            })),
            _ => {
                let missing: Vec<&str> = (0..3)
                    .filter(|&k| xyz[k].is_none())
                    .map(|k| AXES[k])
                    .collect();
                Err(bad(format!(
                    "no column named {}{}",
                    missing.join(", "),
                    missing_hint(fields.len())
                )))
            }
        }
    }

    /// The point and section of one record.
    fn read(
        &self,
        fields: &[&str],
        file: &str,
        line: usize,
    ) -> Result<(Vector3<f64>, Option<i64>), PointsError> {
        let found = fields.iter().filter(|f| !f.is_empty()).count();
        let mut p = [0.0; 3];
        for ((slot, &index), axis) in p.iter_mut().zip(&self.xyz).zip(AXES) {
            *slot = self.value(fields, index, axis, found, file, line)?;
        }
        let section = match self.section {
            None => None,
            Some(i) => {
                let text = fields.get(i).copied().unwrap_or("");
                if text.is_empty() {
                    return Err(PointsError::MissingColumn {
                        file: file.to_string(),
                        line,
                        column: "section".into(),
                        found,
                    });
                }
                Some(
                    parse_integer(text).ok_or_else(|| PointsError::NotAnInteger {
                        file: file.to_string(),
                        line,
                        text: text.to_string(),
                    })?,
                )
            }
        };
        Ok((Vector3::new(p[0], p[1], p[2]), section))
    }

    fn value(
        &self,
        fields: &[&str],
        index: usize,
        column: &str,
        found: usize,
        file: &str,
        line: usize,
    ) -> Result<f64, PointsError> {
        let text = fields.get(index).copied().unwrap_or("");
        if text.is_empty() {
            return Err(PointsError::MissingColumn {
                file: file.to_string(),
                line,
                column: column.to_string(),
                found,
            });
        }
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() && v.abs() <= crate::tol::MAX_ABS_COORDINATE_MM => Ok(v),
            Ok(v) if v.is_finite() => Err(PointsError::OutOfRange {
                file: file.to_string(),
                line,
                column: column.to_string(),
                text: text.to_string(),
            }),
            Ok(_) => Err(PointsError::NonFinite {
                file: file.to_string(),
                line,
                column: column.to_string(),
                text: text.to_string(),
            }),
            Err(_) => Err(PointsError::NotANumber {
                file: file.to_string(),
                line,
                column: column.to_string(),
                text: text.to_string(),
            }),
        }
    }
}

fn parse_integer(text: &str) -> Option<i64> {
    if let Ok(i) = text.parse::<i64>() {
        return Some(i);
    }
    // "3.0" is accepted; the bound keeps the cast exact.
    match text.parse::<f64>() {
        Ok(v) if v.fract() == 0.0 && v.abs() < 9.0e15 => Some(v as i64),
        _ => None,
    }
}

enum Name {
    Axis(usize),
    Section,
}

/// `x`, `X`, `x_mm`, `x (mm)`, `x [mm]`, `x/mm` → x; `section` → section.
fn column_name(field: &str) -> Option<Name> {
    let name: String = field
        .trim_start_matches('\u{feff}')
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_ascii_lowercase();
    let base = ["_mm", "(mm)", "[mm]", "/mm"]
        .iter()
        .find_map(|s| name.strip_suffix(s))
        .unwrap_or(&name);
    match base {
        "x" => Some(Name::Axis(0)),
        "y" => Some(Name::Axis(1)),
        "z" => Some(Name::Axis(2)),
        "section" => Some(Name::Section),
        _ => None,
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_names_accept_units_and_case() {
        for name in ["x", " X ", "x_mm", "X (mm)", "x[mm]", "x/mm", "\u{feff}x"] {
            assert!(matches!(column_name(name), Some(Name::Axis(0))), "{name}");
        }
        assert!(matches!(column_name("Section"), Some(Name::Section)));
        assert!(column_name("x_offset").is_none());
        assert!(column_name("intensity").is_none());
    }

    #[test]
    fn integers_accept_integral_floats_only() {
        assert_eq!(parse_integer("3"), Some(3));
        assert_eq!(parse_integer("-3.0"), Some(-3));
        assert_eq!(parse_integer("3.5"), None);
        assert_eq!(parse_integer("1e300"), None);
        assert_eq!(parse_integer("nan"), None);
    }
}
