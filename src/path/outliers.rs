//! Robust rejection of measured points that lie far from the fit (laser spikes: multipath,
//! dust, edge dropouts), iterated with the fit until the set of points kept no longer changes.
//!
//! Each round fits the points kept, measures every point's residual r_i against that fit (for
//! a point the fit used, what the fit defines: the distance to X(u_i) for a polynomial, the
//! leave-one-out residual for a smoothing spline; for a point left out, its distance to the
//! curve), estimates the noise robustly as σ̂ = 1.4826 · median(r_i over the points kept) (the
//! MAD of residuals centred on the fit: σ for Gaussian noise along the normal, unmoved by up to
//! half the points being spikes), and keeps the points with r_i ≤ threshold · max(σ̂, floor),
//! the floor [`SIGMA_FLOOR_MM`] or, for points printed to a coarser decimal step, step/√12
//! (`noise.rs`). A point left out in one round comes back if a later fit passes near it.
//!
//! The first round fits a start the caller chooses. A fit of every point can be dragged by a
//! spike over its neighbours, which are then rejected with it (a smoothing spline, whose λ
//! follows the spikes while they are in: 30 of 377 points of an arc with six spikes); so the
//! smoothing spline starts without the points whose pseudo-residuals (the distance to the cubic
//! through their four neighbours, before any fit, `noise.rs`) stand out, and those of them the
//! first fit passes near rejoin at once (`fit.rs`). A polynomial, fitted to all the points at
//! once, starts from all of them.

use super::PathError;

/// Rejection threshold in robust standard deviations unless `outlier_threshold` says
/// otherwise: Gaussian noise passes it with probability 1 − 2·10⁻⁹ per point (no rejection
/// expected among 10⁶ points: tests/outliers.rs), a spike of 20σ never does.
pub const DEFAULT_THRESHOLD: f64 = 6.0;
/// Refuse a fit that rejects more than this fraction of its points
/// (`max_rejected_fraction`): beyond it the spikes are not the exception but the data.
pub const DEFAULT_MAX_REJECTED_FRACTION: f64 = 0.05;
/// σ̂ is taken no lower than this (mm): exact or synthetic points leave residuals of round-off
/// (~1e-12 mm), and a threshold on those would reject round-off. A laser's noise is ≥ 1e-4 mm.
pub const SIGMA_FLOOR_MM: f64 = 1e-6;
/// Rounds before the iteration is stopped where it is (a set that still changes then
/// oscillates between two near-equal fits; the summary says it did not converge).
pub const MAX_ROUNDS: usize = 50;
/// MAD to standard deviation for Gaussian data: 1/Φ⁻¹(3/4).
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// Whether and how points are rejected.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OutlierRule {
    /// Every point is taken as truth (`outlier_threshold = "off"`).
    Off,
    /// Reject points beyond `threshold` robust standard deviations; refuse the fit if more
    /// than `max_rejected_fraction` of them go.
    Reject {
        /// In robust standard deviations, > 0.
        threshold: f64,
        /// In [0, 1].
        max_rejected_fraction: f64,
    },
}

impl Default for OutlierRule {
    fn default() -> OutlierRule {
        OutlierRule::Reject {
            threshold: DEFAULT_THRESHOLD,
            max_rejected_fraction: DEFAULT_MAX_REJECTED_FRACTION,
        }
    }
}

/// Which points a fit rejected, and the noise estimate it judged them by.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rejection {
    /// Indices (0-based, ascending) of the points rejected, among those given to the fit.
    pub rejected: Vec<usize>,
    /// σ̂ of the last round, mm (before the floor); `None` when rejection is off.
    pub robust_sigma_mm: Option<f64>,
    /// The threshold used, in robust standard deviations; `None` when off.
    pub threshold: Option<f64>,
    /// Rounds of fit and test.
    pub rounds: usize,
    /// Whether the set kept stopped changing within [`MAX_ROUNDS`].
    pub converged: bool,
    /// For a fit through every point (spline, polyline): indices (ascending) of the points
    /// that look like spikes (`fit.rs`: what a smoothing spline's robust fit rejects); they are
    /// kept.
    pub suspects: Vec<usize>,
}

impl Rejection {
    /// Nothing rejected, in one round: a fit without rejection.
    pub fn all_kept() -> Rejection {
        Rejection {
            rounds: 1,
            converged: true,
            ..Rejection::default()
        }
    }
}

/// σ̂ = 1.4826 · median of `residuals` (empty: 0).
pub fn robust_sigma(residuals: &[f64]) -> f64 {
    if residuals.is_empty() {
        return 0.0;
    }
    let mut r = residuals.to_vec();
    let mid = r.len() / 2;
    let (_, upper, _) = r.select_nth_unstable_by(mid, f64::total_cmp);
    let upper = *upper;
    let median = if r.len() % 2 == 1 {
        upper
    } else {
        let lower = r[..mid].iter().copied().fold(f64::NEG_INFINITY, f64::max);
        0.5 * (lower + upper)
    };
    MAD_TO_SIGMA * median
}

/// Fits `n` points robustly: `fit(kept)` fits the points whose indices are `kept` (ascending)
/// and returns the model with every point's residual, mm (all n of them). The first round fits
/// `start` (ascending; all points when `None`): a fit that the points left out of it cannot
/// drag, which they rejoin if it passes near them. σ̂ is taken no lower than `floor_mm`. With
/// [`OutlierRule::Off`] one round of every point, nothing rejected.
pub(crate) fn robust_fit<M>(
    n: usize,
    rule: OutlierRule,
    start: Option<Vec<usize>>,
    floor_mm: f64,
    mut fit: impl FnMut(&[usize]) -> Result<(M, Vec<f64>), PathError>,
) -> Result<(M, Rejection), PathError> {
    let all: Vec<usize> = (0..n).collect();
    let (threshold, max_fraction) = match rule {
        OutlierRule::Off => {
            let (model, _) = fit(&all)?;
            return Ok((model, Rejection::all_kept()));
        }
        OutlierRule::Reject {
            threshold,
            max_rejected_fraction,
        } => (threshold, max_rejected_fraction),
    };
    let mut kept = start.unwrap_or(all);
    let mut rounds = 0;
    loop {
        rounds += 1;
        // a fit of fewer points than it needs, where the rejection left out the rest: the
        // threshold's doing, not the points'
        let (model, residuals) = fit(&kept).map_err(|e| match e {
            PathError::TooFewPoints { .. } | PathError::NotSpreadAlongAxis { .. }
                if kept.len() < n =>
            {
                PathError::TooFewKept {
                    kept: kept.len(),
                    points: n,
                    threshold,
                    fit_error: Box::new(e),
                }
            }
            e => e,
        })?;
        let kept_residuals: Vec<f64> = kept.iter().map(|&i| residuals[i]).collect();
        let sigma = robust_sigma(&kept_residuals);
        let limit = threshold * sigma.max(floor_mm);
        let next: Vec<usize> = (0..n).filter(|&i| residuals[i] <= limit).collect();
        let rejected_count = n - next.len();
        if rejected_count as f64 > max_fraction * n as f64 {
            return Err(PathError::TooManyOutliers {
                rejected: rejected_count,
                points: n,
                threshold,
                sigma_mm: sigma,
                max_rejected_fraction: max_fraction,
            });
        }
        let converged = next == kept;
        if converged || rounds >= MAX_ROUNDS {
            let rejected = (0..n).filter(|i| kept.binary_search(i).is_err()).collect();
            return Ok((
                model,
                Rejection {
                    rejected,
                    robust_sigma_mm: Some(sigma),
                    threshold: Some(threshold),
                    rounds,
                    converged,
                    suspects: Vec::new(),
                },
            ));
        }
        kept = next;
    }
}

/// A point through which an interpolating fit passes is flagged only if its residual against
/// the detecting smoothing spline (`fit.rs`, `suspects_in`) also exceeds this fraction of the
/// spacing of its neighbours: exact points on a curve whose curvature jumps (a flank meeting a
/// nose) have residuals far above their σ̂ of round-off; a spike worth the name stands out of
/// the curve by more.
pub const SUSPECT_MIN_SPACING_FRACTION: f64 = 0.05;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_of_a_known_sample() {
        // |N(0,1)| has median Φ⁻¹(3/4) = 0.6745: 1.4826 · that is 1
        assert!((robust_sigma(&[0.6744897501960817]) - 1.0).abs() < 1e-12);
        assert_eq!(robust_sigma(&[1.0, 3.0]), 2.0 * MAD_TO_SIGMA);
        assert_eq!(robust_sigma(&[5.0, 1.0, 3.0]), 3.0 * MAD_TO_SIGMA);
        assert_eq!(robust_sigma(&[]), 0.0);
    }

    #[test]
    fn a_mean_with_two_spikes_rejects_both_and_converges() {
        // the "fit" is the mean of the points kept; residuals their distance to it
        let mut y: Vec<f64> = (0..100)
            .map(|i| ((i * 37 % 11) as f64 - 5.0) * 0.01)
            .collect();
        y[10] = 5.0;
        y[70] = -4.0;
        let (mean, rej) = robust_fit(
            y.len(),
            OutlierRule::default(),
            None,
            SIGMA_FLOOR_MM,
            |kept| {
                let m = kept.iter().map(|&i| y[i]).sum::<f64>() / kept.len() as f64;
                Ok((m, y.iter().map(|v| (v - m).abs()).collect()))
            },
        )
        .unwrap();
        assert_eq!(rej.rejected, vec![10, 70]);
        assert!(rej.converged && rej.rounds == 2);
        assert!(mean.abs() < 0.01);
        // more spikes than 5 % allows: refused
        let z: Vec<f64> = (0..100)
            .map(|i| {
                if i % 10 == 0 {
                    90.0
                } else {
                    0.01 * (i % 3) as f64
                }
            })
            .collect();
        let e = robust_fit(
            z.len(),
            OutlierRule::default(),
            None,
            SIGMA_FLOOR_MM,
            |kept| {
                let m = kept.iter().map(|&i| z[i]).sum::<f64>() / kept.len() as f64;
                Ok((m, z.iter().map(|v| (v - m).abs()).collect()))
            },
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                PathError::TooManyOutliers {
                    rejected: 10,
                    points: 100,
                    ..
                }
            ),
            "{e}"
        );
        // off: nothing rejected
        let (_, rej) = robust_fit(y.len(), OutlierRule::Off, None, SIGMA_FLOOR_MM, |_| {
            Ok(((), vec![0.0; 100]))
        })
        .unwrap();
        assert!(rej.rejected.is_empty() && rej.robust_sigma_mm.is_none());
    }
}
