//! Paths no other test reaches: the numbers a real run's report.html prints, read off the
//! page's text and compared with the same run's summary.json, for the demo, for
//! examples/blade-section and for the blade scan's table of lines, all through the binary.
//!
//! The page prints most numbers to a few significant digits. Each is checked two ways: as a
//! number (the printed value is the summary's within half a unit of its last significant
//! digit) and as text (the summary's value rounded to that many significant digits, trailing
//! zeros dropped, is exactly what the page shows).

use std::fs;
use std::path::Path;

use serde_json::Value;

mod common;
use common::{lieplan_ok, scratch, Scratch};

/// `x` to `digits` significant digits, positional for 1e-3 ≤ |x| < 1e6 and `m.mmme±x`
/// otherwise, trailing zeros (and a bare point) dropped.
fn rounded(x: f64, digits: i32) -> String {
    fn trim(s: String) -> String {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (digits - 1 - a.log10().floor() as i32).max(0) as usize;
        trim(format!("{x:.decimals$}"))
    } else {
        let s = format!("{:.*e}", (digits - 1) as usize, x);
        let (m, e) = s.split_once('e').unwrap();
        format!("{}e{e}", trim(m.to_string()))
    }
}

/// The page's `text` is `value` to `digits` significant digits.
fn assert_sig(what: &str, text: &str, value: f64, digits: i32) {
    let printed: f64 = text
        .parse()
        .unwrap_or_else(|_| panic!("{what}: {text:?} is no number"));
    // half a unit of the last significant digit, plus the ulp-level error of the parse
    let unit = 10f64.powi(value.abs().log10().floor() as i32 - digits + 1);
    assert!(
        (printed - value).abs() <= 0.5 * unit * (1.0 + 1e-9),
        "{what}: page {text}, summary {value}"
    );
    assert_eq!(
        text,
        rounded(value, digits),
        "{what}: page {text}, summary {value}"
    );
}

/// The text between `start` (its first occurrence) and the next `end`.
fn between<'a>(page: &'a str, start: &str, end: &str) -> &'a str {
    let i = page
        .find(start)
        .unwrap_or_else(|| panic!("{start:?} not on the page"))
        + start.len();
    &page[i..i + page[i..].find(end).unwrap()]
}

/// Cells of the first table row that starts with `<tr><td>{first}</td>`.
fn row_cells(page: &str, first: &str) -> Vec<String> {
    let row = between(page, &format!("<tr><td>{first}</td>"), "</tr>");
    row.split("</td>")
        .filter(|c| !c.is_empty())
        .map(|c| c[c.find('>').unwrap() + 1..].to_string())
        .collect()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is no number"))
}

fn u(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("{v} is no count"))
}

/// Every number of the page's header, summary table, comparison table and robot section
/// against summary.json; `trajectory` is the CSV whose rows are the ticks.
fn check_report(dir: &Path, trajectory: &str) {
    let page = fs::read_to_string(dir.join("report.html")).unwrap();
    let s: Value = serde_json::from_slice(&fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let (n, period, duration, length) = (
        u(&s["n"]),
        f(&s["period_s"]),
        f(&s["duration_s"]),
        f(&s["length_mm"]),
    );

    // independent of both: N + 1 rows of ticks, and t = kT
    let rows = fs::read_to_string(dir.join(trajectory))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows as u64, n + 1, "{trajectory}");
    assert!((duration - n as f64 * period).abs() <= 1e-12 * duration);

    // the header: "lieplan V · method M · L mm in D s · N+1 ticks of T s"
    let sub: Vec<&str> = between(&page, "<p class=\"sub\">", "</p>")
        .split(" · ")
        .collect();
    assert_eq!(sub.len(), 4, "{sub:?}");
    assert_eq!(sub[1], format!("method {}", s["method"].as_str().unwrap()));
    let (l_text, d_text) = sub[2]
        .strip_suffix(" s")
        .and_then(|t| t.split_once(" mm in "))
        .unwrap();
    assert_sig("header length", l_text, length, 6);
    assert_sig("header duration", d_text, duration, 6);
    let (ticks, t_text) = sub[3]
        .strip_suffix(" s")
        .and_then(|t| t.split_once(" ticks of "))
        .unwrap();
    assert_eq!(ticks, (n + 1).to_string());
    assert_sig("header period", t_text, period, 4);

    // the summary table
    let ticks = between(&page, "<tr><th>ticks</th><td>", "</td>");
    let (n0, cruise) = (u(&s["n_accel"]), u(&s["n_cruise"]));
    assert_eq!(
        ticks,
        format!("N = {n} (points k = 0…{n}); N0 = {n0} ticks of acceleration, {cruise} of cruise, N1 = {}", n0 + cruise)
    );
    assert_eq!(2 * n0 + cruise, n, "N = 2·N0 + cruise");
    let (t_text, d_text) = between(&page, "<tr><th>period T, duration</th><td>", "</td>")
        .strip_suffix(" s")
        .and_then(|t| t.split_once(" s, "))
        .unwrap();
    assert_sig("period", t_text, period, 4);
    assert_sig("duration", d_text, duration, 7);
    let l_text = between(&page, "<tr><th>path length L</th><td>", " mm</td>");
    assert_sig("length", l_text, length, 7);

    // the comparison: each rival's largest distance from the plan's method, and where
    // (its table follows the analysis table, whose rows also start with the methods' names)
    let comparison = s["comparison"].as_object().unwrap();
    assert!(!comparison.is_empty());
    let table = &page[page.find("<th>largest distance (rad)</th>").unwrap()..];
    for (name, c) in comparison {
        let cells = row_cells(table, name);
        assert_eq!(cells.len(), 4, "{name}: {cells:?}");
        let (d, at) = (f(&c["max_distance_rad"]), u(&c["at"]));
        assert!(at <= n);
        assert_sig(&format!("{name} distance"), &cells[0], d, 6);
        assert_sig(
            &format!("{name} distance deg"),
            &cells[1],
            d.to_degrees(),
            6,
        );
        assert_eq!(cells[2], at.to_string(), "{name}: tick");
        assert_sig(&format!("{name} at t"), &cells[3], at as f64 * period, 6);
    }

    // the robot: "R of its limit, joint Jj: R·l deg/s against l deg/s, at tick k"
    let r = &s["robot"];
    let ratio = f(&r["max_joint_speed_ratio"]);
    let joint = u(&r["max_joint_speed_joint"]);
    let limit = f(&r["max_joint_velocity_deg_s"][joint as usize - 1]);
    let text = between(&page, "<tr><th>largest joint speed</th><td>", "</td>");
    let (ratio_text, rest) = text.split_once(" of its limit, joint J").unwrap();
    assert_sig("joint speed ratio", ratio_text, ratio, 4);
    let (j_text, rest) = rest.split_once(": ").unwrap();
    assert_eq!(j_text, joint.to_string());
    let (speed_text, rest) = rest.split_once(" deg/s against ").unwrap();
    assert_sig("joint speed", speed_text, ratio * limit, 4);
    let (limit_text, tick_text) = rest.split_once(" deg/s, at tick ").unwrap();
    assert_sig("joint limit", limit_text, limit, 4);
    assert_eq!(tick_text, u(&r["max_joint_speed_tick"]).to_string());
    assert!(ratio <= 1.0 && !text.contains("beyond"));
    let scale = between(
        &page,
        "<tr><th>speed scale that keeps every rate limit</th><td>",
        "</td>",
    );
    assert_sig("speed scale", scale, f(&r["speed_scale"]), 6);

    // the warnings' count
    let warnings = s["warnings"].as_array().unwrap().len();
    assert!(page.contains(&format!("<h2 id=\"warnings\">Warnings ({warnings})</h2>")));
}

#[test]
fn the_demos_report_prints_its_summarys_numbers() {
    let dir = scratch("demo", Scratch::Absent);
    lieplan_ok(&["demo".as_ref(), "--out".as_ref(), dir.as_os_str()]);
    check_report(&dir, "trajectory-lie-algebra.csv");
}

#[test]
fn the_blade_section_examples_report_prints_its_summarys_numbers() {
    let dir = scratch("blade-section", Scratch::Absent);
    let config =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-section/blade-section.toml");
    lieplan_ok(&[
        "plan".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    check_report(&dir, "trajectory.csv");
}

/// The page's `text` is `value` to `decimals` places: as a number (within half a unit of the
/// last place, plus the parse's ulp) and as text.
fn assert_fixed(what: &str, text: &str, value: f64, decimals: usize) {
    let printed: f64 = text
        .parse()
        .unwrap_or_else(|_| panic!("{what}: {text:?} is no number"));
    let unit = 10f64.powi(-(decimals as i32));
    assert!(
        (printed - value).abs() <= 0.5 * unit * (1.0 + 1e-9),
        "{what}: page {text}, summary {value}"
    );
    assert_eq!(
        text,
        format!("{value:.decimals$}"),
        "{what}: page {text}, summary {value}"
    );
}

/// The scan's page (report/scan_page.rs): its table of lines, row by row and cell by cell,
/// against summary.json's per_line, and the tick counts and durations against scan.csv itself
/// (independent of both: the rows of the line's section in phase "scan", and t = kT).
#[test]
fn the_blade_scans_report_prints_its_summarys_per_line_numbers() {
    let dir = scratch("blade-scan", Scratch::Absent);
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan/blade-scan.toml");
    lieplan_ok(&[
        "scan".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    let page = fs::read_to_string(dir.join("report.html")).unwrap();
    let s: Value = serde_json::from_slice(&fs::read(dir.join("summary.json")).unwrap()).unwrap();
    let csv = fs::read_to_string(dir.join("scan.csv")).unwrap();
    // (t, section, phase) of every tick
    let ticks: Vec<(f64, i64, &str)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.splitn(5, ',').collect();
            (c[1].parse().unwrap(), c[2].parse().unwrap(), c[3])
        })
        .collect();
    assert_eq!(ticks.len() as u64, u(&s["ticks"]));

    let table = between(&page, "<h2>Lines</h2>", "</table>");
    // the first <tr> is the header
    let rows: Vec<Vec<&str>> = table
        .split("<tr>")
        .skip(2)
        .map(|row| {
            row.split("</td>")
                .filter(|c| c.contains("<td"))
                .map(|c| &c[c.find('>').unwrap() + 1..])
                .collect()
        })
        .collect();
    let per_line = s["per_line"].as_array().unwrap();
    assert_eq!(per_line.len() as u64, u(&s["lines"]));
    assert_eq!(rows.len(), per_line.len(), "one row per line");
    let period = f(&s["period_s"]);
    for (i, (cells, l)) in rows.iter().zip(per_line).enumerate() {
        let what = |key: &str| format!("line {i} {key}");
        assert_eq!(cells.len(), 13, "line {i}: {cells:?}");
        assert_eq!(cells[0], i.to_string());
        assert_eq!(u(&l["line"]), i as u64);
        let section = l["section"].as_i64().unwrap();
        assert_eq!(cells[1], section.to_string(), "{}", what("section"));
        let travel = l["travel"].as_i64().unwrap();
        assert_eq!(
            cells[2],
            if travel > 0 { "forward" } else { "reverse" },
            "{}",
            what("direction")
        );
        for (cell, key, decimals) in [
            (3, "surface_length_mm", 3),
            (4, "probe_path_length_mm", 3),
            (5, "coverage", 6),
            (7, "duration_s", 3),
            (8, "velocity_mm_s", 3),
            (9, "speed_scale", 4),
            (10, "max_angular_velocity_deg_s", 3),
        ] {
            assert_fixed(&what(key), cells[cell], f(&l[key]), decimals);
        }
        for (cell, key) in [(11, "track_mm"), (12, "rotary_deg")] {
            match l[key].as_f64() {
                Some(v) => assert_fixed(&what(key), cells[cell], v, 3),
                None => assert_eq!(cells[cell], "-", "{}", what(key)),
            }
        }
        // the ticks: the page's count is the summary's, and scan.csv holds exactly that many
        // rows of the line's section on the scan phase, first_tick..=last_tick
        let n = u(&l["ticks"]);
        assert_eq!(cells[6], n.to_string(), "{}", what("ticks"));
        let (first, last) = (u(&l["first_tick"]) as usize, u(&l["last_tick"]) as usize);
        assert_eq!(n, (last - first + 1) as u64);
        let on_line = ticks
            .iter()
            .filter(|(_, sec, phase)| *sec == section && *phase == "scan")
            .count();
        assert_eq!(on_line as u64, n, "{}", what("rows of scan.csv"));
        assert!(ticks[first..=last]
            .iter()
            .all(|(_, sec, phase)| *sec == section && *phase == "scan"));
        // the duration is the time from its first tick to its last, (last − first)·T; the
        // CSV's t are ryu's text of k·T, so within a few ulps of a number below 1e3
        let duration = f(&l["duration_s"]);
        assert!((duration - (ticks[last].0 - ticks[first].0)).abs() < 1e-9);
        assert!((duration - (last - first) as f64 * period).abs() < 1e-9);
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_rounding_rule_is_significant_digits() {
    // the rule the checks above assume, on values whose rounding is known by hand
    assert_eq!(rounded(1004.9, 6), "1004.9");
    assert_eq!(rounded(0.008298441255541373, 6), "0.00829844");
    assert_eq!(rounded(11.049000000000001, 7), "11.049");
    assert_eq!(rounded(0.04622412623254528, 4), "0.04622");
    assert_eq!(rounded(2.5e-5, 3), "2.5e-5");
    assert_eq!(rounded(150.0, 4), "150");
}
