//! Orientation methods (module plan): endpoints, the geodesic against quaternion slerp,
//! Algorithm 1's defining identity, Euler unwrapping.

mod common;

use common::rotation;
use lieplan::so3;
use lieplan::{testing::orientation::slerp, Method};
use nalgebra::{Rotation3, Unit, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

proptest! {
    #![proptest_config(common::proptest_config(1000))]

    #[test]
    fn every_method_starts_and_ends_on_the_given_poses(a in rotation(), b in rotation()) {
        for m in Method::ALL {
            let i = m.interpolator(&a, &b);
            prop_assert!((i.pose(0.0).matrix() - a.matrix()).amax() < 1e-12, "{}", m);
            prop_assert!((i.pose(1.0).matrix() - b.matrix()).amax() < 1e-12, "{}", m);
        }
    }

    /// eq. (14) by matrices and slerp by quaternions are the same curve (shorter arc). When the
    /// two poses are within 1e-9 of π apart the shorter arc is ambiguous: skipped, not loosened.
    #[test]
    fn geodesic_and_quaternion_slerp_agree(a in rotation(), b in rotation(), l in 0.0f64..1.0) {
        prop_assume!(PI - so3::distance(&a, &b) > 1e-9);
        let g = Method::Geodesic.interpolator(&a, &b).pose(l);
        let q = slerp(&so3::to_quaternion(&a), &so3::to_quaternion(&b), l);
        prop_assert!((g.matrix() - so3::from_quaternion(&q).matrix()).amax() < 1e-12);
    }

    /// Algorithm 1: log A_k lies on the segment between log A_0 and log A_N (eq. 22), so its
    /// equivalent axes are coplanar (section 3.3.1).
    #[test]
    fn lie_algebra_interpolates_the_logs_linearly(a in rotation(), b in rotation(), l in 0.0f64..1.0) {
        let (w0, w1) = (so3::log(&a), so3::log(&b));
        let w = so3::log(&Method::LieAlgebra.interpolator(&a, &b).pose(l));
        let expect = w0 + (w1 - w0) * l;
        // the interpolated vector has |ω| < π unless both ends are near π on opposite sides
        prop_assume!(PI - expect.norm() > 1e-9);
        prop_assert!((w - expect).norm() < 1e-12);
    }

    /// Algorithm 1 against a closed form that uses no lieplan maths: A_0 = exp(a·k) and
    /// A_N = exp(b·k) about one axis k give A_l = exp((a + l(b − a))·k), all three built by
    /// nalgebra's Rotation3::from_axis_angle. |a|, |b| ≤ 3 rad keeps the principal logs away
    /// from π, where they are ill conditioned (1/sin θ ≤ 7.1): each route then rounds to
    /// ~1e-15, and 1e-12 leaves a wide margin.
    #[test]
    fn lie_algebra_about_one_axis_is_the_closed_form(
        k in common::unit_vector(),
        a in -3.0f64..3.0,
        b in -3.0f64..3.0,
        l in 0.0f64..=1.0,
    ) {
        let axis = Unit::new_normalize(k);
        let (a0, an) = (Rotation3::from_axis_angle(&axis, a), Rotation3::from_axis_angle(&axis, b));
        let got = Method::LieAlgebra.interpolator(&a0, &an).pose(l);
        let expect = Rotation3::from_axis_angle(&axis, a + l * (b - a));
        prop_assert!((got.matrix() - expect.matrix()).amax() < 1e-12, "{} vs {}", got, expect);
    }

    /// Algorithm 1 for any two poses against nalgebra's own route: the rotation vectors by
    /// UnitQuaternion::scaled_axis (principal: angle in [0, π]), interpolated, and mapped back
    /// by Rotation3::new (nalgebra's exp). Angles ≤ 3 rad for the reason above.
    #[test]
    fn lie_algebra_agrees_with_nalgebra_quaternion_logs(
        k0 in common::unit_vector(),
        k1 in common::unit_vector(),
        t0 in 0.0f64..3.0,
        t1 in 0.0f64..3.0,
        l in 0.0f64..=1.0,
    ) {
        let a0 = Rotation3::from_axis_angle(&Unit::new_normalize(k0), t0);
        let an = Rotation3::from_axis_angle(&Unit::new_normalize(k1), t1);
        let w0 = UnitQuaternion::from_rotation_matrix(&a0).scaled_axis();
        let w1 = UnitQuaternion::from_rotation_matrix(&an).scaled_axis();
        let expect = Rotation3::new(w0 + (w1 - w0) * l);
        let got = Method::LieAlgebra.interpolator(&a0, &an).pose(l);
        prop_assert!((got.matrix() - expect.matrix()).amax() < 1e-12, "{} vs {}", got, expect);
    }
}

#[test]
fn slerp_below_1e8_rad_still_moves() {
    // nalgebra's slerp returns q0 unchanged below ~1e-8 rad (DEPENDENCIES.md); ours must not.
    let a = so3::exp(&Vector3::new(0.2, 0.1, 0.3));
    let b = a * so3::exp(&Vector3::new(1e-10, 0.0, 0.0));
    let q = slerp(&so3::to_quaternion(&a), &so3::to_quaternion(&b), 0.5);
    let d = so3::distance(&a, &so3::from_quaternion(&q));
    // the distance of two O(1) matrices is exact to ~1e-16 absolute, far below 5e-11
    assert!((d - 0.5e-10).abs() < 1e-15, "{d:e}");
}

#[test]
fn euler_interpolation_turns_the_short_way_across_pi() {
    // α from +179° to −179° is a 2° turn about x
    let a = so3::from_euler_xyz(179f64.to_radians(), 0.1, 0.2);
    let b = so3::from_euler_xyz((-179f64).to_radians(), 0.1, 0.2);
    let i = Method::EulerXyz.interpolator(&a, &b);
    let mid = i.pose(0.5);
    let expect = so3::from_euler_xyz(PI, 0.1, 0.2);
    assert!((mid.matrix() - expect.matrix()).amax() < 1e-12);
}

#[test]
fn method_names_round_trip_and_unknown_is_refused() {
    for m in Method::ALL {
        assert_eq!(m.name().parse::<Method>().unwrap(), m);
    }
    let e = "slerp".parse::<Method>().unwrap_err();
    assert!(e.to_string().contains("\"slerp\"") && e.to_string().contains("lie-algebra"));
}
