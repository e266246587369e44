//! Issue 35, laser data (docs/hardening.md §11): spikes that dragged the smoothing spline over
//! their neighbours, exact points (CAD, a mesh's cut) that the smoothing spline refused, and
//! tapering blades measured all round that its default smoothing could not scan. Each case was
//! refused on main before the fix (the messages are quoted beside each test).

use std::fs;

use lieplan::testing::path::{fit_points, CubicSpline, Curve, FitSpec, OutlierRule, Smoothing};
use lieplan::{Scan, ScanConfig};
use nalgebra::Vector3;

mod common;
use common::{scratch, Noise, Scratch};

// ---- spikes ---------------------------------------------------------------------------------

/// `n` points of a `degrees` arc of radius 40 mm about the origin with radial Gaussian noise
/// σ, and six spikes of 1.5 mm along the normal (either way) at seeded places, none beside
/// another; the spikes' indices, ascending. `ends`: spikes may fall on the first and last
/// points too.
fn spiked_arc(
    n: usize,
    degrees: f64,
    sigma: f64,
    seed: u64,
    ends: bool,
) -> (Vec<Vector3<f64>>, Vec<usize>) {
    let mut noise = Noise(seed);
    let mut points: Vec<Vector3<f64>> = (0..n)
        .map(|i| {
            let a = degrees.to_radians() * i as f64 / (n - 1) as f64;
            let r = 40.0 + sigma * noise.gauss();
            Vector3::new(r * a.cos(), r * a.sin(), 0.0)
        })
        .collect();
    let margin = if ends { 0 } else { 3 };
    let mut spikes: Vec<usize> = Vec::new();
    while spikes.len() < 6 {
        let i = margin + (noise.uniform() * (n - 2 * margin) as f64) as usize;
        if spikes.iter().all(|&j| j.abs_diff(i) > 3) {
            spikes.push(i);
        }
    }
    spikes.sort_unstable();
    for &i in &spikes {
        let sign = if noise.uniform() < 0.5 { 1.0 } else { -1.0 };
        let r = points[i].norm();
        points[i] *= 1.0 + sign * 1.5 / r;
    }
    (points, spikes)
}

#[test]
fn six_spikes_among_377_points_of_a_noisy_arc_are_rejected_and_nothing_else() {
    // On main, 180° and more (points 0.33 mm apart and over): "20 [to 30] of 377 points lie
    // more than 6 robust standard deviations (3.8e-5 mm) from the fit, more than
    // max_rejected_fraction = 0.05 allows", with GCV and with noise_mm = 0.005 alike: the first
    // fit, of every point, followed each spike over its neighbours, which were rejected with it.
    // Now the first fit leaves out what the points' differences flag (src/path/noise.rs), and
    // the neighbours rejoin.
    let sigma = 0.005;
    let mut failures = Vec::new();
    let mut worst_mm = 0.0f64;
    let mut cases = 0;
    // spikes from 3 points off the ends, and (the last three) anywhere
    for (degrees, seed, ends) in [
        (60.0, 4, false),
        (90.0, 1, false),
        (90.0, 2, false),
        (120.0, 3, false),
        (180.0, 5, false),
        (180.0, 6, false),
        (180.0, 9, false),
        (180.0, 10, false),
        (270.0, 7, false),
        (360.0, 8, false),
        (180.0, 11, true),
        (90.0, 12, true),
        (270.0, 13, true),
    ] {
        let (points, spikes) = spiked_arc(377, degrees, sigma, seed, ends);
        for smoothing in [Smoothing::Gcv, Smoothing::Noise { rms_mm: sigma }] {
            let spec = FitSpec::SmoothingSpline {
                smoothing,
                outliers: OutlierRule::default(),
                closed: false,
            };
            cases += 1;
            let case = format!("{degrees}°, seed {seed}, {smoothing:?}");
            let f = match fit_points(&points, &spec) {
                Ok(f) => f,
                Err(e) => {
                    failures.push(format!("{case}: {e}"));
                    continue;
                }
            };
            let s = f.report().robust_sigma_mm.unwrap_or(f64::NAN);
            if f.rejection.rejected != spikes || (s - sigma).abs() > 0.25 * sigma {
                failures.push(format!(
                    "{case}: rejected {:?}, the spikes {spikes:?}; σ̂ {s:e} mm",
                    f.rejection.rejected
                ));
            }
            // the curve is the fit of the points without the spikes, and away from its ends
            // (the first and last 2 mm, where the smoothing spline's end error is) within 3σ
            // of the true arc
            let clean: Vec<Vector3<f64>> = (0..points.len())
                .filter(|i| spikes.binary_search(i).is_err())
                .map(|i| points[i])
                .collect();
            let reference = fit_points(&clean, &spec).unwrap().curve;
            let (a, b) = f.curve.domain();
            for k in 0..=2000 {
                let u = a + (b - a) * f64::from(k) / 2000.0;
                let x = f.curve.point(u);
                let e = (x - reference.point(u)).norm();
                assert!(
                    e < 1e-12,
                    "{case}: {e:e} mm from the spike-free fit at u = {u}"
                );
                if u > a + 2.0 && u < b - 2.0 {
                    worst_mm = worst_mm.max((x.norm() - 40.0).abs());
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // measured: 10.5 µm (the noise is Gaussian, σ = 5 µm)
    println!("{cases} fits: the curve within {worst_mm:.2e} mm of the true arc");
    assert!(worst_mm < 3.0 * sigma, "{worst_mm} mm");
}

// ---- exact points ---------------------------------------------------------------------------

/// Each point of `points` printed to `decimals` (as a CSV writer would), or as computed.
fn printed(points: &[Vector3<f64>], decimals: Option<i32>) -> Vec<Vector3<f64>> {
    match decimals {
        None => points.to_vec(),
        Some(d) => {
            let s = 10f64.powi(d);
            points
                .iter()
                .map(|p| p.map(|c| (c * s).round() / s))
                .collect()
        }
    }
}

/// Exact profiles, some with consecutive duplicates, open or closed: (name, points, closed).
fn exact_profiles() -> Vec<(&'static str, Vec<Vector3<f64>>, bool)> {
    let arc = |r: f64, degrees: f64, n: usize| -> Vec<Vector3<f64>> {
        (0..n)
            .map(|i| {
                let a = degrees.to_radians() * i as f64 / (n - 1) as f64;
                Vector3::new(r * a.cos(), r * a.sin(), 0.0)
            })
            .collect()
    };
    // every `every`-th point repeated once, from `from`
    let doubled = |p: Vec<Vector3<f64>>, from: usize, every: usize| -> Vec<Vector3<f64>> {
        let mut out = Vec::new();
        for (i, q) in p.into_iter().enumerate() {
            out.push(q);
            if i >= from && (i - from) % every == 0 {
                out.push(q);
            }
        }
        out
    };
    let ellipse: Vec<Vector3<f64>> = (0..200)
        .map(|i| {
            let t = std::f64::consts::TAU * f64::from(i) / 200.0;
            Vector3::new(30.0 * t.cos(), 6.0 * t.sin() + 3.0 * t.sin().powi(2), 5.0)
        })
        .collect();
    // a flank meeting a 12 mm nose and the other flank (examples/leading-edge)
    let mut edge: Vec<Vector3<f64>> = (0..40)
        .map(|i| Vector3::new(f64::from(40 - i), 0.0, 12.0))
        .collect();
    edge.extend((0..=36).map(|i| {
        let a = f64::from(90 + 5 * i).to_radians();
        Vector3::new(12.0 * a.cos(), 0.0, 12.0 * a.sin())
    }));
    edge.extend((1..=40).map(|i| Vector3::new(f64::from(i), 0.0, -12.0)));
    // a mesh's cut: where a plane crosses the edges of a triangulated cambered ellipse, at
    // uneven places along it (0.4 to 1.6 of the mean spacing), and twice where it passes
    // through a vertex (the two edges meeting there)
    let mut noise = Noise(35);
    let mut cut = Vec::new();
    let mut t = 0.0;
    while t < std::f64::consts::TAU {
        let p = Vector3::new(30.0 * t.cos(), 6.0 * t.sin() + 3.0 * t.sin().powi(2), 10.0);
        cut.push(p);
        if noise.uniform() < 0.05 {
            cut.push(p);
        }
        t += std::f64::consts::TAU / 300.0 * (0.4 + 1.2 * noise.uniform());
    }
    vec![
        // main: "8 of 100 points lie more than 6 robust standard deviations (1.4e-8 mm)"
        (
            "a 30° arc of radius 40 mm, 92 points and 8 duplicates",
            doubled(arc(40.0, 30.0, 92), 5, 12),
            false,
        ),
        // main: "10 of 100 points lie ... (1.2e-6 mm)"
        (
            "a 90° arc of radius 40 mm, 100 points",
            arc(40.0, 90.0, 100),
            false,
        ),
        // main: "8 of 100 points lie ... (9.2e-6 mm)"
        (
            "a half circle of radius 20 mm, 100 points",
            arc(20.0, 180.0, 100),
            false,
        ),
        (
            "a cambered ellipse, 200 points, closed",
            ellipse.clone(),
            true,
        ),
        (
            "a cambered ellipse, 200 points and 10 duplicates, closed",
            doubled(ellipse, 3, 20),
            true,
        ),
        ("a leading edge, flanks and a 12 mm nose", edge, false),
        ("a mesh's cut, uneven, some points twice, closed", cut, true),
    ]
}

#[test]
fn exact_points_are_fitted_through_by_the_smoothing_spline_and_none_rejected() {
    // On main the smoothing spline with its default smoothing (GCV) refused every profile
    // below: V(λ) of exact points is flat as λ → 0, its minimum sat where the curve's own bias
    // begins (half the degrees of freedom of the 90° arc smoothed away), and the bias, largest
    // at the ends and where the curvature changes, was rejected point after point. Now exact
    // points (σ̂_d from their differences within 1e-6 mm or the printed step, or pseudo-
    // residuals that are bias rather than noise) get the curve through them.
    for (name, exact, closed) in exact_profiles() {
        for decimals in [None, Some(4)] {
            let points = printed(&exact, decimals);
            let spec = FitSpec::SmoothingSpline {
                smoothing: Smoothing::Gcv,
                outliers: OutlierRule::default(),
                closed,
            };
            let case = format!("{name}, printed to {decimals:?} decimals");
            let f = fit_points(&points, &spec).unwrap_or_else(|e| panic!("{case}: {e}"));
            assert!(f.rejection.rejected.is_empty(), "{case}: {:?}", f.rejection);
            let Curve::SmoothingSpline(s) = &f.curve else {
                panic!("{case}: {:?}", f.curve.kind());
            };
            assert!(
                s.is_exact() && s.lambda_mm3() == 0.0,
                "{case}: λ {}",
                s.lambda_mm3()
            );
            // through every point, to round-off: a knot at each, duplicates once
            let mut distinct = points.clone();
            distinct.dedup();
            if closed && distinct.first() == distinct.last() {
                distinct.pop();
            }
            // (a closed curve's knots end with the period, where it is back at the first point)
            let knots = s.spline().knots();
            let knots = &knots[..knots.len() - usize::from(closed)];
            assert_eq!(knots.len(), distinct.len(), "{case}");
            for (i, (t, p)) in knots.iter().zip(&distinct).enumerate() {
                let d = (f.curve.point(*t) - p).norm();
                assert!(d < 1e-12, "{case}: point {i} is {d:e} mm off the curve");
            }
            // closed: the periodic interpolating spline itself (the same system at λ = 0)
            if closed {
                let spline = CubicSpline::periodic_through(&points).unwrap();
                let (_, period) = spline.domain();
                for k in 0..=1000 {
                    let u = period * f64::from(k) / 1000.0;
                    let e = (spline.point(u) - f.curve.point(u)).norm();
                    assert!(e < 1e-9, "{case}: {e:e} mm from the spline at u = {u}");
                }
            }
            // and the spline's spike check finds no noise to judge by
            let spline = fit_points(
                &points,
                &FitSpec::Spline {
                    outliers: OutlierRule::default(),
                    closed,
                },
            )
            .unwrap();
            assert!(spline.rejection.suspects.is_empty(), "{case}");
        }
    }
}

#[test]
fn noisy_points_are_not_taken_as_exact_and_their_noise_is_estimated() {
    // the differences' σ̂_d against the noise put in, with and without printing to 4 decimals
    for (sigma, seed) in [(0.005, 1), (0.001, 2), (1e-5, 3)] {
        let (points, _) = spiked_arc(400, 120.0, sigma, seed, false);
        let clean: Vec<Vector3<f64>> = points
            .iter()
            .map(|p| {
                let r = p.norm();
                // the spikes back to the noise
                if (r - 40.0).abs() > 1.0 {
                    p * (40.0 / r)
                } else {
                    *p
                }
            })
            .collect();
        for decimals in [None, Some(4)] {
            if decimals.is_some() && sigma < 1e-4 {
                continue; // the noise is below the printed step: exact to it
            }
            let pts = printed(&clean, decimals);
            let f = fit_points(
                &pts,
                &FitSpec::SmoothingSpline {
                    smoothing: Smoothing::Gcv,
                    outliers: OutlierRule::default(),
                    closed: false,
                },
            )
            .unwrap();
            let Curve::SmoothingSpline(s) = &f.curve else {
                panic!()
            };
            let estimate = s.noise_estimate_mm().unwrap();
            assert!(!s.is_exact(), "σ {sigma}, {decimals:?}");
            assert!(
                (estimate - sigma).abs() < 0.15 * sigma,
                "σ {sigma}, {decimals:?}: σ̂_d {estimate:e}"
            );
            assert!(f.rejection.rejected.is_empty(), "σ {sigma}");
        }
    }
}

// ---- tapering blades measured all round -------------------------------------------------------

/// A closed blade section at span x: a cambered ellipse of chord 2a (half-thickness 6 mm,
/// camber 3 mm, nose radius 36/a mm) whose thickness thins towards the trailing edge by the
/// factor 1 − k((1 + cos t)/2)² (k = 0.8: a trailing-edge radius of 0.05 mm), the trailing edge
/// at y = 0 for every section; `n` exact points evenly spaced in the ellipse's angle, from the
/// middle of the pressure side round once.
fn blade_section(x: f64, a: f64, k: f64, n: usize) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|i| {
            let t = -0.5 * std::f64::consts::PI + std::f64::consts::TAU * i as f64 / n as f64;
            let thin = 1.0 - k * ((1.0 + t.cos()) / 2.0).powi(2);
            let y = a * t.cos();
            Vector3::new(
                x,
                y - a,
                6.0 * thin * t.sin() + 3.0 * (1.0 - (y / a).powi(2)),
            )
        })
        .collect()
}

/// The scan of 9 sections 15 mm apart whose chord tapers from 60 mm to 2·`a_tip`, fitted
/// closed by `fit` with its default options.
fn blade_scan(k: f64, n: usize, a_tip: f64, fit: &str) -> Result<Scan, String> {
    let mut csv = String::from("section,x,y,z\n");
    for s in 0..9 {
        let a = 30.0 - (30.0 - a_tip) * f64::from(s) / 8.0;
        for p in blade_section(15.0 * f64::from(s), a, k, n) {
            csv.push_str(&format!("{s},{:.17},{:.17},{:.17}\n", p.x, p.y, p.z));
        }
    }
    let dir = scratch(&format!("blade-{k}-{n}-{a_tip}-{fit}"), Scratch::Empty);
    fs::write(dir.join("blade.csv"), csv).unwrap();
    let config = format!(
        "[motion]\nperiod_s = 0.004\nmax_velocity_mm_s = 100.0\n\
         max_acceleration_mm_s2 = 500.0\nmax_angular_velocity_deg_s = 600.0\n\n\
         [sections]\npoints = \"blade.csv\"\nfit = \"{fit}\"\nclosed = true\n\n\
         [probe]\nstandoff_mm = 20.0\n\
         outside = {{ axis_point_mm = [0.0, -15.0, 0.0], axis_direction = [1.0, 0.0, 0.0] }}\n\
         x_axis = \"line\"\n\n\
         [transitions]\nretract_mm = 15.0\nmax_velocity_mm_s = 200.0\n\
         max_acceleration_mm_s2 = 2000.0\n"
    );
    let cfg = ScanConfig::parse(&config, &dir.join("blade.toml")).map_err(|e| e.to_string())?;
    let scan = Scan::new(&cfg).map_err(|e| e.to_string());
    fs::remove_dir_all(&dir).unwrap();
    scan
}

#[test]
fn tapering_blades_measured_all_round_plan_with_the_smoothing_splines_default() {
    // On main: (k 0.5, 200 points) the spline planned and the smoothing spline refused its
    // exact points ("section 0: 12 of 200 points lie more than 6 robust standard deviations
    // (2.828e-8 mm)"); (k 0.8, 1600 points, a trailing edge of 0.05 mm) both were refused:
    // "the normal plane of section index 0 at u = 93.37 mm does not cross section index 1",
    // round the nose, where the crossing moves fast and Newton's step from the last tick's
    // crossing jumped to the far flank and back for ever. Now exact points get the curve
    // through them, the spline's, and a crossing Newton misses is sought again by damped steps.
    for (k, n, a_tip) in [(0.5, 200, 27.0), (0.8, 1600, 28.0)] {
        let scans: Vec<Scan> = ["spline", "smoothing-spline"]
            .iter()
            .map(|fit| {
                blade_scan(k, n, a_tip, fit)
                    .unwrap_or_else(|e| panic!("k {k}, {n} points, {fit}: {e}"))
            })
            .collect();
        let summary = serde_json::to_value(scans[1].summary()).unwrap();
        for line in summary["per_line"].as_array().unwrap() {
            let fit = &line["fit"];
            assert_eq!(fit["points_rejected"], 0, "{fit}");
            assert_eq!(fit["smoothing"]["lambda_mm3"], 0.0, "{fit}");
        }
        // the same curves, so the same scan to round-off
        let (a, b): (Vec<_>, Vec<_>) = (scans[0].ticks().collect(), scans[1].ticks().collect());
        assert_eq!(a.len(), b.len(), "k {k}");
        let worst = a
            .iter()
            .zip(&b)
            .map(|(p, q)| (Vector3::from(p.position_mm) - Vector3::from(q.position_mm)).norm())
            .fold(0.0, f64::max);
        println!("k {k}, {n} points: the two scans' tool points within {worst:e} mm");
        assert!(worst < 1e-9, "k {k}: {worst} mm");
    }
}
