//! Whole closed-loop runs: 60 s of simulated flight with the plant at 1 kHz.

use controller::params::Params;
use criterion::{criterion_group, criterion_main, Criterion};
use sim::{run, Scenario};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("closed_loop_60s");
    g.sample_size(20);
    let s = Scenario::preset("track").unwrap(); // 60 s, h_max = 1 ms, control 50 Hz
    g.bench_function("plant_1kHz_control_50Hz", |b| {
        b.iter(|| run(&Params::PAPER, &s, |_| {}).unwrap())
    });
    let mut p = Params::PAPER;
    p.control_rate_hz = 1000.0;
    g.bench_function("plant_1kHz_control_1kHz", |b| {
        b.iter(|| run(&p, &s, |_| {}).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
