//! One control step (attitude + altitude + allocation + power), one position-control step
//! (figure-eight reference with flatness, the position law, attitude law, allocation), one
//! position-filter prediction and flow update, one RKMK4 plant step, and the setpoint
//! shaper (P17): a tick that follows its plan, and the worst tick, a re-plan from a motion
//! (a setpoint sent at rest that moves every tick re-plans every tick). The position step
//! against the attitude step is the cost of position control per tick.

use controller::allocation::Actuators;
use controller::control::{step, AttitudeLaw, Measured};
use controller::estimation::position::{FlowFix, PositionFilter, PositionFilterConfig};
use controller::flat::{FlatOutput, PositionReference, ShapeLimits, Shaper, ShapingConfig};
use controller::params::Params;
use controller::position::{FullState, PositionGains, PositionLaw};
use controller::reference::{PaperTrajectory, Trajectory};
use controller::so3::{Euler, Vec3};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use vehicle::dynamics::{Input, Plant, RigidBodyState};

fn bench(c: &mut Criterion) {
    let p = Params::PAPER;
    let traj = Trajectory::Paper(PaperTrajectory::default());
    let desired = traj.at(25.3);
    let m = Measured {
        r: Euler::new(0.2, -0.1, 0.05).to_rotation(),
        omega: Vec3::new(0.1, -0.3, 0.2),
        z: 0.55,
        v_z: 0.1,
    };
    c.bench_function("control_step_geometric", |b| {
        b.iter(|| {
            step(
                black_box(&p),
                AttitudeLaw::Geometric,
                black_box(&m),
                black_box(&desired),
            )
        })
    });
    c.bench_function("control_step_lmi", |b| {
        b.iter(|| {
            step(
                black_box(&p),
                AttitudeLaw::Lmi,
                black_box(&m),
                black_box(&desired),
            )
        })
    });
    c.bench_function("reference_eq36", |b| b.iter(|| traj.at(black_box(25.3))));
    let eight = PositionReference::figure_eight(Vec3::new(0.0, 0.0, 0.6));
    let mut law = PositionLaw::new(PositionGains::DEFAULT);
    let full = FullState {
        r: m.r,
        omega: m.omega,
        xi: Vec3::new(0.3, -0.2, 0.55),
        v: Vec3::new(0.2, 0.1, 0.1),
    };
    c.bench_function("position_step_figure_eight", |b| {
        b.iter(|| {
            law.step(
                &p,
                AttitudeLaw::Geometric,
                black_box(&full),
                &eight.at(black_box(13.1)),
                (1.0, 0.02),
            )
        })
    });
    let mut pf = PositionFilter::new(PositionFilterConfig::default()).unwrap();
    pf.start(0.0, [0.0, 0.0], 0.01);
    let mut t = 0.0;
    let acc = Vec3::new(0.1, -0.2, 9.8);
    c.bench_function("position_filter_predict_and_flow", |b| {
        b.iter(|| {
            t += 0.01;
            pf.predict(t, black_box(&m.r), black_box(&acc), 9.8);
            let _ = pf.correct(&FlowFix {
                t,
                v_body: [0.01, -0.02],
                range: 0.6,
                r_hat: m.r,
                v_z: 0.0,
            });
        })
    });
    c.bench_function("control_step_with_reference", |b| {
        b.iter(|| {
            step(
                &p,
                AttitudeLaw::Geometric,
                black_box(&m),
                &traj.at(black_box(25.3)),
            )
        })
    });
    let mut plant = Plant::new(
        p,
        RigidBodyState {
            omega: Vec3::new(0.3, 4.0, 0.2),
            ..Default::default()
        },
    );
    let input = Input::Actuators(Actuators {
        f_l: 23.0,
        f_r: 23.1,
        beta_l: 0.01,
        beta_r: -0.02,
    });
    c.bench_function("plant_rkmk4_step", |b| {
        b.iter(|| plant.step(black_box(&input), 1e-3))
    });
    let g = PositionGains::DEFAULT;
    let limits = ShapeLimits::of(
        &p,
        g.tilt_max,
        (g.min_thrust_to_weight, g.max_thrust_to_weight),
        &ShapingConfig::default(),
    );
    // a plan under way: 1 m ahead, 0.5 s into it
    let mut sh = Shaper::new();
    sh.start(Vec3::zeros(), 0.0);
    let target = FlatOutput::at_rest(Vec3::new(1.0, 0.0, 0.0), 0.0);
    sh.shape(0.0, &target, &limits);
    sh.shape(0.5, &target, &limits);
    let mid = sh;
    c.bench_function("shaper_tick_following_its_plan", |b| {
        let mut s = mid;
        b.iter(|| s.shape(black_box(0.52), &target, &limits))
    });
    // the worst tick: the setpoint reverses mid-plan, at speed
    let back = FlatOutput::at_rest(Vec3::new(-1.0, 0.5, 0.3), 0.0);
    c.bench_function("shaper_replan_reversing_at_speed", |b| {
        b.iter(|| {
            let mut s = mid;
            s.shape(black_box(0.52), black_box(&back), &limits)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
