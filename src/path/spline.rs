//! C² cubic spline through points in the given order, parametrised by chord length, with
//! not-a-knot end conditions.
//!
//! Knots t_0 = 0, t_i = t_{i−1} + |p_i − p_{i−1}|. On span i, with τ = u − t_i,
//! X = a_i + b_i τ + c_i τ² + d_i τ³, a Hermite cubic through p_i, p_{i+1} with slopes s_i,
//! s_{i+1}. The slopes solve the tridiagonal C² system (de Boor, *A Practical Guide to
//! Splines*, ch. IV; the same rows as SciPy's `CubicSpline`): for interior knots
//! h_i s_{i−1} + 2(h_{i−1} + h_i) s_i + h_{i−1} s_{i+1} = 3(h_i δ_{i−1} + h_{i−1} δ_i),
//! and at each end the not-a-knot row (X''' continuous at t_1 and t_{n−2}). The first and last
//! rows are not diagonally dominant, so the system is solved with partial pivoting (LAPACK's
//! `dgtsv` algorithm). Two points give the straight segment, three the parabola through them
//! (the not-a-knot conditions coincide there).

use nalgebra::Vector3;

use super::nearest;
use super::quadrature;
use super::{check_finite_points, drop_consecutive_duplicates, PathError, Pieces};

/// Samples per span for the nearest-point search: g = (X − p)·X' is of degree 5 on a cubic
/// span, so up to three minima lie in one, and a minimum is found when some sample interval
/// holds it without a neighbouring maximum. 4 (the first version) missed 24 of the soak's
/// million plans and 16 still missed 3 (spans that turn back sharply); 64 finds all of them
/// (tests/regressions.rs). The search runs once per plan, only for `start_mm` / `end_mm`.
const SAMPLES_PER_SPAN: usize = 64;

/// An interpolating cubic spline; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Chord-length knots, knots[0] = 0.
    knots: Vec<f64>,
    /// [a, b, c, d] of each span.
    spans: Vec<[Vector3<f64>; 4]>,
    /// cumulative[k] = arc length from knots[0] to knots[k].
    cumulative: Vec<f64>,
    /// Per span: width below which one 8-point rule is accurate to round-off.
    panels: Vec<f64>,
    input_points: usize,
    /// A closed profile: the last knot is the first point again (the closing span joins them),
    /// the spline is periodic and C² across that seam, and X(u) outside the domain continues
    /// round the curve (`closed.rs`).
    closed: bool,
}

impl CubicSpline {
    /// Builds the spline through `points`. Points within [`super::DUPLICATE_MM`] of the previous
    /// kept point are dropped; refuses non-finite points and fewer than two points left.
    pub fn through(points: &[Vector3<f64>]) -> Result<CubicSpline, PathError> {
        check_finite_points(points)?;
        let p = drop_consecutive_duplicates(points);
        let n = p.len();
        if n < 2 {
            return Err(PathError::TooFewPoints {
                kind: "spline".into(),
                needed: 2,
                got: points.len(),
                distinct: n,
            });
        }
        let h: Vec<f64> = p.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
        let delta: Vec<Vector3<f64>> = p
            .windows(2)
            .zip(&h)
            .map(|(w, &hi)| (w[1] - w[0]) / hi)
            .collect();
        let slopes = match n {
            2 => vec![delta[0], delta[0]],
            3 => {
                // The parabola through the three points, in chord length.
                let d = (delta[1] - delta[0]) / (h[0] + h[1]);
                vec![
                    delta[0] - d * h[0],
                    delta[0] + d * h[0],
                    delta[0] + d * (h[0] + 2.0 * h[1]),
                ]
            }
            _ => not_a_knot_slopes(&h, &delta)?,
        };
        let mut knots = Vec::with_capacity(n);
        knots.push(0.0);
        let mut total = 0.0;
        for &hi in &h {
            total += hi;
            knots.push(total);
        }
        let spans: Vec<[Vector3<f64>; 4]> = (0..n - 1)
            .map(|i| {
                let (s0, s1, hi) = (slopes[i], slopes[i + 1], h[i]);
                [
                    p[i],
                    s0,
                    (delta[i] * 3.0 - s0 * 2.0 - s1) / hi,
                    (s0 + s1 - delta[i] * 2.0) / (hi * hi),
                ]
            })
            .collect();
        CubicSpline::from_spans(knots, spans, points.len())
    }

    /// The natural cubic spline with values `values` and second derivatives `second` at the
    /// increasing `knots` (mm): on span i, X = a + bτ + cτ² + dτ³ with a = g_i, c = γ_i/2,
    /// d = (γ_{i+1} − γ_i)/(6h_i), b = (g_{i+1} − g_i)/h_i − h_i(2γ_i + γ_{i+1})/6. What the
    /// smoothing spline's Reinsch solution gives (`smoothing/`); `input_points` is what
    /// [`CubicSpline::input_points`] reports. Needs at least two knots, as many values and
    /// second derivatives.
    pub(crate) fn natural(
        knots: Vec<f64>,
        values: &[Vector3<f64>],
        second: &[Vector3<f64>],
        input_points: usize,
    ) -> Result<CubicSpline, PathError> {
        let n = knots.len();
        if n < 2 || values.len() != n || second.len() != n {
            return Err(PathError::TooFewPoints {
                kind: "spline".into(),
                needed: 2,
                got: input_points,
                distinct: n,
            });
        }
        let spans = (0..n - 1)
            .map(|i| {
                let h = knots[i + 1] - knots[i];
                let (g0, g1, c0, c1) = (values[i], values[i + 1], second[i], second[i + 1]);
                [
                    g0,
                    (g1 - g0) / h - (c0 * 2.0 + c1) * (h / 6.0),
                    c0 * 0.5,
                    (c1 - c0) / (6.0 * h),
                ]
            })
            .collect();
        CubicSpline::from_spans(knots, spans, input_points)
    }

    /// The spline of the given spans, its arc length integrated span by span.
    fn from_spans(
        knots: Vec<f64>,
        spans: Vec<[Vector3<f64>; 4]>,
        input_points: usize,
    ) -> Result<CubicSpline, PathError> {
        let n = knots.len();
        let total = knots[n - 1];
        if !total.is_finite() || spans.iter().flatten().any(|c| !super::is_finite(c)) {
            return Err(PathError::NonFinite {
                what: "the spline's coefficients (coordinates too large?)".into(),
            });
        }
        let mut spline = CubicSpline {
            knots,
            spans,
            cumulative: Vec::with_capacity(n),
            panels: Vec::with_capacity(n - 1),
            input_points,
            closed: false,
        };
        let mut arc = 0.0;
        spline.cumulative.push(0.0);
        for i in 0..n - 1 {
            let (lo, hi) = (spline.knots[i], spline.knots[i + 1]);
            let noise = spline.speed_noise(i, lo, hi);
            let piece = quadrature::adaptive(&|u| spline.speed_in(i, u), lo, hi, noise);
            if !piece.value.is_finite() {
                return Err(PathError::NonFinite {
                    what: format!("the spline's length ({} mm)", piece.value),
                });
            }
            arc += piece.value;
            spline.cumulative.push(arc);
            // A quarter of the narrowest validated panel: the 8-point rule's error there is
            // 4^-16 of the tolerance it passed.
            spline.panels.push(0.25 * piece.min_panel.min(hi - lo));
        }
        Ok(spline)
    }

    /// Chord-length knots (mm), one per point kept.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Points given to [`CubicSpline::through`].
    pub fn input_points(&self) -> usize {
        self.input_points
    }

    /// Points the spline passes through: the input less consecutive duplicates (and, closed,
    /// less a last point repeating the first).
    pub fn used_points(&self) -> usize {
        self.knots.len() - usize::from(self.closed)
    }

    /// Whether the spline is a closed (periodic) profile: C² across the seam from the last knot
    /// back to the first, X(u) continuing round the curve outside the domain (`closed.rs`).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The periodic spline with values and second derivatives at `knots` (the last knot the
    /// period: its value and second derivative repeat the first's), as [`CubicSpline::natural`]
    /// builds its spans; C² across the seam when the second derivatives solve the periodic
    /// system (`periodic.rs`).
    pub(crate) fn periodic(
        knots: Vec<f64>,
        values: &[Vector3<f64>],
        second: &[Vector3<f64>],
        input_points: usize,
    ) -> Result<CubicSpline, PathError> {
        let mut s = CubicSpline::natural(knots, values, second, input_points)?;
        s.closed = true;
        Ok(s)
    }

    /// u taken round into the domain for a closed spline (unchanged inside the domain, and
    /// for an open spline, whose end spans extend).
    #[inline]
    fn wrap(&self, u: f64) -> f64 {
        let (a, b) = self.domain();
        if self.closed && (u < a || u > b) && u.is_finite() {
            a + (u - a).rem_euclid(b - a)
        } else {
            u
        }
    }

    /// [0, total chord length].
    pub fn domain(&self) -> (f64, f64) {
        (0.0, self.knots[self.knots.len() - 1])
    }

    /// Span containing u (knots[i] ≤ u < knots[i+1]), clamped to the end spans.
    fn span(&self, u: f64) -> usize {
        let last = self.spans.len() - 1;
        self.knots
            .partition_point(|&k| k <= u)
            .saturating_sub(1)
            .min(last)
    }

    /// X(u), mm; the points themselves at the knots, the end spans extended beyond the domain
    /// (closed: the curve continues round).
    pub fn point(&self, u: f64) -> Vector3<f64> {
        let u = self.wrap(u);
        self.eval_in(self.span(u), u).0
    }

    /// dX/du.
    pub fn derivative(&self, u: f64) -> Vector3<f64> {
        let u = self.wrap(u);
        self.eval_in(self.span(u), u).1
    }

    /// d²X/du², 1/mm.
    pub fn second_derivative(&self, u: f64) -> Vector3<f64> {
        let u = self.wrap(u);
        self.eval_in(self.span(u), u).2
    }

    /// Global nearest point: every span sampled, the best local minima refined.
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        let spans = self.spans.len();
        let count = spans * SAMPLES_PER_SPAN + 1;
        let sample = |k: usize| {
            let (i, j) = (k / SAMPLES_PER_SPAN, k % SAMPLES_PER_SPAN);
            if i >= spans {
                self.knots[spans]
            } else {
                let (a, b) = (self.knots[i], self.knots[i + 1]);
                a + (b - a) * (j as f64 / SAMPLES_PER_SPAN as f64)
            }
        };
        nearest::closest(&|u| self.eval_in(self.span(u), u), &sample, count, p)
    }
}

impl CubicSpline {
    /// The parameter in [lo, hi] of the curve point nearest `p` (a local search: 64 samples,
    /// then safeguarded Newton), for the distance of a point the fit left out.
    pub(crate) fn closest_parameter_in(&self, p: &Vector3<f64>, lo: f64, hi: f64) -> f64 {
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        let sample = |k: usize| lo + (hi - lo) * (k as f64 / SAMPLES_PER_SPAN as f64);
        nearest::closest(
            &|u| self.eval_in(self.span(u), u),
            &sample,
            SAMPLES_PER_SPAN + 1,
            p,
        )
    }
}

impl Pieces for CubicSpline {
    #[inline]
    fn locate(&self, u: f64, hint: usize) -> usize {
        super::locate_piece(&self.knots, self.spans.len(), u, hint)
    }

    #[inline]
    fn piece_range(&self, i: usize) -> (f64, f64) {
        let last = self.spans.len() - 1;
        let lo = if i == 0 {
            f64::NEG_INFINITY
        } else {
            self.knots[i]
        };
        let hi = if i == last {
            f64::INFINITY
        } else {
            self.knots[i + 1]
        };
        (lo, hi)
    }

    #[inline]
    fn speed_in(&self, i: usize, u: f64) -> f64 {
        let [_, b, c, d] = &self.spans[i];
        let tau = u - self.knots[i];
        (b + (c * 2.0 + d * (3.0 * tau)) * tau).norm()
    }

    /// The round-off of `speed_in` over [lo, hi], mm/mm: one ulp of the largest terms, as for the
    /// polynomial fit, plus that of τ = u − knot itself (ε|u| times the speed's slope).
    #[inline]
    fn speed_noise(&self, i: usize, lo: f64, hi: f64) -> f64 {
        let [_, b, c, d] = &self.spans[i];
        let k = self.knots[i];
        let tau = (lo - k).abs().max((hi - k).abs());
        let (b, c, d) = (b.norm(), c.norm(), d.norm());
        let horner = f64::EPSILON * (b + 2.0 * c * tau + 3.0 * d * tau * tau);
        let shift = f64::EPSILON * lo.abs().max(hi.abs()) * (2.0 * c + 6.0 * d * tau);
        horner + shift
    }

    #[inline]
    fn panel(&self, i: usize) -> f64 {
        self.panels[i]
    }

    #[inline]
    fn cumulative(&self, k: usize) -> f64 {
        self.cumulative[k]
    }

    #[inline]
    fn eval_in(&self, i: usize, u: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let [a, b, c, d] = &self.spans[i];
        let tau = u - self.knots[i];
        let x = a + (b + (c + d * tau) * tau) * tau;
        let dx = b + (c * 2.0 + d * (3.0 * tau)) * tau;
        let ddx = c * 2.0 + d * (6.0 * tau);
        (x, dx, ddx)
    }
}

/// Slopes of the not-a-knot spline (n ≥ 4 points; h and delta have n − 1 entries).
fn not_a_knot_slopes(h: &[f64], delta: &[Vector3<f64>]) -> Result<Vec<Vector3<f64>>, PathError> {
    let n = h.len() + 1;
    let mut sub = vec![0.0; n - 1];
    let mut diag = vec![0.0; n];
    let mut sup = vec![0.0; n - 1];
    let mut rhs = vec![Vector3::zeros(); n];
    // Left end: X''' continuous at t_1.
    let d0 = h[0] + h[1];
    diag[0] = h[1];
    sup[0] = d0;
    rhs[0] = (delta[0] * ((h[0] + 2.0 * d0) * h[1]) + delta[1] * (h[0] * h[0])) / d0;
    for i in 1..n - 1 {
        sub[i - 1] = h[i];
        diag[i] = 2.0 * (h[i - 1] + h[i]);
        sup[i] = h[i - 1];
        rhs[i] = (delta[i - 1] * h[i] + delta[i] * h[i - 1]) * 3.0;
    }
    // Right end: X''' continuous at t_{n−2}.
    let (ha, hb) = (h[n - 3], h[n - 2]);
    let d1 = ha + hb;
    sub[n - 2] = d1;
    diag[n - 1] = ha;
    rhs[n - 1] = (delta[n - 3] * (hb * hb) + delta[n - 2] * ((2.0 * d1 + hb) * ha)) / d1;
    solve_tridiagonal(&mut sub, &mut diag, &mut sup, &mut rhs)
        .ok_or(PathError::SingularSystem { what: "spline" })?;
    Ok(rhs)
}

/// Solves the tridiagonal system (sub, diag, sup) x = rhs in place by Gaussian elimination with
/// partial pivoting, LAPACK `dgtsv`'s algorithm: a row interchange fills a second superdiagonal,
/// kept in `sub`. Returns `None` on a zero pivot.
fn solve_tridiagonal(
    sub: &mut [f64],
    diag: &mut [f64],
    sup: &mut [f64],
    rhs: &mut [Vector3<f64>],
) -> Option<()> {
    let n = diag.len();
    if n == 0 || sub.len() + 1 != n || sup.len() + 1 != n || rhs.len() != n {
        return None;
    }
    for i in 0..n - 1 {
        if diag[i].abs() >= sub[i].abs() {
            if diag[i] == 0.0 {
                return None;
            }
            let fact = sub[i] / diag[i];
            diag[i + 1] -= fact * sup[i];
            rhs[i + 1] -= rhs[i] * fact;
            sub[i] = 0.0;
        } else {
            let fact = diag[i] / sub[i];
            diag[i] = sub[i];
            let temp = diag[i + 1];
            diag[i + 1] = sup[i] - fact * temp;
            if i + 1 < n - 1 {
                sub[i] = sup[i + 1];
                sup[i + 1] = -fact * sub[i];
            } else {
                sub[i] = 0.0;
            }
            sup[i] = temp;
            let r = rhs[i];
            rhs[i] = rhs[i + 1];
            rhs[i + 1] = r - rhs[i + 1] * fact;
        }
    }
    if diag[n - 1] == 0.0 {
        return None;
    }
    rhs[n - 1] /= diag[n - 1];
    if n > 1 {
        rhs[n - 2] = (rhs[n - 2] - rhs[n - 1] * sup[n - 2]) / diag[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        rhs[i] = (rhs[i] - rhs[i + 1] * sup[i] - rhs[i + 2] * sub[i]) / diag[i];
    }
    if rhs.iter().all(super::is_finite) {
        Some(())
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pivoting solver against a dense solve, on a system whose first row needs a swap.
    #[test]
    fn tridiagonal_solver_matches_dense_solve() {
        let n = 6;
        let mut sub = vec![3.0, 1.0, 0.5, 2.0, 7.0];
        let mut diag = vec![0.1, 4.0, 3.0, 0.2, 5.0, 1.0];
        let mut sup = vec![2.0, 1.0, 1.5, 3.0, 1.0];
        let a = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            if i == j {
                diag[i]
            } else if j + 1 == i {
                sub[j]
            } else if i + 1 == j {
                sup[i]
            } else {
                0.0
            }
        });
        let x_true: Vec<Vector3<f64>> = (0..n)
            .map(|i| Vector3::new(i as f64, 1.0 - i as f64, 0.5 * (i * i) as f64))
            .collect();
        let mut rhs: Vec<Vector3<f64>> = (0..n)
            .map(|i| (0..n).map(|j| x_true[j] * a[(i, j)]).sum())
            .collect();
        solve_tridiagonal(&mut sub, &mut diag, &mut sup, &mut rhs).unwrap();
        for (x, t) in rhs.iter().zip(&x_true) {
            assert!((x - t).norm() < 1e-12, "{x} vs {t}");
        }
    }

    /// Not-a-knot through 4 points is the single cubic through them: a cubic in the chord
    /// parameter is reproduced (points on X(t) = (t, t², t³) at chord-length knots are not a
    /// cubic in chord length, so check the defining property instead: X''' continuous).
    #[test]
    fn not_a_knot_ends_have_continuous_third_derivative() {
        let pts: Vec<_> = (0..7)
            .map(|i| {
                let t = f64::from(i) * 0.7;
                Vector3::new(t, t.sin(), 0.3 * t * t)
            })
            .collect();
        let s = CubicSpline::through(&pts).unwrap();
        let n = s.spans.len();
        for (i, j) in [(0, 1), (n - 2, n - 1)] {
            let d3 = |k: usize| s.spans[k][3] * 6.0;
            assert!((d3(i) - d3(j)).norm() < 1e-9 * d3(i).norm().max(1.0));
        }
        // C² at every interior knot.
        for k in 1..n {
            let u = s.knots[k];
            let (x0, d0, dd0) = s.eval_in(k - 1, u);
            let (x1, d1, dd1) = s.eval_in(k, u);
            assert!((x0 - x1).norm() < 1e-12);
            assert!((d0 - d1).norm() < 1e-12);
            assert!((dd0 - dd1).norm() < 1e-10);
        }
    }
}
