//! Global nearest point on a smooth curve: dense samples, then safeguarded Newton on
//! g(u) = (X(u) − p)·X'(u) = 0 around the best local minima of the sampled distance.

use nalgebra::Vector3;

type Eval<'a> = dyn Fn(f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) + 'a;

/// The parameter in [sample(0), sample(count − 1)] (samples increasing) of the curve point
/// nearest `p`. `eval(u)` returns X, X', X''.
///
/// Every local minimum of the distance inside the range is a root of
/// g(u) = (X(u) − p)·X'(u) where g goes from − to +; each sample interval where it does so is
/// refined by safeguarded Newton, and the two ends are candidates too; the nearest wins. (Only
/// refining the local minima of the *sampled* distance, as an earlier version did, misses a
/// minimum when a span bends back within one sample interval: found by the soak tests, see
/// tests/regressions.rs.)
pub(crate) fn closest(
    eval: &Eval<'_>,
    sample: &dyn Fn(usize) -> f64,
    count: usize,
    p: &Vector3<f64>,
) -> f64 {
    if count == 0 {
        return 0.0;
    }
    let g = |u: f64| {
        let (x, d1, _) = eval(u);
        let r = x - p;
        (r.dot(&d1), r.norm_squared())
    };
    let first = sample(0);
    let (mut g_prev, d0) = g(first);
    let mut answer = (d0, first);
    let take = |d: f64, u: f64, answer: &mut (f64, f64)| {
        if d < answer.0 || (d == answer.0 && u < answer.1) {
            *answer = (d, u);
        }
    };
    let mut u_prev = first;
    for k in 1..count {
        let u = sample(k);
        let (g_here, d_here) = g(u);
        take(d_here, u, &mut answer);
        if g_prev < 0.0 && g_here > 0.0 {
            let (d, root) = refine(eval, p, u_prev, u, 0.5 * (u_prev + u));
            take(d, root, &mut answer);
        }
        g_prev = g_here;
        u_prev = u;
    }
    answer.1
}

/// The nearest point in [lo, hi]: the root of g when g changes sign from − to + (then neither
/// end is a minimum), else the best of lo, hi and u0. The root is returned as found, not
/// re-ranked by distance: the distance is flat at a minimum, so comparing distances would
/// only resolve u to about √ε.
fn refine(eval: &Eval<'_>, p: &Vector3<f64>, lo: f64, hi: f64, u0: f64) -> (f64, f64) {
    let g = |u: f64| {
        let (x, d1, d2) = eval(u);
        let r = x - p;
        (r.dot(&d1), d2.dot(&r) + d1.norm_squared(), r.norm_squared())
    };
    let (g_lo, _, d_lo) = g(lo);
    let (g_hi, _, d_hi) = g(hi);
    if !(g_lo < 0.0 && g_hi > 0.0) {
        let (_, _, d0) = g(u0);
        let mut best = (d_lo, lo);
        for (d, u) in [(d0, u0), (d_hi, hi)] {
            if d < best.0 {
                best = (d, u);
            }
        }
        return best;
    }
    let (mut a, mut b) = (lo, hi);
    let mut u = u0.clamp(lo, hi);
    let mut d = f64::INFINITY;
    for _ in 0..100 {
        let (gu, dg, du) = g(u);
        d = du;
        if gu == 0.0 || !gu.is_finite() {
            break;
        }
        if gu < 0.0 {
            a = u;
        } else {
            b = u;
        }
        let newton = u - gu / dg;
        let next = if dg > 0.0 && newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        let scale = 4.0 * f64::EPSILON * (1.0 + u.abs());
        let done = (next - u).abs() <= scale || b - a <= scale;
        u = next;
        if done {
            d = g(u).2;
            break;
        }
    }
    (d, u)
}
