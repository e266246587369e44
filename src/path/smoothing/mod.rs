//! The cubic smoothing spline: Reinsch's algorithm, with the smoothing chosen by generalised
//! cross-validation or by the laser's noise.
//!
//! Given knots t_1 < … < t_n (mm) and data y_i (one or more columns, mm), the smoothing spline
//! g minimises Σ_i (y_i − g(t_i))² + λ ∫ g''(t)² dt (λ in mm³ when t and y are in mm). It is a
//! natural cubic spline with a knot at every t_i (Reinsch 1967; Green & Silverman,
//! *Nonparametric Regression and Generalized Linear Models*, ch. 2), found from the banded
//! system (R + λ QᵀQ) γ = Qᵀy, g = y − λ Q γ, where γ are g'' at the interior knots
//! (g'' = 0 at both ends), Q is n × (n − 2) with three entries per column and R is the
//! (n − 2)² tridiagonal Gram matrix of the hat functions. The pentadiagonal M = R + λ QᵀQ is
//! factored as L D Lᵀ in O(n); the entries of M⁻¹ within its band, which the influence
//! matrix A(λ) (g = A y) needs for its trace and diagonal, follow from the factors by the
//! recursion of Hutchinson & de Hoog (1985), also O(n). scipy's `make_smoothing_spline`
//! minimises the same functional (tests/smoothing.rs compares both).
//!
//! Written here rather than taken from a crate: the `csaps` crate implements de Boor's
//! smoothing spline with a parameter p ∈ [0, 1] but neither the trace of A (so neither GCV
//! nor the effective degrees of freedom) nor a noise-matched choice, and it brings `ndarray`
//! and `sprs`; the algorithm is 200 lines on top of what `spline.rs` already has.
//!
//! λ → 0 gives the natural interpolating spline, λ → ∞ the least-squares straight line.
//!
//! [`Smoother::periodic`] solves the same problem round a closed profile (every index cyclic,
//! `periodic.rs`); the choice of λ (`choice.rs`) serves both.

mod choice;

use super::pentadiagonal::Factors;
use super::periodic::{Cyclic, CyclicFactors};
use super::PathError;

/// How the smoothing λ is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Smoothing {
    /// Generalised cross-validation: λ minimises V(λ) = n·RSS / (n − tr A)² (Craven & Wahba
    /// 1979), with RSS summed over the columns (one λ for every coordinate of a curve).
    Gcv,
    /// λ such that the residual rms, √(RSS / n) (the 3-D distance for a curve), equals this
    /// noise, mm (Reinsch's criterion). RSS(λ) increases with λ, so the λ is unique. (The
    /// "unbiased" RSS = σ²(n − tr A) was tried and dropped: for a smoother without bias it
    /// holds for every small λ alike, and on examples/blade-scan it picked λ 0.05 for one
    /// section and 20 for its neighbour.) 0 gives the interpolating spline.
    Noise {
        /// The measurement noise, mm (≥ 0).
        rms_mm: f64,
    },
    /// This λ, mm³ (≥ 0).
    Lambda(f64),
}

impl Smoothing {
    /// The criterion's name in `summary.json`: "gcv", "noise", "lambda".
    pub fn name(&self) -> &'static str {
        match self {
            Smoothing::Gcv => "gcv",
            Smoothing::Noise { .. } => "noise",
            Smoothing::Lambda(_) => "lambda",
        }
    }
}

/// One solution of the smoothing problem at one λ.
#[derive(Debug, Clone, PartialEq)]
pub struct Smoothed {
    /// λ used, mm³.
    pub lambda: f64,
    /// g(t_i) per column.
    pub values: Vec<Vec<f64>>,
    /// g''(t_i) per column, 1/mm (zero at both ends of an open profile).
    pub second: Vec<Vec<f64>>,
    /// Residual sum of squares over every column, mm² (over the knots counted:
    /// [`Smoother::counting`]).
    pub rss: f64,
    /// tr A(λ): the effective degrees of freedom, from n (interpolation) down to 2 (a line)
    /// (Σ A_ii over the knots counted).
    pub effective_dof: f64,
    /// A_ii, the leverage of each point: the leave-one-out residual is (y_i − g_i)/(1 − A_ii).
    pub leverage: Vec<f64>,
    /// 1 − A_ii, computed directly (no cancellation where A_ii is near 1).
    pub free: Vec<f64>,
    /// Whether [`Smoother::fit`] stopped at the top of its λ range
    /// ([`Smoother::lambda_range`]): the criterion asked for more smoothing than searched.
    /// For n above about 200 points that curve is not yet the straight line (the smallest
    /// penalty eigenvalue falls as n⁻⁴).
    pub at_limit: bool,
    /// V(λ) = n·RSS / (n − tr A)², mm² (+∞ at interpolation, where n = tr A).
    pub gcv: f64,
}

/// Reinsch's smoother on fixed knots; see the module docs.
#[derive(Debug, Clone)]
pub struct Smoother {
    h: Vec<f64>,
    /// The knots whose residuals count in RSS, tr A and V (all by default).
    counted: std::ops::Range<usize>,
    /// R: diagonal and first off-diagonal (m = n − 2 rows).
    r0: Vec<f64>,
    r1: Vec<f64>,
    /// QᵀQ: diagonal, first and second off-diagonals.
    q0: Vec<f64>,
    q1: Vec<f64>,
    q2: Vec<f64>,
    /// The cyclic system of a closed profile (`periodic.rs`); the banded fields are then empty.
    cyclic: Option<Cyclic>,
}

impl Smoother {
    /// The smoother on `knots` (mm), which must be finite and strictly increasing, n ≥ 2.
    pub fn new(knots: &[f64]) -> Result<Smoother, PathError> {
        let n = knots.len();
        if n < 2 {
            return Err(PathError::TooFewPoints {
                kind: "smoothing spline".into(),
                needed: 2,
                got: n,
                distinct: n,
            });
        }
        let h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        if let Some(i) = h.iter().position(|&hi| !(hi.is_finite() && hi > 0.0)) {
            return Err(PathError::NonFinite {
                what: format!(
                    "the smoothing spline's knot spacing {} at knot {i} (knots must increase)",
                    h[i]
                ),
            });
        }
        let m = n - 2;
        let inv: Vec<f64> = h.iter().map(|hi| 1.0 / hi).collect();
        // Column j of Q (knot j + 1): rows j, j + 1, j + 2 hold
        // 1/h_j, −1/h_j − 1/h_{j+1}, 1/h_{j+1}.
        let col = |j: usize| [inv[j], -inv[j] - inv[j + 1], inv[j + 1]];
        let mut r0 = vec![0.0; m];
        let mut r1 = vec![0.0; m.saturating_sub(1)];
        let mut q0 = vec![0.0; m];
        let mut q1 = vec![0.0; m.saturating_sub(1)];
        let mut q2 = vec![0.0; m.saturating_sub(2)];
        for j in 0..m {
            r0[j] = (h[j] + h[j + 1]) / 3.0;
            let c = col(j);
            q0[j] = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            if j + 1 < m {
                r1[j] = h[j + 1] / 6.0;
                let d = col(j + 1);
                // rows j + 1, j + 2 are shared
                q1[j] = c[1] * d[0] + c[2] * d[1];
            }
            if j + 2 < m {
                let d = col(j + 2);
                q2[j] = c[2] * d[0];
            }
        }
        Ok(Smoother {
            counted: 0..n,
            h,
            r0,
            r1,
            q0,
            q1,
            q2,
            cyclic: None,
        })
    }

    /// The periodic smoother of a closed profile (`periodic.rs`): knots t_0 < … < t_{n−1}
    /// (mm, finite, strictly increasing, n ≥ 3) round a curve of period `period_mm`, so that
    /// the closing spacing t_0 + period − t_{n−1} must be > 0 too. The spline is periodic and
    /// C² across the seam; λ → ∞ gives the constant (the mean), tr A → 1.
    pub fn periodic(knots: &[f64], period_mm: f64) -> Result<Smoother, PathError> {
        let n = knots.len();
        if n < 3 {
            return Err(PathError::TooFewPoints {
                kind: "closed smoothing spline".into(),
                needed: 3,
                got: n,
                distinct: n,
            });
        }
        let mut h: Vec<f64> = knots.windows(2).map(|w| w[1] - w[0]).collect();
        h.push(knots[0] + period_mm - knots[n - 1]);
        if let Some(i) = h.iter().position(|&hi| !(hi.is_finite() && hi > 0.0)) {
            return Err(PathError::NonFinite {
                what: format!(
                    "the closed smoothing spline's knot spacing {} at knot {i} (knots must increase, and the period exceed their span)",
                    h[i]
                ),
            });
        }
        Ok(Smoother {
            counted: 0..n,
            h: h.clone(),
            r0: Vec::new(),
            r1: Vec::new(),
            q0: Vec::new(),
            q1: Vec::new(),
            q2: Vec::new(),
            cyclic: Some(Cyclic::new(h)),
        })
    }

    /// Whether this is the periodic smoother of a closed profile.
    pub fn is_periodic(&self) -> bool {
        self.cyclic.is_some()
    }

    /// The smoother whose criteria count only the knots in `range` (clamped to the knots):
    /// RSS, tr A and V(λ) over them, n their number. For points added beyond the data to
    /// steer the ends ([`super::smoothing_spline::Ends::Extended`]): they shape the curve but
    /// are no measurement.
    pub fn counting(mut self, range: std::ops::Range<usize>) -> Smoother {
        let n = self.len();
        self.counted = range.start.min(n)..range.end.min(n).max(range.start.min(n));
        self
    }

    /// Number of knots.
    pub fn len(&self) -> usize {
        match self.cyclic {
            Some(_) => self.h.len(),
            None => self.h.len() + 1,
        }
    }

    /// Never true: a smoother has at least two knots.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The smoothing spline of `columns` (each of [`Smoother::len`] values) at this λ ≥ 0.
    /// Refuses a λ that is negative or not finite and columns of the wrong length.
    pub fn solve(&self, lambda: f64, columns: &[&[f64]]) -> Result<Smoothed, PathError> {
        self.solve_with(lambda, columns, true)
    }

    /// The solution at λ without the influence matrix (`leverage`, `free` empty,
    /// `effective_dof` and `gcv` NaN): the periodic interpolating spline's route.
    pub(crate) fn solve_plain(
        &self,
        lambda: f64,
        columns: &[&[f64]],
    ) -> Result<Smoothed, PathError> {
        self.solve_with(lambda, columns, false)
    }

    /// [`Smoother::solve`], the influence matrix's diagonal only when `influence` (otherwise
    /// `leverage`, `free`, `effective_dof` and `gcv` are left empty or NaN).
    fn solve_with(
        &self,
        lambda: f64,
        columns: &[&[f64]],
        influence: bool,
    ) -> Result<Smoothed, PathError> {
        let n = self.len();
        if !(lambda.is_finite() && lambda >= 0.0) {
            return Err(PathError::NonFinite {
                what: format!("the smoothing λ ({lambda} mm³; it must be finite and ≥ 0)"),
            });
        }
        if let Some(c) = columns.iter().find(|c| c.len() != n) {
            return Err(PathError::TooFewPoints {
                kind: "smoothing spline column".into(),
                needed: n,
                got: c.len(),
                distinct: c.len(),
            });
        }
        let (values, second, factors) = match &self.cyclic {
            None => {
                let (values, second, factors) = self.open_solve(lambda, columns)?;
                (values, second, Solved::Open(factors))
            }
            Some(c) => {
                let f = c.factor(lambda)?;
                let mut values = Vec::with_capacity(columns.len());
                let mut second = Vec::with_capacity(columns.len());
                for y in columns {
                    let mut gamma = c.qt(y);
                    f.solve_in_place(&mut gamma);
                    values.push(c.values(lambda, y, &gamma));
                    second.push(gamma);
                }
                (values, second, Solved::Cyclic(c, f))
            }
        };
        let rss: f64 = columns
            .iter()
            .zip(&values)
            .map(|(y, g)| {
                y[self.counted.clone()]
                    .iter()
                    .zip(&g[self.counted.clone()])
                    .map(|(a, b)| (a - b) * (a - b))
                    .sum::<f64>()
            })
            .sum();
        if !influence {
            return Ok(Smoothed {
                lambda,
                values,
                second,
                rss,
                effective_dof: f64::NAN,
                leverage: Vec::new(),
                free: Vec::new(),
                gcv: f64::NAN,
                at_limit: false,
            });
        }
        let free = match &factors {
            Solved::Open(f) => self.influence(lambda, f),
            Solved::Cyclic(c, f) => c.free(lambda, f),
        };
        // A is a smoother: 0 ≤ A_ii ≤ 1. Outside that (by more than round-off) the banded
        // system was too ill-conditioned at this λ (knots nearly coincident): refuse the λ
        if free
            .iter()
            .any(|f| !(f.is_finite() && *f >= -1e-9 && *f <= 1.0 + 1e-9))
        {
            return Err(PathError::SingularSystem {
                what: "smoothing spline's (knots too close for this λ)",
            });
        }
        let leverage: Vec<f64> = free.iter().map(|f| 1.0 - f).collect();
        let effective_dof: f64 = leverage[self.counted.clone()].iter().sum();
        let n_f = self.counted.len() as f64;
        let denom = n_f - effective_dof;
        let gcv = if denom > 0.0 {
            n_f * rss / (denom * denom)
        } else {
            f64::INFINITY
        };
        if !(rss.is_finite() && effective_dof.is_finite()) {
            return Err(PathError::NonFinite {
                what: format!("the smoothing spline at λ = {lambda} mm³"),
            });
        }
        Ok(Smoothed {
            lambda,
            values,
            second,
            rss,
            effective_dof,
            leverage,
            free,
            gcv,
            at_limit: false,
        })
    }

    /// The open system's g and g'' per column at λ, and its factors.
    #[allow(clippy::type_complexity)]
    fn open_solve(
        &self,
        lambda: f64,
        columns: &[&[f64]],
    ) -> Result<(Vec<Vec<f64>>, Vec<Vec<f64>>, Factors), PathError> {
        let n = self.len();
        let m = n - 2;
        let factors = self.factor(lambda)?;
        let mut values = Vec::with_capacity(columns.len());
        let mut second = Vec::with_capacity(columns.len());
        for y in columns {
            // Qᵀy: δ_{j+1} − δ_j, δ_i = (y_{i+1} − y_i)/h_i.
            let mut gamma: Vec<f64> = (0..m)
                .map(|j| (y[j + 2] - y[j + 1]) / self.h[j + 1] - (y[j + 1] - y[j]) / self.h[j])
                .collect();
            factors.solve_in_place(&mut gamma);
            let mut g = y.to_vec();
            for (j, &gj) in gamma.iter().enumerate() {
                let s = lambda * gj;
                g[j] -= s / self.h[j];
                g[j + 1] += s * (1.0 / self.h[j] + 1.0 / self.h[j + 1]);
                g[j + 2] -= s / self.h[j + 1];
            }
            let mut full = Vec::with_capacity(n);
            full.push(0.0);
            full.extend_from_slice(&gamma);
            full.push(0.0);
            values.push(g);
            second.push(full);
        }
        Ok((values, second, factors))
    }

    /// L D Lᵀ of M = R + λ QᵀQ.
    fn factor(&self, lambda: f64) -> Result<Factors, PathError> {
        Factors::new(
            self.r0.len(),
            |i| self.r0[i] + lambda * self.q0[i],
            |i| self.r1[i] + lambda * self.q1[i],
            |i| lambda * self.q2[i],
        )
    }

    /// tr A and the diagonal of A, from the band of M⁻¹ (Hutchinson & de Hoog 1985):
    /// A = I − λ Q M⁻¹ Qᵀ.
    fn influence(&self, lambda: f64, f: &Factors) -> Vec<f64> {
        let n = self.len();
        let m = n - 2;
        let (s0, s1, s2) = f.band_inverse();
        let band = |j: usize, k: usize| -> f64 {
            let (lo, hi) = if j <= k { (j, k) } else { (k, j) };
            match hi - lo {
                0 => s0[lo],
                1 => s1[lo],
                2 => s2[lo],
                _ => 0.0,
            }
        };
        let inv: Vec<f64> = self.h.iter().map(|hi| 1.0 / hi).collect();
        // Row i of Q: columns i − 2 (1/h_{i−1}), i − 1 (−1/h_{i−1} − 1/h_i), i (1/h_i), within 0..m.
        // 1 − A_ii = λ (Q M⁻¹ Qᵀ)_ii, kept as computed (1 − A_ii recomputed from A_ii would
        // cancel where A_ii is near 1)
        let mut free = Vec::with_capacity(n);
        for i in 0..n {
            let mut entries: [(usize, f64); 3] = [(usize::MAX, 0.0); 3];
            if i >= 2 {
                entries[0] = (i - 2, inv[i - 1]);
            }
            if i >= 1 && i - 1 < m {
                entries[1] = (i - 1, -inv[i - 1] - inv[i]);
            }
            if i < m {
                entries[2] = (i, inv[i]);
            }
            let mut quad = 0.0;
            for &(j, qj) in entries.iter().filter(|e| e.0 != usize::MAX) {
                for &(k, qk) in entries.iter().filter(|e| e.0 != usize::MAX) {
                    quad += qj * qk * band(j, k);
                }
            }
            free.push(lambda * quad);
        }
        free
    }
}

/// The factors one solve left, for the influence matrix.
enum Solved<'a> {
    Open(Factors),
    Cyclic(&'a Cyclic, CyclicFactors),
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// The dense route: A = (I + λ Q R⁻¹ Qᵀ)⁻¹, the same problem solved without bands, and
    /// the condition number of I + λ Q R⁻¹ Qᵀ (the dense route's own error is about ε times
    /// it: 1e-8 at n = 3, λ = 1e4, where the banded solution matches exact rational arithmetic
    /// to 1e-16).
    fn dense(t: &[f64], y: &[f64], lambda: f64) -> (DVector<f64>, DMatrix<f64>, f64) {
        let n = t.len();
        let m = n - 2;
        let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let mut q = DMatrix::zeros(n, m);
        let mut r = DMatrix::zeros(m, m);
        for j in 0..m {
            q[(j, j)] = 1.0 / h[j];
            q[(j + 1, j)] = -1.0 / h[j] - 1.0 / h[j + 1];
            q[(j + 2, j)] = 1.0 / h[j + 1];
            r[(j, j)] = (h[j] + h[j + 1]) / 3.0;
            if j + 1 < m {
                r[(j, j + 1)] = h[j + 1] / 6.0;
                r[(j + 1, j)] = h[j + 1] / 6.0;
            }
        }
        let k = &q * r.try_inverse().unwrap() * q.transpose();
        let system = DMatrix::identity(n, n) + k * lambda;
        let sv = system.clone().singular_values();
        let condition = sv.max() / sv.min();
        let lu = system.lu();
        let g = lu.solve(&DVector::from_column_slice(y)).unwrap();
        let a = lu.try_inverse().unwrap();
        (g, a, condition)
    }

    fn data(n: usize) -> (Vec<f64>, Vec<f64>) {
        // uneven knots and a wiggly signal with deterministic "noise"
        let t: Vec<f64> = (0..n)
            .map(|i| {
                let x = i as f64;
                x + 0.3 * (1.7 * x).sin()
            })
            .collect();
        let y: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, x)| (0.3 * x).sin() * 5.0 + 0.05 * ((i * 7919 % 13) as f64 - 6.0))
            .collect();
        (t, y)
    }

    #[test]
    fn banded_solution_trace_and_leverage_match_the_dense_route() {
        for &n in &[3usize, 4, 5, 12, 40] {
            let (t, y) = data(n);
            let s = Smoother::new(&t).unwrap();
            for &lambda in &[0.0, 1e-3, 0.7, 30.0, 1e4] {
                let fit = s.solve(lambda, &[&y]).unwrap();
                let (g, a, condition) = dense(&t, &y, lambda);
                let tol = 1e-14 * condition.max(1e2);
                for i in 0..n {
                    let e = (fit.values[0][i] - g[i]).abs();
                    assert!(
                        e < 5.0 * tol,
                        "n {n} λ {lambda} i {i}: {e:e} (cond {condition:e})"
                    );
                    let e = (fit.leverage[i] - a[(i, i)]).abs();
                    assert!(e < tol, "n {n} λ {lambda}: {e:e}");
                }
                let e = (fit.effective_dof - a.trace()).abs();
                assert!(e < n as f64 * tol, "n {n} λ {lambda}: {e:e}");
            }
        }
    }

    #[test]
    fn the_curve_is_a_natural_spline_with_those_second_derivatives() {
        // C² at every knot: the slopes from both sides agree, given g and γ.
        let (t, y) = data(30);
        let s = Smoother::new(&t).unwrap();
        let fit = s.solve(2.0, &[&y]).unwrap();
        let (g, c) = (&fit.values[0], &fit.second[0]);
        for i in 1..29 {
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            let left = (g[i] - g[i - 1]) / h0 + h0 * (c[i - 1] + 2.0 * c[i]) / 6.0;
            let right = (g[i + 1] - g[i]) / h1 - h1 * (2.0 * c[i] + c[i + 1]) / 6.0;
            assert!((left - right).abs() < 1e-10, "knot {i}: {left} vs {right}");
        }
        // Reinsch's identity: the jumps of g''' are (y − g)/λ at each knot.
        for i in 1..29 {
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            let jump = (c[i + 1] - c[i]) / h1 - (c[i] - c[i - 1]) / h0;
            assert!((jump - (y[i] - g[i]) / 2.0).abs() < 1e-10, "knot {i}");
        }
    }

    #[test]
    fn limits_interpolation_and_the_line() {
        let (t, y) = data(25);
        let s = Smoother::new(&t).unwrap();
        let interp = s.solve(0.0, &[&y]).unwrap();
        assert!(interp.rss < 1e-24 && (interp.effective_dof - 25.0).abs() < 1e-9);
        let (_, hi) = s.lambda_range();
        let line = s.solve(hi, &[&y]).unwrap();
        assert!(
            (line.effective_dof - 2.0).abs() < 1e-6,
            "{}",
            line.effective_dof
        );
        assert!(line.second[0].iter().all(|c| c.abs() < 1e-9));
    }

    #[test]
    fn noise_rule_matches_the_rms_and_gcv_is_a_minimum() {
        let (t, y) = data(60);
        let s = Smoother::new(&t).unwrap();
        let fit = s.fit(Smoothing::Noise { rms_mm: 0.03 }, &[&y]).unwrap();
        assert!(((fit.rss / 60.0).sqrt() - 0.03).abs() < 1e-9);
        let gcv = s.fit(Smoothing::Gcv, &[&y]).unwrap();
        for f in [0.9, 0.99, 1.01, 1.1] {
            let v = s.solve(gcv.lambda * f, &[&y]).unwrap().gcv;
            assert!(v >= gcv.gcv * (1.0 - 1e-12), "λ·{f}: {v} < {}", gcv.gcv);
        }
    }

    #[test]
    fn refusals() {
        assert!(Smoother::new(&[0.0]).is_err());
        assert!(Smoother::new(&[0.0, 1.0, 1.0]).is_err());
        assert!(Smoother::new(&[0.0, f64::NAN]).is_err());
        let s = Smoother::new(&[0.0, 1.0, 2.0]).unwrap();
        assert!(s.solve(-1.0, &[&[0.0, 1.0, 0.0]]).is_err());
        assert!(s.solve(1.0, &[&[0.0, 1.0]]).is_err());
        assert!(s
            .fit(Smoothing::Noise { rms_mm: f64::NAN }, &[&[0.0, 1.0, 0.0]])
            .is_err());
    }
}
