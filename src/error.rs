//! The library's error type: one variant per module, each carrying that module's typed error.

use thiserror::Error;

/// Anything that can stop a plan.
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
    /// The plan exceeds a limit of the machine.
    #[error(transparent)]
    Plan(#[from] crate::run::PlanError),
    /// A whole-blade scan cannot be planned.
    #[error(transparent)]
    Scan(#[from] crate::scan::ScanError),
    /// The report cannot be drawn.
    #[error(transparent)]
    Report(#[from] crate::report::ReportError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] crate::io::output::OutputError),
}
