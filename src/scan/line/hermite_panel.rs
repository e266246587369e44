//! One panel of the probe table's arc length: the cubic Hermite H(τ), τ ∈ [0, 1], through
//! the panel's two nodes with their slopes, and its inverse by a safeguarded Newton iteration
//! ([`super::ProbeTable::invert`], called once per tick of every line).

/// H(τ) = ds(3τ² − 2τ³) + m0(τ³ − 2τ² + τ) + m1(τ³ − τ²): the probe arc length from the
/// panel's start (mm) at τ, with H(0) = 0, H(1) = ds, H′(0) = m0, H′(1) = m1. The table's
/// slopes are m = h·σ (the panel's parameter length times the probe's speed σ ≥ 0 at the
/// node). [`HermitePanel::root`] expects H to increase on [0, 1], as it does on the table's
/// short panels (σ ≥ 0 and slowly varying); its bracket keeps τ in [0, 1] regardless (for
/// ds > 0 and a finite target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct HermitePanel {
    /// Arc length over the panel, mm.
    pub ds_mm: f64,
    /// dH/dτ at τ = 0, mm.
    pub m0_mm: f64,
    /// dH/dτ at τ = 1, mm.
    pub m1_mm: f64,
}

/// What [`HermitePanel::root`] found: τ, and the rounds it took (each one step, by Newton or
/// by bisection; 0 when the start already met the residual).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PanelRoot {
    pub tau: f64,
    pub rounds: u32,
}

/// Rounds allowed: bisection alone halves [0, 1] to 4ε in 51.
const MAX_ROUNDS: u32 = 60;

/// The residual at which [`super::ProbeTable::invert`] stops at probe arc length `s_mm` from
/// the line's start, mm: 1e-14 of the arc length, and 1e-14 mm at the start (45 to 135 ulps
/// of s for s ≥ 1 mm: far below the table's own error of ~1e-9 mm, above H's round-off).
pub(super) fn stopping_residual_mm(s_mm: f64) -> f64 {
    1e-14 * (1.0 + s_mm)
}

impl HermitePanel {
    /// `start_mm` + H(τ), mm: the table's s at τ for the panel's s at its start (summed in
    /// that order, which `ProbeTable::arc_at` prints).
    pub fn arc_mm(&self, start_mm: f64, tau: f64) -> f64 {
        let t2 = tau * tau;
        let t3 = t2 * tau;
        start_mm
            + self.ds_mm * (3.0 * t2 - 2.0 * t3)
            + self.m0_mm * (t3 - 2.0 * t2 + tau)
            + self.m1_mm * (t3 - t2)
    }

    /// H(τ) − `target_mm` (0 + H is H exactly).
    fn residual_mm(&self, tau: f64, target_mm: f64) -> f64 {
        self.arc_mm(0.0, tau) - target_mm
    }

    /// dH/dτ, mm.
    pub fn slope_mm(&self, tau: f64) -> f64 {
        let t2 = tau * tau;
        self.ds_mm * (6.0 * tau - 6.0 * t2)
            + self.m0_mm * (3.0 * t2 - 4.0 * tau + 1.0)
            + self.m1_mm * (3.0 * t2 - 2.0 * tau)
    }

    /// τ ∈ [0, 1] with |H(τ) − `target_mm`| ≤ `tolerance_mm`, for 0 ≤ target ≤ ds on an
    /// increasing H: Newton's method from the linear guess target/ds, each step kept only
    /// where it falls strictly inside the bracket [lo, hi] that the residuals' signs have
    /// narrowed so far, else the bracket's midpoint. It stops at the tolerance, or when the
    /// bracket is 4ε wide (absolute: where the tolerance is below H's own round-off), or
    /// after [`MAX_ROUNDS`]. Where σ is 0 at a node H′ vanishes there, and
    /// the bisection takes over from a Newton step thrown out of the panel.
    pub fn root(&self, target_mm: f64, tolerance_mm: f64) -> PanelRoot {
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut tau = (target_mm / self.ds_mm).clamp(0.0, 1.0);
        let mut rounds = 0;
        while rounds < MAX_ROUNDS {
            let r = self.residual_mm(tau, target_mm);
            if r.abs() <= tolerance_mm {
                break;
            }
            if r > 0.0 {
                hi = tau;
            } else {
                lo = tau;
            }
            let g = self.slope_mm(tau);
            let next = if g > 0.0 { tau - r / g } else { f64::NAN };
            tau = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            rounds += 1;
            if hi - lo <= 4.0 * f64::EPSILON {
                break;
            }
        }
        PanelRoot { tau, rounds }
    }
}

#[cfg(test)]
mod tests;
