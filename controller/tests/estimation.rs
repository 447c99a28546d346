//! The attitude estimator against known truths: TRIAD exactness, filter convergence and
//! bias recovery, tracking of the gimbal's +/-20 deg sinusoids, the ellipsoid fit.

use controller::estimation::filter::{
    replay, Discretisation, Estimate, Estimator, EstimatorConfig, FilterGains, ImuSample,
};
use controller::estimation::magcal::{fit, MagCalError};
use controller::estimation::triad;
use controller::so3::{
    euler_accel_to_body, euler_rates_to_body, exp, log, orthogonality_error, Euler, Mat3, Vec3,
};
use std::f64::consts::PI;
use vehicle::rng::Rng;
use vehicle::sensors::{MagneticModel, SensorModel, SensorNoise, Truth};

const FIELD: [f64; 3] = [0.40, 0.0, -0.10];

fn random_rotation(rng: &mut Rng) -> Mat3 {
    let axis = Vec3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
    exp(&(axis * (PI * rng.uniform())))
}

#[test]
fn triad_is_exact_for_noise_free_readings_of_random_attitudes() {
    let mut rng = Rng::new(3);
    for _ in 0..10_000 {
        let r = random_rotation(&mut rng);
        let acc = r.transpose() * Vec3::new(0.0, 0.0, 9.81);
        let mag = r.transpose() * Vec3::from(FIELD);
        let est = triad(&acc, &mag).unwrap();
        assert!((est - r).norm() < 1e-12);
        assert!(orthogonality_error(&est) < 1e-13);
    }
}

/// The gimbal motion: roll and pitch `amp sin(2 pi f t)`, pitch a quarter period behind.
fn gimbal_truth(t: f64, amp: f64, f: f64) -> Truth {
    let w = 2.0 * PI * f;
    let e = Euler::new(amp * (w * t).sin(), amp * (w * t - PI / 2.0).sin(), 0.0);
    let rates = Vec3::new(
        amp * w * (w * t).cos(),
        amp * w * (w * t - PI / 2.0).cos(),
        0.0,
    );
    let acc = Vec3::new(
        -amp * w * w * (w * t).sin(),
        -amp * w * w * (w * t - PI / 2.0).sin(),
        0.0,
    );
    Truth {
        r: e.to_rotation(),
        omega: euler_rates_to_body(e, &rates),
        omega_dot: euler_accel_to_body(e, &rates, &acc),
        accel: Vec3::zeros(),
    }
}

fn samples(
    seconds: f64,
    rate: f64,
    noise: SensorNoise,
    lever_arm: Vec3,
    truth: impl Fn(f64) -> Truth,
) -> (Vec<ImuSample>, Vec<Truth>) {
    let mut m = SensorModel::new(9.8, lever_arm, noise, MagneticModel::default(), 11);
    let n = (seconds * rate) as usize;
    let mut out = Vec::with_capacity(n);
    let mut truths = Vec::with_capacity(n);
    for k in 0..n {
        let t = k as f64 / rate;
        let tr = truth(t);
        let r = m.sample(&tr, 1.0 / rate);
        out.push(ImuSample {
            t,
            acc: r.acc,
            gyro: r.gyro,
            mag: r.mag,
        });
        truths.push(tr);
    }
    (out, truths)
}

/// Final attitude errors over time of a run started 90 deg away from the truth.
fn converge_from_90_deg(discretisation: Discretisation) -> Vec<(f64, f64)> {
    let (data, truths) = samples(300.0, 50.0, SensorNoise::ideal(), Vec3::zeros(), |t| {
        gimbal_truth(t, 20f64.to_radians(), 0.5)
    });
    let cfg = EstimatorConfig {
        discretisation,
        ..EstimatorConfig::unfiltered(FilterGains::default())
    };
    let mut est = Estimator::new(cfg);
    let start = truths[0].r * exp(&Vec3::new(0.0, PI / 2.0, 0.0));
    est.initialise(start, Vec3::zeros(), data[0].t);
    let mut errs = Vec::new();
    for (s, tr) in data.iter().zip(&truths).skip(1) {
        let e = est.update(s).unwrap();
        errs.push((s.t, log(&(tr.r.transpose() * e.r_hat)).norm()));
    }
    errs
}

#[test]
fn filter_converges_from_a_90_deg_initial_error_on_noise_free_data() {
    let paper = converge_from_90_deg(Discretisation::Paper);
    let at = |e: &[(f64, f64)], t: f64| e.iter().find(|(tt, _)| *tt >= t).unwrap().1;
    // the correction rate is 2 k_p sin(err) ~ 10 rad/s at 90 deg: still far off after one step
    assert!(at(&paper, 0.02) > 1.2 && at(&paper, 0.02) < PI / 2.0);
    // eq. (46) as written settles to a one-sample lead, |Omega| dt; |Omega| peaks at
    // A w = 20 deg * pi rad/s = 1.10 rad/s, so the lead is at most 0.022 rad at 50 Hz.
    let lead = 20f64.to_radians() * PI * 0.02;
    let tail = paper
        .iter()
        .filter(|(t, _)| *t > 200.0)
        .map(|x| x.1)
        .fold(0.0, f64::max);
    assert!(
        tail < 1.05 * lead && tail > 0.9 * lead,
        "paper form: {tail} vs |Omega| dt = {lead}"
    );
    // predict-then-correct removes the lead. What is left comes from holding the gyro
    // reading of the interval's end: a rate error |Omega_dot| dt / 2, balanced by the
    // correction 2 k_p err, so err <= A w^2 dt / (4 k_p) = 3.4e-3 rad here (measured 2.9e-3).
    let pc = converge_from_90_deg(Discretisation::PredictCorrect);
    assert!(at(&pc, 2.0) < 0.05, "{}", at(&pc, 2.0));
    let tail = pc
        .iter()
        .filter(|(t, _)| *t > 200.0)
        .map(|x| x.1)
        .fold(0.0, f64::max);
    let hold = 20f64.to_radians() * PI * PI * 0.02 / (4.0 * 1.6 * PI);
    assert!(
        tail < hold && tail < 0.2 * lead,
        "predict-correct: {tail} vs {hold}"
    );
}

#[test]
fn filter_recovers_a_constant_gyro_bias_to_1e_4() {
    let bias = [0.01, -0.02, 0.015];
    let noise = SensorNoise {
        gyro_bias: bias,
        ..SensorNoise::ideal()
    };
    let r0 = Euler::new(0.1, -0.2, 0.7).to_rotation();
    let still = |_t: f64| Truth {
        r: r0,
        omega: Vec3::zeros(),
        omega_dot: Vec3::zeros(),
        accel: Vec3::zeros(),
    };
    // default gains: the bias mode's time constant is about k_p / k_b = 100 s
    let (data, _) = samples(1200.0, 50.0, noise, Vec3::zeros(), still);
    let mut out = vec![Estimate::default(); data.len()];
    replay(&EstimatorConfig::default(), &data, &mut out).unwrap();
    let b = out.last().unwrap().b_hat;
    assert!((b - Vec3::from(bias)).amax() < 1e-4, "bias estimate {b:?}");
    assert!(log(&(r0.transpose() * out.last().unwrap().r_hat)).norm() < 1e-5);
}

/// Roll and pitch estimation errors (rad) of a replay against the truth, after `skip_s`.
fn rms_roll_pitch(
    data: &[ImuSample],
    truths: &[Truth],
    cfg: &EstimatorConfig,
    skip_s: f64,
) -> (f64, f64) {
    let mut out = vec![Estimate::default(); data.len()];
    replay(cfg, data, &mut out).unwrap();
    let (mut sr, mut sp, mut n) = (0.0, 0.0, 0);
    for ((s, e), tr) in data.iter().zip(&out).zip(truths) {
        if s.t < skip_s {
            continue;
        }
        let (a, b) = (Euler::from_rotation(&e.r_hat), Euler::from_rotation(&tr.r));
        sr += (a.phi - b.phi).powi(2);
        sp += (a.theta - b.theta).powi(2);
        n += 1;
    }
    ((sr / n as f64).sqrt(), (sp / n as f64).sqrt())
}

/// Measured: with the default LSM9DS1-like noise and bias, default gains and low-pass
/// cut-offs, 100 Hz samples, a +/-20 deg 1 Hz two-axis sinusoid is tracked with
/// 0.28 deg RMS roll and 0.29 deg RMS pitch error (after a 60 s bias settling).
/// The bound carries a margin of about 1.4x.
pub const NOISY_TRACKING_RMS_BOUND_DEG: f64 = 0.4;

#[test]
fn filter_tracks_a_20_deg_1hz_two_axis_sinusoid_on_noisy_data() {
    let (data, truths) = samples(240.0, 100.0, SensorNoise::default(), Vec3::zeros(), |t| {
        gimbal_truth(t, 20f64.to_radians(), 1.0)
    });
    let (roll, pitch) = rms_roll_pitch(&data, &truths, &EstimatorConfig::default(), 60.0);
    eprintln!(
        "RMS roll {:.3} deg, pitch {:.3} deg",
        roll.to_degrees(),
        pitch.to_degrees()
    );
    assert!(roll.to_degrees() < NOISY_TRACKING_RMS_BOUND_DEG);
    assert!(pitch.to_degrees() < NOISY_TRACKING_RMS_BOUND_DEG);
    // the gyro alone (no correction) would drift away with the 0.02 rad/s bias
    let gyro_only = EstimatorConfig {
        k_p: 1e-9,
        k_b: 0.0,
        ..EstimatorConfig::default()
    };
    let (r2, p2) = rms_roll_pitch(&data, &truths, &gyro_only, 60.0);
    assert!(r2 > 10.0 * roll && p2 > 10.0 * pitch);
}

#[test]
fn lever_arm_ripple_appears_in_roll() {
    // fig. 10: the accelerometer at the tip of the gimbal sees tangential and centripetal
    // acceleration, which TRIAD reads as tilt; the estimate ripples.
    let truth = |t| gimbal_truth(t, 20f64.to_radians(), 1.0);
    let noise = SensorNoise::ideal();
    let (clean, tr) = samples(60.0, 100.0, noise, Vec3::zeros(), truth);
    let (arm, _) = samples(60.0, 100.0, noise, Vec3::new(0.0, 0.0, 0.12), truth);
    let cfg = EstimatorConfig::default();
    let (r0, _) = rms_roll_pitch(&clean, &tr, &cfg, 20.0);
    let (r1, _) = rms_roll_pitch(&arm, &tr, &cfg, 20.0);
    assert!(r1 > 5.0 * r0.max(1e-4), "lever arm {r1} vs none {r0}");
}

#[test]
fn ellipsoid_fit_recovers_hard_and_soft_iron_from_noisy_data() {
    let mut rng = Rng::new(99);
    let field = Vec3::from(FIELD);
    let f = field.norm();
    let model = MagneticModel::typical_distorted();
    let soft = model.soft_iron_matrix();
    let hard = Vec3::from(model.hard_iron);
    let sigma = 0.002; // gauss
    let points: Vec<Vec3> = (0..2000)
        .map(|_| {
            let r = random_rotation(&mut rng);
            soft * (r.transpose() * field)
                + hard
                + Vec3::new(rng.normal(), rng.normal(), rng.normal()) * sigma
        })
        .collect();
    let cal = fit(&points, Some(f)).unwrap();
    // offset to 1e-3 gauss (noise 2e-3 per axis, 2000 points), soft iron to 1% (symmetric:
    // the fit's sqrtm choice matches a symmetric distortion)
    assert!(
        (Vec3::from(cal.offset) - hard).amax() < 1e-3,
        "{:?}",
        cal.offset
    );
    let err = (cal.soft_iron_matrix() * soft - Mat3::identity()).amax();
    assert!(err < 0.01, "A^-1 S - I = {err}");
    // calibrated magnitude is constant to within the noise
    let mags: Vec<f64> = points.iter().map(|p| cal.apply(p).norm()).collect();
    let mean = mags.iter().sum::<f64>() / mags.len() as f64;
    let sd = (mags.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / mags.len() as f64).sqrt();
    assert!(
        (mean - f).abs() < 1e-3 && sd < 2.0 * sigma,
        "mean {mean} sd {sd}"
    );
    assert!(cal.rms_relative_residual < 2.0 * sigma / f);
    // raw magnitudes vary by far more
    let raw: Vec<f64> = points.iter().map(|p| p.norm()).collect();
    let spread =
        raw.iter().cloned().fold(0.0, f64::max) - raw.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 20.0 * sd);
}

#[test]
fn ellipsoid_fit_rejects_too_few_and_planar_points() {
    let pts: Vec<Vec3> = (0..9)
        .map(|i| Vec3::new((i as f64).cos(), (i as f64).sin(), 0.1 * i as f64))
        .collect();
    assert_eq!(fit(&pts, None).unwrap_err(), MagCalError::TooFewPoints(9));
    // a rotation about z only: every point in one plane
    let planar: Vec<Vec3> = (0..200)
        .map(|i| {
            let a = i as f64 * 0.05;
            Vec3::new(0.4 * a.cos() + 0.1, 0.4 * a.sin() - 0.05, 0.2)
        })
        .collect();
    assert!(
        matches!(fit(&planar, None), Err(MagCalError::Degenerate(_))),
        "{:?}",
        fit(&planar, None)
    );
    let mut bad = pts.clone();
    bad.extend(pts.iter().map(|p| p * 2.0));
    bad[3].x = f64::NAN;
    assert_eq!(fit(&bad, None).unwrap_err(), MagCalError::NonFinite);
}

#[test]
fn replay_matches_sample_by_sample_updates_and_reports_bad_samples() {
    let (mut data, _) = samples(10.0, 200.0, SensorNoise::default(), Vec3::zeros(), |t| {
        gimbal_truth(t, 0.3, 1.0)
    });
    let cfg = EstimatorConfig::default();
    let mut out = vec![Estimate::default(); data.len()];
    assert_eq!(replay(&cfg, &data, &mut out).unwrap(), data.len());
    let mut est = Estimator::new(cfg);
    for (s, o) in data.iter().zip(&out) {
        assert_eq!(est.update(s).unwrap(), *o);
    }
    data[500].t = data[499].t; // a repeated time stamp
    let (i, e) = replay(&cfg, &data, &mut out).unwrap_err();
    assert_eq!(i, 500);
    assert!(e.to_string().contains("time step"));
}

#[test]
fn lidar_altitude_uses_the_estimate() {
    use controller::estimation::lidar::{altitude, distance_m};
    let r = Euler::new(0.2, -0.1, 1.0).to_rotation();
    let h = distance_m(70, 900).unwrap();
    assert!((altitude(&r, h) - 0.7 * 0.2f64.cos() * 0.1f64.cos()).abs() < 1e-12);
}
