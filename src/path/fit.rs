//! One entry for fitting measured points, used by plan (`[path]`) and scan (`[sections]`):
//! the kind of curve, its options, and the outlier rejection around it.

use nalgebra::Vector3;

use super::noise;
use super::outliers::{robust_fit, OutlierRule, Rejection, SUSPECT_MIN_SPACING_FRACTION};
use super::smoothing::Smoothing;
use super::smoothing_spline::{closed_knot_indices, open_knot_indices, Ends, SmoothingSpline};
use super::{CubicSpline, Curve, FitKind, FitReport, PathError, Polyline, PolynomialFit};

/// How to fit a point file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FitSpec {
    /// The least-squares polynomial of this degree (1 to 5) along `axis` (default the points'
    /// principal direction), with outlier rejection.
    Polynomial {
        /// Degree, 1 to 5.
        degree: u32,
        /// Unit fit axis (`None`: the points' principal direction).
        axis: Option<Vector3<f64>>,
        /// How outliers are rejected.
        outliers: OutlierRule,
    },
    /// The cubic smoothing spline, with outlier rejection; `closed`: periodic round a closed
    /// profile (`closed.rs`).
    SmoothingSpline {
        /// How λ is chosen.
        smoothing: Smoothing,
        /// How outliers are rejected.
        outliers: OutlierRule,
        /// Periodic round a closed profile.
        closed: bool,
    },
    /// The interpolating spline: through every point, so every point is taken as truth; the
    /// rule's threshold flags spikes (by the smoothing spline's robust fit) without removing
    /// them. `closed`: the periodic spline.
    Spline {
        /// How spikes are flagged.
        outliers: OutlierRule,
        /// The periodic spline.
        closed: bool,
    },
    /// The polyline: through every point; spikes flagged as for the spline. `closed`: with the
    /// closing segment.
    Polyline {
        /// How spikes are flagged.
        outliers: OutlierRule,
        /// With the closing segment.
        closed: bool,
    },
}

impl FitSpec {
    /// The kind of curve it gives.
    pub fn kind(&self) -> FitKind {
        match self {
            FitSpec::Polynomial { .. } => FitKind::Polynomial,
            FitSpec::SmoothingSpline { .. } => FitKind::SmoothingSpline,
            FitSpec::Spline { .. } => FitKind::Spline,
            FitSpec::Polyline { .. } => FitKind::Polyline,
        }
    }

    /// Whether the profile is fitted closed (`closed = true`; never for a polynomial).
    pub fn closed(&self) -> bool {
        match *self {
            FitSpec::Polynomial { .. } => false,
            FitSpec::SmoothingSpline { closed, .. }
            | FitSpec::Spline { closed, .. }
            | FitSpec::Polyline { closed, .. } => closed,
        }
    }

    /// Points needed, distinct (for the reader's early refusal): a closed profile needs three.
    pub fn min_points(&self) -> usize {
        match self {
            FitSpec::Polynomial { degree, .. } => *degree as usize + 1,
            _ if self.closed() => 3,
            _ => 2,
        }
    }
}

/// A curve fitted to points, with the points it rejected.
#[derive(Debug, Clone)]
pub struct Fitted {
    pub curve: Curve,
    /// Points given to [`fit_points`].
    pub input_points: usize,
    pub rejection: Rejection,
}

impl Fitted {
    /// The curve's [`FitReport`] with the rejection's counts.
    pub fn report(&self) -> FitReport {
        let mut r = self.curve.fit_report();
        r.points = self.input_points;
        r.points_rejected = self.rejection.rejected.len();
        r.points_suspect = self.rejection.suspects.len();
        r.robust_sigma_mm = self.rejection.robust_sigma_mm;
        r.outlier_threshold = self.rejection.threshold;
        r.outliers_converged = self.rejection.converged;
        r
    }
}

/// Fits `points` (in file order) as `spec` says; see [`FitSpec`] and `outliers.rs`.
pub fn fit_points(points: &[Vector3<f64>], spec: &FitSpec) -> Result<Fitted, PathError> {
    super::check_finite_points(points)?;
    // before any fit computes with them: points a few 1e-300 mm apart would underflow in the
    // fits' own arithmetic and be refused for the wrong reason ("not finite", "1 distinct")
    if let Some(first) = points.first() {
        let (lo, hi) = points
            .iter()
            .fold((*first, *first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        // the largest coordinate span (a norm would square 1e-300 to 0)
        let extent_mm = (hi - lo).amax();
        if extent_mm < super::MIN_LENGTH_MM {
            return Err(PathError::PointsTooClose {
                extent_mm,
                min_mm: super::MIN_LENGTH_MM,
            });
        }
    }
    match *spec {
        FitSpec::Spline { outliers, closed } => Ok(Fitted {
            curve: Curve::Spline(if closed {
                CubicSpline::periodic_through(points)?
            } else {
                CubicSpline::through(points)?
            }),
            input_points: points.len(),
            rejection: suspects_in(points, outliers, closed),
        }),
        FitSpec::Polyline { outliers, closed } => Ok(Fitted {
            curve: Curve::Polyline(if closed {
                Polyline::closed_through(points)?
            } else {
                Polyline::through(points)?
            }),
            input_points: points.len(),
            rejection: suspects_in(points, outliers, closed),
        }),
        FitSpec::Polynomial {
            degree,
            axis,
            outliers,
        } => {
            let floor = noise::sigma_floor_mm(points);
            let (fit, rejection) = robust_fit(points.len(), outliers, None, floor, |kept| {
                let chosen: Vec<Vector3<f64>> = kept.iter().map(|&i| points[i]).collect();
                let fit = PolynomialFit::fit(&chosen, degree, axis)?;
                let a = fit.axis();
                let residuals = points
                    .iter()
                    .map(|p| (p - fit.point(p.dot(&a))).norm())
                    .collect();
                Ok((fit, residuals))
            })?;
            Ok(Fitted {
                curve: Curve::Polynomial(fit),
                input_points: points.len(),
                rejection,
            })
        }
        FitSpec::SmoothingSpline {
            smoothing,
            outliers,
            closed,
        } => {
            // a point rejected from a closed profile leaves the cycle closed: the kept points
            // are fitted round again
            let floor = noise::sigma_floor_mm(points);
            let start = screened(points, closed, outliers, floor);
            let (fit, rejection) = robust_fit(points.len(), outliers, start, floor, |kept| {
                let chosen: Vec<Vector3<f64>> = kept.iter().map(|&i| points[i]).collect();
                let (fit, res) = smoothing_fit(&chosen, smoothing, closed)?;
                let residuals = residuals_of(points, kept, &fit, &res);
                Ok((fit, residuals))
            })?;
            Ok(Fitted {
                curve: Curve::SmoothingSpline(fit),
                input_points: points.len(),
                rejection,
            })
        }
    }
}

/// An interpolating fit's rejection: nothing rejected, spikes flagged. The detector is the
/// smoothing spline's own robust fit (cross-validated λ, the rule's threshold and fraction):
/// a point it rejects whose residual is also above [`SUSPECT_MIN_SPACING_FRACTION`] of the
/// spacing of its neighbours is a suspect. Judged by a fit that leaves rejected points out and
/// refits, a run of two or three spikes is named as itself (a leave-one-out residual through the
/// neighbours named the clean points beside a pair instead). Exact points (`noise.rs`) have no
/// noise to judge a spike by, and a detector that cannot fit (too few points) or would reject
/// more than the fraction has none either: they flag nothing. It is advice, never a refusal.
fn suspects_in(points: &[Vector3<f64>], rule: OutlierRule, closed: bool) -> Rejection {
    let OutlierRule::Reject { threshold, .. } = rule else {
        return Rejection::all_kept();
    };
    // the rule's threshold and fraction: exact points where the curvature jumps leave
    // residuals of round-off beside larger ones, and rejecting those would eat the curve
    // point by point; beyond the fraction the detector has no noise to judge by
    let detector = rule;
    // exact points have no noise to judge a spike by: their curve is the one through them
    if differences_of(points, closed).is_some_and(|d| d.exact(noise::exact_tolerance_mm(points))) {
        return Rejection::all_kept();
    }
    let mut last: Vec<f64> = Vec::new();
    let floor = noise::sigma_floor_mm(points);
    let start = screened(points, closed, detector, floor);
    let found = robust_fit(points.len(), detector, start, floor, |kept| {
        let chosen: Vec<Vector3<f64>> = kept.iter().map(|&i| points[i]).collect();
        let (fit, res) = smoothing_fit(&chosen, Smoothing::Gcv, closed)?;
        let residuals = residuals_of(points, kept, &fit, &res);
        last.clone_from(&residuals);
        Ok((fit, residuals))
    });
    let Ok((_, rejection)) = found else {
        return Rejection::all_kept();
    };
    let n = points.len();
    let spacing = |i: usize| {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        (points[b] - points[a]).norm() / (b - a).max(1) as f64
    };
    let suspects = rejection
        .rejected
        .iter()
        .copied()
        .filter(|&i| last[i] > SUSPECT_MIN_SPACING_FRACTION * spacing(i))
        .collect();
    Rejection {
        suspects,
        robust_sigma_mm: rejection.robust_sigma_mm,
        threshold: Some(threshold),
        ..Rejection::all_kept()
    }
}

/// Where a smoothing spline's robust fit starts (`outliers.rs`): every point but those whose
/// pseudo-residual (`noise.rs`: the distance to the cubic through their four neighbours,
/// before any fit) exceeds the rule's threshold times σ̂_d (no lower than `floor_mm`), so that
/// the first fit is one a spike cannot drag. A spike drags the pseudo-residuals of its
/// neighbours too, and they are left out with it; the first fit passes near them, and they
/// rejoin. `None` (every point) when rejection is off, for fewer than five distinct points,
/// and for exact points (`noise::Differences::exact`), whose pseudo-residuals are the curve's
/// own shape.
fn screened(
    points: &[Vector3<f64>],
    closed: bool,
    rule: OutlierRule,
    floor_mm: f64,
) -> Option<Vec<usize>> {
    let OutlierRule::Reject { threshold, .. } = rule else {
        return None;
    };
    let knots_at = knot_indices(points, closed);
    let d = differences_of(points, closed)?;
    if d.exact(noise::exact_tolerance_mm(points)) {
        return None;
    }
    let limit = threshold * d.sigma_mm.max(floor_mm);
    // each point as its knot: a duplicate dropped from the knots follows the one before it
    let mut k = 0;
    let start: Vec<usize> = (0..points.len())
        .filter(|&i| {
            while k + 1 < knots_at.len() && knots_at[k + 1] <= i {
                k += 1;
            }
            d.pseudo_mm[k] <= limit
        })
        .collect();
    Some(start)
}

/// Indices of the points a smoothing spline of `points` puts its knots at.
fn knot_indices(points: &[Vector3<f64>], closed: bool) -> Vec<usize> {
    if closed {
        closed_knot_indices(points)
    } else {
        open_knot_indices(points)
    }
}

/// The pseudo-residuals of the points a smoothing spline of `points` puts its knots at
/// (`noise.rs`), in their order; `None` below five of them.
fn differences_of(points: &[Vector3<f64>], closed: bool) -> Option<noise::Differences> {
    let p: Vec<Vector3<f64>> = knot_indices(points, closed)
        .iter()
        .map(|&i| points[i])
        .collect();
    if p.len() < 5 {
        return None;
    }
    let (t, period) = super::closed::closed_knots(&p);
    noise::differences(&t, &p, closed.then_some(period))
}

/// The smoothing spline of `points`, closed (periodic) or open with extended ends.
fn smoothing_fit(
    points: &[Vector3<f64>],
    smoothing: Smoothing,
    closed: bool,
) -> Result<(SmoothingSpline, super::smoothing_spline::Residuals), PathError> {
    if closed {
        SmoothingSpline::fit_closed_with_residuals(points, smoothing)
    } else {
        SmoothingSpline::fit_with_residuals(points, smoothing, Ends::Extended)
    }
}

/// Every point's residual against a smoothing spline fitted to `kept`, scaled to the noise's
/// standard deviation: for a point it used, r_i/√(1 − A_ii) (a consecutive duplicate shares its
/// twin's); for one it left out, its distance d to the curve near it, over √(1 + A) with A the
/// nearest knot's leverage (the variance of a prediction error is σ² plus the fit's own,
/// at most σ²A).
fn residuals_of(
    points: &[Vector3<f64>],
    kept: &[usize],
    fit: &SmoothingSpline,
    res: &super::smoothing_spline::Residuals,
) -> Vec<f64> {
    let spline = fit.spline();
    let knots = spline.knots();
    let mut out = vec![0.0; points.len()];
    // the original index and knot of each knot, in order
    let knot_of: Vec<(usize, f64)> = res
        .kept_index
        .iter()
        .zip(knots)
        .map(|(&j, &t)| (kept[j], t))
        .collect();
    let closed = spline.is_closed();
    let last = res.kept_index.len() - 1;
    // residual of the used points; duplicates inherit (closed: a point after the last knot
    // that repeats the first point is the first's twin)
    let mut next_knot = 0;
    for (j, &i) in kept.iter().enumerate() {
        while next_knot + 1 < res.kept_index.len() && res.kept_index[next_knot + 1] <= j {
            next_knot += 1;
        }
        let twin = if closed
            && j > res.kept_index[last]
            && (points[i] - points[knot_of[0].0]).norm()
                < (points[i] - points[knot_of[last].0]).norm()
        {
            0
        } else {
            next_knot
        };
        out[i] = res.standardised_mm[twin];
    }
    // the points left out: the nearest curve point between the knots around them
    let mut k = 0;
    for (i, p) in points.iter().enumerate() {
        if kept.binary_search(&i).is_ok() {
            continue;
        }
        while k < knot_of.len() && knot_of[k].0 < i {
            k += 1;
        }
        let (d, near) = if closed && (k == 0 || k == knot_of.len()) {
            // across the seam: the closing span, from the last knot to the period
            let (_, period) = spline.domain();
            let u = spline.closest_parameter_in(p, knot_of[last].1, period);
            ((p - spline.point(u)).norm(), last)
        } else if k == 0 || k == knot_of.len() {
            // beyond an end: the distance to the straight line the natural spline continues
            // as (g'' = 0 beyond its end knots)
            let near = if k == 0 { 0 } else { k - 1 };
            let t = knot_of[near].1;
            let (x, tangent) = (spline.point(t), spline.derivative(t));
            let r = p - x;
            let along = tangent.norm();
            let off = if along > 0.0 {
                let unit = tangent / along;
                (r - unit * r.dot(&unit)).norm()
            } else {
                r.norm()
            };
            (off, near)
        } else {
            let u = spline.closest_parameter_in(p, knot_of[k - 1].1, knot_of[k].1);
            ((p - spline.point(u)).norm(), k - 1)
        };
        out[i] = d / (1.0 + res.leverage[near]).sqrt();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noisy_parabola(n: usize, spikes: &[usize]) -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                let x = -50.0 + 100.0 * i as f64 / (n - 1) as f64;
                // deterministic ±5 µm noise
                let e = 0.005 * (((i * 7919) % 101) as f64 / 50.0 - 1.0);
                let spike = if spikes.contains(&i) { 1.5 } else { 0.0 };
                Vector3::new(x, 0.0, 0.01 * x * x + e + spike)
            })
            .collect()
    }

    #[test]
    fn spikes_are_rejected_by_polynomial_and_smoothing_spline() {
        let spikes = [50, 51, 200, 333, 480, 599];
        let pts = noisy_parabola(601, &spikes);
        for spec in [
            FitSpec::Polynomial {
                degree: 2,
                axis: Some(Vector3::x()),
                outliers: OutlierRule::default(),
            },
            FitSpec::SmoothingSpline {
                smoothing: Smoothing::Gcv,
                outliers: OutlierRule::default(),
                closed: false,
            },
            FitSpec::SmoothingSpline {
                smoothing: Smoothing::Noise { rms_mm: 0.0029 },
                outliers: OutlierRule::default(),
                closed: false,
            },
        ] {
            let f = fit_points(&pts, &spec).unwrap();
            assert_eq!(f.rejection.rejected, spikes, "{spec:?}");
            let r = f.report();
            assert_eq!((r.points, r.points_used, r.points_rejected), (601, 595, 6));
            // the noise is uniform ±5 µm (σ 2.9 µm): every point kept lies within 10 µm of the
            // fit (measured: 5.1, 5.0 and 8.8 µm; with natural ends the noise rule's strong
            // smoothing put the end points 16 µm off, which the extended ends remove)
            assert!(r.rms_mm < 0.004, "{spec:?}: {}", r.rms_mm);
            assert!(r.max_mm < 0.01, "{spec:?}: {}", r.max_mm);
        }
    }

    #[test]
    fn spikes_through_a_spline_are_flagged_as_themselves_alone_or_in_runs() {
        // a 40 mm arc, noise ±2 µm, 0.5 mm spikes along the normal: alone, in pairs, a triple
        let base: Vec<Vector3<f64>> = (0..300)
            .map(|i| {
                let a = f64::from(i) * 0.01;
                let e = 0.002 * (((i * 7919) % 101) as f64 / 50.0 - 1.0);
                Vector3::new((40.0 + e) * a.cos(), (40.0 + e) * a.sin(), 0.0)
            })
            .collect();
        for spikes in [
            vec![77],
            vec![77, 78],
            vec![77, 79],
            vec![150, 151, 152],
            vec![40, 200],
        ] {
            let mut pts = base.clone();
            for &i in &spikes {
                pts[i] *= 1.0 + 0.5 / 40.0;
            }
            let f = fit_points(
                &pts,
                &FitSpec::Spline {
                    outliers: OutlierRule::default(),
                    closed: false,
                },
            )
            .unwrap();
            assert_eq!(f.rejection.suspects, spikes, "spikes at {spikes:?}");
            assert!(f.rejection.rejected.is_empty());
        }
        // exact points where the curvature jumps (a flank meeting an arc) are no suspects
        let mut exact: Vec<Vector3<f64>> = (0..40)
            .map(|i| Vector3::new(f64::from(40 - i), 12.0, 0.0))
            .collect();
        exact.extend((0..=36).map(|i| {
            let a = f64::from(90 + 5 * i).to_radians();
            Vector3::new(12.0 * a.cos(), 12.0 * a.sin(), 0.0)
        }));
        let f = fit_points(
            &exact,
            &FitSpec::Spline {
                outliers: OutlierRule::default(),
                closed: false,
            },
        )
        .unwrap();
        assert!(
            f.rejection.suspects.is_empty(),
            "{:?}",
            f.rejection.suspects
        );
    }

    #[test]
    fn without_rejection_the_spikes_stay() {
        let pts = noisy_parabola(601, &[300]);
        let f = fit_points(
            &pts,
            &FitSpec::Polynomial {
                degree: 2,
                axis: Some(Vector3::x()),
                outliers: OutlierRule::Off,
            },
        )
        .unwrap();
        assert!(f.rejection.rejected.is_empty());
        assert!(f.report().max_mm > 1.4);
    }
}
