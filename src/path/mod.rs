//! Scan curves X(u) with exact arc length, and the placement of the detected points on them.
//!
//! The paper (Section 3.2.1) places the detected points P_0 … P_N on the section curve so that
//! the arc between P_{k-1} and P_k is s_k of eq. (19): X_k is the point whose arc length from
//! X_0 *along the curve* is S_k = s_1 + … + s_k (the numerators of eq. (21)). The paper
//! approximates each arc by its chord; lieplan does not: arc lengths are integrated by adaptive
//! Gauss-Legendre quadrature of the speed |X'(u)| (`quadrature.rs`), piece by piece on splines,
//! and positions are found by safeguarded Newton iteration on u ([`ArcCursor`]), so that
//! |arc(X_0, X_k) − S_k| < 1e-9 mm.
//!
//! Four kinds of curve, one file each, named as the kind:
//! - [`line`](fn@line) (`line.rs`): from one point to another; u is the arc length.
//! - [`fit_polynomial`] (`polynomial.rs`): a least-squares X(u) = Σ c_j u^j of degree 1 to 5,
//!   u the coordinate along an axis (the paper fits a quadratic; its Fig. 4 a cubic).
//! - [`fit_spline`] (`spline.rs`): a C² not-a-knot cubic spline through the points, chord-length
//!   parametrised, for sections that are no graph of a function (a leading edge).
//! - [`polyline`](fn@polyline) (`polyline.rs`): straight segments; u is the arc length.
//! - [`SmoothingSpline`] (`smoothing_spline.rs`, on the Reinsch solver of `smoothing.rs`): a
//!   C² cubic smoothing spline for measured (noisy) points, chord-length parametrised, λ
//!   chosen by generalised cross-validation or by the laser's noise.
//!
//! Splines, smoothing splines and polylines can be closed (`closed.rs`; the periodic Reinsch
//! system in `periodic.rs`): a profile measured all round, the closing chord joining the last
//! point to the first, periodic and C² across that seam; the domain [0, P] runs once round.
//!
//! [`fit_points`] (`fit.rs`) fits a point file as a [`FitSpec`] says, with the robust
//! rejection of spikes (`outliers.rs`) for the fits that do not pass through every point.
//!
//! Units: every length and coordinate is in mm; the parameter u is in mm too (chord or arc
//! length, or the coordinate along the fit axis).
//!
//! ```
//! use lieplan::path::{fit_polynomial, Section};
//! use nalgebra::Vector3;
//! // y = 0.01 x² sampled every 0.5 mm, as the paper's laser did.
//! let pts: Vec<_> = (0..=200).map(|i| {
//!     let x = -50.0 + 0.5 * f64::from(i);
//!     Vector3::new(x, 0.01 * x * x, 0.0)
//! }).collect();
//! let curve = fit_polynomial(&pts, 2, Some(Vector3::x())).unwrap();
//! let section = Section::new(curve, None, None, Some(pts[0])).unwrap();
//! let mut cursor = section.cursor();
//! let half = cursor.at(0.5 * section.length_mm).unwrap();
//! assert!(half.position.x.abs() < 1e-9); // the parabola is symmetric about x = 0
//! ```

mod closed;
mod cursor;
mod fit;
mod line;
mod nearest;
pub mod outliers;
mod periodic;
mod polyline;
mod polynomial;
pub(crate) mod quadrature;
pub mod smoothing;
pub mod smoothing_spline;
mod spline;

pub use cursor::{ArcCursor, Placed};
pub use fit::{fit_points, FitSpec, Fitted};
pub use line::Line;
pub use outliers::{OutlierRule, Rejection};
pub use polyline::Polyline;
pub use polynomial::PolynomialFit;
pub use smoothing::Smoothing;
pub use smoothing_spline::{Ends, SmoothingSpline};
pub use spline::CubicSpline;

use nalgebra::Vector3;

/// A section shorter than this (mm) is refused as zero-length: far below any scan, far above
/// the round-off of coordinates of a few metres (~1e-13 mm).
pub const MIN_LENGTH_MM: f64 = 1e-9;

/// Consecutive points closer than this (mm) are one point for [`fit_spline`] and
/// [`polyline`](fn@polyline): a segment that short carries no shape and would make the spline's
/// system nearly singular.
pub const DUPLICATE_MM: f64 = 1e-9;

/// Slack (mm) allowed on arc lengths asked of an [`ArcCursor`]: S_N summed by the caller may
/// overshoot the section's length by round-off. Within it a request is clamped, beyond it refused.
pub const ARC_SLACK_MM: f64 = 1e-9;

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
        axis[0], axis[1], axis[2]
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
    #[error("the fit axis ({}, {}, {}) has no direction: give a non-zero vector", .0[0], .0[1], .0[2])]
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
    /// The points all lie within [`MIN_LENGTH_MM`] of each other: no curve to fit.
    #[error(
        "the points span only {extent_mm:e} mm (their largest coordinate range), below the {min_mm:e} mm any path needs: they are one place, not a section"
    )]
    PointsTooClose {
        /// The largest coordinate range of the points, mm.
        extent_mm: f64,
        /// [`MIN_LENGTH_MM`].
        min_mm: f64,
    },
    /// More points lie beyond the outlier threshold than `max_rejected_fraction` allows.
    #[error(
        "{rejected} of {points} points lie more than {threshold} robust standard deviations ({sigma_mm:.3e} mm) from the fit, more than max_rejected_fraction = {max_rejected_fraction} allows: the fit does not describe these points (another fit kind or degree?), or the noise is not what the threshold assumes"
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

/// A scan curve X(u), u in mm over [`Curve::domain`].
#[derive(Debug, Clone)]
// A plan holds one curve: its size does not matter, and boxing the polynomial would put the
// coefficients that every tick reads behind a pointer.
#[allow(clippy::large_enum_variant)]
pub enum Curve {
    /// A straight segment, u = arc length from its start.
    Line(Line),
    /// A least-squares polynomial, u = coordinate along the fit axis.
    Polynomial(PolynomialFit),
    /// A C² cubic spline through the points, u = chord length.
    Spline(CubicSpline),
    /// Straight segments through the points, u = arc length.
    Polyline(Polyline),
    /// A C² cubic smoothing spline, u = chord length of the points fitted.
    SmoothingSpline(SmoothingSpline),
}

/// What kind of curve a path is: as `path.fit` and `sections.fit` name it, and as
/// `summary.json`'s `fit.kind` prints it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitKind {
    /// A straight line from `path.line` (not a fit).
    Line,
    /// The least-squares polynomial of `path.degree` along an axis.
    Polynomial,
    /// The interpolating C² cubic spline.
    Spline,
    /// The polyline through the points.
    Polyline,
    /// The cubic smoothing spline (`"smoothing-spline"`).
    SmoothingSpline,
}

impl FitKind {
    /// The kinds a point file can be fitted with, as configs name them.
    pub const OF_POINTS: [FitKind; 4] = [
        FitKind::Polynomial,
        FitKind::SmoothingSpline,
        FitKind::Spline,
        FitKind::Polyline,
    ];

    /// The name in configs and in `summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            FitKind::Line => "line",
            FitKind::Polynomial => "polynomial",
            FitKind::Spline => "spline",
            FitKind::Polyline => "polyline",
            FitKind::SmoothingSpline => "smoothing-spline",
        }
    }

    /// The point fit called `name`, if there is one (`line` is not a fit of points).
    pub fn of_points(name: &str) -> Option<FitKind> {
        FitKind::OF_POINTS.into_iter().find(|k| k.name() == name)
    }
}

impl std::fmt::Display for FitKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How well a curve represents the points it was built from (for the summary's `fit` entry).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FitReport {
    /// The kind of curve.
    pub kind: FitKind,
    /// Polynomial degree; `None` for other kinds.
    pub degree: Option<u32>,
    /// A closed (periodic) profile ([`Curve::is_closed`]).
    pub closed: bool,
    /// Root-mean-square distance between each point and its fitted point X(u_i), mm.
    /// Zero for the interpolating kinds (line, spline, polyline).
    pub rms_mm: f64,
    /// Largest such distance, mm.
    pub max_mm: f64,
    /// Points the curve was built from (2 for a line).
    pub points: usize,
    /// Points it was built from: for a spline, a smoothing spline or a polyline the points
    /// less consecutive duplicates (dropped, since a curve cannot pass twice through one place
    /// in a row); less the outliers rejected for a polynomial and a smoothing spline.
    pub points_used: usize,
    /// Points rejected as outliers (`outliers.rs`).
    pub points_rejected: usize,
    /// Points a fit through every point (spline, polyline) kept although they look like spikes.
    pub points_suspect: usize,
    /// The robust noise estimate σ̂ the outliers were judged by, mm; `None` without rejection.
    pub robust_sigma_mm: Option<f64>,
    /// The rejection threshold in robust standard deviations; `None` without rejection.
    pub outlier_threshold: Option<f64>,
    /// Whether the rejection's iteration converged (true without rejection).
    pub outliers_converged: bool,
    /// The smoothing of a smoothing spline.
    pub smoothing: Option<SmoothingReport>,
}

/// How a smoothing spline was smoothed (the summary's `fit.smoothing`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SmoothingReport {
    /// "gcv" (generalised cross-validation), "noise" (the residual rms set to `noise_mm`) or
    /// "lambda" (given).
    pub criterion: &'static str,
    /// The noise asked for, mm (criterion "noise").
    pub noise_mm: Option<f64>,
    /// λ, mm³: Σ|p_i − X(t_i)|² + λ∫|X''|² dt is minimised.
    pub lambda_mm3: f64,
    /// tr A(λ), from the points used (interpolation) down to 2 (a straight line).
    pub effective_dof: f64,
    /// λ stopped at the top of the range searched: the criterion asked for more smoothing (a
    /// warning says so).
    pub lambda_at_limit: bool,
}

impl Curve {
    /// Whether the curve is a closed profile (`closed = true`, `closed.rs`): a spline,
    /// smoothing spline or polyline whose domain [0, P] runs once round, X(P) = X(0) the first
    /// point, and which continues round outside the domain.
    pub fn is_closed(&self) -> bool {
        match self {
            Curve::Line(_) | Curve::Polynomial(_) => false,
            Curve::Spline(s) => s.is_closed(),
            Curve::SmoothingSpline(s) => s.spline().is_closed(),
            Curve::Polyline(p) => p.is_closed(),
        }
    }

    /// The kind of curve.
    pub fn kind(&self) -> FitKind {
        match self {
            Curve::Line(_) => FitKind::Line,
            Curve::Polynomial(_) => FitKind::Polynomial,
            Curve::Spline(_) => FitKind::Spline,
            Curve::Polyline(_) => FitKind::Polyline,
            Curve::SmoothingSpline(_) => FitKind::SmoothingSpline,
        }
    }

    /// Residuals and size of the fit; see [`FitReport`] (nothing rejected: [`Fitted::report`]
    /// adds the rejection).
    pub fn fit_report(&self) -> FitReport {
        let plain = |degree, rms_mm, max_mm, points, points_used| FitReport {
            kind: self.kind(),
            degree,
            closed: self.is_closed(),
            rms_mm,
            max_mm,
            points,
            points_used,
            points_rejected: 0,
            points_suspect: 0,
            robust_sigma_mm: None,
            outlier_threshold: None,
            outliers_converged: true,
            smoothing: None,
        };
        match self {
            Curve::SmoothingSpline(s) => FitReport {
                smoothing: Some(SmoothingReport {
                    criterion: s.rule().name(),
                    noise_mm: match s.rule() {
                        Smoothing::Noise { rms_mm } => Some(rms_mm),
                        _ => None,
                    },
                    lambda_mm3: s.lambda_mm3(),
                    effective_dof: s.effective_dof(),
                    lambda_at_limit: s.at_limit(),
                }),
                ..plain(
                    None,
                    s.rms_mm(),
                    s.max_mm(),
                    s.spline().input_points(),
                    s.spline().used_points(),
                )
            },
            Curve::Line(_) => plain(None, 0.0, 0.0, 2, 2),
            Curve::Polynomial(p) => plain(
                Some(p.degree()),
                p.rms_mm(),
                p.max_mm(),
                p.points(),
                p.points(),
            ),
            Curve::Spline(s) => plain(None, 0.0, 0.0, s.input_points(), s.used_points()),
            Curve::Polyline(p) => plain(None, 0.0, 0.0, p.input_points(), p.used_points()),
        }
    }

    /// The knots strictly between `u_a` and `u_b` (either order), increasing: where a spline's
    /// pieces meet and its third derivative jumps (none for the other kinds, which are smooth
    /// or, for a polyline, are cut at their vertices by their own code). Tables over u that
    /// assume smoothness place their nodes there.
    pub fn knots_between(&self, u_a: f64, u_b: f64) -> &[f64] {
        let (lo, hi) = if u_a <= u_b { (u_a, u_b) } else { (u_b, u_a) };
        let knots = match self {
            Curve::Spline(s) => s.knots(),
            Curve::SmoothingSpline(s) => s.spline().knots(),
            _ => return &[],
        };
        let from = knots.partition_point(|&k| k <= lo);
        let to = knots.partition_point(|&k| k < hi);
        &knots[from..to.max(from)]
    }

    /// Parameter range [u_min, u_max], mm: [0, length] for a line and a polyline, [0, total
    /// chord] for a spline (closed: the closing chord included), [min u_i, max u_i] for a
    /// polynomial.
    pub fn domain(&self) -> (f64, f64) {
        match self {
            Curve::Line(l) => (0.0, l.length_mm()),
            Curve::Polynomial(p) => p.domain(),
            Curve::Spline(s) => s.domain(),
            Curve::SmoothingSpline(s) => s.spline().domain(),
            Curve::Polyline(p) => p.domain(),
        }
    }

    /// The point X(u), mm. Outside the domain, the end pieces are extended (a polynomial is
    /// simply evaluated; a closed curve continues round).
    pub fn point(&self, u: f64) -> Vector3<f64> {
        match self {
            Curve::Line(l) => l.point(u),
            Curve::Polynomial(p) => p.point(u),
            Curve::Spline(s) => s.point(u),
            Curve::SmoothingSpline(s) => s.spline().point(u),
            Curve::Polyline(p) => p.point(u),
        }
    }

    /// dX/du (dimensionless). For a polyline at a vertex, the segment that starts there.
    pub fn derivative(&self, u: f64) -> Vector3<f64> {
        match self {
            Curve::Line(l) => l.direction(),
            Curve::Polynomial(p) => p.derivative(u),
            Curve::Spline(s) => s.derivative(u),
            Curve::SmoothingSpline(s) => s.spline().derivative(u),
            Curve::Polyline(p) => p.derivative(u),
        }
    }

    /// d²X/du² (1/mm); zero for a line and a polyline.
    pub fn second_derivative(&self, u: f64) -> Vector3<f64> {
        match self {
            Curve::Line(_) | Curve::Polyline(_) => Vector3::zeros(),
            Curve::Polynomial(p) => p.second_derivative(u),
            Curve::Spline(s) => s.second_derivative(u),
            Curve::SmoothingSpline(s) => s.spline().second_derivative(u),
        }
    }

    /// Signed arc length from u_a to u_b, mm: ∫ |X'(u)| du, negative if u_b < u_a.
    ///
    /// Exact for lines and polylines; for polynomials and splines, adaptive Gauss-Legendre
    /// quadrature split at the spline's knots, accurate to ~1e-13 relative.
    pub fn arc_length(&self, u_a: f64, u_b: f64) -> f64 {
        match self {
            Curve::Line(_) | Curve::Polyline(_) => u_b - u_a,
            Curve::Polynomial(p) => arc_between(p, u_a, u_b, &mut 0),
            Curve::Spline(s) => {
                let mut hint = s.locate(u_a, 0);
                arc_between(s, u_a, u_b, &mut hint)
            }
            Curve::SmoothingSpline(s) => {
                let s = s.spline();
                let mut hint = s.locate(u_a, 0);
                arc_between(s, u_a, u_b, &mut hint)
            }
        }
    }

    /// Length of the whole curve over its domain, mm.
    pub fn length_mm(&self) -> f64 {
        let (a, b) = self.domain();
        self.arc_length(a, b)
    }

    /// The parameter of the curve point nearest `p` over the whole domain (a global search:
    /// dense samples, then safeguarded Newton on (X − p)·X' = 0 around each local minimum).
    /// Ties go to the smaller u. A non-finite `p` returns the domain's start.
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return self.domain().0;
        }
        match self {
            Curve::Line(l) => l.closest_parameter(p),
            Curve::Polynomial(f) => f.closest_parameter(p),
            Curve::Spline(s) => s.closest_parameter(p),
            Curve::SmoothingSpline(s) => s.spline().closest_parameter(p),
            Curve::Polyline(l) => l.closest_parameter(p),
        }
    }
}

/// The scanned part of a curve: from `u_start` (X_0) to `u_end` (X_N), in either direction.
#[derive(Debug, Clone)]
pub struct Section {
    /// The whole curve.
    pub curve: Curve,
    /// Parameter of X_0.
    pub u_start: f64,
    /// Parameter of X_N (may be below `u_start`: the scan then runs towards smaller u).
    pub u_end: f64,
    /// Arc length from X_0 to X_N, mm (> 0).
    pub length_mm: f64,
}

impl Section {
    /// The section of `curve` to scan.
    ///
    /// `start_mm` / `end_mm`: optional user points; the curve points nearest them (over the
    /// whole domain, [`Curve::closest_parameter`]) become X_0 and X_N, and the scan runs from
    /// the first to the second. Without them, the ends of the domain are used, starting at the
    /// end nearer `first_point` (the point file's first point; the domain's start if `None`).
    /// When only one of the two is given, the other is that default end, or the opposite end
    /// of the domain if the default would leave nothing to scan.
    ///
    /// On a closed curve ([`Curve::is_closed`]) both ends of the domain are the first point:
    /// without `start_mm` / `end_mm` the section runs once round, its length the perimeter;
    /// with them, it runs between their nearest points without crossing the seam (the first
    /// point).
    ///
    /// Refuses non-finite points and a section shorter than [`MIN_LENGTH_MM`].
    pub fn new(
        curve: Curve,
        start_mm: Option<Vector3<f64>>,
        end_mm: Option<Vector3<f64>>,
        first_point: Option<Vector3<f64>>,
    ) -> Result<Section, PathError> {
        check_finite_opt("start_mm", start_mm.as_ref())?;
        check_finite_opt("end_mm", end_mm.as_ref())?;
        check_finite_opt("the first point", first_point.as_ref())?;
        let (d0, d1) = curve.domain();
        let (default_start, default_end) = match first_point {
            Some(p) if (curve.point(d1) - p).norm() < (curve.point(d0) - p).norm() => (d1, d0),
            _ => (d0, d1),
        };
        let far = |u: f64, preferred: f64| {
            if curve.arc_length(u, preferred).abs() >= MIN_LENGTH_MM {
                preferred
            } else if preferred == d0 {
                d1
            } else {
                d0
            }
        };
        let (u_start, u_end) = match (start_mm, end_mm) {
            (None, None) => (default_start, default_end),
            (Some(s), None) => {
                let us = curve.closest_parameter(&s);
                (us, far(us, default_end))
            }
            (None, Some(e)) => {
                let ue = curve.closest_parameter(&e);
                (far(ue, default_start), ue)
            }
            (Some(s), Some(e)) => (curve.closest_parameter(&s), curve.closest_parameter(&e)),
        };
        let length_mm = curve.arc_length(u_start, u_end).abs();
        if !length_mm.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the section's length ({length_mm} mm)"),
            });
        }
        if length_mm < MIN_LENGTH_MM {
            let at = curve.point(u_start);
            return Err(PathError::ZeroLength {
                at_mm: [at.x, at.y, at.z],
            });
        }
        Ok(Section {
            curve,
            u_start,
            u_end,
            length_mm,
        })
    }

    /// +1 if the scan runs towards larger u, −1 otherwise.
    pub fn direction(&self) -> f64 {
        if self.u_end >= self.u_start {
            1.0
        } else {
            -1.0
        }
    }

    /// X_0, mm.
    pub fn start_point(&self) -> Vector3<f64> {
        self.curve.point(self.u_start)
    }

    /// X_N, mm.
    pub fn end_point(&self) -> Vector3<f64> {
        self.curve.point(self.u_end)
    }

    /// A cursor that streams points at increasing arc length from X_0.
    pub fn cursor(&self) -> ArcCursor<'_> {
        ArcCursor::new(self)
    }
}

/// Straight line from `from_mm` to `to_mm`; refuses non-finite or coincident ends.
///
/// ```
/// use lieplan::path::line;
/// use nalgebra::Vector3;
/// let c = line(Vector3::zeros(), Vector3::new(300.0, 0.0, 400.0)).unwrap();
/// assert_eq!(c.length_mm(), 500.0);
/// ```
pub fn line(from_mm: Vector3<f64>, to_mm: Vector3<f64>) -> Result<Curve, PathError> {
    Line::new(from_mm, to_mm).map(Curve::Line)
}

/// Parametric least-squares polynomial X(u) = Σ_{j≤degree} c_j u^j of all three coordinates,
/// degree 1 to 5; see [`PolynomialFit`] for the axis, the scaling and the refusals.
///
/// ```
/// use lieplan::path::fit_polynomial;
/// use nalgebra::Vector3;
/// let pts: Vec<_> = (0..10).map(|i| {
///     let x = f64::from(i);
///     Vector3::new(x, 2.0 + 0.5 * x * x, -x)
/// }).collect();
/// // A graph over x: recovered exactly when fitted along x. (The default axis, the points'
/// // principal direction, is tilted from x for these one-sided points.)
/// let c = fit_polynomial(&pts, 2, Some(Vector3::x())).unwrap();
/// assert!(c.fit_report().max_mm < 1e-9);
/// assert!(fit_polynomial(&pts, 2, None).unwrap().fit_report().max_mm > 1e-3);
/// ```
pub fn fit_polynomial(
    points: &[Vector3<f64>],
    degree: u32,
    axis: Option<Vector3<f64>>,
) -> Result<Curve, PathError> {
    PolynomialFit::fit(points, degree, axis).map(Curve::Polynomial)
}

/// C² cubic spline through the points in the given order; see [`CubicSpline`].
///
/// ```
/// use lieplan::path::fit_spline;
/// use nalgebra::Vector3;
/// let pts: Vec<_> = (0..=90).map(|d| {
///     let a = f64::from(d).to_radians();
///     Vector3::new(10.0 * a.cos(), 10.0 * a.sin(), 0.0)
/// }).collect();
/// let c = fit_spline(&pts).unwrap();
/// assert!((c.length_mm() - 5.0 * std::f64::consts::PI).abs() < 1e-6);
/// ```
pub fn fit_spline(points: &[Vector3<f64>]) -> Result<Curve, PathError> {
    CubicSpline::through(points).map(Curve::Spline)
}

/// Straight segments through the points in the given order; see [`Polyline`].
///
/// ```
/// use lieplan::path::polyline;
/// use nalgebra::Vector3;
/// let c = polyline(&[Vector3::zeros(), Vector3::new(3.0, 4.0, 0.0), Vector3::new(3.0, 4.0, 1.0)]).unwrap();
/// assert_eq!(c.length_mm(), 6.0);
/// ```
pub fn polyline(points: &[Vector3<f64>]) -> Result<Curve, PathError> {
    Polyline::through(points).map(Curve::Polyline)
}

/// Number of distinct points (exact comparison, any order). O(n log n).
///
/// ```
/// use lieplan::path::distinct_count;
/// use nalgebra::Vector3;
/// let p = Vector3::new(1.0, 2.0, 3.0);
/// assert_eq!(distinct_count(&[p, Vector3::zeros(), p]), 2);
/// ```
pub fn distinct_count(points: &[Vector3<f64>]) -> usize {
    let mut keys: Vec<[u64; 3]> = points
        .iter()
        .map(|p| [key(p.x), key(p.y), key(p.z)])
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

/// Number of points left after dropping each point within [`DUPLICATE_MM`] of the previous
/// kept one (what [`fit_spline`] and [`polyline`](fn@polyline) use).
pub fn consecutive_distinct_count(points: &[Vector3<f64>]) -> usize {
    drop_consecutive_duplicates(points).len()
}

/// Bit pattern of a coordinate with -0 folded into +0, so that equal values compare equal.
fn key(x: f64) -> u64 {
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Distinct points among `points`, counted exactly but only up to `limit` (O(n·limit)).
pub(crate) fn distinct_up_to(points: &[Vector3<f64>], limit: usize) -> usize {
    let mut seen: Vec<&Vector3<f64>> = Vec::with_capacity(limit);
    for p in points {
        if seen.len() >= limit {
            break;
        }
        if !seen.contains(&p) {
            seen.push(p);
        }
    }
    seen.len()
}

pub(crate) fn drop_consecutive_duplicates(points: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    consecutive_distinct_indices(points)
        .into_iter()
        .map(|i| points[i])
        .collect()
}

/// Indices of the points [`drop_consecutive_duplicates`] keeps.
pub(crate) fn consecutive_distinct_indices(points: &[Vector3<f64>]) -> Vec<usize> {
    let mut kept: Vec<usize> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        match kept.last() {
            Some(&q) if (p - points[q]).norm() <= DUPLICATE_MM => {}
            _ => kept.push(i),
        }
    }
    kept
}

pub(crate) fn is_finite(p: &Vector3<f64>) -> bool {
    p.x.is_finite() && p.y.is_finite() && p.z.is_finite()
}

/// Refuses the first non-finite point, naming its 0-based index.
pub(crate) fn check_finite_points(points: &[Vector3<f64>]) -> Result<(), PathError> {
    match points.iter().position(|p| !is_finite(p)) {
        None => Ok(()),
        Some(i) => Err(PathError::NonFinite {
            what: format!(
                "point {i} (0-based) ({}, {}, {})",
                points[i].x, points[i].y, points[i].z
            ),
        }),
    }
}

fn check_finite_opt(what: &str, p: Option<&Vector3<f64>>) -> Result<(), PathError> {
    match p {
        Some(p) if !is_finite(p) => Err(PathError::NonFinite {
            what: format!("{what} ({}, {}, {})", p.x, p.y, p.z),
        }),
        _ => Ok(()),
    }
}

/// A curve made of smooth polynomial pieces (one for a polynomial fit, one per span for a
/// spline), each integrated on its own so that quadrature never straddles a knot.
pub(crate) trait Pieces {
    /// Index of the piece containing u, starting the search from `hint`.
    fn locate(&self, u: f64, hint: usize) -> usize;
    /// Parameter range of piece i; the first piece starts at −∞ and the last ends at +∞
    /// (end pieces are extended beyond the domain).
    fn piece_range(&self, i: usize) -> (f64, f64);
    /// |X'(u)| evaluated with piece i's polynomial.
    fn speed_in(&self, i: usize, u: f64) -> f64;
    /// The round-off of `speed_in(i, u)` for u in [lo, hi], mm per unit of u, estimated as one
    /// ulp of the terms it sums: the quadrature accepts a panel whose two estimates differ by
    /// no more than this allows.
    fn speed_noise(&self, i: usize, lo: f64, hi: f64) -> f64;
    /// Width below which one 8-point rule on piece i is accurate to round-off.
    fn panel(&self, i: usize) -> f64;
    /// Arc length from the domain's start to the start of piece k (k ≥ 1 is a finite knot).
    fn cumulative(&self, k: usize) -> f64;
    /// X, X', X'' at u evaluated with piece i.
    fn eval_in(&self, i: usize, u: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>);
}

/// Index of the piece containing u, of `pieces` pieces that start at the sorted
/// `starts[..pieces]` (piece i ends where i + 1 starts; the end pieces extend to ±∞). Tries
/// `hint` and its neighbours first: a cursor moves at most one piece per call.
#[inline]
pub(crate) fn locate_piece(starts: &[f64], pieces: usize, u: f64, hint: usize) -> usize {
    let last = pieces - 1;
    let h = hint.min(last);
    let inside = |i: usize| (i == 0 || starts[i] <= u) && (i == last || u < starts[i + 1]);
    if inside(h) {
        h
    } else if h < last && inside(h + 1) {
        h + 1
    } else if h > 0 && inside(h - 1) {
        h - 1
    } else {
        starts[..pieces]
            .partition_point(|&k| k <= u)
            .saturating_sub(1)
            .min(last)
    }
}

/// Arc length over [lo, hi] (lo ≤ hi) inside piece i.
#[inline]
pub(crate) fn piece_arc<P: Pieces>(p: &P, i: usize, lo: f64, hi: f64) -> f64 {
    let w = hi - lo;
    if w.is_nan() || w <= 0.0 {
        return 0.0;
    }
    let speed = |u: f64| p.speed_in(i, u);
    let panel = p.panel(i);
    if w <= 1e-3 * panel {
        quadrature::gauss3(&speed, lo, hi)
    } else if w <= 0.05 * panel {
        quadrature::gauss4(&speed, lo, hi)
    } else if w <= panel {
        quadrature::gauss8(&speed, lo, hi)
    } else {
        quadrature::adaptive(&speed, lo, hi, p.speed_noise(i, lo, hi)).value
    }
}

/// Signed arc length from a to b across pieces; `hint` is updated to the piece containing b.
#[inline]
pub(crate) fn arc_between<P: Pieces>(p: &P, a: f64, b: f64, hint: &mut usize) -> f64 {
    if a == b {
        return 0.0;
    }
    let (lo, hi, sign) = if a < b { (a, b, 1.0) } else { (b, a, -1.0) };
    let i = p.locate(lo, *hint);
    let j = p.locate(hi, i);
    *hint = if a < b { j } else { i };
    let value = if i == j {
        piece_arc(p, i, lo, hi)
    } else {
        let (_, end_i) = p.piece_range(i);
        let (start_j, _) = p.piece_range(j);
        let middle = if j > i + 1 {
            p.cumulative(j) - p.cumulative(i + 1)
        } else {
            0.0
        };
        piece_arc(p, i, lo, end_i) + middle + piece_arc(p, j, start_j, hi)
    };
    sign * value
}
