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
//! - [`fit_polynomial`] (`polynomial/`): a least-squares X(u) = Σ c_j u^j of degree 1 to 5,
//!   u the coordinate along an axis (the paper fits a quadratic; its Fig. 4 a cubic).
//! - [`fit_spline`] (`spline.rs`): a C² not-a-knot cubic spline through the points, chord-length
//!   parametrised, for sections that are no graph of a function (a leading edge).
//! - [`polyline`](fn@polyline) (`polyline.rs`): straight segments; u is the arc length.
//! - [`SmoothingSpline`] (`smoothing_spline.rs`, on the Reinsch solver of `smoothing/`): a
//!   C² cubic smoothing spline for measured (noisy) points, chord-length parametrised, λ
//!   chosen by generalised cross-validation or by the laser's noise.
//!
//! Splines, smoothing splines and polylines can be closed (`closed.rs`; the periodic Reinsch
//! system in `periodic.rs`): a profile measured all round, the closing chord joining the last
//! point to the first, periodic and C² across that seam; the domain [0, P] runs once round.
//!
//! Every kind answers through [`Curve`] (`curve.rs`: points, derivatives, exact arc length,
//! the nearest parameter); [`Section`] (`section.rs`) is the part of a curve that is scanned,
//! [`PathError`] (`error.rs`) every refusal.
//!
//! [`fit_points`] (`fit.rs`) fits a point file as a [`FitSpec`] says, with the robust
//! rejection of spikes (`outliers.rs`) for the fits that do not pass through every point.
//!
//! Units: every length and coordinate is in mm; the parameter u is in mm too (chord or arc
//! length, or the coordinate along the fit axis).

mod closed;
mod cursor;
mod curve;
mod error;
mod fit;
mod line;
mod nearest;
pub mod noise;
pub mod outliers;
mod pentadiagonal;
mod periodic;
mod polyline;
mod polynomial;
pub(crate) mod quadrature;
mod section;
pub mod smoothing;
pub mod smoothing_spline;
mod spline;

pub use cursor::ArcCursor;
pub use fit::{fit_points, FitSpec};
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

pub use curve::{Curve, FitKind, FitReport, SmoothingReport};
pub use error::{
    rejection_at_fault, threshold_at_fault, too_smooth, too_smooth_message, PathError,
};
pub use section::Section;

/// Straight line from `from_mm` to `to_mm`; refuses non-finite or coincident ends.
pub fn line(from_mm: Vector3<f64>, to_mm: Vector3<f64>) -> Result<Curve, PathError> {
    Line::new(from_mm, to_mm).map(Curve::Line)
}

/// Parametric least-squares polynomial X(u) = Σ_{j≤degree} c_j u^j of all three coordinates,
/// degree 1 to 5; see `PolynomialFit` for the axis, the scaling and the refusals.
pub fn fit_polynomial(
    points: &[Vector3<f64>],
    degree: u32,
    axis: Option<Vector3<f64>>,
) -> Result<Curve, PathError> {
    PolynomialFit::fit(points, degree, axis).map(Curve::Polynomial)
}

/// C² cubic spline through the points in the given order; see [`CubicSpline`].
pub fn fit_spline(points: &[Vector3<f64>]) -> Result<Curve, PathError> {
    CubicSpline::through(points).map(Curve::Spline)
}

/// Straight segments through the points in the given order; see `Polyline`.
pub fn polyline(points: &[Vector3<f64>]) -> Result<Curve, PathError> {
    Polyline::through(points).map(Curve::Polyline)
}

/// Number of distinct points (exact comparison, any order). O(n log n).
pub fn distinct_count(points: &[Vector3<f64>]) -> usize {
    let mut keys: Vec<[u64; 3]> = points
        .iter()
        .map(|p| [key(p.x), key(p.y), key(p.z)])
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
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

#[cfg(test)]
mod examples {
    #[test]
    fn a_fitted_parabola_is_symmetric() {
        use crate::path::{fit_polynomial, Section};
        use nalgebra::Vector3;
        // y = 0.01 x² sampled every 0.5 mm, as the paper's laser did.
        let pts: Vec<_> = (0..=200)
            .map(|i| {
                let x = -50.0 + 0.5 * f64::from(i);
                Vector3::new(x, 0.01 * x * x, 0.0)
            })
            .collect();
        let curve = fit_polynomial(&pts, 2, Some(Vector3::x())).unwrap();
        let section = Section::new(curve, None, None, Some(pts[0])).unwrap();
        let mut cursor = section.cursor();
        let half = cursor.at(0.5 * section.length_mm).unwrap();
        assert!(half.position.x.abs() < 1e-9); // the parabola is symmetric about x = 0
    }

    #[test]
    fn line_length() {
        use crate::path::line;
        use nalgebra::Vector3;
        let c = line(Vector3::zeros(), Vector3::new(300.0, 0.0, 400.0)).unwrap();
        assert_eq!(c.length_mm(), 500.0);
    }

    #[test]
    fn fit_polynomial_along_x_is_exact() {
        use crate::path::fit_polynomial;
        use nalgebra::Vector3;
        let pts: Vec<_> = (0..10)
            .map(|i| {
                let x = f64::from(i);
                Vector3::new(x, 2.0 + 0.5 * x * x, -x)
            })
            .collect();
        // A graph over x: recovered exactly when fitted along x. (The default axis, the points'
        // principal direction, is tilted from x for these one-sided points.)
        let c = fit_polynomial(&pts, 2, Some(Vector3::x())).unwrap();
        assert!(c.fit_report().max_mm < 1e-9);
        assert!(fit_polynomial(&pts, 2, None).unwrap().fit_report().max_mm > 1e-3);
    }

    #[test]
    fn fit_spline_of_a_quarter_circle() {
        use crate::path::fit_spline;
        use nalgebra::Vector3;
        let pts: Vec<_> = (0..=90)
            .map(|d| {
                let a = f64::from(d).to_radians();
                Vector3::new(10.0 * a.cos(), 10.0 * a.sin(), 0.0)
            })
            .collect();
        let c = fit_spline(&pts).unwrap();
        assert!((c.length_mm() - 5.0 * std::f64::consts::PI).abs() < 1e-6);
    }

    #[test]
    fn polyline_length() {
        use crate::path::polyline;
        use nalgebra::Vector3;
        let c = polyline(&[
            Vector3::zeros(),
            Vector3::new(3.0, 4.0, 0.0),
            Vector3::new(3.0, 4.0, 1.0),
        ])
        .unwrap();
        assert_eq!(c.length_mm(), 6.0);
    }

    #[test]
    fn distinct_count_counts_exact_duplicates_once() {
        use crate::path::distinct_count;
        use nalgebra::Vector3;
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(distinct_count(&[p, Vector3::zeros(), p]), 2);
    }
}
