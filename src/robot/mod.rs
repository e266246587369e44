//! The robot: inverse kinematics along a plan, joint trajectories, limit and singularity
//! checks, and forward kinematics for the paper's Section 5 experiment (Fig. 16).
//!
//! Arms with an ortho-parallel base and a spherical wrist (OPW, Brandstötter et al. 2014) are
//! modelled by rs-opw-kinematics (presets by name, or custom parameters). lieplan composes the
//! frames so that the *tool point* follows the plan:
//!
//! ```text
//! base_from_flange = inverse(platform_from_base) · platform_from_tool · inverse(flange_from_tool)
//! ```
//!
//! Lengths are mm everywhere in lieplan; rs-opw works in metres, and the conversion happens
//! only where rs-opw is called. Joint angles are rad (multi-turn, never wrapped along a plan).
//!
//! Files: `config.rs` (the `[robot]` keys and their validation), `presets.rs` (preset names and
//! datasheet limits), `urdf/` (an arm from its URDF file), `ik.rs` (the closed-form per-tick solver and the configuration
//! indicators), `follower.rs` (the streaming per-tick checks), `demo.rs` (the demo robot).
//! Design notes and measured figures: `docs/robot.md`.

mod config;
mod demo;
mod error;
mod follower;
mod ik;
mod links;
pub mod presets;
mod report;
pub mod urdf;

pub use config::{FrameConfig, OpwConfig, RobotConfig, DEFAULT_SINGULARITY_THRESHOLD_DEG};
pub use demo::demo_robot_config;
pub use error::RobotError;
pub use follower::{
    joint_speed_scale, JointDifferences, JointFollower, JointSample, LimitKind, RobotChecks,
    Violation, FK_POSITION_TOLERANCE_MM, FK_ROTATION_TOLERANCE_RAD,
};
pub use ik::Configuration;
pub use links::LINK_POINT_NAMES;
pub use report::RobotReport;
pub use urdf::UrdfSummary;

use config::{LimitsSource, Resolved};
use ik::{wrap, Geometry};
use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Rotation3, UnitQuaternion, Vector3};
use rs_opw_kinematics::glam::{DMat3, DQuat, DVec3};
use rs_opw_kinematics::kinematic_traits::{Kinematics, Pose};
use rs_opw_kinematics::kinematics_impl::OPWKinematics;
use serde::Serialize;
use std::f64::consts::TAU;

/// A six-axis OPW arm placed on the platform, with its tool and joint limits.
#[derive(Debug, Clone)]
pub struct Robot {
    config: Resolved,
    auto_slow: bool,
    opw: OPWKinematics,
    geometry: Geometry,
    /// Rotation and translation (mm) of platform_from_base and its inverse.
    r_pb: Matrix3<f64>,
    t_pb: Vector3<f64>,
    r_bp: Matrix3<f64>,
    t_bp: Vector3<f64>,
    /// flange_from_tool and its inverse.
    r_ft: Matrix3<f64>,
    t_ft: Vector3<f64>,
    r_tf: Matrix3<f64>,
    t_tf: Vector3<f64>,
}

/// A frame as reported in summary.json: `position_mm` and the rotation `matrix`, row by row.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameSummary {
    /// Translation, mm.
    pub position_mm: [f64; 3],
    /// Rotation matrix, row by row.
    pub matrix: [[f64; 3]; 3],
}

/// The robot as used, for summary.json's `robot` object (the checks are in [`RobotChecks`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotSummary {
    /// Preset name, `custom`, or `urdf:<robot name>`.
    pub model: String,
    /// The URDF the arm came from (absent for a preset or `opw`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub urdf: Option<UrdfSummary>,
    /// The OPW parameters actually used, mm and deg (presets converted from rs-opw's m, rad).
    pub opw: OpwConfig,
    /// platform_from_base.
    pub base: FrameSummary,
    /// flange_from_tool.
    pub tool: FrameSummary,
    /// The joints the first tick starts near, deg.
    pub initial_joints_deg: [f64; 6],
    /// `[lower, upper]` per joint, deg.
    pub joint_limits_deg: [[f64; 2]; 6],
    /// Maximum joint speeds, deg/s.
    pub max_joint_velocity_deg_s: [f64; 6],
    /// Maximum joint accelerations, deg/s², or null.
    pub max_joint_acceleration_deg_s2: Option<[f64; 6]>,
    /// `config`, or the datasheet the limits were taken from.
    pub limits_source: String,
    /// Singularity threshold on the wrist bend, deg.
    pub singularity_threshold_deg: f64,
    /// Whether the plan is to be slowed down automatically on a rate violation.
    pub auto_slow: bool,
}

fn frame_summary(r: &Matrix3<f64>, t: &Vector3<f64>) -> FrameSummary {
    FrameSummary {
        position_mm: [t.x, t.y, t.z],
        matrix: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
    }
}

fn glam_quat(r: &Matrix3<f64>) -> DQuat {
    DQuat::from_mat3(&DMat3::from_cols(
        DVec3::new(r[(0, 0)], r[(1, 0)], r[(2, 0)]),
        DVec3::new(r[(0, 1)], r[(1, 1)], r[(2, 1)]),
        DVec3::new(r[(0, 2)], r[(1, 2)], r[(2, 2)]),
    ))
}

impl Robot {
    /// Builds the robot from its config, validating every key; a `robot.urdf` is read
    /// relative to the current directory (see [`Robot::from_config_in`]).
    ///
    /// # Errors
    /// [`RobotError::ModelSource`], [`RobotError::UnknownModel`], [`RobotError::InvalidKey`]
    /// (naming the key, e.g. `robot.max_joint_velocity_deg_s[2]`),
    /// [`RobotError::MissingKey`] (limits omitted for a preset without datasheet values) or
    /// [`RobotError::Urdf`].
    pub fn from_config(config: &RobotConfig) -> Result<Robot, RobotError> {
        Robot::from_config_in(config, std::path::Path::new("."))
    }

    /// [`Robot::from_config`] with `robot.urdf` relative to `base_dir` (the config file's
    /// folder).
    ///
    /// # Errors
    /// Those of [`Robot::from_config`].
    pub fn from_config_in(
        config: &RobotConfig,
        base_dir: &std::path::Path,
    ) -> Result<Robot, RobotError> {
        let resolved = config.resolve(base_dir)?;
        let geometry = Geometry::from_parameters_m(&resolved.parameters_m);
        let opw = OPWKinematics::new(resolved.parameters_m);
        let pb = &resolved.platform_from_base;
        // the OPW flange → the config's flange (a URDF's flange link) → the tool
        let ft = &(resolved.opw_flange_from_flange * resolved.flange_from_tool);
        let bp = pb.inverse();
        let tf = ft.inverse();
        Ok(Robot {
            auto_slow: config.auto_slow,
            opw,
            geometry,
            r_pb: *pb.rotation.matrix(),
            t_pb: pb.translation.vector,
            r_bp: *bp.rotation.matrix(),
            t_bp: bp.translation.vector,
            r_ft: *ft.rotation.matrix(),
            t_ft: ft.translation.vector,
            r_tf: *tf.rotation.matrix(),
            t_tf: tf.translation.vector,
            config: resolved,
        })
    }

    /// Preset name, or `custom`.
    pub fn model(&self) -> &str {
        &self.config.model
    }

    /// `auto_slow` from the config.
    pub fn auto_slow(&self) -> bool {
        self.auto_slow
    }

    /// platform_from_base, mm.
    pub fn platform_from_base(&self) -> Isometry3<f64> {
        let pb: &IsometryMatrix3<f64> = &self.config.platform_from_base;
        Isometry3::from_parts(
            pb.translation,
            UnitQuaternion::from_rotation_matrix(&pb.rotation),
        )
    }

    /// An upper bound on the tool point's distance from the base frame's origin at any
    /// joints, mm: the flange's (`Geometry::flange_reach_mm`) plus the tool's offset from
    /// the flange. A tool point farther from the base than this is out of reach, whatever
    /// the joints (a cheap test before planning; `scan/reach.rs`).
    pub(crate) fn reach_bound_mm(&self) -> f64 {
        self.geometry.flange_reach_mm() + self.t_ft.norm()
    }

    /// flange_from_tool, mm.
    pub fn flange_from_tool(&self) -> Isometry3<f64> {
        let ft: &IsometryMatrix3<f64> = &self.config.flange_from_tool;
        Isometry3::from_parts(
            ft.translation,
            UnitQuaternion::from_rotation_matrix(&ft.rotation),
        )
    }

    /// `[lower, upper]` per joint, rad.
    pub fn joint_limits_rad(&self) -> &[[f64; 2]; 6] {
        &self.config.limits_rad
    }

    /// Maximum joint speeds, rad/s.
    pub fn max_joint_velocity_rad_s(&self) -> &[f64; 6] {
        &self.config.max_velocity_rad_s
    }

    /// Maximum joint accelerations, rad/s², if configured.
    pub fn max_joint_acceleration_rad_s2(&self) -> Option<&[f64; 6]> {
        self.config.max_acceleration_rad_s2.as_ref()
    }

    /// Maximum joint speeds as given, deg/s (for messages: a subnormal limit is 0 in rad/s).
    pub fn max_joint_velocity_deg_s(&self) -> &[f64; 6] {
        &self.config.max_velocity_deg_s
    }

    /// Maximum joint accelerations as given, deg/s², if configured (as
    /// [`Robot::max_joint_velocity_deg_s`]).
    pub fn max_joint_acceleration_deg_s2(&self) -> Option<&[f64; 6]> {
        self.config.max_acceleration_deg_s2.as_ref()
    }

    /// The joints the first tick starts near, rad.
    pub fn initial_joints_rad(&self) -> &[f64; 6] {
        &self.config.initial_rad
    }

    /// Wrist-bend threshold of the singularity check, rad.
    pub fn singularity_threshold_rad(&self) -> f64 {
        self.config.singularity_threshold_rad
    }

    /// The configuration (shoulder, elbow, wrist branch) of joints `q` (rad).
    pub fn configuration(&self, q: &[f64; 6]) -> Configuration {
        self.geometry.configuration(q)
    }

    /// Forward kinematics to the tool: platform_from_tool for joints `q` (rad), as the tool
    /// point (mm, platform frame) and the tool orientation. This is what the paper's Fig. 16
    /// experiment measures.
    ///
    /// # Errors
    /// [`RobotError::Forward`] for non-finite joints (or joints so large that FK overflows).
    pub fn forward_tool(&self, q: &[f64; 6]) -> Result<(Vector3<f64>, Rotation3<f64>), RobotError> {
        let (p, r) = self
            .forward_tool_matrix(q)
            .ok_or_else(|| RobotError::Forward {
                joints_rad: *q,
                reason: "the pose is not finite".to_string(),
            })?;
        Ok((p, Rotation3::from_matrix_unchecked(r)))
    }

    fn forward_tool_matrix(&self, q: &[f64; 6]) -> Option<(Vector3<f64>, Matrix3<f64>)> {
        let pose = self.opw.try_forward(q).ok()?;
        let m = DMat3::from_quat(pose.rotation);
        let r_fl = Matrix3::new(
            m.x_axis.x, m.y_axis.x, m.z_axis.x, m.x_axis.y, m.y_axis.y, m.z_axis.y, m.x_axis.z,
            m.y_axis.z, m.z_axis.z,
        );
        let t = pose.translation * 1000.0;
        let p_fl = Vector3::new(t.x, t.y, t.z);
        let r = self.r_pb * r_fl * self.r_ft;
        let p = self.r_pb * (p_fl + r_fl * self.t_ft) + self.t_pb;
        Some((p, r))
    }

    /// FK round-trip error (position mm, rotation rad) of joints `q` against the tool pose.
    pub(crate) fn fk_error(
        &self,
        q: &[f64; 6],
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> Option<(f64, f64)> {
        let (p, r) = self.forward_tool_matrix(q)?;
        Some((
            (p - position_mm).norm(),
            crate::so3::angle_between(&Rotation3::from_matrix_unchecked(r), rotation),
        ))
    }

    /// base_from_flange (rotation, translation mm) for a tool pose in the platform frame.
    pub(crate) fn base_from_flange(
        &self,
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> (Matrix3<f64>, Vector3<f64>) {
        let r = rotation.matrix();
        let r_bf = self.r_bp * r * self.r_tf;
        let p_bf = self.r_bp * (position_mm + r * self.t_tf) + self.t_bp;
        (r_bf, p_bf)
    }

    fn rs_pose(r_bf: &Matrix3<f64>, p_bf: &Vector3<f64>) -> Option<Pose> {
        Pose::try_from_parts(
            DVec3::new(p_bf.x / 1000.0, p_bf.y / 1000.0, p_bf.z / 1000.0),
            glam_quat(r_bf),
        )
        .ok()
    }

    /// Every IK solution (rad, each joint wrapped to (−π, π]) for a tool pose in the platform
    /// frame, as rs-opw's `inverse` returns them; limits are not applied. Empty when out of
    /// reach or for a non-finite pose.
    pub fn solutions(
        &self,
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> Vec<[f64; 6]> {
        let (r_bf, p_bf) = self.base_from_flange(position_mm, rotation);
        match Self::rs_pose(&r_bf, &p_bf) {
            Some(pose) => self.opw.inverse(&pose),
            None => Vec::new(),
        }
    }

    /// Tick 0: every solution, each joint shifted by whole turns into its limits when
    /// possible, nearest `initial_joints` first among those within all limits.
    fn solve_initial(
        &self,
        r_bf: &Matrix3<f64>,
        p_bf: &Vector3<f64>,
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> Option<([f64; 6], Configuration, (f64, f64))> {
        let pose = Self::rs_pose(r_bf, p_bf)?;
        let initial = &self.config.initial_rad;
        let mut best: Option<(bool, f64, [f64; 6])> = None;
        for s in self.opw.inverse_continuing(&pose, initial) {
            let mut q = [0.0; 6];
            let mut within = true;
            for j in 0..6 {
                let (v, ok) = nearest_turn_within(s[j], initial[j], self.config.limits_rad[j]);
                q[j] = v;
                within &= ok;
            }
            let d: f64 = q.iter().zip(initial).map(|(a, b)| (a - b).abs()).sum();
            let better = match &best {
                None => true,
                Some((w, bd, _)) => (within && !w) || (within == *w && d < *bd),
            };
            if better {
                best = Some((within, d, q));
            }
        }
        let (_, _, q) = best?;
        let err = self.fk_error(&q, position_mm, rotation)?;
        Some((q, self.geometry.configuration(&q), err))
    }

    /// Later ticks when the fast path declined: rs-opw's `inverse_continuing`, nearest first.
    fn solve_continuing(
        &self,
        r_bf: &Matrix3<f64>,
        p_bf: &Vector3<f64>,
        prev: &[f64; 6],
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> Option<([f64; 6], Configuration, (f64, f64))> {
        let pose = Self::rs_pose(r_bf, p_bf)?;
        let q = *self.opw.inverse_continuing(&pose, prev).first()?;
        let err = self.fk_error(&q, position_mm, rotation)?;
        Some((q, self.geometry.configuration(&q), err))
    }

    /// A follower for a plan at controller period `period_s` (s).
    ///
    /// # Errors
    /// [`RobotError::InvalidPeriod`] unless `period_s` is finite and > 0.
    pub fn follower(&self, period_s: f64) -> Result<JointFollower<'_>, RobotError> {
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(RobotError::InvalidPeriod { period_s });
        }
        Ok(JointFollower::new(self, period_s))
    }

    /// The robot as used: model, OPW parameters (mm, deg), frames, limits.
    pub fn params_summary(&self) -> RobotSummary {
        let c = &self.config;
        let ft = &c.flange_from_tool;
        RobotSummary {
            model: c.model.clone(),
            urdf: c.urdf.clone(),
            opw: c.opw,
            base: frame_summary(&self.r_pb, &self.t_pb),
            tool: frame_summary(ft.rotation.matrix(), &ft.translation.vector),
            initial_joints_deg: c.initial_rad.map(f64::to_degrees),
            joint_limits_deg: c
                .limits_rad
                .map(|[lo, hi]| [lo.to_degrees(), hi.to_degrees()]),
            max_joint_velocity_deg_s: c.max_velocity_rad_s.map(f64::to_degrees),
            max_joint_acceleration_deg_s2: c
                .max_acceleration_rad_s2
                .map(|a| a.map(f64::to_degrees)),
            limits_source: match &c.limits_source {
                LimitsSource::Config => "config".to_string(),
                LimitsSource::Datasheet(s) => s.to_string(),
                LimitsSource::Urdf(file) => format!("URDF {file}"),
            },
            singularity_threshold_deg: c.singularity_threshold_rad.to_degrees(),
            auto_slow: self.auto_slow,
        }
    }
}

/// `value + 2πn` for the integer n that puts it within `[lo, hi]` nearest `reference`; when no
/// turn fits, the turn nearest `reference` and `false`.
fn nearest_turn_within(value: f64, reference: f64, [lo, hi]: [f64; 2]) -> (f64, bool) {
    let near = reference + wrap(value - reference);
    if (lo..=hi).contains(&near) {
        return (near, true);
    }
    // Candidates: the first turns at or above lo and at or below hi.
    let up = near + TAU * ((lo - near) / TAU).ceil();
    let down = near - TAU * ((near - hi) / TAU).ceil();
    let mut best: Option<f64> = None;
    for c in [up, down] {
        if (lo..=hi).contains(&c)
            && best.is_none_or(|b| (c - reference).abs() < (b - reference).abs())
        {
            best = Some(c);
        }
    }
    match best {
        Some(c) => (c, true),
        None => (near, false),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn nearest_turn_within_limits() {
        let lim = [(-400.0f64).to_radians(), 400.0f64.to_radians()];
        // 45° near a reference of 400°: 405° is nearer but outside, so 45° it is.
        let (v, ok) = nearest_turn_within(45f64.to_radians(), 400f64.to_radians(), lim);
        assert!(ok);
        assert!((v.to_degrees() - 45.0).abs() < 1e-9);
        // -170° with reference 170° and limits [0°, 360°]: 190°.
        let (v, ok) =
            nearest_turn_within((-170f64).to_radians(), 170f64.to_radians(), [0.0, 2.0 * PI]);
        assert!(ok);
        assert!((v.to_degrees() - 190.0).abs() < 1e-9);
        // A value no turn brings into [10°, 20°].
        let (_, ok) = nearest_turn_within(0.0, 0.0, [10f64.to_radians(), 20f64.to_radians()]);
        assert!(!ok);
    }
}

#[cfg(test)]
mod examples {
    #[test]
    fn the_demo_scan_starts_far_from_the_wrist_singularity() -> Result<(), crate::robot::RobotError>
    {
        use crate::robot::{demo_robot_config, Robot};
        use nalgebra::{Matrix3, Rotation3, Vector3};

        let robot = Robot::from_config(&demo_robot_config())?;
        let mut follower = robot.follower(0.001)?;
        // The demo scan's first pose: x = -484.15 mm on z = 5e-4 x², the paper's A_0 (eq. 31).
        let p = Vector3::new(-484.15, 0.0, 5e-4 * 484.15 * 484.15);
        let a0 = Matrix3::new(
            -0.9407, 0.2361, 0.2434, 0.2434, 0.9699, 0.0, -0.2361, 0.0593, -0.9699,
        );
        let r = Rotation3::from_matrix(&a0); // nearest rotation to the 4-digit matrix
        let sample = follower.step(0, 0.0, &p, &r)?;
        assert!((sample.q[4].to_degrees() - 82.0).abs() < 1.0); // J5 bent ~82°, far from 0
        let checks = follower.finish();
        assert!(checks.reachable && checks.first_violation.is_none());
        assert!(checks.fk_max_position_error_mm < 1e-6);
        Ok(())
    }
}
