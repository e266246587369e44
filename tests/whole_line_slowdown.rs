//! auto_slow with `slowdown = "whole-line"`: the replanned profile keeps every joint limit,
//! and is no slower than needed — planned a little over one tick faster, the same path breaks
//! a limit. (The default, `slowdown = "local"`, is tested in tests/slowdown.rs.)

use lieplan::{Plan, PlanConfig};
use std::path::Path;

#[test]
fn auto_slow_is_within_limits_and_no_slower_than_one_tick_needs() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/line-auto-slow/line-auto-slow.toml");
    let text = std::fs::read_to_string(&file).unwrap().replace(
        "max_acceleration_mm_s2 = 20000.0",
        "max_acceleration_mm_s2 = 20000.0\nslowdown = \"whole-line\"",
    );
    let config = PlanConfig::from_toml_str(&text, file.parent().unwrap()).unwrap();
    let plan = Plan::new(&config).unwrap();
    assert!(plan.setup().auto_slow);
    let s = plan.summary();
    let robot = s.robot.as_ref().unwrap();
    let ratio = robot.checks.max_joint_speed_ratio;
    assert!(ratio <= 1.0, "within limits: {ratio}");
    assert!(s.requested.speed_scale < 1.0);

    // Every limit kept, re-derived from the joints themselves rather than from the follower's
    // own ratio: |q_k − q_{k−1}| ≤ qd_max·T for every joint at every tick. The joints come
    // from the plan's ticks, which equal joints.csv value for value (tests/library.rs).
    let vmax = *plan
        .setup()
        .robot
        .as_ref()
        .unwrap()
        .max_joint_velocity_rad_s();
    let period = s.period_s;
    let mut previous: Option<[f64; 6]> = None;
    let mut ticks = 0;
    let mut closest = f64::INFINITY;
    for tick in plan.ticks() {
        let q = tick.joints_rad.expect("the robot's joints at every tick");
        if let Some(p) = previous {
            for j in 0..6 {
                let step = (q[j] - p[j]).abs();
                // 1e-12 relative: the backward difference and this one are the same
                // subtraction, divided or not by T
                assert!(
                    step <= vmax[j] * period * (1.0 + 1e-12),
                    "tick {}: joint {} steps {step} rad, limit {} rad per tick",
                    tick.k,
                    j + 1,
                    vmax[j] * period
                );
                closest = closest.min(vmax[j] * period - step);
            }
        }
        previous = Some(q);
        ticks += 1;
    }
    assert_eq!(ticks, plan.len());
    // not slower than needed: some joint comes within 1e-3 of its limit per tick
    assert!(
        ratio > 0.99,
        "auto_slow slowed further than needed: {ratio}"
    );
    assert!(closest >= 0.0);

    // One tick faster: the cruise+ramp count M = L/(v'T) one less. Plan at exactly that speed
    // (and the acceleration scaled alike) without auto_slow: some joint limit must break.
    let profile = plan.profile();
    let m = (profile.n_accel + profile.n_cruise) as f64;
    let faster = m / (m - 1.0);
    let mut setup = plan.setup().clone();
    setup.auto_slow = false;
    setup.limits.max_velocity_mm_s = s.velocity_mm_s * faster;
    setup.limits.max_acceleration_mm_s2 = s.acceleration_mm_s2 * faster * faster;
    let err = Plan::from_setup(setup, file.clone()).expect_err("one tick faster breaks a limit");
    assert!(err.to_string().contains("exceeds its"), "{err}");
}
