//! A scan line slowed only where its surface bends too sharply (`motion.slowdown = "local"`,
//! the default): the angular speed limit ω_max becomes a speed limit along the probe path,
//! v_max(s) = ω_max / |dR/ds| (|dR/ds| the tool's turning per mm of its path, measured tick by
//! tick on a dry run at full speed as the angle between neighbouring ticks' orientations over
//! their arc length), and the line runs the time-optimal profile under it
//! ([`Profile::local`]). On an arc of radius R scanned at standoff h the tool point follows a
//! circle of radius ρ = R + h while turning by 1/ρ rad per mm, so the line slows to ω_max·ρ
//! there, and only there.
//!
//! A cap measured over a tick is the tick's mean turning rate; where the rate varies within a
//! tick, dry runs of the slowed motion find the ticks still above ω_max and lower the caps
//! there by ω_max/ω, round after round, as the whole-line rule does for the whole line (and
//! with its test for a step in the orientation, which no speed removes).

use crate::profile::{Binding, CapBins, Limits, Profile, SpeedLimit};
use crate::so3;

use crate::scan::axes::linked::{AxesTicks, LinkedAxes};

use super::geometry::LineGeometry;
use super::orientation_step::{Judgement, StepTest};
use super::plan::{LineError, LinePlan};
use super::probe_table::{LineCursor, ProbeTable};

/// Rounds of dry runs allowed to bring every tick within ω_max.
const MAX_ROUNDS: usize = 32;

/// Margin below ω_max that a cap aims at, so that the ticks' rounding cannot leave the last
/// violation in place.
const CAP_MARGIN: f64 = 1.0 - 1e-6;

/// What a dry run found: the largest angular speed (rad/s), the probe arc length where it
/// occurs (mm), the speed of that tick (mm/s), the largest | |q_k − q_{k−1}| − s_k | (mm).
pub(crate) struct Measured {
    /// Every linked axis within its speed and acceleration limits on every tick.
    pub axes_within: bool,
    pub max_w: f64,
    pub at_mm: f64,
    pub v_at_mm_s: f64,
    pub max_step_error_mm: f64,
}

/// A dry run of `profile` along the line, measuring every tick; with `caps`, also the caps
/// its ticks ask for: with `from_geometry`, every tick caps its interval at ω_max·Δs/angle;
/// in every case, a tick above ω_max caps its interval at its speed × ω_max/ω (never below
/// `min_cut` of its speed). The whole-line rule measures with `caps = None`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn dry_run(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    profile: &Profile,
    max_angular_rad_s: f64,
    mut caps: Option<&mut CapBins>,
    from_geometry: bool,
    min_cut: f64,
    linked: Option<&LinkedAxes>,
) -> Result<Measured, LineError> {
    let mut cursor = LineCursor::new(*line, table);
    // in linked mode the limit is on the tool relative to the robot base: R_a(θ(s))·R
    let turned = |s: f64, r: &nalgebra::Rotation3<f64>| match linked {
        Some(l) => l.base_rotation(s, r),
        None => *r,
    };
    let mut prev = cursor.at(0.0)?;
    let mut prev_rotation = turned(0.0, &prev.rotation);
    let mut s_prev = 0.0;
    let t = profile.period_s;
    let mut axes = linked.map(|l| AxesTicks::new(l, t));
    let mut m = Measured {
        axes_within: true,
        max_w: 0.0,
        at_mm: 0.0,
        v_at_mm_s: 0.0,
        max_step_error_mm: 0.0,
    };
    for k in 1..=profile.n() {
        let s = profile.distance_mm(k);
        let here = cursor.at(s)?;
        let here_rotation = turned(s, &here.rotation);
        let angle = so3::distance(&prev_rotation, &here_rotation);
        let ds = s - s_prev;
        let v_tick = ds / t;
        let w = angle / t;
        if w > m.max_w {
            m = Measured {
                max_w: w,
                at_mm: s,
                v_at_mm_s: v_tick,
                ..m
            };
        }
        if let Some(bins) = caps.as_deref_mut() {
            if from_geometry && angle > 0.0 && ds > 0.0 {
                let cap = (max_angular_rad_s * ds / angle * CAP_MARGIN).max(v_tick * min_cut);
                bins.lower(s_prev, s, cap, Binding::AngularSpeed);
            }
            if w > max_angular_rad_s && v_tick > 0.0 {
                let cap = v_tick * (max_angular_rad_s / w * CAP_MARGIN).max(min_cut);
                bins.lower(s_prev, s, cap, Binding::AngularSpeed);
            }
        }
        if let Some(a) = axes.as_mut() {
            // the linked axes' backward differences on this tick: where one breaks its speed
            // or acceleration limit, cap the ticks that made it (the speed by the ratio, the
            // acceleration by its square root), never below `min_cut` of their speed
            if let Some((from_mm, ratio, binding)) = a.step(s) {
                m.axes_within = false;
                if let Some(bins) = caps.as_deref_mut() {
                    if v_tick > 0.0 {
                        let cap = v_tick * (CAP_MARGIN / ratio).max(min_cut);
                        bins.lower(from_mm, s, cap, binding);
                    }
                }
            }
        }
        let err = ((here.position - prev.position).norm() - ds).abs();
        m.max_step_error_mm = m.max_step_error_mm.max(err);
        prev = here;
        prev_rotation = here_rotation;
        s_prev = s;
    }
    Ok(m)
}

/// Plans the line at full speed and, where a tick would turn the tool faster than
/// `max_angular_rad_s`, slows it there only (see the module's doc); `robot_cuts` are the caps
/// that `robot.auto_slow` found for the joints (`robot_slowdown.rs`), kept from the start. `speed_scale` of the
/// result is the slowest stretch's speed over the full speed (1 when not slowed).
///
/// # Errors
/// As [`super::plan_line`]: a step in the orientation, or no speed within
/// [`MAX_ROUNDS`] rounds.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan_line_local(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    robot_cuts: &[crate::profile::Cut],
    max_cut_per_round: f64,
    step_speed_cut: f64,
    linked: Option<&LinkedAxes>,
) -> Result<LinePlan, LineError> {
    let length = table.length_mm();
    let full = Profile::new(length, limits)?;
    let n_bins = full.n().max(64);
    let mut bins = CapBins::new(length, n_bins);
    let m = dry_run(
        line,
        table,
        &full,
        max_angular_rad_s,
        Some(&mut bins),
        true,
        max_cut_per_round,
        linked,
    )?;
    let mut plan = LinePlan {
        profile: full.clone(),
        speed_scale: 1.0,
        full_speed_angular_rad_s: m.max_w,
        full_speed_angular_at_mm: m.at_mm,
        angular_rad_s: m.max_w,
        max_step_error_mm: m.max_step_error_mm,
    };
    if m.max_w <= max_angular_rad_s && m.axes_within && robot_cuts.is_empty() {
        return Ok(plan);
    }
    let full_speed = full.velocity_mm_s;
    let mut limit = SpeedLimit::uniform(length, limits.max_velocity_mm_s)?
        .lowered(&bins.cuts())
        .lowered(robot_cuts);
    // the step test's reference round keeps its profile, to read its speed at the place of a
    // later round's worst tick
    let mut step = StepTest::new(step_speed_cut, m.max_w, full);
    for _ in 0..MAX_ROUNDS {
        let profile = Profile::local_limited(&limit, limits)?;
        let mut bins = CapBins::new(length, n_bins);
        let m = dry_run(
            line,
            table,
            &profile,
            max_angular_rad_s,
            Some(&mut bins),
            false,
            max_cut_per_round,
            linked,
        )?;
        let slowest = match &profile.shape {
            crate::profile::Shape::Local(l) => l
                .slowest()
                .map_or(full_speed, |s| s.speed_mm_s * l.time_scale()),
            _ => full_speed,
        };
        plan.profile = profile;
        plan.speed_scale = (slowest / full_speed).min(1.0);
        plan.angular_rad_s = m.max_w;
        plan.max_step_error_mm = m.max_step_error_mm;
        if m.max_w <= max_angular_rad_s && m.axes_within {
            return Ok(plan);
        }
        // a step: the worst tick, at a place the rounds since the reference slowed by f (its
        // speed there now over the reference's speed at the same place), turned no slower by
        // √f. Taken at the same place: the worst tick may move to where the line was barely
        // slowed (a smooth bend just over the limit, the worst tick in a ramp), and speeds at
        // two places say nothing of a step
        let f = m.v_at_mm_s / speed_at_mm(step.reference(), m.at_mm);
        if let Judgement::Step { from_rad_s } =
            step.judge(f, m.max_w, max_angular_rad_s, || plan.profile.clone())
        {
            return Err(LineError::OrientationStep {
                at_mm: m.at_mm,
                scale: m.v_at_mm_s / full_speed,
                from_deg_s: from_rad_s.to_degrees(),
                to_deg_s: m.max_w.to_degrees(),
                limit_deg_s: max_angular_rad_s.to_degrees(),
            });
        }
        limit = limit.lowered(&bins.cuts());
    }
    Err(LineError::SlowdownFailed {
        rounds: MAX_ROUNDS,
        limit_deg_s: max_angular_rad_s.to_degrees(),
        scale: plan.speed_scale,
    })
}

/// The speed of the tick of `profile` that reaches arc length `s_mm` (the first k with
/// S_k ≥ s), mm/s: S_k increases with k, so a bisection finds it in O(log N).
fn speed_at_mm(profile: &Profile, s_mm: f64) -> f64 {
    let (mut lo, mut hi) = (1u64, profile.n().max(1));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if profile.distance_mm(mid) >= s_mm {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    profile.speed_mm_s(lo)
}

#[cfg(test)]
mod tests;
