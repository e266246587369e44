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
//! Files: `config.rs` (the TOML keys and their checks), `surface.rs`, `line.rs`, `axes.rs`,
//! `legs.rs`, `raster.rs` (stitch and CSV rows), `summary.rs` (`summary.json`), `figure.rs`
//! (`figures/raster.svg`).

pub mod axes;
pub mod config;
pub mod figure;
pub mod legs;
pub mod line;
pub mod raster;
pub mod report;
pub mod summary;
pub mod surface;

use std::collections::BTreeMap;
use std::fmt;
use std::io::IsTerminal;
use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use nalgebra::Vector3;
use rayon::prelude::*;

use crate::io::config::ConfigError;
use crate::io::csv::RowWriter;
use crate::io::output::{OutputDir, OutputError};
use crate::io::points::PointsError;
use crate::planner::{judge, Judged, LimitError, WriteOptions};
use crate::profile::ProfileError;
use crate::robot::{RobotError, RobotReport};

pub use crate::tick::{Phase, ScanTick};
pub use config::{ScanConfig, ScanSetup, XAxis};
pub use raster::{ScanTicks, SCAN_HEADER, SCAN_JOINT_COLUMNS};
pub use summary::ScanSummary;

use legs::{AxesAt, Leg, Motion};
use line::{LineGeometry, LinePlan, ProbeSample, ProbeTable};
use summary::{Checks, FitInfo, LineSummary, RateCheck, Slowdown, TransitionSummary};
use surface::{Surface, SurfaceError, Warm};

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
    /// A leg's profile cannot be planned.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// The robot cannot follow the scan.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A joint limit is exceeded.
    #[error(transparent)]
    Limit(#[from] LimitError),
    /// An output file cannot be written.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The figure cannot be drawn.
    #[error("figures/raster.svg: {0}")]
    Figure(String),
}

/// One line, planned.
struct Planned<'a> {
    geometry: LineGeometry<'a>,
    table: ProbeTable,
    plan: LinePlan,
    start: ProbeSample,
    end: ProbeSample,
    against_outside: usize,
    slowdown_point: Option<Vector3<f64>>,
    travel: i8,
}

/// Samples used to decide which way the normal faces.
const ORIENTATION_SAMPLES: usize = 65;

fn plan_one<'a>(
    setup: &ScanSetup,
    surface: Surface<'a>,
    index: usize,
    (u_start, u_end, x_sense, travel): (f64, f64, f64, i8),
) -> Result<Planned<'a>, ScanError> {
    let id = setup.sections[index].id;
    let surface_err = |e: SurfaceError| ScanError::Surface {
        line: index,
        section: id,
        source: e,
    };
    // which way is out: the majority, weighted, of samples along the line
    let mut geometry = LineGeometry {
        surface,
        index,
        u_start,
        u_end,
        normal_sign: 1.0,
        x_sense,
        probe: setup.probe,
    };
    let mut warm = Warm::default();
    let big_v = geometry.parameter_length();
    let mut votes = Vec::with_capacity(ORIENTATION_SAMPLES);
    for j in 0..ORIENTATION_SAMPLES {
        let v = big_v * j as f64 / (ORIENTATION_SAMPLES - 1) as f64;
        let sp = surface
            .point(index, u_start + geometry.direction() * v, &mut warm)
            .map_err(surface_err)?;
        let towards = setup.probe.outside.towards(&sp.position);
        votes.push(sp.normal.dot(&towards) / towards.norm().max(f64::MIN_POSITIVE));
    }
    let total: f64 = votes.iter().sum();
    if total.is_nan() || total.abs() <= 1e-9 {
        return Err(ScanError::Line {
            line: index,
            section: id,
            message: "probe.outside cannot tell the outside from the inside here: the normals lie across it".to_string(),
        });
    }
    geometry.normal_sign = total.signum();
    let against_outside = votes
        .iter()
        .filter(|v| *v * geometry.normal_sign < 0.0)
        .count();
    let table = ProbeTable::build(&geometry).map_err(surface_err)?;
    let plan = line::plan_line(
        &geometry,
        &table,
        &setup.limits,
        setup.max_angular_velocity_rad_s,
    )
    .map_err(|e| match e {
        line::LineError::Surface(s) => surface_err(s),
        other => ScanError::Line {
            line: index,
            section: id,
            message: other.to_string(),
        },
    })?;
    let mut cursor = line::LineCursor::new(geometry, &table);
    let start = cursor.at(0.0).map_err(surface_err)?;
    // the end exactly as the stitch reaches it: through every tick of the profile
    let mut end = start;
    for k in 1..=plan.profile.n() {
        end = cursor
            .at(plan.profile.distance_mm(k))
            .map_err(surface_err)?;
    }
    let slowdown_point = if plan.speed_scale < 1.0 {
        let mut c = line::LineCursor::new(geometry, &table);
        Some(
            c.at(plan.full_speed_angular_at_mm)
                .map_err(surface_err)?
                .surface
                .position,
        )
    } else {
        None
    };
    Ok(Planned {
        geometry,
        table,
        plan,
        start,
        end,
        against_outside,
        slowdown_point,
        travel,
    })
}

/// Start and end parameters, x sense and travel sign (+1 along the first line) of every line:
/// the first line starts at its end nearer `start_near_mm` (else its first measured point);
/// line i runs along the first line's direction for even i and against it for odd i.
fn line_ends(setup: &ScanSetup) -> Vec<(f64, f64, f64, i8)> {
    let first = &setup.sections[0];
    let (d0, d1) = first.curve.domain();
    let near = setup
        .start_near_mm
        .or_else(|| first.points.first().copied())
        .unwrap_or_else(|| first.curve.point(d0));
    let (p0, p1) = (first.curve.point(d0), first.curve.point(d1));
    let reference = if (p1 - near).norm() < (p0 - near).norm() {
        p0 - p1
    } else {
        p1 - p0
    };
    setup
        .sections
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (a, b) = s.curve.domain();
            let forward = (s.curve.point(b) - s.curve.point(a)).dot(&reference) >= 0.0;
            let along = i % 2 == 0;
            let (u_start, u_end) = if forward == along { (a, b) } else { (b, a) };
            let direction = if u_end >= u_start { 1.0 } else { -1.0 };
            let x_sense = line::x_sense(
                setup.probe.x_axis,
                direction,
                if forward { 1.0 } else { -1.0 },
            );
            (u_start, u_end, x_sense, if along { 1 } else { -1 })
        })
        .collect()
}

fn centroid(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64
}

/// Rotary angle and track position of every line, with warnings.
fn place_axes(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
) -> Result<(Vec<AxesAt>, Vec<String>), ScanError> {
    let mut warnings = Vec::new();
    let n = planned.len();
    let centroids: Vec<Vector3<f64>> = setup.sections.iter().map(|s| centroid(&s.points)).collect();
    let mean = |pts: &[Vector3<f64>]| centroid(pts);
    let mut axes = vec![AxesAt::default(); n];
    // the track's reference: given, or the mean of the (unrotated, then rotated) centroids
    let unrotated_reference = setup
        .track
        .as_ref()
        .and_then(|t| t.reference_mm)
        .unwrap_or_else(|| mean(&centroids));
    if let Some(rotary) = &setup.rotary {
        let mut previous = 0.0;
        for i in 0..n {
            let face = match (&rotary.face_direction, &setup.robot) {
                (Some(f), _) => f.into_inner(),
                (None, Some(robot)) => {
                    let d0 = setup.track.as_ref().map_or(0.0, |t| {
                        axes::track_position(t, &centroids[i], &unrotated_reference)
                    });
                    let base = robot.platform_from_base().translation.vector
                        + setup
                            .track
                            .as_ref()
                            .map_or(Vector3::zeros(), |t| t.direction.into_inner() * d0);
                    base - centroids[i]
                }
                (None, None) => Vector3::z(), // refused by prepare
            };
            let theta = match axes::facing_angle(
                rotary,
                &planned[i].table.mean_normal,
                &face,
                previous,
            ) {
                Some((theta, clamped)) => {
                    if clamped {
                        warnings.push(format!(
                            "line {i} (section {}): the rotary angle that faces its mean normal is beyond rotary.limits_deg; clamped to {:.3} deg",
                            setup.sections[i].id,
                            theta.to_degrees()
                        ));
                    }
                    theta
                }
                None => {
                    warnings.push(format!(
                        "line {i} (section {}): its mean normal or the face direction is along the rotary axis; rotary kept at {:.3} deg",
                        setup.sections[i].id,
                        previous.to_degrees()
                    ));
                    previous
                }
            };
            axes[i].rotary_rad = theta;
            previous = theta;
        }
    }
    if let Some(track) = &setup.track {
        let rotated: Vec<Vector3<f64>> = centroids
            .iter()
            .zip(&axes)
            .map(|(c, a)| {
                let (r, t) = axes::cell_from_part(setup.rotary.as_ref(), a.rotary_rad);
                r * c + t
            })
            .collect();
        let reference = track.reference_mm.unwrap_or_else(|| mean(&rotated));
        let [lo, hi] = track.limits_mm;
        for i in 0..n {
            let d = axes::track_position(track, &rotated[i], &reference);
            if !(lo..=hi).contains(&d) {
                return Err(ScanError::AxisLimit {
                    key: "track.limits_mm",
                    message: format!(
                        "line {i} (section {}) needs the track at {d:.3} mm, outside [{lo}, {hi}] mm",
                        setup.sections[i].id
                    ),
                });
            }
            axes[i].track_mm = d;
        }
    }
    Ok((axes, warnings))
}

/// The legs: approach, line 0, then retract, transit, approach, line for every further line,
/// then the last retract.
fn build_legs(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
    axes: &[AxesAt],
) -> Result<Vec<Leg>, ScanError> {
    let r = setup.retract_mm;
    let mut legs = Vec::with_capacity(4 * planned.len());
    let above = |s: &ProbeSample| s.position + s.surface.normal * r;
    let straight =
        |phase, line, from, to, rotation, at: AxesAt| -> Result<Option<Leg>, ScanError> {
            Ok(
                legs::straight_profile(&setup.transit_limits, r)?.map(|profile| Leg {
                    phase,
                    line,
                    profile,
                    motion: Motion::Straight { from, to, rotation },
                    axes: [at, at],
                }),
            )
        };
    let first = &planned[0];
    legs.extend(straight(
        Phase::Approach,
        0,
        above(&first.start),
        first.start.position,
        first.start.rotation,
        axes[0],
    )?);
    for (i, p) in planned.iter().enumerate() {
        if i > 0 {
            let prev = &planned[i - 1];
            let from = above(&prev.end);
            let to = above(&p.start);
            legs.extend(straight(
                Phase::Retract,
                i - 1,
                prev.end.position,
                from,
                prev.end.rotation,
                axes[i - 1],
            )?);
            let log = legs::transit_log(
                &prev.end.rotation,
                &p.start.rotation,
                setup.probe.x_axis,
                i - 1,
            );
            let profile = legs::transit_profile(
                &setup.transit_limits,
                setup.max_angular_velocity_rad_s,
                setup.track.as_ref(),
                setup.rotary.as_ref(),
                (to - from).norm(),
                log.norm(),
                (axes[i].track_mm - axes[i - 1].track_mm).abs(),
                (axes[i].rotary_rad - axes[i - 1].rotary_rad).abs(),
            )?;
            if let Some(profile) = profile {
                legs.push(Leg {
                    phase: Phase::Transit,
                    line: i,
                    profile,
                    motion: Motion::Transit {
                        from,
                        to,
                        start: prev.end.rotation,
                        log,
                    },
                    axes: [axes[i - 1], axes[i]],
                });
            }
            legs.extend(straight(
                Phase::Approach,
                i,
                to,
                p.start.position,
                p.start.rotation,
                axes[i],
            )?);
        }
        legs.push(Leg {
            phase: Phase::Scan,
            line: i,
            profile: p.plan.profile,
            motion: Motion::Scan { line: i },
            axes: [axes[i], axes[i]],
        });
    }
    let last = planned.len() - 1;
    legs.extend(straight(
        Phase::Retract,
        last,
        planned[last].end.position,
        above(&planned[last].end),
        planned[last].end.rotation,
        axes[last],
    )?);
    Ok(legs)
}

fn progress(lines: usize) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(lines as u64), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template("planning lines {bar:40} {pos}/{len} sections")
    {
        bar.set_style(style);
    }
    bar
}

/// A planned line, owned by the [`Scan`]: what [`Planned`] holds, less the borrowed surface.
#[derive(Debug, Clone)]
struct LineData {
    u_start: f64,
    u_end: f64,
    normal_sign: f64,
    x_sense: f64,
    table: ProbeTable,
    profile: crate::profile::Profile,
    axes: AxesAt,
}

/// A whole-blade scan, planned and checked: every line, every leg between lines, the axes, the
/// robot's verdict and the summary. Its ticks ([`Scan::ticks`]) are computed again each time
/// they are iterated (constant memory, the same values every time); files are written by
/// [`Scan::write`] only.
#[derive(Debug)]
pub struct Scan {
    setup: ScanSetup,
    lines: Vec<LineData>,
    legs: Vec<Leg>,
    summary: ScanSummary,
    /// Tool points for the figure (part frame), by phase.
    figure_path: Vec<(Phase, Vec<Vector3<f64>>)>,
    /// The sum of the lines' mean outward normals: the side the figure is seen from.
    outside: Vector3<f64>,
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

    /// [`Scan::new`] on a prepared setup (sections already fitted), for callers that build
    /// the sections in memory.
    ///
    /// # Errors
    /// As [`Scan::new`], less the config and point-file errors.
    pub fn from_setup(setup: ScanSetup) -> Result<Scan, ScanError> {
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
        let bar = progress(n);
        // every line planned, then the first refusal in scan order: rayon's own Result collect
        // returns whichever error a thread meets first, so the message changed from run to run
        let planned: Vec<Result<Planned<'_>, ScanError>> = ends
            .par_iter()
            .enumerate()
            .map(|(i, e)| {
                let p = plan_one(&setup, surface, i, *e);
                bar.inc(1);
                p
            })
            .collect();
        bar.finish_and_clear();
        let planned: Vec<Planned<'_>> = planned.into_iter().collect::<Result<_, _>>()?;

        let (axes_at, mut warnings) = place_axes(&setup, &planned)?;
        let legs = build_legs(&setup, &planned, &axes_at)?;
        let line_refs: Vec<raster::LineRef<'_>> = planned
            .iter()
            .zip(&axes_at)
            .enumerate()
            .map(|(i, (p, a))| raster::LineRef {
                geometry: p.geometry,
                table: &p.table,
                profile: p.plan.profile,
                section_id: setup.sections[i].id,
                axes: *a,
            })
            .collect();
        let st = raster::ticks(&setup, setup.robot.as_ref(), line_refs, &legs)?.finish()?;
        // the robot: refuse a plan that exceeds a joint limit, warn about the rest
        let robot: Option<RobotReport> = match (&setup.robot, &st.robot) {
            (Some(robot), Some(checks)) => Some(judge(robot, checks, Judged::Scan, &mut warnings)?),
            _ => None,
        };
        let summary = summarise(&setup, &planned, &axes_at, &legs, &st, robot, warnings);
        let outside = planned
            .iter()
            .map(|p| p.table.mean_normal)
            .sum::<Vector3<f64>>();
        let lines: Vec<LineData> = planned
            .into_iter()
            .zip(&axes_at)
            .map(|(p, a)| LineData {
                u_start: p.geometry.u_start,
                u_end: p.geometry.u_end,
                normal_sign: p.geometry.normal_sign,
                x_sense: p.geometry.x_sense,
                table: p.table,
                profile: p.plan.profile,
                axes: *a,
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
            .map(|(index, l)| raster::LineRef {
                geometry: LineGeometry {
                    surface,
                    index,
                    u_start: l.u_start,
                    u_end: l.u_end,
                    normal_sign: l.normal_sign,
                    x_sense: l.x_sense,
                    probe: self.setup.probe,
                },
                table: &l.table,
                profile: l.profile,
                section_id: self.setup.sections[index].id,
                axes: l.axes,
            })
            .collect();
        match raster::ticks(&self.setup, self.setup.robot.as_ref(), lines, &self.legs) {
            Ok(t) => t,
            Err(e) => raster::ScanTicks::failed(&self.setup, e),
        }
    }

    /// Writes `scan.csv`, `summary.json` and, unless `options.report` is false,
    /// `figures/raster.svg` and `report.html` into the folder `dir`, atomically (the folder
    /// changes only when every file is complete). Returns the paths written.
    ///
    /// # Errors
    /// The folder cannot be used or a file cannot be written (the folder is then left as it
    /// was).
    pub fn write(
        &self,
        dir: impl AsRef<Path>,
        options: &WriteOptions,
    ) -> Result<Vec<std::path::PathBuf>, ScanError> {
        let mut out = OutputDir::new(dir.as_ref())?;
        self.write_into(&mut out, options)?;
        Ok(out.commit()?)
    }

    /// Writes the scan's files into `out` without committing it; returns their names.
    pub fn write_into(
        &self,
        out: &mut OutputDir,
        options: &WriteOptions,
    ) -> Result<Vec<String>, ScanError> {
        let mut file = out.create("scan.csv")?;
        let mut header = SCAN_HEADER.to_string();
        if self.setup.robot.is_some() {
            header.push_str(SCAN_JOINT_COLUMNS);
        }
        header.push('\n');
        file.write_all(header.as_bytes())?;
        let mut row = RowWriter::new();
        let mut ticks = self.ticks();
        let mut written = 0u64;
        for tick in ticks.by_ref() {
            row.clear();
            row.scan_tick(&tick);
            file.write_all(row.as_bytes())?;
            written += 1;
        }
        if let Some(e) = ticks.error() {
            return Err(ScanError::Line {
                line: 0,
                section: self.setup.sections[0].id,
                message: format!("the ticks stopped at tick {written} while writing: {e}"),
            });
        }
        out.close(file)?;
        let json = serde_json::to_vec_pretty(&self.summary).map_err(|e| OutputError::Io {
            path: out.dir().join("summary.json"),
            source: e.into(),
        })?;
        out.write("summary.json", &json)?;
        let mut files = vec!["scan.csv".to_string(), "summary.json".to_string()];
        if options.report {
            let n = self.lines.len();
            let measured: Vec<Vector3<f64>> = self
                .setup
                .sections
                .iter()
                .flat_map(|s| s.points.iter().copied())
                .collect();
            let svg = figure::raster_svg(
                &measured,
                &self.figure_path,
                &self.outside,
                &format!(
                    "lieplan scan: {n} lines, {} ticks, {:.1} s (probe path over the measured points, best plane)",
                    self.summary.ticks, self.summary.duration_s
                ),
            )
            .map_err(ScanError::Figure)?;
            out.write("figures/raster.svg", svg.as_bytes())?;
            let title = options
                .title
                .clone()
                .unwrap_or_else(|| format!("lieplan scan: {n} lines"));
            let page = report::page(&self.summary, &title);
            out.write("report.html", page.as_bytes())?;
            files.push("figures/raster.svg".to_string());
            files.push("report.html".to_string());
        }
        Ok(files)
    }
}

fn summarise(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
    axes_at: &[AxesAt],
    legs: &[Leg],
    st: &raster::Stitched,
    robot: Option<RobotReport>,
    mut warnings: Vec<String>,
) -> ScanSummary {
    let period = setup.limits.period_s;
    let mut slowdowns = Vec::new();
    let mut per_line = Vec::with_capacity(planned.len());
    for (i, p) in planned.iter().enumerate() {
        let section = &setup.sections[i];
        let report = section.curve.fit_report();
        let (d0, d1) = section.curve.domain();
        let curve_length = section.curve.arc_length(d0, d1).abs();
        let ticks = st.lines.get(i).copied().unwrap_or_default();
        if p.plan.speed_scale < 1.0 {
            let at = p.slowdown_point.unwrap_or(p.start.surface.position);
            let full_v = crate::profile::Profile::new(p.table.length_mm(), &setup.limits)
                .map_or(setup.limits.max_velocity_mm_s, |f| f.velocity_mm_s);
            slowdowns.push(Slowdown {
                line: i,
                section: section.id,
                full_speed_angular_velocity_deg_s: p.plan.full_speed_angular_rad_s.to_degrees(),
                limit_deg_s: setup.max_angular_velocity_deg_s,
                at_mm: p.plan.full_speed_angular_at_mm,
                at_point_mm: [at.x, at.y, at.z],
                speed_scale: p.plan.speed_scale,
                velocity_mm_s: [full_v, p.plan.profile.velocity_mm_s],
            });
            warnings.push(format!(
                "line {i} (section {}): the surface bends too sharply for {:.3} deg/s at full speed ({:.3} deg/s needed at {:.3} mm along the probe path, near ({:.3}, {:.3}, {:.3}) mm): speed scaled by {:.6} ({:.3} -> {:.3} mm/s)",
                section.id,
                setup.max_angular_velocity_deg_s,
                p.plan.full_speed_angular_rad_s.to_degrees(),
                p.plan.full_speed_angular_at_mm,
                at.x, at.y, at.z,
                p.plan.speed_scale,
                full_v,
                p.plan.profile.velocity_mm_s
            ));
        }
        if p.against_outside > 0 {
            warnings.push(format!(
                "line {i} (section {}): at {} of {ORIENTATION_SAMPLES} samples the outward normal faces against probe.outside (the majority decides)",
                section.id, p.against_outside
            ));
        }
        let sp = |s: &ProbeSample| {
            let x = s.surface.position;
            [x.x, x.y, x.z]
        };
        per_line.push(LineSummary {
            line: i,
            section: section.id,
            points: section.points.len(),
            fit: FitInfo {
                kind: report.kind.to_string(),
                degree: report.degree,
                rms_mm: report.rms_mm,
                max_mm: report.max_mm,
            },
            travel: p.travel,
            curve_length_mm: curve_length,
            surface_length_mm: p.table.surface_length_mm,
            probe_path_length_mm: p.table.length_mm(),
            coverage: p.table.surface_length_mm / curve_length,
            start_mm: sp(&p.start),
            end_mm: sp(&p.end),
            first_tick: ticks.first,
            last_tick: ticks.last,
            ticks: ticks.last + 1 - ticks.first,
            duration_s: (ticks.last - ticks.first) as f64 * period,
            n_accel: p.plan.profile.n_accel,
            n_cruise: p.plan.profile.n_cruise,
            velocity_mm_s: p.plan.profile.velocity_mm_s,
            acceleration_mm_s2: p.plan.profile.acceleration_mm_s2,
            speed_scale: p.plan.speed_scale,
            max_angular_velocity_deg_s: p.plan.angular_rad_s.to_degrees(),
            max_step_error_mm: p.plan.max_step_error_mm,
            max_normal_error_deg: ticks.normal_error_deg,
            max_standoff_error_mm: ticks.standoff_error_mm,
            mean_normal: p.table.mean_normal.into(),
            normals_against_outside: p.against_outside,
            track_mm: setup.track.as_ref().map(|_| axes_at[i].track_mm),
            rotary_deg: setup
                .rotary
                .as_ref()
                .map(|_| axes_at[i].rotary_rad.to_degrees()),
        });
    }
    // the moves between lines, from the legs: everything between two lines is one move
    let blank = TransitionSummary {
        from_line: None,
        to_line: None,
        ticks: 0,
        duration_s: 0.0,
        transit_mm: 0.0,
        rotation_deg: 0.0,
        track_mm: 0.0,
        rotary_deg: 0.0,
    };
    let mut transitions = Vec::with_capacity(planned.len() + 1);
    let mut current = blank.clone();
    for leg in legs {
        match leg.motion {
            Motion::Scan { line } => {
                current.to_line = Some(line);
                transitions.push(std::mem::replace(
                    &mut current,
                    TransitionSummary {
                        from_line: Some(line),
                        ..blank.clone()
                    },
                ));
            }
            Motion::Transit { from, to, log, .. } => {
                current.transit_mm = (to - from).norm();
                current.rotation_deg = log.norm().to_degrees();
                current.track_mm = leg.axes[1].track_mm - leg.axes[0].track_mm;
                current.rotary_deg = (leg.axes[1].rotary_rad - leg.axes[0].rotary_rad).to_degrees();
            }
            Motion::Straight { .. } => {}
        }
    }
    transitions.push(current);
    for (t, ticks) in transitions.iter_mut().zip(&st.transition_ticks) {
        t.ticks = *ticks;
        t.duration_s = *ticks as f64 * period;
    }

    let (track_position_mm, track_velocity_mm_s, track_acceleration_mm_s2) = raster::axis_checks(
        st.track,
        setup.track.as_ref().map(|t| t.max_velocity_mm_s),
        setup.track.as_ref().and_then(|t| t.max_acceleration_mm_s2),
    );
    let (rotary_position_deg, rotary_velocity_deg_s, rotary_acceleration_deg_s2) =
        raster::axis_checks(
            st.rotary
                .map(|(r, v, a)| (r, v.to_degrees(), a.to_degrees())),
            setup.rotary.as_ref().map(|r| r.max_velocity_deg_s),
            setup
                .rotary
                .as_ref()
                .and_then(|r| r.max_acceleration_deg_s2),
        );
    let w_lim = setup.max_angular_velocity_deg_s;
    let mut checks = Checks {
        probe_speed_scan_mm_s: RateCheck::new(
            st.probe_speed_scan,
            Some(setup.limits.max_velocity_mm_s),
        ),
        probe_speed_transitions_mm_s: RateCheck::new(
            st.probe_speed_transitions,
            Some(setup.transit_limits.max_velocity_mm_s),
        ),
        tool_speed_base_mm_s: RateCheck::new(st.tool_speed_base, None),
        angular_velocity_part_deg_s: RateCheck::new(st.angular_part.to_degrees(), Some(w_lim)),
        angular_velocity_base_deg_s: RateCheck::new(st.angular_base.to_degrees(), Some(w_lim)),
        track_position_mm,
        track_velocity_mm_s,
        track_acceleration_mm_s2,
        rotary_position_deg,
        rotary_velocity_deg_s,
        rotary_acceleration_deg_s2,
        max_normal_error_deg: st.max_normal_error_deg,
        max_standoff_error_mm: st.max_standoff_error_mm,
        max_tool_step_mm: st.max_tool_step_mm,
        all_within: true,
    };
    let rates = [
        Some(checks.probe_speed_scan_mm_s),
        Some(checks.probe_speed_transitions_mm_s),
        Some(checks.angular_velocity_part_deg_s),
        Some(checks.angular_velocity_base_deg_s),
        checks.track_velocity_mm_s,
        checks.track_acceleration_mm_s2,
        checks.rotary_velocity_deg_s,
        checks.rotary_acceleration_deg_s2,
    ];
    let ranges = [checks.track_position_mm, checks.rotary_position_deg];
    let robot_ok = st
        .robot
        .as_ref()
        .is_none_or(|c| c.first_violation.is_none());
    checks.all_within = rates.iter().flatten().all(|c| c.within)
        && ranges.iter().flatten().all(|c| c.within)
        && robot_ok;
    if !checks.all_within {
        warnings.push("a limit check failed: see checks in summary.json".to_string());
    }

    let mut phase_ticks = BTreeMap::new();
    let mut phase_duration_s = BTreeMap::new();
    for phase in [Phase::Scan, Phase::Retract, Phase::Transit, Phase::Approach] {
        let ticks = st.phase_ticks[phase as usize];
        phase_ticks.insert(phase.name().to_string(), ticks);
        phase_duration_s.insert(phase.name().to_string(), ticks as f64 * period);
    }
    let mut probe = BTreeMap::new();
    probe.insert(
        "standoff_mm".to_string(),
        serde_json::json!(setup.probe.standoff_mm),
    );
    probe.insert(
        "tilt_deg".to_string(),
        serde_json::json!(setup.probe.tilt_rad.to_degrees()),
    );
    probe.insert("x_axis".to_string(), serde_json::json!(setup.probe.x_axis));
    probe.insert(
        "retract_mm".to_string(),
        serde_json::json!(setup.retract_mm),
    );
    probe.insert(
        "orientation".to_string(),
        serde_json::json!("surface-normal"),
    );
    let mut requested = BTreeMap::new();
    for (k, v) in [
        ("period_s", setup.limits.period_s),
        ("max_velocity_mm_s", setup.limits.max_velocity_mm_s),
        (
            "max_acceleration_mm_s2",
            setup.limits.max_acceleration_mm_s2,
        ),
        ("max_angular_velocity_deg_s", w_lim),
        (
            "transitions_max_velocity_mm_s",
            setup.transit_limits.max_velocity_mm_s,
        ),
        (
            "transitions_max_acceleration_mm_s2",
            setup.transit_limits.max_acceleration_mm_s2,
        ),
    ] {
        requested.insert(k.to_string(), v);
    }
    ScanSummary {
        schema_version: summary::SCHEMA_VERSION,
        lines: planned.len(),
        ticks: st.ticks,
        period_s: period,
        duration_s: st.ticks.saturating_sub(1) as f64 * period,
        phase_ticks,
        phase_duration_s,
        surface_length_mm: per_line.iter().map(|l| l.surface_length_mm).sum(),
        probe_path_length_mm: per_line.iter().map(|l| l.probe_path_length_mm).sum(),
        min_coverage: per_line
            .iter()
            .map(|l| l.coverage)
            .fold(f64::INFINITY, f64::min),
        probe,
        requested,
        slowdowns,
        checks,
        per_line,
        transitions,
        robot,
        warnings,
    }
}

/// The human summary printed by `lieplan scan`.
impl fmt::Display for ScanSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.checks;
        writeln!(
            f,
            "{} lines, {} ticks (T = {} s), {:.3} s: scan {:.3} s, retract/approach {:.3} s, transit {:.3} s",
            self.lines,
            self.ticks,
            self.period_s,
            self.duration_s,
            self.phase_duration_s.get("scan").copied().unwrap_or(0.0),
            self.phase_duration_s.get("retract").copied().unwrap_or(0.0)
                + self.phase_duration_s.get("approach").copied().unwrap_or(0.0),
            self.phase_duration_s.get("transit").copied().unwrap_or(0.0),
        )?;
        writeln!(
            f,
            "surface scanned {:.3} mm (probe path {:.3} mm), coverage >= {:.6}",
            self.surface_length_mm, self.probe_path_length_mm, self.min_coverage
        )?;
        writeln!(
            f,
            "normal error <= {:.3e} deg, standoff error <= {:.3e} mm on scan ticks",
            c.max_normal_error_deg, c.max_standoff_error_mm
        )?;
        let rate = |f: &mut fmt::Formatter<'_>, name: &str, r: &RateCheck, unit: &str| match r.limit
        {
            Some(l) => writeln!(
                f,
                "{name}: max {:.4} {unit} of {l} ({:.1}%){}",
                r.max,
                100.0 * r.max / l,
                if r.within { "" } else { "  EXCEEDED" }
            ),
            None => writeln!(f, "{name}: max {:.4} {unit}", r.max),
        };
        rate(f, "probe speed on lines", &c.probe_speed_scan_mm_s, "mm/s")?;
        rate(
            f,
            "probe speed between lines",
            &c.probe_speed_transitions_mm_s,
            "mm/s",
        )?;
        rate(
            f,
            "angular speed (part)",
            &c.angular_velocity_part_deg_s,
            "deg/s",
        )?;
        rate(
            f,
            "angular speed (robot base)",
            &c.angular_velocity_base_deg_s,
            "deg/s",
        )?;
        if let (Some(p), Some(v)) = (&c.track_position_mm, &c.track_velocity_mm_s) {
            writeln!(
                f,
                "track: {:.3} .. {:.3} mm within [{}, {}]",
                p.min, p.max, p.limits[0], p.limits[1]
            )?;
            rate(f, "track speed", v, "mm/s")?;
        }
        if let (Some(p), Some(v)) = (&c.rotary_position_deg, &c.rotary_velocity_deg_s) {
            writeln!(
                f,
                "rotary: {:.3} .. {:.3} deg within [{}, {}]",
                p.min, p.max, p.limits[0], p.limits[1]
            )?;
            rate(f, "rotary speed", v, "deg/s")?;
        }
        if let Some(r) = &self.robot {
            writeln!(
                f,
                "robot {}: largest joint speed {:.1}% of its limit, {} branch changes, smallest |q5| {:.2} deg",
                r.robot.model,
                100.0 * r.checks.max_joint_speed_ratio,
                r.checks.branch_changes,
                r.checks.min_abs_q5_deg.unwrap_or(f64::NAN),
            )?;
        }
        if self.slowdowns.is_empty() {
            writeln!(f, "no line slowed down for the angular speed limit")?;
        } else {
            writeln!(
                f,
                "{} lines slowed down for the angular speed limit (smallest scale {:.4})",
                self.slowdowns.len(),
                self.slowdowns
                    .iter()
                    .map(|s| s.speed_scale)
                    .fold(1.0, f64::min)
            )?;
        }
        for w in &self.warnings {
            writeln!(f, "warning: {w}")?;
        }
        Ok(())
    }
}
