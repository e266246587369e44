//! Which fields hold x, y, z and the section: the header's column names (with their unit
//! suffixes) and the values read from one record, each refused with its own message.

use nalgebra::Vector3;

use super::error::missing_hint;
use super::fields::parse_number;
use super::PointsError;

const AXES: [&str; 3] = ["x", "y", "z"];

/// Which field holds x, y, z (and the section).
#[derive(Debug, Clone)]
pub(super) struct Columns {
    xyz: [usize; 3],
    pub(super) section: Option<usize>,
}

impl Columns {
    pub(super) const PLAIN: Columns = Columns {
        xyz: [0, 1, 2],
        section: None,
    };

    /// From header names; `None` if the fields are not a header (some field is a number).
    pub(super) fn from_header(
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
    pub(super) fn read(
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
