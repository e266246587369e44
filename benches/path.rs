//! Placing the demo's 11,050 ticks by arc length on each curve kind, and the 1953 ticks of
//! the fuzzer's wild quintic (tests/data/fuzz_slow_cusp.toml; docs/hardening.md, finding 8).

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::profile::{Limits, Profile};
use lieplan::testing::demo;
use lieplan::testing::path::{self, Section};
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let pts = demo::laser_points();
    let limits = Limits {
        period_s: 1e-3,
        max_velocity_mm_s: 100.0,
        max_acceleration_mm_s2: 100.0,
        max_jerk_mm_s3: None,
    };
    let curves = [
        (
            "line",
            path::line(Vector3::zeros(), Vector3::new(1004.9, 0.0, 0.0)).unwrap(),
        ),
        (
            "quadratic",
            path::fit_polynomial(&pts, 2, Some(Vector3::x())).unwrap(),
        ),
        ("spline", path::fit_spline(&pts).unwrap()),
        ("polyline", path::polyline(&pts).unwrap()),
    ];
    c.bench_function("fit quadratic to 2011 points", |b| {
        b.iter(|| path::fit_polynomial(black_box(&pts), 2, Some(Vector3::x())).unwrap())
    });
    c.bench_function("fit spline to 2011 points", |b| {
        b.iter(|| path::fit_spline(black_box(&pts)).unwrap())
    });
    for (name, curve) in curves {
        let section = Section::new(curve, None, None, pts.first().copied()).unwrap();
        let p = Profile::new(section.length_mm, &limits).unwrap();
        bench_placement(c, name, &section, &p);
    }
    // A degree-5 fit whose terms cancel 10⁶-fold: 16 ms a tick before finding 8 was fixed.
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/fuzz_slow_cusp.txt");
    let wild = lieplan::testing::points::read_points(std::path::Path::new(data)).unwrap();
    let curve = path::fit_polynomial(&wild.points, 5, None).unwrap();
    let section = Section::new(
        curve,
        Some(Vector3::new(300.0, 160.0, 53.6)),
        Some(Vector3::new(300.0, 40.0, 50.0)),
        None,
    )
    .unwrap();
    let limits = Limits {
        period_s: 2e-3,
        max_velocity_mm_s: 80.0,
        max_acceleration_mm_s2: 400.0,
        max_jerk_mm_s3: None,
    };
    let p = Profile::new(section.length_mm, &limits).unwrap();
    bench_placement(c, "wild_quintic", &section, &p);
}

/// Every tick of `p` placed on `section` by one cursor.
fn bench_placement(c: &mut Criterion, name: &str, section: &Section, p: &Profile) {
    c.bench_function(&format!("place on {name} (x{})", p.n() + 1), |b| {
        b.iter(|| {
            let mut cursor = section.cursor();
            let mut acc = 0.0;
            for k in 0..=p.n() {
                acc += cursor.at(p.distance_mm(k)).unwrap().position.z;
            }
            black_box(acc)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
