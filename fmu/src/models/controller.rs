//! `BicopterController`: attitude law (geometric eq. 27 or LMI eq. 42), altitude law
//! (eq. 33) and allocation (eqs. 13-17), from the control crate; the reference from
//! inputs, the paper's trajectory (eq. 36) or hover; optionally the estimator
//! (TRIAD + eq. 46 filter + lidar altitude) on raw sensor inputs. Position control on
//! SE(3) (`controller::position`): reference 3 takes the flat outputs from the
//! inputs `x_d`, `v_d`, `a_d`, `jerk_d`, `snap_d`, `psi_ref`, `psi_rate`, `psi_accel`,
//! reference 4 flies the built-in figure-eight
//! (`PositionReference::figure_eight_with_period`) about `eight_center` in `eight_period`;
//! both feed back the true position and velocity inputs `xi`, `v`.
//!
//! Timing: the control law runs at `control_rate_hz` (50 Hz) on ticks `t0 + k T`. At a
//! communication point on or after a new tick the outputs are recomputed from the current
//! inputs (direct feedthrough, declared in ModelStructure); between ticks they are held.
//! A master stepping at `T` therefore sees the native simulator's sample-and-hold loop.
//! In estimator mode the sensor inputs at each communication point are filtered, and the
//! filter state advances in `fmi2DoStep`; without it the flight core runs with estimation
//! off on the true state inputs (the paper's ideal loop).
//!
//! As a Reference-FMUs model: `variables` (the value references and the variable table),
//! `model` (the state, initialisation, `calculate`, the saved state), `flight` (the flight
//! core behind the variables) and `arrivals` (the sensor inputs' arrival times).

mod arrivals;
mod flight;
mod model;
mod variables;
pub use arrivals::FIRST_ARRIVAL_S;
pub use flight::FAULT_MOTORS_STOPPED;
use model::{flat_from_inputs, write_control, write_estimate};
pub use model::{
    BicopterController, FAULT_ESTIMATOR_NOT_READY, REFERENCE_FIGURE_EIGHT,
    REFERENCE_POSITION_INPUTS,
};
use variables::vr;
