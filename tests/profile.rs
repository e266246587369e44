//! The quantised trapezoid (module profile): closed-form cases, the paper's N, and the
//! contract over random limits.

mod common;
use lieplan::profile::{Limits, Profile, ProfileError};
use proptest::prelude::*;

fn limits(t: f64, v: f64, a: f64) -> Limits {
    Limits {
        period_s: t,
        max_velocity_mm_s: v,
        max_acceleration_mm_s2: a,
        max_jerk_mm_s3: None,
    }
}

#[test]
fn the_paper_plan_has_n_11049() {
    // ERRATA.md: v = 100 mm/s, a = 100 mm/s², T = 1 ms, L = 1004.9 mm.
    let p = Profile::new(1004.9, &limits(1e-3, 100.0, 100.0)).unwrap();
    assert_eq!(
        (p.n_accel, p.n_cruise, p.n(), p.n1()),
        (1000, 9049, 11049, 10049)
    );
    assert!((p.velocity_mm_s - 100.0).abs() < 1e-9 && (p.acceleration_mm_s2 - 100.0).abs() < 1e-9);
    // eq. (19): s_1 = aT²/2, cruise s_k = vT, symmetric ends
    assert!((p.step_mm(1) - 0.5 * 100.0 * 1e-6).abs() < 1e-15);
    assert!((p.step_mm(5000) - 0.1).abs() < 1e-12);
    assert_eq!(p.step_mm(p.n()), p.step_mm(1));
    assert!((p.duration_s() - 11.049).abs() < 1e-12);
}

#[test]
fn a_length_a_hair_above_whole_ticks_counts_as_whole() {
    let p = Profile::new(1004.900000000001, &limits(1e-3, 100.0, 100.0)).unwrap();
    assert_eq!(p.n(), 11049);
}

#[test]
fn a_short_path_is_a_triangle() {
    // L = 10 mm at v = 100, a = 100: sqrt(L/a) = 0.316 s < v/a = 1 s → triangle,
    // N0 = ceil(sqrt(10 / (100 · 1e-6))) = ceil(316.23) = 317
    let p = Profile::new(10.0, &limits(1e-3, 100.0, 100.0)).unwrap();
    assert_eq!((p.n_accel, p.n_cruise, p.n()), (317, 0, 634));
    assert!((p.acceleration_mm_s2 - 10.0 / (317.0f64 * 317.0 * 1e-6)).abs() < 1e-9);
    assert!(p.acceleration_mm_s2 <= 100.0 && p.velocity_mm_s <= 100.0);
}

#[test]
fn the_boundary_l_equals_v2_over_a_is_a_trapezoid_without_cruise() {
    // L = v²/a = 100 mm: N0 = 1000 = M, no cruise
    let p = Profile::new(100.0, &limits(1e-3, 100.0, 100.0)).unwrap();
    assert_eq!((p.n_accel, p.n_cruise), (1000, 0));
}

#[test]
fn bad_limits_are_refused_by_name() {
    for (l, t, v, a, name) in [
        (0.0, 1e-3, 1.0, 1.0, "path length"),
        (-1.0, 1e-3, 1.0, 1.0, "path length"),
        (1.0, 0.0, 1.0, 1.0, "period_s"),
        (1.0, 1e-3, -2.0, 1.0, "max_velocity_mm_s"),
        (1.0, 1e-3, 1.0, f64::NAN, "max_acceleration_mm_s2"),
        (f64::INFINITY, 1e-3, 1.0, 1.0, "path length"),
    ] {
        let e = Profile::new(l, &limits(t, v, a)).unwrap_err();
        assert!(matches!(e, ProfileError::NotPositive { .. }), "{e}");
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn plans_beyond_the_tick_limit_are_refused_before_allocating() {
    // 1e6 km at 1 mm/s and 1 ms: 1e12 ticks
    let e = Profile::new(1e9, &limits(1e-3, 1.0, 1.0)).unwrap_err();
    match e {
        ProfileError::TooManyTicks { ticks, limit } => {
            assert_eq!(limit, 100_000_000);
            assert!(ticks > 1e11);
        }
        other => panic!("{other}"),
    }
    assert!(e_string(1e9).contains("100000000"));
}

fn e_string(l: f64) -> String {
    Profile::new(l, &limits(1e-3, 1.0, 1.0))
        .unwrap_err()
        .to_string()
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

proptest! {
    #![proptest_config(common::proptest_config(300))]

    /// Σ s_k = L (1e-12 relative), s_k = s_{N+1−k}, s_k ≤ v·T, the limits held, l_0 = 0,
    /// l_N = 1, and S_k in closed form equal to the running sum.
    #[test]
    fn the_profile_keeps_its_contract(
        l in log_uniform(0.01, 5000.0),
        t in log_uniform(1e-4, 1e-2),
        v in log_uniform(1.0, 2000.0),
        a in log_uniform(1.0, 20000.0),
    ) {
        let lim = limits(t, v, a);
        let p = Profile::new(l, &lim).unwrap();
        prop_assume!(p.n() <= 2_000_000);
        // the ceilings carry a 1e-9 relative tolerance (tol.rs): the limits hold to it
        prop_assert!(p.velocity_mm_s <= v * (1.0 + 2e-9));
        prop_assert!(p.acceleration_mm_s2 <= a * (1.0 + 4e-9));
        let n = p.n();
        let mut sum = 0.0f64;
        let mut comp = 0.0f64; // Kahan, so that the check itself adds no drift
        let vt = v * t * (1.0 + 2e-9);
        // The limits, not the profile's own v' and a', against the positions it yields:
        // Δs_k = S_k − S_{k−1} from distance_mm is at most v·T and changes by at most a·T²
        // per tick. Each S_k rounds to ε·S_k and the difference adds as much: 4ε·S_k of slack.
        let at2 = a * t * t * (1.0 + 4e-9);
        let mut prev_delta = 0.0f64;
        for k in 1..=n {
            let s = p.step_mm(k);
            prop_assert!(s > 0.0 && s <= vt);
            let big = p.distance_mm(k);
            let delta = big - p.distance_mm(k - 1);
            let slack = 4.0 * f64::EPSILON * big;
            prop_assert!(delta <= vt + slack, "k = {}: Δs/T = {} > v = {}", k, delta / t, v);
            prop_assert!(
                (delta - prev_delta).abs() <= at2 + 2.0 * slack,
                "k = {}: ΔΔs/T² = {} > a = {}", k, (delta - prev_delta) / (t * t), a
            );
            prev_delta = delta;
            prop_assert_eq!(s, p.step_mm(n + 1 - k));
            let y = s - comp;
            let tt = sum + y;
            comp = (tt - sum) - y;
            sum = tt;
            if k % 997 == 0 {
                prop_assert!((p.distance_mm(k) - sum).abs() <= 1e-12 * l + 1e-15);
            }
        }
        // and it comes to rest within a·T² after the last tick
        prop_assert!(prev_delta <= at2 + 4.0 * f64::EPSILON * l);
        prop_assert!((sum - l).abs() <= 1e-12 * l, "sum {} vs L {}", sum, l);
        prop_assert_eq!(p.fraction(0), 0.0);
        prop_assert_eq!(p.fraction(n), 1.0);
        prop_assert_eq!(p.distance_mm(n), l);
    }
}

/// The paper's plan (T = 1 ms, v = a = 100, L = 1004.9 mm: N0 = 1000, N1 = 10049, N = 11049,
/// v' = a' = 100) read through `fraction`, `speed_mm_s` and the ends of `step_mm`, against
/// values worked out by hand from eqs. (17), (19) and (21):
/// - S_N0 = a'T²N0²/2 = 50 mm, S_N1 = v'T(N0/2 + N1 − N0) = 954.9 mm, and 500 ticks before the
///   end S = L − a'T²·500²/2 = 992.4 mm, so l_k = S_k / L;
/// - the speed during tick k is s_k/T: a'T(2k − 1)/2 while accelerating (0.05 mm/s at k = 1,
///   99.95 mm/s at k = N0), v' = 100 mm/s while cruising, and 0 outside 1..=N.
///
/// Each value is a handful of roundings of numbers of order 1e3 at most: a relative 1e-12 is
/// far above that round-off (~1e-15) and far below any change of formula (≥ 1e-4 here).
#[test]
fn the_paper_plan_in_closed_form_fractions_and_speeds() {
    let p = Profile::new(1004.9, &limits(1e-3, 100.0, 100.0)).unwrap();
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-12 * want.abs().max(1.0);
    let l = 1004.9;
    for (k, s) in [(1000, 50.0), (10049, 954.9), (11049 - 500, 992.4)] {
        assert!(close(p.distance_mm(k), s), "S_{k} = {}", p.distance_mm(k));
        assert!(close(p.fraction(k), s / l), "l_{k} = {}", p.fraction(k));
    }
    // l_k is strictly inside (0, 1) between the ends, and increasing
    assert!(p.fraction(1) > 0.0 && p.fraction(1) < p.fraction(2) && p.fraction(11048) < 1.0);
    for (k, v) in [
        (0, 0.0),
        (1, 0.05),
        (1000, 99.95),
        (1001, 100.0),
        (5000, 100.0),
        (10049, 100.0),
        (10050, 99.95),
        (11049, 0.05),
        (11050, 0.0),
    ] {
        assert!(close(p.speed_mm_s(k), v), "v_{k} = {}", p.speed_mm_s(k));
        assert!(close(p.speed_mm_s(k), p.step_mm(k) / 1e-3));
    }
}

/// s_k is 0 outside 1..=N (eq. 19 has no tick 0 and none after N), on both sides at once:
/// k = 0, k = N + 1 and the largest k.
#[test]
fn no_step_outside_the_ticks() {
    for (l, v, a) in [
        (1004.9, 100.0, 100.0),
        (10.0, 100.0, 100.0),
        (0.05, 100.0, 100.0),
    ] {
        let p = Profile::new(l, &limits(1e-3, v, a)).unwrap();
        let n = p.n();
        assert_eq!(p.step_mm(0), 0.0);
        assert_eq!(p.step_mm(n + 1), 0.0);
        assert_eq!(p.step_mm(u64::MAX), 0.0);
        assert!(p.step_mm(n) > 0.0 && p.step_mm(1) > 0.0);
        assert_eq!(p.distance_mm(n + 1), l);
        assert_eq!(p.fraction(n + 1), 1.0);
    }
}

/// A huge tick count is printed in scientific notation, not as 300 digits.
#[test]
fn huge_tick_counts_read_as_a_person_writes_them() {
    let text = Profile::new(1e300, &limits(1e-3, 1.0, 1.0))
        .unwrap_err()
        .to_string();
    assert!(
        // 1e300 mm at 1 mm/s and T = 1 ms: 1e303 ticks
        text.starts_with("the plan needs 1.000e303 ticks, beyond the limit of 100000000 ticks"),
        "{text}"
    );
    assert!(text.len() < 100, "{text}");
    // below 10¹² the count stays whole: 1e8 mm at 1 mm/s is about 1e11 ticks
    let text = e_string(1e8);
    let count = text.split(' ').nth(3).unwrap();
    assert!(
        count.chars().all(|c| c.is_ascii_digit()) && count.len() == 12,
        "{text}"
    );
}
