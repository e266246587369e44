//! The demo robot: an ABB IRB 2400-10 placed so that the paper's Section 4 scan is reachable
//! on one configuration, far from singularities and well within every joint limit.

use super::{FrameConfig, RobotConfig};

/// The demo robot for the paper's Section 4 scan.
///
/// The scan: the parabola z = κx², κ = 5e-4 /mm, y = 0 in the platform frame, 1004.9 mm of arc
/// (x from −484.15 to +484.15 mm) traversed towards +x, the tool orientation going from the
/// paper's A_0 to the corrected A_N (ERRATA.md) by Lie-algebra interpolation; the tool z axis
/// points down and tilts 14°-28° towards +x.
///
/// The arm: `irb2400_10` (reach 1.55 m; datasheet limits), standing on the floor 800 mm below
/// the platform plane and 1000 mm to its −y side, turned 90° about z to face the scan
/// (`base = { position_mm = [0, -1000, -800], euler_xyz_deg = [0, 0, 90] }`). The probe holder
/// puts the tool point 200 mm along the flange axis, clocked 120° about it so that J6 works
/// near 0° (`tool = { position_mm = [0, 0, 200], euler_xyz_deg = [0, 0, 120] }`).
///
/// Along the scan at 100 mm/s, 100 mm/s², T = 1 ms (N = 11049), measured by
/// `tests/robot.rs::demo_robot_follows_the_scan`: one configuration (front, elbow +, wrist +),
/// no branch change, joints within J1 −19°..29°, J2 14°..23°, J3 −8°..14°, J4 −29°..−12°,
/// J5 63°..82° (smallest |q5| 63.1°), J6 −10°..16° (and the parallel-arm angle q2 + q3 within
/// 15°..28°, inside axis 3's −60°..65° either way it is read); largest joint speed 4.6% of
/// its limit (J3); FK round trip ≤ 1.1e-12 mm and ≤ 1e-15 rad.
///
/// `initial_joints_deg` is the first tick's solution, rounded to the degree.
pub fn demo_robot_config() -> RobotConfig {
    RobotConfig {
        model: Some("irb2400_10".to_string()),
        opw: None,
        urdf: None,
        urdf_joints: None,
        base: Some(FrameConfig::from_euler_xyz_deg(
            [0.0, -1000.0, -800.0],
            [0.0, 0.0, 90.0],
        )),
        tool: Some(FrameConfig::from_euler_xyz_deg(
            [0.0, 0.0, 200.0],
            [0.0, 0.0, 120.0],
        )),
        initial_joints_deg: [29.0, 23.0, -8.0, -12.0, 82.0, 16.0],
        joint_limits_deg: None,
        max_joint_velocity_deg_s: None,
        max_joint_acceleration_deg_s2: None,
        auto_slow: false,
        singularity_threshold_deg: None,
    }
}
