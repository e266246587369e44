//! Gauss-Legendre quadrature of a curve's speed |X'(u)|: fixed rules for short intervals and an
//! adaptive bisection scheme for long ones.
//!
//! The speed of a polynomial or spline piece is the square root of a polynomial, analytic
//! wherever the curve does not stop, so Gauss-Legendre rules converge geometrically: an
//! 8-point rule integrates polynomials up to degree 15 exactly and is accurate to round-off on
//! any interval that is short compared with the distance to the speed's nearest complex zero.

/// Positive nodes of the 8-point Gauss-Legendre rule on [-1, 1] (the rule is symmetric).
/// Computed by Newton's method on P_8 in 40-digit arithmetic; checked in the unit tests below.
#[allow(clippy::excessive_precision)] // digits as computed; the f64 is the nearest
const GL8_NODES: [f64; 4] = [
    0.183_434_642_495_649_804_94,
    0.525_532_409_916_328_985_82,
    0.796_666_477_413_626_739_59,
    0.960_289_856_497_536_231_68,
];
/// Weights of [`GL8_NODES`].
#[allow(clippy::excessive_precision)] // digits as computed; the f64 is the nearest
const GL8_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_361_982_97,
    0.313_706_645_877_887_287_34,
    0.222_381_034_453_374_470_54,
    0.101_228_536_290_376_259_15,
];
/// Positive nodes and weights of the 4-point rule (same computation as [`GL8_NODES`]).
#[allow(clippy::excessive_precision)] // digits as computed; the f64 is the nearest
const GL4_NODES: [f64; 2] = [0.339_981_043_584_856_264_80, 0.861_136_311_594_052_575_22];
#[allow(clippy::excessive_precision)] // digits as computed; the f64 is the nearest
const GL4_WEIGHTS: [f64; 2] = [0.652_145_154_862_546_142_63, 0.347_854_845_137_453_857_37];
/// Positive node of the 3-point rule, sqrt(3/5); the middle node is 0.
#[allow(clippy::excessive_precision)] // digits as computed; the f64 is the nearest
const GL3_NODE: f64 = 0.774_596_669_241_483_377_04;
const GL3_OUTER_WEIGHT: f64 = 5.0 / 9.0;
const GL3_MIDDLE_WEIGHT: f64 = 8.0 / 9.0;

/// A bisection is accepted when the 8-point rule on the whole panel and on its two halves agree
/// to this fraction of the panel's integral. The halves' sum is then ~2^16 times more accurate
/// than the difference, i.e. at round-off. Below ~1e-15 the test would chase noise.
const REL_TOL: f64 = 1e-13;
/// Absolute floor of the acceptance test, in mm: far below the 1e-9 mm placement contract,
/// it only matters where the speed vanishes (a cusp), where the integral itself is tiny.
const ABS_TOL_MM: f64 = 1e-17;
/// Deepest bisection: a panel 2^-50 of the interval is below f64 resolution of its ends.
const MAX_DEPTH: usize = 50;
/// Cap on panels examined, so that no input (even one producing NaN) can loop for long.
const MAX_PANELS: usize = 200_000;

/// 8-point Gauss-Legendre estimate of the integral of `f` over [a, b] (signed by b - a).
#[inline]
pub(crate) fn gauss8(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let mut sum = 0.0;
    for (x, w) in GL8_NODES.iter().zip(&GL8_WEIGHTS) {
        let dx = half * x;
        sum += w * (f(mid - dx) + f(mid + dx));
    }
    sum * half
}

/// 4-point Gauss-Legendre estimate (exact up to degree 7). On an interval 20 times narrower
/// than a validated panel its error is below 1e-20 relative: an analytic integrand whose
/// 8-point error on the panel P is ≤ 1e-13 has a Bernstein ellipse ρ ≥ 6.5 about P, ρ ≥ 26
/// about P/4 (the recorded panel) and ρ ≥ 500 about P/80, where ρ^-8 < 1e-21.
#[inline]
pub(crate) fn gauss4(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let (d0, d1) = (half * GL4_NODES[0], half * GL4_NODES[1]);
    half * (GL4_WEIGHTS[0] * (f(mid - d0) + f(mid + d0))
        + GL4_WEIGHTS[1] * (f(mid - d1) + f(mid + d1)))
}

/// 3-point Gauss-Legendre estimate (exact for polynomials up to degree 5); used only on
/// intervals a thousand times shorter than a recorded panel (ρ ≥ 26 000, ρ^-6 < 1e-26).
#[inline]
pub(crate) fn gauss3(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let half = 0.5 * (b - a);
    let mid = 0.5 * (a + b);
    let dx = half * GL3_NODE;
    half * (GL3_OUTER_WEIGHT * (f(mid - dx) + f(mid + dx)) + GL3_MIDDLE_WEIGHT * f(mid))
}

/// Result of [`adaptive`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Integral {
    /// The integral, NaN if the integrand produced a non-finite value.
    pub value: f64,
    /// Width of the narrowest panel on which the 8-point rule passed the acceptance test
    /// (infinity if none did). A single 8-point rule on any interval a few times narrower is
    /// accurate to round-off: this is what [`super::Pieces::panel`] records.
    pub min_panel: f64,
}

/// Adaptive Gauss-Legendre integration of `f` over [a, b] (a ≤ b, both finite): bisect until the
/// 8-point rule on a panel agrees with the sum over its halves to [`REL_TOL`]; return the sum of
/// the accepted halves. Depth-first with a fixed stack, no allocation.
///
/// `noise` bounds the round-off of f itself (absolute, per unit of the variable; 0 for an
/// integrand exact to a few ulps): a panel is also accepted when its two estimates differ by
/// no more than 2·noise·width, as they may from round-off alone. Without it, an integrand
/// whose evaluation cancels (a wild polynomial fit) never meets [`REL_TOL`] and is bisected to
/// the panel cap — at every call (docs/hardening.md, finding 8).
pub(crate) fn adaptive(f: &impl Fn(f64) -> f64, a: f64, b: f64, noise: f64) -> Integral {
    adaptive_each(f, a, b, noise, |_| {})
}

/// One panel [`adaptive`] accepted: [lo, hi] (mm of the parameter), its integral, and whether
/// the 8-point rule passed the acceptance test on it (false: the depth or panel cap was hit and
/// `value` is the best estimate, not a validated one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Panel {
    pub lo: f64,
    pub hi: f64,
    pub value: f64,
    pub converged: bool,
}

/// [`adaptive`], calling `on_panel` with every accepted panel in increasing order of the
/// parameter (the panels tile [a, b]); nothing is called for an empty interval, and the calls
/// stop at the first non-finite value (the result is then NaN).
pub(crate) fn adaptive_each(
    f: &impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    noise: f64,
    mut on_panel: impl FnMut(Panel),
) -> Integral {
    if b.is_nan() || a.is_nan() || b <= a {
        return Integral {
            value: 0.0,
            min_panel: f64::INFINITY,
        };
    }
    // Each entry: (lo, hi, 8-point estimate on [lo, hi], depth). The left half is pushed last,
    // so it is taken first: panels are accepted from a to b.
    let mut stack = [(0.0, 0.0, 0.0, 0usize); MAX_DEPTH + 2];
    let mut top = 1;
    stack[0] = (a, b, gauss8(f, a, b), 0);
    let mut sum = 0.0;
    let mut compensation = 0.0;
    let mut min_panel = f64::INFINITY;
    let mut panels = 0;
    while top > 0 {
        top -= 1;
        let (lo, hi, whole, depth) = stack[top];
        panels += 1;
        let mid = 0.5 * (lo + hi);
        let left = gauss8(f, lo, mid);
        let right = gauss8(f, mid, hi);
        let fine = left + right;
        if !fine.is_finite() || !whole.is_finite() {
            return Integral {
                value: f64::NAN,
                min_panel: 0.0,
            };
        }
        let converged =
            (fine - whole).abs() <= REL_TOL * fine.abs() + ABS_TOL_MM + 2.0 * noise * (hi - lo);
        let exhausted = depth >= MAX_DEPTH
            || panels >= MAX_PANELS
            || top + 2 > stack.len()
            || !(mid > lo && mid < hi);
        if converged || exhausted {
            if converged {
                min_panel = min_panel.min(hi - lo);
            }
            on_panel(Panel {
                lo,
                hi,
                value: fine,
                converged,
            });
            // Kahan summation: thousands of panels must not lose the last digits.
            let y = fine - compensation;
            let t = sum + y;
            compensation = (t - sum) - y;
            sum = t;
        } else {
            stack[top] = (mid, hi, right, depth + 1);
            stack[top + 1] = (lo, mid, left, depth + 1);
            top += 2;
        }
    }
    Integral {
        value: sum,
        min_panel,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both rules integrate monomials exactly up to their degree 2n-1: x^k over [-1, 2].
    #[test]
    fn rules_are_exact_on_polynomials_of_their_degree() {
        for k in 0..=15 {
            let exact = (2f64.powi(k + 1) - (-1f64).powi(k + 1)) / f64::from(k + 1);
            let g8 = gauss8(&|x: f64| x.powi(k), -1.0, 2.0);
            assert!((g8 - exact).abs() <= 1e-13 * exact.abs().max(1.0), "k={k}");
            if k <= 7 {
                let g4 = gauss4(&|x: f64| x.powi(k), -1.0, 2.0);
                assert!((g4 - exact).abs() <= 1e-13 * exact.abs().max(1.0), "k={k}");
            }
            if k <= 5 {
                let g3 = gauss3(&|x: f64| x.powi(k), -1.0, 2.0);
                assert!((g3 - exact).abs() <= 1e-14 * exact.abs().max(1.0), "k={k}");
            }
        }
    }

    /// Weights sum to 2 and each node is a root of P_8 (three-term recurrence).
    #[test]
    fn nodes_are_roots_of_legendre_p8() {
        let w: f64 = GL8_WEIGHTS.iter().sum();
        assert!((2.0 * w - 2.0).abs() < 1e-15);
        for &x in &GL8_NODES {
            let (mut p0, mut p1) = (1.0, x);
            for j in 2..=8 {
                let jf = f64::from(j);
                let p2 = ((2.0 * jf - 1.0) * x * p1 - (jf - 1.0) * p0) / jf;
                p0 = p1;
                p1 = p2;
            }
            assert!(p1.abs() < 1e-15, "P8({x}) = {p1}");
        }
    }

    /// A kink (|x|, not analytic) still converges, to well below 1e-12.
    #[test]
    fn adaptive_handles_a_kink_and_a_smooth_integrand() {
        let r = adaptive(&|x: f64| (x - 0.3).abs(), 0.0, 1.0, 0.0);
        assert!((r.value - (0.045 + 0.245)).abs() < 1e-14, "{}", r.value);
        let r = adaptive(&|x: f64| x.exp(), 0.0, 3.0, 0.0);
        assert!((r.value - (3f64.exp() - 1.0)).abs() < 1e-13);
        assert!(r.min_panel > 0.0);
    }

    #[test]
    fn adaptive_reports_nan_and_empty_intervals() {
        assert!(adaptive(&|_| f64::NAN, 0.0, 1.0, 0.0).value.is_nan());
        assert_eq!(adaptive(&|x: f64| x, 1.0, 1.0, 0.0).value, 0.0);
        assert_eq!(adaptive(&|x: f64| x, 2.0, 1.0, 0.0).value, 0.0);
    }
}
