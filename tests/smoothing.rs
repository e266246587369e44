//! The smoothing spline and the outlier rejection against independent references: scipy's
//! `make_smoothing_spline` (tests/oracle/smoothing_oracle.py; the same functional, a knot at
//! every point), closed forms (a circle's radius) and the statistics of Gaussian noise.
//! The interpreter is `$LIEPLAN_PYTHON` or scripts/test.sh's venv (tests/common, `python`);
//! LIEPLAN_SKIP_SCIPY=1 skips the scipy cases visibly.

use lieplan::testing::path::{fit_points, Ends, FitSpec, OutlierRule, SmoothingSpline};
use lieplan::testing::path::{Smoother, Smoothing};
use nalgebra::Vector3;
use serde_json::{json, Value};

mod common;
use common::{floats, Noise};

/// scipy's answers to `cases`, or `None` when skipped visibly.
fn scipy(cases: Vec<Value>) -> Option<Vec<Value>> {
    let request = json!({ "cases": cases });
    let v = common::oracle(
        "smoothing oracle",
        "LIEPLAN_SKIP_SCIPY",
        "tests/oracle/smoothing_oracle.py",
        &request,
    )?;
    Some(v["results"].as_array().unwrap().clone())
}

/// A profile over x with uneven spacing and noise σ = 0.05: y = 3 sin(x/4) + x²/100.
fn graph(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut noise = Noise(seed);
    let mut x = Vec::with_capacity(n);
    let mut at = 0.0;
    for _ in 0..n {
        at += 0.2 + 0.3 * noise.uniform();
        x.push(at);
    }
    let y = x
        .iter()
        .map(|&x| 3.0 * (x / 4.0).sin() + x * x / 100.0 + 0.05 * noise.gauss())
        .collect();
    (x, y)
}

#[test]
fn the_smoother_equals_scipy_at_a_given_lambda_and_its_gcv_is_scipys_criterion() {
    let (x, y) = graph(200, 7);
    let smoother = Smoother::new(&x).unwrap();
    let lambdas = [1e-4, 0.05, 3.0, 400.0];
    let gcv = smoother.fit(Smoothing::Gcv, &[&y]).unwrap();
    let mut cases: Vec<Value> = lambdas
        .iter()
        .map(|&lam| json!({"kind": "fixed", "x": x, "columns": [y], "lam": lam}))
        .collect();
    cases.push(json!({"kind": "gcv", "x": x, "columns": [y], "lam": gcv.lambda}));
    for f in [0.8, 1.25] {
        cases.push(json!({"kind": "gcv", "x": x, "columns": [y], "lam": gcv.lambda * f}));
    }
    cases.push(json!({"kind": "auto", "x": x, "y": y}));
    let Some(results) = scipy(cases) else {
        return;
    };
    // values at the same λ: both solve the same banded problem, lieplan in the natural-spline
    // basis of Reinsch, scipy in B-splines; they agree to the round-off of a system whose
    // condition grows with λ (7e-11 measured at λ = 400, |y| ≤ 4)
    for (k, &lam) in lambdas.iter().enumerate() {
        let ours = smoother.solve(lam, &[&y]).unwrap();
        let theirs = floats(&results[k][0]);
        let worst = ours.values[0]
            .iter()
            .zip(&theirs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 2e-10,
            "λ = {lam}: lieplan and scipy differ by {worst:e}"
        );
    }
    // the trace of A (Hutchinson-de Hoog, O(n)) equals scipy's from n unit-vector fits, and so
    // does V(λ)
    let g = &results[lambdas.len()];
    let trace = g["trace"].as_f64().unwrap();
    assert!(
        (gcv.effective_dof - trace).abs() < 1e-8,
        "{} vs {trace}",
        gcv.effective_dof
    );
    let v = g["gcv"].as_f64().unwrap();
    assert!((gcv.gcv - v).abs() < 1e-10 * v, "{} vs {v}", gcv.gcv);
    // lieplan's λ minimises scipy's V: both neighbours score higher
    for k in [1, 2] {
        let neighbour = results[lambdas.len() + k]["gcv"].as_f64().unwrap();
        assert!(
            neighbour > v,
            "V at λ·{:?} = {neighbour} ≤ V(λ*) = {v}",
            [0.8, 1.25][k - 1]
        );
    }
    // and scipy's own GCV choice (Brent on λ ∈ [0, n], xatol 1e-5) lands on the same curve:
    // 1.1e-7 apart measured, what λ's tolerance of 1e-5 moves the fit by (σ = 0.05)
    let auto = floats(&results[lambdas.len() + 3]);
    let worst = gcv.values[0]
        .iter()
        .zip(&auto)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5, "scipy's GCV fit differs by {worst:e}");
}

#[test]
fn the_parametric_spline_is_scipy_per_coordinate_against_the_chord_length() {
    // a section that is no graph: 3/4 of an ellipse, tilted out of its plane, with noise
    let mut noise = Noise(11);
    let points: Vec<Vector3<f64>> = (0..300)
        .map(|i| {
            let a = 1.5 * std::f64::consts::PI * f64::from(i) / 299.0;
            let r = 0.01 * noise.gauss();
            Vector3::new(
                (30.0 + r) * a.cos(),
                (12.0 + r) * a.sin(),
                0.2 * (30.0 * a.cos()),
            )
        })
        .collect();
    let lambdas = [0.02, 2.0];
    let cases = lambdas
        .iter()
        .map(|&lam| {
            let p: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
            json!({"kind": "chord", "points": p, "lam": lam})
        })
        .collect();
    let Some(results) = scipy(cases) else {
        return;
    };
    for (k, &lam) in lambdas.iter().enumerate() {
        let ours =
            SmoothingSpline::fit_with_ends(&points, Smoothing::Lambda(lam), Ends::Natural).unwrap();
        let knots = ours.spline().knots();
        let t = floats(&results[k]["t"]);
        let values: Vec<Vec<f64>> = (0..3).map(|c| floats(&results[k]["values"][c])).collect();
        for i in 0..points.len() {
            assert!((knots[i] - t[i]).abs() < 1e-11, "knot {i}");
            let p = ours.spline().point(knots[i]);
            for c in 0..3 {
                let e = (p[c] - values[c][i]).abs();
                // 3.5e-12 measured (coordinates ≤ 30 mm)
                assert!(e < 1e-10, "λ {lam}, point {i}, coordinate {c}: {e:e}");
            }
        }
    }
}

#[test]
fn a_noisy_circle_keeps_its_radius() {
    // 3/4 of a circle of radius 40 mm, 3000 points, radial noise σ = 5 µm: the smoothing
    // spline's mean radius away from the ends is within a few σ/√n of 40 (σ/√n ≈ 9e-5 mm)
    let (radius, sigma, n) = (40.0, 0.005, 3000);
    let mut noise = Noise(3);
    let points: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let a = 1.5 * std::f64::consts::PI * i as f64 / (n - 1) as f64;
            let r = radius + sigma * noise.gauss();
            Vector3::new(r * a.cos(), r * a.sin(), 0.0)
        })
        .collect();
    let standard_error = sigma / (n as f64).sqrt();
    for rule in [Smoothing::Gcv, Smoothing::Noise { rms_mm: sigma }] {
        let s = SmoothingSpline::fit(&points, rule).unwrap();
        let knots = s.spline().knots();
        // the middle 80 % of the arc, where the natural end conditions do not reach
        let (lo, hi) = (n / 10, n - n / 10);
        let mean: f64 = (lo..hi)
            .map(|i| s.spline().point(knots[i]).norm())
            .sum::<f64>()
            / (hi - lo) as f64;
        let error = mean - radius;
        assert!(
            error.abs() < 4.0 * standard_error,
            "{rule:?}: radius {mean} ({:.2} σ/√n off)",
            error / standard_error
        );
        assert!(s.effective_dof() > 5.0 && s.effective_dof() < n as f64 / 10.0);
    }
}

fn noisy_profile(n: usize, sigma: f64, seed: u64) -> (Vec<Vector3<f64>>, Noise) {
    let mut noise = Noise(seed);
    let points = (0..n)
        .map(|i| {
            let x = -150.0 + 300.0 * i as f64 / (n - 1) as f64;
            Vector3::new(x, 0.0, 0.002 * x * x + sigma * noise.gauss())
        })
        .collect();
    (points, noise)
}

#[test]
fn gaussian_noise_alone_rejects_nothing_on_a_million_points() {
    // at 6 robust σ a Gaussian point is rejected with probability 2e-9: none of 10⁶ expected
    let (points, _) = noisy_profile(1_000_000, 0.005, 17);
    for spec in [
        FitSpec::Polynomial {
            degree: 2,
            axis: Some(Vector3::x()),
            outliers: OutlierRule::default(),
        },
        FitSpec::SmoothingSpline {
            smoothing: Smoothing::Noise { rms_mm: 0.005 },
            outliers: OutlierRule::default(),
            closed: false,
        },
    ] {
        let f = fit_points(&points, &spec).unwrap();
        let r = f.report();
        assert_eq!(r.points_rejected, 0, "{spec:?}: {:?}", f.rejection.rejected);
        let sigma = r.robust_sigma_mm.unwrap();
        assert!((sigma - 0.005).abs() < 1e-4, "{spec:?}: σ̂ = {sigma}");
    }
}

#[test]
fn spikes_of_twenty_sigma_or_more_are_all_rejected() {
    let sigma = 0.005;
    let (mut points, mut noise) = noisy_profile(20_000, sigma, 23);
    // 1 % of the points, anywhere but the first and last two, 20σ to 300σ either way
    let mut spikes: Vec<usize> = Vec::new();
    while spikes.len() < 200 {
        let i = 2 + (noise.uniform() * (points.len() - 4) as f64) as usize;
        if !spikes.contains(&i) {
            spikes.push(i);
        }
    }
    spikes.sort_unstable();
    for &i in &spikes {
        let size = sigma * (20.0 + 280.0 * noise.uniform());
        points[i].z += if noise.uniform() < 0.5 { size } else { -size };
    }
    for spec in [
        FitSpec::Polynomial {
            degree: 2,
            axis: Some(Vector3::x()),
            outliers: OutlierRule::default(),
        },
        FitSpec::SmoothingSpline {
            smoothing: Smoothing::Gcv,
            outliers: OutlierRule::default(),
            closed: false,
        },
        FitSpec::SmoothingSpline {
            smoothing: Smoothing::Noise { rms_mm: sigma },
            outliers: OutlierRule::default(),
            closed: false,
        },
    ] {
        let f = fit_points(&points, &spec).unwrap();
        let missed: Vec<_> = spikes
            .iter()
            .filter(|i| f.rejection.rejected.binary_search(i).is_err())
            .collect();
        assert!(missed.is_empty(), "{spec:?}: spikes kept at {missed:?}");
        let extra = f.rejection.rejected.len() - spikes.len();
        // beyond the spikes, only what Gaussian noise gives at 6σ (2e-9 per point)
        assert_eq!(extra, 0, "{spec:?}: {extra} good points rejected");
        assert!(f.rejection.converged);
    }
}

#[test]
fn extended_ends_remove_the_natural_ends_bias() {
    // a 90° arc of radius 20 mm sampled every 0.25 mm with σ = 5 µm radial noise, smoothed 40
    // times with one λ (what the noise rule picks for it with natural ends, 0.54 mm³, so
    // that both treatments smooth alike): the natural spline flattens its ends (X'' = 0
    // there, the arc's is 1/20 mm⁻¹) and its three end points sit off the arc on average, by
    // many standard errors of that mean (σ_end/√240 ≈ 0.3 µm); the extended one's are on it
    const LAMBDA_MM3: f64 = 0.54;
    let (radius, sigma) = (20.0, 0.005);
    let n = (radius * std::f64::consts::FRAC_PI_2 / 0.25) as usize;
    let ends = [0, 1, 2, n - 3, n - 2, n - 1];
    let mut bias = [0.0; 2];
    let runs = 40;
    for run in 0..runs {
        let mut noise = Noise(100 + run);
        let points: Vec<Vector3<f64>> = (0..n)
            .map(|i| {
                let a = std::f64::consts::FRAC_PI_2 * i as f64 / (n - 1) as f64;
                let r = radius + sigma * noise.gauss();
                Vector3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect();
        for (b, treatment) in bias.iter_mut().zip([Ends::Natural, Ends::Extended]) {
            let rule = Smoothing::Lambda(LAMBDA_MM3);
            let s = SmoothingSpline::fit_with_ends(&points, rule, treatment).unwrap();
            let knots = s.spline().knots();
            for &i in &ends {
                *b += (s.spline().point(knots[i]).norm() - radius)
                    / (runs * ends.len() as u64) as f64;
            }
        }
    }
    let [natural, extended] = bias;
    // measured: natural +6.6 µm, extended −0.6 µm
    assert!(natural > sigma, "natural ends: mean offset {natural} mm");
    assert!(
        extended.abs() < 0.2 * sigma,
        "extended ends: mean offset {extended} mm"
    );
}
