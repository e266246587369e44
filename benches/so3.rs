//! exp and log, timed separately in the small-angle, generic and near-π regimes.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use lieplan::so3;
use nalgebra::Vector3;
use std::hint::black_box;

fn inputs(angle: f64) -> Vec<Vector3<f64>> {
    // seeded, deterministic axes
    (0..1024)
        .map(|i| {
            let a = i as f64 * 0.618_033_988_75;
            let z = (a * 7.0).sin();
            let r = (1.0 - z * z).sqrt();
            Vector3::new(r * (a * 13.0).cos(), r * (a * 13.0).sin(), z) * angle
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    for (name, angle) in [
        ("small 1e-6", 1e-6),
        ("generic 1.3", 1.3),
        ("near pi - 1e-9", std::f64::consts::PI - 1e-9),
    ] {
        let ws = inputs(angle);
        let rs: Vec<_> = ws.iter().map(so3::exp).collect();
        c.bench_function(&format!("exp {name} (x1024)"), |b| {
            b.iter_batched(
                || ws.clone(),
                |ws| {
                    for w in &ws {
                        black_box(so3::exp(black_box(w)));
                    }
                },
                BatchSize::SmallInput,
            )
        });
        c.bench_function(&format!("log {name} (x1024)"), |b| {
            b.iter(|| {
                for r in &rs {
                    black_box(so3::log(black_box(r)));
                }
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
