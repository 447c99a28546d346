//! The plant FMU's sensor latency: with `imu_latency` = 4 communication steps the IMU
//! outputs are the undelayed plant's of 4 steps before, exactly; saved and restored
//! mid-run, the delayed outputs continue identically.

use fmu::model::Model;
use fmu::models::plant::BicopterPlant;
use std::collections::HashMap;

fn index() -> HashMap<String, usize> {
    BicopterPlant::variables()
        .iter()
        .enumerate()
        .map(|(i, v)| (v.name.clone(), i))
        .collect()
}

fn start(latency: f64) -> (BicopterPlant, Vec<f64>) {
    let ix = index();
    let mut v: Vec<f64> = BicopterPlant::variables()
        .iter()
        .map(|x| x.start.unwrap_or(0.0))
        .collect();
    for (n, x) in [
        ("imu_latency", latency),
        ("lidar_latency", latency),
        ("gyro_sigma", 0.01),
        ("acc_sigma", 0.02),
        ("Omega0[1]", 0.3),
        ("xi0[3]", 1.0),
        ("f_l", 20.0),
        ("f_r", 26.0),
        ("beta_l", 0.05),
    ] {
        v[ix[n]] = x;
    }
    let mut p = BicopterPlant::new();
    p.initialize(0.0, &mut v).unwrap();
    (p, v)
}

fn outputs(p: &mut BicopterPlant, t: f64, v: &mut [f64]) -> Vec<f64> {
    let ix = index();
    p.calculate(t, v).unwrap();
    [
        "acc[1]", "acc[2]", "acc[3]", "gyro[1]", "gyro[2]", "gyro[3]", "mag[1]", "lidar_h",
    ]
    .iter()
    .map(|n| v[ix[*n]])
    .collect()
}

#[test]
fn imu_and_lidar_outputs_lag_by_the_latency() {
    let h = 0.005;
    let (mut a, mut va) = start(0.0);
    let (mut b, mut vb) = start(4.0 * h);
    let mut undelayed = Vec::new();
    for k in 0..200 {
        let t = k as f64 * h;
        let ya = outputs(&mut a, t, &mut va);
        let yb = outputs(&mut b, t, &mut vb);
        if k >= 4 {
            assert_eq!(yb, undelayed[k - 4], "step {k}");
        } else {
            assert_eq!(
                yb,
                undelayed.first().cloned().unwrap_or(ya.clone()),
                "step {k}"
            );
        }
        undelayed.push(ya);
        a.do_step(t, h, &mut va).unwrap();
        b.do_step(t, h, &mut vb).unwrap();
    }
    assert_ne!(
        undelayed[10], undelayed[14],
        "the signal must change for the test to mean anything"
    );
}

#[test]
fn the_history_is_part_of_the_saved_state() {
    let h = 0.005;
    let (mut a, mut va) = start(0.02);
    for k in 0..50 {
        a.do_step(k as f64 * h, h, &mut va).unwrap();
    }
    let mut data = Vec::new();
    a.save(&mut data);
    BicopterPlant::validate_state(&va, &data).unwrap();
    let mut b = BicopterPlant::new();
    let mut vb = va.clone();
    b.load(&vb.clone(), &data).unwrap();
    for k in 50..80 {
        let t = k as f64 * h;
        assert_eq!(
            outputs(&mut a, t, &mut va),
            outputs(&mut b, t, &mut vb),
            "step {k}"
        );
        a.do_step(t, h, &mut va).unwrap();
        b.do_step(t, h, &mut vb).unwrap();
    }
    let mut bad = data.clone();
    let n = bad.len();
    bad[n - 3] = f64::NAN;
    assert!(BicopterPlant::validate_state(&va, &bad).is_err());
    assert!(BicopterPlant::validate_state(&va, &data[..n - 1]).is_err());
}
