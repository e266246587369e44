//! The rotation group SO(3) and its Lie algebra so(3): the maps of the paper's section 2.
//!
//! Rotation vectors ω ∈ ℝ³ stand for the antisymmetric matrices U = hat(ω) of eq. (7); their
//! norm θ is the rotation angle in rad. Every function here is accurate to a few ulps over the
//! whole range of angles, including θ → 0 and θ → π, where the printed closed forms of eqs.
//! (11)-(12) and (26) lose their digits (see `docs/so3.md`).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use thiserror::Error;

use crate::tol;

/// Why a matrix given by a user is not accepted as a rotation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum So3Error {
    /// An entry is NaN or infinite.
    #[error("matrix entry [{row}][{col}] is not finite ({value})")]
    NotFinite {
        /// Row of the entry, from 0.
        row: usize,
        /// Column of the entry, from 0.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// det ≤ 0: a reflection or a singular matrix, not a rotation.
    #[error("matrix is not a rotation: its determinant is {det:.6} (a rotation has +1)")]
    NotProperRotation {
        /// det M.
        det: f64,
    },
    /// |MᵀM − I| (Frobenius) above the tolerance.
    #[error("matrix is not orthogonal: |MᵀM - I| = {deviation:.3e} exceeds the tolerance {tolerance:.1e}")]
    NotOrthogonal {
        /// |MᵀM − I|, Frobenius.
        deviation: f64,
        /// The largest deviation accepted.
        tolerance: f64,
    },
    /// A quaternion whose norm is not within tolerance of 1.
    #[error("quaternion norm is {norm:.9}, not within {tolerance:.0e} of 1")]
    NotUnitQuaternion {
        /// The quaternion's norm.
        norm: f64,
        /// The largest |norm − 1| accepted.
        tolerance: f64,
    },
    /// A non-finite angle or vector component.
    #[error("{what} is not finite")]
    NonFiniteInput {
        /// The input, as the message names it.
        what: &'static str,
    },
}

/// hat(ω): the antisymmetric matrix of eq. (7), so that hat(ω)·v = ω × v.
pub fn hat(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// vee(U): the vector of the antisymmetric part of U, the inverse of [`hat`] (eq. 7).
/// For a matrix that is not antisymmetric it returns the vector of (U − Uᵀ)/2.
pub fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// The coefficients A = sin θ / θ and B = (1 − cos θ)/θ² of eq. (11), accurate for every θ ≥ 0:
/// a Taylor series below [`tol::SMALL_ANGLE_RAD`], and B = 2 sin²(θ/2)/θ² above it (the
/// printed 1 − cos θ cancels catastrophically for small θ).
#[inline]
fn exp_coefficients(theta2: f64) -> (f64, f64) {
    if theta2 < tol::SMALL_ANGLE_RAD * tol::SMALL_ANGLE_RAD {
        // sin θ/θ = 1 − θ²/6 + θ⁴/120 − …; (1 − cos θ)/θ² = 1/2 − θ²/24 + θ⁴/720 − …
        let a = 1.0 - theta2 / 6.0 * (1.0 - theta2 / 20.0);
        let b = 0.5 - theta2 / 24.0 * (1.0 - theta2 / 30.0);
        (a, b)
    } else {
        let theta = theta2.sqrt();
        let (s, c) = (0.5 * theta).sin_cos();
        // sin θ = 2 sin(θ/2) cos(θ/2); 1 − cos θ = 2 sin²(θ/2)
        let a = 2.0 * s * c / theta;
        let b = 2.0 * s * s / theta2;
        (a, b)
    }
}

/// exp(hat(ω)), eq. (11): the rotation by |ω| rad about ω/|ω| (Rodrigues' formula).
///
/// Defined for every finite ω (angles beyond π wrap around); exp(0) = I exactly. The result is
/// orthonormal to about 1e-16.
///
/// ```
/// use lieplan::so3;
/// use nalgebra::Vector3;
/// let r = so3::exp(&Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
/// assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
/// ```
#[inline]
pub fn exp(w: &Vector3<f64>) -> Rotation3<f64> {
    let (x, y, z) = (w.x, w.y, w.z);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (a, b) = exp_coefficients(xx + yy + zz);
    let (bxy, bxz, byz) = (b * x * y, b * x * z, b * y * z);
    let (ax, ay, az) = (a * x, a * y, a * z);
    Rotation3::from_matrix_unchecked(Matrix3::new(
        1.0 - b * (yy + zz),
        bxy - az,
        bxz + ay,
        bxy + az,
        1.0 - b * (xx + zz),
        byz - ax,
        bxz - ay,
        byz + ax,
        1.0 - b * (xx + yy),
    ))
}

/// Principal logarithm, eq. (12): the rotation vector ω with |ω| ≤ π and exp(hat(ω)) = R.
///
/// The angle always comes from atan2(sin θ, cos θ) (never from acos alone, eq. 26). Below 120°
/// the axis comes from the antisymmetric part (R − Rᵀ)/2 = sin θ·hat(K̂), scaled by θ / sin θ
/// (its series near 0, so log(I) = 0 exactly). Above 120° the closed form divides by a
/// vanishing sin θ, so the axis comes from the symmetric part (R + Rᵀ)/2 − cos θ·I =
/// (1 − cos θ)·K̂K̂ᵀ and only its sign from the antisymmetric part.
///
/// At θ = π exactly (sin θ below [`tol::LOG_AT_PI_SIN`]) both ±π·K̂ are logs of R; this function
/// returns the one whose largest-magnitude component is positive (ties: the first such).
///
/// ```
/// use lieplan::so3;
/// use nalgebra::Vector3;
/// let w = Vector3::new(0.3, -2.0, 1.0);
/// assert!((so3::log(&so3::exp(&w)) - w).norm() < 1e-14);
/// ```
pub fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let trace = m[(0, 0)] + m[(1, 1)] + m[(2, 2)];
    let cos = (0.5 * (trace - 1.0)).clamp(-1.0, 1.0);
    let v = vee(m); // sin θ · K̂
    if cos >= -tol::LOG_SYMMETRIC_COS {
        let sin = v.norm();
        let theta = sin.atan2(cos);
        let scale = if theta < tol::SMALL_ANGLE_RAD {
            // θ / sin θ = 1 + θ²/6 + 7θ⁴/360 + …
            let t2 = theta * theta;
            1.0 + t2 / 6.0 * (1.0 + 7.0 * t2 / 60.0)
        } else {
            theta / sin
        };
        return v * scale;
    }
    // Near π: axis from the symmetric part, largest diagonal entry for conditioning.
    let one_minus_cos = 1.0 - cos; // in [1.5, 2]: no cancellation
    let d = Vector3::new(m[(0, 0)], m[(1, 1)], m[(2, 2)]);
    let i = d.imax();
    let (j, k) = ((i + 1) % 3, (i + 2) % 3);
    let bii = (d[i] - cos) / one_minus_cos;
    let ki = bii.max(0.0).sqrt();
    let mut axis = Vector3::zeros();
    axis[i] = ki;
    axis[j] = 0.5 * (m[(i, j)] + m[(j, i)]) / (one_minus_cos * ki);
    axis[k] = 0.5 * (m[(i, k)] + m[(k, i)]) / (one_minus_cos * ki);
    let axis = axis.normalize();
    let sin = axis.dot(&v);
    if sin.abs() <= tol::LOG_AT_PI_SIN {
        // θ = π: choose deterministically (largest component positive).
        let axis = if axis[axis.iamax()] < 0.0 {
            -axis
        } else {
            axis
        };
        return axis * std::f64::consts::PI;
    }
    let (axis, sin) = if sin < 0.0 {
        (-axis, -sin)
    } else {
        (axis, sin)
    };
    axis * sin.atan2(cos)
}

/// The rotation angle θ ∈ [0, π] of R (eq. 26), from atan2 so that it is exact near 0 and π.
pub fn angle(r: &Rotation3<f64>) -> f64 {
    log(r).norm()
}

/// The equivalent axis K̂ and angle θ of R (eqs. 25-26): R is the rotation by θ about K̂.
/// For the identity (θ = 0) the axis is undefined and `None` is returned.
pub fn axis_angle(r: &Rotation3<f64>) -> Option<(Vector3<f64>, f64)> {
    let w = log(r);
    let theta = w.norm();
    (theta > 0.0).then(|| (w / theta, theta))
}

/// The geodesic γ(t) = R1·exp(t·log(R1ᵀR2)) of eq. (14), t ∈ [0, 1] (other t extrapolate).
/// γ(0) = R1 exactly; γ(1) = R2 to round-off; constant angular speed d(R1, R2).
pub fn geodesic(r1: &Rotation3<f64>, r2: &Rotation3<f64>, t: f64) -> Rotation3<f64> {
    r1 * exp(&(t * log(&(r1.inverse() * r2))))
}

/// The rotation angle of R1ᵀR2, rad, in [0, π], by the short route: θ = atan2(|vee(M − Mᵀ)|/2,
/// (tr M − 1)/2) for M = R1ᵀR2, without the axis that [`distance`]'s log also finds. Accurate
/// to round-off at small angles (the skew part carries them) and to an ulp of π near π; for
/// checks run on every tick (the robot's FK round trip, where [`distance`] cost the IK bench
/// stage about 50 ns a tick more: 441 against 493 ns).
pub fn angle_between(r1: &Rotation3<f64>, r2: &Rotation3<f64>) -> f64 {
    let m = r1.matrix().transpose() * r2.matrix();
    let v = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    (0.5 * v.norm()).atan2(0.5 * (m.trace() - 1.0))
}

/// The geodesic distance d(R1, R2) = |log(R1ᵀR2)| of eq. (15), in rad, in [0, π].
/// Bi-invariant: d(Q R1 P, Q R2 P) = d(R1, R2).
pub fn distance(r1: &Rotation3<f64>, r2: &Rotation3<f64>) -> f64 {
    log(&(r1.inverse() * r2)).norm()
}

/// Rx(α)·Ry(β)·Rz(γ), the X-Y-Z Euler angles of eq. (18), in rad.
pub fn from_euler_xyz(alpha: f64, beta: f64, gamma: f64) -> Rotation3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    Rotation3::from_matrix_unchecked(Matrix3::new(
        cb * cg,
        -cb * sg,
        sb,
        sa * sb * cg + ca * sg,
        -sa * sb * sg + ca * cg,
        -sa * cb,
        -ca * sb * cg + sa * sg,
        ca * sb * sg + sa * cg,
        ca * cb,
    ))
}

/// Maps an angle in [-π, π] onto (-π, π].
#[inline]
fn half_open(angle: f64) -> f64 {
    if angle <= -std::f64::consts::PI {
        angle + 2.0 * std::f64::consts::PI
    } else {
        angle
    }
}

/// The X-Y-Z Euler angles (α, β, γ) of R = Rx(α)·Ry(β)·Rz(γ) (eq. 18), in rad, with α, γ in
/// (-π, π] and β in [-π/2, π/2].
///
/// γ comes from the first row, then α and β from the matrix with Rz(γ) removed, whose entries
/// stay of order one even near gimbal lock: whatever the accuracy of γ there, R·Rz(γ)ᵀ is
/// exactly of the form Rx(α)·Ry(β) to round-off, so the round trip is exact to round-off
/// everywhere. Exactly at gimbal lock (cos β = 0, β = ±π/2, below
/// [`tol::EULER_GIMBAL_COS`]) only α ± γ is defined: γ is set to 0 and α carries the whole
/// turn about x.
pub fn to_euler_xyz(r: &Rotation3<f64>) -> (f64, f64, f64) {
    let m = r.matrix();
    let cos_beta = m[(0, 0)].hypot(m[(0, 1)]);
    let gamma = if cos_beta < tol::EULER_GIMBAL_COS {
        // exactly at gimbal lock the first row gives no γ at all
        0.0
    } else {
        (-m[(0, 1)]).atan2(m[(0, 0)])
    };
    // M = R·Rz(γ)ᵀ = Rx(α)·Ry(β) = [[cβ, 0, sβ], [sα sβ, cα, −sα cβ], [−cα sβ, sα, cα cβ]]
    let (sg, cg) = gamma.sin_cos();
    let m11 = m[(0, 0)] * cg - m[(0, 1)] * sg;
    let m22 = m[(1, 0)] * sg + m[(1, 1)] * cg;
    let m32 = m[(2, 0)] * sg + m[(2, 1)] * cg;
    let alpha = m32.atan2(m22);
    let beta = m[(0, 2)].atan2(m11.max(0.0));
    (half_open(alpha), beta, half_open(gamma))
}

/// The unit quaternion (w, x, y, z) of R with w ≥ 0 (the two quaternions ±q give the same
/// rotation). Within round-off of θ = π (|w| ≤ [`tol::LOG_AT_PI_SIN`], where the sign of w is
/// round-off) the sign is the one whose vector part points along [`log`]'s rotation vector, so
/// that the quaternion and the rotation vector agree however the two computations round (each
/// picking "the largest component positive" on its own rounded axis could pick opposite signs
/// when two components tie); where that sign leaves w < 0, w is set to 0, the half turn about
/// that axis, which differs from R by 2|w| ≤ 8ε rad.
pub fn to_quaternion(r: &Rotation3<f64>) -> UnitQuaternion<f64> {
    let q = UnitQuaternion::from_rotation_matrix(r);
    let c = q.into_inner();
    if c.w.abs() > tol::LOG_AT_PI_SIN {
        return if c.w < 0.0 {
            UnitQuaternion::new_unchecked(-c)
        } else {
            q
        };
    }
    let mut c = if c.imag().dot(&log(r)) < 0.0 { -c } else { c };
    if c.w <= 0.0 {
        // −0.0 too (it compares equal to 0): the sign of a zero is printed
        c.w = 0.0;
    }
    UnitQuaternion::new_normalize(c)
}

/// The rotation of a unit quaternion.
pub fn from_quaternion(q: &UnitQuaternion<f64>) -> Rotation3<f64> {
    q.to_rotation_matrix()
}

/// A quaternion (w, x, y, z) given by a user: normalised if its norm is within
/// [`tol::USER_QUATERNION_NORM`] of 1, refused otherwise.
pub fn try_from_quaternion_wxyz(wxyz: [f64; 4]) -> Result<Rotation3<f64>, So3Error> {
    if wxyz.iter().any(|v| !v.is_finite()) {
        return Err(So3Error::NonFiniteInput { what: "quaternion" });
    }
    let q = nalgebra::Quaternion::new(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
    let norm = q.norm();
    if (norm - 1.0).abs() > tol::USER_QUATERNION_NORM {
        return Err(So3Error::NotUnitQuaternion {
            norm,
            tolerance: tol::USER_QUATERNION_NORM,
        });
    }
    Ok(UnitQuaternion::from_quaternion(q).to_rotation_matrix())
}

/// A rotation matrix given by a user (or printed in a paper): refuses non-finite entries,
/// det ≤ 0, or |MᵀM − I| (Frobenius) above `tolerance`, and projects an accepted matrix onto the
/// nearest rotation in the Frobenius norm (polar decomposition by SVD: R = U·Vᵀ).
///
/// The paper's eq. (32) as printed has det = −0.22 and is refused; with the sign of its first
/// entry corrected (ERRATA.md) it is accepted. Use [`tol::USER_MATRIX_ORTHOGONALITY`] as the
/// default tolerance.
pub fn try_from_matrix(m: &Matrix3<f64>, tolerance: f64) -> Result<Rotation3<f64>, So3Error> {
    for row in 0..3 {
        for col in 0..3 {
            let value = m[(row, col)];
            if !value.is_finite() {
                return Err(So3Error::NotFinite { row, col, value });
            }
        }
    }
    let det = m.determinant();
    if det <= 0.0 {
        return Err(So3Error::NotProperRotation { det });
    }
    let deviation = (m.transpose() * m - Matrix3::identity()).norm();
    if deviation > tolerance {
        return Err(So3Error::NotOrthogonal {
            deviation,
            tolerance,
        });
    }
    let svd = m.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        // nalgebra returns both factors when asked; keep the refusal typed all the same.
        return Err(So3Error::NotOrthogonal {
            deviation,
            tolerance,
        });
    };
    Ok(Rotation3::from_matrix_unchecked(u * v_t))
}

/// Largest deviation from a rotation: max(|RᵀR − I| entrywise, |det R − 1|). Zero for an exact
/// rotation; used by tests and the soak checks.
pub fn orthonormality_error(m: &Matrix3<f64>) -> f64 {
    let e = (m.transpose() * m - Matrix3::identity()).amax();
    e.max((m.determinant() - 1.0).abs())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn hat_vee_are_inverse_and_hat_is_the_cross_product() {
        let w = Vector3::new(0.1, -2.0, 3.5);
        let v = Vector3::new(-1.0, 0.25, 2.0);
        assert_eq!(vee(&hat(&w)), w);
        assert!((hat(&w) * v - w.cross(&v)).norm() < 1e-15);
    }

    #[test]
    fn exp_of_zero_is_identity_and_log_of_identity_is_zero() {
        assert_eq!(*exp(&Vector3::zeros()).matrix(), Matrix3::identity());
        assert_eq!(log(&Rotation3::identity()), Vector3::zeros());
    }

    #[test]
    fn at_pi_log_picks_the_largest_component_positive() {
        for axis in [
            Vector3::new(0.0, 0.0, 1.0),
            Vector3::new(-0.6, 0.0, 0.8),
            Vector3::new(0.0, -1.0, 0.0),
        ] {
            let r = exp(&(axis * PI));
            let w = log(&r);
            assert!((w.norm() - PI).abs() < 1e-15);
            assert!(w[w.iamax()] > 0.0, "{w}");
            assert!((exp(&w).matrix() - r.matrix()).amax() < 1e-15);
        }
    }
}
