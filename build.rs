//! With the `report` feature (on by default), installs three.js for the report's 3D view:
//! `npm ci` in `web/` (package.json and package-lock.json pin its version) into
//! `web/node_modules` (ignored by git), only when the lock file changed since the last
//! install, then copies the files `src/report/view3d/page.rs` inlines into `OUT_DIR`.
//! Without npm the build stops with one line saying what to install. Without the feature it
//! does nothing: a library or Python build needs no npm.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The files inlined into report.html: (path under web/, name in OUT_DIR).
const FILES: [(&str, &str); 4] = [
    (
        "node_modules/three/build/three.core.min.js",
        "three.core.min.js",
    ),
    (
        "node_modules/three/build/three.module.min.js",
        "three.module.min.js",
    ),
    (
        "node_modules/three/examples/jsm/controls/OrbitControls.js",
        "OrbitControls.js",
    ),
    ("view.js", "view.js"),
];

fn fail(line: &str) -> ! {
    eprintln!("error: {line}");
    std::process::exit(1);
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_REPORT").is_none() {
        return;
    }
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let web = manifest.join("web");
    for f in ["package.json", "package-lock.json", "view.js"] {
        println!("cargo:rerun-if-changed=web/{f}");
    }
    let lock = std::fs::read(web.join("package-lock.json"))
        .unwrap_or_else(|e| fail(&format!("web/package-lock.json: {e}")));
    // npm ci writes its own copy of the lock; compare with that to skip a reinstall
    let installed = web.join("node_modules/.package-lock.json");
    let stamp = web.join("node_modules/.lieplan-lock.json");
    let current = std::fs::read(&stamp).ok().as_deref() == Some(lock.as_slice())
        && installed.is_file()
        && FILES.iter().all(|(p, _)| web.join(p).is_file());
    if !current {
        npm_ci(&web);
        if let Err(e) = std::fs::write(&stamp, &lock) {
            fail(&format!("{}: {e}", stamp.display()));
        }
    }
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets it"));
    for (from, to) in FILES {
        let from = web.join(from);
        if let Err(e) = std::fs::copy(&from, out.join(to)) {
            fail(&format!("{}: {e} (run `npm ci` in web/)", from.display()));
        }
    }
}

fn npm_ci(web: &Path) {
    let npm = if cfg!(windows) { "npm.cmd" } else { "npm" };
    let run = Command::new(npm)
        .args([
            "ci",
            "--ignore-scripts",
            "--no-audit",
            "--no-fund",
            "--prefer-offline",
        ])
        .current_dir(web)
        .output();
    match run {
        Ok(o) if o.status.success() => {}
        Ok(o) => fail(&format!(
            "`npm ci` in web/ failed ({}): {} (lieplan's report needs three.js from the npm registry once; or build with --no-default-features --features cli)",
            o.status,
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .find(|l| l.contains("ERR"))
                .unwrap_or("see npm's log")
                .trim()
        )),
        Err(_) => fail(
            "lieplan's report needs node and npm (npm ci in web/): install them (e.g. apt-get install nodejs npm), or build with --no-default-features --features cli",
        ),
    }
}
