//! The spacing of neighbouring lines on the surface, against the beam: gaps and coverage
//! (docs/cscan.md).
//!
//! Stations are placed along line i every `step` mm of its surface arc length U (the pitch,
//! coarser on a very long line: at most [`MAX_STATIONS`] a line). At the station's surface
//! point X with unit tangent T, the neighbour line i+1 is met where its section crosses the
//! plane through X normal to T (the crossing the surface's normals are built from,
//! [`crate::scan::surface`]), at P; the spacing there is d = |P − X|, the chord across the
//! strip between the lines (on a surface of curvature radius ρ across the lines the arc is
//! longer by about d³/(24ρ²): 0.003 mm (64/21,600) for d = 4 mm and ρ = 30 mm; exact on a cylinder's
//! generators). A station whose crossing falls beyond the neighbour's ends has no neighbour
//! and is not counted. Two footprints of diameter D overlap by the fraction `overlap` when
//! d ≤ D·(1 − overlap); a station beyond that is in a gap, and a strip of width d − D (when
//! positive) between the lines is seen by no footprint.

use nalgebra::Vector3;

use crate::scan::error::SurfaceError;
use crate::scan::line::surface_arc::SurfaceArc;
use crate::scan::line::LineGeometry;
use crate::scan::surface::Warm;

/// Most stations per line pair (bounds the work on a kilometre-long line).
pub const MAX_STATIONS: usize = 20_000;

/// A u range of line i where the spacing to line i+1 exceeds D·(1 − overlap).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Gap {
    /// The pair of lines (i, i+1).
    pub lines: [usize; 2],
    /// Surface arc length on line i from its start where the gap begins and ends, mm (the
    /// stations' places: both equal for a gap seen at one station).
    pub u_mm: [f64; 2],
    /// The largest spacing in the range less D·(1 − overlap), mm.
    pub width_mm: f64,
}

/// What the stations of one pair measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PairSpacing {
    /// Line i (the pair is i, i+1).
    pub line: usize,
    /// Stations with a neighbour.
    pub stations: usize,
    /// Smallest and largest spacing, mm, with the u on line i and the surface point.
    pub min_mm: f64,
    pub min_at: (f64, Vector3<f64>),
    pub max_mm: f64,
    pub max_at: (f64, Vector3<f64>),
    /// Mean spacing over the stations, mm (the step between the lines' v_mm).
    pub mean_mm: f64,
    /// ∫ d dU over the stations, mm².
    pub area_mm2: f64,
    /// ∫ max(0, d − D) dU, mm²: seen by no footprint.
    pub unseen_mm2: f64,
    /// The gaps, in order of u.
    pub gaps: Vec<Gap>,
}

/// The spacing between line `line` (its geometry and arc table) and the next section
/// `line.index + 1`, whose scanned parameter range is `next_domain`, at stations `pitch_mm`
/// apart (or coarser, see [`MAX_STATIONS`]); `beam_mm` the footprint diameter, `max_mm` the
/// largest spacing that keeps the overlap.
///
/// # Errors
/// The surface has no point or tangent at a station.
pub fn pair_spacing(
    line: &LineGeometry<'_>,
    arc: &SurfaceArc,
    next_domain: (f64, f64),
    pitch_mm: f64,
    beam_mm: f64,
    max_mm: f64,
) -> Result<PairSpacing, SurfaceError> {
    let length = arc.length_mm();
    let step = pitch_mm.max(length / MAX_STATIONS as f64);
    let count = (length / step).floor() as usize + 1;
    let (lo, hi) = (
        next_domain.0.min(next_domain.1),
        next_domain.0.max(next_domain.1),
    );
    let slack = 1e-9 * (1.0 + (hi - lo).abs());
    let next = line.index + 1;
    let mut warm = Warm::default();
    let mut cross_warm: Option<f64> = None;
    let mut hint = 0;
    let mut out = PairSpacing {
        line: line.index,
        stations: 0,
        min_mm: f64::INFINITY,
        min_at: (0.0, Vector3::zeros()),
        max_mm: 0.0,
        max_at: (0.0, Vector3::zeros()),
        mean_mm: 0.0,
        area_mm2: 0.0,
        unseen_mm2: 0.0,
        gaps: Vec::new(),
    };
    let mut sum = 0.0;
    let mut open: Option<Gap> = None;
    let mut last_station = 0.0;
    for j in 0..count {
        // the last station at the line's end
        let u_arc = if j + 1 == count {
            length
        } else {
            j as f64 * step
        };
        if j > 0 && j + 1 == count && (u_arc - last_station) < 1e-9 {
            break;
        }
        // its weight: the trapezoid rule over the stations
        let before = if j == 0 { 0.0 } else { u_arc - last_station };
        let after = if j + 1 == count {
            0.0
        } else {
            ((j + 1) as f64 * step).min(length) - u_arc
        };
        let weight = 0.5 * (before + after);
        last_station = u_arc;
        let v = arc.invert(line, u_arc, &mut hint);
        let u = line.u_start + line.direction() * v;
        let sp = line.surface.point(line.index, u, &mut warm)?;
        let crossing = line.surface.crossing_on(
            line.index,
            next,
            u,
            &sp.position,
            &sp.tangent,
            &mut cross_warm,
        );
        let d = match crossing {
            Ok((w, p)) if w >= lo - slack && w <= hi + slack => (p - sp.position).norm(),
            _ => {
                // no neighbour here: close a gap, start afresh next time
                cross_warm = None;
                if let Some(g) = open.take() {
                    out.gaps.push(g);
                }
                continue;
            }
        };
        out.stations += 1;
        sum += d;
        out.area_mm2 += d * weight;
        out.unseen_mm2 += (d - beam_mm).max(0.0) * weight;
        if d < out.min_mm {
            out.min_mm = d;
            out.min_at = (u_arc, sp.position);
        }
        if d > out.max_mm {
            out.max_mm = d;
            out.max_at = (u_arc, sp.position);
        }
        if d > max_mm * (1.0 + 1e-12) {
            let g = open.get_or_insert(Gap {
                lines: [line.index, next],
                u_mm: [u_arc, u_arc],
                width_mm: 0.0,
            });
            g.u_mm[1] = u_arc;
            g.width_mm = g.width_mm.max(d - max_mm);
        } else if let Some(g) = open.take() {
            out.gaps.push(g);
        }
    }
    if let Some(g) = open.take() {
        out.gaps.push(g);
    }
    if out.stations > 0 {
        out.mean_mm = sum / out.stations as f64;
    } else {
        out.min_mm = 0.0;
    }
    Ok(out)
}
