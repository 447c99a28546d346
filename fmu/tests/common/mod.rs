//! Shared by the FMU tests that drive the controller in estimator mode.

use controller::estimation::filter::EstimatorConfig;

/// The controller FMU's parameters of an estimator configuration (the inverse of how the
/// FMU builds its `EstimatorConfig`; a cut-off of 0 is off).
pub fn estimator_values(est: &EstimatorConfig) -> [(&'static str, f64); 7] {
    [
        ("k_p", est.k_p),
        ("k_b", est.k_b),
        ("acc_cutoff_hz", est.acc_cutoff_hz.unwrap_or(0.0)),
        ("gyro_cutoff_hz", est.gyro_cutoff_hz.unwrap_or(0.0)),
        ("mag_cutoff_hz", est.mag_cutoff_hz.unwrap_or(0.0)),
        ("vertical_omega", est.vertical_omega),
        ("calibration.duration_s", est.calibration.duration_s),
    ]
}
