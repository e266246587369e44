//! The whole `plan` entry on a parsed config: `PlanSetup::new` (fit, section, poses, robot) and
//! `Plan::from_setup` + `Plan::write_into` into a scratch folder that is dropped uncommitted.
//!
//! Input: config text, then optionally a NUL byte and point-file text, which is parsed in
//! memory and given to `PlanSetup::new` as the measured points (the fuzzer never reads files).
//! Work is bounded: plans above 200k ticks (20k with a robot, 2k with auto_slow) are skipped
//! after `Profile::new` says how long they are.
//!
//! Checked: no panic; a successful run writes no NaN or infinity into any file and reports
//! finite numbers; and a dropped run leaves nothing behind (the scratch folder is gone again).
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
    base.join(format!("lieplan-fuzz-plan-{}", std::process::id()))
}

fn finite(what: &str, v: f64) {
    assert!(v.is_finite(), "{what} = {v}");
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
            let text = String::from_utf8_lossy(bytes);
            match parse_points(&text, "<fuzz>", PointFormat::Auto) {
                Ok(set) => Some(set.points),
                Err(_) => return,
            }
        }
        None if config.path.points.is_some() => return, // would read a file
        None => None,
    };
    let Ok(prepared) = PlanSetup::new(&PlanConfig::from_config(config.clone(), file, points))
    else {
        return;
    };
    let cap = match &prepared.robot {
        None => 200_000,
        Some(_) if prepared.auto_slow => 2_000,
        Some(_) => 20_000,
    };
    match Profile::new(prepared.section.length_mm, &prepared.limits) {
        Ok(p) if p.n() > cap => return,
        Ok(p) => {
            finite("profile velocity", p.velocity_mm_s);
            assert!(p.velocity_mm_s <= prepared.limits.max_velocity_mm_s * (1.0 + 1e-9));
            assert!(p.acceleration_mm_s2 <= prepared.limits.max_acceleration_mm_s2 * (1.0 + 1e-9));
        }
        Err(_) => {}
    }
    let dir = scratch();
    let _ = std::fs::remove_dir_all(&dir);
    {
        let Ok(mut out) = OutputDir::new(&dir) else {
            return;
        };
        let written = Plan::from_setup(prepared.clone(), file.to_path_buf())
            .map_err(lieplan::WriteError::from)
            .and_then(|plan| {
                plan.write_into(&mut out, &WriteOptions::default())
                    .map(|_| plan)
            });
        if let Ok(plan) = written {
            let s = plan.summary();
            for (what, v) in [
                ("length_mm", s.length_mm),
                ("duration_s", s.duration_s),
                ("velocity_mm_s", s.velocity_mm_s),
                ("acceleration_mm_s2", s.acceleration_mm_s2),
                ("geodesic_distance_rad", s.geodesic_distance_rad),
            ] {
                finite(what, v);
            }
            for a in &s.analysis {
                finite("rotation_travelled_rad", a.rotation_travelled_rad);
                finite("max_angular_speed_rad_s", a.max_angular_speed_rad_s);
                finite(
                    "max_angular_acceleration_rad_s2",
                    a.max_angular_acceleration_rad_s2,
                );
                finite("max_paper_rate_rad_s", a.max_paper_rate_rad_s);
            }
            for c in s.comparison.values() {
                finite("comparison", c.max_distance_rad);
            }
            // every CSV written so far (still under its temporary name): no NaN, no infinity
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
});
