//! Shared test helpers: proptest strategies and fixtures, visible skips; scratch folders and
//! tmpfs mounts (`scratch.rs`), the lieplan binary (`binary.rs`), the output folder's manifest
//! (`manifest.rs`), the Python oracles (`oracle.rs`) and seeded noise (`noise.rs`).
#![allow(dead_code)]

pub mod binary;
pub mod browser;
pub mod manifest;
pub mod noise;
pub mod oracle;
pub mod scratch;
pub mod xml;

// each test file uses some of these (the whole of `common` is compiled into every one)
#[allow(unused_imports)]
pub use binary::{lieplan, lieplan_ok};
#[allow(unused_imports)]
pub use noise::Noise;
#[allow(unused_imports)]
pub use oracle::{floats, oracle, python, run_oracle};
#[allow(unused_imports)]
pub use scratch::{scratch, tmpfs_or_skip, Scratch, Tmpfs};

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
