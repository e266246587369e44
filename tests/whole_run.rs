//! A folder of one whole run read back (`RunFolder`, `src/io/output/run.rs`): a folder
//! `lieplan plan` or `lieplan scan` wrote opens, with its kind and the verdict of its
//! `summary.json`; every way a folder stops being that run is refused by name, each made to
//! happen here on a copy of a planned folder: no manifest, a temporary file listed (a run in
//! progress or killed), a name listed without a digest, `summary.json` not listed, a file
//! missing, a byte changed, a byte added, a byte cut, a link or a FIFO at a file's name, a
//! link where `figures/` goes, a summary of another layout's version (with its digest made to
//! match), and a file changed after the folder was opened (read checks again).

use std::fs;
use std::path::{Path, PathBuf};

use lieplan::{RunFolder, RunFolderError, RunKind};

mod common;
use common::{lieplan_ok, scratch, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `from` copied to `to`, recursively (regular files and folders only).
fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).expect("a copy's folder");
    for entry in fs::read_dir(from).expect("the folder") {
        let entry = entry.expect("an entry");
        let (src, dst) = (entry.path(), to.join(entry.file_name()));
        if entry.file_type().expect("a type").is_dir() {
            copy_tree(&src, &dst);
        } else {
            fs::copy(&src, &dst).expect("a copy");
        }
    }
}

/// examples/blade-section planned into a scratch folder.
fn planned(name: &str) -> PathBuf {
    let out = scratch(name, Scratch::Absent);
    lieplan_ok(&[
        "plan".as_ref(),
        root()
            .join("examples/blade-section/blade-section.toml")
            .as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    out
}

/// The manifest's text with `edit` applied.
fn edit_manifest(dir: &Path, edit: impl FnOnce(String) -> String) {
    let path = dir.join(".lieplan-files");
    let text = fs::read_to_string(&path).expect("the manifest");
    fs::write(&path, edit(text)).expect("the manifest written");
}

#[test]
fn a_planned_folder_opens_with_its_kind_and_verdict_and_reads_as_written() {
    let dir = planned("plan");
    let run = RunFolder::open(&dir).expect("a whole run");
    assert_eq!(run.kind(), RunKind::Plan);
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        serde_json::to_value(run.verdict()).unwrap(),
        summary["verdict"]
    );
    for name in ["joints.csv", "summary.json", "config.toml", "report.html"] {
        assert!(run.has(name), "{name}");
        assert_eq!(run.read(name).unwrap(), fs::read(dir.join(name)).unwrap());
    }
    assert!(run.names().any(|n| n.starts_with("figures/")));
    // a name the run did not write is not read, even if it is there
    fs::write(dir.join("notes.txt"), "mine").unwrap();
    assert!(matches!(
        run.read("notes.txt"),
        Err(RunFolderError::NotListed { .. })
    ));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_scanned_folder_opens_as_a_scan() {
    let out = scratch("scan", Scratch::Absent);
    lieplan_ok(&[
        "scan".as_ref(),
        root()
            .join("examples/blade-scan/blade-scan.toml")
            .as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let run = RunFolder::open(&out).expect("a whole run");
    assert_eq!(run.kind(), RunKind::Scan);
    assert!(run.has("scan.csv"));
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn every_way_a_folder_stops_being_its_run_is_refused_by_name() {
    let pristine = planned("pristine");
    let outside = scratch("outside", Scratch::Empty);
    type Spoil = Box<dyn Fn(&Path)>;
    let cases: Vec<(&str, Spoil, &str)> = vec![
        (
            "no-manifest",
            Box::new(|d| fs::remove_file(d.join(".lieplan-files")).unwrap()),
            "no .lieplan-files",
        ),
        (
            "temp-listed",
            Box::new(|d| {
                edit_manifest(d, |t| {
                    t + "temp\t4242\t.lieplan-0123456789abcdef0123456789abcdef-joints.csv.tmp\n"
                })
            }),
            "lists 1 temporary file(s)",
        ),
        (
            "older-name",
            Box::new(|d| {
                fs::write(d.join("old.csv"), "x").unwrap();
                edit_manifest(d, |t| t + "old.csv\n");
            }),
            "old.csv: listed by a lieplan too old",
        ),
        (
            "summary-unlisted",
            Box::new(|d| {
                edit_manifest(d, |t| {
                    t.lines()
                        .filter(|l| !l.ends_with("\tsummary.json"))
                        .map(|l| format!("{l}\n"))
                        .collect()
                })
            }),
            "summary.json: not listed in .lieplan-files",
        ),
        (
            "missing",
            Box::new(|d| fs::remove_file(d.join("joints.csv")).unwrap()),
            "joints.csv: listed in .lieplan-files but missing",
        ),
        (
            "byte-changed",
            Box::new(|d| {
                let mut b = fs::read(d.join("joints.csv")).unwrap();
                let last = b.len() - 2;
                b[last] = if b[last] == b'1' { b'2' } else { b'1' };
                fs::write(d.join("joints.csv"), b).unwrap();
            }),
            "joints.csv: digest xxh3-128:",
        ),
        (
            "byte-added",
            Box::new(|d| {
                let mut b = fs::read(d.join("joints.csv")).unwrap();
                b.push(b'\n');
                fs::write(d.join("joints.csv"), b).unwrap();
            }),
            "joints.csv: longer than the",
        ),
        (
            "byte-cut",
            Box::new(|d| {
                let b = fs::read(d.join("joints.csv")).unwrap();
                fs::write(d.join("joints.csv"), &b[..b.len() - 1]).unwrap();
            }),
            "bytes against the",
        ),
        (
            "link",
            Box::new({
                let outside = outside.clone();
                move |d: &Path| {
                    // an identical copy outside, linked in: refused, never followed
                    let copy = outside.join("joints.csv");
                    fs::copy(d.join("joints.csv"), &copy).unwrap();
                    fs::remove_file(d.join("joints.csv")).unwrap();
                    std::os::unix::fs::symlink(&copy, d.join("joints.csv")).unwrap();
                }
            }),
            "joints.csv: not a regular file",
        ),
        (
            "fifo",
            Box::new(|d| {
                fs::remove_file(d.join("config.toml")).unwrap();
                let ok = std::process::Command::new("mkfifo")
                    .arg(d.join("config.toml"))
                    .status()
                    .expect("mkfifo runs");
                assert!(ok.success());
            }),
            "config.toml: not a regular file",
        ),
        (
            "figures-link",
            Box::new({
                let outside = outside.clone();
                move |d: &Path| {
                    let copy = outside.join("figures");
                    copy_tree(&d.join("figures"), &copy);
                    fs::remove_dir_all(d.join("figures")).unwrap();
                    std::os::unix::fs::symlink(&copy, d.join("figures")).unwrap();
                }
            }),
            "not a regular file",
        ),
        (
            "other-version",
            Box::new(|d| {
                let path = d.join("summary.json");
                let text = fs::read_to_string(&path).unwrap();
                let head = format!("\"schema_version\": {}", lieplan::summary::SCHEMA_VERSION);
                assert!(text.contains(&head), "{text:.80}");
                let new = text.replacen(&head, "\"schema_version\": 999", 1);
                // the manifest made to match: only the version is wrong
                common::manifest::rewrite(d, "summary.json", new.as_bytes());
            }),
            "summary.json: schema_version 999 is not this lieplan's",
        ),
    ];
    for (name, spoil, expected) in &cases {
        let dir = scratch(&format!("spoilt-{name}"), Scratch::Absent);
        copy_tree(&pristine, &dir);
        // the copy is the run (a folder moved or copied elsewhere is still its run)
        RunFolder::open(&dir).unwrap_or_else(|e| panic!("{name}: the copy: {e}"));
        spoil(&dir);
        let e = RunFolder::open(&dir).expect_err(name).to_string();
        assert!(e.contains(expected), "{name}: {e}");
        assert!(!e.contains('\n'), "{name}: {e}");
        fs::remove_dir_all(&dir).unwrap();
    }
    fs::remove_dir_all(&pristine).unwrap();
    fs::remove_dir_all(&outside).unwrap();
}

#[test]
fn a_file_changed_after_the_folder_was_opened_is_refused_when_read() {
    let dir = planned("changed-later");
    let run = RunFolder::open(&dir).expect("a whole run");
    let text = fs::read_to_string(dir.join("joints.csv")).unwrap();
    fs::write(dir.join("joints.csv"), text.replacen('0', "1", 1)).unwrap();
    let e = run.read("joints.csv").expect_err("changed").to_string();
    assert!(e.contains("joints.csv: digest"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}
