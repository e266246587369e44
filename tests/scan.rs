//! Whole-blade scans (docs/scan.md): the example covers every section at normal incidence with the
//! standoff held, every axis within its limits, the joints continuous, the lines alternating;
//! closed forms on a cylinder and a cone; the modes (travel/line, tilt); refusals by name.
//!
//! Tolerances. Positions are O(1e2) mm, so double round-off is ~1e-13 mm; the poses are built
//! from the fitted curves in a few dozen flops, so normals and standoffs are exact to ~1e-15
//! rad and ~1e-13 mm. What the checks below allow beyond that is said beside each one.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use lieplan::profile::Profile;
use lieplan::testing::output::OutputDir;
use lieplan::testing::path::{fit_polynomial, Curve};
use lieplan::testing::robot::Robot;
use lieplan::{
    testing::csv::{SCAN_HEADER, SCAN_JOINT_COLUMNS},
    ScanConfig, ScanError,
};
use nalgebra::{Matrix3, Rotation3, Vector3};

mod common;
use common::xml::parse_xml;
use common::{scratch, Scratch};

/// One row of scan.csv.
#[derive(Debug, Clone)]
struct Row {
    k: u64,
    t: f64,
    section: i64,
    phase: String,
    p: Vector3<f64>,
    r: Matrix3<f64>,
    quat: [f64; 4],
    track_mm: f64,
    track_mm_s: f64,
    rotary_deg: f64,
    rotary_deg_s: f64,
    q: Option<[f64; 6]>,
}

impl Row {
    fn beam(&self) -> Vector3<f64> {
        self.r.column(2).into_owned()
    }
    fn x_axis(&self) -> Vector3<f64> {
        self.r.column(0).into_owned()
    }
    fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_matrix_unchecked(self.r)
    }
}

struct Run {
    summary: serde_json::Value,
    header: String,
    rows: Vec<Row>,
}

fn parse_csv(text: &str) -> (String, Vec<Row>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let joints = header.ends_with(SCAN_JOINT_COLUMNS);
    let rows = lines
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            let f = |i: usize| c[i].parse::<f64>().unwrap();
            Row {
                k: c[0].parse().unwrap(),
                t: f(1),
                section: c[2].parse().unwrap(),
                phase: c[3].to_string(),
                p: Vector3::new(f(4), f(5), f(6)),
                r: Matrix3::from_fn(|i, j| f(7 + 3 * i + j)),
                quat: [f(16), f(17), f(18), f(19)],
                track_mm: f(20),
                track_mm_s: f(21),
                rotary_deg: f(22),
                rotary_deg_s: f(23),
                q: joints.then(|| std::array::from_fn(|j| f(24 + j))),
            }
        })
        .collect();
    (header, rows)
}

/// Runs `config` into a scratch folder, commits, and reads the outputs back.
fn run(config: &Path, name: &str) -> Result<Run, lieplan::Error> {
    let out = scratch(name, Scratch::Absent);
    let c = ScanConfig::read(config)?;
    let mut dir = OutputDir::new(&out)?;
    let planned = lieplan::Scan::new(&c)?;
    let files = planned.write_into(&mut dir, &lieplan::WriteOptions::default())?;
    dir.commit()?;
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    // with [cscan] (the example) the pulses and the coverage map too (tests/cscan.rs); the
    // time plots of the speeds always, of the axes with a track or rotary, of the joints with
    // a robot
    let cscan = summary.get("cscan").is_some();
    let checks = &summary["checks"];
    let axes = !checks["track_position_mm"].is_null() || !checks["rotary_position_deg"].is_null();
    let robot = !summary["robot"].is_null();
    let mut want = vec!["scan.csv", "summary.json", "config.toml"];
    if cscan {
        want.push("triggers.csv");
    }
    want.push("figures/raster.svg");
    if cscan {
        want.push("figures/coverage.svg");
    }
    want.push("figures/scan-speeds.svg");
    if axes {
        want.push("figures/scan-axes.svg");
    }
    if robot {
        want.push("figures/scan-joints.svg");
    }
    want.push("report.html");
    assert_eq!(files, want);
    let (header, rows) = parse_csv(&fs::read_to_string(out.join("scan.csv")).unwrap());
    let svg = fs::read_to_string(out.join("figures/raster.svg")).unwrap();
    // well-formed XML whose root is the SVG, every polyline's points finite numbers
    let els = parse_xml(&svg).unwrap_or_else(|e| panic!("raster.svg is not well-formed: {e}"));
    assert_eq!(els[0].name, "svg");
    for e in els.iter().filter(|e| e.name == "polyline") {
        let points = e.attr("points").unwrap_or("");
        assert!(!points.is_empty(), "a polyline without points");
        for p in points.split_whitespace() {
            let (x, y) = p.split_once(',').expect("x,y");
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(x.is_finite() && y.is_finite(), "polyline point {p}");
        }
    }
    let texts: Vec<&str> = els
        .iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text.trim())
        .collect();
    // the raster shows every leg: one polyline per line (blue), per transit (green), per
    // approach and retract (orange), each colour once more for its legend entry
    let lines = summary["lines"].as_u64().unwrap() as usize;

    let polylines = |rgb: &str| {
        els.iter()
            .filter(|e| e.name == "polyline" && e.attr("stroke") == Some(rgb))
            .count()
    };

    assert_eq!(polylines("#1F77B4"), lines + 1, "scan lines");
    // each scan line is numbered at its start, as in the table of lines (from 0), and a line
    // slowed for the angular limit says so with its factor
    let per_line = summary["per_line"].as_array().unwrap();
    assert_eq!(per_line.len(), lines);
    for (line, l) in per_line.iter().enumerate() {
        let scale = l["speed_scale"].as_f64().unwrap();
        let label = if scale < 1.0 {
            format!("L{line} slowed ×{scale:.2}")
        } else {
            format!("L{line}")
        };
        assert!(texts.contains(&label.as_str()), "{label} not on the raster");
    }
    assert_eq!(polylines("#2CA02C"), lines - 1 + 1, "transits");
    assert_eq!(
        polylines("#FF7F0E"),
        2 * lines + 1,
        "approaches and retracts"
    );
    fs::remove_dir_all(&out).unwrap();
    Ok(Run {
        summary,
        header,
        rows,
    })
}

fn example_config() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan/blade-scan.toml")
}

/// The example, run once for every test of this file.
fn example() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| run(&example_config(), "example").unwrap_or_else(|e| panic!("{e}")))
}

/// The example with `motion.slowdown = "whole-line"`: each slowed line one uniformly slower
/// trapezoid, whose counts the summary holds (the default, "local", is tested in
/// tests/slowdown.rs).
fn example_whole_line() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = scratch("whole-line-config", Scratch::Absent);
        fs::create_dir_all(&dir).unwrap();
        let text = fs::read_to_string(example_config()).unwrap();
        let points = example_config().with_file_name("blade.csv");
        let text = text
            .replace(
                "points = \"blade.csv\"",
                &format!("points = {:?}", points.to_str().unwrap()),
            )
            .replace(
                "max_angular_velocity_deg_s = 60.0",
                "max_angular_velocity_deg_s = 60.0\nslowdown = \"whole-line\"",
            );
        assert!(text.contains("slowdown = \"whole-line\"") && text.contains("blade.csv\""));
        let config = dir.join("blade-scan-whole-line.toml");
        fs::write(&config, text).unwrap();
        run(&config, "whole-line").unwrap_or_else(|e| panic!("{e}"))
    })
}

/// The example's sections fitted as the config says (degree 5 along y), in section order.
fn example_curves() -> &'static Vec<Curve> {
    static CURVES: OnceLock<Vec<Curve>> = OnceLock::new();
    CURVES.get_or_init(|| {
        let set = lieplan::testing::points::read_points(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan/blade.csv"),
        )
        .unwrap();
        let mut grouped: BTreeMap<i64, Vec<Vector3<f64>>> = BTreeMap::new();
        for (p, s) in set.points.iter().zip(set.sections.as_ref().unwrap()) {
            grouped.entry(*s).or_default().push(*p);
        }
        grouped
            .values()
            .map(|pts| fit_polynomial(pts, 5, Some(Vector3::y())).unwrap())
            .collect()
    })
}

fn scan_rows(rows: &[Row]) -> impl Iterator<Item = &Row> {
    rows.iter().filter(|r| r.phase == "scan")
}

/// The derivative at 0 of the parabola through (t_m, p_m).
fn parabola_slope(t: [f64; 3], p: [Vector3<f64>; 3]) -> Vector3<f64> {
    let l0 = (-t[1] - t[2]) / ((t[0] - t[1]) * (t[0] - t[2]));
    let l1 = (-t[0] - t[2]) / ((t[1] - t[0]) * (t[1] - t[2]));
    let l2 = (-t[0] - t[1]) / ((t[2] - t[0]) * (t[2] - t[1]));
    p[0] * l0 + p[1] * l1 + p[2] * l2
}

/// The foot of the perpendicular from `x` on the curve extended beyond its domain (the
/// polynomial evaluated there): Newton on (C(w) − x)·C'(w) = 0 from `warm` (the previous
/// tick's foot on this curve) or, the first time, from the nearest point of the domain. Near
/// a section's end the neighbour's nearest point in its own domain would be its end point,
/// off the perpendicular by up to a millimetre on the tapered blade.
fn foot(c: &Curve, x: &Vector3<f64>, warm: &mut Option<f64>) -> f64 {
    let mut w = warm.unwrap_or_else(|| c.closest_parameter(x));
    for _ in 0..50 {
        let (p, d1, d2) = (c.point(w), c.derivative(w), c.second_derivative(w));
        let g = (p - x).dot(&d1);
        let dg = d1.norm_squared() + (p - x).dot(&d2);
        let step = g / dg;
        w -= step;
        if step.abs() < 1e-13 * (1.0 + w.abs()) {
            break;
        }
    }
    *warm = Some(w);
    w
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b)).to_degrees()
}

#[test]
fn the_example_covers_every_section_once_in_order() {
    let run = example();
    let s = &run.summary;
    assert_eq!(s["lines"], 50);
    // each section's scan ticks are one contiguous run, sections in order 0..49
    let mut order: Vec<i64> = Vec::new();
    for r in scan_rows(&run.rows) {
        if order.last() != Some(&r.section) {
            order.push(r.section);
        }
    }
    assert_eq!(order, (0..50).collect::<Vec<_>>());
    let curves = example_curves();
    for line in s["per_line"].as_array().unwrap() {
        let i = line["line"].as_u64().unwrap() as usize;
        // the whole fitted section is scanned: its surface length against the curve's (Simpson
        // on 0.25 mm panels against adaptive Gauss-Legendre: ~1e-12 relative)
        let coverage = line["coverage"].as_f64().unwrap();
        assert!(
            (coverage - 1.0).abs() < 1e-9,
            "line {i}: coverage {coverage}"
        );
        // the first and last scan ticks sit over the ends of the fitted curve's domain
        let (d0, d1) = curves[i].domain();
        let ends = [curves[i].point(d0), curves[i].point(d1)];
        let first = &run.rows[line["first_tick"].as_u64().unwrap() as usize];
        let last = &run.rows[line["last_tick"].as_u64().unwrap() as usize];
        assert_eq!(
            (first.phase.as_str(), last.phase.as_str()),
            ("scan", "scan")
        );
        for r in [first, last] {
            let x = r.p + r.beam() * 20.0;
            let d = ends
                .iter()
                .map(|e| (e - x).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-9,
                "line {i}: an end of the line is {d} mm from the curve's end"
            );
        }
    }
    assert!(s["min_coverage"].as_f64().unwrap() > 1.0 - 1e-9);
}

#[test]
fn ticks_run_continuously_with_t_equal_to_k_t() {
    let run = example();
    let period = run.summary["period_s"].as_f64().unwrap();
    assert_eq!(
        run.header,
        format!("{SCAN_HEADER}{SCAN_JOINT_COLUMNS}"),
        "the documented header"
    );
    assert_eq!(
        run.rows.len() as u64,
        run.summary["ticks"].as_u64().unwrap()
    );
    for (i, r) in run.rows.iter().enumerate() {
        assert_eq!(r.k, i as u64);
        // t is printed as k·T and read back exactly (ryu round-trips)
        assert_eq!(r.t, r.k as f64 * period);
    }
    // the file starts and ends with the probe retracted, at rest
    assert_eq!(run.rows[0].phase, "approach");
    assert_eq!(run.rows.last().unwrap().phase, "retract");
    let phases: Vec<&str> = run.rows.iter().map(|r| r.phase.as_str()).collect();
    for p in &phases {
        assert!(["scan", "retract", "transit", "approach"].contains(p));
    }
}

#[test]
fn the_probe_is_normal_to_the_fitted_surface_and_holds_its_standoff() {
    // Second route: the surface point is found on the fitted curve by nearest point (not by
    // the scan's parameter), the span direction from the nearest points of the neighbouring
    // fitted sections (not from the normal-plane crossings the scan uses). The two span
    // directions differ by a component along the tangent (which T × S ignores) and by
    // second-order terms: they agree to ~1e-5 rad, far inside the issue's 0.01°.
    let run = example();
    let curves = example_curves();
    let n = curves.len();
    let standoff = 20.0;
    let mut worst_normal = 0.0f64;
    let mut worst_standoff = 0.0f64;
    let mut checked = 0;
    let mut warm: Vec<Option<f64>> = vec![None; n];
    let mut current = usize::MAX;
    for r in scan_rows(&run.rows) {
        let i = r.section as usize;
        if i != current {
            // a new line: start every foot from a global nearest-point search
            warm.iter_mut().for_each(|w| *w = None);
            current = i;
        }
        let beam = r.beam();
        // the beam points into the part: the suction side faces +z in the part frame
        assert!(beam.z < 0.0, "tick {}: beam {beam}", r.k);
        let x = r.p + beam * standoff;
        let c = &curves[i];
        let u = foot(c, &x, &mut warm[i]);
        // standoff: the point a standoff down the beam lies on the fitted section
        worst_standoff = worst_standoff.max((c.point(u) - x).norm());
        let t = c.derivative(u).normalize();
        let mut near = |j: usize| {
            let cj = &curves[j];
            cj.point(foot(cj, &x, &mut warm[j])) - x
        };
        let s = if i == 0 {
            let (p1, p2) = (near(1), near(2));
            let h1 = p1.norm();
            parabola_slope([0.0, h1, h1 + (p2 - p1).norm()], [Vector3::zeros(), p1, p2])
        } else if i == n - 1 {
            let (p1, p0) = (near(n - 2), near(n - 3));
            let h2 = p1.norm();
            parabola_slope(
                [-(h2 + (p1 - p0).norm()), -h2, 0.0],
                [p0, p1, Vector3::zeros()],
            )
        } else {
            let (pm, pp) = (near(i - 1), near(i + 1));
            parabola_slope([-pm.norm(), 0.0, pp.norm()], [pm, Vector3::zeros(), pp])
        };
        let normal = t.cross(&s).normalize();
        let outward = if normal.z > 0.0 { normal } else { -normal };
        worst_normal = worst_normal.max(angle_deg(&beam, &-outward));
        checked += 1;
    }
    assert!(checked > 10_000);
    // the issue asks for 0.01°; the routes agree to 1e-3° (measured 9.6e-4°: the neighbours'
    // nearest points sit up to δ ≈ 0.03 mm along the curve from the normal-plane crossings,
    // which tilts S out of the tangent plane by ~κδ²/h ≈ 2e-5 rad)
    assert!(worst_normal < 2e-3, "normal off by {worst_normal} deg");
    // the issue asks for 1 µm; the point a standoff down the beam is on the fitted curve to
    // the round-off of the nearest-point search (~1e-13 mm)
    assert!(worst_standoff < 1e-9, "standoff off by {worst_standoff} mm");
    println!("second route: normal within {worst_normal:e} deg, standoff within {worst_standoff:e} mm over {checked} ticks");
    // the summary's own construction checks
    let c = &run.summary["checks"];
    assert!(c["max_normal_error_deg"].as_f64().unwrap() < 1e-9);
    assert!(c["max_standoff_error_mm"].as_f64().unwrap() < 1e-9);
}

#[test]
fn the_probe_not_the_surface_point_follows_the_trapezoid() {
    // Each line's chord between ticks is the profile's step s_k, rebuilt from the summary: the
    // probe's chord differs from its arc by κ²s³/24 < 1e-6 mm (s ≤ 0.4 mm, κ ≤ 1/40 mm⁻¹) and
    // the table's Hermite error is ~1e-8 mm; the surface point's chord is shorter by the factor
    // R/(R + h), tens of percent, so the test tells the two apart.
    let run = example_whole_line();
    for line in run.summary["per_line"].as_array().unwrap() {
        let f = |k: &str| line[k].as_f64().unwrap();
        let u = |k: &str| line[k].as_u64().unwrap();
        let profile = Profile {
            length_mm: f("probe_path_length_mm"),
            period_s: run.summary["period_s"].as_f64().unwrap(),
            n_accel: u("n_accel"),
            n_cruise: u("n_cruise"),
            velocity_mm_s: f("velocity_mm_s"),
            acceleration_mm_s2: f("acceleration_mm_s2"),
            shape: lieplan::profile::Shape::Trapezoid,
        };
        let (first, last) = (u("first_tick") as usize, u("last_tick") as usize);
        assert_eq!((last - first) as u64, profile.n());
        let (mut surface_sum, mut step_sum) = (0.0, 0.0);
        for k in 1..=profile.n() {
            let (a, b) = (
                &run.rows[first + k as usize - 1],
                &run.rows[first + k as usize],
            );
            let chord = (b.p - a.p).norm();
            let step = profile.step_mm(k);
            assert!(
                (chord - step).abs() < 1e-5,
                "line {}: tick {k}: chord {chord} step {step}",
                line["line"]
            );
            let sa = a.p + a.beam() * 20.0;
            let sb = b.p + b.beam() * 20.0;
            surface_sum += (sb - sa).norm();
            step_sum += step;
        }
        // on the convex side the surface point travels R/(R + h) of the probe's path
        assert!(
            surface_sum / step_sum < 0.95,
            "the surface point moves slower than the probe"
        );
        assert!(f("max_step_error_mm") < 1e-5);
    }
}

#[test]
fn no_limit_of_any_axis_is_exceeded_and_the_joints_are_continuous() {
    let run = example();
    let s = &run.summary;
    let period = s["period_s"].as_f64().unwrap();
    // limits from the example config
    let (v_scan, v_move, w_max) = (100.0, 200.0, 60.0);
    let (track_v, rotary_v) = (250.0, 30.0);
    let (track_a, rotary_a) = (500.0, 90.0);
    // rates may reach a limit within the trapezoid's 1e-9 relative ceiling tolerance
    let within = |x: f64, limit: f64| x <= limit * (1.0 + 2e-9);
    let config = ScanConfig::read(example_config()).unwrap();
    let robot = Robot::from_config(config.robot.as_ref().unwrap()).unwrap();
    let vmax = robot.max_joint_velocity_rad_s();
    let limits = robot.joint_limits_rad();
    let mut worst = BTreeMap::<&str, f64>::new();
    let mut note = |name: &'static str, v: f64| {
        let e = worst.entry(name).or_insert(0.0);
        *e = e.max(v);
    };
    for w in run.rows.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let speed = (b.p - a.p).norm() / period;
        if b.phase == "scan" && a.phase == "scan" {
            assert!(within(speed, v_scan), "tick {}: {speed} mm/s", b.k);
        } else {
            assert!(within(speed, v_move), "tick {}: {speed} mm/s", b.k);
        }
        let w_part = lieplan::so3::distance(&a.rotation(), &b.rotation()).to_degrees() / period;
        // relative to the base: the rotary turns the part about x
        let rot = |r: &Row| {
            Rotation3::from_axis_angle(&Vector3::x_axis(), r.rotary_deg.to_radians()) * r.rotation()
        };
        let w_base = lieplan::so3::distance(&rot(a), &rot(b)).to_degrees() / period;
        assert!(
            within(w_part, w_max) && within(w_base, w_max),
            "tick {}: {w_part} {w_base} deg/s",
            b.k
        );
        note("angular", w_part.max(w_base));
        // the axes' speed columns are the backward differences of their positions
        let tv = (b.track_mm - a.track_mm) / period;
        let rv = (b.rotary_deg - a.rotary_deg) / period;
        assert!((tv - b.track_mm_s).abs() <= 1e-9 * (1.0 + tv.abs()));
        assert!((rv - b.rotary_deg_s).abs() <= 1e-9 * (1.0 + rv.abs()));
        assert!(within(tv.abs(), track_v) && within(rv.abs(), rotary_v));
        let ta = (b.track_mm_s - a.track_mm_s) / period;
        let ra = (b.rotary_deg_s - a.rotary_deg_s) / period;
        assert!(
            within(ta.abs(), track_a) && within(ra.abs(), rotary_a),
            "tick {}: {ta} {ra}",
            b.k
        );
        note("track", tv.abs());
        note("rotary", rv.abs());
        // joints: no step beyond vmax·T (continuity across the whole scan, transitions included)
        let (qa, qb) = (a.q.unwrap(), b.q.unwrap());
        for j in 0..6 {
            assert!(
                (qb[j] - qa[j]).abs() <= vmax[j] * period * (1.0 + 1e-9),
                "tick {}: joint {} steps {} rad",
                b.k,
                j + 1,
                qb[j] - qa[j]
            );
            note("joint ratio", (qb[j] - qa[j]).abs() / (vmax[j] * period));
        }
    }
    for r in &run.rows {
        assert!((-100.0..=1000.0).contains(&r.track_mm));
        assert!((-90.0..=90.0).contains(&r.rotary_deg));
        let q = r.q.unwrap();
        for j in 0..6 {
            assert!(q[j] >= limits[j][0] && q[j] <= limits[j][1]);
        }
    }
    println!("largest over the ticks: {worst:?}");
    // the slowdowns bring the angular speed up to its limit, not only under it
    assert!(worst["angular"] > 0.99 * w_max);
    let c = &s["checks"];
    assert_eq!(c["all_within"], true);
    assert_eq!(s["robot"]["reachable"], true);
    assert_eq!(s["robot"]["branch_changes"], 0);
    assert!(s["robot"]["first_violation"].is_null());
    assert!(s["robot"]["min_abs_q5_deg"].as_f64().unwrap() > 30.0);
}

#[test]
fn the_robot_sees_the_tool_through_the_track_and_the_rotary() {
    // FK of the written joints, moved by the track, is the part-frame pose turned by the
    // rotary: the frames compose as docs/scan.md says. FK round trip ≤ 1e-6 mm, 1e-9 rad
    // (the follower's tolerances).
    let run = example();
    let config = ScanConfig::read(example_config()).unwrap();
    let robot = Robot::from_config(config.robot.as_ref().unwrap()).unwrap();
    for r in run.rows.iter().step_by(37) {
        let (p_fk, r_fk) = robot.forward_tool(&r.q.unwrap()).unwrap();
        let turn = Rotation3::from_axis_angle(&Vector3::x_axis(), r.rotary_deg.to_radians());
        let cell_p = turn * r.p; // the rotary axis passes through the origin
        let cell_r = turn * r.rotation();
        let moved = p_fk + Vector3::x() * r.track_mm;
        assert!((moved - cell_p).norm() < 1e-6, "tick {}", r.k);
        assert!(
            lieplan::so3::distance(&r_fk, &cell_r) < 1e-9,
            "tick {}",
            r.k
        );
    }
}

#[test]
fn lines_alternate_direction_and_axes_step_per_section() {
    let run = example();
    let lines = run.summary["per_line"].as_array().unwrap();
    let mut reference: Option<Vector3<f64>> = None;
    for (i, line) in lines.iter().enumerate() {
        let first = &run.rows[line["first_tick"].as_u64().unwrap() as usize];
        let last = &run.rows[line["last_tick"].as_u64().unwrap() as usize];
        let d = last.p - first.p;
        let r = *reference.get_or_insert(d);
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        assert!(d.dot(&r) * sign > 0.0, "line {i} runs the wrong way");
        assert_eq!(line["travel"].as_i64().unwrap() as f64, sign);
        // line mode: the tool keeps its heading along the first line on every line
        assert!(first.x_axis().dot(&r) > 0.0 && last.x_axis().dot(&r) > 0.0);
        // the track stands still on a line, at the section's span position (reference 0)
        let section_x = example_curves()[i].point(example_curves()[i].domain().0).x;
        for k in first.k..=last.k {
            let row = &run.rows[k as usize];
            assert_eq!(row.track_mm, first.track_mm);
            assert_eq!(row.rotary_deg, first.rotary_deg);
            assert_eq!(row.track_mm_s, 0.0);
        }
        // the centroid's x is the section's x (sections lie in x = const), to the fit's
        // round-off
        assert!(
            (first.track_mm - section_x).abs() < 1e-9,
            "line {i}: track {}",
            first.track_mm
        );
        // the rotary turns the line's mean normal to face +z (cell): its y component vanishes
        let n: Vec<f64> = line["mean_normal"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let turned = Rotation3::from_axis_angle(&Vector3::x_axis(), first.rotary_deg.to_radians())
            * Vector3::new(n[0], n[1], n[2]);
        assert!(
            turned.y.abs() < 1e-12 && turned.z > 0.0,
            "line {i}: {turned}"
        );
    }
    // the twist (25° over the span) is taken out by the rotary: its range spans about 25°
    let rot: Vec<f64> = lines
        .iter()
        .map(|l| l["rotary_deg"].as_f64().unwrap())
        .collect();
    let span =
        rot.iter().cloned().fold(f64::MIN, f64::max) - rot.iter().cloned().fold(f64::MAX, f64::min);
    assert!((span - 25.0).abs() < 1.0, "rotary range {span} deg");
}

#[test]
fn lines_that_bend_too_sharply_are_slowed_and_reported() {
    let run = example_whole_line();
    let s = &run.summary;
    let slowdowns = s["slowdowns"].as_array().unwrap();
    assert!(!slowdowns.is_empty());
    let lines = s["per_line"].as_array().unwrap();
    for sd in slowdowns {
        let i = sd["line"].as_u64().unwrap() as usize;
        let scale = sd["speed_scale"].as_f64().unwrap();
        let needed = sd["full_speed_angular_velocity_deg_s"].as_f64().unwrap();
        assert!(needed > 60.0 && scale < 1.0);
        // the speed falls by the ratio the angular speed needs, less the quantisation of the
        // profile (v' = L/(M·T): one tick in M)
        let v = sd["velocity_mm_s"].as_array().unwrap();
        let ratio = v[1].as_f64().unwrap() / v[0].as_f64().unwrap();
        let m =
            (lines[i]["n_accel"].as_u64().unwrap() + lines[i]["n_cruise"].as_u64().unwrap()) as f64;
        let wanted = 60.0 / needed;
        assert!(
            ratio <= wanted && ratio > wanted * (1.0 - 2.0 / m),
            "line {i}: {ratio} vs {wanted}"
        );
        assert_eq!(lines[i]["speed_scale"], sd["speed_scale"]);
        assert!(lines[i]["max_angular_velocity_deg_s"].as_f64().unwrap() <= 60.0);
        assert!(s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().starts_with(&format!("line {i} "))));
    }
    for line in lines {
        if line["speed_scale"].as_f64().unwrap() == 1.0 {
            assert!(line["max_angular_velocity_deg_s"].as_f64().unwrap() <= 60.0);
        }
    }
    // the tapered blade's tip bends more sharply than its root: the slowed lines are the tip's
    assert!(slowdowns
        .iter()
        .all(|sd| sd["line"].as_u64().unwrap() >= 25));
}

/// The example's noisy sections, smoothed instead of fitted by a quintic
/// (examples/blade-scan/blade-scan-smoothing.toml): the scan plans within every limit and
/// rejects nothing; the interpolating spline through the same points is refused for the
/// orientation step its noise makes.
#[test]
fn the_noisy_blade_scans_with_a_smoothing_spline_and_not_with_the_interpolating_one() {
    let config =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan/blade-scan-smoothing.toml");
    let run = run(&config, "smoothing").unwrap();
    let s = &run.summary;
    assert_eq!(s["checks"]["all_within"], true, "{}", s["checks"]);
    for line in s["per_line"].as_array().unwrap() {
        let fit = &line["fit"];
        assert_eq!(fit["kind"], "smoothing-spline");
        assert_eq!(fit["smoothing"]["criterion"], "noise");
        assert_eq!(fit["points_rejected"], 0, "line {}", line["line"]);
        // the noise rule leaves the laser's 5 µm of residual
        assert!((fit["rms_mm"].as_f64().unwrap() - 0.005).abs() < 1e-9);
    }
    let text = fs::read_to_string(&config)
        .unwrap()
        .replace("fit = \"smoothing-spline\"", "fit = \"spline\"")
        .replace("noise_mm = 0.005", "");
    let dir = scratch("interpolating", Scratch::Absent);
    fs::create_dir_all(&dir).unwrap();
    fs::copy(config.with_file_name("blade.csv"), dir.join("blade.csv")).unwrap();
    fs::write(dir.join("scan.toml"), text).unwrap();
    let e = ScanConfig::read(dir.join("scan.toml"))
        .map_err(ScanError::from)
        .and_then(|c| lieplan::Scan::new(&c).map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 0") && e.contains("step"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}

// ---- closed forms -------------------------------------------------------------------------

/// Writes `points.csv` (section,x,y,z) and `scan.toml` into a scratch folder.
fn case(name: &str, sections: &[Vec<Vector3<f64>>], config: &str) -> PathBuf {
    let dir = scratch(&format!("case-{name}"), Scratch::Absent);
    fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("section,x,y,z\n");
    for (i, pts) in sections.iter().enumerate() {
        for p in pts {
            text.push_str(&format!("{i},{},{},{}\n", p.x, p.y, p.z));
        }
    }
    fs::write(dir.join("points.csv"), text).unwrap();
    fs::write(dir.join("scan.toml"), config).unwrap();
    dir.join("scan.toml")
}

const CASE_CONFIG: &str = r#"
[motion]
period_s = 0.001
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 1000.0
max_angular_velocity_deg_s = 60.0

[sections]
points = "points.csv"
fit = "spline"

[probe]
standoff_mm = 20.0
outside = { direction = [0.0, 0.0, 1.0] }
x_axis = "line"

[transitions]
retract_mm = 5.0
"#;

/// Arcs of radius r(x) about the x axis, φ from −40° to 40° (0 at +z, towards +y), every
/// 0.25°, at the given x.
fn arcs(xs: &[f64], radius: impl Fn(f64) -> f64) -> Vec<Vec<Vector3<f64>>> {
    xs.iter()
        .map(|&x| {
            (0..=320)
                .map(|j| {
                    let phi = (-40.0 + 0.25 * f64::from(j)).to_radians();
                    Vector3::new(x, radius(x) * phi.sin(), radius(x) * phi.cos())
                })
                .collect()
        })
        .collect()
}

#[test]
fn on_a_cylinder_normals_are_radial_the_standoff_exact_and_the_slowdown_closed_form() {
    // R = 30 mm, h = 20 mm: the probe runs on circles of radius 50 mm, so at speed v the tool
    // turns at v/50 rad/s; at 100 mm/s that is 114.6°/s, over the 60°/s limit: every line
    // must be slowed to v = 60°/s · 50 mm = 52.36 mm/s (less at most one tick in ~1300).
    let (r, h) = (30.0, 20.0);
    let config = case(
        "cylinder",
        &arcs(&[0.0, 10.0, 20.0, 30.0, 40.0], |_| r),
        CASE_CONFIG,
    );
    let run = run(&config, "cylinder").unwrap();
    let mut worst_normal = 0.0f64;
    let mut worst_radius = 0.0f64;
    for row in scan_rows(&run.rows) {
        let beam = row.beam();
        let x = row.p + beam * h;
        let radial = Vector3::new(0.0, x.y, x.z).normalize();
        // a spline through points 0.13 mm apart on the circle: its tangent errs by ~4e-8°
        // inside the arc and up to ~9e-7° at its ends (the not-a-knot end condition), where
        // the bound below is set
        worst_normal = worst_normal.max(angle_deg(&beam, &-radial));
        worst_radius = worst_radius
            .max((Vector3::new(0.0, row.p.y, row.p.z).norm() - (r + h)).abs())
            .max((Vector3::new(0.0, x.y, x.z).norm() - r).abs());
        // the beam lies in the section's plane: no span component on a cylinder
        assert!(beam.x.abs() < 1e-9);
    }
    println!(
        "cylinder: normals within {worst_normal:e} deg of radial, radii within {worst_radius:e} mm"
    );
    assert!(worst_normal < 2e-6, "{worst_normal} deg");
    assert!(worst_radius < 1e-8, "{worst_radius} mm");
    let v_needed = 60f64.to_radians() * (r + h);
    let arc = 80f64.to_radians();
    for line in run.summary["per_line"].as_array().unwrap() {
        let v = line["velocity_mm_s"].as_f64().unwrap();
        assert!(
            v <= v_needed && v > v_needed * (1.0 - 1e-3),
            "{v} vs {v_needed}"
        );
        assert!(line["max_angular_velocity_deg_s"].as_f64().unwrap() <= 60.0);
        // lengths: the probe's circle and the surface's
        assert!((line["probe_path_length_mm"].as_f64().unwrap() - (r + h) * arc).abs() < 1e-6);
        assert!((line["surface_length_mm"].as_f64().unwrap() - r * arc).abs() < 1e-6);
    }
    assert_eq!(run.summary["slowdowns"].as_array().unwrap().len(), 5);
}

#[test]
fn on_a_cone_the_normal_leans_with_the_generator() {
    // r(x) = 40 − x tan 15°: the outward normal is (sin α, cos α sin φ, cos α cos φ). The span
    // direction comes from the neighbouring sections (the generator), not from the section's
    // plane: a method that ignored it would be 15° off.
    let alpha = 15f64.to_radians();
    let xs = [0.0, 8.0, 16.0, 24.0, 32.0];
    let config = case("cone", &arcs(&xs, |x| 40.0 - x * alpha.tan()), CASE_CONFIG);
    let run = run(&config, "cone").unwrap();
    let mut worst = 0.0f64;
    for row in scan_rows(&run.rows) {
        let x = row.p + row.beam() * 20.0;
        let phi = x.y.atan2(x.z);
        let n = Vector3::new(
            alpha.sin(),
            alpha.cos() * phi.sin(),
            alpha.cos() * phi.cos(),
        );
        worst = worst.max(angle_deg(&row.beam(), &-n));
    }
    // three points on a straight generator: the parabola's slope is the generator exactly;
    // what remains is the spline's tangent error (~1e-10 rad)
    println!("cone: normals within {worst:e} deg of the closed form");
    assert!(worst < 1e-6, "{worst} deg");
}

#[test]
fn travel_mode_turns_the_tool_with_the_travel_and_tilt_tilts_the_beam() {
    let config = CASE_CONFIG.replace("x_axis = \"line\"", "x_axis = \"travel\"\ntilt_deg = 15.0");
    let sections = arcs(&[0.0, 10.0, 20.0, 30.0], |_| 30.0);
    let run = run(&case("travel", &sections, &config), "travel").unwrap();
    let lines = run.summary["per_line"].as_array().unwrap();
    for (i, line) in lines.iter().enumerate() {
        let (a, b) = (
            line["first_tick"].as_u64().unwrap() as usize,
            line["last_tick"].as_u64().unwrap() as usize,
        );
        for w in run.rows[a..=b].windows(2) {
            let travel = w[1].p - w[0].p;
            if travel.norm() > 1e-6 {
                // x along the travel, line after line (alternating in the part frame)
                assert!(w[1].x_axis().dot(&travel) > 0.0, "line {i}");
            }
        }
        for row in &run.rows[a..=b] {
            // the beam is 15° from the inward normal, in the plane of the normal and x
            let standoff = 20.0;
            let x = row.p + row.beam() * standoff;
            let radial = Vector3::new(0.0, x.y, x.z).normalize();
            assert!((angle_deg(&row.beam(), &-radial) - 15.0).abs() < 2e-6);
            assert!(
                row.r.column(1).dot(&radial).abs() < 1e-9,
                "y is normal to the scan plane"
            );
            assert!((Vector3::new(0.0, x.y, x.z).norm() - 30.0).abs() < 1e-8);
        }
    }
    // between lines the tool turns about 180° about its beam, back and forth
    let turns: Vec<f64> = run.summary["transitions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t["rotation_deg"].as_f64().unwrap())
        .filter(|d| *d > 0.0)
        .collect();
    assert_eq!(turns.len(), 3);
    assert!(turns.iter().all(|d| (d - 180.0).abs() < 1.0), "{turns:?}");
}

#[test]
fn parallel_planning_is_deterministic() {
    let sections = arcs(&[0.0, 10.0, 20.0], |_| 30.0);
    let config = case("determinism", &sections, CASE_CONFIG);
    let a = run(&config, "det-a").unwrap();
    let b = run(&config, "det-b").unwrap();
    assert_eq!(a.summary, b.summary);
    assert_eq!(a.rows.len(), b.rows.len());
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!((x.p, x.r, x.quat), (y.p, y.r, y.quat));
    }
}

// ---- refusals -----------------------------------------------------------------------------

fn refusal(name: &str, config: &str, sections: usize) -> String {
    let path = case(
        name,
        &arcs(
            &(0..sections).map(|i| 10.0 * i as f64).collect::<Vec<_>>(),
            |_| 30.0,
        ),
        config,
    );
    let out = scratch(&format!("refused-{name}"), Scratch::Absent);
    let result = ScanConfig::read(&path)
        .map_err(lieplan::Error::from)
        .and_then(|c| {
            let mut dir = OutputDir::new(&out)?;
            let planned = lieplan::Scan::new(&c)?;
            Ok(planned.write_into(&mut dir, &lieplan::WriteOptions::default())?)
        });
    // a refused scan leaves nothing behind
    assert!(!out.exists(), "{name}: the output folder was created");
    match result {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn invalid_configs_are_refused_by_key() {
    let cases: &[(&str, String, usize, &str)] = &[
        (
            "unknown-key",
            CASE_CONFIG.replace("[probe]", "[probe]\nstandof_mm = 3.0"),
            3,
            "scan.toml:13:1: unknown field `standof_mm`",
        ),
        (
            "outside-both",
            CASE_CONFIG.replace(
                "outside = { direction = [0.0, 0.0, 1.0] }",
                "outside = { direction = [0.0, 0.0, 1.0], point_mm = [0.0, 0.0, 100.0] }",
            ),
            3,
            "probe.outside: give exactly one of",
        ),
        ("one-section", CASE_CONFIG.to_string(), 1, "sections.points: the surface normal needs at least 2 sections"),
        (
            "polyline",
            CASE_CONFIG.replace("fit = \"spline\"", "fit = \"polyline\""),
            3,
            "sections.fit: unknown fit \"polyline\"",
        ),
        (
            "x-axis",
            CASE_CONFIG.replace("x_axis = \"line\"", "x_axis = \"sideways\""),
            3,
            "probe.x_axis: must be \"travel\" or \"line\"",
        ),
        (
            "angular",
            CASE_CONFIG.replace("max_angular_velocity_deg_s = 60.0", "max_angular_velocity_deg_s = 0.0"),
            3,
            "motion.max_angular_velocity_deg_s: must be a finite number > 0",
        ),
        (
            "track-limits",
            format!("{CASE_CONFIG}\n[track]\ndirection = [1.0, 0.0, 0.0]\nlimits_mm = [-5.0, 5.0]\nmax_velocity_mm_s = 100.0\nreference_mm = [0.0, 0.0, 0.0]\n"),
            3,
            "track.limits_mm: line 1 (section 1) needs the track at 10.000 mm, outside [-5, 5] mm",
        ),
        (
            "rotary-face",
            format!("{CASE_CONFIG}\n[rotary]\npoint_mm = [0.0, 0.0, 0.0]\ndirection = [1.0, 0.0, 0.0]\nlimits_deg = [-90.0, 90.0]\nmax_velocity_deg_s = 30.0\n"),
            3,
            "rotary.face_direction: is required without a [robot]",
        ),
    ];
    for (name, config, sections, expected) in cases {
        let message = refusal(name, config, *sections);
        assert!(message.contains(expected), "{name}: {message}");
    }
}

#[test]
fn an_unreachable_scan_names_the_tick() {
    // the robot far from the part: refused, naming the tick and the robot
    let config = format!(
        "{CASE_CONFIG}\n[robot]\nmodel = \"irb2400_10\"\nbase = {{ position_mm = [0.0, -5000.0, 0.0], euler_xyz_deg = [0.0, 0.0, 90.0] }}\ninitial_joints_deg = [0.0, 0.0, 0.0, 0.0, 30.0, 0.0]\n"
    );
    let message = refusal("unreachable", &config, 2);
    assert!(
        message.contains("tick 0") && message.contains("out of reach"),
        "{message}"
    );
}

#[test]
fn the_header_constant_names_every_column() {
    let cols: Vec<&str> = SCAN_HEADER.split(',').collect();
    assert_eq!(cols.len(), 24);
    assert_eq!(&cols[..4], ["k", "t", "section", "phase"]);
    assert_eq!(
        &cols[20..],
        ["track_mm", "track_mm_s", "rotary_deg", "rotary_deg_s"]
    );
    assert_eq!(SCAN_JOINT_COLUMNS, ",q1,q2,q3,q4,q5,q6");
}

/// The scan's report page is offline, names every line and shows the raster figure.
#[test]
fn the_scan_report_page_shows_the_raster_and_every_line() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let config_path = root.join("examples/blade-scan/blade-scan.toml");
    let config = lieplan::ScanConfig::read(&config_path).unwrap();
    let dir = std::env::temp_dir().join(format!("lieplan-scan-report-{}", std::process::id()));
    let planned = lieplan::Scan::new(&config).unwrap();
    let files = planned
        .write(&dir, &lieplan::WriteOptions::default())
        .unwrap();
    assert!(files.contains(&dir.join("report.html")));
    let page = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert!(page.contains("<img src=\"figures/raster.svg\""));
    // no network: the only scripts are the inlined 3D view's (with the `report` feature)
    let lower = page.to_lowercase();
    assert!(!lower.contains("<script src") && !lower.contains("src=\"http"));
    assert!(!lower.contains("href=\"http"));
    assert_eq!(page.contains("id=\"view3d\""), cfg!(feature = "report"));
    assert!(page.contains("id=\"verdict\""));
    if !cfg!(feature = "report") {
        assert!(!page.contains("<script"));
    }
    let rows = page.matches("<tr><td class=n>").count();
    assert_eq!(
        rows,
        planned.summary().per_line.len(),
        "one table row per line"
    );
    assert!(!page.contains("EXCEEDED"));
    std::fs::remove_dir_all(&dir).unwrap();
}
