//! The realistic loop of [`crate::run`]: the flight binary's estimator (with its pre-arm
//! calibration on the ground) feeds the law, on a unit of the realistic vehicle profile.

use crate::{Accumulator, Estimated, RealisticSetup, Sample, Scenario, Summary};
use anyhow::{bail, Context, Result};
use controller::allocation::Actuators;
use controller::control::{self, Measured};
use controller::estimation::filter::ImuSample;
use controller::estimation::state::StateEstimator;
use controller::params::Params;
use controller::so3::Vec3;
use vehicle::dynamics::{Disturbance, Input, Plant};
use vehicle::profile::{DelayLine, Unit};
use vehicle::sensors::{MagneticModel, Readings, SensorModel, Truth};

/// The realistic loop: the vehicle rests on the ground while the estimator calibrates (the
/// motors off), then the scenario's reference starts (its time counted from there). The IMU
/// is read at 200 Hz and the lidar at 100 Hz, each released after its latency on that grid;
/// tilt commands reach the servos after the bus delay, quantised with their deadband.
pub(crate) fn run(
    params: &Params,
    scenario: &Scenario,
    r: &RealisticSetup,
    mut on_sample: impl FnMut(&Sample),
) -> Result<Summary> {
    let period = params.control_period();
    let n_imu = ((period / 0.005).round() as usize).max(1);
    let dt_imu = period / n_imu as f64;
    let unit: Unit = r.profile.unit(params.g, r.seed);
    let mut plant = Plant::new(*params, scenario.initial);
    plant.actuator_model = unit.actuators;
    plant.disturbance = Disturbance {
        drag: unit.drag,
        ..scenario.disturbance
    };
    plant.ground = Some(0.0);
    plant.settle();
    let mut sensors = SensorModel::new(
        params.g,
        Vec3::zeros(),
        unit.noise,
        MagneticModel::default(),
        r.seed,
    );
    let mut rng = vehicle::rng::Rng::new(r.seed ^ 0xA5A5);
    let mut est = StateEstimator::new(r.estimator, params.g)
        .map_err(|e| anyhow::anyhow!("estimator: {e}"))?;
    let mut imu_line: DelayLine<(f64, Readings), 64> = DelayLine::default();
    let mut lidar_line: DelayLine<f64, 64> = DelayLine::default();
    let mut servo_line: DelayLine<(f64, f64), 64> = DelayLine::default();
    let mut servo_goal = (0.0, 0.0);
    let mut held = Actuators::default();
    let ground_limit = r.estimator.calibration.duration_s * 3.0 + 1.0;
    let mut t_start: Option<f64> = None;
    let mut acc = Accumulator::new(scenario);
    let mut k: usize = 0;
    loop {
        let t = k as f64 * period;
        let s = plant.state;
        if !s.is_finite() {
            bail!("plant state became non-finite at t = {t} s");
        }
        let measured = est.measured();
        if measured.is_some() && t_start.is_none() {
            t_start = Some(t);
        }
        if t_start.is_none() && t > ground_limit {
            bail!(
                "the estimator did not become ready on the ground within {ground_limit} s: {}",
                est.not_ready()
                    .map_or("no lidar altitude".to_string(), |x| x.to_string())
            );
        }
        let t_ref = t_start.map_or(0.0, |t0| t - t0);
        let desired = scenario.trajectory.at(t_ref);
        let out = match measured {
            Some(m) => control::step(params, scenario.law, &m, &desired)
                .with_context(|| format!("control step at t = {t} s"))?,
            None => {
                // calibrating: motors off, servos centred (the flight binary's stop command)
                let mut o = control::step(
                    params,
                    scenario.law,
                    &Measured {
                        r: s.r,
                        omega: Vec3::zeros(),
                        z: desired.altitude.z_d,
                        v_z: 0.0,
                    },
                    &desired,
                )?;
                o.allocation.actuators = Actuators::default();
                o
            }
        };
        let sample = Sample {
            t,
            state: s,
            desired,
            control: out,
            estimate: Some(Estimated {
                measured,
                b_hat: est.b_hat(),
                gyro_bias: sensors.gyro_bias(),
            }),
            position: None,
        };
        if t_start.is_some() {
            acc.add(&sample);
        }
        on_sample(&sample);
        if t_start.is_some_and(|t0| t - t0 >= scenario.duration - 1e-9) {
            break;
        }
        servo_line.push(
            t + unit.servo_bus_delay_s,
            (
                out.allocation.actuators.beta_l,
                out.allocation.actuators.beta_r,
            ),
        );
        held.f_l = out.allocation.actuators.f_l;
        held.f_r = out.allocation.actuators.f_r;
        for i in 0..n_imu {
            let ti = t + i as f64 * dt_imu;
            while let Some(g) = servo_line.pop_due(ti) {
                servo_goal = g;
            }
            held.beta_l = unit.servo.target(servo_goal.0, plant.actuators.beta_l);
            held.beta_r = unit.servo.target(servo_goal.1, plant.actuators.beta_r);
            plant.advance(&Input::Actuators(held), dt_imu, scenario.h_max);
            let te = ti + dt_imu;
            let st = plant.state;
            let w = controller::allocation::forward(&plant.params, &plant.actuators);
            let j = Vec3::from(plant.params.inertia);
            let truth = if plant.is_resting() {
                Truth {
                    r: st.r,
                    omega: Vec3::zeros(),
                    omega_dot: Vec3::zeros(),
                    accel: Vec3::zeros(),
                }
            } else {
                Truth {
                    r: st.r,
                    omega: st.omega,
                    omega_dot: (w.torque - st.omega.cross(&j.component_mul(&st.omega)))
                        .component_div(&j),
                    accel: plant.acceleration(&st, &w.force),
                }
            };
            let rd = sensors.sample(&truth, dt_imu);
            imu_line.push(
                te + unit.imu_latency_s + unit.imu_jitter_s * rng.uniform(),
                (te, rd),
            );
            if (k * n_imu + i) % 2 == 1 {
                let c = st.r[(2, 2)];
                if c > 0.5 {
                    // TFmini-S: cm resolution, about 5 mm noise
                    let h = ((st.xi.z.max(0.0) / c + 0.005 * rng.normal()) * 100.0)
                        .round()
                        .clamp(0.0, 1200.0)
                        / 100.0;
                    lidar_line.push(te + unit.lidar_latency_s, h);
                }
            }
            while let Some(h) = lidar_line.pop_due(te) {
                est.lidar(te, h);
            }
            while let Some((_, rd)) = imu_line.pop_due(te) {
                let _ = est.imu(&ImuSample {
                    t: te,
                    acc: rd.acc,
                    gyro: rd.gyro,
                    mag: rd.mag,
                });
            }
        }
        k += 1;
    }
    let t0 = t_start.unwrap_or(0.0);
    Ok(acc.finish(scenario, t0 + scenario.duration))
}
