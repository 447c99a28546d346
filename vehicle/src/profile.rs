//! The realistic vehicle profile: what a real bicopter adds to the paper's ideal model.
//! Every figure has its public source in `docs/realistic-profile.md`; the paper's scenarios
//! keep the ideal model, and `--profile realistic` (sim and SIL) or the plant FMU's
//! `profile = 1` switch this one on.
//!
//! | effect | model | default |
//! |---|---|---|
//! | gyro zero-rate level (turn-on bias) | per unit, uniform in `+/- gyro_turn_on_dps` per axis | LSM9DS1: +/-30 dps |
//! | gyro noise, bias random walk | white, per sample; Brownian | 0.01 rad/s, 1e-4 rad/s/sqrt(s) |
//! | accelerometer offset, scale | per unit, uniform in `+/- acc_offset_mg`, `+/- acc_scale_error` | 10 mg after bench calibration, 1 % |
//! | sensor latency, jitter | IMU samples delivered `imu_latency_s` + U(0, `imu_jitter_s`) late; lidar `lidar_latency_s` | 3 ms, 1 ms; 10 ms |
//! | rotor drag | body force `-m D R^T v` | `D = diag(0.5, 0.5, 0)` 1/s |
//! | motor / ESC | first-order lag | 50 ms |
//! | AX-12A tilt servos | 0.29 deg resolution, deadband, speed limit 59 rpm, lag, bus round trip | 1 unit, 6.18 rad/s, 20 ms, 2 ms |
//! | ground | contact before take-off | on |

use crate::dynamics::ActuatorModel;
use crate::rng::Rng;
use crate::sensors::SensorNoise;
use controller::field::Field;
use core::f64::consts::PI;

/// AX-12A position resolution: 300 deg over 1023 units (rad per unit).
pub const AX12_RAD_PER_UNIT: f64 = 300.0 / 1023.0 * PI / 180.0;
/// AX-12A no-load speed at 12 V: 59 rpm (rad/s).
pub const AX12_NO_LOAD_RAD_S: f64 = 59.0 * 2.0 * PI / 60.0;

/// The realistic profile's settings (the ranges units are drawn from).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default, deny_unknown_fields)
)]
pub struct Realistic {
    /// Gyro zero-rate level at turn-on, per axis uniform in +/- this (dps). LSM9DS1: 30.
    pub gyro_turn_on_dps: f64,
    /// Gyro white noise per sample (rad/s).
    pub gyro_sigma: f64,
    /// Gyro bias random walk (rad/s per sqrt(s)).
    pub gyro_bias_walk: f64,
    /// Accelerometer white noise per sample (m/s^2).
    pub acc_sigma: f64,
    /// Accelerometer offset left after the bench calibration, per axis uniform in +/- this (mg).
    pub acc_offset_mg: f64,
    /// Accelerometer scale error, per axis uniform in +/- this (fraction).
    pub acc_scale_error: f64,
    /// Magnetometer white noise per sample (gauss).
    pub mag_sigma: f64,
    /// IMU latency (s): a sample of the motion at t reaches the flight computer at t + this.
    pub imu_latency_s: f64,
    /// Extra IMU delivery delay, uniform in [0, this] per sample (s).
    pub imu_jitter_s: f64,
    /// Lidar latency (s).
    pub lidar_latency_s: f64,
    /// Rotor drag, mass-normalised (1/s), body x, y, z.
    pub drag: [f64; 3],
    /// Motor / ESC thrust time constant (s).
    pub motor_tau: f64,
    /// Servo first-order time constant (s).
    pub servo_tau: f64,
    /// Servo speed limit (rad/s).
    pub servo_rate_max: f64,
    /// Servo deadband (units of 0.29 deg): a goal this close to the present position does not move it.
    pub servo_deadband_units: f64,
    /// Servo bus round trip (s): a tilt command takes effect this long after it is sent.
    pub servo_bus_delay_s: f64,
}

impl Default for Realistic {
    fn default() -> Self {
        Self {
            gyro_turn_on_dps: 30.0,
            gyro_sigma: 0.01,
            gyro_bias_walk: 1e-4,
            acc_sigma: 0.02,
            acc_offset_mg: 10.0,
            acc_scale_error: 0.01,
            mag_sigma: 0.003,
            imu_latency_s: 0.003,
            imu_jitter_s: 0.001,
            lidar_latency_s: 0.010,
            drag: [0.5, 0.5, 0.0],
            motor_tau: 0.05,
            servo_tau: 0.02,
            servo_rate_max: AX12_NO_LOAD_RAD_S,
            servo_deadband_units: 1.0,
            servo_bus_delay_s: 0.002,
        }
    }
}

/// The profile's check error: the control crate's [`FieldError`] (a closed range).
pub use controller::FieldError;

/// Checks `value` finite and in `[lo, hi]`.
pub fn check_range(field: &'static str, value: f64, lo: f64, hi: f64) -> Result<(), FieldError> {
    FieldError::closed(field, value, lo, hi)
}

impl Realistic {
    /// The schema: name, range, unit and meaning of every field, in
    /// [`Realistic::values`] order (drag as three entries); the sources are in
    /// `docs/realistic-profile.md`.
    #[rustfmt::skip]
    pub const FIELDS: [Field; 18] = [
        Field::closed("gyro_turn_on_dps", 0.0, 100.0, "deg/s", "Gyro zero-rate level at turn-on, per axis uniform in +/- this (LSM9DS1: 30)"),
        Field::closed("gyro_sigma", 0.0, 1.0, "rad/s", "Gyro white noise per sample"),
        Field::closed("gyro_bias_walk", 0.0, 0.1, "rad/s/sqrt(s)", "Gyro bias random walk"),
        Field::closed("acc_sigma", 0.0, 5.0, "m/s2", "Accelerometer white noise per sample"),
        Field::closed("acc_offset_mg", 0.0, 200.0, "mg", "Accelerometer offset after bench calibration, per axis uniform in +/- this"),
        Field::closed("acc_scale_error", 0.0, 0.2, "", "Accelerometer scale error, per axis uniform in +/- this (fraction)"),
        Field::closed("mag_sigma", 0.0, 0.5, "gauss", "Magnetometer white noise per sample"),
        Field::closed("imu_latency_s", 0.0, 0.1, "s", "IMU latency: a sample of the motion at t arrives at t + this, plus the jitter"),
        Field::closed("imu_jitter_s", 0.0, 0.05, "s", "Extra IMU delivery delay, uniform in [0, this] per sample"),
        Field::closed("lidar_latency_s", 0.0, 0.2, "s", "Lidar latency"),
        Field::closed("drag[1]", 0.0, 5.0, "1/s", "Rotor drag along body x, mass-normalised"),
        Field::closed("drag[2]", 0.0, 5.0, "1/s", "Rotor drag along body y, mass-normalised"),
        Field::closed("drag[3]", 0.0, 5.0, "1/s", "Rotor drag along body z, mass-normalised"),
        Field::closed("motor_tau", 0.0, 1.0, "s", "Motor / ESC thrust time constant"),
        Field::closed("servo_tau", 0.0, 1.0, "s", "Servo first-order time constant"),
        Field::closed("servo_rate_max", 0.0, 100.0, "rad/s", "Servo speed limit (AX-12A no-load: 6.18)"),
        Field::closed("servo_deadband_units", 0.0, 20.0, "", "Servo deadband, in AX-12A units of 0.29 deg"),
        Field::closed("servo_bus_delay_s", 0.0, 0.1, "s", "Servo bus round trip: a tilt command takes effect this long after it is sent"),
    ];

    /// The fields' values in [`Realistic::FIELDS`] order.
    pub fn values(&self) -> [f64; 18] {
        [
            self.gyro_turn_on_dps,
            self.gyro_sigma,
            self.gyro_bias_walk,
            self.acc_sigma,
            self.acc_offset_mg,
            self.acc_scale_error,
            self.mag_sigma,
            self.imu_latency_s,
            self.imu_jitter_s,
            self.lidar_latency_s,
            self.drag[0],
            self.drag[1],
            self.drag[2],
            self.motor_tau,
            self.servo_tau,
            self.servo_rate_max,
            self.servo_deadband_units,
            self.servo_bus_delay_s,
        ]
    }

    /// The profile of `x`, values in [`Realistic::FIELDS`] order (unchecked).
    pub fn from_values(x: [f64; 18]) -> Self {
        Self {
            gyro_turn_on_dps: x[0],
            gyro_sigma: x[1],
            gyro_bias_walk: x[2],
            acc_sigma: x[3],
            acc_offset_mg: x[4],
            acc_scale_error: x[5],
            mag_sigma: x[6],
            imu_latency_s: x[7],
            imu_jitter_s: x[8],
            lidar_latency_s: x[9],
            drag: [x[10], x[11], x[12]],
            motor_tau: x[13],
            servo_tau: x[14],
            servo_rate_max: x[15],
            servo_deadband_units: x[16],
            servo_bus_delay_s: x[17],
        }
    }

    /// Checks every field against its documented range ([`Realistic::FIELDS`]).
    pub fn validate(&self) -> Result<(), FieldError> {
        controller::field::check_all(&Self::FIELDS, &self.values())
    }

    /// One physical unit of this profile, drawn from `seed`: its turn-on gyro bias and
    /// accelerometer errors, with the profile's noise, drag, actuators and delays.
    pub fn unit(&self, g: f64, seed: u64) -> Unit {
        let mut rng = Rng::new(seed ^ 0x005E_ED0F_BEEF);
        let mut uniform3 = |half: f64| {
            let mut v = [0.0; 3];
            for x in &mut v {
                *x = (2.0 * rng.uniform() - 1.0) * half;
            }
            v
        };
        let bias = uniform3(self.gyro_turn_on_dps.to_radians());
        let offset = uniform3(self.acc_offset_mg * 1e-3 * g);
        let scale = uniform3(self.acc_scale_error);
        Unit {
            noise: SensorNoise {
                acc_sigma: self.acc_sigma,
                gyro_sigma: self.gyro_sigma,
                mag_sigma: self.mag_sigma,
                gyro_bias: bias,
                gyro_bias_walk: self.gyro_bias_walk,
                acc_offset: offset,
                acc_scale_error: scale,
            },
            actuators: ActuatorModel {
                servo_tau: self.servo_tau,
                servo_rate_max: self.servo_rate_max,
                motor_tau: self.motor_tau,
            },
            servo: ServoModel {
                rad_per_unit: AX12_RAD_PER_UNIT,
                deadband_units: self.servo_deadband_units,
            },
            drag: self.drag,
            imu_latency_s: self.imu_latency_s,
            imu_jitter_s: self.imu_jitter_s,
            lidar_latency_s: self.lidar_latency_s,
            servo_bus_delay_s: self.servo_bus_delay_s,
        }
    }
}

/// One simulated vehicle: its sensor errors, actuators and delays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// IMU errors (the turn-on gyro bias in `gyro_bias`).
    pub noise: SensorNoise,
    /// Motor and servo dynamics.
    pub actuators: ActuatorModel,
    /// Servo quantisation and deadband.
    pub servo: ServoModel,
    /// Rotor drag (1/s).
    pub drag: [f64; 3],
    /// IMU latency (s).
    pub imu_latency_s: f64,
    /// IMU jitter (s).
    pub imu_jitter_s: f64,
    /// Lidar latency (s).
    pub lidar_latency_s: f64,
    /// Servo bus delay (s).
    pub servo_bus_delay_s: f64,
}

impl Unit {
    /// The paper's ideal vehicle: no errors, no delays, no drag, instant actuators.
    pub fn ideal() -> Self {
        Self {
            noise: SensorNoise::ideal(),
            actuators: ActuatorModel::default(),
            servo: ServoModel::ideal(),
            drag: [0.0; 3],
            imu_latency_s: 0.0,
            imu_jitter_s: 0.0,
            lidar_latency_s: 0.0,
            servo_bus_delay_s: 0.0,
        }
    }
}

/// Position quantisation and deadband of a digital servo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoModel {
    /// Resolution (rad per unit); 0 = continuous.
    pub rad_per_unit: f64,
    /// Deadband (units).
    pub deadband_units: f64,
}

impl ServoModel {
    /// Continuous, no deadband.
    pub fn ideal() -> Self {
        Self {
            rad_per_unit: 0.0,
            deadband_units: 0.0,
        }
    }

    /// The position the servo drives to for a commanded angle, given where it is: the goal
    /// rounded to the resolution, or the present position while the goal is inside the
    /// deadband around it.
    pub fn target(&self, command: f64, present: f64) -> f64 {
        if self.rad_per_unit <= 0.0 {
            return command;
        }
        let goal = (command / self.rad_per_unit).round() * self.rad_per_unit;
        if (goal - present).abs() <= self.deadband_units * self.rad_per_unit + 1e-12 {
            present
        } else {
            goal
        }
    }
}

/// A fixed-capacity delay line: values pushed with a release time come out once the clock
/// has passed it, in order. Memory is bounded by `N`; when full, the oldest entry is
/// dropped (and returned by `push`) (a delay longer than `N` pushes is a configuration error the caller
/// bounds: delays are validated to at most 0.2 s and pushes come at most every 1 ms).
#[derive(Clone, Debug)]
pub struct DelayLine<T: Copy, const N: usize> {
    buf: [Option<(f64, T)>; N],
    head: usize,
    len: usize,
}

impl<T: Copy, const N: usize> Default for DelayLine<T, N> {
    fn default() -> Self {
        Self {
            buf: [None; N],
            head: 0,
            len: 0,
        }
    }
}

impl<T: Copy, const N: usize> DelayLine<T, N> {
    /// Queues `value` for release at `t_release` (not before an earlier-queued value).
    pub fn push(&mut self, t_release: f64, value: T) -> Option<T> {
        let mut dropped = None;
        if self.len == N {
            dropped = self.buf[self.head].take().map(|(_, v)| v);
            self.head = (self.head + 1) % N;
            self.len -= 1;
        }
        let tail = (self.head + self.len) % N;
        self.buf[tail] = Some((t_release, value));
        self.len += 1;
        dropped
    }

    /// The next value due at time `t`, if any.
    pub fn pop_due(&mut self, t: f64) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        match self.buf[self.head] {
            Some((tr, v)) if tr <= t + 1e-12 => {
                self.buf[self.head] = None;
                self.head = (self.head + 1) % N;
                self.len -= 1;
                Some(v)
            }
            _ => None,
        }
    }

    /// The entries waiting, oldest first, with their release times.
    pub fn entries(&self) -> impl Iterator<Item = (f64, T)> + '_ {
        (0..self.len).filter_map(move |i| self.buf[(self.head + i) % N])
    }

    /// Entries waiting.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No entry waiting.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_draw_within_the_datasheet_ranges_and_differ_per_seed() {
        let p = Realistic::default();
        p.validate().unwrap();
        let (a, b) = (p.unit(9.8, 1), p.unit(9.8, 2));
        assert_ne!(a.noise.gyro_bias, b.noise.gyro_bias);
        for u in [a, b] {
            for x in u.noise.gyro_bias {
                assert!(x.abs() <= 30f64.to_radians());
            }
            for x in u.noise.acc_offset {
                assert!(x.abs() <= 0.010 * 9.8);
            }
        }
        assert_eq!(p.unit(9.8, 7), p.unit(9.8, 7));
    }

    #[test]
    fn servo_quantises_and_holds_inside_the_deadband() {
        let s = ServoModel {
            rad_per_unit: AX12_RAD_PER_UNIT,
            deadband_units: 1.0,
        };
        let q = s.target(0.1, 0.0);
        assert!((q / AX12_RAD_PER_UNIT - (q / AX12_RAD_PER_UNIT).round()).abs() < 1e-9);
        assert!((q - 0.1).abs() <= AX12_RAD_PER_UNIT / 2.0);
        assert_eq!(s.target(0.5 * AX12_RAD_PER_UNIT, 0.0), 0.0);
        assert_eq!(s.target(1.2 * AX12_RAD_PER_UNIT, 0.0), 0.0);
        assert!(s.target(2.0 * AX12_RAD_PER_UNIT, 0.0) > 0.0);
    }

    #[test]
    fn delay_line_releases_in_order_after_the_delay() {
        let mut d: DelayLine<u32, 4> = DelayLine::default();
        d.push(0.003, 1);
        d.push(0.004, 2);
        assert_eq!(d.pop_due(0.002), None);
        assert_eq!(d.pop_due(0.003), Some(1));
        assert_eq!(d.pop_due(0.003), None);
        assert_eq!(d.pop_due(0.01), Some(2));
        for k in 0..6 {
            d.push(1.0, k);
        }
        assert_eq!(d.len(), 4);
    }

    #[test]
    fn out_of_range_fields_are_named() {
        let e = Realistic {
            motor_tau: f64::INFINITY,
            ..Default::default()
        }
        .validate()
        .unwrap_err();
        assert_eq!(e.field, "motor_tau");
        assert!(e.to_string().contains("[0, 1]"));
    }
}
