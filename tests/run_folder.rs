//! What a run's folder carries for a consumer that reads the folder, never the original config
//! (issue 28, "What a run's folder must carry first"): `summary.json`'s `verdict`, the
//! report's banner, equal to the banner drawn in `report.html` and to the verdict the summary's
//! other fields give; and `config.toml`, the resolved config (every default filled in, every
//! input path as opened), listed in the manifest, from which `lieplan plan` / `lieplan scan`
//! run anywhere write the same files byte for byte, `config.toml` included (a fixed point).

use std::fs;
use std::path::{Path, PathBuf};

use lieplan::summary::Verdict;
use serde_json::Value;

mod common;
use common::{lieplan_ok, scratch, Scratch};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The verdict of a folder's `summary.json`, read back as the library's type.
fn summary_verdict(dir: &Path) -> Verdict {
    let text = fs::read_to_string(dir.join("summary.json")).expect("summary.json");
    let json: Value = serde_json::from_str(&text).expect("summary.json is JSON");
    let kind = json["verdict"]["kind"].as_str().expect("verdict.kind");
    assert!(
        ["PASS", "ADJUSTED", "FAIL"].contains(&kind),
        "verdict.kind {kind}"
    );
    serde_json::from_value(json["verdict"].clone()).expect("summary.json's verdict")
}

/// The banner of a folder's `report.html`: its kind and its text (unescaped).
fn banner(dir: &Path) -> (String, String) {
    let html = fs::read_to_string(dir.join("report.html")).expect("report.html");
    let start = html
        .find("<div id=\"verdict\"")
        .expect("the verdict banner");
    let block = &html[start..];
    let block = &block[..block.find("</div>").expect("the banner's end")];
    let between = |open: &str, close: &str| {
        let from = block.find(open).expect(open) + open.len();
        let from = from + block[from..].find('>').expect("a tag's end") + 1;
        let to = from + block[from..].find(close).expect(close);
        block[from..to].to_string()
    };
    let unescape = |t: String| {
        t.replace("&lt;", "<")
            .replace("&gt;", ">")
            .replace("&quot;", "\"")
            .replace("&#39;", "'")
            .replace("&amp;", "&")
    };
    (between("<b", "</b>"), unescape(between("<span", "</span>")))
}

fn assert_banner_is_the_summary_verdict(dir: &Path) {
    let verdict = summary_verdict(dir);
    let (kind, text) = banner(dir);
    assert_eq!(kind, verdict.kind.name(), "the banner's word");
    assert_eq!(text, verdict.binding, "the banner's binding constraint");
}

#[test]
fn a_plans_banner_is_its_summary_verdict_and_what_its_fields_give() {
    let config = root().join("examples/blade-section/blade-section.toml");
    let out = scratch("plan-verdict", Scratch::Absent);
    lieplan_ok(&[
        "plan".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_banner_is_the_summary_verdict(&out);
    let plan =
        lieplan::Plan::new(&lieplan::PlanConfig::read(&config).expect("config")).expect("plan");
    assert_eq!(summary_verdict(&out), plan.summary().verdict);
    assert_eq!(summary_verdict(&out), plan.summary().computed_verdict());
    fs::remove_dir_all(&out).expect("clean up");
}

#[test]
fn a_scans_banner_is_its_summary_verdict_and_what_its_fields_give() {
    let config = root().join("examples/blade-scan/blade-scan.toml");
    let out = scratch("scan-verdict", Scratch::Absent);
    lieplan_ok(&[
        "scan".as_ref(),
        config.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert_banner_is_the_summary_verdict(&out);
    let scan =
        lieplan::Scan::new(&lieplan::ScanConfig::read(&config).expect("config")).expect("scan");
    let verdict = summary_verdict(&out);
    assert_eq!(
        verdict.kind.name(),
        "ADJUSTED",
        "the example slows lines down"
    );
    assert_eq!(verdict, scan.summary().verdict);
    assert_eq!(verdict, scan.summary().computed_verdict());
    fs::remove_dir_all(&out).expect("clean up");
}

/// Runs `lieplan command config --out DIR` from `cwd` into a fresh scratch folder `name`.
fn run_in(cwd: &Path, command: &str, config: &Path, name: &str) -> PathBuf {
    let out = scratch(name, Scratch::Absent);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .current_dir(cwd)
        .arg(command)
        .arg(config)
        .arg("--out")
        .arg(&out)
        .args((command == "plan").then_some("--no-report"))
        .output()
        .expect("the lieplan binary runs");
    assert!(
        run.status.success(),
        "lieplan {command} {}: {}",
        config.display(),
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

/// The files a folder's manifest lists.
fn listed(dir: &Path) -> Vec<String> {
    let mut files = common::manifest::files(dir);
    files.sort();
    files
}

/// Runs `command` on `config` (relative to the repository, from the repository), then on the
/// written `config.toml` from another folder: both folders list the same files, each
/// byte-identical, `config.toml` included (a scan's `report.html`, whose title names the config
/// it was run from, aside).
fn replans_from_its_config_toml(command: &str, config: &str, name: &str) {
    let first = run_in(root(), command, Path::new(config), &format!("{name}-1"));
    let files = listed(&first);
    assert!(
        files.iter().any(|f| f == "config.toml"),
        "the manifest lists config.toml: {files:?}"
    );
    let text = fs::read_to_string(first.join("config.toml")).expect("config.toml");
    assert!(
        text.contains(&format!("\"{}", root().display())),
        "the input paths are absolute:\n{text}"
    );
    let elsewhere = std::env::temp_dir();
    let second = run_in(
        &elsewhere,
        command,
        &first.join("config.toml"),
        &format!("{name}-2"),
    );
    assert_eq!(listed(&second), files);
    for f in files.iter().filter(|f| *f != "report.html") {
        assert!(
            fs::read(first.join(f)).expect(f) == fs::read(second.join(f)).expect(f),
            "{f} differs when planned again from {}/config.toml",
            first.display()
        );
    }
    for dir in [first, second] {
        fs::remove_dir_all(dir).expect("clean up");
    }
}

#[test]
fn a_plan_planned_again_from_its_config_toml_writes_the_same_files() {
    replans_from_its_config_toml(
        "plan",
        "examples/blade-section/blade-section.toml",
        "plan-again",
    );
}

#[test]
fn a_scan_scanned_again_from_its_config_toml_writes_the_same_files() {
    replans_from_its_config_toml("scan", "examples/blade-scan/blade-scan.toml", "scan-again");
}

#[test]
fn config_toml_fills_in_a_default_the_input_left_out() {
    // examples/blade-scan/blade-scan.toml gives no motion.profile and no transitions.max_jerk;
    // its robot no singularity threshold
    let input = fs::read_to_string(root().join("examples/blade-scan/blade-scan.toml")).unwrap();
    assert!(!input.contains("profile") && !input.contains("singularity_threshold_deg"));
    let out = run_in(
        root(),
        "scan",
        Path::new("examples/blade-scan/blade-scan.toml"),
        "scan-defaults",
    );
    let text = fs::read_to_string(out.join("config.toml")).expect("config.toml");
    let config: toml::Table = text.parse().expect("config.toml is TOML");
    assert_eq!(config["motion"]["profile"].as_str(), Some("trapezoid"));
    assert_eq!(config["motion"]["slowdown"].as_str(), Some("local"));
    assert_eq!(
        config["robot"]["singularity_threshold_deg"].as_float(),
        Some(5.0)
    );
    let points = config["sections"]["points"]
        .as_str()
        .expect("sections.points");
    assert_eq!(
        Path::new(points),
        root().join("examples/blade-scan/blade.csv").as_path()
    );
    fs::remove_dir_all(out).expect("clean up");
}
