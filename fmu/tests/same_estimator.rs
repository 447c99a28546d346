//! The FMU simulates the code that flies: one recorded sensor stream through
//! `BicopterController` in estimator mode and through the flight binary's `FlightCore`
//! gives bit-identical estimates and commands, tick by tick (both call the control crate's
//! `StateEstimator` and `control::step`).

use controller::so3::{rot_x, rot_y, Mat3, Vec3};
use drone::board::Message;
use drone::config::Config;
use drone::flight::{FlightCore, Mode};
use drone::tfmini::Frame;
use fmu::model::Model;
use fmu::models::controller::BicopterController;
use std::collections::HashMap;
use vehicle::sensors::{MagneticModel, SensorModel, SensorNoise, Truth};

fn index() -> HashMap<String, usize> {
    BicopterController::variables()
        .iter()
        .enumerate()
        .map(|(i, v)| (v.name.clone(), i))
        .collect()
}

#[test]
fn fmu_estimator_mode_equals_the_flight_core_bit_for_bit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../drone/flight.toml");
    let cfg = Config::load(&path).unwrap();
    let mut core = FlightCore::new(cfg.clone()).unwrap();

    let ix = index();
    let mut v: Vec<f64> = BicopterController::variables()
        .iter()
        .map(|x| x.start.unwrap_or(0.0))
        .collect();
    let set = |v: &mut Vec<f64>, name: &str, x: f64| v[ix[name]] = x;
    set(&mut v, "k_p", cfg.estimator.k_p);
    set(&mut v, "k_b", cfg.estimator.k_b);
    set(&mut v, "acc_cutoff_hz", cfg.estimator.acc_cutoff_hz);
    set(&mut v, "gyro_cutoff_hz", cfg.estimator.gyro_cutoff_hz);
    set(&mut v, "mag_cutoff_hz", cfg.estimator.mag_cutoff_hz);
    set(&mut v, "vertical_omega", cfg.estimator.vertical_omega);
    set(&mut v, "calibration.duration_s", cfg.calibration.duration_s);
    set(&mut v, "use_estimator", 1.0);
    set(&mut v, "reference", 2.0);
    set(&mut v, "z_d", cfg.mission.z_d);
    let mut fmu = BicopterController::new();
    fmu.initialize(0.0, &mut v).unwrap();

    // the recorded stream: 200 Hz IMU with noise and a 10 dps bias, 100 Hz lidar in cm;
    // at rest for 3 s, then rocking and climbing
    let noise = SensorNoise {
        gyro_bias: [0.17, -0.1, 0.05],
        ..Default::default()
    };
    let mut imu = SensorModel::new(9.8, Vec3::zeros(), noise, MagneticModel::default(), 7);
    let dt = 0.005;
    let (mut compared, mut armed_ticks) = (0, 0);
    for k in 0..2400 {
        let t = k as f64 * dt;
        let moving = t > 3.0;
        let a = if moving {
            0.05 * (2.0 * (t - 3.0)).sin()
        } else {
            0.0
        };
        let r: Mat3 = rot_x(a) * rot_y(-0.5 * a);
        let w = if moving {
            0.1 * (2.0 * (t - 3.0)).cos()
        } else {
            0.0
        };
        let rd = imu.sample(
            &Truth {
                r,
                omega: Vec3::new(w, -0.5 * w, 0.0),
                omega_dot: Vec3::zeros(),
                accel: Vec3::new(0.0, 0.0, if moving { 0.05 } else { 0.0 }),
            },
            dt,
        );
        let z = if moving {
            0.025 * (t - 3.0) * (t - 3.0)
        } else {
            0.0
        };
        let lidar = (k % 2 == 0).then(|| Frame {
            dist_cm: (z * 100.0).round() as u16,
            strength: 900,
            temp_raw: 2248,
        });
        // the FMU: inputs at the communication point t, outputs, then the step
        for (n, x) in [("acc", rd.acc), ("gyro", rd.gyro), ("mag", rd.mag)] {
            for i in 0..3 {
                set(&mut v, &format!("{n}[{}]", i + 1), x[i]);
            }
        }
        set(
            &mut v,
            "lidar_h",
            lidar.map_or(-1.0, |f| drone::tfmini::distance(&f).unwrap()),
        );
        fmu.calculate(t, &mut v).unwrap();
        // the flight core: the same events, then a tick every 20 ms
        if let Some(f) = &lidar {
            core.on_lidar(f);
        }
        core.on_imu_arrays(rd.acc.into(), rd.gyro.into(), rd.mag.into());
        if k % 4 == 0 {
            core.on_board(&Message::Heartbeat { seq: k as u32 });
            // arms once the vehicle is ready, as the FMU's host does
            core.set_auto_arm(true);
            let tick = core.tick(t);
            let est = core.estimator();
            let out = |n: &str| v[ix[n]];
            if tick.mode == Mode::Armed {
                armed_ticks += 1;
                let r_hat = est.r_hat();
                for i in 0..3 {
                    for j in 0..3 {
                        assert_eq!(
                            out(&format!("R_hat[{},{}]", i + 1, j + 1)).to_bits(),
                            r_hat[(i, j)].to_bits(),
                            "t = {t}"
                        );
                    }
                    assert_eq!(
                        out(&format!("b_hat[{}]", i + 1)).to_bits(),
                        tick.b_hat[i].to_bits(),
                        "t = {t}"
                    );
                }
                assert_eq!(out("z_hat").to_bits(), tick.z.to_bits(), "t = {t}");
                assert_eq!(out("v_z_hat").to_bits(), tick.v_z.to_bits(), "t = {t}");
                for (n, a) in ["f_l", "f_r", "beta_l", "beta_r"]
                    .iter()
                    .zip(tick.actuators)
                {
                    assert_eq!(out(n).to_bits(), a.to_bits(), "{n} at t = {t}");
                }
                compared += 1;
            } else {
                // not armed: the FMU's command is motors off too, and it says why
                assert_eq!(out("f_l"), 0.0, "t = {t}");
                assert_eq!(out("prearm"), tick.prearm as f64, "t = {t}");
            }
        }
        fmu.do_step(t, dt, &mut v).unwrap();
    }
    assert!(
        armed_ticks > 400 && compared == armed_ticks,
        "{armed_ticks} ticks armed"
    );
}
