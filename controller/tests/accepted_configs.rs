//! Every configuration the validators accept steps without a non-finite output: parameters
//! perturbed over four decades around the paper's (thrust limits between 1.02 and 10 times
//! the weight), random attitudes, rates and altitude
//! errors, both laws; estimator configurations over their whole accepted ranges.

use controller::control::{step, AttitudeLaw, Measured};
use controller::estimation::filter::{EstimatorConfig, ImuSample};
use controller::estimation::state::StateEstimator;
use controller::params::Params;
use controller::reference::{PaperTrajectory, Trajectory};
use controller::so3::{exp, Vec3};
use proptest::prelude::*;

fn factor() -> impl Strategy<Value = f64> {
    (-2.0f64..2.0).prop_map(|e| 10f64.powf(e))
}

prop_compose! {
    fn params()(f in proptest::collection::vec(factor(), 14), lift in 0.51f64..5.0) -> Params {
        let p = Params::PAPER;
        let m = p.m * f[0];
        Params {
            m,
            inertia: [p.inertia[0] * f[1], p.inertia[1] * f[2], p.inertia[2] * f[3]],
            l_m: p.l_m * f[4],
            l_p: p.l_p * f[5],
            k_r: [p.k_r[0] * f[6], p.k_r[1] * f[6], p.k_r[2] * f[6]],
            k_omega: [p.k_omega[0] * f[7], p.k_omega[1] * f[7], p.k_omega[2] * f[7]],
            k_z: p.k_z * f[8],
            k_v: p.k_v * f[9],
            f_max: m * p.g * lift, // two rotors lift 1.02 to 10 times the weight
            c_t: p.c_t * f[11],
            c_d: p.c_d * f[12],
            control_rate_hz: p.control_rate_hz * f[13],
            ..p
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, max_global_rejects: 200_000, ..ProptestConfig::default() })]

    #[test]
    fn accepted_params_give_finite_commands(
        p in params(),
        axis in proptest::array::uniform3(-3.0f64..3.0),
        omega in proptest::array::uniform3(-50.0f64..50.0),
        z in -100.0f64..100.0,
        v_z in -100.0f64..100.0,
        t in 0.0f64..60.0,
        lmi in any::<bool>(),
        paper in any::<bool>(),
    ) {
        prop_assume!(p.validate().is_ok());
        let m = Measured { r: exp(&Vec3::from(axis)), omega: Vec3::from(omega), z, v_z };
        let traj = if paper {
            Trajectory::Paper(PaperTrajectory::default())
        } else {
            Trajectory::Hover { z_d: 0.6, psi_d: 0.3 }
        };
        let law = if lmi { AttitudeLaw::Lmi } else { AttitudeLaw::Geometric };
        let out = step(&p, law, &m, &traj.at(t)).unwrap();
        let a = out.allocation.actuators;
        for x in [a.f_l, a.f_r, a.beta_l, a.beta_r, out.f_z, out.power_l.power, out.power_r.power] {
            prop_assert!(x.is_finite(), "{x} from {p:?}");
        }
        prop_assert!(out.tau.iter().all(|x| x.is_finite()));
        prop_assert!(a.f_l >= p.f_min - 1e-9 && a.f_l <= p.f_max + 1e-9);
        prop_assert!(a.beta_l.abs() <= p.beta_max + 1e-9);
    }

    #[test]
    fn accepted_estimator_configs_give_finite_estimates(
        k_p in (-3.0f64..3.0).prop_map(|e| 10f64.powf(e)),
        k_b in (-4.0f64..2.0).prop_map(|e| 10f64.powf(e)),
        cut in proptest::array::uniform3(prop_oneof![Just(None), (-2.0f64..4.0).prop_map(|e| Some(10f64.powf(e)))]),
        vertical_omega in 0.01f64..50.0,
        vertical_zeta in 0.1f64..5.0,
        calibrate in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let mut cfg = EstimatorConfig {
            k_p, k_b,
            acc_cutoff_hz: cut[0], gyro_cutoff_hz: cut[1], mag_cutoff_hz: cut[2],
            vertical_omega, vertical_zeta,
            ..Default::default()
        };
        cfg.calibration.enabled = calibrate;
        cfg.calibration.duration_s = 0.2;
        prop_assume!(cfg.validate().is_ok());
        let mut e = StateEstimator::new(cfg, 9.8).unwrap();
        let mut x = seed | 1;
        let mut noise = || {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for k in 0..200 {
            let t = k as f64 * 0.005;
            e.lidar(t, 0.3 + 0.01 * noise());
            e.imu(&ImuSample {
                t,
                acc: Vec3::new(0.1 * noise(), 0.1 * noise(), 9.8 + 0.1 * noise()),
                gyro: Vec3::new(0.01 * noise(), 0.01 * noise(), 0.01 * noise()),
                mag: Vec3::new(0.4, 0.01 * noise(), -0.1),
            }).unwrap();
        }
        let m = e.measured();
        prop_assert!(m.is_some(), "not ready after 1 s");
        let m = m.unwrap();
        prop_assert!(m.r.iter().chain(m.omega.iter()).all(|v| v.is_finite()));
        prop_assert!(m.z.is_finite() && m.v_z.is_finite());
    }
}
