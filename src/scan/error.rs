//! The errors of a scan: [`ScanError`], anything that stops a scan, and [`SurfaceError`], why
//! the surface between the sections has no normal at a point. The bottom of `scan/`: every
//! file of the scan may return them.

use crate::io::config::ConfigError;
use crate::io::points::PointsError;
use crate::planner::LimitError;
use crate::profile::ProfileError;
use crate::robot::RobotError;

/// Anything that stops a scan.
#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    /// The config is invalid (names the key).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A point file cannot be read (names the file and line).
    #[error(transparent)]
    Points(PointsError),
    /// A config key's value does not work with the input (names the key; the CLI adds the
    /// config file).
    #[error("{key}: {message}")]
    Key {
        /// The config key at fault (`sections.smoothing`).
        key: &'static str,
        /// Why.
        message: String,
    },
    /// A section cannot be fitted.
    #[error("{source_name}: {message}")]
    Fit {
        /// The file (and section) the points came from.
        source_name: String,
        /// Why.
        message: String,
    },
    /// The surface has no normal somewhere on a line (from a scan read from a config, as
    /// [`ScanError::Sections`]).
    #[error("line {line} (section {section}): {source}")]
    Surface {
        /// Index of the line in scan order.
        line: usize,
        /// Section id of the line (as in `summary.json`'s `lines`).
        section: i64,
        /// Where and why the normal fails.
        #[source]
        source: SurfaceError,
    },
    /// A [`ScanError::Surface`] of a scan read from a config: the surface between the
    /// sections that config key lists (`sections.files`, `sections.points`) has no normal
    /// (sections that nearly coincide, or the same points in another order); the CLI adds
    /// the config file.
    #[error("{key}: {source}")]
    Sections {
        /// The config key of the sections.
        key: &'static str,
        /// The [`ScanError::Surface`].
        #[source]
        source: Box<ScanError>,
    },
    /// A line cannot be planned.
    #[error("line {line} (section {section}): {message}")]
    Line {
        /// Index of the line in scan order.
        line: usize,
        /// Section id of the line (as in `summary.json`'s `lines`).
        section: i64,
        /// Why.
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
    /// The scan (or one of its lines or legs) needs more ticks, lines or output than its cap
    /// allows: the config keys that make it so, then how much and the cap
    /// (docs/hardening.md, "work within bounds").
    #[error("{keys}: {message}")]
    Budget {
        /// The config keys (or the environment variable) at fault, comma-separated.
        keys: String,
        /// How much, against which cap, and why.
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

/// Why the surface has no normal at a point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SurfaceError {
    /// The normal plane of section `section` at u does not cross section `neighbour`.
    #[error("the normal plane of section index {section} at u = {u} mm does not cross section index {neighbour} (sections must be roughly parallel curves, ordered along the span)")]
    NoCrossing {
        /// Index of the section, in span order from 0.
        section: usize,
        /// Index of the section its normal plane misses.
        neighbour: usize,
        /// Parameter on `section`, mm.
        u: f64,
    },
    /// The span direction is along the section's tangent, or a derivative vanished.
    #[error("section index {section} at u = {u} mm: {what}")]
    Degenerate {
        /// Index of the section, in span order from 0.
        section: usize,
        /// Parameter on the section, mm.
        u: f64,
        /// What vanished or lined up.
        what: &'static str,
    },
    /// A section and its neighbour lie in one plane: every point of each shares one span
    /// position, so the surface between them has no span direction out of that plane (found
    /// once a line of theirs could not be planned: `shared_span.rs`).
    #[error("{0}")]
    OnePlane(Box<SharedPlane>),
}

/// Two neighbouring sections in one plane ([`SurfaceError::OnePlane`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{} and {} lie in one plane (normal [{}], {:.3} mm along it{}): every point of each shares one span position, so the surface between them has no span direction out of that plane and {effect} (give each section its own span position)",
    sources[0],
    sources[1],
    direction(normal),
    offset_mm,
    how_many(*in_plane, *sections)
)]
pub struct SharedPlane {
    /// Index of the section of the line, in span order from 0.
    pub section: usize,
    /// Index of the neighbour in its plane.
    pub neighbour: usize,
    /// Where the two came from (`file, section 12`), in span order.
    pub sources: [String; 2],
    /// The plane's unit normal (its largest component positive).
    pub normal: [f64; 3],
    /// The plane's distance from the origin along the normal, mm.
    pub offset_mm: f64,
    /// How many of the scan's sections lie in the plane.
    pub in_plane: usize,
    /// How many sections the scan has.
    pub sections: usize,
    /// What the line met there (its normals across `probe.outside`, or a step).
    pub effect: &'static str,
}

/// A unit direction as `1.000, 0.000, 0.000` (round-off below 5e-4 printed as 0, not -0.000).
fn direction(v: &[f64; 3]) -> String {
    v.iter()
        .map(|&x| format!("{:.3}", if x.abs() < 5e-4 { 0.0 } else { x }))
        .collect::<Vec<_>>()
        .join(", ")
}

/// "; so do all 50 sections" when more than the two lie in the plane.
fn how_many(in_plane: usize, sections: usize) -> String {
    match in_plane {
        n if n <= 2 => String::new(),
        n if n == sections => format!("; so do all {n} sections"),
        n => format!("; so do {n} of the {sections} sections"),
    }
}

impl From<PointsError> for ScanError {
    fn from(e: PointsError) -> Self {
        ScanError::Points(e)
    }
}
