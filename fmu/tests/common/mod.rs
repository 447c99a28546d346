//! Shared by the FMU tests that drive the controller in estimator mode.

use controller::estimation::filter::EstimatorConfig;

/// The controller FMU's parameters of an estimator configuration (the inverse of how the
/// FMU builds its `EstimatorConfig`; a cut-off of 0 is off).
pub fn estimator_values(est: &EstimatorConfig) -> [(&'static str, f64); 7] {
    [
        ("k_p", est.k_p),
        ("k_b", est.k_b),
        ("lowpass_acc", est.acc_cutoff_hz.unwrap_or(0.0)),
        ("lowpass_gyro", est.gyro_cutoff_hz.unwrap_or(0.0)),
        ("lowpass_mag", est.mag_cutoff_hz.unwrap_or(0.0)),
        ("vertical_omega", est.vertical_omega),
        ("ground_time", est.calibration.duration_s),
    ]
}
