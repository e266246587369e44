//! The rate limits a run was planned under, read back from its folder ([`RunFolder`]): the
//! path's from its resolved `config.toml` (`[motion]`, a scan's `[transitions]`, the jerks of
//! an s-curve), the track's and the rotary's from the same file, the joints' from
//! `summary.json` (`robot.max_joint_velocity_deg_s`, `robot.max_joint_acceleration_deg_s2`:
//! what a preset's, a URDF's or the config's limits came to). The stop ramp
//! ([`super::ramp`]) keeps them.
//!
//! Units: mm/s, mm/s², mm/s³ for the path and the track; deg/s, deg/s² for the joints and the
//! rotary. A limit that is not finite and positive is refused: the run was planned under it,
//! so the folder is not what lieplan wrote.

use serde::Deserialize;

use crate::io::config::{Config, ProfileKind, ScanConfig, CONFIG_FILE};
use crate::io::output::run::{RunFolder, RunFolderError, RunKind};

use super::ramp::{Rates, RunLimits};

/// Why a folder's limits cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum LimitsError {
    /// A file of the folder cannot be read.
    #[error(transparent)]
    Folder(#[from] RunFolderError),
    /// A file does not say what the run was planned under.
    #[error("{file}: {message}")]
    File {
        /// The file's path.
        file: String,
        /// What is wrong.
        message: String,
    },
}

/// What `summary.json` says of the arm's limits.
#[derive(Deserialize)]
struct Summary {
    robot: Option<SummaryRobot>,
}

#[derive(Deserialize)]
struct SummaryRobot {
    model: String,
    joint_limits_deg: [[f64; 2]; 6],
    max_joint_velocity_deg_s: [f64; 6],
    max_joint_acceleration_deg_s2: Option<[f64; 6]>,
}

impl RunLimits {
    /// The limits of the run in `folder`.
    ///
    /// # Errors
    /// [`LimitsError`]: a file missing or changed (the manifest), not parsed, or a limit not
    /// finite and positive.
    pub fn of_folder(folder: &RunFolder) -> Result<RunLimits, LimitsError> {
        let config_path = folder.path().join(CONFIG_FILE);
        let config_name = config_path.display().to_string();
        let text = folder.read_text(CONFIG_FILE)?;
        let bad = |file: &str, message: String| LimitsError::File {
            file: file.to_string(),
            message,
        };
        let rate = |key: &str, v: Option<f64>| -> Result<Option<f64>, LimitsError> {
            match v {
                Some(v) if !(v.is_finite() && v > 0.0) => Err(bad(
                    &config_name,
                    format!("{key} = {v} is not a limit lieplan planned under"),
                )),
                v => Ok(v),
            }
        };
        // `[motion]`'s path limits (a plan's and a scan's tables have the same keys)
        let line = |v: f64, a: f64, j: Option<f64>, profile: Option<ProfileKind>| {
            Ok::<Rates, LimitsError>(Rates {
                velocity: rate("motion.max_velocity_mm_s", Some(v))?,
                acceleration: rate("motion.max_acceleration_mm_s2", Some(a))?,
                jerk: rate(
                    "motion.max_jerk_mm_s3",
                    j.filter(|_| profile == Some(ProfileKind::SCurve)),
                )?,
            })
        };
        let mut limits = RunLimits::unlimited();
        match folder.kind() {
            RunKind::Plan => {
                let c = Config::parse(&text, &config_path)
                    .map_err(|e| bad(&config_name, e.to_string()))?;
                let m = &c.motion;
                limits.path_line = line(
                    m.max_velocity_mm_s,
                    m.max_acceleration_mm_s2,
                    m.max_jerk_mm_s3,
                    m.profile,
                )?;
                limits.path_other = limits.path_line;
            }
            RunKind::Scan => {
                let c = ScanConfig::parse(&text, &config_path)
                    .map_err(|e| bad(&config_name, e.to_string()))?;
                let m = &c.motion;
                let s_curve = m.profile == Some(ProfileKind::SCurve);
                let t = &c.transitions;
                limits.path_line = line(
                    m.max_velocity_mm_s,
                    m.max_acceleration_mm_s2,
                    m.max_jerk_mm_s3,
                    m.profile,
                )?;
                limits.path_other = Rates {
                    velocity: rate(
                        "transitions.max_velocity_mm_s",
                        Some(t.max_velocity_mm_s.unwrap_or(m.max_velocity_mm_s)),
                    )?,
                    acceleration: rate(
                        "transitions.max_acceleration_mm_s2",
                        Some(t.max_acceleration_mm_s2.unwrap_or(m.max_acceleration_mm_s2)),
                    )?,
                    jerk: rate(
                        "transitions.max_jerk_mm_s3",
                        t.max_jerk_mm_s3.or(m.max_jerk_mm_s3).filter(|_| s_curve),
                    )?,
                };
                limits.has_track = c.track.is_some();
                limits.has_rotary = c.rotary.is_some();
                if let Some(track) = &c.track {
                    limits.track = Rates {
                        velocity: rate("track.max_velocity_mm_s", Some(track.max_velocity_mm_s))?,
                        acceleration: rate(
                            "track.max_acceleration_mm_s2",
                            track.max_acceleration_mm_s2,
                        )?,
                        jerk: None,
                    };
                }
                if let Some(rotary) = &c.rotary {
                    limits.rotary = Rates {
                        velocity: rate(
                            "rotary.max_velocity_deg_s",
                            Some(rotary.max_velocity_deg_s),
                        )?,
                        acceleration: rate(
                            "rotary.max_acceleration_deg_s2",
                            rotary.max_acceleration_deg_s2,
                        )?,
                        jerk: None,
                    };
                }
            }
        }
        let summary_name = folder.path().join("summary.json").display().to_string();
        let summary: Summary =
            serde_json::from_str(&folder.read_text("summary.json")?).map_err(|e| {
                bad(
                    &summary_name,
                    format!("no robot limits lieplan can read: {e}"),
                )
            })?;
        if let Some(robot) = summary.robot {
            if robot
                .joint_limits_deg
                .iter()
                .flatten()
                .any(|v| !v.is_finite())
            {
                return Err(bad(
                    &summary_name,
                    "robot.joint_limits_deg holds a value that is not finite".to_string(),
                ));
            }
            limits.joint_limits_deg = robot.joint_limits_deg;
            limits.model = Some(robot.model.clone());
            for j in 0..6 {
                let key = format!("robot.max_joint_velocity_deg_s[{j}]");
                let velocity = robot.max_joint_velocity_deg_s[j];
                let acceleration = robot.max_joint_acceleration_deg_s2.map(|a| a[j]);
                let check = |key: &str, v: Option<f64>| match v {
                    Some(v) if !(v.is_finite() && v > 0.0) => Err(bad(
                        &summary_name,
                        format!("{key} = {v} is not a limit lieplan planned under"),
                    )),
                    v => Ok(v),
                };
                limits.joints[j] = Rates {
                    velocity: check(&key, Some(velocity))?,
                    acceleration: check(
                        &format!("robot.max_joint_acceleration_deg_s2[{j}]"),
                        acceleration,
                    )?,
                    jerk: None,
                };
            }
        }
        Ok(limits)
    }
}
