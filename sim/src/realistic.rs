//! The realistic loop of [`crate::run`]: the flight binary's estimator (with its pre-arm
//! calibration on the ground) feeds the law, on a unit of the realistic vehicle profile.

use crate::{
    Accumulator, Estimated, PositionSample, PositionSource, RealisticSetup, Sample, Scenario,
    Summary,
};
use anyhow::{bail, Context, Result};
use controller::allocation::Actuators;
use controller::control::{self, ControlOutput, Measured};
use controller::estimation::filter::{EstimatorConfig, ImuSample};
use controller::estimation::position::{flow_body_velocity, FlowFix, MocapFix, PositionFilter};
use controller::estimation::state::StateEstimator;
use controller::params::Params;
use controller::position::{Failsafe, FailsafeState, FullState, PositionLaw};
use controller::reference::Desired;
use controller::so3::{Euler, Vec3};
use vehicle::dynamics::{Disturbance, Input, Plant};
use vehicle::flow::{FlowSensor, FlowTruth};
use vehicle::link::Links;
use vehicle::mocap::{MocapModel, MocapSample};
use vehicle::profile::Unit;
use vehicle::sensors::{MagneticModel, SensorModel, Truth};

/// IMU samples per control tick of `period` s: the IMU runs at about 200 Hz, an integer
/// number of samples per tick.
pub fn imu_samples_per_tick(period: f64) -> usize {
    ((period / 0.005).round() as usize).max(1)
}

/// How long the vehicle may wait on the ground for a usable estimate (s): three pre-arm
/// calibrations and a second; a run still not ready then fails.
pub fn ground_limit(est: &EstimatorConfig) -> f64 {
    est.calibration.duration_s * 3.0 + 1.0
}

/// The realistic loop: the vehicle rests on the ground while the estimator calibrates (the
/// motors off), then the scenario's reference starts (its time counted from there). The IMU
/// is read at 200 Hz and the lidar at 100 Hz, each released after its latency on that grid;
/// tilt commands reach the servos after the bus delay, quantised with their deadband (the
/// links of `vehicle::link`, which the plant FMU's `profile = 1` shares).
///
/// With position control the position filter starts at the take-off point when the
/// estimator is ready, runs on every IMU sample and takes the source's fixes (the flow
/// module at its rate, compensated with the estimator's bias-corrected gyro and scaled by
/// its range; or motion capture after its latency); the failsafe lands the vehicle when the
/// source falls silent.
pub(crate) fn run(
    params: &Params,
    scenario: &Scenario,
    r: &RealisticSetup,
    mut on_sample: impl FnMut(&Sample),
) -> Result<Summary> {
    let period = params.control_period();
    let n_imu = imu_samples_per_tick(period);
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
    let mut links = Links::new(&unit, r.seed);
    let mut est = StateEstimator::new(r.estimator, params.g)
        .map_err(|e| anyhow::anyhow!("estimator: {e}"))?;
    let mut held = Actuators::default();
    let ground_limit = ground_limit(&r.estimator);
    let mut t_start: Option<f64> = None;
    let mut acc = Accumulator::new(scenario);
    let pe = r.position;
    let mut law = scenario
        .position
        .as_ref()
        .map(|m| PositionLaw::new(m.gains));
    let mut pf = PositionFilter::new(pe.filter).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut flow = FlowSensor::new(pe.flow, r.seed ^ 0xF10F).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut mocap =
        MocapModel::new(pe.mocap, r.seed ^ 0x30CA).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut arrived: Vec<MocapSample> = Vec::new();
    let mut failsafe = Failsafe::new(pe.failsafe);
    let compensate = pe.acc_compensation;
    let mut k: usize = 0;
    // the sub-steps' clock: the sum of the sub-steps (as an FMU's time advances by its
    // communication steps), so that the FMU loop stepped at dt_imu reproduces this one bit
    // for bit; the control ticks are at k T
    let mut clock = 0.0;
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
        let motors_off = |desired: &Desired| -> Result<ControlOutput> {
            // calibrating or landed: motors off, servos centred (the flight binary's stop)
            let mut o = control::step(
                params,
                scenario.law,
                &Measured {
                    r: s.r,
                    omega: Vec3::zeros(),
                    z: desired.altitude.z_d,
                    v_z: 0.0,
                },
                desired,
            )?;
            o.allocation.actuators = Actuators::default();
            Ok(o)
        };
        let (desired, out, position) = match (measured, &scenario.position, law.as_mut()) {
            (Some(m), Some(mode), Some(law)) => {
                if !pf.is_started() {
                    pf.start(t, [s.xi.x, s.xi.y], 0.01);
                }
                let [x, y] = pf.xy();
                let [vx, vy] = pf.v_xy();
                let psi = Euler::from_rotation(&m.r).psi;
                let flat = mode.reference.at(t_ref);
                let mut ps = PositionSample {
                    x_d: flat.x,
                    e_x: Vec3::new(x, y, m.z) - flat.x,
                    integral: law.integral(),
                    limit: 0,
                    estimate: Some([x, y, vx, vy]),
                    failsafe: 0,
                };
                match failsafe.update(t, pf.fix_age(t), m.z, psi) {
                    FailsafeState::Tracking => {
                        let full = FullState {
                            r: m.r,
                            omega: m.omega,
                            xi: Vec3::new(x, y, m.z),
                            v: Vec3::new(vx, vy, m.v_z),
                        };
                        let o = law
                            .step(params, scenario.law, &full, &flat, period)
                            .with_context(|| format!("position control step at t = {t} s"))?;
                        ps.integral = law.integral();
                        ps.limit = o.limit.0;
                        if compensate {
                            // the reference's acceleration, not the commanded one: the
                            // command depends on the estimate, and compensating with it
                            // would make the estimate report the commanded tilt
                            est.set_linear_acceleration(Some(flat.a));
                        }
                        (o.desired, o.control, Some(ps))
                    }
                    FailsafeState::Descending { .. } => {
                        est.set_linear_acceleration(None);
                        let d = failsafe.descent_reference(t).expect("descending");
                        ps.failsafe = 1;
                        let o = control::step(params, scenario.law, &m, &d)
                            .with_context(|| format!("failsafe descent at t = {t} s"))?;
                        (d, o, Some(ps))
                    }
                    FailsafeState::Landed { .. } => {
                        let d = Desired::from_euler(
                            Euler::new(0.0, 0.0, psi),
                            Vec3::zeros(),
                            Vec3::zeros(),
                            Default::default(),
                        );
                        ps.failsafe = 2;
                        (d, motors_off(&d)?, Some(ps))
                    }
                }
            }
            (Some(m), _, _) => {
                let desired = scenario.trajectory.at(t_ref);
                let o = control::step(params, scenario.law, &m, &desired)
                    .with_context(|| format!("control step at t = {t} s"))?;
                (desired, o, None)
            }
            (None, _, _) => {
                let desired = match &scenario.position {
                    Some(mode) => {
                        let f = mode.reference.at(0.0);
                        Desired::from_euler(
                            Euler::new(0.0, 0.0, f.psi),
                            Vec3::zeros(),
                            Vec3::zeros(),
                            controller::altitude::AltitudeReference {
                                z_d: f.x.z,
                                ..Default::default()
                            },
                        )
                    }
                    None => scenario.trajectory.at(t_ref),
                };
                // a position run logs its columns from the first row (NaN until ready)
                let ps = scenario.position.as_ref().map(|mode| PositionSample {
                    x_d: mode.reference.at(0.0).x,
                    e_x: Vec3::from_element(f64::NAN),
                    integral: Vec3::zeros(),
                    limit: 0,
                    estimate: None,
                    failsafe: 0,
                });
                (desired, motors_off(&desired)?, ps)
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
            position,
        };
        if t_start.is_some() {
            acc.add(&sample);
        }
        on_sample(&sample);
        if t_start.is_some_and(|t0| t - t0 >= scenario.duration - 1e-9) {
            break;
        }
        links.send_tilt(
            t,
            (
                out.allocation.actuators.beta_l,
                out.allocation.actuators.beta_r,
            ),
        )?;
        held.f_l = out.allocation.actuators.f_l;
        held.f_r = out.allocation.actuators.f_r;
        for _ in 0..n_imu {
            let ti = clock;
            let servo_goal = links.tilt_goal(ti);
            held.beta_l = unit.servo.target(servo_goal.0, plant.actuators.beta_l);
            held.beta_r = unit.servo.target(servo_goal.1, plant.actuators.beta_r);
            plant.advance(&Input::Actuators(held), dt_imu, scenario.h_max);
            let te = ti + dt_imu;
            clock = te;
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
            links.sample(te, rd, &st)?;
            while let Some(h) = links.lidar_due(te) {
                est.lidar(te, h);
            }
            // the newest arrival only (as the plant FMU's outputs carry it)
            if let (Some(rd), _) = links.imu_arrived(te) {
                let _ = est.imu(&ImuSample {
                    t: te,
                    acc: rd.acc,
                    gyro: rd.gyro,
                    mag: rd.mag,
                });
                pf.predict(te, &est.r_hat(), &rd.acc, params.g);
            }
            let lost = pe
                .source_lost_at
                .is_some_and(|tl| t_start.is_some_and(|t0| te - t0 >= tl));
            if pf.is_started() && !lost {
                match pe.source {
                    PositionSource::Flow => {
                        let truth = FlowTruth {
                            r: st.r,
                            omega: st.omega,
                            v_world: st.v,
                            height_m: st.xi.z.max(0.0),
                        };
                        let t_us = (te * 1e6).round() as u64;
                        if let Some(rd) = flow.sample(t_us, &truth) {
                            let rates = rd.rates_rad_s(pe.flow.counts_per_deg);
                            // INAV's quality gate: 35 % (90 of 255)
                            if let (Some(rates), Some(range), true) =
                                (rates, rd.range_m(), rd.flow_quality >= 90)
                            {
                                let gyro = est.measured().map_or(Vec3::zeros(), |m| m.omega);
                                let _ = pf.correct(&FlowFix {
                                    t: te,
                                    v_body: flow_body_velocity(rates, &gyro, range),
                                    range,
                                    r_hat: est.r_hat(),
                                    v_z: est.vertical().v_z,
                                });
                            }
                        }
                    }
                    PositionSource::Mocap => {
                        arrived.clear();
                        mocap.step(te, st.xi, st.r, &mut arrived);
                        for m in &arrived {
                            // the drone knows the system's nominal latency, not the jitter
                            let _ = pf.correct(&MocapFix {
                                t_meas: te - pe.mocap.latency_s,
                                position: m.position,
                            });
                        }
                    }
                }
            }
        }
        k += 1;
    }
    let t0 = t_start.unwrap_or(0.0);
    Ok(acc.finish(scenario, t0 + scenario.duration))
}
