//! Stitching: the legs streamed in order into one tick sequence ([`ScanTicks`], the rows of
//! `scan.csv`), followed by the robot and measured against every limit as it goes. Memory does
//! not grow with the number of ticks: the figure's path (`figure.rs`) keeps one point per
//! `FIGURE_STEP_MM` of path and each phase's first and last tick, at most about
//! `FIGURE_MAX_POINTS` in all.

use nalgebra::{Rotation3, Vector3};

use crate::robot::{JointFollower, Robot};
use crate::so3;
use crate::tick::ScanTick;

use super::axes::{self, AxesAt, LineAxes};
use super::checks::RangeCheck;
use super::error::ScanError;
use super::legs::{Leg, Motion};
use super::line::{LineCursor, LineGeometry, LineTables, ProbeTable};
use super::setup::ScanSetup;
use super::surface::SurfacePoint;

mod figure;
mod stitched;

use figure::FigurePath;

use crate::tick::Phase;
pub use stitched::{axis_checks, LineTicks, Stitched};
use stitched::{Here, Previous};

/// Relative slack of the track and rotary range checks: a clamped angle converted from rad to
/// deg may land an ulp or two beyond the limit it was clamped to.
pub const RANGE_SLACK_REL: f64 = 1e-12;

/// The ticks of a whole scan in order, k = 0, 1, …: every leg (approach, line, retract,
/// transit, …) stitched into one sequence, the robot following, and every limit measured as
/// the ticks go by (`ScanTicks::finish`). Computed as consumed: constant memory.
///
/// [`Scan::new`](super::Scan::new) has already run every tick, so the iteration cannot fail:
/// should it ever stop early, [`ScanTicks::error`] says why.
pub struct ScanTicks<'a> {
    setup: &'a ScanSetup,
    lines: Vec<LineRef<'a>>,
    legs: &'a [Leg],
    follower: Option<JointFollower<'a>>,
    k: u64,
    prev: Option<Previous>,
    out: Stitched,
    /// The tool's path for the raster figure (`Stitched::figure_path` once closed).
    figure: FigurePath,
    /// The leg being streamed, its next tick, and the cursor of a line.
    leg: usize,
    j: u64,
    /// Its table kept, or built when the line starts (`line/tables.rs`).
    cursor: Option<LineCursor<'a, std::sync::Arc<ProbeTable>>>,
    move_ticks: u64,
    done: bool,
    error: Option<ScanError>,
}

impl<'a> ScanTicks<'a> {
    /// One tick: pose (part frame), axes, and for scan ticks the surface point.
    fn tick(
        &mut self,
        phase: Phase,
        section_id: i64,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        axes_at: AxesAt,
        surface: Option<&SurfacePoint>,
    ) -> Result<ScanTick, ScanError> {
        let setup = self.setup;
        let period = setup.limits.period_s;
        let k = self.k;
        let t_s = k as f64 * period;
        let (base_position, base_rotation) = axes::robot_pose(
            setup.track.as_ref(),
            setup.rotary.as_ref(),
            axes_at.track_mm,
            axes_at.rotary_rad,
            position,
            rotation,
        );
        let (track_v, rotary_v) = match &self.prev {
            Some(p) => self.out.measure_rates(
                p,
                &Here {
                    position,
                    rotation,
                    base_position: &base_position,
                    base_rotation: &base_rotation,
                    axes: axes_at,
                },
                phase,
                period,
            ),
            None => (0.0, 0.0),
        };
        self.out.measure_positions(phase, axes_at);
        if let Some(sp) = surface {
            self.out.measure_normal(setup, position, rotation, sp);
        }
        self.figure.keep(phase, position);

        let joints = match self.follower.as_mut() {
            Some(f) => Some(f.step(k, t_s, &base_position, &base_rotation)?),
            None => None,
        };
        let m = rotation.matrix();
        let q = so3::to_quaternion(rotation);
        let q = q.as_ref();
        let tick = ScanTick {
            k,
            t_s,
            section: section_id,
            phase,
            position_mm: [position.x, position.y, position.z],
            rotation: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
            quaternion_wxyz: [q.w, q.i, q.j, q.k],
            track_mm: axes_at.track_mm,
            track_mm_s: track_v,
            rotary_deg: axes_at.rotary_rad.to_degrees(),
            rotary_deg_s: rotary_v.to_degrees(),
            joints_rad: joints.map(|j| j.q),
        };
        self.prev = Some(Previous {
            position: *position,
            rotation: *rotation,
            base_position,
            base_rotation,
            axes: axes_at,
            track_v,
            rotary_v,
        });
        self.k += 1;
        Ok(tick)
    }

    /// The next tick of the leg sequence, `None` after the last.
    fn advance(&mut self) -> Option<Result<ScanTick, ScanError>> {
        // A tick shared by two legs (the end of one, the start of the next) is given once: by
        // the scan line when one of the two is a line, else by the earlier leg.
        loop {
            let li = self.leg;
            let leg = self.legs.get(li)?;
            let n = leg.profile.n();
            match leg.motion {
                Motion::Scan { line } => {
                    let lr = &self.lines[line];
                    if self.j == 0 {
                        self.out.transition_ticks.push(self.move_ticks);
                        self.move_ticks = 0;
                        let table = match lr.table.probe(&lr.geometry) {
                            Ok(t) => t,
                            Err(e) => {
                                return Some(Err(ScanError::Surface {
                                    line,
                                    section: lr.section_id,
                                    source: e,
                                }))
                            }
                        };
                        self.cursor = Some(LineCursor::new(lr.geometry, table));
                        self.out.lines.push(LineTicks {
                            first: self.k,
                            ..LineTicks::default()
                        });
                    }
                    let id = lr.section_id;
                    let cursor = self.cursor.as_mut()?;
                    let j = self.j;
                    let s_mm = leg.profile.distance_mm(j);
                    let axes = lr.axes.at(s_mm);
                    let sample = match cursor.at(s_mm) {
                        Ok(s) => s,
                        Err(e) => {
                            return Some(Err(ScanError::Surface {
                                line,
                                section: id,
                                source: e,
                            }))
                        }
                    };
                    let stray = lr
                        .axes
                        .linked()
                        .and_then(|l| l.beam_stray_rad(s_mm, &sample.rotation));
                    let tick = self.tick(
                        Phase::Scan,
                        id,
                        &sample.position,
                        &sample.rotation,
                        axes,
                        Some(&sample.surface),
                    );
                    if let Some(stray) = stray {
                        if let Some(l) = self.out.lines.last_mut() {
                            let d = stray.to_degrees();
                            l.axes.beam_stray_deg =
                                Some(l.axes.beam_stray_deg.map_or(d, |m| m.max(d)));
                        }
                    }
                    self.j += 1;
                    if self.j > n {
                        if let Some(l) = self.out.lines.last_mut() {
                            l.last = self.k - 1;
                        }
                        self.leg += 1;
                        self.j = 0;
                        self.cursor = None;
                    }
                    return Some(tick);
                }
                _ => {
                    let id = self.lines[leg.line].section_id;
                    let first = if li == 0 { 0 } else { 1 };
                    let next_is_line = matches!(self.legs.get(li + 1), Some(l) if matches!(l.motion, Motion::Scan { .. }));
                    let last = n.checked_sub(u64::from(next_is_line));
                    self.j = self.j.max(first);
                    match last {
                        Some(last) if self.j <= last => {
                            let (p, r, a) = leg.pose(self.j);
                            let tick = self.tick(leg.phase, id, &p, &r, a, None);
                            self.move_ticks += 1;
                            self.j += 1;
                            return Some(tick);
                        }
                        _ => {
                            self.leg += 1;
                            self.j = 0;
                        }
                    }
                }
            }
        }
    }

    /// Closes the measurement after the last tick.
    fn close(&mut self) {
        self.out.transition_ticks.push(self.move_ticks);
        self.out.figure_path = self.figure.finish();
        self.out.ticks = self.k;
        for range in [self.out.track.as_mut(), self.out.rotary.as_mut()]
            .into_iter()
            .flatten()
            .map(|(r, _, _)| r)
        {
            // the rotary's limits are clamped in rad and reported in deg: allow the round trip
            let slack = RANGE_SLACK_REL * range.limits[0].abs().max(range.limits[1].abs()).max(1.0);
            range.within =
                range.min >= range.limits[0] - slack && range.max <= range.limits[1] + slack;
        }
    }

    /// The same iteration, keeping no path for the figure (the scan's own, whose figure was
    /// kept when it was planned): no memory that grows with the scan's length.
    pub(crate) fn without_figure(mut self) -> ScanTicks<'a> {
        self.figure = FigurePath::off();
        self
    }

    /// An iteration that yields nothing and reports `error`.
    pub(crate) fn failed(setup: &'a ScanSetup, error: ScanError) -> ScanTicks<'a> {
        let mut t = build(setup, None, Vec::new(), &[]);
        t.done = true;
        t.error = Some(error);
        t
    }

    /// Why the iteration stopped before the last tick, if it did.
    pub fn error(&self) -> Option<&ScanError> {
        self.error.as_ref()
    }

    /// Runs the ticks left and returns what the stitch measured, or the error that stopped it.
    pub(crate) fn finish(mut self) -> Result<Stitched, ScanError> {
        for _ in self.by_ref() {}
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.robot = self.follower.take().map(|f| f.finish());
        Ok(self.out)
    }
}

impl Iterator for ScanTicks<'_> {
    type Item = ScanTick;

    fn next(&mut self) -> Option<ScanTick> {
        if self.done {
            return None;
        }
        match self.advance() {
            Some(Ok(tick)) => Some(tick),
            Some(Err(e)) => {
                self.error = Some(e);
                self.done = true;
                None
            }
            None => {
                self.close();
                self.done = true;
                None
            }
        }
    }
}

/// A planned line as the stitch needs it.
#[derive(Debug, Clone)]
pub struct LineRef<'a> {
    pub geometry: LineGeometry<'a>,
    pub table: LineTables,
    pub profile: crate::profile::Profile,
    pub section_id: i64,
    pub axes: LineAxes,
}

/// The tick sequence of `legs` over `lines`, the robot following when given.
///
/// # Errors
/// [`ScanError::Robot`] when the robot's follower cannot be made (an invalid period).
pub fn ticks<'a>(
    setup: &'a ScanSetup,
    robot: Option<&'a Robot>,
    lines: Vec<LineRef<'a>>,
    legs: &'a [Leg],
) -> Result<ScanTicks<'a>, ScanError> {
    let follower = robot
        .map(|r| r.follower(setup.limits.period_s))
        .transpose()?;
    Ok(build(setup, follower, lines, legs))
}

/// The tick sequence with its follower made.
fn build<'a>(
    setup: &'a ScanSetup,
    follower: Option<JointFollower<'a>>,
    lines: Vec<LineRef<'a>>,
    legs: &'a [Leg],
) -> ScanTicks<'a> {
    let range = |limits: [f64; 2]| RangeCheck {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        limits,
        within: true,
    };
    let count = lines.len();
    ScanTicks {
        setup,
        follower,
        k: 0,
        prev: None,
        out: Stitched {
            ticks: 0,
            lines: Vec::with_capacity(count),
            transition_ticks: Vec::with_capacity(count + 1),
            phase_ticks: [0; 4],
            probe_speed_scan: 0.0,
            probe_speed_transitions: 0.0,
            tool_speed_base: 0.0,
            angular_part: 0.0,
            angular_base: 0.0,
            track: setup.track.as_ref().map(|t| (range(t.limits_mm), 0.0, 0.0)),
            rotary: setup
                .rotary
                .as_ref()
                .map(|r| (range(r.limits_deg), 0.0, 0.0)),
            scan_axes: [0.0; 4],
            max_normal_error_deg: 0.0,
            max_standoff_error_mm: 0.0,
            max_tool_step_mm: 0.0,
            robot: None,
            figure_path: Vec::new(),
        },
        figure: FigurePath::new(),
        lines,
        legs,
        leg: 0,
        j: 0,
        cursor: None,
        move_ticks: 0,
        done: false,
        error: None,
    }
}
