//! `summary.json` of a scan: per line and in total, what was planned, measured and checked.
//! Keys are stable (scripts read them) and maps sorted, so the file is deterministic (no
//! timings in it).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::io::config::XAxis;
use crate::robot::RobotReport;
use crate::scan::checks::{RangeCheck, RateCheck};

/// Where a line was slowed down for the angular speed limit, and by how much.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Slowdown {
    /// Line index in scan order.
    pub line: usize,
    /// Section id.
    pub section: i64,
    /// Largest angular speed the line would have needed at full speed, deg/s.
    pub full_speed_angular_velocity_deg_s: f64,
    /// The limit, deg/s.
    pub limit_deg_s: f64,
    /// Probe arc length from the line's start where that maximum occurs, mm.
    pub at_mm: f64,
    /// The surface point there (part frame), mm.
    pub at_point_mm: [f64; 3],
    /// Factor applied to the speed limit (the acceleration limit by its square).
    pub speed_scale: f64,
    /// Speed planned at full speed and after the slowdown, mm/s (with `slowdown = "local"`
    /// the highest speed of the line, which the stretches slow).
    pub velocity_mm_s: [f64; 2],
    /// "local" or "whole-line".
    pub mode: &'static str,
    /// With `slowdown = "local"`: the stretches slowed (absent for "whole-line").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub local: Option<crate::io::summary::SlowdownSummary>,
}

/// One line.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LineSummary {
    /// Index in scan order.
    pub line: usize,
    /// Section id (the `section` column, or the index in `sections.files`); for a line
    /// interpolated by `cscan.index_mm`, its line number.
    pub section: i64,
    /// For a line interpolated by `cscan.index_mm`: the measured sections it lies between
    /// (absent for a measured section).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub interpolated_between: Option<[i64; 2]>,
    /// Measured points (for an interpolated line, the points it was fitted to).
    pub points: usize,
    /// The fit: kind, residuals, points used and rejected, smoothing.
    pub fit: crate::io::summary::FitQuality,
    /// +1 when the line runs the way the first one does, −1 when against it.
    pub travel: i8,
    /// Length of the fitted section over its domain, mm.
    pub curve_length_mm: f64,
    /// Length of the surface scanned, mm.
    pub surface_length_mm: f64,
    /// Length of the probe's path (the tool point), mm: what the trapezoid spans.
    pub probe_path_length_mm: f64,
    /// surface_length / curve_length: the fraction of the fitted section scanned.
    pub coverage: f64,
    /// First surface point scanned (part frame), mm.
    pub start_mm: [f64; 3],
    /// Last surface point scanned (part frame), mm.
    pub end_mm: [f64; 3],
    /// First tick of the line in scan.csv.
    pub first_tick: u64,
    /// Last tick of the line in scan.csv.
    pub last_tick: u64,
    /// Ticks of the line (last − first + 1).
    pub ticks: u64,
    /// Duration of the line, s.
    pub duration_s: f64,
    /// N0, ticks of acceleration (and of deceleration) of the line's profile.
    pub n_accel: u64,
    /// Ticks of cruise.
    pub n_cruise: u64,
    /// Speed used, mm/s.
    pub velocity_mm_s: f64,
    /// Acceleration used, mm/s².
    pub acceleration_mm_s2: f64,
    /// With `motion.profile = "s-curve"`: the line's phases and jerk (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s_curve: Option<crate::io::summary::SCurveSummary>,
    /// Factor applied to the speed limit for the angular limit (1: not slowed).
    pub speed_scale: f64,
    /// Largest tool angular speed on the line as planned, deg/s.
    pub max_angular_velocity_deg_s: f64,
    /// Largest | |q_k − q_{k−1}| − s_k |: the probe's chord against the trapezoid's arc, mm.
    pub max_step_error_mm: f64,
    /// Largest angle between the beam (tilt removed) and the inward normal, deg.
    pub max_normal_error_deg: f64,
    /// Largest |(X − q) − h·beam|, mm.
    pub max_standoff_error_mm: f64,
    /// Arc-weighted mean outward normal, part frame.
    pub mean_normal: [f64; 3],
    /// Samples (of 65 along the line) where the normal faces against the outside rule.
    pub normals_against_outside: usize,
    /// Track position, mm (null without a track).
    pub track_mm: Option<f64>,
    /// Rotary angle, deg (null without a rotary); with a linked rotary, at the line's start.
    pub rotary_deg: Option<f64>,
    /// With a linked rotary or track: what the axes did on the line's ticks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linked: Option<LinkedLineSummary>,
}

/// One line's linked axes, measured on its ticks (backward differences, as scan.csv has them).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LinkedLineSummary {
    /// Rotary angle range `[min, max]`, deg (linked rotary).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotary_range_deg: Option<[f64; 2]>,
    /// Largest |rotary speed|, deg/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotary_peak_velocity_deg_s: Option<f64>,
    /// Largest |rotary acceleration|, deg/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotary_peak_acceleration_deg_s2: Option<f64>,
    /// Largest angle of the beam from `rotary.beam_direction` about the axis, deg (0 to
    /// round-off where the rotary follows; up to `rotary.cone_deg` where its limits bind).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beam_max_angle_deg: Option<f64>,
    /// Track range `[min, max]`, mm (linked track).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_range_mm: Option<[f64; 2]>,
    /// Largest |track speed|, mm/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_peak_velocity_mm_s: Option<f64>,
    /// Largest |track acceleration|, mm/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_peak_acceleration_mm_s2: Option<f64>,
}

/// One move between lines (retract, transit, approach together).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TransitionSummary {
    /// The line left (null before the first line).
    pub from_line: Option<usize>,
    /// The line approached (null after the last line).
    pub to_line: Option<usize>,
    /// Ticks of the move (not counting the tick shared with the line before).
    pub ticks: u64,
    /// Duration, s.
    pub duration_s: f64,
    /// Straight distance of the transit leg (part frame), mm.
    pub transit_mm: f64,
    /// Tool rotation of the transit leg (part frame), deg.
    pub rotation_deg: f64,
    /// Track move, mm.
    pub track_mm: f64,
    /// Rotary move, deg.
    pub rotary_deg: f64,
}

/// The limit checks of every axis over the whole scan.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Checks {
    /// Probe speed |Δq|/T on scan ticks (part frame) against `motion.max_velocity_mm_s`.
    pub probe_speed_scan_mm_s: RateCheck,
    /// Probe speed on retract, transit and approach ticks against the transitions' limit.
    pub probe_speed_transitions_mm_s: RateCheck,
    /// Tool speed relative to the robot base (track and rotary included), reported only.
    pub tool_speed_base_mm_s: RateCheck,
    /// Tool angular speed relative to the part, against `motion.max_angular_velocity_deg_s`.
    pub angular_velocity_part_deg_s: RateCheck,
    /// Tool angular speed relative to the robot base, against the same limit.
    pub angular_velocity_base_deg_s: RateCheck,
    /// Track position, mm (null without a track; likewise its speed and acceleration).
    pub track_position_mm: Option<RangeCheck>,
    /// Track speed, mm/s.
    pub track_velocity_mm_s: Option<RateCheck>,
    /// Track acceleration, mm/s².
    pub track_acceleration_mm_s2: Option<RateCheck>,
    /// Rotary position, deg (null without a rotary; likewise its speed and acceleration).
    pub rotary_position_deg: Option<RangeCheck>,
    /// Rotary speed, deg/s.
    pub rotary_velocity_deg_s: Option<RateCheck>,
    /// Rotary acceleration, deg/s².
    pub rotary_acceleration_deg_s2: Option<RateCheck>,
    /// With `track.mode = "linked"`: the track's speed on scan ticks, mm/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_velocity_scan_mm_s: Option<RateCheck>,
    /// The track's acceleration on scan ticks, mm/s² (linked mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub track_acceleration_scan_mm_s2: Option<RateCheck>,
    /// With `rotary.mode = "linked"`: the rotary's speed on scan ticks, deg/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotary_velocity_scan_deg_s: Option<RateCheck>,
    /// The rotary's acceleration on scan ticks, deg/s² (linked mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotary_acceleration_scan_deg_s2: Option<RateCheck>,
    /// Largest angle between beam (tilt removed) and inward normal on scan ticks, deg.
    pub max_normal_error_deg: f64,
    /// Largest standoff error on scan ticks, mm.
    pub max_standoff_error_mm: f64,
    /// Largest jump of the tool between ticks, mm (a discontinuity would show here).
    pub max_tool_step_mm: f64,
    /// Every check above within its limit, and the robot's too.
    pub all_within: bool,
}

/// The whole summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ScanSummary {
    /// The layout's version ([`SCHEMA_VERSION`](crate::io::summary::SCHEMA_VERSION), as `lieplan plan`'s summary).
    pub schema_version: u32,
    /// PASS, ADJUSTED or FAIL and the binding constraint: the report's banner
    /// ([`ScanSummary::computed_verdict`] of the other fields).
    pub verdict: crate::io::verdict::Verdict,
    /// Lines (one per section).
    pub lines: usize,
    /// Rows of scan.csv (ticks 0..N).
    pub ticks: u64,
    /// Controller period T, s.
    pub period_s: f64,
    /// N·T, s.
    pub duration_s: f64,
    /// Ticks per phase (each tick counted once; tick 0 is an approach tick).
    pub phase_ticks: BTreeMap<String, u64>,
    /// Time per phase, s.
    pub phase_duration_s: BTreeMap<String, f64>,
    /// Sum of the lines' surface lengths, mm.
    pub surface_length_mm: f64,
    /// Sum of the lines' probe path lengths, mm.
    pub probe_path_length_mm: f64,
    /// Smallest coverage over the lines.
    pub min_coverage: f64,
    /// Probe settings: standoff (mm), tilt (deg), x axis mode, retract (mm).
    pub probe: ProbeSettings,
    /// The limits asked for.
    pub requested: BTreeMap<String, f64>,
    /// Lines slowed down for the angular speed limit.
    pub slowdowns: Vec<Slowdown>,
    /// The limit checks.
    pub checks: Checks,
    /// Per line.
    pub per_line: Vec<LineSummary>,
    /// Per move between lines.
    pub transitions: Vec<TransitionSummary>,
    /// The robot and its checks (null without a robot).
    pub robot: Option<RobotReport>,
    /// The C-scan grid (docs/cscan.md), with `[cscan]` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cscan: Option<crate::scan::cscan::summary::CscanSummary>,
    /// Everything the user should know.
    pub warnings: Vec<String>,
}

/// The probe's settings as `summary.json`'s `probe` lists them (its keys in this order,
/// alphabetical, as they have always been written).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ProbeSettings {
    /// The orientation mode: "surface-normal", the only one.
    pub orientation: &'static str,
    /// How far the probe backs off along the normal before and after a line, mm.
    pub retract_mm: f64,
    /// Water path along the beam, mm.
    pub standoff_mm: f64,
    /// Beam angle from the normal in the scan plane, deg.
    pub tilt_deg: f64,
    /// Heading of the tool x axis ("travel" or "line").
    pub x_axis: XAxis,
}
