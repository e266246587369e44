//! The report driven from plan inputs: a config (and optionally point-file text
//! after a NUL byte, as for the `plan` target) is planned with the report on, inline, into a
//! scratch folder that is dropped uncommitted.
//!
//! Work is bounded as for `plan` (200k ticks, 20k with a robot, 2k with auto_slow): a plan
//! the profile says is longer is skipped. libFuzzer's `-timeout` catches a report that does not
//! end (the rule of docs/hardening.md: no input makes lieplan run without end).
//!
//! Checked: no panic; on success every figure is a whole SVG (`<svg` … `</svg>`) and the page
//! a whole HTML document, none holds `NaN` or `inf`, and a dropped run leaves nothing behind.
#![no_main]

use std::path::{Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use lieplan::config::Config;
use lieplan::profile::Profile;
use lieplan::testing::output::OutputDir;
use lieplan::testing::planner::PlanSetup;
use lieplan::testing::points::{parse_points, PointFormat};
use lieplan::{Plan, PlanConfig, WriteOptions};

fn scratch() -> PathBuf {
    let base = if Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    base.join(format!("lieplan-fuzz-report-{}", std::process::id()))
}

/// Every file under `dir`, recursively.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a folder of the run") {
        let path = entry.expect("a folder entry").path();
        if path.is_dir() {
            files(&path, out);
        } else {
            out.push(path);
        }
    }
}

/// Whether `word` stands alone in `text` (not inside "information" or "infinite").
fn holds_word(text: &str, word: &str) -> bool {
    let bytes = text.as_bytes();
    text.match_indices(word).any(|(i, _)| {
        let before = i.checked_sub(1).map(|j| bytes[j]);
        let after = bytes.get(i + word.len()).copied();
        !before.is_some_and(|b| b.is_ascii_alphanumeric())
            && !after.is_some_and(|b| b.is_ascii_alphanumeric())
    })
}

fuzz_target!(|data: &[u8]| {
    let (config_bytes, points_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], Some(&data[i + 1..])),
        None => (data, None),
    };
    let Ok(text) = std::str::from_utf8(config_bytes) else {
        return;
    };
    let file = Path::new("fuzz.toml");
    let Ok(config) = Config::parse(text, file) else {
        return;
    };
    let points = match points_bytes {
        Some(bytes) => {
            match parse_points(&String::from_utf8_lossy(bytes), "<fuzz>", PointFormat::Auto) {
                Ok(set) => Some(set.points),
                Err(_) => return,
            }
        }
        None if config.path.points.is_some() => return, // would read a file
        None => None,
    };
    let Ok(prepared) = PlanSetup::new(&PlanConfig::from_config(config, file, points)) else {
        return;
    };
    let cap = match &prepared.robot {
        None => 200_000,
        Some(_) if prepared.auto_slow => 2_000,
        Some(_) => 20_000,
    };
    if matches!(Profile::new(prepared.section.length_mm, &prepared.limits), Ok(p) if p.n() > cap) {
        return;
    }
    let dir = scratch();
    let _ = std::fs::remove_dir_all(&dir);
    {
        let Ok(mut out) = OutputDir::new(&dir) else {
            return;
        };
        let options = WriteOptions {
            report: true,
            writer_threads: false,
            ..WriteOptions::default()
        };
        let written = Plan::from_setup(prepared, file.to_path_buf())
            .map_err(lieplan::WriteError::from)
            .and_then(|plan| plan.write_into(&mut out, &options).map(|_| plan));
        if written.is_ok() {
            let mut all = Vec::new();
            files(&dir, &mut all);
            let mut pages = 0;
            for path in all {
                let name = path.to_string_lossy().into_owned();
                let (svg, html) = (name.contains(".svg"), name.contains(".html"));
                if !(svg || html) {
                    continue;
                }
                let text = std::fs::read_to_string(&path).expect("a report file is UTF-8");
                assert!(
                    !holds_word(&text, "NaN") && !holds_word(&text, "inf"),
                    "{name} holds a non-finite number"
                );
                if svg {
                    assert!(
                        text.starts_with("<svg") && text.trim_end().ends_with("</svg>"),
                        "{name} is not a whole SVG"
                    );
                } else {
                    pages += 1;
                    assert!(
                        text.trim_end().ends_with("</html>"),
                        "{name} is not a whole page"
                    );
                }
            }
            assert_eq!(pages, 1, "one report.html");
        }
    }
    assert!(!dir.exists(), "a dropped run leaves nothing behind");
});
