//! Slowing a motion down: the speed scaling shared by plans and scan lines (joint speed ∝ path
//! speed, joint acceleration ∝ its square), auto_slow's search for the speed at which the
//! robot keeps every joint limit (`slowdown = "whole-line"`), and its search for the speed
//! limit along the path under which the robot keeps them, slowing only where it must
//! (`slowdown = "local"`, [`find_local_profile`]).

use crate::orientation::{Interpolator, PerMethod};
use crate::profile::{Binding, CapBins, Limits, Profile, SpeedLimit};
use crate::robot::{LimitKind, Robot};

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
/// Refused ([`PlanError::OverTickBudget`]) before the dry run of a scale whose profile has
/// more than `max_ticks` ticks N (the ticks the caller can take, e.g. the rows its tables'
/// bytes cap allows; `u64::MAX`: no budget): each round only slows the motion, so a round
/// over the budget means the plan found would be over it too.
///
/// # Errors
/// A position limit (slowing cannot help), an unreachable tick, no scale within
/// [`AUTO_SLOW_ROUNDS`] rounds, or a profile over `max_ticks`.
pub fn find_speed_scale(
    setup: &PlanSetup,
    primary: &Interpolator,
    max_ticks: u64,
) -> Result<f64, PlanError> {
    let mut scale = 1.0;
    for _round in 0..AUTO_SLOW_ROUNDS {
        let profile = slowed(
            Profile::new(setup.section.length_mm, &scaled(&setup.limits, scale)),
            scale,
        )?;
        within_budget(&profile, max_ticks)?;
        let mut stepper = Stepper::new(
            &setup.section,
            profile,
            PerMethod {
                primary,
                rivals: Vec::new(),
            },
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
                return Err(limit_error(v, checks.speed_scale, Judged::Plan).into())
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

/// A slowed profile, or the slowing's refusal ([`PlanError::SlowedTooFar`]): the full-speed
/// profile was planned, so a profile that fails once slowed (a joint speed limit of 5e-324
/// deg/s scales the path speed to 0, or its duration to infinity) fails by auto_slow and the
/// joint limits, not by a motion key.
fn slowed(
    profile: Result<Profile, crate::profile::ProfileError>,
    scale: f64,
) -> Result<Profile, PlanError> {
    profile.map_err(|profile| PlanError::SlowedTooFar { scale, profile })
}

/// Refuses ([`PlanError::OverTickBudget`]) a profile about to be dry-run whose tick count N
/// exceeds `max_ticks`.
fn within_budget(profile: &Profile, max_ticks: u64) -> Result<(), PlanError> {
    if profile.n() > max_ticks {
        return Err(PlanError::OverTickBudget {
            ticks: profile.n(),
            max_ticks,
        });
    }
    Ok(())
}

/// Rounds of [`find_local_profile`] that lower the speed limit only where the ticks broke a
/// joint limit, before the remaining rounds scale the whole motion (an acceleration limit
/// broken by the path's own acceleration, which a lower cap only moves, needs that).
pub const LOCAL_ROUNDS: usize = 12;

/// Margin below a limit that a cap or a scale aims at: the ticks' rounding cannot then leave
/// the last violation in place forever (as [`find_speed_scale`]'s 1e-6). Plans' and scans'.
pub(crate) const CAP_MARGIN: f64 = 1.0 - 1e-6;

/// The caps that a tick which broke joint `joint`'s limits asks for, lowered into `bins`,
/// each [`CAP_MARGIN`] below: at the tick's own speed `v_tick` = Δs/T (mm/s) scaled by the
/// violation, v_tick/`speed_ratio` over the tick (`from_mm`..`to_mm`) when the joint's speed
/// ratio |q̇|/q̇_max exceeds 1, and v_tick/√`acceleration_ratio` over the two ticks the
/// backward difference q̈ spans (`before_mm`..`to_mm`) when |q̈|/q̈_max does (joint speed
/// scales with the path speed, joint acceleration with its square). Nothing for a tick that
/// did not move (v_tick ≤ 0). Plans ([`JointCaps`]) and scans (`scan/slowdown.rs`).
pub(crate) fn lower_for_violation(
    bins: &mut CapBins,
    joint: usize,
    v_tick: f64,
    [before_mm, from_mm, to_mm]: [f64; 3],
    (speed_ratio, acceleration_ratio): (f64, Option<f64>),
) {
    if v_tick <= 0.0 {
        return;
    }
    if speed_ratio > 1.0 {
        let cap = v_tick / speed_ratio * CAP_MARGIN;
        bins.lower(from_mm, to_mm, cap, Binding::JointSpeed(joint as u8));
    }
    match acceleration_ratio {
        Some(ratio) if ratio > 1.0 => {
            let cap = v_tick / ratio.sqrt() * CAP_MARGIN;
            bins.lower(
                before_mm,
                to_mm,
                cap,
                Binding::JointAcceleration(joint as u8),
            );
        }
        _ => {}
    }
}

/// The caps that keep each joint's speed within its limit, from the joints' rate per mm of
/// path on each tick of a dry run (|Δq_j| / Δs over the tick: dq/ds): v ≤ q̇_max,j·Δs/|Δq_j|.
/// And, on ticks that broke a limit, the cap that the tick's own speed scaled by the
/// violation asks for: v_k·q̇_max/|q̇| for a speed, v_k·√(q̈_max/|q̈|) for an acceleration (over
/// the two ticks the backward difference spans).
pub(crate) struct JointCaps<'r> {
    robot: &'r Robot,
    period_s: f64,
    /// Rates per mm from every tick (round 0) or only the violations (later rounds).
    from_geometry: bool,
    last: Option<(f64, [f64; 6])>,
    before_last_s: f64,
    pub bins: CapBins,
}

impl<'r> JointCaps<'r> {
    /// Caps over `bins` equal bins of the path of `profile`.
    pub fn new(
        robot: &'r Robot,
        profile: &Profile,
        from_geometry: bool,
        bins: u64,
    ) -> JointCaps<'r> {
        JointCaps {
            robot,
            period_s: profile.period_s,
            from_geometry,
            last: None,
            before_last_s: 0.0,
            bins: CapBins::new(profile.length_mm, bins),
        }
    }

    /// One tick of the dry run: its arc length and joints.
    pub fn push(&mut self, s_mm: f64, joints: &crate::robot::JointSample) {
        let qd_max = self.robot.max_joint_velocity_rad_s();
        if let Some((s_prev, q_prev)) = self.last {
            let ds = s_mm - s_prev;
            let v_tick = ds / self.period_s;
            for j in 0..6 {
                let dq = (joints.q[j] - q_prev[j]).abs();
                if self.from_geometry && ds > 0.0 && dq > 0.0 {
                    let cap = qd_max[j] * ds / dq * CAP_MARGIN;
                    self.bins
                        .lower(s_prev, s_mm, cap, Binding::JointSpeed(j as u8));
                }
                lower_for_violation(
                    &mut self.bins,
                    j,
                    v_tick,
                    [self.before_last_s, s_prev, s_mm],
                    joints.ratios(self.robot, j),
                );
            }
            self.before_last_s = s_prev;
        }
        self.last = Some((s_mm, joints.q));
    }
}

/// The refusal of a position limit (slowing cannot help), if `checks` hold one.
fn position_error(checks: &crate::robot::RobotChecks) -> Option<LimitError> {
    checks
        .first_violation
        .as_ref()
        .filter(|v| v.kind == LimitKind::Position)
        .map(|v| limit_error(v, checks.speed_scale, Judged::Plan))
}

/// A dry run of `profile` through the robot: its checks and the caps its ticks ask for.
fn dry_run_caps<'s>(
    setup: &'s PlanSetup,
    primary: &'s Interpolator,
    robot: &'s Robot,
    profile: &Profile,
    from_geometry: bool,
    bins: u64,
) -> Result<(crate::robot::RobotChecks, CapBins), PlanError> {
    let mut caps = JointCaps::new(robot, profile, from_geometry, bins);
    let mut stepper = Stepper::new(
        &setup.section,
        profile.clone(),
        PerMethod {
            primary,
            rivals: Vec::new(),
        },
        &setup.start,
        &setup.end,
        Some(robot),
    )?;
    while let Some(step) = stepper.step() {
        let step = step?;
        if let Some(j) = &step.joints {
            caps.push(step.s_mm, j);
        }
    }
    let checks = stepper
        .finish()
        .1
        .ok_or(LimitError::AutoSlowFailed { scale: 1.0 })?;
    Ok((checks, caps.bins))
}

/// auto_slow with `slowdown = "local"`: the profile that slows only where a joint needs it.
///
/// A dry run at full speed gives each joint's rate per mm of path on every tick, hence a
/// speed limit along the path v_max(s) = min_j q̇_max,j / |dq_j/ds| (and the motion's own v);
/// [`Profile::local`] plans the time-optimal motion under it. Dry runs of that motion then
/// lower the caps where a tick still breaks a limit (a speed measured as a mean over a tick,
/// or a joint acceleration, which the caps do not model), [`LOCAL_ROUNDS`] times, after which
/// the whole motion is scaled as [`find_speed_scale`] does. The whole-line rule's profile is
/// planned beside it and taken when it is shorter (or the local rounds fail). Returns the
/// profile and the scale of the whole motion (1 when the caps sufficed).
///
/// With a jerk limit (s-curve) the local profile is made of plateaus and jerk-limited
/// transitions between them ([`Profile::local_limited`]).
///
/// Refused before the dry run of a profile with more than `max_ticks` ticks N, as
/// [`find_speed_scale`] (the rounds only slow the motion).
///
/// # Errors
/// As [`find_speed_scale`].
pub fn find_local_profile(
    setup: &PlanSetup,
    primary: &Interpolator,
    max_ticks: u64,
) -> Result<(Profile, f64), PlanError> {
    let full = Profile::new(setup.section.length_mm, &setup.limits)?;
    let Some(robot) = setup.robot.as_ref() else {
        return Ok((full, 1.0));
    };
    let n_bins = full.n().max(64);
    let (checks, bins) = dry_run_caps(setup, primary, robot, &full, true, n_bins)?;
    if checks.first_violation.is_none() {
        return Ok((full, 1.0));
    }
    if let Some(e) = position_error(&checks) {
        return Err(e.into());
    }
    let local = local_rounds(setup, primary, robot, (&bins, n_bins), max_ticks);
    // the whole-line rule beside it: with a jerk limit the local profile's plateaus are not
    // time-optimal, and caps lowered round after round for a joint acceleration that the
    // path's own acceleration causes only move it; the shorter of the two is taken, and the
    // whole-line one when the local rounds fail
    let whole = find_speed_scale(setup, primary, max_ticks).and_then(|s| {
        Ok((
            slowed(
                Profile::new(setup.section.length_mm, &scaled(&setup.limits, s)),
                s,
            )?,
            s,
        ))
    });
    match (local, whole) {
        (Ok(l), Ok(w)) if w.0.n() < l.0.n() => Ok(w),
        (Ok(l), _) => Ok(l),
        (Err(_), Ok(w)) => Ok(w),
        (Err(e), Err(_)) => Err(e),
    }
}

/// The rounds of [`find_local_profile`] after the first dry run: the caps `bins` it found,
/// lowered where the ticks still break a limit, then the whole motion scaled; each profile
/// refused before its dry run when it has more than `max_ticks` ticks.
fn local_rounds(
    setup: &PlanSetup,
    primary: &Interpolator,
    robot: &Robot,
    (bins, n_bins): (&CapBins, u64),
    max_ticks: u64,
) -> Result<(Profile, f64), PlanError> {
    let limits = &setup.limits;
    let mut limit = SpeedLimit::uniform(setup.section.length_mm, limits.max_velocity_mm_s)?
        .lowered(&bins.cuts());
    let mut scale = 1.0;
    for round in 0..LOCAL_ROUNDS + AUTO_SLOW_ROUNDS {
        let profile = slowed(
            Profile::local_limited(&limit.scaled(scale), &scaled(limits, scale)),
            scale,
        )?;
        within_budget(&profile, max_ticks)?;
        let (checks, bins) = dry_run_caps(setup, primary, robot, &profile, false, n_bins)?;
        if checks.first_violation.is_none() {
            return Ok((profile, scale));
        }
        if let Some(e) = position_error(&checks) {
            return Err(e.into());
        }
        if round < LOCAL_ROUNDS && !bins.is_empty() {
            limit = limit.lowered(&bins.cuts());
        } else {
            scale *= (checks.speed_scale * CAP_MARGIN).min(CAP_MARGIN);
        }
    }
    Err(LimitError::AutoSlowFailed { scale }.into())
}

/// The warning that says where a local profile slowed the motion (none when it did not):
/// how many stretches, the slowest with its speed and binding constraint, and the scale of
/// the last resort when the whole motion had to be scaled too.
pub fn local_warning(profile: &Profile, whole_scale: f64) -> Option<String> {
    let crate::profile::Shape::Local(local) = &profile.shape else {
        return None;
    };
    let stretches = local.stretches();
    let slowest = local.slowest()?;
    let mut w = format!(
        "auto_slow: slowed locally on {} stretch{} of the path (slowest {:.6} mm/s from {:.3} to {:.3} mm, {} binding) so that every joint stays within its limits; {:.6} s",
        stretches.len(),
        if stretches.len() == 1 { "" } else { "es" },
        slowest.speed_mm_s * local.time_scale(),
        slowest.from_mm,
        slowest.to_mm,
        slowest.binding.name(),
        profile.duration_s(),
    );
    if whole_scale < 1.0 {
        w.push_str(&format!(
            "; the whole motion was also scaled by {whole_scale:.6} (acceleration by {:.6})",
            whole_scale * whole_scale
        ));
    }
    Some(w)
}
