//! OPW parameters, joint offsets and sign corrections from a URDF chain's zero pose and axes.
//!
//! rs-opw's model (Brandstötter et al. 2014, Fig. 2; `OPWKinematics::forward_with_joint_poses`)
//! has, at OPW joint angles θ = 0: J1 the base z axis; J2 and J3 along y through (a1, b, c1)
//! and (a1, b, c1 + c2); J4 along z through (a1 + a2, b, ·); J5 along y and J6 along z
//! through the wrist centre (a1 + a2, b, c1 + c2 + c3); the flange c4 beyond it, its frame the
//! base's. A URDF joint value q maps to θ = s·q − o (s the sign correction, o the offset).
//!
//! The URDF's own zero pose (every q = 0) fixes θ = −o for every joint, and its axes fix s:
//! 1. J1 must be ±z of the base link, through its origin: s1 = the sign of its z.
//! 2. J2 ⊥ J1: the arm plane turns by θ1 = −o1 so that its y is J2's axis (s2 = +1), or the
//!    opposite axis (s2 = −1), whichever puts J2 forward (a1 ≥ 0). In that plane's frame A:
//!    a1, c1 are J2's x, z.
//! 3. J3 ∥ J2: s3 from its direction; c2 = |J3 − J2| in the x-z plane; θ2 = atan2(dx, dz).
//! 4. J4 ⊥ J2, J5 ⊥ J4, J6 ⊥ J5, and J4, J5, J6 meet in one point C (the spherical wrist):
//!    b = C_y; the forearm direction u = ±J4 towards C gives c3 = (C − J3)·u ≥ 0,
//!    a2 = (C − J3)·x₂₃ and θ2 + θ3 = atan2(u_x, u_z); s4 = sign(J4·u).
//! 5. θ4 turns the J5 axis onto ±y of the forearm, the one nearer (|θ4| ≤ 90°), s5 follows;
//!    the flange direction w = ±J6 towards the flange origin gives c4 = (flange − C)·w ≥ 0,
//!    θ5 from w, s6 = sign(J6·w).
//! 6. θ6 turns the OPW flange's x onto the URDF flange's x when the URDF flange's z is w
//!    (REP 199 `tool0`), else θ6 = 0. What remains between the OPW flange and the URDF's
//!    flange link is a fixed transform, `opw_flange_from_flange`, that lieplan puts in front of
//!    `robot.tool` (identity for a REP 199 `tool0` on the J6 axis).
//!
//! Tolerances: axes within [`AXIS_TOLERANCE`] (a sine) of parallel / perpendicular, lines
//! within [`POSITION_TOLERANCE_MM`] of meeting: URDFs print π/2 as 1.5708 (3.7e-6 rad off).

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3};
use rs_opw_kinematics::glam::DMat3;
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

use crate::quote::quoted;

use super::chain::ArmChain;
use super::UrdfError;

/// Largest sine of the angle by which axes that OPW needs parallel or perpendicular may miss.
pub const AXIS_TOLERANCE: f64 = 1e-5;
/// Largest distance by which axis lines that OPW needs to meet may miss each other, mm.
pub const POSITION_TOLERANCE_MM: f64 = 0.01;

/// The OPW model of a URDF chain.
#[derive(Debug, Clone)]
pub struct Derived {
    /// rs-opw's parameters: lengths in m, offsets in rad, signs.
    pub parameters: Parameters,
    /// The URDF flange link's frame in the OPW flange frame, mm.
    pub opw_flange_from_flange: IsometryMatrix3<f64>,
}

fn sign(x: f64) -> i8 {
    if x >= 0.0 {
        1
    } else {
        -1
    }
}

fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(std::f64::consts::TAU);
    if w > std::f64::consts::PI {
        w - std::f64::consts::TAU
    } else {
        w
    }
}

/// How far from perpendicular two unit axes with dot product `cos` are, deg.
fn off_perpendicular_deg(cos: f64) -> f64 {
    cos.abs().clamp(0.0, 1.0).asin().to_degrees()
}

fn fmt_v(v: &Vector3<f64>) -> String {
    format!("({:.6}, {:.6}, {:.6})", v.x, v.y, v.z)
}

/// Closest points of the lines p + s·a and q + t·b (unit directions, not parallel).
fn closest_points(
    p: &Vector3<f64>,
    a: &Vector3<f64>,
    q: &Vector3<f64>,
    b: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let w0 = p - q;
    let c = a.dot(b);
    let d = a.dot(&w0);
    let e = b.dot(&w0);
    let denom = 1.0 - c * c;
    let s = (c * e - d) / denom;
    let t = (e - c * d) / denom;
    (p + a * s, q + b * t)
}

fn distance_to_line(c: &Vector3<f64>, q: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let d = c - q;
    (d - b * d.dot(b)).norm()
}

/// base_from_flange of rs-opw's model at joints `q`, mm.
pub fn opw_forward(opw: &OPWKinematics, q: &[f64; 6]) -> Option<IsometryMatrix3<f64>> {
    let pose = opw.try_forward(q).ok()?;
    let m = DMat3::from_quat(pose.rotation);
    let r = Matrix3::new(
        m.x_axis.x, m.y_axis.x, m.z_axis.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, m.x_axis.z,
        m.y_axis.z, m.z_axis.z,
    );
    let t = pose.translation * 1000.0;
    Some(IsometryMatrix3::from_parts(
        Translation3::new(t.x, t.y, t.z),
        Rotation3::from_matrix_unchecked(r),
    ))
}

/// The OPW model of `chain` (steps 1-6 of the module doc).
///
/// # Errors
/// [`UrdfError::NotOpw`] naming the first joint whose axis breaks the ortho-parallel base or
/// the spherical wrist, with the angle or distance by which it does.
pub fn derive(chain: &ArmChain) -> Result<Derived, UrdfError> {
    let frames = chain.zero_frames();
    let axis = |i: usize| frames[i].rotation * chain.joints[i].axis;
    let point = |i: usize| frames[i].translation.vector;
    let not_opw = |i: usize, reason: String| UrdfError::NotOpw {
        joint: chain.joints[i].name.clone(),
        index: i + 1,
        reason,
    };
    let z = Vector3::z();

    // 1. J1: the base z axis through the origin
    let w1 = axis(0);
    if w1.cross(&z).norm() > AXIS_TOLERANCE {
        return Err(not_opw(
            0,
            format!(
                "its axis is {} in \"{}\", OPW turns J1 about the base link's z axis",
                fmt_v(&w1),
                quoted(&chain.base_link)
            ),
        ));
    }
    let p1 = point(0);
    if p1.xy().norm() > POSITION_TOLERANCE_MM {
        return Err(not_opw(
            0,
            format!(
                "its axis passes {:.3} mm from the origin of \"{}\", OPW's J1 is the base link's z axis",
                p1.xy().norm(),
                quoted(&chain.base_link)
            ),
        ));
    }
    let s1 = sign(w1.z);

    // 2. J2 ⊥ J1; the arm plane
    let w2 = axis(1);
    if w2.dot(&z).abs() > AXIS_TOLERANCE {
        return Err(not_opw(
            1,
            format!(
                "its axis {} is {:.4}° from perpendicular to J1's: the base is not ortho-parallel",
                fmt_v(&w2),
                off_perpendicular_deg(w2.dot(&z))
            ),
        ));
    }
    let p2 = point(1);
    let mut theta1 = f64::atan2(-w2.x, w2.y);
    let mut s2: i8 = 1;
    let a1_first = p2.x * theta1.cos() + p2.y * theta1.sin();
    if a1_first < -POSITION_TOLERANCE_MM {
        theta1 = wrap(theta1 + std::f64::consts::PI);
        s2 = -1;
    }
    let to_plane = Rotation3::from_axis_angle(&Vector3::z_axis(), -theta1);
    let ya = Vector3::y();
    let pa = |i: usize| to_plane * point(i);
    let wa = |i: usize| to_plane * axis(i);
    let p2a = pa(1);
    let (a1, c1) = (p2a.x, p2a.z);

    // 3. J3 ∥ J2
    let w3a = wa(2);
    if w3a.cross(&ya).norm() > AXIS_TOLERANCE {
        return Err(not_opw(
            2,
            format!(
                "its axis is {:.4}° from parallel to J2's: the base is not ortho-parallel",
                w3a.cross(&ya).norm().min(1.0).asin().to_degrees()
            ),
        ));
    }
    let s3 = sign(w3a.y);
    let p3a = pa(2);
    let (dx, dz) = (p3a.x - a1, p3a.z - c1);
    let c2 = dx.hypot(dz);
    if c2 <= POSITION_TOLERANCE_MM {
        return Err(not_opw(
            2,
            "its axis is J2's (the upper arm has no length)".to_string(),
        ));
    }
    let theta2 = f64::atan2(dx, dz);

    // 4. the spherical wrist
    let w4a = wa(3);
    if w4a.dot(&ya).abs() > AXIS_TOLERANCE {
        return Err(not_opw(
            3,
            format!(
                "its axis is {:.4}° from perpendicular to J2/J3's, OPW's forearm roll is perpendicular to them",
                off_perpendicular_deg(w4a.dot(&ya))
            ),
        ));
    }
    let w5a = wa(4);
    if w5a.dot(&w4a).abs() > AXIS_TOLERANCE {
        return Err(not_opw(
            4,
            format!(
                "its axis is {:.4}° from perpendicular to J4's, OPW's wrist axes are perpendicular",
                off_perpendicular_deg(w5a.dot(&w4a))
            ),
        ));
    }
    let w6a = wa(5);
    if w6a.dot(&w5a).abs() > AXIS_TOLERANCE {
        return Err(not_opw(
            5,
            format!(
                "its axis is {:.4}° from perpendicular to J5's, OPW's wrist axes are perpendicular",
                off_perpendicular_deg(w6a.dot(&w5a))
            ),
        ));
    }
    let (p4a, p5a, p6a) = (pa(3), pa(4), pa(5));
    let (on4, on5) = closest_points(&p4a, &w4a, &p5a, &w5a);
    let miss45 = (on4 - on5).norm();
    if miss45 > POSITION_TOLERANCE_MM {
        return Err(not_opw(
            4,
            format!("its axis misses J4's by {miss45:.3} mm: the wrist is not spherical"),
        ));
    }
    let c = (on4 + on5) / 2.0;
    let miss6 = distance_to_line(&c, &p6a, &w6a);
    if miss6 > POSITION_TOLERANCE_MM {
        return Err(not_opw(
            5,
            format!(
                "its axis misses the J4/J5 wrist centre by {miss6:.3} mm: the wrist is not spherical"
            ),
        ));
    }
    let b = c.y;
    let e = Vector3::new(c.x - p3a.x, 0.0, c.z - p3a.z);
    let mut u = Vector3::new(w4a.x, 0.0, w4a.z).normalize();
    if e.dot(&u) < -POSITION_TOLERANCE_MM {
        u = -u;
    }
    let s4 = sign(w4a.dot(&u));
    let v = Vector3::new(u.z, 0.0, -u.x);
    let c3 = e.dot(&u);
    let a2 = e.dot(&v);
    if a2.hypot(c3) <= POSITION_TOLERANCE_MM {
        return Err(not_opw(
            3,
            "the wrist centre is on J3's axis (the forearm has no length)".to_string(),
        ));
    }
    let theta23 = f64::atan2(u.x, u.z);
    let r23 = Rotation3::from_axis_angle(&Vector3::y_axis(), theta23);

    // 5. J5, J6 and the flange
    let w5f = r23.inverse() * w5a;
    let mut theta4 = f64::atan2(-w5f.x, w5f.y);
    let mut s5: i8 = 1;
    if theta4.abs() > std::f64::consts::FRAC_PI_2 + 1e-12 {
        theta4 = wrap(theta4 + std::f64::consts::PI);
        s5 = -1;
    }
    let flange = chain.forward(&[0.0; 6]);
    let pf = to_plane * flange.translation.vector;
    let along = (pf - c).dot(&w6a);
    let w = if along < -POSITION_TOLERANCE_MM {
        -w6a
    } else {
        w6a
    };
    let s6 = sign(w6a.dot(&w));
    let c4 = (pf - c).dot(&w);
    let r4 = r23 * Rotation3::from_axis_angle(&Vector3::z_axis(), theta4);
    let wf = r4.inverse() * w;
    let theta5 = f64::atan2(wf.x, wf.z);
    let r5 = Rotation3::from_axis_angle(&Vector3::z_axis(), theta1)
        * r4
        * Rotation3::from_axis_angle(&Vector3::y_axis(), theta5);

    // 6. θ6 from the flange frame's x, when its z is the J6 direction
    let flange_r = flange.rotation;
    let base_w = Rotation3::from_axis_angle(&Vector3::z_axis(), theta1) * w;
    let theta6 = if (flange_r * Vector3::z()).dot(&base_w) > 1.0 - AXIS_TOLERANCE {
        let x = r5.inverse() * (flange_r * Vector3::x());
        f64::atan2(x.y, x.x)
    } else {
        0.0
    };

    let theta = [theta1, theta2, theta23 - theta2, theta4, theta5, theta6];
    let signs = [s1, s2, s3, s4, s5, s6];
    // θ = s·q − o with q = 0 at the URDF's zero pose: o = −θ
    // (+ 0.0 turns a −0.0 into 0.0 for summary.json)
    let offsets = theta.map(|t| wrap(-t) + 0.0);
    let parameters = Parameters {
        a1: a1 / 1000.0,
        a2: a2 / 1000.0,
        b: b / 1000.0,
        c1: c1 / 1000.0,
        c2: c2 / 1000.0,
        c3: c3 / 1000.0,
        c4: c4 / 1000.0,
        offsets,
        sign_corrections: signs,
        dof: 6,
    };
    check_for_opw(chain, &parameters)?;
    let opw = OPWKinematics::new(parameters);
    let at_zero = opw_forward(&opw, &[0.0; 6]).ok_or_else(|| UrdfError::Chain {
        reason: "the OPW model of the chain has no finite pose at zero".to_string(),
    })?;
    Ok(Derived {
        parameters,
        opw_flange_from_flange: at_zero.inverse() * flange,
    })
}

/// The joint a non-finite model is blamed on: the first whose `<origin>` is not finite or
/// whose zero frame is not (a sum overflowed), else the one farthest from its parent, mm.
fn culprit(chain: &ArmChain) -> usize {
    let frames = chain.zero_frames();
    let finite = |m: &IsometryMatrix3<f64>| {
        m.translation.vector.iter().all(|x| x.is_finite())
            && m.rotation.matrix().iter().all(|x| x.is_finite())
    };
    (0..6)
        .find(|&i| !finite(&chain.joints[i].origin) || !finite(&frames[i]))
        .unwrap_or_else(|| {
            (0..6)
                .max_by(|&i, &j| {
                    let n = |k: usize| chain.before[k].translation.vector.norm();
                    n(i).total_cmp(&n(j))
                })
                .unwrap_or(0)
        })
}

/// What rs-opw-kinematics asserts in `OPWKinematics::new` (every offset finite and within
/// ±2π rad), and finite lengths (m), checked before the call so that a URDF with an
/// overflowing `<origin>` (`xyz="0 0 1e308"`) is refused naming the joint instead of
/// panicking inside the crate.
///
/// # Errors
/// [`UrdfError::Chain`] naming the joint (J1-J6) and the value at fault.
fn check_for_opw(chain: &ArmChain, p: &Parameters) -> Result<(), UrdfError> {
    let at = |i: usize, what: String| UrdfError::Chain {
        reason: format!(
            "joint \"{}\" (J{}): {what}; its <origin> gives no usable OPW model",
            quoted(&chain.joints[i].name),
            i + 1
        ),
    };
    let lengths = [
        ("a1", p.a1),
        ("a2", p.a2),
        ("b", p.b),
        ("c1", p.c1),
        ("c2", p.c2),
        ("c3", p.c3),
        ("c4", p.c4),
    ];
    if let Some((name, v)) = lengths.iter().find(|(_, v)| !v.is_finite()) {
        return Err(at(
            culprit(chain),
            format!("the OPW length {name} is {v} m"),
        ));
    }
    // the model's reach must not overflow where rs-opw sums and squares the lengths
    let sum: f64 = lengths.iter().map(|(_, v)| v.abs()).sum();
    if !(sum * sum).is_finite() {
        return Err(at(
            culprit(chain),
            format!("the OPW lengths sum to {sum:e} m, too large to compute with"),
        ));
    }
    let range = -2.0 * std::f64::consts::PI..=2.0 * std::f64::consts::PI;
    if let Some(i) = (0..6).find(|&i| !range.contains(&p.offsets[i])) {
        let what = format!(
            "the OPW offset is {} rad (must be finite, within ±2π)",
            p.offsets[i]
        );
        return Err(if p.offsets[i].is_finite() {
            at(i, what)
        } else {
            at(culprit(chain), what)
        });
    }
    Ok(())
}
