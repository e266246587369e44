//! Every config in examples/ plans from a fresh clone, and each shows what its README says.

use std::fs;
use std::path::Path;
use std::process::Command;

fn plan(name: &str) -> (serde_json::Value, String) {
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
    fs::remove_dir_all(&out).unwrap();
    (s, String::from_utf8_lossy(&o.stdout).into_owned())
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
    let (s, _) = plan("blade-section");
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
    let (s, stdout) = plan("line-auto-slow");
    let scale = s["requested"]["speed_scale"].as_f64().unwrap();
    assert!(scale < 0.5 && scale > 0.4, "{scale}");
    let ratio = s["robot"]["max_joint_speed_ratio"].as_f64().unwrap();
    assert!(ratio <= 1.0 && ratio > 0.99, "slowed just enough: {ratio}");
    assert!(stdout.contains("auto_slow"), "{stdout}");
}
