//! The verdict of a run, the banner at the top of its report and `summary.json`'s `verdict`:
//! PASS, ADJUSTED (the plan was slowed down to keep a limit: auto_slow's speed scale, or a
//! scan's slowdowns) or FAIL (a check that is reported rather than refused, such as a scan's
//! `all_within = false`), with the binding constraint in one line. A plan that breaks a limit
//! is refused and has no report, so it has no verdict.
//!
//! One computation for both places: the plan's here ([`Verdict::of_plan`], from the plan
//! summary's fields, [`PlanFacts`]), the scan's beside its summary (`scan/summary/verdict.rs`);
//! each summary carries its verdict as a field, and the report draws the banner from that field.

use serde::{Deserialize, Serialize};

use crate::quote::significant;
use crate::robot::RobotReport;

/// The kind of verdict; serialised `"PASS"`, `"ADJUSTED"` or `"FAIL"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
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
    /// `PASS`, `ADJUSTED` or `FAIL`: the banner's word and the serialised value.
    pub fn name(self) -> &'static str {
        match self {
            VerdictKind::Pass => "PASS",
            VerdictKind::Adjusted => "ADJUSTED",
            VerdictKind::Fail => "FAIL",
        }
    }
}

/// A verdict and its binding constraint: `summary.json`'s `verdict`,
/// `{"kind": "PASS" | "ADJUSTED" | "FAIL", "binding": "..."}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Verdict {
    /// PASS, ADJUSTED or FAIL.
    pub kind: VerdictKind,
    /// The binding constraint in one line, the text the report's banner shows, e.g. "J6 449.1
    /// of 450 deg/s at t = 0.222 s; slowed to 0.45 of the speed". Numbers have four
    /// significant digits.
    pub binding: String,
}

/// Four significant digits, as a short text.
pub(crate) fn g(x: f64) -> String {
    significant(x, 4)
}

/// What a plan's verdict is computed from: the plan summary's fields.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlanFacts<'a> {
    /// The robot's report (`None` without a robot).
    pub robot: Option<&'a RobotReport>,
    /// Controller period T, s.
    pub period_s: f64,
    /// The path speed used, mm/s.
    pub velocity_mm_s: f64,
    /// The path acceleration used, mm/s².
    pub acceleration_mm_s2: f64,
    /// The speed limit asked for, mm/s.
    pub max_velocity_mm_s: f64,
    /// The acceleration limit asked for, mm/s².
    pub max_acceleration_mm_s2: f64,
    /// auto_slow's factor on the speed limit, in (0, 1] (1: not slowed).
    pub speed_scale: f64,
}

impl Verdict {
    /// The verdict of a plan. FAIL when the robot's checks do not hold (a tick out of reach,
    /// beyond a joint limit, or an FK round trip beyond tolerance); ADJUSTED when auto_slow
    /// scaled the speed below 1; PASS otherwise, naming the largest joint speed (with a
    /// robot) or the path speed and acceleration.
    pub(crate) fn of_plan(f: &PlanFacts<'_>) -> Verdict {
        let (robot, period_s) = (f.robot, f.period_s);
        let scale = f.speed_scale;
        let joint = robot.and_then(|r| {
            let c = &r.checks;
            let j = c.max_joint_speed_joint?;
            let limit = *r.robot.max_joint_velocity_deg_s.get(j.checked_sub(1)?)?;
            let at = c
                .max_joint_speed_tick
                .map(|k| format!(" at t = {} s", g(k as f64 * period_s)))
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
                g(f.velocity_mm_s),
                g(f.max_velocity_mm_s)
            ),
            None => format!(
                "the path speed {} of {} mm/s, acceleration {} of {} mm/s²",
                g(f.velocity_mm_s),
                g(f.max_velocity_mm_s),
                g(f.acceleration_mm_s2),
                g(f.max_acceleration_mm_s2)
            ),
        };
        Verdict {
            kind: VerdictKind::Pass,
            binding,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::fixture::{synthetic, SyntheticPlan};
    use crate::io::summary::Summary;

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
        let v = s.computed_verdict();
        assert_eq!(v.kind, VerdictKind::Pass, "{v:?}");
        assert!(v
            .binding
            .starts_with("largest joint speed J6 449.1 of 450 deg/s"));
        s.requested.speed_scale = 0.45;
        let v = s.computed_verdict();
        assert_eq!(v.kind, VerdictKind::Adjusted);
        assert_eq!(
            v.binding,
            "J6 449.1 of 450 deg/s at t = 0.222 s; slowed to 0.45 of the speed"
        );
        s.robot.as_mut().expect("robot").checks.fk_within_tolerance = false;
        assert_eq!(s.computed_verdict().kind, VerdictKind::Fail);
        s.robot = None;
        s.requested.speed_scale = 1.0;
        let v = s.computed_verdict();
        assert_eq!(v.kind, VerdictKind::Pass);
        assert!(v.binding.starts_with("the path speed"), "{v:?}");
    }

    #[test]
    fn the_verdict_is_written_as_kind_and_binding_and_read_back() {
        let v = Verdict {
            kind: VerdictKind::Adjusted,
            binding: "J6 449.1 of 450 deg/s".to_string(),
        };
        let text = serde_json::to_string(&v).expect("json");
        assert_eq!(
            text,
            r#"{"kind":"ADJUSTED","binding":"J6 449.1 of 450 deg/s"}"#
        );
        assert_eq!(serde_json::from_str::<Verdict>(&text).expect("read"), v);
        for kind in [VerdictKind::Pass, VerdictKind::Adjusted, VerdictKind::Fail] {
            let text = serde_json::to_string(&kind).expect("json");
            assert_eq!(text, format!("\"{}\"", kind.name()));
        }
        assert!(serde_json::from_str::<Verdict>(r#"{"kind":"OK","binding":""}"#).is_err());
    }

    #[test]
    fn the_fixture_carries_its_computed_verdict() {
        let fixture = synthetic(&SyntheticPlan {
            length_mm: 5.0,
            robot: true,
            ..SyntheticPlan::demo()
        })
        .expect("fixture")
        .summary;
        assert_eq!(fixture.verdict, fixture.computed_verdict());
    }
}
