//! Slow only where needed: `motion.slowdown = "local"` against closed forms.
//!
//! The part: three identical sections, 10 mm apart along x, each a flat of 50 mm (z = 0),
//! a convex arc of radius R = 10 mm turning the normal by 60°, and a straight tangent of
//! 50 mm. With the probe at standoff h = 20 mm the tool point follows the flat, then a circle
//! of radius ρ = R + h = 30 mm while the tool turns by 1/ρ rad per mm: under the angular
//! speed limit ω_max = 60°/s the line must slow to v = ω_max·ρ = 31.416 mm/s on the arc and
//! may run at full speed (100 mm/s) elsewhere. Every expected value here comes from that
//! geometry or from the ticks themselves, never from the summary it is compared with.

use std::fs;
use std::path::PathBuf;

mod common;

use lieplan::{Phase, Plan, PlanConfig, Scan, ScanConfig, ScanTick};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

const R_MM: f64 = 10.0;
const STANDOFF_MM: f64 = 20.0;
const FLAT_MM: f64 = 50.0;
const TURN_RAD: f64 = std::f64::consts::FRAC_PI_3;
const V_MM_S: f64 = 100.0;
const A_MM_S2: f64 = 1000.0;
const OMEGA_DEG_S: f64 = 60.0;
const PERIOD_S: f64 = 0.001;

/// Flat, arc and tangent, sampled every 0.1 mm, `section,x,y,z`.
fn bend_csv() -> String {
    let mut text = String::from("section,x,y,z\n");
    for i in 0..3 {
        let x = 10.0 * f64::from(i);
        let mut pts: Vec<(f64, f64)> = (0..500).map(|j| (-FLAT_MM + 0.1 * j as f64, 0.0)).collect();
        let n = (R_MM * TURN_RAD / 0.1).round() as usize;
        for j in 0..n {
            let th = std::f64::consts::FRAC_PI_2 - TURN_RAD * j as f64 / n as f64;
            pts.push((R_MM * th.cos(), -R_MM + R_MM * th.sin()));
        }
        let th = std::f64::consts::FRAC_PI_2 - TURN_RAD;
        let (p0, d) = (
            (R_MM * th.cos(), -R_MM + R_MM * th.sin()),
            (th.sin(), -th.cos()),
        );
        for j in 0..=500 {
            let t = 0.1 * j as f64;
            pts.push((p0.0 + d.0 * t, p0.1 + d.1 * t));
        }
        for (y, z) in pts {
            text.push_str(&format!("{i},{x},{y:?},{z:?}\n"));
        }
    }
    text
}

fn config(slowdown: &str) -> String {
    format!(
        r#"
[motion]
period_s = {PERIOD_S}
max_velocity_mm_s = {V_MM_S}
max_acceleration_mm_s2 = {A_MM_S2}
max_angular_velocity_deg_s = {OMEGA_DEG_S}
slowdown = "{slowdown}"

[sections]
points = "points.csv"
fit = "spline"

[probe]
standoff_mm = {STANDOFF_MM}
outside = {{ direction = [0.0, 0.0, 1.0] }}
x_axis = "line"

[transitions]
retract_mm = 5.0

[rotary]
point_mm = [0.0, 0.0, -100.0]
direction = [1.0, 0.0, 0.0]
limits_deg = [-90.0, 90.0]
max_velocity_deg_s = 30.0
max_acceleration_deg_s2 = 90.0
face_direction = [0.0, 0.0, 1.0]
"#
    )
}

fn scan(slowdown: &str) -> Scan {
    let dir = std::env::temp_dir().join(format!(
        "lieplan-slowdown-{}-{slowdown}",
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    fs::write(dir.join("points.csv"), bend_csv()).unwrap();
    let path: PathBuf = dir.join("scan.toml");
    let text = config(slowdown);
    fs::write(&path, &text).unwrap();
    Scan::new(&ScanConfig::parse(&text, &path).unwrap()).unwrap()
}

/// Line 0's scan ticks.
fn line0(scan: &Scan) -> Vec<ScanTick> {
    scan.ticks()
        .filter(|t| t.section == 0 && t.phase == Phase::Scan)
        .collect()
}

/// The angle between two ticks' orientations, rad, from their quaternions (2·atan2(|v|, |w|)
/// of q₀⁻¹q₁: accurate near 0, where acos of the trace is not).
fn angle_between(a: &ScanTick, b: &ScanTick) -> f64 {
    let q = |t: &ScanTick| {
        let [w, x, y, z] = t.quaternion_wxyz;
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
    };
    let d = q(a).inverse() * q(b);
    2.0 * d.imag().norm().atan2(d.w.abs())
}

/// (arc length at the tick's end, speed, angular speed) of every tick after the first.
fn speeds(ticks: &[ScanTick]) -> Vec<(f64, f64, f64)> {
    let mut s = 0.0;
    ticks
        .windows(2)
        .map(|w| {
            let d = (Vector3::from(w[1].position_mm) - Vector3::from(w[0].position_mm)).norm();
            s += d;
            let angle = angle_between(&w[0], &w[1]);
            (s, d / PERIOD_S, angle / PERIOD_S)
        })
        .collect()
}

#[test]
fn a_bend_slows_only_on_the_bend_to_omega_times_the_tool_radius() {
    let local = scan("local");
    let ticks = line0(&local);
    let omega = OMEGA_DEG_S.to_radians();
    let rho = R_MM + STANDOFF_MM;
    let v_arc = omega * rho; // 31.416 mm/s
    let arc_mm = rho * TURN_RAD;
    let sp = speeds(&ticks);
    let (mut on_arc, mut on_flat) = (0, 0);
    // where the full-speed line must start braking for the arc, and finishes accelerating
    let brake_mm = (V_MM_S * V_MM_S - v_arc * v_arc) / (2.0 * A_MM_S2);
    let ramp_mm = V_MM_S * V_MM_S / (2.0 * A_MM_S2);
    for &(s, v, w) in &sp {
        // every tick within both limits (1e-9: the ticks' own round-off)
        assert!(v <= V_MM_S * (1.0 + 1e-9), "{v} mm/s at {s} mm");
        assert!(
            w <= omega * (1.0 + 1e-9),
            "{} deg/s at {s} mm",
            w.to_degrees()
        );
        // the middle of the arc, 3 mm clear of its ends, where the interpolating spline of
        // the points has settled on the arc's curvature: at ω_max·ρ, less the quantisation's
        // σ ≥ 1 − T/duration and the spline's curvature error (2e-3 in all)
        if s > FLAT_MM + 3.0 && s < FLAT_MM + arc_mm - 3.0 {
            on_arc += 1;
            assert!(
                (v - v_arc).abs() <= 2e-3 * v_arc,
                "{v} mm/s at {s} mm on the arc, closed form {v_arc}"
            );
        }
        // the flats beyond the start's ramp and before braking (1 mm clear): full speed
        let clear = |a: f64, b: f64| s > a + 1.0 && s < b - 1.0;
        let after_arc = FLAT_MM + arc_mm;
        let end = after_arc + FLAT_MM;
        if clear(ramp_mm, FLAT_MM - brake_mm) || clear(after_arc + brake_mm, end - ramp_mm) {
            on_flat += 1;
            assert!(v >= 0.999 * V_MM_S, "{v} mm/s at {s} mm on a flat");
        }
    }
    assert!(
        on_arc > 500 && on_flat > 500,
        "{on_arc} arc and {on_flat} flat ticks"
    );

    // the whole-line rule slows everything to about ω_max·ρ: local is faster by the flats
    let whole = scan("whole-line");
    let whole_ticks = line0(&whole);
    let whole_max = speeds(&whole_ticks)
        .iter()
        .map(|x| x.1)
        .fold(0.0f64, f64::max);
    assert!(whole_max < 1.01 * v_arc, "whole-line at {whole_max} mm/s");
    let (tl, tw) = (ticks.len() as f64, whole_ticks.len() as f64);
    // closed form of the local line's duration: ramps of V/a, brakes of (V − v)/a, the
    // flats' rest at V, the arc at v. The interpolating spline does not jump from the flat's
    // curvature to the arc's: it ramps over a few of the 0.1 mm point spacings either side of
    // each junction, so the line brakes (and accelerates) up to ~0.15 mm into the arc, which
    // at these speeds moves the duration by up to ~4 ms a junction (measured 2.141 s against
    // 2.147 s): 10 ms, against the whole-line rule's 4.679 s
    let flat_cruise = 2.0 * (FLAT_MM - ramp_mm - brake_mm) / V_MM_S;
    let t_closed =
        2.0 * V_MM_S / A_MM_S2 + 2.0 * (V_MM_S - v_arc) / A_MM_S2 + flat_cruise + arc_mm / v_arc;
    let t_local = (tl - 1.0) * PERIOD_S;
    assert!(
        (t_local - t_closed).abs() <= 0.010,
        "local line {t_local} s, closed form {t_closed} s"
    );
    assert!(tw > 1.5 * tl, "whole-line {tw} ticks, local {tl}");

    // the summary names the stretch: on the arc, angular-speed binding
    let summary = local.summary();
    let slow = &summary.slowdowns[0];
    assert_eq!(slow.mode, "local");
    let stretches = &slow.local.as_ref().unwrap().stretches;
    assert_eq!(stretches.len(), 1);
    let st = &stretches[0];
    assert_eq!(st.binding, lieplan::profile::Binding::AngularSpeed);
    assert!((st.from_mm - FLAT_MM).abs() < 0.5 && (st.to_mm - FLAT_MM - arc_mm).abs() < 0.5);
}

/// examples/line-auto-slow (a fast straight pass whose wrist turn the arm cannot follow at
/// 2 m/s) with `slowdown` set.
fn line_auto_slow(slowdown: &str, max_velocity_mm_s: f64) -> Plan {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("examples/line-auto-slow/line-auto-slow.toml");
    let text = fs::read_to_string(&file).unwrap().replace(
        "max_velocity_mm_s = 2000.0",
        &format!("max_velocity_mm_s = {max_velocity_mm_s:?}\nslowdown = \"{slowdown}\""),
    );
    Plan::new(&PlanConfig::from_toml_str(&text, file.parent().unwrap()).unwrap()).unwrap()
}

/// The joint speed limit held tick by tick on the local plan (from the joints themselves),
/// the plan faster than the whole-line rule's, and within 3 % + 4T of TOPP-RA's time-optimal
/// duration along the same joint path under the same limits (tests/oracle/toppra_oracle.py;
/// PyPI `toppra`).
#[test]
fn a_joint_speed_limit_slows_locally_within_toppras_optimum() {
    let local = line_auto_slow("local", 2000.0);
    let whole = line_auto_slow("whole-line", 2000.0);
    let robot = local.setup().robot.clone().unwrap();
    let qd_max = *robot.max_joint_velocity_rad_s();
    let period = local.summary().period_s;
    let mut prev: Option<[f64; 6]> = None;
    let mut closest = f64::INFINITY;
    for tick in local.ticks() {
        let q = tick.joints_rad.unwrap();
        if let Some(p) = prev {
            for j in 0..6 {
                let step = (q[j] - p[j]).abs();
                // 1e-12: the follower's backward difference is the same subtraction
                assert!(
                    step <= qd_max[j] * period * (1.0 + 1e-12),
                    "tick {}",
                    tick.k
                );
                closest = closest.min(1.0 - step / (qd_max[j] * period));
            }
        }
        prev = Some(q);
    }
    let (t_local, t_whole) = (local.summary().duration_s, whole.summary().duration_s);
    assert!(
        t_local < 0.7 * t_whole,
        "local {t_local} s, whole-line {t_whole} s"
    );
    let slowdown = local.summary().slowdown.as_ref().expect("a local slowdown");
    assert!(!slowdown.stretches.is_empty());

    // the joint path q(s), sampled on a slow plan of the same path (the orientation is
    // interpolated at l = s/L whatever the speed, so q(s) is the same curve)
    let slow = line_auto_slow("local", 20.0);
    assert!(
        slow.summary().slowdown.is_none(),
        "20 mm/s needs no slowing"
    );
    let mut s_mm = Vec::new();
    let mut q_rad = Vec::new();
    let n = slow.len();
    for tick in slow.ticks() {
        if tick.k % 10 == 0 || tick.k as usize + 1 == n {
            s_mm.push(tick.s_mm);
            q_rad.push(tick.joints_rad.unwrap());
        }
    }
    let python = match common::python() {
        Ok(p) => p,
        Err(why) => {
            common::skip("toppra oracle", "LIEPLAN_SKIP_TOPPRA", &why);
            return;
        }
    };
    let limits = &local.setup().limits;
    let answer = common::run_oracle(
        &python,
        "tests/oracle/toppra_oracle.py",
        &serde_json::json!({
            "s_mm": s_mm,
            "q_rad": q_rad,
            "max_joint_velocity_rad_s": qd_max,
            "max_velocity_mm_s": limits.max_velocity_mm_s,
            "max_acceleration_mm_s2": limits.max_acceleration_mm_s2,
            "gridpoints": 2001,
        }),
    );
    let optimum = answer["duration_s"].as_f64().unwrap();
    eprintln!(
        "local {t_local} s, TOPP-RA {optimum} s, whole-line {t_whole} s; closest joint {closest:.2e} below its limit"
    );
    // TOPP-RA's grid solution may be a little faster than the continuous optimum (it checks
    // the limits at grid points only): the bound below it is 1 % + 2T
    assert!(
        t_local >= 0.99 * optimum - 2.0 * period,
        "local {t_local} s, TOPP-RA {optimum} s"
    );
    assert!(
        t_local <= 1.03 * optimum + 4.0 * period,
        "local {t_local} s, TOPP-RA {optimum} s"
    );
}

use lieplan::profile::{Binding, Cut, Limits, Profile, Shape, SpeedLimit};
use proptest::prelude::*;

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

proptest! {
    #![proptest_config(common::proptest_config(200))]

    /// Random speed limits along the path: on the ticks, S_0 = 0, S_N = L exactly, S never
    /// decreases, each tick's speed Δs/T is at most the highest cap on the stretch it covers
    /// (the mean of a motion that keeps every cap), its change over T at most a, and the
    /// motion no slower than the whole-line rule's (one trapezoid at the lowest cap) nor
    /// faster than the trapezoid at full speed.
    #[test]
    fn a_local_profile_keeps_every_cap_and_the_acceleration_on_its_ticks(
        l in log_uniform(0.5, 500.0),
        t in log_uniform(1e-4, 4e-3),
        v in log_uniform(5.0, 500.0),
        a in log_uniform(50.0, 20000.0),
        cuts in prop::collection::vec((0.0..1.0f64, 0.0..0.3f64, 0.02..1.0f64), 0..6),
    ) {
        let cuts: Vec<Cut> = cuts
            .iter()
            .map(|&(from, len, f)| Cut {
                from_mm: from * l,
                to_mm: (from + len).min(1.0) * l,
                cap_mm_s: f * v,
                binding: Binding::AngularSpeed,
            })
            .collect();
        let limit = SpeedLimit::uniform(l, v).unwrap().lowered(&cuts);
        let p = Profile::local(&limit, t, v, a).unwrap();
        let n = p.n();
        prop_assume!(n <= 1_000_000);
        prop_assert_eq!(p.distance_mm(0), 0.0);
        prop_assert_eq!(p.distance_mm(n), l);
        let (nodes, caps) = (limit.nodes_mm(), limit.caps_mm_s());
        let mut prev_v = 0.0;
        for k in 1..=n {
            let (s0, s1) = (p.distance_mm(k - 1), p.distance_mm(k));
            prop_assert!(s1 >= s0, "k = {}: S falls from {} to {}", k, s0, s1);
            let vk = (s1 - s0) / t;
            // the highest cap on the intervals that [s0, s1] meets
            let first = nodes.partition_point(|&x| x <= s0).saturating_sub(1);
            let last = nodes.partition_point(|&x| x < s1).max(first + 1);
            let cap = caps[first..last.min(caps.len())].iter().cloned().fold(0.0, f64::max);
            // round-off: S_k to ε·L each, over T
            let slack = 4.0 * f64::EPSILON * l / t;
            prop_assert!(vk <= cap * (1.0 + 1e-9) + slack, "k = {}: {} mm/s over cap {}", k, vk, cap);
            prop_assert!((vk - prev_v).abs() <= a * t * (1.0 + 1e-9) + 2.0 * slack,
                "k = {}: acceleration {}", k, (vk - prev_v) / t);
            prev_v = vk;
        }
        // and it comes to rest: the last tick's speed is within a·T of 0
        prop_assert!(prev_v <= a * t * (1.0 + 1e-9) + 4.0 * f64::EPSILON * l / t);
        let lowest = caps.iter().cloned().fold(f64::INFINITY, f64::min);
        let whole = Profile::new(l, &Limits::trapezoid(t, lowest, a)).unwrap();
        let full = Profile::new(l, &Limits::trapezoid(t, v, a)).unwrap();
        let Shape::Local(local) = &p.shape else { panic!("a local profile") };
        // continuous time against the trapezoids' quantised N·T: within a tick or two of them
        prop_assert!(local.continuous_duration_s() <= whole.duration_s() + 2.0 * t);
        prop_assert!(p.duration_s() >= full.duration_s() - 2.0 * t);
    }
}

proptest! {
    #![proptest_config(common::proptest_config(200))]

    /// With a jerk limit: plateaus and jerk-limited transitions. On the ticks S_0 = 0,
    /// S_N = L, S never decreases, speed within the highest cap of the stretch a tick covers,
    /// acceleration within a and jerk within j (the ticks' differences are means of the
    /// continuous motion's), and no faster than the time-optimal trapezoid under the same caps
    /// (the jerk limit can only lengthen the motion).
    #[test]
    fn a_jerk_limited_local_profile_keeps_every_limit_on_its_ticks(
        l in log_uniform(0.5, 500.0),
        t in log_uniform(5e-4, 4e-3),
        v in log_uniform(5.0, 500.0),
        a in log_uniform(50.0, 20000.0),
        j_over_a in log_uniform(5.0, 500.0),
        cuts in prop::collection::vec((0.0..1.0f64, 0.0..0.3f64, 0.02..1.0f64), 0..5),
    ) {
        let j = a * j_over_a;
        let cuts: Vec<Cut> = cuts
            .iter()
            .map(|&(from, len, f)| Cut {
                from_mm: from * l,
                to_mm: (from + len).min(1.0) * l,
                cap_mm_s: f * v,
                binding: Binding::AngularSpeed,
            })
            .collect();
        let limit = SpeedLimit::uniform(l, v).unwrap().lowered(&cuts);
        let limits = Limits { period_s: t, max_velocity_mm_s: v, max_acceleration_mm_s2: a, max_jerk_mm_s3: Some(j) };
        let p = Profile::local_limited(&limit, &limits).unwrap();
        let n = p.n();
        prop_assume!(n <= 500_000);
        prop_assert_eq!(p.distance_mm(0), 0.0);
        prop_assert_eq!(p.distance_mm(n), l);
        let (nodes, caps) = (limit.nodes_mm(), limit.caps_mm_s());
        let (mut prev_v, mut prev_a) = (0.0, 0.0);
        // round-off: S_k to ε·L each, over T, T² and T³
        let eps = 4.0 * f64::EPSILON * l;
        for k in 1..=n + 1 {
            let (s0, s1) = (p.distance_mm(k - 1), p.distance_mm(k));
            prop_assert!(s1 >= s0);
            let vk = (s1 - s0) / t;
            if k <= n {
                let first = nodes.partition_point(|&x| x <= s0).saturating_sub(1);
                let last = nodes.partition_point(|&x| x < s1).max(first + 1);
                let cap = caps[first..last.min(caps.len())].iter().cloned().fold(0.0, f64::max);
                prop_assert!(vk <= cap * (1.0 + 1e-9) + eps / t, "k = {}: {} over {}", k, vk, cap);
            }
            let ak = (vk - prev_v) / t;
            prop_assert!(ak.abs() <= a * (1.0 + 1e-9) + 2.0 * eps / (t * t), "k = {}: a = {}", k, ak);
            let jk = (ak - prev_a) / t;
            prop_assert!(jk.abs() <= j * (1.0 + 1e-9) + 4.0 * eps / (t * t * t), "k = {}: j = {} > {}", k, jk, j);
            prev_v = vk;
            prev_a = ak;
        }
        let optimal = Profile::local(&limit, t, v, a).unwrap();
        let Shape::Local(ours) = &p.shape else { panic!("a local profile") };
        let Shape::Local(opt) = &optimal.shape else { panic!("a local profile") };
        prop_assert!(ours.continuous_duration_s() >= opt.continuous_duration_s() * (1.0 - 1e-9));
    }
}

/// examples/blade-scan with the local slowdown (its default): on every scan tick, from the
/// ticks themselves, the probe's speed along its path within v, its change within a·T, and
/// the tool's angular speed relative to the part within ω_max; and the slowed lines run
/// faster than the whole-line rule's somewhere (they are not uniformly slowed).
#[test]
fn the_example_blade_scan_keeps_every_line_limit_tick_by_tick() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let scan =
        Scan::new(&ScanConfig::read(root.join("examples/blade-scan/blade-scan.toml")).unwrap())
            .unwrap();
    let limits = scan.setup().limits;
    let (v, a, t) = (
        limits.max_velocity_mm_s,
        limits.max_acceleration_mm_s2,
        limits.period_s,
    );
    let omega = scan.setup().max_angular_velocity_rad_s;
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let (mut checked, mut worst_w, mut worst_v) = (0, 0.0f64, 0.0f64);
    let mut prev_speed: Option<f64> = None;
    for w in ticks.windows(2) {
        if w[0].phase != Phase::Scan || w[1].phase != Phase::Scan || w[0].section != w[1].section {
            prev_speed = None;
            continue;
        }
        let d = (Vector3::from(w[1].position_mm) - Vector3::from(w[0].position_mm)).norm();
        let speed = d / t;
        let turn = angle_between(&w[0], &w[1]) / t;
        // the probe's chord is shorter than its arc (κ²s³/24 < 1e-6 mm): within the limit, and
        // 1e-9 relative for the round-off of positions of ~300 mm
        assert!(speed <= v * (1.0 + 1e-9), "tick {}: {speed} mm/s", w[1].k);
        assert!(
            turn <= omega * (1.0 + 1e-9),
            "tick {}: {} deg/s",
            w[1].k,
            turn.to_degrees()
        );
        if let Some(p) = prev_speed {
            // chord against arc changes the step by < 1e-6 mm: 1e-6/T² of slack on a·T
            assert!(
                (speed - p).abs() <= a * t + 1e-6 / t,
                "tick {}: acceleration {}",
                w[1].k,
                (speed - p) / t
            );
        }
        prev_speed = Some(speed);
        worst_w = worst_w.max(turn);
        worst_v = worst_v.max(speed);
        checked += 1;
    }
    assert!(checked > 10_000, "{checked} scan ticks");
    // slowed only where needed: a slowed line still reaches 99 % of v somewhere (its
    // quantisation σ = t_c/(N·T) ≥ 1 − T/t_c costs at most 0.5 % on these ~1 s lines at T =
    // 4 ms; the whole-line rule's slowed lines peak at 0.903-0.991 of v)
    let slowed: Vec<(i64, f64)> = scan
        .summary()
        .slowdowns
        .iter()
        .map(|s| (s.section, s.speed_scale))
        .collect();
    assert!(!slowed.is_empty());
    for (id, slowest) in slowed {
        // and slower than 0.9 of v on its slowed stretch: both on one line, so not uniform
        assert!(
            slowest < 0.9,
            "section {id}: slowest stretch at {slowest} of v"
        );
        let fastest = ticks
            .windows(2)
            .filter(|w| w[0].section == id && w[1].section == id)
            .filter(|w| w[0].phase == Phase::Scan && w[1].phase == Phase::Scan)
            .map(|w| (Vector3::from(w[1].position_mm) - Vector3::from(w[0].position_mm)).norm() / t)
            .fold(0.0f64, f64::max);
        assert!(fastest > 0.99 * v, "section {id}: at most {fastest} mm/s");
    }
    eprintln!(
        "{checked} scan ticks: largest {} deg/s, {worst_v} mm/s",
        worst_w.to_degrees()
    );
}

/// examples/blade-scan with an s-curve (`max_jerk_mm_s3 = 5000`) in `slowdown` = "local" and
/// "whole-line". The local rule's jerk-limited plateaus are not time-optimal (a slow stretch is
/// crossed at its lowest cap), so a slowed line takes the shorter of the two rules' plans
/// (`scan::line::plan_line`): in local mode no line has more ticks than in whole-line mode,
/// a line planned by the whole-line rule has exactly its ticks, and of the 9 slowed lines 7 take
/// the whole-line plan (the local one has 1-5 more ticks on each) and 2 the local one (one tick
/// fewer each). Without the comparison the scan took 129.304 s instead of 129.216 s.
#[test]
fn with_a_jerk_limit_each_slowed_line_takes_the_shorter_rule() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let file = root.join("examples/blade-scan/blade-scan.toml");
    let text = fs::read_to_string(&file).unwrap();
    let scan = |slowdown: &str| {
        let edited = text.replacen(
            "max_acceleration_mm_s2 = 500.0\n",
            &format!(
                "max_acceleration_mm_s2 = 500.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 5000.0\nslowdown = \"{slowdown}\"\n"
            ),
            1,
        );
        assert_ne!(edited, text);
        Scan::new(&ScanConfig::parse(&edited, &file).unwrap()).unwrap()
    };
    let (local, whole) = (scan("local"), scan("whole-line"));
    let (ls, ws) = (local.summary(), whole.summary());
    assert_eq!(ls.per_line.len(), ws.per_line.len());
    let mode = |id: i64| {
        ls.slowdowns
            .iter()
            .find(|s| s.section == id)
            .map(|s| s.mode)
    };
    let (mut by_whole, mut by_local) = (0, 0);
    for (l, w) in ls.per_line.iter().zip(&ws.per_line) {
        assert_eq!(l.section, w.section);
        assert!(
            l.ticks <= w.ticks,
            "section {}: {} > {} ticks",
            l.section,
            l.ticks,
            w.ticks
        );
        match mode(l.section) {
            Some("whole-line") => {
                assert_eq!(l.ticks, w.ticks, "section {}", l.section);
                by_whole += 1;
            }
            Some("local") => by_local += 1,
            Some(other) => panic!("{other}"),
            None => assert_eq!(l.ticks, w.ticks, "section {} not slowed", l.section),
        }
    }
    assert_eq!((by_whole, by_local), (7, 2));
    assert!(
        ls.duration_s <= ws.duration_s,
        "{} > {}",
        ls.duration_s,
        ws.duration_s
    );
}
