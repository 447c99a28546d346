//! Tuning cost: one (k_p, k_b) evaluation over 60 s of 200 Hz gimbal data, and a 10 x 10
//! grid on all cores (the 50 x 50 figure is in scripts/bench_rig.py).

use controller::estimation::filter::FilterGains;
use criterion::{criterion_group, criterion_main, Criterion};
use gimbal_rig::backend::{open_rig, BackendOptions, Rig};
use gimbal_rig::gimbal::Gimbal;
use gimbal_rig::log::{self, LogWriter, RunSettings};
use gimbal_rig::runner::{self, Clock};
use gimbal_rig::tune::{self, Grid};
use std::sync::atomic::AtomicBool;

fn make_log(path: &std::path::Path) {
    let g = Gimbal::default();
    let opts = BackendOptions {
        baud: 1_000_000,
        fast: true,
        mag_axes: "-x,y,z".into(),
        imu_axes: "x,y,z".into(),
        ..Default::default()
    };
    let mut rig = open_rig(&opts, &g).unwrap();
    let s = RunSettings {
        amplitude_deg: 20.0,
        frequencies_hz: vec![1.0],
        duration_s: 60.0,
        axes: "both".into(),
        rate_hz: 200.0,
        k_p: FilterGains::PAPER.k_p,
        k_b: FilterGains::PAPER.k_b,
        acc_cutoff_hz: Some(10.0),
        gyro_cutoff_hz: Some(40.0),
        mag_cutoff_hz: Some(10.0),
        gimbal: g,
        backend: rig.backend.clone(),
        port: rig.port.clone(),
        i2c: rig.i2c.clone(),
        sim: rig.sim_cfg.clone(),
        mag_calibration: None,
        started: "bench".into(),
    };
    runner::prepare(&mut rig.bus, &g, 20.0).unwrap();
    let mut w = LogWriter::create(path, &s).unwrap();
    let bus = rig.sim.as_ref().unwrap().bus.clone();
    let set = move |t: f64| bus.lock().unwrap().advance_to(t);
    let Rig { bus, imu, .. } = &mut rig;
    runner::run(
        bus,
        imu,
        &s,
        None,
        &mut w,
        &AtomicBool::new(false),
        Clock::Simulated(&set),
        |_, _| {},
    );
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.csv");
    make_log(&path);
    let lg = log::read(&path).unwrap();
    let prepared = vec![tune::prepare(&lg).unwrap()];
    let mut g = c.benchmark_group("tune_60s_200Hz");
    g.sample_size(10);
    g.bench_function("one_grid_point", |b| {
        b.iter(|| tune::evaluate(&prepared, 2.0, 0.02, 5.0).unwrap())
    });
    g.bench_function("grid_10x10_all_cores", |b| {
        b.iter(|| {
            tune::tune(
                &prepared,
                Grid {
                    n: 10,
                    ..Grid::default()
                },
                5.0,
                &|_, _| {},
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
