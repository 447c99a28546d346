//! What simulates the bicopter, kept apart from what flies (`controller`):
//!
//! | module | what |
//! |---|---|
//! | [`assembly`] | the simulated vehicle assembled once: plant, IMU, links, flow module, motion capture, seeded streams |
//! | [`dynamics`] | rigid-body dynamics (eqs. 4-7), RKMK4 on SO(3), actuator models, ground contact |
//! | [`sensors`] | seeded LSM9DS1-like IMU model (noise, bias, lever arm, hard and soft iron) |
//! | [`wind`] | steady wind and Dryden turbulence (MIL-F-8785C, low altitude), acting through the rotor drag |
//! | [`profile`] | the realistic vehicle profile: datasheet IMU errors, latency, jitter, rotor drag, motor lag, AX-12A servos |
//! | [`link`] | the realistic vehicle's links: IMU latency and jitter, the lidar's rate and latency, the servo bus delay |
//! | [`flow`] | seeded optical-flow + range module (MSP v2 sensor class): flow with rotation, quantised counts, quality, range |
//! | [`mocap`] | seeded motion capture: latency and jitter, pose noise, dropout bursts |
//! | [`rng`] | the seeded random source (xoshiro256**), bit-identical on every target |
//!
//! The simulator (`bicopter-sim`), the plant FMU and the drone's SIL use this crate; the
//! flight binary does not.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod assembly;
pub mod dynamics;
pub mod flow;
pub mod link;
pub mod mocap;
pub mod profile;
pub mod rng;
pub mod sensors;
pub mod wind;
