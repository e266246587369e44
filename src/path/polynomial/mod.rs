//! Parametric least-squares polynomial X(u) = Σ c_j u^j of all three coordinates.
//!
//! u_i = p_i·a is each point's coordinate along the unit fit axis a. For conditioning the fit
//! is made in t = (u − m)/h, m the middle and h the half of the u range, so t ∈ [−1, 1]; the
//! coordinates are taken relative to the points' centroid. The least-squares problem is solved
//! by Givens QR, streamed one point at a time (O(1) memory for millions of points), never by
//! normal equations; the triangular factor's SVD gives the condition number.

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::nearest;
use super::quadrature;
use super::{check_finite_points, distinct_count, distinct_up_to, PathError, Pieces};

/// Highest supported degree (the paper fits a quadratic; its Fig. 4 a cubic).
pub const MAX_DEGREE: u32 = 5;
const MAX_TERMS: usize = MAX_DEGREE as usize + 1;
/// Columns of the streamed QR: the MAX_TERMS basis functions and the three coordinates.
const MAX_COLS: usize = MAX_TERMS + 3;

/// Two positions along the axis closer than this fraction of the half-range count as one:
/// round-off of coordinates of a few metres is ~1e-13 mm.
const DISTINCT_T: f64 = 1e-9;
/// A u range below this (mm) does not determine any polynomial.
const MIN_RANGE_MM: f64 = 1e-6;
/// Refuse fits whose scaled design matrix has a condition number above this: its coefficients
/// (and X between the points) would carry ~1e-4 of the data's round-off amplified.
const MAX_CONDITION: f64 = 1e12;
/// Iteration cap for nalgebra's SVD (its default, 0, means unbounded); 3×3 to 6×6 matrices
/// converge in a few dozen.
const SVD_ITERATIONS: usize = 1000;
/// Samples per degree for the global nearest-point search.
const SAMPLES_PER_DEGREE: usize = 64;

/// A fitted polynomial curve; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialFit {
    degree: u32,
    /// Coefficients in t, c[0] including the centroid; c[j] for j > degree are zero.
    coefficients: [Vector3<f64>; MAX_TERMS],
    /// Coefficients of dX/du in t: (j+1)·c[j+1]/h.
    first: [Vector3<f64>; MAX_TERMS],
    center: f64,
    half_range: f64,
    inverse_half: f64,
    axis: Vector3<f64>,
    domain: (f64, f64),
    rms_mm: f64,
    max_mm: f64,
    points: usize,
    /// The pieces the arc length is computed on: the panels the adaptive quadrature accepted
    /// over the domain, so that a tick integrates only within the piece it is in, at the
    /// accuracy that piece was validated for (one global panel width, set by the curve's
    /// worst stretch, made a wild fit 10⁴ times slower per tick: docs/hardening.md, finding 8).
    pieces: ArcPieces,
}

/// Breakpoints, widths and cumulative arc lengths of [`PolynomialFit`]'s pieces.
#[derive(Debug, Clone, PartialEq, Default)]
struct ArcPieces {
    /// Start of piece k, mm of u; `start[0]` is the domain's start. Piece k ends at
    /// `start[k + 1]`, the last at the domain's end (the end pieces extend beyond it).
    start: Vec<f64>,
    /// Arc length from the domain's start to `start[k]`, mm.
    cumulative: Vec<f64>,
    /// Width below which one 8-point rule in piece k is accurate to round-off: a quarter of
    /// the piece for a validated panel (the rule's error there is 4⁻¹⁶ of the tolerance the
    /// panel passed), 0 for a panel the quadrature's depth cap cut off (always adaptive).
    panel: Vec<f64>,
}

/// Upper-triangular factor R of a growing matrix, updated one row at a time by Givens
/// rotations: the first `triangular` columns are reduced, the others carried along.
struct StreamingQr {
    triangular: usize,
    cols: usize,
    r: [[f64; MAX_COLS]; MAX_TERMS],
}

impl StreamingQr {
    fn new(triangular: usize, cols: usize) -> Self {
        StreamingQr {
            triangular,
            cols,
            r: [[0.0; MAX_COLS]; MAX_TERMS],
        }
    }

    fn push(&mut self, mut row: [f64; MAX_COLS]) {
        for j in 0..self.triangular {
            let b = row[j];
            if b == 0.0 {
                continue;
            }
            let a = self.r[j][j];
            // Plain sqrt, not hypot: the reduced columns are t^j ∈ [−1, 1] (R's diagonal grows
            // like √n) or centred coordinates, whose squares overflow only beyond 1e150 mm
            // (which then surfaces as a non-finite error).
            let rho = (a * a + b * b).sqrt();
            let (c, s) = (a / rho, b / rho);
            let cols = self.cols;
            for (x, y) in self.r[j][j..cols].iter_mut().zip(&mut row[j..cols]) {
                let (a0, b0) = (*x, *y);
                *x = c * a0 + s * b0;
                *y = c * b0 - s * a0;
            }
        }
    }
}

impl PolynomialFit {
    /// Fits the points; see [`super::fit_polynomial`].
    ///
    /// `axis`: the direction u is measured along (normalised here). Default: the points' first
    /// principal direction (the right singular vector of the centred points' largest singular
    /// value), signed so that u increases from the first point to the last (if they have the
    /// same u, so that the largest component is positive).
    ///
    /// Exactness: points on a polynomial graph over the axis, X = (u, f(u), g(u)) in axis
    /// coordinates with deg f, g ≤ degree, are recovered to round-off (~1e-12 mm). Note that
    /// the principal direction of such points is in general tilted from the graph's own axis
    /// (unless they are symmetric about it), and over a tilted axis the curve is no polynomial:
    /// give `axis` to recover a known graph exactly.
    ///
    /// Refusals: a degree outside 1..=5; non-finite points or axis; a zero axis; fewer distinct
    /// points than degree + 1; positions along the axis that span less than 1e-6 mm, have fewer
    /// than degree + 1 distinct values, or cluster so that the condition number exceeds 1e12.
    pub fn fit(
        points: &[Vector3<f64>],
        degree: u32,
        axis: Option<Vector3<f64>>,
    ) -> Result<PolynomialFit, PathError> {
        if !(1..=MAX_DEGREE).contains(&degree) {
            return Err(PathError::DegreeOutOfRange(degree));
        }
        let terms = degree as usize + 1;
        check_finite_points(points)?;
        let kind = || format!("degree-{degree} polynomial");
        if points.len() < terms || distinct_up_to(points, terms) < terms {
            return Err(PathError::TooFewPoints {
                kind: kind(),
                needed: terms,
                got: points.len(),
                distinct: distinct_count(points),
            });
        }
        let n = points.len() as f64;
        let centroid = points.iter().sum::<Vector3<f64>>() / n;
        let axis = Self::unit_axis(axis, points, &centroid)?;
        let mut u_min = f64::INFINITY;
        let mut u_max = f64::NEG_INFINITY;
        for p in points {
            let u = p.dot(&axis);
            u_min = u_min.min(u);
            u_max = u_max.max(u);
        }
        let range = u_max - u_min;
        let not_spread = |distinct_u: usize| PathError::NotSpreadAlongAxis {
            axis: [axis.x, axis.y, axis.z],
            degree,
            needed: terms,
            distinct_u,
            range_mm: range,
        };
        if !range.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the points' range along the axis ({range} mm)"),
            });
        }
        if range < MIN_RANGE_MM.max(1e-12 * u_min.abs().max(u_max.abs())) {
            return Err(not_spread(1));
        }
        let center = 0.5 * (u_min + u_max);
        let half_range = 0.5 * range;
        let inverse_half = 1.0 / half_range;
        let t_of = |p: &Vector3<f64>| (p.dot(&axis) - center) * inverse_half;

        // Distinct positions, counted up to `terms`, and the streamed QR in one pass.
        let mut distinct_t: Vec<f64> = Vec::with_capacity(terms);
        let mut qr = StreamingQr::new(terms, terms + 3);
        for p in points {
            let t = t_of(p);
            if distinct_t.len() < terms && distinct_t.iter().all(|&s| (s - t).abs() > DISTINCT_T) {
                distinct_t.push(t);
            }
            let mut row = [0.0; MAX_COLS];
            let mut power = 1.0;
            for slot in row.iter_mut().take(terms) {
                *slot = power;
                power *= t;
            }
            let q = p - centroid;
            row[terms] = q.x;
            row[terms + 1] = q.y;
            row[terms + 2] = q.z;
            qr.push(row);
        }
        if distinct_t.len() < terms {
            return Err(not_spread(distinct_t.len()));
        }
        let r = DMatrix::from_fn(terms, terms, |i, j| if j >= i { qr.r[i][j] } else { 0.0 });
        let condition = Self::condition_number(&r);
        if condition.is_nan() || condition > MAX_CONDITION {
            return Err(PathError::IllConditioned { degree, condition });
        }
        let rhs = DMatrix::from_fn(terms, 3, |i, k| qr.r[i][terms + k]);
        let solution = r
            .solve_upper_triangular(&rhs)
            .ok_or(PathError::SingularSystem {
                what: "polynomial least-squares",
            })?;
        let mut coefficients = [Vector3::zeros(); MAX_TERMS];
        for (j, c) in coefficients.iter_mut().enumerate().take(terms) {
            *c = Vector3::new(solution[(j, 0)], solution[(j, 1)], solution[(j, 2)]);
        }
        coefficients[0] += centroid;
        if coefficients.iter().any(|c| !super::is_finite(c)) {
            return Err(PathError::NonFinite {
                what: "the fitted coefficients (coordinates too large?)".into(),
            });
        }
        let mut first = [Vector3::zeros(); MAX_TERMS];
        for j in 0..degree as usize {
            first[j] = coefficients[j + 1] * ((j + 1) as f64 * inverse_half);
        }
        let mut fit = PolynomialFit {
            degree,
            coefficients,
            first,
            center,
            half_range,
            inverse_half,
            axis,
            domain: (u_min, u_max),
            rms_mm: 0.0,
            max_mm: 0.0,
            points: points.len(),
            pieces: ArcPieces::default(),
        };
        fit.measure_residuals(points);
        fit.pieces = fit.arc_pieces(u_min, u_max)?;
        Ok(fit)
    }

    /// The fit's axis: `axis` made a unit vector (refused when not finite or zero), or the
    /// points' principal direction about their `centroid`.
    fn unit_axis(
        axis: Option<Vector3<f64>>,
        points: &[Vector3<f64>],
        centroid: &Vector3<f64>,
    ) -> Result<Vector3<f64>, PathError> {
        let axis = match axis {
            Some(a) => {
                let norm = a.norm();
                if !norm.is_finite() {
                    return Err(PathError::NonFinite {
                        what: format!(
                            "the fit axis ({}, {}, {})",
                            crate::profile::number(a.x),
                            crate::profile::number(a.y),
                            crate::profile::number(a.z)
                        ),
                    });
                }
                if norm < 1e-300 {
                    return Err(PathError::InvalidAxis([a.x, a.y, a.z]));
                }
                a / norm
            }
            None => principal_direction(points, centroid).ok_or_else(|| PathError::NonFinite {
                what: "the points' principal direction (coordinates too large?)".into(),
            })?,
        };
        Ok(axis)
    }

    /// The condition number of the triangular factor `r` (+∞ when its SVD fails).
    fn condition_number(r: &DMatrix<f64>) -> f64 {
        match r
            .clone()
            .try_svd(false, false, f64::EPSILON, SVD_ITERATIONS)
        {
            Some(svd) => {
                let (s_max, s_min) = svd
                    .singular_values
                    .iter()
                    .fold((0.0f64, f64::INFINITY), |(hi, lo), &s| {
                        (hi.max(s), lo.min(s))
                    });
                s_max / s_min
            }
            None => f64::INFINITY,
        }
    }

    /// The rms and largest distance of `points` from the curve, each at its own axial
    /// position, mm.
    fn measure_residuals(&mut self, points: &[Vector3<f64>]) {
        let (axis, n) = (self.axis, points.len() as f64);
        let mut sum_sq = 0.0;
        let mut max_sq = 0.0f64;
        for p in points {
            let e = (self.point(p.dot(&axis)) - p).norm_squared();
            sum_sq += e;
            max_sq = max_sq.max(e);
        }
        self.rms_mm = (sum_sq / n).sqrt();
        self.max_mm = max_sq.sqrt();
    }

    /// The arc-length table on [`u_min`, `u_max`]: each quadrature panel's start, the arc
    /// before it and its quarter width where it converged; refuses a length that is not finite.
    fn arc_pieces(&self, u_min: f64, u_max: f64) -> Result<ArcPieces, PathError> {
        let mut pieces = ArcPieces::default();
        let mut arc = 0.0;
        let noise = self.speed_noise(u_min, u_max);
        let whole = quadrature::adaptive_each(&|u| self.speed(u), u_min, u_max, noise, |panel| {
            pieces.start.push(panel.lo);
            pieces.cumulative.push(arc);
            pieces.panel.push(if panel.converged {
                0.25 * (panel.hi - panel.lo)
            } else {
                0.0
            });
            arc += panel.value;
        });
        if !whole.value.is_finite() || pieces.start.is_empty() {
            return Err(PathError::NonFinite {
                what: format!("the fitted curve's length ({} mm)", whole.value),
            });
        }
        Ok(pieces)
    }

    /// The polynomial degree.
    pub fn degree(&self) -> u32 {
        self.degree
    }

    /// The unit fit axis: u = p·axis.
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// m, the middle of the u range (mm): t = (u − m)/h.
    pub fn center(&self) -> f64 {
        self.center
    }

    /// h, half the u range (mm).
    pub fn half_range(&self) -> f64 {
        self.half_range
    }

    /// Coefficients c_0 … c_degree of X in the scaled variable t (mm): X = Σ c_j t^j.
    pub fn coefficients(&self) -> &[Vector3<f64>] {
        &self.coefficients[..=self.degree as usize]
    }

    /// RMS distance between the points and their fitted points X(u_i), mm.
    pub fn rms_mm(&self) -> f64 {
        self.rms_mm
    }

    /// Largest such distance, mm.
    pub fn max_mm(&self) -> f64 {
        self.max_mm
    }

    /// Points fitted.
    pub fn points(&self) -> usize {
        self.points
    }

    /// [min u_i, max u_i], mm.
    pub fn domain(&self) -> (f64, f64) {
        self.domain
    }

    #[inline]
    fn t(&self, u: f64) -> f64 {
        (u - self.center) * self.inverse_half
    }

    /// X(u), mm.
    pub fn point(&self, u: f64) -> Vector3<f64> {
        let t = self.t(u);
        let mut x = self.coefficients[self.degree as usize];
        for c in self.coefficients[..self.degree as usize].iter().rev() {
            x = x * t + c;
        }
        x
    }

    /// dX/du.
    pub fn derivative(&self, u: f64) -> Vector3<f64> {
        self.eval(u).1
    }

    /// d²X/du², 1/mm.
    pub fn second_derivative(&self, u: f64) -> Vector3<f64> {
        self.eval(u).2
    }

    /// X, dX/du, d²X/du² by one Horner pass.
    #[inline]
    pub(crate) fn eval(&self, u: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let t = self.t(u);
        let d = self.degree as usize;
        let mut x = self.coefficients[d];
        let mut dx = Vector3::zeros();
        let mut ddx = Vector3::zeros();
        for c in self.coefficients[..d].iter().rev() {
            ddx = ddx * t + dx * 2.0;
            dx = dx * t + x;
            x = x * t + c;
        }
        let ih = self.inverse_half;
        (x, dx * ih, ddx * (ih * ih))
    }

    /// |dX/du|.
    #[inline]
    pub(crate) fn speed(&self, u: f64) -> f64 {
        let t = self.t(u);
        let d = self.degree as usize;
        let mut v = self.first[d - 1];
        for c in self.first[..d - 1].iter().rev() {
            v = v * t + c;
        }
        v.norm()
    }

    /// How exactly any quadrature can know the arc length between u_a and u_b (mm): the
    /// round-off of the speed (`speed_noise`) times the width. Below 1e-12 mm for
    /// well-conditioned fits (the demo's: 3.2e-13); 9.6e-7 mm on the fuzzer's wild quintic
    /// (docs/hardening.md, finding 8), whose terms cancel 10⁶-fold.
    pub fn arc_round_off_mm(&self, u_a: f64, u_b: f64) -> f64 {
        let (lo, hi) = (u_a.min(u_b), u_a.max(u_b));
        self.speed_noise(lo, hi) * (hi - lo)
    }

    /// The round-off of [`Self::speed`] over [lo, hi], mm/mm: one ulp of the largest terms,
    /// ε·Σ|a_j||t|^j, a_j the coefficients of dX/du in t. A Horner-style worst-case bound,
    /// 4(d+1) times this (cf. Higham, *Accuracy and Stability*, eq. 5.3), taken as the
    /// quadrature's noise floor let truncation errors of 6e-7 mm through on the fuzz fit of
    /// `tests/data/fuzz_slow_cusp.toml`, against 4e-9 mm with one ulp (docs/hardening.md,
    /// finding 8). It matters only where the terms cancel: on that fit they are 10⁶ times the
    /// speed, and no quadrature can be more exact than they allow.
    pub(crate) fn speed_noise(&self, lo: f64, hi: f64) -> f64 {
        let d = self.degree as usize;
        let tau = self.t(lo).abs().max(self.t(hi).abs()).max(1.0);
        let mut sum = 0.0;
        let mut power = 1.0;
        for c in &self.first[..d] {
            sum += c.norm() * power;
            power *= tau;
        }
        f64::EPSILON * sum
    }

    /// Global nearest point over the domain.
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        let count = SAMPLES_PER_DEGREE * self.degree as usize + 1;
        let (a, b) = self.domain;
        let step = (b - a) / (count - 1) as f64;
        let sample = |k: usize| {
            if k + 1 >= count {
                b
            } else {
                a + step * k as f64
            }
        };
        nearest::closest(&|u| self.eval(u), &sample, count, p)
    }
}

impl Pieces for PolynomialFit {
    #[inline]
    fn locate(&self, u: f64, hint: usize) -> usize {
        super::locate_piece(&self.pieces.start, self.pieces.start.len(), u, hint)
    }
    #[inline]
    fn piece_range(&self, i: usize) -> (f64, f64) {
        let start = &self.pieces.start;
        let lo = if i == 0 { f64::NEG_INFINITY } else { start[i] };
        let hi = start.get(i + 1).copied().unwrap_or(f64::INFINITY);
        (lo, hi)
    }
    #[inline]
    fn speed_in(&self, _i: usize, u: f64) -> f64 {
        self.speed(u)
    }
    #[inline]
    fn speed_noise(&self, _i: usize, lo: f64, hi: f64) -> f64 {
        PolynomialFit::speed_noise(self, lo, hi)
    }
    #[inline]
    fn panel(&self, i: usize) -> f64 {
        self.pieces.panel[i]
    }
    #[inline]
    fn cumulative(&self, k: usize) -> f64 {
        self.pieces.cumulative[k]
    }
    #[inline]
    fn eval_in(&self, _i: usize, u: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        self.eval(u)
    }
}

/// First principal direction of the points: streamed Givens QR of the centred points
/// (n × 3 → R, 3 × 3), then the SVD of R, whose right singular vectors are those of the
/// centred points. Signed so that u increases from the first point to the last.
fn principal_direction(points: &[Vector3<f64>], centroid: &Vector3<f64>) -> Option<Vector3<f64>> {
    let mut qr = StreamingQr::new(3, 3);
    for p in points {
        let q = p - centroid;
        let mut row = [0.0; MAX_COLS];
        row[0] = q.x;
        row[1] = q.y;
        row[2] = q.z;
        qr.push(row);
    }
    let r = Matrix3::from_fn(|i, j| if j >= i { qr.r[i][j] } else { 0.0 });
    if r.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let svd = r.try_svd(false, true, f64::EPSILON, SVD_ITERATIONS)?;
    let v_t = svd.v_t?;
    let mut best = 0;
    for k in 1..3 {
        if svd.singular_values[k] > svd.singular_values[best] {
            best = k;
        }
    }
    let axis: Vector3<f64> = v_t.row(best).transpose();
    let (first, last) = (points[0], points[points.len() - 1]);
    let along = (last - first).dot(&axis);
    let flip = if along != 0.0 {
        along < 0.0
    } else {
        let k = axis.iamax();
        axis[k] < 0.0
    };
    Some(if flip { -axis } else { axis })
}

#[cfg(test)]
mod tests;
