//! Every config in examples/ plans from a fresh clone, and each shows what its README says.

use std::fs;
use std::path::Path;
use std::process::Command;

fn plan(name: &str) -> (serde_json::Value, String) {
    let (s, stdout, _) = plan_with_joints(name);
    (s, stdout)
}

/// The plan's summary, stdout and joints.csv rows (numbers).
fn plan_with_joints(name: &str) -> (serde_json::Value, String, Vec<Vec<f64>>) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = root
        .join("examples")
        .join(name)
        .join(format!("{name}.toml"));
    let out = std::env::temp_dir().join(format!("lieplan-example-{}-{name}", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args([
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let s = serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // joints.csv exists when the config has a robot
    let joints_csv = fs::read_to_string(out.join("joints.csv")).unwrap_or_default();
    let mut lines = joints_csv.lines();
    if !joints_csv.is_empty() {
        assert_eq!(
            lines.next(),
            Some("k,t,q1,q2,q3,q4,q5,q6,qd1,qd2,qd3,qd4,qd5,qd6,qdd1,qdd2,qdd3,qdd4,qdd5,qdd6")
        );
    }
    let joints = lines
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    fs::remove_dir_all(&out).unwrap();
    (s, String::from_utf8_lossy(&o.stdout).into_owned(), joints)
}

/// The joint limits re-derived from joints.csv's q columns (rad), not from the follower's own
/// ratio: every joint within its position limits, |q_k − q_{k−1}|/T within its speed limit and,
/// if configured, the second difference / T² within its acceleration limit. Returns the
/// largest speed ratio found, which must be the one reported.
fn joint_limits_hold(s: &serde_json::Value, joints: &[Vec<f64>]) -> f64 {
    let r = &s["robot"];
    let t = s["period_s"].as_f64().unwrap();
    let deg = |v: &serde_json::Value| v.as_f64().unwrap().to_radians();
    // the IRB 2400-10 datasheet speeds (src/robot/presets.rs, limits_source in summary.json)
    assert_eq!(
        r["max_joint_velocity_deg_s"],
        serde_json::json!([150.0, 150.0, 150.0, 360.0, 360.0, 450.0])
    );
    let vmax: Vec<f64> = (0..6)
        .map(|j| deg(&r["max_joint_velocity_deg_s"][j]))
        .collect();
    let amax: Option<Vec<f64>> = r["max_joint_acceleration_deg_s2"]
        .as_array()
        .map(|a| a.iter().map(deg).collect());
    let limits: Vec<(f64, f64)> = (0..6)
        .map(|j| {
            let l = &r["joint_limits_deg"][j];
            (deg(&l[0]), deg(&l[1]))
        })
        .collect();
    assert_eq!(
        joints.len() as u64,
        s["n"].as_u64().unwrap() + 1,
        "one row per tick"
    );
    let mut worst = 0.0f64;
    for k in 0..joints.len() {
        assert_eq!(joints[k][0], k as f64);
        for j in 0..6 {
            let q = joints[k][2 + j];
            // the limits round-trip through degrees: a few ulp of 7 rad
            let (lo, hi) = limits[j];
            assert!(
                q >= lo - 1e-12 && q <= hi + 1e-12,
                "tick {k} joint {}: {q}",
                j + 1
            );
            if k == 0 {
                continue;
            }
            let qd = (q - joints[k - 1][2 + j]) / t;
            // the CSV's qd is that difference (the same two doubles; ~1e-16/T of rounding)
            assert!(
                (joints[k][8 + j] - qd).abs() < 1e-12,
                "tick {k} joint {}",
                j + 1
            );
            worst = worst.max(qd.abs() / vmax[j]);
            if let (Some(amax), true) = (&amax, k >= 2) {
                let qd_prev = (joints[k - 1][2 + j] - joints[k - 2][2 + j]) / t;
                let qdd = (qd - qd_prev) / t;
                assert!(
                    qdd.abs() <= amax[j] * (1.0 + 1e-9),
                    "tick {k} joint {}: {qdd}",
                    j + 1
                );
            }
        }
    }
    assert!(worst <= 1.0, "max |qd|/limit from joints.csv: {worst}");
    let reported = r["max_joint_speed_ratio"].as_f64().unwrap();
    // the same differences of the same doubles, divided the same way: equal to rounding
    assert!((worst - reported).abs() <= 1e-12, "{worst} vs {reported}");
    worst
}

#[test]
fn every_example_has_a_test_here() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut names: Vec<String> = fs::read_dir(root)
        .unwrap()
        .filter_map(|e| {
            let e = e.unwrap();
            e.file_type()
                .unwrap()
                .is_dir()
                .then(|| e.file_name().into_string().unwrap())
        })
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "blade-scan", // tests/scan.rs
            "blade-section",
            "cubic-unordered",
            "leading-edge",
            "line-auto-slow"
        ]
    );
}

#[test]
fn blade_section_fits_to_the_laser_noise_and_the_robot_follows() {
    let (s, _, joints) = plan_with_joints("blade-section");
    joint_limits_hold(&s, &joints);
    let rms = s["fit"]["rms_mm"].as_f64().unwrap();
    // the points carry 5 µm Gaussian noise: the residual of a right fit is that noise
    assert!((0.004..0.006).contains(&rms), "{rms}");
    assert_eq!(s["robot"]["reachable"], true);
    assert!(s["robot"]["max_joint_speed_ratio"].as_f64().unwrap() < 1.0);
    assert_eq!(s["robot"]["branch_changes"], 0);
}

#[test]
fn leading_edge_warns_that_algorithm_1_goes_the_long_way() {
    let (s, stdout) = plan("leading-edge");
    let travelled = s["rotation_travelled_rad"]["lie-algebra"].as_f64().unwrap();
    let geodesic = s["geodesic_distance_rad"].as_f64().unwrap();
    assert!((geodesic - 60f64.to_radians()).abs() < 1e-12);
    assert!(
        (travelled - 300f64.to_radians()).abs() < 1e-9,
        "{travelled}"
    );
    assert!((s["rotation_travelled_rad"]["euler-xyz"].as_f64().unwrap() - geodesic).abs() < 1e-9);
    assert!(
        stdout.contains("warning: lie-algebra turns the tool"),
        "{stdout}"
    );
}

#[test]
fn cubic_unordered_scans_the_middle_from_the_high_y_end() {
    let (s, _) = plan("cubic-unordered");
    let start = s["fit"]["start_mm"][1].as_f64().unwrap();
    let end = s["fit"]["end_mm"][1].as_f64().unwrap();
    assert!(
        (start - 160.0).abs() < 0.5 && (end - 40.0).abs() < 0.5,
        "{start} {end}"
    );
    assert_eq!(s["fit"]["degree"], 3);
}

#[test]
fn line_auto_slow_is_replanned_within_the_joint_limits() {
    let (s, stdout, joints) = plan_with_joints("line-auto-slow");
    let scale = s["requested"]["speed_scale"].as_f64().unwrap();
    assert!(scale < 0.5 && scale > 0.4, "{scale}");
    let ratio = s["robot"]["max_joint_speed_ratio"].as_f64().unwrap();
    assert!(ratio <= 1.0 && ratio > 0.99, "slowed just enough: {ratio}");
    // and so it is by the joints written, not only by the follower's own ratio
    let derived = joint_limits_hold(&s, &joints);
    assert!(derived > 0.99, "slowed just enough: {derived}");
    assert!(stdout.contains("auto_slow"), "{stdout}");
}
