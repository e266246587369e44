//! The verdict at the top of every report: PASS, ADJUSTED (the plan was slowed down to keep a
//! limit: auto_slow's speed scale, or a scan's slowdowns) or FAIL (a check that is reported
//! rather than refused, such as a scan's `all_within = false`), with the binding constraint in
//! one line. A plan that breaks a limit is refused and has no report, so it has no verdict.
//!
//! Computed from the typed summaries only ([`Summary`], [`ScanSummary`]).

use serde::Serialize;

use crate::io::summary::Summary;
use crate::profile::covers_whole_line;
use crate::scan::checks::{RangeCheck, RateCheck};
use crate::scan::summary::{ScanSummary, Slowdown};

/// The kind of verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum VerdictKind {
    /// Every check holds at the speed asked for.
    Pass,
    /// Every check holds because the speed was scaled down.
    Adjusted,
    /// A reported check does not hold.
    Fail,
}

impl VerdictKind {
    /// `PASS`, `ADJUSTED` or `FAIL`.
    pub fn name(self) -> &'static str {
        match self {
            VerdictKind::Pass => "PASS",
            VerdictKind::Adjusted => "ADJUSTED",
            VerdictKind::Fail => "FAIL",
        }
    }
}

/// A verdict and its binding constraint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// PASS, ADJUSTED or FAIL.
    pub kind: VerdictKind,
    /// The binding constraint in one line, e.g. "J6 449.1 of 450 deg/s at t = 0.222 s;
    /// slowed to 0.45 of the speed".
    pub binding: String,
}

/// Four significant digits, as a short text.
fn g(x: f64) -> String {
    super::figures::sig(x, 4)
}

/// The verdict of a plan.
pub fn of_plan(s: &Summary) -> Verdict {
    let scale = s.requested.speed_scale;
    let robot = s.robot.as_ref();
    let joint = robot.and_then(|r| {
        let c = &r.checks;
        let j = c.max_joint_speed_joint?;
        let limit = *r.robot.max_joint_velocity_deg_s.get(j.checked_sub(1)?)?;
        let at = c
            .max_joint_speed_tick
            .map(|k| format!(" at t = {} s", g(k as f64 * s.period_s)))
            .unwrap_or_default();
        Some(format!(
            "J{j} {} of {} deg/s{at}",
            g(c.max_joint_speed_ratio * limit),
            g(limit)
        ))
    });
    if let Some(r) = robot {
        let c = &r.checks;
        if c.violation_ticks > 0 || !c.reachable || !c.fk_within_tolerance {
            let why = if !c.reachable {
                format!(
                    "out of reach at tick {}",
                    c.unreachable_tick
                        .map_or("?".to_string(), |k| k.to_string())
                )
            } else if c.violation_ticks > 0 {
                format!("{} ticks beyond a joint limit", c.violation_ticks)
            } else {
                format!(
                    "the FK round trip is beyond tolerance: {:.2e} mm, {:.2e} rad",
                    c.fk_max_position_error_mm, c.fk_max_rotation_error_rad
                )
            };
            return Verdict {
                kind: VerdictKind::Fail,
                binding: why,
            };
        }
    }
    if scale < 1.0 {
        let what = joint.unwrap_or_else(|| "a joint limit".to_string());
        return Verdict {
            kind: VerdictKind::Adjusted,
            binding: format!("{what}; slowed to {} of the speed", g(scale)),
        };
    }
    let binding = match joint {
        Some(j) => format!(
            "largest joint speed {j}; the path speed {} of {} mm/s",
            g(s.velocity_mm_s),
            g(s.requested.max_velocity_mm_s)
        ),
        None => format!(
            "the path speed {} of {} mm/s, acceleration {} of {} mm/s²",
            g(s.velocity_mm_s),
            g(s.requested.max_velocity_mm_s),
            g(s.acceleration_mm_s2),
            g(s.requested.max_acceleration_mm_s2)
        ),
    };
    Verdict {
        kind: VerdictKind::Pass,
        binding,
    }
}

/// The scan's checks by name, with their largest ratio of the limit (rates) and whether each
/// holds.
fn scan_checks(s: &ScanSummary) -> Vec<(&'static str, &'static str, Option<f64>, f64, bool)> {
    let c = &s.checks;
    let rate = |name, unit, r: &RateCheck| (name, unit, r.limit, r.max, r.within);
    let range = |name, unit, r: &RangeCheck| {
        let out = if r.min < r.limits[0] { r.min } else { r.max };
        (name, unit, None, out, r.within)
    };
    let mut v = vec![
        rate("probe speed on lines", "mm/s", &c.probe_speed_scan_mm_s),
        rate(
            "probe speed between lines",
            "mm/s",
            &c.probe_speed_transitions_mm_s,
        ),
        rate(
            "tool speed relative to the base",
            "mm/s",
            &c.tool_speed_base_mm_s,
        ),
        rate(
            "angular speed relative to the part",
            "deg/s",
            &c.angular_velocity_part_deg_s,
        ),
        rate(
            "angular speed relative to the base",
            "deg/s",
            &c.angular_velocity_base_deg_s,
        ),
    ];
    if let Some(r) = &c.track_position_mm {
        v.push(range("track position", "mm", r));
    }
    if let Some(r) = &c.track_velocity_mm_s {
        v.push(rate("track speed", "mm/s", r));
    }
    if let Some(r) = &c.track_acceleration_mm_s2 {
        v.push(rate("track acceleration", "mm/s²", r));
    }
    if let Some(r) = &c.rotary_position_deg {
        v.push(range("rotary position", "deg", r));
    }
    if let Some(r) = &c.rotary_velocity_deg_s {
        v.push(rate("rotary speed", "deg/s", r));
    }
    if let Some(r) = &c.rotary_acceleration_deg_s2 {
        v.push(rate("rotary acceleration", "deg/s²", r));
    }
    for (name, unit, r) in [
        ("track speed on lines", "mm/s", &c.track_velocity_scan_mm_s),
        (
            "track acceleration on lines",
            "mm/s²",
            &c.track_acceleration_scan_mm_s2,
        ),
        (
            "rotary speed on lines",
            "deg/s",
            &c.rotary_velocity_scan_deg_s,
        ),
        (
            "rotary acceleration on lines",
            "deg/s²",
            &c.rotary_acceleration_scan_deg_s2,
        ),
    ] {
        if let Some(r) = r {
            v.push(rate(name, unit, r));
        }
    }
    v
}

/// The verdict of a whole-blade scan.
pub fn of_scan(s: &ScanSummary) -> Verdict {
    let checks = scan_checks(s);
    if !s.checks.all_within {
        let failed: Vec<String> = checks
            .iter()
            .filter(|c| !c.4)
            .map(|(name, unit, limit, max, _)| match limit {
                Some(l) => format!("{name} {} of {} {unit}", g(*max), g(*l)),
                None => format!("{name} {} {unit} beyond its limits", g(*max)),
            })
            .collect();
        let binding = if failed.is_empty() {
            "a limit check does not hold (summary.json checks.all_within = false)".to_string()
        } else {
            failed.join("; ")
        };
        return Verdict {
            kind: VerdictKind::Fail,
            binding,
        };
    }
    if let Some(sd) = s
        .slowdowns
        .iter()
        .min_by(|a, b| a.speed_scale.total_cmp(&b.speed_scale))
    {
        let lines = format!(
            "{} line{} slowed",
            s.slowdowns.len(),
            if s.slowdowns.len() == 1 { "" } else { "s" }
        );
        return Verdict {
            kind: VerdictKind::Adjusted,
            binding: format!(
                "line {} (section {}) {}; slowed to {} of the speed ({lines})",
                sd.line,
                sd.section,
                what_slowed(s, sd),
                g(sd.speed_scale),
            ),
        };
    }
    // the check nearest its limit
    let binding = checks
        .iter()
        .filter_map(|(name, unit, limit, max, _)| {
            let l = (*limit)?;
            (l > 0.0).then(|| (max / l, format!("{name} {} of {} {unit}", g(*max), g(l))))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, t)| format!("nearest a limit: {t}"))
        .unwrap_or_else(|| "every check within its limit".to_string());
    Verdict {
        kind: VerdictKind::Pass,
        binding,
    }
}

/// What slowed a scan's line, as the verdict says it: the angular speed when the line would
/// have turned faster than its limit at full speed, else the constraint of its slowest
/// stretch (the rotary, the track, a joint, the pulser), "over the whole line" when that
/// stretch is the whole line.
fn what_slowed(s: &ScanSummary, sd: &Slowdown) -> String {
    if sd.full_speed_angular_velocity_deg_s > sd.limit_deg_s {
        return format!(
            "would turn at {} of {} deg/s at {} mm along it",
            g(sd.full_speed_angular_velocity_deg_s),
            g(sd.limit_deg_s),
            g(sd.at_mm)
        );
    }
    let slowest = sd.local.as_ref().and_then(|l| {
        l.stretches
            .iter()
            .min_by(|a, b| a.speed_mm_s.total_cmp(&b.speed_mm_s))
    });
    let Some(st) = slowest else {
        return format!(
            "is slowed below its full speed (it would turn at {} of {} deg/s)",
            g(sd.full_speed_angular_velocity_deg_s),
            g(sd.limit_deg_s)
        );
    };
    let length = s
        .per_line
        .iter()
        .find(|l| l.line == sd.line)
        .map(|l| l.probe_path_length_mm);
    let n = sd.local.as_ref().map_or(0, |l| l.stretches.len());
    match length {
        Some(len) if n == 1 && covers_whole_line(st.from_mm, st.to_mm, len) => {
            format!("is bound over the whole line by {}", st.binding.what())
        }
        _ => format!(
            "is bound by {} from {} to {} mm along it",
            st.binding.what(),
            g(st.from_mm),
            g(st.to_mm)
        ),
    }
}

/// The verdict as an HTML block for the top of a page (escaped).
pub fn html(v: &Verdict) -> String {
    let (bg, fg) = match v.kind {
        VerdictKind::Pass => ("#e6f4e8", "#16701f"),
        VerdictKind::Adjusted => ("#fff4e0", "#8a4b00"),
        VerdictKind::Fail => ("#fde8e8", "#b00000"),
    };
    format!(
        "<div id=\"verdict\" class=\"verdict verdict-{kind}\" style=\"background:{bg};border-left:6px solid {fg};padding:8px 14px;margin:10px 0 16px\"><b style=\"color:{fg};font-size:1.3em;margin-right:12px\">{kind}</b><span>{text}</span></div>\n",
        kind = v.kind.name(),
        text = super::escape_html(&v.binding)
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::fixture::{synthetic, SyntheticPlan};

    fn plan_summary() -> Summary {
        let plan = SyntheticPlan {
            length_mm: 5.0,
            robot: true,
            ..SyntheticPlan::demo()
        };
        let mut s = synthetic(&plan).expect("fixture").summary;
        s.period_s = 0.001;
        s.requested.speed_scale = 1.0;
        let r = s.robot.as_mut().expect("a robot");
        r.checks.violation_ticks = 0;
        r.checks.reachable = true;
        r.checks.fk_within_tolerance = true;
        r.checks.max_joint_speed_joint = Some(6);
        r.checks.max_joint_speed_ratio = 449.1 / 450.0;
        r.checks.max_joint_speed_tick = Some(222);
        r.robot.max_joint_velocity_deg_s[5] = 450.0;
        s
    }

    #[test]
    fn a_plan_passes_is_adjusted_by_auto_slow_or_fails_a_reported_check() {
        let mut s = plan_summary();
        let v = of_plan(&s);
        assert_eq!(v.kind, VerdictKind::Pass, "{v:?}");
        assert!(v
            .binding
            .starts_with("largest joint speed J6 449.1 of 450 deg/s"));
        s.requested.speed_scale = 0.45;
        let v = of_plan(&s);
        assert_eq!(v.kind, VerdictKind::Adjusted);
        assert_eq!(
            v.binding,
            "J6 449.1 of 450 deg/s at t = 0.222 s; slowed to 0.45 of the speed"
        );
        s.robot.as_mut().expect("robot").checks.fk_within_tolerance = false;
        assert_eq!(of_plan(&s).kind, VerdictKind::Fail);
        s.robot = None;
        s.requested.speed_scale = 1.0;
        let v = of_plan(&s);
        assert_eq!(v.kind, VerdictKind::Pass);
        assert!(v.binding.starts_with("the path speed"), "{v:?}");
        let html = html(&v);
        assert!(html.contains(">PASS</b>") && html.contains("id=\"verdict\""));
    }
}
