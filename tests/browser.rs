//! The report as a user sees it: headless Chromium opens `report.html`, every image on the
//! page must load (no broken image) with no console error, and a screenshot is saved.
//!
//! The figures need no script (the page's only script is the inlined 3D view); the test opens
//! a copy of the page with a small script injected that, once the page has loaded, writes the
//! state of `document.images` and any error into the DOM, which `--dump-dom` prints.
//!
//! The 3D view is checked in `tests/browser_view3d.rs`; the helpers are `common/browser.rs`.
//!
//! Needs Debian's `chromium` (`apt-get install -y chromium`; `.ci/run` installs it). Without
//! it the tests fail with a message saying so, unless `LIEPLAN_SKIP_BROWSER=1` skips them
//! visibly (`common::skip`). The browser
//! is found at `$LIEPLAN_CHROMIUM`, else `/usr/bin/chromium`, else `chromium` or
//! `chromium-browser` on the PATH. Screenshots go to `$CARGO_TARGET_TMPDIR/browser/`.

use std::path::{Path, PathBuf};
use std::process::Command;

use lieplan::testing::demo::fixture;
use lieplan::testing::output::OutputDir;
use lieplan::testing::report::{self, write_report};

mod common;
use common::browser::*;

struct PageCheck {
    images: usize,
    broken: usize,
    widths: Vec<u32>,
    errors: usize,
    line: String,
}

/// Opens a copy of `dir/report.html` with the check script and reads its verdict.
fn check_page(chromium: &Path, dir: &Path, work: &Path) -> PageCheck {
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    assert_offline(&html);
    let injected = html.replacen("<head>", &format!("<head>\n{CHECK_SCRIPT}"), 1);
    assert_ne!(injected, html, "report.html has no <head>");
    let copy = dir.join("report-browser-check.html");
    std::fs::write(&copy, injected).expect("check copy");
    let url = format!(
        "file://{}",
        copy.canonicalize().expect("absolute path").display()
    );
    let dom = run_chromium(
        chromium,
        work,
        "dump-dom",
        &[
            "--virtual-time-budget=10000".to_string(),
            "--dump-dom".to_string(),
            url,
        ],
    );
    let _ = std::fs::remove_file(&copy);
    let line = dom
        .lines()
        .find(|l| l.contains("LIEPLAN-CHECK images="))
        .unwrap_or_else(|| {
            panic!(
                "the check script did not run; DOM was:\n{}",
                &dom[..dom.len().min(2000)]
            )
        })
        .to_string();
    let field = |name: &str| -> String {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(&format!("{name}=")))
            .unwrap_or("")
            .to_string()
    };
    let num = |name: &str| field(name).parse::<usize>().unwrap_or(usize::MAX);
    PageCheck {
        images: num("images"),
        broken: num("broken"),
        widths: field("widths")
            .split(',')
            .filter_map(|w| w.parse().ok())
            .collect(),
        errors: num("errors"),
        line,
    }
}

/// Saves a 1280 × 4000 screenshot of `dir/report.html` and checks it is a PNG of some size.
fn screenshot(chromium: &Path, dir: &Path, work: &Path, name: &str) -> PathBuf {
    let png = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("browser")
        .join(name);
    let _ = std::fs::remove_file(&png);
    let url = format!(
        "file://{}",
        dir.join("report.html")
            .canonicalize()
            .expect("absolute")
            .display()
    );
    run_chromium(
        chromium,
        work,
        "screenshot",
        &[
            "--virtual-time-budget=10000".to_string(),
            format!("--screenshot={}", png.display()),
            "--window-size=1280,4000".to_string(),
            url,
        ],
    );
    let bytes = std::fs::read(&png).expect("screenshot written");
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
    assert!(
        bytes.len() > 20_000,
        "screenshot of {} bytes looks empty",
        bytes.len()
    );
    eprintln!("screenshot: {}", png.display());
    png
}

fn assert_all_loaded(check: &PageCheck, expected_images: usize) {
    assert_eq!(check.images, expected_images, "{}", check.line);
    assert_eq!(check.broken, 0, "broken images: {}", check.line);
    assert_eq!(check.errors, 0, "errors on the page: {}", check.line);
    assert!(
        check.widths.iter().all(|w| *w == 1000),
        "every figure is 1000 px wide: {}",
        check.line
    );
}

#[test]
fn a_synthetic_report_renders_in_chromium() {
    let Some(chromium) = chromium_or_skip("a_synthetic_report_renders_in_chromium") else {
        return;
    };
    let work = work_folder("synthetic");
    let dir = work.join("out");
    let f = fixture::synthetic(&fixture::SyntheticPlan::demo()).expect("fixture");
    let mut out = OutputDir::new(&dir).expect("output folder");
    let names = write_report(&mut out, &f.input()).expect("report");
    // the files the page links, so that every link resolves too
    for name in &f.files {
        out.write(name, b"placeholder written by tests/browser.rs\n")
            .expect("linked file");
    }
    out.commit().expect("commit");
    let figures = names.iter().filter(|n| n.ends_with(".svg")).count();
    assert_eq!(
        figures,
        report::FIGURE_FILES.len() + report::ROBOT_FIGURE_FILES.len()
    );
    let check = check_page(&chromium, &dir, &work);
    assert_all_loaded(&check, figures);
    screenshot(&chromium, &dir, &work, "synthetic-report.png");
}

#[test]
fn the_demo_report_renders_in_chromium() {
    let Some(chromium) = chromium_or_skip("the_demo_report_renders_in_chromium") else {
        return;
    };
    let work = work_folder("demo");
    let dir = work.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["demo", "--out"])
        .arg(&dir)
        .output()
        .expect("run lieplan demo");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "lieplan demo failed: {}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
    let last = stdout
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("");
    assert!(
        last.trim().ends_with("report.html"),
        "lieplan demo should end by printing the report's path; its last line was {last:?}"
    );
    assert!(
        dir.join("report.html").is_file(),
        "no report.html in {}",
        dir.display()
    );
    let expected = report::FIGURE_FILES.len() + report::ROBOT_FIGURE_FILES.len();
    let check = check_page(&chromium, &dir, &work);
    assert_all_loaded(&check, expected);
    screenshot(&chromium, &dir, &work, "demo-report.png");
}
