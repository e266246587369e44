//! The demo's whole plan: three methods, analysis, IK (`Plan::new`), every CSV
//! (`Plan::write_into`), written to a scratch folder and discarded (never committed), as
//! `lieplan demo` does without the report.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::testing::output::OutputDir;
use lieplan::testing::planner::PlanSetup;
use lieplan::{testing::demo, FileNames, Plan, WriteOptions};

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("lieplan-bench-demo-{}", std::process::id()));
    let mut g = c.benchmark_group("demo");
    g.sample_size(20);
    g.bench_function("prepare (fit 2011 points, robot)", |b| {
        b.iter(|| PlanSetup::new(&demo::plan_config()).unwrap())
    });
    let prepared = PlanSetup::new(&demo::plan_config()).unwrap();
    g.bench_function("Plan::new, 11050 ticks, 3 methods, IK", |b| {
        b.iter(|| Plan::from_setup(prepared.clone(), "demo".into()).unwrap())
    });
    let plan = Plan::from_setup(prepared.clone(), "demo".into()).unwrap();
    let options = WriteOptions {
        report: false,
        file_names: FileNames::EveryMethod,
        ..WriteOptions::default()
    };
    g.bench_function("Plan::write_into, 11050 ticks, 4 CSVs", |b| {
        b.iter(|| {
            let mut out = OutputDir::new(&dir).unwrap();
            plan.write_into(&mut out, &options).unwrap()
        })
    });
    g.bench_function("Plan::ticks, 11050 ticks with joints", |b| {
        b.iter(|| plan.ticks().map(|t| t.position_mm[0]).sum::<f64>())
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
