//! The gimbal rig of section 6.2.3: a two-axis AX-12A gimbal turns an LSM9DS1; the servos'
//! positions are the ground truth for tuning the complementary filter's `k_p` and `k_b`.
//!
//! | module | what |
//! |---|---|
//! | [`dynamixel`] | Protocol 1.0 framing, checksum, resynchronising parser |
//! | [`bus`] | bus master: ping, read, write, reg-write/action, sync-write, retries, counters |
//! | [`ax12`] | AX-12A control table, unit conversions |
//! | [`backend`] | opening the hardware or the simulated rig |
//! | [`simservo`] | simulated AX-12A servos on a pty (or in process), with fault injection |
//! | [`error`] | what can stop a run, a tuning or a report, typed ([`error::RigError`]) |
//! | [`gimbal`] | geometry: servo angles to ground-truth attitude and rates |
//! | [`limits`] | the documented range of every numeric input, and the checks |
//! | [`simrig`] | simulated rig: servos + simulated LSM9DS1 fed by the sensor models |
//! | [`log`] | CSV logs with settings; reader that names file and line |
//! | [`runner`] | the sinusoid run on absolute deadlines, safe on every exit path |
//! | [`tune`] | grid + refinement of `(k_p, k_b)` on all cores |
//! | [`report`], [`svg`] | HTML report with SVG charts |

#![forbid(unsafe_code)]

pub mod ax12;
pub mod backend;
pub mod bus;
pub mod dynamixel;
pub mod error;
pub mod gimbal;
pub mod limits;
pub mod log;
pub mod report;
pub mod runner;
pub mod simrig;
pub mod simservo;
pub mod svg;
pub mod tune;
