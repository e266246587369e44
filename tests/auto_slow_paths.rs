//! Paths no other test reaches: auto_slow's failure paths and the joint acceleration
//! limits, end to end through `Plan::new`, each refusal compared with what the plan's own
//! joints (`Plan::ticks`) say, re-derived here.
//!
//! Not reachable, by construction, and so deleted: the advice "auto_slow could not remove it"
//! (was src/planner/verdict.rs). `find_speed_scale` returns only a scale whose dry run had no
//! violation, and `find_local_profile` only a profile whose dry run had none (or the former's);
//! `Core::new` then plans exactly that profile (`Profile::new(length, scaled(limits, s))`, the
//! same call, or the very value) through the same stepper with the robot following the same
//! (primary) interpolator, which is deterministic; a position limit is refused inside the
//! search with "slowing down cannot help". So the verdict after auto_slow never sees a rate
//! violation.

use std::path::{Path, PathBuf};

use lieplan::{Plan, PlanConfig};

fn example(name: &str) -> (String, PathBuf) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
    (text, dir)
}

fn plan(text: &str, dir: &Path) -> Result<Plan, lieplan::PlanError> {
    Plan::new(&PlanConfig::from_toml_str(text, dir)?)
}

/// Every tick's joints, rad.
fn joints(plan: &Plan) -> Vec<[f64; 6]> {
    let q: Vec<[f64; 6]> = plan.ticks().map(|t| t.joints_rad.unwrap()).collect();
    assert_eq!(q.len(), plan.len());
    q
}

/// Backward differences as the follower defines them (docs: qd_0 = 0, qdd_1 = qd_1/T), from
/// the joints alone: (qd, qdd) per tick, rad/s and rad/s².
fn rates(q: &[[f64; 6]], period: f64) -> Vec<([f64; 6], [f64; 6])> {
    let mut out = Vec::with_capacity(q.len());
    let mut prev_qd = [0.0; 6];
    for k in 0..q.len() {
        let mut qd = [0.0; 6];
        let mut qdd = [0.0; 6];
        if k > 0 {
            for j in 0..6 {
                qd[j] = (q[k][j] - q[k - 1][j]) / period;
                qdd[j] = (qd[j] - prev_qd[j]) / period;
            }
        }
        prev_qd = qd;
        out.push((qd, qdd));
    }
    out
}

fn fmt6(v: [f64; 6]) -> String {
    v.map(|x| format!("{x:?}")).join(", ")
}

#[test]
fn a_position_limit_with_auto_slow_is_refused_as_slowing_cannot_help() {
    let (text, dir) = example("blade-section");
    let free = plan(&text, &dir).unwrap();
    let robot = free.setup().robot.as_ref().unwrap();
    let mut limits = robot.joint_limits_rad().map(|l| l.map(f64::to_degrees));
    let q = joints(&free);
    // a joint that leaves both its first tick's value and the initial joints behind: its
    // limit on that side moved halfway there, so the violation is at a later tick and the
    // config's initial joints stay valid
    let initial = [29.0f64, 23.0, -8.0, -12.0, 82.0, 16.0];
    assert!(text.contains("initial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]"));
    let (joint, upper, cut) = (0..6)
        .find_map(|j| {
            let (lo, hi) = q
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[j]), b.max(q[j]))
                });
            let start = [q[0][j], initial[j].to_radians()];
            let above = start[0].max(start[1]);
            let below = start[0].min(start[1]);
            // a margin of 0.1 deg either side, far beyond round-off
            if hi > above + 0.2f64.to_radians() {
                Some((j, true, ((above + hi) / 2.0).to_degrees()))
            } else if lo < below - 0.2f64.to_radians() {
                Some((j, false, ((below + lo) / 2.0).to_degrees()))
            } else {
                None
            }
        })
        .expect("a joint that moves away from where it starts");
    limits[joint][usize::from(upper)] = cut;
    let text = format!(
        "{text}joint_limits_deg = [{}]\nauto_slow = true\n",
        limits
            .iter()
            .map(|l| format!("[{:?}, {:?}]", l[0], l[1]))
            .collect::<Vec<_>>()
            .join(", ")
    );
    // the first tick past it, from the joints of the plan at full speed (the search's first
    // round plans exactly that: within every rate limit, so no earlier round changes it); the
    // joints before it are within every limit
    let bound = cut.to_radians();
    let (k, value) = q
        .iter()
        .enumerate()
        .find(|(_, q)| {
            if upper {
                q[joint] > bound
            } else {
                q[joint] < bound
            }
        })
        .map(|(k, q)| (k, q[joint]))
        .unwrap();
    assert!(k > 0);
    let period = free.summary().period_s;
    let expected = format!(
        "joint {} exceeds its position limit first at tick {k} (t = {:.3} s): {:.4} deg against {:.4} deg, over by {:.4} deg; slowing down cannot help: move the base or the path",
        joint + 1,
        k as f64 * period,
        value.to_degrees(),
        bound.to_degrees(),
        (value - bound).abs().to_degrees()
    );
    let err = plan(&text, &dir).unwrap_err();
    assert_eq!(err.to_string(), expected);
}

/// A reorientation over a path of 1 µm: the quantised profile's floor of one tick per phase
/// (N = 2: l = 0, ½, 1) holds for every speed scale s down to L/(vT) = 1e-3 and
/// sqrt(L/(aT²)) = 0.01, so slowing down leaves the ticks, and the joints' speeds, exactly as
/// they were. auto_slow with `slowdown = "whole-line"` scales by the same factor every round
/// and gives up after 32. (The local profile is not held to that floor: it quantises the
/// whole motion at once and finds more ticks, tests/slowdown.rs.)
const REORIENT: &str = r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 1000.0
max_acceleration_mm_s2 = 10000000.0
slowdown = "whole-line"

[path]
line = { from_mm = [0.0, 0.0, 50.0], to_mm = [0.001, 0.0, 50.0] }

[orientation]
method = "geodesic"
start = { euler_xyz_deg = [180.0, 0.0, 0.0] }
end = { euler_xyz_deg = [180.0, 4.0, 0.0] }

[robot]
model = "irb2400_10"
base = { position_mm = [0.0, -1000.0, -800.0], euler_xyz_deg = [0.0, 0.0, 90.0] }
tool = { position_mm = [0.0, 0.0, 200.0], euler_xyz_deg = [0.0, 0.0, 120.0] }
initial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]
"#;

#[test]
fn auto_slow_gives_up_after_32_rounds_when_slowing_does_not_slow_the_joints() {
    let dir = std::env::temp_dir();
    let permissive =
        format!("{REORIENT}max_joint_velocity_deg_s = [1e9, 1e9, 1e9, 1e9, 1e9, 1e9]\n");
    let free = plan(&permissive, &dir).unwrap();
    assert_eq!(free.len(), 3, "N = 2");
    let period = free.summary().period_s;
    let q = joints(&free);
    let r = rates(&q, period);
    let mut max = [0.0f64; 6];
    for (qd, _) in &r {
        for j in 0..6 {
            max[j] = max[j].max(qd[j].abs().to_degrees());
        }
    }
    // every joint's limit 5 % under its largest speed (1 deg/s for a joint that stays still)
    let limits = max.map(|m| if m > 0.0 { m / 1.05 } else { 1.0 });
    let text = format!("{REORIENT}max_joint_velocity_deg_s = [{}]\n", fmt6(limits));
    let ratio = r
        .iter()
        .flat_map(|(qd, _)| (0..6).map(move |j| qd[j].abs() / limits[j].to_radians()))
        .fold(0.0, f64::max);
    assert!(ratio > 1.0 && ratio < 1.06, "{ratio}");

    // without auto_slow: refused, the advice's scale is 1/ratio
    let err = plan(&text, &dir).unwrap_err().to_string();
    assert!(
        err.contains(&format!("scaling the speed by {:.6}", 1.0 / ratio)),
        "{err}"
    );

    // with it: the same factor every round (slowed by it, the ticks are the same three), 32
    // times, a hair under it each time (src/planner/slowdown.rs)
    let mut scale = 1.0f64;
    for _ in 0..32 {
        scale *= ((1.0 / ratio) * (1.0 - 1e-6)).min(1.0 - 1e-6);
    }
    let err = plan(&format!("{text}auto_slow = true\n"), &dir)
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        format!("auto_slow found no speed within 32 rounds that keeps every joint limit (last scale {scale:.3e})")
    );
    // and slowed by that last scale, the plan still has the same three ticks and joints
    let slowed = permissive
        .replace(
            "max_velocity_mm_s = 1000.0",
            &format!("max_velocity_mm_s = {:?}", 1000.0 * scale),
        )
        .replace(
            "max_acceleration_mm_s2 = 10000000.0",
            &format!("max_acceleration_mm_s2 = {:?}", 1e7 * scale * scale),
        );
    let slowed = plan(&slowed, &dir).unwrap();
    assert_eq!(slowed.len(), 3);
    assert_eq!(joints(&slowed), q);
}

/// blade-section with a joint acceleration limit of half of what each joint reaches.
fn accel_limited() -> (String, PathBuf, Plan, [f64; 6]) {
    let (text, dir) = example("blade-section");
    let free = plan(&text, &dir).unwrap();
    let period = free.summary().period_s;
    let r = rates(&joints(&free), period);
    let mut max = [0.0f64; 6];
    for (_, qdd) in &r {
        for j in 0..6 {
            max[j] = max[j].max(qdd[j].abs().to_degrees());
        }
    }
    let limits = max.map(|m| (m / 2.0).max(1e-3));
    let text = format!("{text}max_joint_acceleration_deg_s2 = [{}]\n", fmt6(limits));
    (text, dir, free, limits)
}

#[test]
fn a_joint_acceleration_limit_refuses_the_plan_naming_the_first_tick() {
    let (text, dir, free, limits) = accel_limited();
    let robot = free.setup().robot.as_ref().unwrap();
    let vmax = *robot.max_joint_velocity_rad_s();
    let amax = limits.map(f64::to_radians);
    let period = free.summary().period_s;
    let r = rates(&joints(&free), period);
    // the first acceleration beyond its limit (the plan is within its speed limits), and the
    // scale that would fix every rate: min(1/speed ratio, 1/sqrt(acceleration ratio))
    let mut first = None;
    let (mut speed_ratio, mut accel_ratio) = (0.0f64, 0.0f64);
    for (k, (qd, qdd)) in r.iter().enumerate() {
        for j in 0..6 {
            speed_ratio = speed_ratio.max(qd[j].abs() / vmax[j]);
            accel_ratio = accel_ratio.max(qdd[j].abs() / amax[j]);
            if qdd[j].abs() > amax[j] && first.is_none() {
                first = Some((k, j, qdd[j]));
            }
        }
    }
    assert!(speed_ratio <= 1.0);
    let (k, j, value) = first.unwrap();
    let s = (1.0 / accel_ratio.sqrt()).min(1.0);
    // the excess to 4 decimals, unless that prints it as 0 (here 3e-7 deg/s²): then to 4
    // significant digits (the messages never print a nonzero value as 0)
    let over = (value.abs() - amax[j]).to_degrees();
    let over = match format!("{over:.4}") {
        t if t.parse::<f64>() == Ok(0.0) && over != 0.0 => format!("{over:.3e}"),
        t => t,
    };
    let expected = format!(
        "joint {} exceeds its acceleration limit first at tick {k} (t = {:.3} s): {:.4} deg/s^2 against {:.4} deg/s^2, over by {over} deg/s^2; scaling the speed by {s:.6} (acceleration by {:.6}) keeps every joint within its limits; set robot.auto_slow = true to replan so",
        j + 1,
        k as f64 * period,
        value.to_degrees(),
        amax[j].to_degrees(),
        s * s
    );
    assert_eq!(plan(&text, &dir).unwrap_err().to_string(), expected);
}

#[test]
fn auto_slow_replans_within_the_joint_acceleration_limits() {
    let whole = replans_within_the_joint_acceleration_limits("whole-line");
    let local = replans_within_the_joint_acceleration_limits("local");
    // "local" plans the whole-line rule beside its own and takes the shorter: never slower
    assert!(local <= whole, "local {local} s, whole-line {whole} s");
}

/// auto_slow with `motion.slowdown = slowdown` keeps every joint acceleration limit, tick by
/// tick, and comes within 2 % of one of them; returns the duration.
fn replans_within_the_joint_acceleration_limits(slowdown: &str) -> f64 {
    let (text, dir, free, limits) = accel_limited();
    let text = text.replace(
        "[motion]\n",
        &format!("[motion]\nslowdown = \"{slowdown}\"\n"),
    );
    let slowed = plan(&format!("{text}auto_slow = true\n"), &dir).unwrap();
    let s = slowed.summary();
    if slowdown == "whole-line" {
        assert!(s.requested.speed_scale < 1.0);
    } else {
        // slowed locally, or scaled as a whole where that is shorter: these accelerations
        // come from the path's own (a lower cap only moves them), and whole-line wins here
        assert!(s.slowdown.is_some() || s.requested.speed_scale < 1.0);
    }
    assert!(s.duration_s > free.summary().duration_s);
    let amax = limits.map(f64::to_radians);
    let r = rates(&joints(&slowed), s.period_s);
    let mut worst = 0.0f64;
    for (k, (_, qdd)) in r.iter().enumerate() {
        for j in 0..6 {
            // the follower's own test is |qdd| ≤ limit on the same differences of the same
            // joints, so no slack is needed
            assert!(
                qdd[j].abs() <= amax[j],
                "tick {k}: joint {} at {} deg/s^2 against {}",
                j + 1,
                qdd[j].to_degrees(),
                limits[j]
            );
            worst = worst.max(qdd[j].abs() / amax[j]);
        }
    }
    let reported = s
        .robot
        .as_ref()
        .unwrap()
        .checks
        .max_joint_acceleration_ratio
        .unwrap();
    assert!(
        (reported - worst).abs() <= 1e-12 * worst,
        "{reported} against {worst}"
    );
    // no slower than the limit needs: the profile's acceleration moves in steps of one
    // tick of ramp (~1/N0 of it) and the search keeps a factor 1 − 1e-6 of margin
    assert!(worst > 0.98, "slowed further than needed: {worst}");
    let warning = if s.slowdown.is_none() {
        "auto_slow: speed limit scaled by"
    } else {
        "auto_slow: slowed locally on"
    };
    assert!(
        s.warnings.iter().any(|w| w.starts_with(warning)),
        "{:?}",
        s.warnings
    );
    s.duration_s
}
