//! The geodesic of SO(3) between the start and end poses (eq. 14), and quaternion slerp, the
//! same curve by a second route.

use nalgebra::{Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::{so3, tol};

/// A_k = A_0·exp(l_k·log(A_0ᵀA_N)) (eq. 14): constant angular speed about a fixed axis, the
/// shortest rotation between the end poses, independent of the platform frame.
#[derive(Debug, Clone)]
pub struct Geodesic {
    start: Rotation3<f64>,
    /// log(A_0ᵀA_N), rad: the rotation from A_0 to A_N in the tool frame.
    pub relative_log: Vector3<f64>,
}

impl Geodesic {
    /// Takes the relative rotation and its log once per plan.
    pub fn new(start: &Rotation3<f64>, end: &Rotation3<f64>) -> Geodesic {
        Geodesic {
            start: *start,
            relative_log: so3::log(&(start.inverse() * end)),
        }
    }

    /// γ(l) of eq. (14).
    #[inline]
    pub fn pose(&self, l: f64) -> Rotation3<f64> {
        self.start * so3::exp(&(self.relative_log * l))
    }
}

/// Quaternion slerp along the shorter arc: q(l) = q0·(q0⁻¹q1)^l, the power taken through the
/// half-angle φ = atan2(|v|, w) of the relative quaternion, with its series for tiny φ (unlike
/// nalgebra's `slerp`, which returns q0 unchanged below about 1e-8 rad). The result is
/// normalised.
pub fn slerp(q0: &UnitQuaternion<f64>, q1: &UnitQuaternion<f64>, l: f64) -> UnitQuaternion<f64> {
    let mut rel = (q0.inverse() * q1).into_inner();
    if rel.w < 0.0 {
        rel = -rel; // the shorter arc
    }
    let v = rel.imag();
    let sin_half = v.norm();
    let half = sin_half.atan2(rel.w);
    let lh = l * half;
    // sin(l φ)/sin(φ), with its limit l as φ → 0
    let ratio = if half < tol::SMALL_ANGLE_RAD {
        let (h2, lh2) = (half * half, lh * lh);
        l * (1.0 - lh2 / 6.0) / (1.0 - h2 / 6.0)
    } else {
        lh.sin() / sin_half
    };
    let pow = Quaternion::from_parts(lh.cos(), v * ratio);
    UnitQuaternion::new_normalize(q0.into_inner() * pow)
}
