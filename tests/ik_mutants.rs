//! The closed-form IK fast path (src/robot/ik.rs) seen from outside, written against the
//! mutants cargo-mutants left alive (docs/mutation.md): the follower's answer is checked
//! against the joints that generated the poses, the fast path must not fall back to rs-opw on
//! a clearly regular path (a wrong fast answer is caught by the FK check and silently replaced,
//! so only `ik_fallback_ticks` shows it), and the configuration labels against their
//! definitions computed here from the OPW parameters.
//!
//! Tolerances: positions O(1e3) mm through a few dozen flops give ~1e-12 mm and ~1e-15 rad of
//! round-off; joints are compared to 1e-9 rad (as tests/robot.rs does), far below the 1e-3 rad
//! per tick that the paths move and far above round-off.

use lieplan::{
    config::RobotConfig,
    testing::robot::{Configuration, Robot, RobotError},
};
use nalgebra::{Rotation3, Vector3};
use serde::Deserialize;

#[derive(Deserialize)]
struct Top {
    robot: RobotConfig,
}

/// (name, opw inline table) of three geometries that exercise every term of the closed form:
/// a1 ≠ 0 with a2 < 0 (irb2400_10), b ≠ 0 with a1 = a2 = 0 (staubli_tx40), and sign
/// corrections with an offset on J2 (kuka_kr6_r700_sixx), the parameters of rs-opw's presets.
const GEOMETRIES: [(&str, &str); 3] = [
    (
        "irb2400_10",
        "{ a1_mm = 100.0, a2_mm = -135.0, b_mm = 0.0, c1_mm = 615.0, c2_mm = 705.0, c3_mm = 755.0, \
         c4_mm = 85.0, offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 0.0], \
         sign_corrections = [1, 1, 1, 1, 1, 1] }",
    ),
    (
        "staubli_tx40",
        "{ a1_mm = 0.0, a2_mm = 0.0, b_mm = 35.0, c1_mm = 320.0, c2_mm = 225.0, c3_mm = 225.0, \
         c4_mm = 65.0, offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 0.0], \
         sign_corrections = [1, 1, 1, 1, 1, 1] }",
    ),
    (
        "kuka_kr6_r700_sixx",
        "{ a1_mm = 25.0, a2_mm = -35.0, b_mm = 0.0, c1_mm = 400.0, c2_mm = 315.0, c3_mm = 365.0, \
         c4_mm = 80.0, offsets_deg = [0.0, -90.0, 0.0, 0.0, 0.0, 0.0], \
         sign_corrections = [-1, 1, 1, -1, 1, -1] }",
    ),
];

/// A robot of `opw` with base = platform, tool = flange, wide limits (so no limit interferes)
/// and the first tick started near `initial_rad`.
fn robot(opw: &str, initial_rad: &[f64; 6]) -> Robot {
    let deg = initial_rad.map(f64::to_degrees);
    let text = format!(
        "[robot]\nopw = {opw}\ninitial_joints_deg = {deg:?}\n\
         joint_limits_deg = [[-720.0, 720.0], [-720.0, 720.0], [-720.0, 720.0], [-720.0, 720.0], \
         [-720.0, 720.0], [-720.0, 720.0]]\n\
         max_joint_velocity_deg_s = [1e6, 1e6, 1e6, 1e6, 1e6, 1e6]\n"
    );
    let top: Top = toml::from_str(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
    Robot::from_config(&top.robot).expect("robot")
}

/// Joint path q(k) = q0 + k·δ with δ of 1e-3 rad per tick on every joint (signs mixed), as tool
/// poses by rs-opw's FK.
fn drift(q0: &[f64; 6], k: u64) -> [f64; 6] {
    const D: [f64; 6] = [1e-3, -1e-3, 0.7e-3, 1e-3, -0.5e-3, 1e-3];
    std::array::from_fn(|j| q0[j] + k as f64 * D[j])
}

/// Follows `n` ticks of the drift from `q0` and returns the checks, asserting on the way that
/// every tick's joints are the generating ones.
fn follow(robot: &Robot, q0: &[f64; 6], n: u64, what: &str) -> lieplan::summary::RobotChecks {
    let mut f = robot.follower(1e-3).expect("follower");
    for k in 0..=n {
        let q = drift(q0, k);
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let s = f.step(k, k as f64 * 1e-3, &p, &r).expect("reachable");
        for (j, (got, want)) in s.q.iter().zip(&q).enumerate() {
            assert!(
                (got - want).abs() < 1e-9,
                "{what}, tick {k}, joint {}: {got} vs {want}",
                j + 1
            );
        }
    }
    f.finish()
}

/// All eight closed-form branches of three geometries: the follower started on a branch stays
/// on it, tick by tick equal to the joints that generated the poses, with no tick handed to
/// rs-opw (the poses are clear of every singularity: the wrist bent by ~1 rad, the wrist centre
/// far from J1's axis and from J2, the arm neither stretched nor folded), and each branch
/// carries its own configuration label.
#[test]
fn the_fast_path_follows_all_eight_branches_without_falling_back() {
    // Start joints per geometry with the wrist centre close enough to J1's axis that the back
    // shoulder reaches too (8 solutions).
    let starts = [
        [0.4, 0.3, 0.2, 0.5, 1.0, -0.3],
        [0.4, -0.2, 0.9, 0.5, 1.0, -0.3],
        [0.4, -1.0, -0.5, 0.5, 1.0, -0.3],
    ];
    for ((name, opw), q0) in GEOMETRIES.into_iter().zip(starts) {
        let probe = robot(opw, &q0);
        let (p, r) = probe.forward_tool(&q0).expect("fk");
        let all = probe.solutions(&p, &r);
        assert_eq!(all.len(), 8, "{name}: 8 solutions");
        let mut labels = Vec::new();
        for s in &all {
            let rb = robot(opw, s);
            let c = follow(&rb, s, 60, name);
            let label = rb.configuration(s);
            assert_eq!(c.ik_fallback_ticks, 0, "{name} {label:?}: {c:?}");
            assert_eq!(c.branch_changes, 0, "{name} {label:?}");
            assert_eq!(c.initial_configuration, Some(label), "{name}");
            assert!(c.fk_within_tolerance, "{name}: {c:?}");
            labels.push((label.shoulder, label.elbow, label.wrist));
        }
        labels.sort();
        labels.dedup();
        assert_eq!(labels.len(), 8, "{name}: 8 distinct labels {labels:?}");
        assert!(labels
            .iter()
            .all(|(s, e, w)| s.abs() == 1 && e.abs() == 1 && w.abs() == 1));
    }
}

/// The configuration labels by their definitions (module docs of ik.rs), computed here from
/// the OPW parameters by a chain of elementary transforms, not by the library's formula:
/// shoulder = sign of the wrist centre's x in the frame turned by θ1, elbow = sign of
/// sin(θ3 + ψ3) with ψ3 = atan2(a2, c3), wrist = sign of sin θ5; θ = q·sign − offset.
/// Values are kept a clear distance from 0 (|x| > 1 mm, |sin| > 1e-3), and exactly on a
/// boundary the label is 0.
#[test]
fn configuration_labels_match_their_definitions() {
    for (name, opw) in GEOMETRIES {
        let rb = robot(opw, &[0.0; 6]);
        let o = rb.params_summary().opw;
        let theta = |q: &[f64; 6], j: usize| {
            q[j] * f64::from(o.sign_corrections[j]) - o.offsets_deg[j].to_radians()
        };
        let psi3 = o.a2_mm.atan2(o.c3_mm);
        let sign = |x: f64| if x > 0.0 { 1i8 } else { -1i8 };
        let mut checked = 0;
        for i in 0..400u32 {
            // a deterministic spread of joints over (−π, π)
            let q: [f64; 6] = std::array::from_fn(|j| {
                let u = ((i as f64 + 1.0) * (0.618_033_988_75 + 0.1 * j as f64)).fract();
                (2.0 * u - 1.0) * 3.1
            });
            // wrist centre in the frame turned by θ1: the planar chain of J2, J3 (OPW Fig. 1)
            let (t2, t3) = (theta(&q, 1), theta(&q, 2));
            let x = o.a1_mm
                + o.c2_mm * t2.sin()
                + o.a2_mm * (t2 + t3).cos()
                + o.c3_mm * (t2 + t3).sin();
            let elbow = (t3 + psi3).sin();
            let wrist = theta(&q, 4).sin();
            if x.abs() < 1.0 || elbow.abs() < 1e-3 || wrist.abs() < 1e-3 {
                continue;
            }
            let want = Configuration {
                shoulder: sign(x),
                elbow: sign(elbow),
                wrist: sign(wrist),
            };
            assert_eq!(rb.configuration(&q), want, "{name}: q = {q:?}");
            checked += 1;
        }
        assert!(checked > 300, "{name}: only {checked} checked");
        // exactly on the wrist boundary (θ5 = 0) and on the elbow boundary (θ3 = −ψ3)
        let mut q = [0.3, 0.2, 0.1, 0.4, 0.0, 0.5];
        q[4] = o.offsets_deg[4].to_radians() * f64::from(o.sign_corrections[4]);
        assert_eq!(rb.configuration(&q).wrist, 0, "{name}");
        q[2] = (o.offsets_deg[2].to_radians() - psi3) * f64::from(o.sign_corrections[2]);
        assert_eq!(rb.configuration(&q).elbow, 0, "{name}");
    }
}

/// The wrist pole on a path: J5 goes from 0.2 rad to −0.2 rad in 400 ticks and is exactly 0 at
/// tick 200 (0.2 − 0.4·0.5 is exact in binary). Only that tick has |sin θ5| below the fast
/// path's 1e-6 (neighbours are 1e-3 away), so exactly one tick goes to rs-opw.
#[test]
fn exactly_the_pole_tick_falls_back() {
    let (_, opw) = GEOMETRIES[0];
    let joints = |k: u64| {
        let s = k as f64 / 400.0;
        [
            0.3 + 0.2 * s,
            0.35,
            0.2,
            0.4 + 0.3 * s,
            0.2 - 0.4 * s,
            -0.5 + 0.2 * s,
        ]
    };
    let rb = robot(opw, &joints(0));
    let mut f = rb.follower(0.01).expect("follower");
    for k in 0..=400u64 {
        let (p, r) = rb.forward_tool(&joints(k)).expect("fk");
        f.step(k, k as f64 * 0.01, &p, &r).expect("reachable");
    }
    let c = f.finish();
    assert_eq!(c.ik_fallback_ticks, 1, "{c:?}");
    assert_eq!(c.min_abs_q5_tick, Some(200));
}

/// differs_from and or_earlier over every pair of indicator values, against their definitions:
/// two labels differ when some indicator is +1 in one and −1 in the other (0 matches both);
/// or_earlier takes each 0 from the earlier label.
#[test]
fn configuration_algebra_over_every_pair() {
    let values = [-1i8, 0, 1];
    let mut all = Vec::new();
    for s in values {
        for e in values {
            for w in values {
                all.push(Configuration {
                    shoulder: s,
                    elbow: e,
                    wrist: w,
                });
            }
        }
    }
    let clash = |a: i8, b: i8| (a == 1 && b == -1) || (a == -1 && b == 1);
    for a in &all {
        for b in &all {
            let want =
                clash(a.shoulder, b.shoulder) || clash(a.elbow, b.elbow) || clash(a.wrist, b.wrist);
            assert_eq!(a.differs_from(b), want, "{a:?} vs {b:?}");
            let pick = |x: i8, y: i8| if x == 0 { y } else { x };
            assert_eq!(
                a.or_earlier(b),
                Configuration {
                    shoulder: pick(a.shoulder, b.shoulder),
                    elbow: pick(a.elbow, b.elbow),
                    wrist: pick(a.wrist, b.wrist),
                },
                "{a:?} after {b:?}"
            );
        }
    }
}

/// The unreachable message's detail, against the geometry computed here: wrist centre
/// c = p − c4·ẑ (base = platform, tool = flange), ρ = √(c_x² + c_y² − b²) its distance from J1's
/// axis in the plane of the arm, |(ρ ∓ a1, c_z − c1)| its distance from J2 on the front and back
/// shoulder, and the reach |c2 − κ| … c2 + κ with κ = |(a2, c3)|. Two geometries, one with
/// b ≠ 0 (staubli_tx40) so that the b² term counts. Printed to 3 decimals, as the message does:
/// the values are sums of a few products of numbers below 1e4, far from a rounding tie.
#[test]
fn the_unreachable_detail_is_the_reach_geometry() {
    let r = lieplan::so3::from_euler_xyz(std::f64::consts::PI, 0.2, 0.3);
    for ((name, opw), p) in GEOMETRIES[..2].iter().zip([
        Vector3::new(2400.0, 100.0, 700.0),
        Vector3::new(700.0, -250.0, 500.0),
    ]) {
        let rb = robot(opw, &[0.0; 6]);
        let o = rb.params_summary().opw;
        let mut f = rb.follower(1e-3).expect("follower");
        let detail = match f.step(0, 0.0, &p, &r) {
            Err(RobotError::Unreachable { detail, .. }) => detail,
            other => panic!("{name}: expected out of reach, got {other:?}"),
        };
        let c = p - r * Vector3::z() * o.c4_mm;
        let rho = (c.x * c.x + c.y * c.y - o.b_mm * o.b_mm).sqrt();
        let dz = c.z - o.c1_mm;
        let kappa = o.a2_mm.hypot(o.c3_mm);
        let want = format!(
            "the wrist centre ({:.3}, {:.3}, {:.3}) mm in the base frame is {:.3} mm from J2 \
             (front) and {:.3} mm (back); the arm reaches from {:.3} to {:.3} mm",
            c.x,
            c.y,
            c.z,
            (rho - o.a1_mm).hypot(dz),
            (rho + o.a1_mm).hypot(dz),
            (o.c2_mm - kappa).abs(),
            o.c2_mm + kappa
        );
        assert_eq!(detail, want, "{name}");
    }
}

/// The fast path's shoulder-singularity band: it declines when the wrist centre is within
/// 1e-6·S of J1's axis (S = |a1| + |a2| + |b| + |c1| + |c2| + |c3| + |c4|, the robot's size;
/// ARM_SINGULAR_REL in ik.rs) and answers outside it. A pose at 0.97e-6·S must go to rs-opw, one
/// at 1.05e-6·S must not (the distances are ~2 mm·1e-3, placed to ~1e-12 mm: far from the
/// band's edge). For b ≠ 0 the distance is ρ = √(c_x² + c_y² − b²), the offset of the wrist
/// centre in the plane of the arm.
#[test]
fn the_shoulder_singularity_band_scales_with_the_robot() {
    let r = lieplan::so3::from_euler_xyz(2.8, 0.3, -0.4);
    for (name, opw) in GEOMETRIES[..2].iter() {
        let rb = robot(opw, &[0.0; 6]);
        let o = rb.params_summary().opw;
        let size = [o.a1_mm, o.a2_mm, o.b_mm, o.c1_mm, o.c2_mm, o.c3_mm, o.c4_mm]
            .iter()
            .map(|v| v.abs())
            .sum::<f64>();
        // wrist centre 300 mm above J2 and ρ from the axis; the flange c4 further along ẑ
        let pose = |rho: f64| {
            let c = Vector3::new((rho * rho + o.b_mm * o.b_mm).sqrt(), 0.0, o.c1_mm + 300.0);
            c + r * Vector3::z() * o.c4_mm
        };
        for (rel, fallbacks) in [(0.97e-6, 1), (1.05e-6, 0)] {
            let p = pose(rel * size);
            let mut f = rb.follower(1e-3).expect("follower");
            f.step(0, 0.0, &p, &r).expect("tick 0");
            f.step(1, 1e-3, &p, &r).expect("tick 1");
            let c = f.finish();
            assert_eq!(c.ik_fallback_ticks, fallbacks, "{name} at {rel:e}·S: {c:?}");
        }
    }
}

/// The labels' round-off band: |sin θ5| ≤ 64 ulps counts as on the boundary (0), twice that is
/// a side. sin(2⁻⁴⁶) rounds to 2⁻⁴⁶ = 64·ε exactly (the cubic term is 2⁻⁹² relative).
#[test]
fn the_wrist_label_has_a_64_ulp_band() {
    let (_, opw) = GEOMETRIES[0]; // no offset or sign on J5: θ5 = q5
    let rb = robot(opw, &[0.0; 6]);
    let band = 64.0 * f64::EPSILON;
    let at = |q5: f64| rb.configuration(&[0.3, 0.2, 0.1, 0.4, q5, 0.5]).wrist;
    assert_eq!((at(band), at(-band), at(0.0)), (0, 0, 0));
    assert_eq!((at(2.0 * band), at(-2.0 * band)), (1, -1));
}

/// The shoulder label's band scales with the robot: the wrist centre on J1's axis to round-off
/// (|x| ≤ 64 ulps·S in the frame turned by θ1) is 0. irb2400_10 with θ2 = 0 and
/// sin(θ3 + ψ3) = −a1/κ puts it there (x = a1 + κ·sin(θ3 + ψ3) computes to ~1e-13 mm, far
/// inside 64ε·S = 3.4e-11 mm); 1 mm either way of the axis is a side.
#[test]
fn the_shoulder_label_is_zero_on_the_axis_to_round_off() {
    let (_, opw) = GEOMETRIES[0];
    let rb = robot(opw, &[0.0; 6]);
    let o = rb.params_summary().opw;
    let kappa = o.a2_mm.hypot(o.c3_mm);
    let psi3 = o.a2_mm.atan2(o.c3_mm);
    let q_for = |x: f64| {
        // θ2 = 0, θ3 = asin((x − a1)/κ) − ψ3, user q3 = θ3 + offset (sign +1)
        let t3 = ((x - o.a1_mm) / kappa).asin() - psi3;
        [0.2, 0.0, t3 + o.offsets_deg[2].to_radians(), 0.4, 0.8, 0.5]
    };
    let on_axis = q_for(0.0);
    let x = o.a1_mm + kappa * (on_axis[2] - o.offsets_deg[2].to_radians() + psi3).sin();
    assert!(x.abs() < 64.0 * f64::EPSILON * 2395.0, "x = {x:e}");
    assert_eq!(rb.configuration(&on_axis).shoulder, 0, "x = {x:e}");
    assert_eq!(rb.configuration(&q_for(1.0)).shoulder, 1);
    assert_eq!(rb.configuration(&q_for(-1.0)).shoulder, -1);
}

/// The wrist bend reported by the follower is min(|θ5|, π − |θ5|): at q5 = 3.1 rad (θ5 = q5 on
/// irb2400_10) it is π − 3.1 = 2.38°, below the default 5° threshold, so every tick is singular;
/// at q5 = 0.5 rad it is 0.5 rad. Degrees of a difference of two numbers near π: 1e-12.
#[test]
fn the_wrist_bend_folds_at_pi() {
    let (_, opw) = GEOMETRIES[0];
    for (q5, bend_rad, singular) in [(3.1, std::f64::consts::PI - 3.1, 11), (0.5, 0.5, 0)] {
        let q = [0.3, 0.35, 0.2, 0.4, q5, -0.5];
        let rb = robot(opw, &q);
        let mut f = rb.follower(1e-3).expect("follower");
        for k in 0..=10u64 {
            let (p, r) = rb.forward_tool(&q).expect("fk");
            f.step(k, k as f64 * 1e-3, &p, &r).expect("reachable");
        }
        let c = f.finish();
        let min = c.min_abs_q5_deg.expect("ticks");
        assert!(
            (min - bend_rad.to_degrees()).abs() < 1e-12,
            "q5 = {q5}: {min}"
        );
        assert_eq!(c.singular_ticks, singular, "q5 = {q5}: {c:?}");
    }
}

/// The flange of `opw` with the tool orientation `r` that puts the wrist centre `rho_mm` from
/// J1's axis (at an azimuth of 0.6 rad) and `dz_mm` above J2.
fn flange(opw: &str, r: &Rotation3<f64>, rho_mm: f64, dz_mm: f64) -> Vector3<f64> {
    let o = robot(opw, &[0.0; 6]).params_summary().opw;
    let phi = 0.6f64;
    Vector3::new(rho_mm * phi.cos(), rho_mm * phi.sin(), o.c1_mm + dz_mm)
        + r * Vector3::z() * o.c4_mm
}

/// Two ticks of `opw` with the tool orientation `r`, the flange at `pa` and then at `pb`,
/// followed from the back-shoulder solution at `pa` (so that at `pb` the back shoulder,
/// nearest the previous J1, is tried first): the checks, and the joints at `pb`.
fn from_the_back_shoulder(
    opw: &str,
    r: &Rotation3<f64>,
    pa: &Vector3<f64>,
    pb: &Vector3<f64>,
) -> (lieplan::summary::RobotChecks, [f64; 6]) {
    let probe = robot(opw, &[0.0; 6]);
    let back = probe
        .solutions(pa, r)
        .into_iter()
        .find(|q| probe.configuration(q).shoulder == -1)
        .expect("a back-shoulder solution");
    let rb = robot(opw, &back);
    let mut f = rb.follower(1e-3).expect("follower");
    f.step(0, 0.0, pa, r).expect("tick 0");
    let q = f.step(1, 1e-3, pb, r).expect("tick 1").q;
    (f.finish(), q)
}

/// A shoulder out of reach is skipped, not declined. Tick 0 puts the arm on the back shoulder
/// (irb2400_10, wrist centre 300 mm from J1's axis); tick 1 pushes the wrist centre out to
/// 1450 mm, where the back shoulder's J2 distance ρ + a1 = 1550 mm exceeds the reach
/// c2 + κ = 1472 mm while the front's ρ − a1 = 1350 mm does not. The back shoulder, nearest the
/// previous J1, is tried first and found out of reach; the fast path must go on to the front
/// shoulder (a branch change) rather than hand the tick to rs-opw.
#[test]
fn a_shoulder_out_of_reach_is_skipped_not_declined() {
    let (_, opw) = GEOMETRIES[0];
    let r = lieplan::so3::from_euler_xyz(2.8, 0.3, -0.4);
    let (pa, pb) = (flange(opw, &r, 300.0, 300.0), flange(opw, &r, 1450.0, 0.0));
    let (c, _) = from_the_back_shoulder(opw, &r, &pa, &pb);
    assert_eq!(c.initial_configuration.map(|c| c.shoulder), Some(-1));
    assert_eq!(c.branch_changes, 1, "{c:?}");
    assert_eq!(c.ik_fallback_ticks, 0, "{c:?}");
}

/// The back shoulder stretched past its reach by round-off only: the law of cosines gives
/// cos = 1 + 5e-10 (the J2 distance 1.8e-7 mm beyond c2 + κ), inside the 1e-9 band
/// (REACH_EDGE_BAND in ik.rs) where the fast path does not decide between "stretched" and
/// "out of reach" and hands the tick to rs-opw, though the front shoulder is in reach. Beyond
/// the band (the test above) that shoulder is skipped; on the follower's side the two differ
/// only in `ik_fallback_ticks`.
#[test]
fn a_shoulder_stretched_past_reach_by_round_off_falls_back() {
    let (_, opw) = GEOMETRIES[0];
    let r = lieplan::so3::from_euler_xyz(2.8, 0.3, -0.4);
    let o = robot(opw, &[0.0; 6]).params_summary().opw;
    let kappa = o.a2_mm.hypot(o.c3_mm);
    let cos = 1.0 + 5e-10;
    let d = (o.c2_mm * o.c2_mm + kappa * kappa + 2.0 * o.c2_mm * kappa * cos).sqrt();
    assert!(d - (o.c2_mm + kappa) > 1e-7 && d - (o.c2_mm + kappa) < 3e-7);
    let (pa, pb) = (
        flange(opw, &r, 300.0, 300.0),
        flange(opw, &r, d - o.a1_mm, 0.0),
    );
    // (tick 1 is reached: rs-opw answers it)
    let (c, _) = from_the_back_shoulder(opw, &r, &pa, &pb);
    assert_eq!(c.ik_fallback_ticks, 1, "{c:?}");
    assert!(c.fk_within_tolerance, "{c:?}");
}

/// Exactly at full stretch the fast path answers: with a2 = 0 (so κ = c3) and the wrist centre
/// at (−ρ, 0, c1), ρ = 1360 mm on the x axis, every number is an integer and the law of
/// cosines gives
/// cos = (1460² − 705² − 755²)/(2·705·755) = 1 exactly; the stretched arm (the elbow straight,
/// the edge of reach itself) is a valid answer, and only |cos| > 1 is left to the band.
#[test]
fn a_shoulder_exactly_at_full_stretch_is_answered_by_the_fast_path() {
    let opw = "{ a1_mm = 100.0, a2_mm = 0.0, b_mm = 0.0, c1_mm = 615.0, c2_mm = 705.0, \
               c3_mm = 755.0, c4_mm = 85.0, offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 0.0], \
               sign_corrections = [1, 1, 1, 1, 1, 1] }";
    // the tool's z straight down (a half turn about x, written exactly): the wrist centre is
    // the flange + 85 mm in z, and the wrist bent by a right angle at full stretch
    let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0,
    ));
    // the back shoulder's J2 distance ρ + a1 = 1460 = c2 + c3 at ρ = 1360
    let (pa, pb) = (
        Vector3::new(-300.0, 200.0, 800.0),
        Vector3::new(-1360.0, 0.0, 530.0),
    );
    let (c, q) = from_the_back_shoulder(opw, &r, &pa, &pb);
    let (p, _) = robot(opw, &[0.0; 6]).forward_tool(&q).expect("fk");
    assert!((p - pb).norm() < 1e-9, "{p} vs {pb}");
    assert_eq!(c.ik_fallback_ticks, 0, "{c:?}");
    assert!(c.fk_within_tolerance, "{c:?}");
}

/// Near the wrist pole but not on it: |sin θ5| = 5e-7, inside the fast path's 1e-6 band
/// (WRIST_POLE_SIN in ik.rs), goes to rs-opw even though a closed-form answer would still pass
/// the FK check there (its J4 error is ~ε/5e-7 ≈ 4e-10 rad, below the 1e-9 rad tolerance).
#[test]
fn a_tick_inside_the_wrist_pole_band_falls_back() {
    let (_, opw) = GEOMETRIES[0];
    let q = |q5: f64| [0.3, 0.35, 0.2, 0.4, q5, -0.5];
    let rb = robot(opw, &q(0.01));
    let mut f = rb.follower(1e-2).expect("follower");
    for (k, q5) in [(0u64, 0.01), (1, 5e-7), (2, 0.01)] {
        let (p, r) = rb.forward_tool(&q(q5)).expect("fk");
        f.step(k, k as f64 * 1e-2, &p, &r).expect("reachable");
    }
    let c = f.finish();
    assert_eq!(c.ik_fallback_ticks, 1, "{c:?}");
    assert!(c.fk_within_tolerance, "{c:?}");
}
