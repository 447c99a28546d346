//! The flight core as a host sees it: arming on request once calibrated, the command it
//! gives, and its state saved and restored mid-flight continuing bit for bit.

use controller::flat::PositionReference;
use controller::flight::flow::{OpticalFlow, Rangefinder};
use controller::flight::{
    BoardEvent, CoreConfig, FlightCore, FlowMessage, ImuReading, Mission, Mode, PositionConfig,
    Source, Tick, CORE_INBOX_AT, CORE_POSITION_AT, CORE_STATE_LEN,
};
use controller::position::PositionGains;
use controller::reference::Trajectory;
use controller::so3::Vec3;

/// A flow-position core holding 0.6 m, with default settings but for the hover-thrust
/// estimate: the sensor streams here do not answer the thrust (the vehicle sits at 0.3 m
/// whatever it asks), which the estimate reads, rightly, as a vehicle too heavy to climb
/// (`a_vehicle_that_does_not_climb_on_its_thrust_is_a_thrust_shortfall`).
fn flow_config() -> CoreConfig {
    let mut c = flow_config_with_hover_estimate();
    c.position.as_mut().unwrap().gains.hover_estimator = false;
    c
}

/// [`flow_config`] with every default, the hover-thrust estimate on.
fn flow_config_with_hover_estimate() -> CoreConfig {
    CoreConfig {
        position: Some(PositionConfig {
            source: Source::Flow {
                rate_hz: 100.0,
                counts_per_deg: 10.5,
            },
            mission: Mission::from_reference(PositionReference::Hold {
                x: Vec3::new(0.0, 0.0, 0.6),
                psi: 0.0,
            }),
            filter: Default::default(),
            gains: PositionGains::DEFAULT,
            failsafe: Default::default(),
            shaping: Default::default(),
            acc_compensation: true,
            start_xy: [0.0, 0.0],
        }),
        ..Default::default()
    }
}

fn flow_core() -> FlightCore {
    FlightCore::new(flow_config()).unwrap()
}

/// What the IMU and the lidar give in the 20 ms period ending at tick `k`: four IMU samples
/// (a slow wobble so the filters move) and a lidar reading.
fn imu_and_lidar(c: &mut FlightCore, k: usize) {
    let t = k as f64 * 0.02;
    for i in 0..4 {
        let ti = t - 0.015 + 0.005 * i as f64;
        let w = 0.01 * (3.0 * ti).sin();
        c.on_imu(&ImuReading {
            acc: Vec3::new(0.02 * w, -0.01, 9.8),
            gyro: Vec3::new(w, -w, 0.002),
            mag: Vec3::new(0.4, 0.01, -0.1),
        });
    }
    c.on_lidar(Ok(0.3 + 0.1 * (t * 0.5).sin()));
}

/// What arrives in the 20 ms period ending at tick `k`: [`imu_and_lidar`], two flow pairs, a
/// heartbeat.
fn arrivals(c: &mut FlightCore, k: usize) {
    imu_and_lidar(c, k);
    for _ in 0..2 {
        c.on_flow(FlowMessage::OpticalFlow(OpticalFlow {
            quality: 200,
            motion_x: (k % 3) as i32 - 1,
            motion_y: 1,
        }));
        c.on_flow(FlowMessage::Rangefinder(Rangefinder {
            quality: 255,
            distance_mm: 300,
        }));
    }
    c.on_board(BoardEvent::Heartbeat);
}

/// A flow core armed and flying 20 ticks, and its next tick's number.
fn flying_flow_core() -> (FlightCore, usize) {
    let mut c = flow_core();
    let mut k = 1;
    while c.mode() != Mode::Armed {
        period(&mut c, k);
        k += 1;
        assert!(k < 300, "never armed");
    }
    for _ in 0..20 {
        period(&mut c, k);
        k += 1;
    }
    (c, k)
}

/// One 20 ms period ending at tick `k`: its arrivals, then the tick, the host auto-arming.
fn period(c: &mut FlightCore, k: usize) -> Tick {
    arrivals(c, k);
    c.set_auto_arm(true);
    c.tick(k as f64 * 0.02)
}

#[test]
fn arms_after_calibration_and_a_restored_state_continues_bit_for_bit() {
    // with every default, the hover-thrust estimate's state too
    let mut a = FlightCore::new(flow_config_with_hover_estimate()).unwrap();
    let mut armed_at = None;
    for k in 1..=200 {
        let tk = period(&mut a, k);
        if tk.mode == Mode::Armed && armed_at.is_none() {
            armed_at = Some(k);
            assert!(tk.command.armed && tk.command.actuators.f_l > 0.0);
            assert_eq!(tk.t_armed, Some(0.0));
        }
        if armed_at.is_none() {
            assert!(!tk.command.armed && tk.command.actuators.f_l == 0.0);
        }
    }
    // the 2 s calibration, then the first tick with a usable estimate
    let k0 = armed_at.expect("the core never armed");
    assert!((100..=110).contains(&k0), "armed at tick {k0}");
    let saved = a.state();
    let mut b = FlightCore::new(flow_config_with_hover_estimate()).unwrap();
    b.set_state(&saved).unwrap();
    assert_eq!(b.state(), saved);
    for k in 201..=260 {
        let (ta, tb) = (period(&mut a, k), period(&mut b, k));
        assert_eq!(ta, tb, "tick {k}");
    }
    assert!(a.position_counters().unwrap().fixes > 0);
    // saved between two ticks: what has arrived and waits for the tick is part of the state
    arrivals(&mut a, 261);
    let mut c = FlightCore::new(flow_config_with_hover_estimate()).unwrap();
    c.set_state(&a.state()).unwrap();
    assert_eq!(c.state(), a.state());
    assert_eq!(a.tick(261.0 * 0.02), c.tick(261.0 * 0.02));
    for k in 262..=280 {
        assert_eq!(period(&mut a, k), period(&mut c, k), "tick {k}");
    }
}

#[test]
fn a_corrupt_state_is_refused_and_changes_nothing() {
    let mut a = flow_core();
    for k in 1..=150 {
        period(&mut a, k);
    }
    let good = a.state();
    let before = a.state();
    for (at, x) in [
        (0, 0.0),
        (1, f64::NAN),
        // the setpoint shaper's first flag, the position block's last part
        (CORE_INBOX_AT - controller::flat::SHAPER_STATE_LEN, 2.0),
        (CORE_INBOX_AT + 4, 65.0),
    ] {
        let mut bad = good;
        bad[at] = x;
        assert!(a.set_state(&bad).is_err(), "index {at} = {x} accepted");
        assert_eq!(a.state(), before);
    }
    // a state of a core without position control does not fit one with it
    let plain = FlightCore::new(CoreConfig::default()).unwrap();
    assert!(a.set_state(&plain.state()).is_err());
}

#[test]
fn settings_are_checked_before_a_core_exists() {
    let mut cfg = CoreConfig::default();
    cfg.health.max_tilt_deg = 0.5;
    let e = FlightCore::new(cfg).unwrap_err().to_string();
    assert!(e.contains("max_tilt_deg"), "{e}");
    let mut cfg = CoreConfig::default();
    cfg.estimator.k_p = f64::NAN;
    assert!(FlightCore::new(cfg).is_err());
}

/// Settings that are each inside their documented range but not together are refused,
/// naming the setting: each of these would stop the motors in the air or make every flight
/// a failsafe.
#[test]
fn settings_in_range_that_disagree_are_refused_by_name() {
    let flow = flow_config;
    let refused = |c: CoreConfig, field: &str| {
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, field, "{e}");
        assert!(FlightCore::new(c).is_err());
    };
    assert!(flow().validate().is_ok());
    // the tilt failsafe below what the position law may command (tilt_max 25 deg)
    let mut c = flow();
    c.health.max_tilt_deg = 30.0;
    refused(c, "max_tilt_deg");
    // ... or below the paper's 30 deg attitude reference, or barely above a hover
    let mut c = CoreConfig {
        reference: Trajectory::Paper(Default::default()),
        ..Default::default()
    };
    c.health.max_tilt_deg = 35.0;
    refused(c, "max_tilt_deg");
    let mut c = CoreConfig::default();
    c.health.max_tilt_deg = 3.0;
    c.health.arm_max_tilt_deg = 3.0;
    refused(c, "max_tilt_deg");
    // arming allowed at a tilt that is a failsafe
    let mut c = CoreConfig::default();
    c.health.arm_max_tilt_deg = 20.0;
    c.health.max_tilt_deg = 15.0;
    refused(c, "arm_max_tilt_deg");
    // a sensor read once a 20 ms tick would be stale at 30 ms
    let mut c = CoreConfig::default();
    c.health.stale_s = 0.03;
    refused(c, "stale_s");
    // landing from a metre: inside [0, 1] before, a 4.4 m/s drop; a take-off to 0.6 m
    // would stop its motors at 0.6 m in the failsafe
    let mut c = flow();
    c.position.as_mut().unwrap().failsafe.landed_z = 1.0;
    refused(c, "landed_z");
    // a flow module slower than the failsafe's timeout: lost between frames
    let mut c = flow();
    c.position.as_mut().unwrap().source = Source::Flow {
        rate_hz: 4.0,
        counts_per_deg: 10.5,
    };
    refused(c, "timeout_s");
    // motion capture whose latency alone reaches the timeout
    let mut c = flow();
    c.position.as_mut().unwrap().source = Source::Mocap { latency_s: 0.45 };
    refused(c, "mocap_latency_s");
}

/// A saved state whose numbers are each finite but do not fit together is refused and
/// changes nothing: a fix dated in the far future (no failsafe would ever see the source
/// silent), a failsafe descending from 1 km (the vehicle would climb to it), a covariance
/// that is not positive semi-definite, an arming, failsafe or velocity time after the
/// state's clock.
#[test]
fn an_inconsistent_state_is_refused_and_changes_nothing() {
    use controller::estimation::position::POSITION_STATE_LEN;
    let mut a = flow_core();
    for k in 1..=150 {
        period(&mut a, k);
    }
    assert!(a.position_counters().unwrap().fixes > 0, "no fix yet");
    let good = a.state();
    let (pf, fs) = (CORE_POSITION_AT, CORE_POSITION_AT + POSITION_STATE_LEN + 3);
    assert_eq!(
        (good[pf + 24], good[pf + 26]),
        (1.0, 1.0),
        "clock and fix saved"
    );
    let now = good[pf + 25];
    let descending = |z0: f64, t0: f64| {
        move |s: &mut [f64; CORE_STATE_LEN]| {
            s[fs..fs + 4].copy_from_slice(&[1.0, t0, z0, 0.0]);
        }
    };
    type Corrupt = Box<dyn Fn(&mut [f64; CORE_STATE_LEN])>;
    // the E7 velocity: after the position filter, the integral, the failsafe and the flow
    // bookkeeping (controller::flight::state's POSITION_LEN, in the order written)
    let last_v = pf + POSITION_STATE_LEN + 50;
    let cases: [(&str, Corrupt); 7] = [
        ("last fix at 1e300", Box::new(move |s| s[pf + 27] = 1e300)),
        (
            "last fix 5 s ahead",
            Box::new(move |s| s[pf + 27] = now + 5.0),
        ),
        ("descending from 1 km", Box::new(descending(1e3, now))),
        (
            "descending from the future",
            Box::new(descending(0.6, now + 100.0)),
        ),
        (
            "a covariance with a negative eigenvalue",
            Box::new(move |s| {
                // [[1, 2], [2, 1]] on the first axis's position and velocity
                s[pf + 3] = 1.0;
                s[pf + 4] = 2.0;
                s[pf + 6] = 2.0;
                s[pf + 7] = 1.0;
            }),
        ),
        (
            "the last velocity dated after the clock",
            Box::new(move |s| s[last_v..last_v + 2].copy_from_slice(&[1.0, now + 100.0])),
        ),
        (
            "landed in the future",
            Box::new(move |s| s[fs..fs + 2].copy_from_slice(&[2.0, now + 100.0])),
        ),
    ];
    for (what, corrupt) in &cases {
        let mut bad = good;
        corrupt(&mut bad);
        assert!(a.set_state(&bad).is_err(), "{what}: accepted");
        assert_eq!(a.state(), good, "{what}: changed the core");
    }
    // the velocity case is refused for what it is (its index is the one written)
    let mut bad = good;
    bad[last_v..last_v + 2].copy_from_slice(&[1.0, now + 100.0]);
    let e = a.set_state(&bad).unwrap_err();
    assert!(e.contains("last velocity"), "{e}");
    // the same kinds of value, consistent, are taken
    let mut ok = good;
    descending(0.6, now)(&mut ok);
    a.set_state(&ok).unwrap();
}

/// The host's auto-arm never overrides the pilot's switch taken in the same tick: with the
/// switch off the vehicle never arms, and after a failsafe a switch put off keeps it
/// disarmed (auto-arm does not re-arm it).
#[test]
fn a_pilots_switch_off_has_the_last_word_over_auto_arm() {
    let mut c = FlightCore::new(CoreConfig::default()).unwrap();
    c.set_auto_arm(true);
    let tick = |c: &mut FlightCore, k: usize, switch: bool| {
        arrivals(c, k);
        c.on_board(BoardEvent::ArmSwitch(switch));
        c.tick(k as f64 * 0.02)
    };
    for k in 1..=200 {
        let tk = tick(&mut c, k, false);
        assert_ne!(
            tk.mode,
            Mode::Armed,
            "armed with the switch off at tick {k}"
        );
    }
    assert!(c.ready_to_arm(), "the estimate is usable");
    let mut armed = false;
    for k in 201..=230 {
        armed |= tick(&mut c, k, true).mode == Mode::Armed;
    }
    assert!(armed, "the switch on arms");
    // a failsafe: the heartbeat and switch go silent (the board is lost)
    let mut failed = false;
    for k in 231..=250 {
        imu_and_lidar(&mut c, k);
        failed |= matches!(c.tick(k as f64 * 0.02).mode, Mode::Failsafe(_));
    }
    assert!(failed, "no failsafe when the board went silent");
    for k in 251..=400 {
        let tk = tick(&mut c, k, false);
        assert_ne!(
            tk.mode,
            Mode::Armed,
            "re-armed after a failsafe at tick {k}"
        );
    }
    assert_eq!(c.mode(), Mode::Disarmed);
}

/// A reading staged between two ticks is saved as it arrived, even a non-finite one (the
/// tick that takes it rejects it): the state restores and continues bit for bit.
#[test]
fn a_state_with_a_non_finite_reading_waiting_restores() {
    let mut a = flow_core();
    for k in 1..=120 {
        period(&mut a, k);
    }
    a.on_imu(&ImuReading {
        acc: Vec3::new(f64::NAN, 0.0, 9.8),
        gyro: Vec3::new(f64::INFINITY, 0.0, 0.0),
        mag: Vec3::new(0.4, 0.0, -0.1),
    });
    a.on_lidar(Ok(f64::INFINITY));
    let mut b = flow_core();
    b.set_state(&a.state()).unwrap();
    let same = a
        .state()
        .iter()
        .zip(b.state())
        .all(|(x, y)| x.to_bits() == y.to_bits());
    assert!(same, "the restored state differs");
    for k in 121..=160 {
        assert_eq!(period(&mut a, k), period(&mut b, k), "tick {k}");
    }
}

/// A flow module whose rangefinder reads 1 mm while the lidar reads 0.3-0.4 m (quality
/// kept): its fixes are dropped and counted, none reaches the filter, and the source ages
/// into its failsafe's descent (before, every fix was taken and the vehicle drifted).
#[test]
fn a_flow_range_the_lidar_contradicts_is_refused_and_ends_in_the_failsafe() {
    let (mut c, mut k) = flying_flow_core();
    let before = c.position_counters().unwrap();
    assert!(before.fixes > 0 && before.range_implausible == 0);
    let mut descending = false;
    for _ in 0..100 {
        let t = k as f64 * 0.02;
        imu_and_lidar(&mut c, k);
        for _ in 0..2 {
            c.on_flow(FlowMessage::OpticalFlow(OpticalFlow {
                quality: 255,
                motion_x: 0,
                motion_y: 0,
            }));
            c.on_flow(FlowMessage::Rangefinder(Rangefinder {
                quality: 255,
                distance_mm: 1,
            }));
        }
        c.on_board(BoardEvent::Heartbeat);
        let tk = c.tick(t);
        descending |= tk.position.unwrap().phase == controller::flight::PositionPhase::Descending;
        k += 1;
    }
    let after = c.position_counters().unwrap();
    assert_eq!(after.fixes, before.fixes, "a contradicted range was taken");
    assert_eq!(after.range_implausible, 200);
    assert!(descending, "the source never aged into its failsafe");
}

/// The paper's ideal loop is the core with estimation off: armed at the first tick with a
/// state, the law of `control::step` on the true state (no heading hold: the reference's
/// own heading), the position law on the true position and velocity, and a state that is
/// not finite latches the failsafe.
#[test]
fn the_ideal_core_is_the_law_on_the_true_state() {
    use controller::control::{self, AttitudeLaw, Measured};
    use controller::params::Params;
    use controller::position::FullState;
    use controller::so3::Euler;
    let hover = Trajectory::Hover {
        z_d: 0.6,
        psi_d: 0.0,
    };
    let cfg = CoreConfig {
        reference: hover,
        ..Default::default()
    };
    let mut c = FlightCore::ideal(cfg).unwrap();
    assert!(c.is_ideal());
    // without a state it does not arm
    assert_eq!(c.tick(0.0).mode, Mode::Disarmed);
    // yawed 30 deg, tilted, below the reference
    let s = FullState {
        r: Euler::new(0.1, -0.05, 0.5).to_rotation(),
        omega: Vec3::new(0.1, 0.0, -0.2),
        xi: Vec3::new(0.0, 0.0, 0.4),
        v: Vec3::new(0.0, 0.0, 0.1),
    };
    let m = Measured {
        r: s.r,
        omega: s.omega,
        z: s.xi.z,
        v_z: s.v.z,
    };
    for k in 1..4 {
        let t = k as f64 * 0.02;
        c.on_state(&s);
        let tick = c.tick(t);
        assert_eq!(tick.mode, Mode::Armed);
        let law = tick.law.unwrap();
        // the reference's clock from arming, its heading as given
        let want = control::step(
            &Params::PAPER,
            AttitudeLaw::Geometric,
            &m,
            &hover.at(t - 0.02),
        )
        .unwrap();
        assert_eq!(law.control, want);
        assert_eq!(law.desired.euler.psi, 0.0);
        assert_eq!(tick.command.actuators, want.allocation.actuators);
        assert_eq!(c.measured(), Some(m));
    }
    // a non-finite state: the failsafe, latched, motors off
    let mut bad = s;
    bad.omega.x = f64::NAN;
    c.on_state(&bad);
    let tick = c.tick(0.1);
    assert!(matches!(tick.mode, Mode::Failsafe(_)) && !tick.command.armed);
    c.on_state(&s);
    assert!(matches!(c.tick(0.12).mode, Mode::Failsafe(_)));
    // position control: the law on the true position, from the world's origin
    let mut cfg = flow_config();
    cfg.health.max_tilt_deg = 20.0; // not read by an ideal core (no sensors, no checks)
    assert!(FlightCore::new(cfg.clone()).is_err());
    let off = FullState {
        xi: Vec3::new(0.05, -0.02, 0.6),
        ..s
    };
    // the setpoint as given (shaping off), and shaped from where the vehicle is (on)
    for shaping in [false, true] {
        let mut cfg = cfg.clone();
        cfg.position.as_mut().unwrap().shaping.enabled = shaping;
        let mut c = FlightCore::ideal(cfg).unwrap();
        c.on_state(&off);
        let p = c.tick(0.0).law.unwrap().position.unwrap();
        let want = if shaping {
            off.xi
        } else {
            Vec3::new(0.0, 0.0, 0.6)
        };
        assert_eq!(p.x_d, want);
        assert_eq!(p.e_x, off.xi - p.x_d);
        let xy = c.tick(0.02).position.unwrap().xy;
        assert_eq!(xy, [0.05, -0.02]);
    }
}

/// A flow module that keeps reporting the same motion (zero counts at full quality, at a
/// range the lidar agrees with) while the gyro says the vehicle rolls back and forth is
/// judged stuck against the IMU: its fixes are dropped and counted, the log says so once, and
/// the source ages into its failsafe. A module whose counts follow the same roll is not.
#[test]
fn a_stuck_flow_module_is_judged_against_the_gyro_and_ends_in_the_failsafe() {
    use controller::flight::flow::{flow_counts, STUCK_FRAMES};
    use controller::flight::{Note, PositionPhase};
    for stuck in [true, false] {
        let (mut c, mut k) = flying_flow_core();
        let before = c.position_counters().unwrap();
        let (mut notes, mut descending) = (0, false);
        // a roll rate of 0.6 rad/s at 2 Hz: up to 4.5 counts of change a tenth of a second
        let roll = |t: f64| 0.6 * (4.0 * std::f64::consts::PI * t).sin();
        for _ in 0..100 {
            let t = k as f64 * 0.02;
            for i in 0..4 {
                let ti = t - 0.015 + 0.005 * i as f64;
                c.on_imu(&ImuReading {
                    acc: Vec3::new(0.0, -0.01, 9.8),
                    gyro: Vec3::new(roll(ti), 0.0, 0.002),
                    mag: Vec3::new(0.4, 0.01, -0.1),
                });
            }
            c.on_lidar(Ok(0.3));
            for j in 0..2 {
                let tf = t - 0.01 + 0.01 * j as f64;
                let [motion_x, motion_y] = if stuck {
                    [0, 0]
                } else {
                    flow_counts([roll(tf - 0.005), 0.0], 0.01, 10.5)
                };
                c.on_flow(FlowMessage::OpticalFlow(OpticalFlow {
                    quality: 255,
                    motion_x,
                    motion_y,
                }));
                c.on_flow(FlowMessage::Rangefinder(Rangefinder {
                    quality: 255,
                    distance_mm: 300,
                }));
            }
            c.on_board(BoardEvent::Heartbeat);
            let tk = c.tick(t);
            notes += matches!(tk.note, Some(Note::FlowStuck { .. })) as u32;
            descending |= tk.position.unwrap().phase == PositionPhase::Descending;
            k += 1;
        }
        let after = c.position_counters().unwrap();
        if stuck {
            assert!(after.flow_stuck >= 150, "{after:?}");
            assert!(
                after.fixes - before.fixes < 2 * STUCK_FRAMES as u64,
                "the stuck module's fixes were taken: {after:?}"
            );
            assert!(notes >= 1, "the log never said so");
            assert!(descending, "the source never aged into its failsafe");
        } else {
            assert_eq!(after.flow_stuck, 0, "{after:?}");
            assert!(after.fixes - before.fixes > 150, "{after:?}");
            assert!(!descending);
        }
    }
}

/// A vehicle that stays at 0.3 m whatever thrust it asks (the streams here do not answer
/// it: as a vehicle too heavy for its rotors, or caught): the hover-thrust estimate rises
/// until the law's demand meets its cap, and after `shortfall_s` the core reports a thrust
/// shortfall and starts the failsafe's level descent; it is never a silent sink.
#[test]
fn a_vehicle_that_does_not_climb_on_its_thrust_is_a_thrust_shortfall() {
    use controller::flight::{Note, PositionPhase};
    let mut c = FlightCore::new(flow_config_with_hover_estimate()).unwrap();
    let mut k = 1;
    while c.mode() != Mode::Armed {
        period(&mut c, k);
        k += 1;
        assert!(k < 300, "never armed");
    }
    let armed = k;
    let mut shortfall = None;
    let mut ratios = vec![];
    for _ in 0..500 {
        let tk = period(&mut c, k);
        let pt = tk.position.unwrap();
        ratios.push(pt.hover_ratio);
        if let Some(Note::ThrustShortfall {
            demand_n,
            cap_n,
            hover_ratio,
            ..
        }) = tk.note
        {
            assert!(
                demand_n > cap_n && hover_ratio > 1.0,
                "{demand_n} {cap_n} {hover_ratio}"
            );
            shortfall = Some(k);
        }
        if shortfall.is_some() {
            assert_eq!(pt.phase, PositionPhase::Descending, "tick {k}");
            assert!(tk.command.armed, "the descent keeps the motors on");
            break;
        }
        k += 1;
    }
    let at = shortfall.expect("never reported a thrust shortfall");
    // the estimate rose first; the report came within 10 s of arming
    assert!(ratios.windows(2).any(|w| w[1] > w[0]));
    assert!(at - armed < 500, "{}", at - armed);
}

#[test]
fn the_landing_missions_descent_is_flagged_from_its_start() {
    use controller::flat::{Waypoint, WaypointPath};
    let wp = |z: f64, time: f64, hold: f64| Waypoint {
        x: [0.0, 0.0, z],
        psi_deg: 0.0,
        time,
        hold,
    };
    // up to 0.6 m in 1 s, hold 1 s, down in 2 s: the descent from 2 s after arming
    let path = WaypointPath::new(&[wp(0.0, 0.0, 0.0), wp(0.6, 1.0, 1.0), wp(0.0, 2.0, 0.0)]);
    let mission = Mission::new(path.unwrap(), None, true).unwrap();
    assert_eq!(mission.landing_from(), Some(2.0));
    let stays = Mission::new(
        WaypointPath::new(&[wp(0.0, 0.0, 0.0), wp(0.6, 1.0, 0.0)]).unwrap(),
        None,
        false,
    );
    assert_eq!(stays.unwrap().landing_from(), None);
    let mut cfg = flow_config();
    cfg.position.as_mut().unwrap().mission = mission;
    let mut c = FlightCore::new(cfg).unwrap();
    let mut k = 1;
    let armed_at = loop {
        let tk = period(&mut c, k);
        k += 1;
        assert!(k < 300, "never armed");
        if tk.mode == Mode::Armed {
            break tk.t;
        }
    };
    let (mut before, mut during) = (0, 0);
    for _ in 0..150 {
        let tk = period(&mut c, k);
        k += 1;
        assert_eq!(tk.mode, Mode::Armed, "{:?}", tk.note);
        let p = tk.position.unwrap();
        let since = tk.t - armed_at;
        if since < 2.0 - 1e-9 {
            assert!(!p.landing, "{since} s after arming");
            before += 1;
        } else {
            // the streams keep the vehicle at 0.3 m: it tracks the ground point, landing
            assert!(p.landing, "{since} s after arming");
            during += 1;
        }
    }
    assert!(before > 90 && during > 50, "{before} {during}");
}
