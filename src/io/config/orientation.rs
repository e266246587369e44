//! `[orientation]`: the plan's primary method, its rivals and the poses A_0, A_N, each given
//! in one of four ways.

use nalgebra::{Matrix3, Rotation3, Vector3};
use serde::{Deserialize, Serialize};

use super::error::{ConfigError, KeyErrors};
use crate::orientation::{Method, Methods};
use crate::quote::quoted;
use crate::{so3, tol};

/// A pose given in one of four ways.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct PoseConfig {
    /// Rotation matrix, row by row; checked and projected onto SO(3).
    #[serde(default, deserialize_with = "crate::exact::option_matrix")]
    pub matrix: Option<[[f64; 3]; 3]>,
    /// X-Y-Z Euler angles (eq. 18), degrees.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub euler_xyz_deg: Option<[f64; 3]>,
    /// Unit quaternion (w, x, y, z).
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub quaternion_wxyz: Option<[f64; 4]>,
    /// Rotation vector, rad.
    #[serde(default, deserialize_with = "crate::exact::option_array")]
    pub rotation_vector: Option<[f64; 3]>,
}

/// `[orientation]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OrientationConfig {
    /// lie-algebra | geodesic | euler-xyz.
    pub method: String,
    /// A_0.
    pub start: PoseConfig,
    /// A_N.
    pub end: PoseConfig,
    /// Rivals planned on the same ticks and compared.
    #[serde(default)]
    pub compare: Vec<String>,
}

impl PoseConfig {
    /// The rotation, from exactly one of the four forms; `key` names it in errors.
    pub fn rotation(
        &self,
        key: &str,
        errors: &KeyErrors<'_>,
    ) -> Result<Rotation3<f64>, ConfigError> {
        let given = [
            self.matrix.is_some(),
            self.euler_xyz_deg.is_some(),
            self.quaternion_wxyz.is_some(),
            self.rotation_vector.is_some(),
        ]
        .iter()
        .filter(|&&g| g)
        .count();
        if given != 1 {
            return Err(errors.at(
                key,
                format!(
                    "give exactly one of matrix, euler_xyz_deg, quaternion_wxyz, rotation_vector ({given} given)"
                ),
            ));
        }
        let finite = |name: &str, xs: &[f64]| {
            if xs.iter().all(|x| x.is_finite()) {
                Ok(())
            } else {
                Err(errors.at(
                    format!("{key}.{name}"),
                    format!("values must be finite, got {xs:?}"),
                ))
            }
        };
        if let Some(m) = &self.matrix {
            let mat = Matrix3::from_fn(|r, c| m[r][c]);
            return so3::try_from_matrix(&mat, tol::USER_MATRIX_ORTHOGONALITY)
                .map_err(|e| errors.at(format!("{key}.matrix"), format!("{e}: {m:?}")));
        }
        if let Some(e) = &self.euler_xyz_deg {
            finite("euler_xyz_deg", e)?;
            if e.iter().any(|a| a.abs() > tol::MAX_ABS_ANGLE_DEG) {
                return Err(errors.at(
                    format!("{key}.euler_xyz_deg"),
                    format!("angles must be within ±1e6 deg, got {e:?}"),
                ));
            }
            return Ok(so3::from_euler_xyz(
                e[0].to_radians(),
                e[1].to_radians(),
                e[2].to_radians(),
            ));
        }
        if let Some(q) = &self.quaternion_wxyz {
            return so3::try_from_quaternion_wxyz(*q)
                .map_err(|e| errors.at(format!("{key}.quaternion_wxyz"), format!("{e}: {q:?}")));
        }
        let w = self.rotation_vector.unwrap_or_default();
        finite("rotation_vector", &w)?;
        let norm = Vector3::from(w).norm();
        if norm > tol::MAX_ABS_ROTATION_VECTOR_RAD {
            return Err(errors.at(
                format!("{key}.rotation_vector"),
                format!(
                    "its angle must be at most {:.6e} rad (1e6 deg), got {norm:e}",
                    tol::MAX_ABS_ROTATION_VECTOR_RAD
                ),
            ));
        }
        Ok(so3::exp(&Vector3::from(w)))
    }

    /// A pose given as a matrix, for configs that lieplan writes.
    pub fn from_rotation(r: &Rotation3<f64>) -> PoseConfig {
        let m = r.matrix();
        PoseConfig {
            matrix: Some([
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ]),
            ..PoseConfig::default()
        }
    }
}

impl OrientationConfig {
    /// The primary method and the rivals, rivals deduplicated and without the primary.
    pub fn methods(&self, errors: &KeyErrors<'_>) -> Result<Methods, ConfigError> {
        let primary: Method = self
            .method
            .parse::<Method>()
            .map_err(|e| errors.at("orientation.method", quoted(&e.to_string())))?;
        let mut rivals = Vec::new();
        for (i, name) in self.compare.iter().enumerate() {
            let m: Method = name.parse::<Method>().map_err(|e| {
                errors.at(format!("orientation.compare[{i}]"), quoted(&e.to_string()))
            })?;
            rivals.push(m);
        }
        Ok(Methods::new(primary, rivals))
    }
}
