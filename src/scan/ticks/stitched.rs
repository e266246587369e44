//! What the stitch measures as the ticks go by ([`Stitched`]: tool and angular speeds, the
//! axes' speeds, accelerations and ranges, per line and in all, the normal and standoff errors,
//! the figure's path), one tick at a time from the previous one, and the rate checks of its axis
//! maxima ([`axis_checks`]).

use nalgebra::{Rotation3, Vector3};

use crate::so3;
use crate::tick::Phase;

use crate::scan::axes::AxesAt;
use crate::scan::checks::{RangeCheck, RateCheck};
use crate::scan::setup::ScanSetup;
use crate::scan::surface::SurfacePoint;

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
    pub(super) fn measure_rates(
        &mut self,
        p: &Previous,
        here: &Here<'_>,
        phase: Phase,
        period: f64,
    ) -> (f64, f64) {
        let Here {
            position,
            rotation,
            base_position,
            base_rotation,
            axes: axes_at,
        } = *here;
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
    pub(super) fn measure_positions(&mut self, phase: Phase, axes_at: AxesAt) {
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
    pub(super) fn measure_normal(
        &mut self,
        setup: &ScanSetup,
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        sp: &SurfacePoint,
    ) {
        let o = self;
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

/// The previous tick, as the rates of the next are differenced from it.
pub(super) struct Previous {
    pub position: Vector3<f64>,
    pub rotation: Rotation3<f64>,
    pub base_position: Vector3<f64>,
    pub base_rotation: Rotation3<f64>,
    pub axes: AxesAt,
    /// The track's speed on that tick, mm/s.
    pub track_v: f64,
    /// The rotary's speed on that tick, rad/s.
    pub rotary_v: f64,
}

/// Where the tool (part frame and robot base frame) and the axes are on the tick being
/// measured.
#[derive(Clone, Copy)]
pub(super) struct Here<'a> {
    pub position: &'a Vector3<f64>,
    pub rotation: &'a Rotation3<f64>,
    pub base_position: &'a Vector3<f64>,
    pub base_rotation: &'a Rotation3<f64>,
    pub axes: AxesAt,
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
