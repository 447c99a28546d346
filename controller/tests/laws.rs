//! Control laws and references against numbers known independently.

use controller::attitude::{geometric, AttitudeReference};
use controller::control::{step, AttitudeLaw, Faults, Measured};
use controller::lmi::{certify, paper_k, PAPER_ALPHA, PAPER_EPSILON, PAPER_GAMMA};
use controller::params::Params;
use controller::reference::{PaperTrajectory, Trajectory};
use controller::so3::{exp, log, vee, Euler, Mat3, Vec3};

#[test]
fn zero_error_gives_pure_feedforward() {
    let p = Params::PAPER;
    let r_d = Euler::new(0.2, -0.1, 0.7).to_rotation();
    let omega_d = Vec3::new(0.3, -0.5, 0.9);
    let omega_d_dot = Vec3::new(-1.0, 0.4, 0.2);
    let reference = AttitudeReference {
        r_d,
        omega_d,
        omega_d_dot,
    };
    // R = R_d, Omega = Omega_d: e_R = e_Omega = 0
    let c = geometric(&p, &r_d, &omega_d, &reference);
    assert!(c.errors.e_r.norm() < 1e-15 && c.errors.e_omega.norm() < 1e-15);
    let j = Vec3::from(p.inertia);
    let ff = omega_d.cross(&j.component_mul(&omega_d)) + j.component_mul(&omega_d_dot);
    assert!((c.tau - ff).norm() < 1e-14, "{:?} vs {:?}", c.tau, ff);
}

#[test]
fn hover_state_gives_weight_split_evenly_with_zero_tilt() {
    let p = Params::PAPER;
    let d = Trajectory::Hover {
        z_d: 0.6,
        psi_d: 0.0,
    }
    .at(3.0);
    let m = Measured {
        r: Mat3::identity(),
        omega: Vec3::zeros(),
        z: 0.6,
        v_z: 0.0,
    };
    for law in [AttitudeLaw::Geometric, AttitudeLaw::Lmi] {
        let out = step(&p, law, &m, &d).unwrap();
        assert_eq!(out.f_z, p.m * p.g);
        let a = out.allocation.actuators;
        assert_eq!(
            (a.f_l, a.f_r, a.beta_l, a.beta_r),
            (p.m * p.g / 2.0, p.m * p.g / 2.0, 0.0, 0.0)
        );
        assert!(out.allocation.saturation.is_none() && out.faults.is_none());
        // docs/conventions.md: 460 W at 23 N; P scales as f^1.5
        assert!((out.power_l.power - 462.9 * (p.m * p.g / 2.0 / 23.0f64).powf(1.5)).abs() < 0.2);
    }
}

#[test]
fn inverted_attitude_is_a_fault_with_a_finite_command() {
    let p = Params::PAPER;
    let d = Trajectory::Hover {
        z_d: 0.6,
        psi_d: 0.0,
    }
    .at(0.0);
    let m = Measured {
        r: Euler::new(3.0, 0.0, 0.0).to_rotation(),
        omega: Vec3::zeros(),
        z: 0.0,
        v_z: 0.0,
    };
    let out = step(&p, AttitudeLaw::Geometric, &m, &d).unwrap();
    assert!(out.faults.0 & Faults::ALTITUDE_UNDEFINED != 0);
    assert_eq!(out.f_z, 0.0);
    assert!(out.allocation.actuators.is_finite());
    let bad = Measured { z: f64::NAN, ..m };
    assert!(step(&p, AttitudeLaw::Geometric, &bad, &d).is_err());
}

/// `Omega_d` and `Omega_d_dot` against central finite differences of `R_d(t)`.
#[test]
fn analytic_omega_d_and_its_derivative_match_finite_differences() {
    for phase_continuous in [false, true] {
        let traj = PaperTrajectory {
            phase_continuous,
            ..Default::default()
        };
        let h = 1e-5;
        let mut checked = 0;
        let mut t = 0.05;
        while t < 52.0 {
            // stay away from the segment boundaries, where eq. (36) jumps
            let near_edge = [4.0f64, 16.0, 20.0, 32.0, 36.0, 48.0]
                .iter()
                .any(|e| (t - e).abs() < 1e-3);
            if !near_edge {
                let d = traj.at(t);
                let (rp, rm) = (traj.at(t + h).attitude.r_d, traj.at(t - h).attitude.r_d);
                // body rate: R_d^T R_d_dot = hat(Omega_d); log form is second-order accurate too
                let fd_omega = log(&(rm.transpose() * rp)) / (2.0 * h);
                let fd_omega2 = vee(&(d.attitude.r_d.transpose() * (rp - rm))) / (2.0 * h);
                let fd_dot =
                    (traj.at(t + h).attitude.omega_d - traj.at(t - h).attitude.omega_d) / (2.0 * h);
                assert!((fd_omega - d.attitude.omega_d).norm() < 1e-8, "t={t}");
                assert!((fd_omega2 - d.attitude.omega_d).norm() < 1e-8, "t={t}");
                assert!(
                    (fd_dot - d.attitude.omega_d_dot).norm() < 1e-6,
                    "t={t}: {fd_dot:?} vs {:?}",
                    d.attitude.omega_d_dot
                );
                checked += 1;
            }
            t += 0.137;
        }
        assert!(checked > 300);
    }
    // A general three-axis motion exercises the full ZYX kinematics and its derivative.
    let eta = |t: f64| Vec3::new(0.4 * (1.3 * t).sin(), 0.3 * (0.7 * t).cos(), 1.1 * t);
    let deriv = |f: &dyn Fn(f64) -> Vec3, t: f64, h: f64| (f(t + h) - f(t - h)) / (2.0 * h);
    for &t in &[0.3, 1.7, 4.2] {
        let h = 1e-4;
        let e = |t: f64| Euler::new(eta(t).x, eta(t).y, eta(t).z);
        let rates = |t: f64| deriv(&eta, t, 1e-6);
        let acc = deriv(&rates, t, h);
        let d = controller::reference::Desired::from_euler(e(t), rates(t), acc, Default::default());
        let omega = |t: f64| controller::so3::euler_rates_to_body(e(t), &rates(t));
        let fd = log(&(e(t - h).to_rotation().transpose() * e(t + h).to_rotation())) / (2.0 * h);
        assert!((fd - d.attitude.omega_d).norm() < 1e-6);
        assert!((deriv(&omega, t, h) - d.attitude.omega_d_dot).norm() < 1e-4);
    }
}

#[test]
fn paper_lmi_gain_is_certified() {
    let p = Params::PAPER;
    let cert = certify(&p, &paper_k(), PAPER_ALPHA, PAPER_EPSILON, PAPER_GAMMA);
    // docs/control-notes.md 4: closed loop s^2 + 5.754 s + 6.151 per axis, slowest pole -1.419
    assert!(
        (cert.max_pole_real + 1.419).abs() < 2e-3,
        "{}",
        cert.max_pole_real
    );
    assert!(cert.max_pole_real < -PAPER_ALPHA);
    assert!(cert.holds(PAPER_ALPHA), "{cert:?}");
    // A gain that is stable but too slow for alpha is not certified.
    let slow = paper_k() * 0.02;
    let c2 = certify(&p, &slow, PAPER_ALPHA, PAPER_EPSILON, PAPER_GAMMA);
    assert!(c2.max_pole_real > -PAPER_ALPHA && !c2.holds(PAPER_ALPHA));
}

#[test]
fn exp_log_are_inverse_on_random_rotations() {
    for i in 0..1000 {
        let f = i as f64;
        let w = Vec3::new((f * 0.37).sin(), (f * 0.61).cos(), (f * 0.11).sin())
            * (3.1f64 * (f * 0.013).sin().abs());
        let r = exp(&w);
        assert!((exp(&log(&r)) - r).norm() < 1e-12);
    }
}
