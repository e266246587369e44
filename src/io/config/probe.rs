//! `[probe]`: how the probe is held over the surface (standoff, tilt, the tool's heading) and
//! which side of the surface is outside, as configured and as checked.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::error::{ConfigError, KeyErrors};
use crate::quote::quoted;

use super::checks::{direction, finite_positive, vec3};

/// Which side of the surface is outside: exactly one key.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct OutsideConfig {
    /// Normals must have a positive component along this direction.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub direction: Option<[f64; 3]>,
    /// Normals must point towards this point, mm.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub point_mm: Option<[f64; 3]>,
    /// With `axis_direction`: normals must point away from the axis through this point, mm
    /// (sections measured all round).
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub axis_point_mm: Option<[f64; 3]>,
    /// The direction of that axis.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub axis_direction: Option<[f64; 3]>,
    /// `true`: each section's normals point away from its own centroid (the mean of its
    /// measured points): profiles measured all round.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub away_from_centroid: Option<bool>,
}

/// `[probe]`: how the probe is held over the surface.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeConfig {
    /// The orientation mode; only "surface-normal" (the default).
    #[serde(default)]
    pub orientation: Option<String>,
    /// Water path: the tool point sits this far from the surface point along the beam, mm.
    pub standoff_mm: f64,
    /// Fixed angle of the beam from the normal in the scan plane, deg; positive turns the
    /// beam towards the tool's +x. Default 0.
    #[serde(default)]
    pub tilt_deg: f64,
    /// Which side the normals face.
    pub outside: OutsideConfig,
    /// "travel": the tool x axis along the direction of travel (it turns by about 180° about
    /// the beam between lines, the default); "line": along the first line's direction on every
    /// line (the tool keeps its heading and runs backwards on the odd lines).
    #[serde(default)]
    pub x_axis: Option<String>,
}

/// Which way the tool's x axis points on a line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum XAxis {
    /// Along the direction of travel.
    Travel,
    /// Along the first line's direction of travel, on every line.
    Line,
}

/// Which side the normals face.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outside {
    /// n·d > 0 (d unit).
    Direction(Vector3<f64>),
    /// n·(p − X) > 0.
    Point(Vector3<f64>),
    /// Away from the axis through `point` along unit `direction`: n·r > 0, r the part of
    /// X − point normal to the axis. The rule for sections measured all round (`closed =
    /// true`), where no one direction or point is outside everywhere.
    AwayFromAxis {
        /// A point on the axis, mm.
        point: Vector3<f64>,
        /// Unit axis direction.
        direction: Vector3<f64>,
    },
    /// Away from each section's own centroid (the mean of its measured points): n·(X − c) > 0.
    /// Profiles measured all round, round the leading edge, where the sections' centres do not
    /// lie on one axis.
    AwayFromCentroid,
}

impl Outside {
    /// The vector the outward normal at `x` should have a positive component along;
    /// `centroid` is the mean of the section's measured points (for [`Outside::AwayFromCentroid`]).
    pub fn towards(&self, x: &Vector3<f64>, centroid: &Vector3<f64>) -> Vector3<f64> {
        match self {
            Outside::Direction(d) => *d,
            Outside::AwayFromCentroid => x - centroid,
            Outside::Point(p) => p - x,
            Outside::AwayFromAxis { point, direction } => {
                let r = x - point;
                r - direction * r.dot(direction)
            }
        }
    }
}

/// The probe settings, checked, in mm and rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Water path along the beam, mm (> 0).
    pub standoff_mm: f64,
    /// Beam angle from the normal in the scan plane, rad, |tilt| < 90°.
    pub tilt_rad: f64,
    /// Outside rule.
    pub outside: Outside,
    /// Heading of the tool x axis.
    pub x_axis: XAxis,
}

impl ProbeConfig {
    /// The probe settings in mm and rad, every key checked (the error names it).
    pub(crate) fn checked(&self, errors: &KeyErrors<'_>) -> Result<Probe, ConfigError> {
        match self.orientation.as_deref() {
            None | Some("surface-normal") => {}
            Some(other) => {
                return Err(errors.at(
                    "probe.orientation",
                    format!(
                        "unknown orientation mode \"{}\" (known: surface-normal)",
                        quoted(other)
                    ),
                ))
            }
        }
        let standoff_mm = finite_positive(errors, "probe.standoff_mm", self.standoff_mm)?;
        // the coordinates' range: a water path beyond it puts the probe outside any cell,
        // and one of 1e308 mm made the probe's path infinite ("path length … got inf")
        if standoff_mm > crate::tol::MAX_ABS_COORDINATE_MM {
            return Err(errors.at(
                "probe.standoff_mm",
                format!(
                    "must be at most 1e9 mm (1000 km, the range of every coordinate), got {}",
                    crate::profile::number(standoff_mm)
                ),
            ));
        }
        if !(self.tilt_deg.is_finite() && self.tilt_deg.abs() < 90.0) {
            return Err(errors.at(
                "probe.tilt_deg",
                format!(
                    "must be finite and within (-90, 90), got {}",
                    crate::profile::number(self.tilt_deg)
                ),
            ));
        }
        let o = &self.outside;
        let away = o.away_from_centroid.unwrap_or(false);
        if o.away_from_centroid == Some(false) {
            return Err(errors.at(
                "probe.outside.away_from_centroid",
                "can only be true (give another outside rule instead)",
            ));
        }
        let outside = match (&o.direction, &o.point_mm, &o.axis_point_mm, &o.axis_direction) {
            (None, None, None, None) if away => Outside::AwayFromCentroid,
            _ if away => {
                return Err(errors.at(
                    "probe.outside",
                    "give exactly one rule: away_from_centroid = true, direction, point_mm, or axis_point_mm with axis_direction",
                ))
            }
            (Some(d), None, None, None) => {
                Outside::Direction(direction(errors, "probe.outside.direction", d)?.into_inner())
            }
            (None, Some(p), None, None) => {
                Outside::Point(vec3(errors, "probe.outside.point_mm", p)?)
            }
            (None, None, Some(p), Some(d)) => Outside::AwayFromAxis {
                point: vec3(errors, "probe.outside.axis_point_mm", p)?,
                direction: direction(errors, "probe.outside.axis_direction", d)?.into_inner(),
            },
            _ => {
                return Err(errors.at(
                    "probe.outside",
                    "give exactly one of direction = [x, y, z], point_mm = [x, y, z], axis_point_mm = [x, y, z] with axis_direction = [x, y, z], or away_from_centroid = true",
                ))
            }
        };
        let x_axis = match self.x_axis.as_deref() {
            None | Some("travel") => XAxis::Travel,
            Some("line") => XAxis::Line,
            Some(other) => {
                return Err(errors.at(
                    "probe.x_axis",
                    format!("must be \"travel\" or \"line\", got \"{}\"", quoted(other)),
                ))
            }
        };
        Ok(Probe {
            standoff_mm,
            tilt_rad: self.tilt_deg.to_radians(),
            outside,
            x_axis,
        })
    }
}
