//! CSV row formatting: one 27-column trajectory row, one 20-column joints row; and reading
//! point files of n and 64n points, whose times should stand in a ratio near 64 (reading is
//! linear in the file's size; a rescan or copy per line would give ~4096). This was a timed
//! test in tests/points.rs, which a loaded machine made fail; a complexity is measured here.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lieplan::so3;
use lieplan::testing::csv::{RowWriter, TrajectoryRow};
use nalgebra::Vector3;
use std::hint::black_box;
use std::io::Write as _;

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

/// `n` points on a helix, as `x y z` lines or a `x,y,z,section` CSV.
fn write_points(path: &std::path::Path, n: usize, csv: bool) {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).expect("a scratch file"));
    if csv {
        writeln!(w, "x,y,z,section").expect("written");
    }
    for i in 0..n {
        let t = i as f64 * 1e-3;
        let (x, y, z) = (100.0 * t.cos(), 100.0 * t.sin(), 0.5 * i as f64);
        if csv {
            writeln!(w, "{x},{y},{z},{}", i / 1000).expect("written");
        } else {
            writeln!(w, "{x} {y} {z}").expect("written");
        }
    }
}

fn bench_read(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("lieplan-bench-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    let mut group = c.benchmark_group("read points");
    group.sample_size(10);
    for csv in [false, true] {
        for n in [2_000usize, 128_000] {
            let ext = if csv { "csv" } else { "xyz" };
            let path = dir.join(format!("points-{n}.{ext}"));
            write_points(&path, n, csv);
            group.bench_with_input(BenchmarkId::new(ext, n), &path, |b, path| {
                b.iter(|| black_box(lieplan::testing::points::read_points(path).map(|s| s.len())))
            });
        }
    }
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench, bench_read);
criterion_main!(benches);
