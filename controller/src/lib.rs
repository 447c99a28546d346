//! Geometric attitude and altitude control of a tilt-rotor bicopter on SO(3).
//!
//! This crate implements Vundela & Muralidharan (2024), "Nonlinear Attitude and Altitude
//! Trajectory Tracking Control of a Bicopter UAV in Geometric Framework". It is pure
//! mathematics: no I/O, no heap allocation, `no_std` without the default `std` feature.
//! Each equation of the paper lives in one module, with its number in a comment:
//!
//! | module | paper |
//! |---|---|
//! | [`so3`] | hat / vee (8-9), exp / log, ZYX Euler kinematics |
//! | [`params`] | parameters of section 6 |
//! | (`vehicle` crate) | rigid-body dynamics (2-7), RKMK4, sensor models: what simulates, not what flies |
//! | [`allocation`] | forward map (10-12) and exact inverse (13-17) |
//! | [`attitude`] | geometric tracking law (18-27) |
//! | [`altitude`] | altitude law (31-33) |
//! | [`reference`](mod@reference) | trajectory (36), hover, step |
//! | [`lmi`] | LMI baseline (37-42) and its certificate |
//! | [`power`] | thruster power (section 6) |
//! | [`control`] | one step of fig. 2: laws, allocation, power |
//! | [`flight`] | fig. 2 and the position stack as one event-driven core: what every host runs |
//! | [`estimation`] | low-pass, TRIAD (43-44), complementary filter (45-46), pre-arm calibration, magnetometer fit, lidar, [`estimation::StateEstimator`] |
//!
//! Conventions: NWU frames, z up; `R` maps body to inertial; ZYX Euler angles
//! `R = Rz(psi) Ry(theta) Rx(phi)`; SI units and radians.
//!
//! ```
//! use controller::{control, params::Params, reference::Trajectory, so3::{Mat3, Vec3}};
//!
//! let p = Params::PAPER;
//! let desired = Trajectory::Hover { z_d: 0.6, psi_d: 0.0 }.at(0.0);
//! let at_hover = control::Measured { r: Mat3::identity(), omega: Vec3::zeros(), z: 0.6, v_z: 0.0 };
//! let out = control::step(&p, control::AttitudeLaw::Geometric, &at_hover, &desired).unwrap();
//! // Zero error: F_z = m g, half of it on each rotor, no tilt, no torque.
//! assert_eq!(out.f_z, p.m * p.g);
//! assert_eq!(out.allocation.actuators.f_l, p.m * p.g / 2.0);
//! assert_eq!(out.allocation.actuators.beta_l, 0.0);
//! assert_eq!(out.tau, Vec3::zeros());
//! ```
#![cfg_attr(not(any(feature = "std", test)), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod allocation;
pub mod altitude;
pub mod attitude;
pub mod control;
pub mod estimation;
pub mod field;
pub mod flat;
pub mod flight;
pub mod lmi;
mod math;
pub mod params;
pub mod position;
pub mod power;
pub mod reference;
pub mod so3;

pub use field::FieldError;

pub use nalgebra;
