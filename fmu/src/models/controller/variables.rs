//! The controller FMU's variable table: every parameter, input and output with its start
//! value, unit and description, and the value references of the groups (`Layout`).

use crate::model::{Table, Var};
use crate::vars::{add_vehicle, schema_param, VehicleVars};
use controller::estimation::calibration::CalibrationConfig;
use controller::estimation::filter::EstimatorConfig;
use controller::field::{self, Field};
use controller::flight::flow::INAV_DEFAULT_OPFLOW_SCALE;
use controller::flight::CoreConfig;
use controller::params::Params;
use controller::position::{FailsafeConfig, PositionGains};
use std::sync::OnceLock;

/// Value references of the variable groups.
#[derive(Debug)]
pub(super) struct Layout {
    // parameters
    pub(super) vehicle: VehicleVars,
    pub(super) k_r: usize,
    pub(super) k_omega: usize,
    pub(super) k_z: usize,
    pub(super) k_v: usize,
    pub(super) k_p: usize,
    pub(super) k_b: usize,
    pub(super) f_min: usize,
    pub(super) f_max: usize,
    pub(super) beta_max: usize,
    pub(super) c_t: usize,
    pub(super) c_d: usize,
    pub(super) control_rate: usize,
    pub(super) min_cos_tilt: usize,
    pub(super) lowpass: usize,
    pub(super) vertical_omega: usize,
    pub(super) ground_time: usize,
    pub(super) law: usize,
    pub(super) reference: usize,
    pub(super) use_estimator: usize,
    pub(super) phase_continuous: usize,
    // inputs
    pub(super) r: usize,
    pub(super) omega: usize,
    pub(super) z: usize,
    pub(super) v_z: usize,
    pub(super) r_d: usize,
    pub(super) omega_d: usize,
    pub(super) omega_d_dot: usize,
    pub(super) z_d: usize,
    pub(super) v_zd: usize,
    pub(super) a_zd: usize,
    pub(super) acc: usize,
    pub(super) gyro: usize,
    pub(super) mag: usize,
    pub(super) lidar_h: usize,
    // outputs
    pub(super) f_l: usize,
    pub(super) f_r: usize,
    pub(super) beta_l: usize,
    pub(super) beta_r: usize,
    pub(super) tau: usize,
    pub(super) f_z: usize,
    pub(super) e_r: usize,
    pub(super) e_omega: usize,
    pub(super) psi_err: usize,
    pub(super) phi_d: usize,
    pub(super) theta_d: usize,
    pub(super) psi_d: usize,
    pub(super) p_l: usize,
    pub(super) p_r: usize,
    pub(super) saturated: usize,
    pub(super) saturation_bits: usize,
    pub(super) faults: usize,
    pub(super) r_hat: usize,
    pub(super) b_hat: usize,
    pub(super) z_hat: usize,
    pub(super) v_z_hat: usize,
    pub(super) prearm: usize,
    // position control (appended, so that the value references above stay as they were)
    pub(super) k_x: usize,
    pub(super) pos_k_v: usize,
    pub(super) k_i: usize,
    pub(super) i_max: usize,
    pub(super) i_zone: usize,
    pub(super) tilt_max: usize,
    pub(super) min_ttw: usize,
    pub(super) max_ttw: usize,
    pub(super) fx_feedforward: usize,
    pub(super) eight_center: usize,
    pub(super) xi: usize,
    pub(super) vel: usize,
    pub(super) x_d: usize,
    pub(super) v_d: usize,
    pub(super) a_d: usize,
    pub(super) psi_ref: usize,
    pub(super) e_x: usize,
    pub(super) e_v: usize,
    pub(super) xi_d: usize,
    pub(super) int_e_x: usize,
    pub(super) force_limit: usize,
    // position control in estimator mode, and the drag feed-forward (appended)
    pub(super) drag: usize,
    pub(super) start_xy: usize,
    pub(super) failsafe_timeout: usize,
    pub(super) descent_rate: usize,
    pub(super) landed_z: usize,
    pub(super) flow_rate: usize,
    pub(super) flow_quality: usize,
    pub(super) flow_range: usize,
    pub(super) flow_valid: usize,
    pub(super) flow_time: usize,
    pub(super) failsafe: usize,
    pub(super) xy_hat: usize,
    pub(super) v_xy_hat: usize,
    pub(super) flow_fix_age: usize,
    // the realistic loop's sensor arrivals and reference clock (appended)
    pub(super) sensor_times: usize,
    pub(super) imu_time: usize,
    pub(super) lidar_time: usize,
    // the flight core's mode and the flow module's settings (appended)
    pub(super) flight_mode: usize,
    pub(super) flow_rate_hz: usize,
    pub(super) flow_counts_per_deg: usize,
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

pub(super) fn table() -> &'static (Vec<Var>, Layout) {
    static T: OnceLock<(Vec<Var>, Layout)> = OnceLock::new();
    T.get_or_init(|| {
        let g = PositionGains::DEFAULT;
        let mut t = Table::default();
        let l = Layout {
            vehicle: add_vehicle(&mut t),
            k_r: vehicle(&mut t, "k_R"),
            k_omega: vehicle(&mut t, "k_Omega"),
            k_z: vehicle(&mut t, "k_z"),
            k_v: vehicle(&mut t, "k_v"),
            k_p: estimator(&mut t, "k_p", ""),
            k_b: estimator(&mut t, "k_b", ""),
            f_min: vehicle(&mut t, "f_min"),
            f_max: vehicle(&mut t, "f_max"),
            beta_max: vehicle(&mut t, "beta_max"),
            c_t: vehicle(&mut t, "c_t"),
            c_d: vehicle(&mut t, "c_d"),
            control_rate: vehicle(&mut t, "control_rate_hz"),
            min_cos_tilt: vehicle(&mut t, "min_cos_tilt"),
            lowpass: {
                let first = estimator(&mut t, "acc_cutoff_hz", "; 0: none");
                estimator(&mut t, "gyro_cutoff_hz", "; 0: none");
                estimator(&mut t, "mag_cutoff_hz", "; 0: none");
                first
            },
            vertical_omega: estimator(&mut t, "vertical_omega", ""),
            ground_time: {
                let c = CalibrationConfig::default();
                let f = field::row(&CalibrationConfig::FIELDS, "calibration.duration_s");
                let mut v = schema_param(f.name, f, c.duration_s, "Estimator: pre-arm calibration at rest (gyro bias averaged, R_hat by TRIAD; motors off until accepted): ", "; 0: off (filter from the first TRIAD, zero bias)");
                v.bounds = Some((0.0, f.hi));
                t.add(v)
            },
            law: t.add(Var::int_param("controller", 0, "Attitude law: 0 geometric (eq. 27), 1 LMI baseline (eq. 42)")),
            reference: t.add(Var::int_param("reference", 0, "Reference: 0 external inputs, 1 paper trajectory (eq. 36) at altitude z_d, 2 hover at z_d, 3 position control on the flat reference x_d, v_d, a_d, psi_ref (inputs), 4 position control on the built-in figure-eight about eight_center")),
            use_estimator: t.add(Var::bool_param("use_estimator", false, "Estimate R, Omega, z, v_z from acc, gyro, mag, lidar_h instead of using R, Omega, z, v_z")),
            phase_continuous: t.add(Var::bool_param("phase_continuous", false, "Reference 1: sin(omega (t - t_segment)) instead of the paper's absolute-time form")),
            r: {
                let f = t.add9("R", |n, d| Var::input(n, 0.0, None, d), "Attitude R (body to inertial), input");
                identity_start(&mut t, f)
            },
            omega: t.add3("Omega", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Body angular velocity"),
            z: t.add(Var::input("z", 0.0, Some("m"), "Altitude (NWU, up)")),
            v_z: t.add(Var::input("v_z", 0.0, Some("m/s"), "Vertical velocity")),
            r_d: {
                let f = t.add9("R_d", |n, d| Var::input(n, 0.0, None, d), "Desired attitude R_d (reference 0)");
                identity_start(&mut t, f)
            },
            omega_d: t.add3("Omega_d", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Desired body angular velocity (reference 0)"),
            omega_d_dot: t.add3("Omega_d_dot", |n, d| Var::input(n, 0.0, Some("rad/s2"), d), "Desired angular acceleration (reference 0)"),
            z_d: t.add(Var::input("z_d", 0.6, Some("m"), "Desired altitude (references 0, 1, 2)")),
            v_zd: t.add(Var::input("v_zd", 0.0, Some("m/s"), "Desired vertical velocity (reference 0)")),
            a_zd: t.add(Var::input("a_zd", 0.0, Some("m/s2"), "Desired vertical acceleration (reference 0)")),
            acc: t.add3("acc", |n, d| Var::input(n, 0.0, Some("m/s2"), d), "Accelerometer specific force, body axes (estimator mode)"),
            gyro: t.add3("gyro", |n, d| Var::input(n, 0.0, Some("rad/s"), d), "Gyroscope rate, body axes (estimator mode)"),
            mag: t.add3("mag", |n, d| Var::input(n, 0.0, None, d), "Magnetometer field in gauss, body axes (estimator mode)"),
            lidar_h: t.add(Var::input("lidar_h", 0.0, Some("m"), "Lidar range along body -z; negative means invalid (estimator mode)")),
            f_l: t.add(Var::output("f_l", Some("N"), true, "Left rotor thrust command")),
            f_r: t.add(Var::output("f_r", Some("N"), true, "Right rotor thrust command")),
            beta_l: t.add(Var::output("beta_l", Some("rad"), true, "Left tilt command")),
            beta_r: t.add(Var::output("beta_r", Some("rad"), true, "Right tilt command")),
            tau: t.add3("tau", |n, d| Var::output(n, Some("N.m"), true, d), "Requested torque tau_ext"),
            f_z: t.add(Var::output("F_z", Some("N"), true, "Requested vertical body force F_z (eq. 33)")),
            e_r: t.add3("e_R", |n, d| Var::output(n, None, true, d), "Attitude error e_R = (R_e - R_e^T)^vee (eq. 22)"),
            e_omega: t.add3("e_Omega", |n, d| Var::output(n, Some("rad/s"), true, d), "Angular-velocity error e_Omega (eq. 18)"),
            psi_err: t.add(Var::output("Psi", None, true, "Attitude error function Psi = tr(I - R_e) (eq. 21)")),
            phi_d: t.add(Var::output("phi_d", Some("rad"), true, "Desired roll (ZYX)")),
            theta_d: t.add(Var::output("theta_d", Some("rad"), true, "Desired pitch (ZYX)")),
            psi_d: t.add(Var::output("psi_d", Some("rad"), true, "Desired yaw (ZYX)")),
            p_l: t.add(Var::output("P_l", Some("W"), true, "Left rotor power")),
            p_r: t.add(Var::output("P_r", Some("W"), true, "Right rotor power")),
            saturated: t.add(Var::bool_output("saturated", true, "The allocator hit a thrust or tilt limit")),
            saturation_bits: t.add(Var::int_output("saturation_bits", true, "Which limits: 1 f_l<min, 2 f_l>max, 4 beta_l, 8 f_r<min, 16 f_r>max, 32 beta_r, 64 F_z<=|tau_1|/l_m")),
            faults: t.add(Var::int_output("faults", true, "1: altitude law undefined (body z not up), 2: LMI at the Euler singularity, 4: estimator mode, not flying yet (calibrating, or no lidar altitude: motors off), 8: estimator mode, the flight core stopped the motors after flying (a failsafe, or landed)")),
            r_hat: t.add9("R_hat", |n, d| Var::output(n, None, true, d), "Attitude used by the law (estimate in estimator mode)"),
            b_hat: t.add3("b_hat", |n, d| Var::output(n, Some("rad/s"), true, d), "Gyro-bias estimate (estimator mode)"),
            z_hat: t.add(Var::output("z_hat", Some("m"), true, "Altitude used by the law (estimate in estimator mode)")),
            v_z_hat: t.add(Var::output("v_z_hat", Some("m/s"), true, "Vertical velocity used by the law (estimate in estimator mode)")),
            prearm: t.add(Var::int_output("prearm", true, "Estimator mode: 0 calibrated (flying), 1 calibrating, 2 refused: moved, 3 refused: gyro bias out of range, 4 refused: accelerometer norm, 5 refused: magnetic field, 6 degenerate vectors, 7 non-finite sample")),
            k_x: gains(&mut t, "k_x"),
            pos_k_v: gains(&mut t, "k_v"),
            k_i: gains(&mut t, "k_i"),
            i_max: gains(&mut t, "i_max"),
            i_zone: gains(&mut t, "i_zone"),
            tilt_max: gains(&mut t, "tilt_max"),
            min_ttw: gains(&mut t, "min_thrust_to_weight"),
            max_ttw: gains(&mut t, "max_thrust_to_weight"),
            fx_feedforward: t.add(Var::bool_param(gain("fx_feedforward"), g.fx_feedforward, "Subtract the reference's body-x force F_x = tau_2 / l_p (eq. 12) from the desired force (references 3, 4)")),
            eight_center: t.add3_start("eight_center", [0.0, 0.0, 0.6], Some("m"), "Centre of the built-in figure-eight, 2 m x 1 m, period 10 s, 10 s speed ramp, heading 0 (reference 4)"),
            xi: t.add3("xi", |n, d| Var::input(n, 0.0, Some("m"), d), "Position xi (NWU), true state (references 3, 4)"),
            vel: t.add3("v", |n, d| Var::input(n, 0.0, Some("m/s"), d), "Velocity (NWU), true state (references 3, 4)"),
            x_d: t.add3("x_d", |n, d| Var::input(n, 0.0, Some("m"), d), "Reference position of the flat output (reference 3)"),
            v_d: t.add3("v_d", |n, d| Var::input(n, 0.0, Some("m/s"), d), "Reference velocity (reference 3)"),
            a_d: t.add3("a_d", |n, d| Var::input(n, 0.0, Some("m/s2"), d), "Reference acceleration (reference 3; jerk and snap are taken as zero)"),
            psi_ref: t.add(Var::input("psi_ref", 0.0, Some("rad"), "Reference heading of the flat output (reference 3; its rates are taken as zero). Not psi_d: that is the desired-yaw output")),
            e_x: t.add3("e_x", |n, d| Var::output(n, Some("m"), true, d), "Position error e_x = xi - x_d (references 3, 4; 0 otherwise)"),
            e_v: t.add3("e_v", |n, d| Var::output(n, Some("m/s"), true, d), "Velocity error e_v = v - v_d (references 3, 4; 0 otherwise)"),
            xi_d: t.add3("xi_d", |n, d| Var::output(n, Some("m"), true, d), "Reference position the law used (references 3, 4; 0 otherwise)"),
            int_e_x: t.add3("int_e_x", |n, d| Var::output(n, Some("m.s"), true, d), "Position-error integral after this tick's update (references 3, 4)"),
            force_limit: t.add(Var::int_output("force_limit", true, "Limits that shaped the desired force (references 3, 4): 1 minimum thrust, 2 tilt, 4 maximum thrust")),
            drag: gains(&mut t, "drag"),
            start_xy: {
                let f = t.add(Var::param("start_x", 0.0, Some("m"), "Estimator mode, references 3 and 4: x where the vehicle stands when the flight core starts its position filter (on the ground, once the estimate is usable), finite within 1e4 m"));
                t.add(Var::param("start_y", 0.0, Some("m"), "As start_x, for y"));
                f
            },
            failsafe_timeout: failsafe(&mut t, "timeout_s"),
            descent_rate: failsafe(&mut t, "descent_rate"),
            landed_z: failsafe(&mut t, "landed_z"),
            flow_rate: {
                let f = t.add(Var::input("flow_rate[1]", 0.0, Some("rad/s"), "Optical flow about body x (FLU), rad/s, not compensated (estimator mode, references 3, 4)"));
                t.add(Var::input("flow_rate[2]", 0.0, Some("rad/s"), "Optical flow about body y (FLU), rad/s"));
                f
            },
            flow_quality: t.add(Var::int_input("flow_quality", 0, "Flow quality 0..255: the flight core's gate is INAV's hysteresis, valid from 35 % (90) and invalid again at 10 % (25)")),
            flow_range: t.add(Var::input("flow_range", -1.0, Some("m"), "Range along the flow module's axis (m); negative means invalid")),
            flow_valid: t.add(Var::bool_input("flow_valid", false, "The flow sample has a flow and a valid range")),
            flow_time: t.add(Var::input("flow_time", -1.0, Some("s"), "Time of the flow sample: a sample enters the flight core once, when this advances")),
            failsafe: t.add(Var::int_output("failsafe", true, "Position-source failsafe (estimator mode, references 3, 4): 0 tracking (or on the ground), 1 descending (no accepted flow fix for position.failsafe.timeout_s), 2 landed, motors off")),
            xy_hat: {
                let f = t.add(Var::output("xy_hat[1]", Some("m"), true, "Position filter: x estimate (estimator mode, references 3, 4; 0 otherwise)"));
                t.add(Var::output("xy_hat[2]", Some("m"), true, "Position filter: y estimate"));
                f
            },
            v_xy_hat: {
                let f = t.add(Var::output("v_xy_hat[1]", Some("m/s"), true, "Position filter: x velocity estimate (estimator mode, references 3, 4; 0 otherwise)"));
                t.add(Var::output("v_xy_hat[2]", Some("m/s"), true, "Position filter: y velocity estimate"));
                f
            },
            flow_fix_age: t.add(Var::output("flow_fix_age", Some("s"), true, "Seconds since the last accepted flow fix (estimator mode, references 3, 4); -1 before the filter starts")),
            sensor_times: t.add(Var::bool_param("sensor_times", false, "Estimator mode: take an IMU sample only when imu_time advances and a lidar reading only when lidar_time advances (a time before the start time: none yet), as they arrive from the plant's profile 1 (connect its outputs of those names); off: every communication point carries an IMU sample, and lidar_h >= 0 a lidar reading")),
            imu_time: t.add(Var::input("imu_time", -1.0, Some("s"), "Arrival time of the IMU sample in acc, gyro, mag (with sensor_times; connect the plant's output of this name): at most the communication point, before the start time while none has arrived; the first must arrive within 1 s")),
            lidar_time: t.add(Var::input("lidar_time", -1.0, Some("s"), "Arrival time of the lidar reading lidar_h (with sensor_times; connect the plant's output of this name): at most the communication point, before the start time while none has arrived")),
            flight_mode: t.add(Var::int_output("flight_mode", true, "Estimator mode: the flight core's mode, 0 disarmed (calibrating, or not yet armed), 1 armed (flying), 2 failsafe (motors stopped: a sensor stale, tilt beyond 45 deg, a non-finite estimate), 3 landed (motors stopped)")),
            flow_rate_hz: core(&mut t, "flow_rate_hz", 100.0, "; flow_rate is turned back into the module's raw counts over 1/flow_rate_hz, and arming waits until the flow samples arrive at this rate (within 20 %)"),
            flow_counts_per_deg: core(&mut t, "flow_counts_per_deg", INAV_DEFAULT_OPFLOW_SCALE, ""),
        };
        (t.vars, l)
    })
}

fn identity_start(t: &mut Table, first: usize) -> usize {
    for k in [0, 4, 8] {
        t.vars[first + k].start = Some(1.0);
    }
    first
}

pub(super) fn lay() -> &'static Layout {
    &table().1
}
