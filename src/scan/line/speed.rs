//! A line's speed plan ([`plan_line`]): the quantised trapezoid, slowed down until every tick
//! keeps the angular speed limit — over the whole line, or only where it turns too fast
//! (`motion.slowdown = "local"`, [`super::slowdown`]).

use crate::io::config::SlowdownKind;
use crate::planner::scaled;
use crate::profile::{Limits, Profile};
use crate::scan::axes::linked::LinkedAxes;

use super::geometry::LineGeometry;
use super::orientation_step::{Judgement, StepTest, STEP_SPEED_CUT};
use super::plan::{LineError, LinePlan, LineSlowing};
use super::probe_table::ProbeTable;

/// Rounds of replanning allowed to bring the angular speed within its limit.
const MAX_SLOWDOWN_ROUNDS: usize = 32;

/// The most a round may cut the speed (a fraction of the last round's): a line needing a
/// larger cut takes several rounds, so a step is found after at most 16 times the line's
/// full-speed ticks, not after the 680-fold cut its first measurement asked for.
pub(super) const MAX_CUT_PER_ROUND: f64 = 1.0 / 16.0;

/// Largest angular speed (rad/s) over the ticks of `profile`, the arc length where it occurs,
/// and the largest step error (mm): the local rule's dry run, without its caps.
fn measure(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    profile: &Profile,
    linked: Option<&LinkedAxes>,
) -> Result<(f64, f64, f64), LineError> {
    let m = super::slowdown::dry_run(
        line,
        table,
        profile,
        f64::INFINITY,
        None,
        false,
        0.0,
        linked,
    )?;
    Ok((m.max_w, m.at_mm, m.max_step_error_mm))
}

/// Plans the line's profile under `limits`; when a tick would turn the tool faster than
/// `max_angular_rad_s`, scales the speed limit by ω_max/ω (the acceleration limit by its
/// square: the same path in a uniformly slower time) and replans until every tick is within
/// the limit. ω is measured on the ticks; the scale is taken relative to the quantised speed
/// v' actually planned, times ω_max/ω less 1e-6, so each round lowers v' and adds at least one
/// tick (a tick's rotation is proportional to the speed to first order: one round usually
/// suffices).
///
/// With `slowdown` = [`SlowdownKind::Local`] the line is slowed only where it turns too fast
/// instead (`line_slowdown.rs`). With a jerk limit the local profile's plateaus are not
/// time-optimal (a slow stretch is crossed at its lowest cap, `profile/local_scurve.rs`): where
/// the whole-line rule gives the shorter line, and the robot asked for no caps, that is taken.
pub fn plan_line(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    slowdown: SlowdownKind,
    robot: &LineSlowing,
    linked: Option<&LinkedAxes>,
) -> Result<LinePlan, LineError> {
    // the robot's scale first (robot.auto_slow: whole-line, or the local rule's last resort);
    // the angular check then runs on the slower line. scaled(·, 1) is exact
    let limits = &scaled(limits, robot.scale);
    if slowdown == SlowdownKind::Local {
        let local = super::slowdown::plan_line_local(
            line,
            table,
            limits,
            max_angular_rad_s,
            &robot.cuts,
            MAX_CUT_PER_ROUND,
            STEP_SPEED_CUT,
            linked,
        )?;
        let slowed = matches!(local.profile.shape, crate::profile::Shape::Local(_));
        if limits.max_jerk_mm_s3.is_some() && slowed && robot.cuts.is_empty() {
            if let Ok(whole) =
                plan_line_whole(line, table, limits, max_angular_rad_s, robot, linked)
            {
                if whole.profile.n() < local.profile.n() {
                    return Ok(whole);
                }
            }
        }
        return Ok(local);
    }
    plan_line_whole(line, table, limits, max_angular_rad_s, robot, linked)
}

/// [`plan_line`] with `slowdown = "whole-line"`, under `limits` already scaled by the robot's
/// factor (`robot.scale`, which the reported `speed_scale` includes).
fn plan_line_whole(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    robot: &LineSlowing,
    linked: Option<&LinkedAxes>,
) -> Result<LinePlan, LineError> {
    let length = table.length_mm();
    let full = Profile::new(length, limits)?;
    let (w_full, at_full, err_full) = measure(line, table, &full, linked)?;
    let full_speed_mm_s = full.velocity_mm_s;
    let mut plan = LinePlan {
        profile: full,
        speed_scale: robot.scale,
        full_speed_angular_rad_s: w_full,
        full_speed_angular_at_mm: at_full,
        angular_rad_s: w_full,
        max_step_error_mm: err_full,
    };
    let mut w = w_full;
    let mut scale = 1.0;
    // the step test's reference round keeps its planned speed (the same on every tick of the
    // plateau, where ω is largest)
    let mut step = StepTest::new(STEP_SPEED_CUT, w_full, full_speed_mm_s);
    if w <= max_angular_rad_s {
        return Ok(plan);
    }
    for _ in 0..MAX_SLOWDOWN_ROUNDS {
        // relative to the speed actually planned (the quantised v' ≤ v), so that each round
        // lowers v' and adds at least one tick
        scale = plan.profile.velocity_mm_s / limits.max_velocity_mm_s
            * (max_angular_rad_s / w).max(MAX_CUT_PER_ROUND)
            * (1.0 - 1e-6);
        let profile = Profile::new(length, &scaled(limits, scale))?;
        let (w_new, at, err) = measure(line, table, &profile, linked)?;
        let f = profile.velocity_mm_s / step.reference();
        if let Judgement::Step { from_rad_s } =
            step.judge(f, w_new, max_angular_rad_s, || profile.velocity_mm_s)
        {
            return Err(LineError::OrientationStep {
                at_mm: at,
                scale: profile.velocity_mm_s / full_speed_mm_s,
                from_deg_s: from_rad_s.to_degrees(),
                to_deg_s: w_new.to_degrees(),
                limit_deg_s: max_angular_rad_s.to_degrees(),
            });
        }
        w = w_new;
        plan.profile = profile;
        plan.speed_scale = scale * robot.scale;
        plan.angular_rad_s = w_new;
        plan.max_step_error_mm = err;
        if w <= max_angular_rad_s {
            return Ok(plan);
        }
    }
    Err(LineError::SlowdownFailed {
        rounds: MAX_SLOWDOWN_ROUNDS,
        limit_deg_s: max_angular_rad_s.to_degrees(),
        scale,
    })
}
