//! `[track]` and `[rotary]` of the scan config: the external axes as given (deg, mm) and as
//! checked (rad, unit directions), with their mode: one position per line (`"per-line"`, the
//! default) or moving during the line (`"linked"`, the seven-axis linkage, `linked.rs`).

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use super::error::{ConfigError, KeyErrors};

use super::checks::{direction, finite_positive, limits_pair, vec3};

/// How an external axis moves during a scan line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AxisMode {
    /// One position per line; the axis moves only on the transits (the default).
    #[default]
    PerLine,
    /// The axis moves during the line, a C² function of the probe's arc length (`linked.rs`).
    Linked,
}

/// Default of `rotary.cone_deg`, deg.
pub const DEFAULT_CONE_DEG: f64 = 10.0;

/// `[track]`: a linear axis carrying the robot base.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackConfig {
    /// "per-line" (default): one position per line; "linked": during a line the track keeps
    /// the tool point's coordinate along the track direction at the line's base-relative value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<AxisMode>,
    /// Direction of travel in the cell frame (need not be unit).
    #[serde(deserialize_with = "crate::exact::array")]
    pub direction: [f64; 3],
    /// `[lower, upper]` track position, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub limits_mm: [f64; 2],
    /// Speed limit, mm/s.
    pub max_velocity_mm_s: f64,
    /// Acceleration limit, mm/s²; omitted: not limited.
    pub max_acceleration_mm_s2: Option<f64>,
    /// The cell point whose projection on the track is position 0, mm (default: the mean of
    /// the sections' centroids, so that `robot.base` is the base when scanning the middle).
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub reference_mm: Option<[f64; 3]>,
}

/// `[rotary]`: the blade's rotation axis.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RotaryConfig {
    /// "per-line" (default): one angle per line, its mean normal facing `face_direction`;
    /// "linked": the angle follows the line so that the beam stays on `beam_direction`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<AxisMode>,
    /// A point on the axis in the cell frame, mm.
    #[serde(deserialize_with = "crate::exact::array")]
    pub point_mm: [f64; 3],
    /// The axis direction; positive angles turn right-handed about it.
    #[serde(deserialize_with = "crate::exact::array")]
    pub direction: [f64; 3],
    /// `[lower, upper]` angle, deg.
    #[serde(deserialize_with = "crate::exact::array")]
    pub limits_deg: [f64; 2],
    /// Speed limit, deg/s.
    pub max_velocity_deg_s: f64,
    /// Acceleration limit, deg/s²; omitted: not limited (required in linked mode).
    pub max_acceleration_deg_s2: Option<f64>,
    /// Per-line: the cell direction each section's mean outward normal is turned to face
    /// (default: from the section towards the robot base; required without a robot).
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub face_direction: Option<[f64; 3]>,
    /// Linked: the cell direction the beam travels (tool z, into the part); only its component
    /// normal to the axis counts. Default: from the robot base (at the line's track position)
    /// towards the rotary axis, normal to the axis.
    #[serde(
        default,
        deserialize_with = "crate::exact::option_array",
        skip_serializing_if = "Option::is_none"
    )]
    pub beam_direction: Option<[f64; 3]>,
    /// Linked: how far the beam may stray from `beam_direction` (about the axis) where the
    /// rotary's limits do not let it follow, deg (default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cone_deg: Option<f64>,
}

/// The linear track, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Track {
    /// Per-line or linked.
    pub mode: AxisMode,
    /// Unit direction in the cell frame.
    pub direction: Unit<Vector3<f64>>,
    /// `[lower, upper]`, mm.
    pub limits_mm: [f64; 2],
    /// mm/s.
    pub max_velocity_mm_s: f64,
    /// mm/s², if limited.
    pub max_acceleration_mm_s2: Option<f64>,
    /// Cell point of position 0, if given (else the mean centroid).
    pub reference_mm: Option<Vector3<f64>>,
}

/// The rotary axis, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rotary {
    /// Per-line or linked.
    pub mode: AxisMode,
    /// A point on the axis, mm.
    pub point_mm: Vector3<f64>,
    /// Unit axis direction.
    pub direction: Unit<Vector3<f64>>,
    /// `[lower, upper]`, rad.
    pub limits_rad: [f64; 2],
    /// rad/s.
    pub max_velocity_rad_s: f64,
    /// rad/s², if limited (always in linked mode).
    pub max_acceleration_rad_s2: Option<f64>,
    /// The limits as given, deg (for reports; the speed and acceleration below likewise).
    pub limits_deg: [f64; 2],
    /// The speed limit as given, deg/s.
    pub max_velocity_deg_s: f64,
    /// The acceleration limit as given, deg/s², if limited.
    pub max_acceleration_deg_s2: Option<f64>,
    /// Unit face direction, if given (per-line).
    pub face_direction: Option<Unit<Vector3<f64>>>,
    /// Unit beam direction, if given (linked).
    pub beam_direction: Option<Unit<Vector3<f64>>>,
    /// Linked: the largest stray of the beam from `beam_direction` about the axis, rad.
    pub cone_rad: f64,
}

impl Rotary {
    /// True in linked mode.
    pub fn linked(&self) -> bool {
        self.mode == AxisMode::Linked
    }
}

impl Track {
    /// True in linked mode.
    pub fn linked(&self) -> bool {
        self.mode == AxisMode::Linked
    }
}

impl TrackConfig {
    pub(crate) fn checked(&self, errors: &KeyErrors<'_>) -> Result<Track, ConfigError> {
        Ok(Track {
            mode: self.mode.unwrap_or_default(),
            direction: direction(errors, "track.direction", &self.direction)?,
            limits_mm: limits_pair(errors, "track.limits_mm", &self.limits_mm)?,
            max_velocity_mm_s: finite_positive(
                errors,
                "track.max_velocity_mm_s",
                self.max_velocity_mm_s,
            )?,
            max_acceleration_mm_s2: self
                .max_acceleration_mm_s2
                .map(|a| finite_positive(errors, "track.max_acceleration_mm_s2", a))
                .transpose()?,
            reference_mm: self
                .reference_mm
                .as_ref()
                .map(|v| vec3(errors, "track.reference_mm", v))
                .transpose()?,
        })
    }
}

impl RotaryConfig {
    pub(crate) fn checked(&self, errors: &KeyErrors<'_>) -> Result<Rotary, ConfigError> {
        let [lo, hi] = limits_pair(errors, "rotary.limits_deg", &self.limits_deg)?;
        let mode = self.mode.unwrap_or_default();
        let linked_only = |key: &str| {
            errors.at(
                key,
                "applies to rotary.mode = \"linked\" only (per-line turns each line's mean normal onto rotary.face_direction)",
            )
        };
        if mode == AxisMode::PerLine {
            if self.beam_direction.is_some() {
                return Err(linked_only("rotary.beam_direction"));
            }
            if self.cone_deg.is_some() {
                return Err(linked_only("rotary.cone_deg"));
            }
        } else {
            if self.face_direction.is_some() {
                return Err(errors.at(
                    "rotary.face_direction",
                    "applies to rotary.mode = \"per-line\" only: in linked mode give rotary.beam_direction, the direction the beam travels (the outward normal faces the opposite way)",
                ));
            }
            if self.max_acceleration_deg_s2.is_none() {
                return Err(errors.at(
                    "rotary.max_acceleration_deg_s2",
                    "is required with rotary.mode = \"linked\" (the rotary accelerates during the line)",
                ));
            }
        }
        let cone_deg = self.cone_deg.unwrap_or(DEFAULT_CONE_DEG);
        if !(cone_deg.is_finite() && (0.0..90.0).contains(&cone_deg)) {
            return Err(errors.at(
                "rotary.cone_deg",
                format!(
                    "must be finite and within [0, 90), got {}",
                    crate::profile::number(cone_deg)
                ),
            ));
        }
        Ok(Rotary {
            mode,
            point_mm: vec3(errors, "rotary.point_mm", &self.point_mm)?,
            direction: direction(errors, "rotary.direction", &self.direction)?,
            limits_rad: [lo.to_radians(), hi.to_radians()],
            max_velocity_rad_s: finite_positive(
                errors,
                "rotary.max_velocity_deg_s",
                self.max_velocity_deg_s,
            )?
            .to_radians(),
            max_acceleration_rad_s2: self
                .max_acceleration_deg_s2
                .map(|a| finite_positive(errors, "rotary.max_acceleration_deg_s2", a))
                .transpose()?
                .map(f64::to_radians),
            face_direction: self
                .face_direction
                .as_ref()
                .map(|v| direction(errors, "rotary.face_direction", v))
                .transpose()?,
            beam_direction: self
                .beam_direction
                .as_ref()
                .map(|v| direction(errors, "rotary.beam_direction", v))
                .transpose()?,
            cone_rad: cone_deg.to_radians(),
            limits_deg: [lo, hi],
            max_velocity_deg_s: self.max_velocity_deg_s,
            max_acceleration_deg_s2: self.max_acceleration_deg_s2,
        })
    }
}
