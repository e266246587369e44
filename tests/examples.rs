//! Every config in examples/ plans from a fresh clone, and each shows what its README says.

use std::fs;
use std::path::Path;
use std::process::Command;

use nalgebra::Vector3;

/// `lieplan plan CONFIG --out OUT [extra]`, which must succeed; its stdout.
fn run_plan(config: &Path, out: &Path, extra: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", config.to_str().unwrap(), "--out"])
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}: {}",
        config.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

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
    let stdout = run_plan(&config, &out, &[]);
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
    (s, stdout, joints)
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
            "blade-section-closed",
            "blade-section-spikes",
            "blade-wrap", // tests/linked.rs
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

/// Tick positions (x, y, z) of a plan's trajectory.csv.
fn positions(name: &str) -> Vec<[f64; 3]> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name);
    let out = std::env::temp_dir().join(format!("lieplan-positions-{}-{name}", std::process::id()));
    run_plan(&root.join(format!("{name}.toml")), &out, &["--no-report"]);
    let text = fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (x, y, z) = (col("x"), col("y"), col("z"));
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
            [v[x], v[y], v[z]]
        })
        .collect();
    fs::remove_dir_all(&out).unwrap();
    rows
}

#[test]
fn blade_section_spikes_are_rejected_and_the_path_keeps_to_the_spike_free_fit() {
    let (s, _) = plan("blade-section-spikes");
    let fit = &s["fit"];
    assert_eq!(fit["points_rejected"], 6);
    // the lines generate.py moved (its header says so)
    assert_eq!(
        fit["rejected_lines"],
        serde_json::json!([41, 115, 201, 481, 563, 584])
    );
    assert_eq!(fit["points_used"], 595);
    let rms = fit["rms_mm"].as_f64().unwrap();
    assert!((0.004..0.006).contains(&rms), "{rms}");
    let warned = s["warnings"].as_array().unwrap().iter().any(|w| {
        w.as_str()
            .unwrap()
            .contains("6 of the 601 points rejected as outliers")
    });
    assert!(warned, "{}", s["warnings"]);
    // every tick within 10 µm of the spike-free plan's path (its ticks 0.1 mm apart: the
    // chord between two of them strays from the parabola by κh²/8 < 1e-9 mm)
    let clean = positions("blade-section");
    let spiky = positions("blade-section-spikes");
    let distance = |p: &[f64; 3]| {
        clean
            .windows(2)
            .map(|w| {
                let (a, b) = (Vector3::from(w[0]), Vector3::from(w[1]));
                let q = Vector3::from(*p);
                let d = b - a;
                let t = ((q - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
                (a + d * t - q).norm()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let worst = spiky.iter().step_by(7).map(distance).fold(0.0, f64::max);
    assert!(
        worst < 0.010,
        "the path strays {worst} mm from the spike-free fit's"
    );
}

/// The true profile of examples/blade-section-closed (generate.py's cambered ellipse) at angle
/// t, mm.
fn closed_profile(t: f64) -> Vector3<f64> {
    let (a, b, c) = (30.0, 6.0, 3.0);
    let x = a * t.cos();
    Vector3::new(x, b * t.sin() + c * (1.0 - (x / a) * (x / a)), 0.0)
}

/// Distance from p to the true closed profile: the nearest of 20,000 samples, refined by
/// golden section on t between its neighbours (the profile's own curvature radius is ≥ 1.2 mm,
/// so the nearest point is unique near p).
fn to_closed_profile(p: &Vector3<f64>) -> f64 {
    let n = 20_000;
    let at = |k: usize| std::f64::consts::TAU * k as f64 / n as f64;
    let d = |t: f64| (closed_profile(t) - p).norm();
    let k = (0..n)
        .min_by(|&i, &j| d(at(i)).total_cmp(&d(at(j))))
        .unwrap();
    let (mut lo, mut hi) = (at(k) - at(1), at(k) + at(1));
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    while hi - lo > 1e-13 {
        let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
        if d(x1) < d(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    d(0.5 * (lo + hi))
}

#[test]
fn a_closed_section_is_fitted_round_its_seam_and_planned_once_round() {
    let (s, _) = plan("blade-section-closed");
    let fit = &s["fit"];
    assert_eq!(fit["closed"], true);
    // the two spikes generate.py put in, one two points before the seam (its header says which)
    assert_eq!(fit["rejected_lines"], serde_json::json!([704, 2002]));
    assert_eq!(fit["points_used"], 1998);
    let rms = fit["rms_mm"].as_f64().unwrap();
    assert!((0.004..0.006).contains(&rms), "{rms}");
    // once round: it ends where it starts, and its length is the true perimeter (the smoothed
    // curve's length exceeds the truth by the noise it keeps, a few parts in 1e5; the sum of
    // 200,000 chords of the truth is short of it by ~1e-8 mm)
    let (start, end) = (&fit["start_mm"], &fit["end_mm"]);
    for i in 0..3 {
        let (a, b) = (start[i].as_f64().unwrap(), end[i].as_f64().unwrap());
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let m = 200_000;
    let perimeter: f64 = (0..m)
        .map(|k| {
            let t = |k: usize| std::f64::consts::TAU * k as f64 / m as f64;
            (closed_profile(t(k + 1)) - closed_profile(t(k))).norm()
        })
        .sum();
    let length = s["length_mm"].as_f64().unwrap();
    assert!(
        (length - perimeter).abs() < 5e-3,
        "length {length} mm, true perimeter {perimeter} mm"
    );
    // every tick within 10 µm of the true profile, the seam's included
    let ticks = positions("blade-section-closed");
    let worst = ticks
        .iter()
        .step_by(11)
        .chain(ticks.iter().take(20))
        .chain(ticks.iter().rev().take(20))
        .map(|p| to_closed_profile(&Vector3::from(*p)))
        .fold(0.0, f64::max);
    assert!(
        worst < 0.010,
        "a tick strays {worst} mm from the true profile"
    );
}

/// The spiky points through the other fits: the interpolating spline keeps the spikes and its
/// warning names their lines; the smoothing spline rejects them, and its path is as long as
/// the spike-free quadratic's to 2 µm (the spiky spline's is 13.7 mm longer).
#[test]
fn spikes_through_a_spline_are_named_and_a_smoothing_spline_rejects_them() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-section-spikes");
    let text = fs::read_to_string(root.join("blade-section-spikes.toml")).unwrap();
    let dir = std::env::temp_dir().join(format!("lieplan-spikes-{}", std::process::id()));
    fs::create_dir_all(&dir).unwrap();
    fs::copy(root.join("section.csv"), dir.join("section.csv")).unwrap();
    let fit = |kind: &str| {
        let config = dir.join(format!("{kind}.toml"));
        let text = text
            .replace("fit = \"polynomial\"", &format!("fit = \"{kind}\""))
            .replace("degree = 2\n", "")
            .replace("axis = \"x\"\n", "");
        fs::write(&config, text).unwrap();
        let out = dir.join(format!("out-{kind}"));
        run_plan(&config, &out, &["--no-report"]);
        let s: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        s
    };
    let lines = serde_json::json!([41, 115, 201, 481, 563, 584]);
    let spline = fit("spline");
    assert_eq!(spline["fit"]["points_suspect"], 6);
    assert_eq!(spline["fit"]["suspect_lines"], lines);
    assert!(spline["warnings"][0]
        .as_str()
        .unwrap()
        .contains("look like spikes"));
    let smooth = fit("smoothing-spline");
    assert_eq!(smooth["fit"]["rejected_lines"], lines);
    let (clean, _) = plan("blade-section");
    let length = |s: &serde_json::Value| s["length_mm"].as_f64().unwrap();
    assert!(
        (length(&smooth) - length(&clean)).abs() < 0.002,
        "{}",
        length(&smooth)
    );
    assert!(
        length(&spline) - length(&clean) > 13.0,
        "{}",
        length(&spline)
    );
    fs::remove_dir_all(&dir).unwrap();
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
    // slowed locally (the default), not scaled as a whole: J6's speed binds along the path
    assert_eq!(s["requested"]["speed_scale"].as_f64(), Some(1.0));
    let stretches = s["slowdown"]["stretches"].as_array().unwrap();
    assert!(!stretches.is_empty());
    assert!(
        stretches.iter().all(|st| st["binding"] == "J6-speed"),
        "{stretches:?}"
    );
    let ratio = s["robot"]["max_joint_speed_ratio"].as_f64().unwrap();
    assert!(ratio <= 1.0 && ratio > 0.99, "slowed just enough: {ratio}");
    // and so it is by the joints written, not only by the follower's own ratio
    let derived = joint_limits_hold(&s, &joints);
    assert!(derived > 0.99, "slowed just enough: {derived}");
    assert!(stdout.contains("auto_slow"), "{stdout}");
}

/// The plan's report folder (kept for the caller to read; removed by it).
fn report_of(name: &str) -> std::path::PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = root
        .join("examples")
        .join(name)
        .join(format!("{name}.toml"));
    let out = std::env::temp_dir().join(format!("lieplan-report-{}-{name}", std::process::id()));
    run_plan(&config, &out, &[]);
    out
}

/// The texts of an SVG, whitespace collapsed, entities as plotters writes them.
fn svg_texts(path: &Path) -> Vec<String> {
    let s = fs::read_to_string(path).unwrap();
    s.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1.split_once("</text>")?.0;
            Some(body.split_whitespace().collect::<Vec<_>>().join(" "))
        })
        .collect()
}

/// A review of the report: line-auto-slow plans one method (the geodesic) on a path too
/// short to cruise; its empty comparison figures are said to be empty, not drawn as empty
/// axes, its out-of-plane panel (±1.7e-16) is called round-off, and the captions describe
/// what is drawn. leading-edge's rate-y and rate-z (round-off beside rate-x) are said to be
/// zero, and no eq. (28) rate is the 2π/T jump of a half turn (6283 rad/s before).
#[test]
fn the_examples_figures_say_what_they_show() {
    let out = report_of("line-auto-slow");
    let f = out.join("figures");
    let axes = svg_texts(&f.join("axes.svg"));
    assert!(
        axes.iter()
            .any(|t| t.starts_with("Out of the plane") && t.contains("zero to round-off")),
        "{axes:?}"
    );
    for name in ["distance.svg", "poses-at-max.svg"] {
        let t = svg_texts(&f.join(name));
        assert!(
            t.iter()
                .any(|t| t.contains("Only one method was planned (geodesic)")),
            "{t:?}"
        );
        assert!(
            !t.iter().any(|t| t == "tick k" || t == "time t (s)"),
            "{name} has axes: {t:?}"
        );
    }
    let html = fs::read_to_string(out.join("report.html")).unwrap();
    for stale in ["Algorithm 1 keeps", "for Algorithm 1 a", "flat at"] {
        assert!(!html.contains(stale), "caption speaks of {stale:?}");
    }
    // slowed locally (the default): the caption says so, and names the binding joint
    assert!(
        html.contains("Slowed only where needed") && html.contains("J6-speed binding"),
        "the profile's caption"
    );
    // the profile draws the limits asked for and, slowed by auto_slow, the ones planned to
    let profile = svg_texts(&f.join("profile.svg"));
    for want in [
        "limit v = 2000 mm/s",
        "limit a = 20000 mm/s²",
        "limit a = -20000 mm/s²",
    ] {
        assert!(
            profile.iter().any(|t| t == want),
            "{want} not among {profile:?}"
        );
    }
    // slowed locally, the limits are not scaled as a whole: no "slowed to" line (the
    // whole-line rule draws one; the speed limit along the path is not drawn yet)
    assert!(
        !profile.iter().any(|t| t.starts_with("slowed to ")),
        "{profile:?}"
    );
    fs::remove_dir_all(&out).unwrap();

    let out = report_of("leading-edge");
    let f = out.join("figures");
    for (name, zero) in [
        ("rate-x.svg", false),
        ("rate-y.svg", true),
        ("rate-z.svg", true),
    ] {
        let t = svg_texts(&f.join(name));
        let said = t
            .iter()
            .any(|t| t.contains("angular acceleration&quot;") && t.contains("— zero"));
        assert_eq!(said, zero, "{name}: {t:?}");
    }
    let s: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for a in s["analysis"].as_array().unwrap() {
        // the fastest turn here: 300° in 2.6 s, a few rad/s at most; 2π/T would be 6283
        let rate = a["max_paper_rate_rad_s"].as_f64().unwrap();
        assert!(rate < 10.0, "{}: {rate}", a["method"]);
    }
    fs::remove_dir_all(&out).unwrap();
}
