//! A folder describes one run: planning into a folder that holds an earlier run
//! removes that run's files this run does not write (by the folder's manifest, once the new
//! files are in place), never a file lieplan did not write, and trusts its manifest no further
//! than a plain file inside the folder.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

mod common;
use common::{lieplan, scratch, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every file under `dir`, relative, the manifest included.
fn files(dir: &Path) -> BTreeSet<String> {
    fn walk(base: &Path, d: &Path, out: &mut BTreeSet<String>) {
        for e in fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                out.insert(p.strip_prefix(base).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

/// The files the manifest lists.
fn manifest(dir: &Path) -> BTreeSet<String> {
    common::manifest::files(dir).into_iter().collect()
}

/// A plan config of the blade-section example with `compare` replaced.
fn config(dir: &Path, compare: &str) -> PathBuf {
    let example = root().join("examples/blade-section");
    let text = fs::read_to_string(example.join("blade-section.toml")).unwrap();
    let points = example.join("section.csv");
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("compare") {
            out.push_str(&format!("compare = {compare}\n"));
        } else if line.starts_with("points") {
            out.push_str(&format!("points = {:?}\n", points.to_str().unwrap()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    assert!(out.contains("compare = "), "the example compares methods");
    let path = dir.join(format!("plan-{}.toml", compare.len()));
    fs::write(&path, out).unwrap();
    path
}

#[test]
fn a_run_without_the_report_removes_the_earlier_report() {
    let dir = scratch("no-report", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, r#"["geodesic"]"#);
    let cfg = cfg.to_str().unwrap();
    assert!(lieplan(&["plan", cfg, "--out", out.to_str().unwrap()])
        .status
        .success());
    let first = files(&out);
    assert!(first.contains("report.html") && first.iter().any(|f| f.starts_with("figures/")));
    assert!(
        lieplan(&["plan", cfg, "--out", out.to_str().unwrap(), "--no-report"])
            .status
            .success()
    );
    let second = files(&out);
    assert!(!second.contains("report.html"), "{second:?}");
    assert!(
        !out.join("figures").exists(),
        "the emptied figures/ is gone"
    );
    let mut expected: BTreeSet<String> = [
        "trajectory.csv",
        "trajectory-geodesic.csv",
        "joints.csv",
        "summary.json",
        "config.toml",
    ]
    .map(str::to_string)
    .into();
    assert_eq!(
        manifest(&out),
        expected,
        "the manifest lists this run alone"
    );
    expected.insert(".lieplan-files".to_string());
    assert_eq!(second, expected);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_rival_no_longer_compared_loses_its_file_and_a_users_file_stays() {
    let dir = scratch("rival", Scratch::Empty);
    let out = dir.join("out");
    let both = config(&dir, r#"["geodesic", "euler-xyz"]"#);
    let one = config(&dir, r#"["geodesic"]"#);
    let o = out.to_str().unwrap();
    assert!(
        lieplan(&["plan", both.to_str().unwrap(), "--out", o, "--no-report"])
            .status
            .success()
    );
    assert!(out.join("trajectory-euler-xyz.csv").is_file());
    // a file of the user's, and one in a folder of the user's
    fs::write(out.join("notes.txt"), "mine").unwrap();
    fs::create_dir_all(out.join("mine")).unwrap();
    fs::write(out.join("mine/keep.csv"), "mine too").unwrap();
    assert!(
        lieplan(&["plan", one.to_str().unwrap(), "--out", o, "--no-report"])
            .status
            .success()
    );
    assert!(!out.join("trajectory-euler-xyz.csv").exists());
    assert!(out.join("trajectory-geodesic.csv").is_file());
    assert_eq!(fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    assert_eq!(
        fs::read_to_string(out.join("mine/keep.csv")).unwrap(),
        "mine too"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_run_removes_nothing() {
    let dir = scratch("failed", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, r#"["geodesic"]"#);
    let o = out.to_str().unwrap();
    assert!(lieplan(&["plan", cfg.to_str().unwrap(), "--out", o])
        .status
        .success());
    let before: Vec<(String, Vec<u8>)> = files(&out)
        .into_iter()
        .map(|f| {
            let bytes = fs::read(out.join(&f)).unwrap();
            (f, bytes)
        })
        .collect();
    // the same plan refused (an unknown key) into the same folder, without the report
    let bad = dir.join("bad.toml");
    let text = fs::read_to_string(&cfg).unwrap();
    fs::write(&bad, text.replace("[motion]", "[motion]\nspeed = 1.0")).unwrap();
    let r = lieplan(&["plan", bad.to_str().unwrap(), "--out", o, "--no-report"]);
    assert_eq!(r.status.code(), Some(1));
    for (f, bytes) in &before {
        assert_eq!(&fs::read(out.join(f)).unwrap(), bytes, "{f} changed");
    }
    assert_eq!(files(&out).len(), before.len());
    fs::remove_dir_all(&dir).unwrap();
}

/// The manifest is read back, so it is not trusted: names that leave the folder, absolute
/// paths, folders and links are ignored, and only plain files inside are ever removed.
#[test]
fn a_tampered_manifest_removes_nothing_outside_the_folder() {
    let dir = scratch("tampered", Scratch::Empty);
    let out = dir.join("out");
    let cfg = config(&dir, r#"["geodesic"]"#);
    let o = out.to_str().unwrap();
    assert!(
        lieplan(&["plan", cfg.to_str().unwrap(), "--out", o, "--no-report"])
            .status
            .success()
    );
    let outside = dir.join("outside.txt");
    fs::write(&outside, "not lieplan's").unwrap();
    fs::create_dir_all(out.join("afolder")).unwrap();
    fs::write(out.join("afolder/inner.txt"), "x").unwrap();
    let linked = dir.join("linked.txt");
    fs::write(&linked, "the link's target").unwrap();
    std::os::unix::fs::symlink(&linked, out.join("link.csv")).unwrap();
    let linked_dir = dir.join("linked-dir");
    fs::create_dir_all(&linked_dir).unwrap();
    fs::write(linked_dir.join("deep.csv"), "behind a link").unwrap();
    std::os::unix::fs::symlink(&linked_dir, out.join("ldir")).unwrap();
    let mut m = fs::read_to_string(out.join(".lieplan-files")).unwrap();
    for name in [
        "../outside.txt".to_string(),
        outside.to_str().unwrap().to_string(),
        "afolder".to_string(),
        "link.csv".to_string(),
        "ldir/deep.csv".to_string(),
        "./afolder/inner.txt".to_string(),
        ".lieplan-files".to_string(),
    ] {
        m.push_str(&name);
        m.push('\n');
    }
    fs::write(out.join(".lieplan-files"), m).unwrap();
    assert!(
        lieplan(&["plan", cfg.to_str().unwrap(), "--out", o, "--no-report"])
            .status
            .success()
    );
    assert_eq!(fs::read_to_string(&outside).unwrap(), "not lieplan's");
    assert!(out.join("afolder/inner.txt").is_file());
    assert_eq!(fs::read_to_string(&linked).unwrap(), "the link's target");
    assert!(fs::symlink_metadata(out.join("link.csv")).is_ok());
    assert!(linked_dir.join("deep.csv").is_file());
    assert!(out.join(".lieplan-files").is_file());
    // and the manifest now lists this run's files only
    assert_eq!(
        manifest(&out),
        [
            "config.toml",
            "joints.csv",
            "summary.json",
            "trajectory-geodesic.csv",
            "trajectory.csv"
        ]
        .map(str::to_string)
        .into()
    );
    fs::remove_dir_all(&dir).unwrap();
}
