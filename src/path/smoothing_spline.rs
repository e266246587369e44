//! The parametric cubic smoothing spline of a measured section: each coordinate smoothed with
//! one λ against the chord-length parameter of the points, the result a C² natural cubic
//! spline with a knot at every point (the same pieces, arc length and placement as
//! [`super::CubicSpline`]).
//!
//! Knots t_0 = 0, t_i = t_{i−1} + |p_i − p_{i−1}| (consecutive duplicates dropped first, as
//! for the interpolating spline). x(t), y(t), z(t) minimise Σ_i |p_i − X(t_i)|² + λ ∫ |X''|² dt
//! together (`smoothing/`): the residual is the 3-D distance, and λ (mm³) is chosen by
//! generalised cross-validation within the noise the points show (`noise.rs`: exact points get
//! λ = 0, the curve through them) or so that the residual rms equals the laser's noise.
//!
//! A closed profile ([`SmoothingSpline::fit_closed`], `closed.rs`) is smoothed round its seam:
//! the periodic spline, C² where the closing chord meets the first point.

use nalgebra::Vector3;

use super::smoothing::{Smoothed, Smoother, Smoothing};
use super::{consecutive_distinct_indices, noise, CubicSpline, PathError};

/// A smoothing spline and what its smoothing was; see the module docs.
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingSpline {
    spline: CubicSpline,
    rule: Smoothing,
    lambda_mm3: f64,
    effective_dof: f64,
    rms_mm: f64,
    max_mm: f64,
    at_limit: bool,
    noise_mm: Option<f64>,
    exact: bool,
}

/// What [`SmoothingSpline::fit`] gives beside the curve, for the outlier test: per knot, the
/// standardised residual and the leverage A_ii.
#[derive(Debug, Clone)]
pub(crate) struct Residuals {
    /// Index in the points given of each knot (consecutive duplicates dropped).
    pub kept_index: Vec<usize>,
    /// |p_i − X(t_i)| / √(1 − A_ii) per knot, mm: the standardised residual, whose variance
    /// is the noise's at every knot (the plain residual's is σ²(1 − A_ii)); +∞ where A_ii
    /// rounds to 1 and the point is off the curve.
    pub standardised_mm: Vec<f64>,
    /// A_ii per knot.
    pub leverage: Vec<f64>,
}

/// What the spline does at the ends of the points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ends {
    /// The smoothing spline of the points alone: natural (X'' = 0 at both ends). Its ends are
    /// pulled towards a straight line over about (λh)^¼ (h the point spacing): on a blade
    /// section smoothed to 5 µm that is 41 µm at the first point, 8σ.
    Natural,
    /// The points continued beyond each end by `EXTENSION_POINTS` (10) mirrored ones: the local
    /// quadratic through the end's points, least squares, with each real point's residual
    /// reflected through the end (t_{−i} = 2t_0 − t_i, p_{−i} = q(t_{−i}) − (p_i − q(t_i))).
    /// The natural ends then lie beyond the data, and the curve is kept between the real
    /// points only: the same blade section's end error falls to 12 µm (tests/smoothing.rs).
    Extended,
}

/// Mirrored points added beyond each end by [`Ends::Extended`] (fewer when there are fewer
/// than 2·this + 1 points; none below 7): 10 points span several times the natural ends'
/// reach at the smoothing a laser's noise asks for.
pub const EXTENSION_POINTS: usize = 10;

impl SmoothingSpline {
    /// The smoothing spline of `points` in order, its ends [`Ends::Extended`]; refuses
    /// non-finite points, fewer than two distinct consecutive points and a λ or noise that is
    /// negative or not finite.
    pub fn fit(points: &[Vector3<f64>], rule: Smoothing) -> Result<SmoothingSpline, PathError> {
        Self::fit_with_residuals(points, rule, Ends::Extended).map(|(s, _)| s)
    }

    /// As [`SmoothingSpline::fit`] with the given treatment of the ends ([`Ends::Natural`] is
    /// scipy's `make_smoothing_spline` per coordinate).
    pub fn fit_with_ends(
        points: &[Vector3<f64>],
        rule: Smoothing,
        ends: Ends,
    ) -> Result<SmoothingSpline, PathError> {
        Self::fit_with_residuals(points, rule, ends).map(|(s, _)| s)
    }

    /// As [`SmoothingSpline::fit_with_ends`], with the standardised residuals of the points
    /// kept after dropping consecutive duplicates (in their order).
    pub(crate) fn fit_with_residuals(
        points: &[Vector3<f64>],
        rule: Smoothing,
        ends: Ends,
    ) -> Result<(SmoothingSpline, Residuals), PathError> {
        super::check_finite_points(points)?;
        let kept_index = open_knot_indices(points);
        let p: Vec<Vector3<f64>> = kept_index.iter().map(|&i| points[i]).collect();
        let m = p.len();
        if m < 2 {
            return Err(PathError::TooFewPoints {
                kind: "smoothing spline".into(),
                needed: 2,
                got: points.len(),
                distinct: m,
            });
        }
        let mut knots = Vec::with_capacity(m);
        let mut t = 0.0;
        knots.push(t);
        for w in p.windows(2) {
            t += (w[1] - w[0]).norm();
            knots.push(t);
        }
        let k = match ends {
            Ends::Natural => 0,
            Ends::Extended => EXTENSION_POINTS.min((m - 1) / 2),
        };
        let k = if k < 3 { 0 } else { k };
        let (all_t, all_p) = if k == 0 {
            (knots.clone(), p.clone())
        } else {
            extended(&knots, &p, k)?
        };
        let smoother = Smoother::new(&all_t)?.counting(k..k + m);
        let columns: [Vec<f64>; 3] = [
            all_p.iter().map(|q| q.x).collect(),
            all_p.iter().map(|q| q.y).collect(),
            all_p.iter().map(|q| q.z).collect(),
        ];
        let cols: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let noise = noise::differences(&knots, &p, None);
        let (s, exact) = choose(&smoother, rule, &cols, noise.as_ref(), points)?;
        // the real points are k..k + m of the extended set
        let noise_mm = noise.map(|d| d.sigma_mm);
        assemble(
            kept_index,
            &p,
            &s,
            k..k + m,
            rule,
            (noise_mm, exact),
            |values, second| CubicSpline::natural(knots, values, second, points.len()),
        )
    }

    /// The periodic smoothing spline of a closed profile (`closed.rs`, `periodic.rs`): the
    /// points go round once, the closing chord joins the last back to the first (a last point
    /// repeating the first is dropped), and the curve is C² across that seam. No end
    /// extension: a closed profile has no ends. Refuses fewer than three distinct points.
    pub fn fit_closed(
        points: &[Vector3<f64>],
        rule: Smoothing,
    ) -> Result<SmoothingSpline, PathError> {
        Self::fit_closed_with_residuals(points, rule).map(|(s, _)| s)
    }

    /// As [`SmoothingSpline::fit_closed`], with the standardised residuals.
    pub(crate) fn fit_closed_with_residuals(
        points: &[Vector3<f64>],
        rule: Smoothing,
    ) -> Result<(SmoothingSpline, Residuals), PathError> {
        super::check_finite_points(points)?;
        let kept_index = closed_knot_indices(points);
        let p: Vec<Vector3<f64>> = kept_index.iter().map(|&i| points[i]).collect();
        let m = p.len();
        if m < 3 {
            return Err(PathError::TooFewPoints {
                kind: "closed smoothing spline".into(),
                needed: 3,
                got: points.len(),
                distinct: m,
            });
        }
        let (knots, period) = super::closed::closed_knots(&p);
        let smoother = Smoother::periodic(&knots, period)?;
        let columns: [Vec<f64>; 3] = std::array::from_fn(|c| p.iter().map(|q| q[c]).collect());
        let cols: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
        let noise = noise::differences(&knots, &p, Some(period));
        let (s, exact) = choose(&smoother, rule, &cols, noise.as_ref(), points)?;
        let noise_mm = noise.map(|d| d.sigma_mm);
        assemble(
            kept_index,
            &p,
            &s,
            0..m,
            rule,
            (noise_mm, exact),
            |values, second| {
                let mut all = knots;
                all.push(period);
                let mut v = values.to_vec();
                v.push(values[0]);
                let mut c = second.to_vec();
                c.push(second[0]);
                CubicSpline::periodic(all, &v, &c, points.len())
            },
        )
    }

    /// The C² spline itself (its knots are the chord-length parameters of the points kept).
    pub fn spline(&self) -> &CubicSpline {
        &self.spline
    }

    /// How λ was chosen.
    pub fn rule(&self) -> Smoothing {
        self.rule
    }

    /// λ, mm³.
    pub fn lambda_mm3(&self) -> f64 {
        self.lambda_mm3
    }

    /// Σ A_ii over the points fitted (tr A(λ) with natural ends): from the number of points
    /// (interpolation) down to about 2 (a straight line; 1, the constant, for a closed
    /// profile).
    pub fn effective_dof(&self) -> f64 {
        self.effective_dof
    }

    /// Whether λ stopped at the top of the range searched (see [`Smoothed::at_limit`]).
    pub fn at_limit(&self) -> bool {
        self.at_limit
    }

    /// RMS distance between the points fitted and their smoothed points X(t_i), mm.
    pub fn rms_mm(&self) -> f64 {
        self.rms_mm
    }

    /// Largest such distance, mm.
    pub fn max_mm(&self) -> f64 {
        self.max_mm
    }

    /// The noise the points show, σ̂_d from their differences (`path/noise.rs`), mm; `None`
    /// below five distinct points.
    pub fn noise_estimate_mm(&self) -> Option<f64> {
        self.noise_mm
    }

    /// Whether the points were found exact ([`Smoothing::Gcv`] only:
    /// [`noise::Differences::exact`]) and the curve is the one through them (λ = 0).
    pub fn is_exact(&self) -> bool {
        self.exact
    }
}

/// GCV (`smoothing = "auto"`) may leave at most this many times σ̂_d of residual rms: on a
/// noisy profile it leaves 0.95 to 1 of it (measured on examples/blade-section-closed: 4.85 µm
/// against σ̂_d = 5.06 µm), and σ̂_d errs by 15 % at 100 points, so the bound does not bind
/// there; it binds on points nearly free of noise, where GCV's minimum is set by the curve's
/// own bias (an open arc of exact points: half its degrees of freedom smoothed away).
pub const GCV_NOISE_BOUND: f64 = 2.0;

/// The smoother's solution for `rule`, and whether the points were taken as exact. GCV
/// (`smoothing = "auto"`) is bounded by the noise the points show, `noise` (`path/noise.rs`):
/// points it finds exact ([`noise::Differences::exact`], the tolerance of `points`) get
/// the curve through them (λ = 0: their residuals are zero, so nothing is rejected); otherwise
/// GCV's λ, unless it leaves more residual than [`GCV_NOISE_BOUND`] σ̂_d
/// ([`Smoother::fit_gcv_within`]). The noise rule and a given λ are what they say.
fn choose(
    smoother: &Smoother,
    rule: Smoothing,
    columns: &[&[f64]],
    noise: Option<&noise::Differences>,
    points: &[Vector3<f64>],
) -> Result<(Smoothed, bool), PathError> {
    match (rule, noise) {
        (Smoothing::Gcv, Some(d)) => {
            if d.exact(noise::exact_tolerance_mm(points)) {
                Ok((smoother.solve(0.0, columns)?, true))
            } else {
                let bound = GCV_NOISE_BOUND * d.sigma_mm;
                Ok((smoother.fit_gcv_within(bound, columns)?, false))
            }
        }
        _ => Ok((smoother.fit(rule, columns)?, false)),
    }
}

/// The smoothing spline and its residuals from the solution `s`, whose knots `real` are the
/// points `p` (the others, an end extension, shape the curve only); `build` makes the curve from
/// the values and second derivatives at those knots.
fn assemble(
    kept_index: Vec<usize>,
    p: &[Vector3<f64>],
    s: &Smoothed,
    real: std::ops::Range<usize>,
    rule: Smoothing,
    (noise_mm, exact): (Option<f64>, bool),
    build: impl FnOnce(&[Vector3<f64>], &[Vector3<f64>]) -> Result<CubicSpline, PathError>,
) -> Result<(SmoothingSpline, Residuals), PathError> {
    let m = p.len();
    let values: Vec<Vector3<f64>> = real
        .clone()
        .map(|i| Vector3::new(s.values[0][i], s.values[1][i], s.values[2][i]))
        .collect();
    let second: Vec<Vector3<f64>> = real
        .clone()
        .map(|i| Vector3::new(s.second[0][i], s.second[1][i], s.second[2][i]))
        .collect();
    let leverage: Vec<f64> = s.leverage[real.clone()].to_vec();
    let free: Vec<f64> = s.free[real].to_vec();
    let distances: Vec<f64> = p.iter().zip(&values).map(|(a, b)| (a - b).norm()).collect();
    let rms_mm = (distances.iter().map(|d| d * d).sum::<f64>() / m as f64).sqrt();
    let max_mm = distances.iter().copied().fold(0.0, f64::max);
    // r_i / √(1 − A_ii): each with variance σ² under Gaussian noise (the residual's own
    // variance is σ²(1 − A_ii), larger at the ends, where the spline is freer)
    let standardised_mm = distances
        .iter()
        .zip(&free)
        .map(|(d, f)| {
            if *f > 0.0 {
                d / f.sqrt()
            } else if *d == 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let effective_dof = s.effective_dof;
    let spline = build(&values, &second)?;
    Ok((
        SmoothingSpline {
            spline,
            rule,
            lambda_mm3: s.lambda,
            effective_dof,
            rms_mm,
            max_mm,
            at_limit: s.at_limit,
            noise_mm,
            exact,
        },
        Residuals {
            kept_index,
            standardised_mm,
            leverage,
        },
    ))
}

/// A consecutive point closer than this fraction of the mean spacing is one point with the
/// one before it: two knots 1e-5 of the spacing apart make the banded system at a smoothing
/// λ so ill-conditioned that the leverages leave [0, 1] (found in review: a sample repeated
/// to six decimals).
pub const NEAR_DUPLICATE_REL: f64 = 1e-4;

/// Indices of the points an open smoothing spline puts its knots at: consecutive duplicates
/// dropped, then near ones ([`NEAR_DUPLICATE_REL`]).
pub(crate) fn open_knot_indices(points: &[Vector3<f64>]) -> Vec<usize> {
    near_distinct(points, &consecutive_distinct_indices(points))
}

/// Indices of the points a closed smoothing spline puts its knots at: as
/// [`open_knot_indices`], less any last points as near the first (the profile's own closing
/// point, as `near_distinct` judges consecutive points).
pub(crate) fn closed_knot_indices(points: &[Vector3<f64>]) -> Vec<usize> {
    let mut kept_index = near_distinct(points, &super::closed::seam_distinct(points));
    if kept_index.len() > 3 {
        let total: f64 = kept_index
            .windows(2)
            .map(|w| (points[w[1]] - points[w[0]]).norm())
            .sum();
        let min_gap = NEAR_DUPLICATE_REL * total / (kept_index.len() - 1) as f64;
        while kept_index.len() > 3
            && (points[kept_index[kept_index.len() - 1]] - points[kept_index[0]]).norm() < min_gap
        {
            kept_index.pop();
        }
    }
    kept_index
}

/// `kept` (indices into `points`, consecutive duplicates already dropped) less each point
/// within [`NEAR_DUPLICATE_REL`] of the mean spacing of the one kept before it.
fn near_distinct(points: &[Vector3<f64>], kept: &[usize]) -> Vec<usize> {
    if kept.len() < 3 {
        return kept.to_vec();
    }
    let total: f64 = kept
        .windows(2)
        .map(|w| (points[w[1]] - points[w[0]]).norm())
        .sum();
    let min_gap = NEAR_DUPLICATE_REL * total / (kept.len() - 1) as f64;
    let mut out: Vec<usize> = Vec::with_capacity(kept.len());
    for &i in kept {
        match out.last() {
            Some(&j) if (points[i] - points[j]).norm() < min_gap => {}
            _ => out.push(i),
        }
    }
    out
}

/// The knots and points continued by k mirrored points beyond each end; see [`Ends::Extended`].
fn extended(
    t: &[f64],
    p: &[Vector3<f64>],
    k: usize,
) -> Result<(Vec<f64>, Vec<Vector3<f64>>), PathError> {
    let m = t.len();
    // the quadratic through points[range] in τ = (t − t_end)/scale (τ within [−1, 1]: well
    // conditioned), least squares per coordinate, by the SVD with a relative cut-off
    let quadratic = |range: std::ops::Range<usize>, at: f64| {
        let scale = range
            .clone()
            .map(|i| (t[i] - at).abs())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let rows = range.len();
        let mut a = nalgebra::DMatrix::zeros(rows, 3);
        let mut b = nalgebra::DMatrix::zeros(rows, 3);
        for (r, i) in range.enumerate() {
            let tau = (t[i] - at) / scale;
            a[(r, 0)] = 1.0;
            a[(r, 1)] = tau;
            a[(r, 2)] = tau * tau;
            for c in 0..3 {
                b[(r, c)] = p[i][c];
            }
        }
        let svd = a.svd(true, true);
        let eps = 1e-14 * svd.singular_values.max();
        let coefficients = svd.solve(&b, eps).map_err(|_| PathError::SingularSystem {
            what: "smoothing spline's end extension",
        })?;
        Ok(move |s: f64| {
            let tau = (s - at) / scale;
            Vector3::from_fn(|c, _| {
                coefficients[(0, c)] + coefficients[(1, c)] * tau + coefficients[(2, c)] * tau * tau
            })
        })
    };
    let head = quadratic(0..k + 1, t[0])?;
    let tail = quadratic(m - 1 - k..m, t[m - 1])?;
    let mut all_t = Vec::with_capacity(m + 2 * k);
    let mut all_p = Vec::with_capacity(m + 2 * k);
    for i in (1..=k).rev() {
        let s = 2.0 * t[0] - t[i];
        all_t.push(s);
        all_p.push(head(s) - (p[i] - head(t[i])));
    }
    all_t.extend_from_slice(t);
    all_p.extend_from_slice(p);
    for i in 1..=k {
        let j = m - 1 - i;
        let s = 2.0 * t[m - 1] - t[j];
        all_t.push(s);
        all_p.push(tail(s) - (p[j] - tail(t[j])));
    }
    Ok((all_t, all_p))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_free_circle_is_recovered_and_noise_rule_matches() {
        // a quarter circle of radius 50 mm sampled every degree
        let pts: Vec<_> = (0..=90)
            .map(|d| {
                let a = f64::from(d).to_radians();
                Vector3::new(50.0 * a.cos(), 50.0 * a.sin(), 0.0)
            })
            .collect();
        let s = SmoothingSpline::fit(&pts, Smoothing::Noise { rms_mm: 1e-4 }).unwrap();
        assert!((s.rms_mm() - 1e-4).abs() < 1e-12, "{}", s.rms_mm());
        let c = s.spline();
        let (a, b) = c.domain();
        for k in 0..=200 {
            let u = a + (b - a) * f64::from(k) / 200.0;
            let r = c.point(u).norm();
            assert!((r - 50.0).abs() < 1e-3, "r = {r}");
        }
        let zero = SmoothingSpline::fit(&pts, Smoothing::Noise { rms_mm: 0.0 }).unwrap();
        assert_eq!(zero.rms_mm(), 0.0);
        assert!((zero.effective_dof() - 91.0).abs() < 1e-9);
    }
}
