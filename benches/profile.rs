//! The quantised trapezoid: planning it, and s_k, S_k, l_k per tick.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::profile::{Limits, Profile};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let limits = Limits {
        period_s: 1e-3,
        max_velocity_mm_s: 100.0,
        max_acceleration_mm_s2: 100.0,
        max_jerk_mm_s3: None,
    };
    c.bench_function("profile plan", |b| {
        b.iter(|| Profile::new(black_box(1004.9), &limits))
    });
    let p = Profile::new(1004.9, &limits).unwrap();
    c.bench_function("profile per tick, demo (x11050)", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..=p.n() {
                acc += p.distance_mm(k) + p.fraction(k) + p.speed_mm_s(k);
            }
            black_box(acc)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
