//! The simulated rig: simulated AX-12A servos (on a pty or in process) and a simulated
//! LSM9DS1 whose samples come from the gimbal's true motion through the sensor models of
//! the control crate (noise, gyro bias, hard/soft iron, lever-arm acceleration).

use crate::error::Result;
use crate::gimbal::Gimbal;
use crate::simservo::SimBus;
use controller::so3::Vec3;
use imu::sim::SimLsm9ds1;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use vehicle::sensors::{MagneticModel, SensorModel, SensorNoise, Truth};

/// Settings of the simulated rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Sensor noise and gyro bias.
    pub noise: SimNoise,
    /// Magnetic field and distortion.
    pub magnetic: SimMagnetic,
    /// Noise seed.
    pub seed: u64,
}

/// Sensor noise of the simulated IMU (see `vehicle::sensors::SensorNoise`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimNoise {
    /// Accelerometer white noise (m/s^2).
    pub acc_sigma: f64,
    /// Gyroscope white noise (rad/s).
    pub gyro_sigma: f64,
    /// Magnetometer white noise (gauss).
    pub mag_sigma: f64,
    /// Gyro bias (rad/s).
    pub gyro_bias: [f64; 3],
    /// Gyro bias random walk (rad/s per sqrt(s)).
    pub gyro_bias_walk: f64,
}

impl Default for SimNoise {
    fn default() -> Self {
        let n = SensorNoise::default();
        Self {
            acc_sigma: n.acc_sigma,
            gyro_sigma: n.gyro_sigma,
            mag_sigma: n.mag_sigma,
            gyro_bias: n.gyro_bias,
            gyro_bias_walk: n.gyro_bias_walk,
        }
    }
}

/// Local field and magnetometer distortion of the simulated IMU.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimMagnetic {
    /// Field, NWU (gauss).
    pub field_nwu: [f64; 3],
    /// Hard-iron offset (gauss).
    pub hard_iron: [f64; 3],
    /// Soft-iron matrix, row-major.
    pub soft_iron: [[f64; 3]; 3],
}

impl Default for SimMagnetic {
    /// The typical distortion of `MagneticModel::typical_distorted`: `calibrate-mag` is
    /// needed for a good heading, as on real hardware.
    fn default() -> Self {
        let m = MagneticModel::typical_distorted();
        Self {
            field_nwu: m.field_nwu,
            hard_iron: m.hard_iron,
            soft_iron: m.soft_iron,
        }
    }
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            noise: SimNoise::default(),
            magnetic: SimMagnetic::default(),
            seed: 1,
        }
    }
}

impl SimConfig {
    /// Every number finite and in range: noise sigmas and the bias walk in [0, 10] (SI),
    /// gyro bias components in [-1, 1] rad/s, field, hard iron and soft iron entries in
    /// [-10, 10] (gauss, dimensionless). The error names the field and the range.
    pub fn validate(&self) -> Result<()> {
        use crate::limits::closed;
        let n = &self.noise;
        closed("sim noise.acc_sigma", n.acc_sigma, (0.0, 10.0))?;
        closed("sim noise.gyro_sigma", n.gyro_sigma, (0.0, 10.0))?;
        closed("sim noise.mag_sigma", n.mag_sigma, (0.0, 10.0))?;
        closed("sim noise.gyro_bias_walk", n.gyro_bias_walk, (0.0, 10.0))?;
        for (k, b) in n.gyro_bias.iter().enumerate() {
            closed(
                &format!("sim noise.gyro_bias[{k}]"),
                *b,
                crate::limits::GYRO_BIAS,
            )?;
        }
        let m = &self.magnetic;
        for k in 0..3 {
            closed(
                &format!("sim magnetic.field_nwu[{k}]"),
                m.field_nwu[k],
                (-10.0, 10.0),
            )?;
            closed(
                &format!("sim magnetic.hard_iron[{k}]"),
                m.hard_iron[k],
                (-10.0, 10.0),
            )?;
            for j in 0..3 {
                closed(
                    &format!("sim magnetic.soft_iron[{k}][{j}]"),
                    m.soft_iron[k][j],
                    (-10.0, 10.0),
                )?;
            }
        }
        Ok(())
    }
}

/// The shared physical state of the simulated rig: the servo bus and its clock.
pub struct SimRig {
    /// The servos.
    pub bus: Arc<Mutex<SimBus>>,
    /// Wall-clock origin (real-time simulation) or None (the caller sets `bus.now`).
    pub t0: Option<Instant>,
}

impl SimRig {
    /// Two (or `n`) servos at the centre, following the wall clock when `real_time`.
    pub fn new(n: u8, real_time: bool) -> Self {
        Self {
            bus: Arc::new(Mutex::new(SimBus::new(n))),
            t0: real_time.then(Instant::now),
        }
    }

    /// A simulated LSM9DS1 whose samples are the gimbal's true motion now.
    pub fn imu(&self, gimbal: Gimbal, cfg: &SimConfig, g: f64) -> SimLsm9ds1 {
        let noise = SensorNoise {
            acc_sigma: cfg.noise.acc_sigma,
            gyro_sigma: cfg.noise.gyro_sigma,
            mag_sigma: cfg.noise.mag_sigma,
            gyro_bias: cfg.noise.gyro_bias,
            gyro_bias_walk: cfg.noise.gyro_bias_walk,
            ..SensorNoise::ideal()
        };
        let magnetic = MagneticModel {
            field_nwu: cfg.magnetic.field_nwu,
            hard_iron: cfg.magnetic.hard_iron,
            soft_iron: cfg.magnetic.soft_iron,
        };
        let mut model =
            SensorModel::new(g, Vec3::from(gimbal.lever_arm), noise, magnetic, cfg.seed);
        let bus = self.bus.clone();
        let t0 = self.t0;
        let mut last_t = 0.0;
        SimLsm9ds1::new(Box::new(move || {
            let mut b = bus.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(t0) = t0 {
                b.advance_to(t0.elapsed().as_secs_f64());
            }
            let now = b.now;
            let shaft = |id: u8| b.servo(id).map(|s| s.shaft()).unwrap_or((0.0, 0.0, 0.0));
            let (o, i) = (shaft(gimbal.outer.id), shaft(gimbal.inner.id));
            // servo shaft angles are from the servo centre; the joint zero may differ
            let off = |j: &crate::gimbal::Joint| j.angle(crate::ax12::CENTER);
            let pose = gimbal.pose(
                [o.0 + off(&gimbal.outer), i.0 + off(&gimbal.inner)],
                [o.1, i.1],
                [o.2, i.2],
            );
            drop(b);
            let dt = (now - last_t).max(0.0);
            last_t = now;
            let r = model.sample(
                &Truth {
                    r: pose.r,
                    omega: pose.omega,
                    omega_dot: pose.omega_dot,
                    accel: Vec3::zeros(),
                },
                dt,
            );
            (r.acc.into(), r.gyro.into(), r.mag.into())
        }))
    }
}
