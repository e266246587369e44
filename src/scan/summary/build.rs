//! The scan's summary from its lines, legs and stitch: per line, per transition, every limit
//! check, the slowdowns and the warnings; and the human summary `lieplan scan` prints.

use std::collections::BTreeMap;
use std::fmt;

use super::json::{
    Checks, LineSummary, LinkedLineSummary, ProbeSettings, ScanSummary, Slowdown, TransitionSummary,
};
use crate::robot::RobotReport;
use crate::scan::axes::LineAxes;
use crate::scan::checks::RateCheck;
use crate::scan::legs::{Leg, Motion};
use crate::scan::line::one::{Planned, ORIENTATION_SAMPLES};
use crate::scan::line::ProbeSample;
use crate::scan::setup::ScanSetup;
use crate::scan::ticks;
use crate::tick::Phase;

/// The summary of a planned and stitched scan, in named steps: each line (with its slowdown
/// and warnings), the moves between lines, the limit checks, the phases' totals, the probe's
/// settings and the limits asked for.
pub(crate) fn summarise(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
    axes_at: &[LineAxes],
    legs: &[Leg],
    st: &ticks::Stitched,
    robot: Option<RobotReport>,
    mut warnings: Vec<String>,
) -> ScanSummary {
    let period = setup.limits.period_s;
    let mut slowdowns = Vec::new();
    let per_line: Vec<LineSummary> = planned
        .iter()
        .enumerate()
        .map(|(i, p)| line_summary(setup, st, &axes_at[i], i, p, &mut warnings, &mut slowdowns))
        .collect();
    let transitions = moves(legs, &st.transition_ticks, period, planned.len());
    let checks = limit_checks(setup, st, &mut warnings);
    let (phase_ticks, phase_duration_s) = phase_totals(st, period);
    let probe = probe_settings(setup);
    let requested = requested_limits(setup);
    let verdict = super::verdict::scan_verdict(&checks, &slowdowns, &per_line);
    ScanSummary {
        schema_version: crate::io::summary::SCHEMA_VERSION,
        verdict,
        lines: planned.len(),
        ticks: st.ticks,
        period_s: period,
        duration_s: st.ticks.saturating_sub(1) as f64 * period,
        phase_ticks,
        phase_duration_s,
        surface_length_mm: per_line.iter().map(|l| l.surface_length_mm).sum(),
        probe_path_length_mm: per_line.iter().map(|l| l.probe_path_length_mm).sum(),
        min_coverage: per_line
            .iter()
            .map(|l| l.coverage)
            .fold(f64::INFINITY, f64::min),
        probe,
        requested,
        slowdowns,
        checks,
        per_line,
        transitions,
        robot,
        cscan: None,
        warnings,
    }
}

/// One line's summary; its slowdown, if it was slowed, goes to `slowdowns` and what the user
/// should know about it to `warnings`.
fn line_summary(
    setup: &ScanSetup,
    st: &ticks::Stitched,
    axes: &LineAxes,
    i: usize,
    p: &Planned<'_>,
    warnings: &mut Vec<String>,
    slowdowns: &mut Vec<Slowdown>,
) -> LineSummary {
    let period = setup.limits.period_s;
    let section = &setup.sections[i];
    warnings.extend(section.fit.warnings(&section.source));
    let (d0, d1) = section.curve.domain();
    let curve_length = section.curve.arc_length(d0, d1).abs();
    let ticks = st.lines.get(i).copied().unwrap_or_default();
    if p.plan.speed_scale < 1.0 {
        slowdowns.push(slowdown(setup, i, p, warnings));
    }
    if p.against_outside > 0 {
        warnings.push(format!(
            "line {i} (section {}): at {} of {ORIENTATION_SAMPLES} samples the outward normal faces against probe.outside (the majority decides)",
            section.id, p.against_outside
        ));
    }
    let sp = |s: &ProbeSample| {
        let x = s.surface.position;
        [x.x, x.y, x.z]
    };
    LineSummary {
        line: i,
        section: section.id,
        interpolated_between: section.interpolated.map(|b| b.sections),
        points: section.point_count,
        fit: section.fit.clone(),
        travel: p.travel,
        curve_length_mm: curve_length,
        surface_length_mm: p.table.facts.surface_length_mm,
        probe_path_length_mm: p.table.facts.length_mm,
        coverage: p.table.facts.surface_length_mm / curve_length,
        start_mm: sp(&p.start),
        end_mm: sp(&p.end),
        first_tick: ticks.first,
        last_tick: ticks.last,
        ticks: ticks.last + 1 - ticks.first,
        duration_s: (ticks.last - ticks.first) as f64 * period,
        n_accel: p.plan.profile.n_accel,
        n_cruise: p.plan.profile.n_cruise,
        velocity_mm_s: p.plan.profile.velocity_mm_s,
        acceleration_mm_s2: p.plan.profile.acceleration_mm_s2,
        s_curve: crate::io::summary::SCurveSummary::of(&p.plan.profile),
        speed_scale: p.plan.speed_scale,
        max_angular_velocity_deg_s: p.plan.angular_rad_s.to_degrees(),
        max_step_error_mm: p.plan.max_step_error_mm,
        max_normal_error_deg: ticks.normal_error_deg,
        max_standoff_error_mm: ticks.standoff_error_mm,
        mean_normal: p.table.facts.mean_normal.into(),
        normals_against_outside: p.against_outside,
        track_mm: setup.track.as_ref().map(|_| axes.start().track_mm),
        rotary_deg: setup
            .rotary
            .as_ref()
            .map(|_| axes.start().rotary_rad.to_degrees()),
        linked: axes.linked().map(|l| {
            let a = &ticks.axes;
            let (r, t) = (l.rotary.is_some(), l.track.is_some());
            LinkedLineSummary {
                rotary_range_deg: r.then_some(a.rotary_deg),
                rotary_peak_velocity_deg_s: r.then_some(a.rotary_peak_deg_s),
                rotary_peak_acceleration_deg_s2: r.then_some(a.rotary_peak_deg_s2),
                beam_max_angle_deg: a.beam_stray_deg,
                track_range_mm: t.then_some(a.track_mm),
                track_peak_velocity_mm_s: t.then_some(a.track_peak_mm_s),
                track_peak_acceleration_mm_s2: t.then_some(a.track_peak_mm_s2),
            }
        }),
    }
}

/// The slowdown of a line planned slower than its full speed (`speed_scale` < 1), and the
/// warning that says why: the angular speed, the robot's joints or the linked axes (the
/// pulser's own warnings are the C-scan's).
fn slowdown(setup: &ScanSetup, i: usize, p: &Planned<'_>, warnings: &mut Vec<String>) -> Slowdown {
    let section = &setup.sections[i];
    let at = p.slowdown_point.unwrap_or(p.start.surface.position);
    let full_v = crate::profile::Profile::new(p.table.facts.length_mm, &setup.limits)
        .map_or(setup.limits.max_velocity_mm_s, |f| f.velocity_mm_s);
    let slowdown = Slowdown {
        line: i,
        section: section.id,
        full_speed_angular_velocity_deg_s: p.plan.full_speed_angular_rad_s.to_degrees(),
        limit_deg_s: setup.max_angular_velocity_deg_s,
        at_mm: p.plan.full_speed_angular_at_mm,
        at_point_mm: [at.x, at.y, at.z],
        speed_scale: p.plan.speed_scale,
        velocity_mm_s: [full_v, p.plan.profile.velocity_mm_s],
        mode: if matches!(p.plan.profile.shape, crate::profile::Shape::Local(_)) {
            "local"
        } else {
            "whole-line"
        },
        local: crate::io::summary::SlowdownSummary::of(&p.plan.profile),
    };
    let how = match &p.plan.profile.shape {
        crate::profile::Shape::Local(local) => {
            let n = local.stretches().len();
            match local.slowest() {
                Some(st)
                    if n == 1
                        && crate::profile::covers_whole_line(st.from_mm, st.to_mm, p.table.facts.length_mm) =>
                {
                    format!(
                    "slowed over the whole line ({:.3} mm), bound by {}: the slowest speed {:.3} mm/s ({:.6} of full speed)",
                    p.table.facts.length_mm,
                    st.binding.what(),
                    st.speed_mm_s * local.time_scale(),
                    p.plan.speed_scale
                )
                }
                Some(st) => format!(
                    "slowed only there: {n} stretch{} of the probe path, the slowest at {:.3} mm/s from {:.3} to {:.3} mm ({:.6} of full speed), bound by {}",
                    if n == 1 { "" } else { "es" },
                    st.speed_mm_s * local.time_scale(),
                    st.from_mm,
                    st.to_mm,
                    p.plan.speed_scale,
                    st.binding.what()
                ),
                None => "slowed locally".to_string(),
            }
        }
        _ => format!(
            "speed scaled by {:.6} ({:.3} -> {:.3} mm/s)",
            p.plan.speed_scale, full_v, p.plan.profile.velocity_mm_s
        ),
    };
    if p.plan.full_speed_angular_rad_s > setup.max_angular_velocity_rad_s {
        let robot = if p.robot_slowed {
            " and for the robot's joints (robot.auto_slow)"
        } else {
            ""
        };
        warnings.push(format!(
            "line {i} (section {}): the surface bends too sharply for {:.3} deg/s at full speed ({:.3} deg/s needed at {:.3} mm along the probe path, near ({:.3}, {:.3}, {:.3}) mm){robot}: {how}",
            section.id,
            setup.max_angular_velocity_deg_s,
            p.plan.full_speed_angular_rad_s.to_degrees(),
            p.plan.full_speed_angular_at_mm,
            at.x, at.y, at.z,
        ));
    } else if p.robot_slowed {
        warnings.push(format!(
            "line {i} (section {}): slowed so that every joint of the robot stays within its limits (robot.auto_slow): {how}",
            section.id,
        ));
    } else if let Some(axes) = p.linked.as_ref().and(linked_axes_bound(&slowdown)) {
        warnings.push(format!(
            "line {i} (section {}): slowed so that the linked {axes} speed and acceleration limits: {how}",
            section.id,
        ));
    }
    // slowed for the pulser only: the cscan warnings say so
    slowdown
}

/// Which linked axes bind a stretch of a local slowdown, as the warning says it ("rotary
/// keeps its", "track keeps its", "rotary and track keep their"), or `None` for neither.
fn linked_axes_bound(s: &Slowdown) -> Option<&'static str> {
    use crate::profile::Binding;
    let stretches = s.local.as_ref().map_or(&[][..], |l| &l.stretches[..]);
    let rotary = stretches.iter().any(|st| st.binding == Binding::Rotary);
    let track = stretches.iter().any(|st| st.binding == Binding::Track);
    match (rotary, track) {
        (true, true) => Some("rotary and track keep their"),
        (true, false) => Some("rotary keeps its"),
        (false, true) => Some("track keeps its"),
        (false, false) => None,
    }
}

/// The moves between lines, from the legs: everything between two lines is one move (the
/// first before line 0, the last after the last line), with its ticks from the stitch.
fn moves(legs: &[Leg], ticks: &[u64], period: f64, lines: usize) -> Vec<TransitionSummary> {
    let blank = TransitionSummary {
        from_line: None,
        to_line: None,
        ticks: 0,
        duration_s: 0.0,
        transit_mm: 0.0,
        rotation_deg: 0.0,
        track_mm: 0.0,
        rotary_deg: 0.0,
    };
    let mut transitions = Vec::with_capacity(lines + 1);
    let mut current = blank.clone();
    for leg in legs {
        match leg.motion {
            Motion::Scan { line } => {
                current.to_line = Some(line);
                transitions.push(std::mem::replace(
                    &mut current,
                    TransitionSummary {
                        from_line: Some(line),
                        ..blank.clone()
                    },
                ));
            }
            Motion::Transit { from, to, log, .. } => {
                current.transit_mm = (to - from).norm();
                current.rotation_deg = log.norm().to_degrees();
                current.track_mm = leg.axes[1].track_mm - leg.axes[0].track_mm;
                current.rotary_deg = (leg.axes[1].rotary_rad - leg.axes[0].rotary_rad).to_degrees();
            }
            Motion::Straight { .. } => {}
        }
    }
    transitions.push(current);
    for (t, ticks) in transitions.iter_mut().zip(ticks) {
        t.ticks = *ticks;
        t.duration_s = *ticks as f64 * period;
    }
    transitions
}

/// Every limit check: each axis's largest value on the ticks against its limit, and whether
/// all of them (the robot's too) hold.
fn limit_checks(setup: &ScanSetup, st: &ticks::Stitched, warnings: &mut Vec<String>) -> Checks {
    let period = setup.limits.period_s;
    let (track_position_mm, track_velocity_mm_s, track_acceleration_mm_s2) = ticks::axis_checks(
        st.track,
        setup.track.as_ref().map(|t| t.max_velocity_mm_s),
        setup.track.as_ref().and_then(|t| t.max_acceleration_mm_s2),
        period,
    );
    let (rotary_position_deg, rotary_velocity_deg_s, rotary_acceleration_deg_s2) =
        ticks::axis_checks(
            st.rotary
                .map(|(r, v, a)| (r, v.to_degrees(), a.to_degrees())),
            setup.rotary.as_ref().map(|r| r.max_velocity_deg_s),
            setup
                .rotary
                .as_ref()
                .and_then(|r| r.max_acceleration_deg_s2),
            period,
        );
    // linked axes: their speed and acceleration on the scan ticks, against the same limits
    let linked_track = setup.track.as_ref().filter(|t| t.linked());
    let linked_rotary = setup.rotary.as_ref().filter(|r| r.linked());
    let scan_check = |max: f64, limit: Option<f64>| RateCheck::new(max, limit);
    let w_lim = setup.max_angular_velocity_deg_s;
    let mut checks = Checks {
        probe_speed_scan_mm_s: RateCheck::new(
            st.probe_speed_scan,
            Some(setup.limits.max_velocity_mm_s),
        ),
        probe_speed_transitions_mm_s: RateCheck::new(
            st.probe_speed_transitions,
            Some(setup.transit_limits.max_velocity_mm_s),
        ),
        tool_speed_base_mm_s: RateCheck::new(st.tool_speed_base, None),
        // linked rotary: the limit is on the tool relative to the robot base (the wrist);
        // relative to the part, reported only
        angular_velocity_part_deg_s: RateCheck::new(
            st.angular_part.to_degrees(),
            linked_rotary.is_none().then_some(w_lim),
        ),
        angular_velocity_base_deg_s: RateCheck::new(st.angular_base.to_degrees(), Some(w_lim)),
        track_position_mm,
        track_velocity_mm_s,
        track_acceleration_mm_s2,
        rotary_position_deg,
        rotary_velocity_deg_s,
        rotary_acceleration_deg_s2,
        track_velocity_scan_mm_s: linked_track
            .map(|t| scan_check(st.scan_axes[0], Some(t.max_velocity_mm_s))),
        track_acceleration_scan_mm_s2: linked_track
            .map(|t| scan_check(st.scan_axes[1], t.max_acceleration_mm_s2)),
        rotary_velocity_scan_deg_s: linked_rotary
            .map(|r| scan_check(st.scan_axes[2], Some(r.max_velocity_deg_s))),
        rotary_acceleration_scan_deg_s2: linked_rotary
            .map(|r| scan_check(st.scan_axes[3], r.max_acceleration_deg_s2)),
        max_normal_error_deg: st.max_normal_error_deg,
        max_standoff_error_mm: st.max_standoff_error_mm,
        max_tool_step_mm: st.max_tool_step_mm,
        all_within: true,
    };
    let rates = [
        Some(checks.probe_speed_scan_mm_s),
        Some(checks.probe_speed_transitions_mm_s),
        Some(checks.angular_velocity_part_deg_s),
        Some(checks.angular_velocity_base_deg_s),
        checks.track_velocity_mm_s,
        checks.track_acceleration_mm_s2,
        checks.rotary_velocity_deg_s,
        checks.rotary_acceleration_deg_s2,
        checks.track_velocity_scan_mm_s,
        checks.track_acceleration_scan_mm_s2,
        checks.rotary_velocity_scan_deg_s,
        checks.rotary_acceleration_scan_deg_s2,
    ];
    let ranges = [checks.track_position_mm, checks.rotary_position_deg];
    let robot_ok = st
        .robot
        .as_ref()
        .is_none_or(|c| c.first_violation.is_none());
    checks.all_within = rates.iter().flatten().all(|c| c.within)
        && ranges.iter().flatten().all(|c| c.within)
        && robot_ok;
    if !checks.all_within {
        warnings.push("a limit check failed: see checks in summary.json".to_string());
    }
    checks
}

/// Ticks and duration per phase.
fn phase_totals(
    st: &ticks::Stitched,
    period: f64,
) -> (BTreeMap<String, u64>, BTreeMap<String, f64>) {
    let mut phase_ticks = BTreeMap::new();
    let mut phase_duration_s = BTreeMap::new();
    for phase in [Phase::Scan, Phase::Retract, Phase::Transit, Phase::Approach] {
        let ticks = st.phase_ticks[phase as usize];
        phase_ticks.insert(phase.name().to_string(), ticks);
        phase_duration_s.insert(phase.name().to_string(), ticks as f64 * period);
    }
    (phase_ticks, phase_duration_s)
}

/// The probe's settings as the summary lists them.
fn probe_settings(setup: &ScanSetup) -> ProbeSettings {
    ProbeSettings {
        orientation: "surface-normal",
        retract_mm: setup.retract_mm,
        standoff_mm: setup.probe.standoff_mm,
        tilt_deg: setup.probe.tilt_rad.to_degrees(),
        x_axis: setup.probe.x_axis,
    }
}

/// The limits asked for (the s-curve's jerk limits only with an s-curve).
fn requested_limits(setup: &ScanSetup) -> BTreeMap<String, f64> {
    let w_lim = setup.max_angular_velocity_deg_s;
    let mut requested = BTreeMap::new();
    for (k, v) in [
        ("period_s", setup.limits.period_s),
        ("max_velocity_mm_s", setup.limits.max_velocity_mm_s),
        (
            "max_acceleration_mm_s2",
            setup.limits.max_acceleration_mm_s2,
        ),
        ("max_angular_velocity_deg_s", w_lim),
        (
            "transitions_max_velocity_mm_s",
            setup.transit_limits.max_velocity_mm_s,
        ),
        (
            "transitions_max_acceleration_mm_s2",
            setup.transit_limits.max_acceleration_mm_s2,
        ),
    ] {
        requested.insert(k.to_string(), v);
    }
    // the s-curve's jerk limits (absent for the trapezoid)
    for (k, v) in [
        ("max_jerk_mm_s3", setup.limits.max_jerk_mm_s3),
        (
            "transitions_max_jerk_mm_s3",
            setup.transit_limits.max_jerk_mm_s3,
        ),
    ] {
        if let Some(v) = v {
            requested.insert(k.to_string(), v);
        }
    }
    requested
}

/// The human summary printed by `lieplan scan`.
impl fmt::Display for ScanSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.checks;
        writeln!(
            f,
            "{} lines, {} ticks (T = {} s), {:.3} s: scan {:.3} s, retract/approach {:.3} s, transit {:.3} s",
            self.lines,
            self.ticks,
            self.period_s,
            self.duration_s,
            self.phase_duration_s.get("scan").copied().unwrap_or(0.0),
            self.phase_duration_s.get("retract").copied().unwrap_or(0.0)
                + self.phase_duration_s.get("approach").copied().unwrap_or(0.0),
            self.phase_duration_s.get("transit").copied().unwrap_or(0.0),
        )?;
        writeln!(
            f,
            "surface scanned {:.3} mm (probe path {:.3} mm), coverage >= {:.6}",
            self.surface_length_mm, self.probe_path_length_mm, self.min_coverage
        )?;
        writeln!(
            f,
            "normal error <= {:.3e} deg, standoff error <= {:.3e} mm on scan ticks",
            c.max_normal_error_deg, c.max_standoff_error_mm
        )?;
        let rate = |f: &mut fmt::Formatter<'_>, name: &str, r: &RateCheck, unit: &str| match r.limit
        {
            Some(l) => writeln!(
                f,
                "{name}: max {:.4} {unit} of {l} ({:.1}%){}",
                r.max,
                100.0 * r.max / l,
                if r.within { "" } else { "  EXCEEDED" }
            ),
            None => writeln!(f, "{name}: max {:.4} {unit}", r.max),
        };
        rate(f, "probe speed on lines", &c.probe_speed_scan_mm_s, "mm/s")?;
        rate(
            f,
            "probe speed between lines",
            &c.probe_speed_transitions_mm_s,
            "mm/s",
        )?;
        rate(
            f,
            "angular speed (part)",
            &c.angular_velocity_part_deg_s,
            "deg/s",
        )?;
        rate(
            f,
            "angular speed (robot base)",
            &c.angular_velocity_base_deg_s,
            "deg/s",
        )?;
        if let (Some(p), Some(v)) = (&c.track_position_mm, &c.track_velocity_mm_s) {
            writeln!(
                f,
                "track: {:.3} .. {:.3} mm within [{}, {}]",
                p.min, p.max, p.limits[0], p.limits[1]
            )?;
            rate(f, "track speed", v, "mm/s")?;
        }
        if let Some(a) = &c.track_acceleration_mm_s2 {
            rate(f, "track acceleration", a, "mm/s^2")?;
        }
        if let (Some(p), Some(v)) = (&c.rotary_position_deg, &c.rotary_velocity_deg_s) {
            writeln!(
                f,
                "rotary: {:.3} .. {:.3} deg within [{}, {}]",
                p.min, p.max, p.limits[0], p.limits[1]
            )?;
            rate(f, "rotary speed", v, "deg/s")?;
        }
        if let Some(a) = &c.rotary_acceleration_deg_s2 {
            rate(f, "rotary acceleration", a, "deg/s^2")?;
        }
        if let Some(r) = &self.robot {
            writeln!(
                f,
                "robot {}: largest joint speed {:.1}% of its limit, {} branch changes, smallest |q5| {:.2} deg",
                r.robot.model,
                100.0 * r.checks.max_joint_speed_ratio,
                r.checks.branch_changes,
                r.checks.min_abs_q5_deg.unwrap_or(f64::NAN),
            )?;
        }
        if self.slowdowns.is_empty() {
            writeln!(f, "no line slowed down")?;
        } else {
            // what bound them: the stretches' bindings (local), else the angular speed limit
            let mut bound: BTreeMap<String, usize> = BTreeMap::new();
            for s in &self.slowdowns {
                let mut names: Vec<String> = match &s.local {
                    Some(l) => l.stretches.iter().map(|st| st.binding.name()).collect(),
                    None => vec!["angular-speed".to_string()],
                };
                names.sort();
                names.dedup();
                for n in names {
                    *bound.entry(n).or_default() += 1;
                }
            }
            writeln!(
                f,
                "{} lines slowed down (smallest scale {:.4}; lines by binding limit: {})",
                self.slowdowns.len(),
                self.slowdowns
                    .iter()
                    .map(|s| s.speed_scale)
                    .fold(1.0, f64::min),
                bound
                    .iter()
                    .map(|(k, v)| format!("{k} {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )?;
        }
        if let Some(cs) = &self.cscan {
            writeln!(
                f,
                "cscan: {} pulses every {} mm (spacing error <= {:.1e} mm), pulse rate {:.1} Hz{}, covered {:.2}%, {} gap(s){}",
                cs.pulses,
                cs.pitch_mm,
                cs.max_spacing_error_mm,
                cs.pulse_rate_hz.max,
                cs.pulse_rate_hz
                    .limit
                    .map_or(String::new(), |l| format!(" of {l} Hz")),
                100.0 * cs.covered_fraction,
                cs.gaps.len(),
                cs.line_spacing.map_or(String::new(), |s| format!(
                    ", lines {:.3} .. {:.3} mm apart (allowed {:.3} mm)",
                    s.min.spacing_mm, s.max.spacing_mm, s.allowed_mm
                )),
            )?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}
