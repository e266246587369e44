//! Unit tests of the linkage's pieces against closed forms worked out by hand: the
//! constraints of the module's doc and the ticks' backward differences (the saturation and
//! the choice of whole turns, which `line/link.rs` does, are tested in `line/link/tests.rs`).

use super::*;
use crate::io::config::AxisMode;

/// The spline through `f` at `n` + 1 equally spaced samples of [0, `length`].
fn law(length: f64, n: usize, f: impl Fn(f64) -> f64) -> AxisSpline {
    let y = (0..=n).map(|j| f(length * j as f64 / n as f64)).collect();
    AxisSpline::through(length, y).unwrap()
}

/// Laws about the x axis, beam direction −z; the axes that are not linked at
/// (7 mm, 0.25 rad).
fn linked(length: f64, rotary: Option<AxisSpline>, track: Option<AxisSpline>) -> LinkedAxes {
    LinkedAxes {
        length_mm: length,
        rotary,
        track,
        fixed: AxesAt {
            track_mm: 7.0,
            rotary_rad: 0.25,
        },
        rotary_limits: None,
        track_limits: None,
        axis: Some(Vector3::x_axis()),
        beam: Some(-Vector3::z()),
        softened: false,
        max_stray_rad: 0.0,
    }
}

fn rotary(max_velocity_rad_s: f64, max_acceleration_rad_s2: f64) -> Rotary {
    Rotary {
        mode: AxisMode::Linked,
        point_mm: Vector3::zeros(),
        direction: Vector3::x_axis(),
        limits_rad: [-4.0, 4.0],
        max_velocity_rad_s,
        max_acceleration_rad_s2: Some(max_acceleration_rad_s2),
        face_direction: None,
        limits_deg: [-4f64.to_degrees(), 4f64.to_degrees()],
        max_velocity_deg_s: max_velocity_rad_s.to_degrees(),
        max_acceleration_deg_s2: Some(max_acceleration_rad_s2.to_degrees()),
        beam_direction: Some(-Vector3::z_axis()),
        cone_rad: 0.1,
    }
}

fn track(max_velocity_mm_s: f64, max_acceleration_mm_s2: Option<f64>) -> Track {
    Track {
        mode: AxisMode::Linked,
        direction: Vector3::y_axis(),
        limits_mm: [-1000.0, 1000.0],
        max_velocity_mm_s,
        max_acceleration_mm_s2,
        reference_mm: None,
    }
}

fn close(x: f64, y: f64) -> bool {
    // the spline's bounds carry round-off (~1e-13 relative); MARGIN is 1e-6 off 1
    (x - y).abs() <= 1e-9 * y.abs()
}

/// θ(s) = c·s² (θ′ = 2cs, θ″ = 2c) and d(s) = e·s (d′ = e, d″ = 0) on a line of 65 mm in
/// 130 segments of 0.5 mm: the caps, the line's acceleration limit and the whole-line
/// scale in closed form from the module's doc, each limit binding in one of the cases.
#[test]
fn the_constraints_are_the_module_docs_closed_forms() {
    let (length, n, c, e) = (65.0, 130, 0.002, 0.29);
    let h = length / n as f64;
    let axes = linked(
        length,
        Some(law(length, n, |s| c * s * s)),
        Some(law(length, n, |s| e * s)),
    );
    let (v, a) = (50.0, 200.0);
    let limits = Limits::trapezoid(0.004, v, a);
    let m = 1.0 - 1e-6;
    let beta = 0.25;
    // (ω, α, track speed, track acceleration); what binds the scale and the acceleration
    let cases = [
        (0.5, 0.3, 3.0, 20.0),       // rotary speed; rotary acceleration
        (0.5, 0.05, 3.0, 20.0),      // rotary acceleration; rotary acceleration
        (5.0, 3.0, 0.5, 20.0),       // track speed; rotary acceleration
        (5.0, 3.0, 30.0, 0.2),       // track acceleration; track acceleration
        (50.0, 300.0, 30.0, 2000.0), // nothing (scale 1); the path's a
    ];
    let mut scale_bound_by = [false; 5];
    for (k, (w, al, ts, ta)) in cases.into_iter().enumerate() {
        let r = rotary(w, al);
        let t = track(ts, Some(ta));
        let got = axes.constraints(&limits, Some(&r), Some(&t));
        let d1_max = 2.0 * c * length;
        let scales = [
            1.0,
            w * m / (v * d1_max),
            (al * m / (v * v * 2.0 * c + a * d1_max)).sqrt(),
            ts * m / (v * e),
            (ta * m / (a * e)).sqrt(),
        ];
        let want_scale = scales.iter().copied().fold(f64::INFINITY, f64::min);
        for (i, s) in scales.iter().enumerate() {
            scale_bound_by[i] |= *s == want_scale;
        }
        assert!(
            close(got.scale, want_scale),
            "case {k}: scale {} vs {want_scale}",
            got.scale
        );
        let want_a = a
            .min(al * (1.0 - beta) * m / d1_max)
            .min(ta * (1.0 - beta) * m / e);
        let got_a = got.max_acceleration_mm_s2;
        assert!(close(got_a, want_a), "case {k}: a {got_a} vs {want_a}");
        // the caps per segment: θ′ peaks at the segment's end
        let cap = |j: usize| {
            let rot =
                (w * m / (2.0 * c * (j + 1) as f64 * h)).min((al * beta * m / (2.0 * c)).sqrt());
            let tr = ts * m / e;
            if tr < rot {
                (tr, Binding::Track)
            } else {
                (rot, Binding::Rotary)
            }
        };
        // 130 segments in runs of 3 (at most 64 pieces), the last run one segment
        let mut want = Vec::new();
        for i in 0..n.div_ceil(3) {
            let run = (3 * i..(3 * i + 3).min(n)).map(cap);
            let (low, binding) = run.fold((f64::INFINITY, Binding::PathSpeed), |m, c| {
                if c.0 < m.0 {
                    c
                } else {
                    m
                }
            });
            if low < v {
                want.push((3 * i as u32, (3 * i + 3).min(n) as u32, low, binding));
            }
        }
        assert_eq!(got.cuts.len(), want.len(), "case {k}");
        assert!(got.cuts.len() <= MAX_PIECES);
        for (cut, (from, to, low, binding)) in got.cuts.iter().zip(&want) {
            assert!(
                (cut.from_mm - f64::from(*from) * h).abs() < 1e-12,
                "case {k}: {cut:?}"
            );
            assert!(
                (cut.to_mm - f64::from(*to) * h).abs() < 1e-12,
                "case {k}: {cut:?}"
            );
            assert!(close(cut.cap_mm_s, *low), "case {k}: {cut:?} vs {low}");
            assert_eq!(cut.binding, *binding, "case {k}: {cut:?}");
        }
    }
    assert_eq!(scale_bound_by, [true; 5]);
}

#[test]
fn without_a_law_or_its_limits_nothing_is_asked() {
    let limits = Limits::trapezoid(0.004, 50.0, 200.0);
    let none = AxisConstraints {
        cuts: Vec::new(),
        max_acceleration_mm_s2: 200.0,
        scale: 1.0,
    };
    let fixed = linked(10.0, None, None);
    assert_eq!(
        fixed.constraints(&limits, Some(&rotary(1.0, 1.0)), None),
        none
    );
    // a law whose axis has no limits given, and an axis at rest
    let moving = linked(10.0, Some(law(10.0, 20, |s| 0.3 * s)), None);
    assert_eq!(moving.constraints(&limits, None, None), none);
    let still = linked(10.0, Some(law(10.0, 20, |_| 0.5)), None);
    assert_eq!(
        still.constraints(&limits, Some(&rotary(1.0, 1.0)), None),
        none
    );
    // a track without an acceleration limit caps only its speed
    let track_law = linked(10.0, None, Some(law(10.0, 20, |s| 2.0 * s)));
    let got = track_law.constraints(&limits, None, Some(&track(40.0, None)));
    let m = 1.0 - 1e-6;
    assert!(close(got.scale, 40.0 * m / (50.0 * 2.0)));
    assert_eq!(got.max_acceleration_mm_s2, 200.0);
    assert_eq!(got.cuts.len(), 20);
    assert!(got
        .cuts
        .iter()
        .all(|c| close(c.cap_mm_s, 20.0 * m) && c.binding == Binding::Track));
    assert!((got.cuts[19].to_mm - 10.0).abs() < 1e-12);
}

#[test]
fn the_axes_follow_their_laws_and_the_fixed_values_elsewhere() {
    let l = linked(8.0, Some(law(8.0, 16, |s| 0.125 * s)), None);
    assert_eq!(
        l.at(4.0),
        AxesAt {
            track_mm: 7.0,
            rotary_rad: 0.5
        }
    );
    let l = linked(8.0, None, Some(law(8.0, 16, |s| 2.0 * s)));
    assert_eq!(
        l.at(4.0),
        AxesAt {
            track_mm: 8.0,
            rotary_rad: 0.25
        }
    );
    let both = Arc::new(linked(
        8.0,
        Some(law(8.0, 16, |s| 0.125 * s - 0.5)),
        Some(law(8.0, 16, |s| 2.0 * s + 1.0)),
    ));
    let line = LineAxes::Linked(both.clone());
    assert_eq!(
        line.start(),
        AxesAt {
            track_mm: 1.0,
            rotary_rad: -0.5
        }
    );
    assert_eq!(
        line.at(2.0),
        AxesAt {
            track_mm: 5.0,
            rotary_rad: -0.25
        }
    );
    assert_eq!(
        line.end(),
        AxesAt {
            track_mm: 17.0,
            rotary_rad: 0.5
        }
    );
    assert_eq!(line.linked(), Some(&*both));
    let fixed = AxesAt {
        track_mm: 3.0,
        rotary_rad: 0.1,
    };
    let line = LineAxes::Fixed(fixed);
    assert_eq!(
        (line.start(), line.at(5.0), line.end()),
        (fixed, fixed, fixed)
    );
    assert_eq!(line.linked(), None);
}

#[test]
fn the_base_rotation_turns_by_the_law_and_the_stray_is_the_angle_off_the_beam() {
    // θ = 0.1 + 0.05 s about x, the tool turned by φ = 0.2 about x and by 0.3 about y
    let l = linked(10.0, Some(law(10.0, 20, |s| 0.1 + 0.05 * s)), None);
    let (c, s) = (0.35f64.cos(), 0.35f64.sin()); // θ(5) = 0.35
    let about_x = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c,
    ));
    let tool = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.3)
        * Rotation3::from_axis_angle(&Vector3::x_axis(), 0.2);
    let got = l.base_rotation(5.0, &tool);
    assert!((got.matrix() - (about_x * tool).matrix()).norm() < 1e-15);
    // tool z after R_x(φ) alone is normal to the axis: the beam −z is π − (θ + φ) away
    let phi = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.2);
    for s_mm in [0.0, 5.0, 10.0] {
        let theta = 0.1 + 0.05 * s_mm;
        let stray = l.beam_stray_rad(s_mm, &phi).unwrap();
        let want = std::f64::consts::PI - (theta + 0.2);
        assert!((stray - want).abs() < 1e-14, "{s_mm}: {stray} vs {want}");
    }
    // the component of the tool's z along the axis does not count
    let stray = l.beam_stray_rad(5.0, &tool).unwrap();
    let b = (about_x * tool).matrix().column(2).into_owned();
    let want = (b.y).atan2(-b.z).abs();
    assert!((stray - want).abs() < 1e-14, "{stray} vs {want}");
    // a rotary that is not linked turns by its fixed angle, and there is no stray
    let mut fixed = linked(10.0, None, None);
    fixed.beam = None;
    assert_eq!(fixed.beam_stray_rad(5.0, &tool), None);
    let (c, s) = (0.25f64.cos(), 0.25f64.sin());
    let about_x = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c,
    ));
    let got = fixed.base_rotation(5.0, &tool);
    assert!((got.matrix() - (about_x * tool).matrix()).norm() < 1e-15);
    // no rotary at all: the rotation as it is
    fixed.axis = None;
    assert_eq!(fixed.base_rotation(5.0, &tool), tool);
}

/// Backward differences worked out by hand: θ = s/8, d = 2s (exact in binary, and so
/// are the spline's values), period 0.5 s, rotary ≤ 0.5 rad/s and 0.25 rad/s², track
/// ≤ 5 mm/s.
#[test]
fn the_ticks_report_the_worst_axis_and_where_its_ticks_start() {
    let mut l = linked(
        8.0,
        Some(law(8.0, 16, |s| 0.125 * s)),
        Some(law(8.0, 16, |s| 2.0 * s)),
    );
    l.rotary_limits = Some((0.5, Some(0.25)));
    l.track_limits = Some((5.0, None));
    let mut ticks = AxesTicks::new(&l, 0.5);
    let r2 = 2f64.sqrt();
    // s = 1: θ′ 0.25 rad/s (0.5 of its limit), θ″ 0.5 rad/s² (√2); track 4 mm/s
    assert_eq!(ticks.step(1.0), Some((0.0, r2, Binding::Rotary)));
    // s = 2: 0.25 rad/s, 0 rad/s², 4 mm/s: within
    assert_eq!(ticks.step(2.0), None);
    // s = 4: 0.5 rad/s (1.0), 0.5 rad/s² (√2, from two ticks back); track 8 mm/s (1.6)
    assert_eq!(ticks.step(4.0), Some((2.0, 1.6, Binding::Track)));
    // s = 4.5: 0.125 rad/s, −0.75 rad/s² (√3); 2 mm/s
    assert_eq!(ticks.step(4.5), Some((2.0, 3f64.sqrt(), Binding::Rotary)));
    // s = 5.5: 0.25 rad/s, 0.25 rad/s²: exactly at the limit, within
    assert_eq!(ticks.step(5.5), None);
}

/// Ties: the speed's ratio equal to the acceleration's reports the speed's tick, and the
/// rotary's ratio equal to the track's reports the rotary.
#[test]
fn the_ticks_break_ties_towards_the_speed_and_the_rotary() {
    let mut l = linked(
        16.0,
        Some(law(16.0, 32, |s| 0.25 * s)),
        Some(law(16.0, 32, |s| 2.0 * s)),
    );
    l.rotary_limits = Some((0.5, Some(0.25)));
    l.track_limits = Some((4.0, None));
    let mut ticks = AxesTicks::new(&l, 0.5);
    // s = 8: θ′ 4 rad/s (8), θ″ 8 rad/s² (√32); track 32 mm/s (8)
    assert_eq!(ticks.step(8.0), Some((0.0, 8.0, Binding::Rotary)));
    // s = 12: θ′ 2 rad/s (4), θ″ −4 rad/s² (4); track 16 mm/s (4)
    assert_eq!(ticks.step(12.0), Some((8.0, 4.0, Binding::Rotary)));
}

/// Exact ties (θ = s/2 and d = 2s, binary-exact samples, so both caps are 2·MARGIN exactly):
/// the rotary, the first axis, keeps a segment whose caps are equal; a cap equal to the
/// motion's speed is no piece.
#[test]
fn equal_caps_stay_with_the_rotary_and_a_cap_at_the_speed_is_none() {
    let m = 1.0 - 1e-6;
    let axes = linked(
        8.0,
        Some(law(8.0, 16, |s| 0.5 * s)),
        Some(law(8.0, 16, |s| 2.0 * s)),
    );
    let r = rotary(1.0, 1.0);
    let t = track(4.0, None);
    let got = axes.constraints(&Limits::trapezoid(0.004, 50.0, 200.0), Some(&r), Some(&t));
    assert_eq!(got.cuts.len(), 16);
    assert!(got
        .cuts
        .iter()
        .all(|c| c.cap_mm_s == 2.0 * m && c.binding == Binding::Rotary));
    // the motion's own speed exactly 2·MARGIN: the caps do not slow it
    let at_speed = axes.constraints(
        &Limits::trapezoid(0.004, 2.0 * m, 200.0),
        Some(&r),
        Some(&t),
    );
    assert!(at_speed.cuts.is_empty(), "{:?}", at_speed.cuts);
}

#[test]
fn a_run_is_capped_by_its_lowest_segment_and_a_tie_names_the_first() {
    let (r, t, p) = (Binding::Rotary, Binding::Track, Binding::PathSpeed);
    assert_eq!(lowest_cap(&[]), (f64::INFINITY, p));
    assert_eq!(lowest_cap(&[(f64::INFINITY, r)]), (f64::INFINITY, p));
    assert_eq!(lowest_cap(&[(30.0, r), (20.0, t), (25.0, r)]), (20.0, t));
    // equal caps: the earlier segment's binding, whichever axis it is
    assert_eq!(lowest_cap(&[(40.0, r), (20.0, t), (20.0, r)]), (20.0, t));
    assert_eq!(lowest_cap(&[(20.0, r), (20.0, t)]), (20.0, r));
}
