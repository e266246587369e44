//! Why a plan cannot be made: the errors of the layers below, each with its own message (the
//! file, line or config key at fault), and the refusals of the planner itself.

use crate::io::config::ConfigError;
use crate::io::points::PointsError;
use crate::orientation::Method;
use crate::path::PathError;
use crate::profile::ProfileError;
use crate::robot::RobotError;
use crate::so3::So3Error;

use super::verdict::LimitError;

/// Anything that stops [`Plan::new`](super::Plan::new) (writing has its own error,
/// [`WriteError`](crate::WriteError), which wraps this one).
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// A rotation given by the user is not a rotation.
    #[error(transparent)]
    So3(#[from] So3Error),
    /// The plan needs more ticks than [`crate::tol::MAX_TICKS`]: the config keys that make it
    /// so, then the count and why.
    #[error("{keys}: {message}")]
    TooManyTicks {
        /// The config keys at fault, comma-separated.
        keys: String,
        /// The count, the limit and why.
        message: String,
    },
    /// auto_slow's slowed profile has more ticks N than the caller's budget (e.g. the rows the
    /// plan's tables may hold, `LIEPLAN_MAX_PLAN_OUTPUT_MIB`), found before its dry run;
    /// `lieplan` reports it as the bytes cap's refusal.
    #[error(
        "robot.auto_slow: the slowed plan needs {ticks} ticks, more than the {max_ticks} allowed"
    )]
    OverTickBudget {
        /// The ticks N of the slowed profile.
        ticks: u64,
        /// The budget.
        max_ticks: u64,
    },
    /// auto_slow's slowing leaves no profile (joint limits so small that the slowed path
    /// speed is 0 or its duration infinite).
    #[error(
        "robot.auto_slow, robot.max_joint_velocity_deg_s, robot.max_joint_acceleration_deg_s2: slowed to keep the joints' limits, the plan has no profile ({profile}): joint limits this small cannot be kept"
    )]
    SlowedTooFar {
        /// The speed scale of the round that failed (1 in a round of local caps).
        scale: f64,
        /// The profile's refusal.
        profile: ProfileError,
    },
    /// The motion limits or the path length admit no profile.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The scan curve cannot be built or followed.
    #[error(transparent)]
    Path(#[from] PathError),
    /// A point file cannot be read.
    #[error(transparent)]
    Points(#[from] PointsError),
    /// The config is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The robot cannot follow the plan.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The plan exceeds a joint limit of the machine.
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// [`Plan::rival_ticks`](super::Plan::rival_ticks) of a method the plan does not compare.
    #[error("{method} is not compared in this plan (add it to orientation.compare)")]
    NotCompared {
        /// The method asked for.
        method: Method,
    },
}
