//! Cost of one RKMK4 step of the plant (ns), for profiling the integrator:
//! `cargo run --release -p vehicle --example step_cost`.
use controller::allocation::Actuators;
use controller::params::Params;
use controller::so3::{Euler, Vec3};
use vehicle::dynamics::{Input, Plant, RigidBodyState};

fn main() {
    let state = RigidBodyState {
        r: Euler::new(0.5, -0.5, 0.5).to_rotation(),
        omega: Vec3::new(0.3, -0.2, 0.1),
        ..Default::default()
    };
    let input = Input::Actuators(Actuators {
        f_l: 23.0,
        f_r: 23.0,
        beta_l: 0.0,
        beta_r: 0.0,
    });
    for round in 0..5 {
        let mut plant = Plant::new(Params::PAPER, state);
        let n = 2_000_000;
        let t0 = std::time::Instant::now();
        for _ in 0..n {
            plant.step(&input, 1e-3);
        }
        let dt = t0.elapsed().as_secs_f64();
        println!(
            "round {round}: {:.1} ns per step (z = {:.3})",
            dt / n as f64 * 1e9,
            plant.state.xi.z
        );
    }
}
