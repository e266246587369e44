//! What planning a line gives ([`LinePlan`]), why it can fail ([`LineError`]), and the cuts the
//! robot asks of it ([`LineSlowing`], from `robot.auto_slow`).

use crate::profile::{Cut, Profile, ProfileError};
use crate::scan::error::SurfaceError;

/// A line's profile after the angular speed check.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlan {
    /// The profile actually planned.
    pub profile: Profile,
    /// Factor applied to the speed limit (the acceleration limit by its square); 1 when the
    /// line was not slowed down.
    pub speed_scale: f64,
    /// Largest tool angular speed over the ticks at full speed, rad/s.
    pub full_speed_angular_rad_s: f64,
    /// Probe arc length of the tick where it occurred, mm.
    pub full_speed_angular_at_mm: f64,
    /// Largest tool angular speed over the ticks as planned, rad/s (≤ the limit).
    pub angular_rad_s: f64,
    /// Largest | |q_k − q_{k−1}| − s_k | over the ticks as planned, mm: how closely the probe
    /// follows the trapezoid (chord against arc, and the table's error).
    pub max_step_error_mm: f64,
}

/// Why a line cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LineError {
    /// The surface has no normal somewhere on the line.
    #[error(transparent)]
    Surface(#[from] SurfaceError),
    /// No profile for the line's length and limits.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// No speed found that keeps the angular limit.
    #[error("no speed within {rounds} rounds keeps the angular speed within {} deg/s (last scale {scale:.3e})", crate::profile::fixed(*limit_deg_s, 3))]
    SlowdownFailed {
        rounds: usize,
        limit_deg_s: f64,
        scale: f64,
    },
    /// Slowing down did not slow the turning: the orientation changes by nearly a step.
    #[error("the tool orientation changes by nearly a step at {at_mm:.3} mm along the probe path: slowing the line further, to {scale:.3e} of its full speed, lowered its angular speed only from {from_deg_s:.3} to {to_deg_s:.3} deg/s (limit {} deg/s), so no speed keeps the limit; the fitted surface has a kink or a fold there (check the section's fit and its neighbours)", crate::profile::fixed(*limit_deg_s, 3))]
    OrientationStep {
        at_mm: f64,
        scale: f64,
        from_deg_s: f64,
        to_deg_s: f64,
        limit_deg_s: f64,
    },
}

/// How one line is slowed for the robot: caps along its probe path (local) and a factor on
/// its speed limit (whole-line; 1 when not slowed).
#[derive(Debug, Clone, PartialEq)]
pub struct LineSlowing {
    pub cuts: Vec<Cut>,
    pub scale: f64,
}

impl Default for LineSlowing {
    fn default() -> LineSlowing {
        LineSlowing {
            cuts: Vec::new(),
            scale: 1.0,
        }
    }
}

impl LineSlowing {
    /// True when the robot slowed the line.
    pub fn is_slowed(&self) -> bool {
        !self.cuts.is_empty() || self.scale < 1.0
    }
}
