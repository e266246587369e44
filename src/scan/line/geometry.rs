//! The probe's path along one scan line: where and how the line is scanned
//! ([`LineGeometry`]), the probe's pose at a curve parameter ([`ProbeSample`], [`tool_pose`]),
//! the tool's x sense ([`x_sense`]) and the cursor that walks the path by arc length
//! (`LineCursor`, in `probe_table.rs`).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::io::config::{Probe, XAxis};
use crate::scan::error::SurfaceError;
use crate::scan::surface::{Surface, SurfacePoint, Warm};

/// Where and how a line is scanned.
#[derive(Debug, Clone, Copy)]
pub struct LineGeometry<'a> {
    /// The surface.
    pub surface: Surface<'a>,
    /// Section index in scan order.
    pub index: usize,
    /// Curve parameter of the first scan tick, mm.
    pub u_start: f64,
    /// Curve parameter of the last scan tick, mm.
    pub u_end: f64,
    /// Orientation of T × S that faces outside: +1 or −1.
    pub normal_sign: f64,
    /// Tool x = x_sense · tangent(+u).
    pub x_sense: f64,
    /// The probe settings.
    pub probe: Probe,
}

/// The probe at one point of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeSample {
    /// The surface point, with its normal oriented outwards.
    pub surface: SurfacePoint,
    /// Tool point, mm, in the part frame.
    pub position: Vector3<f64>,
    /// Tool orientation in the part frame (columns: x, y, z).
    pub rotation: Rotation3<f64>,
}

/// The tool pose over a surface point: z = −n (into the part), x along `x_dir` made
/// orthogonal to z, y = z × x, then turned by `tilt_rad` about y; the tool point is the surface
/// point minus `standoff_mm` along the (tilted) z axis.
pub fn tool_pose(
    position: &Vector3<f64>,
    outward_normal: &Vector3<f64>,
    x_dir: &Vector3<f64>,
    probe: &Probe,
) -> (Vector3<f64>, Rotation3<f64>) {
    let z = -outward_normal;
    let x = (x_dir - z * x_dir.dot(&z)).normalize();
    let y = z.cross(&x);
    let r0 = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let r = if probe.tilt_rad == 0.0 {
        r0
    } else {
        r0 * Rotation3::from_axis_angle(&Vector3::y_axis(), probe.tilt_rad)
    };
    let beam = r.matrix().column(2).into_owned();
    (position - beam * probe.standoff_mm, r)
}

impl LineGeometry<'_> {
    /// +1 when the line runs towards larger u.
    pub fn direction(&self) -> f64 {
        if self.u_end >= self.u_start {
            1.0
        } else {
            -1.0
        }
    }

    /// V = |u_end − u_start|, mm.
    pub fn parameter_length(&self) -> f64 {
        (self.u_end - self.u_start).abs()
    }

    /// The probe at v (mm of parameter from the start, may lie slightly outside [0, V]).
    pub fn at(&self, v: f64, warm: &mut Warm) -> Result<ProbeSample, SurfaceError> {
        let u = self.u_start + self.direction() * v;
        let mut surface = self.surface.point(self.index, u, warm)?;
        surface.normal *= self.normal_sign;
        let x_dir = surface.tangent * self.x_sense;
        let (position, rotation) =
            tool_pose(&surface.position, &surface.normal, &x_dir, &self.probe);
        Ok(ProbeSample {
            surface,
            position,
            rotation,
        })
    }
}

/// Tool x sense of a line: with [`XAxis::Travel`] the direction of travel; with
/// [`XAxis::Line`] the direction `reference` (the first line's travel) projected on the
/// tangent.
pub fn x_sense(x_axis: XAxis, direction: f64, tangent_dot_reference: f64) -> f64 {
    match x_axis {
        XAxis::Travel => direction,
        XAxis::Line => {
            if tangent_dot_reference >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
    }
}

#[cfg(test)]
mod examples {
    #[test]
    fn tool_pose_over_a_flat_floor() {
        use super::tool_pose;
        use crate::io::config::{Outside, Probe, XAxis};
        use nalgebra::Vector3;
        let probe = Probe {
            standoff_mm: 20.0,
            tilt_rad: 0.0,
            outside: Outside::Direction(Vector3::z()),
            x_axis: XAxis::Line,
        };
        // a flat floor facing up, scanned along +x: the beam points down, the probe 20 mm above
        let (p, r) = tool_pose(
            &Vector3::new(1.0, 2.0, 0.0),
            &Vector3::z(),
            &Vector3::x(),
            &probe,
        );
        assert_eq!(p, Vector3::new(1.0, 2.0, 20.0));
        assert_eq!(r * Vector3::z(), -Vector3::z());
        assert_eq!(r * Vector3::x(), Vector3::x());
    }
}
