//! What a run's folder carries for a consumer that reads the folder, never the original config
//! (issue 28, "What a run's folder must carry first"): `summary.json`'s `verdict`, the
//! report's banner, equal to the banner drawn in `report.html` and to the verdict the summary's
//! other fields give.

use std::fs;
use std::path::Path;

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
