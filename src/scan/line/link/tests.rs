//! [`link_line`] and [`default_beam`] over the parabolic cylinder of `line/tests.rs`, whose
//! beam b = (−t, 1, 0)/√(1 + t²) at the point x of the parabola (t = x/R) turns about z: with
//! the rotary about z and the beam direction g = +y the law is θ(x) = atan2(−t, 1) = −atan t,
//! with g = −y it is π − atan t (crossing ±π, so unwrapped), and the track law is
//! t̂·(p + R_z(θ)(q − p) − r) with q = X + H·n the tool point in closed form. The x of a sample
//! at arc length s comes from the table's inverse (checked against the closed form in
//! `line/tests.rs`); every other figure is written out here.

use nalgebra::{Rotation3, Unit};

use super::*;
use crate::io::config::SlowdownKind;
use crate::io::config::Track;
use crate::io::config::{AxisMode, Outside, Probe, XAxis};
use crate::path::{FitKind, FitSpec, OutlierRule};
use crate::profile::Limits;
use crate::robot::{demo_robot_config, Robot};
use crate::scan::line::tests::{over, parabolas, H, R, X0, X1};

/// The rotary's point: off the origin, so that the track law's translation p − R·p counts.
const POINT: Vector3<f64> = Vector3::new(3.0, R, 0.0);

fn rotary(mode: AxisMode, limits_deg: [f64; 2], cone_deg: f64, beam: Option<[f64; 3]>) -> Rotary {
    Rotary {
        mode,
        point_mm: POINT,
        direction: Vector3::z_axis(),
        limits_rad: limits_deg.map(f64::to_radians),
        max_velocity_rad_s: 1.0,
        max_acceleration_rad_s2: Some(10.0),
        face_direction: None,
        limits_deg,
        max_velocity_deg_s: 1f64.to_degrees(),
        max_acceleration_deg_s2: Some(10f64.to_degrees()),
        beam_direction: beam.map(|g| Unit::new_normalize(Vector3::from(g))),
        cone_rad: cone_deg.to_radians(),
    }
}

fn linked_rotary(limits_deg: [f64; 2], cone_deg: f64, beam: [f64; 3]) -> Rotary {
    rotary(AxisMode::Linked, limits_deg, cone_deg, Some(beam))
}

fn track(mode: AxisMode, limits_mm: [f64; 2]) -> Track {
    Track {
        mode,
        direction: Vector3::x_axis(),
        limits_mm,
        max_velocity_mm_s: 100.0,
        max_acceleration_mm_s2: Some(500.0),
        reference_mm: None,
    }
}

fn setup(rotary: Option<Rotary>, track: Option<Track>, robot: Option<Robot>) -> ScanSetup {
    let limits = Limits::trapezoid(0.004, 100.0, 500.0);
    ScanSetup {
        sections: Vec::new(),
        limits,
        max_angular_velocity_rad_s: 1.0,
        max_angular_velocity_deg_s: 1f64.to_degrees(),
        transit_limits: limits,
        retract_mm: 10.0,
        probe: Probe {
            standoff_mm: H,
            tilt_rad: 0.0,
            outside: Outside::Direction(-Vector3::y()),
            x_axis: XAxis::Travel,
        },
        start_near_mm: None,
        track,
        rotary,
        robot,
        fit_kind: FitKind::Polynomial,
        degree: Some(2),
        slowdown: SlowdownKind::default(),
        cscan: None,
        fit_spec: FitSpec::Polynomial {
            degree: 2,
            axis: None,
            outliers: OutlierRule::Off,
        },
        resolved_config: None,
    }
}

/// The track's reference and the line's per-line track position.
fn frame() -> LineFrame {
    LineFrame {
        track_mm: 25.0,
        reference_mm: Vector3::new(1.0, 2.0, 3.0),
    }
}

/// The axes of a line, its samples' arc lengths (mm) and x (mm), and its probe-path table (to
/// find the x of other arc lengths).
type Linked = (Option<LinkedAxes>, Vec<(f64, f64)>, ProbeTable);

/// Links the line over x ∈ [x0, x1] of the cylinder fitted over [`X0`, `X1`]; returns the
/// axes, the sample arc lengths and their x, and the table.
fn link(setup: &ScanSetup, x0: f64, x1: f64) -> Result<Linked, ScanError> {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, x0, x1);
    let table = ProbeTable::build(&line).unwrap();
    let axes = link_line(setup, &line, &table, 7, &frame())?;
    let length = table.length_mm();
    let n = match axes
        .as_ref()
        .and_then(|a| a.rotary.as_ref().or(a.track.as_ref()))
    {
        Some(law) => law.segments(),
        None => 0,
    };
    let mut hint = 0;
    let samples = (0..=n)
        .map(|j| {
            let s = length * j as f64 / n as f64;
            (s, x0 + table.invert(s, &mut hint))
        })
        .collect();
    Ok((axes, samples, table))
}

/// tan φ of the parabola's tangent at x.
fn slope(x: f64) -> f64 {
    x / R
}

/// The tool point over x: X + H·n, n = (t, −1, 0)/√(1 + t²).
fn tool_point(x: f64) -> Vector3<f64> {
    let t = slope(x);
    let w = (1.0 + t * t).sqrt();
    Vector3::new(x + H * t / w, x * x / (2.0 * R) - H / w, 0.0)
}

/// The spline's values at its samples against `want(x)`, to `tol` rad or mm.
fn assert_law(law: &AxisSpline, samples: &[(f64, f64)], want: impl Fn(f64) -> f64, tol: f64) {
    assert_eq!(law.samples().len(), samples.len());
    for (j, (&got, &(s, x))) in law.samples().iter().zip(samples).enumerate() {
        let w = want(x);
        assert!(
            (got - w).abs() <= tol,
            "sample {j} at {s} mm (x = {x}): {got} vs {w}"
        );
        assert!(
            (law.value(s) - w).abs() <= tol,
            "value at {s} mm: {} vs {w}",
            law.value(s)
        );
    }
}

/// The fitted parabola and the table's inverse agree with the closed form to ~1e-12 mm in x,
/// which moves θ by as little (|dθ/dx| ≤ 1/R): 1e-11 rad leaves a factor ~10 of room.
const THETA_TOL: f64 = 1e-11;

#[test]
fn the_rotary_law_turns_the_beam_onto_its_direction_in_closed_form() {
    let s = setup(
        Some(linked_rotary([-180.0, 180.0], 5.0, [0.0, 1.0, 0.0])),
        None,
        None,
    );
    let (axes, samples, table) = link(&s, X0, X1).unwrap();
    let axes = axes.unwrap();
    // a sample every 0.1 mm of the probe path at most: n = ⌈L / 0.1⌉
    let length = axes.length_mm;
    let law = axes.rotary.as_ref().unwrap();
    assert_eq!(law.segments(), (length / SAMPLE_MM).ceil() as usize);
    assert_eq!(law.length(), length);
    assert_law(law, &samples, |x| -slope(x).atan(), THETA_TOL);
    // between the samples, at every midpoint: the spline's error 5/384·h⁴·max|θ''''| with
    // h ≤ 0.1 mm and |d⁴atan(x/R)/dx⁴| ≤ 4.7/R⁴ = 2.9e-5 mm⁻⁴ is 3.8e-11, plus the samples'
    // THETA_TOL: 1e-10 (the largest measured, 2.9e-11)
    for w in samples.windows(2) {
        let s = 0.5 * (w[0].0 + w[1].0);
        let x = X0 + table.invert(s, &mut 0);
        let theta = axes.at(s).rotary_rad;
        assert!((theta + slope(x).atan()).abs() < 1e-10, "{s}: {theta}");
    }
    assert!(axes.track.is_none());
    assert_eq!(axes.fixed.track_mm, 25.0);
    assert_eq!(axes.fixed.rotary_rad, 0.0);
    assert!(!axes.softened);
    assert_eq!(axes.max_stray_rad, 0.0);
    assert_eq!(axes.beam, Some(Vector3::y()));
    assert_eq!(axes.axis, Some(Vector3::z_axis()));
    assert_eq!(axes.rotary_limits, Some((1.0, Some(10.0))));
    assert_eq!(axes.track_limits, None);
}

#[test]
fn the_law_is_unwrapped_across_a_half_turn_and_shifted_by_whole_turns_into_the_limits() {
    let pi = std::f64::consts::PI;
    let tau = std::f64::consts::TAU;
    // g = −y: atan2(t, −1) jumps from −π to π at the vertex; the law runs on through π
    for (limits, beam, want) in [
        ([0.0, 360.0], [0.0, -1.0, 0.0], pi),
        ([-360.0, 0.0], [0.0, -1.0, 0.0], -pi),
        ([300.0, 420.0], [0.0, 1.0, 0.0], tau),
        ([-420.0, -300.0], [0.0, 1.0, 0.0], -tau),
    ] {
        let s = setup(Some(linked_rotary(limits, 5.0, beam)), None, None);
        let (axes, samples, _) = link(&s, X0, X1).unwrap();
        let axes = axes.unwrap();
        assert!(!axes.softened, "{limits:?}");
        assert_law(
            axes.rotary.as_ref().unwrap(),
            &samples,
            |x| want - slope(x).atan(),
            THETA_TOL * 10.0,
        );
    }
}

/// The module doc's saturation written out: the identity more than `band` inside
/// [lo, hi], then tanh towards the limit.
fn saturated(x: f64, lo: f64, hi: f64, band: f64) -> f64 {
    if x < lo + band {
        lo + band - band * ((lo + band - x) / band).tanh()
    } else if x > hi - band {
        hi - band + band * ((x - (hi - band)) / band).tanh()
    } else {
        x
    }
}

#[test]
fn limits_short_of_the_target_soften_the_law_within_the_cone_or_refuse_the_line() {
    // the target −atan t runs from 26.85° (x = X0) down to −56.20° (x = X1)
    let end = -slope(X1).atan();
    assert!((end.to_degrees() + 56.199).abs() < 1e-3);
    for (limits_deg, cone_deg, band_deg) in [
        // the band is the cone
        ([-45.0, 45.0], 12.0, 12.0),
        // a quarter of the range, narrower than the cone
        ([-45.0, 45.0], 30.0, 22.5),
        // the upper limit binds, at the start
        ([-90.0, 20.0], 10.0, 10.0),
    ] {
        let s = setup(
            Some(linked_rotary(limits_deg, cone_deg, [0.0, 1.0, 0.0])),
            None,
            None,
        );
        let (axes, samples, _) = link(&s, X0, X1).unwrap();
        let axes = axes.unwrap();
        assert!(axes.softened);
        let [lo, hi] = limits_deg.map(f64::to_radians);
        let band = f64::to_radians(band_deg);
        let want = |x: f64| saturated(-slope(x).atan(), lo, hi, band);
        assert_law(axes.rotary.as_ref().unwrap(), &samples, want, THETA_TOL);
        let stray = samples
            .iter()
            .map(|&(_, x)| (want(x) + slope(x).atan()).abs())
            .fold(0.0, f64::max);
        assert!(
            (axes.max_stray_rad - stray).abs() < THETA_TOL,
            "{limits_deg:?}: {} vs {stray}",
            axes.max_stray_rad
        );
        assert!(stray < cone_deg.to_radians() && stray > 0.05);
    }
    // a cone of 10° cannot hold −56.2° within [−45°, 45°]: it would stray 11.5°
    let s = setup(
        Some(linked_rotary([-45.0, 45.0], 10.0, [0.0, 1.0, 0.0])),
        None,
        None,
    );
    let err = link(&s, X0, X1).unwrap_err();
    let ScanError::AxisLimit { key, message } = err else {
        panic!("{err}");
    };
    assert_eq!(key, "rotary.cone_deg");
    assert!(
        message.starts_with("line 0 (section 7) at ")
            && message.contains("the rotary would have to turn to -")
            && message.contains("beyond rotary.limits_deg [-45, 45]")
            && message.contains("more than rotary.cone_deg = 10.000"),
        "{message}"
    );
    // the first sample refused is where the stray passes 10°: x where −atan t falls
    // below −35° − 10°·atanh⁻¹… found by bisection on the closed form
    let refused_at = number_after(&message, " at ");
    let stray_at = |x: f64| {
        let t = -slope(x).atan();
        (t - saturated(
            t,
            -45f64.to_radians(),
            45f64.to_radians(),
            10f64.to_radians(),
        ))
        .abs()
    };
    let (mut a, mut b) = (0.0, X1);
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if stray_at(m) > 10f64.to_radians() {
            b = m;
        } else {
            a = m;
        }
    }
    let s_edge = crate::scan::line::tests::probe_arc(X0, a);
    assert!(
        refused_at >= s_edge - 1e-3 && refused_at <= s_edge + SAMPLE_MM + 1e-3,
        "{refused_at} vs {s_edge}"
    );
}

/// The number that follows `after` in `text`.
fn number_after(text: &str, after: &str) -> f64 {
    let rest = &text[text.find(after).unwrap() + after.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
        .unwrap_or(rest.len());
    rest[..end].parse().unwrap()
}

#[test]
fn a_beam_near_the_axis_is_refused_naming_the_beam_direction() {
    // g along the axis
    let s = setup(
        Some(linked_rotary([-180.0, 180.0], 5.0, [0.0, 0.0, -1.0])),
        None,
        None,
    );
    let ScanError::AxisLimit { key, message } = link(&s, X0, X1).unwrap_err() else {
        panic!()
    };
    assert_eq!(key, "rotary.beam_direction");
    assert!(
        message.starts_with("line 0 (section 7): the beam direction [0.0000, 0.0000, -1.0000] is within 1 deg of the rotary axis"),
        "{message}"
    );
    // 0.99° off the axis is refused, 1.01° is not
    for (deg, refused) in [(0.99f64, true), (1.01, false)] {
        let (sin, cos) = deg.to_radians().sin_cos();
        let s = setup(
            Some(linked_rotary([-180.0, 180.0], 5.0, [0.0, sin, cos])),
            None,
            None,
        );
        assert_eq!(link(&s, X0, X1).is_err(), refused, "{deg}");
    }
    // the tool's beam along the axis: with the rotary about y, the beam b = (−t, 1, 0)/√(1+t²)
    // is within 1° of it where |t| < tan 1°, about the vertex
    let mut r = linked_rotary([-180.0, 180.0], 5.0, [1.0, 0.0, 0.0]);
    r.direction = Vector3::y_axis();
    let s = setup(Some(r), None, None);
    let ScanError::AxisLimit { key, message } = link(&s, X0, X1).unwrap_err() else {
        panic!()
    };
    assert_eq!(key, "rotary.beam_direction");
    assert!(
        message.contains("the beam is within 1 deg of the rotary axis ("),
        "{message}"
    );
    // the first sample within 1°, at most a sample's turning (0.23°) inside
    let off_deg = number_after(&message, "rotary axis (");
    assert!(off_deg < 1.0 && off_deg > 0.75, "{message}");
    let at = number_after(&message, " at ");
    let s_edge = crate::scan::line::tests::probe_arc(X0, -R * 1f64.to_radians().tan());
    assert!(
        at >= s_edge && at <= s_edge + SAMPLE_MM + 1e-3,
        "{at} vs {s_edge}"
    );
}

#[test]
fn the_track_law_keeps_the_tool_point_along_the_track_in_closed_form() {
    let r = frame().reference_mm;
    let d = |theta: f64, x: f64| {
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), theta);
        (POINT + rot * (tool_point(x) - POINT) - r).x
    };
    // linked with the rotary: θ = −atan t
    let s = setup(
        Some(linked_rotary([-180.0, 180.0], 5.0, [0.0, 1.0, 0.0])),
        Some(track(AxisMode::Linked, [-1000.0, 1000.0])),
        None,
    );
    let (axes, samples, _) = link(&s, X0, X1).unwrap();
    let axes = axes.unwrap();
    assert_eq!(axes.track_limits, Some((100.0, Some(500.0))));
    // the tool point is off the closed form by the table's x error (~1e-12 mm) times
    // |dq/dx| ≤ 2, and its rotation by θ's error times |q − p| ≤ 60 mm
    assert_law(
        axes.track.as_ref().unwrap(),
        &samples,
        |x| d(-slope(x).atan(), x),
        1e-9,
    );
    assert!(axes.rotary.is_some());
    // the track alone: the rotary per-line, at 0 on the line
    let s = setup(
        Some(rotary(AxisMode::PerLine, [-180.0, 180.0], 5.0, None)),
        Some(track(AxisMode::Linked, [-1000.0, 1000.0])),
        None,
    );
    let (axes, samples, _) = link(&s, X0, X1).unwrap();
    let axes = axes.unwrap();
    assert!(axes.rotary.is_none() && axes.beam.is_none() && !axes.softened);
    assert_eq!(axes.rotary_limits, None);
    assert_eq!(axes.axis, Some(Vector3::z_axis()));
    assert_law(axes.track.as_ref().unwrap(), &samples, |x| d(0.0, x), 1e-9);
    let (lo, hi) = samples
        .iter()
        .map(|&(_, x)| d(0.0, x))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    // a track too short for it, at either end, is refused naming the key and the place
    for limits in [[lo + 0.5, hi + 1.0], [lo - 1.0, hi - 0.5]] {
        let s = setup(None, Some(track(AxisMode::Linked, limits)), None);
        let ScanError::AxisLimit { key, message } = link(&s, X0, X1).unwrap_err() else {
            panic!()
        };
        assert_eq!(key, "track.limits_mm");
        assert!(message.contains("the linked track needs "), "{message}");
    }
    // limits a µm outside the extremes are kept
    let s = setup(
        None,
        Some(track(AxisMode::Linked, [lo - 1e-3, hi + 1e-3])),
        None,
    );
    let axes = link(&s, X0, X1).unwrap().0.unwrap();
    assert!(axes.track.is_some() && axes.axis.is_none());
}

#[test]
fn nothing_linked_gives_no_law_and_a_short_line_the_fewest_samples() {
    let s = setup(
        Some(rotary(
            AxisMode::PerLine,
            [-180.0, 180.0],
            5.0,
            Some([0.0, 1.0, 0.0]),
        )),
        Some(track(AxisMode::PerLine, [-1000.0, 1000.0])),
        None,
    );
    assert!(link(&s, X0, X1).unwrap().0.is_none());
    assert!(link(&setup(None, None, None), X0, X1).unwrap().0.is_none());
    // a line of 2 mm: 64 samples, not 20
    let s = setup(
        Some(linked_rotary([-180.0, 180.0], 5.0, [0.0, 1.0, 0.0])),
        None,
        None,
    );
    let (axes, samples, _) = link(&s, 1.0, 3.0).unwrap();
    let axes = axes.unwrap();
    assert!(axes.length_mm < 6.4);
    assert_eq!(axes.rotary.as_ref().unwrap().segments(), 64);
    assert_law(
        axes.rotary.as_ref().unwrap(),
        &samples,
        |x| -slope(x).atan(),
        THETA_TOL,
    );
}

#[test]
fn the_default_beam_runs_from_the_robot_base_to_the_axis() {
    // the demo robot's base at (0, −1000, −800) in the cell, moved 25 mm along the track's x
    // by the line's per-line position: from there to the axis through POINT along z,
    // normal to z: g = −((25, −1000, −800) − POINT) less its z part
    let robot = || Some(Robot::from_config(&demo_robot_config()).unwrap());
    for (track_axis, base_x) in [
        (Some(track(AxisMode::PerLine, [-1e3, 1e3])), 25.0),
        (None, 0.0),
    ] {
        let s = setup(
            Some(rotary(AxisMode::Linked, [-180.0, 180.0], 5.0, None)),
            track_axis,
            robot(),
        );
        let (axes, samples, _) = link(&s, X0, X1).unwrap();
        let axes = axes.unwrap();
        let g = -(Vector3::new(base_x, -1000.0, 0.0) - Vector3::new(POINT.x, POINT.y, 0.0));
        let g = g / g.norm();
        let beam = axes.beam.unwrap();
        assert!((beam - g).norm() < 1e-15, "{beam} vs {g}");
        // θ turns b onto g: atan2(z·(b × g), b·g)
        let want = |x: f64| {
            let t = slope(x);
            let b = Vector3::new(-t, 1.0, 0.0);
            b.cross(&g).z.atan2(b.dot(&g))
        };
        assert_law(axes.rotary.as_ref().unwrap(), &samples, want, THETA_TOL);
    }
    // no robot: −z, along this rotary's axis, so refused
    let s = setup(
        Some(rotary(AxisMode::Linked, [-180.0, 180.0], 5.0, None)),
        None,
        None,
    );
    let ScanError::AxisLimit { key, message } = link(&s, X0, X1).unwrap_err() else {
        panic!()
    };
    assert_eq!(key, "rotary.beam_direction");
    assert!(message.contains("[0.0000, 0.0000, -1.0000]"), "{message}");
    // 0.05 mm from the axis the base still has its direction (+y), a unit vector whatever
    // the distance
    let mut r = rotary(AxisMode::Linked, [-180.0, 180.0], 5.0, None);
    r.point_mm = Vector3::new(0.0, -999.95, 0.0);
    let s = setup(Some(r), None, robot());
    let axes = link(&s, X0, X1).unwrap().0.unwrap();
    assert!((axes.beam.unwrap() - Vector3::y()).norm() < 1e-9);
    // a robot base on the rotary's axis has no direction towards it
    let mut r = rotary(AxisMode::Linked, [-180.0, 180.0], 5.0, None);
    r.point_mm = Vector3::new(0.0, -1000.0, 0.0);
    let s = setup(Some(r), None, robot());
    let ScanError::AxisLimit { key, message } = link(&s, X0, X1).unwrap_err() else {
        panic!()
    };
    assert_eq!(key, "rotary.beam_direction");
    assert!(
        message.contains("the robot base lies on the rotary axis"),
        "{message}"
    );
}

#[test]
fn a_plain_clamp_without_a_band_and_the_band_in_closed_form() {
    for (x, y) in [(5.0, 1.0), (-5.0, -1.0), (0.3, 0.3), (1.0, 1.0)] {
        assert_eq!(soft_clamp(x, -1.0, 1.0, 0.0), y);
    }
    // limits [−0.5, 2], band 0.25: the top from 1.75, the bottom from −0.25
    let f = |x: f64| soft_clamp(x, -0.5, 2.0, 0.25);
    assert_eq!(f(1.75), 1.75);
    assert_eq!(f(-0.25), -0.25);
    assert!((f(3.0) - (1.75 + 0.25 * 5f64.tanh())).abs() < 1e-15);
    assert!((f(1.8) - (1.75 + 0.25 * 0.2f64.tanh())).abs() < 1e-15);
    assert!((f(-1.0) - (-0.25 - 0.25 * 3f64.tanh())).abs() < 1e-15);
    assert!((f(-0.3) - (-0.25 - 0.25 * 0.2f64.tanh())).abs() < 1e-15);
}

#[test]
fn soft_clamp_is_smooth_and_within() {
    let (lo, hi, w) = (-1.0, 1.0, 0.2);
    for i in 0..=4000 {
        let x = -3.0 + 6.0 * i as f64 / 4000.0;
        let y = soft_clamp(x, lo, hi, w);
        assert!(y > lo && y < hi, "{x} -> {y}");
        if x.abs() <= 0.8 {
            assert_eq!(y, x);
        }
    }
    // value, slope and curvature continuous where the band starts (finite differences)
    let d = 1e-4;
    let at = 0.8;
    let f = |x| soft_clamp(x, lo, hi, w);
    let slope_in = (f(at) - f(at - d)) / d;
    let slope_out = (f(at + d) - f(at)) / d;
    assert!((slope_in - slope_out).abs() < 1e-6);
    let curv = (f(at + d) - 2.0 * f(at) + f(at - d)) / (d * d);
    assert!(curv.abs() < 1e-3, "{curv}");
    // and the bottom mirrors the top exactly (symmetric limits)
    for i in 0..=400 {
        let x = 3.0 * i as f64 / 400.0;
        assert_eq!(f(-x), -f(x), "{x}");
    }
}

#[test]
fn a_sequence_is_shifted_by_whole_turns_into_the_limits() {
    let tau = std::f64::consts::TAU;
    let mut t = vec![4.0, 4.5, 5.0];
    shift_into(&mut t, -3.0, 3.0);
    assert!((t[0] - (4.0 - tau)).abs() < 1e-15);
    // already inside and centred: unchanged
    let mut t = vec![-0.5, 0.5];
    shift_into(&mut t, -3.0, 3.0);
    assert_eq!(t, vec![-0.5, 0.5]);
    // (sequence, limits, whole turns expected)
    let cases: [(&[f64], [f64; 2], f64); 6] = [
        // many turns away: overflows 0.30 at −6 turns (−7: 0.98)
        (&[40.0, 41.0], [-3.0, 3.0], -6.0),
        // limits away from 0: inside at +5 turns
        (&[-20.0, -19.5], [10.0, 14.0], 5.0),
        // inside unshifted and at −1 turn: the nearer the middle (1) wins
        (&[2.0, 2.5], [-6.0, 8.0], 0.0),
        // wider than the limits: the least overflow, 8 at −1 turn (9 unshifted)
        (&[0.0, 10.0], [-1.0, 1.0], -1.0),
        // below the limits by about a turn and a half
        (&[-9.0, -8.0], [-1.0, 3.0], 2.0),
        // wider than the limits by more than two turns: unshifted and one turn either way
        // all overflow by 18, and the middle of the unshifted one is the limits'
        (&[10.0, 30.0], [19.0, 21.0], 0.0),
    ];
    for (seq, [lo, hi], k) in cases {
        let mut t = seq.to_vec();
        shift_into(&mut t, lo, hi);
        for (got, x) in t.iter().zip(seq) {
            assert!(
                (got - (x + k * tau)).abs() < 1e-12,
                "{seq:?} in [{lo}, {hi}]: {t:?}"
            );
        }
    }
}
