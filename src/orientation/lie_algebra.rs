//! Algorithm 1 of the paper: linear interpolation in the Lie algebra so(3).

use nalgebra::{Rotation3, Vector3};

use crate::so3;

/// U_k = U_0 + l_k(U_N − U_0), A_k = exp(U_k) (eqs. 22-24), with U_0 = log A_0 and
/// U_N = log A_N the principal logs (eq. 23), exactly as the paper does.
///
/// The result depends on the platform frame and on the branch of the log: it is not the
/// geodesic, and near θ = π a small real rotation can become almost a full turn (the analysis
/// measures this as the rotation travelled).
#[derive(Debug, Clone)]
pub struct LieAlgebra {
    /// ω_0 = vee(log A_0), rad.
    pub start_log: Vector3<f64>,
    /// ω_N = vee(log A_N), rad.
    pub end_log: Vector3<f64>,
    delta: Vector3<f64>,
}

impl LieAlgebra {
    /// Takes the two principal logs once per plan.
    pub fn new(start: &Rotation3<f64>, end: &Rotation3<f64>) -> LieAlgebra {
        let start_log = so3::log(start);
        let end_log = so3::log(end);
        LieAlgebra {
            start_log,
            end_log,
            delta: end_log - start_log,
        }
    }

    /// The interpolated rotation vector ω_k = ω_0 + l(ω_N − ω_0) (eq. 27), rad.
    #[inline]
    pub fn rotation_vector(&self, l: f64) -> Vector3<f64> {
        self.start_log + self.delta * l
    }

    /// A_k = exp(hat(ω_k)) (eq. 24).
    #[inline]
    pub fn pose(&self, l: f64) -> Rotation3<f64> {
        so3::exp(&self.rotation_vector(l))
    }
}
