//! Linear interpolation of X-Y-Z Euler angles, the classical rival of section 4.

use nalgebra::{Rotation3, Vector3};
use std::f64::consts::PI;

use crate::so3;

/// (α, β, γ)_k = (α, β, γ)_0 + l_k((α, β, γ)_N − (α, β, γ)_0), A_k = Rx(α)Ry(β)Rz(γ) (eq. 18).
///
/// The end angles α_N and γ_N are unwrapped to within π of the start's, so that α = +179° and
/// −179° turn 2°, not 358°; β ∈ [-π/2, π/2] needs no unwrapping.
#[derive(Debug, Clone)]
pub struct EulerXyz {
    /// (α, β, γ) of A_0, rad.
    pub start_angles: Vector3<f64>,
    /// (α, β, γ) of A_N after unwrapping, rad.
    pub end_angles: Vector3<f64>,
    delta: Vector3<f64>,
}

/// The representative of `angle` + 2πn nearest to `reference` (within π of it).
fn unwrap_near(angle: f64, reference: f64) -> f64 {
    let turns = ((angle - reference) / (2.0 * PI)).round();
    angle - turns * 2.0 * PI
}

impl EulerXyz {
    /// Takes the Euler angles of both ends once per plan.
    pub fn new(start: &Rotation3<f64>, end: &Rotation3<f64>) -> EulerXyz {
        let (a0, b0, g0) = so3::to_euler_xyz(start);
        let (a1, b1, g1) = so3::to_euler_xyz(end);
        let start_angles = Vector3::new(a0, b0, g0);
        let end_angles = Vector3::new(unwrap_near(a1, a0), b1, unwrap_near(g1, g0));
        EulerXyz {
            start_angles,
            end_angles,
            delta: end_angles - start_angles,
        }
    }

    /// A_k for the fraction l.
    #[inline]
    pub fn pose(&self, l: f64) -> Rotation3<f64> {
        let e = self.start_angles + self.delta * l;
        so3::from_euler_xyz(e.x, e.y, e.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unwrapping_takes_the_short_way_round() {
        let a = unwrap_near((-179f64).to_radians(), 179f64.to_radians());
        assert!((a - 181f64.to_radians()).abs() < 1e-12);
        assert_eq!(unwrap_near(0.5, 0.25), 0.5);
    }
}
