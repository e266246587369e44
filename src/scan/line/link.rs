//! A line's linked axes ([`link_line`]): the laws θ(s) and d(s) of the seven-axis linkage
//! (`rotary.mode = "linked"`, `track.mode = "linked"`) sampled along the line's probe path, as
//! `crate::scan::axes::linked`'s module doc derives them, with the default beam direction and
//! the rotary's target smoothed into its limits.

use nalgebra::Vector3;

use crate::io::config::{Rotary, Track};
use crate::scan::axes::frames::{cell_from_part, track_position, AxesAt};
use crate::scan::axes::linked::LinkedAxes;
use crate::scan::axes::spline::AxisSpline;
use crate::scan::error::ScanError;
use crate::scan::sections::centroid;
use crate::scan::setup::ScanSetup;

use super::geometry::LineGeometry;
use super::probe_table::{LineCursor, ProbeTable};

/// Spacing of the samples an axis law is fitted through, mm of probe path. The law follows
/// the fitted surface's normals, whose wiggles are as short as the fit's knots (a smoothing
/// spline has one at every measured point): on examples/blade-wrap, samples every 0.5 mm left
/// the beam up to 0.47° off its direction between them, every 0.1 mm 0.001° (5 µm noise)
/// to 0.03° (noise-free points fitted with λ = 0.001 mm³).
pub const SAMPLE_MM: f64 = 0.1;

/// Fewest and most samples of a line (the most bounds the memory a config can ask for: a
/// 1 km line at [`SAMPLE_MM`]).
const MIN_SAMPLES: usize = 64;
const MAX_SAMPLES: usize = 10_000_000;

/// The beam must stay at least 1° off the rotary axis (sin 1°): nearer, the angle that turns
/// it is ill-conditioned (θ′ grows as 1/sin), and the line is refused.
pub const MIN_BEAM_SIN: f64 = 0.017_452_406_437_283_51;

/// The track position of a line (per-line rule on the unrotated centroid) and the track's
/// reference, for the default beam direction and the linked track law.
pub(crate) struct LineFrame {
    /// The line's per-line track position, mm (0 without a track).
    pub track_mm: f64,
    /// The track's reference point (cell frame), mm.
    pub reference_mm: Vector3<f64>,
}

/// The linked axes of line `index` (section `section_id`), or `None` when no axis is linked.
///
/// # Errors
/// [`ScanError::AxisLimit`] naming the key: a beam within 1° of the rotary axis
/// (`rotary.beam_direction`), a target the limits cannot hold within the cone
/// (`rotary.cone_deg`), a track position beyond its limits (`track.limits_mm`); a surface
/// error of the line.
pub(crate) fn link_line(
    setup: &ScanSetup,
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    section_id: i64,
    frame: &LineFrame,
) -> Result<Option<LinkedAxes>, ScanError> {
    let rotary = setup.rotary.as_ref().filter(|r| r.linked());
    let track = setup.track.as_ref().filter(|t| t.linked());
    if rotary.is_none() && track.is_none() {
        return Ok(None);
    }
    let index = geometry.index;
    let where_ =
        |s: f64| format!("line {index} (section {section_id}) at {s:.3} mm along its probe path");
    let length = table.length_mm();
    let samples = probe_samples(geometry, table, section_id)?;
    let n = samples.len() - 1;
    let mut theta: Vec<f64> = vec![0.0; n + 1];
    let (mut softened, mut max_stray) = (false, 0.0f64);
    let mut beam = None;
    if let Some(r) = rotary {
        let law = rotary_law(setup, r, frame, section_id, index, &samples, &where_)?;
        (theta, softened, max_stray, beam) =
            (law.theta, law.softened, law.max_stray, Some(law.beam));
    }
    let spline = |values: Vec<f64>| {
        AxisSpline::through(length, values).ok_or_else(|| ScanError::Line {
            line: index,
            section: section_id,
            message: format!("the linked axes' law is not finite (line length {length} mm)"),
        })
    };
    let track_law = match track {
        Some(t) => Some(spline(track_law(
            setup, t, frame, &samples, &theta, &where_,
        )?)?),
        None => None,
    };
    Ok(Some(LinkedAxes {
        length_mm: length,
        rotary: match rotary {
            Some(_) => Some(spline(theta)?),
            None => None,
        },
        track: track_law,
        fixed: AxesAt {
            track_mm: frame.track_mm,
            rotary_rad: 0.0,
        },
        rotary_limits: rotary.map(|r| (r.max_velocity_rad_s, r.max_acceleration_rad_s2)),
        track_limits: track.map(|t| (t.max_velocity_mm_s, t.max_acceleration_mm_s2)),
        axis: setup.rotary.as_ref().map(|r| r.direction),
        beam,
        softened,
        max_stray_rad: max_stray,
    }))
}

/// The linked axes at line `index`'s ends, before its laws sample its probe path every
/// [`SAMPLE_MM`] (10⁷ samples a line at a standoff of 1e5 mm: 46-103 s and 555 MB for
/// examples/blade-wrap before a track limit broken at a line's start was refused): at s = 0,
/// a beam within 1° of the rotary axis (as [`rotary_law`] refuses it), and a
/// linked track position outside `track.limits_mm` whatever angle within `rotary.limits_deg`
/// the linked rotary takes there (the track law refuses it at that sample, as [`track_law`]
/// does). What this refuses, [`link_line`] refuses too, by the same key and message (the
/// track's value the one nearest its limits when the rotary's angle moves it).
///
/// # Errors
/// [`ScanError::AxisLimit`] naming `rotary.beam_direction` or `track.limits_mm`; a surface
/// error at the start.
pub(crate) fn check_ends(
    setup: &ScanSetup,
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    section_id: i64,
    frame: &LineFrame,
) -> Result<(), ScanError> {
    let rotary = setup.rotary.as_ref().filter(|r| r.linked());
    let track = setup.track.as_ref().filter(|t| t.linked());
    if rotary.is_none() && track.is_none() {
        return Ok(());
    }
    let index = geometry.index;
    let where_ =
        |s: f64| format!("line {index} (section {section_id}) at {s:.3} mm along its probe path");
    // the start only: the laws reach the end walking the path, their surface crossings'
    // searches warmed sample by sample, and a search started cold at the end may find other
    // crossings than theirs (one warmed at the start did: a track value 3,000 mm off)
    let s = 0.0;
    let p = LineCursor::new(*geometry, table)
        .at(s)
        .map_err(|e| ScanError::Surface {
            line: index,
            section: section_id,
            source: e,
        })?;
    let q = p.position;
    if let Some(r) = rotary {
        let a = r.direction.into_inner();
        let b = p.rotation.matrix().column(2).into_owned();
        let b_perp = b - a * a.dot(&b);
        if b_perp.norm() < MIN_BEAM_SIN {
            return Err(ScanError::AxisLimit {
                key: "rotary.beam_direction",
                message: format!(
                    "{}: the beam is within 1 deg of the rotary axis ({:.3} deg off it): no rotary angle turns it onto the beam direction",
                    where_(s),
                    b_perp.norm().min(1.0).asin().to_degrees()
                ),
            });
        }
    }
    let Some(t) = track else {
        return Ok(());
    };
    let value = |th: f64| {
        let (rot, tr) = cell_from_part(setup.rotary.as_ref(), th);
        t.direction.dot(&(rot * q + tr - frame.reference_mm))
    };
    // d(θ) = c0 + c1·cos θ + c2·sin θ about the rotary axis: its least and largest over
    // the rotary's limits (θ = 0 without a linked rotary, as the laws take it)
    let (least, most) = match rotary {
        None => (value(0.0), value(0.0)),
        Some(r) => {
            let (f0, f90, f180) = (
                value(0.0),
                value(std::f64::consts::FRAC_PI_2),
                value(std::f64::consts::PI),
            );
            let c0 = 0.5 * (f0 + f180);
            let (c1, c2) = (0.5 * (f0 - f180), f90 - c0);
            let [lo, hi] = r.limits_rad;
            let phase = c2.atan2(c1);
            let mut values = vec![value(lo), value(hi)];
            let pi = std::f64::consts::PI;
            let mut k = ((lo - phase) / pi).ceil();
            while phase + k * pi <= hi && values.len() < 8 {
                values.push(c0 + c1 * (phase + k * pi).cos() + c2 * (phase + k * pi).sin());
                k += 1.0;
            }
            values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                })
        }
    };
    let [lo, hi] = t.limits_mm;
    let nearest = if most < lo {
        most
    } else if least > hi {
        least
    } else {
        return Ok(());
    };
    Err(ScanError::AxisLimit {
        key: "track.limits_mm",
        message: format!(
            "{}: the linked track needs {nearest:.3} mm, outside [{lo}, {hi}] mm",
            where_(s)
        ),
    })
}

/// A sample of the line's probe path: arc length s (mm), tool point (part frame, mm) and
/// beam direction (tool z, unit).
type Sample = (f64, Vector3<f64>, Vector3<f64>);

/// The probe path at ⌈L/[`SAMPLE_MM`]⌉ + 1 equally spaced arc lengths (at least
/// [`MIN_SAMPLES`] + 1, at most [`MAX_SAMPLES`] + 1), from s = 0 to s = L.
fn probe_samples(
    geometry: &LineGeometry<'_>,
    table: &ProbeTable,
    section_id: i64,
) -> Result<Vec<Sample>, ScanError> {
    let length = table.length_mm();
    let n = ((length / SAMPLE_MM).ceil() as usize).clamp(MIN_SAMPLES, MAX_SAMPLES);
    let mut cursor = LineCursor::new(*geometry, table);
    let mut samples = Vec::with_capacity(n + 1);
    for j in 0..=n {
        let s = length * j as f64 / n as f64;
        let p = cursor.at(s).map_err(|e| ScanError::Surface {
            line: geometry.index,
            section: section_id,
            source: e,
        })?;
        samples.push((s, p.position, p.rotation.matrix().column(2).into_owned()));
    }
    Ok(samples)
}

/// The linked rotary's angles at the samples, rad, and how they were held in its limits.
struct RotaryLaw {
    /// θ at each sample, within the limits.
    theta: Vec<f64>,
    /// True when the target went beyond the limits and was smoothed into them.
    softened: bool,
    /// Largest |θ_target − θ|, rad.
    max_stray: f64,
    /// The beam direction's unit component normal to the axis.
    beam: Vector3<f64>,
}

/// The rotary's law at the samples: the angle that turns each beam onto the beam direction g
/// about the axis a, θ = atan2(a·(b⊥ × g⊥), b⊥·g⊥), unwrapped along the line, shifted by whole
/// turns into the limits and, where it still leaves them, smoothed into them within
/// `rotary.cone_deg` ([`soft_clamp`]).
///
/// # Errors
/// [`ScanError::AxisLimit`] naming `rotary.beam_direction` (no default beam, or a beam within
/// 1° of the axis) or `rotary.cone_deg` (the beam would stray further).
fn rotary_law(
    setup: &ScanSetup,
    r: &Rotary,
    frame: &LineFrame,
    section_id: i64,
    index: usize,
    samples: &[Sample],
    where_: &dyn Fn(f64) -> String,
) -> Result<RotaryLaw, ScanError> {
    let mut theta: Vec<f64> = vec![0.0; samples.len()];
    let mut max_stray = 0.0f64;
    let a = r.direction.into_inner();
    let g = match r.beam_direction {
        Some(g) => g.into_inner(),
        None => default_beam(setup, r, frame).ok_or_else(|| ScanError::AxisLimit {
            key: "rotary.beam_direction",
            message: format!(
                "line {index} (section {section_id}): the robot base lies on the rotary axis (within {BASE_ON_AXIS_MM} mm), so no default beam direction runs from it to the axis: give rotary.beam_direction"
            ),
        })?,
    };
    let g_perp = g - a * a.dot(&g);
    if g_perp.norm() < MIN_BEAM_SIN {
        return Err(ScanError::AxisLimit {
            key: "rotary.beam_direction",
            message: format!(
                "line {index} (section {section_id}): the beam direction [{:.4}, {:.4}, {:.4}] is within 1 deg of the rotary axis: no rotary angle turns the beam onto it",
                g.x, g.y, g.z
            ),
        });
    }
    let beam = g_perp.normalize();
    let mut target = Vec::with_capacity(samples.len());
    let mut previous: Option<f64> = None;
    for (s, _, b) in samples {
        let b_perp = b - a * a.dot(b);
        if b_perp.norm() < MIN_BEAM_SIN {
            return Err(ScanError::AxisLimit {
                key: "rotary.beam_direction",
                message: format!(
                    "{}: the beam is within 1 deg of the rotary axis ({:.3} deg off it): no rotary angle turns it onto the beam direction",
                    where_(*s),
                    b_perp.norm().min(1.0).asin().to_degrees()
                ),
            });
        }
        let raw = a.dot(&b_perp.cross(&g_perp)).atan2(b_perp.dot(&g_perp));
        let t = match previous {
            Some(p) => raw + ((p - raw) / std::f64::consts::TAU).round() * std::f64::consts::TAU,
            None => raw,
        };
        previous = Some(t);
        target.push(t);
    }
    let [lo, hi] = r.limits_rad;
    shift_into(&mut target, lo, hi);
    let (mn, mx) = target
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(*t), b.max(*t))
        });
    let softened = mn < lo || mx > hi;
    let band = if softened {
        r.cone_rad.min((hi - lo) / 4.0)
    } else {
        0.0
    };
    for (j, t) in target.iter().enumerate() {
        let th = if softened {
            soft_clamp(*t, lo, hi, band)
        } else {
            *t
        };
        let stray = (t - th).abs();
        if stray > r.cone_rad * (1.0 + 1e-12) {
            return Err(ScanError::AxisLimit {
                key: "rotary.cone_deg",
                message: format!(
                    "{}: the rotary would have to turn to {:.3} deg to keep the beam on its direction, beyond rotary.limits_deg [{}, {}]; held within them the beam strays {:.3} deg, more than rotary.cone_deg = {:.3}",
                    where_(samples[j].0),
                    t.to_degrees(),
                    r.limits_deg[0],
                    r.limits_deg[1],
                    stray.to_degrees(),
                    r.cone_rad.to_degrees()
                ),
            });
        }
        max_stray = max_stray.max(stray);
        theta[j] = th;
    }
    Ok(RotaryLaw {
        theta,
        softened,
        max_stray,
        beam,
    })
}

/// The linked track's law at the samples, mm: t̂·(cell_from_part(θ)·q − r), the tool point's
/// coordinate along the track relative to its reference.
///
/// # Errors
/// [`ScanError::AxisLimit`] naming `track.limits_mm` at the first sample beyond them.
fn track_law(
    setup: &ScanSetup,
    t: &Track,
    frame: &LineFrame,
    samples: &[Sample],
    theta: &[f64],
    where_: &dyn Fn(f64) -> String,
) -> Result<Vec<f64>, ScanError> {
    let [lo, hi] = t.limits_mm;
    let mut d = Vec::with_capacity(samples.len());
    for ((s, q, _), th) in samples.iter().zip(theta) {
        let (rot, tr) = cell_from_part(setup.rotary.as_ref(), *th);
        let value = t.direction.dot(&(rot * q + tr - frame.reference_mm));
        if !(lo..=hi).contains(&value) {
            return Err(ScanError::AxisLimit {
                key: "track.limits_mm",
                message: format!(
                    "{}: the linked track needs {value:.3} mm, outside [{lo}, {hi}] mm",
                    where_(*s)
                ),
            });
        }
        d.push(value);
    }
    Ok(d)
}

/// A robot base nearer the rotary axis than this, mm, has no direction towards it.
const BASE_ON_AXIS_MM: f64 = 1e-3;

/// The default beam direction of a line (unit): from the robot base (at the line's track
/// position) towards the rotary axis, normal to the axis; −z of the cell without a robot (the
/// config then requires `rotary.beam_direction`, so only a caller that skipped its checks gets
/// it). `None` when the base lies within [`BASE_ON_AXIS_MM`] of the axis.
fn default_beam(setup: &ScanSetup, rotary: &Rotary, frame: &LineFrame) -> Option<Vector3<f64>> {
    let Some(robot) = &setup.robot else {
        return Some(Vector3::new(0.0, 0.0, -1.0)); // not -z(), whose zeros print as "-0"
    };
    let mut base = robot.platform_from_base().translation.vector;
    if let Some(t) = &setup.track {
        base += t.direction.into_inner() * frame.track_mm;
    }
    let a = rotary.direction.into_inner();
    let r = base - rotary.point_mm;
    let towards_axis = -(r - a * a.dot(&r));
    let distance_mm = towards_axis.norm();
    (distance_mm >= BASE_ON_AXIS_MM).then(|| towards_axis / distance_mm)
}

/// Shifts an unwrapped angle sequence by whole turns so that it overflows `[lo, hi]` the
/// least, and among equal overflows lies nearest the limits' middle.
fn shift_into(theta: &mut [f64], lo: f64, hi: f64) {
    let tau = std::f64::consts::TAU;
    let (mn, mx) = theta
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
            (a.min(*t), b.max(*t))
        });
    let mid = 0.5 * (mn + mx);
    let centre = 0.5 * (lo + hi);
    let k0 = ((centre - mid) / tau).round();
    let score = |k: f64| {
        let (a, b) = (mn + k * tau, mx + k * tau);
        let over = (lo - a).max(0.0) + (b - hi).max(0.0);
        (over, (0.5 * (a + b) - centre).abs())
    };
    let best = [k0 - 1.0, k0, k0 + 1.0]
        .into_iter()
        .min_by(|x, y| {
            score(*x)
                .partial_cmp(&score(*y))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(k0);
    if best != 0.0 {
        for t in theta.iter_mut() {
            *t += best * tau;
        }
    }
}

/// A C^∞ saturation of `x` into (lo, hi): the identity more than `band` inside the limits,
/// then hi − band + band·tanh((x − (hi − band))/band) (and its mirror at lo), which matches the
/// identity's value, slope and curvature where it starts and never reaches the limit. With
/// `band` = 0, a plain clamp.
fn soft_clamp(x: f64, lo: f64, hi: f64, band: f64) -> f64 {
    if band <= 0.0 {
        return x.clamp(lo, hi);
    }
    let (top, bottom) = (hi - band, lo + band);
    if x > top {
        top + band * ((x - top) / band).tanh()
    } else if x < bottom {
        bottom - band * ((bottom - x) / band).tanh()
    } else {
        x
    }
}

/// The track's reference before the rotary turns anything: `track.reference_mm`, or the mean
/// of the sections' centroids.
pub(crate) fn unrotated_reference(setup: &ScanSetup) -> Vector3<f64> {
    setup
        .track
        .as_ref()
        .and_then(|t| t.reference_mm)
        .unwrap_or_else(|| {
            let c: Vec<Vector3<f64>> = setup.sections.iter().map(|s| s.centroid_mm).collect();
            centroid(&c)
        })
}

/// Line `index`'s per-line track position (its unrotated centroid) and the track's reference
/// (`reference_mm`, [`unrotated_reference`], computed once for all lines: it reads every
/// section): where the default beam direction starts, and what the linked track law is
/// measured from.
pub(crate) fn line_frame(setup: &ScanSetup, index: usize, reference_mm: Vector3<f64>) -> LineFrame {
    let track_mm = setup.track.as_ref().map_or(0.0, |t| {
        track_position(t, &setup.sections[index].centroid_mm, &reference_mm)
    });
    LineFrame {
        track_mm,
        reference_mm,
    }
}

#[cfg(test)]
mod tests;
