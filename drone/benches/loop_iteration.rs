//! One flight-loop iteration's compute: the IMU samples of a 20 ms cycle (4 at 200 Hz)
//! through the estimator, the lidar fusion, control, allocation, ESC/servo mapping and the
//! encoding of the command and heartbeat frames; and the MAVLink telemetry of one tick with
//! every stream due (all at the control rate: the worst tick), encoded and sent over UDP.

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
    // a ground station that never reads: once its buffer is full the sends are dropped,
    // which costs no more than a send
    let gcs = std::net::UdpSocket::bind("127.0.0.1:0").expect("a loopback socket");
    let cfg = drone::telemetry::TelemetryConfig {
        enabled: true,
        address: gcs.local_addr().expect("bound").to_string(),
        bind: "127.0.0.1:0".into(),
        heartbeat_hz: 10.0,
        attitude_hz: 50.0,
        position_hz: 50.0,
        status_hz: 50.0,
        ..Default::default()
    };
    let params = drone::params::Params::new(Config::default(), None).expect("the table");
    let mut tel = drone::telemetry::Telemetry::open(&cfg, params, None).expect("telemetry");
    let tick = core.tick(t);
    c.bench_function("telemetry_tick_every_stream_due", |b| {
        b.iter(|| {
            t += 0.1;
            black_box(tel.tick(t, &tick, "", drone::config::PositionSource::None))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
