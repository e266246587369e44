//! SO(3) maps (module so3): identities over fixtures and random inputs, and an independent
//! route through nalgebra's unit quaternion.

mod common;

use common::{fixtures, rotation, rotation_vector};
use lieplan::so3;
use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

/// exp is built from a handful of products of entries of size ≤ 1: a few ulps.
const ROUND_OFF: f64 = 4e-15;

#[test]
fn every_fixture_states_its_angle() {
    for f in fixtures() {
        assert!(
            (f.omega.norm() - f.angle).abs() <= 1e-15 * f.angle.max(1e-300),
            "{}: |omega| = {} but claims {}",
            f.name,
            f.omega.norm(),
            f.angle
        );
    }
}

#[test]
fn exp_is_orthonormal_and_log_inverts_it_on_every_fixture() {
    for f in fixtures() {
        let r = so3::exp(&f.omega);
        assert!(
            so3::orthonormality_error(r.matrix()) < ROUND_OFF,
            "{}",
            f.name
        );
        let w = so3::log(&r);
        // log(exp ω) = ω: relative to the angle near 0 (the series keeps relative accuracy),
        // absolute ~1e-15 elsewhere. Near π the axis comes from the symmetric part whose
        // entries are exact to ulps, so the error stays at round-off there too.
        let err = (w - f.omega).norm();
        let tol = if f.angle < 1e-4 {
            1e-15 * f.angle.max(1e-300)
        } else {
            2e-15
        };
        assert!(err <= tol, "{}: |log(exp w) - w| = {err:e}", f.name);
        assert!(
            (so3::exp(&w).matrix() - r.matrix()).amax() < ROUND_OFF,
            "{}",
            f.name
        );
    }
}

#[test]
fn log_agrees_with_the_quaternion_route_on_every_fixture() {
    // nalgebra's UnitQuaternion::scaled_axis stays at round-off near 0 and π (DEPENDENCIES.md);
    // Rotation3::scaled_axis does not and is not used.
    for f in fixtures() {
        let r = so3::exp(&f.omega);
        let q = UnitQuaternion::from_rotation_matrix(&r);
        let mut w_q = q.scaled_axis();
        if w_q.norm() > PI {
            w_q = -w_q.normalize() * (2.0 * PI - w_q.norm());
        }
        let w = so3::log(&r);
        let tol = if f.angle < 1e-4 {
            1e-15 * f.angle.max(1e-300)
        } else {
            4e-15
        };
        assert!((w - w_q).norm() <= tol, "{}: {w} vs {w_q}", f.name);
    }
}

#[test]
fn log_at_exactly_pi_is_deterministic_and_valid() {
    for axis in [
        Vector3::x(),
        -Vector3::y(),
        Vector3::new(1.0, -1.0, 1.0).normalize(),
    ] {
        // Build the rotation by π exactly as 2kkᵀ − I, with no trig round-off.
        let m = 2.0 * axis * axis.transpose() - Matrix3::identity();
        let r = Rotation3::from_matrix_unchecked(m);
        let w = so3::log(&r);
        assert!((w.norm() - PI).abs() < 1e-15);
        assert!(w[w.iamax()] > 0.0, "largest component positive: {w}");
        assert!((so3::exp(&w).matrix() - m).amax() < ROUND_OFF);
        // the same answer for the negated axis: the choice depends on R only
        let r2 = Rotation3::from_matrix_unchecked(
            2.0 * (-axis) * (-axis).transpose() - Matrix3::identity(),
        );
        assert_eq!(so3::log(&r2), w);
    }
}

#[test]
fn hat_of_the_basis_satisfies_the_brackets_of_eq_9() {
    let (u1, u2, u3) = (
        so3::hat(&Vector3::x()),
        so3::hat(&Vector3::y()),
        so3::hat(&Vector3::z()),
    );
    let br = |a: &Matrix3<f64>, b: &Matrix3<f64>| a * b - b * a;
    assert_eq!(br(&u1, &u2), u3);
    assert_eq!(br(&u2, &u3), u1);
    assert_eq!(br(&u3, &u1), u2);
}

#[test]
fn the_paper_matrices_log_to_eqs_33_to_36() {
    let a0 = so3::try_from_matrix(&lieplan::demo::matrix(&lieplan::demo::A0), 1e-3).unwrap();
    let an = so3::try_from_matrix(&lieplan::demo::matrix(&lieplan::demo::AN), 1e-3).unwrap();
    // The paper prints 4 decimals of logs of 4-decimal, not quite orthogonal matrices: the
    // projected A_0 gives ω_y = 2.87536 where the paper prints 2.8753, so agreement is to one
    // unit of the last printed digit (the routes through the raw matrix differ by that much).
    let close = |v: Vector3<f64>, p: [f64; 3]| (v - Vector3::from(p)).amax() <= 1.0000001e-4;
    assert!(
        close(so3::log(&a0), [0.3553, 2.8753, 0.0439]),
        "{}",
        so3::log(&a0)
    );
    assert!(
        close(so3::log(&an), [0.6408, 2.5877, 0.1587]),
        "{}",
        so3::log(&an)
    );
    let (k0, t0) = so3::axis_angle(&a0).unwrap();
    let (kn, tn) = so3::axis_angle(&an).unwrap();
    assert!(close(k0, [0.1226, 0.9923, 0.0151]), "{k0}");
    assert!(close(kn, [0.2399, 0.9689, 0.0594]), "{kn}");
    assert_eq!((tn * 1e4).round() / 1e4, 2.6706); // ERRATA.md
    assert!((t0 - 2.897).abs() <= 1e-3); // ERRATA.md prints 2.897 rad (3 decimals)
}

#[test]
fn the_printed_eq_32_is_refused_and_the_corrected_one_accepted() {
    let printed = lieplan::demo::matrix(&lieplan::demo::AN_PRINTED);
    match so3::try_from_matrix(&printed, 1e-3) {
        Err(so3::So3Error::NotProperRotation { det }) => {
            assert!((det + 0.22).abs() < 0.01, "{det}")
        }
        other => panic!("expected a determinant refusal, got {other:?}"),
    }
    let msg = so3::try_from_matrix(&printed, 1e-3)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("determinant") && msg.contains("-0.22"),
        "{msg}"
    );
    let corrected = lieplan::demo::matrix(&lieplan::demo::AN);
    let r = so3::try_from_matrix(&corrected, 1e-3).unwrap();
    assert!(so3::orthonormality_error(r.matrix()) < ROUND_OFF);
    // the projection moves the 4-digit matrix by about its rounding, no more
    assert!((r.matrix() - corrected).amax() < 1e-4);
}

#[test]
fn user_matrices_are_refused_with_the_reason() {
    let mut m = Matrix3::identity();
    m[(1, 2)] = f64::NAN;
    assert!(matches!(
        so3::try_from_matrix(&m, 1e-3),
        Err(so3::So3Error::NotFinite { row: 1, col: 2, .. })
    ));
    let m = Matrix3::identity() * 1.01;
    match so3::try_from_matrix(&m, 1e-3) {
        Err(so3::So3Error::NotOrthogonal { deviation, .. }) => {
            assert!((deviation - 0.0201 * 3f64.sqrt()).abs() < 1e-6)
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        so3::try_from_matrix(&Matrix3::zeros(), 1e-3),
        Err(so3::So3Error::NotProperRotation { .. })
    ));
    // the nearest rotation of a slightly perturbed one is the polar factor: symmetric M·Rᵀ
    let r = so3::exp(&Vector3::new(0.4, -0.1, 0.9));
    let m = r.matrix() + Matrix3::new(1e-4, 0.0, 0.0, 0.0, -2e-4, 1e-4, 0.0, 0.0, 0.0);
    let p = so3::try_from_matrix(&m, 1e-3).unwrap();
    let s = m * p.matrix().transpose();
    assert!((s - s.transpose()).amax() < 1e-15);
}

#[test]
fn euler_angles_round_trip_and_cover_their_ranges_and_gimbal_lock() {
    let cases = [
        (0.3, -0.2, 1.1),
        (PI, 0.1, -PI + 1e-9),
        (-PI + 1e-12, 0.5, PI),
        (2.0, PI / 2.0, 0.0),   // gimbal lock, γ = 0 by definition
        (-1.0, -PI / 2.0, 0.0), // gimbal lock at −π/2
        (0.7, PI / 2.0 - 1e-9, -0.4),
        (
            179f64.to_radians(),
            27.82f64.to_radians(),
            -152.18f64.to_radians(),
        ),
    ];
    for (a, b, g) in cases {
        let r = so3::from_euler_xyz(a, b, g);
        let (a2, b2, g2) = so3::to_euler_xyz(&r);
        assert!(a2 > -PI && a2 <= PI && g2 > -PI && g2 <= PI && b2.abs() <= PI / 2.0);
        let back = so3::from_euler_xyz(a2, b2, g2);
        // round trip exact to round-off; near gimbal lock within cos β·|γ| ≤ π·1e-12 (tol.rs)
        assert!(
            (back.matrix() - r.matrix()).amax() < 4e-12,
            "{a} {b} {g} -> {a2} {b2} {g2}"
        );
    }
    // α = −π comes back as +π: the half-open range (−π, π]
    let (a, _, _) = so3::to_euler_xyz(&so3::from_euler_xyz(-PI, 0.2, 0.3));
    assert!((a - PI).abs() < 1e-15, "{a}");
    // eq. (18) is Rx(α)·Ry(β)·Rz(γ)
    let (a, b, g) = (0.3, -0.2, 1.1);
    let direct = Rotation3::from_axis_angle(&Vector3::x_axis(), a)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), b)
        * Rotation3::from_axis_angle(&Vector3::z_axis(), g);
    assert!((direct.matrix() - so3::from_euler_xyz(a, b, g).matrix()).amax() < 1e-15);
}

#[test]
fn quaternions_have_non_negative_w_and_match_log_at_pi() {
    for f in fixtures() {
        let r = so3::exp(&f.omega);
        let q = so3::to_quaternion(&r);
        assert!(q.w >= 0.0, "{}", f.name);
        assert!((so3::from_quaternion(&q).matrix() - r.matrix()).amax() < ROUND_OFF);
    }
    let r = Rotation3::from_matrix_unchecked(
        2.0 * Vector3::y() * Vector3::y().transpose() - Matrix3::identity(),
    );
    let q = so3::to_quaternion(&r);
    assert!(q.w.abs() < 1e-15 && q.j > 0.0);
    assert!(so3::try_from_quaternion_wxyz([1.0, 0.0, 0.0, 1e-7]).is_ok());
    assert!(matches!(
        so3::try_from_quaternion_wxyz([1.1, 0.0, 0.0, 0.0]),
        Err(so3::So3Error::NotUnitQuaternion { .. })
    ));
}

proptest! {
    #![proptest_config(common::proptest_config(2000))]

    #[test]
    fn exp_of_log_is_the_rotation(r in rotation()) {
        let back = so3::exp(&so3::log(&r));
        prop_assert!((back.matrix() - r.matrix()).amax() < ROUND_OFF);
    }

    #[test]
    fn log_of_exp_is_the_vector_below_pi(w in rotation_vector()) {
        let back = so3::log(&so3::exp(&w));
        let theta = w.norm();
        // relative accuracy near 0, absolute round-off elsewhere; near π the error of the axis
        // is set by the ulps of the symmetric part (≈ 1e-16 / (1 − cos θ)) — still round-off
        let tol = if theta < 1e-4 { 2e-15 * theta.max(1e-300) } else { 4e-15 };
        prop_assert!((back - w).norm() <= tol, "{} vs {}: {:e}", back, w, (back - w).norm());
    }

    #[test]
    fn log_matches_the_quaternion_route(r in rotation()) {
        let mut wq = UnitQuaternion::from_rotation_matrix(&r).scaled_axis();
        if wq.norm() > PI { wq = -wq.normalize() * (2.0 * PI - wq.norm()); }
        let w = so3::log(&r);
        // at θ within round-off of π both signs are right: compare the rotations then
        if PI - w.norm() < 1e-14 {
            prop_assert!((so3::exp(&wq).matrix() - so3::exp(&w).matrix()).amax() < ROUND_OFF);
        } else {
            prop_assert!((w - wq).norm() < 5e-15 + 1e-15 * w.norm(), "{} vs {}", w, wq);
        }
    }

    #[test]
    fn geodesic_has_its_ends_and_constant_speed(a in rotation(), b in rotation(), t in 0.0f64..1.0) {
        let d = so3::distance(&a, &b);
        prop_assert!((so3::geodesic(&a, &b, 0.0).matrix() - a.matrix()).amax() < 1e-15);
        prop_assert!((so3::geodesic(&a, &b, 1.0).matrix() - b.matrix()).amax() < 1e-14);
        let g = so3::geodesic(&a, &b, t);
        // constant speed: the distance covered is t·d, and the rest (1 − t)·d. Near d = π the
        // direction of the geodesic is ill-defined (two shortest paths): skip, don't loosen.
        if PI - d > 1e-6 {
            prop_assert!((so3::distance(&a, &g) - t * d).abs() < 1e-12);
            prop_assert!((so3::distance(&g, &b) - (1.0 - t) * d).abs() < 1e-12);
        }
    }

    #[test]
    fn distance_is_bi_invariant_and_symmetric(a in rotation(), b in rotation(), q in rotation(), p in rotation()) {
        let d = so3::distance(&a, &b);
        prop_assert!((so3::distance(&(q * a * p), &(q * b * p)) - d).abs() < 1e-13);
        prop_assert!((so3::distance(&b, &a) - d).abs() < 1e-13);
        prop_assert!((0.0..=PI + 1e-15).contains(&d));
    }

    #[test]
    fn euler_round_trip(a in -PI..PI, b in (-PI / 2.0)..(PI / 2.0), g in -PI..PI) {
        let r = so3::from_euler_xyz(a, b, g);
        let (a2, b2, g2) = so3::to_euler_xyz(&r);
        prop_assert!((so3::from_euler_xyz(a2, b2, g2).matrix() - r.matrix()).amax() < 4e-12);
    }
}
