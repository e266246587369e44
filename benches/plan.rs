//! Each orientation method, per pose, on the paper's end poses.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::Method;
use lieplan::{
    so3,
    testing::{demo, tol},
};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let a0 =
        so3::try_from_matrix(&demo::matrix(&demo::A0), tol::USER_MATRIX_ORTHOGONALITY).unwrap();
    let an =
        so3::try_from_matrix(&demo::matrix(&demo::AN), tol::USER_MATRIX_ORTHOGONALITY).unwrap();
    for m in Method::ALL {
        let i = m.interpolator(&a0, &an);
        c.bench_function(&format!("{} pose (x1000)", m.name()), |b| {
            b.iter(|| {
                for k in 0..1000 {
                    black_box(i.pose(black_box(k as f64 * 1e-3)));
                }
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
