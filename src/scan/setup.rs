//! [`ScanSetup`]: a scan's config prepared — every value checked, the point files read and
//! each section fitted (in parallel), the axes and the robot built ([`ScanConfig::prepare`]).
//! The lines interpolated between the sections where `cscan.index_mm` asks are added by
//! `Scan::plan` (`index.rs`).

use std::path::Path;

use nalgebra::Vector3;

use crate::io::config::checks::{finite_positive, vec3};
use crate::io::config::{ConfigError, FitRules, KeyErrors};
use crate::path::{FitKind, FitSpec};
use crate::profile::Limits;
use crate::robot::Robot;

use super::error::ScanError;
use super::sections::{fit_sections, read_sections, MeasuredSection};
use crate::io::config::Cscan;
use crate::io::config::{Probe, Rotary, ScanConfig, SectionsConfig, Track, TransitionsConfig};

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
    pub cscan: Option<Cscan>,
    /// How the sections were fitted (lines interpolated by `cscan.index_mm` are fitted so).
    pub fit_spec: FitSpec,
    /// The config as scanned, written as the folder's `config.toml`
    /// ([`ScanConfig::resolved`]: every default filled in, every input path as opened).
    /// `None` only for setups built in memory by tests.
    pub resolved_config: Option<ScanConfig>,
}

impl ScanConfig {
    /// Checks every value, reads the point files (relative to `file`'s folder), fits each
    /// section (in parallel) and builds the robot.
    ///
    /// # Errors
    /// [`ScanError::Config`] naming the key at fault, [`ScanError::Points`] naming the point
    /// file and line, [`ScanError::Fit`] naming the section; [`ConfigError::Value`] or
    /// [`ConfigError::TooFewPoints`] naming the key of a section's file when it has fewer
    /// distinct points than the fit needs.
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
                default_degree: crate::io::config::fit::SCAN_DEFAULT_DEGREE,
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
        let sections = fit_sections(raw, &spec, degree, &errors)?;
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
            resolved_config: Some(self.resolved(base)),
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
