//! `summary.json`: what a run planned, measured and checked. Keys are stable (scripts read
//! them); maps are sorted so that the file is deterministic.

use std::collections::BTreeMap;

use nalgebra::Rotation3;
use serde::Serialize;

use crate::analysis::{Comparison, MethodSummary};
use crate::orientation::Method;
use crate::robot::RobotReport;
use crate::so3;

use super::verdict::{PlanFacts, Verdict};

/// The version of `summary.json`'s layout, its first key: a reader can tell which keys to
/// expect. Raised when a key is renamed or removed or its meaning changes; new keys may be
/// added within a version.
pub const SCHEMA_VERSION: u32 = 1;

/// A pose as the summary states it.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PoseSummary {
    /// ω = vee(log R), rad (eq. 12).
    pub rotation_vector: [f64; 3],
    /// K̂ = ω/θ (eq. 25); null for the identity.
    pub axis: Option<[f64; 3]>,
    /// θ = |ω|, rad (eq. 26).
    pub angle_rad: f64,
    /// R, row by row.
    pub matrix: [[f64; 3]; 3],
}

impl PoseSummary {
    /// The summary of R.
    pub fn of(r: &Rotation3<f64>) -> PoseSummary {
        let w = so3::log(r);
        let theta = w.norm();
        let m = r.matrix();
        PoseSummary {
            rotation_vector: [w.x, w.y, w.z],
            axis: (theta > 0.0).then(|| [w.x / theta, w.y / theta, w.z / theta]),
            angle_rad: theta,
            matrix: [
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ],
        }
    }
}

/// The limits asked for and, when `auto_slow` replanned, by how much they were scaled.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct RequestedLimits {
    /// Controller period T, s.
    pub period_s: f64,
    /// Speed limit, mm/s.
    pub max_velocity_mm_s: f64,
    /// Acceleration limit, mm/s².
    pub max_acceleration_mm_s2: f64,
    /// The s-curve's jerk limit, mm/s³ (absent for the trapezoid; scaled by speed_scale³).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_jerk_mm_s3: Option<f64>,
    /// The factor applied to the speed limit by auto_slow (1 when not slowed); the
    /// acceleration limit was scaled by its square.
    pub speed_scale: f64,
}

/// The s-curve's phases (the summary's `s_curve`, absent for the trapezoid): which of the
/// seven exist, their ticks and the jerk used.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SCurveSummary {
    /// Ticks of each of the four jerk phases (n_j ≥ 1).
    pub n_jerk: u64,
    /// Ticks of constant acceleration (and of constant deceleration); 0 on short paths.
    pub n_constant_acceleration: u64,
    /// The jerk used j' = a'/(n_j·T), mm/s³ (≤ the limit).
    pub jerk_mm_s3: f64,
    /// The phases that last at least one tick, in order, of: acceleration-rise,
    /// acceleration-hold, acceleration-fall, cruise, deceleration-rise, deceleration-hold,
    /// deceleration-fall.
    pub phases: Vec<&'static str>,
}

impl SCurveSummary {
    /// The s-curve of `profile`, or `None` for a trapezoid.
    pub fn of(profile: &crate::profile::Profile) -> Option<SCurveSummary> {
        let crate::profile::Shape::SCurve(c) = &profile.shape else {
            return None;
        };
        let hold = c.n_constant_acceleration(profile);
        let mut phases = vec!["acceleration-rise"];
        if hold > 0 {
            phases.push("acceleration-hold");
        }
        phases.push("acceleration-fall");
        if profile.n_cruise > 0 {
            phases.push("cruise");
        }
        phases.push("deceleration-rise");
        if hold > 0 {
            phases.push("deceleration-hold");
        }
        phases.push("deceleration-fall");
        Some(SCurveSummary {
            n_jerk: c.n_jerk,
            n_constant_acceleration: hold,
            jerk_mm_s3: c.jerk_mm_s3,
            phases,
        })
    }
}

/// A stretch of the path that a local profile slowed (the summary's `slowdown.stretches`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct StretchSummary {
    /// Start of the stretch, mm along the path (the probe's path on a scan line).
    pub from_mm: f64,
    /// End of the stretch, mm along the path.
    pub to_mm: f64,
    /// The lowest speed planned on it, mm/s (the cap × the quantisation's σ).
    pub speed_mm_s: f64,
    /// The constraint that sets it, written "angular-speed", "J1-speed" … "J6-speed",
    /// "J1-acceleration" …, "path-speed".
    pub binding: crate::profile::Binding,
}

/// How a local profile slowed a motion (the plan summary's `slowdown`, a scan slowdown's
/// `local`); present only when a local profile was planned (something was slowed with
/// `slowdown = "local"`), absent otherwise.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SlowdownSummary {
    /// "local".
    pub mode: &'static str,
    /// The stretches slowed, in path order.
    pub stretches: Vec<StretchSummary>,
    /// The continuous motion's duration, s; the plan lasts N·T, at most a tick longer.
    pub continuous_duration_s: f64,
    /// σ = continuous duration / (N·T) ≤ 1: the quantised motion runs this much slower.
    pub time_scale: f64,
}

impl SlowdownSummary {
    /// The local profile's slowdown, or `None` for a trapezoid or s-curve.
    pub fn of(profile: &crate::profile::Profile) -> Option<SlowdownSummary> {
        let crate::profile::Shape::Local(local) = &profile.shape else {
            return None;
        };
        let sigma = local.time_scale();
        Some(SlowdownSummary {
            mode: "local",
            stretches: local
                .stretches()
                .iter()
                .map(|s| StretchSummary {
                    from_mm: s.from_mm,
                    to_mm: s.to_mm,
                    speed_mm_s: s.speed_mm_s * sigma,
                    binding: s.binding,
                })
                .collect(),
            continuous_duration_s: local.continuous_duration_s(),
            time_scale: sigma,
        })
    }
}

/// The fitted scan curve.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FitSummary {
    /// How well the curve fits its points (its keys appear in `fit` itself).
    #[serde(flatten)]
    pub quality: FitQuality,
    /// Number of measured points (the same as `points_read`; kept for readers of schema 1).
    pub points: usize,
    /// Length of the whole fitted curve over the points' range, mm.
    pub curve_length_mm: f64,
    /// Length of the scanned section, mm.
    pub length_mm: f64,
    /// X_0, mm.
    pub start_mm: [f64; 3],
    /// X_N, mm.
    pub end_mm: [f64; 3],
}

/// How a curve fits the points it was fitted to: plan's `fit` and each scan line's `fit`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FitQuality {
    /// line | polynomial | smoothing-spline | spline | polyline.
    pub kind: crate::path::FitKind,
    /// Polynomial degree, or null.
    pub degree: Option<u32>,
    /// Whether the profile was fitted closed (`closed = true`: periodic, the closing chord from
    /// the last point to the first, the path once round).
    pub closed: bool,
    /// RMS distance of the points used from the fit, mm (0 for the kinds through every point).
    pub rms_mm: f64,
    /// Largest such distance, mm.
    pub max_mm: f64,
    /// Points read from the file (or given).
    pub points_read: usize,
    /// Points the fit used: `points_read` less consecutive duplicates (dropped by a spline,
    /// smoothing spline or polyline) and less the points rejected; a warning says how many.
    pub points_used: usize,
    /// Points rejected as outliers (polynomial, smoothing spline).
    pub points_rejected: usize,
    /// File lines (1-based) of the first [`LINES_LISTED`] rejected points.
    pub rejected_lines: Vec<usize>,
    /// Points a fit through every point (spline, polyline) kept although they look like
    /// spikes; a warning names them.
    pub points_suspect: usize,
    /// File lines of the first [`LINES_LISTED`] of them.
    pub suspect_lines: Vec<usize>,
    /// The outlier test: threshold (robust standard deviations), σ̂ (mm), convergence; null
    /// with `outlier_threshold = "off"` and for a line.
    pub outliers: Option<OutlierSummary>,
    /// The smoothing of a smoothing spline, or null.
    pub smoothing: Option<crate::path::SmoothingReport>,
}

/// Rejected and suspect points are listed by file line up to this many.
pub const LINES_LISTED: usize = 10;

/// The outlier test of a fit (the summary's `fit.outliers`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutlierSummary {
    /// In robust standard deviations.
    pub threshold: f64,
    /// σ̂ = 1.4826 · median residual, mm.
    pub robust_sigma_mm: f64,
    /// Whether the rejection's iteration stopped changing (always true for spline, polyline).
    pub converged: bool,
}

/// The file lines of a fit's rejected and suspect points (the first [`LINES_LISTED`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OutlierLines {
    /// File lines of the points rejected (1-based).
    pub rejected: Vec<usize>,
    /// File lines of the points flagged suspect but kept (1-based).
    pub suspect: Vec<usize>,
}

impl OutlierLines {
    /// `lines[i]` is the file line of point i.
    pub fn of(rejection: &crate::path::Rejection, lines: &[usize]) -> OutlierLines {
        let map = |v: &[usize]| -> Vec<usize> {
            v.iter()
                .take(LINES_LISTED)
                .map(|&i| lines.get(i).copied().unwrap_or(i + 1))
                .collect()
        };
        OutlierLines {
            rejected: map(&rejection.rejected),
            suspect: map(&rejection.suspects),
        }
    }
}

impl FitSummary {
    /// The summary of a fit: its report, the lines of its outliers, the curve's and the
    /// section's lengths (mm) and the section's ends X_0, X_N (mm).
    pub fn new(
        report: &crate::path::FitReport,
        lines: OutlierLines,
        curve_length_mm: f64,
        length_mm: f64,
        start_mm: [f64; 3],
        end_mm: [f64; 3],
    ) -> FitSummary {
        FitSummary {
            quality: FitQuality::new(report, lines),
            points: report.points,
            curve_length_mm,
            length_mm,
            start_mm,
            end_mm,
        }
    }
}

impl FitQuality {
    /// The quality of a fit: its report and the file lines of its outliers.
    pub fn new(report: &crate::path::FitReport, lines: OutlierLines) -> FitQuality {
        FitQuality {
            kind: report.kind,
            degree: report.degree,
            closed: report.closed,
            rms_mm: report.rms_mm,
            max_mm: report.max_mm,
            points_read: report.points,
            points_used: report.points_used,
            points_rejected: report.points_rejected,
            rejected_lines: lines.rejected,
            points_suspect: report.points_suspect,
            suspect_lines: lines.suspect,
            outliers: match (report.outlier_threshold, report.robust_sigma_mm) {
                (Some(threshold), Some(robust_sigma_mm)) => Some(OutlierSummary {
                    threshold,
                    robust_sigma_mm,
                    converged: report.outliers_converged,
                }),
                _ => None,
            },
            smoothing: report.smoothing.clone(),
        }
    }

    /// What a reader should know about the fit of `source` (the point file): duplicates
    /// dropped, outliers rejected, spikes kept, an iteration that did not settle.
    pub fn warnings(&self, source: &str) -> Vec<String> {
        let mut w = Vec::new();
        let lines = |v: &[usize], total: usize| {
            let list: Vec<String> = v.iter().map(ToString::to_string).collect();
            let more = if total > v.len() { ", …" } else { "" };
            let word = if total == 1 { "line" } else { "lines" };
            format!("{word} {}{more}", list.join(", "))
        };
        let duplicates = self
            .points_read
            .saturating_sub(self.points_used + self.points_rejected);
        if duplicates > 0 {
            w.push(format!(
                "{duplicates} of the {} points were dropped before the {} fit: each repeats the point before it (fit.points_used = {})",
                self.points_read, self.kind, self.points_used
            ));
        }
        if let (n @ 1.., Some(o)) = (self.points_rejected, &self.outliers) {
            w.push(format!(
                "{source}: {n} of the {} points rejected as outliers, more than {} robust standard deviations ({:.3e} mm) from the {} fit ({}; fit.points_rejected)",
                self.points_read,
                o.threshold,
                o.robust_sigma_mm,
                self.kind,
                lines(&self.rejected_lines, n)
            ));
        }
        if let (n @ 1.., Some(o)) = (self.points_suspect, &self.outliers) {
            w.push(format!(
                "{source}: {n} point(s) look like spikes, more than {} robust standard deviations ({:.3e} mm) from the curve through their neighbours ({}), and the {} passes through every point: fit = \"smoothing-spline\" rejects them, outlier_threshold = \"off\" silences this",
                o.threshold,
                o.robust_sigma_mm,
                lines(&self.suspect_lines, n),
                self.kind
            ));
        }
        if matches!(&self.smoothing, Some(m) if m.lambda_at_limit) {
            w.push(format!(
                "{source}: the smoothing reached the top of the λ range searched ({:.3e} mm³): the points scatter less about a smooth curve than {} asks for (fit.smoothing.lambda_at_limit)",
                self.smoothing.as_ref().map_or(0.0, |m| m.lambda_mm3),
                match self.smoothing.as_ref().and_then(|m| m.noise_mm) {
                    Some(n) => format!("noise_mm = {n}"),
                    None => "cross-validation".to_string(),
                }
            ));
        }
        if matches!(&self.outliers, Some(o) if !o.converged) {
            w.push(format!(
                "{source}: the outlier rejection did not settle in {} rounds: the points kept still changed (fit.outliers.converged = false)",
                crate::path::outliers::MAX_ROUNDS
            ));
        }
        w
    }
}

/// The whole `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// PASS, ADJUSTED or FAIL and the binding constraint: the report's banner
    /// ([`Summary::computed_verdict`] of the other fields).
    pub verdict: Verdict,
    /// N: the plan has ticks k = 0..=N.
    pub n: u64,
    /// N0, ticks of acceleration (and of deceleration).
    pub n_accel: u64,
    /// Ticks of cruise.
    pub n_cruise: u64,
    /// Controller period T, s.
    pub period_s: f64,
    /// L, mm.
    pub length_mm: f64,
    /// Duration N·T, s.
    pub duration_s: f64,
    /// The speed actually used, mm/s.
    pub velocity_mm_s: f64,
    /// The acceleration actually used, mm/s² (the s-curve's peak).
    pub acceleration_mm_s2: f64,
    /// With `motion.profile = "s-curve"`: its phases and jerk (absent for the trapezoid).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub s_curve: Option<SCurveSummary>,
    /// With auto_slow and `slowdown = "local"`: the stretches slowed (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slowdown: Option<SlowdownSummary>,
    /// The limits asked for, and how far auto_slow scaled them.
    pub requested: RequestedLimits,
    /// The method of the plan (of `trajectory.csv`).
    pub method: Method,
    /// The methods planned, in file order.
    pub methods_planned: Vec<Method>,
    /// The start pose A_0.
    pub start: PoseSummary,
    /// The end pose A_N.
    pub end: PoseSummary,
    /// d(A_0, A_N), rad (eq. 15).
    pub geodesic_distance_rad: f64,
    /// max_k |K̂_k · n| of the plan's method (section 3.3.1); null if ω_0 ∥ ω_N.
    pub coplanarity_residual: Option<f64>,
    /// Σ_k d(A_{k−1}, A_k) per method, rad.
    pub rotation_travelled_rad: BTreeMap<String, f64>,
    /// Each rival against the plan's method.
    pub comparison: BTreeMap<String, Comparison>,
    /// The full analysis of each method.
    pub analysis: Vec<MethodSummary>,
    /// The fitted curve (plans from points).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit: Option<FitSummary>,
    /// The robot checks, when a robot is configured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotReport>,
    /// Every warning printed.
    pub warnings: Vec<String>,
}

impl Summary {
    /// The verdict the other fields give: what [`Summary::verdict`] holds as planned, computed
    /// again (after a field was changed, say).
    pub fn computed_verdict(&self) -> Verdict {
        Verdict::of_plan(&PlanFacts {
            robot: self.robot.as_ref(),
            period_s: self.period_s,
            velocity_mm_s: self.velocity_mm_s,
            acceleration_mm_s2: self.acceleration_mm_s2,
            max_velocity_mm_s: self.requested.max_velocity_mm_s,
            max_acceleration_mm_s2: self.requested.max_acceleration_mm_s2,
            speed_scale: self.requested.speed_scale,
        })
    }
}
