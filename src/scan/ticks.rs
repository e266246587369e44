//! Stitching: the legs streamed in order into one tick sequence ([`ScanTicks`], the rows of
//! `scan.csv`), followed by the robot and measured against every limit as it goes. Memory does
//! not grow with the number of ticks (the figure keeps one point per [`FIGURE_STEP_MM`] of
//! path, and each phase's first and last tick).

use nalgebra::{Rotation3, Vector3};

use crate::robot::{JointFollower, Robot};
use crate::so3;
use crate::tick::ScanTick;

use super::axes::{self, AxesAt, LineAxes};
use super::checks::{RangeCheck, RateCheck};
use super::error::ScanError;
use super::legs::{Leg, Motion};
use super::line::{LineCursor, LineGeometry, ProbeTable};
use super::setup::ScanSetup;
use super::surface::SurfacePoint;
use crate::tick::Phase;

/// Relative slack of the track and rotary range checks: a clamped angle converted from rad to
/// deg may land an ulp or two beyond the limit it was clamped to.
pub const RANGE_SLACK_REL: f64 = 1e-12;

/// The figure keeps a tool point when it is this far from the last one kept, mm.
pub const FIGURE_STEP_MM: f64 = 0.5;

/// What the stitch measured.
#[derive(Debug, Clone)]
pub struct Stitched {
    /// Ticks written (N + 1).
    pub ticks: u64,
    /// Per line: first and last tick, largest normal and standoff errors.
    pub lines: Vec<LineTicks>,
    /// Per move between lines: ticks.
    pub transition_ticks: Vec<u64>,
    /// Ticks per phase.
    pub phase_ticks: [u64; 4],
    pub probe_speed_scan: f64,
    pub probe_speed_transitions: f64,
    pub tool_speed_base: f64,
    pub angular_part: f64,
    pub angular_base: f64,
    pub track: Option<(RangeCheck, f64, f64)>,
    pub rotary: Option<(RangeCheck, f64, f64)>,
    /// On scan ticks only: the largest track speed (mm/s) and acceleration (mm/s²), rotary
    /// speed (deg/s) and acceleration (deg/s²).
    pub scan_axes: [f64; 4],
    pub max_normal_error_deg: f64,
    pub max_standoff_error_mm: f64,
    pub max_tool_step_mm: f64,
    /// The robot's checks.
    pub robot: Option<crate::robot::RobotChecks>,
    /// Tool points for the figure (part frame), by phase.
    pub figure_path: Vec<(Phase, Vec<Vector3<f64>>)>,
}

/// Per line, from the stitch.
#[derive(Debug, Clone, Copy, Default)]
pub struct LineTicks {
    pub first: u64,
    pub last: u64,
    pub normal_error_deg: f64,
    pub standoff_error_mm: f64,
    /// On the line's ticks: the rotary's and the track's ranges and peak speed and
    /// acceleration (backward differences), and the beam's largest angle from
    /// `rotary.beam_direction` about the axis (linked rotary only).
    pub axes: LineAxesTicks,
}

/// What the ticks of one line did with the external axes.
#[derive(Debug, Clone, Copy)]
pub struct LineAxesTicks {
    /// Rotary angle range, deg.
    pub rotary_deg: [f64; 2],
    /// Largest |rotary speed|, deg/s, and |acceleration|, deg/s².
    pub rotary_peak_deg_s: f64,
    pub rotary_peak_deg_s2: f64,
    /// Track range, mm.
    pub track_mm: [f64; 2],
    /// Largest |track speed|, mm/s, and |acceleration|, mm/s².
    pub track_peak_mm_s: f64,
    pub track_peak_mm_s2: f64,
    /// Largest angle of the beam from `rotary.beam_direction`, deg (linked rotary).
    pub beam_stray_deg: Option<f64>,
}

impl Default for LineAxesTicks {
    fn default() -> LineAxesTicks {
        LineAxesTicks {
            rotary_deg: [f64::INFINITY, f64::NEG_INFINITY],
            rotary_peak_deg_s: 0.0,
            rotary_peak_deg_s2: 0.0,
            track_mm: [f64::INFINITY, f64::NEG_INFINITY],
            track_peak_mm_s: 0.0,
            track_peak_mm_s2: 0.0,
            beam_stray_deg: None,
        }
    }
}

impl Stitched {
    /// The rates from the previous tick to this one (tool speeds, angular speeds, the axes'
    /// speeds and accelerations as backward differences over the period), their maxima
    /// measured; returns the track's (mm/s) and the rotary's (rad/s) speeds.
    #[allow(clippy::too_many_arguments)]
    fn measure_rates(
        &mut self,
        p: &Previous,
        phase: Phase,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        (base_position, base_rotation): (&Vector3<f64>, &Rotation3<f64>),
        axes_at: AxesAt,
        period: f64,
    ) -> (f64, f64) {
        let o = self;
        let step = (position - p.position).norm();
        let speed = step / period;
        o.max_tool_step_mm = o.max_tool_step_mm.max(step);
        if phase == Phase::Scan {
            o.probe_speed_scan = o.probe_speed_scan.max(speed);
        } else {
            o.probe_speed_transitions = o.probe_speed_transitions.max(speed);
        }
        o.tool_speed_base = o
            .tool_speed_base
            .max((base_position - p.base_position).norm() / period);
        o.angular_part = o
            .angular_part
            .max(so3::distance(&p.rotation, rotation) / period);
        o.angular_base = o
            .angular_base
            .max(so3::distance(&p.base_rotation, base_rotation) / period);
        let track_v = (axes_at.track_mm - p.axes.track_mm) / period;
        let rotary_v = (axes_at.rotary_rad - p.axes.rotary_rad) / period;
        let track_a = (track_v - p.track_v) / period;
        let rotary_a = (rotary_v - p.rotary_v) / period;
        if let Some((_, v, a)) = o.track.as_mut() {
            *v = v.max(track_v.abs());
            *a = a.max(track_a.abs());
        }
        if let Some((_, v, a)) = o.rotary.as_mut() {
            *v = v.max(rotary_v.abs());
            *a = a.max(rotary_a.abs());
        }
        if phase == Phase::Scan {
            o.scan_axes[0] = o.scan_axes[0].max(track_v.abs());
            o.scan_axes[1] = o.scan_axes[1].max(track_a.abs());
            o.scan_axes[2] = o.scan_axes[2].max(rotary_v.abs().to_degrees());
            o.scan_axes[3] = o.scan_axes[3].max(rotary_a.abs().to_degrees());
            if let Some(line) = o.lines.last_mut() {
                let l = &mut line.axes;
                l.track_peak_mm_s = l.track_peak_mm_s.max(track_v.abs());
                l.track_peak_mm_s2 = l.track_peak_mm_s2.max(track_a.abs());
                l.rotary_peak_deg_s = l.rotary_peak_deg_s.max(rotary_v.abs().to_degrees());
                l.rotary_peak_deg_s2 = l.rotary_peak_deg_s2.max(rotary_a.abs().to_degrees());
            }
        }
        (track_v, rotary_v)
    }

    /// The axes' positions on this tick against their ranges, per line and in all; the
    /// ticks of each phase counted.
    fn measure_positions(&mut self, phase: Phase, axes_at: AxesAt) {
        let o = self;
        if phase == Phase::Scan {
            if let Some(line) = o.lines.last_mut() {
                let l = &mut line.axes;
                let deg = axes_at.rotary_rad.to_degrees();
                l.rotary_deg = [l.rotary_deg[0].min(deg), l.rotary_deg[1].max(deg)];
                l.track_mm = [
                    l.track_mm[0].min(axes_at.track_mm),
                    l.track_mm[1].max(axes_at.track_mm),
                ];
            }
        }
        if let Some((range, _, _)) = o.track.as_mut() {
            range.min = range.min.min(axes_at.track_mm);
            range.max = range.max.max(axes_at.track_mm);
        }
        if let Some((range, _, _)) = o.rotary.as_mut() {
            let deg = axes_at.rotary_rad.to_degrees();
            range.min = range.min.min(deg);
            range.max = range.max.max(deg);
        }
        o.phase_ticks[phase as usize] += 1;
    }

    /// On a scan tick: the beam with the tilt removed against the inward normal, and the tool
    /// point against the standoff back along the beam.
    fn measure_normal(
        &mut self,
        setup: &ScanSetup,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        sp: &SurfacePoint,
    ) {
        let o = self;
        // the beam with the tilt removed must be the inward normal, and the tool point
        // must sit the standoff back along the beam
        let untilted = if setup.probe.tilt_rad == 0.0 {
            *rotation
        } else {
            rotation * Rotation3::from_axis_angle(&Vector3::y_axis(), -setup.probe.tilt_rad)
        };
        let z0 = untilted.matrix().column(2).into_owned();
        let err = z0
            .cross(&sp.normal)
            .norm()
            .atan2(-z0.dot(&sp.normal))
            .to_degrees();
        let beam = rotation.matrix().column(2).into_owned();
        let standoff_err = ((sp.position - position) - beam * setup.probe.standoff_mm).norm();
        o.max_normal_error_deg = o.max_normal_error_deg.max(err);
        o.max_standoff_error_mm = o.max_standoff_error_mm.max(standoff_err);
        if let Some(line) = o.lines.last_mut() {
            line.normal_error_deg = line.normal_error_deg.max(err);
            line.standoff_error_mm = line.standoff_error_mm.max(standoff_err);
        }
    }
}

struct Previous {
    position: Vector3<f64>,
    rotation: Rotation3<f64>,
    base_position: Vector3<f64>,
    base_rotation: Rotation3<f64>,
    axes: AxesAt,
    track_v: f64,
    rotary_v: f64,
}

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
    figure_last: Option<(Phase, Vector3<f64>)>,
    /// The last tick not kept in the figure (it ends its phase's polyline if the next changes
    /// phase).
    figure_pending: Option<(Phase, Vector3<f64>)>,
    /// The leg being streamed, its next tick, and the cursor of a line.
    leg: usize,
    j: u64,
    cursor: Option<LineCursor<'a>>,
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
                phase,
                position,
                rotation,
                (&base_position, &base_rotation),
                axes_at,
                period,
            ),
            None => (0.0, 0.0),
        };
        self.out.measure_positions(phase, axes_at);
        if let Some(sp) = surface {
            self.out.measure_normal(setup, position, rotation, sp);
        }
        self.keep_for_figure(phase, position);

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

    /// Keeps this tick's tool point in the figure's path when it is [`FIGURE_STEP_MM`] from
    /// the last one kept, or starts a new phase.
    fn keep_for_figure(&mut self, phase: Phase, position: &Vector3<f64>) {
        let o = &mut self.out;
        // a phase ends at its last tick exactly (a line's drawn ends are its first and last
        // ticks), though that tick is nearer the last point kept than the step
        if matches!(self.figure_last, Some((ph, _)) if ph != phase) {
            if let Some((ph, p)) = self.figure_pending.take() {
                if let Some((_, pts)) = o.figure_path.last_mut() {
                    pts.push(p);
                }
                self.figure_last = Some((ph, p));
            }
        }
        let keep = match self.figure_last {
            Some((ph, last)) => ph != phase || (position - last).norm() >= FIGURE_STEP_MM,
            None => true,
        };
        self.figure_pending = (!keep).then_some((phase, *position));
        if keep {
            match o.figure_path.last_mut() {
                Some((ph, pts)) if *ph == phase => pts.push(*position),
                _ => {
                    // start the new phase's polyline at the previous point, so that it joins
                    let mut pts = Vec::new();
                    if let Some((_, last)) = self.figure_last {
                        pts.push(last);
                    }
                    pts.push(*position);
                    o.figure_path.push((phase, pts));
                }
            }
            self.figure_last = Some((phase, *position));
        }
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
                        self.cursor = Some(LineCursor::new(lr.geometry, lr.table));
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
        if let (Some((_, p)), Some((_, pts))) =
            (self.figure_pending.take(), self.out.figure_path.last_mut())
        {
            pts.push(p);
        }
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
    pub table: &'a ProbeTable,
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
        figure_last: None,
        figure_pending: None,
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

/// The rate checks of a stitch's axis maxima, measured by backward differences of positions
/// within `range` at period `period_s`: their round-off, bounded by 4ε·|x|max/T for a speed
/// and 16ε·|x|max/T² for an acceleration (each difference of two positions is exact to
/// 2 ulp), is allowed on top of the relative slack.
pub fn axis_checks(
    measured: Option<(RangeCheck, f64, f64)>,
    v_limit: Option<f64>,
    a_limit: Option<f64>,
    period_s: f64,
) -> (Option<RangeCheck>, Option<RateCheck>, Option<RateCheck>) {
    match measured {
        None => (None, None, None),
        Some((range, v, a)) => {
            let far = range.min.abs().max(range.max.abs());
            let far = if far.is_finite() { far } else { 0.0 };
            let ulp = f64::EPSILON * far;
            (
                Some(range),
                Some(RateCheck::measured(v, v_limit, 4.0 * ulp / period_s)),
                Some(RateCheck::measured(
                    a,
                    a_limit,
                    16.0 * ulp / (period_s * period_s),
                )),
            )
        }
    }
}
