//! The quantised s-curve (src/profile/scurve.rs): every limit held on the ticks for random
//! and degenerate inputs, S_N = L exactly, and its duration against Ruckig's time-optimal
//! jerk-limited motion (tests/oracle/ruckig_oracle.py; PyPI `ruckig`): never faster, and
//! within 2 % + 4T (Ruckig does not quantise its phases). LIEPLAN_SKIP_RUCKIG=1 skips the
//! Ruckig case visibly.

use std::path::Path;

use lieplan::profile::{Limits, Profile, Shape};
use proptest::prelude::*;

mod common;

fn s_curve(l: f64, v: f64, a: f64, j: f64, t: f64) -> Profile {
    Profile::new(
        l,
        &Limits {
            period_s: t,
            max_velocity_mm_s: v,
            max_acceleration_mm_s2: a,
            max_jerk_mm_s3: Some(j),
        },
    )
    .unwrap()
}

/// The largest speed, acceleration and jerk taken from the ticks (s_k/T and its backward
/// differences over T, at rest before k = 1 and after k = N), each over its limit, less the
/// round-off of the differencing itself (S_k carries about ε·L, so 2εL/T on the speed, 4εL/T²
/// on the acceleration and 8εL/T³ on the jerk).
fn worst_ratios(p: &Profile, v: f64, a: f64, j: f64) -> [f64; 3] {
    let t = p.period_s;
    let n = p.n();
    let speed: Vec<f64> = (0..=n + 2).map(|k| p.step_mm(k) / t).collect();
    let acc: Vec<f64> = speed.windows(2).map(|w| (w[1] - w[0]) / t).collect();
    let jerk: Vec<f64> = acc.windows(2).map(|w| (w[1] - w[0]) / t).collect();
    let max = |x: &[f64]| x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    let e = 8.0 * f64::EPSILON * p.length_mm;
    [
        (max(&speed) - e / t) / v,
        (max(&acc) - e / (t * t)) / a,
        (max(&jerk) - e / (t * t * t)) / j,
    ]
}

fn check(l: f64, v: f64, a: f64, j: f64, t: f64) -> Result<(), TestCaseError> {
    let p = s_curve(l, v, a, j, t);
    let Shape::SCurve(c) = p.shape else {
        return Err(TestCaseError::fail("not an s-curve"));
    };
    prop_assert!(c.n_jerk >= 1 && p.n_accel >= 2 * c.n_jerk);
    prop_assert_eq!(p.distance_mm(p.n()), l);
    prop_assert!(p.velocity_mm_s <= v * (1.0 + 1e-12));
    prop_assert!(p.acceleration_mm_s2 <= a * (1.0 + 1e-12));
    prop_assert!(c.jerk_mm_s3 <= j * (1.0 + 1e-12));
    let mut previous = 0.0;
    for k in 1..=p.n() {
        let s = p.distance_mm(k);
        prop_assert!(s >= previous, "S decreases at k = {}", k);
        previous = s;
    }
    for (what, r) in ["speed", "acceleration", "jerk"]
        .iter()
        .zip(worst_ratios(&p, v, a, j))
    {
        prop_assert!(r <= 1.0 + 1e-9, "{} at {} of its limit: {:?}", what, r, p);
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::proptest_config(300))]

    #[test]
    fn every_limit_holds_on_the_ticks(
        l in 1e-3f64..2000.0,
        v in 1.0f64..500.0,
        a in 1.0f64..5000.0,
        j in 1.0f64..1e5,
        t in prop::sample::select(vec![1e-3, 2e-3, 4e-3, 1.2e-2]),
    ) {
        check(l, v, a, j, t)?;
    }
}

#[test]
fn degenerate_inputs_keep_every_limit() {
    for (l, v, a, j, t) in [
        (1e-9, 100.0, 100.0, 100.0, 1e-3),  // far below one tick
        (1000.0, 1e4, 1e6, 1e9, 1e-3),      // the limits never bind: one tick per phase
        (1000.0, 100.0, 100.0, 1e-3, 1e-3), // a tiny jerk: long ramps, no constant acceleration
        (1000.0, 100.0, 1e-3, 1e9, 1e-3),   // a tiny acceleration: the trapezoid's shape
        (1.0, 100.0, 100.0, 1e8, 1e-3),
        (500.0, 0.5, 1000.0, 1000.0, 4e-3), // a crawl
    ] {
        check(l, v, a, j, t).unwrap_or_else(|e| panic!("{l} {v} {a} {j} {t}: {e}"));
    }
}

#[test]
fn an_unbounded_jerk_gives_back_the_trapezoid() {
    // with j → ∞ the jerk phases last one tick: within 2 ticks of the paper's trapezoid
    let limits = Limits::trapezoid(1e-3, 100.0, 100.0);
    let trapezoid = Profile::new(1004.9, &limits).unwrap();
    let s = s_curve(1004.9, 100.0, 100.0, 1e12, 1e-3);
    assert!(
        s.n() >= trapezoid.n() && s.n() <= trapezoid.n() + 2,
        "{} vs {}",
        s.n(),
        trapezoid.n()
    );
}

#[test]
fn the_duration_is_ruckigs_time_optimum_quantised() {
    // seeded cases across the regimes: cruise or not, constant acceleration or not
    let mut state = 0x5EED_1234_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let log = |lo: f64, hi: f64, u: f64| (lo.ln() + (hi.ln() - lo.ln()) * u).exp();
    let t = 1e-3;
    let mut cases = Vec::new();
    for _ in 0..300 {
        cases.push([
            log(0.1, 2000.0, next()),
            log(5.0, 500.0, next()),
            log(10.0, 5000.0, next()),
            log(50.0, 1e5, next()),
        ]);
    }
    let python = match common::python() {
        Ok(p) => p,
        Err(why) => {
            common::skip("ruckig oracle", "LIEPLAN_SKIP_RUCKIG", &why);
            return;
        }
    };
    let v = common::run_oracle(
        &python,
        "tests/oracle/ruckig_oracle.py",
        &serde_json::json!({ "cases": cases }),
    );
    let durations = v["durations"].as_array().unwrap();
    let mut worst: f64 = 0.0;
    for (c, d) in cases.iter().zip(durations) {
        let optimum = d.as_f64().unwrap();
        let p = s_curve(c[0], c[1], c[2], c[3], t);
        let ours = p.duration_s();
        // never faster than the optimum (Ruckig's own tolerance is ~1e-12 s)
        assert!(
            ours >= optimum - 1e-9,
            "{c:?}: {ours} s < Ruckig's {optimum} s"
        );
        assert!(
            ours <= 1.02 * optimum + 4.0 * t,
            "{c:?}: {ours} s against Ruckig's {optimum} s"
        );
        worst = worst.max((ours - optimum) / t);
    }
    // measured: at most 2.35 ticks longer than the optimum over these 300 cases
    eprintln!("largest excess over Ruckig: {worst:.2} T");
}

/// `[motion] profile = "s-curve"` in a plan: the plan's ticks follow Profile::new's s-curve,
/// the summary names its phases, and the tool's speed, acceleration and jerk along the path,
/// taken from trajectory.csv's positions, stay within the limits (the blade section is a
/// parabola of curvature ≤ 8e-4/mm: a chord is shorter than its arc by κ²s³/24 < 1e-12 mm).
#[test]
fn a_plan_with_an_s_curve_keeps_speed_acceleration_and_jerk() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("examples/blade-section/blade-section.toml"))
        .unwrap()
        .replace(
            "max_acceleration_mm_s2 = 100.0",
            "max_acceleration_mm_s2 = 100.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 1000.0",
        );
    let dir = std::env::temp_dir().join(format!("lieplan-scurve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        root.join("examples/blade-section/section.csv"),
        dir.join("section.csv"),
    )
    .unwrap();
    std::fs::write(dir.join("plan.toml"), text).unwrap();
    let config = lieplan::PlanConfig::read(dir.join("plan.toml")).unwrap();
    let plan = lieplan::Plan::new(&config).unwrap();
    let s = plan.summary();
    let c = s.s_curve.as_ref().expect("an s-curve");
    assert_eq!((c.n_jerk, c.n_constant_acceleration), (100, 900));
    assert_eq!(c.phases.len(), 7);
    assert_eq!(s.n, 2 * (2 * 100 + 900) + s.n_cruise);
    let t = s.period_s;
    let positions: Vec<nalgebra::Vector3<f64>> = plan
        .ticks()
        .map(|k| nalgebra::Vector3::from(k.position_mm))
        .collect();
    let speed: Vec<f64> = std::iter::once(0.0)
        .chain(positions.windows(2).map(|w| (w[1] - w[0]).norm() / t))
        .chain([0.0, 0.0])
        .collect();
    let acc: Vec<f64> = speed.windows(2).map(|w| (w[1] - w[0]) / t).collect();
    let jerk: Vec<f64> = acc.windows(2).map(|w| (w[1] - w[0]) / t).collect();
    let max = |x: &[f64]| x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
    // round-off of positions of ~150 mm differenced: 8ε·150 mm / T³ = 1.1e-3 mm/s³
    let e = 8.0 * f64::EPSILON * 150.0;
    assert!(max(&speed) <= 100.0 + e / t, "{}", max(&speed));
    assert!(max(&acc) <= 100.0 + e / (t * t), "{}", max(&acc));
    assert!(max(&jerk) <= 1000.0 + e / (t * t * t), "{}", max(&jerk));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The blade scan with an s-curve on its lines and transitions: planned within every check,
/// every line an s-curve, and the jerk limits reported as requested.
#[test]
fn a_scan_with_an_s_curve_plans_its_lines_and_legs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/blade-scan");
    let text = std::fs::read_to_string(root.join("blade-scan.toml"))
        .unwrap()
        .replacen(
            // [motion]'s (the track's own comes later)
            "max_acceleration_mm_s2 = 500.0\n",
            "max_acceleration_mm_s2 = 500.0\nprofile = \"s-curve\"\nmax_jerk_mm_s3 = 5000.0\n",
            1,
        )
        .replace(
            "max_acceleration_mm_s2 = 2000.0\n",
            "max_acceleration_mm_s2 = 2000.0\nmax_jerk_mm_s3 = 20000.0\n",
        );
    let dir = std::env::temp_dir().join(format!("lieplan-scurve-scan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(root.join("blade.csv"), dir.join("blade.csv")).unwrap();
    std::fs::write(dir.join("scan.toml"), &text).unwrap();
    assert!(
        text.contains("max_jerk_mm_s3 = 20000.0"),
        "the config changed: {text}"
    );
    let config = lieplan::ScanConfig::read(dir.join("scan.toml")).unwrap();
    let scan = lieplan::Scan::new(&config).unwrap();
    let s = serde_json::to_value(scan.summary()).unwrap();
    assert_eq!(s["checks"]["all_within"], true, "{}", s["checks"]);
    assert_eq!(s["requested"]["max_jerk_mm_s3"], 5000.0);
    assert_eq!(s["requested"]["transitions_max_jerk_mm_s3"], 20000.0);
    for line in s["per_line"].as_array().unwrap() {
        let c = &line["s_curve"];
        if c.is_null() {
            // a line slowed locally: plateaus and jerk-limited transitions, not one s-curve
            let i = &line["line"];
            let slowed = s["slowdowns"]
                .as_array()
                .unwrap()
                .iter()
                .any(|sd| sd["line"] == *i && sd["mode"] == "local");
            assert!(slowed, "{line}");
            continue;
        }
        assert!(c["n_jerk"].as_u64().unwrap() >= 1, "{line}");
        assert!(c["jerk_mm_s3"].as_f64().unwrap() <= 5000.0);
    }
    // the transit legs (straight in the part frame) keep the transitions' jerk on their ticks:
    // the tool point's speed along the leg and its backward differences, at rest at both ends
    let t = s["period_s"].as_f64().unwrap();
    let ticks: Vec<lieplan::ScanTick> = scan.ticks().collect();
    let mut worst = [0.0f64; 3];
    let mut k = 0;
    while k < ticks.len() {
        if ticks[k].phase != lieplan::Phase::Transit {
            k += 1;
            continue;
        }
        // the leg: from the tick before its first transit tick to its last
        let start = k.saturating_sub(1);
        while k < ticks.len() && ticks[k].phase == lieplan::Phase::Transit {
            k += 1;
        }
        let p: Vec<nalgebra::Vector3<f64>> = ticks[start..k]
            .iter()
            .map(|x| nalgebra::Vector3::from(x.position_mm))
            .collect();
        let speed: Vec<f64> = std::iter::once(0.0)
            .chain(p.windows(2).map(|w| (w[1] - w[0]).norm() / t))
            .chain([0.0, 0.0])
            .collect();
        let acc: Vec<f64> = speed.windows(2).map(|w| (w[1] - w[0]) / t).collect();
        let jerk: Vec<f64> = acc.windows(2).map(|w| (w[1] - w[0]) / t).collect();
        for (w, x) in worst.iter_mut().zip([&speed, &acc, &jerk]) {
            *w = x.iter().fold(*w, |m, y| m.max(y.abs()));
        }
    }
    // round-off of positions of ~1 m differenced: 8ε·1000 mm / T³ = 2.8e-5 mm/s³ at T = 4 ms
    let e = 8.0 * f64::EPSILON * 1000.0;
    assert!(worst[0] <= 200.0 + e / t, "transit speed {}", worst[0]);
    assert!(
        worst[1] <= 2000.0 + e / (t * t),
        "transit acceleration {}",
        worst[1]
    );
    assert!(
        worst[2] <= 20000.0 + e / (t * t * t),
        "transit jerk {}",
        worst[2]
    );
    assert!(worst[2] > 1000.0, "the transits moved: {worst:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
