//! The robot module's error type.

/// Everything that can go wrong when building a [`Robot`](super::Robot) from its config or
/// following a plan through it.
///
/// Configuration errors name the TOML key (`robot.max_joint_velocity_deg_s[2]`); array indices
/// are 0-based as in TOML, and the joint number (1-based) is added where it helps.
/// A joint limit exceeded along a plan is *not* an error: it is recorded in
/// [`RobotChecks::first_violation`](super::RobotChecks::first_violation).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RobotError {
    /// More than one of `model`, `opw` and `urdf` is given, or none.
    #[error("robot: give exactly one of `model` (a preset name), `opw` (custom OPW parameters) or `urdf` (a URDF file), got {found}")]
    ModelSource {
        /// `"several"` or `"none"`.
        found: &'static str,
    },

    /// `urdf` names a file lieplan cannot use: unreadable, xacro, no six-joint chain, not OPW.
    #[error("robot.urdf = {file:?}: {error}")]
    Urdf {
        /// The file, as read (the config's folder joined with `robot.urdf`).
        file: String,
        /// What is wrong with it.
        error: super::urdf::UrdfError,
    },

    /// `model` names no preset.
    #[error("robot.model = {name:?} is not a known preset; known presets: {known}")]
    UnknownModel {
        /// The name given.
        name: String,
        /// Every preset name, comma separated.
        known: String,
    },

    /// A key holds a value lieplan refuses (not finite, out of range, inconsistent).
    #[error("{key} {reason}")]
    InvalidKey {
        /// The full key, e.g. `robot.joint_limits_deg[1]`.
        key: String,
        /// What is wrong, with the value received.
        reason: String,
    },

    /// A key that may be omitted for some presets is missing for this one.
    #[error("{key} is required for model {model:?}: {reason}")]
    MissingKey {
        /// The full key, e.g. `robot.joint_limits_deg`.
        key: &'static str,
        /// The model in use.
        model: String,
        /// Why it cannot be defaulted.
        reason: String,
    },

    /// The controller period given to [`Robot::follower`](super::Robot::follower).
    #[error("robot follower: period_s must be finite and > 0, got {}", crate::profile::number(*.period_s))]
    InvalidPeriod {
        /// The period received, s.
        period_s: f64,
    },

    /// Ticks must be given in order 0, 1, 2, ... without gaps.
    #[error("robot follower: got tick {tick}, expected tick {expected} (ticks run 0, 1, 2, ... without gaps)")]
    TickOutOfOrder {
        /// The tick received.
        tick: u64,
        /// The tick expected.
        expected: u64,
    },

    /// A pose with a NaN or infinite entry.
    #[error("tick {tick} (t = {t_s} s): the tool pose has a non-finite entry")]
    NonFinitePose {
        /// Tick index.
        tick: u64,
        /// Time of the tick, s.
        t_s: f64,
    },

    /// No joint solution reaches the tool pose of this tick.
    #[error(
        "tick {tick} (t = {t_s} s) at ({:.3}, {:.3}, {:.3}) mm is out of reach of {model}: {detail}",
        .position_mm[0], .position_mm[1], .position_mm[2]
    )]
    Unreachable {
        /// Tick index.
        tick: u64,
        /// Time of the tick, s.
        t_s: f64,
        /// Tool point in the platform frame, mm.
        position_mm: [f64; 3],
        /// Model name (preset name, or `custom`).
        model: String,
        /// Where the wrist centre lies against the arm's reach.
        detail: String,
    },

    /// Forward kinematics produced a non-finite pose (non-finite or astronomically large joints).
    #[error("forward kinematics failed for joints {joints_rad:?} rad: {reason}")]
    Forward {
        /// The joints given, rad.
        joints_rad: [f64; 6],
        /// rs-opw-kinematics' reason.
        reason: String,
    },
}
