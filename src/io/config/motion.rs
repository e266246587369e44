//! `[motion]`: the limits of the quantised trapezoid or s-curve, one schema for plan and scan.
//! The keys are declared once, in `motion_table!`; the plan's [`MotionConfig`] is that table
//! alone, and the scan's adds its angular speed limit (`scan::ScanMotionConfig`) and checks its
//! limits through [`MotionConfig::limits`].

use serde::{Deserialize, Serialize};

use super::checks::finite_positive;
use super::error::{ConfigError, KeyErrors};
use crate::profile::Limits;
use crate::tol;

/// Declares a `[motion]` table: the keys plan and scan share (`period_s`,
/// `max_velocity_mm_s`, `max_acceleration_mm_s2`, then the table's own keys, then `profile`,
/// `max_jerk_mm_s3`, `slowdown`), written once here. A table with keys of its own also gets
/// `motion()`, the shared keys as a [`MotionConfig`].
///
/// A macro rather than `#[serde(flatten)]`, which does not combine with
/// `deny_unknown_fields`: the derives and `serde` attributes are the caller's, and the keys
/// keep the order serde lists them in ("expected one of ...").
macro_rules! motion_table {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {}
    ) => {
        $crate::io::config::motion::motion_table!(@struct $(#[$meta])* $name {});
    };
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $($(#[$own_meta:meta])* pub $own:ident: $own_ty:ty,)+
        }
    ) => {
        $crate::io::config::motion::motion_table!(
            @struct $(#[$meta])* $name { $($(#[$own_meta])* pub $own: $own_ty,)+ }
        );

        impl $name {
            /// The keys shared with the plan's `[motion]`, whose checks
            /// ([`MotionConfig::limits`](crate::io::config::MotionConfig::limits)) they use.
            pub fn motion(&self) -> $crate::io::config::motion::MotionConfig {
                $crate::io::config::motion::MotionConfig {
                    period_s: self.period_s,
                    max_velocity_mm_s: self.max_velocity_mm_s,
                    max_acceleration_mm_s2: self.max_acceleration_mm_s2,
                    profile: self.profile,
                    max_jerk_mm_s3: self.max_jerk_mm_s3,
                    slowdown: self.slowdown,
                }
            }
        }
    };
    (
        @struct $(#[$meta:meta])* $name:ident {
            $($(#[$own_meta:meta])* pub $own:ident: $own_ty:ty,)*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            /// Controller period T, s.
            pub period_s: f64,
            /// Speed limit along the path, mm/s (a scan's: of the probe along its path on the
            /// scan lines).
            pub max_velocity_mm_s: f64,
            /// Acceleration limit along the path, mm/s² (a scan's: on the scan lines).
            pub max_acceleration_mm_s2: f64,
            $($(#[$own_meta])* pub $own: $own_ty,)*
            /// "trapezoid" (default) or "s-curve" (a scan's: on the lines and the transitions).
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub profile: Option<$crate::io::config::motion::ProfileKind>,
            /// Jerk limit along the path (a scan's: on the scan lines), mm/s³: required by (and
            /// only for) the s-curve.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub max_jerk_mm_s3: Option<f64>,
            /// How auto_slow slows the motion (a scan: a line that breaks a limit): "local"
            /// (default) or "whole-line".
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub slowdown: Option<$crate::io::config::motion::SlowdownKind>,
        }

        impl $name {
            /// `profile` and `slowdown` with their defaults filled in ("trapezoid", "local"),
            /// for the resolved `config.toml`.
            pub(crate) fn fill_motion_defaults(&mut self) {
                self.profile
                    .get_or_insert($crate::io::config::motion::ProfileKind::Trapezoid);
                self.slowdown.get_or_insert_with(Default::default);
            }
        }
    };
}
pub(crate) use motion_table;

motion_table! {
    /// `[motion]`: the limits of the quantised trapezoid or s-curve.
    #[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    pub struct MotionConfig {}
}

/// `motion.slowdown`: how a motion that breaks a limit is slowed.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum SlowdownKind {
    /// Only where the path needs it: a speed limit along the path from every constraint and
    /// the time-optimal profile under it (`profile/local.rs`).
    #[default]
    Local,
    /// The whole motion (a plan, or a scan line) uniformly slower: the speed limit scaled by
    /// one factor, the acceleration by its square (the rule before `local`, kept for
    /// comparison).
    WholeLine,
}

impl SlowdownKind {
    /// The name as the config writes it.
    pub fn name(&self) -> &'static str {
        match self {
            SlowdownKind::Local => "local",
            SlowdownKind::WholeLine => "whole-line",
        }
    }
}

/// `motion.profile`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ProfileKind {
    /// The paper's quantised trapezoid (eqs. 16-21).
    Trapezoid,
    /// The seven-phase jerk-limited profile, quantised the same way (`profile/scurve.rs`).
    SCurve,
}

impl MotionConfig {
    /// The profile limits, each checked finite and > 0 (the error names the key).
    pub fn limits(&self, errors: &KeyErrors<'_>) -> Result<Limits, ConfigError> {
        finite_positive(errors, "motion.period_s", self.period_s)?;
        finite_positive(errors, "motion.max_velocity_mm_s", self.max_velocity_mm_s)?;
        finite_positive(
            errors,
            "motion.max_acceleration_mm_s2",
            self.max_acceleration_mm_s2,
        )?;
        if self.period_s > tol::MAX_PERIOD_S {
            return Err(errors.at(
                "motion.period_s",
                format!(
                    "must be at most {} s, got {}",
                    tol::MAX_PERIOD_S,
                    crate::profile::number(self.period_s)
                ),
            ));
        }
        let max_jerk_mm_s3 = match (self.profile, self.max_jerk_mm_s3) {
            (None | Some(ProfileKind::Trapezoid), None) => None,
            (None | Some(ProfileKind::Trapezoid), Some(_)) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    "applies to profile = \"s-curve\" only (the trapezoid's jerk is unbounded at its corners)",
                ))
            }
            (Some(ProfileKind::SCurve), None) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    "is required with profile = \"s-curve\"",
                ))
            }
            (Some(ProfileKind::SCurve), Some(j)) if j.is_finite() && j > 0.0 => Some(j),
            (Some(ProfileKind::SCurve), Some(j)) => {
                return Err(errors.at(
                    "motion.max_jerk_mm_s3",
                    format!("must be a finite number > 0, got {}", crate::profile::number(j)),
                ))
            }
        };
        Ok(Limits {
            period_s: self.period_s,
            max_velocity_mm_s: self.max_velocity_mm_s,
            max_acceleration_mm_s2: self.max_acceleration_mm_s2,
            max_jerk_mm_s3,
        })
    }
}
