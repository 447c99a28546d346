//! One recorded sensor stream through every host of the flight core gives the same ticks,
//! bit for bit: the native realistic loop records what it fed its core (a take-off, the
//! figure-eight, the flow module cut mid-flight, the failsafe's descent and landing; and a
//! motion-capture flight), and the stream is replayed through
//! - the flight binary's adapter, each reading through its wire format, across a
//!   pseudo-terminal as from its UART, and through its parser (TFmini-S frames, MSP v2 frames,
//!   board messages; MAVLink ATT_POS_MOCAP datagrams, which come over UDP, without the pty);
//! - the controller FMU in estimator mode, the readings set as its inputs on the 5 ms grid;
//! - a bare core built from the native loop's settings.
//!
//! Commands, estimates and modes must agree on every tick.

use controller::flight::flow::{flow_rates_body, INAV_DEFAULT_OPFLOW_SCALE};
use controller::flight::{BoardEvent, Event, FlightCore, FlowMessage, Mode, PositionPhase, Tick};
use controller::params::Params;
use drone::config::{Config, PositionSource as DroneSource};
use drone::msp::SensorFrame;
use fmu::model::{index_by_name as index, start_values as start, Model};
use fmu::models::controller::BicopterController;
use sim::{PositionSource, RealisticSetup, Scenario};
use std::io::{Read, Write};
use std::sync::Mutex;
use std::time::Duration;

mod common;

/// A pseudo-terminal pair: the bytes a sensor writes at one end are read at the other, as
/// the flight binary reads its UARTs.
struct Wire {
    tx: serialport::TTYPort,
    rx: serialport::TTYPort,
}

/// Creating pty pairs concurrently races inside the library: one at a time.
static PTY: Mutex<()> = Mutex::new(());

impl Wire {
    fn new() -> Self {
        let _g = PTY.lock().unwrap_or_else(|e| e.into_inner());
        let (tx, mut rx) = serialport::TTYPort::pair().expect("a pseudo-terminal");
        serialport::SerialPort::set_timeout(&mut rx, Duration::from_secs(5)).unwrap();
        Self { tx, rx }
    }

    /// Writes `bytes` and reads back as many.
    fn carry(&mut self, bytes: &[u8]) -> Vec<u8> {
        self.tx.write_all(bytes).unwrap();
        let mut got = vec![0; bytes.len()];
        self.rx.read_exact(&mut got).unwrap();
        got
    }
}

fn scenario(source: PositionSource, lost_at: Option<f64>, duration: f64) -> Scenario {
    let mut r = RealisticSetup::new(7);
    r.position.source = source;
    r.position.source_lost_at = lost_at;
    let mut s = Scenario::preset("figure-eight")
        .unwrap()
        .on_realistic(r, true);
    s.duration = duration;
    s
}

/// The flight binary's configuration matching the native loop's settings for `s`.
fn drone_config(s: &Scenario) -> Config {
    let r = s.realistic.unwrap();
    let mut cfg = Config::default();
    cfg.estimator.k_p = r.estimator.k_p;
    cfg.estimator.k_b = r.estimator.k_b;
    let cut = |c: Option<f64>| c.unwrap_or(0.0);
    cfg.estimator.acc_cutoff_hz = cut(r.estimator.acc_cutoff_hz);
    cfg.estimator.gyro_cutoff_hz = cut(r.estimator.gyro_cutoff_hz);
    cfg.estimator.mag_cutoff_hz = cut(r.estimator.mag_cutoff_hz);
    cfg.estimator.vertical_omega = r.estimator.vertical_omega;
    cfg.calibration = r.estimator.calibration;
    let p = &r.position;
    cfg.position.source = match p.source {
        PositionSource::Flow => DroneSource::Flow,
        PositionSource::Mocap => DroneSource::Mocap,
    };
    cfg.position.flow_rate_hz = p.flow.rate_hz;
    cfg.position.flow_counts_per_deg = p.flow.counts_per_deg;
    cfg.position.mocap_latency_s = p.mocap.latency_s;
    cfg.position.gains = s.position.as_ref().unwrap().gains;
    cfg.position.filter = p.filter;
    cfg.position.failsafe = p.failsafe;
    cfg.position.acc_compensation = p.acc_compensation;
    // (the hover of [mission] is not flown with position control; the scenario's is 0 m)
    cfg.mission.z_d = 0.0;
    // the mission is handed over below; the file is only named
    cfg.position.mission = Some("the native loop's reference".into());
    cfg.validate().unwrap();
    cfg
}

/// The stream through the flight binary's adapter and parsers.
fn through_the_flight_binary(s: &Scenario, events: &[Event]) -> Vec<Tick> {
    let core_cfg = sim::realistic::core_config(&Params::PAPER, s, &s.realistic.unwrap());
    let mission = core_cfg.position.as_ref().unwrap().mission.clone();
    let cfg = drone_config(s);
    assert_eq!(
        drone::flight::core_config(&cfg, Some(mission.clone())).unwrap(),
        core_cfg,
        "the flight configuration must be the native loop's settings"
    );
    let mut d = drone::flight::FlightCore::with_position(cfg, mission).unwrap();
    let (mut lidar, mut msp, mut board) = (
        drone::tfmini::Parser::default(),
        drone::msp::Parser::default(),
        drone::board::Parser::default(),
    );
    let (mut lidar_wire, mut flow_wire, mut board_wire) = (Wire::new(), Wire::new(), Wire::new());
    let mut ticks = Vec::new();
    let mut seq = 0;
    let mut mocap_usec = 0;
    for e in events {
        match *e {
            Event::Imu(s) => d.on_imu(&s),
            Event::Lidar(r) => {
                let h = r.expect("the simulated lidar reads whole centimetres");
                let frame = drone::tfmini::Frame {
                    dist_cm: (h * 100.0).round() as u16,
                    strength: 1000,
                    temp_raw: 2248,
                };
                let mut out = Vec::new();
                lidar.feed_into(&lidar_wire.carry(&frame.encode()), &mut out);
                assert_eq!(out.len(), 1);
                d.on_lidar(&out[0]);
            }
            Event::Flow(m) => {
                let bytes = match m {
                    FlowMessage::OpticalFlow(f) => f.frame().encode().unwrap(),
                    FlowMessage::Rangefinder(r) => r.frame().encode().unwrap(),
                };
                let mut out: Vec<drone::msp::Frame> = Vec::new();
                msp.feed_into(&flow_wire.carry(&bytes), &mut out);
                assert_eq!(out.len(), 1);
                d.on_msp_frame(&out[0]);
            }
            Event::Mocap(p) => {
                mocap_usec += 10_000;
                let pose = drone::mocap::MocapPose {
                    t_usec: mocap_usec,
                    position: p,
                    attitude: None,
                    source: drone::mocap::MocapSource::AttPosMocap,
                };
                let bytes = drone::mocap::encode_pose(&pose, Default::default());
                let mut out = Vec::new();
                drone::mocap::decode_datagram(&bytes, &mut out);
                let got = out.pop().unwrap().unwrap();
                d.on_mocap(got.position);
            }
            Event::Board(BoardEvent::Heartbeat) => {
                seq += 1;
                let mut out = Vec::new();
                let bytes = drone::board::Message::Heartbeat { seq }.encode();
                board.feed_into(&board_wire.carry(&bytes), &mut out);
                d.on_board(&out[0]);
            }
            Event::Board(..) => unreachable!("the native loop sends heartbeats only"),
            Event::RequestArm(a) => d.request_arm(a),
            Event::AutoArm(on) => d.set_auto_arm(on),
            Event::Tick(t) => ticks.push(d.tick(t)),
        }
    }
    ticks
}

/// The stream through a bare core from the native loop's settings.
fn through_a_core(s: &Scenario, events: &[Event]) -> Vec<Tick> {
    let cfg = sim::realistic::core_config(&Params::PAPER, s, &s.realistic.unwrap());
    let mut c = FlightCore::new(cfg).unwrap();
    events.iter().filter_map(|e| c.apply(e)).collect()
}

/// What the FMU reports at a tick, and the same read off a recorded tick.
fn fmu_view(v: &[f64]) -> Vec<f64> {
    let ix = index::<BicopterController>();
    [
        "f_l",
        "f_r",
        "beta_l",
        "beta_r",
        "flight_mode",
        "failsafe",
        "xy_hat[1]",
        "xy_hat[2]",
        "v_xy_hat[1]",
        "v_xy_hat[2]",
        "e_x[1]",
        "e_x[2]",
        "e_x[3]",
        "e_v[1]",
    ]
    .iter()
    .map(|n| v[ix[*n]])
    .collect()
}

fn tick_view(t: &Tick) -> Vec<f64> {
    let a = t.command.actuators;
    let p = t.position.unwrap();
    let failsafe = p.phase.failsafe_code() as f64;
    // the position law's errors while it runs, 0 when it does not (the failsafe's descent,
    // the ground)
    let law = t.law.and_then(|l| l.position);
    let e_x = law.map_or([0.0; 3], |l| [l.e_x.x, l.e_x.y, l.e_x.z]);
    let e_v = law.map_or(0.0, |l| l.e_v.x);
    vec![
        a.f_l,
        a.f_r,
        a.beta_l,
        a.beta_r,
        t.mode.code() as f64,
        failsafe,
        p.xy[0],
        p.xy[1],
        p.v_xy[0],
        p.v_xy[1],
        e_x[0],
        e_x[1],
        e_x[2],
        e_v,
    ]
}

/// The readings of one control interval as the controller FMU takes them: at most one of
/// each kind per 5 ms point.
#[derive(Default)]
struct Interval {
    imu: Vec<controller::flight::ImuReading>,
    lidar: Vec<f64>,
    flow: Vec<(
        controller::flight::flow::OpticalFlow,
        controller::flight::flow::Rangefinder,
    )>,
}

/// The stream through the controller FMU: the readings of each control interval set as its
/// inputs on the interval's 5 ms points (with `sensor_times`; the `j`-th reading of a kind
/// at the interval's `j`-th point, as the native loop's sub-steps deliver at most one of
/// each), the FMU stepped at 5 ms; its outputs at each tick. The core dates what arrived at
/// the tick, so the points the readings are set at within the interval do not matter.
fn through_the_fmu(s: &Scenario, events: &[Event]) -> Vec<Vec<f64>> {
    let r = s.realistic.unwrap();
    let ix = index::<BicopterController>();
    let mut v = start::<BicopterController>();
    let drag = s.position.as_ref().unwrap().gains.drag;
    for (n, x) in common::estimator_values(&r.estimator).into_iter().chain([
        ("use_estimator", 1.0),
        ("sensor_times", 1.0),
        ("reference", 4.0),
        ("position.gains.drag[1]", drag[0]),
        ("position.gains.drag[2]", drag[1]),
        ("position.gains.drag[3]", drag[2]),
        ("flow_rate_hz", r.position.flow.rate_hz),
        ("flow_counts_per_deg", r.position.flow.counts_per_deg),
    ]) {
        v[ix[n]] = x;
    }
    let mut c = BicopterController::new();
    c.initialize(0.0, &mut v).unwrap();
    let dt = 0.005;
    let per_tick = 4;
    // the points of the 5 ms grid: the native loop's sub-step clock, a sum of steps
    let mut point = 0.0;
    let mut out = Vec::new();
    let mut interval = Interval::default();
    let mut first = true;
    let mut pending: Option<controller::flight::flow::OpticalFlow> = None;
    for e in events {
        match *e {
            Event::Imu(s) => interval.imu.push(s),
            Event::Lidar(Ok(h)) => interval.lidar.push(h),
            Event::Flow(FlowMessage::OpticalFlow(f)) => pending = Some(f),
            Event::Flow(FlowMessage::Rangefinder(r)) => {
                interval.flow.push((pending.take().unwrap(), r));
            }
            Event::Tick(_) => {
                // the interval's points: only the start for the first tick
                let points = if first { 1 } else { per_tick };
                first = false;
                assert!(interval.imu.len() <= points && interval.lidar.len() <= points);
                for j in 0..points {
                    if let Some(s) = interval.imu.get(j) {
                        for k in 0..3 {
                            v[ix[&format!("acc[{}]", k + 1)]] = s.acc[k];
                            v[ix[&format!("gyro[{}]", k + 1)]] = s.gyro[k];
                            v[ix[&format!("mag[{}]", k + 1)]] = s.mag[k];
                        }
                        v[ix["imu_time"]] = point;
                    }
                    if let Some(&h) = interval.lidar.get(j) {
                        v[ix["lidar_h"]] = h;
                        v[ix["lidar_time"]] = point;
                    }
                    if let Some((f, r)) = interval.flow.get(j) {
                        let rates = flow_rates_body(f, 0.01, INAV_DEFAULT_OPFLOW_SCALE).unwrap();
                        v[ix["flow_rate[1]"]] = rates[0];
                        v[ix["flow_rate[2]"]] = rates[1];
                        v[ix["flow_quality"]] = f.quality as f64;
                        let range = r.distance_m().ok();
                        v[ix["flow_range"]] = range.unwrap_or(-1.0);
                        v[ix["flow_valid"]] =
                            (range.is_some() && v[ix["flow_quality"]] > 0.0) as u8 as f64;
                        v[ix["flow_time"]] = point;
                    }
                    c.calculate(point, &mut v).unwrap();
                    if j + 1 == points {
                        out.push(fmu_view(&v));
                    }
                    c.do_step(point, dt, &mut v).unwrap();
                    point += dt;
                }
                interval = Interval::default();
            }
            Event::Lidar(Err(_)) => unreachable!("the simulated lidar always reads"),
            Event::Mocap(_) => unreachable!("the controller FMU has no motion-capture inputs"),
            Event::Board(..) | Event::RequestArm(_) | Event::AutoArm(_) => {}
        }
    }
    out
}

fn assert_same(host: &str, a: &[Tick], b: &[Tick]) {
    assert_eq!(a.len(), b.len(), "{host}: number of ticks");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert_eq!(format!("{x:?}"), format!("{y:?}"), "{host}: tick {k}");
    }
}

#[test]
fn a_flow_flight_with_a_dropout_gives_the_same_ticks_through_every_host() {
    let s = scenario(PositionSource::Flow, Some(22.0), 30.0);
    let (_, events, ticks) = sim::realistic::record(&Params::PAPER, &s, |_| {}).unwrap();
    // the stream has it all: calibration on the ground, take-off, the figure-eight, the
    // flow cut, the failsafe's descent, the landing
    let phases: Vec<_> = ticks
        .iter()
        .filter_map(|t| t.position.map(|p| p.phase))
        .collect();
    for p in [
        PositionPhase::Ground,
        PositionPhase::Tracking,
        PositionPhase::Descending,
        PositionPhase::FailsafeLanded,
    ] {
        assert!(phases.contains(&p), "no {p:?} in the stream");
    }
    assert_eq!(ticks.last().unwrap().mode, Mode::Landed);
    assert!(events.iter().any(|e| matches!(e, Event::Flow(..))));
    assert_same("bare core", &ticks, &through_a_core(&s, &events));
    assert_same(
        "flight binary",
        &ticks,
        &through_the_flight_binary(&s, &events),
    );
    let fmu = through_the_fmu(&s, &events);
    assert_eq!(fmu.len(), ticks.len(), "FMU: number of ticks");
    for (k, (f, t)) in fmu.iter().zip(&ticks).enumerate() {
        let want = tick_view(t);
        let same = f.iter().zip(&want).all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(same, "FMU: tick {k} at t = {}: {f:?} against {want:?}", t.t);
    }
}

#[test]
fn a_motion_capture_flight_gives_the_same_ticks_through_the_flight_binary() {
    // (the controller FMU has no motion-capture inputs)
    let s = scenario(PositionSource::Mocap, None, 20.0);
    let (_, events, ticks) = sim::realistic::record(&Params::PAPER, &s, |_| {}).unwrap();
    assert!(events.iter().any(|e| matches!(e, Event::Mocap(..))));
    assert!(ticks.iter().any(|t| t.mode == Mode::Armed));
    assert_same("bare core", &ticks, &through_a_core(&s, &events));
    assert_same(
        "flight binary",
        &ticks,
        &through_the_flight_binary(&s, &events),
    );
}
