//! The external axes: the rotary axis that turns the blade and the linear track that carries
//! the robot base, the frames they move, and the position each takes for a line.
//!
//! Frames. The part frame is the cell frame with the rotary at 0 (the measured points are
//! given in it). With the rotary at θ and the track at d:
//!
//! ```text
//! cell_from_part(θ):  p ↦ c + R_a(θ)·(p − c)        (c, a: the rotary's point and unit axis)
//! cell_from_base(d) = Trans(d·t̂) · cell_from_base(0)  (t̂: the track's unit direction)
//! base_from_tool    = cell_from_base(d)⁻¹ · cell_from_part(θ) · part_from_tool
//! ```
//!
//! `robot.base` is cell_from_base(0), so the robot is handed the tool pose
//! Trans(−d·t̂)·cell_from_part(θ)·part_from_tool as its "platform" pose.

use nalgebra::{Rotation3, Vector3};

use crate::io::config::{Rotary, Track};

/// The rotation and translation of cell_from_part(θ): p_cell = R·p + t.
pub fn cell_from_part(rotary: Option<&Rotary>, theta_rad: f64) -> (Rotation3<f64>, Vector3<f64>) {
    match rotary {
        Some(r) if theta_rad != 0.0 => {
            let rot = Rotation3::from_axis_angle(&r.direction, theta_rad);
            let t = r.point_mm - rot * r.point_mm;
            (rot, t)
        }
        _ => (Rotation3::identity(), Vector3::zeros()),
    }
}

/// The tool pose the robot is given (cell frame with the track at 0), from the part-frame
/// pose and the axes' positions.
pub fn robot_pose(
    track: Option<&Track>,
    rotary: Option<&Rotary>,
    track_mm: f64,
    rotary_rad: f64,
    position: &Vector3<f64>,
    rotation: &Rotation3<f64>,
) -> (Vector3<f64>, Rotation3<f64>) {
    let (r, t) = cell_from_part(rotary, rotary_rad);
    let mut p = r * position + t;
    if let Some(tr) = track {
        p -= tr.direction.into_inner() * track_mm;
    }
    (p, r * rotation)
}

/// The rotary angle (rad) that turns `mean_normal` (part frame) about the axis so that its
/// component normal to the axis points along that of `face` (cell frame): the signed angle
/// from one to the other about the axis, taken within π of `previous` and clamped to the
/// limits. Returns the angle and whether it was clamped; `None` when either vector is
/// parallel to the axis, to 1e-9 of its length, or zero (no angle turns one towards the
/// other).
pub fn facing_angle(
    rotary: &Rotary,
    mean_normal: &Vector3<f64>,
    face: &Vector3<f64>,
    previous: f64,
) -> Option<(f64, bool)> {
    let a = rotary.direction.into_inner();
    let n = mean_normal - a * a.dot(mean_normal);
    let f = face - a * a.dot(face);
    // `<=`, so that a zero vector (0 ≤ 0) is refused too
    if n.norm() <= 1e-9 * mean_normal.norm() || f.norm() <= 1e-9 * face.norm() {
        return None;
    }
    let raw = a.dot(&n.cross(&f)).atan2(n.dot(&f));
    let turns = ((previous - raw) / std::f64::consts::TAU).round();
    let theta = raw + turns * std::f64::consts::TAU;
    let [lo, hi] = rotary.limits_rad;
    let clamped = theta.clamp(lo, hi);
    Some((clamped, clamped != theta))
}

/// The track position (mm) of a line whose centroid is `centroid_cell` (cell frame, after the
/// rotary has turned): its projection on the track direction, less the reference's.
pub fn track_position(
    track: &Track,
    centroid_cell: &Vector3<f64>,
    reference: &Vector3<f64>,
) -> f64 {
    track.direction.dot(&(centroid_cell - reference))
}

/// The track and rotary positions (0 for an axis that is not configured).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AxesAt {
    /// Track position, mm.
    pub track_mm: f64,
    /// Rotary angle, rad.
    pub rotary_rad: f64,
}

impl AxesAt {
    /// Linear blend at fraction l.
    pub fn lerp(&self, to: &AxesAt, l: f64) -> AxesAt {
        AxesAt {
            track_mm: self.track_mm + (to.track_mm - self.track_mm) * l,
            rotary_rad: self.rotary_rad + (to.rotary_rad - self.rotary_rad) * l,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Unit;

    fn rotary() -> Rotary {
        Rotary {
            mode: crate::io::config::AxisMode::PerLine,
            beam_direction: None,
            cone_rad: 0.0,
            point_mm: Vector3::new(0.0, 10.0, 5.0),
            direction: Unit::new_normalize(Vector3::x()),
            limits_rad: [-1.0, 1.0],
            max_velocity_rad_s: 1.0,
            max_acceleration_rad_s2: None,
            face_direction: None,
            limits_deg: [-1f64.to_degrees(), 1f64.to_degrees()],
            max_velocity_deg_s: 1f64.to_degrees(),
            max_acceleration_deg_s2: None,
        }
    }

    #[test]
    fn facing_angle_turns_the_normal_onto_the_face() {
        let r = rotary();
        let n = Vector3::new(0.3, -0.2, 1.0);
        let f = Vector3::new(0.0, 0.0, 1.0);
        let (theta, clamped) = facing_angle(&r, &n, &f, 0.0).unwrap();
        assert!(!clamped);
        let (rot, _) = cell_from_part(Some(&r), theta);
        let turned = rot * n;
        // the part normal to the axis now points along +z
        assert!(turned.y.abs() < 1e-15 && turned.z > 0.0, "{turned}");
        // the axis' point is fixed
        let (rot, t) = cell_from_part(Some(&r), 0.7);
        assert!((rot * r.point_mm + t - r.point_mm).norm() < 1e-14);
    }

    /// R_x(θ) written out, independent of nalgebra's axis-angle.
    fn about_x(theta: f64) -> Rotation3<f64> {
        let (c, s) = (theta.cos(), theta.sin());
        Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
            1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c,
        ))
    }

    fn track() -> Track {
        Track {
            mode: crate::io::config::AxisMode::PerLine,
            direction: Unit::new_normalize(Vector3::new(0.0, 3.0, 4.0)),
            limits_mm: [-100.0, 100.0],
            max_velocity_mm_s: 10.0,
            max_acceleration_mm_s2: None,
            reference_mm: None,
        }
    }

    #[test]
    fn the_frames_compose_as_the_module_doc_writes_them() {
        let r = rotary();
        let c = r.point_mm;
        let p = Vector3::new(1.0, -2.0, 3.0);
        for theta in [0.7, -2.0] {
            let (rot, t) = cell_from_part(Some(&r), theta);
            assert!((rot.matrix() - about_x(theta).matrix()).norm() < 1e-15);
            // p ↦ c + R(p − c)
            assert!((rot * p + t - (c + about_x(theta) * (p - c))).norm() < 1e-13);
        }
        // no rotary, or at 0: the identity
        for (rotary, theta) in [(None, 0.7), (Some(&r), 0.0)] {
            let (rot, t) = cell_from_part(rotary, theta);
            assert_eq!((rot, t), (Rotation3::identity(), Vector3::zeros()));
        }
        // the robot is handed Trans(−d·t̂)·cell_from_part(θ)·(p, R)
        let tr = track();
        let tool = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.4);
        let (pos, rot) = robot_pose(Some(&tr), Some(&r), 12.5, 0.7, &p, &tool);
        let t_hat = Vector3::new(0.0, 0.6, 0.8);
        let want = c + about_x(0.7) * (p - c) - t_hat * 12.5;
        assert!((pos - want).norm() < 1e-13, "{pos} vs {want}");
        assert!((rot.matrix() - (about_x(0.7) * tool).matrix()).norm() < 1e-15);
        // without a track the position is only turned
        let (pos, _) = robot_pose(None, Some(&r), 12.5, 0.7, &p, &tool);
        assert!((pos - (c + about_x(0.7) * (p - c))).norm() < 1e-13);
        // the track position: t̂·(centroid − reference)
        let d = track_position(
            &tr,
            &Vector3::new(5.0, 7.0, -1.0),
            &Vector3::new(1.0, 2.0, 3.0),
        );
        assert!((d - (0.6 * 5.0 + 0.8 * -4.0)).abs() < 1e-14, "{d}");
    }

    #[test]
    fn facing_angle_takes_the_turn_nearest_the_previous_and_refuses_the_axis() {
        let mut r = rotary();
        r.limits_rad = [-20.0, 20.0];
        let face = Vector3::z();
        // the normal turned by −2.5 about x from +z: turned back by +2.5, within π of previous
        let n = about_x(-2.5) * Vector3::z();
        let tau = std::f64::consts::TAU;
        for (previous, turns) in [(0.0, 0.0), (3.0, 0.0), (13.0, 2.0), (-5.0, -1.0)] {
            let (theta, clamped) = facing_angle(&r, &n, &face, previous).unwrap();
            let want = 2.5 + turns * tau;
            assert!(
                (theta - want).abs() < 1e-12,
                "{previous}: {theta} vs {want}"
            );
            assert!(!clamped && (theta - previous).abs() <= std::f64::consts::PI);
        }
        // the components along the axis do not count, the length of either vector neither
        for k in [1e-3, 1.0, 1e3f64] {
            let tilted = k * (n + Vector3::new(0.7, 0.0, 0.0));
            let (theta, _) = facing_angle(&r, &tilted, &(face * k + Vector3::x()), 0.0).unwrap();
            assert!((theta - 2.5).abs() < 1e-12, "{k}: {theta}");
        }
        // clamped to the limits
        let (theta, clamped) = facing_angle(&rotary(), &n, &face, 0.0).unwrap();
        assert!(theta == 1.0 && clamped);
        // along the axis, to 1e-9 of its length: no angle
        for (mean, face) in [
            (Vector3::x(), Vector3::z()),
            (Vector3::z(), -Vector3::x()),
            (Vector3::new(1000.0, 1e-7, 0.0), Vector3::z()),
            (Vector3::z(), Vector3::new(1e3, 0.0, 1e-7)),
            // zero vectors (atan2(0, 0) = 0 would be an arbitrary answer)
            (Vector3::zeros(), Vector3::z()),
            (Vector3::z(), Vector3::zeros()),
        ] {
            assert_eq!(facing_angle(&r, &mean, &face, 0.0), None, "{mean} {face}");
        }
        // just off the axis (1e-8 of the length) there is one
        assert!(facing_angle(&r, &Vector3::new(1e-3, 0.0, 1e-11), &face, 0.0).is_some());
    }
}

#[cfg(test)]
mod examples {
    #[test]
    fn facing_angle_turns_a_normal_back_up() {
        use crate::io::config::AxisMode;
        use crate::io::config::Rotary;
        use crate::scan::axes::facing_angle;
        use nalgebra::{Unit, Vector3};
        let rotary = Rotary {
            mode: AxisMode::PerLine,
            point_mm: Vector3::zeros(),
            direction: Unit::new_normalize(Vector3::x()),
            limits_rad: [-1.0, 1.0],
            max_velocity_rad_s: 1.0,
            max_acceleration_rad_s2: None,
            face_direction: None,
            limits_deg: [-57.3, 57.3],
            max_velocity_deg_s: 57.3,
            max_acceleration_deg_s2: None,
            beam_direction: None,
            cone_rad: 0.0,
        };
        // a normal turned +30° about x from +z (towards −y) is turned back up by −30°
        let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
        let (theta, clamped) = facing_angle(&rotary, &n, &Vector3::z(), 0.0).unwrap();
        assert!((theta.to_degrees() + 30.0).abs() < 1e-12 && !clamped);
    }
}
