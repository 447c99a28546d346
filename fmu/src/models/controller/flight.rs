//! `BicopterController` as a host of the flight core (`controller::flight::FlightCore`, what
//! the drone flies) behind the FMU's variables. In estimator mode, at each communication
//! point the sensor inputs that are new enter a copy of the committed core (lidar, IMU, then
//! the flow module, the order of the realistic loop); on a control tick the host gives the
//! core a heartbeat, asks it to arm once its estimate is usable, and ticks it. Without the
//! estimator the core is the ideal one (estimation off): on a tick it takes the true state
//! inputs. `fmi2DoStep` commits that copy, so a master that sets inputs again at the same
//! instant re-evaluates from the committed state.

use super::{vr, write_control, write_estimate, BicopterController, FAULT_ESTIMATOR_NOT_READY};
use crate::vars::{get3, get9, put3};
use controller::flight::flow::{flow_counts, OpticalFlow, Rangefinder};
use controller::flight::{BoardEvent, FlightCore, FlowMessage, Mode, Source, Tick};
use controller::position::FullState;
use controller::reference::{Desired, PaperTrajectory, Trajectory};
use controller::so3::{Euler, Vec3};

/// Fault bit: the flight core stopped the motors after flying (a failsafe, or landed).
pub const FAULT_MOTORS_STOPPED: u8 = controller::control::Faults::MOTORS_STOPPED;

/// A core advanced to a communication point, not yet committed.
#[derive(Clone, Debug)]
pub(super) struct Pending {
    /// The communication point.
    pub(super) t: f64,
    /// The core after the point's samples (and its tick, if it was one).
    pub(super) core: FlightCore,
    /// The tick evaluated, if any.
    pub(super) tick: Option<i64>,
}

impl BicopterController {
    /// The flow inputs as the module's two readings: the rates back to the raw motion
    /// counts over the module's interval (`flow_rate_hz`, `flow_counts_per_deg`; exact for
    /// the plant's profile 1, whose rates are counts scaled by the same numbers), the range
    /// in whole millimetres.
    fn flow_readings(&self, core: &FlightCore, v: &[f64]) -> Option<[FlowMessage; 2]> {
        let Source::Flow {
            rate_hz,
            counts_per_deg,
        } = core.config().position.as_ref()?.source
        else {
            return None;
        };
        let rates = [v[vr::FLOW_RATE], v[vr::FLOW_RATE + 1]];
        let finite = rates.iter().all(|x| x.is_finite());
        let [motion_x, motion_y] = if finite && v[vr::FLOW_VALID] != 0.0 {
            flow_counts(rates, 1.0 / rate_hz, counts_per_deg)
        } else {
            [0, 0]
        };
        let range = v[vr::FLOW_RANGE];
        let valid_range = range.is_finite() && range > 0.0 && range < 1e3;
        Some([
            FlowMessage::OpticalFlow(OpticalFlow {
                quality: v[vr::FLOW_QUALITY].clamp(0.0, 255.0) as u8,
                motion_x,
                motion_y,
            }),
            FlowMessage::Rangefinder(Rangefinder {
                quality: if valid_range { 255 } else { 0 },
                distance_mm: if valid_range {
                    (range * 1000.0).round() as i32
                } else {
                    -1
                },
            }),
        ])
    }

    /// Feeds the new sensor samples of communication point `t` to `core`: the lidar reading
    /// (when valid), the IMU sample, then a new flow sample (`flow_time` advanced).
    fn feed(&self, core: &mut FlightCore, t: f64, v: &[f64]) -> Result<(), String> {
        let (lidar, imu) = self.new_samples(t, v)?;
        let h = v[vr::LIDAR_H];
        if lidar && h >= 0.0 {
            core.on_lidar(Ok(h));
        }
        if imu {
            core.on_imu(&self.sample(v));
        }
        let ft = v[vr::FLOW_TIME];
        if ft.is_finite() && ft > self.last_flow_t {
            if let Some([a, b]) = self.flow_readings(core, v) {
                core.on_flow(a);
                core.on_flow(b);
            }
        }
        Ok(())
    }

    /// Estimator mode at communication point `t` (tick `tick` of the law, `t_ref` its exact
    /// time): the committed core advanced by the point's samples and, on a new tick, ticked;
    /// the outputs written on a tick, held otherwise.
    pub(super) fn calculate_core(
        &mut self,
        t: f64,
        t_ref: f64,
        tick: i64,
        v: &mut [f64],
    ) -> Result<(), String> {
        let mut core = self.core.clone().expect("initialised");
        let ideal = core.is_ideal();
        if t > self.last_sensor_t && !ideal {
            self.feed(&mut core, t, v)?;
        }
        let on_tick = tick > self.last_tick;
        if on_tick {
            self.set_external_reference(&mut core, v, t_ref);
            if ideal {
                // position control reads xi and v; the attitude and altitude laws z, v_z
                let (xi, vel) = if self.position.is_some() {
                    (get3(v, vr::XI), get3(v, vr::VEL))
                } else {
                    (
                        Vec3::new(0.0, 0.0, v[vr::Z]),
                        Vec3::new(0.0, 0.0, v[vr::V_Z]),
                    )
                };
                core.on_state(&FullState {
                    r: get9(v, vr::R),
                    omega: get3(v, vr::OMEGA),
                    xi,
                    v: vel,
                });
            } else {
                core.on_board(BoardEvent::Heartbeat);
            }
            let tk = core.tick(t_ref);
            if ideal && tk.law.is_none() && tk.mode != Mode::Landed {
                return Err(format!(
                    "control step at t = {t} s failed: the state inputs are not finite, or the law's output is not (flight mode {:?})",
                    tk.mode
                ));
            }
            self.write_tick(&core, &tk, v);
            self.last_eval_t = t;
        }
        self.pending = Some(Pending {
            t,
            core,
            tick: on_tick.then_some(tick),
        });
        Ok(())
    }

    /// References 0 and 3 take their reference from the inputs at every tick.
    /// Without the estimator, references 1 and 2 take the input `z_d` at every tick (with
    /// it, the core's reference keeps the `z_d` of initialisation): the core's reference
    /// at that altitude, on the core's clock.
    fn set_external_reference(&self, core: &mut FlightCore, v: &[f64], t: f64) {
        match self.reference {
            0 => core.set_external_reference(Some(self.desired_from_inputs(v))),
            1 | 2 if core.is_ideal() => {
                let z_d = v[vr::Z_D];
                let at = match core.config().reference {
                    Trajectory::Paper(p) => Trajectory::Paper(PaperTrajectory { z_d, ..p }),
                    Trajectory::Hover { psi_d, .. } => Trajectory::Hover { z_d, psi_d },
                    r => r,
                };
                core.set_external_reference(Some(at.at(t - self.t0)));
            }
            super::REFERENCE_POSITION_INPUTS => {
                core.set_external_position_reference(Some(super::flat_from_inputs(v)))
            }
            _ => {}
        }
    }

    /// The attitude and altitude reference of the inputs (reference 0).
    pub(super) fn desired_from_inputs(&self, v: &[f64]) -> Desired {
        let r_d = get9(v, vr::R_D);
        let mut d = Desired {
            euler: Euler::from_rotation(&r_d),
            ..Default::default()
        };
        d.attitude.r_d = r_d;
        d.attitude.omega_d = get3(v, vr::OMEGA_D);
        d.attitude.omega_d_dot = get3(v, vr::OMEGA_D_DOT);
        d.euler_rate =
            controller::so3::body_to_euler_rates(d.euler, &d.attitude.omega_d).unwrap_or_default();
        d.altitude.z_d = v[vr::Z_D];
        d.altitude.v_zd = v[vr::V_ZD];
        d.altitude.a_zd = v[vr::A_ZD];
        d
    }

    /// The outputs of a tick (e_x, e_v, xi_d and force_limit 0 while the position law does
    /// not run: on the ground, in the failsafe's descent, after it; int_e_x holds the
    /// integral the core keeps).
    fn write_tick(&self, core: &FlightCore, tk: &Tick, v: &mut [f64]) {
        let est = core.estimator();
        v[vr::FLIGHT_MODE] = tk.mode.code() as f64;
        match (tk.law, core.measured()) {
            (Some(law), Some(m)) => {
                write_control(v, &m, &law.desired, &law.control, &est.b_hat());
                if let Some(p) = law.position {
                    put3(v, vr::E_X, &p.e_x);
                    put3(v, vr::E_V, &p.e_v);
                    put3(v, vr::XI_D, &p.x_d);
                    put3(v, vr::INT_E_X, &p.integral);
                    v[vr::FORCE_LIMIT] = p.force_limit as f64;
                } else {
                    no_position_law(v);
                }
            }
            (_, m) => {
                no_position_law(v);
                motors_off(v, est.not_ready());
                if tk.mode != Mode::Disarmed {
                    // flew, then stopped: a failsafe or landed, not a calibration
                    v[vr::FAULTS] = FAULT_MOTORS_STOPPED as f64;
                }
                if let Some(m) = m {
                    write_estimate(v, &m, &est.b_hat());
                }
            }
        }
        if let Some(p) = tk.position {
            v[vr::XY_HAT] = p.xy[0];
            v[vr::XY_HAT + 1] = p.xy[1];
            v[vr::V_XY_HAT] = p.v_xy[0];
            v[vr::V_XY_HAT + 1] = p.v_xy[1];
            v[vr::FLOW_FIX_AGE] = p.fix_age.unwrap_or(-1.0);
            v[vr::FAILSAFE] = p.phase.failsafe_code() as f64;
            v[vr::HOVER_RATIO] = p.hover_ratio;
        }
    }

    /// `fmi2DoStep` in estimator mode: commits the core advanced to `t` (its samples, and
    /// its tick if `t` was one).
    pub(super) fn commit_core(&mut self, t: f64, v: &[f64]) -> Result<(), String> {
        let pending = match self.pending.take() {
            Some(p) if p.t == t => p,
            _ => {
                // no evaluation at this point (cannot happen: fmi2DoStep computes the
                // outputs first); take the samples only
                let mut core = self.core.clone().expect("initialised");
                if t > self.last_sensor_t && !core.is_ideal() {
                    self.feed(&mut core, t, v)?;
                }
                Pending {
                    t,
                    core,
                    tick: None,
                }
            }
        };
        self.commit_samples(t, v);
        if t > self.last_sensor_t {
            let ft = v[vr::FLOW_TIME];
            if ft.is_finite() && ft > self.last_flow_t {
                self.last_flow_t = ft;
            }
            self.last_sensor_t = t;
        }
        if let Some(k) = pending.tick {
            self.last_tick = k.max(self.last_tick);
        }
        self.core = Some(pending.core);
        Ok(())
    }
}

/// Motors off, servos centred, flagged: what the outputs say while the core does not fly.
pub(super) fn motors_off(v: &mut [f64], why: Option<controller::estimation::calibration::Refusal>) {
    for at in [
        vr::F_L,
        vr::F_R,
        vr::BETA_L,
        vr::BETA_R,
        vr::F_Z,
        vr::PSI_ERR,
        vr::P_L,
        vr::P_R,
        vr::SATURATED,
        vr::SATURATION_BITS,
        vr::Z_HAT,
        vr::V_Z_HAT,
    ] {
        v[at] = 0.0;
    }
    for at in [vr::TAU, vr::E_R, vr::E_OMEGA, vr::B_HAT] {
        put3(v, at, &Vec3::zeros());
    }
    v[vr::FAULTS] = FAULT_ESTIMATOR_NOT_READY as f64;
    // the calibration's state, as the flight binary reports it to its board
    v[vr::PREARM] = why.map_or(0.0, |r| r.code() as f64);
}

/// The position law's outputs while it does not run.
fn no_position_law(v: &mut [f64]) {
    put3(v, vr::E_X, &Vec3::zeros());
    put3(v, vr::E_V, &Vec3::zeros());
    put3(v, vr::XI_D, &Vec3::zeros());
    v[vr::FORCE_LIMIT] = 0.0;
}
