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
    let a0 = so3::try_from_matrix(
        &lieplan::testing::demo::matrix(&lieplan::testing::demo::A0),
        1e-3,
    )
    .unwrap();
    let an = so3::try_from_matrix(
        &lieplan::testing::demo::matrix(&lieplan::testing::demo::AN),
        1e-3,
    )
    .unwrap();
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
    let printed = lieplan::testing::demo::matrix(&lieplan::testing::demo::AN_PRINTED);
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
    let corrected = lieplan::testing::demo::matrix(&lieplan::testing::demo::AN);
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

    /// Away from a half turn (|w| above the 4ε in which its sign is round-off) the
    /// quaternion is nalgebra's, negated where its w < 0, to the bit: nothing is renormalised
    /// or routed through `log` there.
    #[test]
    fn away_from_a_half_turn_the_quaternion_is_nalgebras_with_w_made_positive(r in rotation()) {
        let n = UnitQuaternion::from_rotation_matrix(&r).into_inner();
        prop_assume!(n.w.abs() > lieplan::testing::tol::LOG_AT_PI_SIN);
        let expected = if n.w < 0.0 { -n } else { n };
        let q = so3::to_quaternion(&r).into_inner();
        prop_assert_eq!(q.coords, expected.coords);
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

/// angle(R) = |ω| and axis_angle(R) = (ω/|ω|, |ω|) for R = exp(ω), on every fixture, with the
/// tolerances of log's round trip above (relative 1e-15 below the series switch at 1e-4 rad,
/// where log keeps relative accuracy; 2e-15 absolute elsewhere, a few ulps of π). The identity
/// has no axis (`None`, and angle exactly 0), while 1e-150 rad, the smallest fixture, still has
/// its axis to round-off.
#[test]
fn angle_and_axis_angle_read_every_fixture() {
    for f in fixtures() {
        let r = so3::exp(&f.omega);
        let tol = if f.angle < 1e-4 {
            1e-15 * f.angle
        } else {
            2e-15
        };
        let theta = so3::angle(&r);
        assert!((theta - f.angle).abs() <= tol, "{}: angle {theta}", f.name);
        match so3::axis_angle(&r) {
            None => assert_eq!((f.angle, theta), (0.0, 0.0), "{}: no axis", f.name),
            Some((k, t)) => {
                assert!(f.angle > 0.0, "{}: the identity has no axis", f.name);
                assert!((t - f.angle).abs() <= tol, "{}: {t}", f.name);
                // the axis is a unit vector along ω (up to the sign at π, where ±K̂ are both
                // right: compare K̂·θ through exp instead)
                assert!(
                    (k.norm() - 1.0).abs() < 4e-16,
                    "{}: |K| = {}",
                    f.name,
                    k.norm()
                );
                assert!(
                    (so3::exp(&(k * t)).matrix() - r.matrix()).amax() < ROUND_OFF,
                    "{}",
                    f.name
                );
                if PI - f.angle > 1e-6 {
                    let k_true = f.omega / f.angle;
                    assert!((k - k_true).norm() < 4e-15, "{}: {k} vs {k_true}", f.name);
                }
            }
        }
    }
    assert_eq!(so3::axis_angle(&Rotation3::identity()), None);
    assert_eq!(so3::angle(&Rotation3::identity()), 0.0);
}

/// orthonormality_error = max(|MᵀM − I| entrywise, |det M − 1|) on matrices whose two parts
/// are known exactly: diag(1, 1, 1.01) (MᵀM − I = diag(0, 0, 0.0201), det − 1 = 0.01), a
/// reflection diag(1, 1, −1) (MᵀM = I, det − 1 = −2) and 2·I (3 and 7). The products are of
/// small binary fractions: 1e-15 covers the rounding of 1.01² and nothing else.
#[test]
fn orthonormality_error_is_the_larger_of_its_two_parts() {
    let d = |x: f64, y: f64, z: f64| Matrix3::from_diagonal(&Vector3::new(x, y, z));
    assert_eq!(so3::orthonormality_error(&Matrix3::identity()), 0.0);
    assert!((so3::orthonormality_error(&d(1.0, 1.0, 1.01)) - 0.0201).abs() < 1e-15);
    assert_eq!(so3::orthonormality_error(&d(1.0, 1.0, -1.0)), 2.0);
    assert_eq!(so3::orthonormality_error(&d(2.0, 2.0, 2.0)), 7.0);
    assert_eq!(so3::orthonormality_error(&d(0.5, 1.0, 1.0)), 0.75);
}

/// At θ = π exactly (R = 2K̂K̂ᵀ − I, no trig round-off, w = 0 exactly) the quaternion's sign
/// follows log's choice: imag(q)·π = log(R), and w ≥ 0 elsewhere (checked on the fixtures
/// above). K̂ and −K̂ build the same matrix, bit for bit, so both give the same quaternion. Each
/// entry is a product of two unit-vector components: ROUND_OFF covers it.
///
/// Not included: K̂ = (1, −1, 0)/√2, where log and to_quaternion pick opposite signs
/// (docs/mutation.md, "Found in src").
#[test]
fn quaternion_at_pi_agrees_with_log_for_both_signs_of_the_axis() {
    for k in [
        Vector3::x(),
        Vector3::y(),
        Vector3::z(),
        Vector3::new(-0.6, 0.0, 0.8),
        Vector3::new(0.8, -0.6, 0.0),
        Vector3::new(1.0, -2.0, 0.5).normalize(),
        // a three-way tie of |components|: nalgebra's quaternion has its largest component
        // negative here (−0.577350269189626 against 0.5773502691896257), so this is the case
        // where to_quaternion must flip it to agree with log
        Vector3::new(1.0, 1.0, -1.0) / 3f64.sqrt(),
        // two-way ties: here nalgebra's quaternion and log rounded the axis differently, and
        // "the largest component positive" picked opposite signs on them (0.7071067811865476
        // against 0.7071067811865474): the quaternion now takes log's sign
        Vector3::new(1.0, -1.0, 0.0) / 2f64.sqrt(),
        Vector3::new(0.0, 1.0, -1.0) / 2f64.sqrt(),
        Vector3::new(-1.0, 0.0, 1.0) / 2f64.sqrt(),
        Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt(),
    ] {
        let mut seen = None;
        for axis in [k, -k] {
            let m = 2.0 * axis * axis.transpose() - Matrix3::identity();
            let r = Rotation3::from_matrix_unchecked(m);
            let q = so3::to_quaternion(&r);
            let w = so3::log(&r);
            assert!(
                q.w >= 0.0 && q.w < 1e-15 && q.w.is_sign_positive(),
                "{k}: w = {}",
                q.w
            );
            assert!(
                (q.imag() * PI - w).amax() < ROUND_OFF * PI,
                "{k}: q = {q:?}, log = {w}"
            );
            // the same answer for K̂ and −K̂: the choice depends on R only
            if let Some(first) = seen {
                assert_eq!(q, first, "{k}");
            }
            seen = Some(q);
        }
    }
}

/// Gimbal lock by the book: cos β = 0 exactly (the first row is (±0, ±0, 1)) is the only case
/// where γ is set to 0 and α carries the turn; the smallest normal cos β, f64::MIN_POSITIVE, is
/// not gimbal lock and γ comes from the first row (tol::EULER_GIMBAL_COS). The matrices are
/// written entry by entry as Rx(α)·Ry(π/2) (and that times Rz(π/2)), so they are rotations
/// exactly; a signed zero in the first row (−0.0, as cos β·cos γ gives for cos γ < 0) must not
/// turn atan2(−0, −0) = −π into γ.
#[test]
fn euler_gimbal_lock_is_cos_beta_zero_exactly() {
    let a = 0.7f64;
    let (sa, ca) = a.sin_cos();
    for m00 in [0.0, -0.0] {
        let m = Matrix3::new(m00, 0.0, 1.0, sa, ca, 0.0, -ca, sa, 0.0);
        let (a2, b2, g2) = so3::to_euler_xyz(&Rotation3::from_matrix_unchecked(m));
        assert_eq!(g2, 0.0, "m00 = {m00}: γ = {g2}");
        assert_eq!(b2, PI / 2.0);
        assert!((a2 - a).abs() < 1e-15, "{a2}");
    }
    // cos β = f64::MIN_POSITIVE: the first row (0, −cos β, 1) gives γ = atan2(cos β, 0) = π/2
    let m = Matrix3::new(0.0, -f64::MIN_POSITIVE, 1.0, sa, ca, 0.0, -ca, sa, 0.0);
    let r = Rotation3::from_matrix_unchecked(m);
    let (a2, b2, g2) = so3::to_euler_xyz(&r);
    assert_eq!(g2, PI / 2.0, "γ = {g2}");
    assert!((b2 - PI / 2.0).abs() < 1e-15);
    assert!((so3::from_euler_xyz(a2, b2, g2).matrix() - m).amax() < ROUND_OFF);
}

/// The orthogonality test is "above the tolerance": a matrix whose |MᵀM − I| (Frobenius) equals
/// the tolerance exactly is accepted, one ulp of tolerance less refuses it.
#[test]
fn a_matrix_at_exactly_the_tolerance_is_accepted() {
    let m = Matrix3::identity() * 1.01;
    let deviation = (m.transpose() * m - Matrix3::identity()).norm();
    let r = so3::try_from_matrix(&m, deviation).unwrap();
    assert!((r.matrix() - Matrix3::identity()).amax() < ROUND_OFF);
    assert!(matches!(
        so3::try_from_matrix(&m, deviation * (1.0 - f64::EPSILON)),
        Err(so3::So3Error::NotOrthogonal { .. })
    ));
}

/// Every off-diagonal entry of exp(ω) is relatively accurate, not only to 1e-15 absolute: for ω
/// in the xy-plane they are A·ω_x, A·ω_y (A = sin θ/θ) and B·ω_x·ω_y (B = (1 − cos θ)/θ²),
/// entries as small as 1e-17 at θ = 1e-8. The reference is nalgebra's unit quaternion
/// (half-angle sines, no series): both sides are a few roundings, ~2e-16 relative measured;
/// 2e-15 relative leaves a 10× margin and still sees a wrong θ² term of B (1e-9 relative at the
/// series switch) that the absolute checks above cannot.
#[test]
fn exp_off_diagonal_entries_are_relatively_accurate_on_both_sides_of_the_series_switch() {
    for theta in [
        1e-8, 1e-6, 3e-5, 0.99e-4, 1e-4, 1.01e-4, 1e-3, 0.0141, 0.3, 1.0, 2.0, 3.0,
    ] {
        let w = Vector3::new(0.6, 0.8, 0.0) * theta;
        let r = so3::exp(&w);
        let q = UnitQuaternion::from_scaled_axis(w).to_rotation_matrix();
        for (i, j) in [(0, 1), (1, 0), (0, 2), (2, 0), (1, 2), (2, 1)] {
            let (got, want) = (r.matrix()[(i, j)], q.matrix()[(i, j)]);
            assert!(
                (got - want).abs() <= 2e-15 * want.abs(),
                "θ = {theta:e}, entry ({i}, {j}): {got:e} vs {want:e}"
            );
        }
    }
}

/// exp about x is [[1, 0, 0], [0, cos θ, −sin θ], [0, sin θ, cos θ]]. Against the platform's sin
/// (< 1 ulp) the entry A·θ is within 1.3e-16 relative below θ = √2·1e-2 (measured over 2000
/// angles), so 4e-16 relative is a 3× margin; a Taylor series of A stopped at θ⁴ and used above
/// the 1e-4 rad switch would be off by θ⁶/5040, 1.2e-15 at θ = 0.014.
#[test]
fn exp_about_an_axis_is_the_planar_rotation_to_an_ulp() {
    for theta in [
        1e-8f64, 0.99e-4, 1.01e-4, 0.01, 0.0139, 0.014, 0.0141, 0.5, 2.0,
    ] {
        let r = so3::exp(&Vector3::new(theta, 0.0, 0.0));
        let m = r.matrix();
        let (s, c) = theta.sin_cos();
        assert!(
            (m[(2, 1)] - s).abs() <= 4e-16 * s,
            "θ = {theta}: {} vs {s}",
            m[(2, 1)]
        );
        assert!((m[(1, 2)] + s).abs() <= 4e-16 * s, "θ = {theta}");
        assert!(
            (m[(1, 1)] - c).abs() <= 2.3e-16,
            "θ = {theta}: {} vs {c}",
            m[(1, 1)]
        );
        assert_eq!((m[(0, 0)], m[(0, 1)], m[(1, 0)]), (1.0, 0.0, 0.0));
    }
}

/// d(R1, R1·exp(ω)) = |ω| for every fixture (eq. 15: the distance is the angle of R1ᵀR2), from
/// a generic R1 and from the identity, with log's round-trip tolerances (relative 1e-15 below
/// the series switch; a few ulps of π, 4e-15, elsewhere, as R1ᵀ(R1·E) adds a product).
#[test]
fn distance_is_the_angle_between_the_poses() {
    let r1 = so3::exp(&Vector3::new(-0.4, 1.2, 0.3));
    for f in fixtures() {
        let e = so3::exp(&f.omega);
        let tol = if f.angle < 1e-4 {
            1e-15 * f.angle
        } else {
            4e-15
        };
        assert!(
            (so3::distance(&Rotation3::identity(), &e) - f.angle).abs() <= tol,
            "{}",
            f.name
        );
        if f.angle >= 1e-4 {
            let d = so3::distance(&r1, &(r1 * e));
            assert!((d - f.angle).abs() <= tol, "{}: {d}", f.name);
        }
    }
    assert!(so3::distance(&r1, &r1) < 1e-15);
}

/// `angle_between` (the short route the robot's FK check takes every tick) against the
/// geodesic distance by the log, on every fixture composed with a generic pose: the same
/// angle to round-off of the angle (2e-15 rad absolute, 1e-14 relative), at 0, near the
/// series switch, the 120° branch switch and within 1e-12 of π.
#[test]
fn angle_between_is_the_geodesic_distance() {
    let a = so3::exp(&Vector3::new(0.3, -0.2, 0.5));
    for f in common::fixtures() {
        let b = a * so3::exp(&f.omega);
        let short = so3::angle_between(&a, &b);
        let long = so3::distance(&a, &b);
        assert!(
            (short - long).abs() <= 2e-15 + 1e-14 * long,
            "{}: {short} vs {long}",
            f.name
        );
        assert!(
            (short - f.angle).abs() <= 4e-15 + 1e-14 * f.angle,
            "{}",
            f.name
        );
    }
}
