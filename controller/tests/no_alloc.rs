//! The per-step paths allocate nothing: a counting global allocator watches this thread
//! while the control step, the plant step, the estimator update, the replay and the
//! ellipsoid accumulation run.

use controller::allocation::Actuators;
use controller::control::{step, AttitudeLaw, Measured};
use controller::estimation::filter::{replay, Estimate, Estimator, EstimatorConfig, ImuSample};
use controller::estimation::magcal::EllipsoidFit;
use controller::params::Params;
use controller::reference::{PaperTrajectory, Trajectory};
use controller::so3::{Euler, Vec3};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use vehicle::dynamics::{Input, Plant, RigidBodyState};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator unchanged; only counts calls on this thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn hot_paths_do_not_allocate() {
    let p = Params::PAPER;
    let traj = Trajectory::Paper(PaperTrajectory::default());
    let mut plant = Plant::new(
        p,
        RigidBodyState {
            r: Euler::new(0.3, -0.2, 0.1).to_rotation(),
            ..Default::default()
        },
    );
    let mut est = Estimator::new(EstimatorConfig::default());
    let samples: Vec<ImuSample> = (0..2000)
        .map(|k| ImuSample {
            t: k as f64 * 0.005,
            acc: Vec3::new(0.1, -0.2, 9.8),
            gyro: Vec3::new(0.01, 0.02, -0.01),
            mag: Vec3::new(0.4, 0.01, -0.1),
        })
        .collect();
    let mut out = vec![Estimate::default(); samples.len()];
    let mut fit = EllipsoidFit::new(0.5);

    let before = allocations();
    for (k, sample) in samples.iter().enumerate().take(1000) {
        let t = k as f64 * 0.02;
        let s = plant.state;
        let m = Measured {
            r: s.r,
            omega: s.omega,
            z: s.xi.z,
            v_z: s.v.z,
        };
        let out = step(&p, AttitudeLaw::Geometric, &m, &traj.at(t)).unwrap();
        let _ = step(&p, AttitudeLaw::Lmi, &m, &traj.at(t)).unwrap();
        plant.advance(&Input::Actuators(out.allocation.actuators), 0.02, 1e-3);
        est.update(sample).unwrap();
        fit.add(&sample.mag);
    }
    plant.step(&Input::Actuators(Actuators::default()), 1e-3);
    replay(&EstimatorConfig::default(), &samples, &mut out).unwrap();
    let after = allocations();
    assert_eq!(
        after - before,
        0,
        "{} allocations in the hot paths",
        after - before
    );
    // the counter does see allocations
    let v: Vec<u8> = Vec::with_capacity(10);
    assert!(allocations() > after);
    drop(v);
}
