//! Golden outputs: every CSV and `summary.json` of `lieplan demo`, of `lieplan plan` on every
//! example config and of `lieplan scan` on the example scans (and on examples/blade-scan with an
//! s-curve, tests/data/blade-scan-s-curve.toml, and with the whole-line rule,
//! tests/data/blade-scan-whole-line.toml), byte for byte, against the SHA-256
//! digests in `tests/golden/<case>.sha256` (one line per file: digest, size in bytes, name).
//!
//! The digests were first recorded with the code before the planner core was built (issue
//! "One planner core"); from then on an output changes only in a commit that regenerates them
//! and says which fields changed and why. Regenerate with
//! `LIEPLAN_BLESS=1 cargo test --release --test golden` and read the diff of `tests/golden/`.
//! The report (`report.html`, `figures/`) is not covered here: tests/report.rs and
//! tests/browser.rs check it by content.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use sha2::{Digest, Sha256};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the binary with `args` plus `--out DIR` and returns the folder (one per call: tests
/// run in parallel, two of them on the demo).
fn run(case: &str, args: &[&str]) -> PathBuf {
    static RUNS: AtomicUsize = AtomicUsize::new(0);
    let out = std::env::temp_dir().join(format!(
        "lieplan-golden-{}-{case}-{}",
        std::process::id(),
        RUNS.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = fs::remove_dir_all(&out);
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .current_dir(root())
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the lieplan binary runs");
    assert!(
        o.status.success(),
        "{case}: lieplan {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// `digest size name` for every CSV and JSON file of the folder, sorted by name.
fn digests(dir: &Path) -> String {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".csv") || n.ends_with(".json"))
        .collect();
    names.sort();
    let mut text = String::new();
    for name in names {
        let bytes = fs::read(dir.join(&name)).unwrap();
        let digest = Sha256::digest(&bytes);
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        writeln!(text, "{hex}  {:>10}  {name}", bytes.len()).unwrap();
    }
    text
}

fn check(case: &str, args: &[&str]) {
    let out = run(case, args);
    let got = digests(&out);
    fs::remove_dir_all(&out).unwrap();
    assert!(!got.is_empty(), "{case}: no CSV or JSON written");
    let file = root().join("tests/golden").join(format!("{case}.sha256"));
    if std::env::var("LIEPLAN_BLESS").as_deref() == Ok("1") {
        fs::create_dir_all(file.parent().unwrap()).unwrap();
        fs::write(&file, &got).unwrap();
        eprintln!("LIEPLAN_BLESS=1: wrote {}", file.display());
        return;
    }
    let want = fs::read_to_string(&file).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; record it with LIEPLAN_BLESS=1 cargo test --release --test golden",
            file.display()
        )
    });
    if got != want {
        let lines = |t: &str| t.lines().map(str::to_string).collect::<Vec<_>>();
        let (g, w) = (lines(&got), lines(&want));
        let changed: Vec<_> = g.iter().filter(|l| !w.contains(l)).collect();
        let gone: Vec<_> = w.iter().filter(|l| !g.contains(l)).collect();
        panic!(
            "{case}: the outputs differ from {}\nnow:\n{changed:#?}\nwas:\n{gone:#?}\n\
             If the change is meant, regenerate with LIEPLAN_BLESS=1 cargo test --release --test golden \
             in a commit that says which fields changed and why.",
            file.display()
        );
    }
}

#[test]
fn demo_outputs_are_unchanged() {
    check("demo", &["demo", "--no-report"]);
}

#[test]
fn demo_with_report_writes_the_same_csv_and_summary() {
    // the report is drawn from the same ticks: it must not change a CSV or the summary
    check("demo", &["demo"]);
}

fn example(name: &str) {
    let config = format!("examples/{name}/{name}.toml");
    check(name, &["plan", &config]);
}

#[test]
fn blade_section_outputs_are_unchanged() {
    example("blade-section");
}

#[test]
fn leading_edge_outputs_are_unchanged() {
    example("leading-edge");
}

#[test]
fn cubic_unordered_outputs_are_unchanged() {
    example("cubic-unordered");
}

#[test]
fn line_auto_slow_outputs_are_unchanged() {
    example("line-auto-slow");
}

#[test]
fn blade_section_spikes_outputs_are_unchanged() {
    example("blade-section-spikes");
}

#[test]
fn blade_section_closed_outputs_are_unchanged() {
    example("blade-section-closed");
}

#[test]
fn blade_scan_smoothing_outputs_are_unchanged() {
    check(
        "blade-scan-smoothing",
        &["scan", "examples/blade-scan/blade-scan-smoothing.toml"],
    );
}

#[test]
fn blade_scan_with_an_s_curve_outputs_are_unchanged() {
    // the only golden case with a jerk limit: plan_line's choice between the two rules
    check(
        "blade-scan-s-curve",
        &["scan", "tests/data/blade-scan-s-curve.toml"],
    );
}

#[test]
fn blade_scan_with_the_whole_line_rule_outputs_are_unchanged() {
    // the only golden scan with slowdown = "whole-line": each slowed line uniformly slower
    check(
        "blade-scan-whole-line",
        &["scan", "tests/data/blade-scan-whole-line.toml"],
    );
}

#[test]
fn blade_scan_outputs_are_unchanged() {
    check(
        "blade-scan",
        &["scan", "examples/blade-scan/blade-scan.toml"],
    );
}

#[test]
fn blade_wrap_outputs_are_unchanged() {
    check(
        "blade-wrap",
        &["scan", "examples/blade-wrap/blade-wrap.toml"],
    );
}

#[test]
fn every_example_is_covered() {
    // every config of examples/ (a folder may hold more than one: blade-scan-smoothing)
    let mut names: Vec<String> = fs::read_dir(root().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .flat_map(|dir| fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut golden: Vec<String> = fs::read_dir(root().join("tests/golden"))
        .unwrap()
        .filter_map(|e| {
            let n = e.unwrap().file_name().into_string().unwrap();
            n.strip_suffix(".sha256").map(str::to_string)
        })
        // the demo, and the cases kept in tests/data (blade-scan-s-curve, -whole-line)
        .filter(|n| n != "demo" && !root().join(format!("tests/data/{n}.toml")).is_file())
        .collect();
    golden.sort();
    assert_eq!(names, golden, "every example config has its golden digests");
}
