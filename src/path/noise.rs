//! The noise the points show, estimated from their differences before any fit (docs/fitting.md,
//! "The noise the points show"): what tells exact points from measured ones, bounds the
//! smoothing that generalised cross-validation may choose, and gives the outlier rejection a
//! start that a spike cannot drag.
//!
//! Each point p_i is predicted by the cubic through its four nearest neighbours along the
//! chord-length parameter (i−2, i−1, i+1, i+2; one-sided at an open profile's first and last
//! two points; cyclic round a closed one): p̂_i = Σ_j w_j p_j with the Lagrange weights w_j at
//! t_i. Its pseudo-residual e_i = |p_i − p̂_i| / √(1 + Σ_j w_j²) has the noise's standard
//! deviation σ under independent noise along the normal (Gasser, Sroka & Jennen-Steinmetz 1986
//! do the same with the line through two neighbours; the cubic leaves a bias of h⁴|X''''|/6
//! rather than h²|X''|/8: 4e-8 mm on a 40 mm arc sampled every 0.33 mm). The noise estimate is
//! σ̂_d = 1.4826 · median(e_i): a spike spoils the pseudo-residuals of itself and its four
//! neighbours, so up to a tenth of the points may be spikes before it moves.
//!
//! Points are *exact* when σ̂_d is no more than [`exact_tolerance_mm`]: 1e-6 mm (below any
//! laser's noise), or the step of the decimals the file printed (exact points printed to 4
//! decimals scatter by that quantisation alone: σ̂_d ≈ 0.3 to 0.7 of the step), or the
//! coordinates' round-off, whichever is largest; or when their pseudo-residuals change
//! smoothly from point to point ([`Differences::change_ratio`]): exact points sampled coarsely
//! for their curvature (a 30 mm circle every 2 mm: σ̂_d = 1e-4 mm, all of it the cubic's bias).

use nalgebra::Vector3;

use super::outliers::{robust_sigma, SIGMA_FLOOR_MM};

/// Decimals tried when looking for the step the coordinates were printed to (10⁰ … 10⁻⁹ mm).
const MAX_PRINTED_DECIMALS: i32 = 9;
/// A coordinate lies on the grid of a printed step when it is this fraction of the step from
/// it: far above the round-off of parsing a decimal (≤ 1e-4 of the step for coordinates up to
/// 1e12 steps), far below what a value printed with more decimals misses the grid by (at least
/// one tenth of the step).
const ON_GRID: f64 = 1e-3;
/// The coordinates' round-off: this many units in the last place of the largest coordinate
/// (a pseudo-residual of exact points computed in f64 is a few of them; 1024 leaves room).
const ROUNDOFF_ULPS: f64 = 1024.0;

/// The pseudo-residuals of some points and their robust scale.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Differences {
    /// e_i per point given, mm (see the module docs).
    pub pseudo_mm: Vec<f64>,
    /// σ̂_d = 1.4826 · median(e_i), mm.
    pub sigma_mm: f64,
    /// median |e⃗_i − e⃗_{i+1}| / median |e⃗_i| over consecutive points (the pseudo-residuals as
    /// vectors): about 1.9 when they are noise (neighbouring ones share points with opposite
    /// weights: correlation −0.8 at even spacing, so |e⃗_i − e⃗_{i+1}| ≈ √3.6 · |e⃗_i|), far below
    /// 1 when they are the cubic's bias h⁴X''''/6, which changes smoothly along the curve (a
    /// robust form of the Durbin-Watson statistic, √d).
    pub change_ratio: f64,
}

/// Below this [`Differences::change_ratio`] the pseudo-residuals are the curve's own shape, not
/// noise: 1 sits between the 1.9 of noise and the h/ℓ of a bias (h the spacing, ℓ the length
/// over which the curvature changes).
pub const SMOOTH_CHANGE_RATIO: f64 = 1.0;

impl Differences {
    /// Whether the points are exact (module docs): σ̂_d within `tolerance_mm`
    /// ([`exact_tolerance_mm`]), or pseudo-residuals that are bias rather than noise
    /// ([`SMOOTH_CHANGE_RATIO`]: exact points sampled coarsely for their curvature, whose
    /// pseudo-residuals exceed any tolerance of round-off).
    pub fn exact(&self, tolerance_mm: f64) -> bool {
        self.sigma_mm <= tolerance_mm || self.change_ratio < SMOOTH_CHANGE_RATIO
    }
}

/// The pseudo-residuals of the distinct points `p` at strictly increasing knots `t` (mm),
/// cyclic round a closed profile of period `period` (mm) when it is given; `None` below five
/// points (a cubic through four neighbours needs them).
pub(crate) fn differences(
    t: &[f64],
    p: &[Vector3<f64>],
    period: Option<f64>,
) -> Option<Differences> {
    let m = p.len();
    if m < 5 || t.len() != m {
        return None;
    }
    let vectors: Vec<Vector3<f64>> = (0..m)
        .map(|i| {
            // the neighbours' indices and knots (unwrapped round a closed profile)
            let stencil: [(usize, f64); 4] = match period {
                Some(period) => [-2isize, -1, 1, 2].map(|k| {
                    let j = i as isize + k;
                    let wraps = j.div_euclid(m as isize);
                    let j = j.rem_euclid(m as isize) as usize;
                    (j, t[j] + wraps as f64 * period)
                }),
                None => {
                    let js = if i < 2 {
                        let mut js = [0usize; 4];
                        let mut n = 0;
                        for j in 0..5 {
                            if j != i {
                                js[n] = j;
                                n += 1;
                            }
                        }
                        js
                    } else if i + 2 >= m {
                        let mut js = [0usize; 4];
                        let mut n = 0;
                        for j in m - 5..m {
                            if j != i {
                                js[n] = j;
                                n += 1;
                            }
                        }
                        js
                    } else {
                        [i - 2, i - 1, i + 1, i + 2]
                    };
                    js.map(|j| (j, t[j]))
                }
            };
            let at = t[i];
            let mut e = Vector3::zeros();
            let mut sum_sq = 0.0;
            for (a, &(j, tj)) in stencil.iter().enumerate() {
                let mut w = 1.0;
                for (b, &(_, tk)) in stencil.iter().enumerate() {
                    if a != b {
                        w *= (at - tk) / (tj - tk);
                    }
                }
                // e = p_i − Σ w_j p_j = Σ w_j (p_i − p_j), since Σ w_j = 1: differences of
                // nearby points, free of the coordinates' offset
                e += (p[i] - p[j]) * w;
                sum_sq += w * w;
            }
            e / (1.0 + sum_sq).sqrt()
        })
        .collect();
    let pseudo_mm: Vec<f64> = vectors.iter().map(|e| e.norm()).collect();
    if pseudo_mm.iter().any(|e| !e.is_finite()) {
        return None;
    }
    let sigma_mm = robust_sigma(&pseudo_mm);
    let pairs = if period.is_some() { m } else { m - 1 };
    let changes: Vec<f64> = (0..pairs)
        .map(|i| (vectors[i] - vectors[(i + 1) % m]).norm())
        .collect();
    let change_ratio = if sigma_mm > 0.0 {
        robust_sigma(&changes) / sigma_mm
    } else {
        0.0
    };
    Some(Differences {
        pseudo_mm,
        sigma_mm,
        change_ratio,
    })
}

/// The step of the decimals every coordinate of `points` was printed to (the coarsest of
/// 1, 0.1, …, 1e-9 mm whose grid holds them all), or `None` when none does (values printed
/// in full, or computed).
pub fn printed_step_mm(points: &[Vector3<f64>]) -> Option<f64> {
    if points.is_empty() {
        return None;
    }
    (0..=MAX_PRINTED_DECIMALS).find_map(|k| {
        let scale = 10f64.powi(k);
        points
            .iter()
            .flat_map(|p| p.iter())
            .all(|&c| {
                let v = c * scale;
                (v - v.round()).abs() <= ON_GRID
            })
            .then(|| 1.0 / scale)
    })
}

/// The coordinates' round-off, mm: [`ROUNDOFF_ULPS`] units in the last place of the largest.
pub fn roundoff_mm(points: &[Vector3<f64>]) -> f64 {
    let largest = points.iter().map(|p| p.amax()).fold(0.0, f64::max);
    ROUNDOFF_ULPS * f64::EPSILON * largest
}

/// Points whose noise estimate σ̂_d is no more than this are exact (see the module docs): the
/// largest of [`SIGMA_FLOOR_MM`], the printed step and the round-off.
pub fn exact_tolerance_mm(points: &[Vector3<f64>]) -> f64 {
    SIGMA_FLOOR_MM
        .max(printed_step_mm(points).unwrap_or(0.0))
        .max(roundoff_mm(points))
}

/// The floor of the robust σ̂ the outlier test judges residuals by: [`SIGMA_FLOOR_MM`], or the
/// standard deviation step/√12 of the rounding to the printed step when that is larger (a point
/// printed to that step is at most √3/2 steps from where it was, less than 6 · step/√12).
pub fn sigma_floor_mm(points: &[Vector3<f64>]) -> f64 {
    SIGMA_FLOOR_MM.max(printed_step_mm(points).unwrap_or(0.0) / 12f64.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_steps_are_found_and_full_precision_has_none() {
        let p = |x: f64, y: f64| Vector3::new(x, y, 0.0);
        assert_eq!(printed_step_mm(&[p(1.25, -3.5), p(0.1, 7.0)]), Some(0.01));
        assert_eq!(printed_step_mm(&[p(12.0, -3.0)]), Some(1.0));
        assert_eq!(printed_step_mm(&[p(-149.5, 11.9942)]), Some(1e-4));
        assert_eq!(printed_step_mm(&[p(40.0 * 0.3f64.cos(), 1.0)]), None);
        assert_eq!(printed_step_mm(&[]), None);
    }

    #[test]
    fn a_cubic_is_predicted_exactly_and_noise_has_its_sigma() {
        // points on a cubic in t at uneven knots: every pseudo-residual is round-off
        let t: Vec<f64> = (0..40)
            .map(|i| f64::from(i) + 0.3 * f64::from(i).sin())
            .collect();
        let p: Vec<Vector3<f64>> = t
            .iter()
            .map(|&s| Vector3::new(s, 0.01 * s * s * s - s, 2.0))
            .collect();
        let d = differences(&t, &p, None).unwrap();
        assert!(d.pseudo_mm.iter().all(|e| *e < 1e-10), "{:?}", d.pseudo_mm);
        // ±1 alternating on a line, evenly spaced: e_i = |1 + 1/3 + 1/3 ... | exactly
        // (1 − (−1/6·1 + 2/3·(−1) + 2/3·(−1) − 1/6·1)·(−1)^…): interior values all equal
        let t: Vec<f64> = (0..9).map(f64::from).collect();
        let p: Vec<Vector3<f64>> = t
            .iter()
            .enumerate()
            .map(|(i, &s)| Vector3::new(s, if i % 2 == 0 { 1.0 } else { -1.0 }, 0.0))
            .collect();
        let d = differences(&t, &p, None).unwrap();
        // p_i − p̂_i = ±(1 + 1/6 + 2/3 + 2/3 + 1/6) = ±8/3; 1 + Σw² = 1 + 2/36 + 8/9 = 35/18
        let want = 8.0 / 3.0 / (35.0f64 / 18.0).sqrt();
        for e in &d.pseudo_mm[2..7] {
            assert!((e - want).abs() < 1e-12, "{e} vs {want}");
        }
        assert!(differences(&t[..4], &p[..4], None).is_none());
    }
}
