//! The arm's links for drawing: the points of the OPW chain (base, J1 column, shoulder,
//! elbow, forearm offset, wrist centre, flange, tool point) for given joints, in the platform
//! frame, so that a viewer can draw cylinders between them without any kinematics of its own.

use nalgebra::Vector3;
use rs_opw_kinematics::kinematic_traits::Kinematics;

use super::Robot;

/// Names of the points of [`ArmLinks::points`], in order.
pub const LINK_POINT_NAMES: [&str; 8] = [
    "base",
    "J1 column (c1 up)",
    "shoulder J2",
    "elbow J3",
    "forearm offset (a2)",
    "wrist centre",
    "flange",
    "tool point",
];

/// The arm at one set of joints: its chain of points in the platform frame, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmLinks {
    /// [`LINK_POINT_NAMES`] in order, platform frame, mm. The flange and the tool point are
    /// those of [`Robot::forward_tool`]; the points in between are rs-opw's joint poses.
    pub points: [Vector3<f64>; 8],
}

impl Robot {
    /// The arm's link points for joints `q` (rad), platform frame, mm; `None` when the joints
    /// are not finite.
    pub fn link_points(&self, q: &[f64; 6]) -> Option<ArmLinks> {
        if !q.iter().all(|x| x.is_finite()) {
            return None;
        }
        let to_platform = |v: Vector3<f64>| self.r_pb * v + self.t_pb;
        let poses = self.opw.forward_with_joint_poses(q);
        let flange = self.opw.try_forward(q).ok()?;
        let m = |t: rs_opw_kinematics::glam::DVec3| Vector3::new(t.x, t.y, t.z) * 1000.0;
        let (tool, _) = self.forward_tool_matrix(q)?;
        let points = [
            to_platform(Vector3::zeros()),
            to_platform(m(poses[0].translation)),
            to_platform(m(poses[1].translation)),
            to_platform(m(poses[2].translation)),
            to_platform(m(poses[3].translation)),
            to_platform(m(poses[4].translation)),
            to_platform(m(flange.translation)),
            tool,
        ];
        points
            .iter()
            .all(|p| p.iter().all(|x| x.is_finite()))
            .then_some(ArmLinks { points })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::demo_robot_config;

    #[test]
    fn the_chain_ends_at_the_tool_point_and_the_wrist_is_c4_from_the_flange() {
        let robot = Robot::from_config(&demo_robot_config()).expect("demo robot");
        let c4 = robot.params_summary().opw.c4_mm;
        let c2 = robot.params_summary().opw.c2_mm;
        for q in [
            [0.0; 6],
            [0.3, -0.4, 0.5, 1.0, -0.7, 2.0],
            [-2.0, 0.9, -1.2, -3.0, 1.5, -0.2],
        ] {
            let links = robot.link_points(&q).expect("finite");
            let (tool, _) = robot.forward_tool(&q).expect("fk");
            assert!((links.points[7] - tool).norm() < 1e-6);
            assert!(((links.points[6] - links.points[5]).norm() - c4).abs() < 1e-6);
            assert!(((links.points[3] - links.points[2]).norm() - c2).abs() < 1e-6);
        }
        assert!(robot.link_points(&[f64::NAN; 6]).is_none());
    }
}
