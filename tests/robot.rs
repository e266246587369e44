//! The robot module: config validation, presets, IK/FK round trips, joint trajectories against
//! independent computations, singularity and reach reporting, multi-turn limits, and the demo
//! robot on the paper's scan.
//!
//! Tolerances: positions are O(1e3) mm and the IK/FK chains take a few dozen flops, so double
//! roundoff is ~1e-12 mm and ~1e-15 rad; checks use 1e-9 mm and 1e-12 rad (1000× margin)
//! unless a test says otherwise.

mod common;
use std::f64::consts::PI;

use lieplan::{
    config::RobotConfig,
    summary::LimitKind,
    testing::robot::{
        demo_robot_config, presets, Robot, RobotError, FK_POSITION_TOLERANCE_MM,
        FK_ROTATION_TOLERANCE_RAD,
    },
};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use serde::Deserialize;

#[derive(Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
struct Top {
    robot: RobotConfig,
}

fn parse(toml_text: &str) -> RobotConfig {
    toml::from_str::<Top>(toml_text)
        .unwrap_or_else(|e| panic!("parse failed: {e}"))
        .robot
}

fn build(toml_text: &str) -> Result<Robot, RobotError> {
    Robot::from_config(&parse(toml_text))
}

fn err_of(toml_text: &str) -> RobotError {
    match build(toml_text) {
        Ok(_) => panic!("config was accepted:\n{toml_text}"),
        Err(e) => e,
    }
}

const ISSUE_EXAMPLE: &str = r#"
[robot]
model = "irb2400_10"
base = { position_mm = [0.0, -900.0, 0.0], euler_xyz_deg = [0.0, 0.0, 90.0] }
tool = { position_mm = [0.0, 0.0, 150.0], euler_xyz_deg = [0.0, 0.0, 0.0] }
initial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
joint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-60.0, 65.0], [-200.0, 200.0], [-120.0, 120.0], [-400.0, 400.0]]
max_joint_velocity_deg_s = [150.0, 150.0, 150.0, 360.0, 360.0, 450.0]
"#;

const CUSTOM_OPW: &str = r#"
[robot]
opw = { a1_mm = 100.0, a2_mm = -135.0, b_mm = 0.0, c1_mm = 615.0, c2_mm = 705.0, c3_mm = 755.0, c4_mm = 85.0,
        offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 0.0], sign_corrections = [1, 1, 1, 1, 1, 1] }
initial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]
joint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-60.0, 65.0], [-200.0, 200.0], [-120.0, 120.0], [-400.0, 400.0]]
max_joint_velocity_deg_s = [150.0, 150.0, 150.0, 360.0, 360.0, 450.0]
max_joint_acceleration_deg_s2 = [500.0, 500.0, 500.0, 1000.0, 1000.0, 1000.0]
auto_slow = true
singularity_threshold_deg = 2.5
"#;

// ---------------------------------------------------------------------------------------------
// An independent forward kinematics: the OPW chain of elementary transforms (Brandstötter et
// al. 2014, Fig. 1), from the parameters in mm/deg as summary.json reports them. It shares no
// code with rs-opw's closed-form `try_forward`.

fn own_fk_tool(robot: &Robot, q: &[f64; 6]) -> Isometry3<f64> {
    let o = robot.params_summary().opw;
    let theta: [f64; 6] = std::array::from_fn(|j| {
        q[j] * f64::from(o.sign_corrections[j]) - o.offsets_deg[j].to_radians()
    });
    let tr = |x: f64, y: f64, z: f64| {
        Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
    };
    let rz = |a: f64| {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a),
        )
    };
    let ry = |a: f64| {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a),
        )
    };
    let base_from_flange = tr(0.0, 0.0, o.c1_mm)
        * rz(theta[0])
        * tr(o.a1_mm, o.b_mm, 0.0)
        * ry(theta[1])
        * tr(0.0, 0.0, o.c2_mm)
        * ry(theta[2])
        * tr(o.a2_mm, 0.0, 0.0)
        * rz(theta[3])
        * tr(0.0, 0.0, o.c3_mm)
        * ry(theta[4])
        * tr(0.0, 0.0, o.c4_mm)
        * rz(theta[5]);
    robot.platform_from_base() * base_from_flange * robot.flange_from_tool()
}

fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    UnitQuaternion::from_rotation_matrix(&(a.inverse() * b)).angle()
}

/// A tool pose as (position mm, rotation) from an isometry.
fn parts(iso: &Isometry3<f64>) -> (Vector3<f64>, Rotation3<f64>) {
    (iso.translation.vector, iso.rotation.to_rotation_matrix())
}

/// Rodrigues: exp of a rotation vector (rad), written out here (eq. 11 of the paper).
fn exp_so3(w: &Vector3<f64>) -> Rotation3<f64> {
    let theta = w.norm();
    let k = nalgebra::Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
    let (a, b) = if theta < 1e-8 {
        (1.0 - theta * theta / 6.0, 0.5 - theta * theta / 24.0)
    } else {
        (theta.sin() / theta, (1.0 - theta.cos()) / (theta * theta))
    };
    Rotation3::from_matrix_unchecked(Matrix3::identity() + k * a + k * k * b)
}

/// Nearest rotation by SVD (det +1).
fn project(m: Matrix3<f64>) -> Rotation3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v_t"));
    let mut d = Matrix3::identity();
    if (u * vt).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    Rotation3::from_matrix_unchecked(u * d * vt)
}

/// A rotation chosen so the tool points down, used by several tests.
fn tool_down() -> Rotation3<f64> {
    lieplan::so3::from_euler_xyz(PI, 0.2, 0.3)
}

fn simple_irb2400(extra: &str) -> String {
    format!(
        "[robot]\nmodel = \"irb2400_10\"\ninitial_joints_deg = [0.0, 20.0, 10.0, 0.0, 60.0, 0.0]\n{extra}"
    )
}

// ---------------------------------------------------------------------------------------------
// Config

#[test]
fn issue_example_and_custom_opw_parse_and_build() {
    let robot = build(ISSUE_EXAMPLE).expect("issue example");
    assert_eq!(robot.model(), "irb2400_10");
    assert!(!robot.auto_slow());
    let custom = build(CUSTOM_OPW).expect("custom opw");
    assert_eq!(custom.model(), "custom");
    assert!(custom.auto_slow());
    assert!((custom.singularity_threshold_rad() - 2.5f64.to_radians()).abs() < 1e-15);
    // The custom parameters equal the irb2400_10 preset: same FK to roundoff.
    let q = [0.3, -0.2, 0.4, 1.0, -0.7, 2.0];
    let plain = build(&simple_irb2400("")).expect("preset");
    let (pa, ra) = plain.forward_tool(&q).expect("fk");
    let (pb, rb) = custom.forward_tool(&q).expect("fk");
    assert!((pa - pb).norm() < 1e-9, "{pa} vs {pb}");
    assert!(angle_between(&ra, &rb) < 1e-12);
}

#[test]
fn demo_config_round_trips_through_toml() {
    let config = demo_robot_config();
    let text = toml::to_string(&Top {
        robot: config.clone(),
    })
    .expect("serialise");
    assert!(text.contains("model = \"irb2400_10\""), "{text}");
    assert_eq!(parse(&text), config, "{text}");
}

#[test]
fn unknown_keys_are_refused_by_the_parser() {
    let text = simple_irb2400("max_joint_speed_deg_s = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\n");
    let e = toml::from_str::<Top>(&text)
        .err()
        .expect("unknown key refused");
    assert!(e.to_string().contains("max_joint_speed_deg_s"), "{e}");
    let text = simple_irb2400(
        "tool = { position_mm = [0.0, 0.0, 1.0], euler_zyx_deg = [0.0, 0.0, 0.0] }\n",
    );
    let e = toml::from_str::<Top>(&text)
        .err()
        .expect("unknown frame key refused");
    assert!(e.to_string().contains("euler_zyx_deg"), "{e}");
}

#[test]
fn model_and_opw_exactly_one() {
    let both = CUSTOM_OPW.replace("[robot]\n", "[robot]\nmodel = \"irb2400_10\"\n");
    assert_eq!(err_of(&both), RobotError::ModelSource { found: "several" });
    let neither = "[robot]\ninitial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]\n";
    let e = err_of(neither);
    assert_eq!(e, RobotError::ModelSource { found: "none" });
    assert!(e.to_string().contains("exactly one of `model`"), "{e}");
}

#[test]
fn unknown_model_lists_known_presets() {
    let e = err_of(&simple_irb2400("").replace("irb2400_10", "irb2400"));
    match &e {
        RobotError::UnknownModel { name, known } => {
            assert_eq!(name, "irb2400");
            for p in [
                "irb2400_10",
                "kuka_kr6_r700_sixx",
                "staubli_tx2_160",
                "fanuc_m20ia",
            ] {
                assert!(known.contains(p), "{known}");
            }
        }
        other => panic!("wrong variant {other:?}"),
    }
    assert!(
        e.to_string()
            .starts_with("robot.model = \"irb2400\" is not a known preset"),
        "{e}"
    );
}

#[test]
fn config_errors_name_the_key() {
    let cases: &[(&str, &str)] = &[
        (
            "max_joint_velocity_deg_s = [150.0, 150.0, -1.0, 360.0, 360.0, 450.0]\n",
            "robot.max_joint_velocity_deg_s[2] (joint 3) must be > 0, got -1",
        ),
        (
            "max_joint_acceleration_deg_s2 = [1.0, 1.0, 1.0, 1.0, 0.0, 1.0]\n",
            "robot.max_joint_acceleration_deg_s2[4] (joint 5) must be > 0, got 0",
        ),
        (
            "joint_limits_deg = [[-180.0, 180.0], [110.0, -100.0], [-60.0, 65.0], [-200.0, 200.0], [-120.0, 120.0], [-400.0, 400.0]]\n",
            "robot.joint_limits_deg[1] (joint 2) must have lower < upper, got [110, -100]",
        ),
        (
            "joint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-60.0, 65.0], [-200.0, 200.0], [-120.0, nan], [-400.0, 400.0]]\n",
            "robot.joint_limits_deg[4] must be finite, got NaN",
        ),
        (
            "tool = { position_mm = [0.0, inf, 150.0], euler_xyz_deg = [0.0, 0.0, 0.0] }\n",
            "robot.tool.position_mm[1] must be finite, got inf",
        ),
        (
            "base = { position_mm = [0.0, 0.0, 0.0], euler_xyz_deg = [0.0, 0.0, 0.0], quaternion_wxyz = [1.0, 0.0, 0.0, 0.0] }\n",
            "robot.base needs at most one of euler_xyz_deg, matrix, quaternion_wxyz (got several)",
        ),
        (
            "tool = { position_mm = [0.0, 0.0, 0.0], quaternion_wxyz = [2.0, 0.0, 0.0, 0.0] }\n",
            "robot.tool.quaternion_wxyz norm is 2.000000000, not within 1e-6 of 1",
        ),
        (
            "singularity_threshold_deg = 0.0\n",
            "robot.singularity_threshold_deg must be in (0, 90) deg, got 0",
        ),
    ];
    for (extra, message) in cases {
        let e = err_of(&simple_irb2400(extra));
        assert!(matches!(e, RobotError::InvalidKey { .. }), "{e:?}");
        assert_eq!(e.to_string(), *message);
    }
    // initial joints outside the (datasheet) limits: J3 of the IRB 2400 is -60..65.
    let text = simple_irb2400("").replace(
        "[0.0, 20.0, 10.0, 0.0, 60.0, 0.0]",
        "[0.0, 20.0, 70.0, 0.0, 60.0, 0.0]",
    );
    assert_eq!(
        err_of(&text).to_string(),
        "robot.initial_joints_deg[2] (joint 3) = 70 deg is outside the joint limits [-60, 65] deg"
    );
}

#[test]
fn custom_opw_errors_name_the_key() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "sign_corrections = [1, 1, 1, 1, 1, 1]",
            "sign_corrections = [1, 1, 0, 1, 1, 1]",
            "robot.opw.sign_corrections[2] (joint 3) must be 1 or -1, got 0",
        ),
        (
            "offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 0.0]",
            "offsets_deg = [0.0, 0.0, -90.0, 0.0, 0.0, 400.0]",
            "robot.opw.offsets_deg[5] (joint 6) must be within ±360 deg, got 400",
        ),
        (
            "c2_mm = 705.0",
            "c2_mm = 0.0",
            "robot.opw.c2_mm (upper arm length) must be > 0, got 0",
        ),
        (
            "a1_mm = 100.0",
            "a1_mm = nan",
            "robot.opw.a1_mm must be finite, got NaN",
        ),
    ];
    for (from, to, message) in cases {
        let text = CUSTOM_OPW.replace(from, to);
        assert_ne!(text, CUSTOM_OPW, "fixture edit {from} did not apply");
        assert_eq!(err_of(&text).to_string(), *message);
    }
}

#[test]
fn frame_matrix_must_be_a_rotation() {
    // The paper's printed A_N (eq. 32) has det -0.22 (ERRATA.md): refused. The corrected one,
    // 1e-4 off orthonormal from 4-digit rounding, is accepted and projected.
    let printed = "tool = { position_mm = [0.0, 0.0, 0.0], matrix = [[0.7822, 0.4127, 0.4667], [0.4667, 0.8844, 0.0], [-0.4127, 0.2178, -0.8844]] }\n";
    let e = err_of(&simple_irb2400(printed));
    assert!(
        e.to_string()
            .starts_with("robot.tool.matrix is not a rotation"),
        "{e}"
    );
    let corrected = printed.replace("[[0.7822", "[[-0.7822");
    let robot = build(&simple_irb2400(&corrected)).expect("corrected A_N accepted");
    let r = robot.flange_from_tool().rotation.to_rotation_matrix();
    let m = r.matrix();
    assert!((m.transpose() * m - Matrix3::identity()).abs().max() < 1e-14);
    assert!(
        (m[(0, 0)] + 0.7822).abs() < 2e-4,
        "projection moves entries by ~1e-4: {m}"
    );
}

#[test]
fn frame_orientation_keys_agree() {
    // The same rotation as Euler X-Y-Z angles, a matrix and a quaternion gives the same robot.
    let (a, b, c) = (20.0f64, -35.0f64, 110.0f64);
    let r = lieplan::so3::from_euler_xyz(a.to_radians(), b.to_radians(), c.to_radians());
    // Convention R = Rx(a) Ry(b) Rz(c), checked on a simple case.
    let rx = lieplan::so3::from_euler_xyz(PI / 2.0, 0.0, 0.0);
    assert!((rx * Vector3::y() - Vector3::z()).norm() < 1e-15);
    let q = UnitQuaternion::from_rotation_matrix(&r);
    let m = r.matrix();
    let frames = [
        format!("tool = {{ position_mm = [10.0, -20.0, 150.0], euler_xyz_deg = [{a}, {b}, {c}] }}\n"),
        format!(
            "tool = {{ position_mm = [10.0, -20.0, 150.0], matrix = [[{:.17}, {:.17}, {:.17}], [{:.17}, {:.17}, {:.17}], [{:.17}, {:.17}, {:.17}]] }}\n",
            m[(0, 0)], m[(0, 1)], m[(0, 2)], m[(1, 0)], m[(1, 1)], m[(1, 2)], m[(2, 0)], m[(2, 1)], m[(2, 2)]
        ),
        format!(
            "tool = {{ position_mm = [10.0, -20.0, 150.0], quaternion_wxyz = [{:.17}, {:.17}, {:.17}, {:.17}] }}\n",
            q.w, q.i, q.j, q.k
        ),
    ];
    let joints = [0.1, 0.3, -0.2, 0.5, 0.8, -1.1];
    let reference = build(&simple_irb2400(&frames[0]))
        .expect("euler")
        .forward_tool(&joints)
        .expect("fk");
    for f in &frames[1..] {
        let (p, rr) = build(&simple_irb2400(f))
            .expect("frame")
            .forward_tool(&joints)
            .expect("fk");
        assert!((p - reference.0).norm() < 1e-9, "{f}");
        assert!(angle_between(&rr, &reference.1) < 1e-12, "{f}");
    }
}

#[test]
fn presets_resolve() {
    let names = presets::preset_names();
    assert_eq!(names.len(), 26, "every rs-opw 3.0 preset");
    let generic = "joint_limits_deg = [[-180.0, 180.0], [-180.0, 180.0], [-180.0, 180.0], [-360.0, 360.0], [-180.0, 180.0], [-360.0, 360.0]]\nmax_joint_velocity_deg_s = [100.0, 100.0, 100.0, 100.0, 100.0, 100.0]\n";
    for name in names {
        let text = format!(
            "[robot]\nmodel = \"{name}\"\ninitial_joints_deg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n"
        );
        let preset = presets::preset(name).expect("listed preset resolves");
        let robot = match preset.limits {
            Some(_) => build(&text).unwrap_or_else(|e| panic!("{name}: {e}")),
            None => {
                match build(&text) {
                    Err(RobotError::MissingKey { key, model, .. }) => {
                        assert_eq!(key, "robot.joint_limits_deg");
                        assert_eq!(model, name);
                    }
                    other => panic!("{name}: limits must be required, got {other:?}"),
                }
                build(&format!("{text}{generic}")).unwrap_or_else(|e| panic!("{name}: {e}"))
            }
        };
        assert_eq!(robot.model(), name);
        // IK of an FK pose returns a solution that reproduces it (both in the preset's joints).
        let q = [0.2, 0.1, -0.3, 0.4, 0.9, -0.5];
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let sols = robot.solutions(&p, &r);
        assert!(!sols.is_empty(), "{name}");
        for s in sols {
            let (ps, rs) = robot.forward_tool(&s).expect("fk");
            assert!((ps - p).norm() < 1e-9, "{name}: {}", (ps - p).norm());
            assert!(angle_between(&rs, &r) < 1e-12, "{name}");
        }
    }
}

#[test]
fn datasheet_defaults_for_irb2400() {
    let robot = build(&simple_irb2400("")).expect("irb2400 without limits");
    let s = robot.params_summary();
    assert_eq!(
        s.joint_limits_deg,
        [
            [-180.0, 180.0],
            [-100.0, 110.0],
            [-60.0, 65.0],
            [-200.0, 200.0],
            [-120.0, 120.0],
            [-400.0, 400.0]
        ]
        .map(|[a, b]: [f64; 2]| [a.to_radians().to_degrees(), b.to_radians().to_degrees()])
    );
    for (got, want) in s
        .max_joint_velocity_deg_s
        .iter()
        .zip([150.0, 150.0, 150.0, 360.0, 360.0, 450.0])
    {
        assert!((got - want).abs() < 1e-12);
    }
    assert!(s.limits_source.contains("IRB 2400"), "{}", s.limits_source);
    // The OPW parameters reported in mm and deg, as the config would spell them.
    let o = s.opw;
    for (got, want) in [
        (o.a1_mm, 100.0),
        (o.a2_mm, -135.0),
        (o.b_mm, 0.0),
        (o.c1_mm, 615.0),
        (o.c2_mm, 705.0),
        (o.c3_mm, 755.0),
        (o.c4_mm, 85.0),
    ] {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    assert!((o.offsets_deg[2] + 90.0).abs() < 1e-12);
    assert_eq!(o.sign_corrections, [1; 6]);
}

// ---------------------------------------------------------------------------------------------
// Kinematics

/// Random joints, a pose by FK, then every IK solution: each reproduces the pose, by rs-opw's
/// FK and by the independent chain, and the generating joints are among them (mod 2π).
#[test]
fn fk_of_every_solution_reproduces_the_pose() {
    let text = simple_irb2400(
        "base = { position_mm = [120.0, -900.0, -350.0], euler_xyz_deg = [3.0, -2.0, 90.0] }\ntool = { position_mm = [15.0, 0.0, 180.0], euler_xyz_deg = [0.0, 10.0, 120.0] }\n",
    );
    let robot = build(&text).expect("robot");
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut total = 0;
    for _ in 0..500 {
        let q: [f64; 6] = std::array::from_fn(|_| (uniform() * 2.0 - 1.0) * 3.0);
        if q[4].sin().abs() < 1e-2 {
            continue; // keep clear of the wrist pole, where the generating q4/q6 are not unique
        }
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let sols = robot.solutions(&p, &r);
        assert!(!sols.is_empty());
        let mut found = false;
        for s in &sols {
            let (ps, rs) = robot.forward_tool(s).expect("fk");
            assert!((ps - p).norm() < 1e-9, "{}", (ps - p).norm());
            assert!(angle_between(&rs, &r) < 1e-12);
            let own = own_fk_tool(&robot, s);
            assert!((own.translation.vector - p).norm() < 1e-9);
            assert!(angle_between(&own.rotation.to_rotation_matrix(), &r) < 1e-12);
            let d: f64 = s
                .iter()
                .zip(&q)
                .map(|(a, b)| (a - b + PI).rem_euclid(2.0 * PI) - PI)
                .map(f64::abs)
                .sum();
            found |= d < 1e-9;
            total += 1;
        }
        assert!(found, "generating joints {q:?} not among {sols:?}");
    }
    assert!(total > 2000, "{total} solutions checked");
}

proptest! {
    #![proptest_config(common::proptest_config(256))]
    /// The independent chain and rs-opw's closed-form FK agree for any joints.
    #[test]
    fn own_chain_matches_rs_opw_fk(q in proptest::array::uniform6(-7.0f64..7.0)) {
        let robot = Robot::from_config(&demo_robot_config()).expect("demo");
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let own = own_fk_tool(&robot, &q);
        prop_assert!((own.translation.vector - p).norm() < 1e-9);
        prop_assert!(angle_between(&own.rotation.to_rotation_matrix(), &r) < 1e-12);
    }
}

#[test]
fn forward_tool_refuses_non_finite_joints() {
    let robot = build(&simple_irb2400("")).expect("robot");
    let e = robot
        .forward_tool(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0])
        .expect_err("refused");
    assert!(matches!(e, RobotError::Forward { .. }), "{e:?}");
}

// ---------------------------------------------------------------------------------------------
// Following a plan

/// A circle about the base's J1 axis at constant height, tool attitude turning with it: only
/// J1 moves, by exactly the angle turned (closed form), on a preset with J1 sign +1 and one
/// with sign -1.
#[test]
fn pure_j1_rotation_is_closed_form() {
    for (name, sign, extra) in [
        ("irb2400_10", 1.0, ""),
        ("kuka_kr6_r700_sixx", -1.0, ""),
        ("fanuc_m20ia", 1.0, "joint_limits_deg = [[-170.0, 170.0], [-100.0, 160.0], [-200.0, 200.0], [-200.0, 200.0], [-140.0, 140.0], [-450.0, 450.0]]\nmax_joint_velocity_deg_s = [195.0, 175.0, 180.0, 360.0, 360.0, 550.0]\n"),
    ] {
        let text = format!(
            "[robot]\nmodel = \"{name}\"\nbase = {{ position_mm = [300.0, -800.0, -200.0], euler_xyz_deg = [0.0, 0.0, 70.0] }}\ntool = {{ position_mm = [0.0, 0.0, 150.0], euler_xyz_deg = [0.0, 0.0, 0.0] }}\ninitial_joints_deg = [0.0, -20.0, 15.0, 10.0, -50.0, 20.0]\n{extra}"
        );
        let robot = build(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let q_star = robot.initial_joints_rad().to_owned();
        let start = robot.platform_from_base().inverse() * own_fk_tool(&robot, &q_star); // base_from_tool
        let n = 2000u64;
        let period = 0.001;
        let mut f = robot.follower(period).expect("follower");
        for k in 0..=n {
            let phi = 1.2 * k as f64 / n as f64; // 1.2 rad about the base z axis
            let turned = Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi));
            let (p, r) = parts(&(robot.platform_from_base() * turned * start));
            let s = f.step(k, k as f64 * period, &p, &r).expect("reachable");
            assert!((s.q[0] - (q_star[0] + sign * phi)).abs() < 1e-12, "{name} k={k}: q1 {} vs {}", s.q[0], q_star[0] + sign * phi);
            for (j, (got, want)) in s.q.iter().zip(&q_star).enumerate().skip(1) {
                assert!((got - want).abs() < 1e-11, "{name} k={k} joint {}: {got} vs {want}", j + 1);
            }
            if k > 0 {
                let qd = sign * 1.2 / n as f64 / period;
                assert!((s.qd[0] - qd).abs() < 1e-8, "{name}: qd1 {} vs {qd}", s.qd[0]);
            }
        }
        let c = f.finish();
        assert!(c.reachable && c.first_violation.is_none() && c.branch_changes == 0, "{name}: {c:?}");
        assert!(c.fk_within_tolerance, "{name}: {c:?}");
    }
}

/// A straight line at constant tool orientation: every tick's joints, put through the
/// independent FK chain, land on the line; one configuration throughout.
#[test]
fn straight_line_joints_reproduce_the_line() {
    let robot = Robot::from_config(&demo_robot_config()).expect("demo robot");
    let r = lieplan::so3::from_euler_xyz(PI, 0.25, 0.0);
    let a = Vector3::new(-350.0, -40.0, 30.0);
    let b = Vector3::new(350.0, 60.0, 90.0);
    let n = 7000u64; // ~100 mm/s at 1 ms
    let mut f = robot.follower(0.001).expect("follower");
    let mut prev: Option<[f64; 6]> = None;
    for k in 0..=n {
        let p = a + (b - a) * (k as f64 / n as f64);
        let s = f.step(k, k as f64 * 1e-3, &p, &r).expect("reachable");
        let own = own_fk_tool(&robot, &s.q);
        assert!((own.translation.vector - p).norm() < 1e-9, "k={k}");
        assert!(
            angle_between(&own.rotation.to_rotation_matrix(), &r) < 1e-12,
            "k={k}"
        );
        if let Some(pq) = prev {
            let step =
                s.q.iter()
                    .zip(&pq)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max);
            assert!(step < 2e-3, "k={k}: joint step {step} rad");
        }
        prev = Some(s.q);
    }
    let c = f.finish();
    assert_eq!(c.branch_changes, 0, "{c:?}");
    assert!(c.reachable && c.first_violation.is_none(), "{c:?}");
    assert!(c.fk_max_position_error_mm < FK_POSITION_TOLERANCE_MM);
    assert!(c.fk_max_rotation_error_rad < FK_ROTATION_TOLERANCE_RAD);
}

/// A joint path with J5 passing through 0 (the wrist pole), turned into tool poses by FK: the
/// follower reports it (smallest |q5| ~0, singular ticks and their range, a wrist branch change)
/// and still follows the generating joints away from the pole.
#[test]
fn wrist_singularity_is_reported() {
    let robot = build(&simple_irb2400("")).expect("robot");
    let n = 400u64;
    let joints = |k: u64| {
        let s = k as f64 / n as f64;
        [
            0.3 + 0.2 * s,
            0.35,
            0.2,
            0.4 + 0.3 * s,
            0.2 - 0.4 * s,
            -0.5 + 0.2 * s,
        ]
    };
    let mut f = robot.follower(0.01).expect("follower");
    for k in 0..=n {
        let (p, r) = robot.forward_tool(&joints(k)).expect("fk");
        let s = f.step(k, k as f64 * 0.01, &p, &r).expect("reachable");
        if k.abs_diff(n / 2) > 1 {
            for j in 0..6 {
                assert!(
                    (s.q[j] - joints(k)[j]).abs() < 1e-9,
                    "k={k} joint {}: {} vs {}",
                    j + 1,
                    s.q[j],
                    joints(k)[j]
                );
            }
        }
    }
    let c = f.finish();
    let min_q5 = c.min_abs_q5_deg.expect("ticks");
    assert!(min_q5 < 1e-9, "q5 passes through 0 at tick 200: {min_q5}");
    assert_eq!(c.min_abs_q5_tick, Some(200));
    // |q5| = |0.2 - 0.001 k| rad < 5° (0.0873 rad) for k in 113..=287.
    assert_eq!(c.singular_ticks, 175);
    assert_eq!(c.singular_ranges, vec![[113, 287]]);
    assert!(!c.singular_ranges_truncated);
    assert_eq!(c.branch_changes, 1, "the wrist flips sign once");
    assert_eq!(c.first_branch_change_tick, Some(201));
    assert!(c.ik_fallback_ticks >= 1, "the pole tick goes to rs-opw");
}

/// A line that leaves the workspace: refused at the first tick whose wrist centre is beyond
/// the arm's reach (computed here from the geometry), with the tick, time and position named.
#[test]
fn unreachable_path_names_the_tick() {
    let robot = build(&simple_irb2400("")).expect("robot"); // base = platform, tool = flange
    let r = tool_down();
    let a = Vector3::new(900.0, 100.0, 700.0);
    let b = Vector3::new(2400.0, 100.0, 700.0);
    let n = 1500u64;
    let period = 0.002;
    // Reach: wrist centre c = p − c4·z; front distance from J2 = |(ρ − a1, c_z − c1)| ≤ c2 + κ.
    let (a1, c1, c2, c4, kappa) = (100.0, 615.0, 705.0, 85.0, 135.0f64.hypot(755.0));
    let z = r * Vector3::z();
    let expected = (0..=n)
        .find(|k| {
            let p = a + (b - a) * (*k as f64 / n as f64);
            let c = p - z * c4;
            let rho = c.x.hypot(c.y);
            (rho - a1).hypot(c.z - c1) > c2 + kappa
        })
        .expect("the line leaves the workspace");
    let mut f = robot.follower(period).expect("follower");
    let mut failed = None;
    for k in 0..=n {
        let p = a + (b - a) * (k as f64 / n as f64);
        match f.step(k, k as f64 * period, &p, &r) {
            Ok(_) => {}
            Err(e) => {
                failed = Some((k, p, e));
                break;
            }
        }
    }
    let (k, p, e) = failed.expect("refused");
    assert_eq!(k, expected);
    match &e {
        RobotError::Unreachable {
            tick,
            t_s,
            position_mm,
            model,
            ..
        } => {
            assert_eq!(*tick, expected);
            assert!((t_s - expected as f64 * period).abs() < 1e-12);
            assert_eq!(*position_mm, [p.x, p.y, p.z]);
            assert_eq!(model, "irb2400_10");
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = e.to_string();
    println!("{msg}");
    let head = format!(
        "tick {k} (t = {} s) at ({:.3}, {:.3}, {:.3}) mm is out of reach of irb2400_10",
        k as f64 * period,
        p.x,
        p.y,
        p.z
    );
    assert!(
        msg.starts_with(&head),
        "{msg}\nexpected to start with\n{head}"
    );
    let c = f.finish();
    assert!(!c.reachable);
    assert_eq!(c.unreachable_tick, Some(expected));
    assert_eq!(c.ticks, expected);
}

/// J6 limited to ±400°: a pure J6 rotation from 380° to 420° continues past 400° (rs-opw alone
/// would wrap it) and the first tick beyond is reported as a position violation; and the first
/// tick never starts beyond the limit when a whole turn brings the joint inside.
#[test]
fn multi_turn_limit_is_enforced() {
    let extra = "joint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-60.0, 65.0], [-200.0, 200.0], [-120.0, 120.0], [-400.0, 400.0]]\nmax_joint_velocity_deg_s = [150.0, 150.0, 150.0, 360.0, 360.0, 450.0]\n";
    let text = simple_irb2400(extra).replace(
        "[0.0, 20.0, 10.0, 0.0, 60.0, 0.0]",
        "[0.0, 20.0, 10.0, 0.0, 60.0, 380.0]",
    );
    let robot = build(&text).expect("robot");
    let base = [
        0.0,
        20f64.to_radians(),
        10f64.to_radians(),
        0.0,
        60f64.to_radians(),
        0.0,
    ];
    let n = 400u64; // 380.05° + 0.1° per tick: 399.95° at k = 199, 400.05° at k = 200
    let mut f = robot.follower(0.01).expect("follower");
    for k in 0..=n {
        let mut q = base;
        q[5] = (380.05 + 0.1 * k as f64).to_radians();
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let s = f.step(k, k as f64 * 0.01, &p, &r).expect("reachable");
        assert!(
            (s.q[5] - q[5]).abs() < 1e-9,
            "k={k}: q6 {}° vs {}°",
            s.q[5].to_degrees(),
            q[5].to_degrees()
        );
    }
    let c = f.finish();
    let v = c.first_violation.expect("violation past 400°");
    assert_eq!(
        (v.tick, v.joint, v.kind, v.unit),
        (200, 6, LimitKind::Position, "deg")
    );
    assert!((v.limit - 400.0).abs() < 1e-12);
    assert!((v.value - 400.05).abs() < 1e-7, "{}", v.value);
    assert!((v.excess - 0.05).abs() < 1e-7, "{}", v.excess);
    assert_eq!(c.violation_ticks, 201, "ticks 200..=400");
    assert_eq!(
        c.speed_scale, 1.0,
        "a position violation is not fixed by slowing down"
    );

    // Tick 0 near an initial q6 of 399°: the pose has q6 ≡ 45°; 405° is nearer but outside.
    let text = simple_irb2400(extra).replace(
        "[0.0, 20.0, 10.0, 0.0, 60.0, 0.0]",
        "[0.0, 20.0, 10.0, 0.0, 60.0, 399.0]",
    );
    let robot = build(&text).expect("robot");
    let mut q = base;
    q[5] = 45f64.to_radians();
    let (p, r) = robot.forward_tool(&q).expect("fk");
    let mut f = robot.follower(0.01).expect("follower");
    let s = f.step(0, 0.0, &p, &r).expect("reachable");
    assert!(
        (s.q[5].to_degrees() - 45.0).abs() < 1e-7,
        "q6 = {}°",
        s.q[5].to_degrees()
    );
    assert!(f.finish().first_violation.is_none());
}

/// Tick 0 takes the solution nearest `initial_joints_deg`: the same pose starts in the flipped
/// wrist when the initial joints are flipped.
#[test]
fn first_tick_is_nearest_the_initial_joints() {
    let mut config = demo_robot_config();
    let robot = Robot::from_config(&config).expect("demo");
    let (p, r) = robot.forward_tool(robot.initial_joints_rad()).expect("fk");
    let mut f = robot.follower(0.001).expect("follower");
    let a = f.step(0, 0.0, &p, &r).expect("reachable");
    assert_eq!(robot.configuration(&a.q).wrist, 1);
    let [q1, q2, q3, q4, q5, q6] = config.initial_joints_deg;
    config.initial_joints_deg = [q1, q2, q3, q4 + 180.0, -q5, q6 - 180.0];
    let robot = Robot::from_config(&config).expect("flipped");
    let mut f = robot.follower(0.001).expect("follower");
    let b = f.step(0, 0.0, &p, &r).expect("reachable");
    assert_eq!(robot.configuration(&b.q).wrist, -1);
    assert!((b.q[3] - a.q[3] - PI).abs() < 1e-9 && (b.q[4] + a.q[4]).abs() < 1e-9);
}

/// Rates: J1 turned 1 rad in 100 ticks of 1 ms is 10 rad/s (573°/s) against 150°/s; the
/// first violation, the ratios and the speed scale follow in closed form.
#[test]
fn rate_violations_and_speed_scale() {
    let extra =
        "max_joint_acceleration_deg_s2 = [1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0]\n";
    let robot = build(&simple_irb2400(extra)).expect("robot");
    let q0 = *robot.initial_joints_rad();
    let n = 100u64;
    let period = 0.001;
    let mut f = robot.follower(period).expect("follower");
    for k in 0..=n {
        let mut q = q0;
        q[0] += k as f64 / n as f64;
        let (p, r) = robot.forward_tool(&q).expect("fk");
        let s = f.step(k, k as f64 * period, &p, &r).expect("reachable");
        if k == 1 {
            assert!(
                (s.qdd[0] - 10.0 / period).abs() < 1e-3,
                "qdd_1 = qd_1 / T: {}",
                s.qdd[0]
            );
        }
    }
    let c = f.finish();
    let v = c.first_violation.expect("violation");
    let qd_deg = 10f64.to_degrees();
    assert_eq!((v.tick, v.joint, v.kind), (1, 1, LimitKind::Velocity));
    assert!((v.value - qd_deg).abs() < 1e-6 && (v.limit - 150.0).abs() < 1e-9);
    assert!((v.excess - (qd_deg - 150.0)).abs() < 1e-6);
    assert_eq!(v.unit, "deg/s");
    let speed_ratio = qd_deg / 150.0;
    assert!((c.max_joint_speed_ratio - speed_ratio).abs() < 1e-6);
    assert_eq!(c.max_joint_speed_joint, Some(1));
    // qdd_1 = 10 / T = 1e4 rad/s² against 1000°/s²; later ticks have qdd ≈ 0.
    let accel_ratio = (10.0 / period).to_degrees() / 1000.0;
    let got = c
        .max_joint_acceleration_ratio
        .expect("accel limits configured");
    assert!(
        (got / accel_ratio - 1.0).abs() < 1e-9,
        "{got} vs {accel_ratio}"
    );
    let scale = (1.0 / speed_ratio).min(1.0 / accel_ratio.sqrt());
    assert!(
        (c.speed_scale - scale).abs() < 1e-9,
        "{} vs {scale}",
        c.speed_scale
    );
    assert_eq!(c.violation_ticks, n);
}

#[test]
fn follower_protocol_errors() {
    let robot = build(&simple_irb2400("")).expect("robot");
    assert_eq!(
        robot.follower(0.0).err(),
        Some(RobotError::InvalidPeriod { period_s: 0.0 })
    );
    assert!(robot.follower(f64::NAN).is_err());
    let (p, r) = robot.forward_tool(robot.initial_joints_rad()).expect("fk");
    let mut f = robot.follower(0.001).expect("follower");
    assert_eq!(
        f.step(1, 0.0, &p, &r).err(),
        Some(RobotError::TickOutOfOrder {
            tick: 1,
            expected: 0
        })
    );
    f.step(0, 0.0, &p, &r).expect("tick 0");
    let bad = Vector3::new(f64::NAN, 0.0, 0.0);
    assert_eq!(
        f.step(1, 0.001, &bad, &r).err(),
        Some(RobotError::NonFinitePose {
            tick: 1,
            t_s: 0.001
        })
    );
    f.step(1, 0.001, &p, &r)
        .expect("tick 1 after a refused input");
    assert_eq!(f.finish().ticks, 2);
}

#[test]
fn summary_json_has_the_issue_keys() {
    let robot = build(ISSUE_EXAMPLE).expect("robot");
    let (p, r) = robot
        .forward_tool(&[0.0, 0.3, 0.1, 0.0, 0.8, 0.0])
        .expect("fk");
    let mut f = robot.follower(0.001).expect("follower");
    f.step(0, 0.0, &p, &r).expect("tick");
    let json = serde_json::to_value(lieplan::summary::RobotReport {
        robot: robot.params_summary(),
        checks: f.finish(),
        fk_coplanarity_residual: None,
    })
    .expect("json");
    for key in [
        "model",
        "opw",
        "base",
        "tool",
        "reachable",
        "max_joint_speed_ratio",
        "first_violation",
        "branch_changes",
        "min_abs_q5_deg",
        "fk_max_position_error_mm",
        "fk_max_rotation_error_rad",
        "speed_scale",
        "singular_ticks",
        "max_joint_acceleration_ratio",
    ] {
        assert!(json.get(key).is_some(), "missing {key}: {json}");
    }
    assert!(json["first_violation"].is_null());
    assert!(json["max_joint_acceleration_ratio"].is_null());
    assert_eq!(json["model"], "irb2400_10");
    assert_eq!(
        json["opw"]["c2_mm"]
            .as_f64()
            .map(|v| (v - 705.0).abs() < 1e-9),
        Some(true)
    );
    assert_eq!(json["base"]["position_mm"][1], -900.0);
    // Rz(90°) row by row: [[0, -1, 0], [1, 0, 0], [0, 0, 1]].
    let m = &json["base"]["matrix"];
    assert!((m[0][1].as_f64().expect("number") + 1.0).abs() < 1e-15);
    assert!((m[1][0].as_f64().expect("number") - 1.0).abs() < 1e-15);
    assert_eq!(json["tool"]["position_mm"][2], 150.0);

    // The values, not only the keys. One tick from rest at the pose of q: reached, nothing
    // moved, no branch change, no limit near.
    let num = |key: &str| {
        json[key]
            .as_f64()
            .unwrap_or_else(|| panic!("{key} is a number: {json}"))
    };
    assert_eq!(json["reachable"], true);
    assert_eq!(json["ticks"], 1);
    assert_eq!(num("max_joint_speed_ratio"), 0.0, "one tick from rest");
    assert_eq!(json["branch_changes"], 0);
    assert_eq!(json["singular_ticks"], 0);
    assert_eq!(num("speed_scale"), 1.0);
    // q5 = 0.8 rad (offset 0, sign +1 for the IRB 2400): 45.8366 deg; IK resolves it to ~1e-12
    // rad, 1e-9 deg is that with margin
    assert!(
        (num("min_abs_q5_deg") - 0.8f64.to_degrees()).abs() < 1e-9,
        "{}",
        num("min_abs_q5_deg")
    );
    assert!(num("singularity_threshold_deg") < num("min_abs_q5_deg"));
    // the FK round trip of one IK solution (module docs: ~1e-12 mm, ~1e-15 rad)
    assert!(num("fk_max_position_error_mm") < 1e-9);
    assert!(num("fk_max_rotation_error_rad") < 1e-12);
    assert!(num("fk_max_position_error_mm") <= FK_POSITION_TOLERANCE_MM);
    // the IRB 2400/10's OPW parameters (rs-opw's irb2400_10, as CUSTOM_OPW spells them)
    let opw = &json["opw"];
    for (key, value) in [
        ("a1_mm", 100.0),
        ("a2_mm", -135.0),
        ("b_mm", 0.0),
        ("c1_mm", 615.0),
        ("c2_mm", 705.0),
        ("c3_mm", 755.0),
        ("c4_mm", 85.0),
    ] {
        assert_eq!(opw[key].as_f64(), Some(value), "{key}");
    }
    assert_eq!(
        opw["offsets_deg"],
        serde_json::json!([0.0, 0.0, -90.0, 0.0, 0.0, 0.0])
    );
    assert_eq!(
        opw["sign_corrections"],
        serde_json::json!([1, 1, 1, 1, 1, 1])
    );
    // base and tool as configured: Rz(90°) at (0, −900, 0), identity at (0, 0, 150)
    let close = |v: &serde_json::Value, expect: &[f64]| {
        expect
            .iter()
            .enumerate()
            .all(|(i, e)| (v[i].as_f64().expect("number") - e).abs() < 1e-15)
    };
    assert!(close(&json["base"]["position_mm"], &[0.0, -900.0, 0.0]));
    assert!(close(&json["tool"]["position_mm"], &[0.0, 0.0, 150.0]));
    for (r, (b, t)) in [
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0]),
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]),
    ]
    .iter()
    .enumerate()
    {
        assert!(close(&json["base"]["matrix"][r], b), "base row {r}");
        assert!(close(&json["tool"]["matrix"][r], t), "tool row {r}");
    }
    // the configured limits, reported in the config's units
    assert_eq!(
        json["max_joint_velocity_deg_s"],
        serde_json::json!([150.0, 150.0, 150.0, 360.0, 360.0, 450.0])
    );
    for (j, [lo, hi]) in [
        [-180.0, 180.0],
        [-100.0, 110.0],
        [-60.0, 65.0],
        [-200.0, 200.0],
        [-120.0, 120.0],
        [-400.0, 400.0],
    ]
    .iter()
    .enumerate()
    {
        let got = &json["joint_limits_deg"][j];
        let (g0, g1) = (got[0].as_f64().unwrap(), got[1].as_f64().unwrap());
        // degrees → radians → degrees: a few ulp of 400
        assert!(
            (g0 - lo).abs() < 1e-12 && (g1 - hi).abs() < 1e-12,
            "joint {j}: {got}"
        );
    }

    // Two ticks T = 1 ms apart with known joint steps: the reported ratio is max_j |Δq_j|/T
    // over the configured limits, here joint 3's 0.3 rad/s of 150°/s.
    let qa = [0.0, 0.3, 0.1, 0.0, 0.8, 0.0];
    let dq = [1e-4, -2e-4, 3e-4, 0.0, 5e-4, -1e-4];
    let qb: [f64; 6] = std::array::from_fn(|j| qa[j] + dq[j]);
    let mut f = robot.follower(0.001).expect("follower");
    for (k, q) in [qa, qb].iter().enumerate() {
        let (p, r) = robot.forward_tool(q).expect("fk");
        f.step(k as u64, k as f64 * 0.001, &p, &r).expect("tick");
    }
    let json = serde_json::to_value(lieplan::summary::RobotReport {
        robot: robot.params_summary(),
        checks: f.finish(),
        fk_coplanarity_residual: None,
    })
    .expect("json");
    let vmax = [150.0, 150.0, 150.0, 360.0, 360.0, 450.0f64].map(f64::to_radians);
    let expect = (0..6)
        .map(|j| dq[j].abs() / 0.001 / vmax[j])
        .fold(0.0, f64::max);
    // IK recovers q to ~1e-12 rad: / T = 1e-9 rad/s, / 2.6 rad/s ≈ 4e-10 of the ratio
    let ratio = json["max_joint_speed_ratio"].as_f64().expect("number");
    assert!((ratio - expect).abs() < 1e-8, "{ratio} vs {expect}");
    assert_eq!(json["max_joint_speed_joint"], 3);
    assert_eq!(json["max_joint_speed_tick"], 1);
    assert_eq!(json["ticks"], 2);
    assert_eq!(json["speed_scale"].as_f64(), Some(1.0));
}

// ---------------------------------------------------------------------------------------------
// The demo robot on the paper's scan (Section 4): sampled here, independently of lieplan's
// planner, with the arc-length parametrisation of the parabola in closed form and the
// Lie-algebra interpolation by Rodrigues' formula.

const KAPPA: f64 = 5e-4; // 1/mm
const LENGTH_MM: f64 = 1004.9;

/// Arc length of z = κx² from 0 to x, mm.
fn arc(x: f64) -> f64 {
    let u = 2.0 * KAPPA * x;
    (u * (1.0 + u * u).sqrt() + u.asinh()) / (4.0 * KAPPA)
}

/// x at arc length s from the start x0 (Newton).
fn x_at(s: f64, x0: f64) -> f64 {
    let mut x = x0 + s;
    for _ in 0..60 {
        let g = arc(x) - arc(x0) - s;
        x -= g / (1.0 + (2.0 * KAPPA * x).powi(2)).sqrt();
    }
    x
}

/// Trapezoid of the paper: v = 100 mm/s, a = 100 mm/s², T = 1 ms, N0 = 1000, N = 11049.
fn s_at_tick(k: u64) -> f64 {
    let t = k as f64 * 1e-3;
    if t <= 1.0 {
        50.0 * t * t
    } else if t <= 10.049 {
        50.0 + 100.0 * (t - 1.0)
    } else {
        LENGTH_MM - 50.0 * (11.049 - t).powi(2)
    }
}

#[test]
fn demo_robot_follows_the_scan() {
    let a0 = project(Matrix3::new(
        -0.9407, 0.2361, 0.2434, 0.2434, 0.9699, 0.0, -0.2361, 0.0593, -0.9699,
    ));
    let an = project(Matrix3::new(
        -0.7822, 0.4127, 0.4667, 0.4667, 0.8844, 0.0, -0.4127, 0.2178, -0.8844,
    ));
    let w0 = UnitQuaternion::from_rotation_matrix(&a0).scaled_axis();
    let wn = UnitQuaternion::from_rotation_matrix(&an).scaled_axis();
    // The paper's eq. (35) rotation vectors, to their printed 4 digits (plus the SVD shift).
    for (got, want) in [
        (w0, [0.3553, 2.8753, 0.0439]),
        (wn, [0.6408, 2.5877, 0.1587]),
    ] {
        for i in 0..3 {
            assert!((got[i] - want[i]).abs() < 2e-4, "{got} vs {want:?}");
        }
    }
    assert!(
        (exp_so3(&w0).matrix() - a0.matrix()).norm() < 1e-13,
        "Rodrigues inverts the log"
    );
    // Symmetric x range with the paper's arc length: 2·arc(X) = 1004.9.
    let mut x_end = 480.0;
    for _ in 0..60 {
        x_end -=
            (2.0 * arc(x_end) - LENGTH_MM) / (2.0 * (1.0 + (2.0 * KAPPA * x_end).powi(2)).sqrt());
    }
    assert!((x_end - 484.15).abs() < 0.01, "x_end = {x_end}");

    let robot = Robot::from_config(&demo_robot_config()).expect("demo robot");
    let n = 11049u64;
    let mut f = robot.follower(1e-3).expect("follower");
    let mut q_min = [f64::INFINITY; 6];
    let mut q_max = [f64::NEG_INFINITY; 6];
    let mut q23 = (f64::INFINITY, f64::NEG_INFINITY);
    let mut max_step = 0.0f64;
    let mut prev: Option<[f64; 6]> = None;
    for k in 0..=n {
        let s = s_at_tick(k);
        let x = x_at(s, -x_end);
        let l = s / LENGTH_MM;
        let p = Vector3::new(x, 0.0, KAPPA * x * x);
        let r = exp_so3(&(w0 * (1.0 - l) + wn * l));
        assert!((r * Vector3::z()).z < -0.88, "the tool points down");
        let sample = f
            .step(k, k as f64 * 1e-3, &p, &r)
            .expect("the whole scan is reachable");
        for j in 0..6 {
            q_min[j] = q_min[j].min(sample.q[j].to_degrees());
            q_max[j] = q_max[j].max(sample.q[j].to_degrees());
        }
        let v = (sample.q[1] + sample.q[2]).to_degrees();
        q23 = (q23.0.min(v), q23.1.max(v));
        if let Some(pq) = prev {
            max_step = max_step.max(
                sample
                    .q
                    .iter()
                    .zip(&pq)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max),
            );
        }
        prev = Some(sample.q);
        assert_eq!(
            robot.configuration(&sample.q),
            lieplan::testing::robot::Configuration {
                shoulder: 1,
                elbow: 1,
                wrist: 1
            }
        );
    }
    let c = f.finish();
    println!(
        "demo: joints min {q_min:.1?} max {q_max:.1?} deg, q2+q3 [{:.1}, {:.1}] deg, max step {max_step:.2e} rad\n{}",
        q23.0,
        q23.1,
        serde_json::to_string_pretty(&c).expect("json")
    );
    assert!(c.reachable && c.ticks == n + 1);
    assert!(c.first_violation.is_none(), "{:?}", c.first_violation);
    assert_eq!(c.branch_changes, 0);
    assert_eq!(c.singular_ticks, 0);
    assert!(c.min_abs_q5_deg.expect("ticks") > 60.0);
    assert!(c.max_joint_speed_ratio < 0.1, "{}", c.max_joint_speed_ratio);
    assert_eq!(c.speed_scale, 1.0);
    assert!(
        c.fk_within_tolerance
            && c.fk_max_position_error_mm < 1e-9
            && c.fk_max_rotation_error_rad < 1e-12,
        "{c:?}"
    );
    // Every joint well inside the datasheet ranges, and the IRB 2400's axis 3 read as the
    // parallel-arm angle q2 + q3 inside -60°..65° too.
    let limits = robot.params_summary().joint_limits_deg;
    for j in 0..6 {
        assert!(
            q_min[j] > limits[j][0] + 10.0 && q_max[j] < limits[j][1] - 10.0,
            "joint {}",
            j + 1
        );
    }
    assert!(q23.0 > -50.0 && q23.1 < 55.0, "{q23:?}");
    assert!(max_step < 1e-3, "continuous joints: {max_step}");
    // The initial joints are the first tick's solution rounded to the degree.
    let initial = demo_robot_config().initial_joints_deg;
    let first = {
        let x = -x_end;
        let p = Vector3::new(x, 0.0, KAPPA * x * x);
        let mut f = robot.follower(1e-3).expect("follower");
        f.step(0, 0.0, &p, &exp_so3(&w0)).expect("tick 0").q
    };
    for j in 0..6 {
        assert!(
            (first[j].to_degrees() - initial[j]).abs() <= 0.5,
            "joint {}: {}",
            j + 1,
            first[j].to_degrees()
        );
    }
}

/// Timing of the per-tick follower on the demo scan (release build; not asserted):
/// `cargo test --release --test robot -- --ignored --nocapture follower_time_per_tick`.
#[test]
#[ignore]
fn follower_time_per_tick() {
    let a0 = project(Matrix3::new(
        -0.9407, 0.2361, 0.2434, 0.2434, 0.9699, 0.0, -0.2361, 0.0593, -0.9699,
    ));
    let an = project(Matrix3::new(
        -0.7822, 0.4127, 0.4667, 0.4667, 0.8844, 0.0, -0.4127, 0.2178, -0.8844,
    ));
    let w0 = UnitQuaternion::from_rotation_matrix(&a0).scaled_axis();
    let wn = UnitQuaternion::from_rotation_matrix(&an).scaled_axis();
    let mut x0 = -480.0;
    for _ in 0..60 {
        x0 -= (-2.0 * arc(x0) - LENGTH_MM) / (-2.0 * (1.0 + (2.0 * KAPPA * x0).powi(2)).sqrt());
    }
    let poses: Vec<(Vector3<f64>, Rotation3<f64>)> = (0..=11049u64)
        .map(|k| {
            let s = s_at_tick(k);
            let x = x_at(s, x0);
            let l = s / LENGTH_MM;
            (
                Vector3::new(x, 0.0, KAPPA * x * x),
                exp_so3(&(w0 * (1.0 - l) + wn * l)),
            )
        })
        .collect();
    let robot = Robot::from_config(&demo_robot_config()).expect("demo robot");
    let reps = 50;
    let start = std::time::Instant::now();
    let mut sink = 0.0;
    for _ in 0..reps {
        let mut f = robot.follower(1e-3).expect("follower");
        for (k, (p, r)) in poses.iter().enumerate() {
            sink += f
                .step(k as u64, k as f64 * 1e-3, p, r)
                .expect("reachable")
                .q[0];
        }
        sink += f.finish().max_joint_speed_ratio;
    }
    let per_tick = start.elapsed().as_secs_f64() / (reps * poses.len()) as f64;
    println!(
        "follower: {:.0} ns per tick ({} ticks x {reps}; checksum {sink:.3})",
        per_tick * 1e9,
        poses.len()
    );
}

/// A frame given by its position alone is not rotated, as a frame left out is the
/// identity (it was refused as having no orientation).
#[test]
fn a_frame_with_a_position_alone_is_not_rotated() {
    let robot = build(&simple_irb2400(
        "base = { position_mm = [10.0, -20.0, 30.0] }\ntool = { position_mm = [0.0, 0.0, 150.0] }\n",
    ))
    .expect("a position alone is a frame");
    let base = robot.platform_from_base();
    assert_eq!(base.translation.vector, Vector3::new(10.0, -20.0, 30.0));
    assert_eq!(
        base.rotation.to_rotation_matrix().matrix(),
        &Matrix3::identity()
    );
    let tool = robot.flange_from_tool();
    assert_eq!(tool.translation.vector, Vector3::new(0.0, 0.0, 150.0));
    assert_eq!(
        tool.rotation.to_rotation_matrix().matrix(),
        &Matrix3::identity()
    );
}
