//! The controller FMU's variable table: every parameter, input and output with its start
//! value, unit and description, and the value references of the groups (`Layout`).

use crate::model::{Table, Var};
use crate::vars::{add_vehicle, VehicleVars};
use controller::estimation::filter::FilterGains;
use controller::flight::flow::INAV_DEFAULT_OPFLOW_SCALE;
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

pub(super) fn table() -> &'static (Vec<Var>, Layout) {
    static T: OnceLock<(Vec<Var>, Layout)> = OnceLock::new();
    T.get_or_init(|| {
        let p = Params::PAPER;
        let g = PositionGains::DEFAULT;
        let mut t = Table::default();
        let l = Layout {
            vehicle: add_vehicle(&mut t),
            k_r: t.add3_start("k_R", p.k_r, None, "Attitude gain k_R (paper: diag(6, 7, 6))"),
            k_omega: t.add3_start("k_Omega", p.k_omega, None, "Angular-rate gain k_Omega (paper: diag(2.5, 2, 2.5))"),
            k_z: t.add(Var::param("k_z", p.k_z, Some("1/s2"), "Altitude gain k_z (paper: 2.5)")),
            k_v: t.add(Var::param("k_v", p.k_v, None, "Vertical-velocity gain k_v (paper: 1.9)")),
            k_p: t.add(Var::param("k_p", FilterGains::default().k_p, Some("rad/s"), "Complementary-filter attitude gain k_p in (0, 1000] (paper: 1.6 pi)")),
            k_b: t.add(Var::param("k_b", FilterGains::default().k_b, None, "Complementary-filter bias gain k_b in [0, 100] (paper: 0.05)")),
            f_min: t.add(Var::param("f_min", p.f_min, Some("N"), "Minimum thrust per rotor")),
            f_max: t.add(Var::param("f_max", p.f_max, Some("N"), "Maximum thrust per rotor (paper: 3.5 kgf = 34.3 N)")),
            beta_max: t.add(Var::param("beta_max", p.beta_max, Some("rad"), "Tilt limit |beta| <= beta_max (default 80 deg)")),
            c_t: t.add(Var::param("c_t", p.c_t, None, "Thrust coefficient c_t in N/rpm^2 (paper: 1.39e-6)")),
            c_d: t.add(Var::param("c_d", p.c_d, None, "Drag coefficient c_d in N m/rpm^2 (paper: 6.567e-8)")),
            control_rate: t.add(Var::param("control_rate", p.control_rate_hz, None, "Control-loop rate in Hz (paper: 50)")),
            min_cos_tilt: t.add(Var::param("min_cos_tilt", p.min_cos_tilt, None, "Below this e3^T R e3 the altitude law (33) is undefined and F_z = 0")),
            lowpass: {
                let first = t.add(Var::param("lowpass_acc", 10.0, None, "Estimator: accelerometer low-pass cut-off in Hz (0 = off)"));
                t.add(Var::param("lowpass_gyro", 40.0, None, "Estimator: gyroscope low-pass cut-off in Hz (0 = off)"));
                t.add(Var::param("lowpass_mag", 10.0, None, "Estimator: magnetometer low-pass cut-off in Hz (0 = off)"));
                first
            },
            vertical_omega: t.add(Var::param("vertical_omega", 4.0, Some("rad/s"), "Estimator: vertical filter crossover in (0, 50] rad/s")),
            ground_time: t.add(Var::param("ground_time", 2.0, Some("s"), "Estimator: pre-arm calibration at rest, in [0.2, 60] s (gyro bias averaged, R_hat by TRIAD; motors off until accepted); 0 = off (filter from the first TRIAD, zero bias)")),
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
            k_x: t.add3_start(&gain("k_x"), g.k_x, Some("1/s2"), "Position gain k_x per world axis, in [1e-3, 100] (references 3, 4)"),
            pos_k_v: t.add3_start(&gain("k_v"), g.k_v, Some("1/s"), "Velocity gain k_v of the position law per world axis (the altitude law's is k_v), in [1e-3, 100] (references 3, 4)"),
            k_i: t.add3_start(&gain("k_i"), g.k_i, Some("1/s3"), "Position integral gain k_i per world axis, in [0, 100]; 0 = no integral (references 3, 4)"),
            i_max: t.add(Var::param(gain("i_max"), g.i_max, Some("m/s2"), "Anti-windup clamp |k_i int e_x| <= i_max per axis, in [0, 5] (references 3, 4)")),
            i_zone: t.add(Var::param(gain("i_zone"), g.i_zone, Some("m/s"), "The integral grows only on an axis whose velocity error is within this band, in [0, 100] (references 3, 4)")),
            tilt_max: t.add(Var::param(gain("tilt_max"), g.tilt_max, Some("rad"), "Largest tilt of the desired thrust axis, in [1, 60] deg (references 3, 4)")),
            min_ttw: t.add(Var::param(gain("min_thrust_to_weight"), g.min_thrust_to_weight, None, "Smallest vertical force / (m g), in [0, 0.95] and at least 2 f_min / (m g) (references 3, 4)")),
            max_ttw: t.add(Var::param(gain("max_thrust_to_weight"), g.max_thrust_to_weight, None, "Largest total thrust / (m g): at least 1/cos(position.gains.tilt_max) and 1.05, at most 0.95 * 2 f_max / (m g) (references 3, 4)")),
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
            drag: t.add3_start(&gain("drag"), g.drag, Some("1/s"), "Rotor-drag feed-forward D = diag(drag) of the force -m R D R^T v on the reference velocity (P10b), in [0, 5] each; 0 = none (references 3, 4; the realistic profile's nominal drag is 0.5, 0.5, 0)"),
            start_xy: {
                let f = t.add(Var::param("start_x", 0.0, Some("m"), "Estimator mode, references 3 and 4: x where the vehicle stands when the flight core starts its position filter (on the ground, once the estimate is usable), finite within 1e4 m"));
                t.add(Var::param("start_y", 0.0, Some("m"), "As start_x, for y"));
                f
            },
            failsafe_timeout: t.add(Var::param("failsafe_timeout", FailsafeConfig::default().timeout_s, Some("s"), "Estimator mode, references 3 and 4: a flow source without an accepted fix for longer than this (counted from take-off) is lost and the failsafe lands, in [0.02, 10] s")),
            descent_rate: t.add(Var::param("descent_rate", FailsafeConfig::default().descent_rate, Some("m/s"), "Failsafe descent rate, in [0.05, 2] m/s")),
            landed_z: t.add(Var::param("landed_z", FailsafeConfig::default().landed_z, Some("m"), "Failsafe: below this altitude estimate the vehicle has landed (motors off), in [0, 0.1] m (a cut from higher is a drop)")),
            flow_rate: {
                let f = t.add(Var::input("flow_rate[1]", 0.0, Some("rad/s"), "Optical flow about body x (FLU), rad/s, not compensated (estimator mode, references 3, 4)"));
                t.add(Var::input("flow_rate[2]", 0.0, Some("rad/s"), "Optical flow about body y (FLU), rad/s"));
                f
            },
            flow_quality: t.add(Var::int_input("flow_quality", 0, "Flow quality 0..255: the flight core's gate is INAV's hysteresis, valid from 35 % (90) and invalid again at 10 % (25)")),
            flow_range: t.add(Var::input("flow_range", -1.0, Some("m"), "Range along the flow module's axis (m); negative means invalid")),
            flow_valid: t.add(Var::bool_input("flow_valid", false, "The flow sample has a flow and a valid range")),
            flow_time: t.add(Var::input("flow_time", -1.0, Some("s"), "Time of the flow sample: a sample enters the flight core once, when this advances")),
            failsafe: t.add(Var::int_output("failsafe", true, "Position-source failsafe (estimator mode, references 3, 4): 0 tracking (or on the ground), 1 descending (no accepted flow fix for failsafe_timeout), 2 landed, motors off")),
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
            flow_rate_hz: t.add(Var::param("flow_rate_hz", 100.0, Some("Hz"), "Estimator mode, references 3 and 4: the flow module's output rate, in [1, 400] Hz; flow_rate is turned back into the module's raw counts over 1/flow_rate_hz, and arming waits until the flow samples arrive at this rate (within 20 %)")),
            flow_counts_per_deg: t.add(Var::param("flow_counts_per_deg", INAV_DEFAULT_OPFLOW_SCALE, None, "Estimator mode, references 3 and 4: the flow module's raw counts per degree of flow (INAV's opflow_scale), in [0.1, 1000]")),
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
