//! A run in memory made ready to stream, without a folder: a [`Plan`]'s or a [`Scan`]'s ticks
//! and limits taken as the folder it would write holds them (`Setpoints::of_folder` and
//! `RunLimits::of_folder` give the same values: the tables' text is the shortest that reads
//! back to the same f64, `tests/stream_session.rs` compares them), refused when its verdict is
//! FAIL or it has no robot.

use crate::io::verdict::VerdictKind;
use crate::planner::Plan;
use crate::scan::Scan;
use crate::tick::Phase;

use super::ramp::{Rates, RunLimits};
use super::setpoints::{chord_mm, Setpoint, Setpoints, SetpointsError};

/// What a plan or a scan in memory is called in a refusal.
const IN_MEMORY: &str = "<in memory>";

/// A robot's joint limits as the folder's `summary.json` states them (deg/s, deg/s²).
fn joint_rates(robot: &crate::robot::Robot) -> [Rates; 6] {
    let v = robot.max_joint_velocity_deg_s();
    let a = robot.max_joint_acceleration_deg_s2();
    std::array::from_fn(|j| Rates {
        velocity: Some(v[j]),
        acceleration: a.map(|a| a[j]),
        jerk: None,
    })
}

/// A robot's joint position limits, deg, as `summary.json` states them.
fn joint_limits_deg(robot: &crate::robot::Robot) -> [[f64; 2]; 6] {
    robot.params_summary().joint_limits_deg
}

fn path_rates(limits: &crate::profile::Limits) -> Rates {
    Rates {
        velocity: Some(limits.max_velocity_mm_s),
        acceleration: Some(limits.max_acceleration_mm_s2),
        jerk: limits.max_jerk_mm_s3,
    }
}

/// The setpoints and limits of `plan`.
///
/// # Errors
/// [`SetpointsError`]: its verdict is FAIL, or it has no robot.
pub fn of_plan(plan: &Plan) -> Result<(Setpoints, RunLimits), SetpointsError> {
    let verdict = &plan.summary().verdict;
    if verdict.kind == VerdictKind::Fail {
        return Err(SetpointsError::Failed {
            folder: IN_MEMORY.to_string(),
            verdict: verdict.clone(),
        });
    }
    let Some(robot) = &plan.setup().robot else {
        return Err(SetpointsError::NoJoints {
            folder: IN_MEMORY.to_string(),
            why: "a plan without a robot has no joints",
        });
    };
    let mut ticks = Vec::with_capacity(plan.len());
    let mut path_mm = Vec::with_capacity(plan.len());
    for t in plan.ticks() {
        let q = t.joints_rad.unwrap_or([f64::NAN; 6]);
        ticks.push(Setpoint {
            joints_deg: q.map(f64::to_degrees),
            track_mm: None,
            rotary_deg: None,
        });
        path_mm.push(t.s_mm);
    }
    let n = ticks.len();
    let path = path_rates(&plan.setup().limits);
    Ok((
        Setpoints {
            period_s: plan.setup().limits.period_s,
            ticks,
            path_mm,
            on_line: vec![true; n],
        },
        RunLimits {
            joints: joint_rates(robot),
            path_line: path,
            path_other: path,
            joint_limits_deg: joint_limits_deg(robot),
            model: Some(robot.model().to_string()),
            ..RunLimits::unlimited()
        },
    ))
}

/// The setpoints and limits of `scan`.
///
/// # Errors
/// [`SetpointsError`]: its verdict is FAIL, or it has no robot.
pub fn of_scan(scan: &Scan) -> Result<(Setpoints, RunLimits), SetpointsError> {
    let verdict = &scan.summary().verdict;
    if verdict.kind == VerdictKind::Fail {
        return Err(SetpointsError::Failed {
            folder: IN_MEMORY.to_string(),
            verdict: verdict.clone(),
        });
    }
    let setup = scan.setup();
    let Some(robot) = &setup.robot else {
        return Err(SetpointsError::NoJoints {
            folder: IN_MEMORY.to_string(),
            why: "a scan without [robot] has no joints",
        });
    };
    let mut ticks = Vec::with_capacity(scan.len());
    let mut path_mm: Vec<f64> = Vec::with_capacity(scan.len());
    let mut on_line = Vec::with_capacity(scan.len());
    let mut last: Option<[f64; 3]> = None;
    for t in scan.ticks() {
        let q = t.joints_rad.unwrap_or([f64::NAN; 6]);
        ticks.push(Setpoint {
            joints_deg: q.map(f64::to_degrees),
            track_mm: Some(t.track_mm),
            rotary_deg: Some(t.rotary_deg),
        });
        let p = t.position_mm;
        let step = last.map_or(0.0, |l| chord_mm(l, p));
        path_mm.push(path_mm.last().copied().unwrap_or(0.0) + step);
        last = Some(p);
        on_line.push(t.phase == Phase::Scan);
    }
    let track = setup.track.as_ref().map_or(Rates::default(), |t| Rates {
        velocity: Some(t.max_velocity_mm_s),
        acceleration: t.max_acceleration_mm_s2,
        jerk: None,
    });
    let rotary = setup.rotary.as_ref().map_or(Rates::default(), |r| Rates {
        velocity: Some(r.max_velocity_deg_s),
        acceleration: r.max_acceleration_deg_s2,
        jerk: None,
    });
    Ok((
        Setpoints {
            period_s: setup.limits.period_s,
            ticks,
            path_mm,
            on_line,
        },
        RunLimits {
            joints: joint_rates(robot),
            track,
            rotary,
            path_line: path_rates(&setup.limits),
            path_other: path_rates(&setup.transit_limits),
            has_track: setup.track.is_some(),
            has_rotary: setup.rotary.is_some(),
            joint_limits_deg: joint_limits_deg(robot),
            model: Some(robot.model().to_string()),
        },
    ))
}
