//! The TOML config of `lieplan scan` (docs/scan.md, "Config"): unknown keys are refused, and
//! every error names the file and line, or the key and the value at fault.
//!
//! Units are those of the key names (mm, s, deg); [`ScanConfig::prepare`] checks every value
//! and converts angles to rad.

use std::path::{Path, PathBuf};

use nalgebra::{Unit, Vector3};
use serde::{Deserialize, Serialize};

use crate::io::config::{ConfigError, FitRules, KeyErrors};
use crate::io::points::PointsError;
use crate::io::summary::FitQuality;
use crate::path::{Curve, FitKind, FitSpec};
use crate::profile::Limits;
use crate::robot::{Robot, RobotConfig};

pub use super::axes_config::{AxisMode, Rotary, RotaryConfig, Track, TrackConfig};
pub use super::probe::{Outside, OutsideConfig, Probe, ProbeConfig, XAxis};
use super::sections::{fit_sections, read_sections};
use super::ScanError;

crate::io::config::motion_table! {
    /// `[motion]`: the limits of every quantised trapezoid of the scan, and the tool's angular
    /// speed limit.
    #[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct ScanMotionConfig {
        /// Limit on the tool's angular speed, deg/s, on every tick (scan lines and transitions),
        /// relative to the part and relative to the robot base.
        pub max_angular_velocity_deg_s: f64,
    }
}

crate::io::config::fit_table! {
    /// `[sections]`: the measured sections and how each is fitted.
    #[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
    #[serde(deny_unknown_fields)]
    pub struct SectionsConfig in "sections" {
        /// One point file with a `section,x,y,z` header, relative to the config file. Sections are
        /// scanned in increasing `section` value; within a section, points keep the file order.
        pub points: Option<String>,
        /// Instead of `points`: one point file per section, scanned in list order.
        pub files: Option<Vec<String>>,
        ..fit_keys,
        /// The first section starts at its end nearer this point, mm (default: the end nearer the
        /// first point of that section in the file).
        #[serde(default, deserialize_with = "crate::io::exact::option_array")]
        pub start_near_mm: Option<[f64; 3]>,
    }
}

/// `[transitions]`: the moves between lines.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TransitionsConfig {
    /// Distance the probe backs off along the normal before and after each line, mm (> 0).
    #[serde(default = "default_retract_mm")]
    pub retract_mm: f64,
    /// Speed limit of the tool on the transitions, mm/s (default `motion.max_velocity_mm_s`).
    pub max_velocity_mm_s: Option<f64>,
    /// Acceleration limit on the transitions, mm/s² (default `motion.max_acceleration_mm_s2`).
    pub max_acceleration_mm_s2: Option<f64>,
    /// Jerk limit on the transitions with `motion.profile = "s-curve"`, mm/s³ (default
    /// `motion.max_jerk_mm_s3`).
    pub max_jerk_mm_s3: Option<f64>,
}

fn default_retract_mm() -> f64 {
    10.0
}

impl Default for TransitionsConfig {
    fn default() -> Self {
        TransitionsConfig {
            retract_mm: default_retract_mm(),
            max_velocity_mm_s: None,
            max_acceleration_mm_s2: None,
            max_jerk_mm_s3: None,
        }
    }
}

/// The whole config of `lieplan scan`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScanConfig {
    pub motion: ScanMotionConfig,
    pub sections: SectionsConfig,
    pub probe: ProbeConfig,
    #[serde(default)]
    pub transitions: TransitionsConfig,
    pub track: Option<TrackConfig>,
    pub rotary: Option<RotaryConfig>,
    pub robot: Option<RobotConfig>,
    /// `[cscan]`: the acquisition grid (issue 19), optional.
    pub cscan: Option<super::cscan::CscanConfig>,
    /// The file the config was read from (or that names it in errors): point files are
    /// relative to its folder. Not a key.
    #[serde(skip)]
    pub source: PathBuf,
}

/// One measured section, fitted.
#[derive(Debug, Clone)]
pub struct MeasuredSection {
    /// The `section` value of the point file, or the 0-based index in `sections.files`.
    pub id: i64,
    /// Where it came from, for messages (`file` or `file, section 12`).
    pub source: String,
    /// The measured points, mm, in file order.
    pub points: Vec<Vector3<f64>>,
    /// The fitted curve.
    pub curve: Curve,
    /// How it fits the points, with the outliers rejected by file line.
    pub fit: FitQuality,
    /// For a line interpolated on the surface (`cscan.index_mm`): the measured sections it
    /// lies between; `None` for a measured section.
    pub interpolated: Option<super::cscan::index::Between>,
}

/// A config turned into what a scan needs: points read and fitted, limits checked, the axes
/// and the robot built.
#[derive(Debug, Clone)]
pub struct ScanSetup {
    /// The sections in scan order.
    pub sections: Vec<MeasuredSection>,
    /// Limits of the scan lines.
    pub limits: Limits,
    /// Angular speed limit, rad/s.
    pub max_angular_velocity_rad_s: f64,
    /// The same, deg/s, as given (for reports).
    pub max_angular_velocity_deg_s: f64,
    /// Limits of retract, transit and approach.
    pub transit_limits: Limits,
    /// Retract distance, mm.
    pub retract_mm: f64,
    /// The probe.
    pub probe: Probe,
    /// Where the first line starts near, mm.
    pub start_near_mm: Option<Vector3<f64>>,
    /// The track, if any.
    pub track: Option<Track>,
    /// The rotary, if any.
    pub rotary: Option<Rotary>,
    /// The robot, if any.
    pub robot: Option<Robot>,
    /// Fit kind (polynomial or spline), for the summary.
    pub fit_kind: FitKind,
    /// Polynomial degree.
    pub degree: Option<u32>,
    /// `motion.slowdown`: how a line that turns too fast is slowed.
    pub slowdown: crate::io::config::SlowdownKind,
    /// The acquisition grid, if `[cscan]` is given.
    pub cscan: Option<super::cscan::Cscan>,
    /// How the sections were fitted (lines interpolated by `cscan.index_mm` are fitted so).
    pub fit_spec: FitSpec,
}

pub(super) fn finite_positive(
    errors: &KeyErrors<'_>,
    key: &str,
    value: f64,
) -> Result<f64, ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(errors.at(key, format!("must be a finite number > 0, got {value}")))
    }
}

pub(super) fn vec3(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 3],
) -> Result<Vector3<f64>, ConfigError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(*v))
    } else {
        Err(errors.at(key, format!("values must be finite, got {v:?}")))
    }
}

pub(super) fn direction(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 3],
) -> Result<Unit<Vector3<f64>>, ConfigError> {
    let d = vec3(errors, key, v)?;
    let n = d.norm();
    if n.is_finite() && n > 0.0 {
        Ok(Unit::new_unchecked(d / n))
    } else {
        Err(errors.at(key, format!("must be a non-zero direction, got {v:?}")))
    }
}

pub(super) fn limits_pair(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 2],
) -> Result<[f64; 2], ConfigError> {
    if v.iter().all(|x| x.is_finite()) && v[0] < v[1] {
        Ok(*v)
    } else {
        Err(errors.at(
            key,
            format!("must be [lower, upper], finite, lower < upper, got {v:?}"),
        ))
    }
}

impl ScanConfig {
    /// Parses config text; `file` names it in errors.
    ///
    /// ```
    /// use lieplan::scan::ScanConfig;
    /// use std::path::Path;
    /// let text = r#"
    /// [motion]
    /// period_s = 0.004
    /// max_velocity_mm_s = 100.0
    /// max_acceleration_mm_s2 = 500.0
    /// max_angular_velocity_deg_s = 60.0
    /// [sections]
    /// points = "blade.csv"
    /// [probe]
    /// standoff_mm = 20.0
    /// outside = { direction = [0.0, 0.0, 1.0] }
    /// "#;
    /// let c = ScanConfig::parse(text, Path::new("scan.toml")).unwrap();
    /// assert_eq!(c.transitions.retract_mm, 10.0); // the default
    /// let e = ScanConfig::parse(&text.replace("[probe]", "[probe]\nstandof_mm = 1.0"), Path::new("scan.toml"));
    /// assert!(e.unwrap_err().to_string().starts_with("scan.toml:10:1: unknown field `standof_mm`"));
    /// ```
    pub fn parse(text: &str, file: &Path) -> Result<ScanConfig, ConfigError> {
        use crate::io::config::{parse_toml, with_kind_hint, ConfigKind};
        let mut config: ScanConfig =
            parse_toml(text, file).map_err(|e| with_kind_hint(e, text, ConfigKind::Scan))?;
        config.source = file.to_path_buf();
        Ok(config)
    }

    /// Reads and parses a config file (the values are checked by [`ScanConfig::prepare`]).
    ///
    /// # Errors
    /// [`ConfigError::Read`] when the file cannot be read, [`ConfigError::Syntax`] (file,
    /// line, column) for TOML syntax, unknown or missing keys and wrong types.
    pub fn read(file: impl AsRef<Path>) -> Result<ScanConfig, ConfigError> {
        let file = file.as_ref();
        let text = std::fs::read_to_string(file).map_err(|source| ConfigError::Read {
            file: file.to_path_buf(),
            source,
        })?;
        ScanConfig::parse(&text, file)
    }

    /// Checks every value, reads the point files (relative to `file`'s folder), fits each
    /// section (in parallel) and builds the robot.
    ///
    /// # Errors
    /// [`ScanError::Config`] naming the key at fault, [`ScanError::Points`] naming the point
    /// file and line, [`ScanError::Fit`] naming the section.
    pub fn prepare(&self, file: &Path) -> Result<ScanSetup, ScanError> {
        let errors = KeyErrors { file };
        let m = &self.motion;
        let limits = m.motion().limits(&errors)?;
        let max_angular_velocity_rad_s = finite_positive(
            &errors,
            "motion.max_angular_velocity_deg_s",
            m.max_angular_velocity_deg_s,
        )?
        .to_radians();
        let retract_mm = finite_positive(
            &errors,
            "transitions.retract_mm",
            self.transitions.retract_mm,
        )?;
        let transit_limits = self.transitions.checked(&errors, &limits)?;
        let probe = self.probe.checked(&errors)?;
        let cscan = self
            .cscan
            .as_ref()
            .map(|c| c.checked(&errors))
            .transpose()?;
        let (track, rotary) = self.axes(&errors)?;
        let robot = match &self.robot {
            Some(rc) => {
                let dir = file.parent().unwrap_or(Path::new("."));
                Some(
                    Robot::from_config_in(rc, dir)
                        .map_err(|e| errors.at("robot", e.to_string()))?,
                )
            }
            None => None,
        };
        let s = &self.sections;
        let spec = SectionsConfig::fit_keys(s).spec(
            FitRules {
                kinds: &[FitKind::Polynomial, FitKind::SmoothingSpline, FitKind::Spline],
                why: "; the surface normal needs a tangent that turns smoothly, which a polyline has not",
                default_degree: 3,
            },
            &errors,
        )?;
        let fit_kind = spec.kind();
        let degree = match spec {
            FitSpec::Polynomial { degree, .. } => Some(degree),
            _ => None,
        };
        let start_near_mm = s
            .start_near_mm
            .as_ref()
            .map(|v| vec3(&errors, "sections.start_near_mm", v))
            .transpose()?;
        let base = file.parent().unwrap_or(Path::new("."));
        let raw = read_sections(s, base, &errors)?;
        if raw.len() < 2 {
            return Err(errors
                .at(
                    if s.points.is_some() {
                        "sections.points"
                    } else {
                        "sections.files"
                    },
                    format!(
                        "the surface normal needs at least 2 sections (the span direction comes from neighbouring sections), got {}",
                        raw.len()
                    ),
                )
                .into());
        }
        let sections = fit_sections(raw, &spec, degree)?;
        Ok(ScanSetup {
            sections,
            limits,
            max_angular_velocity_rad_s,
            max_angular_velocity_deg_s: m.max_angular_velocity_deg_s,
            transit_limits,
            retract_mm,
            probe,
            start_near_mm,
            track,
            rotary,
            robot,
            fit_kind,
            degree,
            slowdown: m.slowdown.unwrap_or_default(),
            cscan,
            fit_spec: spec,
        })
    }
}

impl TransitionsConfig {
    /// The limits of retract, transit and approach: each key, or the lines' own limit.
    fn checked(&self, errors: &KeyErrors<'_>, limits: &Limits) -> Result<Limits, ConfigError> {
        Ok(Limits {
            period_s: limits.period_s,
            max_velocity_mm_s: match self.max_velocity_mm_s {
                Some(v) => finite_positive(errors, "transitions.max_velocity_mm_s", v)?,
                None => limits.max_velocity_mm_s,
            },
            max_acceleration_mm_s2: match self.max_acceleration_mm_s2 {
                Some(a) => finite_positive(errors, "transitions.max_acceleration_mm_s2", a)?,
                None => limits.max_acceleration_mm_s2,
            },
            max_jerk_mm_s3: match (limits.max_jerk_mm_s3, self.max_jerk_mm_s3) {
                (None, Some(_)) => {
                    return Err(errors.at(
                        "transitions.max_jerk_mm_s3",
                        "applies to motion.profile = \"s-curve\" only",
                    ))
                }
                (None, None) => None,
                (Some(_), Some(j)) => {
                    Some(finite_positive(errors, "transitions.max_jerk_mm_s3", j)?)
                }
                (Some(j), None) => Some(j),
            },
        })
    }
}

impl ScanConfig {
    /// `[track]` and `[rotary]` checked, with the rules that tie them to each other and to
    /// the robot (a default direction needs a robot; a linked track a linked rotary).
    fn axes(&self, errors: &KeyErrors<'_>) -> Result<(Option<Track>, Option<Rotary>), ConfigError> {
        let track = self.track.as_ref().map(|c| c.checked(errors)).transpose()?;
        let rotary = self
            .rotary
            .as_ref()
            .map(|c| c.checked(errors))
            .transpose()?;
        if let (Some(r), None) = (&rotary, &self.robot) {
            if r.linked() && r.beam_direction.is_none() {
                return Err(errors.at(
                        "rotary.beam_direction",
                        "is required without a [robot] (the default runs from the robot base towards the rotary axis)",
                    )
                    );
            }
            if !r.linked() && r.face_direction.is_none() {
                return Err(errors.at(
                    "rotary.face_direction",
                    "is required without a [robot] (the default faces the robot base)",
                ));
            }
        }
        if let (Some(t), Some(r)) = (&track, &rotary) {
            if t.linked() && !r.linked() {
                return Err(errors.at(
                        "track.mode",
                        "\"linked\" needs rotary.mode = \"linked\" too (the track follows the tool point as the rotary turns it during the line)",
                    )
                    );
            }
        }
        Ok((track, rotary))
    }
}

impl From<PointsError> for ScanError {
    fn from(e: PointsError) -> Self {
        ScanError::Points(e)
    }
}
