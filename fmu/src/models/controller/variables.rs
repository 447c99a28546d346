//! The controller FMU's variable table: every parameter, input and output with its start
//! value, unit and description, and the value references of the groups (`vr`).

use crate::model::{Table, Var};
use crate::vars::{add_vehicle, schema_param};
use controller::estimation::calibration::CalibrationConfig;
use controller::estimation::filter::EstimatorConfig;
use controller::field::{self, Field};
use controller::flat::ShapingConfig;
use controller::flight::flow::INAV_DEFAULT_OPFLOW_SCALE;
use controller::flight::CoreConfig;
use controller::params::Params;
use controller::position::{FailsafeConfig, PositionGains};
use std::sync::OnceLock;

/// The value references: the first of each group of variables, in table order (a group
/// of a vector or matrix is consecutive). `table` checks that each group lands here.
pub(crate) mod vr {
    pub(crate) use crate::vars::vehicle_vr::*;
    pub(crate) const K_R: usize = 7; // `k_R[1]` .. `k_R[3]`
    pub(crate) const K_OMEGA: usize = 10; // `k_Omega[1]` .. `k_Omega[3]`
    pub(crate) const K_Z: usize = 13; // `k_z`
    pub(crate) const K_V: usize = 14; // `k_v`
    pub(crate) const K_P: usize = 15; // `k_p`
    pub(crate) const K_B: usize = 16; // `k_b`
    pub(crate) const F_MIN: usize = 17; // `f_min`
    pub(crate) const F_MAX: usize = 18; // `f_max`
    pub(crate) const BETA_MAX: usize = 19; // `beta_max`
    pub(crate) const C_T: usize = 20; // `c_t`
    pub(crate) const C_D: usize = 21; // `c_d`
    pub(crate) const CONTROL_RATE_HZ: usize = 22; // `control_rate_hz`
    pub(crate) const MIN_COS_TILT: usize = 23; // `min_cos_tilt`
    pub(crate) const CUTOFF_HZ: usize = 24; // `acc_cutoff_hz` .. `mag_cutoff_hz`
    pub(crate) const VERTICAL_OMEGA: usize = 27; // `vertical_omega`
    pub(crate) const CALIBRATION_DURATION_S: usize = 28; // `calibration.duration_s`
    pub(crate) const LAW: usize = 29; // `controller`
    pub(crate) const REFERENCE: usize = 30; // `reference`
    pub(crate) const USE_ESTIMATOR: usize = 31; // `use_estimator`
    pub(crate) const PHASE_CONTINUOUS: usize = 32; // `phase_continuous`
    pub(crate) const R: usize = 33; // `R[1,1]` .. `R[3,3]`
    pub(crate) const OMEGA: usize = 42; // `Omega[1]` .. `Omega[3]`
    pub(crate) const Z: usize = 45; // `z`
    pub(crate) const V_Z: usize = 46; // `v_z`
    pub(crate) const R_D: usize = 47; // `R_d[1,1]` .. `R_d[3,3]`
    pub(crate) const OMEGA_D: usize = 56; // `Omega_d[1]` .. `Omega_d[3]`
    pub(crate) const OMEGA_D_DOT: usize = 59; // `Omega_d_dot[1]` .. `Omega_d_dot[3]`
    pub(crate) const Z_D: usize = 62; // `z_d`
    pub(crate) const V_ZD: usize = 63; // `v_zd`
    pub(crate) const A_ZD: usize = 64; // `a_zd`
    pub(crate) const ACC: usize = 65; // `acc[1]` .. `acc[3]`
    pub(crate) const GYRO: usize = 68; // `gyro[1]` .. `gyro[3]`
    pub(crate) const MAG: usize = 71; // `mag[1]` .. `mag[3]`
    pub(crate) const LIDAR_H: usize = 74; // `lidar_h`
    pub(crate) const F_L: usize = 75; // `f_l`
    pub(crate) const F_R: usize = 76; // `f_r`
    pub(crate) const BETA_L: usize = 77; // `beta_l`
    pub(crate) const BETA_R: usize = 78; // `beta_r`
    pub(crate) const TAU: usize = 79; // `tau[1]` .. `tau[3]`
    pub(crate) const F_Z: usize = 82; // `F_z`
    pub(crate) const E_R: usize = 83; // `e_R[1]` .. `e_R[3]`
    pub(crate) const E_OMEGA: usize = 86; // `e_Omega[1]` .. `e_Omega[3]`
    pub(crate) const PSI_ERR: usize = 89; // `Psi`
    pub(crate) const PHI_D: usize = 90; // `phi_d`
    pub(crate) const THETA_D: usize = 91; // `theta_d`
    pub(crate) const PSI_D: usize = 92; // `psi_d`
    pub(crate) const P_L: usize = 93; // `P_l`
    pub(crate) const P_R: usize = 94; // `P_r`
    pub(crate) const SATURATED: usize = 95; // `saturated`
    pub(crate) const SATURATION_BITS: usize = 96; // `saturation_bits`
    pub(crate) const FAULTS: usize = 97; // `faults`
    pub(crate) const R_HAT: usize = 98; // `R_hat[1,1]` .. `R_hat[3,3]`
    pub(crate) const B_HAT: usize = 107; // `b_hat[1]` .. `b_hat[3]`
    pub(crate) const Z_HAT: usize = 110; // `z_hat`
    pub(crate) const V_Z_HAT: usize = 111; // `v_z_hat`
    pub(crate) const PREARM: usize = 112; // `prearm`
    pub(crate) const K_X: usize = 113; // `position.gains.k_x[1]` .. `position.gains.k_x[3]`
    pub(crate) const POS_K_V: usize = 116; // `position.gains.k_v[1]` .. `position.gains.k_v[3]`
    pub(crate) const K_I: usize = 119; // `position.gains.k_i[1]` .. `position.gains.k_i[3]`
    pub(crate) const I_MAX: usize = 122; // `position.gains.i_max`
    pub(crate) const I_ZONE: usize = 123; // `position.gains.i_zone`
    pub(crate) const TILT_MAX: usize = 124; // `position.gains.tilt_max`
    pub(crate) const MIN_TTW: usize = 125; // `position.gains.min_thrust_to_weight`
    pub(crate) const MAX_TTW: usize = 126; // `position.gains.max_thrust_to_weight`
    pub(crate) const FX_FEEDFORWARD: usize = 127; // `position.gains.fx_feedforward`
    pub(crate) const EIGHT_CENTER: usize = 128; // `eight_center[1]` .. `eight_center[3]`
    pub(crate) const XI: usize = 131; // `xi[1]` .. `xi[3]`
    pub(crate) const VEL: usize = 134; // `v[1]` .. `v[3]`
    pub(crate) const X_D: usize = 137; // `x_d[1]` .. `x_d[3]`
    pub(crate) const V_D: usize = 140; // `v_d[1]` .. `v_d[3]`
    pub(crate) const A_D: usize = 143; // `a_d[1]` .. `a_d[3]`
    pub(crate) const PSI_REF: usize = 146; // `psi_ref`
    pub(crate) const E_X: usize = 147; // `e_x[1]` .. `e_x[3]`
    pub(crate) const E_V: usize = 150; // `e_v[1]` .. `e_v[3]`
    pub(crate) const XI_D: usize = 153; // `xi_d[1]` .. `xi_d[3]`
    pub(crate) const INT_E_X: usize = 156; // `int_e_x[1]` .. `int_e_x[3]`
    pub(crate) const FORCE_LIMIT: usize = 159; // `force_limit`
    pub(crate) const DRAG: usize = 160; // `position.gains.drag[1]` .. `position.gains.drag[3]`
    pub(crate) const START_XY: usize = 163; // `start_x` .. `start_y`
    pub(crate) const FAILSAFE_TIMEOUT: usize = 165; // `position.failsafe.timeout_s`
    pub(crate) const DESCENT_RATE: usize = 166; // `position.failsafe.descent_rate`
    pub(crate) const LANDED_Z: usize = 167; // `position.failsafe.landed_z`
    pub(crate) const FLOW_RATE: usize = 168; // `flow_rate[1]` .. `flow_rate[2]`
    pub(crate) const FLOW_QUALITY: usize = 170; // `flow_quality`
    pub(crate) const FLOW_RANGE: usize = 171; // `flow_range`
    pub(crate) const FLOW_VALID: usize = 172; // `flow_valid`
    pub(crate) const FLOW_TIME: usize = 173; // `flow_time`
    pub(crate) const FAILSAFE: usize = 174; // `failsafe`
    pub(crate) const XY_HAT: usize = 175; // `xy_hat[1]` .. `xy_hat[2]`
    pub(crate) const V_XY_HAT: usize = 177; // `v_xy_hat[1]` .. `v_xy_hat[2]`
    pub(crate) const FLOW_FIX_AGE: usize = 179; // `flow_fix_age`
    pub(crate) const SENSOR_TIMES: usize = 180; // `sensor_times`
    pub(crate) const IMU_TIME: usize = 181; // `imu_time`
    pub(crate) const LIDAR_TIME: usize = 182; // `lidar_time`
    pub(crate) const FLIGHT_MODE: usize = 183; // `flight_mode`
    pub(crate) const FLOW_RATE_HZ: usize = 184; // `flow_rate_hz`
    pub(crate) const FLOW_COUNTS_PER_DEG: usize = 185; // `flow_counts_per_deg`
    pub(crate) const EIGHT_PERIOD: usize = 186; // `eight_period`
    pub(crate) const JERK_D: usize = 187; // `jerk_d[1]` .. `jerk_d[3]`
    pub(crate) const SNAP_D: usize = 190; // `snap_d[1]` .. `snap_d[3]`
    pub(crate) const PSI_RATE: usize = 193; // `psi_rate`
    pub(crate) const PSI_ACCEL: usize = 194; // `psi_accel`
    pub(crate) const HOVER_ESTIMATOR: usize = 195; // `position.gains.hover_estimator`
    pub(crate) const HOVER_NOISE: usize = 196; // `position.gains.hover_noise`
    pub(crate) const HOVER_ACC_NOISE: usize = 197; // `position.gains.hover_acc_noise`
    pub(crate) const SHORTFALL_S: usize = 198; // `position.failsafe.shortfall_s`
    pub(crate) const HOVER_RATIO: usize = 199; // `hover_ratio`
    pub(crate) const SHAPING: usize = 200; // `position.shaping.enabled`
    pub(crate) const SHAPING_LIMITS: usize = 201; // `position.shaping.margin` .. `position.shaping.psi_accel_max`
    pub(crate) const XY_ERROR_MAX: usize = 206; // `position.gains.xy_error_max`
}

/// The FMU's name of a position-law setting (a `PositionGains` field, `k_v[1]` and the
/// like): `position.gains.` and the field, as in the flight configuration's
/// `[position.gains]` table.
pub(super) fn gain(field: &str) -> String {
    format!("position.gains.{field}")
}

/// The FMU's name of a position-source failsafe setting (a `FailsafeConfig` field):
/// `position.failsafe.` and the field, as in the flight configuration's
/// `[position.failsafe]` table.
pub(super) fn failsafe_name(field: &str) -> String {
    format!("position.failsafe.{field}")
}

/// Adds the rows of `table` whose name or base name is `base` (one, or a vector's three),
/// named `prefix` and the row's name, with start values from `starts` and `pre` and `post`
/// around the row's meaning; returns the first value reference.
#[rustfmt::skip]
fn rows(t: &mut Table, (table, starts): (&[Field], &[f64]), base: &str, (prefix, pre, post): (&str, &str, &str)) -> usize {
    let first = t.vars.len();
    for (f, x) in table.iter().zip(starts).filter(|(f, _)| f.name == base || f.base() == base) {
        t.add(schema_param(&format!("{prefix}{}", f.name), f, *x, pre, post));
    }
    assert!(t.vars.len() > first, "no schema row {base}");
    first
}

const IN_ESTIMATOR_MODE: &str = "Estimator mode, references 3 and 4: ";

#[rustfmt::skip]
fn vehicle(t: &mut Table, base: &str) -> usize {
    rows(t, (&Params::FIELDS, &Params::PAPER.values()), base, ("", "", ""))
}

#[rustfmt::skip]
fn estimator(t: &mut Table, base: &str, post: &str) -> usize {
    let starts = EstimatorConfig::default().values().map(|v| v.unwrap_or(0.0));
    rows(t, (&EstimatorConfig::FIELDS, &starts), base, ("", "Estimator: ", post))
}

#[rustfmt::skip]
fn gains(t: &mut Table, base: &str) -> usize {
    let starts = PositionGains::DEFAULT.values();
    rows(t, (&PositionGains::FIELDS, &starts), base, ("position.gains.", "", " (references 3, 4)"))
}

#[rustfmt::skip]
fn failsafe(t: &mut Table, base: &str) -> usize {
    let starts = FailsafeConfig::default().values();
    rows(t, (&FailsafeConfig::FIELDS, &starts), base, ("position.failsafe.", IN_ESTIMATOR_MODE, ""))
}

fn core(t: &mut Table, name: &str, start: f64, post: &str) -> usize {
    let f = field::row(&CoreConfig::FIELDS, name);
    t.add(schema_param(name, f, start, IN_ESTIMATOR_MODE, post))
}

pub(super) fn table() -> &'static Vec<Var> {
    static T: OnceLock<Vec<Var>> = OnceLock::new();
    T.get_or_init(|| {
        let at = |want: usize, got: usize| assert_eq!(want, got, "a group out of its value reference");
        let g = PositionGains::DEFAULT;
        let mut t = Table::default();
        at(vr::M, add_vehicle(&mut t));
        at(vr::K_R, vehicle(&mut t, "k_R"));
        at(vr::K_OMEGA, vehicle(&mut t, "k_Omega"));
        at(vr::K_Z, vehicle(&mut t, "k_z"));
        at(vr::K_V, vehicle(&mut t, "k_v"));
        at(vr::K_P, estimator(&mut t, "k_p", ""));
        at(vr::K_B, estimator(&mut t, "k_b", ""));
        at(vr::F_MIN, vehicle(&mut t, "f_min"));
        at(vr::F_MAX, vehicle(&mut t, "f_max"));
        at(vr::BETA_MAX, vehicle(&mut t, "beta_max"));
        at(vr::C_T, vehicle(&mut t, "c_t"));
        at(vr::C_D, vehicle(&mut t, "c_d"));
        at(vr::CONTROL_RATE_HZ, vehicle(&mut t, "control_rate_hz"));
        at(vr::MIN_COS_TILT, vehicle(&mut t, "min_cos_tilt"));
        at(vr::CUTOFF_HZ, {
                let first = estimator(&mut t, "acc_cutoff_hz", "; 0: none");
                estimator(&mut t, "gyro_cutoff_hz", "; 0: none");
                estimator(&mut t, "mag_cutoff_hz", "; 0: none");
                first
            });
        at(vr::VERTICAL_OMEGA, estimator(&mut t, "vertical_omega", ""));
        at(vr::CALIBRATION_DURATION_S, {
                let c = CalibrationConfig::default();
                let f = field::row(&CalibrationConfig::FIELDS, "calibration.duration_s");
                let mut v = schema_param(f.name, f, c.duration_s, "Estimator: pre-arm calibration at rest (gyro bias averaged, R_hat by TRIAD; motors off until accepted): ", "; 0: off (filter from the first TRIAD, zero bias)");
                v.bounds = Some((0.0, f.hi));
                t.add(v)
            });
        at(vr::LAW, t.add(Var::int_param("controller", 0, "Attitude law: 0 geometric (eq. 27), 1 LMI baseline (eq. 42)")));
        at(vr::REFERENCE, t.add(Var::int_param("reference", 0, "Reference: 0 external inputs, 1 paper trajectory (eq. 36) at altitude z_d, 2 hover at z_d, 3 position control on the flat reference x_d, v_d, a_d, jerk_d, snap_d, psi_ref, psi_rate, psi_accel (inputs), 4 position control on the built-in figure-eight about eight_center in eight_period")));
        at(vr::USE_ESTIMATOR, t.add(Var::bool_param("use_estimator", false, "Estimate R, Omega, z, v_z from acc, gyro, mag, lidar_h instead of using R, Omega, z, v_z")));
        at(vr::PHASE_CONTINUOUS, t.add(Var::bool_param("phase_continuous", false, "Reference 1: sin(omega (t - t_segment)) instead of the paper's absolute-time form")));
        at(vr::R, {
                let f = t.add9("R", |n, d| Var::input(n, 0.0, None, d), "Attitude R (body to inertial), input");
                identity_start(&mut t, f)
            });
        at(vr::OMEGA, t.add3("Omega", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Body angular velocity"));
        at(vr::Z, t.add(Var::input("z", 0.0, Some("m"), "Altitude (NWU, up)")));
        at(vr::V_Z, t.add(Var::input("v_z", 0.0, Some("m/s"), "Vertical velocity")));
        at(vr::R_D, {
                let f = t.add9("R_d", |n, d| Var::input(n, 0.0, None, d), "Desired attitude R_d (reference 0)");
                identity_start(&mut t, f)
            });
        at(vr::OMEGA_D, t.add3("Omega_d", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Desired body angular velocity (reference 0)"));
        at(vr::OMEGA_D_DOT, t.add3("Omega_d_dot", |n, d| Var::input(n, 0.0, Some("rad/s2"), d), "Desired angular acceleration (reference 0)"));
        at(vr::Z_D, t.add(Var::input("z_d", 0.6, Some("m"), "Desired altitude (references 0, 1, 2)")));
        at(vr::V_ZD, t.add(Var::input("v_zd", 0.0, Some("m/s"), "Desired vertical velocity (reference 0)")));
        at(vr::A_ZD, t.add(Var::input("a_zd", 0.0, Some("m/s2"), "Desired vertical acceleration (reference 0)")));
        at(vr::ACC, t.add3("acc", |n, d| Var::input(n, 0.0, Some("m/s2"), d), "Accelerometer specific force, body axes (estimator mode)"));
        at(vr::GYRO, t.add3("gyro", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Gyroscope rate, body axes (estimator mode)"));
        at(vr::MAG, t.add3("mag", |n, d| Var::input(n, 0.0, None, d), "Magnetometer field in gauss, body axes (estimator mode)"));
        at(vr::LIDAR_H, t.add(Var::input("lidar_h", 0.0, Some("m"), "Lidar range along body -z; negative means invalid (estimator mode)")));
        at(vr::F_L, t.add(Var::output("f_l", Some("N"), true, "Left rotor thrust command")));
        at(vr::F_R, t.add(Var::output("f_r", Some("N"), true, "Right rotor thrust command")));
        at(vr::BETA_L, t.add(Var::output("beta_l", Some("rad"), true, "Left tilt command")));
        at(vr::BETA_R, t.add(Var::output("beta_r", Some("rad"), true, "Right tilt command")));
        at(vr::TAU, t.add3("tau", |n, d| Var::output(n, Some("N.m"), true, d), "Requested torque tau_ext"));
        at(vr::F_Z, t.add(Var::output("F_z", Some("N"), true, "Requested vertical body force F_z (eq. 33)")));
        at(vr::E_R, t.add3("e_R", |n, d| Var::output(n, None, true, d), "Attitude error e_R = (R_e - R_e^T)^vee (eq. 22)"));
        at(vr::E_OMEGA, t.add3("e_Omega", |n, d| Var::output(n, Some("rad/s"), true, d), "Angular-velocity error e_Omega (eq. 18)"));
        at(vr::PSI_ERR, t.add(Var::output("Psi", None, true, "Attitude error function Psi = tr(I - R_e) (eq. 21)")));
        at(vr::PHI_D, t.add(Var::output("phi_d", Some("rad"), true, "Desired roll (ZYX)")));
        at(vr::THETA_D, t.add(Var::output("theta_d", Some("rad"), true, "Desired pitch (ZYX)")));
        at(vr::PSI_D, t.add(Var::output("psi_d", Some("rad"), true, "Desired yaw (ZYX)")));
        at(vr::P_L, t.add(Var::output("P_l", Some("W"), true, "Left rotor power")));
        at(vr::P_R, t.add(Var::output("P_r", Some("W"), true, "Right rotor power")));
        at(vr::SATURATED, t.add(Var::bool_output("saturated", true, "The allocator hit a thrust or tilt limit")));
        at(vr::SATURATION_BITS, t.add(Var::int_output("saturation_bits", true, "Which limits: 1 f_l<min, 2 f_l>max, 4 beta_l, 8 f_r<min, 16 f_r>max, 32 beta_r, 64 F_z<=|tau_1|/l_m")));
        at(vr::FAULTS, t.add(Var::int_output("faults", true, "1: altitude law undefined (body z not up), 2: LMI at the Euler singularity, 4: estimator mode, not flying yet (calibrating, or no lidar altitude: motors off), 8: estimator mode, the flight core stopped the motors after flying (a failsafe, or landed)")));
        at(vr::R_HAT, t.add9("R_hat", |n, d| Var::output(n, None, true, d), "Attitude used by the law (estimate in estimator mode)"));
        at(vr::B_HAT, t.add3("b_hat", |n, d| Var::output(n, Some("rad/s"), true, d), "Gyro-bias estimate (estimator mode)"));
        at(vr::Z_HAT, t.add(Var::output("z_hat", Some("m"), true, "Altitude used by the law (estimate in estimator mode)")));
        at(vr::V_Z_HAT, t.add(Var::output("v_z_hat", Some("m/s"), true, "Vertical velocity used by the law (estimate in estimator mode)")));
        at(vr::PREARM, t.add(Var::int_output("prearm", true, "Estimator mode: 0 calibrated (flying), 1 calibrating, 2 refused: moved, 3 refused: gyro bias out of range, 4 refused: accelerometer norm, 5 refused: magnetic field, 6 degenerate vectors, 7 non-finite sample")));
        at(vr::K_X, gains(&mut t, "k_x"));
        at(vr::POS_K_V, gains(&mut t, "k_v"));
        at(vr::K_I, gains(&mut t, "k_i"));
        at(vr::I_MAX, gains(&mut t, "i_max"));
        at(vr::I_ZONE, gains(&mut t, "i_zone"));
        at(vr::TILT_MAX, gains(&mut t, "tilt_max"));
        at(vr::MIN_TTW, gains(&mut t, "min_thrust_to_weight"));
        at(vr::MAX_TTW, gains(&mut t, "max_thrust_to_weight"));
        at(vr::FX_FEEDFORWARD, t.add(Var::bool_param(gain("fx_feedforward"), g.fx_feedforward, "Subtract the reference's body-x force F_x = tau_2 / l_p (eq. 12) from the desired force (references 3, 4)")));
        at(vr::EIGHT_CENTER, t.add3_start("eight_center", [0.0, 0.0, 0.6], Some("m"), "Centre of the built-in figure-eight, 2 m x 1 m, period eight_period with a speed ramp of one period, heading 0 (reference 4)"));
        at(vr::XI, t.add3("xi", |n, d| Var::input(n, 0.0, Some("m"), d), "Position xi (NWU), true state (references 3, 4)"));
        at(vr::VEL, t.add3("v", |n, d| Var::input(n, 0.0, Some("m/s"), d), "Velocity (NWU), true state (references 3, 4)"));
        at(vr::X_D, t.add3("x_d", |n, d| Var::input(n, 0.0, Some("m"), d), "Reference position of the flat output (reference 3); sent at rest (no derivatives), a jump is shaped into a segment smooth to snap (position.shaping)"));
        at(vr::V_D, t.add3("v_d", |n, d| Var::input(n, 0.0, Some("m/s"), d), "Reference velocity (reference 3)"));
        at(vr::A_D, t.add3("a_d", |n, d| Var::input(n, 0.0, Some("m/s2"), d), "Reference acceleration (reference 3)"));
        at(vr::PSI_REF, t.add(Var::input("psi_ref", 0.0, Some("rad"), "Reference heading of the flat output (reference 3; its rates are psi_rate and psi_accel). Not psi_d: that is the desired-yaw output")));
        at(vr::E_X, t.add3("e_x", |n, d| Var::output(n, Some("m"), true, d), "Position error e_x = xi - x_d (references 3, 4; 0 while the position law does not run: other references, on the ground, in the failsafe's descent)"));
        at(vr::E_V, t.add3("e_v", |n, d| Var::output(n, Some("m/s"), true, d), "Velocity error e_v = v - v_d (references 3, 4; 0 while the position law does not run, as e_x)"));
        at(vr::XI_D, t.add3("xi_d", |n, d| Var::output(n, Some("m"), true, d), "Reference position the law used (references 3, 4; 0 while the position law does not run, as e_x)"));
        at(vr::INT_E_X, t.add3("int_e_x", |n, d| Var::output(n, Some("m.s"), true, d), "Position-error integral after this tick's update (references 3, 4)"));
        at(vr::FORCE_LIMIT, t.add(Var::int_output("force_limit", true, "Limits that shaped the desired force (references 3, 4): 1 minimum thrust, 2 tilt, 4 maximum thrust")));
        at(vr::DRAG, gains(&mut t, "drag"));
        at(vr::START_XY, {
                let f = t.add(Var::param("start_x", 0.0, Some("m"), "Estimator mode, references 3 and 4: x where the vehicle stands when the flight core starts its position filter (on the ground, once the estimate is usable), finite within 1e4 m"));
                t.add(Var::param("start_y", 0.0, Some("m"), "As start_x, for y"));
                f
            });
        at(vr::FAILSAFE_TIMEOUT, failsafe(&mut t, "timeout_s"));
        at(vr::DESCENT_RATE, failsafe(&mut t, "descent_rate"));
        at(vr::LANDED_Z, failsafe(&mut t, "landed_z"));
        at(vr::FLOW_RATE, {
                let f = t.add(Var::input("flow_rate[1]", 0.0, Some("rad/s"), "Optical flow about body x (FLU), rad/s, not compensated (estimator mode, references 3, 4)"));
                t.add(Var::input("flow_rate[2]", 0.0, Some("rad/s"), "Optical flow about body y (FLU), rad/s"));
                f
            });
        at(vr::FLOW_QUALITY, t.add(Var::int_input("flow_quality", 0, "Flow quality 0..255: the flight core's gate is INAV's hysteresis, valid from 35 % (90) and invalid again at 10 % (25)")));
        at(vr::FLOW_RANGE, t.add(Var::input("flow_range", -1.0, Some("m"), "Range along the flow module's axis (m); negative means invalid")));
        at(vr::FLOW_VALID, t.add(Var::bool_input("flow_valid", false, "The flow sample has a flow and a valid range")));
        at(vr::FLOW_TIME, t.add(Var::input("flow_time", -1.0, Some("s"), "Time of the flow sample: a sample enters the flight core once, when this advances")));
        at(vr::FAILSAFE, t.add(Var::int_output("failsafe", true, "Position failsafe (references 3, 4): 0 tracking (or on the ground), 1 descending (in estimator mode no accepted flow fix for position.failsafe.timeout_s; in either mode a thrust demand beyond position.gains.max_thrust_to_weight for position.failsafe.shortfall_s), 2 landed, motors off")));
        at(vr::XY_HAT, {
                let f = t.add(Var::output("xy_hat[1]", Some("m"), true, "Position filter: x estimate (estimator mode, references 3, 4; 0 otherwise)"));
                t.add(Var::output("xy_hat[2]", Some("m"), true, "Position filter: y estimate"));
                f
            });
        at(vr::V_XY_HAT, {
                let f = t.add(Var::output("v_xy_hat[1]", Some("m/s"), true, "Position filter: x velocity estimate (estimator mode, references 3, 4; 0 otherwise)"));
                t.add(Var::output("v_xy_hat[2]", Some("m/s"), true, "Position filter: y velocity estimate"));
                f
            });
        at(vr::FLOW_FIX_AGE, t.add(Var::output("flow_fix_age", Some("s"), true, "Seconds since the last accepted flow fix (estimator mode, references 3, 4); -1 before the filter starts")));
        at(vr::SENSOR_TIMES, t.add(Var::bool_param("sensor_times", false, "Estimator mode: take an IMU sample only when imu_time advances and a lidar reading only when lidar_time advances (a time before the start time: none yet), as they arrive from the plant's profile 1 (connect its outputs of those names); off: every communication point carries an IMU sample, and lidar_h >= 0 a lidar reading")));
        at(vr::IMU_TIME, t.add(Var::input("imu_time", -1.0, Some("s"), "Arrival time of the IMU sample in acc, gyro, mag (with sensor_times; connect the plant's output of this name): at most the communication point, before the start time while none has arrived; the first must arrive within 1 s")));
        at(vr::LIDAR_TIME, t.add(Var::input("lidar_time", -1.0, Some("s"), "Arrival time of the lidar reading lidar_h (with sensor_times; connect the plant's output of this name): at most the communication point, before the start time while none has arrived")));
        at(vr::FLIGHT_MODE, t.add(Var::int_output("flight_mode", true, "Estimator mode: the flight core's mode, 0 disarmed (calibrating, or not yet armed), 1 armed (flying), 2 failsafe (motors stopped: a sensor stale, tilt beyond 45 deg, a non-finite estimate), 3 landed (motors stopped)")));
        at(vr::FLOW_RATE_HZ, core(&mut t, "flow_rate_hz", 100.0, "; flow_rate is turned back into the module's raw counts over 1/flow_rate_hz, and arming waits until the flow samples arrive at this rate (within 20 %)"));
        at(vr::FLOW_COUNTS_PER_DEG, core(&mut t, "flow_counts_per_deg", INAV_DEFAULT_OPFLOW_SCALE, ""));
        later(&mut t);
        t.vars
    })
}

/// The variables appended after the first release's (from `eight_period` on, value
/// references 186 and up): the figure's period, the full flat inputs, the hover-thrust
/// estimate, the thrust shortfall, the setpoint shaping and the position error limit.
#[rustfmt::skip]
fn later(t: &mut Table) {
    let at = |want: usize, got: usize| assert_eq!(want, got, "a group out of its value reference");
    let g = PositionGains::DEFAULT;
    at(vr::EIGHT_PERIOD, t.add(Var::param("eight_period", 10.0, Some("s"), "Period of the built-in figure-eight, with a speed ramp of one period (reference 4), finite in [0.5, 1e4] s; its peak acceleration must keep the tilt within position.gains.tilt_max (with the default 25 deg, periods from about 4.9 s)")));
    at(vr::JERK_D, t.add3("jerk_d", |n, d| Var::input(n, 0.0, Some("m/s3"), d), "Reference jerk (reference 3; 0 unless set, and an input keeps the last value set): with snap_d it gives the commanded attitude's rate and acceleration"));
    at(vr::SNAP_D, t.add3("snap_d", |n, d| Var::input(n, 0.0, Some("m/s4"), d), "Reference snap (reference 3; 0 unless set)"));
    at(vr::PSI_RATE, t.add(Var::input("psi_rate", 0.0, Some("rad/s"), "Rate of the reference heading psi_ref (reference 3; 0 unless set)")));
    at(vr::PSI_ACCEL, t.add(Var::input("psi_accel", 0.0, Some("rad/s2"), "Acceleration of the reference heading psi_ref (reference 3; 0 unless set)")));
    at(vr::HOVER_ESTIMATOR, t.add(Var::bool_param(gain("hover_estimator"), g.hover_estimator, "Estimate the hover thrust online from the thrust applied and the vertical acceleration, and scale the desired force by it (references 3, 4); off: the model's mass m is taken as exact and only the integral trims a mass error")));
    at(vr::HOVER_NOISE, gains(t, "hover_noise"));
    at(vr::HOVER_ACC_NOISE, gains(t, "hover_acc_noise"));
    at(vr::SHORTFALL_S, {
            let starts = FailsafeConfig::default().values();
            rows(t, (&FailsafeConfig::FIELDS, &starts), "shortfall_s", ("position.failsafe.", "", " (references 3, 4); motors off below position.failsafe.landed_z"))
        });
    at(vr::HOVER_RATIO, t.add(Var::output("hover_ratio", None, true, "The hover thrust as a ratio of the model's weight m g that the position law used: the online estimate, 1 with position.gains.hover_estimator off, and 1 until the vehicle is 0.15 m up (references 3, 4)")));
    at(vr::SHAPING, t.add(Var::bool_param("position.shaping.enabled", true, "Shape position and heading setpoints that jump (a step of x_d or psi_ref sent at rest, the start from where the vehicle is) into segments smooth to snap within the vehicle's limits (references 3, 4; docs/position-control.md P17); a moving reference (any derivative set) is flown as sent; off: a step is flown as given")));
    at(vr::SHAPING_LIMITS, {
            let starts = ShapingConfig::default().values();
            let first = t.vars.len();
            for f in ShapingConfig::FIELDS.iter() {
                rows(t, (&ShapingConfig::FIELDS, &starts), f.name, ("position.shaping.", "", " (references 3, 4)"));
            }
            first
        });
    at(vr::XY_ERROR_MAX, gains(t, "xy_error_max"));
}

fn identity_start(t: &mut Table, first: usize) -> usize {
    for k in [0, 4, 8] {
        t.vars[first + k].start = Some(1.0);
    }
    first
}
