//! The plant FMU's variable table: every parameter, input and output with its start value,
//! unit and description, and the value references of the groups (`Layout`).

use crate::model::{Table, Var};
use crate::vars::{add_vehicle, schema_param, VehicleVars};
use std::sync::OnceLock;
use vehicle::profile::Realistic;
use vehicle::sensors::MagneticModel;

/// Value references of the variable groups.
#[derive(Debug)]
pub(super) struct Layout {
    pub(super) vehicle: VehicleVars,
    pub(super) xi0: usize,
    pub(super) v0: usize,
    pub(super) euler0: usize,
    pub(super) omega0: usize,
    pub(super) h_max: usize,
    pub(super) servo_tau: usize,
    pub(super) servo_rate_max: usize,
    pub(super) motor_tau: usize,
    pub(super) acc_sigma: usize,
    pub(super) gyro_sigma: usize,
    pub(super) mag_sigma: usize,
    pub(super) gyro_bias: usize,
    pub(super) gyro_bias_walk: usize,
    pub(super) field: usize,
    pub(super) hard_iron: usize,
    pub(super) lever_arm: usize,
    pub(super) lidar_sigma: usize,
    pub(super) seed: usize,
    pub(super) ground: usize,
    pub(super) drag: usize,
    pub(super) imu_latency: usize,
    pub(super) lidar_latency: usize,
    pub(super) profile: usize,
    // inputs
    pub(super) f_l: usize,
    // outputs
    pub(super) xi: usize,
    pub(super) v: usize,
    pub(super) z: usize,
    pub(super) v_z: usize,
    pub(super) r: usize,
    pub(super) omega: usize,
    pub(super) euler: usize,
    pub(super) acc: usize,
    pub(super) gyro: usize,
    pub(super) mag: usize,
    pub(super) lidar_h: usize,
    // the flow + range module (appended, so that the value references above stay)
    pub(super) flow_rate: usize,
    pub(super) flow_quality: usize,
    pub(super) flow_range: usize,
    pub(super) flow_valid: usize,
    pub(super) flow_time: usize,
    // the realistic profile's settings and links (appended, as the flow outputs)
    pub(super) realistic: usize,
    pub(super) seed_hi: usize,
    pub(super) imu_time: usize,
    pub(super) imu_count: usize,
    pub(super) lidar_time: usize,
}

/// The profile the `realistic.*` parameters set, checked (the error names the parameter).
pub(super) fn realistic_from(v: &[f64]) -> Result<Realistic, String> {
    let at = lay().realistic;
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

pub(super) fn table() -> &'static (Vec<Var>, Layout) {
    static T: OnceLock<(Vec<Var>, Layout)> = OnceLock::new();
    T.get_or_init(|| {
        let mut t = Table::default();
        let zero3 = |u: Option<&'static str>| move |n: String, d: String| Var::param(n, 0.0, u, d);
        let l = Layout {
            vehicle: add_vehicle(&mut t),
            xi0: t.add3("xi0", zero3(Some("m")), "Initial position, NWU"),
            v0: t.add3("v0", zero3(Some("m/s")), "Initial velocity, NWU"),
            euler0: {
                let f = t.add(Var::param("phi0", 0.0, Some("rad"), "Initial roll (ZYX)"));
                t.add(Var::param(
                    "theta0",
                    0.0,
                    Some("rad"),
                    "Initial pitch (ZYX)",
                ));
                t.add(Var::param("psi0", 0.0, Some("rad"), "Initial yaw (ZYX)"));
                f
            },
            omega0: t.add3(
                "Omega0",
                zero3(Some("rad/s")),
                "Initial body angular velocity",
            ),
            h_max: t.add(Var::param(
                "h_max",
                1e-3,
                Some("s"),
                "Largest internal RKMK4 step",
            )),
            servo_tau: t.add(Var::param(
                "servo_tau",
                0.0,
                Some("s"),
                "Servo first-order lag (0 = none)",
            )),
            servo_rate_max: t.add(Var::param(
                "servo_rate_max",
                0.0,
                Some("rad/s"),
                "Servo slew-rate limit (0 = none; AX-12A about 6.2)",
            )),
            motor_tau: t.add(Var::param(
                "motor_tau",
                0.0,
                Some("s"),
                "Motor thrust first-order lag (0 = none)",
            )),
            acc_sigma: t.add(Var::param(
                "acc_sigma",
                0.0,
                Some("m/s2"),
                "Accelerometer white noise per sample (0 = ideal)",
            )),
            gyro_sigma: t.add(Var::param(
                "gyro_sigma",
                0.0,
                Some("rad/s"),
                "Gyroscope white noise per sample (0 = ideal)",
            )),
            mag_sigma: t.add(Var::param(
                "mag_sigma",
                0.0,
                None,
                "Magnetometer white noise per sample, gauss (0 = ideal)",
            )),
            gyro_bias: t.add3("gyro_bias", zero3(Some("rad/s")), "Initial gyro bias"),
            gyro_bias_walk: t.add(Var::param(
                "gyro_bias_walk",
                0.0,
                None,
                "Gyro bias random walk, rad/s per sqrt(s) (0 = constant)",
            )),
            field: t.add3_start("field", MagneticModel::default().field_nwu, None, "Local magnetic field, NWU, gauss"),
            hard_iron: t.add3(
                "hard_iron",
                zero3(None),
                "Magnetometer hard-iron offset, gauss",
            ),
            lever_arm: t.add3(
                "lever_arm",
                zero3(Some("m")),
                "IMU position from the centre of mass, body frame",
            ),
            lidar_sigma: t.add(Var::param(
                "lidar_sigma",
                0.0,
                Some("m"),
                "Lidar range white noise (0 = ideal)",
            )),
            seed: t.add(Var::int_param("seed", 1, "Low 32 bits of the 64-bit seed of the sensor noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)")),
            ground: t.add(Var::bool_param("ground", false, "Model the ground z = 0: the vehicle rests on it until the thrust lifts it (off: free fall)")),
            drag: t.add3("drag", zero3(Some("1/s")), "Rotor drag, mass-normalised, body axes: body force -m diag(drag) R^T v (0 = none)"),
            imu_latency: t.add(Var::param("imu_latency", 0.0, Some("s"), "IMU latency in [0, 0.1] s: acc, gyro and mag show the newest sample at least this old, on the communication grid (0 = none)")),
            lidar_latency: t.add(Var::param("lidar_latency", 0.0, Some("s"), "Lidar latency in [0, 0.2] s, as imu_latency")),
            profile: t.add(Var::int_param("profile", 0, "0: ideal vehicle, with the sensor, actuator and drag parameters as set; 1: the realistic profile (docs/realistic-profile.md): a unit drawn from seed with LSM9DS1 datasheet errors (gyro turn-on bias up to 30 dps), rotor drag, motor lag, AX-12A servo speed, resolution and deadband, and ground contact, overriding those parameters")),
            f_l: {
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
            },
            xi: t.add3(
                "xi",
                |n, d| Var::output(n, Some("m"), false, d),
                "Position of the centre of mass, NWU",
            ),
            v: t.add3(
                "v",
                |n, d| Var::output(n, Some("m/s"), false, d),
                "Velocity, NWU",
            ),
            z: t.add(Var::output("z", Some("m"), false, "Altitude xi[3]")),
            v_z: t.add(Var::output(
                "v_z",
                Some("m/s"),
                false,
                "Vertical velocity v[3]",
            )),
            r: t.add9(
                "R",
                |n, d| Var::output(n, None, false, d),
                "Attitude R (body to inertial)",
            ),
            omega: t.add3(
                "Omega",
                |n, d| Var::output(n, Some("rad/s"), false, d),
                "Body angular velocity",
            ),
            euler: {
                let f = t.add(Var::output("phi", Some("rad"), false, "Roll (ZYX)"));
                t.add(Var::output("theta", Some("rad"), false, "Pitch (ZYX)"));
                t.add(Var::output("psi", Some("rad"), false, "Yaw (ZYX)"));
                f
            },
            acc: t.add3(
                "acc",
                |n, d| Var::output(n, Some("m/s2"), false, d),
                "Accelerometer: specific force at the IMU, body axes",
            ),
            gyro: t.add3(
                "gyro",
                |n, d| Var::output(n, Some("rad/s"), false, d),
                "Gyroscope: body rate plus bias and noise",
            ),
            mag: t.add3(
                "mag",
                |n, d| Var::output(n, None, false, d),
                "Magnetometer, body axes, gauss",
            ),
            lidar_h: t.add(Var::output(
                "lidar_h",
                Some("m"),
                false,
                "Lidar range along body -z to the ground z = 0; -1 when invalid",
            )),
            flow_rate: {
                let f = t.add(Var::output("flow_rate[1]", Some("rad/s"), false, "Optical flow about body x (FLU), rad/s: Omega_x + v_y / range plus noise, from the module's counts; 0 when flow_valid is false"));
                t.add(Var::output("flow_rate[2]", Some("rad/s"), false, "Optical flow about body y (FLU), rad/s: Omega_y - v_x / range plus noise; 0 when flow_valid is false"));
                f
            },
            flow_quality: t.add(Var::int_output("flow_quality", false, "Flow quality 0..255 of the last flow sample (0: invalid; INAV uses it from 90, 35 %)")),
            flow_range: t.add(Var::output("flow_range", Some("m"), false, "Range along the flow module's axis (body -z) of the last sample; -1 when invalid")),
            flow_valid: t.add(Var::bool_output("flow_valid", false, "The last flow sample has a flow (quality > 0) and a valid range")),
            flow_time: t.add(Var::output("flow_time", Some("s"), false, "Time of the last flow sample (100 Hz on the communication grid in profile 1, every communication point in profile 0); a consumer takes a sample once when this advances")),
            realistic: {
                let first = t.vars.len();
                for (f, x) in Realistic::FIELDS.iter().zip(Realistic::default().values()) {
                    t.add(schema_param(&format!("realistic.{}", f.name), f, x, "Profile 1: ", " (docs/realistic-profile.md)"));
                }
                first
            },
            seed_hi: t.add(Var::int_param("seed_hi", 0, "High 32 bits of the 64-bit seed of the noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)")),
            imu_time: t.add(Var::output("imu_time", Some("s"), false, "Arrival time of the IMU sample that acc, gyro and mag show (profile 1: after latency and jitter; before the first arrival, the start time - 1 with the readings at the start; profile 0: the sample's time); a consumer takes a sample once when this advances")),
            imu_count: t.add(Var::int_output("imu_count", false, "IMU samples that arrived at this communication point (profile 1; the outputs show the newest, an older one arriving with it is overwritten, as the native realistic loop reads them; profile 0: 1)")),
            lidar_time: t.add(Var::output("lidar_time", Some("s"), false, "Arrival time of the lidar reading lidar_h (profile 1: 100 Hz at a 5 ms step, after its latency; the start time - 1 before the first; profile 0: the sample's time)")),
        };
        (t.vars, l)
    })
}

pub(super) fn lay() -> &'static Layout {
    &table().1
}
