//! Attitude estimation, section 6.2.2 (eqs. 43-46): low-pass filtering of the raw IMU
//! vectors, TRIAD primary estimate, Mahony's passive complementary filter with gyro-bias
//! estimation, magnetometer ellipsoid calibration, lidar altitude, the pre-arm calibration,
//! and [`StateEstimator`], the whole block of fig. 2 that every user runs. (The sensor
//! models of the simulators live in the `vehicle` crate: they do not fly.)
//!
//! Accelerometer readings are **specific force** (at rest and level `acc = +g e3`), as the
//! LSM9DS1 reports. The paper writes `acc ~ -g R^T e3` (its sign after its own axis
//! reflections); with specific force TRIAD takes `r3 = acc / |acc|`.

pub mod calibration;
pub mod filter;
pub mod lidar;
pub mod lowpass;
pub mod magcal;
pub mod position;
pub mod state;
pub mod triad;
pub mod vertical;

pub use filter::{
    ComplementaryFilter, Discretisation, Estimate, Estimator, EstimatorConfig, FilterGains,
    ImuSample,
};
pub use state::{Phase, StateEstimator};
pub use triad::{triad, TriadError};
