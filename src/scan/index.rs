//! `cscan.index_mm` (docs/cscan.md): scan lines at a chosen spacing across the part,
//! each a section interpolated on the fitted surface between the measured ones.
//!
//! The measured sections' places across the part: v_0 = 0 and v_{j+1} = v_j + the mean
//! spacing of sections j and j+1 (the chord in the normal plane of section j, as
//! [`crate::scan::cscan::spacing`] measures it, at [`STATIONS_PER_MM`] stations per mm of section j).
//! The lines: count = ⌈v_last/index_mm⌉ intervals, so the lines sit at v = k·v_last/count,
//! k = 0..=count, at most `index_mm` apart, the first and last on the first and last measured
//! sections. A line at v with v_j < v < v_{j+1} is section j's stations moved across: at each
//! station X of section j (unit tangent T) the sections j−1 … j+2 cross the normal plane of X
//! at Q_{j−1} … Q_{j+2} (those that exist), and with f = (v − v_j)/(v_{j+1} − v_j) the point
//! is P = (1 − f)·A(t*) + f·B(t*), t* = f·|Q_{j+1} − X| along the chord-length parameter, where
//! A and B are the parabolas through the crossings that the surface's span direction uses at
//! sections j and j+1 ([`crate::scan::surface`]: the two neighbours inside, one-sided at the
//! first and last section; the chord with two sections). P = X at f = 0, Q_{j+1} at f = 1,
//! and its span tangent there is the surface's. The points are then fitted as the measured
//! sections are (the config's fit, without outlier rejection; a smoothing spline becomes the
//! interpolating spline: the points carry no measurement noise to smooth), and the line is
//! planned as any other.
//! A line whose v is within 1e-9 of a measured section's is that section.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::error::ScanError;
use super::sections::{Between, MeasuredSection};
use super::surface::Surface;
use crate::io::config::Cscan;
use crate::io::summary::{FitQuality, OutlierLines};
use crate::path::outliers::OutlierRule;
use crate::path::{self, FitSpec};

/// Stations per mm of the lower section's parameter: an interpolating spline through points
/// 0.25 mm apart on a radius of 30 mm is within ~1e-8 mm of the circle (1 mm apart: 1e-6).
pub const STATIONS_PER_MM: f64 = 4.0;

/// Fewest and most stations of a pair.
const MIN_STATIONS: usize = 33;
const MAX_STATIONS: usize = 20_000;

/// One station of a pair: the crossings of sections j−1 … j+2 in the normal plane of a point
/// of section j (index 1 is that point; None where a section does not exist or not cross).
type Station = [Option<Vector3<f64>>; 4];

/// Derivative-free value at `at` of the parabola through (t_m, p_m).
fn parabola(t: [f64; 3], p: [Vector3<f64>; 3], at: f64) -> Vector3<f64> {
    let l0 = (at - t[1]) * (at - t[2]) / ((t[0] - t[1]) * (t[0] - t[2]));
    let l1 = (at - t[0]) * (at - t[2]) / ((t[1] - t[0]) * (t[1] - t[2]));
    let l2 = (at - t[0]) * (at - t[1]) / ((t[2] - t[0]) * (t[2] - t[1]));
    p[0] * l0 + p[1] * l1 + p[2] * l2
}

/// The point at fraction `f` across from section j (`q[1]`) to j+1 (`q[2]`), `n` sections in
/// all and `j` the lower one's index.
fn across(q: &Station, j: usize, n: usize, f: f64) -> Option<Vector3<f64>> {
    let (x, next) = (q[1]?, q[2]?);
    let d = (next - x).norm();
    if d.is_nan() || d <= 0.0 {
        return Some(x);
    }
    let at = f * d;
    // chord-length parameters: X at 0, Q_{j+1} at d, Q_{j−1} at −|X − Q_{j−1}|, Q_{j+2} at
    // d + |Q_{j+2} − Q_{j+1}|
    let prev = q[0].map(|p| (-(x - p).norm(), p));
    let after = q[3].map(|p| (d + (p - next).norm(), p));
    let three = |a: (f64, Vector3<f64>)| parabola([a.0, 0.0, d], [a.1, x, next], at);
    let three_after = |b: (f64, Vector3<f64>)| parabola([0.0, d, b.0], [x, next, b.1], at);
    let line = x + (next - x) * f;
    // the parabola the surface uses at section j, and at section j+1
    let at_j = if j > 0 && n > 2 {
        prev.map(three)
    } else if n > 2 {
        after.map(three_after)
    } else {
        Some(line)
    };
    let at_next = if j + 2 < n {
        after.map(three_after)
    } else if n > 2 {
        prev.map(three)
    } else {
        Some(line)
    };
    match (at_j, at_next) {
        (Some(a), Some(b)) => Some(a * (1.0 - f) + b * f),
        (Some(a), None) | (None, Some(a)) => Some(a),
        (None, None) => Some(line),
    }
}

/// The stations of pair (j, j+1) and their mean chord spacing.
fn stations(surface: Surface<'_>, j: usize) -> (Vec<Station>, f64) {
    let n = surface.len();
    let curve = surface.curve(j);
    let (a, b) = curve.domain();
    let count =
        (((b - a).abs() * STATIONS_PER_MM).ceil() as usize + 1).clamp(MIN_STATIONS, MAX_STATIONS);
    let mut warm: [Option<f64>; 4] = [None; 4];
    let mut out = Vec::with_capacity(count);
    let (mut sum, mut counted) = (0.0, 0usize);
    for k in 0..count {
        let u = a + (b - a) * k as f64 / (count - 1) as f64;
        let x = curve.point(u);
        let Some(t) = curve.derivative(u).try_normalize(0.0) else {
            continue;
        };
        let mut q: Station = [None; 4];
        q[1] = Some(x);
        for (slot, m) in [(0usize, j.wrapping_sub(1)), (2, j + 1), (3, j + 2)] {
            if m >= n {
                continue;
            }
            let c = surface.curve(m);
            let (lo, hi) = c.domain();
            let (lo, hi) = (lo.min(hi), lo.max(hi));
            let slack = 1e-9 * (1.0 + hi - lo);
            match surface.crossing_on(j, m, u, &x, &t, &mut warm[slot]) {
                Ok((w, p)) if w >= lo - slack && w <= hi + slack => q[slot] = Some(p),
                _ => warm[slot] = None,
            }
        }
        if let Some(p) = q[2] {
            sum += (p - x).norm();
            counted += 1;
            out.push(q);
        }
    }
    (
        out,
        if counted > 0 {
            sum / counted as f64
        } else {
            0.0
        },
    )
}

/// How far past [`crate::tol::MAX_TICKS`] the pulses of the lines' estimated length
/// ([`estimated_length`]) must be to be refused before the lines are fitted: the estimate is
/// within a fraction of a per cent of the fitted lengths on the examples, and a count nearer
/// the cap is left to `grid::check_pulse_count` on the fitted lines.
const ESTIMATE_MARGIN: f64 = 1.05;

/// The polyline length through `points`, mm.
fn polyline_mm<'a>(points: impl Iterator<Item = &'a Vector3<f64>>) -> f64 {
    let mut previous: Option<&Vector3<f64>> = None;
    let mut sum = 0.0;
    for p in points {
        if let Some(q) = previous {
            sum += (p - q).norm();
        }
        previous = Some(p);
    }
    sum
}

/// The lines' length in all, mm, estimated before they are fitted: a line that falls on a
/// measured section its curve's length; one at fraction f of pair (j, j+1) the blend
/// (1 − f)·a + f·b of the polylines through the pair's stations (a: section j's points X, b:
/// their crossings Q_{j+1} of section j+1, the line's points at f = 0 and 1).
fn estimated_length(
    sections: &[MeasuredSection],
    pairs: &[(Vec<Station>, f64)],
    v: &[f64],
    places: impl Iterator<Item = (usize, f64)>,
) -> f64 {
    let ends: Vec<(f64, f64)> = pairs
        .iter()
        .map(|(stations, _)| {
            (
                polyline_mm(stations.iter().filter_map(|q| q[1].as_ref())),
                polyline_mm(stations.iter().filter_map(|q| q[2].as_ref())),
            )
        })
        .collect();
    let total = v.last().copied().unwrap_or(0.0);
    let tol = 1e-9 * (1.0 + total);
    places
        .map(|(j, vk)| {
            if (vk - v[j]).abs() <= tol {
                return sections[j].curve.length_mm().abs();
            }
            if (vk - v[j + 1]).abs() <= tol {
                return sections[j + 1].curve.length_mm().abs();
            }
            let width = v[j + 1] - v[j];
            let f = if width > 0.0 {
                (vk - v[j]) / width
            } else {
                0.0
            };
            let (a, b) = ends[j];
            (1.0 - f) * a + f * b
        })
        .sum()
}

/// The lines of a scan at `index_mm` across the measured `sections` (scan order), each
/// measured section kept where a line falls on it. Line ids: a measured section keeps its
/// id, an interpolated line's id is its line number.
///
/// # Errors
/// [`ScanError::Budget`] naming `cscan.index_mm` when it asks for more than `max_lines`
/// lines (the scan's cap, [`crate::scan::caps::ScanCaps::lines`]), [`ScanError::Grid`] naming it when or neighbouring sections do not face each other; [`ScanError::Fit`] when an
/// interpolated line cannot be fitted.
pub fn interpolate(
    sections: &[MeasuredSection],
    index_mm: f64,
    spec: &FitSpec,
    caps: &crate::scan::caps::ScanCaps,
    cscan: &Cscan,
) -> Result<Vec<MeasuredSection>, ScanError> {
    let max_lines = caps.lines;
    let n = sections.len();
    let surface = Surface::of_sections(sections);
    let pairs: Vec<(Vec<Station>, f64)> = (0..n.saturating_sub(1))
        .into_par_iter()
        .map(|j| stations(surface, j))
        .collect();
    if let Some(j) = pairs.iter().position(|(s, _)| s.len() < 4) {
        return Err(ScanError::Grid {
            key: "cscan.index_mm",
            message: format!(
                "sections {} and {} do not face each other across the part (section {}'s normal planes cross section {} at {} point(s)): no line can be interpolated between them",
                sections[j].id, sections[j + 1].id, sections[j].id, sections[j + 1].id, pairs[j].0.len()
            ),
        });
    }
    let mut v = vec![0.0];
    for (_, mean) in &pairs {
        let last = v[v.len() - 1];
        v.push(last + mean);
    }
    let total = v[n - 1];
    let count_f = (total / index_mm * (1.0 - 1e-12)).ceil().max(1.0);
    // counted before any line is made: count + 1 lines
    if !(count_f.is_finite() && count_f < max_lines as f64) {
        return Err(ScanError::Budget {
            keys: "cscan.index_mm".to_string(),
            message: format!(
                "{} mm across {total:.3} mm of sections asks for {} lines, more than the {max_lines} a scan may have ({})",
                crate::profile::number(index_mm),
                count_f + 1.0,
                crate::scan::caps::raise_with(crate::scan::caps::LINES_ENV, "lines")
            ),
        });
    }
    // every line takes at least one tick: more lines than the ticks cap allows are refused
    // here, before a line is made (with the lines cap raised, 1.3e8 lines had asked for 144 GB
    // at once and aborted)
    if count_f + 1.0 > caps.ticks as f64 {
        return Err(ScanError::Budget {
            keys: "cscan.index_mm".to_string(),
            message: format!(
                "{} mm across {total:.3} mm of sections asks for {} lines, of at least one tick each: more than the {} ticks a scan may have ({})",
                crate::profile::number(index_mm),
                count_f + 1.0,
                caps.ticks,
                crate::scan::caps::raise_with(crate::scan::caps::TICKS_ENV, "ticks")
            ),
        });
    }
    let count = count_f as usize;
    // no outlier rule: the points are computed, not measured (their scatter about a fit is
    // the fit's own misfit, ~1e-6 mm, which a robust threshold would take for outliers)
    let off = OutlierRule::Off;
    let spec = match *spec {
        FitSpec::SmoothingSpline { closed, .. } | FitSpec::Spline { closed, .. } => {
            FitSpec::Spline {
                outliers: off,
                closed,
            }
        }
        FitSpec::Polyline { closed, .. } => FitSpec::Polyline {
            outliers: off,
            closed,
        },
        FitSpec::Polynomial { degree, axis, .. } => FitSpec::Polynomial {
            degree,
            axis,
            outliers: off,
        },
    };
    // the lines' sections are held at once: more than the machine's memory, or an allocation
    // it cannot make, is refused, not an abort
    let mut lines: Vec<Result<MeasuredSection, ScanError>> = Vec::new();
    let need = (count as f64 + 1.0)
        * (std::mem::size_of::<Result<MeasuredSection, ScanError>>()
            + std::mem::size_of::<(usize, f64)>()) as f64;
    let beyond_memory =
        crate::scan::caps::memory_total_bytes().is_some_and(|total| need > total as f64);
    if beyond_memory || lines.try_reserve_exact(count + 1).is_err() {
        return Err(ScanError::Budget {
            keys: "cscan.index_mm".to_string(),
            message: format!(
                "{} lines' sections need at least {:.1} GiB of memory at once, more than the machine has{}: give a larger index_mm",
                count + 1,
                need / f64::from(1u32 << 30),
                crate::scan::caps::memory_total_bytes()
                    .map(|t| format!(" ({:.1} GiB)", t as f64 / f64::from(1u32 << 30)))
                    .unwrap_or_default()
            ),
        });
    }
    // the pulses, counted before any line is fitted (`grid::check_pulse_count` counts them
    // again on the fitted lines): at LIEPLAN_MAX_SCAN_LINES=2000000 and index_mm = 1e-4 the
    // pitch's refusal came after every one of 1.8e6 lines was fitted (105 s, 1.93 GB)
    let place = |k: usize| {
        let vk = total * k as f64 / count as f64;
        // the pair it falls in (the last line on the last section)
        let j = v.partition_point(|&x| x <= vk).saturating_sub(1).min(n - 2);
        (j, vk)
    };
    let length = estimated_length(sections, &pairs, &v, (0..=count).map(place));
    pulses_within(length, count + 1, cscan, ESTIMATE_MARGIN)?;
    let plan: Vec<(usize, f64)> = (0..=count).map(place).collect();
    plan.par_iter()
        .enumerate()
        .map(|(line, &(j, vk))| {
            let width = v[j + 1] - v[j];
            let f = if width > 0.0 {
                (vk - v[j]) / width
            } else {
                0.0
            };
            let tol = 1e-9 * (1.0 + total);
            if (vk - v[j]).abs() <= tol {
                return Ok(sections[j].clone());
            }
            if (vk - v[j + 1]).abs() <= tol {
                return Ok(sections[j + 1].clone());
            }
            let source = format!(
                "cscan.index_mm: line {line}, interpolated between sections {} and {}",
                sections[j].id,
                sections[j + 1].id
            );
            let points: Vec<Vector3<f64>> = pairs[j]
                .0
                .iter()
                .filter_map(|q| across(q, j, n, f))
                .collect();
            let fitted = path::fit_points(&points, &spec).map_err(|e| ScanError::Fit {
                source_name: source.clone(),
                message: e.to_string(),
            })?;
            let fit = FitQuality::new(&fitted.report(), OutlierLines::of(&fitted.rejection, &[]));
            // the stations are not kept (a few kB a line instead of tens)
            Ok(MeasuredSection::new(
                line as i64,
                source,
                points,
                (fitted.curve, fit),
                Some(Between {
                    sections: [sections[j].id, sections[j + 1].id],
                    fraction: f,
                }),
                false,
            ))
        })
        .collect_into_vec(&mut lines);
    lines.into_iter().collect()
}

/// `cscan/grid.rs`'s pulse count check on `lines` lines of `length` mm in all: refused when their pulses,
/// about `length / pitch + lines`, pass [`crate::tol::MAX_TICKS`] × `margin` (`margin` > 1
/// for a length only estimated, so that it refuses only what the fitted lines' count would;
/// this file counts so before the interpolated lines are fitted).
///
/// # Errors
/// [`ScanError::Grid`] naming `cscan.pitch_mm`.
pub(crate) fn pulses_within(
    length: f64,
    lines: usize,
    cscan: &Cscan,
    margin: f64,
) -> Result<(), ScanError> {
    let total = length / cscan.pitch_mm + lines as f64;
    if total.is_finite() && total <= crate::tol::MAX_TICKS as f64 * margin {
        return Ok(());
    }
    Err(ScanError::Grid {
        key: "cscan.pitch_mm",
        message: format!(
            "{} mm gives about {total:.4e} pulses over {length:.3} mm of lines, more than the {} allowed: give a larger pitch",
            crate::profile::number(cscan.pitch_mm),
            crate::tol::MAX_TICKS
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn across_a_straight_strip_the_point_moves_linearly() {
        // four crossings on a straight line 2 mm apart: both parabolas are that line
        let q: Station = [
            Some(Vector3::new(-2.0, 0.0, 0.0)),
            Some(Vector3::zeros()),
            Some(Vector3::new(2.0, 0.0, 0.0)),
            Some(Vector3::new(4.0, 0.0, 0.0)),
        ];
        for f in [0.0, 0.25, 0.5, 1.0] {
            let p = across(&q, 1, 4, f).unwrap();
            assert!(
                (p - Vector3::new(2.0 * f, 0.0, 0.0)).norm() < 1e-14,
                "{f}: {p}"
            );
        }
    }

    #[test]
    fn across_a_circle_the_point_stays_on_it_to_the_parabolas_error() {
        // crossings on a circle of radius 30 every 4 mm of arc: the blend of the two
        // parabolas is within (4 mm)³-order of the circle, ~1e-3 mm at the middle
        let r = 30.0;
        let at = |s: f64| Vector3::new(r * (s / r).sin(), r * (1.0 - (s / r).cos()), 0.0);
        let q: Station = [Some(at(-4.0)), Some(at(0.0)), Some(at(4.0)), Some(at(8.0))];
        let p = across(&q, 1, 4, 0.5).unwrap();
        let radius = (p - Vector3::new(0.0, r, 0.0)).norm();
        assert!((radius - r).abs() < 2e-3, "{radius}");
    }
}
