//! Closed profiles (`closed = true`) against independent references: scipy's
//! `CubicSpline(bc_type="periodic")` for the periodic interpolating spline, a dense numpy solve
//! of the periodic penalised least-squares problem for the periodic smoothing spline, its
//! trace and V(λ) (tests/oracle/closed_oracle.py), a noisy circle's radius (closed form), the
//! seam's continuity and normals, and spikes across the seam. (The surface normal of closed
//! sections is a unit test in src/scan/surface.rs.) The interpreter is `$LIEPLAN_PYTHON` or
//! scripts/test.sh's venv (tests/common); LIEPLAN_SKIP_SCIPY=1 skips the oracle cases visibly.

use std::f64::consts::TAU;

use lieplan::testing::path::{
    fit_points, CubicSpline, Curve, FitSpec, OutlierRule, SmoothingSpline,
};
use lieplan::testing::path::{Smoother, Smoothing};
use nalgebra::Vector3;
use serde_json::{json, Value};

mod common;
use common::{floats, Noise};

/// The oracle's answers to `cases`, or `None` when skipped visibly.
fn oracle(cases: Vec<Value>) -> Option<Vec<Value>> {
    let request = json!({ "cases": cases });
    let v = common::oracle(
        "closed-profile oracle",
        "LIEPLAN_SKIP_SCIPY",
        "tests/oracle/closed_oracle.py",
        &request,
    )?;
    Some(v["results"].as_array().unwrap().clone())
}

/// A closed 3-D profile with uneven spacing: a wobbly ellipse, n points, optional noise.
fn wobbly(n: usize, sigma: f64, seed: u64) -> Vec<Vector3<f64>> {
    let mut noise = Noise(seed);
    (0..n)
        .map(|i| {
            let a = TAU * (i as f64 + 0.35 * (0.9 * i as f64).sin()) / n as f64;
            Vector3::new(
                25.0 * a.cos() + sigma * noise.gauss(),
                9.0 * a.sin() + 1.5 * (3.0 * a).cos() + sigma * noise.gauss(),
                2.0 * (2.0 * a).sin() + sigma * noise.gauss(),
            )
        })
        .collect()
}

fn smoothing_spec(smoothing: Smoothing, closed: bool) -> FitSpec {
    FitSpec::SmoothingSpline {
        smoothing,
        outliers: OutlierRule::default(),
        closed,
    }
}

#[test]
fn the_periodic_interpolating_spline_is_scipys() {
    let pts = wobbly(37, 0.0, 1);
    let spline = CubicSpline::periodic_through(&pts).unwrap();
    let (_, period) = spline.domain();
    // every knot, three points inside every span, and the seam's two ends
    let mut at: Vec<f64> = Vec::new();
    for w in spline.knots().windows(2) {
        for f in [0.0, 0.21, 0.5, 0.93] {
            at.push(w[0] + f * (w[1] - w[0]));
        }
    }
    at.push(period);
    let points: Vec<[f64; 3]> = pts.iter().map(|p| [p.x, p.y, p.z]).collect();
    let Some(r) = oracle(vec![
        json!({"kind": "interpolate", "points": points, "at": at}),
    ]) else {
        return;
    };
    let knots = floats(&r[0]["knots"]);
    assert_eq!(knots.len(), spline.knots().len());
    for (a, b) in knots.iter().zip(spline.knots()) {
        assert!((a - b).abs() < 1e-12, "knot {a} vs {b}");
    }
    let curve = Curve::Spline(spline);
    let (mut worst, mut worst2) = (0.0f64, 0.0f64);
    for (k, &u) in at.iter().enumerate() {
        let want = floats(&r[0]["values"][k]);
        let want2 = floats(&r[0]["second"][k]);
        let (got, got2) = (curve.point(u), curve.second_derivative(u));
        for c in 0..3 {
            worst = worst.max((got[c] - want[c]).abs());
            worst2 = worst2.max((got2[c] - want2[c]).abs());
        }
    }
    // coordinates of 25 mm: 1e-10 mm leaves four decades above the two solvers' round-off
    // (measured 7.1e-15 mm and 6.4e-16 /mm)
    eprintln!("periodic spline vs scipy: {worst:e} mm, X'' {worst2:e} /mm");
    assert!(worst < 1e-10, "{worst:e}");
    assert!(worst2 < 1e-10, "{worst2:e}");
}

#[test]
fn the_periodic_smoother_is_the_dense_penalised_least_squares_solution() {
    // uneven knots round a period, two columns
    let mut noise = Noise(7);
    let n = 48;
    let mut t = Vec::with_capacity(n);
    let mut at = 0.0;
    for _ in 0..n {
        t.push(at);
        at += 0.3 + 0.4 * noise.uniform();
    }
    let period = at;
    let columns: Vec<Vec<f64>> = (0..2)
        .map(|c| {
            t.iter()
                .map(|x| (TAU * x / period * (c + 1) as f64).sin() * 3.0 + 0.1 * noise.gauss())
                .collect()
        })
        .collect();
    let cols: Vec<&[f64]> = columns.iter().map(Vec::as_slice).collect();
    let smoother = Smoother::periodic(&t, period).unwrap();
    let lambdas = [1e-3, 0.05, 1.0, 40.0];
    let cases = lambdas
        .iter()
        .map(|&lam| json!({"kind": "dense", "t": t, "period": period, "columns": columns, "lam": lam}))
        .collect();
    let Some(r) = oracle(cases) else {
        return;
    };
    for (k, &lam) in lambdas.iter().enumerate() {
        let fit = smoother.solve(lam, &cols).unwrap();
        let worst = (0..2)
            .flat_map(|c| {
                let want = floats(&r[k]["values"][c]);
                fit.values[c]
                    .iter()
                    .zip(want)
                    .map(|(a, b)| (a - b).abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max);
        let lev = floats(&r[k]["leverage"]);
        let worst_lev = (0..n)
            .map(|i| (fit.leverage[i] - lev[i]).abs())
            .fold(0.0, f64::max);
        let trace = r[k]["trace"].as_f64().unwrap();
        let gcv = r[k]["gcv"].as_f64().unwrap();
        eprintln!(
            "λ {lam}: values {worst:e}, leverage {worst_lev:e}, tr A {} vs {trace}, V {} vs {gcv}",
            fit.effective_dof, fit.gcv
        );
        // the dense route inverts I + λK, whose error grows with λ (measured: values within
        // 1.3e-15 at λ = 1e-3 up to 5.8e-13 at λ = 40, of values of 3): 1e-9 leaves three
        // decades
        assert!(worst < 1e-9, "λ {lam}: {worst:e}");
        assert!(worst_lev < 1e-9, "λ {lam}: {worst_lev:e}");
        assert!((fit.effective_dof - trace).abs() < 1e-8, "λ {lam}");
        assert!((fit.gcv / gcv - 1.0).abs() < 1e-8, "λ {lam}");
    }
    // GCV's λ is a minimum of the dense V(λ) too
    let chosen = smoother.fit(Smoothing::Gcv, &cols).unwrap();
    let around = [0.8, 1.25];
    let cases = around
        .iter()
        .map(|f| json!({"kind": "dense", "t": t, "period": period, "columns": columns, "lam": chosen.lambda * f}))
        .collect();
    let Some(r) = oracle(cases) else {
        return;
    };
    for v in &r {
        assert!(v["gcv"].as_f64().unwrap() >= chosen.gcv * (1.0 - 1e-12));
    }
}

#[test]
fn the_closed_smoothing_spline_is_the_dense_solution_per_coordinate_against_the_chord() {
    let pts = wobbly(60, 0.05, 3);
    let lam = 0.8;
    let s = SmoothingSpline::fit_closed(&pts, Smoothing::Lambda(lam)).unwrap();
    let points: Vec<[f64; 3]> = pts.iter().map(|p| [p.x, p.y, p.z]).collect();
    let Some(r) = oracle(vec![json!({"kind": "chord", "points": points, "lam": lam})]) else {
        return;
    };
    let knots = floats(&r[0]["knots"]);
    let spline = s.spline();
    let mut worst = 0.0f64;
    for (i, &t) in knots.iter().enumerate() {
        assert!((spline.knots()[i] - t).abs() < 1e-12);
        let p = spline.point(t);
        for c in 0..3 {
            worst = worst.max((p[c] - r[0]["values"][c][i].as_f64().unwrap()).abs());
        }
    }
    let period = r[0]["period"].as_f64().unwrap();
    assert!((spline.domain().1 - period).abs() < 1e-12);
    eprintln!(
        "closed smoothing spline vs dense numpy: {worst:e} mm; tr A {} vs {}",
        s.effective_dof(),
        r[0]["trace"]
    );
    assert!(worst < 1e-9, "{worst:e}");
    assert!((s.effective_dof() - r[0]["trace"].as_f64().unwrap()).abs() < 1e-8);
}

/// The circle of radius 20 mm, `n` points evenly round it, radial Gaussian noise σ.
fn noisy_circle(n: usize, sigma: f64, seed: u64) -> Vec<Vector3<f64>> {
    let mut noise = Noise(seed);
    (0..n)
        .map(|i| {
            let a = TAU * i as f64 / n as f64;
            let r = 20.0 + sigma * noise.gauss();
            Vector3::new(r * a.cos(), r * a.sin(), 0.0)
        })
        .collect()
}

/// Angle (rad) between the curve's tangent at u and the true circle's at the same point.
fn tangent_error(curve: &Curve, u: f64) -> f64 {
    let (x, d) = (curve.point(u), curve.derivative(u));
    let truth = Vector3::new(-x.y, x.x, 0.0).normalize();
    let t = d.normalize();
    t.cross(&truth).norm().asin()
}

#[test]
fn a_noisy_circle_closed_keeps_its_radius_and_its_seam_is_like_anywhere_else() {
    let (n, sigma) = (2000, 0.005);
    let pts = noisy_circle(n, sigma, 11);
    let fitted = fit_points(&pts, &smoothing_spec(Smoothing::Gcv, true)).unwrap();
    assert!(
        fitted.rejection.rejected.is_empty(),
        "Gaussian noise rejects nothing"
    );
    let curve = &fitted.curve;
    assert!(curve.is_closed());
    let (_, period) = curve.domain();
    // the mean radius over 20,000 parameters: within 4σ/√n (4.5e-4 mm) of the truth
    let m = 20_000;
    let mean_r = (0..m)
        .map(|k| curve.point(period * (k as f64 + 0.5) / m as f64).norm())
        .sum::<f64>()
        / m as f64;
    let bound = 4.0 * sigma / (n as f64).sqrt();
    eprintln!(
        "closed circle: mean radius {mean_r} mm (error {:e}, bound {bound:e})",
        mean_r - 20.0
    );
    assert!((mean_r - 20.0).abs() < bound, "{mean_r}");
    // C² across the seam: X, X', X'' from the first span at 0 and from the last at the period
    let scale = [20.0, 1.0, 1.0 / 20.0];
    let pairs = [
        (curve.point(0.0), curve.point(period)),
        (curve.derivative(0.0), curve.derivative(period)),
        (
            curve.second_derivative(0.0),
            curve.second_derivative(period),
        ),
    ];
    for (k, (a, b)) in pairs.iter().enumerate() {
        let e = (a - b).norm() / scale[k];
        eprintln!("seam: derivative {k} jumps by {e:e} (relative)");
        assert!(e < 1e-9, "derivative {k}: {e:e}");
    }
    // the tangent's error (as the normal's) in windows of 2 mm round the circle: the window
    // astride the seam is no worse than twice the median window (the open fit's, for contrast,
    // has natural ends there)
    let windows = 60;
    let width = period / windows as f64;
    let rms_in = |c: &Curve, from: f64| {
        let k = 200;
        let p = c.domain().1;
        ((0..k)
            .map(|j| {
                let u = (from + width * (j as f64 + 0.5) / k as f64).rem_euclid(p);
                tangent_error(c, u).powi(2)
            })
            .sum::<f64>()
            / k as f64)
            .sqrt()
    };
    let mut all: Vec<f64> = (1..windows)
        .map(|w| rms_in(curve, w as f64 * width - 0.5 * width))
        .collect();
    all.sort_by(f64::total_cmp);
    let median = all[all.len() / 2];
    let seam = rms_in(curve, -0.5 * width);
    let open = fit_points(&pts, &smoothing_spec(Smoothing::Gcv, false)).unwrap();
    let open_seam = {
        // its two ends' windows
        let (_, end) = open.curve.domain();
        0.5 * (rms_in(&open.curve, 0.0) + rms_in(&open.curve, end - width))
    };
    eprintln!(
        "tangent error rms: seam {seam:e} rad, median window {median:e}, worst {:e}; open fit at its ends {open_seam:e}",
        all[all.len() - 1]
    );
    assert!(seam < 2.0 * median, "seam {seam:e}, median {median:e}");
}

#[test]
fn spikes_on_a_closed_profile_are_rejected_across_the_seam() {
    let n = 2000;
    let sigma = 0.005;
    let mut pts = noisy_circle(n, sigma, 5);
    // spikes of 20σ to 60σ outward, at the seam (both sides) and elsewhere
    let spikes = [0usize, 1, 700, 1998, 1999];
    for (k, &i) in spikes.iter().enumerate() {
        let r = pts[i].norm();
        pts[i] *= (r + sigma * (20.0 + 10.0 * k as f64)) / r;
    }
    for smoothing in [Smoothing::Gcv, Smoothing::Noise { rms_mm: sigma }] {
        let f = fit_points(&pts, &smoothing_spec(smoothing, true)).unwrap();
        assert_eq!(f.rejection.rejected, spikes, "{smoothing:?}");
        assert!(f.curve.is_closed());
        // the first point was a spike: the curve starts at the smoothed second kept point
        let (_, period) = f.curve.domain();
        assert!((f.curve.point(0.0) - f.curve.point(period)).norm() < 1e-12);
    }
    // a profile that repeats its first point at the end: the repeat is dropped, not refused
    let mut repeated = noisy_circle(400, sigma, 9);
    repeated.push(repeated[0]);
    let f = fit_points(&repeated, &smoothing_spec(Smoothing::Gcv, true)).unwrap();
    let r = f.report();
    assert_eq!((r.points, r.points_used, r.points_rejected), (401, 400, 0));
}

#[test]
fn a_polynomial_cannot_close_and_the_error_names_the_key() {
    let dir = std::env::temp_dir().join(format!("lieplan-closed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let points = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/blade-section-closed/section.csv");
    let config = dir.join("closed-polynomial.toml");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/blade-section-closed/blade-section-closed.toml"),
    )
    .unwrap()
    .replace(
        "points = \"section.csv\"",
        &format!("points = {:?}", points.to_str().unwrap()),
    )
    .replace("fit = \"smoothing-spline\"", "fit = \"polynomial\"");
    std::fs::write(&config, text).unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["plan", config.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("path.closed") && err.contains("a polynomial cannot close"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn a_scan_of_closed_sections_runs_once_round_each_with_the_normals_away_from_the_axis() {
    // five closed elliptic sections (20 × 6 mm) along x, 400 exact points each, scanned with
    // the outside rule that holds all round: away from the x axis
    let dir = std::env::temp_dir().join(format!("lieplan-closed-scan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ellipse = |t: f64| (20.0 * t.cos(), 6.0 * t.sin());
    let mut csv = String::from("section,x,y,z\n");
    for s in 0..5 {
        for i in 0..400 {
            let (y, z) = ellipse(TAU * i as f64 / 400.0);
            csv.push_str(&format!("{s},{},{y},{z}\n", 10.0 * s as f64));
        }
    }
    std::fs::write(dir.join("ellipses.csv"), csv).unwrap();
    let config = "[motion]\nperiod_s = 0.004\nmax_velocity_mm_s = 100.0\n\
        max_acceleration_mm_s2 = 500.0\nmax_angular_velocity_deg_s = 60.0\n\n\
        [sections]\npoints = \"ellipses.csv\"\nfit = \"smoothing-spline\"\nclosed = true\n\n\
        [probe]\nstandoff_mm = 20.0\n\
        outside = { axis_point_mm = [0.0, 0.0, 0.0], axis_direction = [1.0, 0.0, 0.0] }\n\
        x_axis = \"line\"\n\n\
        [transitions]\nretract_mm = 15.0\nmax_velocity_mm_s = 200.0\nmax_acceleration_mm_s2 = 2000.0\n";
    std::fs::write(dir.join("scan.toml"), config).unwrap();
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_lieplan"))
        .args(["scan", dir.join("scan.toml").to_str().unwrap(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    // the perimeter by 200,000 chords (short of the truth by ~1e-9 mm)
    let m = 200_000;
    let perimeter: f64 = (0..m)
        .map(|k| {
            let (a, b) = (
                ellipse(TAU * k as f64 / m as f64),
                ellipse(TAU * (k + 1) as f64 / m as f64),
            );
            (b.0 - a.0).hypot(b.1 - a.1)
        })
        .sum();
    let lines = s["per_line"].as_array().unwrap();
    assert_eq!(lines.len(), 5);
    for line in lines {
        let length = line["curve_length_mm"].as_f64().unwrap();
        // exact points: the periodic spline's length is the ellipse's to ~1e-8 mm
        assert!(
            (length - perimeter).abs() < 1e-6,
            "line {}: {length} mm, perimeter {perimeter} mm",
            line["line"]
        );
        assert_eq!(line["normals_against_outside"], 0, "{line}");
        for i in 0..3 {
            let (a, b) = (
                line["start_mm"][i].as_f64().unwrap(),
                line["end_mm"][i].as_f64().unwrap(),
            );
            assert!((a - b).abs() < 1e-9, "once round: {a} vs {b}");
        }
    }
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    /// A star-shaped closed profile: n points at increasing, uneven angles, radii 10 to 30 mm,
    /// a random tilt out of plane.
    fn star(n: usize, seed: u64) -> Vec<Vector3<f64>> {
        let mut noise = Noise(seed | 1);
        let mut angles: Vec<f64> = (0..n).map(|_| noise.uniform()).collect();
        angles.sort_by(f64::total_cmp);
        angles.dedup();
        angles
            .iter()
            .map(|&a| {
                let (t, r) = (TAU * a, 10.0 + 20.0 * noise.uniform());
                Vector3::new(r * t.cos(), r * t.sin(), 0.3 * r * (t + 0.7).sin())
            })
            .collect()
    }

    proptest! {
        #![proptest_config(common::proptest_config(48))]

        /// Random closed profiles and λ: the periodic spline passes through every point and the
        /// periodic smoothing spline is C² across its seam, its leverages in [0, 1] and tr A
        /// between 1 (the constant) and n (interpolation).
        #[test]
        fn closed_fits_are_periodic_and_c2_at_the_seam(
            n in 5usize..80,
            seed in any::<u64>(),
            log_lambda in -4.0..4.0f64,
        ) {
            let pts = star(n, seed);
            let spline = CubicSpline::periodic_through(&pts).unwrap();
            for (p, &k) in pts.iter().zip(spline.knots()) {
                // through every point, to round-off of 30 mm coordinates
                prop_assert!((spline.point(k) - p).norm() < 1e-11);
            }
            let lambda = 10f64.powf(log_lambda);
            let s = SmoothingSpline::fit_closed(&pts, Smoothing::Lambda(lambda)).unwrap();
            let c = Curve::SmoothingSpline(s.clone());
            let (_, period) = c.domain();
            let scale = 1.0 + pts.iter().map(|p| p.norm()).fold(0.0, f64::max);
            prop_assert!((c.point(0.0) - c.point(period)).norm() < 1e-10 * scale);
            prop_assert!((c.derivative(0.0) - c.derivative(period)).norm() < 1e-8);
            // X'' of spans of a few mm: its round-off grows as the spans shrink
            prop_assert!(
                (c.second_derivative(0.0) - c.second_derivative(period)).norm() < 1e-8,
                "{:e}",
                (c.second_derivative(0.0) - c.second_derivative(period)).norm()
            );
            let dof = s.effective_dof();
            prop_assert!(dof > 1.0 - 1e-9 && dof < pts.len() as f64 + 1e-9, "{dof}");
        }
    }
}
