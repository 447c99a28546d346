//! Attitude estimation, section 6.2.2 (eqs. 43-46): low-pass filtering of the raw IMU
//! vectors, TRIAD primary estimate, Mahony's passive complementary filter with gyro-bias
//! estimation, magnetometer ellipsoid calibration, lidar altitude, and (with `std`)
//! seeded LSM9DS1-like sensor models for the simulators.
//!
//! Accelerometer readings are **specific force** (at rest and level `acc = +g e3`), as the
//! LSM9DS1 reports. The paper writes `acc ~ -g R^T e3` (its sign after its own axis
//! reflections); with specific force TRIAD takes `r3 = acc / |acc|`.

pub mod filter;
pub mod lidar;
pub mod lowpass;
pub mod magcal;
pub mod rng;
#[cfg(feature = "std")]
pub mod sensors;
pub mod triad;
pub mod vertical;

pub use filter::{
    ComplementaryFilter, Discretisation, Estimate, Estimator, EstimatorConfig, FilterGains,
    ImuSample,
};
pub use triad::{triad, TriadError};
