//! Unit tests of the line's slowdown to the angular speed limit over the parabolic cylinder of
//! `tests.rs`: the whole-line rule against the closed forms of the probe path at the vertex
//! (its radius R + H, the chord of a tick), the local rule against it, the choice between the
//! two with a jerk limit, and a fold refused by both.

use super::tests::{over, parabolas, probe_arc, H, R, X0, X1};
use nalgebra::Vector3;

use super::orientation_step::STEP_SPEED_CUT;
use super::plan::{LineError, LinePlan};
use super::speed::plan_line;
use super::speed::MAX_CUT_PER_ROUND;
use super::*;
use crate::io::config::SlowdownKind;
use crate::path::{polyline, Curve};
use crate::planner::scaled;
use crate::profile::{Limits, Profile};
use crate::scan::axes::linked::LinkedAxes;

/// T = 4 ms, 100 mm/s, 1000 mm/s²: the 45 mm line reaches full speed after 5 mm, well
/// before the vertex (at 12.6 mm).
pub(in crate::scan) fn limits() -> Limits {
    Limits::trapezoid(0.004, 100.0, 1000.0)
}

fn plan(
    line: &LineGeometry<'_>,
    table: &ProbeTable,
    limits: &Limits,
    max_angular_rad_s: f64,
    slowdown: SlowdownKind,
    robot: &LineSlowing,
) -> Result<LinePlan, LineError> {
    plan_line(
        line,
        table,
        limits,
        max_angular_rad_s,
        slowdown,
        robot,
        None,
    )
}

/// Chord against arc of a tick of `l` mm on a circle of radius ρ: l − 2ρ·sin(l/(2ρ)).
pub(in crate::scan) fn chord_error(l: f64, rho: f64) -> f64 {
    l - 2.0 * rho * (l / (2.0 * rho)).sin()
}

#[test]
fn the_whole_line_is_slowed_to_the_angular_limit_over_the_vertex() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let limits = limits();
    let length = table.length_mm();
    // the probe path's radius at the vertex, its smallest: the tool turns 1/ρ rad per mm
    let rho = R + H;
    let s_vertex = probe_arc(X0, 0.0);
    let robot = LineSlowing::default();
    let fast = plan(
        &line,
        &table,
        &limits,
        10.0,
        SlowdownKind::WholeLine,
        &robot,
    )
    .unwrap();
    let full = Profile::new(length, &limits).unwrap();
    assert_eq!(fast.profile, full);
    assert_eq!(fast.speed_scale, 1.0);
    let v = full.velocity_mm_s;
    let tick = v * limits.period_s;
    // the worst tick straddles the vertex: its mean rate is 1/ρ to O((tick/R)²) ~ 4e-4
    let w = v / rho;
    assert!((fast.full_speed_angular_rad_s - w).abs() < 1e-3 * w);
    assert_eq!(fast.angular_rad_s, fast.full_speed_angular_rad_s);
    let at = fast.full_speed_angular_at_mm;
    assert!(
        at >= s_vertex && at <= s_vertex + tick,
        "{at} vs {s_vertex}"
    );
    // the worst step error is the chord of a full tick where the path bends most, to the
    // curvature's change over a tick (4e-4) and the table's error (~1e-10 mm of 4.3e-6)
    let err = chord_error(tick, rho);
    assert!(
        (fast.max_step_error_mm - err).abs() < 1e-3 * err,
        "{}",
        fast.max_step_error_mm
    );

    // ω_max = 1 rad/s: the whole line at ρ·ω_max = 25 mm/s, quantised down by less than 1 %
    let slow = plan(&line, &table, &limits, 1.0, SlowdownKind::WholeLine, &robot).unwrap();
    let v = slow.profile.velocity_mm_s;
    assert!(v <= rho && v > 0.99 * rho, "{v}");
    assert!(slow.angular_rad_s <= 1.0 && slow.angular_rad_s > 0.99);
    let slowed = scaled(&limits, slow.speed_scale);
    assert_eq!(slow.profile, Profile::new(length, &slowed).unwrap());
    assert_eq!(
        (slow.full_speed_angular_rad_s, slow.full_speed_angular_at_mm),
        (fast.full_speed_angular_rad_s, at)
    );
    let err = chord_error(v * limits.period_s, rho);
    // 6.5e-8 mm: now the table's ~1e-10 mm are ~2e-3 of it
    assert!(
        (slow.max_step_error_mm - err).abs() < 1e-2 * err,
        "{}",
        slow.max_step_error_mm
    );

    // the robot's scale first: 0.5, within the angular limit at 50 mm/s only if ω_max > 2
    let half = LineSlowing {
        cuts: Vec::new(),
        scale: 0.5,
    };
    let p = plan(&line, &table, &limits, 10.0, SlowdownKind::WholeLine, &half).unwrap();
    assert_eq!(p.speed_scale, 0.5);
    assert_eq!(
        p.profile,
        Profile::new(length, &scaled(&limits, 0.5)).unwrap()
    );
    let p = plan(&line, &table, &limits, 1.0, SlowdownKind::WholeLine, &half).unwrap();
    let v = p.profile.velocity_mm_s;
    assert!(v <= rho && v > 0.99 * rho, "{v}");
    assert!(p.speed_scale * 100.0 >= v && p.speed_scale * 100.0 < 1.001 * rho);
    // (the full-speed figures are those of the robot's speed)
    let w = p.profile.velocity_mm_s / rho;
    assert!(p.angular_rad_s <= 1.0 && (p.angular_rad_s - w).abs() < 1e-3 * w);
}

#[test]
fn the_local_rule_slows_only_over_the_vertex() {
    let c = parabolas(X0, X1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, X0, X1);
    let table = ProbeTable::build(&line).unwrap();
    let limits = limits();
    let rho = R + H;
    let robot = LineSlowing::default();
    let whole = plan(&line, &table, &limits, 1.0, SlowdownKind::WholeLine, &robot).unwrap();
    let local = plan(&line, &table, &limits, 1.0, SlowdownKind::Local, &robot).unwrap();
    assert!(matches!(
        local.profile.shape,
        crate::profile::Shape::Local(_)
    ));
    assert!(local.angular_rad_s <= 1.0);
    // the slowest stretch at ρ·ω_max = 25 mm/s (a cap is ω_max over a tick's mean rate,
    // which is below 1/ρ by ~1e-4, less the margin 1e-6), over the full speed
    let full = Profile::new(table.length_mm(), &limits).unwrap();
    let slowest = local.speed_scale * full.velocity_mm_s;
    assert!(slowest <= rho && slowest > 0.99 * rho, "{slowest}");
    assert!(local.profile.n() < whole.profile.n());
    // both measured the same full-speed ticks first
    assert_eq!(
        (
            local.full_speed_angular_rad_s,
            local.full_speed_angular_at_mm
        ),
        (
            whole.full_speed_angular_rad_s,
            whole.full_speed_angular_at_mm
        )
    );
    let v = local.profile.speed_mm_s(local.profile.n() / 2);
    assert!(
        v > rho,
        "half-way, beyond the vertex, the line is faster: {v}"
    );
    // within the limit: the full-speed plan as it is
    let fast = plan(&line, &table, &limits, 10.0, SlowdownKind::Local, &robot).unwrap();
    assert_eq!(
        fast.profile,
        Profile::new(table.length_mm(), &limits).unwrap()
    );
    assert_eq!(fast.speed_scale, 1.0);
}

/// The line over the parabolas from `x0` to `x1` mm planned three ways under `limits`: by the
/// whole-line rule, by the local rule under `cuts` (the robot's), and as [`plan_line`] plans it
/// with `slowdown = "local"`.
fn three_plans(
    (x0, x1): (f64, f64),
    limits: &Limits,
    max_angular_rad_s: f64,
    cuts: &[crate::profile::Cut],
) -> [LinePlan; 3] {
    let c = parabolas(x0, x1);
    let curves = [&c[0], &c[1]];
    let line = over(&curves, x0, x1);
    let table = ProbeTable::build(&line).unwrap();
    let robot = LineSlowing {
        cuts: cuts.to_vec(),
        scale: 1.0,
    };
    let w = max_angular_rad_s;
    let whole = plan(&line, &table, limits, w, SlowdownKind::WholeLine, &robot).unwrap();
    let local = super::slowdown::plan_line_local(
        &line,
        &table,
        limits,
        w,
        cuts,
        MAX_CUT_PER_ROUND,
        STEP_SPEED_CUT,
        None,
    )
    .unwrap();
    let got = plan(&line, &table, limits, w, SlowdownKind::Local, &robot).unwrap();
    [whole, local, got]
}

#[test]
fn with_a_jerk_limit_the_shorter_of_the_two_rules_is_taken() {
    // the local rule plans its s-curve from the caps; where the whole-line rule's single
    // slower s-curve is shorter, that is taken, and at a tie the local one. The first two
    // lines have the local one shorter (the whole line also cuts the acceleration by the
    // scale's square): 567 ticks against 716, and 118 against 257. Of 3000 random parabolas
    // (x0 ∈ [−30, 0] and x1 ∈ [1, 31] mm in whole mm, v ∈ [20, 220] mm/s in tens, a ∈ [100,
    // 5100] mm/s² in hundreds, j ∈ [2a, 102a] in thousands, ω_max between 0.2 and 1 of the
    // full-speed ω to 0.01 rad/s) the whole-line rule was the shorter on 24
    // and tied on 9; the third and fourth lines are one of each. 7 of the 9 slowed lines of
    // examples/blade-scan with an s-curve take the whole-line rule (tests/slowdown.rs,
    // `with_a_jerk_limit_each_slowed_line_takes_the_shorter_rule`)
    use std::cmp::Ordering::{Equal, Greater, Less};
    let jerk = |mut l: Limits, j: f64| {
        l.max_jerk_mm_s3 = Some(j);
        l
    };
    let cases = [
        ((X0, X1), jerk(limits(), 2e4), 1.0, (567, 716), Less),
        ((-4.0, 4.0), jerk(limits(), 2e4), 1.0, (118, 257), Less),
        (
            (-13.0, 22.0),
            jerk(Limits::trapezoid(0.004, 180.0, 1400.0), 1e4),
            6.78,
            (150, 138),
            Greater,
        ),
        (
            (-6.0, 19.0),
            jerk(Limits::trapezoid(0.004, 90.0, 900.0), 1.5e4),
            3.3,
            (144, 144),
            Equal,
        ),
    ];
    for (ends, limits, w, (n_local, n_whole), order) in cases {
        let [whole, local, got] = three_plans(ends, &limits, w, &[]);
        assert!(matches!(
            local.profile.shape,
            crate::profile::Shape::Local(_)
        ));
        assert_eq!((local.profile.n(), whole.profile.n()), (n_local, n_whole));
        assert_eq!(local.profile.n().cmp(&whole.profile.n()), order);
        let expected = if order == Greater { &whole } else { &local };
        assert_eq!(&got, expected, "{ends:?}");
        // (at the tie the two plans differ: taking either is not the same answer)
        assert_ne!(whole.profile, local.profile, "{ends:?}");
    }
}

#[test]
fn with_a_jerk_limit_the_robots_cuts_keep_the_local_rule() {
    // the line of the test above on which the whole-line rule is 12 ticks shorter, with a cut
    // the robot asked for (`robot.auto_slow`: 60 mm/s over 20..30 mm); the whole-line rule
    // does not know the cut, so the local plan under it is kept although it is longer
    let mut limits = Limits::trapezoid(0.004, 180.0, 1400.0);
    limits.max_jerk_mm_s3 = Some(1e4);
    let cut = crate::profile::Cut {
        from_mm: 20.0,
        to_mm: 30.0,
        cap_mm_s: 60.0,
        binding: crate::profile::Binding::JointSpeed(1),
    };
    let [whole, local, got] = three_plans((-13.0, 22.0), &limits, 6.78, &[cut]);
    assert!(whole.profile.n() < local.profile.n());
    assert_eq!(got, local);
    let t = limits.period_s;
    let mut inside = 0;
    for k in 1..=got.profile.n() {
        let (s0, s1) = (got.profile.distance_mm(k - 1), got.profile.distance_mm(k));
        if s1 > 20.0 && s0 < 30.0 {
            inside += 1;
            // each tick's mean speed, to round-off of the distances
            assert!((s1 - s0) / t <= 60.0 * (1.0 + 1e-12), "tick {k}");
        }
    }
    // 10 mm at 60 mm/s or less: at least 10/(60·0.004) = 41.7 ticks
    assert!(inside >= 42, "{inside}");
}

proptest::proptest! {
    #![proptest_config(proptest::test_runner::Config {
        cases: 48,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x11E9_1A4E),
        failure_persistence: None,
        ..proptest::test_runner::Config::default()
    })]

    /// Without a jerk limit the local rule's trapezoid is time-optimal under its caps, at the
    /// full acceleration, and its line was never the longer (3000 random parabolas tried when
    /// this was written, 48 here): why `plan_line` compares the two only with a jerk limit.
    /// Not a proof: the caps come from full-speed ticks and the whole-line scale from slowed
    /// ones.
    #[test]
    fn without_a_jerk_limit_the_local_rule_is_never_the_longer(
        x0 in -30i32..=0,
        x1 in 1i32..=31,
        v10 in 2u32..=22,
        a100 in 1u32..=51,
        share in 0.2f64..1.0,
    ) {
        let (x0, x1) = (f64::from(x0), f64::from(x1));
        let limits = Limits::trapezoid(0.004, f64::from(v10) * 10.0, f64::from(a100) * 100.0);
        let [full, _, _] = three_plans((x0, x1), &limits, f64::INFINITY, &[]);
        let w = full.full_speed_angular_rad_s * share;
        let [whole, local, got] = three_plans((x0, x1), &limits, w, &[]);
        proptest::prop_assert!(local.profile.n() <= whole.profile.n());
        proptest::prop_assert_eq!(got, local);
    }
}

/// Sections along the polyline (0, 0) → (20, 0) → (40, 8), z = 0 and 10: a fold of 21.8° at
/// 20 mm, which no speed turns the tool across smoothly.
fn folded() -> [Curve; 2] {
    [0.0, 10.0].map(|z| {
        polyline(&[
            Vector3::new(0.0, 0.0, z),
            Vector3::new(20.0, 0.0, z),
            Vector3::new(40.0, 8.0, z),
        ])
        .unwrap()
    })
}

#[test]
fn a_fold_is_refused_as_a_step_by_both_rules() {
    let c = folded();
    let curves = [&c[0], &c[1]];
    let (_, end) = c[0].domain();
    let line = over(&curves, 0.0, end);
    let table = ProbeTable::build(&line).unwrap();
    let limits = limits();
    let robot = LineSlowing::default();
    for kind in [SlowdownKind::WholeLine, SlowdownKind::Local] {
        match plan(&line, &table, &limits, 1.0, kind, &robot) {
            Err(LineError::OrientationStep {
                at_mm,
                scale,
                from_deg_s,
                to_deg_s,
                limit_deg_s,
            }) => {
                // the fold is crossed within a tick and the probe's arc round it is H·0.38
                assert!((at_mm - 20.0).abs() < 3.0, "{kind:?}: at {at_mm}");
                assert_eq!(limit_deg_s, 1f64.to_degrees());
                assert!(to_deg_s > limit_deg_s && from_deg_s > limit_deg_s);
                // found on the first round, which cut the speed to 1/16 at the fold
                assert!(scale > 0.06 && scale <= 1.0 / 16.0, "{kind:?}: {scale}");
            }
            other => panic!("{kind:?}: {other:?}"),
        }
    }
}

#[test]
fn a_fold_just_above_the_limit_is_refused_as_a_step_once_the_cuts_add_up() {
    // the fold turns the tool by its whole angle within one tick, whatever the speed: with
    // ω_max at 0.9 of that rate each round cuts the speed by 0.9 only, and the angular speed
    // stays. Judged round by round (a cut to 0.9 is above the 0.75 the test needs) this was
    // slowed 32 times, to 0.9^32 of the speed, and refused as SlowdownFailed; the cuts now add
    // up (0.9³ = 0.729 < 0.75 after three rounds, the ticks rounding v' down a little more) and
    // the fold is named as the step it is
    let c = folded();
    let curves = [&c[0], &c[1]];
    let (_, end) = c[0].domain();
    let line = over(&curves, 0.0, end);
    let table = ProbeTable::build(&line).unwrap();
    let limits = limits();
    let robot = LineSlowing::default();
    // the fold's rate: its angle atan(8/20) in one tick of T
    let w_fold = (8.0f64 / 20.0).atan() / limits.period_s;
    let full = plan(&line, &table, &limits, 1e6, SlowdownKind::WholeLine, &robot).unwrap();
    assert!(
        (full.angular_rad_s - w_fold).abs() < 1e-6 * w_fold,
        "{}",
        full.angular_rad_s
    );
    for kind in [SlowdownKind::WholeLine, SlowdownKind::Local] {
        match plan(&line, &table, &limits, 0.9 * w_fold, kind, &robot) {
            Err(LineError::OrientationStep {
                from_deg_s,
                to_deg_s,
                limit_deg_s,
                scale,
                ..
            }) => {
                let w_deg_s = w_fold.to_degrees();
                assert!(
                    (from_deg_s - w_deg_s).abs() < 1e-6 * w_deg_s,
                    "{kind:?}: {from_deg_s}"
                );
                assert!(
                    (to_deg_s - w_deg_s).abs() < 1e-6 * w_deg_s,
                    "{kind:?}: {to_deg_s}"
                );
                assert_eq!(limit_deg_s, (0.9 * w_fold).to_degrees());
                // found at the first cut that adds up to below 0.75: 0.9³ for the whole line
                assert!(scale > 0.6 && scale < 0.75, "{kind:?}: {scale}");
            }
            other => panic!("{kind:?}: {other:?}"),
        }
    }
}

#[test]
fn the_whole_line_rule_aims_below_the_limit_by_its_margin() {
    // a plane, the tool turned by a linked rotary θ = c·s relative to the robot's base: the
    // tool turns c rad per mm exactly, so ω = c·v on every tick of speed v, and a round asks
    // for v = (ω_max/c)·(1 − 1e-6). With V0 = ω_max/c = 50 mm/s and K = 200, two lengths
    // make the margin matter, each with L/(V0·T) = K(1 + δ):
    // - δ = ½e-6: the margin with its sign flipped (the mutants `·` → `/`, `−` → `+`) asks for
    //   V0(1 + 1e-6), which rounds to M = K cruise-and-ramp periods of L/(K·T) = V0(1 + ½e-6),
    //   over the limit, and every later round would ask for it again;
    // - δ = ½e-9: without a margin the round asks for V0 itself, and the trapezoid's count
    //   L/(V0·T) = K + 1e-7 is snapped to K (its relative 1e-9 for round-off, `ceil_tol`):
    //   L/(K·T) = V0(1 + ½e-9), again over the limit.
    // With the margin, M = 201 at L/(201·T) = 49.75 mm/s (N = 252 ticks) in one round
    let (c, v0, k, t) = (0.01, 50.0, 200.0, 0.004);
    let limits = limits();
    let w_max = c * v0;
    for (delta, asked) in [(0.5e-6, v0 * (1.0 + 1e-6)), (0.5e-9, v0)] {
        let length_mm = k * (1.0 + delta) * v0 * t;
        let curves = super::tests::plane(length_mm);
        let curves = [&curves[0], &curves[1]];
        let mut line = over(&curves, 0.0, length_mm);
        line.normal_sign = -1.0;
        let table = ProbeTable::build(&line).unwrap();
        let length = table.length_mm();
        // (1.0e-10 mm measured, the table's σ by central differences: 1/200 of the δ·L that
        // the second case turns on)
        assert!(
            (length - length_mm).abs() < 0.05 * delta * length_mm,
            "{delta}: {:e}",
            length - length_mm
        );
        let axes = LinkedAxes::turning_for_tests(length, c, (1e9, None));
        // the premise: the speed asked without the margin (or with its sign flipped) is
        // quantised to more than ω_max/c
        let without = Profile::new(length, &scaled(&limits, asked / 100.0)).unwrap();
        assert_eq!(without.n_accel + without.n_cruise, 200, "{delta}");
        assert!(
            c * without.velocity_mm_s > w_max * (1.0 + 0.4 * delta),
            "{delta}"
        );
        let p = plan_line(
            &line,
            &table,
            &limits,
            w_max,
            SlowdownKind::WholeLine,
            &LineSlowing::default(),
            Some(&axes),
        )
        .unwrap();
        assert_eq!(
            (p.profile.n_accel + p.profile.n_cruise, p.profile.n()),
            (201, 252),
            "{delta}"
        );
        let v = length / (201.0 * t);
        assert!((p.profile.velocity_mm_s - v).abs() <= 1e-12 * v);
        assert!(p.angular_rad_s <= w_max);
        assert!(
            (p.angular_rad_s - c * v).abs() <= 1e-10 * c * v,
            "{}",
            p.angular_rad_s
        );
        // the full-speed line (M = 101 or, snapped, 100) turned at c times its speed
        let full = Profile::new(length, &limits).unwrap();
        assert!((p.full_speed_angular_rad_s - c * full.velocity_mm_s).abs() < 1e-10);
    }
}
