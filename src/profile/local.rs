//! Slowing only where the path needs it: a speed limit along the path v_max(s) (from every
//! constraint that depends on the position along it: the scan's angular speed, each joint's
//! speed through dq/ds, the rotary's, the pulser's rate) and the time-optimal speed profile
//! under it and the acceleration limit a, by the forward-backward pass that TOPP-style planners
//! use, sampled at t = kT.
//!
//! **The speed limit.** v_max is piecewise constant: cap c_i on [s_i, s_{i+1}]
//! ([`SpeedLimit`]), each cap tagged with the constraint that set it ([`Binding`]).
//!
//! **The pass.** In the phase plane (s, v²) a motion at constant acceleration ±a is a straight
//! line of slope ±2a, so the fastest motion under the caps is exact on nodes: w_i ≤
//! min(c_{i−1}, c_i)² at the interior nodes and w_0 = w_m = 0 (rest to rest); forward
//! w_{i+1} ← min(w_{i+1}, w_i + 2aΔ_i), backward w_i ← min(w_i, w_{i+1} + 2aΔ_i); inside
//! interval i, v²(s) = min(c_i², w_i + 2a(s − s_i), w_{i+1} + 2a(s_{i+1} − s)): an
//! acceleration, a cruise at c_i, a deceleration, each possibly empty. No motion under the
//! same caps and |dv/dt| ≤ a is faster at any s (the forward value is the most any motion can
//! reach from rest, the backward the most from which it can still stop), so the profile is
//! time-optimal for them: with one cap it is the paper's trapezoid before quantisation.
//!
//! **Quantisation.** The continuous motion takes t_c; the plan takes N = ⌈t_c/T⌉ ticks and
//! runs the same motion slower by σ = t_c/(N·T) ≤ 1 (speeds ×σ, the acceleration ×σ²), so that
//! S_N = L exactly and the last tick is a whole tick, as eq. (21) asks. Each tick's s_k/T is a
//! mean of the continuous speed over the tick and its backward difference over T a mean of
//! the acceleration (a triangle kernel), so neither exceeds its limit on the ticks: a speed
//! limit v_max(s) held by the continuous motion at every s is held by every tick whose
//! quantity is a mean of it (an angle between two ticks' orientations is at most the integral
//! of the angular speed), which is what makes the pass safe to quantise.

use super::local_motion::{finish, Piece, SlowStretch};
use super::speed_limit::{Binding, SpeedLimit};
use super::{Profile, ProfileError};

impl Profile {
    /// The time-optimal profile under `limit` (rest to rest, caps at most
    /// `max_velocity_mm_s`: caps above it are lowered to it) and the acceleration limit
    /// `max_acceleration_mm_s2`, quantised to `period_s`.
    ///
    /// # Errors
    /// A limit that is not finite and > 0, or more than
    /// [`tol::MAX_TICKS`](crate::tol::MAX_TICKS) ticks.
    pub fn local(
        limit: &SpeedLimit,
        period_s: f64,
        max_velocity_mm_s: f64,
        max_acceleration_mm_s2: f64,
    ) -> Result<Profile, ProfileError> {
        Profile::local_limited(
            limit,
            &super::Limits::trapezoid(period_s, max_velocity_mm_s, max_acceleration_mm_s2),
        )
    }

    /// [`Profile::local`] under `limits`: with a jerk limit, plateaus and jerk-limited
    /// transitions between them (`local_scurve.rs`; not time-optimal), else the
    /// forward-backward pass.
    ///
    /// # Errors
    /// As [`Profile::local`].
    pub fn local_limited(
        limit: &SpeedLimit,
        limits: &super::Limits,
    ) -> Result<Profile, ProfileError> {
        let (period_s, max_velocity_mm_s, max_acceleration_mm_s2) = (
            limits.period_s,
            limits.max_velocity_mm_s,
            limits.max_acceleration_mm_s2,
        );
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(ProfileError::NotPositive { name, value })
            }
        };
        let t = positive("period_s", period_s)?;
        let v = positive("max_velocity_mm_s", max_velocity_mm_s)?;
        let a = positive("max_acceleration_mm_s2", max_acceleration_mm_s2)?;
        let l = positive("path length (mm)", limit.length_mm())?;
        let mut limit = limit.clone();
        limit.lower(0.0, l, v, Binding::PathSpeed);
        let limit = limit.merged();
        if let Some(j) = limits.max_jerk_mm_s3 {
            let j = positive("max_jerk_mm_s3", j)?;
            return super::local_scurve::plan(&limit, t, v, a, j);
        }
        let (nodes, caps) = (limit.nodes_mm(), limit.caps_mm_s());
        let m = caps.len();
        // v² at the nodes: the caps, then what acceleration allows from rest and to rest
        let mut w = vec![0.0; m + 1];
        for i in 1..m {
            let c = caps[i - 1].min(caps[i]);
            w[i] = c * c;
        }
        for i in 0..m {
            w[i + 1] = w[i + 1].min(w[i] + 2.0 * a * (nodes[i + 1] - nodes[i]));
        }
        for i in (0..m).rev() {
            w[i] = w[i].min(w[i + 1] + 2.0 * a * (nodes[i + 1] - nodes[i]));
        }
        let mut pieces: Vec<Piece> = Vec::with_capacity(m + 2);
        let mut t0 = 0.0;
        let mut peak_mm_s = 0.0f64;
        let mut push = |s0: f64, s1: f64, v0: f64, v1: f64, acc: f64| {
            if s1 <= s0 {
                return;
            }
            peak_mm_s = peak_mm_s.max(v0).max(v1);
            let dt = if acc == 0.0 {
                (s1 - s0) / v0
            } else {
                (v1 - v0) / acc
            };
            if dt.is_nan() || dt <= 0.0 {
                return;
            }
            pieces.push(Piece {
                t0_s: t0,
                s0_mm: s0,
                s1_mm: s1,
                v0_mm_s: v0,
                a_mm_s2: acc,
                jerk_mm_s3: 0.0,
            });
            t0 += dt;
        };
        for i in 0..m {
            let (s0, s1, c2) = (nodes[i], nodes[i + 1], caps[i] * caps[i]);
            let (w0, w1) = (w[i], w[i + 1]);
            let d = s1 - s0;
            // where the acceleration line from s0 meets the deceleration line into s1
            let x_peak = ((w1 - w0 + 2.0 * a * d) / (4.0 * a)).clamp(0.0, d);
            let peak2 = w0 + 2.0 * a * x_peak;
            if peak2 <= c2 {
                let sm = s0 + x_peak;
                let vp = peak2.max(0.0).sqrt();
                push(s0, sm, w0.sqrt(), vp, a);
                push(sm, s1, vp, w1.sqrt(), -a);
            } else {
                let c = caps[i];
                let sa = (s0 + (c2 - w0).max(0.0) / (2.0 * a)).min(s1);
                let sd = (s1 - (c2 - w1).max(0.0) / (2.0 * a)).max(sa);
                push(s0, sa, w0.sqrt(), c, a);
                push(sa, sd, c, c, 0.0);
                push(sd, s1, c, w1.sqrt(), -a);
            }
        }
        let stretches = slow_stretches(&limit, v);
        finish(pieces, t0, t, l, v, a, peak_mm_s, stretches)
    }
}

/// The runs of intervals whose cap is below the full speed `v` (by more than one part in
/// 10⁹), each with its lowest cap.
fn slow_stretches(limit: &SpeedLimit, v: f64) -> Vec<SlowStretch> {
    let mut out: Vec<SlowStretch> = Vec::new();
    let (nodes, caps, bindings) = (limit.nodes_mm(), limit.caps_mm_s(), limit.bindings());
    let mut open = false;
    for i in 0..caps.len() {
        if caps[i] < v * (1.0 - 1e-9) {
            match out.last_mut() {
                Some(s) if open => {
                    s.to_mm = nodes[i + 1];
                    if caps[i] < s.speed_mm_s {
                        s.speed_mm_s = caps[i];
                        s.binding = bindings[i];
                    }
                }
                _ => out.push(SlowStretch {
                    from_mm: nodes[i],
                    to_mm: nodes[i + 1],
                    speed_mm_s: caps[i],
                    binding: bindings[i],
                }),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Limits, Shape};

    #[test]
    fn one_cap_is_the_trapezoid_before_quantisation() {
        // L = 1004.9, v = 100, a = 100, T = 1 ms: the paper's plan, 11.049 s
        let limit = SpeedLimit::uniform(1004.9, 100.0).unwrap();
        let p = Profile::local(&limit, 1e-3, 100.0, 100.0).unwrap();
        let Shape::Local(local) = &p.shape else {
            panic!("not local")
        };
        assert!((local.continuous_duration_s() - 11.049).abs() < 1e-12);
        let trap = Profile::new(1004.9, &Limits::trapezoid(1e-3, 100.0, 100.0)).unwrap();
        assert_eq!(p.n(), trap.n());
        for k in [0, 1, 500, 1000, 5000, 10049, 11000, 11049] {
            assert!(
                (p.distance_mm(k) - trap.distance_mm(k)).abs() < 1e-9,
                "k = {k}"
            );
        }
        assert!(local.stretches().is_empty());
    }

    #[test]
    fn a_slow_stretch_is_slow_only_there() {
        // 0..100 at 100 mm/s, 40..60 capped at 20 mm/s, a = 1000
        let mut limit = SpeedLimit::uniform(100.0, 100.0).unwrap();
        limit.lower(40.0, 60.0, 20.0, Binding::AngularSpeed);
        let p = Profile::local(&limit, 1e-3, 100.0, 1000.0).unwrap();
        // closed form: accelerate to 100 (5 mm, 0.1 s), decelerate to 20 before 40
        // ((100² − 20²)/2000 = 4.8 mm, 0.08 s), 20 mm at 20 (1 s), the mirror
        let cruise = (40.0 - 5.0 - 4.8) / 100.0;
        let t_c = 2.0 * (0.1 + cruise + 0.08) + 1.0;
        let Shape::Local(local) = &p.shape else {
            panic!("not local")
        };
        assert!(
            (local.continuous_duration_s() - t_c).abs() < 1e-12,
            "{} against {t_c}: {:?}",
            local.continuous_duration_s(),
            local
        );
        assert_eq!(local.stretches().len(), 1);
        let st = local.stretches()[0];
        assert_eq!((st.from_mm, st.to_mm, st.speed_mm_s), (40.0, 60.0, 20.0));
        assert_eq!(st.binding, Binding::AngularSpeed);
        // on the ticks: within the stretch never above 20 mm/s, elsewhere near 100
        let mut fastest_outside = 0.0f64;
        for k in 1..=p.n() {
            let (s0, s1) = (p.distance_mm(k - 1), p.distance_mm(k));
            let v = (s1 - s0) / 1e-3;
            assert!(v <= 100.0 * (1.0 + 1e-12));
            // a tick wholly inside the stretch keeps its cap (one that straddles its edge
            // is a mean over both sides)
            if s0 >= 40.0 && s1 <= 60.0 {
                assert!(v <= 20.0 * (1.0 + 1e-9), "k = {k}: {v}");
            } else if s1 > 40.0 && s0 < 60.0 {
                assert!(v <= 100.0 * (1.0 + 1e-12), "k = {k}: {v}");
            } else {
                fastest_outside = fastest_outside.max(v);
            }
        }
        assert!(fastest_outside > 99.9);
        assert_eq!(p.distance_mm(p.n()), 100.0);
    }
}
