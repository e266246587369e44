//! Every file lieplan writes is finite (issue 35): a limit of 1e308 — a user's way of saying
//! "unbounded" — plans, and no figure, table or report carries `NaN` or `inf`. Before, the
//! plots' ranges took in the limit lines at ±1e308, their span overflowed and every point of
//! `figures/scan-axes.svg` and `profile.svg` was drawn at `NaN`; a scan's s-curve jerk of
//! 1e308 overflowed the transits' jerk and was refused as "got inf" without a file or key.
//! A limit beyond the plot's scale is not drawn, and the panel's title says so.
//!
//! Each case runs the binary on an example with one key replaced, then reads every file of
//! the folder: CSV, JSON and SVG whole, report.html without its bundled scripts (three.js
//! holds `isNaN` in its code) but with the 3D view's data, which must parse as JSON.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;
use common::{scratch, Scratch};

fn example(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(rel)
}

/// Runs `command` (plan or scan) on `config` (the example `base` with `from` replaced by
/// `to`, its data files beside it) and returns the output folder.
fn run(name: &str, command: &str, base: &str, edits: &[(&str, &str)]) -> PathBuf {
    let dir = scratch(&format!("finite-{name}"), Scratch::Empty);
    let base = example(base);
    let mut text = fs::read_to_string(&base).expect("the example reads");
    for (from, to) in edits {
        assert!(text.contains(from), "{name}: {from} is in the example");
        text = text.replacen(from, to, 1);
    }
    let folder = base.parent().expect("a folder");
    for entry in fs::read_dir(folder).expect("the example's folder") {
        let p = entry.expect("an entry").path();
        if p.extension().is_some_and(|e| e == "csv") {
            fs::copy(&p, dir.join(p.file_name().expect("a name"))).expect("copy the data");
        }
    }
    let config = dir.join("config.toml");
    fs::write(&config, text).expect("write the config");
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .arg(command)
        .arg(&config)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("the binary runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// The text of report.html without the bundled scripts (`text/plain` blocks and the
/// module), and the 3D view's data block.
fn report_parts(html: &str) -> (String, Option<String>) {
    let mut rest = String::new();
    let mut data = None;
    let mut s = html;
    while let Some(start) = s.find("<script") {
        rest.push_str(&s[..start]);
        let open_end = s[start..].find('>').map_or(s.len(), |i| start + i + 1);
        let close = s[open_end..]
            .find("</script>")
            .map_or(s.len(), |i| open_end + i);
        if s[start..open_end].contains("application/json") {
            data = Some(s[open_end..close].to_string());
        }
        s = &s[(close + "</script>".len()).min(s.len())..];
    }
    rest.push_str(s);
    (rest, data)
}

/// Words that are not a finite number, as Rust's, ryu's and JavaScript's formatting write
/// them.
fn non_finite(text: &str) -> Option<&'static str> {
    let words = text.split(|c: char| !c.is_ascii_alphanumeric());
    for w in words {
        for bad in ["NaN", "nan", "inf", "Infinity", "infinity"] {
            if w == bad {
                return Some(bad);
            }
        }
    }
    None
}

/// Every file of `out`, recursively, is finite; the figures named in `notes` say that a
/// limit is beyond the scale.
fn assert_finite(name: &str, out: &Path, notes: &[&str]) {
    let mut stack = vec![out.to_path_buf()];
    let mut files = 0;
    while let Some(d) = stack.pop() {
        for entry in fs::read_dir(&d).expect("the folder reads") {
            let p = entry.expect("an entry").path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let Some(ext) = p.extension().and_then(|e| e.to_str()) else {
                continue;
            };
            let text = match ext {
                "csv" | "json" | "svg" => fs::read_to_string(&p).expect("text"),
                "html" => {
                    let html = fs::read_to_string(&p).expect("text");
                    let (rest, data) = report_parts(&html);
                    if let Some(data) = data {
                        serde_json::from_str::<serde_json::Value>(&data).unwrap_or_else(|e| {
                            panic!("{name}: the 3D view's data is not JSON: {e}")
                        });
                    }
                    rest
                }
                _ => continue,
            };
            files += 1;
            if let Some(bad) = non_finite(&text) {
                let at = text.find(bad).unwrap_or(0);
                let near = &text[at.saturating_sub(80)..(at + 40).min(text.len())];
                panic!("{name}: {} holds {bad}: …{near}…", p.display());
            }
        }
    }
    assert!(files > 5, "{name}: only {files} files read");
    for figure in notes {
        let svg = fs::read_to_string(out.join("figures").join(figure)).expect("the figure");
        assert!(
            svg.contains("beyond the scale, not drawn: "),
            "{name}: {figure} says which limit it does not draw"
        );
    }
    let _ = fs::remove_dir_all(out.parent().expect("the scratch folder"));
}

/// A case: its name, the edits of the example's text (from, to), and the figures that must
/// say a limit is beyond their scale.
type Case = (
    &'static str,
    &'static [(&'static str, &'static str)],
    &'static [&'static str],
);

#[test]
fn plans_with_limits_of_1e308_write_finite_files() {
    let base = "blade-section/blade-section.toml";
    let cases: [Case; 3] = [
        (
            "plan-velocity",
            &[("max_velocity_mm_s = 100.0", "max_velocity_mm_s = 1e308")],
            &[],
        ),
        (
            "plan-s-curve-acceleration",
            &[(
                "max_acceleration_mm_s2 = 100.0",
                "max_acceleration_mm_s2 = 1e308\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 1000.0",
            )],
            &["profile.svg"],
        ),
        (
            "plan-s-curve-jerk",
            &[(
                "max_acceleration_mm_s2 = 100.0",
                "max_acceleration_mm_s2 = 100.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 1e308",
            )],
            &[],
        ),
    ];
    for (name, edits, notes) in cases {
        let out = run(name, "plan", base, edits);
        assert_finite(name, &out, notes);
    }
    // a robot's joint limits of ±1e308 (the joints' and the speeds' figures drew NaN)
    let robot: [Case; 2] = [
        (
            "plan-joint-speeds",
            &[(
                "\nauto_slow = true",
                "\nauto_slow = true\nmax_joint_velocity_deg_s = [1e308, 1e308, 1e308, 1e308, 1e308, 1e308]",
            )],
            &["joint-velocities.svg"],
        ),
        (
            "plan-joint-limits",
            &[(
                "\nauto_slow = true",
                "\nauto_slow = true\njoint_limits_deg = [[-1e308, 1e308], [-1e308, 1e308], [-1e308, 1e308], [-1e308, 1e308], [-1e308, 1e308], [-1e308, 1e308]]",
            )],
            &["joints.svg"],
        ),
    ];
    for (name, edits, notes) in robot {
        let out = run(name, "plan", "line-auto-slow/line-auto-slow.toml", edits);
        assert_finite(name, &out, notes);
    }
}

#[test]
fn scans_with_limits_of_1e308_write_finite_files() {
    let base = "blade-scan/blade-scan.toml";
    let cases: [Case; 5] = [
        (
            "rotary-velocity",
            &[("max_velocity_deg_s = 30.0", "max_velocity_deg_s = 1e308")],
            &["scan-axes.svg"],
        ),
        (
            "rotary-acceleration",
            &[(
                "max_acceleration_deg_s2 = 90.0",
                "max_acceleration_deg_s2 = 1e308",
            )],
            &[],
        ),
        (
            "track-velocity",
            &[("max_velocity_mm_s = 250.0", "max_velocity_mm_s = 1e308")],
            &["scan-axes.svg"],
        ),
        (
            "track-acceleration",
            &[(
                "max_velocity_mm_s = 250.0\nmax_acceleration_mm_s2 = 500.0",
                "max_velocity_mm_s = 250.0\nmax_acceleration_mm_s2 = 1e308",
            )],
            &[],
        ),
        (
            "s-curve-jerk",
            &[(
                "max_acceleration_mm_s2 = 500.0",
                "max_acceleration_mm_s2 = 500.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 1e308",
            )],
            &[],
        ),
    ];
    for (name, edits, notes) in cases {
        let out = run(name, "scan", base, edits);
        assert_finite(name, &out, notes);
    }
}
