//! The plant integrator: conservation laws, convergence order, free fall, actuator models.

use controller::allocation::{Actuators, Wrench};
use controller::params::Params;
use controller::so3::{orthogonality_error, Mat3, Vec3};
use vehicle::dynamics::{ActuatorModel, Input, Plant, RigidBodyState};

fn tumbling(omega0: Vec3) -> Plant {
    Plant::new(
        Params::PAPER,
        RigidBodyState {
            omega: omega0,
            ..Default::default()
        },
    )
}

const NO_WRENCH: Input = Input::Wrench(Wrench {
    force: Vec3::new(0.0, 0.0, 0.0),
    torque: Vec3::new(0.0, 0.0, 0.0),
});

#[test]
fn torque_free_motion_conserves_spatial_angular_momentum_over_60s_at_1ms() {
    // Near the intermediate axis (J_x = 0.366 is intermediate), the hardest case.
    let mut plant = tumbling(Vec3::new(0.3, 4.0, 0.2));
    let j = Params::PAPER.inertia;
    let pi0 = plant.state.spatial_angular_momentum(&j);
    let e0 = plant.state.rotational_energy(&j);
    let mut worst_pi: f64 = 0.0;
    let mut worst_e: f64 = 0.0;
    for _ in 0..60_000 {
        plant.step(&NO_WRENCH, 1e-3);
        worst_pi = worst_pi.max((plant.state.spatial_angular_momentum(&j) - pi0).norm());
        worst_e = worst_e.max((plant.state.rotational_energy(&j) - e0).abs());
    }
    assert!(worst_pi < 1e-9, "|R J Omega - pi0| reached {worst_pi:e}");
    assert!(worst_e < 1e-9, "energy drift {worst_e:e}");
    assert!(orthogonality_error(&plant.state.r) < 1e-12);
}

fn final_attitude(h: f64, t_end: f64) -> Mat3 {
    let mut plant = tumbling(Vec3::new(0.3, 4.0, 0.2));
    let n = (t_end / h).round() as usize;
    for _ in 0..n {
        plant.step(&NO_WRENCH, h);
    }
    plant.state.r
}

#[test]
fn rkmk4_converges_with_fourth_order() {
    let t = 4.0;
    let reference = final_attitude(1e-4, t);
    let hs = [0.04, 0.02, 0.01];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| (final_attitude(h, t) - reference).norm())
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (3.7..4.3).contains(&order),
            "observed order {order:.3} from errors {errs:?}"
        );
    }
}

#[test]
fn free_fall_matches_minus_g_t_squared_over_two() {
    let p = Params::PAPER;
    let mut plant = Plant::new(p, RigidBodyState::default());
    let off = Input::Actuators(Actuators::default());
    let h = 1e-3;
    for k in 1..=3000 {
        plant.step(&off, h);
        let t = k as f64 * h;
        assert!((plant.state.xi.z + p.g * t * t / 2.0).abs() < 1e-10);
        assert!((plant.state.v.z + p.g * t).abs() < 1e-10);
    }
    assert_eq!(plant.state.xi.x, 0.0);
}

#[test]
fn hover_thrust_holds_position() {
    let p = Params::PAPER;
    let mut plant = Plant::new(p, RigidBodyState::default());
    let hover = Input::Actuators(Actuators {
        f_l: p.m * p.g / 2.0,
        f_r: p.m * p.g / 2.0,
        beta_l: 0.0,
        beta_r: 0.0,
    });
    plant.advance(&hover, 10.0, 1e-3);
    assert!(plant.state.xi.norm() < 1e-9 && plant.state.omega.norm() < 1e-12);
}

#[test]
fn tilted_rotors_produce_eq_7_torque_response() {
    // Opposite tilts give pure yaw torque tau_3 = l_m (v_r - v_l); check Omega_dot.
    let p = Params::PAPER;
    let mut plant = Plant::new(p, RigidBodyState::default());
    let f = 20.0;
    let b = 0.1;
    let cmd = Input::Actuators(Actuators {
        f_l: f,
        f_r: f,
        beta_l: -b,
        beta_r: b,
    });
    let h = 1e-4;
    plant.step(&cmd, h);
    let tau3 = p.l_m * 2.0 * f * b.sin();
    assert!((plant.state.omega.z - tau3 / p.inertia[2] * h).abs() < 1e-9);
}

#[test]
fn motor_lag_and_servo_rate_limit_shape_the_actuator_response() {
    let p = Params::PAPER;
    let mut plant = Plant::new(p, RigidBodyState::default());
    plant.actuator_model = ActuatorModel {
        servo_tau: 0.0,
        servo_rate_max: 1.0,
        motor_tau: 0.05,
    };
    let cmd = Input::Actuators(Actuators {
        f_l: 10.0,
        f_r: 10.0,
        beta_l: 0.5,
        beta_r: -0.5,
    });
    plant.advance(&cmd, 0.05, 1e-3);
    // first-order lag: 1 - e^-1 of the step after one time constant
    let expected = 10.0 * (1.0 - (-1.0f64).exp());
    assert!(
        (plant.actuators.f_l - expected).abs() < 1e-6,
        "{}",
        plant.actuators.f_l
    );
    // rate limit: 1 rad/s for 50 ms (minus the 1 ms lag's start-up) <= 0.05 rad
    assert!(plant.actuators.beta_l <= 0.05 + 1e-12 && plant.actuators.beta_l > 0.045);
    assert!((plant.actuators.beta_r + plant.actuators.beta_l).abs() < 1e-12);
    plant.advance(&cmd, 1.0, 1e-3);
    assert!((plant.actuators.beta_l - 0.5).abs() < 1e-6);
}

#[test]
fn ground_holds_a_vehicle_without_enough_thrust_and_releases_it_at_lift_off() {
    let p = Params::PAPER;
    let mut plant = Plant::new(p, RigidBodyState::default());
    plant.ground = Some(0.0);
    let weak = Input::Actuators(Actuators {
        f_l: 10.0,
        f_r: 10.0,
        beta_l: 0.0,
        beta_r: 0.0,
    });
    plant.advance(&weak, 1.0, 1e-3);
    assert!(plant.is_resting() && plant.state.xi.z == 0.0 && plant.state.v.z == 0.0);
    let strong = Input::Actuators(Actuators {
        f_l: 30.0,
        f_r: 30.0,
        beta_l: 0.0,
        beta_r: 0.0,
    });
    plant.advance(&strong, 1.0, 1e-3);
    let a = 60.0 / p.m - p.g;
    assert!(!plant.is_resting());
    assert!(
        (plant.state.xi.z - a / 2.0).abs() < 1e-3,
        "{}",
        plant.state.xi.z
    );
}
