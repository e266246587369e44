//! Closed profiles (sections measured all round, `closed = true`): the seam, and the periodic
//! interpolating spline.
//!
//! The points p_0 … p_{n−1} go round once; the closing chord joins p_{n−1} back to p_0. A last
//! point that repeats the first (within [`super::DUPLICATE_MM`], as a file that closes its
//! profile explicitly has) is that first point: dropped, not a zero-length span. Knots are
//! chord-length, t_0 = 0, t_i = t_{i−1} + |p_i − p_{i−1}|, and the period is
//! P = t_{n−1} + |p_0 − p_{n−1}|: the curve's domain is [0, P], X(P) = X(0) = p_0, and the
//! curve is C² (its second derivative continuous) across the seam. A plan along a closed path
//! runs once round, from p_0 back to it.

use nalgebra::Vector3;

use super::smoothing::Smoother;
use super::{check_finite_points, consecutive_distinct_indices, CubicSpline, PathError};

/// Indices of the points a closed profile keeps: consecutive duplicates dropped, then any
/// last points within [`super::DUPLICATE_MM`] of the first (the profile's own closing point).
pub(crate) fn seam_distinct(points: &[Vector3<f64>]) -> Vec<usize> {
    let mut kept = consecutive_distinct_indices(points);
    while kept.len() > 1 {
        let (first, last) = (kept[0], kept[kept.len() - 1]);
        if (points[last] - points[first]).norm() <= super::DUPLICATE_MM {
            kept.pop();
        } else {
            break;
        }
    }
    kept
}

/// Chord-length knots of `p` (already seam-distinct) and the period, mm.
pub(crate) fn closed_knots(p: &[Vector3<f64>]) -> (Vec<f64>, f64) {
    let mut knots = Vec::with_capacity(p.len());
    let mut t = 0.0;
    knots.push(t);
    for w in p.windows(2) {
        t += (w[1] - w[0]).norm();
        knots.push(t);
    }
    let period = t + (p[0] - p[p.len() - 1]).norm();
    (knots, period)
}

impl CubicSpline {
    /// The periodic C² cubic spline through `points` round a closed profile (see the module
    /// docs): the periodic smoothing system at λ = 0 (`periodic.rs`), whose second derivatives
    /// γ = R⁻¹Qᵀp make the cubic through the points C² at every knot, the seam included — the
    /// same spline as scipy's `CubicSpline(bc_type="periodic")` (tests/closed.rs). Refuses
    /// non-finite points and fewer than three distinct points.
    pub fn periodic_through(points: &[Vector3<f64>]) -> Result<CubicSpline, PathError> {
        check_finite_points(points)?;
        let kept = seam_distinct(points);
        if kept.len() < 3 {
            return Err(PathError::TooFewPoints {
                kind: "closed spline".into(),
                needed: 3,
                got: points.len(),
                distinct: kept.len(),
            });
        }
        let p: Vec<Vector3<f64>> = kept.iter().map(|&i| points[i]).collect();
        let (knots, period) = closed_knots(&p);
        let columns: [Vec<f64>; 3] = std::array::from_fn(|c| p.iter().map(|q| q[c]).collect());
        let cols: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let solved = Smoother::periodic(&knots, period)?.solve_plain(0.0, &cols)?;
        let second: Vec<Vector3<f64>> = (0..=p.len())
            .map(|i| {
                let i = i % p.len();
                Vector3::new(
                    solved.second[0][i],
                    solved.second[1][i],
                    solved.second[2][i],
                )
            })
            .collect();
        let mut values = p.clone();
        values.push(p[0]);
        let mut all = knots;
        all.push(period);
        CubicSpline::periodic(all, &values, &second, points.len())
    }
}

#[cfg(test)]
mod tests {
    use super::super::Pieces;
    use super::*;

    #[test]
    fn a_repeated_closing_point_is_dropped_and_the_seam_is_c2() {
        // an ellipse with unevenly spaced points, the first repeated at the end
        let mut pts: Vec<Vector3<f64>> = (0..40)
            .map(|i| {
                let a = std::f64::consts::TAU * (f64::from(i) + 0.3 * f64::from(i).sin()) / 40.0;
                Vector3::new(30.0 * a.cos(), 12.0 * a.sin(), 0.5 * (2.0 * a).sin())
            })
            .collect();
        let open_count = pts.len();
        pts.push(pts[0]);
        let s = CubicSpline::periodic_through(&pts).unwrap();
        assert_eq!(s.used_points(), open_count);
        assert!(s.is_closed());
        let (a, b) = s.domain();
        // value, slope and curvature agree across the seam (each side's own span polynomial)
        let (x0, d0, c0) = s.eval_in(0, a);
        let (x1, d1, c1) = s.eval_in(open_count - 1, b);
        assert!((x0 - x1).norm() < 1e-12, "{}", (x0 - x1).norm());
        assert!((d0 - d1).norm() < 1e-12, "{}", (d0 - d1).norm());
        assert!((c0 - c1).norm() < 1e-12, "{}", (c0 - c1).norm());
        // and at every interior knot
        for (i, &k) in s.knots().iter().enumerate().skip(1).take(open_count - 1) {
            let (l, r) = (s.eval_in(i - 1, k), s.eval_in(i, k));
            assert!((l.1 - r.1).norm() < 1e-10 && (l.2 - r.2).norm() < 1e-10);
        }
        // through every point
        for (p, &k) in pts.iter().zip(s.knots()) {
            assert!((s.point(k) - p).norm() < 1e-12);
        }
        // outside the domain the curve continues round
        assert!((s.point(b + 1.0) - s.point(a + 1.0)).norm() < 1e-12);
        assert!(CubicSpline::periodic_through(&pts[..2]).is_err());
    }
}
