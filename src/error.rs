//! The library's error type, at the top of the crate: it wraps the typed error of every layer
//! ([`PlanError`] of the planner, [`ScanError`] of scans, [`WriteError`] of the files, and the
//! errors of the layers below them), so a caller can `?` anything of lieplan into one type. No module imports it; each
//! returns its own.

use std::path::Path;

use thiserror::Error;

use crate::planner::{LimitError, PlanError};
use crate::scan::ScanError;
use crate::write::WriteError;

/// Anything that can stop a plan or a scan.
#[derive(Debug, Error)]
pub enum Error {
    /// A rotation given by the user is not a rotation.
    #[error(transparent)]
    So3(#[from] crate::so3::So3Error),
    /// The motion limits or the path length admit no profile.
    #[error(transparent)]
    Profile(#[from] crate::profile::ProfileError),
    /// The scan curve cannot be built or followed.
    #[error(transparent)]
    Path(#[from] crate::path::PathError),
    /// A point file cannot be read.
    #[error(transparent)]
    Points(#[from] crate::io::points::PointsError),
    /// The config is invalid.
    #[error(transparent)]
    Config(#[from] crate::io::config::ConfigError),
    /// The robot cannot follow the plan.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    /// The plan exceeds a joint limit of the machine.
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// The planner's own refusals ([`PlanError::NotCompared`]); its other errors come as the
    /// variants above.
    #[error(transparent)]
    Plan(PlanError),
    /// A whole-blade scan cannot be planned.
    #[error(transparent)]
    Scan(#[from] ScanError),
    /// The report cannot be drawn.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] crate::io::output::OutputError),
    /// Writing's own refusals ([`WriteError::WriterStopped`], a scan figure that cannot be
    /// drawn); its other errors come as the variants above.
    #[error(transparent)]
    Write(WriteError),
}

impl From<PlanError> for Error {
    /// The planner's error as the variant of the layer it came from.
    fn from(e: PlanError) -> Error {
        match e {
            PlanError::So3(e) => Error::So3(e),
            PlanError::Profile(e) => Error::Profile(e),
            PlanError::Path(e) => Error::Path(e),
            PlanError::Points(e) => Error::Points(e),
            PlanError::Config(e) => Error::Config(e),
            PlanError::Robot(e) => Error::Robot(e),
            PlanError::Limit(e) => Error::Limit(e),
            other => Error::Plan(other),
        }
    }
}

impl From<WriteError> for Error {
    /// The writer's error as the variant of the layer it came from.
    fn from(e: WriteError) -> Error {
        match e {
            WriteError::Plan(e) => Error::from(e),
            WriteError::Scan(e) => Error::Scan(e),
            WriteError::Report(e) => Error::Report(e),
            WriteError::Output(e) => Error::Output(e),
            other => Error::Write(other),
        }
    }
}

impl Error {
    /// The one line `lieplan plan`, `scan` and `demo` print after "error: ": the message, with
    /// what it is about named where the layer that failed cannot know it: a joint limit by its
    /// `robot.` key and joint (0-based index, as TOML arrays are written) in `config`, an
    /// unreachable tick by `config`'s `[robot]`, an output folder by `--out out`. Shared by
    /// the command line and the Python binding, so both say the same.
    pub fn blamed(&self, config: &Path, out: &Path) -> String {
        use crate::robot::{LimitKind, RobotError};
        let file = config.display();
        let limit = match self {
            Error::Limit(l) | Error::Scan(ScanError::Limit(l)) => Some(l),
            _ => None,
        };
        let unreachable = matches!(
            self,
            Error::Robot(RobotError::Unreachable { .. })
                | Error::Scan(ScanError::Robot(RobotError::Unreachable { .. }))
        );
        let output = matches!(self, Error::Output(_));
        // a key the input cannot meet ([cscan], a cap, an axis's limits): the key is named,
        // the file with it
        let grid = matches!(
            self,
            Error::Scan(
                ScanError::Grid { .. }
                    | ScanError::Budget { .. }
                    | ScanError::Key { .. }
                    | ScanError::AxisLimit { .. }
                    | ScanError::Sections { .. }
            ) | Error::Plan(PlanError::TooManyTicks { .. } | PlanError::SlowedTooFar { .. })
                | Error::Write(WriteError::TooLarge { .. })
        );
        match limit {
            Some(LimitError::JointLimit { violation, .. }) => {
                let key = match violation.kind {
                    LimitKind::Position => "joint_limits_deg",
                    LimitKind::Velocity => "max_joint_velocity_deg_s",
                    LimitKind::Acceleration => "max_joint_acceleration_deg_s2",
                };
                format!("{file}: robot.{key}[{}]: {self}", violation.joint - 1)
            }
            Some(LimitError::AutoSlowFailed { .. }) => format!("{file}: robot.auto_slow: {self}"),
            None if unreachable => format!("{file}: [robot]: {self}"),
            None if output => format!("--out {}: {self}", out.display()),
            None if grid => format!("{file}: {self}"),
            None => self.to_string(),
        }
    }
}
