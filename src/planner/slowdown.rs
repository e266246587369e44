//! Slowing a motion down: the speed scaling shared by plans and scan lines (joint speed ∝ path
//! speed, joint acceleration ∝ its square), and auto_slow's search for the speed at which the
//! robot keeps every joint limit.

use crate::plan::Interpolator;
use crate::profile::{Limits, Profile};
use crate::robot::LimitKind;

use super::setup::PlanSetup;
use super::ticks::Stepper;
use super::verdict::{limit_error, Judged, LimitError};
use super::PlanError;

/// Rounds of [`find_speed_scale`] before it gives up.
pub const AUTO_SLOW_ROUNDS: usize = 32;

/// `limits` with the speed scaled by `scale`, the acceleration by `scale²` and the jerk by
/// `scale³` (a uniform time scaling of the motion by 1/scale); the period is unchanged.
pub fn scaled(limits: &Limits, scale: f64) -> Limits {
    Limits {
        period_s: limits.period_s,
        max_velocity_mm_s: limits.max_velocity_mm_s * scale,
        max_acceleration_mm_s2: limits.max_acceleration_mm_s2 * scale * scale,
        max_jerk_mm_s3: limits.max_jerk_mm_s3.map(|j| j * scale * scale * scale),
    }
}

/// The speed scale (≤ 1) at which the robot keeps every joint limit, found by dry runs of the
/// plan's own method; 1 without a robot or when it is within limits at full speed. Each round
/// scales by the factor the robot reports; quantisation of the profile may leave a last
/// violation of a fraction of a tick, which the next round removes.
///
/// # Errors
/// A position limit (slowing cannot help), an unreachable tick, or no scale within
/// [`AUTO_SLOW_ROUNDS`] rounds.
pub fn find_speed_scale(setup: &PlanSetup, primary: &Interpolator) -> Result<f64, PlanError> {
    let mut scale = 1.0;
    for _round in 0..AUTO_SLOW_ROUNDS {
        let profile = Profile::new(setup.section.length_mm, &scaled(&setup.limits, scale))?;
        let mut stepper = Stepper::new(
            &setup.section,
            profile,
            vec![primary],
            &setup.start,
            &setup.end,
            setup.robot.as_ref(),
        )?;
        while let Some(step) = stepper.step() {
            step?;
        }
        let Some(checks) = stepper.finish().1 else {
            return Ok(1.0); // no robot: nothing to slow for
        };
        match &checks.first_violation {
            None => return Ok(scale),
            Some(v) if v.kind == LimitKind::Position => {
                return Err(
                    limit_error(v, checks.speed_scale, Judged::Plan { auto_slow: true }).into(),
                )
            }
            Some(_) => {
                // a little below the reported factor, so that the rounding of the ticks cannot
                // leave the last violation in place forever
                scale *= (checks.speed_scale * (1.0 - 1e-6)).min(1.0 - 1e-6);
            }
        }
    }
    Err(LimitError::AutoSlowFailed { scale }.into())
}
