//! Why a curve, a section or a placement was refused.

/// Why a curve, a section or a placement was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PathError {
    /// Fewer points, or fewer distinct points, than the curve needs.
    #[error(
        "a {kind} needs at least {needed} distinct points, got {got} point(s) of which {distinct} distinct"
    )]
    TooFewPoints {
        /// The curve asked for, e.g. "degree-2 polynomial", "spline".
        kind: String,
        /// Distinct points needed.
        needed: usize,
        /// Points given.
        got: usize,
        /// Distinct points among them (for spline and polyline: after dropping consecutive
        /// duplicates).
        distinct: usize,
    },
    /// The points' coordinates along the fit axis do not spread enough to determine the
    /// polynomial.
    #[error(
        "points do not spread along the fit axis ({}, {}, {}): {distinct_u} distinct position(s) over a range of {range_mm} mm, a degree-{degree} polynomial needs {needed}",
        crate::profile::number(axis[0]), crate::profile::number(axis[1]), crate::profile::number(axis[2])
    )]
    NotSpreadAlongAxis {
        /// Unit fit axis.
        axis: [f64; 3],
        /// Requested degree.
        degree: u32,
        /// Distinct positions needed (degree + 1).
        needed: usize,
        /// Distinct positions found (counted up to `needed`).
        distinct_u: usize,
        /// max u − min u, mm.
        range_mm: f64,
    },
    /// The positions along the axis are distinct but so clustered that the fit is unreliable.
    #[error(
        "the degree-{degree} fit is ill-conditioned (condition number {condition:e}): the points' positions along the axis cluster too tightly; lower the degree or spread the points"
    )]
    IllConditioned {
        /// Requested degree.
        degree: u32,
        /// Ratio of the largest to the smallest singular value of the scaled design matrix.
        condition: f64,
    },
    /// Polynomial degree outside 1..=5.
    #[error("polynomial degree {0} is out of range: it must be 1 to 5")]
    DegreeOutOfRange(u32),
    /// A NaN or infinite input (or a result that overflowed).
    #[error("{what} is not finite")]
    NonFinite {
        /// What was not finite, with its value.
        what: String,
    },
    /// A fit axis that is zero.
    #[error("the fit axis ({}, {}, {}) has no direction: give a non-zero vector", crate::profile::number(.0[0]), crate::profile::number(.0[1]), crate::profile::number(.0[2]))]
    InvalidAxis([f64; 3]),
    /// A line whose ends coincide, or a section whose start and end map to the same curve point.
    #[error(
        "zero-length path: start and end are the same point ({}, {}, {}) mm",
        at_mm[0], at_mm[1], at_mm[2]
    )]
    ZeroLength {
        /// Where, mm.
        at_mm: [f64; 3],
    },
    /// An arc length outside [0, length] asked of a cursor.
    #[error("arc length {s_mm} mm is outside the section [0, {length_mm}] mm")]
    ArcOutOfRange {
        /// Requested arc length, mm.
        s_mm: f64,
        /// The section's length, mm.
        length_mm: f64,
    },
    /// An arc length smaller than the previous one asked of a cursor.
    #[error(
        "arc lengths asked of a cursor must not decrease: {requested_mm} mm after {previous_mm} mm"
    )]
    ArcDecreasing {
        /// Previous request, mm.
        previous_mm: f64,
        /// This request, mm.
        requested_mm: f64,
    },
    /// The spline's linear system could not be solved (should not happen for distinct points).
    #[error("the {what} system is singular")]
    SingularSystem {
        /// Which system.
        what: &'static str,
    },
    /// The points all lie within [`MIN_LENGTH_MM`](super::MIN_LENGTH_MM) of each other: no curve to fit.
    #[error(
        "the points span only {extent_mm:e} mm (their largest coordinate range), below the {min_mm:e} mm any path needs: they are one place, not a section"
    )]
    PointsTooClose {
        /// The largest coordinate range of the points, mm.
        extent_mm: f64,
        /// [`MIN_LENGTH_MM`](super::MIN_LENGTH_MM).
        min_mm: f64,
    },
    /// More points lie beyond the outlier threshold than `max_rejected_fraction` allows.
    #[error(
        "{rejected} of {points} points lie more than {} robust standard deviations ({sigma_mm:.3e} mm) from the fit, more than max_rejected_fraction = {} allows: {}",
        crate::profile::number(*.threshold),
        crate::profile::number(*.max_rejected_fraction),
        if rejected == points {
            "no point is left, so the threshold lies below even the median residual: give a threshold of a few robust standard deviations (6 by default)"
        } else {
            "the fit does not describe these points (another fit kind or degree?), or the noise is not what the threshold assumes"
        }
    )]
    TooManyOutliers {
        /// Points beyond the threshold.
        rejected: usize,
        /// Points given.
        points: usize,
        /// In robust standard deviations.
        threshold: f64,
        /// σ̂, mm.
        sigma_mm: f64,
        /// The limit, a fraction of `points`.
        max_rejected_fraction: f64,
    },
    /// The points the outlier rejection keeps are too few for the fit (`outlier_threshold`
    /// far below the points' residuals, or a first fit that leaves most points out).
    #[error(
        "outlier rejection at {} robust standard deviations keeps {kept} of the {points} points, too few for the fit ({fit_error}): give a threshold of a few robust standard deviations (6 by default)",
        crate::profile::number(*.threshold)
    )]
    TooFewKept {
        /// Points kept.
        kept: usize,
        /// Points given.
        points: usize,
        /// In robust standard deviations.
        threshold: f64,
        /// The fit's refusal of the points kept.
        fit_error: Box<PathError>,
    },
    /// Newton's method did not reach the requested arc length (should not happen for a curve
    /// built by this module).
    #[error(
        "placing the point at arc length {s_mm} mm did not converge (residual {residual_mm} mm)"
    )]
    NoConvergence {
        /// Requested arc length, mm.
        s_mm: f64,
        /// |arc − s| at the last iterate, mm.
        residual_mm: f64,
    },
}

/// The λ (mm³) a fit's failure is due to, when `spec` asks for a smoothing spline of this λ
/// and its system is singular: a λ so large for the points that their residuals are lost
/// beside the bending penalty in floating point (`smoothing = 1e308`). The caller names its
/// key (`path.smoothing`, `sections.smoothing`) rather than the points file.
pub fn too_smooth(e: &PathError, spec: &super::FitSpec) -> Option<f64> {
    match (e, spec) {
        (
            PathError::SingularSystem { .. },
            super::FitSpec::SmoothingSpline {
                smoothing: super::Smoothing::Lambda(lambda),
                ..
            },
        ) => Some(*lambda),
        _ => None,
    }
}

/// The message for [`too_smooth`]: the λ, why it fails, what to do.
pub fn too_smooth_message(lambda: f64, e: &PathError) -> String {
    format!(
        "{lambda:e} mm³ is too large for these points: {e} (λ weighs the curve's bending against its residuals, and at this λ the residuals are lost in round-off beside the bending): give a smaller λ, noise_mm or \"auto\""
    )
}

/// The outlier threshold a fit's failure is due to: the points it keeps are too few for the
/// fit ([`PathError::TooFewKept`]), or it rejects every point (possible only for a threshold
/// below the median residual, under 1/1.4826 robust standard deviations). The caller names
/// its key (`path.outlier_threshold`, `sections.outlier_threshold`) rather than the points.
pub fn threshold_at_fault(e: &PathError) -> Option<f64> {
    match e {
        PathError::TooFewKept { threshold, .. } => Some(*threshold),
        PathError::TooManyOutliers {
            rejected,
            points,
            threshold,
            ..
        } if rejected == points => Some(*threshold),
        _ => None,
    }
}

/// Whether a fit's failure is the outlier rejection's refusal of more points than
/// `max_rejected_fraction` allows while some are kept ([`PathError::TooManyOutliers`], not
/// [`threshold_at_fault`]): either a higher threshold or a larger fraction lets the points
/// pass, so the caller names both keys (`path.outlier_threshold, path.max_rejected_fraction`
/// or the `sections.` ones) rather than the points.
pub fn rejection_at_fault(e: &PathError) -> bool {
    matches!(e, PathError::TooManyOutliers { .. }) && threshold_at_fault(e).is_none()
}
