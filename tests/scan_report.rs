//! The scan report's figures (docs/report.md): the time plots of `examples/blade-scan` hold their
//! limit lines at the config's values, their drawn peaks are the summary's checks, the phases
//! are shaded, no series is drawn at whole pixels only and no axis repeats a tick label; the
//! raster is in part coordinates, each line drawn from its first to its last tick; the
//! recorder behind the plots keeps the summary's maxima exactly, in bounded memory.
//!
//! Reading values off an SVG. plotters writes tick labels and rectangles at whole pixels,
//! each floored or ceiled towards the axis' start (plotters' `Ranged::map`), so a label sits
//! within 1 px of its value's exact place on one side; the curves (`plot.rs`) are at 0.05 px.
//! A value read off a curve through the least-squares line of an axis' labels is therefore
//! within 1.05 px of the true one: the tolerance below, times the axis' units per pixel.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::xml::{parse_xml, points, El};
use common::{scratch, Scratch};
use lieplan::testing::report::scan_plots::{phase_colour_hex, SCAN_PLOT_FILES};
use lieplan::testing::report::scan_recorder::{ScanRecorder, ScanSeries, MAX_BANDS};
use lieplan::Scan;
use lieplan::{Phase, ScanConfig, ScanTick};

/// Pixels a value read off a figure may be from its true place (module docs).
const PX_TOL: f64 = 1.05;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The blade scan of the examples, planned and written (report included) into a folder of
/// its own.
fn blade(name: &str) -> (Scan, PathBuf) {
    let config = ScanConfig::read(root().join("examples/blade-scan/blade-scan.toml")).unwrap();
    let scan = Scan::new(&config).unwrap();
    let dir = scratch(name, Scratch::Absent);
    scan.write(&dir, &lieplan::WriteOptions::default()).unwrap();
    (scan, dir)
}

fn read_svg(dir: &Path, file: &str) -> Vec<El> {
    let text = fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    parse_xml(&text).unwrap_or_else(|e| panic!("{file} is not well-formed: {e}"))
}

fn num(el: &El, key: &str) -> f64 {
    el.attr(key)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

/// A chart of a figure as drawn: its plotting area, its curves (sub-pixel polylines), its
/// tick labels (pixel, value) on each axis, and its dashed limit lines' pixel rows.
#[derive(Debug, Default)]
struct Chart {
    x: f64,
    y: f64,
    w: f64,
    h: f64,
    curves: Vec<Vec<(f64, f64)>>,
    x_ticks: Vec<(f64, String)>,
    y_ticks: Vec<(f64, String)>,
    limit_rows: Vec<f64>,
}

impl Chart {
    fn holds_row(&self, y: f64) -> bool {
        y >= self.y - 1.0 && y <= self.y + self.h + 1.0
    }

    /// value = a + b·pixel, the least-squares line through an axis' labels; `None` with
    /// fewer than two.
    fn fit(ticks: &[(f64, String)]) -> Option<(f64, f64)> {
        let pts: Vec<(f64, f64)> = ticks
            .iter()
            .filter_map(|(p, t)| t.parse::<f64>().ok().map(|v| (*p, v)))
            .collect();
        if pts.len() < 2 {
            return None;
        }
        let n = pts.len() as f64;
        let (mx, my) = (
            pts.iter().map(|p| p.0).sum::<f64>() / n,
            pts.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let b = sxy / sxx;
        Some((my - b * mx, b))
    }

    fn y_map(&self) -> (f64, f64) {
        Chart::fit(&self.y_ticks).expect("y tick labels")
    }

    fn x_map(&self) -> (f64, f64) {
        Chart::fit(&self.x_ticks).expect("x tick labels")
    }

    /// The largest and smallest value the curves reach, read off the y axis, and the
    /// tolerance of reading them (mm/s, deg, … per [`PX_TOL`] px).
    fn y_extremes(&self) -> (f64, f64, f64) {
        let (a, b) = self.y_map();
        let ys = self.curves.iter().flatten().map(|p| p.1);
        let (top, bottom) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(t, bo), y| {
            (t.min(y), bo.max(y))
        });
        (a + b * top, a + b * bottom, PX_TOL * b.abs())
    }

    /// The dashed limit lines' values, read off the y axis.
    fn limits(&self) -> Vec<f64> {
        let (a, b) = self.y_map();
        self.limit_rows.iter().map(|y| a + b * y).collect()
    }
}

/// Every chart of an SVG drawn by `plot.rs`, in panel order.
fn charts(els: &[El]) -> Vec<Chart> {
    let mut out: Vec<Chart> = Vec::new();
    let mut in_clip = false;
    for e in els {
        match e.name.as_str() {
            "clipPath" if e.attr("id").is_some_and(|i| i.starts_with("lieplan-clip-")) => {
                in_clip = true;
            }
            "rect" if in_clip => {
                out.push(Chart {
                    x: num(e, "x"),
                    y: num(e, "y"),
                    w: num(e, "width"),
                    h: num(e, "height"),
                    ..Chart::default()
                });
                in_clip = false;
            }
            "polyline" if e.attr("stroke-linejoin") == Some("round") => {
                if let Some(c) = out.last_mut() {
                    c.curves.push(points(e));
                }
            }
            _ => {}
        }
    }
    let red = lieplan::testing::report::limit_colour_hex();
    for e in els {
        let text = e.text.trim();
        if e.name == "text" && !text.is_empty() && text.parse::<f64>().is_ok() {
            let (x, y) = (num(e, "x"), num(e, "y"));
            for c in out.iter_mut() {
                if x < c.x && x > c.x - 90.0 && c.holds_row(y) {
                    c.y_ticks.push((y, text.to_string()));
                } else if x >= c.x - 1.0
                    && x <= c.x + c.w + 1.0
                    && y > c.y + c.h
                    && y < c.y + c.h + 30.0
                {
                    c.x_ticks.push((x, text.to_string()));
                }
            }
        }
        // a dash of a horizontal limit line: two points on one pixel row, red, width 1
        if e.name == "polyline"
            && e.attr("stroke") == Some(red.as_str())
            && e.attr("stroke-width") == Some("1")
        {
            let p = points(e);
            if p.len() == 2 && p[0].1 == p[1].1 {
                if let Some(c) = out.iter_mut().find(|c| {
                    c.holds_row(p[0].1) && p[0].0 >= c.x - 1.0 && p[0].0 <= c.x + c.w + 1.0
                }) {
                    if !c.limit_rows.contains(&p[0].1) {
                        c.limit_rows.push(p[0].1);
                    }
                }
            }
        }
    }
    out
}

fn texts(els: &[El]) -> Vec<String> {
    common::xml::texts(els)
}

fn assert_near(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: drawn {got}, expected {want} (± {tol})"
    );
}

/// Each limit drawn is one of `want` and each of `want` is drawn, within the reading's
/// tolerance.
fn assert_limits(what: &str, chart: &Chart, want: &[f64]) {
    let got = chart.limits();
    let (_, b) = chart.y_map();
    let tol = PX_TOL * b.abs();
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: limit lines {got:?}, want {want:?}"
    );
    for w in want {
        assert!(
            got.iter().any(|g| (g - w).abs() <= tol),
            "{what}: no limit line at {w} (drawn {got:?}, ± {tol})"
        );
    }
}

/// The time plots exist, are linked from the page with their captions, and the page says a
/// value without a limit is reported, not "within" anything.
#[test]
fn the_time_plots_are_written_and_shown() {
    let (scan, dir) = blade("written");
    let page = fs::read_to_string(dir.join("report.html")).unwrap();
    for file in SCAN_PLOT_FILES {
        assert!(dir.join(file).is_file(), "{file} not written");
        assert!(
            page.contains(&format!("<img src=\"{file}\"")),
            "{file} not shown"
        );
        let els = read_svg(&dir, file);
        assert_eq!(els[0].name, "svg");
        let n = charts(&els).len();
        assert_eq!(
            n,
            match file {
                "figures/scan-joints.svg" => 12,
                _ => 4,
            },
            "{file}: panels"
        );
    }
    assert!(page.contains("<h2>Over time</h2>"));
    // a review found "tool speed relative to the base has no limit but says within"
    let row = page
        .lines()
        .find(|l| l.contains("<td>tool speed relative to the base</td>"))
        .expect("the tool speed row");
    assert!(
        row.contains("no limit (reported)") && !row.contains("within"),
        "{row}"
    );
    assert!(scan.summary().checks.tool_speed_base_mm_s.limit.is_none());
    fs::remove_dir_all(&dir).unwrap();
}

/// Every limit line is drawn at the config's value (blade-scan.toml), labelled with it.
#[test]
fn limit_lines_sit_at_the_configs_values() {
    let (scan, dir) = blade("limits");
    let s = scan.setup();
    let speeds = read_svg(&dir, SCAN_PLOT_FILES[0]);
    let c = charts(&speeds);
    // the config's values, written out: they are what a user set
    assert_eq!(
        (
            s.limits.max_velocity_mm_s,
            s.transit_limits.max_velocity_mm_s
        ),
        (100.0, 200.0)
    );
    assert_eq!(s.max_angular_velocity_deg_s, 60.0);
    assert_limits("probe speed", &c[0], &[100.0, 200.0]);
    assert_limits("tool speed relative to the base", &c[1], &[]);
    assert_limits("angular speed (part)", &c[2], &[60.0]);
    assert_limits("angular speed (base)", &c[3], &[60.0]);
    let t = texts(&speeds);
    for label in [
        "limit on lines 100 mm/s",
        "limit between lines 200 mm/s",
        "limit 60 deg/s",
    ] {
        assert!(t.iter().any(|x| x == label), "{label} not in {t:?}");
    }
    assert!(t.iter().any(|x| x.contains("no limit, reported")), "{t:?}");

    let axes = read_svg(&dir, SCAN_PLOT_FILES[1]);
    let c = charts(&axes);
    let (track, rotary) = (s.track.as_ref().unwrap(), s.rotary.as_ref().unwrap());
    assert_eq!(track.limits_mm, [-100.0, 1000.0]);
    assert_eq!(track.max_velocity_mm_s, 250.0);
    assert_eq!(rotary.limits_deg, [-90.0, 90.0]);
    assert_eq!(rotary.max_velocity_deg_s, 30.0);
    assert_limits("track", &c[0], &[-100.0, 1000.0]);
    assert_limits("track speed", &c[1], &[-250.0, 250.0]);
    assert_limits("rotary", &c[2], &[-90.0, 90.0]);
    assert_limits("rotary speed", &c[3], &[-30.0, 30.0]);

    let joints = read_svg(&dir, SCAN_PLOT_FILES[2]);
    let c = charts(&joints);
    let robot = scan.summary().robot.as_ref().unwrap();
    for j in 0..6 {
        let [lo, hi] = robot.robot.joint_limits_deg[j];
        let v = robot.robot.max_joint_velocity_deg_s[j];
        assert_limits(&format!("q{}", j + 1), &c[2 * j], &[lo, hi]);
        assert_limits(&format!("q̇{}", j + 1), &c[2 * j + 1], &[-v, v]);
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// The highest point of each curve is the summary's check: the envelope keeps every bin's
/// extremes, so nothing is lost to the downsampling and only the SVG's pixels round it.
#[test]
fn the_drawn_peaks_are_the_summarys_checks() {
    let (scan, dir) = blade("peaks");
    let sum = scan.summary();
    let ch = &sum.checks;
    let c = charts(&read_svg(&dir, SCAN_PLOT_FILES[0]));
    let top = |c: &Chart| {
        let (hi, _, tol) = c.y_extremes();
        (hi, tol)
    };
    let (hi, tol) = top(&c[0]);
    let probe = ch
        .probe_speed_scan_mm_s
        .max
        .max(ch.probe_speed_transitions_mm_s.max);
    assert_near("probe speed", hi, probe, tol);
    let speed_texts = texts(&read_svg(&dir, SCAN_PLOT_FILES[0]));
    for (name, v) in [
        ("on lines", ch.probe_speed_scan_mm_s.max),
        ("between lines", ch.probe_speed_transitions_mm_s.max),
    ] {
        let label = format!("max {name} {} mm/s at", five_digits(v));
        assert!(
            speed_texts.iter().any(|t| t.starts_with(&label)),
            "{label} not in {speed_texts:?}"
        );
    }
    let (hi, tol) = top(&c[1]);
    assert_near("tool speed (base)", hi, ch.tool_speed_base_mm_s.max, tol);
    let (hi, tol) = top(&c[2]);
    assert_near(
        "angular speed (part)",
        hi,
        ch.angular_velocity_part_deg_s.max,
        tol,
    );
    let (hi, tol) = top(&c[3]);
    assert_near(
        "angular speed (base)",
        hi,
        ch.angular_velocity_base_deg_s.max,
        tol,
    );

    let c = charts(&read_svg(&dir, SCAN_PLOT_FILES[1]));
    let track = ch.track_position_mm.unwrap();
    let (hi, lo, tol) = c[0].y_extremes();
    assert_near("track max", hi, track.max, tol);
    assert_near("track min", lo, track.min, tol);
    let (hi, lo, tol) = c[1].y_extremes();
    assert_near(
        "track speed",
        hi.abs().max(lo.abs()),
        ch.track_velocity_mm_s.unwrap().max,
        tol,
    );
    let rotary = ch.rotary_position_deg.unwrap();
    let (hi, lo, tol) = c[2].y_extremes();
    assert_near("rotary max", hi, rotary.max, tol);
    assert_near("rotary min", lo, rotary.min, tol);
    let (hi, lo, tol) = c[3].y_extremes();
    assert_near(
        "rotary speed",
        hi.abs().max(lo.abs()),
        ch.rotary_velocity_deg_s.unwrap().max,
        tol,
    );

    // the joints: the fastest joint at the summary's ratio of its limit, the others below it
    let robot = sum.robot.as_ref().unwrap();
    let joint_els = read_svg(&dir, SCAN_PLOT_FILES[2]);
    let joint_texts = texts(&joint_els);
    let c = charts(&joint_els);
    let fastest = robot.checks.max_joint_speed_joint.unwrap() - 1;
    let ratio = robot.checks.max_joint_speed_ratio;
    for j in 0..6 {
        let (hi, lo, tol) = c[2 * j + 1].y_extremes();
        let drawn = hi.abs().max(lo.abs()) / robot.robot.max_joint_velocity_deg_s[j];
        let tol = tol / robot.robot.max_joint_velocity_deg_s[j];
        if j == fastest {
            assert_near("fastest joint's ratio", drawn, ratio, tol);
            // and its mark says the summary's value, to the 5 digits it prints
            let v = ratio * robot.robot.max_joint_velocity_deg_s[j];
            let label = format!("max |q̇{}| {} deg/s at", j + 1, five_digits(v));
            assert!(
                joint_texts.iter().any(|t| t.starts_with(&label)),
                "{label} not in {joint_texts:?}"
            );
        } else {
            assert!(drawn <= ratio + tol, "J{}: {drawn} > {ratio}", j + 1);
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// `v` (between 1 and 1e5) to five significant digits, trailing zeros dropped, as the marks
/// print it.
fn five_digits(v: f64) -> String {
    let decimals = (4 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The phases of the ticks, as runs, straight from the ticks.
fn runs_of(ticks: &[ScanTick]) -> Vec<(Phase, u64, u64)> {
    let mut out: Vec<(Phase, u64, u64)> = Vec::new();
    for t in ticks {
        match out.last_mut() {
            Some(r) if r.0 == t.phase => r.2 = t.k,
            _ => out.push((t.phase, t.k, t.k)),
        }
    }
    out
}

/// Every panel of every time plot is shaded by phase: one band per run of a phase, each from
/// its first tick's time to the next run's.
#[test]
fn the_phases_are_shaded_behind_every_panel() {
    let (scan, dir) = blade("bands");
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let runs = runs_of(&ticks);
    assert_eq!(
        runs.iter().filter(|r| r.0 == Phase::Scan).count(),
        scan.summary().lines
    );
    let period = scan.summary().period_s;
    for file in SCAN_PLOT_FILES {
        let els = read_svg(&dir, file);
        let c = charts(&els);
        for phase in Phase::ALL {
            let fill = phase_colour_hex(phase);
            let bands: Vec<&El> = els
                .iter()
                .filter(|e| e.name == "rect" && e.attr("fill") == Some(fill.as_str()))
                .collect();
            let want = runs.iter().filter(|r| r.0 == phase).count() * c.len();
            assert_eq!(bands.len(), want, "{file}: {} bands", phase.name());
        }
        // in the first panel, each scan band starts at its line's first tick
        let (a, b) = c[0].x_map();
        let fill = phase_colour_hex(Phase::Scan);
        let starts: Vec<f64> = els
            .iter()
            .filter(|e| {
                e.name == "rect"
                    && e.attr("fill") == Some(fill.as_str())
                    && num(e, "y") < c[0].y + c[0].h
                    && num(e, "x") < c[0].x + c[0].w
            })
            .map(|e| a + b * num(e, "x"))
            .collect();
        let want: Vec<f64> = runs
            .iter()
            .filter(|r| r.0 == Phase::Scan)
            .map(|r| r.1 as f64 * period)
            .collect();
        assert_eq!(starts.len(), want.len());
        for (got, want) in starts.iter().zip(&want) {
            assert_near("a line's band start", *got, *want, PX_TOL * b.abs());
        }
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// Every series of the scan's figures, raster included, has sub-pixel coordinates (plotters
/// alone would draw a staircase), and no axis repeats a tick label.
#[test]
fn no_series_at_whole_pixels_and_no_repeated_tick_label() {
    let (_, dir) = blade("pixels");
    let mut checked = 0;
    let mut axes = 0;
    for file in SCAN_PLOT_FILES
        .iter()
        .copied()
        .chain(["figures/raster.svg"])
    {
        let els = read_svg(&dir, file);
        for e in els
            .iter()
            .filter(|e| e.name == "polyline" && points(e).len() > 20)
        {
            checked += 1;
            let whole = points(e)
                .iter()
                .all(|(x, y)| x.fract() == 0.0 && y.fract() == 0.0);
            assert!(!whole, "{file}: a series at whole pixels only");
        }
        for c in charts(&els) {
            for ticks in [&c.x_ticks, &c.y_ticks] {
                assert!(
                    ticks.len() >= 3,
                    "{file}: an axis of {} labels",
                    ticks.len()
                );
                let mut labels: Vec<&String> = ticks.iter().map(|t| &t.1).collect();
                let n = labels.len();
                labels.sort();
                labels.dedup();
                assert_eq!(labels.len(), n, "{file}: repeated tick labels {ticks:?}");
                axes += 1;
            }
        }
    }
    // speeds 4, axes 4, joints 12 curves of 1200 columns; the raster's 50 lines and legs
    assert!(checked >= 20 + 50, "only {checked} series");
    assert_eq!(axes, 2 * (4 + 4 + 12 + 1));
    fs::remove_dir_all(&dir).unwrap();
}

/// The raster is in part coordinates: its axes say so, and every line is drawn from its
/// first tick's (x, y) in the part frame to its last's, at equal scales.
#[test]
fn the_raster_is_drawn_in_part_coordinates() {
    let (scan, dir) = blade("raster");
    let els = read_svg(&dir, "figures/raster.svg");
    let t = common::xml::texts(&els);
    assert!(t.iter().any(|s| s == "part x (mm)"), "{t:?}");
    assert!(t.iter().any(|s| s == "part y (mm)"), "{t:?}");
    assert!(
        t.iter()
            .any(|s| s.ends_with("in part coordinates, seen from +z")),
        "{t:?}"
    );
    let c = charts(&els);
    assert_eq!(c.len(), 1);
    let (ax, bx) = c[0].x_map();
    let (ay, by) = c[0].y_map();
    // equal scales, y up: the same mm per pixel across and down (labels to 1 px in ~900)
    assert!((bx + by).abs() < 0.01 * bx.abs(), "{bx} {by}");
    let blue = "#1F77B4";
    let lines: Vec<Vec<(f64, f64)>> = els
        .iter()
        .filter(|e| {
            e.name == "polyline"
                && e.attr("stroke") == Some(blue)
                && e.attr("stroke-linejoin") == Some("round")
        })
        .map(points)
        .collect();
    let sum = scan.summary();
    assert_eq!(lines.len(), sum.lines);
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let tol = PX_TOL * bx.abs().max(by.abs());
    for (i, (line, l)) in lines.iter().zip(&sum.per_line).enumerate() {
        let first = ticks[l.first_tick as usize].position_mm;
        let last = ticks[l.last_tick as usize].position_mm;
        // the polyline starts at the tick before the line (joining its approach), which the
        // SVG merges with the line's first when they fall on one tenth of a pixel
        let at = |p: (f64, f64)| (ax + bx * p.0, ay + by * p.1);
        let near = |p: (f64, f64), q: [f64; 3]| {
            let (x, y) = at(p);
            (x - q[0]).abs() <= tol && (y - q[1]).abs() <= tol
        };
        assert!(
            near(line[0], first) || near(line[1], first),
            "line {i}: drawn from {:?} or {:?}, its first tick at {first:?} (± {tol})",
            at(line[0]),
            at(line[1])
        );
        let end = line[line.len() - 1];
        assert!(
            near(end, last),
            "line {i}: drawn to {:?}, its last tick at {last:?} (± {tol})",
            at(end)
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

/// The recorder's maxima are the summary's checks to round-off, its envelope is every tick
/// when the bins are as many as the ticks (checked against rates differenced here), and its
/// phase runs are the ticks' (exact, and by bin majority past the bound).
#[test]
fn the_recorder_keeps_the_summarys_maxima() {
    let config = ScanConfig::read(root().join("examples/blade-scan/blade-scan.toml")).unwrap();
    let scan = Scan::new(&config).unwrap();
    let ticks: Vec<ScanTick> = scan.ticks().collect();
    let n = ticks.len() as u64;
    let mut rec = ScanRecorder::new(scan.setup(), n);
    let mut every = ScanRecorder::with_columns(scan.setup(), n, n as usize);
    let mut few_runs = ScanRecorder::with_bounds(scan.setup(), n, 300, 10);
    for t in &ticks {
        rec.push(t);
        every.push(t);
        few_runs.push(t);
    }
    let ch = &scan.summary().checks;
    let env = |r: &ScanRecorder<'_>, s| r.envelope(s).unwrap();
    let abs_max = |r: &ScanRecorder<'_>, s| {
        let e = env(r, s);
        e.max.abs().max(e.min.abs())
    };
    // the same differences of the same values as raster.rs: equal
    let [on_lines, between] = rec.probe_peaks();
    assert_eq!(on_lines.unwrap().value, ch.probe_speed_scan_mm_s.max);
    assert_eq!(between.unwrap().value, ch.probe_speed_transitions_mm_s.max);
    assert_eq!(
        env(&rec, ScanSeries::ProbeSpeed).max,
        ch.probe_speed_scan_mm_s
            .max
            .max(ch.probe_speed_transitions_mm_s.max)
    );
    assert_eq!(
        env(&rec, ScanSeries::AngularPart).max,
        ch.angular_velocity_part_deg_s.max
    );
    assert_eq!(
        abs_max(&rec, ScanSeries::TrackSpeed),
        ch.track_velocity_mm_s.unwrap().max
    );
    assert_eq!(
        abs_max(&rec, ScanSeries::RotarySpeed),
        ch.rotary_velocity_deg_s.unwrap().max
    );
    let track = ch.track_position_mm.unwrap();
    assert_eq!(
        (
            env(&rec, ScanSeries::Track).min,
            env(&rec, ScanSeries::Track).max
        ),
        (track.min, track.max)
    );
    let rotary = ch.rotary_position_deg.unwrap();
    assert_eq!(
        (
            env(&rec, ScanSeries::Rotary).min,
            env(&rec, ScanSeries::Rotary).max
        ),
        (rotary.min, rotary.max)
    );
    // relative to the base the rotary angle comes back from degrees (one rounding, ≤ 1 ulp
    // of ~0.3 rad): the tool pose moves by ~1e-16 rad and ~1e-13 mm, the speeds over
    // T = 4 ms by ~1e-10 deg/s and mm/s at most
    let base_w = env(&rec, ScanSeries::AngularBase).max;
    assert_near(
        "angular speed (base)",
        base_w,
        ch.angular_velocity_base_deg_s.max,
        1e-9,
    );
    let base_v = env(&rec, ScanSeries::ToolSpeedBase).max;
    assert_near(
        "tool speed (base)",
        base_v,
        ch.tool_speed_base_mm_s.max,
        1e-9,
    );
    // the joints: the follower's ratio, from q differenced the same way (converted to deg
    // and back: a relative 1e-15)
    let robot = scan.summary().robot.as_ref().unwrap();
    let ratio = (0..6)
        .map(|j| abs_max(&rec, ScanSeries::JointSpeed(j)) / robot.robot.max_joint_velocity_deg_s[j])
        .fold(0.0, f64::max);
    assert_near(
        "joint speed ratio",
        ratio,
        robot.checks.max_joint_speed_ratio,
        1e-12,
    );

    // the drawn points hold each series' extremes (the M4 envelope keeps every bin's)
    for s in [
        ScanSeries::ProbeSpeed,
        ScanSeries::ToolSpeedBase,
        ScanSeries::AngularPart,
        ScanSeries::AngularBase,
        ScanSeries::Track,
        ScanSeries::TrackSpeed,
        ScanSeries::Rotary,
        ScanSeries::RotarySpeed,
        ScanSeries::Joint(4),
        ScanSeries::JointSpeed(2),
    ] {
        let e = env(&rec, s);
        let (lo, hi) = e
            .points
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        assert_eq!(
            (lo, hi),
            (e.min, e.max),
            "{s:?}: the drawn points lose an extreme"
        );
    }
    // bounded: at most four points a bin, whatever the ticks
    for s in [ScanSeries::ProbeSpeed, ScanSeries::JointSpeed(2)] {
        assert!(env(&rec, s).points.len() <= 4 * rec.columns());
    }
    assert_eq!(rec.columns(), lieplan::testing::report::DEFAULT_COLUMNS);
    // one bin a tick: every tick, against the probe speed differenced here
    let e = env(&every, ScanSeries::ProbeSpeed);
    assert_eq!(e.points.len(), ticks.len());
    let period = scan.summary().period_s;
    for (w, &(k, v)) in ticks.windows(2).zip(e.points.iter().skip(1)) {
        let d: f64 = (0..3)
            .map(|i| (w[1].position_mm[i] - w[0].position_mm[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert_eq!(k, w[1].k);
        // the norm summed here in another order: a few ulps of ~100 mm/s
        assert_near("probe speed at a tick", v, d / period, 1e-11);
    }

    // the phase runs: exactly the ticks' below the bound
    let exact = runs_of(&ticks);
    assert!(exact.len() <= MAX_BANDS);
    let got: Vec<(Phase, u64, u64)> = rec
        .phase_runs()
        .iter()
        .map(|r| (r.phase, r.first, r.last))
        .collect();
    assert_eq!(got, exact);
    // past it, one run per stretch of bins of one majority phase, covering every tick
    let binned = few_runs.phase_runs();
    assert!(binned.len() <= few_runs.columns() && binned.len() > 10);
    assert_eq!(binned[0].first, 0);
    assert_eq!(binned.last().unwrap().last, n - 1);
    for w in binned.windows(2) {
        assert_eq!(w[1].first, w[0].last + 1);
        assert_ne!(w[1].phase, w[0].phase);
    }
    // each tick's binned phase is its own except within a bin of a phase change
    let per_bin = n.div_ceil(few_runs.columns() as u64);
    for r in &binned {
        for k in [r.first, (r.first + r.last) / 2, r.last] {
            let near_change = exact
                .iter()
                .any(|e| e.1.abs_diff(k) <= per_bin || e.2.abs_diff(k) <= per_bin);
            let own = exact.iter().find(|e| e.1 <= k && k <= e.2).unwrap().0;
            assert!(
                own == r.phase || near_change,
                "tick {k}: {:?} vs {own:?}",
                r.phase
            );
        }
    }
}
