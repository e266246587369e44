//! CSV row formatting: one 27-column trajectory row, one 20-column joints row.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::io::csv::{RowWriter, TrajectoryRow};
use lieplan::so3;
use nalgebra::Vector3;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let p = Vector3::new(-123.456789012345, 0.000123456789, 98.7654321098765);
    let r = so3::exp(&Vector3::new(0.3553, 2.8753, 0.0439));
    let q = so3::to_quaternion(&r);
    let w = so3::log(&r);
    let av = Vector3::new(1.234e-5, -2.345e-4, 3.456e-6);
    let mut row = RowWriter::new();
    c.bench_function("trajectory row, 27 columns", |b| {
        b.iter(|| {
            row.clear();
            row.trajectory(black_box(&TrajectoryRow {
                k: 5500,
                t_s: 5.5,
                s_mm: 502.4500000001,
                v_mm_s: 100.0,
                l: 0.5000000001,
                position_mm: &p,
                rotation: &r,
                quaternion: &q,
                rotation_vector: &w,
                angular_velocity: &av,
            }));
            black_box(row.as_bytes().len())
        })
    });
    let j = [0.1234567890123, -1.1, 0.5, 2.0e-3, 1.2, -0.7];
    c.bench_function("joints row, 20 columns", |b| {
        b.iter(|| {
            row.clear();
            row.joints(5500, 5.5, black_box(&j), &j, &j);
            black_box(row.as_bytes().len())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
