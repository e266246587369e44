//! IK per tick along the demo's plan, continuing from the previous tick.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::testing::planner::PlanSetup;
use lieplan::testing::robot::Robot;
use lieplan::Method;
use lieplan::{profile::Profile, testing::demo};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let prepared = PlanSetup::new(&demo::plan_config()).unwrap();
    let robot: &Robot = prepared.robot.as_ref().unwrap();
    let p = Profile::new(prepared.section.length_mm, &prepared.limits).unwrap();
    let interp = Method::LieAlgebra.interpolator(&prepared.start, &prepared.end);
    let mut cursor = prepared.section.cursor();
    let poses: Vec<_> = (0..=p.n())
        .map(|k| {
            (
                cursor.at(p.distance_mm(k)).unwrap().position,
                interp.pose(p.fraction(k)),
            )
        })
        .collect();
    c.bench_function(&format!("IK continuing, demo (x{})", poses.len()), |b| {
        b.iter(|| {
            let mut f = robot.follower(1e-3).unwrap();
            for (k, (x, r)) in poses.iter().enumerate() {
                black_box(f.step(k as u64, k as f64 * 1e-3, x, r).unwrap());
            }
            black_box(f.finish())
        })
    });
    let (x, r) = poses[5000];
    c.bench_function("IK all solutions, one pose", |b| {
        b.iter(|| black_box(robot.solutions(&x, &r)))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
