//! The flight logic without I/O: arming rules and failsafe latching.

use controller::flight::tilt::TILT_HARD_S;
use drone::board::Message;
use drone::config::Config;
use drone::flight::{Cause, FlightCore, Mode, Note};
use drone::tfmini::Frame;

const LEVEL: ([f64; 3], [f64; 3], [f64; 3]) = ([0.0, 0.0, 9.8], [0.0; 3], [0.40, 0.0, -0.10]);

/// The default configuration with a short (0.5 s) pre-arm calibration.
fn quick() -> Config {
    let mut c = Config::default();
    c.calibration.duration_s = 0.5;
    c
}

fn feed(core: &mut FlightCore, t: f64, imu: bool, lidar: bool, hb: bool) -> drone::flight::Tick {
    if imu {
        for _ in 0..4 {
            core.on_imu_arrays(LEVEL.0, LEVEL.1, LEVEL.2);
        }
    }
    if lidar {
        core.on_lidar(&Frame {
            dist_cm: 0,
            strength: 900,
            temp_raw: 2248,
        });
    }
    if hb {
        core.on_board(&Message::Heartbeat { seq: 1 });
    }
    core.tick(t)
}

#[test]
fn stays_disarmed_without_command_or_with_stale_sensors() {
    let mut c = FlightCore::new(quick()).unwrap();
    for k in 0..50 {
        let tk = feed(&mut c, k as f64 * 0.02, true, true, true);
        assert_eq!(tk.mode, Mode::Disarmed);
        assert!(matches!(
            c.message(&tk.command),
            Message::Actuators {
                armed: false,
                esc_us: [1000, 1000],
                ..
            }
        ));
    }
    // the lidar goes silent; then the command alone does not arm
    for k in 0..10 {
        feed(&mut c, 1.0 + k as f64 * 0.02, true, false, true);
    }
    c.request_arm(true);
    for k in 10..15 {
        feed(&mut c, 1.0 + k as f64 * 0.02, true, false, true);
    }
    assert_eq!(c.mode(), Mode::Disarmed);
    // everything fresh again: still refused until the switch is cycled (the motors never
    // start by themselves when a check passes later)
    let tk = feed(&mut c, 1.32, true, true, true);
    assert_eq!(tk.mode, Mode::Disarmed);
    c.request_arm(false);
    feed(&mut c, 1.34, true, true, true);
    c.request_arm(true);
    let tk = feed(&mut c, 1.36, true, true, true);
    assert_eq!(tk.mode, Mode::Armed);
    assert!(matches!(
        c.message(&tk.command),
        Message::Actuators { armed: true, .. }
    ));
}

#[test]
fn arming_while_calibrating_is_refused_and_needs_the_switch_cycled() {
    let mut c = FlightCore::new(quick()).unwrap();
    c.request_arm(true);
    let first = feed(&mut c, 0.0, true, true, true);
    assert!(
        matches!(first.note, Some(drone::flight::Note::ArmRefused(_))),
        "{:?}",
        first.note
    );
    assert_ne!(first.prearm, 0);
    for k in 1..60 {
        let tk = feed(&mut c, k as f64 * 0.02, true, true, true);
        assert_eq!(
            tk.mode,
            Mode::Disarmed,
            "armed at {} s without a new switch",
            tk.t
        );
    }
    assert!(c.ready_to_arm());
    c.request_arm(false);
    feed(&mut c, 1.2, true, true, true);
    c.request_arm(true);
    assert_eq!(feed(&mut c, 1.22, true, true, true).mode, Mode::Armed);
}

#[test]
fn a_tilted_vehicle_cannot_arm() {
    let mut c = FlightCore::new(quick()).unwrap();
    c.request_arm(true);
    let tilted = [9.8 * 0.5f64.sin(), 0.0, 9.8 * 0.5f64.cos()]; // 29 deg
    for k in 0..100 {
        let t = k as f64 * 0.02;
        for _ in 0..4 {
            c.on_imu_arrays(tilted, [0.0; 3], [0.4, 0.0, -0.1]);
        }
        c.on_lidar(&Frame {
            dist_cm: 0,
            strength: 900,
            temp_raw: 0,
        });
        c.on_board(&Message::Heartbeat { seq: 1 });
        assert_eq!(c.tick(t).mode, Mode::Disarmed);
    }
}

#[test]
fn failsafe_latches_until_disarmed_and_a_signal_stops_everything() {
    let mut c = FlightCore::new(quick()).unwrap();
    // 0.5 s of calibration at rest, then the switch on: armed
    for k in 0..40 {
        feed(&mut c, k as f64 * 0.02, true, true, true);
    }
    c.request_arm(true);
    feed(&mut c, 0.8, true, true, true);
    assert_eq!(c.mode(), Mode::Armed);
    // heartbeat silent for 120 ms: failsafe
    let mut t = 0.8;
    while c.mode() == Mode::Armed {
        t += 0.02;
        feed(&mut c, t, true, true, false);
    }
    assert_eq!(c.mode(), Mode::Failsafe(Cause::HeartbeatLost));
    assert!(
        t - 0.78 > 0.1 && t - 0.78 <= 0.12 + 1e-9,
        "after {} s",
        t - 0.78
    );
    // the heartbeat returning does not re-arm: latched
    let tk = feed(&mut c, t + 0.02, true, true, true);
    assert_eq!(tk.mode, Mode::Failsafe(Cause::HeartbeatLost));
    assert!(matches!(
        c.message(&tk.command),
        Message::Actuators { armed: false, .. }
    ));
    // switch off: disarmed
    c.request_arm(false);
    assert_eq!(
        feed(&mut c, t + 0.04, true, true, true).mode,
        Mode::Disarmed
    );
    c.shutdown();
    assert_eq!(
        feed(&mut c, t + 0.06, true, true, true).mode,
        Mode::Failsafe(Cause::Signal)
    );
}

/// A core 0.8 s into a fresh flight (calibrated at rest), the pilot's arm request just
/// given, and the time of its last tick.
fn calibrated_with_arm_requested() -> (FlightCore, f64) {
    let mut c = FlightCore::new(quick()).unwrap();
    let mut t = 0.0;
    for _ in 0..40 {
        t += 0.02;
        feed(&mut c, t, true, true, true);
    }
    c.request_arm(true);
    (c, t)
}

#[test]
fn tilt_beyond_the_limit_is_a_failsafe() {
    let (mut c, mut t) = calibrated_with_arm_requested();
    t += 0.02;
    feed(&mut c, t, true, true, true);
    assert_eq!(c.mode(), Mode::Armed);
    // the IMU now reads a 60 deg roll (the vehicle tipped over)
    let a = 60f64.to_radians();
    let (acc, mag) = (
        [0.0, 9.8 * a.sin(), 9.8 * a.cos()],
        [0.40, -0.10 * a.sin(), -0.10 * a.cos()],
    );
    let t_tip = t;
    let mut descent_at = None;
    while c.mode() == Mode::Armed && t < t_tip + 3.0 {
        t += 0.02;
        for _ in 0..4 {
            c.on_imu_arrays(acc, [0.0; 3], mag);
        }
        // in the air: half a metre up
        c.on_lidar(&Frame {
            dist_cm: 50,
            strength: 900,
            temp_raw: 0,
        });
        c.on_board(&Message::Heartbeat { seq: 1 });
        let tk = c.tick(t);
        if matches!(tk.note, Some(Note::TiltLimit { .. })) {
            descent_at = Some(t);
            assert!(tk.command.armed, "the soft limit stopped the motors");
        }
    }
    // the soft limit first (a level descent, motors on), then the hard one: beyond the
    // limit for 1 s
    let d = descent_at.expect("no tilt descent");
    assert_eq!(
        c.mode(),
        Mode::Failsafe(Cause::TiltLimit),
        "after {} s",
        t - t_tip
    );
    assert!(
        (t - d - TILT_HARD_S).abs() < 0.03,
        "motors off {} s after",
        t - d
    );
}

/// A tilt beyond the limit that does not last (a gust, a knock) keeps the motors on: the
/// tilt failsafe flies a level descent and stops them only on the ground.
#[test]
fn a_short_tilt_beyond_the_limit_descends_and_lands_with_the_motors_on() {
    let (mut c, mut t) = calibrated_with_arm_requested();
    let level = LEVEL;
    let a = 60f64.to_radians();
    let tipped = (
        [0.0, 9.8 * a.sin(), 9.8 * a.cos()],
        [0.0; 3],
        [0.40, -0.10 * a.sin(), -0.10 * a.cos()],
    );
    let (mut notes, mut stopped_in_air) = (0, false);
    let t0 = t;
    let mut landed_at = None;
    while t < t0 + 12.0 && landed_at.is_none() {
        t += 0.02;
        let s = t - t0;
        // 2 s at 0.6 m, tipped over for 0.4 s, then level while the lidar sinks to the ground
        let imu = if (2.0..2.4).contains(&s) {
            tipped
        } else {
            level
        };
        let h = if s < 2.0 {
            0.6
        } else {
            (0.6 - 0.2 * (s - 2.0)).max(0.0)
        };
        for _ in 0..4 {
            c.on_imu_arrays(imu.0, imu.1, imu.2);
        }
        c.on_lidar(&Frame {
            dist_cm: (h * 100.0).round() as u16,
            strength: 900,
            temp_raw: 0,
        });
        c.on_board(&Message::Heartbeat { seq: 1 });
        let tk = c.tick(t);
        notes += matches!(tk.note, Some(Note::TiltLimit { .. })) as u32;
        assert!(
            !matches!(tk.mode, Mode::Failsafe(_)),
            "{:?} at {s} s",
            tk.mode
        );
        if tk.mode == Mode::Landed {
            landed_at = Some(s);
        } else if s > 0.1 && !tk.command.armed {
            stopped_in_air = true;
        }
    }
    assert_eq!(notes, 1, "the tilt failsafe started {notes} times");
    assert!(!stopped_in_air, "the motors stopped before the landing");
    let landed = landed_at.expect("never landed");
    assert!(landed > 3.0, "landed at {landed} s");
}

/// Position control with motion capture: arming is refused until a fix arrives; a
/// non-finite pose is counted, not used; armed, the source falling silent starts the
/// failsafe's level descent (motors still on), and on the ground the motors stop (Landed).
/// A flight core with motion capture as its position source, on a 30 s hold mission.
fn mocap_core() -> FlightCore {
    position_core(drone::config::PositionSource::Mocap)
}

/// A flight core with `source` as its position source, on a 30 s hold mission.
fn position_core(source: drone::config::PositionSource) -> FlightCore {
    let mut cfg = quick();
    cfg.position.source = source;
    cfg.position.mission = Some("unused.toml".into());
    cfg.validate().unwrap();
    let mission = drone::mission::from_toml_str(
        "[mission]\ntakeoff_z = 0.6\nhold = 30\n",
        9.8,
        &cfg.position.gains,
    )
    .unwrap();
    FlightCore::with_position(cfg, mission).unwrap()
}

#[test]
fn position_mode_needs_a_fix_to_arm_and_lands_when_the_source_is_lost() {
    use controller::so3::Vec3;
    use drone::flight::{Note, PositionPhase};
    let mut c = mocap_core();
    for k in 0..40 {
        feed(&mut c, k as f64 * 0.02, true, true, true);
    }
    assert!(c.ready_to_arm());
    c.request_arm(true);
    let tk = feed(&mut c, 0.8, true, true, true);
    assert_eq!(tk.mode, Mode::Disarmed);
    assert!(
        matches!(tk.note, Some(Note::ArmRefusedUnhealthy(r)) if r.contains("no position fix")),
        "{:?}",
        tk.note
    );
    // a NaN pose is refused and counted (by the tick that takes it); good poses start the
    // filter
    c.on_mocap(Vec3::new(f64::NAN, 0.0, 0.0));
    assert_eq!(c.position_counters().unwrap().mocap_invalid, 0);
    feed(&mut c, 0.81, true, true, true);
    assert_eq!(c.position_counters().unwrap().mocap_invalid, 1);
    let mut t = 0.82;
    let step = |c: &mut FlightCore, t: f64, pose: bool| {
        if pose {
            c.on_mocap(Vec3::new(0.3, -0.2, 0.0));
        }
        feed(c, t, true, true, true)
    };
    c.request_arm(false);
    step(&mut c, t, true);
    t += 0.02;
    c.request_arm(true);
    let tk = step(&mut c, t, true);
    assert_eq!(tk.mode, Mode::Armed, "{:?}", tk.note);
    let p = tk.position.unwrap();
    assert_eq!(p.phase, PositionPhase::Tracking);
    assert!((p.xy[0] - 0.3).abs() < 0.01 && (p.xy[1] + 0.2).abs() < 0.01);
    // the reference starts at the take-off point, on the ground
    let x_d = p.reference.unwrap();
    assert!(
        (x_d[0] - 0.3).abs() < 0.01 && x_d[2].abs() < 1e-9,
        "{x_d:?}"
    );
    // the source falls silent: after timeout_s the descent starts, motors still on
    let mut lost = None;
    for _ in 0..40 {
        t += 0.02;
        let tk = step(&mut c, t, false);
        if let Some(Note::PositionLost { .. }) = tk.note {
            lost = Some(t);
            assert!(matches!(
                c.message(&tk.command),
                Message::Actuators { armed: true, .. }
            ));
            assert_eq!(tk.position.unwrap().phase, PositionPhase::Descending);
        }
    }
    let lost = lost.expect("no position failsafe");
    // the last fix was dated 0.84 - mocap_latency_s
    assert!(lost > 0.83 + 0.5 && lost < 0.83 + 0.55, "lost at {lost}");
    // the lidar reads 0 (on the ground): landed, motors off, latched
    t += 0.02;
    let tk = step(&mut c, t, false);
    assert_eq!(tk.mode, Mode::Landed);
    assert!(matches!(
        c.message(&tk.command),
        Message::Actuators { armed: false, .. }
    ));
    assert_eq!(tk.position.unwrap().phase, PositionPhase::FailsafeLanded);
    t += 0.02;
    assert_eq!(step(&mut c, t, true).mode, Mode::Landed);
    c.request_arm(false);
    t += 0.02;
    assert_eq!(step(&mut c, t, true).mode, Mode::Disarmed);
}

/// A source that stops after the filter has started is caught on the ground: the
/// zero-velocity fixes at rest do not count as fixes of the source.
#[test]
fn a_position_source_that_stops_on_the_ground_refuses_the_arm() {
    use controller::so3::Vec3;
    use drone::flight::Note;
    let mut c = mocap_core();
    let mut t = 0.0;
    for _ in 0..40 {
        c.on_mocap(Vec3::new(0.1, 0.0, 0.0));
        feed(&mut c, t, true, true, true);
        t += 0.02;
    }
    // the poses stop; a second later the pilot asks to arm
    for _ in 0..50 {
        feed(&mut c, t, true, true, true);
        t += 0.02;
    }
    c.request_arm(true);
    let tk = feed(&mut c, t, true, true, true);
    assert_eq!(tk.mode, Mode::Disarmed);
    assert!(
        matches!(tk.note, Some(Note::ArmRefusedUnhealthy(r)) if r.contains("stale")),
        "{:?}",
        tk.note
    );
}

/// A flight core with the optical-flow module as its position source, on a 30 s hold.
fn flow_core() -> FlightCore {
    position_core(drone::config::PositionSource::Flow)
}

/// Feeds `secs` of 50 Hz ticks with flow frames (flow + range pairs) at `flow_hz`, read at
/// the ticks as the flight loop reads them; the pilot asks to arm at the end.
fn flow_arm_attempt(flow_hz: f64, secs: f64) -> drone::flight::Tick {
    flow_arm_attempt_with_gap(flow_hz, secs, None)
}

/// As [`flow_arm_attempt`], with no frames during `gap` (from, to).
fn flow_arm_attempt_with_gap(
    flow_hz: f64,
    secs: f64,
    gap: Option<(f64, f64)>,
) -> drone::flight::Tick {
    use drone::msp::{OpticalFlow, Rangefinder, SensorFrame};
    let mut c = flow_core();
    let mut t = 0.0;
    let mut next_frame = 0.0;
    while t < secs {
        while next_frame <= t {
            let of = OpticalFlow {
                quality: 200,
                motion_x: 0,
                motion_y: 0,
            };
            let rf = Rangefinder {
                quality: 255,
                distance_mm: 0,
            };
            if !gap.is_some_and(|(a, b)| next_frame >= a && next_frame < b) {
                c.on_msp_frame(&of.frame());
                c.on_msp_frame(&rf.frame());
            }
            next_frame += 1.0 / flow_hz;
        }
        feed(&mut c, t, true, true, true);
        t += 0.02;
    }
    c.request_arm(true);
    feed(&mut c, t, true, true, true)
}

/// The flow's velocity is its counts over the configured interval (1 / flow_rate_hz): a
/// module whose frames arrive at another rate would scale it, so arming is refused, with
/// both rates in the message. At the configured 100 Hz it arms; before a second of frames
/// the rate is not known and arming is refused.
#[test]
fn a_flow_module_off_its_configured_rate_refuses_the_arm() {
    use drone::flight::Note;
    let tk = flow_arm_attempt(50.0, 7.0);
    assert_eq!(tk.mode, Mode::Disarmed);
    match tk.note {
        Some(
            n @ Note::FlowRateMismatch {
                measured_hz,
                configured_hz,
            },
        ) => {
            assert!((measured_hz - 50.0).abs() < 1.0, "{measured_hz}");
            assert_eq!(configured_hz, 100.0);
            assert!(n.to_string().contains("flow_rate_hz = 100"), "{n}");
        }
        other => panic!("{other:?}"),
    }
    // 130 Hz: off by 30 % too, within the first (still open) window
    let tk = flow_arm_attempt(130.0, 3.0);
    assert!(
        matches!(tk.note, Some(Note::FlowRateMismatch { .. })),
        "{:?}",
        tk.note
    );
    assert_eq!(tk.mode, Mode::Disarmed);
    // the configured rate arms, after one complete window and within the first
    for secs in [7.0, 2.0] {
        let tk = flow_arm_attempt(100.0, secs);
        assert_eq!(tk.mode, Mode::Armed, "{secs} s: {:?}", tk.note);
    }
    // a link gap (3.5 s, longer than the source timeout) inside a window does not count as
    // time between frames: the window restarts after it, and 100 Hz still arms
    let tk = flow_arm_attempt_with_gap(100.0, 10.5, Some((5.5, 9.0)));
    assert_eq!(tk.mode, Mode::Armed, "{:?}", tk.note);
    // 0.8 s of frames (calibrated at 0.5 s): the rate is not measured yet
    let tk = flow_arm_attempt(100.0, 0.8);
    assert_eq!(tk.mode, Mode::Disarmed);
    assert!(
        matches!(tk.note, Some(Note::ArmRefusedUnhealthy(r)) if r.contains("frame rate")),
        "{:?}",
        tk.note
    );
}

/// A core restarted with new settings (a parameter set while disarmed) in place of one whose
/// pilot's switch is on: the request stands but stays refused until the switch is cycled, so
/// the motors never start on a switch that was already on, even without a calibration to
/// wait for.
#[test]
fn a_restarted_core_does_not_arm_on_a_switch_that_was_already_on() {
    let mut cfg = quick();
    cfg.calibration.enabled = false;
    let mut old = FlightCore::new(cfg.clone()).unwrap();
    old.request_arm(true);
    feed(&mut old, 0.0, true, true, true);
    let mut new = FlightCore::new(cfg).unwrap().replacing(&old);
    assert!(new.arm_refused());
    for k in 0..50 {
        let tk = feed(&mut new, 0.02 * k as f64, true, true, true);
        assert_eq!(
            tk.mode,
            Mode::Disarmed,
            "armed at tick {k} on the old switch"
        );
    }
    // the pilot cycles the switch: now it arms
    new.request_arm(false);
    feed(&mut new, 1.0, true, true, true);
    new.request_arm(true);
    let armed = (0..10)
        .any(|k| feed(&mut new, 1.02 + 0.02 * k as f64, true, true, true).mode == Mode::Armed);
    assert!(armed, "the cycled switch arms");
}
