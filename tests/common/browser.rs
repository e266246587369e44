//! Headless Chromium for the browser tests (`tests/browser.rs`, `tests/browser_view3d.rs`):
//! finding it, running it with a fresh profile and WebGL through SwiftShader, and the script
//! injected into a page to report errors and images.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a browser run may take before it is killed.
pub const BROWSER_TIMEOUT: Duration = Duration::from_secs(120);

pub fn find_chromium() -> Option<PathBuf> {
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
pub fn chromium_or_skip(test: &str) -> Option<PathBuf> {
    let found = find_chromium();
    if found.is_none() {
        super::skip(
            test,
            "LIEPLAN_SKIP_BROWSER",
            "headless Chromium was not found ($LIEPLAN_CHROMIUM if set, else /usr/bin/chromium, \
             chromium and chromium-browser on the PATH; `apt-get install -y chromium`)",
        );
    }
    found
}

/// The browser tests' scratch folder `name`, made empty, one per process: under
/// `target/tmp/browser/`, where README.md says the screenshots land.
pub fn work_folder(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join("browser")
        .join(format!("{name}-{}", std::process::id()));
    super::scratch::fresh(dir, super::Scratch::Empty)
}

/// Runs Chromium headless with the flags that work here and a fresh profile; returns stdout.
pub fn run_chromium(chromium: &Path, work: &Path, label: &str, args: &[String]) -> String {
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
pub const CHECK_SCRIPT: &str = r#"<script>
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

/// The page loads nothing from elsewhere: every script is inline (the 3D view's), no `src` or
/// `href` names a network address.
pub fn assert_offline(html: &str) {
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
