//! `[robot] urdf`: the OPW model derived from a URDF against two independent routes — the
//! URDF's own chain of joint transforms (forward kinematics with no OPW in it) and the presets
//! (rs-opw's published parameters with lieplan's datasheet limits) — and the refusals.
//!
//! The URDFs of tests/data/urdf are written from the arms' datasheet geometry in the style of
//! xacro-expanded ROS-Industrial support packages (see the comment at the top of each).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use lieplan::testing::robot::urdf::{UrdfArm, UrdfError};
use lieplan::{
    config::RobotConfig,
    testing::robot::{Robot, RobotError},
};
use nalgebra::IsometryMatrix3;
use proptest::prelude::*;

use common::{scratch, Scratch};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/urdf")
        .join(name)
}

fn arm(name: &str) -> UrdfArm {
    UrdfArm::read(&data(name), None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The OPW arms of tests/data/urdf.
const OPW_ARMS: [&str; 3] = [
    "irb2400_10.urdf",
    "kr6_r700_sixx.urdf",
    "m10ia_dh_frames.urdf",
];

/// Position (mm) and rotation (rad) distance between two poses.
fn distance(a: &IsometryMatrix3<f64>, b: &IsometryMatrix3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        lieplan::so3::angle_between(&a.rotation, &b.rotation),
    )
}

fn robot_config(toml_text: &str) -> RobotConfig {
    #[derive(serde::Deserialize)]
    struct Top {
        robot: RobotConfig,
    }
    toml::from_str::<Top>(toml_text)
        .unwrap_or_else(|e| panic!("parse failed: {e}"))
        .robot
}

fn robot(toml_text: &str) -> Result<Robot, RobotError> {
    Robot::from_config_in(&robot_config(toml_text), &data(""))
}

/// Joints at fractions `f` (each in [0, 1)) of each joint's range (the URDF's `<limit>`s).
fn joints_at(arm: &UrdfArm, f: [f64; 6]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let [lo, hi] = arm.limits_rad[i].expect("every test arm has limits");
        lo + (hi - lo) * f[i]
    })
}

fn fractions() -> impl Strategy<Value = [f64; 6]> {
    proptest::array::uniform6(0.0f64..1.0)
}

proptest! {
    #![proptest_config(common::proptest_config(256))]

    /// The derived offsets and signs: the OPW model's flange (rs-opw's FK, then the fixed
    /// flange transform) equals the URDF chain's own product of joint transforms on random
    /// joints within the limits. 1e-9 mm and 1e-9 rad: both routes are exact up to rounding,
    /// ~1e-13 relative on ~1,500 mm (rs-opw's metres and a few dozen products).
    #[test]
    fn the_opw_model_is_the_urdf_chain(which in 0usize..3, f in fractions()) {
        let arm = arm(OPW_ARMS[which]);
        let q = joints_at(&arm, f);
        let urdf = arm.forward_urdf(&q);
        let opw = arm.forward_opw(&q).unwrap();
        let (dp, dr) = distance(&urdf, &opw);
        prop_assert!(dp < 1e-9 && dr < 1e-9, "{}: q = {q:?}: {dp:e} mm, {dr:e} rad", OPW_ARMS[which]);
    }
}

#[test]
fn the_flange_is_tool0_and_the_base_the_parent_of_joint_1() {
    let kr6 = arm("kr6_r700_sixx.urdf");
    assert_eq!(kr6.chain.base_link, "kr6_base_link");
    assert_eq!(kr6.chain.flange_link, "kr6_tool0");
    let names: Vec<&str> = kr6.chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "kr6_joint_a1",
            "kr6_joint_a2",
            "kr6_joint_a3",
            "kr6_joint_a4",
            "kr6_joint_a5",
            "kr6_joint_a6"
        ]
    );
    // the Fanuc-like arm hangs from a `world` link 1.2 m away: it is not part of the base
    let m10 = arm("m10ia_dh_frames.urdf");
    assert_eq!(m10.chain.base_link, "base_link");
    assert_eq!(m10.chain.flange_link, "tool0");
}

/// The preset and the URDF of the same arm, with the same base, tool and start.
const PAIRS: [(&str, &str); 2] = [
    ("irb2400_10", "irb2400_10.urdf"),
    ("kuka_kr6_r700_sixx", "kr6_r700_sixx.urdf"),
];

fn robot_text(source: &str) -> String {
    format!(
        "[robot]\n{source}\nbase = {{ position_mm = [10.0, -900.0, 5.0], euler_xyz_deg = [0.0, 0.0, 90.0] }}\n\
         tool = {{ position_mm = [0.0, 20.0, 150.0], euler_xyz_deg = [10.0, 0.0, 30.0] }}\n\
         initial_joints_deg = [0.0, -10.0, 20.0, 0.0, 30.0, 0.0]\n"
    )
}

/// The OPW parameters, offsets, signs, limits and speeds taken from the URDF are the preset's
/// (rs-opw's published parameters, lieplan's datasheet limits): lengths to 1e-9 mm, angles to
/// 1e-9 deg (the URDF's limits are the datasheet's degrees printed in rad to 17 digits).
#[test]
fn the_urdf_gives_the_presets_model_and_limits() {
    for (preset, file) in PAIRS {
        let p = robot(&robot_text(&format!("model = \"{preset}\"")))
            .unwrap()
            .params_summary();
        let u = robot(&robot_text(&format!("urdf = \"{file}\"")))
            .unwrap()
            .params_summary();
        let (po, uo) = (p.opw, u.opw);
        let lengths = |o: &lieplan::config::OpwConfig| {
            [o.a1_mm, o.a2_mm, o.b_mm, o.c1_mm, o.c2_mm, o.c3_mm, o.c4_mm]
        };
        for (a, b) in lengths(&po).iter().zip(lengths(&uo)) {
            assert!(
                (a - b).abs() < 1e-9,
                "{file}: lengths {po:?} against {uo:?}"
            );
        }
        for j in 0..6 {
            assert!(
                (po.offsets_deg[j] - uo.offsets_deg[j]).abs() < 1e-9,
                "{file}: offsets {:?} against {:?}",
                po.offsets_deg,
                uo.offsets_deg
            );
            for k in 0..2 {
                assert!(
                    (p.joint_limits_deg[j][k] - u.joint_limits_deg[j][k]).abs() < 1e-9,
                    "{file}: limits {:?} against {:?}",
                    p.joint_limits_deg,
                    u.joint_limits_deg
                );
            }
            assert!(
                (p.max_joint_velocity_deg_s[j] - u.max_joint_velocity_deg_s[j]).abs() < 1e-9,
                "{file}: speeds"
            );
        }
        assert_eq!(po.sign_corrections, uo.sign_corrections, "{file}");
        assert_eq!(u.model, format!("urdf:{}", arm(file).robot_name));
        assert!(u.limits_source.starts_with("URDF ") && u.limits_source.ends_with(file));
        let urdf = u.urdf.expect("the summary names the URDF");
        assert!(urdf.fk_deviation_mm < 1e-9, "{}", urdf.fk_deviation_mm);
        assert_eq!(p.tool, u.tool, "robot.tool is reported as given");
    }
}

proptest! {
    #![proptest_config(common::proptest_config(128))]

    /// The same joints put the tool at the same place through either route (1e-9 mm, rad).
    #[test]
    fn preset_and_urdf_robots_agree(which in 0usize..2, f in fractions()) {
        let (preset, file) = PAIRS[which];
        let p = robot(&robot_text(&format!("model = \"{preset}\""))).unwrap();
        let u = robot(&robot_text(&format!("urdf = \"{file}\""))).unwrap();
        let q = joints_at(&arm(file), f);
        let (pp, pr) = p.forward_tool(&q).unwrap();
        let (up, ur) = u.forward_tool(&q).unwrap();
        prop_assert!((pp - up).norm() < 1e-9, "{file}: {q:?}");
        prop_assert!(lieplan::so3::angle_between(&pr, &ur) < 1e-9, "{file}: {q:?}");
    }
}

/// Runs `lieplan <args> --out DIR` and returns DIR.
fn run_cli(dir: &Path, args: &[&str]) -> PathBuf {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = dir.join(format!("out-{}", RUNS.fetch_add(1, Ordering::Relaxed)));
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the lieplan binary runs");
    assert!(
        o.status.success(),
        "lieplan {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// q1..q6 of every tick of `file` (joints.csv, scan.csv), rad.
fn joints_of(out: &Path, file: &str) -> Vec<[f64; 6]> {
    let mut reader = csv::Reader::from_path(out.join(file)).unwrap();
    let headers = reader.headers().unwrap().clone();
    let cols: Vec<usize> = (1..=6)
        .map(|j| headers.iter().position(|h| h == format!("q{j}")).unwrap())
        .collect();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            std::array::from_fn(|j| r[cols[j]].parse().unwrap())
        })
        .collect()
}

/// `lieplan <command>` with `[robot] model = ...` and the same config with `urdf = ...` (the
/// file copied beside the config, as a user keeps it): the same joints on every tick, to
/// 1e-9 rad (both routes solve the same OPW model; they differ by rounding in the offsets,
/// ~1e-16).
fn same_joints(command: &str, name: &str, config: &str, preset: &str, file: &str) {
    let dir = scratch(name, Scratch::Empty);
    std::fs::copy(data(file), dir.join(file)).unwrap();
    let with_preset = dir.join("preset.toml");
    let with_urdf = dir.join("urdf.toml");
    let model = format!("model = \"{preset}\"");
    assert!(config.contains(&model));
    std::fs::write(&with_preset, config).unwrap();
    std::fs::write(
        &with_urdf,
        config.replace(&model, &format!("urdf = \"{file}\"")),
    )
    .unwrap();
    let csv = if command == "scan" {
        "scan.csv"
    } else {
        "joints.csv"
    };
    let a = joints_of(
        &run_cli(&dir, &[command, with_preset.to_str().unwrap()]),
        csv,
    );
    let b = joints_of(&run_cli(&dir, &[command, with_urdf.to_str().unwrap()]), csv);
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 1000, "{name}: {} ticks", a.len());
    let worst = a
        .iter()
        .zip(&b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0f64, f64::max);
    assert!(worst < 1e-9, "{name}: joints differ by up to {worst:e} rad");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_blade_section_plans_to_the_same_joints_on_the_irb2400_urdf() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-section");
    let text = std::fs::read_to_string(example.join("blade-section.toml")).unwrap();
    let points = example.join("section.csv");
    let text = text.replace(
        "points = \"section.csv\"",
        &format!("points = {:?}", points.to_str().unwrap()),
    );
    same_joints("plan", "irb2400", &text, "irb2400_10", "irb2400_10.urdf");
}

#[test]
fn a_line_plans_to_the_same_joints_on_the_kr6_urdf() {
    let text = r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 500.0

[path]
line = { from_mm = [-100.0, 0.0, 50.0], to_mm = [100.0, 0.0, 50.0] }

[orientation]
method = "lie-algebra"
start = { matrix = [[-0.9407, 0.2361, 0.2434], [0.2434, 0.9699, 0.0], [-0.2361, 0.0593, -0.9699]] }
end = { euler_xyz_deg = [180.0, 20.0, -60.0] }

[robot]
model = "kuka_kr6_r700_sixx"
base = { position_mm = [0.0, -450.0, -300.0], euler_xyz_deg = [0.0, 0.0, 90.0] }
tool = { position_mm = [0.0, 0.0, 100.0], euler_xyz_deg = [0.0, 0.0, 30.0] }
initial_joints_deg = [0.0, -90.0, 90.0, 0.0, 45.0, 0.0]
"#;
    same_joints(
        "plan",
        "kr6",
        text,
        "kuka_kr6_r700_sixx",
        "kr6_r700_sixx.urdf",
    );
}

/// The ABB file with `from` replaced by `to` (which must occur once).
fn abb_with(from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(data("irb2400_10.urdf")).unwrap();
    assert_eq!(text.matches(from).count(), 1, "{from}");
    text.replace(from, to)
}

fn refusal(text: &str) -> UrdfError {
    match UrdfArm::parse(text, None) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

fn not_opw_at(e: &UrdfError) -> (String, usize) {
    match e {
        UrdfError::NotOpw { joint, index, .. } => (joint.clone(), *index),
        other => panic!("not a NotOpw refusal: {other}"),
    }
}

#[test]
fn a_ur_like_arm_is_refused_as_not_opw_naming_the_joint() {
    let e = UrdfArm::read(&data("ur5e_like_not_opw.urdf"), None).unwrap_err();
    assert_eq!(not_opw_at(&e), ("wrist_1_joint".to_string(), 4), "{e}");
    // through the config: one line naming the file, the joint and what is wrong
    let msg = robot(&robot_text("urdf = \"ur5e_like_not_opw.urdf\""))
        .unwrap_err()
        .to_string();
    assert!(!msg.contains('\n'), "{msg}");
    assert!(msg.starts_with("robot.urdf = \""), "{msg}");
    assert!(msg.contains("ur5e_like_not_opw.urdf\": joint \"wrist_1_joint\" (J4): its axis is 90.0000° from perpendicular to J2/J3's"), "{msg}");
    assert!(msg.contains("not an OPW arm"), "{msg}");
}

#[test]
fn offsets_that_break_the_ortho_parallel_base_are_refused() {
    // J2 tilted 2° out of the horizontal: not perpendicular to J1
    let e = refusal(&abb_with(
        "<origin xyz=\"0.1 0 0.615\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0.1 0 0.615\" rpy=\"0.03490658503988659 0 0\"/>",
    ));
    assert_eq!(not_opw_at(&e), ("joint_2".to_string(), 2), "{e}");
    assert!(
        e.to_string().contains("2.0000° from perpendicular to J1's"),
        "{e}"
    );
    // J3 turned 1° about the upper arm: not parallel to J2
    let e = refusal(&abb_with(
        "<origin xyz=\"0 0 0.705\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0 0 0.705\" rpy=\"0 0 0.017453292519943295\"/>",
    ));
    assert_eq!(not_opw_at(&e), ("joint_3".to_string(), 3), "{e}");
    assert!(
        e.to_string().contains("1.0000° from parallel to J2's"),
        "{e}"
    );
    // J1 off the base origin
    let e = refusal(&abb_with(
        "type=\"revolute\">\n    <origin xyz=\"0 0 0\"",
        "type=\"revolute\">\n    <origin xyz=\"0.05 0 0\"",
    ));
    assert_eq!(not_opw_at(&e), ("joint_1".to_string(), 1), "{e}");
    assert!(e.to_string().contains("50.000 mm from the origin"), "{e}");
}

#[test]
fn a_wrist_that_is_not_spherical_is_refused() {
    // J5 20 mm beside the forearm roll axis: J4 and J5 miss each other by 20 mm
    let e = refusal(&abb_with(
        "<origin xyz=\"0.355 0 0\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0.355 0 0.02\" rpy=\"0 0 0\"/>",
    ));
    assert_eq!(not_opw_at(&e), ("joint_5".to_string(), 5), "{e}");
    assert!(
        e.to_string()
            .contains("misses J4's by 20.000 mm: the wrist is not spherical"),
        "{e}"
    );
    // the flange axis 5 mm off the wrist centre
    let e = refusal(&abb_with(
        "<origin xyz=\"0.085 0 0\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0.085 0.005 0\" rpy=\"0 0 0\"/>",
    ));
    assert_eq!(not_opw_at(&e), ("joint_6".to_string(), 6), "{e}");
    assert!(
        e.to_string()
            .contains("misses the J4/J5 wrist centre by 5.000 mm"),
        "{e}"
    );
}

#[test]
fn a_chain_without_six_revolute_joints_is_refused() {
    // joint 6 made fixed: five revolute joints
    let e = refusal(&abb_with(
        "<joint name=\"joint_6\" type=\"revolute\">",
        "<joint name=\"joint_6\" type=\"fixed\">",
    ));
    assert_eq!(
        e.to_string(),
        "the chain from the root link has 5 revolute joints (joint_1, joint_2, joint_3, joint_4, joint_5), an arm needs six"
    );
    // joint 2 made prismatic
    let e = refusal(&abb_with(
        "<joint name=\"joint_2\" type=\"revolute\">",
        "<joint name=\"joint_2\" type=\"prismatic\">",
    ));
    assert!(e.to_string().starts_with("joint \"joint_2\" (line "), "{e}");
    assert!(e.to_string().contains("is prismatic, not revolute"), "{e}");
    // a second moving branch at link_1 (a dual-arm cell or a camera pan): ambiguous
    let e = refusal(&abb_with(
        "<link name=\"base\"/>",
        "<link name=\"base\"/>\n  <link name=\"camera\"/>\n  <joint name=\"camera_pan\" type=\"revolute\"><parent link=\"link_1\"/><child link=\"camera\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\"/></joint>",
    ));
    assert!(e.to_string().contains("branches at link \"link_1\""), "{e}");
    // ... which the names settle
    let names = [
        "joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6",
    ]
    .map(String::from);
    let text = abb_with(
        "<link name=\"base\"/>",
        "<link name=\"base\"/>\n  <link name=\"camera\"/>\n  <joint name=\"camera_pan\" type=\"revolute\"><parent link=\"link_1\"/><child link=\"camera\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" velocity=\"1\"/></joint>",
    );
    let a = UrdfArm::parse(&text, Some(&names)).unwrap();
    assert_eq!(a.chain.joints[1].name, "joint_2");
    let mut wrong = names.clone();
    wrong[3] = "joint_44".to_string();
    let e = UrdfArm::parse(&text, Some(&wrong)).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("robot.urdf_joints[3] = \"joint_44\" is no joint of the file"),
        "{e}"
    );
    // names out of chain order
    let mut swapped = names.clone();
    swapped.swap(1, 2);
    let e = UrdfArm::parse(&text, Some(&swapped)).unwrap_err();
    assert!(e.to_string().contains("does not follow"), "{e}");
}

#[test]
fn xacro_left_unexpanded_is_refused() {
    let macro_file = "<?xml version=\"1.0\"?>\n<robot xmlns:xacro=\"http://wiki.ros.org/xacro\">\n  <xacro:macro name=\"arm\" params=\"prefix\">\n    <link name=\"${prefix}base_link\"/>\n  </xacro:macro>\n</robot>\n";
    let e = refusal(macro_file);
    assert_eq!(
        e,
        UrdfError::Xacro {
            line: 3,
            what: "<xacro:macro>".to_string()
        }
    );
    assert!(e.to_string().contains("expand it with xacro first"), "{e}");
    // an expression left in an otherwise plain file
    let e = refusal(&abb_with(
        "upper=\"1.9198621771937625\"",
        "upper=\"${radians(110)}\"",
    ));
    assert!(matches!(e, UrdfError::Xacro { .. }), "{e}");
    assert!(e.to_string().contains("upper=\"${radians(110)}\""), "{e}");
    // xacro: elements without the namespace declared (not even XML then)
    let e = refusal("<robot>\n<xacro:include filename=\"x.xacro\"/>\n</robot>\n");
    assert!(matches!(e, UrdfError::Xacro { line: 2, .. }), "{e}");
}

#[test]
fn a_joint_without_limits_needs_them_from_the_config() {
    let text = abb_with(
        "<joint name=\"joint_6\" type=\"revolute\">",
        "<joint name=\"joint_6\" type=\"continuous\">",
    );
    let dir = scratch("continuous", Scratch::Empty);
    std::fs::write(dir.join("arm.urdf"), &text).unwrap();
    let config = |extra: &str| {
        let mut c = robot_config(&format!("{}{extra}", robot_text("urdf = \"arm.urdf\"")));
        c.initial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0];
        c
    };
    let e = Robot::from_config_in(&config(""), &dir)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("joint \"joint_6\" (J6) has no position limits in the URDF"),
        "{e}"
    );
    assert!(e.contains("give robot.joint_limits_deg"), "{e}");
    // the config's limits replace the URDF's; its speeds stay
    let r = Robot::from_config_in(
        &config("joint_limits_deg = [[-90.0, 90.0], [-90.0, 90.0], [-60.0, 60.0], [-180.0, 180.0], [-120.0, 120.0], [-360.0, 360.0]]\n"),
        &dir,
    )
    .unwrap();
    let s = r.params_summary();
    assert_eq!(s.limits_source, "config");
    assert_eq!(s.joint_limits_deg[5], [-360.0, 360.0]);
    assert!((s.max_joint_velocity_deg_s[5] - 450.0).abs() < 1e-9);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn urdf_excludes_model_and_urdf_joints_needs_urdf() {
    let e = robot(&robot_text(
        "model = \"irb2400_10\"\nurdf = \"irb2400_10.urdf\"",
    ))
    .unwrap_err();
    assert_eq!(e, RobotError::ModelSource { found: "several" });
    let e = robot(&robot_text(
        "model = \"irb2400_10\"\nurdf_joints = [\"a\", \"b\", \"c\", \"d\", \"e\", \"f\"]",
    ))
    .unwrap_err();
    assert!(e.to_string().starts_with("robot.urdf_joints "), "{e}");
}

#[test]
fn the_blade_scan_scans_to_the_same_joints_on_the_irb2400_urdf() {
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let text = std::fs::read_to_string(example.join("blade-scan.toml")).unwrap();
    let points = example.join("blade.csv");
    let from = "points = \"blade.csv\"";
    assert!(text.contains(from));
    let text = text.replace(from, &format!("points = {:?}", points.to_str().unwrap()));
    same_joints("scan", "blade-scan", &text, "irb2400_10", "irb2400_10.urdf");
}

#[test]
fn broken_xml_is_refused_with_its_line() {
    let e = refusal(&abb_with(
        "<link name=\"link_3\"/>",
        "<link name=\"link_3\">",
    ));
    assert!(matches!(e, UrdfError::Xml { .. }), "{e}");
    assert!(e.to_string().contains("not well-formed XML"), "{e}");
    let e = refusal("<sdf version=\"1.6\"><model name=\"arm\"/></sdf>");
    assert_eq!(
        e.to_string(),
        "line 1: the root element is <sdf>, a URDF's is <robot>"
    );
}

/// The CLI refuses a non-OPW URDF in one line naming the config, the URDF and the joint, and
/// exits non-zero.
#[test]
fn the_cli_refuses_a_non_opw_urdf_in_one_line() {
    let dir = scratch("cli-refusal", Scratch::Empty);
    let file = "ur5e_like_not_opw.urdf";
    std::fs::copy(data(file), dir.join(file)).unwrap();
    let config = dir.join("ur.toml");
    std::fs::write(
        &config,
        format!(
            "[motion]\nperiod_s = 0.001\nmax_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 100.0\n\n\
             [path]\nline = {{ from_mm = [0.0, 0.0, 0.0], to_mm = [100.0, 0.0, 0.0] }}\n\n\
             [orientation]\nmethod = \"geodesic\"\nstart = {{ euler_xyz_deg = [180.0, 0.0, 0.0] }}\n\
             end = {{ euler_xyz_deg = [180.0, 0.0, 0.0] }}\n\n{}",
            robot_text(&format!("urdf = \"{file}\""))
        ),
    )
    .unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", config.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("ur.toml"), "{err}");
    assert!(
        err.contains(&format!("{file}\": joint \"wrist_1_joint\" (J4)")),
        "{err}"
    );
    assert!(!dir.join("out").exists(), "nothing is written");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A file that prints π/2 as 1.5708 (3.7e-6 rad off, as many vendor files do) is accepted: its
/// axes are within the 1e-5 tolerance of OPW's; the OPW model is the ideal arm, and
/// `fk_deviation` says how far the file's own chain is from it (~3.7e-6 rad over ~1.5 m).
#[test]
fn a_file_with_four_digit_right_angles_is_accepted_and_its_deviation_reported() {
    let text = std::fs::read_to_string(data("m10ia_dh_frames.urdf")).unwrap();
    let rounded = text.replace("1.5707963267948966", "1.5708");
    assert!(rounded.matches("1.5708").count() >= 3);
    let exact = UrdfArm::parse(&text, None).unwrap();
    let arm = UrdfArm::parse(&rounded, None).unwrap();
    let (dev, _) = arm.fk_deviation();
    let (dev_exact, _) = exact.fk_deviation();
    assert!(dev_exact < 1e-9, "{dev_exact}");
    eprintln!("1.5708 for pi/2: fk_deviation {dev:.6} mm (exact file: {dev_exact:e} mm)");
    // 3.7e-6 rad at up to ~1.8 m (flange reach plus 1000 mm per rad of orientation): 1e-4 ..
    // 0.03 mm
    assert!(dev > 1e-4 && dev < 0.03, "{dev}");
    let (p, e) = (arm.parameters, exact.parameters);
    assert!(
        (p.c2 - e.c2).abs() < 1e-8 && (p.c3 - e.c3).abs() < 1e-8,
        "{p:?}"
    );
    assert_eq!(p.sign_corrections, e.sign_corrections);
}

/// `<limit lower="-1e308" upper="1e308">` on joint_5 — a user's way of saying "no limit" —
/// had the check of the derived OPW model sample joint 5 at `lo + (hi − lo)·f`, where
/// `hi − lo` overflows: the arm was refused as "departs from it by inf mm at joints
/// [..., inf, ...]". The check now samples within ±2π as `lo·(1 − f) + hi·f` and passes
/// (finite joints, deviation ~0); the limit itself is then refused only as not expressible
/// in degrees, by its joint, and with `robot.joint_limits_deg` given the arm plans.
#[test]
fn a_urdf_limit_of_1e308_passes_the_opw_check_and_plans_with_config_limits() {
    let j5 = "lower=\"-2.0943951023931953\" upper=\"2.0943951023931953\"";
    let text = abb_with(j5, "lower=\"-1e308\" upper=\"1e308\"");
    let arm = UrdfArm::parse(&text, None).unwrap_or_else(|e| panic!("{e}"));
    let (dev, q) = arm.fk_deviation();
    assert!(dev.is_finite() && dev < 1e-6, "{dev} mm at {q:?}");
    assert!(q.iter().all(|v| v.is_finite()), "{q:?}");
    assert_eq!(arm.limits_rad[4], Some([-1e308, 1e308]));
    match arm.joint_limits_deg() {
        Err(e) => {
            let e = e.to_string();
            assert!(
                e.contains("joint_5") && e.contains("overflows in degrees"),
                "{e}"
            );
        }
        Ok(l) => panic!("accepted as {l:?} deg"),
    }

    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-section");
    let config = std::fs::read_to_string(example.join("blade-section.toml")).unwrap();
    let points = example.join("section.csv");
    let model = "model = \"irb2400_10\"";
    assert!(config.contains(model));
    let config = config
        .replace(
            "points = \"section.csv\"",
            &format!("points = {:?}", points.to_str().unwrap()),
        )
        .replace(
            model,
            "urdf = \"arm.urdf\"\njoint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-60.0, 65.0], [-200.0, 200.0], [-1e300, 1e300], [-400.0, 400.0]]",
        );
    let dir = scratch("urdf-limit-1e308", Scratch::Empty);
    std::fs::write(dir.join("arm.urdf"), &text).unwrap();
    std::fs::write(dir.join("plan.toml"), &config).unwrap();
    let out = run_cli(&dir, &["plan", dir.join("plan.toml").to_str().unwrap()]);
    let joints = joints_of(&out, "joints.csv");
    assert!(joints.len() > 1000, "{} ticks", joints.len());
    assert!(joints.iter().flatten().all(|v| v.is_finite()));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A flange link whose z is not the J6 axis (ROS-Industrial's older ABB files put `tool0` on
/// link_6 unturned, x along J6): the fixed OPW-flange-to-flange turn goes in front of
/// `robot.tool`, so the tool given in that flange, Ry(90°)·T, is the preset's tool T — the
/// same tool poses and the same IK solutions on spread joints (1e-9 mm, rad).
#[test]
fn a_flange_frame_off_the_opw_convention_is_composed_into_the_tool() {
    let dir = scratch("flange", Scratch::Empty);
    let text = abb_with(
        "<origin xyz=\"0 0 0\" rpy=\"0 1.5707963267948966 0\"/>",
        "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>",
    );
    std::fs::write(dir.join("arm.urdf"), text).unwrap();
    let tool = IsometryMatrix3::from_parts(
        nalgebra::Translation3::new(0.0, 20.0, 150.0),
        lieplan::so3::from_euler_xyz(10f64.to_radians(), 0.0, 30f64.to_radians()),
    );
    let turn = IsometryMatrix3::from_parts(
        nalgebra::Translation3::identity(),
        nalgebra::Rotation3::from_axis_angle(
            &nalgebra::Vector3::y_axis(),
            std::f64::consts::FRAC_PI_2,
        ),
    );
    let in_flange = turn * tool;
    let m = in_flange.rotation.matrix();
    let t = in_flange.translation.vector;
    let rows: Vec<String> = (0..3)
        .map(|r| format!("[{:?}, {:?}, {:?}]", m[(r, 0)], m[(r, 1)], m[(r, 2)]))
        .collect();
    let urdf_text = format!(
        "[robot]\nurdf = \"arm.urdf\"\nbase = {{ position_mm = [10.0, -900.0, 5.0], euler_xyz_deg = [0.0, 0.0, 90.0] }}\n\
         tool = {{ position_mm = [{:?}, {:?}, {:?}], matrix = [{}] }}\n\
         initial_joints_deg = [0.0, -10.0, 20.0, 0.0, 30.0, 0.0]\n",
        t.x,
        t.y,
        t.z,
        rows.join(", ")
    );
    let u = Robot::from_config_in(&robot_config(&urdf_text), &dir).unwrap();
    let p = robot(&robot_text("model = \"irb2400_10\"")).unwrap();
    let abb = arm("irb2400_10.urdf");
    let alphas = [0.618, 0.414, 0.732, 0.236, 0.646, 0.317];
    for k in 0..50 {
        let f: [f64; 6] = std::array::from_fn(|i| ((k as f64 + 0.5) * alphas[i]).fract());
        let q = joints_at(&abb, f);
        let (pp, pr) = p.forward_tool(&q).unwrap();
        let (up, ur) = u.forward_tool(&q).unwrap();
        assert!((pp - up).norm() < 1e-9, "{q:?}: {:e} mm", (pp - up).norm());
        assert!(lieplan::so3::angle_between(&pr, &ur) < 1e-9, "{q:?}");
        let (a, b) = (p.solutions(&pp, &pr), u.solutions(&pp, &pr));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            for j in 0..6 {
                // solutions are wrapped to (−π, π]: compare modulo a turn
                let d = (x[j] - y[j] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                assert!(d.abs() < 1e-9, "{q:?}: {x:?} against {y:?}");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// irb2400_10.urdf with `n` fixed joints in a line before the arm: world → f1 → … → fn →
/// base_link, each a 1 mm step up, on one line each (as a generated cell file puts them).
fn with_fixed_joints_before(n: usize) -> String {
    let text = std::fs::read_to_string(data("irb2400_10.urdf")).expect("the test file reads");
    let mut chain = String::with_capacity(n * 160);
    for i in 0..n {
        let parent = if i == 0 {
            "world".to_string()
        } else {
            format!("f{i}")
        };
        let child = if i + 1 == n {
            "base_link".to_string()
        } else {
            format!("f{}", i + 1)
        };
        chain.push_str(&format!(
            "  <link name=\"{child}x\"/>\n  <joint name=\"fixed{i}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"0 0 0.001\"/></joint>\n"
        ));
    }
    text.replacen(
        "<material name=\"abb_orange\">",
        &format!("{chain}  <material name=\"abb_orange\">"),
        1,
    )
}

/// A URDF with many fixed joints before the arm reads in linear time (issue 35: it was
/// quadratic, 5k joints 0.33 s, 20k 5.8 s, because every joint's line number was counted from
/// the start of the text). 2,500 and 40,000 joints, best of three each: linear is a ratio of
/// 16, quadratic 256; 3 × 16 leaves room for a loaded machine (12.7 at 8× the joints, measured
/// at load 7 on 2 cores) and still catches it. The chain
/// found is the same arm.
#[test]
fn many_fixed_joints_before_the_arm_read_in_linear_time() {
    let plain = arm("irb2400_10.urdf");
    let best_s = |n: usize| -> f64 {
        let text = with_fixed_joints_before(n);
        (0..3)
            .map(|_| {
                let t = std::time::Instant::now();
                let arm = UrdfArm::parse(&text, None).unwrap_or_else(|e| panic!("{n}: {e}"));
                let s = t.elapsed().as_secs_f64();
                // the chain starts at base_link: the same arm as the file alone
                let q = [0.1, -0.2, 0.3, -0.4, 0.5, -0.6];
                let (a, b) = (arm.forward_urdf(&q), plain.forward_urdf(&q));
                assert_eq!(distance(&a, &b), (0.0, 0.0), "{n}");
                s
            })
            .fold(f64::INFINITY, f64::min)
    };
    let (t1, t16) = (best_s(2_500), best_s(40_000));
    println!(
        "2,500 fixed joints in {t1:.2e} s, 40,000 in {t16:.2e} s: ratio {:.2} (linear: 16)",
        t16 / t1
    );
    assert!(t16 / t1 < 16.0 * 3.0, "t(40k)/t(2.5k) = {:.2}", t16 / t1);
}
