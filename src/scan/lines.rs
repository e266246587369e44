//! Planning every line of a scan and what joins them: which way each line's normal faces
//! and its profile ([`plan_one`], in parallel), the lines' ends and direction, the rotary angle
//! and track position of every line, and the legs between lines.

use nalgebra::Vector3;

use super::axes;
use super::config::ScanSetup;
use super::cscan;
use super::legs::{self, AxesAt, Leg, Motion, Phase};
use super::line::{self, LineGeometry, LinePlan, ProbeSample, ProbeTable};
use super::linked::{LineAxes, LineFrame, LinkedAxes};
use super::surface::{Surface, SurfaceError, Warm};
use super::ScanError;
use crate::planner::scaled;

/// One line, planned.
pub(crate) struct Planned<'a> {
    pub geometry: LineGeometry<'a>,
    pub table: ProbeTable,
    pub plan: LinePlan,
    pub start: ProbeSample,
    pub end: ProbeSample,
    pub against_outside: usize,
    pub slowdown_point: Option<Vector3<f64>>,
    pub travel: i8,
    /// Slowed for the robot's joints (`robot.auto_slow`).
    pub robot_slowed: bool,
    /// With `[cscan]`: the largest surface speed / tool speed ratio and the factor applied to
    /// the speed limit for `cscan.max_prf_hz` (1 when not slowed for the pulser).
    pub pulser: Option<(f64, f64)>,
    /// The laws of its linked axes (`rotary.mode` / `track.mode` = "linked").
    pub linked: Option<LinkedAxes>,
}

/// Samples used to decide which way the normal faces.
pub(crate) const ORIENTATION_SAMPLES: usize = 65;

pub(crate) fn plan_one<'a>(
    setup: &ScanSetup,
    surface: Surface<'a>,
    index: usize,
    (u_start, u_end, x_sense, travel): (f64, f64, f64, i8),
    robot: &line::LineSlowing,
) -> Result<Planned<'a>, ScanError> {
    let id = setup.sections[index].id;
    let surface_err = |e: SurfaceError| ScanError::Surface {
        line: index,
        section: id,
        source: e,
    };
    // which way is out: the majority, weighted, of samples along the line
    let mut geometry = LineGeometry {
        surface,
        index,
        u_start,
        u_end,
        normal_sign: 1.0,
        x_sense,
        probe: setup.probe,
    };
    let mut warm = Warm::default();
    let big_v = geometry.parameter_length();
    let section_centroid = centroid(&setup.sections[index].points);
    let mut votes = Vec::with_capacity(ORIENTATION_SAMPLES);
    for j in 0..ORIENTATION_SAMPLES {
        let v = big_v * j as f64 / (ORIENTATION_SAMPLES - 1) as f64;
        let sp = surface
            .point(index, u_start + geometry.direction() * v, &mut warm)
            .map_err(surface_err)?;
        let towards = setup.probe.outside.towards(&sp.position, &section_centroid);
        votes.push(sp.normal.dot(&towards) / towards.norm().max(f64::MIN_POSITIVE));
    }
    let total: f64 = votes.iter().sum();
    if total.is_nan() || total.abs() <= 1e-9 {
        return Err(ScanError::Line {
            line: index,
            section: id,
            message: "probe.outside cannot tell the outside from the inside here: the normals lie across it".to_string(),
        });
    }
    geometry.normal_sign = total.signum();
    let against_outside = votes
        .iter()
        .filter(|v| *v * geometry.normal_sign < 0.0)
        .count();
    let table = ProbeTable::build(&geometry).map_err(surface_err)?;
    // the pulser's limit: the tool speed at which the surface speed / pitch equals
    // max_prf_hz (less 1e-6, so that the ticks keep it). With slowdown = "local" a speed limit
    // along the line (caps where the surface moves fastest under the beam), else a whole-line
    // speed scale
    let mut limits = setup.limits;
    let mut caps = robot.clone();
    let pulser = setup.cscan.map(|c| {
        let (ratio, _) = cscan::max_surface_speed_ratio(&geometry, &table);
        let scale = match c.max_prf_hz {
            Some(prf) => {
                let cap =
                    cscan::pulser_speed_cap_mm_s(c.pitch_mm, prf, ratio) * cscan::PULSER_MARGIN;
                (cap / setup.limits.max_velocity_mm_s).min(1.0)
            }
            None => 1.0,
        };
        (ratio, scale)
    });
    if let (Some((_, scale)), Some(c)) = (pulser, setup.cscan) {
        if scale < 1.0 {
            match (setup.slowdown, c.max_prf_hz) {
                (crate::io::config::SlowdownKind::Local, Some(prf)) => {
                    caps.cuts
                        .extend(cscan::pulser_cuts(&geometry, &table, c.pitch_mm, prf));
                }
                _ => limits = scaled(&setup.limits, scale),
            }
        }
    }
    // the linked axes (rotary.mode / track.mode = "linked"): their laws along the line, and
    // the speed limit along it, acceleration limit or whole-line scale that keeps them within
    // their own limits
    let frame = line_frame(setup, index);
    let linked = super::linked::link_line(setup, &geometry, &table, id, &frame)?;
    if let Some(l) = &linked {
        let c = l.constraints(&limits, setup.rotary.as_ref(), setup.track.as_ref());
        match setup.slowdown {
            crate::io::config::SlowdownKind::Local => {
                caps.cuts.extend(c.cuts);
                limits.max_acceleration_mm_s2 = c.max_acceleration_mm_s2;
            }
            crate::io::config::SlowdownKind::WholeLine => {
                if c.scale < 1.0 {
                    limits = scaled(&limits, c.scale);
                }
            }
        }
    }
    let plan = line::plan_line(
        &geometry,
        &table,
        &limits,
        setup.max_angular_velocity_rad_s,
        setup.slowdown,
        &caps,
        linked.as_ref(),
    )
    .map_err(|e| match e {
        line::LineError::Surface(s) => surface_err(s),
        other => match pulser {
            Some((ratio, scale)) if scale < 1.0 => ScanError::Grid {
                key: "cscan.max_prf_hz",
                message: format!(
                    "line {index} (section {id}), slowed for the pulser to {:.6} mm/s (surface speed up to {ratio:.4} times the tool's over cscan.pitch_mm): {other}",
                    setup.limits.max_velocity_mm_s * scale
                ),
            },
            _ => ScanError::Line {
                line: index,
                section: id,
                message: other.to_string(),
            },
        },
    })?;
    let mut cursor = line::LineCursor::new(geometry, &table);
    let start = cursor.at(0.0).map_err(surface_err)?;
    // the end exactly as the stitch reaches it: through every tick of the profile
    let mut end = start;
    for k in 1..=plan.profile.n() {
        end = cursor
            .at(plan.profile.distance_mm(k))
            .map_err(surface_err)?;
    }
    let slowdown_point = if plan.speed_scale < 1.0 {
        let mut c = line::LineCursor::new(geometry, &table);
        Some(
            c.at(plan.full_speed_angular_at_mm)
                .map_err(surface_err)?
                .surface
                .position,
        )
    } else {
        None
    };
    Ok(Planned {
        geometry,
        table,
        plan,
        start,
        end,
        against_outside,
        slowdown_point,
        travel,
        robot_slowed: robot.is_slowed(),
        pulser,
        linked,
    })
}

/// Start and end parameters, x sense and travel sign (+1 along the first line) of every line:
/// the first line starts at its end nearer `start_near_mm` (else its first measured point);
/// line i runs along the first line's direction for even i and against it for odd i.
pub(crate) fn line_ends(setup: &ScanSetup) -> Vec<(f64, f64, f64, i8)> {
    let first = &setup.sections[0];
    let (d0, d1) = first.curve.domain();
    let near = setup
        .start_near_mm
        .or_else(|| first.points.first().copied())
        .unwrap_or_else(|| first.curve.point(d0));
    let (p0, p1) = (first.curve.point(d0), first.curve.point(d1));
    let reference = if (p1 - near).norm() < (p0 - near).norm() {
        p0 - p1
    } else {
        p1 - p0
    };
    setup
        .sections
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (a, b) = s.curve.domain();
            let forward = (s.curve.point(b) - s.curve.point(a)).dot(&reference) >= 0.0;
            let along = i % 2 == 0;
            let (u_start, u_end) = if forward == along { (a, b) } else { (b, a) };
            let direction = if u_end >= u_start { 1.0 } else { -1.0 };
            let x_sense = line::x_sense(
                setup.probe.x_axis,
                direction,
                if forward { 1.0 } else { -1.0 },
            );
            (u_start, u_end, x_sense, if along { 1 } else { -1 })
        })
        .collect()
}

/// The track's reference before the rotary turns anything: `track.reference_mm`, or the mean
/// of the sections' centroids.
fn unrotated_reference(setup: &ScanSetup) -> Vector3<f64> {
    setup
        .track
        .as_ref()
        .and_then(|t| t.reference_mm)
        .unwrap_or_else(|| {
            let c: Vec<Vector3<f64>> = setup.sections.iter().map(|s| centroid(&s.points)).collect();
            centroid(&c)
        })
}

/// Line `index`'s per-line track position (its unrotated centroid) and the track's reference:
/// where the default beam direction starts, and what the linked track law is measured from.
fn line_frame(setup: &ScanSetup, index: usize) -> LineFrame {
    let reference_mm = unrotated_reference(setup);
    let track_mm = setup.track.as_ref().map_or(0.0, |t| {
        axes::track_position(t, &centroid(&setup.sections[index].points), &reference_mm)
    });
    LineFrame {
        track_mm,
        reference_mm,
    }
}

fn centroid(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64
}

/// Rotary angle and track position of every line (or, for linked axes, their laws), with
/// warnings.
pub(crate) fn place_axes(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
) -> Result<(Vec<LineAxes>, Vec<String>), ScanError> {
    let mut warnings = Vec::new();
    let n = planned.len();
    let centroids: Vec<Vector3<f64>> = setup.sections.iter().map(|s| centroid(&s.points)).collect();
    let mut axes = vec![AxesAt::default(); n];
    // the track's reference: given, or the mean of the (unrotated, then rotated) centroids
    let unrotated_reference = unrotated_reference(setup);
    let linked_rotary = setup.rotary.as_ref().is_some_and(|r| r.linked());
    if let Some(rotary) = setup.rotary.as_ref().filter(|r| !r.linked()) {
        let mut previous = 0.0;
        for i in 0..n {
            let face = match (&rotary.face_direction, &setup.robot) {
                (Some(f), _) => f.into_inner(),
                (None, Some(robot)) => {
                    let d0 = setup.track.as_ref().map_or(0.0, |t| {
                        axes::track_position(t, &centroids[i], &unrotated_reference)
                    });
                    let base = robot.platform_from_base().translation.vector
                        + setup
                            .track
                            .as_ref()
                            .map_or(Vector3::zeros(), |t| t.direction.into_inner() * d0);
                    base - centroids[i]
                }
                (None, None) => Vector3::z(), // refused by prepare
            };
            let theta = match axes::facing_angle(
                rotary,
                &planned[i].table.mean_normal,
                &face,
                previous,
            ) {
                Some((theta, clamped)) => {
                    if clamped {
                        warnings.push(format!(
                            "line {i} (section {}): the rotary angle that faces its mean normal is beyond rotary.limits_deg; clamped to {:.3} deg",
                            setup.sections[i].id,
                            theta.to_degrees()
                        ));
                    }
                    theta
                }
                None => {
                    warnings.push(format!(
                        "line {i} (section {}): its mean normal or the face direction is along the rotary axis; rotary kept at {:.3} deg",
                        setup.sections[i].id,
                        previous.to_degrees()
                    ));
                    previous
                }
            };
            axes[i].rotary_rad = theta;
            previous = theta;
        }
    }
    if linked_rotary {
        // the angle at the middle of the line places a per-line track
        for (a, p) in axes.iter_mut().zip(planned) {
            if let Some(l) = &p.linked {
                a.rotary_rad = l.at(0.5 * l.length_mm).rotary_rad;
            }
        }
    }
    if let Some(track) = setup.track.as_ref().filter(|t| !t.linked()) {
        let rotated: Vec<Vector3<f64>> = centroids
            .iter()
            .zip(&axes)
            .map(|(c, a)| {
                let (r, t) = axes::cell_from_part(setup.rotary.as_ref(), a.rotary_rad);
                r * c + t
            })
            .collect();
        let reference = track.reference_mm.unwrap_or_else(|| centroid(&rotated));
        let [lo, hi] = track.limits_mm;
        for i in 0..n {
            let d = axes::track_position(track, &rotated[i], &reference);
            if !(lo..=hi).contains(&d) {
                return Err(ScanError::AxisLimit {
                    key: "track.limits_mm",
                    message: format!(
                        "line {i} (section {}) needs the track at {d:.3} mm, outside [{lo}, {hi}] mm",
                        setup.sections[i].id
                    ),
                });
            }
            axes[i].track_mm = d;
        }
    }
    let mut out = Vec::with_capacity(n);
    for (i, (a, p)) in axes.into_iter().zip(planned).enumerate() {
        match &p.linked {
            Some(l) => {
                let mut l = l.clone();
                l.fixed.track_mm = a.track_mm;
                if l.softened {
                    if let Some(r) = &setup.rotary {
                        warnings.push(format!(
                            "line {i} (section {}): the rotary's limits do not let the beam follow rotary.beam_direction all along the line; its angle is smoothed within rotary.limits_deg and the beam strays up to {:.3} deg (rotary.cone_deg = {:.3})",
                            setup.sections[i].id,
                            l.max_stray_rad.to_degrees(),
                            r.cone_rad.to_degrees()
                        ));
                    }
                }
                out.push(LineAxes::Linked(std::sync::Arc::new(l)));
            }
            None => out.push(LineAxes::Fixed(a)),
        }
    }
    Ok((out, warnings))
}

/// The legs: approach, line 0, then retract, transit, approach, line for every further line,
/// then the last retract.
pub(crate) fn build_legs(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
    axes: &[LineAxes],
) -> Result<Vec<Leg>, ScanError> {
    let r = setup.retract_mm;
    let mut legs = Vec::with_capacity(4 * planned.len());
    let above = |s: &ProbeSample| s.position + s.surface.normal * r;
    let straight =
        |phase, line, from, to, rotation, at: AxesAt| -> Result<Option<Leg>, ScanError> {
            Ok(
                legs::straight_profile(&setup.transit_limits, r)?.map(|profile| Leg {
                    phase,
                    line,
                    profile,
                    motion: Motion::Straight { from, to, rotation },
                    axes: [at, at],
                }),
            )
        };
    let first = &planned[0];
    legs.extend(straight(
        Phase::Approach,
        0,
        above(&first.start),
        first.start.position,
        first.start.rotation,
        axes[0].start(),
    )?);
    for (i, p) in planned.iter().enumerate() {
        if i > 0 {
            let prev = &planned[i - 1];
            let from = above(&prev.end);
            let to = above(&p.start);
            legs.extend(straight(
                Phase::Retract,
                i - 1,
                prev.end.position,
                from,
                prev.end.rotation,
                axes[i - 1].end(),
            )?);
            let log = legs::transit_log(
                &prev.end.rotation,
                &p.start.rotation,
                setup.probe.x_axis,
                i - 1,
            );
            let profile = legs::transit_profile(
                &setup.transit_limits,
                setup.max_angular_velocity_rad_s,
                setup.track.as_ref(),
                setup.rotary.as_ref(),
                (to - from).norm(),
                log.norm(),
                (axes[i].start().track_mm - axes[i - 1].end().track_mm).abs(),
                (axes[i].start().rotary_rad - axes[i - 1].end().rotary_rad).abs(),
            )?;
            if let Some(profile) = profile {
                legs.push(Leg {
                    phase: Phase::Transit,
                    line: i,
                    profile,
                    motion: Motion::Transit {
                        from,
                        to,
                        start: prev.end.rotation,
                        log,
                    },
                    axes: [axes[i - 1].end(), axes[i].start()],
                });
            }
            legs.extend(straight(
                Phase::Approach,
                i,
                to,
                p.start.position,
                p.start.rotation,
                axes[i].start(),
            )?);
        }
        legs.push(Leg {
            phase: Phase::Scan,
            line: i,
            profile: p.plan.profile.clone(),
            motion: Motion::Scan { line: i },
            axes: [axes[i].start(), axes[i].end()],
        });
    }
    let last = planned.len() - 1;
    legs.extend(straight(
        Phase::Retract,
        last,
        planned[last].end.position,
        above(&planned[last].end),
        planned[last].end.rotation,
        axes[last].end(),
    )?);
    Ok(legs)
}
