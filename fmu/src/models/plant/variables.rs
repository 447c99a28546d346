//! The plant FMU's variable table: every parameter, input and output with its start value,
//! unit and description, and the value references of the groups (`vr`).

use crate::model::{Table, Var};
use crate::vars::{add_vehicle, schema_param};
use std::sync::OnceLock;
use vehicle::profile::Realistic;
use vehicle::sensors::MagneticModel;

/// The value references: the first of each group of variables, in table order (a group
/// of a vector or matrix is consecutive). `table` checks that each group lands here.
pub(crate) mod vr {
    pub(crate) use crate::vars::vehicle_vr::*;
    pub(crate) const XI0: usize = 7; // `xi0[1]` .. `xi0[3]`
    pub(crate) const V0: usize = 10; // `v0[1]` .. `v0[3]`
    pub(crate) const EULER0: usize = 13; // `phi0` .. `psi0`
    pub(crate) const OMEGA0: usize = 16; // `Omega0[1]` .. `Omega0[3]`
    pub(crate) const H_MAX: usize = 19; // `h_max`
    pub(crate) const SERVO_TAU: usize = 20; // `servo_tau`
    pub(crate) const SERVO_RATE_MAX: usize = 21; // `servo_rate_max`
    pub(crate) const MOTOR_TAU: usize = 22; // `motor_tau`
    pub(crate) const ACC_SIGMA: usize = 23; // `acc_sigma`
    pub(crate) const GYRO_SIGMA: usize = 24; // `gyro_sigma`
    pub(crate) const MAG_SIGMA: usize = 25; // `mag_sigma`
    pub(crate) const GYRO_BIAS: usize = 26; // `gyro_bias[1]` .. `gyro_bias[3]`
    pub(crate) const GYRO_BIAS_WALK: usize = 29; // `gyro_bias_walk`
    pub(crate) const FIELD: usize = 30; // `field[1]` .. `field[3]`
    pub(crate) const HARD_IRON: usize = 33; // `hard_iron[1]` .. `hard_iron[3]`
    pub(crate) const LEVER_ARM: usize = 36; // `lever_arm[1]` .. `lever_arm[3]`
    pub(crate) const LIDAR_SIGMA: usize = 39; // `lidar_sigma`
    pub(crate) const SEED: usize = 40; // `seed`
    pub(crate) const GROUND: usize = 41; // `ground`
    pub(crate) const DRAG: usize = 42; // `drag[1]` .. `drag[3]`
    pub(crate) const IMU_LATENCY: usize = 45; // `imu_latency`
    pub(crate) const LIDAR_LATENCY: usize = 46; // `lidar_latency`
    pub(crate) const PROFILE: usize = 47; // `profile`
    pub(crate) const F_L: usize = 48; // `f_l` .. `beta_r`
    pub(crate) const XI: usize = 52; // `xi[1]` .. `xi[3]`
    pub(crate) const V: usize = 55; // `v[1]` .. `v[3]`
    pub(crate) const Z: usize = 58; // `z`
    pub(crate) const V_Z: usize = 59; // `v_z`
    pub(crate) const R: usize = 60; // `R[1,1]` .. `R[3,3]`
    pub(crate) const OMEGA: usize = 69; // `Omega[1]` .. `Omega[3]`
    pub(crate) const EULER: usize = 72; // `phi` .. `psi`
    pub(crate) const ACC: usize = 75; // `acc[1]` .. `acc[3]`
    pub(crate) const GYRO: usize = 78; // `gyro[1]` .. `gyro[3]`
    pub(crate) const MAG: usize = 81; // `mag[1]` .. `mag[3]`
    pub(crate) const LIDAR_H: usize = 84; // `lidar_h`
    pub(crate) const FLOW_RATE: usize = 85; // `flow_rate[1]` .. `flow_rate[2]`
    pub(crate) const FLOW_QUALITY: usize = 87; // `flow_quality`
    pub(crate) const FLOW_RANGE: usize = 88; // `flow_range`
    pub(crate) const FLOW_VALID: usize = 89; // `flow_valid`
    pub(crate) const FLOW_TIME: usize = 90; // `flow_time`
    pub(crate) const REALISTIC: usize = 91; // `realistic.gyro_turn_on_dps` .. `realistic.servo_bus_delay_s`
    pub(crate) const SEED_HI: usize = 109; // `seed_hi`
    pub(crate) const IMU_TIME: usize = 110; // `imu_time`
    pub(crate) const IMU_COUNT: usize = 111; // `imu_count`
    pub(crate) const LIDAR_TIME: usize = 112; // `lidar_time`
    pub(crate) const F_EXT: usize = 113; // `f_ext[1]` .. `f_ext[3]`
    pub(crate) const TAU_EXT: usize = 116; // `tau_ext[1]` .. `tau_ext[3]`
}

/// The largest external force component a master may apply (N): 10 times the paper
/// vehicle's weight.
pub(crate) const F_EXT_MAX: f64 = 100.0;
/// The largest external torque component a master may apply (N m).
pub(crate) const TAU_EXT_MAX: f64 = 10.0;

/// The profile the `realistic.*` parameters set, checked (the error names the parameter).
pub(super) fn realistic_from(v: &[f64]) -> Result<Realistic, String> {
    let at = vr::REALISTIC;
    let x: [f64; 18] = v[at..at + 18].try_into().expect("18 parameters");
    let r = Realistic::from_values(x);
    r.validate().map_err(|e| {
        format!(
            "parameter `realistic.{}` = {} {}",
            e.field, e.value, e.range
        )
    })?;
    Ok(r)
}

/// The plant FMU's variables, in value-reference order (built once).
pub(super) fn table() -> &'static Vec<Var> {
    static T: OnceLock<Vec<Var>> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = Table::default();
        at(vr::M, add_vehicle(&mut t));
        add_initial_state(&mut t);
        add_sensors(&mut t);
        add_commands_and_outputs(&mut t);
        add_profile_and_arrivals(&mut t);
        add_disturbance(&mut t);
        t.vars
    })
}

/// Checks that a group lands at its value reference.
fn at(want: usize, got: usize) {
    assert_eq!(want, got, "a group out of its value reference");
}

/// The initial state, the integrator and the actuator models of profile 0.
fn add_initial_state(t: &mut Table) {
    let zero3 = |u: Option<&'static str>| move |n: String, d: String| Var::param(n, 0.0, u, d);
    at(
        vr::XI0,
        t.add3("xi0", zero3(Some("m")), "Initial position, NWU"),
    );
    at(
        vr::V0,
        t.add3("v0", zero3(Some("m/s")), "Initial velocity, NWU"),
    );
    at(vr::EULER0, {
        let f = t.add(Var::param("phi0", 0.0, Some("rad"), "Initial roll (ZYX)"));
        t.add(Var::param(
            "theta0",
            0.0,
            Some("rad"),
            "Initial pitch (ZYX)",
        ));
        t.add(Var::param("psi0", 0.0, Some("rad"), "Initial yaw (ZYX)"));
        f
    });
    at(
        vr::OMEGA0,
        t.add3(
            "Omega0",
            zero3(Some("rad/s")),
            "Initial body angular velocity",
        ),
    );
    at(
        vr::H_MAX,
        t.add(Var::param(
            "h_max",
            1e-3,
            Some("s"),
            "Largest internal RKMK4 step",
        )),
    );
    at(
        vr::SERVO_TAU,
        t.add(Var::param(
            "servo_tau",
            0.0,
            Some("s"),
            "Servo first-order lag (0 = none)",
        )),
    );
    at(
        vr::SERVO_RATE_MAX,
        t.add(Var::param(
            "servo_rate_max",
            0.0,
            Some("rad/s"),
            "Servo slew-rate limit (0 = none; AX-12A about 6.2)",
        )),
    );
    at(
        vr::MOTOR_TAU,
        t.add(Var::param(
            "motor_tau",
            0.0,
            Some("s"),
            "Motor thrust first-order lag (0 = none)",
        )),
    );
}

/// The sensor models of profile 0, the seed, the ground, the drag, the latencies and the
/// profile.
fn add_sensors(t: &mut Table) {
    let zero3 = |u: Option<&'static str>| move |n: String, d: String| Var::param(n, 0.0, u, d);
    at(
        vr::ACC_SIGMA,
        t.add(Var::param(
            "acc_sigma",
            0.0,
            Some("m/s2"),
            "Accelerometer white noise per sample (0 = ideal)",
        )),
    );
    at(
        vr::GYRO_SIGMA,
        t.add(Var::param(
            "gyro_sigma",
            0.0,
            Some("rad/s"),
            "Gyroscope white noise per sample (0 = ideal)",
        )),
    );
    at(
        vr::MAG_SIGMA,
        t.add(Var::param(
            "mag_sigma",
            0.0,
            None,
            "Magnetometer white noise per sample, gauss (0 = ideal)",
        )),
    );
    at(
        vr::GYRO_BIAS,
        t.add3("gyro_bias", zero3(Some("rad/s")), "Initial gyro bias"),
    );
    at(
        vr::GYRO_BIAS_WALK,
        t.add(Var::param(
            "gyro_bias_walk",
            0.0,
            None,
            "Gyro bias random walk, rad/s per sqrt(s) (0 = constant)",
        )),
    );
    at(
        vr::FIELD,
        t.add3_start(
            "field",
            MagneticModel::default().field_nwu,
            None,
            "Local magnetic field, NWU, gauss",
        ),
    );
    at(
        vr::HARD_IRON,
        t.add3(
            "hard_iron",
            zero3(None),
            "Magnetometer hard-iron offset, gauss",
        ),
    );
    at(
        vr::LEVER_ARM,
        t.add3(
            "lever_arm",
            zero3(Some("m")),
            "IMU position from the centre of mass, body frame",
        ),
    );
    at(
        vr::LIDAR_SIGMA,
        t.add(Var::param(
            "lidar_sigma",
            0.0,
            Some("m"),
            "Lidar range white noise (0 = ideal)",
        )),
    );
    at(vr::SEED, t.add(Var::int_param("seed", 1, "Low 32 bits of the 64-bit seed of the sensor noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)")));
    at(vr::GROUND, t.add(Var::bool_param("ground", false, "Model the ground z = 0: the vehicle rests on it until the thrust lifts it (off: free fall)")));
    at(
        vr::DRAG,
        t.add3(
            "drag",
            zero3(Some("1/s")),
            "Rotor drag, mass-normalised, body axes: body force -m diag(drag) R^T v (0 = none)",
        ),
    );
    at(vr::IMU_LATENCY, t.add(Var::param("imu_latency", 0.0, Some("s"), "IMU latency in [0, 0.1] s: acc, gyro and mag show the newest sample at least this old, on the communication grid (0 = none)")));
    at(
        vr::LIDAR_LATENCY,
        t.add(Var::param(
            "lidar_latency",
            0.0,
            Some("s"),
            "Lidar latency in [0, 0.2] s, as imu_latency",
        )),
    );
    at(vr::PROFILE, t.add(Var::int_param("profile", 0, "0: ideal vehicle, with the sensor, actuator and drag parameters as set; 1: the realistic profile (docs/realistic-profile.md): a unit drawn from seed with LSM9DS1 datasheet errors (gyro turn-on bias up to 30 dps), rotor drag, motor lag, AX-12A servo speed, resolution and deadband, and ground contact, overriding those parameters")));
}

/// The held command (inputs), the state and the sensor readings (outputs).
fn add_commands_and_outputs(t: &mut Table) {
    at(vr::F_L, {
        let f = t.add(Var::input("f_l", 0.0, Some("N"), "Left rotor thrust"));
        t.add(Var::input("f_r", 0.0, Some("N"), "Right rotor thrust"));
        t.add(Var::input(
            "beta_l",
            0.0,
            Some("rad"),
            "Left rotor tilt about body y",
        ));
        t.add(Var::input(
            "beta_r",
            0.0,
            Some("rad"),
            "Right rotor tilt about body y",
        ));
        f
    });
    at(
        vr::XI,
        t.add3(
            "xi",
            |n, d| Var::output(n, Some("m"), false, d),
            "Position of the centre of mass, NWU",
        ),
    );
    at(
        vr::V,
        t.add3(
            "v",
            |n, d| Var::output(n, Some("m/s"), false, d),
            "Velocity, NWU",
        ),
    );
    at(
        vr::Z,
        t.add(Var::output("z", Some("m"), false, "Altitude xi[3]")),
    );
    at(
        vr::V_Z,
        t.add(Var::output(
            "v_z",
            Some("m/s"),
            false,
            "Vertical velocity v[3]",
        )),
    );
    at(
        vr::R,
        t.add9(
            "R",
            |n, d| Var::output(n, None, false, d),
            "Attitude R (body to inertial)",
        ),
    );
    at(
        vr::OMEGA,
        t.add3(
            "Omega",
            |n, d| Var::output(n, Some("rad/s"), false, d),
            "Body angular velocity",
        ),
    );
    at(vr::EULER, {
        let f = t.add(Var::output("phi", Some("rad"), false, "Roll (ZYX)"));
        t.add(Var::output("theta", Some("rad"), false, "Pitch (ZYX)"));
        t.add(Var::output("psi", Some("rad"), false, "Yaw (ZYX)"));
        f
    });
    at(
        vr::ACC,
        t.add3(
            "acc",
            |n, d| Var::output(n, Some("m/s2"), false, d),
            "Accelerometer: specific force at the IMU, body axes",
        ),
    );
    at(
        vr::GYRO,
        t.add3(
            "gyro",
            |n, d| Var::output(n, Some("rad/s"), false, d),
            "Gyroscope: body rate plus bias and noise",
        ),
    );
    at(
        vr::MAG,
        t.add3(
            "mag",
            |n, d| Var::output(n, None, false, d),
            "Magnetometer, body axes, gauss",
        ),
    );
    at(
        vr::LIDAR_H,
        t.add(Var::output(
            "lidar_h",
            Some("m"),
            false,
            "Lidar range along body -z to the ground z = 0; -1 when invalid",
        )),
    );
    at(vr::FLOW_RATE, {
        let f = t.add(Var::output("flow_rate[1]", Some("rad/s"), false, "Optical flow about body x (FLU), rad/s: Omega_x + v_y / range plus noise, from the module's counts; 0 when flow_valid is false"));
        t.add(Var::output("flow_rate[2]", Some("rad/s"), false, "Optical flow about body y (FLU), rad/s: Omega_y - v_x / range plus noise; 0 when flow_valid is false"));
        f
    });
    at(
        vr::FLOW_QUALITY,
        t.add(Var::int_output(
            "flow_quality",
            false,
            "Flow quality 0..255 of the last flow sample (0: invalid; INAV uses it from 90, 35 %)",
        )),
    );
    at(
        vr::FLOW_RANGE,
        t.add(Var::output(
            "flow_range",
            Some("m"),
            false,
            "Range along the flow module's axis (body -z) of the last sample; -1 when invalid",
        )),
    );
    at(
        vr::FLOW_VALID,
        t.add(Var::bool_output(
            "flow_valid",
            false,
            "The last flow sample has a flow (quality > 0) and a valid range",
        )),
    );
    at(vr::FLOW_TIME, t.add(Var::output("flow_time", Some("s"), false, "Time of the last flow sample (100 Hz on the communication grid in profile 1, every communication point in profile 0); a consumer takes a sample once when this advances")));
}

/// The realistic unit's parameters, the seed's high bits and the sensors' arrival times.
fn add_profile_and_arrivals(t: &mut Table) {
    at(vr::REALISTIC, {
        let first = t.vars.len();
        for (f, x) in Realistic::FIELDS.iter().zip(Realistic::default().values()) {
            t.add(schema_param(
                &format!("realistic.{}", f.name),
                f,
                x,
                "Profile 1: ",
                " (docs/realistic-profile.md)",
            ));
        }
        first
    });
    at(vr::SEED_HI, t.add(Var::int_param("seed_hi", 0, "High 32 bits of the 64-bit seed of the noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)")));
    at(vr::IMU_TIME, t.add(Var::output("imu_time", Some("s"), false, "Arrival time of the IMU sample that acc, gyro and mag show (profile 1: after latency and jitter; before the first arrival, the start time - 1 with the readings at the start; profile 0: the sample's time); a consumer takes a sample once when this advances")));
    at(vr::IMU_COUNT, t.add(Var::int_output("imu_count", false, "IMU samples that arrived at this communication point (profile 1; the outputs show the newest, an older one arriving with it is overwritten, as the native realistic loop reads them; profile 0: 1)")));
    at(vr::LIDAR_TIME, t.add(Var::output("lidar_time", Some("s"), false, "Arrival time of the lidar reading lidar_h (profile 1: 100 Hz at a 5 ms step, after its latency; the start time - 1 before the first; profile 0: the sample's time)")));
}

/// The external wrench a master applies (a wind gust, a tether, a push), held over each step.
fn add_disturbance(t: &mut Table) {
    at(
        vr::F_EXT,
        t.add3(
            "f_ext",
            |n, d| Var::input(n, 0.0, Some("N"), d),
            &format!("External force on the centre of mass, inertial NWU, held over the step (wind, a push; the accelerometer senses it), each within +/-{F_EXT_MAX} N"),
        ),
    );
    at(
        vr::TAU_EXT,
        t.add3(
            "tau_ext",
            |n, d| Var::input(n, 0.0, Some("N.m"), d),
            &format!(
                "External torque, body axes, held over the step, each within +/-{TAU_EXT_MAX} N m"
            ),
        ),
    );
}
