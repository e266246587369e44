//! Stitching: the legs streamed in order into one tick sequence, each tick written to
//! `scan.csv`, followed by the robot and checked against every limit. Memory does not grow
//! with the number of ticks (the figure keeps one point per [`FIGURE_STEP_MM`] of path).

use nalgebra::{Rotation3, Vector3};

use crate::io::output::PendingFile;
use crate::robot::{JointFollower, Robot};
use crate::so3;

use super::axes;
use super::config::ScanSetup;
use super::legs::{AxesAt, Leg, Motion, Phase};
use super::line::{LineCursor, LineGeometry, ProbeTable};
use super::summary::{RangeCheck, RateCheck};
use super::surface::SurfacePoint;
use super::ScanError;

/// The header of `scan.csv` (without a robot), without the newline.
pub const SCAN_HEADER: &str = "k,t,section,phase,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33,qw,qx,qy,qz,track_mm,track_mm_s,rotary_deg,rotary_deg_s";

/// The columns appended to [`SCAN_HEADER`] when a robot is configured.
pub const SCAN_JOINT_COLUMNS: &str = ",q1,q2,q3,q4,q5,q6";

/// Relative slack of the track and rotary range checks: a clamped angle converted from rad to
/// deg may land an ulp or two beyond the limit it was clamped to.
pub const RANGE_SLACK_REL: f64 = 1e-12;

/// The figure keeps a tool point when it is this far from the last one kept, mm.
pub const FIGURE_STEP_MM: f64 = 0.5;

/// A line of `scan.csv`, formatted with ryu (shortest round-trip text).
struct Row {
    buf: Vec<u8>,
    ryu: ryu::Buffer,
}

impl Row {
    fn new() -> Row {
        Row {
            buf: Vec::with_capacity(512),
            ryu: ryu::Buffer::new(),
        }
    }

    fn float(&mut self, x: f64) {
        self.buf.push(b',');
        let text = if x.is_finite() {
            self.ryu.format_finite(x)
        } else {
            self.ryu.format(x)
        };
        self.buf.extend_from_slice(text.as_bytes());
    }

    fn text(&mut self, s: &str) {
        self.buf.push(b',');
        self.buf.extend_from_slice(s.as_bytes());
    }
}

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

struct Stitcher<'a> {
    setup: &'a ScanSetup,
    file: PendingFile,
    row: Row,
    follower: Option<JointFollower<'a>>,
    k: u64,
    prev: Option<Previous>,
    out: Stitched,
    figure_last: Option<(Phase, Vector3<f64>)>,
}

impl Stitcher<'_> {
    /// Streams one tick: pose (part frame), axes, and for scan ticks the surface point.
    fn tick(
        &mut self,
        phase: Phase,
        section_id: i64,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        axes_at: AxesAt,
        surface: Option<&SurfacePoint>,
    ) -> Result<(), ScanError> {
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
        let (mut track_v, mut rotary_v) = (0.0, 0.0);
        let o = &mut self.out;
        if let Some(p) = &self.prev {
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
                .max(so3::distance(&p.base_rotation, &base_rotation) / period);
            track_v = (axes_at.track_mm - p.axes.track_mm) / period;
            rotary_v = (axes_at.rotary_rad - p.axes.rotary_rad) / period;
            if let Some((_, v, a)) = o.track.as_mut() {
                *v = v.max(track_v.abs());
                *a = a.max(((track_v - p.track_v) / period).abs());
            }
            if let Some((_, v, a)) = o.rotary.as_mut() {
                *v = v.max(rotary_v.abs());
                *a = a.max(((rotary_v - p.rotary_v) / period).abs());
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
        if let Some(sp) = surface {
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
        let keep = match self.figure_last {
            Some((ph, last)) => ph != phase || (position - last).norm() >= FIGURE_STEP_MM,
            None => true,
        };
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

        let joints = match self.follower.as_mut() {
            Some(f) => Some(f.step(k, t_s, &base_position, &base_rotation)?),
            None => None,
        };
        let r = &mut self.row;
        r.buf.clear();
        {
            use std::io::Write;
            let _ = write!(r.buf, "{k}");
        }
        r.float(t_s);
        {
            use std::io::Write;
            let _ = write!(r.buf, ",{section_id}");
        }
        r.text(phase.name());
        for v in position.iter() {
            r.float(*v);
        }
        let m = rotation.matrix();
        for i in 0..3 {
            for j in 0..3 {
                r.float(m[(i, j)]);
            }
        }
        let q = so3::to_quaternion(rotation);
        let q = q.as_ref();
        for v in [q.w, q.i, q.j, q.k] {
            r.float(v);
        }
        r.float(axes_at.track_mm);
        r.float(track_v);
        r.float(axes_at.rotary_rad.to_degrees());
        r.float(rotary_v.to_degrees());
        if let Some(j) = &joints {
            for v in j.q {
                r.float(v);
            }
        }
        r.buf.push(b'\n');
        self.file.write_all(&r.buf)?;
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
        Ok(())
    }
}

/// A planned line as the stitch needs it.
pub struct LineRef<'a> {
    pub geometry: LineGeometry<'a>,
    pub table: &'a ProbeTable,
    pub profile: crate::profile::Profile,
    pub section_id: i64,
    pub axes: AxesAt,
}

/// Streams every leg into `file` (header included) and returns what was measured.
pub fn stitch<'a>(
    setup: &'a ScanSetup,
    robot: Option<&'a Robot>,
    lines: &[LineRef<'_>],
    legs: &[Leg],
    mut file: PendingFile,
) -> Result<(PendingFile, Stitched), ScanError> {
    let mut header = SCAN_HEADER.to_string();
    if robot.is_some() {
        header.push_str(SCAN_JOINT_COLUMNS);
    }
    header.push('\n');
    file.write_all(header.as_bytes())?;
    let range = |limits: [f64; 2]| RangeCheck {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        limits,
        within: true,
    };
    let mut s = Stitcher {
        setup,
        file,
        row: Row::new(),
        follower: robot
            .map(|r| r.follower(setup.limits.period_s))
            .transpose()?,
        k: 0,
        prev: None,
        out: Stitched {
            ticks: 0,
            lines: Vec::with_capacity(lines.len()),
            transition_ticks: Vec::with_capacity(lines.len() + 1),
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
            max_normal_error_deg: 0.0,
            max_standoff_error_mm: 0.0,
            max_tool_step_mm: 0.0,
            robot: None,
            figure_path: Vec::new(),
        },
        figure_last: None,
    };
    // A tick shared by two legs (the end of one, the start of the next) is written once: by
    // the scan line when one of the two is a line, else by the earlier leg.
    let mut move_ticks = 0u64;
    for (li, leg) in legs.iter().enumerate() {
        match leg.motion {
            Motion::Scan { line } => {
                s.out.transition_ticks.push(move_ticks);
                move_ticks = 0;
                let lr = &lines[line];
                let mut cursor = LineCursor::new(lr.geometry, lr.table);
                s.out.lines.push(LineTicks {
                    first: s.k,
                    ..LineTicks::default()
                });
                for j in 0..=leg.profile.n() {
                    let sample =
                        cursor
                            .at(leg.profile.distance_mm(j))
                            .map_err(|e| ScanError::Surface {
                                line,
                                section: lr.section_id,
                                source: e,
                            })?;
                    s.tick(
                        Phase::Scan,
                        lr.section_id,
                        &sample.position,
                        &sample.rotation,
                        lr.axes,
                        Some(&sample.surface),
                    )?;
                }
                if let Some(l) = s.out.lines.last_mut() {
                    l.last = s.k - 1;
                }
            }
            _ => {
                let id = lines[leg.line].section_id;
                let first = if li == 0 { 0 } else { 1 };
                let next_is_line =
                    matches!(legs.get(li + 1), Some(l) if matches!(l.motion, Motion::Scan { .. }));
                let last = leg.profile.n() - u64::from(next_is_line);
                for j in first..=last {
                    let (p, r, a) = leg.pose(j);
                    s.tick(leg.phase, id, &p, &r, a, None)?;
                    move_ticks += 1;
                }
            }
        }
    }
    s.out.transition_ticks.push(move_ticks);
    s.out.ticks = s.k;
    for range in [s.out.track.as_mut(), s.out.rotary.as_mut()]
        .into_iter()
        .flatten()
        .map(|(r, _, _)| r)
    {
        // the rotary's limits are clamped in rad and reported in deg: allow the round trip
        let slack = RANGE_SLACK_REL * range.limits[0].abs().max(range.limits[1].abs()).max(1.0);
        range.within = range.min >= range.limits[0] - slack && range.max <= range.limits[1] + slack;
    }
    s.out.robot = s.follower.map(|f| f.finish());
    Ok((s.file, s.out))
}

/// The rate checks of a stitch's axis maxima.
pub fn axis_checks(
    measured: Option<(RangeCheck, f64, f64)>,
    v_limit: Option<f64>,
    a_limit: Option<f64>,
) -> (Option<RangeCheck>, Option<RateCheck>, Option<RateCheck>) {
    match measured {
        None => (None, None, None),
        Some((range, v, a)) => (
            Some(range),
            Some(RateCheck::new(v, v_limit)),
            Some(RateCheck::new(a, a_limit)),
        ),
    }
}
