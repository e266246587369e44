//! Whole-blade scans (issue 8): many sections, the probe normal to the surface, the robot base
//! stepping along its track and the blade turning on its rotary axis, planned as one
//! continuous tick sequence — the system of the paper's Section 1 and Fig. 1.
//!
//! A scan reads the measured sections, fits each (polynomial or spline, as `plan` does) and
//! plans one line per section, in parallel: the probe at normal incidence over the fitted
//! surface ([`surface`]: the normal from the section's tangent and the span direction between
//! neighbouring sections), its ticks on the quantised trapezoid along the probe's own path,
//! slowed down where the surface bends too sharply for the angular speed limit ([`line`](mod@line)).
//! The rotary angle and track position of each line are then chosen ([`axes`]), and the lines
//! are stitched in order, alternating direction, with retract, transit and approach legs
//! between them ([`legs`]), into `scan.csv`, followed by the robot and checked against every
//! limit ([`raster`]). Design notes and the example's figures: `docs/scan.md`.
//!
//! Units: mm, s and rad inside; deg where a name says so (the config, `scan.csv`'s rotary
//! columns, the summary's `_deg` keys).
//!
//! Files: `config.rs` (the TOML keys and their checks; `probe.rs` the `[probe]` keys and the
//! outside rule, `axes_config.rs` the `[track]` and `[rotary]` keys), `sections.rs` (the
//! measured sections read and fitted), `surface.rs`, `line.rs` (one line's probe path and
//! profile), `line_slowdown.rs`, `step_test.rs` (the slowdown's test for a step in the
//! orientation, which both rules run), `lines.rs` (every line planned, the axes placed, the legs
//! built), `axes.rs`, `axis_spline.rs` and `linked.rs` (the seven-axis linkage), `legs.rs`,
//! `raster.rs` (the stitched [`ScanTicks`]), `robot_slowdown.rs`, `planned.rs` ([`Scan`]),
//! `acquisition.rs` and `cscan/` (the C-scan's pulses and grid), `summary.rs` (the
//! `summary.json` types), `summarise.rs` (building it). The files are written by
//! `write/scan.rs`; the figures and page are drawn by `report/scan_*.rs`.

mod acquisition;
pub mod axes;
pub mod axes_config;
pub mod axis_spline;
pub mod config;
pub mod cscan;
pub mod legs;
pub mod line;
mod line_slowdown;
mod lines;
pub mod linked;
mod planned;
pub mod probe;
pub mod raster;
mod robot_slowdown;
mod sections;
mod step_test;
mod summarise;
pub mod summary;
pub mod surface;

use crate::io::config::ConfigError;
use crate::io::points::PointsError;
use crate::planner::LimitError;
use crate::profile::ProfileError;
use crate::robot::RobotError;

pub use crate::tick::{Phase, ScanTick};
pub use config::{ScanConfig, ScanSetup, XAxis};
pub use raster::{ScanTicks, SCAN_HEADER, SCAN_JOINT_COLUMNS};
pub use summary::ScanSummary;

use surface::SurfaceError;

/// Anything that stops a scan.
#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    /// The config is invalid (names the key).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A point file cannot be read (names the file and line).
    #[error(transparent)]
    Points(PointsError),
    /// A section cannot be fitted.
    #[error("{source_name}: {message}")]
    Fit {
        /// The file (and section) the points came from.
        source_name: String,
        /// Why.
        message: String,
    },
    /// The surface has no normal somewhere on a line.
    #[error("line {line} (section {section}): {source}")]
    Surface {
        line: usize,
        section: i64,
        #[source]
        source: SurfaceError,
    },
    /// A line cannot be planned.
    #[error("line {line} (section {section}): {message}")]
    Line {
        line: usize,
        section: i64,
        message: String,
    },
    /// An external axis cannot reach where a line needs it.
    #[error("{key}: {message}")]
    AxisLimit {
        /// The config key of the limit.
        key: &'static str,
        /// Which line needs what.
        message: String,
    },
    /// The C-scan grid cannot be built as `[cscan]` asks (names the key).
    #[error("{key}: {message}")]
    Grid {
        /// The config key at fault (`cscan.pitch_mm`, `cscan.index_mm`).
        key: &'static str,
        /// Why.
        message: String,
    },
    /// A leg's profile cannot be planned.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The robot cannot follow the scan.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A joint limit is exceeded.
    #[error(transparent)]
    Limit(#[from] LimitError),
}

pub use planned::Scan;
