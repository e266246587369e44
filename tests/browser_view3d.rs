//! The report's 3D view (docs/report.md) as a user sees it, in headless Chromium with WebGL through
//! SwiftShader (`--use-angle=swiftshader --enable-unsafe-swiftshader`): once the view is ready
//! an injected script reads the canvas's pixels (their variance: not blank), moves the view to
//! the middle and the last frame as the slider does (the pixels must change), and reports any
//! console error; for the demo, a plan with a robot (`examples/blade-section`) and the blade
//! scan (`examples/blade-scan/blade-scan.toml`). Screenshots of the view at its first and
//! middle frame are kept under `$CARGO_TARGET_TMPDIR/browser/`. Needs Chromium as
//! `tests/browser.rs` does (`LIEPLAN_SKIP_BROWSER=1` skips visibly); with the `report`
//! feature only (the page has no view without it).
#![cfg(feature = "report")]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

mod common;
use common::browser::*;

/// Injected after `<head>` with [`CHECK_SCRIPT`]: once the 3D view is ready, measures the
/// canvas (luminance variance, not blank), moves to the middle and to the last frame as the
/// slider does and counts the pixels that changed, and writes one line into the page.
const VIEW_CHECK_SCRIPT: &str = r#"<script>
(function () {
  function pixels(canvas) {
    var c = document.createElement('canvas');
    c.width = canvas.width; c.height = canvas.height;
    var x = c.getContext('2d');
    x.drawImage(canvas, 0, 0);
    return x.getImageData(0, 0, c.width, c.height).data;
  }
  function variance(d) {
    var n = d.length / 4, s = 0, s2 = 0;
    for (var i = 0; i < d.length; i += 4) {
      var l = 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
      s += l; s2 += l * l;
    }
    return s2 / n - (s / n) * (s / n);
  }
  function changed(a, b) {
    var c = 0;
    for (var i = 0; i < a.length; i += 4) {
      if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) c++;
    }
    return c / (a.length / 4);
  }
  function report(text) {
    var out = document.createElement('pre');
    out.textContent = 'LIEPLAN-' + 'VIEW ' + text + ' errors=' + window.__lieplanErrors.length +
      ' detail=' + JSON.stringify(window.__lieplanErrors) + ' END';
    document.body.appendChild(out);
  }
  document.addEventListener('lieplan-view-ready', function () {
    try {
      var v = window.lieplanView;
      var ready_ms = performance.now();
      v.setFrame(0);
      var a = pixels(v.canvas);
      var slider = document.querySelector('#view3d .v3-slider');
      slider.value = String(Math.floor(v.frames / 2));
      slider.dispatchEvent(new Event('input'));
      var b = pixels(v.canvas);
      slider.value = String(v.frames - 1);
      slider.dispatchEvent(new Event('input'));
      var c = pixels(v.canvas);
      report('ready=1 frames=' + v.frames + ' width=' + v.canvas.width + ' height=' + v.canvas.height +
        ' variance=' + variance(a).toFixed(2) + ' changed_middle=' + changed(a, b).toFixed(5) +
        ' changed_last=' + changed(a, c).toFixed(5) + ' ready_ms=' + ready_ms.toFixed(0));
    } catch (e) {
      window.__lieplanErrors.push('check: ' + e);
      report('ready=0');
    }
  });
  window.addEventListener('load', function () {
    setTimeout(function () {
      if (!window.lieplanView) report('ready=0 text=' + JSON.stringify(
        (document.querySelector('#view3d .v3-canvas') || {}).textContent || ''));
    }, 8000);
  });
})();
</script>"#;

/// Shows the middle frame once the view is ready, for the second screenshot.
const MIDDLE_FRAME_SCRIPT: &str = r#"<script>
document.addEventListener('lieplan-view-ready', function () {
  window.lieplanView.setFrame(Math.floor(window.lieplanView.frames / 2));
});
</script>"#;

/// What the view check found.
#[derive(Debug)]
struct ViewCheck {
    frames: usize,
    variance: f64,
    changed_middle: f64,
    changed_last: f64,
    errors: usize,
    line: String,
}

/// Opens a copy of `dir/report.html` with both check scripts; reads the view's line.
fn check_view(chromium: &Path, dir: &Path, work: &Path) -> ViewCheck {
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    assert_offline(&html);
    assert!(html.contains("id=\"view3d\""), "no 3D view in the page");
    let injected = html.replacen(
        "<head>",
        &format!("<head>\n{CHECK_SCRIPT}\n{VIEW_CHECK_SCRIPT}"),
        1,
    );
    let copy = dir.join("report-view-check.html");
    std::fs::write(&copy, injected).expect("check copy");
    let url = format!(
        "file://{}",
        copy.canonicalize().expect("absolute path").display()
    );
    let started = Instant::now();
    let dom = run_chromium(
        chromium,
        work,
        "view-dom",
        &[
            "--virtual-time-budget=20000".to_string(),
            "--window-size=1280,1400".to_string(),
            "--dump-dom".to_string(),
            url,
        ],
    );
    eprintln!(
        "3D view check of {} ({} bytes): chromium ran {:.2} s",
        dir.display(),
        html.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_file(&copy);
    let start = dom.find("LIEPLAN-VIEW ").unwrap_or_else(|| {
        panic!(
            "the view check did not run; DOM ends:\n{}",
            &dom[dom.len().saturating_sub(3000)..]
        )
    });
    let line = dom[start..]
        .split(" END")
        .next()
        .unwrap_or_default()
        .to_string();
    eprintln!("{line}");
    let field = |name: &str| -> String {
        line.split_whitespace()
            .find_map(|w| w.strip_prefix(&format!("{name}=")))
            .unwrap_or("")
            .to_string()
    };
    assert_eq!(field("ready"), "1", "the 3D view did not start: {line}");
    let num = |name: &str| field(name).parse::<f64>().unwrap_or(f64::NAN);
    ViewCheck {
        frames: num("frames") as usize,
        variance: num("variance"),
        changed_middle: num("changed_middle"),
        changed_last: num("changed_last"),
        errors: field("errors").parse().unwrap_or(usize::MAX),
        line,
    }
}

/// Screenshots of the page's top (the verdict and the 3D view) at the first and the middle
/// frame; they must differ.
fn view_screenshots(chromium: &Path, dir: &Path, work: &Path, name: &str) {
    let html = std::fs::read_to_string(dir.join("report.html")).expect("report.html");
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("browser");
    let mut pngs = Vec::new();
    for (label, script) in [("first", ""), ("middle", MIDDLE_FRAME_SCRIPT)] {
        let page = dir.join(format!("report-view-{label}.html"));
        std::fs::write(
            &page,
            html.replacen("<head>", &format!("<head>\n{script}"), 1),
        )
        .expect("screenshot copy");
        let png = shots.join(format!("{name}-view-{label}.png"));
        let _ = std::fs::remove_file(&png);
        run_chromium(
            chromium,
            work,
            &format!("view-{label}"),
            &[
                "--virtual-time-budget=20000".to_string(),
                format!("--screenshot={}", png.display()),
                "--window-size=1280,1400".to_string(),
                format!(
                    "file://{}",
                    page.canonicalize().expect("absolute").display()
                ),
            ],
        );
        let _ = std::fs::remove_file(&page);
        let bytes = std::fs::read(&png).expect("screenshot written");
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG");
        eprintln!("screenshot: {}", png.display());
        pngs.push(bytes);
    }
    assert_ne!(pngs[0], pngs[1], "the middle frame looks like the first");
}

fn assert_view_drawn(check: &ViewCheck, max_frames: usize) {
    assert_eq!(check.errors, 0, "errors on the page: {}", check.line);
    assert!(
        check.frames >= 2 && check.frames <= max_frames,
        "{}",
        check.line
    );
    assert!(
        check.variance > 50.0,
        "the canvas looks blank: {}",
        check.line
    );
    assert!(
        check.changed_middle > 0.001 && check.changed_last > 0.001,
        "moving the slider does not change the picture: {}",
        check.line
    );
}

fn run_cli(args: &[&str], dir: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(args)
        .arg("--out")
        .arg(dir)
        .output()
        .expect("run lieplan");
    assert!(
        run.status.success(),
        "lieplan {args:?} failed: {}\n{}",
        run.status,
        String::from_utf8_lossy(&run.stderr)
    );
}

fn example(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .display()
        .to_string()
}

#[test]
fn the_demo_3d_view_draws_and_moves_in_chromium() {
    let Some(chromium) = chromium_or_skip("the_demo_3d_view_draws_and_moves_in_chromium") else {
        return;
    };
    let work = work_folder("view-demo");
    let dir = work.join("out");
    run_cli(&["demo"], &dir);
    let check = check_view(&chromium, &dir, &work);
    assert_view_drawn(&check, 2001);
    view_screenshots(&chromium, &dir, &work, "demo");
}

#[test]
fn a_robot_plan_3d_view_draws_and_moves_in_chromium() {
    let Some(chromium) = chromium_or_skip("a_robot_plan_3d_view_draws_and_moves_in_chromium")
    else {
        return;
    };
    let work = work_folder("view-blade-section");
    let dir = work.join("out");
    let config = example("examples/blade-section/blade-section.toml");
    run_cli(&["plan", &config], &dir);
    let check = check_view(&chromium, &dir, &work);
    assert_view_drawn(&check, 2001);
    view_screenshots(&chromium, &dir, &work, "blade-section");
}

#[test]
fn the_blade_scan_3d_view_draws_and_moves_in_chromium() {
    let Some(chromium) = chromium_or_skip("the_blade_scan_3d_view_draws_and_moves_in_chromium")
    else {
        return;
    };
    let work = work_folder("view-blade-scan");
    let dir = work.join("out");
    let config = example("examples/blade-scan/blade-scan.toml");
    run_cli(&["scan", &config], &dir);
    let check = check_view(&chromium, &dir, &work);
    assert_view_drawn(&check, 2001);
    view_screenshots(&chromium, &dir, &work, "blade-scan");
}
