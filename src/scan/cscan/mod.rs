//! The C-scan grid (issue 19, docs/cscan.md): pulses at a fixed pitch of the beam's path on
//! the surface, the pulse rate that needs, and the spacing of neighbouring lines against the
//! beam ([`spacing`]). Pure maths, no I/O: the pulses are streamed ([`LinePulses`]) and
//! written by [`crate::scan::Scan::write`] as `triggers.csv`.
//!
//! The beam's surface point on line i is the section point X(v) = C_i(u_start ± v) the probe
//! is posed over ([`super::line::tool_pose`]: the tool point is X less the standoff along the
//! beam, tilt included), so the beam's surface path is the section curve itself and its arc
//! length is U(v) = ∫₀ᵛ |C_i'(u(w))| dw, by 8-point Gauss-Legendre on the probe table's panels
//! (split at the curve's knots, where the integrand is smooth: error ~1e-15 relative on
//! 0.25 mm panels). Pulse i sits where U(v) = i·pitch (Newton on U' = |C'|, bracketed in the
//! panel), at probe arc length s* = s(v) (the probe table's Hermite interpolant, the one the
//! ticks are placed by). Between ticks k and k+1 the probe runs at the tick's constant speed
//! along its path (the quantised trapezoid's model, eq. 19), so the pulse's time is
//! t = (k + τ)·T with τ = (s* − S_k)/(S_{k+1} − S_k), and the tool orientation at t is the
//! geodesic R_k·exp(τ·log(R_kᵀR_{k+1})) (eq. 14) between the ticks' poses.

pub mod config;
pub mod index;
pub mod spacing;
pub mod summary;

use nalgebra::Vector3;

pub use config::{Cscan, CscanConfig, MAX_OVERLAP};

use crate::path::quadrature::gauss8;
use crate::profile::Profile;
use crate::so3;
use crate::tick::Trigger;

use super::line::{LineCursor, LineGeometry, ProbeTable};
use super::surface::{SurfaceError, Warm};

/// Tolerance of a pulse's surface arc length, mm: Newton stops when |U(v) − i·pitch| is
/// below it (round-off of U is ~1e-13 mm on a 1 m line).
const ARC_TOL_MM: f64 = 1e-12;

/// Newton iterations allowed per pulse (converges in 3 to 5 on a smooth panel).
const MAX_NEWTON: usize = 50;

/// The surface arc length of a line's beam path against the line's parameter v, tabulated at
/// the nodes of its [`ProbeTable`].
#[derive(Debug, Clone)]
pub struct SurfaceArc {
    /// The nodes v_j, mm (the probe table's).
    v: Vec<f64>,
    /// U(v_j), mm, U(0) = 0.
    u: Vec<f64>,
}

/// |dX/dv| = |C_i'(u)| at v: the beam's surface speed per unit of line parameter.
fn surface_rate(line: &LineGeometry<'_>, v: f64) -> f64 {
    let u = line.u_start + line.direction() * v;
    line.surface.curve(line.index).derivative(u).norm()
}

impl SurfaceArc {
    /// Tabulates U on the probe table's nodes.
    pub fn build(line: &LineGeometry<'_>, table: &ProbeTable) -> SurfaceArc {
        let f = |v: f64| surface_rate(line, v);
        let mut u = Vec::with_capacity(table.v.len());
        u.push(0.0);
        for w in table.v.windows(2) {
            let last = u[u.len() - 1];
            u.push(last + gauss8(&f, w[0], w[1]));
        }
        SurfaceArc {
            v: table.v.clone(),
            u,
        }
    }

    /// The surface length of the line, mm.
    pub fn length_mm(&self) -> f64 {
        self.u[self.u.len() - 1]
    }

    fn panel(&self, v: f64, hint: &mut usize) -> usize {
        let m = self.v.len() - 1;
        let mut j = (*hint).min(m - 1);
        while j > 0 && self.v[j] > v {
            j -= 1;
        }
        while j + 1 < m && self.v[j + 1] <= v {
            j += 1;
        }
        *hint = j;
        j
    }

    /// U(v), mm, v clamped to [0, V].
    pub fn at(&self, line: &LineGeometry<'_>, v: f64, hint: &mut usize) -> f64 {
        let v = v.clamp(0.0, self.v[self.v.len() - 1]);
        let j = self.panel(v, hint);
        self.u[j] + gauss8(&|w| surface_rate(line, w), self.v[j], v)
    }

    /// The parameter v where U(v) = `target_mm` (clamped to [0, length]), searching from
    /// panel `*hint` (updated).
    pub fn invert(&self, line: &LineGeometry<'_>, target_mm: f64, hint: &mut usize) -> f64 {
        let m = self.v.len() - 1;
        if target_mm <= 0.0 {
            return 0.0;
        }
        if target_mm >= self.length_mm() {
            *hint = m - 1;
            return self.v[m];
        }
        let mut j = (*hint).min(m - 1);
        while j > 0 && self.u[j] > target_mm {
            j -= 1;
        }
        while j + 1 < m && self.u[j + 1] <= target_mm {
            j += 1;
        }
        *hint = j;
        let (v0, v1) = (self.v[j], self.v[j + 1]);
        let (u0, u1) = (self.u[j], self.u[j + 1]);
        let (mut lo, mut hi) = (v0, v1);
        let mut v = v0 + (v1 - v0) * ((target_mm - u0) / (u1 - u0)).clamp(0.0, 1.0);
        let f = |w: f64| surface_rate(line, w);
        for _ in 0..MAX_NEWTON {
            let r = u0 + gauss8(&f, v0, v) - target_mm;
            if r.abs() <= ARC_TOL_MM {
                break;
            }
            if r > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let g = f(v);
            let next = if g > 0.0 { v - r / g } else { f64::NAN };
            v = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(1.0) {
                break;
            }
        }
        v
    }
}

/// The ratio of the beam's surface speed to the tool's speed along its path,
/// dU/ds = |C'(u)| / (ds/dv), at probe arc length `s_mm` of the line (clamped to the line).
/// On a convex surface of radius R under a standoff h it is R/(R + h); on a concave one, more
/// than 1. The pulse rate at tool speed ṡ is ṡ·ratio/pitch, so the tool speed the pulser
/// allows at s is [`pulser_speed_cap_mm_s`]: a speed-limit term v_max(s) of the path.
pub fn surface_speed_ratio(line: &LineGeometry<'_>, table: &ProbeTable, s_mm: f64) -> f64 {
    let mut hint = 0;
    let v = table.invert(s_mm, &mut hint);
    let (_, ds_dv) = table.arc_at(v, &mut hint);
    surface_rate(line, v) / ds_dv
}

/// The largest [`surface_speed_ratio`] over the probe table's nodes and panel middles, and
/// the probe arc length where it occurs, mm.
pub fn max_surface_speed_ratio(line: &LineGeometry<'_>, table: &ProbeTable) -> (f64, f64) {
    let mut best = (0.0f64, 0.0);
    let mut hint = 0;
    let mut at = |v: f64, best: &mut (f64, f64)| {
        let (s, ds_dv) = table.arc_at(v, &mut hint);
        let r = surface_rate(line, v) / ds_dv;
        if r > best.0 {
            *best = (r, s);
        }
    };
    for w in table.v.windows(2) {
        at(w[0], &mut best);
        at(0.5 * (w[0] + w[1]), &mut best);
    }
    at(table.v[table.v.len() - 1], &mut best);
    best
}

/// The fraction of the pulser's speed cap that the planner aims at, so that the ticks'
/// rounding keeps the pulse rate within `max_prf_hz`.
pub const PULSER_MARGIN: f64 = 1.0 - 1e-6;

/// The pulser's limit as a speed limit along the line (`slowdown = "local"`): on each panel of
/// the probe table the cap pitch·max_prf / ratio at the largest [`surface_speed_ratio`] of its
/// ends and middle (less 1e-6, so that the ticks keep it), collected on at most
/// [`crate::profile::MAX_INTERVALS`] bins; only the caps below nothing else are kept by the
/// caller's speed limit.
pub fn pulser_cuts(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    pitch_mm: f64,
    max_prf_hz: f64,
) -> Vec<crate::profile::Cut> {
    let mut bins = crate::profile::CapBins::new(table.length_mm(), table.v.len() as u64);
    let mut hint = 0;
    let mut ratio_at = |v: f64| {
        let (s, ds_dv) = table.arc_at(v, &mut hint);
        (s, surface_rate(line, v) / ds_dv)
    };
    let Some(&v0) = table.v.first() else {
        return Vec::new();
    };
    // each node's ratio once: a panel's end is the next one's start
    let (mut s0, mut r0) = ratio_at(v0);
    for w in table.v.windows(2) {
        let (_, rm) = ratio_at(0.5 * (w[0] + w[1]));
        let (s1, r1) = ratio_at(w[1]);
        let cap = pulser_speed_cap_mm_s(pitch_mm, max_prf_hz, r0.max(rm).max(r1)) * PULSER_MARGIN;
        bins.lower(s0, s1, cap, crate::profile::Binding::Pulser);
        (s0, r0) = (s1, r1);
    }
    bins.cuts()
}

/// The tool speed at which the pulses come at `max_prf_hz`: pitch·max_prf / ratio, mm/s
/// (ratio = [`surface_speed_ratio`]).
pub fn pulser_speed_cap_mm_s(pitch_mm: f64, max_prf_hz: f64, ratio: f64) -> f64 {
    pitch_mm * max_prf_hz / ratio
}

/// The pulses of a line: floor(length/pitch) + 1 of them, the first at the line's start.
/// The count is computed from the surface length with a relative slack of 1e-12, so that a
/// length of exactly n pitches gives n + 1 pulses.
pub fn pulse_count(surface_length_mm: f64, pitch_mm: f64) -> u64 {
    let n = (surface_length_mm / pitch_mm * (1.0 + 1e-12)).floor();
    if n.is_finite() && n >= 0.0 {
        n as u64 + 1
    } else {
        0
    }
}

/// A line as the pulses need it: geometry, tables, profile and where its ticks sit in the
/// scan.
#[derive(Debug, Clone)]
pub struct PulseLine<'a> {
    /// The line's geometry.
    pub geometry: LineGeometry<'a>,
    /// Its probe table.
    pub table: &'a ProbeTable,
    /// Its surface arc table.
    pub arc: &'a SurfaceArc,
    /// Its profile as planned.
    pub profile: Profile,
    /// Line number in scan order.
    pub line: usize,
    /// Its place across the part, mm.
    pub v_mm: f64,
    /// Tick of the scan at the line's start (S = 0).
    pub first_tick: u64,
    /// The track position and rotary angle along the line.
    pub axes: crate::scan::linked::LineAxes,
}

/// What a line's pulses measured, complete once [`LinePulses`] has returned `None`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PulseStats {
    /// Pulses yielded.
    pub pulses: u64,
    /// Largest |arc length between neighbouring pulses − pitch|, mm, the arc measured again
    /// by the curve's own adaptive quadrature ([`crate::path::Curve::arc_length`]).
    pub max_spacing_error_mm: f64,
    /// Largest surface speed over the line's ticks, (U(v_{k+1}) − U(v_k))/T, mm/s.
    pub max_surface_speed_mm_s: f64,
}

/// The tick bracket [k, k+1] a pulse falls in.
struct Bracket {
    k: u64,
    s0: f64,
    s1: f64,
    r0: nalgebra::Rotation3<f64>,
    r1: nalgebra::Rotation3<f64>,
    u1: f64,
}

/// Streams the pulses of one line in order (constant memory).
pub struct LinePulses<'a> {
    line: PulseLine<'a>,
    pitch_mm: f64,
    count: u64,
    next: u64,
    period_s: f64,
    cursor: LineCursor<'a>,
    warm: Warm,
    arc_hint: usize,
    tick_arc_hint: usize,
    tick_hint: usize,
    bracket: Option<Bracket>,
    last_u: Option<f64>,
    stats: PulseStats,
    done: bool,
}

impl<'a> LinePulses<'a> {
    /// The pulses of `line` at `pitch_mm`, its ticks `period_s` apart.
    pub fn new(line: PulseLine<'a>, pitch_mm: f64, period_s: f64) -> LinePulses<'a> {
        LinePulses {
            count: pulse_count(line.arc.length_mm(), pitch_mm),
            cursor: LineCursor::new(line.geometry, line.table),
            line,
            pitch_mm,
            next: 0,
            period_s,
            warm: Warm::default(),
            arc_hint: 0,
            tick_arc_hint: 0,
            tick_hint: 0,
            bracket: None,
            last_u: None,
            stats: PulseStats::default(),
            done: false,
        }
    }

    /// How many pulses the line has.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// What was measured so far (all of it once the iterator is exhausted).
    pub fn stats(&self) -> PulseStats {
        self.stats
    }

    /// U at tick k's probe arc length `s`, mm.
    fn u_at_s(&mut self, s: f64) -> f64 {
        let v = self.line.table.invert(s, &mut self.tick_hint);
        self.line
            .arc
            .at(&self.line.geometry, v, &mut self.tick_arc_hint)
    }

    /// Moves the bracket to tick k + 1, measuring the surface speed of the new tick interval.
    fn step(&mut self) -> Result<bool, SurfaceError> {
        let n = self.line.profile.n();
        let b = match self.bracket.take() {
            None => {
                let r0 = self.cursor.at(0.0)?.rotation;
                let s1 = if n > 0 {
                    self.line.profile.distance_mm(1)
                } else {
                    0.0
                };
                let r1 = if n > 0 {
                    self.cursor.at(s1)?.rotation
                } else {
                    r0
                };
                let u1 = self.u_at_s(s1);
                self.stats.max_surface_speed_mm_s = u1 / self.period_s;
                self.bracket = Some(Bracket {
                    k: 0,
                    s0: 0.0,
                    s1,
                    r0,
                    r1,
                    u1,
                });
                return Ok(true);
            }
            Some(b) => b,
        };
        if b.k >= n {
            self.bracket = Some(b);
            return Ok(false);
        }
        let k = b.k + 1;
        let (s1, r1, u1) = if k < n {
            let s1 = self.line.profile.distance_mm(k + 1);
            let r1 = self.cursor.at(s1)?.rotation;
            let u1 = self.u_at_s(s1);
            let speed = (u1 - b.u1) / self.period_s;
            self.stats.max_surface_speed_mm_s = self.stats.max_surface_speed_mm_s.max(speed);
            (s1, r1, u1)
        } else {
            (b.s1, b.r1, b.u1)
        };
        self.bracket = Some(Bracket {
            k,
            s0: b.s1,
            s1,
            r0: b.r1,
            r1,
            u1,
        });
        Ok(true)
    }

    fn pulse(&mut self, i: u64) -> Result<Trigger, SurfaceError> {
        let g = self.line.geometry;
        let target = i as f64 * self.pitch_mm;
        let v = self.line.arc.invert(&g, target, &mut self.arc_hint);
        let (s, _) = self.line.table.arc_at(v, &mut self.tick_hint);
        if self.bracket.is_none() {
            self.step()?;
        }
        let n = self.line.profile.n();
        while let Some(b) = &self.bracket {
            if b.k < n && b.s1 <= s {
                self.step()?;
            } else {
                break;
            }
        }
        let Some(b) = &self.bracket else {
            unreachable!("the bracket is set by the first step")
        };
        let (tau, rotation) = if b.k >= n || b.s1 <= b.s0 {
            (0.0, b.r0)
        } else {
            let tau = ((s - b.s0) / (b.s1 - b.s0)).clamp(0.0, 1.0);
            (tau, so3::geodesic(&b.r0, &b.r1, tau))
        };
        let k = b.k;
        // the axes as the controller has them between its ticks (held on a per-line line)
        let axes = self.line.axes.at(b.s0).lerp(&self.line.axes.at(b.s1), tau);
        let sample = g.at(v, &mut self.warm)?;
        let curve = g.surface.curve(g.index);
        if let Some(prev) = self.last_u {
            let d = curve.arc_length(prev, sample.surface.u).abs();
            self.stats.max_spacing_error_mm = self
                .stats
                .max_spacing_error_mm
                .max((d - self.pitch_mm).abs());
        }
        self.last_u = Some(sample.surface.u);
        self.stats.pulses += 1;
        let m = rotation.matrix();
        let row = |r: usize| [m[(r, 0)], m[(r, 1)], m[(r, 2)]];
        let x: Vector3<f64> = sample.surface.position;
        let nrm = sample.surface.normal;
        Ok(Trigger {
            line: self.line.line,
            i,
            u_mm: target,
            v_mm: self.line.v_mm,
            t_s: (self.line.first_tick as f64 + k as f64 + tau) * self.period_s,
            k: self.line.first_tick + k,
            surface_mm: [x.x, x.y, x.z],
            normal: [nrm.x, nrm.y, nrm.z],
            rotation: [row(0), row(1), row(2)],
            track_mm: axes.track_mm,
            rotary_deg: axes.rotary_rad.to_degrees(),
        })
    }
}

impl Iterator for LinePulses<'_> {
    type Item = Result<Trigger, SurfaceError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        if self.next < self.count {
            let i = self.next;
            self.next += 1;
            let p = self.pulse(i);
            if p.is_err() {
                self.done = true;
            }
            return Some(p);
        }
        // the ticks after the last pulse: their surface speed still counts
        loop {
            match self.step() {
                Ok(true) => {}
                Ok(false) => break,
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            }
        }
        self.done = true;
        None
    }
}

/// Streams the pulses of every line in scan order (constant memory): the rows of
/// `triggers.csv`.
pub struct ScanPulses<'a> {
    lines: std::vec::IntoIter<PulseLine<'a>>,
    current: Option<LinePulses<'a>>,
    pitch_mm: f64,
    period_s: f64,
}

impl<'a> ScanPulses<'a> {
    /// The pulses of `lines`, in order.
    pub fn new(lines: Vec<PulseLine<'a>>, pitch_mm: f64, period_s: f64) -> ScanPulses<'a> {
        ScanPulses {
            lines: lines.into_iter(),
            current: None,
            pitch_mm,
            period_s,
        }
    }
}

impl Iterator for ScanPulses<'_> {
    type Item = Result<Trigger, SurfaceError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(c) = self.current.as_mut() {
                if let Some(p) = c.next() {
                    return Some(p);
                }
            }
            let line = self.lines.next()?;
            self.current = Some(LinePulses::new(line, self.pitch_mm, self.period_s));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::path::fit_spline;
    use crate::scan::config::{Outside, Probe, XAxis};
    use crate::scan::surface::Surface;

    fn probe() -> Probe {
        Probe {
            standoff_mm: 20.0,
            tilt_rad: 0.0,
            outside: Outside::Direction(Vector3::z()),
            x_axis: XAxis::Line,
        }
    }

    #[test]
    fn pulse_counts_take_the_line_start_and_a_length_of_exactly_n_pitches() {
        assert_eq!(pulse_count(1.0, 0.5), 3);
        assert_eq!(pulse_count(0.999_999, 0.5), 2);
        // 0.3 is not exact in binary: 0.9/0.3 = 2.9999999999999996, still 4 pulses
        assert_eq!(pulse_count(0.9, 0.3), 4);
        assert_eq!(pulse_count(0.0, 0.5), 1);
        assert_eq!(pulse_count(f64::NAN, 0.5), 0);
    }

    #[test]
    fn on_a_plane_the_surface_arc_is_the_parameter_and_the_ratio_is_one() {
        // two straight sections along y in z = 0: the probe runs parallel, 20 mm above
        let c = crate::scan::line::tests::plane(50.0);
        let curves = [&c[0], &c[1]];
        let g = LineGeometry {
            surface: Surface::new(&curves),
            index: 0,
            u_start: 0.0,
            u_end: 50.0,
            normal_sign: -1.0,
            x_sense: 1.0,
            probe: probe(),
        };
        let table = ProbeTable::build(&g).unwrap();
        let arc = SurfaceArc::build(&g, &table);
        assert!((arc.length_mm() - 50.0).abs() < 1e-12);
        let mut hint = 0;
        for u in [0.0, 0.5, 12.25, 49.5, 50.0] {
            assert!((arc.invert(&g, u, &mut hint) - u).abs() < 1e-12, "{u}");
        }
        for s in [0.0, 10.0, 50.0] {
            assert!((surface_speed_ratio(&g, &table, s) - 1.0).abs() < 1e-9);
        }
        assert!((pulser_speed_cap_mm_s(0.5, 2000.0, 1.0) - 1000.0).abs() < 1e-12);
    }

    #[test]
    fn on_a_circle_the_arc_inverts_to_the_angle_and_the_ratio_is_r_over_r_plus_h() {
        // a spline through a circle of radius 30 (every 0.25°), and its copy 5 mm along z:
        // the beam's arc is R·φ, the probe's (R + h)·φ
        let r = 30.0;
        let arcs: Vec<Vec<Vector3<f64>>> = [0.0, 5.0]
            .iter()
            .map(|&x| {
                (0..=320)
                    .map(|j| {
                        let phi = (-40.0 + 0.25 * f64::from(j)).to_radians();
                        Vector3::new(x, r * phi.sin(), r * phi.cos())
                    })
                    .collect()
            })
            .collect();
        let c0 = fit_spline(&arcs[0]).unwrap();
        let c1 = fit_spline(&arcs[1]).unwrap();
        let curves = [&c0, &c1];
        let (d0, d1) = c0.domain();
        let mut g = LineGeometry {
            surface: Surface::new(&curves),
            index: 0,
            u_start: d0,
            u_end: d1,
            normal_sign: 1.0,
            x_sense: 1.0,
            probe: probe(),
        };
        let mid = g.at(0.5 * (d1 - d0), &mut Warm::default()).unwrap();
        if mid.surface.normal.z < 0.0 {
            g.normal_sign = -1.0;
        }
        let table = ProbeTable::build(&g).unwrap();
        let arc = SurfaceArc::build(&g, &table);
        // the spline's length against the circle's: ~1e-9 mm (points 0.13 mm apart)
        assert!((arc.length_mm() - r * 80f64.to_radians()).abs() < 1e-7);
        let mut hint = 0;
        let mut warm = Warm::default();
        for u in [1.0, 10.0, 20.5, 41.0] {
            let v = arc.invert(&g, u, &mut hint);
            let p = g.at(v, &mut warm).unwrap().surface.position;
            let phi = p.y.atan2(p.z) + 40f64.to_radians();
            assert!((r * phi - u).abs() < 1e-7, "{u}: {}", r * phi);
        }
        // the ratio 1/(1 + hκ) follows the fitted spline's curvature, which a cubic through
        // points 0.13 mm apart gets to O((Δκ)²) ~ 1e-6 relative (its second derivative is
        // the least accurate): measured 1.9e-7 at the middle, 2.5e-7 at worst (tests/cscan.rs)
        let (max, _) = max_surface_speed_ratio(&g, &table);
        assert!((max - r / (r + 20.0)).abs() < 1e-6, "{max}");
        let mid = surface_speed_ratio(&g, &table, 30.0);
        assert!(
            (mid - r / (r + 20.0)).abs() < 1e-6,
            "{mid} vs {}",
            r / (r + 20.0)
        );
    }
}
