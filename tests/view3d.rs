//! The data of the report's 3D view (docs/report.md) and the verdict at the top of the page, read
//! back from `report.html` as the viewer gets them: at most about 2,000 frames sampled from
//! the ticks, the last tick among them; the arm's chain (computed in Rust from the OPW forward
//! kinematics) ends at the tick's tool point; a scan's arm ends at the tool point turned by the
//! rotary into the cell frame. The browser side is in `tests/browser.rs`.
#![cfg(feature = "report")]

use std::path::{Path, PathBuf};
use std::process::Command;

use lieplan::summary::VerdictKind;
use nalgebra::{Rotation3, Unit, Vector3};
use serde_json::Value;

mod common;
use common::floats;

/// The rounding of the view's numbers: 0.01 mm for the tool point, 0.1 mm for the arm's.
const ROUNDING_MM: f64 = 0.005 + 0.05 * 1.75;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str], name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("view3d-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("run lieplan");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    dir
}

/// The view's JSON from `dir/report.html`.
fn view_data(dir: &Path) -> (String, Value) {
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    let open = "<script type=\"application/json\" id=\"lieplan-view-data\">";
    let start = html.find(open).expect("the view's data") + open.len();
    let end = start + html[start..].find("</script>").expect("its end");
    let data = serde_json::from_str(&html[start..end]).expect("JSON");
    (html, data)
}

fn v3(a: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(a[3 * i], a[3 * i + 1], a[3 * i + 2])
}

fn check_frames(data: &Value) -> usize {
    let k = floats(&data["frames"]["k"]);
    let ticks = data["ticks"].as_f64().expect("ticks");
    assert!(k.len() >= 2 && k.len() <= 2001, "{} frames", k.len());
    assert_eq!(k[0], 0.0);
    assert_eq!(*k.last().expect("a frame"), ticks - 1.0, "the last tick");
    assert!(k.windows(2).all(|w| w[0] < w[1]));
    k.len()
}

#[test]
fn a_robot_plan_s_arm_ends_at_the_tool_point_of_every_frame() {
    let config = root().join("examples/blade-section/blade-section.toml");
    let dir = run(&["plan", config.to_str().expect("utf-8")], "plan");
    let (html, data) = view_data(&dir);
    assert!(html.contains("id=\"verdict\""));
    let n = check_frames(&data);
    let p = floats(&data["frames"]["p_mm"]);
    let arm = floats(&data["frames"]["arm_mm"]);
    assert_eq!(arm.len(), 24 * n);
    assert_eq!(floats(&data["frames"]["joints_deg"]).len(), 6 * n);
    for i in 0..n {
        let tool = v3(&arm, 8 * i + 7);
        assert!(
            (tool - v3(&p, i)).norm() < ROUNDING_MM,
            "frame {i}: arm ends at {tool}, the tool is at {}",
            v3(&p, i)
        );
    }
    // every rival's orientation rides along
    assert_eq!(data["methods"].as_array().expect("methods").len(), 3);
    assert_eq!(
        data["frames"]["rivals_q_xyzw"]
            .as_array()
            .expect("rivals")
            .len(),
        2
    );
}

#[test]
fn the_scan_s_arm_ends_at_the_probe_turned_by_the_rotary_into_the_cell() {
    let config = root().join("examples/blade-scan/blade-scan.toml");
    let dir = run(&["scan", config.to_str().expect("utf-8")], "scan");
    let (html, data) = view_data(&dir);
    assert!(html.contains("id=\"verdict\""));
    let n = check_frames(&data);
    let f = &data["frames"];
    let p = floats(&f["p_mm"]);
    let arm = floats(&f["arm_mm"]);
    let rotary = floats(&f["rotary_deg"]);
    let point = floats(&data["rotary"]["point_mm"]);
    let axis = floats(&data["rotary"]["axis"]);
    let c = v3(&point, 0);
    let a = Unit::new_normalize(v3(&axis, 0));
    assert_eq!(rotary.len(), n);
    for (i, deg) in rotary.iter().enumerate() {
        let r = Rotation3::from_axis_angle(&a, deg.to_radians());
        let cell = r * (v3(&p, i) - c) + c;
        let tool = v3(&arm, 8 * i + 7);
        // the rotary angle is rounded to 0.001° (at most ~0.01 mm at this radius)
        assert!(
            (tool - cell).norm() < ROUNDING_MM + 0.02,
            "frame {i}: arm ends at {tool}, the probe is at {cell}"
        );
    }
    let s = &data["surface"];
    let rows = s["rows"].as_u64().expect("rows") as usize;
    let cols = s["columns"].as_u64().expect("columns") as usize;
    assert_eq!(floats(&s["p_mm"]).len(), 3 * rows * cols);
    assert!(data["standoff_mm"].as_f64().expect("standoff") > 0.0);
}

#[test]
fn the_scan_verdict_is_adjusted_by_its_slowdowns_and_fails_a_check_out_of_its_limit() {
    let config = lieplan::ScanConfig::read(root().join("examples/blade-scan/blade-scan.toml"))
        .expect("config");
    let scan = lieplan::Scan::new(&config).expect("scan");
    let mut s = scan.summary().clone();
    assert!(!s.slowdowns.is_empty(), "the example slows some lines down");
    let v = s.computed_verdict();
    assert_eq!(
        v, s.verdict,
        "the summary carries the verdict its fields give"
    );
    assert_eq!(v.kind, VerdictKind::Adjusted, "{v:?}");
    assert!(v.binding.contains("slowed to"), "{v:?}");
    s.slowdowns.clear();
    let v = s.computed_verdict();
    assert_eq!(v.kind, VerdictKind::Pass, "{v:?}");
    assert!(v.binding.starts_with("nearest a limit: "), "{v:?}");
    s.checks.all_within = false;
    s.checks.probe_speed_scan_mm_s.within = false;
    let v = s.computed_verdict();
    assert_eq!(v.kind, VerdictKind::Fail);
    assert!(v.binding.starts_with("probe speed on lines "), "{v:?}");
}
