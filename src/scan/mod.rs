//! Whole-blade scans: many sections, the probe normal to the surface, the robot base stepping
//! along its track and the blade turning on its rotary axis, planned as one continuous tick
//! sequence — the system of the paper's Section 1 and Fig. 1. [`Scan`] is the value: planned
//! and checked by [`Scan::new`], its ticks an iterator ([`Scan::ticks`]), its files written by
//! [`Scan::write`] only.
//!
//! A scan reads the measured sections, fits each (polynomial or spline, as `plan` does) and
//! plans one line per section, in parallel: the probe at normal incidence over the fitted
//! surface ([`surface`]: the normal from the section's tangent and the span direction between
//! neighbouring sections), its ticks on the quantised trapezoid along the probe's own path,
//! slowed down where the surface bends too sharply for the angular speed limit ([`line`](mod@line)).
//! The rotary angle and track position of each line are then chosen ([`axes`]), and the lines
//! are stitched in order, alternating direction, with retract, transit and approach legs
//! between them ([`legs`]), into `scan.csv`, followed by the robot and checked against every
//! limit ([`ticks`]). Design notes and the example's figures: `docs/scan.md`.
//!
//! Units: mm, s and rad inside; deg where a name says so (the config, `scan.csv`'s rotary
//! columns, the summary's `_deg` keys).
//!
//! The TOML keys and their checks are `io/config/` (`scan.rs` [`ScanConfig`], `probe.rs`,
//! `axes.rs`, `cscan.rs`), with the plan's. The layout mirrors the planner's (`planner/`),
//! bottom first; a file imports only from the ones above it in this list (`tests/layers.rs`,
//! `SCAN_FLOORS`, holds it):
//! - `error.rs`: [`ScanError`], [`SurfaceError`](error::SurfaceError); `caps.rs`: the caps
//!   on a scan's ticks, lines and tables' bytes ([`caps::ScanCaps`]).
//! - `checks.rs`: a measured maximum or range against its limit.
//! - `sections.rs`: the measured sections read and fitted; `surface.rs`: the surface between
//!   them; `index.rs`: lines interpolated between them at `cscan.index_mm`.
//! - `setup.rs`: [`ScanSetup`], a config prepared (sections fitted, axes and robot built).
//! - `axes/`: the external axes (`frames.rs` frames and positions, `spline.rs` the axis law's
//!   spline, `linked.rs` the seven-axis linkage's law and its speed caps).
//! - `line/`: one scan line (`geometry.rs` the probe's path, `probe_table.rs` its arc length,
//!   `orientation_step.rs`, `plan.rs`, `slowdown.rs` and `speed.rs` its speed plan and
//!   slowdown, `surface_arc.rs` and `pulser.rs` the pulser's caps, `link.rs` its linked axes,
//!   `tables.rs` its tables kept within the scan's budget or rebuilt, `one.rs` the line
//!   planned whole).
//! - `legs.rs`: retract, transit and approach between lines; `layout.rs`: the lines' ends,
//!   their axes placed, the legs built (the lines themselves are planned in parallel here, in
//!   `Scan::plan`).
//! - `cscan/`: the C-scan's pulses, spacing, grid and summary block; `budget.rs`: the scan's
//!   lines, ticks and bytes estimated from the lines' probe tables before any line is planned,
//!   against the caps; `reach.rs`: the first tool point within the robot's reach, checked
//!   before that.
//! - `ticks/`: the stitched [`ScanTicks`], the rows of `scan.csv` (`figure.rs` the tool's path
//!   kept for the raster figure, at most a bounded number of points).
//! - `slowdown.rs`: `robot.auto_slow` in a scan.
//! - `summary/`: the `summary.json` types (`json.rs`) and their building (`build.rs`).
//! - `mod.rs`: [`Scan`].
//!
//! The files are written by `write/scan.rs`; the figures and page are drawn by `report/scan_*.rs`.

pub mod axes;
mod budget;
pub mod caps;
pub mod checks;
pub mod cscan;
pub mod error;
mod index;
mod layout;
pub mod legs;
pub mod line;
mod reach;
mod sections;
mod setup;
mod shared_span;
mod slowdown;
pub mod summary;
pub mod surface;
pub mod ticks;

pub use error::{ScanError, SurfaceError};
pub use setup::ScanSetup;
pub use summary::ScanSummary;
pub use ticks::ScanTicks;

use std::sync::Arc;

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::io::config::ScanConfig;
use crate::planner::{judge, Judged};
use crate::robot::RobotReport;
use crate::tick::Phase;

use axes::LineAxes;
use budget::LineWork;
use cscan::grid::{self as acquisition, GridLine};
use cscan::{PulseLine, ScanPulses};
use layout::{build_legs, line_ends, place_axes};
use legs::Leg;
use line::one::{plan_one, prepare_table, Planned, Prepared, Tabled};
use line::surface_arc::SurfaceArc;
use line::{share_bytes, LineGeometry, LineSlowing, LineTables};
use slowdown::{slow_for_robot, ROBOT_ROUNDS};
use summary::build::summarise;
use surface::Surface;

/// A planned line, owned by the [`Scan`]: what [`Planned`] holds, less the borrowed surface.
#[derive(Debug, Clone)]
struct LineData {
    u_start: f64,
    u_end: f64,
    normal_sign: f64,
    x_sense: f64,
    /// Its tables, kept or rebuilt when its ticks or pulses are iterated (`line/tables.rs`).
    table: LineTables,
    profile: crate::profile::Profile,
    axes: LineAxes,
    /// With `[cscan]`: its surface arc table (when kept), place across the part and first tick.
    grid: Option<GridLine>,
}

/// A whole-blade scan, planned and checked: every line, every leg between lines, the axes, the
/// robot's verdict and the summary. Its ticks ([`Scan::ticks`]) are computed again each time
/// they are iterated (constant memory, the same values every time); files are written by
/// [`Scan::write`] only (in `write/`, the layer above the report).
#[derive(Debug)]
pub struct Scan {
    setup: ScanSetup,
    lines: Vec<LineData>,
    legs: Vec<Leg>,
    summary: ScanSummary,
    /// Tool points for the figure (part frame), by phase.
    pub(crate) figure_path: Vec<(Phase, Vec<Vector3<f64>>)>,
    /// The sum of the lines' mean outward normals: the side the figure is seen from.
    pub(crate) outside: Vector3<f64>,
}

impl Scan {
    /// Plans the scan of `config` (point files relative to the config's file): reads and fits
    /// every section, plans each line (in parallel), places the axes, builds the legs, runs
    /// every tick through the robot and every limit, and builds the summary. Writes nothing.
    ///
    /// # Errors
    /// Every refusal names its cause: the config key, the point file and line, the section,
    /// the tick; see [`ScanError`].
    pub fn new(config: &ScanConfig) -> Result<Scan, ScanError> {
        Scan::from_setup(config.prepare(&config.source)?)
    }

    /// [`Scan::new`], calling `line_planned(lines)` once per line as the lines are planned
    /// (from several threads; `lines` is how many there are in all): for a progress bar. The
    /// library itself never prints.
    pub fn with_progress(
        config: &ScanConfig,
        line_planned: &(dyn Fn(usize) + Sync),
    ) -> Result<Scan, ScanError> {
        Scan::plan(config.prepare(&config.source)?, line_planned)
    }

    /// [`Scan::new`] on a prepared setup (sections already fitted), for callers that build
    /// the sections in memory.
    ///
    /// # Errors
    /// As [`Scan::new`], less the config and point-file errors.
    #[doc(hidden)]
    pub fn from_setup(setup: ScanSetup) -> Result<Scan, ScanError> {
        Scan::plan(setup, &|_| {})
    }

    /// [`Scan::plan_unkeyed`], a surface without a normal named by the config key of the
    /// sections ([`ScanError::Sections`]) when the setup was read from a config.
    fn plan(setup: ScanSetup, line_planned: &(dyn Fn(usize) + Sync)) -> Result<Scan, ScanError> {
        let key = setup.resolved_config.as_ref().map(|c| {
            if c.sections.files.is_some() {
                "sections.files"
            } else {
                "sections.points"
            }
        });
        Scan::plan_unkeyed(setup, line_planned).map_err(|e| match (e, key) {
            (e @ ScanError::Surface { .. }, Some(key)) => ScanError::Sections {
                key,
                source: Box::new(e),
            },
            (e, _) => e,
        })
    }

    fn plan_unkeyed(
        mut setup: ScanSetup,
        line_planned: &(dyn Fn(usize) + Sync),
    ) -> Result<Scan, ScanError> {
        let caps = caps::ScanCaps::from_env()?;
        // cscan.index_mm: the lines at that spacing, interpolated between the measured sections
        let measured_sections = setup.sections.len();
        if let (Some(c), true) = (setup.cscan, setup.sections.len() >= 2) {
            if let Some(index_mm) = c.index_mm {
                setup.sections =
                    index::interpolate(&setup.sections, index_mm, &setup.fit_spec, &caps, &c)?;
            }
        }
        if let Some(c) = &setup.cscan {
            acquisition::check_pulse_count(&setup.sections, c)?;
        }
        let n = setup.sections.len();
        if n < 2 {
            return Err(ScanError::Line {
                line: 0,
                section: setup.sections.first().map_or(0, |s| s.id),
                message: "the surface normal needs at least 2 sections".to_string(),
            });
        }
        let surface = Surface::of_sections(&setup.sections);
        let ends = line_ends(&setup);
        // a standoff beyond the robot's reach, before the lines' tables are built (reach.rs)
        reach::check(&setup, surface, ends[0])?;
        // each line's side and probe table, then the scan's size from them, before any line
        // is planned (budget.rs): the first refusal in scan order
        // a scan of many lines is estimated first on a few points of each (budget.rs): their
        // tables took 93-105 s to build at 90,254 lines before the estimate refused them
        budget::sketched(&setup, surface, &ends, &caps, measured_sections)?;
        // the track's reference reads every section: once, not once a line (O(lines²))
        let reference_mm = line::link::unrotated_reference(&setup);
        // each line keeps its tables within its share of the budget (line/tables.rs)
        let share = share_bytes(caps.tables_bytes, n);
        let tabled: Vec<Result<Tabled<'_>, ScanError>> = ends
            .par_iter()
            .enumerate()
            .map(|(i, e)| prepare_table(&setup, surface, share, i, *e))
            .collect();
        let tabled: Vec<Tabled<'_>> = tabled.into_iter().collect::<Result<_, _>>()?;
        // the estimate on the tables alone, before the linked axes' laws sample every probe
        // path every 0.1 mm (their memory and time grow with it, as a standoff of 1e6 mm
        // does); a lower bound, as the linked rotary's turning is not yet known
        let work: Vec<LineWork> = tabled.iter().map(|t| LineWork::tabled(&setup, t)).collect();
        budget::check(&setup, &work, &caps, measured_sections)?;
        let linked = setup.rotary.as_ref().is_some_and(|r| r.linked())
            || setup.track.as_ref().is_some_and(|t| t.linked());
        if linked {
            // every line's linked axes at its ends, before any line's laws sample its probe
            // path (a track limit broken at a line's start took 46-103 s to be refused)
            let ends: Vec<Result<(), ScanError>> = tabled
                .par_iter()
                .map(|t| t.check_ends(&setup, reference_mm))
                .collect();
            ends.into_iter().collect::<Result<Vec<()>, _>>()?;
        }
        let prepared: Vec<Result<Prepared<'_>, ScanError>> = tabled
            .into_par_iter()
            .map(|t| t.link(&setup, reference_mm))
            .collect();
        let prepared: Vec<Prepared<'_>> = prepared.into_iter().collect::<Result<_, _>>()?;
        if linked {
            // again with the turning relative to the robot base the linked rotary leaves
            let work: Vec<LineWork> = prepared.iter().map(LineWork::prepared).collect();
            budget::check(&setup, &work, &caps, measured_sections)?;
        }
        let mut slowing = vec![LineSlowing::default(); n];
        let auto_slow = setup.robot.as_ref().filter(|r| r.auto_slow());
        let mut round = 0;
        let (planned, axes_at, mut warnings, legs) = loop {
            // every line planned, then the first refusal in scan order: rayon's own Result
            // collect returns whichever error a thread meets first, so the message changed
            // from run to run. Lines the robot did not slow plan as they did the round before.
            let planned: Vec<Result<Planned<'_>, ScanError>> = prepared
                .par_iter()
                .enumerate()
                .map(|(i, p)| {
                    let p = plan_one(&setup, p, &slowing[i]);
                    if round == 0 {
                        line_planned(n);
                    }
                    p
                })
                .collect();
            let planned: Vec<Planned<'_>> = planned.into_iter().collect::<Result<_, _>>()?;
            let (axes_at, warnings) = place_axes(&setup, &planned)?;
            let legs = build_legs(&setup, &planned, &axes_at)?;
            // robot.auto_slow: slow the lines whose ticks break a joint limit, and again
            match auto_slow {
                Some(robot) if round < ROBOT_ROUNDS => {
                    let refs = line_refs(&setup, &planned, &axes_at);
                    if !slow_for_robot(&setup, robot, refs, &legs, &mut slowing, round)? {
                        break (planned, axes_at, warnings, legs);
                    }
                    round += 1;
                }
                _ => break (planned, axes_at, warnings, legs),
            }
        };
        let line_refs = line_refs(&setup, &planned, &axes_at);
        if round > 0 {
            let slowed = slowing.iter().filter(|s| s.is_slowed()).count();
            warnings.push(format!(
                "auto_slow: {slowed} line{} slowed ({}) so that every joint stays within its limits, in {round} round{}",
                if slowed == 1 { "" } else { "s" },
                setup.slowdown.name(),
                if round == 1 { "" } else { "s" },
            ));
        }
        let st = ticks::ticks(&setup, setup.robot.as_ref(), line_refs, &legs)?.finish()?;
        // the robot: refuse a plan that exceeds a joint limit, warn about the rest
        let robot: Option<RobotReport> = match (&setup.robot, &st.robot) {
            (Some(robot), Some(checks)) => Some(judge(robot, checks, Judged::Scan, &mut warnings)?),
            _ => None,
        };
        let mut summary = summarise(&setup, &planned, &axes_at, &legs, &st, robot, warnings);
        let grid = match &setup.cscan {
            Some(c) => {
                let first: Vec<u64> = st.lines.iter().map(|l| l.first).collect();
                let grid =
                    acquisition::measure(&setup, c, &planned, &axes_at, &first, measured_sections)?;
                summary
                    .warnings
                    .extend(cscan::summary::warnings(&grid.summary));
                summary.cscan = Some(grid.summary.clone());
                Some(grid)
            }
            None => None,
        };
        // the pairs' spacings are in the summary (the coverage map draws it): not kept
        let mut grid_lines: Vec<Option<GridLine>> = match grid {
            Some(g) => g.lines.into_iter().map(Some).collect(),
            None => vec![None; planned.len()],
        };
        let outside = planned
            .iter()
            .map(|p| p.table.facts.mean_normal)
            .sum::<Vector3<f64>>();
        let lines: Vec<LineData> = planned
            .into_iter()
            .zip(&axes_at)
            .zip(grid_lines.iter_mut())
            .map(|((p, a), g)| LineData {
                grid: g.take(),
                u_start: p.geometry.u_start,
                u_end: p.geometry.u_end,
                normal_sign: p.geometry.normal_sign,
                x_sense: p.geometry.x_sense,
                table: p.table,
                profile: p.plan.profile,
                axes: a.clone(),
            })
            .collect();
        Ok(Scan {
            setup,
            lines,
            legs,
            summary,
            figure_path: st.figure_path,
            outside,
        })
    }

    /// The typed summary; `summary.json` is its serialisation.
    pub fn summary(&self) -> &ScanSummary {
        &self.summary
    }

    /// What the config became: sections, limits, probe, axes, robot.
    #[doc(hidden)]
    pub fn setup(&self) -> &ScanSetup {
        &self.setup
    }

    /// Ticks of the whole scan: the rows of `scan.csv`.
    pub fn len(&self) -> usize {
        usize::try_from(self.summary.ticks).unwrap_or(usize::MAX)
    }

    /// Never true: a planned scan has at least two lines of ticks.
    pub fn is_empty(&self) -> bool {
        self.summary.ticks == 0
    }

    /// Every tick of the scan in order, with the robot's joints when one is configured:
    /// exactly the values of `scan.csv`.
    pub fn ticks(&self) -> ScanTicks<'_> {
        let surface = Surface::of_sections(&self.setup.sections);
        let lines = self
            .lines
            .iter()
            .enumerate()
            .map(|(index, l)| ticks::LineRef {
                geometry: self.geometry(surface, index, l),
                table: l.table.clone(),
                profile: l.profile.clone(),
                section_id: self.setup.sections[index].id,
                axes: l.axes.clone(),
            })
            .collect();
        match ticks::ticks(&self.setup, self.setup.robot.as_ref(), lines, &self.legs) {
            Ok(t) => t.without_figure(),
            Err(e) => ticks::ScanTicks::failed(&self.setup, e),
        }
    }

    /// Every pulse of the C-scan in order (none without `[cscan]`): exactly the rows of
    /// `triggers.csv`, computed again each time (constant memory).
    #[doc(hidden)]
    pub fn pulses(&self) -> ScanPulses<'_> {
        let surface = Surface::of_sections(&self.setup.sections);
        let Some(c) = &self.setup.cscan else {
            return ScanPulses::new(
                Box::new(std::iter::empty()),
                1.0,
                self.setup.limits.period_s,
            );
        };
        // each line's tables when its pulses start: kept, or built then (line/tables.rs)
        let lines = self.lines.iter().enumerate().filter_map(move |(index, l)| {
            let g = l.grid.as_ref()?;
            let geometry = self.geometry(surface, index, l);
            let line = l.table.probe(&geometry).map(|table| {
                let arc = match &g.arc {
                    Some(a) => Arc::clone(a),
                    None => Arc::new(SurfaceArc::build(&geometry, &table)),
                };
                PulseLine {
                    geometry,
                    table,
                    arc,
                    profile: l.profile.clone(),
                    line: index,
                    v_mm: g.v_mm,
                    first_tick: g.first_tick,
                    axes: l.axes.clone(),
                }
            });
            Some(line)
        });
        ScanPulses::new(Box::new(lines), c.pitch_mm, self.setup.limits.period_s)
    }

    fn geometry<'a>(
        &'a self,
        surface: Surface<'a>,
        index: usize,
        l: &LineData,
    ) -> LineGeometry<'a> {
        LineGeometry {
            surface,
            index,
            u_start: l.u_start,
            u_end: l.u_end,
            normal_sign: l.normal_sign,
            x_sense: l.x_sense,
            probe: self.setup.probe,
        }
    }
}

/// The planned lines as the stitch needs them.
fn line_refs<'a>(
    setup: &ScanSetup,
    planned: &'a [Planned<'a>],
    axes_at: &[LineAxes],
) -> Vec<ticks::LineRef<'a>> {
    planned
        .iter()
        .zip(axes_at)
        .enumerate()
        .map(|(i, (p, a))| ticks::LineRef {
            geometry: p.geometry,
            table: p.table.clone(),
            profile: p.plan.profile.clone(),
            section_id: setup.sections[i].id,
            axes: a.clone(),
        })
        .collect()
}
