//! [`Section`]: the scanned part of a curve, from X_0 to X_N, and its cursor.

use nalgebra::Vector3;

use super::{check_finite_opt, ArcCursor, Curve, PathError, MIN_LENGTH_MM};

/// The scanned part of a curve: from `u_start` (X_0) to `u_end` (X_N), in either direction.
#[derive(Debug, Clone)]
pub struct Section {
    /// The whole curve.
    pub curve: Curve,
    /// Parameter of X_0.
    pub u_start: f64,
    /// Parameter of X_N (may be below `u_start`: the scan then runs towards smaller u).
    pub u_end: f64,
    /// Arc length from X_0 to X_N, mm (> 0).
    pub length_mm: f64,
}

impl Section {
    /// The section of `curve` to scan.
    ///
    /// `start_mm` / `end_mm`: optional user points; the curve points nearest them (over the
    /// whole domain, [`Curve::closest_parameter`]) become X_0 and X_N, and the scan runs from
    /// the first to the second. Without them, the ends of the domain are used, starting at the
    /// end nearer `first_point` (the point file's first point; the domain's start if `None`).
    /// When only one of the two is given, the other is that default end, or the opposite end
    /// of the domain if the default would leave nothing to scan.
    ///
    /// On a closed curve ([`Curve::is_closed`]) both ends of the domain are the first point:
    /// without `start_mm` / `end_mm` the section runs once round, its length the perimeter;
    /// with them, it runs between their nearest points without crossing the seam (the first
    /// point).
    ///
    /// Refuses non-finite points and a section shorter than [`MIN_LENGTH_MM`].
    pub fn new(
        curve: Curve,
        start_mm: Option<Vector3<f64>>,
        end_mm: Option<Vector3<f64>>,
        first_point: Option<Vector3<f64>>,
    ) -> Result<Section, PathError> {
        check_finite_opt("start_mm", start_mm.as_ref())?;
        check_finite_opt("end_mm", end_mm.as_ref())?;
        check_finite_opt("the first point", first_point.as_ref())?;
        let (d0, d1) = curve.domain();
        let (default_start, default_end) = match first_point {
            Some(p) if (curve.point(d1) - p).norm() < (curve.point(d0) - p).norm() => (d1, d0),
            _ => (d0, d1),
        };
        let far = |u: f64, preferred: f64| {
            if curve.arc_length(u, preferred).abs() >= MIN_LENGTH_MM {
                preferred
            } else if preferred == d0 {
                d1
            } else {
                d0
            }
        };
        let (u_start, u_end) = match (start_mm, end_mm) {
            (None, None) => (default_start, default_end),
            (Some(s), None) => {
                let us = curve.closest_parameter(&s);
                (us, far(us, default_end))
            }
            (None, Some(e)) => {
                let ue = curve.closest_parameter(&e);
                (far(ue, default_start), ue)
            }
            (Some(s), Some(e)) => (curve.closest_parameter(&s), curve.closest_parameter(&e)),
        };
        let length_mm = curve.arc_length(u_start, u_end).abs();
        if !length_mm.is_finite() {
            return Err(PathError::NonFinite {
                what: format!("the section's length ({length_mm} mm)"),
            });
        }
        if length_mm < MIN_LENGTH_MM {
            let at = curve.point(u_start);
            return Err(PathError::ZeroLength {
                at_mm: [at.x, at.y, at.z],
            });
        }
        Ok(Section {
            curve,
            u_start,
            u_end,
            length_mm,
        })
    }

    /// +1 if the scan runs towards larger u, −1 otherwise.
    pub fn direction(&self) -> f64 {
        if self.u_end >= self.u_start {
            1.0
        } else {
            -1.0
        }
    }

    /// X_0, mm.
    pub fn start_point(&self) -> Vector3<f64> {
        self.curve.point(self.u_start)
    }

    /// X_N, mm.
    pub fn end_point(&self) -> Vector3<f64> {
        self.curve.point(self.u_end)
    }

    /// A cursor that streams points at increasing arc length from X_0.
    pub fn cursor(&self) -> ArcCursor<'_> {
        ArcCursor::new(self)
    }
}
