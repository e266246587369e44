//! Choosing the smoothing λ of a [`Smoother`]: by generalised cross-validation (a grid in
//! log λ, then a golden-section search) or by the laser's noise (a bisection of RSS(λ)), over
//! the range of λ scaled to the mean knot spacing. Serves the open and the periodic smoother
//! alike.

use super::{Smoothed, Smoother, Smoothing};
use crate::path::PathError;

/// λ searched from `LAMBDA_LO · h̄³` (interpolation, to round-off) up to `LAMBDA_HI · h̄³`
/// (beyond it M's condition passes 1e16 and the straight line is reached anyway), h̄ the mean
/// knot spacing: λ/h³ is the dimensionless smoothing at the scale of one span.
const LAMBDA_LO: f64 = 1e-6;
const LAMBDA_HI: f64 = 1e13;
/// Grid points per decade of λ before the GCV minimum is refined (V may have local minima).
const GCV_GRID_PER_DECADE: f64 = 4.0;

impl Smoother {
    /// The mean knot spacing, mm.
    fn mean_spacing(&self) -> f64 {
        self.h.iter().sum::<f64>() / self.h.len() as f64
    }

    /// The range of λ searched by [`Smoothing::Gcv`] and [`Smoothing::Noise`], mm³.
    pub fn lambda_range(&self) -> (f64, f64) {
        let h3 = self.mean_spacing().powi(3);
        (LAMBDA_LO * h3, LAMBDA_HI * h3)
    }

    /// RSS alone at λ (no trace, no leverages: half the work), for the noise rule's bisection.
    fn rss(&self, lambda: f64, columns: &[&[f64]]) -> Result<f64, PathError> {
        let rss = self.solve_with(lambda, columns, false)?.rss;
        if rss.is_finite() {
            Ok(rss)
        } else {
            Err(PathError::NonFinite {
                what: format!("the smoothing spline at λ = {lambda} mm³"),
            })
        }
    }

    /// Generalised cross-validation within the noise the points show (`path/noise.rs`): GCV's
    /// λ, unless its residual rms exceeds `noise_mm`, and then the λ whose rms equals it (the
    /// noise rule's). On noisy points GCV leaves less than the noise (its rms is about
    /// σ·√(1 − tr A/n)), and the bound does not bind; on points nearly free of noise V(λ) is
    /// flat as λ → 0 (RSS and (n − tr A)² both vanish as λ²) and its minimum sits where the
    /// curve's own bias starts to count, a bias the bound keeps within the noise.
    pub(crate) fn fit_gcv_within(
        &self,
        noise_mm: f64,
        columns: &[&[f64]],
    ) -> Result<Smoothed, PathError> {
        let gcv = self.fit(Smoothing::Gcv, columns)?;
        if gcv.rss <= noise_mm * noise_mm * self.counted.len() as f64 {
            return Ok(gcv);
        }
        self.fit(Smoothing::Noise { rms_mm: noise_mm }, columns)
    }

    /// The smoothing spline with λ chosen by `rule`; see [`Smoothing`]. A noise larger than
    /// the scatter about the least-squares line gives the largest λ searched (the line, to
    /// round-off).
    pub fn fit(&self, rule: Smoothing, columns: &[&[f64]]) -> Result<Smoothed, PathError> {
        match rule {
            Smoothing::Lambda(l) => self.solve(l, columns),
            Smoothing::Noise { rms_mm } => {
                if !(rms_mm.is_finite() && rms_mm >= 0.0) {
                    return Err(PathError::NonFinite {
                        what: format!("noise_mm ({rms_mm}; it must be finite and ≥ 0)"),
                    });
                }
                if rms_mm == 0.0 {
                    return self.solve(0.0, columns);
                }
                // below: the residual rms short of the noise (RSS(λ) increases with λ)
                let target = rms_mm * rms_mm * self.counted.len() as f64;
                let below = |rss: f64| rss < target;
                let (lo, hi) = self.lambda_range();
                let (mut a, mut b) = (lo.ln(), hi.ln());
                if below(self.rss(hi, columns)?) {
                    // the points scatter less than the noise even about the smoothest curve
                    // searched: that curve, flagged
                    let mut top = self.solve(hi, columns)?;
                    top.at_limit = true;
                    return Ok(top);
                }
                if !below(self.rss(lo, columns)?) {
                    return self.solve(0.0, columns);
                }
                // bisect log λ to a relative width of 1e-12 (RSS only: half a solve each)
                while b - a > 1e-12 * a.abs().max(1.0) {
                    let mid = 0.5 * (a + b);
                    if below(self.rss(mid.exp(), columns)?) {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                self.solve((0.5 * (a + b)).exp(), columns)
            }
            Smoothing::Gcv => {
                if self.len() <= 2 {
                    return self.solve(0.0, columns);
                }
                let (lo, hi) = self.lambda_range();
                let (a, b) = (lo.ln(), hi.ln());
                let steps =
                    ((b - a) / std::f64::consts::LN_10 * GCV_GRID_PER_DECADE).ceil() as usize;
                let at = |k: usize| a + (b - a) * k as f64 / steps as f64;
                // a λ at which the system fails (nearly coincident knots) scores +∞
                let score = |x: f64| -> Result<f64, PathError> {
                    Ok(self
                        .solve(x.exp(), columns)
                        .map_or(f64::INFINITY, |f| f.gcv))
                };
                let mut best = (0, f64::INFINITY);
                for k in 0..=steps {
                    let v = score(at(k))?;
                    if v < best.1 {
                        best = (k, v);
                    }
                }
                let (mut lo_x, mut hi_x) =
                    (at(best.0.saturating_sub(1)), at((best.0 + 1).min(steps)));
                // Golden-section search in log λ between the best grid point's neighbours.
                let phi = 0.5 * (5f64.sqrt() - 1.0);
                let mut x1 = hi_x - phi * (hi_x - lo_x);
                let mut x2 = lo_x + phi * (hi_x - lo_x);
                let (mut f1, mut f2) = (score(x1)?, score(x2)?);
                // to 1e-6 in ln λ: V is flat at its minimum
                while hi_x - lo_x > 1e-6 {
                    if f1 <= f2 {
                        hi_x = x2;
                        x2 = x1;
                        f2 = f1;
                        x1 = hi_x - phi * (hi_x - lo_x);
                        f1 = score(x1)?;
                    } else {
                        lo_x = x1;
                        x1 = x2;
                        f1 = f2;
                        x2 = lo_x + phi * (hi_x - lo_x);
                        f2 = score(x2)?;
                    }
                }
                let x = if f1 <= f2 { x1 } else { x2 };
                let fit = self.solve(x.exp(), columns)?;
                // the grid point itself may beat the refinement at an edge of the range
                let mut fit = if best.1 < fit.gcv {
                    self.solve(at(best.0).exp(), columns)?
                } else {
                    fit
                };
                // V decreasing to the top of the range: the smoothest curve searched, flagged
                fit.at_limit = best.0 == steps;
                Ok(fit)
            }
        }
    }
}
