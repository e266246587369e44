//! One scan line: the probe held at normal incidence over one section, its ticks placed at
//! the arc lengths of the quantised trapezoid along the probe's own path, and slowed down
//! where the surface bends too sharply for the angular speed limit.
//!
//! The probe path q(v) = X(v) − h·b(v) (X the surface point, b the unit beam direction, h the
//! standoff, v ∈ [0, V] the curve parameter counted from the line's start) is tabulated on
//! panels of at most [`PANEL_MM`] whose nodes include the section curve's knots (a spline's
//! third derivative jumps there, so q's speed has a kink, which a panel straddling it would
//! smooth over: on a smoothing spline of examples/blade-scan, uniform panels put the ticks
//! 0.05 % too far apart): at each node its speed σ = |dq/dv| by a central difference (step
//! [`FD_STEP_MM`], relative error ~1e-9), and its arc length by Simpson's rule on each panel
//! (σ at the panel's middle too). The tick with arc length S_k is found by inverting the
//! cubic Hermite interpolant of s(v) through the nodes' (s, σ) (Newton, bracketed), then the
//! surface point, normal and pose are evaluated exactly at that v: the pose is exactly normal
//! to the fitted surface whatever the table's error, which only moves the tick along the path
//! by ~h⁴ s⁽⁴⁾/384 (below 1e-8 mm for panels of [`PANEL_MM`] on a blade).

use nalgebra::{Matrix3, Rotation3, Vector3};

pub use super::robot_slowdown::LineSlowing;
use crate::io::config::SlowdownKind;
use crate::planner::scaled;
use crate::profile::{Limits, Profile, ProfileError};
use crate::so3;

use super::config::{Probe, XAxis};
use super::linked::LinkedAxes;
use super::step_test::{Judgement, StepTest, STEP_SPEED_CUT};
use super::surface::{Surface, SurfaceError, SurfacePoint, Warm};
use hermite_panel::HermitePanel;

/// Target panel length of the probe-path table, mm of curve parameter.
pub const PANEL_MM: f64 = 0.25;

/// Fewest panels of a table.
const MIN_PANELS: usize = 64;

/// Most panels of a table (a 1 km section at 0.25 mm): bounds the memory a config can ask for.
const MAX_PANELS: usize = 4_000_000;

/// Step of the central difference for the probe path's speed, mm of parameter: balances the
/// truncation error δ²|q'''|/6 (~1e-10 for curvature radii of ~10 mm) against round-off
/// ε|q|/δ (~2e-10 for coordinates of ~300 mm).
pub const FD_STEP_MM: f64 = 2.5e-4;

/// Rounds of replanning allowed to bring the angular speed within its limit.
const MAX_SLOWDOWN_ROUNDS: usize = 32;

/// The most a round may cut the speed (a fraction of the last round's): a line needing a
/// larger cut takes several rounds, so a step is found after at most 16 times the line's
/// full-speed ticks, not after the 680-fold cut its first measurement asked for.
const MAX_CUT_PER_ROUND: f64 = 1.0 / 16.0;

/// Where and how a line is scanned.
#[derive(Debug, Clone, Copy)]
pub struct LineGeometry<'a> {
    /// The surface.
    pub surface: Surface<'a>,
    /// Section index in scan order.
    pub index: usize,
    /// Curve parameter of the first scan tick, mm.
    pub u_start: f64,
    /// Curve parameter of the last scan tick, mm.
    pub u_end: f64,
    /// Orientation of T × S that faces outside: +1 or −1.
    pub normal_sign: f64,
    /// Tool x = x_sense · tangent(+u).
    pub x_sense: f64,
    /// The probe settings.
    pub probe: Probe,
}

/// The probe at one point of a line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeSample {
    /// The surface point, with its normal oriented outwards.
    pub surface: SurfacePoint,
    /// Tool point, mm, in the part frame.
    pub position: Vector3<f64>,
    /// Tool orientation in the part frame (columns: x, y, z).
    pub rotation: Rotation3<f64>,
}

/// The tool pose over a surface point: z = −n (into the part), x along `x_dir` made
/// orthogonal to z, y = z × x, then turned by `tilt_rad` about y; the tool point is the surface
/// point minus `standoff_mm` along the (tilted) z axis.
///
/// ```
/// use lieplan::scan::config::{Outside, Probe, XAxis};
/// use lieplan::scan::line::tool_pose;
/// use nalgebra::Vector3;
/// let probe = Probe {
///     standoff_mm: 20.0,
///     tilt_rad: 0.0,
///     outside: Outside::Direction(Vector3::z()),
///     x_axis: XAxis::Line,
/// };
/// // a flat floor facing up, scanned along +x: the beam points down, the probe 20 mm above
/// let (p, r) = tool_pose(&Vector3::new(1.0, 2.0, 0.0), &Vector3::z(), &Vector3::x(), &probe);
/// assert_eq!(p, Vector3::new(1.0, 2.0, 20.0));
/// assert_eq!(r * Vector3::z(), -Vector3::z());
/// assert_eq!(r * Vector3::x(), Vector3::x());
/// ```
pub fn tool_pose(
    position: &Vector3<f64>,
    outward_normal: &Vector3<f64>,
    x_dir: &Vector3<f64>,
    probe: &Probe,
) -> (Vector3<f64>, Rotation3<f64>) {
    let z = -outward_normal;
    let x = (x_dir - z * x_dir.dot(&z)).normalize();
    let y = z.cross(&x);
    let r0 = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    let r = if probe.tilt_rad == 0.0 {
        r0
    } else {
        r0 * Rotation3::from_axis_angle(&Vector3::y_axis(), probe.tilt_rad)
    };
    let beam = r.matrix().column(2).into_owned();
    (position - beam * probe.standoff_mm, r)
}

impl LineGeometry<'_> {
    /// +1 when the line runs towards larger u.
    pub fn direction(&self) -> f64 {
        if self.u_end >= self.u_start {
            1.0
        } else {
            -1.0
        }
    }

    /// V = |u_end − u_start|, mm.
    pub fn parameter_length(&self) -> f64 {
        (self.u_end - self.u_start).abs()
    }

    /// The probe at v (mm of parameter from the start, may lie slightly outside [0, V]).
    pub fn at(&self, v: f64, warm: &mut Warm) -> Result<ProbeSample, SurfaceError> {
        let u = self.u_start + self.direction() * v;
        let mut surface = self.surface.point(self.index, u, warm)?;
        surface.normal *= self.normal_sign;
        let x_dir = surface.tangent * self.x_sense;
        let (position, rotation) =
            tool_pose(&surface.position, &surface.normal, &x_dir, &self.probe);
        Ok(ProbeSample {
            surface,
            position,
            rotation,
        })
    }
}

/// Arc length of the probe path against the line's parameter, tabulated.
#[derive(Debug, Clone)]
pub struct ProbeTable {
    /// The nodes v_j, mm of curve parameter from the line's start (v_0 = 0, v_M = V).
    pub v: Vec<f64>,
    /// s at the nodes, mm (s_0 = 0).
    pub s: Vec<f64>,
    /// ds/dv at the nodes.
    pub sigma: Vec<f64>,
    /// Largest rotation per mm of probe path over a panel, rad/mm.
    pub max_turn_rad_mm: f64,
    /// Arc length s at the middle of that panel, mm.
    pub max_turn_at_mm: f64,
    /// Arc-weighted mean of the outward normal (unit), part frame.
    pub mean_normal: Vector3<f64>,
    /// Surface length of the line, mm (∫|X'| dv by Simpson on the same panels).
    pub surface_length_mm: f64,
}

impl ProbeTable {
    /// The nodes v_0 = 0 < … < v_M = V: the curve's knots inside the line, each gap cut into
    /// equal panels of at most [`PANEL_MM`] (smaller for a short line, so that M ≥ about
    /// [`MIN_PANELS`]; larger for a huge one, so that M ≤ about [`MAX_PANELS`]).
    fn nodes(line: &LineGeometry<'_>) -> Vec<f64> {
        let big_v = line.parameter_length();
        let panel = PANEL_MM
            .min(big_v / MIN_PANELS as f64)
            .max(big_v / MAX_PANELS as f64);
        let curve = line.surface.curve(line.index);
        let dir = line.direction();
        let mut breaks: Vec<f64> = curve
            .knots_between(line.u_start, line.u_end)
            .iter()
            .map(|&u| (u - line.u_start) * dir)
            .filter(|&v| v > 0.0 && v < big_v)
            .collect();
        if dir < 0.0 {
            breaks.reverse();
        }
        breaks.push(big_v);
        let mut nodes = Vec::with_capacity((big_v / panel) as usize + breaks.len() + 1);
        nodes.push(0.0);
        let mut from = 0.0;
        for &to in &breaks {
            let count = ((to - from) / panel).ceil().max(1.0) as usize;
            let h = (to - from) / count as f64;
            for k in 1..count {
                nodes.push(from + h * k as f64);
            }
            nodes.push(to);
            from = to;
        }
        nodes
    }

    /// Tabulates the probe path of `line`.
    pub fn build(line: &LineGeometry<'_>) -> Result<ProbeTable, SurfaceError> {
        let nodes = ProbeTable::nodes(line);
        let panels = nodes.len() - 1;
        let mut warm = Warm::default();
        let d = FD_STEP_MM;
        let speed = |v: f64, warm: &mut Warm| -> Result<(f64, f64), SurfaceError> {
            let a = line.at(v - d, warm)?;
            let b = line.at(v + d, warm)?;
            Ok((
                (b.position - a.position).norm() / (2.0 * d),
                (b.surface.position - a.surface.position).norm() / (2.0 * d),
            ))
        };
        let mut s = Vec::with_capacity(panels + 1);
        let mut sigma = Vec::with_capacity(panels + 1);
        let mut prev = line.at(0.0, &mut warm)?;
        let (mut sig_prev, mut surf_prev) = speed(0.0, &mut warm)?;
        s.push(0.0);
        sigma.push(sig_prev);
        let mut surface_length = 0.0;
        let mut max_turn = 0.0f64;
        let mut max_turn_at = 0.0;
        let mut normal_sum = prev.surface.normal * 0.0;
        for j in 1..=panels {
            let v = nodes[j];
            let h = v - nodes[j - 1];
            let (sig_mid, surf_mid) = speed(v - 0.5 * h, &mut warm)?;
            let here = line.at(v, &mut warm)?;
            let (sig, surf) = speed(v, &mut warm)?;
            let ds = h / 6.0 * (sig_prev + 4.0 * sig_mid + sig);
            let s_prev = s[j - 1];
            s.push(s_prev + ds);
            sigma.push(sig);
            surface_length += h / 6.0 * (surf_prev + 4.0 * surf_mid + surf);
            let turn = so3::distance(&prev.rotation, &here.rotation) / ds;
            if turn > max_turn {
                max_turn = turn;
                max_turn_at = s_prev + 0.5 * ds;
            }
            normal_sum += (prev.surface.normal + here.surface.normal) * (0.5 * ds);
            prev = here;
            sig_prev = sig;
            surf_prev = surf;
        }
        let mean_normal = normal_sum.try_normalize(0.0).unwrap_or(prev.surface.normal);
        Ok(ProbeTable {
            v: nodes,
            s,
            sigma,
            max_turn_rad_mm: max_turn,
            max_turn_at_mm: max_turn_at,
            mean_normal,
            surface_length_mm: surface_length,
        })
    }

    /// Length of the probe path, mm.
    pub fn length_mm(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// Panels.
    pub fn panels(&self) -> usize {
        self.s.len() - 1
    }

    /// The probe arc length s(v) and its derivative ds/dv at the parameter `v_mm` (clamped to
    /// [0, V]), from the same cubic Hermite interpolant [`ProbeTable::invert`] inverts (so
    /// `arc_at(invert(s)) = s` to round-off), searching from panel `*hint` (updated).
    pub fn arc_at(&self, v_mm: f64, hint: &mut usize) -> (f64, f64) {
        let v = v_mm.clamp(0.0, self.v[self.panels()]);
        let j = panel_holding(&self.v, v, *hint);
        *hint = j;
        let h = self.v[j + 1] - self.v[j];
        let tau = ((v - self.v[j]) / h).clamp(0.0, 1.0);
        let panel = self.panel(j);
        (panel.arc_mm(self.s[j], tau), panel.slope_mm(tau) / h)
    }

    /// Panel `j`'s cubic Hermite of s over τ = (v − v_j)/h.
    fn panel(&self, j: usize) -> HermitePanel {
        let h = self.v[j + 1] - self.v[j];
        HermitePanel {
            ds_mm: self.s[j + 1] - self.s[j],
            m0_mm: h * self.sigma[j],
            m1_mm: h * self.sigma[j + 1],
        }
    }

    /// The parameter v at probe arc length `s_mm`, searching forward from panel `*hint` (which
    /// is updated). `s_mm` is clamped to [0, length]; the end returns V exactly.
    pub fn invert(&self, s_mm: f64, hint: &mut usize) -> f64 {
        let m = self.panels();
        if s_mm <= 0.0 {
            *hint = 0;
            return 0.0;
        }
        if s_mm >= self.length_mm() {
            *hint = m - 1;
            return self.v[m];
        }
        let j = panel_holding(&self.s, s_mm, *hint);
        *hint = j;
        let h = self.v[j + 1] - self.v[j];
        let tau = self
            .panel(j)
            .root(s_mm - self.s[j], hermite_panel::stopping_residual_mm(s_mm))
            .tau;
        self.v[j] + h * tau
    }
}

/// The panel j of the increasing `nodes` (v or s of a table of M = len − 1 panels) with
/// nodes[j] ≤ x < nodes[j + 1], or the last panel for x at or past its start, or the first for
/// x below nodes[1]: searched from panel `hint` (clamped to the last), down then up, so that
/// a cursor's increasing x costs O(1) a step.
fn panel_holding(nodes: &[f64], x: f64, hint: usize) -> usize {
    let m = nodes.len() - 1;
    let mut j = hint.min(m - 1);
    while j > 0 && nodes[j] > x {
        j -= 1;
    }
    while j + 1 < m && nodes[j + 1] <= x {
        j += 1;
    }
    j
}

/// Streams the probe samples of a line at increasing probe arc length.
#[derive(Debug, Clone)]
pub struct LineCursor<'a> {
    line: LineGeometry<'a>,
    table: &'a ProbeTable,
    hint: usize,
    warm: Warm,
}

impl<'a> LineCursor<'a> {
    /// A cursor at the line's start.
    pub fn new(line: LineGeometry<'a>, table: &'a ProbeTable) -> LineCursor<'a> {
        LineCursor {
            line,
            table,
            hint: 0,
            warm: Warm::default(),
        }
    }

    /// The probe at arc length `s_mm` of its path from the line's start.
    pub fn at(&mut self, s_mm: f64) -> Result<ProbeSample, SurfaceError> {
        let v = self.table.invert(s_mm, &mut self.hint);
        self.line.at(v, &mut self.warm)
    }
}

/// A line's profile after the angular speed check.
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlan {
    /// The profile actually planned.
    pub profile: Profile,
    /// Factor applied to the speed limit (the acceleration limit by its square); 1 when the
    /// line was not slowed down.
    pub speed_scale: f64,
    /// Largest tool angular speed over the ticks at full speed, rad/s.
    pub full_speed_angular_rad_s: f64,
    /// Probe arc length of the tick where it occurred, mm.
    pub full_speed_angular_at_mm: f64,
    /// Largest tool angular speed over the ticks as planned, rad/s (≤ the limit).
    pub angular_rad_s: f64,
    /// Largest | |q_k − q_{k−1}| − s_k | over the ticks as planned, mm: how closely the probe
    /// follows the trapezoid (chord against arc, and the table's error).
    pub max_step_error_mm: f64,
}

/// Why a line cannot be planned.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LineError {
    /// The surface has no normal somewhere on the line.
    #[error(transparent)]
    Surface(#[from] SurfaceError),
    /// No profile for the line's length and limits.
    #[error(transparent)]
    Profile(#[from] ProfileError),
    /// No speed found that keeps the angular limit.
    #[error("no speed within {rounds} rounds keeps the angular speed within {limit_deg_s:.3} deg/s (last scale {scale:.3e})")]
    SlowdownFailed {
        rounds: usize,
        limit_deg_s: f64,
        scale: f64,
    },
    /// Slowing down did not slow the turning: the orientation changes by nearly a step.
    #[error("the tool orientation changes by nearly a step at {at_mm:.3} mm along the probe path: slowing the line further, to {scale:.3e} of its full speed, lowered its angular speed only from {from_deg_s:.3} to {to_deg_s:.3} deg/s (limit {limit_deg_s:.3} deg/s), so no speed keeps the limit; the fitted surface has a kink or a fold there (check the section's fit and its neighbours)")]
    OrientationStep {
        at_mm: f64,
        scale: f64,
        from_deg_s: f64,
        to_deg_s: f64,
        limit_deg_s: f64,
    },
}

/// Largest angular speed (rad/s) over the ticks of `profile`, the arc length where it occurs,
/// and the largest step error (mm): the local rule's dry run, without its caps.
fn measure(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    profile: &Profile,
    linked: Option<&LinkedAxes>,
) -> Result<(f64, f64, f64), LineError> {
    let m = super::line_slowdown::dry_run(
        line,
        table,
        profile,
        f64::INFINITY,
        None,
        false,
        0.0,
        linked,
    )?;
    Ok((m.max_w, m.at_mm, m.max_step_error_mm))
}

/// Plans the line's profile under `limits`; when a tick would turn the tool faster than
/// `max_angular_rad_s`, scales the speed limit by ω_max/ω (the acceleration limit by its
/// square: the same path in a uniformly slower time) and replans until every tick is within
/// the limit. ω is measured on the ticks; the scale is taken relative to the quantised speed
/// v' actually planned, times ω_max/ω less 1e-6, so each round lowers v' and adds at least one
/// tick (a tick's rotation is proportional to the speed to first order: one round usually
/// suffices).
///
/// With `slowdown` = [`SlowdownKind::Local`] the line is slowed only where it turns too fast
/// instead (`line_slowdown.rs`). With a jerk limit the local profile's plateaus are not
/// time-optimal (a slow stretch is crossed at its lowest cap, `profile/local_scurve.rs`): where
/// the whole-line rule gives the shorter line, and the robot asked for no caps, that is taken.
pub fn plan_line(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    slowdown: SlowdownKind,
    robot: &LineSlowing,
    linked: Option<&LinkedAxes>,
) -> Result<LinePlan, LineError> {
    // the robot's scale first (robot.auto_slow: whole-line, or the local rule's last resort);
    // the angular check then runs on the slower line. scaled(·, 1) is exact
    let limits = &scaled(limits, robot.scale);
    if slowdown == SlowdownKind::Local {
        let local = super::line_slowdown::plan_line_local(
            line,
            table,
            limits,
            max_angular_rad_s,
            &robot.cuts,
            MAX_CUT_PER_ROUND,
            STEP_SPEED_CUT,
            linked,
        )?;
        let slowed = matches!(local.profile.shape, crate::profile::Shape::Local(_));
        if limits.max_jerk_mm_s3.is_some() && slowed && robot.cuts.is_empty() {
            if let Ok(whole) =
                plan_line_whole(line, table, limits, max_angular_rad_s, robot, linked)
            {
                if whole.profile.n() < local.profile.n() {
                    return Ok(whole);
                }
            }
        }
        return Ok(local);
    }
    plan_line_whole(line, table, limits, max_angular_rad_s, robot, linked)
}

/// [`plan_line`] with `slowdown = "whole-line"`, under `limits` already scaled by the robot's
/// factor (`robot.scale`, which the reported `speed_scale` includes).
fn plan_line_whole(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    robot: &LineSlowing,
    linked: Option<&LinkedAxes>,
) -> Result<LinePlan, LineError> {
    let length = table.length_mm();
    let full = Profile::new(length, limits)?;
    let (w_full, at_full, err_full) = measure(line, table, &full, linked)?;
    let full_speed_mm_s = full.velocity_mm_s;
    let mut plan = LinePlan {
        profile: full,
        speed_scale: robot.scale,
        full_speed_angular_rad_s: w_full,
        full_speed_angular_at_mm: at_full,
        angular_rad_s: w_full,
        max_step_error_mm: err_full,
    };
    let mut w = w_full;
    let mut scale = 1.0;
    // the step test's reference round keeps its planned speed (the same on every tick of the
    // plateau, where ω is largest)
    let mut step = StepTest::new(STEP_SPEED_CUT, w_full, full_speed_mm_s);
    if w <= max_angular_rad_s {
        return Ok(plan);
    }
    for _ in 0..MAX_SLOWDOWN_ROUNDS {
        // relative to the speed actually planned (the quantised v' ≤ v), so that each round
        // lowers v' and adds at least one tick
        scale = plan.profile.velocity_mm_s / limits.max_velocity_mm_s
            * (max_angular_rad_s / w).max(MAX_CUT_PER_ROUND)
            * (1.0 - 1e-6);
        let profile = Profile::new(length, &scaled(limits, scale))?;
        let (w_new, at, err) = measure(line, table, &profile, linked)?;
        let f = profile.velocity_mm_s / step.reference();
        if let Judgement::Step { from_rad_s } =
            step.judge(f, w_new, max_angular_rad_s, || profile.velocity_mm_s)
        {
            return Err(LineError::OrientationStep {
                at_mm: at,
                scale: profile.velocity_mm_s / full_speed_mm_s,
                from_deg_s: from_rad_s.to_degrees(),
                to_deg_s: w_new.to_degrees(),
                limit_deg_s: max_angular_rad_s.to_degrees(),
            });
        }
        w = w_new;
        plan.profile = profile;
        plan.speed_scale = scale * robot.scale;
        plan.angular_rad_s = w_new;
        plan.max_step_error_mm = err;
        if w <= max_angular_rad_s {
            return Ok(plan);
        }
    }
    Err(LineError::SlowdownFailed {
        rounds: MAX_SLOWDOWN_ROUNDS,
        limit_deg_s: max_angular_rad_s.to_degrees(),
        scale,
    })
}

/// Tool x sense of a line: with [`XAxis::Travel`] the direction of travel; with
/// [`XAxis::Line`] the direction `reference` (the first line's travel) projected on the
/// tangent.
pub fn x_sense(x_axis: XAxis, direction: f64, tangent_dot_reference: f64) -> f64 {
    match x_axis {
        XAxis::Travel => direction,
        XAxis::Line => {
            if tangent_dot_reference >= 0.0 {
                1.0
            } else {
                -1.0
            }
        }
    }
}

mod hermite_panel;

#[cfg(test)]
pub(super) mod plan_tests;
#[cfg(test)]
pub(super) mod tests;
