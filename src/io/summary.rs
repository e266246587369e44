//! `summary.json`: what a run planned, measured and checked. Keys are stable (scripts read
//! them); maps are sorted so that the file is deterministic.

use std::collections::BTreeMap;

use nalgebra::Rotation3;
use serde::Serialize;

use crate::analysis::{Comparison, MethodSummary};
use crate::plan::Method;
use crate::robot::RobotReport;
use crate::so3;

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
    pub period_s: f64,
    pub max_velocity_mm_s: f64,
    pub max_acceleration_mm_s2: f64,
    /// The factor applied to the speed limit by auto_slow (1 when not slowed); the
    /// acceleration limit was scaled by its square.
    pub speed_scale: f64,
}

/// The fitted scan curve.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FitSummary {
    /// line | polynomial | spline | polyline.
    pub kind: crate::path::FitKind,
    /// Polynomial degree, or null.
    pub degree: Option<u32>,
    /// RMS distance of the measured points from the fit, mm.
    pub rms_mm: f64,
    /// Largest such distance, mm.
    pub max_mm: f64,
    /// Number of measured points (the same as `points_read`; kept for readers of schema 1).
    pub points: usize,
    /// Points read from the file (or given).
    pub points_read: usize,
    /// Points the fit used: a spline or polyline drops consecutive duplicates
    /// (`points_read - points_used` of them; a warning says so).
    pub points_used: usize,
    /// Length of the whole fitted curve over the points' range, mm.
    pub curve_length_mm: f64,
    /// Length of the scanned section, mm.
    pub length_mm: f64,
    /// X_0 and X_N, mm.
    pub start_mm: [f64; 3],
    pub end_mm: [f64; 3],
}

/// The whole `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// N: the plan has ticks k = 0..=N.
    pub n: u64,
    /// N0, ticks of acceleration (and of deceleration).
    pub n_accel: u64,
    /// Ticks of cruise.
    pub n_cruise: u64,
    pub period_s: f64,
    /// L, mm.
    pub length_mm: f64,
    pub duration_s: f64,
    /// The speed actually used, mm/s.
    pub velocity_mm_s: f64,
    /// The acceleration actually used, mm/s².
    pub acceleration_mm_s2: f64,
    pub requested: RequestedLimits,
    /// The method of the plan (of `trajectory.csv`).
    pub method: Method,
    /// The methods planned, in file order.
    pub methods_planned: Vec<Method>,
    pub start: PoseSummary,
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
