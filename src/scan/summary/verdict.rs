//! The verdict of a whole-blade scan (the banner of its report, `summary.json`'s `verdict`):
//! FAIL when a limit check does not hold, ADJUSTED when lines were slowed, PASS otherwise; with
//! the binding constraint in one line. The verdict's types and the plan's are in
//! `io/verdict.rs`.

use super::json::{Checks, LineSummary, ScanSummary, Slowdown};
use crate::io::verdict::{g, Verdict, VerdictKind};
use crate::profile::covers_whole_line;
use crate::scan::checks::{RangeCheck, RateCheck};

impl ScanSummary {
    /// The verdict the other fields give: what [`ScanSummary::verdict`] holds as planned,
    /// computed again (after a field was changed, say).
    pub fn computed_verdict(&self) -> Verdict {
        scan_verdict(&self.checks, &self.slowdowns, &self.per_line)
    }
}

/// The scan's checks by name, with their largest ratio of the limit (rates) and whether each
/// holds.
fn scan_checks(c: &Checks) -> Vec<(&'static str, &'static str, Option<f64>, f64, bool)> {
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

/// The verdict of a whole-blade scan from its summary's limit checks, slowdowns and lines:
/// FAIL when a check does not hold (naming each, value and limit); ADJUSTED when a line was
/// slowed (naming the slowest and what bound it); PASS otherwise, naming the check nearest its
/// limit.
pub(crate) fn scan_verdict(
    c: &Checks,
    slowdowns: &[Slowdown],
    per_line: &[LineSummary],
) -> Verdict {
    let checks = scan_checks(c);
    if !c.all_within {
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
    if let Some(sd) = slowdowns
        .iter()
        .min_by(|a, b| a.speed_scale.total_cmp(&b.speed_scale))
    {
        let lines = format!(
            "{} line{} slowed",
            slowdowns.len(),
            if slowdowns.len() == 1 { "" } else { "s" }
        );
        return Verdict {
            kind: VerdictKind::Adjusted,
            binding: format!(
                "line {} (section {}) {}; slowed to {} of the speed ({lines})",
                sd.line,
                sd.section,
                what_slowed(per_line, sd),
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
fn what_slowed(per_line: &[LineSummary], sd: &Slowdown) -> String {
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
    let length = per_line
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
