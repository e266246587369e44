//! The orientation analysis against closed forms: eq. (29)'s trapezoid of the paper's rate,
//! the geodesic's constant-axis angular velocity, Algorithm 1's coplanar axes, distances.

use lieplan::profile::{Limits, Profile};
use lieplan::Method;
use lieplan::{
    so3,
    testing::{demo, tol},
};
use lieplan::{
    summary::Comparison,
    testing::analysis::{plane_normal, Track},
};
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::TAU;

fn paper_poses() -> (nalgebra::Rotation3<f64>, nalgebra::Rotation3<f64>) {
    let a0 =
        so3::try_from_matrix(&demo::matrix(&demo::A0), tol::USER_MATRIX_ORTHOGONALITY).unwrap();
    let an =
        so3::try_from_matrix(&demo::matrix(&demo::AN), tol::USER_MATRIX_ORTHOGONALITY).unwrap();
    (a0, an)
}

fn demo_profile() -> Profile {
    let limits = Limits {
        period_s: 1e-3,
        max_velocity_mm_s: 100.0,
        max_acceleration_mm_s2: 100.0,
        max_jerk_mm_s3: None,
    };
    Profile::new(1004.9, &limits).unwrap()
}

/// Eq. (27)-(29) with ERRATA's index ranges: (ω_k − ω_{k−1})/T = (ω_N − ω_0)·s_k/(L·T), a
/// trapezoid in time that rises over N0 ticks, stays flat, and falls symmetrically.
#[test]
fn the_paper_rate_of_algorithm_1_is_the_trapezoid_of_eq_29() {
    let (a0, an) = paper_poses();
    let p = demo_profile();
    let i = Method::LieAlgebra.interpolator(&a0, &an);
    let mut track = Track::new(Method::LieAlgebra, p.period_s, &a0, &an);
    let dw = so3::log(&an) - so3::log(&a0);
    for k in 0..=p.n() {
        let s = track.push(i.pose(p.fraction(k)));
        let expect = dw * (p.step_mm(k) / (p.length_mm * p.period_s));
        // ω_k differences of O(1) vectors divided by T = 1e-3: round-off ~1e-16/1e-3 = 1e-13
        assert!(
            (s.paper_rate - expect).norm() < 2e-12,
            "k = {k}: {} vs {}",
            s.paper_rate,
            expect
        );
    }
    // in the cruise the rate is flat at (ω_N − ω_0)·v'/L (eq. 29, middle case)
    let flat = dw * (p.velocity_mm_s / p.length_mm);
    let mut t2 = Track::new(Method::LieAlgebra, p.period_s, &a0, &an);
    let mut mid = None;
    for k in 0..=5000 {
        mid = Some(t2.push(i.pose(p.fraction(k))));
    }
    assert!((mid.unwrap().paper_rate - flat).norm() < 2e-12);
}

/// The geodesic turns about one fixed axis at a rate ∝ the path speed: the physical angular
/// velocity is (A_0·ω_rel)·d·s_k/(L·T) with d = |ω_rel|, in the platform frame.
#[test]
fn the_geodesic_angular_velocity_has_a_fixed_axis_and_follows_the_speed() {
    let (a0, an) = paper_poses();
    let p = demo_profile();
    let i = Method::Geodesic.interpolator(&a0, &an);
    let w_rel = so3::log(&(a0.inverse() * an));
    let spatial = a0 * w_rel; // the axis in the platform frame
    let mut track = Track::new(Method::Geodesic, p.period_s, &a0, &an);
    for k in 0..=p.n() {
        let s = track.push(i.pose(p.fraction(k)));
        let expect = spatial * (p.step_mm(k) / (p.length_mm * p.period_s));
        // the per-tick rotation is ~3e-5 rad, resolved by log to ~1e-16 absolute: / T = 1e-13
        assert!((s.angular_velocity - expect).norm() < 1e-11, "k = {k}");
    }
    let summary = track.finish(so3::distance(&a0, &an));
    assert!((summary.travel_ratio.unwrap() - 1.0).abs() < 1e-9);
}

#[test]
fn algorithm_1_axes_are_coplanar_and_euler_axes_are_not() {
    let (a0, an) = paper_poses();
    let p = demo_profile();
    let n = plane_normal(&so3::log(&a0), &so3::log(&an)).unwrap();
    assert!((n.norm() - 1.0).abs() < 1e-15);
    let mut lie = Track::new(Method::LieAlgebra, p.period_s, &a0, &an);
    let mut eul = Track::new(Method::EulerXyz, p.period_s, &a0, &an);
    let (il, ie) = (
        Method::LieAlgebra.interpolator(&a0, &an),
        Method::EulerXyz.interpolator(&a0, &an),
    );
    let mut cmp = Comparison::new();
    for k in 0..=p.n() {
        let (rl, re) = (il.pose(p.fraction(k)), ie.pose(p.fraction(k)));
        lie.push(rl);
        eul.push(re);
        cmp.push(k, &rl, &re);
    }
    let d = so3::distance(&a0, &an);
    let (sl, se) = (lie.finish(d), eul.finish(d));
    assert!(
        sl.coplanarity_residual.unwrap() < 1e-15,
        "{:?}",
        sl.coplanarity_residual
    );
    assert!(se.coplanarity_residual.unwrap() > 1e-3);
    // ERRATA.md: about 0.008 rad near point 5,500
    assert!((cmp.max_distance_rad - 0.008).abs() < 5e-4 && (cmp.at as i64 - 5500).abs() < 100);

    // The same maximum by a route that shares nothing with lieplan's so3 and plan: nalgebra's
    // quaternions. Algorithm 1 is exp((1 − l)ω_0 + l·ω_N) with ω by scaled_axis and exp by
    // from_scaled_axis; X-Y-Z Euler angles are read off the matrices (A = Rx(α)Ry(β)Rz(γ):
    // r13 = sβ, r12 = −cβ·sγ, r23 = −sα·cβ), α and γ taken the short way, and recomposed by
    // from_axis_angle; the distance is angle_to.
    let (q0, qn) = (
        UnitQuaternion::from_rotation_matrix(&a0),
        UnitQuaternion::from_rotation_matrix(&an),
    );
    let (w0, wn) = (q0.scaled_axis(), qn.scaled_axis());
    let euler = |r: &nalgebra::Rotation3<f64>| {
        let m = r.matrix();
        Vector3::new(
            (-m[(1, 2)]).atan2(m[(2, 2)]),
            m[(0, 2)].atan2(m[(0, 0)].hypot(m[(0, 1)])),
            (-m[(0, 1)]).atan2(m[(0, 0)]),
        )
    };
    let (e0, mut en) = (euler(&a0), euler(&an));
    for i in [0, 2] {
        en[i] -= TAU * ((en[i] - e0[i]) / TAU).round();
    }
    let (mut max, mut at) = (0.0f64, 0u64);
    for k in 0..=p.n() {
        let l = p.fraction(k);
        let e = e0 + (en - e0) * l;
        let lie = UnitQuaternion::from_scaled_axis(w0 + (wn - w0) * l);
        let eul = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), e.x)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), e.y)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), e.z);
        let d = lie.angle_to(&eul);
        if d > max {
            (max, at) = (d, k);
        }
    }
    // angle_to is 2·acos(w): at 0.008 rad a 1e-16 error of w is ~2ε/sin(θ/2) ≈ 3e-14 rad, and
    // both routes build the poses to ~1e-16; 1e-12 leaves 30× margin. Near the maximum,
    // neighbouring ticks differ by ~1e-10 rad, so the tick is the same.
    assert!(
        (cmp.max_distance_rad - max).abs() < 1e-12,
        "{} vs {max}",
        cmp.max_distance_rad
    );
    assert_eq!(cmp.at, at);
}

#[test]
fn parallel_end_logs_span_no_plane() {
    let a = so3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3));
    let b = so3::exp(&nalgebra::Vector3::new(0.2, 0.4, 0.6));
    assert!(plane_normal(&so3::log(&a), &so3::log(&b)).is_none());
    let mut t = Track::new(Method::LieAlgebra, 1e-3, &a, &b);
    t.push(a);
    t.push(b);
    assert_eq!(t.finish(so3::distance(&a, &b)).coplanarity_residual, None);
}

/// End poses a half turn apart: the geodesic has two equally short ways and takes one; the
/// summary says so when the geodesic is planned, and not otherwise.
#[test]
fn a_half_turn_between_the_end_poses_is_warned_of_when_the_geodesic_is_planned() {
    let text = |method: &str, compare: &str| {
        format!(
            "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\n\
             [path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }}\n\
             [orientation]\nmethod = \"{method}\"\nstart = {{ euler_xyz_deg = [0.0, 0.0, 10.0] }}\n\
             end = {{ euler_xyz_deg = [180.0, 0.0, 10.0] }}\ncompare = [{compare}]\n"
        )
    };
    let warnings = |method: &str, compare: &str| {
        let file = std::path::Path::new("half-turn.toml");
        let config = lieplan::config::Config::parse(&text(method, compare), file).unwrap();
        let plan =
            lieplan::Plan::new(&lieplan::PlanConfig::from_config(config, file, None)).unwrap();
        plan.summary().warnings.clone()
    };
    let says = |w: &[String]| w.iter().any(|w| w.contains("half turn apart"));
    assert!(
        says(&warnings("geodesic", "")),
        "{:?}",
        warnings("geodesic", "")
    );
    assert!(says(&warnings("lie-algebra", "\"geodesic\"")));
    assert!(
        !says(&warnings("euler-xyz", "")),
        "{:?}",
        warnings("euler-xyz", "")
    );
}

/// A turn about one fixed axis through a half turn: the principal rotation vector jumps from
/// +π·u to −π·u (the same rotation) and its raw difference over T would be a spike of 2π/T
/// (6283 rad/s at T = 1 ms). The eq. (28) rate follows the continuous branch, so it is the
/// turn's own rate θ̇·u at every tick (closed form: θ_k = θ_0 + c·k, rate c/T along u), and
/// the summary's max_paper_rate_rad_s is that rate, not the jump.
#[test]
fn the_paper_rate_follows_the_rotation_vector_through_a_half_turn() {
    let u = Vector3::new(0.3, -0.5, 0.8).normalize();
    let period_s = 1e-3;
    let (theta0, c) = (2.9, 1e-3); // 2.9 rad to 4.9 rad in 2000 ticks, through π at k = 242
    let pose = |k: u64| so3::exp(&(u * (theta0 + c * k as f64)));
    let (a0, an) = (pose(0), pose(2000));
    let mut track = Track::new(Method::Geodesic, period_s, &a0, &an);
    for k in 0..=2000u64 {
        let s = track.push(pose(k));
        let expect = if k == 0 {
            Vector3::zeros()
        } else {
            u * (c / period_s)
        };
        // log resolves angles near π to ~1e-15 rad (the robust branch, docs/so3.md): / T 1e-12
        assert!(
            (s.paper_rate - expect).norm() < 1e-9,
            "k = {k}: {} vs {}",
            s.paper_rate,
            expect
        );
    }
    let summary = track.finish(so3::distance(&a0, &an));
    assert!(
        (summary.max_paper_rate_rad_s - c / period_s).abs() < 1e-9,
        "{}",
        summary.max_paper_rate_rad_s
    );
}

/// The unwrapped vector is the same rotation as the principal one, and the nearest such
/// vector to the previous one: over random pairs, exp agrees and no other branch
/// u(θ + 2πn), n in −3..=3, is closer.
#[test]
fn unwrapping_keeps_the_rotation_and_picks_the_nearest_branch() {
    use lieplan::testing::analysis::unwrap_rotation_vector;
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    for _ in 0..10_000 {
        let w = so3::log(&so3::exp(&(Vector3::new(next(), next(), next()) * 3.1)));
        let prev = Vector3::new(next(), next(), next()) * 12.0;
        let got = unwrap_rotation_vector(&w, &prev);
        // exp of a vector of norm up to ~15 rad: entries agree to ~1e-14
        assert!((so3::exp(&got).matrix() - so3::exp(&w).matrix()).norm() < 1e-12);
        let theta = w.norm();
        if theta > 0.0 {
            let u = w / theta;
            for n in -3..=3 {
                let other = u * (theta + TAU * f64::from(n));
                assert!((got - prev).norm() <= (other - prev).norm() + 1e-12);
            }
        }
    }
}
