//! The seven-phase jerk-limited profile ("s-curve"), quantised to T as the paper does the
//! trapezoid: the acceleration ramps up for n_j ticks at jerk j', holds a' for n_a ticks, ramps
//! down for n_j ticks; the cruise at v' lasts n_c ticks; the deceleration mirrors the
//! acceleration. Every phase is a whole number of ticks (n_a and n_c may be 0: the phases
//! collapse on short paths), N0 = 2·n_j + n_a, N = 2·N0 + n_c.
//!
//! The continuous profile is exact: v' = L/((N0 + n_c)·T), a' = v'/((n_j + n_a)·T),
//! j' = a'/(n_j·T), so S(NT) = L (the acceleration phase covers v'·N0·T/2 by its point
//! symmetry). Each tick's arc length s_k = S(kT) − S((k−1)T) is the continuous profile's mean
//! speed over the tick times T; its backward differences over T are means of the acceleration
//! (a triangle kernel of weights summing to 1) and theirs of the jerk, so speed, acceleration
//! and jerk taken from the ticks never exceed v' ≤ v, a' ≤ a, j' ≤ j: quantisation can only
//! lengthen the motion, never break a limit (tests/profile.rs checks it tick by tick).
//!
//! Choosing the counts: for a cruise speed v', n_j + n_a ≥ v'/(aT) keeps a' ≤ a and
//! n_j·(n_j + n_a) ≥ v'/(jT²) keeps j' ≤ j, so the fewest acceleration ticks are
//! N0(v') = min over n_j of n_j + max(n_j, ⌈v'/(aT)⌉, ⌈v'/(j·n_j·T²)⌉), evaluated where that
//! minimum can be (n_j near √(v'/(jT²)) and near ⌈v'/(jT²)/⌈v'/(aT)⌉⌉, and n_j = 1).
//! With M = ⌈L/(vT)⌉ the profile cruises if N0(L/(MT)) ≤ M; otherwise M grows to the first
//! count at which it does (the speed v is then not reached). A few larger M are tried too and the
//! shortest N kept.

use super::{ceil_tol, Profile, ProfileError, Shape};
use crate::tol;

/// The s-curve's own counts and jerk (the rest is in [`Profile`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SCurve {
    /// n_j, ticks of each jerk phase (≥ 1).
    pub n_jerk: u64,
    /// j' = a'/(n_j·T), the jerk actually used, mm/s³; never above the limit.
    pub jerk_mm_s3: f64,
}

impl SCurve {
    /// n_a = N0 − 2·n_j, ticks of constant acceleration (0: the acceleration only ramps).
    pub fn n_constant_acceleration(&self, profile: &Profile) -> u64 {
        profile.n_accel - 2 * self.n_jerk
    }

    /// S_k, mm, in closed form from the phase the tick ends in (the deceleration half by
    /// symmetry, so S_N = L exactly).
    pub(crate) fn distance_mm(&self, p: &Profile, k: u64) -> f64 {
        let n = p.n();
        if k == 0 {
            return 0.0;
        }
        if k >= n {
            return p.length_mm;
        }
        let n0 = p.n_accel;
        let cruise_end = n0 + p.n_cruise;
        if k > cruise_end {
            return p.length_mm - self.distance_mm(p, n - k);
        }
        let t = p.period_s;
        let (v, a, j) = (p.velocity_mm_s, p.acceleration_mm_s2, self.jerk_mm_s3);
        let nj = self.n_jerk;
        let n_sum = n0 - nj; // n_j + n_a
        let tj = nj as f64 * t;
        let ta = n0 as f64 * t;
        if k <= nj {
            let tk = k as f64 * t;
            j * tk * tk * tk / 6.0
        } else if k <= n_sum {
            let tau = (k - nj) as f64 * t;
            j * tj * tj * tj / 6.0 + 0.5 * a * tj * tau + 0.5 * a * tau * tau
        } else if k <= n0 {
            let tau = (n0 - k) as f64 * t;
            0.5 * v * ta - v * tau + j * tau * tau * tau / 6.0
        } else {
            0.5 * v * ta + v * (k - n0) as f64 * t
        }
    }
}

/// The fewest acceleration-phase ticks N0 for cruise speed `v` (mm/s) under a and j, with its
/// n_j: see the module docs.
fn fewest_accel_ticks(v: f64, t: f64, a: f64, j: f64) -> (f64, f64) {
    let by_accel = ceil_tol(v / (a * t)).max(1.0);
    // n_j · n_sum ≥ b; divided in this order so that j·T² cannot underflow to 0 (a jerk of
    // 5e-324 mm/s³) while b itself is finite
    let b = v / t / t / j;
    let counts = |nj: f64| -> f64 { nj + nj.max(by_accel).max(ceil_tol(b / nj)) };
    let root = b.sqrt();
    let cross = ceil_tol(b / by_accel);
    let mut best = (f64::INFINITY, 1.0);
    for centre in [1.0, root.floor(), root.ceil(), cross] {
        for d in -2..=2 {
            let nj = (centre + f64::from(d)).max(1.0);
            let n0 = counts(nj);
            if n0 < best.0 || (n0 == best.0 && nj > best.1) {
                best = (n0, nj);
            }
        }
    }
    best
}

/// The quantised s-curve over L mm under v, a, j and T (all checked > 0 and finite by the
/// caller); refuses more than [`tol::MAX_TICKS`] ticks before anything is cast.
pub(super) fn plan(l: f64, t: f64, v: f64, a: f64, j: f64) -> Result<Profile, ProfileError> {
    let too_many = |ticks: f64| ProfileError::TooManyTicks {
        ticks,
        limit: tol::MAX_TICKS,
    };
    // The counts are floats until the end, and the search goes on past the tick limit (each
    // step is a closed form): a refusal says how many ticks the profile needs, not where the
    // search stopped (jerks of 1e-12 and 1e-300 had both been "262144000 ticks"). Only a
    // count beyond f64 is refused as uncountable.
    let m_speed = ceil_tol(l / (v * t)).max(1.0);
    if !m_speed.is_finite() {
        return Err(too_many(f64::INFINITY));
    }
    let feasible = |m: f64| {
        let (n0, nj) = fewest_accel_ticks(l / (m * t), t, a, j);
        (n0 <= m).then_some((n0, nj))
    };
    // the first M at which the acceleration fits: exponential, then binary search
    let mut m_first = m_speed;
    if feasible(m_first).is_none() {
        let mut hi = m_first.max(1.0);
        while feasible(hi).is_none() {
            hi *= 2.0;
            if !hi.is_finite() {
                return Err(too_many(f64::INFINITY));
            }
        }
        let mut lo = (hi / 2.0).max(m_speed); // infeasible (or m_speed itself, tried above)
        while hi - lo > 1.0 {
            let mid = ((lo + hi) / 2.0).floor();
            // beyond 2^53 the floats between lo and hi run out before they are 1 apart
            if mid <= lo || mid >= hi {
                break;
            }
            if feasible(mid).is_some() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        m_first = hi;
    }
    // N = N0 + M: a larger M lowers v' and may lower N0 by more than the tick it costs
    let mut best: Option<(f64, f64, f64, f64)> = None; // (N, M, N0, n_j)
    for extra in 0..8 {
        let m = m_first + f64::from(extra);
        if let Some((n0, nj)) = feasible(m) {
            if best.is_none_or(|(n, ..)| n0 + m < n) {
                best = Some((n0 + m, m, n0, nj));
            }
        }
    }
    let Some((n, m, best_n0, best_nj)) = best else {
        return Err(too_many(f64::INFINITY));
    };
    if !(n.is_finite() && n <= tol::MAX_TICKS as f64) {
        return Err(too_many(n));
    }
    let velocity = l / (m * t);
    let n_sum = best_n0 - best_nj;
    let acceleration = velocity / (n_sum * t);
    let jerk = acceleration / (best_nj * t);
    Ok(Profile {
        length_mm: l,
        period_s: t,
        n_accel: best_n0 as u64,
        n_cruise: (m - best_n0) as u64,
        velocity_mm_s: velocity,
        acceleration_mm_s2: acceleration,
        shape: Shape::SCurve(SCurve {
            n_jerk: best_nj as u64,
            jerk_mm_s3: jerk,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::super::Limits;
    use super::*;

    fn profile(l: f64, v: f64, a: f64, j: f64, t: f64) -> Profile {
        Profile::new(
            l,
            &Limits {
                period_s: t,
                max_velocity_mm_s: v,
                max_acceleration_mm_s2: a,
                max_jerk_mm_s3: Some(j),
            },
        )
        .unwrap()
    }

    /// Speed, acceleration and jerk from the ticks: s_k/T and its backward differences / T,
    /// less the round-off of the differencing itself (S_k carries ε·L: 2εL/T on the speed,
    /// 4εL/T² on the acceleration, 8εL/T³ on the jerk).
    fn measured(p: &Profile) -> (f64, f64, f64) {
        let t = p.period_s;
        let n = p.n();
        let v: Vec<f64> = (0..=n + 2).map(|k| p.step_mm(k) / t).collect();
        let acc: Vec<f64> = (1..v.len()).map(|k| (v[k] - v[k - 1]) / t).collect();
        let jerk: Vec<f64> = (1..acc.len()).map(|k| (acc[k] - acc[k - 1]) / t).collect();
        let max = |x: &[f64]| x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        let e = f64::EPSILON * p.length_mm;
        (
            max(&v) - 2.0 * e / t,
            max(&acc) - 4.0 * e / (t * t),
            max(&jerk) - 8.0 * e / (t * t * t),
        )
    }

    #[test]
    fn a_long_move_has_all_seven_phases_and_keeps_every_limit() {
        let p = profile(1000.0, 100.0, 100.0, 500.0, 1e-3);
        let Shape::SCurve(c) = p.shape else { panic!() };
        assert_eq!(c.n_jerk, 200, "a/j = 0.2 s");
        assert_eq!(c.n_constant_acceleration(&p), 800, "v/a − a/j = 0.8 s");
        assert_eq!(p.n_accel, 1200);
        assert_eq!(p.n_cruise, 10000 - 1200);
        assert_eq!(p.distance_mm(p.n()), 1000.0);
        let (v, a, j) = measured(&p);
        let rel = 1.0 + 1e-9;
        assert!(
            v <= 100.0 * rel && a <= 100.0 * rel && j <= 500.0 * rel,
            "{v} {a} {j}"
        );
        // S_k from the phases' formulas is continuous: no step exceeds v'T
        for k in 1..=p.n() {
            assert!(p.step_mm(k) > 0.0 && p.step_mm(k) <= p.velocity_mm_s * 1e-3 * rel);
        }
    }

    #[test]
    fn short_moves_collapse_their_phases() {
        // no cruise, no constant acceleration: 1 mm under a generous v and a
        let p = profile(1.0, 100.0, 1000.0, 1000.0, 1e-3);
        let Shape::SCurve(c) = p.shape else { panic!() };
        assert_eq!(p.n_cruise, 0);
        // the jerk alone would do; quantisation may hold the acceleration for a tick
        assert!(c.n_constant_acceleration(&p) <= 1);
        let (v, a, j) = measured(&p);
        assert!(v <= 100.0 && a <= 1000.0 * (1.0 + 1e-9) && j <= 1000.0 * (1.0 + 1e-9));
        assert_eq!(p.distance_mm(p.n()), 1.0);
        // a path shorter than one tick's worth still takes whole phases
        let tiny = profile(1e-6, 100.0, 100.0, 100.0, 1e-3);
        assert!(tiny.n() >= 2 && tiny.distance_mm(tiny.n()) == 1e-6);
    }
}
