//! The streaming joint follower: one IK solve and one set of checks per controller tick, with
//! O(1) memory so plans of any length need no per-tick storage.

use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

use super::ik::Configuration;
use super::{Robot, RobotError};

/// Largest FK round-trip position error accepted, mm: IK then FK reproduces the tool point to
/// roundoff (~1e-13 mm on a 1 m arm); 1e-6 mm leaves seven orders of margin and still catches a
/// wrong branch or a unit slip.
pub const FK_POSITION_TOLERANCE_MM: f64 = 1e-6;

/// Largest FK round-trip rotation error accepted, rad (roundoff is ~1e-15 rad away from the
/// wrist pole, where J4/J6 errors grow like ε/|sin q5|).
pub const FK_ROTATION_TOLERANCE_RAD: f64 = 1e-9;

/// How many singular tick ranges [`RobotChecks::singular_ranges`] keeps; later ones are
/// counted in `singular_ticks` only.
pub const MAX_SINGULAR_RANGES: usize = 32;

/// Joints of one tick.
///
/// `qd` and `qdd` are backward differences: qd_k = (q_k − q_{k−1})/T and
/// qdd_k = (qd_k − qd_{k−1})/T, both 0 at k = 0. The arm is taken at rest before the plan, so
/// qd_0 = 0 and qdd_1 = qd_1/T.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointSample {
    /// Joint angles, rad (multi-turn: continued from the previous tick, not wrapped).
    pub q: [f64; 6],
    /// Joint speeds, rad/s.
    pub qd: [f64; 6],
    /// Joint accelerations, rad/s².
    pub qdd: [f64; 6],
}

impl JointSample {
    /// Joint `j`'s rates against `robot`'s limits (1 = at the limit): |q̇_j|/q̇_max,j and, when
    /// the robot has acceleration limits, |q̈_j|/q̈_max,j.
    pub fn ratios(&self, robot: &Robot, j: usize) -> (f64, Option<f64>) {
        let speed = self.qd[j].abs() / robot.max_joint_velocity_rad_s()[j];
        let acceleration = robot
            .max_joint_acceleration_rad_s2()
            .map(|a| self.qdd[j].abs() / a[j]);
        (speed, acceleration)
    }
}

/// The factor (≤ 1) on the path speed that brings joint rates of ratio `speed_ratio` and
/// `acceleration_ratio` to their limits (1 = at the limit): a uniform time scaling by 1/σ
/// scales the joint speeds by σ and their accelerations by σ², so
/// σ = min(1, 1/speed_ratio, 1/√acceleration_ratio). 1 when both ratios are within 1.
pub fn joint_speed_scale(speed_ratio: f64, acceleration_ratio: Option<f64>) -> f64 {
    let mut scale: f64 = 1.0;
    if speed_ratio > 1.0 {
        scale = scale.min(1.0 / speed_ratio);
    }
    if let Some(a) = acceleration_ratio {
        if a > 1.0 {
            scale = scale.min(1.0 / a.sqrt());
        }
    }
    scale
}

/// The backward differences of joint angles fed tick by tick at period T (s), as
/// [`JointSample`] defines them: q̇_k = (q_k − q_{k−1})/T, q̈_k = (q̇_k − q̇_{k−1})/T, both 0
/// at the first tick (the arm at rest before it). The follower's own, and a scan's dry run
/// from the joints of its ticks.
#[derive(Debug, Clone)]
pub struct JointDifferences {
    period_s: f64,
    /// q and q̇ of the previous tick.
    prev: Option<([f64; 6], [f64; 6])>,
}

impl JointDifferences {
    /// No tick yet, at period `period_s` (s).
    pub fn new(period_s: f64) -> JointDifferences {
        JointDifferences {
            period_s,
            prev: None,
        }
    }

    /// The next tick's joints `q` (rad) with their speeds and accelerations.
    pub fn push(&mut self, q: [f64; 6]) -> JointSample {
        let t = self.period_s;
        let (qd, qdd) = match self.prev {
            None => ([0.0; 6], [0.0; 6]),
            Some((q_prev, qd_prev)) => {
                let qd: [f64; 6] = std::array::from_fn(|j| (q[j] - q_prev[j]) / t);
                (qd, std::array::from_fn(|j| (qd[j] - qd_prev[j]) / t))
            }
        };
        self.prev = Some((q, qd));
        JointSample { q, qd, qdd }
    }
}

/// Which limit a [`Violation`] exceeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Joint position outside `joint_limits_deg`.
    Position,
    /// |qd| above `max_joint_velocity_deg_s`.
    Velocity,
    /// |qdd| above `max_joint_acceleration_deg_s2`.
    Acceleration,
}

/// The first joint limit exceeded along a plan.
///
/// Values are in the config's units: deg, deg/s or deg/s² (`unit`). For a position, `limit` is
/// the bound crossed (lower or upper); for a rate, the positive maximum and `value` is signed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Violation {
    /// Tick index.
    pub tick: u64,
    /// Time of the tick, s.
    pub t_s: f64,
    /// Joint number, 1-based.
    pub joint: usize,
    /// Which limit.
    pub kind: LimitKind,
    /// The joint's value.
    pub value: f64,
    /// The limit exceeded.
    pub limit: f64,
    /// By how much (> 0), same unit.
    pub excess: f64,
    /// `deg`, `deg/s` or `deg/s^2`.
    pub unit: &'static str,
}

/// What a plan did on the robot: the `robot` checks of summary.json.
///
/// Ratios are max over ticks and joints of |qd|/limit and |qdd|/limit (1 = at the limit).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotChecks {
    /// Ticks solved.
    pub ticks: u64,
    /// False once a tick was out of reach (the follower then stops being fed).
    pub reachable: bool,
    /// The tick that was out of reach, if any.
    pub unreachable_tick: Option<u64>,
    /// max |qd_j| / max_joint_velocity_j.
    pub max_joint_speed_ratio: f64,
    /// Joint (1-based) and tick of that maximum; null when nothing moved.
    pub max_joint_speed_joint: Option<usize>,
    /// Tick of the speed maximum.
    pub max_joint_speed_tick: Option<u64>,
    /// max |qdd_j| / max_joint_acceleration_j; null when no acceleration limits are configured.
    pub max_joint_acceleration_ratio: Option<f64>,
    /// The factor (≤ 1) by which the plan's speed should be scaled so every joint speed and
    /// acceleration limit holds: min(1, 1/speed_ratio, 1/√accel_ratio). Joint speeds scale
    /// linearly with a uniform time scaling of the plan and accelerations quadratically (scale
    /// the profile's v by s and a by s²). Position limits cannot be fixed by slowing down.
    pub speed_scale: f64,
    /// The first limit exceeded (tick order, then position / velocity / acceleration, then joint).
    pub first_violation: Option<Violation>,
    /// Ticks with at least one limit exceeded.
    pub violation_ticks: u64,
    /// Ticks whose configuration differs from the previous tick's (see [`Configuration`]; an
    /// indicator exactly on its boundary keeps the side it was last seen on).
    pub branch_changes: u64,
    /// The first such tick.
    pub first_branch_change_tick: Option<u64>,
    /// Configuration of the first tick.
    pub initial_configuration: Option<Configuration>,
    /// Smallest wrist bend min(|q5|, 180° − |q5|) over the plan, deg (model angle); null with
    /// no ticks.
    pub min_abs_q5_deg: Option<f64>,
    /// Tick of that minimum.
    pub min_abs_q5_tick: Option<u64>,
    /// The threshold used, deg.
    pub singularity_threshold_deg: f64,
    /// Ticks with wrist bend below the threshold.
    pub singular_ticks: u64,
    /// Inclusive `[first, last]` tick ranges below the threshold (the first
    /// 32, `MAX_SINGULAR_RANGES`).
    pub singular_ranges: Vec<[u64; 2]>,
    /// True when more ranges existed than were kept.
    pub singular_ranges_truncated: bool,
    /// Largest |p_FK − p| of the tool point, mm, FK by rs-opw from the chosen joints.
    pub fk_max_position_error_mm: f64,
    /// Largest rotation angle of R_FKᵀR, rad.
    pub fk_max_rotation_error_rad: f64,
    /// Both maxima within [`FK_POSITION_TOLERANCE_MM`] and [`FK_ROTATION_TOLERANCE_RAD`].
    pub fk_within_tolerance: bool,
    /// Ticks the fast closed-form path declined (near a singularity or the edge of reach) and
    /// rs-opw's `inverse_continuing` solved instead; tick 0 always uses rs-opw and is not counted.
    pub ik_fallback_ticks: u64,
}

impl RobotChecks {
    /// The checks before any tick: nothing solved, nothing violated, every limit at rest
    /// (speed scale 1, FK within tolerance), with the singularity threshold in deg.
    pub(crate) fn empty(singularity_threshold_deg: f64) -> RobotChecks {
        RobotChecks {
            ticks: 0,
            reachable: true,
            unreachable_tick: None,
            max_joint_speed_ratio: 0.0,
            max_joint_speed_joint: None,
            max_joint_speed_tick: None,
            max_joint_acceleration_ratio: None,
            speed_scale: 1.0,
            first_violation: None,
            violation_ticks: 0,
            branch_changes: 0,
            first_branch_change_tick: None,
            initial_configuration: None,
            min_abs_q5_deg: None,
            min_abs_q5_tick: None,
            singularity_threshold_deg,
            singular_ticks: 0,
            singular_ranges: Vec::new(),
            singular_ranges_truncated: false,
            fk_max_position_error_mm: 0.0,
            fk_max_rotation_error_rad: 0.0,
            fk_within_tolerance: true,
            ik_fallback_ticks: 0,
        }
    }
}

/// Follows a plan tick by tick; see [`Robot::follower`].
///
/// Feed every tick in order with [`step`](Self::step), then call [`finish`](Self::finish).
/// After an error the follower keeps the state of the last good tick; stop feeding it and
/// call `finish` (an unreachable tick is reported there as `reachable: false`).
#[derive(Debug, Clone)]
pub struct JointFollower<'a> {
    robot: &'a Robot,
    period_s: f64,
    next_tick: u64,
    prev_q: [f64; 6],
    differences: JointDifferences,
    prev_config: Option<Configuration>,
    checks: RobotChecks,
    max_accel_ratio: f64,
    in_singular_range: bool,
}

impl<'a> JointFollower<'a> {
    pub(crate) fn new(robot: &'a Robot, period_s: f64) -> Self {
        JointFollower {
            robot,
            period_s,
            next_tick: 0,
            prev_q: [0.0; 6],
            differences: JointDifferences::new(period_s),
            prev_config: None,
            checks: RobotChecks::empty(robot.singularity_threshold_rad().to_degrees()),
            max_accel_ratio: 0.0,
            in_singular_range: false,
        }
    }

    /// The controller period, s.
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Solves tick `k` (time `t_s`, s) for the tool pose `platform_from_tool` given by
    /// `position_mm` and `rotation`, checks it, and returns its joints.
    ///
    /// Tick 0 takes the IK solution nearest `initial_joints_deg` (each joint shifted by whole
    /// turns to lie within its limits if it can, then the smallest L1 distance; solutions with
    /// every joint within limits first). Each later tick takes the solution nearest the
    /// previous joints, every joint within π of its previous value (so multi-turn joints
    /// continue rather than wrap).
    ///
    /// # Errors
    /// [`RobotError::TickOutOfOrder`] unless `k` is the next tick (0, 1, 2, ...);
    /// [`RobotError::NonFinitePose`] for a NaN/infinite input; [`RobotError::Unreachable`] when
    /// no solution exists. Exceeded limits are not errors: they are recorded for
    /// [`finish`](Self::finish).
    pub fn step(
        &mut self,
        k: u64,
        t_s: f64,
        position_mm: &Vector3<f64>,
        rotation: &Rotation3<f64>,
    ) -> Result<JointSample, RobotError> {
        if k != self.next_tick {
            return Err(RobotError::TickOutOfOrder {
                tick: k,
                expected: self.next_tick,
            });
        }
        let finite = position_mm.iter().all(|v| v.is_finite())
            && rotation.matrix().iter().all(|v| v.is_finite());
        if !finite {
            return Err(RobotError::NonFinitePose { tick: k, t_s });
        }
        let robot = self.robot;
        let (r_bf, p_bf) = robot.base_from_flange(position_mm, rotation);

        let solved = if k == 0 {
            robot.solve_initial(&r_bf, &p_bf, position_mm, rotation)
        } else {
            let fast = robot
                .geometry
                .solve_near(&r_bf, &p_bf, &self.prev_q)
                .and_then(|s| {
                    let err = robot.fk_error(&s.q, position_mm, rotation)?;
                    let ok =
                        err.0 <= FK_POSITION_TOLERANCE_MM && err.1 <= FK_ROTATION_TOLERANCE_RAD;
                    ok.then_some((s.q, s.config, err))
                });
            match fast {
                Some(found) => Some(found),
                None => {
                    self.checks.ik_fallback_ticks += 1;
                    robot.solve_continuing(&r_bf, &p_bf, &self.prev_q, position_mm, rotation)
                }
            }
        };
        let Some((q, config, (pos_err, rot_err))) = solved else {
            self.checks.reachable = false;
            self.checks.unreachable_tick = Some(k);
            return Err(RobotError::Unreachable {
                tick: k,
                t_s,
                position_mm: [position_mm.x, position_mm.y, position_mm.z],
                model: robot.model().to_string(),
                detail: robot.geometry.reach_detail(&r_bf, &p_bf),
            });
        };

        // Differences (0 at k = 0, the first tick fed: the arm is at rest before the plan).
        let sample = self.differences.push(q);
        self.record(
            k,
            t_s,
            &q,
            &sample.qd,
            &sample.qdd,
            config,
            pos_err,
            rot_err,
        );

        self.prev_q = q;
        self.prev_config = Some(match self.prev_config {
            Some(prev) => config.or_earlier(&prev),
            None => config,
        });
        self.next_tick = k + 1;
        Ok(sample)
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        k: u64,
        t_s: f64,
        q: &[f64; 6],
        qd: &[f64; 6],
        qdd: &[f64; 6],
        config: Configuration,
        pos_err: f64,
        rot_err: f64,
    ) {
        let robot = self.robot;
        let c = &mut self.checks;
        c.ticks += 1;

        // Limits: position, then velocity, then acceleration, each joint in order.
        let mut violated: Option<Violation> = None;
        let mut note = |v: Violation| {
            if violated.is_none() {
                violated = Some(v);
            }
        };
        let limits = robot.joint_limits_rad();
        for j in 0..6 {
            let [lo, hi] = limits[j];
            if q[j] < lo || q[j] > hi {
                let bound = if q[j] < lo { lo } else { hi };
                note(Violation {
                    tick: k,
                    t_s,
                    joint: j + 1,
                    kind: LimitKind::Position,
                    value: q[j].to_degrees(),
                    limit: bound.to_degrees(),
                    excess: (q[j] - bound).abs().to_degrees(),
                    unit: "deg",
                });
            }
        }
        let vmax = robot.max_joint_velocity_rad_s();
        for j in 0..6 {
            let ratio = qd[j].abs() / vmax[j];
            if ratio > c.max_joint_speed_ratio {
                c.max_joint_speed_ratio = ratio;
                c.max_joint_speed_joint = Some(j + 1);
                c.max_joint_speed_tick = Some(k);
            }
            if ratio > 1.0 {
                note(Violation {
                    tick: k,
                    t_s,
                    joint: j + 1,
                    kind: LimitKind::Velocity,
                    value: qd[j].to_degrees(),
                    limit: robot.max_joint_velocity_deg_s()[j],
                    excess: (qd[j].abs() - vmax[j]).to_degrees(),
                    unit: "deg/s",
                });
            }
        }
        if let Some(amax) = robot.max_joint_acceleration_rad_s2() {
            for j in 0..6 {
                let ratio = qdd[j].abs() / amax[j];
                self.max_accel_ratio = self.max_accel_ratio.max(ratio);
                if ratio > 1.0 {
                    note(Violation {
                        tick: k,
                        t_s,
                        joint: j + 1,
                        kind: LimitKind::Acceleration,
                        value: qdd[j].to_degrees(),
                        limit: robot
                            .max_joint_acceleration_deg_s2()
                            .map_or(amax[j].to_degrees(), |a| a[j]),
                        excess: (qdd[j].abs() - amax[j]).to_degrees(),
                        unit: "deg/s^2",
                    });
                }
            }
        }
        if let Some(v) = violated {
            c.violation_ticks += 1;
            if c.first_violation.is_none() {
                c.first_violation = Some(v);
            }
        }

        // Branch.
        match self.prev_config {
            None => c.initial_configuration = Some(config),
            Some(prev) => {
                if config.differs_from(&prev) {
                    c.branch_changes += 1;
                    c.first_branch_change_tick.get_or_insert(k);
                }
            }
        }

        // Wrist singularity.
        let bend = robot.geometry.wrist_bend(q[4]);
        let bend_deg = bend.to_degrees();
        if c.min_abs_q5_deg.is_none_or(|m| bend_deg < m) {
            c.min_abs_q5_deg = Some(bend_deg);
            c.min_abs_q5_tick = Some(k);
        }
        if bend < robot.singularity_threshold_rad() {
            c.singular_ticks += 1;
            if self.in_singular_range {
                if let Some(last) = c.singular_ranges.last_mut() {
                    if last[1] + 1 == k {
                        last[1] = k;
                    }
                }
            } else if c.singular_ranges.len() < MAX_SINGULAR_RANGES {
                c.singular_ranges.push([k, k]);
            } else {
                c.singular_ranges_truncated = true;
            }
            self.in_singular_range = true;
        } else {
            self.in_singular_range = false;
        }

        // FK round trip.
        c.fk_max_position_error_mm = c.fk_max_position_error_mm.max(pos_err);
        c.fk_max_rotation_error_rad = c.fk_max_rotation_error_rad.max(rot_err);
    }

    /// The checks so far, without ending the follower (for progress reports).
    pub fn checks(&self) -> RobotChecks {
        let mut c = self.checks.clone();
        if self.robot.max_joint_acceleration_rad_s2().is_some() {
            c.max_joint_acceleration_ratio = Some(self.max_accel_ratio);
        }
        c.speed_scale = joint_speed_scale(c.max_joint_speed_ratio, c.max_joint_acceleration_ratio);
        c.fk_within_tolerance = c.fk_max_position_error_mm <= FK_POSITION_TOLERANCE_MM
            && c.fk_max_rotation_error_rad <= FK_ROTATION_TOLERANCE_RAD;
        c
    }

    /// Ends the plan and returns its checks.
    pub fn finish(self) -> RobotChecks {
        self.checks()
    }
}
