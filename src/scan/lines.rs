//! Planning every line of a scan and what joins them: which way each line's normal faces
//! and its profile ([`plan_one`], in parallel), the lines' ends and direction, the rotary angle
//! and track position of every line, and the legs between lines.

use nalgebra::Vector3;

use super::axes;
use super::config::ScanSetup;
use super::cscan;
use super::legs::{self, AxesAt, Leg, Motion, Phase};
use super::line::{self, LineGeometry, LinePlan, ProbeSample, ProbeTable};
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
    let mut votes = Vec::with_capacity(ORIENTATION_SAMPLES);
    for j in 0..ORIENTATION_SAMPLES {
        let v = big_v * j as f64 / (ORIENTATION_SAMPLES - 1) as f64;
        let sp = surface
            .point(index, u_start + geometry.direction() * v, &mut warm)
            .map_err(surface_err)?;
        let towards = setup.probe.outside.towards(&sp.position);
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
    let plan = line::plan_line(
        &geometry,
        &table,
        &limits,
        setup.max_angular_velocity_rad_s,
        setup.slowdown,
        &caps,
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

fn centroid(points: &[Vector3<f64>]) -> Vector3<f64> {
    points.iter().sum::<Vector3<f64>>() / points.len().max(1) as f64
}

/// Rotary angle and track position of every line, with warnings.
pub(crate) fn place_axes(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
) -> Result<(Vec<AxesAt>, Vec<String>), ScanError> {
    let mut warnings = Vec::new();
    let n = planned.len();
    let centroids: Vec<Vector3<f64>> = setup.sections.iter().map(|s| centroid(&s.points)).collect();
    let mean = |pts: &[Vector3<f64>]| centroid(pts);
    let mut axes = vec![AxesAt::default(); n];
    // the track's reference: given, or the mean of the (unrotated, then rotated) centroids
    let unrotated_reference = setup
        .track
        .as_ref()
        .and_then(|t| t.reference_mm)
        .unwrap_or_else(|| mean(&centroids));
    if let Some(rotary) = &setup.rotary {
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
    if let Some(track) = &setup.track {
        let rotated: Vec<Vector3<f64>> = centroids
            .iter()
            .zip(&axes)
            .map(|(c, a)| {
                let (r, t) = axes::cell_from_part(setup.rotary.as_ref(), a.rotary_rad);
                r * c + t
            })
            .collect();
        let reference = track.reference_mm.unwrap_or_else(|| mean(&rotated));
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
    Ok((axes, warnings))
}

/// The legs: approach, line 0, then retract, transit, approach, line for every further line,
/// then the last retract.
pub(crate) fn build_legs(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
    axes: &[AxesAt],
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
        axes[0],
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
                axes[i - 1],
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
                (axes[i].track_mm - axes[i - 1].track_mm).abs(),
                (axes[i].rotary_rad - axes[i - 1].rotary_rad).abs(),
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
                    axes: [axes[i - 1], axes[i]],
                });
            }
            legs.extend(straight(
                Phase::Approach,
                i,
                to,
                p.start.position,
                p.start.rotation,
                axes[i],
            )?);
        }
        legs.push(Leg {
            phase: Phase::Scan,
            line: i,
            profile: p.plan.profile.clone(),
            motion: Motion::Scan { line: i },
            axes: [axes[i], axes[i]],
        });
    }
    let last = planned.len() - 1;
    legs.extend(straight(
        Phase::Retract,
        last,
        planned[last].end.position,
        above(&planned[last].end),
        planned[last].end.rotation,
        axes[last],
    )?);
    Ok(legs)
}
