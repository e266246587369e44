//! What joins the lines of a scan: their ends and directions ([`line_ends`], before the lines
//! are planned, one by one in parallel, by `line::one::plan_one` in `Scan::plan`), the rotary
//! angle and track position of every line ([`place_axes`]), and the legs between lines
//! ([`build_legs`]).

use nalgebra::Vector3;

use super::axes::{self, AxesAt, LineAxes};
use super::error::ScanError;
use super::legs::{self, Leg, Motion};
use super::line::link::unrotated_reference;
use super::line::one::Planned;
use super::line::{x_sense, ProbeSample};
use super::sections::centroid;
use super::setup::ScanSetup;
use crate::tick::Phase;

/// Start and end parameters, x sense and travel sign (+1 along the first line) of every line:
/// the first line starts at its end nearer `start_near_mm` (else its first measured point);
/// line i runs along the first line's direction for even i and against it for odd i.
pub(crate) fn line_ends(setup: &ScanSetup) -> Vec<(f64, f64, f64, i8)> {
    let first = &setup.sections[0];
    let (d0, d1) = first.curve.domain();
    let near = setup
        .start_near_mm
        .or(first.first_point_mm)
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
            let x_sense = x_sense(
                setup.probe.x_axis,
                direction,
                if forward { 1.0 } else { -1.0 },
            );
            (u_start, u_end, x_sense, if along { 1 } else { -1 })
        })
        .collect()
}

/// Rotary angle and track position of every line (or, for linked axes, their laws), with
/// warnings.
pub(crate) fn place_axes(
    setup: &ScanSetup,
    planned: &[Planned<'_>],
) -> Result<(Vec<LineAxes>, Vec<String>), ScanError> {
    let mut warnings = Vec::new();
    let n = planned.len();
    let centroids: Vec<Vector3<f64>> = setup.sections.iter().map(|s| s.centroid_mm).collect();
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
                &planned[i].table.facts.mean_normal,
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
                legs::straight_profile(&setup.transit_limits, &setup.limits, r)?.map(|profile| {
                    Leg {
                        phase,
                        line,
                        profile,
                        motion: Motion::Straight { from, to, rotation },
                        axes: [at, at],
                    }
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
            )
            .map_err(|e| match e {
                ScanError::Budget { keys, message } => ScanError::Budget {
                    keys,
                    message: format!(
                        "the transit to line {i} (section {}) {message}",
                        setup.sections[i].id
                    ),
                },
                e => e,
            })?;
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
