//! The pulses of a line at a fixed pitch of the beam's surface path ([`LinePulses`]) and of the
//! whole scan ([`ScanPulses`]), streamed; the derivation is in [`super`]'s module doc.

use std::sync::Arc;

use nalgebra::Vector3;

use crate::profile::Profile;
use crate::so3;
use crate::tick::Trigger;

use crate::scan::error::SurfaceError;
use crate::scan::line::surface_arc::SurfaceArc;
use crate::scan::line::{LineCursor, LineGeometry, ProbeTable};
use crate::scan::surface::Warm;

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
    /// Its probe table (kept, or built for these pulses: `line/tables.rs`).
    pub table: Arc<ProbeTable>,
    /// Its surface arc table.
    pub arc: Arc<SurfaceArc>,
    /// Its profile as planned.
    pub profile: Profile,
    /// Line number in scan order.
    pub line: usize,
    /// Its place across the part, mm.
    pub v_mm: f64,
    /// Tick of the scan at the line's start (S = 0).
    pub first_tick: u64,
    /// The track position and rotary angle along the line.
    pub axes: crate::scan::axes::LineAxes,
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
    cursor: LineCursor<'a, Arc<ProbeTable>>,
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
            cursor: LineCursor::new(line.geometry, Arc::clone(&line.table)),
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

/// The lines of a [`ScanPulses`], each made when its pulses start (its tables built then when
/// they are not kept), or the error that stops them.
pub type PulseLines<'a> = Box<dyn Iterator<Item = Result<PulseLine<'a>, SurfaceError>> + 'a>;

/// Streams the pulses of every line in scan order (constant memory: one line's tables at a
/// time): the rows of `triggers.csv`.
pub struct ScanPulses<'a> {
    lines: PulseLines<'a>,
    current: Option<LinePulses<'a>>,
    pitch_mm: f64,
    period_s: f64,
}

impl<'a> ScanPulses<'a> {
    /// The pulses of `lines`, in order.
    pub fn new(lines: PulseLines<'a>, pitch_mm: f64, period_s: f64) -> ScanPulses<'a> {
        ScanPulses {
            lines,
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
            match self.lines.next()? {
                Ok(line) => {
                    self.current = Some(LinePulses::new(line, self.pitch_mm, self.period_s))
                }
                Err(e) => {
                    // no line after a failed one
                    self.lines = Box::new(std::iter::empty());
                    self.current = None;
                    return Some(Err(e));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::config::{Outside, Probe, XAxis};
    use crate::path::fit_spline;
    use crate::scan::line::pulser::{
        max_surface_speed_ratio, pulser_speed_cap_mm_s, surface_speed_ratio,
    };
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
