//! The checks of a scan config's values shared by its tables: a finite positive number, a
//! finite vector, a non-zero direction, a `[lower, upper]` pair; each refusal names the key.

use nalgebra::{Unit, Vector3};

use crate::io::config::{ConfigError, KeyErrors};

pub(crate) fn finite_positive(
    errors: &KeyErrors<'_>,
    key: &str,
    value: f64,
) -> Result<f64, ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(errors.at(key, format!("must be a finite number > 0, got {value}")))
    }
}

pub(crate) fn vec3(
    errors: &KeyErrors<'_>,
    key: &str,
    v: &[f64; 3],
) -> Result<Vector3<f64>, ConfigError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(*v))
    } else {
        Err(errors.at(key, format!("values must be finite, got {v:?}")))
    }
}

pub(crate) fn direction(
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

pub(crate) fn limits_pair(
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
