//! The seven-axis linkage (`rotary.mode` / `track.mode` = "linked", src/scan/linked.rs),
//! checked against what does not share its code: a closed form (a cylinder turned round its
//! own axis), an independent composition of the frames on every tick (nalgebra's axis-angle
//! and the robot's forward kinematics against the part-frame pose), and the limits from
//! scan.csv's own columns.

use std::path::{Path, PathBuf};

use lieplan::{Scan, ScanConfig, WriteOptions};
use nalgebra::{Rotation3, Unit, Vector3};

mod common;
use common::{scratch, Scratch};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A cylinder of radius `r` about the x axis: three closed sections at x = −10, 0, 10 mm,
/// `n` points each (exact, on the circle).
fn cylinder_csv(r: f64, n: usize) -> String {
    let mut s = String::from("section,x,y,z\n");
    for (i, x) in [-10.0, 0.0, 10.0].iter().enumerate() {
        for j in 0..n {
            let a = std::f64::consts::TAU * j as f64 / n as f64;
            s.push_str(&format!(
                "{i},{x},{:.17},{:.17}\n",
                r * a.cos(),
                r * a.sin()
            ));
        }
    }
    s
}

const CYLINDER: &str = r#"
[motion]
period_s = 0.004
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 500.0
max_angular_velocity_deg_s = 60.0

[sections]
points = "cylinder.csv"
fit = "spline"
closed = true
start_near_mm = [0.0, 0.0, 50.0]

[probe]
standoff_mm = 20.0
outside = { away_from_centroid = true }
x_axis = "line"

[transitions]
retract_mm = 10.0

[rotary]
mode = "linked"
point_mm = [0.0, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
limits_deg = [-400.0, 400.0]
max_velocity_deg_s = 200.0
max_acceleration_deg_s2 = 2000.0
beam_direction = [0.0, 0.0, -1.0]
"#;

/// The angle between two rotations, accurate for small ones: ‖A − B‖_F = 2√2·sin(θ/2)
/// (nalgebra's `angle_to` goes through acos, which resolves nothing below ~1.5e-8 rad).
fn angle_between(a: &Rotation3<f64>, b: &Rotation3<f64>) -> f64 {
    let f = (a.matrix() - b.matrix()).norm();
    2.0 * (f / (2.0 * std::f64::consts::SQRT_2)).min(1.0).asin()
}

fn rotary_about_x(theta_rad: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&Vector3::x_axis(), theta_rad)
}

/// A cylinder whose axis is the rotary's, scanned round its circumference in linked mode: the
/// probe runs on a circle of radius ρ = R + standoff, so the rotary turns by Δs/ρ per tick
/// (v/ρ rad/s) and the tool stands still in the cell (no track, so relative to the robot's
/// base too), to 1e-9 mm and rad on every scan tick.
#[test]
fn a_cylinder_turned_round_its_axis_keeps_the_tool_still() {
    let dir = scratch("cylinder", Scratch::Empty);
    let r = 50.0;
    let rho = r + 20.0;
    std::fs::write(dir.join("cylinder.csv"), cylinder_csv(r, 20_000)).unwrap();
    let cfg = ScanConfig::parse(CYLINDER, &dir.join("cylinder.toml")).unwrap();
    let scan = Scan::new(&cfg).unwrap();
    let mut first: Option<(Vector3<f64>, Rotation3<f64>)> = None;
    let mut prev: Option<(Vector3<f64>, f64)> = None;
    let (mut worst_mm, mut worst_rad, mut worst_step) = (0.0f64, 0.0f64, 0.0f64);
    let mut scan_ticks = 0;
    let mut line = -1i64;
    for t in scan.ticks() {
        if t.phase != lieplan::Phase::Scan {
            prev = None;
            continue;
        }
        if t.section != line {
            line = t.section;
            first = None;
        }
        scan_ticks += 1;
        let q = Vector3::from(t.position_mm);
        let rot = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_row_slice(
            &t.rotation.concat(),
        ));
        let theta = t.rotary_deg.to_radians();
        let cell_p = rotary_about_x(theta) * q;
        let cell_r = rotary_about_x(theta) * rot;
        match &first {
            None => first = Some((cell_p, cell_r)),
            Some((p0, r0)) => {
                worst_mm = worst_mm.max((cell_p - p0).norm());
                worst_rad = worst_rad.max(angle_between(r0, &cell_r));
            }
        }
        if let Some((q0, th0)) = prev {
            // the chord of the tick on the circle of radius ρ gives its angle: 2·asin(c/2ρ)
            let turn = 2.0 * ((q - q0).norm() / (2.0 * rho)).asin();
            worst_step = worst_step.max(((theta - th0).abs() - turn).abs());
        }
        prev = Some((q, theta));
    }
    eprintln!("cylinder: {scan_ticks} scan ticks, tool in the cell within {worst_mm:e} mm, {worst_rad:e} rad; rotary steps within {worst_step:e} rad of Δs/ρ");
    assert!(scan_ticks > 1000, "{scan_ticks} scan ticks");
    // 1e-9: the periodic spline through 20,000 exact points keeps the normal radial to ~1e-11
    assert!(worst_mm < 1e-9, "tool moved {worst_mm:e} mm in the cell");
    assert!(
        worst_rad < 1e-9,
        "tool turned {worst_rad:e} rad in the cell"
    );
    assert!(
        worst_step < 1e-9,
        "rotary step off v/ρ by {worst_step:e} rad"
    );
    // the summary agrees: the beam never strays, the rotary turns a whole circle per line
    let s = scan.summary();
    for l in &s.per_line {
        let linked = l.linked.as_ref().unwrap();
        assert!(linked.beam_max_angle_deg.unwrap() < 1e-7);
        let [lo, hi] = linked.rotary_range_deg.unwrap();
        let turn = (hi - lo).to_radians();
        // a whole turn of the probe path less nothing: the line is the full circumference
        assert!(
            (turn - l.probe_path_length_mm / rho).abs() < 1e-9,
            "{turn} vs {}",
            l.probe_path_length_mm / rho
        );
        assert!((l.probe_path_length_mm - std::f64::consts::TAU * rho).abs() < 1e-6);
    }
    // the wrist does nothing on the lines: relative to the base the tool is still there
    let c = &s.checks;
    assert!(c.rotary_velocity_scan_deg_s.unwrap().within);
    assert!(c.rotary_acceleration_scan_deg_s2.unwrap().within);
    assert!(c.all_within);
}

/// Reads a CSV into its header and rows of numbers (phase as its index in the known names).
/// The wrap example's lines are slowed over their whole length for the linked rotary (its
/// slowest, line 23, needs 53.6 deg/s of the 60 allowed at full speed: the angular limit does
/// not bind). The verdict and the warnings say what binds and that the stretch is the whole
/// line (issue 35: the verdict read "would turn at 53.61 of 60 deg/s" and each warning
/// "slowed only there: 1 stretch … from 0.000 to 181.455 mm").
fn the_wrap_example_says_what_binds(scan: &Scan) {
    use lieplan::summary::VerdictKind;
    let s = scan.summary();
    let v = &s.verdict;
    assert_eq!(v, &s.computed_verdict());
    assert_eq!(v.kind, VerdictKind::Adjusted);
    assert!(
        v.binding.starts_with("line 23 (section 23) is bound over the whole line by the rotary's speed or acceleration limit; slowed to 0.07663 of the speed"),
        "{}",
        v.binding
    );
    assert!(!v.binding.contains("would turn"), "{}", v.binding);
    let line23 = s
        .warnings
        .iter()
        .find(|w| w.starts_with("line 23 (section 23):"))
        .expect("line 23 warns");
    assert!(
        line23.contains("the linked rotary keeps its speed and acceleration limits: slowed over the whole line (157.402 mm), bound by the rotary's speed or acceleration limit"),
        "{line23}"
    );
    assert!(
        s.warnings.iter().all(|w| !w
            .contains("slowed only there: 1 stretch of the probe path, the slowest at")
            || !w.contains(" from 0.000 to ")),
        "no whole-line stretch is called a stretch: {:?}",
        s.warnings
    );
}

fn read_scan_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let phases = ["scan", "retract", "transit", "approach"];
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|_| phases.iter().position(|p| *p == v).unwrap() as f64)
                })
                .collect()
        })
        .collect();
    (header, rows)
}

/// examples/blade-wrap in linked mode, tick by tick from its scan.csv: the composition
/// cell_from_part(θ_k)·part_from_tool_k equals cell_from_base(d_k)·FK(q_k)·tool (1e-6 mm,
/// 1e-9 rad), and the rotary's and the track's positions, speeds and accelerations, as
/// backward differences of the written columns, stay within the config's limits.
#[test]
fn the_wrap_example_composes_every_tick_and_keeps_every_axis_limit() {
    let dir = scratch("wrap", Scratch::Empty);
    let cfg = ScanConfig::read(repo("examples/blade-wrap/blade-wrap.toml")).unwrap();
    let scan = Scan::new(&cfg).unwrap();
    scan.write(
        &dir,
        &WriteOptions {
            report: false,
            ..WriteOptions::default()
        },
    )
    .unwrap();
    the_wrap_example_says_what_binds(&scan);
    let (header, rows) = read_scan_csv(&dir.join("scan.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let setup = scan.setup();
    let robot = setup.robot.as_ref().unwrap();
    let track = setup.track.as_ref().unwrap();
    let rotary = setup.rotary.as_ref().unwrap();
    let axis = Unit::new_normalize(Vector3::new(
        cfg.rotary.as_ref().unwrap().direction[0],
        cfg.rotary.as_ref().unwrap().direction[1],
        cfg.rotary.as_ref().unwrap().direction[2],
    ));
    let c = Vector3::from(cfg.rotary.as_ref().unwrap().point_mm);
    let t_hat = Vector3::from(cfg.track.as_ref().unwrap().direction).normalize();
    let period = setup.limits.period_s;
    let (mut worst_mm, mut worst_rad) = (0.0f64, 0.0f64);
    let mut prev: Option<(f64, f64, f64, f64)> = None; // track, rotary, their speeds
    let (mut rv, mut ra, mut tv, mut ta) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let [rlo, rhi] = cfg.rotary.as_ref().unwrap().limits_deg;
    let [tlo, thi] = cfg.track.as_ref().unwrap().limits_mm;
    let mut moved_on_lines = 0usize;
    for row in &rows {
        let p = Vector3::new(row[col("x")], row[col("y")], row[col("z")]);
        let m: Vec<f64> = [
            "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
        ]
        .iter()
        .map(|n| row[col(n)])
        .collect();
        let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_row_slice(&m));
        let theta = row[col("rotary_deg")].to_radians();
        let d = row[col("track_mm")];
        let q: [f64; 6] = std::array::from_fn(|i| row[col(&format!("q{}", i + 1))]);
        // the part pose into the cell by the rotary, independently of lieplan's axes.rs
        let ra_rot = Rotation3::from_axis_angle(&axis, theta);
        let cell_p = c + ra_rot * (p - c);
        let cell_r = ra_rot * r;
        // the robot's: forward kinematics in the platform frame, moved by the track
        let (fp, fr) = robot.forward_tool(&q).unwrap();
        let robot_p = fp + t_hat * d;
        worst_mm = worst_mm.max((cell_p - robot_p).norm());
        worst_rad = worst_rad.max(angle_between(&cell_r, &fr));
        assert!((rlo..=rhi).contains(&row[col("rotary_deg")]));
        assert!((tlo..=thi).contains(&d));
        if let Some((d0, th0, dv0, thv0)) = prev {
            let dv = (d - d0) / period;
            let thv = (row[col("rotary_deg")] - th0) / period;
            tv = tv.max(dv.abs());
            rv = rv.max(thv.abs());
            ta = ta.max(((dv - dv0) / period).abs());
            ra = ra.max(((thv - thv0) / period).abs());
            if row[col("phase")] == 0.0 && (thv != 0.0) {
                moved_on_lines += 1;
            }
            prev = Some((d, row[col("rotary_deg")], dv, thv));
        } else {
            prev = Some((d, row[col("rotary_deg")], 0.0, 0.0));
        }
    }
    eprintln!("blade-wrap: {} ticks composed within {worst_mm:e} mm, {worst_rad:e} rad; rotary ≤ {rv} deg/s, {ra} deg/s²; track ≤ {tv} mm/s, {ta} mm/s²", rows.len());
    assert!(worst_mm < 1e-6, "composition off by {worst_mm:e} mm");
    assert!(worst_rad < 1e-9, "composition off by {worst_rad:e} rad");
    // the rotary turns during the lines (the linkage), and every rate keeps its limit (the
    // summary's 1e-12 relative slack for a rate computed at the limit)
    assert!(
        moved_on_lines > rows.len() / 2,
        "{moved_on_lines} of {}",
        rows.len()
    );
    let slack = 1.0 + 1e-9;
    assert!(rv <= rotary.max_velocity_deg_s * slack, "rotary {rv} deg/s");
    assert!(
        ra <= rotary.max_acceleration_deg_s2.unwrap() * slack,
        "rotary {ra} deg/s²"
    );
    assert!(tv <= track.max_velocity_mm_s * slack, "track {tv} mm/s");
    assert!(
        ta <= track.max_acceleration_mm_s2.unwrap() * slack,
        "track {ta} mm/s²"
    );
    // and the summary says the same of them
    let s = scan.summary();
    let rc = s.checks.rotary_velocity_deg_s.unwrap();
    assert!(
        (rc.max - rv).abs() <= 1e-9 * rv.max(1.0),
        "{} vs {rv}",
        rc.max
    );
    assert!(s.checks.all_within);
    // the wrist barely turns: relative to the base far below the part's turning
    assert!(
        s.checks.angular_velocity_base_deg_s.max < 0.5 * s.checks.angular_velocity_part_deg_s.max
    );
    assert!(
        s.checks.angular_velocity_part_deg_s.limit.is_none(),
        "reported only"
    );
    for l in &s.per_line {
        let linked = l.linked.as_ref().unwrap();
        let [lo, hi] = linked.rotary_range_deg.unwrap();
        // round the leading edge: the rotary turns the profile by more than 150 degrees
        assert!(hi - lo > 150.0, "line {}: {lo}..{hi}", l.line);
        assert!(linked.beam_max_angle_deg.unwrap() < 0.01);
        assert!(linked.track_range_mm.is_some());
    }
}

/// The same blade with the axes per line: the wrist cannot turn the probe round the nose, and
/// the scan is refused naming the first joint limit (the issue's "refuse it naming the first
/// joint or angular limit").
#[test]
fn the_wrap_example_per_line_is_refused_naming_the_joint() {
    let cfg = ScanConfig::read(repo("tests/data/blade-wrap-per-line.toml")).unwrap();
    let err = Scan::new(&cfg).unwrap_err().to_string();
    assert!(err.contains("joint 5 exceeds its position limit"), "{err}");
}

fn wrap_with(edits: &[(&str, &str)]) -> Result<Scan, String> {
    let mut text = std::fs::read_to_string(repo("examples/blade-wrap/blade-wrap.toml")).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replacen(from, to, 1);
    }
    let cfg = ScanConfig::parse(&text, &repo("examples/blade-wrap/edited.toml"))
        .map_err(|e| e.to_string())?;
    Scan::new(&cfg).map_err(|e| e.to_string())
}

#[test]
fn linked_configs_that_cannot_work_are_refused_naming_the_key() {
    // the rotary's limits short of the turn round the nose, beyond the cone
    let e =
        wrap_with(&[("limits_deg = [-270.0, 270.0]", "limits_deg = [-60.0, 60.0]")]).unwrap_err();
    assert!(
        e.starts_with("rotary.cone_deg") && e.contains("rotary.limits_deg"),
        "{e}"
    );
    // a beam along the rotary axis
    let e = wrap_with(&[(
        "# beam_direction: the default",
        "beam_direction = [1.0, 0.0, 0.0]\n# the default",
    )])
    .unwrap_err();
    assert!(e.starts_with("rotary.beam_direction"), "{e}");
    // per-line keys in linked mode and linked-only keys per line
    let e = wrap_with(&[(
        "cone_deg = 10.0",
        "cone_deg = 10.0\nface_direction = [0.0, 0.0, 1.0]",
    )])
    .unwrap_err();
    assert!(e.contains("rotary.face_direction"), "{e}");
    let e = wrap_with(&[("max_acceleration_deg_s2 = 720.0\n", "")]).unwrap_err();
    assert!(e.contains("rotary.max_acceleration_deg_s2"), "{e}");
    let e = wrap_with(&[
        (
            "mode = \"linked\"                     # the rotary turns during the line",
            "mode = \"per-line\"",
        ),
        ("cone_deg = 10.0", ""),
    ])
    .unwrap_err();
    assert!(e.contains("track.mode"), "{e}");
    // the linked track beyond its limits
    let e = wrap_with(&[(
        "limits_mm = [-100.0, 1000.0]",
        "limits_mm = [-100.0, 100.0]",
    )])
    .unwrap_err();
    assert!(
        e.starts_with("track.limits_mm") && e.contains("linked track"),
        "{e}"
    );
    // away_from_centroid = false is no rule
    let e = wrap_with(&[("away_from_centroid = true", "away_from_centroid = false")]).unwrap_err();
    assert!(e.contains("probe.outside.away_from_centroid"), "{e}");
}

/// Rotary limits a little short of what the nose needs: the angle is saturated smoothly into
/// them (never beyond), the beam strays within the cone where they bind, a warning names the
/// line, and the rest of the line still follows the beam direction.
#[test]
fn limits_short_of_the_turn_are_kept_and_the_beam_strays_within_the_cone() {
    let scan = wrap_with(&[(
        "limits_deg = [-270.0, 270.0]",
        "limits_deg = [-60.0, 150.0]",
    )])
    .unwrap();
    let s = scan.summary();
    let cone = 10.0;
    let mut softened = 0;
    for l in &s.per_line {
        let linked = l.linked.as_ref().unwrap();
        let [lo, hi] = linked.rotary_range_deg.unwrap();
        assert!(lo >= -60.0 && hi <= 150.0, "line {}: {lo}..{hi}", l.line);
        let stray = linked.beam_max_angle_deg.unwrap();
        assert!(stray <= cone * (1.0 + 1e-9), "line {}: {stray}", l.line);
        if stray > 1.0 {
            softened += 1;
            assert!(
                s.warnings
                    .iter()
                    .any(|w| w.starts_with(&format!("line {} ", l.line))
                        && w.contains("strays up to")),
                "line {}: no warning in {:?}",
                l.line,
                s.warnings
            );
        }
    }
    // the suction side's end needs up to 155.6° on the lines near the root
    assert!(softened > 0, "no line needed the saturation");
    assert!(s.checks.all_within);
}
