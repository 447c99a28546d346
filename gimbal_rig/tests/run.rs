//! Runs on the simulated rig (simulated time): completion, faults, interruption, bias
//! convergence, tuning, and the log as written.

use controller::estimation::filter::FilterGains;
use gimbal_rig::backend::{open_rig, BackendOptions, Rig};
use gimbal_rig::gimbal::Gimbal;
use gimbal_rig::log::{self, LogWriter, RunSettings};
use gimbal_rig::runner::{self, Clock, Ending, Summary};
use gimbal_rig::tune::{self, Grid};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

fn options(faults: &[&str]) -> BackendOptions {
    BackendOptions {
        baud: 1_000_000,
        fast: true,
        faults: faults.iter().map(|s| s.to_string()).collect(),
        mag_axes: "-x,y,z".into(),
        imu_axes: "x,y,z".into(),
        ..Default::default()
    }
}

fn settings(
    g: Gimbal,
    freqs: &[f64],
    duration: f64,
    rig: &Rig,
    cal: Option<controller::estimation::magcal::MagCalibration>,
) -> RunSettings {
    RunSettings {
        amplitude_deg: 20.0,
        frequencies_hz: freqs.to_vec(),
        duration_s: duration,
        axes: "both".into(),
        rate_hz: 100.0,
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
        mag_calibration: cal,
        started: "test".into(),
    }
}

fn go(
    g: Gimbal,
    faults: &[&str],
    freqs: &[f64],
    duration: f64,
    path: &Path,
    stop_at: Option<f64>,
    cal: Option<controller::estimation::magcal::MagCalibration>,
) -> (Summary, Rig) {
    let mut rig = open_rig(&options(faults), &g).unwrap();
    let s = settings(g, freqs, duration, &rig, cal);
    runner::prepare(&mut rig.bus, &g, s.amplitude_deg).unwrap();
    let mut w = LogWriter::create(path, &s).unwrap();
    let stop = AtomicBool::new(false);
    let bus = rig.sim.as_ref().unwrap().bus.clone();
    let set = move |t: f64| bus.lock().unwrap().advance_to(t);
    let Rig { bus, imu, .. } = &mut rig;
    let summary = runner::run(
        bus,
        imu,
        &s,
        s.mag_calibration.as_ref(),
        &mut w,
        &stop,
        Clock::Simulated(&set),
        |t, _| {
            if stop_at.is_some_and(|x| t >= x) {
                stop.store(true, Ordering::Relaxed);
            }
        },
    );
    drop(w);
    (summary, rig)
}

fn torque_states(rig: &Rig) -> Vec<bool> {
    rig.sim
        .as_ref()
        .unwrap()
        .bus
        .lock()
        .unwrap()
        .servos
        .iter()
        .map(|s| s.torque_enabled())
        .collect()
}

#[test]
fn a_run_logs_every_cycle_with_ground_truth_and_estimate() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("run.csv");
    let (s, rig) = go(Gimbal::default(), &[], &[0.5, 1.0], 5.0, &p, None, None);
    assert_eq!(s.ending, Ending::Completed);
    assert_eq!(s.samples, 1001); // 10 s at 100 Hz, both ends
    assert_eq!(torque_states(&rig), vec![false, false]);
    let lg = log::read(&p).unwrap();
    assert_eq!(lg.rows.len(), 1001);
    assert_eq!(lg.settings.frequencies_hz, vec![0.5, 1.0]);
    // the servos follow the goals; their positions are the ground truth
    let peak = lg
        .rows
        .iter()
        .map(|r| r.get("servo1_present_deg").abs())
        .fold(0.0, f64::max);
    assert!((peak - 20.0).abs() < 1.5, "peak {peak}");
    let r = &lg.rows[300];
    let (roll, pitch) = Gimbal::default().roll_pitch(
        Gimbal::default()
            .outer
            .units(r.get("servo1_present_deg").to_radians()),
        Gimbal::default()
            .inner
            .units(r.get("servo2_present_deg").to_radians()),
    );
    assert!((roll - r.get("roll_true")).abs() < 1e-9 && (pitch - r.get("pitch_true")).abs() < 1e-9);
    assert!(log::sidecar_path(&p).exists());
}

#[test]
fn estimated_bias_converges_to_the_simulated_gyro_bias() {
    // The magnetometer calibrated (the simulator's default field is distorted) and the
    // IMU at the rotation centre: measured (0.0104, -0.0203, 0.0154) for (0.01, -0.02, 0.015).
    let dir = tempfile::tempdir().unwrap();
    let g = Gimbal {
        lever_arm: [0.0; 3],
        ..Gimbal::default()
    };
    let m = vehicle::sensors::MagneticModel::typical_distorted();
    let cal = {
        // fit from a rotation sweep of the simulated sensor, as calibrate-mag does
        let mut rng = vehicle::rng::Rng::new(4);
        let pts: Vec<_> = (0..500)
            .map(|_| {
                let r = controller::so3::exp(
                    &(controller::so3::Vec3::new(rng.normal(), rng.normal(), rng.normal()) * 1.5),
                );
                m.soft_iron_matrix() * (r.transpose() * controller::so3::Vec3::from(m.field_nwu))
                    + controller::so3::Vec3::from(m.hard_iron)
            })
            .collect();
        controller::estimation::magcal::fit(&pts, None).unwrap()
    };
    let (s, _) = go(
        g,
        &[],
        &[0.5],
        900.0,
        &dir.path().join("long.csv"),
        None,
        Some(cal),
    );
    let truth = [0.01, -0.02, 0.015];
    for k in 0..3 {
        assert!(
            (s.bias[k] - truth[k]).abs() < 1e-3,
            "bias {:?} vs {truth:?}",
            s.bias
        );
    }
}

#[test]
fn a_servo_that_stops_answering_ends_the_run_safely() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("fault.csv");
    let (s, rig) = go(
        Gimbal::default(),
        &["silent:2@3"],
        &[1.0],
        10.0,
        &p,
        None,
        None,
    );
    match &s.ending {
        Ending::Fault(m) => assert!(m.contains("servo 2 stopped answering"), "{m}"),
        e => panic!("{e:?}"),
    }
    // the log holds every cycle up to the fault and parses
    let lg = log::read(&p).unwrap();
    assert_eq!(lg.rows.len(), s.samples);
    assert!((lg.rows.last().unwrap().v[0] - 3.0).abs() < 0.02);
    // torque off by broadcast, even for the silent servo
    assert_eq!(torque_states(&rig), vec![false, false]);
    assert!(s.torque_off);
}

#[test]
fn garbage_on_the_bus_ends_the_run_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("garbage.csv");
    let (s, rig) = go(
        Gimbal::default(),
        &["garbage:1@2", "noise:2/5"],
        &[1.0],
        10.0,
        &p,
        None,
        None,
    );
    match &s.ending {
        Ending::Fault(m) => assert!(m.contains("servo 1: garbled replies"), "{m}"),
        e => panic!("{e:?}"),
    }
    assert!(s.bus.skipped_bytes > 0 && s.bus.checksum_errors > 0);
    assert_eq!(log::read(&p).unwrap().rows.len(), s.samples);
    assert_eq!(torque_states(&rig), vec![false, false]);
}

#[test]
fn an_interrupted_run_keeps_its_log_and_switches_torque_off() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("int.csv");
    let (s, rig) = go(Gimbal::default(), &[], &[1.0], 10.0, &p, Some(4.0), None);
    assert_eq!(s.ending, Ending::Interrupted);
    let lg = log::read(&p).unwrap();
    assert_eq!(lg.rows.len(), s.samples);
    assert!(lg.rows.len() > 390 && lg.rows.len() < 410);
    assert_eq!(torque_states(&rig), vec![false, false]);
}

#[test]
fn tuned_gains_beat_the_papers_on_simulated_data() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tune.csv");
    go(
        Gimbal::default(),
        &[],
        &[0.5, 1.0, 2.0],
        15.0,
        &p,
        None,
        None,
    );
    let lg = log::read(&p).unwrap();
    let prepared = vec![tune::prepare(&lg).unwrap()];
    let t = tune::tune(
        &prepared,
        Grid {
            n: 12,
            ..Grid::default()
        },
        5.0,
        &|_, _| {},
    )
    .unwrap();
    assert!(
        t.best.objective() < 0.5 * t.baseline.objective(),
        "tuned {} vs paper {}",
        t.best.objective(),
        t.baseline.objective()
    );
    // refinement never loses to the best grid point
    let grid_best = t
        .grid
        .iter()
        .map(|s| s.objective())
        .fold(f64::INFINITY, f64::min);
    assert!(t.best.objective() <= grid_best);
    assert_eq!(t.best_per_frequency.len(), 3);
    let toml_text = tune::gains_toml(&t, &["tune.csv".into()]).unwrap();
    let v: toml::Table = toml::from_str(&toml_text).unwrap();
    assert!((v["k_p"].as_float().unwrap() - t.best.k_p).abs() < 1e-12);
    assert!(
        (v["f_p_hz"].as_float().unwrap() - t.best.k_p / (2.0 * std::f64::consts::PI)).abs() < 1e-12
    );
}
