//! Paths no other test reaches: the scan's external-axis limits where they bind.
//!
//! Every expected value here is derived from the scan's own ticks (`Scan::ticks`, the rows of
//! `scan.csv`) or from the closed form of the quantised trapezoid, never read back from the
//! summary it is compared with.
//!
//! The part: five circular arcs of radius 30 mm about the x axis, 10 mm apart along it, each
//! turned 4° further about x than the one before, so that facing each section's mean normal
//! up takes the rotary 4° per line and stepping the robot along x takes the track 10 mm per
//! line. Each transit then moves the track by D = 10 mm and the rotary by Δ ≈ 4°, and the
//! axis whose limit is made the tightest paces it (docs/scan.md, "Raster and transitions").

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use lieplan::{Phase, Scan, ScanConfig, ScanTick, WriteOptions};

mod common;
use common::{scratch, Scratch};

/// The five arcs, `section,x,y,z`: section i at x = 10i, φ from −40° + 4i° to 40° + 4i° every
/// 0.5° (φ = 0 at +z, towards +y).
fn arcs_csv() -> String {
    let mut text = String::from("section,x,y,z\n");
    for i in 0..5 {
        let x = 10.0 * f64::from(i);
        for j in 0..=160 {
            let phi = (-40.0 + 4.0 * f64::from(i) + 0.5 * f64::from(j)).to_radians();
            text.push_str(&format!(
                "{i},{x},{},{}\n",
                30.0 * phi.sin(),
                30.0 * phi.cos()
            ));
        }
    }
    text
}

const PERIOD_S: f64 = 0.001;

/// The scan of every test, with generous limits; tests replace lines of it.
const BASE: &str = r#"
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

[track]
direction = [1.0, 0.0, 0.0]
limits_mm = [-100.0, 100.0]
max_velocity_mm_s = 100.0
max_acceleration_mm_s2 = 500.0
reference_mm = [0.0, 0.0, 0.0]

[rotary]
point_mm = [0.0, 0.0, 0.0]
direction = [1.0, 0.0, 0.0]
limits_deg = [-90.0, 90.0]
max_velocity_deg_s = 30.0
max_acceleration_deg_s2 = 90.0
face_direction = [0.0, 0.0, 1.0]
"#;

/// The robot of examples/blade-scan (IRB 2400/10 on the floor, facing the part).
const ROBOT: &str = r#"
[robot]
model = "irb2400_10"
base = { position_mm = [0.0, -1000.0, -800.0], euler_xyz_deg = [0.0, 0.0, 90.0] }
tool = { position_mm = [0.0, 0.0, 200.0], euler_xyz_deg = [0.0, 0.0, 180.0] }
initial_joints_deg = [-1.0, 3.0, 23.0, 5.0, 45.0, -5.0]
"#;

/// `BASE` with each `(from, to)` replaced; every `from` must occur.
fn config(edits: &[(&str, &str)]) -> String {
    let mut text = BASE.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{from:?} is not in the base config");
        text = text.replace(from, to);
    }
    text
}

/// Writes `points.csv` and `scan.toml` into a fresh folder; returns the config's path.
fn case(name: &str, text: &str) -> PathBuf {
    let dir = scratch(name, Scratch::Empty);
    fs::write(dir.join("points.csv"), arcs_csv()).unwrap();
    let path = dir.join("scan.toml");
    fs::write(&path, text).unwrap();
    path
}

fn plan(name: &str, text: &str) -> Result<Scan, lieplan::ScanError> {
    let path = case(name, text);
    Scan::new(&ScanConfig::parse(text, &path)?)
}

/// What the ticks say about one axis.
#[derive(Debug, Default, Clone, Copy)]
struct AxisFromTicks {
    min: f64,
    max: f64,
    /// max |x_k − x_{k−1}|/T, from the positions.
    speed: f64,
    /// max |v_k − v_{k−1}|/T, from the speeds the ticks carry (v_0 = 0).
    acceleration: f64,
}

/// Track (mm) and rotary (deg) from the ticks, and every tick kept for later looks.
fn measure(scan: &Scan) -> (AxisFromTicks, AxisFromTicks, Vec<ScanTick>) {
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    assert_eq!(ticks.len(), scan.len(), "the iteration stopped early");
    let axis = |pos: &dyn Fn(&ScanTick) -> f64, vel: &dyn Fn(&ScanTick) -> f64| {
        let mut a = AxisFromTicks {
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            ..AxisFromTicks::default()
        };
        for (k, t) in ticks.iter().enumerate() {
            a.min = a.min.min(pos(t));
            a.max = a.max.max(pos(t));
            if k > 0 {
                let p = &ticks[k - 1];
                a.speed = a.speed.max(((pos(t) - pos(p)) / PERIOD_S).abs());
                a.acceleration = a.acceleration.max(((vel(t) - vel(p)) / PERIOD_S).abs());
            } else {
                assert_eq!(vel(t), 0.0, "the axes start at rest");
            }
        }
        a
    };
    let track = axis(&|t| t.track_mm, &|t| t.track_mm_s);
    let rotary = axis(&|t| t.rotary_deg, &|t| t.rotary_deg_s);
    (track, rotary, ticks)
}

/// Each line's (track mm, rotary deg), from its scan ticks (they hold both still).
fn line_axes(ticks: &[ScanTick]) -> Vec<(f64, f64)> {
    let mut lines: BTreeMap<i64, (f64, f64)> = BTreeMap::new();
    for t in ticks.iter().filter(|t| t.phase == Phase::Scan) {
        let at = *lines.entry(t.section).or_insert((t.track_mm, t.rotary_deg));
        assert_eq!(
            at,
            (t.track_mm, t.rotary_deg),
            "the axes move during a line"
        );
    }
    lines.into_values().collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

/// ceil, refusing arguments so close to an integer that the planner's tolerant ceiling
/// (1e-9 relative) could round the other way: the closed forms below then need no guess.
fn ceil_clear(x: f64) -> f64 {
    assert!(
        (x - x.round()).abs() > 1e-6 * x.abs(),
        "{x} is too close to an integer for the closed form"
    );
    x.ceil()
}

/// The cruise speed of a transit paced by one axis's speed limit: the trapezoid over the
/// unit fraction with v = limit/Δ needs M = ceil(1/(vT)) = ceil(Δ/(limit·T)) ticks of
/// cruise-equivalent, so the axis moves at Δ/(M·T) (docs/scan.md; src/profile.rs).
fn paced_speed(delta: f64, limit: f64) -> f64 {
    delta / (ceil_clear(delta / (limit * PERIOD_S)) * PERIOD_S)
}

/// The acceleration of a transit paced by one axis's acceleration limit on a triangle
/// profile: tri = ceil(sqrt(1/(aT²))) with a = limit/Δ, a' = 1/(tri²T²) of the unit
/// fraction, so the axis accelerates at Δ/(tri²T²).
fn paced_acceleration(delta: f64, limit: f64) -> f64 {
    let tri = ceil_clear((delta / (limit * PERIOD_S * PERIOD_S)).sqrt());
    delta / (tri * tri * PERIOD_S * PERIOD_S)
}

#[test]
fn each_axis_rate_binds_just_within_its_limit() {
    // Each config makes one axis's limit the tightest for every transit (track: D = 10 mm
    // against the tool's ~10 mm at 100 mm/s and the rotary's 4° at 30°/s; rotary: 4° against
    // the track's 10 mm at 100 mm/s), at a value that quantises a little below the limit.
    type ClosedForm = fn(f64, f64) -> f64;
    #[allow(clippy::type_complexity)]
    let cases: [(&str, Vec<(&str, &str)>, &str, f64, ClosedForm); 4] = [
        (
            "track-speed",
            vec![(
                "max_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 500.0",
                "max_velocity_mm_s = 4.99\nmax_acceleration_mm_s2 = 500.0",
            )],
            "track_velocity_mm_s",
            4.99,
            paced_speed,
        ),
        (
            "track-acceleration",
            vec![(
                "max_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 500.0",
                "max_velocity_mm_s = 1000.0\nmax_acceleration_mm_s2 = 9.9",
            )],
            "track_acceleration_mm_s2",
            9.9,
            paced_acceleration,
        ),
        (
            "rotary-speed",
            vec![("max_velocity_deg_s = 30.0", "max_velocity_deg_s = 1.99")],
            "rotary_velocity_deg_s",
            1.99,
            paced_speed,
        ),
        (
            "rotary-acceleration",
            vec![(
                "max_velocity_deg_s = 30.0\nmax_acceleration_deg_s2 = 90.0",
                "max_velocity_deg_s = 1000.0\nmax_acceleration_deg_s2 = 7.9",
            )],
            "rotary_acceleration_deg_s2",
            7.9,
            paced_acceleration,
        ),
    ];
    for (name, edits, key, limit, closed_form) in cases {
        let scan = plan(name, &config(&edits)).unwrap();
        let (track, rotary, ticks) = measure(&scan);
        let (axis, from_ticks) = match key {
            "track_velocity_mm_s" => (0, track.speed),
            "track_acceleration_mm_s2" => (0, track.acceleration),
            "rotary_velocity_deg_s" => (1, rotary.speed),
            _ => (1, rotary.acceleration),
        };
        // the closed form, transit by transit, over the moves the ticks show between lines
        let lines = line_axes(&ticks);
        assert_eq!(lines.len(), 5);
        let expected = lines
            .windows(2)
            .map(|w| {
                let delta = if axis == 0 {
                    w[1].0 - w[0].0
                } else {
                    w[1].1 - w[0].1
                };
                closed_form(delta.abs(), limit)
            })
            .fold(0.0, f64::max);

        let json = serde_json::to_value(&scan.summary().checks).unwrap();
        let check = &json[key];
        let (max, ratio) = (
            check["max"].as_f64().unwrap(),
            check["ratio"].as_f64().unwrap(),
        );
        // The summary's maximum is the ticks' own. Track: the same subtractions of the same
        // values, to round-off (1e-12). Rotary: the summary differences radians and converts,
        // the ticks carry degrees; the positions are ~10° and move ~0.002° a tick, so their
        // differences lose ~4 digits of the 16 (1e-12), the speeds' differences fewer: 1e-9
        // bounds both with room.
        let rel = if axis == 0 { 1e-12 } else { 1e-9 };
        assert!(
            close(max, from_ticks, rel),
            "{name}: summary {max}, ticks {from_ticks}"
        );
        // The closed form of the quantised trapezoid, to the round-off of the lerped axis
        // positions differenced once or twice (~1e-12 of the speed, ~1e-9 of the acceleration
        // at T = 1 ms).
        assert!(
            close(max, expected, 1e-8),
            "{name}: summary {max}, closed form {expected}"
        );
        assert!(close(ratio, max / limit, 1e-15), "{name}: ratio {ratio}");
        assert!(
            (0.99..=1.0).contains(&ratio),
            "{name}: not close to the limit: {ratio}"
        );
        assert_eq!(check["within"], true, "{name}");
        assert_eq!(json["all_within"], true, "{name}: {json}");
    }
}

#[test]
fn positions_at_their_limits_are_within_and_beyond_them_refused() {
    let wide = plan("wide", BASE).unwrap();
    let (track, rotary, ticks) = measure(&wide);
    // the closed form of the placement: track = centroid x − reference x = 10i
    let lines = line_axes(&ticks);
    for (i, (d, _)) in lines.iter().enumerate() {
        assert_eq!(*d, 10.0 * i as f64, "line {i}");
    }

    // limits exactly at the extremes the ticks reach: within
    let exact = config(&[(
        "limits_mm = [-100.0, 100.0]",
        &format!("limits_mm = [{:?}, {:?}]", track.min, track.max),
    )]);
    let scan = plan("track-exact", &exact).unwrap();
    let c = scan.summary().checks.track_position_mm.unwrap();
    assert_eq!((c.min, c.max), (track.min, track.max));
    assert!(c.within && scan.summary().checks.all_within);

    // a micrometre short of the farthest line: refused, naming that line and where it needs
    // the track
    let far = lines
        .iter()
        .position(|(d, _)| *d == track.max)
        .expect("a line at the largest track position");
    let hi = track.max - 1e-3;
    let short = config(&[(
        "limits_mm = [-100.0, 100.0]",
        &format!("limits_mm = [{:?}, {hi:?}]", track.min),
    )]);
    let err = plan("track-short", &short).unwrap_err().to_string();
    assert_eq!(
        err,
        format!(
            "track.limits_mm: line {far} (section {far}) needs the track at {:.3} mm, outside [{}, {hi}] mm",
            track.max, track.min
        )
    );

    // the rotary's range, as reached, is within (no clamp at ±90°)
    let r = wide.summary().checks.rotary_position_deg.unwrap();
    assert_eq!((r.min, r.max), (rotary.min, rotary.max));
    assert!(r.within);
}

#[test]
fn a_rotary_limit_short_of_the_facing_angle_clamps_and_names_the_line() {
    let wide = plan("rotary-wide", BASE).unwrap();
    let (_, _, ticks) = measure(&wide);
    let facing: Vec<f64> = line_axes(&ticks).iter().map(|a| a.1).collect();
    // the facing angles step by 4° a line (the arcs are turned 4° apart), 0 … 16°
    for (i, r) in facing.iter().enumerate() {
        assert!((r - 4.0 * i as f64).abs() < 1e-6, "line {i}: {r}°");
    }
    let (lo, hi) = (-1.0, 10.0);
    let clamped_lines: Vec<usize> = (0..facing.len())
        .filter(|&i| facing[i] < lo || facing[i] > hi)
        .collect();
    assert_eq!(clamped_lines, [3, 4]);

    let text = config(&[("limits_deg = [-90.0, 90.0]", "limits_deg = [-1.0, 10.0]")]);
    let scan = plan("rotary-clamped", &text).unwrap();
    let warnings: Vec<&String> = scan
        .summary()
        .warnings
        .iter()
        .filter(|w| w.contains("rotary.limits_deg"))
        .collect();
    let expected: Vec<String> = clamped_lines
        .iter()
        .map(|i| format!("line {i} (section {i}): the rotary angle that faces its mean normal is beyond rotary.limits_deg; clamped to {hi:.3} deg"))
        .collect();
    assert_eq!(warnings, expected.iter().collect::<Vec<_>>());

    // the clamped lines sit at the limit (clamped in rad, written in deg: 1e-12 relative),
    // the others where they faced before
    let (_, rotary, ticks) = measure(&scan);
    let now: Vec<f64> = line_axes(&ticks).iter().map(|a| a.1).collect();
    for (i, (r, before)) in now.iter().zip(&facing).enumerate() {
        if clamped_lines.contains(&i) {
            assert!(close(*r, hi, 1e-12), "line {i}: {r}°");
        } else {
            assert!(
                close(*r, *before, 1e-12),
                "line {i}: {r}° against {before}°"
            );
        }
    }
    let c = scan.summary().checks.rotary_position_deg.unwrap();
    assert_eq!((c.min, c.max), (rotary.min, rotary.max));
    assert!(close(c.max, hi, 1e-12) && c.within, "{c:?}");
}

// ---- a check beyond its limit --------------------------------------------------------------

/// The report's row named `name` in the Limits table: its cells' text.
fn report_row(page: &str, name: &str) -> Option<Vec<String>> {
    let start = page.find(&format!("<tr><td>{name}</td>"))?;
    let row = &page[start..start + page[start..].find("</tr>")?];
    Some(
        row.split("<td")
            .skip(1)
            .map(|cell| {
                let text = &cell[cell.find('>').unwrap() + 1..];
                text.trim_end_matches("</td>").to_string()
            })
            .collect(),
    )
}

fn run_cli(config: &Path, out: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .arg("scan")
        .arg(config)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// A track far from its zero, differenced at a short period: the track sits ~1 km out
/// (reference 10⁶ mm away, position ulp ~1.2e-10 mm) and T = 0.1 ms, the track paces every
/// transit at exactly its limit (D/(vT) = 10/(5·1e-4) = 20000 ticks, an integer), and the
/// position differences' round-off, ~1e-10 mm / 1e-4 s ≈ 1e-6 mm/s, is far beyond the 2e-9
/// relative slack: the check allows the measurement's own round-off (4ε·|x|/T) and says
/// within. This used to fail the scan (found by this test's first version).
///
/// No input reaches `all_within = false` any more (every transit is planned within the
/// tightest of its axes' limits, lines are slowed or refused, positions clamped or refused),
/// so the EXCEEDED rendering is checked on this scan's real summary with one check made to
/// exceed: the page and the printed summary show it on its row with its numbers.
#[test]
fn a_speed_at_its_limit_far_from_zero_is_within_and_an_exceeded_one_is_shown() {
    let text = config(&[
        ("period_s = 0.001", "period_s = 0.0001"),
        ("limits_mm = [-100.0, 100.0]", "limits_mm = [-2000000.0, 2000000.0]"),
        (
            "max_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 500.0\nreference_mm = [0.0, 0.0, 0.0]",
            "max_velocity_mm_s = 5.0\nmax_acceleration_mm_s2 = 1000.0\nreference_mm = [-1000000.0, 0.0, 0.0]",
        ),
    ]);
    let path = case("speed-exceeded", &text);
    let out = path.parent().unwrap().join("out");
    let run = run_cli(&path, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );

    // the ticks measure a speed above the limit by round-off only, and the check says within
    let scan = Scan::new(&ScanConfig::parse(&text, &path).unwrap()).unwrap();
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let speed = ticks
        .windows(2)
        .map(|w| ((w[1].track_mm - w[0].track_mm) / 1e-4).abs())
        .fold(0.0, f64::max);
    assert!(speed > 5.0 * (1.0 + 2e-9), "not beyond: {speed}");
    assert!(
        speed < 5.0 * (1.0 + 1e-6),
        "beyond by more than round-off: {speed}"
    );
    let summary: serde_json::Value =
        serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    let c = &summary["checks"]["track_velocity_mm_s"];
    assert!(close(c["max"].as_f64().unwrap(), speed, 1e-12));
    assert_eq!(c["within"], true);
    assert_eq!(summary["checks"]["all_within"], true);

    // a check that exceeds: the row says EXCEEDED with the summary's numbers as the page
    // rounds them, and so does the printed summary
    let mut exceeded = scan.summary().clone();
    let check = exceeded.checks.track_velocity_mm_s.as_mut().unwrap();
    check.max = 5.05;
    check.ratio = Some(1.01);
    check.within = false;
    exceeded.checks.all_within = false;
    let page = lieplan::testing::report::scan_page::page(&exceeded, "exceeded");
    let row = report_row(&page, "track speed").expect("a track speed row");
    assert_eq!(
        row,
        [
            "track speed".to_string(),
            "5.0500 mm/s".to_string(),
            "5.0000 mm/s".to_string(),
            "101.0 %".to_string(),
            "EXCEEDED".to_string()
        ]
    );
    assert!(page.contains("<td class=bad>EXCEEDED</td>"));
    assert_eq!(
        page.matches("EXCEEDED").count(),
        2,
        "the table row and the summary text"
    );
    let line = "track speed: max 5.0500 mm/s of 5 (101.0%)  EXCEEDED";
    assert!(page.contains(line), "the summary text in the page");
    assert!(exceeded.to_string().contains(line), "the printed summary");
}

/// The acceleration case of the same round-off, at a realistic scale: the track ~1 m from its
/// zero, T = 1 ms, each transit a triangle exactly at 10 mm/s² (tri = sqrt(D/(A·T²)) =
/// sqrt(10/(10·1e-6)) = 1000 ticks). The second differences of positions ~1000 mm (ulp
/// 1.1e-13 mm) over T² = 1e-6 s² carry ~4e-7 mm/s² of round-off, 4e-8 of the limit: twenty
/// times the check's slack.
fn acceleration_at_the_limit() -> String {
    config(&[
        ("limits_mm = [-100.0, 100.0]", "limits_mm = [0.0, 2000.0]"),
        (
            "max_velocity_mm_s = 100.0\nmax_acceleration_mm_s2 = 500.0\nreference_mm = [0.0, 0.0, 0.0]",
            "max_velocity_mm_s = 1000.0\nmax_acceleration_mm_s2 = 10.0\nreference_mm = [-1000.0, 0.0, 0.0]",
        ),
    ])
}

#[test]
fn an_acceleration_check_agrees_with_the_ticks_and_allows_their_round_off() {
    let text = acceleration_at_the_limit();
    let scan = plan("acceleration-exceeded", &text).unwrap();
    let (track, _, ticks) = measure(&scan);
    let c = scan.summary().checks.track_acceleration_mm_s2.unwrap();
    assert!(
        close(c.max, track.acceleration, 1e-12),
        "{c:?} against {track:?}"
    );
    // what was planned is at the limit, not beyond it: the closed form of the triangle
    let planned = line_axes(&ticks)
        .windows(2)
        .map(|w| {
            let d = (w[1].0 - w[0].0).abs();
            let tri = (d / (10.0 * PERIOD_S * PERIOD_S)).sqrt().round();
            d / (tri * tri * PERIOD_S * PERIOD_S)
        })
        .fold(0.0, f64::max);
    assert!(close(planned, 10.0, 1e-12), "planned {planned}");
    // the measurement differs from it by round-off only (4e-7 mm/s² estimated above; 1e-7
    // relative bounds it), beyond the 2e-9 relative slack but within the round-off allowed
    // (16ε·|x|/T² = 16 · 2.2e-16 · ~1000 mm / 1e-6 s² ≈ 3.6e-3 mm/s²)
    assert!(close(c.max, planned, 1e-7), "{} against {planned}", c.max);
    assert!(
        c.max > 10.0 * (1.0 + 2e-9),
        "the round-off this case is about"
    );
    assert!(c.within, "{c:?}");
    assert!(scan.summary().checks.all_within);
}

/// The scan's report.html and printed summary have a row for `track_acceleration_mm_s2` and
/// `rotary_acceleration_deg_s2` (found missing by this test's first version).
#[test]
fn an_acceleration_beyond_its_limit_is_reported_exceeded_on_its_row() {
    let scan = plan("acceleration-row", &acceleration_at_the_limit()).unwrap();
    let out = scratch("acceleration-row-out", Scratch::Empty);
    scan.write(&out, &WriteOptions::default()).unwrap();
    let page = fs::read_to_string(out.join("report.html")).unwrap();
    let row = report_row(&page, "track acceleration").expect("a track acceleration row");
    let within = scan
        .summary()
        .checks
        .track_acceleration_mm_s2
        .unwrap()
        .within;
    let verdict = if within { "within" } else { "EXCEEDED" };
    assert_eq!(row.last().map(String::as_str), Some(verdict));
}

/// A transit planned exactly at the track's acceleration limit (a' = A, the quantised
/// triangle's own guarantee) is within: the check allows the round-off of second differences
/// of positions far from zero (it did not, when this test was written).
#[test]
fn a_transit_planned_at_the_acceleration_limit_is_within() {
    let scan = plan("acceleration-within", &acceleration_at_the_limit()).unwrap();
    assert!(scan.summary().checks.all_within);
}

// ---- the robot -----------------------------------------------------------------------------

/// The joints' largest speed per joint over the ticks, deg/s, and the ticks.
fn joint_speeds(scan: &Scan) -> ([f64; 6], Vec<ScanTick>) {
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let mut max = [0.0f64; 6];
    for w in ticks.windows(2) {
        let (a, b) = (w[0].joints_rad.unwrap(), w[1].joints_rad.unwrap());
        for j in 0..6 {
            max[j] = max[j].max(((b[j] - a[j]) / PERIOD_S).to_degrees().abs());
        }
    }
    (max, ticks)
}

/// A scan followed by the robot, every joint speed limit `fraction` of the largest speed that
/// joint reaches (at least 1 deg/s), and the permissive scan's ticks.
fn too_slow_robot(fraction: f64) -> (String, [f64; 6], Vec<ScanTick>) {
    let permissive = format!("{BASE}{ROBOT}");
    let scan = plan("robot-permissive", &permissive).unwrap();
    let (max, ticks) = joint_speeds(&scan);
    let limits = max.map(|m| (m * fraction).max(1.0));
    let text = format!(
        "{permissive}max_joint_velocity_deg_s = [{}]\n",
        limits.map(|l| format!("{l:?}")).join(", ")
    );
    (text, limits, ticks)
}

#[test]
fn a_joint_speed_limit_too_low_refuses_the_scan_naming_tick_joint_and_excess() {
    let (text, limits, ticks) = too_slow_robot(0.6);
    // the first violation, from the permissive scan's joints (the limits change the verdict,
    // not the ticks: a scan has no auto_slow): tick order, then joint order
    let limits_rad = limits.map(f64::to_radians);
    let mut first = None;
    let mut worst = 0.0f64;
    for (k, w) in ticks.windows(2).enumerate() {
        let (a, b) = (w[0].joints_rad.unwrap(), w[1].joints_rad.unwrap());
        for j in 0..6 {
            let qd = (b[j] - a[j]) / PERIOD_S;
            worst = worst.max(qd.abs() / limits_rad[j]);
            if qd.abs() > limits_rad[j] && first.is_none() {
                first = Some((k + 1, j + 1, qd));
            }
        }
    }
    let (tick, joint, qd) = first.expect("a joint over its limit");
    let expected = format!(
        "joint {joint} exceeds its velocity limit first at tick {tick} (t = {:.3} s): {:.4} deg/s against {:.4} deg/s, over by {:.4} deg/s; scaling motion and transition speeds by {:.6} (accelerations by {:.6}) keeps every joint within its limits",
        tick as f64 * PERIOD_S,
        qd.to_degrees(),
        limits_rad[joint - 1].to_degrees(),
        (qd.abs() - limits_rad[joint - 1]).to_degrees(),
        1.0 / worst,
        1.0 / worst / worst,
    );
    let err = plan("robot-refused", &text).unwrap_err();
    assert_eq!(err.to_string(), expected);

    // the command line: exit 1, that one line on stderr, no folder
    let path = case("robot-refused-cli", &text);
    let out = path.parent().unwrap().join("out");
    let run = run_cli(&path, &out);
    assert_eq!(run.status.code(), Some(1));
    // the command line names the config and the key at fault before the message
    assert_eq!(
        String::from_utf8(run.stderr).unwrap(),
        format!(
            "error: {}: robot.max_joint_velocity_deg_s[{}]: {expected}\n",
            path.display(),
            joint - 1
        )
    );
    assert!(!out.join("scan.csv").exists());
}

/// Every file under `dir`, by relative path, with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let rel = path.strip_prefix(dir).unwrap().to_path_buf();
                files.insert(rel, fs::read(&path).unwrap());
            }
        }
    }
    files
}

#[test]
fn a_refused_scan_leaves_an_earlier_scans_folder_byte_identical() {
    let good = case("folder-good", &format!("{BASE}{ROBOT}"));
    let dir = good.parent().unwrap().join("out");
    let run = run_cli(&good, &dir);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let before = snapshot(&dir);
    for name in [
        "scan.csv",
        "summary.json",
        "report.html",
        "figures/raster.svg",
    ] {
        assert!(
            before.contains_key(Path::new(name)),
            "{name} missing: {before:?}"
        );
    }

    let (text, _, _) = too_slow_robot(0.6);
    let refused = case("folder-refused", &text);
    let run = run_cli(&refused, &dir);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8(run.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("exceeds its velocity limit"), "{stderr}");
    let after = snapshot(&dir);
    assert_eq!(
        before.keys().collect::<Vec<_>>(),
        after.keys().collect::<Vec<_>>(),
        "files added or removed"
    );
    for (name, bytes) in &before {
        assert!(after[name] == *bytes, "{} changed", name.display());
    }
}

/// `robot.auto_slow = true` in a scan (slowing only where needed): joint speed limits that the permissive
/// scan's lines break (80 % of each joint's largest speed on a line) but its transitions keep
/// (5 % above their largest) are met by slowing the lines, locally (the default) or each as a
/// whole; every joint speed, taken from the ticks' joints, is then within its limit, and the
/// local scan is no slower than the whole-line one.
#[test]
fn auto_slow_slows_the_lines_that_break_a_joint_speed_limit() {
    let permissive = format!("{BASE}{ROBOT}");
    let scan = plan("robot-auto-permissive", &permissive).unwrap();
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let (mut line_max, mut leg_max) = ([0.0f64; 6], [0.0f64; 6]);
    for w in ticks.windows(2) {
        let (a, b) = (w[0].joints_rad.unwrap(), w[1].joints_rad.unwrap());
        for j in 0..6 {
            let qd = ((b[j] - a[j]) / PERIOD_S).to_degrees().abs();
            if w[1].phase == Phase::Scan && w[0].phase == Phase::Scan {
                line_max[j] = line_max[j].max(qd);
            } else {
                leg_max[j] = leg_max[j].max(qd);
            }
        }
    }
    let limits: [f64; 6] =
        std::array::from_fn(|j| (0.8 * line_max[j]).max(1.05 * leg_max[j]).max(1.0));
    assert!(
        (0..6).any(|j| line_max[j] > limits[j]),
        "a joint whose lines are faster than its transitions: {line_max:?} {leg_max:?}"
    );
    let limited = format!(
        "{permissive}max_joint_velocity_deg_s = [{}]\n",
        limits.map(|l| format!("{l:?}")).join(", ")
    );
    // without auto_slow: refused
    assert!(plan("robot-auto-refused", &limited).is_err());
    let mut durations = Vec::new();
    for slowdown in ["local", "whole-line"] {
        let text = format!("{limited}auto_slow = true\n").replace(
            "max_angular_velocity_deg_s = 60.0",
            &format!("max_angular_velocity_deg_s = 60.0\nslowdown = \"{slowdown}\""),
        );
        let scan = plan(&format!("robot-auto-{slowdown}"), &text)
            .unwrap_or_else(|e| panic!("{slowdown}: {e}"));
        let (max, ticks) = joint_speeds(&scan);
        for j in 0..6 {
            // 1e-9: the follower's differences are the same subtraction
            assert!(
                max[j] <= limits[j] * (1.0 + 1e-9),
                "{slowdown}: joint {} at {} deg/s, limit {}",
                j + 1,
                max[j],
                limits[j]
            );
        }
        let warned = scan
            .summary()
            .warnings
            .iter()
            .any(|w| w.starts_with("auto_slow:") && w.contains(slowdown));
        assert!(warned, "{slowdown}: {:?}", scan.summary().warnings);
        durations.push(ticks.len());
    }
    assert!(
        durations[0] <= durations[1],
        "local {} ticks, whole-line {}",
        durations[0],
        durations[1]
    );
    eprintln!("ticks: local {}, whole-line {}", durations[0], durations[1]);
}
