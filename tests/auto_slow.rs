//! auto_slow: the replanned profile keeps every joint limit, and is no slower than needed —
//! planned a little over one tick faster, the same path breaks a limit.

use lieplan::io::config::Config;
use lieplan::io::output::OutputDir;
use lieplan::run::{self, Naming, Prepared};
use std::path::Path;

#[test]
fn auto_slow_is_within_limits_and_no_slower_than_one_tick_needs() {
    let file =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/line-auto-slow/line-auto-slow.toml");
    let config = Config::read(&file).unwrap();
    let prepared = Prepared::new(&config, &file, None).unwrap();
    assert!(prepared.auto_slow);
    let dir = std::env::temp_dir().join(format!("lieplan-auto-slow-{}", std::process::id()));
    let mut out = OutputDir::new(&dir).unwrap();
    let outcome = run::run(&prepared.request(), &mut out, Naming::Plan).unwrap();
    drop(out); // not committed: nothing is left in dir
    assert!(!dir.exists());
    let s = &outcome.summary;
    let robot = s.robot.as_ref().unwrap();
    let ratio = robot["max_joint_speed_ratio"].as_f64().unwrap();
    assert!(ratio <= 1.0, "within limits: {ratio}");
    assert!(s.requested.speed_scale < 1.0);

    // One tick faster: the cruise+ramp count M = L/(v'T) one less. Plan at exactly that speed
    // (and the acceleration scaled alike) without auto_slow: some joint limit must break.
    let m = (outcome.profile.n_accel + outcome.profile.n_cruise) as f64;
    let faster = m / (m - 1.0);
    let mut request = prepared.request();
    request.auto_slow = false;
    request.limits.max_velocity_mm_s = s.velocity_mm_s * faster;
    request.limits.max_acceleration_mm_s2 = s.acceleration_mm_s2 * faster * faster;
    let mut out = OutputDir::new(&dir).unwrap();
    let err = run::run(&request, &mut out, Naming::Plan)
        .err()
        .expect("one tick faster breaks a limit");
    assert!(err.to_string().contains("exceeds its"), "{err}");
}
