//! Refused, not planned: inputs whose values are finite but far outside any cell
//! are refused by name before anything reads them, so every value a plan computes stays
//! finite and no input makes lieplan run without end (the report included). Each case runs
//! the binary: exit 1, one line on stderr naming the config key (or the file and line), and
//! no output folder.

use std::fs;
use std::process::Command;

mod common;
use common::{scratch, Scratch};

const BASE: &str = r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 100.0

[path]
line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }

[orientation]
method = "lie-algebra"
start = { euler_xyz_deg = [180.0, 0.0, 0.0] }
end = { euler_xyz_deg = [170.0, 10.0, 0.0] }
"#;

/// Plans `text` (with `points.csv` = `points` beside it) and returns stderr; asserts the
/// refusal's shape.
fn refused(name: &str, text: &str, points: Option<&str>) -> String {
    let files: Vec<(&str, &str)> = points.map(|p| ("points.csv", p)).into_iter().collect();
    refused_with(name, text, &files)
}

/// [`refused`] with the files `(name, text)` beside the config.
fn refused_with(name: &str, text: &str, files: &[(&str, &str)]) -> String {
    let dir = scratch(name, Scratch::Empty);
    let config = dir.join("plan.toml");
    fs::write(&config, text).unwrap();
    for (file, content) in files {
        fs::write(dir.join(file), content).unwrap();
    }
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args([
            "plan",
            config.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{name}: one line: {stderr}");
    assert!(!out.exists(), "{name}: wrote {}", out.display());
    fs::remove_dir_all(&dir).unwrap();
    stderr
}

fn with(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from}");
    BASE.replace(from, to)
}

#[test]
fn a_huge_rotation_vector_is_refused_by_name() {
    let e = refused(
        "rotvec",
        &with(
            "end = { euler_xyz_deg = [170.0, 10.0, 0.0] }",
            "end = { rotation_vector = [1e300, 0.0, 0.0] }",
        ),
        None,
    );
    assert!(e.contains("orientation.end.rotation_vector"), "{e}");
    assert!(e.contains("at most"), "{e}");
    // just inside the range: planned (a finite, meaningful pose)
    let ok = with(
        "end = { euler_xyz_deg = [170.0, 10.0, 0.0] }",
        "end = { rotation_vector = [17000.0, 0.0, 0.0] }",
    );
    let dir = scratch("rotvec-ok", Scratch::Empty);
    fs::write(dir.join("plan.toml"), ok).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", dir.join("plan.toml").to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .arg("--no-report")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = fs::read_to_string(dir.join("out/trajectory.csv")).unwrap();
    assert!(!csv.contains("NaN") && !csv.contains("inf"));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_huge_period_is_refused_by_name() {
    let e = refused(
        "period",
        &with("period_s = 0.001", "period_s = 1e308"),
        None,
    );
    assert!(e.contains("motion.period_s: must be at most 60 s"), "{e}");
}

#[test]
fn huge_euler_angles_are_refused_by_name() {
    let e = refused(
        "euler",
        &with(
            "start = { euler_xyz_deg = [180.0, 0.0, 0.0] }",
            "start = { euler_xyz_deg = [1e300, 0.0, 0.0] }",
        ),
        None,
    );
    assert!(
        e.contains("orientation.start.euler_xyz_deg: angles must be within ±1e6 deg"),
        "{e}"
    );
}

#[test]
fn huge_coordinates_are_refused_by_name() {
    let e = refused(
        "line",
        &with("to_mm = [50.0, 0.0, 0.0]", "to_mm = [1e10, 0.0, 0.0]"),
        None,
    );
    assert!(
        e.contains("path.line.to_mm: values must be within ±1e9"),
        "{e}"
    );
    // in a point file: the file and line are named, before any fit
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"points.csv\"\nfit = \"spline\"",
    );
    let e = refused(
        "points",
        &text,
        Some("x,y,z\n0,0,0\n1,0,0\n1e300,0,1\n3,0,0\n"),
    );
    assert!(
        e.contains("points.csv:4: x value \"1e300\" is out of range"),
        "{e}"
    );
    // a robot frame
    let robot = format!(
        "{BASE}\n[robot]\nmodel = \"irb2400_10\"\nbase = {{ position_mm = [0.0, -2e10, 0.0], euler_xyz_deg = [0.0, 0.0, 0.0] }}\ninitial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]\n"
    );
    let e = refused("frame", &robot, None);
    assert!(
        e.contains("robot.base.position_mm[1]") && e.contains("within ±1e9 mm"),
        "{e}"
    );
}

#[test]
fn the_range_check_gives_the_right_reason_for_tiny_and_huge_points() {
    // a spline through 1e300 coordinates was once "singular" (docs/hardening.md); the range check comes first
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"points.csv\"\nfit = \"spline\"",
    );
    let e = refused(
        "all-huge",
        &text,
        Some("x,y,z\n1e300,0,0\n2e300,0,0\n3e300,1e300,0\n"),
    );
    assert!(e.contains("is out of range"), "{e}");
}

/// A scan config given to `plan` (and the reverse) says which command it is for.
#[test]
fn a_config_of_the_other_command_says_so() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("lieplan-ranges-{}-kind", std::process::id()));
    for (command, config, hint) in [
        (
            "plan",
            "examples/blade-scan/blade-scan.toml",
            "(this looks like a scan config: use `lieplan scan`)",
        ),
        (
            "scan",
            "examples/blade-section/blade-section.toml",
            "(this looks like a plan config: use `lieplan plan`)",
        ),
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .args([command, root.join(config).to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(stderr.trim_end().ends_with(hint), "{command}: {stderr}");
        assert!(!out.exists());
    }
}

/// Consecutive duplicate points dropped by a spline are counted and said, not hidden
/// behind the raw count.
#[test]
fn dropped_duplicate_points_are_counted_and_warned_about() {
    let dir = scratch("duplicates", Scratch::Empty);
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"points.csv\"\nfit = \"spline\"",
    );
    fs::write(dir.join("plan.toml"), &text).unwrap();
    // 6 points read, 2 of them repeat the point before: 4 used
    fs::write(
        dir.join("points.csv"),
        "x,y,z\n0,0,0\n0,0,0\n10,1,0\n20,0,0\n20,0,0\n30,1,0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args([
            "plan",
            dir.join("plan.toml").to_str().unwrap(),
            "--no-report",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["fit"]["points"], 6);
    assert_eq!(s["fit"]["points_read"], 6);
    assert_eq!(s["fit"]["points_used"], 4);
    let warned = s["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str().unwrap()
            == "2 of the 6 points were dropped before the spline fit: each repeats the point before it (fit.points_used = 4)"
    });
    assert!(warned, "{}", s["warnings"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("2 of the 6 points were dropped"));
    fs::remove_dir_all(&dir).unwrap();
}

/// A smoothing spline's λ far too large for its points (`smoothing = 1e308`) makes its
/// system singular: refused naming `path.smoothing` and its value, not the points file
/// (issue 35: it blamed `path.points`). The same points plan with the default smoothing.
#[test]
fn a_smoothing_too_large_for_the_points_is_refused_by_its_key() {
    // examples/blade-section-closed's 2,000 laser points round a profile (λ = 1e308 planned
    // on 40 exact points of a parabola: the system is singular only where the data term is
    // lost)
    let points = fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/blade-section-closed/section.csv"),
    )
    .unwrap();
    let text = |smoothing: &str| {
        with(
            "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
            &format!(
                "points = \"points.csv\"\nfit = \"smoothing-spline\"\nclosed = true\n{smoothing}"
            ),
        )
    };
    let e = refused("too-smooth", &text("smoothing = 1e308"), Some(&points));
    assert!(
        e.contains("plan.toml: path.smoothing: 1e308 mm³ is too large for these points"),
        "{e}"
    );
    assert!(!e.contains("path.points"), "{e}");
    let dir = scratch("smooth-ok", Scratch::Empty);
    fs::write(dir.join("plan.toml"), text("")).unwrap();
    fs::write(dir.join("points.csv"), &points).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", dir.join("plan.toml").to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .arg("--no-report")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    fs::remove_dir_all(&dir).unwrap();
}

/// The same for a scan: examples/blade-scan-smoothing with `smoothing = 1e308` is refused
/// naming the config file, `sections.smoothing` and the section, not only the points file
/// (issue 35: "blade.csv, section 0: the smoothing spline's system is singular").
#[test]
fn a_scan_smoothing_too_large_for_the_points_is_refused_by_its_key() {
    let stderr = scan_refused(
        "too-smooth-scan",
        "blade-scan-smoothing.toml",
        "noise_mm = 0.005",
        "smoothing = 1e308",
    );
    assert!(
        stderr.contains(
            "scan.toml: sections.smoothing: blade.csv, section 0: 1e308 mm³ is too large for these points"
        ),
        "{stderr}"
    );
}

/// `sections.noise_mm = 0` makes the smoothing spline follow 5 µm of laser noise, the
/// surface's normals swing and the first line's tool orientation jumps: refused naming
/// `sections.noise_mm` (issue 35: it blamed `cscan.max_prf_hz`, the line having been
/// slowed for the pulser first, which no slowing can mend).
#[test]
fn a_noise_of_zero_on_noisy_points_is_refused_by_its_key() {
    let stderr = scan_refused(
        "noise-zero-scan",
        "blade-scan.toml",
        "fit = \"polynomial\"\ndegree = 5                          # the suction side from 12 % chord is a graph over y\naxis = \"y\"",
        "fit = \"smoothing-spline\"\nnoise_mm = 0.0",
    );
    assert!(
        stderr.contains("scan.toml: sections.noise_mm: line 0 (section 0): the tool orientation changes by nearly a step"),
        "{stderr}"
    );
    assert!(!stderr.contains("max_prf_hz"), "{stderr}");
}

/// Scans examples/blade-scan's `config` with `from` replaced by `to` (its blade.csv beside
/// it) and returns stderr; asserts the refusal's shape (exit 1, one line, no output folder).
fn scan_refused(name: &str, config: &str, from: &str, to: &str) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let dir = scratch(name, Scratch::Empty);
    let text = fs::read_to_string(root.join(config)).unwrap();
    assert!(text.contains(from), "{name}: {from}");
    fs::write(dir.join("scan.toml"), text.replacen(from, to, 1)).unwrap();
    fs::copy(root.join("blade.csv"), dir.join("blade.csv")).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
    assert!(!out.exists(), "{name}: wrote {}", out.display());
    fs::remove_dir_all(&dir).unwrap();
    stderr
}

/// A points file that cannot be read names the key that names it and the config (issue 35:
/// "cannot read point file nope.csv: No such file or directory", no config, no key).
#[test]
fn an_unreadable_points_file_names_its_key() {
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"nope.csv\"\nfit = \"spline\"",
    );
    let e = refused("unreadable-plan", &text, None);
    // the file as opened: resolved against the config's folder
    assert!(
        e.contains("plan.toml: path.points: cannot read point file /")
            && e.contains("/nope.csv: No such file"),
        "{e}"
    );
    for (name, to, key) in [
        (
            "unreadable-scan",
            "points = \"nope.csv\"",
            "sections.points",
        ),
        (
            "unreadable-files",
            "files = [\"blade.csv\", \"nope.csv\"]",
            "sections.files[1]",
        ),
    ] {
        let e = scan_refused(name, "blade-scan.toml", "points = \"blade.csv\"", to);
        assert!(
            e.contains(&format!("scan.toml: {key}: cannot read point file /"))
                && e.contains("/nope.csv: No such file"),
            "{name}: {e}"
        );
    }
}

/// 40 points of a parabola with 10 µm of deterministic noise, as CSV.
fn noisy_parabola() -> String {
    let mut text = String::from("x,y,z\n");
    for i in 0..40 {
        let x = 2.5 * f64::from(i);
        text.push_str(&format!(
            "{x},{},0\n",
            1e-3 * x * x + 0.01 * (7.0 * f64::from(i)).sin()
        ));
    }
    text
}

/// An outlier threshold below the points' residuals (`1e-300` robust standard deviations)
/// rejects every point, or keeps too few for the fit: refused naming `path.outlier_threshold`
/// / `sections.outlier_threshold` (issue 35: "needs at least 4 distinct points, got 0", or
/// "the fit does not describe these points", blaming the points).
#[test]
fn an_outlier_threshold_below_the_residuals_names_its_key() {
    let points = noisy_parabola();
    let text = |extra: &str| {
        with(
            "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
            &format!("points = \"points.csv\"\nfit = \"polynomial\"\ndegree = 3\noutlier_threshold = 1e-300\n{extra}"),
        )
    };
    let e = refused("threshold-all", &text(""), Some(&points));
    assert!(
        e.contains("plan.toml: path.outlier_threshold: 40 of 40 points lie more than 1e-300 robust standard deviations")
            && e.contains("no point is left"),
        "{e}"
    );
    assert!(!e.contains("path.points"), "{e}");
    // every point may be rejected: the refit of none is refused by the threshold's key
    let e = refused(
        "threshold-none-kept",
        &text("max_rejected_fraction = 1.0"),
        Some(&points),
    );
    assert!(
        e.contains("plan.toml: path.outlier_threshold: outlier rejection at 1e-300 robust standard deviations keeps 0 of the 40 points, too few for the fit (a degree-3 polynomial needs at least 4 distinct points"),
        "{e}"
    );
    let e = scan_refused(
        "threshold-scan",
        "blade-scan.toml",
        "axis = \"y\"",
        "axis = \"y\"\noutlier_threshold = 1e-300",
    );
    assert!(
        e.contains(
            "scan.toml: sections.outlier_threshold: blade.csv, section 0: 184 of 184 points"
        ),
        "{e}"
    );
}

/// A threshold that rejects more of the points than `max_rejected_fraction` allows, some
/// kept (`outlier_threshold = 0.5`): either key lets them pass, so both are named, with the
/// config (a scan's had been "blade.csv, section 0: 109 of 184 points lie more than 0.5
/// robust standard deviations …", no config and no key; a plan's blamed `path.points`).
#[test]
fn an_outlier_threshold_that_rejects_too_many_names_both_keys() {
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"points.csv\"\nfit = \"polynomial\"\ndegree = 3\noutlier_threshold = 0.5",
    );
    let e = refused("threshold-half-plan", &text, Some(&noisy_parabola()));
    assert!(
        e.contains("plan.toml: path.outlier_threshold, path.max_rejected_fraction: ")
            && e.contains(" points lie more than 0.5 robust standard deviations"),
        "{e}"
    );
    assert!(!e.contains("path.points"), "{e}");
    let e = scan_refused(
        "threshold-half-scan",
        "blade-scan.toml",
        "axis = \"y\"",
        "axis = \"y\"\noutlier_threshold = 0.5",
    );
    assert!(
        e.contains("scan.toml: sections.outlier_threshold, sections.max_rejected_fraction: blade.csv, section 0: 109 of 184 points lie more than 0.5 robust standard deviations"),
        "{e}"
    );
}

/// `outlier_threshold = true` (or `smoothing = true`, a list) read serde's "data did not
/// match any variant of untagged enum ThresholdConfig" (issue 35): the refusal says what the
/// key takes now, at the value's line and column.
#[test]
fn a_threshold_or_smoothing_of_the_wrong_type_says_what_the_key_takes() {
    for (name, value, expected) in [
        (
            "threshold-bool",
            "outlier_threshold = true",
            ":23:21: invalid type: boolean `true`, expected outlier_threshold = a number > 0 (robust standard deviations) or \"off\"",
        ),
        (
            "threshold-list",
            "outlier_threshold = [6]",
            ":23:21: invalid type: sequence, expected outlier_threshold = a number > 0",
        ),
        (
            "smoothing-bool",
            "smoothing = true",
            ":23:13: invalid type: boolean `true`, expected smoothing = \"auto\" (generalised cross-validation) or a number, λ ≥ 0 in mm³",
        ),
    ] {
        let e = scan_refused(
            name,
            "blade-scan.toml",
            "axis = \"y\"",
            &format!("axis = \"y\"\n{value}"),
        );
        assert!(e.contains("scan.toml") && e.contains(expected), "{name}: {e}");
        assert!(!e.contains("untagged"), "{name}: {e}");
    }
}

/// Sections that coincide (a file listed twice in `sections.files`, a copy of one, or a
/// section of a `sections.points` file repeated under another id) are refused by the key
/// that lists the second, with the config: they had been refused only when a line was
/// planned, as "line 0 (section 0): section index 0 at u = -21.7352 mm: neighbouring
/// sections coincide here: no span direction", with neither.
#[test]
fn coinciding_sections_are_refused_by_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let blade = fs::read_to_string(root.join("blade.csv")).unwrap();
    // section -> its "x,y,z" rows
    let rows = |id: &str| -> Vec<String> {
        blade
            .lines()
            .filter_map(|l| l.split_once(','))
            .filter(|(section, _)| section.trim() == id)
            .map(|(_, xyz)| xyz.to_string())
            .collect()
    };
    let file = |rows: &[String]| format!("x,y,z\n{}\n", rows.join("\n"));
    let (s0, s1) = (file(&rows("0")), file(&rows("1")));
    let mut dup = String::from("section,x,y,z\n");
    for (id, of) in [("0", "0"), ("1", "0"), ("2", "1")] {
        for r in rows(of) {
            dup.push_str(&format!("{id},{r}\n"));
        }
    }
    let text = fs::read_to_string(root.join("blade-scan.toml")).unwrap();
    for (name, sections, expected) in [
        (
            "same-file",
            "files = [\"s0.csv\", \"s0.csv\", \"s1.csv\"]",
            "scan.toml: sections.files[1]: \"s0.csv\" is the same file as sections.files[0]",
        ),
        (
            "same-points",
            "files = [\"s0.csv\", \"copy.csv\", \"s1.csv\"]",
            "scan.toml: sections.files[1]: \"copy.csv\" holds exactly the same points as sections.files[0]",
        ),
        (
            "same-section",
            "points = \"dup.csv\"",
            "scan.toml: sections.points: dup.csv, section 1 holds exactly the same points as dup.csv, section 0",
        ),
    ] {
        let dir = scratch(name, Scratch::Empty);
        assert!(text.contains("points = \"blade.csv\""));
        fs::write(
            dir.join("scan.toml"),
            text.replacen("points = \"blade.csv\"", sections, 1),
        )
        .unwrap();
        for (f, content) in [("s0.csv", &s0), ("copy.csv", &s0), ("s1.csv", &s1), ("dup.csv", &dup)] {
            fs::write(dir.join(f), content).unwrap();
        }
        let out = dir.join("out");
        let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{name}: {e}");
        assert_eq!(e.lines().count(), 1, "{name}: {e}");
        assert!(e.contains(expected), "{name}: {e}");
        assert!(!out.exists(), "{name}: wrote {}", out.display());
        fs::remove_dir_all(&dir).unwrap();
    }
}

/// Sections that coincide but not bit for bit — a file and a copy of it with its rows
/// reversed — pass the check of identical sections and leave the surface no span direction:
/// that was refused as "line 0 (section 0): section index 0 at u = … mm: neighbouring
/// sections coincide here: no span direction", with neither the config file nor a key. It
/// names both now: `sections.files` or `sections.points`, the key that lists the sections.
/// (The same points shifted by 1e-12 mm lie at the first's span position:
/// `a_section_at_its_neighbours_span_position_is_refused_by_the_sections_key`.)
#[test]
fn nearly_coinciding_sections_are_refused_by_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let blade = fs::read_to_string(root.join("blade.csv")).unwrap();
    let rows = |id: &str| -> Vec<String> {
        blade
            .lines()
            .filter_map(|l| l.split_once(','))
            .filter(|(section, _)| section.trim() == id)
            .map(|(_, xyz)| xyz.to_string())
            .collect()
    };
    let mut reversed = rows("0");
    reversed.reverse();
    let file = |rows: &[String]| format!("x,y,z\n{}\n", rows.join("\n"));
    let (s0, s1) = (file(&rows("0")), file(&rows("1")));
    let mut dup = String::from("section,x,y,z\n");
    for (id, of) in [("0", &rows("0")), ("1", &reversed), ("2", &rows("1"))] {
        for r in of {
            dup.push_str(&format!("{id},{r}\n"));
        }
    }
    let text = fs::read_to_string(root.join("blade-scan.toml")).unwrap();
    let coincide = "neighbouring sections coincide here: no span direction";
    for (name, sections, expected) in [
        (
            "reversed-file",
            "files = [\"s0.csv\", \"rev.csv\", \"s1.csv\"]",
            "scan.toml: sections.files: line 0 (section 0): ",
        ),
        (
            "reversed-section",
            "points = \"dup.csv\"",
            "scan.toml: sections.points: line 0 (section 0): ",
        ),
    ] {
        let dir = scratch(name, Scratch::Empty);
        assert!(text.contains("points = \"blade.csv\""));
        fs::write(
            dir.join("scan.toml"),
            text.replacen("points = \"blade.csv\"", sections, 1),
        )
        .unwrap();
        for (f, content) in [
            ("s0.csv", &s0),
            ("rev.csv", &file(&reversed)),
            ("s1.csv", &s1),
            ("dup.csv", &dup),
        ] {
            fs::write(dir.join(f), content).unwrap();
        }
        let out = dir.join("out");
        let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
            .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(1), "{name}: {e}");
        assert_eq!(e.lines().count(), 1, "{name}: {e}");
        assert!(e.contains(expected) && e.contains(coincide), "{name}: {e}");
        assert!(!out.exists(), "{name}: wrote {}", out.display());
        fs::remove_dir_all(&dir).unwrap();
    }
}

/// Scans the config text `config` with `points` as its `blade.csv` beside it and returns
/// stderr; asserts the refusal's shape (exit 1, one line, no output folder).
fn scan_points_refused(name: &str, config: &str, points: &str) -> String {
    let dir = scratch(name, Scratch::Empty);
    fs::write(dir.join("scan.toml"), config).unwrap();
    fs::write(dir.join("blade.csv"), points).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{name}: {stderr}");
    assert!(!out.exists(), "{name}: wrote {}", out.display());
    fs::remove_dir_all(&dir).unwrap();
    stderr
}

/// examples/blade-scan's points with each row `section,x,y,z` passed through `edit` (rows it
/// maps to `None` dropped).
fn blade_rows(edit: impl Fn(&str, &str) -> Option<String>) -> String {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let blade = fs::read_to_string(root.join("blade.csv")).unwrap();
    let mut text = String::new();
    for l in blade.lines() {
        match l.split_once(',') {
            Some((id, xyz)) if !l.starts_with('#') && id != "section" => {
                if let Some(row) = edit(id, xyz) {
                    text.push_str(&row);
                    text.push('\n');
                }
            }
            _ => {
                text.push_str(l);
                text.push('\n');
            }
        }
    }
    text
}

/// Every point of a blade file at one span position (all x equal: every section in the plane
/// x = 0) leaves the surface no span direction out of that plane: its normals are the
/// plane's, across `probe.outside`'s +z. That was refused as "line 0 (section 0):
/// probe.outside cannot tell the outside from the inside here", with no config file, blaming
/// a key that is not at fault (issue 35, third pass). It names the config, the sections' key,
/// the sections and the plane now. Where the outside rule itself cannot tell (a flat plate of
/// straight sections, `probe.outside` in its plane), the refusal names the config and
/// `probe.outside`.
#[test]
fn sections_at_one_span_position_are_refused_by_the_sections_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let text = fs::read_to_string(root.join("blade-scan.toml")).unwrap();
    let flat = blade_rows(|id, xyz| {
        let (_, yz) = xyz.split_once(',').unwrap();
        Some(format!("{id},0.0000,{yz}"))
    });
    let e = scan_points_refused("one-span", &text, &flat);
    assert!(
        e.contains("scan.toml: sections.points: line 0 (section 0): blade.csv, section 0 and blade.csv, section 1 lie in one plane (normal [1.000, 0.000, 0.000], 0.000 mm along it; so do all 50 sections): every point of each shares one span position")
            && e.contains("its normals lie across probe.outside"),
        "{e}"
    );
    // a flat plate of straight sections, probe.outside along the plate
    let plate_config = text[..text.find("[track]").unwrap()].replace(
        "outside = { direction = [0.0, 0.0, 1.0] }",
        "outside = { direction = [1.0, 0.0, 0.0] }",
    );
    let mut plate = String::from("section,x,y,z\n");
    for i in 0..4 {
        for k in 0..200 {
            plate.push_str(&format!("{i},{},{},0\n", 10 * i, 0.5 * k as f64));
        }
    }
    let e = scan_points_refused("plate-outside", &plate_config, &plate);
    assert!(
        e.contains("scan.toml: probe.outside: line 0 (section 0): cannot tell the outside from the inside here"),
        "{e}"
    );
}

/// A section copied under the next id with one point left out, or one point moved, lies at
/// its neighbour's span position: the surface between the two has no span direction but
/// the round-off of their fits', and the tool's orientation turns by nearly a step along the
/// line. That was blamed on `sections.fit` (or `sections.noise_mm`) as a kink of the fit
/// (issue 35, third pass), which no fit setting mends: it names the sections' key, the two
/// sections and their plane now, with either fit.
#[test]
fn a_section_at_its_neighbours_span_position_is_refused_by_the_sections_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let blade = fs::read_to_string(root.join("blade.csv")).unwrap();
    let section_3: Vec<&str> = blade.lines().filter_map(|l| l.strip_prefix("3,")).collect();
    // section 4 replaced by section 3 less its last point, or with its point 10 moved 0.5 mm
    let copy = |moved: bool| {
        let mut rows = String::new();
        for (k, xyz) in section_3.iter().enumerate() {
            if !moved && k + 1 == section_3.len() {
                continue;
            }
            let row = if moved && k == 10 {
                let (xy, z) = xyz.rsplit_once(',').unwrap();
                format!("{xy},{}", z.parse::<f64>().unwrap() + 0.5)
            } else {
                xyz.to_string()
            };
            rows.push_str(&format!("4,{row}\n"));
        }
        rows.pop();
        blade_rows(|id, xyz| match id {
            "4" => None,
            "3" if xyz == *section_3.last().unwrap() => Some(format!("3,{xyz}\n{rows}")),
            _ => Some(format!("{id},{xyz}")),
        })
    };
    for config in ["blade-scan.toml", "blade-scan-smoothing.toml"] {
        let text = fs::read_to_string(root.join(config)).unwrap();
        for moved in [false, true] {
            let e = scan_points_refused("span-of-neighbour", &text, &copy(moved));
            assert!(
                e.contains("scan.toml: sections.points: line 3 (section 3): blade.csv, section 3 and blade.csv, section 4 lie in one plane (normal [1.000, 0.000, 0.000], 11.020 mm along it): every point of each shares one span position")
                    && e.contains("its normals turn by nearly a step along the line")
                    && !e.contains("sections.fit")
                    && !e.contains("sections.noise_mm"),
                "{config}, moved {moved}: {e}"
            );
        }
    }
}

/// A section of one point (or of fewer distinct points than its fit needs) named its file
/// and section but neither the config nor a key ("blade.csv, section 3: 1 point(s), 1
/// distinct: a degree-5 polynomial needs 6", issue 35, third pass), as did a file of one
/// point in `sections.files` (or `path.points`), refused by the reader: both name the config
/// and the key that names the file now (`sections.points`, the file's `sections.files[i]`).
#[test]
fn a_section_of_one_point_names_the_config_and_its_key() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let text = fs::read_to_string(root.join("blade-scan.toml")).unwrap();
    let first_of_3 = std::cell::Cell::new(true);
    let one = blade_rows(|id, xyz| {
        if id == "3" && !first_of_3.replace(false) {
            return None;
        }
        Some(format!("{id},{xyz}"))
    });
    let e = scan_points_refused("one-point", &text, &one);
    assert!(
        e.contains("scan.toml: sections.points: blade.csv, section 3: 1 point(s), 1 distinct: a degree-5 polynomial needs 6"),
        "{e}"
    );
    let smoothing = fs::read_to_string(root.join("blade-scan-smoothing.toml")).unwrap();
    let e = scan_points_refused("one-point-smoothing", &smoothing, &one);
    assert!(
        e.contains("scan.toml: sections.points: blade.csv, section 3: 1 point(s), 1 distinct: a smoothing-spline needs 2"),
        "{e}"
    );
    // one file a section: the file's own key
    let rows = |id: &str| -> String {
        let mut f = String::from("x,y,z\n");
        for l in one
            .lines()
            .filter_map(|l| l.strip_prefix(&format!("{id},")))
        {
            f.push_str(l);
            f.push('\n');
        }
        f
    };
    let dir = scratch("one-point-files", Scratch::Empty);
    fs::write(
        dir.join("scan.toml"),
        text.replacen(
            "points = \"blade.csv\"",
            "files = [\"s2.csv\", \"s3.csv\", \"s4.csv\"]",
            1,
        ),
    )
    .unwrap();
    for id in ["2", "3", "4"] {
        fs::write(dir.join(format!("s{id}.csv")), rows(id)).unwrap();
    }
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("scan.toml: sections.files[1]: ")
            && e.contains("s3.csv: 1 point(s) (the last on line 2); any curve needs at least 2 distinct points"),
        "{e}"
    );
    assert!(!dir.join("out").exists());
    fs::remove_dir_all(&dir).unwrap();
    // a plan's points file of one point
    let text = with(
        "line = { from_mm = [0.0, 0.0, 0.0], to_mm = [50.0, 0.0, 0.0] }",
        "points = \"points.csv\"\nfit = \"spline\"",
    );
    let e = refused("one-point-plan", &text, Some("x,y,z\n0,0,0\n"));
    assert!(
        e.contains("plan.toml: path.points: ")
            && e.contains("points.csv: 1 point(s) (the last on line 2); any curve needs at least 2 distinct points"),
        "{e}"
    );
}

/// `probe.standoff_mm = 1e308` made the probe's path infinite (refused as "path length …
/// got inf", no key); beyond the coordinates' 1e9 mm it is refused by name. `1e6` is within
/// it but far beyond the arm: refused before any line is prepared, naming the key (it had
/// every line planned, 50 s, before "tick 0 out of reach").
#[test]
fn a_standoff_beyond_the_coordinates_or_the_robots_reach_is_refused_by_name() {
    let e = scan_refused(
        "standoff-huge",
        "blade-scan.toml",
        "standoff_mm = 20.0",
        "standoff_mm = 1e308",
    );
    assert!(
        e.contains("scan.toml: probe.standoff_mm: must be at most 1e9 mm (1000 km, the range of every coordinate), got 1e308"),
        "{e}"
    );
    let started = std::time::Instant::now();
    let e = scan_refused(
        "standoff-far",
        "blade-scan.toml",
        "standoff_mm = 20.0",
        "standoff_mm = 1e6",
    );
    assert!(
        e.contains("scan.toml: probe.standoff_mm: line 0 (section 0) starts with the tool point 1000000 mm off the surface")
            && e.contains("irb2400_10 reaches at most"),
        "{e}"
    );
    let seconds = started.elapsed().as_secs_f64();
    assert!(seconds < 10.0, "refused after {seconds:.1} s");
}

/// A track that cannot reach a line's position names the config file with the key (issue 35:
/// "track.limits_mm: …" alone, unlike every other key's refusal).
#[test]
fn an_axis_beyond_its_limits_names_the_config_file() {
    let e = scan_refused(
        "track-limits",
        "blade-scan.toml",
        "limits_mm = [-100.0, 1000.0]",
        "limits_mm = [100.0, 1000.0]",
    );
    assert!(
        e.contains("scan.toml: track.limits_mm: line 0 (section 0) needs the track at 0.000 mm, outside [100, 1000] mm"),
        "{e}"
    );
}

/// A URDF `<limit>` the plan takes but cannot use is refused naming the config, the URDF, its
/// line and the joint (issue 35: `lower > upper` was "has no position limits", `lower ==
/// upper` "no position limits … missing or empty", and `velocity="1e308"` overflowed to inf deg/s and was blamed on
/// `robot.max_joint_velocity_deg_s`, a key the config does not have).
#[test]
fn a_urdf_limit_that_cannot_be_used_names_the_joint() {
    let urdf = fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/irb2400_10.urdf"),
    )
    .unwrap();
    let j2 = "lower=\"-1.7453292519943295\" upper=\"1.9198621771937625\" effort=\"0\" velocity=\"2.6179938779914944\"";
    assert_eq!(urdf.matches(j2).count(), 1);
    let text = format!(
        "{BASE}\n[robot]\nurdf = \"arm.urdf\"\nbase = {{ position_mm = [0.0, -450.0, -300.0], euler_xyz_deg = [0.0, 0.0, 90.0] }}\ntool = {{ position_mm = [0.0, 0.0, 100.0], euler_xyz_deg = [0.0, 0.0, 30.0] }}\ninitial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]\n"
    );
    for (name, limit, expected) in [
        (
            "urdf-swapped",
            "lower=\"1.9198621771937625\" upper=\"-1.7453292519943295\" effort=\"0\" velocity=\"2.6179938779914944\"",
            "line 58: joint \"joint_2\" (J2): <limit lower=\"1.9198621771937625\" upper=\"-1.7453292519943295\"> has lower above upper",
        ),
        (
            "urdf-zero-width",
            "lower=\"0.5\" upper=\"0.5\" effort=\"0\" velocity=\"2.6179938779914944\"",
            "line 58: joint \"joint_2\" (J2): <limit lower=\"0.5\" upper=\"0.5\"> has lower equal to upper (rad): a fixed joint range of zero width",
        ),
        (
            "urdf-velocity",
            "lower=\"-1.7453292519943295\" upper=\"1.9198621771937625\" effort=\"0\" velocity=\"1e308\"",
            "line 58: joint \"joint_2\" (J2): <limit velocity=\"1e308\"> (rad/s) overflows in deg/s",
        ),
    ] {
        let arm = urdf.replace(j2, limit);
        let e = refused_with(name, &text, &[("arm.urdf", &arm)]);
        assert!(
            e.contains("plan.toml: robot: robot.urdf = \"/")
                && e.contains("/arm.urdf\": ")
                && e.contains(expected),
            "{name}: {e}"
        );
        assert!(!e.contains("no position limits") && !e.contains("max_joint_velocity_deg_s["), "{name}: {e}");
    }
}

/// A refusal prints a number as a person reads it: 1e308 as `1e308`, not its 309 digits, and
/// 1e-300 as `1e-300`, not 300 zeros (the second hostile pass: messages of 810 characters).
#[test]
fn a_refusal_prints_huge_and_tiny_numbers_short() {
    let long_digits = |e: &str| {
        let mut run = 0;
        e.chars().any(|c| {
            run = if c.is_ascii_digit() { run + 1 } else { 0 };
            run > 24
        })
    };
    let robot = "\n[robot]\nmodel = \"irb2400_10\"\nbase = { position_mm = [0.0, -1000.0, -800.0], euler_xyz_deg = [0.0, 0.0, 90.0] }\ninitial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]\n";
    let plans = [
        ("period_s = 0.001", "period_s = 1e308", "", "got 1e308"),
        (
            "max_velocity_mm_s = 100.0",
            "max_velocity_mm_s = 100.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = -1e300",
            "",
            "got -1e300",
        ),
        (
            "period_s = 0.001",
            "period_s = 0.001",
            "singularity_threshold_deg = 1e308\n",
            "got 1e308",
        ),
        (
            "period_s = 0.001",
            "period_s = 0.001",
            "joint_limits_deg = [[-180.0, 180.0], [-100.0, 110.0], [-65.0, 60.0], [-200.0, 200.0], [-120.0, 120.0], [-400.0, 400.0]]\ninitial_joints_deg = [1e300, 23.0, -8.0, -12.0, 82.0, 16.0]\n",
            "= 1e300 deg",
        ),
    ];
    for (i, (from, to, robot_keys, expected)) in plans.iter().enumerate() {
        let mut text = with(from, to);
        if !robot_keys.is_empty() {
            let keys = if robot_keys.contains("initial_joints_deg") {
                robot.replace(
                    "initial_joints_deg = [29.0, 23.0, -8.0, -12.0, 82.0, 16.0]\n",
                    "",
                )
            } else {
                robot.to_string()
            };
            text.push_str(&keys);
            text.push_str(robot_keys);
        }
        let e = refused(&format!("short-{i}"), &text, None);
        assert!(e.contains(expected) && !long_digits(&e), "{i}: {e}");
    }
    for (name, from, to, expected) in [
        (
            "short-tilt",
            "standoff_mm = 20.0",
            "standoff_mm = 20.0\ntilt_deg = 1e308",
            "got 1e308",
        ),
        (
            "short-pitch",
            "pitch_mm = 0.5",
            "pitch_mm = 1e-300",
            "1e-300",
        ),
    ] {
        let e = scan_refused(name, "blade-scan.toml", from, to);
        assert!(e.contains(expected) && !long_digits(&e), "{name}: {e}");
    }
}
