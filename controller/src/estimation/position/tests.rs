//! Tests of the position filter and its fixes (docs/position-control.md, E1-E6).

use super::*;
use crate::so3::{rot_x, rot_z};

const G: f64 = 9.8;

/// The history a delayed fix is compared with: at a remembered time the remembered
/// position, between two the straight line between them, newer than the newest the
/// newest, older than the ring (HISTORY samples) nothing.
#[test]
fn position_at_interpolates_the_remembered_positions() {
    let mut f = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    f.start(0.0, [1.0, -2.0], 0.01);
    let r = Mat3::identity();
    // 1 m/s^2 along x and -0.5 along y from rest, IMU at 100 Hz
    let acc = Vec3::new(1.0, -0.5, G);
    let mut seen = Vec::new();
    let dt = 0.01;
    for k in 1..=300 {
        let t = k as f64 * dt;
        assert!(f.predict(t, &r, &acc, G));
        seen.push((t, f.xy()));
    }
    // exactly at remembered times
    for &(t, xy) in &seen[seen.len() - HISTORY..] {
        assert_eq!(f.position_at(t), Some(xy), "t {t}");
    }
    // between two: linear, at 30 % of the interval
    let (t0, a) = seen[250];
    let (t1, b) = seen[251];
    let want = [a[0] + 0.3 * (b[0] - a[0]), a[1] + 0.3 * (b[1] - a[1])];
    let got = f.position_at(t0 + 0.3 * (t1 - t0)).unwrap();
    assert!((got[0] - want[0]).abs() < 1e-12 && (got[1] - want[1]).abs() < 1e-12);
    assert!(
        b[0] > a[0] && b[1] < a[1],
        "the vehicle moves: {a:?} -> {b:?}"
    );
    // newer than the newest sample: the newest
    assert_eq!(f.position_at(10.0), Some(seen.last().unwrap().1));
    // the ring keeps the last HISTORY samples: older ones are gone
    let oldest = seen[seen.len() - HISTORY].0;
    assert!(f.position_at(oldest).is_some());
    assert_eq!(f.position_at(oldest - 0.5 * dt), None);
}

/// A vehicle accelerating along a known world path, IMU at 100 Hz with a constant
/// world-x accelerometer error, flow at 50 Hz: the filter tracks the velocity and learns
/// the bias.
#[test]
fn flow_filter_tracks_velocity_and_learns_the_bias() {
    let mut f = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    f.start(0.0, [0.0, 0.0], 0.01);
    let r = rot_z(0.7) * rot_x(0.05);
    let bias = Vec3::new(0.08, -0.05, 0.0); // world, m/s^2
    let mut v = Vec3::zeros();
    let mut p = Vec3::zeros();
    let dt = 0.01;
    for k in 1..=6000 {
        let t = k as f64 * dt;
        let a = Vec3::new(0.3 * (0.5 * t).sin(), 0.2 * (0.3 * t).cos(), 0.0);
        v += a * dt;
        p += v * dt;
        // specific force in the body: R^T (a + g e3) plus the error (in world, rotated)
        let acc = r.transpose() * (a + bias + Vec3::new(0.0, 0.0, G));
        assert!(f.predict(t, &r, &acc, G));
        if k % 2 == 0 {
            let vb = r.transpose() * v;
            f.correct(&FlowFix {
                t,
                v_body: [vb.x, vb.y],
                range: 1.0,
                r_hat: r,
                v_z: v.z,
            })
            .unwrap();
        }
    }
    let [vx, vy] = f.v_xy();
    assert!(
        (vx - v.x).abs() < 0.01 && (vy - v.y).abs() < 0.01,
        "{vx} {vy} vs {v}"
    );
    let [bx, by] = f.acc_bias_xy();
    assert!(
        (bx - bias.x).abs() < 0.01 && (by - bias.y).abs() < 0.01,
        "{bx} {by}"
    );
    // flow only: the position drifts, slowly
    let [px, py] = f.xy();
    assert!((px - p.x).hypot(py - p.y) < 0.3, "{px} {py} vs {p}");
}

#[test]
fn delayed_mocap_is_compared_with_the_past_position() {
    let mut f = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    f.start(0.0, [0.0, 0.0], 0.5);
    let r = Mat3::identity();
    // constant 1 m/s along x, truth known; mocap arrives 80 ms late
    let dt = 0.01;
    let latency = 0.08;
    let mut errs = [0.0f64; 2];
    for k in 1..=1000 {
        let t = k as f64 * dt;
        let acc = Vec3::new(0.0, 0.0, G);
        if k == 1 {
            // give it the velocity once, through a flow-free path: a perfect velocity
            f.axes[0].x[1] = 1.0;
        }
        f.predict(t, &r, &acc, G);
        if k % 5 == 0 && t > latency {
            let fix = MocapFix {
                t_meas: t - latency,
                position: Vec3::new(1.0 * (t - latency), 0.3, 1.0),
            };
            f.correct(&fix).unwrap();
        }
        if k == 1000 {
            errs = [f.xy()[0] - t, f.xy()[1] - 0.3];
        }
    }
    assert!(errs[0].abs() < 0.01 && errs[1].abs() < 0.01, "{errs:?}");
    // without the compensation (the delayed pose taken as current) x lags by v * latency
    let wide = PositionFilterConfig {
        gate_sigmas: 1e3,
        ..Default::default()
    };
    let mut g = PositionFilter::new(wide).unwrap();
    g.start(0.0, [0.0, 0.0], 0.5);
    g.axes[0].x[1] = 1.0;
    let mut lag = 0.0;
    for k in 1..=1000 {
        let t = k as f64 * dt;
        g.predict(t, &r, &Vec3::new(0.0, 0.0, G), G);
        if k % 5 == 0 && t > latency {
            g.correct(&MocapFix {
                t_meas: t,
                position: Vec3::new(t - latency, 0.3, 1.0),
            })
            .unwrap();
        }
        lag = g.xy()[0] - t;
    }
    assert!(lag < -0.03, "uncompensated lag {lag}");
    // too old, non-finite, outlier
    let now = 10.0;
    assert!(matches!(
        f.correct(&MocapFix {
            t_meas: now - 5.0,
            position: Vec3::zeros()
        }),
        Err(FixRejected::TooOld { .. })
    ));
    assert_eq!(
        f.correct(&MocapFix {
            t_meas: now,
            position: Vec3::new(f64::NAN, 0.0, 0.0)
        }),
        Err(FixRejected::Invalid("mocap pose"))
    );
    assert!(matches!(
        f.correct(&MocapFix {
            t_meas: now,
            position: Vec3::new(now + 50.0, 0.3, 1.0)
        }),
        Err(FixRejected::Outlier { .. })
    ));
    assert!(f.fix_age(now).unwrap() < 0.1);
}

#[test]
fn flow_compensation_removes_rotation() {
    // pitching at 0.5 rad/s over still ground: the flow is the rotation alone
    let gyro = Vec3::new(0.0, 0.5, 0.0);
    assert_eq!(flow_body_velocity([0.0, 0.5], &gyro, 2.0), [0.0, 0.0]);
    // moving forward at 1 m/s at 2 m: the ground turns backward, -0.5 rad/s about y
    assert_eq!(
        flow_body_velocity([0.0, -0.5], &Vec3::zeros(), 2.0),
        [1.0, 0.0]
    );
    // moving left at 1 m/s: +0.5 rad/s about x
    assert_eq!(
        flow_body_velocity([0.5, 0.0], &Vec3::zeros(), 2.0),
        [0.0, 1.0]
    );
}

#[test]
fn config_and_starting_are_checked() {
    let c = PositionFilterConfig {
        flow_sigma_rad_s: f64::NAN,
        ..Default::default()
    };
    assert_eq!(
        PositionFilter::new(c).unwrap_err().field,
        "flow_sigma_rad_s"
    );
    let mut f = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    assert_eq!(
        f.correct(&ZeroVelocity { t: 0.0 }),
        Err(FixRejected::NotStarted)
    );
    assert!(!f.predict(0.1, &Mat3::identity(), &Vec3::zeros(), G));
    f.start(0.0, [1.0, 2.0], 0.01);
    assert!(!f.predict(0.01, &Mat3::identity(), &Vec3::new(f64::NAN, 0.0, 0.0), G));
    assert!(f.predict(0.01, &Mat3::identity(), &Vec3::new(0.0, 0.0, G), G));
    assert_eq!(f.xy(), [1.0, 2.0]);
    f.correct(&ZeroVelocity { t: 0.01 }).unwrap();
}

#[test]
fn state_round_trips_bit_identically_and_bad_states_are_refused() {
    let mut a = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    a.start(0.0, [0.3, -0.2], 0.05);
    let r = rot_z(0.4);
    for k in 1..=300 {
        let t = k as f64 * 0.01;
        a.predict(t, &r, &Vec3::new(0.1, 0.0, G), G);
        if k % 7 == 0 {
            let _ = a.correct(&MocapFix {
                t_meas: t - 0.05,
                position: Vec3::new(0.3, -0.2, 0.6),
            });
        }
    }
    let saved = a.state();
    let mut b = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    b.set_state(&saved).unwrap();
    assert_eq!(a, b);
    for k in 301..=400 {
        let t = k as f64 * 0.01;
        for f in [&mut a, &mut b] {
            f.predict(t, &r, &Vec3::new(0.1, 0.0, G), G);
            let _ = f.correct(&FlowFix {
                t,
                v_body: [0.01, 0.0],
                range: 0.6,
                r_hat: r,
                v_z: 0.0,
            });
        }
    }
    assert_eq!(a.state(), b.state());
    let mut bad = saved;
    bad[5] = f64::NAN;
    assert!(b.set_state(&bad).is_err());
    let mut bad = saved;
    bad[3] = -1.0;
    assert!(PositionFilter::validate_state(&bad).is_err());
    let mut bad = saved;
    bad[29] = 500.0;
    assert!(PositionFilter::validate_state(&bad).is_err());
    let mut bad = saved;
    bad[4] += 1.0;
    assert!(PositionFilter::validate_state(&bad).is_err());
}

#[test]
fn only_source_fixes_refresh_the_age_and_bad_values_stay_out() {
    let mut f = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    f.start(0.0, [0.0, 0.0], 0.01);
    f.correct(&MocapFix {
        t_meas: 0.0,
        position: Vec3::zeros(),
    })
    .unwrap();
    for k in 1..=200 {
        let t = k as f64 * 0.01;
        f.predict(t, &Mat3::identity(), &Vec3::new(0.0, 0.0, G), G);
        f.correct(&ZeroVelocity { t }).unwrap();
    }
    // two seconds of zero-velocity fixes: the source is still two seconds old
    assert!((f.fix_age(2.0).unwrap() - 2.0).abs() < 1e-12);
    // a late fix does not move the age backwards
    f.correct(&MocapFix {
        t_meas: 1.99,
        position: Vec3::zeros(),
    })
    .unwrap();
    f.correct(&MocapFix {
        t_meas: 1.9,
        position: Vec3::zeros(),
    })
    .unwrap();
    assert!((f.fix_age(2.0).unwrap() - 0.01).abs() < 1e-9);
    // a NaN attitude is not predicted with; a NaN innovation is not applied
    let before = f.state();
    let mut nan = Mat3::identity();
    nan[(0, 0)] = f64::NAN;
    assert!(!f.predict(2.01, &nan, &Vec3::new(0.0, 0.0, G), G));
    assert!(f
        .correct(&FlowFix {
            t: 2.01,
            v_body: [0.0, 0.0],
            range: 0.5,
            r_hat: nan,
            v_z: 0.0,
        })
        .is_err());
    assert_eq!(f.state(), before);
}
