//! What a streamer sends, read from a run's folder (`stream::setpoints`, `src/stream/setpoints.rs`):
//! every tick of `joints.csv` (a plan) or `scan.csv` (a scan: with the track and the rotary),
//! the joints in degrees, checked against the tables as written; and the refusals: a FAIL
//! verdict (summary.json edited, its digest made to match, so that only the verdict is
//! wrong), a plan without a robot, a run written as Parquet, a folder that is not one run.

use std::fs;
use std::path::{Path, PathBuf};

use lieplan::stream::setpoints::{Setpoints, SetpointsError};
use lieplan::RunFolder;

mod common;
use common::{lieplan_ok, scratch, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn run(command: &str, config: &str, name: &str, extra: &[&str]) -> PathBuf {
    let out = scratch(name, Scratch::Absent);
    let mut args: Vec<std::ffi::OsString> = vec![
        command.into(),
        root().join(config).into_os_string(),
        "--out".into(),
        out.clone().into_os_string(),
    ];
    args.extend(extra.iter().map(|a| a.into()));
    lieplan_ok(&args);
    out
}

/// The table's rows as maps of column to text.
fn rows(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = fs::read_to_string(path).expect("the table");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let body = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, body)
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).expect(name)
}

#[test]
fn a_plans_setpoints_are_its_joints_in_degrees_at_every_tick() {
    let dir = run(
        "plan",
        "examples/blade-section/blade-section.toml",
        "plan",
        &[],
    );
    let s = Setpoints::of_folder(&RunFolder::open(&dir).expect("a run")).expect("setpoints");
    let (header, body) = rows(&dir.join("joints.csv"));
    assert_eq!(s.ticks.len(), body.len());
    assert_eq!(s.period_s, 0.001);
    for (k, (tick, row)) in s.ticks.iter().zip(&body).enumerate() {
        for j in 0..6 {
            let rad: f64 = row[column(&header, &format!("q{}", j + 1))]
                .parse()
                .unwrap();
            // the one conversion: exactly to_degrees of the written value
            assert_eq!(tick.joints_deg[j], rad.to_degrees(), "tick {k} q{}", j + 1);
        }
        assert_eq!((tick.track_mm, tick.rotary_deg), (None, None));
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scans_setpoints_carry_the_track_and_the_rotary() {
    let dir = run("scan", "examples/blade-scan/blade-scan.toml", "scan", &[]);
    let s = Setpoints::of_folder(&RunFolder::open(&dir).expect("a run")).expect("setpoints");
    let (header, body) = rows(&dir.join("scan.csv"));
    assert_eq!(s.ticks.len(), body.len());
    let (track, rotary, q1) = (
        column(&header, "track_mm"),
        column(&header, "rotary_deg"),
        column(&header, "q1"),
    );
    for (tick, row) in s.ticks.iter().zip(&body).step_by(97) {
        assert_eq!(tick.track_mm, Some(row[track].parse().unwrap()));
        assert_eq!(tick.rotary_deg, Some(row[rotary].parse().unwrap()));
        assert_eq!(
            tick.joints_deg[0],
            row[q1].parse::<f64>().unwrap().to_degrees()
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_whose_verdict_is_fail_is_refused_naming_its_binding_constraint() {
    let dir = run(
        "plan",
        "examples/blade-section/blade-section.toml",
        "fail",
        &[],
    );
    let text = fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    json["verdict"] =
        serde_json::json!({"kind": "FAIL", "binding": "12 ticks beyond a joint limit"});
    common::manifest::rewrite(
        &dir,
        "summary.json",
        serde_json::to_string_pretty(&json).unwrap().as_bytes(),
    );
    let folder = RunFolder::open(&dir).expect("still one whole run");
    let e = Setpoints::of_folder(&folder).expect_err("FAIL");
    assert!(matches!(e, SetpointsError::Failed { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("verdict is FAIL (12 ticks beyond a joint limit)"),
        "{e}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn runs_without_joints_or_as_parquet_or_not_whole_are_refused() {
    let dir = run(
        "plan",
        "examples/leading-edge/leading-edge.toml",
        "no-robot",
        &[],
    );
    let e = Setpoints::of_folder(&RunFolder::open(&dir).expect("a run")).expect_err("no robot");
    assert!(
        e.to_string()
            .contains("a plan without a robot writes no joints.csv"),
        "{e}"
    );
    fs::remove_dir_all(&dir).unwrap();

    let dir = run(
        "plan",
        "examples/blade-section/blade-section.toml",
        "parquet",
        &["--format", "parquet"],
    );
    let e = Setpoints::of_folder(&RunFolder::open(&dir).expect("a run")).expect_err("parquet");
    assert!(
        e.to_string()
            .contains("joints.parquet: lieplan streams from CSV tables"),
        "{e}"
    );
    // a changed table: the folder is not its run
    let _ = fs::remove_file(dir.join("joints.parquet"));
    let e = RunFolder::open(&dir).expect_err("missing");
    assert!(
        e.to_string()
            .contains("joints.parquet: listed in .lieplan-files but missing"),
        "{e}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_table_whose_ticks_are_not_every_tick_or_not_finite_is_refused_by_line() {
    let dir = run(
        "plan",
        "examples/blade-section/blade-section.toml",
        "rows",
        &[],
    );
    let text = fs::read_to_string(dir.join("joints.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    for (name, edited, expected) in [
        (
            "a tick left out",
            [&lines[..3], &lines[4..]]
                .concat()
                .iter()
                .map(|l| l.to_string())
                .collect::<Vec<String>>(),
            "line 4: k = \"3\", not 2",
        ),
        (
            "a NaN",
            {
                let mut v: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
                let mut fields: Vec<&str> = lines[5].split(',').collect();
                fields[2] = "NaN"; // k, t, q1
                v[5] = fields.join(",");
                v
            },
            "line 6: q1 = \"NaN\" is not a finite number",
        ),
    ] {
        let mut bytes = edited.join("\n");
        bytes.push('\n');
        common::manifest::rewrite(&dir, "joints.csv", bytes.as_bytes());
        let folder = RunFolder::open(&dir).expect("one whole run");
        let e = Setpoints::of_folder(&folder).expect_err(name).to_string();
        assert!(
            e.contains("joints.csv: ") && e.contains(expected),
            "{name}: {e}"
        );
    }
    fs::remove_dir_all(&dir).unwrap();
}
