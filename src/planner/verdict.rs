//! The robot's verdict on a plan or a scan, one copy for both: a joint limit exceeded refuses
//! it (naming the first tick, joint and excess, with the speed scale that would keep every
//! joint within its limits), wrist singularities and configuration changes are warnings, and
//! the [`RobotReport`] is what `summary.json` says of the robot.

use crate::profile::fixed;
use crate::robot::{LimitKind, Robot, RobotChecks, RobotReport, Violation};

/// Why a computed plan cannot be used on the machine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitError {
    /// A joint limit is exceeded and auto_slow is off (or slowing cannot help).
    #[error("joint {joint} exceeds its {kind} limit first at tick {tick} (t = {t_s:.3} s): {value} {unit} against {limit} {unit}, over by {excess} {unit}; {advice}",
        joint = .violation.joint, kind = kind_name(.violation.kind), tick = .violation.tick, t_s = .violation.t_s,
        value = fixed(.violation.value, 4), limit = fixed(.violation.limit, 4), excess = fixed(.violation.excess, 4), unit = .violation.unit)]
    JointLimit {
        /// The first limit exceeded.
        violation: Violation,
        /// What would fix it.
        advice: String,
    },
    /// auto_slow found no speed that keeps every limit.
    #[error("auto_slow found no speed within 32 rounds that keeps every joint limit (last scale {scale:.3e})")]
    AutoSlowFailed {
        /// The last scale tried.
        scale: f64,
    },
}

fn kind_name(kind: LimitKind) -> &'static str {
    match kind {
        LimitKind::Position => "position",
        LimitKind::Velocity => "velocity",
        LimitKind::Acceleration => "acceleration",
    }
}

/// What is being judged, for the advice a refusal gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Judged {
    /// A plan. A rate limit exceeded is refused with the speed scale that keeps it and the
    /// advice to set `robot.auto_slow`: with auto_slow the verdict never sees one, since the
    /// plan steps exactly the profile whose dry run the search found within every limit
    /// (`planner/slowdown.rs`; a position limit is refused inside the search).
    Plan,
    /// A whole-blade scan (lines and transitions slowed together).
    Scan,
}

/// The square of a speed scale as the advice prints it: [`fixed`] to 6 decimals, or `s^2`
/// when the square underflows to 0 (a scale of 1e-200).
fn squared(scale: f64) -> String {
    let sq = scale * scale;
    if sq == 0.0 && scale != 0.0 {
        format!("{}^2", fixed(scale, 6))
    } else {
        fixed(sq, 6)
    }
}

/// The refusal of a violation, with the advice that fits what was judged.
pub fn limit_error(violation: &Violation, speed_scale: f64, judged: Judged) -> LimitError {
    let advice = match (violation.kind, judged) {
        (LimitKind::Position, Judged::Plan) => {
            "slowing down cannot help: move the base or the path".to_string()
        }
        (LimitKind::Position, Judged::Scan) => {
            "slowing down cannot help: move the base, the track reference or the rotary"
                .to_string()
        }
        // the joint's rate over its limit overflowed (a limit of 5e-324 deg/s): no scale
        (_, _) if speed_scale == 0.0 => {
            "the joint's rate is more than 1e308 times its limit, beyond any useful speed scale: raise the limit".to_string()
        }
        (_, Judged::Plan) => format!(
            "scaling the speed by {} (acceleration by {}) keeps every joint within its limits; set robot.auto_slow = true to replan so",
            fixed(speed_scale, 6),
            squared(speed_scale)
        ),
        (_, Judged::Scan) => format!(
            "scaling motion and transition speeds by {} (accelerations by {}) keeps every joint within its limits",
            fixed(speed_scale, 6),
            squared(speed_scale)
        ),
    };
    LimitError::JointLimit {
        violation: *violation,
        advice,
    }
}

/// The verdict on `checks`: a violated limit refuses; otherwise the report and the warnings
/// (wrist singularities, configuration changes).
pub fn judge(
    robot: &Robot,
    checks: &RobotChecks,
    judged: Judged,
    warnings: &mut Vec<String>,
) -> Result<RobotReport, LimitError> {
    if let Some(v) = &checks.first_violation {
        return Err(limit_error(v, checks.speed_scale, judged));
    }
    if checks.singular_ticks > 0 {
        let swing = match judged {
            Judged::Plan => ": J4 and J6 swing there",
            Judged::Scan => "",
        };
        warnings.push(format!(
            "{} ticks pass within {} deg of a wrist singularity (smallest |q5| {:.3} deg){swing}",
            checks.singular_ticks,
            checks.singularity_threshold_deg,
            checks.min_abs_q5_deg.unwrap_or(f64::NAN)
        ));
    }
    if checks.branch_changes > 0 {
        warnings.push(format!(
            "the arm changes configuration {} times (first at tick {})",
            checks.branch_changes,
            checks.first_branch_change_tick.unwrap_or(0)
        ));
    }
    Ok(RobotReport {
        robot: robot.params_summary(),
        checks: checks.clone(),
        fk_coplanarity_residual: None,
    })
}
