//! Shared test helpers: proptest strategies and fixtures.
#![allow(dead_code)]

pub mod browser;
pub mod xml;

use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

/// A unit vector, uniform enough for property tests.
pub fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0f64..1.0, 0.0f64..(2.0 * PI)).prop_map(|(z, phi)| {
        let r = (1.0 - z * z).sqrt();
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}

/// Rotation angles that stress every branch: generic, within 1e-12 of 0 and of π, tiny.
pub fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..PI,
        1 => (0.0f64..1e-12).prop_map(|d| PI - d),
        1 => 0.0f64..1e-12,
        1 => (0.0f64..1e-6).prop_map(|d| PI - d),
        1 => 0.0f64..1e-4,
    ]
}

/// A rotation vector with |ω| < π (strictly, by at least 1e-15 · so the sign is defined).
pub fn rotation_vector() -> impl Strategy<Value = Vector3<f64>> {
    (unit_vector(), angle()).prop_map(|(k, t)| k * t.min(PI - 1e-14))
}

/// A random rotation, with the same stress on angles.
pub fn rotation() -> impl Strategy<Value = Rotation3<f64>> {
    (unit_vector(), angle()).prop_map(|(k, t)| lieplan::so3::exp(&(k * t)))
}

/// A fixture: a rotation vector that states its own angle.
pub struct Fixture {
    pub name: &'static str,
    pub omega: Vector3<f64>,
    pub angle: f64,
}

/// Hand-picked rotations that hit every branch of exp and log (see STYLE.md, Sophus).
pub fn fixtures() -> Vec<Fixture> {
    let k = Vector3::new(1.0, -2.0, 0.5).normalize();
    let conj = lieplan::so3::exp(&Vector3::new(0.3, 0.2, -0.7));
    let f = |name, omega: Vector3<f64>, angle| Fixture { name, omega, angle };
    vec![
        f("identity", Vector3::zeros(), 0.0),
        f("1e-150 rad", k * 1e-150, 1e-150),
        f("1e-12 rad", k * 1e-12, 1e-12),
        f("1e-8 rad", k * 1e-8, 1e-8),
        f("just below series switch", k * 0.99e-4, 0.99e-4),
        f("just above series switch", k * 1.01e-4, 1.01e-4),
        f("90 deg about z", Vector3::z() * (PI / 2.0), PI / 2.0),
        f("1 rad generic", k, 1.0),
        f(
            "just below 120 deg branch switch",
            k * (2.0 * PI / 3.0 - 1e-9),
            2.0 * PI / 3.0 - 1e-9,
        ),
        f(
            "just above 120 deg branch switch",
            k * (2.0 * PI / 3.0 + 1e-9),
            2.0 * PI / 3.0 + 1e-9,
        ),
        f(
            "paper A_0 (166 deg)",
            Vector3::new(0.3553, 2.8753, 0.0439),
            Vector3::new(0.3553, 2.8753, 0.0439).norm(),
        ),
        f("pi - 1e-6", k * (PI - 1e-6), PI - 1e-6),
        f("pi - 1e-9", k * (PI - 1e-9), PI - 1e-9),
        f("pi - 1e-12", k * (PI - 1e-12), PI - 1e-12),
        f(
            "near -pi (pi - 1e-12 about -k)",
            -k * (PI - 1e-12),
            PI - 1e-12,
        ),
        f(
            "pi - 1e-12 conjugated",
            conj * (k * (PI - 1e-12)),
            PI - 1e-12,
        ),
        f(
            "pi - 1e-12 about x",
            Vector3::x() * (PI - 1e-12),
            PI - 1e-12,
        ),
    ]
}

/// A test that cannot run here. With `var=1` (for example `LIEPLAN_SKIP_BROWSER=1`) it is
/// skipped visibly: "SKIPPED" on stderr and a line in `$LIEPLAN_SKIPPED_FILE`, which
/// scripts/test.sh lists at the end of its run. Without it the test fails with `why` and the
/// fix: a test that cannot run never passes silently. The caller returns after this.
pub fn skip(test: &str, var: &str, why: &str) {
    if std::env::var(var).as_deref() != Ok("1") {
        panic!(
            "{test} cannot run: {why}. scripts/test.sh installs what the tests need; \
             set {var}=1 to skip it visibly instead"
        );
    }
    let line = format!("{test}: {why} ({var}=1)");
    eprintln!("SKIPPED {line}");
    if let Some(file) = std::env::var_os("LIEPLAN_SKIPPED_FILE") {
        use std::io::Write as _;
        if let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(file)
        {
            let _ = writeln!(f, "{line}");
        }
    }
}

/// The Python interpreter of the test oracles: `$LIEPLAN_PYTHON`, else the venv that
/// scripts/test.sh builds (`target/venv/bin/python`). Never a bare `python3`, which may lack
/// the pinned packages of tests/oracle/requirements.txt. `Err` says what is missing.
pub fn python() -> Result<std::path::PathBuf, String> {
    if let Some(p) = std::env::var_os("LIEPLAN_PYTHON") {
        let p = std::path::PathBuf::from(p);
        return if p.is_file() {
            Ok(p)
        } else {
            Err(format!("LIEPLAN_PYTHON={} is not a file", p.display()))
        };
    }
    let venv = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/venv/bin/python");
    if venv.is_file() {
        Ok(venv)
    } else {
        Err(format!(
            "no Python oracle: LIEPLAN_PYTHON is unset and {} does not exist",
            venv.display()
        ))
    }
}

/// Runs the Python oracle `script` (a path under tests/oracle/) with `python`, the JSON
/// `request` on its stdin, and returns its JSON answer; fails the test with the script's
/// stderr (and the fix) when it does not succeed. Every oracle test speaks to Python this way.
pub fn run_oracle(
    python: &std::path::Path,
    script: &str,
    request: &serde_json::Value,
) -> serde_json::Value {
    use std::io::Write as _;
    use std::process::{Command, Stdio};
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(script);
    let mut child = Command::new(python)
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{} does not run: {e}", python.display()));
    child
        .stdin
        .take()
        .expect("the oracle's stdin")
        .write_all(request.to_string().as_bytes())
        .expect("the request written");
    let out = child.wait_with_output().expect("the oracle finishes");
    assert!(
        out.status.success(),
        "{} failed (scripts/test.sh builds the venv with tests/oracle/requirements.txt): {}",
        script.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the oracle answers JSON")
}

/// The property tests' config: `cases` cases from a fixed seed, so that a CI failure replays
/// (`PROPTEST_RNG_SEED` overrides it), and `prop_assume!` may discard at most a tenth of the
/// cases, so a filter that rejects nearly everything fails instead of testing nothing.
pub fn proptest_config(cases: u32) -> ProptestConfig {
    let mut config = ProptestConfig::with_cases(cases);
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = proptest::test_runner::RngSeed::Fixed(0x11E9_1A4E);
    }
    config.max_global_rejects = cases / 10 + 1;
    config
}
