//! Global nearest point on a smooth curve: dense samples, then safeguarded Newton on
//! g(u) = (X(u) − p)·X'(u) = 0 around the best local minima of the sampled distance.

use nalgebra::Vector3;

type Eval<'a> = dyn Fn(f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) + 'a;

/// Local minima of the sampled distance refined with Newton: a few suffice, since the curve
/// is sampled densely enough for the nearest one to be among them.
const CANDIDATES: usize = 8;

/// The parameter in [sample(0), sample(count − 1)] (samples increasing) of the curve point
/// nearest `p`. `eval(u)` returns X, X', X''.
pub(crate) fn closest(
    eval: &Eval<'_>,
    sample: &dyn Fn(usize) -> f64,
    count: usize,
    p: &Vector3<f64>,
) -> f64 {
    if count == 0 {
        return 0.0;
    }
    let dist = |u: f64| (eval(u).0 - p).norm_squared();
    // (distance², index) of the best local minima, sorted by distance.
    let mut best: Vec<(f64, usize)> = Vec::with_capacity(CANDIDATES + 1);
    let mut consider = |d: f64, k: usize| {
        if best.len() < CANDIDATES || d < best[best.len() - 1].0 {
            let at = best.partition_point(|&(e, _)| e <= d);
            best.insert(at, (d, k));
            best.truncate(CANDIDATES);
        }
    };
    let mut prev = f64::INFINITY;
    let mut here = dist(sample(0));
    for k in 0..count {
        let next = if k + 1 < count {
            dist(sample(k + 1))
        } else {
            f64::INFINITY
        };
        if here <= prev && here <= next {
            consider(here, k);
        }
        prev = here;
        here = next;
    }
    let mut answer = (f64::INFINITY, sample(0));
    for &(_, k) in &best {
        let lo = sample(k.saturating_sub(1));
        let hi = sample((k + 1).min(count - 1));
        let (d, u) = refine(eval, p, lo, hi, sample(k));
        if d < answer.0 || (d == answer.0 && u < answer.1) {
            answer = (d, u);
        }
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
