//! The value checks that many tables share, each refusing with the key at fault: a finite
//! number > 0, a finite vector, a non-zero direction, a `[lower, upper]` pair.

use nalgebra::{Unit, Vector3};

use super::error::{ConfigError, KeyErrors};

/// `value` if it is finite and > 0.
pub fn finite_positive(errors: &KeyErrors<'_>, key: &str, value: f64) -> Result<f64, ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(errors.at(
            key,
            format!(
                "must be a finite number > 0, got {}",
                crate::profile::number(value)
            ),
        ))
    }
}

/// `v` as a vector, if every component is finite.
pub fn vec3(errors: &KeyErrors<'_>, key: &str, v: &[f64; 3]) -> Result<Vector3<f64>, ConfigError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(*v))
    } else {
        Err(errors.at(key, format!("values must be finite, got {v:?}")))
    }
}

/// `v` normalised, if it is finite and not zero.
pub fn direction(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 3],
) -> Result<Unit<Vector3<f64>>, ConfigError> {
    let d = vec3(errors, key, v)?;
    let n = d.norm();
    if n.is_finite() && n > 0.0 {
        Ok(Unit::new_unchecked(d / n))
    } else {
        Err(errors.at(key, format!("must be a non-zero direction, got {v:?}")))
    }
}

/// `v` if it is `[lower, upper]`, finite, with lower < upper.
pub fn limits_pair(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 2],
) -> Result<[f64; 2], ConfigError> {
    if v.iter().all(|x| x.is_finite()) && v[0] < v[1] {
        Ok(*v)
    } else {
        Err(errors.at(
            key,
            format!("must be [lower, upper], finite, lower < upper, got {v:?}"),
        ))
    }
}
