//! One estimator update (low-pass + TRIAD + eq. 46), the same through the whole
//! `StateEstimator` (plus the lidar altitude and the vertical filter, after calibration),
//! and a replay of 60 s of 200 Hz data.

use controller::estimation::filter::{
    replay, Estimate, Estimator, EstimatorConfig, FilterGains, ImuSample,
};
use controller::estimation::state::StateEstimator;
use controller::estimation::triad;
use controller::so3::{euler_accel_to_body, euler_rates_to_body, Euler, Vec3};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vehicle::sensors::{MagneticModel, SensorModel, SensorNoise, Truth};

fn gimbal(seconds: f64, rate: f64) -> Vec<ImuSample> {
    let mut m = SensorModel::new(
        9.8,
        Vec3::new(0.0, 0.0, 0.1),
        SensorNoise::default(),
        MagneticModel::default(),
        1,
    );
    let (a, w) = (20f64.to_radians(), 2.0 * std::f64::consts::PI);
    (0..(seconds * rate) as usize)
        .map(|k| {
            let t = k as f64 / rate;
            let e = Euler::new(a * (w * t).sin(), a * (w * t).cos(), 0.0);
            let d = Vec3::new(a * w * (w * t).cos(), -a * w * (w * t).sin(), 0.0);
            let dd = Vec3::new(-a * w * w * (w * t).sin(), -a * w * w * (w * t).cos(), 0.0);
            let tr = Truth {
                r: e.to_rotation(),
                omega: euler_rates_to_body(e, &d),
                omega_dot: euler_accel_to_body(e, &d, &dd),
                accel: Vec3::zeros(),
            };
            let r = m.sample(&tr, 1.0 / rate);
            ImuSample {
                t,
                acc: r.acc,
                gyro: r.gyro,
                mag: r.mag,
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let data = gimbal(60.0, 200.0);
    let s = data[100];
    c.bench_function("triad", |b| {
        b.iter(|| triad(black_box(&s.acc), black_box(&s.mag)))
    });
    let mut est = Estimator::new(EstimatorConfig::default());
    est.update(&data[0]).unwrap();
    let mut t = data[0].t;
    c.bench_function("estimator_update_lowpass_triad_eq46", |b| {
        b.iter(|| {
            t += 0.005;
            est.update(black_box(&ImuSample { t, ..s })).unwrap()
        })
    });
    // the flight pipeline: calibrated on the first 2 s at rest, then one IMU sample and a
    // lidar range per update
    let mut se = StateEstimator::new(EstimatorConfig::default(), 9.8).unwrap();
    let still = ImuSample {
        gyro: Vec3::new(0.01, -0.02, 0.015),
        ..s
    };
    let mut t2 = 0.0;
    while se.measured().is_none() {
        se.lidar(t2, 0.5);
        se.imu(&ImuSample { t: t2, ..still }).unwrap();
        t2 += 0.005;
    }
    c.bench_function("state_estimator_imu_lidar_vertical", |b| {
        b.iter(|| {
            t2 += 0.005;
            se.lidar(t2, 0.5);
            se.imu(black_box(&ImuSample { t: t2, ..s })).unwrap();
            black_box(se.measured())
        })
    });
    let mut out = vec![Estimate::default(); data.len()];
    let mut g = c.benchmark_group("replay_60s_200Hz");
    g.sample_size(30);
    g.bench_function("default_config", |b| {
        b.iter(|| replay(&EstimatorConfig::default(), black_box(&data), &mut out).unwrap())
    });
    let bare = EstimatorConfig::unfiltered(FilterGains::default());
    g.bench_function("no_lowpass", |b| {
        b.iter(|| replay(&bare, black_box(&data), &mut out).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
