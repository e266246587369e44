//! scipy as an independent oracle (tests/oracle/scipy_oracle.py): the principal log of many
//! rotations, and the demo's method-to-method distances computed entirely by scipy's
//! `Rotation`, `Slerp` and intrinsic XYZ Euler angles. The interpreter is
//! `$LIEPLAN_PYTHON` or scripts/test.sh's venv (tests/common, `python`); LIEPLAN_SKIP_SCIPY=1
//! skips visibly.

use lieplan::testing::planner::PlanSetup;
use lieplan::Plan;
use lieplan::{so3, testing::demo};
use nalgebra::Vector3;
use std::f64::consts::PI;

mod common;

/// scipy's answer to `request`, or `None` when skipped visibly (`LIEPLAN_SKIP_SCIPY=1`).
fn scipy(request: &serde_json::Value) -> Option<serde_json::Value> {
    common::oracle(
        "scipy oracle",
        "LIEPLAN_SKIP_SCIPY",
        "tests/oracle/scipy_oracle.py",
        request,
    )
}

#[test]
fn log_and_the_demo_comparison_agree_with_scipy() {
    // rotations over the whole range, angles near 0 and near π included (seeded, no RNG crate)
    let mut rotations = Vec::new();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for i in 0..600 {
        let z = 2.0 * next() - 1.0;
        let phi = 2.0 * PI * next();
        let r = (1.0 - z * z).sqrt();
        let axis = Vector3::new(r * phi.cos(), r * phi.sin(), z);
        let angle = match i % 4 {
            0 => PI * next(),
            1 => PI - 1e-9 * next(),
            2 => 1e-9 * next(),
            _ => PI - 1e-4 * next(),
        };
        rotations.push(so3::exp(&(axis * angle)));
    }
    let prepared = PlanSetup::new(&demo::plan_config()).unwrap();
    let profile =
        lieplan::profile::Profile::new(prepared.section.length_mm, &prepared.limits).unwrap();
    let l: Vec<f64> = (0..=profile.n()).map(|k| profile.fraction(k)).collect();
    let flat = |r: &nalgebra::Rotation3<f64>| -> Vec<f64> {
        let m = r.matrix();
        (0..9).map(|i| m[(i / 3, i % 3)]).collect()
    };
    let request = serde_json::json!({
        "rotations": rotations.iter().map(flat).collect::<Vec<_>>(),
        "demo": { "a0": flat(&prepared.start), "an": flat(&prepared.end), "l": l },
    });
    let Some(answer) = scipy(&request) else {
        return;
    };

    for (r, w) in rotations.iter().zip(answer["rotvec"].as_array().unwrap()) {
        let ws = Vector3::new(
            w[0].as_f64().unwrap(),
            w[1].as_f64().unwrap(),
            w[2].as_f64().unwrap(),
        );
        let ours = so3::log(r);
        // scipy goes through quaternions; within 1e-8 of π the sign of ω is a matter of
        // round-off for both: there the rotations must agree, and the vectors up to the sign
        // of the axis (ω and −ω differ by a rotation of 2(π − θ) < 2e-8 there, which the
        // rotation check cannot see but the angle and axis checks can)
        if PI - ours.norm() < 1e-8 {
            assert!((so3::exp(&ws).matrix() - r.matrix()).amax() < 1e-14);
            let (ta, tb) = (ours.norm(), ws.norm());
            // the angle from atan2 in both: round-off of π, a few ulps
            assert!((ta - tb).abs() < 1e-13, "angle {ta} vs scipy {tb}");
            let (ka, kb) = (ours / ta, ws / tb);
            // the axis from the symmetric part (ours) and the quaternion's vector (scipy)
            let off = (ka - kb).norm().min((ka + kb).norm());
            assert!(off < 1e-12, "axis {ka} vs scipy {kb} up to sign: {off:e}");
        } else {
            assert!((ours - ws).norm() < 1e-13, "{ours} vs scipy {ws}");
        }
    }

    let plan = Plan::from_setup(prepared, "demo".into()).unwrap();
    let summary = plan.summary();
    let d = &answer["demo"];
    let geo = &summary.comparison["geodesic"];
    let eul = &summary.comparison["euler-xyz"];
    // distances of ~6e-3 rad computed by two libraries: agree to 1e-12 absolute
    assert!((geo.max_distance_rad - d["slerp_max"].as_f64().unwrap()).abs() < 1e-12);
    assert!((eul.max_distance_rad - d["euler_max"].as_f64().unwrap()).abs() < 1e-12);
    // the argmax of a flat maximum may move by a tick under round-off
    assert!((geo.at as i64 - d["slerp_at"].as_i64().unwrap()).abs() <= 1);
    assert!((eul.at as i64 - d["euler_at"].as_i64().unwrap()).abs() <= 1);
}
