//! The config parser on arbitrary text, then every key check that needs no file: it must never
//! panic, and every refusal names the file.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use lieplan::config::{Config, KeyErrors};
use lieplan::testing::robot::Robot;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let file = Path::new("fuzz.toml");
    let config = match Config::parse(text, file) {
        Ok(c) => c,
        Err(e) => {
            assert!(e.to_string().starts_with("fuzz.toml:"), "{e}");
            return;
        }
    };
    let errors = KeyErrors { file };
    if let Ok(limits) = config.motion.limits(&errors) {
        assert!(limits.period_s > 0.0 && limits.period_s.is_finite());
        // the tick-limit refusal must come before any allocation, whatever the length
        for length_mm in [1e-300, 1.0, 1e300, f64::MAX] {
            let _ = lieplan::profile::Profile::new(length_mm, &limits);
        }
    }
    for (key, pose) in [
        ("orientation.start", &config.orientation.start),
        ("orientation.end", &config.orientation.end),
    ] {
        match pose.rotation(key, &errors) {
            Ok(r) => {
                let e = lieplan::so3::orthonormality_error(r.matrix());
                assert!(e < 1e-12, "{key} is no rotation: {e:e}");
            }
            Err(e) => assert!(e.to_string().contains(key), "{e}"),
        }
    }
    let _ = config.orientation.methods(&errors);
    if let Some(rc) = &config.robot {
        if let Ok(robot) = Robot::from_config(rc) {
            let _ = robot.forward_tool(robot.initial_joints_rad());
        }
    }
});
