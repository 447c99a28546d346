//! The bicopter's flight software for the Raspberry Pi. The software in the loop that flies
//! it against the simulated vehicle is the `sil` package; this one does not depend on the
//! simulator.
//!
//! | module | what |
//! |---|---|
//! | [`tfmini`] | TFmini-S UART frames, resynchronising parser |
//! | [`board`] | the flight-board link: framed messages with CRC-16 (docs/board-protocol.md) |
//! | [`msp`] | MSP v2 frames of the optical-flow + range module, resynchronising parser, flow to body velocity |
//! | [`mocap`] | motion capture over UDP: MAVLink ATT_POS_MOCAP / VISION_POSITION_ESTIMATE, NED to NWU; the receiver and its trusted sender (`mocap::receiver`) |
//! | [`error`] | what can stop the flight program, typed ([`error::Error`]) |
//! | [`config`] | the TOML configuration: vehicle, estimator, ESC table, servos, failsafes, position |
//! | [`mission`] | position-control missions from TOML: take-off, hold, waypoints, land, figure-eight |
//! | [`flight`] | the adapter around the control crate's flight core: wire formats in, board messages out |
//! | [`io`] | ports, the IMU sources (I2C or the SIL stream), the real-time loop |
//! | [`log`] | the flight log: a CSV row per cycle from the core's tick, the flight's events |
//! | [`uart`] | a raw termios UART (classic ioctls only, so it also runs under qemu-user) |

pub use links::board;
pub mod config;
pub mod error;
pub mod flight;
pub mod io;
pub mod log;
pub mod mission;
pub mod mocap;
pub mod msp;
pub mod params;
pub mod telemetry;
pub mod tfmini;
pub mod uart;
