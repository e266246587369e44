//! The first tool point checked against the robot's reach before any line is prepared
//! ([`check`]): a `probe.standoff_mm` far beyond the arm (1e6 mm) had every line planned
//! (50 s; minutes on a linked scan, whose axes' laws sample the probe's path every 0.1 mm)
//! before the robot refused "tick 0 out of reach", naming no key.
//!
//! The test is a bound, not an IK: the tool point can be no farther from the robot base's
//! origin than the arm's links and the tool added up (`Robot::reach_bound_mm`). The base
//! moves along the track within `track.limits_mm`; the rotary turns the part about its axis,
//! which keeps every part point's distance from the axis. So a tool point at ρ from the rotary
//! axis is at least ρ − (the base's largest distance from the axis) from the base, and without
//! a rotary at least its distance from the track's segment of base positions. Only a tool
//! point beyond that bound whose surface point is within it is refused here, by the standoff
//! (on either side of the surface: which side is outside is decided later, line by line); a
//! robot placed too far from the part is left to the robot's own check, which names the tick.

use nalgebra::Vector3;

use crate::profile::number;
use crate::robot::Robot;

use super::error::ScanError;
use super::line::LineGeometry;
use super::setup::ScanSetup;
use super::surface::{Surface, Warm};

/// Refuses, naming `probe.standoff_mm`, a first tool point that no joints can reach while its
/// surface point is within the arm's bound; `first` is the first line's ends and x sense
/// (`layout::line_ends`).
///
/// # Errors
/// [`ScanError::Key`] naming `probe.standoff_mm`; [`ScanError::Surface`] where the first
/// line's surface has no normal at its start.
pub(crate) fn check(
    setup: &ScanSetup,
    surface: Surface<'_>,
    (u_start, u_end, x_sense, _): (f64, f64, f64, i8),
) -> Result<(), ScanError> {
    let Some(robot) = &setup.robot else {
        return Ok(());
    };
    let id = setup.sections[0].id;
    let reach = robot.reach_bound_mm();
    let mut tool = f64::INFINITY;
    let mut at_surface = f64::INFINITY;
    for normal_sign in [1.0, -1.0] {
        let start = LineGeometry {
            surface,
            index: 0,
            u_start,
            u_end,
            normal_sign,
            x_sense,
            probe: setup.probe,
        }
        .at(0.0, &mut Warm::default())
        .map_err(|source| ScanError::Surface {
            line: 0,
            section: id,
            source,
        })?;
        tool = tool.min(least_distance(setup, robot, &start.position));
        at_surface = at_surface.min(least_distance(setup, robot, &start.surface.position));
    }
    if tool > reach && at_surface <= reach {
        return Err(ScanError::Key {
            key: "probe.standoff_mm",
            message: format!(
                "line 0 (section {id}) starts with the tool point {} mm off the surface, at least {tool:.3} mm from the robot base wherever the track and the rotary put them; {} reaches at most {reach:.3} mm from its base, tool included, so no joints hold the probe there (the surface point itself is within that distance)",
                number(setup.probe.standoff_mm),
                robot.model()
            ),
        });
    }
    Ok(())
}

/// A lower bound on the distance from the part-frame point `p` to the robot base's origin
/// over every position of the axes, mm (see the module docs).
fn least_distance(setup: &ScanSetup, robot: &Robot, p: &Vector3<f64>) -> f64 {
    let home = robot.platform_from_base().translation.vector;
    // the base's origin at the track's ends (robot.base is given with the track at 0)
    let ends: Vec<Vector3<f64>> = match &setup.track {
        Some(t) => t
            .limits_mm
            .iter()
            .map(|d| home + t.direction.into_inner() * *d)
            .collect(),
        None => vec![home],
    };
    match &setup.rotary {
        Some(r) => {
            let from_axis = |q: &Vector3<f64>| {
                let v = q - r.point_mm;
                (v - r.direction.into_inner() * v.dot(&r.direction)).norm()
            };
            // a point's distance from a line is convex along a segment: largest at an end
            let farthest = ends.iter().map(from_axis).fold(0.0, f64::max);
            (from_axis(p) - farthest).max(0.0)
        }
        None => match ends.as_slice() {
            [a, b] => {
                let ab = b - a;
                let f = if ab.norm_squared() > 0.0 {
                    ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (a + ab * f)).norm()
            }
            _ => (p - home).norm(),
        },
    }
}
