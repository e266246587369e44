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

use super::line::{LineCursor, LineError, LineGeometry, LinePlan, ProbeTable};
use super::linked::LinkedAxes;
use super::step_test::{Judgement, StepTest};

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
    let mut axes = linked.map(|l| super::linked::AxesTicks::new(l, t));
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
/// As [`super::line::plan_line`]: a step in the orientation, or no speed within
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
mod tests {
    //! The dry run's figures and caps over the parabolic cylinder of `line/tests.rs`, whose
    //! probe path turns 1/ρ(x) rad per mm, ρ(x) = R(1 + (x/R)²)^{3/2} + H (the parabola's
    //! radius of curvature and the standoff): its caps are ω_max·ρ(x) in closed form.

    use super::*;
    use crate::profile::Cut;
    use crate::scan::line::plan_tests::{chord_error, limits};
    use crate::scan::line::tests::{over, parabolas, probe_arc, H, R, X0, X1};

    /// The radius of the probe path over the point x of the parabola.
    fn radius(x: f64) -> f64 {
        let t = x / R;
        R * (1.0 + t * t).powf(1.5) + H
    }

    /// The first k with S_k ≥ s, by a linear search.
    fn first_tick_reaching(profile: &Profile, s: f64) -> u64 {
        (1..=profile.n())
            .find(|&k| profile.distance_mm(k) >= s)
            .unwrap_or(profile.n())
    }

    #[test]
    fn the_speed_at_an_arc_length_is_that_of_the_first_tick_reaching_it() {
        for length in [45.0, 0.7] {
            let profile = Profile::new(length, &limits()).unwrap();
            let n = profile.n();
            let mut at = vec![-1.0, 0.0, length, length + 1.0];
            for k in [1, 2, n / 3, n / 2, n - 1, n] {
                let s = profile.distance_mm(k);
                at.extend([s, s - 1e-9, s + 1e-9]);
            }
            for s in at {
                let k = first_tick_reaching(&profile, s);
                assert_eq!(
                    speed_at_mm(&profile, s),
                    profile.speed_mm_s(k),
                    "{length}: {s}"
                );
            }
        }
    }

    #[test]
    fn the_dry_run_measures_the_vertex_and_caps_by_the_turning() {
        let c = parabolas(X0, X1);
        let curves = [&c[0], &c[1]];
        let line = over(&curves, X0, X1);
        let table = ProbeTable::build(&line).unwrap();
        let length = table.length_mm();
        let full = Profile::new(length, &limits()).unwrap();
        let v = full.velocity_mm_s;
        let tick = v * full.period_s;
        let rho = radius(0.0);
        let s_vertex = probe_arc(X0, 0.0);
        let run = |w_max: f64, bins: Option<&mut CapBins>, from_geometry: bool, min_cut: f64| {
            dry_run(
                &line,
                &table,
                &full,
                w_max,
                bins,
                from_geometry,
                min_cut,
                None,
            )
            .unwrap()
        };
        // the worst tick straddles the vertex (see line/tests.rs for the tolerances)
        let m = run(f64::INFINITY, None, false, 0.0);
        assert!(m.axes_within);
        assert!((m.max_w - v / rho).abs() < 1e-3 * v / rho);
        assert!(m.at_mm >= s_vertex && m.at_mm <= s_vertex + tick);
        assert!((m.v_at_mm_s - v).abs() < 1e-9 * v, "{}", m.v_at_mm_s);
        let err = chord_error(tick, rho);
        assert!((m.max_step_error_mm - err).abs() < 1e-3 * err);

        // a bin's cap is the lowest of the ticks meeting it, each ω_max over the tick's mean
        // rate: between ω_max·ρ at its extremes over the bin widened by a tick on each side
        // (ρ is least at the vertex, monotone on either side); less the margin 1e-6
        let x_at = |s: f64| X0 + table.invert(s, &mut 0);
        let bracket = |from: f64, to: f64| {
            let (a, b) = (x_at(from - tick), x_at(to + tick));
            let lo = if a <= 0.0 && b >= 0.0 {
                radius(0.0)
            } else {
                radius(a).min(radius(b))
            };
            (lo * (1.0 - 2e-6), radius(a).max(radius(b)) * (1.0 + 1e-9))
        };
        // the plateau, where every tick runs at v
        let plateau = |cut: &Cut| cut.from_mm > 6.0 && cut.to_mm < length - 6.0;
        let n_bins = full.n();
        // from the geometry, every tick caps its interval; not below min_cut of its speed
        // (at ω_max = 1 every plateau tick is above ω_max, whose own cap is the same;
        // at ω_max = 2 the ticks beyond x = 16.9 mm, where ρ > 50 mm, are not)
        for (w_max, min_cut) in [(1.0, 0.0), (2.0, 0.0), (0.002, 1.0 / 16.0)] {
            let mut bins = CapBins::new(length, n_bins);
            let m = run(w_max, Some(&mut bins), true, min_cut);
            assert!(m.max_w > w_max);
            let cuts = bins.cuts();
            assert_eq!(cuts.len() as u64, n_bins);
            for cut in cuts.iter().filter(|c| plateau(c)) {
                assert_eq!(cut.binding, Binding::AngularSpeed);
                let (lo, hi) = bracket(cut.from_mm, cut.to_mm);
                let floor = v * min_cut * (1.0 + 1e-12);
                let (lo, hi) = (
                    (w_max * lo).max(floor * (1.0 - 2e-12)),
                    (w_max * hi).max(floor),
                );
                let cap = cut.cap_mm_s;
                assert!(cap >= lo && cap <= hi, "{w_max}: {cut:?} not in {lo}..{hi}");
            }
        }
        // from the ticks only: a tick above ω_max caps at v·ω_max/ω = ω_max·ρ, not below
        // min_cut of v; elsewhere nothing (ρ > v = 100 mm beyond x = 27 mm)
        for min_cut in [0.0, 0.5] {
            let mut bins = CapBins::new(length, n_bins);
            run(1.0, Some(&mut bins), false, min_cut);
            let cuts = bins.cuts();
            assert!(cuts.len() > 50, "{}", cuts.len());
            for cut in &cuts {
                // some tick meeting the bin had its mean ρ below its speed ≤ v
                assert!(bracket(cut.from_mm, cut.to_mm).0 < v, "{cut:?}");
            }
            for cut in cuts.iter().filter(|c| plateau(c)) {
                let (lo, hi) = bracket(cut.from_mm, cut.to_mm);
                let floor = v * min_cut;
                let (lo, hi) = (lo.max(floor * (1.0 - 1e-12)), hi.max(floor * (1.0 + 1e-12)));
                let cap = cut.cap_mm_s;
                assert!(
                    cap >= lo && cap <= hi,
                    "{min_cut}: {cut:?} not in {lo}..{hi}"
                );
            }
        }
    }

    #[test]
    fn the_robot_cuts_slow_a_line_within_the_angular_limit() {
        let c = parabolas(X0, X1);
        let curves = [&c[0], &c[1]];
        let line = over(&curves, X0, X1);
        let table = ProbeTable::build(&line).unwrap();
        let limits = limits();
        let full = Profile::new(table.length_mm(), &limits).unwrap();
        let cut = Cut {
            from_mm: 25.0,
            to_mm: 35.0,
            cap_mm_s: 20.0,
            binding: Binding::JointSpeed(3),
        };
        let plan =
            plan_line_local(&line, &table, &limits, 10.0, &[cut], 1.0 / 16.0, 0.75, None).unwrap();
        assert!(matches!(
            plan.profile.shape,
            crate::profile::Shape::Local(_)
        ));
        // the slowest stretch is the cut's, over the full speed, times the local profile's
        // time scale σ = t_c/(N·T) ∈ [(N − 1)/N, 1]
        let n = plan.profile.n() as f64;
        let slowest = plan.speed_scale * full.velocity_mm_s;
        assert!(
            slowest <= 20.0 && slowest >= 20.0 * (n - 1.0) / n,
            "{slowest}"
        );
        for k in 1..=plan.profile.n() {
            // the ticks within the cut
            let s = plan.profile.distance_mm(k - 1);
            if s >= 25.0 && plan.profile.distance_mm(k) <= 35.0 {
                assert!(
                    plan.profile.speed_mm_s(k) <= 20.0 * (1.0 + 1e-9),
                    "{k} at {s}"
                );
            }
        }
        assert!(plan.angular_rad_s <= 10.0);
        // without cuts, the full-speed profile
        let plan =
            plan_line_local(&line, &table, &limits, 10.0, &[], 1.0 / 16.0, 0.75, None).unwrap();
        assert_eq!(plan.profile, full);
    }
}
