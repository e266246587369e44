//! The whole `scan` entry: `ScanConfig::parse`, `prepare` (every key check, the point file,
//! one fit per section, the robot) and `Scan::from_setup` + `Scan::write_into` into a scratch folder that is dropped
//! uncommitted.
//!
//! Input: config text, then optionally a NUL byte and the text of a `section,x,y,z` point
//! file, written as `points.csv` beside the config in a scratch folder. The config's
//! `sections.points` is pointed at that file and `sections.files` removed, so the fuzzer never
//! reads anything else. Work is bounded: scans whose lines and moves at full speed would take
//! over 100k ticks (20k with a robot) are skipped after `prepare`.
//!
//! Checked: no panic; every refusal names the config file, a key or the point file; a
//! successful scan reports finite numbers and a coverage of every line, writes no NaN or
//! infinity into scan.csv; and a dropped run leaves nothing behind.
#![no_main]

use std::path::{Path, PathBuf};

use libfuzzer_sys::fuzz_target;
use lieplan::profile::Profile;
use lieplan::testing::output::OutputDir;
use lieplan::WriteOptions;
use lieplan::{Scan, ScanConfig};

fn scratch() -> PathBuf {
    let base = if Path::new("/dev/shm").is_dir() {
        PathBuf::from("/dev/shm")
    } else {
        std::env::temp_dir()
    };
    base.join(format!("lieplan-fuzz-scan-{}", std::process::id()))
}

fn finite(what: &str, v: f64) {
    assert!(v.is_finite(), "{what} = {v}");
}

fuzz_target!(|data: &[u8]| {
    let (config_bytes, points_bytes) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let Ok(text) = std::str::from_utf8(config_bytes) else {
        return;
    };
    let base = scratch();
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).expect("a scratch folder");
    let file = base.join("fuzz.toml");
    let mut config = match ScanConfig::parse(text, &file) {
        Ok(c) => c,
        Err(e) => {
            assert!(e.to_string().contains("fuzz.toml"), "{e}");
            return;
        }
    };
    std::fs::write(base.join("points.csv"), points_bytes).expect("the point file");
    config.sections.points = Some("points.csv".into());
    config.sections.files = None;
    let setup = match config.prepare(&file) {
        Ok(s) => s,
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.contains("fuzz.toml") || m.contains("points.csv") || m.contains("section"),
                "a refusal names nothing: {m}"
            );
            let _ = std::fs::remove_dir_all(&base);
            return;
        }
    };
    // the scan's size at full speed: each line's profile, and one move per line across the
    // points' bounding box and back out along the retract
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    let mut ticks = 0u64;
    for s in &setup.sections {
        for p in &s.points {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        match Profile::new(s.curve.length_mm(), &setup.limits) {
            Ok(p) => ticks = ticks.saturating_add(p.n()),
            Err(_) => ticks = u64::MAX,
        }
    }
    let diagonal: f64 = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    let move_mm = diagonal + 2.0 * setup.retract_mm + 2.0 * setup.probe.standoff_mm.abs();
    match Profile::new(move_mm, &setup.transit_limits) {
        Ok(p) => ticks = ticks.saturating_add(p.n().saturating_mul(setup.sections.len() as u64)),
        Err(_) => ticks = u64::MAX,
    }
    let cap = if setup.robot.is_some() {
        20_000
    } else {
        100_000
    };
    if ticks > cap {
        let _ = std::fs::remove_dir_all(&base);
        return;
    }
    let dir = base.join("out");
    {
        let Ok(mut out) = OutputDir::new(&dir) else {
            let _ = std::fs::remove_dir_all(&base);
            return;
        };
        let written = Scan::from_setup(setup.clone())
            .map_err(lieplan::WriteError::from)
            .and_then(|scan| {
                scan.write_into(&mut out, &WriteOptions::default())
                    .map(|_| scan)
            });
        if let Ok(scan) = written {
            let s = scan.summary();
            assert_eq!(s.lines, setup.sections.len());
            for (what, v) in [
                ("duration_s", s.duration_s),
                ("surface_length_mm", s.surface_length_mm),
                ("probe_path_length_mm", s.probe_path_length_mm),
                ("min_coverage", s.min_coverage),
            ] {
                finite(what, v);
            }
            for entry in std::fs::read_dir(&dir).expect("the run made its folder") {
                let path = entry.expect("a folder entry").path();
                if !path.to_string_lossy().ends_with(".csv.tmp") {
                    continue;
                }
                let text = std::fs::read_to_string(&path).expect("output is UTF-8");
                assert!(
                    !text.contains("NaN") && !text.contains("inf"),
                    "{} holds a non-finite number",
                    path.display()
                );
            }
        }
    }
    assert!(!dir.exists(), "a dropped run leaves nothing behind");
    let _ = std::fs::remove_dir_all(&base);
});
