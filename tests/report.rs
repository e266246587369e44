//! The report: every SVG is well-formed XML and holds the data it claims (points per series,
//! the marked maximum, a one-tick spike among 100,000 ticks, limit marks), and the page links
//! every figure, escapes what it prints and needs no network.
//!
//! The XML check (tests/common/xml.rs, no dependency) parses tags, attributes, text and
//! entities, and refuses unbalanced or misnested tags, unquoted or duplicate attributes, stray
//! `<` or `&`, and more than one root.

use std::collections::BTreeMap;

use lieplan::testing::demo::fixture;
use lieplan::testing::output::OutputDir;
use lieplan::testing::report::{
    self, method_colour_hex, render_report, write_report, JointLimitsForPlot, Recorder,
    RenderedFile, ReportError, ReportInput, Series,
};
use lieplan::{summary::Comparison, testing::analysis::Sample};
use lieplan::{Method, Methods, PerMethod};
use nalgebra::{Rotation3, Vector3};

mod common;
use common::xml::{parse_xml, points, texts, unescape, El};

// ---------- the XML checker (tests/common/xml.rs) ----------

#[test]
fn the_xml_checker_refuses_what_it_should() {
    assert!(parse_xml("<svg><g/><text x=\"1\">a &amp; b</text></svg>").is_ok());
    for bad in [
        "<svg><g></svg>",
        "<svg></g>",
        "<svg a=1/>",
        "<svg a=\"1\" a=\"2\"/>",
        "<svg>&nbsp;</svg>",
        "<svg>a & b</svg>",
        "<svg/><svg/>",
        "<svg><text>",
        "text<svg/>",
        "<svg a=\"<\"/>",
        "<svg a=\"1\"b=\"2\"/>",
    ] {
        assert!(parse_xml(bad).is_err(), "accepted {bad:?}");
    }
}

// ---------- helpers ----------

fn svg<'a>(files: &'a [RenderedFile], name: &str) -> &'a str {
    let f = files
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("{name} not rendered"));
    std::str::from_utf8(&f.bytes).expect("SVG is UTF-8")
}

fn elements(files: &[RenderedFile], name: &str) -> Vec<El> {
    parse_xml(svg(files, name)).unwrap_or_else(|e| panic!("{name} is not well-formed: {e}"))
}

/// The polylines of one series: stroke colour, and more than the legend's two points.
fn series_polylines<'a>(els: &'a [El], colour: &str) -> Vec<&'a El> {
    els.iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == Some(colour) && points(e).len() > 2)
        .collect()
}

/// 601 ticks: fewer than the 1200 columns, so every tick is drawn.
fn small_plan() -> fixture::SyntheticPlan {
    fixture::SyntheticPlan {
        length_mm: 5.0,
        max_velocity_mm_s: 10.0,
        max_acceleration_mm_s2: 100.0,
        ..fixture::SyntheticPlan::demo()
    }
}

fn render(f: &fixture::Fixture) -> Vec<RenderedFile> {
    render_report(&f.input()).expect("report renders")
}

// ---------- the tests ----------

#[test]
fn every_figure_is_well_formed_and_titled_with_units() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let files = render(&f);
    let mut want: Vec<&str> = report::FIGURE_FILES.to_vec();
    want.extend(report::ROBOT_FIGURE_FILES);
    want.push("report.html");
    let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, want);
    for name in want.iter().filter(|n| n.ends_with(".svg")) {
        let els = elements(&files, name);
        assert_eq!(els[0].name, "svg", "{name}: root");
        assert_eq!(els[0].attr("xmlns"), Some("http://www.w3.org/2000/svg"));
        let t = texts(&els);
        assert!(
            t.len() >= 5,
            "{name}: title, axis labels and ticks expected"
        );
        // every figure has axis descriptions with a unit (or a dimensionless "(1)")
        assert!(
            t.iter().any(|s| s.ends_with(')') && s.contains(" (")),
            "{name}: no axis label with a unit among {t:?}"
        );
        let size = svg(&files, name).len();
        assert!(size < 400_000, "{name} is {size} bytes");
    }
    let rate = texts(&elements(&files, "figures/rate-y.svg"));
    assert!(rate.iter().any(|s| s.contains("eq. 28")), "{rate:?}");
    assert!(rate
        .iter()
        .any(|s| s.contains("not the tool's angular acceleration")));
    assert!(rate.iter().any(|s| s.contains("y component")));
}

#[test]
fn distance_draws_every_tick_when_few_and_marks_the_summary_maximum() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let ticks = f.recorder.ticks();
    assert_eq!(ticks, 601);
    assert_eq!(f.recorder.columns(), 601);
    let files = render(&f);
    let els = elements(&files, "figures/distance.svg");
    let t = texts(&els);
    for (i, method) in Method::ALL.iter().enumerate().skip(1) {
        let lines = series_polylines(&els, &method_colour_hex(i));
        assert_eq!(lines.len(), 1, "{method}: one polyline");
        let pts = points(lines[0]);
        assert_eq!(pts.len() as u64, ticks, "{method}: every tick");
        let c = f.summary.comparison[method.name()];
        let label = format!("max {:.4e} rad at k = {}", c.max_distance_rad, c.at);
        assert!(t.contains(&label), "{label} not among {t:?}");
        // the mark sits on the curve's highest point (smallest pixel y), the tick of the max
        let mark = els
            .iter()
            .find(|e| {
                e.name == "circle"
                    && e.attr("fill") == Some(method_colour_hex(i).as_str())
                    && e.attr("r") == Some("5")
            })
            .expect("the marked maximum");
        let top = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let cy: f64 = mark.attr("cy").and_then(|v| v.parse().ok()).expect("cy");
        assert!(
            (cy - top).abs() <= 1.0,
            "mark at y {cy}, curve top at {top}"
        );
        // the curve is drawn through every tick, so its point of tick c.at is at the top
        let at_max = pts[c.at as usize].1;
        assert!(
            (at_max - top).abs() <= 1.0,
            "tick {} drawn at y {at_max}, top {top}",
            c.at
        );
    }
}

#[test]
fn the_demo_sized_report_draws_envelopes_in_bounded_files() {
    let f = fixture::synthetic(&fixture::SyntheticPlan::demo()).expect("fixture");
    assert_eq!(f.summary.n, 11049);
    let files = render(&f);
    let columns = f.recorder.columns();
    assert_eq!(columns, report::DEFAULT_COLUMNS);
    let els = elements(&files, "figures/distance.svg");
    for i in 1..3 {
        let pts = points(series_polylines(&els, &method_colour_hex(i))[0]);
        assert!(
            pts.len() >= columns && pts.len() <= 4 * columns,
            "{} points for {columns} columns",
            pts.len()
        );
    }
    let t = texts(&els);
    for (name, c) in &f.summary.comparison {
        let label = format!("max {:.4e} rad at k = {}", c.max_distance_rad, c.at);
        assert!(t.contains(&label), "{name}: {label} not among {t:?}");
    }
    let total: usize = files.iter().map(|f| f.bytes.len()).sum();
    assert!(total < 4_000_000, "report is {total} bytes");
    let prof = texts(&elements(&files, "figures/profile.svg"));
    assert!(prof.contains(&"N0 = 1000".to_string()), "{prof:?}");
    assert!(prof.contains(&"N1 = 10049".to_string()));
}

fn still(k: u64) -> Sample {
    let r = Rotation3::from_axis_angle(&Vector3::y_axis(), 1.0 + 1e-5 * k as f64);
    Sample {
        rotation: r,
        rotation_vector: Vector3::new(0.0, 1.0 + 1e-5 * k as f64, 0.0),
        paper_rate: Vector3::zeros(),
        angular_velocity: Vector3::zeros(),
        angular_acceleration: Vector3::zeros(),
    }
}

/// The three methods, Algorithm 1 the primary.
fn all_methods() -> Methods {
    Methods::new(Method::LieAlgebra, [Method::Geodesic, Method::EulerXyz])
}

/// The same sample for all three methods.
fn three(s: Sample) -> PerMethod<Sample> {
    PerMethod {
        primary: s,
        rivals: vec![s, s],
    }
}

/// A recorder whose distances are small noise but one tick of `spike`.
fn spiky_recorder(n: u64, spike_at: u64, spike: f64) -> Recorder {
    let start = Rotation3::from_axis_angle(&Vector3::y_axis(), 1.0);
    let end = Rotation3::from_axis_angle(&Vector3::x_axis(), 1.0);
    let mut rec = Recorder::new(n, 1e-3, &all_methods(), &start, &end, None);
    for k in 0..=n {
        let noise = 1e-3 * (1.0 + ((k * 7919) % 101) as f64 / 101.0);
        let d1 = if k == spike_at { spike } else { noise };
        let s = still(k);
        rec.push_tick(
            k,
            1.0,
            &Vector3::new(k as f64 * 1e-3, 0.0, 0.0),
            &three(s),
            &[d1, noise],
            None,
        );
    }
    rec
}

#[test]
fn a_one_tick_spike_among_100000_ticks_reaches_the_figure() {
    let n = 100_000;
    let spike_at = 43_210;
    let rec = spiky_recorder(n, spike_at, 1.0);
    let env = rec.envelope(Series::Distance(1)).expect("distance series");
    assert_eq!(env.max, 1.0);
    assert!(env.points.contains(&(spike_at, 1.0)));

    let mut f = fixture::synthetic(&small_plan()).expect("fixture");
    f.summary.comparison = BTreeMap::from([
        (
            "geodesic".to_string(),
            Comparison {
                max_distance_rad: 1.0,
                at: spike_at,
            },
        ),
        (
            "euler-xyz".to_string(),
            Comparison {
                max_distance_rad: 2e-3,
                at: 1,
            },
        ),
    ]);
    let input = ReportInput {
        recorder: &rec,
        ..f.input()
    };
    let files = render_report(&input).expect("report");
    let els = elements(&files, "figures/distance.svg");
    let line = series_polylines(&els, &method_colour_hex(1));
    let pts = points(line[0]);
    assert!(pts.len() <= 4 * rec.columns());
    let top = pts.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let bottom = pts.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    // the spike is one pixel column high above a floor of noise 1000 times smaller
    let high: Vec<_> = pts.iter().filter(|p| p.1 < (top + bottom) / 2.0).collect();
    assert_eq!(high.len(), 1, "one point of the spike: {high:?}");
    let mark = els
        .iter()
        .find(|e| {
            e.name == "circle"
                && e.attr("fill") == Some(method_colour_hex(1).as_str())
                && e.attr("r") == Some("5")
        })
        .expect("mark");
    let cy: f64 = mark.attr("cy").and_then(|v| v.parse().ok()).expect("cy");
    assert!(
        (cy - top).abs() <= 1.0,
        "spike drawn at y {top}, mark at {cy}"
    );
    let t = texts(&els);
    assert!(
        t.contains(&"max 1.0000e0 rad at k = 43210".to_string()),
        "{t:?}"
    );
    // the y axis reaches the spike's value
    let labels: Vec<f64> = t.iter().filter_map(|s| s.parse::<f64>().ok()).collect();
    assert!(labels.iter().any(|v| *v >= 1.0), "{labels:?}");
}

#[test]
fn joints_beyond_a_limit_are_marked_and_limits_dashed() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let n = f.recorder.n();
    let limits = JointLimitsForPlot {
        position_rad: [[-1.0, 1.0]; 6],
        velocity_rad_s: [2.0; 6],
        acceleration_rad_s2: None,
    };
    let start = Rotation3::identity();
    let mut rec = Recorder::new(n, 1e-3, &all_methods(), &start, &start, Some(limits));
    let beyond = 300..305u64;
    for k in 0..=n {
        let mut q = [0.5 * k as f64 / n as f64; 6];
        if beyond.contains(&k) {
            q[1] = 1.2; // J2 beyond its upper limit for 5 ticks
        }
        let qd = [0.5; 6];
        let s = still(k);
        rec.push_tick(
            k,
            1.0,
            &Vector3::zeros(),
            &three(s),
            &[0.0, 0.0],
            Some((&q, &qd)),
        );
    }
    assert_eq!(rec.limit_counts().position[1], 5);
    assert_eq!(rec.limit_counts().position.iter().sum::<u64>(), 5);
    let input = ReportInput {
        recorder: &rec,
        ..f.input()
    };
    let files = render_report(&input).expect("report");
    let els = elements(&files, "figures/joints.svg");
    let red = report::limit_colour_hex();
    // crosses: two lines each, width 2, in both J2 panels and the legends
    let cross_lines = els
        .iter()
        .filter(|e| {
            e.name == "line"
                && e.attr("stroke") == Some(red.as_str())
                && e.attr("stroke-width") == Some("2")
        })
        .count();
    assert_eq!(
        cross_lines,
        2 * (2 * 5 + 2),
        "5 marks in 2 panels plus 2 legend marks"
    );
    // dashed limit lines: many short red two-point polylines of width 1
    let dashes = els
        .iter()
        .filter(|e| {
            e.name == "polyline"
                && e.attr("stroke") == Some(red.as_str())
                && e.attr("stroke-width") == Some("1")
                && points(e).len() == 2
        })
        .count();
    assert!(dashes > 6 * 2 * 20, "{dashes} dash segments");
    let t = texts(&els);
    assert!(
        t.iter()
            .any(|s| s == "Ticks beyond a limit (marked ×): J2: 5 ticks."),
        "{t:?}"
    );
    assert!(t.iter().any(|s| s == "upper limit 57.3"), "{t:?}");
    // every tick is drawn for each joint (601 ticks, 601 columns), in both panels
    let blue = method_colour_hex(0);
    let lines = series_polylines(&els, &blue);
    assert_eq!(lines.len(), 12);
    assert!(lines.iter().all(|l| points(l).len() as u64 == n + 1));
    let v = texts(&elements(&files, "figures/joint-velocities.svg"));
    assert!(v.iter().any(|s| s == "No tick beyond a limit."), "{v:?}");
}

/// plotters' SVG backend rounds every point to a whole pixel, which draws a smooth curve
/// as a staircase: every drawn series (a polyline of more than two points) has sub-pixel
/// coordinates, and its consecutive points are never one pixel row apart with the same y
/// repeated in steps.
#[test]
fn no_series_is_drawn_at_whole_pixels_only() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let files = render(&f);
    let mut checked = 0;
    for file in files.iter().filter(|f| f.name.ends_with(".svg")) {
        let els = elements(&files, &file.name);
        let series: Vec<&El> = els
            .iter()
            .filter(|e| e.name == "polyline" && points(e).len() > 20)
            .collect();
        checked += series.len();
        for line in series {
            let pts = points(line);
            let whole = pts
                .iter()
                .all(|(x, y)| x.fract() == 0.0 && y.fract() == 0.0);
            assert!(!whole, "{}: a series at whole pixels only", file.name);
        }
    }
    // profile 2, path 2, axes 4, distance 2, rates 9, angular 18, joints 24
    assert!(checked >= 50, "only {checked} series drawn");
}

#[test]
fn profile_and_path_hold_their_data() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let files = render(&f);
    let els = elements(&files, "figures/profile.svg");
    let t = texts(&els);
    assert!(
        t.contains(&"N0 = 100".to_string()) && t.contains(&"N1 = 500".to_string()),
        "{t:?}"
    );
    assert!(t.iter().any(|s| s == "v (mm/s)") && t.iter().any(|s| s == "a (mm/s²)"));
    assert!(t.iter().any(|s| s == "time t (s)"));
    let speed = series_polylines(&els, &method_colour_hex(0));
    assert_eq!(speed.len(), 1);
    assert_eq!(points(speed[0]).len(), 601);

    let els = elements(&files, "figures/path.svg");
    let t = texts(&els);
    assert!(
        t.iter().any(|s| s == "x (mm)") && t.iter().any(|s| s == "z (mm)"),
        "{t:?}"
    );
    assert!(t.iter().any(|s| s.contains("x-z plane (y constant)")));
    let triads = f.recorder.triads().len();
    assert_eq!(triads, 31, "every 20 ticks of 600, and the last");
    // three axis segments per triad, each a two-point polyline in its axis colour
    for colour in ["#D62728", "#2CA02C"] {
        let segs = els
            .iter()
            .filter(|e| {
                e.name == "polyline" && e.attr("stroke") == Some(colour) && points(e).len() == 2
            })
            .count();
        assert_eq!(segs, triads, "{colour}");
    }
    let dots = els
        .iter()
        .filter(|e| e.name == "circle" && e.attr("r") == Some("1"))
        .count();
    assert!(
        dots > 50 && dots <= f.points.len(),
        "{dots} measured points drawn"
    );
}

#[test]
fn the_page_links_every_figure_escapes_and_needs_no_network() {
    let mut f = fixture::synthetic(&small_plan()).expect("fixture");
    f.summary
        .warnings
        .push("a <b>bold</b> & \"quoted\" warning".into());
    let mut input = f.input();
    input.title = "plan <one> & two".into();
    let files = render_report(&input).expect("report");
    let html = std::str::from_utf8(&files.last().expect("page").bytes).expect("utf-8");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<title>plan &lt;one&gt; &amp; two</title>"));
    assert!(html.contains("a &lt;b&gt;bold&lt;/b&gt; &amp; &quot;quoted&quot; warning"));
    assert!(!html.contains("<b>bold</b>"));
    assert!(!html.to_lowercase().contains("<script"), "no script needed");
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "no network"
    );
    for fig in files.iter().filter(|f| f.name.ends_with(".svg")) {
        assert!(
            html.contains(&format!("<img src=\"{}\"", fig.name)),
            "{} not shown",
            fig.name
        );
    }
    assert_eq!(html.matches("<figcaption>").count(), 13);
    for name in &f.files {
        assert!(
            html.contains(&format!("<a href=\"{name}\">")),
            "{name} not linked"
        );
    }
    for needle in [
        "path length L",
        "5 mm",
        "coplanarity residual",
        "IK branch changes",
        "largest joint speed",
        "FK round trip",
        "The paper's values beside lieplan's",
        "geodesic distance d(A_0, A_N)",
    ] {
        assert!(html.contains(needle), "page lacks {needle:?}");
    }
    // the tags of the page balance (void elements aside)
    let mut depth: Vec<String> = Vec::new();
    for part in html.split('<').skip(1) {
        let tag = part
            .split(|c: char| c == '>' || c.is_whitespace())
            .next()
            .unwrap_or("");
        if tag.starts_with('!') || ["meta", "img", "br"].contains(&tag) {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(depth.pop().as_deref(), Some(name), "misnested </{name}>");
        } else {
            depth.push(tag.to_string());
        }
    }
    assert!(depth.is_empty(), "unclosed: {depth:?}");
}

#[test]
fn a_report_is_written_through_the_output_folder() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let dir = std::env::temp_dir().join(format!("lieplan-report-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut out = OutputDir::new(&dir).expect("folder");
    let names = write_report(&mut out, &f.input()).expect("report");
    assert_eq!(names.last().map(String::as_str), Some("report.html"));
    // nothing final before the commit
    assert!(!dir.join("report.html").exists());
    out.commit().expect("commit");
    // every file on disk is what render_report draws in memory, byte for byte, and parses:
    // each figure as XML with an <svg> root, the page naming every figure it shows
    let rendered = render_report(&f.input()).expect("render");
    assert_eq!(
        rendered.iter().map(|r| r.name.as_str()).collect::<Vec<_>>(),
        names.iter().map(String::as_str).collect::<Vec<_>>()
    );
    let page = std::fs::read_to_string(dir.join("report.html")).expect("page");
    for r in &rendered {
        let bytes = std::fs::read(dir.join(&r.name)).expect("written");
        assert_eq!(bytes, r.bytes, "{} differs from the rendering", r.name);
        if r.name.ends_with(".svg") {
            let els = parse_xml(std::str::from_utf8(&bytes).unwrap())
                .unwrap_or_else(|e| panic!("{}: {e}", r.name));
            assert_eq!(els[0].name, "svg", "{}", r.name);
            assert!(
                page.contains(&format!("src=\"{}\"", r.name)),
                "the page shows {}",
                r.name
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_recorder_without_ticks_is_refused() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let id = Rotation3::identity();
    let rec = Recorder::new(10, 1e-3, &all_methods(), &id, &id, None);
    let input = ReportInput {
        recorder: &rec,
        ..f.input()
    };
    assert!(matches!(render_report(&input), Err(ReportError::NoTicks)));
}

#[test]
fn without_a_robot_there_are_no_joint_figures_or_robot_section() {
    let plan = fixture::SyntheticPlan {
        robot: false,
        ..small_plan()
    };
    let f = fixture::synthetic(&plan).expect("fixture");
    let files = render(&f);
    assert_eq!(files.len(), report::FIGURE_FILES.len() + 1);
    let html = std::str::from_utf8(&files.last().expect("page").bytes).expect("utf-8");
    assert!(!html.contains("id=\"robot\""));
}

/// Each joint figure marks every joint's largest |value| where the curve has it, and the
/// acceleration figure draws q̈ = Δq̇/T: the synthetic arm's recorded speeds, differenced
/// here, bound the marked maximum.
#[test]
fn joint_figures_mark_their_maxima_and_accelerations_are_drawn() {
    let f = fixture::synthetic(&small_plan()).expect("fixture");
    let files = render(&f);
    for (name, symbol) in [
        ("figures/joints.svg", "q"),
        ("figures/joint-velocities.svg", "q̇"),
        ("figures/joint-accelerations.svg", "q̈"),
    ] {
        let t = texts(&elements(&files, name));
        for j in 1..=6 {
            let head = format!("max |{symbol}{j}| ");
            // once on the full panel and once on the zoomed one
            assert_eq!(
                t.iter().filter(|s| s.starts_with(&head)).count(),
                2,
                "{name}: {t:?}"
            );
        }
    }
    let env = |s| f.recorder.envelope(s).expect("series");
    for j in 0..6 {
        let qd = env(Series::JointVelocity(j));
        let qdd = env(Series::JointAcceleration(j));
        // every tick is drawn (601 ticks, 601 columns): the envelope is the series itself
        assert_eq!(qd.points.len(), qdd.points.len());
        for w in 1..qd.points.len() {
            let expect = (qd.points[w].1 - qd.points[w - 1].1) / f.summary.period_s;
            // a difference of O(1) rad/s values over T = 1 ms: round-off ~1e-13
            assert!((qdd.points[w].1 - expect).abs() <= 1e-9 * (1.0 + expect.abs()));
        }
    }
}

/// A run of 10⁶ ticks (the review's "N1 = 1000000" clipped at the right edge, ramps of 1000
/// ticks invisible at 1200 columns): every text of every figure lies inside the 1000 px width
/// (a character of sans-serif taken as 0.55 of the font size wide, about the average of Arial and DejaVu Sans),
/// no axis says "tick k" (time in seconds everywhere), and the profile draws both ramps tick
/// by tick in insets.
#[test]
fn a_long_run_keeps_its_labels_inside_and_shows_its_ramps() {
    let f = fixture::synthetic(&fixture::SyntheticPlan {
        length_mm: 100_000.0,
        ..fixture::SyntheticPlan::demo()
    })
    .expect("fixture");
    assert!(f.summary.n >= 1_000_000, "{}", f.summary.n);
    let files = render(&f);
    for file in files.iter().filter(|f| f.name.ends_with(".svg")) {
        let els = elements(&files, &file.name);
        for e in els
            .iter()
            .filter(|e| e.name == "text" && e.attr("transform").is_none())
        {
            let text = unescape(e.text.trim());
            let x: f64 = e.attr("x").and_then(|v| v.parse().ok()).expect("x");
            let size: f64 = e
                .attr("font-size")
                .and_then(|v| v.parse().ok())
                .expect("size");
            let w = 0.55 * size * text.chars().count() as f64;
            let (left, right) = match e.attr("text-anchor") {
                Some("end") => (x - w, x),
                Some("middle") => (x - 0.5 * w, x + 0.5 * w),
                _ => (x, x + w),
            };
            assert!(
                left >= 0.0 && right <= 1000.0,
                "{}: {text:?} spans {left:.0}..{right:.0} px",
                file.name
            );
            assert_ne!(text, "tick k", "{}: an axis in ticks", file.name);
        }
    }
    let prof = texts(&elements(&files, "figures/profile.svg"));
    let n0 = f.summary.n_accel;
    assert!(
        prof.contains(&format!("Inset: the start ramp, ticks 0 to {}", 2 * n0)),
        "{prof:?}"
    );
    assert!(
        prof.iter().any(|t| t.starts_with("Inset: the end ramp")),
        "{prof:?}"
    );
    // the inset's speed curve: every tick of 2·N0 (its own polyline, blue, > 2 points)
    let els = elements(&files, "figures/profile.svg");
    let blue = method_colour_hex(0);
    let lines = series_polylines(&els, &blue);
    assert_eq!(lines.len(), 3, "speed and two insets");
    assert!(lines[1..]
        .iter()
        .all(|l| points(l).len() as u64 == 2 * n0 + 1));
}
