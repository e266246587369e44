//! Drawing the report for a demo-sized plan (11,050 ticks, three methods, robot): every
//! figure and the page, rendered in memory.

use criterion::{criterion_group, criterion_main, Criterion};
use lieplan::testing::demo::fixture::{synthetic, SyntheticPlan};
use lieplan::testing::report::render_report;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let fixture = synthetic(&SyntheticPlan::demo()).unwrap();
    let mut g = c.benchmark_group("report");
    g.sample_size(20);
    g.bench_function("render demo-sized report (12 SVGs + page)", |b| {
        b.iter(|| black_box(render_report(&fixture.input()).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
