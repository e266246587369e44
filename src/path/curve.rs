//! [`Curve`]: the kinds of scan curve X(u) behind one interface (point, derivatives, exact
//! arc length, nearest parameter), with [`FitKind`] and the fit's report for the summary.

use nalgebra::Vector3;

use super::{
    arc_between, CubicSpline, Line, Pieces, Polyline, PolynomialFit, Smoothing, SmoothingSpline,
};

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

    /// Residuals and size of the fit; see [`FitReport`] (nothing rejected: [`Fitted::report`](super::Fitted::report)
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
