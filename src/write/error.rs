//! Why a folder cannot be written: the plan or scan refused in the same pass, a file that
//! cannot be written, a figure that cannot be drawn.

use crate::io::output::OutputError;
use crate::planner::PlanError;
use crate::report::ReportError;
use crate::scan::ScanError;

/// Anything that stops [`Plan::write`](crate::Plan::write),
/// [`Plan::new_and_write`](crate::Plan::new_and_write) or [`Scan::write`](crate::Scan::write).
/// The folder is then left as it was.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The plan is refused ([`Plan::new_and_write`](crate::Plan::new_and_write) plans while it
    /// writes), or its ticks stop while they are written.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The scan's ticks or pulses stop while they are written.
    #[error(transparent)]
    Scan(#[from] ScanError),
    /// The plan's report cannot be drawn.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// The folder cannot be used or a file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// A plan's tables would take more bytes than their cap allows
    /// (`LIEPLAN_MAX_PLAN_OUTPUT_MIB`, `scan::caps`), checked before any file is created; or
    /// the variable is set but not a whole number > 0. Names the config keys (or the
    /// variable) at fault, then how much and why.
    #[error("{keys}: {message}")]
    TooLarge {
        /// The config keys (or the environment variable) at fault, comma-separated.
        keys: String,
        /// How much, against which cap, and why.
        message: String,
    },
    /// A writer thread stopped early (its own I/O error is reported instead).
    #[error("an output writer stopped before the plan was complete")]
    WriterStopped,
    /// The scan's raster figure cannot be drawn.
    #[error("figures/raster.svg: {0}")]
    ScanFigure(String),
    /// The scan's coverage map cannot be drawn.
    #[error("figures/coverage.svg: {0}")]
    CoverageFigure(String),
    /// A scan time plot (`figures/scan-*.svg`) cannot be drawn.
    #[error("the scan's time plots: {0}")]
    TimePlot(String),
}
