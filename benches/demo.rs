//! The demo's whole plan: three methods, analysis, IK, every CSV, written to a scratch folder
//! and discarded (never committed), as `lieplan demo` does without the report.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::demo;
use lieplan::io::output::OutputDir;
use lieplan::run::{self, Naming, Prepared};
use std::path::Path;

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("lieplan-bench-demo-{}", std::process::id()));
    let mut g = c.benchmark_group("demo");
    g.sample_size(20);
    g.bench_function("prepare (fit 2011 points, robot)", |b| {
        b.iter(|| {
            Prepared::new(
                &demo::config(),
                Path::new("demo"),
                Some(demo::laser_points()),
            )
            .unwrap()
        })
    });
    let prepared = Prepared::new(
        &demo::config(),
        Path::new("demo"),
        Some(demo::laser_points()),
    )
    .unwrap();
    g.bench_function("whole plan, 11050 ticks, 3 methods, IK, CSVs", |b| {
        b.iter(|| {
            let mut out = OutputDir::new(&dir).unwrap();
            run::run(&prepared.request(), &mut out, Naming::EveryMethod).unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
