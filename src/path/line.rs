//! A straight segment, parametrised by arc length: X(u) = from + u·d, |d| = 1, u in [0, L].

use nalgebra::Vector3;

use super::{is_finite, PathError, MIN_LENGTH_MM};

/// A straight segment from `from` to `to`; u is the arc length from `from` (mm), so arc
/// lengths are exact.
#[derive(Debug, Clone, PartialEq)]
pub struct Line {
    from: Vector3<f64>,
    to: Vector3<f64>,
    direction: Vector3<f64>,
    length_mm: f64,
}

impl Line {
    /// Refuses non-finite ends and ends closer than [`MIN_LENGTH_MM`].
    pub fn new(from: Vector3<f64>, to: Vector3<f64>) -> Result<Line, PathError> {
        for (what, p) in [("from_mm", &from), ("to_mm", &to)] {
            if !is_finite(p) {
                return Err(PathError::NonFinite {
                    what: format!("line {what} ({}, {}, {})", p.x, p.y, p.z),
                });
            }
        }
        let length_mm = (to - from).norm();
        if !length_mm.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the line's length ({length_mm} mm)"),
            });
        }
        if length_mm < MIN_LENGTH_MM {
            return Err(PathError::ZeroLength {
                at_mm: [from.x, from.y, from.z],
            });
        }
        Ok(Line {
            from,
            to,
            direction: (to - from) / length_mm,
            length_mm,
        })
    }

    /// Start point, mm.
    pub fn from(&self) -> Vector3<f64> {
        self.from
    }

    /// End point, mm.
    pub fn to(&self) -> Vector3<f64> {
        self.to
    }

    /// Unit direction from `from` to `to`.
    pub fn direction(&self) -> Vector3<f64> {
        self.direction
    }

    /// |to − from|, mm.
    pub fn length_mm(&self) -> f64 {
        self.length_mm
    }

    /// X(u) = from + u·d; u = L returns `to` exactly.
    pub fn point(&self, u: f64) -> Vector3<f64> {
        if u == self.length_mm {
            self.to
        } else {
            self.from + self.direction * u
        }
    }

    /// Orthogonal projection of p, clamped to [0, L].
    pub fn closest_parameter(&self, p: &Vector3<f64>) -> f64 {
        (p - self.from)
            .dot(&self.direction)
            .clamp(0.0, self.length_mm)
    }
}
