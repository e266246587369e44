//! The report as a user sees it: headless Chromium opens `report.html`, every image on the
//! page must load (no broken image) with no console error, and a screenshot is saved.
//!
//! The figures need no script (the page's only script is the inlined 3D view); the test opens
//! a copy of the page with a small script injected that, once the page has loaded, writes the
//! state of `document.images` and any error into the DOM, which `--dump-dom` prints.
//!
//! The 3D view (issue 14) is checked the same way, with WebGL through SwiftShader
//! (`--use-angle=swiftshader --enable-unsafe-swiftshader`): once the view is ready the injected
//! script reads the canvas's pixels (their variance: not blank), moves the view to the middle
//! and the last frame as the slider does (the pixels must change), and reports any console
//! error; for the demo, a plan with a robot (`examples/blade-section`) and the blade scan
//! (`examples/blade-scan/blade-scan.toml`). Screenshots of the view at its first and middle
//! frame are kept under `$CARGO_TARGET_TMPDIR/browser/`.
//!
//! Needs Debian's `chromium` (`apt-get install -y chromium`; `.ci/run` installs it). Without
//! it the tests fail with a message saying so, unless `LIEPLAN_SKIP_BROWSER=1` skips them
//! visibly (`common::skip`). The browser
//! is found at `$LIEPLAN_CHROMIUM`, else `/usr/bin/chromium`, else `chromium` or
//! `chromium-browser` on the PATH. Screenshots go to `$CARGO_TARGET_TMPDIR/browser/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use lieplan::io::output::OutputDir;
use lieplan::report::{self, fixture, write_report};

mod common;

/// Longest a browser run may take before it is killed.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(120);

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("LIEPLAN_CHROMIUM") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let fixed = PathBuf::from("/usr/bin/chromium");
    if fixed.is_file() {
        return Some(fixed);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|d| [d.join("chromium"), d.join("chromium-browser")])
        .find(|p| p.is_file())
}

/// The browser, or `None` when the test is skipped visibly (`LIEPLAN_SKIP_BROWSER=1`, see
/// `common::skip`); without it and without a browser the test fails with the fix.
fn chromium_or_skip(test: &str) -> Option<PathBuf> {
    let found = find_chromium();
    if found.is_none() {
        common::skip(
            test,
            "LIEPLAN_SKIP_BROWSER",
            "headless Chromium was not found ($LIEPLAN_CHROMIUM if set, else /usr/bin/chromium, \
             chromium and chromium-browser on the PATH; `apt-get install -y chromium`)",
        );
    }
    found
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("browser")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs Chromium headless with the flags that work here and a fresh profile; returns stdout.
fn run_chromium(chromium: &Path, work: &Path, label: &str, args: &[String]) -> String {
    let profile = work.join(format!("profile-{label}"));
    let _ = std::fs::remove_dir_all(&profile);
    std::fs::create_dir_all(&profile).expect("profile folder");
    let out_path = work.join(format!("chromium-{label}.stdout"));
    let err_path = work.join(format!("chromium-{label}.stderr"));
    let stdout = std::fs::File::create(&out_path).expect("stdout file");
    let stderr = std::fs::File::create(&err_path).expect("stderr file");
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-background-networking",
            "--disable-component-update",
            "--no-first-run",
            "--hide-scrollbars",
            "--timeout=60000",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .stdin(Stdio::null())
        .stdout(stdout)
        .stderr(stderr)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", chromium.display()));
    let start = Instant::now();
    let status = loop {
        match child.try_wait().expect("wait for chromium") {
            Some(status) => break status,
            None if start.elapsed() > BROWSER_TIMEOUT => {
                let _ = child.kill();
                let _ = child.wait();
                panic!(
                    "chromium did not finish within {BROWSER_TIMEOUT:?}; stderr:\n{}",
                    std::fs::read_to_string(&err_path).unwrap_or_default()
                );
            }
            None => std::thread::sleep(Duration::from_millis(50)),
        }
    };
    let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
    assert!(
        status.success(),
        "chromium failed ({status}); stderr:\n{}",
        std::fs::read_to_string(&err_path).unwrap_or_default()
    );
    stdout
}

/// Injected right after `<head>`: records errors and console errors from the start, and on
/// load writes one line about every image into the page.
const CHECK_SCRIPT: &str = r#"<script>
window.__lieplanErrors = [];
window.addEventListener('error', function (e) {
  var what = e.message || ((e.target && (e.target.src || e.target.href)) || e.type);
  window.__lieplanErrors.push('error: ' + what);
}, true);
(function () {
  var original = console.error;
  console.error = function () {
    window.__lieplanErrors.push('console: ' + Array.prototype.join.call(arguments, ' '));
    return original.apply(console, arguments);
  };
})();
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var broken = imgs.filter(function (i) { return !(i.complete && i.naturalWidth > 0); })
                   .map(function (i) { return i.getAttribute('src'); });
  var widths = imgs.map(function (i) { return i.naturalWidth; });
  var out = document.createElement('pre');
  out.id = 'lieplan-check';
  // split so that the script's own text never matches what the test looks for
  out.textContent = 'LIEPLAN-' + 'CHECK images=' + imgs.length + ' broken=' + broken.length +
    ' widths=' + widths.join(',') + ' errors=' + window.__lieplanErrors.length +
    ' detail=' + JSON.stringify({broken: broken, errors: window.__lieplanErrors}) + ' END';
  document.body.appendChild(out);
});
</script>"#;

struct PageCheck {
    images: usize,
    broken: usize,
    widths: Vec<u32>,
    errors: usize,
    line: String,
}

/// The page loads nothing from elsewhere: every script is inline (the 3D view's), no `src` or
/// `href` names a network address.
fn assert_offline(html: &str) {
    let lower = html.to_lowercase();
    assert!(
        !lower.contains("<script src"),
        "a script that is not inline"
    );
    for attr in [
        "src=\"http",
        "href=\"http",
        "src='http",
        "href='http",
        "url(http",
    ] {
        assert!(!lower.contains(attr), "the page loads {attr}…");
    }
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
    let work = scratch("synthetic");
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
    let work = scratch("demo");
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

/// The 3D view's checks: with the `report` feature only (the page has no view without it).
#[cfg(feature = "report")]
mod view3d {
    use super::*;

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
        let Some(chromium) = chromium_or_skip("the_demo_3d_view_draws_and_moves_in_chromium")
        else {
            return;
        };
        let work = scratch("view-demo");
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
        let work = scratch("view-blade-section");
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
        let work = scratch("view-blade-scan");
        let dir = work.join("out");
        let config = example("examples/blade-scan/blade-scan.toml");
        run_cli(&["scan", &config], &dir);
        let check = check_view(&chromium, &dir, &work);
        assert_view_drawn(&check, 2001);
        view_screenshots(&chromium, &dir, &work, "blade-scan");
    }
}
