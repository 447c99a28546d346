//! One flight-loop iteration's compute: the IMU samples of a 20 ms cycle (4 at 200 Hz)
//! through the estimator, the lidar fusion, control, allocation, ESC/servo mapping and the
//! encoding of the command and heartbeat frames.

use criterion::{criterion_group, criterion_main, Criterion};
use drone::board::Message;
use drone::config::Config;
use drone::flight::FlightCore;
use drone::tfmini::Frame;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut core = FlightCore::new(Config::default()).expect("the default configuration is valid");
    let mut t = 0.0;
    let cycle = |core: &mut FlightCore, t: f64| {
        for k in 0..4 {
            let w = 0.01 * (k as f64 + t).sin();
            core.on_imu_arrays([0.05, -0.02, 9.8], [w, -w, 0.5 * w], [0.40, 0.01, -0.10]);
        }
        core.on_lidar(&Frame {
            dist_cm: 60,
            strength: 900,
            temp_raw: 2248,
        });
        core.on_board(&Message::Heartbeat { seq: 1 });
        let tick = core.tick(t);
        let mut out = core.message(&tick.command).encode().to_vec();
        out.extend_from_slice(&core.heartbeat().encode());
        out
    };
    // 2 s of pre-arm calibration at rest, then the switch on: the benchmark flies armed
    for _ in 0..150 {
        t += 0.02;
        cycle(&mut core, t);
    }
    core.request_arm(true);
    t += 0.02;
    cycle(&mut core, t);
    assert_eq!(
        core.mode(),
        drone::flight::Mode::Armed,
        "the benchmark must fly armed"
    );
    c.bench_function("flight_loop_iteration_compute", |b| {
        b.iter(|| {
            t += 0.02;
            black_box(cycle(&mut core, t))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
